/* emgyro/dop853.h: a high-order reference integrator with error control:
 * the explicit Runge-Kutta pair of order 8 of Dormand and Prince, DOP853
 * (E. Hairer, S. P. Norsett, G. Wanner, "Solving Ordinary Differential
 * Equations I", 2nd ed., section II.10, with Hairer's coefficients), with
 * its embedded 5th- and 3rd-order error estimate and its 7th-order
 * continuous extension (dense output) for sampling at any time.
 *
 * It integrates the same equations as RK4 (emgyro/rk4.h, quaternion form,
 * every torque term at every stage) for the fixed-point model, and those of
 * emgyro/free_body.h for the free body. The quaternion is integrated as a
 * free 4-vector (the exact flow keeps its norm) and normalized in every
 * state handed out, never inside the integration (so the dense output and
 * the steps are one smooth solution).
 *
 * Cost: 12 evaluations of the equations of motion per accepted step, and
 * 3 more for the dense output (always formed, so any time inside the last
 * step can be sampled).
 *
 * Usage, sampling:
 *     emg_dop853_options o = emg_dop853_options_default();
 *     o.rtol = o.atol = 1e-13;
 *     emg_dop853_stats stats;
 *     emg_dop853_sample(&model, &state0, times, n, states_out, &o, &stats, &err);
 * or step by step: emg_dop853_init, then emg_dop853_step and
 * emg_dop853_dense / emg_dop853_current in a loop.
 */
#ifndef EMGYRO_DOP853_H
#define EMGYRO_DOP853_H

#include "emgyro/export.h"

#include "emgyro/free_body.h"
#include "emgyro/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The largest state dimension (the free body's 13: x, v, q, w). */
#define EMG_DOP853_MAX_DIM 13

/* Settings. Fill with emg_dop853_options_default(). */
typedef struct emg_dop853_options {
    double rtol;      /* relative tolerance, > 0; default 1e-12 */
    double atol;      /* absolute tolerance [units of each state component], > 0; default 1e-12. A step
                          is kept when the weighted RMS of its error estimate, component i weighted by
                          1 / (atol + rtol max(|y_i|) over the step), is <= 1 */
    double h_initial; /* s: first trial step; 0 (default): chosen from the state (Hairer's rule) */
    double h_max;     /* s: largest step; 0 (default): no limit */
    double h_fixed;   /* s: > 0: no error control, every step h_fixed (the last one shortened to land on
                          the requested time); 0 (default): adaptive. For convergence studies. */
    long max_steps;   /* accepted + rejected steps allowed per emg_dop853_sample call (or since
                          emg_dop853_init); default 100 000 000 */
} emg_dop853_options;

/* What an integration cost and how accurate it estimates itself to be. */
typedef struct emg_dop853_stats {
    long accepted;         /* steps kept */
    long rejected;         /* steps refused by the error test and retried shorter */
    long rhs_evals;        /* evaluations of the equations of motion (each evaluates every torque term) */
    double h_min;          /* s: shortest accepted step (0 before the first step) */
    double h_max;          /* s: longest accepted step */
    double error_estimate; /* sum over accepted steps of the embedded local error estimate in absolute
                               units (its weighted RMS times the largest weight's scale): a pessimistic
                               estimate of the global error, no cancellation assumed. With h_fixed the
                               estimate is still computed, only not acted on */
} emg_dop853_stats;

/* An integration in progress. Caller-allocated (about 1 KB); the fields
 * under "read-only" may be read, the rest are private. Holds a pointer to
 * the model: the model must outlive it. */
typedef struct emg_dop853 {
    /* read-only */
    double t;               /* s: time reached */
    double t_old;           /* s: start of the last accepted step (= t before the first step) */
    emg_dop853_stats stats; /* since emg_dop853_init */
    /* private */
    const emg_model *model;
    int free_body; /* 0: fixed-point model (7 components), 1: free body (13) */
    int dim;
    int rejected_last;
    double h; /* next trial step */
    emg_dop853_options opts;
    double y[EMG_DOP853_MAX_DIM];
    double f[EMG_DOP853_MAX_DIM];       /* f(t, y) */
    double cont[8][EMG_DOP853_MAX_DIM]; /* dense output of the last accepted step */
    double h_last;                      /* s: the last accepted step (0 before the first) */
    double h_nonfinite; /* s: the last trial that gave a non-finite value, until a step as long passes */
} emg_dop853;

/* Defaults: rtol = atol = 1e-12, automatic first step, no h_max, adaptive,
 * max_steps = 1e8. */
EMG_API emg_dop853_options emg_dop853_options_default(void);

/* Start integrating the fixed-point model from `state0` (at state0->t).
 * `opts` NULL means the defaults. Returns EMG_ERR_INVALID naming the field
 * (opts.rtol, opts.atol, opts.h_initial, opts.h_max, opts.h_fixed,
 * opts.max_steps, state0) for a non-positive tolerance, a negative or
 * non-finite step setting, max_steps < 1, or a non-finite state; EMG_OK
 * otherwise. */
EMG_API emg_status emg_dop853_init(emg_dop853 *ig, const emg_model *model, const emg_state *state0,
                                   const emg_dop853_options *opts, emg_error *err);

/* The same for the free body (emgyro/free_body.h) from `state0`. */
EMG_API emg_status emg_dop853_init_free(emg_dop853 *ig, const emg_model *model, const emg_free_state *state0,
                                        const emg_dop853_options *opts, emg_error *err);

/* Take one accepted step towards t_limit [s] (> ig->t, finite), never past
 * it: the step that reaches it lands on it exactly. Rejected trials are
 * retried inside the call. Returns EMG_ERR_INVALID for a bad t_limit;
 * EMG_ERR_REFUSED (field "opts.max_steps") when the step budget is spent,
 * or (field "h") when the step falls below 1e-14 |t| (the tolerances cannot
 * be met in double precision); EMG_ERR_NONFINITE (field "state") when the
 * equations give a non-finite value (with h_fixed: at once; adaptive: when
 * even ever shorter trials keep meeting it); the integration is then left
 * at its last accepted step. EMG_OK otherwise. */
EMG_API emg_status emg_dop853_step(emg_dop853 *ig, double t_limit, emg_error *err);

/* The state at time t [s] inside the last accepted step [t_old, t] from the
 * 7th-order dense output, quaternion normalized. For the fixed-point model
 * (emg_dop853_dense) or the free body (emg_dop853_dense_free; the other one
 * refuses with field "model"). EMG_ERR_INVALID (field "t") for t outside
 * the step or before any step. */
EMG_API emg_status emg_dop853_dense(const emg_dop853 *ig, double t, emg_state *out, emg_error *err);
EMG_API emg_status emg_dop853_dense_free(const emg_dop853 *ig, double t, emg_free_state *out, emg_error *err);

/* The state at ig->t (the end of the last step, the start before any),
 * quaternion normalized. EMG_ERR_INVALID (field "model") for the wrong
 * kind of integration. */
EMG_API emg_status emg_dop853_current(const emg_dop853 *ig, emg_state *out, emg_error *err);
EMG_API emg_status emg_dop853_current_free(const emg_dop853 *ig, emg_free_state *out, emg_error *err);

/* Integrate the fixed-point model from `state0` and write the state at each
 * of the n sample times t_samples[0..n-1] [s] (non-decreasing, >= state0->t,
 * finite) to out[0..n-1] (from the dense output; a sample at state0->t is
 * state0 with its quaternion normalized). The integration ends at the last
 * sample. `opts` NULL: the defaults; `stats` may be NULL. Returns the
 * errors of emg_dop853_init and emg_dop853_step, or EMG_ERR_INVALID (field
 * "t_samples[i]") for an out-of-order or non-finite time (nothing written
 * then); on a failure inside the run, out[] holds the samples before it. */
EMG_API emg_status emg_dop853_sample(const emg_model *model, const emg_state *state0, const double *t_samples, long n,
                                     emg_state *out, const emg_dop853_options *opts, emg_dop853_stats *stats,
                                     emg_error *err);

/* The same for the free body. */
EMG_API emg_status emg_dop853_sample_free(const emg_model *model, const emg_free_state *state0, const double *t_samples,
                                          long n, emg_free_state *out, const emg_dop853_options *opts,
                                          emg_dop853_stats *stats, emg_error *err);

#ifdef __cplusplus
}
#endif
#endif
