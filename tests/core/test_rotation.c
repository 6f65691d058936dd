/* Rotations: Euler (z-x-z), quaternion and matrix conversions agree and round-trip. */
#include "emg_test.h"
#include "emgyro/emgyro.h"

static const double k_pi = 3.14159265358979323846;

/* Rz(psi) Rx(theta) Rz(phi) multiplied out from the elementary matrices in the test itself. */
static void mat_by_products(const double e[3], double R[9])
{
    double cz1 = cos(e[0]), sz1 = sin(e[0]), cx = cos(e[1]), sx = sin(e[1]), cz2 = cos(e[2]), sz2 = sin(e[2]);
    double Z1[9] = {cz1, -sz1, 0, sz1, cz1, 0, 0, 0, 1};
    double X[9] = {1, 0, 0, 0, cx, -sx, 0, sx, cx};
    double Z2[9] = {cz2, -sz2, 0, sz2, cz2, 0, 0, 0, 1};
    double T[9];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            T[3 * i + j] = 0;
            for (int k = 0; k < 3; ++k) T[3 * i + j] += Z1[3 * i + k] * X[3 * k + j];
        }
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            R[3 * i + j] = 0;
            for (int k = 0; k < 3; ++k) R[3 * i + j] += T[3 * i + k] * Z2[3 * k + j];
        }
}

static void test_known_rotation(void **unused)
{
    (void)unused;
    /* psi = pi/2 alone maps body x to world y */
    const double e[3] = {k_pi / 2, 0, 0}, x[3] = {1, 0, 0};
    double q[4], v[3];
    emg_quat_from_euler(e, q);
    emg_quat_rotate(q, x, v);
    EMG_ASSERT_NEAR(v[0], 0.0, 1e-15);
    EMG_ASSERT_NEAR(v[1], 1.0, 1e-15);
    /* theta = pi/2 alone (about the line of nodes = world X) maps body z to world -Y */
    const double e2[3] = {0, k_pi / 2, 0}, z[3] = {0, 0, 1};
    emg_quat_from_euler(e2, q);
    emg_quat_rotate(q, z, v);
    EMG_ASSERT_NEAR(v[1], -1.0, 1e-15);
    EMG_ASSERT_NEAR(v[2], 0.0, 1e-15);
}

static void test_conversions_round_trip(void **unused)
{
    (void)unused;
    for (int i = 0; i < 200; ++i) {
        double e[3] = {-3.0 + 0.0297 * i, 0.01 + 0.0155 * i, 2.9 - 0.0291 * i};
        double R1[9], R2[9], R3[9], q[4], q2[4], e2[3];
        mat_by_products(e, R1);
        emg_mat_from_euler(e, R2);
        emg_quat_from_euler(e, q);
        emg_mat_from_quat(q, R3);
        for (int k = 0; k < 9; ++k) {
            EMG_ASSERT_NEAR(R2[k], R1[k], 1e-15);
            EMG_ASSERT_NEAR(R3[k], R1[k], 2e-15);
        }
        emg_euler_from_quat(q, e2);
        for (int k = 0; k < 3; ++k) EMG_ASSERT_NEAR(e2[k], e[k], 1e-12);
        emg_quat_from_mat(R1, q2);
        double dot = q[0] * q2[0] + q[1] * q2[1] + q[2] * q2[2] + q[3] * q2[3];
        EMG_ASSERT_NEAR(fabs(dot), 1.0, 1e-14);
        /* rotate then rotate back */
        const double v[3] = {0.3, -1.2, 0.7};
        double w[3], b[3];
        emg_quat_rotate(q, v, w);
        emg_quat_rotate_inv(q, w, b);
        for (int k = 0; k < 3; ++k) {
            EMG_ASSERT_NEAR(w[k], R1[3 * k] * v[0] + R1[3 * k + 1] * v[1] + R1[3 * k + 2] * v[2], 1e-14);
            EMG_ASSERT_NEAR(b[k], v[k], 1e-14);
        }
    }
}

static void test_gimbal_lock_and_unwrap(void **unused)
{
    (void)unused;
    const double e[3] = {0.4, 0.0, 0.3};
    double q[4], e2[3], R1[9], R2[9];
    emg_quat_from_euler(e, q);
    emg_euler_from_quat(q, e2);
    EMG_ASSERT_NEAR(e2[1], 0.0, 1e-12);
    EMG_ASSERT_NEAR(e2[0] + e2[2], 0.7, 1e-12);
    emg_mat_from_euler(e, R1);
    emg_mat_from_euler(e2, R2);
    for (int k = 0; k < 9; ++k) EMG_ASSERT_NEAR(R2[k], R1[k], 1e-12);
    EMG_ASSERT_NEAR(emg_angle_unwrap(6.2, -0.05), 2 * k_pi - 0.05, 1e-15);
    EMG_ASSERT_NEAR(emg_angle_unwrap(-12.5, 0.1), 0.1 - 4 * k_pi, 1e-14);
    EMG_ASSERT_NEAR(emg_angle_unwrap(0.1, 0.2), 0.2, 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_known_rotation),
        cmocka_unit_test(test_conversions_round_trip),
        cmocka_unit_test(test_gimbal_lock_and_unwrap),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
