/* The quaternion and the paper's Euler-angle right-hand sides describe the
 * same motion where both are defined; the Euler form refuses sin(theta) ~ 0. */
#include <string.h>
#include "emg_test.h"
#include "emgyro/emgyro.h"

static emg_model full_model(void)
{
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.5;
    d.mass = 1.0;
    d.com_offset = 0.1;
    d.charge = 3.0;
    d.charge_offset = 0.4;
    d.field_world[2] = 2.0;
    d.newtonian = EMG_NEWTONIAN_N;
    d.newtonian_N = 2.0;
    d.I1 = 0.05;
    d.I3 = 0.02;
    d.tau3 = 0.3;
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    return m;
}

static void test_euler_and_quaternion_forms_agree(void **unused)
{
    (void)unused;
    emg_model m = full_model();
    for (int i = 0; i < 60; ++i) {
        double y[6] = {0.3 * cos(i), -0.2 + 0.01 * i, 5.0 + 0.2 * i, 0.11 * i, 0.2 + 0.045 * i, -1.0 + 0.09 * i};
        double dy[6];
        emg_error err;
        assert_int_equal(emg_motion_rhs_euler(&m, 0.5, y, dy, &err), EMG_OK);
        emg_state s;
        const double e[3] = {y[3], y[4], y[5]};
        emg_state_from_euler(&s, 0.5, e, y, NULL);
        double dq[4], dw[3];
        emg_motion_rhs_quat(&m, &s, dq, dw);
        for (int k = 0; k < 3; ++k) EMG_ASSERT_NEAR(dw[k], dy[k], 1e-12 * (1.0 + fabs(dy[k])));
        /* dq/dt must equal d/dt q(psi, theta, phi) along the Euler rates: central difference */
        const double delta = 1e-6;
        double ep[3], em[3], qp[4], qm[4];
        for (int k = 0; k < 3; ++k) {
            ep[k] = e[k] + delta * dy[3 + k];
            em[k] = e[k] - delta * dy[3 + k];
        }
        emg_quat_from_euler(ep, qp);
        emg_quat_from_euler(em, qm);
        for (int k = 0; k < 4; ++k) EMG_ASSERT_NEAR(dq[k], (qp[k] - qm[k]) / (2 * delta), 1e-7);
        double rates[3];
        assert_int_equal(emg_euler_rates(&s, rates, &err), EMG_OK);
        for (int k = 0; k < 3; ++k) EMG_ASSERT_NEAR(rates[k], dy[3 + k], 1e-10 * (1.0 + fabs(dy[3 + k])));
    }
}

static void test_euler_form_refuses_singular_theta(void **unused)
{
    (void)unused;
    emg_model m = full_model();
    double y[6] = {0.1, 0.2, 10.0, 0.0, 1e-8, 0.3};
    double dy[6] = {42, 42, 42, 42, 42, 42};
    emg_error err;
    assert_int_equal(emg_motion_rhs_euler(&m, 0.0, y, dy, &err), EMG_ERR_SINGULAR);
    assert_string_equal(err.field, "theta");
    assert_non_null(strstr(err.message, "singular"));
    for (int k = 0; k < 6; ++k) EMG_ASSERT_NEAR(dy[k], 42.0, 0.0); /* untouched, no NaN */
    y[4] = 3.14159265358979323846 - 1e-9;
    assert_int_equal(emg_motion_rhs_euler(&m, 0.0, y, dy, &err), EMG_ERR_SINGULAR);
    y[4] = 2.0 * EMG_EULER_SIN_THETA_MIN;
    assert_int_equal(emg_motion_rhs_euler(&m, 0.0, y, dy, &err), EMG_OK);
    emg_state s;
    const double e[3] = {0.0, 0.0, 0.0}, w[3] = {0.0, 0.0, 1.0};
    emg_state_from_euler(&s, 0.0, e, w, NULL);
    double rates[3];
    assert_int_equal(emg_euler_rates(&s, rates, &err), EMG_ERR_SINGULAR);
}

static void test_free_symmetric_top_by_hand(void **unused)
{
    (void)unused;
    /* No torque: wx' = -(C-A)/A wy wz, wy' = (C-A)/A wx wz, wz' = 0. */
    emg_model_def d = emg_model_def_default();
    d.gravity = 0.0;
    emg_model m;
    assert_int_equal(emg_model_init(&m, &d, NULL), EMG_OK);
    double torque[3] = {0, 0, 0}, dw[3];
    const double w[3] = {0.2, -0.3, 10.0};
    emg_motion_euler_equations(&m, w, torque, dw);
    EMG_ASSERT_NEAR(dw[0], -0.5 * -0.3 * 10.0, 1e-15);
    EMG_ASSERT_NEAR(dw[1], 0.5 * 0.2 * 10.0, 1e-15);
    EMG_ASSERT_NEAR(dw[2], 0.0, 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_euler_and_quaternion_forms_agree),
        cmocka_unit_test(test_euler_form_refuses_singular_theta),
        cmocka_unit_test(test_free_symmetric_top_by_hand),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
