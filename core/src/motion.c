#include <math.h>
#include "emgyro/emgyro.h"
#include "kernel.h"

void emg_motion_euler_equations(const emg_model *model, const double w[3], const double torque[3], double dw[3])
{
    const kernel_inertia k = kernel_inertia_of(model);
    kernel_euler_equations(&k, w, torque, dw);
}

void emg_motion_rhs_quat(const emg_model *model, const emg_state *state, double dq[4], double dw[3])
{
    const kernel_inertia k = kernel_inertia_of(model);
    kernel_rhs_quat(model, &k, state, dq, dw);
}

emg_status emg_motion_rhs_euler(const emg_model *model, double t, const double y[6], double dy[6], emg_error *err)
{
    emg_error_clear(err);
    double psi = y[3], theta = y[4], phi = y[5];
    double sth = sin(theta);
    if (!(fabs(sth) >= EMG_EULER_SIN_THETA_MIN))
        return emg_fail(err, EMG_ERR_SINGULAR, "theta",
                        "theta = %.17g rad: |sin(theta)| = %g is below %g, where the Euler-angle form is "
                        "singular (use the quaternion form)",
                        theta, fabs(sth), EMG_EULER_SIN_THETA_MIN);
    emg_state s;
    s.t = t;
    const double euler[3] = {psi, theta, phi};
    emg_quat_from_euler(euler, s.q);
    s.w_body[0] = y[0];
    s.w_body[1] = y[1];
    s.w_body[2] = y[2];
    double M[3];
    emg_torque_total(model, &s, M);
    double A = model->def.A, C = model->def.C;
    dy[0] = (M[0] - (C - A) * y[1] * y[2]) / A;
    dy[1] = (M[1] + (C - A) * y[0] * y[2]) / A;
    dy[2] = M[2] / C;
    double cph = cos(phi), sph = sin(phi);
    double tr = y[0] * sph + y[1] * cph;
    dy[4] = y[0] * cph - y[1] * sph;
    dy[3] = tr / sth;
    dy[5] = y[2] - tr * cos(theta) / sth;
    return EMG_OK;
}

emg_status emg_euler_rates(const emg_state *state, double rates[3], emg_error *err)
{
    emg_error_clear(err);
    double e[3];
    emg_euler_from_quat(state->q, e);
    double sth = sin(e[1]);
    if (!(fabs(sth) >= EMG_EULER_SIN_THETA_MIN))
        return emg_fail(err, EMG_ERR_SINGULAR, "theta",
                        "theta = %.17g rad: |sin(theta)| = %g is below %g, where Euler rates are undefined", e[1],
                        fabs(sth), EMG_EULER_SIN_THETA_MIN);
    const double *w = state->w_body;
    double cph = cos(e[2]), sph = sin(e[2]);
    double tr = w[0] * sph + w[1] * cph;
    rates[0] = tr / sth;
    rates[1] = w[0] * cph - w[1] * sph;
    rates[2] = w[2] - tr * cos(e[1]) / sth;
    return EMG_OK;
}
