/* libFuzzer target: the core's numerics on arbitrary parameters and states.
 * The input bytes choose every field of a model definition, an initial
 * state, a step and a horizon (each value either one of a table of
 * interesting magnitudes, slightly scaled, or 8 raw bytes: NaN, infinities
 * and denormals included). Then, checked besides the sanitizers:
 *   - emg_model_init: EMG_OK (every derived field finite) or EMG_ERR_INVALID
 *     naming a field;
 *   - emg_state_from_euler: EMG_OK (a unit quaternion) or EMG_ERR_INVALID;
 *   - torques and invariants: finite when every input is moderate (|x| < 1e100);
 *   - emg_nutation_eval: returns (no hang); EMG_OK gives
 *     0 <= theta_min <= theta_max <= pi and a period > 0 (or theta constant:
 *     period 0 and small_nutation_period > 0), else a message;
 *   - emg_rk4_step x 8: EMG_OK gives a finite state with a unit quaternion,
 *     else EMG_ERR_INVALID / EMG_ERR_NONFINITE with the state unchanged;
 *   - emg_avg_init / emg_avg_eval: EMG_OK gives finite samples, else a
 *     message (inside the horizon: only EMG_ERR_NONFINITE, an overflow).
 * A broken contract aborts. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "emgyro/emgyro.h"
#include "emgyro/averaged.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

typedef struct reader {
    const uint8_t *p;
    size_t left;
    int moderate; /* every value drawn so far has |x| < 1e100 */
} reader;

static unsigned next_byte(reader *r)
{
    if (!r->left) return 0;
    --r->left;
    return *r->p++;
}

static double next_value(reader *r)
{
    static const double table[] = {0.0,        1e-300,     1e-12, 1e-6, 1e-3,  0.1,  0.5,     1.0,   1.3,
                                   1.5,        2.0,        3.0,   10.0, 100.0, 1e6,  1e12,    1e300, EMG_PI,
                                   EMG_PI / 2, 2 * EMG_PI, 0.25,  0.7,  9.81,  50.0, DBL_MIN, 5e-324};
    const unsigned n = sizeof table / sizeof table[0];
    unsigned mode = next_byte(r);
    double v;
    if (mode >= 240) { /* raw bytes */
        uint8_t raw[8] = {0};
        for (int i = 0; i < 8; ++i) raw[i] = (uint8_t)next_byte(r);
        memcpy(&v, raw, sizeof v);
    } else {
        v = table[(mode >> 1) % n] * (1.0 + ((double)next_byte(r) - 128.0) / 1024.0);
        if (mode & 1) v = -v;
    }
    if (!(fabs(v) < 1e100)) r->moderate = 0;
    return v;
}

static void require(int ok, const char *what)
{
    if (!ok) {
        fprintf(stderr, "fuzz_core: contract broken: %s\n", what);
        abort();
    }
}

static int finite_n(const double *v, int n)
{
    for (int i = 0; i < n; ++i)
        if (!isfinite(v[i])) return 0;
    return 1;
}

static int state_ok(const emg_state *s)
{
    if (!finite_n(s->q, 4) || !finite_n(s->w_body, 3) || !isfinite(s->t)) return 0;
    double n2 = s->q[0] * s->q[0] + s->q[1] * s->q[1] + s->q[2] * s->q[2] + s->q[3] * s->q[3];
    return fabs(n2 - 1.0) < 1e-6;
}

static void check_error(emg_status st, const emg_error *err, const char *what)
{
    require(err->status == st, what);
    require(err->message[0] != '\0', what);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    reader r = {data, size, 1};
    emg_model_def d = emg_model_def_default();
    d.A = next_value(&r);
    d.C = next_value(&r);
    d.mass = next_value(&r);
    d.com_offset = next_value(&r);
    d.gravity = next_value(&r);
    d.charge = next_value(&r);
    d.charge_offset = next_value(&r);
    unsigned flags = next_byte(&r);
    if (flags & 1) {
        for (int i = 0; i < 3; ++i) d.field_world[i] = next_value(&r);
    } else {
        d.field_world[2] = next_value(&r);
    }
    switch ((flags >> 1) & 3) {
    case 1:
        d.newtonian = EMG_NEWTONIAN_N;
        d.newtonian_N = next_value(&r);
        break;
    case 2:
        d.newtonian = EMG_NEWTONIAN_LAMBDA;
        d.newtonian_lambda = next_value(&r);
        d.newtonian_distance = next_value(&r);
        break;
    default: break;
    }
    if (flags & 8)
        for (int i = 0; i < 3; ++i) d.newtonian_dir_world[i] = next_value(&r);
    if (flags & 16) {
        d.I1 = next_value(&r);
        d.I3 = next_value(&r);
        d.tau3 = next_value(&r);
    }
    double euler[3], w[3];
    for (int i = 0; i < 3; ++i) euler[i] = next_value(&r);
    for (int i = 0; i < 3; ++i) w[i] = next_value(&r);
    double h = next_value(&r), horizon = next_value(&r);

    emg_model m;
    emg_error err;
    emg_status st = emg_model_init(&m, &d, &err);
    if (st != EMG_OK) {
        require(st == EMG_ERR_INVALID, "model: EMG_OK or EMG_ERR_INVALID");
        check_error(st, &err, "model: error filled");
        require(err.field[0] != '\0', "model: the field is named");
        return 0;
    }
    require(finite_n(m.inertia_body, 3) && isfinite(m.k) && isfinite(m.N) && isfinite(m.lorentz_coeff) &&
                finite_n(m.newtonian_dir_world, 3) && finite_n(m.field_world, 3),
            "model: derived fields finite");
    emg_state s;
    st = emg_state_from_euler(&s, 0.0, euler, w, &err);
    if (st != EMG_OK) {
        require(st == EMG_ERR_INVALID, "state: EMG_OK or EMG_ERR_INVALID");
        check_error(st, &err, "state: error filled");
        return 0;
    }
    require(state_ok(&s), "state: finite, unit quaternion");

    if (r.moderate) {
        double tq[3];
        emg_torque_total(&m, &s, tq);
        emg_invariants inv;
        emg_invariants_eval(&m, &s, &inv);
        double prod = fabs(m.k) + fabs(m.N) * (fabs(d.A) + fabs(d.C)) + fabs(m.lorentz_coeff) + d.I1 + d.I3;
        /* products of moderate numbers can still overflow: require finiteness only where they cannot */
        if (prod < 1e100 && emg_vec3_norm(w) < 1e100) {
            require(finite_n(tq, 3), "torque finite for moderate inputs");
            require(isfinite(inv.energy) && isfinite(inv.axial_momentum) && isfinite(inv.p_psi),
                    "invariants finite for moderate inputs");
        }
    }

#ifdef FUZZ_CORE_VERBOSE
    fprintf(stderr, "A %.17g C %.17g mass %.17g z_G %.17g g %.17g Q %.17g l %.17g B (%.17g %.17g %.17g)\n", d.A, d.C,
            d.mass, d.com_offset, d.gravity, d.charge, d.charge_offset, d.field_world[0], d.field_world[1],
            d.field_world[2]);
    fprintf(stderr,
            "newtonian %d N %.17g I1 %.17g I3 %.17g tau3 %.17g euler (%.17g %.17g %.17g) w (%.17g %.17g %.17g)"
            " h %.17g horizon %.17g\n",
            (int)d.newtonian, m.N, d.I1, d.I3, d.tau3, euler[0], euler[1], euler[2], w[0], w[1], w[2], h, horizon);
#endif
    emg_nutation nut;
    st = emg_nutation_eval(&m, &s, &nut, &err);
#ifdef FUZZ_CORE_VERBOSE
    fprintf(stderr, "nutation: %s %s; theta [%.17g, %.17g] period %.17g\n", emg_status_name(st), st ? err.message : "",
            st ? 0.0 : nut.theta_min, st ? 0.0 : nut.theta_max, st ? 0.0 : nut.period);
#endif
    if (st == EMG_OK) {
        require(nut.theta_min >= 0.0 && nut.theta_min <= nut.theta_max && nut.theta_max <= EMG_PI + 1e-12,
                "nutation: 0 <= theta_min <= theta_max <= pi");
        require(nut.period > 0.0
                    ? nut.small_nutation_period == 0.0
                    : nut.period == 0.0 && nut.small_nutation_period > 0.0 && nut.theta_min == nut.theta_max,
                "nutation: a period > 0, or theta constant with period 0 and a small-nutation period > 0");
    } else {
        check_error(st, &err, "nutation: error filled");
    }

    for (int k = 0; k < 8; ++k) {
        emg_state before = s;
        st = emg_rk4_step(&m, &s, h, &err);
        if (st != EMG_OK) {
            require(st == EMG_ERR_INVALID || st == EMG_ERR_NONFINITE, "rk4: a documented status");
            check_error(st, &err, "rk4: error filled");
            /* NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): unchanged means bit for bit */
            require(memcmp(&before, &s, sizeof s) == 0, "rk4: state unchanged on failure");
            break;
        }
        require(state_ok(&s), "rk4: finite state, unit quaternion");
    }

    emg_state s0;
    (void)emg_state_from_euler(&s0, 0.0, euler, w, NULL);
    emg_avg avg;
    st = emg_avg_init(&avg, &m, &s0, horizon, &err);
    if (st == EMG_OK) {
        for (int k = 0; k <= 4; ++k) {
            emg_avg_sample smp;
            double t = horizon * ((double)k / 4.0); /* not horizon * k: DBL_MAX * 4 overflows */
            emg_status se = emg_avg_eval(&avg, t, &smp, &err);
            if (se != EMG_OK) {
                /* inside the horizon only an overflow of the closed form may refuse */
                require(se == EMG_ERR_NONFINITE, "averaged: eval inside the horizon succeeds or reports an overflow");
                check_error(se, &err, "averaged: eval error filled");
                break;
            }
            require(finite_n(smp.w_body, 3) && finite_n(smp.euler, 3) && isfinite(smp.w_norm),
                    "averaged: finite sample");
        }
    } else {
        check_error(st, &err, "averaged: error filled");
    }
    return 0;
}
