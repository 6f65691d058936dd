/* The ODE adapter (emgyro/ode.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "emgyro/emgyro.h"
#include "emgyro/ode.h"

/* Relative tolerance for matching a body's mass to its model. */
#define MASS_REL_TOL 1e-9
/* Relative tolerance for matching the world's gravity to a model's g. */
#define GRAVITY_REL_TOL 1e-12

/* What emg_ode_apply needs per gyro, precomputed at attach and kept together
 * at the front of the record (one or two cache lines per gyro per step). */
typedef struct ode_hot {
    double newton_coeff;        /* N m: N (I_zz - I_xx), inertia about O (fixed) or the centre of mass (free) */
    double dir_world[3];        /* unit vector towards the Newtonian centre, world */
    double I1, I3, tau3;        /* dissipative coefficients (paper 3.1) */
    double charge;              /* C: Q */
    double field_world[3];      /* T: B */
    double charge_from_com;     /* m: l - z_G along the body z axis */
    double weight_force;        /* N: m g, applied as a force in EMG_ODE_WEIGHT_FORCE mode (else 0) */
    double g;                   /* m/s^2: the model's g, checked against the world's in WORLD_GRAVITY mode */
    int newtonian, dissipative, lorentz, perturb, world_gravity; /* which parts act */
} ode_hot;

typedef struct ode_gyro {
    int used;                   /* 1 while attached */
    dBodyID body;               /* not owned */
    ode_hot hot;                /* the coefficients of the apply path */
    emg_model model;            /* copy of the attached model */
    int fixed;                  /* 1: about a fixed point O */
    double fixed_point_world[3];/* m */
    emg_ode_weight weight;
    int saved_gravity_mode;     /* the body's gravity mode before attach (FORCE mode restores it) */
    double inertia_cm[3];       /* kg m^2: (A - m z_G^2, A - m z_G^2, C) */
    int monitored;              /* 1 while `avg` is a running monitor */
    emg_avg avg;                /* the averaged predictor of the monitor */
} ode_gyro;

struct emg_ode_gyros {
    dWorldID world;             /* not owned */
    int capacity;
    int count;                  /* attached gyros */
    ode_gyro *gyros;            /* capacity slots */
};

static int vec3_finite(const double v[3]) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }

static int rel_close(double a, double b, double tol) { return fabs(a - b) <= tol * fmax(fabs(a), fabs(b)); }

emg_ode_attach_def emg_ode_attach_def_default(void)
{
    emg_ode_attach_def d;
    memset(&d, 0, sizeof d);
    d.model = NULL;
    d.body = NULL;
    d.fixed = 1;
    d.weight = EMG_ODE_WEIGHT_WORLD_GRAVITY;
    return d;
}

emg_ode_build_def emg_ode_build_def_default(void)
{
    emg_ode_build_def d;
    memset(&d, 0, sizeof d);
    d.model = NULL;
    d.state0.q[0] = 1.0;
    d.fixed = 1;
    d.joint_erp = 0.2;
    d.joint_cfm = 1e-10;
    return d;
}

emg_status emg_ode_check_build(emg_error *err)
{
    if (!dCheckConfiguration("ODE_double_precision"))
        return emg_fail(err, EMG_ERR_UNSUPPORTED, "ode",
                        "the linked ODE is not built in double precision (its configuration is \"%s\"); "
                        "emgyro needs ODE_double_precision",
                        dGetConfiguration());
    return EMG_OK;
}

emg_status emg_ode_gyros_create(dWorldID world, emg_ode_gyros **set_out, emg_error *err)
{
    if (!set_out) return emg_fail(err, EMG_ERR_INVALID, "set_out", "emg_ode_gyros_create: set_out is NULL");
    *set_out = NULL;
    if (!world) return emg_fail(err, EMG_ERR_INVALID, "world", "emg_ode_gyros_create: the world is NULL");
    emg_status st = emg_ode_check_build(err);
    if (st != EMG_OK) return st;
    emg_ode_gyros *set = calloc(1, sizeof *set);
    if (!set) return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_ode_gyros_create: out of memory");
    set->world = world;
    *set_out = set;
    return EMG_OK;
}

static void restore_body(ode_gyro *g)
{
    if (g->weight == EMG_ODE_WEIGHT_FORCE) dBodySetGravityMode(g->body, g->saved_gravity_mode);
}

void emg_ode_gyros_destroy(emg_ode_gyros *set)
{
    if (!set) return;
    for (int i = 0; i < set->capacity; ++i)
        if (set->gyros[i].used) restore_body(&set->gyros[i]);
    free(set->gyros);
    free(set);
}

/* emg_model_validate of `model`, with the field prefixed "model." and the caller named. */
static emg_status validate_model(const emg_model *model, const char *caller, emg_error *err)
{
    emg_error sub;
    emg_error_clear(&sub);
    if (emg_model_validate(&model->def, &sub) == EMG_OK) return EMG_OK;
    char field[sizeof sub.field];
    snprintf(field, sizeof field, "model.%.50s", sub.field);
    return emg_fail(err, EMG_ERR_INVALID, field, "%s: invalid model: %.440s", caller, sub.message);
}

/* EMG_OK if the world's gravity `grav` (read by the caller) is (0, 0, -g) to GRAVITY_REL_TOL. */
static emg_status check_world_gravity(const dVector3 grav, double g, emg_error *err)
{
    double want[3] = {0.0, 0.0, -g};
    for (int i = 0; i < 3; ++i) {
        double tol = GRAVITY_REL_TOL * fmax(g, 1e-300);
        if (!(fabs((double)grav[i] - want[i]) <= tol))
            return emg_fail(err, EMG_ERR_INVALID, "world.gravity",
                            "the world's gravity is (%.17g, %.17g, %.17g) m/s^2 but the gyro's weight needs "
                            "(0, 0, %.17g) (model gravity g = %.17g); set dWorldSetGravity(world, 0, 0, -g) or "
                            "attach with weight = EMG_ODE_WEIGHT_FORCE",
                            (double)grav[0], (double)grav[1], (double)grav[2], -g, g);
    }
    return EMG_OK;
}

/* Compare the body's mass with the model's (m, CM at origin, diag(A_cm, A_cm, C)). */
static emg_status check_body_mass(dBodyID body, const emg_model *model, emg_error *err)
{
    dMass m;
    dBodyGetMass(body, &m);
    double mass = model->def.mass;
    double zg = model->def.com_offset;
    double a_cm = model->def.A - mass * zg * zg;
    double c_cm = model->def.C;
    if (!rel_close((double)m.mass, mass, MASS_REL_TOL))
        return emg_fail(err, EMG_ERR_INVALID, "body.mass",
                        "the body's mass %.17g kg differs from the model's mass %.17g kg", (double)m.mass, mass);
    double cnorm = sqrt((double)(m.c[0] * m.c[0] + m.c[1] * m.c[1] + m.c[2] * m.c[2]));
    if (cnorm > 0.0)
        return emg_fail(err, EMG_ERR_INVALID, "body.com",
                        "the body's centre of mass is at (%.17g, %.17g, %.17g) m in body axes; it must be at the "
                        "body origin",
                        (double)m.c[0], (double)m.c[1], (double)m.c[2]);
    double want[3] = {a_cm, a_cm, c_cm};
    double scale = fmax(a_cm, c_cm);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double have = (double)m.I[4 * i + j];
            double expect = i == j ? want[i] : 0.0;
            if (!(fabs(have - expect) <= MASS_REL_TOL * scale))
                return emg_fail(err, EMG_ERR_INVALID, "body.inertia",
                                "the body's inertia about its centre of mass has I[%d][%d] = %.17g kg m^2 but the "
                                "model needs diag(A - m z_G^2, A - m z_G^2, C) = diag(%.17g, %.17g, %.17g) in body "
                                "axes (symmetry axis = body z)",
                                i, j, have, a_cm, a_cm, c_cm);
        }
    return EMG_OK;
}

emg_status emg_ode_attach(emg_ode_gyros *set, const emg_ode_attach_def *def, int *index_out, emg_error *err)
{
    if (index_out) *index_out = -1;
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "emg_ode_attach: the set is NULL");
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "emg_ode_attach: the attach definition is NULL");
    if (!def->model) return emg_fail(err, EMG_ERR_INVALID, "model", "emg_ode_attach: the model is NULL");
    if (!def->body) return emg_fail(err, EMG_ERR_INVALID, "body", "emg_ode_attach: the body is NULL");
    emg_status st = emg_ode_check_build(err);
    if (st != EMG_OK) return st;
    st = validate_model(def->model, "emg_ode_attach", err);
    if (st != EMG_OK) return st;
    if (dBodyGetWorld(def->body) != set->world)
        return emg_fail(err, EMG_ERR_INVALID, "body", "emg_ode_attach: the body belongs to another world than the set's");
    for (int i = 0; i < set->capacity; ++i)
        if (set->gyros[i].used && set->gyros[i].body == def->body)
            return emg_fail(err, EMG_ERR_INVALID, "body", "emg_ode_attach: the body is already attached as gyro %d", i);
    if (def->fixed != 0 && def->fixed != 1)
        return emg_fail(err, EMG_ERR_INVALID, "fixed", "emg_ode_attach: fixed = %d must be 0 (free) or 1 (fixed point)",
                        def->fixed);
    if (def->fixed && !vec3_finite(def->fixed_point_world))
        return emg_fail(err, EMG_ERR_INVALID, "fixed_point_world",
                        "emg_ode_attach: fixed_point_world = (%g, %g, %g) m is not finite", def->fixed_point_world[0],
                        def->fixed_point_world[1], def->fixed_point_world[2]);
    if (def->weight != EMG_ODE_WEIGHT_WORLD_GRAVITY && def->weight != EMG_ODE_WEIGHT_FORCE)
        return emg_fail(err, EMG_ERR_INVALID, "weight",
                        "emg_ode_attach: weight = %d is not EMG_ODE_WEIGHT_WORLD_GRAVITY (0) or EMG_ODE_WEIGHT_FORCE (1)",
                        (int)def->weight);
    st = check_body_mass(def->body, def->model, err);
    if (st != EMG_OK) return st;
    if (!dBodyGetGyroscopicMode(def->body))
        return emg_fail(err, EMG_ERR_INVALID, "body.gyroscopic_mode",
                        "emg_ode_attach: the body's gyroscopic mode is off; a spinning top needs it on "
                        "(dBodySetGyroscopicMode(body, 1)), or its precession is wrong");
    if (def->weight == EMG_ODE_WEIGHT_WORLD_GRAVITY) {
        dVector3 grav;
        dWorldGetGravity(set->world, grav);
        st = check_world_gravity(grav, def->model->def.gravity, err);
        if (st != EMG_OK) return st;
        if (!dBodyGetGravityMode(def->body))
            return emg_fail(err, EMG_ERR_INVALID, "body.gravity_mode",
                            "emg_ode_attach: the body's gravity mode is off, so the world's gravity would not "
                            "apply its weight; turn it on or attach with weight = EMG_ODE_WEIGHT_FORCE");
    }
    int slot = -1;
    for (int i = 0; i < set->capacity; ++i)
        if (!set->gyros[i].used) {
            slot = i;
            break;
        }
    if (slot < 0) {
        int cap = set->capacity ? 2 * set->capacity : 8;
        ode_gyro *grown = realloc(set->gyros, (size_t)cap * sizeof *grown);
        if (!grown) return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_ode_attach: out of memory for %d gyros", cap);
        memset(grown + set->capacity, 0, (size_t)(cap - set->capacity) * sizeof *grown);
        slot = set->capacity;
        set->gyros = grown;
        set->capacity = cap;
    }
    ode_gyro *g = &set->gyros[slot];
    memset(g, 0, sizeof *g);
    g->used = 1;
    g->body = def->body;
    g->model = *def->model;
    g->fixed = def->fixed;
    if (def->fixed) memcpy(g->fixed_point_world, def->fixed_point_world, sizeof g->fixed_point_world);
    g->weight = def->weight;
    g->saved_gravity_mode = dBodyGetGravityMode(def->body);
    double zg = g->model.def.com_offset;
    g->inertia_cm[0] = g->inertia_cm[1] = g->model.def.A - g->model.def.mass * zg * zg;
    g->inertia_cm[2] = g->model.def.C;
    {
        ode_hot *h = &g->hot;
        const emg_model_def *md = &g->model.def;
        double ixx = g->fixed ? md->A : g->inertia_cm[0];
        memset(h, 0, sizeof *h);
        h->newton_coeff = g->model.N * (md->C - ixx);
        for (int i = 0; i < 3; ++i) {
            h->dir_world[i] = g->model.newtonian_dir_world[i];
            h->field_world[i] = g->model.field_world[i];
        }
        h->I1 = md->I1;
        h->I3 = md->I3;
        h->tau3 = md->tau3;
        h->charge = md->charge;
        h->charge_from_com = md->charge_offset - zg;
        h->weight_force = g->weight == EMG_ODE_WEIGHT_FORCE ? md->mass * md->gravity : 0.0;
        h->g = md->gravity;
        h->newtonian = h->newton_coeff != 0.0;
        h->dissipative = md->I1 != 0.0 || md->I3 != 0.0 || md->tau3 != 0.0;
        h->lorentz = md->charge != 0.0 && emg_vec3_norm(g->model.field_world) != 0.0;
        h->perturb = md->perturb != NULL;
        h->world_gravity = g->weight == EMG_ODE_WEIGHT_WORLD_GRAVITY;
    }
    if (g->weight == EMG_ODE_WEIGHT_FORCE) dBodySetGravityMode(g->body, 0);
    set->count += 1;
    if (index_out) *index_out = slot;
    return EMG_OK;
}

static ode_gyro *gyro_at(const emg_ode_gyros *set, int index)
{
    if (!set || index < 0 || index >= set->capacity || !set->gyros[index].used) return NULL;
    return &set->gyros[index];
}

static emg_status bad_index(const emg_ode_gyros *set, int index, const char *fn, emg_error *err)
{
    return emg_fail(err, EMG_ERR_INVALID, "index", "%s: gyro index %d is not attached (the set has %d slots, %d attached)",
                    fn, index, set ? set->capacity : 0, set ? set->count : 0);
}

emg_status emg_ode_detach(emg_ode_gyros *set, int index, emg_error *err)
{
    ode_gyro *g = gyro_at(set, index);
    if (!g) return bad_index(set, index, "emg_ode_detach", err);
    restore_body(g);
    g->used = 0;
    set->count -= 1;
    return EMG_OK;
}

int emg_ode_gyro_count(const emg_ode_gyros *set) { return set ? set->count : 0; }

dBodyID emg_ode_body(const emg_ode_gyros *set, int index)
{
    ode_gyro *g = gyro_at(set, index);
    return g ? g->body : NULL;
}

/* The body's state in the core's conventions; returns 0 if it is not finite. */
static int body_state(const ode_gyro *g, double t, emg_state *st)
{
    const dReal *q = dBodyGetQuaternion(g->body);
    const dReal *w = dBodyGetAngularVel(g->body);
    const dReal *p = dBodyGetPosition(g->body);
    const dReal *v = dBodyGetLinearVel(g->body);
    st->t = t;
    for (int i = 0; i < 4; ++i) st->q[i] = (double)q[i];
    double w_world[3] = {(double)w[0], (double)w[1], (double)w[2]};
    double p_world[3] = {(double)p[0], (double)p[1], (double)p[2]};
    double v_world[3] = {(double)v[0], (double)v[1], (double)v[2]};
    if (!(isfinite(st->q[0]) && vec3_finite(st->q + 1) && vec3_finite(w_world) && vec3_finite(p_world) &&
          vec3_finite(v_world)))
        return 0;
    emg_quat_rotate_inv(st->q, w_world, st->w_body);
    return 1;
}

/* The couples (Newtonian, dissipative, perturbation) [N m, body] at `st`. */
static void couples_body(const ode_gyro *g, const emg_state *st, unsigned terms, double out[3])
{
    emg_torque_terms(&g->model, st, terms & (EMG_TERM_DISSIPATIVE | EMG_TERM_PERTURB), out);
    if ((terms & EMG_TERM_NEWTONIAN) && g->model.N != 0.0) {
        double tn[3];
        if (g->fixed) {
            emg_torque_newtonian(&g->model, st, tn);
        } else {
            /* free body: the gravity-gradient torque about the centre of mass uses the inertia about it */
            double c[3], ic[3];
            emg_quat_rotate_inv(st->q, g->model.newtonian_dir_world, c);
            for (int i = 0; i < 3; ++i) ic[i] = g->inertia_cm[i] * c[i];
            emg_vec3_cross(c, ic, tn);
            for (int i = 0; i < 3; ++i) tn[i] *= g->model.N;
        }
        for (int i = 0; i < 3; ++i) out[i] += tn[i];
    }
}

static int dvec_finite(const dReal *v, int n)
{
    for (int i = 0; i < n; ++i)
        if (!isfinite((double)v[i])) return 0;
    return 1;
}

/* Every term in the world frame, in one pass, from ODE's own rotation matrix
 * (R[4i + j], body to world; the body z axis is its third column):
 * - Newtonian: body c x (I c) with I = diag(Ixx, Ixx, Izz) is
 *   (Izz - Ixx) c_z (c x e_z), so in the world N (Izz - Ixx) (d . z)(d x z);
 * - dissipative: (-I1 wx, -I1 wy, -I3 wz + tau3) in the body is
 *   -I1 w + (I1 - I3)(w . z) z + tau3 z in the world;
 * - perturbation: the user's body-frame torque, rotated by R;
 * - Lorentz: Q (v x B) at the charge, p + (l - z_G) z, whose velocity is
 *   v + w x (l - z_G) z (what dBodyGetPointVel computes).
 * emg_ode_model_torque and the tests check these against the core's forms. */
emg_status emg_ode_apply(emg_ode_gyros *set, double t, emg_error *err)
{
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "emg_ode_apply: the set is NULL");
    if (!isfinite(t)) return emg_fail(err, EMG_ERR_INVALID, "t", "emg_ode_apply: t = %g s is not finite", t);
    dVector3 grav;
    dWorldGetGravity(set->world, grav);
    /* check everything first: all or nothing */
    for (int i = 0; i < set->capacity; ++i) {
        const ode_gyro *g = &set->gyros[i];
        if (!g->used) continue;
        if (!(dvec_finite(dBodyGetQuaternion(g->body), 4) && dvec_finite(dBodyGetAngularVel(g->body), 3) &&
              dvec_finite(dBodyGetPosition(g->body), 3) && dvec_finite(dBodyGetLinearVel(g->body), 3)))
            return emg_fail(err, EMG_ERR_NONFINITE, "gyros", "emg_ode_apply: gyro %d's body has a non-finite pose or "
                            "velocity at t = %.17g s", i, t);
        if (g->hot.world_gravity) {
            emg_status s = check_world_gravity(grav, g->hot.g, err);
            if (s != EMG_OK) return s;
            if (!dBodyGetGravityMode(g->body))
                return emg_fail(err, EMG_ERR_INVALID, "body.gravity_mode",
                                "emg_ode_apply: gyro %d's body has its gravity mode off, so its weight would be lost",
                                i);
        }
    }
    for (int i = 0; i < set->capacity; ++i) {
        const ode_gyro *g = &set->gyros[i];
        if (!g->used) continue;
        const ode_hot *h = &g->hot;
        const dReal *R = dBodyGetRotation(g->body);
        const dReal *w = dBodyGetAngularVel(g->body);
        const double z[3] = {(double)R[2], (double)R[6], (double)R[10]};
        const double w_world[3] = {(double)w[0], (double)w[1], (double)w[2]};
        double torque_world[3] = {0.0, 0.0, 0.0};
        if (h->newtonian) {
            const double *d = h->dir_world;
            double a = h->newton_coeff * (d[0] * z[0] + d[1] * z[1] + d[2] * z[2]);
            torque_world[0] += a * (d[1] * z[2] - d[2] * z[1]);
            torque_world[1] += a * (d[2] * z[0] - d[0] * z[2]);
            torque_world[2] += a * (d[0] * z[1] - d[1] * z[0]);
        }
        if (h->dissipative) {
            double wz = w_world[0] * z[0] + w_world[1] * z[1] + w_world[2] * z[2];
            double b = (h->I1 - h->I3) * wz + h->tau3;
            for (int k = 0; k < 3; ++k) torque_world[k] += -h->I1 * w_world[k] + b * z[k];
        }
        if (h->perturb) {
            emg_state st;
            const dReal *q = dBodyGetQuaternion(g->body);
            st.t = t;
            for (int k = 0; k < 4; ++k) st.q[k] = (double)q[k];
            for (int j = 0; j < 3; ++j) st.w_body[j] = (double)R[j] * w_world[0] + (double)R[4 + j] * w_world[1] +
                                                      (double)R[8 + j] * w_world[2];
            double tp[3];
            emg_torque_perturb(&g->model, &st, tp);
            for (int k = 0; k < 3; ++k)
                torque_world[k] += (double)R[4 * k] * tp[0] + (double)R[4 * k + 1] * tp[1] + (double)R[4 * k + 2] * tp[2];
        }
        if (h->newtonian || h->dissipative || h->perturb)
            dBodyAddTorque(g->body, torque_world[0], torque_world[1], torque_world[2]);
        if (h->lorentz) {
            const dReal *p = dBodyGetPosition(g->body);
            const dReal *v = dBodyGetLinearVel(g->body);
            double r[3] = {h->charge_from_com * z[0], h->charge_from_com * z[1], h->charge_from_com * z[2]};
            double vq[3] = {(double)v[0] + w_world[1] * r[2] - w_world[2] * r[1],
                            (double)v[1] + w_world[2] * r[0] - w_world[0] * r[2],
                            (double)v[2] + w_world[0] * r[1] - w_world[1] * r[0]};
            const double *B = h->field_world;
            double f[3] = {h->charge * (vq[1] * B[2] - vq[2] * B[1]), h->charge * (vq[2] * B[0] - vq[0] * B[2]),
                           h->charge * (vq[0] * B[1] - vq[1] * B[0])};
            dBodyAddForceAtPos(g->body, f[0], f[1], f[2], (double)p[0] + r[0], (double)p[1] + r[1],
                               (double)p[2] + r[2]);
        }
        if (h->weight_force != 0.0) dBodyAddForce(g->body, 0.0, 0.0, -h->weight_force);
    }
    return EMG_OK;
}

emg_status emg_ode_model_torque(const emg_ode_gyros *set, int index, double t, unsigned terms,
                                double torque_body[3], emg_error *err)
{
    const ode_gyro *g = gyro_at(set, index);
    if (!g) return bad_index(set, index, "emg_ode_model_torque", err);
    emg_state st;
    if (!body_state(g, t, &st))
        return emg_fail(err, EMG_ERR_NONFINITE, "gyros", "emg_ode_model_torque: gyro %d's body is not finite", index);
    double c[3], rest[3];
    couples_body(g, &st, terms, c);
    emg_torque_terms(&g->model, &st, terms & (EMG_TERM_GRAVITY | EMG_TERM_LORENTZ), rest);
    for (int i = 0; i < 3; ++i) torque_body[i] = c[i] + rest[i];
    return EMG_OK;
}

emg_status emg_ode_read(const emg_ode_gyros *set, int index, double t, emg_ode_reading *out, emg_error *err)
{
    const ode_gyro *g = gyro_at(set, index);
    if (!g) return bad_index(set, index, "emg_ode_read", err);
    emg_state st;
    if (!body_state(g, t, &st))
        return emg_fail(err, EMG_ERR_NONFINITE, "gyros", "emg_ode_read: gyro %d's body has a non-finite pose or "
                        "velocity at t = %.17g s", index, t);
    out->state = st;
    emg_euler_from_quat(st.q, out->euler);
    emg_invariants_eval(&g->model, &st, &out->invariants);
    const dReal *p = dBodyGetPosition(g->body);
    double com_body[3] = {0.0, 0.0, g->model.def.com_offset}, com_world[3];
    emg_quat_rotate(st.q, com_body, com_world);
    double d2 = 0.0;
    for (int i = 0; i < 3; ++i) {
        out->point_o_world[i] = (double)p[i] - com_world[i];
        double d = out->point_o_world[i] - g->fixed_point_world[i];
        d2 += d * d;
    }
    out->joint_drift = g->fixed ? sqrt(d2) : 0.0;
    return EMG_OK;
}

emg_status emg_ode_build_gyro(dWorldID world, const emg_ode_build_def *def, dBodyID *body_out,
                              dJointID *joint_out, emg_error *err)
{
    if (body_out) *body_out = NULL;
    if (joint_out) *joint_out = NULL;
    if (!world) return emg_fail(err, EMG_ERR_INVALID, "world", "emg_ode_build_gyro: the world is NULL");
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "emg_ode_build_gyro: the build definition is NULL");
    if (!def->model) return emg_fail(err, EMG_ERR_INVALID, "model", "emg_ode_build_gyro: the model is NULL");
    if (!body_out) return emg_fail(err, EMG_ERR_INVALID, "body_out", "emg_ode_build_gyro: body_out is NULL");
    if (def->fixed && !joint_out)
        return emg_fail(err, EMG_ERR_INVALID, "joint_out", "emg_ode_build_gyro: joint_out is NULL for a fixed gyro");
    emg_status st = emg_ode_check_build(err);
    if (st != EMG_OK) return st;
    st = validate_model(def->model, "emg_ode_build_gyro", err);
    if (st != EMG_OK) return st;
    double q[4];
    memcpy(q, def->state0.q, sizeof q);
    if (!(isfinite(q[0]) && vec3_finite(q + 1)) || emg_quat_normalize(q) < 1e-12)
        return emg_fail(err, EMG_ERR_INVALID, "state0.q",
                        "emg_ode_build_gyro: state0.q = (%g, %g, %g, %g) is not a finite non-zero quaternion", q[0],
                        q[1], q[2], q[3]);
    if (!vec3_finite(def->state0.w_body))
        return emg_fail(err, EMG_ERR_INVALID, "state0.w_body", "emg_ode_build_gyro: state0.w_body is not finite");
    if (!vec3_finite(def->fixed_point_world))
        return emg_fail(err, EMG_ERR_INVALID, "fixed_point_world", "emg_ode_build_gyro: fixed_point_world is not finite");
    if (def->fixed != 0 && def->fixed != 1)
        return emg_fail(err, EMG_ERR_INVALID, "fixed", "emg_ode_build_gyro: fixed = %d must be 0 or 1", def->fixed);
    if (def->fixed && !(def->joint_erp >= 0.0 && def->joint_erp <= 1.0))
        return emg_fail(err, EMG_ERR_INVALID, "joint_erp", "emg_ode_build_gyro: joint_erp = %.17g must be in [0, 1]",
                        def->joint_erp);
    if (def->fixed && !(def->joint_cfm >= 0.0 && isfinite(def->joint_cfm)))
        return emg_fail(err, EMG_ERR_INVALID, "joint_cfm", "emg_ode_build_gyro: joint_cfm = %.17g must be finite and >= 0",
                        def->joint_cfm);
    const emg_model_def *md = &def->model->def;
    double zg = md->com_offset;
    double a_cm = md->A - md->mass * zg * zg;
    dBodyID body = dBodyCreate(world);
    dMass m;
    dMassSetZero(&m);
    dMassSetParameters(&m, md->mass, 0, 0, 0, a_cm, a_cm, md->C, 0, 0, 0);
    dBodySetMass(body, &m);
    double com_body[3] = {0.0, 0.0, zg}, com_rel[3], w_world[3], v_world[3];
    emg_quat_rotate(q, com_body, com_rel);
    emg_quat_rotate(q, def->state0.w_body, w_world);
    emg_vec3_cross(w_world, com_rel, v_world);
    const double *o = def->fixed_point_world;
    dBodySetPosition(body, o[0] + com_rel[0], o[1] + com_rel[1], o[2] + com_rel[2]);
    dQuaternion dq = {q[0], q[1], q[2], q[3]};
    dBodySetQuaternion(body, dq);
    dBodySetAngularVel(body, w_world[0], w_world[1], w_world[2]);
    dBodySetLinearVel(body, v_world[0], v_world[1], v_world[2]);
    dBodySetGyroscopicMode(body, 1);
    if (def->fixed) {
        dJointID joint = dJointCreateBall(world, 0);
        dJointAttach(joint, body, 0);
        dJointSetBallAnchor(joint, o[0], o[1], o[2]);
        dJointSetBallParam(joint, dParamERP, def->joint_erp);
        dJointSetBallParam(joint, dParamCFM, def->joint_cfm);
        *joint_out = joint;
    }
    *body_out = body;
    return EMG_OK;
}

emg_status emg_ode_model_def_from_body(dBodyID body, double com_offset, emg_model_def *def, emg_error *err)
{
    if (!body) return emg_fail(err, EMG_ERR_INVALID, "body", "emg_ode_model_def_from_body: the body is NULL");
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "emg_ode_model_def_from_body: def is NULL");
    if (!isfinite(com_offset))
        return emg_fail(err, EMG_ERR_INVALID, "com_offset", "emg_ode_model_def_from_body: com_offset is not finite");
    emg_status st = emg_ode_check_build(err);
    if (st != EMG_OK) return st;
    dMass m;
    dBodyGetMass(body, &m);
    double cnorm = sqrt((double)(m.c[0] * m.c[0] + m.c[1] * m.c[1] + m.c[2] * m.c[2]));
    if (cnorm > 0.0)
        return emg_fail(err, EMG_ERR_INVALID, "body.com", "emg_ode_model_def_from_body: the body's centre of mass is "
                        "%.17g m from its origin; it must be at the origin", cnorm);
    double ixx = (double)m.I[0], iyy = (double)m.I[5], izz = (double)m.I[10];
    double scale = fmax(fabs(ixx), fabs(izz));
    double off = fmax(fmax(fabs((double)m.I[1]), fabs((double)m.I[2])), fabs((double)m.I[6]));
    if (!(scale > 0.0) || fabs(ixx - iyy) > MASS_REL_TOL * scale || off > MASS_REL_TOL * scale)
        return emg_fail(err, EMG_ERR_INVALID, "body.inertia",
                        "emg_ode_model_def_from_body: the body's inertia (Ixx %.17g, Iyy %.17g, Izz %.17g, largest "
                        "product %.17g kg m^2) is not diag(I, I, C) in body axes (symmetry axis = body z)",
                        ixx, iyy, izz, off);
    def->mass = (double)m.mass;
    def->A = 0.5 * (ixx + iyy) + def->mass * com_offset * com_offset;
    def->C = izz;
    def->com_offset = com_offset;
    return EMG_OK;
}

emg_status emg_ode_monitor_start(emg_ode_gyros *set, int index, double t0, double horizon,
                                 const emg_avg_options *opts, emg_error *err)
{
    ode_gyro *g = gyro_at(set, index);
    if (!g) return bad_index(set, index, "emg_ode_monitor_start", err);
    if (!g->fixed)
        return emg_fail(err, EMG_ERR_UNSUPPORTED, "fixed",
                        "emg_ode_monitor_start: gyro %d is a free body; the averaged predictor is about a fixed point",
                        index);
    if (!isfinite(t0))
        return emg_fail(err, EMG_ERR_INVALID, "t0", "emg_ode_monitor_start: t0 = %g s is not finite", t0);
    emg_state st;
    if (!body_state(g, t0, &st))
        return emg_fail(err, EMG_ERR_NONFINITE, "gyros", "emg_ode_monitor_start: gyro %d's body is not finite", index);
    emg_avg avg;
    emg_status s = emg_avg_init_with(&avg, &g->model, &st, horizon, opts, err);
    if (s != EMG_OK) {
        g->monitored = 0;
        return s;
    }
    g->avg = avg;
    g->monitored = 1;
    return EMG_OK;
}

emg_status emg_ode_monitor_deviation(const emg_ode_gyros *set, int index, double t, emg_avg_deviation *out,
                                     emg_error *err)
{
    const ode_gyro *g = gyro_at(set, index);
    if (!g) return bad_index(set, index, "emg_ode_monitor_deviation", err);
    if (!g->monitored)
        return emg_fail(err, EMG_ERR_INVALID, "monitor",
                        "emg_ode_monitor_deviation: gyro %d has no running monitor (call emg_ode_monitor_start)", index);
    emg_state st;
    if (!body_state(g, t, &st))
        return emg_fail(err, EMG_ERR_NONFINITE, "gyros", "emg_ode_monitor_deviation: gyro %d's body is not finite",
                        index);
    return emg_avg_deviation_eval(&g->avg, &st, out, err);
}

const emg_avg *emg_ode_monitor_predictor(const emg_ode_gyros *set, int index)
{
    const ode_gyro *g = gyro_at(set, index);
    return g && g->monitored ? &g->avg : NULL;
}

emg_status emg_ode_monitor_stop(emg_ode_gyros *set, int index, emg_error *err)
{
    ode_gyro *g = gyro_at(set, index);
    if (!g) return bad_index(set, index, "emg_ode_monitor_stop", err);
    g->monitored = 0;
    return EMG_OK;
}
