/* plot.h: the compare command's plot (internal to the command): the data
 * CSV and the gnuplot picture drawn from it. */
#ifndef EMGYRO_CLI_PLOT_H
#define EMGYRO_CLI_PLOT_H

#include <stddef.h>
#include "emgyro/run.h"
#include "plot_env.h"

/* FILE.png -> FILE.csv (or FILE.png.csv when it does not end in .png). */
void plot_csv_path_for(const char *png, char *out, size_t size);

/* What the plot shows, from every sample: per series (the reference, then
 * every engine row with a kept trajectory) and gyro, w_norm [rad/s], theta,
 * psi (unwrapped) [rad] and err_axis (the axis error against the
 * reference, emg_run_axis_error [rad]; 0 for the reference). */
typedef struct plot_values {
    int ns, G;       /* series, gyros */
    long n;          /* samples (the reference's) */
    const double *t; /* [n] s: the sample times (the reference's, not owned) */
    const emg_traj *series[EMG_COMPARE_MAX_ENGINES + 1];
    const char *names[EMG_COMPARE_MAX_ENGINES + 1]; /* "reference", engine names */
    int in_range[EMG_COMPARE_MAX_ENGINES + 1];      /* 0: an engine that failed (left out of the y ranges) */
    long len[EMG_COMPARE_MAX_ENGINES + 1];          /* samples of each series (fewer after a failure) */
    double *v; /* owned: sample i, series s, gyro g, quantity q at ((i ns + s) G + g) 4 + q
                                 (NAN past len[s]) */
} plot_values;

/* Fill pv from a comparison (on two threads, half of the series each; pv
 * points into cmp, which must outlive it). Returns 0 or -1 (out of memory,
 * said on stderr). Free with plot_values_free. */
int plot_values_compute(const emg_scene *scene, const emg_comparison *cmp, plot_values *pv);
void plot_values_free(plot_values *pv);

/* The plot data as a wide CSV at `path` (atomic, through cli_out): t, then
 * per series and gyro the four values of pv, %.17g (numfmt_g); samples
 * after an engine failed are empty fields. Returns 0 or -1 (said on
 * stderr). */
int plot_write_csv(const char *path, const plot_values *pv);

/* Start drawing |w|(t), theta(t), psi(t) of every series and each engine's
 * axis error (log scale), from the min/max envelopes of pv's samples, into
 * png_path with gnuplot (pngcairo), through a temporary file; `job` is
 * plot_job_init'ed (gnuplot may be started already: plot_gnuplot_start).
 * Returns 0 (gnuplot drawing: plot_render_finish must follow), 1 when
 * gnuplot is missing (said on stderr), -1 on failure (said on stderr);
 * plot_render_abort on `job` is always safe and needed when not 0. */
int plot_draw_start(const char *png_path, const emg_scene *scene, const emg_comparison *cmp, const plot_values *pv,
                    double t_end, plot_job *job);

#endif
