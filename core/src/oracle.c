#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "emgyro/emgyro.h"

void emg_invariants_eval(const emg_model *model, const emg_state *state, emg_invariants *out)
{
    const double *w = state->w_body;
    double A = model->def.A, C = model->def.C;
    double gamma[3], c[3];
    emg_state_gamma(state, gamma);
    emg_quat_rotate_inv(state->q, model->newtonian_dir_world, c);
    out->energy = 0.5 * (A * (w[0] * w[0] + w[1] * w[1]) + C * w[2] * w[2]) + model->k * gamma[2] +
        0.5 * model->N * (C - A) * c[2] * c[2];
    out->axial_momentum = C * w[2];
    double l = model->def.charge_offset;
    double m = 0.5 * model->def.charge * model->field_world[2] * l * l;
    out->p_psi = A * (w[0] * gamma[0] + w[1] * gamma[1]) + C * w[2] * gamma[2] + m * (1.0 - gamma[2] * gamma[2]);
}

/* 1 when v is not vertical: its horizontal part above EMG_VERTICAL_TOL |v_z|. */
static int off_vertical(const double v[3]) { return hypot(v[0], v[1]) > EMG_VERTICAL_TOL * fabs(v[2]); }

unsigned emg_model_tilt(const emg_model *model)
{
    unsigned tilt = 0u;
    if (model->def.charge != 0.0 && model->def.charge_offset != 0.0 && off_vertical(model->field_world))
        tilt |= EMG_TILT_FIELD;
    if (model->N != 0.0 && off_vertical(model->newtonian_dir_world)) tilt |= EMG_TILT_NEWTONIAN;
    return tilt;
}

void emg_conservation_eval(const emg_model *model, emg_conservation *out)
{
    const emg_model_def *d = &model->def;
    memset(out, 0, sizeof *out);
    int damped = d->I1 != 0.0 || d->I3 != 0.0 || d->tau3 != 0.0;
    int axial = d->I3 != 0.0 || d->tau3 != 0.0;
    unsigned tilt = emg_model_tilt(model);
    int tilted_field = (tilt & EMG_TILT_FIELD) != 0;
    int tilted_centre = (tilt & EMG_TILT_NEWTONIAN) != 0;
    const char *perturbed = d->perturb ? ", a user perturbation" : "";
    if (damped || d->perturb)
        snprintf(out->energy, sizeof out->energy,
                 "not conserved: damping or an axial torque (I1 = %g, I3 = %g N m s, "
                 "tau3 = %g N m)%s",
                 d->I1, d->I3, d->tau3, perturbed);
    if (axial || d->perturb)
        snprintf(out->axial_momentum, sizeof out->axial_momentum,
                 "not conserved: axial damping or torque (I3 = %g N m s, tau3 = %g N m)%s", d->I3, d->tau3, perturbed);
    if (damped || tilted_field || tilted_centre || d->perturb) {
        char why[160] = "";
        size_t n = 0;
        if (tilted_field)
            n += (size_t)snprintf(why + n, sizeof why - n, "the field is not vertical (B = (%g, %g, %g) T)",
                                  model->field_world[0], model->field_world[1], model->field_world[2]);
        if (tilted_centre && n < sizeof why)
            n += (size_t)snprintf(why + n, sizeof why - n, "%sthe Newtonian centre is off the Z axis", n ? "; " : "");
        if (damped && n < sizeof why) n += (size_t)snprintf(why + n, sizeof why - n, "%sdamping", n ? "; " : "");
        if (d->perturb && n < sizeof why) snprintf(why + n, sizeof why - n, "%sa user perturbation", n ? "; " : "");
        snprintf(out->p_psi, sizeof out->p_psi, "not conserved: %s (the value at t = 0 only)", why);
    }
}

/* ---- exact nutation: roots of the quartic f(u) ---------------------------------------------- */

static double poly_eval(const double *c, int deg, double x)
{
    double v = c[deg];
    for (int i = deg - 1; i >= 0; --i) v = v * x + c[i];
    return v;
}

/* Divide c (degree deg) by (x - r); quotient into out (degree deg-1). */
static void poly_deflate(const double *c, int deg, double r, double *out)
{
    double carry = c[deg];
    for (int i = deg - 1; i >= 0; --i) {
        out[i] = carry;
        carry = c[i] + carry * r;
    }
}

/* Bisection for a sign change of p on [a, b] (p(a) p(b) < 0), to the last bit. */
static double bisect(const double *c, int deg, double a, double b)
{
    double fa = poly_eval(c, deg, a);
    for (int it = 0; it < 200; ++it) {
        double m = 0.5 * (a + b);
        if (m <= a || m >= b) break;
        double fm = poly_eval(c, deg, m);
        if (fm == 0.0) return m;
        if ((fm < 0.0) == (fa < 0.0)) {
            a = m;
            fa = fm;
        } else {
            b = m;
        }
    }
    return 0.5 * (a + b);
}

/* Effective degree: drop leading coefficients negligible against the others. */
static int poly_degree(const double *c, int deg)
{
    double scale = 0.0;
    for (int i = 0; i <= deg; ++i) scale = fmax(scale, fabs(c[i]));
    while (deg > 0 && fabs(c[deg]) <= 1e-15 * scale) --deg;
    return deg;
}

/* All real roots of c (degree <= 4) in [lo, hi], ascending; returns their
 * count. Isolates them between the roots of the derivative (recursively). */
static int real_roots(const double *c, int deg, double lo, double hi, double *roots)
{
    deg = poly_degree(c, deg);
    if (deg <= 0) return 0; /* (never negative: `<=` keeps the analyzer off that path too) */
    if (deg == 1) {
        double r = -c[0] / c[1];
        if (r >= lo && r <= hi) {
            roots[0] = r;
            return 1;
        }
        return 0;
    }
    double d[4], crit[4];
    /* c has deg + 1 <= 5 coefficients set, d gets deg <= 4 (the analyzer loses the bounds in the recursion) */
    /* NOLINTNEXTLINE(clang-analyzer-core.UndefinedBinaryOperatorResult) */
    for (int i = 1; i <= deg; ++i) d[i - 1] = (double)i * c[i];
    int nc = real_roots(d, deg - 1, lo, hi, crit);
    double pts[6];
    int np = 0;
    pts[np++] = lo;
    for (int i = 0; i < nc; ++i)
        if (crit[i] > pts[np - 1] && crit[i] < hi) pts[np++] = crit[i];
    pts[np++] = hi;
    int n = 0;
    for (int i = 0; i + 1 < np; ++i) {
        double a = pts[i], b = pts[i + 1];
        double fa = poly_eval(c, deg, a), fb = poly_eval(c, deg, b);
        if (fa == 0.0) {
            if (n == 0 || roots[n - 1] != a) roots[n++] = a;
        } else if (fb != 0.0 && (fa < 0.0) != (fb < 0.0)) {
            roots[n++] = bisect(c, deg, a, b);
        }
        if (i + 2 == np && fb == 0.0 && (n == 0 || roots[n - 1] != b)) roots[n++] = b;
    }
    return n;
}

/* The nutation's interval [*x1, *x2] around x0 in a variable x of [lo, hi]
 * that grows with f(x) = x'^2 (the quartic f, degree 4): with x0 a
 * turning point (`turning`) its root x0 is divided out first, and a double
 * root there (f / (x - x0) below double_root_tol times its coefficients'
 * size at x0) gives x1 = x2 = x0 (theta constant); otherwise the nearest
 * roots on either side of x0 (lo or hi when there is none). */
/* The motion's interval for a moving start x0, given f's real roots in
 * [lo, hi] (ascending) and the interval [*x1, *x2] between the roots
 * around x0: where f < 0 inside it (at its middle) a root within `tol` of
 * x0 was put on the wrong side of it by rounding (a top released at rest
 * to within 1e-12 rad/s has a root 1e-25 from x0), so take instead the
 * neighbouring interval that holds x0 within `tol` and has f > 0 inside. */
static void moving_interval(const double f[5], double x0, double tol, double lo, double hi, const double *roots, int nr,
                            double *x1, double *x2)
{
    if (*x1 >= *x2 || poly_eval(f, 4, 0.5 * (*x1 + *x2)) > 0.0) return;
    for (int i = 0; i <= nr; ++i) {
        const double a = i == 0 ? lo : roots[i - 1], b = i == nr ? hi : roots[i];
        if (!(a < b) || x0 < a - tol || x0 > b + tol || (a == *x1 && b == *x2)) continue;
        if (poly_eval(f, 4, 0.5 * (a + b)) > 0.0) {
            *x1 = a;
            *x2 = b;
            return;
        }
    }
}

static void bracket(const double f[5], double x0, int turning, double double_root_tol, double lo, double hi, double *x1,
                    double *x2)
{
    double roots[4];
    int nr;
    if (turning) {
        /* turning point: x0 is a root of f; divide it out */
        double g[4];
        poly_deflate(f, 4, x0, g);
        double g0 = poly_eval(g, 3, x0);
        double gscale = fabs(g[0]) + fabs(g[1]) + fabs(g[2]) + fabs(g[3]) + 1e-300;
        if (fabs(g0) <= double_root_tol * gscale) {
            *x1 = *x2 = x0; /* double root: steady precession, theta constant */
        } else if (g0 > 0.0) {
            nr = real_roots(g, 3, x0, hi, roots);
            *x1 = x0;
            *x2 = hi;
            for (int i = 0; i < nr; ++i)
                if (roots[i] > x0) {
                    *x2 = roots[i];
                    break;
                }
        } else {
            nr = real_roots(g, 3, lo, x0, roots);
            *x2 = x0;
            *x1 = lo;
            for (int i = nr - 1; i >= 0; --i)
                if (roots[i] < x0) {
                    *x1 = roots[i];
                    break;
                }
        }
    } else {
        nr = real_roots(f, 4, lo, hi, roots);
        *x1 = lo;
        *x2 = hi;
        for (int i = 0; i < nr; ++i) {
            if (roots[i] < x0) *x1 = roots[i];
            if (roots[i] > x0) {
                *x2 = roots[i];
                break;
            }
        }
        moving_interval(f, x0, double_root_tol, lo, hi, roots, nr, x1, x2);
    }
}

/* The period T = factor * \int_0^{2 pi} ds / sqrt(h) of the nutation between
 * the roots x1 <= x2 of the quartic f (units of A), f = (x - x1)(x - x2) q,
 * h = -q at x = mid + half sin(s), by the trapezoid rule to full precision;
 * `factor` is 1 for x = u (f = u'^2) and 2 for v = (1 -+ u)/2. When x1 = x2
 * (theta constant) *period is 0 and *small_period the small-nutation limit
 * there, else *small_period is 0. theta_lo and theta_hi [rad] (the bounds)
 * are for the message. */
static emg_status nutation_period(const double f[5], double x1, double x2, double factor, double theta_lo,
                                  double theta_hi, double *period_out, double *small_period_out, emg_error *err)
{
    double g3[4], q[3];
    poly_deflate(f, 4, x1, g3);
    poly_deflate(g3, 3, x2, q);
    double mid = 0.5 * (x1 + x2), half = 0.5 * (x2 - x1);
    double period = 0.0, prev = -1.0;
    for (int M = 16; M <= 65536; M *= 2) {
        double sum = 0.0;
        int bad = 0;
        for (int j = 0; j < M; ++j) {
            double s = 2.0 * EMG_PI * (double)j / (double)M;
            double h = -poly_eval(q, 2, mid + half * sin(s));
            if (!(h > 0.0)) {
                bad = 1;
                break;
            }
            sum += 1.0 / sqrt(h);
        }
        if (bad)
            /* q(u) >= 0 somewhere on [u1, u2]: no nutation to time (e.g. no
             * torque and no transverse spin: f(u) = 0 everywhere); a period
             * of 0 would be a wrong number, not an answer */
            return emg_fail(err, EMG_ERR_SINGULAR, "state",
                            "no nutation period: -q(u) <= 0 on theta in [%.17g, %.17g] rad (the nutation does not "
                            "move, e.g. no torque and no transverse spin)",
                            theta_lo, theta_hi);
        period = factor * 2.0 * EMG_PI * sum / (double)M; /* 2 A \int du / sqrt(f), f in units of A^2 */
        if (prev > 0.0 && fabs(period - prev) <= 1e-14 * period) break;
        prev = period;
    }
    if (!(period > 0.0) || !isfinite(period))
        return emg_fail(err, EMG_ERR_SINGULAR, "state", "no nutation period: the quadrature gave %g s", period);
    *period_out = x1 == x2 ? 0.0 : period;
    *small_period_out = x1 == x2 ? period : 0.0;
    return EMG_OK;
}

/* What the oracle needs of the model: no damping, no perturbation, no
 * tilt (emg_model_tilt). */
static emg_status nutation_check_model(const emg_model *model, emg_error *err)
{
    const emg_model_def *d = &model->def;
    if (d->I1 != 0.0 || d->I3 != 0.0 || d->tau3 != 0.0)
        return emg_fail(err, EMG_ERR_INVALID, d->I1 != 0.0 ? "I1" : (d->I3 != 0.0 ? "I3" : "tau3"),
                        "the nutation oracle needs an undamped model (I1 = %g, I3 = %g, tau3 = %g; all must be 0)",
                        d->I1, d->I3, d->tau3);
    if (d->perturb)
        return emg_fail(err, EMG_ERR_INVALID, "perturb",
                        "the nutation oracle needs a model without a perturbation callback");
    unsigned tilt = emg_model_tilt(model);
    if (tilt & EMG_TILT_FIELD)
        return emg_fail(err, EMG_ERR_INVALID, "field_world",
                        "the nutation oracle needs a vertical field, got B = (%g, %g, %g) T", model->field_world[0],
                        model->field_world[1], model->field_world[2]);
    if (tilt & EMG_TILT_NEWTONIAN)
        return emg_fail(err, EMG_ERR_INVALID, "newtonian_dir_world",
                        "the nutation oracle needs the Newtonian centre on the Z axis, got direction (%g, %g, %g)",
                        model->newtonian_dir_world[0], model->newtonian_dir_world[1], model->newtonian_dir_world[2]);
    return EMG_OK;
}

/* The quartic's constants, in units of A (every quantity divided by A). */
typedef struct quartic_consts {
    double Cr, kr; /* C / A, k / A */
    double b;      /* C wz / A */
    double mq;     /* Q Bz l^2 / (2 A) */
    double nn;     /* N (C/A - 1) / 2 */
} quartic_consts;

/* f(u) / A^2 = 2 (1-u^2)(E'/A - (k/A) u - (n/A) u^2) - (p/A - (b/A) u - (m/A)(1-u^2))^2 into f[5], all of
 * order w^2 whatever the body's size, so the quartic neither underflows for a tiny body nor overflows for a
 * huge one (its raw coefficients scale as A^2); its constants into *qc. EMG_ERR_NONFINITE on overflow. */
static emg_status nutation_quartic(const emg_model *model, const emg_state *state, double f[5], quartic_consts *qc,
                                   emg_error *err)
{
    const emg_model_def *d = &model->def;
    const double A = d->A;
    qc->Cr = d->C / A;
    qc->kr = model->k / A;
    emg_invariants inv;
    emg_invariants_eval(model, state, &inv);
    qc->b = inv.axial_momentum / A;
    double l = d->charge_offset;
    qc->mq = 0.5 * d->charge * model->field_world[2] * l * l / A;
    qc->nn = 0.5 * model->N * (qc->Cr - 1.0);
    double Ep = inv.energy / A - qc->b * qc->b / (2.0 * qc->Cr);
    double p = inv.p_psi / A;
    /* f(u) = 2 (E' - k u - (n + E') u^2 + k u^3 + n u^4) - (c0 + c1 u + c2 u^2)^2 */
    double c0 = p - qc->mq, c1 = -qc->b, c2 = qc->mq;
    f[0] = 2.0 * Ep - c0 * c0;
    f[1] = -2.0 * qc->kr - 2.0 * c0 * c1;
    f[2] = -2.0 * (qc->nn + Ep) - (c1 * c1 + 2.0 * c0 * c2);
    f[3] = 2.0 * qc->kr - 2.0 * c1 * c2;
    f[4] = 2.0 * qc->nn - c2 * c2;
    for (int i = 0; i < 5; ++i)
        if (!isfinite(f[i]))
            return emg_fail(err, EMG_ERR_NONFINITE, "state",
                            "the nutation quartic overflows (coefficient u^%d = %g; energy %g J, p_psi %g kg m^2/s): "
                            "the state is too large for the oracle",
                            i, f[i], inv.energy, inv.p_psi);
    return EMG_OK;
}

/* The nutation found: bounds in u and theta, the periods. */
typedef struct nutation_found {
    double u1, u2;               /* cos(theta_max), cos(theta_min) */
    double theta_min, theta_max; /* rad */
    double period, small_period; /* s */
} nutation_found;

/* The start of the motion the pole passes need: gamma, u' at t = 0 and
 * the size of w. */
typedef struct nutation_start {
    double gamma[3];
    double du0, wscale;
} nutation_start;

/* One pole pass of emg_nutation_eval: pass 0 near theta = 0 (v =
 * sin^2(theta/2)), pass 1 near pi (v = cos^2(theta/2)); the first pass
 * solved (`*solved` 0) also sets the period and u1, u2 (its status into
 * *period_status). Returns EMG_ERR_SINGULAR when the bounds cannot be
 * bracketed, else EMG_OK. */
static emg_status nutation_pole_pass(int pass, const emg_state *state, const quartic_consts *qc,
                                     const nutation_start *st0, int near_north, int *solved, nutation_found *r,
                                     emg_status *period_status, emg_error *err)
{
    const double *qv = state->q, *w = state->w_body, *gamma = st0->gamma;
    double qn = qv[0] * qv[0] + qv[1] * qv[1] + qv[2] * qv[2] + qv[3] * qv[3];
    double s0 = (qv[1] * qv[1] + qv[2] * qv[2]) / qn; /* sin^2(theta0/2) */
    double t0 = (qv[0] * qv[0] + qv[3] * qv[3]) / qn; /* cos^2(theta0/2) */
    double sigma = pass == 0 ? 1.0 : -1.0;
    /* u = sigma (1 - 2v): 1 - u^2 = 4 v (1 - v); the energy and momentum terms about the pole */
    double v0 = pass == 0 ? s0 : t0;
    double w_perp2 = w[0] * w[0] + w[1] * w[1];
    double lift = 4.0 * v0 * (1.0 - v0);                                   /* 1 - u0^2 */
    double a0 = 0.5 * w_perp2 - 2.0 * sigma * qc->kr * v0 - qc->nn * lift; /* E' - sigma k - n */
    double a1 = 2.0 * sigma * qc->kr + 4.0 * qc->nn, a2 = -4.0 * qc->nn;
    double d0 = w[0] * gamma[0] + w[1] * gamma[1] - 2.0 * sigma * qc->Cr * w[2] * v0 + qc->mq * lift; /* p - sigma b */
    double d1 = 2.0 * sigma * qc->b - 4.0 * qc->mq, d2 = 4.0 * qc->mq;
    double F[5];
    F[0] = -d0 * d0;
    F[1] = 8.0 * a0 - 2.0 * d0 * d1;
    F[2] = 8.0 * (a1 - a0) - (d1 * d1 + 2.0 * d0 * d2);
    F[3] = 8.0 * (a2 - a1) - 2.0 * d1 * d2;
    F[4] = -8.0 * a2 - d2 * d2;
    double sin_theta0 = 2.0 * sqrt(v0 * (1.0 - v0));
    double v1, v2;
    /* (a double root within 1e-12 of v0 relative: theta0 = 1e-9 nutates by 2e-12 rad) */
    bracket(F, v0, fabs(st0->du0) <= 1e-13 * st0->wscale * sin_theta0, 1e-12 * v0, 0.0, 1.0, &v1, &v2);
    if (!(v1 <= v2) || !isfinite(v1) || !isfinite(v2) || v1 < 0.0 || v2 > 1.0)
        return emg_fail(err, EMG_ERR_SINGULAR, "state",
                        "the nutation bounds could not be bracketed near theta = %s (v1 = %g, v2 = %g)",
                        pass == 0 ? "0" : "pi", v1, v2);
    double near_theta = 2.0 * asin(sqrt(v1)), far_theta = 2.0 * asin(sqrt(v2));
    if (pass == 0) {
        r->theta_min = near_theta;
        r->theta_max = far_theta;
    } else {
        r->theta_max = EMG_PI - near_theta;
        if (!near_north) r->theta_min = EMG_PI - far_theta;
    }
    if (!*solved) {
        /* u' = -2 sigma v': the period is twice the quadrature in v */
        *period_status = nutation_period(F, v1, v2, 2.0, r->theta_min, r->theta_max, &r->period, &r->small_period, err);
        r->u1 = pass == 0 ? 1.0 - 2.0 * v2 : -1.0 + 2.0 * v1;
        r->u2 = pass == 0 ? 1.0 - 2.0 * v1 : -1.0 + 2.0 * v2;
        *solved = 1;
    }
    return EMG_OK;
}

/* Whether the motion stops at u1 and u2: just outside each bound (by
 * 1e-3 of the interval, at least 1e-6; not past u = +-1) f must not be
 * positive beyond its rounding (64 eps of its coefficients' sum), or the
 * top would move on past it: a bound the root finder made up. */
static int motion_stops_at(const double f[5], double u1, double u2)
{
    const double scale = fabs(f[0]) + fabs(f[1]) + fabs(f[2]) + fabs(f[3]) + fabs(f[4]);
    const double delta = fmax(1e-6, 1e-3 * (u2 - u1));
    const double probes[2] = {u1 - delta, u2 + delta};
    const double allowed = fmax(1e-10 * scale * delta, 64.0 * DBL_EPSILON * scale);
    for (int i = 0; i < 2; ++i)
        if (probes[i] > -1.0 && probes[i] < 1.0 && poly_eval(f, 4, probes[i]) > allowed) return 0;
    return 1;
}

emg_status emg_nutation_eval(const emg_model *model, const emg_state *state, emg_nutation *out, emg_error *err)
{
    emg_error_clear(err);
    double f[5];
    quartic_consts qc;
    emg_status st = nutation_check_model(model, err);
    if (st == EMG_OK) st = nutation_quartic(model, state, f, &qc, err);
    if (st != EMG_OK) return st;

    nutation_start st0;
    emg_state_gamma(state, st0.gamma);
    double u0 = fmin(1.0, fmax(-1.0, st0.gamma[2]));
    /* theta' sin(theta) = -u'; w . (gamma x e_z-ish): u' = d(gamma3)/dt = (gamma x w)_3 */
    st0.du0 = st0.gamma[0] * state->w_body[1] - st0.gamma[1] * state->w_body[0];
    st0.wscale = emg_vec3_norm(state->w_body) + 1e-300;

    nutation_found r = {0};
    bracket(f, u0, fabs(st0.du0) <= 1e-13 * st0.wscale, 1e-12, -1.0, 1.0, &r.u1, &r.u2);

    /* Near a pole u = cos(theta) keeps too few digits of theta (1 - u = theta^2/2 is below the
     * rounding of u for theta < 1e-8, and a bound there is off by ~1e-8 rad): solve again in
     * v = sin^2(theta/2) = (1 - u)/2 near theta = 0 and v = cos^2(theta/2) = (1 + u)/2 near pi,
     * with the coefficients taken from the state without the cancellation. */
    const double near_pole = 1e-2;
    int near_north = 1.0 - u0 < near_pole || 1.0 - r.u2 < near_pole;
    int near_south = 1.0 + u0 < near_pole || 1.0 + r.u1 < near_pole;
    r.theta_min = acos(r.u2);
    r.theta_max = acos(r.u1);
    if (near_north || near_south) {
        int solved = 0;
        for (int pass = 0; pass < 2; ++pass) {
            if (pass == 0 ? !near_north : !near_south) continue;
            emg_status bad = nutation_pole_pass(pass, state, &qc, &st0, near_north, &solved, &r, &st, err);
            if (bad != EMG_OK) return bad;
        }
        if (near_north && near_south) {
            r.u1 = cos(r.theta_max);
            r.u2 = cos(r.theta_min);
        }
    } else {
        if (!(r.u1 <= r.u2) || !isfinite(r.u1) || !isfinite(r.u2))
            return emg_fail(err, EMG_ERR_SINGULAR, "state",
                            "the nutation bounds could not be bracketed (u1 = %g, u2 = %g)", r.u1, r.u2);
        st = nutation_period(f, r.u1, r.u2, 1.0, r.theta_min, r.theta_max, &r.period, &r.small_period, err);
    }
    if (st != EMG_OK) return st;
    /* The bounds must be ordered and hold the start: a root the finder put on the wrong side of a
     * start within rounding of it, or two pole passes that picked different roots, give bounds that
     * are not (a top at rest with C/A = 1e-115 gave [7e-13, 0]); refuse them rather than return them. */
    const double *q0 = state->q; /* theta0 from the quaternion: acos(u0) keeps 1e-8 rad near a pole */
    const double theta0 = 2.0 * atan2(sqrt(q0[1] * q0[1] + q0[2] * q0[2]), sqrt(q0[0] * q0[0] + q0[3] * q0[3]));
    const double slack = 1e-9 * (1.0 + theta0);
    if (!(r.theta_min <= r.theta_max) || theta0 < r.theta_min - slack || theta0 > r.theta_max + slack ||
        !motion_stops_at(f, r.u1, r.u2))
        return emg_fail(err, EMG_ERR_SINGULAR, "state",
                        "the nutation bounds could not be bracketed consistently (theta in [%.17g, %.17g] rad, "
                        "theta0 = %.17g rad)",
                        r.theta_min, r.theta_max, theta0);
    out->u_min = r.u1;
    out->u_max = r.u2;
    out->theta_min = r.theta_min;
    out->theta_max = r.theta_max;
    out->period = r.period;
    out->small_nutation_period = r.small_period;
    for (int i = 0; i < 5; ++i) out->poly[i] = f[i];
    return EMG_OK;
}

double emg_kinetic_energy(const emg_model *model, const emg_state *state)
{
    const double *w = state->w_body;
    return 0.5 * (model->def.A * (w[0] * w[0] + w[1] * w[1]) + model->def.C * w[2] * w[2]);
}

double emg_kinetic_energy_bound(const emg_model *model, const emg_state *state0, double elapsed)
{
    if (model->def.perturb) return INFINITY;
    const double C = model->def.C, tau3 = fabs(model->def.tau3);
    double vmax = fabs(model->k) + 0.5 * fabs(model->N * (C - model->def.A));
    return emg_kinetic_energy(model, state0) + 2.0 * vmax +
        tau3 * elapsed * (fabs(state0->w_body[2]) + tau3 * elapsed / C);
}

int emg_kinetic_energy_blew_up(const emg_model *model, const emg_state *state0, double elapsed, const emg_state *state)
{
    if (model->def.perturb) return 0;
    double bound = emg_kinetic_energy_bound(model, state0, elapsed);
    return emg_kinetic_energy(model, state) > EMG_BLOWUP_FACTOR * bound + 1e-9 * (model->def.A + model->def.C);
}
