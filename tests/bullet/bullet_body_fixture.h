// Shared set-up for the any-body tests (emgyro/bullet_body.h): a Y-up
// world with Bullet HelloWorld's gravity (0, -10, 0), an asymmetric box
// body, and the def of its charge. Header-only, C++17.
#ifndef EMG_TEST_BULLET_BODY_FIXTURE_H
#define EMG_TEST_BULLET_BODY_FIXTURE_H

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

extern "C" {
#include "emg_test.h"
}
#include "emgyro/bullet_body.h"

// A btDiscreteDynamicsWorld with Y up, gravity (0, -10, 0), and its bodies (owned).
struct YUpWorld {
    btDefaultCollisionConfiguration config;
    btCollisionDispatcher dispatcher{&config};
    btDbvtBroadphase broadphase;
    btSequentialImpulseConstraintSolver solver;
    btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
    btBoxShape shape{btVector3(0.1, 0.2, 0.3)};
    std::unique_ptr<btRigidBody> bodies[4];
    int count = 0;
    YUpWorld() { world.setGravity(btVector3(0, -10, 0)); }
    ~YUpWorld()
    {
        for (int i = 0; i < count; ++i) world.removeRigidBody(bodies[i].get());
    }
    YUpWorld(const YUpWorld &) = delete;
    YUpWorld &operator=(const YUpWorld &) = delete;

    // A body of mass `mass` [kg] and principal moments `inertia` [kg m^2]
    // (0 mass: static), added to the world, at a turned pose with the given
    // velocities; gyroscopic force on, never deactivated.
    btRigidBody *add(double mass, const btVector3 &inertia, const btVector3 &v, const btVector3 &w)
    {
        btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, &shape, inertia);
        bodies[count].reset(new btRigidBody(info));
        btRigidBody *b = bodies[count++].get();
        btTransform tr;
        tr.setIdentity();
        tr.setRotation(btQuaternion(btVector3(0.3, -0.5, 0.8).normalized(), 0.9));
        tr.setOrigin(btVector3(0.4, 1.5, -0.7));
        b->setCenterOfMassTransform(tr);
        b->setLinearVelocity(v);
        b->setAngularVelocity(w);
        b->setFlags(b->getFlags() | BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY);
        b->forceActivationState(DISABLE_DEACTIVATION);
        world.addRigidBody(b);
        return b;
    }
};

// The charge the tests give: 0.5 C at (0.1, -0.2, 0.15) m in the body frame, B = (0.3, -1.2, 2) T.
inline void add_charge(emg_body_def *d)
{
    d->charge = 0.5;
    const double r[3] = {0.1, -0.2, 0.15}, B[3] = {0.3, -1.2, 2.0};
    std::memcpy(d->charge_body, r, sizeof r);
    std::memcpy(d->field_world, B, sizeof B);
}

// Attach `rb` with def `bd` (fails the test on a refusal); returns its index.
inline int attach_or_fail(emg_bullet_gyros *set, btRigidBody *rb, const emg_body_def *bd)
{
    emg_bullet_body_def d = emg_bullet_body_def_default();
    d.rigid_body = rb;
    d.body = bd;
    int index = -1;
    emg_error err;
    if (emg_bullet_attach_body(set, &d, &index, &err) != EMG_OK)
        fail_msg("attach_body: %s: %s", err.field, err.message);
    return index;
}

#endif
