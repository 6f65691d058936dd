/* Scene loader: JSON (libcjson) -> emg_scene, with errors that name the
 * file, the key path or the line/column, the value and what is allowed. */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <cjson/cJSON.h>

#include "emgyro/scene.h"
#include "emgyro/oracle.h"
#include "emgyro/rotation.h"
#include "scene_text.h"

/* The built-in default scene: byte for byte scenes/paper-fig3.json, embedded
 * at configure time (scenes/CMakeLists.txt writes paper_fig3_json.inc). */
static const char k_default_scene_json[] = {
#include "paper_fig3_json.inc"
    0x00};

/* Largest number of steps a scene's dt and t_end may ask for. */
#define SCENE_MAX_STEPS 2000000000.0

/* Loader context: where errors are reported. */
typedef struct loader {
    const char *source; /* file name or source_name, for messages */
    emg_error *err;
} loader;

static emg_status fail(const loader *ld, emg_status status, const char *path, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

/* "source: path: message" with err->field = path. */
static emg_status fail(const loader *ld, emg_status status, const char *path, const char *fmt, ...)
{
    char body[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(body, sizeof body, fmt, ap);
    va_end(ap);
    if (path && path[0]) return emg_fail(ld->err, status, path, "%.60s: %.63s: %s", ld->source, path, body);
    return emg_fail(ld->err, status, path, "%.60s: %s", ld->source, body);
}

static const char *json_type_name(const cJSON *item)
{
    if (cJSON_IsNumber(item)) return "a number";
    if (cJSON_IsString(item)) return "a string";
    if (cJSON_IsBool(item)) return "a boolean";
    if (cJSON_IsNull(item)) return "null";
    if (cJSON_IsArray(item)) return "an array";
    if (cJSON_IsObject(item)) return "an object";
    return "an invalid value";
}

/* A short rendering of a JSON value for messages. */
static void json_value_text(const cJSON *item, char *buf, size_t size)
{
    if (cJSON_IsNumber(item)) {
        snprintf(buf, size, "%.17g", item->valuedouble);
        return;
    }
    if (cJSON_IsString(item)) {
        snprintf(buf, size, "\"%.40s%s\"", item->valuestring, strlen(item->valuestring) > 40 ? "..." : "");
        return;
    }
    char *printed = cJSON_PrintUnformatted(item);
    if (printed) {
        snprintf(buf, size, "%.40s%s", printed, strlen(printed) > 40 ? "..." : "");
        cJSON_free(printed);
    } else {
        snprintf(buf, size, "%s", json_type_name(item));
    }
}

/* Check that every key of `obj` is in the NULL-terminated list `allowed`. */
static emg_status check_keys(const loader *ld, const cJSON *obj, const char *path, const char *const *allowed)
{
    for (const cJSON *child = obj->child; child; child = child->next) {
        int known = 0;
        for (const char *const *a = allowed; *a; ++a)
            if (child->string && strcmp(child->string, *a) == 0) known = 1;
        if (known) {
            /* duplicate keys: the second would silently win in some readers */
            for (const cJSON *prev = obj->child; prev != child; prev = prev->next)
                if (strcmp(prev->string, child->string) == 0) {
                    char kp[128];
                    snprintf(kp, sizeof kp, "%s%s%s", path, path[0] ? "." : "", child->string);
                    return fail(ld, EMG_ERR_PARSE, kp, "the key \"%s\" appears twice (each key at most once)",
                                child->string);
                }
            continue;
        }
        char list[256] = "";
        size_t used = 0;
        for (const char *const *a = allowed; *a; ++a) {
            int n = snprintf(list + used, sizeof list - used, "%s%s", a == allowed ? "" : ", ", *a);
            if (n < 0 || (size_t)n >= sizeof list - used) break;
            used += (size_t)n;
        }
        char kp[128];
        snprintf(kp, sizeof kp, "%s%s%.60s", path, path[0] ? "." : "", child->string ? child->string : "?");
        return fail(ld, EMG_ERR_PARSE, kp, "unknown key \"%.60s\" (allowed here: %s)",
                    child->string ? child->string : "?", list);
    }
    return EMG_OK;
}

static void key_path(char *out, size_t size, const char *path, const char *key)
{
    snprintf(out, size, "%s%s%s", path, path[0] ? "." : "", key);
}

/* Member `key` of `obj`, or NULL when absent; *present (if not NULL) says
 * which, and key_out (128 bytes) gets the member's dotted path when found. */
static const cJSON *find_member(const cJSON *obj, const char *path, const char *key, int *present, char key_out[128])
{
    const cJSON *item = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (present) *present = item != NULL;
    if (item) key_path(key_out, 128, path, key);
    return item;
}

/* Read an optional finite number `key` of `obj` into *out (left as is when absent). */
static emg_status get_number(const loader *ld, const cJSON *obj, const char *path, const char *key, double *out,
                             int *present)
{
    char kp[128];
    const cJSON *item = find_member(obj, path, key, present, kp);
    if (!item) return EMG_OK;
    if (!cJSON_IsNumber(item)) {
        char v[64];
        json_value_text(item, v, sizeof v);
        return fail(ld, EMG_ERR_PARSE, kp, "%s is %s, expected a number", v, json_type_name(item));
    }
    if (!isfinite(item->valuedouble))
        return fail(ld, EMG_ERR_INVALID, kp, "%g is not a finite number (allowed: a finite number)", item->valuedouble);
    *out = item->valuedouble;
    return EMG_OK;
}

/* Read an optional array of 3 finite numbers. */
static emg_status get_vec3(const loader *ld, const cJSON *obj, const char *path, const char *key, double out[3],
                           int *present)
{
    char kp[128];
    const cJSON *item = find_member(obj, path, key, present, kp);
    if (!item) return EMG_OK;
    char v[64];
    json_value_text(item, v, sizeof v);
    if (!cJSON_IsArray(item))
        return fail(ld, EMG_ERR_PARSE, kp, "%s is %s, expected an array of 3 numbers", v, json_type_name(item));
    if (cJSON_GetArraySize(item) != 3)
        return fail(ld, EMG_ERR_PARSE, kp, "%s has %d elements, expected an array of 3 numbers", v,
                    cJSON_GetArraySize(item));
    double tmp[3];
    int i = 0;
    for (const cJSON *e = item->child; e; e = e->next, ++i) {
        char ep[140];
        snprintf(ep, sizeof ep, "%s[%d]", kp, i);
        if (!cJSON_IsNumber(e)) {
            char ev[64];
            json_value_text(e, ev, sizeof ev);
            return fail(ld, EMG_ERR_PARSE, ep, "%s is %s, expected a number", ev, json_type_name(e));
        }
        if (!isfinite(e->valuedouble))
            return fail(ld, EMG_ERR_INVALID, ep, "%g is not a finite number", e->valuedouble);
        tmp[i] = e->valuedouble;
    }
    memcpy(out, tmp, sizeof tmp);
    return EMG_OK;
}

/* Read an optional string into a fresh malloc'd copy (*out untouched when absent). */
static emg_status get_string(const loader *ld, const cJSON *obj, const char *path, const char *key, char **out)
{
    char kp[128];
    const cJSON *item = find_member(obj, path, key, NULL, kp);
    if (!item) return EMG_OK;
    if (!cJSON_IsString(item)) {
        char v[64];
        json_value_text(item, v, sizeof v);
        return fail(ld, EMG_ERR_PARSE, kp, "%s is %s, expected a string", v, json_type_name(item));
    }
    size_t n = strlen(item->valuestring);
    char *copy = malloc(n + 1);
    if (!copy) return fail(ld, EMG_ERR_NOMEM, kp, "out of memory for a string of %zu bytes", n);
    memcpy(copy, item->valuestring, n + 1);
    *out = copy;
    return EMG_OK;
}

static emg_status get_object(const loader *ld, const cJSON *obj, const char *path, const char *key, const cJSON **out)
{
    const cJSON *item = cJSON_GetObjectItemCaseSensitive(obj, key);
    *out = NULL;
    if (!item) return EMG_OK;
    if (!cJSON_IsObject(item)) {
        char kp[128], v[64];
        key_path(kp, sizeof kp, path, key);
        json_value_text(item, v, sizeof v);
        return fail(ld, EMG_ERR_PARSE, kp, "%s is %s, expected an object", v, json_type_name(item));
    }
    *out = item;
    return EMG_OK;
}

/* The scene key path of a model def field reported by emg_model_init. */
static void model_field_path(char *out, size_t size, int gyro, const char *field)
{
    static const struct {
        const char *def;
        const char *scene;
        int per_gyro;
    } map[] = {
        {"A", "A", 1},
        {"C", "C", 1},
        {"mass", "mass", 1},
        {"com_offset", "com_offset", 1},
        {"charge", "charge", 1},
        {"charge_offset", "charge_offset", 1},
        {"I1", "damping.I1", 1},
        {"I3", "damping.I3", 1},
        {"tau3", "damping.tau3", 1},
        {"gravity", "gravity", 0},
        {"field_world", "magnetic_field", 0},
        {"newtonian_N", "newtonian.N", 0},
        {"newtonian_lambda", "newtonian.lambda", 0},
        {"newtonian_distance", "newtonian.distance", 0},
        {"newtonian_dir_world", "newtonian.direction", 0},
        {"newtonian", "newtonian", 0},
    };
    for (size_t i = 0; i < sizeof map / sizeof map[0]; ++i) {
        size_t n = strlen(map[i].def);
        if (strncmp(field, map[i].def, n) == 0 && (field[n] == '\0' || field[n] == '[')) {
            if (map[i].per_gyro) snprintf(out, size, "gyros[%d].%s%s", gyro, map[i].scene, field + n);
            else snprintf(out, size, "%s%s", map[i].scene, field + n);
            return;
        }
    }
    snprintf(out, size, "gyros[%d].%s", gyro, field);
}

static const char *const k_top_keys[] = {"name", "description", "gravity",      "magnetic_field", "newtonian",
                                         "dt",   "t_end",       "output_every", "gyros",          NULL};
static const char *const k_newtonian_keys[] = {"N", "lambda", "distance", "direction", NULL};
static const char *const k_gyro_keys[] = {"A",           "C",     "mass",   "com_offset", "charge", "charge_offset",
                                          "fixed_point", "euler", "w_body", "damping",    NULL};
static const char *const k_damping_keys[] = {"I1", "I3", "tau3", NULL};

/* Fill the world part of `def` (gravity, field, Newtonian centre) from the top level. */
static emg_status load_world(const loader *ld, const cJSON *root, emg_model_def *world)
{
    emg_status st;
    if ((st = get_number(ld, root, "", "gravity", &world->gravity, NULL))) return st;
    if (world->gravity < 0.0)
        return fail(ld, EMG_ERR_INVALID, "gravity", "%.17g m/s^2 is negative (allowed: >= 0; weight acts along -Z)",
                    world->gravity);
    if ((st = get_vec3(ld, root, "", "magnetic_field", world->field_world, NULL))) return st;
    const cJSON *newt;
    if ((st = get_object(ld, root, "", "newtonian", &newt))) return st;
    if (newt) {
        if ((st = check_keys(ld, newt, "newtonian", k_newtonian_keys))) return st;
        int has_n = 0, has_lambda = 0, has_distance = 0, has_dir = 0;
        if ((st = get_number(ld, newt, "newtonian", "N", &world->newtonian_N, &has_n))) return st;
        if ((st = get_number(ld, newt, "newtonian", "lambda", &world->newtonian_lambda, &has_lambda))) return st;
        if ((st = get_number(ld, newt, "newtonian", "distance", &world->newtonian_distance, &has_distance))) return st;
        if ((st = get_vec3(ld, newt, "newtonian", "direction", world->newtonian_dir_world, &has_dir))) return st;
        if (has_n && (has_lambda || has_distance))
            return fail(ld, EMG_ERR_PARSE, "newtonian",
                        "give either \"N\" or both \"lambda\" and \"distance\", not both forms");
        if (has_n) {
            world->newtonian = EMG_NEWTONIAN_N;
        } else if (has_lambda && has_distance) {
            world->newtonian = EMG_NEWTONIAN_LAMBDA;
            if (!(world->newtonian_distance > 0.0))
                return fail(ld, EMG_ERR_INVALID, "newtonian.distance", "%.17g m is not > 0 (allowed: > 0)",
                            world->newtonian_distance);
        } else if (has_lambda || has_distance) {
            return fail(ld, EMG_ERR_PARSE, has_lambda ? "newtonian.distance" : "newtonian.lambda",
                        "missing: \"lambda\" and \"distance\" must be given together (or give \"N\")");
        } else {
            return fail(ld, EMG_ERR_PARSE, "newtonian",
                        "empty: give \"N\" [s^-2] or both \"lambda\" [m^3 s^-2] and \"distance\" [m]");
        }
        if (has_dir && !(emg_vec3_norm(world->newtonian_dir_world) > 1e-300))
            return fail(ld, EMG_ERR_INVALID, "newtonian.direction",
                        "[0, 0, 0] has zero length (allowed: any non-zero vector, O towards the centre)");
    }
    return EMG_OK;
}

static emg_status load_gyro(const loader *ld, const cJSON *item, int index, const emg_model_def *world,
                            emg_scene_gyro *out)
{
    char path[32];
    snprintf(path, sizeof path, "gyros[%d]", index);
    if (!cJSON_IsObject(item)) {
        char v[64];
        json_value_text(item, v, sizeof v);
        return fail(ld, EMG_ERR_PARSE, path, "%s is %s, expected an object", v, json_type_name(item));
    }
    emg_status st;
    if ((st = check_keys(ld, item, path, k_gyro_keys))) return st;
    emg_model_def def = *world;
    def.com_offset = 0.0;
    def.charge = 0.0;
    def.charge_offset = 0.0;
    def.I1 = def.I3 = def.tau3 = 0.0;
    static const char *const required[] = {"A", "C", "mass", NULL};
    for (const char *const *r = required; *r; ++r)
        if (!cJSON_GetObjectItemCaseSensitive(item, *r)) {
            char kp[64];
            snprintf(kp, sizeof kp, "%s.%s", path, *r);
            return fail(ld, EMG_ERR_PARSE, kp, "missing (required: a number, %s)",
                        strcmp(*r, "mass") == 0 ? "kg, > 0" : "kg m^2, moment of inertia about the fixed point, > 0");
        }
    if ((st = get_number(ld, item, path, "A", &def.A, NULL))) return st;
    if ((st = get_number(ld, item, path, "C", &def.C, NULL))) return st;
    if ((st = get_number(ld, item, path, "mass", &def.mass, NULL))) return st;
    if ((st = get_number(ld, item, path, "com_offset", &def.com_offset, NULL))) return st;
    if ((st = get_number(ld, item, path, "charge", &def.charge, NULL))) return st;
    if ((st = get_number(ld, item, path, "charge_offset", &def.charge_offset, NULL))) return st;
    double fixed_point[3] = {0.0, 0.0, 0.0}, euler[3] = {0.0, 0.0, 0.0}, w_body[3] = {0.0, 0.0, 0.0};
    if ((st = get_vec3(ld, item, path, "fixed_point", fixed_point, NULL))) return st;
    if ((st = get_vec3(ld, item, path, "euler", euler, NULL))) return st;
    if ((st = get_vec3(ld, item, path, "w_body", w_body, NULL))) return st;
    const cJSON *damping;
    if ((st = get_object(ld, item, path, "damping", &damping))) return st;
    if (damping) {
        char dpath[48];
        snprintf(dpath, sizeof dpath, "%s.damping", path);
        if ((st = check_keys(ld, damping, dpath, k_damping_keys))) return st;
        if ((st = get_number(ld, damping, dpath, "I1", &def.I1, NULL))) return st;
        if ((st = get_number(ld, damping, dpath, "I3", &def.I3, NULL))) return st;
        if ((st = get_number(ld, damping, dpath, "tau3", &def.tau3, NULL))) return st;
    }
    emg_error merr;
    emg_error_clear(&merr);
    if (emg_model_init(&out->model, &def, &merr) != EMG_OK) {
        char kp[96];
        model_field_path(kp, sizeof kp, index, merr.field);
        return fail(ld, EMG_ERR_INVALID, kp, "%s", merr.message);
    }
    if (emg_state_from_euler(&out->state0, 0.0, euler, w_body, &merr) != EMG_OK) {
        char kp[128];
        snprintf(kp, sizeof kp, "%s.%s", path, merr.field);
        return fail(ld, EMG_ERR_INVALID, kp, "%s", merr.message);
    }
    /* finite numbers whose energy overflows (|w| ~ 1e160 and up) would print
     * as inf: refuse them here, naming the spin */
    emg_invariants inv0;
    emg_invariants_eval(&out->model, &out->state0, &inv0);
    if (!isfinite(inv0.energy) || !isfinite(inv0.p_psi) || !isfinite(emg_vec3_norm(w_body))) {
        char kp[64];
        snprintf(kp, sizeof kp, "%s.w_body", path);
        return fail(ld, EMG_ERR_INVALID, kp,
                    "[%.3g, %.3g, %.3g] rad/s gives an energy of %g J, beyond a double (allowed: a state whose "
                    "energy and momentum are finite)",
                    w_body[0], w_body[1], w_body[2], inv0.energy);
    }
    memcpy(out->euler0, euler, sizeof euler);
    memcpy(out->fixed_point, fixed_point, sizeof fixed_point);
    return EMG_OK;
}

/* Byte offset of the first control character in `s` (U+0000-U+001F, U+007F
 * or a C1 control U+0080-U+009F, which a terminal may act on), or -1. */
static long control_character_at(const char *s)
{
    const unsigned char *u = (const unsigned char *)s;
    for (long i = 0; u[i]; ++i)
        if (u[i] < 0x20 || u[i] == 0x7F || (u[i] == 0xC2 && u[i + 1] >= 0x80 && u[i + 1] <= 0x9F)) return i;
    return -1;
}

/* Replace every control byte of the NUL-terminated `s` (capacity `size`)
 * by \xNN, so a message never carries a scene's ESC or newline to a
 * terminal (truncated at a whole escape when it no longer fits). */
static void escape_control_bytes(char *s, size_t size)
{
    if (control_character_at(s) < 0) return;
    char copy[sizeof((emg_error *)0)->message];
    snprintf(copy, sizeof copy, "%s", s);
    size_t n = 0;
    for (const unsigned char *c = (const unsigned char *)copy; *c; ++c) {
        int control = *c < 0x20 || *c == 0x7F || (*c == 0xC2 && c[1] >= 0x80 && c[1] <= 0x9F);
        if (*c == 0xC2 && control) ++c; /* the C1 control's second byte names it */
        size_t need = control ? 4 : 1;
        if (n + need >= size) break;
        if (control) n += (size_t)snprintf(s + n, size - n, "\\x%02x", *c);
        else s[n++] = (char)*c;
    }
    s[n] = '\0';
}

static emg_status load_root(const loader *ld, const cJSON *root, emg_scene *scene)
{
    emg_status st;
    if (!cJSON_IsObject(root))
        return fail(ld, EMG_ERR_PARSE, "", "the top level is %s, expected an object {...}", json_type_name(root));
    if ((st = check_keys(ld, root, "", k_top_keys))) return st;

    char *name = NULL;
    if ((st = get_string(ld, root, "", "name", &name))) return st;
    if (name) {
        if (name[0] == '\0' || strlen(name) >= sizeof scene->name) {
            size_t n = strlen(name);
            free(name);
            return fail(ld, EMG_ERR_INVALID, "name", "a name of %zu characters (allowed: 1 to %zu)", n,
                        sizeof scene->name - 1);
        }
        long control = control_character_at(name);
        if (control >= 0) {
            unsigned char byte = (unsigned char)name[control];
            if (byte == 0xC2) byte = (unsigned char)name[control + 1];
            free(name);
            return fail(ld, EMG_ERR_INVALID, "name",
                        "the control character U+%04X at byte %ld (allowed: a one-line name without control "
                        "characters; it is printed on terminals and in plot titles)",
                        byte, control + 1);
        }
        snprintf(scene->name, sizeof scene->name, "%s", name);
        free(name);
    } else {
        /* default: the source's base name without ".json" */
        const char *base = strrchr(ld->source, '/');
        base = base ? base + 1 : ld->source;
        snprintf(scene->name, sizeof scene->name, "%s", base);
        char *dot = strstr(scene->name, ".json");
        if (dot && dot[5] == '\0') *dot = '\0';
    }
    if ((st = get_string(ld, root, "", "description", &scene->description))) return st;
    if (!scene->description) {
        scene->description = calloc(1, 1);
        if (!scene->description) return fail(ld, EMG_ERR_NOMEM, "description", "out of memory");
    }

    scene->dt = 1e-3;
    scene->t_end = 10.0;
    double every = 10.0;
    if ((st = get_number(ld, root, "", "dt", &scene->dt, NULL))) return st;
    if (!(scene->dt > 0.0))
        return fail(ld, EMG_ERR_INVALID, "dt", "%.17g s is not > 0 (allowed: a step > 0)", scene->dt);
    if ((st = get_number(ld, root, "", "t_end", &scene->t_end, NULL))) return st;
    if (!(scene->t_end > 0.0))
        return fail(ld, EMG_ERR_INVALID, "t_end", "%.17g s is not > 0 (allowed: a duration > 0)", scene->t_end);
    if (scene->t_end / scene->dt > SCENE_MAX_STEPS)
        return fail(ld, EMG_ERR_INVALID, "t_end",
                    "t_end / dt = %.17g / %.17g = %.3g steps (allowed: at most %.0f steps)", scene->t_end, scene->dt,
                    scene->t_end / scene->dt, SCENE_MAX_STEPS);
    if ((st = get_number(ld, root, "", "output_every", &every, NULL))) return st;
    if (!(every >= 1.0 && every <= (double)INT_MAX && floor(every) == every))
        return fail(ld, EMG_ERR_INVALID, "output_every",
                    "%.17g is not a whole number >= 1 (allowed: steps between output rows, 1 to %d)", every, INT_MAX);
    scene->output_every = (int)every;

    emg_model_def world = emg_model_def_default();
    if ((st = load_world(ld, root, &world))) return st;

    const cJSON *gyros = cJSON_GetObjectItemCaseSensitive(root, "gyros");
    if (!gyros)
        return fail(ld, EMG_ERR_PARSE, "gyros", "missing (required: an array of 1 to %d gyro objects)",
                    EMG_SCENE_MAX_GYROS);
    if (!cJSON_IsArray(gyros)) {
        char v[64];
        json_value_text(gyros, v, sizeof v);
        return fail(ld, EMG_ERR_PARSE, "gyros", "%s is %s, expected an array of gyro objects", v,
                    json_type_name(gyros));
    }
    int count = cJSON_GetArraySize(gyros);
    if (count < 1 || count > EMG_SCENE_MAX_GYROS)
        return fail(ld, EMG_ERR_INVALID, "gyros", "%d gyros (allowed: 1 to %d)", count, EMG_SCENE_MAX_GYROS);
    scene->gyros = calloc((size_t)count, sizeof *scene->gyros);
    if (!scene->gyros) return fail(ld, EMG_ERR_NOMEM, "gyros", "out of memory for %d gyros", count);
    scene->gyro_count = count;
    int i = 0;
    for (const cJSON *g = gyros->child; g; g = g->next, ++i)
        if ((st = load_gyro(ld, g, i, &world, &scene->gyros[i]))) return st;
    return EMG_OK;
}

emg_status emg_scene_load_string(const char *json, size_t len, const char *source_name, emg_scene *scene_out,
                                 emg_error *err)
{
    memset(scene_out, 0, sizeof *scene_out);
    emg_error_clear(err);
    loader ld = {source_name ? source_name : "<scene>", err};
    if (!json) return fail(&ld, EMG_ERR_INVALID, "", "no JSON text (NULL)");
    if (len > EMG_SCENE_MAX_FILE_BYTES)
        return fail(&ld, EMG_ERR_IO, "", "%zu bytes is too large (allowed: at most %u bytes)", len,
                    EMG_SCENE_MAX_FILE_BYTES);
    const char *end = NULL;
    cJSON *root = cJSON_ParseWithLengthOpts(json, len, &end, 0);
    if (!root) {
        size_t pos = end && end >= json && end <= json + len ? (size_t)(end - json) : 0;
        int line, column;
        emg_scene_text_line_column(json, pos, &line, &column);
        char near[24] = "";
        size_t k = 0;
        for (size_t i = pos; i < len && k + 1 < sizeof near && json[i] != '\n'; ++i)
            near[k++] = (json[i] >= 32 && json[i] < 127) ? json[i] : '?';
        near[k] = '\0';
        /* cJSON reports running out of input at the last byte (len - 1) */
        if (pos >= len || emg_scene_text_blank(json, len))
            return emg_fail(err, EMG_ERR_PARSE, "", "%.200s:%d:%d: malformed JSON: unexpected end of input", ld.source,
                            line, column);
        if (emg_scene_text_depth_at(json, pos) >= CJSON_NESTING_LIMIT)
            return emg_fail(err, EMG_ERR_PARSE, "",
                            "%.200s:%d:%d: malformed JSON: nested more than %d levels deep (the reader's limit)",
                            ld.source, line, column, CJSON_NESTING_LIMIT);
        return emg_fail(err, EMG_ERR_PARSE, "", "%.200s:%d:%d: malformed JSON: syntax error at \"%s\"%s", ld.source,
                        line, column, near, pos + 1 >= len ? " (the end of the input: is it cut short?)" : "");
    }
    /* trailing garbage after the document */
    size_t pos = (size_t)(end - json);
    while (pos < len &&
           (json[pos] == ' ' || json[pos] == '\t' || json[pos] == '\n' || json[pos] == '\r' || json[pos] == '\0'))
        ++pos;
    if (pos < len) {
        int line, column;
        emg_scene_text_line_column(json, pos, &line, &column);
        cJSON_Delete(root);
        return emg_fail(err, EMG_ERR_PARSE, "",
                        "%.200s:%d:%d: malformed JSON: text after the end of the top-level object", ld.source, line,
                        column);
    }
    /* what the reader accepted but would misrepresent: bytes that are not
     * UTF-8, numbers outside the doubles' range */
    emg_status st = emg_scene_text_check(json, len, ld.source, err);
    if (st == EMG_OK) st = load_root(&ld, root, scene_out);
    cJSON_Delete(root);
    if (st != EMG_OK) {
        emg_scene_free(scene_out);
        if (err) {
            escape_control_bytes(err->message, sizeof err->message);
            escape_control_bytes(err->field, sizeof err->field);
        }
    }
    return st;
}

emg_status emg_scene_load_file(const char *path, emg_scene *scene_out, emg_error *err)
{
    memset(scene_out, 0, sizeof *scene_out);
    emg_error_clear(err);
    if (!path) return emg_fail(err, EMG_ERR_INVALID, "path", "no scene file name (NULL)");
    struct stat sb;
    if (stat(path, &sb) != 0)
        return emg_fail(err, EMG_ERR_IO, "path", "%.300s: cannot open the scene file: %s", path, strerror(errno));
    if (S_ISDIR(sb.st_mode))
        return emg_fail(err, EMG_ERR_IO, "path", "%.300s: is a directory, expected a scene file (JSON)", path);
    /* A FIFO with no writer would block fopen forever, a device may never end: only regular files. */
    if (!S_ISREG(sb.st_mode))
        return emg_fail(err, EMG_ERR_IO, "path",
                        "%.300s: is not a regular file (a pipe, device or socket), expected a scene file (JSON)", path);
    if ((unsigned long long)sb.st_size > (unsigned long long)EMG_SCENE_MAX_FILE_BYTES)
        return emg_fail(err, EMG_ERR_IO, "path",
                        "%.300s: %lld bytes is larger than %u bytes (the limit for a scene file)", path,
                        (long long)sb.st_size, EMG_SCENE_MAX_FILE_BYTES);
    FILE *f = fopen(path, "rb");
    if (!f) return emg_fail(err, EMG_ERR_IO, "path", "%.300s: cannot open the scene file: %s", path, strerror(errno));
    size_t cap = 65536, len = 0;
    char *buf = malloc(cap);
    if (!buf) {
        fclose(f);
        return emg_fail(err, EMG_ERR_NOMEM, "path", "%.300s: out of memory reading the scene", path);
    }
    for (;;) {
        if (len == cap) {
            if (cap > EMG_SCENE_MAX_FILE_BYTES) break;
            char *grown = realloc(buf, cap * 2);
            if (!grown) {
                free(buf);
                fclose(f);
                return emg_fail(err, EMG_ERR_NOMEM, "path", "%.300s: out of memory reading the scene", path);
            }
            buf = grown;
            cap *= 2;
        }
        size_t n = fread(buf + len, 1, cap - len, f);
        len += n;
        if (n == 0) break;
    }
    int read_error = ferror(f);
    fclose(f);
    if (read_error) {
        free(buf);
        return emg_fail(err, EMG_ERR_IO, "path", "%.300s: read error", path);
    }
    if (len > EMG_SCENE_MAX_FILE_BYTES) {
        free(buf);
        return emg_fail(err, EMG_ERR_IO, "path", "%.300s: larger than %u bytes (the limit for a scene file)", path,
                        EMG_SCENE_MAX_FILE_BYTES);
    }
    emg_status st = emg_scene_load_string(buf, len, path, scene_out, err);
    free(buf);
    return st;
}

emg_status emg_scene_load_default(emg_scene *scene_out, emg_error *err)
{
    return emg_scene_load_string(k_default_scene_json, sizeof k_default_scene_json - 1, "paper-fig3.json (built in)",
                                 scene_out, err);
}

void emg_scene_free(emg_scene *scene)
{
    if (!scene) return;
    free(scene->description);
    free(scene->gyros);
    memset(scene, 0, sizeof *scene);
}
