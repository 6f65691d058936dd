/* The compare command's plot: the values it shows, the data CSV and the
 * gnuplot picture. */
#define _POSIX_C_SOURCE 200809L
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

/* One thread's share: series s_first .. s_end - 1, with its own ranges
 * (merged after). */
typedef struct values_part {
    plot_values *pv;
    const emg_scene *scene;
    const emg_traj *ref;
    int s_first, s_end; /* series of this part */
    int counts;         /* this part counts the samples in the envelopes' columns */
    double *euler;      /* [(s_end - s_first) G 3]: each series' and gyro's last Euler angles (unwrapping) */
    double lo[3], hi[3], zoom_lo, zoom_hi, min_pos;
} values_part;

/* The four quantities of series s_first .. s_end - 1 at every sample (psi
 * and phi unwrapped sample by sample from the scene's angles), added to
 * the envelopes and ranges sample by sample. */
static void *values_fill(void *arg)
{
    values_part *part = arg;
    plot_values *pv = part->pv;
    int G = pv->G, ns = pv->ns, nvals = ns * G * 4;
    int first = part->s_first * G * 4, count = (part->s_end - part->s_first) * G * 4;
    for (int s = part->s_first; s < part->s_end; ++s)
        for (int g = 0; g < G; ++g)
            memcpy(&part->euler[((size_t)(s - part->s_first) * (size_t)G + (size_t)g) * 3],
                   part->scene->gyros[g].euler0, 3 * sizeof(double));
    for (int q = 0; q < 3; ++q) {
        part->lo[q] = INFINITY;
        part->hi[q] = -INFINITY;
    }
    part->zoom_lo = INFINITY;
    part->zoom_hi = -INFINITY;
    part->min_pos = INFINITY;
    for (long i = 0; i < pv->n; ++i) {
        double *row = &pv->v[(size_t)i * (size_t)nvals];
        double t = pv->t[i];
        for (int s = part->s_first; s < part->s_end; ++s)
            for (int g = 0; g < G; ++g) {
                double *v = &row[((size_t)s * (size_t)G + (size_t)g) * 4];
                if (i >= pv->len[s]) {
                    v[0] = v[1] = v[2] = v[3] = NAN;
                    continue;
                }
                const emg_state *st = &pv->series[s]->s[i * G + g];
                double *e = &part->euler[((size_t)(s - part->s_first) * (size_t)G + (size_t)g) * 3];
                emg_run_euler_unwrapped(st, e);
                v[0] = emg_vec3_norm(st->w_body);
                v[1] = e[1];
                v[2] = e[0];
                v[3] = emg_run_axis_error(st, &part->ref->s[i * G + g]);
                if (pv->in_range[s]) {
                    for (int q = 0; q < 3; ++q) {
                        part->lo[q] = fmin(part->lo[q], v[q]);
                        part->hi[q] = fmax(part->hi[q], v[q]);
                    }
                    if (t <= pv->t_zoom) {
                        part->zoom_lo = fmin(part->zoom_lo, v[1]);
                        part->zoom_hi = fmax(part->zoom_hi, v[1]);
                    }
                }
                if (s > 0) {
                    pv->max_err[s - 1] = fmax(pv->max_err[s - 1], v[3]);
                    if (v[3] > 0.0) part->min_pos = fmin(part->min_pos, v[3]);
                }
            }
        plot_env_add_part(&pv->env, t, row, first, count, part->counts);
        plot_env_add_part(&pv->zoom, t, row, first, count, part->counts);
    }
    return NULL;
}

int plot_values_compute(const emg_scene *scene, const emg_comparison *cmp, double t_end, plot_values *pv)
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
    pv->t_end = t_end;
    plot_zoom_window(&scene->gyros[0].model, &scene->gyros[0].state0, t_end, &pv->t_zoom, pv->zoom_why,
                     sizeof pv->zoom_why);
    /* the envelopes: a column per pixel of the plot's width, about 800 */
    int nvals = pv->ns * pv->G * 4;
    pv->v = malloc((size_t)pv->n * (size_t)nvals * sizeof *pv->v);
    values_part parts[2] = {{pv, scene, &ref->tr, 0, pv->ns / 2, 1, NULL, {0}, {0}, 0, 0, 0},
                            {pv, scene, &ref->tr, pv->ns / 2, pv->ns, 0, NULL, {0}, {0}, 0, 0, 0}};
    for (int k = 0; k < 2; ++k)
        parts[k].euler = malloc(((size_t)(parts[k].s_end - parts[k].s_first) * (size_t)pv->G * 3 + 1) * sizeof(double));
    int ok = pv->v && parts[0].euler && parts[1].euler && plot_env_init(&pv->env, 800, nvals, 0.0, t_end) == 0 &&
        plot_env_init(&pv->zoom, 800, nvals, 0.0, pv->t_zoom) == 0;
    if (ok) {
        /* two threads, half of the series each (the engines are done: both
         * cores are free) */
        pthread_t other;
        int threaded = pthread_create(&other, NULL, values_fill, &parts[1]) == 0;
        values_fill(&parts[0]);
        if (threaded) pthread_join(other, NULL);
        else values_fill(&parts[1]);
        for (int q = 0; q < 3; ++q) {
            pv->lo[q] = fmin(parts[0].lo[q], parts[1].lo[q]);
            pv->hi[q] = fmax(parts[0].hi[q], parts[1].hi[q]);
        }
        pv->zoom_lo = fmin(parts[0].zoom_lo, parts[1].zoom_lo);
        pv->zoom_hi = fmax(parts[0].zoom_hi, parts[1].zoom_hi);
        pv->min_pos = fmin(parts[0].min_pos, parts[1].min_pos);
    }
    free(parts[0].euler);
    free(parts[1].euler);
    if (!ok) {
        fprintf(stderr, "emgyro: out of memory for the plot's values\n");
        return -1;
    }
    return 0;
}

void plot_values_free(plot_values *pv)
{
    free(pv->v);
    plot_env_free(&pv->env);
    plot_env_free(&pv->zoom);
    memset(pv, 0, sizeof *pv);
}

/* ---- the CSV ---------------------------------------------------------------- */

int plot_write_csv(const char *path, const plot_values *pv)
{
    cli_out out;
    if (cli_out_open(&out, path) != 0) return -1;
    int G = pv->G, ns = pv->ns;
    fprintf(out.f, "t");
    for (int s = 0; s < ns; ++s)
        for (int g = 0; g < G; ++g)
            fprintf(out.f, ",%s.g%d.w_norm,%s.g%d.theta,%s.g%d.psi,%s.g%d.err_axis", pv->names[s], g, pv->names[s], g,
                    pv->names[s], g, pv->names[s], g);
    fprintf(out.f, "\n");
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
        if (fwrite(line, 1, (size_t)(p - line), out.f) != (size_t)(p - line)) break;
    }
    free(line);
    return cli_out_commit(&out);
}

/* ---- the picture ------------------------------------------------------------ */

int plot_draw_start(const char *png_path, const emg_scene *scene, const emg_comparison *cmp, const plot_values *pv,
                    plot_job *job)
{
    const emg_reference *ref = &cmp->ref;
    int G = pv->G, ns = pv->ns;
    double dt = 0.0;
    for (int r = 0; r < cmp->row_count; ++r)
        if (dt == 0.0 && cmp->rows[r].steps > 0 && cmp->rows[r].ok) dt = pv->t_end / (double)cmp->rows[r].steps;
    char ref_text[160];
    if (ref->kind == EMG_REF_RK4_HALVING) snprintf(ref_text, sizeof ref_text, "RK4 h = %.3g s", ref->h);
    else snprintf(ref_text, sizeof ref_text, "DOP853, estimated error %.2g", ref->error_estimate);
    plot_desc d = {NULL,
                   NULL,
                   NULL,
                   scene->name,
                   ref_text,
                   dt,
                   pv->t_end,
                   pv->t_zoom,
                   pv->zoom_why,
                   G,
                   G < 4 ? G : 4,
                   ns,
                   pv->names,
                   0.0,
                   0.0,
                   {pv->lo[0], pv->lo[1], pv->lo[2]},
                   {pv->hi[0], pv->hi[1], pv->hi[2]},
                   pv->zoom_lo,
                   pv->zoom_hi,
                   0,
                   NULL};
    plot_error_range(pv->max_err, ns - 1, pv->min_pos, &d.err_lo, &d.err_hi);
    return plot_render_start(png_path, &d, &pv->env, &pv->zoom, job);
}

void plot_csv_path_for(const char *png, char *out, size_t size)
{
    size_t n = strlen(png);
    if (n > 4 && strcmp(png + n - 4, ".png") == 0) snprintf(out, size, "%.*s.csv", (int)(n - 4), png);
    else snprintf(out, size, "%s.csv", png);
}
