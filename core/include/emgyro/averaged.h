/* emgyro/averaged.h: the paper's first-order averaged predictor in closed
 * form (docs/physics.md section 6; paper 2.9-2.26 and 3.3-3.7), and a live
 * monitor of an engine's deviation from it.
 *
 * Built once from a model and an initial state (emg_avg_init), evaluated at
 * any time t in closed form (emg_avg_eval: no time stepping, O(1) cost).
 * Notation (docs/physics.md section 6): u = cos(theta0), s = sin(theta0),
 * q = Q Bz l^2 u (Lorentz), K = k + N (C-A) u (restoring), w_perp = wx + i wy.
 *
 *  - axial spin, exact for the symmetric body (C wz' = -I3 wz + tau3):
 *      wz(t) = wz0 exp(-x) + (tau3 t / C) (1 - exp(-x)) / x,  x = I3 t / C;
 *  - slow angles: theta = theta0; psi = psi0 + K \int_0^t ds / (C wz(s) - q)
 *    (the paper's logarithm 3.5, in a form stable at I3 -> 0, tau3 = 0, Q = 0);
 *    phi = phi0 + \int_0^t wz ds - u (psi - psi0);
 *  - transverse spin = forced part (regular precession) + free part (nutation):
 *      w_perp = i X exp(-i phi) + c(t),
 *      X = K s / (C wz - q + i I1),
 *      c(t) = c0 exp(i \int n_free dt - I1 t / A),
 *      n_free = ((C-A) wz - q_c) / A - u psi' + s^2 (m psi' + N (C-A)/2) / (C wz - q)
 *               + (Q Bz l^2 s / A) (theta_c(t) - theta_c(0)),
 *    with m = Q Bz l^2 / 2, psi' = K / (C wz - q), and q_c the Lorentz
 *    coefficient at the centre of the nutation, theta_c (see emg_avg). The
 *    term -u psi' is the slow rotation of the nutation amplitude of paper
 *    2.22; the s^2 (...) term is the first-order shift of the nutation
 *    frequency by the Lorentz and Newtonian torques (paper 2.23, mu_k); the
 *    last term follows the O(eps^2)-rate drift of the nutation centre,
 *    theta_c(t) - theta_c(0) = (A s K / 2)(1/beta(t)^2 - 1/beta0^2)
 *    + K s I1 \int dt / beta^2 (axial torque and damping; beta = C wz - q),
 *    through q. Without these, w_x and w_y are only O(eps) right over
 *    1/eps when N or Q is present (docs/averaged-accuracy.md).
 *
 * Valid for the symmetric body (A != C) about a fixed point, with the field
 * and the Newtonian centre on the vertical Z axis, the built-in torques
 * (weight, Newtonian, Lorentz, linear dissipation + constant axial torque)
 * and no user perturbation. The resonant case C/A = j/i needs nothing
 * special for these torques (docs/physics.md section 6). Accuracy (tested against
 * RK4, docs/averaged-accuracy.md): psi and theta to O(eps) on
 * t in [0, O(1/(eps nu))], w_x and w_y to O(eps^2) relative to wz, hence
 * |w| to O(eps^3) relative (measured), wz to rounding.
 */
#ifndef EMGYRO_AVERAGED_H
#define EMGYRO_AVERAGED_H

#include "emgyro/export.h"

#include "emgyro/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Thresholds of the predictor's refusals. Fill with emg_avg_options_default(). */
typedef struct emg_avg_options {
    double eps_max;         /* refuse when eps (see emg_avg.eps) exceeds this; default 0.1 */
    double sin_theta_min;   /* refuse when sin(theta0) is below this; default 1e-2 */
    double inertia_rel_min; /* refuse when |C - A| / A is below this (A = C); default 1e-3 */
    double beta_rel_min;    /* refuse when |C wz(t) - q| over the horizon falls below
                                 beta_rel_min * (C |wz0| + |q|); default 0.05 */
} emg_avg_options;

/* The components of the small parameter eps, each a dimensionless ratio of
 * a slow rate to the nutation frequency nu = min over the horizon of
 * |C wz(t) - q| / A [rad/s]. */
typedef struct emg_avg_eps_parts {
    double transverse; /* |w_perp(0)| / nu */
    double precession; /* |K| / (|C wz - q| nu) = |psi'| / nu (max over the horizon) */
    double newtonian;  /* |N (C-A)| / (|C wz - q| nu) */
    double lorentz;    /* |Q Bz l^2| |psi'| / (|C wz - q| nu) (the shift of the nutation frequency) */
    double damping;    /* I1 / (A nu) */
    double axial;      /* (I3 |wz0| + |tau3|) / (C |wz0| nu): relative rate of change of wz */
} emg_avg_eps_parts;

/* A built predictor. Plain data, read-only after emg_avg_init; the fields
 * are public for reading, only emg_avg_init writes them. Owns nothing. */
typedef struct emg_avg {
    /* model constants */
    double A, C;         /* kg m^2: transverse and axial moments of inertia about O */
    double K;            /* N m: restoring coefficient k + N (C-A) cos(theta0) */
    double N;            /* s^-2: Newtonian coefficient */
    double qbl2;         /* kg m^2/s: Q Bz l^2 (signed; Bz the field's world Z component) */
    double q;            /* kg m^2/s: Q Bz l^2 cos(theta0), the Lorentz term of the generating system */
    double q_c;          /* kg m^2/s: Q Bz l^2 cos(theta_c), used in the nutation frequency */
    double I1, I3, tau3; /* N m s, N m s, N m: dissipative torque (paper 3.1) */
    /* initial state */
    double t0;                 /* s: time of the initial state */
    double psi0, theta0, phi0; /* rad: z-x-z Euler angles at t0 */
    double wz0;                /* rad/s: axial spin at t0 */
    double sin_theta0, cos_theta0;
    double theta_c; /* rad: centre of the nutation at t0, theta0 - A s (psi'(0) - K/(C wz0 - q)) / (C wz0 - q)
                                 (= theta0 when the start is a regular precession) */
    double c0[2];   /* rad/s: free (nutation) part of w_perp at t0, body axes, (re, im) */
    double beta0;   /* kg m^2/s: C wz0 - q */
    double horizon; /* s: the predictor is valid on [t0, t0 + horizon] */
    double nu;      /* rad/s: nutation frequency min |C wz - q| / A over the horizon */
    double eps;     /* the small parameter: the largest of eps_parts */
    emg_avg_eps_parts eps_parts;
} emg_avg;

/* One evaluation of the prediction. */
typedef struct emg_avg_sample {
    double t;         /* s */
    double w_body[3]; /* rad/s: (wx, wy, wz), body axes */
    double euler[3];  /* rad: (psi, theta, phi), z-x-z; psi and phi continuous (not wrapped) */
    double w_norm;    /* rad/s: |w| */
    emg_state state;  /* the same as a core state (t, body-to-world quaternion, w_body) */
} emg_avg_sample;

/* The deviation of an engine's state from the prediction at the engine's time. */
typedef struct emg_avg_deviation {
    double t;            /* s: the engine state's time, where the prediction was evaluated */
    double d_psi;        /* rad: psi_engine - psi_pred, wrapped to (-pi, pi] */
    double d_theta;      /* rad: theta_engine - theta_pred */
    double d_phi;        /* rad: phi_engine - phi_pred, wrapped to (-pi, pi] */
    double d_axis;       /* rad: angle between the engine's and the predicted world symmetry axes */
    double d_w_norm;     /* rad/s: |w|_engine - |w|_pred */
    double d_w_norm_rel; /* d_w_norm / |w|_pred */
    double d_w_body;     /* rad/s: |w_body,engine - w_body,pred| */
} emg_avg_deviation;

/* Default thresholds (see emg_avg_options). */
EMG_API emg_avg_options emg_avg_options_default(void);

/* Build the predictor for `model` from `state0` (at time state0->t), valid
 * on [state0->t, state0->t + horizon], horizon [s] >= 0, with the default
 * options. Same returns as emg_avg_init_with. */
EMG_API emg_status emg_avg_init(emg_avg *out, const emg_model *model, const emg_state *state0, double horizon,
                                emg_error *err);

/* Build the predictor with the given thresholds (`opts` NULL: defaults).
 * Returns EMG_OK; EMG_ERR_INVALID for a NULL argument, a non-finite state
 * or horizon, horizon < 0, or bad options; EMG_ERR_REFUSED (err->field
 * names the cause, the message the value and the limit) when an assumption
 * fails: "perturb" (a user perturbation is set), "field_world" and "newtonian_dir_world" (a tilt,
 * emg_model_tilt: the field or the centre off the vertical), "C" (A = C
 * within inertia_rel_min), "theta" (sin(theta0) < sin_theta_min),
 * "beta" (C wz - q near zero or changing sign over the horizon),
 * "eps" (spin too slow: eps > eps_max; the message names the largest part),
 * "I3" (I3 horizon / C > 700: the closed form's exponential overflows).
 * On failure `out` is left untouched. */
EMG_API emg_status emg_avg_init_with(emg_avg *out, const emg_model *model, const emg_state *state0, double horizon,
                                     const emg_avg_options *opts, emg_error *err);

/* Evaluate the prediction at time t [s] in closed form. Returns EMG_OK;
 * EMG_ERR_INVALID for non-finite t or t outside [t0, t0 + horizon] (a
 * relative slack of 1e-9 of the horizon is allowed); EMG_ERR_NONFINITE when
 * the closed form overflows there (extreme parameters); `out` is left
 * untouched on failure. */
EMG_API emg_status emg_avg_eval(const emg_avg *avg, double t, emg_avg_sample *out, emg_error *err);

/* The live monitor: evaluate the prediction at engine_state->t and fill
 * `out` with the engine's deviation from it (angles from the engine's
 * quaternion, |w| from its w_body). Returns as emg_avg_eval, and
 * EMG_ERR_INVALID for a non-finite engine state. */
EMG_API emg_status emg_avg_deviation_eval(const emg_avg *avg, const emg_state *engine_state, emg_avg_deviation *out,
                                          emg_error *err);

#ifdef __cplusplus
}
#endif
#endif
