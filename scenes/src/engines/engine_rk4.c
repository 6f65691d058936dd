/* Engine "rk4": the core's fixed-step RK4, one state per gyro. */
#include <stdio.h>
#include <stdlib.h>
#include "emgyro/engine.h"
#include "emgyro/rk4.h"

typedef struct rk4_instance {
    int gyro_count;
    emg_model *model_store;
    emg_state *states;
    emg_engine_stats stats;
    double t;       /* s: time of every state, summed with Kahan compensation */
    double t_carry; /* s: the compensation term of that sum */
} rk4_instance;

static void rk4_destroy(void *instance)
{
    rk4_instance *self = instance;
    if (!self) return;
    free(self->model_store);
    free(self->states);
    free(self);
}

static emg_status rk4_create(const emg_scene *scene, void **instance_out, emg_error *err)
{
    *instance_out = NULL;
    if (!scene || scene->gyro_count < 1)
        return emg_fail(err, EMG_ERR_INVALID, "gyros", "rk4: the scene has no gyros (need at least 1)");
    rk4_instance *self = calloc(1, sizeof *self);
    if (!self) return emg_fail(err, EMG_ERR_NOMEM, NULL, "rk4: out of memory");
    self->gyro_count = scene->gyro_count;
    self->model_store = calloc((size_t)scene->gyro_count, sizeof *self->model_store);
    self->states = calloc((size_t)scene->gyro_count, sizeof *self->states);
    if (!self->model_store || !self->states) {
        rk4_destroy(self);
        return emg_fail(err, EMG_ERR_NOMEM, NULL, "rk4: out of memory for %d gyros", scene->gyro_count);
    }
    for (int i = 0; i < scene->gyro_count; ++i) {
        self->model_store[i] = scene->gyros[i].model;
        self->states[i] = scene->gyros[i].state0;
    }
    self->t = scene->gyros[0].state0.t;
    *instance_out = self;
    return EMG_OK;
}

static emg_status rk4_step(void *instance, double h, emg_error *err)
{
    rk4_instance *self = instance;
    for (int i = 0; i < self->gyro_count; ++i) {
        emg_status st = emg_rk4_step(&self->model_store[i], &self->states[i], h, err);
        if (st != EMG_OK) {
            if (err) {
                char msg[sizeof err->message];
                snprintf(msg, sizeof msg, "gyro %d: %.480s", i, err->message);
                snprintf(err->message, sizeof err->message, "%s", msg);
            }
            return st;
        }
    }
    /* compensated time: 3e5 steps of 1e-3 s land on 300 s to the last bit, not ~1e-11 off */
    double y = h - self->t_carry, t_next = self->t + y;
    self->t_carry = (t_next - self->t) - y;
    self->t = t_next;
    for (int i = 0; i < self->gyro_count; ++i) self->states[i].t = self->t;
    self->stats.steps += 1;
    self->stats.torque_evals += 4L * self->gyro_count;
    return EMG_OK;
}

static emg_status rk4_read(void *instance, int gyro, emg_state *state_out, emg_error *err)
{
    rk4_instance *self = instance;
    if (gyro < 0 || gyro >= self->gyro_count)
        return emg_fail(err, EMG_ERR_INVALID, "gyro", "rk4: gyro index %d is out of range [0, %d)", gyro,
                        self->gyro_count);
    *state_out = self->states[gyro];
    return EMG_OK;
}

static void rk4_stats(void *instance, emg_engine_stats *stats_out) { *stats_out = ((rk4_instance *)instance)->stats; }

const emg_engine emg_engine_rk4 = {
    .name = "rk4",
    .description = "emgyro's fixed-step fourth-order Runge-Kutta (quaternion form)",
    .create = rk4_create,
    .step = rk4_step,
    .read = rk4_read,
    .stats = rk4_stats,
    .warning = NULL,
    .destroy = rk4_destroy,
    .relative_cost = 1.0,
};
