/* MuJoCo's model compiler costs O(N^2) for N gyros (docs/mujoco.md,
 * "Cost"), so the MuJoCo engines declare their set-up work
 * (emg_engine.setup_work, 3 N^2 gyro-steps) and the command counts it in
 * the work bound (EMG_RUN_MAX_WORK = 2e10):
 * - the three MuJoCo engines give 3 N^2 exactly, ODE and RK4 none;
 * - `emgyro run` and `compare` with a MuJoCo engine on 100000 gyros
 *   (3e10 > 2e10) are refused with exit 2, naming the engine, the
 *   estimate and the limit, before any work (no output file);
 * - the same scene with RK4 only is not refused (exit 0).
 */
#include "../scenes/cli_proc.h"
#include "mj_fixture.h"

static void test_setup_work_declared(void **state)
{
    (void)state;
    emg_scene scene;
    memset(&scene, 0, sizeof scene);
    scene.gyro_count = 1000;
    const char *mujoco[] = {"mujoco-euler", "mujoco-implicit", "mujoco-rk4"};
    for (int i = 0; i < 3; ++i) {
        const emg_engine *e = mj_engine(mujoco[i]);
        assert_non_null(e->setup_work);
        EMG_ASSERT_NEAR(e->setup_work(&scene), 3e6, 0.0);
    }
    assert_null(mj_engine("rk4")->setup_work);
    const emg_engine *ode = emg_engine_find("ode");
    if (ode) assert_null(ode->setup_work);
}

static void test_command_refuses_before_work(void **state)
{
    (void)state;
    const char *tmp = getenv("TMPDIR");
    char base[256], scene[300], csv[300];
    snprintf(base, sizeof base, "%s/emg-mujoco-setup-XXXXXX", tmp && tmp[0] ? tmp : "/tmp");
    assert_non_null(mkdtemp(base));
    snprintf(scene, sizeof scene, "%s/many.json", base);
    snprintf(csv, sizeof csv, "%s/out.csv", base);
    size_t cap = 200 + 100000 * 160, len = 0;
    char *text = malloc(cap);
    assert_non_null(text);
    len += (size_t)snprintf(text, cap,
                            "{\"name\": \"many\", \"gravity\": 9.81, \"magnetic_field\": [0, 0, 0], \"dt\": 1e-3, "
                            "\"t_end\": 1e-3, \"output_every\": 1, \"gyros\": [\n");
    for (int i = 0; i < 100000; ++i)
        len += (size_t)snprintf(
            text + len, cap - len,
            "%s{\"A\": 1, \"C\": 1.3, \"mass\": 1, \"com_offset\": 0.1, \"fixed_point\": [%d, 0, 0], "
            "\"euler\": [0, 0.5, 0], \"w_body\": [0.5, 0, 100]}\n",
            i ? "," : "", i);
    assert_true(len + 4 < cap);
    snprintf(text + len, cap - len, "]}\n");
    assert_int_equal(write_text(scene, text), 0);
    free(text);

    const char *run_args[] = {"run", scene, "--engine", "mujoco-euler", "--csv", csv, "-q", NULL};
    proc_result r;
    assert_int_equal(proc_run(&r, base, NULL, NULL, run_args), 0);
    assert_int_equal(r.exit_status, 2);
    if (!strstr(r.err,
                "building the models of 100000 gyros is too much work: mujoco-euler alone takes about "
                "3e+10 gyro-steps") ||
        !strstr(r.err, "more than the 2e+10 allowed"))
        fail_msg("stderr: %s", r.err);
    assert_false(file_exists(csv));
    assert_int_equal(dir_count_matching(base, "out.csv"), 0); /* nor a temporary name of it */
    proc_free(&r);

    const char *cmp_args[] = {"compare", scene, "--engines", "rk4,mujoco-rk4", "-q", NULL};
    assert_int_equal(proc_run(&r, base, NULL, NULL, cmp_args), 0);
    assert_int_equal(r.exit_status, 2);
    if (!strstr(r.err, "mujoco-rk4 alone takes about 3e+10 gyro-steps")) fail_msg("stderr: %s", r.err);
    assert_string_equal(r.out, "");
    proc_free(&r);

    /* RK4 has no set-up work: the same 100000 gyros run */
    const char *rk4_args[] = {"run", scene, "--engine", "rk4", "--csv", csv, "-q", NULL};
    assert_int_equal(proc_run(&r, base, NULL, NULL, rk4_args), 0);
    if (r.exit_status != 0) fail_msg("exit %d: %s", r.exit_status, r.err);
    assert_true(file_exists(csv));
    proc_free(&r);
    scratch_remove(base);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_setup_work_declared),
        cmocka_unit_test(test_command_refuses_before_work),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
