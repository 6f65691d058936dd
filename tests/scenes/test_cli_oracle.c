/* `emgyro oracle` end to end: run as a subprocess, its numbers against the core (emg_invariants_eval,
 * emg_nutation_eval) bit for bit and against `run`'s sampled theta, a sleeping top's period, and which
 * quantities it flags as conserved against an RK4 run. */
#include "cli_test.h"

static const char *const k_scenes[] = {"paper-fig3", "paper-fig4",     "lagrange-top",  "damped",
                                       "newtonian",  "lorentz-strong", "resonance-3-2", "many-gyros"};
#define SCENE_COUNT ((int)(sizeof k_scenes / sizeof k_scenes[0]))

/* oracle --json: the same numbers as the core, to the last bit; damped
 * gyros get "nutation": null and the reason. */
static void test_oracle_json(void **state)
{
    (void)state;
    for (int i = 0; i < SCENE_COUNT; ++i) {
        char path[1024];
        scene_path(path, sizeof path, k_scenes[i]);
        proc_result r;
        run_ok(&r, (const char *[]){"oracle", path, "--json", NULL});
        cJSON *root = parse_json(r.out);
        emg_scene scene;
        load_scene(k_scenes[i], &scene);
        assert_string_equal(cJSON_GetObjectItemCaseSensitive(root, "scene")->valuestring, scene.name);
        const cJSON *gyros = cJSON_GetObjectItemCaseSensitive(root, "gyros");
        assert_int_equal(cJSON_GetArraySize(gyros), scene.gyro_count);
        for (int g = 0; g < scene.gyro_count; ++g) {
            const cJSON *o = cJSON_GetArrayItem(gyros, g);
            const emg_scene_gyro *gy = &scene.gyros[g];
            emg_invariants inv;
            emg_invariants_eval(&gy->model, &gy->state0, &inv);
            assert_true(num(o, "energy") == inv.energy);
            assert_true(num(o, "axial_momentum") == inv.axial_momentum);
            assert_true(num(o, "p_psi") == inv.p_psi);
            emg_nutation nut;
            emg_status st = emg_nutation_eval(&gy->model, &gy->state0, &nut, NULL);
            const cJSON *n = cJSON_GetObjectItemCaseSensitive(o, "nutation");
            int damped = gy->model.def.I1 != 0.0 || gy->model.def.I3 != 0.0 || gy->model.def.tau3 != 0.0;
            if (damped) {
                assert_int_not_equal(st, EMG_OK);
                assert_true(cJSON_IsNull(n));
                assert_non_null(
                    strstr(cJSON_GetObjectItemCaseSensitive(o, "nutation_unavailable")->valuestring, "undamped"));
            } else {
                assert_int_equal(st, EMG_OK);
                assert_true(num(n, "theta_min") == nut.theta_min);
                assert_true(num(n, "theta_max") == nut.theta_max);
                assert_true(num(n, "period") == nut.period);
                assert_true(num(n, "small_nutation_period") == nut.small_nutation_period);
                assert_true(cJSON_IsBool(cJSON_GetObjectItemCaseSensitive(n, "theta_constant")));
            }
        }
        cJSON_Delete(root);
        proc_free(&r);
        emg_scene_free(&scene);
    }
}

/* `emgyro oracle` and `emgyro run --engine rk4` agree on the nutation
 * bounds of every undamped gyro of every shipped scene: the extremes of
 * theta sampled every step over at least three periods lie within the
 * sampling bound (theta_max - theta_min) (pi h / T)^2 (+ 1e-7 for RK4) of
 * the exact bounds. */
static void test_oracle_agrees_with_run(void **state)
{
    (void)state;
    int checked = 0;
    for (int i = 0; i < SCENE_COUNT; ++i) {
        char path[1024];
        scene_path(path, sizeof path, k_scenes[i]);
        proc_result r;
        run_ok(&r, (const char *[]){"oracle", path, "--json", NULL});
        cJSON *root = parse_json(r.out);
        proc_free(&r);
        emg_scene scene;
        load_scene(k_scenes[i], &scene);
        const cJSON *gyros = cJSON_GetObjectItemCaseSensitive(root, "gyros");
        double t_run = 0.0;
        for (int g = 0; g < scene.gyro_count; ++g) {
            const cJSON *n = cJSON_GetObjectItemCaseSensitive(cJSON_GetArrayItem(gyros, g), "nutation");
            if (cJSON_IsObject(n)) t_run = fmax(t_run, 3.2 * num(n, "period"));
        }
        if (t_run == 0.0) {
            cJSON_Delete(root);
            emg_scene_free(&scene);
            continue;
        }
        char t_text[64];
        snprintf(t_text, sizeof t_text, "%.17g", t_run);
        run_ok(&r, (const char *[]){"run", path, "--engine", "rk4", "--every", "1", "--t-end", t_text, NULL});
        csv c;
        csv_parse(r.out, &c);
        proc_free(&r);
        int G = scene.gyro_count;
        for (int g = 0; g < G; ++g) {
            const cJSON *n = cJSON_GetObjectItemCaseSensitive(cJSON_GetArrayItem(gyros, g), "nutation");
            if (!cJSON_IsObject(n)) continue;
            double lo = INFINITY, hi = -INFINITY;
            for (int row = g; row < c.rows; row += G) {
                lo = fmin(lo, c.v[row][6]);
                hi = fmax(hi, c.v[row][6]);
            }
            double tmin = num(n, "theta_min"), tmax = num(n, "theta_max"), T = num(n, "period");
            double x = 3.14159265358979323846 * scene.dt / T;
            double tol = (tmax - tmin) * x * x + 1e-7;
            if (!(fabs(lo - tmin) <= tol && fabs(hi - tmax) <= tol))
                fail_msg("%s gyro %d: run theta in [%.17g, %.17g], oracle [%.17g, %.17g], tolerance %.3g", k_scenes[i],
                         g, lo, hi, tmin, tmax, tol);
            ++checked;
        }
        free(c.v);
        cJSON_Delete(root);
        emg_scene_free(&scene);
    }
    /* lagrange-top, newtonian, lorentz-strong, resonance-3-2, 4 of many-gyros */
    assert_int_equal(checked, 8);
}

/* A sleeping top (theta = 0, spin only, paper-fig3's body without
 * damping): theta is constant, so `oracle` reports the period as 0 (it
 * printed the small-nutation period, 0.0484 s, as the period while --help
 * said "0 if theta is constant") and the small-nutation period apart:
 * 2 pi A / sqrt((C wz - Q B l^2)^2 - 4 A k) = 0.04835641 s (the axis'
 * two precession rates differ by that root over A), in the text and in
 * --json ("theta_constant": true). */
static void test_oracle_sleeping_top(void **state)
{
    (void)state;
    char path[4096];
    scratch_file(path, sizeof path, "sleeping.json");
    assert_int_equal(write_text(path,
                                "{\"gravity\": 9.81, \"magnetic_field\": [0, 0, 0.05], \"gyros\": [{\"A\": 1, "
                                "\"C\": 1.3, \"mass\": 1, \"com_offset\": 0.1, \"charge\": 100, "
                                "\"charge_offset\": 0.1, \"euler\": [0, 0, 0], \"w_body\": [0, 0, 100]}]}"),
                     0);
    const double k = 1.0 * 9.81 * 0.1, q = 100.0 * 0.05 * 0.01, cwz = 1.3 * 100.0;
    const double expected = 2.0 * EMG_PI / sqrt((cwz - q) * (cwz - q) - 4.0 * k);
    proc_result r;
    run_ok(&r, (const char *[]){"oracle", path, NULL});
    assert_non_null(strstr(r.out, "  period          0 s (theta is constant)\n"));
    const char *sp = strstr(r.out, "  small_nutation_period  ");
    assert_non_null(sp);
    EMG_ASSERT_NEAR(strtod(sp + strlen("  small_nutation_period  "), NULL), expected, 1e-12 * expected);
    proc_free(&r);
    run_ok(&r, (const char *[]){"oracle", path, "--json", NULL});
    cJSON *root = parse_json(r.out);
    const cJSON *n = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(root, "gyros"), 0), "nutation");
    assert_true(num(n, "period") == 0.0 && num(n, "theta_min") == 0.0 && num(n, "theta_max") == 0.0);
    assert_true(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(n, "theta_constant")));
    EMG_ASSERT_NEAR(num(n, "small_nutation_period"), expected, 1e-12 * expected);
    cJSON_Delete(root);
    proc_free(&r);
}

/* `oracle` says which quantities are first integrals, and it is right:
 * with the lorentz-strong top's field tilted (B = (0.6, 0, 0.8) T) p_psi
 * is flagged and does move in an RK4 run (by more than 1e-3 kg m^2/s in
 * 1 s), while the energy and C wz stay conserved (flagged so) to 1e-7;
 * with the shipped vertical field all three are flagged conserved. */
static void test_oracle_conservation_notes(void **state)
{
    (void)state;
    char vertical[1024], tilted[4096];
    scene_path(vertical, sizeof vertical, "lorentz-strong");
    scratch_file(tilted, sizeof tilted, "tilted.json");
    char *text = proc_slurp(vertical);
    char *field = strstr(text, "[0, 0, 1.0]");
    assert_non_null(field);
    /* NOLINTNEXTLINE(bugprone-not-null-terminated-result): overwrites 11 characters inside the text */
    memcpy(field, "[0.6,0,0.8]", 11);
    assert_int_equal(write_text(tilted, text), 0);
    free(text);
    const char *const paths[] = {vertical, tilted};
    for (int k = 0; k < 2; ++k) {
        proc_result r;
        run_ok(&r, (const char *[]){"oracle", paths[k], "--json", NULL});
        cJSON *root = parse_json(r.out);
        const cJSON *g0 = cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(root, "gyros"), 0);
        const cJSON *c = cJSON_GetObjectItemCaseSensitive(g0, "conserved");
        assert_true(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(c, "energy")));
        assert_true(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(c, "axial_momentum")));
        assert_int_equal(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(c, "p_psi")), k == 0);
        const cJSON *note = cJSON_GetObjectItemCaseSensitive(g0, "p_psi_note");
        if (k == 1) assert_non_null(strstr(note->valuestring, "not conserved: the field is not vertical"));
        else assert_null(note);
        cJSON_Delete(root);
        proc_free(&r);
        run_ok(&r, (const char *[]){"oracle", paths[k], NULL});
        assert_int_equal(strstr(r.out, "p_psi") && strstr(strstr(r.out, "p_psi"), "not conserved") != NULL, k == 1);
        proc_free(&r);
        /* the truth: the invariants along an RK4 run of 1 s */
        run_ok(&r, (const char *[]){"run", paths[k], "--t-end", "1", "--dt", "1e-4", NULL});
        csv c_rows;
        csv_parse(r.out, &c_rows);
        double d_energy = 0.0, d_axial = 0.0, d_p_psi = 0.0;
        for (int i = 1; i < c_rows.rows; ++i) {
            d_energy = fmax(d_energy, fabs(c_rows.v[i][8] - c_rows.v[0][8]));
            d_axial = fmax(d_axial, fabs(c_rows.v[i][9] - c_rows.v[0][9]));
            d_p_psi = fmax(d_p_psi, fabs(c_rows.v[i][10] - c_rows.v[0][10]));
        }
        free(c_rows.v);
        proc_free(&r);
        assert_true(d_energy < 1e-7 && d_axial < 1e-7);
        if (k == 0) assert_true(d_p_psi < 1e-7);
        else assert_true(d_p_psi > 1e-3);
    }
}

/* Write the characters of `text` over dst's (no terminator: dst goes on). */
static void overwrite(char *dst, const char *text)
{
    for (size_t k = 0; text[k]; ++k) dst[k] = text[k];
}

/* A scene by name from any folder: the shipped scenes beside the command
 * (<build>/share/emgyro/scenes, as an install's <prefix>/share/emgyro/scenes),
 * $EMGYRO_SCENES before them, a file of the current folder before both; a
 * name found nowhere says where it was looked for (exit 2); an output over
 * the scene found by name is refused as over any input. */
static void test_scene_by_name(void **state)
{
    (void)state;
    char path[512], dir_a[512], dir_b[512], mine[600], here[600];
    scene_path(path, sizeof path, "lagrange-top");
    proc_result by_path, by_name;
    run_ok(&by_path, (const char *const[]){"oracle", path, "--json", NULL});
    assert_int_equal(
        proc_run(&by_name, g_scratch, g_scratch, NULL, (const char *const[]){"oracle", "lagrange-top", "--json", NULL}),
        0);
    if (by_name.exit_status != 0) fail_msg("oracle lagrange-top: exit %d: %s", by_name.exit_status, by_name.err);
    assert_string_equal(by_name.out, by_path.out);
    /* $EMGYRO_SCENES: the first of its folders that has the name; its copy of lagrange-top wins over the shipped one */
    scratch_file(dir_a, sizeof dir_a, "a");
    scratch_file(dir_b, sizeof dir_b, "b");
    assert_int_equal(mkdir(dir_a, 0700), 0);
    assert_int_equal(mkdir(dir_b, 0700), 0);
    char *text = proc_slurp(path);
    assert_non_null(text);
    char *renamed = strstr(text, "\"lagrange-top\"");
    assert_non_null(renamed);
    overwrite(renamed, "\"my-top-12345\"");
    snprintf(mine, sizeof mine, "%s/lagrange-top.json", dir_b);
    assert_int_equal(write_text(mine, text), 0);
    char list[1100];
    snprintf(list, sizeof list, "%s::%s", dir_a, dir_b);
    setenv("EMGYRO_SCENES", list, 1);
    proc_result from_env;
    assert_int_equal(
        proc_run(&from_env, g_scratch, g_scratch, NULL, (const char *const[]){"oracle", "lagrange-top", NULL}), 0);
    if (from_env.exit_status != 0) fail_msg("EMGYRO_SCENES=%s: exit %d: %s", list, from_env.exit_status, from_env.err);
    assert_non_null(strstr(from_env.out, "scene my-top-12345"));
    /* a file of the current folder comes first */
    overwrite(renamed, "\"cwd-top-1234\"");
    snprintf(here, sizeof here, "%s/lagrange-top", g_scratch);
    assert_int_equal(write_text(here, text), 0);
    proc_result from_cwd;
    assert_int_equal(
        proc_run(&from_cwd, g_scratch, g_scratch, NULL, (const char *const[]){"oracle", "lagrange-top", NULL}), 0);
    assert_non_null(strstr(from_cwd.out, "scene cwd-top-1234"));
    remove(here);
    /* found nowhere */
    proc_result missing;
    assert_int_equal(
        proc_run(&missing, g_scratch, g_scratch, NULL, (const char *const[]){"oracle", "no-such-scene", NULL}), 0);
    assert_int_equal(missing.exit_status, 2);
    assert_non_null(strstr(missing.err, "no scene \"no-such-scene\" (nor no-such-scene.json) in the current folder"));
    assert_non_null(strstr(missing.err, list));
    unsetenv("EMGYRO_SCENES");
    /* the scene found by name is an input: writing the CSV over it is refused, the file kept */
    char shipped[1200];
    snprintf(shipped, sizeof shipped, "%s/../share/emgyro/scenes/lagrange-top.json", EMGYRO_CLI_DIR);
    char *before = proc_slurp(shipped);
    assert_non_null(before);
    proc_result over;
    assert_int_equal(proc_run(&over, g_scratch, g_scratch, NULL,
                              (const char *const[]){"run", "lagrange-top", "--t-end", "0.01", "--csv", shipped, NULL}),
                     0);
    assert_int_equal(over.exit_status, 2);
    assert_non_null(strstr(over.err, "is the same file as the input"));
    char *after = proc_slurp(shipped);
    assert_string_equal(after, before);
    free(before);
    free(after);
    free(text);
    proc_free(&by_path);
    proc_free(&by_name);
    proc_free(&from_env);
    proc_free(&from_cwd);
    proc_free(&missing);
    proc_free(&over);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_oracle_json),
        cmocka_unit_test(test_oracle_agrees_with_run),
        cmocka_unit_test(test_oracle_conservation_notes),
        cmocka_unit_test(test_oracle_sleeping_top),
        cmocka_unit_test(test_scene_by_name),
    };
    /* EMG_TEST_FILTER=NAME: one test (to repeat it under load) */
    if (getenv("EMG_TEST_FILTER")) cmocka_set_test_filter(getenv("EMG_TEST_FILTER"));
    return cmocka_run_group_tests(tests, setup, teardown);
}
