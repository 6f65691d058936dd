/* emg_body_def_set_inertia against hand-computed truth: a box's tensor is its own principal form; a rotated
 * asymmetric box gives back its moments and axes (E diag(I) E^T reconstructs the tensor to 1e-14 relative);
 * two equal moments give the distinct one's axis; three equal give a rotation; every refusal names its field
 * and leaves the def as it was. */
#include "body_cases.h"

/* E diag(d) E^T, row-major */
static void reconstruct(const double E[9], const double d[3], double out[9])
{
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            out[3 * i + j] = 0.0;
            for (int k = 0; k < 3; ++k) out[3 * i + j] += E[3 * i + k] * d[k] * E[3 * j + k];
        }
}

/* E^T E = 1 to tol and det E = +1 to tol */
static void assert_rotation(const double E[9], double tol)
{
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double s = 0.0;
            for (int k = 0; k < 3; ++k) s += E[3 * k + i] * E[3 * k + j];
            EMG_ASSERT_NEAR(s, i == j ? 1.0 : 0.0, tol);
        }
    const double det = E[0] * (E[4] * E[8] - E[5] * E[7]) - E[1] * (E[3] * E[8] - E[5] * E[6]) +
        E[2] * (E[3] * E[7] - E[4] * E[6]);
    EMG_ASSERT_NEAR(det, 1.0, tol);
}

/* max |a - b| / max |b| over nine entries */
static double rel_diff9(const double a[9], const double b[9])
{
    double diff = 0.0, scale = 0.0;
    for (int i = 0; i < 9; ++i) {
        diff = fmax(diff, fabs(a[i] - b[i]));
        scale = fmax(scale, fabs(b[i]));
    }
    return diff / scale;
}

static emg_body_def set_ok(const double tensor[9])
{
    emg_body_def d = emg_body_def_default();
    emg_error err;
    if (emg_body_def_set_inertia(&d, tensor, &err) != EMG_OK) fail_msg("set_inertia: %s", err.message);
    return d;
}

/* A box m = 2, sides (1, 2, 3) m, in its own axes: m/12 (b^2 + c^2, a^2 + c^2, a^2 + b^2) = (13/6, 10/6, 5/6),
 * already diagonal: the moments as given and the body axes. */
static void test_box_in_its_axes(void **unused)
{
    (void)unused;
    const double tensor[9] = {13.0 / 6.0, 0.0, 0.0, 0.0, 10.0 / 6.0, 0.0, 0.0, 0.0, 5.0 / 6.0};
    const emg_body_def d = set_ok(tensor);
    const double want[3] = {13.0 / 6.0, 10.0 / 6.0, 5.0 / 6.0};
    assert_vec_near(d.principal_moments, want, 0.0);
    for (int i = 0; i < 9; ++i) EMG_ASSERT_NEAR(d.principal_axes_body[i], i % 4 == 0 ? 1.0 : 0.0, 0.0);
    emg_body b;
    emg_error err;
    assert_int_equal(emg_body_init(&b, &d, &err), EMG_OK);
}

/* The same box turned by a rotation R (from a quaternion): the tensor R diag R^T. The moments come back as a
 * set, column i of E is +-R's column of the same moment, and E diag(I) E^T is the tensor to 1e-14 relative. */
static void test_rotated_box(void **unused)
{
    (void)unused;
    double q[4] = {0.9, -0.3, 0.25, 0.4}, R[9];
    emg_quat_normalize(q);
    emg_mat_from_quat(q, R);
    const double moments[3] = {13.0 / 6.0, 10.0 / 6.0, 5.0 / 6.0};
    double tensor[9];
    reconstruct(R, moments, tensor);
    const emg_body_def d = set_ok(tensor);
    assert_rotation(d.principal_axes_body, 1e-14);
    double back[9];
    reconstruct(d.principal_axes_body, d.principal_moments, back);
    assert_true(rel_diff9(back, tensor) <= 1e-14);
    double api[9];
    emg_body_def_inertia_tensor(&d, api);
    assert_true(rel_diff9(api, tensor) <= 1e-14);
    for (int i = 0; i < 3; ++i) {
        int match = -1;
        for (int k = 0; k < 3; ++k)
            if (fabs(d.principal_moments[i] - moments[k]) <= 1e-14 * moments[0]) match = k;
        assert_true(match >= 0);
        double dot = 0.0;
        for (int r = 0; r < 3; ++r) dot += d.principal_axes_body[3 * r + i] * R[3 * r + match];
        EMG_ASSERT_NEAR(fabs(dot), 1.0, 1e-14);
    }
}

/* Two equal moments (a cylinder, (1, 1, 1.8) turned): the distinct moment's axis is R e3 (up to sign), the
 * tensor comes back; three equal (a sphere, 0.4 1): the moments all 0.4 and the axes a rotation. */
static void test_degenerate_moments(void **unused)
{
    (void)unused;
    double q[4] = {0.5, 0.5, -0.5, 0.1}, R[9];
    emg_quat_normalize(q);
    emg_mat_from_quat(q, R);
    const double cylinder[3] = {1.0, 1.0, 1.8};
    double tensor[9], back[9];
    reconstruct(R, cylinder, tensor);
    const emg_body_def d = set_ok(tensor);
    assert_rotation(d.principal_axes_body, 1e-14);
    reconstruct(d.principal_axes_body, d.principal_moments, back);
    assert_true(rel_diff9(back, tensor) <= 1e-14);
    int distinct = -1, equal = 0;
    for (int i = 0; i < 3; ++i) {
        if (fabs(d.principal_moments[i] - 1.8) <= 1e-14 * 1.8) distinct = i;
        if (fabs(d.principal_moments[i] - 1.0) <= 1e-14) equal += 1;
    }
    assert_true(distinct >= 0);
    assert_int_equal(equal, 2);
    double dot = 0.0;
    for (int r = 0; r < 3; ++r) dot += d.principal_axes_body[3 * r + distinct] * R[3 * r + 2];
    EMG_ASSERT_NEAR(fabs(dot), 1.0, 1e-14);
    emg_body b;
    emg_error err;
    assert_int_equal(emg_body_init(&b, &d, &err), EMG_OK);
    assert_true(emg_body_is_symmetric_top(&b, NULL));
    const double sphere[9] = {0.4, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0, 0.0, 0.4};
    const emg_body_def s = set_ok(sphere);
    const double want[3] = {0.4, 0.4, 0.4};
    assert_vec_near(s.principal_moments, want, 0.0);
    assert_rotation(s.principal_axes_body, 0.0);
}

/* Each refusal: its field, a message with the value, and the def as it was. */
static void test_bad_tensors_are_refused(void **unused)
{
    (void)unused;
    static const struct {
        double tensor[9];
        const char *field, *in_message;
    } cases[] = {
        {{1, 0, 0, 0, NAN, 0, 0, 0, 1}, "inertia_body", "inertia_body[4] = nan"},
        {{1, 0.1, 0, 0, 1, 0, 0, 0, 1}, "inertia_body", "not symmetric: inertia_body[0][1] = 0.1"},
        {{1, 0, 0, 0, 1, 0, 0, 0, -1}, "inertia_body", "principal moment 2 is -1 kg m^2 (allowed: > 0"},
        {{1, 2, 0, 2, 1, 0, 0, 0, 1}, "inertia_body", "(allowed: > 0"}, /* moments (3, -1, 1) */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        emg_body_def d = emg_body_def_default(), before = d;
        emg_error err;
        assert_int_equal(emg_body_def_set_inertia(&d, cases[i].tensor, &err), EMG_ERR_INVALID);
        assert_string_equal(err.field, cases[i].field);
        if (!strstr(err.message, cases[i].in_message)) fail_msg("case %zu: '%s'", i, err.message);
        assert_memory_equal(&d, &before, sizeof d);
    }
    emg_body_def d = emg_body_def_default();
    emg_error err;
    const double ok[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    assert_int_equal(emg_body_def_set_inertia(NULL, ok, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "def");
    assert_int_equal(emg_body_def_set_inertia(&d, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "inertia_body");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_box_in_its_axes),
        cmocka_unit_test(test_rotated_box),
        cmocka_unit_test(test_degenerate_moments),
        cmocka_unit_test(test_bad_tensors_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
