/* The scene loader (emgyro/scene.h): the shipped scenes load into the
 * models and states the file states, the default scene is paper-fig3.json,
 * and every kind of bad input is refused with the file, the key path or the
 * line/column, the value and what is allowed. */
#include <stdlib.h>
#include <string.h>

#include "emg_test.h"
#include "emgyro/emgyro.h"
#include "emgyro/scene.h"

static const char *const k_scenes[] = {"paper-fig3", "paper-fig4",     "lagrange-top",  "damped",
                                       "newtonian",  "lorentz-strong", "resonance-3-2", "many-gyros"};
#define SCENE_COUNT ((int)(sizeof k_scenes / sizeof k_scenes[0]))

static void scene_path(char *out, size_t size, const char *name)
{
    snprintf(out, size, "%s/%s.json", EMGYRO_SCENES_DIR, name);
}

/* Every shipped scene loads, is named after its file, and its world
 * settings reach every gyro's model. */
static void test_shipped_scenes_load(void **state)
{
    (void)state;
    for (int i = 0; i < SCENE_COUNT; ++i) {
        char path[1024];
        scene_path(path, sizeof path, k_scenes[i]);
        emg_scene scene;
        emg_error err;
        emg_status st = emg_scene_load_file(path, &scene, &err);
        if (st != EMG_OK) fail_msg("%s: %s", path, err.message);
        assert_string_equal(scene.name, k_scenes[i]);
        assert_non_null(scene.description);
        assert_true(strlen(scene.description) > 20);
        assert_true(scene.gyro_count >= 1);
        assert_true(scene.dt > 0.0 && scene.t_end > 0.0 && scene.output_every >= 1);
        /* modest defaults: at most 300000 steps per run */
        assert_true(scene.t_end / scene.dt <= 300000.5);
        for (int g = 0; g < scene.gyro_count; ++g) {
            const emg_model *m = &scene.gyros[g].model;
            const emg_model_def *d = &m->def;
            EMG_ASSERT_NEAR(m->k, d->mass * d->gravity * d->com_offset, 0.0);
            /* the state is emg_state_from_euler of the file's angles and w */
            emg_state s;
            assert_int_equal(emg_state_from_euler(&s, 0.0, scene.gyros[g].euler0, scene.gyros[g].state0.w_body, NULL),
                             EMG_OK);
            assert_memory_equal(s.q, scene.gyros[g].state0.q, sizeof s.q);
            assert_true(scene.gyros[g].state0.t == 0.0);
        }
        emg_scene_free(&scene);
        emg_scene_free(&scene); /* freeing twice is safe */
    }
}

/* paper-fig3: the values its description states, and what they imply:
 * ws = tau3/I3 and wz(300) = ws + (wz0 - ws) exp(-I3 t / C) = 112.0. */
static void test_paper_fig3_values(void **state)
{
    (void)state;
    char path[1024];
    scene_path(path, sizeof path, "paper-fig3");
    emg_scene scene;
    emg_error err;
    assert_int_equal(emg_scene_load_file(path, &scene, &err), EMG_OK);
    const emg_model *m = &scene.gyros[0].model;
    EMG_ASSERT_NEAR(m->def.A, 1.0, 0.0);
    EMG_ASSERT_NEAR(m->def.C, 1.3, 0.0);
    EMG_ASSERT_NEAR(m->def.charge, 100.0, 0.0);
    EMG_ASSERT_NEAR(m->field_world[2], 0.05, 0.0);
    EMG_ASSERT_NEAR(m->lorentz_coeff, 100.0 * 0.05 * 0.1 * 0.1, 1e-15);
    EMG_ASSERT_NEAR(m->k, 1.0 * 9.81 * 0.1, 1e-15);
    EMG_ASSERT_NEAR(scene.gyros[0].state0.w_body[2], 100.0, 0.0);
    EMG_ASSERT_NEAR(scene.gyros[0].euler0[1], 0.5, 0.0);
    EMG_ASSERT_NEAR(scene.t_end, 300.0, 0.0);
    double ws = m->def.tau3 / m->def.I3;
    double wz300 = ws + (100.0 - ws) * exp(-m->def.I3 * 300.0 / m->def.C);
    EMG_ASSERT_NEAR(wz300, 112.0, 0.01);
    /* fast spin: K / (C wz^2) and |w_perp| / wz small */
    assert_true(m->k / (m->def.C * 100.0 * 100.0) < 1e-4);
    emg_scene_free(&scene);

    scene_path(path, sizeof path, "paper-fig4");
    assert_int_equal(emg_scene_load_file(path, &scene, &err), EMG_OK);
    m = &scene.gyros[0].model;
    EMG_ASSERT_NEAR(m->def.charge, 200.0, 0.0);
    ws = m->def.tau3 / m->def.I3;
    EMG_ASSERT_NEAR(ws + (100.0 - ws) * exp(-m->def.I3 * 300.0 / m->def.C), 140.0, 0.01);
    emg_scene_free(&scene);
}

/* The built-in default is exactly paper-fig3.json. */
static void test_default_is_paper_fig3(void **state)
{
    (void)state;
    char path[1024];
    scene_path(path, sizeof path, "paper-fig3");
    emg_scene a, b;
    emg_error err;
    assert_int_equal(emg_scene_load_file(path, &a, &err), EMG_OK);
    assert_int_equal(emg_scene_load_default(&b, &err), EMG_OK);
    assert_string_equal(a.name, b.name);
    assert_string_equal(a.description, b.description);
    assert_true(a.dt == b.dt && a.t_end == b.t_end && a.output_every == b.output_every);
    assert_int_equal(a.gyro_count, b.gyro_count);
    assert_memory_equal(&a.gyros[0].model, &b.gyros[0].model, sizeof a.gyros[0].model);
    assert_memory_equal(&a.gyros[0].state0, &b.gyros[0].state0, sizeof a.gyros[0].state0);
    emg_scene_free(&a);
    emg_scene_free(&b);
}

static emg_status load_text(const char *text, emg_scene *scene, emg_error *err)
{
    return emg_scene_load_string(text, strlen(text), "t.json", scene, err);
}

/* An EMG_OK load clears the error a previous call left (field and message),
 * through every entry point; UTF-8 beyond ASCII (a name in Greek, a
 * 4-byte emoji) and a 0 written as 0e-400 load. */
static void test_ok_clears_error(void **state)
{
    (void)state;
    char path[1024];
    scene_path(path, sizeof path, "lagrange-top");
    emg_scene scene;
    emg_error err;
    assert_int_equal(load_text("{\"gyros\": 3}", &scene, &err), EMG_ERR_PARSE);
    assert_true(err.field[0] != '\0' && err.message[0] != '\0');
    assert_int_equal(emg_scene_load_file(path, &scene, &err), EMG_OK);
    assert_string_equal(err.field, "");
    assert_int_equal(err.status, EMG_OK);
    assert_string_equal(err.message, "");
    emg_scene_free(&scene);
    assert_int_equal(load_text("{\"gyros\": 3}", &scene, &err), EMG_ERR_PARSE);
    assert_int_equal(emg_scene_load_default(&scene, &err), EMG_OK);
    assert_string_equal(err.field, "");
    assert_int_equal(err.status, EMG_OK);
    assert_string_equal(err.message, "");
    emg_scene_free(&scene);
    assert_int_equal(load_text("{\"gyros\": 3}", &scene, &err), EMG_ERR_PARSE);
    const char *text = "{\"name\": \"\xce\xb3\xcf\x8d\xcf\x81\xce\xbf\xcf\x82 \xf0\x9f\x8c\x80\", \"dt\": 1e-3,"
                       " \"t_end\": 0.01, \"magnetic_field\": [0, 0, 0e-400],"
                       " \"gyros\": [{\"A\": 1, \"C\": 1.5, \"mass\": 1, \"com_offset\": 0.1}]}";
    assert_int_equal(load_text(text, &scene, &err), EMG_OK);
    assert_string_equal(err.field, "");
    assert_int_equal(err.status, EMG_OK);
    assert_string_equal(err.message, "");
    assert_string_equal(scene.name, "\xce\xb3\xcf\x8d\xcf\x81\xce\xbf\xcf\x82 \xf0\x9f\x8c\x80");
    emg_scene_free(&scene);
}

/* Defaults of the optional keys, and the Newtonian forms: N given, or
 * N = 3 lambda / R^3 (3 * 2 / 2^3 = 0.75), the direction normalized. */
static void test_defaults_and_newtonian(void **state)
{
    (void)state;
    emg_scene s;
    emg_error err;
    assert_int_equal(load_text("{\"gyros\": [{\"A\": 2, \"C\": 3, \"mass\": 4}]}", &s, &err), EMG_OK);
    assert_string_equal(s.name, "t"); /* the source's base name */
    assert_string_equal(s.description, "");
    EMG_ASSERT_NEAR(s.gyros[0].model.def.gravity, 9.81, 0.0);
    EMG_ASSERT_NEAR(s.gyros[0].model.N, 0.0, 0.0);
    EMG_ASSERT_NEAR(emg_vec3_norm(s.gyros[0].model.field_world), 0.0, 0.0);
    EMG_ASSERT_NEAR(s.gyros[0].state0.q[0], 1.0, 0.0);
    emg_scene_free(&s);

    assert_int_equal(load_text("{\"gravity\": 1.62, \"newtonian\": {\"lambda\": 2, \"distance\": 2, "
                               "\"direction\": [0, 3, -4]}, \"magnetic_field\": [0.1, 0.2, 0.3],"
                               "\"gyros\": [{\"A\": 1, \"C\": 1.3, \"mass\": 1},"
                               "{\"A\": 2, \"C\": 1.5, \"mass\": 2, \"com_offset\": -0.5}]}",
                               &s, &err),
                     EMG_OK);
    assert_int_equal(s.gyro_count, 2);
    for (int g = 0; g < 2; ++g) {
        const emg_model *m = &s.gyros[g].model;
        EMG_ASSERT_NEAR(m->N, 0.75, 1e-15);
        EMG_ASSERT_NEAR(m->newtonian_dir_world[1], 0.6, 1e-15);
        EMG_ASSERT_NEAR(m->newtonian_dir_world[2], -0.8, 1e-15);
        EMG_ASSERT_NEAR(m->def.gravity, 1.62, 0.0);
        EMG_ASSERT_NEAR(m->field_world[2], 0.3, 0.0);
    }
    EMG_ASSERT_NEAR(s.gyros[1].model.k, 2.0 * 1.62 * -0.5, 1e-15);
    emg_scene_free(&s);

    assert_int_equal(
        load_text("{\"newtonian\": {\"N\": -7}, \"gyros\": [{\"A\": 1, \"C\": 1.3, \"mass\": 1}]}", &s, &err), EMG_OK);
    EMG_ASSERT_NEAR(s.gyros[0].model.N, -7.0, 0.0);
    emg_scene_free(&s);
}

typedef struct bad_case {
    const char *json;
    emg_status status;
    const char *field;
    const char *needle; /* must be in the message */
} bad_case;

#define G0 "{\"gyros\": [{\"A\": 1, \"C\": 1.3, \"mass\": 1, "
#define G1 "{\"gyros\": [{\"A\": 1, \"C\": 1.3, \"mass\": 1}], "

static const bad_case k_bad[] = {
    /* syntax, with line and column counted by hand */
    {"{\n  \"gyros\": [\n    {\"A\": 1 \"C\": 1.2, \"mass\": 1}\n  ]\n}\n", EMG_ERR_PARSE, "",
     "t.json:3:13: malformed JSON"},
    {"{\"gyros\": []} x", EMG_ERR_PARSE, "", "t.json:1:15: malformed JSON: text after the end"},
    /* unknown keys at every level */
    {G0 "\"Cx\": 1}]}", EMG_ERR_PARSE, "gyros[0].Cx", "unknown key \"Cx\" (allowed here: A, C, mass"},
    {G1 "\"gravty\": 9.8}", EMG_ERR_PARSE, "gravty", "t.json: gravty: unknown key"},
    {G0 "\"damping\": {\"I2\": 1}}]}", EMG_ERR_PARSE, "gyros[0].damping.I2", "allowed here: I1, I3, tau3"},
    {G1 "\"newtonian\": {\"M\": 1}}", EMG_ERR_PARSE, "newtonian.M", "allowed here: N, lambda, distance, direction"},
    {G0 "\"A\": 2}]}", EMG_ERR_PARSE, "gyros[0].A", "appears twice"},
    /* wrong types */
    {"{\"gyros\": [{\"A\": \"1\", \"C\": 1.3, \"mass\": 1}]}", EMG_ERR_PARSE, "gyros[0].A",
     "t.json: gyros[0].A: \"1\" is a string, expected a number"},
    {G0 "\"euler\": [0, 1]}]}", EMG_ERR_PARSE, "gyros[0].euler", "has 2 elements, expected an array of 3 numbers"},
    {G0 "\"w_body\": [0, true, 1]}]}", EMG_ERR_PARSE, "gyros[0].w_body[1]", "true is a boolean, expected a number"},
    {"{\"gyros\": {}}", EMG_ERR_PARSE, "gyros", "expected an array of gyro objects"},
    {"[1]", EMG_ERR_PARSE, "", "the top level is an array, expected an object"},
    /* missing */
    {"{}", EMG_ERR_PARSE, "gyros", "gyros: missing"},
    {"{\"gyros\": [{\"A\": 1, \"C\": 1.3}]}", EMG_ERR_PARSE, "gyros[0].mass", "gyros[0].mass: missing"},
    {G1 "\"newtonian\": {\"lambda\": 1}}", EMG_ERR_PARSE, "newtonian.distance", "must be given together"},
    {G1 "\"newtonian\": {\"N\": 1, \"lambda\": 1, \"distance\": 1}}", EMG_ERR_PARSE, "newtonian", "not both"},
    /* out of range: the value and what is allowed */
    {"{\"gyros\": [{\"A\": 1, \"C\": 3, \"mass\": 1}]}", EMG_ERR_INVALID, "gyros[0].C",
     "t.json: gyros[0].C: C = 3 kg m^2 must be <= 2A = 2"},
    {"{\"gyros\": [{\"A\": -1, \"C\": 1, \"mass\": 1}]}", EMG_ERR_INVALID, "gyros[0].A", "A = -1 kg m^2 must be > 0"},
    {G0 "\"com_offset\": 0.9}]}", EMG_ERR_INVALID, "gyros[0].com_offset", "gyros[0].com_offset: com_offset = 0.9"},
    {G0 "\"damping\": {\"I3\": -0.5}}]}", EMG_ERR_INVALID, "gyros[0].damping.I3", "I3 = -0.5 N m s must be >= 0"},
    {G1 "\"dt\": 0}", EMG_ERR_INVALID, "dt", "dt: 0 s is not > 0"},
    {G1 "\"t_end\": -3}", EMG_ERR_INVALID, "t_end", "t_end: -3 s is not > 0"},
    {G1 "\"output_every\": 2.5}", EMG_ERR_INVALID, "output_every", "2.5 is not a whole number >= 1"},
    {G1 "\"gravity\": -9.81}", EMG_ERR_INVALID, "gravity", "-9.8100000000000005 m/s^2 is negative"},
    {G1 "\"newtonian\": {\"lambda\": 1, \"distance\": 0}}", EMG_ERR_INVALID, "newtonian.distance", "is not > 0"},
    {G1 "\"newtonian\": {\"N\": 1, \"direction\": [0, 0, 0]}}", EMG_ERR_INVALID, "newtonian.direction", "zero length"},
    {"{\"gyros\": [{\"A\": 1e999, \"C\": 1.3, \"mass\": 1}]}", EMG_ERR_INVALID, "gyros[0].A", "not a finite number"},
    {"{\"gyros\": []}", EMG_ERR_INVALID, "gyros", "0 gyros (allowed: 1 to 100000)"},
    {G1 "\"dt\": 1e-9, \"t_end\": 1e3}", EMG_ERR_INVALID, "t_end", "steps (allowed: at most"},
    /* a world value emg_model_init refuses: named by its top-level key, not as a gyro's */
    {G1 "\"newtonian\": {\"lambda\": 1e300, \"distance\": 1e-100}}", EMG_ERR_INVALID, "newtonian.lambda",
     "t.json: newtonian.lambda: the derived coefficients overflow"},
};

static void test_bad_inputs(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof k_bad / sizeof k_bad[0]; ++i) {
        emg_scene s;
        emg_error err;
        emg_status st = load_text(k_bad[i].json, &s, &err);
        if (st != k_bad[i].status || strcmp(err.field, k_bad[i].field) != 0 || !strstr(err.message, k_bad[i].needle))
            fail_msg("case %zu (%s): status %s field \"%s\" message \"%s\"; expected %s \"%s\" containing \"%s\"", i,
                     k_bad[i].json, emg_status_name(st), err.field, err.message, emg_status_name(k_bad[i].status),
                     k_bad[i].field, k_bad[i].needle);
        assert_int_equal(err.status, st);
        /* the scene is left empty and safe to free */
        assert_null(s.gyros);
        assert_int_equal(s.gyro_count, 0);
        emg_scene_free(&s);
    }
}

static void test_file_errors(void **state)
{
    (void)state;
    emg_scene s;
    emg_error err;
    assert_int_equal(emg_scene_load_file("/nonexistent/emgyro/scene.json", &s, &err), EMG_ERR_IO);
    assert_non_null(strstr(err.message, "/nonexistent/emgyro/scene.json: cannot open the scene file: No such file"));
    assert_int_equal(emg_scene_load_file(EMGYRO_SCENES_DIR, &s, &err), EMG_ERR_IO);
    assert_non_null(strstr(err.message, "is a directory"));
    emg_scene_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shipped_scenes_load),
        cmocka_unit_test(test_paper_fig3_values),
        cmocka_unit_test(test_default_is_paper_fig3),
        cmocka_unit_test(test_defaults_and_newtonian),
        cmocka_unit_test(test_bad_inputs),
        cmocka_unit_test(test_file_errors),
        cmocka_unit_test(test_ok_clears_error),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
