/* Engine "averaged": placeholder until the averaged predictor lands (issue 4). */
#include <stddef.h>
#include "emgyro/engine.h"

static emg_status avg_create(const emg_scene *scene, void **instance_out, emg_error *err)
{
    (void)scene;
    *instance_out = NULL;
    return emg_fail(err, EMG_ERR_UNSUPPORTED, NULL, "averaged: the averaged predictor is not built yet");
}
static emg_status avg_step(void *instance, double h, emg_error *err) { (void)instance; (void)h; (void)err; return EMG_ERR_UNSUPPORTED; }
static emg_status avg_read(void *instance, int gyro, emg_state *state_out, emg_error *err)
{ (void)instance; (void)gyro; (void)state_out; (void)err; return EMG_ERR_UNSUPPORTED; }
static void avg_destroy(void *instance) { (void)instance; }

const emg_engine emg_engine_averaged = {
    .name = "averaged",
    .description = "the paper's first-order averaged solution in closed form (not built yet)",
    .create = avg_create, .step = avg_step, .read = avg_read, .stats = NULL, .warning = NULL,
    .destroy = avg_destroy,
};
