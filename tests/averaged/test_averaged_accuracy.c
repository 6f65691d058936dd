/* The averaged predictor against RK4 (fine step) as truth, docs/physics.md
 * section 6: for each case run at eps and eps/2 over [0, T/eps] and check
 * the observed orders from error ratios: psi and theta first order (ratio
 * in [1.6, 2.6]), |w| relative at least second order (ratio >= 3), the
 * transverse components w_x, w_y second order relative to wz (ratio in
 * [3.2, 5]), wz exact (1e-10 relative); and again from eps/2 to eps/4. */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>
#include "avg_cases.h"

/* RK4 steps per fastest period: the truth's own error is below 1e-8 in
 * every measured quantity (checked in test_truth_is_converged), against
 * predictor errors of 1e-6 (|w|) to 1e-2 (angles). */
#define AVG_TEST_STEPS_PER_PERIOD 400

#define AVG_LEVELS 3 /* eps, eps/2, eps/4 */

static void run_levels(const avg_case *c, avg_errors e[AVG_LEVELS])
{
    emg_error err;
    double f = 1.0;
    for (int k = 0; k < AVG_LEVELS; ++k, f *= 0.5) {
        emg_status st = avg_case_run(c, f, AVG_TEST_STEPS_PER_PERIOD, &e[k], &err);
        if (st != EMG_OK) fail_msg("%s at f = %g: %s: %s", c->name, f, err.field, err.message);
    }
    printf("%s\n", c->name);
    for (int k = 0; k < AVG_LEVELS; ++k)
        printf("  eps %.17g horizon %.17g s: psi %.17g theta %.17g |w|rel %.17g w_perp/wz %.17g wz rel %.17g\n",
               e[k].eps, e[k].horizon, e[k].psi, e[k].theta, e[k].w_norm_rel, e[k].w_perp_rel, e[k].wz_rel);
    for (int k = 0; k + 1 < AVG_LEVELS; ++k)
        printf("  ratios eps/%d -> eps/%d: psi %.6g theta %.6g |w| %.6g w_perp %.6g\n", 1 << k, 2 << k,
               e[k].psi / e[k + 1].psi, e[k].theta / e[k + 1].theta, e[k].w_norm_rel / e[k + 1].w_norm_rel,
               e[k].w_perp_rel / e[k + 1].w_perp_rel);
}

static void check_orders(const char *name)
{
    int n;
    const avg_case *cs = avg_cases(&n);
    const avg_case *c = NULL;
    for (int i = 0; i < n; ++i)
        if (strcmp(cs[i].name, name) == 0) c = &cs[i];
    assert_non_null(c);
    avg_errors e[AVG_LEVELS];
    run_levels(c, e);
    for (int k = 0; k < AVG_LEVELS; ++k) {
        /* the errors are real first-order errors, not zero or noise, and a
         * few eps at most; w_perp to O(eps^2) relative to wz; wz exact */
        assert_true(e[k].psi > 0.05 * e[k].eps && e[k].theta > 0.05 * e[k].eps);
        assert_true(e[k].psi < 5.0 * e[k].eps && e[k].theta < 5.0 * e[k].eps);
        assert_true(e[k].w_perp_rel < 5.0 * e[k].eps * e[k].eps);
        assert_true(e[k].wz_rel < 1e-10);
    }
    for (int k = 0; k + 1 < AVG_LEVELS; ++k) {
        /* eps halves exactly: every small quantity was scaled by 1/2 */
        assert_true(fabs(e[k].eps / e[k + 1].eps - 2.0) < 1e-9);
        double r_psi = e[k].psi / e[k + 1].psi, r_theta = e[k].theta / e[k + 1].theta;
        double r_w = e[k].w_norm_rel / e[k + 1].w_norm_rel, r_perp = e[k].w_perp_rel / e[k + 1].w_perp_rel;
        assert_true(r_psi >= 1.6 && r_psi <= 2.6);
        assert_true(r_theta >= 1.6 && r_theta <= 2.6);
        assert_true(r_w >= 3.0);
        assert_true(r_perp >= 3.2 && r_perp <= 5.0);
    }
}

static void test_gravity(void **state)
{
    (void)state;
    check_orders("gravity");
}
static void test_newtonian(void **state)
{
    (void)state;
    check_orders("newtonian");
}
static void test_lorentz(void **state)
{
    (void)state;
    check_orders("lorentz");
}
static void test_dissipative(void **state)
{
    (void)state;
    check_orders("dissipative");
}
static void test_resonance(void **state)
{
    (void)state;
    check_orders("resonance-3/2");
}
static void test_q_negative(void **state)
{
    (void)state;
    check_orders("q-negative");
}
static void test_all_terms_reversed_spin(void **state)
{
    (void)state;
    check_orders("all-terms-wz<0");
}
static void test_prolate(void **state)
{
    (void)state;
    check_orders("prolate-C<A");
}

/* The truth is converged: RK4 at the tests' resolution and at twice it
 * end in states that differ by less than 1e-8 (quaternion components) and
 * 1e-9 relative (w_body), far below the predictor's errors (1e-8 and more for |w|
 * relative, 1e-3 and more for the angles). */
static void test_truth_is_converged(void **state)
{
    (void)state;
    int n;
    const avg_case *cs = avg_cases(&n);
    for (int i = 0; i < n; ++i) {
        avg_errors e;
        emg_error err;
        assert_int_equal(avg_case_run(&cs[i], 0.25, AVG_TEST_STEPS_PER_PERIOD, &e, &err), EMG_OK);
        emg_state st[2];
        for (int k = 0; k < 2; ++k) {
            emg_model m;
            assert_int_equal(avg_case_build(&cs[i], 0.25, &m, &st[k], &err), EMG_OK);
            long steps = e.steps * (k + 1);
            assert_int_equal(emg_rk4_integrate(&m, &st[k], e.horizon / (double)steps, steps, &err), EMG_OK);
        }
        double dq = 0.0, dw = 0.0;
        for (int j = 0; j < 4; ++j) dq = fmax(dq, fabs(st[0].q[j] - st[1].q[j]));
        for (int j = 0; j < 3; ++j) dw = fmax(dw, fabs(st[0].w_body[j] - st[1].w_body[j]));
        dw /= emg_vec3_norm(st[1].w_body);
        printf("%s (eps/4): RK4 truth change at the end, quaternion %.3g, w_body %.3g relative\n", cs[i].name, dq, dw);
        assert_true(dq < 1e-8);
        assert_true(dw < 1e-9);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gravity),
        cmocka_unit_test(test_newtonian),
        cmocka_unit_test(test_lorentz),
        cmocka_unit_test(test_dissipative),
        cmocka_unit_test(test_resonance),
        cmocka_unit_test(test_q_negative),
        cmocka_unit_test(test_all_terms_reversed_spin),
        cmocka_unit_test(test_prolate),
        cmocka_unit_test(test_truth_is_converged),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
