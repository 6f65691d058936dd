/* The plot's reduced data, its gnuplot script and the drawing (see
 * plot_env.h). */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE /* syscall (pidfd_open) */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "emgyro/oracle.h"
#include "numfmt.h"
#include "plot_env.h"
#include "output.h"

extern char **environ;

int plot_env_init(plot_env *env, int ncols, int nvals, double t0, double t1)
{
    memset(env, 0, sizeof *env);
    if (ncols < 1 || nvals < 1 || !(t1 > t0)) return -1;
    env->ncols = ncols;
    env->nvals = nvals;
    env->t0 = t0;
    env->t1 = t1;
    size_t n = (size_t)ncols * (size_t)nvals;
    env->lo = malloc(n * sizeof *env->lo);
    env->hi = malloc(n * sizeof *env->hi);
    env->count = calloc((size_t)ncols, sizeof *env->count);
    if (!env->lo || !env->hi || !env->count) {
        plot_env_free(env);
        return -1;
    }
    for (size_t i = 0; i < n; ++i) env->lo[i] = env->hi[i] = NAN;
    return 0;
}

void plot_env_add(plot_env *env, double t, const double *vals)
{
    if (!(t >= env->t0 && t <= env->t1)) return;
    int c = (int)((t - env->t0) / (env->t1 - env->t0) * env->ncols);
    if (c >= env->ncols) c = env->ncols - 1;
    if (c < 0) c = 0;
    env->count[c] += 1;
    double *lo = &env->lo[(size_t)c * (size_t)env->nvals], *hi = &env->hi[(size_t)c * (size_t)env->nvals];
    for (int k = 0; k < env->nvals; ++k) {
        double v = vals[k];
        if (isnan(v)) continue;
        if (isnan(lo[k]) || v < lo[k]) lo[k] = v;
        if (isnan(hi[k]) || v > hi[k]) hi[k] = v;
    }
}

/* plot_env_write_cols for the values first, first + stride, ... (count of
 * them). */
static int env_write(const plot_env *env, int first, int count, int stride, FILE *f)
{
    char text[32];
    for (int c = 0; c < env->ncols; ++c) {
        if (env->count[c] == 0) continue;
        double t = env->t0 + (c + 0.5) * (env->t1 - env->t0) / env->ncols;
        for (int side = 0; side < 2; ++side) {
            const double *v = &(side ? env->hi : env->lo)[(size_t)c * (size_t)env->nvals];
            numfmt_g(t, 9, text);
            if (fputs(text, f) == EOF) return -1;
            for (int i = 0; i < count; ++i) {
                int k = first + i * stride;
                if (isnan(v[k])) {
                    memcpy(text, ",NaN", 5);
                } else {
                    text[0] = ',';
                    numfmt_g(v[k], 9, text + 1);
                }
                if (fputs(text, f) == EOF) return -1;
            }
            if (fputc('\n', f) == EOF) return -1;
        }
    }
    return ferror(f) ? -1 : 0;
}

int plot_env_write_cols(const plot_env *env, int first, int count, FILE *f)
{
    return env_write(env, first, count, 1, f);
}

int plot_env_write(const plot_env *env, FILE *f) { return plot_env_write_cols(env, 0, env->nvals, f); }

void plot_env_free(plot_env *env)
{
    free(env->lo);
    free(env->hi);
    free(env->count);
    memset(env, 0, sizeof *env);
}

void plot_error_range(const double *max_err, int n, double min_pos, double *lo, double *hi)
{
    double top = 0.0, best = INFINITY;
    for (int i = 0; i < n; ++i)
        if (max_err[i] > 0.0 && isfinite(max_err[i])) {
            top = fmax(top, max_err[i]);
            best = fmin(best, max_err[i]);
        }
    if (!(top > 0.0)) {
        *lo = 1e-12;
        *hi = 1.0;
        return;
    }
    double floor_value = best * 1e-3;
    if (min_pos > 0.0 && min_pos > floor_value) floor_value = min_pos;
    *hi = pow(10.0, ceil(log10(top) - 1e-9));
    *lo = pow(10.0, floor(log10(floor_value)));
    if (*lo >= *hi) *lo = *hi / 10.0;
}

/* Is c a control character (0x01-0x1f, 0x7f)? gnuplot reads its script
 * line by line: a newline (or any other control byte) inside a string
 * would end the string's line and start a command. */
static int is_control(unsigned char c) { return c < 0x20 || c == 0x7f; }

/* Write text `s` (a title: a scene's name, an engine's) as a gnuplot
 * single-quoted string, where nothing but '' is special (no backquote or
 * macro substitution, no escapes): a quote doubled, every control
 * character written as '?', so the text stays one string on one line. */
static void gp_quoted(FILE *f, const char *s)
{
    fputc('\'', f);
    for (; *s; ++s) {
        unsigned char c = (unsigned char)*s;
        if (c == '\'') fputc('\'', f);
        fputc(is_control(c) ? '?' : c, f);
    }
    fputc('\'', f);
}

/* Write the file name `path` (checked by plot_path_ok: no control
 * character) as a gnuplot single-quoted string that names that file and
 * nothing else: a relative name gets "./" before it, since gnuplot runs a
 * name starting with '|' (set output) or '<' (load, plot) as a shell
 * command and expands a leading '~'. */
static void gp_path(FILE *f, const char *path)
{
    fputc('\'', f);
    if (path[0] != '/') fputs("./", f);
    for (const char *c = path; *c; ++c) {
        if (*c == '\'') fputc('\'', f);
        fputc(*c, f);
    }
    fputc('\'', f);
}

int plot_path_ok(const char *path)
{
    for (const unsigned char *c = (const unsigned char *)path; *c; ++c)
        if (is_control(*c)) return 0;
    return 1;
}

int plot_path_refused(const char *who, const char *option, const char *path)
{
    if (plot_path_ok(path)) return 0;
    size_t at = 0;
    while (!is_control((unsigned char)path[at])) ++at;
    fprintf(stderr, "%s: %s \"", who, option);
    for (const unsigned char *c = (const unsigned char *)path; *c; ++c) {
        if (is_control(*c)) fprintf(stderr, "\\x%02x", *c);
        else fputc(*c, stderr);
    }
    fprintf(stderr,
            "\": the path holds the control character 0x%02x at byte %zu (refused: gnuplot reads the "
            "path in its script; allowed: a path without bytes 0x01-0x1f and 0x7f)\n",
            (unsigned char)path[at], at);
    return -1;
}

/* A fixed colour, dash pattern and point type per engine, so plots of
 * different scenes read alike and two engines with the same curve (ode and
 * ode-quick on a slow top) can still be told apart. */
typedef struct engine_style {
    const char *name, *rgb;
    int dash, point;
} engine_style;

static engine_style style_of(const char *name, int index)
{
    static const engine_style k[] = {
        {"rk4", "#1f77b4", 1, 7},
        {"averaged", "#d62728", 2, 5},
        {"ode", "#2ca02c", 3, 9},
        {"ode-quick", "#ff7f0e", 4, 11},
        {"bullet", "#9467bd", 5, 13},
        {"mujoco-euler", "#8c564b", 6, 4},
        {"mujoco-implicit", "#e377c2", 7, 6},
        {"mujoco-rk4", "#17becf", 8, 8},
        {"ode-accurate", "#000000", 1, 10},
        {"ode-quick-accurate", "#7f7f7f", 2, 12},
        {"bullet-accurate", "#bcbd22", 3, 2},
    };
    for (size_t i = 0; i < sizeof k / sizeof k[0]; ++i)
        if (strcmp(k[i].name, name) == 0) return k[i];
    engine_style other = {name, "#000000", 1 + index % 8, 1 + index % 13};
    return other;
}

/* "set yrange [lo:hi]" padded by 5 % of the span (a flat curve: by 1e-3
 * of its size), or autoscale when the range is unknown. */
static void yrange(FILE *f, double lo, double hi)
{
    if (!isfinite(lo) || !isfinite(hi) || lo > hi) {
        fprintf(f, "set autoscale y\n");
        return;
    }
    double pad = 0.05 * (hi - lo);
    if (!(pad > 0.0)) pad = fmax(1e-3 * fabs(hi), 1e-12);
    fprintf(f, "set yrange [%.17g:%.17g]\n", lo - pad, hi + pad);
}

/* Where a block of the binary data file is: its first byte, rows, and
 * doubles per row (t, then one per gyro shown). */
typedef struct block_ref {
    long offset, rows;
    int cols;
} block_ref;

/* One panel: quantity q (0 |w|, 1 theta, 2 psi, 3 axis error) of every
 * series from its block refs[s * 4 + q] of the data file. */
static void panel(FILE *f, const plot_desc *d, const block_ref *refs, int q)
{
    fprintf(f, "plot ");
    int first = 1;
    for (int s = 0; s < d->series_count; ++s) {
        if (q == 3 && s == 0 && !d->no_reference) continue; /* the reference has no error */
        engine_style st = style_of(d->names[s], s);
        for (int g = 0; g < d->gyro_shown; ++g) {
            int col = 2 + g;
            if (!first) fprintf(f, ", \\\n     ");
            first = 0;
            const block_ref *b = &refs[s * 4 + q];
            gp_path(f, d->data_path);
            fprintf(f, " binary skip=%ld record=%ld format='", b->offset, b->rows);
            for (int k = 0; k < b->cols; ++k) fprintf(f, "%%float64");
            fprintf(f, "'");
            char title[160];
            const char *label = s == 0 && !d->no_reference ? "reference" : d->names[s];
            const char *failed = d->failed && d->failed[s] ? " (failed)" : "";
            if (d->gyro_count > 1) snprintf(title, sizeof title, "%s gyro %d%s", label, g, failed);
            else snprintf(title, sizeof title, "%s%s", label, failed);
            if (s == 0 && !d->no_reference) {
                fprintf(f, " using 1:%d with lines lw 5 lc rgb '#c8c8c8' title ", col);
            } else {
                /* a point every 40 rows: each engine its own shape, visible where curves coincide */
                const char *y = q == 3 ? "($%d > 0 ? $%d : 1/0)" : "%d";
                char ycol[64];
                snprintf(ycol, sizeof ycol, y, col, col);
                fprintf(f, " using 1:%s with linespoints lw 1.5 lc rgb '%s' dt %d pt %d ps 0.9 pi 40 title ", ycol,
                        st.rgb, st.dash, st.point + g);
            }
            gp_quoted(f, title);
            fprintf(f, " noenhanced");
        }
    }
    if (first) fprintf(f, "NaN notitle");
    fprintf(f, "\n");
}

/* The envelope `env` into the binary data file (native doubles, gnuplot's
 * default), one block per series s and quantity q of `quantities`, its
 * place in refs[s * 4 + q]: a row per column holding samples and side (its
 * min, then its max, at the column's centre time: a line through them
 * draws the band), t and q of each gyro shown, NaN where a value had no
 * sample (gnuplot reads the rows as they are: no text to parse). A block
 * without a row gets one row of NaN (gnuplot refuses an empty record).
 * *offset: the file's length so far. */
static int write_blocks(FILE *data, const plot_desc *d, const plot_env *env, const int *quantities, int nq,
                        block_ref *refs, long *offset)
{
    int per_series = d->gyro_count * 4, cols = 1 + d->gyro_shown;
    double row[5];
    for (int s = 0; s < d->series_count; ++s)
        for (int iq = 0; iq < nq; ++iq) {
            int q = quantities[iq];
            if (q == 3 && s == 0 && !d->no_reference) continue; /* the reference has no error */
            block_ref *b = &refs[s * 4 + q];
            b->offset = *offset;
            b->rows = 0;
            b->cols = cols;
            for (int c = 0; c < env->ncols; ++c) {
                if (env->count[c] == 0) continue;
                row[0] = env->t0 + (c + 0.5) * (env->t1 - env->t0) / env->ncols;
                for (int side = 0; side < 2; ++side) {
                    const double *v = &(side ? env->hi : env->lo)[(size_t)c * (size_t)env->nvals];
                    for (int g = 0; g < d->gyro_shown; ++g) row[1 + g] = v[s * per_series + g * 4 + q];
                    if (fwrite(row, sizeof row[0], (size_t)cols, data) != (size_t)cols) return -1;
                    b->rows += 1;
                }
            }
            if (b->rows == 0) {
                for (int k = 0; k < cols; ++k) row[k] = NAN;
                if (fwrite(row, sizeof row[0], (size_t)cols, data) != (size_t)cols) return -1;
                b->rows = 1;
            }
            *offset += b->rows * cols * (long)sizeof row[0];
        }
    return ferror(data) ? -1 : 0;
}

int plot_script_write(FILE *f, FILE *data, const plot_desc *d)
{
    static const int all[4] = {0, 1, 2, 3}, theta[1] = {1};
    if (!plot_path_ok(d->png_path) || !plot_path_ok(d->data_path)) {
        errno = EINVAL; /* a file name gnuplot could not be given as data */
        return -1;
    }
    block_ref *refs = calloc((size_t)d->series_count * 8, sizeof *refs); /* the envelope's, then the zoom's */
    if (!refs) return -1;
    long offset = 0;
    if (write_blocks(data, d, d->env, all, d->no_reference ? 3 : 4, refs, &offset) != 0 ||
        write_blocks(data, d, d->zoom, theta, 1, refs + (size_t)d->series_count * 4, &offset) != 0) {
        free(refs);
        return -1;
    }
    const block_ref *env_refs = refs, *zoom_refs = refs + (size_t)d->series_count * 4;
    fprintf(f, "set terminal pngcairo size 1200,1900 enhanced font 'Sans,11'\nset output ");
    gp_path(f, d->png_path);
    fprintf(f, "\nset key outside right top\nset grid\n");
    /* the same plot width in every panel whatever the key's width, and room
     * for tick labels of up to 8 characters (%.6g) beside the y label */
    fprintf(f, "set lmargin at screen 0.12\nset rmargin at screen %s\n", d->gyro_count > 1 ? "0.62" : "0.80");
    fprintf(f, "set format y '%%.6g'\nset format x '%%g'\n");
    char title[768];
    if (d->no_reference)
        snprintf(title, sizeof title,
                 "%s: %s at dt = %.3g s, t = 0 to %g s%s; min/max of every sample per pixel column", d->scene_name,
                 d->names[0], d->dt, d->t_end, d->gyro_count > d->gyro_shown ? " (first 4 gyros)" : "");
    else
        snprintf(title, sizeof title, "%s: engines at dt = %.3g s against the reference (%s), t = 0 to %g s%s",
                 d->scene_name, d->dt, d->ref_text, d->t_end, d->gyro_count > d->gyro_shown ? " (first 4 gyros)" : "");
    fprintf(f, "set multiplot layout %d,1 title ", d->no_reference ? 4 : 5);
    gp_quoted(f, title);
    fprintf(f, " noenhanced\n");
    fprintf(f, "set xrange [0:%.17g]\nset ylabel '|w| [rad/s]'\n", d->t_end);
    yrange(f, d->lo[0], d->hi[0]);
    panel(f, d, env_refs, 0);
    fprintf(f, "set ylabel 'theta [rad]'\n");
    yrange(f, d->lo[1], d->hi[1]);
    panel(f, d, env_refs, 1);
    fprintf(f, "set xrange [0:%.17g]\nset ylabel 'theta [rad]'\nset title ", d->t_zoom);
    char zt[200];
    snprintf(zt, sizeof zt, "theta, zoomed: t = 0 to %.3g s (%s)", d->t_zoom, d->zoom_why);
    gp_quoted(f, zt);
    fprintf(f, "\n");
    yrange(f, d->zoom_lo, d->zoom_hi);
    panel(f, d, zoom_refs, 1);
    fprintf(f, "unset title\nset xrange [0:%.17g]\nset ylabel 'psi [rad]'\n", d->t_end);
    yrange(f, d->lo[2], d->hi[2]);
    if (d->no_reference) fprintf(f, "set xlabel 't [s]'\n");
    panel(f, d, env_refs, 2);
    if (d->no_reference) {
        fprintf(f, "unset multiplot\nset output\n");
        free(refs);
        return ferror(f) ? -1 : 0;
    }
    fprintf(f,
            "set ylabel 'axis error [rad]'\nset logscale y\nset format y '10^{%%L}'\nset yrange [%.3g:%.3g]\n"
            "set xlabel 't [s]'\n",
            d->err_lo, d->err_hi);
    panel(f, d, env_refs, 3);
    fprintf(f, "unset multiplot\nset output\n");
    free(refs);
    return ferror(f) ? -1 : 0;
}

/* Is `name` an executable on PATH? */
static int on_path(const char *name)
{
    const char *path = getenv("PATH");
    if (!path) return 0;
    char buf[4096];
    while (*path) {
        const char *colon = strchr(path, ':');
        size_t len = colon ? (size_t)(colon - path) : strlen(path);
        if (len > 0 && len + strlen(name) + 2 < sizeof buf) {
            memcpy(buf, path, len);
            buf[len] = '/';
            strcpy(buf + len + 1, name);
            if (access(buf, X_OK) == 0) return 1;
        }
        path += len;
        if (*path == ':') ++path;
    }
    return 0;
}

void plot_job_init(plot_job *job)
{
    memset(job, 0, sizeof *job);
    job->to_gnuplot = -1;
}

/* Write all of text to gnuplot's pipe. A gnuplot that has gone makes the
 * write fail with EPIPE, not kill this process: SIGPIPE is blocked in this
 * thread for the write and the one it raised is taken back. Returns 0 or
 * -1 (errno set). */
static int gnuplot_send(plot_job *job, const char *text)
{
    if (job->to_gnuplot < 0) {
        errno = EPIPE;
        return -1;
    }
    sigset_t pipe_set, old, pending;
    sigemptyset(&pipe_set);
    sigaddset(&pipe_set, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &pipe_set, &old);
    sigemptyset(&pending);
    sigpending(&pending);
    int was_pending = sigismember(&pending, SIGPIPE) == 1, rc = 0, e = 0;
    for (size_t left = strlen(text); left > 0;) {
        ssize_t w = write(job->to_gnuplot, text, left);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) {
            e = w < 0 ? errno : EIO;
            rc = -1;
            break;
        }
        text += w;
        left -= (size_t)w;
    }
    if (e == EPIPE && !was_pending) {
        const struct timespec none = {0, 0};
        while (sigtimedwait(&pipe_set, NULL, &none) < 0 && errno == EINTR) {
        }
    }
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    errno = e;
    return rc;
}

/* What gnuplot loads before the data comes: the terminal and its fonts,
 * drawn once on a small picture thrown away. */
static const char k_gnuplot_warm_up[] = "set terminal pngcairo size 200,200 enhanced font 'Sans,11'\n"
                                        "set output '/dev/null'\nplot x title 'x'\nset output\n";

int plot_gnuplot_start(plot_job *job)
{
    if (job->started) return job->missing ? 1 : 0;
    job->started = 1;
    if (!on_path("gnuplot")) {
        job->missing = 1;
        return 1;
    }
    int fds[2];
    if (pipe(fds) != 0) {
        job->spawn_error = errno;
        return 0;
    }
    /* only gnuplot's end goes to gnuplot (as its standard input) */
    fcntl(fds[1], F_SETFD, FD_CLOEXEC);
    /* gnuplot in a process group of its own, so that stopping it stops
     * whatever it started too; signals blocked from before it starts until
     * it is registered for the fatal-signal cleanup (cli_cleanup_set_child),
     * so a signal in between cannot leave it running (gnuplot itself
     * starts with the mask as it was) */
    sigset_t all, old_mask;
    sigfillset(&all);
    pthread_sigmask(SIG_BLOCK, &all, &old_mask);
    posix_spawn_file_actions_t actions;
    posix_spawnattr_t attr;
    int e = posix_spawn_file_actions_init(&actions);
    if (e == 0) {
        e = posix_spawnattr_init(&attr);
        if (e == 0) {
            e = posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK);
            if (e == 0) e = posix_spawnattr_setpgroup(&attr, 0);
            if (e == 0) e = posix_spawnattr_setsigmask(&attr, &old_mask);
            if (e == 0) e = posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
            if (e == 0) e = posix_spawn_file_actions_addclose(&actions, fds[0]);
            char *argv[] = {"gnuplot", NULL};
            if (e == 0) e = posix_spawnp(&job->pid, "gnuplot", &actions, &attr, argv, environ);
            posix_spawnattr_destroy(&attr);
        }
        posix_spawn_file_actions_destroy(&actions);
    }
    if (e == 0) {
        job->running = 1;
        cli_cleanup_set_child(job->pid);
    }
    pthread_sigmask(SIG_SETMASK, &old_mask, NULL);
    close(fds[0]);
    job->spawn_error = e;
    if (e != 0) {
        close(fds[1]);
        return 0;
    }
    job->to_gnuplot = fds[1];
    gnuplot_send(job, k_gnuplot_warm_up); /* a gnuplot gone already is told by plot_render_finish */
    return 0;
}

int plot_render_start(const char *png_path, plot_desc *d, const plot_env *env, const plot_env *zoom, plot_job *job)
{
    job->png_path = png_path;
    if (plot_gnuplot_start(job) == 1) {
        fprintf(stderr, "emgyro: no plot drawn: gnuplot is not installed (not on PATH); %s was not written\n",
                png_path);
        return 1;
    }
    if (cli_out_open_named(&job->png, png_path) != 0) {
        plot_render_abort(job);
        return -1;
    }
    job->png_open = 1;
    /* a device or FIFO: gnuplot opens it by name; ours stays open until
     * gnuplot is done (cli_out_abort), or a FIFO's reader would take our
     * close for its end of file */
    /* the temporary script goes beside the PNG's target (or here, for a device) */
    const char *near = job->png.tmp_path[0] ? job->png.target : "./plot";
    FILE *f = cli_tmp_create(near, ".gp", job->script_path);
    FILE *data = f ? cli_tmp_create(near, ".bin", job->data_path) : NULL;
    if (!data) {
        if (f) fclose(f);
        plot_render_abort(job);
        return -1;
    }
    d->png_path = job->png.tmp_path[0] ? job->png.tmp_path : png_path;
    d->data_path = job->data_path;
    d->env = env;
    d->zoom = zoom;
    /* the names gnuplot is given (a symlink's target may hold what the
     * path given did not) */
    const char *named[3] = {d->png_path, job->script_path, job->data_path};
    for (int k = 0; k < 3; ++k)
        if (plot_path_refused("emgyro: no plot drawn", "the file", named[k]) != 0) {
            fclose(f);
            fclose(data);
            plot_render_abort(job);
            return -1;
        }
    /* the reason is the first failure's errno: the script's own write, or
     * a close flushing what was buffered */
    errno = 0;
    int e = plot_script_write(f, data, d) != 0 ? (errno ? errno : EIO) : 0;
    long data_bytes = ftell(data);
    errno = 0;
    if (fclose(f) != 0 && !e) e = errno ? errno : EIO;
    errno = 0;
    if (fclose(data) != 0 && !e) e = errno ? errno : EIO;
    if (e) {
        fprintf(stderr, "emgyro: cannot write the gnuplot script %s or its data %s: %s\n", job->script_path,
                job->data_path, strerror(e));
        plot_render_abort(job);
        return -1;
    }
    /* gnuplot reads the script, draws, and ends at the end of its input */
    char load[4200];
    FILE *line = fmemopen(load, sizeof load, "w");
    if (!line) {
        fprintf(stderr, "emgyro: out of memory for the plot\n");
        plot_render_abort(job);
        return -1;
    }
    fputs("load ", line);
    gp_path(line, job->script_path);
    fputs("\n", line);
    fclose(line);
    if (job->running) gnuplot_send(job, load); /* a failure is told by plot_render_finish */
    if (job->to_gnuplot >= 0) close(job->to_gnuplot);
    job->to_gnuplot = -1;
    job->bound_s = job->timeout_s > 0.0 ? job->timeout_s : plot_timeout_default((double)data_bytes / sizeof(double));
    job->deadline_s = cli_now_s() + job->bound_s;
    return 0;
}

double plot_timeout_default(double numbers) { return 30.0 + 30.0 * fmax(numbers, 0.0) / 1e6; }

/* Wait for the child `pid` until the monotonic time deadline_s (cli_now_s):
 * returns 0 when it ended (reaped, its status in *status), 1 when it is
 * still running at the deadline (not reaped). Woken by the child's end
 * (a pidfd), without one by polling every 10 ms. */
static int wait_until(pid_t pid, double deadline_s, int *status)
{
    int pidfd = (int)syscall(SYS_pidfd_open, pid, 0);
    for (;;) {
        pid_t got = waitpid(pid, status, WNOHANG);
        if (got == pid || (got < 0 && errno != EINTR)) break;
        double left = deadline_s - cli_now_s();
        if (left <= 0.0) {
            if (pidfd >= 0) close(pidfd);
            return 1;
        }
        if (pidfd >= 0) {
            struct pollfd p = {pidfd, POLLIN, 0};
            poll(&p, 1, left > 3600.0 ? 3600000 : (int)ceil(left * 1e3));
        } else {
            struct timespec tick = {0, 10000000};
            nanosleep(&tick, NULL);
        }
    }
    if (pidfd >= 0) close(pidfd);
    return 0;
}

/* Is the file at `path` a complete PNG: the 8-byte signature, then chunks
 * (a 4-byte big-endian length, a type, the data, a CRC) up to IEND, which
 * ends exactly at the file's end? Returns 1; or 0 with what is wrong in
 * why[size] and the file's size in *bytes. */
static int png_complete(const char *path, long long *bytes, char *why, size_t size)
{
    *bytes = 0;
    int fd = open(path, O_RDONLY | O_NOCTTY);
    struct stat sb;
    if (fd < 0 || fstat(fd, &sb) != 0) {
        snprintf(why, size, "cannot read it back: %s", strerror(errno));
        if (fd >= 0) close(fd);
        return 0;
    }
    *bytes = (long long)sb.st_size;
    static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    unsigned char head[8];
    int ok = 0;
    if (pread(fd, head, 8, 0) != 8 || memcmp(head, signature, 8) != 0) {
        snprintf(why, size, "no PNG signature");
    } else {
        long long at = 8;
        for (;;) {
            if (pread(fd, head, 8, (off_t)at) != 8) {
                snprintf(why, size, "no IEND chunk");
                break;
            }
            long long len = ((long long)head[0] << 24) | ((long long)head[1] << 16) | ((long long)head[2] << 8) |
                (long long)head[3];
            at += 12 + len; /* length, type, data, CRC */
            if (at > *bytes) {
                snprintf(why, size, "no IEND chunk");
                break;
            }
            if (memcmp(head + 4, "IEND", 4) == 0) {
                if (at == *bytes) ok = 1;
                else snprintf(why, size, "%lld bytes after its IEND chunk", *bytes - at);
                break;
            }
        }
    }
    close(fd);
    return ok;
}

/* Why gnuplot's PNG at `path` (`bytes` long) stopped short, as far as can
 * be told after the fact (gnuplot, through cairo, exits 0 on a failed
 * write): the file size limit when the file reached it; otherwise the
 * error of a write of 64 KiB more to the same file (the disk still full:
 * ENOSPC's text; the file is thrown away after); or that nothing says
 * why. */
static void png_short_reason(const char *path, long long bytes, char *why, size_t size)
{
    enum { PROBE = 65536 };
    struct rlimit lim;
    if (getrlimit(RLIMIT_FSIZE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY &&
        (unsigned long long)bytes + PROBE >= (unsigned long long)lim.rlim_cur) {
        snprintf(why, size, "%s (the file size limit, ulimit -f, is %llu bytes)", strerror(EFBIG),
                 (unsigned long long)lim.rlim_cur);
        return;
    }
    int fd = open(path, O_WRONLY | O_APPEND | O_NOCTTY);
    int e = fd < 0 ? errno : 0;
    static const char zeros[4096];
    for (size_t done = 0; !e && done < PROBE;) {
        ssize_t w = write(fd, zeros, sizeof zeros);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) e = w < 0 ? errno : EIO;
        else done += (size_t)w;
    }
    if (!e && fsync(fd) != 0 && errno != EINVAL && errno != EROFS) e = errno;
    if (fd >= 0 && close(fd) != 0 && !e) e = errno;
    if (e) snprintf(why, size, "%s", strerror(e));
    else
        snprintf(
            why, size,
            "a write to it succeeds now, so the cause is not known (a disk full then, or a limit of gnuplot's own)");
}

int plot_render_finish(plot_job *job)
{
    int status = 0;
    if (job->to_gnuplot >= 0) close(job->to_gnuplot);
    job->to_gnuplot = -1;
    int timed_out = 0;
    if (job->running) {
        timed_out = wait_until(job->pid, job->deadline_s, &status);
        if (timed_out) {
            /* gnuplot and all it started, then reaped */
            kill(-job->pid, SIGKILL);
            while (waitpid(job->pid, &status, 0) < 0 && errno == EINTR) {
            }
        }
        job->running = 0;
        cli_cleanup_set_child(0);
    }
    struct stat sb;
    int rc = -1;
    char why[4600] = "";
    if (timed_out) {
        snprintf(why, sizeof why, "it did not finish within %.3g s: stopped; --plot-timeout sets the bound",
                 job->bound_s);
    } else if (job->spawn_error != 0) {
        snprintf(why, sizeof why, "%s", strerror(job->spawn_error));
    } else if (WIFSIGNALED(status)) {
        snprintf(why, sizeof why, "killed by signal %d", WTERMSIG(status));
    } else if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        snprintf(why, sizeof why, "non-zero exit status %d", WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    } else if (job->png.tmp_path[0] && (stat(job->png.tmp_path, &sb) != 0 || sb.st_size == 0)) {
        snprintf(why, sizeof why, "it ended without writing the picture");
    } else if (job->png.tmp_path[0]) {
        /* gnuplot exits 0 after a failed write (a full disk): what it
         * wrote must be a whole PNG before it replaces anything */
        long long bytes;
        char wrong[96], reason[256];
        if (!png_complete(job->png.tmp_path, &bytes, wrong, sizeof wrong)) {
            png_short_reason(job->png.tmp_path, bytes, reason, sizeof reason);
            snprintf(why, sizeof why, "its PNG is incomplete: %s in its %lld bytes: %s; %s is left as it was", wrong,
                     bytes, reason, job->png_path);
        }
    }
    if (why[0]) {
        fprintf(stderr, "emgyro: gnuplot failed to draw %s (%s)\n", job->png_path, why);
    } else {
        rc = job->png.tmp_path[0] ? (cli_out_commit(&job->png) == 0 ? 0 : -1) : 0;
    }
    plot_render_abort(job);
    return rc;
}

void plot_render_abort(plot_job *job)
{
    if (job->to_gnuplot >= 0) close(job->to_gnuplot);
    job->to_gnuplot = -1;
    if (job->running) {
        /* the gnuplot this job started (its process group), and only it */
        kill(-job->pid, SIGKILL);
        while (waitpid(job->pid, NULL, 0) < 0 && errno == EINTR) {
        }
        job->running = 0;
        cli_cleanup_set_child(0);
    }
    if (job->script_path[0]) cli_tmp_remove(job->script_path);
    job->script_path[0] = '\0';
    if (job->data_path[0]) cli_tmp_remove(job->data_path);
    job->data_path[0] = '\0';
    if (job->png_open) cli_out_abort(&job->png);
    job->png_open = 0;
}

int plot_render(const char *png_path, plot_desc *d, const plot_env *env, const plot_env *zoom, double timeout_s)
{
    plot_job job;
    plot_job_init(&job);
    job.timeout_s = timeout_s;
    int rc = plot_render_start(png_path, d, env, zoom, &job);
    return rc != 0 ? rc : plot_render_finish(&job);
}

void plot_zoom_window(const struct emg_model *model, const struct emg_state *state0, double t_end, double *t_zoom,
                      char *why, size_t size)
{
    emg_model undamped = *model;
    int damped = undamped.def.I1 != 0.0 || undamped.def.I3 != 0.0 || undamped.def.tau3 != 0.0;
    undamped.def.I1 = undamped.def.I3 = undamped.def.tau3 = 0.0;
    emg_nutation nut;
    if (emg_nutation_eval(&undamped, state0, &nut, NULL) == EMG_OK && nut.period > 0.0 && 3.0 * nut.period < t_end) {
        *t_zoom = 3.0 * nut.period;
        snprintf(why, size, "3 nutation periods of %.3g s%s", nut.period,
                 damped ? ", the undamped initial motion's" : "");
    } else {
        *t_zoom = t_end / 10.0;
        snprintf(why, size, "the first tenth of the run");
    }
}
