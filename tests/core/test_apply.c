/* emg_apply_world (the world-frame loads the engine adapters apply) against
 * the body-frame forms: for a gyro turning about a fixed O, the force at G
 * and the couple about G must give, about O, exactly the per-term vector
 * forms of torque.h rotated to the world; for a free body they must equal
 * emg_free_loads. Random states, every term on, fields and Newtonian
 * centres in general directions; one hand-computed case. */
#include <stdlib.h>
#include "emg_test.h"
#include "emgyro/emgyro.h"

static emg_model make(const emg_model_def *d)
{
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, d, &err) != EMG_OK) fail_msg("model: %s", err.message);
    return m;
}

/* A general gyro: tilted field and Newtonian direction, damping, axial torque. */
static emg_model_def general_def(void)
{
    emg_model_def d = emg_model_def_default();
    d.A = 2.0;
    d.C = 3.0;
    d.mass = 2.0;
    d.com_offset = 0.25;
    d.gravity = 9.81;
    d.charge = 4.0;
    d.charge_offset = 0.7;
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
    return d;
}

static double uniform(double lo, double hi) { return lo + (hi - lo) * ((double)rand() / (double)RAND_MAX); }

static emg_state random_state(void)
{
    emg_state s;
    const double e[3] = {uniform(-3.0, 3.0), uniform(0.01, 3.1), uniform(-3.0, 3.0)};
    const double w[3] = {uniform(-5.0, 5.0), uniform(-5.0, 5.0), uniform(-50.0, 50.0)};
    assert_int_equal(emg_state_from_euler(&s, 0.0, e, w, NULL), EMG_OK);
    return s;
}

static double norm3(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

/* Fixed O: torque_cm + r_G x F (v_G = w x r_G) = R (sum of the per-term vector forms about O). */
static void check_fixed(const emg_model *m, const emg_state *s, int weight_as_force)
{
    emg_apply_coeffs c;
    emg_apply_coeffs_init(&c, m, 1, weight_as_force);
    double R[9], z[3], w_world[3], r_g[3], v_g[3], force[3], torque_cm[3];
    emg_mat_from_quat(s->q, R);
    for (int i = 0; i < 3; ++i) z[i] = R[3 * i + 2];
    emg_quat_rotate(s->q, s->w_body, w_world);
    emg_quat_rotate(s->q, m->com_body, r_g);
    emg_vec3_cross(w_world, r_g, v_g);
    emg_apply_world(&c, z, w_world, v_g, force, torque_cm);
    double about_o[3];
    emg_vec3_cross(r_g, force, about_o);
    for (int i = 0; i < 3; ++i) about_o[i] += torque_cm[i];

    /* the truth: each vector form of torque.h in the body, summed, rotated */
    void (*const forms[])(const emg_model *, const emg_state *, double *) = {
        emg_torque_newtonian, emg_torque_lorentz, emg_torque_dissipative, emg_torque_gravity};
    double sum_body[3] = {0.0, 0.0, 0.0}, scale = 0.0;
    for (int k = 0; k < (weight_as_force ? 4 : 3); ++k) {
        double t[3];
        forms[k](m, s, t);
        for (int i = 0; i < 3; ++i) sum_body[i] += t[i];
        scale += norm3(t);
    }
    double truth[3];
    emg_quat_rotate(s->q, sum_body, truth);
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(about_o[i], truth[i], 1e-12 * (1.0 + scale));

    /* the force: Q (v_Q x B) at the charge, v_Q = w x r_Q, plus the weight if folded in */
    double r_q[3], v_q[3], f_truth[3];
    emg_quat_rotate(s->q, m->charge_pos_body, r_q);
    emg_vec3_cross(w_world, r_q, v_q);
    emg_lorentz_force_world(m, v_q, f_truth);
    if (weight_as_force) f_truth[2] -= m->def.mass * m->def.gravity;
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(force[i], f_truth[i], 1e-12 * (1.0 + norm3(f_truth)));
}

static void test_fixed_point_matches_the_vector_forms(void **unused)
{
    (void)unused;
    srand(12345);
    emg_model_def d = general_def();
    emg_model m = make(&d);
    for (int n = 0; n < 1000; ++n) {
        emg_state s = random_state();
        check_fixed(&m, &s, 0);
        check_fixed(&m, &s, 1);
    }
}

/* Free body: the force and the couple about G equal emg_free_loads (inertia about G). */
static void test_free_body_matches_free_loads(void **unused)
{
    (void)unused;
    srand(777);
    emg_model_def d = general_def();
    emg_model m = make(&d);
    emg_apply_coeffs c;
    emg_apply_coeffs_init(&c, &m, 0, 1);
    for (int n = 0; n < 1000; ++n) {
        emg_state s = random_state();
        const double origin[3] = {uniform(-2, 2), uniform(-2, 2), uniform(-2, 2)};
        const double v_origin[3] = {uniform(-3, 3), uniform(-3, 3), uniform(-3, 3)};
        emg_free_state fs;
        emg_free_state_from_state(&m, &s, origin, v_origin, &fs);
        double f_truth[3], t_body[3], t_truth[3];
        emg_free_loads(&m, &fs, EMG_TERM_ALL & ~(unsigned)EMG_TERM_PERTURB, f_truth, t_body);
        emg_quat_rotate(fs.q, t_body, t_truth);
        double R[9], z[3], w_world[3], force[3], torque_cm[3];
        emg_mat_from_quat(fs.q, R);
        for (int i = 0; i < 3; ++i) z[i] = R[3 * i + 2];
        emg_quat_rotate(fs.q, fs.w_body, w_world);
        emg_apply_world(&c, z, w_world, fs.v_cm_world, force, torque_cm);
        for (int i = 0; i < 3; ++i) {
            EMG_ASSERT_NEAR(force[i], f_truth[i], 1e-12 * (1.0 + norm3(f_truth)));
            EMG_ASSERT_NEAR(torque_cm[i], t_truth[i], 1e-12 * (1.0 + norm3(t_truth)));
        }
    }
}

/* By hand: body axis z = X, w = (0, 0, 2) (w . z = 0), v_G = 0, B = (0, 0, 1),
 * d = (0, 0, -1) (d . z = 0), Q = 4, l - z_G = 0.5, I1 = 0.3, tau3 = -0.4:
 * dissipative -I1 w + tau3 z = (-0.4, 0, -0.6); charge at r = (0.5, 0, 0),
 * v_Q = w x r = (0, 1, 0), F = Q v_Q x B = (4, 0, 0), r x F = 0. */
static void test_by_hand(void **unused)
{
    (void)unused;
    emg_model_def d = emg_model_def_default();
    d.charge = 4.0;
    d.charge_offset = 0.5;
    d.field_world[2] = 1.0;
    d.I1 = 0.3;
    d.I3 = 0.2;
    d.tau3 = -0.4;
    d.newtonian = EMG_NEWTONIAN_N;
    d.newtonian_N = 1.0;
    emg_model m = make(&d);
    emg_apply_coeffs c;
    emg_apply_coeffs_init(&c, &m, 0, 0);
    const double z[3] = {1, 0, 0}, w[3] = {0, 0, 2}, v[3] = {0, 0, 0};
    double f[3], t[3];
    emg_apply_world(&c, z, w, v, f, t);
    const double f_hand[3] = {4.0, 0.0, 0.0}, t_hand[3] = {-0.4, 0.0, -0.6};
    for (int i = 0; i < 3; ++i) {
        EMG_ASSERT_NEAR(f[i], f_hand[i], 1e-15);
        EMG_ASSERT_NEAR(t[i], t_hand[i], 1e-15);
    }
    /* the weight as a force: -m g Z (m = 1, g = 9.81) */
    emg_apply_coeffs_init(&c, &m, 0, 1);
    emg_apply_world(&c, z, w, v, f, t);
    EMG_ASSERT_NEAR(f[2], -9.81, 1e-15);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fixed_point_matches_the_vector_forms),
        cmocka_unit_test(test_free_body_matches_free_loads),
        cmocka_unit_test(test_by_hand),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
