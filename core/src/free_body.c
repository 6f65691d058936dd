/* The free rigid-body gyro: loads, equations of motion, RK4, invariants
 * (emgyro/free_body.h). */
#include <math.h>
#include <stddef.h>
#include "emgyro/emgyro.h"

void emg_free_inertia_cm(const emg_model *model, double inertia_cm_body[3])
{
    const double zg = model->def.com_offset;
    inertia_cm_body[0] = inertia_cm_body[1] = model->def.A - model->def.mass * zg * zg;
    inertia_cm_body[2] = model->def.C;
}

void emg_free_state_from_state(const emg_model *model, const emg_state *state, const double origin_world[3],
                               const double v_origin_world[3], emg_free_state *out)
{
    const double zg = model->def.com_offset;
    const double g_body[3] = {0.0, 0.0, zg};
    const double *w = state->w_body;
    const double vg_body[3] = {w[1] * zg, -w[0] * zg, 0.0}; /* w x (0, 0, z_G) */
    double g_world[3], vg_world[3];
    emg_quat_rotate(state->q, g_body, g_world);
    emg_quat_rotate(state->q, vg_body, vg_world);
    out->t = state->t;
    for (int i = 0; i < 3; ++i) {
        out->x_cm_world[i] = origin_world[i] + g_world[i];
        out->v_cm_world[i] = v_origin_world[i] + vg_world[i];
        out->w_body[i] = w[i];
    }
    for (int i = 0; i < 4; ++i) out->q[i] = state->q[i];
}

void emg_free_state_split(const emg_model *model, const emg_free_state *state, double origin_world[3],
                          emg_state *state_out)
{
    if (origin_world) {
        const double g_body[3] = {0.0, 0.0, model->def.com_offset};
        double g_world[3];
        emg_quat_rotate(state->q, g_body, g_world);
        for (int i = 0; i < 3; ++i) origin_world[i] = state->x_cm_world[i] - g_world[i];
    }
    if (state_out) {
        state_out->t = state->t;
        for (int i = 0; i < 4; ++i) state_out->q[i] = state->q[i];
        for (int i = 0; i < 3; ++i) state_out->w_body[i] = state->w_body[i];
    }
}

/* The loads in one pass from the rotation matrix R (body to world,
 * row-major): a world vector v has body components sum_i R[3i + j] v[i]. */
void emg_free_loads(const emg_model *model, const emg_free_state *state, unsigned terms, double force_world[3],
                    double torque_cm_body[3])
{
    double R[9];
    emg_mat_from_quat(state->q, R);
    const double *w = state->w_body;
    double fx = 0.0, fy = 0.0, fz = 0.0, sx = 0.0, sy = 0.0, sz = 0.0;
    if (terms & EMG_TERM_GRAVITY) fz -= model->def.mass * model->def.gravity; /* at G: no torque about G */
    if ((terms & EMG_TERM_LORENTZ) && model->def.charge != 0.0) {
        /* the charge at r = (0, 0, d) from G, d = l - z_G; v_Q = v_G + R (w x r), w x r = d (wy, -wx, 0);
         * F = Q v_Q x B in the world frame (so a charge at G feels exactly Q v_G x B) */
        const double *B = model->field_world, *v = state->v_cm_world;
        const double d = model->def.charge_offset - model->def.com_offset, Q = model->def.charge;
        const double a = d * w[1], b = -d * w[0];
        const double vq[3] = {v[0] + R[0] * a + R[1] * b, v[1] + R[3] * a + R[4] * b, v[2] + R[6] * a + R[7] * b};
        const double F[3] = {Q * (vq[1] * B[2] - vq[2] * B[1]), Q * (vq[2] * B[0] - vq[0] * B[2]),
                             Q * (vq[0] * B[1] - vq[1] * B[0])};
        fx += F[0];
        fy += F[1];
        fz += F[2];
        /* torque r x F about G in body axes, r = (0, 0, d): (-d F_y,body, d F_x,body, 0) */
        sx -= d * (R[1] * F[0] + R[4] * F[1] + R[7] * F[2]);
        sy += d * (R[0] * F[0] + R[3] * F[1] + R[6] * F[2]);
    }
    if ((terms & EMG_TERM_NEWTONIAN) && model->N != 0.0) { /* N c x (I_cm c) */
        const double *dir = model->newtonian_dir_world;
        double I[3];
        emg_free_inertia_cm(model, I);
        double c0 = R[0] * dir[0] + R[3] * dir[1] + R[6] * dir[2];
        double c1 = R[1] * dir[0] + R[4] * dir[1] + R[7] * dir[2];
        double c2 = R[2] * dir[0] + R[5] * dir[1] + R[8] * dir[2];
        sx += model->N * (I[2] - I[1]) * c1 * c2;
        sy += model->N * (I[0] - I[2]) * c2 * c0;
        sz += model->N * (I[1] - I[0]) * c0 * c1;
    }
    if (terms & EMG_TERM_DISSIPATIVE) {
        sx -= model->def.I1 * w[0];
        sy -= model->def.I1 * w[1];
        sz += model->def.tau3 - model->def.I3 * w[2];
    }
    double couple[3] = {sx, sy, sz};
    if ((terms & EMG_TERM_PERTURB) && model->def.perturb) {
        emg_state rot;
        emg_free_state_split(model, state, NULL, &rot);
        model->def.perturb(model, &rot, couple, model->def.perturb_ctx);
    }
    force_world[0] = fx;
    force_world[1] = fy;
    force_world[2] = fz;
    for (int i = 0; i < 3; ++i) torque_cm_body[i] = couple[i];
}

void emg_free_rhs(const emg_model *model, const emg_free_state *state, emg_free_rate *rate)
{
    double force[3], torque[3], I[3];
    emg_free_loads(model, state, EMG_TERM_ALL, force, torque);
    emg_free_inertia_cm(model, I);
    const double *w = state->w_body, inv_m = 1.0 / model->def.mass;
    for (int i = 0; i < 3; ++i) {
        rate->dx_world[i] = state->v_cm_world[i];
        rate->dv_world[i] = force[i] * inv_m;
    }
    /* Euler's equations about G: I w' = M - w x (I w) */
    rate->dw_body[0] = (torque[0] - (w[1] * I[2] * w[2] - w[2] * I[1] * w[1])) / I[0];
    rate->dw_body[1] = (torque[1] - (w[2] * I[0] * w[0] - w[0] * I[2] * w[2])) / I[1];
    rate->dw_body[2] = (torque[2] - (w[0] * I[1] * w[1] - w[1] * I[0] * w[0])) / I[2];
    const double *q = state->q; /* q * (0, w) / 2 */
    rate->dq[0] = 0.5 * (-q[1] * w[0] - q[2] * w[1] - q[3] * w[2]);
    rate->dq[1] = 0.5 * (q[0] * w[0] + q[2] * w[2] - q[3] * w[1]);
    rate->dq[2] = 0.5 * (q[0] * w[1] + q[3] * w[0] - q[1] * w[2]);
    rate->dq[3] = 0.5 * (q[0] * w[2] + q[1] * w[1] - q[2] * w[0]);
}

/* out = base + a rate, at time t. */
static void stage(const emg_free_state *base, const emg_free_rate *k, double a, double t, emg_free_state *out)
{
    out->t = t;
    for (int i = 0; i < 3; ++i) {
        out->x_cm_world[i] = base->x_cm_world[i] + a * k->dx_world[i];
        out->v_cm_world[i] = base->v_cm_world[i] + a * k->dv_world[i];
        out->w_body[i] = base->w_body[i] + a * k->dw_body[i];
    }
    for (int i = 0; i < 4; ++i) out->q[i] = base->q[i] + a * k->dq[i];
}

static int free_state_finite(const emg_free_state *s)
{
    double sum = s->t;
    for (int i = 0; i < 3; ++i) sum += s->x_cm_world[i] + s->v_cm_world[i] + s->w_body[i];
    for (int i = 0; i < 4; ++i) sum += s->q[i];
    return isfinite(sum) != 0; /* a sum of finite values that overflows is a blow-up too */
}

emg_status emg_free_rk4_step(const emg_model *model, emg_free_state *state, double h, emg_error *err)
{
    if (!(h > 0.0) || !isfinite(h))
        return emg_fail(err, EMG_ERR_INVALID, "h", "step h = %g s must be finite and > 0", h);
    emg_free_rate k1, k2, k3, k4;
    emg_free_state s;
    const double t0 = state->t;
    emg_free_rhs(model, state, &k1);
    stage(state, &k1, 0.5 * h, t0 + 0.5 * h, &s);
    emg_free_rhs(model, &s, &k2);
    stage(state, &k2, 0.5 * h, t0 + 0.5 * h, &s);
    emg_free_rhs(model, &s, &k3);
    stage(state, &k3, h, t0 + h, &s);
    emg_free_rhs(model, &s, &k4);
    emg_free_state next;
    const double c = h / 6.0;
    next.t = t0 + h;
    for (int i = 0; i < 3; ++i) {
        next.x_cm_world[i] = state->x_cm_world[i] +
            c * (k1.dx_world[i] + 2.0 * k2.dx_world[i] + 2.0 * k3.dx_world[i] + k4.dx_world[i]);
        next.v_cm_world[i] = state->v_cm_world[i] +
            c * (k1.dv_world[i] + 2.0 * k2.dv_world[i] + 2.0 * k3.dv_world[i] + k4.dv_world[i]);
        next.w_body[i] = state->w_body[i] +
            c * (k1.dw_body[i] + 2.0 * k2.dw_body[i] + 2.0 * k3.dw_body[i] + k4.dw_body[i]);
    }
    for (int i = 0; i < 4; ++i) next.q[i] = state->q[i] + c * (k1.dq[i] + 2.0 * k2.dq[i] + 2.0 * k3.dq[i] + k4.dq[i]);
    double norm = emg_quat_normalize(next.q);
    if (!(norm > 0.0) || !free_state_finite(&next))
        return emg_fail(err, EMG_ERR_NONFINITE, "state",
                        "free-body RK4 step from t = %.17g s with h = %g s gave a non-finite state "
                        "(position, velocity, quaternion or w_body)",
                        t0, h);
    *state = next;
    emg_error_clear(err);
    return EMG_OK;
}

emg_status emg_free_rk4_integrate(const emg_model *model, emg_free_state *state, double h, long steps, emg_error *err)
{
    if (steps < 0) return emg_fail(err, EMG_ERR_INVALID, "steps", "steps = %ld must be >= 0", steps);
    emg_error_clear(err);
    const double t0 = state->t;
    for (long i = 0; i < steps; ++i) {
        emg_status st = emg_free_rk4_step(model, state, h, err);
        if (st != EMG_OK) return st;
        state->t = t0 + (double)(i + 1) * h; /* no accumulated round-off in t */
    }
    return EMG_OK;
}

void emg_free_invariants_eval(const emg_model *model, const emg_free_state *state, emg_free_invariants *out)
{
    double I[3], c[3], r_world[3];
    emg_free_inertia_cm(model, I);
    const double m = model->def.mass, *v = state->v_cm_world, *w = state->w_body;
    double energy = 0.5 * m * emg_vec3_dot(v, v) + 0.5 * (I[0] * w[0] * w[0] + I[1] * w[1] * w[1] + I[2] * w[2] * w[2]);
    energy += m * model->def.gravity * state->x_cm_world[2];
    if (model->N != 0.0) {
        emg_quat_rotate_inv(state->q, model->newtonian_dir_world, c);
        energy += 0.5 * model->N * (I[0] * c[0] * c[0] + I[1] * c[1] * c[1] + I[2] * c[2] * c[2]);
    }
    out->energy = energy;
    out->axial_momentum = I[2] * w[2];
    const double r_body[3] = {0.0, 0.0, model->def.charge_offset - model->def.com_offset};
    emg_quat_rotate(state->q, r_body, r_world);
    double xq[3], bx[3];
    for (int i = 0; i < 3; ++i) xq[i] = state->x_cm_world[i] + r_world[i];
    emg_vec3_cross(model->field_world, xq, bx);
    for (int i = 0; i < 3; ++i) out->momentum_world[i] = m * v[i] + model->def.charge * bx[i];
}
