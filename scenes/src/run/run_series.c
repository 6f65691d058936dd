/* The series a plot draws (emgyro/run.h): a comparison's samples as |w|,
 * theta, psi and the axis error, each from the run layer's one definition,
 * and the nutation period the plot's zoom window is made of. */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "emgyro/emgyro.h"
#include "emgyro/oracle.h"
#include "emgyro/run.h"

void emg_run_series_values(const emg_state *state, const double euler[3], const emg_state *ref, double *v)
{
    v[EMG_RUN_SERIES_W_NORM] = emg_vec3_norm(state->w_body);
    v[EMG_RUN_SERIES_THETA] = euler[1];
    v[EMG_RUN_SERIES_PSI] = euler[0];
    v[EMG_RUN_SERIES_ERR_AXIS] = ref ? emg_run_axis_error(state, ref) : NAN;
}

/* Half of the series, filled on a thread of its own. */
typedef struct series_part {
    emg_run_series *out;
    const emg_scene *scene;
    const emg_traj *const *tr; /* [series_count]: each series' trajectory; tr[0] the reference */
    int s_first, s_end;        /* series of this part */
} series_part;

/* The quantities of series s_first .. s_end - 1 at every sample (psi and
 * phi unwrapped sample by sample from the scene's angles). */
static void *series_fill(void *arg)
{
    series_part *part = arg;
    emg_run_series *out = part->out;
    int G = out->gyro_count, ns = out->series_count;
    const emg_traj *ref = part->tr[0];
    for (int s = part->s_first; s < part->s_end; ++s)
        for (int g = 0; g < G; ++g) {
            double e[3];
            memcpy(e, part->scene->gyros[g].euler0, sizeof e);
            for (long i = 0; i < out->n; ++i) {
                double *v =
                    &out->v[(((size_t)i * (size_t)ns + (size_t)s) * (size_t)G + (size_t)g) * EMG_RUN_SERIES_QUANTITIES];
                if (i >= out->len[s]) {
                    for (int q = 0; q < EMG_RUN_SERIES_QUANTITIES; ++q) v[q] = NAN;
                    continue;
                }
                const emg_state *st = &part->tr[s]->s[i * G + g];
                emg_run_euler_unwrapped(st, e);
                emg_run_series_values(st, e, &ref->s[i * G + g], v);
            }
        }
    return NULL;
}

/* Each engine's largest axis error and the smallest positive one of any
 * engine, over the samples each has. */
static void series_max_errors(emg_run_series *out)
{
    int G = out->gyro_count, ns = out->series_count;
    out->min_pos_err_axis = INFINITY;
    for (long i = 0; i < out->n; ++i)
        for (int s = 1; s < ns; ++s) {
            if (i >= out->len[s]) continue;
            for (int g = 0; g < G; ++g) {
                double e =
                    out->v[(((size_t)i * (size_t)ns + (size_t)s) * (size_t)G + (size_t)g) * EMG_RUN_SERIES_QUANTITIES +
                           EMG_RUN_SERIES_ERR_AXIS];
                out->max_err_axis[s] = fmax(out->max_err_axis[s], e);
                if (e > 0.0) out->min_pos_err_axis = fmin(out->min_pos_err_axis, e);
            }
        }
}

emg_status emg_run_series_compute(const emg_scene *scene, const emg_comparison *cmp, const emg_compare_opts *opts,
                                  emg_run_series *out, emg_error *err)
{
    memset(out, 0, sizeof *out);
    const emg_traj *tr[EMG_COMPARE_MAX_ENGINES + 1];
    const emg_reference *ref = &cmp->ref;
    out->gyro_count = scene->gyro_count;
    out->n = ref->tr.n;
    out->t = ref->tr.t;
    out->dt = opts->dt;
    tr[0] = &ref->tr;
    out->ok[0] = 1;
    out->len[0] = ref->tr.n;
    out->names[0] = "reference";
    out->series_count = 1;
    for (int r = 0; r < cmp->row_count; ++r) {
        const emg_compare_row *row = &cmp->rows[r];
        if (row->tr.n <= 0) continue;
        int s = out->series_count++;
        tr[s] = &row->tr;
        out->ok[s] = row->ok;
        out->len[s] = row->tr.n < ref->tr.n ? row->tr.n : ref->tr.n;
        out->names[s] = row->engine->name;
    }
    int ns = out->series_count;
    out->v = malloc((size_t)out->n * (size_t)ns * (size_t)out->gyro_count * EMG_RUN_SERIES_QUANTITIES * sizeof *out->v);
    if (!out->v) return emg_fail(err, EMG_ERR_NOMEM, "series", "out of memory for the plot's values");
    /* two threads, half of the series each (the engines are done: both
     * cores are free) */
    series_part parts[2] = {{out, scene, tr, 0, ns / 2}, {out, scene, tr, ns / 2, ns}};
    pthread_t other;
    int threaded = pthread_create(&other, NULL, series_fill, &parts[1]) == 0;
    series_fill(&parts[0]);
    if (threaded) pthread_join(other, NULL);
    else series_fill(&parts[1]);
    series_max_errors(out);
    return EMG_OK;
}

void emg_run_series_free(emg_run_series *series)
{
    free(series->v);
    memset(series, 0, sizeof *series);
}

emg_status emg_run_undamped_nutation_period(const emg_model *model, const emg_state *state, double *period, int *damped,
                                            emg_error *err)
{
    emg_model undamped = *model;
    *damped = undamped.def.I1 != 0.0 || undamped.def.I3 != 0.0 || undamped.def.tau3 != 0.0;
    undamped.def.I1 = undamped.def.I3 = undamped.def.tau3 = 0.0;
    emg_nutation nut;
    emg_status st = emg_nutation_eval(&undamped, state, &nut, err);
    if (st != EMG_OK) return st;
    *period = nut.period;
    return EMG_OK;
}
