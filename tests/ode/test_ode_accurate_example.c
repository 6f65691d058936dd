/* The example scenes/examples/ode_accurate.c runs (60 Hz, plain and
 * accurate worlds side by side): the accurate world's pivoted top follows
 * the RK4 truth in theta to 1e-6 rad over 10 s (measured 1.6e-8) while the
 * plain world's is off by more than 0.1 rad (measured 0.26); it writes 600
 * CSV rows and, with gnuplot, a PNG. */
#define _POSIX_C_SOURCE 200809L /* popen, pclose, mkdtemp */
#include <unistd.h>
#include "emg_test.h"
#include "ode_test_util.h"

#ifndef EMG_ODE_ACCURATE_EXE
#error "EMG_ODE_ACCURATE_EXE must be defined by CMake (the example program's path)"
#endif

static void test_example_runs(void **unused)
{
    (void)unused;
    char dir[] = "/tmp/emg_ode_accurate_XXXXXX";
    assert_non_null(mkdtemp(dir));
    char cmd[4096], prefix[256];
    snprintf(prefix, sizeof prefix, "%s/run", dir);
    snprintf(cmd, sizeof cmd, "'%s' --out '%s'", EMG_ODE_ACCURATE_EXE, prefix);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    double err_plain = NAN, err_acc = NAN;
    int drawn = -1;
    char line[1024];
    while (fgets(line, sizeof line, p)) {
        double v;
        if (sscanf(line, "theta_err_plain=%lf", &v) == 1) err_plain = v;
        else if (sscanf(line, "theta_err_accurate=%lf", &v) == 1) err_acc = v;
        else if (!strncmp(line, "plot=", 5)) drawn = !strncmp(line + 5, "drawn", 5);
    }
    assert_int_equal(pclose(p), 0);
    print_message("theta error over 10 s at 60 Hz: plain %.3e rad, accurate %.3e rad\n", err_plain, err_acc);
    assert_true(err_acc <= 1e-6);
    assert_true(err_plain > 0.1);
    char path[512];
    snprintf(path, sizeof path, "%s.csv", prefix);
    FILE *csv = fopen(path, "r");
    assert_non_null(csv);
    int rows = 0;
    while (fgets(line, sizeof line, csv)) rows++;
    fclose(csv);
    assert_int_equal(rows, 601);
    unlink(path);
    snprintf(path, sizeof path, "%s.png", prefix);
    if (drawn == 1) {
        FILE *png = fopen(path, "rb");
        assert_non_null(png);
        unsigned char sig[8] = {0};
        assert_int_equal(fread(sig, 1, 8, png), 8);
        fclose(png);
        assert_memory_equal(sig, "\x89PNG\r\n\x1a\n", 8);
        unlink(path);
    }
    rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_example_runs)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
