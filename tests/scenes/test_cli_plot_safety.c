/* Nothing a user gives reaches gnuplot as code: a scene's name (the plot's
 * title) with every control character and gnuplot's shell-command forms
 * (!cmd, system(), backquotes, set print '|cmd', load '<cmd', call,
 * shell), and output paths gnuplot would run as commands ('|cmd', '<cmd')
 * or that would break its script's lines. The real gnuplot draws here (the
 * tests are skipped without one): no marker file the would-be commands
 * create may appear, and the picture must still be drawn. */
#define _POSIX_C_SOURCE 200809L
#include "cli_proc.h"

#include "emg_test.h"

static char g_scratch[256]; /* per-program scratch folder (test fixture state) */
static char g_out[320];     /* the command's working folder: its outputs and nothing else */

static int setup(void **state)
{
    (void)state;
    snprintf(g_scratch, sizeof g_scratch, "/tmp/emgyro-plot-safety-XXXXXX");
    if (!mkdtemp(g_scratch)) return -1;
    snprintf(g_out, sizeof g_out, "%s/out", g_scratch);
    return mkdir(g_out, 0700) == 0 ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    scratch_remove(g_scratch);
    return 0;
}

/* Is gnuplot on PATH? */
static int have_gnuplot(void) { return system("command -v gnuplot > /dev/null 2>&1") == 0; }

static void out_clear(void)
{
    scratch_remove(g_out);
    assert_int_equal(mkdir(g_out, 0700), 0);
}

/* The names in g_out, sorted, joined by '|' into buf. */
static void out_names(char *buf, size_t size)
{
    char names[16][256];
    int n = 0;
    DIR *d = opendir(g_out);
    assert_non_null(d);
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0 && n < 16)
            snprintf(names[n++], sizeof names[0], "%s", e->d_name);
    closedir(d);
    for (int i = 1; i < n; ++i)
        for (int j = i; j > 0 && strcmp(names[j - 1], names[j]) > 0; --j) {
            char t[256];
            memcpy(t, names[j], sizeof t);
            memcpy(names[j], names[j - 1], sizeof t);
            memcpy(names[j - 1], t, sizeof t);
        }
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < n && used < size; ++i)
        used += (size_t)snprintf(buf + used, size - used, "%s%.255s", i ? "|" : "", names[i]);
}

/* No marker a would-be command makes, and no temporary file: in g_out and
 * in the scratch folder. */
static void assert_no_marker(void)
{
    static const char *const markers[] = {"PWNED", "P1", "P2", "P3", "P4", "P5", "P6"};
    for (size_t k = 0; k < sizeof markers / sizeof markers[0]; ++k) {
        char path[512];
        snprintf(path, sizeof path, "%s/%s", g_out, markers[k]);
        if (file_exists(path)) fail_msg("gnuplot ran a command from the input: %s appeared", path);
    }
    assert_int_equal(dir_count_matching(g_out, ".tmp-"), 0);
}

/* Is g_out/name a complete PNG: the signature, then chunks up to IEND
 * that end exactly at the end of the file? */
static int complete_png(const char *name)
{
    char path[4400];
    snprintf(path, sizeof path, "%s/%s", g_out, name);
    FILE *f = fopen(path, "rb");
    if (!f) return 0;
    unsigned char sig[8];
    int ok = fread(sig, 1, 8, f) == 8 && memcmp(sig, "\x89PNG\r\n\x1a\n", 8) == 0, iend = 0;
    while (ok && !iend) {
        unsigned char h[8];
        if (fread(h, 1, 8, f) != 8) {
            ok = 0;
            break;
        }
        long len = ((long)h[0] << 24) | ((long)h[1] << 16) | ((long)h[2] << 8) | (long)h[3];
        iend = memcmp(h + 4, "IEND", 4) == 0;
        ok = fseek(f, len + 4, SEEK_CUR) == 0;
    }
    long at = ftell(f);
    ok = ok && iend && fseek(f, 0, SEEK_END) == 0 && ftell(f) == at;
    fclose(f);
    return ok;
}

/* lagrange-top with "name" set to the JSON string literal `name_json`
 * (escapes included), written to the scratch folder; its path in out. */
static void hostile_scene(const char *name_json, char *out, size_t size)
{
    char src[1024];
    snprintf(src, sizeof src, "%s/lagrange-top.json", EMGYRO_SCENES_DIR);
    char *text = proc_slurp(src);
    const char *at = strstr(text, "\"name\": \"lagrange-top\"");
    assert_non_null(at);
    size_t head = (size_t)(at - text), cut = strlen("\"name\": \"lagrange-top\"");
    char *scene = malloc(strlen(text) + strlen(name_json) + 32);
    snprintf(scene, strlen(text) + strlen(name_json) + 32, "%.*s\"name\": \"%s\"%s", (int)head, text, name_json,
             text + head + cut);
    snprintf(out, size, "%s/hostile.json", g_scratch);
    assert_int_equal(write_text(out, scene), 0);
    free(scene);
    free(text);
}

/* Scene names as JSON literals: (1) every control character but the
 * newline, then a newline and a shell command (the loader refuses a name
 * with a control character: exit 2, nothing written); (2) each of
 * gnuplot's forms that run one, on one line, each behind a quote that
 * would end a single- or double-quoted string. */
static void name_every_control(char *buf, size_t size)
{
    size_t n = (size_t)snprintf(buf, size, "top");
    for (int c = 1; c < 0x20; ++c)
        if (c != '\n') n += (size_t)snprintf(buf + n, size - n, "\\u%04x", c);
    snprintf(buf + n, size - n, "\\u007f\\n!touch PWNED\\n#");
}

static const char k_name_forms[] = "x' ; !touch P1 ; print system('touch P2') ; `touch P3` ; \\\" ; "
                                   "set print '|touch P4' ; load '<touch P5' ; call '<touch P6';@P1";

/* compare and run --plot with the hostile names. The name with control
 * characters: exit 2 naming the field, nothing in the folder. The name
 * with gnuplot's forms: exit 0, the picture drawn (a complete PNG), and in
 * the folder only what the command writes (no marker file from a would-be
 * command). */
static void test_scene_name_is_data(void **state)
{
    (void)state;
    if (!have_gnuplot()) {
        print_message("skipped: no gnuplot on PATH (the test needs the real one)\n");
        skip();
    }
    char names[2][1024];
    name_every_control(names[0], sizeof names[0]);
    snprintf(names[1], sizeof names[1], "%s", k_name_forms);
    for (int k = 0; k < 2; ++k) {
        char scene[512], listing[1024];
        hostile_scene(names[k], scene, sizeof scene);
        const int refused = k == 0;
        proc_result r;
        assert_int_equal(
            proc_run(&r, g_scratch, g_out, NULL,
                     (const char *[]){"compare", scene, "--engines", "rk4", "--t-end", "0.5", "--plot", "p.png", NULL}),
            0);
        if (r.exit_status != (refused ? 2 : 0)) fail_msg("compare exit %d: %s", r.exit_status, r.err);
        if (refused) assert_non_null(strstr(r.err, "name: the control character U+0001"));
        assert_no_marker();
        out_names(listing, sizeof listing);
        assert_string_equal(listing, refused ? "" : "p.csv|p.png");
        if (!refused) assert_true(complete_png("p.png"));
        proc_free(&r);
        out_clear();
        assert_int_equal(proc_run(&r, g_scratch, g_out, NULL,
                                  (const char *[]){"run", scene, "--t-end", "0.5", "--plot", "p.png", "--quiet", NULL}),
                         0);
        if (r.exit_status != (refused ? 2 : 0)) fail_msg("run exit %d: %s", r.exit_status, r.err);
        assert_no_marker();
        out_names(listing, sizeof listing);
        assert_string_equal(listing, refused ? "" : "p.png");
        if (!refused) assert_true(complete_png("p.png"));
        proc_free(&r);
        out_clear();
    }
}

/* An output path with a control character is refused before any work
 * (exit 2, naming --plot and the byte), for run and compare: gnuplot could
 * not be given it as one file name. Nothing is written. */
static void test_control_character_in_path_refused(void **state)
{
    (void)state;
    char scene[1024];
    snprintf(scene, sizeof scene, "%s/lagrange-top.json", EMGYRO_SCENES_DIR);
    for (int c = 1; c <= 0x7f; ++c) {
        if (c >= 0x20 && c < 0x7f) continue;
        char path[64], expected[96];
        snprintf(path, sizeof path, "a%c!touch PWNED%c#.png", c, c);
        snprintf(expected, sizeof expected, "holds the control character 0x%02x at byte 1", c);
        for (int cmd = 0; cmd < 2; ++cmd) {
            proc_result r;
            assert_int_equal(proc_run(&r, g_scratch, g_out, NULL,
                                      cmd ? (const char *[]){"compare", scene, "--engines", "rk4", "--t-end", "0.5",
                                                             "--plot", path, NULL}
                                          : (const char *[]){"run", scene, "--t-end", "0.5", "--plot", path, NULL}),
                             0);
            assert_int_equal(r.exit_status, 2);
            assert_non_null(strstr(r.err, "--plot"));
            assert_non_null(strstr(r.err, expected));
            if (c != '\n') assert_null(strchr(r.err, c)); /* the path is shown escaped: no raw control byte */
            char listing[1024];
            out_names(listing, sizeof listing);
            assert_string_equal(listing, "");
            proc_free(&r);
        }
    }
}

/* Paths that gnuplot runs as commands when they start a file name ('|'
 * in set output, '<' in load and plot): written as files of those names,
 * the command never run. */
static void test_pipe_path_is_a_file(void **state)
{
    (void)state;
    if (!have_gnuplot()) {
        print_message("skipped: no gnuplot on PATH (the test needs the real one)\n");
        skip();
    }
    char scene[1024];
    snprintf(scene, sizeof scene, "%s/lagrange-top.json", EMGYRO_SCENES_DIR);
    static const char *const paths[] = {"|touch PWNED;x.png", "<touch PWNED;y.png", "~x.png"};
    for (int k = 0; k < 3; ++k) {
        proc_result r;
        assert_int_equal(
            proc_run(&r, g_scratch, g_out, NULL,
                     (const char *[]){"run", scene, "--t-end", "0.5", "--plot", paths[k], "--quiet", NULL}),
            0);
        if (r.exit_status != 0) fail_msg("run --plot \"%s\": exit %d: %s", paths[k], r.exit_status, r.err);
        char listing[1024];
        assert_no_marker();
        out_names(listing, sizeof listing);
        assert_string_equal(listing, paths[k]);
        assert_true(complete_png(paths[k]));
        proc_free(&r);
        out_clear();
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_scene_name_is_data),
        cmocka_unit_test(test_control_character_in_path_refused),
        cmocka_unit_test(test_pipe_path_is_a_file),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
