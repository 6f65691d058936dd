/* emgyro/apply.h: the gyro's loads in the WORLD frame, as an engine adapter
 * applies them to a rigid body whose origin is its centre of mass G.
 *
 * The engine adapters (ODE, Bullet) call emg_apply_world once per gyro and
 * step with what the engine stores (the body's symmetry axis, angular and
 * linear velocity in world axes) and add the force at G and the couple it
 * returns. The body-frame forms of emgyro/torque.h and emgyro/free_body.h
 * are the independent truth this is tested against:
 * - Newtonian: N c x (I c), I = diag(Ixx, Ixx, Izz), is
 *   N (Izz - Ixx) (d . z)(d x z) in the world (d the unit vector towards
 *   the centre, z the body's symmetry axis);
 * - dissipative: (-I1 wx, -I1 wy, -I3 wz + tau3) in the body is
 *   -I1 w + ((I1 - I3)(w . z) + tau3) z in the world;
 * - Lorentz: F = Q (v_Q x B) at the charge r = (l - z_G) z from G, whose
 *   velocity is v_Q = v_G + w x r: the force F and the couple r x F;
 * - weight, when the engine's gravity does not apply it: -m g Z at G.
 * The user perturbation (a body-frame callback) is not included: an
 * adapter adds R emg_torque_perturb itself.
 */
#ifndef EMGYRO_APPLY_H
#define EMGYRO_APPLY_H

#include "emgyro/export.h"

#include "emgyro/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The constants of emg_apply_world for one gyro, folded once from its model
 * (emg_apply_coeffs_init): 12 doubles, to keep in a compact array apart
 * from an adapter's larger per-gyro record. */
typedef struct emg_apply_coeffs {
    double newton_coeff;          /* N m: N (Izz - Ixx), inertia about O (fixed point) or about G (free body) */
    double newton_dir_world[3];   /* unit vector towards the Newtonian centre, world */
    double I1;                    /* N m s: transverse damping */
    double I1_minus_I3;           /* N m s: I1 - I3 */
    double tau3;                  /* N m: constant axial torque */
    double charge_field_world[3]; /* C T: Q B, world */
    double charge_from_com;       /* m: l - z_G, the charge's position from G along the body z axis */
    double weight_force;          /* N: m g, added as -m g Z at G when the engine's gravity does not apply it, else 0 */
} emg_apply_coeffs;

/* Fold the constants of `model` (validated: emg_model_init) into `out`.
 * fixed_point = 1: the body turns about the fixed point O (ball joint), so
 * the Newtonian couple uses the inertia about O; 0: a free body, inertia
 * about G (A - m z_G^2, C). weight_as_force = 1: emg_apply_world adds the
 * weight -m g Z at G (the engine's gravity is off for the body); 0: the
 * engine's gravity applies it. */
EMG_API void emg_apply_coeffs_init(emg_apply_coeffs *out, const emg_model *model, int fixed_point, int weight_as_force);

/* The loads of one gyro at the body's state, world frame: axis_world the
 * body's symmetry axis (unit, the third column of body-to-world R),
 * w_world [rad/s] and v_cm_world [m/s, the velocity of G]. Writes
 * force_world [N] (Lorentz + weight if folded in), to apply at G, and
 * torque_cm_world [N m] (Newtonian + dissipative + the Lorentz force's
 * couple about G). Every term is computed (a term whose coefficients are 0
 * adds exactly 0); no check: non-finite input gives non-finite output. */
EMG_API void emg_apply_world(const emg_apply_coeffs *coeffs, const double axis_world[3], const double w_world[3],
                             const double v_cm_world[3], double force_world[3], double torque_cm_world[3]);

/* emg_apply_world inline, for an adapter's per-gyro loop (the one formula:
 * emg_apply_world is this function). Same arguments, units and outputs. */
static inline void emg_apply_world_inline(const emg_apply_coeffs *c, const double z[3], const double w[3],
                                          const double v[3], double force_world[3], double torque_cm_world[3])
{
    const double *d = c->newton_dir_world, *qb = c->charge_field_world;
    const double dz = d[0] * z[0] + d[1] * z[1] + d[2] * z[2];
    const double wz = w[0] * z[0] + w[1] * z[1] + w[2] * z[2];
    const double a = c->newton_coeff * dz;          /* Newtonian: a (d x z) */
    const double b = c->I1_minus_I3 * wz + c->tau3; /* dissipative: -I1 w + b z */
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

#ifdef __cplusplus
}
#endif
#endif
