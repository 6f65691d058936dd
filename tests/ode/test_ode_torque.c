/* One step, torque for torque: after emg_ode_apply, ODE's accumulated force
 * and torque on the body (dBodyGetForce, dBodyGetTorque), taken about the
 * fixed point O, equal the core's torque about O (emg_torque_terms at the
 * state the body was built from), less the weight (which the world's
 * gravity applies inside the step), to 1e-12 relative; each term alone and
 * all together; with EMG_ODE_WEIGHT_FORCE the weight is in the accumulators
 * too. Also the adapter's refusals (NULL body, invalid model, mismatched
 * mass, world gravity, gyroscopic mode off, non-finite bodies). */
#include "emg_test.h"
#include "ode_test_util.h"
#include "emgyro/ode.h"

#define REL_TOL 1e-12

/* A user perturbation depending on t, w and the orientation: adds
 * scale * (sin t, w_z / 10, gamma_1) [N m, body]. */
static void perturb_fn(const emg_model *model, const emg_state *state, double out_body[3], void *ctx)
{
    (void)model;
    double scale = *(const double *)ctx;
    double gamma[3];
    emg_state_gamma(state, gamma);
    out_body[0] += scale * sin(state->t);
    out_body[1] += scale * state->w_body[2] / 10.0;
    out_body[2] += scale * gamma[0];
}

static double k_perturb_scale = 0.37;

/* A general model: oblique field, Newtonian centre off the Z axis, damping, perturbation. */
static emg_model_def full_def(void)
{
    emg_model_def d = emg_model_def_default();
    d.A = 1.2;
    d.C = 1.7;
    d.mass = 1.3;
    d.com_offset = 0.25;
    d.gravity = 9.81;
    d.charge = 40.0;
    d.charge_offset = 0.35;
    d.field_world[0] = 0.3;
    d.field_world[1] = -0.2;
    d.field_world[2] = 0.9;
    d.newtonian = EMG_NEWTONIAN_N;
    d.newtonian_N = 7.5;
    d.newtonian_dir_world[0] = 0.2;
    d.newtonian_dir_world[1] = 0.1;
    d.newtonian_dir_world[2] = -1.0;
    d.I1 = 0.07;
    d.I3 = 0.03;
    d.tau3 = 0.4;
    d.perturb = perturb_fn;
    d.perturb_ctx = &k_perturb_scale;
    return d;
}

/* Keep only the terms in `terms` (the others zeroed in the def). */
static emg_model_def only_terms(unsigned terms)
{
    emg_model_def d = full_def();
    if (!(terms & EMG_TERM_GRAVITY)) d.gravity = 0.0;
    if (!(terms & EMG_TERM_NEWTONIAN)) d.newtonian = EMG_NEWTONIAN_NONE;
    if (!(terms & EMG_TERM_LORENTZ)) d.charge = 0.0;
    if (!(terms & EMG_TERM_DISSIPATIVE)) d.I1 = d.I3 = d.tau3 = 0.0;
    if (!(terms & EMG_TERM_PERTURB)) d.perturb = NULL;
    return d;
}

static emg_state general_state(double t)
{
    emg_state s;
    const double euler[3] = {0.4, 0.9, -1.1}, w[3] = {0.6, -0.45, 18.0};
    assert_int_equal(emg_state_from_euler(&s, t, euler, w, NULL), EMG_OK);
    return s;
}

static const double k_O[3] = {0.5, -1.5, 2.0};

/* Build, attach and apply one gyro; return ODE's torque about O in body
 * axes and the core's torque (terms `expect_terms`) at the built state. */
static void apply_one(const emg_model *model, emg_ode_weight weight, unsigned expect_terms, double ode_about_o_body[3],
                      double core_body[3])
{
    const double t = 0.8;
    dWorldID world = dWorldCreate();
    dWorldSetGravity(world, 0, 0, -model->def.gravity);
    emg_error err;
    emg_error_clear(&err);
    emg_ode_gyros *set = NULL;
    assert_int_equal(emg_ode_gyros_create(world, &set, &err), EMG_OK);
    emg_ode_build_def bd = emg_ode_build_def_default();
    bd.model = model;
    bd.state0 = general_state(t);
    memcpy(bd.fixed_point_world, k_O, sizeof k_O);
    dBodyID body;
    dJointID joint;
    if (emg_ode_build_gyro(world, &bd, &body, &joint, &err) != EMG_OK) fail_msg("build: %s", err.message);
    emg_ode_attach_def ad = emg_ode_attach_def_default();
    ad.model = model;
    ad.body = body;
    memcpy(ad.fixed_point_world, k_O, sizeof k_O);
    ad.weight = weight;
    int idx = -1;
    if (emg_ode_attach(set, &ad, &idx, &err) != EMG_OK) fail_msg("attach: %s", err.message);
    const dReal *f0 = dBodyGetForce(body), *t0 = dBodyGetTorque(body);
    for (int i = 0; i < 3; ++i) {
        assert_true(f0[i] == 0.0);
        assert_true(t0[i] == 0.0);
    }
    assert_int_equal(emg_ode_apply(set, t, &err), EMG_OK);
    const dReal *f = dBodyGetForce(body), *tq = dBodyGetTorque(body), *p = dBodyGetPosition(body);
    double r[3] = {p[0] - k_O[0], p[1] - k_O[1], p[2] - k_O[2]}, fw[3] = {f[0], f[1], f[2]}, rxf[3];
    emg_vec3_cross(r, fw, rxf);
    double about_o_world[3] = {tq[0] + rxf[0], tq[1] + rxf[1], tq[2] + rxf[2]};
    emg_quat_rotate_inv(bd.state0.q, about_o_world, ode_about_o_body);
    emg_torque_terms(model, &bd.state0, expect_terms, core_body);
    /* the adapter's own account of the torque it stands for: the core's, at the body's state */
    double diag[3], full[3];
    assert_int_equal(emg_ode_model_torque(set, idx, t, EMG_TERM_ALL, diag, &err), EMG_OK);
    emg_torque_terms(model, &bd.state0, EMG_TERM_ALL, full);
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(diag[i], full[i], 1e-13 * (1.0 + emg_vec3_norm(full)));
    assert_int_equal(emg_ode_model_torque(set, idx + 1, t, EMG_TERM_ALL, diag, &err), EMG_ERR_INVALID);
    emg_ode_gyros_destroy(set);
    dWorldDestroy(world);
}

static void assert_rel(const double got[3], const double want[3], const char *what)
{
    double d[3] = {got[0] - want[0], got[1] - want[1], got[2] - want[2]};
    double n = emg_vec3_norm(want);
    printf("%s: core |M| = %.17g N m, |ODE - core| = %.3g\n", what, n, emg_vec3_norm(d));
    if (!(n > 0.0)) fail_msg("%s: the expected torque is zero, the test would not test anything", what);
    if (!(emg_vec3_norm(d) <= REL_TOL * n))
        fail_msg("%s: ODE about O (%.17g, %.17g, %.17g) != core (%.17g, %.17g, %.17g), rel diff %.3g", what, got[0],
                 got[1], got[2], want[0], want[1], want[2], emg_vec3_norm(d) / n);
}

static void check_terms(unsigned terms, const char *what)
{
    emg_model_def d = only_terms(terms);
    emg_model m;
    assert_int_equal(emg_model_init(&m, &d, NULL), EMG_OK);
    double got[3], want[3];
    /* weight through the world's gravity: not in the accumulators */
    apply_one(&m, EMG_ODE_WEIGHT_WORLD_GRAVITY, terms & ~(unsigned)EMG_TERM_GRAVITY, got, want);
    if (terms != EMG_TERM_GRAVITY) {
        assert_rel(got, want, what);
    } else {
        /* nothing may be in the accumulators but the zero of every other term */
        assert_true(emg_vec3_norm(got) == 0.0);
    }
    /* weight as a force: in the accumulators */
    apply_one(&m, EMG_ODE_WEIGHT_FORCE, terms, got, want);
    assert_rel(got, want, what);
}

static void test_gravity_alone(void **u)
{
    (void)u;
    check_terms(EMG_TERM_GRAVITY, "weight");
}
static void test_newtonian_alone(void **u)
{
    (void)u;
    check_terms(EMG_TERM_NEWTONIAN, "newtonian");
}
static void test_lorentz_alone(void **u)
{
    (void)u;
    check_terms(EMG_TERM_LORENTZ, "lorentz");
}
static void test_dissipative_alone(void **u)
{
    (void)u;
    check_terms(EMG_TERM_DISSIPATIVE, "dissipative");
}
static void test_perturb_alone(void **u)
{
    (void)u;
    check_terms(EMG_TERM_PERTURB, "perturb");
}
static void test_all_terms(void **u)
{
    (void)u;
    check_terms(EMG_TERM_ALL, "all");
}

/* The Lorentz force itself (not only its moment): F = Q (v_Q x B) with v_Q
 * = w x r_Q for a body at rest at O, and the Lorentz torque does no work. */
static void test_lorentz_force_and_work(void **u)
{
    (void)u;
    emg_model_def d = only_terms(EMG_TERM_LORENTZ);
    emg_model m;
    assert_int_equal(emg_model_init(&m, &d, NULL), EMG_OK);
    dWorldID world = dWorldCreate();
    dWorldSetGravity(world, 0, 0, 0);
    emg_ode_gyros *set = NULL;
    assert_int_equal(emg_ode_gyros_create(world, &set, NULL), EMG_OK);
    emg_ode_build_def bd = emg_ode_build_def_default();
    bd.model = &m;
    bd.state0 = general_state(0.0);
    dBodyID body;
    dJointID joint;
    assert_int_equal(emg_ode_build_gyro(world, &bd, &body, &joint, NULL), EMG_OK);
    emg_ode_attach_def ad = emg_ode_attach_def_default();
    ad.model = &m;
    ad.body = body;
    assert_int_equal(emg_ode_attach(set, &ad, NULL, NULL), EMG_OK);
    assert_int_equal(emg_ode_apply(set, 0.0, NULL), EMG_OK);
    /* hand computation: r_Q = R (0,0,l), v = w_world x r_Q, F = Q v x B */
    double rq_body[3] = {0, 0, d.charge_offset}, rq[3], ww[3], v[3], F[3];
    emg_quat_rotate(bd.state0.q, rq_body, rq);
    emg_quat_rotate(bd.state0.q, bd.state0.w_body, ww);
    emg_vec3_cross(ww, rq, v);
    emg_vec3_cross(v, d.field_world, F);
    for (int i = 0; i < 3; ++i) F[i] *= d.charge;
    const dReal *f = dBodyGetForce(body);
    double fg[3] = {f[0], f[1], f[2]};
    EMG_ASSERT_NEAR(ode_test_dist3(fg, F), 0.0, REL_TOL * emg_vec3_norm(F));
    double mq[3];
    emg_vec3_cross(rq, F, mq);
    EMG_ASSERT_NEAR(emg_vec3_dot(mq, ww), 0.0, REL_TOL * emg_vec3_norm(mq) * emg_vec3_norm(ww));
    emg_ode_gyros_destroy(set);
    dWorldDestroy(world);
}

/* A free body: the Newtonian couple about the centre of mass uses the
 * inertia about it, N c x (I_cm c) (hand formula). */
static void test_free_body_newtonian(void **u)
{
    (void)u;
    emg_model_def d = only_terms(EMG_TERM_NEWTONIAN);
    emg_model m;
    assert_int_equal(emg_model_init(&m, &d, NULL), EMG_OK);
    dWorldID world = dWorldCreate();
    dWorldSetGravity(world, 0, 0, 0);
    emg_ode_gyros *set = NULL;
    assert_int_equal(emg_ode_gyros_create(world, &set, NULL), EMG_OK);
    emg_ode_build_def bd = emg_ode_build_def_default();
    bd.model = &m;
    bd.state0 = general_state(0.0);
    bd.fixed = 0;
    dBodyID body;
    assert_int_equal(emg_ode_build_gyro(world, &bd, &body, NULL, NULL), EMG_OK);
    assert_int_equal(dBodyGetNumJoints(body), 0);
    emg_ode_attach_def ad = emg_ode_attach_def_default();
    ad.model = &m;
    ad.body = body;
    ad.fixed = 0;
    assert_int_equal(emg_ode_attach(set, &ad, NULL, NULL), EMG_OK);
    assert_int_equal(emg_ode_apply(set, 0.0, NULL), EMG_OK);
    double c[3], icm[3], want_body[3], got_body[3];
    emg_quat_rotate_inv(bd.state0.q, m.newtonian_dir_world, c);
    double a_cm = d.A - d.mass * d.com_offset * d.com_offset;
    icm[0] = a_cm * c[0];
    icm[1] = a_cm * c[1];
    icm[2] = d.C * c[2];
    emg_vec3_cross(c, icm, want_body);
    for (int i = 0; i < 3; ++i) want_body[i] *= m.N;
    const dReal *tq = dBodyGetTorque(body), *f = dBodyGetForce(body);
    double tw[3] = {tq[0], tq[1], tq[2]};
    emg_quat_rotate_inv(bd.state0.q, tw, got_body);
    assert_true(f[0] == 0.0 && f[1] == 0.0 && f[2] == 0.0);
    assert_rel(got_body, want_body, "free newtonian");
    emg_ode_gyros_destroy(set);
    dWorldDestroy(world);
}

/* Refusals: each names the field. */
static void test_refusals(void **u)
{
    (void)u;
    assert_int_equal(emg_ode_check_build(NULL), EMG_OK); /* this build links double-precision ODE */
    emg_model_def d = full_def();
    emg_model m;
    assert_int_equal(emg_model_init(&m, &d, NULL), EMG_OK);
    dWorldID world = dWorldCreate();
    dWorldSetGravity(world, 0, 0, -9.81);
    emg_error err;
    emg_ode_gyros *set = NULL;
    assert_int_equal(emg_ode_gyros_create(NULL, &set, &err), EMG_ERR_INVALID);
    assert_null(set);
    assert_int_equal(emg_ode_gyros_create(world, &set, &err), EMG_OK);
    emg_ode_build_def bd = emg_ode_build_def_default();
    bd.model = &m;
    bd.state0 = general_state(0.0);
    dBodyID body;
    dJointID joint;
    assert_int_equal(emg_ode_build_gyro(world, &bd, &body, &joint, &err), EMG_OK);
    emg_ode_attach_def ad = emg_ode_attach_def_default();
    ad.model = &m;
    /* NULL body */
    assert_int_equal(emg_ode_attach(set, &ad, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "body");
    /* invalid model (A < 0 written into a copy behind the validator's back) */
    emg_model bad = m;
    bad.def.A = -1.0;
    ad.body = body;
    ad.model = &bad;
    assert_int_equal(emg_ode_attach(set, &ad, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "model.A");
    bd.model = &bad;
    dBodyID b2 = NULL;
    assert_int_equal(emg_ode_build_gyro(world, &bd, &b2, &joint, &err), EMG_ERR_INVALID);
    assert_null(b2);
    assert_string_equal(err.field, "model.A");
    bd.model = &m;
    /* a model whose mass differs from the body's */
    emg_model_def d2 = d;
    d2.mass = 1.1;
    emg_model m2;
    assert_int_equal(emg_model_init(&m2, &d2, NULL), EMG_OK);
    ad.model = &m2;
    assert_int_equal(emg_ode_attach(set, &ad, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "body.mass");
    d2 = d;
    d2.C = 1.6;
    assert_int_equal(emg_model_init(&m2, &d2, NULL), EMG_OK);
    assert_int_equal(emg_ode_attach(set, &ad, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "body.inertia");
    /* world gravity not (0,0,-g) */
    ad.model = &m;
    dWorldSetGravity(world, 0, 0, -9.8);
    assert_int_equal(emg_ode_attach(set, &ad, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "world.gravity");
    ad.weight = EMG_ODE_WEIGHT_FORCE; /* any world gravity is fine then */
    int idx = -1;
    assert_int_equal(emg_ode_attach(set, &ad, &idx, &err), EMG_OK);
    assert_int_equal(dBodyGetGravityMode(body), 0);
    assert_int_equal(emg_ode_attach(set, &ad, NULL, &err), EMG_ERR_INVALID); /* twice */
    assert_int_equal(emg_ode_detach(set, idx, &err), EMG_OK);
    assert_int_equal(dBodyGetGravityMode(body), 1); /* restored */
    assert_int_equal(emg_ode_detach(set, idx, &err), EMG_ERR_INVALID);
    assert_int_equal(emg_ode_gyro_count(set), 0);
    ad.weight = (emg_ode_weight)7;
    assert_int_equal(emg_ode_attach(set, &ad, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "weight");
    /* gyroscopic mode off */
    dWorldSetGravity(world, 0, 0, -9.81);
    ad.weight = EMG_ODE_WEIGHT_WORLD_GRAVITY;
    dBodySetGyroscopicMode(body, 0);
    assert_int_equal(emg_ode_attach(set, &ad, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "body.gyroscopic_mode");
    dBodySetGyroscopicMode(body, 1);
    /* the world's gravity changed after attach: apply refuses, adds nothing */
    assert_int_equal(emg_ode_attach(set, &ad, &idx, &err), EMG_OK);
    assert_int_equal(idx, 1 << 24); /* the detached slot is reused, at its next generation */
    dWorldSetGravity(world, 0, 0, -1.0);
    assert_int_equal(emg_ode_apply(set, 0.0, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "world.gravity");
    dWorldSetGravity(world, 0, 0, -9.81);
    /* a second, healthy gyro and a non-finite first one: all or nothing */
    bd.fixed_point_world[0] = 3.0;
    dBodyID body2;
    assert_int_equal(emg_ode_build_gyro(world, &bd, &body2, &joint, &err), EMG_OK);
    ad.body = body2;
    int idx2 = -1;
    assert_int_equal(emg_ode_attach(set, &ad, &idx2, &err), EMG_OK);
    assert_int_equal(idx2, 1);
    dBodySetAngularVel(body, NAN, 0, 0);
    assert_int_equal(emg_ode_apply(set, 0.0, &err), EMG_ERR_NONFINITE);
    const dReal *f2 = dBodyGetForce(body2), *t2 = dBodyGetTorque(body2);
    assert_true(f2[0] == 0.0 && f2[1] == 0.0 && f2[2] == 0.0 && t2[0] == 0.0 && t2[1] == 0.0 && t2[2] == 0.0);
    /* and the other way round: a healthy first gyro keeps the accumulators it had, exactly */
    dBodySetAngularVel(body, 0.5, -0.25, 20.0);
    dBodySetAngularVel(body2, 0, NAN, 0);
    dBodySetForce(body, 1.0, 2.0, 3.0);
    dBodySetTorque(body, 4.0, 5.0, 6.0);
    assert_int_equal(emg_ode_apply(set, 0.0, &err), EMG_ERR_NONFINITE);
    assert_string_equal(err.field, "gyros[1]");
    const dReal *f1 = dBodyGetForce(body), *t1 = dBodyGetTorque(body);
    assert_true(f1[0] == 1.0 && f1[1] == 2.0 && f1[2] == 3.0 && t1[0] == 4.0 && t1[1] == 5.0 && t1[2] == 6.0);
    dBodySetAngularVel(body, NAN, 0, 0);
    emg_ode_reading rd;
    assert_int_equal(emg_ode_read(set, idx, 0.0, &rd, &err), EMG_ERR_NONFINITE);
    assert_int_equal(emg_ode_read(set, 5, 0.0, &rd, &err), EMG_ERR_INVALID);
    assert_int_equal(emg_ode_apply(set, NAN, &err), EMG_ERR_INVALID);
    /* builder refusals */
    bd.joint_erp = 1.5;
    assert_int_equal(emg_ode_build_gyro(world, &bd, &b2, &joint, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "joint_erp");
    bd.joint_erp = 0.2;
    bd.state0.q[0] = bd.state0.q[1] = bd.state0.q[2] = bd.state0.q[3] = 0.0;
    assert_int_equal(emg_ode_build_gyro(world, &bd, &b2, &joint, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "state0.q");
    emg_ode_gyros_destroy(set);
    dWorldDestroy(world);
}

/* emg_ode_model_def_from_body recovers the model's A, C, mass from a body. */
static void test_model_def_from_body(void **u)
{
    (void)u;
    dWorldID world = dWorldCreate();
    dBodyID body = dBodyCreate(world);
    dMass mass;
    dMassSetCylinderTotal(&mass, 2.0, 3, 0.3, 0.1); /* radius 0.3 m, length 0.1 m along z */
    dBodySetMass(body, &mass);
    emg_model_def d = emg_model_def_default();
    assert_int_equal(emg_ode_model_def_from_body(body, 0.2, &d, NULL), EMG_OK);
    double r = 0.3, len = 0.1, mm = 2.0;
    double ixx = mm * (3 * r * r + len * len) / 12.0, izz = mm * r * r / 2.0;
    EMG_ASSERT_NEAR(d.mass, 2.0, 0.0);
    EMG_ASSERT_NEAR(d.A, ixx + mm * 0.04, 1e-15);
    EMG_ASSERT_NEAR(d.C, izz, 1e-15);
    EMG_ASSERT_NEAR(d.com_offset, 0.2, 0.0);
    dMassSetBoxTotal(&mass, 1.0, 1.0, 2.0, 3.0);
    dBodySetMass(body, &mass);
    emg_error err;
    assert_int_equal(emg_ode_model_def_from_body(body, 0.2, &d, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "body.inertia");
    dWorldDestroy(world);
}

int main(void)
{
    dInitODE2(0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gravity_alone),
        cmocka_unit_test(test_newtonian_alone),
        cmocka_unit_test(test_lorentz_alone),
        cmocka_unit_test(test_dissipative_alone),
        cmocka_unit_test(test_perturb_alone),
        cmocka_unit_test(test_all_terms),
        cmocka_unit_test(test_lorentz_force_and_work),
        cmocka_unit_test(test_free_body_newtonian),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_model_def_from_body),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    dCloseODE();
    return rc;
}
