// What the tests of the Bullet accurate mode share (test_bullet_accurate.cpp,
// test_bullet_accurate_refusals.cpp): a charged, damped top with a Newtonian
// term, its start, and a gyro built or attached at a point on the x axis.
// Header-only, C++17.
#ifndef EMG_TEST_BULLET_ACCURATE_FIXTURE_H
#define EMG_TEST_BULLET_ACCURATE_FIXTURE_H

#include "bullet_fixture.h"

constexpr double kDt60 = 1.0 / 60.0;

inline emg_model top_model(double charge)
{
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.3;
    d.mass = 1.0;
    d.com_offset = 0.4;
    d.gravity = 9.81;
    d.charge = charge;
    d.charge_offset = 0.3;
    d.field_world[0] = 0.2;
    d.field_world[2] = 1.0;
    d.newtonian = EMG_NEWTONIAN_N;
    d.newtonian_N = 3.0;
    d.I1 = 0.01;
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    return m;
}

inline emg_state top_state(double spin)
{
    emg_state s;
    const double e0[3] = {0.2, 0.6, 0.1}, w0[3] = {0.4, -0.3, spin};
    emg_error err;
    if (emg_state_from_euler(&s, 0.0, e0, w0, &err) != EMG_OK) fail_msg("%s", err.message);
    return s;
}

inline emg_bullet_built build_at(btDiscreteDynamicsWorld *world, const emg_model *m, const emg_state &s0, double x,
                                 int fixed)
{
    emg_bullet_build_def bd = emg_bullet_build_def_default();
    bd.model = m;
    bd.state0 = s0;
    bd.fixed_point_world[0] = x;
    bd.fixed = fixed;
    bd.collision_group = 1;
    bd.collision_mask = -1;  // it could collide: nothing comes near it
    emg_bullet_built built{};
    emg_error err;
    if (emg_bullet_build_gyro(world, &bd, &built, &err) != EMG_OK) fail_msg("build: %s", err.message);
    return built;
}

inline int attach_at(emg_bullet_gyros *set, const emg_model *m, btRigidBody *body, double x, int fixed)
{
    emg_bullet_attach_def ad = emg_bullet_attach_def_default();
    ad.model = m;
    ad.body = body;
    ad.fixed = fixed;
    ad.fixed_point_world[0] = x;
    int index = -1;
    emg_error err;
    if (emg_bullet_attach(set, &ad, &index, &err) != EMG_OK) fail_msg("attach: %s: %s", err.field, err.message);
    return index;
}

#endif
