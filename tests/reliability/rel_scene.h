/* rel_scene.h: builds scene JSON text for the reliability tests: a small
 * valid scene (one charged, damped gyro) with one key replaced, removed or
 * added, so a table row names only what it breaks. Header-only. */
#ifndef REL_SCENE_H
#define REL_SCENE_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Where a table row's key lives. */
typedef enum rel_where {
    REL_NONE = 0, /* the valid scene, unchanged (a command-line-only row) */
    REL_TOP,      /* a top-level key */
    REL_GYRO,     /* a key of gyros[0] */
    REL_RAW       /* `value` is the whole document */
} rel_where;

typedef struct rel_kv {
    const char *key;
    const char *value; /* JSON text */
} rel_kv;

/* The valid scene: 10 steps of 1 ms, one gyro (A = 1, C = 1.3 kg m^2,
 * z_G = 0.1 m, Q = 1 C at l = 0.1 m, B = 0.05 T along Z, light damping). */
static const rel_kv k_rel_top[] = {
    {"name", "\"rel\""},   {"description", "\"reliability test scene\""},
    {"gravity", "9.81"},   {"magnetic_field", "[0, 0, 0.05]"},
    {"dt", "1e-3"},        {"t_end", "0.01"},
    {"output_every", "1"}, {NULL, NULL},
};
static const rel_kv k_rel_gyro[] = {
    {"A", "1.0"},
    {"C", "1.3"},
    {"mass", "1.0"},
    {"com_offset", "0.1"},
    {"charge", "1.0"},
    {"charge_offset", "0.1"},
    {"fixed_point", "[0, 0, 0]"},
    {"euler", "[0, 0.5, 0]"},
    {"w_body", "[0.5, 0, 50]"},
    {"damping", "{\"I1\": 1e-3, \"I3\": 5e-3, \"tau3\": 0.01}"},
    {NULL, NULL},
};

/* Growable string. */
typedef struct rel_buf {
    char *s;
    size_t len, cap;
} rel_buf;

static inline void rel_buf_add(rel_buf *b, const char *text)
{
    size_t n = strlen(text);
    if (b->len + n + 1 > b->cap) {
        size_t cap = b->cap ? b->cap : 256;
        while (b->len + n + 1 > cap) cap *= 2;
        char *grown = realloc(b->s, cap);
        if (!grown) abort();
        b->s = grown;
        b->cap = cap;
    }
    memcpy(b->s + b->len, text, n + 1);
    b->len += n;
}

/* Members of one object: the defaults with `key` set to `value` (NULL
 * value: removed; a key not among the defaults: added at the end). */
static inline void rel_members(rel_buf *b, const rel_kv *defaults, const char *key, const char *value)
{
    int first = 1, found = 0;
    for (const rel_kv *kv = defaults; kv->key; ++kv) {
        const char *v = kv->value;
        if (key && strcmp(kv->key, key) == 0) {
            found = 1;
            v = value;
            if (!v) continue;
        }
        rel_buf_add(b, first ? "\"" : ", \"");
        rel_buf_add(b, kv->key);
        rel_buf_add(b, "\": ");
        rel_buf_add(b, v);
        first = 0;
    }
    if (key && !found && value) {
        rel_buf_add(b, first ? "\"" : ", \"");
        rel_buf_add(b, key);
        rel_buf_add(b, "\": ");
        rel_buf_add(b, value);
    }
}

/* The scene text for (where, key, value); malloc'd, the caller frees.
 * For REL_TOP with key "gyros", `value` replaces the whole gyros array. */
static inline char *rel_scene_text(rel_where where, const char *key, const char *value)
{
    rel_buf b = {0};
    if (where == REL_RAW) {
        rel_buf_add(&b, value ? value : "");
        return b.s;
    }
    rel_buf_add(&b, "{");
    rel_members(&b, k_rel_top, where == REL_TOP ? key : NULL, value);
    int gyros_replaced = where == REL_TOP && key && strcmp(key, "gyros") == 0;
    if (!gyros_replaced) {
        rel_buf_add(&b, ", \"gyros\": [{");
        rel_members(&b, k_rel_gyro, where == REL_GYRO ? key : NULL, value);
        rel_buf_add(&b, "}]");
    }
    rel_buf_add(&b, "}\n");
    return b.s;
}

#endif
