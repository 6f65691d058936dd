/* The `emgyro` command's outputs refused before any work: an output that is
 * an input or the file standard output goes to (exit 2, the file
 * untouched), two long names that differ not taken for one file; and a
 * failed write to standard output (a full device, a closed descriptor)
 * exits 1 blaming the output with the system's reason. */
#include "cli_outputs.h"

/* An output that is the scene (by name, through a symlink, through another
 * spelling of the path) is refused before any work: exit 2, both named,
 * the scene byte for byte as it was. */
static void test_output_is_input_refused(void **state)
{
    (void)state;
    char *before = proc_slurp(g_scene);
    char link[4096], dotted[4096];
    scratch_file(link, sizeof link, "scene-link.json");
    assert_int_equal(symlink("scene.json", link), 0);
    snprintf(dotted, sizeof dotted, "%s/./scene.json", g_scratch);
    const char *const outputs[] = {g_scene, link, dotted};
    for (size_t i = 0; i < sizeof outputs / sizeof outputs[0]; ++i) {
        proc_result r;
        run_csv(&r, outputs[i]);
        assert_int_equal(r.exit_status, 2);
        assert_non_null(strstr(r.err, "is the same file as the input"));
        assert_non_null(strstr(r.err, outputs[i]));
        assert_non_null(strstr(r.err, g_scene));
        assert_string_equal(r.out, "");
        proc_free(&r);
        char *after = proc_slurp(g_scene);
        assert_string_equal(after, before);
        free(after);
    }
    remove(link);
    free(before);
    assert_no_tmp_left();
}

/* Two new output names longer than any path the system resolves, alike up
 * to their last characters (the plot and its CSV): not taken for one file
 * (a name cut to a buffer's size would be): the open refuses the name,
 * exit 1. */
static void test_too_long_names_not_same_file(void **state)
{
    (void)state;
    size_t n = 5000;
    char *png = malloc(n + 64);
    assert_non_null(png);
    int k = snprintf(png, n + 64, "%s/", g_scratch);
    memset(png + k, 'a', n);
    memcpy(png + k + n, ".png", 5);
    proc_result r;
    assert_int_equal(
        proc_run(&r, g_scratch, NULL, NULL,
                 (const char *[]){"compare", g_scene, "--engines", "rk4", "--t-end", "0.05", "--plot", png, NULL}),
        0);
    if (strstr(r.err, "same file")) fail_msg("two distinct long names refused as one file: %s", r.err);
    assert_int_equal(r.exit_status, 1);
    assert_non_null(strstr(r.err, "too long"));
    assert_string_equal(r.out, "");
    proc_free(&r);
    free(png);
    assert_no_tmp_left();
}

/* Run emgyro with `args`, its stdout on `stdout_path` (NULL: closed),
 * stderr captured; returns the exit status (128 + signal), stderr in
 * err_out (malloc'd). */
static int run_stdout_to(const char *stdout_path, const char *const *args, char **err_out)
{
    char err_path[4096];
    scratch_file(err_path, sizeof err_path, ".stderr");
    const char *argv[32];
    int n = 0;
    argv[n++] = EMGYRO_CLI_EXE;
    for (int i = 0; args[i] && n < 31; ++i) argv[n++] = args[i];
    argv[n] = NULL;
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        int fe = open(err_path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
        if (fe < 0) _exit(126);
        dup2(fe, 2);
        close(fe);
        if (stdout_path) {
            int fo = open(stdout_path, O_WRONLY);
            if (fo < 0) _exit(126);
            dup2(fo, 1);
            close(fo);
        } else {
            close(1);
        }
        execv(EMGYRO_CLI_EXE, (char *const *)argv);
        _exit(127);
    }
    int status = 0;
    if (waitpid(pid, &status, 0) < 0) return -1;
    *err_out = proc_slurp(err_path);
    remove(err_path);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/* Every command with stdout on /dev/full or closed exits 1 and says that
 * standard output could not be written, with the system's reason (and run
 * blames the output, not the engine). */
static void test_failed_stdout_exits_1(void **state)
{
    (void)state;
    const char *const cmds[][12] = {
        {"--version", NULL},
        {"--help", NULL},
        {"run", "--help", NULL},
        {"run", g_scene, "--t-end", "0.05", NULL},
        {"run", g_scene, "--t-end", "5", NULL}, /* more than stdio's buffer: fails in the middle */
        {"oracle", g_scene, NULL},
        {"oracle", g_scene, "--json", NULL},
        {"compare", g_scene, "--engines", "rk4", "--t-end", "0.1", NULL},
        {"compare", g_scene, "--engines", "rk4", "--t-end", "0.1", "--json", NULL},
        {"converge", g_scene, "--engines", "rk4", "--t-end", "0.1", "--levels", "2", NULL},
    };
    static const struct {
        const char *path, *reason;
    } sinks[] = {
        {"/dev/full", "No space left on device"},
        {NULL, "Bad file descriptor"},
    };
    for (size_t s = 0; s < sizeof sinks / sizeof sinks[0]; ++s)
        for (size_t c = 0; c < sizeof cmds / sizeof cmds[0]; ++c) {
            char *err = NULL;
            int rc = run_stdout_to(sinks[s].path, cmds[c], &err);
            if (rc != 1 || !strstr(err, "standard output") || !strstr(err, sinks[s].reason) ||
                strstr(err, "engine rk4 failed"))
                fail_msg("emgyro %s %s with stdout %s: exit %d, stderr: %s", cmds[c][0], cmds[c][1] ? cmds[c][1] : "",
                         sinks[s].path ? sinks[s].path : "closed", rc, err);
            /* one message, not two */
            const char *first = strstr(err, "standard output");
            assert_null(strstr(first + 1, "standard output"));
            free(err);
        }
    assert_no_tmp_left();
}

/* An output that is the same regular file as standard output is refused
 * before any work (exit 2, naming it), the file untouched: the file
 * standard output is redirected to, and a symlink to /dev/stdout given as
 * the PNG (gnuplot writes it by name over the table). The same symlink as
 * --csv is standard output itself: the CSV lands there. */
static void test_output_same_as_stdout_refused(void **state)
{
    (void)state;
    char so_file[4096], so_link[4096];
    scratch_file(so_file, sizeof so_file, "stdout.txt");
    scratch_file(so_link, sizeof so_link, "so.png");
    assert_int_equal(symlink("/dev/stdout", so_link), 0);
    const char *const refused[][12] = {
        {"compare", g_scene, "--engines", "rk4", "--t-end", "0.05", "--plot", so_link, NULL},
        {"run", g_scene, "--t-end", "0.05", "--plot", so_link, NULL},
        {"run", g_scene, "--t-end", "0.05", "--csv", so_file, NULL},
        {"run", g_scene, "--t-end", "0.05", "--json", so_file, NULL},
    };
    for (size_t c = 0; c < sizeof refused / sizeof refused[0]; ++c) {
        assert_int_equal(write_text(so_file, "before\n"), 0);
        char *err = NULL;
        int rc = run_stdout_to(so_file, refused[c], &err);
        if (rc != 2 || !strstr(err, "is the same file as standard output"))
            fail_msg("emgyro %s ... %s with stdout on that file: exit %d, stderr: %s", refused[c][0], refused[c][5], rc,
                     err);
        free(err);
        char *text = proc_slurp(so_file);
        assert_string_equal(text, "before\n");
        free(text);
    }
    /* --csv through the link: written on standard output, so into the file */
    assert_int_equal(write_text(so_file, ""), 0);
    char *err = NULL;
    int rc = run_stdout_to(so_file, (const char *[]){"run", g_scene, "--t-end", "0.05", "--csv", so_link, NULL}, &err);
    if (rc != 0) fail_msg("--csv %s with stdout on a file: exit %d: %s", so_link, rc, err);
    free(err);
    char *text = proc_slurp(so_file);
    assert_true(strncmp(text, CSV_HEADER, strlen(CSV_HEADER)) == 0);
    assert_int_equal(count_lines(text), 7);
    free(text);
    remove(so_link);
    remove(so_file);
    assert_no_tmp_left();
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_output_is_input_refused),
        cmocka_unit_test(test_failed_stdout_exits_1),
        cmocka_unit_test(test_too_long_names_not_same_file),
        cmocka_unit_test(test_output_same_as_stdout_refused),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
