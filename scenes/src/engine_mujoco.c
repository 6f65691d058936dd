/* Engines "mujoco-euler", "mujoco-implicit" and "mujoco-rk4": every gyro
 * of the scene built by emg_mujoco_build (a ball joint at its fixed point,
 * inertial frame at the centre of mass) in one mjModel/mjData per
 * instance, with MuJoCo's integrator of the engine's name, and its forces
 * added by the emgyro dispatcher in mjcb_passive at every evaluation (four
 * per step with RK4).
 *
 * Weight: when every gyro of the scene has the same g, MuJoCo's gravity
 * (0, 0, -g) applies it; otherwise gravity is zero and the dispatcher adds
 * each gyro's weight (EMG_MUJOCO_WEIGHT_FORCE).
 *
 * Each step sets opt.timestep = h and calls mj_step once (emg_mujoco_step).
 * MuJoCo resets an mjData whose state or acceleration is bad (mj_checkPos,
 * mj_checkVel, mj_checkAcc); the step reports that (emg_mujoco_check, with
 * MuJoCo's own warning text when the command captures MuJoCo's messages:
 * emg_mujoco_messages_capture), a MuJoCo error, and a non-finite state, as
 * an error.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <mujoco/mujoco.h>
#include "emgyro/engine.h"
#include "emgyro/mujoco.h"

typedef struct mujoco_instance {
    const char *name;      /* the engine's name */
    mjModel *m;            /* owned */
    mjData *d;             /* owned */
    emg_mujoco_gyros *set; /* owned */
    int gyro_count;
    int *index; /* gyro_count attach indices */
    emg_engine_stats stats;
} mujoco_instance;

static void mujoco_destroy(void *instance)
{
    mujoco_instance *self = instance;
    if (!self) return;
    emg_mujoco_gyros_destroy(self->set);
    if (self->d) mj_deleteData(self->d);
    if (self->m) mj_deleteModel(self->m);
    free(self->index);
    free(self);
}

static emg_status mujoco_create_common(const emg_scene *scene, mjtIntegrator integrator, const char *name,
                                       void **instance_out, emg_error *err)
{
    *instance_out = NULL;
    if (!scene || scene->gyro_count < 1 || !scene->gyros)
        return emg_fail(err, EMG_ERR_INVALID, "gyros", "%s: the scene has no gyros (need at least 1)", name);
    mujoco_instance *self = calloc(1, sizeof *self);
    emg_mujoco_build_gyro *bg = calloc((size_t)scene->gyro_count, sizeof *bg);
    int *body = calloc((size_t)scene->gyro_count, sizeof *body);
    if (self) self->index = calloc((size_t)scene->gyro_count, sizeof *self->index);
    if (!self || !bg || !body || !self->index) {
        free(bg);
        free(body);
        mujoco_destroy(self);
        return emg_fail(err, EMG_ERR_NOMEM, NULL, "%s: out of memory for %d gyros", name, scene->gyro_count);
    }
    self->name = name;
    self->gyro_count = scene->gyro_count;
    int same_g = 1;
    for (int i = 0; i < scene->gyro_count; ++i) {
        const emg_scene_gyro *sg = &scene->gyros[i];
        bg[i].model = &sg->model;
        bg[i].state0 = sg->state0;
        for (int k = 0; k < 3; ++k) bg[i].fixed_point_world[k] = sg->fixed_point[k];
        bg[i].fixed = 1;
        if (sg->model.def.gravity != scene->gyros[0].model.def.gravity) same_g = 0;
    }
    emg_mujoco_build_def bd = emg_mujoco_build_def_default();
    bd.gyros = bg;
    bd.gyro_count = scene->gyro_count;
    bd.integrator = integrator;
    bd.timestep = scene->dt > 0.0 ? scene->dt : 1e-3;
    emg_status st = emg_mujoco_build(&bd, &self->m, &self->d, body, err);
    if (st == EMG_OK) st = emg_mujoco_gyros_create(self->m, self->d, &self->set, err);
    if (st != EMG_OK) emg_error_prefix(err, st, NULL, "%s: ", name);
    for (int i = 0; st == EMG_OK && i < scene->gyro_count; ++i) {
        emg_mujoco_attach_def ad = emg_mujoco_attach_def_default();
        ad.model = &scene->gyros[i].model;
        ad.body_id = body[i];
        ad.weight = same_g ? EMG_MUJOCO_WEIGHT_MODEL_GRAVITY : EMG_MUJOCO_WEIGHT_FORCE;
        st = emg_mujoco_attach(self->set, &ad, &self->index[i], err);
        if (st != EMG_OK) emg_error_prefix(err, st, NULL, "%s: gyro %d: ", name, i);
    }
    free(bg);
    free(body);
    if (st != EMG_OK) {
        mujoco_destroy(self);
        return st;
    }
    *instance_out = self;
    return EMG_OK;
}

static emg_status mujoco_euler_create(const emg_scene *scene, void **instance_out, emg_error *err)
{
    return mujoco_create_common(scene, mjINT_EULER, "mujoco-euler", instance_out, err);
}

static emg_status mujoco_implicit_create(const emg_scene *scene, void **instance_out, emg_error *err)
{
    return mujoco_create_common(scene, mjINT_IMPLICIT, "mujoco-implicit", instance_out, err);
}

static emg_status mujoco_rk4_create(const emg_scene *scene, void **instance_out, emg_error *err)
{
    return mujoco_create_common(scene, mjINT_RK4, "mujoco-rk4", instance_out, err);
}

/* MuJoCo 2.2.2's compiler (mj_loadXML, in emg_mujoco_build) costs O(N^2)
 * for N gyros, in mj_setConst: mj_solveLD and mju_dot over all nv = 3 N
 * dofs for every body (perf on 2000 gyros: 76 % of the compile); the
 * names are not the cost (2.97 s without, 3.21 s with at N = 2000). Measured
 * on one core of a loaded machine: 1.5 s at N = 2000, 7.1 s at 4000,
 * against 2.1 s for 4e6 RK4 gyro-steps of the command: about 2.5 N^2
 * gyro-steps, counted as 3 N^2. */
#define MUJOCO_COMPILE_WORK_PER_GYRO2 3.0

static double mujoco_setup_work(const emg_scene *scene)
{
    double n = scene ? (double)scene->gyro_count : 0.0;
    return MUJOCO_COMPILE_WORK_PER_GYRO2 * n * n;
}

static emg_status mujoco_step(void *instance, double h, emg_error *err)
{
    mujoco_instance *self = instance;
    if (!(h > 0.0) || !isfinite(h))
        return emg_fail(err, EMG_ERR_INVALID, "h", "%s: step h = %g s must be finite and > 0", self->name, h);
    long evals = emg_mujoco_evaluations(self->set);
    self->m->opt.timestep = h;
    emg_status st = emg_mujoco_step(self->set, err);
    if (st != EMG_OK) return emg_error_prefix(err, st, NULL, "%s (step h = %.17g s): ", self->name, h);
    const mjData *d = self->d;
    self->stats.steps += 1;
    self->stats.torque_evals += (emg_mujoco_evaluations(self->set) - evals) * self->gyro_count;
    /* one sum over the state (a NaN or inf anywhere makes it non-finite);
     * only then each gyro's reading, to name it (the runner checks each
     * sample in full) */
    double sum = 0.0;
    for (int i = 0; i < self->m->nq; ++i) sum += d->qpos[i];
    for (int i = 0; i < self->m->nv; ++i) sum += d->qvel[i];
    if (isfinite(sum)) return EMG_OK;
    for (int i = 0; i < self->gyro_count; ++i) {
        emg_mujoco_reading r;
        if (emg_mujoco_read(self->set, self->index[i], &r, NULL) != EMG_OK)
            return emg_fail(err, EMG_ERR_NONFINITE, "state",
                            "%s: gyro %d's state is not finite at t = %.17g s (step h = %.17g s too large?)",
                            self->name, i, d->time, h);
    }
    return emg_fail(err, EMG_ERR_NONFINITE, "state",
                    "%s: the gyros' state overflows at t = %.17g s (step h = %.17g s too large?)", self->name, d->time,
                    h);
}

static emg_status mujoco_read(void *instance, int gyro, emg_state *state_out, emg_error *err)
{
    mujoco_instance *self = instance;
    if (gyro < 0 || gyro >= self->gyro_count)
        return emg_fail(err, EMG_ERR_INVALID, "gyro", "%s: gyro index %d is out of range [0, %d)", self->name, gyro,
                        self->gyro_count);
    emg_mujoco_reading r;
    emg_status st = emg_mujoco_read(self->set, self->index[gyro], &r, err);
    if (st != EMG_OK) return st;
    *state_out = r.state;
    return EMG_OK;
}

static const char *mujoco_warning(void *instance) { return emg_mujoco_warning(((mujoco_instance *)instance)->set); }

static void mujoco_stats(void *instance, emg_engine_stats *stats_out)
{
    *stats_out = ((mujoco_instance *)instance)->stats;
}

const emg_engine emg_engine_mujoco_euler = {
    .name = "mujoco-euler",
    .description = "MuJoCo mj_step, semi-implicit Euler (first order), ball joint at the fixed point, emgyro forces",
    .create = mujoco_euler_create,
    .step = mujoco_step,
    .read = mujoco_read,
    .stats = mujoco_stats,
    .warning = mujoco_warning,
    .destroy = mujoco_destroy,
    .relative_cost = 8.3,
    .setup_work = mujoco_setup_work,
};

const emg_engine emg_engine_mujoco_implicit = {
    .name = "mujoco-implicit",
    .description = "MuJoCo mj_step, implicit in velocity (first order), ball joint at the fixed point, emgyro forces",
    .create = mujoco_implicit_create,
    .step = mujoco_step,
    .read = mujoco_read,
    .stats = mujoco_stats,
    .warning = mujoco_warning,
    .destroy = mujoco_destroy,
    .relative_cost = 17.9,
    .setup_work = mujoco_setup_work,
};

const emg_engine emg_engine_mujoco_rk4 = {
    .name = "mujoco-rk4",
    .description = "MuJoCo mj_step, RK4 (forces at every stage; order measured in docs/mujoco.md), ball joint, "
                   "emgyro forces",
    .create = mujoco_rk4_create,
    .step = mujoco_step,
    .read = mujoco_read,
    .stats = mujoco_stats,
    .warning = mujoco_warning,
    .destroy = mujoco_destroy,
    .relative_cost = 30.0,
    .setup_work = mujoco_setup_work,
};
