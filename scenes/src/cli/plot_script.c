/* The plot's gnuplot script and its binary data (see plot_env.h): text
 * goes in as gnuplot strings, file names as files. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "plot_env.h"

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

void plot_gp_path(FILE *f, const char *path)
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
            plot_gp_path(f, d->data_path);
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
    plot_gp_path(f, d->png_path);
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
