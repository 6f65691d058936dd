/* libFuzzer target: the scene loader (emg_scene_load_string) on arbitrary
 * bytes. Besides "no crash, no out-of-bounds access, no leak, no undefined
 * behaviour" (the sanitizers), it checks the loader's contract on every
 * input: a success gives a scene whose every number is finite and in range;
 * a failure gives an empty scene, a status equal to err.status and a
 * non-empty, terminated message. A broken contract aborts (a crash for the
 * fuzzer). Built by tests/reliability/CMakeLists.txt with clang
 * -fsanitize=fuzzer,address,undefined, or with fuzz_replay.c as an ordinary
 * program that replays the committed inputs. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "emgyro/scene.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void require(int ok, const char *what)
{
    if (!ok) {
        fprintf(stderr, "fuzz_scene_loader: contract broken: %s\n", what);
        abort();
    }
}

static int finite3(const double v[3]) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }

static void check_loaded(const emg_scene *s)
{
    require(s->gyro_count >= 1 && s->gyro_count <= EMG_SCENE_MAX_GYROS, "gyro_count in [1, max]");
    require(s->gyros != NULL && s->description != NULL, "gyros and description set");
    require(memchr(s->name, '\0', sizeof s->name) != NULL && s->name[0] != '\0', "name terminated, not empty");
    require(isfinite(s->dt) && s->dt > 0.0, "dt finite > 0");
    require(isfinite(s->t_end) && s->t_end > 0.0, "t_end finite > 0");
    require(s->output_every >= 1, "output_every >= 1");
    for (int i = 0; i < s->gyro_count; ++i) {
        const emg_scene_gyro *g = &s->gyros[i];
        const emg_model *m = &g->model;
        require(m->def.A > 0.0 && m->def.C > 0.0 && m->def.mass > 0.0, "A, C, mass > 0");
        require(isfinite(m->def.A) && isfinite(m->def.C) && isfinite(m->def.mass), "A, C, mass finite");
        require(m->def.C <= 2.0 * m->def.A, "C <= 2A");
        require(isfinite(m->k) && isfinite(m->N) && isfinite(m->lorentz_coeff), "k, N, Q B l^2 finite");
        require(finite3(m->field_world) && finite3(m->newtonian_dir_world), "field, direction finite");
        require(m->def.gravity >= 0.0 && m->def.I1 >= 0.0 && m->def.I3 >= 0.0, "gravity, I1, I3 >= 0");
        require(finite3(g->euler0) && finite3(g->fixed_point), "euler0, fixed_point finite");
        require(finite3(g->state0.w_body) && isfinite(g->state0.t), "w_body, t finite");
        double n2 = 0.0;
        for (int k = 0; k < 4; ++k) n2 += g->state0.q[k] * g->state0.q[k];
        require(fabs(n2 - 1.0) < 1e-9, "unit quaternion");
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    emg_scene scene;
    emg_error err;
    memset(&err, 0x5a, sizeof err); /* the loader must overwrite all it reports */
    emg_status st = emg_scene_load_string((const char *)data, size, "fuzz.json", &scene, &err);
    require(memchr(err.message, '\0', sizeof err.message) != NULL, "message terminated");
    require(memchr(err.field, '\0', sizeof err.field) != NULL, "field terminated");
    if (st == EMG_OK) {
        require(err.status == EMG_OK, "err.status == EMG_OK on success");
        check_loaded(&scene);
    } else {
        require(err.status == st, "err.status == return value");
        require(strstr(err.message, "fuzz.json") != NULL, "the message names the source");
        require(st == EMG_ERR_PARSE || st == EMG_ERR_INVALID || st == EMG_ERR_IO || st == EMG_ERR_NOMEM,
                "a documented status");
        require(scene.gyros == NULL && scene.description == NULL && scene.gyro_count == 0, "empty scene on failure");
    }
    emg_scene_free(&scene);
    require(scene.gyros == NULL && scene.description == NULL, "freed scene zeroed");
    return 0;
}
