// Bullet's rotation cap: btTransformUtil::integrateTransform limits one
// substep's rotation to pi/4 rad. Truth: a body spinning about its symmetry
// axis with no torque turns by exactly |w| h per step (the exponential map is
// exact there and the gyroscopic term is zero). Below the cap Bullet gives
// |w| h to 1e-12 and nothing is reported; above it Bullet's angle is
// 2 atan(tan(pi/8) |w| h / (pi/4)) (not |w| h, not pi/4), the adapter's
// warning describes it, and with EMG_BULLET_CAP_ERROR emg_bullet_status
// returns EMG_ERR_INVALID (field "h"). The engine reports it through its
// `warning` callback.
#include <cstring>

#include "bullet_fixture.h"

namespace {

constexpr double k_h = 0.01;

emg_model spinner_model()
{
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.5;
    d.mass = 2.0;
    d.com_offset = 0.1;
    d.gravity = 0.0;
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    return m;
}

// Rotation angle [rad] of q0^* q1.
double rotation_angle(const double q0[4], const double q1[4])
{
    const double q0c[4] = {q0[0], -q0[1], -q0[2], -q0[3]};
    double d[4];
    emg_quat_mul(q0c, q1, d);
    const double v = std::sqrt(d[1] * d[1] + d[2] * d[2] + d[3] * d[3]);
    return 2 * std::atan2(v, std::fabs(d[0]));
}

// One step of a gyro spinning at |w| h = angle about its axis.
struct SpinResult {
    double angle;
    long cap_count;
    emg_status status;
    emg_error err;
    bool warned;
};

SpinResult spin_once(double angle, emg_bullet_cap_policy policy)
{
    const emg_model model = spinner_model();
    const double euler0[3] = {0.3, 0.5, 0.2};
    const double w0[3] = {0, 0, angle / k_h};
    emg_state s0;
    emg_error err;
    assert_int_equal(emg_state_from_euler(&s0, 0, euler0, w0, &err), EMG_OK);
    const double O[3] = {0, 0, 0};
    emg_bullet_gyros_def gd = emg_bullet_gyros_def_default();
    gd.cap_policy = policy;
    TestGyro g(model, s0, O, &gd);
    assert_int_equal(g.tw.world.stepSimulation(k_h, 1, k_h), 1);
    const emg_state s1 = g.state();
    SpinResult r{};
    r.angle = rotation_angle(s0.q, s1.q);
    r.cap_count = emg_bullet_cap_exceeded_count(g.set);
    r.status = emg_bullet_status(g.set, &r.err);
    const char *w = emg_bullet_warning(g.set);
    r.warned = w != nullptr;
    if (w) std::printf("warning: %s\n", w);
    // The axis itself stays put: the spin is about it.
    double z0[3], z1[3];
    body_axis_world(s0.q, z0);
    body_axis_world(s1.q, z1);
    EMG_ASSERT_NEAR(dist3(z0, z1), 0.0, 1e-12);
    return r;
}

void test_below_cap_exact_and_silent(void **)
{
    const SpinResult r = spin_once(0.7, EMG_BULLET_CAP_ERROR);
    std::printf("|w| h = 0.7: Bullet's rotation %.17g rad\n", r.angle);
    EMG_ASSERT_NEAR(r.angle, 0.7, 1e-12);
    assert_int_equal(r.cap_count, 0);
    assert_int_equal(r.status, EMG_OK);
    assert_false(r.warned);
}

void test_above_cap_wrong_warned(void **)
{
    const double angle = 1.0;
    const double bullet_angle = 2 * std::atan(std::tan(M_PI / 8) * angle / (M_PI / 4));
    const SpinResult r = spin_once(angle, EMG_BULLET_CAP_WARN);
    std::printf("|w| h = 1.0: Bullet's rotation %.17g rad (its capped formula %.17g, truth 1)\n", r.angle,
                bullet_angle);
    EMG_ASSERT_NEAR(r.angle, bullet_angle, 1e-12);
    assert_true(std::fabs(r.angle - angle) > 0.02);
    assert_int_equal(r.cap_count, 1);
    assert_true(r.warned);
    assert_int_equal(r.status, EMG_OK);  // WARN: reported, not an error
}

void test_above_cap_error_on_request(void **)
{
    const SpinResult r = spin_once(1.0, EMG_BULLET_CAP_ERROR);
    assert_int_equal(r.status, EMG_ERR_INVALID);
    assert_string_equal(r.err.field, "h");
    assert_non_null(std::strstr(r.err.message, "pi/4"));
    std::printf("error: %s\n", r.err.message);
}

// The engine: the lagrange-top scene (|w| about 20 rad/s) at h = 0.03
// (|w| h = 0.6) is silent, at h = 0.05 (|w| h = 1.0) warns.
void test_engine_warning(void **)
{
    emg_scene scene;
    load_scene("lagrange-top", &scene);
    const emg_engine *eng = emg_engine_find("bullet");
    assert_non_null(eng);
    assert_non_null(eng->warning);
    const double hs[2] = {0.03, 0.05};
    for (int k = 0; k < 2; ++k) {
        void *inst = nullptr;
        emg_error err;
        assert_int_equal(eng->create(&scene, &inst, &err), EMG_OK);
        for (int i = 0; i < 3; ++i) assert_int_equal(eng->step(inst, hs[k], &err), EMG_OK);
        const char *w = eng->warning(inst);
        std::printf("engine h = %g: warning %s\n", hs[k], w ? w : "(none)");
        if (k == 0) assert_null(w);
        else assert_non_null(w);
        eng->destroy(inst);
    }
    emg_scene_free(&scene);
}

}  // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_below_cap_exact_and_silent),
        cmocka_unit_test(test_above_cap_wrong_warned),
        cmocka_unit_test(test_above_cap_error_on_request),
        cmocka_unit_test(test_engine_warning),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
