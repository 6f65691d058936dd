/* The loader's side of the bad-input table (bad_inputs.h): every row that is
 * about the scene is loaded through emg_scene_load_string (or, for files,
 * emg_scene_load_file) and must come back with the row's status, field and
 * message, and an empty scene. Also: the table's base scene is valid and
 * every optional key may be left out. */
#include <string.h>
#include "emg_test.h"
#include "emgyro/scene.h"
#include "bad_inputs.h"
#include "rel_tmp.h"

static void assert_empty(const emg_scene *s)
{
    assert_null(s->gyros);
    assert_null(s->description);
    assert_int_equal(s->gyro_count, 0);
}

/* Check one row's outcome; prints what is wrong and returns 1 on a mismatch. */
static int check_row(const bad_input *row, emg_status st, const emg_error *err, const emg_scene *scene)
{
    int bad = 0;
    if (st != row->status) {
        print_error("row \"%s\": status %s, expected %s (message: %s)\n", row->label, emg_status_name(st),
                    emg_status_name(row->status), err->message);
        bad = 1;
    } else if (err->status != st) {
        print_error("row \"%s\": err.status differs from the return value\n", row->label);
        bad = 1;
    }
    if (row->field && strcmp(err->field, row->field) != 0) {
        print_error("row \"%s\": field \"%s\", expected \"%s\" (message: %s)\n", row->label, err->field, row->field,
                    err->message);
        bad = 1;
    }
    if (!strstr(err->message, row->needle)) {
        print_error("row \"%s\": message \"%s\" lacks \"%s\"\n", row->label, err->message, row->needle);
        bad = 1;
    }
    if (scene->gyros || scene->description || scene->gyro_count) {
        print_error("row \"%s\": the scene is not left empty\n", row->label);
        bad = 1;
    }
    return bad;
}

/* The base scene of the table loads, with the values it states. */
static void test_base_scene_is_valid(void **unused)
{
    (void)unused;
    char *text = rel_scene_text(REL_NONE, NULL, NULL);
    emg_scene scene;
    emg_error err;
    emg_status st = emg_scene_load_string(text, strlen(text), "base", &scene, &err);
    free(text);
    if (st != EMG_OK) fail_msg("base scene refused: %s", err.message);
    assert_int_equal(scene.gyro_count, 1);
    assert_string_equal(scene.name, "rel");
    assert_true(scene.dt == 1e-3 && scene.t_end == 0.01 && scene.output_every == 1);
    assert_true(scene.gyros[0].model.def.A == 1.0 && scene.gyros[0].model.def.C == 1.3);
    assert_true(scene.gyros[0].model.def.tau3 == 0.01);
    emg_scene_free(&scene);
    assert_empty(&scene);
}

/* Every optional key may be left out (the defaults apply); each is tried alone. */
static void test_optional_keys_may_be_left_out(void **unused)
{
    (void)unused;
    for (const rel_kv *kv = k_rel_top; kv->key; ++kv) {
        char *text = rel_scene_text(REL_TOP, kv->key, NULL);
        emg_scene scene;
        emg_error err;
        emg_status st = emg_scene_load_string(text, strlen(text), "opt.json", &scene, &err);
        free(text);
        if (st != EMG_OK) fail_msg("without top-level \"%s\": %s", kv->key, err.message);
        if (strcmp(kv->key, "name") == 0) assert_string_equal(scene.name, "opt"); /* the source's base name */
        if (strcmp(kv->key, "dt") == 0) assert_true(scene.dt == 1e-3);
        if (strcmp(kv->key, "t_end") == 0) assert_true(scene.t_end == 10.0);
        if (strcmp(kv->key, "output_every") == 0) assert_int_equal(scene.output_every, 10);
        if (strcmp(kv->key, "description") == 0) assert_string_equal(scene.description, "");
        emg_scene_free(&scene);
    }
    for (const rel_kv *kv = k_rel_gyro; kv->key; ++kv) {
        if (!strcmp(kv->key, "A") || !strcmp(kv->key, "C") || !strcmp(kv->key, "mass")) continue;
        char *text = rel_scene_text(REL_GYRO, kv->key, NULL);
        emg_scene scene;
        emg_error err;
        emg_status st = emg_scene_load_string(text, strlen(text), "opt", &scene, &err);
        free(text);
        if (st != EMG_OK) fail_msg("without gyros[0].%s: %s", kv->key, err.message);
        emg_scene_free(&scene);
    }
}

/* Every loader row of the table, from text. */
static void test_bad_scene_texts(void **unused)
{
    (void)unused;
    int rows = 0, failures = 0;
    for (int i = 0; i < BAD_INPUT_COUNT; ++i) {
        const bad_input *row = &k_bad_inputs[i];
        if (row->status == EMG_OK) continue;
        char *text = NULL;
        size_t len = 0;
        switch (row->special) {
        case REL_PLAIN:
            text = rel_scene_text(row->where, row->key, row->value);
            len = strlen(text);
            break;
        case REL_MANY_GYROS: text = rel_many_gyros_text(&len); break;
        case REL_DEEP_NESTING: text = rel_deep_text(100000, &len); break;
        default: continue; /* file rows: test_bad_scene_files */
        }
        emg_scene scene;
        emg_error err;
        emg_status st = emg_scene_load_string(text, len, "bad.json", &scene, &err);
        free(text);
        failures += check_row(row, st, &err, &scene);
        emg_scene_free(&scene);
        ++rows;
    }
    print_message("%d loader rows from text, %d failed\n", rows, failures);
    assert_int_equal(failures, 0);
    assert_true(rows >= 60);
}

/* The rows about files: a directory, a missing file, a FIFO, a 100 MB file. */
static void test_bad_scene_files(void **unused)
{
    (void)unused;
    char dir[4096];
    assert_int_equal(rel_tmpdir(dir, sizeof dir), 0);
    int failures = 0;
    for (int i = 0; i < BAD_INPUT_COUNT; ++i) {
        const bad_input *row = &k_bad_inputs[i];
        char path[4200];
        switch (row->special) {
        case REL_DIRECTORY: snprintf(path, sizeof path, "%s", dir); break;
        case REL_NO_FILE: snprintf(path, sizeof path, "%s/no-such-scene.json", dir); break;
        case REL_FIFO:
            snprintf(path, sizeof path, "%s/fifo.json", dir);
            assert_int_equal(mkfifo(path, 0600), 0);
            break;
        case REL_HUGE_FILE:
            snprintf(path, sizeof path, "%s/huge.json", dir);
            assert_int_equal(rel_write_huge_file(path), 0);
            break;
        default: continue;
        }
        emg_scene scene;
        emg_error err;
        emg_status st = emg_scene_load_file(path, &scene, &err);
        failures += check_row(row, st, &err, &scene);
        if (row->special == REL_HUGE_FILE) unlink(path);
    }
    rel_rmdir(dir);
    assert_int_equal(failures, 0);
}

/* A plain-text row also fails the same way when read from a file (the file
 * path replaces the source name). */
static void test_bad_scene_text_from_file(void **unused)
{
    (void)unused;
    char dir[4096], path[4200];
    assert_int_equal(rel_tmpdir(dir, sizeof dir), 0);
    snprintf(path, sizeof path, "%s/c-gt-2a.json", dir);
    char *text = rel_scene_text(REL_GYRO, "C", "2.5");
    assert_int_equal(rel_write_file(path, text, strlen(text)), 0);
    free(text);
    emg_scene scene;
    emg_error err;
    assert_int_equal(emg_scene_load_file(path, &scene, &err), EMG_ERR_INVALID);
    assert_non_null(strstr(err.message, "c-gt-2a.json: gyros[0].C: "));
    assert_empty(&scene);
    rel_rmdir(dir);
}

/* The gyro limit is exact: EMG_SCENE_MAX_GYROS gyros load, one more is refused. */
static void test_gyro_limit_is_exact(void **unused)
{
    (void)unused;
    for (int extra = 0; extra <= 1; ++extra) {
        int count = EMG_SCENE_MAX_GYROS + extra;
        rel_buf b = {0};
        rel_buf_add(&b, "{\"gyros\": [");
        for (int i = 0; i < count; ++i) {
            if (i) rel_buf_add(&b, ", ");
            rel_buf_add(&b, "{\"A\": 1, \"C\": 1.5, \"mass\": 1}");
        }
        rel_buf_add(&b, "]}");
        emg_scene scene;
        emg_error err;
        emg_status st = emg_scene_load_string(b.s, b.len, "limit.json", &scene, &err);
        free(b.s);
        if (extra == 0) {
            if (st != EMG_OK) fail_msg("%d gyros refused: %s", count, err.message);
            assert_int_equal(scene.gyro_count, EMG_SCENE_MAX_GYROS);
            assert_true(scene.gyros[count - 1].model.def.C == 1.5);
        } else {
            assert_int_equal(st, EMG_ERR_INVALID);
            assert_non_null(strstr(err.message, "100001 gyros (allowed: 1 to 100000)"));
            assert_empty(&scene);
        }
        emg_scene_free(&scene);
    }
}

/* NUL bytes (which a table row cannot hold): between tokens, after the
 * document and inside a string, each refused with its line and column
 * (RFC 8259 allows none of them); the reader alone skipped the first two
 * as white space and cut the string short at the third. */
static void test_nul_bytes_are_refused(void **unused)
{
    (void)unused;
    static const struct {
        const char *text;
        size_t len;
        const char *needle;
    } cases[] = {
        {"{\"name\": \"x\",\0\n \"gyros\": [{\"A\": 1, \"C\": 1.5, \"mass\": 1}]}", 57,
         "nul.json:1:14: malformed JSON: the control byte 0x00 between tokens"},
        {"{\"gyros\": [{\"A\": 1, \"C\": 1.5, \"mass\": 1}]}\n\0", 44,
         "nul.json:2:1: malformed JSON: the control byte 0x00 between tokens"},
        {"{\"name\": \"top\0secret\", \"gyros\": [{\"A\": 1, \"C\": 1.5, \"mass\": 1}]}", 64,
         "nul.json:1:14: malformed JSON: the control character 0x00 inside a string"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        assert_true(strlen(cases[i].text) < cases[i].len); /* the NUL is inside the text */
        emg_scene scene;
        emg_error err;
        emg_status st = emg_scene_load_string(cases[i].text, cases[i].len, "nul.json", &scene, &err);
        if (st != EMG_ERR_PARSE || !strstr(err.message, cases[i].needle))
            fail_msg("case %zu: %s \"%s\", expected EMG_ERR_PARSE with \"%s\"", i, emg_status_name(st), err.message,
                     cases[i].needle);
        assert_empty(&scene);
    }
}

/* Every loader row again with err = NULL (allowed by the API): the same
 * status, no crash. */
static void test_bad_scene_texts_without_error_record(void **unused)
{
    (void)unused;
    for (int i = 0; i < BAD_INPUT_COUNT; ++i) {
        const bad_input *row = &k_bad_inputs[i];
        if (row->status == EMG_OK || row->special != REL_PLAIN) continue;
        char *text = rel_scene_text(row->where, row->key, row->value);
        emg_scene scene;
        emg_status st = emg_scene_load_string(text, strlen(text), "bad.json", &scene, NULL);
        free(text);
        if (st != row->status)
            fail_msg("row \"%s\" with err = NULL: %s, expected %s", row->label, emg_status_name(st),
                     emg_status_name(row->status));
        assert_empty(&scene);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_base_scene_is_valid),
        cmocka_unit_test(test_optional_keys_may_be_left_out),
        cmocka_unit_test(test_bad_scene_texts),
        cmocka_unit_test(test_bad_scene_files),
        cmocka_unit_test(test_bad_scene_text_from_file),
        cmocka_unit_test(test_gyro_limit_is_exact),
        cmocka_unit_test(test_bad_scene_texts_without_error_record),
        cmocka_unit_test(test_nul_bytes_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
