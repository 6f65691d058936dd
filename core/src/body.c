/* emgyro/body.h: the EM effects on any rigid body, and the symmetric top
 * among them (docs/physics.md section 10). */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "emgyro/emgyro.h"

/* emg_body_def.guard's value: any constant that a zeroed or uninitialised def is unlikely to hold. */
#define BODY_DEF_GUARD 0x42d7e1a5

/* out = M v, M row-major 3 x 3 */
static void mat_vec(const double M[9], const double v[3], double out[3])
{
    for (int i = 0; i < 3; ++i) out[i] = M[3 * i] * v[0] + M[3 * i + 1] * v[1] + M[3 * i + 2] * v[2];
}

/* out = M^T v */
static void mat_t_vec(const double M[9], const double v[3], double out[3])
{
    for (int i = 0; i < 3; ++i) out[i] = M[i] * v[0] + M[3 + i] * v[1] + M[6 + i] * v[2];
}

/* out = E diag(d) E^T, a symmetric tensor from its principal values d and axes (the columns of E) */
static void tensor_from_principal(const double E[9], const double d[3], double out[9])
{
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double s = 0.0;
            for (int k = 0; k < 3; ++k) s += E[3 * i + k] * d[k] * E[3 * j + k];
            out[3 * i + j] = s;
        }
}

/* out = A^T B C (row-major 3 x 3); out may alias none of them */
static void mat_t_mul_mul(const double A[9], const double B[9], const double C[9], double out[9])
{
    double bc[9];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) bc[3 * i + j] = B[3 * i] * C[j] + B[3 * i + 1] * C[3 + j] + B[3 * i + 2] * C[6 + j];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) out[3 * i + j] = A[i] * bc[j] + A[3 + i] * bc[3 + j] + A[6 + i] * bc[6 + j];
}

/* A unit vector x perpendicular to the unit vector z (from the world axis least aligned with z, the first of
 * equals), and y = z x x: the columns of a proper rotation (x, y, z), written row-major to R. */
static void frame_around(const double z[3], double R[9])
{
    int k = 0;
    for (int i = 1; i < 3; ++i)
        if (fabs(z[i]) < fabs(z[k])) k = i;
    double x[3] = {0.0, 0.0, 0.0}, y[3];
    x[k] = 1.0;
    const double zx = z[k];
    for (int i = 0; i < 3; ++i) x[i] -= zx * z[i];
    const double n = emg_vec3_norm(x);
    for (int i = 0; i < 3; ++i) x[i] /= n;
    emg_vec3_cross(z, x, y);
    for (int i = 0; i < 3; ++i) {
        R[3 * i] = x[i];
        R[3 * i + 1] = y[i];
        R[3 * i + 2] = z[i];
    }
}

emg_body_def emg_body_def_default(void)
{
    emg_body_def d;
    memset(&d, 0, sizeof d);
    d.mass = 1.0;
    for (int i = 0; i < 3; ++i) {
        d.principal_moments[i] = 1.0;
        d.principal_axes_body[4 * i] = 1.0;
    }
    d.gravity_world[2] = -9.81;
    d.engine_applies_weight = 1;
    d.guard = BODY_DEF_GUARD;
    return d;
}

/* Every number of the def finite: the field named with its index. */
static emg_status check_finite(const emg_body_def *d, emg_error *err)
{
    const struct {
        const char *name;
        const double *v;
        int n;
    } fields[] = {
        {"mass", &d->mass, 1},
        {"principal_moments", d->principal_moments, 3},
        {"principal_axes_body", d->principal_axes_body, 9},
        {"com_body", d->com_body, 3},
        {"charge", &d->charge, 1},
        {"charge_body", d->charge_body, 3},
        {"field_world", d->field_world, 3},
        {"newtonian_lambda", &d->newtonian_lambda, 1},
        {"newtonian_centre_world", d->newtonian_centre_world, 3},
        {"pivot_body", d->pivot_body, 3},
        {"damping", d->damping, 3},
        {"torque_principal", d->torque_principal, 3},
        {"gravity_world", d->gravity_world, 3},
    };
    for (size_t f = 0; f < sizeof fields / sizeof fields[0]; ++f)
        for (int i = 0; i < fields[f].n; ++i) {
            if (isfinite(fields[f].v[i])) continue;
            char name[64];
            if (fields[f].n == 1) (void)snprintf(name, sizeof name, "%s", fields[f].name);
            else (void)snprintf(name, sizeof name, "%s[%d]", fields[f].name, i);
            return emg_fail(err, EMG_ERR_INVALID, name, "%s = %g is not a finite number", name, fields[f].v[i]);
        }
    return EMG_OK;
}

/* Principal moments > 0 and the triangle inequality, beyond EMG_BODY_ROUNDOFF. */
static emg_status check_moments(const double I[3], emg_error *err)
{
    for (int i = 0; i < 3; ++i)
        if (!(I[i] > 0.0))
            return emg_fail(err, EMG_ERR_INVALID, "principal_moments",
                            "principal_moments[%d] = %.15g kg m^2 must be > 0 (a moment of inertia)", i, I[i]);
    for (int i = 0; i < 3; ++i) {
        const double others = I[(i + 1) % 3] + I[(i + 2) % 3];
        if (I[i] > others * (1.0 + EMG_BODY_ROUNDOFF))
            return emg_fail(err, EMG_ERR_INVALID, "principal_moments",
                            "principal_moments[%d] = %.15g kg m^2 exceeds the sum of the other two, %.15g kg m^2 "
                            "(allowed: at most that sum, relative round-off %g; no real body has more)",
                            i, I[i], others, EMG_BODY_ROUNDOFF);
    }
    return EMG_OK;
}

/* The principal axes a rotation: E^T E = 1 within EMG_BODY_ROUNDOFF and det E = +1. */
static emg_status check_axes(const double E[9], emg_error *err)
{
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            const double dot = E[i] * E[j] + E[3 + i] * E[3 + j] + E[6 + i] * E[6 + j];
            const double off = dot - (i == j ? 1.0 : 0.0);
            if (!(fabs(off) <= EMG_BODY_ROUNDOFF))
                return emg_fail(err, EMG_ERR_INVALID, "principal_axes_body",
                                "principal_axes_body is not a rotation: its columns %d and %d have dot product %.15g "
                                "(allowed: %g within %g)",
                                i, j, dot, i == j ? 1.0 : 0.0, EMG_BODY_ROUNDOFF);
        }
    const double det = E[0] * (E[4] * E[8] - E[5] * E[7]) - E[1] * (E[3] * E[8] - E[5] * E[6]) +
        E[2] * (E[3] * E[7] - E[4] * E[6]);
    if (det < 0.0)
        return emg_fail(
            err, EMG_ERR_INVALID, "principal_axes_body",
            "principal_axes_body has determinant %.15g: a reflection, not a rotation (allowed: +1; swap two "
            "columns or negate one)",
            det);
    return EMG_OK;
}

emg_status emg_body_validate(const emg_body_def *def, emg_error *err)
{
    emg_error_clear(err);
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "the body definition is NULL");
    if (def->guard != BODY_DEF_GUARD)
        return emg_fail(err, EMG_ERR_INVALID, "def",
                        "the body definition was not made by emg_body_def_default() (guard = %d); start from it, "
                        "then set the fields",
                        def->guard);
    emg_status st = check_finite(def, err);
    if (st != EMG_OK) return st;
    if (!(def->mass > 0.0)) return emg_fail(err, EMG_ERR_INVALID, "mass", "mass = %.15g kg must be > 0", def->mass);
    st = check_moments(def->principal_moments, err);
    if (st != EMG_OK) return st;
    st = check_axes(def->principal_axes_body, err);
    if (st != EMG_OK) return st;
    for (int i = 0; i < 3; ++i)
        if (def->damping[i] < 0.0)
            return emg_fail(err, EMG_ERR_INVALID, "damping",
                            "damping[%d] = %.15g N m s must be >= 0 (a dissipative coefficient)", i, def->damping[i]);
    if (def->has_pivot != 0 && def->has_pivot != 1)
        return emg_fail(err, EMG_ERR_INVALID, "has_pivot", "has_pivot = %d must be 0 or 1", def->has_pivot);
    if (def->engine_applies_weight != 0 && def->engine_applies_weight != 1)
        return emg_fail(err, EMG_ERR_INVALID, "engine_applies_weight", "engine_applies_weight = %d must be 0 or 1",
                        def->engine_applies_weight);
    return EMG_OK;
}

void emg_body_def_inertia_tensor(const emg_body_def *def, double inertia_body[9])
{
    tensor_from_principal(def->principal_axes_body, def->principal_moments, inertia_body);
}

emg_status emg_body_init(emg_body *body_out, const emg_body_def *def, emg_error *err)
{
    emg_status st = emg_body_validate(def, err);
    if (st != EMG_OK) return st;
    emg_body b;
    memset(&b, 0, sizeof b);
    b.def = *def;
    tensor_from_principal(def->principal_axes_body, def->principal_moments, b.inertia_com_body);
    tensor_from_principal(def->principal_axes_body, def->damping, b.damping_body);
    mat_vec(def->principal_axes_body, def->torque_principal, b.torque_body);
    memcpy(b.inertia_newton_body, b.inertia_com_body, sizeof b.inertia_newton_body);
    memcpy(b.newton_ref_body, def->com_body, sizeof b.newton_ref_body);
    if (def->has_pivot) {
        /* parallel axes: I_P = I_G + m (|d|^2 1 - d d^T), d = G - P */
        double d[3];
        for (int i = 0; i < 3; ++i) d[i] = def->com_body[i] - def->pivot_body[i];
        const double dd = emg_vec3_dot(d, d);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                b.inertia_newton_body[3 * i + j] += def->mass * ((i == j ? dd : 0.0) - d[i] * d[j]);
        memcpy(b.newton_ref_body, def->pivot_body, sizeof b.newton_ref_body);
    }
    *body_out = b;
    return EMG_OK;
}

/* The pose finite and its quaternion unit within 1e-6; q_out the normalized quaternion. */
static emg_status check_pose(const emg_body_pose *pose, double q_out[4], emg_error *err)
{
    const struct {
        const char *name;
        const double *v;
        int n;
    } fields[] = {{"pose.t", &pose->t, 1},
                  {"pose.origin_world", pose->origin_world, 3},
                  {"pose.q", pose->q, 4},
                  {"pose.v_origin_world", pose->v_origin_world, 3},
                  {"pose.w_world", pose->w_world, 3}};
    for (size_t f = 0; f < sizeof fields / sizeof fields[0]; ++f)
        for (int i = 0; i < fields[f].n; ++i)
            if (!isfinite(fields[f].v[i]))
                return emg_fail(err, EMG_ERR_INVALID, fields[f].name, "%s[%d] = %g is not a finite number",
                                fields[f].name, i, fields[f].v[i]);
    memcpy(q_out, pose->q, 4 * sizeof q_out[0]);
    const double n = emg_quat_normalize(q_out);
    if (!(fabs(n - 1.0) <= 1e-6))
        return emg_fail(err, EMG_ERR_INVALID, "pose.q",
                        "pose.q = (%g, %g, %g, %g) has norm %.15g; a rotation's quaternion has norm 1 (within 1e-6)",
                        pose->q[0], pose->q[1], pose->q[2], pose->q[3], n);
    return EMG_OK;
}

/* Lorentz: F = Q (v_Q x B) at the charge, v_Q = v_origin + w x r_Q; adds F and its moment about G. */
static void add_lorentz(const emg_body *b, const emg_body_pose *p, const double R[9], const double r_g[3],
                        double force[3], double couple[3])
{
    double r_q[3], wxr[3], v_q[3], f[3], arm[3], m[3];
    mat_vec(R, b->def.charge_body, r_q);
    emg_vec3_cross(p->w_world, r_q, wxr);
    for (int i = 0; i < 3; ++i) v_q[i] = p->v_origin_world[i] + wxr[i];
    emg_vec3_cross(v_q, b->def.field_world, f);
    for (int i = 0; i < 3; ++i) {
        f[i] *= b->def.charge;
        arm[i] = r_q[i] - r_g[i];
    }
    emg_vec3_cross(arm, f, m);
    for (int i = 0; i < 3; ++i) {
        force[i] += f[i];
        couple[i] += m[i];
    }
}

/* Newtonian: 3 lambda / R^3 (n x I n) from the reference point; EMG_ERR_SINGULAR at R = 0. */
static emg_status add_newtonian(const emg_body *b, const emg_body_pose *p, const double R[9], double couple[3],
                                emg_error *err)
{
    if (b->def.newtonian_lambda == 0.0) return EMG_OK;
    double ref[3], d[3], n_body[3], in[3], c_body[3], c_world[3];
    mat_vec(R, b->newton_ref_body, ref);
    for (int i = 0; i < 3; ++i) d[i] = b->def.newtonian_centre_world[i] - (p->origin_world[i] + ref[i]);
    const double dist = emg_vec3_norm(d);
    if (!(dist > 0.0))
        return emg_fail(err, EMG_ERR_SINGULAR, "newtonian_centre_world",
                        "newtonian_centre_world = (%g, %g, %g) m is at the body's %s: the Newtonian couple "
                        "3 lambda / R^3 (n x I n) needs R > 0",
                        b->def.newtonian_centre_world[0], b->def.newtonian_centre_world[1],
                        b->def.newtonian_centre_world[2], b->def.has_pivot ? "pivot" : "centre of mass");
    for (int i = 0; i < 3; ++i) d[i] /= dist;
    mat_t_vec(R, d, n_body);
    mat_vec(b->inertia_newton_body, n_body, in);
    emg_vec3_cross(n_body, in, c_body);
    const double coeff = 3.0 * b->def.newtonian_lambda / (dist * dist * dist);
    for (int i = 0; i < 3; ++i) c_body[i] *= coeff;
    mat_vec(R, c_body, c_world);
    for (int i = 0; i < 3; ++i) couple[i] += c_world[i];
    return EMG_OK;
}

/* Dissipative: -sum_i c_i (w . e_i) e_i plus the constant couple, via the body frame. */
static void add_dissipative(const emg_body *b, const emg_body_pose *p, const double R[9], double couple[3])
{
    double w_body[3], dw[3], t_body[3], t_world[3];
    mat_t_vec(R, p->w_world, w_body);
    mat_vec(b->damping_body, w_body, dw);
    for (int i = 0; i < 3; ++i) t_body[i] = b->torque_body[i] - dw[i];
    mat_vec(R, t_body, t_world);
    for (int i = 0; i < 3; ++i) couple[i] += t_world[i];
}

emg_status emg_body_loads_terms(const emg_body *body, const emg_body_pose *pose, unsigned terms,
                                emg_body_loads *loads_out, emg_error *err)
{
    emg_error_clear(err);
    double q[4], R[9], r_g[3];
    emg_status st = check_pose(pose, q, err);
    if (st != EMG_OK) return st;
    emg_mat_from_quat(q, R);
    mat_vec(R, body->def.com_body, r_g);
    emg_body_loads l;
    for (int i = 0; i < 3; ++i) {
        l.com_world[i] = pose->origin_world[i] + r_g[i];
        l.force_world[i] = 0.0;
        l.couple_world[i] = 0.0;
    }
    if (terms & EMG_TERM_LORENTZ) add_lorentz(body, pose, R, r_g, l.force_world, l.couple_world);
    if (terms & EMG_TERM_NEWTONIAN) {
        st = add_newtonian(body, pose, R, l.couple_world, err);
        if (st != EMG_OK) return st;
    }
    if (terms & EMG_TERM_DISSIPATIVE) add_dissipative(body, pose, R, l.couple_world);
    if ((terms & EMG_TERM_GRAVITY) && !body->def.engine_applies_weight)
        for (int i = 0; i < 3; ++i) l.force_world[i] += body->def.mass * body->def.gravity_world[i];
    if ((terms & EMG_TERM_PERTURB) && body->def.perturb)
        body->def.perturb(body, pose, l.couple_world, body->def.perturb_ctx);
    for (int i = 0; i < 3; ++i)
        if (!isfinite(l.force_world[i]) || !isfinite(l.couple_world[i]))
            return emg_fail(err, EMG_ERR_NONFINITE, "loads",
                            "the loads are not finite (force (%g, %g, %g) N, couple (%g, %g, %g) N m)",
                            l.force_world[0], l.force_world[1], l.force_world[2], l.couple_world[0], l.couple_world[1],
                            l.couple_world[2]);
    *loads_out = l;
    return EMG_OK;
}

emg_status emg_body_loads_all(const emg_body *body, const emg_body_pose *pose, emg_body_loads *loads_out,
                              emg_error *err)
{
    return emg_body_loads_terms(body, pose, EMG_TERM_ALL, loads_out, err);
}

void emg_body_couple_at(const double force_world[3], const double couple_world[3], const double from_world[3],
                        const double point_world[3], double couple_at_point_world[3])
{
    double arm[3], m[3];
    for (int i = 0; i < 3; ++i) arm[i] = from_world[i] - point_world[i];
    emg_vec3_cross(arm, force_world, m);
    for (int i = 0; i < 3; ++i) couple_at_point_world[i] = couple_world[i] + m[i];
}

/* The symmetric top's frame: body_from_model (columns x, y, z in the body frame, z the symmetry axis) and the
 * transverse and axial moments about G. Returns 1, or 0 with `why` saying what is not symmetric. */
static int top_frame(const emg_body *b, double body_from_model[9], double *transverse, double *axial, emg_error *why)
{
    const double *I = b->def.principal_moments, *E = b->def.principal_axes_body;
    const double i_max = fmax(I[0], fmax(I[1], I[2])), tol = EMG_BODY_SYMMETRY_TOL * i_max;
    const int eq01 = fabs(I[0] - I[1]) <= tol, eq12 = fabs(I[1] - I[2]) <= tol, eq02 = fabs(I[0] - I[2]) <= tol;
    const int pairs = eq01 + eq12 + eq02;
    if (pairs == 0) {
        (void)emg_fail(why, EMG_ERR_REFUSED, "principal_moments",
                       "principal_moments = (%.15g, %.15g, %.15g) kg m^2: no two are equal within %g relative, so "
                       "the body is not a symmetric top (the Euler angles, the averaged predictor and the oracle "
                       "need one)",
                       I[0], I[1], I[2], EMG_BODY_SYMMETRY_TOL);
        return 0;
    }
    const double *g = b->def.com_body;
    if (pairs == 1) {
        const int s = eq01 ? 2 : (eq12 ? 0 : 1), a = (s + 1) % 3, c = (s + 2) % 3;
        for (int i = 0; i < 3; ++i) {
            body_from_model[3 * i] = E[3 * i + a];
            body_from_model[3 * i + 1] = E[3 * i + c];
            body_from_model[3 * i + 2] = E[3 * i + s];
        }
        *transverse = 0.5 * (I[a] + I[c]);
        *axial = I[s];
    } else {
        /* three equal moments: every axis through G is a symmetry axis; take the one through the points */
        double axis[3] = {E[2], E[5], E[8]}, r[3];
        const double *point = b->def.has_pivot ? b->def.pivot_body : b->def.charge_body;
        for (int i = 0; i < 3; ++i) r[i] = point[i] - g[i];
        double n = emg_vec3_norm(r);
        if (!(n > 0.0) && b->def.has_pivot && b->def.charge != 0.0) {
            for (int i = 0; i < 3; ++i) r[i] = b->def.charge_body[i] - g[i];
            n = emg_vec3_norm(r);
        }
        if (n > 0.0 && (b->def.has_pivot || b->def.charge != 0.0))
            for (int i = 0; i < 3; ++i) axis[i] = r[i] / n;
        frame_around(axis, body_from_model);
        *transverse = *axial = (I[0] + I[1] + I[2]) / 3.0;
    }
    const double z[3] = {body_from_model[2], body_from_model[5], body_from_model[8]};
    const double length = sqrt(i_max / b->def.mass);
    const struct {
        const char *name;
        const double *p;
        int used;
    } points[] = {{"charge_body", b->def.charge_body, b->def.charge != 0.0},
                  {"pivot_body", b->def.pivot_body, b->def.has_pivot}};
    for (int k = 0; k < 2; ++k) {
        if (!points[k].used) continue;
        double r[3], perp[3];
        for (int i = 0; i < 3; ++i) r[i] = points[k].p[i] - g[i];
        const double along = emg_vec3_dot(r, z);
        for (int i = 0; i < 3; ++i) perp[i] = r[i] - along * z[i];
        const double off = emg_vec3_norm(perp);
        if (off > EMG_BODY_SYMMETRY_TOL * (emg_vec3_norm(r) + length)) {
            (void)emg_fail(why, EMG_ERR_REFUSED, points[k].name,
                           "%s = (%.15g, %.15g, %.15g) m is %.3g m off the symmetry axis through the centre of mass "
                           "(allowed: on it, within %g relative), so the body is not a symmetric top",
                           points[k].name, points[k].p[0], points[k].p[1], points[k].p[2], off, EMG_BODY_SYMMETRY_TOL);
            return 0;
        }
    }
    return 1;
}

int emg_body_is_symmetric_top(const emg_body *body, emg_error *why)
{
    double frame[9], transverse, axial;
    emg_error_clear(why);
    return top_frame(body, frame, &transverse, &axial, why);
}

/* The model's I1, I3 and tau3 from the damping tensor and the constant couple in the model's body frame; refuses
 * what the model cannot hold (unequal transverse damping, a transverse constant couple). */
static emg_status top_dissipation(const emg_body *b, const double P[9], emg_model_def *m, emg_error *err)
{
    double D[9], t[3];
    mat_t_mul_mul(P, b->damping_body, P, D);
    mat_t_vec(P, b->torque_body, t);
    const double *c = b->def.damping;
    const double tol_c = EMG_BODY_SYMMETRY_TOL * fmax(c[0], fmax(c[1], c[2]));
    if (fabs(D[0] - D[4]) > tol_c || fabs(D[1]) > tol_c || fabs(D[2]) > tol_c || fabs(D[5]) > tol_c)
        return emg_fail(err, EMG_ERR_REFUSED, "damping",
                        "damping = (%.15g, %.15g, %.15g) N m s: the model needs one coefficient about both "
                        "transverse axes and one about the symmetry axis; about the transverse axes it is %.15g "
                        "and %.15g",
                        c[0], c[1], c[2], D[0], D[4]);
    const double tol_t = EMG_BODY_SYMMETRY_TOL * emg_vec3_norm(t);
    if (fabs(t[0]) > tol_t || fabs(t[1]) > tol_t)
        return emg_fail(err, EMG_ERR_REFUSED, "torque_principal",
                        "torque_principal = (%.15g, %.15g, %.15g) N m has a transverse part (%.3g, %.3g) N m; the "
                        "model has a constant couple about the symmetry axis only (tau3)",
                        b->def.torque_principal[0], b->def.torque_principal[1], b->def.torque_principal[2], t[0], t[1]);
    m->I1 = 0.5 * (D[0] + D[4]);
    m->I3 = D[8];
    m->tau3 = t[2];
    return EMG_OK;
}

/* The model's world frame (columns in the engine world, row-major): Z up = -g/|g| (+Z when g = 0). */
static void top_world(const double gravity[3], double world_from_model[9], double *g_norm)
{
    double up[3] = {0.0, 0.0, 1.0};
    *g_norm = emg_vec3_norm(gravity);
    if (*g_norm > 0.0)
        for (int i = 0; i < 3; ++i) up[i] = -gravity[i] / *g_norm;
    frame_around(up, world_from_model);
}

/* The model's Newtonian centre: R and the direction from O (at its world position o_world), model world. */
static emg_status top_newtonian(const emg_body *b, const double W[9], const double o_world[3], emg_model_def *m,
                                emg_error *err)
{
    if (b->def.newtonian_lambda == 0.0) return EMG_OK;
    double d[3];
    for (int i = 0; i < 3; ++i) d[i] = b->def.newtonian_centre_world[i] - o_world[i];
    const double dist = emg_vec3_norm(d);
    if (!(dist > 0.0))
        return emg_fail(err, EMG_ERR_SINGULAR, "newtonian_centre_world",
                        "newtonian_centre_world = (%g, %g, %g) m is at the model's fixed point O: R must be > 0",
                        d[0] + o_world[0], d[1] + o_world[1], d[2] + o_world[2]);
    for (int i = 0; i < 3; ++i) d[i] /= dist;
    m->newtonian = EMG_NEWTONIAN_LAMBDA;
    m->newtonian_lambda = b->def.newtonian_lambda;
    m->newtonian_distance = dist;
    mat_t_vec(W, d, m->newtonian_dir_world);
    return EMG_OK;
}

emg_status emg_body_to_model_def(const emg_body *body, const emg_body_pose *pose, emg_body_top *top_out, emg_error *err)
{
    emg_error_clear(err);
    emg_body_top top;
    double transverse, axial, q[4], R[9], o_rel[3], o_world[3];
    if (!top_frame(body, top.body_from_model, &transverse, &axial, err)) return EMG_ERR_REFUSED;
    if (body->def.perturb)
        return emg_fail(err, EMG_ERR_REFUSED, "perturb",
                        "the body has a user perturbation (an emg_body_couple_fn); the model's is an emg_torque_fn "
                        "of another type: leave the body's NULL and set the model's perturb instead");
    emg_status st = check_pose(pose, q, err);
    if (st != EMG_OK) return st;
    emg_mat_from_quat(q, R);
    emg_model_def *m = &top.model_def;
    *m = emg_model_def_default();
    st = top_dissipation(body, top.body_from_model, m, err);
    if (st != EMG_OK) return st;
    const double *o = body->def.has_pivot ? body->def.pivot_body : body->def.com_body;
    const double z[3] = {top.body_from_model[2], top.body_from_model[5], top.body_from_model[8]};
    double g_rel[3], q_rel[3];
    for (int i = 0; i < 3; ++i) {
        top.origin_body[i] = o[i];
        g_rel[i] = body->def.com_body[i] - o[i];
        q_rel[i] = body->def.charge_body[i] - o[i];
    }
    top_world(body->def.gravity_world, top.world_from_model, &m->gravity);
    m->mass = body->def.mass;
    m->com_offset = emg_vec3_dot(g_rel, z);
    m->A = transverse + body->def.mass * m->com_offset * m->com_offset;
    m->C = axial;
    m->charge = body->def.charge;
    m->charge_offset = emg_vec3_dot(q_rel, z);
    mat_t_vec(top.world_from_model, body->def.field_world, m->field_world);
    mat_vec(R, o, o_rel);
    for (int i = 0; i < 3; ++i) o_world[i] = pose->origin_world[i] + o_rel[i];
    st = top_newtonian(body, top.world_from_model, o_world, m, err);
    if (st != EMG_OK) return st;
    st = emg_model_validate(m, err);
    if (st != EMG_OK) return emg_error_prefix(err, st, "model_def.", "the symmetric top's model: ");
    *top_out = top;
    return EMG_OK;
}

void emg_body_top_state(const emg_body_top *top, const emg_body_pose *pose, emg_state *state_out)
{
    double q[4], R[9], M[9], w_model_world[3];
    memcpy(q, pose->q, sizeof q);
    (void)emg_quat_normalize(q);
    emg_mat_from_quat(q, R);
    mat_t_mul_mul(top->world_from_model, R, top->body_from_model, M);
    state_out->t = pose->t;
    emg_quat_from_mat(M, state_out->q);
    mat_t_vec(top->world_from_model, pose->w_world, w_model_world);
    mat_t_vec(M, w_model_world, state_out->w_body);
}
