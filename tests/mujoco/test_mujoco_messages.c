/* MuJoCo's own messages and resets (emg_mujoco_messages_capture,
 * emg_mujoco_step, emg_mujoco_check):
 * - a gyro whose Lorentz torque gives |qacc| > 1e10 makes MuJoCo reset the
 *   mjData at every step: emg_mujoco_check reports each reset (not only
 *   the first), emg_mujoco_step adds MuJoCo's warning text, the handler
 *   installed before the capture still gets every warning; a benign scene
 *   gets no error;
 * - the step-size warning at h Q B l^2 / A = 3 rad per step, none at 0.3
 *   nor on the benign gyro;
 * - a MuJoCo error inside emg_mujoco_step comes back as the step's error
 *   (the process goes on), and the set refuses later steps; an error
 *   outside a step goes to the previous handler, then the fatal function;
 * - the command: `emgyro compare --json` on a scene where mujoco-euler
 *   blows up, in a fresh working folder: stdout is one JSON document
 *   without "WARNING", the row says failed with MuJoCo's text, and no
 *   MUJOCO_LOG.TXT (nothing at all) appears in the folder.
 */
#include "../scenes/cli_proc.h"
#include <cjson/cJSON.h>
#include "mj_fixture.h"

/* ---- handlers installed before the capture (to check the chaining) ---- */

static int g_warnings_before;     /* calls of the earlier warning handler */
static char g_last_warning[512];  /* its last text */
static int g_errors_before;       /* calls of the earlier error handler */
static jmp_buf g_fatal_env;       /* where test_error_outside_a_step's fatal function returns */
static char g_fatal_message[512]; /* what the fatal function got */
static int g_force_error;         /* 1: the earlier mjcb_passive calls mju_error */

static void warning_before(const char *message)
{
    g_warnings_before += 1;
    snprintf(g_last_warning, sizeof g_last_warning, "%s", message);
}

static void error_before(const char *message)
{
    (void)message;
    g_errors_before += 1;
}

static void fatal_for_test(const char *message)
{
    snprintf(g_fatal_message, sizeof g_fatal_message, "%s", message);
    longjmp(g_fatal_env, 1);
}

static void passive_before(const mjModel *m, mjData *d)
{
    (void)m;
    (void)d;
    if (g_force_error) mju_error("emgyro test: a forced MuJoCo error");
}

/* ---- helpers ----------------------------------------------------------- */

/* One gyro: A = 1, C = 1.3 kg m^2, charge `charge` C at l = 1 m, B = 1 T
 * along Z, theta0 = 0.5, w_body = (0.5, 0, 10) rad/s, built into (m, d)
 * with Euler and step h, attached to a new set. The Lorentz torque's rate
 * is Q B l^2 / A = charge [1/s]; its torque about O is of size Q B l^2 |w|. */
typedef struct one_gyro {
    emg_model model;
    mjModel *m;
    mjData *d;
    emg_mujoco_gyros *set;
} one_gyro;

static void one_gyro_make(double charge, double h, one_gyro *g)
{
    emg_model_def def = emg_model_def_default();
    def.A = 1.0;
    def.C = 1.3;
    def.mass = 1.0;
    def.com_offset = 0.1;
    def.charge = charge;
    def.charge_offset = 1.0;
    def.field_world[2] = 1.0;
    assert_int_equal(emg_model_init(&g->model, &def, NULL), EMG_OK);
    emg_mujoco_build_gyro bg;
    memset(&bg, 0, sizeof bg);
    bg.model = &g->model;
    double euler[3] = {0.0, 0.5, 0.0};
    emg_quat_from_euler(euler, bg.state0.q);
    bg.state0.w_body[0] = 0.5;
    bg.state0.w_body[2] = 10.0;
    bg.fixed = 1;
    emg_mujoco_build_def bd = emg_mujoco_build_def_default();
    bd.gyros = &bg;
    bd.gyro_count = 1;
    bd.timestep = h;
    int body = 0;
    emg_error err;
    if (emg_mujoco_build(&bd, &g->m, &g->d, &body, &err) != EMG_OK) fail_msg("build: %s", err.message);
    assert_int_equal(emg_mujoco_gyros_create(g->m, g->d, &g->set, NULL), EMG_OK);
    emg_mujoco_attach_def ad = emg_mujoco_attach_def_default();
    ad.model = &g->model;
    ad.body_id = body;
    if (emg_mujoco_attach(g->set, &ad, NULL, &err) != EMG_OK) fail_msg("attach: %s", err.message);
}

static void one_gyro_free(one_gyro *g)
{
    emg_mujoco_gyros_destroy(g->set);
    mj_deleteData(g->d);
    mj_deleteModel(g->m);
}

#define QACC_TEXT "Nan, Inf or huge value in QACC"

/* ---- tests ------------------------------------------------------------- */

static void test_every_reset_reported(void **state)
{
    (void)state;
    /* Q B l^2 |w| = 1e12 * 10 N m on A = 1: |qacc| ~ 1e13 > MuJoCo's 1e10 */
    one_gyro g;
    one_gyro_make(1e12, 1e-3, &g);
    int before = g_warnings_before;
    emg_error err;
    for (int k = 0; k < 3; ++k) {
        /* MuJoCo's reset left the gyro at rest: spin it again */
        g.d->qvel[0] = 0.5;
        g.d->qvel[2] = 10.0;
        mj_step(g.m, g.d);
        assert_int_equal(emg_mujoco_check(g.set, &err), EMG_ERR_NONFINITE);
        assert_string_equal(err.field, "mujoco");
        if (!strstr(err.message, "MuJoCo reset the simulation (bad qacc at DOF "))
            fail_msg("reset %d: %s", k, err.message);
        /* consumed, so that the next reset is seen (MuJoCo keeps 1 after each) */
        assert_int_equal(g.d->warning[mjWARN_BADQACC].number, 0);
        /* MuJoCo warned again each time, through the chained handler */
        assert_int_equal(g_warnings_before, before + k + 1);
        assert_non_null(strstr(g_last_warning, QACC_TEXT));
    }
    assert_int_equal(emg_mujoco_check(g.set, &err), EMG_OK);
    g.d->qvel[0] = 0.5;
    g.d->qvel[2] = 10.0;
    /* through emg_mujoco_step: MuJoCo's own text in the error, the start time */
    assert_int_equal(emg_mujoco_step(g.set, &err), EMG_ERR_NONFINITE);
    if (!strstr(err.message, "MuJoCo reset the simulation (bad qacc") || !strstr(err.message, "MuJoCo: " QACC_TEXT))
        fail_msg("%s", err.message);
    one_gyro_free(&g);
}

static void test_benign_scene_no_error(void **state)
{
    (void)state;
    /* Q B l^2 / A = 0.05 1/s: h times the rate is 5e-5 */
    one_gyro g;
    one_gyro_make(0.05, 1e-3, &g);
    int before = g_warnings_before;
    emg_error err;
    for (int k = 0; k < 1000; ++k)
        if (emg_mujoco_step(g.set, &err) != EMG_OK) fail_msg("step %d: %s", k, err.message);
    assert_int_equal(g_warnings_before, before);
    EMG_ASSERT_NEAR(g.d->time, 1.0, 1e-9);
    assert_null(emg_mujoco_warning(g.set)); /* h Q B l^2 / A = 5e-5 */
    one_gyro_free(&g);
}

/* h Q B l^2 / A = 1e-3 s x 3000 1/s = 3 rad per step: the step-size
 * warning names the gyro, the rate, the ratio and the step that gives 0.5;
 * at h = 1e-4 s (0.3) there is none. */
static void test_stiff_lorentz_warning(void **state)
{
    (void)state;
    one_gyro g;
    one_gyro_make(3000.0, 1e-4, &g);
    emg_error err;
    for (int k = 0; k < 10; ++k)
        if (emg_mujoco_step(g.set, &err) != EMG_OK) fail_msg("step %d: %s", k, err.message);
    assert_null(emg_mujoco_warning(g.set));
    g.m->opt.timestep = 1e-3;
    if (emg_mujoco_step(g.set, &err) != EMG_OK) fail_msg("step: %s", err.message);
    const char *w = emg_mujoco_warning(g.set);
    assert_non_null(w);
    if (!strstr(w, "gyro 0's Lorentz term") || !strstr(w, "Q B l^2 / A = 3e+03 rad/s") ||
        !strstr(w, "3 rad per step of h = 0.001 s, more than 0.5") || !strstr(w, "use h < 0.000167 s"))
        fail_msg("%s", w);
    one_gyro_free(&g);
}

static void test_error_in_a_step_returns(void **state)
{
    (void)state;
    mjfGeneric saved = mjcb_passive;
    mjcb_passive = passive_before; /* chained by the dispatcher, called first */
    one_gyro g;
    one_gyro_make(0.05, 1e-3, &g);
    emg_error err;
    assert_int_equal(emg_mujoco_step(g.set, &err), EMG_OK);
    g_force_error = 1;
    int errors_before = g_errors_before;
    assert_int_equal(emg_mujoco_step(g.set, &err), EMG_ERR_UNSUPPORTED);
    g_force_error = 0;
    assert_string_equal(err.field, "mujoco");
    if (!strstr(err.message, "MuJoCo error in mj_step at t = 0.001") ||
        !strstr(err.message, "emgyro test: a forced MuJoCo error"))
        fail_msg("%s", err.message);
    assert_int_equal(g_errors_before, errors_before); /* it would not return: not called in a step */
    /* the mjData is in an unknown state: refused from now on */
    assert_int_equal(emg_mujoco_step(g.set, &err), EMG_ERR_UNSUPPORTED);
    assert_non_null(strstr(err.message, "unusable"));
    one_gyro_free(&g);
    assert_ptr_equal(mjcb_passive, passive_before);
    mjcb_passive = saved;
}

static void test_error_outside_a_step(void **state)
{
    (void)state;
    int errors_before = g_errors_before;
    g_fatal_message[0] = '\0';
    if (setjmp(g_fatal_env) == 0) {
        mju_error("emgyro test: an error outside a step");
        fail_msg("mju_error returned");
    }
    assert_string_equal(g_fatal_message, "emgyro test: an error outside a step");
    assert_int_equal(g_errors_before, errors_before + 1);
}

/* The command in a fresh folder: nothing written there, stdout pure JSON. */
static void test_command_stdout_and_folder_clean(void **state)
{
    (void)state;
    const char *tmp = getenv("TMPDIR");
    char base[256];
    snprintf(base, sizeof base, "%s/emg-mujoco-messages-XXXXXX", tmp && tmp[0] ? tmp : "/tmp");
    assert_non_null(mkdtemp(base));
    char work[300], scene[320], log[340];
    snprintf(work, sizeof work, "%s/work", base);
    assert_int_equal(mkdir(work, 0700), 0);
    snprintf(scene, sizeof scene, "%s/lorentz-stiff.json", base);
    /* Q B l^2 / A = 2000 1/s with h = 1 ms: mujoco-euler's w grows about
     * 2.2 times a step and MuJoCo resets it near step 47, long before the
     * first sample (step 200) where the runner would look */
    assert_int_equal(write_text(scene,
                                "{\"name\": \"lorentz-stiff\", \"gravity\": 9.81, \"magnetic_field\": [0, 0, 1],\n"
                                " \"dt\": 1e-3, \"t_end\": 0.2, \"output_every\": 200,\n"
                                " \"gyros\": [{\"A\": 1.0, \"C\": 1.3, \"mass\": 1.0, \"com_offset\": 0.1,\n"
                                "   \"charge\": 2000, \"charge_offset\": 1, \"fixed_point\": [0, 0, 0],\n"
                                "   \"euler\": [0.0, 0.5, 0.0], \"w_body\": [0.5, 0.0, 10.0]}]}\n"),
                     0);
    const char *args[] = {"compare", scene, "--engines", "mujoco-euler,rk4", "--json", "-q", NULL};
    proc_result r;
    assert_int_equal(proc_run(&r, base, work, NULL, args), 0);
    if (r.exit_status != 0) fail_msg("exit %d: %s", r.exit_status, r.err);
    assert_null(strstr(r.out, "WARNING"));
    cJSON *doc = cJSON_Parse(r.out);
    if (!doc) fail_msg("stdout is not JSON: %.300s", r.out);
    cJSON *engines = cJSON_GetObjectItemCaseSensitive(doc, "engines");
    int found = 0;
    cJSON *row;
    cJSON_ArrayForEach(row, engines)
    {
        const char *name = cJSON_GetStringValue(cJSON_GetObjectItemCaseSensitive(row, "engine"));
        if (!name || strcmp(name, "mujoco-euler") != 0) continue;
        found = 1;
        assert_string_equal(cJSON_GetStringValue(cJSON_GetObjectItemCaseSensitive(row, "status")), "failed");
        const char *reason = cJSON_GetStringValue(cJSON_GetObjectItemCaseSensitive(row, "reason"));
        assert_non_null(reason);
        if (!strstr(reason, "MuJoCo reset the simulation (bad qacc") || !strstr(reason, "MuJoCo: " QACC_TEXT))
            fail_msg("reason: %s", reason);
    }
    assert_true(found);
    cJSON_Delete(doc);
    /* the working folder stays empty: no MUJOCO_LOG.TXT, nothing else */
    snprintf(log, sizeof log, "%s/MUJOCO_LOG.TXT", work);
    assert_false(file_exists(log));
    assert_int_equal(dir_count_matching(work, ""), 2); /* "." and ".." */
    proc_free(&r);

    /* run with the CSV on stdout: the failure on stderr, stdout untouched */
    const char *run_args[] = {"run", scene, "--engine", "mujoco-euler", "--csv", "-", "-q", NULL};
    assert_int_equal(proc_run(&r, base, work, NULL, run_args), 0);
    assert_int_equal(r.exit_status, 1);
    assert_null(strstr(r.out, "WARNING"));
    if (!strstr(r.err, "MuJoCo: " QACC_TEXT)) fail_msg("stderr: %s", r.err);
    assert_int_equal(dir_count_matching(work, ""), 2);
    proc_free(&r);
    scratch_remove(base);
}

int main(void)
{
    mju_user_warning = warning_before;
    mju_user_error = error_before;
    emg_mujoco_messages_capture(fatal_for_test);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_reset_reported),  cmocka_unit_test(test_benign_scene_no_error),
        cmocka_unit_test(test_stiff_lorentz_warning), cmocka_unit_test(test_error_in_a_step_returns),
        cmocka_unit_test(test_error_outside_a_step),  cmocka_unit_test(test_command_stdout_and_folder_clean),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
