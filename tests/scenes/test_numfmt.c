/* numfmt_g against printf itself (the independent truth): the same
 * characters for random doubles over the whole range of exponents, the
 * values a CSV holds (angles, rates, errors), exact ties at the rounding
 * digit, powers of ten and the numbers just beside them, and the values the
 * fast path hands back to snprintf (0, -0, subnormal, inf, nan). */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "emg_test.h"
#include "numfmt.h"

static uint64_t g_rng = 0x9E3779B97F4A7C15ULL;

static uint64_t next_u64(void)
{
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 7;
    g_rng ^= g_rng << 17;
    return g_rng;
}

static long g_checked;

static void check(double v, int precision)
{
    char want[64], got[64];
    snprintf(want, sizeof want, "%.*g", precision, v);
    memset(got, 'x', sizeof got);
    int n = numfmt_g(v, precision, got);
    if (n != (int)strlen(want) || strcmp(got, want) != 0)
        fail_msg("%%.%dg of %a: printf \"%s\", numfmt_g \"%s\" (length %d)", precision, v, want, got, n);
    ++g_checked;
}

/* The exact path itself covers the CSV's range (not only snprintf behind
 * it): every value from 1e-16 to 1e17 at precision 17. */
static void check_exact_covers(double v)
{
    char got[64];
    if (fabs(v) >= 1.01e-16 && fabs(v) < 1e17 && numfmt_g_exact(v, 17, got) < 0)
        fail_msg("%.17g: not formatted by the exact path", v);
}

static void check_all_precisions(double v)
{
    check(v, 17);
    check(v, 9);
    check(v, 15);
    check(v, 16);
    check(-v, 17);
    check_exact_covers(v);
}

/* Random bit patterns: every exponent, every mantissa. */
static void test_random_bits(void **unused)
{
    (void)unused;
    for (int i = 0; i < 100000; ++i) {
        uint64_t b = next_u64();
        double v;
        memcpy(&v, &b, sizeof v);
        check(v, 17);
        check(v, 9);
    }
}

/* The magnitudes of the command's data: 1e-20 to 1e6, log-uniform. */
static void test_csv_magnitudes(void **unused)
{
    (void)unused;
    for (int i = 0; i < 100000; ++i) {
        double u = (double)(next_u64() >> 11) / 9007199254740992.0;
        double v = pow(10.0, -20.0 + 26.0 * u);
        check_all_precisions(v);
        check(nextafter(v, 0.0), 17);
        check(nextafter(v, INFINITY), 17);
    }
}

/* Exact ties at the 17th digit (2^50 + 0.25: 18 digits ending in 5), the
 * powers of ten and their neighbours (a carry into a new digit), and the
 * special values. */
static void test_edges(void **unused)
{
    (void)unused;
    for (int k = 0; k < 4000; ++k) {
        double base = ldexp(1.0, 50 + (k % 3));
        check_all_precisions(base + 0.25 * (double)(k / 3));
        check_all_precisions(ldexp((double)(1 + 2 * (k / 3)), -(k % 60)));
    }
    for (int e = -330; e <= 310; ++e) {
        double p = pow(10.0, (double)e);
        check_all_precisions(p);
        check_all_precisions(nextafter(p, 0.0));
        check_all_precisions(nextafter(p, INFINITY));
        check_all_precisions(9.5 * p);
        check_all_precisions(0.99999999999999999 * p);
    }
    const double special[] = {
        0.0, -0.0, DBL_MIN, DBL_MAX, DBL_TRUE_MIN,         5e-324, INFINITY, -INFINITY, NAN, 1.0, 0.1, 0.5,
        1.5, 2.5,  1e16,    1e17,    123456789012345678.0, 0.0001, 0.00001,  3.14159};
    for (size_t i = 0; i < sizeof special / sizeof special[0]; ++i)
        for (int p = 1; p <= 17; ++p) check(special[i], p);
    assert_true(g_checked > 1000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_random_bits),
        cmocka_unit_test(test_csv_magnitudes),
        cmocka_unit_test(test_edges),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
