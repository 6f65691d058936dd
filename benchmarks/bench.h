/* benchmarks/bench.h: what the parts of emgyro_bench share (timing,
 * statistics, the results sink, the allocation counters, the benchmark
 * model). Internal to the benchmark program; not installed.
 *
 * Every figure is the median of `reps` repetitions after a warm-up, with
 * the minimum and maximum; it goes to summary.json under a dotted path
 * (the bare path holds the median, path_min and path_max the extremes) and
 * to the part's CSV file.
 */
#ifndef EMGYRO_BENCH_H
#define EMGYRO_BENCH_H

#include <stdio.h>
#include "emgyro/emgyro.h"
#include "emgyro/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Sizes and options of one run (filled by main from the command line). */
typedef struct bench_config {
    const char *out_dir;    /* folder for the CSV and JSON files (must exist) */
    const char *scenes_dir; /* folder holding lagrange-top.json and lorentz-strong.json */
    int smoke;              /* 1: tiny sizes, one repetition: checks that everything runs */
    int reps;               /* repetitions per figure (after one warm-up), >= 1 */
    int min_gyros;          /* smallest N of the engine sweeps N = min, 10 min, ... (1 in a full run) */
    int max_gyros;          /* largest N of the engine sweeps (10000 in a full run) */
    double gyro_steps;      /* ODE/Bullet sweeps: about this many gyro-steps per repetition */
} bench_config;

/* The results of a run: a flat JSON object of dotted paths (cJSON, owned)
 * and the configuration. One per run, passed to every part. */
typedef struct bench_run {
    const bench_config *config;
    void *summary;   /* cJSON object; owned, freed by bench_run_free */
    double timer_ns; /* cost of one bench_now_ns call [ns], median of a calibration */
    int failures;    /* parts that failed (not skipped) */
} bench_run;

/* Median, minimum and maximum of a sample. */
typedef struct bench_stats {
    double median, min, max;
    int n;
} bench_stats;

/* Monotonic clock [ns] (CLOCK_MONOTONIC). */
double bench_now_ns(void);

/* Statistics of values[n] (n >= 1; the array is sorted in place). */
bench_stats bench_stats_of(double *values, int n);

/* Put a number / a string / statistics under a dotted path in the summary.
 * bench_put_stats writes path (median), path_min and path_max. */
void bench_put(bench_run *run, const char *path, double value);
void bench_put_str(bench_run *run, const char *path, const char *value);
void bench_put_stats(bench_run *run, const char *path, bench_stats s);

/* The number stored under `path`: returns 1 and sets *value, or 0 if absent. */
int bench_get(const bench_run *run, const char *path, double *value);

/* printf-style path helpers: the same, with the path formatted. */
void bench_putf(bench_run *run, double value, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
void bench_put_statsf(bench_run *run, bench_stats s, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Open out_dir/name.tmp for writing; prints why and returns NULL on failure.
 * bench_close_csv closes it and, when ok is non-zero and every write
 * succeeded, renames it to out_dir/name (else removes it): no partial file
 * ever carries the final name. Returns 0, or 1 if the file could not be
 * completed. Accepts f == NULL (returns 1). */
FILE *bench_open_csv(const bench_run *run, const char *name);
int bench_close_csv(const bench_run *run, FILE *f, const char *name, int ok);

/* Allocation counters of the whole program since start (alloc_hook.c).
 * `active` is 0 when the hook is not built in (sanitizer builds): the
 * other fields are then 0 and mean nothing. */
typedef struct bench_alloc_counts {
    int active;
    long long allocations; /* malloc, calloc, realloc, posix_memalign, aligned_alloc, memalign, new */
    long long frees;       /* free of a non-NULL pointer (realloc counts as one allocation and one free) */
    long long live_bytes;  /* usable bytes currently allocated (malloc_usable_size) */
} bench_alloc_counts;

/* Snapshot of the allocation counters. */
bench_alloc_counts bench_alloc_now(void);

/* The model every cost benchmark uses: every built-in term active (weight,
 * Newtonian, Lorentz, dissipation with an axial torque), field and
 * Newtonian centre on Z, so the engines' apply paths do all their work.
 * A = 1, C = 1.3 kg m^2, m = 1 kg, z_G = 0.1 m, g = 9.81, Q = 1000 C at
 * l = 0.1 m, B = (0, 0, 1) T, N = 3 s^-2, I1 = I3 = 1e-3 N m s, tau3 = 1e-3 N m.
 * Returns EMG_OK or the model's validation error. */
emg_status bench_model(emg_model *model_out, emg_error *err);

/* Initial state number i of the benchmark gyros: theta = 0.6 rad,
 * psi = 0.37 i rad (so the N gyros differ), w_body = (0.5, 0.2, 20) rad/s. */
void bench_state(int i, emg_state *state_out);

/* Load scenes_dir/<name>.json into *scene. Prints the loader's message and
 * returns its status on failure. */
emg_status bench_load_scene(const bench_run *run, const char *name, struct emg_scene *scene);

/* The parts. Each adds its figures to `run`, writes its CSV files, prints
 * a short table on stdout, and returns 0, or 1 on a failure (a part that
 * cannot run because something is not built prints why and returns 0). */
int bench_core_run(bench_run *run);
int bench_ode_run(bench_run *run);
/* The ODE part's attach/detach and accurate-mode figures (bench_ode_extra.c; ODE initialized by the caller). */
int bench_ode_extra_run(bench_run *run, const emg_model *model);
int bench_bullet_run(bench_run *run);
int bench_mujoco_run(bench_run *run);
int bench_precision_run(bench_run *run);
/* The emgyro command's wall times (bench_cli.c): cli.default_job_s, cli.compare_no_plot_s. */
int bench_cli_run(bench_run *run);

#ifdef __cplusplus
}
#endif
#endif
