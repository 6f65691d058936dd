/* The plot's reduced data: the min/max envelope and the axis-error range
 * (see plot_env.h). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "emgyro/run.h"
#include "plot_env.h"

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
    env->t_lo = malloc(n * sizeof *env->t_lo);
    env->t_hi = malloc(n * sizeof *env->t_hi);
    env->count = calloc((size_t)ncols, sizeof *env->count);
    if (!env->lo || !env->hi || !env->t_lo || !env->t_hi || !env->count) {
        plot_env_free(env);
        return -1;
    }
    for (size_t i = 0; i < n; ++i) env->lo[i] = env->hi[i] = env->t_lo[i] = env->t_hi[i] = NAN;
    return 0;
}

void plot_env_add(plot_env *env, double t, const double *vals)
{
    if (!(t >= env->t0 && t <= env->t1)) return;
    int c = (int)((t - env->t0) / (env->t1 - env->t0) * env->ncols);
    if (c >= env->ncols) c = env->ncols - 1;
    if (c < 0) c = 0;
    env->count[c] += 1;
    size_t at = (size_t)c * (size_t)env->nvals;
    double *lo = &env->lo[at], *hi = &env->hi[at], *t_lo = &env->t_lo[at], *t_hi = &env->t_hi[at];
    for (int k = 0; k < env->nvals; ++k) {
        double v = vals[k];
        if (isnan(v)) continue;
        if (isnan(lo[k]) || v < lo[k]) {
            lo[k] = v;
            t_lo[k] = t;
        }
        if (isnan(hi[k]) || v > hi[k]) {
            hi[k] = v;
            t_hi[k] = t;
        }
    }
}

void plot_env_free(plot_env *env)
{
    free(env->lo);
    free(env->hi);
    free(env->t_lo);
    free(env->t_hi);
    free(env->count);
    memset(env, 0, sizeof *env);
}

plot_desc plot_desc_default(void)
{
    plot_desc d;
    memset(&d, 0, sizeof d);
    d.ref_text = "";
    d.zoom_why = "";
    d.err_lo = 1e-12;
    d.err_hi = 1.0;
    for (int q = 0; q < 3; ++q) {
        d.lo[q] = INFINITY;
        d.hi[q] = -INFINITY;
    }
    d.zoom_lo = INFINITY;
    d.zoom_hi = -INFINITY;
    return d;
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

void plot_zoom_window(const struct emg_model *model, const struct emg_state *state0, double t_end, double *t_zoom,
                      char *why, size_t size)
{
    double period = 0.0;
    int damped = 0;
    if (emg_run_undamped_nutation_period(model, state0, &period, &damped, NULL) == EMG_OK && period > 0.0 &&
        3.0 * period < t_end) {
        *t_zoom = 3.0 * period;
        snprintf(why, size, "3 nutation periods of %.3g s%s", period, damped ? ", the undamped initial motion's" : "");
    } else {
        *t_zoom = t_end / 10.0;
        snprintf(why, size, "the first tenth of the run");
    }
}
