/* `emgyro run` end to end (and what every command shares: --version, --help, the error paths): run as a
 * subprocess, its CSV and JSON outputs checked against the core (initial state, emg_invariants_eval, the
 * closed-form axial spin), every error path checked for its exit status and message, an interrupted run
 * leaving no file. */
#include "cli_test.h"

static void test_version_and_help(void **state)
{
    (void)state;
    proc_result r;
    run_ok(&r, (const char *[]){"--version", NULL});
    char expected[64];
    snprintf(expected, sizeof expected, "emgyro %s\n", emg_version());
    assert_string_equal(r.out, expected);
    proc_free(&r);
    static const char *const cmds[] = {"run", "compare", "converge", "oracle"};
    for (int i = 0; i < 4; ++i) {
        run_ok(&r, (const char *[]){cmds[i], "--help", NULL});
        char usage[64];
        snprintf(usage, sizeof usage, "usage: emgyro %s SCENE", cmds[i]);
        assert_non_null(strstr(r.out, usage));
        proc_free(&r);
    }
    run_ok(&r, (const char *[]){"--help", NULL});
    assert_non_null(strstr(r.out, "usage: emgyro [COMMAND]"));
    /* every built-in engine is listed */
    for (int i = 0; i < emg_engine_count(); ++i) assert_non_null(strstr(r.out, emg_engine_at(i)->name));
    /* compare's reference is DOP853 unless --ref rk4 asks for RK4 halved (its JSON says "dop853":
     * scenes_cli_compare), and no engine is it: the help says so, and no engine's line calls itself the reference */
    assert_non_null(strstr(r.out, "compare SCENE   every engine against one reference (DOP853 by default)"));
    for (int i = 0; i < emg_engine_count(); ++i)
        if (strstr(emg_engine_at(i)->description, "reference"))
            fail_msg("engine %s is described as the reference: %s", emg_engine_at(i)->name,
                     emg_engine_at(i)->description);
    proc_free(&r);
}

/* lagrange-top through rk4: header, row count, row 0 = the scene's initial
 * state, invariants = emg_invariants_eval of each row's state, psi and phi
 * continuous; stdout and --csv give the same bytes. */
static void test_run_csv(void **state)
{
    (void)state;
    char path[1024], out_csv[4096];
    scene_path(path, sizeof path, "lagrange-top");
    scratch_file(out_csv, sizeof out_csv, "lagrange.csv");
    proc_result r;
    run_ok(&r, (const char *[]){"run", path, "--engine", "rk4", "--csv", out_csv, NULL});
    assert_string_equal(r.out, "");
    proc_free(&r);
    char *text = proc_slurp(out_csv);
    csv c;
    csv_parse(text, &c);
    emg_scene scene;
    load_scene("lagrange-top", &scene);
    long steps = (long)floor(scene.t_end / scene.dt + 0.5);
    assert_int_equal(c.rows, steps / scene.output_every + 1);
    /* row 0: exactly the initial state and its invariants */
    const emg_state *s0 = &scene.gyros[0].state0;
    emg_invariants inv0;
    emg_invariants_eval(&scene.gyros[0].model, s0, &inv0);
    assert_true(c.v[0][0] == 0.0 && c.v[0][1] == 0.0);
    for (int k = 0; k < 3; ++k) assert_true(c.v[0][2 + k] == s0->w_body[k]);
    for (int k = 0; k < 3; ++k) EMG_ASSERT_NEAR(c.v[0][5 + k], scene.gyros[0].euler0[k], 1e-15);
    assert_true(c.v[0][8] == inv0.energy);
    assert_true(c.v[0][9] == inv0.axial_momentum);
    assert_true(c.v[0][10] == inv0.p_psi);
    for (int i = 1; i < c.rows; ++i) {
        EMG_ASSERT_NEAR(c.v[i][0], (double)i * scene.output_every * scene.dt, 1e-12);
        /* the row's invariants are emg_invariants_eval of the row's state */
        emg_state s;
        assert_int_equal(emg_state_from_euler(&s, c.v[i][0], &c.v[i][5], &c.v[i][2], NULL), EMG_OK);
        emg_invariants inv;
        emg_invariants_eval(&scene.gyros[0].model, &s, &inv);
        EMG_ASSERT_NEAR(c.v[i][8], inv.energy, 1e-12 * fabs(inv.energy));
        EMG_ASSERT_NEAR(c.v[i][9], inv.axial_momentum, 1e-12 * fabs(inv.axial_momentum));
        EMG_ASSERT_NEAR(c.v[i][10], inv.p_psi, 1e-12 * fabs(inv.p_psi));
        /* continuous angles: steps far below pi per 0.01 s */
        assert_true(fabs(c.v[i][5] - c.v[i - 1][5]) < 0.5);
        assert_true(fabs(c.v[i][7] - c.v[i - 1][7]) < 0.5);
    }
    /* unwrapped: phi turns at about wz = 20 rad/s for 10 s, far past pi */
    EMG_ASSERT_NEAR(c.v[c.rows - 1][7], 20.0 * scene.t_end, 0.1 * 20.0 * scene.t_end);
    /* without damping the invariants stay at row 0's (RK4 at h = 1e-3) */
    for (int i = 0; i < c.rows; ++i) EMG_ASSERT_NEAR(c.v[i][8], inv0.energy, 1e-6 * fabs(inv0.energy));

    run_ok(&r, (const char *[]){"run", path, NULL});
    assert_string_equal(r.out, text);
    proc_free(&r);
    free(text);
    free(c.v);
    emg_scene_free(&scene);
}

/* many-gyros with --dt, --t-end, --every: one row per gyro per sample, gyro
 * column in order, row 0 of each gyro its own initial state. */
static void test_run_many_gyros(void **state)
{
    (void)state;
    char path[1024];
    scene_path(path, sizeof path, "many-gyros");
    proc_result r;
    run_ok(&r, (const char *[]){"run", path, "--dt", "2e-3", "--t-end", "0.5", "--every", "25", NULL});
    csv c;
    csv_parse(r.out, &c);
    emg_scene scene;
    load_scene("many-gyros", &scene);
    int G = scene.gyro_count;
    assert_int_equal(G, 4);
    assert_int_equal(c.rows, G * (250 / 25 + 1));
    for (int i = 0; i < c.rows; ++i) {
        assert_true(c.v[i][1] == (double)(i % G));
        EMG_ASSERT_NEAR(c.v[i][0], (double)(i / G) * 25 * 2e-3, 1e-15);
    }
    for (int g = 0; g < G; ++g)
        for (int k = 0; k < 3; ++k) assert_true(c.v[g][2 + k] == scene.gyros[g].state0.w_body[k]);
    free(c.v);
    proc_free(&r);
    emg_scene_free(&scene);
}

/* paper-fig3/4 through rk4: wz(300) is the closed form of the axial
 * equation C wz' = -I3 wz + tau3 (paper 3.4), and |w| reaches about 112
 * and 140 as in the paper's figures. */
static void test_run_paper_spin(void **state)
{
    (void)state;
    static const char *const names[2] = {"paper-fig3", "paper-fig4"};
    static const double w_end[2] = {112.0, 140.0};
    for (int i = 0; i < 2; ++i) {
        char path[1024];
        scene_path(path, sizeof path, names[i]);
        proc_result r;
        run_ok(&r, (const char *[]){"run", path, "--every", "100000", NULL});
        csv c;
        csv_parse(r.out, &c);
        emg_scene scene;
        load_scene(names[i], &scene);
        const emg_model_def *d = &scene.gyros[0].model.def;
        assert_int_equal(c.rows, 4);
        double t = c.v[3][0];
        EMG_ASSERT_NEAR(t, 300.0, 1e-9);
        double ws = d->tau3 / d->I3;
        double wz = ws + (scene.gyros[0].state0.w_body[2] - ws) * exp(-d->I3 * t / d->C);
        EMG_ASSERT_NEAR(c.v[3][4], wz, 1e-9 * wz);
        double wn = sqrt(c.v[3][2] * c.v[3][2] + c.v[3][3] * c.v[3][3] + c.v[3][4] * c.v[3][4]);
        EMG_ASSERT_NEAR(wn, w_end[i], 0.05);
        /* phi is unwrapped step by step even with rows 100 s apart: it is
         * the slow phase int wz dt - cos(theta0) (psi - psi0) (docs/physics.md
         * section 6, O(eps) accurate) to well within pi, i.e. no lost turn */
        double C = d->C, I3 = d->I3, wz0 = scene.gyros[0].state0.w_body[2];
        double int_wz = ws * t + (wz0 - ws) * C / I3 * (1.0 - exp(-I3 * t / C));
        double phi_slow = scene.gyros[0].euler0[2] + int_wz -
            cos(scene.gyros[0].euler0[1]) * (c.v[3][5] - scene.gyros[0].euler0[0]);
        EMG_ASSERT_NEAR(c.v[3][7], phi_slow, 1.0);
        /* and it equals the dense run's last row */
        proc_result dense;
        run_ok(&dense, (const char *[]){"run", path, "--every", "10", NULL});
        const char *last = dense.out + strlen(dense.out) - 1;
        while (last > dense.out && last[-1] != '\n') --last;
        const char *sparse_last = r.out + strlen(r.out) - 1;
        while (sparse_last > r.out && sparse_last[-1] != '\n') --sparse_last;
        assert_string_equal(last, sparse_last);
        proc_free(&dense);
        free(c.v);
        proc_free(&r);
        emg_scene_free(&scene);
    }
}

/* `run` reads the engine at the scene's sampling interval (output_every =
 * 10 steps for paper-fig3), not at every step: mujoco-euler's blow-up on
 * paper-fig3 (near step 14605) is caught at a sample, a multiple of 10. */
static void test_run_samples_at_the_scene_interval(void **state)
{
    (void)state;
    if (!emg_engine_find("mujoco-euler")) skip();
    char path[1024];
    scene_path(path, sizeof path, "paper-fig3");
    proc_result r;
    assert_int_equal(proc_run(&r, g_scratch, NULL, NULL,
                              (const char *[]){"run", path, "--engine", "mujoco-euler", "--t-end", "20", "--csv",
                                               "/dev/null", "--quiet", NULL}),
                     0);
    assert_int_equal(r.exit_status, 1);
    const char *at = strstr(r.err, "failed after ");
    if (!at) fail_msg("no blow-up reported: %s", r.err);
    long steps = strtol(at + strlen("failed after "), NULL, 10);
    EMG_ASSERT_IN((double)steps, 14000.0, 15000.0);
    if (steps % 10 != 0) fail_msg("the blow-up was seen at step %ld, not at a sample (every 10 steps)", steps);
    proc_free(&r);
}

/* `run --json FILE`: the summary's final state, invariants and largest
 * drifts are those of the CSV of the same run (its last row, and the
 * max |I - I(0)| over its rows), steps = round(t_end / dt); with --json
 * only, nothing on stdout. */
static void test_run_json_summary(void **state)
{
    (void)state;
    char path[1024], json_path[4096];
    scene_path(path, sizeof path, "lagrange-top");
    scratch_file(json_path, sizeof json_path, "summary.json");
    proc_result r;
    run_ok(&r, (const char *[]){"run", path, "--t-end", "0.5", "--json", json_path, "--csv", "-", NULL});
    csv c;
    csv_parse(r.out, &c);
    proc_free(&r);
    char *text = proc_slurp(json_path);
    cJSON *root = parse_json(text);
    free(text);
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(root, "engine")->valuestring, "rk4");
    assert_true(num(root, "steps") == 500.0);
    assert_true(num(root, "wall_time") > 0.0);
    const cJSON *f = cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(root, "final"), 0);
    const double *last = c.v[c.rows - 1];
    assert_true(num(f, "t") == last[0]);
    const cJSON *w = cJSON_GetObjectItemCaseSensitive(f, "w_body");
    const cJSON *e = cJSON_GetObjectItemCaseSensitive(f, "euler");
    for (int k = 0; k < 3; ++k) {
        assert_true(cJSON_GetArrayItem(w, k)->valuedouble == last[2 + k]);
        assert_true(cJSON_GetArrayItem(e, k)->valuedouble == last[5 + k]);
    }
    const cJSON *inv = cJSON_GetObjectItemCaseSensitive(f, "invariants");
    assert_true(num(inv, "energy") == last[8]);
    assert_true(num(inv, "p_psi") == last[10]);
    double d_energy = 0.0, d_p_psi = 0.0;
    for (int i = 0; i < c.rows; ++i) {
        d_energy = fmax(d_energy, fabs(c.v[i][8] - c.v[0][8]));
        d_p_psi = fmax(d_p_psi, fabs(c.v[i][10] - c.v[0][10]));
    }
    const cJSON *d = cJSON_GetObjectItemCaseSensitive(f, "max_drift");
    assert_true(num(d, "energy") == d_energy);
    assert_true(num(d, "p_psi") == d_p_psi);
    assert_true(d_energy > 0.0 && d_energy < 1e-8); /* RK4 at 1e-3 s over 0.5 s */
    cJSON_Delete(root);
    free(c.v);
    /* --json - alone: the summary on stdout, no CSV */
    run_ok(&r, (const char *[]){"run", path, "--t-end", "0.5", "--json", "-", NULL});
    root = parse_json(r.out);
    assert_true(num(root, "steps") == 500.0);
    cJSON_Delete(root);
    proc_free(&r);
}

/* `run --plot`: a PNG (no CSV unless asked); without gnuplot on PATH it
 * says the plot was not drawn and exits 1, its --json summary still
 * written. */
static void test_run_plot(void **state)
{
    (void)state;
    char path[1024], png[4096], json[4096];
    scene_path(path, sizeof path, "many-gyros");
    scratch_file(png, sizeof png, "run.png");
    scratch_file(json, sizeof json, "run.json");
    proc_result r;
    run_ok(&r, (const char *[]){"run", path, "--t-end", "0.5", "--plot", png, NULL});
    assert_string_equal(r.out, "");
    proc_free(&r);
    char *bytes = proc_slurp(png);
    assert_memory_equal(bytes, "\x89PNG", 4);
    free(bytes);
    remove(png);
    assert_int_equal(proc_run(&r, g_scratch, NULL, "/nonexistent-emgyro-path",
                              (const char *[]){"run", path, "--t-end", "0.5", "--plot", png, "--json", json, NULL}),
                     0);
    assert_int_equal(r.exit_status, 1);
    assert_non_null(strstr(r.err, "no plot drawn: gnuplot is not installed"));
    assert_false(file_exists(png));
    assert_true(file_exists(json));
    proc_free(&r);
    remove(json);
    assert_int_equal(dir_count_matching(g_scratch, ".tmp-"), 0);
}

/* An interrupted run (SIGINT while it writes its rows) leaves no file at
 * all: neither the final name of its --json summary nor a temporary one. */
static void test_interrupt_leaves_no_file(void **state)
{
    (void)state;
    char path[1024], out_json[4096];
    scene_path(path, sizeof path, "paper-fig3");
    scratch_file(out_json, sizeof out_json, "interrupted.json");
    int fds[2];
    assert_int_equal(pipe(fds), 0);
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int fd = open("/dev/null", O_WRONLY);
        dup2(fds[1], 1);
        dup2(fd, 2);
        close(fds[0]);
        close(fds[1]);
        /* 3e7 steps: far longer than the test waits */
        execl(EMGYRO_CLI_EXE, EMGYRO_CLI_EXE, "run", path, "--dt", "1e-5", "--csv", "-", "--json", out_json,
              (char *)NULL);
        _exit(127);
    }
    close(fds[1]);
    /* Wait for the event (its first rows on the pipe: its outputs are open),
     * however long a loaded machine takes to get there; a child that ends
     * first gives the end of file. */
    char buf[256];
    ssize_t n;
    while ((n = read(fds[0], buf, sizeof buf)) < 0 && errno == EINTR) {
    }
    if (n <= 0) fail_msg("emgyro run wrote no rows before it ended");
    assert_int_equal(kill(pid, SIGINT), 0);
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    close(fds[0]);
    assert_true(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT);
    assert_int_equal(dir_count_matching(g_scratch, "interrupted.json"), 0);
}

/* ---- error paths ---- */

typedef struct err_case {
    const char *file;    /* scene file name in the scratch folder (NULL: use `path` as given) */
    const char *text;    /* its content */
    const char *args[8]; /* after the command; "@" is replaced by the scene path */
    int exit_status;
    const char *needle; /* in stderr */
} err_case;

static const err_case k_err[] = {
    {"syntax.json",
     "{\n  \"gyros\": [\n    {\"A\": 1 \"C\": 1.2, \"mass\": 1}\n  ]\n}\n",
     {"run", "@"},
     2,
     "syntax.json:3:13: malformed JSON"},
    {"unknown.json",
     "{\"gyros\": [{\"A\": 1, \"C\": 1.2, \"mass\": 1, \"Cx\": 2}]}",
     {"oracle", "@"},
     2,
     "unknown.json: gyros[0].Cx: unknown key \"Cx\""},
    {"type.json",
     "{\"gyros\": [{\"A\": \"1\", \"C\": 1.2, \"mass\": 1}]}",
     {"compare", "@"},
     2,
     "type.json: gyros[0].A: \"1\" is a string, expected a number"},
    {"range.json",
     "{\"gyros\": [{\"A\": 1, \"C\": 3, \"mass\": 1}]}",
     {"converge", "@"},
     2,
     "range.json: gyros[0].C: C = 3 kg m^2 must be <= 2A = 2"},
    {NULL,
     NULL,
     {"run", "/nonexistent/scene.json"},
     2,
     "/nonexistent/scene.json: cannot open the scene file: No such file or directory"},
    {NULL,
     NULL,
     {"run", EMGYRO_SCENES_DIR "/lagrange-top.json", "--csv", "/nonexistent/dir/out.csv"},
     1,
     "cannot write /nonexistent/dir/out.csv: No such file or directory"},
    {NULL,
     NULL,
     {"compare", EMGYRO_SCENES_DIR "/lagrange-top.json", "--plot", "/nonexistent/dir/p.png"},
     1,
     "cannot write /nonexistent/dir/p.png"},
    {NULL, NULL, {"run", EMGYRO_SCENES_DIR "/lagrange-top.json", "--engine", "nope"}, 2, "unknown engine \"nope\""},
    {NULL,
     NULL,
     {"compare", EMGYRO_SCENES_DIR "/lagrange-top.json", "--engines", "rk4,nope"},
     2,
     "unknown engine \"nope\""},
    {NULL,
     NULL,
     {"run", EMGYRO_SCENES_DIR "/lagrange-top.json", "--dt", "0"},
     2,
     "--dt = \"0\" is not allowed (allowed: a finite number from 2.2250738585072014e-308"},
    {NULL,
     NULL,
     {"run", EMGYRO_SCENES_DIR "/lagrange-top.json", "--every", "1.5"},
     2,
     "--every = \"1.5\" is not allowed"},
    {NULL,
     NULL,
     {"converge", EMGYRO_SCENES_DIR "/lagrange-top.json", "--levels", "1"},
     2,
     "--levels = \"1\" is not allowed (allowed: a whole number from 2 to 12)"},
    {NULL, NULL, {"run", EMGYRO_SCENES_DIR "/lagrange-top.json", "--frobnicate"}, 2, "unknown option \"--frobnicate\""},
    {NULL, NULL, {"run"}, 2, "no scene file given"},
    {NULL, NULL, {"frobnicate"}, 2, "unknown command \"frobnicate\""},
    /* a blow-up: RK4 with |w| ~ 1e150 overflows; no partial CSV */
    {"blowup.json",
     "{\"dt\": 1e-3, \"t_end\": 1, \"gyros\": [{\"A\": 1, \"C\": 1.3, \"mass\": 1, \"euler\": [0, 0.5, 0],"
     " \"w_body\": [1e150, 1e150, 1e150]}]}",
     {"run", "@", "--csv", "@blowup.csv"},
     1,
     "non-finite"},
};

static void test_error_paths(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof k_err / sizeof k_err[0]; ++i) {
        const err_case *c = &k_err[i];
        char scene[4096] = "", extra[4096] = "";
        if (c->file) {
            scratch_file(scene, sizeof scene, c->file);
            assert_int_equal(write_text(scene, c->text), 0);
        }
        const char *args[10];
        int n = 0;
        for (int k = 0; k < 8 && c->args[k]; ++k) {
            if (strcmp(c->args[k], "@") == 0) {
                args[n++] = scene;
            } else if (c->args[k][0] == '@') {
                scratch_file(extra, sizeof extra, c->args[k] + 1);
                args[n++] = extra;
            } else {
                args[n++] = c->args[k];
            }
        }
        args[n] = NULL;
        proc_result r;
        assert_int_equal(proc_run(&r, g_scratch, NULL, NULL, args), 0);
        if (r.exit_status != c->exit_status || !strstr(r.err, c->needle))
            fail_msg("case %zu (emgyro %s %s): exit %d, stderr \"%s\"; expected exit %d and \"%s\"", i, c->args[0],
                     c->args[1] ? c->args[1] : "", r.exit_status, r.err, c->exit_status, c->needle);
        /* errors go to stderr only: nothing (not even a CSV header) on stdout for scene errors */
        if (c->exit_status == 2) assert_string_equal(r.out, "");
        if (extra[0]) assert_false(file_exists(extra));
        assert_int_equal(dir_count_matching(g_scratch, ".tmp-"), 0);
        proc_free(&r);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_version_and_help),
        cmocka_unit_test(test_run_csv),
        cmocka_unit_test(test_run_many_gyros),
        cmocka_unit_test(test_run_paper_spin),
        cmocka_unit_test(test_error_paths),
        cmocka_unit_test(test_interrupt_leaves_no_file),
        cmocka_unit_test(test_run_json_summary),
        cmocka_unit_test(test_run_plot),
        cmocka_unit_test(test_run_samples_at_the_scene_interval),
    };
    /* EMG_TEST_FILTER=test_interrupt_leaves_no_file: one test (to repeat it under load) */
    if (getenv("EMG_TEST_FILTER")) cmocka_set_test_filter(getenv("EMG_TEST_FILTER"));
    return cmocka_run_group_tests(tests, setup, teardown);
}
