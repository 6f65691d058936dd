/* emgyro/oracle.h: invariants and the exact nutation bounds and period
 * (docs/physics.md sections 4-5), computed from a state with no time stepping.
 *
 * Valid without dissipation or perturbation (I1 = I3 = tau3 = 0), for a
 * vertical field and a Newtonian centre on the Z axis (emg_model_tilt 0:
 * p_psi and the quartic need a common vertical axis). The energy and C wz are invariant
 * for any field direction.
 */
#ifndef EMGYRO_ORACLE_H
#define EMGYRO_ORACLE_H

#include "emgyro/export.h"

#include "emgyro/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* How far from the world vertical Z a field or a Newtonian direction may
 * be and still count as vertical: its horizontal part hypot(x, y) at most
 * this times |z| (a tilt of 1e-12 rad; 0 counts as vertical only when
 * exactly so). */
#define EMG_VERTICAL_TOL 1e-12

/* What breaks a model's symmetry about the world vertical Z (bits of
 * emg_model_tilt's result). */
typedef enum emg_tilt {
    EMG_TILT_FIELD = 1u << 0,    /* a Lorentz torque acts (charge != 0 and charge_offset != 0) and the field is
                                    not vertical */
    EMG_TILT_NEWTONIAN = 1u << 1 /* a Newtonian torque acts (N != 0) and its centre is not on the Z axis */
} emg_tilt;

/* The one test of "the field / the Newtonian centre along the vertical":
 * an OR of emg_tilt, 0 when neither breaks the symmetry about Z (then p_psi
 * is a first integral of the undamped motion, the nutation oracle and the
 * averaged predictor apply, and the paper's vertical torque forms hold).
 * A vector v is not vertical when hypot(v_x, v_y) > EMG_VERTICAL_TOL |v_z|
 * (a field with no Z part and any horizontal one is not). */
EMG_API unsigned emg_model_tilt(const emg_model *model);

/* The three first integrals of the undamped motion. */
typedef struct emg_invariants {
    double energy;         /* J: (A(wx^2+wy^2) + C wz^2)/2 + k cos th + (N/2)(C-A) c_z^2,
                               c_z the body-z component of the Newtonian direction
                               (= cos th for a centre on the Z axis) */
    double axial_momentum; /* kg m^2/s: C wz */
    double p_psi;          /* kg m^2/s: A (wx g1 + wy g2) + C wz g3 + (Q Bz l^2/2) sin^2 th,
                               gamma = Z in body axes, Bz the field's Z component */
} emg_invariants;

/* Which of the three invariants are first integrals of a model's motion,
 * and why not: each field is "" when conserved, else a sentence starting
 * "not conserved: " that names the cause and its value. The energy needs
 * no damping and no axial torque (I1 = I3 = tau3 = 0); C wz no axial
 * damping or torque (I3 = tau3 = 0); p_psi, the momentum about the
 * vertical, no damping and no tilt (emg_model_tilt 0); a user perturbation
 * conserves none of them. */
typedef struct emg_conservation {
    char energy[160];
    char axial_momentum[160];
    char p_psi[200];
} emg_conservation;

/* Fill `out` for `model` (its definition alone, no state). */
EMG_API void emg_conservation_eval(const emg_model *model, emg_conservation *out);

/* Evaluate the invariants at `state`. */
EMG_API void emg_invariants_eval(const emg_model *model, const emg_state *state, emg_invariants *out);

/* Kinetic energy of the rotation about O, (A (wx^2 + wy^2) + C wz^2) / 2 [J]. */
EMG_API double emg_kinetic_energy(const emg_model *model, const emg_state *state);

/* The largest kinetic energy [J] the model's torques allow a time
 * `elapsed` [s] (>= 0) after `state0`, with any damping and any field:
 * T0 + 2 Vmax + |tau3| elapsed (|wz0| + |tau3| elapsed / C), where the
 * potential of the weight and the Newtonian term stays within +-Vmax =
 * |k| + |N (C-A)|/2, the Lorentz torque does no work, the damping only
 * removes energy and |wz| grows at most at |tau3|/C. +INFINITY when the
 * model has a user perturbation (it can do any work). */
EMG_API double emg_kinetic_energy_bound(const emg_model *model, const emg_state *state0, double elapsed);

/* How far above emg_kinetic_energy_bound a state's kinetic energy must be
 * to count as blown up (an unstable step, not physics). */
#define EMG_BLOWUP_FACTOR 10.0

/* 1 if `state`'s kinetic energy exceeds EMG_BLOWUP_FACTOR times
 * emg_kinetic_energy_bound(model, state0, elapsed) plus a floor of
 * 1e-9 (A + C) J (so a gyro at rest does not trip on round-off), else 0
 * (also 0 with a user perturbation; a NaN energy gives 0: test finiteness
 * apart). The one blow-up test of the integrators and the runner. */
EMG_API int emg_kinetic_energy_blew_up(const emg_model *model, const emg_state *state0, double elapsed,
                                       const emg_state *state);

/* Exact nutation of the undamped motion from a state. */
typedef struct emg_nutation {
    double theta_min;             /* rad: smallest nutation angle reached */
    double theta_max;             /* rad: largest nutation angle reached */
    double u_min;                 /* cos(theta_max) */
    double u_max;                 /* cos(theta_min) */
    double period;                /* s: time from one theta_min to the next; 0 when theta is constant
                           (steady precession or a sleeping top: u_min = u_max) */
    double small_nutation_period; /* s: when theta is constant, the period of a small nutation
                                       about that state, the limit 2 pi A / sqrt(-q(u0)) (q = f divided
                                       by (u - u0)^2); 0 when theta moves (see period) */
    double poly[5];               /* s^-2: coefficients of f(u) / A^2 = sum poly[i] u^i = u'^2 (the quartic in
                           units of A, so its size does not depend on the body's) */
} emg_nutation;

/* Nutation bounds and period from the roots of the quartic
 * f(u) = 2A (1-u^2)(E' - k u - n u^2) - (p_psi - b u - m (1-u^2))^2
 * (u = cos theta, b = C wz, m = Q Bz l^2/2, n = N (C-A)/2, E' = E - b^2/2C)
 * around u0 = cos(theta(0)). When the state is a turning point
 * (theta' = 0) the known root u0 is divided out before solving. Within 0.01
 * of a pole (1 -+ u < 0.01 at the start or a bound) the quartic is solved
 * again in v = sin^2(theta/2) (near theta = 0) or cos^2(theta/2) (near pi),
 * whose digits do not run out there (u does: 1 - u = theta^2/2 is below its
 * rounding for theta < 1e-8). The period
 * T = 2A \int du / sqrt(f) is evaluated with the substitution
 * u = mid + half sin(s), whose integrand is smooth and periodic, by the
 * trapezoid rule to full precision. Everything is computed in units of A
 * (f / A^2), so a body scaled in size (A, C, mass and charge times any
 * factor from 1e-300 to 1e300) gives the same bounds and period.
 * Returns EMG_ERR_INVALID (field names the cause) when the model has
 * damping, a perturbation, or a tilt (emg_model_tilt: a field or a
 * Newtonian centre off the vertical);
 * EMG_ERR_SINGULAR when the bounds cannot be bracketed, when the bounds
 * found are not ordered, do not hold theta0 or are not where the motion
 * stops (f > 0 just outside one: checked rather than returned; seen only
 * for states at rounding's edge, e.g. C/A = 1e-115 at a pole), or there is
 * no period to give (f vanishes: e.g. no torque and no transverse spin);
 * EMG_OK with period 0 and small_nutation_period > 0 when theta is
 * constant (e.g. a sleeping top at theta = 0); EMG_ERR_NONFINITE
 * when the quartic's coefficients overflow (an absurdly large state);
 * EMG_OK otherwise. */
EMG_API emg_status emg_nutation_eval(const emg_model *model, const emg_state *state, emg_nutation *out, emg_error *err);

#ifdef __cplusplus
}
#endif
#endif
