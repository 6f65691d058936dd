/* The command and the signals that end a process.
 *
 * SIGINT and SIGTERM during a long run: the command stops with a message
 * saying why, dies of that signal (the shell convention: status 128 + n),
 * and leaves no output file under any name (neither the final name nor the
 * temporary one). Checked for `run --csv` (interrupted while it writes the
 * CSV) and `compare --plot` (interrupted while it computes, before its CSV
 * and PNG are written), each signal. Each is signalled on an event (the
 * first rows on its standard output, its first progress line), never after
 * a sleep.
 *
 * Every other catchable signal whose default action ends a process cleans
 * up too (while a stand-in gnuplot holds the plot's named temporary files);
 * SIGPIPE from a closed pipe ends the run by SIGPIPE with nothing left, and
 * ignored it is a failure with a message (exit 1); a file size limit ends
 * it by SIGXFSZ, or with SIGXFSZ ignored is a failure "File too large";
 * SIGKILL leaves nothing (the outputs have no name until complete); a
 * signal ignored at the start stays ignored (the run completes); an output
 * folder renamed during the run gets the output where it was asked for and
 * keeps no temporary file; a later run names a killed run's leftover. */
#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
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

/* Size of the file `path`, -1 if none. */
static long file_size(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0 ? (long)sb.st_size : -1;
}

/* Start `argv` with outputs in `out_dir`, wait for the event that shows it
 * is inside its long work, send `sig`, check. The events (no sleep: under
 * load a process can take any time to get there): when `wait_for_file`,
 * its first rows on standard output (run: its outputs are open, it is
 * writing rows); otherwise its first progress line appears on stderr
 * (compare: it is computing its reference; its outputs come at the end). */
static void interrupt_and_check(char **argv, const char *out_dir, const char *cap_dir, int sig, const char *needle,
                                int wait_for_file)
{
    pid_t pid = rel_start(argv, out_dir, cap_dir);
    assert_true(pid > 0);
    char err_path[4300], out_path[4300];
    rel_join(err_path, sizeof err_path, cap_dir, "err");
    rel_join(out_path, sizeof out_path, cap_dir, "out");
    int waited_ms = 0, seen = 0;
    int status = 0;
    while (!seen && waited_ms < 120000) {
        if (waitpid(pid, &status, WNOHANG) == pid) {
            char *text = rel_slurp(err_path);
            fail_msg("%s ended before it was signalled (status %d); its stderr:\n%s", argv[1], status,
                     text ? text : "");
        }
        seen = wait_for_file ? file_size(out_path) > 0 : file_contains(err_path, "% done");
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
    rel_join(csv, sizeof csv, out_dir, "summary.json");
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
        /* 300 s at 1e-4 s: 3e6 RK4 steps, seconds of work; the CSV on standard output, the summary a file */
        char *run_argv[] = {EMGYRO_BIN, "run",   scene, "--engine", "rk4", "--dt",
                            "1e-4",     "--csv", "-",   "--json",   csv,   NULL};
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

/* ---- every fatal signal, SIGPIPE, file size limit, SIGKILL, ignored signals, moved folder ---- */

/* How a child is started: its folder, a pipe as its standard output (else
 * /dev/null), signals it starts with ignored, a file size limit (0: none),
 * a folder put first on PATH, the marker file the stand-in gnuplot makes. */
typedef struct spawn_opts {
    const char *cwd;
    int stdout_pipe;
    const int *ignored;
    int n_ignored;
    long fsize_limit;
    const char *path_first;
    const char *mark;
} spawn_opts;

static const int k_test_signals[] = {SIGHUP,  SIGINT,  SIGQUIT, SIGTERM, SIGPIPE,   SIGALRM,
                                     SIGUSR1, SIGUSR2, SIGXCPU, SIGXFSZ, SIGVTALRM, SIGPROF};

/* Start argv (argv[0] the program) in a process group of its own, stderr
 * to err_path; *stdout_rd the read end of its standard output with
 * stdout_pipe. Every test signal starts at its default action, then the
 * ones in o->ignored ignored (as nohup or a shell's background job does). */
static pid_t spawn_cmd(char *const argv[], const spawn_opts *o, const char *err_path, int *stdout_rd)
{
    int fds[2] = {-1, -1};
    if (o->stdout_pipe && pipe(fds) != 0) return -1;
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        setpgid(0, 0);
        int fe = open(err_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        int fi = open("/dev/null", O_RDWR);
        if (fe < 0 || fi < 0 || dup2(fe, 2) < 0 || dup2(fi, 0) < 0) _exit(126);
        if (dup2(o->stdout_pipe ? fds[1] : fi, 1) < 0) _exit(126);
        if (o->stdout_pipe) {
            close(fds[0]);
            close(fds[1]);
        }
        for (size_t i = 0; i < sizeof k_test_signals / sizeof k_test_signals[0]; ++i)
            signal(k_test_signals[i], SIG_DFL);
        for (int i = 0; i < o->n_ignored; ++i) signal(o->ignored[i], SIG_IGN);
        sigset_t none;
        sigemptyset(&none);
        sigprocmask(SIG_SETMASK, &none, NULL);
        struct rlimit no_core = {0, 0};
        setrlimit(RLIMIT_CORE, &no_core);
        if (o->fsize_limit > 0) {
            struct rlimit fsize = {(rlim_t)o->fsize_limit, (rlim_t)o->fsize_limit};
            setrlimit(RLIMIT_FSIZE, &fsize);
        }
        if (o->path_first) {
            const char *old = getenv("PATH");
            char path[8192];
            snprintf(path, sizeof path, "%s:%s", o->path_first, old ? old : "/usr/bin:/bin");
            setenv("PATH", path, 1);
        }
        if (o->mark) setenv("EMGYRO_TEST_MARK", o->mark, 1);
        if (o->cwd && chdir(o->cwd) != 0) _exit(126);
        execv(argv[0], argv);
        _exit(127);
    }
    setpgid(pid, pid);
    if (o->stdout_pipe) {
        close(fds[1]);
        *stdout_rd = fds[0];
    }
    return pid;
}

/* Wait for the child (a last-resort bound of 120 s, then SIGKILL and a
 * failure); its status. Then kill what is left of its group (a stand-in
 * gnuplot the command did not stop). */
static int wait_child(pid_t pid)
{
    int status = 0;
    for (long waited_ms = 0;; waited_ms += 5) {
        pid_t w = waitpid(pid, &status, WNOHANG);
        if (w == pid) break;
        if (waited_ms > 120000) {
            kill(-pid, SIGKILL);
            waitpid(pid, &status, 0);
            fail_msg("the command did not end within 120 s");
        }
        rel_sleep_ms(5); /* polling interval of the child's exit, not a margin */
    }
    kill(-pid, SIGKILL);
    return status;
}

/* Read from fd until `want` bytes came (1: its first rows) or end of file;
 * the bytes read. */
static long read_some(int fd, long want)
{
    char buf[65536];
    long got = 0;
    while (want < 0 || got < want) {
        ssize_t n = read(fd, buf, sizeof buf);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        got += n;
    }
    return got;
}

/* Wait (no sleep as a margin: polling for the file) until `path` exists,
 * failing if the child ends first. */
static void wait_for_path(const char *path, pid_t pid, const char *err_path)
{
    for (long waited_ms = 0; file_size(path) < 0; waited_ms += 2) {
        int status;
        if (waitpid(pid, &status, WNOHANG) == pid) {
            char *text = rel_slurp(err_path);
            fail_msg("the command ended (status %d) before %s appeared; its stderr:\n%s", status, path, text);
        }
        if (waited_ms > 120000) fail_msg("%s did not appear within 120 s", path);
        rel_sleep_ms(2);
    }
}

typedef struct sig_fixture {
    char dir[4096];
    char out_dir[4200], old_dir[4200], cap_dir[4200], bin_dir[4200];
    char err[4300], mark[4300], scene[1024];
} sig_fixture;

/* A stand-in gnuplot: at the command's `load` it marks that the plot's
 * temporary files exist (the PNG's, the script, the data) and waits. */
static void fixture_init(sig_fixture *f)
{
    assert_int_equal(rel_tmpdir(f->dir, sizeof f->dir), 0);
    rel_join(f->out_dir, sizeof f->out_dir, f->dir, "out");
    rel_join(f->old_dir, sizeof f->old_dir, f->dir, "out.old");
    rel_join(f->cap_dir, sizeof f->cap_dir, f->dir, "cap");
    rel_join(f->bin_dir, sizeof f->bin_dir, f->dir, "bin");
    rel_join(f->err, sizeof f->err, f->cap_dir, "err");
    rel_join(f->mark, sizeof f->mark, f->cap_dir, "gnuplot-loading");
    assert_int_equal(mkdir(f->out_dir, 0755), 0);
    assert_int_equal(mkdir(f->cap_dir, 0755), 0);
    assert_int_equal(mkdir(f->bin_dir, 0755), 0);
    char gp[4300];
    rel_join(gp, sizeof gp, f->bin_dir, "gnuplot");
    static const char script[] = "#!/bin/sh\n"
                                 "while IFS= read -r line; do\n"
                                 "  case \"$line\" in load*) : > \"$EMGYRO_TEST_MARK\"; exec sleep 600;; esac\n"
                                 "done\n";
    assert_int_equal(rel_write_file(gp, script, strlen(script)), 0);
    assert_int_equal(chmod(gp, 0755), 0);
    snprintf(f->scene, sizeof f->scene, "%s/lagrange-top.json", EMGYRO_SCENES_DIR);
}

static void assert_empty_dir(const char *dir, const char *when)
{
    if (count_files(dir) != 0) {
        print_files(dir);
        fail_msg("files left in %s %s", dir, when);
    }
}

/* Every catchable signal whose default action ends the process (and the
 * first real-time one), sent while gnuplot draws: the plot's named
 * temporary files are removed, and the command dies of that signal, with
 * a line saying why (none for SIGPIPE, as pipeline tools). */
static void test_every_fatal_signal_cleans_up(void **unused)
{
    (void)unused;
    sig_fixture f;
    fixture_init(&f);
    char png[4300];
    rel_join(png, sizeof png, f.out_dir, "p.png");
    int sigs[sizeof k_test_signals / sizeof k_test_signals[0] + 1];
    size_t n = 0;
    for (; n < sizeof k_test_signals / sizeof k_test_signals[0]; ++n) sigs[n] = k_test_signals[n];
    sigs[n++] = SIGRTMIN;
    for (size_t i = 0; i < n; ++i) {
        char *argv[] = {EMGYRO_BIN, "run", f.scene, "--t-end", "0.05", "--plot", png, NULL};
        spawn_opts o = {f.cap_dir, 0, NULL, 0, 0, f.bin_dir, f.mark};
        pid_t pid = spawn_cmd(argv, &o, f.err, NULL);
        assert_true(pid > 0);
        wait_for_path(f.mark, pid, f.err);
        assert_true(count_files(f.out_dir) >= 1); /* the PNG's temporary (and the script's) */
        assert_int_equal(kill(pid, sigs[i]), 0);
        int status = wait_child(pid);
        char *err = rel_slurp(f.err);
        if (!WIFSIGNALED(status) || WTERMSIG(status) != sigs[i])
            fail_msg("signal %d: expected death by it, status %d, stderr: %s", sigs[i], status, err);
        if (sigs[i] != SIGPIPE && !strstr(err, "stopped, no partial output file left"))
            fail_msg("signal %d: no message: %s", sigs[i], err);
        if (sigs[i] == SIGPIPE && err[0]) fail_msg("SIGPIPE: a message: %s", err);
        free(err);
        assert_empty_dir(f.out_dir, "after the signal");
        unlink(f.mark);
    }
    rel_rmdir(f.dir);
}

/* `mv out out.old; mkdir out` while gnuplot draws, then SIGTERM: the
 * temporary files are removed where they are (out.old), none in out. */
static void test_moved_folder_signal(void **unused)
{
    (void)unused;
    sig_fixture f;
    fixture_init(&f);
    char png[4300];
    rel_join(png, sizeof png, f.out_dir, "p.png");
    char *argv[] = {EMGYRO_BIN, "run", f.scene, "--t-end", "0.05", "--plot", png, NULL};
    spawn_opts o = {f.cap_dir, 0, NULL, 0, 0, f.bin_dir, f.mark};
    pid_t pid = spawn_cmd(argv, &o, f.err, NULL);
    assert_true(pid > 0);
    wait_for_path(f.mark, pid, f.err);
    assert_true(count_files(f.out_dir) >= 1);
    assert_int_equal(rename(f.out_dir, f.old_dir), 0);
    assert_int_equal(mkdir(f.out_dir, 0755), 0);
    assert_int_equal(kill(pid, SIGTERM), 0);
    int status = wait_child(pid);
    assert_true(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM);
    assert_empty_dir(f.old_dir, "(the moved folder) after SIGTERM");
    assert_empty_dir(f.out_dir, "(the new folder) after SIGTERM");
    rel_rmdir(f.dir);
}

/* `run --csv - --json out/o.json` with its standard output a pipe this
 * test reads: the run cannot end before the test has read its 400 KB of
 * rows (a pipe holds 64 KB), so what the test does after the first rows
 * happens during the run. */
static pid_t start_piped_run(sig_fixture *f, const int *ignored, int n_ignored, int *rd)
{
    char json[4300];
    rel_join(json, sizeof json, f->out_dir, "o.json");
    static char json_arg[4300];
    snprintf(json_arg, sizeof json_arg, "%s", json);
    char *argv[] = {EMGYRO_BIN, "run", f->scene, "--t-end", "20", "--csv", "-", "--json", json_arg, NULL};
    spawn_opts o = {f->cap_dir, 1, ignored, n_ignored, 0, NULL, NULL};
    pid_t pid = spawn_cmd(argv, &o, f->err, rd);
    assert_true(pid > 0);
    assert_true(read_some(*rd, 1) >= 1); /* its outputs are open: it writes rows */
    return pid;
}

/* The reader of standard output goes away (`| head -c 100`): death by
 * SIGPIPE (141 in a shell), nothing left; with SIGPIPE ignored, exit 1
 * saying "Broken pipe", nothing left. */
static void test_sigpipe(void **unused)
{
    (void)unused;
    sig_fixture f;
    fixture_init(&f);
    for (int ignored = 0; ignored <= 1; ++ignored) {
        int rd = -1, sig = SIGPIPE;
        pid_t pid = start_piped_run(&f, &sig, ignored, &rd);
        close(rd);
        int status = wait_child(pid);
        char *err = rel_slurp(f.err);
        if (!ignored && (!WIFSIGNALED(status) || WTERMSIG(status) != SIGPIPE))
            fail_msg("reader gone: expected death by SIGPIPE, status %d: %s", status, err);
        if (ignored && (!WIFEXITED(status) || WEXITSTATUS(status) != 1 || !strstr(err, "Broken pipe")))
            fail_msg("reader gone, SIGPIPE ignored: expected exit 1 and Broken pipe, status %d: %s", status, err);
        free(err);
        assert_empty_dir(f.out_dir, ignored ? "(EPIPE)" : "(SIGPIPE)");
    }
    rel_rmdir(f.dir);
}

/* A file size limit of 20 KB under a 400 KB CSV: death by SIGXFSZ with
 * nothing left; with SIGXFSZ ignored, exit 1 "File too large" (EFBIG, as a
 * full disk is reported), nothing left. */
static void test_file_size_limit(void **unused)
{
    (void)unused;
    sig_fixture f;
    fixture_init(&f);
    char csv[4300];
    rel_join(csv, sizeof csv, f.out_dir, "o.csv");
    for (int ignored = 0; ignored <= 1; ++ignored) {
        char *argv[] = {EMGYRO_BIN, "run", f.scene, "--t-end", "20", "--csv", csv, NULL};
        int sig = SIGXFSZ;
        spawn_opts o = {f.cap_dir, 0, &sig, ignored, 20000, NULL, NULL};
        pid_t pid = spawn_cmd(argv, &o, f.err, NULL);
        assert_true(pid > 0);
        int status = wait_child(pid);
        char *err = rel_slurp(f.err);
        if (!ignored && (!WIFSIGNALED(status) || WTERMSIG(status) != SIGXFSZ))
            fail_msg("file size limit: expected death by SIGXFSZ, status %d: %s", status, err);
        if (ignored && (!WIFEXITED(status) || WEXITSTATUS(status) != 1 || !strstr(err, "File too large")))
            fail_msg("file size limit, SIGXFSZ ignored: expected exit 1, File too large; status %d: %s", status, err);
        free(err);
        assert_empty_dir(f.out_dir, ignored ? "(EFBIG)" : "(SIGXFSZ)");
    }
    rel_rmdir(f.dir);
}

/* SIGKILL during the run: no file under any name (the output has none
 * until it is complete). */
static void test_sigkill_leaves_nothing(void **unused)
{
    (void)unused;
    sig_fixture f;
    fixture_init(&f);
    int rd = -1;
    pid_t pid = start_piped_run(&f, NULL, 0, &rd);
    assert_int_equal(kill(pid, SIGKILL), 0);
    int status = wait_child(pid);
    close(rd);
    assert_true(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
    assert_empty_dir(f.out_dir, "after SIGKILL");
    rel_rmdir(f.dir);
}

/* Started with SIGHUP (nohup), SIGINT (a background job) or SIGTERM
 * ignored, the run ignores it: signalled during the run, it completes,
 * exit 0, with its summary written. */
static void test_ignored_signal_stays_ignored(void **unused)
{
    (void)unused;
    sig_fixture f;
    fixture_init(&f);
    static const int sigs[] = {SIGHUP, SIGINT, SIGTERM};
    char json[4300];
    rel_join(json, sizeof json, f.out_dir, "o.json");
    for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; ++i) {
        int rd = -1;
        pid_t pid = start_piped_run(&f, &sigs[i], 1, &rd);
        assert_int_equal(kill(pid, sigs[i]), 0);
        long rows = read_some(rd, -1);
        close(rd);
        int status = wait_child(pid);
        char *err = rel_slurp(f.err);
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
            fail_msg("signal %d ignored at start: status %d, stderr: %s", sigs[i], status, err);
        free(err);
        assert_true(rows > 100000);
        assert_true(file_contains(json, "\"engine\""));
        unlink(json);
        assert_empty_dir(f.out_dir, "after the run");
    }
    rel_rmdir(f.dir);
}

/* `mv out out.old; mkdir out` during `run --json out/o.json`: the summary
 * goes where it was asked for when the run began (out.old/o.json, the
 * folder it was opened in), nothing in the new out, no temporary file. */
static void test_moved_folder_finishes(void **unused)
{
    (void)unused;
    sig_fixture f;
    fixture_init(&f);
    int rd = -1;
    pid_t pid = start_piped_run(&f, NULL, 0, &rd);
    assert_int_equal(rename(f.out_dir, f.old_dir), 0);
    assert_int_equal(mkdir(f.out_dir, 0755), 0);
    read_some(rd, -1);
    close(rd);
    int status = wait_child(pid);
    char *err = rel_slurp(f.err);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) fail_msg("moved folder: status %d, stderr: %s", status, err);
    free(err);
    char json[4300];
    rel_join(json, sizeof json, f.old_dir, "o.json");
    assert_true(file_contains(json, "\"engine\""));
    assert_int_equal(count_files(f.old_dir), 1);
    assert_empty_dir(f.out_dir, "(the new folder)");
    rel_rmdir(f.dir);
}

/* A temporary name of a killed run (out/o.json.tmp-XXXXXX) is named by the
 * next run on that output, which says it may be removed, and is left. */
static void test_leftover_named(void **unused)
{
    (void)unused;
    sig_fixture f;
    fixture_init(&f);
    char json[4300], left[4300];
    rel_join(json, sizeof json, f.out_dir, "o.json");
    rel_join(left, sizeof left, f.out_dir, "o.json.tmp-Ab3dE9");
    assert_int_equal(rel_write_file(left, "{", 1), 0);
    char *argv[] = {EMGYRO_BIN, "run", f.scene, "--t-end", "0.05", "--json", json, NULL};
    spawn_opts o = {f.cap_dir, 0, NULL, 0, 0, NULL, NULL};
    pid_t pid = spawn_cmd(argv, &o, f.err, NULL);
    int status = wait_child(pid);
    char *err = rel_slurp(f.err);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !strstr(err, "o.json.tmp-Ab3dE9") ||
        !strstr(err, "may remove"))
        fail_msg("leftover: status %d, stderr: %s", status, err);
    free(err);
    assert_true(file_size(left) == 1);
    assert_true(file_contains(json, "\"engine\""));
    rel_rmdir(f.dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_signals_leave_no_file),
        cmocka_unit_test(test_every_fatal_signal_cleans_up),
        cmocka_unit_test(test_moved_folder_signal),
        cmocka_unit_test(test_sigpipe),
        cmocka_unit_test(test_file_size_limit),
        cmocka_unit_test(test_sigkill_leaves_nothing),
        cmocka_unit_test(test_ignored_signal_stays_ignored),
        cmocka_unit_test(test_moved_folder_finishes),
        cmocka_unit_test(test_leftover_named),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
