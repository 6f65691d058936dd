/* The first-order averaged predictor in closed form (docs/physics.md section 6,
 * paper 2.9-2.26, 3.3-3.7). See emgyro/averaged.h for the formulas.
 *
 * Stable closed forms (no division by I3, tau3, Q or N):
 *   x = I3 t / C,  h(x) = expm1(x)/x,  e1(x) = -expm1(-x)/x,
 *   e2(x) = (x + expm1(-x))/x^2 (each -> its limit at x = 0);
 *   D(t) = C wz(t) - q = D0 exp(-x) (1 + y),  y = t h(x) mu / D0,
 *   mu = tau3 - q I3 / C;
 *   \int_0^t ds / D   = (t h / D0) g(y),          g(y) = log1p(y)/y;
 *   \int_0^t ds / D^2 = (t h / D0^2) (x h G(y) + 1/(1+y)),
 *                                     G(y) = (log1p(y) - y/(1+y))/y^2;
 *   \int_0^t wz ds    = wz0 t e1(x) + (tau3 t^2 / C) e2(x).
 */
#include <math.h>
#include <stddef.h>
#include "emgyro/averaged.h"
#include "emgyro/oracle.h"
#include "emgyro/rotation.h"

/* expm1(x)/x, 1 at x = 0 (expm1 keeps full relative accuracy near 0). */
static double avg_h(double x) { return x == 0.0 ? 1.0 : expm1(x) / x; }

/* -expm1(-x)/x = (1 - exp(-x))/x, 1 at x = 0. */
static double avg_e1(double x) { return x == 0.0 ? 1.0 : -expm1(-x) / x; }

/* (x - 1 + exp(-x))/x^2, 1/2 at x = 0: the series sum_k (-x)^k/(k+2)! below
 * |x| = 0.5 (the direct form cancels there), the direct form above. */
static double avg_e2(double x)
{
    if (fabs(x) < 0.5) {
        double term = 0.5, sum = 0.5;
        for (int k = 1; k < 30 && fabs(term) > 1e-18 * fabs(sum); ++k) {
            term *= -x / (double)(k + 2);
            sum += term;
        }
        return sum;
    }
    return (x + expm1(-x)) / (x * x);
}

/* log1p(y)/y, 1 at y = 0 (y > -1). */
static double avg_g(double y) { return y == 0.0 ? 1.0 : log1p(y) / y; }

/* (log1p(y) - y/(1+y))/y^2, 1/2 at y = 0: the series
 * sum_k (-1)^k (k+1)/(k+2) y^k below |y| = 0.1, the direct form above. */
static double avg_G(double y)
{
    if (fabs(y) < 0.1) {
        double sum = 0.0, p = 1.0;
        for (int k = 0; k < 40; ++k) {
            double term = p * (double)(k + 1) / (double)(k + 2);
            sum += (k % 2 == 0) ? term : -term;
            p *= y;
            if (fabs(p) < 1e-18) break;
        }
        return sum;
    }
    return (log1p(y) - y / (1.0 + y)) / (y * y);
}

/* Gauss-Legendre 16-point rule on [-1, 1]: the positive nodes and their weights. */
static const double k_gl16[8][2] = {
    {0.0950125098376374401853, 0.189450610455068496285}, {0.28160355077925891323, 0.182603415044923588867},
    {0.458016777657227386342, 0.169156519395002538189},  {0.617876244402643748447, 0.149595988816576732082},
    {0.755404408355003033895, 0.124628971255533872052},  {0.86563120238783174388, 0.0951585116824927848099},
    {0.944575023073232576078, 0.0622535239386478928628}, {0.989400934991649932596, 0.0271524594117540948518},
};

/* J(tau) = \int_0^tau (tau - s) / D(s)^2 ds, D = C wz(s) - q: the time
 * integral of the slow drift of theta that the damping I1 drives (theta' =
 * K s I1 / D^2), which shifts the Lorentz term of the nutation frequency.
 * No elementary closed form (a dilogarithm); the integrand is smooth and
 * varies on the scale C / I3, so a fixed 16-point Gauss-Legendre rule is
 * exact to rounding for the horizons the predictor accepts. */
static double avg_drift_integral(double C, double q, double I3, double tau3, double wz0, double tau)
{
    double sum = 0.0, half = 0.5 * tau;
    for (int i = 0; i < 8; ++i) {
        for (int sgn = -1; sgn <= 1; sgn += 2) {
            double sig = half + sgn * half * k_gl16[i][0];
            double x = I3 * sig / C;
            double d = C * (wz0 * exp(-x) + (tau3 * sig / C) * avg_e1(x)) - q;
            sum += k_gl16[i][1] * (tau - sig) / (d * d);
        }
    }
    return half * sum;
}

/* The slowly varying quantities of the closed form at elapsed time tau [s]. */
typedef struct avg_slow {
    double wz;         /* rad/s */
    double wz_int;     /* rad: \int_0^tau wz */
    double inv_d;      /* s/(kg m^2): \int_0^tau ds / (C wz - q) */
    double inv_d2;     /* s/(kg m^2)^2: \int_0^tau ds / (C wz - q)^2 */
    double beta;       /* kg m^2/s: C wz(tau) - q */
    double one_plus_y; /* D(tau) / (D0 exp(-x)) */
} avg_slow;

static void avg_slow_eval(double C, double q, double I3, double tau3, double wz0, double tau, avg_slow *o)
{
    double d0 = C * wz0 - q;
    double x = I3 * tau / C;
    double hx = avg_h(x);
    double mu = tau3 - q * I3 / C;
    double y = tau * hx * mu / d0;
    o->wz = wz0 * exp(-x) + (tau3 * tau / C) * avg_e1(x);
    o->wz_int = wz0 * tau * avg_e1(x) + (tau3 * tau * tau / C) * avg_e2(x);
    o->one_plus_y = 1.0 + y;
    o->beta = C * o->wz - q;
    o->inv_d = (tau * hx / d0) * avg_g(y);
    o->inv_d2 = (tau * hx / (d0 * d0)) * (x * hx * avg_G(y) + 1.0 / (1.0 + y));
}

emg_avg_options emg_avg_options_default(void)
{
    emg_avg_options o;
    o.eps_max = 0.1;
    o.sin_theta_min = 1e-2;
    o.inertia_rel_min = 1e-3;
    o.beta_rel_min = 0.05;
    return o;
}

emg_status emg_avg_init(emg_avg *out, const emg_model *model, const emg_state *state0, double horizon, emg_error *err)
{
    return emg_avg_init_with(out, model, state0, horizon, NULL, err);
}

static int all_finite(const double *v, int n)
{
    for (int i = 0; i < n; ++i)
        if (!isfinite(v[i])) return 0;
    return 1;
}

/* The forced part of w_perp, i X exp(-i phi) with X = K s / (beta + i I1)
 * (the regular precession), into *re, *im [rad/s]. */
static void avg_forced(double K, double s, double beta, double I1, double phi, double *re, double *im)
{
    double den = beta * beta + I1 * I1;
    double x_re = K * s * beta / den, x_im = -K * s * I1 / den;
    double ix_re = -x_im, ix_im = x_re; /* i X */
    double cp = cos(phi), sp = sin(phi);
    *re = ix_re * cp + ix_im * sp; /* (i X) (cos phi - i sin phi) */
    *im = ix_im * cp - ix_re * sp;
}

/* The arguments of emg_avg_init_with and the options in force `o`:
 * non-NULL, finite, in range. */
static emg_status avg_check_inputs(const emg_avg *out, const emg_model *model, const emg_state *state0, double horizon,
                                   const emg_avg_options *o, emg_error *err)
{
    if (!out || !model || !state0)
        return emg_fail(err, EMG_ERR_INVALID, NULL, "averaged: NULL predictor, model or state");
    if (!(o->eps_max > 0.0) || !(o->sin_theta_min > 0.0 && o->sin_theta_min < 1.0) || !(o->inertia_rel_min > 0.0) ||
        !(o->beta_rel_min > 0.0 && o->beta_rel_min < 1.0) || !isfinite(o->eps_max) || !isfinite(o->inertia_rel_min))
        return emg_fail(err, EMG_ERR_INVALID, "options",
                        "averaged: options must be finite with eps_max > 0, 0 < sin_theta_min < 1, "
                        "inertia_rel_min > 0, 0 < beta_rel_min < 1 (got %g, %g, %g, %g)",
                        o->eps_max, o->sin_theta_min, o->inertia_rel_min, o->beta_rel_min);
    if (!isfinite(state0->t) || !all_finite(state0->q, 4) || !all_finite(state0->w_body, 3))
        return emg_fail(err, EMG_ERR_INVALID, "state", "averaged: the initial state is not finite");
    emg_invariants inv0;
    emg_invariants_eval(model, state0, &inv0);
    if (!isfinite(inv0.energy) || !isfinite(inv0.p_psi) || !isfinite(emg_vec3_norm(state0->w_body)))
        return emg_fail(err, EMG_ERR_INVALID, "state",
                        "averaged: the initial state is too large: its energy (%g J) or momentum overflows",
                        inv0.energy);
    if (!isfinite(horizon) || horizon < 0.0)
        return emg_fail(err, EMG_ERR_INVALID, "horizon", "averaged: horizon = %.17g s must be finite and >= 0",
                        horizon);
    return EMG_OK;
}

/* What the closed form needs of the model: an exp that does not overflow
 * over the horizon, no perturbation, no tilt, A != C. */
static emg_status avg_check_model(const emg_model *model, double horizon, const emg_avg_options *o, emg_error *err)
{
    const emg_model_def *def = &model->def;
    const double A = model->inertia_body[0], C = model->inertia_body[2];
    /* the closed form uses expm1(I3 tau / C): it overflows past ~709 (the
     * axial spin has relaxed by e^-700 long before) */
    if (def->I3 * horizon / C > 700.0)
        return emg_fail(err, EMG_ERR_REFUSED, "I3",
                        "averaged: I3 horizon / C = %.3g exceeds 700 (I3 = %g N m s, horizon %g s, C = %g kg m^2): "
                        "the closed form's exp overflows; use a horizon below 700 C / I3 = %.3g s",
                        def->I3 * horizon / C, def->I3, horizon, C, 700.0 * C / def->I3);
    if (def->perturb)
        return emg_fail(err, EMG_ERR_REFUSED, "perturb",
                        "averaged: the model has a user perturbation torque; the closed form covers only "
                        "the built-in torques (weight, Newtonian, Lorentz, linear dissipation)");
    const double *B = model->field_world;
    unsigned tilt = emg_model_tilt(model);
    if (tilt & EMG_TILT_FIELD)
        return emg_fail(err, EMG_ERR_REFUSED, "field_world",
                        "averaged: the field (%g, %g, %g) T is not along the vertical Z axis; the predictor "
                        "needs a vertical field",
                        B[0], B[1], B[2]);
    const double *dn = model->newtonian_dir_world;
    if (tilt & EMG_TILT_NEWTONIAN)
        return emg_fail(err, EMG_ERR_REFUSED, "newtonian_dir_world",
                        "averaged: the Newtonian centre direction (%g, %g, %g) is not along the Z axis; the "
                        "predictor needs the centre on the vertical through O",
                        dn[0], dn[1], dn[2]);
    if (fabs(C - A) < o->inertia_rel_min * A)
        return emg_fail(err, EMG_ERR_REFUSED, "C",
                        "averaged: |C - A| / A = %.3g is below %.3g (A = %.17g, C = %.17g kg m^2): with A = C "
                        "there is no nutation frequency to average over",
                        fabs(C - A) / A, o->inertia_rel_min, A, C);
    return EMG_OK;
}

/* C wz - q must stay away from zero, with one sign, from t0 (beta0) to the
 * horizon (end): else there is no steady precession. */
static emg_status avg_check_beta(double beta0, double beta_scale, const avg_slow *end, double wz0, double q,
                                 double horizon, const emg_avg_options *o, emg_error *err)
{
    if (!(beta_scale > 0.0) || fabs(beta0) < o->beta_rel_min * beta_scale)
        return emg_fail(err, EMG_ERR_REFUSED, "beta",
                        "averaged: C wz0 - q = %.6g kg m^2/s is near zero (below %.3g of C |wz0| + |q| = %.6g; "
                        "wz0 = %.17g rad/s, q = Q Bz l^2 cos(theta0) = %.17g): no steady precession",
                        beta0, o->beta_rel_min, beta_scale, wz0, q);
    if (!(end->one_plus_y > 0.0) || end->beta * beta0 <= 0.0)
        return emg_fail(err, EMG_ERR_REFUSED, "beta",
                        "averaged: C wz - q changes sign within the horizon (%.6g at t0, %.6g at t0 + %.17g s): "
                        "the spin passes through C wz = q, where there is no steady precession",
                        beta0, end->beta, horizon);
    if (fabs(end->beta) < o->beta_rel_min * beta_scale)
        return emg_fail(err, EMG_ERR_REFUSED, "beta",
                        "averaged: C wz - q falls to %.6g kg m^2/s at t0 + %.17g s, below %.3g of %.6g: too "
                        "near C wz = q, where there is no steady precession",
                        end->beta, horizon, o->beta_rel_min, beta_scale);
    return EMG_OK;
}

/* The parts of the small parameter (each a ratio to the nutation
 * frequency nu), their largest into *eps and its name into *worst_name. */
static void avg_eps_eval(const emg_model *model, const emg_state *state0, double K, double qbl2, double beta_min,
                         double nu, emg_avg_eps_parts *e, double *eps, const char **worst_name)
{
    const emg_model_def *def = &model->def;
    const double A = model->inertia_body[0], C = model->inertia_body[2];
    const double wx0 = state0->w_body[0], wy0 = state0->w_body[1], wz0 = state0->w_body[2];
    e->transverse = hypot(wx0, wy0) / nu;
    e->precession = fabs(K) / (beta_min * nu);
    e->newtonian = fabs(model->N * (C - A)) / (beta_min * nu);
    e->lorentz = fabs(qbl2) * e->precession / beta_min;
    e->damping = def->I1 / (A * nu);
    e->axial = wz0 != 0.0 ? (def->I3 * fabs(wz0) + fabs(def->tau3)) / (C * fabs(wz0) * nu) : INFINITY;
    struct {
        const char *name;
        double v;
    } parts[] = {
        {"transverse |w_perp(0)|/nu", e->transverse},
        {"precession |psi'|/nu", e->precession},
        {"Newtonian |N (C-A)|/(|C wz - q| nu)", e->newtonian},
        {"Lorentz |Q Bz l^2 psi'|/(|C wz - q| nu)", e->lorentz},
        {"damping I1/(A nu)", e->damping},
        {"axial (I3 |wz0| + |tau3|)/(C |wz0| nu)", e->axial},
    };
    int worst = 0;
    for (int i = 1; i < (int)(sizeof parts / sizeof parts[0]); ++i)
        if (!(parts[i].v <= parts[worst].v)) worst = i;
    *eps = parts[worst].v;
    *worst_name = parts[worst].name;
}

emg_status emg_avg_init_with(emg_avg *out, const emg_model *model, const emg_state *state0, double horizon,
                             const emg_avg_options *opts, emg_error *err)
{
    emg_error_clear(err);
    emg_avg_options o = opts ? *opts : emg_avg_options_default();
    emg_status st = avg_check_inputs(out, model, state0, horizon, &o, err);
    if (st == EMG_OK) st = avg_check_model(model, horizon, &o, err);
    if (st != EMG_OK) return st;

    const emg_model_def *def = &model->def;
    const double A = model->inertia_body[0], C = model->inertia_body[2];
    double euler[3];
    emg_euler_from_quat(state0->q, euler);
    const double psi0 = euler[0], theta0 = euler[1], phi0 = euler[2];
    const double s = sin(theta0), u = cos(theta0);
    if (s < o.sin_theta_min)
        return emg_fail(err, EMG_ERR_REFUSED, "theta",
                        "averaged: sin(theta0) = %.3g (theta0 = %.17g rad) is below %.3g: the precession and "
                        "the Euler angles are undefined on the vertical",
                        s, theta0, o.sin_theta_min);

    const double wx0 = state0->w_body[0], wy0 = state0->w_body[1], wz0 = state0->w_body[2];
    const double I1 = def->I1, I3 = def->I3, tau3 = def->tau3;
    const double qbl2 = def->charge * model->field_world[2] * def->charge_offset * def->charge_offset;
    const double q = qbl2 * u;
    const double K = model->k + model->N * (C - A) * u;
    const double beta0 = C * wz0 - q;
    avg_slow end;
    avg_slow_eval(C, q, I3, tau3, wz0, horizon, &end);
    st = avg_check_beta(beta0, C * fabs(wz0) + fabs(q), &end, wz0, q, horizon, &o, err);
    if (st != EMG_OK) return st;

    const double beta_min = fmin(fabs(beta0), fabs(end.beta));
    const double nu = beta_min / A;
    /* forced part at t0: i X0 exp(-i phi0), X0 = K s / (beta0 + i I1) */
    double f_re, f_im;
    avg_forced(K, s, beta0, I1, phi0, &f_re, &f_im);
    double c0_re = wx0 - f_re, c0_im = wy0 - f_im;
    /* centre of the nutation: theta_c = theta0 - Im(c0 exp(i phi0)) A / beta0 */
    double cn_im = c0_re * sin(phi0) + c0_im * cos(phi0);
    double theta_c = theta0 - cn_im * A / beta0;

    emg_avg_eps_parts e;
    double eps;
    const char *worst_name;
    avg_eps_eval(model, state0, K, qbl2, beta_min, nu, &e, &eps, &worst_name);
    if (!(eps <= o.eps_max))
        return emg_fail(err, EMG_ERR_REFUSED, "eps",
                        "averaged: spin too slow for the averaged model: eps = %.3g exceeds %.3g (largest "
                        "part: %s; nutation frequency nu = %.6g rad/s, wz0 = %.17g rad/s)",
                        eps, o.eps_max, worst_name, nu, wz0);

    *out = (emg_avg){.A = A,
                     .C = C,
                     .K = K,
                     .N = model->N,
                     .qbl2 = qbl2,
                     .q = q,
                     .q_c = qbl2 * cos(theta_c),
                     .I1 = I1,
                     .I3 = I3,
                     .tau3 = tau3,
                     .t0 = state0->t,
                     .psi0 = psi0,
                     .theta0 = theta0,
                     .phi0 = phi0,
                     .wz0 = wz0,
                     .sin_theta0 = s,
                     .cos_theta0 = u,
                     .theta_c = theta_c,
                     .c0 = {c0_re, c0_im},
                     .beta0 = beta0,
                     .horizon = horizon,
                     .nu = nu,
                     .eps = eps,
                     .eps_parts = e};
    return EMG_OK;
}

emg_status emg_avg_eval(const emg_avg *avg, double t, emg_avg_sample *out, emg_error *err)
{
    emg_error_clear(err);
    if (!avg || !out) return emg_fail(err, EMG_ERR_INVALID, NULL, "averaged: NULL predictor or sample");
    double tau = t - avg->t0;
    double slack = 1e-9 * fmax(avg->horizon, 1e-300);
    if (!isfinite(t) || tau < -slack || tau > avg->horizon + slack)
        return emg_fail(err, EMG_ERR_INVALID, "t",
                        "averaged: t = %.17g s is outside the predictor's interval [%.17g, %.17g] s", t, avg->t0,
                        avg->t0 + avg->horizon);
    if (tau < 0.0) tau = 0.0;
    const double A = avg->A, C = avg->C, s = avg->sin_theta0, u = avg->cos_theta0;
    avg_slow sl;
    avg_slow_eval(C, avg->q, avg->I3, avg->tau3, avg->wz0, tau, &sl);

    double dpsi = avg->K * sl.inv_d;
    double psi = avg->psi0 + dpsi;
    double phi = avg->phi0 + sl.wz_int - u * dpsi;

    /* forced part i X exp(-i phi), X = K s / (beta + i I1) */
    double f_re, f_im;
    avg_forced(avg->K, s, sl.beta, avg->I1, phi, &f_re, &f_im);

    /* free part c0 exp(i Gamma - I1 tau / A) */
    double m = 0.5 * avg->qbl2;
    double gamma = (C - A) / A * sl.wz_int - avg->q_c * tau / A - u * dpsi +
        s * s * (m * avg->K * sl.inv_d2 + 0.5 * avg->N * (C - A) * sl.inv_d);
    /* the centre of the nutation drifts at O(eps^2): by the axial torque,
     * theta_c(t) - theta_c(0) = (A s K / 2)(1/beta(t)^2 - 1/beta0^2) (p_psi and
     * C wz change together, C wz by tau_z, p_psi by tau_z cos(theta), so the
     * steady precession K/beta is reached by a change of theta), and by the
     * damping, theta' = K s I1 / beta^2; through q = Q Bz l^2 cos(theta) both
     * shift the nutation frequency by -Q Bz l^2 s (theta_c(t) - theta_c(0)) / A */
    gamma += 0.5 * avg->qbl2 * s * s * avg->K * (sl.inv_d2 - tau / (avg->beta0 * avg->beta0));
    if (avg->qbl2 != 0.0 && avg->I1 != 0.0 && avg->K != 0.0)
        gamma += avg->qbl2 * avg->K * s * s * avg->I1 / A *
            avg_drift_integral(C, avg->q, avg->I3, avg->tau3, avg->wz0, tau);
    double decay = exp(-avg->I1 * tau / A);
    double cg = cos(gamma), sg = sin(gamma);
    double c_re = decay * (avg->c0[0] * cg - avg->c0[1] * sg);
    double c_im = decay * (avg->c0[0] * sg + avg->c0[1] * cg);

    emg_avg_sample r;
    r.t = t;
    r.w_body[0] = f_re + c_re;
    r.w_body[1] = f_im + c_im;
    r.w_body[2] = sl.wz;
    r.euler[0] = psi;
    r.euler[1] = avg->theta0;
    r.euler[2] = phi;
    r.w_norm = emg_vec3_norm(r.w_body);
    r.state.t = t;
    emg_quat_from_euler(r.euler, r.state.q);
    for (int i = 0; i < 3; ++i) r.state.w_body[i] = r.w_body[i];
    if (!isfinite(r.w_norm) || !all_finite(r.euler, 3) || !all_finite(r.state.q, 4))
        return emg_fail(err, EMG_ERR_NONFINITE, "t",
                        "averaged: the closed form overflows at t = %.17g s (extreme parameters: I3 t / C = %.3g, "
                        "Q Bz l^2 = %.3g kg m^2/s)",
                        t, avg->I3 * tau / C, avg->qbl2);
    *out = r;
    return EMG_OK;
}

emg_status emg_avg_deviation_eval(const emg_avg *avg, const emg_state *engine_state, emg_avg_deviation *out,
                                  emg_error *err)
{
    emg_error_clear(err);
    if (!avg || !engine_state || !out)
        return emg_fail(err, EMG_ERR_INVALID, NULL, "averaged: NULL predictor, state or deviation");
    if (!isfinite(engine_state->t) || !all_finite(engine_state->q, 4) || !all_finite(engine_state->w_body, 3))
        return emg_fail(err, EMG_ERR_INVALID, "state", "averaged: the engine state at t = %.17g s is not finite",
                        engine_state->t);
    emg_avg_sample p;
    emg_status st = emg_avg_eval(avg, engine_state->t, &p, err);
    if (st != EMG_OK) return st;
    double e[3];
    emg_euler_from_quat(engine_state->q, e);
    double w_norm_e = emg_vec3_norm(engine_state->w_body);
    double dw[3];
    for (int i = 0; i < 3; ++i) dw[i] = engine_state->w_body[i] - p.w_body[i];
    emg_avg_deviation d;
    d.t = engine_state->t;
    d.d_psi = remainder(e[0] - p.euler[0], 2.0 * EMG_PI);
    d.d_theta = e[1] - p.euler[1];
    d.d_phi = remainder(e[2] - p.euler[2], 2.0 * EMG_PI);
    d.d_axis = emg_axis_angle(engine_state->q, p.state.q);
    d.d_w_norm = w_norm_e - p.w_norm;
    d.d_w_norm_rel = d.d_w_norm / p.w_norm;
    d.d_w_body = emg_vec3_norm(dw);
    *out = d;
    return EMG_OK;
}
