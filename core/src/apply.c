#include "emgyro/emgyro.h"

void emg_apply_coeffs_init(emg_apply_coeffs *out, const emg_model *model, int fixed_point, int weight_as_force)
{
    const emg_model_def *d = &model->def;
    const double ixx = fixed_point ? d->A : d->A - d->mass * d->com_offset * d->com_offset;
    out->newton_coeff = model->N * (d->C - ixx);
    for (int i = 0; i < 3; ++i) {
        out->newton_dir_world[i] = model->newtonian_dir_world[i];
        out->charge_field_world[i] = d->charge * model->field_world[i];
    }
    out->I1 = d->I1;
    out->I1_minus_I3 = d->I1 - d->I3;
    out->tau3 = d->tau3;
    out->charge_from_com = d->charge_offset - d->com_offset;
    out->weight_force = weight_as_force ? d->mass * d->gravity : 0.0;
}

void emg_apply_world(const emg_apply_coeffs *coeffs, const double axis_world[3], const double w_world[3],
                     const double v_cm_world[3], double force_world[3], double torque_cm_world[3])
{
    emg_apply_world_inline(coeffs, axis_world, w_world, v_cm_world, force_world, torque_cm_world);
}
