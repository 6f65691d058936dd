// The Bullet adapter's substep work: the pre-tick (save the accumulators,
// add the gyro's forces) and post-tick (restore them, check what the
// substep produced, advance the clock), the recorded status and warning.
#include <cstdio>

#include "bullet_internal.h"
#include "emgyro/apply.h"
#include "emgyro/torque.h"

using namespace emg_bullet_detail;

namespace emg_bullet_detail {

void record(emg_bullet_gyros *set, emg_status status, const char *field, const char *message)
{
    if (set->first_error.status != EMG_OK) return;
    emg_fail(&set->first_error, status, field, "%s", message);
}

}  // namespace emg_bullet_detail

namespace {

// Record gyro i's non-finite state (formatted only on failure: the loops run every substep).
void record_nonfinite(emg_bullet_gyros *set, size_t i, const char *when)
{
    char field[32], msg[200];
    std::snprintf(field, sizeof field, "gyros[%d]", gyro_handle(set, i));
    std::snprintf(msg, sizeof msg, "bullet: gyro %d's pose or velocity is not finite %s t = %.17g s",
                  gyro_handle(set, i), when, set->t);
    record(set, EMG_ERR_NONFINITE, field, msg);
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

// Note a substep past Bullet's rotation cap (|w| dt > ANGULAR_MOTION_THRESHOLD).
void record_cap(emg_bullet_gyros *set, size_t i, double angle, double w_norm)
{
    if (set->cap_count == 0) {
        set->cap_first_gyro = gyro_handle(set, i);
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
                      gyro_handle(set, i), set->t, angle, ANGULAR_MOTION_THRESHOLD / w_norm);
        record(set, EMG_ERR_INVALID, "h", msg);
    }
}

}  // namespace

namespace emg_bullet_detail {

emg_state body_state(const btRigidBody *body, double t)
{
    emg_state s{};
    s.t = t;
    quat_from_bt(body->getCenterOfMassTransform().getRotation(), s.q);
    const btVector3 w_body = body->getCenterOfMassTransform().getBasis().transpose() * body->getAngularVelocity();
    from_bt(w_body, s.w_body);
    return s;
}

namespace {

// The user's body-frame perturbation at the body's state and time t, rotated to the world [N m].
btVector3 perturb_world(const Gyro &g, double t)
{
    const emg_state s = body_state(g.body, t);
    double p_body[3];
    emg_torque_terms(&g.model, &s, EMG_TERM_PERTURB, p_body);
    return g.body->getCenterOfMassTransform().getBasis() * to_bt(p_body);
}

// Gyro g's loads at the body's state and time t, world frame: the force at
// the centre of mass [N] and the couple about it [N m], from the core's
// world-frame kernel (emgyro/apply.h) with the constants folded at attach,
// plus the perturbation.
void loads_world(const Gyro &g, double t, btVector3 &force, btVector3 &torque)
{
    const btMatrix3x3 &R = g.body->getCenterOfMassTransform().getBasis();
    const double z[3] = {R[0].z(), R[1].z(), R[2].z()};  // the body's symmetry axis, world
    double w[3], v[3], f[3], tau[3];
    from_bt(g.body->getAngularVelocity(), w);
    from_bt(g.body->getLinearVelocity(), v);
    emg_apply_world(&g.coeffs, z, w, v, f, tau);
    force = to_bt(f);
    torque = to_bt(tau);
    if (g.model.def.perturb) torque += perturb_world(g, t);
}

}  // namespace

}  // namespace emg_bullet_detail

extern "C" {

void emg_bullet_pre_tick(emg_bullet_gyros *set, double dt)
{
    if (!set) return;
    set->bad_dt = !(dt > 0 && std::isfinite(dt));
    if (set->bad_dt) {
        char msg[200];
        std::snprintf(msg, sizeof msg,
                      "bullet: a substep of dt = %g s at t = %.17g s (stepSimulation's step must be finite and "
                      "> 0); no forces were applied and the set's time was kept",
                      dt, set->t);
        record(set, EMG_ERR_INVALID, "dt", msg);
        for (Gyro &g : set->gyros) g.applied = g.acc.saved = false;
        return;
    }
    for (size_t i = 0; i < set->gyros.size(); ++i) {
        Gyro &g = set->gyros[i];
        g.applied = false;
        g.acc.saved = false;
        if (!g.attached) continue;
        btRigidBody *body = g.body;
        if (!body_in_world(body, set->world)) {
            char msg[200];
            std::snprintf(msg, sizeof msg,
                          "bullet: gyro %d's body is no longer in the set's world at t = %.17g s (removed while "
                          "attached: detach it first)",
                          gyro_handle(set, i), set->t);
            record(set, EMG_ERR_INVALID, "body.world", msg);
            continue;
        }
        if (!body_finite(body)) {
            record_nonfinite(set, i, "at");
            continue;
        }
        if (g.weight == EMG_BULLET_WEIGHT_WORLD_GRAVITY && !gravity_matches(body->getGravity(), g.model.def.gravity)) {
            char msg[240];
            const btVector3 gr = body->getGravity();
            std::snprintf(msg, sizeof msg,
                          "bullet: gyro %d's body gravity became (%.17g, %.17g, %.17g) m/s^2 at t = %.17g s; "
                          "the model needs (0, 0, %.17g)",
                          gyro_handle(set, i), gr.x(), gr.y(), gr.z(), set->t, -g.model.def.gravity);
            record(set, EMG_ERR_INVALID, "body.gravity", msg);
            continue;
        }
        g.saved_force = body->getTotalForce();
        g.saved_torque = body->getTotalTorque();
        g.applied = true;
        // Lorentz (the force at the charge: at G with its couple) and the other terms as one couple (the
        // weight is Bullet's gravity). Kept for the accurate mode's copy.
        if (g.lorentz || g.couples) {
            loads_world(g, set->t, g.gyro_force, g.gyro_torque);
            if (g.lorentz) body->applyCentralForce(g.gyro_force);
            body->applyTorque(g.gyro_torque);
        }
        // The accurate mode's x_n.
        if (g.acc.on) {
            g.acc.before.transform = body->getCenterOfMassTransform();
            g.acc.before.v = body->getLinearVelocity();
            g.acc.before.w = body->getAngularVelocity();
            g.acc.saved = true;
        }
    }
    if (!set->bodies.empty()) bodies_pre_tick(set);
}

void emg_bullet_post_tick(emg_bullet_gyros *set, double dt)
{
    if (!set) return;
    if (set->bad_dt) {  // recorded by the pre-tick; the clock stays
        set->bad_dt = false;
        return;
    }
    if (!(dt > 0 && std::isfinite(dt))) {  // a program calling post-tick alone
        char msg[160];
        std::snprintf(msg, sizeof msg, "bullet: a substep of dt = %g s at t = %.17g s; the set's time was kept", dt,
                      set->t);
        record(set, EMG_ERR_INVALID, "dt", msg);
        return;
    }
    for (size_t i = 0; i < set->gyros.size(); ++i) {
        Gyro &g = set->gyros[i];
        if (!g.attached) continue;
        if (g.applied) {
            // Exact restore (factors are (1,1,1), checked at attach).
            g.body->clearForces();
            if (g.acc.saved) g.acc.user_load = accurate_user_load(g);
            g.body->applyCentralForce(g.saved_force);
            g.body->applyTorque(g.saved_torque);
            g.applied = false;
        }
    }
    if (!set->bodies.empty()) bodies_post_tick(set);
    // The accurate gyros' correction (their copies never touch the bodies' accumulators).
    if (set->accurate_count > 0) accurate_post_tick(set, dt);
    for (size_t i = 0; i < set->gyros.size(); ++i) {
        Gyro &g = set->gyros[i];
        if (!g.attached) continue;
        // This substep's result: a blow-up is reported by the step that made it.
        if (!body_finite(g.body)) {
            record_nonfinite(set, i, "after the substep ending at");
            continue;
        }
        // An accurate gyro's rotation is the core's, not Bullet's: the cap does not apply.
        if (g.acc.on && g.acc.saved) continue;
        // Bullet's own test in btTransformUtil::integrateTransform, on the
        // angular velocity this substep's integration used.
        const double w_norm = g.body->getAngularVelocity().length();
        if (w_norm * dt > ANGULAR_MOTION_THRESHOLD) record_cap(set, i, w_norm * dt, w_norm);
    }
    if (set->cap_count) update_warning(set);
    set->t += dt;
}

double emg_bullet_time(const emg_bullet_gyros *set) { return set ? set->t : 0.0; }

emg_status emg_bullet_set_time(emg_bullet_gyros *set, double t, emg_error *err)
{
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "emg_bullet_set_time: set is NULL");
    if (!std::isfinite(t)) return emg_fail(err, EMG_ERR_INVALID, "t", "emg_bullet_set_time: t = %g is not finite", t);
    set->t = t;
    emg_error_clear(err);
    return EMG_OK;
}

emg_status emg_bullet_status(const emg_bullet_gyros *set, emg_error *err)
{
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "emg_bullet_status: set is NULL");
    if (set->first_error.status == EMG_OK) {
        emg_error_clear(err);
        return EMG_OK;
    }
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

}  // extern "C"
