/* The ODE adapter's any-body path keeps the energy of a charged asymmetric body on a ball joint under gravity
 * and B: the Lorentz force does no work, so the energy moves only by ODE's first-order step, its largest drift
 * over 1 s falling as h (ratios near 2 as h halves). Dropping the body origin's velocity from the charge's
 * makes the force work and the drift stop falling. */
#include "emg_test.h"
#include "emgyro/emgyro.h"
#include "emgyro/ode.h"

static emg_body_def def_of(dBodyID b)
{
    emg_body_def d = emg_body_def_default();
    emg_error err;
    if (emg_ode_body_def_from_body(b, &d, &err) != EMG_OK) fail_msg("from_body: %s", err.message);
    return d;
}

static int attach(emg_ode_gyros *set, dBodyID b, const emg_body_def *d)
{
    emg_ode_body_def ad = emg_ode_body_def_default();
    ad.ode_body = b;
    ad.body = d;
    int index = -1;
    emg_error err;
    if (emg_ode_attach_body(set, &ad, &index, &err) != EMG_OK) fail_msg("attach_body: %s", err.message);
    return index;
}

/* Energy 1/2 m v^2 + 1/2 w . I w - m g . x of a body. */
static double energy(dBodyID b, const double g[3])
{
    dMass m;
    dBodyGetMass(b, &m);
    const dReal *R = dBodyGetRotation(b), *p = dBodyGetPosition(b), *v = dBodyGetLinearVel(b);
    const dReal *w = dBodyGetAngularVel(b);
    double wb[3], e = 0.0;
    for (int i = 0; i < 3; ++i) wb[i] = (double)R[i] * w[0] + (double)R[4 + i] * w[1] + (double)R[8 + i] * w[2];
    for (int i = 0; i < 3; ++i) {
        e += 0.5 * (double)m.mass * (double)v[i] * (double)v[i] - (double)m.mass * g[i] * (double)p[i];
        for (int j = 0; j < 3; ++j) e += 0.5 * wb[i] * (double)m.I[4 * i + j] * wb[j];
    }
    return e;
}

/* The largest |E - E0| over 1 s of dWorldStep at h: an asymmetric box on a ball joint 0.3 m from its centre,
 * charge 2 C at (0.25, 0.1, 0) in a field (0.5, -0.3, 2) T, gravity (0, 0, -9.81). */
static double energy_drift(double h)
{
    dWorldID world = dWorldCreate();
    const double g[3] = {0.0, 0.0, -9.81};
    dWorldSetGravity(world, g[0], g[1], g[2]);
    dWorldSetERP(world, 0.2);
    dWorldSetCFM(world, 1e-10);
    dBodyID b = dBodyCreate(world);
    dMass m;
    dMassSetBoxTotal(&m, 1.0, 0.3, 0.2, 0.1);
    dBodySetMass(b, &m);
    dBodySetPosition(b, 0.0, 0.0, 0.3);
    dBodySetAngularVel(b, 3.0, -2.0, 5.0);
    const double w0[3] = {3.0, -2.0, 5.0}, arm[3] = {0.0, 0.0, 0.3};
    double v0[3];
    emg_vec3_cross(w0, arm, v0); /* the pivot at the origin stays at rest */
    dBodySetLinearVel(b, v0[0], v0[1], v0[2]);
    dJointID j = dJointCreateBall(world, 0);
    dJointAttach(j, b, 0);
    dJointSetBallAnchor(j, 0.0, 0.0, 0.0);
    dJointSetBallParam(j, dParamERP, 0.2);
    dJointSetBallParam(j, dParamCFM, 1e-10);
    emg_ode_gyros *set;
    emg_error err;
    assert_int_equal(emg_ode_gyros_create(world, &set, &err), EMG_OK);
    emg_body_def d = def_of(b);
    d.charge = 2.0;
    d.charge_body[0] = 0.25;
    d.charge_body[1] = 0.1;
    d.field_world[0] = 0.5;
    d.field_world[1] = -0.3;
    d.field_world[2] = 2.0;
    attach(set, b, &d);
    const double e0 = energy(b, g);
    double drift = 0.0;
    const int n = (int)lround(1.0 / h);
    for (int s = 0; s < n; ++s) {
        assert_int_equal(emg_ode_apply(set, s * h, &err), EMG_OK);
        dWorldStep(world, h);
        drift = fmax(drift, fabs(energy(b, g) - e0));
    }
    emg_ode_gyros_destroy(set);
    dWorldDestroy(world);
    return drift;
}

static void test_energy_with_b(void **unused)
{
    (void)unused;
    const double d1 = energy_drift(2e-3), d2 = energy_drift(1e-3), d3 = energy_drift(5e-4);
    print_message("energy drift %.3e %.3e %.3e J, ratios %.3f %.3f\n", d1, d2, d3, d1 / d2, d2 / d3);
    /* first order: measured 56-58 h J, ratios 1.92 and 2.01 */
    assert_true(d1 <= 100.0 * 2e-3 && d2 <= 100.0 * 1e-3 && d3 <= 100.0 * 5e-4);
    assert_true(d1 / d2 > 1.6 && d1 / d2 < 2.5);
    assert_true(d2 / d3 > 1.6 && d2 / d3 < 2.5);
}

int main(void)
{
    dInitODE2(0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_energy_with_b),
    };
    const int failed = cmocka_run_group_tests(tests, NULL, NULL);
    dCloseODE();
    return failed;
}
