#include <math.h>
#include <string.h>
#include "emgyro/emgyro.h"

emg_model_def emg_model_def_default(void)
{
    emg_model_def d;
    memset(&d, 0, sizeof d);
    d.A = 1.0;
    d.C = 1.5;
    d.mass = 1.0;
    d.gravity = 9.81;
    d.newtonian = EMG_NEWTONIAN_NONE;
    d.newtonian_dir_world[2] = -1.0;
    return d;
}

static emg_status check_finite(emg_error *err, const char *field, double v)
{
    if (!isfinite(v)) return emg_fail(err, EMG_ERR_INVALID, field, "%s = %g is not a finite number", field, v);
    return EMG_OK;
}

emg_status emg_model_validate(const emg_model_def *def, emg_error *err)
{
    emg_error_clear(err);
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "the model definition is NULL");
    struct {
        const char *name;
        double v;
    } scalars[] = {
        {"A", def->A},
        {"C", def->C},
        {"mass", def->mass},
        {"com_offset", def->com_offset},
        {"gravity", def->gravity},
        {"charge", def->charge},
        {"charge_offset", def->charge_offset},
        {"field_world[0]", def->field_world[0]},
        {"field_world[1]", def->field_world[1]},
        {"field_world[2]", def->field_world[2]},
        {"newtonian_N", def->newtonian_N},
        {"newtonian_lambda", def->newtonian_lambda},
        {"newtonian_distance", def->newtonian_distance},
        {"newtonian_dir_world[0]", def->newtonian_dir_world[0]},
        {"newtonian_dir_world[1]", def->newtonian_dir_world[1]},
        {"newtonian_dir_world[2]", def->newtonian_dir_world[2]},
        {"I1", def->I1},
        {"I3", def->I3},
        {"tau3", def->tau3},
    };
    for (size_t i = 0; i < sizeof scalars / sizeof scalars[0]; ++i) {
        emg_status st = check_finite(err, scalars[i].name, scalars[i].v);
        if (st) return st;
    }
    if (!(def->A > 0.0))
        return emg_fail(err, EMG_ERR_INVALID, "A", "A = %.15g kg m^2 must be > 0 (moment of inertia about O)", def->A);
    if (!(def->C > 0.0))
        return emg_fail(err, EMG_ERR_INVALID, "C", "C = %.15g kg m^2 must be > 0 (moment of inertia about O)", def->C);
    if (def->C > 2.0 * def->A)
        return emg_fail(err, EMG_ERR_INVALID, "C", "C = %.15g kg m^2 must be <= 2A = %.15g (no real body has C > 2A)",
                        def->C, 2.0 * def->A);
    if (!(def->mass > 0.0)) return emg_fail(err, EMG_ERR_INVALID, "mass", "mass = %.15g kg must be > 0", def->mass);
    {
        double a_cm = def->A - def->mass * def->com_offset * def->com_offset;
        /* triangle inequality at the centre of mass, with a relative slack of 1e-12 */
        if (!(a_cm > 0.0) || def->C > 2.0 * a_cm * (1.0 + 1e-12))
            return emg_fail(err, EMG_ERR_INVALID, "com_offset",
                            "com_offset = %.15g m puts the centre of mass where no real body can be: the "
                            "transverse inertia about it, A - m z_G^2 = %.15g kg m^2, must be > 0 and >= C/2 = %.15g "
                            "(allowed: |com_offset| <= sqrt((A - C/2)/mass) = %.15g m)",
                            def->com_offset, a_cm, 0.5 * def->C,
                            def->A - 0.5 * def->C >= 0.0 ? sqrt((def->A - 0.5 * def->C) / def->mass) : 0.0);
    }
    if (def->gravity < 0.0)
        return emg_fail(err, EMG_ERR_INVALID, "gravity", "gravity = %.15g m/s^2 must be >= 0 (weight acts along -Z)",
                        def->gravity);
    if (def->I1 < 0.0)
        return emg_fail(err, EMG_ERR_INVALID, "I1", "I1 = %.15g N m s must be >= 0 (dissipative)", def->I1);
    if (def->I3 < 0.0)
        return emg_fail(err, EMG_ERR_INVALID, "I3", "I3 = %.15g N m s must be >= 0 (dissipative)", def->I3);
    switch (def->newtonian) {
    case EMG_NEWTONIAN_NONE:
    case EMG_NEWTONIAN_N: break;
    case EMG_NEWTONIAN_LAMBDA:
        if (!(def->newtonian_distance > 0.0))
            return emg_fail(err, EMG_ERR_INVALID, "newtonian_distance", "newtonian_distance = %.15g m must be > 0",
                            def->newtonian_distance);
        break;
    default:
        return emg_fail(err, EMG_ERR_INVALID, "newtonian",
                        "newtonian = %d is not one of EMG_NEWTONIAN_NONE (0), _N (1), _LAMBDA (2)",
                        (int)def->newtonian);
    }
    if (!(emg_vec3_norm(def->newtonian_dir_world) > 1e-300))
        return emg_fail(err, EMG_ERR_INVALID, "newtonian_dir_world",
                        "newtonian_dir_world = (%g, %g, %g) has zero length (need a direction O -> centre)",
                        def->newtonian_dir_world[0], def->newtonian_dir_world[1], def->newtonian_dir_world[2]);
    return EMG_OK;
}

/* The field to name when a derived coefficient of `m` overflows: for N the
 * Newtonian field of the def's mode; for k = m g z_G and Q |B| l^2 the
 * factor of largest magnitude (the one a user most likely mistyped). */
static const char *overflow_field(const emg_model_def *def, const emg_model *m)
{
    if (!isfinite(m->N)) return def->newtonian == EMG_NEWTONIAN_N ? "newtonian_N" : "newtonian_lambda";
    if (!isfinite(m->k)) {
        const double f[3] = {fabs(def->mass), fabs(def->gravity), fabs(def->com_offset)};
        static const char *const names[3] = {"mass", "gravity", "com_offset"};
        int at = 0;
        for (int i = 1; i < 3; ++i)
            if (f[i] > f[at]) at = i;
        return names[at];
    }
    const double f[3] = {fabs(def->charge), emg_vec3_norm(def->field_world), fabs(def->charge_offset)};
    static const char *const names[3] = {"charge", "field_world", "charge_offset"};
    int at = 0;
    for (int i = 1; i < 3; ++i)
        if (f[i] > f[at]) at = i;
    return names[at];
}

emg_status emg_model_init(emg_model *model_out, const emg_model_def *def, emg_error *err)
{
    emg_error_clear(err);
    emg_status st = emg_model_validate(def, err);
    if (st != EMG_OK) return st;
    emg_model m;
    memset(&m, 0, sizeof m);
    m.def = *def;
    double n = emg_vec3_norm(def->newtonian_dir_world);
    for (int i = 0; i < 3; ++i) {
        m.newtonian_dir_world[i] = def->newtonian_dir_world[i] / n;
        m.def.newtonian_dir_world[i] = m.newtonian_dir_world[i];
        m.field_world[i] = def->field_world[i];
    }
    m.inertia_body[0] = def->A;
    m.inertia_body[1] = def->A;
    m.inertia_body[2] = def->C;
    m.k = def->mass * def->gravity * def->com_offset;
    switch (def->newtonian) {
    case EMG_NEWTONIAN_N: m.N = def->newtonian_N; break;
    case EMG_NEWTONIAN_LAMBDA:
        m.N = 3.0 * def->newtonian_lambda /
            (def->newtonian_distance * def->newtonian_distance * def->newtonian_distance);
        break;
    default: m.N = 0.0; break;
    }
    m.charge_pos_body[2] = def->charge_offset;
    m.com_body[2] = def->com_offset;
    m.lorentz_coeff = def->charge * emg_vec3_norm(def->field_world) * def->charge_offset * def->charge_offset;
    if (!isfinite(m.N) || !isfinite(m.k) || !isfinite(m.lorentz_coeff))
        return emg_fail(err, EMG_ERR_INVALID, overflow_field(def, &m),
                        "the derived coefficients overflow (N = %g, k = %g, Q B l^2 = %g)", m.N, m.k, m.lorentz_coeff);
    *model_out = m;
    return EMG_OK;
}

emg_status emg_state_from_euler(emg_state *state_out, double t, const double euler[3], const double w_body[3],
                                emg_error *err)
{
    emg_error_clear(err);
    if (!isfinite(t)) return emg_fail(err, EMG_ERR_INVALID, "t", "t = %g is not finite", t);
    for (int i = 0; i < 3; ++i) {
        if (!isfinite(euler[i]))
            return emg_fail(err, EMG_ERR_INVALID, "euler", "euler[%d] = %g is not finite", i, euler[i]);
        if (!isfinite(w_body[i]))
            return emg_fail(err, EMG_ERR_INVALID, "w_body", "w_body[%d] = %g is not finite", i, w_body[i]);
    }
    state_out->t = t;
    emg_quat_from_euler(euler, state_out->q);
    for (int i = 0; i < 3; ++i) state_out->w_body[i] = w_body[i];
    return EMG_OK;
}

void emg_state_gamma(const emg_state *state, double gamma_body[3])
{
    static const double z_world[3] = {0.0, 0.0, 1.0};
    emg_quat_rotate_inv(state->q, z_world, gamma_body);
}
