/* DOP853: observed order 8 on fixed steps, the dense output against
 * stepping to the sample time, the error falling with the tolerance, the
 * same flow as RK4 (in the limit), the free body, refusals. */
#include <stdlib.h>
#include <string.h>
#include "emg_test.h"
#include "emgyro/emgyro.h"

/* The full model of test_rk4.c: weight, Newtonian, Lorentz in a tilted field, transverse damping. */
static emg_model charged_top(void)
{
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.5;
    d.mass = 1.0;
    d.gravity = 9.81;
    d.com_offset = 1.0 / 9.81;
    d.charge = 2.0;
    d.charge_offset = 0.5;
    d.field_world[0] = 0.8;
    d.field_world[2] = 2.0;
    d.newtonian = EMG_NEWTONIAN_N;
    d.newtonian_N = 1.5;
    d.I1 = 0.05;
    d.tau3 = 0.1;
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    return m;
}

static emg_state start(void)
{
    emg_state s;
    const double e[3] = {0.1, 0.7, 0.2}, w[3] = {0.3, -0.4, 20.0};
    emg_state_from_euler(&s, 0.0, e, w, NULL);
    return s;
}

static double distance(const emg_state *a, const emg_state *b)
{
    double d = 0.0;
    for (int i = 0; i < 3; ++i) d = fmax(d, fabs(a->w_body[i] - b->w_body[i]));
    for (int i = 0; i < 4; ++i) d = fmax(d, fabs(a->q[i] - b->q[i]));
    return d;
}

static emg_state run_fixed(const emg_model *m, double h, double T)
{
    emg_dop853_options o = emg_dop853_options_default();
    o.h_fixed = h;
    emg_state s0 = start(), out;
    emg_dop853_stats st;
    assert_int_equal(emg_dop853_sample(m, &s0, &T, 1, &out, &o, &st, NULL), EMG_OK);
    assert_int_equal(st.rejected, 0);
    EMG_ASSERT_NEAR((double)st.accepted, T / h, 1.0);
    return out;
}

static void test_observed_order_is_eight(void **unused)
{
    (void)unused;
    emg_model m = charged_top();
    const double T = 2.0, h0 = 0.16;
    emg_state ref = run_fixed(&m, h0 / 64, T);
    double err[4];
    for (int level = 0; level < 4; ++level) {
        double h = h0 / (double)(1 << level);
        emg_state s = run_fixed(&m, h, T);
        err[level] = distance(&s, &ref);
        print_message("dop853 order: h = %.6g  max-norm error = %.6e\n", h, err[level]);
    }
    for (int level = 0; level < 3; ++level) {
        double order = log2(err[level] / err[level + 1]);
        print_message("dop853 order: log2(e(%d)/e(%d)) = %.4f\n", level, level + 1, order);
        EMG_ASSERT_NEAR(order, 8.0, 0.5);
    }
}

/* RK4 and DOP853 integrate the same equations: RK4 at h = 1e-3 agrees with
 * DOP853 at tight tolerance to RK4's own error (about 1e-9 here). */
static void test_same_flow_as_rk4(void **unused)
{
    (void)unused;
    emg_model m = charged_top();
    emg_state s0 = start(), rk = s0, rk2 = s0, dp;
    const double T = 2.0;
    assert_int_equal(emg_rk4_integrate(&m, &rk, 1e-3, 2000, NULL), EMG_OK);
    assert_int_equal(emg_rk4_integrate(&m, &rk2, 5e-4, 4000, NULL), EMG_OK);
    emg_dop853_options o = emg_dop853_options_default();
    o.rtol = o.atol = 1e-13;
    emg_dop853_stats st;
    assert_int_equal(emg_dop853_sample(&m, &s0, &T, 1, &dp, &o, &st, NULL), EMG_OK);
    double e1 = distance(&rk, &dp), e2 = distance(&rk2, &dp);
    print_message("RK4 - DOP853 at t = 2: %.3e (h = 1e-3), %.3e (h = 5e-4); ratio %.2f; DOP853 steps %ld (+%ld "
                  "rejected), %ld evaluations\n",
                  e1, e2, e1 / e2, st.accepted, st.rejected, st.rhs_evals);
    EMG_ASSERT_IN(e1, 1e-13, 1e-8);
    EMG_ASSERT_IN(log2(e1 / e2), 3.7, 4.3); /* the difference is RK4's error: it falls as h^4 */
}

/* Samples from the dense output equal stepping to each sample time (the
 * step that reaches it lands on it), within the tolerance's error. */
static void test_dense_output_matches_stepping(void **unused)
{
    (void)unused;
    emg_model m = charged_top();
    emg_state s0 = start();
    enum { N = 23 };
    double times[N];
    for (int i = 0; i < N; ++i) times[i] = 0.0871 * (i + 1) + 0.013 * (i % 3);
    emg_state dense[N];
    emg_dop853_options o = emg_dop853_options_default();
    o.rtol = o.atol = 1e-12;
    emg_dop853_stats st;
    assert_int_equal(emg_dop853_sample(&m, &s0, times, N, dense, &o, &st, NULL), EMG_OK);
    double h_mean = times[N - 1] / (double)st.accepted;
    double worst = 0.0;
    for (int i = 0; i < N; ++i) {
        emg_dop853 ig;
        assert_int_equal(emg_dop853_init(&ig, &m, &s0, &o, NULL), EMG_OK);
        while (ig.t < times[i]) assert_int_equal(emg_dop853_step(&ig, times[i], NULL), EMG_OK);
        assert_true(ig.t == times[i]);
        emg_state stepped;
        assert_int_equal(emg_dop853_current(&ig, &stepped, NULL), EMG_OK);
        assert_true(dense[i].t == times[i]);
        worst = fmax(worst, distance(&dense[i], &stepped));
    }
    print_message("dense vs stepped: largest difference %.3e over %d samples (mean step %.4f s, %ld steps)\n", worst, N,
                  h_mean, st.accepted);
    EMG_ASSERT_IN(worst, 0.0, 1e-10);
    /* the interpolant is of high order: the mean step is long enough that a cubic one would be off by far more */
    assert_true(h_mean > 0.01);
}

/* The dense output inside one long fixed step against the exact flow there
 * (a reference at tiny fixed steps): error O(h^8) per step, so halving the
 * step divides the midpoint error by about 2^8. */
static void test_dense_output_order(void **unused)
{
    (void)unused;
    emg_model m = charged_top();
    emg_state s0 = start();
    double e[2];
    for (int level = 0; level < 2; ++level) {
        const double H = 0.08 / (double)(1 << level), tm = 0.37 * H;
        emg_dop853_options o = emg_dop853_options_default();
        o.h_fixed = H;
        emg_dop853 ig;
        assert_int_equal(emg_dop853_init(&ig, &m, &s0, &o, NULL), EMG_OK);
        assert_int_equal(emg_dop853_step(&ig, 1.0, NULL), EMG_OK);
        EMG_ASSERT_NEAR(ig.t, H, 0.0);
        emg_state mid, ref;
        assert_int_equal(emg_dop853_dense(&ig, tm, &mid, NULL), EMG_OK);
        ref = run_fixed(&m, tm / 64, tm);
        e[level] = distance(&mid, &ref);
        print_message("dense output at 0.37 H, H = %g: error %.3e\n", H, e[level]);
    }
    EMG_ASSERT_IN(log2(e[0] / e[1]), 7.0, 9.5);
}

/* Tighter tolerance, smaller error; the estimate follows the true error. */
static void test_error_falls_with_tolerance(void **unused)
{
    (void)unused;
    emg_model m = charged_top();
    emg_state s0 = start(), ref;
    const double T = 5.0;
    emg_dop853_options o = emg_dop853_options_default();
    o.rtol = o.atol = 1e-14;
    assert_int_equal(emg_dop853_sample(&m, &s0, &T, 1, &ref, &o, NULL, NULL), EMG_OK);
    double prev = INFINITY;
    const double tols[] = {1e-6, 1e-8, 1e-10, 1e-12};
    for (int i = 0; i < 4; ++i) {
        o.rtol = o.atol = tols[i];
        emg_state s;
        emg_dop853_stats st;
        assert_int_equal(emg_dop853_sample(&m, &s0, &T, 1, &s, &o, &st, NULL), EMG_OK);
        double e = distance(&s, &ref);
        print_message("tol %g: error %.3e, estimate %.3e, %ld steps (+%ld rejected), h in [%.3g, %.3g]\n", tols[i], e,
                      st.error_estimate, st.accepted, st.rejected, st.h_min, st.h_max);
        EMG_ASSERT_IN(e, 0.0, 1e3 * tols[i]);
        assert_true(e < prev);
        EMG_ASSERT_IN(st.error_estimate, 0.01 * e, 1e4 * tols[i]);
        prev = e;
    }
}

/* The free body: order 8 on fixed steps, and the exact free fall. */
static void test_free_body(void **unused)
{
    (void)unused;
    emg_model_def d = emg_model_def_default();
    d.mass = 2.0;
    d.com_offset = 0.2;
    d.charge = 2.0;
    d.charge_offset = 0.5;
    d.field_world[0] = 0.8;
    d.field_world[2] = 2.0;
    emg_model m;
    assert_int_equal(emg_model_init(&m, &d, NULL), EMG_OK);
    emg_free_state f0;
    emg_state s0 = start();
    const double o0[3] = {1.0, 2.0, 3.0}, v0[3] = {0.5, -0.25, 4.0};
    emg_free_state_from_state(&m, &s0, o0, v0, &f0);
    const double T = 2.0;
    emg_dop853_options o = emg_dop853_options_default();
    o.rtol = o.atol = 1e-13;
    emg_free_state dp, rk = f0;
    assert_int_equal(emg_dop853_sample_free(&m, &f0, &T, 1, &dp, &o, NULL, NULL), EMG_OK);
    assert_int_equal(emg_free_rk4_integrate(&m, &rk, 5e-4, 4000, NULL), EMG_OK);
    double e = 0.0;
    for (int i = 0; i < 3; ++i) {
        e = fmax(e, fabs(dp.x_cm_world[i] - rk.x_cm_world[i]));
        e = fmax(e, fabs(dp.v_cm_world[i] - rk.v_cm_world[i]));
        e = fmax(e, fabs(dp.w_body[i] - rk.w_body[i]));
    }
    print_message("free body: DOP853 - RK4(h = 5e-4) = %.3e\n", e);
    EMG_ASSERT_IN(e, 0.0, 1e-9);
    /* the wrong kind of read is refused */
    emg_dop853 ig;
    emg_error err;
    assert_int_equal(emg_dop853_init_free(&ig, &m, &f0, &o, NULL), EMG_OK);
    emg_state wrong;
    assert_int_equal(emg_dop853_current(&ig, &wrong, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "model");
    /* no field: exact free fall of the centre of mass (a polynomial of degree 2) */
    d.charge = 0.0;
    assert_int_equal(emg_model_init(&m, &d, NULL), EMG_OK);
    assert_int_equal(emg_dop853_sample_free(&m, &f0, &T, 1, &dp, &o, NULL, NULL), EMG_OK);
    EMG_ASSERT_NEAR(dp.x_cm_world[2], f0.x_cm_world[2] + f0.v_cm_world[2] * T - 0.5 * 9.81 * T * T, 1e-12);
}

static void nan_after(const emg_model *m, const emg_state *s, double out[3], void *ctx)
{
    (void)m;
    (void)ctx;
    if (s->t > 0.055) out[0] += NAN;
}

/* Equations that turn non-finite: the adaptive run stops with NONFINITE
 * before that time (not after a million ever-shorter retries, not with a
 * NaN state), the fixed-step run at the step that meets it. */
static void test_nonfinite_equations(void **unused)
{
    (void)unused;
    emg_model m = charged_top();
    emg_model_def d = m.def;
    d.perturb = nan_after;
    assert_int_equal(emg_model_init(&m, &d, NULL), EMG_OK);
    emg_state s0 = start(), s;
    emg_dop853 ig;
    emg_error err;
    assert_int_equal(emg_dop853_init(&ig, &m, &s0, NULL, NULL), EMG_OK);
    emg_status st = EMG_OK;
    while (st == EMG_OK && ig.t < 1.0) st = emg_dop853_step(&ig, 1.0, &err);
    print_message("%s\n", err.message);
    assert_int_equal(st, EMG_ERR_NONFINITE);
    assert_string_equal(err.field, "state");
    assert_true(ig.t <= 0.055);
    assert_true(ig.stats.rhs_evals < 2000);
    assert_int_equal(emg_dop853_current(&ig, &s, NULL), EMG_OK);
    for (int i = 0; i < 3; ++i) assert_true(isfinite(s.w_body[i]));
    emg_dop853_options o = emg_dop853_options_default();
    o.h_fixed = 0.01;
    assert_int_equal(emg_dop853_init(&ig, &m, &s0, &o, NULL), EMG_OK);
    st = EMG_OK;
    while (st == EMG_OK && ig.t < 1.0) st = emg_dop853_step(&ig, 1.0, &err);
    assert_int_equal(st, EMG_ERR_NONFINITE);
    EMG_ASSERT_NEAR(ig.t, 0.05, 1e-12);
}

static void test_refusals(void **unused)
{
    (void)unused;
    emg_model m = charged_top();
    emg_state s0 = start(), out[2];
    emg_error err;
    emg_dop853_options o = emg_dop853_options_default();
    o.rtol = 0.0;
    double t[2] = {1.0, 0.5};
    assert_int_equal(emg_dop853_sample(&m, &s0, t, 1, out, &o, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "opts.rtol");
    o = emg_dop853_options_default();
    o.atol = NAN;
    assert_int_equal(emg_dop853_sample(&m, &s0, t, 1, out, &o, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "opts.atol");
    o = emg_dop853_options_default();
    o.h_fixed = -1.0;
    assert_int_equal(emg_dop853_sample(&m, &s0, t, 1, out, &o, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "opts.h_fixed");
    o = emg_dop853_options_default();
    assert_int_equal(emg_dop853_sample(&m, &s0, t, 2, out, &o, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "t_samples");
    assert_non_null(strstr(err.message, "t_samples[1] = 0.5"));
    o.max_steps = 5;
    assert_int_equal(emg_dop853_sample(&m, &s0, t, 1, out, &o, NULL, &err), EMG_ERR_REFUSED);
    assert_string_equal(err.field, "opts.max_steps");
    emg_dop853 ig;
    assert_int_equal(emg_dop853_init(&ig, &m, &s0, NULL, &err), EMG_OK);
    assert_int_equal(err.status, EMG_OK);
    assert_int_equal(emg_dop853_step(&ig, 0.0, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "t_limit");
    assert_int_equal(emg_dop853_dense(&ig, 0.0, out, &err), EMG_ERR_INVALID); /* no step yet */
    assert_string_equal(err.field, "t");
    assert_int_equal(emg_dop853_step(&ig, 1.0, &err), EMG_OK);
    assert_int_equal(emg_dop853_dense(&ig, ig.t + 1e-3, out, &err), EMG_ERR_INVALID);
    /* a sample at the start is the start */
    double t0 = 0.0;
    assert_int_equal(emg_dop853_sample(&m, &s0, &t0, 1, out, NULL, NULL, &err), EMG_OK);
    EMG_ASSERT_NEAR(distance(&out[0], &s0), 0.0, 1e-16);
}

/* The controller and the error estimate pinned by their cost: charged_top over 5 s at each tolerance, the
 * accepted steps and the evaluations of the equations within 2 % of the counts this DOP853 recorded
 * (Hairer's controller, fac = e^(1/8) / 0.9 in [1/6, 3], with the published error weights), the rejected
 * steps exactly (none). Measured with a controller exponent of 1/5 instead of 1/8: one rejected step at
 * every tolerance and 2-4 % fewer steps (260 instead of 270 at 1e-12); with an error weight wrong in its
 * 10th digit (E5[7] off by 1e-9) the estimate no longer cancels to high order and floors near 1e-9 h |f|:
 * 373 054 steps instead of 360 at 1e-13. max_steps stops such a run at 3 times the recorded count. */
static void test_step_counts_pinned(void **unused)
{
    (void)unused;
    emg_model m = charged_top();
    emg_state s0 = start(), s;
    const double T = 5.0;
    static const struct {
        double tol;
        long accepted, rejected, rhs_evals;
    } recorded[] = {
        {1e-6, 49, 0, 737}, {1e-8, 86, 0, 1292}, {1e-10, 152, 0, 2282}, {1e-12, 270, 0, 4052}, {1e-13, 360, 0, 5402},
    };
    for (size_t i = 0; i < sizeof recorded / sizeof recorded[0]; ++i) {
        emg_dop853_options o = emg_dop853_options_default();
        o.rtol = o.atol = recorded[i].tol;
        o.max_steps = 3 * recorded[i].accepted + 10;
        emg_dop853_stats st;
        emg_error err;
        emg_status status = emg_dop853_sample(&m, &s0, &T, 1, &s, &o, &st, &err);
        print_message("tol %g: %ld steps (+%ld rejected), %ld evaluations (recorded %ld, %ld, %ld)\n", recorded[i].tol,
                      st.accepted, st.rejected, st.rhs_evals, recorded[i].accepted, recorded[i].rejected,
                      recorded[i].rhs_evals);
        if (status != EMG_OK) fail_msg("tol %g: %s", recorded[i].tol, err.message);
        EMG_ASSERT_IN((double)st.accepted, 0.98 * (double)recorded[i].accepted, 1.02 * (double)recorded[i].accepted);
        EMG_ASSERT_IN((double)st.rhs_evals, 0.98 * (double)recorded[i].rhs_evals, 1.02 * (double)recorded[i].rhs_evals);
        assert_int_equal(st.rejected, recorded[i].rejected);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_observed_order_is_eight),
        cmocka_unit_test(test_same_flow_as_rk4),
        cmocka_unit_test(test_dense_output_matches_stepping),
        cmocka_unit_test(test_dense_output_order),
        cmocka_unit_test(test_error_falls_with_tolerance),
        cmocka_unit_test(test_free_body),
        cmocka_unit_test(test_nonfinite_equations),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_step_counts_pinned),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
