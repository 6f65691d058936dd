// What the adapter must notice without help: a body taken out of the world
// while attached, the same body in two sets, a blow-up in the step just
// taken, a negative or NaN step, a torque asked of a NaN state, a def that
// did not come from its _default(), a mass changed after attach (through
// emg_bullet_validate), and a set destroyed after its world (an empty set
// touches no Bullet object). Each test failed before the fix it guards.
#include <cstdint>
#include <cstring>
#include <new>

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

emg_state top_state(double wz)
{
    emg_state s;
    emg_error err;
    const double euler[3] = {0.1, 0.7, 0.2}, w[3] = {0, 0.5, wz};
    if (emg_state_from_euler(&s, 0, euler, w, &err) != EMG_OK) fail_msg("%s", err.message);
    return s;
}

const double kOrigin[3] = {0, 0, 0};

// A body removed from the world while attached: the next step's status and
// every read say so (before: EMG_OK with the state frozen at removal).
void test_body_removed_from_world(void **)
{
    const emg_model m = top_model();
    TestGyro tg(m, top_state(20), kOrigin);
    tg.tw.world.stepSimulation(1e-3, 1, 1e-3);
    emg_error err;
    assert_int_equal(emg_bullet_status(tg.set, &err), EMG_OK);
    tg.tw.world.removeConstraint(tg.built.joint);
    tg.tw.world.removeRigidBody(tg.built.body);
    tg.tw.world.stepSimulation(1e-3, 1, 1e-3);
    assert_int_equal(emg_bullet_status(tg.set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "body.world");
    std::printf("removed: %s\n", err.message);
    emg_bullet_reading r;
    assert_int_equal(emg_bullet_read(tg.set, tg.index, &r, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "body.world");
    double tau[3];
    assert_int_equal(emg_bullet_model_torque(tg.set, tg.index, EMG_TERM_ALL, tau, &err), EMG_ERR_INVALID);
    // Put back: reads work again (the set keeps the gyro).
    tg.tw.world.addRigidBody(tg.built.body, 0, 0);
    tg.tw.world.addConstraint(tg.built.joint, true);
    assert_int_equal(emg_bullet_read(tg.set, tg.index, &r, &err), EMG_OK);
    assert_int_equal(err.status, EMG_OK);
    assert_string_equal(err.message, "");
}

// The same body in two sets of one world (install_callbacks = 0 allows a
// second set there) would get its forces twice: the second attach is refused.
void test_body_in_two_sets(void **)
{
    const emg_model m = top_model();
    TestGyro tg(m, top_state(20), kOrigin);
    emg_bullet_gyros_def gd = emg_bullet_gyros_def_default();
    gd.install_callbacks = 0;
    emg_bullet_gyros *other = nullptr;
    emg_error err;
    assert_int_equal(emg_bullet_gyros_create(&tg.tw.world, &gd, &other, &err), EMG_OK);
    emg_bullet_attach_def ad = emg_bullet_attach_def_default();
    ad.model = &tg.model;
    ad.body = tg.built.body;
    assert_int_equal(emg_bullet_attach(other, &ad, nullptr, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "body");
    std::printf("two sets: %s\n", err.message);
    assert_int_equal(emg_bullet_gyro_count(other), 0);
    // Once detached from the first set, the second may take it.
    assert_int_equal(emg_bullet_detach(tg.set, tg.index, &err), EMG_OK);
    int index = -1;
    assert_int_equal(emg_bullet_attach(other, &ad, &index, &err), EMG_OK);
    assert_int_equal(emg_bullet_detach(other, index, &err), EMG_OK);
    emg_bullet_gyros_destroy(other);
    // Attached again to the first set for the fixture's destructor.
    assert_int_equal(emg_bullet_attach(tg.set, &ad, &tg.index, &err), EMG_OK);
}

// A blow-up inside the step: the status after THAT step says NONFINITE
// (before: EMG_OK until the next step's pre-tick looked).
void test_blow_up_reported_by_its_step(void **)
{
    const emg_model m = top_model();
    TestGyro tg(m, top_state(1e150), kOrigin);
    emg_error err;
    assert_int_equal(emg_bullet_status(tg.set, &err), EMG_OK);
    tg.tw.world.stepSimulation(1e-3, 1, 1e-3);
    emg_bullet_reading r;
    assert_int_equal(emg_bullet_read(tg.set, tg.index, &r, &err), EMG_ERR_NONFINITE);
    assert_int_equal(emg_bullet_status(tg.set, &err), EMG_ERR_NONFINITE);
    assert_string_equal(err.field, "gyros[0]");
    std::printf("blow-up: %s\n", err.message);
}

// A negative or NaN step (a variable step, maxSubSteps = 0, hands it to the
// callbacks as the substep): an error status; the set's time neither runs
// backwards nor becomes NaN.
void test_bad_step_sizes(void **)
{
    const emg_model m = top_model();
    const double bad[2] = {-1e-3, NAN};
    for (double dt : bad) {
        TestGyro tg(m, top_state(20), kOrigin);
        tg.tw.world.stepSimulation(1e-3, 0);
        const double t1 = emg_bullet_time(tg.set);
        EMG_ASSERT_NEAR(t1, 1e-3, 1e-18);
        emg_error err;
        assert_int_equal(emg_bullet_status(tg.set, &err), EMG_OK);
        tg.tw.world.stepSimulation(dt, 0);
        assert_int_equal(emg_bullet_status(tg.set, &err), EMG_ERR_INVALID);
        assert_string_equal(err.field, "dt");
        std::printf("dt = %g: %s\n", dt, err.message);
        assert_true(emg_bullet_time(tg.set) == t1);
    }
}

// The model torque of a body whose state is NaN is refused (before: EMG_OK
// with NaN torques).
void test_model_torque_of_nan_state(void **)
{
    const emg_model m = top_model();
    TestGyro tg(m, top_state(20), kOrigin);
    tg.built.body->setAngularVelocity(btVector3(0, NAN, 1));
    double tau[3] = {0, 0, 0};
    emg_error err;
    assert_int_equal(emg_bullet_model_torque(tg.set, tg.index, EMG_TERM_ALL, tau, &err), EMG_ERR_NONFINITE);
    assert_string_equal(err.field, "body");
}

// Defs that did not come from their _default() are refused, naming the
// call to use (a zeroed def would silently mean "no callbacks", "free
// body", "ERP 0").
void test_zeroed_defs_refused(void **)
{
    const emg_model m = top_model();
    TestWorld tw(9.81);
    emg_bullet_gyros *set = nullptr;
    emg_error err;
    emg_bullet_gyros_def gd;
    std::memset(&gd, 0, sizeof gd);
    assert_int_equal(emg_bullet_gyros_create(&tw.world, &gd, &set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "def");
    assert_null(set);
    std::printf("zeroed gyros def: %s\n", err.message);
    assert_int_equal(emg_bullet_gyros_create(&tw.world, nullptr, &set, &err), EMG_OK);

    emg_bullet_build_def bd;
    std::memset(&bd, 0, sizeof bd);
    bd.model = &m;
    bd.state0 = top_state(20);
    emg_bullet_built built{};
    assert_int_equal(emg_bullet_build_gyro(&tw.world, &bd, &built, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "def");
    assert_null(built.body);
    assert_int_equal(tw.world.getNumCollisionObjects(), 0);
    bd = emg_bullet_build_def_default();
    bd.model = &m;
    bd.state0 = top_state(20);
    assert_int_equal(emg_bullet_build_gyro(&tw.world, &bd, &built, &err), EMG_OK);

    emg_bullet_attach_def ad;
    std::memset(&ad, 0, sizeof ad);
    ad.model = &m;
    ad.body = built.body;
    assert_int_equal(emg_bullet_attach(set, &ad, nullptr, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "def");
    assert_int_equal(emg_bullet_gyro_count(set), 0);
    emg_bullet_gyros_destroy(set);
    emg_bullet_destroy_gyro(&tw.world, &built);
}

// What attach checked, changed afterwards, is found by emg_bullet_validate
// (not by the per-substep path, which checks only what is cheap).
void test_validate_finds_changed_body(void **)
{
    const emg_model m = top_model();
    TestGyro tg(m, top_state(20), kOrigin);
    emg_error err;
    assert_int_equal(emg_bullet_validate(tg.set, &err), EMG_OK);
    btVector3 inertia(1.0 - 0.16, 1.0 - 0.16, 1.3);
    tg.built.body->setMassProps(2.0, inertia);
    assert_int_equal(emg_bullet_validate(tg.set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "gyros[0].body.mass");
    std::printf("validate: %s\n", err.message);
    tg.built.body->setMassProps(1.0, inertia);
    assert_int_equal(emg_bullet_validate(tg.set, &err), EMG_OK);
    tg.built.body->setDamping(0.1, 0);
    assert_int_equal(emg_bullet_validate(tg.set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "gyros[0].body.damping");
    tg.built.body->setDamping(0, 0);
}

// A set destroyed after its world: an empty set (never used, or every gyro
// detached) writes nothing into the world's memory. The world lives in a
// buffer we own; after its destructor the buffer is filled with a pattern
// that must survive the set's destroy (before: the destroy wrote the tick
// callbacks into the dead world).
void test_empty_set_destroyed_after_world(void **)
{
    const emg_model m = top_model();
    for (int used = 0; used < 2; ++used) {
        btDefaultCollisionConfiguration config;
        btCollisionDispatcher dispatcher(&config);
        btDbvtBroadphase broadphase;
        btSequentialImpulseConstraintSolver solver;
        alignas(16) static unsigned char buffer[sizeof(btDiscreteDynamicsWorld)];
        btDiscreteDynamicsWorld *world = new (buffer)
            btDiscreteDynamicsWorld(&dispatcher, &broadphase, &solver, &config);
        world->setGravity(btVector3(0, 0, -m.def.gravity));
        emg_bullet_gyros *set = nullptr;
        emg_error err;
        assert_int_equal(emg_bullet_gyros_create(world, nullptr, &set, &err), EMG_OK);
        emg_bullet_built built{};
        if (used) {
            emg_bullet_build_def bd = emg_bullet_build_def_default();
            bd.model = &m;
            bd.state0 = top_state(20);
            assert_int_equal(emg_bullet_build_gyro(world, &bd, &built, &err), EMG_OK);
            emg_bullet_attach_def ad = emg_bullet_attach_def_default();
            ad.model = &m;
            ad.body = built.body;
            int index = -1;
            assert_int_equal(emg_bullet_attach(set, &ad, &index, &err), EMG_OK);
            world->stepSimulation(1e-3, 1, 1e-3);
            assert_int_equal(emg_bullet_detach(set, index, &err), EMG_OK);
            assert_null(world->getWorldUserInfo());
            emg_bullet_destroy_gyro(world, &built);
        }
        world->~btDiscreteDynamicsWorld();
        std::memset(buffer, 0xA5, sizeof buffer);
        emg_bullet_gyros_destroy(set);
        for (size_t i = 0; i < sizeof buffer; ++i)
            if (buffer[i] != 0xA5) fail_msg("used = %d: the set's destroy wrote byte %zu of the dead world", used, i);
    }
}

// The callbacks are the world's only while a gyro is attached: created
// empty, the world keeps no pointer to the set.
void test_callbacks_only_while_attached(void **)
{
    const emg_model m = top_model();
    TestGyro tg(m, top_state(20), kOrigin);
    assert_ptr_equal(tg.tw.world.getWorldUserInfo(), tg.set);
    emg_error err;
    assert_int_equal(emg_bullet_detach(tg.set, tg.index, &err), EMG_OK);
    assert_null(tg.tw.world.getWorldUserInfo());
    emg_bullet_attach_def ad = emg_bullet_attach_def_default();
    ad.model = &tg.model;
    ad.body = tg.built.body;
    assert_int_equal(emg_bullet_attach(tg.set, &ad, &tg.index, &err), EMG_OK);
    assert_ptr_equal(tg.tw.world.getWorldUserInfo(), tg.set);
}

// Indices: detached slots are reused (at their next generation: the old
// index stays invalid), others stay put; 1000 attach/detach cycles keep the
// count exact.
void test_slots_reused(void **)
{
    const emg_model m = top_model();
    TestWorld tw(9.81);
    emg_bullet_gyros *set = nullptr;
    emg_error err;
    assert_int_equal(emg_bullet_gyros_create(&tw.world, nullptr, &set, &err), EMG_OK);
    const int n = 8;
    emg_bullet_built built[n];
    int index[n];
    for (int i = 0; i < n; ++i) {
        emg_bullet_build_def bd = emg_bullet_build_def_default();
        bd.model = &m;
        bd.state0 = top_state(20);
        bd.fixed_point_world[0] = 2.0 * i;
        assert_int_equal(emg_bullet_build_gyro(&tw.world, &bd, &built[i], &err), EMG_OK);
        emg_bullet_attach_def ad = emg_bullet_attach_def_default();
        ad.model = &m;
        ad.body = built[i].body;
        ad.fixed_point_world[0] = 2.0 * i;
        assert_int_equal(emg_bullet_attach(set, &ad, &index[i], &err), EMG_OK);
        assert_int_equal(index[i], i);
    }
    int generation[n] = {0};
    for (int cycle = 0; cycle < 1000; ++cycle) {
        const int k = (cycle * 5) % n;
        const int old_index = index[k];
        assert_int_equal(emg_bullet_detach(set, index[k], &err), EMG_OK);
        assert_int_equal(emg_bullet_detach(set, index[k], &err), EMG_ERR_INVALID);
        assert_int_equal(emg_bullet_gyro_count(set), n - 1);
        emg_bullet_attach_def ad = emg_bullet_attach_def_default();
        ad.model = &m;
        ad.body = built[k].body;
        ad.fixed_point_world[0] = 2.0 * k;
        assert_int_equal(emg_bullet_attach(set, &ad, &index[k], &err), EMG_OK);
        // the same slot (125 detaches each: below the 127 generations), its next generation
        generation[k] += 1;
        assert_int_equal(index[k], k | generation[k] << 24);
        assert_null(emg_bullet_body(set, old_index));
        assert_int_equal(emg_bullet_attach(set, &ad, nullptr, &err), EMG_ERR_INVALID);
        assert_ptr_equal(emg_bullet_body(set, index[k]), built[k].body);
    }
    assert_int_equal(emg_bullet_gyro_count(set), n);
    emg_bullet_gyros_destroy(set);
    for (int i = 0; i < n; ++i) emg_bullet_destroy_gyro(&tw.world, &built[i]);
}

// A stale index after detach and re-attach into the same slot: the new
// gyro's index is slot | 1 << 24 and the old one is refused by every
// function taking an index (EMG_ERR_INVALID, field "index", "was
// detached"), never addressing the new gyro (before: the new gyro got the
// old index back); a fresh set's indices are 0..n-1; one never issued or out
// of range is refused; a slot used for 128 generations is retired, so no
// index repeats.
void test_stale_index_refused(void **)
{
    const emg_model m = top_model();
    TestWorld tw(9.81);
    emg_bullet_gyros *set = nullptr;
    emg_error err;
    assert_int_equal(emg_bullet_gyros_create(&tw.world, nullptr, &set, &err), EMG_OK);
    const int n = 4;
    emg_bullet_built built[n];
    int index[n];
    for (int i = 0; i < n; ++i) {
        emg_bullet_build_def bd = emg_bullet_build_def_default();
        bd.model = &m;
        bd.state0 = top_state(20);
        bd.fixed_point_world[0] = 2.0 * i;
        assert_int_equal(emg_bullet_build_gyro(&tw.world, &bd, &built[i], &err), EMG_OK);
        if (i == n - 1) break;  // the last one is attached after the detach
        emg_bullet_attach_def ad = emg_bullet_attach_def_default();
        ad.model = &m;
        ad.body = built[i].body;
        ad.fixed_point_world[0] = 2.0 * i;
        assert_int_equal(emg_bullet_attach(set, &ad, &index[i], &err), EMG_OK);
        assert_int_equal(index[i], i);
    }
    auto attach = [&](int body, double x) {
        emg_bullet_attach_def ad = emg_bullet_attach_def_default();
        ad.model = &m;
        ad.body = built[body].body;
        ad.fixed_point_world[0] = x;
        int out = -1;
        if (emg_bullet_attach(set, &ad, &out, &err) != EMG_OK) fail_msg("attach: %s: %s", err.field, err.message);
        return out;
    };
    assert_int_equal(emg_bullet_detach(set, 1, &err), EMG_OK);
    const int renewed = attach(n - 1, 2.0 * (n - 1));
    assert_int_equal(renewed, 1 | 1 << 24);
    assert_ptr_equal(emg_bullet_body(set, renewed), built[n - 1].body);
    const int stale = 1;
    emg_bullet_reading r;
    double torque[3];
    emg_avg_deviation dev;
    emg_status st[8];
    emg_error errs[8];
    const char *fn[8] = {"emg_bullet_read",
                         "emg_bullet_model_torque",
                         "emg_bullet_monitor_start",
                         "emg_bullet_monitor_deviation",
                         "emg_bullet_monitor_stop",
                         "emg_bullet_accurate_enable",
                         "emg_bullet_accurate_disable",
                         "emg_bullet_detach"};
    st[0] = emg_bullet_read(set, stale, &r, &errs[0]);
    st[1] = emg_bullet_model_torque(set, stale, EMG_TERM_ALL, torque, &errs[1]);
    st[2] = emg_bullet_monitor_start(set, stale, 1.0, nullptr, &errs[2]);
    st[3] = emg_bullet_monitor_deviation(set, stale, &dev, &errs[3]);
    st[4] = emg_bullet_monitor_stop(set, stale, &errs[4]);
    st[5] = emg_bullet_accurate_enable(set, stale, nullptr, &errs[5]);
    st[6] = emg_bullet_accurate_disable(set, stale, &errs[6]);
    st[7] = emg_bullet_detach(set, stale, &errs[7]);
    for (int k = 0; k < 8; ++k) {
        assert_int_equal(st[k], EMG_ERR_INVALID);
        assert_string_equal(errs[k].field, "index");
        assert_non_null(std::strstr(errs[k].message, fn[k]));
        assert_non_null(std::strstr(errs[k].message, "index 1 was detached"));
    }
    assert_null(emg_bullet_body(set, stale));
    assert_null(emg_bullet_monitor_predictor(set, stale));
    assert_int_equal(emg_bullet_accurate_substeps(set, stale), 0);
    // nothing reached the new gyro; it works by its own index
    assert_int_equal(emg_bullet_gyro_count(set), 3);
    assert_null(emg_bullet_monitor_predictor(set, renewed));
    // never issued, out of range
    assert_int_equal(emg_bullet_read(set, 2 << 24, &r, &err), EMG_ERR_INVALID);
    assert_non_null(std::strstr(err.message, "never issued"));
    assert_int_equal(emg_bullet_read(set, 5000, &r, &err), EMG_ERR_INVALID);
    assert_non_null(std::strstr(err.message, "out of range"));
    assert_int_equal(emg_bullet_read(set, -1, &r, &err), EMG_ERR_INVALID);
    // slot 2 through its 128 generations, then retired
    int issued[129], count = 0, current = 2;
    issued[count++] = current;
    for (int k = 1; k < 128; ++k) {
        assert_int_equal(emg_bullet_detach(set, current, &err), EMG_OK);
        current = attach(2, 4.0);
        assert_int_equal(current, 2 | k << 24);
        issued[count++] = current;
    }
    assert_int_equal(emg_bullet_detach(set, current, &err), EMG_OK);
    current = attach(2, 4.0);
    issued[count++] = current;
    assert_true((current & 0xFFFFFF) != 2);
    for (int a = 0; a < count; ++a)
        for (int b = a + 1; b < count; ++b) assert_true(issued[a] != issued[b]);
    assert_int_equal(emg_bullet_read(set, 2 | 127 << 24, &r, &err), EMG_ERR_INVALID);
    assert_non_null(std::strstr(err.message, "was detached"));
    // (a step moves the bodies off their built poses, which attach checks: last)
    assert_int_equal(emg_bullet_accurate_enable(set, renewed, nullptr, &err), EMG_OK);
    assert_int_equal(tw.world.stepSimulation(1.0 / 60.0, 1, 1.0 / 60.0), 1);
    assert_int_equal(emg_bullet_status(set, &err), EMG_OK);
    assert_true(emg_bullet_accurate_substeps(set, renewed) > 0);
    assert_int_equal(emg_bullet_read(set, renewed, &r, &err), EMG_OK);
    emg_bullet_gyros_destroy(set);
    for (int i = 0; i < n; ++i) emg_bullet_destroy_gyro(&tw.world, &built[i]);
}

}  // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_body_removed_from_world),       cmocka_unit_test(test_body_in_two_sets),
        cmocka_unit_test(test_blow_up_reported_by_its_step),  cmocka_unit_test(test_bad_step_sizes),
        cmocka_unit_test(test_model_torque_of_nan_state),     cmocka_unit_test(test_zeroed_defs_refused),
        cmocka_unit_test(test_validate_finds_changed_body),   cmocka_unit_test(test_empty_set_destroyed_after_world),
        cmocka_unit_test(test_callbacks_only_while_attached), cmocka_unit_test(test_slots_reused),
        cmocka_unit_test(test_stale_index_refused),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
