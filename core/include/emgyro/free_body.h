/* emgyro/free_body.h: the gyro as a FREE rigid body (no fixed point): its
 * centre of mass translates and the body turns about the centre of mass,
 * under the same terms and parameters as the fixed-point model
 * (emgyro/model.h, emgyro/torque.h).
 *
 * The body is the one emg_model describes: symmetry axis body z, the
 * reference point O on it (where a fixed gyro's pivot would be), the centre
 * of mass G at (0, 0, z_G) = com_offset and the charge at (0, 0, l) =
 * charge_offset from O. Inertia about G (parallel axes):
 * A_cm = A - m z_G^2, C_cm = C. World frame Z up, SI units.
 *
 * The loads, and where each acts:
 * - weight: the force -m g Z at G (no torque about G);
 * - Lorentz: the force F = Q (v_Q x B) at the charge, v_Q = v_G + w x r
 *   the velocity of THAT point (r = its position from G), hence the torque
 *   r x F about G; it does no work (F . v_Q = 0);
 * - Newtonian second-order term: the couple N c x (I_cm c), c the unit
 *   vector towards the centre in body axes (a pure couple, no net force:
 *   the uniform part of the attraction is not modelled);
 * - damping and the constant axial torque: the couple
 *   (-I1 wx, -I1 wy, -I3 wz + tau3) in body axes;
 * - user perturbation: a couple, the callback called with an emg_state
 *   holding (t, q, w_body) of this body (its `out_body` is then the couple
 *   in body axes).
 * These are the forces the engine adapters apply to a free gyro body.
 *
 * Equations of motion (the centre of mass is the body origin):
 *   x' = v,  m v' = F,  q' = q * (0, w) / 2,  I_cm w' = M_G - w x (I_cm w).
 * Invariants: see emg_free_invariants.
 */
#ifndef EMGYRO_FREE_BODY_H
#define EMGYRO_FREE_BODY_H

#include "emgyro/export.h"

#include "emgyro/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The mutable state of a free gyro. */
typedef struct emg_free_state {
    double t;             /* s */
    double x_cm_world[3]; /* m: position of the centre of mass G, world */
    double v_cm_world[3]; /* m/s: velocity of G, world */
    double q[4];          /* unit quaternion (w, x, y, z), body to world (see rotation.h) */
    double w_body[3];     /* rad/s: angular velocity in body axes */
} emg_free_state;

/* Time derivative of an emg_free_state. */
typedef struct emg_free_rate {
    double dx_world[3]; /* m/s: = v_cm_world */
    double dv_world[3]; /* m/s^2: F / m, world */
    double dq[4];       /* 1/s: q * (0, w) / 2, of the quaternion as stored */
    double dw_body[3];  /* rad/s^2: I_cm^-1 (M_G - w x I_cm w), body */
} emg_free_rate;

/* The first integrals of the free motion and what they are worth. */
typedef struct emg_free_invariants {
    double energy;            /* J: m |v|^2 / 2 + (A_cm (wx^2 + wy^2) + C wz^2) / 2 + m g z_G,world
                               + (N/2) c . (I_cm c); constant without damping, tau3 or a perturbation */
    double axial_momentum;    /* kg m^2/s: C wz; constant without damping, tau3 or a perturbation (no
                               built-in torque about G has a body-z part) */
    double momentum_world[3]; /* kg m/s: m v + Q B x x_Q, x_Q the charge's world position; its rate is
                               exactly (0, 0, -m g) (the Lorentz force is Q d(x_Q)/dt x B), so its
                               horizontal part is constant (any damping; no perturbation force exists) */
} emg_free_invariants;

/* Principal moments of inertia about the centre of mass, body axes:
 * (A - m z_G^2, A - m z_G^2, C) [kg m^2] (positive for every valid model). */
EMG_API void emg_free_inertia_cm(const emg_model *model, double inertia_cm_body[3]);

/* The free state of a body whose point O is at origin_world [m, world]
 * moving with velocity v_origin_world [m/s, world] (zero for a gyro
 * turning about a fixed O), with the orientation, angular velocity and
 * time of `state`: x_G = O + R (0, 0, z_G), v_G = v_O + R (w x (0, 0, z_G)). */
EMG_API void emg_free_state_from_state(const emg_model *model, const emg_state *state, const double origin_world[3],
                                       const double v_origin_world[3], emg_free_state *out);

/* The position [m, world] of the body's point O (origin_world) and the
 * rotational part (t, q, w_body) of a free state as an emg_state
 * (state_out); either output may be NULL. */
EMG_API void emg_free_state_split(const emg_model *model, const emg_free_state *state, double origin_world[3],
                                  emg_state *state_out);

/* The loads of the terms `terms` (an OR of emg_term, torque.h) at `state`:
 * the total force force_world [N, world] (weight + Lorentz) and the total
 * torque about the centre of mass torque_cm_body [N m, body axes]. */
EMG_API void emg_free_loads(const emg_model *model, const emg_free_state *state, unsigned terms, double force_world[3],
                            double torque_cm_body[3]);

/* The time derivative of `state` with every term of the model. */
EMG_API void emg_free_rhs(const emg_model *model, const emg_free_state *state, emg_free_rate *rate_out);

/* Advance `state` by one classical RK4 step h [s] (h > 0, finite), the
 * loads evaluated at each of the four stages (at the stage times), the
 * quaternion renormalized once at the end of the step. Returns
 * EMG_ERR_INVALID (field "h") for a bad h, EMG_ERR_NONFINITE (field
 * "state", message naming the time) if the new state is not finite, leaving
 * `state` as it was; EMG_OK otherwise (`err` cleared). */
EMG_API emg_status emg_free_rk4_step(const emg_model *model, emg_free_state *state, double h, emg_error *err);

/* Take `steps` (>= 0) steps of size h [s]; t is set to t0 + i h after step
 * i (no accumulated round-off). Stops at the first failing step, with
 * `state` at the last good step, and returns its status. */
EMG_API emg_status emg_free_rk4_integrate(const emg_model *model, emg_free_state *state, double h, long steps,
                                          emg_error *err);

/* Evaluate the invariants at `state`. */
EMG_API void emg_free_invariants_eval(const emg_model *model, const emg_free_state *state, emg_free_invariants *out);

#ifdef __cplusplus
}
#endif
#endif
