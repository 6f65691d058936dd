/* The accurate mode's engine-neutral part (emgyro/accurate.h): the settings'
 * refusals, the substep rule against a hand-computed count, the advance equal
 * to RK4 at h/n, its error falling as the 4th power of the angle setting,
 * the orientation correction on the rotation group, and the pose functions
 * the adapters share: the contact load by hand, the step against the
 * advance with the arm through O, the correction of a known composition. */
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

/* A free gyro whose centre of mass is off the axis point: A = 1 about O, mass 0.75, com_offset 1 m, so
 * A_cm = A - m l^2 = 0.25 and A / A_cm = 4 (exactly); C = 0.4 (<= 2 A_cm), no weight, no other term: the
 * rate is |w| (C < A). Torque-free with A_cm = B_cm: wz stays put and w_perp = wx + i wy turns at
 * Omega = (C - A_cm) / A_cm wz in the body, a linear equation that RK4 advances by R(i Omega hs) per substep. */
static emg_model free_model_a_over_acm_4(void)
{
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 0.4;
    d.mass = 0.75;
    d.gravity = 0.0;
    d.com_offset = 1.0;
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    return m;
}

static emg_free_state free_start(void)
{
    emg_free_state s;
    memset(&s, 0, sizeof s);
    const double e[3] = {0.3, 0.9, -0.2};
    emg_quat_from_euler(e, s.q);
    s.w_body[0] = 0.6;
    s.w_body[1] = 0.8;
    s.w_body[2] = 20.0;
    return s;
}

/* RK4's amplification of z' = i W z over one step of hs: 1 + x + x^2/2 + x^3/6 + x^4/24 at x = i W hs. */
static void rk4_rotation_factor(double omega_hs, double *re, double *im)
{
    double x2 = omega_hs * omega_hs;
    *re = 1.0 - x2 / 2.0 + x2 * x2 / 24.0;
    *im = omega_hs - omega_hs * x2 / 6.0;
}

/* (re, im) *= (fr, fi), `count` times */
static void complex_mul_pow(double *re, double *im, double fr, double fi, long count)
{
    for (long k = 0; k < count; ++k) {
        double r = *re * fr - *im * fi, i = *re * fi + *im * fr;
        *re = r;
        *im = i;
    }
}

/* The free substep rule scales the rate by A / A_cm = 4: at |w| = sqrt(401) rad/s and h = 1/60 s,
 * 4 |w| h / 0.08 = 16.69, so 17 substeps (the unscaled rule would give ceil(4.17) = 5). Over 60 steps
 * w_perp is RK4's rotation with 17 substeps per step (1020 of them), and its error against the exact
 * rotation e^(i Omega T) is RK4's phase error Omega T (Omega hs)^4 / 120 per unit |w_perp| with hs from
 * the scaled count: at 0.16, 0.08, 0.04 rad per substep, 9, 17, 34 substeps. */
static void test_free_substeps_scaled_by_a_over_acm(void **unused)
{
    (void)unused;
    emg_model m = free_model_a_over_acm_4();
    double inertia_cm[3];
    emg_free_inertia_cm(&m, inertia_cm);
    EMG_ASSERT_NEAR(inertia_cm[0], 0.25, 0.0);
    const double h = 1.0 / 60.0, omega = (0.4 - 0.25) / 0.25 * 20.0; /* 12 rad/s */
    const double angles[3] = {0.16, 0.08, 0.04};
    const int counts_by_hand[3] = {9, 17, 34};
    for (int level = 0; level < 3; ++level) {
        emg_accurate_settings s = emg_accurate_settings_default();
        s.max_angle_per_substep = angles[level];
        emg_free_state st = free_start();
        int n = 0;
        for (int k = 0; k < 60; ++k) {
            assert_int_equal(emg_accurate_advance_free(&m, &s, &st, h, &n, NULL), EMG_OK);
            assert_int_equal(n, counts_by_hand[level]);
        }
        /* the body-frame rotation RK4 gives with that many substeps, by hand */
        double fr, fi, re = 0.6, im = 0.8;
        const double hs = h / counts_by_hand[level];
        rk4_rotation_factor(omega * hs, &fr, &fi);
        complex_mul_pow(&re, &im, fr, fi, 60L * counts_by_hand[level]);
        EMG_ASSERT_NEAR(st.w_body[0], re, 1e-12);
        EMG_ASSERT_NEAR(st.w_body[1], im, 1e-12);
        EMG_ASSERT_NEAR(st.w_body[2], 20.0, 1e-12);
        EMG_ASSERT_NEAR(st.t, 1.0, 1e-14);
        /* against the exact rotation: RK4's phase error, from the scaled per-substep angle */
        const double exact_re = 0.6 * cos(omega) - 0.8 * sin(omega), exact_im = 0.6 * sin(omega) + 0.8 * cos(omega);
        const double error = hypot(st.w_body[0] - exact_re, st.w_body[1] - exact_im);
        const double phi = omega * hs, predicted = omega * 1.0 * phi * phi * phi * phi / 120.0;
        print_message("free advance at %.2f rad per substep: %d substeps, w_perp error %.4e, RK4's phase error "
                      "%.4e\n",
                      angles[level], n, error, predicted);
        EMG_ASSERT_IN(error / predicted, 0.95, 1.05);
    }
}

/* A user perturbation that adds a constant world-frame torque, seen in the body: R^T torque_world. */
static void constant_world_torque(const emg_model *model, const emg_state *state, double out_body[3], void *ctx)
{
    (void)model;
    const double *torque_world = ctx;
    double tb[3];
    emg_quat_rotate_inv(state->q, torque_world, tb);
    for (int i = 0; i < 3; ++i) out_body[i] += tb[i];
}

/* emg_accurate_advance_loaded under a constant world torque is the core's RK4 (emg_rk4_step, independent
 * code) at h/n on the same model with that torque as a user perturbation, n = 4 substeps by hand
 * (test_rate_and_substeps_by_hand): over 30 steps to 1e-13. */
static void test_loaded_advance_is_rk4_with_the_load(void **unused)
{
    (void)unused;
    emg_model m = model_all_terms();
    emg_accurate_load load = {{1.0, 2.0, 3.0}, {0.3, -0.5, 0.2}};
    emg_model_def dp = m.def;
    dp.perturb = constant_world_torque;
    dp.perturb_ctx = load.torque_world;
    emg_model mp;
    emg_error err;
    if (emg_model_init(&mp, &dp, &err) != EMG_OK) fail_msg("%s", err.message);
    emg_accurate_settings s = emg_accurate_settings_default();
    const double h = 1.0 / 60.0;
    emg_state a, b, bare;
    const double e[3] = {0.1, 0.7, 0.2}, w[3] = {3.0, 4.0, 12.0}; /* the 4-substep state of the by-hand test */
    emg_state_from_euler(&a, 0.25, e, w, NULL);
    b = bare = a;
    for (int k = 0; k < 30; ++k) {
        int n = 0;
        assert_int_equal(emg_accurate_advance_loaded(&m, &s, &a, h, &load, &n, NULL), EMG_OK);
        assert_int_equal(n, emg_accurate_substeps(&s, &m, b.w_body, h));
        if (k == 0) assert_int_equal(n, 4);
        double t_end = b.t + h;
        for (int i = 0; i < n; ++i) assert_int_equal(emg_rk4_step(&mp, &b, h / n, NULL), EMG_OK);
        b.t = t_end;
        assert_int_equal(emg_accurate_advance(&m, &s, &bare, h, NULL, NULL), EMG_OK);
        for (int i = 0; i < 4; ++i) EMG_ASSERT_NEAR(a.q[i], b.q[i], 1e-13);
        for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(a.w_body[i], b.w_body[i], 1e-12);
        EMG_ASSERT_NEAR(a.t, b.t, 1e-15);
    }
    /* the load matters: without it the state is far away */
    assert_true(fabs(a.w_body[0] - bare.w_body[0]) + fabs(a.w_body[1] - bare.w_body[1]) > 1e-2);
}

/* emg_accurate_advance_free_loaded under a constant force and torque: the rotation is the core's free
 * RK4 (emg_free_rk4_step) at h/n with the torque as a user perturbation (a couple about the centre of
 * mass), n = 17 by hand (test_free_substeps_scaled_by_a_over_acm); the centre of mass, under the force
 * alone (no weight, no charge), moves exactly as x0 + v0 t + F t^2 / (2 m), which RK4 integrates exactly. */
static void test_free_loaded_advance_is_rk4_with_the_load(void **unused)
{
    (void)unused;
    emg_model m = free_model_a_over_acm_4();
    emg_accurate_load load = {{1.5, -3.0, 0.75}, {0.02, 0.05, -0.01}};
    emg_model_def dp = m.def;
    dp.perturb = constant_world_torque;
    dp.perturb_ctx = load.torque_world;
    emg_model mp;
    emg_error err;
    if (emg_model_init(&mp, &dp, &err) != EMG_OK) fail_msg("%s", err.message);
    emg_accurate_settings s = emg_accurate_settings_default();
    const double h = 1.0 / 60.0;
    emg_free_state a = free_start(), b = free_start();
    a.v_cm_world[0] = b.v_cm_world[0] = 0.5;
    a.x_cm_world[2] = b.x_cm_world[2] = 2.0;
    for (int k = 0; k < 30; ++k) {
        int n = 0;
        assert_int_equal(emg_accurate_advance_free_loaded(&m, &s, &a, h, &load, &n, NULL), EMG_OK);
        if (k == 0) assert_int_equal(n, 17);
        double t_end = b.t + h;
        for (int i = 0; i < n; ++i) assert_int_equal(emg_free_rk4_step(&mp, &b, h / n, NULL), EMG_OK);
        b.t = t_end;
        for (int i = 0; i < 4; ++i) EMG_ASSERT_NEAR(a.q[i], b.q[i], 1e-13);
        for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(a.w_body[i], b.w_body[i], 1e-12);
        EMG_ASSERT_NEAR(a.t, (k + 1) * h, 1e-14);
    }
    const double t = 30.0 * h, x0[3] = {0.0, 0.0, 2.0}, v0[3] = {0.5, 0.0, 0.0};
    for (int i = 0; i < 3; ++i) {
        double acc = load.force_world[i] / 0.75;
        EMG_ASSERT_NEAR(a.v_cm_world[i], v0[i] + acc * t, 1e-13);
        EMG_ASSERT_NEAR(a.x_cm_world[i], x0[i] + v0[i] * t + 0.5 * acc * t * t, 1e-13);
    }
}

/* The strike model of the contact tests: A = 0.2, C = 0.15, m = 0.5, z_G = 0.3 (A_cm = 0.155). */
static emg_model pose_model(void)
{
    emg_model_def d = emg_model_def_default();
    d.A = 0.2;
    d.C = 0.15;
    d.mass = 0.5;
    d.com_offset = 0.3;
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    return m;
}

static emg_accurate_pose pose_at(const double q[4], const double w[3], const double v[3])
{
    emg_accurate_pose p;
    memset(&p, 0, sizeof p);
    memcpy(p.q, q, sizeof p.q);
    memcpy(p.w, w, sizeof p.w);
    memcpy(p.v_cm, v, sizeof p.v_cm);
    return p;
}

/* An engine that rotates by the pose's matrix R (not by q), and sets R to 90 degrees about x. */
static int matrix_sets;
static void matrix_to_world(const emg_accurate_pose *p, const double v[3], double out[3])
{
    for (int i = 0; i < 3; ++i) out[i] = p->R[i][0] * v[0] + p->R[i][1] * v[1] + p->R[i][2] * v[2];
}
static void matrix_to_body(const emg_accurate_pose *p, const double v[3], double out[3])
{
    for (int i = 0; i < 3; ++i) out[i] = p->R[0][i] * v[0] + p->R[1][i] * v[1] + p->R[2][i] * v[2];
}
static void matrix_set(emg_accurate_pose *p, const double q[4])
{
    static const double x90[3][3] = {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}};
    memcpy(p->q, q, sizeof p->q);
    memcpy(p->R, x90, sizeof p->R);
    matrix_sets += 1;
}
static const emg_accurate_rotation matrix_rotation = {matrix_to_world, matrix_to_body, matrix_set};

/* The load by hand at h = 0.5 s, before = 180 degrees about x (R = diag(1, -1, -1)):
 * dw = (w_eng - w_free) / h = (2, 4, 4), R^T dw = (2, -4, -4), so T = R I R^T dw =
 * (2 I_xx, 4 I_xx, 4 C); F = m dv / h. Below the round-off rule: zero; by the matrix R of
 * 90 degrees about x: R^T dw = (2, 4, -4), T = (2 A, 4 C, 4 A). */
static void test_contact_load_by_hand(void **unused)
{
    (void)unused;
    const emg_model m = pose_model();
    const double q_x180[4] = {0, 1, 0, 0}, one[4] = {1, 0, 0, 0};
    const double we[3] = {1, 2, 3}, wf[3] = {0, 0, 1}, ve[3] = {0.1, 0, 0}, vf[3] = {0, 0, -0.2};
    const emg_accurate_pose before = pose_at(q_x180, wf, vf), eng = pose_at(q_x180, we, ve),
                            fr = pose_at(q_x180, wf, vf);
    emg_accurate_load load;
    assert_int_equal(emg_accurate_contact_load(&m, 1, NULL, &before, &eng, &fr, 0.5, &load), 1);
    const double fixed_t[3] = {0.4, 0.8, 0.6}, free_t[3] = {0.31, 0.62, 0.6}, free_f[3] = {0.1, 0, 0.2};
    for (int k = 0; k < 3; ++k) {
        EMG_ASSERT_NEAR(load.torque_world[k], fixed_t[k], 1e-15);
        EMG_ASSERT_NEAR(load.force_world[k], 0.0, 0.0);
    }
    assert_int_equal(emg_accurate_contact_load(&m, 0, NULL, &before, &eng, &fr, 0.5, &load), 1);
    for (int k = 0; k < 3; ++k) {
        EMG_ASSERT_NEAR(load.torque_world[k], free_t[k], 1e-15);
        EMG_ASSERT_NEAR(load.force_world[k], free_f[k], 1e-15);
    }
    /* within EMG_LOAD_ROUNDOFF of the free step's velocities: no contact */
    const double wr[3] = {0, 0, 1 + 5e-13}, vr[3] = {0, 0, -0.2 * (1 + 5e-13)};
    const emg_accurate_pose near = pose_at(q_x180, wr, vr);
    memset(&load, 0x7f, sizeof load);
    assert_int_equal(emg_accurate_contact_load(&m, 0, NULL, &before, &near, &fr, 0.5, &load), 0);
    for (int k = 0; k < 3; ++k) assert_true(load.torque_world[k] == 0.0 && load.force_world[k] == 0.0);
    /* the engine's own rotation arithmetic: by R, not q (identity here) */
    emg_accurate_pose b2 = pose_at(one, wf, vf);
    matrix_set(&b2, one);
    const double x90_t[3] = {0.4, 0.6, 0.8};
    assert_int_equal(emg_accurate_contact_load(&m, 1, &matrix_rotation, &b2, &eng, &fr, 0.5, &load), 1);
    for (int k = 0; k < 3; ++k) EMG_ASSERT_NEAR(load.torque_world[k], x90_t[k], 1e-15);
}

/* The fixed-point step is emg_accurate_advance from (q, R^T w), bit for bit, then
 * w = R w_body and the arm through O: x_cm = O + z_G (third column of R), v_cm = w x arm,
 * against emg_mat_from_quat. The free step is emg_accurate_advance_free, bit for bit. */
static void test_step_is_the_advance_with_the_arm(void **unused)
{
    (void)unused;
    const emg_model m = model_all_terms();
    const emg_accurate_settings s = emg_accurate_settings_default();
    const double h = 1.0 / 60.0, O[3] = {1.0, -2.0, 0.5}, zero[3] = {0, 0, 0};
    emg_state ref = start();
    double w_world[3];
    emg_quat_rotate(ref.q, ref.w_body, w_world);
    const emg_accurate_pose before = pose_at(ref.q, w_world, zero);
    emg_quat_rotate_inv(ref.q, w_world, ref.w_body);
    emg_accurate_pose core;
    int n = 0, n_ref = 0;
    assert_int_equal(emg_accurate_step(&m, &s, NULL, O, &before, ref.t, h, NULL, &core, &n, NULL), EMG_OK);
    assert_int_equal(emg_accurate_advance(&m, &s, &ref, h, &n_ref, NULL), EMG_OK);
    assert_int_equal(n, n_ref);
    assert_memory_equal(core.q, ref.q, sizeof core.q);
    double R[9], w_ref[3], arm[3];
    emg_mat_from_quat(ref.q, R);
    for (int i = 0; i < 3; ++i) {
        w_ref[i] = R[3 * i] * ref.w_body[0] + R[3 * i + 1] * ref.w_body[1] + R[3 * i + 2] * ref.w_body[2];
        EMG_ASSERT_NEAR(core.w[i], w_ref[i], 1e-13);
        arm[i] = core.x_cm[i] - O[i];
        EMG_ASSERT_NEAR(arm[i], 0.4 * R[3 * i + 2], 1e-15);
    }
    EMG_ASSERT_NEAR(emg_vec3_dot(arm, core.v_cm), 0.0, 1e-13);
    const double v_ref[3] = {w_ref[1] * arm[2] - w_ref[2] * arm[1], w_ref[2] * arm[0] - w_ref[0] * arm[2],
                             w_ref[0] * arm[1] - w_ref[1] * arm[0]};
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(core.v_cm[i], v_ref[i], 1e-12);
    /* the free body from x_cm, v_cm */
    const emg_model fm = pose_model();
    const double q0[4] = {1, 0, 0, 0}, w0[3] = {0.3, -0.2, 20.0}, v0[3] = {0.5, 0.1, 2.0};
    emg_accurate_pose fb = pose_at(q0, w0, v0);
    fb.x_cm[2] = 1.0;
    emg_free_state fs = {0};
    memcpy(fs.q, q0, sizeof fs.q);
    memcpy(fs.w_body, w0, sizeof fs.w_body);
    memcpy(fs.v_cm_world, v0, sizeof fs.v_cm_world);
    fs.x_cm_world[2] = 1.0;
    assert_int_equal(emg_accurate_step(&fm, &s, NULL, NULL, &fb, 0.0, h, NULL, &core, NULL, NULL), EMG_OK);
    assert_int_equal(emg_accurate_advance_free(&fm, &s, &fs, h, NULL, NULL), EMG_OK);
    assert_memory_equal(core.q, fs.q, sizeof core.q);
    assert_memory_equal(core.x_cm, fs.x_cm_world, sizeof core.x_cm);
    assert_memory_equal(core.v_cm, fs.v_cm_world, sizeof core.v_cm);
    /* a failure leaves *core as it was */
    emg_accurate_pose kept = core;
    emg_error err;
    assert_int_equal(emg_accurate_step(&fm, &s, NULL, NULL, &fb, 0.0, -1.0, NULL, &core, NULL, &err), EMG_ERR_INVALID);
    assert_memory_equal(&kept, &core, sizeof core);
}

/* The correction: w, x_cm, v_cm = core + (engine - free) by hand; the rotation the body-frame
 * difference of the engine's step (Rz(0.2) after Rx(0.3)) on top of the core's Ry(0.5); no engine
 * step: the core's pose; a NaN: 0; the engine's rotation `set` gives R. */
static void test_correct_a_known_composition(void **unused)
{
    (void)unused;
    double rx[4], rz[4], ry[4], q_eng[4], q_want[4];
    const double ax[3] = {1, 0, 0}, ay[3] = {0, 1, 0}, az[3] = {0, 0, 1};
    quat_axis_angle(ax, 0.3, rx);
    quat_axis_angle(az, 0.2, rz);
    quat_axis_angle(ay, 0.5, ry);
    emg_quat_mul(rx, rz, q_eng);
    emg_quat_mul(ry, rz, q_want);
    const double we[3] = {1, 2, 3}, wf[3] = {0.5, 0.5, 0.5}, wc[3] = {10, 20, 30};
    const double ve[3] = {-1, 0, 4}, vf[3] = {0, 0, 1}, vc[3] = {0.25, 0.5, 0.75};
    emg_accurate_pose eng = pose_at(q_eng, we, ve), fr = pose_at(rx, wf, vf), core = pose_at(ry, wc, vc), out;
    eng.x_cm[0] = 3.0;
    fr.x_cm[0] = 1.0;
    core.x_cm[0] = 0.5;
    assert_int_equal(emg_accurate_correct(NULL, &eng, &fr, &core, &out), 1);
    const double w_want[3] = {10.5, 21.5, 32.5}, v_want[3] = {-0.75, 0.5, 3.75};
    for (int k = 0; k < 4; ++k) EMG_ASSERT_NEAR(out.q[k], q_want[k], 1e-15);
    for (int k = 0; k < 3; ++k) {
        EMG_ASSERT_NEAR(out.w[k], w_want[k], 0.0);
        EMG_ASSERT_NEAR(out.v_cm[k], v_want[k], 0.0);
    }
    EMG_ASSERT_NEAR(out.x_cm[0], 2.5, 0.0);
    assert_int_equal(emg_accurate_correct(NULL, NULL, NULL, &core, &out), 1);
    assert_memory_equal(out.q, core.q, sizeof out.q);
    assert_memory_equal(out.w, core.w, sizeof out.w);
    assert_memory_equal(out.v_cm, core.v_cm, sizeof out.v_cm);
    matrix_sets = 0;
    assert_int_equal(emg_accurate_correct(&matrix_rotation, &eng, &fr, &core, &out), 1);
    assert_int_equal(matrix_sets, 1);
    EMG_ASSERT_NEAR(out.R[1][2], -1.0, 0.0);
    out.R[2][2] = NAN; /* R is read with an engine's rotation only */
    core = out;
    assert_int_equal(emg_accurate_correct(NULL, NULL, NULL, &core, &out), 1);
    assert_int_equal(emg_accurate_correct(&matrix_rotation, NULL, NULL, &core, &out), 0);
    core.R[2][2] = 1.0;
    core.w[1] = NAN;
    assert_int_equal(emg_accurate_correct(NULL, NULL, NULL, &core, &out), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_settings_refusals),
        cmocka_unit_test(test_rate_and_substeps_by_hand),
        cmocka_unit_test(test_advance_is_rk4_at_h_over_n),
        cmocka_unit_test(test_error_falls_as_angle_to_the_fourth),
        cmocka_unit_test(test_quat_correction_on_the_group),
        cmocka_unit_test(test_free_substeps_scaled_by_a_over_acm),
        cmocka_unit_test(test_loaded_advance_is_rk4_with_the_load),
        cmocka_unit_test(test_free_loaded_advance_is_rk4_with_the_load),
        cmocka_unit_test(test_contact_load_by_hand),
        cmocka_unit_test(test_step_is_the_advance_with_the_arm),
        cmocka_unit_test(test_correct_a_known_composition),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
