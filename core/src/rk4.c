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

/* One step, `err` written only on failure (the callers clear it on success). */
static inline emg_status rk4_step(const emg_model *model, emg_state *state, double h, emg_error *err)
{
    if (!(h > 0.0) || !isfinite(h))
        return emg_fail(err, EMG_ERR_INVALID, "h", "step h = %g s must be finite and > 0", h);
    const kernel_inertia inertia = kernel_inertia_of(model);
    /* kNq hold twice the quaternion rates (kernel_rhs_quat2), so their factors are halved */
    double k1q[4], k1w[3], k2q[4], k2w[3], k3q[4], k3w[3], k4q[4], k4w[3];
    const double t0 = state->t, half = 0.5 * h, quarter = 0.25 * h;
    emg_state s;
    kernel_rhs_quat2(model, &inertia, state, k1q, k1w);
    s.t = t0 + half;
    for (int i = 0; i < 4; ++i) s.q[i] = state->q[i] + quarter * k1q[i];
    for (int i = 0; i < 3; ++i) s.w_body[i] = state->w_body[i] + half * k1w[i];
    kernel_rhs_quat2(model, &inertia, &s, k2q, k2w);
    for (int i = 0; i < 4; ++i) s.q[i] = state->q[i] + quarter * k2q[i];
    for (int i = 0; i < 3; ++i) s.w_body[i] = state->w_body[i] + half * k2w[i];
    kernel_rhs_quat2(model, &inertia, &s, k3q, k3w);
    s.t = t0 + h;
    for (int i = 0; i < 4; ++i) s.q[i] = state->q[i] + half * k3q[i];
    for (int i = 0; i < 3; ++i) s.w_body[i] = state->w_body[i] + h * k3w[i];
    kernel_rhs_quat2(model, &inertia, &s, k4q, k4w);
    /* the new state, into s (the last stage is no longer needed) */
    const double h6 = h / 6.0, h12 = 0.5 * h6;
    for (int i = 0; i < 4; ++i) s.q[i] = state->q[i] + h12 * (k1q[i] + 2.0 * k2q[i] + 2.0 * k3q[i] + k4q[i]);
    for (int i = 0; i < 3; ++i) s.w_body[i] = state->w_body[i] + h6 * (k1w[i] + 2.0 * k2w[i] + 2.0 * k3w[i] + k4w[i]);
    const double n2 = (s.q[0] * s.q[0] + s.q[1] * s.q[1]) + (s.q[2] * s.q[2] + s.q[3] * s.q[3]);
    if (!(n2 > 0.0) || !isfinite(n2 + s.w_body[0] + s.w_body[1] + s.w_body[2] + s.t))
        return emg_fail(err, EMG_ERR_NONFINITE, "state",
                        "RK4 step from t = %.17g s with h = %g s gave a non-finite state (t, w_body or quaternion)", t0,
                        h);
    const double inv_norm = fabs(n2 - 1.0) < NORM_NEWTON_BAND ? 1.5 - 0.5 * n2 : 1.0 / sqrt(n2);
    for (int i = 0; i < 4; ++i) s.q[i] *= inv_norm;
    /* A blown-up step (h beyond RK4's stability limit): the kinetic energy far above what the torques can
     * give over h (emg_kinetic_energy_blew_up, written out: it is checked every step). */
    if (!model->def.perturb) {
        const double A = model->def.A, C = model->def.C, tau3 = fabs(model->def.tau3);
        const double T0 = kinetic(A, C, state->w_body), T1 = kinetic(A, C, s.w_body);
        const double vmax = fabs(model->k) + 0.5 * fabs(model->N * (C - A));
        const double bound = T0 + 2.0 * vmax + tau3 * h * (fabs(state->w_body[2]) + tau3 * h * inertia.inv_c);
        if (T1 > EMG_BLOWUP_FACTOR * bound + 1e-9 * (A + C))
            return emg_fail(err, EMG_ERR_NONFINITE, "state",
                            "RK4 step from t = %.17g s with h = %g s blew up: the kinetic energy went from %.3g J to "
                            "%.3g J, more than %g times the %.3g J the torques allow (h beyond RK4's stability "
                            "limit)",
                            t0, h, T0, T1, EMG_BLOWUP_FACTOR, bound);
    }
    *state = s;
    return EMG_OK;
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
