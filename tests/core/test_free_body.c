/* The free rigid-body gyro: loads against hand-computed values, exact free
 * fall and torque-free Euler motion, cyclotron motion of a charge at the
 * centre of mass, the fixed-point model recovered when O = G, observed
 * order 4 of RK4, and the invariants (energy, C wz, the canonical momentum
 * m v + Q B x x_Q). */
#include <string.h>
#include "emg_test.h"
#include "emgyro/emgyro.h"

static emg_model build(const emg_model_def *d)
{
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, d, &err) != EMG_OK) fail_msg("%s", err.message);
    return m;
}

/* Everything on: weight, Newtonian (tilted centre), Lorentz (tilted field),
 * charge and centre of mass off each other; optional damping. */
static emg_model full_model(int damped)
{
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.5;
    d.mass = 2.0;
    d.gravity = 9.81;
    d.com_offset = 0.2; /* A_cm = 0.92 */
    d.charge = 2.0;
    d.charge_offset = 0.5;
    d.field_world[0] = 0.8;
    d.field_world[2] = 2.0;
    d.newtonian = EMG_NEWTONIAN_N;
    d.newtonian_N = 1.5;
    d.newtonian_dir_world[0] = 0.3;
    d.newtonian_dir_world[2] = -1.0;
    if (damped) {
        d.I1 = 0.05;
        d.I3 = 0.02;
        d.tau3 = 0.3;
    }
    return build(&d);
}

static emg_free_state start(void)
{
    emg_free_state s;
    memset(&s, 0, sizeof s);
    const double e[3] = {0.1, 0.7, 0.2};
    emg_quat_from_euler(e, s.q);
    s.w_body[0] = 0.3;
    s.w_body[1] = -0.4;
    s.w_body[2] = 20.0;
    s.x_cm_world[0] = 1.0;
    s.x_cm_world[1] = 2.0;
    s.x_cm_world[2] = 3.0;
    s.v_cm_world[0] = 0.5;
    s.v_cm_world[1] = -0.25;
    s.v_cm_world[2] = 4.0;
    return s;
}

static double distance(const emg_free_state *a, const emg_free_state *b)
{
    double d = 0.0;
    for (int i = 0; i < 3; ++i) {
        d = fmax(d, fabs(a->x_cm_world[i] - b->x_cm_world[i]));
        d = fmax(d, fabs(a->v_cm_world[i] - b->v_cm_world[i]));
        d = fmax(d, fabs(a->w_body[i] - b->w_body[i]));
    }
    for (int i = 0; i < 4; ++i) d = fmax(d, fabs(a->q[i] - b->q[i]));
    return d;
}

/* Lorentz force at the charge with that point's velocity, and its torque
 * about G, worked by hand at the identity orientation:
 * r = (0, 0, l - z_G) = (0, 0, 0.4); w x r = (0.8, -0.4, 0);
 * v_Q = (0.5, -1, 0.25) + (0.8, -0.4, 0) = (1.3, -1.4, 0.25);
 * F = 3 v_Q x (0.3, 0, 2) = 3 (-2.8, -2.525, 0.42) = (-8.4, -7.575, 1.26);
 * weight (0, 0, -2 9.81); torque r x F = (-0.4 Fy, 0.4 Fx, 0) = (3.03, -3.36, 0). */
static void test_loads_by_hand(void **unused)
{
    (void)unused;
    emg_model_def d = emg_model_def_default();
    d.mass = 2.0;
    d.gravity = 9.81;
    d.com_offset = 0.1;
    d.charge = 3.0;
    d.charge_offset = 0.5;
    d.field_world[0] = 0.3;
    d.field_world[2] = 2.0;
    emg_model m = build(&d);
    emg_free_state s;
    memset(&s, 0, sizeof s);
    s.q[0] = 1.0;
    const double w[3] = {1.0, 2.0, 3.0}, v[3] = {0.5, -1.0, 0.25};
    memcpy(s.w_body, w, sizeof w);
    memcpy(s.v_cm_world, v, sizeof v);
    double f[3], tq[3];
    emg_free_loads(&m, &s, EMG_TERM_ALL, f, tq);
    EMG_ASSERT_NEAR(f[0], -8.4, 1e-14);
    EMG_ASSERT_NEAR(f[1], -7.575, 1e-14);
    EMG_ASSERT_NEAR(f[2], 1.26 - 19.62, 1e-14);
    EMG_ASSERT_NEAR(tq[0], 3.03, 1e-14);
    EMG_ASSERT_NEAR(tq[1], -3.36, 1e-14);
    EMG_ASSERT_NEAR(tq[2], 0.0, 1e-15);
    /* the weight alone: at G, no torque */
    emg_free_loads(&m, &s, EMG_TERM_GRAVITY, f, tq);
    EMG_ASSERT_NEAR(f[2], -19.62, 1e-14);
    assert_true(f[0] == 0.0 && f[1] == 0.0 && tq[0] == 0.0 && tq[1] == 0.0 && tq[2] == 0.0);
    /* the Lorentz force does no work: F . v_Q = 0 */
    emg_free_loads(&m, &s, EMG_TERM_LORENTZ, f, tq);
    EMG_ASSERT_NEAR(f[0] * 1.3 - f[1] * 1.4 + f[2] * 0.25, 0.0, 1e-14);

    /* Newtonian couple, tilted by alpha about x with the centre below:
     * c = (0, -sin a, -cos a), N c x (I_cm c) = N (C - A_cm) sin a cos a (1, 0, 0), A_cm = 1 - 2 0.01 */
    d.charge = 0.0;
    d.newtonian = EMG_NEWTONIAN_N;
    d.newtonian_N = 1.7;
    m = build(&d);
    const double a = 0.6;
    s.q[0] = cos(0.5 * a);
    s.q[1] = sin(0.5 * a);
    emg_free_loads(&m, &s, EMG_TERM_NEWTONIAN, f, tq);
    EMG_ASSERT_NEAR(tq[0], 1.7 * (1.5 - 0.98) * sin(a) * cos(a), 1e-14);
    EMG_ASSERT_NEAR(tq[1], 0.0, 1e-15);
    EMG_ASSERT_NEAR(tq[2], 0.0, 1e-15);
    assert_true(f[0] == 0.0 && f[1] == 0.0 && f[2] == 0.0);

    /* damping couple */
    d.I1 = 0.5;
    d.I3 = 0.25;
    d.tau3 = 0.125;
    m = build(&d);
    emg_free_loads(&m, &s, EMG_TERM_DISSIPATIVE, f, tq);
    EMG_ASSERT_NEAR(tq[0], -0.5, 1e-15);
    EMG_ASSERT_NEAR(tq[1], -1.0, 1e-15);
    EMG_ASSERT_NEAR(tq[2], 0.125 - 0.75, 1e-15);
}

/* O and its velocity from G and back, by hand: a quarter turn about x takes
 * body z to world -y, so G = O - z_G y; w = (1, 0, 0) moves G at (0, 0, -z_G). */
static void test_state_conversions(void **unused)
{
    (void)unused;
    emg_model_def d = emg_model_def_default();
    d.com_offset = 0.3;
    emg_model m = build(&d);
    emg_state s;
    s.t = 1.5;
    s.q[0] = s.q[1] = sqrt(0.5);
    s.q[2] = s.q[3] = 0.0;
    s.w_body[0] = 1.0;
    s.w_body[1] = s.w_body[2] = 0.0;
    const double o[3] = {1.0, 2.0, 3.0}, vo[3] = {0.1, 0.2, 0.3};
    emg_free_state f;
    emg_free_state_from_state(&m, &s, o, vo, &f);
    EMG_ASSERT_NEAR(f.x_cm_world[0], 1.0, 1e-15);
    EMG_ASSERT_NEAR(f.x_cm_world[1], 2.0 - 0.3, 1e-15);
    EMG_ASSERT_NEAR(f.x_cm_world[2], 3.0, 1e-15);
    EMG_ASSERT_NEAR(f.v_cm_world[0], 0.1, 1e-15);
    EMG_ASSERT_NEAR(f.v_cm_world[1], 0.2, 1e-15);
    EMG_ASSERT_NEAR(f.v_cm_world[2], 0.3 - 0.3, 1e-15);
    assert_true(f.t == 1.5 && f.w_body[0] == 1.0);
    double o2[3];
    emg_state back;
    emg_free_state_split(&m, &f, o2, &back);
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(o2[i], o[i], 1e-15);
    assert_memory_equal(&back, &s, sizeof s);
    double inertia[3];
    emg_free_inertia_cm(&m, inertia);
    EMG_ASSERT_NEAR(inertia[0], 1.0 - 0.09, 1e-15);
    EMG_ASSERT_NEAR(inertia[1], 1.0 - 0.09, 1e-15);
    EMG_ASSERT_NEAR(inertia[2], 1.5, 0.0);
}

/* No charge, no field, no centre: the centre of mass falls freely,
 * z = z0 + vz0 t - g t^2 / 2 (RK4 is exact on it), and the rotation is
 * torque-free Euler motion of the symmetric body about G: wz constant,
 * w_perp = w_perp0 exp(i n t), n = (C - A_cm) wz / A_cm, and the world
 * angular momentum R I_cm w constant. */
static void test_free_fall_and_euler_motion(void **unused)
{
    (void)unused;
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.5;
    d.mass = 2.0;
    d.com_offset = 0.2;
    emg_model m = build(&d);
    emg_free_state s = start(), s0 = s;
    const double h = 1e-3, T = 2.0;
    assert_int_equal(emg_free_rk4_integrate(&m, &s, h, 2000, NULL), EMG_OK);
    assert_true(s.t == T);
    /* exact up to the round-off of 2000 additions */
    EMG_ASSERT_NEAR(s.x_cm_world[0], 1.0 + 0.5 * T, 1e-12);
    EMG_ASSERT_NEAR(s.x_cm_world[1], 2.0 - 0.25 * T, 1e-12);
    EMG_ASSERT_NEAR(s.x_cm_world[2], 3.0 + 4.0 * T - 0.5 * 9.81 * T * T, 1e-12);
    EMG_ASSERT_NEAR(s.v_cm_world[2], 4.0 - 9.81 * T, 1e-12);
    EMG_ASSERT_NEAR(s.v_cm_world[0], 0.5, 1e-14);
    assert_true(s.w_body[2] == 20.0);
    const double a_cm = 1.0 - 2.0 * 0.04, n = (1.5 - a_cm) * 20.0 / a_cm;
    const double wx = 0.3 * cos(n * T) + 0.4 * sin(n * T), wy = 0.3 * sin(n * T) - 0.4 * cos(n * T);
    print_message("w_perp after %g s: (%.15g, %.15g), exact (%.15g, %.15g)\n", T, s.w_body[0], s.w_body[1], wx, wy);
    EMG_ASSERT_NEAR(s.w_body[0], wx, 1e-8);
    EMG_ASSERT_NEAR(s.w_body[1], wy, 1e-8);
    const double I[3] = {a_cm, a_cm, 1.5};
    double L0b[3], L1b[3], L0[3], L1[3];
    for (int i = 0; i < 3; ++i) {
        L0b[i] = I[i] * s0.w_body[i];
        L1b[i] = I[i] * s.w_body[i];
    }
    emg_quat_rotate(s0.q, L0b, L0);
    emg_quat_rotate(s.q, L1b, L1);
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(L1[i], L0[i], 1e-8 * 30.0);
}

/* A charge at the centre of mass (l = z_G: no torque) in a vertical field,
 * no weight: the centre of mass circles at w_c = Q B / m,
 * v = v0 (cos w_c t, -sin w_c t, 0), x = x0 + (v0 / w_c)(sin w_c t, cos w_c t - 1, 0). */
static void test_cyclotron_motion(void **unused)
{
    (void)unused;
    emg_model_def d = emg_model_def_default();
    d.mass = 2.0;
    d.gravity = 0.0;
    d.com_offset = 0.2;
    d.charge = 3.0;
    d.charge_offset = 0.2;
    d.field_world[2] = 1.5;
    emg_model m = build(&d);
    emg_free_state s = start();
    s.v_cm_world[0] = 2.0;
    s.v_cm_world[1] = s.v_cm_world[2] = 0.0;
    const double wc = 3.0 * 1.5 / 2.0, T = 3.0;
    /* RK4's phase error on the circle: measured 2.6e-12 in v at h = 1e-3, 1.6e-13 at h/2 */
    assert_int_equal(emg_free_rk4_integrate(&m, &s, 1e-3, 3000, NULL), EMG_OK);
    EMG_ASSERT_NEAR(s.v_cm_world[0], 2.0 * cos(wc * T), 1e-11);
    EMG_ASSERT_NEAR(s.v_cm_world[1], -2.0 * sin(wc * T), 1e-11);
    EMG_ASSERT_NEAR(s.x_cm_world[0], 1.0 + 2.0 / wc * sin(wc * T), 1e-11);
    EMG_ASSERT_NEAR(s.x_cm_world[1], 2.0 + 2.0 / wc * (cos(wc * T) - 1.0), 1e-11);
    EMG_ASSERT_NEAR(s.x_cm_world[2], 3.0, 1e-13);
    assert_true(s.w_body[2] == 20.0);
}

static void axial_push(const emg_model *m, const emg_state *s, double out[3], void *ctx)
{
    (void)m;
    (void)ctx;
    out[0] += 0.1 * s->w_body[1];
    out[2] += cos(3.0 * s->t);
}

/* With O = G (z_G = 0) and no charge, the rotation about G is the
 * fixed-point model's about O (same inertia, same couples) whatever the
 * centre of mass does: the free body's rotation equals emg_rk4_step's. */
static void test_fixed_point_model_when_o_is_g(void **unused)
{
    (void)unused;
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.5;
    d.newtonian = EMG_NEWTONIAN_N;
    d.newtonian_N = 2.0;
    d.newtonian_dir_world[1] = 0.5;
    d.I1 = 0.05;
    d.I3 = 0.01;
    d.tau3 = 0.2;
    d.perturb = axial_push;
    emg_model m = build(&d);
    emg_free_state f = start();
    emg_state s;
    emg_free_state_split(&m, &f, NULL, &s);
    for (int k = 0; k < 500; ++k) {
        assert_int_equal(emg_free_rk4_step(&m, &f, 2e-3, NULL), EMG_OK);
        assert_int_equal(emg_rk4_step(&m, &s, 2e-3, NULL), EMG_OK);
    }
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(f.w_body[i], s.w_body[i], 1e-13 * 20.0);
    for (int i = 0; i < 4; ++i) EMG_ASSERT_NEAR(f.q[i], s.q[i], 1e-13);
    EMG_ASSERT_NEAR(f.t, s.t, 1e-15);
}

static void test_observed_order_is_four(void **unused)
{
    (void)unused;
    emg_model m = full_model(1);
    const double T = 2.0, h0 = 0.02;
    emg_free_state ref = start();
    assert_int_equal(emg_free_rk4_integrate(&m, &ref, h0 / 128, 128L * 100, NULL), EMG_OK);
    double err[4];
    for (int level = 0; level < 4; ++level) {
        double h = h0 / (double)(1 << level);
        emg_free_state s = start();
        assert_int_equal(emg_free_rk4_integrate(&m, &s, h, (long)(T / h + 0.5), NULL), EMG_OK);
        EMG_ASSERT_NEAR(s.t, T, 1e-12);
        err[level] = distance(&s, &ref);
        print_message("free rk4 order: h = %.6g  max-norm error = %.6e\n", h, err[level]);
    }
    for (int level = 0; level < 3; ++level) {
        double order = log2(err[level] / err[level + 1]);
        print_message("free rk4 order: log2(e(%d)/e(%d)) = %.4f\n", level, level + 1, order);
        EMG_ASSERT_NEAR(order, 4.0, 0.3);
    }
}

/* Largest drift over [0, T] of the energy, C wz and the horizontal canonical
 * momentum, and the largest error of its vertical part against -m g t. */
static void drifts(const emg_model *m, double h, double T, double out[4])
{
    emg_free_state s = start();
    emg_free_invariants i0, i;
    emg_free_invariants_eval(m, &s, &i0);
    out[0] = out[1] = out[2] = out[3] = 0.0;
    long n = (long)(T / h + 0.5);
    for (long k = 1; k <= n; ++k) {
        assert_int_equal(emg_free_rk4_step(m, &s, h, NULL), EMG_OK);
        emg_free_invariants_eval(m, &s, &i);
        out[0] = fmax(out[0], fabs(i.energy - i0.energy));
        out[1] = fmax(out[1], fabs(i.axial_momentum - i0.axial_momentum));
        out[2] = fmax(out[2],
                      hypot(i.momentum_world[0] - i0.momentum_world[0], i.momentum_world[1] - i0.momentum_world[1]));
        out[3] = fmax(out[3], fabs(i.momentum_world[2] - (i0.momentum_world[2] - m->def.mass * m->def.gravity * s.t)));
    }
}

static void test_invariants(void **unused)
{
    (void)unused;
    emg_model m = full_model(0);
    emg_free_state s = start();
    emg_free_invariants i0;
    emg_free_invariants_eval(&m, &s, &i0);
    double d1[4], d2[4];
    drifts(&m, 0.01, 4.0, d1);
    drifts(&m, 0.005, 4.0, d2);
    print_message("E0 = %.17g J, C wz = %.17g, P0 = (%.17g, %.17g, %.17g)\n", i0.energy, i0.axial_momentum,
                  i0.momentum_world[0], i0.momentum_world[1], i0.momentum_world[2]);
    print_message("h = 0.01: energy %.3e, C wz %.3e, P_xy %.3e, P_z %.3e\n", d1[0], d1[1], d1[2], d1[3]);
    print_message("h/2:      energy %.3e, C wz %.3e, P_xy %.3e, P_z %.3e\n", d2[0], d2[1], d2[2], d2[3]);
    /* energy and the canonical momentum: RK4 truncation, falling as h^4 */
    EMG_ASSERT_IN(log2(d1[0] / d2[0]), 3.6, 5.5);
    EMG_ASSERT_IN(d1[0], 1e-14, 1e-7 * fabs(i0.energy));
    EMG_ASSERT_IN(log2(d1[2] / d2[2]), 3.6, 5.5);
    const double p0 = fabs(i0.momentum_world[0]) + fabs(i0.momentum_world[1]) + fabs(i0.momentum_world[2]);
    EMG_ASSERT_IN(d1[2], 1e-15, 1e-6 * p0);
    EMG_ASSERT_IN(d1[3], 0.0, 1e-6 * p0);
    EMG_ASSERT_IN(log2(d1[3] / d2[3]), 3.6, 5.5);
    /* C wz: no built-in torque about G has a body-z part */
    EMG_ASSERT_IN(d1[1], 0.0, 1e-13 * fabs(i0.axial_momentum));

    /* the charge at the centre of mass: x_Q = x_G is linear in the state, and RK4 keeps
     * m v + Q B x x_G + m g t Z exactly (to round-off) */
    emg_model_def d = m.def;
    d.charge_offset = d.com_offset;
    emg_model mc = build(&d);
    drifts(&mc, 0.01, 4.0, d1);
    print_message("charge at G: P_xy drift %.3e, P_z error %.3e\n", d1[2], d1[3]);
    EMG_ASSERT_IN(d1[2], 0.0, 1e-12);
    EMG_ASSERT_IN(d1[3], 0.0, 1e-11);
}

static void nan_after(const emg_model *m, const emg_state *s, double out[3], void *ctx)
{
    (void)m;
    (void)ctx;
    if (s->t > 0.055) out[0] += NAN;
}

static void test_refusals(void **unused)
{
    (void)unused;
    emg_model m = full_model(0);
    emg_free_state s = start(), before = s;
    emg_error err;
    assert_int_equal(emg_free_rk4_step(&m, &s, 0.0, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "h");
    assert_int_equal(emg_free_rk4_step(&m, &s, NAN, &err), EMG_ERR_INVALID);
    assert_int_equal(emg_free_rk4_step(&m, &s, INFINITY, &err), EMG_ERR_INVALID);
    assert_int_equal(emg_free_rk4_integrate(&m, &s, 0.01, -1, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "steps");
    assert_memory_equal(&s, &before, sizeof s);
    assert_int_equal(emg_free_rk4_step(&m, &s, 0.01, &err), EMG_OK);
    assert_int_equal(err.status, EMG_OK);
    assert_string_equal(err.field, "");

    emg_model_def d = m.def;
    d.perturb = nan_after;
    emg_model mp = build(&d);
    s = start();
    assert_int_equal(emg_free_rk4_integrate(&mp, &s, 0.01, 100, &err), EMG_ERR_NONFINITE);
    assert_string_equal(err.field, "state");
    assert_non_null(strstr(err.message, "t = 0.05"));
    EMG_ASSERT_NEAR(s.t, 0.05, 1e-15);
    for (int i = 0; i < 3; ++i) assert_true(isfinite(s.w_body[i]) && isfinite(s.x_cm_world[i]));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_loads_by_hand),
        cmocka_unit_test(test_state_conversions),
        cmocka_unit_test(test_free_fall_and_euler_motion),
        cmocka_unit_test(test_cyclotron_motion),
        cmocka_unit_test(test_fixed_point_model_when_o_is_g),
        cmocka_unit_test(test_observed_order_is_four),
        cmocka_unit_test(test_invariants),
        cmocka_unit_test(test_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
