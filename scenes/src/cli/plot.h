/* plot.h: the compare command's plot (internal to the command): the data
 * CSV and the gnuplot picture drawn from it. */
#ifndef EMGYRO_CLI_PLOT_H
#define EMGYRO_CLI_PLOT_H

#include <stddef.h>
#include "emgyro/run.h"
#include "plot_env.h"

/* FILE.png -> FILE.csv (or FILE.png.csv when it does not end in .png). */
void plot_csv_path_for(const char *png, char *out, size_t size);

/* What the plot shows, from every sample: the run layer's series of a
 * comparison (emg_run_series: per series and gyro, w_norm [rad/s], theta,
 * psi (unwrapped) [rad] and err_axis [rad], each engine's largest error,
 * the step). */
typedef emg_run_series plot_values;

/* Fill pv from a comparison run with `opts` (emg_run_series_compute; pv
 * points into cmp, which must outlive it). Returns 0 or -1 (out of memory,
 * said on stderr). Free with plot_values_free. */
int plot_values_compute(const emg_scene *scene, const emg_comparison *cmp, const emg_compare_opts *opts,
                        plot_values *pv);
void plot_values_free(plot_values *pv);

/* The plot data as a wide CSV at `path` (atomic, through cli_out): t, then
 * per series and gyro the four values of pv, %.17g (numfmt_g); samples
 * after an engine failed are empty fields. Returns 0 or -1 (said on
 * stderr). */
int plot_write_csv(const char *path, const plot_values *pv);

/* Start drawing |w|(t), theta(t), psi(t) of every series and each engine's
 * axis error (log scale), from the min/max envelopes of pv's samples (at
 * pv->dt, to t_end [s]; the zoom of theta from a sample at every step of
 * its window: the comparison run again with `opts` over the window), into
 * png_path with gnuplot (pngcairo), through a temporary file; `job` is
 * plot_job_init'ed (gnuplot may be started already: plot_gnuplot_start).
 * Returns 0 (gnuplot drawing: plot_render_finish must follow), 1 when
 * gnuplot is missing (said on stderr), -1 on failure (said on stderr);
 * plot_render_abort on `job` is always safe and needed when not 0. */
int plot_draw_start(const char *png_path, const emg_scene *scene, const emg_comparison *cmp,
                    const emg_compare_opts *opts, const plot_values *pv, double t_end, plot_job *job);

/* A run's zoom of theta from a sample at every step of its window: `engine`
 * run again on `scene` at dt over [zoom->t0 = 0, zoom->t1], its samples
 * replacing what `zoom` held and [*lo, *hi] (theta's range over the
 * window [rad]). Returns 0, or -1 when that run failed or memory ran out
 * (zoom, lo and hi left as they were). */
int plot_run_zoom(const emg_engine *engine, const emg_scene *scene, double dt, plot_env *zoom, double *lo, double *hi);

#endif
