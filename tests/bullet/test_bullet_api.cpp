// The adapter's refusals: every bad input to create / build / attach gets
// EMG_ERR_INVALID with the field named, and nothing changes; detach restores
// what attach changed; the run-time precision check passes on this build.
#include <cstring>

#include "bullet_fixture.h"

namespace {

emg_model top_model()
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

struct Fixture {
    TestWorld tw{9.81};
    emg_bullet_gyros *set = nullptr;
    emg_bullet_built built{};
    emg_model model = top_model();
    Fixture()
    {
        emg_error err;
        assert_int_equal(emg_bullet_gyros_create(&tw.world, nullptr, &set, &err), EMG_OK);
        emg_bullet_build_def bd = emg_bullet_build_def_default();
        bd.model = &model;
        const double euler[3] = {0.1, 0.7, 0.2}, w[3] = {0, 0.5, 20};
        assert_int_equal(emg_state_from_euler(&bd.state0, 0, euler, w, &err), EMG_OK);
        assert_int_equal(emg_bullet_build_gyro(&tw.world, &bd, &built, &err), EMG_OK);
    }
    ~Fixture()
    {
        emg_bullet_gyros_destroy(set);
        emg_bullet_destroy_gyro(&tw.world, &built);
    }
    emg_bullet_attach_def def()
    {
        emg_bullet_attach_def ad = emg_bullet_attach_def_default();
        ad.model = &model;
        ad.body = built.body;
        return ad;
    }
    void expect_refused(const emg_bullet_attach_def &ad, const char *field)
    {
        emg_error err;
        int index = 42;
        assert_int_equal(emg_bullet_attach(set, &ad, &index, &err), EMG_ERR_INVALID);
        assert_string_equal(err.field, field);
        assert_int_equal(index, 42);
        assert_int_equal(emg_bullet_gyro_count(set), 0);
        std::printf("refused (%s): %s\n", field, err.message);
    }
};

void test_check_build(void **)
{
    emg_error err;
    assert_int_equal(emg_bullet_check_build(&err), EMG_OK);
}

void test_create_refusals(void **)
{
    TestWorld tw(9.81);
    emg_bullet_gyros *set = nullptr;
    emg_error err;
    assert_int_equal(emg_bullet_gyros_create(nullptr, nullptr, &set, &err), EMG_ERR_INVALID);
    assert_null(set);
    emg_bullet_gyros_def gd = emg_bullet_gyros_def_default();
    gd.t0 = NAN;
    assert_int_equal(emg_bullet_gyros_create(&tw.world, &gd, &set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "t0");
    int dummy = 0;
    tw.world.setWorldUserInfo(&dummy);
    assert_int_equal(emg_bullet_gyros_create(&tw.world, nullptr, &set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "world.user_info");
    gd = emg_bullet_gyros_def_default();
    gd.install_callbacks = 0;  // the program drives the callbacks: allowed
    assert_int_equal(emg_bullet_gyros_create(&tw.world, &gd, &set, &err), EMG_OK);
    assert_ptr_equal(tw.world.getWorldUserInfo(), &dummy);
    emg_bullet_gyros_destroy(set);
    assert_ptr_equal(tw.world.getWorldUserInfo(), &dummy);
}

void test_attach_refusals(void **)
{
    Fixture f;
    btRigidBody *b = f.built.body;
    emg_bullet_attach_def ad = f.def();
    ad.body = nullptr;
    f.expect_refused(ad, "body");

    emg_model other = f.model;
    other.def.mass = 2.0;  // the body has 1 kg
    emg_error err;
    assert_int_equal(emg_model_init(&other, &other.def, &err), EMG_OK);
    ad = f.def();
    ad.model = &other;
    f.expect_refused(ad, "body.mass");

    other = f.model;
    other.def.C = 1.2;
    assert_int_equal(emg_model_init(&other, &other.def, &err), EMG_OK);
    ad.model = &other;
    f.expect_refused(ad, "body.inertia");

    ad = f.def();
    ad.fixed_point_world[2] = 0.01;  // O is at the origin
    f.expect_refused(ad, "body.com");
    ad.fixed_point_world[2] = NAN;
    f.expect_refused(ad, "fixed_point_world");

    // (An out-of-range emg_bullet_weight cannot be made in C++ without
    // undefined behaviour, so attach's check of it is not exercised here.)

    const int flags = b->getFlags();
    b->setFlags(flags & ~BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY);
    f.expect_refused(f.def(), "body.flags");
    b->setFlags(flags);

    b->setDamping(0.1, 0.0);
    f.expect_refused(f.def(), "body.damping");
    b->setDamping(0.0, 0.0);

    b->setAngularFactor(btVector3(1, 1, 0));
    f.expect_refused(f.def(), "body.angular_factor");
    b->setAngularFactor(btVector3(1, 1, 1));

    b->setGravity(btVector3(0, -9.81, 0));  // a Y-up world
    f.expect_refused(f.def(), "body.gravity");
    // ... which the body gravity mode accepts, and detach undoes.
    ad = f.def();
    ad.weight = EMG_BULLET_WEIGHT_BODY_GRAVITY;
    int index = -1;
    assert_int_equal(emg_bullet_attach(f.set, &ad, &index, &err), EMG_OK);
    assert_true(b->getGravity() == btVector3(0, 0, -9.81));
    assert_true((b->getFlags() & BT_DISABLE_WORLD_GRAVITY) != 0);
    assert_int_equal(emg_bullet_attach(f.set, &ad, nullptr, &err), EMG_ERR_INVALID);  // twice
    assert_int_equal(emg_bullet_detach(f.set, index, &err), EMG_OK);
    assert_true(b->getGravity() == btVector3(0, -9.81, 0));
    assert_int_equal(b->getFlags() & BT_DISABLE_WORLD_GRAVITY, 0);
    assert_int_equal(emg_bullet_detach(f.set, index, &err), EMG_ERR_INVALID);
    b->setGravity(btVector3(0, 0, -9.81));

    // A body that is not in the set's world.
    f.tw.world.removeRigidBody(b);
    f.expect_refused(f.def(), "body.world");
    f.tw.world.addRigidBody(b, 0, 0);
    assert_int_equal(emg_bullet_attach(f.set, &ad, &index, &err), EMG_OK);
    assert_int_equal(emg_bullet_gyro_count(f.set), 1);
}

void test_build_refusals(void **)
{
    TestWorld tw(9.81);
    const emg_model model = top_model();
    emg_bullet_build_def bd = emg_bullet_build_def_default();
    bd.model = &model;
    emg_bullet_built built{};
    emg_error err;
    const int n0 = tw.world.getNumCollisionObjects();
    bd.joint_erp = 1.5;
    assert_int_equal(emg_bullet_build_gyro(&tw.world, &bd, &built, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "joint_erp");
    bd.joint_erp = 0.2;
    bd.joint_cfm = -1;
    assert_int_equal(emg_bullet_build_gyro(&tw.world, &bd, &built, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "joint_cfm");
    bd.joint_cfm = 0;
    std::memset(bd.state0.q, 0, sizeof bd.state0.q);
    assert_int_equal(emg_bullet_build_gyro(&tw.world, &bd, &built, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "state0.q");
    bd.state0.q[0] = 1;
    bd.state0.w_body[1] = INFINITY;
    assert_int_equal(emg_bullet_build_gyro(&tw.world, &bd, &built, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "state0.w_body");
    bd.state0.w_body[1] = 0;
    bd.model = nullptr;
    assert_int_equal(emg_bullet_build_gyro(&tw.world, &bd, &built, &err), EMG_ERR_INVALID);
    assert_int_equal(tw.world.getNumCollisionObjects(), n0);
    assert_null(built.body);
    assert_int_equal(tw.world.getNumConstraints(), 0);
}

// The builder's body: origin at the centre of mass O + R (0,0,z_G), inertia
// about it by parallel axes, ERP/CFM on the constraint, implicit gyroscopic
// flag added, velocities of a rigid rotation about O.
void test_built_body(void **)
{
    Fixture f;
    btRigidBody *b = f.built.body;
    const btVector3 inv = b->getInvInertiaDiagLocal();
    EMG_ASSERT_NEAR(1 / inv.x(), 1.0 - 1.0 * 0.4 * 0.4, 1e-14);
    EMG_ASSERT_NEAR(1 / inv.y(), 0.84, 1e-14);
    EMG_ASSERT_NEAR(1 / inv.z(), 1.3, 1e-14);
    assert_true((b->getFlags() & BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY) != 0);
    assert_int_equal(b->getActivationState(), DISABLE_DEACTIVATION);
    EMG_ASSERT_NEAR(f.built.joint->getParam(BT_CONSTRAINT_ERP), 0.2, 0);
    EMG_ASSERT_NEAR(f.built.joint->getParam(BT_CONSTRAINT_CFM), 0.0, 0);
    const btVector3 com = b->getCenterOfMassPosition();
    const btVector3 axis = b->getCenterOfMassTransform().getBasis().getColumn(2);
    EMG_ASSERT_NEAR((com - 0.4 * axis).length(), 0.0, 1e-15);
    // velocity of O (pivot) is zero
    EMG_ASSERT_NEAR(b->getVelocityInLocalPoint(-0.4 * axis).length(), 0.0, 1e-13);
    int index;
    emg_error err;
    emg_bullet_attach_def ad = f.def();
    assert_int_equal(emg_bullet_attach(f.set, &ad, &index, &err), EMG_OK);
    emg_bullet_reading r;
    assert_int_equal(emg_bullet_read(f.set, index, &r, &err), EMG_OK);
    EMG_ASSERT_NEAR(r.joint_drift, 0.0, 1e-15);
    EMG_ASSERT_NEAR(r.euler[1], 0.7, 1e-14);
    EMG_ASSERT_NEAR(r.state.w_body[2], 20.0, 1e-13);
    assert_int_equal(emg_bullet_read(f.set, index + 1, &r, &err), EMG_ERR_INVALID);
    assert_null(emg_bullet_body(f.set, index + 1));
    assert_ptr_equal(emg_bullet_body(f.set, index), b);
}

// A body whose state became non-finite is reported (EMG_ERR_NONFINITE,
// field "gyros[i]") and skipped; reading it is refused.
void test_nonfinite_reported(void **)
{
    Fixture f;
    emg_bullet_attach_def ad = f.def();
    int index;
    emg_error err;
    assert_int_equal(emg_bullet_attach(f.set, &ad, &index, &err), EMG_OK);
    f.tw.world.stepSimulation(1e-3, 1, 1e-3);
    assert_int_equal(emg_bullet_status(f.set, &err), EMG_OK);
    f.built.body->setAngularVelocity(btVector3(NAN, 0, 0));
    f.tw.world.stepSimulation(1e-3, 1, 1e-3);
    assert_int_equal(emg_bullet_status(f.set, &err), EMG_ERR_NONFINITE);
    assert_string_equal(err.field, "gyros[0]");
    std::printf("non-finite: %s\n", err.message);
    emg_bullet_reading r;
    assert_int_equal(emg_bullet_read(f.set, index, &r, &err), EMG_ERR_NONFINITE);
    emg_bullet_clear_status(f.set);
    f.built.body->setAngularVelocity(btVector3(0, 0, 1));
    assert_int_equal(emg_bullet_status(f.set, &err), EMG_OK);
}

}  // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_check_build),     cmocka_unit_test(test_create_refusals),
        cmocka_unit_test(test_attach_refusals), cmocka_unit_test(test_build_refusals),
        cmocka_unit_test(test_built_body),      cmocka_unit_test(test_nonfinite_reported),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
