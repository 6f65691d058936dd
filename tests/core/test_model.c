/* Model validation: every refusal names the field, the value and the allowed range. */
#include <string.h>
#include "emg_test.h"
#include "emgyro/emgyro.h"

typedef struct bad_case {
    const char *field;  /* expected err.field */
    const char *needle; /* expected substring of err.message */
    void (*mutate)(emg_model_def *);
} bad_case;

static void m_A_zero(emg_model_def *d) { d->A = 0.0; }
static void m_A_neg(emg_model_def *d) { d->A = -1.0; }
static void m_C_zero(emg_model_def *d) { d->C = 0.0; }
static void m_C_gt_2A(emg_model_def *d) { d->C = 2.5; }
static void m_mass_zero(emg_model_def *d) { d->mass = 0.0; }
static void m_A_nan(emg_model_def *d) { d->A = NAN; }
static void m_charge_inf(emg_model_def *d) { d->charge = INFINITY; }
static void m_field_nan(emg_model_def *d) { d->field_world[1] = NAN; }
static void m_com_far(emg_model_def *d) { d->com_offset = 2.0; }
static void m_com_cm_triangle(emg_model_def *d) { d->com_offset = 0.6; } /* A_cm = 0.64 < C/2 = 0.75 */
static void m_gravity_neg(emg_model_def *d) { d->gravity = -9.81; }
static void m_I1_neg(emg_model_def *d) { d->I1 = -0.1; }
static void m_I3_neg(emg_model_def *d) { d->I3 = -0.1; }
static void m_dir_zero(emg_model_def *d)
{
    d->newtonian = EMG_NEWTONIAN_N;
    d->newtonian_N = 1.0;
    d->newtonian_dir_world[0] = d->newtonian_dir_world[1] = d->newtonian_dir_world[2] = 0.0;
}
static void m_distance_zero(emg_model_def *d)
{
    d->newtonian = EMG_NEWTONIAN_LAMBDA;
    d->newtonian_lambda = 1.0;
    d->newtonian_distance = 0.0;
}
static void m_spec_bad(emg_model_def *d) { d->newtonian = (emg_newtonian_spec)7; }
/* derived coefficients that overflow name the factor a user most likely mistyped */
static void m_lorentz_overflow(emg_model_def *d)
{
    d->charge = 1e10;
    d->charge_offset = 0.5;
    d->field_world[2] = 1e300; /* Q |B| l^2 = 2.5e309 */
}
static void m_lorentz_charge_overflow(emg_model_def *d)
{
    d->charge = 1e305;
    d->charge_offset = 0.5;
    d->field_world[2] = 1e5;
}
static void m_weight_overflow(emg_model_def *d)
{
    d->gravity = 1e308;
    d->mass = 1e6;
    d->com_offset = 5e-4; /* at the limit sqrt((A - C/2) / mass); k = 5e310 */
}
static void m_newtonian_N_overflow(emg_model_def *d)
{
    d->newtonian = EMG_NEWTONIAN_LAMBDA;
    d->newtonian_lambda = 1e300;
    d->newtonian_distance = 1e-10; /* N = 3e330 */
}

static const bad_case k_bad[] = {
    {"A", "must be > 0", m_A_zero},
    {"A", "A = -1 kg m^2 must be > 0", m_A_neg},
    {"C", "must be > 0", m_C_zero},
    {"C", "C = 2.5 kg m^2 must be <= 2A = 2", m_C_gt_2A},
    {"mass", "mass = 0 kg must be > 0", m_mass_zero},
    {"A", "A = nan is not a finite number", m_A_nan},
    {"charge", "charge = inf is not a finite number", m_charge_inf},
    {"field_world[1]", "not a finite number", m_field_nan},
    {"com_offset", "com_offset = 2 m puts the centre of mass", m_com_far},
    {"com_offset", "allowed: |com_offset| <= sqrt((A - C/2)/mass) = 0.5", m_com_cm_triangle},
    {"gravity", "gravity = -9.81 m/s^2 must be >= 0", m_gravity_neg},
    {"I1", "I1 = -0.1 N m s must be >= 0", m_I1_neg},
    {"I3", "I3 = -0.1 N m s must be >= 0", m_I3_neg},
    {"newtonian_dir_world", "has zero length", m_dir_zero},
    {"newtonian_distance", "newtonian_distance = 0 m must be > 0", m_distance_zero},
    {"newtonian", "newtonian = 7 is not one of", m_spec_bad},
};

static void test_invalid_models_are_refused(void **unused)
{
    (void)unused;
    for (size_t i = 0; i < sizeof k_bad / sizeof k_bad[0]; ++i) {
        emg_model_def d = emg_model_def_default();
        k_bad[i].mutate(&d);
        emg_model m;
        memset(&m, 0x5a, sizeof m);
        emg_model before = m;
        emg_error err;
        emg_error_clear(&err);
        emg_status st = emg_model_init(&m, &d, &err);
        if (st != EMG_ERR_INVALID) fail_msg("case %zu (%s): status %s", i, k_bad[i].field, emg_status_name(st));
        assert_int_equal(err.status, EMG_ERR_INVALID);
        if (strcmp(err.field, k_bad[i].field) != 0)
            fail_msg("case %zu: field '%s', expected '%s' (%s)", i, err.field, k_bad[i].field, err.message);
        if (!strstr(err.message, k_bad[i].needle))
            fail_msg("case %zu: message '%s' lacks '%s'", i, err.message, k_bad[i].needle);
        assert_memory_equal(&m, &before, sizeof m);                      /* untouched on failure */
        assert_int_equal(emg_model_validate(&d, NULL), EMG_ERR_INVALID); /* NULL err is fine */
    }
}

/* each field valid, the product emg_model_init forms not (validate accepts them) */
static const bad_case k_overflow[] = {
    {"field_world", "Q B l^2 = inf", m_lorentz_overflow},
    {"charge", "Q B l^2 = inf", m_lorentz_charge_overflow},
    {"gravity", "k = inf", m_weight_overflow},
    {"newtonian_lambda", "N = inf", m_newtonian_N_overflow},
};

static void test_overflowing_coefficients_name_their_factor(void **unused)
{
    (void)unused;
    for (size_t i = 0; i < sizeof k_overflow / sizeof k_overflow[0]; ++i) {
        emg_model_def d = emg_model_def_default();
        k_overflow[i].mutate(&d);
        assert_int_equal(emg_model_validate(&d, NULL), EMG_OK);
        emg_model m;
        emg_error err;
        assert_int_equal(emg_model_init(&m, &d, &err), EMG_ERR_INVALID);
        if (strcmp(err.field, k_overflow[i].field) != 0 || !strstr(err.message, k_overflow[i].needle))
            fail_msg("case %zu: field '%s', expected '%s' (%s)", i, err.field, k_overflow[i].field, err.message);
    }
}

static void test_derived_coefficients(void **unused)
{
    (void)unused;
    emg_model_def d = emg_model_def_default();
    d.A = 2.0;
    d.C = 3.0;
    d.mass = 2.0;
    d.com_offset = 0.25;
    d.gravity = 9.81;
    d.charge = 4.0;
    d.charge_offset = 0.5;
    d.field_world[0] = 0.3;
    d.field_world[2] = 0.4; /* |B| = 0.5 */
    d.newtonian = EMG_NEWTONIAN_LAMBDA;
    d.newtonian_lambda = 8.0;
    d.newtonian_distance = 2.0; /* N = 3 * 8 / 8 = 3 */
    d.newtonian_dir_world[0] = 0.0;
    d.newtonian_dir_world[1] = 3.0;
    d.newtonian_dir_world[2] = -4.0;
    emg_model m;
    emg_error err;
    assert_int_equal(emg_model_init(&m, &d, &err), EMG_OK);
    EMG_ASSERT_NEAR(m.k, 2.0 * 9.81 * 0.25, 1e-15);
    EMG_ASSERT_NEAR(m.N, 3.0, 1e-15);
    EMG_ASSERT_NEAR(m.newtonian_dir_world[1], 0.6, 1e-15);
    EMG_ASSERT_NEAR(m.newtonian_dir_world[2], -0.8, 1e-15);
    EMG_ASSERT_NEAR(m.lorentz_coeff, 4.0 * 0.5 * 0.25, 1e-15);
    EMG_ASSERT_NEAR(m.inertia_body[0], 2.0, 0.0);
    EMG_ASSERT_NEAR(m.inertia_body[2], 3.0, 0.0);
    /* a real body at the limit C = 2A (a flat disc about its centre) is accepted */
    d = emg_model_def_default();
    d.C = 2.0;
    assert_int_equal(emg_model_init(&m, &d, &err), EMG_OK);
    /* and a "spherical" top C = A is a valid body (the averaged predictor refuses it) */
    d.C = 1.0;
    assert_int_equal(emg_model_init(&m, &d, &err), EMG_OK);
}

static void test_state_from_euler(void **unused)
{
    (void)unused;
    emg_state s;
    emg_error err;
    const double e[3] = {0.1, NAN, 0.2}, w[3] = {0, 0, 1};
    assert_int_equal(emg_state_from_euler(&s, 0.0, e, w, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "euler");
    const double e2[3] = {0.1, 0.7, 0.2}, w2[3] = {0, INFINITY, 1};
    assert_int_equal(emg_state_from_euler(&s, 0.0, e2, w2, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "w_body");
    const double w3[3] = {1, 2, 3};
    assert_int_equal(emg_state_from_euler(&s, 1.5, e2, w3, &err), EMG_OK);
    EMG_ASSERT_NEAR(s.t, 1.5, 0.0);
    /* gamma = (sin th sin ph, sin th cos ph, cos th) */
    double g[3];
    emg_state_gamma(&s, g);
    EMG_ASSERT_NEAR(g[0], sin(0.7) * sin(0.2), 1e-15);
    EMG_ASSERT_NEAR(g[1], sin(0.7) * cos(0.2), 1e-15);
    EMG_ASSERT_NEAR(g[2], cos(0.7), 1e-15);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_invalid_models_are_refused),
        cmocka_unit_test(test_overflowing_coefficients_name_their_factor),
        cmocka_unit_test(test_derived_coefficients),
        cmocka_unit_test(test_state_from_euler),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
