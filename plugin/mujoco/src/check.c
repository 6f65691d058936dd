/* The MuJoCo adapter's checks of a body against a gyro's model: what
 * emg_mujoco_attach requires of the body, its joint and the model's
 * options (mj_priv_check_body), and emg_mujoco_model_def_from_body. */
#include <math.h>
#include "emgyro/emgyro.h"
#include "emgyro/mujoco.h"
#include "internal.h"

/* The body's mass and the gravity against the model's: emgyro/tolerance.h. */
#define MASS_REL_TOL EMG_MASS_REL_TOL
#define GRAVITY_REL_TOL EMG_GRAVITY_REL_TOL

/* 1 when the inertial frame's quaternion iq is the identity (within MASS_REL_TOL, either sign). */
static int is_identity(const mjtNum iq[4])
{
    return !(fabs(fabs(iq[0]) - 1.0) > MASS_REL_TOL || fabs(iq[1]) > MASS_REL_TOL || fabs(iq[2]) > MASS_REL_TOL ||
             fabs(iq[3]) > MASS_REL_TOL);
}

static int rel_differ(double a, double b, double scale, double tol) { return !(fabs(a - b) <= tol * scale); }

/* Body b's joint: one, ball or free, at the body origin, a child of the
 * world body, with no stiffness, damping, armature or friction loss. */
static emg_status check_joint(const mjModel *m, int b, const char *fn, emg_error *err)
{
    if (m->body_parentid[b] != 0)
        return emg_fail(err, EMG_ERR_INVALID, "body_parentid",
                        "%s: body %d's parent is body %d; a gyro's body must "
                        "be a child of the world body (0)",
                        fn, b, m->body_parentid[b]);
    if (m->body_jntnum[b] != 1)
        return emg_fail(err, EMG_ERR_INVALID, "body_jntnum",
                        "%s: body %d has %d joints; a gyro's body needs exactly "
                        "one, ball or free",
                        fn, b, m->body_jntnum[b]);
    int j = m->body_jntadr[b], type = m->jnt_type[j];
    if (type != mjJNT_BALL && type != mjJNT_FREE)
        return emg_fail(err, EMG_ERR_INVALID, "jnt_type",
                        "%s: body %d's joint %d has type %d (%s); allowed: ball (%d) "
                        "or free (%d)",
                        fn, b, j, type,
                        type == mjJNT_HINGE       ? "hinge"
                            : type == mjJNT_SLIDE ? "slide"
                                                  : "unknown",
                        mjJNT_BALL, mjJNT_FREE);
    const mjtNum *jp = m->jnt_pos + 3 * j;
    if (jp[0] != 0.0 || jp[1] != 0.0 || jp[2] != 0.0)
        return emg_fail(err, EMG_ERR_INVALID, "jnt_pos",
                        "%s: body %d's joint is at (%g, %g, %g) m in the body frame; "
                        "it must be at the body origin O",
                        fn, b, jp[0], jp[1], jp[2]);
    if (m->jnt_stiffness[j] != 0.0)
        return emg_fail(err, EMG_ERR_INVALID, "jnt_stiffness", "%s: body %d's joint has stiffness %g; allowed: 0", fn,
                        b, m->jnt_stiffness[j]);
    int ndof = type == mjJNT_FREE ? 6 : 3, dadr = m->jnt_dofadr[j];
    for (int k = dadr; k < dadr + ndof; ++k) {
        if (m->dof_damping[k] != 0.0)
            return emg_fail(err, EMG_ERR_INVALID, "dof_damping",
                            "%s: body %d's dof %d has damping %g; allowed: 0 (use "
                            "the model's I1, I3)",
                            fn, b, k, m->dof_damping[k]);
        if (m->dof_armature[k] != 0.0)
            return emg_fail(err, EMG_ERR_INVALID, "dof_armature", "%s: body %d's dof %d has armature %g; allowed: 0",
                            fn, b, k, m->dof_armature[k]);
        if (m->dof_frictionloss[k] != 0.0)
            return emg_fail(err, EMG_ERR_INVALID, "dof_frictionloss",
                            "%s: body %d's dof %d has friction loss %g; "
                            "allowed: 0",
                            fn, b, k, m->dof_frictionloss[k]);
    }
    return EMG_OK;
}

/* Body b's mass, inertia and centre of mass those of the model md, its
 * inertial frame the body frame. */
static emg_status check_mass(const mjModel *m, int b, const emg_model *md, const char *fn, emg_error *err)
{
    const emg_model_def *d = &md->def;
    double zg = d->com_offset, a_cm = d->A - d->mass * zg * zg;
    if (rel_differ(m->body_mass[b], d->mass, d->mass, MASS_REL_TOL))
        return emg_fail(err, EMG_ERR_INVALID, "body_mass", "%s: body %d's mass is %.17g kg, the model's %.17g kg", fn,
                        b, m->body_mass[b], d->mass);
    const mjtNum *in = m->body_inertia + 3 * b;
    double scale = fmax(a_cm, d->C);
    if (rel_differ(in[0], a_cm, scale, MASS_REL_TOL) || rel_differ(in[1], a_cm, scale, MASS_REL_TOL) ||
        rel_differ(in[2], d->C, scale, MASS_REL_TOL))
        return emg_fail(err, EMG_ERR_INVALID, "body_inertia",
                        "%s: body %d's inertia is (%.17g, %.17g, %.17g) kg m^2; "
                        "the model needs (A - m z_G^2, A - m z_G^2, C) = (%.17g, %.17g, %.17g)",
                        fn, b, in[0], in[1], in[2], a_cm, a_cm, d->C);
    const mjtNum *ip = m->body_ipos + 3 * b;
    double lscale = fmax(fabs(zg), sqrt(d->C / d->mass));
    if (rel_differ(ip[0], 0.0, lscale, MASS_REL_TOL) || rel_differ(ip[1], 0.0, lscale, MASS_REL_TOL) ||
        rel_differ(ip[2], zg, lscale, MASS_REL_TOL))
        return emg_fail(err, EMG_ERR_INVALID, "body_ipos",
                        "%s: body %d's centre of mass is at (%.17g, %.17g, %.17g) m "
                        "in the body frame; the model needs (0, 0, z_G = %.17g)",
                        fn, b, ip[0], ip[1], ip[2], zg);
    const mjtNum *iq = m->body_iquat + 4 * b;
    if (!is_identity(iq))
        return emg_fail(err, EMG_ERR_INVALID, "body_iquat",
                        "%s: body %d's inertial frame is rotated (iquat %g %g %g "
                        "%g); it must be the body frame (identity), the symmetry axis along body z",
                        fn, b, iq[0], iq[1], iq[2], iq[3]);
    return EMG_OK;
}

/* The model's options: passive forces on, no medium, and its gravity as
 * the weight mode asks (the model's (0, 0, -g), or zero). */
static emg_status check_options(const mjModel *m, const emg_model *md, emg_mujoco_weight weight, const char *fn,
                                emg_error *err)
{
    double g = md->def.gravity;
    if (m->opt.disableflags & mjDSBL_PASSIVE)
        return emg_fail(err, EMG_ERR_INVALID, "opt.disableflags",
                        "%s: passive forces are disabled in the model, so "
                        "mjcb_passive is never called",
                        fn);
    if (m->opt.viscosity != 0.0 || m->opt.density != 0.0)
        return emg_fail(err, EMG_ERR_INVALID, "opt.viscosity",
                        "%s: the medium's viscosity %g and density %g must be 0 "
                        "(they would add drag to the gyro)",
                        fn, m->opt.viscosity, m->opt.density);
    const mjtNum *gr = m->opt.gravity;
    int gravity_on = !(m->opt.disableflags & mjDSBL_GRAVITY);
    if (weight == EMG_MUJOCO_WEIGHT_MODEL_GRAVITY) {
        if (!gravity_on && g != 0.0)
            return emg_fail(err, EMG_ERR_INVALID, "opt.gravity",
                            "%s: gravity is disabled in the model but the weight "
                            "is to come from it (g = %g)",
                            fn, g);
        if (fabs(gr[0]) > GRAVITY_REL_TOL * g || fabs(gr[1]) > GRAVITY_REL_TOL * g ||
            fabs(gr[2] + g) > GRAVITY_REL_TOL * g)
            return emg_fail(
                err, EMG_ERR_INVALID, "opt.gravity",
                "%s: the model's gravity (%.17g, %.17g, %.17g) m/s^2 "
                "is not (0, 0, -g) for the gyro's g = %.17g (use EMG_MUJOCO_WEIGHT_FORCE with zero gravity)",
                fn, gr[0], gr[1], gr[2], g);
    } else if (weight == EMG_MUJOCO_WEIGHT_FORCE) {
        if (gravity_on && (gr[0] != 0.0 || gr[1] != 0.0 || gr[2] != 0.0))
            return emg_fail(err, EMG_ERR_INVALID, "opt.gravity",
                            "%s: the model's gravity (%g, %g, %g) m/s^2 must be "
                            "zero when the weight is added as a force",
                            fn, gr[0], gr[1], gr[2]);
    } else {
        return emg_fail(err, EMG_ERR_INVALID, "weight",
                        "%s: weight mode %d is not EMG_MUJOCO_WEIGHT_MODEL_GRAVITY (0) "
                        "or EMG_MUJOCO_WEIGHT_FORCE (1)",
                        fn, (int)weight);
    }
    return EMG_OK;
}

emg_status mj_priv_check_body(const mjModel *m, int b, const emg_model *md, emg_mujoco_weight weight, emg_error *err)
{
    const char *fn = "emg_mujoco_attach";
    emg_status st = check_joint(m, b, fn, err);
    if (st == EMG_OK) st = check_mass(m, b, md, fn, err);
    if (st == EMG_OK) st = check_options(m, md, weight, fn, err);
    return st;
}

emg_status emg_mujoco_model_def_from_body(const mjModel *m, int body_id, emg_model_def *def, emg_error *err)
{
    const char *fn = "emg_mujoco_model_def_from_body";
    if (!m) return emg_fail(err, EMG_ERR_INVALID, "m", "%s: the mjModel is NULL", fn);
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "%s: def is NULL", fn);
    if (body_id < 1 || body_id >= m->nbody)
        return emg_fail(err, EMG_ERR_INVALID, "body_id", "%s: body_id = %d is out of range [1, %d)", fn, body_id,
                        m->nbody);
    const mjtNum *ip = m->body_ipos + 3 * body_id, *iq = m->body_iquat + 4 * body_id;
    const mjtNum *in = m->body_inertia + 3 * body_id;
    double mass = m->body_mass[body_id], zg = ip[2], scale = fmax(fabs(in[0]), fabs(in[2]));
    double lscale = fmax(fabs(zg), mass > 0.0 ? sqrt(fabs(in[2]) / mass) : 1.0);
    if (fabs(ip[0]) > MASS_REL_TOL * lscale || fabs(ip[1]) > MASS_REL_TOL * lscale)
        return emg_fail(err, EMG_ERR_INVALID, "body_ipos",
                        "%s: body %d's centre of mass (%.17g, %.17g, %.17g) m is "
                        "not on its z axis",
                        fn, body_id, ip[0], ip[1], ip[2]);
    if (!is_identity(iq))
        return emg_fail(err, EMG_ERR_INVALID, "body_iquat",
                        "%s: body %d's inertial frame is rotated (iquat %g %g %g "
                        "%g); the symmetry axis must be body z",
                        fn, body_id, iq[0], iq[1], iq[2], iq[3]);
    if (!(scale > 0.0) || fabs(in[0] - in[1]) > MASS_REL_TOL * scale)
        return emg_fail(err, EMG_ERR_INVALID, "body_inertia",
                        "%s: body %d's inertia (%.17g, %.17g, %.17g) kg m^2 is "
                        "not (I, I, C)",
                        fn, body_id, in[0], in[1], in[2]);
    def->mass = mass;
    def->A = 0.5 * (in[0] + in[1]) + mass * zg * zg;
    def->C = in[2];
    def->com_offset = zg;
    return EMG_OK;
}
