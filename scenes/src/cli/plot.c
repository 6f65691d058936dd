/* The compare command's plot: the data CSV and the gnuplot picture. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <spawn.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli.h"
#include "plot.h"

extern char **environ;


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

/* Write `s` as a gnuplot single-quoted string ('' escapes a quote). */
static void gp_quoted(FILE *f, const char *s)
{
    fputc('\'', f);
    for (; *s; ++s) {
        if (*s == '\'') fputc('\'', f);
        fputc(*s, f);
    }
    fputc('\'', f);
}

int plot_write_csv(const char *path, const emg_scene *scene, const emg_comparison *cmp)
{
    const emg_reference *ref = &cmp->ref;
    const emg_compare_row *rows = cmp->rows;
    int nrows = cmp->row_count;
    cli_out out;
    if (cli_out_open(&out, path) != 0) return -1;
    int G = scene->gyro_count;
    const emg_traj *series[EMG_COMPARE_MAX_ENGINES + 1];
    const char *names[EMG_COMPARE_MAX_ENGINES + 1];
    int ns = 0;
    series[ns] = &ref->tr;
    names[ns++] = "reference";
    for (int r = 0; r < nrows; ++r)
        if (rows[r].tr.n > 0) {
            series[ns] = &rows[r].tr;
            names[ns++] = rows[r].engine->name;
        }
    fprintf(out.f, "t");
    for (int s = 0; s < ns; ++s)
        for (int g = 0; g < G; ++g)
            fprintf(out.f, ",%s.g%d.w_norm,%s.g%d.theta,%s.g%d.psi,%s.g%d.err_axis", names[s], g, names[s], g,
                    names[s], g, names[s], g);
    fprintf(out.f, "\n");
    double *prev = malloc((size_t)ns * (size_t)G * 3 * sizeof *prev);
    if (!prev) {
        cli_out_abort(&out);
        fprintf(stderr, "emgyro: out of memory\n");
        return -1;
    }
    for (int s = 0; s < ns; ++s)
        for (int g = 0; g < G; ++g) memcpy(&prev[(s * G + g) * 3], scene->gyros[g].euler0, 3 * sizeof(double));
    for (long i = 0; i < ref->tr.n; ++i) {
        fprintf(out.f, "%.17g", ref->tr.t[i]);
        for (int s = 0; s < ns; ++s)
            for (int g = 0; g < G; ++g) {
                if (i >= series[s]->n) {
                    fprintf(out.f, ",,,,");
                    continue;
                }
                const emg_state *st = &series[s]->s[i * G + g];
                double *e = &prev[(s * G + g) * 3];
                emg_run_euler_unwrapped(st, e);
                double err_axis = emg_run_axis_error(st, &ref->tr.s[i * G + g]);
                fprintf(out.f, ",%.17g,%.17g,%.17g,%.17g", emg_vec3_norm(st->w_body), e[1], e[0], err_axis);
            }
        fprintf(out.f, "\n");
    }
    free(prev);
    return cli_out_commit(&out);
}

/* A fixed colour per engine, so plots of different scenes read alike. */
static const char *engine_colour(const char *name)
{
    static const struct { const char *name, *rgb; } k[] = {
        {"rk4", "#1f77b4"}, {"averaged", "#d62728"}, {"ode", "#2ca02c"}, {"ode-quick", "#ff7f0e"},
        {"bullet", "#9467bd"},
    };
    for (size_t i = 0; i < sizeof k / sizeof k[0]; ++i)
        if (strcmp(k[i].name, name) == 0) return k[i].rgb;
    return "#000000";
}

int plot_draw(const char *png_path, const char *csv_path, const emg_scene *scene, const emg_comparison *cmp,
              double t_end)
{
    const emg_reference *ref = &cmp->ref;
    const emg_compare_row *rows = cmp->rows;
    int nrows = cmp->row_count;
    if (!on_path("gnuplot")) {
        fprintf(stderr, "emgyro: gnuplot is not installed (not on PATH): no plot drawn; the data is in %s\n",
                csv_path);
        return 1;
    }
    cli_out png;
    if (cli_out_open(&png, png_path) != 0) return -1;
    fclose(png.f); /* gnuplot writes the temporary file by name */
    png.f = NULL;
    char script_path[4300];
    snprintf(script_path, sizeof script_path, "%s.gp-XXXXXX", png.tmp_path);
    int fd = mkstemp(script_path);
    if (fd < 0) {
        fprintf(stderr, "emgyro: cannot write the gnuplot script beside %s: %s\n", png_path, strerror(errno));
        cli_out_abort(&png);
        return -1;
    }
    cli_cleanup_add(script_path);
    FILE *f = fdopen(fd, "w");
    if (!f) {
        fprintf(stderr, "emgyro: cannot write the gnuplot script beside %s: %s\n", png_path, strerror(errno));
        close(fd);
        remove(script_path);
        cli_cleanup_remove(script_path);
        cli_out_abort(&png);
        return -1;
    }
    int G = scene->gyro_count;
    int gshow = G < 4 ? G : 4; /* at most 4 gyros in the plot */
    fprintf(f, "set terminal pngcairo size 1200,1600 enhanced font 'Sans,11'\nset output ");
    gp_quoted(f, png.tmp_path);
    fprintf(f, "\nset datafile separator ','\nset key outside right top\nset grid\nset xrange [0:%.17g]\n", t_end);
    /* the same plot width in every panel, whatever the key's width */
    fprintf(f, "set lmargin at screen 0.08\nset rmargin at screen %s\n", G > 1 ? "0.60" : "0.80");
    fprintf(f, "set multiplot layout 4,1 title ");
    char title[512];
    snprintf(title, sizeof title, "%s: engines against the RK4 reference (h = %.3g s), t = 0 to %g s%s", scene->name,
             ref->h, t_end, G > gshow ? " (first 4 gyros)" : "");
    gp_quoted(f, title);
    fprintf(f, "\n");
    static const char *const quantity[4] = {"|w| [rad/s]", "theta [rad]", "psi [rad]",
                                            "axis error [rad]"};
    for (int q = 0; q < 4; ++q) {
        fprintf(f, "set ylabel '%s'\n", quantity[q]);
        if (q == 3) fprintf(f, "set logscale y\nset format y '10^{%%L}'\nset xlabel 't [s]'\n");
        fprintf(f, "plot ");
        int first = 1, col_series = 0;
        for (int s = 0; s <= nrows; ++s) {
            const char *name;
            if (s == 0) {
                name = "RK4 reference";
            } else {
                if (rows[s - 1].tr.n == 0) continue;
                name = rows[s - 1].engine->name;
            }
            for (int g = 0; g < gshow && !(q == 3 && s == 0); ++g) {
                int col = 2 + (col_series * G + g) * 4 + q;
                if (!first) fprintf(f, ", \\\n     ");
                gp_quoted(f, csv_path);
                char t[128];
                if (G > 1)
                    snprintf(t, sizeof t, "%s gyro %d", name, g);
                else
                    snprintf(t, sizeof t, "%s", name);
                if (s == 0)
                    fprintf(f, " using 1:%d with lines lw 4 lc rgb '#b8b8b8' title ", col);
                else if (q == 3)
                    fprintf(f, " using 1:($%d > 0 ? $%d : 1/0) with lines lw 1 lc rgb '%s' dt %d title ", col, col,
                            engine_colour(name), 1 + g);
                else
                    fprintf(f, " using 1:%d with lines lw 1 lc rgb '%s' dt %d title ", col, engine_colour(name),
                            1 + g);
                gp_quoted(f, t);
                first = 0;
            }
            ++col_series;
        }
        if (first) fprintf(f, "NaN notitle");
        fprintf(f, "\n");
    }
    fprintf(f, "unset multiplot\nset output\n");
    if (fclose(f) != 0) {
        fprintf(stderr, "emgyro: cannot write the gnuplot script %s\n", script_path);
        remove(script_path);
        cli_cleanup_remove(script_path);
        cli_out_abort(&png);
        return -1;
    }
    char *argv[] = {"gnuplot", script_path, NULL};
    pid_t pid;
    int rc = posix_spawnp(&pid, "gnuplot", NULL, NULL, argv, environ);
    int status = 0;
    if (rc == 0) {
        while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
        }
    }
    remove(script_path);
    cli_cleanup_remove(script_path);
    struct stat sb;
    if (rc != 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0 || stat(png.tmp_path, &sb) != 0 ||
        sb.st_size == 0) {
        fprintf(stderr, "emgyro: gnuplot failed to draw %s (%s); the data is in %s\n", png_path,
                rc != 0 ? strerror(rc) : "non-zero exit status", csv_path);
        cli_out_abort(&png);
        return -1;
    }
    mode_t mask = umask(0);
    umask(mask);
    chmod(png.tmp_path, 0666 & ~mask);
    if (rename(png.tmp_path, png.path) != 0) {
        fprintf(stderr, "emgyro: cannot write %s: %s\n", png_path, strerror(errno));
        cli_out_abort(&png);
        return -1;
    }
    cli_cleanup_remove(png.tmp_path);
    return 0;
}

void plot_csv_path_for(const char *png, char *out, size_t size)
{
    size_t n = strlen(png);
    if (n > 4 && strcmp(png + n - 4, ".png") == 0)
        snprintf(out, size, "%.*s.csv", (int)(n - 4), png);
    else
        snprintf(out, size, "%s.csv", png);
}
