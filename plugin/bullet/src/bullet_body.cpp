// The Bullet adapter's any-body path (emgyro/bullet_body.h, docs/bullet.md):
// the engine-known fields of an emg_body_def from a btRigidBody, attach and
// detach, and the set's pre-/post-tick share that adds each body's loads
// (emg_body_loads_all) for one internal substep and takes them out again.
#include <cstdio>
#include <new>

#include "bullet_internal.h"
#include "emgyro/bullet_body.h"
#include "emgyro/tolerance.h"

using namespace emg_bullet_detail;

namespace {

// emg_bullet_body_def.guard's value.
constexpr int kBodyDefGuard = 0x656d6733;

// |a - b| <= tol max(|a|, |b|, floor).
bool close(double a, double b, double tol, double floor)
{
    return std::fabs(a - b) <= tol * std::fmax(floor, std::fmax(std::fabs(a), std::fabs(b)));
}

// 0 unless every component of `factor` is 0 or 1 (the restore's
// applyCentralForce / applyTorque scale by it again: exact only then).
bool zero_one(const btVector3 &factor)
{
    for (int i = 0; i < 3; ++i)
        if (factor[i] != 0 && factor[i] != 1) return false;
    return true;
}

// The engine-known fields of `user` against Bullet's (`engine`), both values in the message.
emg_status check_engine_fields(const emg_body_def *user, const emg_body_def *engine, const char *fn, emg_error *err)
{
    const double tol = EMG_MASS_REL_TOL;
    if (!close(user->mass, engine->mass, tol, 0))
        return emg_fail(err, EMG_ERR_INVALID, "body.mass",
                        "%s: body.mass = %.17g kg but the Bullet body's is %.17g kg (1 / getInvMass())", fn, user->mass,
                        engine->mass);
    const double *iu = user->principal_moments, *ie = engine->principal_moments;
    const double i_max = std::fmax(ie[0], std::fmax(ie[1], ie[2]));
    for (int i = 0; i < 3; ++i)
        if (!close(iu[i], ie[i], tol, i_max))
            return emg_fail(err, EMG_ERR_INVALID, "body.principal_moments",
                            "%s: body.principal_moments = (%.17g, %.17g, %.17g) kg m^2 but the Bullet body's "
                            "getLocalInertia() is (%.17g, %.17g, %.17g) (principal axes the body axes)",
                            fn, iu[0], iu[1], iu[2], ie[0], ie[1], ie[2]);
    for (int i = 0; i < 9; ++i)
        if (!close(user->principal_axes_body[i], engine->principal_axes_body[i], tol, 1))
            return emg_fail(err, EMG_ERR_INVALID, "body.principal_axes_body",
                            "%s: body.principal_axes_body[%d] = %.17g but Bullet's body frame is its principal "
                            "frame (allowed: the identity, whose entry is %.17g)",
                            fn, i, user->principal_axes_body[i], engine->principal_axes_body[i]);
    const double length = std::sqrt(i_max / engine->mass);
    for (int i = 0; i < 3; ++i)
        if (!close(user->com_body[i], 0, tol, length))
            return emg_fail(err, EMG_ERR_INVALID, "body.com_body",
                            "%s: body.com_body = (%.17g, %.17g, %.17g) m but the Bullet body frame's origin is its "
                            "centre of mass, (0, 0, 0)",
                            fn, user->com_body[0], user->com_body[1], user->com_body[2]);
    const double *gu = user->gravity_world, *ge = engine->gravity_world;
    const double g_norm = std::sqrt(ge[0] * ge[0] + ge[1] * ge[1] + ge[2] * ge[2]);
    for (int i = 0; i < 3; ++i)
        if (!(std::fabs(gu[i] - ge[i]) <= EMG_GRAVITY_REL_TOL * std::fmax(g_norm, 1e-300)))
            return emg_fail(err, EMG_ERR_INVALID, "body.gravity_world",
                            "%s: body.gravity_world = (%.17g, %.17g, %.17g) m/s^2 but the Bullet body's "
                            "getGravity() is (%.17g, %.17g, %.17g)",
                            fn, gu[0], gu[1], gu[2], ge[0], ge[1], ge[2]);
    if (user->engine_applies_weight != 1)
        return emg_fail(err, EMG_ERR_INVALID, "body.engine_applies_weight",
                        "%s: body.engine_applies_weight = %d but Bullet applies the body's weight m g itself "
                        "(allowed: 1)",
                        fn, user->engine_applies_weight);
    return EMG_OK;
}

// The checks of attach that touch nothing: the def, the body, the engine-known fields.
emg_status check_attach(const emg_bullet_gyros *set, const emg_bullet_body_def *def, emg_error *err)
{
    const char *fn = "emg_bullet_attach_body";
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "%s: the set is NULL", fn);
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "%s: the definition is NULL", fn);
    if (def->guard != kBodyDefGuard)
        return emg_fail(err, EMG_ERR_INVALID, "def",
                        "%s: the definition was not made by emg_bullet_body_def_default() (start from it, then set "
                        "rigid_body and body)",
                        fn);
    if (!def->rigid_body) return emg_fail(err, EMG_ERR_INVALID, "rigid_body", "%s: rigid_body is NULL", fn);
    if (!def->body) return emg_fail(err, EMG_ERR_INVALID, "body", "%s: body (the emg_body_def) is NULL", fn);
    const btRigidBody *rb = def->rigid_body;
    if (!body_in_world(rb, set->world))
        return emg_fail(err, EMG_ERR_INVALID, "rigid_body",
                        "%s: the body is not in the set's world (addRigidBody it first)", fn);
    if (!zero_one(rb->getLinearFactor()) || !zero_one(rb->getAngularFactor())) {
        const bool lin = !zero_one(rb->getLinearFactor());
        const btVector3 f = lin ? rb->getLinearFactor() : rb->getAngularFactor();
        return emg_fail(err, EMG_ERR_INVALID, lin ? "rigid_body.linear_factor" : "rigid_body.angular_factor",
                        "%s: the body's %s factor is (%.17g, %.17g, %.17g) (allowed: each component 0 or 1; the "
                        "post-tick's restore of the program's own forces would scale them again)",
                        fn, lin ? "linear" : "angular", f.x(), f.y(), f.z());
    }
    if (rb->isStaticOrKinematicObject() || !(rb->getInvMass() > 0))
        return emg_fail(err, EMG_ERR_INVALID, "rigid_body",
                        "%s: the body is static or kinematic (inverse mass %.17g, collision flags 0x%x): a force "
                        "does not move it (allowed: a dynamic body, mass > 0)",
                        fn, rb->getInvMass(), static_cast<unsigned>(rb->getCollisionFlags()));
    emg_body_def engine = emg_body_def_default();
    emg_status st = emg_bullet_body_def_from_body(rb, &engine, err);
    if (st != EMG_OK) return st;
    st = emg_body_validate(def->body, err);
    if (st != EMG_OK) return emg_error_prefix(err, st, "body.", "%s: ", fn);
    return check_engine_fields(def->body, &engine, fn, err);
}

// The body's pose as emg_body_loads reads it (the body frame is Bullet's centre-of-mass frame).
void body_pose(const btRigidBody *rb, double t, emg_body_pose *pose)
{
    const btTransform &tr = rb->getCenterOfMassTransform();
    pose->t = t;
    from_bt(tr.getOrigin(), pose->origin_world);
    quat_from_bt(tr.getRotation(), pose->q);
    from_bt(rb->getLinearVelocity(), pose->v_origin_world);
    from_bt(rb->getAngularVelocity(), pose->w_world);
}

// Record body i's problem (formatted only on failure: the loop runs every substep).
void record_body(emg_bullet_gyros *set, size_t i, const emg_error &why)
{
    if (set->first_error.status != EMG_OK) return;  // the first problem is kept
    char field[sizeof why.field + 32];
    std::snprintf(field, sizeof field, "bodies[%zu]%s%s", i, why.field[0] ? "." : "", why.field);
    emg_fail(&set->first_error, why.status, field, "bullet: body %zu at t = %.17g s got no loads this substep: %s", i,
             set->t, why.message);
}

}  // namespace

namespace emg_bullet_detail {

void bodies_pre_tick(emg_bullet_gyros *set)
{
    for (size_t i = 0; i < set->bodies.size(); ++i) {
        BodyEntry &e = set->bodies[i];
        e.applied = false;
        if (!e.used) continue;
        btRigidBody *rb = e.body;
        if (!body_in_world(rb, set->world)) {
            emg_error why{};
            emg_fail(&why, EMG_ERR_INVALID, "rigid_body",
                     "the body is no longer in the set's world (removed while attached: detach it first)");
            record_body(set, i, why);
            continue;
        }
        if (!rb->isActive()) continue;  // Bullet does not step a sleeping body
        emg_body_pose pose;
        body_pose(rb, set->t, &pose);
        emg_body_loads loads;
        emg_error why{};
        if (emg_body_loads_all(&e.model, &pose, &loads, &why) != EMG_OK) {
            record_body(set, i, why);
            continue;
        }
        e.saved_force = rb->getTotalForce();
        e.saved_torque = rb->getTotalTorque();
        e.applied = true;
        rb->applyCentralForce(to_bt(loads.force_world));  // G is the body origin: the force at G
        rb->applyTorque(to_bt(loads.couple_world));       // the couple about G
    }
}

void bodies_post_tick(emg_bullet_gyros *set)
{
    for (BodyEntry &e : set->bodies) {
        if (!e.used || !e.applied) continue;
        // Exact restore (factors 0 or 1, checked at attach).
        e.body->clearForces();
        e.body->applyCentralForce(e.saved_force);
        e.body->applyTorque(e.saved_torque);
        e.applied = false;
    }
}

emg_status bodies_validate(const emg_bullet_gyros *set, emg_error *err)
{
    const char *fn = "emg_bullet_validate";
    for (size_t i = 0; i < set->bodies.size(); ++i) {
        const BodyEntry &e = set->bodies[i];
        if (!e.used) continue;
        const btRigidBody *rb = e.body;
        emg_status st = EMG_OK;
        emg_body_def engine = emg_body_def_default();
        if (!body_in_world(rb, set->world))
            st = emg_fail(err, EMG_ERR_INVALID, "rigid_body", "%s: the body is no longer in the set's world", fn);
        else if (rb->isStaticOrKinematicObject() || !(rb->getInvMass() > 0))
            st = emg_fail(err, EMG_ERR_INVALID, "rigid_body",
                          "%s: the body became static or kinematic (a force does not move it)", fn);
        else if (!zero_one(rb->getLinearFactor()) || !zero_one(rb->getAngularFactor()))
            st = emg_fail(err, EMG_ERR_INVALID, "rigid_body.factor",
                          "%s: the body's linear or angular factor has a component other than 0 or 1", fn);
        else if ((st = emg_bullet_body_def_from_body(rb, &engine, err)) == EMG_OK)
            st = check_engine_fields(&e.model.def, &engine, fn, err);
        if (st != EMG_OK) {
            char prefix[48];
            std::snprintf(prefix, sizeof prefix, "bodies[%zu].", i);
            return emg_error_prefix(err, st, prefix,
                                    "body %zu (setMassProps or setGravity after attach? detach and attach again "
                                    "with a new def): ",
                                    i);
        }
    }
    return EMG_OK;
}

void bodies_destroy(emg_bullet_gyros *set)
{
    for (BodyEntry &e : set->bodies)
        if (e.used) registry_release(e.body);
    set->bodies.clear();
    set->body_count = 0;
}

}  // namespace emg_bullet_detail

extern "C" {

emg_bullet_body_def emg_bullet_body_def_default(void)
{
    emg_bullet_body_def d{};
    d.rigid_body = nullptr;
    d.body = nullptr;
    d.guard = kBodyDefGuard;
    return d;
}

emg_status emg_bullet_body_def_from_body(const btRigidBody *rigid_body, emg_body_def *def, emg_error *err)
{
    const char *fn = "emg_bullet_body_def_from_body";
    if (!rigid_body) return emg_fail(err, EMG_ERR_INVALID, "body", "%s: the body is NULL", fn);
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "%s: the def is NULL", fn);
    if (def->guard != emg_body_def_default().guard)
        return emg_fail(err, EMG_ERR_INVALID, "def",
                        "%s: the def was not made by emg_body_def_default() (start from it)", fn);
    if (rigid_body->isStaticOrKinematicObject() || !(rigid_body->getInvMass() > 0))
        return emg_fail(err, EMG_ERR_INVALID, "body",
                        "%s: the body is static or kinematic (inverse mass %.17g, collision flags 0x%x): a force "
                        "does not move it (allowed: a dynamic body, mass > 0)",
                        fn, rigid_body->getInvMass(), static_cast<unsigned>(rigid_body->getCollisionFlags()));
    emg_body_def out = *def;
    out.mass = 1.0 / rigid_body->getInvMass();
    from_bt(rigid_body->getLocalInertia(), out.principal_moments);
    for (int i = 0; i < 9; ++i) out.principal_axes_body[i] = i % 4 == 0 ? 1.0 : 0.0;
    out.com_body[0] = out.com_body[1] = out.com_body[2] = 0;
    from_bt(rigid_body->getGravity(), out.gravity_world);
    out.engine_applies_weight = 1;  // Bullet's applyGravity adds m g (the body's own gravity) every step
    *def = out;
    emg_error_clear(err);
    return EMG_OK;
}

emg_status emg_bullet_attach_body(emg_bullet_gyros *set, const emg_bullet_body_def *def, int *index_out, emg_error *err)
{
    const char *fn = "emg_bullet_attach_body";
    if (index_out) *index_out = -1;
    emg_status st = check_attach(set, def, err);
    if (st != EMG_OK) return st;
    BodyEntry entry;
    entry.used = true;
    entry.body = def->rigid_body;
    if ((st = emg_body_init(&entry.model, def->body, err)) != EMG_OK)
        return emg_error_prefix(err, st, "body.", "%s: ", fn);
    try {
        set->bodies.reserve(set->bodies.size() + 1);
    } catch (const std::bad_alloc &) {
        return emg_fail(err, EMG_ERR_NOMEM, nullptr, "%s: out of memory", fn);
    }
    if ((st = registry_claim_as(entry.body, set, fn, "rigid_body", err)) != EMG_OK) return st;
    if (set->attached_count + set->body_count == 0 && (st = install_callbacks(set, err)) != EMG_OK) {
        registry_release(entry.body);
        return st;
    }
    set->bodies.push_back(entry);  // capacity reserved above: no throw
    set->body_count += 1;
    if (index_out) *index_out = static_cast<int>(set->bodies.size() - 1);
    emg_error_clear(err);
    return EMG_OK;
}

emg_status emg_bullet_detach_body(emg_bullet_gyros *set, int index, emg_error *err)
{
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "emg_bullet_detach_body: the set is NULL");
    if (index < 0 || index >= static_cast<int>(set->bodies.size()) || !set->bodies[static_cast<size_t>(index)].used)
        return emg_fail(err, EMG_ERR_INVALID, "index",
                        "emg_bullet_detach_body: bodies[%d]: index %d is not attached (the set has issued %d body "
                        "indices, %d attached now)",
                        index, index, static_cast<int>(set->bodies.size()), set->body_count);
    BodyEntry &e = set->bodies[static_cast<size_t>(index)];
    registry_release(e.body);
    e.used = false;
    e.applied = false;
    set->body_count -= 1;
    if (set->attached_count + set->body_count == 0) remove_callbacks(set);
    emg_error_clear(err);
    return EMG_OK;
}

int emg_bullet_body_count(const emg_bullet_gyros *set) { return set ? set->body_count : 0; }

}  // extern "C"
