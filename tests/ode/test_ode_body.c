/* The ODE adapter's any-body path (emg_ode_attach_body) against independent truth: after emg_ode_apply, the
 * force and torque ODE holds (dBodyGetForce / dBodyGetTorque) equal the loads worked out here from ODE's own
 * rotation matrix, velocities and dMass (not from emg_body), to 1e-12: demo_buggy's chassis (a box) and a wheel
 * on their hinge2 joints, an asymmetric body with its inertia turned in its body frame, a Y-up world. Energy:
 * test_ode_body_energy.c; refusals: test_ode_body_refusals.c. */
#include "emg_test.h"
#include "emgyro/emgyro.h"
#include "emgyro/ode.h"

/* The user's part of a def: charge Q at (0.2, -0.1, 0.05), B, a Newtonian centre, damping, a constant couple. */
static void add_user_fields(emg_body_def *d, int with_couple)
{
    d->charge = 1.5;
    d->charge_body[0] = 0.2;
    d->charge_body[1] = -0.1;
    d->charge_body[2] = 0.05;
    d->field_world[0] = 0.3;
    d->field_world[1] = -0.4;
    d->field_world[2] = 1.1;
    d->newtonian_lambda = 2.0;
    d->newtonian_centre_world[0] = 3.0;
    d->newtonian_centre_world[1] = -1.0;
    d->newtonian_centre_world[2] = 4.0;
    d->damping[0] = 0.01;
    d->damping[1] = 0.02;
    d->damping[2] = 0.03;
    if (with_couple) {
        d->torque_principal[0] = 0.004;
        d->torque_principal[1] = -0.005;
        d->torque_principal[2] = 0.006;
    }
}

/* The loads by hand from ODE's state: R = dBodyGetRotation, r = R charge_body, v_Q = v + w x r,
 * F = Q v_Q x B at the charge, its moment r x F about G (the origin); Newtonian 3 lambda / D^3 (n x I n) with
 * I = R I_ode R^T from dMass; damping -sum c_i (w . a_i) a_i and the couple sum tau_i a_i, a_i = R axes_body's
 * column i (the principal axis the def's index i names). */
static void loads_by_hand(dBodyID b, const emg_body_def *d, const double axes_body[9], double f[3], double c[3])
{
    const dReal *R = dBodyGetRotation(b), *p = dBodyGetPosition(b), *v = dBodyGetLinearVel(b);
    const dReal *w = dBodyGetAngularVel(b);
    double Rm[9], r[3], a[9];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) Rm[3 * i + j] = (double)R[4 * i + j];
    for (int i = 0; i < 3; ++i) {
        r[i] = 0.0;
        for (int k = 0; k < 3; ++k) r[i] += Rm[3 * i + k] * d->charge_body[k];
        for (int j = 0; j < 3; ++j) {
            a[3 * i + j] = 0.0;
            for (int k = 0; k < 3; ++k) a[3 * i + j] += Rm[3 * i + k] * axes_body[3 * k + j];
        }
    }
    const double ww[3] = {w[0], w[1], w[2]};
    double wxr[3], vq[3], fl[3];
    emg_vec3_cross(ww, r, wxr);
    for (int i = 0; i < 3; ++i) vq[i] = (double)v[i] + wxr[i];
    emg_vec3_cross(vq, d->field_world, fl);
    for (int i = 0; i < 3; ++i) f[i] = d->charge * fl[i];
    emg_vec3_cross(r, f, c);
    dMass m;
    dBodyGetMass(b, &m);
    double n[3], iw[9], in[3], nxin[3];
    for (int i = 0; i < 3; ++i) n[i] = d->newtonian_centre_world[i] - (double)p[i];
    const double dist = emg_vec3_norm(n);
    for (int i = 0; i < 3; ++i) n[i] /= dist;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            iw[3 * i + j] = 0.0;
            for (int k = 0; k < 3; ++k)
                for (int l = 0; l < 3; ++l) iw[3 * i + j] += Rm[3 * i + k] * (double)m.I[4 * k + l] * Rm[3 * j + l];
        }
    for (int i = 0; i < 3; ++i) in[i] = iw[3 * i] * n[0] + iw[3 * i + 1] * n[1] + iw[3 * i + 2] * n[2];
    emg_vec3_cross(n, in, nxin);
    for (int i = 0; i < 3; ++i) c[i] += 3.0 * d->newtonian_lambda / (dist * dist * dist) * nxin[i];
    for (int k = 0; k < 3; ++k) {
        const double ak[3] = {a[k], a[3 + k], a[6 + k]};
        const double wk = emg_vec3_dot(ww, ak);
        for (int i = 0; i < 3; ++i) c[i] += (-d->damping[k] * wk + d->torque_principal[k]) * ak[i];
    }
}

/* Apply, then ODE's accumulators against the loads by hand plus what was there before (`before`: force,
 * torque), to tol. */
static void check_accumulators(dBodyID b, const emg_body_def *d, const double axes_body[9], const double before[6],
                               double tol)
{
    double f[3], c[3];
    loads_by_hand(b, d, axes_body, f, c);
    const dReal *fa = dBodyGetForce(b), *ta = dBodyGetTorque(b);
    for (int i = 0; i < 3; ++i) {
        EMG_ASSERT_NEAR((double)fa[i], before[i] + f[i], tol);
        EMG_ASSERT_NEAR((double)ta[i], before[3 + i] + c[i], tol);
    }
}

static const double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};

static void set_velocities(dBodyID b, double s)
{
    dBodySetLinearVel(b, 0.3 * s, -0.2 * s, 0.1 * s);
    dBodySetAngularVel(b, 0.5 * s, 1.2 * s, -0.7 * s);
}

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

/* demo_buggy: a chassis box (0.7 x 0.5 x 0.2, mass 1) and three spheres (radius 0.18, mass 0.2) on hinge2
 * joints, gravity (0, 0, -0.5). The chassis (diag inertia: axes the body axes) and the front wheel (three equal
 * moments) charged; 20 steps of apply + dWorldStep, then one apply against the loads by hand, with a user force
 * already in the accumulators. */
static void test_demo_buggy(void **unused)
{
    (void)unused;
    dWorldID world = dWorldCreate();
    dWorldSetGravity(world, 0, 0, -0.5);
    dBodyID chassis = dBodyCreate(world), wheel[3];
    dMass m;
    dBodySetPosition(chassis, 0, 0, 0.5);
    dMassSetBox(&m, 1, 0.7, 0.5, 0.2);
    dMassAdjust(&m, 1);
    dBodySetMass(chassis, &m);
    set_velocities(chassis, 1.0);
    dQuaternion q;
    dQFromAxisAndAngle(q, 1, 0, 0, M_PI * 0.5);
    const double wx[3] = {0.35, -0.35, -0.35}, wy[3] = {0, 0.25, -0.25};
    for (int i = 0; i < 3; ++i) {
        wheel[i] = dBodyCreate(world);
        dBodySetQuaternion(wheel[i], q);
        dMassSetSphere(&m, 1, 0.18);
        dMassAdjust(&m, 0.2);
        dBodySetMass(wheel[i], &m);
        dBodySetPosition(wheel[i], wx[i], wy[i], 0.4);
        dJointID j = dJointCreateHinge2(world, 0);
        dJointAttach(j, chassis, wheel[i]);
        dJointSetHinge2Anchor(j, wx[i], wy[i], 0.4);
        const dReal axis1[3] = {0, 0, 1}, axis2[3] = {0, 1, 0};
        dJointSetHinge2Axes(j, axis1, axis2);
    }
    dBodySetAngularVel(wheel[0], 0.0, 8.0, 0.0);
    emg_ode_gyros *set;
    emg_error err;
    assert_int_equal(emg_ode_gyros_create(world, &set, &err), EMG_OK);
    emg_body_def dc = def_of(chassis), dw = def_of(wheel[0]);
    const double g_buggy[3] = {0, 0, -0.5};
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(dc.gravity_world[i], g_buggy[i], 0.0);
    EMG_ASSERT_NEAR(dc.mass, 1.0, 1e-15);
    /* the box's moments m/12 (b^2 + c^2, ...) in its own axes */
    EMG_ASSERT_NEAR(dc.principal_moments[0], (0.25 + 0.04) / 12.0, 1e-15);
    EMG_ASSERT_NEAR(dc.principal_moments[1], (0.49 + 0.04) / 12.0, 1e-15);
    EMG_ASSERT_NEAR(dc.principal_moments[2], (0.49 + 0.25) / 12.0, 1e-15);
    add_user_fields(&dc, 1);
    add_user_fields(&dw, 0);
    assert_int_equal(attach(set, chassis, &dc), 0);
    assert_int_equal(attach(set, wheel[0], &dw), 1);
    assert_int_equal(emg_ode_body_count(set), 2);
    for (int s = 0; s < 20; ++s) {
        assert_int_equal(emg_ode_apply(set, 0.01 * s, &err), EMG_OK);
        dWorldStep(world, 0.01);
    }
    dBodyAddForce(chassis, 0.5, -0.25, 2.0);
    dBodyAddTorque(chassis, -0.125, 0.0625, 1.0);
    /* what apply will add, read without adding: the loads by hand */
    emg_body_loads read;
    double f_hand[3], c_hand[3];
    assert_int_equal(emg_ode_body_loads(set, 0, 0.2, &read, &err), EMG_OK);
    loads_by_hand(chassis, &dc, identity, f_hand, c_hand);
    for (int i = 0; i < 3; ++i) {
        EMG_ASSERT_NEAR(read.force_world[i], f_hand[i], 1e-12);
        EMG_ASSERT_NEAR(read.couple_world[i], c_hand[i], 1e-12);
        EMG_ASSERT_NEAR(read.com_world[i], (double)dBodyGetPosition(chassis)[i], 0.0);
    }
    EMG_ASSERT_NEAR((double)dBodyGetForce(chassis)[0], 0.5, 0.0); /* not added */
    assert_int_equal(emg_ode_apply(set, 0.2, &err), EMG_OK);
    const double user[6] = {0.5, -0.25, 2.0, -0.125, 0.0625, 1.0}, none[6] = {0};
    check_accumulators(chassis, &dc, identity, user, 1e-12);
    check_accumulators(wheel[0], &dw, identity, none, 1e-12); /* a sphere: damping the same along any axes */
    /* a detached body gets nothing from the next apply */
    dWorldStep(world, 0.01);
    assert_int_equal(emg_ode_detach_body(set, 0, &err), EMG_OK);
    assert_int_equal(emg_ode_detach_body(set, 0, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "index");
    assert_int_equal(emg_ode_body_loads(set, 0, 0.2, &read, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "index");
    assert_non_null(strstr(err.message, "emg_ode_body_loads: bodies[0]: index 0 is not attached"));
    assert_int_equal(emg_ode_body_loads(set, 2, 0.2, &read, &err), EMG_ERR_INVALID);
    assert_int_equal(emg_ode_body_loads(NULL, 0, 0.2, &read, &err), EMG_ERR_INVALID);
    assert_int_equal(emg_ode_apply(set, 0.21, &err), EMG_OK);
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR((double)dBodyGetForce(chassis)[i], 0.0, 0.0);
    emg_ode_gyros_destroy(set);
    dWorldDestroy(world);
}

/* An asymmetric box whose mass is turned in its body frame (dMassRotate by Rm): the def's principal axes are
 * Rm's columns in some order; the body itself turned and moving; standard gravity with the body's gravity mode
 * on, and then a Y-up world (gravity (0, -9.81, 0)) on a ball joint. */
static void check_turned_body(double gx, double gy, double gz, int on_joint)
{
    dWorldID world = dWorldCreate();
    dWorldSetGravity(world, gx, gy, gz);
    dBodyID b = dBodyCreate(world);
    dMass m;
    dMassSetBoxTotal(&m, 2.5, 0.9, 0.4, 0.2);
    dMatrix3 Rm;
    dRFromEulerAngles(Rm, 0.3, -0.7, 1.1);
    dMassRotate(&m, Rm);
    dBodySetMass(b, &m);
    dBodySetPosition(b, 0.4, 0.6, -0.2);
    dQuaternion qb = {0.8, 0.2, -0.4, 0.3};
    dNormalize4(qb);
    dBodySetQuaternion(b, qb);
    set_velocities(b, 2.0);
    if (on_joint) {
        dJointID j = dJointCreateBall(world, 0);
        dJointAttach(j, b, 0);
        dJointSetBallAnchor(j, 0.4, 0.9, -0.2);
    }
    emg_ode_gyros *set;
    emg_error err;
    assert_int_equal(emg_ode_gyros_create(world, &set, &err), EMG_OK);
    emg_body_def d = def_of(b);
    const double g[3] = {gx, gy, gz};
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(d.gravity_world[i], g[i], 0.0);
    assert_int_equal(d.engine_applies_weight, 1);
    /* the moments m/12 (b^2 + c^2, ...) of the box, matched to Rm's columns */
    const double box[3] = {2.5 / 12.0 * (0.16 + 0.04), 2.5 / 12.0 * (0.81 + 0.04), 2.5 / 12.0 * (0.81 + 0.16)};
    double axes[9];
    for (int i = 0; i < 3; ++i) {
        int k = -1;
        for (int c = 0; c < 3; ++c)
            if (fabs(d.principal_moments[i] - box[c]) <= 1e-14) k = c;
        assert_true(k >= 0);
        for (int r = 0; r < 3; ++r) axes[3 * r + i] = (double)Rm[4 * r + k];
    }
    add_user_fields(&d, 0);
    attach(set, b, &d);
    for (int s = 0; s < 5; ++s) {
        assert_int_equal(emg_ode_apply(set, 0.01 * s, &err), EMG_OK);
        dWorldStep(world, 0.01);
    }
    assert_int_equal(emg_ode_apply(set, 0.05, &err), EMG_OK);
    const double none[6] = {0};
    check_accumulators(b, &d, axes, none, 1e-12);
    emg_ode_gyros_destroy(set);
    dWorldDestroy(world);
}

static void test_turned_asymmetric_body(void **unused)
{
    (void)unused;
    check_turned_body(0.0, 0.0, -9.81, 0);
}

static void test_y_up_world(void **unused)
{
    (void)unused;
    check_turned_body(0.0, -9.81, 0.0, 1);
}

int main(void)
{
    dInitODE2(0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_demo_buggy),
        cmocka_unit_test(test_turned_asymmetric_body),
        cmocka_unit_test(test_y_up_world),
    };
    const int failed = cmocka_run_group_tests(tests, NULL, NULL);
    dCloseODE();
    return failed;
}
