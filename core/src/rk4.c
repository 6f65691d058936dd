#include <math.h>
#include "emgyro/emgyro.h"

static void add_scaled(const emg_state *base, const double dq[4], const double dw[3], double a, emg_state *out)
{
    out->t = base->t;
    for (int i = 0; i < 4; ++i) out->q[i] = base->q[i] + a * dq[i];
    for (int i = 0; i < 3; ++i) out->w_body[i] = base->w_body[i] + a * dw[i];
}

emg_status emg_rk4_step(const emg_model *model, emg_state *state, double h, emg_error *err)
{
    if (!(h > 0.0) || !isfinite(h))
        return emg_fail(err, EMG_ERR_INVALID, "h", "step h = %g s must be finite and > 0", h);
    double k1q[4], k1w[3], k2q[4], k2w[3], k3q[4], k3w[3], k4q[4], k4w[3];
    emg_state s;
    emg_motion_rhs_quat(model, state, k1q, k1w);
    add_scaled(state, k1q, k1w, 0.5 * h, &s);
    s.t = state->t + 0.5 * h;
    emg_motion_rhs_quat(model, &s, k2q, k2w);
    add_scaled(state, k2q, k2w, 0.5 * h, &s);
    s.t = state->t + 0.5 * h;
    emg_motion_rhs_quat(model, &s, k3q, k3w);
    add_scaled(state, k3q, k3w, h, &s);
    s.t = state->t + h;
    emg_motion_rhs_quat(model, &s, k4q, k4w);
    emg_state next;
    next.t = state->t + h;
    for (int i = 0; i < 4; ++i) next.q[i] = state->q[i] + h / 6.0 * (k1q[i] + 2.0 * k2q[i] + 2.0 * k3q[i] + k4q[i]);
    for (int i = 0; i < 3; ++i)
        next.w_body[i] = state->w_body[i] + h / 6.0 * (k1w[i] + 2.0 * k2w[i] + 2.0 * k3w[i] + k4w[i]);
    double norm = emg_quat_normalize(next.q);
    int finite = isfinite(norm) && norm > 0.0;
    for (int i = 0; i < 3; ++i) finite = finite && isfinite(next.w_body[i]);
    finite = finite && isfinite(next.t);
    if (!finite)
        return emg_fail(err, EMG_ERR_NONFINITE, "state",
                        "RK4 step from t = %.17g s with h = %g s gave a non-finite state (t, w_body or quaternion)",
                        state->t, h);
    /* A blown-up step (h beyond RK4's stability limit): the kinetic energy
     * far above what the torques can give over h (emg_kinetic_energy_bound). */
    if (emg_kinetic_energy_blew_up(model, state, h, &next))
        return emg_fail(err, EMG_ERR_NONFINITE, "state",
                        "RK4 step from t = %.17g s with h = %g s blew up: the kinetic energy went from %.3g J to "
                        "%.3g J, more than %g times the %.3g J the torques allow (h beyond RK4's stability limit)",
                        state->t, h, emg_kinetic_energy(model, state), emg_kinetic_energy(model, &next),
                        EMG_BLOWUP_FACTOR, emg_kinetic_energy_bound(model, state, h));
    *state = next;
    emg_error_clear(err);
    return EMG_OK;
}

emg_status emg_rk4_integrate(const emg_model *model, emg_state *state, double h, long steps, emg_error *err)
{
    if (steps < 0) return emg_fail(err, EMG_ERR_INVALID, "steps", "steps = %ld must be >= 0", steps);
    emg_error_clear(err);
    double t0 = state->t;
    for (long i = 0; i < steps; ++i) {
        emg_status st = emg_rk4_step(model, state, h, err);
        if (st != EMG_OK) return st;
        state->t = t0 + (double)(i + 1) * h; /* no accumulated round-off in t */
    }
    return EMG_OK;
}
