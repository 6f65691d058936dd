/* `emgyro compare` end to end (and the default command, a comparison of paper-fig3): run as a subprocess, its
 * JSON checked against the reference's convergence and RK4's order 4, the per-gyro errors, an engine's refusal
 * and warning rows, and the plot with and without gnuplot. */
#include "cli_test.h"

/* compare --ref rk4 --json: the reference converged at h = dt/2^k with a
 * change below 1e-10, and rk4's errors at dt and dt/2 fall by 2^4 (order 4). */
static void test_compare_json(void **state)
{
    (void)state;
    char path[1024];
    scene_path(path, sizeof path, "lagrange-top");
    double err_axis[2], err_w[2];
    static const char *const dts[2] = {"4e-3", "2e-3"};
    for (int i = 0; i < 2; ++i) {
        proc_result r;
        run_ok(&r,
               (const char *[]){"compare", path, "--engines", "rk4", "--dt", dts[i], "--t-end", "2", "--every", "5",
                                "--ref", "rk4", "--json", NULL});
        cJSON *root = parse_json(r.out);
        const cJSON *ref = cJSON_GetObjectItemCaseSensitive(root, "reference");
        assert_true(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(ref, "converged")));
        assert_true(num(ref, "change_on_halving") < 1e-10);
        assert_true(num(ref, "h") == strtod(dts[i], NULL) / ldexp(1.0, (int)num(ref, "halvings")));
        const cJSON *e = engine_entry(root, "rk4");
        assert_string_equal(cJSON_GetObjectItemCaseSensitive(e, "status")->valuestring, "ok");
        assert_true(num(e, "steps") == floor(2.0 / strtod(dts[i], NULL) + 0.5));
        const cJSON *me = cJSON_GetObjectItemCaseSensitive(e, "max_error");
        err_axis[i] = num(me, "axis_world");
        err_w[i] = num(me, "w_body");
        assert_true(err_axis[i] > 0.0);
        assert_true(num(me, "theta") <= err_axis[i] * 1.0000001);
        /* undamped: drift against the reference is tiny */
        const cJSON *d = cJSON_GetObjectItemCaseSensitive(e, "max_invariant_drift");
        assert_true(num(d, "energy") >= 0.0);
        assert_true(num(d, "axial_momentum") < 1e-9);
        cJSON_Delete(root);
        proc_free(&r);
    }
    EMG_ASSERT_IN(log2(err_axis[0] / err_axis[1]), 3.7, 4.3);
    EMG_ASSERT_IN(log2(err_w[0] / err_w[1]), 3.7, 4.3);
}

/* An engine that refuses the scene gets a row saying why; the others run.
 * The averaged predictor refuses C == A (model.h). */
static void test_compare_engine_refuses(void **state)
{
    (void)state;
    if (!emg_engine_find("averaged")) skip();
    char path[4096];
    scratch_file(path, sizeof path, "sphere.json");
    assert_int_equal(write_text(path,
                                "{\"dt\": 1e-3, \"t_end\": 0.2, \"gyros\": [{\"A\": 1, \"C\": 1, \"mass\": 1, "
                                "\"com_offset\": 0.1, \"euler\": [0, 0.5, 0], \"w_body\": [0, 0, 10]}]}"),
                     0);
    proc_result r;
    run_ok(&r, (const char *[]){"compare", path, "--engines", "averaged,rk4", "--json", NULL});
    cJSON *root = parse_json(r.out);
    const cJSON *a = engine_entry(root, "averaged");
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(a, "status")->valuestring, "unavailable");
    assert_true(strlen(cJSON_GetObjectItemCaseSensitive(a, "reason")->valuestring) > 10);
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(engine_entry(root, "rk4"), "status")->valuestring, "ok");
    cJSON_Delete(root);
    proc_free(&r);
    /* the table says so too */
    run_ok(&r, (const char *[]){"compare", path, "--engines", "averaged,rk4", NULL});
    assert_non_null(strstr(r.out, "averaged   cannot run this scene: "));
    assert_non_null(strstr(r.out, "\nrk4        "));
    proc_free(&r);
}

/* --plot: a PNG and its data CSV (no temporary files left); without
 * gnuplot on PATH it says so, still writes the CSV and writes no PNG. */
static void test_compare_plot(void **state)
{
    (void)state;
    char path[1024], png[4096], data[4096];
    scene_path(path, sizeof path, "lagrange-top");
    scratch_file(png, sizeof png, "plot.png");
    scratch_file(data, sizeof data, "plot.csv");
    proc_result r;
    run_ok(&r, (const char *[]){"compare", path, "--engines", "rk4", "--t-end", "0.5", "--plot", png, NULL});
    assert_non_null(strstr(r.out, "plot: "));
    proc_free(&r);
    char *bytes = proc_slurp(png);
    assert_memory_equal(bytes, "\x89PNG", 4);
    free(bytes);
    char *text = proc_slurp(data);
    const char *header = "t,reference.g0.w_norm,reference.g0.theta,reference.g0.psi,reference.g0.err_axis,"
                         "rk4.g0.w_norm,rk4.g0.theta,rk4.g0.psi,rk4.g0.err_axis\n";
    assert_true(strncmp(text, header, strlen(header)) == 0);
    int lines = 0;
    for (const char *p = text; *p; ++p) lines += *p == '\n';
    assert_int_equal(lines, 1 + 500 / 10 + 1);
    /* first data row: t = 0, |w| = |w0| = sqrt(0.5^2 + 20^2), reference error 0 */
    double v[9];
    const char *p = text + strlen(header);
    for (int k = 0; k < 9; ++k) {
        char *end;
        v[k] = strtod(p, &end);
        p = end + 1;
    }
    assert_true(v[0] == 0.0);
    EMG_ASSERT_NEAR(v[1], sqrt(0.25 + 400.0), 1e-12);
    assert_true(v[4] == 0.0 && v[8] == 0.0);
    free(text);
    assert_int_equal(dir_count_matching(g_scratch, ".tmp-"), 0);
    remove(png);
    remove(data);

    /* no gnuplot on PATH */
    assert_int_equal(
        proc_run(&r, g_scratch, NULL, "/nonexistent-emgyro-path",
                 (const char *[]){"compare", path, "--engines", "rk4", "--t-end", "0.5", "--plot", png, NULL}),
        0);
    /* a plot asked for and not drawn: exit 1, and stdout says only the CSV was written */
    assert_int_equal(r.exit_status, 1);
    assert_non_null(strstr(r.err, "gnuplot is not installed"));
    assert_non_null(strstr(r.out, "not drawn; wrote only"));
    assert_true(file_exists(data));
    assert_false(file_exists(png));
    assert_int_equal(dir_count_matching(g_scratch, ".tmp-"), 0);
    proc_free(&r);
    remove(data);
}

/* An engine that fails before its first sample still shows its warning
 * under its row: ODE at h Q B l^2 / A = 9 (charge 180 C at 1 m, B = 1 T,
 * A = 1 kg m^2, h = 0.05 s) blows up within 10 steps, and the warning says
 * why (the step is too large for the Lorentz term) and the step to use,
 * h < A / (Q B l^2) = 0.00556 s. */
static void test_failed_row_keeps_its_warning(void **state)
{
    (void)state;
    char path[1024];
    scratch_file(path, sizeof path, "stiff.json");
    assert_int_equal(write_text(path,
                                "{\"name\": \"stiff\", \"gravity\": 9.81, \"magnetic_field\": [0, 0, 1], "
                                "\"dt\": 0.05, \"t_end\": 1, \"gyros\": [{\"A\": 1, \"C\": 1.3, "
                                "\"mass\": 1, \"com_offset\": 0.4, \"charge\": 180, \"charge_offset\": 1, "
                                "\"euler\": [0, 0.7, 0], \"w_body\": [0, 0.5, 20]}]}\n"),
                     0);
    proc_result r;
    run_ok(&r, (const char *[]){"compare", path, "--engines", "rk4,ode", NULL});
    const char *row = strstr(r.out, "\node ");
    assert_non_null(row);
    assert_non_null(strstr(row, "failed after"));
    const char *warning = strstr(row, "warning: ode: ");
    if (!warning) fail_msg("no warning under the failed ode row:\n%s", r.out);
    assert_non_null(strstr(warning, "too large for a Lorentz term: h |Q B l^2| / A up to 9 > 1"));
    assert_non_null(strstr(warning, "use h < 0.00556 s"));
    proc_free(&r);
}

/* compare --json on many-gyros (ode, 2 s), per gyro: the axis error is the largest over the samples, so it is
 * at least the largest theta error (the angle between two axes is at least the difference of their polar
 * angles; a last-sample axis error falls below it here, measured 0.0050 < 0.0060 rad for gyro 0), and the
 * merged error is the largest of the gyros'. The DOP853 reference (the default, rtol = 1e-13) takes 792
 * steps for the four gyros with 1 rejected, recorded: within 2 % and exactly. */
static void test_compare_per_gyro_errors_and_reference_cost(void **state)
{
    (void)state;
    if (!emg_engine_find("ode")) skip();
    char path[1024];
    scene_path(path, sizeof path, "many-gyros");
    proc_result r;
    run_ok(&r, (const char *[]){"compare", path, "--engines", "ode", "--t-end", "2", "--json", NULL});
    cJSON *root = parse_json(r.out);
    const cJSON *ref = cJSON_GetObjectItemCaseSensitive(root, "reference");
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(ref, "engine")->valuestring, "dop853");
    EMG_ASSERT_IN(num(ref, "steps"), 0.98 * 792, 1.02 * 792);
    EMG_ASSERT_NEAR(num(ref, "rejected"), 1.0, 0.0);
    const cJSON *e = engine_entry(root, "ode");
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(e, "status")->valuestring, "ok");
    const cJSON *pg = cJSON_GetObjectItemCaseSensitive(e, "per_gyro");
    assert_int_equal(cJSON_GetArraySize(pg), 4);
    double largest = 0.0;
    for (const cJSON *g = pg->child; g; g = g->next) {
        const cJSON *me = cJSON_GetObjectItemCaseSensitive(g, "max_error");
        double axis = num(me, "axis_world"), theta = num(me, "theta");
        print_message("gyro %g: axis error %.6e, theta error %.6e\n", num(g, "gyro"), axis, theta);
        assert_true(theta > 1e-4);
        EMG_ASSERT_IN(theta, 0.0, axis * (1.0 + 1e-12));
        largest = fmax(largest, axis);
    }
    EMG_ASSERT_NEAR(num(cJSON_GetObjectItemCaseSensitive(e, "max_error"), "axis_world"), largest, 0.0);
    cJSON_Delete(root);
    proc_free(&r);
}

/* `emgyro` with no arguments, in an empty folder: the paper-fig3
 * comparison table, and emgyro-default.png written there and announced. */
static void test_default_command(void **state)
{
    (void)state;
    char dir[1024], png[4096];
    scratch_file(dir, sizeof dir, "default");
    assert_int_equal(mkdir(dir, 0700), 0);
    snprintf(png, sizeof png, "%s/emgyro-default.png", dir);
    proc_result r;
    assert_int_equal(proc_run(&r, g_scratch, dir, NULL, (const char *[]){NULL}), 0);
    if (r.exit_status != 0) fail_msg("emgyro exited %d: %s", r.exit_status, r.err);
    assert_non_null(strstr(r.out, "scene paper-fig3: 1 gyro"));
    assert_non_null(strstr(r.out, "reference: DOP853 (rtol = atol = 1e-13, "));
    assert_non_null(strstr(r.out, "\nrk4        "));
    assert_true(assert_table_aligned(r.out) >= 2);
    assert_non_null(strstr(r.out, "wrote emgyro-default.png"));
    char *bytes = proc_slurp(png);
    assert_memory_equal(bytes, "\x89PNG", 4);
    free(bytes);
    /* rk4's row: its axis error is far below the averaged predictor's O(eps)
     * (eps ~ 5e-3 here, RK4 at h = 1e-3 ~ 1e-5) */
    const char *row = strstr(r.out, "\nrk4        ");
    double e_rk4 = strtod(row + 12, NULL);
    assert_true(e_rk4 > 0.0);
    const char *avg = strstr(r.out, "\naveraged   ");
    if (avg && avg[12] >= '0' && avg[12] <= '9') assert_true(e_rk4 < 1e-2 * strtod(avg + 12, NULL));
    proc_free(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_compare_json),
        cmocka_unit_test(test_compare_engine_refuses),
        cmocka_unit_test(test_compare_plot),
        cmocka_unit_test(test_default_command),
        cmocka_unit_test(test_compare_per_gyro_errors_and_reference_cost),
        cmocka_unit_test(test_failed_row_keeps_its_warning),
    };
    /* EMG_TEST_FILTER=NAME: one test (to repeat it under load) */
    if (getenv("EMG_TEST_FILTER")) cmocka_set_test_filter(getenv("EMG_TEST_FILTER"));
    return cmocka_run_group_tests(tests, setup, teardown);
}
