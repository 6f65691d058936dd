// Shared set-up for the Bullet tests: a double-precision world, a gyro built
// and attached in it, scene loading. Header-only, C++17.
#ifndef EMG_TEST_BULLET_FIXTURE_H
#define EMG_TEST_BULLET_FIXTURE_H

#include <cmath>
#include <cstdio>
#include <cstring>

extern "C" {
#include "emg_test.h"
}
#include "emgyro/bullet.h"
#include "emgyro/emgyro.h"
#include "emgyro/engine.h"
#include "emgyro/scene.h"

// A btDiscreteDynamicsWorld with Z up and the given gravity [m/s^2].
struct TestWorld {
    btDefaultCollisionConfiguration config;
    btCollisionDispatcher dispatcher{&config};
    btDbvtBroadphase broadphase;
    btSequentialImpulseConstraintSolver solver;
    btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
    explicit TestWorld(double g) { world.setGravity(btVector3(0, 0, -g)); }
};

// One gyro built with emg_bullet_build_gyro and attached to a set.
struct TestGyro {
    TestWorld tw;
    emg_bullet_gyros *set = nullptr;
    emg_bullet_built built{};
    int index = -1;
    emg_model model{};

    TestGyro(const emg_model &m, const emg_state &s0, const double O[3], const emg_bullet_gyros_def *gdef = nullptr)
        : tw(m.def.gravity), model(m)
    {
        emg_error err;
        if (emg_bullet_gyros_create(&tw.world, gdef, &set, &err) != EMG_OK) fail_msg("create: %s", err.message);
        emg_bullet_build_def bd = emg_bullet_build_def_default();
        bd.model = &model;
        bd.state0 = s0;
        std::memcpy(bd.fixed_point_world, O, 3 * sizeof(double));
        if (emg_bullet_build_gyro(&tw.world, &bd, &built, &err) != EMG_OK) fail_msg("build: %s", err.message);
        emg_bullet_attach_def ad = emg_bullet_attach_def_default();
        ad.model = &model;
        ad.body = built.body;
        std::memcpy(ad.fixed_point_world, O, 3 * sizeof(double));
        if (emg_bullet_attach(set, &ad, &index, &err) != EMG_OK) fail_msg("attach: %s: %s", err.field, err.message);
    }
    ~TestGyro()
    {
        emg_bullet_gyros_destroy(set);
        emg_bullet_destroy_gyro(&tw.world, &built);
    }
    TestGyro(const TestGyro &) = delete;
    TestGyro &operator=(const TestGyro &) = delete;

    emg_state state() const
    {
        emg_bullet_reading r;
        emg_error err;
        if (emg_bullet_read(set, index, &r, &err) != EMG_OK) fail_msg("read: %s", err.message);
        return r.state;
    }
};

// Load scenes/<name>.json (fails the test on error).
inline void load_scene(const char *name, emg_scene *scene)
{
    char path[512];
    std::snprintf(path, sizeof path, "%s/%s.json", EMGYRO_SCENES_DIR, name);
    emg_error err;
    if (emg_scene_load_file(path, scene, &err) != EMG_OK) fail_msg("load %s: %s", path, err.message);
}

// The body's symmetry axis in world axes.
inline void body_axis_world(const double q[4], double z_world[3])
{
    const double e_z[3] = {0, 0, 1};
    emg_quat_rotate(q, e_z, z_world);
}

inline double dist3(const double a[3], const double b[3])
{
    const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

#endif
