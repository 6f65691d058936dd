/* Engines "mujoco-euler", "mujoco-implicit" and "mujoco-rk4": every gyro
 * of the scene built by emg_mujoco_build (a ball joint at its fixed point,
 * inertial frame at the centre of mass) in mjModel/mjData pairs of at most
 * MUJOCO_GYROS_PER_MODEL gyros each (below), with MuJoCo's integrator of the engine's name, and its forces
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
#include <string.h>
#include <mujoco/mujoco.h>
#include "emgyro/engine.h"
#include "emgyro/mujoco.h"

/* Gyros per MuJoCo model: MuJoCo 2.2.2's compiler costs O(n^2) for n
 * gyros in one model (mj_setConst; docs/mujoco.md, "Cost") and its
 * implicit step more than O(n), while the gyros do not interact (each a
 * child of the world with its own joint, no contacts), so a scene is built
 * as models of at most this many gyros, each stepped by its own mj_step:
 * the set-up is linear in the scene's gyro count, and each gyro's numbers
 * are the same bit for bit as in one model of all (tests/mujoco:
 * mujoco_setup). 16 is also about the cheapest step per gyro (Euler:
 * 10.8 us alone, 6.9 us at 10 a model, 9.3 us at 100). */
#define MUJOCO_GYROS_PER_MODEL 16

/* One model of at most MUJOCO_GYROS_PER_MODEL consecutive gyros. */
typedef struct mujoco_chunk {
    mjModel *m;                        /* owned */
    mjData *d;                         /* owned */
    emg_mujoco_gyros *set;             /* owned */
    int first, count;                  /* the scene's gyros first .. first + count - 1 */
    int index[MUJOCO_GYROS_PER_MODEL]; /* their attach indices */
} mujoco_chunk;

typedef struct mujoco_instance {
    const char *name; /* the engine's name */
    mujoco_chunk *chunks;
    int chunk_count;
    int gyro_count;
    emg_engine_stats stats;
} mujoco_instance;

static void mujoco_destroy(void *instance)
{
    mujoco_instance *self = instance;
    if (!self) return;
    for (int c = 0; self->chunks && c < self->chunk_count; ++c) {
        mujoco_chunk *k = &self->chunks[c];
        emg_mujoco_gyros_destroy(k->set);
        if (k->d) mj_deleteData(k->d);
        if (k->m) mj_deleteModel(k->m);
    }
    free(self->chunks);
    free(self);
}

/* Build and attach chunk k (gyros k->first ..) of `scene`. */
static emg_status chunk_create(const emg_scene *scene, mjtIntegrator integrator, int same_g, mujoco_chunk *k,
                               emg_error *err)
{
    emg_mujoco_build_gyro bg[MUJOCO_GYROS_PER_MODEL];
    int body[MUJOCO_GYROS_PER_MODEL];
    for (int i = 0; i < k->count; ++i) {
        const emg_scene_gyro *sg = &scene->gyros[k->first + i];
        memset(&bg[i], 0, sizeof bg[i]);
        bg[i].model = &sg->model;
        bg[i].state0 = sg->state0;
        for (int j = 0; j < 3; ++j) bg[i].fixed_point_world[j] = sg->fixed_point[j];
        bg[i].fixed = 1;
    }
    emg_mujoco_build_def bd = emg_mujoco_build_def_default();
    bd.gyros = bg;
    bd.gyro_count = k->count;
    bd.integrator = integrator;
    bd.timestep = scene->dt > 0.0 ? scene->dt : 1e-3;
    /* the stack a step takes (d->maxuse_stack at 16 gyros, nv = 48):
     * implicit 30912 mjtNums (13.4 nv^2), RK4 940, Euler 204; MuJoCo's own
     * 1.5e6 would be 12 MB a model */
    int nv = 3 * k->count;
    bd.nstack = (integrator == mjINT_IMPLICIT ? 16 * nv * nv : nv * nv) + 2000;
    emg_status st = emg_mujoco_build(&bd, &k->m, &k->d, body, err);
    if (st != EMG_OK) return st;
    /* the weight mode is the scene's: a chunk whose gyros share g while the
     * scene's do not gets zero gravity and the weight as a force, as in one
     * model of all */
    if (!same_g)
        for (int j = 0; j < 3; ++j) k->m->opt.gravity[j] = 0.0;
    st = emg_mujoco_gyros_create(k->m, k->d, &k->set, err);
    for (int i = 0; st == EMG_OK && i < k->count; ++i) {
        emg_mujoco_attach_def ad = emg_mujoco_attach_def_default();
        ad.model = &scene->gyros[k->first + i].model;
        ad.body_id = body[i];
        ad.weight = same_g ? EMG_MUJOCO_WEIGHT_MODEL_GRAVITY : EMG_MUJOCO_WEIGHT_FORCE;
        st = emg_mujoco_attach(k->set, &ad, &k->index[i], err);
        if (st != EMG_OK) emg_error_prefix(err, st, NULL, "gyro %d: ", k->first + i);
    }
    return st;
}

static emg_status mujoco_create_common(const emg_scene *scene, mjtIntegrator integrator, const char *name,
                                       void **instance_out, emg_error *err)
{
    *instance_out = NULL;
    if (!scene || scene->gyro_count < 1 || !scene->gyros)
        return emg_fail(err, EMG_ERR_INVALID, "gyros", "%s: the scene has no gyros (need at least 1)", name);
    int n = scene->gyro_count, chunks = (n + MUJOCO_GYROS_PER_MODEL - 1) / MUJOCO_GYROS_PER_MODEL;
    mujoco_instance *self = calloc(1, sizeof *self);
    if (self) self->chunks = calloc((size_t)chunks, sizeof *self->chunks);
    if (!self || !self->chunks) {
        mujoco_destroy(self);
        return emg_fail(err, EMG_ERR_NOMEM, NULL, "%s: out of memory for %d gyros", name, n);
    }
    self->name = name;
    self->gyro_count = n;
    self->chunk_count = chunks;
    int same_g = 1;
    for (int i = 0; i < n; ++i)
        if (scene->gyros[i].model.def.gravity != scene->gyros[0].model.def.gravity) same_g = 0;
    for (int c = 0; c < chunks; ++c) {
        mujoco_chunk *k = &self->chunks[c];
        k->first = c * MUJOCO_GYROS_PER_MODEL;
        k->count = n - k->first < MUJOCO_GYROS_PER_MODEL ? n - k->first : MUJOCO_GYROS_PER_MODEL;
        emg_status st = chunk_create(scene, integrator, same_g, k, err);
        if (st != EMG_OK) {
            emg_error_prefix(err, st, NULL, "%s: ", name);
            mujoco_destroy(self);
            return st;
        }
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

/* Each model's compile (mj_loadXML, in emg_mujoco_build) costs about
 * 3 n^2 gyro-steps for its n gyros (measured: 1.5 s at n = 2000, 7.1 s at
 * 4000 on one core of a loaded machine, against 2.1 s for 4e6 RK4
 * gyro-steps of the command), so the scene's set-up, in models of at most
 * MUJOCO_GYROS_PER_MODEL gyros, is at most 3 x 16 N gyro-steps: linear. */
static double mujoco_setup_work(const emg_scene *scene)
{
    double n = scene ? (double)scene->gyro_count : 0.0;
    return 3.0 * MUJOCO_GYROS_PER_MODEL * n;
}

/* One step of chunk k; its gyros named by their index in the scene. */
static emg_status chunk_step(const mujoco_instance *self, mujoco_chunk *k, double h, long *evals_out, emg_error *err)
{
    long evals = emg_mujoco_evaluations(k->set);
    k->m->opt.timestep = h;
    emg_status st = emg_mujoco_step(k->set, err);
    if (st != EMG_OK)
        return emg_error_prefix(err, st, NULL, "%s (step h = %.17g s, gyros %d to %d): ", self->name, h, k->first,
                                k->first + k->count - 1);
    *evals_out = emg_mujoco_evaluations(k->set) - evals;
    const mjData *d = k->d;
    /* one sum over the state (a NaN or inf anywhere makes it non-finite);
     * only then each gyro's reading, to name it (the runner checks each
     * sample in full) */
    double sum = 0.0;
    for (int i = 0; i < k->m->nq; ++i) sum += d->qpos[i];
    for (int i = 0; i < k->m->nv; ++i) sum += d->qvel[i];
    if (isfinite(sum)) return EMG_OK;
    for (int i = 0; i < k->count; ++i) {
        emg_mujoco_reading r;
        if (emg_mujoco_read(k->set, k->index[i], &r, NULL) != EMG_OK)
            return emg_fail(err, EMG_ERR_NONFINITE, "state",
                            "%s: gyro %d's state is not finite at t = %.17g s (step h = %.17g s too large?)",
                            self->name, k->first + i, d->time, h);
    }
    return emg_fail(err, EMG_ERR_NONFINITE, "state",
                    "%s: the gyros' state overflows at t = %.17g s (step h = %.17g s too large?)", self->name, d->time,
                    h);
}

static emg_status mujoco_step(void *instance, double h, emg_error *err)
{
    mujoco_instance *self = instance;
    if (!(h > 0.0) || !isfinite(h))
        return emg_fail(err, EMG_ERR_INVALID, "h", "%s: step h = %g s must be finite and > 0", self->name, h);
    for (int c = 0; c < self->chunk_count; ++c) {
        long evals = 0;
        emg_status st = chunk_step(self, &self->chunks[c], h, &evals, err);
        if (st != EMG_OK) return st;
        self->stats.torque_evals += evals * self->chunks[c].count;
    }
    self->stats.steps += 1;
    return EMG_OK;
}

static emg_status mujoco_read(void *instance, int gyro, emg_state *state_out, emg_error *err)
{
    mujoco_instance *self = instance;
    if (gyro < 0 || gyro >= self->gyro_count)
        return emg_fail(err, EMG_ERR_INVALID, "gyro", "%s: gyro index %d is out of range [0, %d)", self->name, gyro,
                        self->gyro_count);
    const mujoco_chunk *k = &self->chunks[gyro / MUJOCO_GYROS_PER_MODEL];
    emg_mujoco_reading r;
    emg_status st = emg_mujoco_read(k->set, k->index[gyro - k->first], &r, err);
    if (st != EMG_OK) return st;
    *state_out = r.state;
    return EMG_OK;
}

/* The first model's step-size warning that there is (they differ only in
 * which gyro is their fastest). */
static const char *mujoco_warning(void *instance)
{
    const mujoco_instance *self = instance;
    for (int c = 0; c < self->chunk_count; ++c) {
        const char *w = emg_mujoco_warning(self->chunks[c].set);
        if (w) return w;
    }
    return NULL;
}

static void mujoco_stats(void *instance, emg_engine_stats *stats_out)
{
    *stats_out = ((mujoco_instance *)instance)->stats;
}

/* The hooks the three MuJoCo engines share. */
#define MUJOCO_ENGINE_COMMON                                                                                           \
    .step = mujoco_step, .read = mujoco_read, .stats = mujoco_stats, .warning = mujoco_warning,                        \
    .destroy = mujoco_destroy, .setup_work = mujoco_setup_work

const emg_engine emg_engine_mujoco_euler = {
    .name = "mujoco-euler",
    .description = "MuJoCo mj_step, semi-implicit Euler (first order), ball joint at the fixed point, emgyro forces",
    .create = mujoco_euler_create,
    MUJOCO_ENGINE_COMMON,
    .relative_cost = 8.3,
};

const emg_engine emg_engine_mujoco_implicit = {
    .name = "mujoco-implicit",
    .description = "MuJoCo mj_step, implicit in velocity (first order), ball joint at the fixed point, emgyro forces",
    .create = mujoco_implicit_create,
    MUJOCO_ENGINE_COMMON,
    .relative_cost = 17.9,
};

const emg_engine emg_engine_mujoco_rk4 = {
    .name = "mujoco-rk4",
    .description = "MuJoCo mj_step, RK4 (forces at every stage; order measured in docs/mujoco.md), ball joint, "
                   "emgyro forces",
    .create = mujoco_rk4_create,
    MUJOCO_ENGINE_COMMON,
    .relative_cost = 30.0,
};
