/* The MuJoCo adapter's any-body path (emgyro/mujoco_body.h): the body def
 * from the model, attach with its checks, and the dispatcher's part for
 * attached bodies (the loads' J^T f by the ancestor dofs). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "emgyro/emgyro.h"
#include "emgyro/mujoco_body.h"
#include "internal.h"

/* emg_mujoco_body_def.guard's value (a zeroed or uninitialised def is unlikely to hold it). */
#define MJ_BODY_DEF_GUARD 0x6d6a6264

/* Body b's name for messages ("(unnamed)" when it has none). */
static const char *body_name(const mjModel *m, int b)
{
    const char *name = mj_id2name(m, mjOBJ_BODY, b);
    return name && name[0] ? name : "(unnamed)";
}

emg_mujoco_body_def emg_mujoco_body_def_default(void)
{
    emg_mujoco_body_def def;
    memset(&def, 0, sizeof def);
    def.body_id = -1;
    def.guard = MJ_BODY_DEF_GUARD;
    return def;
}

/* MuJoCo's gravity vector as it acts on the bodies [m/s^2, world]. */
static void model_gravity(const mjModel *m, double g[3])
{
    int on = !(m->opt.disableflags & mjDSBL_GRAVITY);
    for (int k = 0; k < 3; ++k) g[k] = on ? m->opt.gravity[k] : 0.0;
}

emg_status emg_mujoco_body_def_from_body(const mjModel *m, int body_id, emg_body_def *def, emg_error *err)
{
    const char *fn = "emg_mujoco_body_def_from_body";
    if (!m) return emg_fail(err, EMG_ERR_INVALID, "m", "%s: the mjModel is NULL", fn);
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "%s: the body def is NULL", fn);
    if (body_id < 1 || body_id >= m->nbody)
        return emg_fail(err, EMG_ERR_INVALID, "body_id",
                        "%s: body_id = %d is out of range [1, %d) (0 is the world body, which nothing moves)", fn,
                        body_id, m->nbody);
    double mass = m->body_mass[body_id];
    if (!(mass > 0.0))
        return emg_fail(err, EMG_ERR_INVALID, "body_mass",
                        "%s: body \"%s\" (id %d) has mass %g kg; the effects need a body with mass > 0", fn,
                        body_name(m, body_id), body_id, mass);
    def->mass = mass;
    mjtNum axes[9];
    mju_quat2Mat(axes, m->body_iquat + 4 * body_id);
    for (int k = 0; k < 9; ++k) def->principal_axes_body[k] = axes[k];
    for (int k = 0; k < 3; ++k) {
        def->principal_moments[k] = m->body_inertia[3 * body_id + k];
        def->com_body[k] = m->body_ipos[3 * body_id + k];
    }
    model_gravity(m, def->gravity_world);
    def->engine_applies_weight = 1;
    emg_error_clear(err);
    return EMG_OK;
}

/* The body def->body_id names, or the one named def->body_name: *b_out, or a refusal. */
static emg_status resolve_body(const mjModel *m, const emg_mujoco_body_def *def, int *b_out, emg_error *err)
{
    const char *fn = "emg_mujoco_attach_body";
    int b = def->body_id;
    if (b == -1) {
        if (!def->body_name)
            return emg_fail(err, EMG_ERR_INVALID, "body_name",
                            "%s: body_id is -1 and body_name is NULL; give the body's id or its name", fn);
        b = mj_name2id(m, mjOBJ_BODY, def->body_name);
        if (b < 0)
            return emg_fail(err, EMG_ERR_INVALID, "body_name", "%s: the model has no body named \"%s\"", fn,
                            def->body_name);
    }
    if (b < 0 || b >= m->nbody)
        return emg_fail(err, EMG_ERR_INVALID, "body_id", "%s: body_id = %d is out of range [1, %d) (or -1: by name)",
                        fn, b, m->nbody);
    if (b == 0)
        return emg_fail(err, EMG_ERR_INVALID, "body_id",
                        "%s: body 0 (\"%s\") is the world body; nothing moves it (allowed: a body id in [1, %d))", fn,
                        body_name(m, 0), m->nbody);
    *b_out = b;
    return EMG_OK;
}

/* What MuJoCo lets a force move: not a mocap body, some dof in the body or
 * an ancestor, passive forces on. *last_dof_out: the dof the walk starts at. */
static emg_status check_movable(const mjModel *m, int b, int *last_dof_out, emg_error *err)
{
    const char *fn = "emg_mujoco_attach_body";
    if (m->body_mocapid[b] >= 0)
        return emg_fail(err, EMG_ERR_INVALID, "body_mocapid",
                        "%s: body \"%s\" (id %d) is mocap body %d: MuJoCo sets its pose from mocap_pos/mocap_quat "
                        "and a force does nothing to it (allowed: body_mocapid = -1)",
                        fn, body_name(m, b), b, m->body_mocapid[b]);
    int a = b;
    while (a > 0 && m->body_dofnum[a] == 0) a = m->body_parentid[a];
    if (a == 0)
        return emg_fail(err, EMG_ERR_INVALID, "body_weldid",
                        "%s: body \"%s\" (id %d) has no joint and neither has any body between it and the world "
                        "(body_weldid = %d): it is welded to the world and a force cannot move it (allowed: a "
                        "body with a joint in itself or an ancestor)",
                        fn, body_name(m, b), b, m->body_weldid[b]);
    if (m->opt.disableflags & mjDSBL_PASSIVE)
        return emg_fail(err, EMG_ERR_INVALID, "opt.disableflags",
                        "%s: body \"%s\": the model disables passive forces (mjDSBL_PASSIVE), so MuJoCo never "
                        "calls mjcb_passive and the loads would be dropped (allowed: passive forces on)",
                        fn, body_name(m, b));
    *last_dof_out = m->body_dofadr[a] + m->body_dofnum[a] - 1;
    return EMG_OK;
}

static int differ_tol(double a, double b, double scale, double tol) { return !(fabs(a - b) <= tol * scale); }

static int differ(double a, double b, double scale) { return differ_tol(a, b, scale, EMG_MUJOCO_BODY_MATCH_TOL); }

static double max3(const double v[3]) { return fmax(fmax(fabs(v[0]), fabs(v[1])), fabs(v[2])); }

/* 1 if the vectors a and b differ beyond the tolerance of `scale`. */
static int differ3(const double a[3], const double b[3], double scale)
{
    return differ(a[0], b[0], scale) || differ(a[1], b[1], scale) || differ(a[2], b[2], scale);
}

/* The three moments in increasing order. */
static void sorted3(const double v[3], double out[3])
{
    double a = fmin(v[0], v[1]), b = fmax(v[0], v[1]);
    out[0] = fmin(a, v[2]);
    out[2] = fmax(b, v[2]);
    out[1] = v[0] + v[1] + v[2] - out[0] - out[2];
}

/* The inertia of the user's def against the model's (as tensors: moments and axes are not unique). */
static emg_status check_inertia(const mjModel *m, int b, const emg_body_def *user, const emg_body_def *eng,
                                emg_error *err)
{
    double tu[9], te[9], su[3], se[3], scale = max3(eng->principal_moments);
    emg_body_def_inertia_tensor(user, tu);
    emg_body_def_inertia_tensor(eng, te);
    int bad = 0;
    for (int k = 0; k < 9; ++k) bad |= differ(tu[k], te[k], scale);
    if (!bad) return EMG_OK;
    sorted3(user->principal_moments, su);
    sorted3(eng->principal_moments, se);
    const double *u = user->principal_moments, *e = eng->principal_moments;
    if (differ3(su, se, scale))
        return emg_fail(err, EMG_ERR_INVALID, "body.principal_moments",
                        "emg_mujoco_attach_body: body \"%s\" (id %d): principal_moments (%.12g, %.12g, %.12g) kg m^2 "
                        "but the model's body_inertia is (%.12g, %.12g, %.12g) (relative %g; use "
                        "emg_mujoco_body_def_from_body)",
                        body_name(m, b), b, u[0], u[1], u[2], e[0], e[1], e[2], EMG_MUJOCO_BODY_MATCH_TOL);
    const double *ue = user->principal_axes_body, *ee = eng->principal_axes_body;
    return emg_fail(err, EMG_ERR_INVALID, "body.principal_axes_body",
                    "emg_mujoco_attach_body: body \"%s\" (id %d): principal_axes_body (%.9g %.9g %.9g; %.9g %.9g "
                    "%.9g; %.9g %.9g %.9g) give another inertia tensor than the model's body_iquat (%.9g %.9g %.9g; "
                    "%.9g %.9g %.9g; %.9g %.9g %.9g) (relative %g; use emg_mujoco_body_def_from_body)",
                    body_name(m, b), b, ue[0], ue[1], ue[2], ue[3], ue[4], ue[5], ue[6], ue[7], ue[8], ee[0], ee[1],
                    ee[2], ee[3], ee[4], ee[5], ee[6], ee[7], ee[8], EMG_MUJOCO_BODY_MATCH_TOL);
}

/* The user's engine-known fields against the model's (emg_mujoco_body_def_from_body). */
static emg_status check_engine_fields(const mjModel *m, int b, const emg_body_def *user, emg_error *err)
{
    const char *fn = "emg_mujoco_attach_body", *name = body_name(m, b);
    emg_body_def eng = emg_body_def_default();
    emg_status st = emg_mujoco_body_def_from_body(m, b, &eng, err);
    if (st != EMG_OK) return st;
    if (differ(user->mass, eng.mass, eng.mass))
        return emg_fail(err, EMG_ERR_INVALID, "body.mass",
                        "%s: body \"%s\" (id %d): mass %.12g kg but the model's body_mass is %.12g (relative %g)", fn,
                        name, b, user->mass, eng.mass, EMG_MUJOCO_BODY_MATCH_TOL);
    st = check_inertia(m, b, user, &eng, err);
    if (st != EMG_OK) return st;
    double length = max3(eng.com_body) + sqrt(max3(eng.principal_moments) / eng.mass);
    const double *cu = user->com_body, *ce = eng.com_body;
    if (differ3(cu, ce, length))
        return emg_fail(err, EMG_ERR_INVALID, "body.com_body",
                        "%s: body \"%s\" (id %d): com_body (%.12g, %.12g, %.12g) m but the model's body_ipos is "
                        "(%.12g, %.12g, %.12g) (relative %g)",
                        fn, name, b, cu[0], cu[1], cu[2], ce[0], ce[1], ce[2], EMG_MUJOCO_BODY_MATCH_TOL);
    double g_scale = max3(eng.gravity_world);
    const double *gu = user->gravity_world, *ge = eng.gravity_world;
    if (!user->engine_applies_weight) {
        if (g_scale == 0.0) return EMG_OK; /* MuJoCo applies none: the dispatcher adds the def's weight */
        return emg_fail(err, EMG_ERR_INVALID, "body.engine_applies_weight",
                        "%s: body \"%s\" (id %d): engine_applies_weight = 0 but MuJoCo's gravity (%.12g, %.12g, "
                        "%.12g) m/s^2 is on: the weight would count twice (allowed: 1, or 0 with opt.gravity zero or "
                        "mjDSBL_GRAVITY)",
                        fn, name, b, ge[0], ge[1], ge[2]);
    }
    int g_bad = 0;
    for (int k = 0; k < 3; ++k) g_bad |= differ_tol(gu[k], ge[k], g_scale, EMG_GRAVITY_REL_TOL);
    if (g_scale == 0.0 ? max3(gu) != 0.0 : g_bad)
        return emg_fail(err, EMG_ERR_INVALID, "body.gravity_world",
                        "%s: body \"%s\" (id %d): gravity_world (%.12g, %.12g, %.12g) m/s^2 but MuJoCo applies "
                        "(%.12g, %.12g, %.12g) (opt.gravity%s; relative %g)",
                        fn, name, b, gu[0], gu[1], gu[2], ge[0], ge[1], ge[2],
                        m->opt.disableflags & mjDSBL_GRAVITY ? ", disabled by mjDSBL_GRAVITY" : "",
                        EMG_GRAVITY_REL_TOL);
    return EMG_OK;
}

/* Every check of attach that needs no lock: *b_out the body, *last_dof_out where the walk starts. */
static emg_status check_def(const emg_mujoco_gyros *set, const emg_mujoco_body_def *def, int *b_out, int *last_dof_out,
                            emg_error *err)
{
    const char *fn = "emg_mujoco_attach_body";
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "%s: the set is NULL", fn);
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "%s: the attach definition is NULL", fn);
    if (def->guard != MJ_BODY_DEF_GUARD)
        return emg_fail(err, EMG_ERR_INVALID, "def",
                        "%s: the definition was not made by emg_mujoco_body_def_default() (start from it, then "
                        "change the fields you need)",
                        fn);
    if (!def->body) return emg_fail(err, EMG_ERR_INVALID, "body", "%s: the body def is NULL", fn);
    const mjModel *m = set->m;
    emg_status st = resolve_body(m, def, b_out, err);
    if (st != EMG_OK) return st;
    st = check_movable(m, *b_out, last_dof_out, err);
    if (st != EMG_OK) return st;
    st = emg_body_validate(def->body, err);
    if (st != EMG_OK)
        return emg_error_prefix(err, st, "body.", "%s: body \"%s\" (id %d): ", fn, body_name(m, *b_out), *b_out);
    return check_engine_fields(m, *b_out, def->body, err);
}

emg_status emg_mujoco_attach_body(emg_mujoco_gyros *set, const emg_mujoco_body_def *def, int *index_out, emg_error *err)
{
    int b = -1, last_dof = -1;
    emg_status st = check_def(set, def, &b, &last_dof, err);
    if (st != EMG_OK) return st;
    emg_body body;
    st = emg_body_init(&body, def->body, err);
    if (st != EMG_OK) return emg_error_prefix(err, st, "body.", "emg_mujoco_attach_body: ");
    if (set->body_count == set->body_capacity) {
        int cap = set->body_capacity ? 2 * set->body_capacity : 4;
        mj_body *grown = realloc(set->bodies, (size_t)cap * sizeof *grown);
        if (!grown)
            return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_mujoco_attach_body: out of memory for %d bodies", cap);
        set->bodies = grown;
        set->body_capacity = cap;
    }
    mj_priv_lock();
    st = mj_priv_body_taken(set, b, "emg_mujoco_attach_body", err);
    if (st == EMG_OK && !mj_priv_registry_insert(set->d, b, set, MJ_BODY_INDEX(set->body_count)))
        st = emg_fail(err, EMG_ERR_NOMEM, NULL,
                      "emg_mujoco_attach_body: out of memory for the table of attached bodies");
    mj_priv_unlock();
    if (st != EMG_OK) return st;
    mj_body *mb = &set->bodies[set->body_count];
    mb->body = body;
    mb->body_id = b;
    mb->last_dof = last_dof;
    mb->root_id = set->m->body_rootid[b];
    if (index_out) *index_out = set->body_count;
    set->body_count += 1;
    emg_error_clear(err);
    return EMG_OK;
}

int emg_mujoco_body_count(const emg_mujoco_gyros *set) { return set ? set->body_count : 0; }

/* The loads of attached body mb at d's state (pose from xpos/xquat, velocity by mj_objectVelocity). */
static emg_status body_loads(const mjModel *m, const mjData *d, const mj_body *mb, emg_body_loads *loads,
                             emg_error *err)
{
    int b = mb->body_id;
    emg_body_pose pose;
    mjtNum vel[6]; /* [angular; linear] at xpos, world axes */
    mj_objectVelocity(m, d, mjOBJ_XBODY, b, vel, 0);
    pose.t = d->time;
    for (int k = 0; k < 3; ++k) {
        pose.origin_world[k] = d->xpos[3 * b + k];
        pose.w_world[k] = vel[k];
        pose.v_origin_world[k] = vel[3 + k];
    }
    for (int k = 0; k < 4; ++k) pose.q[k] = d->xquat[4 * b + k];
    return emg_body_loads_all(&mb->body, &pose, loads, err);
}

/* Add J^T f of the force at G and the couple about G to qfrc_passive, by the
 * ancestor dofs: qfrc[j] += cdof_ang . (couple + (G - c) x F) + cdof_lin . F,
 * c = subtree_com of the body's root (where MuJoCo expresses cdof). */
static void add_generalized(const mjModel *m, mjData *d, const mj_body *mb, const emg_body_loads *loads)
{
    const mjtNum *c = d->subtree_com + 3 * mb->root_id;
    const double *f = loads->force_world;
    double r[3] = {loads->com_world[0] - c[0], loads->com_world[1] - c[1], loads->com_world[2] - c[2]}, rxf[3];
    emg_vec3_cross(r, f, rxf);
    double tau[3] = {loads->couple_world[0] + rxf[0], loads->couple_world[1] + rxf[1], loads->couple_world[2] + rxf[2]};
    for (int j = mb->last_dof; j >= 0; j = m->dof_parentid[j]) {
        const mjtNum *cd = d->cdof + 6 * j;
        d->qfrc_passive[j] += cd[0] * tau[0] + cd[1] * tau[1] + cd[2] * tau[2] + cd[3] * f[0] + cd[4] * f[1] +
            cd[5] * f[2];
    }
}

void mj_priv_bodies_apply(emg_mujoco_gyros *set, mjData *d)
{
    const mjModel *m = set->m;
    for (int i = 0; i < set->body_count; ++i) {
        const mj_body *mb = &set->bodies[i];
        emg_body_loads loads;
        emg_error why;
        if (body_loads(m, d, mb, &loads, &why) == EMG_OK) {
            add_generalized(m, d, mb, &loads);
        } else if (set->pending.status == EMG_OK) {
            emg_fail(&set->pending, EMG_ERR_NONFINITE, "bodies",
                     "emgyro MuJoCo dispatcher: attached body %d (\"%s\", id %d) at t = %.17g s: %s (field %s); "
                     "its loads were not added",
                     i, body_name(m, mb->body_id), mb->body_id, d->time, why.message, why.field);
        }
    }
}
