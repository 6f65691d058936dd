/* Each torque term against a value computed by hand, the vector forms against
 * the paper's forms (2.1), (2.2), and the Lorentz torque doing no work.
 *
 * Hand values use psi = pi/4, theta = pi/3, phi = pi/6, where
 * gamma = (sin th sin ph, sin th cos ph, cos th) = (sqrt3/4, 3/4, 1/2). */
#include <string.h>
#include "emg_test.h"
#include "emgyro/emgyro.h"

static const double k_pi = 3.14159265358979323846;
static const double k_s2 = 1.41421356237309504880; /* sqrt 2 */
static const double k_s3 = 1.73205080756887729353; /* sqrt 3 */
static const double k_s6 = 2.44948974278317809820; /* sqrt 6 */

/* A = 2, C = 3, m = 2, z_G = 0.25, g = 9.81 (k = 4.905); Q = 4, l = 0.5 (Q l^2 = 1). */
static emg_model_def hand_def(void)
{
    emg_model_def d = emg_model_def_default();
    d.A = 2.0;
    d.C = 3.0;
    d.mass = 2.0;
    d.com_offset = 0.25;
    d.gravity = 9.81;
    d.charge = 4.0;
    d.charge_offset = 0.5;
    return d;
}

static emg_state hand_state(void)
{
    emg_state s;
    const double e[3] = {k_pi / 4, k_pi / 3, k_pi / 6}, w[3] = {1.5, -2.0, 10.0};
    assert_int_equal(emg_state_from_euler(&s, 0.25, e, w, NULL), EMG_OK);
    return s;
}

static emg_model make(const emg_model_def *d)
{
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, d, &err) != EMG_OK) fail_msg("model: %s", err.message);
    return m;
}

static void test_gravity_by_hand(void **unused)
{
    (void)unused;
    emg_model_def d = hand_def();
    emg_model m = make(&d);
    emg_state s = hand_state();
    double t[3];
    emg_torque_gravity(&m, &s, t);
    /* k (g2, -g1, 0) = 4.905 (3/4, -sqrt3/4, 0) */
    EMG_ASSERT_NEAR(t[0], 4.905 * 0.75, 1e-14);
    EMG_ASSERT_NEAR(t[1], -4.905 * k_s3 / 4, 1e-14);
    EMG_ASSERT_NEAR(t[2], 0.0, 1e-15);
}

static void test_newtonian_by_hand(void **unused)
{
    (void)unused;
    emg_model_def d = hand_def();
    d.newtonian = EMG_NEWTONIAN_N;
    d.newtonian_N = 0.8;
    emg_model m = make(&d); /* centre straight below: c = -gamma */
    emg_state s = hand_state();
    double t[3];
    emg_torque_newtonian(&m, &s, t);
    /* N (C-A) g3 (g2, -g1, 0) = 0.8 * 1 * 1/2 * (3/4, -sqrt3/4, 0) = (0.3, -0.1 sqrt3, 0) */
    EMG_ASSERT_NEAR(t[0], 0.3, 1e-15);
    EMG_ASSERT_NEAR(t[1], -0.1 * k_s3, 1e-15);
    EMG_ASSERT_NEAR(t[2], 0.0, 1e-15);

    /* centre along world X: c = first row of R = (cps cph - sps cth sph, -cps sph - sps cth cph, sps sth)
     * = (sqrt2/2 (sqrt3/2 - 1/4), -sqrt2/2 (1/2 + sqrt3/4), sqrt6/4); c x Ic = (C-A) c3 (c2, -c1, 0) */
    d.newtonian_dir_world[0] = 2.0;
    d.newtonian_dir_world[2] = 0.0;
    m = make(&d);
    emg_torque_newtonian(&m, &s, t);
    double c1 = k_s2 / 2 * (k_s3 / 2 - 0.25), c2 = -k_s2 / 2 * (0.5 + k_s3 / 4), c3 = k_s6 / 4;
    EMG_ASSERT_NEAR(t[0], 0.8 * 1.0 * c3 * c2, 1e-15);
    EMG_ASSERT_NEAR(t[1], -0.8 * 1.0 * c3 * c1, 1e-15);
    EMG_ASSERT_NEAR(t[2], 0.0, 1e-15);

    /* lambda and distance: N = 3 lambda / R^3 = 3 * 2 / 8 = 0.75 */
    d.newtonian = EMG_NEWTONIAN_LAMBDA;
    d.newtonian_lambda = 2.0;
    d.newtonian_distance = 2.0;
    m = make(&d);
    emg_torque_newtonian(&m, &s, t);
    EMG_ASSERT_NEAR(t[0], 0.75 * c3 * c2, 1e-15);
}

static void test_lorentz_by_hand(void **unused)
{
    (void)unused;
    emg_model_def d = hand_def();
    d.field_world[2] = 0.5;
    emg_model m = make(&d);
    emg_state s = hand_state();
    double t[3];
    emg_torque_lorentz(&m, &s, t);
    /* Q B l^2 g3 (wy, -wx, 0) = 4 * 0.5 * 0.25 * 0.5 * (-2, -1.5, 0) = (-0.5, -0.375, 0) */
    EMG_ASSERT_NEAR(t[0], -0.5, 1e-15);
    EMG_ASSERT_NEAR(t[1], -0.375, 1e-15);
    EMG_ASSERT_NEAR(t[2], 0.0, 1e-15);

    /* Tilted field B = (0.3, 0, 0.4): r x Q((w x r) x B) = Q l^2 B_z,body (wy, -wx, 0), with
     * B_z,body = R[0][2] 0.3 + R[2][2] 0.4 = sps sth 0.3 + cth 0.4 = 0.3 sqrt6/4 + 0.2 */
    d.field_world[0] = 0.3;
    d.field_world[2] = 0.4;
    m = make(&d);
    emg_torque_lorentz(&m, &s, t);
    double bz = 0.3 * k_s6 / 4 + 0.2;
    EMG_ASSERT_NEAR(t[0], bz * -2.0, 1e-15);
    EMG_ASSERT_NEAR(t[1], -bz * 1.5, 1e-15);
    EMG_ASSERT_NEAR(t[2], 0.0, 1e-15);

    /* The force on the charge moving at v = (1, 0, 0) in B = (0.3, 0, 0.4): Q v x B = 4 (0, -0.4, 0) */
    const double v[3] = {1.0, 0.0, 0.0};
    double f[3];
    emg_lorentz_force_world(&m, v, f);
    EMG_ASSERT_NEAR(f[0], 0.0, 0.0);
    EMG_ASSERT_NEAR(f[1], -1.6, 1e-15);
    EMG_ASSERT_NEAR(f[2], 0.0, 0.0);
}

static void add_ctx_torque(const emg_model *m, const emg_state *s, double out[3], void *ctx)
{
    (void)m;
    const double *scale = ctx;
    out[0] += scale[0] * s->t;
    out[1] += scale[1];
    out[2] += scale[2];
}

static void test_dissipative_perturb_and_total(void **unused)
{
    (void)unused;
    emg_model_def d = hand_def();
    d.I1 = 0.2;
    d.I3 = 0.1;
    d.tau3 = 0.5;
    d.field_world[2] = 0.5;
    d.newtonian = EMG_NEWTONIAN_N;
    d.newtonian_N = 0.8;
    double scale[3] = {4.0, -1.0, 0.25};
    d.perturb = add_ctx_torque;
    d.perturb_ctx = scale;
    emg_model m = make(&d);
    emg_state s = hand_state();
    double t[3];
    emg_torque_dissipative(&m, &s, t);
    /* (-I1 wx, -I1 wy, -I3 wz + tau3) = (-0.3, 0.4, -0.5) */
    EMG_ASSERT_NEAR(t[0], -0.3, 1e-15);
    EMG_ASSERT_NEAR(t[1], 0.4, 1e-15);
    EMG_ASSERT_NEAR(t[2], -0.5, 1e-15);
    emg_torque_perturb(&m, &s, t);
    EMG_ASSERT_NEAR(t[0], 1.0, 0.0); /* 4 * t = 4 * 0.25 */
    EMG_ASSERT_NEAR(t[1], -1.0, 0.0);
    EMG_ASSERT_NEAR(t[2], 0.25, 0.0);
    /* total = gravity + Newtonian + Lorentz + dissipative + perturbation, every part by hand */
    double total[3];
    emg_torque_total(&m, &s, total);
    EMG_ASSERT_NEAR(total[0], 4.905 * 0.75 + 0.3 - 0.5 - 0.3 + 1.0, 1e-14);
    EMG_ASSERT_NEAR(total[1], -4.905 * k_s3 / 4 - 0.1 * k_s3 - 0.375 + 0.4 - 1.0, 1e-14);
    EMG_ASSERT_NEAR(total[2], -0.5 + 0.25, 1e-15);
    /* the mask selects terms */
    emg_torque_terms(&m, &s, EMG_TERM_GRAVITY | EMG_TERM_DISSIPATIVE, t);
    EMG_ASSERT_NEAR(t[0], 4.905 * 0.75 - 0.3, 1e-14);
    emg_torque_terms(&m, &s, 0u, t);
    EMG_ASSERT_NEAR(fabs(t[0]) + fabs(t[1]) + fabs(t[2]), 0.0, 0.0);
}

static void test_vector_forms_match_paper_forms(void **unused)
{
    (void)unused;
    emg_model_def d = hand_def();
    d.field_world[2] = -0.7;
    d.newtonian = EMG_NEWTONIAN_N;
    d.newtonian_N = 1.3;
    d.newtonian_dir_world[2] = 1.0; /* centre above: same torque, quadratic in c */
    emg_model m = make(&d);
    for (int i = 0; i < 100; ++i) {
        double e[3] = {0.37 * i, 0.03 + 0.0307 * i, -1.1 + 0.071 * i};
        double w[3] = {0.5 - 0.013 * i, 0.2 * sin(i), 7.0 + i};
        emg_state s;
        emg_state_from_euler(&s, 0.0, e, w, NULL);
        double vg[3], vn[3], vl[3], pg[3], pn[3], pl[3];
        emg_torque_gravity(&m, &s, vg);
        emg_torque_newtonian(&m, &s, vn);
        emg_torque_lorentz(&m, &s, vl);
        assert_int_equal(emg_torque_paper_gravity(&m, e[1], e[2], pg), EMG_OK);
        assert_int_equal(emg_torque_paper_newtonian(&m, e[1], e[2], pn), EMG_OK);
        assert_int_equal(emg_torque_paper_lorentz(&m, e[1], w, pl), EMG_OK);
        for (int k = 0; k < 3; ++k) {
            EMG_ASSERT_NEAR(vg[k], pg[k], 1e-14);
            EMG_ASSERT_NEAR(vn[k], pn[k], 1e-14);
            EMG_ASSERT_NEAR(vl[k], pl[k], 1e-13);
        }
    }
    /* the paper's forms refuse a model that is not vertical */
    d.field_world[0] = 0.1;
    m = make(&d);
    double t[3];
    const double w[3] = {0, 0, 1};
    assert_int_equal(emg_torque_paper_lorentz(&m, 0.5, w, t), EMG_ERR_INVALID);
    d.newtonian_dir_world[1] = 1.0;
    m = make(&d);
    assert_int_equal(emg_torque_paper_newtonian(&m, 0.5, 0.1, t), EMG_ERR_INVALID);
}

static void test_lorentz_does_no_work(void **unused)
{
    (void)unused;
    emg_model_def d = hand_def();
    d.field_world[0] = 0.3;
    d.field_world[1] = -1.1;
    d.field_world[2] = 0.6;
    emg_model m = make(&d);
    for (int i = 0; i < 100; ++i) {
        double e[3] = {0.1 * i, 0.05 + 0.03 * i, 0.2 * i};
        double w[3] = {3.0 * cos(i), -2.0 + 0.1 * i, 20.0 * sin(0.3 * i)};
        emg_state s;
        emg_state_from_euler(&s, 0.0, e, w, NULL);
        double t[3];
        emg_torque_lorentz(&m, &s, t);
        double power = emg_vec3_dot(t, s.w_body);
        double scale = emg_vec3_norm(t) * emg_vec3_norm(s.w_body);
        assert_true(scale > 0.0);
        EMG_ASSERT_NEAR(power, 0.0, 1e-15 * scale);
    }
}

static void test_one_pass_sum_matches_each_vector_form(void **unused)
{
    (void)unused;
    /* emg_torque_terms evaluates every term in one pass from a rotation matrix; each
     * term alone must equal its own vector-form function (cross products, quaternion
     * rotations), for any field and Newtonian direction. */
    emg_model_def d = hand_def();
    d.field_world[0] = 0.3;
    d.field_world[1] = -0.7;
    d.field_world[2] = 0.4;
    d.newtonian = EMG_NEWTONIAN_N;
    d.newtonian_N = 1.7;
    d.newtonian_dir_world[0] = 0.2;
    d.newtonian_dir_world[1] = 0.5;
    d.newtonian_dir_world[2] = -1.0;
    d.I1 = 0.3;
    d.I3 = 0.2;
    d.tau3 = -0.4;
    emg_model m = make(&d);
    for (int i = 0; i < 100; ++i) {
        double e[3] = {0.37 * i, 0.03 + 0.0307 * i, -1.1 + 0.071 * i};
        double w[3] = {0.5 - 0.013 * i, 2.0 * sin(i), 7.0 - 0.2 * i};
        emg_state s;
        emg_state_from_euler(&s, 0.0, e, w, NULL);
        double one[3], each[3];
        const struct {
            unsigned term;
            void (*fn)(const emg_model *, const emg_state *, double *);
        } k[] = {{EMG_TERM_GRAVITY, emg_torque_gravity},
                 {EMG_TERM_NEWTONIAN, emg_torque_newtonian},
                 {EMG_TERM_LORENTZ, emg_torque_lorentz},
                 {EMG_TERM_DISSIPATIVE, emg_torque_dissipative}};
        for (size_t j = 0; j < sizeof k / sizeof k[0]; ++j) {
            emg_torque_terms(&m, &s, k[j].term, one);
            k[j].fn(&m, &s, each);
            for (int c = 0; c < 3; ++c) EMG_ASSERT_NEAR(one[c], each[c], 1e-13 * (1.0 + fabs(each[c])));
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gravity_by_hand),
        cmocka_unit_test(test_newtonian_by_hand),
        cmocka_unit_test(test_lorentz_by_hand),
        cmocka_unit_test(test_dissipative_perturb_and_total),
        cmocka_unit_test(test_vector_forms_match_paper_forms),
        cmocka_unit_test(test_lorentz_does_no_work),
        cmocka_unit_test(test_one_pass_sum_matches_each_vector_form),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
