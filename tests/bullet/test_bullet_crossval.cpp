// Cross-validation of the "bullet" engine against the core's RK4 (fine-step
// truth, h/16) on the scenes the ODE engine is checked on. Errors measured as
// docs/physics.md section 8 says: the maximum over the run of the world-frame
// symmetry-axis error |z - z_true| and of the body angular velocity error
// |w - w_true|. Bullet's integrator (semi-implicit Euler with the implicit
// gyroscopic term, point constraint at O) is first order: the error ratio for
// h and h/2 must be in [1.7, 2.3], and each error below a bound linear in h,
// K h, with K stated per scene below (about 1.5 x the measured constant).
#include "bullet_fixture.h"

namespace {

constexpr double k_t_end = 2.0;  // s
constexpr double k_h = 1e-3;     // s; and h/2
constexpr int k_truth_sub = 16;  // RK4 steps of h/16 per engine step

struct Errors {
    double axis;  // max |z - z_true| (dimensionless)
    double w;     // max |w_body - w_true| [rad/s]
};

Errors run(const emg_scene &scene, double h)
{
    const emg_engine *eng = emg_engine_find("bullet");
    assert_non_null(eng);
    void *inst = nullptr;
    emg_error err;
    if (eng->create(&scene, &inst, &err) != EMG_OK) fail_msg("create: %s", err.message);
    emg_state truth = scene.gyros[0].state0;
    const emg_model &model = scene.gyros[0].model;
    const long steps = std::lround(k_t_end / h);
    Errors e{0, 0};
    for (long i = 0; i < steps; ++i) {
        if (eng->step(inst, h, &err) != EMG_OK) fail_msg("step: %s", err.message);
        if (emg_rk4_integrate(&model, &truth, h / k_truth_sub, k_truth_sub, &err) != EMG_OK)
            fail_msg("rk4: %s", err.message);
        emg_state s;
        if (eng->read(inst, 0, &s, &err) != EMG_OK) fail_msg("read: %s", err.message);
        double z[3], z_true[3];
        body_axis_world(s.q, z);
        body_axis_world(truth.q, z_true);
        e.axis = std::fmax(e.axis, dist3(z, z_true));
        e.w = std::fmax(e.w, dist3(s.w_body, truth.w_body));
    }
    assert_null(eng->warning(inst));
    emg_engine_stats st;
    eng->stats(inst, &st);
    assert_int_equal(st.steps, steps);
    eng->destroy(inst);
    return e;
}

void check_scene(const char *name, double k_axis, double k_w)
{
    emg_scene scene;
    load_scene(name, &scene);
    const Errors e1 = run(scene, k_h), e2 = run(scene, k_h / 2);
    const double r_axis = e1.axis / e2.axis, r_w = e1.w / e2.w;
    std::printf("%-15s h=%.17g: axis %.17g  w %.17g\n", name, k_h, e1.axis, e1.w);
    std::printf("%-15s h=%.17g: axis %.17g  w %.17g\n", name, k_h / 2, e2.axis, e2.w);
    std::printf("%-15s ratios: axis %.17g  w %.17g; constants e/h: axis %.6g %.6g, w %.6g %.6g\n", name, r_axis, r_w,
                e1.axis / k_h, e2.axis / (k_h / 2), e1.w / k_h, e2.w / (k_h / 2));
    EMG_ASSERT_IN(r_axis, 1.7, 2.3);
    EMG_ASSERT_IN(r_w, 1.7, 2.3);
    EMG_ASSERT_IN(e1.axis, 0.0, k_axis * k_h);
    EMG_ASSERT_IN(e2.axis, 0.0, k_axis * k_h / 2);
    EMG_ASSERT_IN(e1.w, 0.0, k_w * k_h);
    EMG_ASSERT_IN(e2.w, 0.0, k_w * k_h / 2);
    emg_scene_free(&scene);
}

// Bounds K (error <= K h over 2 s), measured constants in parentheses
// (Bullet 3.24 float64): lagrange-top axis 5 (3.3), w 85 (56);
// newtonian axis 4 (2.5), w 25 (15); lorentz-strong axis 11 (6.7-7.0),
// w 185 (113-119); damped axis 5 (3.1-3.2), w 75 (50-52).
void test_lagrange_top(void **) { check_scene("lagrange-top", 5, 85); }
void test_newtonian(void **) { check_scene("newtonian", 4, 25); }
void test_lorentz_strong(void **) { check_scene("lorentz-strong", 11, 185); }
void test_damped(void **) { check_scene("damped", 5, 75); }

// The point constraint holds O to second order: Bullet solves it on
// velocities and corrects the position error with ERP (0.2 here), so the
// drift of O is O(h^2): ratio for h, h/2 in [3.4, 4.6], drift <= 15 h^2 over
// 2 s (measured 9.8 h^2 on lagrange-top).
double max_joint_drift(const emg_scene &scene, double h)
{
    TestGyro g(scene.gyros[0].model, scene.gyros[0].state0, scene.gyros[0].fixed_point);
    double drift = 0;
    const long steps = std::lround(k_t_end / h);
    for (long i = 0; i < steps; ++i) {
        assert_int_equal(g.tw.world.stepSimulation(h, 1, h), 1);
        emg_bullet_reading r;
        emg_error err;
        assert_int_equal(emg_bullet_read(g.set, g.index, &r, &err), EMG_OK);
        drift = std::fmax(drift, r.joint_drift);
    }
    return drift;
}

void test_joint_drift_second_order(void **)
{
    emg_scene scene;
    load_scene("lagrange-top", &scene);
    const double d1 = max_joint_drift(scene, k_h), d2 = max_joint_drift(scene, k_h / 2);
    std::printf("joint drift: h %.17g m, h/2 %.17g m, ratio %.17g, drift/h^2 %.6g %.6g\n", d1, d2, d1 / d2,
                d1 / (k_h * k_h), d2 / (k_h * k_h / 4));
    EMG_ASSERT_IN(d1 / d2, 3.4, 4.6);
    EMG_ASSERT_IN(d1, 0.0, 15 * k_h * k_h);
    EMG_ASSERT_IN(d2, 0.0, 15 * k_h * k_h / 4);
    emg_scene_free(&scene);
}

}  // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lagrange_top),
        cmocka_unit_test(test_newtonian),
        cmocka_unit_test(test_lorentz_strong),
        cmocka_unit_test(test_damped),
        cmocka_unit_test(test_joint_drift_second_order),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
