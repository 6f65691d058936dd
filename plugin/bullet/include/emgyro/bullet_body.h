/* emgyro/bullet_body.h: the electromagnetic effects on any btRigidBody of
 * a set's world (docs/bullet.md, "Any rigid body"), with the core's
 * general body (emgyro/body.h).
 *
 * Bullet stores a rigid body in its principal frame at the centre of mass
 * G: the body frame's origin is G (getCenterOfMassTransform), its axes are
 * the principal axes, getLocalInertia holds the principal moments. The
 * body keeps its own constraints, damping and gravity (any direction: a
 * Y-up world with gravity (0, -10, 0) works as it is). The loads
 * (emg_body_loads_all) are added once per internal substep by the set's
 * pre-tick and taken back out by its post-tick, as the gyros' are.
 *
 * Usage:
 *     emg_body_def bd = emg_body_def_default();
 *     emg_bullet_body_def_from_body(rigid_body, &bd, &err);  // mass, inertia, gravity
 *     bd.charge = 1e-3; bd.charge_body[1] = 0.1; bd.field_world[0] = 2;  // what Bullet does not know
 *     emg_bullet_body_def d = emg_bullet_body_def_default();
 *     d.rigid_body = rigid_body; d.body = &bd;
 *     emg_bullet_attach_body(set, &d, &index, &err);
 */
#ifndef EMGYRO_BULLET_BODY_H
#define EMGYRO_BULLET_BODY_H

#include "emgyro/body.h"
#include "emgyro/bullet.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What emg_bullet_attach_body attaches: made by emg_bullet_body_def_default() only. */
typedef struct emg_bullet_body_def {
    btRigidBody *rigid_body;  /* a dynamic body in the set's world; not owned, must outlive its attachment */
    const emg_body_def *body; /* the body's emgyro definition; copied at attach (not retained) */
    int guard;                /* set by emg_bullet_body_def_default(); attach refuses a def without it */
} emg_bullet_body_def;

/* A def with no body (both pointers NULL) and the guard set. */
EMG_API emg_bullet_body_def emg_bullet_body_def_default(void);

/* Fill the engine-known fields of `def` (which must come from
 * emg_body_def_default()) from `rigid_body`: mass 1 / getInvMass() [kg],
 * principal moments getLocalInertia() [kg m^2], principal axes the body
 * axes, G at the body origin (0, 0, 0), gravity_world the body's own
 * getGravity() [m/s^2, world] and engine_applies_weight 1 (Bullet applies
 * m g). The user's fields are left as they are. Returns EMG_OK, or
 * EMG_ERR_INVALID (def unchanged) for a NULL pointer ("body", "def"), a
 * def not made by emg_body_def_default ("def"), or a static or kinematic
 * body ("body": a force does not move it). */
EMG_API emg_status emg_bullet_body_def_from_body(const btRigidBody *rigid_body, emg_body_def *def, emg_error *err);

/* Attach def->rigid_body with a copy of *def->body to `set`; *index_out
 * (if not NULL) gets the body's index (0, 1, ... in attach order; -1 on
 * failure). From the next substep, each internal substep's pre-tick adds
 * the force at G and the couple about G of emg_body_loads_all (world) at
 * the body's pose (getCenterOfMassTransform, getLinearVelocity at G,
 * getAngularVelocity) and the set's time, by applyCentralForce and
 * applyTorque; the post-tick puts the accumulators back. A sleeping body
 * gets nothing (Bullet does not step it); emg_bullet_validate checks again
 * what attach checked. Refuses with EMG_ERR_INVALID,
 * changing nothing: a NULL set ("set") or def ("def"), a def not made by
 * emg_bullet_body_def_default ("def"), a NULL rigid_body ("rigid_body") or
 * body ("body"), a static or kinematic body or one not in the set's world
 * ("rigid_body"), a linear or angular factor component other than 0 or 1
 * ("rigid_body.linear_factor", "rigid_body.angular_factor": the post-tick's
 * restore would scale the program's own forces), a def emg_body_validate
 * refuses ("body.<field>"), engine-known fields that differ from Bullet's
 * beyond EMG_MASS_REL_TOL (mass, moments, axes, G) or EMG_GRAVITY_REL_TOL
 * ("body.<field>", both values in the message), a body already attached
 * to a set as a gyro or a body ("rigid_body"), or world user info set by
 * someone else ("world.user_info"). EMG_ERR_NOMEM when out of memory. */
EMG_API emg_status emg_bullet_attach_body(emg_bullet_gyros *set, const emg_bullet_body_def *def, int *index_out,
                                          emg_error *err);

/* Detach body `index` (its accumulators as the program left them).
 * EMG_ERR_INVALID ("index") for an index that is not attached. */
EMG_API emg_status emg_bullet_detach_body(emg_bullet_gyros *set, int index, emg_error *err);

/* The number of bodies attached to `set` by emg_bullet_attach_body (0 for NULL). */
EMG_API int emg_bullet_body_count(const emg_bullet_gyros *set);

#ifdef __cplusplus
}
#endif
#endif
