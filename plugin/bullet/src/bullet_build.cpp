// The Bullet adapter's construction helpers: the precision check, and
// building / destroying the paper's gyro as Bullet objects.
#include <memory>
#include <new>

#include "bullet_internal.h"
#include "emgyro/rotation.h"

using namespace emg_bullet_detail;

namespace {

// emg_bullet_build_gyro's checks of `def` (not NULL); q_out gets state0.q
// normalized.
emg_status check_build_def(const emg_bullet_build_def *def, double q_out[4], emg_error *err)
{
    emg_status st = check_cookie(def->cookie, "emg_bullet_build_gyro", "emg_bullet_build_def_default", err);
    if (st != EMG_OK) return st;
    if (!def->model) return emg_fail(err, EMG_ERR_INVALID, "model", "emg_bullet_build_gyro: def->model is NULL");
    if ((st = validate_model(def->model, "emg_bullet_build_gyro", err)) != EMG_OK) return st;
    if (def->fixed != 0 && def->fixed != 1)
        return emg_fail(err, EMG_ERR_INVALID, "fixed", "emg_bullet_build_gyro: fixed = %d must be 0 (free body) or 1",
                        def->fixed);
    for (int i = 0; i < 4; ++i) {
        q_out[i] = def->state0.q[i];
        if (!std::isfinite(q_out[i]))
            return emg_fail(err, EMG_ERR_INVALID, "state0.q", "emg_bullet_build_gyro: state0.q[%d] = %g is not finite",
                            i, q_out[i]);
    }
    if (emg_quat_normalize(q_out) == 0)
        return emg_fail(err, EMG_ERR_INVALID, "state0.q",
                        "emg_bullet_build_gyro: state0.q is zero (need a unit quaternion)");
    for (int i = 0; i < 3; ++i) {
        if (!std::isfinite(def->state0.w_body[i]))
            return emg_fail(err, EMG_ERR_INVALID, "state0.w_body",
                            "emg_bullet_build_gyro: state0.w_body[%d] = %g is not finite", i, def->state0.w_body[i]);
        if (!std::isfinite(def->fixed_point_world[i]))
            return emg_fail(err, EMG_ERR_INVALID, "fixed_point_world",
                            "emg_bullet_build_gyro: fixed_point_world[%d] = %g is not finite", i,
                            def->fixed_point_world[i]);
    }
    if (!(def->joint_erp >= 0 && def->joint_erp <= 1))
        return emg_fail(err, EMG_ERR_INVALID, "joint_erp", "emg_bullet_build_gyro: joint_erp = %g is outside [0, 1]",
                        def->joint_erp);
    if (!(def->joint_cfm >= 0) || !std::isfinite(def->joint_cfm))
        return emg_fail(err, EMG_ERR_INVALID, "joint_cfm",
                        "emg_bullet_build_gyro: joint_cfm = %g must be finite and >= 0", def->joint_cfm);
    return EMG_OK;
}

// The gyro's shape, body (its origin the centre of mass, at rotation q, with
// state0's w and the velocity of the arm through O) and, for a fixed gyro,
// its point constraint at O, none of them in the world yet. Bullet's classes
// allocate through btAlignedAlloc (BT_DECLARE_ALIGNED_ALLOCATOR).
emg_status make_objects(const emg_bullet_build_def *def, const double q[4], std::unique_ptr<btCollisionShape> &shape,
                        std::unique_ptr<btRigidBody> &body, std::unique_ptr<btPoint2PointConstraint> &joint,
                        emg_error *err)
{
    const emg_model &m = *def->model;
    const double mass = m.def.mass;
    const double zg = m.com_body[2];
    const double a_cm = m.inertia_body[0] - mass * zg * zg;
    const double c_cm = m.inertia_body[2];
    // A solid cylinder with exactly these moments: C = m r^2 / 2,
    // A_cm = m (3 r^2 + L^2) / 12 (L >= 0 since the model has A_cm >= C/2).
    const double radius = std::sqrt(2 * c_cm / mass);
    const double len2 = 12 * a_cm / mass - 3 * radius * radius;
    const double half_len = 0.5 * std::sqrt(len2 > 0 ? len2 : 0.0);

    const btQuaternion rot = quat_to_bt(q);
    const btMatrix3x3 R(rot);
    const btVector3 o_world = to_bt(def->fixed_point_world);
    const btVector3 com_world = o_world + R * btVector3(0, 0, zg);
    try {
        shape.reset(
            new btCylinderShapeZ(btVector3(radius, radius, half_len > 1e-3 * radius ? half_len : 1e-3 * radius)));
        const btVector3 inertia(a_cm, a_cm, c_cm);
        btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, shape.get(), inertia);
        info.m_linearDamping = 0;
        info.m_angularDamping = 0;
        info.m_friction = 0;
        info.m_rollingFriction = 0;
        info.m_spinningFriction = 0;
        info.m_restitution = 0;
        info.m_linearSleepingThreshold = 0;
        info.m_angularSleepingThreshold = 0;
        info.m_additionalDamping = false;
        info.m_startWorldTransform = btTransform(rot, com_world);
        body.reset(new btRigidBody(info));
        const btVector3 w_world = R * to_bt(def->state0.w_body);
        body->setAngularVelocity(w_world);
        body->setLinearVelocity(w_world.cross(com_world - o_world));
        body->setFlags(body->getFlags() | BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY);
        body->forceActivationState(DISABLE_DEACTIVATION);
        // The pivot in the body frame (origin at the centre of mass): O is
        // z_G below it along body z; Bullet puts the world pivot there.
        if (def->fixed) joint.reset(new btPoint2PointConstraint(*body, btVector3(0, 0, -zg)));
    } catch (const std::bad_alloc &) {
        return emg_fail(err, EMG_ERR_NOMEM, nullptr, "emg_bullet_build_gyro: out of memory");
    }
    return EMG_OK;
}

}  // namespace

extern "C" {

emg_bullet_build_def emg_bullet_build_def_default(void)
{
    emg_bullet_build_def def{};
    def.state0.q[0] = 1;
    def.fixed = 1;
    def.joint_erp = 0.2;
    def.joint_cfm = 0;
    def.collision_group = 0;
    def.collision_mask = 0;
    def.cookie = kDefCookie;
    return def;
}

emg_status emg_bullet_check_build(emg_error *err)
{
    // Headers: btScalar is double (also a static_assert in bullet.h).
    if (sizeof(btScalar) != sizeof(double) || !btIsDoublePrecision())
        return emg_fail(err, EMG_ERR_UNSUPPORTED, "bullet",
                        "Bullet's headers are not in double precision (sizeof(btScalar) = %d)",
                        static_cast<int>(sizeof(btScalar)));
    // Library: a value computed inside libBulletCollision (not inline) has
    // double's digits. A float library would not even link against these
    // headers (btScalar is in the mangled names); this catches a library
    // that links but computes in float.
    btSphereShape sphere(btScalar(1) / btScalar(3));
    btVector3 inertia(0, 0, 0);
    sphere.calculateLocalInertia(btScalar(1), inertia);
    const double want = 0.4 / 9.0;
    if (std::fabs(inertia.x() - want) > 1e-14 * want)
        return emg_fail(err, EMG_ERR_UNSUPPORTED, "bullet",
                        "the Bullet library computes in single precision (sphere inertia %.17g, want "
                        "%.17g); link Bullet's double-precision libraries (pkg-config bullet-float64)",
                        static_cast<double>(inertia.x()), want);
    emg_error_clear(err);
    return EMG_OK;
}

emg_status emg_bullet_build_gyro(btDiscreteDynamicsWorld *world, const emg_bullet_build_def *def,
                                 emg_bullet_built *built_out, emg_error *err)
{
    if (!built_out) return emg_fail(err, EMG_ERR_INVALID, "built_out", "emg_bullet_build_gyro: built_out is NULL");
    *built_out = emg_bullet_built{};
    if (!world) return emg_fail(err, EMG_ERR_INVALID, "world", "emg_bullet_build_gyro: world is NULL");
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "emg_bullet_build_gyro: def is NULL");
    double q[4];
    emg_status st = check_build_def(def, q, err);
    if (st != EMG_OK) return st;
    std::unique_ptr<btCollisionShape> shape;
    std::unique_ptr<btRigidBody> body;
    std::unique_ptr<btPoint2PointConstraint> joint;
    if ((st = make_objects(def, q, shape, body, joint, err)) != EMG_OK) return st;
    world->addRigidBody(body.get(), def->collision_group, def->collision_mask);
    if (joint) {
        joint->setParam(BT_CONSTRAINT_ERP, def->joint_erp);
        joint->setParam(BT_CONSTRAINT_CFM, def->joint_cfm);
        world->addConstraint(joint.get(), true);
    }
    built_out->body = body.release();
    built_out->joint = joint.release();
    built_out->shape = shape.release();
    emg_error_clear(err);
    return EMG_OK;
}

void emg_bullet_destroy_gyro(btDiscreteDynamicsWorld *world, emg_bullet_built *built)
{
    if (!built) return;
    if (world && built->joint) world->removeConstraint(built->joint);
    if (world && built->body) world->removeRigidBody(built->body);
    delete built->joint;
    delete built->body;
    delete built->shape;
    *built = emg_bullet_built{};
}

}  // extern "C"
