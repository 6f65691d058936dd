/* plot_env.h: what the plot draws from (internal to the command). The
 * picture is drawn from data reduced to a min/max envelope per pixel column
 * (so a nutation band too fine to resolve still shows as a band, and
 * gnuplot gets a few thousand points instead of millions); the errors and
 * the full-resolution CSV come from every sample. And the gnuplot script:
 * |w|, theta, a zoom of theta over the first nutation periods, psi, and the
 * axis error on a log scale with its range set from the data. */
#ifndef EMGYRO_CLI_PLOT_ENV_H
#define EMGYRO_CLI_PLOT_ENV_H

#include <stdio.h>
#include <sys/types.h>

#include "output.h"

/* Min/max envelope of `nvals` quantities over `ncols` equal columns of the
 * time range [t0, t1]. */
typedef struct plot_env {
    int ncols, nvals;
    double t0, t1;       /* s */
    double *lo, *hi;     /* [ncols * nvals]: smallest / largest value seen (NaN: none yet) */
    double *t_lo, *t_hi; /* [ncols * nvals] s: the time of each (NaN: none yet) */
    long *count;         /* [ncols]: samples that fell in the column */
} plot_env;

/* Allocate an empty envelope (t1 > t0, ncols >= 1, nvals >= 1). Returns 0,
 * or -1 when out of memory (nothing to free). */
int plot_env_init(plot_env *env, int ncols, int nvals, double t0, double t1);

/* Add the sample `vals` [nvals] at time t: ignored outside [t0, t1]; a NaN
 * value is skipped (an engine that stopped early); a new smallest or
 * largest value keeps its time. */
void plot_env_add(plot_env *env, double t, const double *vals);

/* Free what the envelope holds (safe on a zeroed one). */
void plot_env_free(plot_env *env);

/* What the gnuplot script draws. The envelopes hold, per series s and
 * gyro g, the four quantities w_norm, theta, psi, err_axis at value
 * (s * gyro_count + g) * 4 + q (the wide layout of the plot data,
 * plot_write_csv); the script reads them from a binary file, one block
 * per series and panel.
 * Series 0 is the reference. */
typedef struct plot_desc {
    const char *png_path;        /* where gnuplot writes (the temporary name) */
    const struct plot_env *env;  /* the envelope over [0, t_end] */
    const struct plot_env *zoom; /* the envelope over [0, t_zoom] */
    const char *scene_name;
    const char *ref_text; /* the reference, e.g. "DOP853, estimated error 5.6e-11" or "RK4 h = 3.1e-05 s" */
    double dt;            /* s: the engines' step */
    double t_end, t_zoom; /* s */
    const char *zoom_why; /* what t_zoom is, e.g. "3 nutation periods" */
    int gyro_count, gyro_shown;
    int series_count;         /* reference + engines */
    const char *const *names; /* [series_count]: "reference", engine names */
    double err_lo, err_hi;    /* rad: the axis-error panel's range (log scale) */
    double lo[3], hi[3];      /* |w| [rad/s], theta, psi [rad]: each panel's data range (padded 5 %
                                  here; not finite: gnuplot's own) */
    double zoom_lo, zoom_hi;  /* rad: theta's range over [0, t_zoom] */
    int no_reference;         /* 1: series 0 is an engine like the others (run --plot), no error panel */
    const char *data_path;    /* the binary data file the script reads (a temporary name) */
    const int *failed;        /* [series_count] or NULL: 1 for a series whose run failed (its key title says
                                 "(failed)"), 0 otherwise */
} plot_desc;

/* A description with nothing to draw yet: every pointer NULL, every count
 * 0, the data ranges empty (lo = +inf, hi = -inf: gnuplot's own range
 * unless the caller sets them), the axis-error range [1e-12, 1]. Set the
 * fields with designated names from here. */
plot_desc plot_desc_default(void);

/* Can `path` be given to gnuplot as a file name: 1 when it holds no
 * control character (0x01-0x1f, 0x7f; gnuplot's script is line-based and
 * the name is a string in it), 0 otherwise. */
int plot_path_ok(const char *path);

/* Refuse a path gnuplot cannot be given (plot_path_ok): returns 0 when it
 * is fine; otherwise -1 after printing "<who>: <option> "<path, control
 * characters as \xNN>": the path holds the control character 0xNN at
 * byte K (refused: ...)" on stderr (the caller exits 2 for a path given
 * on the command line). */
int plot_path_refused(const char *who, const char *option, const char *path);

/* Write the file name `path` (checked by plot_path_ok: no control
 * character) to f as a gnuplot single-quoted string that names that file
 * and nothing else: a relative name gets "./" before it, since gnuplot runs
 * a name starting with '|' (set output) or '<' (load, plot) as a shell
 * command and expands a leading '~'; a quote is doubled. */
void plot_gp_path(FILE *f, const char *path);

/* Write the gnuplot script for `d` to f and the data it draws to `data`
 * (binary: native doubles; d->png_path, data_path, env and zoom set).
 * Text (the scene's name, the engines') goes in as gnuplot strings, never
 * as commands: control characters become '?' and titles are noenhanced.
 * Returns 0 or -1 (write error, out of memory; EINVAL when png_path or
 * data_path fails plot_path_ok). */
int plot_script_write(FILE *f, FILE *data, const plot_desc *d);

/* The axis-error range of a plot: from 3 decades below the smallest of the
 * engines' largest errors (but not below the smallest positive error) up
 * to the decade above the largest error; [lo, hi] = [1e-12, 1] when there
 * is no positive error. `max_err` [n]: each engine's largest error;
 * `min_pos`: the smallest positive error of any engine. */
void plot_error_range(const double *max_err, int n, double min_pos, double *lo, double *hi);

struct emg_model;
struct emg_state;
/* The zoom window of theta: 3 nutation periods of the motion from `state0`
 * (emg_run_undamped_nutation_period: for a damped model, its undamped
 * initial motion's),
 * or the first tenth of [0, t_end] when there is no oracle. Sets *t_zoom
 * [s] and a few words saying which into why[size]. */
void plot_zoom_window(const struct emg_model *model, const struct emg_state *state0, double t_end, double *t_zoom,
                      char *why, size_t size);

/* Draw the picture `d` describes from the envelopes `env` (over [0,
 * t_end]) and `zoom` (over [0, t_zoom]) into png_path with gnuplot
 * (pngcairo): the PNG through a temporary file renamed when complete (a
 * symlink followed, a device or FIFO written in place), the script and
 * its data (binary) in temporary files beside it, removed at the end (d's png_path,
 * env and zoom are filled here). Returns 0; 1 when gnuplot is not on PATH ("emgyro: no plot
 * drawn: gnuplot is not installed ..." on stderr, nothing written); -1 on
 * any other failure (said on stderr, no PNG left), among them a gnuplot
 * still drawing after `timeout_s` seconds (0: plot_timeout_default of the
 * data), which is stopped with what it started (its process group) and
 * reaped. */
int plot_render(const char *png_path, plot_desc *d, const plot_env *env, const plot_env *zoom, double timeout_s);

/* The default bound [s] on gnuplot's drawing, from the doubles of data it
 * reads (`numbers`): 30 s plus 30 s per million (the data is a few hundred
 * thousand at most, 800 columns per panel). */
double plot_timeout_default(double numbers);

/* plot_render in two halves, so that other work runs while gnuplot draws:
 * plot_render_start writes the script and has gnuplot draw it (returns as
 * plot_render, except that gnuplot's own failure is told by
 * plot_render_finish); after a 0, exactly one of plot_render_finish (wait
 * for gnuplot, commit the PNG: 0 or -1) or plot_render_abort (stop that
 * gnuplot, leave no PNG) must follow. `env` and `zoom` are written out at
 * the start (free to go after it). gnuplot reads its commands on a pipe:
 * plot_gnuplot_start may start it (and its set-up: the program, its
 * libraries, the fonts) early, while the data is still being made.
 * gnuplot runs in a process group of its own; plot_render_finish waits for
 * it at most job->timeout_s seconds from the start of the drawing (0:
 * plot_timeout_default of the data), then stops the group (SIGKILL),
 * reaps gnuplot and fails with "it did not finish within S s". */
typedef struct plot_job {
    const char *png_path;
    cli_out png; /* the PNG's temporary name */
    int png_open;
    char script_path[4096]; /* the temporary script ("" when none) */
    char data_path[4096];   /* the temporary binary data file it reads ("" when none) */
    pid_t pid;              /* gnuplot, when running */
    int running;
    int spawn_error;   /* posix_spawnp's (or pipe's) error (0: started) */
    int to_gnuplot;    /* the write end of gnuplot's standard input (-1: closed) */
    int started;       /* plot_gnuplot_start was called */
    int missing;       /* gnuplot is not on PATH */
    double timeout_s;  /* s: the bound on the drawing set by the caller (--plot-timeout; 0: the default) */
    double bound_s;    /* s: the bound in force (set by plot_render_start) */
    double deadline_s; /* cli_now_s() at which plot_render_finish stops gnuplot */
} plot_job;

/* An idle job (no gnuplot, no file): call before any of the functions
 * below. */
void plot_job_init(plot_job *job);

/* Start gnuplot for `job` now, reading commands on a pipe, and have it
 * load what drawing needs (the cairo terminal and its fonts) while the
 * caller computes the data; nothing is written to disk. Returns 0 (also
 * when it could not start: plot_render_finish tells why), 1 when gnuplot
 * is not on PATH (plot_render_start says so). plot_render_start calls it
 * when the caller did not. A job started and never drawn must end with
 * plot_render_abort (which stops this gnuplot and waits for it). */
int plot_gnuplot_start(plot_job *job);

int plot_render_start(const char *png_path, plot_desc *d, const plot_env *env, const plot_env *zoom, plot_job *job);
int plot_render_finish(plot_job *job);
void plot_render_abort(plot_job *job);

#endif
