/* The compare command's plot: the data CSV and the gnuplot picture. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "numfmt.h"
#include "plot.h"
#include "plot_env.h"
#include "emgyro/rotation.h"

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
    /* one row at a time into a buffer: 4 numbers of at most 24 characters
     * and a comma per series and gyro */
    size_t line_cap = 32 + (size_t)ns * (size_t)G * 4 * 25;
    char *line = malloc(line_cap);
    if (!line) {
        free(prev);
        cli_out_abort(&out);
        fprintf(stderr, "emgyro: out of memory\n");
        return -1;
    }
    for (long i = 0; i < ref->tr.n; ++i) {
        char *p = line;
        p += numfmt_g(ref->tr.t[i], 17, p);
        for (int s = 0; s < ns; ++s)
            for (int g = 0; g < G; ++g) {
                if (i >= series[s]->n) {
                    memcpy(p, ",,,,", 4);
                    p += 4;
                    continue;
                }
                const emg_state *st = &series[s]->s[i * G + g];
                double *e = &prev[(s * G + g) * 3];
                emg_run_euler_unwrapped(st, e);
                const double v[4] = {emg_vec3_norm(st->w_body), e[1], e[0], emg_run_axis_error(st, &ref->tr.s[i * G + g])};
                for (int k = 0; k < 4; ++k) {
                    *p++ = ',';
                    p += numfmt_g(v[k], 17, p);
                }
            }
        *p++ = '\n';
        if (fwrite(line, 1, (size_t)(p - line), out.f) != (size_t)(p - line)) break;
    }
    free(line);
    free(prev);
    return cli_out_commit(&out);
}

int plot_draw_start(const char *png_path, const emg_scene *scene, const emg_comparison *cmp, double t_end,
                    plot_job *job)
{
    memset(job, 0, sizeof *job);
    const emg_reference *ref = &cmp->ref;
    int G = scene->gyro_count, ns = 0, in_range[EMG_COMPARE_MAX_ENGINES + 1];
    const emg_traj *series[EMG_COMPARE_MAX_ENGINES + 1];
    const char *names[EMG_COMPARE_MAX_ENGINES + 1];
    double max_err[EMG_COMPARE_MAX_ENGINES] = {0}, min_pos = INFINITY, dt = 0.0;
    series[ns] = &ref->tr;
    in_range[ns] = 1;
    names[ns++] = "reference";
    for (int r = 0; r < cmp->row_count; ++r) {
        if (dt == 0.0 && cmp->rows[r].steps > 0 && cmp->rows[r].ok) dt = t_end / (double)cmp->rows[r].steps;
        if (cmp->rows[r].tr.n > 0) {
            series[ns] = &cmp->rows[r].tr;
            in_range[ns] = cmp->rows[r].ok; /* a blow-up would squash every other curve: it leaves the panel */
            names[ns++] = cmp->rows[r].engine->name;
        }
    }
    double t_zoom;
    char zoom_why[96];
    plot_zoom_window(&scene->gyros[0].model, &scene->gyros[0].state0, t_end, &t_zoom, zoom_why, sizeof zoom_why);
    /* the envelopes, from every sample (a column per pixel of the plot's width, about 800) */
    int nvals = ns * G * 4;
    plot_env env, zoom;
    memset(&env, 0, sizeof env);
    memset(&zoom, 0, sizeof zoom);
    double *vals = malloc((size_t)nvals * sizeof *vals);
    double *prev = malloc((size_t)nvals * sizeof *prev);
    if (!vals || !prev || plot_env_init(&env, 800, nvals, 0.0, t_end) != 0 ||
        plot_env_init(&zoom, 800, nvals, 0.0, t_zoom) != 0) {
        free(vals);
        free(prev);
        plot_env_free(&env);
        fprintf(stderr, "emgyro: out of memory for the plot\n");
        return -1;
    }
    for (int s = 0; s < ns; ++s)
        for (int g = 0; g < G; ++g) memcpy(&prev[(s * G + g) * 4], scene->gyros[g].euler0, 3 * sizeof(double));
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    double zlo = INFINITY, zhi = -INFINITY;
    for (long i = 0; i < ref->tr.n; ++i) {
        double t = ref->tr.t[i];
        for (int s = 0; s < ns; ++s)
            for (int g = 0; g < G; ++g) {
                double *v = &vals[(s * G + g) * 4];
                if (i >= series[s]->n) {
                    v[0] = v[1] = v[2] = v[3] = NAN;
                    continue;
                }
                const emg_state *st = &series[s]->s[i * G + g];
                double *e = &prev[(s * G + g) * 4];
                emg_run_euler_unwrapped(st, e);
                v[0] = emg_vec3_norm(st->w_body);
                v[1] = e[1];
                v[2] = e[0];
                v[3] = emg_run_axis_error(st, &ref->tr.s[i * G + g]);
                if (in_range[s]) {
                    for (int q = 0; q < 3; ++q) {
                        lo[q] = fmin(lo[q], v[q]);
                        hi[q] = fmax(hi[q], v[q]);
                    }
                    if (t <= t_zoom) {
                        zlo = fmin(zlo, v[1]);
                        zhi = fmax(zhi, v[1]);
                    }
                }
                if (s > 0) {
                    max_err[s - 1] = fmax(max_err[s - 1], v[3]);
                    if (v[3] > 0.0) min_pos = fmin(min_pos, v[3]);
                }
            }
        plot_env_add(&env, t, vals);
        plot_env_add(&zoom, t, vals);
    }
    free(vals);
    free(prev);
    char ref_text[160];
    if (ref->kind == EMG_REF_RK4_HALVING)
        snprintf(ref_text, sizeof ref_text, "RK4 h = %.3g s", ref->h);
    else
        snprintf(ref_text, sizeof ref_text, "DOP853, estimated error %.2g", ref->error_estimate);
    plot_desc d = {NULL, NULL, NULL, scene->name, ref_text, dt, t_end, t_zoom, zoom_why, G, G < 4 ? G : 4, ns,
                   names, 0.0, 0.0, {lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}, zlo, zhi, 0};
    plot_error_range(max_err, ns - 1, min_pos, &d.err_lo, &d.err_hi);
    int rc = plot_render_start(png_path, &d, &env, &zoom, job);
    plot_env_free(&env);
    plot_env_free(&zoom);
    return rc;
}

void plot_csv_path_for(const char *png, char *out, size_t size)
{
    size_t n = strlen(png);
    if (n > 4 && strcmp(png + n - 4, ".png") == 0)
        snprintf(out, size, "%.*s.csv", (int)(n - 4), png);
    else
        snprintf(out, size, "%s.csv", png);
}
