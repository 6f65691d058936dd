/* Links against an installed emgyro (emgyro::core or emgyro.pc) and checks
 * one number, the weight torque k sin(theta) at phi = 0 with
 * k = m g z_G = 1 * 9.81 * 0.1, and that the installed headers and the
 * library that was linked are the same version. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <emgyro/emgyro.h>
#include <emgyro/version.h>

int main(void)
{
    char from_macros[32];
    snprintf(from_macros, sizeof from_macros, "%d.%d.%d", EMGYRO_VERSION_MAJOR, EMGYRO_VERSION_MINOR,
             EMGYRO_VERSION_PATCH);
    if (strcmp(emg_version(), EMGYRO_VERSION) != 0 || strcmp(from_macros, EMGYRO_VERSION) != 0) {
        fprintf(stderr, "version mismatch: library %s, EMGYRO_VERSION %s, macros %s\n", emg_version(), EMGYRO_VERSION,
                from_macros);
        return 3;
    }
    emg_model_def def = emg_model_def_default();
    def.com_offset = 0.1;
    emg_model model;
    emg_error err;
    if (emg_model_init(&model, &def, &err) != EMG_OK) {
        fprintf(stderr, "%s\n", err.message);
        return 2;
    }
    emg_state s;
    const double euler[3] = {0.0, 0.5, 0.0}, w_body[3] = {0.0, 0.0, 10.0};
    emg_state_from_euler(&s, 0.0, euler, w_body, NULL);
    double torque_body[3];
    emg_torque_total(&model, &s, torque_body);
    double expected = 0.981 * sin(0.5);
    printf("emgyro %s: torque_x = %.17g (expected %.17g)\n", emg_version(), torque_body[0], expected);
    return fabs(torque_body[0] - expected) < 1e-14 ? 0 : 1;
}
