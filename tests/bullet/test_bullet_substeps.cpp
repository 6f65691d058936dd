// The adapter applies the gyro's forces once per INTERNAL substep whatever
// maxSubSteps is: stepSimulation(4h, 4, h) must give the same state as four
// stepSimulation(h, 1, h) calls (to 1e-12), with every torque term on and a
// time-dependent perturbation (so the set's clock must advance per substep).
// A control shows that the comparison can fail: the naive mechanism (add
// forces in a pre-tick callback, no restore) piles them up across substeps.
#include "bullet_fixture.h"

namespace {

constexpr double k_h = 1e-3;
constexpr int k_calls = 50;  // of stepSimulation(4h, 4, h): 200 substeps, 0.2 s

// A time-dependent perturbation [N m, body]: tau = (0.2 sin 3t, 0.1 cos 2t, 0.05 t).
void perturb_fn(const emg_model *, const emg_state *s, double out[3], void *)
{
    out[0] += 0.2 * std::sin(3 * s->t);
    out[1] += 0.1 * std::cos(2 * s->t);
    out[2] += 0.05 * s->t;
}

// Every term at once: the lorentz-strong scene with a Newtonian centre off
// the vertical, damping, an axial torque and the perturbation.
void all_terms_model(emg_model *model, emg_state *s0, double O[3])
{
    emg_scene scene;
    load_scene("lorentz-strong", &scene);
    emg_model_def def = scene.gyros[0].model.def;
    def.newtonian = EMG_NEWTONIAN_N;
    def.newtonian_N = 12;
    def.newtonian_dir_world[0] = 0.3;
    def.newtonian_dir_world[1] = -0.2;
    def.newtonian_dir_world[2] = -1;
    def.I1 = 0.05;
    def.I3 = 0.02;
    def.tau3 = 0.3;
    def.perturb = perturb_fn;
    emg_error err;
    if (emg_model_init(model, &def, &err) != EMG_OK) fail_msg("%s", err.message);
    *s0 = scene.gyros[0].state0;
    O[0] = 0.5;
    O[1] = -0.25;
    O[2] = 1.0;
    emg_scene_free(&scene);
}

// Largest difference between two gyros' full Bullet states (pose, velocities).
double state_difference(const TestGyro &a, const TestGyro &b)
{
    const btRigidBody *ba = a.built.body, *bb = b.built.body;
    const btTransform &ta = ba->getCenterOfMassTransform(), &tb = bb->getCenterOfMassTransform();
    double d = (ta.getOrigin() - tb.getOrigin()).length();
    const btQuaternion qa = ta.getRotation(), qb = tb.getRotation();
    const double dq = std::fmin((qa - qb).length(), (qa + qb).length());
    d = std::fmax(d, dq);
    d = std::fmax(d, (ba->getLinearVelocity() - bb->getLinearVelocity()).length());
    d = std::fmax(d, (ba->getAngularVelocity() - bb->getAngularVelocity()).length());
    return d;
}

void test_four_substeps_equal_four_steps(void **)
{
    emg_model model;
    emg_state s0;
    double O[3];
    all_terms_model(&model, &s0, O);
    TestGyro a(model, s0, O), b(model, s0, O), c(model, s0, O);
    for (int i = 0; i < k_calls; ++i) {
        assert_int_equal(a.tw.world.stepSimulation(4 * k_h, 4, k_h), 4);
        for (int k = 0; k < 4; ++k) assert_int_equal(b.tw.world.stepSimulation(k_h, 1, k_h), 1);
        // A larger maxSubSteps than needed changes nothing either.
        assert_int_equal(c.tw.world.stepSimulation(4 * k_h, 10, k_h), 4);
    }
    emg_error err;
    assert_int_equal(emg_bullet_status(a.set, &err), EMG_OK);
    assert_int_equal(emg_bullet_status(b.set, &err), EMG_OK);
    EMG_ASSERT_NEAR(emg_bullet_time(a.set), emg_bullet_time(b.set), 1e-15);
    EMG_ASSERT_NEAR(emg_bullet_time(a.set), 4 * k_calls * k_h, 1e-12);
    const double d = state_difference(a, b), d10 = state_difference(c, b);
    std::printf("substeps: max state difference (4h,4,h) vs 4 x (h,1,h) after %d substeps = %.17g; "
                "(4h,10,h) vs 4 x (h,1,h) = %.17g\n",
                4 * k_calls, d, d10);
    EMG_ASSERT_NEAR(d, 0.0, 1e-12);
    EMG_ASSERT_NEAR(d10, 0.0, 1e-12);
    // The motion is not trivial: the gyro moved.
    const emg_state sa = a.state();
    double z0[3], z1[3];
    body_axis_world(s0.q, z0);
    body_axis_world(sa.q, z1);
    assert_true(dist3(z0, z1) > 1e-2);
}

// Forces the program applies before stepSimulation act in every substep, as
// in plain Bullet: apply them once before (4h, 4, h) or before each (h, 1, h).
void test_user_forces_before_step_kept(void **)
{
    emg_model model;
    emg_state s0;
    double O[3];
    all_terms_model(&model, &s0, O);
    TestGyro a(model, s0, O), b(model, s0, O);
    const btVector3 f_user(0.3, -0.2, 0.1), t_user(0.05, 0.02, -0.04);
    for (int i = 0; i < k_calls; ++i) {
        a.built.body->applyCentralForce(f_user);
        a.built.body->applyTorque(t_user);
        assert_int_equal(a.tw.world.stepSimulation(4 * k_h, 4, k_h), 4);
        for (int k = 0; k < 4; ++k) {
            b.built.body->applyCentralForce(f_user);
            b.built.body->applyTorque(t_user);
            assert_int_equal(b.tw.world.stepSimulation(k_h, 1, k_h), 1);
        }
    }
    const double d = state_difference(a, b);
    std::printf("substeps with user forces: max state difference = %.17g\n", d);
    EMG_ASSERT_NEAR(d, 0.0, 1e-12);
}

// Control: the naive mechanism (a pre-tick callback that only adds the
// forces) piles them up over the substeps of one stepSimulation; the same
// comparison then fails by far more than 1e-12.
void naive_pre_tick(btDynamicsWorld *world, btScalar dt)
{
    emg_bullet_pre_tick(static_cast<emg_bullet_gyros *>(world->getWorldUserInfo()), dt);
}

void test_naive_pre_tick_piles_up(void **)
{
    emg_model model;
    emg_state s0;
    double O[3];
    all_terms_model(&model, &s0, O);
    emg_bullet_gyros_def gd = emg_bullet_gyros_def_default();
    gd.install_callbacks = 0;
    TestGyro a(model, s0, O, &gd), b(model, s0, O, &gd);
    a.tw.world.setInternalTickCallback(naive_pre_tick, a.set, true);
    b.tw.world.setInternalTickCallback(naive_pre_tick, b.set, true);
    for (int i = 0; i < k_calls; ++i) {
        a.tw.world.stepSimulation(4 * k_h, 4, k_h);
        for (int k = 0; k < 4; ++k) b.tw.world.stepSimulation(k_h, 1, k_h);
    }
    const double d = state_difference(a, b);
    std::printf("naive pre-tick (no restore): max state difference = %.17g\n", d);
    assert_true(d > 1e-6);
    a.tw.world.setInternalTickCallback(nullptr, nullptr, true);
    b.tw.world.setInternalTickCallback(nullptr, nullptr, true);
}

}  // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_four_substeps_equal_four_steps),
        cmocka_unit_test(test_user_forces_before_step_kept),
        cmocka_unit_test(test_naive_pre_tick_piles_up),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
