#include <math.h>
#include "emgyro/emgyro.h"
#include "kernel.h"

/* Kinetic energy of w about O: emg_kinetic_energy's formula. */
static inline double kinetic(double A, double C, const double w[3])
{
    return 0.5 * (A * (w[0] * w[0] + w[1] * w[1]) + C * w[2] * w[2]);
}

/* |q|^2 within this of 1 (RK4 changes the norm by O(h^5) a step): one Newton
 * step for 1/sqrt(|q|^2), 1 - (n2 - 1)/2, is exact to (3/8)(n2 - 1)^2 <
 * 4e-19, below round-off; further out, the division by sqrt. */
#define NORM_NEWTON_BAND 1e-9

/* The stage arithmetic on the 4-vector (quaternion) and 3-vector (angular
 * velocity) parts, written out component by component: a loop here is
 * vectorised in pairs that load the stages' scalar results back from
 * memory, which stalls store forwarding on the step's critical path. */
static inline void copy4(const double x[4], double out[4])
{
    out[0] = x[0];
    out[1] = x[1];
    out[2] = x[2];
    out[3] = x[3];
}

static inline void copy3(const double x[3], double out[3])
{
    out[0] = x[0];
    out[1] = x[1];
    out[2] = x[2];
}

/* out = y + a x */
static inline void axpy4(const double y[4], double a, const double x[4], double out[4])
{
    out[0] = y[0] + a * x[0];
    out[1] = y[1] + a * x[1];
    out[2] = y[2] + a * x[2];
    out[3] = y[3] + a * x[3];
}

static inline void axpy3(const double y[3], double a, const double x[3], double out[3])
{
    out[0] = y[0] + a * x[0];
    out[1] = y[1] + a * x[1];
    out[2] = y[2] + a * x[2];
}

/* sum = sum + 2 x */
static inline void add_twice4(const double x[4], double sum[4])
{
    sum[0] = sum[0] + 2.0 * x[0];
    sum[1] = sum[1] + 2.0 * x[1];
    sum[2] = sum[2] + 2.0 * x[2];
    sum[3] = sum[3] + 2.0 * x[3];
}

static inline void add_twice3(const double x[3], double sum[3])
{
    sum[0] = sum[0] + 2.0 * x[0];
    sum[1] = sum[1] + 2.0 * x[1];
    sum[2] = sum[2] + 2.0 * x[2];
}

/* x = a x */
static inline void scale4(double a, double x[4])
{
    x[0] *= a;
    x[1] *= a;
    x[2] *= a;
    x[3] *= a;
}

/* sum = sum + x */
static inline void add4(const double x[4], double sum[4])
{
    sum[0] = sum[0] + x[0];
    sum[1] = sum[1] + x[1];
    sum[2] = sum[2] + x[2];
    sum[3] = sum[3] + x[3];
}

static inline void add3(const double x[3], double sum[3])
{
    sum[0] = sum[0] + x[0];
    sum[1] = sum[1] + x[1];
    sum[2] = sum[2] + x[2];
}

/* One stage's rates at (t, q, w): kq twice the quaternion rate, kw the
 * angular acceleration. `with_perturb` is a constant in each copy of the
 * step: 0 for a model without a user perturbation, whose stages then call
 * nothing, so the stage states stay in registers and the model's fields are
 * loaded once per step; 1 adds the perturbation's torque. */
KERNEL_INLINE void rk4_stage(const emg_model *model, const kernel_inertia *inertia, int with_perturb, double t,
                             const double q[4], const double w[3], double kq[4], double kw[3])
{
    const emg_state s = {t, {q[0], q[1], q[2], q[3]}, {w[0], w[1], w[2]}};
    double torque[3];
    kernel_torque_terms(model, &s, with_perturb ? EMG_TERM_ALL : EMG_TERM_ALL & ~EMG_TERM_PERTURB, torque);
    kernel_euler_equations(inertia, w, torque, kw);
    kernel_quat_rate2(q, w, kq);
}

/* One step, `err` written only on failure (the callers clear it on
 * success); with_perturb: 1 if the model has a user perturbation (then the
 * blow-up bound is not checked: the perturbation's size is unknown). */
KERNEL_INLINE emg_status rk4_step_with(const emg_model *model, emg_state *state, double h, int with_perturb,
                                       emg_error *err)
{
    if (!(h > 0.0) || !isfinite(h))
        return emg_fail(err, EMG_ERR_INVALID, "h", "step h = %g s must be finite and > 0", h);
    const kernel_inertia inertia = kernel_inertia_of(model);
    const double t0 = state->t, half = 0.5 * h, quarter = 0.25 * h;
    const double q0[4] = {state->q[0], state->q[1], state->q[2], state->q[3]};
    const double w0[3] = {state->w_body[0], state->w_body[1], state->w_body[2]};
    /* kq hold twice the quaternion rates (kernel_quat_rate2), so their factors are halved; sum* gather
     * k1 + 2 k2 + 2 k3 + k4 in that order as the stages go */
    double kq[4], kw[3], sq[4], sw[3], sumq[4], sumw[3];
    rk4_stage(model, &inertia, with_perturb, t0, q0, w0, kq, kw);
    copy4(kq, sumq);
    copy3(kw, sumw);
    axpy4(q0, quarter, kq, sq);
    axpy3(w0, half, kw, sw);
    rk4_stage(model, &inertia, with_perturb, t0 + half, sq, sw, kq, kw);
    add_twice4(kq, sumq);
    add_twice3(kw, sumw);
    axpy4(q0, quarter, kq, sq);
    axpy3(w0, half, kw, sw);
    rk4_stage(model, &inertia, with_perturb, t0 + half, sq, sw, kq, kw);
    add_twice4(kq, sumq);
    add_twice3(kw, sumw);
    axpy4(q0, half, kq, sq);
    axpy3(w0, h, kw, sw);
    const double t1 = t0 + h;
    rk4_stage(model, &inertia, with_perturb, t1, sq, sw, kq, kw);
    /* the new state: y0 + (h / 6) (k1 + 2 k2 + 2 k3 + k4) */
    const double h6 = h / 6.0, h12 = 0.5 * h6;
    double q1[4], w1[3];
    add4(kq, sumq);
    add3(kw, sumw);
    axpy4(q0, h12, sumq, q1);
    axpy3(w0, h6, sumw, w1);
    const double n2 = (q1[0] * q1[0] + q1[1] * q1[1]) + (q1[2] * q1[2] + q1[3] * q1[3]);
    if (!(n2 > 0.0) || !isfinite(n2 + w1[0] + w1[1] + w1[2] + t1))
        return emg_fail(err, EMG_ERR_NONFINITE, "state",
                        "RK4 step from t = %.17g s with h = %g s gave a non-finite state (t, w_body or quaternion)", t0,
                        h);
    const double inv_norm = fabs(n2 - 1.0) < NORM_NEWTON_BAND ? 1.5 - 0.5 * n2 : 1.0 / sqrt(n2);
    scale4(inv_norm, q1);
    /* A blown-up step (h beyond RK4's stability limit): the kinetic energy far above what the torques can
     * give over h (emg_kinetic_energy_blew_up, written out: it is checked every step). */
    if (!with_perturb) {
        const double A = model->def.A, C = model->def.C, tau3 = fabs(model->def.tau3);
        const double T0 = kinetic(A, C, w0), T1 = kinetic(A, C, w1);
        const double vmax = fabs(model->k) + 0.5 * fabs(model->N * (C - A));
        const double bound = T0 + 2.0 * vmax + tau3 * h * (fabs(w0[2]) + tau3 * h * inertia.inv_c);
        if (T1 > EMG_BLOWUP_FACTOR * bound + 1e-9 * (A + C))
            return emg_fail(err, EMG_ERR_NONFINITE, "state",
                            "RK4 step from t = %.17g s with h = %g s blew up: the kinetic energy went from %.3g J to "
                            "%.3g J, more than %g times the %.3g J the torques allow (h beyond RK4's stability "
                            "limit)",
                            t0, h, T0, T1, EMG_BLOWUP_FACTOR, bound);
    }
    state->t = t1;
    for (int i = 0; i < 4; ++i) state->q[i] = q1[i];
    for (int i = 0; i < 3; ++i) state->w_body[i] = w1[i];
    return EMG_OK;
}

/* One step: the copy of the step without calls in its stages for a model
 * without a user perturbation, the other one for a model with one. */
static inline emg_status rk4_step(const emg_model *model, emg_state *state, double h, emg_error *err)
{
    return model->def.perturb ? rk4_step_with(model, state, h, 1, err) : rk4_step_with(model, state, h, 0, err);
}

emg_status emg_rk4_step(const emg_model *model, emg_state *state, double h, emg_error *err)
{
    emg_status st = rk4_step(model, state, h, err);
    if (st == EMG_OK) emg_error_clear(err);
    return st;
}

emg_status emg_rk4_integrate(const emg_model *model, emg_state *state, double h, long steps, emg_error *err)
{
    if (steps < 0) return emg_fail(err, EMG_ERR_INVALID, "steps", "steps = %ld must be >= 0", steps);
    emg_error_clear(err);
    double t0 = state->t;
    for (long i = 0; i < steps; ++i) {
        emg_status st = rk4_step(model, state, h, err);
        if (st != EMG_OK) return st;
        state->t = t0 + (double)(i + 1) * h; /* no accumulated round-off in t */
    }
    return EMG_OK;
}
