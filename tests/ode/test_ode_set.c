/* The ODE adapter's sets: attach and detach with slot reuse (indices with
 * a generation: a stale one refused everywhere, none issued twice), a
 * body refused in the same or a second set, the mismatches emg_ode_validate
 * and emg_ode_apply detect (dBodySetMass after attach, a FORCE gyro's
 * gravity mode back on: its weight twice), fields naming the gyro's index,
 * destroy touching no ODE object (after dWorldDestroy: ASan and valgrind
 * see any write), zeroed defs refused, emg_ode_model_def_from_body's
 * com_offset. */
#include "emg_test.h"
#include "ode_test_util.h"
#include "emgyro/ode.h"

/* The heavy top A = 1, C = 1.3, m = 1, z_G = 0.4, g = 9.81. */
static emg_model top_model(void)
{
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.3;
    d.mass = 1.0;
    d.com_offset = 0.4;
    d.gravity = 9.81;
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    return m;
}

static dBodyID build(dWorldID world, const emg_model *m, double x)
{
    emg_ode_build_def bd = emg_ode_build_def_default();
    bd.model = m;
    bd.state0.q[0] = 1.0;
    bd.state0.w_body[2] = 20.0;
    bd.fixed_point_world[0] = x;
    dBodyID body;
    dJointID joint;
    emg_error err;
    if (emg_ode_build_gyro(world, &bd, &body, &joint, &err) != EMG_OK) fail_msg("%s", err.message);
    return body;
}

static int attach(emg_ode_gyros *set, const emg_model *m, dBodyID body, double x, emg_ode_weight weight, emg_error *err)
{
    emg_ode_attach_def ad = emg_ode_attach_def_default();
    ad.model = m;
    ad.body = body;
    ad.fixed_point_world[0] = x;
    ad.weight = weight;
    int index = -1;
    emg_status st = emg_ode_attach(set, &ad, &index, err);
    return st == EMG_OK ? index : -(int)st;
}

static void test_attach_detach_reuse_and_duplicates(void **unused)
{
    (void)unused;
    dInitODE2(0);
    dWorldID world = dWorldCreate();
    dWorldSetGravity(world, 0, 0, -9.81);
    emg_model m = top_model();
    emg_ode_gyros *set = NULL, *other = NULL;
    emg_error err;
    assert_int_equal(emg_ode_gyros_create(world, &set, &err), EMG_OK);
    assert_int_equal(emg_ode_gyros_create(world, &other, &err), EMG_OK);
    enum { N = 300 };
    dBodyID bodies[N];
    for (int i = 0; i < N; ++i) {
        bodies[i] = build(world, &m, (double)i);
        assert_int_equal(attach(set, &m, bodies[i], (double)i, EMG_ODE_WEIGHT_WORLD_GRAVITY, &err), i);
    }
    assert_int_equal(emg_ode_gyro_count(set), N);
    /* the same body again: in this set, then in another */
    assert_int_equal(attach(set, &m, bodies[17], 17.0, EMG_ODE_WEIGHT_WORLD_GRAVITY, &err), -EMG_ERR_INVALID);
    assert_string_equal(err.field, "body");
    assert_non_null(strstr(err.message, "already attached as gyro 17"));
    assert_int_equal(attach(other, &m, bodies[17], 17.0, EMG_ODE_WEIGHT_WORLD_GRAVITY, &err), -EMG_ERR_INVALID);
    assert_string_equal(err.field, "body");
    assert_non_null(strstr(err.message, "another set"));
    assert_int_equal(emg_ode_gyro_count(other), 0);
    /* detach every third; their slots are reused, the others keep theirs */
    for (int i = 0; i < N; i += 3) assert_int_equal(emg_ode_detach(set, i, &err), EMG_OK);
    assert_int_equal(emg_ode_gyro_count(set), N - N / 3);
    assert_int_equal(emg_ode_detach(set, 0, &err), EMG_ERR_INVALID);
    assert_null(emg_ode_body(set, 3));
    assert_ptr_equal(emg_ode_body(set, 4), bodies[4]);
    /* a detached body can go to the other set now, and back */
    assert_int_equal(attach(other, &m, bodies[0], 0.0, EMG_ODE_WEIGHT_WORLD_GRAVITY, &err), 0);
    assert_int_equal(attach(set, &m, bodies[0], 0.0, EMG_ODE_WEIGHT_WORLD_GRAVITY, &err), -EMG_ERR_INVALID);
    assert_int_equal(emg_ode_detach(other, 0, &err), EMG_OK);
    int seen[N] = {0};
    for (int i = 0; i < N; i += 3) {
        int idx = attach(set, &m, bodies[i], (double)i, EMG_ODE_WEIGHT_WORLD_GRAVITY, &err);
        /* a reused slot's second generation: slot | 1 << 24 */
        int slot = idx & 0xFFFFFF;
        assert_true(idx >= 0 && idx >> 24 == 1 && slot < N && slot % 3 == 0 && !seen[slot]);
        seen[slot] = 1;
    }
    assert_int_equal(emg_ode_gyro_count(set), N);
    /* destroying a set frees its bodies for another set */
    emg_ode_gyros_destroy(set);
    assert_int_equal(attach(other, &m, bodies[5], 5.0, EMG_ODE_WEIGHT_WORLD_GRAVITY, &err), 1 << 24);
    emg_ode_gyros_destroy(other);
    dWorldDestroy(world);
    dCloseODE();
}

static void test_mismatches_detected(void **unused)
{
    (void)unused;
    dInitODE2(0);
    dWorldID world = dWorldCreate();
    dWorldSetGravity(world, 0, 0, -9.81);
    emg_model m = top_model();
    emg_ode_gyros *set = NULL;
    emg_error err;
    assert_int_equal(emg_ode_gyros_create(world, &set, &err), EMG_OK);
    dBodyID b0 = build(world, &m, 0.0), b1 = build(world, &m, 5.0);
    assert_int_equal(attach(set, &m, b0, 0.0, EMG_ODE_WEIGHT_WORLD_GRAVITY, &err), 0);
    assert_int_equal(attach(set, &m, b1, 5.0, EMG_ODE_WEIGHT_FORCE, &err), 1);
    assert_int_equal(emg_ode_validate(set, &err), EMG_OK);
    /* dBodySetMass after attach */
    dMass mass;
    dBodyGetMass(b0, &mass);
    dMass heavier = mass;
    dMassAdjust(&heavier, 2.0);
    dBodySetMass(b0, &heavier);
    assert_int_equal(emg_ode_validate(set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "gyros[0].body.mass");
    dBodySetMass(b0, &mass);
    assert_int_equal(emg_ode_validate(set, &err), EMG_OK);
    /* FORCE mode, gravity turned back on: weight twice */
    dBodySetGravityMode(b1, 1);
    assert_int_equal(emg_ode_validate(set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "gyros[1].body.gravity_mode");
    assert_int_equal(emg_ode_apply(set, 0.0, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "body.gravity_mode");
    assert_non_null(strstr(err.message, "gyro 1"));
    dBodySetGravityMode(b1, 0);
    /* one FORCE step of a free fall: vz = -g h once, not twice */
    dBodySetAngularVel(b1, 0, 0, 0);
    dBodySetLinearVel(b1, 0, 0, 0);
    dJointID j1 = dBodyGetJoint(b1, 0);
    dJointDestroy(j1);
    assert_int_equal(emg_ode_apply(set, 0.0, &err), EMG_OK);
    dWorldStep(world, 1e-3);
    EMG_ASSERT_NEAR(dBodyGetLinearVel(b1)[2], -9.81e-3, 1e-15);
    /* gyroscopic mode off after attach */
    dBodySetGyroscopicMode(b0, 0);
    assert_int_equal(emg_ode_validate(set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "gyros[0].body.gyroscopic_mode");
    dBodySetGyroscopicMode(b0, 1);
    /* a non-finite body: the field names its index */
    dBodySetAngularVel(b1, NAN, 0, 0);
    assert_int_equal(emg_ode_apply(set, 0.0, &err), EMG_ERR_NONFINITE);
    assert_string_equal(err.field, "gyros[1]");
    emg_ode_reading r;
    assert_int_equal(emg_ode_read(set, 1, 0.0, &r, &err), EMG_ERR_NONFINITE);
    assert_string_equal(err.field, "gyros[1]");
    double tq[3];
    assert_int_equal(emg_ode_model_torque(set, 1, 0.0, EMG_TERM_ALL, tq, &err), EMG_ERR_NONFINITE);
    assert_string_equal(err.field, "gyros[1]");
    assert_int_equal(emg_ode_validate(NULL, &err), EMG_ERR_INVALID);
    emg_ode_gyros_destroy(set);
    dWorldDestroy(world);
    dCloseODE();
}

/* Destroying a FORCE set after dWorldDestroy: the set writes into no body
 * (before the fix it restored the freed bodies' gravity modes). Detach
 * restores the mode; destroy does not. */
static void test_destroy_after_world(void **unused)
{
    (void)unused;
    dInitODE2(0);
    dWorldID world = dWorldCreate();
    emg_model m = top_model();
    emg_ode_gyros *set = NULL;
    emg_error err;
    assert_int_equal(emg_ode_gyros_create(world, &set, &err), EMG_OK);
    dBodyID b0 = build(world, &m, 0.0), b1 = build(world, &m, 3.0);
    assert_int_equal(attach(set, &m, b0, 0.0, EMG_ODE_WEIGHT_FORCE, &err), 0);
    assert_int_equal(attach(set, &m, b1, 3.0, EMG_ODE_WEIGHT_FORCE, &err), 1);
    assert_int_equal(dBodyGetGravityMode(b0), 0);
    assert_int_equal(emg_ode_detach(set, 0, &err), EMG_OK);
    assert_int_equal(dBodyGetGravityMode(b0), 1);
    dWorldDestroy(world);
    emg_ode_gyros_destroy(set);
    dCloseODE();
}

static void test_zeroed_defs_refused(void **unused)
{
    (void)unused;
    dInitODE2(0);
    dWorldID world = dWorldCreate();
    dWorldSetGravity(world, 0, 0, -9.81);
    emg_model m = top_model();
    emg_ode_gyros *set = NULL;
    emg_error err;
    assert_int_equal(emg_ode_gyros_create(world, &set, &err), EMG_OK);
    dBodyID b = build(world, &m, 0.0);
    emg_ode_attach_def ad;
    memset(&ad, 0, sizeof ad);
    ad.model = &m;
    ad.body = b; /* fixed = 0 here would have meant "free body" */
    assert_int_equal(emg_ode_attach(set, &ad, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "def");
    assert_non_null(strstr(err.message, "emg_ode_attach_def_default"));
    assert_int_equal(emg_ode_gyro_count(set), 0);
    emg_ode_build_def bd;
    memset(&bd, 0, sizeof bd);
    bd.model = &m;
    bd.state0.q[0] = 1.0;
    dBodyID b2 = NULL;
    dJointID j2 = NULL;
    assert_int_equal(emg_ode_build_gyro(world, &bd, &b2, &j2, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "def");
    assert_null(b2);
    /* model_def_from_body fills com_offset too */
    emg_model_def d = emg_model_def_default();
    d.com_offset = -7.0;
    assert_int_equal(emg_ode_model_def_from_body(b, 0.4, &d, &err), EMG_OK);
    EMG_ASSERT_NEAR(d.com_offset, 0.4, 0.0);
    EMG_ASSERT_NEAR(d.A, 1.0, 1e-14);
    EMG_ASSERT_NEAR(d.C, 1.3, 1e-14);
    emg_ode_gyros_destroy(set);
    dWorldDestroy(world);
    dCloseODE();
}

/* A charged top: A = 1, C = 1.3, m = 1, z_G = 0.4, charge Q at l = 0.1 m in
 * B = 1 T along Z, so |Q B l^2| / A = Q / 100 rad/s. */
static emg_model charged_model(double charge)
{
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.3;
    d.mass = 1.0;
    d.com_offset = 0.4;
    d.gravity = 9.81;
    d.charge = charge;
    d.charge_offset = 0.1;
    d.field_world[2] = 1.0;
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    return m;
}

/* emg_ode_step warns (status EMG_OK, emg_ode_warning) when h |Q B l^2| / A
 * is above 1, with the ratio in the message: a top with Q = 18000 C at
 * h = 1/60 s has 18000 * 1 * 0.01 / 1 / 60 = 3 (plain ODE blows it up within
 * 10 steps); one with Q = 600 C has 0.1 and gets none. A gyro in accurate
 * mode (the core's substeps follow the term) gets none either; a free
 * gyro's rate is |Q B| ((l - z_G)^2 / A_cm + 1 / m). */
static void test_lorentz_step_warning(void **unused)
{
    (void)unused;
    const double h = 1.0 / 60.0;
    dInitODE2(0);
    dWorldID world = dWorldCreate();
    dWorldSetGravity(world, 0, 0, -9.81);
    emg_ode_gyros *set = NULL;
    emg_error err;
    assert_int_equal(emg_ode_gyros_create(world, &set, &err), EMG_OK);
    emg_model benign = charged_model(600.0), stiff = charged_model(18000.0);
    int ib = attach(set, &benign, build(world, &benign, 0.0), 0.0, EMG_ODE_WEIGHT_WORLD_GRAVITY, &err);
    assert_true(ib >= 0);
    int worst = -2;
    EMG_ASSERT_NEAR(emg_ode_lorentz_step_ratio(set, h, &worst), 0.1, 1e-15);
    assert_int_equal(worst, ib);
    for (int k = 0; k < 10; ++k) assert_int_equal(emg_ode_step(set, k * h, h, EMG_ODE_STEPPER_WORLD, &err), EMG_OK);
    assert_null(emg_ode_warning(set));
    /* the stiff one */
    int is = attach(set, &stiff, build(world, &stiff, 3.0), 3.0, EMG_ODE_WEIGHT_WORLD_GRAVITY, &err);
    assert_true(is >= 0);
    EMG_ASSERT_NEAR(emg_ode_lorentz_step_ratio(set, h, &worst), 3.0, 1e-14);
    assert_int_equal(worst, is);
    for (int k = 0; k < 3; ++k)
        assert_int_equal(emg_ode_step(set, (10 + k) * h, h, EMG_ODE_STEPPER_WORLD, &err), EMG_OK);
    const char *w = emg_ode_warning(set);
    assert_non_null(w);
    print_message("%s\n", w);
    assert_true(strlen(w) < 256);
    assert_non_null(strstr(w, "3 step(s)"));
    assert_non_null(strstr(w, "h |Q B l^2| / A up to 3 > 1"));
    char first[64];
    snprintf(first, sizeof first, "first: gyro %d, t = 0.166667 s", is);
    assert_non_null(strstr(w, first));
    assert_non_null(strstr(w, "use h < 0.00556 s")); /* 1 / 180 rad/s */
    emg_ode_clear_warning(set);
    assert_null(emg_ode_warning(set));
    /* below the bound with the stiff gyro too: h = 1/360 s gives 0.5 */
    assert_int_equal(emg_ode_step(set, 0.0, 1.0 / 360.0, EMG_ODE_STEPPER_WORLD, &err), EMG_OK);
    assert_null(emg_ode_warning(set));
    /* in accurate mode the core's substeps follow the term: no warning */
    assert_int_equal(emg_ode_accurate_enable(set, is, NULL, &err), EMG_OK);
    EMG_ASSERT_NEAR(emg_ode_lorentz_step_ratio(set, h, &worst), 0.1, 1e-15);
    assert_int_equal(emg_ode_step(set, 0.0, h, EMG_ODE_STEPPER_WORLD, &err), EMG_OK);
    assert_null(emg_ode_warning(set));
    assert_int_equal(emg_ode_accurate_disable(set, is, &err), EMG_OK);
    assert_int_equal(emg_ode_step(set, h, h, EMG_ODE_STEPPER_WORLD, &err), EMG_OK);
    assert_non_null(emg_ode_warning(set));
    emg_ode_clear_warning(set);
    assert_int_equal(emg_ode_detach(set, is, &err), EMG_OK);
    assert_int_equal(emg_ode_step(set, 2 * h, h, EMG_ODE_STEPPER_WORLD, &err), EMG_OK);
    assert_null(emg_ode_warning(set));
    /* a free gyro: A_cm = 1 - 0.16 = 0.84, l - z_G = -0.3: rate 18000 (0.09 / 0.84 + 1) = 19928.571... rad/s */
    emg_ode_build_def bd = emg_ode_build_def_default();
    bd.model = &stiff;
    bd.state0.q[0] = 1.0;
    bd.fixed = 0;
    bd.fixed_point_world[0] = 6.0;
    dBodyID free_body;
    assert_int_equal(emg_ode_build_gyro(world, &bd, &free_body, NULL, &err), EMG_OK);
    emg_ode_attach_def ad = emg_ode_attach_def_default();
    ad.model = &stiff;
    ad.body = free_body;
    ad.fixed = 0;
    int i_free = -1;
    assert_int_equal(emg_ode_attach(set, &ad, &i_free, &err), EMG_OK);
    EMG_ASSERT_NEAR(emg_ode_lorentz_step_ratio(set, 1e-3, &worst), 1e-3 * 18000.0 * (0.09 / 0.84 + 1.0), 1e-12);
    assert_int_equal(worst, i_free);
    assert_true(emg_ode_lorentz_step_ratio(NULL, h, &worst) == 0.0);
    assert_int_equal(worst, -1);
    emg_ode_gyros_destroy(set);
    dWorldDestroy(world);
    dCloseODE();
}

/* The engines "ode" and "ode-quick" pass the warning on (the command shows
 * it under the engine's row): lorentz-strong with Q = 18000 C (its
 * |Q B l^2| / A = 180 rad/s) at h = 1/60 s, the ratio 3; at h = 1 ms (0.18) none. */
static void test_lorentz_step_warning_in_the_engines(void **unused)
{
    (void)unused;
    static const char json[] =
        "{\"name\": \"stiff\", \"gravity\": 9.81, \"magnetic_field\": [0, 0, 1.0], \"dt\": 0.001, \"t_end\": 1.0,"
        " \"gyros\": [{\"A\": 1.0, \"C\": 1.3, \"mass\": 1.0, \"com_offset\": 0.1, \"charge\": 18000.0,"
        " \"charge_offset\": 0.1, \"euler\": [0.0, 0.6, 0.0], \"w_body\": [0.5, 0.2, 20.0]}]}";
    emg_scene scene;
    emg_error err;
    assert_int_equal(emg_scene_load_string(json, sizeof json - 1, "stiff", &scene, &err), EMG_OK);
    const char *names[2] = {"ode", "ode-quick"};
    for (int k = 0; k < 2; ++k) {
        const emg_engine *eng = emg_engine_find(names[k]);
        assert_non_null(eng);
        assert_non_null(eng->warning);
        const double steps[2] = {1e-3, 1.0 / 60.0};
        for (int j = 0; j < 2; ++j) {
            void *inst = NULL;
            assert_int_equal(eng->create(&scene, &inst, &err), EMG_OK);
            assert_int_equal(eng->step(inst, steps[j], &err), EMG_OK);
            const char *w = eng->warning(inst);
            if (j == 0) {
                assert_null(w);
            } else {
                assert_non_null(w);
                assert_non_null(strstr(w, "h |Q B l^2| / A up to 3 > 1"));
            }
            eng->destroy(inst);
        }
    }
    emg_scene_free(&scene);
}

/* Indices carry their slot's generation: a fresh set's are 0..n-1; after a
 * detach and a re-attach into the same slot the new gyro's index is
 * slot | 1 << 24, and the stale one is refused by every function taking an
 * index (EMG_ERR_INVALID, field "index", "was detached"), never addressing
 * the new gyro; an index never issued or out of range is refused too; a slot
 * is used for 128 generations and then retired, so no index repeats. */
static void test_stale_index_refused(void **unused)
{
    (void)unused;
    dInitODE2(0);
    dWorldID world = dWorldCreate();
    dWorldSetGravity(world, 0, 0, -9.81);
    emg_model m = top_model();
    emg_ode_gyros *set = NULL;
    emg_error err;
    assert_int_equal(emg_ode_gyros_create(world, &set, &err), EMG_OK);
    dBodyID bodies[3];
    for (int i = 0; i < 3; ++i) {
        bodies[i] = build(world, &m, 2.0 * i);
        assert_int_equal(attach(set, &m, bodies[i], 2.0 * i, EMG_ODE_WEIGHT_WORLD_GRAVITY, &err), i);
    }
    assert_int_equal(emg_ode_detach(set, 1, &err), EMG_OK);
    dBodyID fresh = build(world, &m, 10.0);
    const int renewed = attach(set, &m, fresh, 10.0, EMG_ODE_WEIGHT_WORLD_GRAVITY, &err);
    assert_int_equal(renewed, 1 | 1 << 24);
    assert_ptr_equal(emg_ode_body(set, renewed), fresh);
    /* the stale index 1: refused by each function, with the reason */
    const int stale = 1;
    emg_ode_reading r;
    double torque[3];
    emg_avg_deviation dev;
    emg_status st[8];
    const char *fn[8] = {
        "emg_ode_read",         "emg_ode_model_torque",    "emg_ode_monitor_start",    "emg_ode_monitor_deviation",
        "emg_ode_monitor_stop", "emg_ode_accurate_enable", "emg_ode_accurate_disable", "emg_ode_detach"};
    emg_error errs[8];
    st[0] = emg_ode_read(set, stale, 0.0, &r, &errs[0]);
    st[1] = emg_ode_model_torque(set, stale, 0.0, EMG_TERM_ALL, torque, &errs[1]);
    st[2] = emg_ode_monitor_start(set, stale, 0.0, 1.0, NULL, &errs[2]);
    st[3] = emg_ode_monitor_deviation(set, stale, 0.0, &dev, &errs[3]);
    st[4] = emg_ode_monitor_stop(set, stale, &errs[4]);
    st[5] = emg_ode_accurate_enable(set, stale, NULL, &errs[5]);
    st[6] = emg_ode_accurate_disable(set, stale, &errs[6]);
    st[7] = emg_ode_detach(set, stale, &errs[7]);
    for (int k = 0; k < 8; ++k) {
        assert_int_equal(st[k], EMG_ERR_INVALID);
        assert_string_equal(errs[k].field, "index");
        assert_non_null(strstr(errs[k].message, fn[k]));
        assert_non_null(strstr(errs[k].message, "index 1 was detached"));
    }
    assert_null(emg_ode_body(set, stale));
    assert_null(emg_ode_monitor_predictor(set, stale));
    assert_int_equal(emg_ode_accurate_substeps(set, stale), 0);
    /* nothing reached the new gyro: it is attached, not in accurate mode, no monitor */
    assert_int_equal(emg_ode_gyro_count(set), 3);
    assert_int_equal(emg_ode_read(set, renewed, 0.0, &r, &err), EMG_OK);
    assert_null(emg_ode_monitor_predictor(set, renewed));
    assert_int_equal(emg_ode_accurate_enable(set, renewed, NULL, &err), EMG_OK);
    assert_int_equal(emg_ode_step(set, 0.0, 1e-3, EMG_ODE_STEPPER_WORLD, &err), EMG_OK);
    assert_true(emg_ode_accurate_substeps(set, renewed) > 0);
    assert_int_equal(emg_ode_accurate_substeps(set, stale), 0);
    /* never issued (slot 0 is at generation 0) and out of range */
    assert_int_equal(emg_ode_read(set, 2 << 24, 0.0, &r, &err), EMG_ERR_INVALID);
    assert_non_null(strstr(err.message, "never issued"));
    assert_int_equal(emg_ode_read(set, 5000, 0.0, &r, &err), EMG_ERR_INVALID);
    assert_non_null(strstr(err.message, "out of range"));
    assert_int_equal(emg_ode_read(set, -1, 0.0, &r, &err), EMG_ERR_INVALID);
    /* slot 2 through all its generations: 128 distinct indices, then retired */
    int issued[129], count = 0, index = 2;
    issued[count++] = index;
    for (int k = 1; k < 128; ++k) {
        assert_int_equal(emg_ode_detach(set, index, &err), EMG_OK);
        index = attach(set, &m, bodies[2], 4.0, EMG_ODE_WEIGHT_WORLD_GRAVITY, &err);
        assert_int_equal(index, 2 | k << 24);
        issued[count++] = index;
    }
    assert_int_equal(emg_ode_detach(set, index, &err), EMG_OK);
    index = attach(set, &m, bodies[2], 4.0, EMG_ODE_WEIGHT_WORLD_GRAVITY, &err);
    assert_true(index >= 0);
    issued[count++] = index;
    assert_true((index & 0xFFFFFF) != 2); /* slot 2 is retired */
    for (int a = 0; a < count; ++a)
        for (int b = a + 1; b < count; ++b) assert_true(issued[a] != issued[b]);
    assert_int_equal(emg_ode_read(set, 2 | 127 << 24, 0.0, &r, &err), EMG_ERR_INVALID);
    assert_non_null(strstr(err.message, "was detached"));
    emg_ode_gyros_destroy(set);
    dWorldDestroy(world);
    dCloseODE();
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_attach_detach_reuse_and_duplicates),
        cmocka_unit_test(test_mismatches_detected),
        cmocka_unit_test(test_destroy_after_world),
        cmocka_unit_test(test_zeroed_defs_refused),
        cmocka_unit_test(test_stale_index_refused),
        cmocka_unit_test(test_lorentz_step_warning),
        cmocka_unit_test(test_lorentz_step_warning_in_the_engines),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
