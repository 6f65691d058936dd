// The Bullet adapter: see emgyro/bullet.h for what it does and why.
#include "emgyro/bullet.h"

#include <LinearMath/btTransformUtil.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <new>
#include <vector>

#include "emgyro/rotation.h"
#include "emgyro/torque.h"

namespace {

// One attached gyro.
struct Gyro {
    bool attached = false;
    emg_model model{};
    btRigidBody *body = nullptr;
    btVector3 fixed_point_world{0, 0, 0};
    emg_bullet_weight weight = EMG_BULLET_WEIGHT_WORLD_GRAVITY;
    // What attach changed, restored by detach.
    int saved_activation_state = 0;
    int saved_flags = 0;
    btVector3 saved_gravity{0, 0, 0};
    // The accumulators as they were before this substep's pre-tick.
    bool applied = false;
    btVector3 saved_force{0, 0, 0};
    btVector3 saved_torque{0, 0, 0};
    // The averaged predictor's monitor (emg_bullet_monitor_start).
    bool has_avg = false;
    emg_avg avg{};
};

bool finite3(const btVector3 &v)
{
    return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

btVector3 to_bt(const double v[3]) { return btVector3(v[0], v[1], v[2]); }

void from_bt(const btVector3 &v, double out[3])
{
    out[0] = v.x();
    out[1] = v.y();
    out[2] = v.z();
}

// Core quaternion (w, x, y, z) <-> btQuaternion (x, y, z, w).
btQuaternion quat_to_bt(const double q[4]) { return btQuaternion(q[1], q[2], q[3], q[0]); }

void quat_from_bt(const btQuaternion &q, double out[4])
{
    out[0] = q.w();
    out[1] = q.x();
    out[2] = q.y();
    out[3] = q.z();
}

// The body's state about O in the core's conventions at time t.
emg_state body_state(const btRigidBody *body, double t)
{
    emg_state s{};
    s.t = t;
    quat_from_bt(body->getCenterOfMassTransform().getRotation(), s.q);
    const btVector3 w_body =
        body->getCenterOfMassTransform().getBasis().transpose() * body->getAngularVelocity();
    from_bt(w_body, s.w_body);
    return s;
}

bool body_state_finite(const btRigidBody *body)
{
    const btTransform &tr = body->getCenterOfMassTransform();
    const btQuaternion q = tr.getRotation();
    return finite3(tr.getOrigin()) && std::isfinite(q.x()) && std::isfinite(q.y()) &&
           std::isfinite(q.z()) && std::isfinite(q.w()) && finite3(body->getLinearVelocity()) &&
           finite3(body->getAngularVelocity());
}

bool gravity_matches(const btVector3 &gravity, double g)
{
    const btVector3 want(0, 0, -g);
    return (gravity - want).length() <= 1e-12 * (g > 1 ? g : 1);
}

bool near_rel(double a, double b, double rel) { return std::fabs(a - b) <= rel * std::fabs(b); }

}  // namespace

struct emg_bullet_gyros {
    btDiscreteDynamicsWorld *world = nullptr;
    emg_bullet_gyros_def def{};
    bool installed = false;
    double t = 0;
    std::vector<Gyro> gyros;
    int attached_count = 0;
    // Recorded problems.
    emg_error first_error{};
    long cap_count = 0;
    int cap_first_gyro = -1;
    double cap_first_t = 0;
    double cap_max_angle = 0;   // largest |w| h seen past the cap [rad]
    char warning[256] = {0};
};

namespace {

void pre_tick_cb(btDynamicsWorld *world, btScalar dt)
{
    emg_bullet_pre_tick(static_cast<emg_bullet_gyros *>(world->getWorldUserInfo()), dt);
}

void post_tick_cb(btDynamicsWorld *world, btScalar dt)
{
    emg_bullet_post_tick(static_cast<emg_bullet_gyros *>(world->getWorldUserInfo()), dt);
}

// Record the first problem of the set (later ones are dropped).
void record(emg_bullet_gyros *set, emg_status status, const char *field, const char *message)
{
    if (set->first_error.status != EMG_OK) return;
    emg_fail(&set->first_error, status, field, "%s", message);
}

void update_warning(emg_bullet_gyros *set)
{
    if (set->cap_count == 0) {
        set->warning[0] = '\0';
        return;
    }
    std::snprintf(set->warning, sizeof set->warning,
                  "bullet: %ld substep(s) rotated a gyro by more than Bullet's cap of pi/4 rad per "
                  "substep (first: gyro %d at t = %.17g s; largest |w| h = %.17g rad): the orientation "
                  "is wrong there; use a smaller step",
                  set->cap_count, set->cap_first_gyro, set->cap_first_t, set->cap_max_angle);
}

}  // namespace

extern "C" {

emg_bullet_gyros_def emg_bullet_gyros_def_default(void)
{
    emg_bullet_gyros_def def{};
    def.install_callbacks = 1;
    def.cap_policy = EMG_BULLET_CAP_WARN;
    def.t0 = 0;
    return def;
}

emg_bullet_attach_def emg_bullet_attach_def_default(void)
{
    emg_bullet_attach_def def{};
    def.weight = EMG_BULLET_WEIGHT_WORLD_GRAVITY;
    return def;
}

emg_bullet_build_def emg_bullet_build_def_default(void)
{
    emg_bullet_build_def def{};
    def.state0.q[0] = 1;
    def.joint_erp = 0.2;
    def.joint_cfm = 0;
    def.collision_group = 0;
    def.collision_mask = 0;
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
    return EMG_OK;
}

emg_status emg_bullet_gyros_create(btDiscreteDynamicsWorld *world, const emg_bullet_gyros_def *def,
                                   emg_bullet_gyros **set_out, emg_error *err)
{
    if (!set_out) return emg_fail(err, EMG_ERR_INVALID, "set_out", "emg_bullet_gyros_create: set_out is NULL");
    *set_out = nullptr;
    if (!world) return emg_fail(err, EMG_ERR_INVALID, "world", "emg_bullet_gyros_create: world is NULL");
    emg_status st = emg_bullet_check_build(err);
    if (st != EMG_OK) return st;
    const emg_bullet_gyros_def d = def ? *def : emg_bullet_gyros_def_default();
    if (!std::isfinite(d.t0))
        return emg_fail(err, EMG_ERR_INVALID, "t0", "emg_bullet_gyros_create: t0 = %g is not finite", d.t0);
    if (d.cap_policy != EMG_BULLET_CAP_WARN && d.cap_policy != EMG_BULLET_CAP_ERROR)
        return emg_fail(err, EMG_ERR_INVALID, "cap_policy",
                        "emg_bullet_gyros_create: cap_policy = %d is not EMG_BULLET_CAP_WARN (0) or "
                        "EMG_BULLET_CAP_ERROR (1)",
                        static_cast<int>(d.cap_policy));
    if (d.install_callbacks && world->getWorldUserInfo() != nullptr)
        return emg_fail(err, EMG_ERR_INVALID, "world.user_info",
                        "emg_bullet_gyros_create: the world's user info is already set (%p); the set "
                        "needs it for its tick callbacks. Create the set with install_callbacks = 0 and "
                        "call emg_bullet_pre_tick / emg_bullet_post_tick from your own callbacks",
                        world->getWorldUserInfo());
    emg_bullet_gyros *set = new (std::nothrow) emg_bullet_gyros;
    if (!set) return emg_fail(err, EMG_ERR_NOMEM, nullptr, "emg_bullet_gyros_create: out of memory");
    set->world = world;
    set->def = d;
    set->t = d.t0;
    if (d.install_callbacks) {
        world->setInternalTickCallback(pre_tick_cb, set, true);
        world->setInternalTickCallback(post_tick_cb, set, false);
        set->installed = true;
    }
    *set_out = set;
    return EMG_OK;
}

void emg_bullet_gyros_destroy(emg_bullet_gyros *set)
{
    if (!set) return;
    for (int i = 0; i < static_cast<int>(set->gyros.size()); ++i)
        if (set->gyros[static_cast<size_t>(i)].attached) emg_bullet_detach(set, i, nullptr);
    if (set->installed) {
        set->world->setInternalTickCallback(nullptr, nullptr, true);
        set->world->setInternalTickCallback(nullptr, nullptr, false);
    }
    delete set;
}

emg_status emg_bullet_attach(emg_bullet_gyros *set, const emg_bullet_attach_def *def, int *index_out,
                             emg_error *err)
{
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "emg_bullet_attach: set is NULL");
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "emg_bullet_attach: def is NULL");
    if (!def->model) return emg_fail(err, EMG_ERR_INVALID, "model", "emg_bullet_attach: def->model is NULL");
    if (!def->body) return emg_fail(err, EMG_ERR_INVALID, "body", "emg_bullet_attach: def->body is NULL");
    emg_error verr;
    if (emg_model_validate(&def->model->def, &verr) != EMG_OK) {
        char field[sizeof verr.field];
        std::snprintf(field, sizeof field, "model.%.50s", verr.field);
        return emg_fail(err, EMG_ERR_INVALID, field, "emg_bullet_attach: %.480s", verr.message);
    }
    const emg_model &m = *def->model;
    btRigidBody *body = def->body;
    for (const Gyro &g : set->gyros)
        if (g.attached && g.body == body)
            return emg_fail(err, EMG_ERR_INVALID, "body", "emg_bullet_attach: this body is already attached to the set");
    if (body->isStaticOrKinematicObject() || body->getInvMass() == 0)
        return emg_fail(err, EMG_ERR_INVALID, "body", "emg_bullet_attach: the body is static or kinematic; a gyro must be a dynamic body");
    if (set->world->getCollisionObjectArray().findLinearSearch(body) == set->world->getNumCollisionObjects())
        return emg_fail(err, EMG_ERR_INVALID, "body.world",
                        "emg_bullet_attach: the body is not in the set's world (addRigidBody it first)");
    for (int i = 0; i < 3; ++i)
        if (!std::isfinite(def->fixed_point_world[i]))
            return emg_fail(err, EMG_ERR_INVALID, "fixed_point_world",
                            "emg_bullet_attach: fixed_point_world[%d] = %g is not finite", i,
                            def->fixed_point_world[i]);
    if (def->weight != EMG_BULLET_WEIGHT_WORLD_GRAVITY && def->weight != EMG_BULLET_WEIGHT_BODY_GRAVITY)
        return emg_fail(err, EMG_ERR_INVALID, "weight",
                        "emg_bullet_attach: weight = %d is not EMG_BULLET_WEIGHT_WORLD_GRAVITY (0) or "
                        "EMG_BULLET_WEIGHT_BODY_GRAVITY (1)",
                        static_cast<int>(def->weight));
    if (!body_state_finite(body))
        return emg_fail(err, EMG_ERR_NONFINITE, "body", "emg_bullet_attach: the body's pose or velocity is not finite");

    const double mass = m.def.mass;
    const double zg = m.com_body[2];
    const double a_cm = m.inertia_body[0] - mass * zg * zg;
    const double c_cm = m.inertia_body[2];
    if (!near_rel(1.0 / body->getInvMass(), mass, 1e-9))
        return emg_fail(err, EMG_ERR_INVALID, "body.mass",
                        "emg_bullet_attach: the body's mass is %.17g kg but the model's is %.17g kg",
                        1.0 / body->getInvMass(), mass);
    const btVector3 inv_i = body->getInvInertiaDiagLocal();
    const double want_inv[3] = {1.0 / a_cm, 1.0 / a_cm, 1.0 / c_cm};
    for (int i = 0; i < 3; ++i)
        if (!near_rel(inv_i[i], want_inv[i], 1e-9))
            return emg_fail(err, EMG_ERR_INVALID, "body.inertia",
                            "emg_bullet_attach: the body's inertia about its centre of mass is (%.17g, "
                            "%.17g, %.17g) kg m^2 but the model needs diag(A - m z_G^2, A - m z_G^2, C) = "
                            "(%.17g, %.17g, %.17g) kg m^2 (body z the symmetry axis)",
                            inv_i[0] > 0 ? 1 / inv_i[0] : 0.0, inv_i[1] > 0 ? 1 / inv_i[1] : 0.0,
                            inv_i[2] > 0 ? 1 / inv_i[2] : 0.0, a_cm, a_cm, c_cm);
    const btTransform &tr = body->getCenterOfMassTransform();
    const btVector3 o_world = to_bt(def->fixed_point_world);
    const btVector3 com_want = o_world + tr.getBasis() * btVector3(0, 0, zg);
    const double com_off = (tr.getOrigin() - com_want).length();
    if (com_off > 1e-9 * (1 + std::fabs(zg)))
        return emg_fail(err, EMG_ERR_INVALID, "body.com",
                        "emg_bullet_attach: the body's centre of mass is %.17g m from O + R (0,0,z_G) "
                        "(z_G = %.17g m); Bullet's body origin must be the centre of mass",
                        com_off, zg);
    const int flags = body->getFlags();
    if (!(flags & (BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY | BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_WORLD |
                   BT_ENABLE_GYROSCOPIC_FORCE_EXPLICIT)))
        return emg_fail(err, EMG_ERR_INVALID, "body.flags",
                        "emg_bullet_attach: the body has no gyroscopic flag (flags = 0x%x); set "
                        "getFlags() | BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY: without it precession "
                        "goes badly wrong",
                        static_cast<unsigned>(flags));
    if (body->getLinearDamping() != 0 || body->getAngularDamping() != 0)
        return emg_fail(err, EMG_ERR_INVALID, "body.damping",
                        "emg_bullet_attach: the body has Bullet damping (linear %g, angular %g); it must "
                        "be 0: the model's damping is I1, I3",
                        body->getLinearDamping(), body->getAngularDamping());
    if (body->getLinearFactor() != btVector3(1, 1, 1))
        return emg_fail(err, EMG_ERR_INVALID, "body.linear_factor", "emg_bullet_attach: the body's linear factor is not (1, 1, 1)");
    if (body->getAngularFactor() != btVector3(1, 1, 1))
        return emg_fail(err, EMG_ERR_INVALID, "body.angular_factor", "emg_bullet_attach: the body's angular factor is not (1, 1, 1)");
    if (def->weight == EMG_BULLET_WEIGHT_WORLD_GRAVITY && !gravity_matches(body->getGravity(), m.def.gravity)) {
        const btVector3 g = body->getGravity();
        return emg_fail(err, EMG_ERR_INVALID, "body.gravity",
                        "emg_bullet_attach: the body's gravity is (%.17g, %.17g, %.17g) m/s^2 but the "
                        "model needs (0, 0, %.17g) (world Z up); set the world's gravity or use "
                        "EMG_BULLET_WEIGHT_BODY_GRAVITY",
                        g.x(), g.y(), g.z(), -m.def.gravity);
    }

    size_t slot = set->gyros.size();
    for (size_t i = 0; i < set->gyros.size(); ++i)
        if (!set->gyros[i].attached) {
            slot = i;
            break;
        }
    if (slot == set->gyros.size()) {
        try {
            set->gyros.emplace_back();
        } catch (const std::bad_alloc &) {
            return emg_fail(err, EMG_ERR_NOMEM, nullptr, "emg_bullet_attach: out of memory");
        }
    }
    Gyro &g = set->gyros[slot];
    g = Gyro{};
    g.attached = true;
    g.model = m;
    g.body = body;
    g.fixed_point_world = o_world;
    g.weight = def->weight;
    g.saved_activation_state = body->getActivationState();
    g.saved_flags = flags;
    g.saved_gravity = body->getGravity();
    body->forceActivationState(DISABLE_DEACTIVATION);
    if (def->weight == EMG_BULLET_WEIGHT_BODY_GRAVITY) {
        body->setFlags(flags | BT_DISABLE_WORLD_GRAVITY);
        body->setGravity(btVector3(0, 0, -m.def.gravity));
    }
    set->attached_count += 1;
    if (index_out) *index_out = static_cast<int>(slot);
    return EMG_OK;
}

emg_status emg_bullet_detach(emg_bullet_gyros *set, int index, emg_error *err)
{
    if (!set || index < 0 || index >= static_cast<int>(set->gyros.size()) ||
        !set->gyros[static_cast<size_t>(index)].attached)
        return emg_fail(err, EMG_ERR_INVALID, "index", "emg_bullet_detach: gyro %d is not attached", index);
    Gyro &g = set->gyros[static_cast<size_t>(index)];
    if (g.weight == EMG_BULLET_WEIGHT_BODY_GRAVITY) {
        g.body->setFlags(g.saved_flags);
        g.body->setGravity(g.saved_gravity);
    }
    g.body->forceActivationState(g.saved_activation_state);
    g = Gyro{};
    set->attached_count -= 1;
    return EMG_OK;
}

int emg_bullet_gyro_count(const emg_bullet_gyros *set) { return set ? set->attached_count : 0; }

void emg_bullet_pre_tick(emg_bullet_gyros *set, double dt)
{
    (void)dt;
    if (!set) return;
    for (size_t i = 0; i < set->gyros.size(); ++i) {
        Gyro &g = set->gyros[i];
        g.applied = false;
        if (!g.attached) continue;
        btRigidBody *body = g.body;
        if (!body_state_finite(body)) {
            char field[32]; /* formatted only on failure: this loop runs every substep */
            std::snprintf(field, sizeof field, "gyros[%d]", static_cast<int>(i));
            char msg[200];
            std::snprintf(msg, sizeof msg, "bullet: gyro %d's pose or velocity is not finite at t = %.17g s",
                          static_cast<int>(i), set->t);
            record(set, EMG_ERR_NONFINITE, field, msg);
            continue;
        }
        if (g.weight == EMG_BULLET_WEIGHT_WORLD_GRAVITY && !gravity_matches(body->getGravity(), g.model.def.gravity)) {
            char msg[240];
            const btVector3 gr = body->getGravity();
            std::snprintf(msg, sizeof msg,
                          "bullet: gyro %d's body gravity became (%.17g, %.17g, %.17g) m/s^2 at t = %.17g s; "
                          "the model needs (0, 0, %.17g)",
                          static_cast<int>(i), gr.x(), gr.y(), gr.z(), set->t, -g.model.def.gravity);
            record(set, EMG_ERR_INVALID, "body.gravity", msg);
            continue;
        }
        g.saved_force = body->getTotalForce();
        g.saved_torque = body->getTotalTorque();
        g.applied = true;

        const emg_state s = body_state(body, set->t);
        const btMatrix3x3 &R = body->getCenterOfMassTransform().getBasis();
        // Lorentz: the force at the charge with that point's velocity.
        if (g.model.def.charge != 0 && g.model.lorentz_coeff != 0) {
            const btVector3 rel = R * btVector3(0, 0, g.model.charge_pos_body[2] - g.model.com_body[2]);
            double v[3], f[3];
            from_bt(body->getVelocityInLocalPoint(rel), v);
            emg_lorentz_force_world(&g.model, v, f);
            body->applyForce(to_bt(f), rel);
        }
        // The other terms as a couple (the weight is Bullet's gravity).
        double tau_body[3];
        emg_torque_terms(&g.model, &s, EMG_TERM_NEWTONIAN | EMG_TERM_DISSIPATIVE | EMG_TERM_PERTURB, tau_body);
        body->applyTorque(R * to_bt(tau_body));
    }
}

void emg_bullet_post_tick(emg_bullet_gyros *set, double dt)
{
    if (!set) return;
    for (size_t i = 0; i < set->gyros.size(); ++i) {
        Gyro &g = set->gyros[i];
        if (!g.attached) continue;
        if (g.applied) {
            // Exact restore (factors are (1,1,1), checked at attach).
            g.body->clearForces();
            g.body->applyCentralForce(g.saved_force);
            g.body->applyTorque(g.saved_torque);
            g.applied = false;
        }
        // Bullet's own test in btTransformUtil::integrateTransform, on the
        // angular velocity this substep's integration used.
        const double angle = g.body->getAngularVelocity().length() * dt;
        if (angle > ANGULAR_MOTION_THRESHOLD) {
            if (set->cap_count == 0) {
                set->cap_first_gyro = static_cast<int>(i);
                set->cap_first_t = set->t;
            }
            set->cap_count += 1;
            if (angle > set->cap_max_angle) set->cap_max_angle = angle;
            if (set->def.cap_policy == EMG_BULLET_CAP_ERROR) {
                char msg[320];
                std::snprintf(msg, sizeof msg,
                              "bullet: gyro %d at t = %.17g s turned by |w| h = %.17g rad in one substep, past "
                              "Bullet's cap of pi/4 rad: its orientation is wrong; the substep must be below "
                              "pi / (4 |w|) = %.17g s",
                              static_cast<int>(i), set->t, angle,
                              ANGULAR_MOTION_THRESHOLD / g.body->getAngularVelocity().length());
                record(set, EMG_ERR_INVALID, "h", msg);
            }
        }
    }
    update_warning(set);
    set->t += dt;
}

double emg_bullet_time(const emg_bullet_gyros *set) { return set ? set->t : 0.0; }

emg_status emg_bullet_set_time(emg_bullet_gyros *set, double t, emg_error *err)
{
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "emg_bullet_set_time: set is NULL");
    if (!std::isfinite(t)) return emg_fail(err, EMG_ERR_INVALID, "t", "emg_bullet_set_time: t = %g is not finite", t);
    set->t = t;
    return EMG_OK;
}

emg_status emg_bullet_status(const emg_bullet_gyros *set, emg_error *err)
{
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "emg_bullet_status: set is NULL");
    if (set->first_error.status == EMG_OK) return EMG_OK;
    if (err) *err = set->first_error;
    return set->first_error.status;
}

const char *emg_bullet_warning(const emg_bullet_gyros *set)
{
    if (!set || set->cap_count == 0) return nullptr;
    return set->warning;
}

long emg_bullet_cap_exceeded_count(const emg_bullet_gyros *set) { return set ? set->cap_count : 0; }

void emg_bullet_clear_status(emg_bullet_gyros *set)
{
    if (!set) return;
    emg_error_clear(&set->first_error);
    set->cap_count = 0;
    set->cap_first_gyro = -1;
    set->cap_first_t = 0;
    set->cap_max_angle = 0;
    set->warning[0] = '\0';
}

static const Gyro *gyro_at(const emg_bullet_gyros *set, int index)
{
    if (!set || index < 0 || index >= static_cast<int>(set->gyros.size())) return nullptr;
    const Gyro &g = set->gyros[static_cast<size_t>(index)];
    return g.attached ? &g : nullptr;
}

emg_status emg_bullet_model_torque(const emg_bullet_gyros *set, int index, unsigned terms,
                                   double torque_body[3], emg_error *err)
{
    const Gyro *g = gyro_at(set, index);
    if (!g) return emg_fail(err, EMG_ERR_INVALID, "index", "emg_bullet_model_torque: gyro %d is not attached", index);
    const emg_state s = body_state(g->body, set->t);
    emg_torque_terms(&g->model, &s, terms, torque_body);
    return EMG_OK;
}

emg_status emg_bullet_read(const emg_bullet_gyros *set, int index, emg_bullet_reading *out, emg_error *err)
{
    const Gyro *g = gyro_at(set, index);
    if (!g) return emg_fail(err, EMG_ERR_INVALID, "index", "emg_bullet_read: gyro %d is not attached", index);
    if (!out) return emg_fail(err, EMG_ERR_INVALID, "out", "emg_bullet_read: out is NULL");
    if (!body_state_finite(g->body))
        return emg_fail(err, EMG_ERR_NONFINITE, "body",
                        "emg_bullet_read: gyro %d's pose or velocity is not finite at t = %.17g s", index, set->t);
    out->state = body_state(g->body, set->t);
    emg_euler_from_quat(out->state.q, out->euler);
    emg_invariants_eval(&g->model, &out->state, &out->invariants);
    const btTransform &tr = g->body->getCenterOfMassTransform();
    const btVector3 o_now = tr.getOrigin() - tr.getBasis() * btVector3(0, 0, g->model.com_body[2]);
    from_bt(o_now, out->point_o_world);
    out->joint_drift = (o_now - g->fixed_point_world).length();
    return EMG_OK;
}

btRigidBody *emg_bullet_body(const emg_bullet_gyros *set, int index)
{
    const Gyro *g = gyro_at(set, index);
    return g ? g->body : nullptr;
}

emg_status emg_bullet_monitor_start(emg_bullet_gyros *set, int index, double horizon,
                                    const emg_avg_options *opts, emg_error *err)
{
    if (!gyro_at(set, index))
        return emg_fail(err, EMG_ERR_INVALID, "index", "emg_bullet_monitor_start: gyro %d is not attached", index);
    Gyro &g = set->gyros[static_cast<size_t>(index)];
    g.has_avg = false;
    if (!body_state_finite(g.body))
        return emg_fail(err, EMG_ERR_NONFINITE, "body",
                        "emg_bullet_monitor_start: gyro %d's pose or velocity is not finite", index);
    const emg_state s = body_state(g.body, set->t);
    emg_status st = emg_avg_init_with(&g.avg, &g.model, &s, horizon, opts, err);
    if (st != EMG_OK) return st;
    g.has_avg = true;
    return EMG_OK;
}

emg_status emg_bullet_monitor_deviation(const emg_bullet_gyros *set, int index, emg_avg_deviation *out,
                                        emg_error *err)
{
    const Gyro *g = gyro_at(set, index);
    if (!g) return emg_fail(err, EMG_ERR_INVALID, "index", "emg_bullet_monitor_deviation: gyro %d is not attached", index);
    if (!g->has_avg)
        return emg_fail(err, EMG_ERR_INVALID, "monitor",
                        "emg_bullet_monitor_deviation: gyro %d has no averaged monitor (call emg_bullet_monitor_start)", index);
    if (!out) return emg_fail(err, EMG_ERR_INVALID, "out", "emg_bullet_monitor_deviation: out is NULL");
    if (!body_state_finite(g->body))
        return emg_fail(err, EMG_ERR_NONFINITE, "body",
                        "emg_bullet_monitor_deviation: gyro %d's pose or velocity is not finite at t = %.17g s", index,
                        set->t);
    const emg_state s = body_state(g->body, set->t);
    return emg_avg_deviation_eval(&g->avg, &s, out, err);
}

const emg_avg *emg_bullet_monitor_predictor(const emg_bullet_gyros *set, int index)
{
    const Gyro *g = gyro_at(set, index);
    return g && g->has_avg ? &g->avg : nullptr;
}

emg_status emg_bullet_monitor_stop(emg_bullet_gyros *set, int index, emg_error *err)
{
    if (!gyro_at(set, index))
        return emg_fail(err, EMG_ERR_INVALID, "index", "emg_bullet_monitor_stop: gyro %d is not attached", index);
    set->gyros[static_cast<size_t>(index)].has_avg = false;
    return EMG_OK;
}

emg_status emg_bullet_build_gyro(btDiscreteDynamicsWorld *world, const emg_bullet_build_def *def,
                                 emg_bullet_built *built_out, emg_error *err)
{
    if (!built_out) return emg_fail(err, EMG_ERR_INVALID, "built_out", "emg_bullet_build_gyro: built_out is NULL");
    *built_out = emg_bullet_built{};
    if (!world) return emg_fail(err, EMG_ERR_INVALID, "world", "emg_bullet_build_gyro: world is NULL");
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "emg_bullet_build_gyro: def is NULL");
    if (!def->model) return emg_fail(err, EMG_ERR_INVALID, "model", "emg_bullet_build_gyro: def->model is NULL");
    emg_error verr;
    if (emg_model_validate(&def->model->def, &verr) != EMG_OK) {
        char field[sizeof verr.field];
        std::snprintf(field, sizeof field, "model.%.50s", verr.field);
        return emg_fail(err, EMG_ERR_INVALID, field, "emg_bullet_build_gyro: %.480s", verr.message);
    }
    double q[4];
    for (int i = 0; i < 4; ++i) {
        q[i] = def->state0.q[i];
        if (!std::isfinite(q[i]))
            return emg_fail(err, EMG_ERR_INVALID, "state0.q", "emg_bullet_build_gyro: state0.q[%d] = %g is not finite", i, q[i]);
    }
    if (emg_quat_normalize(q) == 0)
        return emg_fail(err, EMG_ERR_INVALID, "state0.q", "emg_bullet_build_gyro: state0.q is zero (need a unit quaternion)");
    for (int i = 0; i < 3; ++i) {
        if (!std::isfinite(def->state0.w_body[i]))
            return emg_fail(err, EMG_ERR_INVALID, "state0.w_body", "emg_bullet_build_gyro: state0.w_body[%d] = %g is not finite", i, def->state0.w_body[i]);
        if (!std::isfinite(def->fixed_point_world[i]))
            return emg_fail(err, EMG_ERR_INVALID, "fixed_point_world", "emg_bullet_build_gyro: fixed_point_world[%d] = %g is not finite", i, def->fixed_point_world[i]);
    }
    if (!(def->joint_erp >= 0 && def->joint_erp <= 1))
        return emg_fail(err, EMG_ERR_INVALID, "joint_erp", "emg_bullet_build_gyro: joint_erp = %g is outside [0, 1]", def->joint_erp);
    if (!(def->joint_cfm >= 0) || !std::isfinite(def->joint_cfm))
        return emg_fail(err, EMG_ERR_INVALID, "joint_cfm", "emg_bullet_build_gyro: joint_cfm = %g must be finite and >= 0", def->joint_cfm);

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

    // Bullet's classes allocate through btAlignedAlloc (BT_DECLARE_ALIGNED_ALLOCATOR).
    std::unique_ptr<btCollisionShape> shape;
    std::unique_ptr<btRigidBody> body;
    std::unique_ptr<btPoint2PointConstraint> joint;
    const btQuaternion rot = quat_to_bt(q);
    const btMatrix3x3 R(rot);
    const btVector3 o_world = to_bt(def->fixed_point_world);
    const btVector3 com_world = o_world + R * btVector3(0, 0, zg);
    try {
        shape.reset(new btCylinderShapeZ(
            btVector3(radius, radius, half_len > 1e-3 * radius ? half_len : 1e-3 * radius)));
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
        joint.reset(new btPoint2PointConstraint(*body, btVector3(0, 0, -zg)));
    } catch (const std::bad_alloc &) {
        return emg_fail(err, EMG_ERR_NOMEM, nullptr, "emg_bullet_build_gyro: out of memory");
    }
    joint->setParam(BT_CONSTRAINT_ERP, def->joint_erp);
    joint->setParam(BT_CONSTRAINT_CFM, def->joint_cfm);
    world->addRigidBody(body.get(), def->collision_group, def->collision_mask);
    world->addConstraint(joint.get(), true);
    built_out->body = body.release();
    built_out->joint = joint.release();
    built_out->shape = shape.release();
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
