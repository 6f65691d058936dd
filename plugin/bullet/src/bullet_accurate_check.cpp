// The Bullet adapter's accurate-mode checks (emgyro/bullet.h): what
// emg_bullet_accurate_enable refuses, what every substep checks again
// before the correction, and emg_bullet_validate's part.
#include <cstdio>
#include <cstring>

#include "LinearMath/btSerializer.h"
#include "bullet_internal.h"

using namespace emg_bullet_detail;

namespace {

emg_status gyro_fail(emg_error *err, emg_status st, int index, const char *what, const char *fmt, int a)
{
    char field[64];
    std::snprintf(field, sizeof field, "gyros[%d].%s", index, what);
    return emg_fail(err, st, field, fmt, a);
}

// The body's point constraint to a static body in `world` (NULL if none);
// *others counts every other constraint of the world on it. The world's
// list, not the body's constraint refs: addConstraint records a ref only
// when it disables collisions between the linked bodies.
const btTypedConstraint *find_point_constraint(const btDiscreteDynamicsWorld *world, const btRigidBody *body,
                                               int *others)
{
    const btTypedConstraint *p2p = nullptr;
    *others = 0;
    for (int k = 0; k < world->getNumConstraints(); ++k) {
        const btTypedConstraint *c = world->getConstraint(k);
        if (&c->getRigidBodyA() != body && &c->getRigidBodyB() != body) continue;
        const btRigidBody &other = &c->getRigidBodyA() == body ? c->getRigidBodyB() : c->getRigidBodyA();
        if (c->getConstraintType() == POINT2POINT_CONSTRAINT_TYPE && other.isStaticObject() && !p2p) p2p = c;
        else *others += 1;
    }
    return p2p;
}

// The pivot of point constraint c in the gyro body's frame and in the world (on the static body).
void pivots(const btTypedConstraint *c, const btRigidBody *body, btVector3 *in_body, btVector3 *world)
{
    const btPoint2PointConstraint *p = static_cast<const btPoint2PointConstraint *>(c);
    const bool gyro_is_a = &p->getRigidBodyA() == body;
    *in_body = gyro_is_a ? p->getPivotInA() : p->getPivotInB();
    const btRigidBody &other = gyro_is_a ? p->getRigidBodyB() : p->getRigidBodyA();
    *world = other.getCenterOfMassTransform() * (gyro_is_a ? p->getPivotInB() : p->getPivotInA());
}

// What plain Bullet does to the body besides integrating it, which the
// core's step would drop: a static or kinematic body (not integrated),
// linear or angular damping (applyDamping), a linear or angular factor other
// than (1, 1, 1) (scales the velocities the solver and the integration
// change). False with the field "gyros[i].body[.<what>]" and the reason
// (naming `fn` and the value) when the body has one. A few reads: enable
// and every substep of an accurate gyro call it.
bool body_extras_problem(const btRigidBody *body, int i, const char *fn, char (&field)[64], char (&msg)[300])
{
    if (body->isStaticOrKinematicObject()) {
        std::snprintf(field, sizeof field, "gyros[%d].body", i);
        std::snprintf(msg, sizeof msg, "%s: gyro %d's body is static or kinematic (Bullet does not integrate it)", fn,
                      i);
        return true;
    }
    const double linear = body->getLinearDamping(), angular = body->getAngularDamping();
    if (linear != 0 || angular != 0) {
        std::snprintf(field, sizeof field, "gyros[%d].body.damping", i);
        std::snprintf(msg, sizeof msg,
                      "%s: %s: linear %g, angular %g; the accurate mode needs 0 (its step has no Bullet damping; "
                      "the model's damping is I1, I3)",
                      fn, field, linear, angular);
        return true;
    }
    const btVector3 one(1, 1, 1), lf = body->getLinearFactor(), af = body->getAngularFactor();
    if (lf != one || af != one) {
        const bool lin = lf != one;
        const btVector3 &f = lin ? lf : af;
        std::snprintf(field, sizeof field, "gyros[%d].body.%s", i, lin ? "linear_factor" : "angular_factor");
        std::snprintf(msg, sizeof msg, "%s: %s: (%g, %g, %g); the accurate mode needs (1, 1, 1)", fn, field, f.x(),
                      f.y(), f.z());
        return true;
    }
    return false;
}

// Is Bullet's "additional damping" on for `body`
// (btRigidBodyConstructionInfo::m_additionalDamping: applyDamping scales a
// slow body's velocities down each substep)? btRigidBody keeps the flag
// private, with no getter, and sets it only at construction; its serialized
// form is the one public read of it. One serializer's set-up (Bullet's DNA
// tables) a call: enable calls it, once per gyro.
bool additional_damping_on(const btRigidBody *body)
{
    btDefaultSerializer serializer;
    btRigidBodyData data;
    std::memset(&data, 0, sizeof data);
    body->serialize(&data, &serializer);
    return data.m_additionalDamping != 0;
}

}  // namespace

namespace emg_bullet_detail {

bool accurate_still_valid(emg_bullet_gyros *set, const Gyro &g, size_t i, bool scan_constraints)
{
    int others = 0;
    const btTypedConstraint *p2p = scan_constraints ? find_point_constraint(set->world, g.body, &others) : g.acc.joint;
    char field[64], msg[300];
    if (others > 0 || p2p != g.acc.joint) {
        std::snprintf(field, sizeof field, "gyros[%d].body.constraints", gyro_handle(set, i));
        std::snprintf(msg, sizeof msg,
                      "bullet: accurate gyro %d's body has a constraint other than its point "
                      "constraint, or lost it, at t = %.17g s (disable the accurate mode before changing its "
                      "constraints); the body keeps Bullet's step",
                      gyro_handle(set, i), set->t);
        record(set, EMG_ERR_UNSUPPORTED, field, msg);
        return false;
    }
    if (g.body->getActivationState() != DISABLE_DEACTIVATION) {
        std::snprintf(field, sizeof field, "gyros[%d].body.activation_state", gyro_handle(set, i));
        std::snprintf(msg, sizeof msg,
                      "bullet: accurate gyro %d's body may sleep again (activation state %d at "
                      "t = %.17g s, not DISABLE_DEACTIVATION); the body keeps Bullet's step",
                      gyro_handle(set, i), g.body->getActivationState(), set->t);
        record(set, EMG_ERR_UNSUPPORTED, field, msg);
        return false;
    }
    if (body_extras_problem(g.body, gyro_handle(set, i), "bullet", field, msg)) {
        const size_t used = std::strlen(msg);
        std::snprintf(msg + used, sizeof msg - used, " at t = %.17g s; the body keeps Bullet's step", set->t);
        record(set, EMG_ERR_UNSUPPORTED, field, msg);
        return false;
    }
    return true;
}

emg_status accurate_check_enable(const emg_bullet_gyros *set, const Gyro &g, int index,
                                 const btTypedConstraint **p2p_out, btVector3 *pivot_body, btVector3 *pivot_world,
                                 emg_error *err)
{
    const char *fn = "emg_bullet_accurate_enable";
    const btRigidBody *body = g.body;
    char extras_field[64], extras_msg[300];
    if (body_extras_problem(body, index, fn, extras_field, extras_msg))
        return emg_fail(err, EMG_ERR_UNSUPPORTED, extras_field, "%s", extras_msg);
    if (additional_damping_on(body))
        return gyro_fail(err, EMG_ERR_UNSUPPORTED, index, "body.additional_damping",
                         "emg_bullet_accurate_enable: gyro %d's body has Bullet's additional damping on "
                         "(btRigidBodyConstructionInfo::m_additionalDamping: a slow body's velocities are scaled "
                         "down each substep), which the core's step would drop; the accurate mode needs it off (the "
                         "model's damping is I1, I3)",
                         index);
    if (body->getActivationState() != DISABLE_DEACTIVATION)
        return gyro_fail(err, EMG_ERR_UNSUPPORTED, index, "body.activation_state",
                         "emg_bullet_accurate_enable: gyro %d's body may sleep: Bullet stops integrating a body "
                         "that stays slow for 2 s (ISLAND_SLEEPING) while the correction would still move it "
                         "(forceActivationState(DISABLE_DEACTIVATION), as attach does)",
                         index);
    if (set->world->getConstraintSolver()->getSolverType() != BT_SEQUENTIAL_IMPULSE_SOLVER)
        return gyro_fail(
            err, EMG_ERR_UNSUPPORTED, index, "world.solver",
            "emg_bullet_accurate_enable: gyro %d's world does not use btSequentialImpulseConstraintSolver, "
            "the solver the private copy is stepped with",
            index);
    int others = 0;
    const btTypedConstraint *p2p = find_point_constraint(set->world, body, &others);
    if (!g.fixed && p2p) others += 1;
    if (others > 0)
        return gyro_fail(err, EMG_ERR_UNSUPPORTED, index, "body.constraints",
                         g.fixed ? "emg_bullet_accurate_enable: gyro %d's body has a constraint other than its "
                                   "point constraint to the static world; the accurate mode cannot replay it in "
                                   "the free step"
                                 : "emg_bullet_accurate_enable: gyro %d is free but its body has a constraint; the "
                                   "accurate mode cannot replay it in the free step",
                         index);
    if (g.fixed && !p2p)
        return gyro_fail(err, EMG_ERR_UNSUPPORTED, index, "body.constraints",
                         "emg_bullet_accurate_enable: gyro %d is fixed but its body has no btPoint2PointConstraint "
                         "to a static body (emg_bullet_build_gyro makes one)",
                         index);
    *pivot_body = btVector3(0, 0, 0);
    *pivot_world = btVector3(0, 0, 0);
    if (g.fixed) {
        pivots(p2p, body, pivot_body, pivot_world);
        const double tol = EMG_POSITION_REL_TOL * (1 + g.fixed_point_world.length());
        const btVector3 o_body(0, 0, -g.model.def.com_offset);
        if (!((*pivot_world - g.fixed_point_world).length() <= tol && (*pivot_body - o_body).length() <= tol))
            return gyro_fail(err, EMG_ERR_INVALID, index, "fixed_point_world",
                             "emg_bullet_accurate_enable: gyro %d's point constraint does not hold the body's point "
                             "O at its fixed point O",
                             index);
    }
    *p2p_out = p2p;
    return EMG_OK;
}

emg_status accurate_validate(const emg_bullet_gyros *set, const Gyro &g, const char *prefix, emg_error *err)
{
    if (!g.acc.on) return EMG_OK;
    char field[64];
    int others = 0;
    const btTypedConstraint *p2p = find_point_constraint(set->world, g.body, &others);
    if (others > 0 || p2p != g.acc.joint) {
        std::snprintf(field, sizeof field, "%sbody.constraints", prefix);
        return emg_fail(err, EMG_ERR_UNSUPPORTED, field,
                        "emg_bullet_validate: an accurate gyro's body has constraints other than its point "
                        "constraint, or lost it");
    }
    const btRigidBody *c = g.acc.copy;
    if (c->getInvMass() != g.body->getInvMass() || c->getInvInertiaDiagLocal() != g.body->getInvInertiaDiagLocal() ||
        (c->getFlags() & ~BT_DISABLE_WORLD_GRAVITY) != (g.body->getFlags() & ~BT_DISABLE_WORLD_GRAVITY) ||
        c->getLinearDamping() != g.body->getLinearDamping() || c->getAngularDamping() != g.body->getAngularDamping()) {
        std::snprintf(field, sizeof field, "%sbody", prefix);
        return emg_fail(err, EMG_ERR_INVALID, field,
                        "emg_bullet_validate: an accurate gyro's body changed its mass, inertia, flags or damping "
                        "after emg_bullet_accurate_enable (call it again)");
    }
    if (g.body->getActivationState() != DISABLE_DEACTIVATION) {
        std::snprintf(field, sizeof field, "%sbody.activation_state", prefix);
        return emg_fail(err, EMG_ERR_UNSUPPORTED, field,
                        "emg_bullet_validate: an accurate gyro's body may sleep (activation state %d, not "
                        "DISABLE_DEACTIVATION)",
                        g.body->getActivationState());
    }
    return EMG_OK;
}

}  // namespace emg_bullet_detail
