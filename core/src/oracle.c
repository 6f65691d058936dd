#include <math.h>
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

emg_status emg_nutation_eval(const emg_model *model, const emg_state *state, emg_nutation *out, emg_error *err)
{
    emg_error_clear(err);
    const emg_model_def *d = &model->def;
    if (d->I1 != 0.0 || d->I3 != 0.0 || d->tau3 != 0.0)
        return emg_fail(err, EMG_ERR_INVALID, d->I1 != 0.0 ? "I1" : (d->I3 != 0.0 ? "I3" : "tau3"),
                        "the nutation oracle needs an undamped model (I1 = %g, I3 = %g, tau3 = %g; all must be 0)",
                        d->I1, d->I3, d->tau3);
    if (d->perturb)
        return emg_fail(err, EMG_ERR_INVALID, "perturb",
                        "the nutation oracle needs a model without a perturbation callback");
    if (d->charge != 0.0 && (model->field_world[0] != 0.0 || model->field_world[1] != 0.0))
        return emg_fail(err, EMG_ERR_INVALID, "field_world",
                        "the nutation oracle needs a vertical field, got B = (%g, %g, %g) T", model->field_world[0],
                        model->field_world[1], model->field_world[2]);
    if (model->N != 0.0 && (model->newtonian_dir_world[0] != 0.0 || model->newtonian_dir_world[1] != 0.0))
        return emg_fail(err, EMG_ERR_INVALID, "newtonian_dir_world",
                        "the nutation oracle needs the Newtonian centre on the Z axis, got direction (%g, %g, %g)",
                        model->newtonian_dir_world[0], model->newtonian_dir_world[1], model->newtonian_dir_world[2]);

    /* In units of A (every quantity divided by A): f / A^2 = 2 (1-u^2)(E'/A - (k/A) u - (n/A) u^2)
     * - (p/A - (b/A) u - (m/A)(1-u^2))^2, all of order w^2 whatever the body's size, so the quartic
     * neither underflows for a tiny body nor overflows for a huge one (its raw coefficients scale
     * as A^2). */
    const double A = d->A, Cr = d->C / A, kr = model->k / A;
    emg_invariants inv;
    emg_invariants_eval(model, state, &inv);
    double b = inv.axial_momentum / A;
    double l = d->charge_offset;
    double mq = 0.5 * d->charge * model->field_world[2] * l * l / A;
    double nn = 0.5 * model->N * (Cr - 1.0);
    double Ep = inv.energy / A - b * b / (2.0 * Cr);
    double p = inv.p_psi / A;
    /* f(u) = 2 (E' - k u - (n + E') u^2 + k u^3 + n u^4) - (c0 + c1 u + c2 u^2)^2 */
    double c0 = p - mq, c1 = -b, c2 = mq;
    double f[5];
    f[0] = 2.0 * Ep - c0 * c0;
    f[1] = -2.0 * kr - 2.0 * c0 * c1;
    f[2] = -2.0 * (nn + Ep) - (c1 * c1 + 2.0 * c0 * c2);
    f[3] = 2.0 * kr - 2.0 * c1 * c2;
    f[4] = 2.0 * nn - c2 * c2;
    for (int i = 0; i < 5; ++i)
        if (!isfinite(f[i]))
            return emg_fail(err, EMG_ERR_NONFINITE, "state",
                            "the nutation quartic overflows (coefficient u^%d = %g; energy %g J, p_psi %g kg m^2/s): "
                            "the state is too large for the oracle",
                            i, f[i], inv.energy, inv.p_psi);

    double gamma[3];
    emg_state_gamma(state, gamma);
    double u0 = fmin(1.0, fmax(-1.0, gamma[2]));
    /* theta' sin(theta) = -u'; w . (gamma x e_z-ish): u' = d(gamma3)/dt = (gamma x w)_3 */
    double du0 = gamma[0] * state->w_body[1] - gamma[1] * state->w_body[0];
    double wscale = emg_vec3_norm(state->w_body) + 1e-300;

    double u1, u2, q[3];
    if (fabs(du0) <= 1e-13 * wscale) {
        /* turning point: u0 is a root of f; divide it out */
        double g[4];
        poly_deflate(f, 4, u0, g);
        double g0 = poly_eval(g, 3, u0);
        double gscale = fabs(g[0]) + fabs(g[1]) + fabs(g[2]) + fabs(g[3]) + 1e-300;
        double roots[4];
        int nr;
        if (fabs(g0) <= 1e-12 * gscale) {
            u1 = u2 = u0; /* double root: steady precession, theta constant */
        } else if (g0 > 0.0) {
            nr = real_roots(g, 3, u0, 1.0, roots);
            u1 = u0;
            u2 = 1.0;
            for (int i = 0; i < nr; ++i)
                if (roots[i] > u0) {
                    u2 = roots[i];
                    break;
                }
        } else {
            nr = real_roots(g, 3, -1.0, u0, roots);
            u2 = u0;
            u1 = -1.0;
            for (int i = nr - 1; i >= 0; --i)
                if (roots[i] < u0) {
                    u1 = roots[i];
                    break;
                }
        }
    } else {
        double roots[4];
        int nr = real_roots(f, 4, -1.0, 1.0, roots);
        u1 = -1.0;
        u2 = 1.0;
        for (int i = 0; i < nr; ++i) {
            if (roots[i] < u0) u1 = roots[i];
            if (roots[i] > u0) {
                u2 = roots[i];
                break;
            }
        }
    }
    if (!(u1 <= u2) || !isfinite(u1) || !isfinite(u2))
        return emg_fail(err, EMG_ERR_SINGULAR, "state", "the nutation bounds could not be bracketed (u1 = %g, u2 = %g)",
                        u1, u2);
    /* f = (u - u1)(u - u2) q(u), q quadratic; h = -q > 0 on [u1, u2] */
    double g3[4];
    poly_deflate(f, 4, u1, g3);
    poly_deflate(g3, 3, u2, q);
    double mid = 0.5 * (u1 + u2), half = 0.5 * (u2 - u1);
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
                            acos(u2), acos(u1));
        period = 2.0 * EMG_PI * sum / (double)M; /* 2 A \int du / sqrt(f), f in units of A^2 */
        if (prev > 0.0 && fabs(period - prev) <= 1e-14 * period) break;
        prev = period;
    }
    if (!(period > 0.0) || !isfinite(period))
        return emg_fail(err, EMG_ERR_SINGULAR, "state",
                        "no nutation period: the quadrature gave %g s on theta in [%.17g, %.17g] rad", period, acos(u2),
                        acos(u1));
    out->u_min = u1;
    out->u_max = u2;
    out->theta_min = acos(u2);
    out->theta_max = acos(u1);
    out->period = period;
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
