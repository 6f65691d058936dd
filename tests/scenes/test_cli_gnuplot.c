/* The compare command's gnuplot, which starts beside the comparison (its
 * set-up overlaps the engines) and draws when the data is ready: when the
 * comparison fails, or gnuplot ends before drawing or fails, the command
 * says why, exits 1, leaves no PNG and no temporary file, and no gnuplot
 * process is left behind. gnuplot is a stand-in script on PATH here, so
 * each failure happens for sure. */
#define _GNU_SOURCE /* unshare: a mount namespace of the test's own for a small tmpfs */
#define _POSIX_C_SOURCE 200809L
#include "cli_proc.h"

#include <poll.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/syscall.h>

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

/* Has the process whose pid the stand-in gnuplot wrote to g_scratch/name
 * ended (exited or killed; a zombie nobody reaps counts as ended)? Waits
 * for its end (a pidfd) at most guard_ms, a bound only a process left
 * running reaches. -1 when no pid was written (it was stopped before). */
static int pid_file_ended(const char *name, int guard_ms)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", g_scratch, name);
    char *text = proc_slurp(path);
    long pid = strtol(text, NULL, 10);
    free(text);
    remove(path);
    if (pid <= 0) return -1;
    int fd = (int)syscall(SYS_pidfd_open, (pid_t)pid, 0);
    if (fd < 0) return errno == ESRCH;
    struct pollfd p = {fd, POLLIN, 0};
    int r;
    do r = poll(&p, 1, guard_ms);
    while (r < 0 && errno == EINTR);
    close(fd);
    return r == 1;
}

/* The comparison fails (the RK4 reference blows up at h = 0.25 s) while a
 * gnuplot that would never end by itself waits: exit 1 saying why, that
 * gnuplot stopped, no file at all. */
static void test_failed_comparison_stops_gnuplot(void **state)
{
    (void)state;
    char body[1024];
    snprintf(body, sizeof body, "echo $$ > '%s/gnuplot.pid'\nexec /bin/sleep 600", g_scratch);
    fake_gnuplot(body); /* in a process group of its own: its pid tells whether it is left */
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
    if (left || pid_file_ended("gnuplot.pid", 60000) == 0)
        fail_msg("a gnuplot was left running after the comparison failed");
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

/* Run emgyro with `args` under a stand-in gnuplot that keeps the script
 * it is told to load (and draws nothing: exit 1); returns that script
 * (free it). */
static char *kept_script(const char *const *args)
{
    char body[1024];
    snprintf(body, sizeof body,
             "while read -r l; do case \"$l\" in load*) f=${l#load \\'}; f=${f%%\\'}; /bin/cp \"$f\" '%s/kept.gp';; "
             "esac; done; exit 0",
             g_scratch);
    fake_gnuplot(body);
    proc_result r;
    int left = 0;
    assert_int_equal(run_in_group(&r, args, &left), 0);
    assert_int_equal(r.exit_status, 1); /* the stand-in draws nothing */
    char kept[4200];
    snprintf(kept, sizeof kept, "%s/kept.gp", g_scratch);
    char *text = proc_slurp(kept);
    remove(kept);
    proc_free(&r);
    out_clear();
    return text;
}

/* Every engine failed (rk4 at h = 0.5 s on lorentz-strong blows up in its
 * first step; the DOP853 reference runs): the plot's title still gives the
 * engines' step, 0.5 s (it said "dt = 0 s", a step taken from a row that
 * ran to the end). */
static void test_title_step_when_every_engine_failed(void **state)
{
    (void)state;
    char scene[1024];
    snprintf(scene, sizeof scene, "%s/lorentz-strong.json", EMGYRO_SCENES_DIR);
    char *text = kept_script((const char *[]){"compare", scene, "--engines", "rk4", "--dt", "0.5", "--t-end", "20",
                                              "--plot", "p.png", NULL});
    if (!strstr(text, ": engines at dt = 0.5 s against the reference"))
        fail_msg("the title does not give dt = 0.5 s:\n%.600s", text);
    free(text);
}

/* The rows of the first curve of the script's third panel (the zoom). */
static long zoom_rows(const char *text)
{
    const char *p = text;
    for (int k = 0; k < 3 && p; ++k) p = strstr(p + 1, "\nplot ");
    assert_non_null(p);
    const char *rec = strstr(p, "record=");
    assert_non_null(rec);
    return strtol(rec + 7, NULL, 10);
}

/* The zoom panel draws a sample at every step of its window (not the
 * rows' or the comparison's samples, every 10 steps: a polyline of 5
 * points a nutation period on paper-fig3): paper-fig3's window is 0.145 s,
 * 146 samples at dt = 1 ms, each in a column of its own (0.18 ms wide):
 * 292 rows (min and max), where every 10th step gave 30; lagrange-top's run
 * over 0.731 s: 732 samples, 1464 rows (every 10th: 148). */
static void test_zoom_every_step(void **state)
{
    (void)state;
    char scene[1024];
    snprintf(scene, sizeof scene, "%s/paper-fig3.json", EMGYRO_SCENES_DIR);
    char *text = kept_script(
        (const char *[]){"compare", scene, "--engines", "rk4", "--t-end", "1", "--plot", "p.png", NULL});
    long rows = zoom_rows(text);
    if (rows != 292) fail_msg("compare's zoom has %ld rows, not 292:\n%.3000s", rows, text);
    free(text);
    snprintf(scene, sizeof scene, "%s/lagrange-top.json", EMGYRO_SCENES_DIR);
    text = kept_script((const char *[]){"run", scene, "--t-end", "1", "--plot", "p.png", NULL});
    rows = zoom_rows(text);
    if (rows != 1464) fail_msg("run's zoom has %ld rows, not 1464:\n%.3000s", rows, text);
    free(text);
}

/* The real gnuplot's path, found on the test's own PATH ("" when none). */
static void real_gnuplot(char *out, size_t size)
{
    out[0] = '\0';
    FILE *p = popen("command -v gnuplot", "r");
    if (!p) return;
    if (!fgets(out, (int)size, p)) out[0] = '\0';
    pclose(p);
    out[strcspn(out, "\n")] = '\0';
}

static const char k_old_png[] = "the picture that was there\n";

/* dir/p.png holds k_old_png. */
static void put_old_png(const char *dir)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/p.png", dir);
    assert_int_equal(write_text(path, k_old_png), 0);
}

static void assert_old_png(const char *dir)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/p.png", dir);
    char *text = proc_slurp(path);
    assert_string_equal(text, k_old_png);
    free(text);
}

/* A gnuplot whose PNG stops after 10240 bytes (ulimit -f 20 with SIGXFSZ
 * ignored: its write fails as on a full disk, cairo goes on and gnuplot
 * exits 0): exit 1 saying the PNG is incomplete (no IEND chunk, its size),
 * the p.png that was there untouched, no temporary file, no process. */
static void test_truncated_png_kept_nowhere(void **state)
{
    (void)state;
    char gp[1024], body[1200], scene[1024];
    real_gnuplot(gp, sizeof gp);
    if (!gp[0]) {
        print_message("skipped: no gnuplot on PATH (the test needs the real one)\n");
        skip();
    }
    snprintf(body, sizeof body, "ulimit -f 20\ntrap '' XFSZ\nexec '%s' \"$@\"", gp);
    fake_gnuplot(body);
    snprintf(scene, sizeof scene, "%s/lagrange-top.json", EMGYRO_SCENES_DIR);
    put_old_png(g_out);
    proc_result r;
    int left = 0;
    assert_int_equal(
        run_in_group(&r, (const char *[]){"run", scene, "--t-end", "0.5", "--plot", "p.png", "--quiet", NULL}, &left),
        0);
    print_message("gnuplot's PNG cut at 10240 bytes: exit %d, %s", r.exit_status, r.err);
    assert_int_equal(r.exit_status, 1);
    assert_non_null(strstr(r.err,
                           "emgyro: gnuplot failed to draw p.png (its PNG is incomplete: no IEND chunk in its "
                           "10240 bytes: "));
    assert_non_null(strstr(r.err, "p.png is left as it was"));
    assert_old_png(g_out);
    assert_int_equal(dir_count_matching(g_out, ".tmp-"), 0);
    assert_int_equal(out_count(), 1);
    assert_false(left);
    proc_free(&r);
    out_clear();
}

/* A gnuplot that never ends (a shell that started a background sleep and
 * waits for it): with --plot-timeout 2, run and compare stop it and what
 * it started (its process group: both pids end) once the bound is
 * reached, say so, exit 1; the p.png that was there untouched, no
 * temporary file; compare's CSV is written. */
static void test_hanging_gnuplot_stopped(void **state)
{
    (void)state;
    char body[1024], scene[1024];
    snprintf(body, sizeof body, "echo $$ > '%s/gnuplot.pid'\n/bin/sleep 600 &\necho $! > '%s/sleep.pid'\nwait\n",
             g_scratch, g_scratch);
    fake_gnuplot(body);
    snprintf(scene, sizeof scene, "%s/lagrange-top.json", EMGYRO_SCENES_DIR);
    for (int cmd = 0; cmd < 2; ++cmd) {
        put_old_png(g_out);
        proc_result r;
        int left = 0;
        assert_int_equal(run_in_group(&r,
                                      cmd ? (const char *[]){"compare", scene, "--engines", "rk4", "--t-end", "0.5",
                                                             "--plot", "p.png", "--plot-timeout", "2", "--quiet", NULL}
                                          : (const char *[]){"run", scene, "--t-end", "0.5", "--plot", "p.png",
                                                             "--plot-timeout", "2", "--quiet", NULL},
                                      &left),
                         0);
        print_message("%s with a gnuplot that hangs: exit %d, %s", cmd ? "compare" : "run", r.exit_status, r.err);
        assert_int_equal(r.exit_status, 1);
        assert_non_null(strstr(r.err,
                               "emgyro: gnuplot failed to draw p.png (it did not finish within 2 s: stopped; "
                               "--plot-timeout sets the bound)"));
        assert_old_png(g_out);
        assert_int_equal(dir_count_matching(g_out, ".tmp-"), 0);
        assert_int_equal(out_count(), cmd ? 2 : 1); /* compare: and its CSV */
        assert_false(left);
        int gnuplot_ended = pid_file_ended("gnuplot.pid", 60000), sleep_ended = pid_file_ended("sleep.pid", 60000);
        if (gnuplot_ended < 0 || sleep_ended < 0)
            print_message("the stand-in gnuplot was stopped before it wrote its pids: nothing more to check\n");
        assert_true(gnuplot_ended != 0 && sleep_ended != 0);
        proc_free(&r);
        out_clear();
    }
}

/* A fatal signal while gnuplot draws (the stand-in sends SIGTERM to the
 * command once it has started a background sleep and written both pids):
 * the command dies of SIGTERM (143) after stopping gnuplot and what it
 * started (its process group: both pids end), the p.png that was there
 * untouched, no temporary file. */
static void test_signal_stops_gnuplot_group(void **state)
{
    (void)state;
    char body[1024], scene[1024];
    snprintf(body, sizeof body,
             "echo $$ > '%s/gnuplot.pid'\n/bin/sleep 600 &\necho $! > '%s/sleep.pid'\nkill -TERM $PPID\nwait\n",
             g_scratch, g_scratch);
    fake_gnuplot(body);
    snprintf(scene, sizeof scene, "%s/lagrange-top.json", EMGYRO_SCENES_DIR);
    put_old_png(g_out);
    proc_result r;
    int left = 0;
    assert_int_equal(
        run_in_group(&r, (const char *[]){"run", scene, "--t-end", "0.5", "--plot", "p.png", "--quiet", NULL}, &left),
        0);
    print_message("SIGTERM while gnuplot draws: exit %d, %s", r.exit_status, r.err);
    assert_int_equal(r.exit_status, 128 + SIGTERM);
    assert_old_png(g_out);
    assert_int_equal(dir_count_matching(g_out, ".tmp-"), 0);
    assert_int_equal(out_count(), 1);
    assert_false(left);
    assert_int_equal(pid_file_ended("gnuplot.pid", 60000), 1);
    assert_int_equal(pid_file_ended("sleep.pid", 60000), 1);
    proc_free(&r);
    out_clear();
}

/* The plot's files on a device that is full or past the file size limit:
 * the message gives the system's reason. The CSV through a symlink to
 * /dev/full: "No space left on device" (the first write's errno), not
 * "Input/output error"; the gnuplot script past a 4096-byte file size
 * limit (set here, SIGXFSZ ignored, both inherited by the command): "File
 * too large". Exit 1, no PNG, no temporary file. */
static void test_plot_write_failures_say_why(void **state)
{
    (void)state;
    fake_gnuplot("exec /bin/cat > /dev/null"); /* one process: gone when the command stops it */
    char scene[1024], link_path[4200];
    snprintf(scene, sizeof scene, "%s/lagrange-top.json", EMGYRO_SCENES_DIR);
    snprintf(link_path, sizeof link_path, "%s/p.csv", g_out);
    assert_int_equal(symlink("/dev/full", link_path), 0);
    proc_result r;
    int left = 0;
    assert_int_equal(run_in_group(&r,
                                  (const char *[]){"compare", scene, "--engines", "rk4", "--t-end", "0.5", "--plot",
                                                   "p.png", "--quiet", NULL},
                                  &left),
                     0);
    print_message("the CSV on /dev/full: exit %d, %s", r.exit_status, r.err);
    assert_int_equal(r.exit_status, 1);
    assert_non_null(strstr(r.err, "emgyro: cannot write p.csv: No space left on device\n"));
    assert_null(strstr(r.err, "Input/output error"));
    assert_int_equal(out_count(), 1); /* the symlink, no PNG */
    assert_int_equal(dir_count_matching(g_out, ".tmp-"), 0);
    assert_false(left);
    proc_free(&r);
    out_clear();

    struct rlimit old_limit, small;
    assert_int_equal(getrlimit(RLIMIT_FSIZE, &old_limit), 0);
    small = old_limit;
    small.rlim_cur = 4096;
    void (*old_handler)(int) = signal(SIGXFSZ, SIG_IGN);
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &small), 0);
    int ran = run_in_group(&r, (const char *[]){"run", scene, "--t-end", "0.5", "--plot", "p.png", "--quiet", NULL},
                           &left);
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &old_limit), 0);
    signal(SIGXFSZ, old_handler);
    assert_int_equal(ran, 0);
    print_message("the script past a 4096-byte limit: exit %d, %s", r.exit_status, r.err);
    assert_int_equal(r.exit_status, 1);
    assert_non_null(strstr(r.err, "emgyro: cannot write the gnuplot script p.png.tmp-"));
    assert_non_null(strstr(r.err, ".bin: File too large\n"));
    assert_int_equal(out_count(), 0);
    assert_false(left);
    proc_free(&r);
}

/* On a full disk (a 64 KiB tmpfs in a mount namespace of this test's own:
 * needs root, skipped otherwise) the real gnuplot's 136 KB PNG stops short
 * and gnuplot exits 0: exit 1 with ENOSPC's text, the p.png that was there
 * untouched, no temporary file; on 8 KiB the gnuplot script cannot be
 * written: exit 1 with ENOSPC's text, p.png untouched. (Last: the test
 * stays in that namespace.) */
static void test_full_disk_png(void **state)
{
    (void)state;
    char gp[1024], body[1200], scene[1024], dir[400];
    real_gnuplot(gp, sizeof gp);
    if (!gp[0]) {
        print_message("skipped: no gnuplot on PATH (the test needs the real one)\n");
        skip();
    }
    if (geteuid() != 0 || unshare(CLONE_NEWNS) != 0 || mount(NULL, "/", NULL, MS_REC | MS_PRIVATE, NULL) != 0) {
        print_message("skipped: a small tmpfs needs root (a mount namespace of the test's own)\n");
        skip();
    }
    snprintf(dir, sizeof dir, "%s/full", g_scratch);
    assert_int_equal(mkdir(dir, 0700), 0);
    assert_int_equal(mount("emgyro-test", dir, "tmpfs", 0, "size=64k"), 0);
    snprintf(body, sizeof body, "exec '%s' \"$@\"", gp);
    fake_gnuplot(body);
    snprintf(scene, sizeof scene, "%s/lagrange-top.json", EMGYRO_SCENES_DIR);
    put_old_png(dir);
    proc_result r;
    int left = 0;
    assert_int_equal(
        proc_run_group(&r, g_scratch, dir, g_bin,
                       (const char *[]){"run", scene, "--t-end", "0.5", "--plot", "p.png", "--quiet", NULL}, &left),
        0);
    print_message("64 KiB tmpfs: exit %d, %s", r.exit_status, r.err);
    assert_int_equal(r.exit_status, 1);
    assert_non_null(
        strstr(r.err, "emgyro: gnuplot failed to draw p.png (its PNG is incomplete: no IEND chunk in its "));
    assert_non_null(strstr(r.err, ": No space left on device; p.png is left as it was)"));
    assert_old_png(dir);
    assert_int_equal(dir_count_matching(dir, ".tmp-"), 0);
    assert_false(left);
    proc_free(&r);
    assert_int_equal(umount(dir), 0);
    /* 8 KiB, the old p.png taking 4: the script and its data do not fit */
    assert_int_equal(mount("emgyro-test", dir, "tmpfs", 0, "size=8k"), 0);
    put_old_png(dir);
    assert_int_equal(
        proc_run_group(&r, g_scratch, dir, g_bin,
                       (const char *[]){"run", scene, "--t-end", "0.5", "--plot", "p.png", "--quiet", NULL}, &left),
        0);
    print_message("8 KiB tmpfs: exit %d, %s", r.exit_status, r.err);
    assert_int_equal(r.exit_status, 1);
    assert_non_null(strstr(r.err, "emgyro: cannot write the gnuplot script p.png.tmp-"));
    assert_non_null(strstr(r.err, ".bin: No space left on device\n"));
    assert_old_png(dir);
    assert_int_equal(dir_count_matching(dir, ".tmp-"), 0);
    assert_false(left);
    proc_free(&r);
    assert_int_equal(umount(dir), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_failed_comparison_stops_gnuplot),
        cmocka_unit_test(test_title_step_when_every_engine_failed),
        cmocka_unit_test(test_zoom_every_step),
        cmocka_unit_test(test_gnuplot_gone_or_failing),
        cmocka_unit_test(test_truncated_png_kept_nowhere),
        cmocka_unit_test(test_plot_write_failures_say_why),
        cmocka_unit_test(test_hanging_gnuplot_stopped),
        cmocka_unit_test(test_signal_stops_gnuplot_group),
        cmocka_unit_test(test_full_disk_png),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
