/* Links against an installed emgyro::scenes (or emgyro-scenes.pc): loads a
 * scene from JSON text, runs it in the "rk4" engine through the engine
 * interface for 1 s, and checks that the energy, an invariant of this
 * scene (no dissipation), is kept to 1e-9 relative. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <emgyro/emgyro.h>
#include <emgyro/engine.h>
#include <emgyro/scene.h>

static const char scene_json[] = "{\"name\": \"consumer\", \"gravity\": 9.81, \"dt\": 0.001, \"t_end\": 1.0,"
                                 " \"gyros\": [{\"A\": 1.0, \"C\": 1.5, \"mass\": 1.0, \"com_offset\": 0.1,"
                                 " \"euler\": [0.0, 0.5, 0.0], \"w_body\": [0.0, 0.0, 10.0]}]}";

int main(void)
{
    emg_scene scene;
    emg_error err;
    if (emg_scene_load_string(scene_json, strlen(scene_json), "consumer", &scene, &err) != EMG_OK) {
        fprintf(stderr, "emgyro-scenes: %s\n", err.message);
        return 2;
    }
    const emg_engine *rk4 = emg_engine_find("rk4");
    void *inst = NULL;
    if (!rk4 || rk4->create(&scene, &inst, &err) != EMG_OK) {
        fprintf(stderr, "emgyro-scenes: no rk4 engine or create failed: %s\n", rk4 ? err.message : "");
        return 2;
    }
    const emg_model *model = &scene.gyros[0].model;
    emg_invariants inv0, inv1;
    emg_invariants_eval(model, &scene.gyros[0].state0, &inv0);
    for (int i = 0; i < 1000; ++i) {
        if (rk4->step(inst, scene.dt, &err) != EMG_OK) {
            fprintf(stderr, "emgyro-scenes: %s\n", err.message);
            return 2;
        }
    }
    emg_state s;
    if (rk4->read(inst, 0, &s, &err) != EMG_OK) return 2;
    emg_invariants_eval(model, &s, &inv1);
    double rel = fabs(inv1.energy - inv0.energy) / fabs(inv0.energy);
    printf("emgyro-scenes: %d engines, rk4 at t = %.3f s, energy drift %.3g, theta %.17g\n", emg_engine_count(), s.t,
           rel, acos(1.0 - 2.0 * (s.q[1] * s.q[1] + s.q[2] * s.q[2])));
    rk4->destroy(inst);
    emg_scene_free(&scene);
    return (rel < 1e-9 && fabs(s.t - 1.0) < 1e-9) ? 0 : 1;
}
