/* emg_mujoco_attach_body's and emg_mujoco_body_def_from_body's refusals:
 * each names the field, the body by name and the values; a refused attach
 * changes nothing (the set has no body, the body can still be attached).
 * A sphere whose inertial frame MuJoCo rotated is accepted with any axes
 * (its tensor is the same). */
#include <stdio.h>
#include <string.h>
#include "mj_body_fixture.h"
#include "mj_fixture.h"

static const char *k_xml =
    "<mujoco><option gravity='0 -10 0'/><worldbody>"
    "<body name='post' pos='0 0 1'><inertial pos='0 0 0' mass='1' diaginertia='0.1 0.1 0.1'/>"
    "<body name='knob'><inertial pos='0 0 0' mass='0.1' diaginertia='0.01 0.01 0.01'/></body></body>"
    "<body name='target' mocap='true'><inertial pos='0 0 0' mass='1' diaginertia='0.1 0.1 0.1'/></body>"
    "<body name='wheel' pos='1 0 0'><joint name='axle' type='hinge' axis='0 1 0'/>"
    "<inertial pos='0 0.1 0' quat='0.8 0 0.6 0' mass='2' diaginertia='0.02 0.03 0.04'/>"
    "<body name='ghost'/></body>"
    "<body name='ball' pos='2 0 0'><freejoint/>"
    "<inertial pos='0 0 0' quat='0.6 0.8 0 0' mass='1' diaginertia='0.4 0.4 0.4'/></body>"
    "</worldbody></mujoco>";

/* Attach `name` with *body (NULL: the model's own def); returns the status, *err the reason. */
static emg_status attach(emg_mujoco_gyros *set, const mjModel *m, const char *name, const emg_body_def *body,
                         emg_error *err)
{
    emg_body_def own = emg_body_def_default();
    int b = mj_name2id(m, mjOBJ_BODY, name);
    if (!body && b > 0) assert_int_equal(emg_mujoco_body_def_from_body(m, b, &own, err), EMG_OK);
    emg_mujoco_body_def def = emg_mujoco_body_def_default();
    def.body_name = name;
    def.body = body ? body : &own;
    return emg_mujoco_attach_body(set, &def, NULL, err);
}

/* The refusal names `field` and every string of `parts` (NULL-terminated). */
static void expect(emg_status st, const emg_error *err, const char *field, const char *const *parts)
{
    printf("%s: %s\n", err->field, err->message);
    assert_int_equal(st, EMG_ERR_INVALID);
    assert_string_equal(err->field, field);
    for (; *parts; ++parts)
        if (!strstr(err->message, *parts)) fail_msg("\"%s\" not in \"%s\"", *parts, err->message);
}

static void test_refusals_name_body_field_and_values(void **state)
{
    (void)state;
    mjModel *m = mj_load_mjcf(k_xml);
    mjData *d = mj_makeData(m);
    emg_mujoco_gyros *set = NULL;
    emg_error err;
    assert_int_equal(emg_mujoco_gyros_create(m, d, &set, &err), EMG_OK);
    expect(attach(set, m, "nothing", NULL, &err), &err, "body_name", (const char *[]){"\"nothing\"", NULL});
    expect(attach(set, m, "world", NULL, &err), &err, "body_id", (const char *[]){"\"world\"", "world body", NULL});
    expect(attach(set, m, "target", NULL, &err), &err, "body_mocapid", (const char *[]){"\"target\"", "mocap", NULL});
    expect(attach(set, m, "knob", NULL, &err), &err, "body_weldid", (const char *[]){"\"knob\"", "welded", NULL});
    int wheel = mj_name2id(m, mjOBJ_BODY, "wheel");
    emg_body_def body = emg_body_def_default();
    assert_int_equal(emg_mujoco_body_def_from_body(m, wheel, &body, &err), EMG_OK);
    emg_body_def bad = body;
    bad.mass = 2.5;
    expect(attach(set, m, "wheel", &bad, &err), &err, "body.mass", (const char *[]){"\"wheel\"", "2.5", " 2 ", NULL});
    bad = body;
    bad.principal_moments[2] = 0.045;
    expect(attach(set, m, "wheel", &bad, &err), &err, "body.principal_moments",
           (const char *[]){"\"wheel\"", "0.045", "0.04", NULL});
    bad = body;
    for (int k = 0; k < 9; ++k) bad.principal_axes_body[k] = k % 4 == 0 ? 1.0 : 0.0;
    expect(attach(set, m, "wheel", &bad, &err), &err, "body.principal_axes_body",
           (const char *[]){"\"wheel\"", "body_iquat", NULL});
    bad = body;
    bad.com_body[1] = 0.2;
    expect(attach(set, m, "wheel", &bad, &err), &err, "body.com_body",
           (const char *[]){"\"wheel\"", "0.2", "0.1", NULL});
    bad = body;
    bad.gravity_world[1] = 0.0;
    bad.gravity_world[2] = -9.81;
    expect(attach(set, m, "wheel", &bad, &err), &err, "body.gravity_world",
           (const char *[]){"\"wheel\"", "-9.81", "-10", NULL});
    bad = body;
    bad.engine_applies_weight = 0;
    expect(attach(set, m, "wheel", &bad, &err), &err, "body.engine_applies_weight", (const char *[]){"twice", NULL});
    bad = body;
    bad.damping[0] = -1.0;
    expect(attach(set, m, "wheel", &bad, &err), &err, "body.damping", (const char *[]){"\"wheel\"", NULL});
    emg_mujoco_body_def no_guard;
    memset(&no_guard, 0, sizeof no_guard);
    no_guard.body = &body;
    no_guard.body_id = wheel;
    assert_int_equal(emg_mujoco_attach_body(set, &no_guard, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "def");
    assert_int_equal(emg_mujoco_body_count(set), 0); /* nothing changed */
    mj_forward(m, d);
    for (int i = 0; i < m->nv; ++i) assert_true(d->qfrc_passive[i] == 0.0);
    /* the welded child of a hinged body, and the wheel itself, attach; a second time is refused */
    assert_int_equal(attach(set, m, "wheel", &body, &err), EMG_OK);
    expect(attach(set, m, "wheel", &body, &err), &err, "body_id", (const char *[]){"\"wheel\"", "already", NULL});
    assert_int_equal(emg_mujoco_body_count(set), 1);
    emg_mujoco_gyros_destroy(set);
    mj_deleteData(d);
    mj_deleteModel(m);
}

static void test_def_from_body_and_passive_off(void **state)
{
    (void)state;
    mjModel *m = mj_load_mjcf(k_xml);
    mjData *d = mj_makeData(m);
    emg_body_def def = emg_body_def_default();
    emg_error err;
    assert_int_equal(emg_mujoco_body_def_from_body(m, 0, &def, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "body_id");
    assert_int_equal(emg_mujoco_body_def_from_body(m, mj_name2id(m, mjOBJ_BODY, "ghost"), &def, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "body_mass");
    assert_non_null(strstr(err.message, "\"ghost\""));
    /* the wheel: the inertial frame turned 73.74 deg about y: e_1 = (0.28, 0, -0.96) in the body frame */
    assert_int_equal(emg_mujoco_body_def_from_body(m, mj_name2id(m, mjOBJ_BODY, "wheel"), &def, &err), EMG_OK);
    assert_true(fabs(def.principal_axes_body[0] - 0.28) < 1e-12 && fabs(def.principal_axes_body[6] + 0.96) < 1e-12);
    assert_true(def.mass == 2.0 && def.com_body[1] == 0.1 && def.gravity_world[1] == -10.0);
    /* a sphere: any axes give its tensor */
    emg_mujoco_gyros *set = NULL;
    assert_int_equal(emg_mujoco_gyros_create(m, d, &set, &err), EMG_OK);
    emg_body_def sphere = emg_body_def_default();
    sphere.principal_moments[0] = sphere.principal_moments[1] = sphere.principal_moments[2] = 0.4;
    sphere.gravity_world[1] = -10.0;
    sphere.gravity_world[2] = 0.0;
    assert_int_equal(attach(set, m, "ball", &sphere, &err), EMG_OK);
    emg_mujoco_gyros_destroy(set);
    m->opt.disableflags |= mjDSBL_PASSIVE;
    assert_int_equal(emg_mujoco_gyros_create(m, d, &set, &err), EMG_OK);
    expect(attach(set, m, "wheel", NULL, &err), &err, "opt.disableflags",
           (const char *[]){"\"wheel\"", "mjDSBL_PASSIVE", NULL});
    emg_mujoco_gyros_destroy(set);
    mj_deleteData(d);
    mj_deleteModel(m);
}

/* A non-finite state: the dispatcher adds nothing for the body and emg_mujoco_check reports it once. */
static void test_non_finite_state_reported(void **state)
{
    (void)state;
    mjModel *m = mj_load_mjcf(k_xml);
    mjData *d = mj_makeData(m);
    emg_mujoco_gyros *set = NULL;
    emg_error err;
    assert_int_equal(emg_mujoco_gyros_create(m, d, &set, &err), EMG_OK);
    emg_body_def body = emg_body_def_default();
    int wheel = mj_name2id(m, mjOBJ_BODY, "wheel");
    assert_int_equal(emg_mujoco_body_def_from_body(m, wheel, &body, &err), EMG_OK);
    body.charge = 1.0;
    body.field_world[2] = 1.0;
    assert_int_equal(attach(set, m, "wheel", &body, &err), EMG_OK);
    d->qvel[m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "axle")]] = NAN;
    mj_forward(m, d);
    assert_int_equal(emg_mujoco_check(set, &err), EMG_ERR_NONFINITE);
    printf("%s: %s\n", err.field, err.message);
    assert_string_equal(err.field, "bodies");
    assert_non_null(strstr(err.message, "\"wheel\""));
    assert_int_equal(emg_mujoco_check(set, &err), EMG_OK);
    emg_mujoco_gyros_destroy(set);
    mj_deleteData(d);
    mj_deleteModel(m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_refusals_name_body_field_and_values),
        cmocka_unit_test(test_def_from_body_and_passive_off),
        cmocka_unit_test(test_non_finite_state_reported),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
