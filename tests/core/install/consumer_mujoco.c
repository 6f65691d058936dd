/* Links against an installed emgyro::mujoco (or emgyro-mujoco.pc) only:
 * builds the paper's gyro as a MuJoCo model, steps it with RK4 for 0.5 s
 * with the gyro's forces and checks that theta stays inside the exact
 * nutation bounds of the initial state (emg_nutation_eval) to within the
 * step's error, and that it moved. */
#include <math.h>
#include <stdio.h>
#include <mujoco/mujoco.h>
#include <emgyro/emgyro.h>
#include <emgyro/mujoco.h>

int main(void)
{
    emg_model_def def = emg_model_def_default();
    def.com_offset = 0.1;
    emg_model model;
    emg_error err;
    if (emg_model_init(&model, &def, &err) != EMG_OK) goto fail;
    emg_mujoco_build_gyro gyro = {.model = &model, .fixed = 1};
    const double euler[3] = {0.0, 0.5, 0.0}, w_body[3] = {0.0, 0.0, 10.0};
    emg_state_from_euler(&gyro.state0, 0.0, euler, w_body, NULL);
    emg_nutation nut;
    if (emg_nutation_eval(&model, &gyro.state0, &nut, &err) != EMG_OK) goto fail;
    emg_mujoco_build_def build = emg_mujoco_build_def_default();
    build.gyros = &gyro;
    build.gyro_count = 1;
    build.integrator = mjINT_RK4;
    mjModel *m = NULL;
    mjData *d = NULL;
    int body = -1;
    if (emg_mujoco_build(&build, &m, &d, &body, &err) != EMG_OK) goto fail;
    emg_mujoco_gyros *gyros = NULL;
    if (emg_mujoco_gyros_create(m, d, &gyros, &err) != EMG_OK) goto fail;
    emg_mujoco_attach_def att = emg_mujoco_attach_def_default();
    att.model = &model;
    att.body_id = body;
    if (emg_mujoco_attach(gyros, &att, NULL, &err) != EMG_OK) goto fail;
    double theta_lo = 10.0, theta_hi = -10.0;
    for (int i = 0; i < 500; ++i) {
        if (emg_mujoco_step(gyros, &err) != EMG_OK) goto fail;
        emg_mujoco_reading r;
        if (emg_mujoco_read(gyros, 0, &r, &err) != EMG_OK) goto fail;
        theta_lo = fmin(theta_lo, r.euler[1]);
        theta_hi = fmax(theta_hi, r.euler[1]);
    }
    printf("emgyro-mujoco: theta in [%.6f, %.6f], exact bounds [%.6f, %.6f]\n", theta_lo, theta_hi, nut.theta_min,
           nut.theta_max);
    const int rc = (theta_lo > nut.theta_min - 1e-6 && theta_hi < nut.theta_max + 1e-6 && theta_hi - theta_lo > 1e-4)
        ? 0
        : 1;
    emg_mujoco_gyros_destroy(gyros);
    mj_deleteData(d);
    mj_deleteModel(m);
    return rc;
fail:
    fprintf(stderr, "emgyro-mujoco: %s\n", err.message);
    return 2;
}
