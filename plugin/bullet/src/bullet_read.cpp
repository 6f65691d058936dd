// The Bullet adapter's readings: a gyro's state and invariants, the core
// torque the adapter stands for, the averaged monitor.
#include "bullet_internal.h"
#include "emgyro/rotation.h"
#include "emgyro/torque.h"

using namespace emg_bullet_detail;

namespace {

const Gyro *gyro_at(const emg_bullet_gyros *set, int index)
{
    const int slot = gyro_slot(set, index);
    return slot < 0 ? nullptr : &set->gyros[static_cast<size_t>(slot)];
}

// An attached gyro whose body is in the world with a finite state, or an
// error naming the cause (not attached, removed from the world, non-finite).
emg_status readable(const emg_bullet_gyros *set, int index, const char *caller, const Gyro **out, emg_error *err)
{
    const Gyro *g = gyro_at(set, index);
    if (!g) return not_attached(set, index, caller, err);
    if (!body_in_world(g->body, set->world))
        return emg_fail(err, EMG_ERR_INVALID, "body.world",
                        "%s: gyro %d's body is no longer in the set's world (removed while attached: detach it "
                        "first)",
                        caller, index);
    if (!body_finite(g->body))
        return emg_fail(err, EMG_ERR_NONFINITE, "body", "%s: gyro %d's pose or velocity is not finite at t = %.17g s",
                        caller, index, set->t);
    *out = g;
    return EMG_OK;
}

}  // namespace

extern "C" {

emg_status emg_bullet_model_torque(const emg_bullet_gyros *set, int index, unsigned terms, double torque_body[3],
                                   emg_error *err)
{
    const Gyro *g = nullptr;
    emg_status st = readable(set, index, "emg_bullet_model_torque", &g, err);
    if (st != EMG_OK) return st;
    if (!torque_body)
        return emg_fail(err, EMG_ERR_INVALID, "torque_body", "emg_bullet_model_torque: torque_body is NULL");
    // NOLINTNEXTLINE(clang-analyzer-core.NullDereference): readable() fails whenever it leaves g NULL
    const emg_state s = body_state(g->body, set->t);
    if (g->fixed || !(terms & EMG_TERM_NEWTONIAN)) {
        emg_torque_terms(&g->model, &s, terms, torque_body);
    } else {
        // Free body: the Newtonian couple is about the centre of mass with the
        // inertia about it, N c x (I_cm c), c the direction in body axes.
        emg_torque_terms(&g->model, &s, terms & ~static_cast<unsigned>(EMG_TERM_NEWTONIAN), torque_body);
        double c[3], ic[3], tn[3];
        emg_quat_rotate_inv(s.q, g->model.newtonian_dir_world, c);
        for (int i = 0; i < 3; ++i) ic[i] = g->inertia_cm[i] * c[i];
        emg_vec3_cross(c, ic, tn);
        for (int i = 0; i < 3; ++i) torque_body[i] += g->model.N * tn[i];
    }
    emg_error_clear(err);
    return EMG_OK;
}

emg_status emg_bullet_read(const emg_bullet_gyros *set, int index, emg_bullet_reading *out, emg_error *err)
{
    const Gyro *g = nullptr;
    emg_status st = readable(set, index, "emg_bullet_read", &g, err);
    if (st != EMG_OK) return st;
    if (!out) return emg_fail(err, EMG_ERR_INVALID, "out", "emg_bullet_read: out is NULL");
    // NOLINTNEXTLINE(clang-analyzer-core.NullDereference): readable() fails whenever it leaves g NULL
    out->state = body_state(g->body, set->t);
    emg_euler_from_quat(out->state.q, out->euler);
    emg_invariants_eval(&g->model, &out->state, &out->invariants);
    const btTransform &tr = g->body->getCenterOfMassTransform();
    const btVector3 o_now = tr.getOrigin() - tr.getBasis() * btVector3(0, 0, g->model.com_body[2]);
    from_bt(o_now, out->point_o_world);
    out->joint_drift = g->fixed ? (o_now - g->fixed_point_world).length() : 0.0;
    emg_error_clear(err);
    return EMG_OK;
}

btRigidBody *emg_bullet_body(const emg_bullet_gyros *set, int index)
{
    const Gyro *g = gyro_at(set, index);
    return g ? g->body : nullptr;
}

emg_status emg_bullet_monitor_start(emg_bullet_gyros *set, int index, double horizon, const emg_avg_options *opts,
                                    emg_error *err)
{
    const char *fn = "emg_bullet_monitor_start";
    const Gyro *cg = gyro_at(set, index);
    if (!cg) return not_attached(set, index, fn, err);
    Gyro &g = set->gyros[static_cast<size_t>(gyro_slot(set, index))];
    g.has_avg = false;
    if (!g.fixed)
        return emg_fail(err, EMG_ERR_UNSUPPORTED, "fixed",
                        "%s: gyro %d is a free body; the averaged predictor is about a fixed point", fn, index);
    emg_status st = readable(set, index, fn, &cg, err);
    if (st != EMG_OK) return st;
    const emg_state s = body_state(g.body, set->t);
    st = emg_avg_init_with(&g.avg, &g.model, &s, horizon, opts, err);
    if (st != EMG_OK) return st;
    g.has_avg = true;
    emg_error_clear(err);
    return EMG_OK;
}

emg_status emg_bullet_monitor_deviation(const emg_bullet_gyros *set, int index, emg_avg_deviation *out, emg_error *err)
{
    const char *fn = "emg_bullet_monitor_deviation";
    const Gyro *g = gyro_at(set, index);
    if (!g) return not_attached(set, index, fn, err);
    if (!g->has_avg)
        return emg_fail(err, EMG_ERR_INVALID, "monitor",
                        "%s: gyro %d has no averaged monitor (call emg_bullet_monitor_start)", fn, index);
    if (!out) return emg_fail(err, EMG_ERR_INVALID, "out", "%s: out is NULL", fn);
    emg_status st = readable(set, index, fn, &g, err);
    if (st != EMG_OK) return st;
    const emg_state s = body_state(g->body, set->t);
    st = emg_avg_deviation_eval(&g->avg, &s, out, err);
    if (st == EMG_OK) emg_error_clear(err);
    return st;
}

const emg_avg *emg_bullet_monitor_predictor(const emg_bullet_gyros *set, int index)
{
    const Gyro *g = gyro_at(set, index);
    return g && g->has_avg ? &g->avg : nullptr;
}

emg_status emg_bullet_monitor_stop(emg_bullet_gyros *set, int index, emg_error *err)
{
    if (!gyro_at(set, index)) return not_attached(set, index, "emg_bullet_monitor_stop", err);
    set->gyros[static_cast<size_t>(gyro_slot(set, index))].has_avg = false;
    emg_error_clear(err);
    return EMG_OK;
}

}  // extern "C"
