/* emgyro/run.h: run engines over a scene and judge the result. The one place
 * that drives an engine through emgyro/engine.h with sampling and the
 * blow-up guard, stores trajectories, builds the reference, and computes
 * every error metric and invariant drift; the `emgyro` command, the tests and
 * the benchmarks all go through it.
 *
 * Metrics (one definition each, docs/physics.md "Error metrics"):
 *   axis      angle [rad] between the two world-frame symmetry axes R e_z,
 *             atan2(|a x b|, a . b) (the core's emg_axis_angle);
 *   theta     |theta - theta_ref| [rad] (z-x-z Euler angles);
 *   psi       |psi - psi_ref| reduced modulo 2 pi to [0, pi] [rad], psi
 *             unwrapped sample by sample from the scene's angles;
 *   w_norm    ||w| - |w_ref|| [rad/s];
 *   w_body    |w_body - w_body_ref| [rad/s] (body axes);
 *   drifts    |I - I_ref| of energy [J], C wz and p_psi [kg m^2/s]
 *             (emg_invariants_eval), at the same time.
 * Each is the maximum over the samples (and over the gyros for the merged
 * figures) of the comparison of two runs sampled at the same instants.
 */
#ifndef EMGYRO_RUN_H
#define EMGYRO_RUN_H

#include <stddef.h>
#include "emgyro/engine.h"
#include "emgyro/oracle.h"
#include "emgyro/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- limits ------------------------------------------------------------ */

/* Most gyro-steps (steps x gyros, every engine and every reference level
 * together) one comparison or convergence study may take (about an hour of
 * RK4 on one core); checked before any work by emg_compare_check /
 * emg_converge_check. A build may lower it (-DEMG_RUN_MAX_WORK=...). */
#ifndef EMG_RUN_MAX_WORK
#define EMG_RUN_MAX_WORK 2e10
#endif
/* Most states (samples x gyros, every trajectory held at once) one
 * comparison or convergence study may store (64 bytes each: 1.3 GB). */
#define EMG_RUN_MAX_STORED_STATES 20000000L
/* Most steps of one run (t_end / h). */
#define EMG_RUN_MAX_STEPS 2e9
/* Most levels of a convergence study; most engines of one comparison. */
#define EMG_CONVERGE_MAX_LEVELS 12
#define EMG_COMPARE_MAX_ENGINES 16

/* ---- the runner -------------------------------------------------------- */

/* Called at every sampled step with the states of all gyros (gyro_count
 * entries, read through the engine interface, already checked finite and
 * within the blow-up bound) and the step number; return 0 to continue,
 * non-zero to stop the run (reported as EMG_ERR_INVALID with the message the
 * callback wrote into err). */
typedef int emg_sample_fn(void *ctx, long step, double t, const emg_state *states, int gyro_count, emg_error *err);

/* Progress hooks of a long run (all optional, NULL: none). `begin` is
 * called when a run starts with a label ("engine rk4", "reference dop853", "reference h=dt/4"),
 * `update` with the fraction done in [0, 1] every 1024 steps, `end` when
 * the run ends. When engines run in threads only the calls of one thread at
 * a time are made (under a lock), so the hooks need not be thread-safe. */
struct emg_reference;

typedef struct emg_run_hooks {
    void (*begin)(void *ctx, const char *label);
    void (*update)(void *ctx, double fraction);
    void (*end)(void *ctx);
    /* the reference finished a level (rk4: a step size, with its change
     * on halving, INFINITY after the first) or its run (dop853) */
    void (*reference_level)(void *ctx, const struct emg_reference *ref);
    void *ctx;
} emg_run_hooks;

/* Outcome of one run of an engine. */
typedef struct emg_run_info {
    int created;            /* create succeeded */
    long steps_done;        /* steps taken */
    double wall_s;          /* wall time of the stepping and the reads [s] */
    emg_engine_stats stats; /* the engine's own counters (zero if it has none) */
    int has_stats;          /* the engine has a stats callback */
    char warning[256];      /* the engine's warning at the end ("" if none) */
} emg_run_info;

/* Create `engine` for `scene`, sample at step 0, take `steps` steps of h [s],
 * sampling every `sample_every` (>= 1) steps and at the last step, destroy.
 * Each sample is checked: a non-finite state, or a kinetic energy more than
 * EMG_BLOWUP_FACTOR times the core's emg_kinetic_energy_bound (the core's
 * emg_kinetic_energy_blew_up), stops the run with
 * EMG_ERR_NONFINITE naming the engine, gyro and time. `on_sample` and
 * `hooks` may be NULL. `info` (required) is filled in every case. Returns
 * EMG_OK or the first error (err filled: create's, step's, read's, the
 * guard's, or the callback's). */
EMG_API emg_status emg_run_engine(const emg_engine *engine, const emg_scene *scene, double h, long steps,
                                  long sample_every, emg_sample_fn *on_sample, void *ctx, const emg_run_hooks *hooks,
                                  emg_run_info *info, emg_error *err);

/* The run layer's monotonic clock [s] (CLOCK_MONOTONIC, any origin): the
 * one clock of its wall times and of the phase profile. */
EMG_API double emg_run_now_s(void);

/* The phase profile: with the environment variable EMGYRO_PROFILE set (to
 * anything but "0") every run of an engine or a reference prints one line
 * on stderr, "emgyro profile: <what> thread <n> <start> .. <end> s (<length>
 * s)", its times [s] counted from t0_s (an emg_run_now_s() value: the
 * command's start), or from the first phase when this is never called.
 * Call it before any run starts. Returns 1 when the profile is on, 0 when
 * not. */
EMG_API int emg_run_profile_start(double t0_s);

/* `value` in the shortest of %.15g, %.16g, %.17g that strtod reads back as
 * the same double (0.0005, not 0.00050000000000000001; 20000004, not
 * 2e+07): the form of every number in a table or a message that must not
 * round. Writes buf (at least 32 bytes) and returns it. */
EMG_API const char *emg_run_fmt_shortest(double value, char buf[32]);

/* Number of steps of size h covering t_end (at least 1): round(t_end / h),
 * capped at LONG_MAX / 4. */
EMG_API long emg_run_steps_for(double t_end, double h);

/* Samples a run of `steps` steps sampled every `every` steps stores
 * (step 0, the multiples of every, and the last step). */
EMG_API long emg_run_sample_count(long steps, long every);

/* ---- trajectories ------------------------------------------------------ */

/* States of every gyro at the sampled steps of one run. Owns t and s. */
typedef struct emg_traj {
    int gyro_count;
    long n;       /* samples stored */
    long cap;     /* samples allocated */
    double *t;    /* [n] sample times, s */
    emg_state *s; /* [n * gyro_count]: sample i, gyro g at s[i * gyro_count + g] */
} emg_traj;

/* Allocate room for `samples` samples of `gyro_count` gyros. Returns EMG_OK,
 * or EMG_ERR_NOMEM (tr left empty, safe to free). */
EMG_API emg_status emg_traj_init(emg_traj *tr, int gyro_count, long samples, emg_error *err);

/* Free what tr owns and zero it. Accepts a zeroed trajectory. */
EMG_API void emg_traj_free(emg_traj *tr);

/* An emg_sample_fn that appends the sample to the emg_traj `ctx`; fails
 * (EMG_ERR_INVALID) when it is full. */
EMG_API int emg_traj_append(void *ctx, long step, double t, const emg_state *states, int gyro_count, emg_error *err);

/* ---- metrics ----------------------------------------------------------- */

/* The axis error: the angle [rad, 0 to pi] between the world-frame symmetry
 * axes of two states, atan2(|a x b|, a . b). */
EMG_API double emg_run_axis_error(const emg_state *a, const emg_state *b);

/* The body angular velocity error |w_body,a - w_body,b| [rad/s]. */
EMG_API double emg_run_w_body_error(const emg_state *a, const emg_state *b);

/* Euler angles (psi, theta, phi) [rad] of a state with psi and phi
 * unwrapped against prev_euler (updated in place: pass the previous output,
 * or the scene's initial angles). */
EMG_API void emg_run_euler_unwrapped(const emg_state *state, double prev_euler[3]);

/* The maxima over the samples of every metric (see the top of this file). */
typedef struct emg_run_errors {
    double axis;     /* rad */
    double theta;    /* rad */
    double psi;      /* rad, modulo 2 pi */
    double w_norm;   /* rad/s */
    double w_body;   /* rad/s */
    double d_energy; /* J */
    double d_axial;  /* kg m^2/s */
    double d_p_psi;  /* kg m^2/s */
} emg_run_errors;

/* One metric of emg_run_errors: how the command's table, its JSON and any
 * other reader name it and read it (one row per metric, in table order). */
typedef struct emg_metric {
    const char *key;    /* its key in its JSON group: "axis_world", "energy" */
    const char *column; /* its table column title: "err_axis_world[rad]" */
    const char *group;  /* its JSON group: "max_error" or "max_invariant_drift" */
    const char *unit;   /* SI unit of its value: "rad", "rad/s", "J", "kg m^2/s" */
    size_t offset;      /* offsetof(emg_run_errors, the field that holds it) */
} emg_metric;

/* The metrics of emg_run_errors, one row each, in the order of the
 * command's table and JSON; *count (required) gets their number. A static
 * table: not owned, never freed. */
EMG_API const emg_metric *emg_metric_table(int *count);

/* The value of `metric` (a row of emg_metric_table) in `errors`, in the
 * metric's unit. */
EMG_API double emg_metric_value(const emg_metric *metric, const emg_run_errors *errors);

/* Errors of a run against a reference sampled at the same instants,
 * accumulated sample by sample (so the run need not be stored). */
typedef struct emg_run_errors_acc {
    const emg_scene *scene;
    const emg_traj *ref;
    long next;                /* index of the next sample */
    double *euler;            /* [6 * gyro_count]: unwrapped angles of the run, then of the reference */
    emg_run_errors *per_gyro; /* [gyro_count] */
    emg_run_errors merged;    /* max over the gyros */
} emg_run_errors_acc;

/* Start accumulating errors against `ref` (kept, not copied). Returns EMG_OK
 * or EMG_ERR_NOMEM. */
EMG_API emg_status emg_run_errors_acc_init(emg_run_errors_acc *acc, const emg_scene *scene, const emg_traj *ref,
                                           emg_error *err);

/* Free what acc owns. Accepts a zeroed accumulator. */
EMG_API void emg_run_errors_acc_free(emg_run_errors_acc *acc);

/* An emg_sample_fn adding one sample (the next one of the reference) to the
 * emg_run_errors_acc `ctx`; samples past the reference's end are ignored. */
EMG_API int emg_run_errors_acc_add(void *ctx, long step, double t, const emg_state *states, int gyro_count,
                                   emg_error *err);

/* Errors of a stored run against a reference (both sampled alike):
 * per_gyro[gyro_count] (may be NULL) and the merged maxima. Returns EMG_OK
 * or EMG_ERR_NOMEM. */
EMG_API emg_status emg_run_errors_eval(const emg_scene *scene, const emg_traj *run, const emg_traj *ref,
                                       emg_run_errors *per_gyro, emg_run_errors *merged, emg_error *err);

/* The drift of one gyro's invariants over a run: their values at its first
 * sample and the largest |I(t) - I(first)| of each since (what `emgyro
 * run --json` reports as max_drift). Start from a zeroed struct. */
typedef struct emg_run_drift {
    long samples;         /* samples added */
    emg_invariants first; /* at the first sample */
    emg_invariants max;   /* max |I - I_first| of each: energy [J], C wz and p_psi [kg m^2/s] */
} emg_run_drift;

/* Add a sample of the gyro (its invariants, emg_invariants_eval of its
 * state) to `drift`: the first sets drift->first. */
EMG_API void emg_run_drift_add(emg_run_drift *drift, const emg_invariants *inv);

/* Largest difference between two trajectories sampled at the same times:
 * the max over samples and gyros of the axis error [rad] and of
 * |w_body - w_body,b| / max(1, |w_body,b|) (dimensionless). */
EMG_API double emg_traj_diff(const emg_traj *a, const emg_traj *b);

/* ---- the reference ----------------------------------------------------- */

/* How the reference is made. */
typedef enum emg_reference_kind {
    EMG_REF_DOP853 = 0,     /* default: the core's DOP853 (emgyro/dop853.h), error-controlled with rtol = atol =
                                tol x EMG_REF_DOP853_TOL_FACTOR, its dense output at the sample times; run again at
                                EMG_REF_DOP853_CHECK_FACTOR times that tolerance to measure its own error */
    EMG_REF_RK4_HALVING = 1 /* RK4 at dt/2^k, k = k_min, k_min + 1, ... until halving the step changes the
                                samples by less than tol (emg_traj_diff), at most k_max */
} emg_reference_kind;

/* DOP853's rtol and atol for a reference tolerance tol: tol x this (the
 * tolerance bounds the change of a converged sample; the integrator's
 * local tolerance sits three digits below it). */
#define EMG_REF_DOP853_TOL_FACTOR 1e-3
/* The check run's tolerance over the reference run's. */
#define EMG_REF_DOP853_CHECK_FACTOR 10.0
/* Smallest DOP853 rtol a reference may ask for (double precision). */
#define EMG_REF_DOP853_MIN_RTOL 1e-15
/* A DOP853 step (12 + 3 evaluations) counted as this many gyro-steps of
 * work; the fewest DOP853 steps a gyro's reference is allowed. */
#define EMG_REF_DOP853_STEP_COST 4.0
#define EMG_REF_DOP853_MIN_STEPS 1000

/* The reference run every engine is measured against. */
typedef struct emg_reference {
    emg_reference_kind kind;
    emg_traj tr;           /* the samples, owned */
    double tol;            /* the tolerance asked for */
    int converged;         /* error_estimate (dop853) or change (rk4) < tol */
    double error_estimate; /* its own estimated error (emg_traj_diff units: rad, relative w): rk4 change / 15
                             (Richardson, fourth order); dop853 change / (F^(8/9) - 1), F the check factor */
    double change;         /* emg_traj_diff between the last two rk4 levels (INFINITY after one), or between
                             the dop853 run and its check run */
    long steps;            /* rk4: steps of the accepted level; dop853: accepted steps, all gyros */
    long total_steps;      /* every step taken (rk4: all levels; dop853: with the rejected ones) */
    double wall_s;         /* wall time of it all [s] */
    /* rk4 */
    double h;     /* s: the accepted level's step */
    int halvings; /* h = dt / 2^halvings */
    /* dop853 */
    double integrator_estimate; /* the integrator's own bound: its summed local error estimates (max over
                                  gyros; pessimistic, no cancellation) */
    long rejected;              /* steps rejected by the error control */
    double h_min, h_max;        /* s: shortest and longest accepted step */
} emg_reference;

/* "dop853" or "rk4". */
EMG_API const char *emg_reference_kind_name(emg_reference_kind kind);

/* Free what ref owns. */
EMG_API void emg_reference_free(emg_reference *ref);

/* ---- comparisons and convergence studies -------------------------------- */

/* What to run: engines at step dt over `steps` steps, sampled every `every`,
 * against a reference sampled at the same instants. */
typedef struct emg_compare_opts {
    double dt;                   /* s, > 0 */
    long steps;                  /* >= 1 */
    long every;                  /* >= 1, <= steps */
    emg_reference_kind ref_kind; /* EMG_REF_DOP853 (0) or EMG_REF_RK4_HALVING */
    int ref_k_min, ref_k_max;    /* rk4 reference halvings (compare: 1 and 10; converge: levels and more) */
    double ref_tol;              /* > 0; dop853: >= EMG_REF_DOP853_MIN_RTOL / EMG_REF_DOP853_TOL_FACTOR */
    int keep_trajectories;       /* 1: keep each engine's trajectory in its row (for a plot) */
    int jobs;                    /* engines run at once (threads); <= 0: the number of online CPUs */
    const emg_run_hooks *hooks;  /* may be NULL */
} emg_compare_opts;

/* The options of a comparison with every field at its default: no step
 * (dt = 0 and steps = 0, to be set), every = 1, the DOP853 reference at
 * ref_tol = 1e-10, rk4 halvings 1 to 10, no trajectories kept, jobs = 0
 * (the online CPUs), no hooks. */
EMG_API emg_compare_opts emg_compare_opts_default(void);

/* One engine of a comparison. */
typedef struct emg_compare_row {
    const emg_engine *engine;
    int created;              /* create succeeded */
    int ok;                   /* ran to the end */
    char reason[640];         /* why not, when !ok */
    long samples;             /* samples taken (errors cover these) */
    emg_run_errors errors;    /* merged over the gyros */
    emg_run_errors *per_gyro; /* [gyro_count], owned */
    emg_traj tr;              /* the trajectory when keep_trajectories, else empty */
    long steps;               /* steps taken */
    double wall_s;            /* wall time of its run [s] */
    double wall_per_step_s;   /* wall_s / steps */
    char warning[256];        /* the engine's warning ("" if none) */
} emg_compare_row;

/* A comparison: the reference and a row per engine. Owns everything. */
typedef struct emg_comparison {
    emg_reference ref;
    int gyro_count;
    int row_count;
    emg_compare_row rows[EMG_COMPARE_MAX_ENGINES];
} emg_comparison;

/* Build the reference of `opts` for `scene` at the samples of a run of
 * opts->steps steps of opts->dt every opts->every; `engine_steps` is the
 * engine work of the command (dop853's step budget is what it leaves).
 * Returns EMG_OK (ref filled, converged or not), or the error of a failed
 * run (ref left empty). */
EMG_API emg_status emg_reference_build(const emg_scene *scene, const emg_compare_opts *opts, double engine_steps,
                                       emg_reference *ref, emg_error *err);

/* Check a comparison of `engine_count` engines before any work: its work
 * (gyro-steps of the engines, and of every rk4 reference level it may run;
 * dop853 gets the work left, at least EMG_REF_DOP853_MIN_STEPS steps a
 * gyro), the dop853 tolerance, and the states it stores at once, against
 * EMG_RUN_MAX_WORK and EMG_RUN_MAX_STORED_STATES. Returns EMG_OK, or
 * EMG_ERR_INVALID (work, ref_tol) / EMG_ERR_NOMEM (storage) with a message
 * giving the estimate. */
EMG_API emg_status emg_compare_check(const emg_scene *scene, int engine_count, const emg_compare_opts *opts,
                                     emg_error *err);

/* Build the reference and run each engine against it (emg_compare_check
 * first). A failing engine gets a row saying why (the comparison still
 * succeeds). The rows are the same, bit for bit, whatever opts->jobs.
 * Returns EMG_OK, or the check's or the reference's error (out left
 * empty). Free with emg_comparison_free. */
EMG_API emg_status emg_compare(const emg_scene *scene, const emg_engine *const *engines, int engine_count,
                               const emg_compare_opts *opts, emg_comparison *out, emg_error *err);

/* Free what a comparison owns. Accepts a zeroed one. */
EMG_API void emg_comparison_free(emg_comparison *cmp);

/* One step size of a convergence study. */
typedef struct emg_converge_level {
    double h;          /* s */
    double err_axis;   /* rad, max over samples and gyros */
    double err_w_body; /* rad/s */
    double order_axis; /* log2(err(2h) / err(h)); NAN at the first level */
    double order_w_body;
    long steps; /* steps run (up to the failure when `failed`) */
    double wall_per_step_s;
    int failed;       /* 1: this level's run failed (its errors and orders are NAN) */
    char reason[160]; /* why it failed ("" when it ran), shortened; the row's reason has the first in full */
} emg_converge_level;

/* One engine of a convergence study. */
typedef struct emg_converge_row {
    const emg_engine *engine;
    const char *status; /* "ok" (every level ran), "failed" (a level failed), "unavailable" (the engine cannot
                            run the scene; no level ran) (static strings) */
    char reason[640];   /* why not "ok": the first failed level's reason */
    double failed_h;    /* s: the step of the first level that failed (when not ok) */
    int levels_done;    /* levels tried: all of them (each says whether it failed), 0 when unavailable */
    int has_order;      /* 1: at least two successive levels ran, so an order was observed */
    emg_converge_level levels[EMG_CONVERGE_MAX_LEVELS];
    int h_independent;  /* the errors do not move with h (every |order| < 0.05) */
    int not_asymptotic; /* orders that do not settle: see emg_converge */
} emg_converge_row;

/* A convergence study: the reference and a row per engine. */
typedef struct emg_convergence {
    emg_reference ref;
    int level_count;
    int row_count;
    emg_converge_row rows[EMG_COMPARE_MAX_ENGINES];
} emg_convergence;

/* Check a convergence study of `levels` levels (steps dt, dt/2, ...)
 * before any work, as emg_compare_check. */
EMG_API emg_status emg_converge_check(const emg_scene *scene, int engine_count, int levels,
                                      const emg_compare_opts *opts, emg_error *err);

/* Run each engine at dt, dt/2, ..., dt/2^(levels-1) (2 <= levels <=
 * EMG_CONVERGE_MAX_LEVELS; steps and every scale with it) against one
 * reference, and the observed orders. A level that fails (a blow-up at h)
 * does not stop the others: the halved steps run too, and an order is
 * observed between every two successive levels that ran (has_order). An
 * engine is flagged h_independent
 * when every |order| < 0.05, and not_asymptotic when it is not
 * h-independent and its last two orders differ by more than 0.5 or the last
 * is more than 0.5 from every whole number >= 1 (the errors are not yet in
 * the regime e ~ h^p). Results identical whatever opts->jobs. Returns as
 * emg_compare. */
EMG_API emg_status emg_converge(const emg_scene *scene, const emg_engine *const *engines, int engine_count, int levels,
                                const emg_compare_opts *opts, emg_convergence *out, emg_error *err);

/* Free what a convergence study owns. */
EMG_API void emg_convergence_free(emg_convergence *cv);

/* ---- the series a plot draws (run_series.c) ------------------------------ */

/* Where each quantity of a sample of one gyro is in the rows of
 * emg_run_series_values and emg_run_series. */
enum {
    EMG_RUN_SERIES_W_NORM,   /* |w_body| [rad/s] */
    EMG_RUN_SERIES_THETA,    /* theta [rad] */
    EMG_RUN_SERIES_PSI,      /* psi, unwrapped [rad] */
    EMG_RUN_SERIES_ERR_AXIS, /* the axis error against the reference, emg_run_axis_error [rad] */
    EMG_RUN_SERIES_QUANTITIES
};

/* The quantities of `state` into v[EMG_RUN_SERIES_QUANTITIES]: |w_body|
 * [rad/s], theta and psi from `euler` (psi, theta, phi [rad], as
 * emg_run_euler_unwrapped left them for this state) and the axis error
 * against `ref` [rad] (NAN when ref is NULL). */
EMG_API void emg_run_series_values(const emg_state *state, const double euler[3], const emg_state *ref, double *v);

/* A comparison's samples as a plot draws them: per series (the reference,
 * then every engine row with a kept trajectory) and gyro, the quantities
 * of emg_run_series_values at every sample (psi unwrapped sample by sample
 * from the scene's angles; the reference's axis error is 0). */
typedef struct emg_run_series {
    int series_count, gyro_count;
    long n;                                           /* samples (the reference's) */
    const double *t;                                  /* [n] s: the sample times (the reference's, not owned) */
    const char *names[EMG_COMPARE_MAX_ENGINES + 1];   /* "reference", then the engines' names (not owned) */
    int ok[EMG_COMPARE_MAX_ENGINES + 1];              /* 0: an engine whose run failed */
    long len[EMG_COMPARE_MAX_ENGINES + 1];            /* samples of each series (fewer after a failure) */
    double max_err_axis[EMG_COMPARE_MAX_ENGINES + 1]; /* rad: each series' largest axis error over its samples
                                                         and gyros (0 for the reference) */
    double min_pos_err_axis; /* rad: the smallest positive axis error of any engine (INFINITY: none) */
    double dt;               /* s: the engines' step */
    double *v;               /* owned: sample i, series s, gyro g, quantity q at ((i series_count + s) gyro_count
                                 + g) EMG_RUN_SERIES_QUANTITIES + q (NAN past len[s]) */
} emg_run_series;

/* Fill `out` from the comparison `cmp` of `scene` run with `opts` (opts->dt
 * is the step; kept trajectories: opts->keep_trajectories), on two
 * threads, half of the series each; out points into cmp, which must
 * outlive it. Returns EMG_OK, or EMG_ERR_NOMEM (out empty, safe to free).
 * Free with emg_run_series_free. */
EMG_API emg_status emg_run_series_compute(const emg_scene *scene, const emg_comparison *cmp,
                                          const emg_compare_opts *opts, emg_run_series *out, emg_error *err);

/* Free what `series` owns (safe on a zeroed one). */
EMG_API void emg_run_series_free(emg_run_series *series);

/* The nutation period [s] of the undamped motion of `model` from `state`
 * (the exact oracle's, emg_nutation_eval, with the model's damping I1, I3,
 * tau3 set to 0) into *period, and into *damped 1 when the model has
 * damping (the period is then its undamped initial motion's), 0 otherwise.
 * Returns EMG_OK, or the oracle's error (a model it does not cover). */
EMG_API emg_status emg_run_undamped_nutation_period(const emg_model *model, const emg_state *state, double *period,
                                                    int *damped, emg_error *err);

#ifdef __cplusplus
}
#endif
#endif
