/* Shared helpers for the MuJoCo tests (header-only): load a shipped scene,
 * run an engine of the registry on it, and measure it against the core's
 * RK4 with a fine step (the truth), as the maximum over the run of the
 * world-frame symmetry axis error |R e_z - R_true e_z| and of the body
 * angular velocity error |w_body - w_true| [rad/s] (docs/physics.md);
 * a reference gyro and MJCF text for the adapter's own-model tests. */
#ifndef MJ_FIXTURE_H
#define MJ_FIXTURE_H

#include <stdlib.h>
#include <string.h>
#include "emg_test.h"
#include "emgyro/emgyro.h"
#include "emgyro/engine.h"
#include "emgyro/mujoco.h"
#include "emgyro/scene.h"

/* Load scenes/<name>.json into *scene (fails the test on error). */
static inline void mj_load_scene(const char *name, emg_scene *scene)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s.json", EMGYRO_SCENES_DIR, name);
    emg_error err;
    emg_status st = emg_scene_load_file(path, scene, &err);
    if (st != EMG_OK) fail_msg("loading %s: %s", path, err.message);
}

/* The truth of gyro 0 sampled every `dt_sample` [s] from 0 to t_end: n samples. */
typedef struct mj_truth {
    long n;
    double dt_sample;
    emg_state *s;
} mj_truth;

static inline void mj_truth_make(const emg_scene *scene, double t_end, double dt_sample, int substeps, mj_truth *tr)
{
    tr->dt_sample = dt_sample;
    tr->n = lround(t_end / dt_sample) + 1;
    tr->s = calloc((size_t)tr->n, sizeof *tr->s);
    assert_non_null(tr->s);
    emg_state st = scene->gyros[0].state0;
    tr->s[0] = st;
    for (long i = 1; i < tr->n; ++i) {
        assert_int_equal(emg_rk4_integrate(&scene->gyros[0].model, &st, dt_sample / substeps, substeps, NULL), EMG_OK);
        tr->s[i] = st;
    }
}

static inline void mj_truth_free(mj_truth *tr)
{
    free(tr->s);
    tr->s = NULL;
}

/* Errors of one run. */
typedef struct mj_error {
    double axis; /* max |R e_z - R_true e_z| */
    double w;    /* rad/s: max |w_body - w_true| */
} mj_error;

static inline mj_error mj_state_error(const emg_state *a, const emg_state *b)
{
    double ez[3] = {0.0, 0.0, 1.0}, za[3], zb[3], d2 = 0.0, w2 = 0.0;
    emg_quat_rotate(a->q, ez, za);
    emg_quat_rotate(b->q, ez, zb);
    for (int k = 0; k < 3; ++k) {
        d2 += (za[k] - zb[k]) * (za[k] - zb[k]);
        w2 += (a->w_body[k] - b->w_body[k]) * (a->w_body[k] - b->w_body[k]);
    }
    mj_error e = {sqrt(d2), sqrt(w2)};
    return e;
}

/* Called after each step of mj_engine_error (may be NULL). */
typedef void mj_step_hook(void *instance, void *ctx);

/* Run engine `eng` on gyro `gyro` of `scene` with step h (a multiple of
 * the truth's sampling step, or the reverse) to the truth's end and return
 * its errors at the truth's samples. */
static inline mj_error mj_engine_error_gyro(const emg_engine *eng, const emg_scene *scene, int gyro, const mj_truth *tr,
                                            double h, mj_step_hook *hook, void *ctx)
{
    void *inst = NULL;
    emg_error err;
    emg_status st = eng->create(scene, &inst, &err);
    if (st != EMG_OK) fail_msg("%s create: %s", eng->name, err.message);
    long per = lround(tr->dt_sample / h);
    assert_true(per >= 1);
    long steps = (tr->n - 1) * per;
    mj_error worst = {0.0, 0.0};
    for (long k = 1; k <= steps; ++k) {
        st = eng->step(inst, h, &err);
        if (st != EMG_OK) fail_msg("%s step %ld at h = %g: %s", eng->name, k, h, err.message);
        if (hook) hook(inst, ctx);
        if (k % per) continue;
        emg_state s;
        assert_int_equal(eng->read(inst, gyro, &s, &err), EMG_OK);
        mj_error e = mj_state_error(&s, &tr->s[k / per]);
        if (e.axis > worst.axis) worst.axis = e.axis;
        if (e.w > worst.w) worst.w = e.w;
    }
    eng->destroy(inst);
    return worst;
}

static inline mj_error mj_engine_error(const emg_engine *eng, const emg_scene *scene, const mj_truth *tr, double h)
{
    return mj_engine_error_gyro(eng, scene, 0, tr, h, NULL, NULL);
}

/* The engine called `name` (fails the test if it is not built in). */
static inline const emg_engine *mj_engine(const char *name)
{
    const emg_engine *e = emg_engine_find(name);
    if (!e) fail_msg("engine %s is not built in", name);
    return e;
}

/* The gyro the MJCF tests attach: A = 1, C = 1.3 kg m^2, m = 1 kg,
 * z_G = 0.4 m (so the body's inertia about the centre of mass is
 * (0.84, 0.84, 1.3)), charge 1 C at 0.2 m, B = 1 T along Z, g = 9.81. */
static inline void mj_reference_model(emg_model *model)
{
    emg_model_def def = emg_model_def_default();
    def.A = 1.0;
    def.C = 1.3;
    def.mass = 1.0;
    def.com_offset = 0.4;
    def.charge = 1.0;
    def.charge_offset = 0.2;
    def.field_world[2] = 1.0;
    assert_int_equal(emg_model_init(model, &def, NULL), EMG_OK);
}

/* Compile MJCF text through a VFS (fails the test if MuJoCo refuses it). */
static inline mjModel *mj_load_mjcf(const char *xml)
{
    mjVFS *vfs = malloc(sizeof *vfs);
    assert_non_null(vfs);
    mj_defaultVFS(vfs);
    assert_int_equal(mj_makeEmptyFileVFS(vfs, "t.xml", (int)strlen(xml)), 0);
    /* NOLINTNEXTLINE(bugprone-not-null-terminated-result): a VFS file holds its bytes, not a C string */
    memcpy(vfs->filedata[mj_findFileVFS(vfs, "t.xml")], xml, strlen(xml));
    char msg[300] = "";
    mjModel *m = mj_loadXML("t.xml", vfs, msg, (int)sizeof msg);
    mj_deleteVFS(vfs);
    free(vfs);
    if (!m) fail_msg("MJCF refused: %s", msg);
    return m;
}

#endif
