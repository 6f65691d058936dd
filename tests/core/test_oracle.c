/* The exact nutation bounds and period (roots of the quartic f(u), no time
 * stepping) against the extremes and period of an RK4 trajectory. */
#include <math.h>
#include <string.h>
#include "emg_test.h"
#include "emgyro/emgyro.h"

typedef struct oracle_case {
    const char *name;
    double wz0, theta0, w_perp[2]; /* w_perp = (0, 0): a turning-point start */
    double QBl2;                   /* Q B l^2, sign of Q */
    double N;
} oracle_case;

static emg_model case_model(const oracle_case *c)
{
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.5;
    d.mass = 1.0;
    d.gravity = 9.81;
    d.com_offset = 1.0 / 9.81; /* k = 1 */
    d.charge = c->QBl2 / (0.25 * 2.0);
    d.charge_offset = 0.5;
    d.field_world[2] = 2.0;
    if (c->N != 0.0) {
        d.newtonian = EMG_NEWTONIAN_N;
        d.newtonian_N = c->N;
    }
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    return m;
}

static double u_of(const emg_state *s)
{
    double g[3];
    emg_state_gamma(s, g);
    return g[2];
}

static double du_of(const emg_state *s)
{
    double g[3];
    emg_state_gamma(s, g);
    return g[0] * s->w_body[1] - g[1] * s->w_body[0]; /* (gamma x w)_z = d gamma3/dt */
}

/* Refine a sign change of u' inside the step [s, s + h] by bisection on the
 * length of one RK4 step from s (error of one sub-step ~ d^5). */
static emg_state refine(const emg_model *m, const emg_state *s, double h)
{
    double lo = 0.0, hi = h, d0 = du_of(s);
    emg_state mid = *s;
    for (int it = 0; it < 60; ++it) {
        double d = 0.5 * (lo + hi);
        mid = *s;
        if (d > 0.0) emg_rk4_step(m, &mid, d, NULL);
        if ((du_of(&mid) > 0.0) == (d0 > 0.0)) lo = d;
        else hi = d;
    }
    return mid;
}

static void check_case(const oracle_case *c)
{
    emg_model m = case_model(c);
    emg_state s;
    const double e[3] = {0.0, c->theta0, 0.0}, w[3] = {c->w_perp[0], c->w_perp[1], c->wz0};
    emg_state_from_euler(&s, 0.0, e, w, NULL);
    emg_nutation nut;
    emg_error err;
    assert_int_equal(emg_nutation_eval(&m, &s, &nut, &err), EMG_OK);
    print_message("%s: oracle theta in [%.15f, %.15f], period %.15f s\n", c->name, nut.theta_min, nut.theta_max,
                  nut.period);
    assert_true(nut.period > 0.0);
    assert_true(nut.theta_max - nut.theta_min > 1e-4); /* a real nutation, not a fixed point */

    const double h = nut.period / 400.0;
    const long steps = (long)(3.3 * nut.period / h);
    double u_hi = -2.0, u_lo = 2.0, t_first_max = -1.0, t_last_max = -1.0;
    int maxima = 0;
    for (long k = 0; k < steps; ++k) {
        emg_state prev = s;
        assert_int_equal(emg_rk4_step(&m, &s, h, NULL), EMG_OK);
        double a = du_of(&prev), b = du_of(&s);
        if (a != 0.0 && (a > 0.0) != (b > 0.0)) {
            emg_state x = refine(&m, &prev, h);
            double u = u_of(&x);
            u_hi = fmax(u_hi, u);
            u_lo = fmin(u_lo, u);
            if (a > 0.0) { /* u maximum = theta minimum */
                if (maxima == 0) t_first_max = x.t;
                t_last_max = x.t;
                ++maxima;
            }
        }
    }
    /* include the start: at a turning-point start u0 is one of the bounds */
    emg_state s0;
    emg_state_from_euler(&s0, 0.0, e, w, NULL);
    u_hi = fmax(u_hi, u_of(&s0));
    u_lo = fmin(u_lo, u_of(&s0));
    print_message("%s: rk4    theta in [%.15f, %.15f], %d periods measured\n", c->name, acos(u_hi), acos(u_lo),
                  maxima - 1);
    EMG_ASSERT_NEAR(u_hi, nut.u_max, 1e-9);
    EMG_ASSERT_NEAR(u_lo, nut.u_min, 1e-9);
    EMG_ASSERT_NEAR(acos(u_hi), nut.theta_min, 1e-8);
    EMG_ASSERT_NEAR(acos(u_lo), nut.theta_max, 1e-8);
    assert_true(maxima >= 3);
    double period = (t_last_max - t_first_max) / (double)(maxima - 1);
    print_message("%s: rk4 period %.15f s (oracle %.15f s, rel. diff %.2e)\n", c->name, period, nut.period,
                  fabs(period - nut.period) / nut.period);
    EMG_ASSERT_NEAR(period, nut.period, 1e-9 * nut.period);
}

static void test_fast_top(void **unused)
{
    (void)unused;
    const oracle_case cases[] = {
        {"fast top, Q > 0, turning-point start", 20.0, 0.7, {0.0, 0.0}, 1.0, 1.5},
        {"fast top, Q < 0, turning-point start", 20.0, 0.7, {0.0, 0.0}, -1.0, 1.5},
        {"fast top, Q > 0, moving start", 20.0, 0.7, {0.4, -0.3}, 1.0, 0.0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) check_case(&cases[i]);
}

static void test_slow_top(void **unused)
{
    (void)unused;
    const oracle_case cases[] = {
        {"slow top, Q > 0, moving start", 4.0, 0.7, {1.0, 0.5}, 2.0, 0.5},
        {"slow top, Q < 0, moving start", 4.0, 0.7, {1.0, 0.5}, -2.0, 0.5},
        {"slow top, Q < 0, turning-point start", 4.0, 1.1, {0.0, 0.0}, -1.5, 0.0},
        {"slow top, Q > 0, turning-point start", 4.0, 1.1, {0.0, 0.0}, 3.0, 0.0},
        /* theta' = wx cos(phi) - wy sin(phi) = 0 at phi = 0, but a fast precession psi' = wy / sin(theta)
         * makes the top rise: u0 is the lower root of f, the other branch of the deflation */
        {"slow top, Q > 0, fast-precession turning-point start (rises)", 4.0, 1.1, {0.0, 6.0}, 1.0, 0.5},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) check_case(&cases[i]);
}

static void test_period_limit_of_steady_precession(void **unused)
{
    (void)unused;
    /* Without any torque, a top spinning exactly about its axis keeps it fixed: theta stays at
     * theta0, f has a double root at u0, and both bounds must be theta0. */
    emg_model_def d = emg_model_def_default();
    d.gravity = 0.0;
    emg_model m;
    assert_int_equal(emg_model_init(&m, &d, NULL), EMG_OK);
    emg_state s;
    const double e[3] = {0.0, 0.6, 0.0}, w[3] = {0.0, 0.0, 10.0};
    emg_state_from_euler(&s, 0.0, e, w, NULL);
    emg_nutation nut;
    assert_int_equal(emg_nutation_eval(&m, &s, &nut, NULL), EMG_OK);
    EMG_ASSERT_NEAR(nut.theta_min, 0.6, 1e-12);
    EMG_ASSERT_NEAR(nut.theta_max, 0.6, 1e-12);
    /* theta constant: no period of its own, the small-nutation limit apart (torque-free:
     * the axis cones at C wz / A, so the small nutation has 2 pi A / (C wz)) */
    assert_true(nut.period == 0.0);
    EMG_ASSERT_NEAR(nut.small_nutation_period, 2.0 * EMG_PI / (d.C * 10.0 / d.A), 1e-12);
}

/* theta from the quaternion (w, x, y, z) with its digits near both poles:
 * sin^2(theta/2) = x^2 + y^2, cos^2(theta/2) = w^2 + z^2. */
static double theta_of(const emg_state *s)
{
    return 2.0 * atan2(sqrt(s->q[1] * s->q[1] + s->q[2] * s->q[2]), sqrt(s->q[0] * s->q[0] + s->q[3] * s->q[3]));
}

/* The extremes of theta over `duration` [s] from a DOP853 run at rtol =
 * atol = 1e-13: every sign change of u' inside a step (16 samples of the
 * dense output) refined by bisection on the dense output; the start is
 * included. */
static void dop853_theta_extremes(const emg_model *m, const emg_state *s0, double duration, double *theta_lo,
                                  double *theta_hi)
{
    emg_dop853_options opts = emg_dop853_options_default();
    opts.rtol = opts.atol = 1e-13;
    emg_dop853 ig;
    emg_error err;
    if (emg_dop853_init(&ig, m, s0, &opts, &err) != EMG_OK) fail_msg("%s", err.message);
    double lo = theta_of(s0), hi = lo;
    while (ig.t < duration) {
        if (emg_dop853_step(&ig, duration, &err) != EMG_OK) fail_msg("%s", err.message);
        emg_state a, b;
        assert_int_equal(emg_dop853_dense(&ig, ig.t_old, &a, NULL), EMG_OK);
        for (int k = 1; k <= 16; ++k) {
            double tb = k == 16 ? ig.t : ig.t_old + (ig.t - ig.t_old) * k / 16.0;
            assert_int_equal(emg_dop853_dense(&ig, tb, &b, NULL), EMG_OK);
            double da = du_of(&a), db = du_of(&b);
            if (da != 0.0 && db != 0.0 && (da > 0.0) != (db > 0.0)) {
                double t1 = a.t, t2 = b.t;
                emg_state x = a;
                for (int it = 0; it < 80; ++it) {
                    double tm = 0.5 * (t1 + t2);
                    assert_int_equal(emg_dop853_dense(&ig, tm, &x, NULL), EMG_OK);
                    if ((du_of(&x) > 0.0) == (da > 0.0)) t1 = tm;
                    else t2 = tm;
                }
                lo = fmin(lo, theta_of(&x));
                hi = fmax(hi, theta_of(&x));
            }
            a = b;
        }
        lo = fmin(lo, theta_of(&a));
        hi = fmax(hi, theta_of(&a));
    }
    *theta_lo = lo;
    *theta_hi = hi;
}

/* Near the poles u = cos(theta) keeps too few digits: theta0 = 1e-9 gave
 * the bounds [0, 0] (not containing theta0), theta0 = pi - 5.4e-8 bounds
 * 2e-9 rad off. The bounds must be within 1e-12 rad of a converged DOP853
 * run's extremes at every start near 0 and pi (and just outside the
 * switch to the pole's variable, 1 - |u| = 0.01), moving and turning-point
 * starts, with and without the Lorentz term. */
static void test_bounds_near_the_poles(void **unused)
{
    (void)unused;
    const double pi = 3.14159265358979323846;
    const oracle_case cases[] = {
        {"theta0 1e-9, moving", 20.0, 1e-9, {0.5, 0.0}, 1.0, 0.0},
        {"theta0 1e-9, turning point", 20.0, 1e-9, {0.0, 0.0}, 0.0, 0.0},
        {"theta0 1e-6, moving, Q < 0", 20.0, 1e-6, {0.3, -0.2}, -1.0, 0.0},
        {"theta0 1e-4, moving", 4.0, 1e-4, {0.2, 0.1}, 1.0, 0.5},
        {"theta0 0.15 (u path), moving", 20.0, 0.15, {0.4, 0.0}, 1.0, 0.0},
        {"theta0 pi - 5.4e-8, turning point", 20.0, pi - 5.4e-8, {0.0, 0.0}, 0.0, 0.0},
        {"theta0 pi - 1e-9, moving", 20.0, pi - 1e-9, {0.5, 0.0}, 1.0, 0.0},
        {"theta0 pi - 1e-6, moving, Q < 0", 4.0, pi - 1e-6, {0.3, 0.2}, -1.0, 0.5},
        {"theta0 pi - 0.15 (u path), moving", 20.0, pi - 0.15, {0.4, 0.0}, 1.0, 0.0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        const oracle_case *c = &cases[i];
        emg_model m = case_model(c);
        emg_state s;
        const double e[3] = {0.0, c->theta0, 0.0}, w[3] = {c->w_perp[0], c->w_perp[1], c->wz0};
        emg_state_from_euler(&s, 0.0, e, w, NULL);
        emg_nutation nut;
        emg_error err;
        emg_status st = emg_nutation_eval(&m, &s, &nut, &err);
        if (st != EMG_OK) fail_msg("%s: %s %s", c->name, emg_status_name(st), err.message);
        assert_true(nut.period > 0.0);
        double lo, hi;
        dop853_theta_extremes(&m, &s, 2.5 * nut.period, &lo, &hi);
        print_message("%-36s oracle [%.17g, %.17g], dop853 [%.17g, %.17g] (diff %.1e, %.1e)\n", c->name, nut.theta_min,
                      nut.theta_max, lo, hi, nut.theta_min - lo, nut.theta_max - hi);
        assert_true(nut.theta_min <= theta_of(&s) && theta_of(&s) <= nut.theta_max);
        EMG_ASSERT_NEAR(nut.theta_min, lo, 1e-12);
        EMG_ASSERT_NEAR(nut.theta_max, hi, 1e-12);
    }
}

/* A sleeping top (theta = 0, spin only) keeps theta = 0: the period is 0
 * (it was the small-nutation period, 0.2445 s for paper-fig3's top) and
 * small_nutation_period is that of a small nutation about the vertical,
 * 2 pi A / sqrt(C^2 wz^2 - 4 A k) without a field (the two precession
 * rates of the linearised axis differ by sqrt(C^2 wz^2 - 4 A k) / A). */
static void test_sleeping_top_has_theta_constant(void **unused)
{
    (void)unused;
    const oracle_case c = {"sleeping", 20.0, 0.0, {0.0, 0.0}, 0.0, 0.0};
    emg_model m = case_model(&c); /* A = 1, C = 1.5, k = 1 */
    emg_state s;
    const double e[3] = {0.0, 0.0, 0.0}, w[3] = {0.0, 0.0, 20.0};
    emg_state_from_euler(&s, 0.0, e, w, NULL);
    emg_nutation nut;
    emg_error err;
    assert_int_equal(emg_nutation_eval(&m, &s, &nut, &err), EMG_OK);
    print_message("sleeping top: theta [%g, %g], period %g s, small_nutation_period %.17g s\n", nut.theta_min,
                  nut.theta_max, nut.period, nut.small_nutation_period);
    assert_true(nut.theta_min == 0.0 && nut.theta_max == 0.0);
    assert_true(nut.period == 0.0);
    const double expected = 2.0 * EMG_PI / sqrt(1.5 * 1.5 * 20.0 * 20.0 - 4.0);
    EMG_ASSERT_NEAR(nut.small_nutation_period, expected, 1e-12 * expected);
}

/* A top released at rest to within rounding: |w| = 1e-12 ... 1e-9 rad/s,
 * the transverse part along the line of nodes so that u' = (gamma x w)_3
 * is of the size of w. Without spin the quartic's roots in [-1, 1] are
 * u0 and -1 (the top falls over, through the bottom), so theta runs from
 * theta0 to pi, less the miss the spin makes at the bottom (1.35e-9 rad
 * at |w| = 1e-9 rad/s: within 10 |w| s).
 * Before, with u' not small against |w| the start was not taken for a
 * turning point, the root 1e-25 from u0 fell on the wrong side, and the
 * bounds came out [theta0, theta0] (theta_max < theta_min by 3e-16). */
static void test_released_at_rest_falls_over(void **unused)
{
    (void)unused;
    const oracle_case c = {"at rest", 0.0, 1.0, {0.0, 0.0}, 0.0, 0.0};
    emg_model m = case_model(&c);
    const double speeds[] = {1e-12, 1e-10, 1e-9}, thetas[] = {1.0, 1.2970175425633079, 2.5};
    for (size_t i = 0; i < sizeof speeds / sizeof speeds[0]; ++i)
        for (size_t j = 0; j < sizeof thetas / sizeof thetas[0]; ++j) {
            const double euler[3] = {1e-12, thetas[j], 1.5};
            const double w_body[3] = {0.0, speeds[i], speeds[i]};
            emg_state s;
            assert_int_equal(emg_state_from_euler(&s, 0.0, euler, w_body, NULL), EMG_OK);
            emg_nutation nut;
            emg_error err;
            assert_int_equal(emg_nutation_eval(&m, &s, &nut, &err), EMG_OK);
            if (!(fabs(nut.theta_min - thetas[j]) <= 1e-12 && nut.theta_max >= EMG_PI - 10.0 * speeds[i] &&
                  nut.theta_max <= EMG_PI && nut.period > 0.0))
                fail_msg("|w| = %g, theta0 = %.17g: theta in [%.17g, %.17g], period %g", speeds[i], thetas[j],
                         nut.theta_min, nut.theta_max, nut.period);
        }
}

static void test_refusals(void **unused)
{
    (void)unused;
    const oracle_case c = {"x", 20.0, 0.7, {0.0, 0.0}, 1.0, 1.5};
    emg_model m = case_model(&c);
    emg_model_def d = m.def;
    d.I3 = 0.1;
    emg_model damped;
    assert_int_equal(emg_model_init(&damped, &d, NULL), EMG_OK);
    emg_state s;
    const double e[3] = {0.0, 0.7, 0.0}, w[3] = {0.0, 0.0, 20.0};
    emg_state_from_euler(&s, 0.0, e, w, NULL);
    emg_nutation nut;
    emg_error err;
    assert_int_equal(emg_nutation_eval(&damped, &s, &nut, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "I3");
    d = m.def;
    d.field_world[1] = 0.5;
    emg_model tilted;
    assert_int_equal(emg_model_init(&tilted, &d, NULL), EMG_OK);
    assert_int_equal(emg_nutation_eval(&tilted, &s, &nut, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "field_world");
    assert_non_null(strstr(err.message, "vertical"));
}

/* A body scaled in size (A, C, mass and charge by the same factor s) has
 * the same motion: k/A, Q B l^2/A and C/A do not change. The oracle works
 * in units of A, so it gives the unscaled bounds and period at every s; with
 * the raw quartic (coefficients ~ A^2) s = 1e-160 gave theta_max =
 * 0.49999999999999989 instead of 0.50104815556 (subnormal coefficients),
 * s <= 1e-180 a refusal, and s >= 1e155 an overflow. */
static void test_scaled_bodies_give_the_same_nutation(void **unused)
{
    (void)unused;
    const double scales[] = {1e-160, 1e-200, 1e-300, 1e-100, 1e+150, 1e+200, 1e+300};
    const struct {
        double theta0, w[3], Q, N;
    } cases[] = {
        {0.5, {0.0, 0.0, 20.0}, 0.0, 0.0},  /* a turning-point start */
        {0.7, {0.4, -0.3, 20.0}, 2.0, 1.5}, /* moving, with the Lorentz and Newtonian terms */
        {1.1, {0.0, 6.0, 4.0}, 1.0, 0.5},   /* a slow top that rises */
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; ++c) {
        emg_model_def d = emg_model_def_default();
        d.A = 1.0;
        d.C = 1.5;
        d.mass = 1.0;
        d.com_offset = 0.1;
        d.charge = cases[c].Q;
        d.charge_offset = 0.5;
        d.field_world[2] = 2.0;
        if (cases[c].N != 0.0) {
            d.newtonian = EMG_NEWTONIAN_N;
            d.newtonian_N = cases[c].N;
        }
        emg_model m;
        assert_int_equal(emg_model_init(&m, &d, NULL), EMG_OK);
        emg_state s;
        const double e[3] = {0.0, cases[c].theta0, 0.0};
        emg_state_from_euler(&s, 0.0, e, cases[c].w, NULL);
        emg_nutation ref;
        emg_error err;
        assert_int_equal(emg_nutation_eval(&m, &s, &ref, &err), EMG_OK);
        for (size_t i = 0; i < sizeof scales / sizeof scales[0]; ++i) {
            emg_model_def ds = d;
            ds.A *= scales[i];
            ds.C *= scales[i];
            ds.mass *= scales[i];
            ds.charge *= scales[i];
            emg_model ms;
            if (emg_model_init(&ms, &ds, &err) != EMG_OK) fail_msg("scale %g: %s", scales[i], err.message);
            emg_nutation nut;
            emg_status st = emg_nutation_eval(&ms, &s, &nut, &err);
            if (st != EMG_OK) fail_msg("case %zu, scale %g: %s (%s)", c, scales[i], emg_status_name(st), err.message);
            print_message("case %zu, scale %-7g: theta in [%.17g, %.17g], period %.17g s\n", c, scales[i],
                          nut.theta_min, nut.theta_max, nut.period);
            EMG_ASSERT_NEAR(nut.theta_min, ref.theta_min, 1e-12);
            EMG_ASSERT_NEAR(nut.theta_max, ref.theta_max, 1e-12);
            EMG_ASSERT_NEAR(nut.period, ref.period, 1e-12 * ref.period);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fast_top),
        cmocka_unit_test(test_slow_top),
        cmocka_unit_test(test_period_limit_of_steady_precession),
        cmocka_unit_test(test_bounds_near_the_poles),
        cmocka_unit_test(test_sleeping_top_has_theta_constant),
        cmocka_unit_test(test_released_at_rest_falls_over),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_scaled_bodies_give_the_same_nutation),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
