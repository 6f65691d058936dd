#include <math.h>
#include "emgyro/emgyro.h"
#include "kernel.h"

void emg_torque_gravity(const emg_model *model, const emg_state *state, double out[3])
{
    /* r_G x F, r_G = (0,0,z_G), F = -m g gamma  =>  k (g2, -g1, 0) */
    double gamma[3];
    emg_state_gamma(state, gamma);
    out[0] = model->k * gamma[1];
    out[1] = -model->k * gamma[0];
    out[2] = 0.0;
}

void emg_torque_newtonian(const emg_model *model, const emg_state *state, double out[3])
{
    double c[3], ic[3];
    emg_quat_rotate_inv(state->q, model->newtonian_dir_world, c);
    for (int i = 0; i < 3; ++i) ic[i] = model->inertia_body[i] * c[i];
    emg_vec3_cross(c, ic, out);
    for (int i = 0; i < 3; ++i) out[i] *= model->N;
}

void emg_torque_lorentz(const emg_model *model, const emg_state *state, double out[3])
{
    double b_body[3], v[3], f[3];
    emg_quat_rotate_inv(state->q, model->field_world, b_body);
    emg_vec3_cross(state->w_body, model->charge_pos_body, v);
    emg_vec3_cross(v, b_body, f);
    for (int i = 0; i < 3; ++i) f[i] *= model->def.charge;
    emg_vec3_cross(model->charge_pos_body, f, out);
}

void emg_torque_dissipative(const emg_model *model, const emg_state *state, double out[3])
{
    out[0] = -model->def.I1 * state->w_body[0];
    out[1] = -model->def.I1 * state->w_body[1];
    out[2] = -model->def.I3 * state->w_body[2] + model->def.tau3;
}

void emg_torque_perturb(const emg_model *model, const emg_state *state, double out[3])
{
    out[0] = out[1] = out[2] = 0.0;
    if (model->def.perturb) model->def.perturb(model, state, out, model->def.perturb_ctx);
}

/* The sum, in one pass (kernel.h); the functions above, each with its own
 * rotation, are the independent vector forms it is tested against. */
void emg_torque_terms(const emg_model *model, const emg_state *state, unsigned terms, double out[3])
{
    kernel_torque_terms(model, state, terms, out);
}

void emg_torque_total(const emg_model *model, const emg_state *state, double out[3])
{
    kernel_torque_terms(model, state, EMG_TERM_ALL, out);
}

void emg_lorentz_force_world(const emg_model *model, const double v_world[3], double force_world[3])
{
    emg_vec3_cross(v_world, model->field_world, force_world);
    for (int i = 0; i < 3; ++i) force_world[i] *= model->def.charge;
}

emg_status emg_torque_paper_gravity(const emg_model *model, double theta, double phi, double out[3])
{
    out[0] = model->k * sin(theta) * cos(phi);
    out[1] = -model->k * sin(theta) * sin(phi);
    out[2] = 0.0;
    return EMG_OK;
}

emg_status emg_torque_paper_newtonian(const emg_model *model, double theta, double phi, double out[3])
{
    if (emg_model_tilt(model) & EMG_TILT_NEWTONIAN) return EMG_ERR_INVALID;
    double a = 0.5 * model->N * (model->def.C - model->def.A) * sin(2.0 * theta);
    out[0] = a * cos(phi);
    out[1] = -a * sin(phi);
    out[2] = 0.0;
    return EMG_OK;
}

emg_status emg_torque_paper_lorentz(const emg_model *model, double theta, const double w_body[3], double out[3])
{
    if (emg_model_tilt(model) & EMG_TILT_FIELD) return EMG_ERR_INVALID;
    double l = model->def.charge_offset;
    double a = model->def.charge * model->field_world[2] * l * l * cos(theta);
    out[0] = a * w_body[1];
    out[1] = -a * w_body[0];
    out[2] = 0.0;
    return EMG_OK;
}
