/* emgyro/body.h: the electromagnetic effects on any rigid body, as an
 * engine stores it (docs/physics.md section 10).
 *
 * The body has any mass, any inertia (principal moments and principal
 * axes), its centre of mass G anywhere in its body frame, a point charge at
 * a point fixed in that frame, and lives in a world with any gravity vector.
 * "Body frame" is the frame the engine stores the body in (ODE and Bullet:
 * origin at G; MuJoCo: xpos/xmat, not the inertial frame); "world" is the
 * engine's world frame. SI units throughout.
 *
 * Usage: fill an emg_body_def (start from emg_body_def_default), call
 * emg_body_init once; the emg_body it fills is read-only and may be shared.
 * At every force evaluation, fill an emg_body_pose from the engine's state
 * and call emg_body_loads; apply its force at G and its couple (or move both
 * to the point the engine wants with emg_body_couple_at).
 *
 * The paper's symmetric gyro is the special case emg_body_is_symmetric_top
 * recognises; emg_body_to_model_def turns it into today's emg_model_def
 * (for the Euler angles, the averaged predictor and the oracle).
 */
#ifndef EMGYRO_BODY_H
#define EMGYRO_BODY_H

#include "emgyro/export.h"

#include "emgyro/model.h"
#include "emgyro/status.h"

#ifdef __cplusplus
extern "C" {
#endif

struct emg_body;

/* Relative round-off emg_body_init allows in the triangle inequality of
 * the principal moments (I_i <= (I_j + I_k)(1 + this)) and in the
 * orthonormality of the principal axes (|E^T E - 1| entries <= this):
 * single-precision engines store both to about 1e-7. */
#define EMG_BODY_ROUNDOFF 1e-6

/* Relative tolerance of emg_body_is_symmetric_top: two principal moments
 * are equal when |I_a - I_b| <= this * max(I), and a point is on the
 * symmetry axis when its distance from it is <= this * (|its offset from
 * G| + sqrt(max(I) / mass)). */
#define EMG_BODY_SYMMETRY_TOL 1e-9

/* The body's state as engines store it, at one force evaluation. */
typedef struct emg_body_pose {
    double t;                 /* s: time; passed to the user perturbation only */
    double origin_world[3];   /* m: the body frame's origin, world */
    double q[4];              /* unit quaternion (w, x, y, z), body frame to world (see rotation.h) */
    double v_origin_world[3]; /* m/s: velocity of the body frame's origin, world */
    double w_world[3];        /* rad/s: angular velocity, world axes */
} emg_body_pose;

/* A user perturbing couple. Called with the body, the pose and a context
 * pointer; must ADD its couple [N m, world axes] to couple_world[3] (the
 * caller's partial sum: do not overwrite it). Must be a pure function of
 * its arguments (integrators call it at intermediate states). */
typedef void emg_body_couple_fn(const struct emg_body *body, const emg_body_pose *pose, double couple_world[3],
                                void *ctx);

/* One body, as the user writes it. Make it with emg_body_def_default()
 * (which sets `guard`) and change what you need. */
typedef struct emg_body_def {
    /* what the engine knows */
    double mass;                   /* kg, > 0 */
    double principal_moments[3];   /* kg m^2: about G along the principal axes e_i; > 0, triangle inequality */
    double principal_axes_body[9]; /* rotation principal axes -> body frame, row-major: column i is e_i in
                                      the body frame; orthonormal, determinant +1 */
    double com_body[3];            /* m: G in the body frame */
    /* what the user adds */
    double charge;                    /* C: Q, any sign */
    double charge_body[3];            /* m: the charge's point in the body frame */
    double field_world[3];            /* T: uniform magnetic field B, world */
    double newtonian_lambda;          /* m^3 s^-2: lambda = G M of the Newtonian centre; 0: no centre */
    double newtonian_centre_world[3]; /* m: the Newtonian centre, world (a fixed point) */
    int has_pivot;                    /* 1: the body turns about a point fixed in the world (pivot_body), and
                                         the Newtonian couple is taken with the inertia about it, R from it
                                         (the paper's fixed-point gyro); 0: about G, R from G */
    double pivot_body[3];             /* m: the pivot in the body frame (read when has_pivot = 1) */
    double damping[3];                /* N m s: c_i, dissipative couple -c_i (w . e_i) e_i; >= 0 */
    double torque_principal[3];       /* N m: a constant couple, principal axes (the paper's tau3 is its axial part) */
    emg_body_couple_fn *perturb;      /* optional user perturbation (NULL: none); not owned */
    void *perturb_ctx;                /* passed to `perturb`; not owned, must outlive the body */
    double gravity_world[3];          /* m/s^2: the world's gravity vector g, any direction and magnitude */
    int engine_applies_weight;        /* 1: the engine's gravity applies m g; 0: the loads add m g at G */
    int guard;                        /* set by emg_body_def_default(); emg_body_init refuses a def without it */
} emg_body_def;

/* A validated body. Read-only after emg_body_init; the fields are public
 * for reading but only emg_body_init writes them. */
typedef struct emg_body {
    emg_body_def def;              /* the definition it was built from */
    double inertia_com_body[9];    /* kg m^2: inertia tensor about G, body frame, row-major (E diag(I) E^T) */
    double inertia_newton_body[9]; /* kg m^2: the Newtonian couple's inertia (about the pivot or G), body frame */
    double newton_ref_body[3];     /* m: the point R is measured from (the pivot or G), body frame */
    double damping_body[9];        /* N m s: the dissipative tensor sum_i c_i e_i e_i^T, body frame */
    double torque_body[3];         /* N m: the constant couple in the body frame */
} emg_body;

/* The loads of one body at one pose: a force at G and a couple about G. */
typedef struct emg_body_loads {
    double com_world[3];    /* m: G, where force_world acts */
    double force_world[3];  /* N: the Lorentz force plus the weight (when the engine does not apply it) */
    double couple_world[3]; /* N m, about G: Newtonian, dissipative and constant couples, the user
                               perturbation, and the Lorentz force's moment about G */
} emg_body_loads;

/* The paper's symmetric top taken from a body (emg_body_to_model_def). */
typedef struct emg_body_top {
    emg_model_def model_def;    /* today's model: O = the pivot (or G), body z the symmetry axis, Z up */
    double world_from_model[9]; /* rotation model world -> engine world (row-major); its third column is up */
    double body_from_model[9];  /* rotation model body frame -> engine body frame (row-major) */
    double origin_body[3];      /* m: O (the model's fixed point) in the engine's body frame */
} emg_body_top;

/* A def with every field at a neutral default: mass 1, principal moments
 * (1, 1, 1), principal axes the body axes, G at the body origin, no charge
 * (charge point at the origin), zero field, no Newtonian centre, no pivot,
 * no damping, no constant couple, no perturbation, gravity (0, 0, -9.81)
 * applied by the engine, and the guard. */
EMG_API emg_body_def emg_body_def_default(void);

/* Fill def->principal_moments [kg m^2] and def->principal_axes_body (a
 * rotation, determinant +1: column i is e_i in the body frame) from a
 * symmetric inertia tensor about G, body frame, row-major [kg m^2] (what
 * engines that store the whole tensor give), by the cyclic Jacobi method:
 * E diag(I) E^T is the tensor to round-off. For equal moments the axes are
 * one of the valid choices (the body axes for a diagonal tensor). Other
 * fields are left as they are. Refuses with EMG_ERR_INVALID (field "def" or
 * "inertia_body", the entries in the message) a NULL pointer, a non-finite
 * entry, a tensor not symmetric within EMG_BODY_ROUNDOFF of its largest
 * entry, or one with a principal moment <= 0; *def is then left as it was.
 * The triangle inequality is emg_body_validate's. */
EMG_API emg_status emg_body_def_set_inertia(emg_body_def *def, const double inertia_body[9], emg_error *err);

/* The inertia tensor about G [kg m^2, body frame, row-major] of `def`:
 * E diag(I) E^T from its principal_moments and principal_axes_body (the
 * tensor emg_body_init stores as inertia_com_body). No check: an adapter
 * compares a user's def with the engine's by it, as moments and axes are
 * not unique where moments are equal. */
EMG_API void emg_body_def_inertia_tensor(const emg_body_def *def, double inertia_body[9]);

/* Validate `def` without building a body. Refuses (EMG_ERR_INVALID, with
 * `err->field` naming the def field and the message its value and the
 * allowed range): a def not made by emg_body_def_default (field "def");
 * non-finite numbers; mass <= 0; a principal moment <= 0 or one larger than
 * the sum of the other two beyond EMG_BODY_ROUNDOFF; principal axes that
 * are not orthonormal within EMG_BODY_ROUNDOFF or have determinant -1 (a
 * reflection); a damping coefficient < 0; has_pivot or
 * engine_applies_weight other than 0 or 1. Returns EMG_OK or
 * EMG_ERR_INVALID. */
EMG_API emg_status emg_body_validate(const emg_body_def *def, emg_error *err);

/* Validate `def` (the checks of emg_body_validate) and build `body_out`
 * from it. On failure `body_out` is left untouched. Returns EMG_OK or
 * EMG_ERR_INVALID. */
EMG_API emg_status emg_body_init(emg_body *body_out, const emg_body_def *def, emg_error *err);

/* The loads of the terms `terms` (an OR of emg_term, emgyro/torque.h:
 * EMG_TERM_GRAVITY the weight, EMG_TERM_NEWTONIAN, EMG_TERM_LORENTZ,
 * EMG_TERM_DISSIPATIVE with the constant couple, EMG_TERM_PERTURB) on
 * `body` at `pose`, world frame, written to `loads_out`:
 * - Lorentz: F = Q (v_Q x B) at the charge r_Q = R charge_body from the
 *   origin, v_Q = v_origin + w x r_Q; the force at G and its moment about G;
 * - Newtonian: the couple 3 lambda / R^3 (n x I n), n the unit vector from
 *   the reference point (G, or the pivot) to the centre, R its distance, I
 *   the inertia about that point (no force: the first-order attraction is
 *   not part of the model);
 * - dissipative: -sum_i c_i (w . e_i) e_i plus the constant couple;
 * - weight: m g at G, unless the engine applies it.
 * Returns EMG_ERR_INVALID (field "pose.q", "pose.origin_world", ...) for a
 * non-finite pose or a quaternion whose norm is off 1 by more than 1e-6,
 * EMG_ERR_SINGULAR (field "newtonian_centre_world") when the Newtonian
 * centre is at the reference point; `loads_out` is then left untouched. */
EMG_API emg_status emg_body_loads_terms(const emg_body *body, const emg_body_pose *pose, unsigned terms,
                                        emg_body_loads *loads_out, emg_error *err);

/* Every term: emg_body_loads_terms(body, pose, EMG_TERM_ALL, loads_out, err). */
EMG_API emg_status emg_body_loads_all(const emg_body *body, const emg_body_pose *pose, emg_body_loads *loads_out,
                                      emg_error *err);

/* The couple [N m, world] that, with the same force [N, world] applied at
 * point_world [m] instead of at from_world, gives the same loads:
 * couple_at_point = couple + (from - point) x force. */
EMG_API void emg_body_couple_at(const double force_world[3], const double couple_world[3], const double from_world[3],
                                const double point_world[3], double couple_at_point_world[3]);

/* 1 if `body` is a symmetric top: two principal moments equal within
 * EMG_BODY_SYMMETRY_TOL, the charge point (and the pivot, if any) on the
 * symmetry axis through G (for a body with three equal moments, the axis
 * through G and the pivot, else G and the charge, else e_3). Otherwise 0,
 * with `why` (if not NULL) holding EMG_ERR_REFUSED, the field and what is
 * wrong. */
EMG_API int emg_body_is_symmetric_top(const emg_body *body, emg_error *why);

/* Today's emg_model_def of a symmetric top at `pose`, and the frames to go
 * between the two (emg_body_top). The model's O is the pivot (or G without
 * one), its body z the symmetry axis, its world Z the up direction -g/|g|
 * (world +Z when g = 0); the transverse moment is the mean of the two equal
 * ones, plus m |G - O|^2. The Newtonian centre becomes EMG_NEWTONIAN_LAMBDA
 * with R and the direction from O at `pose` (constant for a pivot; for a
 * free body the model holds them at this pose's values). Refuses with
 * EMG_ERR_REFUSED, naming the field, what the model lacks: not a symmetric
 * top (as emg_body_is_symmetric_top), unequal transverse damping
 * ("damping"), a transverse constant couple ("torque_principal"), a user
 * perturbation ("perturb": its callback type differs; set the model's own).
 * EMG_ERR_INVALID for a bad pose (as emg_body_loads_terms) or a model the
 * model's checks refuse (its field prefixed "model_def."). */
EMG_API emg_status emg_body_to_model_def(const emg_body *body, const emg_body_pose *pose, emg_body_top *top_out,
                                         emg_error *err);

/* The model state (emgyro/model.h) of the body at `pose`, for the model of
 * `top`: q = world_from_model^T R body_from_model (R the pose's rotation),
 * w_body = (R body_from_model)^T pose->w_world, t = pose->t. No check. */
EMG_API void emg_body_top_state(const emg_body_top *top, const emg_body_pose *pose, emg_state *state_out);

#ifdef __cplusplus
}
#endif
#endif
