/* emgyro/model.h: the electromagnetic gyro's parameters (immutable model)
 * and its mutable state (docs/physics.md sections 1-2).
 *
 * A dynamically symmetric body turns about a fixed point O on its symmetry
 * axis (body z). Body frame Oxyz along the principal axes at O; world frame
 * OXYZ with Z vertical, up. SI units throughout.
 *
 * Usage: fill an emg_model_def (start from emg_model_def_default), call
 * emg_model_init once; the emg_model it fills is then read-only and may be
 * shared by any number of states, threads and engine bodies.
 */
#ifndef EMGYRO_MODEL_H
#define EMGYRO_MODEL_H

#include "emgyro/export.h"

#include "emgyro/status.h"

#ifdef __cplusplus
extern "C" {
#endif

struct emg_model;
struct emg_state;

/* A user perturbing torque (docs/physics.md section 2, "tau"), added to the
 * built-in terms. Called with the model, the current state and a context
 * pointer; must ADD its torque [N m, body axes, about O] to out_body[3]
 * (which holds the caller's partial sum; do not overwrite it). Must be a
 * pure function of its arguments: integrators call it several times per
 * step, at intermediate states. */
typedef void emg_torque_fn(const struct emg_model *model, const struct emg_state *state, double out_body[3], void *ctx);

/* How the Newtonian centre of attraction is given. */
typedef enum emg_newtonian_spec {
    EMG_NEWTONIAN_NONE = 0,  /* no centre of attraction (N = 0) */
    EMG_NEWTONIAN_N = 1,     /* the coefficient N [s^-2] given directly */
    EMG_NEWTONIAN_LAMBDA = 2 /* N = 3 lambda / R^3 from lambda [m^3 s^-2] and distance R [m] */
} emg_newtonian_spec;

/* Parameters of one gyro, as the user writes them. Fill with
 * emg_model_def_default() and change what you need. */
typedef struct emg_model_def {
    double A;                      /* kg m^2: transverse moment of inertia about O (Ixx = Iyy), > 0 */
    double C;                      /* kg m^2: axial moment of inertia about O (Izz), > 0, C != A, C <= 2A */
    double mass;                   /* kg, > 0 */
    double com_offset;             /* m: z_G, centre of mass on the body z axis; any sign */
    double gravity;                /* m/s^2: g, weight m g along world -Z; >= 0 */
    double charge;                 /* C: point charge Q carried by the body; any sign */
    double charge_offset;          /* m: l, the charge's position on the body z axis */
    double field_world[3];         /* T: uniform magnetic field B, world frame */
    emg_newtonian_spec newtonian;  /* which of the next fields give N */
    double newtonian_N;            /* s^-2: N, for EMG_NEWTONIAN_N; any sign */
    double newtonian_lambda;       /* m^3 s^-2: lambda (= G M), for EMG_NEWTONIAN_LAMBDA */
    double newtonian_distance;     /* m: R, for EMG_NEWTONIAN_LAMBDA, > 0 */
    double newtonian_dir_world[3]; /* unit vector (normalized here; non-zero) from O towards the centre, world frame */
    double I1;                     /* N m s: linear transverse damping, tau_xy = -I1 w_xy; >= 0 */
    double I3;                     /* N m s: linear axial damping, tau_z = -I3 wz + tau3; >= 0 */
    double tau3;                   /* N m: constant axial torque tau3* (paper 3.1) */
    emg_torque_fn *perturb;        /* optional user perturbation (NULL: none); not owned */
    void *perturb_ctx;             /* passed to `perturb`; not owned, must outlive the model */
} emg_model_def;

/* A validated model. Read-only after emg_model_init; the fields are public
 * for reading (MuJoCo style) but only emg_model_init writes them. */
typedef struct emg_model {
    emg_model_def def;             /* the definition it was built from (newtonian_dir_world normalized) */
    double inertia_body[3];        /* kg m^2: (A, A, C), principal moments about O */
    double k;                      /* N m: restoring constant m g z_G */
    double N;                      /* s^-2: Newtonian coefficient (3 lambda / R^3 or as given; 0 if none) */
    double newtonian_dir_world[3]; /* unit vector O -> centre, world frame ((0,0,-1) if none) */
    double field_world[3];         /* T: B, world frame */
    double charge_pos_body[3];     /* m: (0, 0, l) */
    double com_body[3];            /* m: (0, 0, z_G) */
    double lorentz_coeff;          /* kg m^2 s^-1: Q |B| l^2 */
} emg_model;

/* The mutable state of one gyro: time, orientation and body angular velocity. */
typedef struct emg_state {
    double t;         /* s */
    double q[4];      /* unit quaternion (w, x, y, z), body to world (see rotation.h) */
    double w_body[3]; /* rad/s: angular velocity (p, q, r) in body axes */
} emg_state;

/* A def with every field at a neutral default: A = 1, C = 1.5, mass = 1,
 * com_offset = 0, gravity = 9.81, no charge, zero field, no Newtonian
 * centre (direction (0,0,-1)), no damping, no perturbation. */
EMG_API emg_model_def emg_model_def_default(void);

/* Validate `def` and build `model_out` from it. Refuses (EMG_ERR_INVALID,
 * with `err->field` naming the def field and the message its value and the
 * allowed range): non-finite numbers; A, C or mass <= 0; C > 2A (no real
 * body); a centre of mass so far out that the transverse inertia about it,
 * A - m z_G^2, is not positive or is below C/2 (field "com_offset": no real
 * body has it); gravity < 0; I1 or I3 < 0; a zero Newtonian direction;
 * newtonian_distance <= 0 with EMG_NEWTONIAN_LAMBDA; an unknown
 * `newtonian` value. C == A is a valid body (a "spherical" top); the
 * averaged predictor refuses it, the torques and integrators do not. On
 * failure `model_out` is left untouched. Returns EMG_OK or EMG_ERR_INVALID. */
EMG_API emg_status emg_model_init(emg_model *model_out, const emg_model_def *def, emg_error *err);

/* Validate `def` without building a model. Same checks and returns as
 * emg_model_init. */
EMG_API emg_status emg_model_validate(const emg_model_def *def, emg_error *err);

/* Fill `state_out` at time t [s] from z-x-z Euler angles (psi, theta, phi)
 * [rad] and the body angular velocity w_body [rad/s]. Returns
 * EMG_ERR_INVALID (field "euler" or "w_body") for non-finite input. */
EMG_API emg_status emg_state_from_euler(emg_state *state_out, double t, const double euler[3], const double w_body[3],
                                        emg_error *err);

/* The unit vertical Z in body axes, gamma = R^T e_Z = (sin th sin ph,
 * sin th cos ph, cos th) (docs/physics.md section 1). */
EMG_API void emg_state_gamma(const emg_state *state, double gamma_body[3]);

#ifdef __cplusplus
}
#endif
#endif
