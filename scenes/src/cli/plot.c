/* The compare command's plot: the values it shows, the data CSV and the
 * gnuplot picture. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "numfmt.h"
#include "plot.h"
#include "plot_env.h"
#include "emgyro/rotation.h"

/* ---- the values ----------------------------------------------------------- */

typedef struct values_part {
    plot_values *pv;
    const emg_scene *scene;
    const emg_traj *ref;
    int s_first, s_end; /* series of this part */
} values_part;

/* The four quantities of series s_first .. s_end - 1 at every sample (psi
 * and phi unwrapped sample by sample from the scene's angles). */
static void *values_fill(void *arg)
{
    values_part *part = arg;
    plot_values *pv = part->pv;
    int G = pv->G, ns = pv->ns;
    for (int s = part->s_first; s < part->s_end; ++s)
        for (int g = 0; g < G; ++g) {
            double e[3];
            memcpy(e, part->scene->gyros[g].euler0, sizeof e);
            for (long i = 0; i < pv->n; ++i) {
                double *v = &pv->v[(((size_t)i * (size_t)ns + (size_t)s) * (size_t)G + (size_t)g) * 4];
                if (i >= pv->len[s]) {
                    v[0] = v[1] = v[2] = v[3] = NAN;
                    continue;
                }
                const emg_state *st = &pv->series[s]->s[i * G + g];
                emg_run_euler_unwrapped(st, e);
                v[0] = emg_vec3_norm(st->w_body);
                v[1] = e[1];
                v[2] = e[0];
                v[3] = emg_run_axis_error(st, &part->ref->s[i * G + g]);
            }
        }
    return NULL;
}

int plot_values_compute(const emg_scene *scene, const emg_comparison *cmp, plot_values *pv)
{
    memset(pv, 0, sizeof *pv);
    const emg_reference *ref = &cmp->ref;
    pv->G = scene->gyro_count;
    pv->n = ref->tr.n;
    pv->t = ref->tr.t;
    pv->series[pv->ns] = &ref->tr;
    pv->in_range[pv->ns] = 1;
    pv->len[pv->ns] = ref->tr.n;
    pv->names[pv->ns++] = "reference";
    for (int r = 0; r < cmp->row_count; ++r)
        if (cmp->rows[r].tr.n > 0) {
            pv->series[pv->ns] = &cmp->rows[r].tr;
            pv->in_range[pv->ns] = cmp->rows[r].ok; /* a blow-up would squash every other curve: it leaves the panel */
            pv->len[pv->ns] = cmp->rows[r].tr.n < ref->tr.n ? cmp->rows[r].tr.n : ref->tr.n;
            pv->names[pv->ns++] = cmp->rows[r].engine->name;
        }
    pv->v = malloc((size_t)pv->n * (size_t)pv->ns * (size_t)pv->G * 4 * sizeof *pv->v);
    if (!pv->v) {
        fprintf(stderr, "emgyro: out of memory for the plot's values\n");
        return -1;
    }
    /* two threads, half of the series each (the engines are done: both
     * cores are free) */
    values_part parts[2] = {{pv, scene, &ref->tr, 0, pv->ns / 2}, {pv, scene, &ref->tr, pv->ns / 2, pv->ns}};
    pthread_t other;
    int threaded = pthread_create(&other, NULL, values_fill, &parts[1]) == 0;
    values_fill(&parts[0]);
    if (threaded) pthread_join(other, NULL);
    else values_fill(&parts[1]);
    return 0;
}

void plot_values_free(plot_values *pv)
{
    free(pv->v);
    memset(pv, 0, sizeof *pv);
}

/* ---- the CSV ---------------------------------------------------------------- */

int plot_write_csv(const char *path, const plot_values *pv)
{
    cli_out out;
    if (cli_out_open(&out, path) != 0) return -1;
    int G = pv->G, ns = pv->ns;
    /* the first failed write's errno is the reason given (a later fflush
     * or ferror no longer knows it) */
    if (fprintf(out.f, "t") < 0) cli_out_write_failed(&out, errno);
    for (int s = 0; s < ns; ++s) {
        const char *mark = pv->in_range[s] ? "" : "(failed)"; /* an engine that failed: its columns say so */
        for (int g = 0; g < G; ++g)
            if (fprintf(out.f, ",%s%s.g%d.w_norm,%s%s.g%d.theta,%s%s.g%d.psi,%s%s.g%d.err_axis", pv->names[s], mark, g,
                        pv->names[s], mark, g, pv->names[s], mark, g, pv->names[s], mark, g) < 0)
                cli_out_write_failed(&out, errno);
    }
    if (fprintf(out.f, "\n") < 0) cli_out_write_failed(&out, errno);
    /* one row at a time into a buffer: 4 numbers of at most 24 characters
     * and a comma per series and gyro */
    size_t line_cap = 32 + (size_t)ns * (size_t)G * 4 * 25;
    char *line = malloc(line_cap);
    if (!line) {
        cli_out_abort(&out);
        fprintf(stderr, "emgyro: out of memory\n");
        return -1;
    }
    for (long i = 0; i < pv->n; ++i) {
        char *p = line;
        p += numfmt_g(pv->t[i], 17, p);
        const double *row = &pv->v[(size_t)i * (size_t)ns * (size_t)G * 4];
        for (int s = 0; s < ns; ++s)
            for (int g = 0; g < G; ++g) {
                if (i >= pv->len[s]) {
                    memcpy(p, ",,,,", 4);
                    p += 4;
                    continue;
                }
                const double *v = &row[((size_t)s * (size_t)G + (size_t)g) * 4];
                for (int k = 0; k < 4; ++k) {
                    *p++ = ',';
                    p += numfmt_g(v[k], 17, p);
                }
            }
        *p++ = '\n';
        if (fwrite(line, 1, (size_t)(p - line), out.f) != (size_t)(p - line)) {
            cli_out_write_failed(&out, errno);
            break;
        }
    }
    free(line);
    return cli_out_commit(&out);
}

/* ---- the picture ------------------------------------------------------------ */

/* Every sample of pv into the envelopes (`zoom` over [0, d->t_zoom]), and
 * from them the panels' data ranges into d (the series in range only) and
 * each engine's largest axis error into max_err[ns - 1] with the smallest
 * positive one in *min_pos. */
static void draw_data(const plot_values *pv, plot_env *env, plot_env *zoom, plot_desc *d, double *max_err,
                      double *min_pos)
{
    int G = pv->G, ns = pv->ns, nvals = ns * G * 4;
    for (long i = 0; i < pv->n; ++i) {
        double t = pv->t[i];
        const double *vals = &pv->v[(size_t)i * (size_t)nvals];
        for (int s = 0; s < ns; ++s) {
            if (i >= pv->len[s]) continue;
            for (int g = 0; g < G; ++g) {
                const double *v = &vals[(s * G + g) * 4];
                if (pv->in_range[s]) {
                    for (int q = 0; q < 3; ++q) {
                        d->lo[q] = fmin(d->lo[q], v[q]);
                        d->hi[q] = fmax(d->hi[q], v[q]);
                    }
                    if (t <= d->t_zoom) {
                        d->zoom_lo = fmin(d->zoom_lo, v[1]);
                        d->zoom_hi = fmax(d->zoom_hi, v[1]);
                    }
                }
                if (s > 0) {
                    max_err[s - 1] = fmax(max_err[s - 1], v[3]);
                    if (v[3] > 0.0) *min_pos = fmin(*min_pos, v[3]);
                }
            }
        }
        plot_env_add(env, t, vals);
        plot_env_add(zoom, t, vals);
    }
}

int plot_draw_start(const char *png_path, const emg_scene *scene, const emg_comparison *cmp, const plot_values *pv,
                    double t_end, plot_job *job)
{
    const emg_reference *ref = &cmp->ref;
    int G = pv->G, ns = pv->ns;
    double dt = 0.0;
    for (int r = 0; r < cmp->row_count; ++r)
        if (dt == 0.0 && cmp->rows[r].steps > 0 && cmp->rows[r].ok) dt = t_end / (double)cmp->rows[r].steps;
    char zoom_why[96], ref_text[160];
    if (ref->kind == EMG_REF_RK4_HALVING) snprintf(ref_text, sizeof ref_text, "RK4 h = %.3g s", ref->h);
    else snprintf(ref_text, sizeof ref_text, "DOP853, estimated error %.2g", ref->error_estimate);
    int failed[EMG_COMPARE_MAX_ENGINES + 1];
    for (int s = 0; s < ns && s <= EMG_COMPARE_MAX_ENGINES; ++s) failed[s] = !pv->in_range[s];
    plot_desc d = plot_desc_default();
    d.scene_name = scene->name;
    d.ref_text = ref_text;
    d.dt = dt;
    d.t_end = t_end;
    d.zoom_why = zoom_why;
    d.gyro_count = G;
    d.gyro_shown = G < 4 ? G : 4;
    d.series_count = ns;
    d.names = pv->names;
    d.failed = failed;
    plot_zoom_window(&scene->gyros[0].model, &scene->gyros[0].state0, t_end, &d.t_zoom, zoom_why, sizeof zoom_why);
    /* the envelopes, from every sample (a column per pixel of the plot's width, about 800) */
    plot_env env, zoom;
    memset(&env, 0, sizeof env);
    memset(&zoom, 0, sizeof zoom);
    if (plot_env_init(&env, 800, ns * G * 4, 0.0, t_end) != 0 ||
        plot_env_init(&zoom, 800, ns * G * 4, 0.0, d.t_zoom) != 0) {
        plot_env_free(&env);
        fprintf(stderr, "emgyro: out of memory for the plot\n");
        return -1;
    }
    double max_err[EMG_COMPARE_MAX_ENGINES] = {0}, min_pos = INFINITY;
    draw_data(pv, &env, &zoom, &d, max_err, &min_pos);
    plot_error_range(max_err, ns - 1, min_pos, &d.err_lo, &d.err_hi);
    int rc = plot_render_start(png_path, &d, &env, &zoom, job);
    plot_env_free(&env);
    plot_env_free(&zoom);
    return rc;
}

void plot_csv_path_for(const char *png, char *out, size_t size)
{
    size_t n = strlen(png);
    if (n > 4 && strcmp(png + n - 4, ".png") == 0) snprintf(out, size, "%.*s.csv", (int)(n - 4), png);
    else snprintf(out, size, "%s.csv", png);
}
