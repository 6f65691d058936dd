/* emgyro/accurate.h: the engine-neutral part of the accurate mode
 * (docs/accurate-mode.md), shared by every engine adapter.
 *
 * In accurate mode an adapter corrects each engine step of a gyro by defect
 * correction: with x_n the gyro's state before the step,
 *     x_{n+1} = engine(x_n) + (core(x_n) - engine_free(x_n)),
 * where engine(x_n) is the engine's step of the whole world (contacts and
 * other joints included), engine_free(x_n) the engine's step of the gyro
 * alone (same forces, its own joint, no contacts) and core(x_n) the core's
 * RK4 over the same step with substeps (emg_accurate_advance). An isolated
 * gyro then follows the core's integrator; a gyro in contact keeps the
 * engine's contact response plus the accurate free flow. The "+" is a sum
 * for vectors (emg_accurate_correct_vec3) and a composition on the rotation
 * group for the orientation (emg_accurate_correct_quat).
 *
 * Substeps: n = ceil(h rate / max_angle_per_substep), clamped to
 * [min_substeps, max_substeps], where `rate` (emg_accurate_rate) bounds the
 * fastest angular frequency of the gyro's motion. RK4's error per substep
 * scales as (h rate / n)^5: halving max_angle_per_substep divides the error
 * by 16 and doubles the cost. The cost of one corrected step is n RK4 steps
 * (about 250 ns each, benchmarks/) plus the adapter's free step.
 */
#ifndef EMGYRO_ACCURATE_H
#define EMGYRO_ACCURATE_H

#include "emgyro/export.h"

#include "emgyro/free_body.h"
#include "emgyro/model.h"
#include "emgyro/tolerance.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Default rotation per substep [rad]: at 60 Hz it gives 1e-6 rad of axis
 * error on paper-fig3 over 300 s (docs/accurate-mode.md has the table). */
#define EMG_ACCURATE_DEFAULT_MAX_ANGLE 0.08
/* Default largest number of substeps per engine step. */
#define EMG_ACCURATE_DEFAULT_MAX_SUBSTEPS 4096

/* How finely the core integrates one engine step. Fill from
 * emg_accurate_settings_default(). */
typedef struct emg_accurate_settings {
    double max_angle_per_substep; /* rad, > 0 and finite: the largest h_sub * rate allowed (default 0.08) */
    int min_substeps;             /* >= 1 (default 1) */
    int max_substeps;             /* >= min_substeps, <= 1000000 (default 4096): caps the cost when |w| is huge */
} emg_accurate_settings;

/* Defaults: max_angle_per_substep = EMG_ACCURATE_DEFAULT_MAX_ANGLE,
 * min_substeps = 1, max_substeps = EMG_ACCURATE_DEFAULT_MAX_SUBSTEPS. */
EMG_API emg_accurate_settings emg_accurate_settings_default(void);

/* Check `settings` (NULL is refused, field "settings"). Returns EMG_OK or
 * EMG_ERR_INVALID naming the field ("max_angle_per_substep",
 * "min_substeps", "max_substeps"), its value and the allowed range. */
EMG_API emg_status emg_accurate_settings_validate(const emg_accurate_settings *settings, emg_error *err);

/* A bound [rad/s] on the fastest angular frequency of the gyro's motion at
 * the body angular velocity w_body [rad/s, body axes]:
 * max(1, C/A) |w| (spin and nutation) + sqrt((|k| + |N (C - A)|) / A)
 * (weight and Newtonian oscillation) + |Q B l^2| / A (Lorentz) + I1/A +
 * I3/C (damping). A user perturbation is not counted. */
EMG_API double emg_accurate_rate(const emg_model *model, const double w_body[3]);

/* Substeps for one engine step of h [s] (> 0) from `settings` (validated)
 * at w_body [rad/s, body]: ceil(h rate / max_angle_per_substep) clamped to
 * [min_substeps, max_substeps] (max_substeps also for a non-finite rate). */
EMG_API int emg_accurate_substeps(const emg_accurate_settings *settings, const emg_model *model, const double w_body[3],
                                  double h);

/* core(x_n): advance `state` (about the fixed point O) by h [s] with
 * emg_accurate_substeps RK4 steps of h / n each; state->t ends at exactly
 * t + h. *substeps_out (may be NULL) receives n. Returns EMG_OK, or the
 * RK4 step's failure (EMG_ERR_INVALID for a bad h, EMG_ERR_NONFINITE),
 * `state` then unchanged. */
EMG_API emg_status emg_accurate_advance(const emg_model *model, const emg_accurate_settings *settings, emg_state *state,
                                        double h, int *substeps_out, emg_error *err);

/* core(x_n) for a free gyro (emgyro/free_body.h): advance `state` by h [s]
 * with n RK4 steps (emg_free_rk4_step) of h / n, n from
 * emg_accurate_substeps with the rate scaled by max(1, A / A_cm) (the
 * nutation of a free body is C wz / A_cm), state->t ending at t + h.
 * Returns as emg_accurate_advance. */
EMG_API emg_status emg_accurate_advance_free(const emg_model *model, const emg_accurate_settings *settings,
                                             emg_free_state *state, double h, int *substeps_out, emg_error *err);

/* Loads the engine's contact solve (or any joint the core does not model)
 * put on the gyro over one step, held constant over it in the world frame:
 * the sum of the contact forces force_world [N] and their torque
 * torque_world [N m], about the fixed point O for a fixed gyro, about the
 * centre of mass for a free one (what ODE's joint feedback and Bullet's
 * applied impulses divided by h give). Constant in the world frame is
 * right for a contact at a point that stays put over the step (a tip on a
 * floor, a rim on a box): the body spins under it. */
typedef struct emg_accurate_load {
    double force_world[3];  /* N, world (unused for a fixed gyro: the pivot takes it) */
    double torque_world[3]; /* N m, world: about O (fixed gyro) or the centre of mass (free gyro) */
} emg_accurate_load;

/* emg_accurate_advance with `load` (NULL, or all zero: exactly
 * emg_accurate_advance) added to the model's torques at every RK4 stage:
 * w' gains I^-1 R^T torque_world. Same substeps and returns. */
EMG_API emg_status emg_accurate_advance_loaded(const emg_model *model, const emg_accurate_settings *settings,
                                               emg_state *state, double h, const emg_accurate_load *load,
                                               int *substeps_out, emg_error *err);

/* emg_accurate_advance_free with `load` (NULL or zero: exactly
 * emg_accurate_advance_free) added at every stage: v' gains force / m,
 * w' gains I_cm^-1 R^T torque_world. Same substeps and returns. */
EMG_API emg_status emg_accurate_advance_free_loaded(const emg_model *model, const emg_accurate_settings *settings,
                                                    emg_free_state *state, double h, const emg_accurate_load *load,
                                                    int *substeps_out, emg_error *err);

/* The orientation correction on the rotation group: q_out =
 * (q_core q_free^-1) q_engine, normalized (unit quaternions, body to world,
 * (w, x, y, z)). When q_engine = q_free it is q_core up to rounding; the
 * rotation from the free step to the core's is applied, in the world frame,
 * on top of what the engine did. q_out may alias no input. */
EMG_API void emg_accurate_correct_quat(const double q_engine[4], const double q_free[4], const double q_core[4],
                                       double q_out[4]);

/* out = engine + (core - free), component by component (a position,
 * velocity or angular velocity, all in the same frame). out may alias engine. */
EMG_API void emg_accurate_correct_vec3(const double engine[3], const double free_step[3], const double core[3],
                                       double out[3]);

/* A body's pose as the accurate mode corrects it, engine-neutral (world
 * frame): what an adapter converts its engine's body to and from. */
typedef struct emg_accurate_pose {
    double q[4];    /* body to world, unit (w, x, y, z) */
    double R[3][3]; /* body to world, R[row][column]: the engine's own matrix of q, read only through an
                       emg_accurate_rotation (unused, may be anything, with the core's quaternion arithmetic) */
    double w[3];    /* rad/s, world: angular velocity */
    double x_cm[3]; /* m, world: the centre of mass */
    double v_cm[3]; /* m/s, world: the centre of mass's velocity */
} emg_accurate_pose;

/* How an engine turns vectors between a pose's body axes and the world, and
 * sets a pose's rotation from a quaternion, in its own arithmetic (so its
 * corrected states stay what its adapter computed before, bit for bit). A
 * NULL emg_accurate_rotation everywhere below is the core's quaternion
 * arithmetic: emg_quat_rotate / emg_quat_rotate_inv by pose->q, and `set`
 * copies q. All three members are required in a non-NULL one. */
typedef struct emg_accurate_rotation {
    void (*to_world)(const emg_accurate_pose *pose, const double v_body[3], double v_world[3]);
    void (*to_body)(const emg_accurate_pose *pose, const double v_world[3], double v_body[3]);
    void (*set)(emg_accurate_pose *pose, const double q[4]); /* pose->q (and R) from the unit quaternion q */
} emg_accurate_rotation;

/* The load of the engine's contacts (and any joint the core does not model)
 * over one step of h [s] (> 0) from its effect on the velocities: with
 * engine = engine(x_n) and free_step = engine_free(x_n),
 * F = m (v_eng - v_free) / h (zero for a fixed gyro: `fixed` 1) and
 * T = R I R^T (w_eng - w_free) / h, I = diag(A, A, C) about O (fixed) or
 * emg_free_inertia_cm (free), R the rotation of `before` (x_n). A
 * difference at round-off (every |component| of w_eng - w_free within
 * EMG_LOAD_ROUNDOFF |w_free|, and the same for v) is no contact: *load
 * all zero. Returns 1 if *load is not zero, else 0. */
EMG_API int emg_accurate_contact_load(const emg_model *model, int fixed, const emg_accurate_rotation *rotation,
                                      const emg_accurate_pose *before, const emg_accurate_pose *engine,
                                      const emg_accurate_pose *free_step, double h, emg_accurate_load *load);

/* core(x_n) as a pose: from `before` (x_n) at time t [s], the gyro's
 * w_body = R^T w, then emg_accurate_advance_loaded about the fixed point
 * (fixed_point_world [m, world] non-NULL) or emg_accurate_advance_free_loaded
 * (NULL: a free gyro, from x_cm, v_cm) under `load` (NULL: none) over h [s];
 * *core gets the new rotation (rotation->set), w = R w_body and, for a fixed
 * gyro, x_cm = O + R (0, 0, z_G) and v_cm = w x R (0, 0, z_G): the arm
 * through O. *substeps_out (may be NULL) receives n. Returns as
 * emg_accurate_advance; on a failure *core is unchanged. `before` and
 * `core` may not alias. */
EMG_API emg_status emg_accurate_step(const emg_model *model, const emg_accurate_settings *settings,
                                     const emg_accurate_rotation *rotation, const double *fixed_point_world,
                                     const emg_accurate_pose *before, double t, double h, const emg_accurate_load *load,
                                     emg_accurate_pose *core, int *substeps_out, emg_error *err);

/* The correction of one step: *out = engine + (core - free_step), the
 * rotation by emg_accurate_correct_quat (then rotation->set), w, x_cm and
 * v_cm by emg_accurate_correct_vec3. engine and free_step both NULL: the
 * engine did what the free step would, *out = *core. Returns 1 if *out is
 * finite (q, w, x_cm, v_cm, and R with a non-NULL rotation), else 0. out
 * may alias no input. */
EMG_API int emg_accurate_correct(const emg_accurate_rotation *rotation, const emg_accurate_pose *engine,
                                 const emg_accurate_pose *free_step, const emg_accurate_pose *core,
                                 emg_accurate_pose *out);

#ifdef __cplusplus
}
#endif
#endif
