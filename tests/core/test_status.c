/* The shared helpers: the error record (cleared on success, context
 * prefixed), the axis angle between two orientations and the kinetic-energy
 * bound the torques allow, each against hand-computed values. */
#include <stdlib.h>
#include <string.h>
#include "emg_test.h"
#include "emgyro/emgyro.h"

static void make_stale(emg_error *err)
{
    err->status = EMG_ERR_INVALID;
    snprintf(err->field, sizeof err->field, "stale.field");
    snprintf(err->message, sizeof err->message, "a stale failure from an earlier call");
}

static void assert_cleared(const emg_error *err, const char *what)
{
    if (err->status != EMG_OK || err->field[0] || err->message[0])
        fail_msg("%s returned EMG_OK but left the record as status %d, field '%s', message '%s'", what,
                 (int)err->status, err->field, err->message);
}

/* Every core call that takes an emg_error leaves it cleared on EMG_OK. */
static void test_success_clears_the_record(void **unused)
{
    (void)unused;
    emg_error err;
    emg_model_def d = emg_model_def_default();
    d.com_offset = 0.1;
    emg_model m;
    make_stale(&err);
    assert_int_equal(emg_model_validate(&d, &err), EMG_OK);
    assert_cleared(&err, "emg_model_validate");
    make_stale(&err);
    assert_int_equal(emg_model_init(&m, &d, &err), EMG_OK);
    assert_cleared(&err, "emg_model_init");

    emg_state s;
    const double e[3] = {0.1, 0.7, 0.2}, w[3] = {0.3, -0.4, 20.0};
    make_stale(&err);
    assert_int_equal(emg_state_from_euler(&s, 0.0, e, w, &err), EMG_OK);
    assert_cleared(&err, "emg_state_from_euler");

    make_stale(&err);
    assert_int_equal(emg_rk4_step(&m, &s, 1e-3, &err), EMG_OK);
    assert_cleared(&err, "emg_rk4_step");
    make_stale(&err);
    assert_int_equal(emg_rk4_integrate(&m, &s, 1e-3, 3, &err), EMG_OK);
    assert_cleared(&err, "emg_rk4_integrate");
    make_stale(&err);
    assert_int_equal(emg_rk4_integrate(&m, &s, 1e-3, 0, &err), EMG_OK);
    assert_cleared(&err, "emg_rk4_integrate (0 steps)");

    double y[6] = {0.3, -0.4, 20.0, 0.1, 0.7, 0.2}, dy[6], rates[3];
    make_stale(&err);
    assert_int_equal(emg_motion_rhs_euler(&m, 0.0, y, dy, &err), EMG_OK);
    assert_cleared(&err, "emg_motion_rhs_euler");
    make_stale(&err);
    assert_int_equal(emg_euler_rates(&s, rates, &err), EMG_OK);
    assert_cleared(&err, "emg_euler_rates");

    emg_nutation nut;
    make_stale(&err);
    assert_int_equal(emg_nutation_eval(&m, &s, &nut, &err), EMG_OK);
    assert_cleared(&err, "emg_nutation_eval");

    emg_avg *avg = malloc(sizeof *avg);
    assert_non_null(avg);
    emg_avg_sample sample;
    emg_avg_deviation dev;
    make_stale(&err);
    assert_int_equal(emg_avg_init(avg, &m, &s, 1.0, &err), EMG_OK);
    assert_cleared(&err, "emg_avg_init");
    make_stale(&err);
    assert_int_equal(emg_avg_init_with(avg, &m, &s, 1.0, NULL, &err), EMG_OK);
    assert_cleared(&err, "emg_avg_init_with");
    make_stale(&err);
    assert_int_equal(emg_avg_eval(avg, s.t + 0.5, &sample, &err), EMG_OK);
    assert_cleared(&err, "emg_avg_eval");
    make_stale(&err);
    assert_int_equal(emg_avg_deviation_eval(avg, &s, &dev, &err), EMG_OK);
    assert_cleared(&err, "emg_avg_deviation_eval");
    free(avg);

    /* and a failure after a success still reports itself */
    assert_int_equal(emg_rk4_step(&m, &s, -1.0, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "h");
}

static void test_error_prefix(void **unused)
{
    (void)unused;
    emg_error err;
    emg_model_def d = emg_model_def_default();
    d.C = -1.0;
    assert_int_equal(emg_model_validate(&d, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "C");
    char inner[sizeof err.message];
    snprintf(inner, sizeof inner, "%s", err.message);
    assert_int_equal(emg_error_prefix(&err, EMG_ERR_INVALID, "model.", "gyro %d: ", 3), EMG_ERR_INVALID);
    assert_string_equal(err.field, "model.C");
    char want[sizeof err.message + 16];
    snprintf(want, sizeof want, "gyro 3: %s", inner);
    assert_string_equal(err.message, want);
    assert_int_equal(err.status, EMG_ERR_INVALID);

    /* field only, message only, and a new status */
    assert_int_equal(emg_error_prefix(&err, EMG_ERR_REFUSED, "gyros[2].", NULL), EMG_ERR_REFUSED);
    assert_string_equal(err.field, "gyros[2].model.C");
    assert_string_equal(err.message, want);
    assert_int_equal(err.status, EMG_ERR_REFUSED);
    assert_int_equal(emg_error_prefix(&err, EMG_ERR_REFUSED, NULL, "ode: "), EMG_ERR_REFUSED);
    assert_string_equal(err.field, "gyros[2].model.C");
    assert_int_equal(strncmp(err.message, "ode: gyro 3: ", 13), 0);

    /* NULL record: the status still comes back */
    assert_int_equal(emg_error_prefix(NULL, EMG_ERR_NONFINITE, "x.", "y"), EMG_ERR_NONFINITE);

    /* a prefix that overflows: the result is truncated at the end, terminated, head first */
    memset(err.message, 'm', sizeof err.message - 1);
    err.message[sizeof err.message - 1] = '\0';
    snprintf(err.field, sizeof err.field, "%s", "f");
    emg_error_prefix(&err, EMG_ERR_INVALID, "0123456789012345678901234567890123456789012345678901234567890123456789",
                     "head %s: ", "of a full message");
    assert_int_equal(strlen(err.field), sizeof err.field - 1);
    assert_int_equal(strlen(err.message), sizeof err.message - 1);
    assert_int_equal(strncmp(err.message, "head of a full message: mmm", 27), 0);
    assert_int_equal(strncmp(err.field, "0123456789", 10), 0);
}

/* Quaternion of a rotation by `angle` about the unit axis (x, y, z). */
static void quat_axis(double x, double y, double z, double angle, double q[4])
{
    q[0] = cos(0.5 * angle);
    q[1] = x * sin(0.5 * angle);
    q[2] = y * sin(0.5 * angle);
    q[3] = z * sin(0.5 * angle);
}

static void test_axis_angle(void **unused)
{
    (void)unused;
    double id[4] = {1, 0, 0, 0}, q[4], r[4], qr[4];
    /* tilting the symmetry axis by alpha about a horizontal axis: the angle is alpha, at every size
     * (acos(a . b) would give 0 at 1e-9 and lose half the digits near pi) */
    const double alphas[] = {1e-12, 1e-9, 0.7, 2.0, EMG_PI - 1e-9};
    for (size_t i = 0; i < sizeof alphas / sizeof alphas[0]; ++i) {
        quat_axis(1.0, 0.0, 0.0, alphas[i], q);
        EMG_ASSERT_NEAR(emg_axis_angle(id, q), alphas[i], 4e-16 * alphas[i] + 1e-300);
        EMG_ASSERT_NEAR(emg_axis_angle(q, id), alphas[i], 4e-16 * alphas[i] + 1e-300);
    }
    /* a spin about the body z axis does not move the axis */
    quat_axis(0.0, 0.0, 1.0, 1.3, r);
    assert_true(emg_axis_angle(id, r) == 0.0);
    /* the angle is between the axes whatever else turns: q then a spin about body z */
    quat_axis(0.6, 0.8, 0.0, 0.5, q);
    emg_quat_mul(q, r, qr);
    EMG_ASSERT_NEAR(emg_axis_angle(q, qr), 0.0, 4e-16);
    EMG_ASSERT_NEAR(emg_axis_angle(id, qr), 0.5, 1e-15);
    /* the axis flipped: pi */
    quat_axis(0.0, 1.0, 0.0, EMG_PI, q);
    EMG_ASSERT_NEAR(emg_axis_angle(id, q), EMG_PI, 1e-15);
    /* q and -q are the same orientation */
    quat_axis(0.6, 0.8, 0.0, 0.5, q);
    double mq[4] = {-q[0], -q[1], -q[2], -q[3]};
    EMG_ASSERT_NEAR(emg_axis_angle(q, mq), 0.0, 4e-16);
}

static void test_kinetic_energy_bound(void **unused)
{
    (void)unused;
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.5;
    d.mass = 1.0;
    d.gravity = 2.0;
    d.com_offset = 0.25; /* k = 0.5 */
    d.newtonian = EMG_NEWTONIAN_N;
    d.newtonian_N = -2.0; /* |N (C - A)| / 2 = 0.5 */
    d.tau3 = -0.3;
    emg_model m;
    assert_int_equal(emg_model_init(&m, &d, NULL), EMG_OK);
    emg_state s0;
    const double e[3] = {0.0, 0.5, 0.0}, w[3] = {1.0, 2.0, -3.0};
    emg_state_from_euler(&s0, 0.0, e, w, NULL);
    /* T0 = (1 (1 + 4) + 1.5 9) / 2 = 9.25; Vmax = 0.5 + 0.5; work: 0.3 2 (3 + 0.3 2 / 1.5) = 2.04 */
    EMG_ASSERT_NEAR(emg_kinetic_energy(&m, &s0), 9.25, 1e-15);
    EMG_ASSERT_NEAR(emg_kinetic_energy_bound(&m, &s0, 0.0), 9.25 + 2.0, 1e-14);
    EMG_ASSERT_NEAR(emg_kinetic_energy_bound(&m, &s0, 2.0), 9.25 + 2.0 + 2.04, 1e-14);
    /* the blow-up line: 10 x 13.29 + 1e-9 (A + C) */
    emg_state s = s0;
    const double line = 10.0 * 13.29 + 2.5e-9;
    s.w_body[0] = s.w_body[1] = 0.0;
    s.w_body[2] = sqrt(2.0 * line / 1.5) * (1.0 - 1e-9);
    assert_int_equal(emg_kinetic_energy_blew_up(&m, &s0, 2.0, &s), 0);
    s.w_body[2] = sqrt(2.0 * line / 1.5) * (1.0 + 1e-9);
    assert_int_equal(emg_kinetic_energy_blew_up(&m, &s0, 2.0, &s), 1);

    /* it is a bound: along an RK4 trajectory of this model T(t) never exceeds it */
    s = s0;
    double worst = 0.0;
    for (int k = 1; k <= 4000; ++k) {
        assert_int_equal(emg_rk4_step(&m, &s, 1e-3, NULL), EMG_OK);
        double ratio = emg_kinetic_energy(&m, &s) / emg_kinetic_energy_bound(&m, &s0, k * 1e-3);
        worst = fmax(worst, ratio);
    }
    print_message("largest T(t) / bound(t) over 4 s: %.6f\n", worst);
    EMG_ASSERT_IN(worst, 0.5, 1.0);
}

static void push(const emg_model *model, const emg_state *state, double out_body[3], void *ctx)
{
    (void)model;
    (void)state;
    (void)ctx;
    out_body[2] += 1.0;
}

static void test_bound_with_perturbation(void **unused)
{
    (void)unused;
    emg_model_def d = emg_model_def_default();
    d.perturb = push;
    emg_model m;
    assert_int_equal(emg_model_init(&m, &d, NULL), EMG_OK);
    emg_state s0;
    const double e[3] = {0.0, 0.5, 0.0}, w[3] = {0.0, 0.0, 1e100};
    emg_state_from_euler(&s0, 0.0, e, w, NULL);
    assert_true(isinf(emg_kinetic_energy_bound(&m, &s0, 1.0)));
    emg_state s = s0;
    s.w_body[2] = 1e150;
    assert_int_equal(emg_kinetic_energy_blew_up(&m, &s0, 1.0, &s), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_success_clears_the_record),
        cmocka_unit_test(test_error_prefix),
        cmocka_unit_test(test_axis_angle),
        cmocka_unit_test(test_kinetic_energy_bound),
        cmocka_unit_test(test_bound_with_perturbation),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
