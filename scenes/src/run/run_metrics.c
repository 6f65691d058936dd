/* The error metrics of emgyro/run.h: one definition of each. */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "emgyro/emgyro.h"
#include "emgyro/run.h"
#include "run_internal.h"

double emg_run_axis_error(const emg_state *a, const emg_state *b) { return emg_axis_angle(a->q, b->q); }

double emg_run_w_body_error(const emg_state *a, const emg_state *b)
{
    const double d[3] = {a->w_body[0] - b->w_body[0], a->w_body[1] - b->w_body[1], a->w_body[2] - b->w_body[2]};
    return emg_vec3_norm(d);
}

void emg_run_euler_unwrapped(const emg_state *state, double prev_euler[3])
{
    double e[3];
    emg_euler_from_quat(state->q, e);
    prev_euler[0] = emg_angle_unwrap(prev_euler[0], e[0]);
    prev_euler[1] = e[1];
    prev_euler[2] = emg_angle_unwrap(prev_euler[2], e[2]);
}

/* Fold |a - b| of each invariant into the maxima *energy, *axial, *p_psi. */
static void invariants_diff_max(const emg_invariants *a, const emg_invariants *b, double *energy, double *axial,
                                double *p_psi)
{
    *energy = fmax(*energy, fabs(a->energy - b->energy));
    *axial = fmax(*axial, fabs(a->axial_momentum - b->axial_momentum));
    *p_psi = fmax(*p_psi, fabs(a->p_psi - b->p_psi));
}

void emg_run_drift_add(emg_run_drift *drift, const emg_invariants *inv)
{
    if (drift->samples == 0) drift->first = *inv;
    drift->samples += 1;
    invariants_diff_max(inv, &drift->first, &drift->max.energy, &drift->max.axial_momentum, &drift->max.p_psi);
}

/* Fold the errors of one sample of one gyro into *out; euler_run and
 * euler_ref are that gyro's unwrapped angles so far (updated). */
static void errors_add(const emg_model *m, const emg_state *se, const emg_state *sr, double euler_run[3],
                       double euler_ref[3], emg_run_errors *out)
{
    emg_run_euler_unwrapped(se, euler_run);
    emg_run_euler_unwrapped(sr, euler_ref);
    emg_invariants ie, ir;
    emg_invariants_eval(m, se, &ie);
    emg_invariants_eval(m, sr, &ir);
    out->axis = fmax(out->axis, emg_run_axis_error(se, sr));
    out->theta = fmax(out->theta, fabs(euler_run[1] - euler_ref[1]));
    /* modulo 2 pi: robust to a wrap that sparse samples miss in one of the two */
    out->psi = fmax(out->psi, fabs(remainder(euler_run[0] - euler_ref[0], 2.0 * EMG_PI)));
    out->w_norm = fmax(out->w_norm, fabs(emg_vec3_norm(se->w_body) - emg_vec3_norm(sr->w_body)));
    out->w_body = fmax(out->w_body, emg_run_w_body_error(se, sr));
    invariants_diff_max(&ie, &ir, &out->d_energy, &out->d_axial, &out->d_p_psi);
}

/* The one list of the metrics: a new metric is a field of emg_run_errors
 * (run.h), its lines in errors_add and errors_merge and its row here. */
static const emg_metric k_metrics[] = {
    {"axis_world", "err_axis_world[rad]", "max_error", "rad", offsetof(emg_run_errors, axis)},
    {"theta", "err_theta[rad]", "max_error", "rad", offsetof(emg_run_errors, theta)},
    {"psi", "err_psi[rad]", "max_error", "rad", offsetof(emg_run_errors, psi)},
    {"w_norm", "err_|w|[rad/s]", "max_error", "rad/s", offsetof(emg_run_errors, w_norm)},
    {"w_body", "err_w_body[rad/s]", "max_error", "rad/s", offsetof(emg_run_errors, w_body)},
    {"energy", "drift_energy[J]", "max_invariant_drift", "J", offsetof(emg_run_errors, d_energy)},
    {"axial_momentum", "drift_C_wz", "max_invariant_drift", "kg m^2/s", offsetof(emg_run_errors, d_axial)},
    {"p_psi", "drift_p_psi", "max_invariant_drift", "kg m^2/s", offsetof(emg_run_errors, d_p_psi)},
};
enum { METRIC_COUNT = (int)(sizeof k_metrics / sizeof k_metrics[0]) };

const emg_metric *emg_metric_table(int *count)
{
    *count = METRIC_COUNT;
    return k_metrics;
}

double emg_metric_value(const emg_metric *metric, const emg_run_errors *errors)
{
    double value;
    memcpy(&value, (const char *)errors + metric->offset, sizeof value);
    return value;
}

/* Field by field (not through the table's offsets: clang's analyzer then
 * loses track of the accumulator's allocations). */
static void errors_merge(const emg_run_errors *a, emg_run_errors *into)
{
    into->axis = fmax(into->axis, a->axis);
    into->theta = fmax(into->theta, a->theta);
    into->psi = fmax(into->psi, a->psi);
    into->w_norm = fmax(into->w_norm, a->w_norm);
    into->w_body = fmax(into->w_body, a->w_body);
    into->d_energy = fmax(into->d_energy, a->d_energy);
    into->d_axial = fmax(into->d_axial, a->d_axial);
    into->d_p_psi = fmax(into->d_p_psi, a->d_p_psi);
}

emg_status emg_run_errors_acc_init(emg_run_errors_acc *acc, const emg_scene *scene, const emg_traj *ref, emg_error *err)
{
    memset(acc, 0, sizeof *acc);
    int G = scene->gyro_count;
    acc->scene = scene;
    acc->ref = ref;
    acc->euler = malloc((size_t)G * 6 * sizeof *acc->euler);
    acc->per_gyro = calloc((size_t)G, sizeof *acc->per_gyro);
    if (!acc->euler || !acc->per_gyro) {
        emg_run_errors_acc_free(acc);
        return emg_fail(err, EMG_ERR_NOMEM, NULL, "out of memory for the errors of %d gyros", G);
    }
    for (int g = 0; g < G; ++g) {
        memcpy(&acc->euler[6 * g], scene->gyros[g].euler0, 3 * sizeof(double));
        memcpy(&acc->euler[6 * g + 3], scene->gyros[g].euler0, 3 * sizeof(double));
    }
    return EMG_OK;
}

void emg_run_errors_acc_free(emg_run_errors_acc *acc)
{
    free(acc->euler);
    free(acc->per_gyro);
    memset(acc, 0, sizeof *acc);
}

int emg_run_errors_acc_add(void *ctx, long step, double t, const emg_state *states, int gyro_count, emg_error *err)
{
    emg_run_errors_acc *acc = ctx;
    (void)step;
    (void)t;
    (void)err;
    if (acc->next >= acc->ref->n) return 0;
    const emg_state *ref_states = &acc->ref->s[acc->next * gyro_count];
    for (int g = 0; g < gyro_count; ++g) {
        errors_add(&acc->scene->gyros[g].model, &states[g], &ref_states[g], &acc->euler[6 * g], &acc->euler[6 * g + 3],
                   &acc->per_gyro[g]);
        errors_merge(&acc->per_gyro[g], &acc->merged);
    }
    acc->next += 1;
    return 0;
}

emg_status emg_run_errors_eval(const emg_scene *scene, const emg_traj *run, const emg_traj *ref,
                               emg_run_errors *per_gyro, emg_run_errors *merged, emg_error *err)
{
    emg_run_errors_acc acc;
    emg_status st = emg_run_errors_acc_init(&acc, scene, ref, err);
    if (st != EMG_OK) return st;
    int G = scene->gyro_count;
    for (long i = 0; i < run->n; ++i) emg_run_errors_acc_add(&acc, i, run->t[i], &run->s[i * G], G, err);
    if (per_gyro) memcpy(per_gyro, acc.per_gyro, (size_t)G * sizeof *per_gyro);
    if (merged) *merged = acc.merged;
    emg_run_errors_acc_free(&acc);
    return EMG_OK;
}

double emg_traj_diff(const emg_traj *a, const emg_traj *b)
{
    double d = 0.0;
    long n = a->n < b->n ? a->n : b->n;
    for (long i = 0; i < n * a->gyro_count; ++i) {
        double dz = emg_run_axis_error(&a->s[i], &b->s[i]);
        double dw = 0.0, wn = 0.0;
        for (int k = 0; k < 3; ++k) {
            double e = a->s[i].w_body[k] - b->s[i].w_body[k];
            dw += e * e;
            wn += b->s[i].w_body[k] * b->s[i].w_body[k];
        }
        dw = sqrt(dw) / fmax(1.0, sqrt(wn));
        if (!(dz <= d)) d = dz; /* a NaN propagates */
        if (!(dw <= d)) d = dw;
    }
    return d;
}
