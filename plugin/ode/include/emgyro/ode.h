/* emgyro/ode.h: the ODE adapter. Adds the electromagnetic gyro's forces and
 * torques (docs/physics.md sections 2 and 7) to bodies of an existing ODE world.
 *
 * Order of creation and destruction: dInitODE2, the world, the set
 * (emg_ode_gyros_create), the bodies, attach; at the end the set may be
 * destroyed before or after the world and its bodies: emg_ode_gyros_destroy
 * touches none of the caller's ODE objects (it does not restore gravity
 * modes: detach does). A set with gyros in accurate mode owns a private ODE
 * world, so destroy it (or disable the accurate mode) before dCloseODE.
 *
 * In a few lines:
 *
 *     emg_ode_gyros *gyros;
 *     emg_ode_gyros_create(world, &gyros, &err);          // once per world
 *     emg_ode_attach_def def = emg_ode_attach_def_default();
 *     def.model = &model; def.body = body;                 // per gyro body
 *     def.fixed = 1; memcpy(def.fixed_point_world, O, sizeof O);
 *     emg_ode_attach(gyros, &def, &index, &err);
 *     for (;;) {                                            // each step
 *         emg_ode_apply(gyros, t, &err);                   // BEFORE the step
 *         dWorldStep(world, h);                            // or dWorldQuickStep
 *         t += h;
 *     }
 *     emg_ode_gyros_destroy(gyros);                        // any time after the last step
 *
 * Accurate mode (docs/accurate-mode.md): emg_ode_accurate_enable(gyros, index,
 * NULL, &err) per gyro, then each step emg_ode_step(gyros, t, h,
 * EMG_ODE_STEPPER_WORLD, &err) (or apply, dWorldStep, emg_ode_accurate_finish).
 *
 * How each term acts (ODE clears its force accumulators after every step,
 * so emg_ode_apply must be called before EVERY step):
 * - weight: by the world's gravity (EMG_ODE_WEIGHT_WORLD_GRAVITY, the world's
 *   gravity must be (0, 0, -g) for the model's g), or, when gyros in one
 *   world have different g, as a force -m g Z at the centre of mass with the
 *   body taken out of the world's gravity (EMG_ODE_WEIGHT_FORCE);
 * - Lorentz: the force Q (v x B) at the charge's world position p + r,
 *   r = (l - z_G) times the body z axis, with v = v_body + w x r computed
 *   from the body's linear and angular velocity (the value dBodyGetPointVel
 *   gives), added by dBodyAddForceAtPos;
 * - Newtonian second-order term, dissipative torque, user perturbation:
 *   couples (dBodyAddTorque); a couple is the same about every point.
 *
 * What ODE needs: double precision (emg_ode_check_build), the body origin at
 * its centre of mass with the inertia about it (A_cm = A - m z_G^2, C_cm = C,
 * symmetry axis = body z), gyroscopic mode on (dBodySetGyroscopicMode), and,
 * for a gyro with a fixed point, a ball joint to the static world at O
 * (emg_ode_build_gyro makes all of this from a model and a state).
 *
 * ODE initialization: this adapter never calls dInitODE2 or dCloseODE. The
 * caller initializes ODE (dInitODE2(0), and dAllocateODEDataForThread in
 * each thread that collides) before any emg_ode_* call and closes it after
 * destroying every set, body and world.
 *
 * Any number of sets (one per world is usual), any number of gyros per
 * set; attach and detach cost O(1) amortised; nothing is allocated in
 * emg_ode_apply or emg_ode_read. One process-wide table, guarded by a lock
 * that attach, detach and destroy take (apply never does), maps each
 * attached body to its set, so a body is in at most one set. A set is not
 * thread-safe; different sets on different worlds may be used from
 * different threads as far as ODE allows.
 *
 * Checks: emg_ode_apply checks, per gyro and step, what costs a few reads
 * (finite pose and velocity, the gravity mode the weight mode needs, the
 * world's gravity in WORLD_GRAVITY mode). What costs more is in
 * emg_ode_validate, to call after changing a body: its mass and inertia
 * against the model (dBodySetMass after attach), gyroscopic mode, world,
 * and the accurate mode's joints and copied parameters.
 */
#ifndef EMGYRO_ODE_H
#define EMGYRO_ODE_H

#include "emgyro/export.h"

#include <ode/ode.h>
#include "emgyro/accurate.h"
#include "emgyro/averaged.h"
#include "emgyro/body.h"
#include "emgyro/model.h"
#include "emgyro/oracle.h"
#include "emgyro/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A set of gyros attached to bodies of one ODE world. Opaque; owns copies
 * of the attached models, never the ODE objects. */
typedef struct emg_ode_gyros emg_ode_gyros;

/* How a gyro's weight reaches the body. */
typedef enum emg_ode_weight {
    EMG_ODE_WEIGHT_WORLD_GRAVITY = 0, /* ODE's world gravity applies it inside the step; attach and apply
                                         refuse a world gravity other than (0, 0, -g) (relative 1e-12) or a
                                         body with gravity mode off */
    EMG_ODE_WEIGHT_FORCE = 1          /* attach turns the body's gravity mode off (detach restores it) and
                                         apply adds -m g Z [N, world] at the centre of mass: any world gravity */
} emg_ode_weight;

/* What to attach: fill from emg_ode_attach_def_default(). */
typedef struct emg_ode_attach_def {
    const emg_model *model;      /* required: validated model, copied at attach (perturb_ctx is not copied:
                                      it must outlive the attachment) */
    dBodyID body;                /* required: the body; not owned, must outlive the attachment. Its mass
                                      must be the model's: mass m, centre of mass at the body origin,
                                      inertia diag(A - m z_G^2, A - m z_G^2, C) in body axes (relative 1e-9) */
    int fixed;                   /* 1: the body turns about the fixed point O (a joint, e.g. from
                                      emg_ode_build_gyro, holds it there); 0: a free body */
    double fixed_point_world[3]; /* m, world: O, when fixed = 1 (ignored otherwise) */
    emg_ode_weight weight;       /* how the weight acts (default EMG_ODE_WEIGHT_WORLD_GRAVITY) */
    int cookie;                  /* set by emg_ode_attach_def_default(); attach refuses a def without it
                                      (field "def"), so a zeroed struct never silently means "free body" */
} emg_ode_attach_def;

/* Parameters for emg_ode_build_gyro: fill from emg_ode_build_def_default(). */
typedef struct emg_ode_build_def {
    const emg_model *model;      /* required: validated model (not retained) */
    emg_state state0;            /* initial orientation (body to world) and w_body [rad/s, body] about O */
    double fixed_point_world[3]; /* m, world: the fixed point O (for a free body: where O starts) */
    int fixed;                   /* 1 (default): ball joint to the static world at O; 0: free body */
    double joint_erp;            /* the ball joint's own ERP, in [0, 1] (default 0.2) */
    double joint_cfm;            /* the ball joint's own CFM, >= 0 (default 1e-10) */
    int cookie;                  /* set by emg_ode_build_def_default(); the builder refuses a def without it
                                      (field "def") */
} emg_ode_build_def;

/* What emg_ode_read reports for one gyro, in the core's conventions. */
typedef struct emg_ode_reading {
    emg_state state;           /* t as given, body-to-world quaternion, w_body = R^T w_world [rad/s] */
    double euler[3];           /* rad: z-x-z (psi, theta, phi) of state.q (emg_euler_from_quat) */
    emg_invariants invariants; /* energy, C wz, p_psi of `state` about O (emg_invariants_eval) */
    double point_o_world[3];   /* m, world: where the body's point O is now (centre of mass - R (0,0,z_G)) */
    double joint_drift;        /* m: |point_o_world - fixed_point_world| for a fixed gyro, 0 for a free one */
} emg_ode_reading;

/* Defaults: model and body NULL, fixed = 1 at the origin, weight by world gravity. */
EMG_API emg_ode_attach_def emg_ode_attach_def_default(void);

/* Defaults: model NULL, identity orientation, w_body = 0, t = 0, O at the
 * origin, fixed = 1, joint_erp = 0.2, joint_cfm = 1e-10. */
EMG_API emg_ode_build_def emg_ode_build_def_default(void);

/* Check that the linked ODE is built in double precision
 * (dCheckConfiguration("ODE_double_precision")). Returns EMG_OK, or
 * EMG_ERR_UNSUPPORTED (field "ode") naming ODE's configuration string.
 * emg_ode_gyros_create, emg_ode_attach, emg_ode_build_gyro and
 * emg_ode_model_def_from_body call it. */
EMG_API emg_status emg_ode_check_build(emg_error *err);

/* Create an empty set for `world` (not owned). Allocates; *set_out is NULL
 * on failure. Returns EMG_OK, EMG_ERR_INVALID (NULL world or set_out),
 * EMG_ERR_UNSUPPORTED (single-precision ODE) or EMG_ERR_NOMEM. */
EMG_API emg_status emg_ode_gyros_create(dWorldID world, emg_ode_gyros **set_out, emg_error *err);

/* Free the set and forget its gyros. Touches none of the caller's ODE
 * objects, so it may come after dWorldDestroy (gravity modes turned off by
 * EMG_ODE_WEIGHT_FORCE are NOT restored: detach first to restore them);
 * destroys the set's private accurate-mode world if it has one (so, then,
 * before dCloseODE). Accepts NULL. */
EMG_API void emg_ode_gyros_destroy(emg_ode_gyros *set);

/* Attach a gyro: copies def->model and remembers def->body. *index_out (may
 * be NULL) receives the gyro's index in the set, stable until it is
 * detached and never issued again: slot | generation << 24, the slot's
 * generation 0 at its first use (a fresh set's indices are 0, 1, 2, ...)
 * and one more at each detach; a slot past generation 127 is retired.
 * Every function taking an index refuses a detached, never issued or out of
 * range one (EMG_ERR_INVALID, field "index"). Allocates only when the
 * set grows. Refuses with EMG_ERR_INVALID and `field` naming the cause: NULL
 * set/def/model/body ("body"), a def not made by emg_ode_attach_def_default
 * ("def"), a model that fails emg_model_validate ("model.<field>"), a body
 * already in this set or in another set ("body"), a body whose mass does not
 * match the model ("body.mass", "body.inertia", "body.com"), gyroscopic mode
 * off ("body.gyroscopic_mode"), a non-finite fixed point, an unknown weight
 * mode, or a world gravity other than (0,0,-g) in WORLD_GRAVITY mode
 * ("world.gravity"); EMG_ERR_UNSUPPORTED for single-precision ODE;
 * EMG_ERR_NOMEM (also past 2^24 slots). Nothing changes on failure. */
EMG_API emg_status emg_ode_attach(emg_ode_gyros *set, const emg_ode_attach_def *def, int *index_out, emg_error *err);

/* Detach gyro `index` (restores the body's gravity mode in FORCE mode);
 * the index is invalid from then on (the slot's next gyro has another).
 * Returns EMG_ERR_INVALID for an index that is not attached. */
EMG_API emg_status emg_ode_detach(emg_ode_gyros *set, int index, emg_error *err);

/* Number of gyros attached now. */
EMG_API int emg_ode_gyro_count(const emg_ode_gyros *set);

/* Add, for the coming step, every attached gyro's forces and couples to its
 * body's accumulators, evaluated at the bodies' current poses and
 * velocities and at time t [s] (passed to the perturbation callback). Call
 * once before every dWorldStep / dWorldQuickStep. No allocation. A
 * disabled body (dBodyDisable, auto-disable) gets nothing: ODE does not
 * step it and keeps its accumulators, so a load added would act all at once
 * when it wakes. All or nothing: on a failure every accumulator is left
 * exactly as it was.
 * EMG_ERR_NONFINITE (field
 * "gyros[i]", i the index) if a body's pose or velocity is not finite,
 * EMG_ERR_INVALID ("world.gravity" / "body.gravity_mode") if the world's
 * gravity or a body's gravity mode no longer match a WORLD_GRAVITY gyro,
 * or a FORCE gyro's body has its gravity mode on again (its weight would be
 * applied twice), or a non-finite t. These checks cost a few ns per gyro;
 * emg_ode_validate has the rest. Saves the state of accurate gyros (x_n)
 * for emg_ode_accurate_finish. Then adds the loads of the bodies attached
 * by emg_ode_attach_body; a body whose pose is refused by emg_body_loads_all
 * fails the whole apply (field "bodies[i].pose.<field>", every accumulator
 * put back). */
EMG_API emg_status emg_ode_apply(emg_ode_gyros *set, double t, emg_error *err);

/* Check every gyro of the set against what attach checked and its body may
 * have changed since: EMG_ERR_INVALID with field "gyros[i].body.mass" /
 * ".body.inertia" / ".body.com" (dBodySetMass after attach),
 * "gyros[i].body.gyroscopic_mode", "gyros[i].body.gravity_mode" (FORCE
 * mode with the gravity mode on again: weight applied twice; WORLD_GRAVITY
 * with it off), "world.gravity", "gyros[i].body" (another world, or an
 * accurate gyro whose mass or modes changed after enable);
 * EMG_ERR_UNSUPPORTED "gyros[i].body.joints" (an accurate gyro with a joint
 * the mode cannot handle) or what emg_ode_accurate_enable refuses, set
 * after enable ("gyros[i].body.angular_damping", ...). Costs about one dBodyGetMass and a few reads
 * per gyro: call it after changing bodies, or once per frame in a debug
 * build, not necessarily every step. Then every body of emg_ode_attach_body:
 * "bodies[i].ode_body" (another world, or kinematic now),
 * "bodies[i].ode_body.gyroscopic_mode", and its engine-known fields as
 * attach checks them ("bodies[i].body.mass", ".body.principal_moments",
 * ".body.gravity_world", ...: dBodySetMass, dBodySetGravityMode or
 * dWorldSetGravity after attach). EMG_OK when every gyro and body matches. */
EMG_API emg_status emg_ode_validate(const emg_ode_gyros *set, emg_error *err);

/* The core's torque about O [N m, body axes] that emg_ode_apply stands for
 * at the body's current state, for the terms `terms` (an OR of emg_term):
 * for a fixed gyro exactly emg_torque_terms at (q, w_body, t). For a free
 * gyro the Newtonian term is the couple apply adds (inertia about the
 * centre of mass), and the weight and Lorentz terms are those of a body
 * turning about O at rest (apply uses the charge's true velocity): a
 * diagnostic only. EMG_ERR_INVALID for a bad index, EMG_ERR_NONFINITE for
 * a non-finite body. */
EMG_API emg_status emg_ode_model_torque(const emg_ode_gyros *set, int index, double t, unsigned terms,
                                        double torque_body[3], emg_error *err);

/* Read gyro `index` at time t [s] into *out (see emg_ode_reading). No
 * allocation. EMG_ERR_INVALID for a bad index, EMG_ERR_NONFINITE if the
 * body's state is not finite (out is then left unwritten). */
EMG_API emg_status emg_ode_read(const emg_ode_gyros *set, int index, double t, emg_ode_reading *out, emg_error *err);

/* Start comparing gyro `index` with the averaged predictor
 * (emgyro/averaged.h): builds it (emg_avg_init_with, options `opts`, NULL
 * for the defaults) from the body's state about O now, taken as time t0
 * [s], valid on [t0, t0 + horizon] (horizon [s] >= 0), and keeps it in the
 * set (no allocation; a running monitor is replaced). Returns EMG_OK;
 * EMG_ERR_INVALID for a bad index; EMG_ERR_UNSUPPORTED (field "fixed") for
 * a free gyro (the predictor is about a fixed point); EMG_ERR_NONFINITE for
 * a non-finite body; otherwise the predictor's own refusal
 * (EMG_ERR_REFUSED / EMG_ERR_INVALID, its field and reason), the monitor
 * then left off. */
EMG_API emg_status emg_ode_monitor_start(emg_ode_gyros *set, int index, double t0, double horizon,
                                         const emg_avg_options *opts, emg_error *err);

/* The deviation of gyro `index`'s body, read at time t [s], from its
 * averaged prediction at t (emg_avg_deviation_eval: angles, world axis
 * angle, |w| and body w differences). No allocation. Returns EMG_OK;
 * EMG_ERR_INVALID for a bad index, a gyro without a running monitor
 * (field "monitor") or t outside the predictor's horizon; EMG_ERR_NONFINITE
 * for a non-finite body. */
EMG_API emg_status emg_ode_monitor_deviation(const emg_ode_gyros *set, int index, double t, emg_avg_deviation *out,
                                             emg_error *err);

/* The predictor of gyro `index`'s running monitor (read-only, owned by the
 * set, valid until the monitor stops or the gyro is detached), or NULL. */
EMG_API const emg_avg *emg_ode_monitor_predictor(const emg_ode_gyros *set, int index);

/* Stop gyro `index`'s monitor (nothing if none runs). Returns
 * EMG_ERR_INVALID for a bad index. Detach stops it too. */
EMG_API emg_status emg_ode_monitor_stop(emg_ode_gyros *set, int index, emg_error *err);

/* Which ODE stepper steps the world: the accurate mode steps its private
 * copies with the same one. */
typedef enum emg_ode_stepper {
    EMG_ODE_STEPPER_WORLD = 0, /* dWorldStep */
    EMG_ODE_STEPPER_QUICK = 1  /* dWorldQuickStep */
} emg_ode_stepper;

/* Put gyro `index` in accurate mode (docs/accurate-mode.md): after each
 * step its state is the core's RK4 over that step (emgyro/accurate.h, with
 * `settings`, NULL for emg_accurate_settings_default(), copied) plus what
 * the world's contacts did to it, by defect correction against a copy of
 * the gyro stepped alone by the same stepper in the set's private world:
 * the contacts' load (force and torque, from the difference of the world's
 * step and the copy's) is held constant over the step in both the core's
 * integration and a second step of the copy, and the body ends at
 * core_loaded(x_n) + (engine(x_n) - copy_loaded(x_n)). The other bodies
 * still feel the gyro through the engine's own contact solve. A gyro with
 * no contact in a step and no force or torque of the user's on its body
 * when emg_ode_apply ran has engine(x_n) = copy(x_n): its copy is not
 * stepped and the body takes the core's step. Add forces of your own
 * before emg_ode_apply: one added between emg_ode_apply and the world's
 * step is not seen in a step without contacts.
 * Enabling again replaces the settings. Cost per step and gyro: n RK4
 * steps, plus one lone step of ODE when there are contacts or the user's
 * own loads (two when those load the gyro), n =
 * emg_accurate_substeps (about 0.08 rad of motion per substep by default:
 * 7 at 60 Hz on a 20 rad/s top).
 * Handles a fixed gyro whose body has exactly one ball joint to the static
 * world, anchored at the fixed point, and contacts (core: emg_accurate_advance
 * about O), and a free gyro with contacts only (core: the free rigid body,
 * emg_accurate_advance_free). Refuses (EMG_ERR_UNSUPPORTED, field
 * "gyros[i].<what>" with the reason): a body with another joint, or a fixed
 * gyro without its ball joint ("body.joints"), a kinematic body ("body"),
 * what plain ODE does to the body that the core's step would drop: linear
 * or angular damping, the body's own or the world's defaults it was created
 * with ("body.linear_damping", "body.angular_damping"), a largest angular
 * speed below dInfinity ("body.max_angular_speed"), auto-disable on
 * ("body.auto_disable"), the message naming the value; EMG_ERR_INVALID for
 * a bad index, bad settings (their field), a ball joint anchored away from
 * O ("fixed_point_world"); EMG_ERR_NOMEM. A body the program disabled
 * (dBodyDisable) is left where it is by the finish, as by the world's step.
 * The copy takes the body's mass and modes now (enable again after
 * changing them; emg_ode_validate reports it) and the world's gravity, ERP,
 * CFM and quick-step parameters and the joint's ERP and CFM at every step. */
EMG_API emg_status emg_ode_accurate_enable(emg_ode_gyros *set, int index, const emg_accurate_settings *settings,
                                           emg_error *err);

/* Leave accurate mode (nothing if not in it). EMG_ERR_INVALID for a bad
 * index. Detach does it too. */
EMG_API emg_status emg_ode_accurate_disable(emg_ode_gyros *set, int index, emg_error *err);

/* Complete an accurate step: call right after the world step (of h [s],
 * with `stepper`) that followed emg_ode_apply. Corrects every accurate
 * gyro's body (orientation on the rotation group, angular velocity,
 * position and velocity); does nothing else when there is none. Returns
 * EMG_OK; EMG_ERR_INVALID for a bad h or stepper, or no emg_ode_apply since
 * the last finish (field "apply"); EMG_ERR_UNSUPPORTED ("gyros[i].body.joints")
 * if an accurate gyro's body gained a joint other than contacts, or
 * ("gyros[i].body", ".body.linear_damping", ".body.angular_damping",
 * ".body.max_angular_speed", ".body.auto_disable") became kinematic or
 * gained what enable refuses (nothing is corrected then);
 * EMG_ERR_NONFINITE ("gyros[i]", "gyros[i].state") if the core's step or the
 * corrected state is not finite (the gyros before i are corrected, i and
 * those after keep the engine's step); EMG_ERR_NOMEM. No allocation but
 * ODE's own step memory. */
EMG_API emg_status emg_ode_accurate_finish(emg_ode_gyros *set, double h, emg_ode_stepper stepper, emg_error *err);

/* One whole step at time t [s] of h [s] > 0: emg_ode_apply, the world's
 * step with `stepper`, emg_ode_accurate_finish. Collide (and create the
 * contact joints) before, empty the contact group after, as usual. Returns
 * the first failure of the three (EMG_ERR_NOMEM if ODE's step fails). A step
 * too large for a gyro's Lorentz term is recorded for emg_ode_warning. */
EMG_API emg_status emg_ode_step(emg_ode_gyros *set, double t, double h, emg_ode_stepper stepper, emg_error *err);

/* The step-size ratio above which emg_ode_step warns: h times a gyro's
 * Lorentz rate (emg_ode_lorentz_step_ratio). ODE holds the Lorentz force
 * over its step, first order in h times that rate; a pivoted top at 60 Hz
 * blows up within 20 steps at ratio 2 and within 10 at ratio 3. */
#define EMG_ODE_LORENTZ_STEP_RATIO_WARN 1.0

/* The largest h * rate over the gyros not in accurate mode, with rate the
 * Lorentz term's rate [rad/s]: |Q B l^2| / A for a gyro about a fixed
 * point, |Q B| ((l - z_G)^2 / A_cm + 1 / m) for a free one; h [s] the step.
 * *index_out (may be NULL) receives that gyro's index (-1 if no gyro has a
 * Lorentz term). 0 for a NULL set. For a program that steps the world
 * itself: compare with EMG_ODE_LORENTZ_STEP_RATIO_WARN. O(gyros). */
EMG_API double emg_ode_lorentz_step_ratio(const emg_ode_gyros *set, double h, int *index_out);

/* A one-line description of the steps of emg_ode_step whose h was too
 * large for a gyro's Lorentz term (h * rate above
 * EMG_ODE_LORENTZ_STEP_RATIO_WARN, for a gyro not in accurate mode: count,
 * first gyro, time and h, largest ratio, the h to use), or NULL if there
 * were none. A warning: the steps' status stays EMG_OK. The string is owned
 * by the set and valid until the next step or clear. */
EMG_API const char *emg_ode_warning(const emg_ode_gyros *set);

/* Forget the steps emg_ode_warning describes (it then returns NULL). Accepts NULL. */
EMG_API void emg_ode_clear_warning(emg_ode_gyros *set);

/* RK4 substeps the last accurate step of gyro `index` took; 0 if it is not
 * in accurate mode or has not stepped, or for a bad index. */
EMG_API int emg_ode_accurate_substeps(const emg_ode_gyros *set, int index);

/* The body of gyro `index`, or NULL for an index that is not attached. */
EMG_API dBodyID emg_ode_body(const emg_ode_gyros *set, int index);

/* Build the paper's gyro in `world` from def: a body with its origin at the
 * centre of mass O + R (0,0,z_G), mass m and inertia diag(A - m z_G^2,
 * A - m z_G^2, C), orientation state0.q, angular velocity R w_body, linear
 * velocity w_world x (centre of mass - O), gyroscopic mode on; and, when
 * def->fixed, a ball joint between it and the static world at O with the
 * joint's own ERP and CFM set (dJointSetBallParam: a ball joint copies the
 * world's ERP/CFM at creation and ignores later dWorldSetERP/CFM). The world
 * owns the body and joint (*joint_out NULL for a free body; joint_out may be
 * NULL then). Does not attach: pass the body to emg_ode_attach. Returns
 * EMG_ERR_INVALID naming the field (NULL world/def/model/body_out, invalid
 * model, non-finite or zero quaternion, non-finite w_body or O, ERP outside
 * [0,1], CFM < 0), EMG_ERR_UNSUPPORTED for single-precision ODE. Nothing
 * is created on failure. */
EMG_API emg_status emg_ode_build_gyro(dWorldID world, const emg_ode_build_def *def, dBodyID *body_out,
                                      dJointID *joint_out, emg_error *err);

/* Fill def->A, def->C, def->mass and def->com_offset from an ODE body's
 * mass so that its point O lies at com_offset [m] (= z_G) below its centre
 * of mass along the body z axis: A = I_xx + m z_G^2, C = I_zz,
 * def->com_offset = com_offset. Other fields of *def are left as they are. Refuses (EMG_ERR_INVALID, field "body.mass"
 * / "body.inertia" / "body.com") a NULL body, a centre of mass away from the
 * body origin or an inertia that is not diag(I, I, C) in body axes
 * (relative 1e-9). The result still goes through emg_model_init. */
EMG_API emg_status emg_ode_model_def_from_body(dBodyID body, double com_offset, emg_model_def *def, emg_error *err);

/* Any body (emgyro/body.h, docs/ode.md): the EM effects on an
 * ODE body with any mass, inertia, joints and world gravity direction. */

/* What to attach on the any-body path: fill from emg_ode_body_def_default(). */
typedef struct emg_ode_body_def {
    dBodyID ode_body;         /* required: the body; not owned, must outlive the attachment */
    const emg_body_def *body; /* required: the body's definition, engine-known fields from
                                  emg_ode_body_def_from_body; copied at attach (not retained; its perturb_ctx
                                  must outlive the attachment) */
    int guard;                /* set by emg_ode_body_def_default(); attach refuses a def without it ("def") */
} emg_ode_body_def;

/* Defaults: ode_body and body NULL, and the guard. */
EMG_API emg_ode_body_def emg_ode_body_def_default(void);

/* Fill the engine-known fields of *def (made by emg_body_def_default) from
 * an ODE body: mass (dBodyGetMass), principal moments and axes of its
 * inertia tensor about the centre of mass (emg_body_def_set_inertia), com_body
 * = 0 (ODE keeps the centre of mass at the body origin), and the weight:
 * with the body's gravity mode on, gravity_world the world's gravity
 * (dWorldGetGravity) and engine_applies_weight = 1 (ODE applies m g); with
 * it off, gravity_world = 0 and engine_applies_weight = 1 (the body has no
 * weight and the loads add none). Other fields are left as they are.
 * EMG_ERR_INVALID naming the field: NULL body ("body") or def ("def"), a def
 * not made by emg_body_def_default ("def"), a dMass with its centre c away
 * from the body origin ("body.com", its value), an inertia that is not
 * symmetric positive definite ("body.inertia"); EMG_ERR_UNSUPPORTED for
 * single-precision ODE. *def is left as it was on failure. */
EMG_API emg_status emg_ode_body_def_from_body(dBodyID body, emg_body_def *def, emg_error *err);

/* Attach a body on the any-body path: copies def->body (emg_body_init) and
 * remembers def->ode_body; from then on emg_ode_apply adds, before each
 * step, the loads of emg_body_loads_all at the body's pose (position,
 * quaternion, linear and angular velocity, time t): the force at the centre
 * of mass (the body origin, dBodyAddForce) and the couple about it
 * (dBodyAddTorque). A disabled body gets nothing (as a gyro's). *index_out
 * (may be NULL) receives the entry's index (0, 1, 2, ... in attach order,
 * never issued twice in a set). Refuses with EMG_ERR_INVALID, nothing
 * changed: NULL set ("set"), def ("def"), ode_body ("ode_body") or body
 * ("body"); a def not made by emg_ode_body_def_default ("def"); a body of
 * another world or a kinematic one (a force does nothing: "ode_body"), one
 * with gyroscopic mode off ("ode_body.gyroscopic_mode"), one already
 * attached in any set as a gyro or a body ("ode_body"); a def emg_body_init
 * refuses ("body.<field>"); engine-known fields that differ from what
 * emg_ode_body_def_from_body reads ("body.mass", "body.principal_moments"
 * for the inertia tensor, "body.com_body", "body.gravity_world",
 * "body.engine_applies_weight": relative 1e-9, both values in the message).
 * EMG_ERR_UNSUPPORTED for single-precision ODE; EMG_ERR_NOMEM. */
EMG_API emg_status emg_ode_attach_body(emg_ode_gyros *set, const emg_ode_body_def *def, int *index_out, emg_error *err);

/* Detach body entry `index` (its index stays invalid). EMG_ERR_INVALID
 * ("index") for an index that is not attached. */
EMG_API emg_status emg_ode_detach_body(emg_ode_gyros *set, int index, emg_error *err);

/* The loads emg_ode_apply would add now to body entry `index`, at its
 * current pose and time t [s] (emg_body_loads_all: the force [N, world] at
 * G, the body origin, and the couple [N m, world] about G), into
 * *loads_out; the accumulators are not touched. No allocation.
 * EMG_ERR_INVALID ("index") for an index that is not attached, or
 * emg_body_loads_all's refusal ("bodies[i].pose.<field>"); *loads_out is
 * then left unwritten. */
EMG_API emg_status emg_ode_body_loads(const emg_ode_gyros *set, int index, double t, emg_body_loads *loads_out,
                                      emg_error *err);

/* Number of bodies attached on the any-body path now (0 for NULL). */
EMG_API int emg_ode_body_count(const emg_ode_gyros *set);

#ifdef __cplusplus
}
#endif
#endif
