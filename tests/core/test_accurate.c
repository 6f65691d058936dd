/* The accurate mode's engine-neutral part (emgyro/accurate.h): the settings'
 * refusals, the substep rule against a hand-computed count, the advance equal
 * to RK4 at h/n, its error falling as the 4th power of the angle setting,
 * and the orientation correction on the rotation group. */
#include <string.h>
#include "emg_test.h"
#include "emgyro/emgyro.h"

/* A = 1, C = 1.3, k = m g z_G = 3.924, Q B l^2 = 0.05, N = 2: every term of the rate. */
static emg_model model_all_terms(void)
{
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.3;
    d.mass = 1.0;
    d.gravity = 9.81;
    d.com_offset = 0.4;
    d.charge = 5.0;
    d.charge_offset = 0.1;
    d.field_world[2] = 1.0;
    d.newtonian = EMG_NEWTONIAN_N;
    d.newtonian_N = 2.0;
    d.I1 = 0.01;
    d.I3 = 0.02;
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    return m;
}

static void test_settings_refusals(void **unused)
{
    (void)unused;
    emg_accurate_settings s = emg_accurate_settings_default();
    emg_error err;
    assert_int_equal(emg_accurate_settings_validate(&s, &err), EMG_OK);
    EMG_ASSERT_NEAR(s.max_angle_per_substep, 0.08, 0.0);
    assert_int_equal(s.min_substeps, 1);
    assert_int_equal(s.max_substeps, 4096);
    assert_int_equal(emg_accurate_settings_validate(NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "settings");
    s.max_angle_per_substep = 0.0;
    assert_int_equal(emg_accurate_settings_validate(&s, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "max_angle_per_substep");
    s.max_angle_per_substep = NAN;
    assert_int_equal(emg_accurate_settings_validate(&s, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "max_angle_per_substep");
    s = emg_accurate_settings_default();
    s.min_substeps = 0;
    assert_int_equal(emg_accurate_settings_validate(&s, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "min_substeps");
    s = emg_accurate_settings_default();
    s.min_substeps = 10;
    s.max_substeps = 9;
    assert_int_equal(emg_accurate_settings_validate(&s, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "max_substeps");
    assert_non_null(strstr(err.message, "max_substeps = 9"));
    s.max_substeps = 1000001;
    assert_int_equal(emg_accurate_settings_validate(&s, &err), EMG_ERR_INVALID);
}

static void test_rate_and_substeps_by_hand(void **unused)
{
    (void)unused;
    emg_model m = model_all_terms();
    const double w[3] = {3.0, 4.0, 12.0}; /* |w| = 13 */
    /* 1.3 * 13 + sqrt((3.924 + 2 * 0.3) / 1) + 5 * 1 * 0.01 / 1 + 0.01 + 0.02 / 1.3 */
    double rate = 16.9 + sqrt(4.524) + 0.05 + 0.01 + 0.02 / 1.3;
    EMG_ASSERT_NEAR(emg_accurate_rate(&m, w), rate, 1e-13);
    emg_accurate_settings s = emg_accurate_settings_default();
    const double h = 1.0 / 60.0;
    /* h rate / 0.08 = 3.98...: 4 substeps */
    assert_int_equal(emg_accurate_substeps(&s, &m, w, h), (int)ceil(h * rate / 0.08));
    assert_int_equal(emg_accurate_substeps(&s, &m, w, h), 4);
    s.max_angle_per_substep = 0.01;
    assert_int_equal(emg_accurate_substeps(&s, &m, w, h), 32);
    s.max_substeps = 20;
    assert_int_equal(emg_accurate_substeps(&s, &m, w, h), 20);
    s = emg_accurate_settings_default();
    s.min_substeps = 7;
    assert_int_equal(emg_accurate_substeps(&s, &m, w, h), 7);
    const double w_nan[3] = {NAN, 0.0, 0.0};
    assert_int_equal(emg_accurate_substeps(&s, &m, w_nan, h), s.max_substeps);
}

static emg_state start(void)
{
    emg_state st;
    const double e[3] = {0.1, 0.7, 0.2}, w[3] = {0.3, -0.4, 30.0};
    emg_state_from_euler(&st, 0.25, e, w, NULL);
    return st;
}

static void test_advance_is_rk4_at_h_over_n(void **unused)
{
    (void)unused;
    emg_model m = model_all_terms();
    emg_accurate_settings s = emg_accurate_settings_default();
    const double h = 1.0 / 60.0;
    emg_state a = start(), b = start();
    int n = 0;
    assert_int_equal(emg_accurate_advance(&m, &s, &a, h, &n, NULL), EMG_OK);
    assert_true(n >= 2);
    for (int i = 0; i < n; ++i) assert_int_equal(emg_rk4_step(&m, &b, h / n, NULL), EMG_OK);
    for (int i = 0; i < 4; ++i) EMG_ASSERT_NEAR(a.q[i], b.q[i], 1e-15);
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(a.w_body[i], b.w_body[i], 1e-13);
    EMG_ASSERT_NEAR(a.t, 0.25 + h, 0.0);
    emg_error err;
    assert_int_equal(emg_accurate_advance(&m, &s, &a, -1.0, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "h");
}

/* The error of 60 steps of 1/60 s falls as n^-4 with the substep count n (RK4 at h/n). */
static void test_error_falls_as_angle_to_the_fourth(void **unused)
{
    (void)unused;
    emg_model m = model_all_terms();
    emg_state ref = start();
    assert_int_equal(emg_rk4_integrate(&m, &ref, 1.0 / 60.0 / 512.0, 512L * 60, NULL), EMG_OK);
    double e[3], n[3];
    for (int level = 0; level < 3; ++level) {
        emg_accurate_settings s = emg_accurate_settings_default();
        s.max_angle_per_substep = 0.2 / (double)(1 << level);
        emg_state st = start();
        n[level] = emg_accurate_substeps(&s, &m, st.w_body, 1.0 / 60.0);
        for (int k = 0; k < 60; ++k)
            assert_int_equal(emg_accurate_advance(&m, &s, &st, 1.0 / 60.0, NULL, NULL), EMG_OK);
        double d = 0.0;
        for (int i = 0; i < 3; ++i) d = fmax(d, fabs(st.w_body[i] - ref.w_body[i]));
        e[level] = d;
    }
    /* the substep count is a ceiling: the order is measured against the counts' ratio */
    for (int level = 0; level < 2; ++level) {
        double order = log(e[level] / e[level + 1]) / log(n[level + 1] / n[level]);
        print_message("accurate advance: %g -> %g substeps, error %.3e -> %.3e, order %.2f\n", n[level], n[level + 1],
                      e[level], e[level + 1], order);
        assert_true(order > 3.5 && order < 4.6);
    }
}

static void quat_axis_angle(const double axis[3], double angle, double q[4])
{
    double n = emg_vec3_norm(axis);
    q[0] = cos(0.5 * angle);
    for (int i = 0; i < 3; ++i) q[i + 1] = sin(0.5 * angle) * axis[i] / n;
}

static void test_quat_correction_on_the_group(void **unused)
{
    (void)unused;
    double q_free[4], q_core[4], e[4], q_engine[4], out[4];
    const double a1[3] = {1.0, 2.0, 3.0}, a2[3] = {-0.5, 0.2, 1.0}, a3[3] = {0.0, 1.0, -1.0};
    quat_axis_angle(a1, 0.9, q_free);
    quat_axis_angle(a2, 0.95, q_core);
    /* the engine did what the free step did: the core's orientation */
    emg_accurate_correct_quat(q_free, q_free, q_core, out);
    for (int i = 0; i < 4; ++i) EMG_ASSERT_NEAR(out[i], q_core[i], 2e-16);
    /* the engine turned the body by e more (body frame): the core's orientation turned by e */
    quat_axis_angle(a3, 0.3, e);
    emg_quat_mul(q_free, e, q_engine);
    emg_accurate_correct_quat(q_engine, q_free, q_core, out);
    double want[4];
    emg_quat_mul(q_core, e, want);
    for (int i = 0; i < 4; ++i) EMG_ASSERT_NEAR(out[i], want[i], 1e-15);
    /* the same as the world-frame form (q_core q_free^-1) q_engine */
    const double free_conj[4] = {q_free[0], -q_free[1], -q_free[2], -q_free[3]};
    double delta[4], want2[4];
    emg_quat_mul(q_core, free_conj, delta);
    emg_quat_mul(delta, q_engine, want2);
    for (int i = 0; i < 4; ++i) EMG_ASSERT_NEAR(out[i], want2[i], 1e-15);
    double v[3];
    const double eng[3] = {1.0, 2.0, 3.0}, fr[3] = {1.5, 2.0, -1.0}, co[3] = {0.25, 7.0, 2.0};
    emg_accurate_correct_vec3(eng, fr, co, v);
    EMG_ASSERT_NEAR(v[0], -0.25, 0.0);
    EMG_ASSERT_NEAR(v[1], 7.0, 0.0);
    EMG_ASSERT_NEAR(v[2], 6.0, 0.0);
    emg_accurate_correct_vec3(fr, fr, co, v);
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(v[i], co[i], 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_settings_refusals),
        cmocka_unit_test(test_rate_and_substeps_by_hand),
        cmocka_unit_test(test_advance_is_rk4_at_h_over_n),
        cmocka_unit_test(test_error_falls_as_angle_to_the_fourth),
        cmocka_unit_test(test_quat_correction_on_the_group),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
