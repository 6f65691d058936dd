/* The ODE accurate mode (emg_ode_accurate_*, engines ode-accurate and
 * ode-quick-accurate), against truths:
 * - every shipped scene at dt = 1/60 s over its t_end: largest axis angle
 *   and relative w_body error <= 1e-5 against RK4 at dt/64 (a reference
 *   whose own error is below 1e-7 on these scenes: RK4's error falls as
 *   h^4, 16^4 times below the accurate mode's substeps), in both engines;
 *   on paper-fig3 (300 s) the energy and C wz drifts equal those of the
 *   core's RK4 with the same substeps;
 * - an isolated gyro in a world of other bodies (a plain gyro, falling boxes)
 *   equals the core's emg_accurate_advance chain step by step to 1e-14, over
 *   300 steps to 1e-12, with either stepper;
 * - a torque of the user's own on the body (added before emg_ode_step) is
 *   not lost: the gyro follows the core under that torque held over each
 *   step, not the core without it;
 * - refusals of the joints and bodies the mode cannot handle. */
#include "emg_test.h"
#include "ode_test_util.h"
#include "emgyro/ode.h"

#define DT_60HZ (1.0 / 60.0)
#define REF_DIVISIONS 64

typedef struct run_errors {
    double energy0, cwz0; /* J, kg m^2/s: the invariants at the start (gyro 0) */
    double axis;          /* rad: largest angle between the symmetry axes */
    double w_rel;         /* largest |w_body - w_ref| / |w_ref| */
    double energy_drift;  /* J: largest |E(t) - E(0)| of the engine */
    double cwz_drift;     /* kg m^2/s: largest |C wz(t) - C wz(0)| of the engine */
} run_errors;

/* Run `engine_name` over the scene at DT_60HZ to t_end; compare each step
 * with RK4 at DT_60HZ / REF_DIVISIONS. */
static run_errors run_scene(const char *scene_name, const char *engine_name)
{
    emg_scene scene;
    ode_test_load_scene(scene_name, &scene);
    const emg_engine *eng = emg_engine_find(engine_name);
    assert_non_null(eng);
    void *inst = NULL;
    emg_error err;
    if (eng->create(&scene, &inst, &err) != EMG_OK) fail_msg("%s: %s", engine_name, err.message);
    int n = scene.gyro_count;
    emg_state *ref = calloc((size_t)n, sizeof *ref);
    emg_invariants *inv0 = calloc((size_t)n, sizeof *inv0);
    assert_non_null(ref);
    assert_non_null(inv0);
    for (int i = 0; i < n; ++i) {
        ref[i] = scene.gyros[i].state0;
        emg_invariants_eval(&scene.gyros[i].model, &ref[i], &inv0[i]);
    }
    long steps = lround(scene.t_end / DT_60HZ);
    run_errors e = {inv0[0].energy, inv0[0].axial_momentum, 0.0, 0.0, 0.0, 0.0};
    for (long k = 0; k < steps; ++k) {
        if (eng->step(inst, DT_60HZ, &err) != EMG_OK) fail_msg("%s: %s", engine_name, err.message);
        for (int i = 0; i < n; ++i) {
            const emg_model *m = &scene.gyros[i].model;
            assert_int_equal(emg_rk4_integrate(m, &ref[i], DT_60HZ / REF_DIVISIONS, REF_DIVISIONS, NULL), EMG_OK);
            emg_state s;
            assert_int_equal(eng->read(inst, i, &s, &err), EMG_OK);
            double a[3], b[3], c[3], dw[3];
            ode_test_axis(&s, a);
            ode_test_axis(&ref[i], b);
            emg_vec3_cross(a, b, c);
            e.axis = fmax(e.axis, atan2(emg_vec3_norm(c), emg_vec3_dot(a, b)));
            for (int j = 0; j < 3; ++j) dw[j] = s.w_body[j] - ref[i].w_body[j];
            e.w_rel = fmax(e.w_rel, emg_vec3_norm(dw) / emg_vec3_norm(ref[i].w_body));
            emg_invariants inv;
            emg_invariants_eval(m, &s, &inv);
            e.energy_drift = fmax(e.energy_drift, fabs(inv.energy - inv0[i].energy));
            e.cwz_drift = fmax(e.cwz_drift, fabs(inv.axial_momentum - inv0[i].axial_momentum));
        }
    }
    eng->destroy(inst);
    free(ref);
    free(inv0);
    emg_scene_free(&scene);
    return e;
}

static const char *const k_scenes[] = {"lagrange-top", "newtonian",     "lorentz-strong", "damped",
                                       "many-gyros",   "resonance-3-2", "paper-fig3",     "paper-fig4"};

static void test_every_scene_at_60hz(void **unused)
{
    (void)unused;
    const char *engines[2] = {"ode-accurate", "ode-quick-accurate"};
    for (size_t s = 0; s < sizeof k_scenes / sizeof k_scenes[0]; ++s)
        for (int k = 0; k < 2; ++k) {
            run_errors e = run_scene(k_scenes[s], engines[k]);
            print_message("%-14s %-19s axis %.3e rad, w_body %.3e relative\n", k_scenes[s], engines[k], e.axis,
                          e.w_rel);
            assert_true(e.axis <= 1e-5);
            assert_true(e.w_rel <= 1e-5);
        }
}

/* The core's chain: emg_accurate_advance with the default settings, the drifts over the run. */
static run_errors core_chain_drift(const char *scene_name)
{
    emg_scene scene;
    ode_test_load_scene(scene_name, &scene);
    const emg_model *m = &scene.gyros[0].model;
    emg_accurate_settings set = emg_accurate_settings_default();
    emg_state s = scene.gyros[0].state0;
    emg_invariants inv0, inv;
    emg_invariants_eval(m, &s, &inv0);
    run_errors e = {inv0.energy, inv0.axial_momentum, 0.0, 0.0, 0.0, 0.0};
    long steps = lround(scene.t_end / DT_60HZ);
    for (long k = 0; k < steps; ++k) {
        assert_int_equal(emg_accurate_advance(m, &set, &s, DT_60HZ, NULL, NULL), EMG_OK);
        emg_invariants_eval(m, &s, &inv);
        e.energy_drift = fmax(e.energy_drift, fabs(inv.energy - inv0.energy));
        e.cwz_drift = fmax(e.cwz_drift, fabs(inv.axial_momentum - inv0.axial_momentum));
    }
    emg_scene_free(&scene);
    return e;
}

/* paper-fig3 has damping and tau3: its "drift" is the motion of E and C wz
 * under them, which both must follow alike; lagrange-top conserves both. */
static void test_long_run_drift_is_the_cores(void **unused)
{
    (void)unused;
    const char *scenes[2] = {"paper-fig3", "lagrange-top"};
    for (int k = 0; k < 2; ++k) {
        run_errors a = run_scene(scenes[k], "ode-accurate");
        run_errors c = core_chain_drift(scenes[k]);
        print_message("%s: energy drift %.6e (core %.6e) J, C wz drift %.6e (core %.6e)\n", scenes[k], a.energy_drift,
                      c.energy_drift, a.cwz_drift, c.cwz_drift);
        /* equal to 1e-3 of the drift, or to round-off of the invariant (1e-12 of it) */
        EMG_ASSERT_NEAR(a.energy_drift, c.energy_drift, 1e-3 * c.energy_drift + 1e-12 * fabs(c.energy0));
        EMG_ASSERT_NEAR(a.cwz_drift, c.cwz_drift, 1e-3 * c.cwz_drift + 1e-12 * fabs(c.cwz0));
    }
}

static emg_model top_model(double charge)
{
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.3;
    d.mass = 1.0;
    d.com_offset = 0.4;
    d.gravity = 9.81;
    d.charge = charge;
    d.charge_offset = 0.3;
    d.field_world[0] = 0.2;
    d.field_world[2] = 1.0;
    d.newtonian = EMG_NEWTONIAN_N;
    d.newtonian_N = 3.0;
    d.I1 = 0.01;
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    return m;
}

static dBodyID build_at(dWorldID world, const emg_model *m, const emg_state *s0, double x, dJointID *joint)
{
    emg_ode_build_def bd = emg_ode_build_def_default();
    bd.model = m;
    bd.state0 = *s0;
    bd.fixed_point_world[0] = x;
    dBodyID body;
    emg_error err;
    if (emg_ode_build_gyro(world, &bd, &body, joint, &err) != EMG_OK) fail_msg("%s", err.message);
    return body;
}

static int attach_at(emg_ode_gyros *set, const emg_model *m, dBodyID body, double x, int fixed)
{
    emg_ode_attach_def ad = emg_ode_attach_def_default();
    ad.model = m;
    ad.body = body;
    ad.fixed = fixed;
    ad.fixed_point_world[0] = x;
    int index = -1;
    emg_error err;
    if (emg_ode_attach(set, &ad, &index, &err) != EMG_OK) fail_msg("%s", err.message);
    return index;
}

/* Largest difference of the quaternions (sign-aligned) and of w_body relative to |w_body|. */
static double state_rel_diff(const emg_state *a, const emg_state *b)
{
    double sign = emg_vec3_dot(a->q + 1, b->q + 1) + a->q[0] * b->q[0] < 0 ? -1.0 : 1.0;
    double d = 0.0;
    for (int i = 0; i < 4; ++i) d = fmax(d, fabs(a->q[i] - sign * b->q[i]));
    for (int i = 0; i < 3; ++i) d = fmax(d, fabs(a->w_body[i] - b->w_body[i]) / emg_vec3_norm(b->w_body));
    return d;
}

/* A world with gravity, a 5 kg top's model and its start (tilted, 25 rad/s
 * of spin), and an empty gyro set on the world: the two isolated-gyro tests. */
typedef struct top_world {
    dWorldID world;
    emg_model m;
    emg_state s0;
    emg_ode_gyros *set;
} top_world;

static top_world top_world_make(void)
{
    top_world tw;
    dInitODE2(0);
    tw.world = dWorldCreate();
    dWorldSetGravity(tw.world, 0, 0, -9.81);
    tw.m = top_model(5.0);
    const double e0[3] = {0.2, 0.6, 0.1}, w0[3] = {0.4, -0.3, 25.0};
    emg_state_from_euler(&tw.s0, 0.0, e0, w0, NULL);
    tw.set = NULL;
    emg_error err;
    if (emg_ode_gyros_create(tw.world, &tw.set, &err) != EMG_OK) fail_msg("%s", err.message);
    return tw;
}

static void top_world_free(top_world *tw)
{
    emg_ode_gyros_destroy(tw->set);
    dWorldDestroy(tw->world);
    dCloseODE();
}

static void test_isolated_gyro_is_the_core_step_by_step(void **unused)
{
    (void)unused;
    const emg_ode_stepper steppers[2] = {EMG_ODE_STEPPER_WORLD, EMG_ODE_STEPPER_QUICK};
    for (int k = 0; k < 2; ++k) {
        top_world tw = top_world_make();
        dWorldID world = tw.world;
        const emg_model m = tw.m;
        const emg_state s0 = tw.s0;
        emg_ode_gyros *set = tw.set;
        emg_error err;
        dJointID j0, j1;
        dBodyID acc_body = build_at(world, &m, &s0, 0.0, &j0);
        dBodyID plain_body = build_at(world, &m, &s0, 5.0, &j1);
        int ia = attach_at(set, &m, acc_body, 0.0, 1);
        int ip = attach_at(set, &m, plain_body, 5.0, 1);
        (void)plain_body;
        /* boxes that fall far away, never touching the gyro (no collision at all) */
        for (int b = 0; b < 3; ++b) {
            dBodyID box = dBodyCreate(world);
            dMass bm;
            dMassSetBoxTotal(&bm, 2.0, 0.5, 0.5, 0.5);
            dBodySetMass(box, &bm);
            dBodySetPosition(box, -10.0 - 3.0 * b, 0.0, 2.0);
            dBodySetAngularVel(box, 1.0, 2.0, 3.0);
        }
        assert_int_equal(emg_ode_accurate_enable(set, ia, NULL, &err), EMG_OK);
        emg_accurate_settings settings = emg_accurate_settings_default();
        emg_state chain = s0;
        double worst_step = 0.0, worst_chain = 0.0;
        for (int step = 0; step < 300; ++step) {
            double t = step * DT_60HZ;
            emg_ode_reading before, r;
            assert_int_equal(emg_ode_read(set, ia, t, &before, &err), EMG_OK);
            assert_int_equal(emg_ode_step(set, t, DT_60HZ, steppers[k], &err), EMG_OK);
            assert_int_equal(emg_ode_read(set, ia, t + DT_60HZ, &r, &err), EMG_OK);
            /* this step: the core's step from the body's state before it */
            emg_state one = before.state;
            int n = 0;
            assert_int_equal(emg_accurate_advance(&m, &settings, &one, DT_60HZ, &n, NULL), EMG_OK);
            assert_int_equal(emg_ode_accurate_substeps(set, ia), n);
            worst_step = fmax(worst_step, state_rel_diff(&r.state, &one));
            /* the whole run: the core's chain from the start */
            chain.t = t;
            assert_int_equal(emg_accurate_advance(&m, &settings, &chain, DT_60HZ, NULL, NULL), EMG_OK);
            worst_chain = fmax(worst_chain, state_rel_diff(&r.state, &chain));
            /* the body stays on its pivot exactly where the core's state puts it */
            assert_true(r.joint_drift <= 1e-12);
        }
        print_message("%s: isolated accurate gyro vs the core, per step %.3e, over 300 steps %.3e\n",
                      k ? "dWorldQuickStep" : "dWorldStep", worst_step, worst_chain);
        /* the body takes the core's step (its copy is not stepped): what is
         * left is the round-off of reading and setting ODE's body (measured
         * 4e-16 per step, 3e-13 over the 300 steps, with either stepper) */
        assert_true(worst_step <= 1e-14);
        assert_true(worst_chain <= 1e-12);
        assert_int_equal(emg_ode_accurate_substeps(set, ip), 0);
        top_world_free(&tw);
    }
}

/* A torque the user adds to an accurate gyro's body before emg_ode_step is
 * seen (the copy replays the step and the difference becomes a held load):
 * over 120 steps at 60 Hz the body follows the core's chain under the torque
 * held over each step far more closely than the chain without it. */
static void test_user_torque_is_held(void **unused)
{
    (void)unused;
    top_world tw = top_world_make();
    const emg_model m = tw.m;
    emg_ode_gyros *set = tw.set;
    emg_error err;
    dJointID j0;
    dBodyID body = build_at(tw.world, &m, &tw.s0, 0.0, &j0);
    int ia = attach_at(set, &m, body, 0.0, 1);
    assert_int_equal(emg_ode_accurate_enable(set, ia, NULL, &err), EMG_OK);
    emg_accurate_settings settings = emg_accurate_settings_default();
    /* a couple of 0.4 N m about the world's x axis: about 5 % of the weight's
     * torque on this top, enough to move it far from the unloaded path */
    emg_accurate_load load = {{0.0, 0.0, 0.0}, {0.4, 0.0, 0.0}};
    emg_state loaded = tw.s0, unloaded = tw.s0;
    emg_ode_reading r;
    for (int step = 0; step < 120; ++step) {
        double t = step * DT_60HZ;
        dBodyAddTorque(body, load.torque_world[0], load.torque_world[1], load.torque_world[2]);
        assert_int_equal(emg_ode_step(set, t, DT_60HZ, EMG_ODE_STEPPER_WORLD, &err), EMG_OK);
        loaded.t = unloaded.t = t;
        assert_int_equal(emg_accurate_advance_loaded(&m, &settings, &loaded, DT_60HZ, &load, NULL, NULL), EMG_OK);
        assert_int_equal(emg_accurate_advance(&m, &settings, &unloaded, DT_60HZ, NULL, NULL), EMG_OK);
    }
    assert_int_equal(emg_ode_read(set, ia, 120 * DT_60HZ, &r, &err), EMG_OK);
    double to_loaded = state_rel_diff(&r.state, &loaded), to_unloaded = state_rel_diff(&r.state, &unloaded);
    double paths = state_rel_diff(&loaded, &unloaded);
    print_message("user torque: body vs loaded core %.3e, vs unloaded core %.3e (the two cores differ by %.3e)\n",
                  to_loaded, to_unloaded, paths);
    assert_true(paths > 1e-3);
    assert_true(to_loaded <= 1e-2 * paths);
    top_world_free(&tw);
}

static void test_refusals(void **unused)
{
    (void)unused;
    dInitODE2(0);
    dWorldID world = dWorldCreate();
    dWorldSetGravity(world, 0, 0, -9.81);
    emg_model m = top_model(0.0);
    emg_state s0;
    const double e0[3] = {0.0, 0.5, 0.0}, w0[3] = {0.0, 0.0, 20.0};
    emg_state_from_euler(&s0, 0.0, e0, w0, NULL);
    emg_ode_gyros *set = NULL;
    emg_error err;
    assert_int_equal(emg_ode_gyros_create(world, &set, &err), EMG_OK);
    dJointID j0;
    dBodyID b0 = build_at(world, &m, &s0, 0.0, &j0);
    int i0 = attach_at(set, &m, b0, 0.0, 1);
    /* a hinge to another body: refused, with the reason */
    dBodyID other = dBodyCreate(world);
    dJointID hinge = dJointCreateHinge(world, 0);
    dJointAttach(hinge, b0, other);
    assert_int_equal(emg_ode_accurate_enable(set, i0, NULL, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[0].body.joints");
    assert_non_null(strstr(err.message, "joint other than its ball joint"));
    dJointDestroy(hinge);
    /* no ball joint for a fixed gyro */
    dJointDestroy(j0);
    assert_int_equal(emg_ode_accurate_enable(set, i0, NULL, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[0].body.joints");
    assert_non_null(strstr(err.message, "no ball joint"));
    /* a ball joint anchored away from O */
    dJointID off = dJointCreateBall(world, 0);
    dJointAttach(off, b0, 0);
    dJointSetBallAnchor(off, 0.0, 0.0, 0.1);
    assert_int_equal(emg_ode_accurate_enable(set, i0, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "gyros[0].fixed_point_world");
    dJointSetBallAnchor(off, 0.0, 0.0, 0.0);
    /* bad settings */
    emg_accurate_settings bad = emg_accurate_settings_default();
    bad.max_angle_per_substep = -1.0;
    assert_int_equal(emg_ode_accurate_enable(set, i0, &bad, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "max_angle_per_substep");
    /* auto-disable, kinematic */
    dBodySetAutoDisableFlag(b0, 1);
    assert_int_equal(emg_ode_accurate_enable(set, i0, NULL, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[0].body.auto_disable");
    dBodySetAutoDisableFlag(b0, 0);
    assert_int_equal(emg_ode_accurate_enable(set, i0, NULL, &err), EMG_OK);
    assert_int_equal(emg_ode_validate(set, &err), EMG_OK);
    /* a joint added after enable: finish refuses, validate reports */
    hinge = dJointCreateHinge(world, 0);
    dJointAttach(hinge, b0, other);
    assert_int_equal(emg_ode_validate(set, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[0].body.joints");
    assert_int_equal(emg_ode_step(set, 0.0, DT_60HZ, EMG_ODE_STEPPER_WORLD, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[0].body.joints");
    dJointDestroy(hinge);
    /* finish without apply; bad h and stepper */
    assert_int_equal(emg_ode_accurate_finish(set, DT_60HZ, EMG_ODE_STEPPER_WORLD, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "apply");
    assert_int_equal(emg_ode_step(set, 0.0, -1.0, EMG_ODE_STEPPER_WORLD, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "h");
    assert_int_equal(emg_ode_step(set, 0.0, DT_60HZ, (emg_ode_stepper)7, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "stepper");
    assert_int_equal(emg_ode_step(set, 0.0, DT_60HZ, EMG_ODE_STEPPER_WORLD, &err), EMG_OK);
    /* dBodySetMass after enable */
    dMass mass;
    dBodyGetMass(b0, &mass);
    dBodySetMass(b0, &mass);
    assert_int_equal(emg_ode_validate(set, &err), EMG_OK);
    dBodySetFiniteRotationMode(b0, 1);
    assert_int_equal(emg_ode_validate(set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "gyros[0].body");
    dBodySetFiniteRotationMode(b0, 0);
    /* a free gyro with a ball joint is refused; one with contacts only is not */
    dJointID j1;
    dBodyID b1 = build_at(world, &m, &s0, 4.0, &j1);
    int i1 = attach_at(set, &m, b1, 4.0, 0);
    assert_int_equal(emg_ode_accurate_enable(set, i1, NULL, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[1].body.joints");
    dJointDestroy(j1);
    assert_int_equal(emg_ode_accurate_enable(set, i1, NULL, &err), EMG_OK);
    /* kinematic */
    assert_int_equal(emg_ode_accurate_disable(set, i1, &err), EMG_OK);
    dBodySetKinematic(b1);
    assert_int_equal(emg_ode_accurate_enable(set, i1, NULL, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[1].body");
    assert_int_equal(emg_ode_accurate_disable(set, 9, &err), EMG_ERR_INVALID);
    /* detach releases the copy; destroy frees the private world */
    assert_int_equal(emg_ode_detach(set, i0, &err), EMG_OK);
    emg_ode_gyros_destroy(set);
    dWorldDestroy(world);
    dCloseODE();
}

/* A free gyro whose centre of mass is off the axis point, A / A_cm = 4 exactly: A = 1, mass 0.75, z_G = 1 m
 * (A_cm = 0.25), C = 0.4, no weight (gravity 0), no other term, spinning at w_body = (0.6, 0.8, 20) rad/s.
 * The free substep rule scales the rate |w| by A / A_cm: 4 sqrt(401) / 60 / 0.08 = 16.69, so 17 substeps
 * per 1/60 s step, counted by hand (the unscaled rule would give 5). Torque-free with A_cm = B_cm, w_perp =
 * wx + i wy turns at Omega = (C - A_cm) / A_cm wz = 12 rad/s, and RK4 multiplies it by R(i Omega hs) =
 * 1 - x^2/2 + x^4/24 + i (x - x^3/6), x = Omega hs, per substep: after 60 steps by R^1020, hs = 1/1020 s. */
static void test_free_substeps_by_hand(void **unused)
{
    (void)unused;
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 0.4;
    d.mass = 0.75;
    d.gravity = 0.0;
    d.com_offset = 1.0;
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    dInitODE2(0);
    dWorldID world = dWorldCreate();
    dWorldSetGravity(world, 0, 0, 0);
    emg_ode_gyros *set = NULL;
    if (emg_ode_gyros_create(world, &set, &err) != EMG_OK) fail_msg("%s", err.message);
    emg_ode_build_def bd = emg_ode_build_def_default();
    bd.model = &m;
    const double e0[3] = {0.3, 0.9, -0.2}, w0[3] = {0.6, 0.8, 20.0};
    emg_state_from_euler(&bd.state0, 0.0, e0, w0, NULL);
    bd.fixed = 0;
    dBodyID body;
    dJointID joint;
    if (emg_ode_build_gyro(world, &bd, &body, &joint, &err) != EMG_OK) fail_msg("%s", err.message);
    int index = attach_at(set, &m, body, 0.0, 0);
    assert_int_equal(emg_ode_accurate_enable(set, index, NULL, &err), EMG_OK);
    for (int step = 0; step < 60; ++step) {
        assert_int_equal(emg_ode_step(set, step * DT_60HZ, DT_60HZ, EMG_ODE_STEPPER_WORLD, &err), EMG_OK);
        assert_int_equal(emg_ode_accurate_substeps(set, index), 17);
    }
    const double x = 12.0 / 1020.0, fr = 1.0 - x * x / 2.0 + x * x * x * x / 24.0, fi = x - x * x * x / 6.0;
    double re = 0.6, im = 0.8;
    for (int k = 0; k < 1020; ++k) {
        double r2 = re * fr - im * fi;
        im = re * fi + im * fr;
        re = r2;
    }
    const dReal *qb = dBodyGetQuaternion(body), *wb = dBodyGetAngularVel(body);
    const double q[4] = {qb[0], qb[1], qb[2], qb[3]}, w_world[3] = {wb[0], wb[1], wb[2]};
    double w_body[3];
    emg_quat_rotate_inv(q, w_world, w_body);
    print_message("free gyro, A / A_cm = 4: w_body (%.15f, %.15f, %.15f), RK4 with 17 substeps by hand (%.15f, %.15f, "
                  "20)\n",
                  w_body[0], w_body[1], w_body[2], re, im);
    EMG_ASSERT_NEAR(w_body[0], re, 1e-12);
    EMG_ASSERT_NEAR(w_body[1], im, 1e-12);
    EMG_ASSERT_NEAR(w_body[2], 20.0, 1e-12);
    emg_ode_gyros_destroy(set);
    dWorldDestroy(world);
    dCloseODE();
}

static void angular_damping_on(dBodyID b) { dBodySetAngularDamping(b, 0.2); }
static void angular_damping_off(dBodyID b) { dBodySetAngularDamping(b, 0.0); }
static void linear_damping_on(dBodyID b) { dBodySetLinearDamping(b, 0.2); }
static void linear_damping_off(dBodyID b) { dBodySetLinearDamping(b, 0.0); }
static void max_speed_on(dBodyID b) { dBodySetMaxAngularSpeed(b, 10.0); }
static void max_speed_off(dBodyID b) { dBodySetMaxAngularSpeed(b, dInfinity); }
static void auto_disable_on(dBodyID b) { dBodySetAutoDisableFlag(b, 1); }
static void auto_disable_off(dBodyID b) { dBodySetAutoDisableFlag(b, 0); }

/* ODE's accurate mode drops nothing plain ODE does to the body: damping
 * (the body's own or the world's defaults it was created with), a largest
 * angular speed and auto-disable are refused at enable, naming the field and
 * the value, and again at every step once set after enable; a body the user
 * disabled stays where it is, bit for bit, as in plain ODE (which does not
 * move it), and once enabled again takes the core's step from there. */
static void test_what_plain_ode_does_is_kept_or_refused(void **unused)
{
    (void)unused;
    top_world tw = top_world_make();
    emg_ode_gyros *set = tw.set;
    emg_error err;
    dJointID j0;
    dBodyID body = build_at(tw.world, &tw.m, &tw.s0, 0.0, &j0);
    int i0 = attach_at(set, &tw.m, body, 0.0, 1);
    /* the body's own angular and linear damping */
    dBodySetAngularDamping(body, 0.2);
    assert_int_equal(emg_ode_accurate_enable(set, i0, NULL, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[0].body.angular_damping");
    assert_non_null(strstr(err.message, "gyros[0].body.angular_damping: 0.2; the accurate mode needs 0"));
    dBodySetAngularDamping(body, 0.0);
    dBodySetLinearDamping(body, 0.01);
    assert_int_equal(emg_ode_accurate_enable(set, i0, NULL, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[0].body.linear_damping");
    assert_non_null(strstr(err.message, "0.01"));
    dBodySetLinearDamping(body, 0.0);
    /* a largest angular speed */
    dBodySetMaxAngularSpeed(body, 10.0);
    assert_int_equal(emg_ode_accurate_enable(set, i0, NULL, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[0].body.max_angular_speed");
    assert_non_null(strstr(err.message, "max_angular_speed: 10 rad/s"));
    dBodySetMaxAngularSpeed(body, dInfinity);
    /* the world's damping defaults, which a body created after them has */
    dWorldSetAngularDamping(tw.world, 0.2);
    dJointID j1;
    dBodyID damped = build_at(tw.world, &tw.m, &tw.s0, 3.0, &j1);
    int i1 = attach_at(set, &tw.m, damped, 3.0, 1);
    assert_int_equal(emg_ode_accurate_enable(set, i1, NULL, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[1].body.angular_damping");
    dWorldSetAngularDamping(tw.world, 0.0);
    assert_int_equal(emg_ode_detach(set, i1, &err), EMG_OK);
    assert_int_equal(emg_ode_accurate_enable(set, i0, NULL, &err), EMG_OK);
    assert_int_equal(emg_ode_step(set, 0.0, DT_60HZ, EMG_ODE_STEPPER_WORLD, &err), EMG_OK);
    /* set after enable: the step refuses (not a silent undamped step), validate reports */
    struct {
        const char *field;
        void (*set_on)(dBodyID);
        void (*set_off)(dBodyID);
    } later[4] = {
        {"gyros[0].body.angular_damping", angular_damping_on, angular_damping_off},
        {"gyros[0].body.linear_damping", linear_damping_on, linear_damping_off},
        {"gyros[0].body.max_angular_speed", max_speed_on, max_speed_off},
        {"gyros[0].body.auto_disable", auto_disable_on, auto_disable_off},
    };
    for (int k = 0; k < 4; ++k) {
        later[k].set_on(body);
        assert_int_equal(emg_ode_validate(set, &err), EMG_ERR_UNSUPPORTED);
        assert_string_equal(err.field, later[k].field);
        assert_int_equal(emg_ode_step(set, DT_60HZ, DT_60HZ, EMG_ODE_STEPPER_WORLD, &err), EMG_ERR_UNSUPPORTED);
        assert_string_equal(err.field, later[k].field);
        assert_non_null(strstr(err.message, "emg_ode_accurate_finish"));
        later[k].set_off(body);
    }
    assert_int_equal(emg_ode_validate(set, &err), EMG_OK);
    /* a disabled body does not move over 30 steps, bit for bit, as in plain ODE */
    double t = DT_60HZ;
    emg_ode_reading before, r;
    assert_int_equal(emg_ode_read(set, i0, t, &before, &err), EMG_OK);
    dReal pos_before[3], vel_before[3];
    memcpy(pos_before, dBodyGetPosition(body), sizeof pos_before);
    memcpy(vel_before, dBodyGetLinearVel(body), sizeof vel_before);
    dBodyDisable(body);
    for (int step = 0; step < 30; ++step, t += DT_60HZ)
        assert_int_equal(emg_ode_step(set, t, DT_60HZ, EMG_ODE_STEPPER_WORLD, &err), EMG_OK);
    assert_int_equal(emg_ode_read(set, i0, t, &r, &err), EMG_OK);
    assert_memory_equal(r.state.q, before.state.q, sizeof r.state.q);
    assert_memory_equal(r.state.w_body, before.state.w_body, sizeof r.state.w_body);
    assert_memory_equal(dBodyGetPosition(body), pos_before, sizeof pos_before);
    assert_memory_equal(dBodyGetLinearVel(body), vel_before, sizeof vel_before);
    /* enabled again: the next step is the core's from where it stopped (no load kept from the steps it sat out) */
    dBodyEnable(body);
    emg_state one = r.state;
    emg_accurate_settings settings = emg_accurate_settings_default();
    assert_int_equal(emg_accurate_advance(&tw.m, &settings, &one, DT_60HZ, NULL, NULL), EMG_OK);
    assert_int_equal(emg_ode_step(set, t, DT_60HZ, EMG_ODE_STEPPER_WORLD, &err), EMG_OK);
    assert_int_equal(emg_ode_read(set, i0, t + DT_60HZ, &r, &err), EMG_OK);
    assert_true(state_rel_diff(&r.state, &before.state) > 1e-3);
    assert_true(state_rel_diff(&r.state, &one) <= 1e-14);
    top_world_free(&tw);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_what_plain_ode_does_is_kept_or_refused),
        cmocka_unit_test(test_isolated_gyro_is_the_core_step_by_step),
        cmocka_unit_test(test_user_torque_is_held),
        cmocka_unit_test(test_long_run_drift_is_the_cores),
        cmocka_unit_test(test_every_scene_at_60hz),
        cmocka_unit_test(test_free_substeps_by_hand),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
