/* The compare command's gnuplot, which starts beside the comparison (its
 * set-up overlaps the engines) and draws when the data is ready: when the
 * comparison fails, or gnuplot ends before drawing or fails, the command
 * says why, exits 1, leaves no PNG and no temporary file, and no gnuplot
 * process is left behind. gnuplot is a stand-in script on PATH here, so
 * each failure happens for sure. */
#define _POSIX_C_SOURCE 200809L
#include "cli_proc.h"

#include "emg_test.h"

static char g_scratch[256]; /* per-program scratch folder (test fixture state) */
static char g_bin[320];     /* the stand-in gnuplot's folder: the command's whole PATH */
static char g_out[320];     /* the command's working folder: its outputs and nothing else */

static int setup(void **state)
{
    (void)state;
    snprintf(g_scratch, sizeof g_scratch, "/tmp/emgyro-gnuplot-test-XXXXXX");
    if (!mkdtemp(g_scratch)) return -1;
    snprintf(g_bin, sizeof g_bin, "%s/bin", g_scratch);
    snprintf(g_out, sizeof g_out, "%s/out", g_scratch);
    return mkdir(g_bin, 0700) == 0 && mkdir(g_out, 0700) == 0 ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    scratch_remove(g_scratch);
    return 0;
}

/* Make the stand-in gnuplot: a shell script with `body`. */
static void fake_gnuplot(const char *body)
{
    char path[4200], text[1024];
    snprintf(path, sizeof path, "%s/gnuplot", g_bin);
    snprintf(text, sizeof text, "#!/bin/sh\n%s\n", body);
    assert_int_equal(write_text(path, text), 0);
    assert_int_equal(chmod(path, 0755), 0);
}

/* Names in g_out. */
static int out_count(void)
{
    DIR *d = opendir(g_out);
    if (!d) return -1;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0) ++n;
    closedir(d);
    return n;
}

static void out_clear(void)
{
    scratch_remove(g_out);
    assert_int_equal(mkdir(g_out, 0700), 0);
}

/* Run emgyro with `args` in g_out, PATH = g_bin, in a process group of its
 * own; after it ended, *left is 1 when a process of that group (a gnuplot
 * it started) is still there (then killed). Returns like proc_run. */
static int run_in_group(proc_result *r, const char *const *args, int *left)
{
    return proc_run_group(r, g_scratch, g_out, g_bin, args, left);
}

/* The comparison fails (the RK4 reference blows up at h = 0.25 s) while a
 * gnuplot that would never end by itself waits: exit 1 saying why, that
 * gnuplot stopped, no file at all. */
static void test_failed_comparison_stops_gnuplot(void **state)
{
    (void)state;
    fake_gnuplot("exec /bin/sleep 600");
    char scene[1024];
    snprintf(scene, sizeof scene, "%s/lorentz-strong.json", EMGYRO_SCENES_DIR);
    proc_result r;
    int left = 0;
    assert_int_equal(run_in_group(&r,
                                  (const char *[]){"compare", scene, "--engines", "rk4", "--dt", "0.5", "--ref", "rk4",
                                                   "--ref-max-halvings", "1", "--plot", "p.png", NULL},
                                  &left),
                     0);
    assert_int_equal(r.exit_status, 1);
    assert_non_null(strstr(r.err, "the rk4 reference failed: gyro 0: RK4 step"));
    assert_null(strstr(r.out, "plot:"));
    if (left) fail_msg("a gnuplot was left running after the comparison failed");
    assert_int_equal(out_count(), 0);
    proc_free(&r);
}

/* gnuplot ends before it reads anything (exit 0), then one that fails
 * (exit 3): the command is not killed by the closed pipe, says gnuplot
 * failed, exits 1, writes the CSV and no PNG, and leaves no temporary
 * file and no process. */
static void test_gnuplot_gone_or_failing(void **state)
{
    (void)state;
    static const char *const bodies[] = {"exit 0", "/bin/cat > /dev/null; exit 3"};
    static const char *const reasons[] = {"it ended without writing the picture", "non-zero exit status 3"};
    char scene[1024];
    snprintf(scene, sizeof scene, "%s/lagrange-top.json", EMGYRO_SCENES_DIR);
    for (int b = 0; b < 2; ++b) {
        fake_gnuplot(bodies[b]);
        proc_result r;
        int left = 0;
        assert_int_equal(run_in_group(&r,
                                      (const char *[]){"compare", scene, "--engines", "rk4", "--t-end", "0.5", "--plot",
                                                       "p.png", NULL},
                                      &left),
                         0);
        print_message("stand-in gnuplot \"%s\": exit %d, %s", bodies[b], r.exit_status, r.err);
        assert_int_equal(r.exit_status, 1);
        char expected[256];
        snprintf(expected, sizeof expected, "emgyro: gnuplot failed to draw p.png (%s)", reasons[b]);
        assert_non_null(strstr(r.err, expected));
        assert_non_null(strstr(r.out, "plot: p.png not drawn; wrote only p.csv"));
        assert_false(left);
        char csv[4300];
        snprintf(csv, sizeof csv, "%s/p.csv", g_out);
        char *text = proc_slurp(csv);
        /* the header, and 51 rows (t = 0 to 0.5 s every 0.01 s) */
        assert_true(strncmp(text, "t,reference.g0.w_norm,", 22) == 0);
        int lines = 0;
        for (const char *p = text; *p; ++p) lines += *p == '\n';
        assert_int_equal(lines, 1 + 51);
        free(text);
        assert_false(file_exists("p.png"));
        assert_int_equal(dir_count_matching(g_out, ".tmp-"), 0);
        assert_int_equal(out_count(), 1); /* the CSV only */
        proc_free(&r);
        out_clear();
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_failed_comparison_stops_gnuplot),
        cmocka_unit_test(test_gnuplot_gone_or_failing),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
