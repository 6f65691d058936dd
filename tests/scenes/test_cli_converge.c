/* `emgyro converge` end to end: run as a subprocess, its JSON's observed orders against RK4's order 4 and the
 * averaged predictor's h-independence; the compare and converge tables' columns aligned; failed rows and the
 * exit statuses of both commands. */
#include "cli_test.h"

/* converge --json: rk4's observed order is 4 at every level; averaged is flagged h-independent. */
static void test_converge_json(void **state)
{
    (void)state;
    char path[1024];
    scene_path(path, sizeof path, "lagrange-top");
    proc_result r;
    run_ok(&r,
           (const char *[]){"converge", path, "--engines", "rk4,averaged", "--dt", "8e-3", "--levels", "3", "--t-end",
                            "2", "--json", NULL});
    cJSON *root = parse_json(r.out);
    /* the averaged predictor's error is the same at every h (a closed form): flagged, not an "order 0" */
    assert_true(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(engine_entry(root, "averaged"), "h_independent")));
    const cJSON *e = engine_entry(root, "rk4");
    assert_true(cJSON_IsFalse(cJSON_GetObjectItemCaseSensitive(e, "h_independent")));
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(e, "status")->valuestring, "ok");
    const cJSON *lv = cJSON_GetObjectItemCaseSensitive(e, "levels");
    assert_int_equal(cJSON_GetArraySize(lv), 3);
    assert_true(cJSON_IsNull(cJSON_GetObjectItemCaseSensitive(cJSON_GetArrayItem(lv, 0), "order_axis_world")));
    for (int j = 0; j < 3; ++j) {
        const cJSON *l = cJSON_GetArrayItem(lv, j);
        assert_true(num(l, "h") == 8e-3 / ldexp(1.0, j));
        if (j > 0) {
            double e0 = num(cJSON_GetArrayItem(lv, j - 1), "err_axis_world"), e1 = num(l, "err_axis_world");
            EMG_ASSERT_NEAR(num(l, "order_axis_world"), log2(e0 / e1), 1e-12);
            EMG_ASSERT_IN(num(l, "order_axis_world"), 3.7, 4.3);
            EMG_ASSERT_IN(num(l, "order_w_body"), 3.7, 4.3);
        }
    }
    cJSON_Delete(root);
    proc_free(&r);
}

/* The compare and converge tables: the columns after the engine's name line
 * up with the header whatever the engines' names (ode-quick-accurate,
 * mujoco-implicit are longer than 10 characters). */
static void test_tables_aligned(void **state)
{
    (void)state;
    char path[1024];
    scene_path(path, sizeof path, "lagrange-top");
    proc_result r;
    run_ok(&r, (const char *[]){"compare", path, "--t-end", "0.05", NULL});
    int rows = assert_table_aligned(r.out);
    assert_true(rows >= 2 && rows <= emg_engine_count());
    /* the longest built-in name sets the width: its row was checked */
    const char *longest = "rk4";
    for (int i = 0; i < emg_engine_count(); ++i)
        if (strlen(emg_engine_at(i)->name) > strlen(longest)) longest = emg_engine_at(i)->name;
    char row_start[80];
    snprintf(row_start, sizeof row_start, "\n%s ", longest);
    assert_non_null(strstr(r.out, row_start));
    proc_free(&r);
    run_ok(&r,
           (const char *[]){"converge", path, "--engines", "rk4,averaged", "--dt", "1e-2", "--levels", "2", "--t-end",
                            "0.05", NULL});
    assert_true(assert_table_aligned(r.out) >= 2);
    proc_free(&r);
    if (emg_engine_find("ode-quick-accurate")) {
        run_ok(&r,
               (const char *[]){"converge", path, "--engines", "rk4,ode-quick-accurate", "--dt", "1e-2", "--levels",
                                "2", "--t-end", "0.05", NULL});
        assert_true(assert_table_aligned(r.out) >= 4);
        proc_free(&r);
    }
}

/* A comparison that ran is a result, exit 0, with the failed rows marked in
 * every output: mujoco-euler blows up on paper-fig3 at dt = 1e-3 (near
 * t = 14.6 s). The table gives its errors up to the failure and why, the
 * JSON "status": "failed" and the reason, the plot's CSV names its columns
 * mujoco-euler(failed); --strict makes it exit 1. converge runs the halved
 * steps of a level that failed (at 2e-3 and 1e-3 it blows up, at 5e-4 and
 * 2.5e-4 it runs: an order is observed), and exits 1 when no engine gives
 * an order (levels 2e-3 and 1e-3 only). Before, compare and converge
 * exited 0 in every case and converge dropped the levels after a failure. */
static void test_failed_rows_and_exit_statuses(void **state)
{
    (void)state;
    if (!emg_engine_find("mujoco-euler")) skip();
    char path[1024], png[4096], data[4096];
    scene_path(path, sizeof path, "paper-fig3");
    scratch_file(png, sizeof png, "failed.png");
    scratch_file(data, sizeof data, "failed.csv");
    proc_result r;
    run_ok(&r, (const char *[]){"compare", path, "--engines", "rk4,mujoco-euler", "--t-end", "20", NULL});
    assert_non_null(strstr(r.out, "(errors up to the failure) failed after 1461"));
    proc_free(&r);
    run_ok(&r, (const char *[]){"compare", path, "--engines", "rk4,mujoco-euler", "--t-end", "20", "--json", NULL});
    cJSON *root = parse_json(r.out);
    const cJSON *e = engine_entry(root, "mujoco-euler");
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(e, "status")->valuestring, "failed");
    assert_non_null(strstr(cJSON_GetObjectItemCaseSensitive(e, "reason")->valuestring, "blew up"));
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(engine_entry(root, "rk4"), "status")->valuestring, "ok");
    cJSON_Delete(root);
    proc_free(&r);
    run_ok(&r,
           (const char *[]){"compare", path, "--engines", "rk4,mujoco-euler", "--t-end", "20", "--plot", png, NULL});
    proc_free(&r);
    char *text = proc_slurp(data);
    assert_non_null(text);
    assert_non_null(strstr(text, ",rk4.g0.w_norm,"));
    assert_non_null(strstr(text, ",mujoco-euler(failed).g0.w_norm,"));
    free(text);
    assert_int_equal(
        proc_run(&r, g_scratch, NULL, NULL,
                 (const char *[]){"compare", path, "--engines", "rk4,mujoco-euler", "--t-end", "20", "--strict", NULL}),
        0);
    assert_int_equal(r.exit_status, 1);
    assert_non_null(strstr(r.err, "emgyro compare: --strict: 1 of 2 engines failed or were unavailable"));
    assert_non_null(strstr(r.out, "(errors up to the failure)")); /* the table is still printed */
    proc_free(&r);

    run_ok(&r,
           (const char *[]){"converge", path, "--engines", "mujoco-euler", "--t-end", "20", "--dt", "2e-3", "--levels",
                            "4", "--json", NULL});
    root = parse_json(r.out);
    e = engine_entry(root, "mujoco-euler");
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(e, "status")->valuestring, "failed");
    assert_true(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(e, "has_order")));
    const cJSON *lv = cJSON_GetObjectItemCaseSensitive(e, "levels");
    assert_int_equal(cJSON_GetArraySize(lv), 4);
    for (int j = 0; j < 4; ++j) {
        const cJSON *l = cJSON_GetArrayItem(lv, j);
        assert_true(num(l, "h") == 2e-3 / ldexp(1.0, j));
        assert_string_equal(cJSON_GetObjectItemCaseSensitive(l, "status")->valuestring, j < 2 ? "failed" : "ok");
    }
    const cJSON *l2 = cJSON_GetArrayItem(lv, 2), *l3 = cJSON_GetArrayItem(lv, 3);
    assert_true(cJSON_IsNull(cJSON_GetObjectItemCaseSensitive(l2, "order_axis_world"))); /* level 1 failed */
    EMG_ASSERT_NEAR(num(l3, "order_axis_world"), log2(num(l2, "err_axis_world") / num(l3, "err_axis_world")), 1e-12);
    cJSON_Delete(root);
    proc_free(&r);
    run_ok(&r,
           (const char *[]){"converge", path, "--engines", "mujoco-euler", "--t-end", "20", "--dt", "2e-3", "--levels",
                            "4", NULL});
    assert_non_null(strstr(r.out, "mujoco-euler 0.002                   FAILED: failed after"));
    proc_free(&r);
    assert_int_equal(proc_run(&r, g_scratch, NULL, NULL,
                              (const char *[]){"converge", path, "--engines", "mujoco-euler", "--t-end", "20", "--dt",
                                               "2e-3", "--levels", "4", "--strict", NULL}),
                     0);
    assert_int_equal(r.exit_status, 1);
    assert_non_null(strstr(r.err, "emgyro converge: --strict: 1 of 1 engines failed"));
    proc_free(&r);
    assert_int_equal(proc_run(&r, g_scratch, NULL, NULL,
                              (const char *[]){"converge", path, "--engines", "mujoco-euler", "--t-end", "20", "--dt",
                                               "2e-3", "--levels", "2", NULL}),
                     0);
    assert_int_equal(r.exit_status, 1);
    assert_non_null(strstr(r.err, "emgyro converge: no engine gave an order"));
    proc_free(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_converge_json),
        cmocka_unit_test(test_tables_aligned),
        cmocka_unit_test(test_failed_rows_and_exit_statuses),
    };
    /* EMG_TEST_FILTER=NAME: one test (to repeat it under load) */
    if (getenv("EMG_TEST_FILTER")) cmocka_set_test_filter(getenv("EMG_TEST_FILTER"));
    return cmocka_run_group_tests(tests, setup, teardown);
}
