/* The averaged predictor's closed forms against hand-computed formulas and
 * an independent quadrature, its limits (I3 -> 0, tau3 = 0, Q = 0, N = 0)
 * against the general formula near them, every refusal, and the live
 * monitor against known deviations. */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>
#include "emgyro/emgyro.h"

/* A charged heavy top with every term of the closed form switched on. */
static emg_model_def base_def(void)
{
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.3;
    d.mass = 1.0;
    d.com_offset = 0.3;
    d.gravity = 10.0;
    d.charge = 500.0;
    d.charge_offset = 0.1;
    d.field_world[2] = 1.0; /* Q B l^2 = 5 */
    d.newtonian = EMG_NEWTONIAN_N;
    d.newtonian_N = 10.0;
    d.I1 = 0.2;
    d.I3 = 0.3;
    d.tau3 = 3.0; /* ws = 10 rad/s */
    return d;
}

static const double k_euler0[3] = {0.2, 0.7, 0.4};
static const double k_w0[3] = {0.2, 0.3, 20.0};

static void build(const emg_model_def *d, const double euler[3], const double w[3], emg_model *m, emg_state *s)
{
    emg_error err;
    assert_int_equal(emg_model_init(m, d, &err), EMG_OK);
    assert_int_equal(emg_state_from_euler(s, 0.0, euler, w, &err), EMG_OK);
}

static void predict(const emg_model_def *d, double t, emg_avg_sample *out)
{
    emg_model m;
    emg_state s;
    build(d, k_euler0, k_w0, &m, &s);
    emg_avg avg;
    emg_error err;
    emg_status st = emg_avg_init(&avg, &m, &s, t, &err);
    if (st != EMG_OK) fail_msg("%s: %s", err.field, err.message);
    assert_int_equal(emg_avg_eval(&avg, t, out, &err), EMG_OK);
}

/* the largest difference between two samples in w_body, psi, phi */
static double sample_diff(const emg_avg_sample *a, const emg_avg_sample *b)
{
    double d = 0.0;
    for (int i = 0; i < 3; ++i) d = fmax(d, fabs(a->w_body[i] - b->w_body[i]));
    d = fmax(d, fabs(a->euler[0] - b->euler[0]));
    d = fmax(d, fabs(a->euler[2] - b->euler[2]));
    return d;
}

/* wz and psi against an independent composite Simpson quadrature of
 * K / (C wz(s) - q), wz(s) = ws + (wz0 - ws) exp(-I3 s / C); phi against
 * the hand formula for \int wz. */
static void test_closed_form_vs_quadrature(void **state)
{
    (void)state;
    emg_model_def d = base_def();
    const double t = 3.5;
    emg_avg_sample p;
    predict(&d, t, &p);
    const double A = d.A, C = d.C, u = cos(k_euler0[1]);
    const double q = d.charge * d.field_world[2] * d.charge_offset * d.charge_offset * u;
    const double K = d.mass * d.gravity * d.com_offset + d.newtonian_N * (C - A) * u;
    const double ws = d.tau3 / d.I3, lam = d.I3 / C, wz0 = k_w0[2];
    double wz = ws + (wz0 - ws) * exp(-lam * t);
    assert_true(fabs(p.w_body[2] - wz) < 1e-13 * wz);
    const int n = 20000;
    double hq = t / n, sum = 0.0;
    for (int i = 0; i <= n; ++i) {
        double s = i * hq;
        double f = K / (C * (ws + (wz0 - ws) * exp(-lam * s)) - q);
        sum += f * ((i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0));
    }
    double dpsi = sum * hq / 3.0;
    printf("psi - psi0: closed form %.17g, Simpson %.17g\n", p.euler[0] - k_euler0[0], dpsi);
    assert_true(fabs(p.euler[0] - k_euler0[0] - dpsi) < 1e-12 * fabs(dpsi));
    double wz_int = ws * t + (wz0 - ws) * (1.0 - exp(-lam * t)) / lam;
    assert_true(fabs(p.euler[2] - (k_euler0[2] + wz_int - u * dpsi)) < 1e-11 * wz_int);
    assert_true(fabs(p.euler[1] - k_euler0[1]) < 1e-14);
    assert_true(fabs(p.w_norm - emg_vec3_norm(p.w_body)) < 1e-14 * p.w_norm);
}

/* I3 = 0 exactly: wz = wz0 + tau3 t / C, psi = psi0 + K ln(1 + tau3 t / D0) / tau3
 * (hand formula); and I3 = delta -> 0 approaches it linearly in delta. */
static void test_limit_I3_zero(void **state)
{
    (void)state;
    emg_model_def d = base_def();
    d.I3 = 0.0;
    const double t = 3.0, C = d.C, u = cos(k_euler0[1]);
    const double q = 5.0 * u, K = d.mass * d.gravity * d.com_offset + d.newtonian_N * (C - d.A) * u;
    const double d0 = C * k_w0[2] - q;
    emg_avg_sample p0;
    predict(&d, t, &p0);
    assert_true(fabs(p0.w_body[2] - (k_w0[2] + d.tau3 * t / C)) < 1e-14 * p0.w_body[2]);
    double dpsi = K * log1p(d.tau3 * t / d0) / d.tau3;
    assert_true(fabs(p0.euler[0] - k_euler0[0] - dpsi) < 1e-14);
    double wz_int = k_w0[2] * t + 0.5 * d.tau3 * t * t / C;
    assert_true(fabs(p0.euler[2] - (k_euler0[2] + wz_int - u * dpsi)) < 1e-12 * wz_int);
    double prev = 0.0;
    for (double delta = 1e-3; delta > 0.9e-7; delta /= 10.0) {
        d.I3 = delta;
        emg_avg_sample p;
        predict(&d, t, &p);
        double diff = sample_diff(&p, &p0);
        printf("I3 = %g: max difference to I3 = 0: %.17g\n", delta, diff);
        assert_true(diff > 0.0);
        if (prev > 0.0) assert_true(prev / diff > 8.0 && prev / diff < 12.0);
        prev = diff;
    }
}

/* tau3 = 0 exactly: wz = wz0 exp(-x), and with q != 0 the paper's
 * logarithm psi - psi0 = K/a [t + (C/I3) ln(D(t)/D0)], a = -q (hand); tau3 =
 * delta -> 0 approaches it linearly. */
static void test_limit_tau3_zero(void **state)
{
    (void)state;
    emg_model_def d = base_def();
    d.tau3 = 0.0;
    const double t = 3.0, C = d.C, u = cos(k_euler0[1]), lam = d.I3 / C;
    const double q = 5.0 * u, K = d.mass * d.gravity * d.com_offset + d.newtonian_N * (C - d.A) * u;
    emg_avg_sample p0;
    predict(&d, t, &p0);
    double wz = k_w0[2] * exp(-lam * t);
    assert_true(fabs(p0.w_body[2] - wz) < 1e-14 * wz);
    double d0 = C * k_w0[2] - q, dt_ = C * wz - q, a = -q;
    double dpsi = K / a * (t + log(dt_ / d0) / lam);
    assert_true(fabs(p0.euler[0] - k_euler0[0] - dpsi) < 1e-12);
    double prev = 0.0;
    for (double delta = 1e-2; delta > 0.9e-6; delta /= 10.0) {
        d.tau3 = delta;
        emg_avg_sample p;
        predict(&d, t, &p);
        double diff = sample_diff(&p, &p0);
        printf("tau3 = %g: max difference to tau3 = 0: %.17g\n", delta, diff);
        if (prev > 0.0) assert_true(prev / diff > 8.0 && prev / diff < 12.0);
        prev = diff;
    }
}

/* Q = 0 and tau3 = 0: the logarithm's coefficient a = C ws - q vanishes and
 * psi - psi0 = K (exp(x) - 1) / (I3 wz0) (hand); Q = delta -> 0 approaches it. */
static void test_limit_Q_zero(void **state)
{
    (void)state;
    emg_model_def d = base_def();
    d.tau3 = 0.0;
    d.charge = 0.0;
    const double t = 3.0, C = d.C, u = cos(k_euler0[1]), x = d.I3 * t / C;
    const double K = d.mass * d.gravity * d.com_offset + d.newtonian_N * (C - d.A) * u;
    emg_avg_sample p0;
    predict(&d, t, &p0);
    double dpsi = K * expm1(x) / (d.I3 * k_w0[2]);
    assert_true(fabs(p0.euler[0] - k_euler0[0] - dpsi) < 1e-14);
    double prev = 0.0;
    for (double delta = 1.0; delta > 0.9e-4; delta /= 10.0) {
        d.charge = delta;
        emg_avg_sample p;
        predict(&d, t, &p);
        double diff = sample_diff(&p, &p0);
        printf("Q = %g: max difference to Q = 0: %.17g\n", delta, diff);
        if (prev > 0.0) assert_true(prev / diff > 8.0 && prev / diff < 12.0);
        prev = diff;
    }
}

/* a = 0 with q != 0: tau3 = q I3 / C, so C wz - q = D0 exp(-x) exactly and
 * psi - psi0 = K C (exp(x) - 1) / (I3 D0) (hand). */
static void test_limit_a_zero_with_charge(void **state)
{
    (void)state;
    emg_model_def d = base_def();
    const double t = 3.0, C = d.C, u = cos(k_euler0[1]), x = d.I3 * t / C;
    const double q = 5.0 * u, K = d.mass * d.gravity * d.com_offset + d.newtonian_N * (C - d.A) * u;
    d.tau3 = q * d.I3 / C;
    emg_avg_sample p;
    predict(&d, t, &p);
    double d0 = C * k_w0[2] - q;
    double dpsi = K * C * expm1(x) / (d.I3 * d0);
    assert_true(fabs(p.euler[0] - k_euler0[0] - dpsi) < 1e-13);
    assert_true(fabs(p.w_body[2] - (q / C + (k_w0[2] - q / C) * exp(-x))) < 1e-13 * p.w_body[2]);
}

/* N = 0: no Newtonian term; N = delta -> 0 approaches it linearly. */
static void test_limit_N_zero(void **state)
{
    (void)state;
    emg_model_def d = base_def();
    d.newtonian = EMG_NEWTONIAN_NONE;
    d.newtonian_N = 0.0;
    const double t = 3.0;
    emg_avg_sample p0;
    predict(&d, t, &p0);
    d.newtonian = EMG_NEWTONIAN_N;
    double prev = 0.0;
    for (double delta = 1e-1; delta > 0.9e-5; delta /= 10.0) {
        d.newtonian_N = delta;
        emg_avg_sample p;
        predict(&d, t, &p);
        double diff = sample_diff(&p, &p0);
        printf("N = %g: max difference to N = 0: %.17g\n", delta, diff);
        if (prev > 0.0) assert_true(prev / diff > 8.0 && prev / diff < 12.0);
        prev = diff;
    }
}

/* The series/direct crossovers of the stable forms (x = I3 t / C = 0.5,
 * y = 0.1) are continuous to rounding (1e-12 relative steps of I3 and tau3
 * move the result by less than 1e-10). */
static void test_crossovers_continuous(void **state)
{
    (void)state;
    emg_model_def d = base_def();
    const double t = 2.0;
    emg_avg_sample lo, hi;
    d.I3 = 0.5 * d.C / t * (1.0 - 1e-12);
    predict(&d, t, &lo);
    d.I3 = 0.5 * d.C / t * (1.0 + 1e-12);
    predict(&d, t, &hi);
    double diff = sample_diff(&lo, &hi);
    printf("across x = 0.5: %.3g\n", diff);
    assert_true(diff < 1e-10);
    /* y = t h(x) (tau3 - q I3 / C) / D0 = 0.1 at t: solve for tau3 */
    d = base_def();
    const double C = d.C, u = cos(k_euler0[1]), q = 5.0 * u, d0 = C * k_w0[2] - q;
    const double x = d.I3 * t / C, hx = expm1(x) / x;
    const double tau3_cross = 0.1 * d0 / (t * hx) + q * d.I3 / C;
    d.tau3 = tau3_cross * (1.0 - 1e-12);
    predict(&d, t, &lo);
    d.tau3 = tau3_cross * (1.0 + 1e-12);
    predict(&d, t, &hi);
    diff = sample_diff(&lo, &hi);
    printf("across y = 0.1: %.3g\n", diff);
    assert_true(diff < 1e-10);
}

/* ------------------------------------------------------------------ refusals */

static void perturb_fn(const emg_model *m, const emg_state *s, double out[3], void *ctx)
{
    (void)m;
    (void)s;
    (void)ctx;
    out[0] += 0.0;
}

static void expect_refusal(const emg_model_def *d, const double euler[3], const double w[3], double horizon,
                           const char *field)
{
    emg_model m;
    emg_state s;
    build(d, euler, w, &m, &s);
    emg_avg avg;
    memset(&avg, 0x5a, sizeof avg);
    emg_avg untouched = avg;
    emg_error err;
    emg_status st = emg_avg_init(&avg, &m, &s, horizon, &err);
    printf("refused (%s): %s\n", err.field, err.message);
    assert_int_equal(st, EMG_ERR_REFUSED);
    assert_int_equal(err.status, EMG_ERR_REFUSED);
    assert_string_equal(err.field, field);
    assert_true(strlen(err.message) > 20);
    assert_memory_equal(&avg, &untouched, sizeof avg);
}

static void test_refuse_perturb(void **state)
{
    (void)state;
    emg_model_def d = base_def();
    d.perturb = perturb_fn;
    expect_refusal(&d, k_euler0, k_w0, 4.0, "perturb");
}

static void test_refuse_field_not_vertical(void **state)
{
    (void)state;
    emg_model_def d = base_def();
    d.field_world[0] = 0.1;
    expect_refusal(&d, k_euler0, k_w0, 4.0, "field_world");
}

static void test_refuse_newtonian_not_vertical(void **state)
{
    (void)state;
    emg_model_def d = base_def();
    d.newtonian_dir_world[0] = 1.0;
    d.newtonian_dir_world[2] = -1.0;
    expect_refusal(&d, k_euler0, k_w0, 4.0, "newtonian_dir_world");
}

/* The model accepts A == C (a spherical top); the predictor must not. */
static void test_refuse_A_equals_C(void **state)
{
    (void)state;
    emg_model_def d = base_def();
    d.C = d.A;
    emg_model m;
    emg_error err;
    assert_int_equal(emg_model_init(&m, &d, &err), EMG_OK);
    expect_refusal(&d, k_euler0, k_w0, 4.0, "C");
}

static void test_refuse_vertical_axis(void **state)
{
    (void)state;
    emg_model_def d = base_def();
    const double e[3] = {0.0, 1e-3, 0.0};
    expect_refusal(&d, e, k_w0, 4.0, "theta");
}

/* C wz0 = q (the charge cancels the spin's gyroscopic stiffness). */
static void test_refuse_beta_near_zero(void **state)
{
    (void)state;
    emg_model_def d = base_def();
    double u = cos(k_euler0[1]);
    d.charge = d.C * k_w0[2] / (u * d.field_world[2] * d.charge_offset * d.charge_offset);
    expect_refusal(&d, k_euler0, k_w0, 4.0, "beta");
}

/* A braking axial torque drives wz through zero at t = 5 s: refused over a
 * 10 s horizon, accepted over 2 s (where wz has fallen to 0.6 wz0). */
static void test_refuse_beta_sign_change(void **state)
{
    (void)state;
    emg_model_def d = base_def();
    d.charge = 0.0;
    d.I3 = 0.0;
    d.tau3 = -d.C * k_w0[2] / 5.0;
    d.I1 = 0.0;
    d.gravity = 1.0;
    expect_refusal(&d, k_euler0, k_w0, 10.0, "beta");
    emg_model m;
    emg_state s;
    build(&d, k_euler0, k_w0, &m, &s);
    emg_avg avg;
    emg_error err;
    emg_status st = emg_avg_init(&avg, &m, &s, 2.0, &err);
    if (st != EMG_OK) fail_msg("%s", err.message);
}

/* Spin too slow: wz0 = 2 rad/s under a heavy weight. */
static void test_refuse_slow_spin(void **state)
{
    (void)state;
    emg_model_def d = base_def();
    const double w[3] = {0.2, 0.3, 2.0};
    d.charge = 0.0;
    d.I3 = d.tau3 = 0.0;
    expect_refusal(&d, k_euler0, w, 4.0, "eps");
}

static void test_invalid_arguments(void **state)
{
    (void)state;
    emg_model_def d = base_def();
    emg_model m;
    emg_state s;
    build(&d, k_euler0, k_w0, &m, &s);
    emg_avg avg;
    emg_error err;
    assert_int_equal(emg_avg_init(&avg, &m, &s, -1.0, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "horizon");
    assert_int_equal(emg_avg_init(&avg, &m, &s, NAN, &err), EMG_ERR_INVALID);
    emg_state bad = s;
    bad.w_body[1] = NAN;
    assert_int_equal(emg_avg_init(&avg, &m, &bad, 1.0, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "state");
    emg_avg_options o = emg_avg_options_default();
    o.eps_max = -1.0;
    assert_int_equal(emg_avg_init_with(&avg, &m, &s, 1.0, &o, &err), EMG_ERR_INVALID);
    assert_int_equal(emg_avg_init(&avg, &m, &s, 1.0, &err), EMG_OK);
    emg_avg_sample p;
    assert_int_equal(emg_avg_eval(&avg, 1.5, &p, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "t");
    assert_int_equal(emg_avg_eval(&avg, -0.1, &p, &err), EMG_ERR_INVALID);
    assert_int_equal(emg_avg_eval(&avg, NAN, &p, &err), EMG_ERR_INVALID);
    assert_int_equal(emg_avg_eval(&avg, 1.0, &p, NULL), EMG_OK);
    /* a tighter eps_max refuses what the default accepts */
    o = emg_avg_options_default();
    o.eps_max = 0.5 * avg.eps;
    assert_int_equal(emg_avg_init_with(&avg, &m, &s, 1.0, &o, &err), EMG_ERR_REFUSED);
    assert_string_equal(err.field, "eps");
}

/* eps is the largest of its parts, each as the header defines it (hand
 * computed here for a case without damping, where nu = (C wz0 - q)/A). */
static void test_eps_definition(void **state)
{
    (void)state;
    emg_model_def d = base_def();
    d.I1 = d.I3 = d.tau3 = 0.0;
    emg_model m;
    emg_state s;
    build(&d, k_euler0, k_w0, &m, &s);
    emg_avg avg;
    emg_error err;
    assert_int_equal(emg_avg_init(&avg, &m, &s, 2.0, &err), EMG_OK);
    double u = cos(k_euler0[1]);
    double q = 5.0 * u, beta = d.C * k_w0[2] - q, nu = beta / d.A;
    double K = d.mass * d.gravity * d.com_offset + d.newtonian_N * (d.C - d.A) * u;
    assert_true(fabs(avg.nu - nu) < 1e-14 * nu);
    assert_true(fabs(avg.eps_parts.transverse - hypot(k_w0[0], k_w0[1]) / nu) < 1e-15);
    assert_true(fabs(avg.eps_parts.precession - K / (beta * nu)) < 1e-15);
    assert_true(fabs(avg.eps_parts.newtonian - d.newtonian_N * (d.C - d.A) / (beta * nu)) < 1e-15);
    assert_true(fabs(avg.eps_parts.lorentz - 5.0 * K / (beta * beta * nu)) < 1e-15);
    assert_true(avg.eps_parts.damping == 0.0 && avg.eps_parts.axial == 0.0);
    double mx = fmax(fmax(avg.eps_parts.transverse, avg.eps_parts.precession),
                     fmax(avg.eps_parts.newtonian, avg.eps_parts.lorentz));
    assert_true(avg.eps == mx);
}

/* ------------------------------------------------------------------ monitor */

/* The prediction's own state deviates by zero; a state with known offsets
 * in the Euler angles and a scaled w deviates by exactly those. */
static void test_monitor(void **state)
{
    (void)state;
    emg_model_def d = base_def();
    emg_model m;
    emg_state s;
    build(&d, k_euler0, k_w0, &m, &s);
    emg_avg avg;
    emg_error err;
    assert_int_equal(emg_avg_init(&avg, &m, &s, 4.0, &err), EMG_OK);
    emg_avg_sample p;
    assert_int_equal(emg_avg_eval(&avg, 2.5, &p, &err), EMG_OK);
    emg_avg_deviation dev;
    assert_int_equal(emg_avg_deviation_eval(&avg, &p.state, &dev, &err), EMG_OK);
    assert_true(fabs(dev.d_psi) < 1e-12 && fabs(dev.d_theta) < 1e-12 && fabs(dev.d_phi) < 1e-12);
    assert_true(dev.d_axis < 1e-7 && fabs(dev.d_w_norm) < 1e-12 && dev.d_w_body == 0.0);
    /* offsets */
    double e[3] = {p.euler[0] + 0.1, p.euler[1] + 0.05, p.euler[2] - 0.2};
    double w[3] = {1.01 * p.w_body[0], 1.01 * p.w_body[1], 1.01 * p.w_body[2]};
    emg_state off;
    assert_int_equal(emg_state_from_euler(&off, 2.5, e, w, &err), EMG_OK);
    assert_int_equal(emg_avg_deviation_eval(&avg, &off, &dev, &err), EMG_OK);
    assert_true(fabs(dev.d_psi - 0.1) < 1e-12);
    assert_true(fabs(dev.d_theta - 0.05) < 1e-12);
    assert_true(fabs(dev.d_phi + 0.2) < 1e-12);
    assert_true(fabs(dev.d_w_norm_rel - 0.01) < 1e-13);
    assert_true(fabs(dev.d_w_body - 0.01 * p.w_norm) < 1e-12);
    /* symmetry axis z-x-z: (sin th sin psi, -sin th cos psi, cos th) */
    double a1[3] = {sin(p.euler[1]) * sin(p.euler[0]), -sin(p.euler[1]) * cos(p.euler[0]), cos(p.euler[1])};
    double a2[3] = {sin(e[1]) * sin(e[0]), -sin(e[1]) * cos(e[0]), cos(e[1])};
    double ang = acos(emg_vec3_dot(a1, a2));
    assert_true(fabs(dev.d_axis - ang) < 1e-9);
    /* outside the interval, non-finite state */
    off.t = 5.0;
    assert_int_equal(emg_avg_deviation_eval(&avg, &off, &dev, &err), EMG_ERR_INVALID);
    off.t = 1.0;
    off.q[0] = NAN;
    assert_int_equal(emg_avg_deviation_eval(&avg, &off, &dev, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "state");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_closed_form_vs_quadrature),
        cmocka_unit_test(test_limit_I3_zero),
        cmocka_unit_test(test_limit_tau3_zero),
        cmocka_unit_test(test_limit_Q_zero),
        cmocka_unit_test(test_limit_a_zero_with_charge),
        cmocka_unit_test(test_limit_N_zero),
        cmocka_unit_test(test_crossovers_continuous),
        cmocka_unit_test(test_refuse_perturb),
        cmocka_unit_test(test_refuse_field_not_vertical),
        cmocka_unit_test(test_refuse_newtonian_not_vertical),
        cmocka_unit_test(test_refuse_A_equals_C),
        cmocka_unit_test(test_refuse_vertical_axis),
        cmocka_unit_test(test_refuse_beta_near_zero),
        cmocka_unit_test(test_refuse_beta_sign_change),
        cmocka_unit_test(test_refuse_slow_spin),
        cmocka_unit_test(test_invalid_arguments),
        cmocka_unit_test(test_eps_definition),
        cmocka_unit_test(test_monitor),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
