/* The compare command's plot: the values it shows, the data CSV and the
 * gnuplot picture. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "numfmt.h"
#include "plot.h"
#include "plot_env.h"

/* ---- the values ----------------------------------------------------------- */

int plot_values_compute(const emg_scene *scene, const emg_comparison *cmp, const emg_compare_opts *opts,
                        plot_values *pv)
{
    emg_error err;
    if (emg_run_series_compute(scene, cmp, opts, pv, &err) != EMG_OK) {
        fprintf(stderr, "emgyro: %s\n", err.message);
        return -1;
    }
    return 0;
}

void plot_values_free(plot_values *pv) { emg_run_series_free(pv); }

/* ---- the CSV ---------------------------------------------------------------- */

int plot_write_csv(const char *path, const plot_values *pv)
{
    cli_out out;
    if (cli_out_open(&out, path) != 0) return -1;
    int G = pv->gyro_count, ns = pv->series_count;
    /* the first failed write's errno is the reason given (a later fflush
     * or ferror no longer knows it) */
    if (fprintf(out.f, "t") < 0) cli_out_write_failed(&out, errno);
    for (int s = 0; s < ns; ++s) {
        const char *mark = pv->ok[s] ? "" : "(failed)"; /* an engine that failed: its columns say so */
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

/* Every sample of pv into the envelopes (`zoom` over [0, d->t_zoom]; NULL:
 * the zoom is made apart), and
 * from them the panels' data ranges into d (the series that ran to the
 * end only: a blow-up would squash every other curve). */
static void draw_data(const plot_values *pv, plot_env *env, plot_env *zoom, plot_desc *d)
{
    int G = pv->gyro_count, ns = pv->series_count, nvals = ns * G * EMG_RUN_SERIES_QUANTITIES;
    for (long i = 0; i < pv->n; ++i) {
        double t = pv->t[i];
        const double *vals = &pv->v[(size_t)i * (size_t)nvals];
        for (int s = 0; s < ns; ++s) {
            if (i >= pv->len[s] || !pv->ok[s]) continue;
            for (int g = 0; g < G; ++g) {
                const double *v = &vals[(s * G + g) * EMG_RUN_SERIES_QUANTITIES];
                for (int q = 0; q < 3; ++q) {
                    d->lo[q] = fmin(d->lo[q], v[q]);
                    d->hi[q] = fmax(d->hi[q], v[q]);
                }
                if (zoom && t <= d->t_zoom) {
                    d->zoom_lo = fmin(d->zoom_lo, v[EMG_RUN_SERIES_THETA]);
                    d->zoom_hi = fmax(d->zoom_hi, v[EMG_RUN_SERIES_THETA]);
                }
            }
        }
        plot_env_add(env, t, vals);
        if (zoom) plot_env_add(zoom, t, vals);
    }
}

/* The zoom window's samples at every step: the comparison run again over
 * [0, d->t_zoom] with a sample at each step (the same engines, step,
 * reference kind and tolerance), each sample's theta into `zoom` and the
 * zoom panel's range into d (from the series of pv that ran to the end).
 * Returns 0, or -1 when that run could not be made (nothing added). */
static int zoom_every_step(const emg_scene *scene, const emg_comparison *cmp, const emg_compare_opts *opts,
                           const plot_values *pv, plot_env *zoom, plot_desc *d)
{
    emg_compare_opts zo = *opts;
    zo.steps = emg_run_steps_for(d->t_zoom, opts->dt);
    zo.every = 1;
    zo.keep_trajectories = 1;
    zo.hooks = NULL;
    const emg_engine *engines[EMG_COMPARE_MAX_ENGINES];
    for (int r = 0; r < cmp->row_count; ++r) engines[r] = cmp->rows[r].engine;
    emg_comparison *zc = malloc(sizeof *zc);
    emg_error err;
    if (!zc || emg_compare(scene, engines, cmp->row_count, &zo, zc, &err) != EMG_OK) {
        free(zc);
        return -1;
    }
    plot_values zs;
    int rc = -1;
    if (emg_run_series_compute(scene, zc, &zo, &zs, &err) == EMG_OK && zs.series_count == pv->series_count) {
        int G = zs.gyro_count, ns = zs.series_count, nvals = ns * G * EMG_RUN_SERIES_QUANTITIES;
        for (long i = 0; i < zs.n && zs.t[i] <= d->t_zoom; ++i) {
            const double *vals = &zs.v[(size_t)i * (size_t)nvals];
            for (int s = 0; s < ns; ++s)
                for (int g = 0; g < G && i < zs.len[s] && pv->ok[s]; ++g) {
                    double theta = vals[(s * G + g) * EMG_RUN_SERIES_QUANTITIES + EMG_RUN_SERIES_THETA];
                    d->zoom_lo = fmin(d->zoom_lo, theta);
                    d->zoom_hi = fmax(d->zoom_hi, theta);
                }
            plot_env_add(zoom, zs.t[i], vals);
        }
        rc = 0;
    }
    emg_run_series_free(&zs);
    emg_comparison_free(zc);
    free(zc);
    return rc;
}

int plot_draw_start(const char *png_path, const emg_scene *scene, const emg_comparison *cmp,
                    const emg_compare_opts *opts, const plot_values *pv, double t_end, plot_job *job)
{
    const emg_reference *ref = &cmp->ref;
    int G = pv->gyro_count, ns = pv->series_count;
    char zoom_why[96], ref_text[160];
    if (ref->kind == EMG_REF_RK4_HALVING) snprintf(ref_text, sizeof ref_text, "RK4 h = %.3g s", ref->h);
    else snprintf(ref_text, sizeof ref_text, "DOP853, estimated error %.2g", ref->error_estimate);
    int failed[EMG_COMPARE_MAX_ENGINES + 1];
    for (int s = 0; s < ns && s <= EMG_COMPARE_MAX_ENGINES; ++s) failed[s] = !pv->ok[s];
    plot_desc d = plot_desc_default();
    d.scene_name = scene->name;
    d.ref_text = ref_text;
    d.dt = pv->dt;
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
    int zoomed = zoom_every_step(scene, cmp, opts, pv, &zoom, &d) == 0;
    draw_data(pv, &env, zoomed ? NULL : &zoom, &d);
    plot_error_range(&pv->max_err_axis[1], ns - 1, pv->min_pos_err_axis, &d.err_lo, &d.err_hi);
    int rc = plot_render_start(png_path, &d, &env, &zoom, job);
    plot_env_free(&env);
    plot_env_free(&zoom);
    return rc;
}

/* What a run's zoom collects at each step (zoom_sample): the envelope,
 * the unwrapped angles so far, one row of values, theta's range. */
typedef struct zoom_run {
    const emg_scene *scene;
    plot_env *zoom;
    double *euler, *vals; /* [3 G], [4 G] */
    double *lo, *hi;
} zoom_run;

static int zoom_sample(void *ctx, long step, double t, const emg_state *states, int gyro_count, emg_error *err)
{
    (void)step;
    (void)err;
    zoom_run *z = ctx;
    for (int g = 0; g < gyro_count; ++g) {
        double *e = &z->euler[3 * g], *v = &z->vals[EMG_RUN_SERIES_QUANTITIES * g];
        emg_run_euler_unwrapped(&states[g], e);
        emg_run_series_values(&states[g], e, NULL, v);
        if (t <= z->zoom->t1) {
            *z->lo = fmin(*z->lo, v[EMG_RUN_SERIES_THETA]);
            *z->hi = fmax(*z->hi, v[EMG_RUN_SERIES_THETA]);
        }
    }
    plot_env_add(z->zoom, t, z->vals);
    return 0;
}

int plot_run_zoom(const emg_engine *engine, const emg_scene *scene, double dt, plot_env *zoom, double *lo, double *hi)
{
    int G = scene->gyro_count;
    plot_env fresh;
    double zlo = INFINITY, zhi = -INFINITY; /* theta's range over the window */
    zoom_run z = {scene,
                  &fresh,
                  malloc(3 * sizeof(double) * (size_t)G),
                  malloc(EMG_RUN_SERIES_QUANTITIES * sizeof(double) * (size_t)G),
                  &zlo,
                  &zhi};
    int rc = -1;
    if (z.euler && z.vals && plot_env_init(&fresh, zoom->ncols, zoom->nvals, zoom->t0, zoom->t1) == 0) {
        for (int g = 0; g < G; ++g) memcpy(&z.euler[3 * g], scene->gyros[g].euler0, 3 * sizeof(double));
        emg_run_info info;
        emg_error err;
        if (emg_run_engine(engine, scene, dt, emg_run_steps_for(zoom->t1, dt), 1, zoom_sample, &z, NULL, &info, &err) ==
            EMG_OK) {
            plot_env_free(zoom);
            *zoom = fresh;
            *lo = zlo;
            *hi = zhi;
            rc = 0;
        } else {
            plot_env_free(&fresh);
        }
    }
    free(z.euler);
    free(z.vals);
    return rc;
}

void plot_csv_path_for(const char *png, char *out, size_t size)
{
    size_t n = strlen(png);
    if (n > 4 && strcmp(png + n - 4, ".png") == 0) snprintf(out, size, "%.*s.csv", (int)(n - 4), png);
    else snprintf(out, size, "%s.csv", png);
}
