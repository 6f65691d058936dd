/* The ODE adapter's force path: emg_ode_apply (one world-frame kernel per
 * gyro, also used by the accurate mode on its private copies), and the
 * readings (emg_ode_read, emg_ode_model_torque). */
#include <stdio.h>
#include <string.h>
#include "ode_internal.h"

/* The body's state in the core's conventions; returns 0 if it is not finite. */
int ode_priv_body_state(const ode_gyro *g, double t, emg_state *st)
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

void ode_priv_pose_get(dBodyID body, emg_accurate_pose *out)
{
    const dReal *p = dBodyGetPosition(body), *q = dBodyGetQuaternion(body);
    const dReal *v = dBodyGetLinearVel(body), *w = dBodyGetAngularVel(body);
    for (int i = 0; i < 3; ++i) {
        out->x_cm[i] = (double)p[i];
        out->v_cm[i] = (double)v[i];
        out->w[i] = (double)w[i];
    }
    for (int i = 0; i < 4; ++i) out->q[i] = (double)q[i];
}

void ode_priv_pose_set(dBodyID body, const emg_accurate_pose *s)
{
    dQuaternion q = {s->q[0], s->q[1], s->q[2], s->q[3]};
    dBodySetPosition(body, s->x_cm[0], s->x_cm[1], s->x_cm[2]);
    dBodySetQuaternion(body, q);
    dBodySetLinearVel(body, s->v_cm[0], s->v_cm[1], s->v_cm[2]);
    dBodySetAngularVel(body, s->w[0], s->w[1], s->w[2]);
}

/* The loads of the set's gyro `slot` at a body's rotation R (ODE's R[4i + j],
 * body to world), angular and linear velocity [world], time t: out[0..2]
 * the force at the centre of mass [N], out[3..5] the couple [N m], world.
 * The world-frame kernel of the core (emgyro/apply.h), plus the user's
 * body-frame perturbation rotated by R. */
static inline void gyro_loads(const emg_ode_gyros *set, int slot, const dReal *R, const dReal *w, const dReal *v,
                              double t, double out[6])
{
    const ode_hot *h = &set->hot[slot];
    const double z[3] = {(double)R[2], (double)R[6], (double)R[10]};
    const double w_world[3] = {(double)w[0], (double)w[1], (double)w[2]};
    const double v_world[3] = {(double)v[0], (double)v[1], (double)v[2]};
    emg_apply_world_inline(&h->coeffs, z, w_world, v_world, out, out + 3);
    if (h->perturb) {
        /* the body's state from R: q from ODE, w_body = R^T w */
        emg_state st;
        const dReal *q = dBodyGetQuaternion(h->body);
        st.t = t;
        for (int k = 0; k < 4; ++k) st.q[k] = (double)q[k];
        for (int j = 0; j < 3; ++j)
            st.w_body[j] = (double)R[j] * w_world[0] + (double)R[4 + j] * w_world[1] + (double)R[8 + j] * w_world[2];
        double tp[3];
        emg_torque_perturb(&set->gyros[slot].model, &st, tp);
        for (int k = 0; k < 3; ++k)
            out[3 + k] += (double)R[4 * k] * tp[0] + (double)R[4 * k + 1] * tp[1] + (double)R[4 * k + 2] * tp[2];
    }
}

void ode_priv_apply_one(const emg_ode_gyros *set, int slot, dBodyID body, double t)
{
    double l[6];
    gyro_loads(set, slot, dBodyGetRotation(body), dBodyGetAngularVel(body), dBodyGetLinearVel(body), t, l);
    dBodyAddForce(body, l[0], l[1], l[2]);
    dBodyAddTorque(body, l[3], l[4], l[5]);
}

/* 0 when every one of the n values is finite (x - x is 0 exactly for a
 * finite x, NaN otherwise): one sum, no branch per value. */
static inline double not_finite_sum(const dReal *x, int n)
{
    double s = 0.0;
    for (int i = 0; i < n; ++i) s += (double)x[i] - (double)x[i];
    return s;
}

/* 1 when the body's pose (R's nine entries, the position) and velocities are
 * finite. Their plain sum is finite exactly when each of them is (an inf or
 * a NaN among them makes it inf or NaN), except that finite values near
 * 1e308 can overflow it: then the check value by value decides. */
static inline int body_finite(const dReal *R, const dReal *p, const dReal *w, const dReal *v)
{
    const double rotation = ((double)R[0] + (double)R[1] + (double)R[2]) +
        ((double)R[4] + (double)R[5] + (double)R[6]) + ((double)R[8] + (double)R[9] + (double)R[10]);
    const double rest = ((double)p[0] + (double)p[1] + (double)p[2]) + ((double)w[0] + (double)w[1] + (double)w[2]) +
        ((double)v[0] + (double)v[1] + (double)v[2]);
    if (isfinite(rotation + rest)) return 1;
    return not_finite_sum(R, 3) + not_finite_sum(R + 4, 3) + not_finite_sum(R + 8, 3) + not_finite_sum(p, 3) +
        not_finite_sum(w, 3) + not_finite_sum(v, 3) ==
        0.0;
}

/* Put back the accumulators emg_ode_apply saved for the gyros before slot `end`. */
static void restore_accumulators(emg_ode_gyros *set, int end)
{
    for (int i = 0; i < end; ++i) {
        const ode_hot *h = &set->hot[i];
        if (!h->body) continue;
        const double *saved = set->loads[i];
        dBodySetForce(h->body, saved[0], saved[1], saved[2]);
        dBodySetTorque(h->body, saved[3], saved[4], saved[5]);
    }
}

/* The failure of gyro i's checks (only called when one failed). */
static emg_status apply_fail(const ode_hot *h, int i, double t, const dVector3 grav, int finite, emg_error *err)
{
    if (!finite) {
        char field[32];
        snprintf(field, sizeof field, "gyros[%d]", i);
        return emg_fail(err, EMG_ERR_NONFINITE, field,
                        "emg_ode_apply: gyro %d's body has a non-finite pose or "
                        "velocity at t = %.17g s",
                        i, t);
    }
    if (h->world_gravity) {
        emg_status s = ode_priv_check_world_gravity(grav, h->g, err);
        if (s != EMG_OK) return s;
        return emg_fail(err, EMG_ERR_INVALID, "body.gravity_mode",
                        "emg_ode_apply: gyro %d's body has its gravity mode off, so its weight would be lost", i);
    }
    return emg_fail(err, EMG_ERR_INVALID, "body.gravity_mode",
                    "emg_ode_apply: gyro %d (weight EMG_ODE_WEIGHT_FORCE) has its body's gravity mode on "
                    "again, so the world's gravity would apply its weight a second time",
                    i);
}

emg_status emg_ode_apply(emg_ode_gyros *set, double t, emg_error *err)
{
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "emg_ode_apply: the set is NULL");
    if (!isfinite(t)) return emg_fail(err, EMG_ERR_INVALID, "t", "emg_ode_apply: t = %g s is not finite", t);
    dVector3 grav;
    dWorldGetGravity(set->world, grav);
    /* the g a WORLD_GRAVITY gyro needs if the world's gravity is exactly (0, 0, -g) (else the tolerant check) */
    const double exact_g = grav[0] == 0.0 && grav[1] == 0.0 ? -(double)grav[2] : NAN;
    /* One pass over the compact array (each body's memory is touched once):
     * read the body, check it, compute its loads, keep its accumulators as
     * they were (the scratch), add. All or nothing: when a gyro fails, the
     * accumulators of those before it are put back exactly as they were. */
    for (int i = 0; i < set->capacity; ++i) {
        const ode_hot *h = &set->hot[i];
        if (!h->body) continue;
        /* the call first: no value read below has to be kept across it */
        const int gravity_mode = dBodyGetGravityMode(h->body) != 0;
        const dReal *R = h->R, *w = h->avel, *p = h->pos, *v = h->lvel;
        const int finite = body_finite(R, p, w, v);
        const int ok = finite && gravity_mode == h->world_gravity &&
            (!h->world_gravity || h->g == exact_g || ode_priv_check_world_gravity(grav, h->g, NULL) == EMG_OK);
        if (!ok) {
            restore_accumulators(set, i);
            return apply_fail(h, ode_priv_handle(set, i), t, grav, finite, err);
        }
        double *saved = set->loads[i];
        for (int k = 0; k < 3; ++k) {
            saved[k] = (double)h->facc[k];
            saved[3 + k] = (double)h->tacc[k];
        }
        /* ODE does not step a disabled body and keeps its accumulators: a load added now would wait there
         * and act all at once in the first step after it wakes */
        if (!dBodyIsEnabled(h->body)) continue;
        double l[6];
        gyro_loads(set, i, R, w, v, t, l);
        dBodyAddForce(h->body, l[0], l[1], l[2]);
        dBodyAddTorque(h->body, l[3], l[4], l[5]);
    }
    if (set->body_slots > 0) { /* the any-body path (ode_body.c) */
        const emg_status st = ode_priv_bodies_apply(set, t, err);
        if (st != EMG_OK) {
            restore_accumulators(set, set->capacity);
            return st;
        }
    }
    if (set->accurate_count > 0)
        for (int i = 0; i < set->capacity; ++i) {
            ode_gyro *g = &set->gyros[i];
            if (g->used && g->acc.on) ode_priv_pose_get(g->body, &g->acc.before);
        }
    set->applied = 1;
    set->applied_t = t;
    return EMG_OK;
}

emg_status emg_ode_model_torque(const emg_ode_gyros *set, int index, double t, unsigned terms, double torque_body[3],
                                emg_error *err)
{
    const ode_gyro *g = ode_priv_gyro_at(set, index);
    if (!g) return ode_priv_bad_index(set, index, "emg_ode_model_torque", err);
    emg_state st;
    char field[32];
    snprintf(field, sizeof field, "gyros[%d]", index);
    if (!ode_priv_body_state(g, t, &st))
        return emg_fail(err, EMG_ERR_NONFINITE, field, "emg_ode_model_torque: gyro %d's body is not finite", index);
    double c[3], rest[3];
    couples_body(g, &st, terms, c);
    emg_torque_terms(&g->model, &st, terms & (EMG_TERM_GRAVITY | EMG_TERM_LORENTZ), rest);
    for (int i = 0; i < 3; ++i) torque_body[i] = c[i] + rest[i];
    return EMG_OK;
}

emg_status emg_ode_read(const emg_ode_gyros *set, int index, double t, emg_ode_reading *out, emg_error *err)
{
    const ode_gyro *g = ode_priv_gyro_at(set, index);
    if (!g) return ode_priv_bad_index(set, index, "emg_ode_read", err);
    emg_state st;
    char field[32];
    snprintf(field, sizeof field, "gyros[%d]", index);
    if (!ode_priv_body_state(g, t, &st))
        return emg_fail(err, EMG_ERR_NONFINITE, field,
                        "emg_ode_read: gyro %d's body has a non-finite pose or "
                        "velocity at t = %.17g s",
                        index, t);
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
