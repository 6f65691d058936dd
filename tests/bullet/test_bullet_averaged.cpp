// The averaged predictor's live monitor per attached body: the deviation of
// a Bullet gyro from its averaged prediction equals the deviation of the
// fine-step RK4 truth from the same prediction, up to Bullet's own error
// (bounded by K h, K from test_bullet_crossval), over the lagrange-top scene
// (eps about 0.02). The deviation itself is O(eps), so it is not zero: the
// comparison checks that the adapter hands the monitor the right state and
// time. Also: no monitor gives EMG_ERR_INVALID (field "monitor").
#include <cstring>

#include "bullet_fixture.h"

namespace {

void test_monitor_matches_truth(void **)
{
    emg_scene scene;
    load_scene("lagrange-top", &scene);
    const emg_model &model = scene.gyros[0].model;
    const double O[3] = {0, 0, 0};
    TestGyro g(model, scene.gyros[0].state0, O);
    emg_error err;
    emg_avg_deviation dev;
    assert_int_equal(emg_bullet_monitor_deviation(g.set, g.index, &dev, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "monitor");

    const double h = 1e-3, t_end = 2.0;
    assert_int_equal(emg_bullet_monitor_start(g.set, g.index, t_end, nullptr, &err), EMG_OK);
    emg_avg avg;
    assert_int_equal(emg_avg_init(&avg, &model, &scene.gyros[0].state0, t_end, &err), EMG_OK);
    emg_state truth = scene.gyros[0].state0;
    double max_dev = 0, max_diff = 0, max_wdiff = 0;
    const long steps = std::lround(t_end / h);
    for (long i = 0; i < steps; ++i) {
        assert_int_equal(g.tw.world.stepSimulation(h, 1, h), 1);
        assert_int_equal(emg_rk4_integrate(&model, &truth, h / 16, 16, &err), EMG_OK);
        emg_avg_deviation d_bullet, d_truth;
        if (emg_bullet_monitor_deviation(g.set, g.index, &d_bullet, &err) != EMG_OK) fail_msg("%s", err.message);
        assert_int_equal(emg_avg_deviation_eval(&avg, &truth, &d_truth, &err), EMG_OK);
        EMG_ASSERT_NEAR(d_bullet.t, truth.t, 1e-12);
        max_dev = std::fmax(max_dev, std::fabs(d_truth.d_axis));
        max_diff = std::fmax(max_diff, std::fabs(d_bullet.d_axis - d_truth.d_axis));
        max_wdiff = std::fmax(max_wdiff, std::fabs(d_bullet.d_w_body - d_truth.d_w_body));
    }
    std::printf("monitor: max RK4 axis deviation from the prediction %.17g rad; max |bullet - RK4| of it "
                "%.17g rad (bound 5 h = %.3g), of the w_body deviation %.17g rad/s (bound 85 h = %.3g)\n",
                max_dev, max_diff, 5 * h, max_wdiff, 85 * h);
    assert_true(max_dev > 1e-4);  // the prediction is only O(eps): the deviation is real
    EMG_ASSERT_IN(max_diff, 0.0, 5 * h);
    EMG_ASSERT_IN(max_wdiff, 0.0, 85 * h);
    assert_non_null(emg_bullet_monitor_predictor(g.set, g.index));
    assert_int_equal(emg_bullet_monitor_stop(g.set, g.index, &err), EMG_OK);
    assert_null(emg_bullet_monitor_predictor(g.set, g.index));
    assert_int_equal(emg_bullet_monitor_deviation(g.set, g.index, &dev, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "monitor");
    emg_scene_free(&scene);
}

}  // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_monitor_matches_truth),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
