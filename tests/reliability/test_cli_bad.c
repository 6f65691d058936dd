/* The command's side of the bad-input table (bad_inputs.h): every row is run
 * as `emgyro <word> <scene> <options>` (the binary of this build, so under
 * the sanitizer build it is the instrumented one), and must
 *   - exit normally (no signal, no hang: 120 s limit) with the row's status,
 *   - say what is wrong: stderr starts with "emgyro" and holds the row's text,
 *   - show no sanitizer report,
 *   - print no NaN or infinite number on stdout,
 *   - leave no file behind (no partial output, no temporary file). */
#include <dirent.h>
#include <string.h>
#include "emg_test.h"
#include "bad_inputs.h"
#include "rel_spawn.h"
#include "rel_tmp.h"

#ifndef EMGYRO_BIN
#error "EMGYRO_BIN: the path of the emgyro binary"
#endif

/* Replace every "{tmp}" of `in` by `tmp` and every "{scene}" by `scene`
 * into out[size]. */
static void subst_tmp(const char *in, const char *tmp, const char *scene, char *out, size_t size)
{
    size_t n = 0;
    out[0] = '\0';
    while (*in && n + 1 < size) {
        if (strncmp(in, "{tmp}", 5) == 0 || strncmp(in, "{scene}", 7) == 0) {
            int is_tmp = in[1] == 't';
            n += (size_t)snprintf(out + n, size - n, "%s", is_tmp ? tmp : scene);
            in += is_tmp ? 5 : 7;
            if (n >= size) n = size - 1;
        } else {
            out[n++] = *in++;
            out[n] = '\0';
        }
    }
}

/* Names in `dir` other than those listed (NULL-terminated) and "." / "..";
 * prints them and returns their count. */
static int stray_files(const char *dir, const char *const *expected, const char *row)
{
    DIR *d = opendir(dir);
    if (!d) return 0;
    int stray = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        int ok = 0;
        for (const char *const *x = expected; *x; ++x) ok |= strcmp(e->d_name, *x) == 0;
        if (!ok) {
            print_error("row \"%s\": left %s/%s behind\n", row, dir, e->d_name);
            ++stray;
        }
    }
    closedir(d);
    return stray;
}

/* A number printed as nan or inf by %.17g. */
static int has_nonfinite_text(const char *s)
{
    for (const char *p = s; *p; ++p) {
        if ((p == s || p[-1] == ',' || p[-1] == ' ' || p[-1] == '-' || p[-1] == '\n') &&
            (strncmp(p, "nan", 3) == 0 || strncmp(p, "inf", 3) == 0))
            return 1;
    }
    return 0;
}

static void test_bad_inputs_table(void **unused)
{
    (void)unused;
    rel_sanitizer_exit_codes();
    char tmp[4096];
    assert_int_equal(rel_tmpdir(tmp, sizeof tmp), 0);
    char work[4200], cap[4200], outdir[4300], scenes[4200];
    rel_join(work, sizeof work, tmp, "work"); /* the child's cwd: must stay empty */
    rel_join(cap, sizeof cap, tmp, "cap");    /* captured stdout / stderr */
    rel_join(scenes, sizeof scenes, tmp, "scenes");
    rel_join(outdir, sizeof outdir, tmp, "outdir");
    assert_int_equal(mkdir(work, 0755), 0);
    assert_int_equal(mkdir(cap, 0755), 0);
    assert_int_equal(mkdir(scenes, 0755), 0);
    assert_int_equal(mkdir(outdir, 0755), 0);
    char huge[4300];
    rel_join(huge, sizeof huge, scenes, "huge.json");
    assert_int_equal(rel_write_huge_file(huge), 0);

    int failures = 0;
    for (int i = 0; i < BAD_INPUT_COUNT; ++i) {
        const bad_input *row = &k_bad_inputs[i];
        char scene[4400];
        char *text = NULL;
        size_t len = 0;
        switch (row->special) {
        case REL_PLAIN:
            text = rel_scene_text(row->where, row->key, row->value);
            len = strlen(text);
            break;
        case REL_MANY_GYROS: text = rel_many_gyros_text(&len); break;
        case REL_DEEP_NESTING: text = rel_deep_text(100000, &len); break;
        case REL_DIRECTORY: snprintf(scene, sizeof scene, "%s", outdir); break;
        case REL_NO_FILE: rel_join(scene, sizeof scene, scenes, "no-such-scene.json"); break;
        case REL_FIFO:
            rel_join(scene, sizeof scene, scenes, "fifo.json");
            unlink(scene);
            assert_int_equal(mkfifo(scene, 0600), 0);
            break;
        case REL_HUGE_FILE: snprintf(scene, sizeof scene, "%s", huge); break;
        }
        if (text) {
            char name[32];
            snprintf(name, sizeof name, "row%03d.json", i);
            rel_join(scene, sizeof scene, scenes, name);
            assert_int_equal(rel_write_file(scene, text, len), 0);
            free(text);
        }
        /* argv: emgyro WORD SCENE OPTIONS... */
        char cli[8192];
        subst_tmp(row->cli, tmp, scene, cli, sizeof cli);
        char *argv[32];
        int argc = 0;
        argv[argc++] = EMGYRO_BIN;
        for (char *save = NULL, *tok = strtok_r(cli, " ", &save); tok && argc < 30; tok = strtok_r(NULL, " ", &save)) {
            argv[argc++] = tok;
            if (argc == 2) argv[argc++] = scene;
        }
        argv[argc] = NULL;

        pid_t pid = rel_start(argv, work, cap);
        assert_true(pid > 0);
        rel_result r = rel_wait(pid, 120.0, cap);
        if (getenv("REL_VERBOSE")) print_message("[%s] exit %d: %s", row->label, r.exit_status, r.err);
        int bad = 0;
        if (r.timed_out) {
            print_error("row \"%s\": no exit within 120 s (a hang)\n", row->label);
            bad = 1;
        } else if (r.signaled) {
            print_error("row \"%s\": killed by signal %d\n", row->label, r.term_signal);
            bad = 1;
        } else if (r.exit_status != row->exit_status) {
            print_error("row \"%s\": exit status %d, expected %d; stderr: %s\n", row->label, r.exit_status,
                        row->exit_status, r.err);
            bad = 1;
        }
        if (rel_sanitizer_report(r.err)) {
            print_error("row \"%s\": sanitizer report:\n%s\n", row->label, r.err);
            bad = 1;
        }
        if (strncmp(r.err, "emgyro", 6) != 0 || !strstr(r.err, row->needle)) {
            print_error("row \"%s\": stderr \"%s\" lacks \"%s\" (or does not start with \"emgyro\")\n", row->label,
                        r.err, row->needle);
            bad = 1;
        }
        /* a scene's control characters (ESC, ...) reach the terminal only escaped */
        for (const char *c = r.err; *c; ++c)
            if ((unsigned char)*c < 0x20 && *c != '\n') {
                print_error("row \"%s\": the control byte 0x%02X on stderr: %s\n", row->label, (unsigned char)*c,
                            r.err);
                bad = 1;
                break;
            }
        if (has_nonfinite_text(r.out)) {
            print_error("row \"%s\": a NaN or infinite number on stdout:\n%s\n", row->label, r.out);
            bad = 1;
        }
        static const char *const none[] = {NULL};
        static const char *const tmp_expected[] = {"work", "cap", "scenes", "outdir", NULL};
        bad |= stray_files(work, none, row->label) != 0;
        bad |= stray_files(outdir, none, row->label) != 0;
        bad |= stray_files(tmp, tmp_expected, row->label) != 0;
        failures += bad;
        rel_result_free(&r);
    }
    print_message("%d rows run against %s, %d failed\n", BAD_INPUT_COUNT, EMGYRO_BIN, failures);
    rel_rmdir(tmp);
    assert_int_equal(failures, 0);
    assert_true(BAD_INPUT_COUNT >= 40);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bad_inputs_table),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
