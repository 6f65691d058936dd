/* The MuJoCo adapter's model builder (emg_mujoco_build): the paper's gyros
 * as MJCF, written to a virtual file system and compiled headless. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "emgyro/emgyro.h"
#include "emgyro/mujoco.h"
#include "internal.h"

/* Name of the MJCF file inside the virtual file system. */
#define MJCF_NAME "emgyro_gyros.xml"

emg_status emg_mujoco_validate_model(const emg_model *model, const char *fn, const char *prefix, emg_error *err)
{
    emg_status st = emg_model_validate(&model->def, err);
    if (st == EMG_OK) return EMG_OK;
    return emg_error_prefix(err, st, prefix, "%s: invalid model: ", fn);
}

emg_mujoco_build_def emg_mujoco_build_def_default(void)
{
    emg_mujoco_build_def def;
    memset(&def, 0, sizeof def);
    def.integrator = mjINT_EULER;
    def.timestep = 1e-3;
    return def;
}

const char *emg_mujoco_integrator_name(mjtIntegrator integrator)
{
    switch (integrator) {
    case mjINT_EULER: return "Euler";
    case mjINT_RK4: return "RK4";
    case mjINT_IMPLICIT: return "implicit";
    default: return NULL;
    }
}

/* A growing text buffer. */
typedef struct text {
    char *buf;
    size_t len, cap;
    int failed;
} text;

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static void
text_add(text *t, const char *fmt, ...)
{
    if (t->failed) return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int n = vsnprintf(t->buf + t->len, t->cap - t->len, fmt, ap);
        va_end(ap);
        if (n < 0) {
            t->failed = 1;
            return;
        }
        if ((size_t)n < t->cap - t->len) {
            t->len += (size_t)n;
            return;
        }
        size_t cap = 2 * t->cap + (size_t)n + 1;
        char *grown = realloc(t->buf, cap);
        if (!grown) {
            t->failed = 1;
            return;
        }
        t->buf = grown;
        t->cap = cap;
    }
}

static int vec3_finite(const double v[3]) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }

static emg_status check_gyro(const emg_mujoco_build_gyro *g, int i, emg_error *err)
{
    char prefix[32];
    snprintf(prefix, sizeof prefix, "gyros[%d].model", i);
    if (!g->model) return emg_fail(err, EMG_ERR_INVALID, prefix, "emg_mujoco_build: gyro %d's model is NULL", i);
    snprintf(prefix, sizeof prefix, "gyros[%d].model.", i);
    emg_status st = emg_mujoco_validate_model(g->model, "emg_mujoco_build", prefix, err);
    if (st != EMG_OK) return st;
    char field[48];
    double q[4];
    memcpy(q, g->state0.q, sizeof q);
    if (!(isfinite(q[0]) && vec3_finite(q + 1)) || emg_quat_normalize(q) < 1e-12) {
        snprintf(field, sizeof field, "gyros[%d].state0.q", i);
        return emg_fail(err, EMG_ERR_INVALID, field,
                        "emg_mujoco_build: gyro %d's state0.q = (%g, %g, %g, %g) is not a "
                        "finite non-zero quaternion",
                        i, q[0], q[1], q[2], q[3]);
    }
    if (!vec3_finite(g->state0.w_body) || !isfinite(g->state0.t)) {
        snprintf(field, sizeof field, "gyros[%d].state0.w_body", i);
        return emg_fail(err, EMG_ERR_INVALID, field, "emg_mujoco_build: gyro %d's state0.w_body or t is not finite", i);
    }
    if (!vec3_finite(g->fixed_point_world)) {
        snprintf(field, sizeof field, "gyros[%d].fixed_point_world", i);
        return emg_fail(err, EMG_ERR_INVALID, field, "emg_mujoco_build: gyro %d's fixed_point_world is not finite", i);
    }
    if (g->fixed != 0 && g->fixed != 1) {
        snprintf(field, sizeof field, "gyros[%d].fixed", i);
        return emg_fail(err, EMG_ERR_INVALID, field, "emg_mujoco_build: gyro %d's fixed = %d must be 0 or 1", i,
                        g->fixed);
    }
    return EMG_OK;
}

/* The MJCF of def (gravity gz along Z) into t. The model has no geom,
 * equality, limit, friction loss, tendon, sensor or actuator, so MuJoCo's
 * collision, constraint, sensor and actuation stages could only compute
 * nothing: the <flag> line turns them off (EMG_MUJOCO_BUILD_DISABLEFLAGS;
 * in MuJoCo 2.2 each such stage only returns earlier, the state it leaves is
 * the same). */
static void write_mjcf(const emg_mujoco_build_def *def, double gz, text *t)
{
    /* with a stack size: no room for constraint rows or contacts either,
     * which this model cannot have (MuJoCo's defaults, 500 and 100, take
     * about 2 MB an mjData); without, MuJoCo's sizes (its automatic stack
     * depends on them) */
    text_add(t, "<mujoco model=\"emgyro\">\n");
    if (def->nstack > 0) text_add(t, "  <size njmax=\"0\" nconmax=\"0\" nstack=\"%d\"/>\n", def->nstack);
    text_add(t,
             "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
             "  <option timestep=\"%.17g\" integrator=\"%s\" gravity=\"0 0 %.17g\">\n"
             "    <flag contact=\"disable\" constraint=\"disable\" sensor=\"disable\" actuation=\"disable\"/>\n"
             "  </option>\n  <worldbody>\n",
             def->timestep, emg_mujoco_integrator_name(def->integrator), gz);
    for (int i = 0; i < def->gyro_count; ++i) {
        const emg_mujoco_build_gyro *g = &def->gyros[i];
        const emg_model_def *md = &g->model->def;
        double zg = md->com_offset, a_cm = md->A - md->mass * zg * zg;
        const double *o = g->fixed_point_world;
        text_add(t, "    <body name=\"gyro%d\" pos=\"%.17g %.17g %.17g\">\n", i, o[0], o[1], o[2]);
        if (g->fixed) text_add(t, "      <joint name=\"gyro%d_joint\" type=\"ball\" pos=\"0 0 0\"/>\n", i);
        else text_add(t, "      <freejoint name=\"gyro%d_joint\"/>\n", i);
        text_add(t,
                 "      <inertial pos=\"0 0 %.17g\" mass=\"%.17g\" diaginertia=\"%.17g %.17g %.17g\"/>\n"
                 "    </body>\n",
                 zg, md->mass, a_cm, a_cm, md->C);
    }
    text_add(t, "  </worldbody>\n</mujoco>\n");
}

/* Compile the MJCF text through a VFS. Returns the model or NULL with MuJoCo's message in msg. */
static mjModel *compile_mjcf(const text *t, char *msg, int msg_size)
{
    mjVFS *vfs = malloc(sizeof *vfs); /* about 2 MB in MuJoCo 2.2: not on the stack */
    if (!vfs) {
        snprintf(msg, (size_t)msg_size, "out of memory for the virtual file system");
        return NULL;
    }
    mj_defaultVFS(vfs);
    mjModel *m = NULL;
    if (mj_makeEmptyFileVFS(vfs, MJCF_NAME, (int)t->len) != 0) {
        snprintf(msg, (size_t)msg_size, "the virtual file system refused a %zu-byte file", t->len);
    } else {
        int i = mj_findFileVFS(vfs, MJCF_NAME);
        memcpy(vfs->filedata[i], t->buf, t->len);
        m = mj_loadXML(MJCF_NAME, vfs, msg, msg_size);
    }
    mj_deleteVFS(vfs);
    free(vfs);
    return m;
}

emg_status emg_mujoco_build(const emg_mujoco_build_def *def, mjModel **model_out, mjData **data_out, int *body_ids_out,
                            emg_error *err)
{
    if (model_out) *model_out = NULL;
    if (data_out) *data_out = NULL;
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "emg_mujoco_build: the build definition is NULL");
    if (!model_out || !data_out)
        return emg_fail(err, EMG_ERR_INVALID, model_out ? "data_out" : "model_out", "emg_mujoco_build: %s is NULL",
                        model_out ? "data_out" : "model_out");
    if (def->gyro_count < 1 || !def->gyros)
        return emg_fail(err, EMG_ERR_INVALID, "gyro_count",
                        "emg_mujoco_build: gyro_count = %d with gyros %s; need at "
                        "least 1 gyro",
                        def->gyro_count, def->gyros ? "set" : "NULL");
    if (!emg_mujoco_integrator_name(def->integrator))
        return emg_fail(err, EMG_ERR_INVALID, "integrator",
                        "emg_mujoco_build: integrator = %d is not mjINT_EULER (%d), "
                        "mjINT_RK4 (%d) or mjINT_IMPLICIT (%d)",
                        (int)def->integrator, mjINT_EULER, mjINT_RK4, mjINT_IMPLICIT);
    if (!(def->timestep > 0.0) || !isfinite(def->timestep))
        return emg_fail(err, EMG_ERR_INVALID, "timestep", "emg_mujoco_build: timestep = %g s must be finite and > 0",
                        def->timestep);
    if (def->nstack < 0)
        return emg_fail(err, EMG_ERR_INVALID, "nstack", "emg_mujoco_build: nstack = %d must be >= 0 (0: MuJoCo's own)",
                        def->nstack);
    emg_status st = emg_mujoco_check_build(err);
    if (st != EMG_OK) return st;
    for (int i = 0; i < def->gyro_count; ++i) {
        st = check_gyro(&def->gyros[i], i, err);
        if (st != EMG_OK) return st;
    }
    double g0 = def->gyros[0].model->def.gravity;
    int same_g = 1;
    for (int i = 1; i < def->gyro_count; ++i)
        if (def->gyros[i].model->def.gravity != g0) same_g = 0;
    text t = {NULL, 0, 0, 0};
    write_mjcf(def, same_g ? -g0 : 0.0, &t);
    if (t.failed) {
        free(t.buf);
        return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_mujoco_build: out of memory writing the MJCF of %d gyros",
                        def->gyro_count);
    }
    char msg[400] = "";
    mjModel *m = compile_mjcf(&t, msg, (int)sizeof msg);
    free(t.buf);
    if (!m) return emg_fail(err, EMG_ERR_PARSE, "mjcf", "emg_mujoco_build: MuJoCo refused the model: %s", msg);
    mjData *d = mj_makeData(m);
    if (!d) {
        mj_deleteModel(m);
        return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_mujoco_build: mj_makeData failed");
    }
    for (int i = 0; i < def->gyro_count; ++i) {
        const emg_mujoco_build_gyro *g = &def->gyros[i];
        char name[32];
        snprintf(name, sizeof name, "gyro%d", i);
        int b = mj_name2id(m, mjOBJ_BODY, name);
        int j = m->body_jntadr[b];
        mjtNum *qp = d->qpos + m->jnt_qposadr[j], *qv = d->qvel + m->jnt_dofadr[j];
        double q[4];
        memcpy(q, g->state0.q, sizeof q);
        emg_quat_normalize(q);
        if (g->fixed) {
            for (int k = 0; k < 4; ++k) qp[k] = q[k];
            for (int k = 0; k < 3; ++k) qv[k] = g->state0.w_body[k];
        } else {
            for (int k = 0; k < 3; ++k) {
                qp[k] = g->fixed_point_world[k];
                qv[k] = 0.0;
                qv[3 + k] = g->state0.w_body[k];
            }
            for (int k = 0; k < 4; ++k) qp[3 + k] = q[k];
        }
        if (body_ids_out) body_ids_out[i] = b;
    }
    d->time = def->gyros[0].state0.t;
    mj_forward(m, d);
    *model_out = m;
    *data_out = d;
    return EMG_OK;
}
