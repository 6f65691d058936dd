/* cli_test.h: what the tests of the `emgyro` commands share (tests/scenes/test_cli_*.c): the scratch folder
 * and its cmocka setup and teardown, the shipped scenes' paths, a run that must exit 0, the run CSV's parser,
 * JSON look-ups, and the check that a table's columns line up. Header-only. */
#ifndef EMG_CLI_TEST_H
#define EMG_CLI_TEST_H

#include "cli_proc.h"

#include <math.h>
#include <signal.h>
#include <time.h>

#include <cjson/cJSON.h>

#include "emg_test.h"
#include "emgyro/emgyro.h"
#include "emgyro/engine.h"
#include "emgyro/scene.h"

static char g_scratch[256]; /* per-program scratch folder (test fixture state) */

static inline void scene_path(char *out, size_t size, const char *name)
{
    snprintf(out, size, "%s/%s.json", EMGYRO_SCENES_DIR, name);
}

static inline void scratch_file(char *out, size_t size, const char *name)
{
    snprintf(out, size, "%s/%s", g_scratch, name);
}

static inline int setup(void **state)
{
    (void)state;
    snprintf(g_scratch, sizeof g_scratch, "/tmp/emgyro-cli-test-XXXXXX");
    return mkdtemp(g_scratch) ? 0 : -1;
}

static inline int teardown(void **state)
{
    (void)state;
    scratch_remove(g_scratch);
    return 0;
}

static inline void run_ok(proc_result *r, const char *const *args)
{
    assert_int_equal(proc_run(r, g_scratch, NULL, NULL, args), 0);
    if (r->exit_status != 0) fail_msg("emgyro %s ... exited %d: %s", args[0], r->exit_status, r->err);
}

/* ---- CSV parsing ---- */

#define CSV_COLS 11
typedef struct csv {
    int rows;
    double (*v)[CSV_COLS];
} csv;

/* Parse the run CSV: check the header, then CSV_COLS numbers a row, every
 * one finite. */
static inline void csv_parse(const char *text, csv *out)
{
    const char *header = "t,gyro,wx,wy,wz,psi,theta,phi,energy,axial_momentum,p_psi\n";
    assert_true(strncmp(text, header, strlen(header)) == 0);
    const char *p = text + strlen(header);
    int cap = 1024;
    out->rows = 0;
    out->v = malloc((size_t)cap * sizeof *out->v);
    while (*p) {
        if (out->rows == cap) {
            cap *= 2;
            out->v = realloc(out->v, (size_t)cap * sizeof *out->v);
        }
        for (int c = 0; c < CSV_COLS; ++c) {
            char *end;
            double x = strtod(p, &end);
            if (end == p) fail_msg("row %d column %d: not a number: %.40s", out->rows, c, p);
            if (!isfinite(x)) fail_msg("row %d column %d is not finite", out->rows, c);
            out->v[out->rows][c] = x;
            p = end;
            if (c < CSV_COLS - 1) {
                assert_int_equal(*p, ',');
                ++p;
            }
        }
        assert_int_equal(*p, '\n');
        ++p;
        out->rows += 1;
    }
}

static inline void load_scene(const char *name, emg_scene *scene)
{
    char path[1024];
    scene_path(path, sizeof path, name);
    emg_error err;
    if (emg_scene_load_file(path, scene, &err) != EMG_OK) fail_msg("%s", err.message);
}

/* ---- JSON ---- */

static inline cJSON *parse_json(const char *text)
{
    cJSON *root = cJSON_Parse(text);
    if (!root) fail_msg("not JSON: %.200s", text);
    return root;
}

static inline double num(const cJSON *obj, const char *key)
{
    const cJSON *it = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!cJSON_IsNumber(it)) fail_msg("key %s is not a number", key);
    return it->valuedouble;
}

static inline const cJSON *engine_entry(const cJSON *root, const char *name)
{
    const cJSON *arr = cJSON_GetObjectItemCaseSensitive(root, "engines");
    for (const cJSON *e = arr ? arr->child : NULL; e; e = e->next)
        if (strcmp(cJSON_GetObjectItemCaseSensitive(e, "engine")->valuestring, name) == 0) return e;
    fail_msg("engine %s missing from the JSON", name);
    return NULL;
}

/* ---- tables ---- */

/* Start offsets of the whitespace-separated fields of `line` (up to its
 * newline) into starts[cap]; returns the count. */
static inline int field_starts(const char *line, int *starts, int cap)
{
    int n = 0;
    for (int i = 0; line[i] && line[i] != '\n'; ++i)
        if (line[i] != ' ' && (i == 0 || line[i - 1] == ' ') && n < cap) starts[n++] = i;
    return n;
}

/* In `table`, every line whose first field is one of the engines and that
 * has as many fields as the header line (which starts with "engine ") has
 * them at the header's offsets; returns the rows checked. */
static inline int assert_table_aligned(const char *table)
{
    const char *header = strstr(table, "\nengine ");
    assert_non_null(header);
    ++header;
    int hs[32], nh = field_starts(header, hs, 32), checked = 0;
    for (const char *line = table; line; line = strchr(line, '\n') ? strchr(line, '\n') + 1 : NULL) {
        if (!*line) break;
        int rs[32], nr = field_starts(line, rs, 32);
        size_t len = strcspn(line, " \n");
        char name[64];
        snprintf(name, sizeof name, "%.*s", (int)(len < 63 ? len : 63), line);
        if (nr != nh || !emg_engine_find(name)) continue;
        for (int k = 0; k < nh; ++k)
            if (rs[k] != hs[k])
                fail_msg("%s: field %d starts at %d, the header's at %d:\n%s", name, k, rs[k], hs[k], table);
        ++checked;
    }
    return checked;
}

#endif
