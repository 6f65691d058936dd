/* emgyro/scene.h: scenes (the JSON files in scenes/) loaded into memory.
 *
 * A scene is data, the same in every engine: world settings and a list of
 * gyros, each already validated into an emg_model and an initial state.
 * SI units, angles in radians, world Z up.
 */
#ifndef EMGYRO_SCENE_H
#define EMGYRO_SCENE_H

#include "emgyro/export.h"

#include <stddef.h>
#include "emgyro/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Largest number of gyros a scene may hold (a clear limit, not an OOM). */
#define EMG_SCENE_MAX_GYROS 100000
/* Largest scene file accepted, bytes. */
#define EMG_SCENE_MAX_FILE_BYTES (16u * 1024u * 1024u)

/* One gyro of a scene. */
typedef struct emg_scene_gyro {
    emg_model model;       /* validated model (world settings of the scene applied) */
    emg_state state0;      /* initial state about the fixed point, t = 0 */
    double euler0[3];      /* rad: (psi, theta, phi) as given in the file */
    double fixed_point[3]; /* m: world position of the fixed point O */
} emg_scene_gyro;

/* A loaded scene. Owns `gyros` and `description`; free with emg_scene_free. */
typedef struct emg_scene {
    char name[128];        /* scene name ("paper-fig3") */
    char *description;     /* free text, owned; never NULL after a successful load */
    double dt;             /* s: default step */
    double t_end;          /* s: default duration */
    int output_every;      /* steps between output rows, >= 1 */
    int gyro_count;        /* >= 1 */
    emg_scene_gyro *gyros; /* gyro_count entries, owned */
} emg_scene;

/* Load a scene from a JSON file. On failure `err` names the file and the key
 * path (e.g. "gyros[0].C") or line/column, the value and what is allowed;
 * `scene_out` is left empty (safe to emg_scene_free). Returns EMG_OK,
 * EMG_ERR_IO (unreadable, a directory, too large), EMG_ERR_PARSE (syntax,
 * unknown key, wrong type, bytes that are not UTF-8) or EMG_ERR_INVALID
 * (out-of-range value, or a number literal outside the doubles' normal
 * range, e.g. 1e-400, which would read as 0). On EMG_OK `err` is cleared
 * (field NULL, message ""). */
EMG_API emg_status emg_scene_load_file(const char *path, emg_scene *scene_out, emg_error *err);

/* Load a scene from JSON text of `len` bytes; `source_name` is used in
 * error messages in place of a file name. Returns as emg_scene_load_file. */
EMG_API emg_status emg_scene_load_string(const char *json, size_t len, const char *source_name, emg_scene *scene_out,
                                         emg_error *err);

/* Load the built-in default scene (the paper's Figure 3 set-up,
 * scenes/paper-fig3.json embedded at build time) into *scene_out, which
 * then owns allocated memory: free it with emg_scene_free. Returns EMG_OK
 * (err cleared) or, should the embedded text ever fail to load, the
 * loader's error as emg_scene_load_string. */
EMG_API emg_status emg_scene_load_default(emg_scene *scene_out, emg_error *err);

/* Free what a scene owns and zero it. Accepts a zeroed or freed scene. */
EMG_API void emg_scene_free(emg_scene *scene);

#ifdef __cplusplus
}
#endif
#endif
