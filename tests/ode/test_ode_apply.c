/* emg_ode_apply reads each body where ODE keeps it, now: after other bodies
 * and joints were created and destroyed around an attached gyro, after
 * steps and after the user set its pose and velocities, the force and
 * torque it adds are the core's world-frame kernel (emg_apply_world) at the
 * state ODE's accessors return at that moment, bit for bit. And its
 * finiteness check: an inf or a NaN in any one of the position and
 * velocity components is refused (all or nothing: no accumulator touched),
 * while finite values so large that their sum overflows are accepted, as
 * any finite state is. */
#include "emg_test.h"
#include "ode_test_util.h"
#include "emgyro/ode.h"

/* The benchmark's kind of gyro: every term on, the weight by the world's gravity. */
static emg_model gyro_model(void)
{
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.3;
    d.mass = 1.0;
    d.com_offset = 0.1;
    d.gravity = 9.81;
    d.charge = 1000.0;
    d.charge_offset = 0.1;
    d.field_world[0] = 0.2;
    d.field_world[2] = 1.0;
    d.newtonian = EMG_NEWTONIAN_N;
    d.newtonian_N = 3.0;
    d.newtonian_dir_world[1] = 0.3;
    d.newtonian_dir_world[2] = -1.0;
    d.I1 = 1e-3;
    d.I3 = 2e-3;
    d.tau3 = 1e-3;
    emg_model m;
    emg_error err;
    assert_int_equal(emg_model_init(&m, &d, &err), EMG_OK);
    return m;
}

typedef struct rig {
    dWorldID world;
    emg_model model;
    emg_ode_gyros *set;
    dBodyID body[2];
} rig;

/* Two ball-jointed gyros attached to one set. */
static void rig_make(rig *r)
{
    emg_error err;
    r->world = dWorldCreate();
    dWorldSetGravity(r->world, 0, 0, -9.81);
    r->model = gyro_model();
    assert_int_equal(emg_ode_gyros_create(r->world, &r->set, &err), EMG_OK);
    for (int i = 0; i < 2; ++i) {
        emg_ode_build_def bd = emg_ode_build_def_default();
        bd.model = &r->model;
        const double euler[3] = {0.3 + i, 0.6, 0.1}, w[3] = {0.5, 0.2, 20.0};
        emg_state_from_euler(&bd.state0, 0.0, euler, w, NULL);
        bd.fixed_point_world[0] = 2.0 * i;
        dJointID joint;
        assert_int_equal(emg_ode_build_gyro(r->world, &bd, &r->body[i], &joint, &err), EMG_OK);
        emg_ode_attach_def ad = emg_ode_attach_def_default();
        ad.model = &r->model;
        ad.body = r->body[i];
        ad.fixed = 1;
        ad.fixed_point_world[0] = 2.0 * i;
        assert_int_equal(emg_ode_attach(r->set, &ad, NULL, &err), EMG_OK);
    }
}

static void rig_free(rig *r)
{
    emg_ode_gyros_destroy(r->set);
    dWorldDestroy(r->world);
}

static void clear_accumulators(const rig *r)
{
    for (int i = 0; i < 2; ++i) {
        dBodySetForce(r->body[i], 0, 0, 0);
        dBodySetTorque(r->body[i], 0, 0, 0);
    }
}

/* Apply, and check each body's accumulators against the kernel at the state its accessors give now. */
static void check_apply_reads_now(const rig *r)
{
    emg_error err;
    clear_accumulators(r);
    assert_int_equal(emg_ode_apply(r->set, 0.25, &err), EMG_OK);
    emg_apply_coeffs c;
    emg_apply_coeffs_init(&c, &r->model, 1, 0);
    for (int i = 0; i < 2; ++i) {
        const dReal *R = dBodyGetRotation(r->body[i]), *w = dBodyGetAngularVel(r->body[i]);
        const dReal *v = dBodyGetLinearVel(r->body[i]);
        const double z[3] = {R[2], R[6], R[10]}, w_world[3] = {w[0], w[1], w[2]}, v_world[3] = {v[0], v[1], v[2]};
        double f[3], tq[3];
        emg_apply_world(&c, z, w_world, v_world, f, tq);
        const dReal *fa = dBodyGetForce(r->body[i]), *ta = dBodyGetTorque(r->body[i]);
        for (int k = 0; k < 3; ++k) {
            assert_true(fa[k] == f[k]);
            assert_true(ta[k] == tq[k]);
        }
        assert_true(emg_vec3_norm(tq) > 1e-3); /* every term on: a real torque, not zeros on both sides */
    }
}

static void test_reads_the_current_state(void **unused)
{
    (void)unused;
    rig r;
    rig_make(&r);
    check_apply_reads_now(&r);
    /* the world's structure changes: bodies and joints come and go around the attached ones */
    dBodyID others[64];
    for (int round = 0; round < 3; ++round) {
        for (int k = 0; k < 64; ++k) {
            others[k] = dBodyCreate(r.world);
            dJointID j = dJointCreateBall(r.world, NULL);
            dJointAttach(j, others[k], NULL);
        }
        for (int k = 0; k < 64; k += 2) dBodyDestroy(others[k]);
        assert_int_equal(emg_ode_apply(r.set, 0.0, NULL), EMG_OK);
        dWorldStep(r.world, 1e-3);
        check_apply_reads_now(&r);
    }
    /* the user moves the bodies */
    const dQuaternion q = {0.8, 0.2, -0.4, 0.4};
    dBodySetQuaternion(r.body[0], q);
    dBodySetPosition(r.body[0], 0.3, -0.2, 0.1);
    dBodySetAngularVel(r.body[0], -3.0, 1.5, 12.0);
    dBodySetLinearVel(r.body[0], 0.4, 0.1, -0.2);
    dBodySetAngularVel(r.body[1], 2.0, -0.5, -7.0);
    check_apply_reads_now(&r);
    rig_free(&r);
}

/* Set one component of the position (which), angular velocity or linear velocity of body 1. */
static void set_component(dBodyID body, int which, int k, double value)
{
    const dReal *src = which == 0 ? dBodyGetPosition(body)
        : which == 1              ? dBodyGetAngularVel(body)
                                  : dBodyGetLinearVel(body);
    double x[3] = {src[0], src[1], src[2]};
    x[k] = value;
    if (which == 0) dBodySetPosition(body, x[0], x[1], x[2]);
    if (which == 1) dBodySetAngularVel(body, x[0], x[1], x[2]);
    if (which == 2) dBodySetLinearVel(body, x[0], x[1], x[2]);
}

static void test_finiteness_check(void **unused)
{
    (void)unused;
    const double bad[3] = {INFINITY, -INFINITY, NAN};
    for (int which = 0; which < 3; ++which)
        for (int k = 0; k < 3; ++k)
            for (int b = 0; b < 3; ++b) {
                rig r;
                rig_make(&r);
                dBodySetForce(r.body[0], 1.0, 2.0, 3.0);
                dBodySetTorque(r.body[0], 4.0, 5.0, 6.0);
                set_component(r.body[1], which, k, bad[b]);
                emg_error err;
                assert_int_equal(emg_ode_apply(r.set, 0.0, &err), EMG_ERR_NONFINITE);
                assert_string_equal(err.field, "gyros[1]");
                const dReal *f = dBodyGetForce(r.body[0]), *t = dBodyGetTorque(r.body[0]);
                assert_true(f[0] == 1.0 && f[1] == 2.0 && f[2] == 3.0 && t[0] == 4.0 && t[1] == 5.0 && t[2] == 6.0);
                rig_free(&r);
            }
    /* finite, but the sum of the values overflows: accepted */
    rig r;
    rig_make(&r);
    dBodySetPosition(r.body[1], 1.5e308, 1.5e308, 0.0);
    dBodySetLinearVel(r.body[1], -1e308, -1e308, -1e308);
    emg_error err;
    assert_int_equal(emg_ode_apply(r.set, 0.0, &err), EMG_OK);
    rig_free(&r);
}

/* A body the program disabled (dBodyDisable) is not stepped by ODE, which
 * then leaves its accumulators alone: apply adds nothing to it, so a body
 * enabled again after 30 steps starts with no load from the steps it sat
 * out (before: 30 steps' forces and torques piled up, pushed all at once by
 * the first step after it woke), and the enabled gyro beside it is loaded as
 * usual. */
static void test_disabled_body_gets_no_load(void **unused)
{
    (void)unused;
    rig r;
    rig_make(&r);
    clear_accumulators(&r);
    dBodyDisable(r.body[0]);
    for (int k = 0; k < 30; ++k) {
        assert_int_equal(emg_ode_apply(r.set, k * 1e-3, NULL), EMG_OK);
        dWorldStep(r.world, 1e-3);
    }
    const dReal *f = dBodyGetForce(r.body[0]), *tq = dBodyGetTorque(r.body[0]);
    for (int k = 0; k < 3; ++k) {
        assert_true(f[k] == 0.0);
        assert_true(tq[k] == 0.0);
    }
    dBodyEnable(r.body[0]);
    check_apply_reads_now(&r);
    rig_free(&r);
}

int main(void)
{
    dInitODE2(0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reads_the_current_state),
        cmocka_unit_test(test_finiteness_check),
        cmocka_unit_test(test_disabled_body_gets_no_load),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    dCloseODE();
    return rc;
}
