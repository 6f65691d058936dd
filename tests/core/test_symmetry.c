/* The one test of "the field / the Newtonian centre along the vertical"
 * (emg_model_tilt) against hand cases, its tolerance edge, and every core
 * function that depends on it agreeing with it; which invariants are first
 * integrals (emg_conservation_eval) against the motion. */
#include <math.h>
#include <string.h>
#include "emg_test.h"
#include "emgyro/emgyro.h"

/* A charged top (Q = 4 C at l = 0.5 m, B = 2 T along Z) with a Newtonian
 * centre below O (N = 3 s^-2), undamped, spinning fast enough for the
 * averaged predictor. */
static emg_model_def top_def(void)
{
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.3;
    d.mass = 1.0;
    d.com_offset = 0.1;
    d.charge = 4.0;
    d.charge_offset = 0.5;
    d.field_world[2] = 2.0;
    d.newtonian = EMG_NEWTONIAN_N;
    d.newtonian_N = 3.0;
    return d;
}

static emg_model model_of(const emg_model_def *d)
{
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, d, &err) != EMG_OK) fail_msg("%s", err.message);
    return m;
}

static unsigned tilt_of(const emg_model_def *d)
{
    emg_model m = model_of(d);
    return emg_model_tilt(&m);
}

static void set3(double v[3], double x, double y, double z)
{
    v[0] = x;
    v[1] = y;
    v[2] = z;
}

static void test_tilt_hand_cases(void **unused)
{
    (void)unused;
    emg_model_def d = top_def();
    assert_int_equal(tilt_of(&d), 0u);
    /* the tolerance edge: a horizontal part of exactly 1e-12 |Bz| is vertical, twice that is not */
    set3(d.field_world, 2e-12, 0.0, 2.0);
    assert_int_equal(tilt_of(&d), 0u);
    set3(d.field_world, 0.0, 4e-12, 2.0);
    assert_int_equal(tilt_of(&d), (unsigned)EMG_TILT_FIELD);
    set3(d.field_world, 0.3, 0.0, 0.0); /* horizontal: no Z part at all */
    assert_int_equal(tilt_of(&d), (unsigned)EMG_TILT_FIELD);
    set3(d.field_world, 0.0, 0.0, 0.0); /* no field */
    assert_int_equal(tilt_of(&d), 0u);
    /* a tilted field with no Lorentz torque: no charge, or the charge at O */
    set3(d.field_world, 0.3, -0.2, 0.4);
    assert_int_equal(tilt_of(&d), (unsigned)EMG_TILT_FIELD);
    d.charge = 0.0;
    assert_int_equal(tilt_of(&d), 0u);
    d.charge = 4.0;
    d.charge_offset = 0.0;
    assert_int_equal(tilt_of(&d), 0u);

    d = top_def();
    set3(d.newtonian_dir_world, 1e-12, 0.0, -1.0); /* normalised: still exactly 1e-12 |z| */
    assert_int_equal(tilt_of(&d), 0u);
    set3(d.newtonian_dir_world, 2e-12, 0.0, -1.0);
    assert_int_equal(tilt_of(&d), (unsigned)EMG_TILT_NEWTONIAN);
    set3(d.field_world, 0.1, 0.0, 2.0);
    assert_int_equal(tilt_of(&d), (unsigned)(EMG_TILT_FIELD | EMG_TILT_NEWTONIAN));
    d.newtonian = EMG_NEWTONIAN_NONE; /* N = 0: the direction does not act */
    assert_int_equal(tilt_of(&d), (unsigned)EMG_TILT_FIELD);
}

/* Every core function that needs the vertical refuses exactly when
 * emg_model_tilt says so, with the field it names: the nutation oracle,
 * the averaged predictor and the paper's Lorentz and Newtonian forms. */
static void test_callers_agree_with_the_tilt(void **unused)
{
    (void)unused;
    const double fields[][3] = {{0, 0, 2}, {2e-12, 0, 2}, {0, 4e-12, 2}, {0.3, 0, 0.4}, {0.3, 0, 0}};
    const double dirs[][3] = {{0, 0, -1}, {1e-12, 0, -1}, {0, 3e-12, -1}, {0.2, 0, -1}};
    const double offsets[] = {0.5, 0.0};
    const double e[3] = {0.1, 0.6, 0.2}, w[3] = {0.2, 0.1, 60.0};
    int cases = 0;
    for (int f = 0; f < 5; ++f)
        for (int n = 0; n < 4; ++n)
            for (int l = 0; l < 2; ++l) {
                emg_model_def d = top_def();
                memcpy(d.field_world, fields[f], sizeof d.field_world);
                memcpy(d.newtonian_dir_world, dirs[n], sizeof d.newtonian_dir_world);
                d.charge_offset = offsets[l];
                emg_model m = model_of(&d);
                unsigned tilt = emg_model_tilt(&m);
                const char *want = (tilt & EMG_TILT_FIELD) ? "field_world"
                                                           : ((tilt & EMG_TILT_NEWTONIAN) ? "newtonian_dir_world" : "");
                emg_state s;
                emg_state_from_euler(&s, 0.0, e, w, NULL);
                emg_nutation nut;
                emg_error err;
                emg_status st = emg_nutation_eval(&m, &s, &nut, &err);
                assert_int_equal(st, tilt ? EMG_ERR_INVALID : EMG_OK);
                if (tilt) assert_string_equal(err.field, want);
                emg_avg avg;
                st = emg_avg_init(&avg, &m, &s, 1.0, &err);
                assert_int_equal(st, tilt ? EMG_ERR_REFUSED : EMG_OK);
                if (tilt) assert_string_equal(err.field, want);
                double t[3];
                assert_int_equal(emg_torque_paper_lorentz(&m, e[1], w, t),
                                 (tilt & EMG_TILT_FIELD) ? EMG_ERR_INVALID : EMG_OK);
                assert_int_equal(emg_torque_paper_newtonian(&m, e[1], e[2], t),
                                 (tilt & EMG_TILT_NEWTONIAN) ? EMG_ERR_INVALID : EMG_OK);
                cases += tilt == 0u;
            }
    assert_int_equal(cases, 2 * 2 * 2 + 3 * 2 * 1); /* vertical within 1e-12, or the charge at O */
}

/* With the charge at O (l = 0) a tilted field exerts no torque, so the
 * motion and the oracle's nutation are those of the same top with no field
 * at all, bit for bit; a field tilted by 1e-12 relative changes the bounds
 * by no more than that. */
static void test_untilted_oracle_is_the_vertical_one(void **unused)
{
    (void)unused;
    emg_model_def d = top_def();
    d.charge_offset = 0.0;
    set3(d.field_world, 0.0, 0.0, 0.0);
    emg_model plain = model_of(&d);
    set3(d.field_world, 0.3, -0.2, 0.4);
    emg_model tilted = model_of(&d);
    emg_state s;
    const double e[3] = {0.1, 0.6, 0.2}, w[3] = {0.2, 0.1, 20.0};
    emg_state_from_euler(&s, 0.0, e, w, NULL);
    double torque[3];
    emg_torque_lorentz(&tilted, &s, torque);
    EMG_ASSERT_NEAR(emg_vec3_norm(torque), 0.0, 0.0);
    emg_nutation a, b;
    assert_int_equal(emg_nutation_eval(&plain, &s, &a, NULL), EMG_OK);
    assert_int_equal(emg_nutation_eval(&tilted, &s, &b, NULL), EMG_OK);
    EMG_ASSERT_NEAR(b.theta_min, a.theta_min, 0.0);
    EMG_ASSERT_NEAR(b.theta_max, a.theta_max, 0.0);
    EMG_ASSERT_NEAR(b.period, a.period, 0.0);

    d = top_def();
    emg_model vertical = model_of(&d);
    set3(d.field_world, 2e-12, 0.0, 2.0);
    emg_model edge = model_of(&d);
    assert_int_equal(emg_nutation_eval(&vertical, &s, &a, NULL), EMG_OK);
    assert_int_equal(emg_nutation_eval(&edge, &s, &b, NULL), EMG_OK);
    EMG_ASSERT_NEAR(b.theta_min, a.theta_min, 1e-11);
    EMG_ASSERT_NEAR(b.theta_max, a.theta_max, 1e-11);
}

static void push_torque(const emg_model *model, const emg_state *state, double out_body[3], void *ctx)
{
    (void)model;
    (void)state;
    (void)ctx;
    out_body[0] += 0.3;
    out_body[2] += 0.2;
}

/* Which invariants are first integrals, by hand for each cause, and
 * against the motion itself: RK4 (h = 1e-3 s) over 2 s keeps a conserved
 * one within 1e-10 (relative; measured 2e-12 at most) and moves a
 * non-conserved one by more than 1e-5 (measured 9e-5 at least). */
static void test_conservation_against_the_motion(void **unused)
{
    (void)unused;
    enum { CASES = 7 };
    static const struct {
        const char *what;
        int energy, axial, p_psi; /* 1: conserved */
        const char *p_psi_why;    /* a part of the p_psi note, or NULL */
    } want[CASES] = {
        {"none", 1, 1, 1, NULL},
        {"I1", 0, 1, 0, "damping"},
        {"I3", 0, 0, 0, "damping"},
        {"tau3", 0, 0, 0, "damping"},
        {"field", 1, 1, 0, "the field is not vertical (B = (0.3, 0, 2) T)"},
        {"centre", 1, 1, 0, "the Newtonian centre is off the Z axis"},
        {"perturb", 0, 0, 0, "a user perturbation"},
    };
    const double e[3] = {0.1, 0.6, 0.2}, w[3] = {0.5, 0.2, 20.0};
    for (int c = 0; c < CASES; ++c) {
        emg_model_def d = top_def();
        if (c == 1) d.I1 = 0.05;
        if (c == 2) d.I3 = 0.05;
        if (c == 3) d.tau3 = 0.2;
        if (c == 4) d.field_world[0] = 0.3;
        if (c == 5) d.newtonian_dir_world[0] = 0.4;
        if (c == 6) d.perturb = push_torque;
        emg_model m = model_of(&d);
        emg_conservation cons;
        emg_conservation_eval(&m, &cons);
        assert_int_equal(cons.energy[0] == '\0', want[c].energy);
        assert_int_equal(cons.axial_momentum[0] == '\0', want[c].axial);
        assert_int_equal(cons.p_psi[0] == '\0', want[c].p_psi);
        if (want[c].p_psi_why) assert_non_null(strstr(cons.p_psi, want[c].p_psi_why));
        if (!want[c].energy) assert_non_null(strstr(cons.energy, "not conserved: "));

        emg_state s;
        emg_state_from_euler(&s, 0.0, e, w, NULL);
        emg_invariants i0, i1;
        emg_invariants_eval(&m, &s, &i0);
        assert_int_equal(emg_rk4_integrate(&m, &s, 1e-3, 2000, NULL), EMG_OK);
        emg_invariants_eval(&m, &s, &i1);
        const double moved[3] = {fabs(i1.energy - i0.energy) / fabs(i0.energy),
                                 fabs(i1.axial_momentum - i0.axial_momentum) / fabs(i0.axial_momentum),
                                 fabs(i1.p_psi - i0.p_psi) / fabs(i0.p_psi)};
        const int conserved[3] = {want[c].energy, want[c].axial, want[c].p_psi};
        for (int k = 0; k < 3; ++k) {
            if (conserved[k] && !(moved[k] < 1e-10))
                fail_msg("%s: invariant %d moved by %g", want[c].what, k, moved[k]);
            if (!conserved[k] && !(moved[k] > 1e-5))
                fail_msg("%s: invariant %d said not conserved moved by only %g", want[c].what, k, moved[k]);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tilt_hand_cases),
        cmocka_unit_test(test_callers_agree_with_the_tilt),
        cmocka_unit_test(test_untilted_oracle_is_the_vertical_one),
        cmocka_unit_test(test_conservation_against_the_motion),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
