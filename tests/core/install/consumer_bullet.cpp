// Links against an installed emgyro::bullet (or emgyro-bullet.pc): builds
// the paper's gyro in a btDiscreteDynamicsWorld, steps it 0.5 s with the
// adapter's tick callbacks, and checks that theta stays inside the exact
// nutation bounds of the initial state (emg_nutation_eval) to within a
// first-order step error, and that it moved (the torques were applied).
#include <cmath>
#include <cstdio>
#include <btBulletDynamicsCommon.h>
#include <emgyro/emgyro.h>
#include <emgyro/bullet.h>

int main()
{
    btDefaultCollisionConfiguration config;
    btCollisionDispatcher dispatcher(&config);
    btDbvtBroadphase broadphase;
    btSequentialImpulseConstraintSolver solver;
    btDiscreteDynamicsWorld world(&dispatcher, &broadphase, &solver, &config);
    world.setGravity(btVector3(0, 0, -9.81));
    emg_model_def def = emg_model_def_default();
    def.com_offset = 0.1;
    emg_model model;
    emg_error err;
    if (emg_model_init(&model, &def, &err) != EMG_OK) return std::fprintf(stderr, "%s\n", err.message), 2;
    emg_bullet_build_def build = emg_bullet_build_def_default();
    build.model = &model;
    const double euler[3] = {0.0, 0.5, 0.0}, w_body[3] = {0.0, 0.0, 10.0};
    emg_state_from_euler(&build.state0, 0.0, euler, w_body, nullptr);
    emg_nutation nut;
    if (emg_nutation_eval(&model, &build.state0, &nut, &err) != EMG_OK)
        return std::fprintf(stderr, "%s\n", err.message), 2;
    emg_bullet_built built;
    if (emg_bullet_build_gyro(&world, &build, &built, &err) != EMG_OK)
        return std::fprintf(stderr, "%s\n", err.message), 2;
    emg_bullet_gyros_def set_def = emg_bullet_gyros_def_default();
    emg_bullet_gyros *gyros = nullptr;
    if (emg_bullet_gyros_create(&world, &set_def, &gyros, &err) != EMG_OK)
        return std::fprintf(stderr, "%s\n", err.message), 2;
    emg_bullet_attach_def att = emg_bullet_attach_def_default();
    att.model = &model;
    att.body = built.body;
    if (emg_bullet_attach(gyros, &att, nullptr, &err) != EMG_OK) return std::fprintf(stderr, "%s\n", err.message), 2;
    const double h = 1e-3;
    double theta_lo = 10.0, theta_hi = -10.0;
    for (int i = 0; i < 500; ++i) {
        world.stepSimulation(h, 1, h);
        emg_bullet_reading r;
        if (emg_bullet_read(gyros, 0, &r, &err) != EMG_OK) return std::fprintf(stderr, "%s\n", err.message), 2;
        theta_lo = std::fmin(theta_lo, r.euler[1]);
        theta_hi = std::fmax(theta_hi, r.euler[1]);
    }
    std::printf("emgyro-bullet: theta in [%.6f, %.6f], exact bounds [%.6f, %.6f]\n", theta_lo, theta_hi, nut.theta_min,
                nut.theta_max);
    int rc = (theta_lo > nut.theta_min - 1e-3 && theta_hi < nut.theta_max + 1e-3 && theta_hi - theta_lo > 1e-4) ? 0 : 1;
    emg_bullet_gyros_destroy(gyros);
    emg_bullet_destroy_gyro(&world, &built);
    return rc;
}
