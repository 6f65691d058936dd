/* The plot's reduced data (scenes/src/cli/plot_env.c): a min/max envelope
 * per pixel column keeps a band that plain decimation turns into a line,
 * keeps a line a line, skips the missing values of an engine that stopped,
 * and the axis-error panel's range comes from the data. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "emg_test.h"
#include "plot_env.h"

/* 100 000 samples of sin(2 pi 100 t) over [0, 1] s (100 periods) in 100
 * columns: every column spans the whole band [-1, 1] (a column holds one
 * period), where keeping every 1000th sample (t about k / 100) would
 * keep sin(2 pi k), about 0: a flat line. The line t stays within each
 * column's own time range. */
static void test_band_and_line(void **state)
{
    (void)state;
    plot_env env;
    assert_int_equal(plot_env_init(&env, 100, 2, 0.0, 1.0), 0);
    const long n = 100000;
    for (long i = 0; i < n; ++i) {
        double t = (double)i / (double)(n - 1);
        double v[2] = {sin(2.0 * 3.14159265358979323846 * 100.0 * t), t};
        plot_env_add(&env, t, v);
    }
    for (int c = 0; c < 100; ++c) {
        assert_true(env.count[c] >= 999 && env.count[c] <= 1001);
        assert_true(env.lo[c * 2] <= -0.99 && env.hi[c * 2] >= 0.99);
        assert_true(env.lo[c * 2 + 1] >= c / 100.0 - 1e-12 && env.hi[c * 2 + 1] <= (c + 1) / 100.0 + 1e-12);
        assert_true(env.hi[c * 2 + 1] - env.lo[c * 2 + 1] < 0.0101);
    }
    /* written as a min row and a max row per column: 200 rows, centre times */
    FILE *f = tmpfile();
    assert_non_null(f);
    assert_int_equal(plot_env_write(&env, f), 0);
    rewind(f);
    char line[256];
    int rows = 0;
    while (fgets(line, sizeof line, f)) {
        double t = strtod(line, NULL);
        EMG_ASSERT_NEAR(t, (rows / 2 + 0.5) / 100.0, 1e-12);
        ++rows;
    }
    assert_int_equal(rows, 200);
    fclose(f);
    plot_env_free(&env);
}

/* NaN values (an engine that failed) are skipped; a column where one
 * quantity never had a value writes NaN for it; samples outside [t0, t1]
 * are ignored; an empty column writes no row. */
static void test_missing_values(void **state)
{
    (void)state;
    plot_env env;
    assert_int_equal(plot_env_init(&env, 4, 2, 0.0, 4.0), 0);
    double a[2] = {1.0, NAN}, b[2] = {3.0, 7.0}, c[2] = {5.0, NAN}, out[2] = {100.0, 100.0};
    plot_env_add(&env, 0.5, a);
    plot_env_add(&env, 0.7, a);
    plot_env_add(&env, 2.5, b);
    plot_env_add(&env, 2.6, c);
    plot_env_add(&env, 5.0, out);
    plot_env_add(&env, -1.0, out);
    assert_true(env.lo[0] == 1.0 && env.hi[0] == 1.0 && isnan(env.lo[1]));
    assert_true(env.lo[4] == 3.0 && env.hi[4] == 5.0 && env.lo[5] == 7.0 && env.hi[5] == 7.0);
    FILE *f = tmpfile();
    assert_int_equal(plot_env_write(&env, f), 0);
    rewind(f);
    char text[512];
    size_t got = fread(text, 1, sizeof text - 1, f);
    text[got] = '\0';
    fclose(f);
    assert_string_equal(text, "0.5,1,NaN\n0.5,1,NaN\n2.5,3,7\n2.5,5,7\n");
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_band_and_line),
        cmocka_unit_test(test_missing_values),
        cmocka_unit_test(test_error_range),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
