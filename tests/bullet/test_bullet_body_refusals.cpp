// emg_bullet_body_def_from_body's and emg_bullet_attach_body's refusals:
// each row of the table gives the status, the field and words the message
// must hold (both values for an engine-known field that differs), and a
// refused attach changes nothing (no body attached, no callbacks installed:
// the world's user info stays NULL). A body already attached as a gyro or
// as a body is refused on both paths; detach frees it again.
#include <functional>
#include <string>
#include <vector>

#include "bullet_body_fixture.h"
#include "bullet_fixture.h"

namespace {

struct Case {
    const char *name;
    std::function<void(YUpWorld &, emg_bullet_body_def &, emg_body_def &)> edit;
    const char *field;
    std::vector<std::string> words;  // in the message
};

void check_refused(const Case &c)
{
    YUpWorld yw;
    btRigidBody *rb = yw.add(2.0, btVector3(0.3, 0.5, 0.7), btVector3(0, 0, 0), btVector3(0, 0, 0));
    emg_bullet_gyros *set = nullptr;
    emg_error err;
    assert_int_equal(emg_bullet_gyros_create(&yw.world, nullptr, &set, &err), EMG_OK);
    emg_body_def bd = emg_body_def_default();
    assert_int_equal(emg_bullet_body_def_from_body(rb, &bd, &err), EMG_OK);
    add_charge(&bd);
    emg_bullet_body_def d = emg_bullet_body_def_default();
    d.rigid_body = rb;
    d.body = &bd;
    c.edit(yw, d, bd);
    int index = 7;
    const emg_status st = emg_bullet_attach_body(c.field && std::string(c.field) == "set" ? nullptr : set, &d, &index,
                                                 &err);
    if (st != EMG_ERR_INVALID) fail_msg("%s: status %d, expected EMG_ERR_INVALID", c.name, static_cast<int>(st));
    if (std::string(err.field) != c.field) fail_msg("%s: field '%s', expected '%s'", c.name, err.field, c.field);
    for (const std::string &w : c.words)
        if (!std::strstr(err.message, w.c_str())) fail_msg("%s: '%s' not in: %s", c.name, w.c_str(), err.message);
    assert_int_equal(index, -1);
    assert_int_equal(emg_bullet_body_count(set), 0);
    assert_null(yw.world.getWorldUserInfo());
    emg_bullet_gyros_destroy(set);
}

void test_refusals_table(void **)
{
    using W = YUpWorld;
    using D = emg_bullet_body_def;
    using B = emg_body_def;
    const Case cases[] = {
        {"no set", [](W &, D &, B &) {}, "set", {"NULL"}},
        {"no guard", [](W &, D &d, B &) { d.guard = 0; }, "def", {"emg_bullet_body_def_default"}},
        {"no rigid body", [](W &, D &d, B &) { d.rigid_body = nullptr; }, "rigid_body", {"NULL"}},
        {"no body def", [](W &, D &d, B &) { d.body = nullptr; }, "body", {"NULL"}},
        {"not in the world",
         [](W &w, D &d, B &) { w.world.removeRigidBody(d.rigid_body); },
         "rigid_body",
         {"not in the set's world"}},
        {"static",
         [](W &w, D &d, B &) { d.rigid_body = w.add(0.0, btVector3(0, 0, 0), btVector3(0, 0, 0), btVector3(0, 0, 0)); },
         "rigid_body",
         {"static or kinematic"}},
        {"kinematic",
         [](W &, D &d, B &) {
             d.rigid_body->setCollisionFlags(d.rigid_body->getCollisionFlags() |
                                             btCollisionObject::CF_KINEMATIC_OBJECT);
         },
         "rigid_body",
         {"static or kinematic"}},
        {"linear factor 0.5",
         [](W &, D &d, B &) { d.rigid_body->setLinearFactor(btVector3(1, 0.5, 1)); },
         "rigid_body.linear_factor",
         {"0.5", "0 or 1"}},
        {"angular factor 2",
         [](W &, D &d, B &) { d.rigid_body->setAngularFactor(btVector3(2, 1, 1)); },
         "rigid_body.angular_factor",
         {"(2, 1, 1)"}},
        {"mass", [](W &, D &, B &b) { b.mass = 3.0; }, "body.mass", {"body.mass = 3 kg", "is 2 kg"}},
        {"moments",
         [](W &, D &, B &b) { b.principal_moments[1] = 0.55; },
         "body.principal_moments",
         {"(0.29999999999999999, 0.55000000000000004, 0.69999999999999996)",
          "(0.29999999999999999, 0.5, 0.69999999999999996)"}},
        {"axes",
         [](W &, D &, B &b) {
             const double swap[9] = {0, 1, 0, -1, 0, 0, 0, 0, 1};  // a rotation, not Bullet's
             std::memcpy(b.principal_axes_body, swap, sizeof swap);
         },
         "body.principal_axes_body",
         {"principal_axes_body[0] = 0", "identity"}},
        {"com", [](W &, D &, B &b) { b.com_body[2] = 0.01; }, "body.com_body", {"0.01", "(0, 0, 0)"}},
        {"gravity Z",
         [](W &, D &, B &b) { b.gravity_world[1] = 0, b.gravity_world[2] = -10; },
         "body.gravity_world",
         {"(0, 0, -10)", "(0, -10, 0)"}},
        {"weight not Bullet's",
         [](W &, D &, B &b) { b.engine_applies_weight = 0; },
         "body.engine_applies_weight",
         {"= 0", "allowed: 1"}},
        {"bad def", [](W &, D &, B &b) { b.damping[0] = -1; }, "body.damping", {"emg_bullet_attach_body"}},
    };
    for (const Case &c : cases) check_refused(c);
}

void test_def_from_body_refusals(void **)
{
    YUpWorld yw;
    btRigidBody *fixed = yw.add(0.0, btVector3(0, 0, 0), btVector3(0, 0, 0), btVector3(0, 0, 0));
    emg_body_def bd = emg_body_def_default();
    const emg_body_def before = bd;
    emg_error err;
    assert_int_equal(emg_bullet_body_def_from_body(fixed, &bd, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "body");
    assert_non_null(std::strstr(err.message, "static or kinematic"));
    EMG_ASSERT_NEAR(bd.mass, before.mass, 0);  // unchanged
    for (int i = 0; i < 3; ++i) {
        EMG_ASSERT_NEAR(bd.principal_moments[i], before.principal_moments[i], 0);
        EMG_ASSERT_NEAR(bd.gravity_world[i], before.gravity_world[i], 0);
    }
    assert_int_equal(emg_bullet_body_def_from_body(nullptr, &bd, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "body");
    btRigidBody *rb = yw.add(1.0, btVector3(1, 1, 1), btVector3(0, 0, 0), btVector3(0, 0, 0));
    emg_body_def zeroed{};
    assert_int_equal(emg_bullet_body_def_from_body(rb, &zeroed, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "def");
}

// Once on either path: a body attached as a body or as a gyro is refused by both attaches.
void test_already_attached(void **)
{
    YUpWorld yw;
    btRigidBody *rb = yw.add(2.0, btVector3(0.3, 0.5, 0.7), btVector3(0, 0, 0), btVector3(0, 0, 0));
    emg_bullet_gyros *set = nullptr, *other = nullptr;
    emg_error err;
    assert_int_equal(emg_bullet_gyros_create(&yw.world, nullptr, &set, &err), EMG_OK);
    emg_bullet_gyros_def odef = emg_bullet_gyros_def_default();
    odef.install_callbacks = 0;
    assert_int_equal(emg_bullet_gyros_create(&yw.world, &odef, &other, &err), EMG_OK);
    emg_body_def bd = emg_body_def_default();
    assert_int_equal(emg_bullet_body_def_from_body(rb, &bd, &err), EMG_OK);
    assert_int_equal(attach_or_fail(set, rb, &bd), 0);
    assert_ptr_equal(yw.world.getWorldUserInfo(), set);  // the callbacks are the set's now
    emg_bullet_body_def d = emg_bullet_body_def_default();
    d.rigid_body = rb;
    d.body = &bd;
    int index = 5;
    assert_int_equal(emg_bullet_attach_body(set, &d, &index, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "rigid_body");
    assert_non_null(std::strstr(err.message, "already attached to this set"));
    assert_int_equal(index, -1);
    assert_int_equal(emg_bullet_attach_body(other, &d, &index, &err), EMG_ERR_INVALID);
    assert_non_null(std::strstr(err.message, "already attached to another set"));
    assert_int_equal(emg_bullet_body_count(set), 1);
    assert_int_equal(emg_bullet_detach_body(set, 0, &err), EMG_OK);
    assert_null(yw.world.getWorldUserInfo());  // none left: the callbacks are removed
    assert_int_equal(emg_bullet_detach_body(set, 0, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "index");
    assert_int_equal(attach_or_fail(other, rb, &bd), 0);  // free again
    emg_bullet_gyros_destroy(other);
    emg_bullet_gyros_destroy(set);
}

// emg_bullet_validate names a body whose engine-known fields changed after attach (both values), OK once undone.
void test_validate_bodies(void **)
{
    YUpWorld yw;
    btRigidBody *rb = yw.add(2.0, btVector3(0.3, 0.5, 0.7), btVector3(0, 0, 0), btVector3(0, 0, 0));
    emg_bullet_gyros *set = nullptr;
    emg_error err;
    assert_int_equal(emg_bullet_gyros_create(&yw.world, nullptr, &set, &err), EMG_OK);
    emg_body_def bd = emg_body_def_default();
    assert_int_equal(emg_bullet_body_def_from_body(rb, &bd, &err), EMG_OK);
    attach_or_fail(set, rb, &bd);
    assert_int_equal(emg_bullet_validate(set, &err), EMG_OK);
    rb->setMassProps(3.0, btVector3(0.3, 0.5, 0.7));
    assert_int_equal(emg_bullet_validate(set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "bodies[0].body.mass");
    assert_non_null(std::strstr(err.message, "body.mass = 2 kg but the Bullet body's is 3 kg"));
    rb->setMassProps(2.0, btVector3(0.3, 0.5, 0.7));
    assert_int_equal(emg_bullet_validate(set, &err), EMG_OK);
    rb->setGravity(btVector3(0, 0, -10));
    assert_int_equal(emg_bullet_validate(set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "bodies[0].body.gravity_world");
    rb->setGravity(btVector3(0, -10, 0));
    rb->setAngularFactor(btVector3(1, 0.5, 1));
    assert_int_equal(emg_bullet_validate(set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "bodies[0].rigid_body.factor");
    rb->setAngularFactor(btVector3(1, 1, 1));
    assert_int_equal(emg_bullet_validate(set, &err), EMG_OK);
    emg_bullet_gyros_destroy(set);
}

// A gyro's body is refused by the any-body path (one table for both paths).
void test_gyro_body_refused(void **)
{
    emg_scene scene;
    load_scene("lagrange-top", &scene);
    const double O[3] = {0, 0, 0};
    TestGyro g(scene.gyros[0].model, scene.gyros[0].state0, O);
    emg_error err;
    emg_body_def bd = emg_body_def_default();
    assert_int_equal(emg_bullet_body_def_from_body(g.built.body, &bd, &err), EMG_OK);
    emg_bullet_body_def d = emg_bullet_body_def_default();
    d.rigid_body = g.built.body;
    d.body = &bd;
    int index = 3;
    assert_int_equal(emg_bullet_attach_body(g.set, &d, &index, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "rigid_body");
    assert_non_null(std::strstr(err.message, "emg_bullet_attach_body: this body is already attached to this set"));
    assert_int_equal(index, -1);
    assert_int_equal(emg_bullet_body_count(g.set), 0);
    assert_int_equal(emg_bullet_gyro_count(g.set), 1);
    emg_scene_free(&scene);  // g holds its own copy of the model
}

}  // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_refusals_table),   cmocka_unit_test(test_def_from_body_refusals),
        cmocka_unit_test(test_already_attached), cmocka_unit_test(test_gyro_body_refused),
        cmocka_unit_test(test_validate_bodies),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
