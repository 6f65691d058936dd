/* RK4: observed fourth order on the full model, invariants conserved to a
 * bound that falls as h^4, stage times right, non-finite states refused. */
#include <string.h>
#include "emg_test.h"
#include "emgyro/emgyro.h"

/* Heavy top A = 1, C = 1.5, k = m g z_G ~ 1, with a Lorentz term Q B l^2 = 1
 * and a Newtonian term N = 1.5, all vertical; theta0 = 0.7, wz0 = 20. */
static emg_model charged_top(double I1, double tilt)
{
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.5;
    d.mass = 1.0;
    d.gravity = 9.81;
    d.com_offset = 1.0 / 9.81;
    d.charge = 2.0;
    d.charge_offset = 0.5;
    d.field_world[0] = tilt;
    d.field_world[2] = 2.0;
    d.newtonian = EMG_NEWTONIAN_N;
    d.newtonian_N = 1.5;
    d.I1 = I1;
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

static double state_distance(const emg_state *a, const emg_state *b)
{
    double d = 0.0;
    for (int i = 0; i < 3; ++i) d = fmax(d, fabs(a->w_body[i] - b->w_body[i]));
    double sign = (a->q[0] * b->q[0] + a->q[1] * b->q[1] + a->q[2] * b->q[2] + a->q[3] * b->q[3]) < 0 ? -1 : 1;
    for (int i = 0; i < 4; ++i) d = fmax(d, fabs(a->q[i] - sign * b->q[i]));
    return d;
}

static void test_observed_order_is_four(void **unused)
{
    (void)unused;
    /* full model: gravity, Newtonian, Lorentz in a tilted field, transverse damping */
    emg_model m = charged_top(0.05, 0.8);
    const double T = 2.0, h0 = 0.02;
    emg_state ref = start();
    assert_int_equal(emg_rk4_integrate(&m, &ref, h0 / 128, 128L * 100, NULL), EMG_OK);
    double err[4];
    for (int level = 0; level < 4; ++level) {
        double h = h0 / (double)(1 << level);
        long n = (long)(T / h + 0.5);
        emg_state s = start();
        assert_int_equal(emg_rk4_integrate(&m, &s, h, n, NULL), EMG_OK);
        EMG_ASSERT_NEAR(s.t, T, 1e-12);
        err[level] = state_distance(&s, &ref);
        print_message("rk4 order: h = %.6g  max-norm error = %.6e\n", h, err[level]);
    }
    for (int level = 0; level < 3; ++level) {
        double order = log2(err[level] / err[level + 1]);
        print_message("rk4 order: log2(e(%d)/e(%d)) = %.4f\n", level, level + 1, order);
        EMG_ASSERT_NEAR(order, 4.0, 0.3);
    }
}

static void max_invariant_drift(const emg_model *m, double h, double T, double drift[3])
{
    emg_state s = start();
    emg_invariants i0, i;
    emg_invariants_eval(m, &s, &i0);
    drift[0] = drift[1] = drift[2] = 0.0;
    long n = (long)(T / h + 0.5);
    for (long k = 0; k < n; ++k) {
        assert_int_equal(emg_rk4_step(m, &s, h, NULL), EMG_OK);
        emg_invariants_eval(m, &s, &i);
        drift[0] = fmax(drift[0], fabs(i.energy - i0.energy));
        drift[1] = fmax(drift[1], fabs(i.axial_momentum - i0.axial_momentum));
        drift[2] = fmax(drift[2], fabs(i.p_psi - i0.p_psi));
    }
}

static void test_invariants_drift_as_h4(void **unused)
{
    (void)unused;
    emg_model m = charged_top(0.0, 0.0);
    double d1[3], d2[3];
    const double h = 0.01, T = 5.0;
    max_invariant_drift(&m, h, T, d1);
    max_invariant_drift(&m, h / 2, T, d2);
    emg_state s = start();
    emg_invariants i0;
    emg_invariants_eval(&m, &s, &i0);
    print_message("invariants: E0 = %.17g, C wz = %.17g, p_psi = %.17g\n", i0.energy, i0.axial_momentum, i0.p_psi);
    print_message("drift at h = %g: energy %.3e, axial %.3e, p_psi %.3e\n", h, d1[0], d1[1], d1[2]);
    print_message("drift at h/2:     energy %.3e, axial %.3e, p_psi %.3e\n", d2[0], d2[1], d2[2]);
    print_message("log2 ratios: energy %.3f, p_psi %.3f (h^4: 4)\n", log2(d1[0] / d2[0]), log2(d1[2] / d2[2]));
    /* energy and p_psi: RK4's truncation error, falling at least as h^4. Measured here: log2 of
     * the ratio 5.0 for the energy (its h^4 term averages out over the nutation), 4.4 for p_psi.
     * A second-order integrator would give 2 and fail. */
    EMG_ASSERT_IN(log2(d1[0] / d2[0]), 3.7, 5.5);
    EMG_ASSERT_IN(log2(d1[2] / d2[2]), 3.7, 5.5);
    EMG_ASSERT_IN(d1[0] / fabs(i0.energy), 1e-13, 1e-6);
    /* C wz: every torque term has no z part and (w x I w)_z = 0, so RK4 keeps it to round-off */
    EMG_ASSERT_IN(d1[1], 0.0, 1e-12 * fabs(i0.axial_momentum));
    EMG_ASSERT_IN(d2[1], 0.0, 1e-12 * fabs(i0.axial_momentum));
}

static void test_magnetic_term_leaves_energy_unchanged(void **unused)
{
    (void)unused;
    /* With only the Lorentz torque (no weight, no Newtonian) the energy is kinetic and constant,
     * in a tilted field too; RK4's drift must be at its truncation level, falling as h^4. */
    emg_model_def d = emg_model_def_default();
    d.gravity = 0.0;
    d.charge = 5.0;
    d.charge_offset = 0.5;
    d.field_world[0] = 1.0;
    d.field_world[2] = 3.0;
    emg_model m;
    assert_int_equal(emg_model_init(&m, &d, NULL), EMG_OK);
    double d1[3], d2[3];
    max_invariant_drift(&m, 0.01, 5.0, d1);
    max_invariant_drift(&m, 0.005, 5.0, d2);
    print_message("Lorentz only: energy drift %.3e -> %.3e (log2 ratio %.2f)\n", d1[0], d2[0], log2(d1[0] / d2[0]));
    EMG_ASSERT_IN(d1[0], 0.0, 1e-9 * 300.0); /* E = C wz^2 / 2 ~ 300 J at wz = 20 */
    EMG_ASSERT_IN(log2(d1[0] / d2[0]), 3.7, 5.5);
}

static void axial_cosine(const emg_model *m, const emg_state *s, double out[3], void *ctx)
{
    (void)m;
    (void)ctx;
    out[2] += cos(3.0 * s->t);
}

static void test_stage_times(void **unused)
{
    (void)unused;
    /* C wz' = cos(3 t) exactly (weight and all else off): wz(T) = wz0 + sin(3T)/(3C).
     * Wrong stage times would leave an O(h) error instead of RK4's O(h^4). */
    emg_model_def d = emg_model_def_default();
    d.gravity = 0.0;
    d.perturb = axial_cosine;
    emg_model m;
    assert_int_equal(emg_model_init(&m, &d, NULL), EMG_OK);
    emg_state s;
    const double e[3] = {0.0, 0.5, 0.0}, w[3] = {0.0, 0.0, 2.0};
    emg_state_from_euler(&s, 0.0, e, w, NULL);
    assert_int_equal(emg_rk4_integrate(&m, &s, 0.01, 300, NULL), EMG_OK);
    EMG_ASSERT_NEAR(s.w_body[2], 2.0 + sin(9.0) / (3.0 * 1.5), 1e-9);
}

static void nan_torque(const emg_model *m, const emg_state *s, double out[3], void *ctx)
{
    (void)m;
    (void)ctx;
    if (s->t > 0.055) out[0] += NAN;
}

static void test_refuses_bad_step_and_nonfinite(void **unused)
{
    (void)unused;
    emg_model m = charged_top(0.0, 0.0);
    emg_state s = start(), before = s;
    emg_error err;
    assert_int_equal(emg_rk4_step(&m, &s, 0.0, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "h");
    assert_int_equal(emg_rk4_step(&m, &s, -1e-3, &err), EMG_ERR_INVALID);
    assert_int_equal(emg_rk4_step(&m, &s, NAN, &err), EMG_ERR_INVALID);
    assert_memory_equal(&s, &before, sizeof s);

    emg_model_def d = m.def;
    d.perturb = nan_torque;
    assert_int_equal(emg_model_init(&m, &d, NULL), EMG_OK);
    emg_status st = emg_rk4_integrate(&m, &s, 0.01, 100, &err);
    assert_int_equal(st, EMG_ERR_NONFINITE);
    assert_non_null(strstr(err.message, "non-finite"));
    /* the state is the last good one, at t = 0.05 (the step from 0.05 fails) */
    EMG_ASSERT_NEAR(s.t, 0.05, 1e-12);
    for (int i = 0; i < 3; ++i) assert_true(isfinite(s.w_body[i]));
}

static void test_quaternion_stays_unit(void **unused)
{
    (void)unused;
    emg_model m = charged_top(0.0, 0.3);
    emg_state s = start();
    assert_int_equal(emg_rk4_integrate(&m, &s, 0.02, 2000, NULL), EMG_OK);
    double n = sqrt(s.q[0] * s.q[0] + s.q[1] * s.q[1] + s.q[2] * s.q[2] + s.q[3] * s.q[3]);
    EMG_ASSERT_NEAR(n, 1.0, 4e-16);
}

/* The end-of-step projection: a quaternion off the unit sphere by 1e-10
 * (the Newton band) or by 1e-3 (the division by the norm) comes back to it
 * to round-off in one step. */
static void test_one_step_renormalizes(void **unused)
{
    (void)unused;
    emg_model m = charged_top(0.0, 0.3);
    const double off[2] = {1e-10, 1e-3};
    for (int k = 0; k < 2; ++k) {
        emg_state s = start();
        for (int i = 0; i < 4; ++i) s.q[i] *= sqrt(1.0 + off[k]);
        assert_int_equal(emg_rk4_step(&m, &s, 1e-3, NULL), EMG_OK);
        double n = sqrt(s.q[0] * s.q[0] + s.q[1] * s.q[1] + s.q[2] * s.q[2] + s.q[3] * s.q[3]);
        EMG_ASSERT_NEAR(n, 1.0, 3e-16);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_observed_order_is_four),
        cmocka_unit_test(test_invariants_drift_as_h4),
        cmocka_unit_test(test_magnetic_term_leaves_energy_unchanged),
        cmocka_unit_test(test_stage_times),
        cmocka_unit_test(test_refuses_bad_step_and_nonfinite),
        cmocka_unit_test(test_quaternion_stays_unit),
        cmocka_unit_test(test_one_step_renormalizes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
