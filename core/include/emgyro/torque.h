/* emgyro/torque.h: the torques about the fixed point O (docs/physics.md section 2).
 *
 * Every function returns the torque in BODY axes, about O, in N m, as a
 * pure function of the model and the state (orientation, w_body, t). The
 * general vector forms are used: any field direction, any Newtonian
 * direction. emg_torque_paper_* give the paper's symmetric, vertical forms
 * (2.1), (2.2), (2.4) as an independent cross-check.
 */
#ifndef EMGYRO_TORQUE_H
#define EMGYRO_TORQUE_H

#include "emgyro/export.h"

#include "emgyro/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Bit mask selecting torque terms for emg_torque_terms. */
typedef enum emg_term {
    EMG_TERM_GRAVITY = 1u << 0,     /* weight: r_G x (-m g Z) */
    EMG_TERM_NEWTONIAN = 1u << 1,   /* gravity gradient: N c x (I c) */
    EMG_TERM_LORENTZ = 1u << 2,     /* r_Q x Q (v_Q x B) */
    EMG_TERM_DISSIPATIVE = 1u << 3, /* (-I1 wx, -I1 wy, -I3 wz + tau3) */
    EMG_TERM_PERTURB = 1u << 4,     /* the user callback, if any */
    EMG_TERM_ALL = 0x1fu            /* every term */
} emg_term;

/* Weight torque k (gamma2, -gamma1, 0), k = m g z_G [N m, body, about O]. */
EMG_API void emg_torque_gravity(const emg_model *model, const emg_state *state, double torque_body[3]);

/* Newtonian second-order torque N c x (I c), c the unit vector O -> centre
 * in body axes, I = diag(A, A, C) [N m, body, about O]. */
EMG_API void emg_torque_newtonian(const emg_model *model, const emg_state *state, double torque_body[3]);

/* Lorentz torque r_Q x F, F = Q (v_Q x B), v_Q = w x r_Q, r_Q = (0,0,l),
 * B the field in body axes [N m, body, about O]. Does no work: M . w = 0. */
EMG_API void emg_torque_lorentz(const emg_model *model, const emg_state *state, double torque_body[3]);

/* Linear dissipative torque with constant axial torque (paper 3.1):
 * (-I1 wx, -I1 wy, -I3 wz + tau3) [N m, body]. */
EMG_API void emg_torque_dissipative(const emg_model *model, const emg_state *state, double torque_body[3]);

/* The user perturbation alone (zero if model->def.perturb is NULL) [N m, body]. */
EMG_API void emg_torque_perturb(const emg_model *model, const emg_state *state, double torque_body[3]);

/* Sum of the terms selected by `terms` (an OR of emg_term) [N m, body, about O]. */
EMG_API void emg_torque_terms(const emg_model *model, const emg_state *state, unsigned terms, double torque_body[3]);

/* Sum of every term: emg_torque_terms(model, state, EMG_TERM_ALL, out). */
EMG_API void emg_torque_total(const emg_model *model, const emg_state *state, double torque_body[3]);

/* Lorentz force F = Q (v x B) [N, world] on the model's charge moving with
 * velocity v_world [m/s, world]: what an engine adapter applies at the
 * charge's world position. */
EMG_API void emg_lorentz_force_world(const emg_model *model, const double v_world[3], double force_world[3]);

/* The paper's forms, valid only for a vertical field B = (0,0,Bz) and a
 * Newtonian centre on the Z axis, in Euler angles theta, phi [rad]:
 * weight k sin(theta) (cos phi, -sin phi, 0) (2.1); Newtonian
 * (N/2)(C-A) sin(2 theta) (cos phi, -sin phi, 0) (2.2); Lorentz
 * Q Bz l^2 cos(theta) (wy, -wx, 0) (2.2). The Lorentz form returns
 * EMG_ERR_INVALID when the field is not along Z (emg_model_tilt has
 * EMG_TILT_FIELD), the Newtonian form when the centre is not on the Z axis
 * (EMG_TILT_NEWTONIAN) (torque_body is then left unwritten); the weight
 * form always returns EMG_OK. */
EMG_API emg_status emg_torque_paper_gravity(const emg_model *model, double theta, double phi, double torque_body[3]);
EMG_API emg_status emg_torque_paper_newtonian(const emg_model *model, double theta, double phi, double torque_body[3]);
EMG_API emg_status emg_torque_paper_lorentz(const emg_model *model, double theta, const double w_body[3],
                                            double torque_body[3]);

#ifdef __cplusplus
}
#endif
#endif
