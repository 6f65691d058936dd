/* The ODE adapter's any-body path refuses what it cannot do, by field, with the values, and changes nothing:
 * a table of bad attaches (NULL, no guard, kinematic, another world, gyroscopic mode off, a mass or inertia or
 * gravity that differs from the body's, a body already attached as a gyro or a body), each followed by an apply
 * that adds nothing; emg_ode_body_def_from_body's refusals (NULL, no guard) and its gravity with the mode on and off. */
#include "emg_test.h"
#include "emgyro/emgyro.h"
#include "emgyro/ode.h"

typedef struct scene {
    dWorldID world, other_world;
    dBodyID body, kinematic, no_gyro, foreign, as_gyro, symmetric;
    emg_ode_gyros *set;
    emg_model model;       /* the gyros' */
    emg_body_def def;      /* the box's, from emg_ode_body_def_from_body */
    emg_body_def gyro_def; /* as_gyro's */
} scene;

static dBodyID make_box(dWorldID world)
{
    dBodyID b = dBodyCreate(world);
    dMass m;
    dMassSetBoxTotal(&m, 2.0, 0.5, 0.3, 0.2);
    dBodySetMass(b, &m);
    dBodySetLinearVel(b, 1.0, 0.0, 0.0);
    return b;
}

static void scene_make(scene *s)
{
    emg_error err;
    s->world = dWorldCreate();
    s->other_world = dWorldCreate();
    dWorldSetGravity(s->world, 0, -9.81, 0);
    s->body = make_box(s->world);
    s->kinematic = make_box(s->world);
    dBodySetKinematic(s->kinematic);
    s->no_gyro = make_box(s->world);
    dBodySetGyroscopicMode(s->no_gyro, 0);
    s->foreign = make_box(s->other_world);
    assert_int_equal(emg_ode_gyros_create(s->world, &s->set, &err), EMG_OK);
    /* a gyro on the gyro path (the paper's symmetric body, its weight as a force) and a second such body */
    emg_model_def md = emg_model_def_default();
    assert_int_equal(emg_model_init(&s->model, &md, &err), EMG_OK);
    emg_ode_build_def bd = emg_ode_build_def_default();
    bd.model = &s->model;
    bd.fixed = 0;
    if (emg_ode_build_gyro(s->world, &bd, &s->as_gyro, NULL, &err) != EMG_OK ||
        emg_ode_build_gyro(s->world, &bd, &s->symmetric, NULL, &err) != EMG_OK)
        fail_msg("build: %s", err.message);
    emg_ode_attach_def ad = emg_ode_attach_def_default();
    ad.model = &s->model;
    ad.body = s->as_gyro;
    ad.fixed = 0;
    ad.weight = EMG_ODE_WEIGHT_FORCE;
    assert_int_equal(emg_ode_attach(s->set, &ad, NULL, &err), EMG_OK);
    s->def = emg_body_def_default();
    assert_int_equal(emg_ode_body_def_from_body(s->body, &s->def, &err), EMG_OK);
    s->def.charge = 1.0;
    s->def.field_world[2] = 1.0;
    s->gyro_def = emg_body_def_default();
    assert_int_equal(emg_ode_body_def_from_body(s->as_gyro, &s->gyro_def, &err), EMG_OK);
}

/* One row: change the def (or the attach def), expect status, field and a piece of the message. */
typedef struct row {
    const char *name, *field, *in_message;
    emg_status status;
} row;

static void check_row(scene *s, const row *r, const emg_ode_body_def *ad)
{
    emg_error err;
    int index = 7;
    const int count = emg_ode_body_count(s->set);
    const emg_status st = emg_ode_attach_body(r->name[0] == '!' ? NULL : s->set, ad, &index, &err);
    if (st != r->status) fail_msg("%s: status %s (%s)", r->name, emg_status_name(st), err.message);
    if (strcmp(err.field, r->field) != 0) fail_msg("%s: field '%s', want '%s'", r->name, err.field, r->field);
    if (!strstr(err.message, r->in_message))
        fail_msg("%s: message '%s' lacks '%s'", r->name, err.message, r->in_message);
    assert_int_equal(index, -1);
    assert_int_equal(emg_ode_body_count(s->set), count);
}

static void test_attach_refusals(void **unused)
{
    (void)unused;
    scene s;
    scene_make(&s);
    emg_body_def heavy = s.def, tilted = s.def, z_down = s.def, weightless = s.def, bad = s.def;
    heavy.mass = 2.5;
    tilted.principal_moments[0] *= 1.01;
    z_down.gravity_world[1] = 0.0;
    z_down.gravity_world[2] = -9.81; /* emg_body_def_default's gravity in a Y-up world */
    weightless.engine_applies_weight = 0;
    bad.damping[1] = -1.0;
    const emg_body_def *defs[] = {&s.def, &s.def,      &s.def, NULL,    &s.def,  &s.def,      &s.def,
                                  &s.def, &s.gyro_def, &heavy, &tilted, &z_down, &weightless, &bad};
    const dBodyID bodies[] = {s.body,    s.body,    s.body, s.body, NULL,   s.kinematic, s.foreign,
                              s.no_gyro, s.as_gyro, s.body, s.body, s.body, s.body,      s.body};
    const row rows[] = {
        {"!set", "set", "the set is NULL", EMG_ERR_INVALID},
        {"no def", "def", "the definition is NULL", EMG_ERR_INVALID},
        {"no guard", "def", "not made by emg_ode_body_def_default()", EMG_ERR_INVALID},
        {"no body def", "body", "body (the emg_body_def) is NULL", EMG_ERR_INVALID},
        {"no ode body", "ode_body", "ode_body (the dBodyID) is NULL", EMG_ERR_INVALID},
        {"kinematic", "ode_body", "the body is kinematic", EMG_ERR_INVALID},
        {"another world", "ode_body", "another world", EMG_ERR_INVALID},
        {"gyroscopic off", "ode_body.gyroscopic_mode", "gyroscopic mode is off", EMG_ERR_INVALID},
        {"a gyro", "ode_body", "already attached as gyro 0", EMG_ERR_INVALID},
        {"mass", "body.mass", "body.mass = 2.5 kg but the ODE body's mass is 2 kg", EMG_ERR_INVALID},
        {"inertia", "body.principal_moments", "but the ODE body's is [0.02166666666666", EMG_ERR_INVALID},
        {"gravity", "body.gravity_world",
         "(0, 0, -9.8100000000000005) m/s^2 but the ODE body's gravity is (0, "
         "-9.8100000000000005, 0)",
         EMG_ERR_INVALID},
        {"weight", "body.engine_applies_weight", "engine_applies_weight = 0 but ODE's is 1", EMG_ERR_INVALID},
        {"core's refusal", "body.damping", "damping", EMG_ERR_INVALID},
    };
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; ++i) {
        emg_ode_body_def ad = emg_ode_body_def_default();
        ad.ode_body = bodies[i];
        ad.body = defs[i];
        if (i == 2) ad.guard = 0;
        check_row(&s, &rows[i], i == 1 ? NULL : &ad);
    }
    /* nothing was attached: the next apply adds nothing to the body */
    emg_error err;
    assert_int_equal(emg_ode_apply(s.set, 0.0, &err), EMG_OK);
    for (int k = 0; k < 3; ++k) EMG_ASSERT_NEAR((double)dBodyGetForce(s.body)[k], 0.0, 0.0);
    /* attached once; a second time (in this set or another) refused, naming the entry */
    emg_ode_body_def ad = emg_ode_body_def_default();
    ad.ode_body = s.body;
    ad.body = &s.def;
    assert_int_equal(emg_ode_attach_body(s.set, &ad, NULL, &err), EMG_OK);
    const row again = {"again", "ode_body", "already attached as body 0", EMG_ERR_INVALID};
    check_row(&s, &again, &ad);
    /* a symmetric body on the body path, then on the gyro path: refused, naming its body entry */
    emg_body_def sym_def = emg_body_def_default();
    assert_int_equal(emg_ode_body_def_from_body(s.symmetric, &sym_def, &err), EMG_OK);
    ad.ode_body = s.symmetric;
    ad.body = &sym_def;
    assert_int_equal(emg_ode_attach_body(s.set, &ad, NULL, &err), EMG_OK);
    emg_ode_attach_def gd = emg_ode_attach_def_default();
    gd.model = &s.model;
    gd.body = s.symmetric;
    gd.fixed = 0;
    gd.weight = EMG_ODE_WEIGHT_FORCE;
    assert_int_equal(emg_ode_attach(s.set, &gd, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "body");
    assert_string_equal(err.message, "emg_ode_attach: the body is already attached as body 1");
    assert_int_equal(emg_ode_gyro_count(s.set), 1);
    emg_ode_gyros_destroy(s.set);
    dWorldDestroy(s.world);
    dWorldDestroy(s.other_world);
}

/* A body whose velocity is not finite: apply refuses, naming the entry and the pose field, and every
 * accumulator (a gyro's, the body entries' before it, its own) is as it was. */
static void test_apply_refusal_restores(void **unused)
{
    (void)unused;
    scene s;
    scene_make(&s);
    emg_error err;
    emg_ode_body_def ad = emg_ode_body_def_default();
    ad.ode_body = s.body;
    ad.body = &s.def;
    assert_int_equal(emg_ode_attach_body(s.set, &ad, NULL, &err), EMG_OK);
    emg_body_def sym_def = emg_body_def_default();
    assert_int_equal(emg_ode_body_def_from_body(s.symmetric, &sym_def, &err), EMG_OK);
    ad.ode_body = s.symmetric;
    ad.body = &sym_def;
    assert_int_equal(emg_ode_attach_body(s.set, &ad, NULL, &err), EMG_OK);
    const dBodyID all[3] = {s.as_gyro, s.body, s.symmetric};
    for (int i = 0; i < 3; ++i) {
        dBodyAddForce(all[i], 1.0 + i, 2.0, 3.0);
        dBodyAddTorque(all[i], 4.0, 5.0 + i, 6.0);
    }
    dBodySetLinearVel(s.symmetric, 0.0, NAN, 0.0);
    assert_int_equal(emg_ode_apply(s.set, 0.5, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "bodies[1].pose.v_origin_world");
    assert_non_null(strstr(err.message, "emg_ode_apply: body 1 at t = 0.5 s: "));
    for (int i = 0; i < 3; ++i) {
        const dReal *f = dBodyGetForce(all[i]), *t = dBodyGetTorque(all[i]);
        EMG_ASSERT_NEAR((double)f[0], 1.0 + i, 0.0);
        EMG_ASSERT_NEAR((double)f[1], 2.0, 0.0);
        EMG_ASSERT_NEAR((double)f[2], 3.0, 0.0);
        EMG_ASSERT_NEAR((double)t[0], 4.0, 0.0);
        EMG_ASSERT_NEAR((double)t[1], 5.0 + i, 0.0);
        EMG_ASSERT_NEAR((double)t[2], 6.0, 0.0);
    }
    emg_ode_gyros_destroy(s.set);
    dWorldDestroy(s.world);
    dWorldDestroy(s.other_world);
}

/* emg_ode_validate on a body changed after attach: each change named by field, with both values; undone, OK. */
static void test_validate_after_changes(void **unused)
{
    (void)unused;
    scene s;
    scene_make(&s);
    emg_error err;
    emg_ode_body_def ad = emg_ode_body_def_default();
    ad.ode_body = s.body;
    ad.body = &s.def;
    assert_int_equal(emg_ode_attach_body(s.set, &ad, NULL, &err), EMG_OK);
    assert_int_equal(emg_ode_validate(s.set, &err), EMG_OK);
    dMass m, heavier;
    dBodyGetMass(s.body, &m);
    heavier = m;
    dMassAdjust(&heavier, 3.0);
    dBodySetMass(s.body, &heavier);
    assert_int_equal(emg_ode_validate(s.set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "bodies[0].body.mass");
    assert_non_null(strstr(err.message, "body.mass = 2 kg but the ODE body's mass is 3 kg"));
    dBodySetMass(s.body, &m);
    assert_int_equal(emg_ode_validate(s.set, &err), EMG_OK);
    dWorldSetGravity(s.world, 0, 0, -9.81);
    assert_int_equal(emg_ode_validate(s.set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "bodies[0].body.gravity_world");
    dWorldSetGravity(s.world, 0, -9.81, 0);
    dBodySetGravityMode(s.body, 0);
    assert_int_equal(emg_ode_validate(s.set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "bodies[0].body.gravity_world");
    dBodySetGravityMode(s.body, 1);
    dBodySetGyroscopicMode(s.body, 0);
    assert_int_equal(emg_ode_validate(s.set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "bodies[0].ode_body.gyroscopic_mode");
    dBodySetGyroscopicMode(s.body, 1);
    dBodySetKinematic(s.body);
    assert_int_equal(emg_ode_validate(s.set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "bodies[0].ode_body");
    assert_non_null(strstr(err.message, "kinematic"));
    dBodySetDynamic(s.body);
    dBodySetMass(s.body, &m);
    assert_int_equal(emg_ode_validate(s.set, &err), EMG_OK);
    emg_ode_gyros_destroy(s.set);
    dWorldDestroy(s.world);
    dWorldDestroy(s.other_world);
}

static void test_from_body_refusals(void **unused)
{
    (void)unused;
    dWorldID world = dWorldCreate();
    dBodyID b = dBodyCreate(world);
    emg_body_def d = emg_body_def_default();
    emg_error err;
    /* (a dMass centre off the body origin, which emg_ode_body_def_from_body refuses as "body.com", cannot be
     * made: dBodySetMass stops the program with ODE's own error) */
    dMass m;
    assert_int_equal(emg_ode_body_def_from_body(NULL, &d, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "body");
    assert_int_equal(emg_ode_body_def_from_body(b, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "def");
    emg_body_def zeroed;
    memset(&zeroed, 0, sizeof zeroed);
    assert_int_equal(emg_ode_body_def_from_body(b, &zeroed, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "def");
    /* gravity mode off: no weight, and the loads add none */
    dWorldSetGravity(world, 1.0, 2.0, -3.0);
    dMassSetBoxTotal(&m, 1.0, 0.1, 0.2, 0.3);
    dBodySetMass(b, &m);
    dBodySetGravityMode(b, 0);
    d = emg_body_def_default();
    assert_int_equal(emg_ode_body_def_from_body(b, &d, &err), EMG_OK);
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(d.gravity_world[i], 0.0, 0.0);
    assert_int_equal(d.engine_applies_weight, 1);
    dBodySetGravityMode(b, 1);
    assert_int_equal(emg_ode_body_def_from_body(b, &d, &err), EMG_OK);
    EMG_ASSERT_NEAR(d.gravity_world[0], 1.0, 0.0);
    EMG_ASSERT_NEAR(d.gravity_world[2], -3.0, 0.0);
    dWorldDestroy(world);
}

int main(void)
{
    dInitODE2(0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_attach_refusals),
        cmocka_unit_test(test_apply_refusal_restores),
        cmocka_unit_test(test_validate_after_changes),
        cmocka_unit_test(test_from_body_refusals),
    };
    const int failed = cmocka_run_group_tests(tests, NULL, NULL);
    dCloseODE();
    return failed;
}
