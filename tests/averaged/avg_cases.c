/* Shared test cases of the averaged predictor (see avg_cases.h). */
#include <math.h>
#include <stddef.h>
#include "avg_cases.h"

/* Base scale: each case has eps ~ 0.02 (precession rate / nutation
 * frequency and |w_perp| / nu about 0.02), horizon ~ 1.5 rad of precession. */
/* The table keeps its aligned columns. */
/* clang-format off */
static const avg_case k_cases[] = {
    /* name        A    C    mass zG   g      Q       l    Bz   N     I1   I3    tau3  euler0            w_perp0      wz0   H */
    {"gravity",    1.0, 1.3, 1.0, 0.3, 45.0,  0.0,    0.0, 0.0, 0.0,  0.0, 0.0,  0.0,  {0.3, 0.7, 0.2}, {0.2, 0.45}, 20.0, 3.0},
    {"newtonian",  1.0, 1.3, 1.0, 0.3, 20.0,  0.0,    0.0, 0.0, 40.0, 0.0, 0.0,  0.0,  {0.1, 0.8, 1.0}, {0.3, 0.35}, 20.0, 3.0},
    {"lorentz",    1.0, 1.3, 1.0, 0.3, 8.0,   1500.0, 0.1, 1.0, 0.0,  0.0, 0.0,  0.0,  {0.0, 0.6, 0.5}, {0.15, 0.1}, 20.0, 5.0},
    {"dissipative",1.0, 1.3, 1.0, 0.3, 40.0,  100.0,  0.1, 1.0, 0.0,  0.4, 0.35, 5.25, {0.2, 0.7, 0.0}, {0.4, 0.1},  20.0, 3.0},
    {"resonance-3/2",1.0,1.5,1.0, 0.3, 45.0,  100.0,  0.1, 1.0, 0.0,  0.3, 0.3,  4.5,  {0.0, 0.6, 0.3}, {0.1, 0.45}, 20.0, 3.0},
    {"q-negative", 1.0, 1.3, 1.0, 0.3, 45.0, -1000.0, 0.1, 1.0, 20.0, 0.0, 0.0,  0.0,  {0.4, 0.9, 0.0}, {0.4, 0.3},  20.0, 3.0},
    /* every term at once with the spin reversed (wz0 < 0, tau3 < 0: psi runs backwards) */
    {"all-terms-wz<0",1.0,1.3,1.0, 0.3, 40.0,  800.0,  0.1, 1.0, 20.0, 0.4, 0.35, -5.25, {0.2, 0.7, 0.0}, {0.4, 0.1}, -20.0, 3.0},
    /* a prolate body (C < A: the nutation turns against the spin in the body frame), with damping */
    {"prolate-C<A", 1.3, 1.0, 1.0, 0.3, 25.0, 800.0,  0.1, 1.0, 20.0, 0.25, 0.25, 3.75, {0.2, 0.7, 0.0}, {0.25, 0.1}, 25.0, 4.0},
};
/* clang-format on */

const avg_case *avg_cases(int *n)
{
    *n = (int)(sizeof k_cases / sizeof k_cases[0]);
    return k_cases;
}

emg_status avg_case_build(const avg_case *c, double f, emg_model *model, emg_state *state0, emg_error *err)
{
    emg_model_def d = emg_model_def_default();
    d.A = c->A;
    d.C = c->C;
    d.mass = c->mass;
    d.com_offset = c->com_offset;
    d.gravity = c->gravity * f;
    d.charge = c->charge;
    d.charge_offset = c->charge_offset;
    d.field_world[0] = 0.0;
    d.field_world[1] = 0.0;
    d.field_world[2] = c->field_z;
    if (c->N != 0.0) {
        d.newtonian = EMG_NEWTONIAN_N;
        d.newtonian_N = c->N * f;
    }
    d.I1 = c->I1 * f;
    d.I3 = c->I3 * f;
    d.tau3 = c->tau3 * f;
    emg_status st = emg_model_init(model, &d, err);
    if (st != EMG_OK) return st;
    const double w[3] = {c->w_perp0[0] * f, c->w_perp0[1] * f, c->wz0};
    return emg_state_from_euler(state0, 0.0, c->euler0, w, err);
}

emg_status avg_case_run(const avg_case *c, double f, int steps_per_period, avg_errors *out, emg_error *err)
{
    emg_model model;
    emg_state st;
    emg_status s = avg_case_build(c, f, &model, &st, err);
    if (s != EMG_OK) return s;
    double horizon = c->horizon / f;
    emg_avg avg;
    s = emg_avg_init(&avg, &model, &st, horizon, err);
    if (s != EMG_OK) return s;
    /* fastest frequency: the spin or the nutation, whichever is larger */
    emg_avg_sample end;
    s = emg_avg_eval(&avg, horizon, &end, err);
    if (s != EMG_OK) return s;
    double wmax = fmax(fabs(c->wz0), fabs(end.w_body[2]));
    double omega = fmax(wmax, (c->C * wmax + fabs(avg.qbl2)) / c->A);
    long steps = (long)ceil(horizon * omega / (2.0 * 3.14159265358979323846) * steps_per_period);
    double h = horizon / (double)steps;
    avg_errors e = {0};
    e.eps = avg.eps;
    e.horizon = horizon;
    e.steps = steps;
    for (long i = 1; i <= steps; ++i) {
        s = emg_rk4_step(&model, &st, h, err);
        if (s != EMG_OK) return s;
        st.t = (double)i * h;
        emg_avg_sample p;
        s = emg_avg_eval(&avg, st.t, &p, err);
        if (s != EMG_OK) return s;
        double eu[3];
        emg_euler_from_quat(st.q, eu);
        double dpsi = remainder(eu[0] - p.euler[0], 2.0 * 3.14159265358979323846);
        double dth = eu[1] - p.euler[1];
        double wn = emg_vec3_norm(st.w_body);
        double dwp = hypot(st.w_body[0] - p.w_body[0], st.w_body[1] - p.w_body[1]);
        e.psi = fmax(e.psi, fabs(dpsi));
        e.theta = fmax(e.theta, fabs(dth));
        e.w_norm_rel = fmax(e.w_norm_rel, fabs(wn - p.w_norm) / p.w_norm);
        e.w_perp_rel = fmax(e.w_perp_rel, dwp / fabs(p.w_body[2]));
        e.wz_rel = fmax(e.wz_rel, fabs(st.w_body[2] - p.w_body[2]) / fabs(p.w_body[2]));
    }
    *out = e;
    return EMG_OK;
}
