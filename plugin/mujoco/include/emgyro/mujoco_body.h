/* emgyro/mujoco_body.h: the electromagnetic effects (emgyro/body.h) on any
 * body of an existing MuJoCo model, through the sets and the mjcb_passive
 * dispatcher of emgyro/mujoco.h.
 *
 *     emg_body_def body = emg_body_def_default();
 *     int b = mj_name2id(m, mjOBJ_BODY, "rotor");
 *     emg_mujoco_body_def_from_body(m, b, &body, &err); // mass, inertia, G, gravity
 *     body.charge = 1e-3; body.charge_body[2] = 0.1; body.field_world[2] = 1.0;
 *     emg_mujoco_body_def def = emg_mujoco_body_def_default();
 *     def.body_name = "rotor";
 *     def.body = &body;
 *     emg_mujoco_attach_body(gyros, &def, &index, &err);
 *
 * The body may be anywhere in the kinematic tree with any joints (hinge,
 * slide, ball, free, several) or none (welded to a parent that moves), with
 * the model's own joint stiffness, damping, armature and friction loss
 * (MuJoCo applies those). At every evaluation (each RK4 stage included) the
 * dispatcher reads the pose from d->xpos/xquat (the body frame, not the
 * inertial frame), the origin's velocity and the angular velocity in world
 * axes (mj_objectVelocity, mjOBJ_XBODY), time d->time, computes
 * emg_body_loads_all, and adds the generalized force J^T f of the force at
 * G and the couple about G to d->qfrc_passive by walking the body's
 * ancestor dofs (dof_parentid, cdof): O(depth), not O(nv).
 */
#ifndef EMGYRO_MUJOCO_BODY_H
#define EMGYRO_MUJOCO_BODY_H

#include "emgyro/export.h"

#include "emgyro/body.h"
#include "emgyro/mujoco.h"
#include "emgyro/tolerance.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Relative tolerance with which attach compares the def's mass, inertia
 * tensor and centre of mass to the model's (gravity: EMG_GRAVITY_REL_TOL
 * of |opt.gravity|). */
#define EMG_MUJOCO_BODY_MATCH_TOL EMG_MASS_REL_TOL

/* What emg_mujoco_attach_body attaches: fill from
 * emg_mujoco_body_def_default() (which sets `guard`). */
typedef struct emg_mujoco_body_def {
    int body_id;              /* the body's id in the set's mjModel (>= 1), or -1 (default): by body_name */
    const char *body_name;    /* the body's name (read when body_id = -1); not retained */
    const emg_body_def *body; /* required: the body's def, copied at attach (perturb_ctx is not copied: it
                                 must outlive the attachment) */
    int guard;                /* set by emg_mujoco_body_def_default(); attach refuses a def without it */
} emg_mujoco_body_def;

/* Defaults: body_id -1, body_name NULL, body NULL, and the guard. */
EMG_API emg_mujoco_body_def emg_mujoco_body_def_default(void);

/* Fill the engine-known fields of *def (start from emg_body_def_default())
 * from body body_id of m: mass = body_mass [kg], principal_moments =
 * body_inertia [kg m^2], principal_axes_body = the rotation of body_iquat
 * (inertial frame -> body frame), com_body = body_ipos [m, body frame],
 * gravity_world = opt.gravity [m/s^2] (zero when opt.disableflags has
 * mjDSBL_GRAVITY), engine_applies_weight = 1. The other fields are left as
 * they are. Refuses (EMG_ERR_INVALID) a NULL m or def ("m", "def"), a body
 * id out of range or the world body ("body_id"), a body without mass
 * ("body_mass", naming the body). Returns EMG_OK or EMG_ERR_INVALID. */
EMG_API emg_status emg_mujoco_body_def_from_body(const mjModel *m, int body_id, emg_body_def *def, emg_error *err);

/* Attach the body def->body_id (or the one named def->body_name) of the
 * set's mjModel with the effects of *def->body. *index_out (may be NULL)
 * receives its index among the set's attached bodies (0, 1, ... in attach
 * order; apart from the gyros' indices). Allocates only when the set grows.
 * Refuses with EMG_ERR_INVALID, the message naming the body by name:
 * NULL set or def ("set", "def"); a def not made by
 * emg_mujoco_body_def_default ("def"); NULL body ("body"); a name no body
 * has ("body_name"); an id out of range or the world body ("body_id"); a
 * mocap body ("body_mocapid": MuJoCo sets its pose, a force does nothing);
 * a body with no dof in itself or any ancestor ("body_weldid": welded to
 * the world); passive forces disabled ("opt.disableflags": mjcb_passive is
 * then never called); a def emg_body_validate refuses ("body.<field>"); an
 * engine-known field that differs from the model's beyond
 * EMG_MUJOCO_BODY_MATCH_TOL or EMG_GRAVITY_REL_TOL ("body.mass", "body.principal_moments" (the
 * inertia tensor differs, its moments too), "body.principal_axes_body" (the
 * same moments, other axes), "body.com_body", "body.gravity_world", both
 * values in the message); engine_applies_weight = 0 while MuJoCo's gravity
 * is on ("body.engine_applies_weight": the weight would count twice; with
 * MuJoCo's gravity zero or disabled, 0 makes the dispatcher add m g at G
 * for the def's own gravity_world); a body already in this or another set
 * of the same mjData, as a gyro or a body ("body_id"); EMG_ERR_NOMEM.
 * Nothing changes on failure. */
EMG_API emg_status emg_mujoco_attach_body(emg_mujoco_gyros *set, const emg_mujoco_body_def *def, int *index_out,
                                          emg_error *err);

/* Number of bodies attached with emg_mujoco_attach_body (0 for NULL). */
EMG_API int emg_mujoco_body_count(const emg_mujoco_gyros *set);

#ifdef __cplusplus
}
#endif
#endif
