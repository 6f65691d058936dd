/* emgyro/engine.h: one interface that every engine implements (rk4,
 * averaged; with ODE: ode, ode-quick, ode-accurate, ode-quick-accurate; with Bullet: bullet, bullet-accurate; with
 * MuJoCo: mujoco-euler, mujoco-implicit, mujoco-rk4), so the runner, the tests and the
 * benchmarks drive them all the same way. A struct of named callbacks, each
 * marked required or optional (MuJoCo's mjpPlugin is the model).
 */
#ifndef EMGYRO_ENGINE_H
#define EMGYRO_ENGINE_H

#include "emgyro/export.h"

#include <stddef.h>
#include "emgyro/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Cost counters of an engine instance since create. */
typedef struct emg_engine_stats {
    long steps;        /* calls to step */
    long torque_evals; /* evaluations of the core's total torque, all gyros */
} emg_engine_stats;

/* An engine. Instances are opaque; one scene per instance. */
typedef struct emg_engine {
    const char *name;        /* required: "rk4", "averaged", "ode", "ode-quick", "bullet", "mujoco-rk4", ... */
    const char *description; /* required: one line for --help */
    /* required: build an instance for `scene` (not retained: the instance
     * copies what it needs). Returns EMG_OK and sets *instance_out, or an
     * error with `err` filled and *instance_out NULL. */
    emg_status (*create)(const emg_scene *scene, void **instance_out, emg_error *err);
    /* required: advance every gyro by h [s] > 0. On failure (non-finite
     * state, blow-up) returns an error naming the gyro, time and quantity. */
    emg_status (*step)(void *instance, double h, emg_error *err);
    /* required: state of gyro i (0-based) about its fixed point in the
     * core's conventions (t, body-to-world quaternion, w_body).
     * Returns EMG_ERR_INVALID for a bad index. */
    emg_status (*read)(void *instance, int gyro, emg_state *state_out, emg_error *err);
    /* optional (may be NULL): cost counters. */
    void (*stats)(void *instance, emg_engine_stats *stats_out);
    /* optional (may be NULL): a warning accumulated during stepping (e.g.
     * Bullet's pi/4 rotation cap exceeded), or NULL if none. The string is
     * owned by the instance. */
    const char *(*warning)(void *instance);
    /* required: free the instance. Accepts NULL. */
    void (*destroy)(void *instance);
    /* optional (may be NULL): called in a thread before it first creates
     * an instance of this engine, and thread_end when the thread is done
     * with it (ODE's per-thread data). The run layer calls them, one
     * thread at a time. */
    void (*thread_begin)(void);
    void (*thread_end)(void);
    /* 1 when instances share process-wide state that their steps change
     * (ode-quick: ODE's random generator), so results depend on the order
     * of the runs: the run layer never runs two instances of such engines
     * at once (of any engine so marked), and runs them in order. 0
     * otherwise. */
    int one_at_a_time;
    /* optional (0: unknown, taken as 1): the wall time of one step of one
     * gyro in RK4 steps (measured, e.g. mujoco-rk4 about 19). The run layer
     * starts the costliest runs first so the threads finish together; it
     * never changes a result. */
    double relative_cost;
    /* optional (may be NULL: negligible): the work `create` does for
     * `scene`, in gyro-steps of RK4 (the unit of EMG_RUN_MAX_WORK), when it
     * is not negligible (MuJoCo's model compiler: about 3 n^2 for a model
     * of n gyros, 3 x 16 N for the engines' models of at most 16). The
     * command counts it in the work bound. */
    double (*setup_work)(const emg_scene *scene);
} emg_engine;

/* Number of engines built into this library. */
EMG_API int emg_engine_count(void);

/* Engine number i (0 <= i < emg_engine_count()), or NULL. */
EMG_API const emg_engine *emg_engine_at(int i);

/* The engine called `name`, or NULL if none is built in. */
EMG_API const emg_engine *emg_engine_find(const char *name);

/* The engines (defined in their own files; NULL-free list in engines.c). */
extern EMG_API const emg_engine emg_engine_rk4;
extern EMG_API const emg_engine emg_engine_averaged;
#ifdef EMGYRO_HAVE_ODE
extern EMG_API const emg_engine emg_engine_ode;
extern EMG_API const emg_engine emg_engine_ode_quick;
extern EMG_API const emg_engine emg_engine_ode_accurate;       /* dWorldStep, every gyro in the accurate mode */
extern EMG_API const emg_engine emg_engine_ode_quick_accurate; /* dWorldQuickStep, every gyro in the accurate mode */
#endif
#ifdef EMGYRO_HAVE_BULLET
extern EMG_API const emg_engine emg_engine_bullet;
extern EMG_API const emg_engine emg_engine_bullet_accurate; /* every gyro in the Bullet adapter's accurate mode */
#endif
#ifdef EMGYRO_HAVE_MUJOCO
extern EMG_API const emg_engine emg_engine_mujoco_euler;
extern EMG_API const emg_engine emg_engine_mujoco_implicit;
extern EMG_API const emg_engine emg_engine_mujoco_rk4;
#endif

#ifdef __cplusplus
}
#endif
#endif
