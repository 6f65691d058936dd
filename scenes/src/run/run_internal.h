/* Pieces the run layer's files share (not installed). */
#ifndef EMGYRO_RUN_INTERNAL_H
#define EMGYRO_RUN_INTERNAL_H

#include <pthread.h>

#include "emgyro/run.h"

/* With the environment variable EMGYRO_PROFILE set (not "0"): one line on
 * stderr per phase, "emgyro profile: <what> thread <n> <start> .. <end> s",
 * the times [s] from the start given to emg_run_profile_start (the
 * command's) or from the first phase. Costs nothing otherwise. */
int emg_run_profiling(void);
void emg_run_profile(const char *what, double t_start_s, double t_end_s);

/* Take (1) or release (0) the process-wide lock around engine create,
 * destroy and per-thread set-up (ODE counts its initialisations in plain
 * integers). */
void emg_run_engine_lock(int take);

/* How far a DOP853 reference run has come: samples 0 .. ready - 1 of
 * every gyro are written (failed: it stopped). Engines that compare with it
 * while it runs wait on `cond`. */
typedef struct emg_ref_progress {
    pthread_mutex_t lock;
    pthread_cond_t cond;
    long ready;
    int failed;
} emg_ref_progress;

/* A DOP853 reference in pieces (emg_compare runs them as jobs beside the
 * engines): plan_init allocates ref->tr (n samples, times set) and the
 * check run's samples; plan_main fills ref->tr (publishing to `pr`, may be
 * NULL), plan_check runs at EMG_REF_DOP853_CHECK_FACTOR x rtol, and
 * plan_finish sets ref's change and estimate from both. The result is
 * the same, bit for bit, as emg_reference_build's. */
typedef struct emg_dop853_plan {
    const emg_scene *scene;
    long n;
    double *times; /* [n] s */
    double rtol, ref_tol;
    long budget;    /* steps each run may take */
    emg_traj check; /* the check run's samples */
    emg_reference check_stats;
} emg_dop853_plan;
emg_status emg_dop853_plan_init(const emg_scene *scene, const emg_compare_opts *o, double engine_steps,
                                emg_reference *ref, emg_dop853_plan *plan, emg_error *err);
emg_status emg_dop853_plan_main(emg_dop853_plan *plan, emg_reference *ref, const emg_run_hooks *hooks,
                                emg_ref_progress *pr, emg_error *err);
emg_status emg_dop853_plan_check(emg_dop853_plan *plan, const emg_run_hooks *hooks, emg_error *err);
void emg_dop853_plan_finish(emg_dop853_plan *plan, emg_reference *ref);
void emg_dop853_plan_free(emg_dop853_plan *plan);

/* A job of emg_run_jobs: run job number `job` (0-based) with these
 * progress hooks (NULL, or a lock-guarded view of the caller's). */
typedef void emg_job_fn(void *ctx, int job, const emg_run_hooks *hooks);
/* The engine job number `job` runs. */
typedef const emg_engine *emg_job_engine_fn(void *ctx, int job);
/* The estimated cost of job number `job` (any unit; INFINITY: it must be
 * taken first, before any other job starts). */
typedef double emg_job_cost_fn(void *ctx, int job);

/* Run jobs 0 .. job_count - 1 on up to `jobs` threads (<= 0: the online
 * CPUs; 1: in the calling thread, in order). A thread calls an engine's
 * thread_begin before its first job with that engine and thread_end when
 * done; every job of the engines marked one_at_a_time runs in order in one
 * thread (one chain). On threads the chains are taken costliest first
 * (cost_of, may be NULL: in job order), so the threads end together. Each
 * job writes only its own results, so they do not depend on `jobs` or on
 * the order. */
void emg_run_jobs(int job_count, int jobs, emg_job_fn *fn, emg_job_engine_fn *engine_of, emg_job_cost_fn *cost_of,
                  void *ctx, const emg_run_hooks *hooks);

/* An engine's relative_cost (1 when unknown) times `steps` and the gyros. */
double emg_run_job_cost(const emg_engine *engine, double steps, int gyro_count);

#endif
