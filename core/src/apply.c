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

/* The forms of emgyro/apply.h, in one pass. */
void emg_apply_world(const emg_apply_coeffs *c, const double z[3], const double w[3], const double v[3],
                     double force_world[3], double torque_cm_world[3])
{
    const double *d = c->newton_dir_world, *qb = c->charge_field_world;
    const double dz = d[0] * z[0] + d[1] * z[1] + d[2] * z[2];
    const double wz = w[0] * z[0] + w[1] * z[1] + w[2] * z[2];
    const double a = c->newton_coeff * dz;              /* Newtonian: a (d x z) */
    const double b = c->I1_minus_I3 * wz + c->tau3;     /* dissipative: -I1 w + b z */
    const double r[3] = {c->charge_from_com * z[0], c->charge_from_com * z[1], c->charge_from_com * z[2]};
    const double vq[3] = {v[0] + w[1] * r[2] - w[2] * r[1], v[1] + w[2] * r[0] - w[0] * r[2],
                          v[2] + w[0] * r[1] - w[1] * r[0]};
    const double f[3] = {vq[1] * qb[2] - vq[2] * qb[1], vq[2] * qb[0] - vq[0] * qb[2], vq[0] * qb[1] - vq[1] * qb[0]};
    torque_cm_world[0] = a * (d[1] * z[2] - d[2] * z[1]) - c->I1 * w[0] + b * z[0] + (r[1] * f[2] - r[2] * f[1]);
    torque_cm_world[1] = a * (d[2] * z[0] - d[0] * z[2]) - c->I1 * w[1] + b * z[1] + (r[2] * f[0] - r[0] * f[2]);
    torque_cm_world[2] = a * (d[0] * z[1] - d[1] * z[0]) - c->I1 * w[2] + b * z[2] + (r[0] * f[1] - r[1] * f[0]);
    force_world[0] = f[0];
    force_world[1] = f[1];
    force_world[2] = f[2] - c->weight_force;
}
