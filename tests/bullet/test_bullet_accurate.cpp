// The Bullet accurate mode (emg_bullet_accurate_*), against truths:
// - an isolated gyro (nothing but its point constraint acts on it) takes
//   the core's step: the body is emg_accurate_advance's (fixed) and
//   emg_accurate_advance_free's (free) step bit for bit, and their chains to
//   2e-13, in a world with other bodies (boxes landing on a floor far away,
//   a plain gyro), with one internal substep per stepSimulation and with four;
// - what else acts on the body makes its copy step, and is kept: a force and
//   torque of the program's own (the core's step under that load), a ball's
//   contact whichever side of the manifold the gyro is (plain Bullet's push),
//   a world's action (its impulses); a stepped copy steps bit for bit the
//   same beside skipping, stepped and plain gyros;
// - the averaged monitor in accurate mode reports the core's deviation;
// - a free gyro's substeps and w_body by hand.
// The refusals: test_bullet_accurate_refusals.cpp.
#include <cstring>
#include <memory>
#include <vector>

#include "bullet_accurate_fixture.h"

namespace {

// A world with a floor and boxes landing on it far from the gyros.
struct BusyWorld {
    TestWorld tw;
    btBoxShape floor_shape{btVector3(5, 5, 0.5)};
    btBoxShape box_shape{btVector3(0.25, 0.25, 0.25)};
    std::unique_ptr<btRigidBody> floor;
    std::vector<std::unique_ptr<btRigidBody>> boxes;

    explicit BusyWorld(double g) : tw(g)
    {
        floor.reset(new btRigidBody(0, nullptr, &floor_shape));
        floor->setWorldTransform(btTransform(btQuaternion::getIdentity(), btVector3(-20, 0, -0.5)));
        tw.world.addRigidBody(floor.get());
        for (int b = 0; b < 3; ++b) {
            btVector3 inertia;
            box_shape.calculateLocalInertia(2.0, inertia);
            boxes.emplace_back(new btRigidBody(2.0, nullptr, &box_shape, inertia));
            btRigidBody *box = boxes.back().get();
            box->setWorldTransform(btTransform(btQuaternion(0.1 * b, 0.2, 0.3), btVector3(-21.0 + b, 0.0, 0.5 + b)));
            box->setAngularVelocity(btVector3(1, 2, 3));
            tw.world.addRigidBody(box);
        }
    }
    ~BusyWorld()
    {
        for (auto &b : boxes) tw.world.removeRigidBody(b.get());
        tw.world.removeRigidBody(floor.get());
    }
};

// The body's free state (centre of mass, orientation, w_body).
emg_free_state free_state_of(const btRigidBody *body, double t)
{
    emg_free_state s{};
    s.t = t;
    const btTransform &tr = body->getCenterOfMassTransform();
    const btQuaternion q = tr.getRotation();
    s.q[0] = q.w();
    s.q[1] = q.x();
    s.q[2] = q.y();
    s.q[3] = q.z();
    const btVector3 wb = tr.getBasis().transpose() * body->getAngularVelocity();
    for (int k = 0; k < 3; ++k) {
        s.x_cm_world[k] = tr.getOrigin()[k];
        s.v_cm_world[k] = body->getLinearVelocity()[k];
        s.w_body[k] = wb[k];
    }
    return s;
}

double quat_diff(const double a[4], const double b[4])
{
    const double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    const double sign = dot < 0 ? -1.0 : 1.0;
    double d = 0;
    for (int i = 0; i < 4; ++i) d = std::fmax(d, std::fabs(a[i] - sign * b[i]));
    return d;
}

// Largest difference of the quaternions and of w_body relative to |w_body|.
double state_rel_diff(const emg_state &a, const emg_state &b)
{
    double d = quat_diff(a.q, b.q);
    for (int i = 0; i < 3; ++i) d = std::fmax(d, std::fabs(a.w_body[i] - b.w_body[i]) / emg_vec3_norm(b.w_body));
    return d;
}

// The same for free states, with the position and velocity relative to their scale.
double free_rel_diff(const emg_free_state &a, const emg_free_state &b)
{
    double d = quat_diff(a.q, b.q);
    const double xs = 1 + emg_vec3_norm(b.x_cm_world), vs = 1 + emg_vec3_norm(b.v_cm_world);
    for (int i = 0; i < 3; ++i) {
        d = std::fmax(d, std::fabs(a.w_body[i] - b.w_body[i]) / emg_vec3_norm(b.w_body));
        d = std::fmax(d, std::fabs(a.x_cm_world[i] - b.x_cm_world[i]) / xs);
        d = std::fmax(d, std::fabs(a.v_cm_world[i] - b.v_cm_world[i]) / vs);
    }
    return d;
}

// The core's rotation in Bullet's representation: the matrix of q (w, x, y, z).
btMatrix3x3 basis_of(const double q[4]) { return btMatrix3x3(btQuaternion(q[1], q[2], q[3], q[0])); }

bool same_vec(const btVector3 &a, const btVector3 &b) { return a.x() == b.x() && a.y() == b.y() && a.z() == b.z(); }

// True if the fixed body is the core state s bit for bit, as Bullet holds
// it: the matrix of s.q, w = R w_body, the centre of mass at O + R (0, 0, z_G)
// moving at w x R (0, 0, z_G).
bool fixed_body_is(const btRigidBody *body, const emg_state &s, const btVector3 &o_world, double zg)
{
    const btMatrix3x3 R = basis_of(s.q);
    const btTransform &tr = body->getCenterOfMassTransform();
    const btVector3 w = R * btVector3(s.w_body[0], s.w_body[1], s.w_body[2]), com_rel = R * btVector3(0, 0, zg);
    bool same = same_vec(body->getAngularVelocity(), w) && same_vec(tr.getOrigin(), o_world + com_rel) &&
        same_vec(body->getLinearVelocity(), w.cross(com_rel));
    for (int r = 0; r < 3; ++r) same = same && same_vec(tr.getBasis()[r], R[r]);
    return same;
}

// The same for a free body and the core's free state.
bool free_body_is(const btRigidBody *body, const emg_free_state &s)
{
    const btMatrix3x3 R = basis_of(s.q);
    const btTransform &tr = body->getCenterOfMassTransform();
    const btVector3 w = R * btVector3(s.w_body[0], s.w_body[1], s.w_body[2]);
    bool same = same_vec(body->getAngularVelocity(), w) &&
        same_vec(tr.getOrigin(), btVector3(s.x_cm_world[0], s.x_cm_world[1], s.x_cm_world[2])) &&
        same_vec(body->getLinearVelocity(), btVector3(s.v_cm_world[0], s.v_cm_world[1], s.v_cm_world[2]));
    for (int r = 0; r < 3; ++r) same = same && same_vec(tr.getBasis()[r], R[r]);
    return same;
}

// An isolated accurate gyro (fixed and free) next to a plain one and the
// boxes; `internal` internal substeps of kDt60 per stepSimulation. Nothing
// but its own point constraint acts on it, so the adapter gives it the
// core's step: with one internal substep per call the body is the core's
// step from its state before the call bit for bit (with four, the body's
// rotation matrix between them rounds the quaternion: 6e-16).
void isolated_run(int internal)
{
    emg_model m = top_model(5.0);
    const emg_state s0 = top_state(25.0);
    BusyWorld bw(m.def.gravity);
    btDiscreteDynamicsWorld *world = &bw.tw.world;
    emg_bullet_gyros *set = nullptr;
    emg_error err;
    assert_int_equal(emg_bullet_gyros_create(world, nullptr, &set, &err), EMG_OK);
    emg_bullet_built fixed_b = build_at(world, &m, s0, 0.0, 1);
    emg_bullet_built plain_b = build_at(world, &m, s0, 5.0, 1);
    emg_bullet_built free_b = build_at(world, &m, s0, 10.0, 0);
    const int i_fixed = attach_at(set, &m, fixed_b.body, 0.0, 1);
    const int i_plain = attach_at(set, &m, plain_b.body, 5.0, 1);
    const int i_free = attach_at(set, &m, free_b.body, 10.0, 0);
    assert_int_equal(emg_bullet_accurate_enable(set, i_fixed, nullptr, &err), EMG_OK);
    assert_int_equal(emg_bullet_accurate_enable(set, i_free, nullptr, &err), EMG_OK);
    const emg_accurate_settings settings = emg_accurate_settings_default();
    emg_state chain = s0;
    emg_free_state free_chain = free_state_of(free_b.body, 0.0);
    double worst_step = 0, worst_chain = 0, worst_free_step = 0, worst_free_chain = 0, plain_gap = 0;
    int exact_fixed = 0, exact_free = 0;
    const btVector3 o_fixed(0, 0, 0);
    const int frames = 240 / internal;
    for (int frame = 0; frame < frames; ++frame) {
        const double t = frame * internal * kDt60;
        emg_bullet_reading before;
        assert_int_equal(emg_bullet_read(set, i_fixed, &before, &err), EMG_OK);
        emg_free_state free_before = free_state_of(free_b.body, t);
        assert_int_equal(world->stepSimulation(internal * kDt60, internal, kDt60), internal);
        assert_int_equal(emg_bullet_status(set, &err), EMG_OK);
        emg_bullet_reading r;
        assert_int_equal(emg_bullet_read(set, i_fixed, &r, &err), EMG_OK);
        // this frame: the core's steps from the body's state before it
        emg_state one = before.state;
        emg_free_state free_one = free_before;
        int n = 0, n_free = 0;
        for (int k = 0; k < internal; ++k) {
            assert_int_equal(emg_accurate_advance(&m, &settings, &one, kDt60, &n, nullptr), EMG_OK);
            assert_int_equal(emg_accurate_advance_free(&m, &settings, &free_one, kDt60, &n_free, nullptr), EMG_OK);
            chain.t = free_chain.t = t + k * kDt60;
            assert_int_equal(emg_accurate_advance(&m, &settings, &chain, kDt60, nullptr, nullptr), EMG_OK);
            assert_int_equal(emg_accurate_advance_free(&m, &settings, &free_chain, kDt60, nullptr, nullptr), EMG_OK);
        }
        exact_fixed += fixed_body_is(fixed_b.body, one, o_fixed, m.def.com_offset);
        exact_free += free_body_is(free_b.body, free_one);
        assert_int_equal(emg_bullet_accurate_substeps(set, i_fixed), n);
        assert_int_equal(emg_bullet_accurate_substeps(set, i_free), n_free);
        worst_step = std::fmax(worst_step, state_rel_diff(r.state, one));
        worst_chain = std::fmax(worst_chain, state_rel_diff(r.state, chain));
        const emg_free_state fs = free_state_of(free_b.body, t + internal * kDt60);
        worst_free_step = std::fmax(worst_free_step, free_rel_diff(fs, free_one));
        worst_free_chain = std::fmax(worst_free_chain, free_rel_diff(fs, free_chain));
        // the body stays on its pivot where the core's state puts it
        assert_true(r.joint_drift <= 1e-12);
        emg_bullet_reading rp;
        assert_int_equal(emg_bullet_read(set, i_plain, &rp, &err), EMG_OK);
        plain_gap = std::fmax(plain_gap, state_rel_diff(rp.state, chain));
    }
    print_message("%d internal substep(s) per call: fixed vs the core per frame %.3e, chain %.3e; free per frame "
                  "%.3e, chain %.3e; the plain gyro is %.3e away; frames the core's bit for bit: fixed %d, free %d "
                  "of %d\n",
                  internal, worst_step, worst_chain, worst_free_step, worst_free_chain, plain_gap, exact_fixed,
                  exact_free, frames);
    if (internal == 1) {
        assert_int_equal(exact_fixed, frames);
        assert_int_equal(exact_free, frames);
    }
    // the quaternion read back from the body's matrix: round-off of one conversion per substep
    assert_true(worst_step <= 1e-15);
    assert_true(worst_free_step <= 1e-15);
    assert_true(worst_chain <= 2e-13);
    assert_true(worst_free_chain <= 2e-13);
    assert_true(plain_gap > 1e-3);  // the correction is what makes the difference
    assert_int_equal(emg_bullet_accurate_substeps(set, i_plain), 0);
    // the boxes moved: the world's solver had their contacts to solve
    assert_true(bw.boxes[0]->getCenterOfMassPosition().z() < 0.3);
    emg_bullet_gyros_destroy(set);
    emg_bullet_destroy_gyro(world, &fixed_b);
    emg_bullet_destroy_gyro(world, &plain_b);
    emg_bullet_destroy_gyro(world, &free_b);
}

void test_isolated_gyro_is_the_core_step_by_step(void **)
{
    isolated_run(1);
    isolated_run(4);
}

// The program's own force and torque on accurate gyros (applyCentralForce
// and applyTorque before each stepSimulation, in a world with other bodies)
// are not dropped: each frame, the free gyro is the core's step under that
// load (emg_accurate_advance_free_loaded) and the fixed one the core's step
// under the torque about O (emg_accurate_advance_loaded), to 1e-12 (measured
// 6e-16), where the core's step without the load (what skipping the copy's
// step would give) is 1e-4 and 2e-4 away.
void test_user_loads_are_kept(void **)
{
    emg_model m = top_model(5.0);
    const emg_state s0 = top_state(25.0);
    BusyWorld bw(m.def.gravity);
    btDiscreteDynamicsWorld *world = &bw.tw.world;
    emg_bullet_gyros *set = nullptr;
    emg_error err;
    assert_int_equal(emg_bullet_gyros_create(world, nullptr, &set, &err), EMG_OK);
    emg_bullet_built fixed_b = build_at(world, &m, s0, 0.0, 1);
    emg_bullet_built free_b = build_at(world, &m, s0, 10.0, 0);
    const int i_fixed = attach_at(set, &m, fixed_b.body, 0.0, 1);
    const int i_free = attach_at(set, &m, free_b.body, 10.0, 0);
    assert_int_equal(emg_bullet_accurate_enable(set, i_fixed, nullptr, &err), EMG_OK);
    assert_int_equal(emg_bullet_accurate_enable(set, i_free, nullptr, &err), EMG_OK);
    const emg_accurate_settings settings = emg_accurate_settings_default();
    emg_accurate_load load{};
    const double force[3] = {0.5, -0.3, 2.0}, torque[3] = {0.2, 0.1, -0.3};
    std::memcpy(load.force_world, force, sizeof force);
    std::memcpy(load.torque_world, torque, sizeof torque);
    double free_loaded = 0, free_bare = 0, fixed_loaded = 0, fixed_bare = 0;
    for (int frame = 0; frame < 120; ++frame) {
        const double t = frame * kDt60;
        emg_bullet_reading before;
        assert_int_equal(emg_bullet_read(set, i_fixed, &before, &err), EMG_OK);
        const emg_free_state free_before = free_state_of(free_b.body, t);
        free_b.body->applyCentralForce(btVector3(force[0], force[1], force[2]));
        free_b.body->applyTorque(btVector3(torque[0], torque[1], torque[2]));
        fixed_b.body->applyTorque(btVector3(torque[0], torque[1], torque[2]));
        assert_int_equal(world->stepSimulation(kDt60, 1, kDt60), 1);
        assert_int_equal(emg_bullet_status(set, &err), EMG_OK);
        emg_free_state fl = free_before, fb = free_before;
        assert_int_equal(emg_accurate_advance_free_loaded(&m, &settings, &fl, kDt60, &load, nullptr, nullptr), EMG_OK);
        assert_int_equal(emg_accurate_advance_free(&m, &settings, &fb, kDt60, nullptr, nullptr), EMG_OK);
        const emg_free_state fs = free_state_of(free_b.body, t + kDt60);
        free_loaded = std::fmax(free_loaded, free_rel_diff(fs, fl));
        free_bare = std::fmax(free_bare, free_rel_diff(fs, fb));
        emg_state sl = before.state, sb = before.state;
        assert_int_equal(emg_accurate_advance_loaded(&m, &settings, &sl, kDt60, &load, nullptr, nullptr), EMG_OK);
        assert_int_equal(emg_accurate_advance(&m, &settings, &sb, kDt60, nullptr, nullptr), EMG_OK);
        emg_bullet_reading r;
        assert_int_equal(emg_bullet_read(set, i_fixed, &r, &err), EMG_OK);
        fixed_loaded = std::fmax(fixed_loaded, state_rel_diff(r.state, sl));
        fixed_bare = std::fmax(fixed_bare, state_rel_diff(r.state, sb));
    }
    print_message("user loads, per frame: free vs the loaded core %.3e (vs the core without them %.3e); fixed vs the "
                  "loaded core %.3e (without %.3e)\n",
                  free_loaded, free_bare, fixed_loaded, fixed_bare);
    assert_true(free_loaded <= 1e-12);
    assert_true(free_bare > 1e-4);
    assert_true(fixed_loaded <= 1e-12);
    assert_true(fixed_bare > 1e-5);
    emg_bullet_gyros_destroy(set);
    emg_bullet_destroy_gyro(world, &fixed_b);
    emg_bullet_destroy_gyro(world, &free_b);
}

// A gyro whose copy is stepped (a torque of the program's own every other
// frame) steps bit for bit the same whether the set's other accurate gyro
// skips its copy's step (isolated), has it stepped too (a torque of its
// own), or is a plain gyro: the copies left out of the private world's step
// do not change the ones in it.
void test_stepped_copy_is_independent_of_the_others(void **)
{
    emg_model m = top_model(5.0);
    const emg_state s0 = top_state(25.0);
    const btVector3 torque(0.2, 0.1, -0.3);
    std::vector<btTransform> poses[3];
    std::vector<btVector3> spins[3];
    for (int mode = 0; mode < 3; ++mode) {  // the other gyro: 0 skips, 1 is stepped, 2 is plain
        TestWorld tw(m.def.gravity);
        btDiscreteDynamicsWorld *world = &tw.world;
        emg_bullet_gyros *set = nullptr;
        emg_error err;
        assert_int_equal(emg_bullet_gyros_create(world, nullptr, &set, &err), EMG_OK);
        emg_bullet_built x_b = build_at(world, &m, s0, 0.0, 1);
        emg_bullet_built y_b = build_at(world, &m, s0, 5.0, 1);
        const int i_x = attach_at(set, &m, x_b.body, 0.0, 1);
        const int i_y = attach_at(set, &m, y_b.body, 5.0, 1);
        assert_int_equal(emg_bullet_accurate_enable(set, i_x, nullptr, &err), EMG_OK);
        if (mode != 2) assert_int_equal(emg_bullet_accurate_enable(set, i_y, nullptr, &err), EMG_OK);
        for (int frame = 0; frame < 60; ++frame) {
            if (frame % 2 == 0) x_b.body->applyTorque(torque);
            if (mode == 1) y_b.body->applyTorque(-torque);
            assert_int_equal(world->stepSimulation(kDt60, 1, kDt60), 1);
            assert_int_equal(emg_bullet_status(set, &err), EMG_OK);
            poses[mode].push_back(x_b.body->getCenterOfMassTransform());
            spins[mode].push_back(x_b.body->getAngularVelocity());
        }
        emg_bullet_gyros_destroy(set);
        emg_bullet_destroy_gyro(world, &x_b);
        emg_bullet_destroy_gyro(world, &y_b);
    }
    int same[2] = {0, 0};
    for (int mode = 1; mode < 3; ++mode)
        for (size_t k = 0; k < poses[0].size(); ++k) {
            bool eq = same_vec(spins[mode][k], spins[0][k]) &&
                same_vec(poses[mode][k].getOrigin(), poses[0][k].getOrigin());
            for (int r = 0; r < 3; ++r) eq = eq && same_vec(poses[mode][k].getBasis()[r], poses[0][k].getBasis()[r]);
            same[mode - 1] += eq;
        }
    print_message("frames equal bit for bit to those beside a skipping gyro: beside a stepped one %d, beside a plain "
                  "one %d of %zu\n",
                  same[0], same[1], poses[0].size());
    assert_int_equal(same[0], static_cast<int>(poses[0].size()));
    assert_int_equal(same[1], static_cast<int>(poses[0].size()));
}

// A ball thrown at a free accurate gyro, added to the world before the
// gyro (the contact manifold lists the ball first) or after it (the gyro
// first): the contact is seen either way, and the gyro takes the ball's
// push as plain Bullet gives it (its centre of mass velocity at the end
// within 15 % of plain Bullet's push, measured 5 %; a contact not seen would
// leave it in free fall). Returns how the manifold listed the gyro (0 or 1).
int ball_run(bool ball_first, bool accurate, btVector3 *v_end, btVector3 *v_free_fall)
{
    emg_model m = top_model(0.0);
    const emg_state s0 = top_state(25.0);
    TestWorld tw(m.def.gravity);
    btDiscreteDynamicsWorld *world = &tw.world;
    btSphereShape ball_shape(0.2);
    btVector3 ball_inertia;
    ball_shape.calculateLocalInertia(2.0, ball_inertia);
    btRigidBody ball(2.0, nullptr, &ball_shape, ball_inertia);
    ball.setWorldTransform(btTransform(btQuaternion::getIdentity(), btVector3(-4.0, 0.0, 0.4)));
    ball.setLinearVelocity(btVector3(6.0, 0.0, 0.0));
    ball.forceActivationState(DISABLE_DEACTIVATION);
    if (ball_first) world->addRigidBody(&ball);
    emg_bullet_gyros *set = nullptr;
    emg_error err;
    assert_int_equal(emg_bullet_gyros_create(world, nullptr, &set, &err), EMG_OK);
    emg_bullet_built b = build_at(world, &m, s0, 0.0, 0);
    if (!ball_first) world->addRigidBody(&ball);
    const int i = attach_at(set, &m, b.body, 0.0, 0);
    if (accurate) assert_int_equal(emg_bullet_accurate_enable(set, i, nullptr, &err), EMG_OK);
    const btVector3 v0 = b.body->getLinearVelocity();
    int gyro_is = -1, frames = 90;
    for (int frame = 0; frame < frames; ++frame) {
        assert_int_equal(world->stepSimulation(kDt60, 1, kDt60), 1);
        assert_int_equal(emg_bullet_status(set, &err), EMG_OK);
        for (int k = 0; k < tw.dispatcher.getNumManifolds(); ++k) {
            const btPersistentManifold *mf = tw.dispatcher.getManifoldByIndexInternal(k);
            if (mf->getNumContacts() > 0) gyro_is = mf->getBody0() == b.body ? 0 : 1;
        }
    }
    *v_end = b.body->getLinearVelocity();
    *v_free_fall = v0 + btVector3(0, 0, -m.def.gravity * frames * kDt60);
    emg_bullet_gyros_destroy(set);
    emg_bullet_destroy_gyro(world, &b);
    world->removeRigidBody(&ball);
    return gyro_is;
}

void test_contact_seen_in_either_manifold_order(void **)
{
    for (int first = 0; first < 2; ++first) {
        btVector3 v_acc, v_plain, v_fall;
        const int listed = ball_run(first == 1, true, &v_acc, &v_fall);
        assert_int_equal(ball_run(first == 1, false, &v_plain, &v_fall), listed);
        const double push = (v_plain - v_fall).length(), gap = (v_acc - v_plain).length();
        print_message("ball %s the gyro (the manifold lists the gyro %s): plain Bullet's push %.4f m/s, accurate "
                      "minus plain %.3e m/s\n",
                      first ? "added before" : "added after", listed == 0 ? "first" : "second", push, gap);
        assert_int_equal(listed, first == 1 ? 1 : 0);
        assert_true(push > 1.0);
        assert_true(gap <= 0.15 * push);
    }
}

// An action that pushes a body at every substep (as a vehicle's wheel
// pushes what it drives over): an impulse after Bullet's integration.
struct Pusher : btActionInterface {
    btRigidBody *body;
    btVector3 impulse;
    Pusher(btRigidBody *b, const btVector3 &j) : body(b), impulse(j) {}
    void updateAction(btCollisionWorld *, btScalar) override { body->applyCentralImpulse(impulse); }
    void debugDraw(btIDebugDraw *) override {}
};

// A world's action acts on an accurate gyro outside contacts and
// constraints: the free gyro keeps the velocity it gives, 60 impulses of
// J = 0.02 N s on 1 kg over 1 s (1.2 m/s; to 1e-9 m/s, measured 9e-14), where
// a substep that trusted the contacts alone would drop it.
void test_world_action_is_kept(void **)
{
    emg_model m = top_model(0.0);
    const emg_state s0 = top_state(25.0);
    TestWorld tw(m.def.gravity);
    btDiscreteDynamicsWorld *world = &tw.world;
    emg_bullet_gyros *set = nullptr;
    emg_error err;
    assert_int_equal(emg_bullet_gyros_create(world, nullptr, &set, &err), EMG_OK);
    emg_bullet_built b = build_at(world, &m, s0, 0.0, 0);
    const int i = attach_at(set, &m, b.body, 0.0, 0);
    assert_int_equal(emg_bullet_accurate_enable(set, i, nullptr, &err), EMG_OK);
    const btVector3 impulse(0.02, 0.0, 0.0);
    Pusher pusher(b.body, impulse);
    world->addAction(&pusher);
    const btVector3 v0 = b.body->getLinearVelocity();
    const int frames = 60;
    for (int frame = 0; frame < frames; ++frame) {
        assert_int_equal(world->stepSimulation(kDt60, 1, kDt60), 1);
        assert_int_equal(emg_bullet_status(set, &err), EMG_OK);
    }
    const btVector3 expect = v0 + btVector3(0, 0, -m.def.gravity * frames * kDt60) + frames * impulse / m.def.mass;
    const double gap = (b.body->getLinearVelocity() - expect).length();
    print_message("pushed by an action: the gyro's velocity is the pushes' and gravity's to %.3e m/s (pushes %.3f "
                  "m/s)\n",
                  gap, (frames * impulse / m.def.mass).length());
    assert_true(gap <= 1e-9);
    world->removeAction(&pusher);
    emg_bullet_gyros_destroy(set);
    emg_bullet_destroy_gyro(world, &b);
}

// The averaged monitor keeps working in accurate mode: on lagrange-top at
// 60 Hz the deviation it reports equals the deviation of the core's chain
// from the same prediction (to 1e-9 rad), which plain Bullet's does not.
void test_monitor_in_accurate_mode(void **)
{
    emg_scene scene;
    load_scene("lagrange-top", &scene);
    const emg_model &model = scene.gyros[0].model;
    TestGyro acc(model, scene.gyros[0].state0, scene.gyros[0].fixed_point);
    TestGyro plain(model, scene.gyros[0].state0, scene.gyros[0].fixed_point);
    emg_error err;
    assert_int_equal(emg_bullet_accurate_enable(acc.set, acc.index, nullptr, &err), EMG_OK);
    const double t_end = 2.0;
    assert_int_equal(emg_bullet_monitor_start(acc.set, acc.index, t_end, nullptr, &err), EMG_OK);
    assert_int_equal(emg_bullet_monitor_start(plain.set, plain.index, t_end, nullptr, &err), EMG_OK);
    const emg_avg *avg = emg_bullet_monitor_predictor(acc.set, acc.index);
    assert_non_null(avg);
    const emg_accurate_settings settings = emg_accurate_settings_default();
    emg_state chain = scene.gyros[0].state0;
    double gap = 0, gap_plain = 0, dev_acc = 0;
    for (int k = 0; k < 120; ++k) {
        assert_int_equal(acc.tw.world.stepSimulation(kDt60, 1, kDt60), 1);
        assert_int_equal(plain.tw.world.stepSimulation(kDt60, 1, kDt60), 1);
        assert_int_equal(emg_accurate_advance(&model, &settings, &chain, kDt60, nullptr, nullptr), EMG_OK);
        emg_avg_deviation d_acc, d_plain, d_chain;
        assert_int_equal(emg_bullet_monitor_deviation(acc.set, acc.index, &d_acc, &err), EMG_OK);
        assert_int_equal(emg_bullet_monitor_deviation(plain.set, plain.index, &d_plain, &err), EMG_OK);
        assert_int_equal(emg_avg_deviation_eval(avg, &chain, &d_chain, &err), EMG_OK);
        gap = std::fmax(gap, std::fabs(d_acc.d_axis - d_chain.d_axis));
        gap_plain = std::fmax(gap_plain, std::fabs(d_plain.d_axis - d_chain.d_axis));
        dev_acc = std::fmax(dev_acc, d_acc.d_axis);
    }
    print_message("monitor over 2 s: accurate deviation up to %.6e rad, minus the core's %.3e (plain Bullet's minus "
                  "the core's %.3e)\n",
                  dev_acc, gap, gap_plain);
    assert_true(gap <= 1e-9);
    assert_true(gap_plain > 1e-4);
    emg_scene_free(&scene);
}

// A free gyro whose centre of mass is off the axis point, A / A_cm = 4 exactly: A = 1, mass 0.75, z_G = 1 m
// (A_cm = 0.25), C = 0.4, no weight (g = 0), no other term, spinning at w_body = (0.6, 0.8, 20) rad/s. The
// free substep rule scales the rate |w| by A / A_cm: 4 sqrt(401) / 60 / 0.08 = 16.69, so 17 substeps per
// 1/60 s step, counted by hand (the unscaled rule would give 5). Torque-free with A_cm = B_cm, w_perp =
// wx + i wy turns at Omega = (C - A_cm) / A_cm wz = 12 rad/s and RK4 multiplies it by R(i Omega hs) =
// 1 - x^2/2 + x^4/24 + i (x - x^3/6), x = Omega hs, per substep: after 60 steps, by R^1020 at hs = 1/1020 s.
void test_free_substeps_by_hand(void **)
{
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 0.4;
    d.mass = 0.75;
    d.gravity = 0.0;
    d.com_offset = 1.0;
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    emg_state s0;
    const double e0[3] = {0.3, 0.9, -0.2}, w0[3] = {0.6, 0.8, 20.0};
    if (emg_state_from_euler(&s0, 0.0, e0, w0, &err) != EMG_OK) fail_msg("%s", err.message);
    TestWorld tw(0.0);
    emg_bullet_gyros *set = nullptr;
    assert_int_equal(emg_bullet_gyros_create(&tw.world, nullptr, &set, &err), EMG_OK);
    emg_bullet_built b = build_at(&tw.world, &m, s0, 0.0, 0);
    const int i = attach_at(set, &m, b.body, 0.0, 0);
    assert_int_equal(emg_bullet_accurate_enable(set, i, nullptr, &err), EMG_OK);
    for (int frame = 0; frame < 60; ++frame) {
        assert_int_equal(tw.world.stepSimulation(kDt60, 1, kDt60), 1);
        assert_int_equal(emg_bullet_status(set, &err), EMG_OK);
        assert_int_equal(emg_bullet_accurate_substeps(set, i), 17);
    }
    const double x = 12.0 / 1020.0, fr = 1.0 - x * x / 2.0 + x * x * x * x / 24.0, fi = x - x * x * x / 6.0;
    double re = 0.6, im = 0.8;
    for (int k = 0; k < 1020; ++k) {
        const double r2 = re * fr - im * fi;
        im = re * fi + im * fr;
        re = r2;
    }
    const emg_free_state fs = free_state_of(b.body, 1.0);
    print_message("free gyro, A / A_cm = 4: w_body (%.15f, %.15f, %.15f), RK4 with 17 substeps by hand (%.15f, %.15f, "
                  "20)\n",
                  fs.w_body[0], fs.w_body[1], fs.w_body[2], re, im);
    EMG_ASSERT_NEAR(fs.w_body[0], re, 1e-12);
    EMG_ASSERT_NEAR(fs.w_body[1], im, 1e-12);
    EMG_ASSERT_NEAR(fs.w_body[2], 20.0, 1e-12);
    emg_bullet_gyros_destroy(set);
    emg_bullet_destroy_gyro(&tw.world, &b);
}

}  // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_isolated_gyro_is_the_core_step_by_step),
        cmocka_unit_test(test_user_loads_are_kept),
        cmocka_unit_test(test_stepped_copy_is_independent_of_the_others),
        cmocka_unit_test(test_contact_seen_in_either_manifold_order),
        cmocka_unit_test(test_world_action_is_kept),
        cmocka_unit_test(test_monitor_in_accurate_mode),
        cmocka_unit_test(test_free_substeps_by_hand),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
