// The Bullet accurate mode's refusals (emg_bullet_accurate_enable,
// emg_bullet_validate): the constraints and bodies the mode cannot handle
// (what plain Bullet does and the core's step would drop) refused, named by
// field, at enable, at the next substep and in validate. The mode against
// its truths: test_bullet_accurate.cpp.
#include <cstring>

#include "bullet_accurate_fixture.h"

namespace {

void test_refusals(void **)
{
    emg_model m = top_model(0.0);
    const emg_state s0 = top_state(20.0);
    TestWorld tw(m.def.gravity);
    btDiscreteDynamicsWorld *world = &tw.world;
    emg_bullet_gyros *set = nullptr;
    emg_error err;
    assert_int_equal(emg_bullet_gyros_create(world, nullptr, &set, &err), EMG_OK);
    emg_bullet_built b0 = build_at(world, &m, s0, 0.0, 1);
    const int i0 = attach_at(set, &m, b0.body, 0.0, 1);
    // a hinge to another body: refused, with the reason
    btRigidBody other(1.0, nullptr, b0.shape, btVector3(1, 1, 1));
    world->addRigidBody(&other, 0, 0);
    btHingeConstraint hinge(*b0.body, other, btVector3(0, 0, 0), btVector3(0, 0, 1), btVector3(0, 0, 0),
                            btVector3(0, 0, 1));
    world->addConstraint(&hinge);
    assert_int_equal(emg_bullet_accurate_enable(set, i0, nullptr, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[0].body.constraints");
    assert_non_null(std::strstr(err.message, "constraint other than its point constraint"));
    world->removeConstraint(&hinge);
    // no point constraint for a fixed gyro
    world->removeConstraint(b0.joint);
    assert_int_equal(emg_bullet_accurate_enable(set, i0, nullptr, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[0].body.constraints");
    assert_non_null(std::strstr(err.message, "no btPoint2PointConstraint"));
    // a point constraint away from O
    const double zg = m.def.com_offset;
    btPoint2PointConstraint off(*b0.body, btVector3(0, 0, -zg + 0.1));
    world->addConstraint(&off);
    assert_int_equal(emg_bullet_accurate_enable(set, i0, nullptr, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "gyros[0].fixed_point_world");
    world->removeConstraint(&off);
    world->addConstraint(b0.joint, true);
    // bad settings
    emg_accurate_settings bad = emg_accurate_settings_default();
    bad.max_angle_per_substep = -1.0;
    assert_int_equal(emg_bullet_accurate_enable(set, i0, &bad, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "max_angle_per_substep");
    // a body that may sleep
    b0.body->forceActivationState(ACTIVE_TAG);
    assert_int_equal(emg_bullet_accurate_enable(set, i0, nullptr, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[0].body.activation_state");
    assert_non_null(std::strstr(err.message, "ISLAND_SLEEPING"));
    b0.body->forceActivationState(DISABLE_DEACTIVATION);
    assert_int_equal(emg_bullet_accurate_enable(set, i0, nullptr, &err), EMG_OK);
    assert_int_equal(emg_bullet_validate(set, &err), EMG_OK);
    assert_int_equal(world->stepSimulation(kDt60, 1, kDt60), 1);
    assert_int_equal(emg_bullet_status(set, &err), EMG_OK);
    assert_true(emg_bullet_accurate_substeps(set, i0) > 0);
    // enabling again replaces the settings: the substeps follow emg_accurate_substeps with the new ones
    emg_accurate_settings fine = emg_accurate_settings_default();
    fine.max_angle_per_substep = 0.01;
    assert_int_equal(emg_bullet_accurate_enable(set, i0, &fine, &err), EMG_OK);
    assert_int_equal(emg_bullet_accurate_substeps(set, i0), 0);
    emg_bullet_reading before;
    assert_int_equal(emg_bullet_read(set, i0, &before, &err), EMG_OK);
    assert_int_equal(world->stepSimulation(kDt60, 1, kDt60), 1);
    const int n_fine = emg_accurate_substeps(&fine, &m, before.state.w_body, kDt60);
    assert_true(n_fine > 8);
    assert_int_equal(emg_bullet_accurate_substeps(set, i0), n_fine);
    // a constraint added after enable: validate reports it, the next substep records it
    world->addConstraint(&hinge);
    assert_int_equal(emg_bullet_validate(set, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[0].body.constraints");
    assert_int_equal(world->stepSimulation(kDt60, 1, kDt60), 1);
    assert_int_equal(emg_bullet_status(set, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[0].body.constraints");
    world->removeConstraint(&hinge);
    emg_bullet_clear_status(set);
    // deactivation allowed after enable
    b0.body->forceActivationState(ACTIVE_TAG);
    assert_int_equal(emg_bullet_validate(set, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[0].body.activation_state");
    assert_int_equal(world->stepSimulation(kDt60, 1, kDt60), 1);
    assert_int_equal(emg_bullet_status(set, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[0].body.activation_state");
    b0.body->forceActivationState(DISABLE_DEACTIVATION);
    emg_bullet_clear_status(set);
    // damping changed after enable
    b0.body->setDamping(0.5, 0.0);
    assert_int_equal(emg_bullet_validate(set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "gyros[0].body.damping");  // attach's own check comes first
    b0.body->setDamping(0.0, 0.0);
    assert_int_equal(emg_bullet_validate(set, &err), EMG_OK);
    // what plain Bullet does to the body and the core's step would drop (damping, velocity factors), set after
    // enable: the next substep records it and the body keeps Bullet's step, never a silent undamped one
    b0.body->setDamping(0.0, 0.2);
    assert_int_equal(world->stepSimulation(kDt60, 1, kDt60), 1);
    assert_int_equal(emg_bullet_status(set, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[0].body.damping");
    assert_non_null(
        std::strstr(err.message, "gyros[0].body.damping: linear 0, angular 0.2; the accurate mode needs 0"));
    b0.body->setDamping(0.0, 0.0);
    emg_bullet_clear_status(set);
    b0.body->setAngularFactor(btVector3(1, 1, 0.5));
    assert_int_equal(world->stepSimulation(kDt60, 1, kDt60), 1);
    assert_int_equal(emg_bullet_status(set, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[0].body.angular_factor");
    assert_non_null(std::strstr(err.message, "(1, 1, 0.5)"));
    b0.body->setAngularFactor(btVector3(1, 1, 1));
    emg_bullet_clear_status(set);
    // the same at enable, set after attach
    b0.body->setDamping(0.0, 0.2);
    assert_int_equal(emg_bullet_accurate_enable(set, i0, nullptr, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[0].body.damping");
    b0.body->setDamping(0.0, 0.0);
    b0.body->setLinearFactor(btVector3(0, 1, 1));
    assert_int_equal(emg_bullet_accurate_enable(set, i0, nullptr, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[0].body.linear_factor");
    b0.body->setLinearFactor(btVector3(1, 1, 1));
    assert_int_equal(emg_bullet_accurate_enable(set, i0, nullptr, &err), EMG_OK);
    assert_int_equal(world->stepSimulation(kDt60, 1, kDt60), 1);
    assert_int_equal(emg_bullet_status(set, &err), EMG_OK);
    // a free gyro with a point constraint is refused; one with contacts only is not
    emg_bullet_built b1 = build_at(world, &m, s0, 4.0, 1);
    const int i1 = attach_at(set, &m, b1.body, 4.0, 0);
    assert_int_equal(emg_bullet_accurate_enable(set, i1, nullptr, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[1].body.constraints");
    assert_non_null(std::strstr(err.message, "is free"));
    world->removeConstraint(b1.joint);
    assert_int_equal(emg_bullet_accurate_enable(set, i1, nullptr, &err), EMG_OK);
    assert_int_equal(emg_bullet_accurate_disable(set, i1, &err), EMG_OK);
    assert_int_equal(emg_bullet_accurate_substeps(set, i1), 0);
    // kinematic
    b1.body->setCollisionFlags(b1.body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    assert_int_equal(emg_bullet_accurate_enable(set, i1, nullptr, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "gyros[1].body");
    b1.body->setCollisionFlags(b1.body->getCollisionFlags() & ~btCollisionObject::CF_KINEMATIC_OBJECT);
    // bad indices
    assert_int_equal(emg_bullet_accurate_enable(set, 9, nullptr, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "index");
    assert_int_equal(emg_bullet_accurate_disable(set, -1, &err), EMG_ERR_INVALID);
    assert_int_equal(emg_bullet_accurate_substeps(set, 9), 0);
    assert_int_equal(emg_bullet_accurate_substeps(nullptr, 0), 0);
    // detach releases the copy; destroy the rest
    assert_int_equal(emg_bullet_detach(set, i0, &err), EMG_OK);
    assert_int_equal(emg_bullet_accurate_substeps(set, i0), 0);
    assert_int_equal(emg_bullet_accurate_enable(set, i1, nullptr, &err), EMG_OK);
    emg_bullet_gyros_destroy(set);
    world->removeRigidBody(&other);
    emg_bullet_destroy_gyro(world, &b0);
    emg_bullet_destroy_gyro(world, &b1);
}

// Bullet's additional damping (btRigidBodyConstructionInfo::m_additionalDamping, which has no getter and
// scales a slow body's velocities down in applyDamping) would be dropped by the core's step: enable refuses a
// body built with it, naming the field, and takes the same body built without it. Plain Bullet does damp such a
// body: a slow free body (|w| = 0.05 rad/s, below the default threshold 0.1) spun 10 substeps loses w by the
// factor 0.005 each substep.
void test_additional_damping_refused(void **)
{
    emg_model m = top_model(0.0);
    const emg_state s0 = top_state(20.0);
    TestWorld tw(m.def.gravity);
    btDiscreteDynamicsWorld *world = &tw.world;
    emg_bullet_gyros *set = nullptr;
    emg_error err;
    assert_int_equal(emg_bullet_gyros_create(world, nullptr, &set, &err), EMG_OK);
    emg_bullet_built built = build_at(world, &m, s0, 0.0, 0);
    const btScalar mass = 1.0 / built.body->getInvMass();
    const btVector3 inv = built.body->getInvInertiaDiagLocal(), inertia(1.0 / inv.x(), 1.0 / inv.y(), 1.0 / inv.z());
    for (int damped = 0; damped < 2; ++damped) {
        btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, built.shape, inertia);
        info.m_additionalDamping = damped != 0;
        info.m_startWorldTransform = built.body->getWorldTransform();
        btRigidBody body(info);
        body.setAngularVelocity(built.body->getAngularVelocity());
        world->addRigidBody(&body, 0, 0);
        const int index = attach_at(set, &m, &body, 0.0, 0);
        const emg_status st = emg_bullet_accurate_enable(set, index, nullptr, &err);
        if (damped) {
            assert_int_equal(st, EMG_ERR_UNSUPPORTED);
            char field[64];
            std::snprintf(field, sizeof field, "gyros[%d].body.additional_damping", index);
            assert_string_equal(err.field, field);
            assert_non_null(std::strstr(err.message, "m_additionalDamping"));
        } else {
            assert_int_equal(st, EMG_OK);
        }
        assert_int_equal(emg_bullet_detach(set, index, &err), EMG_OK);
        world->removeRigidBody(&body);
        // what plain Bullet does to the same body when it is slow
        btRigidBody slow(info);
        slow.setAngularVelocity(btVector3(0, 0, 0.05));
        slow.applyDamping(kDt60);
        EMG_ASSERT_NEAR(slow.getAngularVelocity().z(), damped ? 0.05 * 0.005 : 0.05, 1e-15);
    }
    emg_bullet_gyros_destroy(set);
    emg_bullet_destroy_gyro(world, &built);
}

}  // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_additional_damping_refused),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
