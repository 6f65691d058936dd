/* plot.h: the compare command's plot (internal to the command): the data
 * CSV and the gnuplot picture drawn from it. */
#ifndef EMGYRO_CLI_PLOT_H
#define EMGYRO_CLI_PLOT_H

#include <stddef.h>
#include "emgyro/run.h"
#include "plot_env.h"

/* FILE.png -> FILE.csv (or FILE.png.csv when it does not end in .png). */
void plot_csv_path_for(const char *png, char *out, size_t size);

/* The plot data as a wide CSV at `path` (atomic, through cli_out): t, then
 * for the reference and every engine row with a kept trajectory, per gyro:
 * w_norm [rad/s], theta, psi (unwrapped) [rad], err_axis (the axis error
 * against the reference, emg_run_axis_error [rad]; 0 for the reference).
 * Samples after an engine failed are empty fields. Returns 0 or -1 (said
 * on stderr). */
int plot_write_csv(const char *path, const emg_scene *scene, const emg_comparison *cmp);

/* Start drawing |w|(t), theta(t), psi(t) of every series and each engine's
 * axis error (log scale), from the min/max envelopes of every sample, into
 * png_path with gnuplot (pngcairo), through a temporary file. Returns 0
 * (gnuplot started: plot_render_finish or plot_render_abort on `job` must
 * follow), 1 when gnuplot is missing (said on stderr), -1 on failure (said
 * on stderr). */
int plot_draw_start(const char *png_path, const emg_scene *scene, const emg_comparison *cmp, double t_end,
                    plot_job *job);

#endif
