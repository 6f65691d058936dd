/* Engines "ode" (dWorldStep) and "ode-quick" (dWorldQuickStep): every gyro
 * of the scene built by emg_ode_build_gyro (body at its centre of mass, ball
 * joint to the static world at its fixed point, gyroscopic mode on) in one
 * ODE world per instance, its forces added by emg_ode_apply before each step.
 * "ode-accurate" and "ode-quick-accurate": the same with every gyro in the
 * adapter's accurate mode (emg_ode_accurate_enable with the default
 * settings, stepped by emg_ode_step; docs/accurate-mode.md).
 *
 * Weight: when every gyro of the scene has the same g, the world's gravity
 * is (0, 0, -g) and applies it (EMG_ODE_WEIGHT_WORLD_GRAVITY); when they
 * differ, one world gravity cannot serve them all, so the world's gravity is
 * zero and each gyro's weight is added as a force at its centre of mass
 * (EMG_ODE_WEIGHT_FORCE). The two are the same force; ODE adds gravity to
 * the same accumulator inside the step.
 *
 * Reproducibility: "ode" is deterministic. "ode-quick" visits constraint
 * rows in an order shuffled by ODE's process-wide random generator; create
 * seeds it (0), so two runs of the same scene give the same result when
 * nothing else draws from it in between (an island's order still depends
 * on the other islands' draws: tests/ode/test_ode_world.c measures it).
 *
 * ODE initialization: each instance calls dInitODE2(0) in create and
 * dCloseODE in destroy. ODE 0.16 counts these calls (nested pairs are
 * allowed in its implementation, tested in tests/ode), so instances may
 * coexist with each other and with a caller's own dInitODE2.
 */
#include <stdio.h>
#include <stdlib.h>
#include <math.h>
#include <ode/ode.h>
#include <ode/threading_impl.h>
#include "emgyro/engine.h"
#include "emgyro/ode.h"

/* The ball joint's ERP and CFM (emg_ode_build_def defaults). */
#define ENGINE_JOINT_ERP 0.2
#define ENGINE_JOINT_CFM 1e-10
/* dWorldQuickStep's iterations (ODE's default, set explicitly): one ball
 * joint per island converges to dWorldStep's answer (lorentz-strong, 2 s at
 * h = 1e-3: axis error 0.0123115414407 with both; 10 iterations differ in
 * the 8th digit, 5 in the 3rd). */
#define ENGINE_QUICK_ITERATIONS 20

typedef struct ode_instance {
    const char *name;                     /* the engine's name */
    int quick;                            /* 1: dWorldQuickStep */
    int accurate;                         /* 1: every gyro in accurate mode */
    int ode_initialized;                  /* 1 after a successful dInitODE2 */
    dWorldID world;                       /* owned */
    dThreadingImplementationID threading; /* owned: this world's own (ODE's default one is shared by every world) */
    emg_ode_gyros *set;                   /* owned */
    int gyro_count;
    int *index; /* gyro_count attach indices */
    double t;   /* s */
    emg_engine_stats stats;
} ode_instance;

static void ode_destroy(void *instance)
{
    ode_instance *self = instance;
    if (!self) return;
    emg_ode_gyros_destroy(self->set);
    if (self->world) dWorldDestroy(self->world);
    if (self->threading) dThreadingFreeImplementation(self->threading);
    free(self->index);
    if (self->ode_initialized) dCloseODE();
    free(self);
}

/* The instance's world, its threading and its set; gravity (0, 0, -g) when
 * every gyro of the scene has the same g (*same_g_out 1), else zero. The
 * caller destroys the instance on an error. */
static emg_status ode_world_init(ode_instance *self, const emg_scene *scene, int *same_g_out, emg_error *err)
{
    self->gyro_count = scene->gyro_count;
    self->index = calloc((size_t)scene->gyro_count, sizeof *self->index);
    self->world = dWorldCreate();
    /* a self-threaded implementation per world: ODE's default one is a
     * process-wide object that two worlds stepping in two threads would
     * share (and break) */
    self->threading = dThreadingAllocateSelfThreadedImplementation();
    if (!self->index || !self->world || !self->threading)
        return emg_fail(err, EMG_ERR_NOMEM, NULL, "%s: out of memory for %d gyros", self->name, scene->gyro_count);
    dWorldSetStepThreadingImplementation(self->world, dThreadingImplementationGetFunctions(self->threading),
                                         self->threading);
    double g0 = scene->gyros[0].model.def.gravity;
    int same_g = 1;
    for (int i = 1; i < scene->gyro_count; ++i)
        if (scene->gyros[i].model.def.gravity != g0) same_g = 0;
    dWorldSetGravity(self->world, 0, 0, same_g ? -g0 : 0.0);
    dWorldSetQuickStepNumIterations(self->world, ENGINE_QUICK_ITERATIONS);
    /* dWorldQuickStep shuffles its rows with ODE's process-wide random
     * generator: start it from a fixed seed, so every ode-quick run of a
     * scene is the same run (the run layer never runs two at once:
     * one_at_a_time) */
    if (self->quick) dRandSetSeed(0);
    *same_g_out = same_g;
    return emg_ode_gyros_create(self->world, &self->set, err);
}

/* Gyro i of the scene: its body and ball joint built, attached with the
 * world's weight mode, and in accurate mode when the engine is. Errors
 * carry "NAME: gyro i: " before the adapter's message. */
static emg_status ode_add_gyro(ode_instance *self, const emg_scene_gyro *sg, int i, int same_g, emg_error *err)
{
    emg_ode_build_def bd = emg_ode_build_def_default();
    bd.model = &sg->model;
    bd.state0 = sg->state0;
    for (int k = 0; k < 3; ++k) bd.fixed_point_world[k] = sg->fixed_point[k];
    bd.fixed = 1;
    bd.joint_erp = ENGINE_JOINT_ERP;
    bd.joint_cfm = ENGINE_JOINT_CFM;
    dBodyID body = NULL;
    dJointID joint = NULL;
    emg_status st = emg_ode_build_gyro(self->world, &bd, &body, &joint, err);
    if (st == EMG_OK) {
        emg_ode_attach_def ad = emg_ode_attach_def_default();
        ad.model = &sg->model;
        ad.body = body;
        ad.fixed = 1;
        for (int k = 0; k < 3; ++k) ad.fixed_point_world[k] = sg->fixed_point[k];
        ad.weight = same_g ? EMG_ODE_WEIGHT_WORLD_GRAVITY : EMG_ODE_WEIGHT_FORCE;
        st = emg_ode_attach(self->set, &ad, &self->index[i], err);
    }
    if (st == EMG_OK && self->accurate) st = emg_ode_accurate_enable(self->set, self->index[i], NULL, err);
    if (st != EMG_OK) emg_error_prefix(err, st, NULL, "%s: gyro %d: ", self->name, i);
    return st;
}

static emg_status ode_create_common(const emg_scene *scene, int quick, int accurate, void **instance_out,
                                    emg_error *err)
{
    const char *name = quick ? (accurate ? "ode-quick-accurate" : "ode-quick") : (accurate ? "ode-accurate" : "ode");
    *instance_out = NULL;
    if (!scene || scene->gyro_count < 1 || !scene->gyros)
        return emg_fail(err, EMG_ERR_INVALID, "gyros", "%s: the scene has no gyros (need at least 1)", name);
    ode_instance *self = calloc(1, sizeof *self);
    if (!self) return emg_fail(err, EMG_ERR_NOMEM, NULL, "%s: out of memory", name);
    self->name = name;
    self->quick = quick;
    self->accurate = accurate;
    if (!dInitODE2(0)) {
        free(self);
        return emg_fail(err, EMG_ERR_UNSUPPORTED, "ode", "%s: dInitODE2 failed", name);
    }
    self->ode_initialized = 1;
    int same_g = 0;
    emg_status st = emg_ode_check_build(err);
    if (st == EMG_OK) st = ode_world_init(self, scene, &same_g, err);
    for (int i = 0; st == EMG_OK && i < scene->gyro_count; ++i)
        st = ode_add_gyro(self, &scene->gyros[i], i, same_g, err);
    if (st != EMG_OK) {
        ode_destroy(self);
        return st;
    }
    self->t = scene->gyros[0].state0.t;
    *instance_out = self;
    return EMG_OK;
}

static emg_status ode_create(const emg_scene *scene, void **instance_out, emg_error *err)
{
    return ode_create_common(scene, 0, 0, instance_out, err);
}

static emg_status ode_quick_create(const emg_scene *scene, void **instance_out, emg_error *err)
{
    return ode_create_common(scene, 1, 0, instance_out, err);
}

static emg_status ode_accurate_create(const emg_scene *scene, void **instance_out, emg_error *err)
{
    return ode_create_common(scene, 0, 1, instance_out, err);
}

static emg_status ode_quick_accurate_create(const emg_scene *scene, void **instance_out, emg_error *err)
{
    return ode_create_common(scene, 1, 1, instance_out, err);
}

static emg_status ode_step(void *instance, double h, emg_error *err)
{
    ode_instance *self = instance;
    const char *name = self->name;
    if (!(h > 0.0) || !isfinite(h))
        return emg_fail(err, EMG_ERR_INVALID, "h", "%s: step h = %g s must be finite and > 0", name, h);
    emg_status st = emg_ode_step(self->set, self->t, h, self->quick ? EMG_ODE_STEPPER_QUICK : EMG_ODE_STEPPER_WORLD,
                                 err);
    if (st != EMG_OK) return emg_error_prefix(err, st, NULL, "%s: ", name);
    self->t += h;
    self->stats.steps += 1;
    self->stats.torque_evals += self->gyro_count;
    /* A blow-up shows in the angular velocity first: one sum per gyro (a NaN
     * or inf anywhere makes it non-finite); the next apply checks the rest. */
    double sum = 0.0;
    for (int i = 0; i < self->gyro_count; ++i) {
        const dReal *w = dBodyGetAngularVel(emg_ode_body(self->set, self->index[i]));
        sum += (double)w[0] + (double)w[1] + (double)w[2];
    }
    if (!isfinite(sum)) {
        for (int i = 0; i < self->gyro_count; ++i) {
            emg_ode_reading r;
            if (emg_ode_read(self->set, self->index[i], self->t, &r, NULL) != EMG_OK)
                return emg_fail(err, EMG_ERR_NONFINITE, "state",
                                "%s: gyro %d's state is not finite at t = %.17g s (step h = %.17g s too large?)", name,
                                i, self->t, h);
        }
        return emg_fail(err, EMG_ERR_NONFINITE, "state",
                        "%s: the gyros' angular velocities overflow at t = %.17g s (step h = %.17g s too large?)", name,
                        self->t, h);
    }
    return EMG_OK;
}

static emg_status ode_read(void *instance, int gyro, emg_state *state_out, emg_error *err)
{
    ode_instance *self = instance;
    const char *name = self->name;
    if (gyro < 0 || gyro >= self->gyro_count)
        return emg_fail(err, EMG_ERR_INVALID, "gyro", "%s: gyro index %d is out of range [0, %d)", name, gyro,
                        self->gyro_count);
    emg_ode_reading r;
    emg_status st = emg_ode_read(self->set, self->index[gyro], self->t, &r, err);
    if (st != EMG_OK) return st;
    *state_out = r.state;
    return EMG_OK;
}

static const char *ode_warning(void *instance) { return emg_ode_warning(((ode_instance *)instance)->set); }

static void ode_stats(void *instance, emg_engine_stats *stats_out) { *stats_out = ((ode_instance *)instance)->stats; }

/* A thread's ODE data: ODE initialised and its per-thread data allocated
 * before the thread's first instance (the run layer's threads). */
/* Threads: ODE 0.16 as packaged here is built without thread support
 * (its synchronisation is the "fake" kind), and two worlds stepped at once
 * in two threads trip its job-list assertions even with a threading
 * implementation per world; so every ODE engine is one_at_a_time (the run
 * layer runs them one after the other in one thread, beside the other
 * engines), and each thread still gets ODE's per-thread data. */
static _Thread_local int t_ode_thread_ready; /* this thread's dInitODE2 succeeded */

static void ode_thread_begin(void)
{
    t_ode_thread_ready = dInitODE2(0) != 0;
    if (t_ode_thread_ready) dAllocateODEDataForThread(dAllocateMaskAll);
}

static void ode_thread_end(void)
{
    if (t_ode_thread_ready) dCloseODE();
    t_ode_thread_ready = 0;
}

/* The hooks and flags the four ODE engines share. */
#define ODE_ENGINE_COMMON                                                                                              \
    .step = ode_step, .read = ode_read, .stats = ode_stats, .warning = ode_warning, .destroy = ode_destroy,            \
    .thread_begin = ode_thread_begin, .thread_end = ode_thread_end, .one_at_a_time = 1

const emg_engine emg_engine_ode = {
    .name = "ode",
    .description = "ODE dWorldStep (first order, direct solver), ball joint at the fixed point, emgyro forces",
    .create = ode_create,
    ODE_ENGINE_COMMON,
    .relative_cost = 7.8,
};

const emg_engine emg_engine_ode_quick = {
    .name = "ode-quick",
    .description = "ODE dWorldQuickStep (first order, iterative solver), ball joint at the fixed point, emgyro forces",
    .create = ode_quick_create,
    ODE_ENGINE_COMMON,
    .relative_cost = 13.6,
};

const emg_engine emg_engine_ode_accurate = {
    .name = "ode-accurate",
    .description = "ODE dWorldStep with emgyro's accurate mode: each step corrected to the core's RK4 with substeps",
    .create = ode_accurate_create,
    ODE_ENGINE_COMMON,
    .relative_cost = 11.3,
};

const emg_engine emg_engine_ode_quick_accurate = {
    .name = "ode-quick-accurate",
    .description =
        "ODE dWorldQuickStep with emgyro's accurate mode: each step corrected to the core's RK4 with substeps",
    .create = ode_quick_accurate_create,
    ODE_ENGINE_COMMON,
    .relative_cost = 17.4,
};
