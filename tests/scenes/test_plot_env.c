/* The plot's reduced data (scenes/src/cli/plot_env.c, written out by plot_script.c): a min/max envelope
 * per pixel column keeps a band that plain decimation turns into a line,
 * keeps a line a line, skips the missing values of an engine that stopped,
 * and the axis-error panel's range comes from the data. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "emg_test.h"
#include "plot_env.h"

/* The binary data plot_script_write writes for a single series drawn
 * from `env` (4 values: one gyro's |w|, theta, psi, axis error; no
 * reference), into *data (malloc'ed; rows of a time and a value). Returns
 * the rows. */
static long script_data(const plot_env *env, double **data)
{
    const char *names[1] = {"rk4"};
    plot_desc d = plot_desc_default();
    d.png_path = "p.png";
    d.data_path = "d.bin";
    d.env = env;
    d.zoom = env;
    d.scene_name = "top";
    d.t_end = env->t1;
    d.t_zoom = env->t1;
    d.gyro_count = d.gyro_shown = d.series_count = 1;
    d.names = names;
    d.no_reference = 1;
    char *text = NULL, *bytes = NULL;
    size_t size = 0, bytes_size = 0;
    FILE *script = open_memstream(&text, &size), *out = open_memstream(&bytes, &bytes_size);
    assert_non_null(script);
    assert_non_null(out);
    assert_int_equal(plot_script_write(script, out, &d), 0);
    assert_int_equal(fclose(script), 0);
    assert_int_equal(fclose(out), 0);
    free(text);
    *data = (double *)(void *)bytes;
    return (long)(bytes_size / (2 * sizeof(double)));
}

/* 100 000 samples of sin(2 pi 100 t) over [0, 1] s (100 periods) in 100
 * columns: every column spans the whole band [-1, 1] (a column holds one
 * period), where keeping every 1000th sample (t about k / 100) would
 * keep sin(2 pi k), about 0: a flat line. The line t stays within each
 * column's own time range. */
static void test_band_and_line(void **state)
{
    (void)state;
    plot_env env;
    assert_int_equal(plot_env_init(&env, 100, 4, 0.0, 1.0), 0);
    const long n = 100000;
    for (long i = 0; i < n; ++i) {
        double t = (double)i / (double)(n - 1);
        double v[4] = {sin(2.0 * 3.14159265358979323846 * 100.0 * t), t, 0.0, NAN};
        plot_env_add(&env, t, v);
    }
    for (int c = 0; c < 100; ++c) {
        assert_true(env.count[c] >= 999 && env.count[c] <= 1001);
        assert_true(env.lo[c * 4] <= -0.99 && env.hi[c * 4] >= 0.99);
        assert_true(env.lo[c * 4 + 1] >= c / 100.0 - 1e-12 && env.hi[c * 4 + 1] <= (c + 1) / 100.0 + 1e-12);
        assert_true(env.hi[c * 4 + 1] - env.lo[c * 4 + 1] < 0.0101);
    }
    /* written as a min row and a max row per column: 200 rows at the
     * column's centre time (1000 samples each: a band), one at most -0.99
     * and one at least 0.99 */
    double *data = NULL;
    long rows = script_data(&env, &data);
    assert_true(rows >= 200);
    for (long r = 0; r < 200; ++r) {
        EMG_ASSERT_NEAR(data[2 * r], (r / 2 + 0.5) / 100.0, 1e-12);
        if (r % 2 == 0) assert_true(data[2 * r + 1] <= -0.99);
        else assert_true(data[2 * r + 1] >= 0.99);
    }
    /* the next block is theta's (the second value): its first row is column 0's smallest t */
    EMG_ASSERT_NEAR(data[2 * 200], 0.005, 1e-12);
    assert_true(data[2 * 200 + 1] == env.lo[1]);
    free(data);
    plot_env_free(&env);
}

/* NaN values (an engine that failed) are skipped; a column where one
 * quantity never had a value writes NaN for it; samples outside [t0, t1]
 * are ignored; an empty column writes no row. */
static void test_missing_values(void **state)
{
    (void)state;
    plot_env env;
    assert_int_equal(plot_env_init(&env, 4, 4, 0.0, 4.0), 0);
    double a[4] = {1.0, NAN, 0, 0}, b[4] = {3.0, 7.0, 0, 0}, c[4] = {5.0, NAN, 0, 0}, out[4] = {100.0, 100, 0, 0};
    plot_env_add(&env, 0.5, a);
    plot_env_add(&env, 0.7, a);
    plot_env_add(&env, 2.5, b);
    plot_env_add(&env, 2.6, c);
    plot_env_add(&env, 5.0, out);
    plot_env_add(&env, -1.0, out);
    assert_true(env.lo[0] == 1.0 && env.hi[0] == 1.0 && isnan(env.lo[1]));
    assert_true(env.lo[8] == 3.0 && env.hi[8] == 5.0 && env.lo[9] == 7.0 && env.hi[9] == 7.0);
    /* the |w| block (the first value), then theta's (the second): a min and
     * a max row per column holding samples, each at the time it was reached
     * (2 samples a column at most: the samples themselves), NaN where none
     * had a value */
    double *data = NULL;
    long rows = script_data(&env, &data);
    const double w_rows[4][2] = {{0.5, 1}, {0.5, 1}, {2.5, 3}, {2.6, 5}};
    const double theta_rows[2][2] = {{2.5, 7}, {2.5, 7}};
    assert_true(rows >= 8);
    for (int r = 0; r < 4; ++r) {
        assert_true(data[2 * r] == w_rows[r][0] && data[2 * r + 1] == w_rows[r][1]);
        if (r < 2) assert_true(isnan(data[8 + 2 * r]) && isnan(data[8 + 2 * r + 1]));
        else assert_true(data[8 + 2 * r] == theta_rows[r - 2][0] && data[8 + 2 * r + 1] == theta_rows[r - 2][1]);
    }
    free(data);
    plot_env_free(&env);
}

/* The axis-error range, by hand: engines' largest errors 1e-2 and 6.5e-6,
 * smallest positive error 1e-16: from 3 decades under 6.5e-6 (6.5e-9, down
 * to its decade 1e-9) to the decade over 1e-2 (1e-2 itself); the smallest
 * positive error wins when larger (2e-7 -> 1e-7); no error at all: [1e-12, 1]. */
static void test_error_range(void **state)
{
    (void)state;
    double lo, hi;
    const double errs[2] = {1e-2, 6.5e-6};
    plot_error_range(errs, 2, 1e-16, &lo, &hi);
    EMG_ASSERT_NEAR(lo, 1e-9, 1e-24);
    EMG_ASSERT_NEAR(hi, 1e-2, 1e-17);
    plot_error_range(errs, 2, 2e-7, &lo, &hi);
    EMG_ASSERT_NEAR(lo, 1e-7, 1e-22);
    const double none[2] = {0.0, 0.0};
    plot_error_range(none, 2, INFINITY, &lo, &hi);
    assert_true(lo == 1e-12 && hi == 1.0);
}

/* The plot of a scene "top" with one gyro, the reference and an engine
 * (names[2]) from env and zoom, drawn into png from data. */
static plot_desc test_desc(const char *png, const char *data, const plot_env *env, const plot_env *zoom,
                           const char *const *names)
{
    plot_desc d = plot_desc_default();
    d.png_path = png;
    d.env = env;
    d.zoom = zoom;
    d.scene_name = "top";
    d.ref_text = "RK4 h = 1e-05 s";
    d.dt = 0.01;
    d.t_end = 1.0;
    d.t_zoom = 0.5;
    d.zoom_why = "a test";
    d.gyro_count = d.gyro_shown = 1;
    d.series_count = 2;
    d.names = names;
    d.err_lo = 1e-4;
    d.err_hi = 1e-2;
    const double lo[3] = {1, 0.5, 0}, hi[3] = {2, 1.5, 2};
    memcpy(d.lo, lo, sizeof lo);
    memcpy(d.hi, hi, sizeof hi);
    d.zoom_lo = 0.5;
    d.zoom_hi = 1.5;
    d.data_path = data;
    return d;
}

/* The gnuplot script of a plot whose scene name and engine name hold a
 * control character c and a shell command (for every c in 0x01-0x1f and
 * 0x7f, and a name with a newline before each of gnuplot's command forms:
 * !cmd, system(), backquotes, set print '|cmd', load/call '<cmd', shell):
 * the names cannot add a line to the script (as many lines as with a plain
 * name), the title is there with '?' for c, and the real gnuplot (when on
 * PATH) running all the scripts draws every picture and runs no command:
 * no marker file appears. */
static void test_script_text_is_data(void **state)
{
    (void)state;
    char dir[] = "/tmp/emgyro-plot-script-XXXXXX";
    assert_non_null(mkdtemp(dir));
    plot_env env, zoom;
    assert_int_equal(plot_env_init(&env, 4, 8, 0.0, 1.0), 0);
    assert_int_equal(plot_env_init(&zoom, 4, 8, 0.0, 0.5), 0);
    for (int i = 0; i <= 10; ++i) {
        double t = i / 10.0, v[8] = {1.0, 0.5 + t, t, 0.0, 1.0 + t, 0.5, 2.0 * t, 1e-3 * (1.0 + t)};
        plot_env_add(&env, t, v);
        plot_env_add(&zoom, t, v);
    }
    enum { CASES = 34 };
    char scene_name[CASES][160], engine_name[CASES][64];
    int controls[CASES], n = 0;
    for (int c = 0; c < 0x20; ++c) controls[n++] = c; /* 0: a plain name, the baseline */
    controls[n++] = 0x7f;
    controls[n++] = -1; /* the command forms */
    for (int k = 0; k < CASES; ++k) {
        int c = controls[k];
        if (c == 0) {
            snprintf(scene_name[k], sizeof scene_name[k], "top");
            snprintf(engine_name[k], sizeof engine_name[k], "rk4");
        } else if (c > 0) {
            snprintf(scene_name[k], sizeof scene_name[k], "top%c!touch M%02x%c#", c, c, c);
            snprintf(engine_name[k], sizeof engine_name[k], "rk4%c!touch E%02x%c#", c, c, c);
        } else {
            snprintf(scene_name[k], sizeof scene_name[k],
                     "x\n!touch F1\nprint system('touch F2')\n`touch F3`\nset print '|touch F4'\nprint 1\n"
                     "load '<touch F5'\ncall '<touch F6'\nshell\n#");
            snprintf(engine_name[k], sizeof engine_name[k], "rk4\n!touch F7\n#");
        }
    }
    char all_path[128];
    snprintf(all_path, sizeof all_path, "%s/all.gp", dir);
    FILE *all = fopen(all_path, "w");
    assert_non_null(all);
    long baseline_lines = -1;
    for (int k = 0; k < CASES; ++k) {
        char png[64], data_name[64], data_path[128];
        snprintf(png, sizeof png, "p%02d.png", k);
        snprintf(data_name, sizeof data_name, "d%02d.bin", k);
        snprintf(data_path, sizeof data_path, "%s/%s", dir, data_name);
        const char *names[2] = {"reference", engine_name[k]};
        plot_desc d = test_desc(png, data_name, &env, &zoom, names);
        d.scene_name = scene_name[k];
        char *text = NULL;
        size_t size = 0;
        FILE *script = open_memstream(&text, &size);
        FILE *data = fopen(data_path, "wb");
        assert_non_null(script);
        assert_non_null(data);
        assert_int_equal(plot_script_write(script, data, &d), 0);
        assert_int_equal(fclose(script), 0);
        assert_int_equal(fclose(data), 0);
        long lines = 0;
        for (const char *p = text; *p; ++p) lines += *p == '\n';
        if (k == 0) baseline_lines = lines;
        else if (lines != baseline_lines)
            fail_msg("name with 0x%02x: %ld script lines, %ld with a plain name", controls[k], lines, baseline_lines);
        if (controls[k] > 0) {
            char title[64];
            snprintf(title, sizeof title, "'top?!touch M%02x?#: engines at dt", controls[k]);
            if (!strstr(text, title)) fail_msg("no %s in the script:\n%s", title, text);
        }
        assert_int_equal(fputs("reset\n", all) >= 0 && fputs(text, all) >= 0, 1); /* each picture from scratch */
        free(text);
    }
    assert_int_equal(fclose(all), 0);
    if (system("command -v gnuplot > /dev/null 2>&1") == 0) {
        fflush(NULL);
        pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0) {
            int null_fd = open("/dev/null", O_RDWR);
            if (null_fd < 0 || chdir(dir) != 0) _exit(126);
            int err_fd = open("gnuplot.err", O_WRONLY | O_CREAT | O_TRUNC, 0600);
            if (err_fd < 0) _exit(126);
            dup2(null_fd, 0);
            dup2(null_fd, 1);
            dup2(err_fd, 2);
            execlp("gnuplot", "gnuplot", "all.gp", (char *)NULL);
            _exit(127);
        }
        int status = 0;
        assert_int_equal(waitpid(pid, &status, 0), pid);
        char err_path[128];
        snprintf(err_path, sizeof err_path, "%s/gnuplot.err", dir);
        FILE *err = fopen(err_path, "r");
        char said[2048] = "";
        if (err) {
            size_t got = fread(said, 1, sizeof said - 1, err);
            said[got] = '\0';
            fclose(err);
        }
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) fail_msg("gnuplot failed (status %d): %s", status, said);
        DIR *listing = opendir(dir);
        assert_non_null(listing);
        struct dirent *e;
        int pngs = 0;
        while ((e = readdir(listing))) {
            const char *name = e->d_name;
            if (strcmp(name, ".") == 0 || strcmp(name, "..") == 0 || strcmp(name, "all.gp") == 0 ||
                strcmp(name, "gnuplot.err") == 0)
                continue;
            if (name[0] == 'd' && strstr(name, ".bin")) continue;
            if (name[0] == 'p' && strstr(name, ".png")) {
                char path[512];
                unsigned char sig[8] = {0};
                snprintf(path, sizeof path, "%s/%s", dir, name);
                FILE *f = fopen(path, "rb");
                assert_non_null(f);
                assert_int_equal(fread(sig, 1, 8, f), 8);
                fclose(f);
                assert_memory_equal(sig, "\x89PNG\r\n\x1a\n", 8);
                ++pngs;
                continue;
            }
            fail_msg("gnuplot ran a command from a name: %s/%s appeared", dir, name);
        }
        closedir(listing);
        assert_int_equal(pngs, CASES);
    } else {
        print_message("gnuplot not on PATH: the scripts were checked, not drawn\n");
    }
    char rm[160];
    snprintf(rm, sizeof rm, "rm -rf '%s'", dir);
    assert_int_equal(system(rm), 0);
    plot_env_free(&env);
    plot_env_free(&zoom);
}

/* The file names the script gives gnuplot name files and nothing else:
 * a relative name gets "./" before it (gnuplot runs a name starting with
 * '|' in `set output`, or with '<' in `plot`, as a shell command), an
 * absolute one is kept, and a quote is doubled; a series whose run failed
 * has "(failed)" in its key title. The script's text is checked; nothing
 * is drawn. */
static void test_script_file_names_are_files(void **state)
{
    (void)state;
    plot_env env, zoom;
    assert_int_equal(plot_env_init(&env, 4, 8, 0.0, 1.0), 0);
    assert_int_equal(plot_env_init(&zoom, 4, 8, 0.0, 0.5), 0);
    for (int i = 0; i <= 10; ++i) {
        double t = i / 10.0, v[8] = {1.0, 0.5 + t, t, 0.0, 1.0 + t, 0.5, 2.0 * t, 1e-3 * (1.0 + t)};
        plot_env_add(&env, t, v);
        plot_env_add(&zoom, t, v);
    }
    static const struct {
        const char *png, *data, *output_line, *data_text;
    } cases[] = {
        {"|touch P1;x.png", "<touch P2", "set output './|touch P1;x.png'\n", "'./<touch P2' binary"},
        {"/abs/it's.png", "/abs/d.bin", "set output '/abs/it''s.png'\n", "'/abs/d.bin' binary"},
        {"~/p.png", "~/d.bin", "set output './~/p.png'\n", "'./~/d.bin' binary"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
        const char *names[2] = {"reference", "rk4"};
        plot_desc d = test_desc(cases[k].png, cases[k].data, &env, &zoom, names);
        const int failed[2] = {0, 1}; /* rk4's run failed: its key says so */
        d.failed = failed;
        char *text = NULL, *bytes = NULL;
        size_t size = 0, bytes_size = 0;
        FILE *script = open_memstream(&text, &size), *data = open_memstream(&bytes, &bytes_size);
        assert_non_null(script);
        assert_non_null(data);
        assert_int_equal(plot_script_write(script, data, &d), 0);
        assert_int_equal(fclose(script), 0);
        assert_int_equal(fclose(data), 0);
        if (!strstr(text, cases[k].output_line)) fail_msg("no \"%s\" in the script:\n%s", cases[k].output_line, text);
        if (!strstr(text, cases[k].data_text)) fail_msg("no \"%s\" in the script:\n%s", cases[k].data_text, text);
        if (!strstr(text, "title 'rk4 (failed)' noenhanced") || !strstr(text, "title 'reference' noenhanced"))
            fail_msg("the failed series' key title is not 'rk4 (failed)', or the reference's not 'reference':\n%s",
                     text);
        free(text);
        free(bytes);
    }
    plot_env_free(&env);
    plot_env_free(&zoom);
}

/* Occurrences of `what` in `text`. */
static int count_of(const char *text, const char *what)
{
    int n = 0;
    for (const char *p = strstr(text, what); p; p = strstr(p + 1, what)) ++n;
    return n;
}

/* The key is drawn once per figure: one `set key`, across the top, and
 * `unset key` after the first panel; a compare plot of 2 gyros names each
 * series once (its gyros share its colour, "notitle" after the first: 5
 * panels for rk4, 4 for the reference, which has no error panel), a
 * run's plot each gyro in a colour of its own; every curve a line, no
 * markers (placed every N rows they alias with the nutation); the panels
 * the full width (rmargin 0.97, not the 0.62 a key beside them took). */
static void test_script_key_once_lines_only(void **state)
{
    (void)state;
    plot_env env, zoom;
    assert_int_equal(plot_env_init(&env, 4, 16, 0.0, 1.0), 0);
    assert_int_equal(plot_env_init(&zoom, 4, 16, 0.0, 0.5), 0);
    for (int i = 0; i <= 10; ++i) {
        double v[16];
        for (int k = 0; k < 16; ++k) v[k] = 1.0 + k + 0.1 * i;
        plot_env_add(&env, i / 10.0, v);
        plot_env_add(&zoom, i / 20.0, v);
    }
    for (int run = 0; run < 2; ++run) {
        const char *names[2] = {run ? "rk4" : "reference", "rk4"};
        plot_desc d = test_desc("p.png", "d.bin", &env, &zoom, run ? names + 1 : names);
        d.gyro_count = d.gyro_shown = 2;
        d.series_count = run ? 1 : 2;
        d.no_reference = run;
        char *text = NULL, *bytes = NULL;
        size_t size = 0, bytes_size = 0;
        FILE *script = open_memstream(&text, &size), *data = open_memstream(&bytes, &bytes_size);
        assert_non_null(script);
        assert_non_null(data);
        assert_int_equal(plot_script_write(script, data, &d), 0);
        assert_int_equal(fclose(script), 0);
        assert_int_equal(fclose(data), 0);
        if (count_of(text, "\nset key") != 1 || count_of(text, "unset key") != 1 ||
            strstr(text, "unset key") < strstr(text, "plot ") || !strstr(text, "set rmargin at screen 0.97"))
            fail_msg("not one key across the top, or not the full width:\n%s", text);
        if (strstr(text, "points") || strstr(text, " pi ") || strstr(text, " pt "))
            fail_msg("markers in the script:\n%s", text);
        int panels = run ? 4 : 5;
        if (run) {
            if (count_of(text, "title 'gyro 0'") != panels || count_of(text, "title 'gyro 1'") != panels ||
                count_of(text, "lc rgb '#1f77b4'") != panels || count_of(text, "lc rgb '#d62728'") != panels)
                fail_msg("a run's gyros not each in a colour of its own:\n%s", text);
        } else if (count_of(text, "title 'rk4'") != panels || count_of(text, "notitle") != 2 * panels - 1 ||
                   strstr(text, "gyro 1")) {
            fail_msg("a series not named once per panel:\n%s", text);
        }
        free(text);
        free(bytes);
    }
    plot_env_free(&env);
    plot_env_free(&zoom);
}

/* The tick labels' digits follow each panel's range: |w| of 50.0005 to
 * 50.000501 rad/s (padded by 5 %: a span of 1.1e-6, 7.7 decades under 50)
 * gets %.10g, where %.6g wrote every tick as 50.0005; theta over 0.5 to
 * 1.5 keeps %.6g. */
static void test_tick_digits_follow_the_range(void **state)
{
    (void)state;
    plot_env env, zoom;
    assert_int_equal(plot_env_init(&env, 4, 8, 0.0, 1.0), 0);
    assert_int_equal(plot_env_init(&zoom, 4, 8, 0.0, 0.5), 0);
    const char *names[2] = {"reference", "rk4"};
    plot_desc d = test_desc("p.png", "d.bin", &env, &zoom, names);
    d.lo[0] = 50.0005;
    d.hi[0] = 50.000501;
    char *text = NULL, *bytes = NULL;
    size_t size = 0, bytes_size = 0;
    FILE *script = open_memstream(&text, &size), *data = open_memstream(&bytes, &bytes_size);
    assert_non_null(script);
    assert_non_null(data);
    assert_int_equal(plot_script_write(script, data, &d), 0);
    assert_int_equal(fclose(script), 0);
    assert_int_equal(fclose(data), 0);
    const char *w = strstr(text, "set ylabel '|w| [rad/s]'"), *theta = strstr(text, "set ylabel 'theta [rad]'");
    assert_non_null(w);
    assert_non_null(theta);
    const char *w_format = strstr(w, "set format y "), *theta_format = strstr(theta, "set format y ");
    if (!w_format || strncmp(w_format, "set format y '%.10g'", 20) != 0 || !theta_format ||
        strncmp(theta_format, "set format y '%.6g'", 19) != 0)
        fail_msg("the tick digits do not follow the ranges:\n%s", text);
    free(text);
    free(bytes);
    plot_env_free(&env);
    plot_env_free(&zoom);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_band_and_line),
        cmocka_unit_test(test_missing_values),
        cmocka_unit_test(test_error_range),
        cmocka_unit_test(test_script_text_is_data),
        cmocka_unit_test(test_script_file_names_are_files),
        cmocka_unit_test(test_script_key_once_lines_only),
        cmocka_unit_test(test_tick_digits_follow_the_range),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
