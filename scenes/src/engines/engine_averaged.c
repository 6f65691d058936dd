/* Engine "averaged": the first-order averaged predictor (emgyro/averaged.h)
 * in closed form, one predictor per gyro. step only advances the time (h
 * sets the output times, never the accuracy); read evaluates the closed
 * form at the current time. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include "emgyro/averaged.h"
#include "emgyro/engine.h"

typedef struct avg_instance {
    int gyro_count;
    emg_model *models;   /* gyro_count copies (kept to rebuild a predictor for a longer horizon) */
    emg_state *states0;  /* gyro_count initial states */
    emg_avg *predictors; /* gyro_count */
    double t0;           /* s: common start time of the scene */
    double t;            /* s: current time */
    long steps;
} avg_instance;

static void avg_destroy(void *instance)
{
    avg_instance *self = instance;
    if (!self) return;
    free(self->models);
    free(self->states0);
    free(self->predictors);
    free(self);
}

/* Prefix err->message with "averaged: gyro i: " (the predictor's own
 * message already starts with "averaged: "). */
static void avg_prefix_gyro(emg_error *err, int i)
{
    if (!err) return;
    char msg[sizeof err->message];
    const char *m = err->message;
    const char *tag = "averaged: ";
    size_t n = 0;
    while (tag[n] && m[n] == tag[n]) ++n;
    if (!tag[n]) m += n;
    snprintf(msg, sizeof msg, "averaged: gyro %d: %.470s", i, m);
    snprintf(err->message, sizeof err->message, "%s", msg);
    char field[sizeof err->field];
    snprintf(field, sizeof field, "gyros[%d].%.40s", i, err->field);
    snprintf(err->field, sizeof err->field, "%s", field);
}

/* (Re)build every predictor for [t0, t0 + horizon]. */
static emg_status avg_build(avg_instance *self, double horizon, emg_error *err)
{
    for (int i = 0; i < self->gyro_count; ++i) {
        emg_status st = emg_avg_init(&self->predictors[i], &self->models[i], &self->states0[i], horizon, err);
        if (st != EMG_OK) {
            avg_prefix_gyro(err, i);
            return st;
        }
    }
    return EMG_OK;
}

static emg_status avg_create(const emg_scene *scene, void **instance_out, emg_error *err)
{
    *instance_out = NULL;
    if (!scene || scene->gyro_count < 1)
        return emg_fail(err, EMG_ERR_INVALID, "gyros", "averaged: the scene has no gyros (need at least 1)");
    avg_instance *self = calloc(1, sizeof *self);
    if (!self) return emg_fail(err, EMG_ERR_NOMEM, NULL, "averaged: out of memory");
    self->gyro_count = scene->gyro_count;
    self->models = calloc((size_t)scene->gyro_count, sizeof *self->models);
    self->states0 = calloc((size_t)scene->gyro_count, sizeof *self->states0);
    self->predictors = calloc((size_t)scene->gyro_count, sizeof *self->predictors);
    if (!self->models || !self->states0 || !self->predictors) {
        avg_destroy(self);
        return emg_fail(err, EMG_ERR_NOMEM, NULL, "averaged: out of memory for %d gyros", scene->gyro_count);
    }
    for (int i = 0; i < scene->gyro_count; ++i) {
        self->models[i] = scene->gyros[i].model;
        self->states0[i] = scene->gyros[i].state0;
    }
    self->t0 = self->states0[0].t;
    self->t = self->t0;
    double horizon = scene->t_end > 0.0 && isfinite(scene->t_end) ? scene->t_end : 0.0;
    if (scene->dt > 0.0 && isfinite(scene->dt)) horizon += scene->dt;
    emg_status st = avg_build(self, horizon, err);
    if (st != EMG_OK) {
        avg_destroy(self);
        return st;
    }
    *instance_out = self;
    return EMG_OK;
}

static emg_status avg_step(void *instance, double h, emg_error *err)
{
    avg_instance *self = instance;
    if (!(h > 0.0) || !isfinite(h))
        return emg_fail(err, EMG_ERR_INVALID, "h", "averaged: step h = %g s must be finite and > 0", h);
    double t_next = self->t + h;
    double horizon = self->predictors[0].horizon;
    if (t_next - self->t0 > horizon) {
        /* run longer than the scene's t_end: rebuild for twice the time, so
         * the refusal checks (C wz - q keeps its sign) cover it */
        double longer = fmax(2.0 * (t_next - self->t0), horizon);
        emg_status st = avg_build(self, longer, err);
        if (st != EMG_OK) return st;
    }
    self->t = t_next;
    self->steps += 1;
    return EMG_OK;
}

static emg_status avg_read(void *instance, int gyro, emg_state *state_out, emg_error *err)
{
    avg_instance *self = instance;
    if (gyro < 0 || gyro >= self->gyro_count)
        return emg_fail(err, EMG_ERR_INVALID, "gyro", "averaged: gyro index %d is out of range [0, %d)", gyro,
                        self->gyro_count);
    emg_avg_sample s;
    emg_status st = emg_avg_eval(&self->predictors[gyro], self->t, &s, err);
    if (st != EMG_OK) {
        avg_prefix_gyro(err, gyro);
        return st;
    }
    *state_out = s.state;
    return EMG_OK;
}

static void avg_stats(void *instance, emg_engine_stats *stats_out)
{
    const avg_instance *self = instance;
    stats_out->steps = self->steps;
    stats_out->torque_evals = 0; /* the closed form never evaluates a torque */
}

const emg_engine emg_engine_averaged = {
    .name = "averaged",
    .description = "the paper's first-order averaged solution in closed form (h sets only the output times)",
    .create = avg_create,
    .step = avg_step,
    .read = avg_read,
    .stats = avg_stats,
    .warning = NULL,
    .destroy = avg_destroy,
    .relative_cost = 0.9,
};
