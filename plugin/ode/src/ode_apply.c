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

static int dvec_finite(const dReal *v, int n)
{
    for (int i = 0; i < n; ++i)
        if (!isfinite((double)v[i])) return 0;
    return 1;
}

void ode_priv_pose_get(dBodyID body, ode_pose *out)
{
    const dReal *p = dBodyGetPosition(body), *q = dBodyGetQuaternion(body);
    const dReal *v = dBodyGetLinearVel(body), *w = dBodyGetAngularVel(body);
    for (int i = 0; i < 3; ++i) {
        out->p[i] = (double)p[i];
        out->v[i] = (double)v[i];
        out->w[i] = (double)w[i];
    }
    for (int i = 0; i < 4; ++i) out->q[i] = (double)q[i];
}

void ode_priv_pose_set(dBodyID body, const ode_pose *s)
{
    dQuaternion q = {s->q[0], s->q[1], s->q[2], s->q[3]};
    dBodySetPosition(body, s->p[0], s->p[1], s->p[2]);
    dBodySetQuaternion(body, q);
    dBodySetLinearVel(body, s->v[0], s->v[1], s->v[2]);
    dBodySetAngularVel(body, s->w[0], s->w[1], s->w[2]);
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
void ode_priv_apply_one(const ode_gyro *g, dBodyID body, double t)
{
    const ode_hot *h = &g->hot;
    const dReal *R = dBodyGetRotation(body);
    const dReal *w = dBodyGetAngularVel(body);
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
        const dReal *q = dBodyGetQuaternion(body);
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
        dBodyAddTorque(body, torque_world[0], torque_world[1], torque_world[2]);
    if (h->lorentz) {
        const dReal *p = dBodyGetPosition(body);
        const dReal *v = dBodyGetLinearVel(body);
        double r[3] = {h->charge_from_com * z[0], h->charge_from_com * z[1], h->charge_from_com * z[2]};
        double vq[3] = {(double)v[0] + w_world[1] * r[2] - w_world[2] * r[1],
                        (double)v[1] + w_world[2] * r[0] - w_world[0] * r[2],
                        (double)v[2] + w_world[0] * r[1] - w_world[1] * r[0]};
        const double *B = h->field_world;
        double f[3] = {h->charge * (vq[1] * B[2] - vq[2] * B[1]), h->charge * (vq[2] * B[0] - vq[0] * B[2]),
                       h->charge * (vq[0] * B[1] - vq[1] * B[0])};
        dBodyAddForceAtPos(body, f[0], f[1], f[2], (double)p[0] + r[0], (double)p[1] + r[1],
                           (double)p[2] + r[2]);
    }
    if (h->weight_force != 0.0) dBodyAddForce(body, 0.0, 0.0, -h->weight_force);
}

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
              dvec_finite(dBodyGetPosition(g->body), 3) && dvec_finite(dBodyGetLinearVel(g->body), 3))) {
            char field[32];
            snprintf(field, sizeof field, "gyros[%d]", i);
            return emg_fail(err, EMG_ERR_NONFINITE, field, "emg_ode_apply: gyro %d's body has a non-finite pose or "
                            "velocity at t = %.17g s", i, t);
        }
        if (g->hot.world_gravity) {
            emg_status s = ode_priv_check_world_gravity(grav, g->hot.g, err);
            if (s != EMG_OK) return s;
            if (!dBodyGetGravityMode(g->body))
                return emg_fail(err, EMG_ERR_INVALID, "body.gravity_mode",
                                "emg_ode_apply: gyro %d's body has its gravity mode off, so its weight would be lost",
                                i);
        } else if (dBodyGetGravityMode(g->body)) {
            return emg_fail(err, EMG_ERR_INVALID, "body.gravity_mode",
                            "emg_ode_apply: gyro %d (weight EMG_ODE_WEIGHT_FORCE) has its body's gravity mode on "
                            "again, so the world's gravity would apply its weight a second time", i);
        }
    }
    for (int i = 0; i < set->capacity; ++i) {
        ode_gyro *g = &set->gyros[i];
        if (!g->used) continue;
        if (g->acc.on) ode_priv_pose_get(g->body, &g->acc.before);
        ode_priv_apply_one(g, g->body, t);
    }
    set->applied = 1;
    set->applied_t = t;
    return EMG_OK;
}

emg_status emg_ode_model_torque(const emg_ode_gyros *set, int index, double t, unsigned terms,
                                double torque_body[3], emg_error *err)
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
        return emg_fail(err, EMG_ERR_NONFINITE, field, "emg_ode_read: gyro %d's body has a non-finite pose or "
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

