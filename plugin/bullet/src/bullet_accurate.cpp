// The Bullet adapter's accurate mode (emgyro/bullet.h, docs/accurate-mode.md):
// defect correction of every internal substep, done in the post-tick,
//     x_{n+1} = core_F(x_n) + (engine(x_n) - free_F(x_n)),
// free_F being Bullet's own step of a copy of the gyro (same mass, flags,
// gravity, forces and point constraint, no contacts) in the set's private
// btDiscreteDynamicsWorld, core_F the RK4 of emgyro/accurate.h with
// substeps, both under the contacts' load F held over the substep. A gyro
// that nothing but its own loads touched (bullet_accurate_skip.cpp) has
// engine = free: its copy is not stepped and the body takes core(x_n).
#include <cstdio>
#include <cstring>
#include <limits>
#include <new>

#include "bullet_internal.h"
#include "emgyro/rotation.h"

using namespace emg_bullet_detail;

namespace emg_bullet_detail {

// The private world: the copies collide with nothing (group and mask 0),
// so its collision configuration keeps small pools.
struct PrivateWorld {
    btDefaultCollisionConfiguration config;
    btCollisionDispatcher dispatcher;
    btDbvtBroadphase broadphase;
    btSequentialImpulseConstraintSolver solver;
    btDiscreteDynamicsWorld world;
    btSphereShape shape{1};  // every copy's (unused) collision shape

    static btDefaultCollisionConstructionInfo small_pools()
    {
        btDefaultCollisionConstructionInfo info;
        info.m_defaultMaxPersistentManifoldPoolSize = 16;
        info.m_defaultMaxCollisionAlgorithmPoolSize = 16;
        return info;
    }
    PrivateWorld() : config(small_pools()), dispatcher(&config), world(&dispatcher, &broadphase, &solver, &config)
    {
        world.setGravity(btVector3(0, 0, 0));  // each copy has its body's own gravity
    }
};

void PrivateWorldDeleter::operator()(PrivateWorld *w) const { delete w; }

}  // namespace emg_bullet_detail

namespace {

// A mass M whose inverse is exactly `inverse` (so the copy's inverse mass,
// gravity force and solver terms are the body's bit for bit).
double mass_for_inverse(double inverse)
{
    double m = 1.0 / inverse;
    for (int k = 0; k < 16 && 1.0 / m != inverse; ++k)
        m = 1.0 / m > inverse ? std::nextafter(m, std::numeric_limits<double>::infinity()) : std::nextafter(m, 0.0);
    return m;
}

// What Bullet's update of a lone body depends on, from `body` to `copy`.
void copy_body_params(const btRigidBody *body, btRigidBody *copy)
{
    copy->setMassProps(mass_for_inverse(body->getInvMass()), btVector3(1, 1, 1));
    copy->setInvInertiaDiagLocal(body->getInvInertiaDiagLocal());
    copy->setFlags(body->getFlags() | BT_DISABLE_WORLD_GRAVITY);
    copy->setDamping(body->getLinearDamping(), body->getAngularDamping());
    copy->setLinearFactor(body->getLinearFactor());
    copy->setAngularFactor(body->getAngularFactor());
    copy->setGravity(body->getGravity());
    copy->updateInertiaTensor();
}

// The point constraint's settings that Bullet's solver reads, from `joint` to `copy`.
void copy_joint_params(const btTypedConstraint *joint, btPoint2PointConstraint *copy)
{
    const btPoint2PointConstraint *p = static_cast<const btPoint2PointConstraint *>(joint);
    copy->m_setting = p->m_setting;
    if (p->getFlags() & BT_P2P_FLAGS_ERP) copy->setParam(BT_CONSTRAINT_ERP, p->getParam(BT_CONSTRAINT_ERP));
    if (p->getFlags() & BT_P2P_FLAGS_CFM) copy->setParam(BT_CONSTRAINT_CFM, p->getParam(BT_CONSTRAINT_CFM));
    copy->setEnabled(p->isEnabled());
    copy->setOverrideNumSolverIterations(p->getOverrideNumSolverIterations());
    copy->setBreakingImpulseThreshold(p->getBreakingImpulseThreshold());
}

void pose_get(const btRigidBody *body, Pose *out)
{
    out->transform = body->getCenterOfMassTransform();
    out->v = body->getLinearVelocity();
    out->w = body->getAngularVelocity();
}

void pose_set(btRigidBody *body, const Pose &p)
{
    body->setCenterOfMassTransform(p.transform);
    body->setLinearVelocity(p.v);
    body->setAngularVelocity(p.w);
    body->setInterpolationLinearVelocity(p.v);
    body->setInterpolationAngularVelocity(p.w);
}

// Every accurate gyro's copy that `in_step` selects at x_n with the forces
// of x_n (the pre-tick's, exactly) and, when with_load, its contacts' load
// held over the substep, in the private world; every other copy is taken
// out of it until it is selected again (cheaper than leaving it in,
// deactivated: Bullet still damps and predicts a DISABLE_SIMULATION body
// and builds its island at every step).
template <class Selected> void load_copies(emg_bullet_gyros *set, bool with_load, Selected in_step)
{
    PrivateWorld &pw = *set->private_world;
    pw.world.getSolverInfo() = set->world->getSolverInfo();
    for (Gyro &g : set->gyros) {
        if (!g.attached || !g.acc.on) continue;
        btRigidBody *copy = g.acc.copy;
        const bool want = g.acc.saved && in_step(g);
        if (want != g.acc.in_world) {
            if (want) {
                pw.world.addRigidBody(copy, 0, 0);
                if (g.acc.copy_joint) pw.world.addConstraint(g.acc.copy_joint, true);
            } else {
                if (g.acc.copy_joint) pw.world.removeConstraint(g.acc.copy_joint);
                pw.world.removeRigidBody(copy);
            }
            g.acc.in_world = want;
        }
        if (!want) continue;
        copy->setGravity(g.body->getGravity());
        if (g.acc.copy_joint) copy_joint_params(g.acc.joint, g.acc.copy_joint);
        pose_set(copy, g.acc.before);
        copy->clearForces();
        if (g.lorentz) copy->applyCentralForce(g.gyro_force);
        if (g.lorentz || g.couples) copy->applyTorque(g.gyro_torque);
        if (with_load) {
            const emg_accurate_load &l = g.acc.load;
            if (!g.fixed) copy->applyCentralForce(to_bt(l.force_world));
            copy->applyTorque(to_bt(l.torque_world));
        }
    }
}

// One substep of dt for every copy (exactly one internal substep: the
// private world's local time is back at 0 after each).
void step_copies(emg_bullet_gyros *set, double dt) { set->private_world->world.stepSimulation(dt, 1, dt); }

// Bullet's rotation arithmetic for the core's accurate step: by the pose's
// matrix (its btTransform's basis), a rotation set as btMatrix3x3(q) with q
// read back by getRotation(), as the adapter stores and reads a body.
btMatrix3x3 basis_of(const emg_accurate_pose *pose)
{
    const double(&R)[3][3] = pose->R;
    return btMatrix3x3(R[0][0], R[0][1], R[0][2], R[1][0], R[1][1], R[1][2], R[2][0], R[2][1], R[2][2]);
}

void set_basis(emg_accurate_pose *pose, const btMatrix3x3 &basis)
{
    for (int i = 0; i < 3; ++i) from_bt(basis[i], pose->R[i]);
    btQuaternion q;
    basis.getRotation(q);
    quat_from_bt(q, pose->q);
}

void rotate_to_world(const emg_accurate_pose *pose, const double v_body[3], double v_world[3])
{
    from_bt(basis_of(pose) * to_bt(v_body), v_world);
}

void rotate_to_body(const emg_accurate_pose *pose, const double v_world[3], double v_body[3])
{
    from_bt(basis_of(pose).transpose() * to_bt(v_world), v_body);
}

void rotation_set(emg_accurate_pose *pose, const double q[4]) { set_basis(pose, btMatrix3x3(quat_to_bt(q))); }

const emg_accurate_rotation kBulletRotation = {rotate_to_world, rotate_to_body, rotation_set};

// A body's Pose as the core's pose, and back.
emg_accurate_pose neutral(const Pose &p)
{
    emg_accurate_pose out;
    set_basis(&out, p.transform.getBasis());
    from_bt(p.transform.getOrigin(), out.x_cm);
    from_bt(p.v, out.v_cm);
    from_bt(p.w, out.w);
    return out;
}

Pose from_neutral(const emg_accurate_pose &p)
{
    Pose out;
    out.transform.setBasis(basis_of(&p));
    out.transform.setOrigin(to_bt(p.x_cm));
    out.v = to_bt(p.v_cm);
    out.w = to_bt(p.w);
    return out;
}

// The contacts' load over the substep (emg_accurate_contact_load). Returns
// true if it is not zero.
bool contact_load(Gyro &g, const Pose &eng, const Pose &fr, double h)
{
    const emg_accurate_pose before = neutral(g.acc.before), engine = neutral(eng), free_step = neutral(fr);
    return emg_accurate_contact_load(&g.model, g.fixed, &kBulletRotation, &before, &engine, &free_step, h,
                                     &g.acc.load) != 0;
}

// Body i from the engine's step, its copy's free step and the core's step
// from x_n, or the core's step alone when the copy was not stepped (then
// engine = free); a failure is recorded and the body keeps the engine's step.
void correct_one(emg_bullet_gyros *set, Gyro &g, size_t i, double h)
{
    emg_accurate_pose core, out;
    emg_error err;
    char field[48], msg[400];
    std::snprintf(field, sizeof field, "gyros[%d]", gyro_handle(set, i));
    const emg_accurate_pose before = neutral(g.acc.before);
    double fixed_point[3];
    from_bt(g.fixed_point_world, fixed_point);
    if (emg_accurate_step(&g.model, &g.acc.settings, &kBulletRotation, g.fixed ? fixed_point : nullptr, &before, set->t,
                          h, &g.acc.load, &core, &g.acc.last_substeps, &err) != EMG_OK) {
        std::snprintf(msg, sizeof msg,
                      "bullet: accurate gyro %d at t = %.17g s: the core's step failed (%.40s: %.200s); "
                      "the body keeps Bullet's step",
                      gyro_handle(set, i), set->t, err.field, err.message);
        record(set, err.status, field, msg);
        return;
    }
    bool finite;
    if (g.acc.free_step) {
        const emg_accurate_pose engine = neutral(g.acc.after), free_step = neutral(g.acc.free_pose);
        finite = emg_accurate_correct(&kBulletRotation, &engine, &free_step, &core, &out) != 0;
    } else {
        finite = emg_accurate_correct(&kBulletRotation, nullptr, nullptr, &core, &out) != 0;
    }
    if (!finite) {
        std::snprintf(msg, sizeof msg,
                      "bullet: accurate gyro %d's corrected state is not finite at t = %.17g s "
                      "(%s); the body keeps Bullet's step",
                      gyro_handle(set, i), set->t, g.acc.free_step ? "Bullet's step blew up" : "the core's step");
        record(set, EMG_ERR_NONFINITE, field, msg);
        return;
    }
    pose_set(g.body, from_neutral(out));
}

// The copies' steps of the gyros that need one: free(x_n), the contacts'
// load from it and, where there is one, free_F(x_n). Only those copies are
// in each step (every copy is independent of the others: alone or with
// others, it steps bit for bit the same).
void free_steps(emg_bullet_gyros *set, double dt)
{
    load_copies(set, false, [](const Gyro &g) { return g.acc.free_step; });
    step_copies(set, dt);
    bool loaded = false;
    for (Gyro &g : set->gyros) {
        if (!g.attached || !g.acc.on || !g.acc.saved || !g.acc.free_step) continue;
        pose_get(g.acc.copy, &g.acc.free_pose);
        g.acc.loaded = contact_load(g, g.acc.after, g.acc.free_pose, dt);
        loaded |= g.acc.loaded;
    }
    if (!loaded) return;
    load_copies(set, true, [](const Gyro &g) { return g.acc.loaded; });
    step_copies(set, dt);
    for (Gyro &g : set->gyros)
        if (g.attached && g.acc.on && g.acc.saved && g.acc.loaded) pose_get(g.acc.copy, &g.acc.free_pose);
}

// Gyro g's copy (slot `slot`) in the set's private world (created with the
// first copy), at the body's pose, with its point constraint at the same
// pivots for a fixed gyro, and its entry in accurate_bodies.
emg_status make_copy(emg_bullet_gyros *set, Gyro &g, int slot, const btTypedConstraint *p2p,
                     const btVector3 &pivot_body, const btVector3 &pivot_world, emg_error *err)
{
    btRigidBody *body = g.body;
    try {
        if (!set->private_world) set->private_world.reset(new PrivateWorld);
        auto &bodies = set->accurate_bodies;
        if (bodies.size() == bodies.capacity()) bodies.reserve(2 * bodies.size() + 8);  // the insert cannot throw
        PrivateWorld &pw = *set->private_world;
        std::unique_ptr<btRigidBody> copy(new btRigidBody(1, nullptr, &pw.shape, btVector3(1, 1, 1)));
        std::unique_ptr<btPoint2PointConstraint> cj;
        copy_body_params(body, copy.get());
        copy->forceActivationState(DISABLE_DEACTIVATION);
        Pose now;
        pose_get(body, &now);
        pose_set(copy.get(), now);
        if (g.fixed) {
            cj.reset(new btPoint2PointConstraint(*copy, pivot_body));
            cj->setPivotB(pivot_world);
            copy_joint_params(p2p, cj.get());
        }
        pw.world.addRigidBody(copy.get(), 0, 0);
        copy->setGravity(body->getGravity());
        if (cj) pw.world.addConstraint(cj.get(), true);
        g.acc.in_world = true;
        g.acc.copy = copy.release();
        g.acc.copy_joint = cj.release();
        bodies.insert(accurate_body_at(bodies, body), AccurateBody(body, slot));
    } catch (const std::bad_alloc &) {
        if (set->accurate_count == 0) set->private_world.reset();
        return emg_fail(err, EMG_ERR_NOMEM, nullptr, "emg_bullet_accurate_enable: out of memory");
    }
    set->accurate_count += 1;
    return EMG_OK;
}

}  // namespace

namespace emg_bullet_detail {

void accurate_release(emg_bullet_gyros *set, Gyro &g)
{
    if (!g.acc.on) return;
    PrivateWorld &pw = *set->private_world;
    if (g.acc.in_world) {
        if (g.acc.copy_joint) pw.world.removeConstraint(g.acc.copy_joint);
        pw.world.removeRigidBody(g.acc.copy);
    }
    delete g.acc.copy_joint;
    delete g.acc.copy;
    g.acc = Accurate{};
    auto &bodies = set->accurate_bodies;
    const auto it = accurate_body_at(bodies, g.body);
    if (it != bodies.end() && it->first == g.body) bodies.erase(it);
    set->accurate_count -= 1;
    if (set->accurate_count == 0) set->private_world.reset();
}

void accurate_post_tick(emg_bullet_gyros *set, double dt)
{
    // The constraints are scanned again only when the world's count changed
    // since the last scan that found every accurate gyro as enabled.
    const int n_constraints = set->world->getNumConstraints();
    const bool scan = n_constraints != set->accurate_constraints_seen;
    bool any = false, all_valid = true;
    for (size_t i = 0; i < set->gyros.size(); ++i) {
        Gyro &g = set->gyros[i];
        if (!g.attached || !g.acc.on || !g.acc.saved) continue;
        if (!accurate_still_valid(set, g, i, scan)) {
            g.acc.saved = false;
            all_valid = false;
            continue;
        }
        pose_get(g.body, &g.acc.after);
        any = true;
    }
    if (scan && all_valid) set->accurate_constraints_seen = n_constraints;
    if (!any) return;
    if (accurate_choose_free_steps(set)) free_steps(set, dt);
    for (size_t i = 0; i < set->gyros.size(); ++i) {
        Gyro &g = set->gyros[i];
        if (g.attached && g.acc.on && g.acc.saved) correct_one(set, g, i, dt);
    }
}

}  // namespace emg_bullet_detail

extern "C" {

emg_status emg_bullet_accurate_enable(emg_bullet_gyros *set, int index, const emg_accurate_settings *settings,
                                      emg_error *err)
{
    const char *fn = "emg_bullet_accurate_enable";
    const int slot = gyro_slot(set, index);
    if (slot < 0) return not_attached(set, index, fn, err);
    Gyro &g = set->gyros[static_cast<size_t>(slot)];
    const emg_accurate_settings s = settings ? *settings : emg_accurate_settings_default();
    emg_status st = emg_accurate_settings_validate(&s, err);
    if (st != EMG_OK) return st;
    const btTypedConstraint *p2p = nullptr;
    btVector3 pivot_body, pivot_world;
    if ((st = accurate_check_enable(set, g, index, &p2p, &pivot_body, &pivot_world, err)) != EMG_OK) return st;
    accurate_release(set, g);  // enabling again starts from the body as it is now
    if ((st = make_copy(set, g, slot, p2p, pivot_body, pivot_world, err)) != EMG_OK) return st;
    g.acc.joint = p2p;
    set->accurate_constraints_seen = -1;  // scan at the next substep
    g.acc.settings = s;
    g.acc.on = true;
    g.acc.saved = false;
    g.acc.last_substeps = 0;
    emg_error_clear(err);
    return EMG_OK;
}

emg_status emg_bullet_accurate_disable(emg_bullet_gyros *set, int index, emg_error *err)
{
    const int slot = gyro_slot(set, index);
    if (slot < 0) return not_attached(set, index, "emg_bullet_accurate_disable", err);
    accurate_release(set, set->gyros[static_cast<size_t>(slot)]);
    emg_error_clear(err);
    return EMG_OK;
}

int emg_bullet_accurate_substeps(const emg_bullet_gyros *set, int index)
{
    const int slot = gyro_slot(set, index);
    if (slot < 0) return 0;
    const Gyro &g = set->gyros[static_cast<size_t>(slot)];
    return g.acc.on ? g.acc.last_substeps : 0;
}

}  // extern "C"
