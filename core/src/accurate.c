/* The engine-neutral part of the accurate mode (emgyro/accurate.h). */
#include <math.h>
#include <string.h>
#include "emgyro/emgyro.h"
#include "emgyro/accurate.h"

/* Largest max_substeps accepted: one engine step never costs more than a
 * million RK4 steps. */
#define ACCURATE_SUBSTEPS_LIMIT 1000000

emg_accurate_settings emg_accurate_settings_default(void)
{
    emg_accurate_settings s;
    s.max_angle_per_substep = EMG_ACCURATE_DEFAULT_MAX_ANGLE;
    s.min_substeps = 1;
    s.max_substeps = EMG_ACCURATE_DEFAULT_MAX_SUBSTEPS;
    return s;
}

emg_status emg_accurate_settings_validate(const emg_accurate_settings *s, emg_error *err)
{
    emg_error_clear(err);
    if (!s) return emg_fail(err, EMG_ERR_INVALID, "settings", "the accurate-mode settings are NULL");
    if (!(s->max_angle_per_substep > 0.0) || !isfinite(s->max_angle_per_substep))
        return emg_fail(err, EMG_ERR_INVALID, "max_angle_per_substep",
                        "max_angle_per_substep = %g rad must be finite and > 0 (default %g)", s->max_angle_per_substep,
                        EMG_ACCURATE_DEFAULT_MAX_ANGLE);
    if (s->min_substeps < 1)
        return emg_fail(err, EMG_ERR_INVALID, "min_substeps", "min_substeps = %d must be >= 1", s->min_substeps);
    if (s->max_substeps < s->min_substeps || s->max_substeps > ACCURATE_SUBSTEPS_LIMIT)
        return emg_fail(err, EMG_ERR_INVALID, "max_substeps",
                        "max_substeps = %d must be in [min_substeps, %d] = [%d, %d]", s->max_substeps,
                        ACCURATE_SUBSTEPS_LIMIT, s->min_substeps, ACCURATE_SUBSTEPS_LIMIT);
    return EMG_OK;
}

double emg_accurate_rate(const emg_model *model, const double w_body[3])
{
    const double A = model->def.A, C = model->def.C;
    double spin = (C > A ? C / A : 1.0) * emg_vec3_norm(w_body);
    double potential = sqrt((fabs(model->k) + fabs(model->N * (C - A))) / A);
    double lorentz = fabs(model->lorentz_coeff) / A;
    double damping = model->def.I1 / A + model->def.I3 / C;
    return spin + potential + lorentz + damping;
}

int emg_accurate_substeps(const emg_accurate_settings *s, const emg_model *model, const double w_body[3], double h)
{
    double want = ceil(h * emg_accurate_rate(model, w_body) / s->max_angle_per_substep);
    if (!(want <= (double)s->max_substeps)) return s->max_substeps; /* also NaN */
    if (want < (double)s->min_substeps) return s->min_substeps;
    return (int)want;
}

emg_status emg_accurate_advance(const emg_model *model, const emg_accurate_settings *settings, emg_state *state,
                                double h, int *substeps_out, emg_error *err)
{
    emg_error_clear(err);
    if (!(h > 0.0) || !isfinite(h))
        return emg_fail(err, EMG_ERR_INVALID, "h", "accurate step h = %g s must be finite and > 0", h);
    int n = emg_accurate_substeps(settings, model, state->w_body, h);
    if (substeps_out) *substeps_out = n;
    emg_state s = *state;
    emg_status st = emg_rk4_integrate(model, &s, h / (double)n, n, err);
    if (st != EMG_OK) return st;
    s.t = state->t + h;
    *state = s;
    return EMG_OK;
}

emg_status emg_accurate_advance_free(const emg_model *model, const emg_accurate_settings *settings,
                                     emg_free_state *state, double h, int *substeps_out, emg_error *err)
{
    emg_error_clear(err);
    if (!(h > 0.0) || !isfinite(h))
        return emg_fail(err, EMG_ERR_INVALID, "h", "accurate step h = %g s must be finite and > 0", h);
    double inertia_cm[3];
    emg_free_inertia_cm(model, inertia_cm);
    double scale = fmax(1.0, model->def.A / inertia_cm[0]);
    /* the substep rule with every rate scaled: h scale stands for h */
    int n = emg_accurate_substeps(settings, model, state->w_body, h * scale);
    if (substeps_out) *substeps_out = n;
    emg_free_state s = *state;
    emg_status st = emg_free_rk4_integrate(model, &s, h / (double)n, n, err);
    if (st != EMG_OK) return st;
    s.t = state->t + h;
    *state = s;
    return EMG_OK;
}

static int load_is_zero(const emg_accurate_load *load)
{
    if (!load) return 1;
    for (int i = 0; i < 3; ++i)
        if (load->force_world[i] != 0.0 || load->torque_world[i] != 0.0) return 0;
    return 1;
}

/* The state as one vector: free (x, v, q, w_body) = 13, fixed (q, w_body) = 7. */
typedef struct loaded_ctx {
    const emg_model *model;
    const emg_accurate_load *load;
    int free_body;
    double inertia[3]; /* about O (fixed) or the centre of mass (free) */
    double t;
} loaded_ctx;

static void unpack_free(const double y[13], double t, emg_free_state *s)
{
    s->t = t;
    for (int i = 0; i < 3; ++i) {
        s->x_cm_world[i] = y[i];
        s->v_cm_world[i] = y[3 + i];
        s->w_body[i] = y[10 + i];
    }
    for (int i = 0; i < 4; ++i) s->q[i] = y[6 + i];
}

static void loaded_rhs(const loaded_ctx *c, const double *y, double t, double *dy)
{
    double tb[3];
    if (c->free_body) {
        emg_free_state s;
        emg_free_rate r;
        unpack_free(y, t, &s);
        emg_free_rhs(c->model, &s, &r);
        emg_quat_rotate_inv(s.q, c->load->torque_world, tb);
        for (int i = 0; i < 3; ++i) {
            dy[i] = r.dx_world[i];
            dy[3 + i] = r.dv_world[i] + c->load->force_world[i] / c->model->def.mass;
            dy[10 + i] = r.dw_body[i] + tb[i] / c->inertia[i];
        }
        for (int i = 0; i < 4; ++i) dy[6 + i] = r.dq[i];
    } else {
        emg_state s;
        s.t = t;
        for (int i = 0; i < 4; ++i) s.q[i] = y[i];
        for (int i = 0; i < 3; ++i) s.w_body[i] = y[4 + i];
        emg_motion_rhs_quat(c->model, &s, dy, dy + 4);
        emg_quat_rotate_inv(s.q, c->load->torque_world, tb);
        for (int i = 0; i < 3; ++i) dy[4 + i] += tb[i] / c->inertia[i];
    }
}

/* n classical RK4 steps of h / n on y[dim] from time t0, the quaternion at
 * y + q_at renormalized after each step. Returns 0 if the result is not finite. */
static int loaded_rk4(const loaded_ctx *c, double *y, int dim, int q_at, double t0, double h, int n)
{
    double k1[13], k2[13], k3[13], k4[13], s[13];
    double hs = h / (double)n;
    for (int step = 0; step < n; ++step) {
        double t = t0 + (double)step * hs;
        loaded_rhs(c, y, t, k1);
        for (int i = 0; i < dim; ++i) s[i] = y[i] + 0.5 * hs * k1[i];
        loaded_rhs(c, s, t + 0.5 * hs, k2);
        for (int i = 0; i < dim; ++i) s[i] = y[i] + 0.5 * hs * k2[i];
        loaded_rhs(c, s, t + 0.5 * hs, k3);
        for (int i = 0; i < dim; ++i) s[i] = y[i] + hs * k3[i];
        loaded_rhs(c, s, t + hs, k4);
        for (int i = 0; i < dim; ++i) y[i] += hs / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        emg_quat_normalize(y + q_at);
    }
    for (int i = 0; i < dim; ++i)
        if (!isfinite(y[i])) return 0;
    return 1;
}

emg_status emg_accurate_advance_loaded(const emg_model *model, const emg_accurate_settings *settings, emg_state *state,
                                       double h, const emg_accurate_load *load, int *substeps_out, emg_error *err)
{
    if (load_is_zero(load)) return emg_accurate_advance(model, settings, state, h, substeps_out, err);
    emg_error_clear(err);
    if (!(h > 0.0) || !isfinite(h))
        return emg_fail(err, EMG_ERR_INVALID, "h", "accurate step h = %g s must be finite and > 0", h);
    int n = emg_accurate_substeps(settings, model, state->w_body, h);
    if (substeps_out) *substeps_out = n;
    loaded_ctx c = {model, load, 0, {model->def.A, model->def.A, model->def.C}, state->t};
    double y[7];
    for (int i = 0; i < 4; ++i) y[i] = state->q[i];
    for (int i = 0; i < 3; ++i) y[4 + i] = state->w_body[i];
    if (!loaded_rk4(&c, y, 7, 0, state->t, h, n))
        return emg_fail(err, EMG_ERR_NONFINITE, "state",
                        "accurate step from t = %.17g s with h = %g s under the held contact load gave a non-finite "
                        "state",
                        state->t, h);
    for (int i = 0; i < 4; ++i) state->q[i] = y[i];
    for (int i = 0; i < 3; ++i) state->w_body[i] = y[4 + i];
    state->t += h;
    return EMG_OK;
}

emg_status emg_accurate_advance_free_loaded(const emg_model *model, const emg_accurate_settings *settings,
                                            emg_free_state *state, double h, const emg_accurate_load *load,
                                            int *substeps_out, emg_error *err)
{
    if (load_is_zero(load)) return emg_accurate_advance_free(model, settings, state, h, substeps_out, err);
    emg_error_clear(err);
    if (!(h > 0.0) || !isfinite(h))
        return emg_fail(err, EMG_ERR_INVALID, "h", "accurate step h = %g s must be finite and > 0", h);
    loaded_ctx c = {model, load, 1, {0.0, 0.0, 0.0}, state->t};
    emg_free_inertia_cm(model, c.inertia);
    double scale = fmax(1.0, model->def.A / c.inertia[0]);
    int n = emg_accurate_substeps(settings, model, state->w_body, h * scale);
    if (substeps_out) *substeps_out = n;
    double y[13];
    for (int i = 0; i < 3; ++i) {
        y[i] = state->x_cm_world[i];
        y[3 + i] = state->v_cm_world[i];
        y[10 + i] = state->w_body[i];
    }
    for (int i = 0; i < 4; ++i) y[6 + i] = state->q[i];
    if (!loaded_rk4(&c, y, 13, 6, state->t, h, n))
        return emg_fail(err, EMG_ERR_NONFINITE, "state",
                        "accurate free step from t = %.17g s with h = %g s under the held contact load gave a "
                        "non-finite state",
                        state->t, h);
    unpack_free(y, state->t + h, state);
    return EMG_OK;
}

void emg_accurate_correct_quat(const double q_engine[4], const double q_free[4], const double q_core[4],
                               double q_out[4])
{
    /* q_core (q_free^-1 q_engine): the body-frame difference between the
     * engine's step and the free step, on top of the core's orientation;
     * the same rotation as (q_core q_free^-1) q_engine. */
    const double free_conj[4] = {q_free[0], -q_free[1], -q_free[2], -q_free[3]};
    double d[4];
    emg_quat_mul(free_conj, q_engine, d);
    emg_quat_mul(q_core, d, q_out);
    emg_quat_normalize(q_out);
}

void emg_accurate_correct_vec3(const double engine[3], const double free_step[3], const double core[3], double out[3])
{
    /* core + (engine - free): exactly core when the engine did what the free step did */
    for (int i = 0; i < 3; ++i) out[i] = core[i] + (engine[i] - free_step[i]);
}

static void rotation_to_world(const emg_accurate_rotation *rotation, const emg_accurate_pose *pose,
                              const double v_body[3], double v_world[3])
{
    if (rotation) rotation->to_world(pose, v_body, v_world);
    else emg_quat_rotate(pose->q, v_body, v_world);
}

static void rotation_to_body(const emg_accurate_rotation *rotation, const emg_accurate_pose *pose,
                             const double v_world[3], double v_body[3])
{
    if (rotation) rotation->to_body(pose, v_world, v_body);
    else emg_quat_rotate_inv(pose->q, v_world, v_body);
}

static void rotation_set(const emg_accurate_rotation *rotation, emg_accurate_pose *pose, const double q[4])
{
    if (rotation) rotation->set(pose, q);
    else memcpy(pose->q, q, sizeof pose->q);
}

int emg_accurate_contact_load(const emg_model *model, int fixed, const emg_accurate_rotation *rotation,
                              const emg_accurate_pose *before, const emg_accurate_pose *engine,
                              const emg_accurate_pose *free_step, double h, emg_accurate_load *load)
{
    double inertia[3] = {model->def.A, model->def.A, model->def.C};
    if (!fixed) emg_free_inertia_cm(model, inertia);
    /* a difference at round-off (the world and the copy are stepped by the
     * same code, but not always bit for bit) is no contact */
    double w_norm = emg_vec3_norm(free_step->w), v_norm = emg_vec3_norm(free_step->v_cm), dw_max = 0.0, dv_max = 0.0;
    for (int k = 0; k < 3; ++k) {
        dw_max = fmax(dw_max, fabs(engine->w[k] - free_step->w[k]));
        dv_max = fmax(dv_max, fabs(engine->v_cm[k] - free_step->v_cm[k]));
    }
    if (dw_max <= EMG_LOAD_ROUNDOFF * w_norm && dv_max <= EMG_LOAD_ROUNDOFF * v_norm) {
        memset(load, 0, sizeof *load);
        return 0;
    }
    double dw[3], dw_body[3], torque_body[3];
    for (int k = 0; k < 3; ++k) {
        load->force_world[k] = fixed ? 0.0 : model->def.mass * (engine->v_cm[k] - free_step->v_cm[k]) / h;
        dw[k] = (engine->w[k] - free_step->w[k]) / h;
    }
    rotation_to_body(rotation, before, dw, dw_body);
    for (int k = 0; k < 3; ++k) torque_body[k] = inertia[k] * dw_body[k];
    rotation_to_world(rotation, before, torque_body, load->torque_world);
    return !load_is_zero(load);
}

emg_status emg_accurate_step(const emg_model *model, const emg_accurate_settings *settings,
                             const emg_accurate_rotation *rotation, const double *fixed_point_world,
                             const emg_accurate_pose *before, double t, double h, const emg_accurate_load *load,
                             emg_accurate_pose *core, int *substeps_out, emg_error *err)
{
    double w_body[3], q_out[4], w_out[3];
    rotation_to_body(rotation, before, before->w, w_body);
    emg_accurate_pose out = *before;
    if (!fixed_point_world) {
        emg_free_state fs;
        fs.t = t;
        memcpy(fs.x_cm_world, before->x_cm, sizeof fs.x_cm_world);
        memcpy(fs.v_cm_world, before->v_cm, sizeof fs.v_cm_world);
        memcpy(fs.q, before->q, sizeof fs.q);
        memcpy(fs.w_body, w_body, sizeof fs.w_body);
        emg_status st = emg_accurate_advance_free_loaded(model, settings, &fs, h, load, substeps_out, err);
        if (st != EMG_OK) return st;
        memcpy(out.x_cm, fs.x_cm_world, sizeof out.x_cm);
        memcpy(out.v_cm, fs.v_cm_world, sizeof out.v_cm);
        memcpy(q_out, fs.q, sizeof q_out);
        memcpy(w_out, fs.w_body, sizeof w_out);
    } else {
        emg_state s;
        s.t = t;
        memcpy(s.q, before->q, sizeof s.q);
        memcpy(s.w_body, w_body, sizeof s.w_body);
        emg_status st = emg_accurate_advance_loaded(model, settings, &s, h, load, substeps_out, err);
        if (st != EMG_OK) return st;
        memcpy(q_out, s.q, sizeof q_out);
        memcpy(w_out, s.w_body, sizeof w_out);
    }
    rotation_set(rotation, &out, q_out);
    rotation_to_world(rotation, &out, w_out, out.w);
    if (fixed_point_world) {
        /* the arm through O: the centre of mass at O + R (0, 0, z_G), turning with w */
        const double com_body[3] = {0.0, 0.0, model->def.com_offset};
        double arm[3];
        rotation_to_world(rotation, &out, com_body, arm);
        for (int k = 0; k < 3; ++k) out.x_cm[k] = fixed_point_world[k] + arm[k];
        emg_vec3_cross(out.w, arm, out.v_cm);
    }
    *core = out;
    return EMG_OK;
}

static int all_finite(const double *v, int count)
{
    for (int i = 0; i < count; ++i)
        if (!isfinite(v[i])) return 0;
    return 1;
}

int emg_accurate_correct(const emg_accurate_rotation *rotation, const emg_accurate_pose *engine,
                         const emg_accurate_pose *free_step, const emg_accurate_pose *core, emg_accurate_pose *out)
{
    if (!engine || !free_step) {
        *out = *core; /* engine(x_n) = free(x_n): the correction is the core's step */
    } else {
        double q[4];
        *out = *core;
        emg_accurate_correct_quat(engine->q, free_step->q, core->q, q);
        rotation_set(rotation, out, q);
        emg_accurate_correct_vec3(engine->w, free_step->w, core->w, out->w);
        emg_accurate_correct_vec3(engine->x_cm, free_step->x_cm, core->x_cm, out->x_cm);
        emg_accurate_correct_vec3(engine->v_cm, free_step->v_cm, core->v_cm, out->v_cm);
    }
    return all_finite(out->q, 4) && all_finite(out->w, 3) && all_finite(out->x_cm, 3) && all_finite(out->v_cm, 3) &&
        (!rotation || all_finite(&out->R[0][0], 9));
}
