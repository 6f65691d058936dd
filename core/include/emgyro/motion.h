/* emgyro/motion.h: the equations of motion (docs/physics.md section 3).
 *
 * Quaternion form (singularity-free; used by the integrators):
 *   q' = q * (0, w) / 2,   I w' = M - w x (I w),   I = diag(A, A, C) about O.
 * Euler-angle form (paper 2.4), y = (wx, wy, wz, psi, theta, phi):
 *   A wx' + (C-A) wy wz = Mx,  A wy' - (C-A) wx wz = My,  C wz' = Mz,
 *   theta' = wx cos phi - wy sin phi,
 *   psi'   = (wx sin phi + wy cos phi) / sin theta,
 *   phi'   = wz - (wx sin phi + wy cos phi) cot theta.
 */
#ifndef EMGYRO_MOTION_H
#define EMGYRO_MOTION_H

#include "emgyro/export.h"

#include "emgyro/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The Euler form refuses |sin(theta)| below this threshold. */
#define EMG_EULER_SIN_THETA_MIN 1e-6

/* Time derivative of the state in quaternion form: dq_dt[4] (of the
 * quaternion as stored, not renormalized) and dw_body_dt[3] [rad/s^2, body],
 * with every torque term of the model evaluated at `state`. */
EMG_API void emg_motion_rhs_quat(const emg_model *model, const emg_state *state, double dq_dt[4], double dw_body_dt[3]);

/* Euler's equations alone: dw_body_dt = I^-1 (torque_body - w x I w). */
EMG_API void emg_motion_euler_equations(const emg_model *model, const double w_body[3], const double torque_body[3],
                                        double dw_body_dt[3]);

/* Time derivative in the paper's Euler-angle form at time t [s],
 * y = (wx, wy, wz [rad/s, body], psi, theta, phi [rad]); writes dy_dt[6].
 * Returns EMG_ERR_SINGULAR (field "theta") when |sin(theta)| <
 * EMG_EULER_SIN_THETA_MIN, without writing dy_dt; EMG_OK otherwise. */
EMG_API emg_status emg_motion_rhs_euler(const emg_model *model, double t, const double y[6], double dy_dt[6],
                                        emg_error *err);

/* Euler angle rates (psi', theta', phi') [rad/s] of a state. Returns
 * EMG_ERR_SINGULAR when |sin(theta)| < EMG_EULER_SIN_THETA_MIN. */
EMG_API emg_status emg_euler_rates(const emg_state *state, double rates_out[3], emg_error *err);

#ifdef __cplusplus
}
#endif
#endif
