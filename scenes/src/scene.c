/* Scene loader: placeholder until issue 3 lands. */
#include <stdlib.h>
#include <string.h>
#include "emgyro/scene.h"

emg_status emg_scene_load_file(const char *path, emg_scene *scene_out, emg_error *err)
{
    memset(scene_out, 0, sizeof *scene_out);
    return emg_fail(err, EMG_ERR_UNSUPPORTED, NULL, "%s: the scene loader is not built yet", path);
}
emg_status emg_scene_load_string(const char *json, size_t len, const char *source_name, emg_scene *scene_out,
                                 emg_error *err)
{
    (void)json; (void)len;
    memset(scene_out, 0, sizeof *scene_out);
    return emg_fail(err, EMG_ERR_UNSUPPORTED, NULL, "%s: the scene loader is not built yet", source_name);
}
emg_status emg_scene_default(emg_scene *scene_out, emg_error *err)
{
    memset(scene_out, 0, sizeof *scene_out);
    return emg_fail(err, EMG_ERR_UNSUPPORTED, NULL, "the default scene is not built yet");
}
void emg_scene_free(emg_scene *scene)
{
    if (!scene) return;
    free(scene->description);
    free(scene->gyros);
    memset(scene, 0, sizeof *scene);
}
