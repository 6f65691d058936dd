/* A gimbal gyroscope with nearly massless rings is the paper's heavy top,
 * in ODE (emg_ode_attach_body): an outer ring on a hinge to the world about
 * z through O, an inner ring on a hinge to it about its x, a rotor on a
 * hinge to that about its z, all through O. The rotor is lagrange-top's
 * (A = 1 kg m^2 about O, C = 1.3 kg m^2, 1 kg, z_G = 0.4 m, theta0 =
 * 0.7 rad, w_body = (0, 0.5, 20) rad/s) with lorentz-strong's charge and
 * field (Q = 1000 C at l = 0.1 m on the axis, B = 1 T along z: ODE's
 * first-order error would hide paper-fig3's weaker term); the rings have
 * inertia eps = 1e-10 kg m^2 and mass 1e-9 kg. Truth: the exact oracle
 * (emg_nutation_eval) of the equivalent model (emg_body_to_model_def of
 * the rotor, pivot at O) at the start, with the Lorentz term. theta =
 * acos(e3 . Z) and theta' = -((w x e3) . Z) / sin theta from the rotor's
 * state; every extreme over about four nutation periods (cubic Hermite
 * between steps) reaches the oracle's bound within c1 h + c2 eps/A (ODE's
 * step is first order: c1 = 30 rad/s, c2 = 1 rad; the eps floor is far
 * below c1 h at these h); the error falls by more than 1.6 each time h
 * halves (order near 1); Richardson's 2 e(h/2) - e(h) at the two smallest
 * h, extreme by extreme, is more than 10 times smaller than the bounds'
 * shift without the charge (a missing Lorentz term is seen). */
#include <math.h>
#include <stdio.h>
#include "emg_test.h"
#include "emgyro/emgyro.h"
#include "emgyro/ode.h"

#define RING_EPS 1e-10 /* kg m^2 */
#define THETA0 0.7     /* rad */
#define Z_G 0.4        /* m */
#define CHARGE 1000.0  /* C: lorentz-strong's */
#define FIELD_Z 1.0    /* T: lorentz-strong's, along z */
#define MAX_EXTREMES 16

typedef struct gimbal {
    dWorldID world;
    dBodyID ring[2], rotor;
    emg_ode_gyros *set;
} gimbal;

static dBodyID ring_body(dWorldID world, const dMatrix3 R)
{
    dBodyID b = dBodyCreate(world);
    dMass m;
    dMassSetParameters(&m, 1e-9, 0, 0, 0, RING_EPS, RING_EPS, RING_EPS, 0, 0, 0);
    dBodySetMass(b, &m);
    dBodySetRotation(b, R);
    return b;
}

static void hinge(dWorldID world, dBodyID a, dBodyID b, double ax, double ay, double az)
{
    dJointID j = dJointCreateHinge(world, 0);
    dJointAttach(j, a, b);
    dJointSetHingeAnchor(j, 0, 0, 0);
    dJointSetHingeAxis(j, ax, ay, az);
}

/* The rotor's def from ODE with the charge `charge` [C] (pivot at O when `pivot`). */
static emg_body_def rotor_def(dBodyID rotor, double charge, int pivot)
{
    emg_body_def d = emg_body_def_default();
    emg_error err;
    if (emg_ode_body_def_from_body(rotor, &d, &err) != EMG_OK) fail_msg("from_body: %s", err.message);
    d.charge = charge;
    d.charge_body[2] = 0.1 - Z_G; /* ODE's body origin is G */
    d.field_world[2] = FIELD_Z;
    d.has_pivot = pivot;
    d.pivot_body[2] = -Z_G;
    return d;
}

static void build(gimbal *g)
{
    g->world = dWorldCreate();
    dWorldSetGravity(g->world, 0, 0, -9.81);
    dMatrix3 R0, R;
    dRSetIdentity(R0);
    dRFromAxisAndAngle(R, 1, 0, 0, THETA0);
    g->ring[0] = ring_body(g->world, R0);
    g->ring[1] = ring_body(g->world, R);
    g->rotor = dBodyCreate(g->world);
    dMass m;
    dMassSetParameters(&m, 1.0, 0, 0, 0, 1.0 - Z_G * Z_G, 1.0 - Z_G * Z_G, 1.3, 0, 0, 0);
    dBodySetMass(g->rotor, &m);
    dBodySetRotation(g->rotor, R);
    double e3[3] = {0.0, -sin(THETA0), cos(THETA0)}, psi_dot = 0.5 / sin(THETA0),
           phi_dot = 20.0 - psi_dot * cos(THETA0);
    dBodySetPosition(g->rotor, Z_G * e3[0], Z_G * e3[1], Z_G * e3[2]);
    double w[3] = {phi_dot * e3[0], phi_dot * e3[1], psi_dot + phi_dot * e3[2]};
    dBodySetAngularVel(g->rotor, w[0], w[1], w[2]);
    /* v_G = w x (G - O) */
    dBodySetLinearVel(g->rotor, Z_G * (w[1] * e3[2] - w[2] * e3[1]), Z_G * (w[2] * e3[0] - w[0] * e3[2]),
                      Z_G * (w[0] * e3[1] - w[1] * e3[0]));
    dBodySetAngularVel(g->ring[0], 0, 0, psi_dot);
    dBodySetAngularVel(g->ring[1], 0, 0, psi_dot);
    hinge(g->world, g->ring[0], 0, 0, 0, 1);
    hinge(g->world, g->ring[1], g->ring[0], 1, 0, 0);
    hinge(g->world, g->rotor, g->ring[1], e3[0], e3[1], e3[2]);
    emg_error err;
    assert_int_equal(emg_ode_gyros_create(g->world, &g->set, &err), EMG_OK);
    emg_body_def d = rotor_def(g->rotor, CHARGE, 0);
    emg_ode_body_def ad = emg_ode_body_def_default();
    ad.ode_body = g->rotor;
    ad.body = &d;
    if (emg_ode_attach_body(g->set, &ad, NULL, &err) != EMG_OK) fail_msg("attach_body: %s", err.message);
}

/* The oracle's nutation of the rotor now, with `charge` [C]. */
static void oracle_of(dBodyID rotor, double charge, emg_nutation *out)
{
    emg_body_def d = rotor_def(rotor, charge, 1);
    emg_body body;
    emg_error err;
    assert_int_equal(emg_body_init(&body, &d, &err), EMG_OK);
    emg_body_pose pose = {.t = 0.0};
    const dReal *p = dBodyGetPosition(rotor), *q = dBodyGetQuaternion(rotor), *v = dBodyGetLinearVel(rotor);
    const dReal *w = dBodyGetAngularVel(rotor);
    for (int k = 0; k < 3; ++k) {
        pose.origin_world[k] = p[k];
        pose.v_origin_world[k] = v[k];
        pose.w_world[k] = w[k];
    }
    for (int k = 0; k < 4; ++k) pose.q[k] = q[k];
    emg_body_top top;
    if (emg_body_to_model_def(&body, &pose, &top, &err) != EMG_OK) fail_msg("%s: %s", err.field, err.message);
    emg_model model;
    assert_int_equal(emg_model_init(&model, &top.model_def, &err), EMG_OK);
    emg_state s;
    emg_body_top_state(&top, &pose, &s);
    if (emg_nutation_eval(&model, &s, out, &err) != EMG_OK) fail_msg("%s: %s", err.field, err.message);
}

/* theta [rad] and theta' [rad/s] of the rotor's axis e3 from the world's Z. */
static void theta_of(dBodyID rotor, double *theta, double *theta_dot)
{
    const dReal *R = dBodyGetRotation(rotor), *w = dBodyGetAngularVel(rotor);
    double e3[3] = {R[2], R[6], R[10]};
    *theta = acos(e3[2]);
    *theta_dot = -(w[0] * e3[1] - w[1] * e3[0]) / sin(*theta);
}

/* The cubic Hermite on one step (values y0, y1, rates m0, m1, step h) at its turning point (m0 m1 < 0). */
static double hermite_extreme(double y0, double y1, double m0, double m1, double h)
{
    double b = h * m0, c = 3.0 * (y1 - y0) - h * (2.0 * m0 + m1), d = 2.0 * (y0 - y1) + h * (m0 + m1);
    double lo = 0.0, hi = 1.0;
    for (int i = 0; i < 80; ++i) {
        double s = 0.5 * (lo + hi), slope = b + s * (2.0 * c + 3.0 * d * s);
        if ((slope > 0.0) == (b > 0.0)) lo = s;
        else hi = s;
    }
    double s = 0.5 * (lo + hi);
    return y0 + s * (b + s * (c + s * d));
}

typedef struct gimbal_run {
    double err;                      /* rad: max |theta_ext - bound| */
    double signed_err[MAX_EXTREMES]; /* rad: theta_ext - bound, extreme by extreme */
    int extremes;
    emg_nutation truth, uncharged;
} gimbal_run;

static gimbal_run run_gimbal(double h)
{
    gimbal g;
    build(&g);
    gimbal_run r = {0};
    oracle_of(g.rotor, CHARGE, &r.truth);
    oracle_of(g.rotor, 0.0, &r.uncharged);
    double y0, m0, t = 0.0;
    theta_of(g.rotor, &y0, &m0);
    EMG_ASSERT_NEAR(y0, THETA0, 1e-15);
    emg_error err;
    long steps = lround(1.5 / h); /* about four nutation periods */
    for (long i = 0; i < steps; ++i) {
        if (emg_ode_apply(g.set, t, &err) != EMG_OK) fail_msg("apply: %s", err.message);
        dWorldStep(g.world, h);
        t += h;
        double y1, m1;
        theta_of(g.rotor, &y1, &m1);
        if (m0 * m1 < 0.0) {
            double bound = m0 > 0.0 ? r.truth.theta_max : r.truth.theta_min;
            double e = hermite_extreme(y0, y1, m0, m1, h) - bound;
            r.err = fmax(r.err, fabs(e));
            if (r.extremes < MAX_EXTREMES) r.signed_err[r.extremes] = e;
            ++r.extremes;
        }
        y0 = y1;
        m0 = m1;
    }
    emg_ode_gyros_destroy(g.set);
    dWorldDestroy(g.world);
    return r;
}

static void test_theta_bounds_reach_the_oracle(void **state)
{
    (void)state;
    const double h[4] = {1e-3, 5e-4, 2.5e-4, 1.25e-4}, c1 = 30.0, c2 = 1.0, A = 1.0;
    gimbal_run r[4];
    for (int i = 0; i < 4; ++i) {
        r[i] = run_gimbal(h[i]);
        printf("h = %g s: %d extremes, max |theta_ext - bound| = %.3e rad (oracle [%.12f, %.12f], period %.6f s)\n",
               h[i], r[i].extremes, r[i].err, r[i].truth.theta_min, r[i].truth.theta_max, r[i].truth.period);
        assert_true(r[i].extremes >= 6);
        assert_true(r[i].err <= c1 * h[i] + c2 * RING_EPS / A);
    }
    for (int i = 0; i + 1 < 4; ++i) {
        printf("order observed %.2f\n", log2(r[i].err / r[i + 1].err));
        assert_true(r[i + 1].err < r[i].err / 1.6);
    }
    double lorentz_shift = fmax(fabs(r[3].truth.theta_max - r[3].uncharged.theta_max),
                                fabs(r[3].truth.theta_min - r[3].uncharged.theta_min));
    /* Richardson: 2 e(h/2) - e(h) cancels the first-order error, extreme by extreme */
    double extrapolated = 0.0;
    assert_int_equal(r[2].extremes, r[3].extremes);
    for (int k = 0; k < r[3].extremes && k < MAX_EXTREMES; ++k)
        extrapolated = fmax(extrapolated, fabs(2.0 * r[3].signed_err[k] - r[2].signed_err[k]));
    printf("bounds without the charge differ by %.3e rad; extrapolated error %.3e rad\n", lorentz_shift, extrapolated);
    assert_true(lorentz_shift > 10.0 * extrapolated);
}

int main(void)
{
    dInitODE2(0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_theta_bounds_reach_the_oracle),
    };
    int failed = cmocka_run_group_tests(tests, NULL, NULL);
    dCloseODE();
    return failed;
}
