/* SIGINT and SIGTERM during a long run: the command stops with a message
 * saying why, dies of that signal (the shell convention: status 128 + n),
 * and leaves no output file under any name (neither the final name nor the
 * temporary one). Checked for `run --csv` (interrupted while it writes the
 * CSV) and `compare --plot` (interrupted while it computes, before its CSV
 * and PNG are written), each signal. Each is signalled on an event (its
 * temporary file, its first progress line), never after a sleep. */
#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include "emg_test.h"
#include "rel_spawn.h"
#include "rel_tmp.h"

#ifndef EMGYRO_BIN
#error "EMGYRO_BIN: the path of the emgyro binary"
#endif

/* Number of names in `dir` (not "." or ".."). */
static int count_files(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d) return -1;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL)
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0) ++n;
    closedir(d);
    return n;
}

static void print_files(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d) return;
    struct dirent *e;
    while ((e = readdir(d)) != NULL)
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0) print_error("  left: %s/%s\n", dir, e->d_name);
    closedir(d);
}

/* Does the file `path` contain `needle`? */
static int file_contains(const char *path, const char *needle)
{
    char *text = rel_slurp(path);
    int found = text && strstr(text, needle) != NULL;
    free(text);
    return found;
}

/* Start `argv` with outputs in `out_dir`, wait for the event that shows it
 * is inside its long work, send `sig`, check. The events (no sleep: under
 * load a process can take any time to get there): when `wait_for_file`,
 * its temporary output appears in out_dir (run: it is writing the CSV);
 * otherwise its first progress line appears on stderr (compare: it is
 * computing its reference; its outputs come at the end). */
static void interrupt_and_check(char **argv, const char *out_dir, const char *cap_dir, int sig, const char *needle,
                                int wait_for_file)
{
    pid_t pid = rel_start(argv, out_dir, cap_dir);
    assert_true(pid > 0);
    char err_path[4300];
    rel_join(err_path, sizeof err_path, cap_dir, "err");
    int waited_ms = 0, seen = 0;
    int status = 0;
    while (!seen && waited_ms < 120000) {
        if (waitpid(pid, &status, WNOHANG) == pid) {
            char *text = rel_slurp(err_path);
            fail_msg("%s ended before it was signalled (status %d); its stderr:\n%s", argv[1], status,
                     text ? text : "");
        }
        seen = wait_for_file ? count_files(out_dir) > 0 : file_contains(err_path, "% done");
        if (!seen) {
            rel_sleep_ms(2); /* polling interval of the event, not a margin */
            waited_ms += 2;
        }
    }
    if (!seen)
        fail_msg("%s never reached its long work (no %s)", argv[1], wait_for_file ? "temporary file" : "progress line");
    assert_int_equal(kill(pid, sig), 0);
    rel_result r = rel_wait(pid, 60.0, cap_dir);
    print_message("%s, signal %d: %s", argv[1], sig, r.err);
    if (!r.signaled || r.term_signal != sig)
        fail_msg("expected death by signal %d, got exited=%d status=%d signaled=%d sig=%d", sig, r.exited,
                 r.exit_status, r.signaled, r.term_signal);
    assert_non_null(strstr(r.err, needle));
    assert_false(rel_sanitizer_report(r.err));
    if (count_files(out_dir) != 0) {
        print_files(out_dir);
        fail_msg("files left after signal %d", sig);
    }
    rel_result_free(&r);
}

static void test_signals_leave_no_file(void **unused)
{
    (void)unused;
    char dir[4096], out_dir[4200], cap_dir[4200], csv[4300], png[4300];
    assert_int_equal(rel_tmpdir(dir, sizeof dir), 0);
    rel_join(out_dir, sizeof out_dir, dir, "out");
    rel_join(cap_dir, sizeof cap_dir, dir, "cap");
    assert_int_equal(mkdir(out_dir, 0755), 0);
    assert_int_equal(mkdir(cap_dir, 0755), 0);
    rel_join(csv, sizeof csv, out_dir, "states.csv");
    rel_join(png, sizeof png, out_dir, "plot.png");
    char scene[1024];
    snprintf(scene, sizeof scene, "%s/paper-fig3.json", EMGYRO_SCENES_DIR);
    static const struct {
        int sig;
        const char *needle;
    } sigs[] = {
        {SIGINT, "emgyro: interrupted (SIGINT)"},
        {SIGTERM, "emgyro: terminated (SIGTERM)"},
    };
    for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; ++i) {
        /* 300 s at 1e-4 s: 3e6 RK4 steps, seconds of work */
        char *run_argv[] = {EMGYRO_BIN, "run", scene, "--engine", "rk4", "--dt", "1e-4", "--csv", csv, NULL};
        interrupt_and_check(run_argv, out_dir, cap_dir, sigs[i].sig, sigs[i].needle, 1);
        /* 1.5e7 steps of each engine: ode's take about 10 s on a quiet machine, far past the first
         * progress line 2 s after a run is on display (the short rk4 run's or, once it ended, ode's) */
        /* at most 6 reference halvings: the work the command may take stays
         * within its limit (the default 10 would be refused before any work) */
        char *cmp_argv[] = {EMGYRO_BIN, "compare", scene,     "--engines", "rk4,ode",
                            "--dt",     "2e-5",    "--every", "1000",      "--ref-max-halvings",
                            "6",        "--plot",  png,       NULL};
        interrupt_and_check(cmp_argv, out_dir, cap_dir, sigs[i].sig, sigs[i].needle, 0);
    }
    rel_rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_signals_leave_no_file),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
