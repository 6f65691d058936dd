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
 * of its size), or autoscale when the range is unknown; and the tick
 * labels' digits: %.6g, or as many as tell ticks a tenth of the span apart
 * (2 beyond the digits the span is down from the values' size, at most
 * 12: |w| of 50.0005 varying by 1e-6 gets %.10g, not six ticks all
 * reading 50.0005). */
static void yrange(FILE *f, double lo, double hi)
{
    if (!isfinite(lo) || !isfinite(hi) || lo > hi) {
        fprintf(f, "set autoscale y\nset format y '%%.6g'\n");
        return;
    }
    double pad = 0.05 * (hi - lo);
    if (!(pad > 0.0)) pad = fmax(1e-3 * fabs(hi), 1e-12);
    double size = fmax(fabs(lo - pad), fabs(hi + pad)), span = (hi - lo) + 2.0 * pad;
    int digits = size > 0.0 ? (int)ceil(log10(size / span)) + 2 : 6;
    if (digits < 6) digits = 6;
    if (digits > 12) digits = 12;
    fprintf(f, "set yrange [%.17g:%.17g]\nset format y '%%.%dg'\n", lo - pad, hi + pad, digits);
}

/* Where a block of the binary data file is: its first byte, rows, and
 * doubles per row (t, then one per gyro shown). */
typedef struct block_ref {
    long offset, rows;
    int cols;
} block_ref;

/* A colour per gyro of a run's plot (one series): the first gyros of the
 * engine table's palette. */
static const char *gyro_rgb(int g)
{
    static const char *const k[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e"};
    return k[g % 4];
}

/* One panel: quantity q (0 |w|, 1 theta, 2 psi, 3 axis error) of every
 * series from its block refs[s * 4 + q] of the data file, as lines (a
 * series is dense: markers placed every N rows would draw a slow pattern
 * that is not in the data, aliasing with the nutation). A compare plot
 * gives each series its colour and dash (the gyros of a series share
 * them), a run's plot each gyro its colour; the key (drawn once, by the
 * first panel) names each series once, or each gyro. */
static void panel(FILE *f, const plot_desc *d, const block_ref *refs, int q)
{
    fprintf(f, "plot ");
    int first = 1;
    for (int s = 0; s < d->series_count; ++s) {
        if (q == 3 && s == 0 && !d->no_reference) continue; /* the reference has no error */
        engine_style st = style_of(d->names[s], s);
        for (int g = 0; g < d->gyro_shown; ++g) {
            int tcol = 1 + 2 * g, col = 2 + 2 * g;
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
            if (d->no_reference && d->gyro_count > 1) snprintf(title, sizeof title, "gyro %d%s", g, failed);
            else snprintf(title, sizeof title, "%s%s", label, failed);
            const char *y = q == 3 ? "($%d > 0 ? $%d : 1/0)" : "%d";
            char ycol[64];
            snprintf(ycol, sizeof ycol, y, col, col);
            if (s == 0 && !d->no_reference) fprintf(f, " using %d:%s with lines lw 5 lc rgb '#c8c8c8'", tcol, ycol);
            else if (d->no_reference) fprintf(f, " using %d:%s with lines lw 1.5 lc rgb '%s'", tcol, ycol, gyro_rgb(g));
            else fprintf(f, " using %d:%s with lines lw 1.5 lc rgb '%s' dt %d", tcol, ycol, st.rgb, st.dash);
            if (g > 0 && !d->no_reference) {
                fprintf(f, " notitle");
                continue;
            }
            fprintf(f, " title ");
            gp_quoted(f, title);
            fprintf(f, " noenhanced");
        }
    }
    if (first) fprintf(f, "NaN notitle");
    fprintf(f, "\n");
}

/* The envelope `env` into the binary data file (native doubles, gnuplot's
 * default), one block per series s and quantity q of `quantities`, its
 * place in refs[s * 4 + q]: two rows per column holding samples, and per
 * gyro shown a time and a value in each: the column's min and max, at its
 * centre time when it holds more than 2 samples (a line through them draws
 * the band, a stroke in every column), otherwise its samples themselves at
 * their times, the earlier first (a resolved curve is drawn where it is,
 * not moved to the column centres); NaN where a
 * value had no sample (gnuplot reads the rows as they are: no text to
 * parse). A block without a row gets one row of NaN (gnuplot refuses an
 * empty record). *offset: the file's length so far. */
static int write_blocks(FILE *data, const plot_desc *d, const plot_env *env, const int *quantities, int nq,
                        block_ref *refs, long *offset)
{
    int per_series = d->gyro_count * 4, cols = 2 * d->gyro_shown;
    double rows[2][8];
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
                size_t at = (size_t)c * (size_t)env->nvals;
                double centre = env->t0 + (c + 0.5) * (env->t1 - env->t0) / env->ncols;
                int exact = env->count[c] <= 2; /* its min and max are its samples */
                for (int g = 0; g < d->gyro_shown; ++g) {
                    size_t k = at + (size_t)(s * per_series + g * 4 + q);
                    int max_first = exact && env->t_hi[k] < env->t_lo[k];
                    rows[max_first][2 * g] = exact || isnan(env->lo[k]) ? env->t_lo[k] : centre;
                    rows[max_first][2 * g + 1] = env->lo[k];
                    rows[!max_first][2 * g] = exact || isnan(env->hi[k]) ? env->t_hi[k] : centre;
                    rows[!max_first][2 * g + 1] = env->hi[k];
                }
                if (fwrite(rows[0], sizeof rows[0][0], (size_t)cols, data) != (size_t)cols ||
                    fwrite(rows[1], sizeof rows[1][0], (size_t)cols, data) != (size_t)cols)
                    return -1;
                b->rows += 2;
            }
            if (b->rows == 0) {
                for (int k = 0; k < cols; ++k) rows[0][k] = NAN;
                if (fwrite(rows[0], sizeof rows[0][0], (size_t)cols, data) != (size_t)cols) return -1;
                b->rows = 1;
            }
            *offset += b->rows * cols * (long)sizeof rows[0][0];
        }
    return ferror(data) ? -1 : 0;
}

/* Entries in the key: each series once (compare), or each gyro shown (a
 * run's plot). */
static int key_entries(const plot_desc *d) { return d->no_reference ? d->gyro_shown : d->series_count; }

/* The key goes under the title across the figure, 4 entries a row; where
 * it ends [screen fraction]. */
static double key_bottom(const plot_desc *d)
{
    int rows = (key_entries(d) + 3) / 4;
    return 0.972 - 0.0115 * rows;
}

/* The script's start: the terminal, the output, the figure's title and
 * its one key (the first panel's, across the top), the margins every
 * panel shares. */
static void script_head(FILE *f, const plot_desc *d)
{
    fprintf(f, "set terminal pngcairo size 1200,1900 enhanced font 'Sans,11'\nset output ");
    plot_gp_path(f, d->png_path);
    fprintf(f, "\nset key at screen 0.5,0.972 center top horizontal maxcols 4 samplen 3 width 2\nset grid\n");
    /* the same plot width in every panel, and room for tick labels of up
     * to 8 characters (%.6g) beside the y label */
    fprintf(f, "set lmargin at screen 0.09\nset rmargin at screen 0.97\n");
    fprintf(f, "set format y '%%.6g'\nset format x '%%g'\n");
    char title[768];
    if (d->no_reference)
        snprintf(title, sizeof title,
                 "%s: %s at dt = %.3g s, t = 0 to %g s%s; min/max of every sample per pixel column", d->scene_name,
                 d->names[0], d->dt, d->t_end, d->gyro_count > d->gyro_shown ? " (first 4 gyros)" : "");
    else
        snprintf(title, sizeof title, "%s: engines at dt = %.3g s against the reference (%s), t = 0 to %g s%s",
                 d->scene_name, d->dt, d->ref_text, d->t_end, d->gyro_count > d->gyro_shown ? " (first 4 gyros)" : "");
    fprintf(f, "set multiplot title ");
    gp_quoted(f, title);
    fprintf(f, " noenhanced\nset xrange [0:%.17g]\n", d->t_end);
}

int plot_script_write(FILE *f, FILE *data, const plot_desc *d)
{
    static const int all[4] = {0, 1, 2, 3}, theta[1] = {1};
    if (!plot_path_ok(d->png_path) || !plot_path_ok(d->data_path) || d->gyro_shown < 0 || d->gyro_shown > 4) {
        errno = EINVAL; /* a file name gnuplot could not be given as data, or more gyros than a row holds */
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
    script_head(f, d);
    int panels = d->no_reference ? 4 : 5;
    /* the panels under the title and the key, the full width each, the
     * same height, a gap under each for its t ticks (and the zoom's title) */
    double top = key_bottom(d) - 0.012, slot = (top - 0.005) / panels;
    for (int k = 0; k < panels; ++k) {
        fprintf(f, "set tmargin at screen %.4f\nset bmargin at screen %.4f\n", top - k * slot,
                top - (k + 1) * slot + 0.035);
        if (k == 2) {
            fprintf(f, "set xrange [0:%.17g]\nset ylabel 'theta [rad]'\nset title ", d->t_zoom);
            char zt[200];
            snprintf(zt, sizeof zt, "theta, zoomed: t = 0 to %.3g s (%s)", d->t_zoom, d->zoom_why);
            gp_quoted(f, zt);
            fprintf(f, "\n");
            yrange(f, d->zoom_lo, d->zoom_hi);
            panel(f, d, zoom_refs, 1);
            fprintf(f, "unset title\nset xrange [0:%.17g]\n", d->t_end);
            continue;
        }
        static const char *const ylabel[4] = {"|w| [rad/s]", "theta [rad]", "", "psi [rad]"};
        int q = k < 2 ? k : k - 1; /* the quantity: |w|, theta, (zoom), psi, axis error */
        if (k == panels - 1) fprintf(f, "set xlabel 't [s]'\n");
        if (q == 3) {
            fprintf(f,
                    "set ylabel 'axis error [rad]'\nset logscale y\nset format y '10^{%%L}'\nset yrange [%.3g:%.3g]\n",
                    d->err_lo, d->err_hi);
        } else {
            fprintf(f, "set ylabel '%s'\n", ylabel[k < 2 ? k : 3]);
            yrange(f, d->lo[q], d->hi[q]);
        }
        panel(f, d, env_refs, q);
        if (k == 0) fprintf(f, "unset key\n"); /* the key once, at the top */
    }
    fprintf(f, "unset multiplot\nset output\n");
    free(refs);
    return ferror(f) ? -1 : 0;
}
