/* The scene's keys, one row each (its JSON key, where its value goes, its
 * check), and the reader that takes a parsed document through them (see
 * scene_keys.h). A new key is one row here. */
#include "scene_keys.h"

#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "emgyro/oracle.h"
#include "emgyro/rotation.h"
#include "scene_text.h"

/* Largest number of steps a scene's dt and t_end may ask for. */
#define SCENE_MAX_STEPS 2000000000.0

/* Loader context: where errors are reported. */
typedef struct loader {
    const char *source; /* file name or source_name, for messages */
    emg_error *err;
} loader;

/* What a key's value is read as. */
typedef enum key_kind {
    KEY_NUMBER, /* a finite number (double) */
    KEY_VEC3,   /* an array of 3 finite numbers (double[3]) */
    KEY_STRING, /* a string, copied (char *, malloc'd) */
    KEY_OBJECT, /* an object of the row's `members` */
    KEY_OWN,    /* read by the row's check alone (it gets the raw member) */
} key_kind;

/* One key of a scene object. */
typedef struct scene_key scene_key;
struct scene_key {
    const char *key;         /* the JSON key in its object; NULL ends a table */
    key_kind kind;           /* how its value is read */
    size_t offset;           /* where the value goes in the object's fields struct */
    const char *model_field; /* emg_model_init's name for this value (its errors map back here), or NULL */
    const char *required;    /* NULL: optional; else what "missing (required: a number, ...)" says */
    int pass;                /* top level: read in pass 0 (run settings), 1 (world), 2 (gyros) */
    /* after the read, present or not: `item` the member (NULL when absent), `path` its dotted path */
    emg_status (*check)(const loader *ld, const char *path, const cJSON *item, void *fields);
    const scene_key *members; /* KEY_OBJECT: its keys */
};

/* Where the top level's values go. */
typedef struct root_fields {
    emg_scene *scene;
    char *name;              /* "name" as read (freed by its check), NULL when absent */
    char *description;       /* "description" as read (moved to the scene by its check) */
    double dt, t_end, every; /* s, s, steps */
    emg_model_def world;     /* gravity, magnetic field, Newtonian centre */
} root_fields;

/* Where a gyro's values go. */
typedef struct gyro_fields {
    emg_model_def def;                          /* the world's settings, then the gyro's */
    double fixed_point[3], euler[3], w_body[3]; /* m, rad, rad/s */
} gyro_fields;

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

/* "VALUE is TYPE, expected WHAT" at `path` (EMG_ERR_PARSE). */
static emg_status fail_type(const loader *ld, const char *path, const cJSON *item, const char *expected)
{
    char v[64];
    json_value_text(item, v, sizeof v);
    return fail(ld, EMG_ERR_PARSE, path, "%s is %s, expected %s", v, json_type_name(item), expected);
}

static void key_path(char *out, size_t size, const char *path, const char *key)
{
    snprintf(out, size, "%s%s%s", path, path[0] ? "." : "", key);
}

/* Check that every key of `obj` is a row of `rows`, and at most once. */
static emg_status check_keys(const loader *ld, const cJSON *obj, const char *path, const scene_key *rows)
{
    for (const cJSON *child = obj->child; child; child = child->next) {
        int known = 0;
        for (const scene_key *r = rows; r->key; ++r)
            if (child->string && strcmp(child->string, r->key) == 0) known = 1;
        if (known) {
            /* duplicate keys: the second would silently win in some readers */
            for (const cJSON *prev = obj->child; prev != child; prev = prev->next)
                if (strcmp(prev->string, child->string) == 0) {
                    char kp[128];
                    key_path(kp, sizeof kp, path, child->string);
                    return fail(ld, EMG_ERR_PARSE, kp, "the key \"%s\" appears twice (each key at most once)",
                                child->string);
                }
            continue;
        }
        char list[256] = "";
        size_t used = 0;
        for (const scene_key *r = rows; r->key; ++r) {
            int n = snprintf(list + used, sizeof list - used, "%s%s", r == rows ? "" : ", ", r->key);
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

/* A finite number into *out; `allowed` follows the message for a non-finite one. */
static emg_status read_finite(const loader *ld, const cJSON *item, const char *path, const char *allowed, double *out)
{
    if (!cJSON_IsNumber(item)) return fail_type(ld, path, item, "a number");
    if (!isfinite(item->valuedouble))
        return fail(ld, EMG_ERR_INVALID, path, "%g is not a finite number%s", item->valuedouble, allowed);
    *out = item->valuedouble;
    return EMG_OK;
}

/* An array of 3 finite numbers into out (left as is on an error). */
static emg_status read_vec3(const loader *ld, const cJSON *item, const char *path, double out[3])
{
    if (!cJSON_IsArray(item)) return fail_type(ld, path, item, "an array of 3 numbers");
    if (cJSON_GetArraySize(item) != 3) {
        char v[64];
        json_value_text(item, v, sizeof v);
        return fail(ld, EMG_ERR_PARSE, path, "%s has %d elements, expected an array of 3 numbers", v,
                    cJSON_GetArraySize(item));
    }
    double tmp[3];
    int i = 0;
    for (const cJSON *e = item->child; e; e = e->next, ++i) {
        char ep[140];
        snprintf(ep, sizeof ep, "%s[%d]", path, i);
        emg_status st = read_finite(ld, e, ep, "", &tmp[i]);
        if (st) return st;
    }
    memcpy(out, tmp, sizeof tmp);
    return EMG_OK;
}

/* A string into a fresh malloc'd copy *out. */
static emg_status read_string(const loader *ld, const cJSON *item, const char *path, char **out)
{
    if (!cJSON_IsString(item)) return fail_type(ld, path, item, "a string");
    size_t n = strlen(item->valuestring);
    char *copy = malloc(n + 1);
    if (!copy) return fail(ld, EMG_ERR_NOMEM, path, "out of memory for a string of %zu bytes", n);
    memcpy(copy, item->valuestring, n + 1);
    *out = copy;
    return EMG_OK;
}

static emg_status read_object(const loader *ld, const cJSON *obj, const char *path, const scene_key *rows, int pass,
                              void *fields);

/* Read the row `r` of `obj` (at `path`) into `fields`, then run its check. */
static emg_status read_row(const loader *ld, const cJSON *obj, const char *path, const scene_key *r, void *fields)
{
    char kp[128];
    key_path(kp, sizeof kp, path, r->key);
    const cJSON *item = cJSON_GetObjectItemCaseSensitive(obj, r->key);
    void *value = (char *)fields + r->offset;
    emg_status st = EMG_OK;
    if (item) {
        switch (r->kind) {
        case KEY_NUMBER: st = read_finite(ld, item, kp, " (allowed: a finite number)", value); break;
        case KEY_VEC3: st = read_vec3(ld, item, kp, value); break;
        case KEY_STRING: st = read_string(ld, item, kp, value); break;
        case KEY_OBJECT:
            if (!cJSON_IsObject(item)) return fail_type(ld, kp, item, "an object");
            st = read_object(ld, item, kp, r->members, 0, fields);
            break;
        case KEY_OWN: break;
        }
    }
    if (st == EMG_OK && r->check) st = r->check(ld, kp, item, fields);
    return st;
}

/* The keys of `obj` checked against `rows` (unknown, twice, required
 * missing), then its rows of pass `pass` read in the table's order. */
static emg_status read_object(const loader *ld, const cJSON *obj, const char *path, const scene_key *rows, int pass,
                              void *fields)
{
    emg_status st;
    if (pass == 0) {
        if ((st = check_keys(ld, obj, path, rows))) return st;
        for (const scene_key *r = rows; r->key; ++r)
            if (r->required && !cJSON_GetObjectItemCaseSensitive(obj, r->key)) {
                char kp[128];
                key_path(kp, sizeof kp, path, r->key);
                return fail(ld, EMG_ERR_PARSE, kp, "missing (required: a number, %s)", r->required);
            }
    }
    for (const scene_key *r = rows; r->key; ++r)
        if (r->pass == pass && (st = read_row(ld, obj, path, r, fields))) return st;
    return EMG_OK;
}

/* ---- the checks of the top level's keys ---- */

static emg_status check_name(const loader *ld, const char *path, const cJSON *item, void *fields)
{
    (void)item;
    root_fields *rf = fields;
    emg_scene *scene = rf->scene;
    char *name = rf->name;
    rf->name = NULL;
    if (!name) {
        /* default: the source's base name without ".json" */
        const char *base = strrchr(ld->source, '/');
        base = base ? base + 1 : ld->source;
        snprintf(scene->name, sizeof scene->name, "%s", base);
        char *dot = strstr(scene->name, ".json");
        if (dot && dot[5] == '\0') *dot = '\0';
        return EMG_OK;
    }
    if (name[0] == '\0' || strlen(name) >= sizeof scene->name) {
        size_t n = strlen(name);
        free(name);
        return fail(ld, EMG_ERR_INVALID, path, "a name of %zu characters (allowed: 1 to %zu)", n,
                    sizeof scene->name - 1);
    }
    long control = emg_scene_text_control_at(name);
    if (control >= 0) {
        unsigned char byte = (unsigned char)name[control];
        if (byte == 0xC2) byte = (unsigned char)name[control + 1];
        free(name);
        return fail(ld, EMG_ERR_INVALID, path,
                    "the control character U+%04X at byte %ld (allowed: a one-line name without control "
                    "characters; it is printed on terminals and in plot titles)",
                    byte, control + 1);
    }
    snprintf(scene->name, sizeof scene->name, "%s", name);
    free(name);
    return EMG_OK;
}

static emg_status check_description(const loader *ld, const char *path, const cJSON *item, void *fields)
{
    (void)item;
    root_fields *rf = fields;
    rf->scene->description = rf->description ? rf->description : calloc(1, 1);
    rf->description = NULL;
    if (!rf->scene->description) return fail(ld, EMG_ERR_NOMEM, path, "out of memory");
    return EMG_OK;
}

static emg_status check_dt(const loader *ld, const char *path, const cJSON *item, void *fields)
{
    (void)item;
    root_fields *rf = fields;
    if (!(rf->dt > 0.0)) return fail(ld, EMG_ERR_INVALID, path, "%.17g s is not > 0 (allowed: a step > 0)", rf->dt);
    rf->scene->dt = rf->dt;
    return EMG_OK;
}

static emg_status check_t_end(const loader *ld, const char *path, const cJSON *item, void *fields)
{
    (void)item;
    root_fields *rf = fields;
    if (!(rf->t_end > 0.0))
        return fail(ld, EMG_ERR_INVALID, path, "%.17g s is not > 0 (allowed: a duration > 0)", rf->t_end);
    if (rf->t_end / rf->dt > SCENE_MAX_STEPS)
        return fail(ld, EMG_ERR_INVALID, path, "t_end / dt = %.17g / %.17g = %.3g steps (allowed: at most %.0f steps)",
                    rf->t_end, rf->dt, rf->t_end / rf->dt, SCENE_MAX_STEPS);
    rf->scene->t_end = rf->t_end;
    return EMG_OK;
}

static emg_status check_output_every(const loader *ld, const char *path, const cJSON *item, void *fields)
{
    (void)item;
    root_fields *rf = fields;
    double every = rf->every;
    if (!(every >= 1.0 && every <= (double)INT_MAX && floor(every) == every))
        return fail(ld, EMG_ERR_INVALID, path,
                    "%.17g is not a whole number >= 1 (allowed: steps between output rows, 1 to %d)", every, INT_MAX);
    rf->scene->output_every = (int)every;
    return EMG_OK;
}

static emg_status check_gravity(const loader *ld, const char *path, const cJSON *item, void *fields)
{
    (void)item;
    const root_fields *rf = fields;
    if (rf->world.gravity < 0.0)
        return fail(ld, EMG_ERR_INVALID, path, "%.17g m/s^2 is negative (allowed: >= 0; weight acts along -Z)",
                    rf->world.gravity);
    return EMG_OK;
}

static int has_member(const cJSON *obj, const char *key) { return cJSON_GetObjectItemCaseSensitive(obj, key) != NULL; }

/* "newtonian": "N" alone, or "lambda" with "distance"; "direction" non-zero. */
static emg_status check_newtonian(const loader *ld, const char *path, const cJSON *item, void *fields)
{
    if (!item) return EMG_OK;
    emg_model_def *world = &((root_fields *)fields)->world;
    int has_n = has_member(item, "N"), has_lambda = has_member(item, "lambda");
    int has_distance = has_member(item, "distance"), has_dir = has_member(item, "direction");
    if (has_n && (has_lambda || has_distance))
        return fail(ld, EMG_ERR_PARSE, path, "give either \"N\" or both \"lambda\" and \"distance\", not both forms");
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
        return fail(ld, EMG_ERR_PARSE, path,
                    "empty: give \"N\" [s^-2] or both \"lambda\" [m^3 s^-2] and \"distance\" [m]");
    }
    if (has_dir && !(emg_vec3_norm(world->newtonian_dir_world) > 1e-300))
        return fail(ld, EMG_ERR_INVALID, "newtonian.direction",
                    "[0, 0, 0] has zero length (allowed: any non-zero vector, O towards the centre)");
    return EMG_OK;
}

static emg_status check_gyros(const loader *ld, const char *path, const cJSON *item, void *fields);

/* ---- the tables ---- */

#define ROOT_AT(member) offsetof(root_fields, member)
#define GYRO_AT(member) offsetof(gyro_fields, member)
#define INERTIA_REQUIRED "kg m^2, moment of inertia about the fixed point, > 0"

static const scene_key k_newtonian_keys[] = {
    {.key = "N", .kind = KEY_NUMBER, .offset = ROOT_AT(world.newtonian_N), .model_field = "newtonian_N"},
    {.key = "lambda", .kind = KEY_NUMBER, .offset = ROOT_AT(world.newtonian_lambda), .model_field = "newtonian_lambda"},
    {.key = "distance",
     .kind = KEY_NUMBER,
     .offset = ROOT_AT(world.newtonian_distance),
     .model_field = "newtonian_distance"},
    {.key = "direction",
     .kind = KEY_VEC3,
     .offset = ROOT_AT(world.newtonian_dir_world),
     .model_field = "newtonian_dir_world"},
    {.key = NULL},
};

/* The top level, in the order "allowed here" lists it; read pass by pass. */
static const scene_key k_top_keys[] = {
    {.key = "name", .kind = KEY_STRING, .offset = ROOT_AT(name), .check = check_name},
    {.key = "description", .kind = KEY_STRING, .offset = ROOT_AT(description), .check = check_description},
    {.key = "gravity",
     .kind = KEY_NUMBER,
     .offset = ROOT_AT(world.gravity),
     .model_field = "gravity",
     .pass = 1,
     .check = check_gravity},
    {.key = "magnetic_field",
     .kind = KEY_VEC3,
     .offset = ROOT_AT(world.field_world),
     .model_field = "field_world",
     .pass = 1},
    {.key = "newtonian",
     .kind = KEY_OBJECT,
     .model_field = "newtonian",
     .pass = 1,
     .check = check_newtonian,
     .members = k_newtonian_keys},
    {.key = "dt", .kind = KEY_NUMBER, .offset = ROOT_AT(dt), .check = check_dt},
    {.key = "t_end", .kind = KEY_NUMBER, .offset = ROOT_AT(t_end), .check = check_t_end},
    {.key = "output_every", .kind = KEY_NUMBER, .offset = ROOT_AT(every), .check = check_output_every},
    {.key = "gyros", .kind = KEY_OWN, .pass = 2, .check = check_gyros},
    {.key = NULL},
};

static const scene_key k_damping_keys[] = {
    {.key = "I1", .kind = KEY_NUMBER, .offset = GYRO_AT(def.I1), .model_field = "I1"},
    {.key = "I3", .kind = KEY_NUMBER, .offset = GYRO_AT(def.I3), .model_field = "I3"},
    {.key = "tau3", .kind = KEY_NUMBER, .offset = GYRO_AT(def.tau3), .model_field = "tau3"},
    {.key = NULL},
};

static const scene_key k_gyro_keys[] = {
    {.key = "A", .kind = KEY_NUMBER, .offset = GYRO_AT(def.A), .model_field = "A", .required = INERTIA_REQUIRED},
    {.key = "C", .kind = KEY_NUMBER, .offset = GYRO_AT(def.C), .model_field = "C", .required = INERTIA_REQUIRED},
    {.key = "mass", .kind = KEY_NUMBER, .offset = GYRO_AT(def.mass), .model_field = "mass", .required = "kg, > 0"},
    {.key = "com_offset", .kind = KEY_NUMBER, .offset = GYRO_AT(def.com_offset), .model_field = "com_offset"},
    {.key = "charge", .kind = KEY_NUMBER, .offset = GYRO_AT(def.charge), .model_field = "charge"},
    {.key = "charge_offset", .kind = KEY_NUMBER, .offset = GYRO_AT(def.charge_offset), .model_field = "charge_offset"},
    {.key = "fixed_point", .kind = KEY_VEC3, .offset = GYRO_AT(fixed_point)},
    {.key = "euler", .kind = KEY_VEC3, .offset = GYRO_AT(euler)},
    {.key = "w_body", .kind = KEY_VEC3, .offset = GYRO_AT(w_body)},
    {.key = "damping", .kind = KEY_OBJECT, .members = k_damping_keys},
    {.key = NULL},
};

/* The path below `prefix` of the row of `rows` (or of their members) whose
 * value emg_model_init names `field` ("newtonian_N", "field_world[1]"); 0
 * when no row holds it. */
static int model_key_path(const scene_key *rows, const char *prefix, const char *field, char *out, size_t size)
{
    for (const scene_key *r = rows; r->key; ++r) {
        char here[96];
        snprintf(here, sizeof here, "%s%s", prefix, r->key);
        size_t n = r->model_field ? strlen(r->model_field) : 0;
        if (n && strncmp(field, r->model_field, n) == 0 && (field[n] == '\0' || field[n] == '[')) {
            snprintf(out, size, "%s%s", here, field + n);
            return 1;
        }
        if (r->members) {
            char below[100];
            snprintf(below, sizeof below, "%s.", here);
            if (model_key_path(r->members, below, field, out, size)) return 1;
        }
    }
    return 0;
}

/* The scene key path of a model def field reported by emg_model_init. */
static void model_field_path(char *out, size_t size, int gyro, const char *field)
{
    char prefix[32];
    snprintf(prefix, sizeof prefix, "gyros[%d].", gyro);
    if (model_key_path(k_gyro_keys, prefix, field, out, size)) return;
    if (model_key_path(k_top_keys, "", field, out, size)) return;
    snprintf(out, size, "gyros[%d].%s", gyro, field);
}

/* The gyro's model and initial state, refused when its energy overflows. */
static emg_status build_gyro(const loader *ld, const char *path, int index, const gyro_fields *gf, emg_scene_gyro *out)
{
    emg_error merr;
    emg_error_clear(&merr);
    if (emg_model_init(&out->model, &gf->def, &merr) != EMG_OK) {
        char kp[96];
        model_field_path(kp, sizeof kp, index, merr.field);
        return fail(ld, EMG_ERR_INVALID, kp, "%s", merr.message);
    }
    if (emg_state_from_euler(&out->state0, 0.0, gf->euler, gf->w_body, &merr) != EMG_OK) {
        char kp[128];
        snprintf(kp, sizeof kp, "%s.%s", path, merr.field);
        return fail(ld, EMG_ERR_INVALID, kp, "%s", merr.message);
    }
    /* finite numbers whose energy overflows (|w| ~ 1e160 and up) would print
     * as inf: refuse them here, naming the spin */
    emg_invariants inv0;
    emg_invariants_eval(&out->model, &out->state0, &inv0);
    const double *w = gf->w_body;
    if (!isfinite(inv0.energy) || !isfinite(inv0.p_psi) || !isfinite(emg_vec3_norm(w))) {
        char kp[64];
        snprintf(kp, sizeof kp, "%s.w_body", path);
        return fail(ld, EMG_ERR_INVALID, kp,
                    "[%.3g, %.3g, %.3g] rad/s gives an energy of %g J, beyond a double (allowed: a state whose "
                    "energy and momentum are finite)",
                    w[0], w[1], w[2], inv0.energy);
    }
    memcpy(out->euler0, gf->euler, sizeof gf->euler);
    memcpy(out->fixed_point, gf->fixed_point, sizeof gf->fixed_point);
    return EMG_OK;
}

static emg_status load_gyro(const loader *ld, const cJSON *item, int index, const emg_model_def *world,
                            emg_scene_gyro *out)
{
    char path[32];
    snprintf(path, sizeof path, "gyros[%d]", index);
    if (!cJSON_IsObject(item)) return fail_type(ld, path, item, "an object");
    gyro_fields gf = {.def = *world};
    gf.def.com_offset = 0.0;
    gf.def.charge = 0.0;
    gf.def.charge_offset = 0.0;
    gf.def.I1 = gf.def.I3 = gf.def.tau3 = 0.0;
    emg_status st = read_object(ld, item, path, k_gyro_keys, 0, &gf);
    if (st) return st;
    return build_gyro(ld, path, index, &gf, out);
}

/* "gyros": an array of 1 to EMG_SCENE_MAX_GYROS gyro objects. */
static emg_status check_gyros(const loader *ld, const char *path, const cJSON *item, void *fields)
{
    root_fields *rf = fields;
    emg_scene *scene = rf->scene;
    if (!item)
        return fail(ld, EMG_ERR_PARSE, path, "missing (required: an array of 1 to %d gyro objects)",
                    EMG_SCENE_MAX_GYROS);
    if (!cJSON_IsArray(item)) return fail_type(ld, path, item, "an array of gyro objects");
    int count = cJSON_GetArraySize(item);
    if (count < 1 || count > EMG_SCENE_MAX_GYROS)
        return fail(ld, EMG_ERR_INVALID, path, "%d gyros (allowed: 1 to %d)", count, EMG_SCENE_MAX_GYROS);
    scene->gyros = calloc((size_t)count, sizeof *scene->gyros);
    if (!scene->gyros) return fail(ld, EMG_ERR_NOMEM, path, "out of memory for %d gyros", count);
    scene->gyro_count = count;
    int i = 0;
    emg_status st;
    for (const cJSON *g = item->child; g; g = g->next, ++i)
        if ((st = load_gyro(ld, g, i, &rf->world, &scene->gyros[i]))) return st;
    return EMG_OK;
}

emg_status emg_scene_keys_load(const cJSON *root, const char *source, emg_scene *scene, emg_error *err)
{
    loader ld = {source, err};
    if (!cJSON_IsObject(root))
        return fail(&ld, EMG_ERR_PARSE, "", "the top level is %s, expected an object {...}", json_type_name(root));
    root_fields rf = {.scene = scene, .dt = 1e-3, .t_end = 10.0, .every = 10.0, .world = emg_model_def_default()};
    for (int pass = 0; pass <= 2; ++pass) {
        emg_status st = read_object(&ld, root, "", k_top_keys, pass, &rf);
        if (st) return st;
    }
    return EMG_OK;
}
