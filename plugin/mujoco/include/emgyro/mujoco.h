/* emgyro/mujoco.h: the MuJoCo adapter (MuJoCo 2.2.x, mjtNum = double).
 * Adds the electromagnetic gyro's forces and torques (docs/physics.md) to
 * bodies of an existing mjModel/mjData, at every evaluation of the
 * dynamics: once per mj_step with the Euler and implicit integrators, at
 * each of the four stages with RK4.
 *
 * In a few lines:
 *
 *     emg_mujoco_gyros *gyros;
 *     emg_mujoco_gyros_create(m, d, &gyros, &err);        // once per mjData
 *     emg_mujoco_attach_def def = emg_mujoco_attach_def_default();
 *     def.model = &model; def.body_id = mj_name2id(m, mjOBJ_BODY, "top");
 *     emg_mujoco_attach(gyros, &def, &index, &err);
 *     for (;;) {
 *         mj_step(m, d);                                  // forces added inside
 *         if (emg_mujoco_check(gyros, &err) != EMG_OK) break;
 *     }
 *     emg_mujoco_gyros_destroy(gyros);                    // before m and d go
 *
 * The hook: MuJoCo 2.2 calls one global function pointer, mjcb_passive,
 * from mj_passive in every evaluation. The first set created installs one
 * dispatcher there (remembering the callback that was installed before,
 * which it calls first, on every evaluation); the dispatcher adds the
 * forces of every set created for the mjModel/mjData it is called with
 * (any number of models, data and sets at once) to d->qfrc_passive; the
 * last set destroyed puts the previous callback back.
 *
 * How each term acts, in the joint's generalized coordinates:
 * - ball joint at O: the three dofs are the angular velocity in the body
 *   frame, so the generalized force is the core's torque about O in body
 *   axes (emg_torque_terms), added to qfrc_passive;
 * - free joint: the force [N, world] on the body origin O and the torque
 *   about O in body axes (the Lorentz force at the charge with the charge's
 *   true velocity, the weight when it is not MuJoCo's gravity, the
 *   Newtonian, dissipative and user terms as couples, the Newtonian one
 *   with the inertia about the centre of mass);
 * - weight: by MuJoCo's gravity (EMG_MUJOCO_WEIGHT_MODEL_GRAVITY: the
 *   model's opt.gravity must be (0, 0, -g)), or added by the dispatcher
 *   (EMG_MUJOCO_WEIGHT_FORCE: opt.gravity must be zero), for gyros of one
 *   model with different g.
 *
 * What a gyro's body must be: a child of the world body with exactly one
 * joint, ball or free; the joint at the body origin O for a free joint, at
 * O for a ball joint; the inertial frame not rotated (body_iquat identity)
 * with the centre of mass at O + (0, 0, z_G) in body axes; mass m and
 * inertia (A - m z_G^2, A - m z_G^2, C); no joint stiffness, dof damping,
 * armature or friction loss (those would change the gyro's equations).
 * emg_mujoco_build writes such a model for the paper's gyros. Any other
 * body (any joints, anywhere in the tree) takes the general-body effects
 * through emgyro/mujoco_body.h, in the same sets.
 *
 * Thread-safety: mjcb_passive is one pointer for the whole process. The
 * dispatcher stays installed while any set lives; its list of sets is
 * replaced whole by emg_mujoco_gyros_create and emg_mujoco_gyros_destroy
 * (under a lock they and emg_mujoco_attach share) and published by an
 * atomic exchange, and a replaced list is freed only once no evaluation can
 * still read it. So sets may be created and destroyed in any thread while
 * other threads step their own mjData (each with its own sets): those
 * steps keep every force. What stays the caller's: a set is used (attach,
 * step, check, read, destroy) by one thread at a time, not while its own
 * mjData is being stepped, and never from inside an evaluation (a
 * callback); the first create and the last destroy write mjcb_passive, so
 * a program's own mjcb_passive is installed before the first set or after
 * the last. Nothing is allocated in an evaluation.
 */
#ifndef EMGYRO_MUJOCO_H
#define EMGYRO_MUJOCO_H

#include "emgyro/export.h"

#include <mujoco/mujoco.h>
#include "emgyro/model.h"
#include "emgyro/oracle.h"
#include "emgyro/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A set of gyros attached to bodies of one mjModel/mjData pair. Opaque;
 * owns copies of the attached models, never the mjModel or mjData. */
typedef struct emg_mujoco_gyros emg_mujoco_gyros;

/* How a gyro's weight reaches the body. */
typedef enum emg_mujoco_weight {
    EMG_MUJOCO_WEIGHT_MODEL_GRAVITY = 0, /* MuJoCo's opt.gravity applies it (it must be (0, 0, -g), relative 1e-12) */
    EMG_MUJOCO_WEIGHT_FORCE = 1          /* the dispatcher adds -m g Z [N, world] at the centre of mass
                                            (opt.gravity must be zero) */
} emg_mujoco_weight;

/* What to attach: fill from emg_mujoco_attach_def_default(). */
typedef struct emg_mujoco_attach_def {
    const emg_model *model;   /* required: validated model, copied at attach (perturb_ctx is not copied:
                                      it must outlive the attachment) */
    int body_id;              /* required: the body's id in the set's mjModel (mj_name2id), >= 1 */
    emg_mujoco_weight weight; /* how the weight acts (default EMG_MUJOCO_WEIGHT_MODEL_GRAVITY) */
} emg_mujoco_attach_def;

/* What emg_mujoco_read reports for one gyro, in the core's conventions. */
typedef struct emg_mujoco_reading {
    emg_state state;           /* t = d->time; body-to-world quaternion; w_body [rad/s] about O (for a ball
                                      joint, MuJoCo's qvel in the body frame; the body's world rotation is
                                      body_quat * qpos) */
    double euler[3];           /* rad: z-x-z (psi, theta, phi) of state.q */
    emg_invariants invariants; /* energy, C wz, p_psi of `state` about O */
    double point_o_world[3];   /* m, world: the fixed point (ball joint) or the body origin (free joint) */
    int free;                  /* 1 for a free joint, 0 for a ball joint */
} emg_mujoco_reading;

/* One gyro for emg_mujoco_build. */
typedef struct emg_mujoco_build_gyro {
    const emg_model *model;      /* required: validated model (not retained) */
    emg_state state0;            /* initial orientation (body to world) and w_body [rad/s, body] about O */
    double fixed_point_world[3]; /* m, world: O (for a free body, where O starts; it starts at rest) */
    int fixed;                   /* 1: ball joint at O; 0: free joint */
} emg_mujoco_build_gyro;

/* Parameters for emg_mujoco_build: fill from emg_mujoco_build_def_default(). */
typedef struct emg_mujoco_build_def {
    const emg_mujoco_build_gyro *gyros; /* required: gyro_count gyros (not retained) */
    int gyro_count;                     /* >= 1 */
    mjtIntegrator integrator;           /* mjINT_EULER (default), mjINT_RK4 or mjINT_IMPLICIT */
    double timestep;                    /* s, > 0: opt.timestep (default 1e-3) */
    int nstack; /* mjtNums of the mjData's stack (MJCF <size nstack>, with njmax = nconmax = 0), >= 0; 0
                   (default): MuJoCo's sizes (a stack of 1.5e6, 12 MB, for these models); a step takes about
                   13.4 nv^2 with mjINT_IMPLICIT, under nv^2 with the others (nv = 3 gyro_count) */
} emg_mujoco_build_def;

/* The stages emg_mujoco_build turns off in its model's opt.disableflags:
 * contacts, the constraint solver, sensors and actuation. Its model has no
 * geom, equality, limit, friction loss, sensor or actuator, so they could
 * only compute nothing, and the results are the same bit for bit with them
 * on (a test steps both). Only that model: the adapter never changes the
 * flags of a model a set is created for. */
#define EMG_MUJOCO_BUILD_DISABLEFLAGS (mjDSBL_CONTACT | mjDSBL_CONSTRAINT | mjDSBL_SENSOR | mjDSBL_ACTUATION)

/* Defaults: model NULL, body_id -1, weight by the model's gravity. */
EMG_API emg_mujoco_attach_def emg_mujoco_attach_def_default(void);

/* Defaults: no gyros, mjINT_EULER, timestep 1e-3 s. */
EMG_API emg_mujoco_build_def emg_mujoco_build_def_default(void);

/* Check that the MuJoCo in use has mjtNum = double (also a compile-time
 * check in the adapter) and that the library's mj_version() matches the
 * header's mjVERSION_HEADER. Returns EMG_OK or EMG_ERR_UNSUPPORTED (field
 * "mujoco", naming both versions). emg_mujoco_gyros_create and
 * emg_mujoco_build call it. */
EMG_API emg_status emg_mujoco_check_build(emg_error *err);

/* Create an empty set for the pair (m, d) (neither owned; both must outlive
 * the set) and register it with the dispatcher, installing the dispatcher
 * in mjcb_passive if it is the first set. Allocates; *set_out is NULL on
 * failure. Safe while other threads step (see the file comment). Returns EMG_OK,
 * EMG_ERR_INVALID (NULL m, d or set_out), EMG_ERR_UNSUPPORTED (see
 * emg_mujoco_check_build) or EMG_ERR_NOMEM. */
EMG_API emg_status emg_mujoco_gyros_create(const mjModel *m, mjData *d, emg_mujoco_gyros **set_out, emg_error *err);

/* Unregister and free the set; when it was the last set, put back the
 * mjcb_passive that was installed before the first set (only if the
 * dispatcher is still the one installed: a callback installed over it is
 * left alone). Accepts NULL. Safe while other threads step their own
 * mjData (see the file comment); waits for the evaluations running at the
 * call to leave the dispatcher. */
EMG_API void emg_mujoco_gyros_destroy(emg_mujoco_gyros *set);

/* Attach a gyro to body def->body_id (see the file comment for what the
 * body must be). *index_out (may be NULL) receives its index in the set
 * (0, 1, ... in attach order). Allocates only when the set grows. Refuses
 * with EMG_ERR_INVALID and `field` naming what is wrong: NULL set, def or
 * model ("model"), a model that fails emg_model_validate ("model.<field>"),
 * a body id out of range ("body_id"), a body already in the set or in
 * another set of the same mjData ("body_id", naming the body and the other
 * set: it would get its forces twice), a body
 * that is not a child of the world ("body_parentid"), a body without
 * exactly one joint ("body_jntnum"), a joint that is neither ball nor free
 * ("jnt_type"), a ball joint away from the body origin or a free joint
 * ("jnt_pos"), joint stiffness ("jnt_stiffness"), dof damping, armature or
 * friction loss ("dof_damping", "dof_armature", "dof_frictionloss"), a
 * mass, inertia, centre of mass or inertial rotation that do not match
 * the model ("body_mass", "body_inertia", "body_ipos", "body_iquat",
 * relative 1e-9), a gravity that does not match the weight mode
 * ("opt.gravity"), an unknown weight mode ("weight"); EMG_ERR_NOMEM.
 * Nothing changes on failure. */
EMG_API emg_status emg_mujoco_attach(emg_mujoco_gyros *set, const emg_mujoco_attach_def *def, int *index_out,
                                     emg_error *err);

/* Number of gyros attached. */
EMG_API int emg_mujoco_gyro_count(const emg_mujoco_gyros *set);

/* The body id of gyro `index`, or -1 for a bad index. */
EMG_API int emg_mujoco_body(const emg_mujoco_gyros *set, int index);

/* The first problem since the set was created or last checked, and clears
 * it. Call after mj_step. A reset by MuJoCo comes first: MuJoCo resets an
 * mjData whose qpos, qvel or qacc is NaN, infinite or above 1e10
 * (mj_checkPos, mj_checkVel, mj_checkAcc, counted in
 * d->warning[mjWARN_BADQPOS / BADQVEL / BADQACC].number): EMG_ERR_NONFINITE,
 * field "mujoco", "MuJoCo reset the simulation (bad qacc at DOF k at t =
 * ... s; ...)", and the check sets those three counters back to 0 so that
 * the next reset is reported again. Else a problem of an evaluation (a
 * non-finite qpos or qvel of a gyro's body: the dispatcher then adds
 * nothing for that gyro in that evaluation): EMG_ERR_NONFINITE (field
 * "gyros", naming the gyro and the time; for a body of
 * emg_mujoco_attach_body (emgyro/mujoco_body.h) whose pose or loads the
 * core refuses, field "bodies", naming the body). EMG_OK when there was none;
 * EMG_ERR_INVALID for a NULL set. */
EMG_API emg_status emg_mujoco_check(emg_mujoco_gyros *set, emg_error *err);

/* The step-size warning, or NULL: each emg_mujoco_check (and so each
 * emg_mujoco_step) notes h Q B l^2 / A [rad per step] of the set's fastest
 * Lorentz term (h = the model's opt.timestep; A about O for a ball joint,
 * about the centre of mass for a free one: the rate at which the term
 * turns the body-frame angular velocity), and past 0.5 this names the
 * gyro, the rate, the largest ratio seen and the step that would bring it
 * to 0.5. The string is owned by the set; it stays until the set goes. */
EMG_API const char *emg_mujoco_warning(const emg_mujoco_gyros *set);

/* For a program that owns the whole process (the emgyro command calls it
 * at start-up; the library itself never does, as MuJoCo's handlers are
 * process-wide): install MuJoCo's mju_user_warning and mju_user_error so
 * that MuJoCo writes nothing on standard output and no MUJOCO_LOG.TXT in
 * the working folder. The handlers that were installed before are called
 * first (chained). A warning during emg_mujoco_step becomes part of that
 * step's error when the step fails (a reset), or goes to stderr
 * ("emgyro: MuJoCo warning: ..."); any other warning goes to stderr. An
 * error (which MuJoCo cannot return from) during emg_mujoco_step jumps
 * back to it, which fails; anywhere else `fatal(message)` is called (it
 * must not return; NULL: the message on stderr and exit status 1). Call
 * from one thread, before any MuJoCo call runs; a second call only
 * replaces `fatal`. Not thread-safe. */
EMG_API void emg_mujoco_messages_capture(void (*fatal)(const char *message));

/* mj_step(m, d) of the set's pair, then emg_mujoco_check; with
 * emg_mujoco_messages_capture installed, MuJoCo's warning text is added to
 * a reset's error ("...: MuJoCo: Nan, Inf or huge value in QACC ..."), and
 * a MuJoCo error in the step returns EMG_ERR_UNSUPPORTED (field "mujoco",
 * MuJoCo's message) instead of ending the process: the mjData is then in
 * an unknown state and every later emg_mujoco_step of the set returns
 * EMG_ERR_UNSUPPORTED (delete the mjData). Returns as emg_mujoco_check, or
 * EMG_ERR_INVALID for a NULL set. */
EMG_API emg_status emg_mujoco_step(emg_mujoco_gyros *set, emg_error *err);

/* Number of evaluations (calls of the dispatcher for this set's mjData)
 * since the set was created: 1 per mj_step with Euler or implicit, 4 with
 * RK4, 1 per mj_forward. */
EMG_API long emg_mujoco_evaluations(const emg_mujoco_gyros *set);

/* Read gyro `index` from the set's mjData (qpos, qvel, time) into *out.
 * No allocation, no MuJoCo call. EMG_ERR_INVALID for a bad index,
 * EMG_ERR_NONFINITE if the state is not finite (out is then unwritten). */
EMG_API emg_status emg_mujoco_read(const emg_mujoco_gyros *set, int index, emg_mujoco_reading *out, emg_error *err);

/* The generalized force [ball: N m, body axes, about O; free: N world then
 * N m body about O, 6 values; the unused values zero] that the dispatcher
 * adds for gyro `index` at the mjData's current qpos, qvel and time, for
 * the terms `terms` (an OR of emg_term; EMG_TERM_GRAVITY counts only in
 * EMG_MUJOCO_WEIGHT_FORCE mode, as the dispatcher adds the weight only
 * then). Returns as emg_mujoco_read. */
EMG_API emg_status emg_mujoco_generalized_force(const emg_mujoco_gyros *set, int index, unsigned terms, double qfrc[6],
                                                emg_error *err);

/* Build a model of the paper's gyros (and only them): MJCF written to a
 * virtual file system and compiled by mj_loadXML, headless. MuJoCo 2.2.2's
 * compiler costs O(gyro_count^2) (mj_setConst: about 1.5 s for 2000 gyros,
 * 7 s for 4000; docs/mujoco.md, "Cost"). Gyro i is the
 * body "gyro<i>", a child of the world at fixed_point_world, with the
 * joint "gyro<i>_joint" (ball, or free when fixed = 0) at its origin O and
 * its inertial frame at (0, 0, z_G): mass m, diaginertia (A - m z_G^2,
 * A - m z_G^2, C); no geoms; with def->nstack > 0 that stack and
 * njmax = nconmax = 0 (no room for constraint rows or contacts, which this
 * model cannot have), else MuJoCo's sizes; opt.disableflags =
 * EMG_MUJOCO_BUILD_DISABLEFLAGS. opt.integrator and
 * opt.timestep from def; opt.gravity (0, 0, -g) when every gyro has the
 * same g, else zero (attach then with EMG_MUJOCO_WEIGHT_FORCE). The mjData
 * holds each gyro's initial state (qpos = state0.q, qvel = state0.w_body;
 * a free body at rest at O) and time state0.t of gyro 0, after mj_forward.
 * *model_out (free with mj_deleteModel) and *data_out (mj_deleteData) are
 * the caller's; both NULL on failure. body_ids_out (may be NULL) receives
 * gyro_count body ids. Does not attach. Returns EMG_OK; EMG_ERR_INVALID
 * naming the field (NULL def/gyros/outputs, gyro_count < 1 ("gyro_count"),
 * an invalid model ("gyros[i].model..."), non-finite or zero quaternion
 * ("gyros[i].state0.q"), non-finite w_body or O, fixed not 0 or 1, an
 * unknown integrator ("integrator"), timestep <= 0, nstack < 0); EMG_ERR_UNSUPPORTED;
 * EMG_ERR_NOMEM; EMG_ERR_PARSE with MuJoCo's message if it refuses the
 * model. */
EMG_API emg_status emg_mujoco_build(const emg_mujoco_build_def *def, mjModel **model_out, mjData **data_out,
                                    int *body_ids_out, emg_error *err);

/* Fill def->A, def->C, def->mass and def->com_offset from body body_id of
 * m, taking O at the body origin: mass = body_mass, z_G = body_ipos z,
 * A = I_xx + m z_G^2, C = I_zz. Other fields of *def are left as they are.
 * Refuses (EMG_ERR_INVALID) a NULL m or def, a body id out of range
 * ("body_id"), a centre of mass off the body z axis ("body_ipos"), a
 * rotated inertial frame ("body_iquat") or an inertia that is not
 * (I, I, C) ("body_inertia"), relative 1e-9. The result still goes
 * through emg_model_init. */
EMG_API emg_status emg_mujoco_model_def_from_body(const mjModel *m, int body_id, emg_model_def *def, emg_error *err);

/* MuJoCo's name of an integrator ("Euler", "RK4", "implicit"), or NULL. */
EMG_API const char *emg_mujoco_integrator_name(mjtIntegrator integrator);

#ifdef __cplusplus
}
#endif
#endif
