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
