/* emgyro/rk4.h: fixed-step classical fourth-order Runge-Kutta over the
 * quaternion form of the equations of motion.
 *
 * The torques are evaluated at each of the four stages. The quaternion is
 * integrated as a free 4-vector (the exact flow keeps its norm, RK4 changes
 * it by O(h^5) per step) and renormalized once at the end of every step:
 * a projection that keeps the fourth order and stops the norm drifting.
 */
#ifndef EMGYRO_RK4_H
#define EMGYRO_RK4_H

#include "emgyro/export.h"

#include "emgyro/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Advance `state` by one step h [s] (h > 0, finite). Returns
 * EMG_ERR_INVALID for a bad h, EMG_ERR_NONFINITE (field "state", message
 * naming the time) if the new state is not finite or the step blew up
 * (the kinetic energy rose more than 10 times what the model's torques can
 * give in one step: h beyond RK4's stability limit; not checked when the
 * model has a user perturbation), leaving `state` as it was before the
 * step; EMG_OK otherwise. */
EMG_API emg_status emg_rk4_step(const emg_model *model, emg_state *state, double h, emg_error *err);

/* Take `steps` steps of size h [s]. Stops at the first failing step, with
 * `state` at the last good step, and returns its status. */
EMG_API emg_status emg_rk4_integrate(const emg_model *model, emg_state *state, double h, long steps, emg_error *err);

#ifdef __cplusplus
}
#endif
#endif
