// The "bullet" engine with several gyros in one world, and its refusals.
// Gyros do not interact (no collisions, forces per body), so each gyro of
// the many-gyros scene must move exactly as it does alone in its own world
// (to 1e-12), also when one gyro has its own gravity (body gravity mode).
// Bad steps and indices are refused with EMG_ERR_INVALID naming the field.
#include <cstring>

#include "bullet_fixture.h"

namespace {

constexpr double k_h = 1e-3;
constexpr int k_steps = 300;

// Run `scene` for k_steps and return gyro i's state.
emg_state run_gyro(const emg_scene &scene, int i)
{
    const emg_engine *eng = emg_engine_find("bullet");
    assert_non_null(eng);
    void *inst = nullptr;
    emg_error err;
    if (eng->create(&scene, &inst, &err) != EMG_OK) fail_msg("create: %s", err.message);
    for (int k = 0; k < k_steps; ++k)
        if (eng->step(inst, k_h, &err) != EMG_OK) fail_msg("step: %s", err.message);
    emg_state s;
    assert_int_equal(eng->read(inst, i, &s, &err), EMG_OK);
    assert_null(eng->warning(inst));
    eng->destroy(inst);
    return s;
}

double state_gap(const emg_state &a, const emg_state &b)
{
    double d = 0;
    for (int k = 0; k < 4; ++k) d = std::fmax(d, std::fabs(a.q[k] - b.q[k]));
    for (int k = 0; k < 3; ++k) d = std::fmax(d, std::fabs(a.w_body[k] - b.w_body[k]));
    return std::fmax(d, std::fabs(a.t - b.t));
}

void check_each_alone(emg_scene &scene, const char *label)
{
    assert_true(scene.gyro_count >= 2);
    for (int i = 0; i < scene.gyro_count; ++i) {
        const emg_state together = run_gyro(scene, i);
        emg_scene alone = scene;  // shares the gyro array; not freed
        alone.gyro_count = 1;
        alone.gyros = &scene.gyros[i];
        const emg_state single = run_gyro(alone, 0);
        const double gap = state_gap(together, single);
        std::printf("%s: gyro %d together vs alone: %.3g\n", label, i, gap);
        EMG_ASSERT_NEAR(gap, 0.0, 1e-12);
        // and it moved
        assert_true(state_gap(together, scene.gyros[i].state0) > 1e-3);
    }
}

void test_many_gyros_each_alone(void **)
{
    emg_scene scene;
    load_scene("many-gyros", &scene);
    check_each_alone(scene, "many-gyros");
    emg_scene_free(&scene);
}

// Gyro 1 under another g: the world keeps gyro 0's, gyro 1 gets its own.
void test_mixed_gravity_each_alone(void **)
{
    emg_scene scene;
    load_scene("many-gyros", &scene);
    emg_model_def def = scene.gyros[1].model.def;
    def.gravity = 3.7;
    emg_error err;
    assert_int_equal(emg_model_init(&scene.gyros[1].model, &def, &err), EMG_OK);
    check_each_alone(scene, "mixed gravity");
    emg_scene_free(&scene);
}

void test_refusals(void **)
{
    emg_scene scene;
    load_scene("lagrange-top", &scene);
    const emg_engine *eng = emg_engine_find("bullet");
    void *inst = nullptr;
    emg_error err;
    assert_int_equal(eng->create(&scene, &inst, &err), EMG_OK);
    const double bad_h[3] = {0.0, -1e-3, NAN};
    for (double h : bad_h) {
        assert_int_equal(eng->step(inst, h, &err), EMG_ERR_INVALID);
        assert_string_equal(err.field, "h");
    }
    emg_state s;
    assert_int_equal(eng->read(inst, 1, &s, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "gyro");
    assert_int_equal(eng->read(inst, -1, &s, &err), EMG_ERR_INVALID);
    eng->destroy(inst);
    eng->destroy(nullptr);
    emg_scene empty = scene;
    empty.gyro_count = 0;
    assert_int_equal(eng->create(&empty, &inst, &err), EMG_ERR_INVALID);
    assert_null(inst);
    emg_scene_free(&scene);
}

}  // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_many_gyros_each_alone),
        cmocka_unit_test(test_mixed_gravity_each_alone),
        cmocka_unit_test(test_refusals),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
