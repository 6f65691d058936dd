/* Shared helpers for the ODE adapter's tests (header-only). */
#ifndef EMG_ODE_TEST_UTIL_H
#define EMG_ODE_TEST_UTIL_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "emgyro/emgyro.h"
#include "emgyro/engine.h"
#include "emgyro/scene.h"
#include <ode/ode.h>

#ifndef EMGYRO_SCENES_DIR
#error "EMGYRO_SCENES_DIR must be defined by CMake (the folder of the shipped scenes)"
#endif

/* Load scenes/<name>.json into *scene; aborts the test with the loader's message on failure. */
static inline void ode_test_load_scene(const char *name, emg_scene *scene)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s.json", EMGYRO_SCENES_DIR, name);
    emg_error err;
    emg_error_clear(&err);
    if (emg_scene_load_file(path, scene, &err) != EMG_OK) {
        fprintf(stderr, "cannot load %s: %s\n", path, err.message);
        abort();
    }
}

/* World-frame symmetry axis R(q) e_z of a state. */
static inline void ode_test_axis(const emg_state *s, double axis_world[3])
{
    const double ez[3] = {0.0, 0.0, 1.0};
    emg_quat_rotate(s->q, ez, axis_world);
}

/* |a - b| of two 3-vectors. */
static inline double ode_test_dist3(const double a[3], const double b[3])
{
    double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return emg_vec3_norm(d);
}

#endif
