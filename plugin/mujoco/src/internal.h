/* Helpers shared by the MuJoCo adapter's sources (not installed). */
#ifndef EMGYRO_MUJOCO_INTERNAL_H
#define EMGYRO_MUJOCO_INTERNAL_H

#include "emgyro/model.h"

/* Re-validate a model's definition (emg_model_validate); on failure the
 * field becomes "<prefix><field>" and the message starts with `fn`. */
emg_status emg_mujoco_validate_model(const emg_model *model, const char *fn, const char *prefix, emg_error *err);

#endif
