/* The `emgyro` command's outputs: what sits at an output path survives the
 * way it should (a character device or FIFO is written in place, a symlink
 * is followed and kept, a regular file is replaced whole, keeping its owner,
 * and an unwritable one refused), `-` and /dev/fd/1 are standard output, and
 * a name of 250 characters works. Runs as root too (CI does): nothing here
 * relies on permissions. The outputs refused, and a failed write to
 * standard output: test_cli_outputs_refused.c. */
#include "cli_outputs.h"

static void test_dash_and_dev_fd_are_stdout(void **state)
{
    (void)state;
    static const char *const names[] = {"-", "/dev/fd/1", "/proc/self/fd/1"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        proc_result r;
        run_csv(&r, names[i]);
        if (r.exit_status != 0) fail_msg("--csv %s: exit %d: %s", names[i], r.exit_status, r.err);
        assert_true(strncmp(r.out, CSV_HEADER, strlen(CSV_HEADER)) == 0);
        assert_int_equal(count_lines(r.out), 7);
        proc_free(&r);
    }
    assert_no_tmp_left();
}

/* A character device is written in place: a symlink to /dev/null stays a
 * symlink and /dev/null a device; as root, a device node made here stays a
 * device (mknod needs root: skipped otherwise). */
static void test_char_device_in_place(void **state)
{
    (void)state;
    char link[4096], node[4096];
    scratch_file(link, sizeof link, "null-link");
    assert_int_equal(symlink("/dev/null", link), 0);
    proc_result r;
    run_csv(&r, link);
    if (r.exit_status != 0) fail_msg("--csv %s: exit %d: %s", link, r.exit_status, r.err);
    proc_free(&r);
    struct stat sb;
    assert_int_equal(lstat(link, &sb), 0);
    assert_true(S_ISLNK(sb.st_mode));
    assert_int_equal(stat("/dev/null", &sb), 0);
    assert_true(S_ISCHR(sb.st_mode));
    scratch_file(node, sizeof node, "null-node");
    if (mknod(node, S_IFCHR | 0666, makedev(1, 3)) == 0) {
        run_csv(&r, node);
        if (r.exit_status != 0) fail_msg("--csv %s: exit %d: %s", node, r.exit_status, r.err);
        proc_free(&r);
        assert_int_equal(lstat(node, &sb), 0);
        assert_true(S_ISCHR(sb.st_mode));
        /* /dev/full as a node here: in place, so the write fails and says why */
        char full[4096];
        scratch_file(full, sizeof full, "full-node");
        assert_int_equal(mknod(full, S_IFCHR | 0666, makedev(1, 7)), 0);
        run_csv(&r, full);
        assert_int_equal(r.exit_status, 1);
        assert_non_null(strstr(r.err, "No space left on device"));
        assert_null(strstr(r.err, "engine"));
        proc_free(&r);
        assert_int_equal(lstat(full, &sb), 0);
        assert_true(S_ISCHR(sb.st_mode));
        remove(full);
        remove(node);
    } else {
        print_message("mknod: %s (not root): device nodes of the scratch folder not tested\n", strerror(errno));
    }
    remove(link);
    assert_no_tmp_left();
}

/* A FIFO is written in place (the reader gets the CSV, the FIFO stays);
 * with no reader the command refuses at once instead of blocking. */
static void test_fifo_in_place(void **state)
{
    (void)state;
    char fifo[4096];
    scratch_file(fifo, sizeof fifo, "pipe.csv");
    assert_int_equal(mkfifo(fifo, 0600), 0);
    proc_result r;
    run_csv(&r, fifo);
    assert_int_equal(r.exit_status, 1);
    assert_non_null(strstr(r.err, "pipe.csv: a named pipe (FIFO) with no reader"));
    proc_free(&r);
    /* a reader first (non-blocking open needs no writer); the 1 KB of CSV
     * fits the pipe's buffer, so the command finishes before we read */
    int rd = open(fifo, O_RDONLY | O_NONBLOCK);
    assert_true(rd >= 0);
    run_csv(&r, fifo);
    if (r.exit_status != 0) fail_msg("--csv FIFO: exit %d: %s", r.exit_status, r.err);
    proc_free(&r);
    char buf[8192];
    ssize_t n = read(rd, buf, sizeof buf - 1);
    close(rd);
    assert_true(n > 0);
    buf[n] = '\0';
    assert_true(strncmp(buf, CSV_HEADER, strlen(CSV_HEADER)) == 0);
    assert_int_equal(count_lines(buf), 7);
    struct stat sb;
    assert_int_equal(lstat(fifo, &sb), 0);
    assert_true(S_ISFIFO(sb.st_mode));
    remove(fifo);
    assert_no_tmp_left();
}

/* A reader of the FIFO `fifo` that behaves as `cat fifo > copy`: it stops
 * at the first end of file, i.e. when the last writer that came closes
 * (poll reports POLLHUP only after a writer has been there). Started and
 * open before it returns (it says so through a pipe), so the command
 * finds its reader. */
static pid_t fifo_reader_start(const char *fifo, const char *copy)
{
    int ready[2];
    assert_int_equal(pipe(ready), 0);
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        close(ready[0]);
        int rd = open(fifo, O_RDONLY | O_NONBLOCK);
        int out = open(copy, O_WRONLY | O_CREAT | O_TRUNC, 0600);
        if (rd < 0 || out < 0 || write(ready[1], "r", 1) != 1) _exit(126);
        close(ready[1]);
        char buf[65536];
        for (;;) {
            struct pollfd p = {rd, POLLIN, 0};
            if (poll(&p, 1, -1) < 0) {
                if (errno == EINTR) continue;
                _exit(125);
            }
            ssize_t n = read(rd, buf, sizeof buf);
            if (n == 0) _exit(0); /* end of file */
            if (n < 0) {
                if (errno == EAGAIN || errno == EINTR) continue;
                _exit(124);
            }
            if (write(out, buf, (size_t)n) != n) _exit(123);
        }
    }
    close(ready[1]);
    char c = 0;
    assert_int_equal(read(ready[0], &c, 1), 1);
    close(ready[0]);
    return pid;
}

/* An output that is a FIFO with a reader that stops at its first end of
 * file (`mkfifo p.csv; cat p.csv > copy &`) gets the whole output: the
 * check before the work does not open it (a close would be that end of
 * file). compare --plot with the plot's CSV a FIFO, and with the PNG one
 * (gnuplot writes it while the command keeps it open). */
static void test_fifo_reader_gets_whole_output(void **state)
{
    (void)state;
    char png[4096], csv[4096], copy[4096];
    scratch_file(png, sizeof png, "fifo-plot.png");
    scratch_file(csv, sizeof csv, "fifo-plot.csv");
    scratch_file(copy, sizeof copy, "fifo-copy");
    /* the CSV as a regular file: what the reader must get, byte for byte */
    char ref_png[4096], ref_csv[4096];
    scratch_file(ref_png, sizeof ref_png, "regular-plot.png");
    scratch_file(ref_csv, sizeof ref_csv, "regular-plot.csv");
    proc_result r;
    assert_int_equal(
        proc_run(&r, g_scratch, NULL, NULL,
                 (const char *[]){"compare", g_scene, "--engines", "rk4", "--t-end", "0.05", "--plot", ref_png, NULL}),
        0);
    if (r.exit_status != 0) fail_msg("compare --plot %s: exit %d: %s", ref_png, r.exit_status, r.err);
    proc_free(&r);
    char *expected_csv = proc_slurp(ref_csv);
    assert_true(strncmp(expected_csv, "t,reference.g0.w_norm,", 22) == 0);
    for (int png_is_fifo = 0; png_is_fifo <= 1; ++png_is_fifo) {
        const char *fifo = png_is_fifo ? png : csv;
        assert_int_equal(mkfifo(fifo, 0600), 0);
        pid_t reader = fifo_reader_start(fifo, copy);
        assert_int_equal(
            proc_run(&r, g_scratch, NULL, NULL,
                     (const char *[]){"compare", g_scene, "--engines", "rk4", "--t-end", "0.05", "--plot", png, NULL}),
            0);
        int status = 0;
        assert_int_equal(waitpid(reader, &status, 0), reader);
        assert_true(WIFEXITED(status) && WEXITSTATUS(status) == 0);
        if (r.exit_status != 0) fail_msg("compare --plot with %s a FIFO: exit %d: %s", fifo, r.exit_status, r.err);
        char *text = proc_slurp(copy);
        if (png_is_fifo) {
            /* a whole PNG: its signature first, its IEND chunk last */
            size_t n = 0;
            FILE *f = fopen(copy, "rb");
            assert_non_null(f);
            unsigned char buf[1 << 16];
            unsigned char last[12] = {0};
            size_t got;
            while ((got = fread(buf, 1, sizeof buf, f)) > 0) {
                if (n == 0) assert_memory_equal(buf, "\x89PNG\r\n\x1a\n", 8);
                n += got;
                if (got >= 12) memcpy(last, buf + got - 12, 12);
            }
            fclose(f);
            assert_true(n > 1000);
            assert_memory_equal(last + 4, "IEND", 4);
        } else {
            if (strcmp(text, expected_csv) != 0) fail_msg("the FIFO's reader got: \"%.60s\"", text);
        }
        free(text);
        proc_free(&r);
        struct stat sb;
        assert_int_equal(lstat(fifo, &sb), 0);
        assert_true(S_ISFIFO(sb.st_mode));
        remove(png);
        remove(csv);
        remove(copy);
    }
    free(expected_csv);
    remove(ref_png);
    remove(ref_csv);
    assert_no_tmp_left();
}

/* A symlink is followed: its target is replaced (keeping the target's
 * permissions), the link stays a link; a dangling link creates its target. */
static void test_symlink_followed(void **state)
{
    (void)state;
    char target[4096], link[4096], dangling[4096], new_target[4096];
    scratch_file(target, sizeof target, "target.csv");
    scratch_file(link, sizeof link, "link.csv");
    assert_int_equal(write_text(target, "old\n"), 0);
    assert_int_equal(chmod(target, 0640), 0);
    assert_int_equal(symlink("target.csv", link), 0);
    proc_result r;
    run_csv(&r, link);
    if (r.exit_status != 0) fail_msg("--csv link: exit %d: %s", r.exit_status, r.err);
    proc_free(&r);
    struct stat sb;
    assert_int_equal(lstat(link, &sb), 0);
    assert_true(S_ISLNK(sb.st_mode));
    assert_int_equal(lstat(target, &sb), 0);
    assert_true(S_ISREG(sb.st_mode));
    assert_int_equal(sb.st_mode & 0777, 0640);
    char *text = proc_slurp(target);
    assert_true(strncmp(text, CSV_HEADER, strlen(CSV_HEADER)) == 0);
    assert_int_equal(count_lines(text), 7);
    free(text);

    scratch_file(dangling, sizeof dangling, "dangling.csv");
    scratch_file(new_target, sizeof new_target, "created.csv");
    assert_int_equal(symlink("created.csv", dangling), 0);
    run_csv(&r, dangling);
    if (r.exit_status != 0) fail_msg("--csv dangling link: exit %d: %s", r.exit_status, r.err);
    proc_free(&r);
    assert_int_equal(lstat(dangling, &sb), 0);
    assert_true(S_ISLNK(sb.st_mode));
    text = proc_slurp(new_target);
    assert_int_equal(count_lines(text), 7);
    free(text);
    remove(link);
    remove(target);
    remove(dangling);
    remove(new_target);
    assert_no_tmp_left();
}

/* A name of 250 characters (legal: the limit is 255) is written; the
 * temporary name is cut to fit. */
static void test_long_output_name(void **state)
{
    (void)state;
    char name[256], path[4096];
    memset(name, 'n', 250);
    memcpy(name + 246, ".csv", 5);
    scratch_file(path, sizeof path, name);
    proc_result r;
    run_csv(&r, path);
    if (r.exit_status != 0) fail_msg("--csv <250 characters>: exit %d: %s", r.exit_status, r.err);
    proc_free(&r);
    assert_true(file_exists(path));
    char *text = proc_slurp(path);
    assert_int_equal(count_lines(text), 7);
    free(text);
    remove(path);
    assert_no_tmp_left();
}

/* uid and gid of the user "nobody" on Debian, for the tests run as root */
#define NOBODY_ID 65534

/* Run `emgyro run SCENE --t-end 0.05 --csv csv` as uid/gid NOBODY_ID (no
 * supplementary groups), in folder `dir`; returns the exit status (128 +
 * signal), stderr in err_out (malloc'd). Needs root. */
static int run_csv_as_nobody(const char *dir, const char *scene, const char *csv, char **err_out)
{
    char err_path[4096];
    snprintf(err_path, sizeof err_path, "%s/.stderr", dir);
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        int fe = open(err_path, O_WRONLY | O_CREAT | O_TRUNC, 0666);
        int fo = open("/dev/null", O_WRONLY);
        if (fe < 0 || fo < 0 || fchown(fe, NOBODY_ID, NOBODY_ID) != 0) _exit(126);
        dup2(fe, 2);
        dup2(fo, 1);
        if (chdir(dir) != 0 || setgroups(0, NULL) != 0 || setgid(NOBODY_ID) != 0 || setuid(NOBODY_ID) != 0) _exit(126);
        execl(EMGYRO_CLI_EXE, EMGYRO_CLI_EXE, "run", scene, "--t-end", "0.05", "--csv", csv, (char *)NULL);
        _exit(127);
    }
    int status = 0;
    if (waitpid(pid, &status, 0) < 0) return -1;
    *err_out = proc_slurp(err_path);
    remove(err_path);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/* Replacing a file keeps its owner, group and mode where the process may:
 * as root, over nobody's 0640 file, the new CSV is nobody's, 0640. As an
 * ordinary user (nobody, privileges dropped in a child), one's own 0444
 * file is refused as cp refuses it (exit 2, the file untouched), while
 * one's own 0644 file is replaced. Skipped unless root. */
static void test_replace_keeps_owner_refuses_unwritable(void **state)
{
    (void)state;
    if (geteuid() != 0) {
        print_message("not root: the owner of a replaced file and the privilege drop not tested\n");
        skip();
    }
    char target[4096];
    scratch_file(target, sizeof target, "owned.csv");
    assert_int_equal(write_text(target, "old\n"), 0);
    assert_int_equal(chown(target, NOBODY_ID, NOBODY_ID), 0);
    assert_int_equal(chmod(target, 0640), 0);
    proc_result r;
    run_csv(&r, target);
    if (r.exit_status != 0) fail_msg("--csv %s: exit %d: %s", target, r.exit_status, r.err);
    proc_free(&r);
    struct stat sb;
    assert_int_equal(stat(target, &sb), 0);
    assert_int_equal(sb.st_uid, NOBODY_ID);
    assert_int_equal(sb.st_gid, NOBODY_ID);
    assert_int_equal(sb.st_mode & 07777, 0640);
    char *text = proc_slurp(target);
    assert_int_equal(count_lines(text), 7);
    free(text);
    remove(target);

    /* a folder nobody may write, with nobody's files and a scene it can read */
    char dir[2048], scene[4096], ro[4096], rw[4096];
    scratch_file(dir, sizeof dir, "nobody");
    assert_int_equal(mkdir(dir, 0755), 0);
    assert_int_equal(chown(dir, NOBODY_ID, NOBODY_ID), 0);
    assert_int_equal(chmod(g_scratch, 0755), 0); /* nobody passes through the scratch folder */
    snprintf(scene, sizeof scene, "%s/scene.json", dir);
    text = proc_slurp(g_scene);
    assert_int_equal(write_text(scene, text), 0);
    free(text);
    snprintf(ro, sizeof ro, "%s/ro.csv", dir);
    snprintf(rw, sizeof rw, "%s/rw.csv", dir);
    const char *const files[] = {ro, rw};
    for (int i = 0; i < 2; ++i) {
        assert_int_equal(write_text(files[i], "old\n"), 0);
        assert_int_equal(chown(files[i], NOBODY_ID, NOBODY_ID), 0);
        assert_int_equal(chmod(files[i], i == 0 ? 0444 : 0644), 0);
    }
    char *err = NULL;
    int rc = run_csv_as_nobody(dir, scene, ro, &err);
    if (rc != 2 || !strstr(err, "ro.csv") || !strstr(err, "not writable by you") || !strstr(err, "0444"))
        fail_msg("as nobody, --csv over its own 0444 file: exit %d: %s", rc, err);
    free(err);
    text = proc_slurp(ro);
    assert_string_equal(text, "old\n");
    free(text);
    assert_int_equal(stat(ro, &sb), 0);
    assert_int_equal(sb.st_mode & 07777, 0444);
    rc = run_csv_as_nobody(dir, scene, rw, &err);
    if (rc != 0) fail_msg("as nobody, --csv over its own 0644 file: exit %d: %s", rc, err);
    free(err);
    text = proc_slurp(rw);
    assert_int_equal(count_lines(text), 7);
    free(text);
    assert_int_equal(stat(rw, &sb), 0);
    assert_int_equal(sb.st_uid, NOBODY_ID);
    assert_int_equal(sb.st_mode & 07777, 0644);
    assert_int_equal(dir_count_matching(dir, ".tmp-"), 0);
    assert_int_equal(chmod(g_scratch, 0700), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dash_and_dev_fd_are_stdout),
        cmocka_unit_test(test_char_device_in_place),
        cmocka_unit_test(test_fifo_in_place),
        cmocka_unit_test(test_symlink_followed),
        cmocka_unit_test(test_long_output_name),
        cmocka_unit_test(test_fifo_reader_gets_whole_output),
        cmocka_unit_test(test_replace_keeps_owner_refuses_unwritable),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
