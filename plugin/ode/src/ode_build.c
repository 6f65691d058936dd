/* The ODE adapter's builder (emg_ode_build_gyro, emg_ode_model_def_from_body)
 * and the averaged monitor. */
#include <stdio.h>
#include <string.h>
#include "ode_internal.h"

emg_status emg_ode_build_gyro(dWorldID world, const emg_ode_build_def *def, dBodyID *body_out, dJointID *joint_out,
                              emg_error *err)
{
    if (body_out) *body_out = NULL;
    if (joint_out) *joint_out = NULL;
    if (!world) return emg_fail(err, EMG_ERR_INVALID, "world", "emg_ode_build_gyro: the world is NULL");
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "emg_ode_build_gyro: the build definition is NULL");
    if (def->cookie != ODE_DEF_COOKIE)
        return emg_fail(err, EMG_ERR_INVALID, "def",
                        "emg_ode_build_gyro: the definition was not made by "
                        "emg_ode_build_def_default() (start from it, then change the fields you need)");
    if (!def->model) return emg_fail(err, EMG_ERR_INVALID, "model", "emg_ode_build_gyro: the model is NULL");
    if (!body_out) return emg_fail(err, EMG_ERR_INVALID, "body_out", "emg_ode_build_gyro: body_out is NULL");
    if (def->fixed && !joint_out)
        return emg_fail(err, EMG_ERR_INVALID, "joint_out", "emg_ode_build_gyro: joint_out is NULL for a fixed gyro");
    emg_status st = emg_ode_check_build(err);
    if (st != EMG_OK) return st;
    st = ode_priv_validate_model(def->model, "emg_ode_build_gyro", err);
    if (st != EMG_OK) return st;
    double q[4];
    memcpy(q, def->state0.q, sizeof q);
    if (!(isfinite(q[0]) && vec3_finite(q + 1)) || emg_quat_normalize(q) < 1e-12)
        return emg_fail(err, EMG_ERR_INVALID, "state0.q",
                        "emg_ode_build_gyro: state0.q = (%g, %g, %g, %g) is not a finite non-zero quaternion", q[0],
                        q[1], q[2], q[3]);
    if (!vec3_finite(def->state0.w_body))
        return emg_fail(err, EMG_ERR_INVALID, "state0.w_body", "emg_ode_build_gyro: state0.w_body is not finite");
    if (!vec3_finite(def->fixed_point_world))
        return emg_fail(err, EMG_ERR_INVALID, "fixed_point_world",
                        "emg_ode_build_gyro: fixed_point_world is not finite");
    if (def->fixed != 0 && def->fixed != 1)
        return emg_fail(err, EMG_ERR_INVALID, "fixed", "emg_ode_build_gyro: fixed = %d must be 0 or 1", def->fixed);
    if (def->fixed && !(def->joint_erp >= 0.0 && def->joint_erp <= 1.0))
        return emg_fail(err, EMG_ERR_INVALID, "joint_erp", "emg_ode_build_gyro: joint_erp = %.17g must be in [0, 1]",
                        def->joint_erp);
    if (def->fixed && !(def->joint_cfm >= 0.0 && isfinite(def->joint_cfm)))
        return emg_fail(err, EMG_ERR_INVALID, "joint_cfm",
                        "emg_ode_build_gyro: joint_cfm = %.17g must be finite and >= 0", def->joint_cfm);
    const emg_model_def *md = &def->model->def;
    double zg = md->com_offset;
    double a_cm = md->A - md->mass * zg * zg;
    dBodyID body = dBodyCreate(world);
    dMass m;
    dMassSetZero(&m);
    dMassSetParameters(&m, md->mass, 0, 0, 0, a_cm, a_cm, md->C, 0, 0, 0);
    dBodySetMass(body, &m);
    double com_body[3] = {0.0, 0.0, zg}, com_rel[3], w_world[3], v_world[3];
    emg_quat_rotate(q, com_body, com_rel);
    emg_quat_rotate(q, def->state0.w_body, w_world);
    emg_vec3_cross(w_world, com_rel, v_world);
    const double *o = def->fixed_point_world;
    dBodySetPosition(body, o[0] + com_rel[0], o[1] + com_rel[1], o[2] + com_rel[2]);
    dQuaternion dq = {q[0], q[1], q[2], q[3]};
    dBodySetQuaternion(body, dq);
    dBodySetAngularVel(body, w_world[0], w_world[1], w_world[2]);
    dBodySetLinearVel(body, v_world[0], v_world[1], v_world[2]);
    dBodySetGyroscopicMode(body, 1);
    if (def->fixed) {
        dJointID joint = dJointCreateBall(world, 0);
        dJointAttach(joint, body, 0);
        dJointSetBallAnchor(joint, o[0], o[1], o[2]);
        dJointSetBallParam(joint, dParamERP, def->joint_erp);
        dJointSetBallParam(joint, dParamCFM, def->joint_cfm);
        *joint_out = joint;
    }
    *body_out = body;
    return EMG_OK;
}

emg_status emg_ode_model_def_from_body(dBodyID body, double com_offset, emg_model_def *def, emg_error *err)
{
    if (!body) return emg_fail(err, EMG_ERR_INVALID, "body", "emg_ode_model_def_from_body: the body is NULL");
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "emg_ode_model_def_from_body: def is NULL");
    if (!isfinite(com_offset))
        return emg_fail(err, EMG_ERR_INVALID, "com_offset", "emg_ode_model_def_from_body: com_offset is not finite");
    emg_status st = emg_ode_check_build(err);
    if (st != EMG_OK) return st;
    dMass m;
    dBodyGetMass(body, &m);
    double cnorm = sqrt((double)(m.c[0] * m.c[0] + m.c[1] * m.c[1] + m.c[2] * m.c[2]));
    if (cnorm > 0.0)
        return emg_fail(err, EMG_ERR_INVALID, "body.com",
                        "emg_ode_model_def_from_body: the body's centre of mass is "
                        "%.17g m from its origin; it must be at the origin",
                        cnorm);
    double ixx = (double)m.I[0], iyy = (double)m.I[5], izz = (double)m.I[10];
    double scale = fmax(fabs(ixx), fabs(izz));
    double off = fmax(fmax(fabs((double)m.I[1]), fabs((double)m.I[2])), fabs((double)m.I[6]));
    if (!(scale > 0.0) || fabs(ixx - iyy) > EMG_MASS_REL_TOL * scale || off > EMG_MASS_REL_TOL * scale)
        return emg_fail(err, EMG_ERR_INVALID, "body.inertia",
                        "emg_ode_model_def_from_body: the body's inertia (Ixx %.17g, Iyy %.17g, Izz %.17g, largest "
                        "product %.17g kg m^2) is not diag(I, I, C) in body axes (symmetry axis = body z)",
                        ixx, iyy, izz, off);
    def->mass = (double)m.mass;
    def->A = 0.5 * (ixx + iyy) + def->mass * com_offset * com_offset;
    def->C = izz;
    def->com_offset = com_offset;
    return EMG_OK;
}

emg_status emg_ode_monitor_start(emg_ode_gyros *set, int index, double t0, double horizon, const emg_avg_options *opts,
                                 emg_error *err)
{
    ode_gyro *g = ode_priv_gyro_at(set, index);
    if (!g) return ode_priv_bad_index(set, index, "emg_ode_monitor_start", err);
    if (!g->fixed)
        return emg_fail(err, EMG_ERR_UNSUPPORTED, "fixed",
                        "emg_ode_monitor_start: gyro %d is a free body; the averaged predictor is about a fixed point",
                        index);
    if (!isfinite(t0))
        return emg_fail(err, EMG_ERR_INVALID, "t0", "emg_ode_monitor_start: t0 = %g s is not finite", t0);
    emg_state st;
    char field[32];
    snprintf(field, sizeof field, "gyros[%d]", index);
    if (!ode_priv_body_state(g, t0, &st))
        return emg_fail(err, EMG_ERR_NONFINITE, field, "emg_ode_monitor_start: gyro %d's body is not finite", index);
    emg_avg avg;
    emg_status s = emg_avg_init_with(&avg, &g->model, &st, horizon, opts, err);
    if (s != EMG_OK) {
        g->monitored = 0;
        return s;
    }
    g->avg = avg;
    g->monitored = 1;
    return EMG_OK;
}

emg_status emg_ode_monitor_deviation(const emg_ode_gyros *set, int index, double t, emg_avg_deviation *out,
                                     emg_error *err)
{
    const ode_gyro *g = ode_priv_gyro_at(set, index);
    if (!g) return ode_priv_bad_index(set, index, "emg_ode_monitor_deviation", err);
    if (!g->monitored)
        return emg_fail(err, EMG_ERR_INVALID, "monitor",
                        "emg_ode_monitor_deviation: gyro %d has no running monitor (call emg_ode_monitor_start)",
                        index);
    emg_state st;
    char field[32];
    snprintf(field, sizeof field, "gyros[%d]", index);
    if (!ode_priv_body_state(g, t, &st))
        return emg_fail(err, EMG_ERR_NONFINITE, field, "emg_ode_monitor_deviation: gyro %d's body is not finite",
                        index);
    return emg_avg_deviation_eval(&g->avg, &st, out, err);
}

const emg_avg *emg_ode_monitor_predictor(const emg_ode_gyros *set, int index)
{
    const ode_gyro *g = ode_priv_gyro_at(set, index);
    return g && g->monitored ? &g->avg : NULL;
}

emg_status emg_ode_monitor_stop(emg_ode_gyros *set, int index, emg_error *err)
{
    ode_gyro *g = ode_priv_gyro_at(set, index);
    if (!g) return ode_priv_bad_index(set, index, "emg_ode_monitor_stop", err);
    g->monitored = 0;
    return EMG_OK;
}
