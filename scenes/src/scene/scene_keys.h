/* scene_keys.h: the scene's keys and the reader of a parsed scene document
 * (internal to the scene loader). */
#ifndef EMGYRO_SCENE_KEYS_H
#define EMGYRO_SCENE_KEYS_H

#include <cjson/cJSON.h>

#include "emgyro/scene.h"

/* Read the parsed document `root` into *scene (zeroed by the caller): every
 * key checked against its table (unknown, twice, required, type, range),
 * the gyros validated through emg_model_init. `source` names the document in
 * messages ("source: path: message", err->field the key path). Returns EMG_OK,
 * EMG_ERR_PARSE (wrong type, unknown or missing key), EMG_ERR_INVALID (out of
 * range) or EMG_ERR_NOMEM; on an error *scene may hold allocations the
 * caller frees with emg_scene_free. */
emg_status emg_scene_keys_load(const cJSON *root, const char *source, emg_scene *scene, emg_error *err);

#endif
