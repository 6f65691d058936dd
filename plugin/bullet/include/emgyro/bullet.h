/* emgyro/bullet.h: the Bullet adapter (C++17). Adds the electromagnetic
 * gyro's forces and torques (docs/physics.md sections 2 and 7) to btRigidBody
 * objects of an existing btDiscreteDynamicsWorld, once per INTERNAL substep
 * of stepSimulation. The names and shapes mirror emgyro/ode.h.
 *
 * Destroy order: detach or destroy the set BEFORE deleting its world or its
 * bodies (destroying a set with gyros restores their bodies and removes the
 * set's tick callbacks from the world). A set with no gyro attached touches
 * no Bullet object: it may be destroyed after the world. Deleting a body
 * while it is attached is undefined (the set keeps its pointer); removing it
 * from the world while attached is reported (field "body.world").
 *
 * In a few lines:
 *
 *     emg_bullet_gyros *gyros;
 *     emg_bullet_gyros_create(world, nullptr, &gyros, &err);   // once per world
 *     emg_bullet_attach_def def = emg_bullet_attach_def_default();
 *     def.model = &model; def.body = body;                      // per gyro body
 *     memcpy(def.fixed_point_world, O, sizeof O);               // or def.fixed = 0
 *     emg_bullet_attach(gyros, &def, &index, &err);
 *     world->stepSimulation(dt, max_substeps, h);               // any substeps
 *     emg_bullet_status(gyros, &err);                           // after each step
 *     emg_bullet_gyros_destroy(gyros);                          // before the world and bodies go
 *
 * Every def struct is made by its _default() function (which sets its
 * cookie); a def made otherwise (e.g. zeroed) is refused with field
 * "def", so no zero silently means "no callbacks", "free body" or "ERP 0".
 *
 * Fixed gyros and free bodies: with def.fixed = 1 (the default) the gyro
 * turns about a fixed point O that a btPoint2PointConstraint holds (the
 * model's torques are about O); with def.fixed = 0 it is a free body: the
 * weight acts at the centre of mass (Bullet's gravity), the Lorentz force at
 * the charge with that point's velocity, and the Newtonian couple uses the
 * inertia about the centre of mass, N c x (I_cm c).
 *
 * How the substeps are handled (Bullet 2.8x/3.x btDiscreteDynamicsWorld):
 * stepSimulation applies gravity to the force accumulators ONCE, runs its
 * internal substeps, and clears the accumulators once at the end, so a force
 * a pre-tick callback adds each substep would pile up, and an action's
 * updateAction runs after the substep's integration (one substep late). The
 * set therefore installs BOTH internal tick callbacks: the pre-tick one saves
 * each gyro body's accumulated force and torque (gravity, the user's forces)
 * and adds the gyro's forces evaluated at the substep's start state; the
 * post-tick one restores the saved accumulators exactly. Every substep sees
 * (gravity + user forces + this substep's gyro forces), whatever maxSubSteps
 * is. Forces added to a gyro body DURING a substep (e.g. by an action) are
 * dropped by that restore; forces added before stepSimulation act in every
 * substep, as in plain Bullet.
 *
 * How each term acts:
 * - weight: by Bullet's gravity (the world's, or the body's own, see
 *   emg_bullet_weight); it must be (0, 0, -g) for the model's g: the
 *   model's world frame IS Bullet's world frame, Z up;
 * - Lorentz: the force Q (v x B) [N, world] at the charge's world position,
 *   v that point's velocity (getVelocityInLocalPoint; applyForce);
 * - Newtonian second-order term, dissipative torque, user perturbation:
 *   couples (applyTorque); a couple is the same about every point.
 *
 * What Bullet needs: double precision (checked when the project is
 * configured; emg_bullet_check_build at run time), the body origin at its
 * centre of mass (Bullet has no offset centre of mass) with the inertia about
 * it (A_cm = A - m z_G^2, C_cm = C, symmetry axis = body z), a gyroscopic
 * flag (BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY is the right one), no
 * Bullet damping, linear and angular factors (1,1,1), and a
 * btPoint2PointConstraint to the static world at O (emg_bullet_build_gyro
 * makes all of this from a model and a state). Attach switches the body's
 * deactivation off (DISABLE_DEACTIVATION): a sleeping gyro would stop.
 *
 * Bullet's rotation cap: btTransformUtil::integrateTransform limits one
 * substep's rotation to ANGULAR_MOTION_THRESHOLD = pi/4 rad. At
 * |w| h > pi/4 the orientation Bullet computes is wrong (neither the
 * rotation by |w| h nor by pi/4 about w). The post-tick callback detects
 * every such substep with Bullet's own test; emg_bullet_warning describes it,
 * and with EMG_BULLET_CAP_ERROR emg_bullet_status returns an error.
 *
 * The set is the world's user info (setWorldUserInfo, which
 * setInternalTickCallback also sets) while at least one gyro is attached:
 * the first attach installs both tick callbacks, the last detach removes
 * them (so the set's time advances only while it has gyros). A world whose
 * user info or tick callbacks are taken by the program: create the set with
 * install_callbacks = 0 and call emg_bullet_pre_tick / emg_bullet_post_tick
 * first and last from the program's own pre-tick and post-tick callbacks.
 *
 * Accurate mode (docs/accurate-mode.md): emg_bullet_accurate_enable(gyros,
 * index, nullptr, &err) per gyro; stepSimulation then corrects it in every
 * internal substep (no other call).
 *
 * What each substep checks (a few ns per gyro): the body is still in the
 * world, its state is finite before and after the substep, its gravity
 * still matches (WORLD_GRAVITY), the substep's dt is finite and > 0, and
 * Bullet's rotation cap. What attach checked about the body (mass, inertia,
 * flags, damping, factors) is checked again only by emg_bullet_validate.
 * One body is attached to at most one set: a process-wide table (guarded by
 * a mutex, touched only by attach, detach and destroy) refuses a second.
 * A set is not thread-safe; nothing is allocated inside the callbacks.
 */
#ifndef EMGYRO_BULLET_H
#define EMGYRO_BULLET_H

#include "emgyro/export.h"

#include <btBulletDynamicsCommon.h>
#include "emgyro/accurate.h"
#include "emgyro/averaged.h"
#include "emgyro/model.h"
#include "emgyro/oracle.h"
#include "emgyro/status.h"

/* The adapter passes doubles into btScalar: refuse a float build here too
 * (the configure check refuses headers and libraries that disagree). */
static_assert(sizeof(btScalar) == sizeof(double),
              "emgyro's Bullet adapter needs Bullet's double precision (BT_USE_DOUBLE_PRECISION, "
              "pkg-config bullet-float64)");

extern "C" {

/* A set of gyros attached to bodies of one btDiscreteDynamicsWorld. Opaque;
 * owns copies of the attached models, never the Bullet objects. */
typedef struct emg_bullet_gyros emg_bullet_gyros;

/* How a gyro's weight reaches the body (Bullet applies it in both modes). */
typedef enum emg_bullet_weight {
    EMG_BULLET_WEIGHT_WORLD_GRAVITY = 0, /* the world's gravity, as Bullet gave it to the body at
                                            addRigidBody / setGravity: attach and every pre-tick refuse a
                                            body gravity other than (0, 0, -g) (relative 1e-12) */
    EMG_BULLET_WEIGHT_BODY_GRAVITY = 1   /* attach gives the body its own gravity (0, 0, -g) and sets
                                            BT_DISABLE_WORLD_GRAVITY (detach restores both): any world gravity */
} emg_bullet_weight;

/* What to do when a substep rotates a gyro body by more than Bullet's cap. */
typedef enum emg_bullet_cap_policy {
    EMG_BULLET_CAP_WARN = 0, /* record it; emg_bullet_warning describes it, emg_bullet_status stays EMG_OK */
    EMG_BULLET_CAP_ERROR = 1 /* record it; emg_bullet_status also returns EMG_ERR_INVALID (field "h") */
} emg_bullet_cap_policy;

/* Options of a set: made by emg_bullet_gyros_def_default() only. */
typedef struct emg_bullet_gyros_def {
    int install_callbacks;            /* 1 (default): the set is the world's pre-tick and post-tick callbacks
                                         and user info while it has gyros; 0: the program calls
                                         emg_bullet_pre_tick and emg_bullet_post_tick itself */
    emg_bullet_cap_policy cap_policy; /* default EMG_BULLET_CAP_WARN */
    double t0;                        /* s: the time of the first substep (passed to perturbations), finite */
    int cookie;                       /* set by emg_bullet_gyros_def_default(); do not touch */
} emg_bullet_gyros_def;

/* What to attach: made by emg_bullet_attach_def_default() only. */
typedef struct emg_bullet_attach_def {
    const emg_model *model;      /* required: validated model, copied at attach (perturb_ctx is not copied:
                                      it must outlive the attachment) */
    btRigidBody *body;           /* required: a dynamic body already in the set's world; not owned, must
                                      outlive the attachment. Mass m, inertia diag(A - m z_G^2, A - m z_G^2, C)
                                      in body axes (relative 1e-9); for a fixed gyro the centre of mass
                                      (= body origin) at O + R (0,0,z_G) (within 1e-9 (1 + |z_G|) m) */
    int fixed;                   /* 1 (default): turns about the fixed point O (a btPoint2PointConstraint
                                      holds it); 0: a free body */
    double fixed_point_world[3]; /* m, world: the fixed point O when fixed = 1 (ignored otherwise) */
    emg_bullet_weight weight;    /* how the weight acts (default EMG_BULLET_WEIGHT_WORLD_GRAVITY) */
    int cookie;                  /* set by emg_bullet_attach_def_default(); do not touch */
} emg_bullet_attach_def;

/* Parameters for emg_bullet_build_gyro: made by emg_bullet_build_def_default() only. */
typedef struct emg_bullet_build_def {
    const emg_model *model;      /* required: validated model (not retained) */
    emg_state state0;            /* initial orientation (body to world) and w_body [rad/s, body] about O */
    double fixed_point_world[3]; /* m, world: the fixed point O (for a free body: where O starts) */
    int fixed;                   /* 1 (default): a point constraint to the static world at O; 0: free body */
    double joint_erp;            /* the point constraint's own ERP (BT_CONSTRAINT_ERP), in [0, 1] (default 0.2) */
    double joint_cfm;            /* the point constraint's own CFM (BT_CONSTRAINT_CFM), >= 0 (default 0) */
    int collision_group;         /* addRigidBody group (default 0) */
    int collision_mask;          /* addRigidBody mask (default 0: the gyro collides with nothing) */
    int cookie;                  /* set by emg_bullet_build_def_default(); do not touch */
} emg_bullet_build_def;

/* The Bullet objects emg_bullet_build_gyro creates; the caller owns them
 * (free with emg_bullet_destroy_gyro). */
typedef struct emg_bullet_built {
    btRigidBody *body;              /* the gyro body, added to the world */
    btPoint2PointConstraint *joint; /* the constraint to the static world at O, added to the world (NULL for
                                      a free body) */
    btCollisionShape *shape;        /* a solid cylinder along body z with the body's inertia (for drawing) */
} emg_bullet_built;

/* What emg_bullet_read reports for one gyro, in the core's conventions. */
typedef struct emg_bullet_reading {
    emg_state state;           /* the set's time, body-to-world quaternion (w,x,y,z) from btQuaternion
                                      (x,y,z,w), w_body = R^T w_world [rad/s] */
    double euler[3];           /* rad: z-x-z (psi, theta, phi) of state.q (emg_euler_from_quat) */
    emg_invariants invariants; /* energy, C wz, p_psi of `state` about O (emg_invariants_eval) */
    double point_o_world[3];   /* m, world: where the body's point O is now (centre of mass - R (0,0,z_G)) */
    double joint_drift;        /* m: |point_o_world - fixed_point_world| for a fixed gyro, 0 for a free one */
} emg_bullet_reading;

/* Defaults: install_callbacks = 1, cap_policy = EMG_BULLET_CAP_WARN, t0 = 0, the cookie. */
EMG_API emg_bullet_gyros_def emg_bullet_gyros_def_default(void);

/* Defaults: model and body NULL, fixed = 1 at the origin, weight by world gravity, the cookie. */
EMG_API emg_bullet_attach_def emg_bullet_attach_def_default(void);

/* Defaults: model NULL, identity orientation, w_body = 0, t = 0, O at the
 * origin, fixed = 1, joint_erp = 0.2, joint_cfm = 0, collision group 0 and
 * mask 0, the cookie. */
EMG_API emg_bullet_build_def emg_bullet_build_def_default(void);

/* Check at run time that Bullet is in double precision: btScalar is double
 * in the headers, and a value the library computes (a sphere's inertia) has
 * double's digits (1e-14 relative). A float library does not link against
 * double headers at all (btScalar is in the mangled names; the configure
 * check refuses that pair). Returns EMG_OK or EMG_ERR_UNSUPPORTED (field
 * "bullet"). emg_bullet_gyros_create calls it. */
EMG_API emg_status emg_bullet_check_build(emg_error *err);

/* Create an empty set for `world` (not owned; must outlive the set) with
 * options `def` (NULL: defaults). Allocates; *set_out is NULL on failure.
 * Installs nothing yet (the first attach does). Returns EMG_OK,
 * EMG_ERR_INVALID (NULL world or set_out; a def not made by
 * emg_bullet_gyros_def_default, field "def"; a non-finite t0, an unknown cap
 * policy, install_callbacks not 0 or 1; install_callbacks = 1 on a world
 * whose user info is already set, field "world.user_info"),
 * EMG_ERR_UNSUPPORTED (emg_bullet_check_build) or EMG_ERR_NOMEM. */
EMG_API emg_status emg_bullet_gyros_create(btDiscreteDynamicsWorld *world, const emg_bullet_gyros_def *def,
                                           emg_bullet_gyros **set_out, emg_error *err);

/* Detach every gyro (restoring what attach changed on the bodies, so they
 * and the world must still exist), remove the callbacks it installed
 * (setting the world's user info to NULL) and free the set. A set with no
 * gyro attached touches no Bullet object. Accepts NULL. */
EMG_API void emg_bullet_gyros_destroy(emg_bullet_gyros *set);

/* Attach a gyro: copies def->model and remembers def->body. *index_out (may
 * be NULL) receives the gyro's index in the set, stable until it is
 * detached and never issued again: slot | generation << 24, the slot's
 * generation 0 at its first use (a fresh set's indices are 0, 1, 2, ...)
 * and one more at each detach; a slot past generation 127 is retired.
 * Every function taking an index refuses a detached, never issued or out of
 * range one (EMG_ERR_INVALID, field "index"). O(1) amortised: a free
 * list of slots, and the process-wide body table for the "already
 * attached" check. The set's first gyro installs its tick callbacks
 * (install_callbacks = 1). Refuses with EMG_ERR_INVALID and `field` naming
 * the cause: NULL set/def/model/body ("body"), a def not made by
 * emg_bullet_attach_def_default ("def"), a model that fails
 * emg_model_validate ("model.<field>"), a body already attached to this or
 * another set ("body"), a static or kinematic body ("body"), a body not in
 * the set's world ("body.world"), a body whose mass does not match the
 * model ("body.mass", "body.inertia", and for a fixed gyro "body.com"), no
 * gyroscopic flag ("body.flags"), Bullet damping ("body.damping"), linear or
 * angular factors other than (1,1,1) ("body.linear_factor",
 * "body.angular_factor"), `fixed` not 0 or 1, a non-finite fixed point, an
 * unknown weight mode, in WORLD_GRAVITY mode a body gravity other than
 * (0,0,-g) ("body.gravity"), a world user info taken by someone else
 * ("world.user_info"); EMG_ERR_NONFINITE (field "body") for a non-finite
 * body; EMG_ERR_NOMEM (also past 2^24 slots). Nothing changes on failure. */
EMG_API emg_status emg_bullet_attach(emg_bullet_gyros *set, const emg_bullet_attach_def *def, int *index_out,
                                     emg_error *err);

/* Detach gyro `index` (restores the body's gravity and flags in BODY_GRAVITY
 * mode and its activation state). The set's last gyro removes its tick
 * callbacks. The index is invalid from then on (the slot's next gyro has
 * another). Returns EMG_ERR_INVALID for an index that is not attached. */
EMG_API emg_status emg_bullet_detach(emg_bullet_gyros *set, int index, emg_error *err);

/* Number of gyros attached now. */
EMG_API int emg_bullet_gyro_count(const emg_bullet_gyros *set);

/* Check again, for every attached gyro, what attach checked and the
 * per-substep path does not (O(gyros), a few hundred ns each; call it after
 * changing bodies, or in a debug build after every step): the body is in
 * the world and finite, its mass, inertia, gyroscopic flag, damping and
 * factors still match the model, its gravity is (0, 0, -g) (and still its
 * own in BODY_GRAVITY mode); for an accurate gyro also its constraints
 * (EMG_ERR_UNSUPPORTED "gyros[i].body.constraints"), its activation state
 * (EMG_ERR_UNSUPPORTED "gyros[i].body.activation_state") and its mass,
 * inertia, flags and damping against its copy's (EMG_ERR_INVALID
 * "gyros[i].body": changed after emg_bullet_accurate_enable). Returns EMG_OK
 * or the first mismatch, the field prefixed "gyros[i]." ("gyros[i].body.mass",
 * ...; EMG_ERR_NONFINITE "gyros[i]"). Then, for every body attached by
 * emg_bullet_attach_body (emgyro/bullet_body.h), what that attach checked as
 * Bullet has it now: in the world, dynamic, factors 0 or 1, the engine-known
 * fields (field "bodies[i]." + the attach field, both values). Records nothing. */
EMG_API emg_status emg_bullet_validate(const emg_bullet_gyros *set, emg_error *err);

/* The pre-tick work for one internal substep of dt [s]: for every gyro,
 * save its body's accumulated force and torque, then add the gyro's forces
 * evaluated at the body's current pose and velocity and at the set's time.
 * Installed callbacks call it; a program with its own pre-tick callback
 * calls it first thing in that callback. No allocation; problems (a
 * non-finite body state, a body removed from the world, a gravity that no
 * longer matches) are recorded for emg_bullet_status and the gyro is
 * skipped for the substep. A dt that is not finite and > 0 (a variable
 * step, maxSubSteps = 0, passes stepSimulation's own) is recorded (field
 * "dt") and no gyro gets forces. */
EMG_API void emg_bullet_pre_tick(emg_bullet_gyros *set, double dt);

/* The post-tick work for the same substep: restore every gyro body's saved
 * accumulators, record a body whose state the substep made non-finite and
 * substeps past Bullet's rotation cap (|w_world| dt > ANGULAR_MOTION_THRESHOLD),
 * advance the set's time by dt (not for a refused dt). Call it last thing
 * in a program's own post-tick callback. */
EMG_API void emg_bullet_post_tick(emg_bullet_gyros *set, double dt);

/* The set's time [s]: t0 plus the substeps taken. */
EMG_API double emg_bullet_time(const emg_bullet_gyros *set);

/* Set the set's time [s] (e.g. after resetting the bodies). EMG_ERR_INVALID if not finite. */
EMG_API emg_status emg_bullet_set_time(emg_bullet_gyros *set, double t, emg_error *err);

/* The status of the substeps since the set was created or last cleared,
 * up to and including the last one taken: EMG_OK (err cleared);
 * EMG_ERR_NONFINITE (field "gyros[i]", naming the time) if a body's state
 * became non-finite; EMG_ERR_INVALID with field "body.gravity" if a
 * WORLD_GRAVITY body's gravity stopped matching its model, "body.world" if
 * a body was removed from the world while attached, "dt" for a substep
 * that was not finite and > 0; for an accurate gyro EMG_ERR_UNSUPPORTED
 * "gyros[i].body.constraints" / "gyros[i].body.activation_state" (a
 * constraint added or deactivation allowed after enable; that substep keeps
 * Bullet's step) and the core's failure or EMG_ERR_NONFINITE "gyros[i]" if
 * its step or the corrected state is not finite; with
 * EMG_BULLET_CAP_ERROR, EMG_ERR_INVALID (field "h") if a substep exceeded
 * the rotation cap, naming the gyro, the time, |w| h and the largest
 * allowed substep pi / (4 |w|). The first problem is kept. */
EMG_API emg_status emg_bullet_status(const emg_bullet_gyros *set, emg_error *err);

/* A one-line description of the rotation-cap substeps seen so far (count,
 * first gyro and time, largest |w| h), or NULL if there were none. The
 * string is owned by the set and valid until the next substep or clear. */
EMG_API const char *emg_bullet_warning(const emg_bullet_gyros *set);

/* Number of (gyro, substep) pairs that exceeded the rotation cap so far. */
EMG_API long emg_bullet_cap_exceeded_count(const emg_bullet_gyros *set);

/* Forget recorded problems and cap warnings (emg_bullet_status then returns EMG_OK). */
EMG_API void emg_bullet_clear_status(emg_bullet_gyros *set);

/* The core's torque about O [N m, body axes] that the adapter stands for at
 * the body's current state and the set's time, for the terms `terms` (an OR
 * of emg_term): for a fixed gyro exactly emg_torque_terms at (t, q,
 * w_body). For a free body the Newtonian term is the couple the pre-tick
 * adds (inertia about the centre of mass), and the weight and Lorentz
 * terms are those of a body turning about O at rest (the pre-tick uses the
 * charge's true velocity): a diagnostic only. EMG_ERR_INVALID for a bad
 * index or a body removed from the world ("body.world"),
 * EMG_ERR_NONFINITE (field "body") for a non-finite body state. */
EMG_API emg_status emg_bullet_model_torque(const emg_bullet_gyros *set, int index, unsigned terms,
                                           double torque_body[3], emg_error *err);

/* Read gyro `index` into *out (see emg_bullet_reading). No allocation.
 * EMG_ERR_INVALID for a bad index or a body removed from the world (field
 * "body.world"), EMG_ERR_NONFINITE if the body's state is not finite (out
 * is then left unwritten). */
EMG_API emg_status emg_bullet_read(const emg_bullet_gyros *set, int index, emg_bullet_reading *out, emg_error *err);

/* The body of gyro `index`, or NULL for an index that is not attached. */
EMG_API btRigidBody *emg_bullet_body(const emg_bullet_gyros *set, int index);

/* Start the averaged predictor's live monitor for gyro `index`: build the
 * predictor (emg_avg_init_with, `opts` NULL for the defaults) from the
 * gyro's current state and the set's time, valid for `horizon` [s] >= 0.
 * Mirrors emg_ode_monitor_start (the set keeps the time, so there is no
 * t0 argument). Replaces a running monitor; no allocation. Returns
 * EMG_ERR_INVALID for a bad index, EMG_ERR_NONFINITE for a non-finite
 * body, EMG_ERR_UNSUPPORTED (field "fixed") for a free body (the predictor
 * is about a fixed point), and otherwise what emg_avg_init_with returns (EMG_ERR_REFUSED,
 * field naming the cause, when the predictor's assumptions fail; the gyro
 * then has no monitor). */
EMG_API emg_status emg_bullet_monitor_start(emg_bullet_gyros *set, int index, double horizon,
                                            const emg_avg_options *opts, emg_error *err);

/* The deviation of gyro `index`'s current state (at the set's time) from
 * its averaged prediction (emg_avg_deviation_eval): angles [rad], |w| and
 * w_body [rad/s]. Returns EMG_ERR_INVALID for a bad index or a gyro without
 * a monitor (field "monitor"), or a time outside the predictor's horizon;
 * EMG_ERR_NONFINITE for a non-finite body state. */
EMG_API emg_status emg_bullet_monitor_deviation(const emg_bullet_gyros *set, int index, emg_avg_deviation *out,
                                                emg_error *err);

/* The predictor of gyro `index`'s running monitor (read-only, owned by the
 * set, valid until the monitor stops or the gyro is detached), or NULL. */
EMG_API const emg_avg *emg_bullet_monitor_predictor(const emg_bullet_gyros *set, int index);

/* Stop gyro `index`'s monitor (nothing if none runs). Returns
 * EMG_ERR_INVALID for a bad index. Detach stops it too. */
EMG_API emg_status emg_bullet_monitor_stop(emg_bullet_gyros *set, int index, emg_error *err);

/* Put gyro `index` in accurate mode (docs/accurate-mode.md): after every
 * internal substep its state is the core's RK4 over that substep
 * (emgyro/accurate.h, with `settings`, NULL for
 * emg_accurate_settings_default(), copied) plus what the world's contacts
 * did to it, by defect correction against a copy of the gyro stepped alone
 * by Bullet in the set's private btDiscreteDynamicsWorld: the contacts'
 * load (force and torque, from the difference of the world's substep and
 * the copy's) is held constant over the substep in both the core's
 * integration and a second substep of the copy, and the body ends at
 * core_loaded(x_n) + (engine(x_n) - copy_loaded(x_n)), the orientation
 * composed on the rotation group. The post-tick callback does it (x_n is
 * saved by the pre-tick), so a program calling stepSimulation as usual,
 * with any maxSubSteps, gets it with no extra call; a program with its own
 * callbacks gets it from emg_bullet_post_tick. The other bodies still feel
 * the gyro through Bullet's own contact solve. Enabling again replaces the
 * settings and copies the body afresh. Cost per internal substep and gyro:
 * one lone substep of Bullet (two in a substep with contacts) plus n RK4
 * steps, n = emg_accurate_substeps (about 0.08 rad of motion per substep by
 * default: 7 at 60 Hz on a 20 rad/s top). An accurate gyro is not counted
 * against Bullet's rotation cap (its rotation is the core's).
 * Handles a fixed gyro whose body has exactly one btPoint2PointConstraint
 * to a static body, holding the body's point O at the fixed point, and
 * contacts (core: emg_accurate_advance about O), and a free gyro with
 * contacts only (core: the free rigid body, emg_accurate_advance_free).
 * Refuses (EMG_ERR_UNSUPPORTED, field "gyros[i].<what>" with the reason):
 * another constraint on the body, or a fixed gyro without its point
 * constraint ("body.constraints"), a static or kinematic body ("body"), a
 * body that may sleep ("body.activation_state": Bullet stops integrating a
 * body slower than its sleeping thresholds for 2 s, while the correction
 * would still move it; attach sets DISABLE_DEACTIVATION), what plain
 * Bullet does to the body that the core's step would drop: damping set
 * after attach ("body.damping") or a linear or angular factor other than
 * (1, 1, 1) ("body.linear_factor", "body.angular_factor"), the message
 * naming the value, or Bullet's additional damping of slow bodies
 * (btRigidBodyConstructionInfo::m_additionalDamping, fixed when the body
 * is built: "body.additional_damping"; read through the body's serialized
 * form, about 55 us a call); a world whose solver is not
 * btSequentialImpulseConstraintSolver ("world.solver");
 * EMG_ERR_INVALID for a bad index, bad settings (their field), a point
 * constraint away from O ("fixed_point_world", 1e-9 (1 + |O|) m);
 * EMG_ERR_NOMEM. The copy takes the body's mass, inertia and flags now
 * (enable again after changing them; emg_bullet_validate reports it), and
 * the body's gravity, the world's solver info and the constraint's
 * settings at every substep. A constraint added, a deactivation allowed,
 * or damping, a factor or a kinematic flag set after enable is recorded at
 * the next substep (emg_bullet_status, same fields) and the body keeps
 * Bullet's step. */
EMG_API emg_status emg_bullet_accurate_enable(emg_bullet_gyros *set, int index, const emg_accurate_settings *settings,
                                              emg_error *err);

/* Leave accurate mode (nothing if not in it): the copy is deleted, and the
 * private world with the last one. EMG_ERR_INVALID for a bad index. Detach
 * and destroy do it too. */
EMG_API emg_status emg_bullet_accurate_disable(emg_bullet_gyros *set, int index, emg_error *err);

/* RK4 substeps the last internal substep of gyro `index` took in accurate
 * mode; 0 if it is not in accurate mode or has not stepped, or for a bad
 * index. */
EMG_API int emg_bullet_accurate_substeps(const emg_bullet_gyros *set, int index);

/* Build the paper's gyro in `world` from def: a body with its origin at the
 * centre of mass O + R (0,0,z_G), mass m and inertia diag(A - m z_G^2,
 * A - m z_G^2, C) (parallel axes), orientation state0.q, angular velocity
 * R w_body, linear velocity w_world x (centre of mass - O), the implicit
 * gyroscopic flag added to its flags, deactivation off, no damping; and,
 * when def->fixed, a btPoint2PointConstraint between it and the static world at O with its own
 * ERP and CFM (setParam BT_CONSTRAINT_ERP / BT_CONSTRAINT_CFM). Both are
 * added to the world; *built_out owns them (emg_bullet_destroy_gyro). Does
 * not attach: pass built_out->body to emg_bullet_attach. Returns
 * EMG_ERR_INVALID naming the field (NULL world/def/model/built_out, a def
 * not made by emg_bullet_build_def_default ("def"), invalid model,
 * non-finite or zero quaternion, non-finite w_body or O, `fixed` not 0 or
 * 1, ERP outside [0,1], CFM < 0), EMG_ERR_NOMEM. Nothing is created on
 * failure. */
EMG_API emg_status emg_bullet_build_gyro(btDiscreteDynamicsWorld *world, const emg_bullet_build_def *def,
                                         emg_bullet_built *built_out, emg_error *err);

/* Remove what emg_bullet_build_gyro made from `world` and delete it; zeroes
 * *built. Detach the body first. Accepts a zeroed *built. */
EMG_API void emg_bullet_destroy_gyro(btDiscreteDynamicsWorld *world, emg_bullet_built *built);

} /* extern "C" */

#endif
