/* Pieces the run layer's files share (not installed). */
#ifndef EMGYRO_RUN_INTERNAL_H
#define EMGYRO_RUN_INTERNAL_H

#include "emgyro/run.h"

/* Monotonic wall clock [s]. */
double emg_run_now_s(void);

/* With the environment variable EMGYRO_PROFILE set (not "0"): one line on
 * stderr per phase, "emgyro profile: <what> thread <n> <start> .. <end> s",
 * the times [s] from EMGYRO_PROFILE_T0 (the command's start, set by the
 * command) or from the first phase. Costs nothing otherwise. */
int emg_run_profiling(void);
void emg_run_profile(const char *what, double t_start_s, double t_end_s);

/* Take (1) or release (0) the process-wide lock around engine create,
 * destroy and per-thread set-up (ODE counts its initialisations in plain
 * integers). */
void emg_run_engine_lock(int take);

/* A job of emg_run_jobs: run job number `job` (0-based) with these
 * progress hooks (NULL, or a lock-guarded view of the caller's). */
typedef void emg_job_fn(void *ctx, int job, const emg_run_hooks *hooks);
/* The engine job number `job` runs. */
typedef const emg_engine *emg_job_engine_fn(void *ctx, int job);

/* Run jobs 0 .. job_count - 1 on up to `jobs` threads (<= 0: the online
 * CPUs; 1: in the calling thread, in order). A thread calls an engine's
 * thread_begin before its first job with that engine and thread_end when
 * done; every job of the engines marked one_at_a_time runs in order in one
 * thread. Each job writes only its own results, so they do not depend on
 * `jobs`. */
void emg_run_jobs(int job_count, int jobs, emg_job_fn *fn, emg_job_engine_fn *engine_of, void *ctx,
                  const emg_run_hooks *hooks);

#endif
