/* Private to the ODE adapter: the set's layout and the helpers its files
 * share (ode_set.c: sets, attach, checks; ode_apply.c: forces and reading;
 * ode_build.c: builder and monitor; ode_accurate.c: accurate mode;
 * ode_registry.c: the process-wide body table). */
#ifndef EMGYRO_ODE_INTERNAL_H
#define EMGYRO_ODE_INTERNAL_H

#include <math.h>
#include "emgyro/emgyro.h"
#include "emgyro/ode.h"

/* The value the _default() functions put in a def's `cookie`. */
#define ODE_DEF_COOKIE 0x656d6731

/* What emg_ode_apply reads per gyro: the set's compact array `hot`, indexed
 * like `gyros` (168 bytes a slot, apart from the ~1100-byte record, so the
 * apply pass walks contiguous memory). */
typedef struct ode_hot {
    dBodyID body; /* the gyro's body (not owned), NULL for a free slot */
    /* where the body keeps its rotation, position, velocities and accumulators: what dBodyGetRotation,
     * dBodyGetPosition, dBodyGetLinearVel, dBodyGetAngularVel, dBodyGetForce and dBodyGetTorque return,
     * taken at attach (arrays inside the body, fixed while it exists), so that apply calls ODE only to
     * read the gravity mode and to add */
    const dReal *R, *pos, *lvel, *avel, *facc, *tacc;
    emg_apply_coeffs coeffs; /* the constants of the world-frame kernel (emgyro/apply.h), folded at attach */
    double g;                /* m/s^2: the model's g, checked against the world's in WORLD_GRAVITY mode */
    int world_gravity;       /* 1: weight by the world's gravity (gravity mode on); 0: as a force (mode off) */
    int perturb;             /* 1: the model has a user perturbation (read from the record) */
} ode_hot;

/* Accurate mode of one gyro (ode_accurate.c). */
typedef struct ode_accurate {
    int on; /* 1 while the gyro is in accurate mode */
    emg_accurate_settings settings;
    dBodyID clone;            /* its copy in the set's private world (owned by that world) */
    dJointID clone_joint;     /* the copy's ball joint (fixed gyros), or NULL */
    dJointID joint;           /* the gyro's own ball joint in the user's world (fixed gyros), or NULL */
    emg_accurate_pose before; /* x_n, saved by emg_ode_apply */
    emg_accurate_pose after;  /* engine(x_n): the world's step, kept while the copy steps again */
    emg_accurate_load load;   /* the contacts' load over the step, from engine(x_n) - engine_free(x_n) */
    int last_substeps;        /* substeps of the last corrected step */
    int replay;               /* 1 if this step's copy is stepped: contacts, or the user's own loads on the body */
} ode_accurate;

/* A gyro's index (handle): its slot in the low ODE_SLOT_BITS bits and
 * the slot's generation above them (0 at the slot's first use, one more
 * at each detach); a slot whose generation would pass
 * ODE_GENERATION_MAX is retired, so no index is issued twice. */
#define ODE_SLOT_BITS 24
#define ODE_SLOT_MASK ((1 << ODE_SLOT_BITS) - 1)
#define ODE_GENERATION_MAX 127

typedef struct ode_gyro {
    int used;                    /* 1 while the slot holds an attached gyro */
    int generation;              /* this slot's generation: kept across detach, one more at each */
    dBodyID body;                /* not owned */
    emg_model model;             /* copy of the attached model */
    int fixed;                   /* 1: about a fixed point O */
    double fixed_point_world[3]; /* m */
    emg_ode_weight weight;
    int saved_gravity_mode; /* the body's gravity mode before attach (FORCE mode: detach restores it) */
    double inertia_cm[3];   /* kg m^2: (A - m z_G^2, A - m z_G^2, C) */
    double lorentz_rate;    /* rad/s: the Lorentz term's rate (ode_priv_lorentz_rate), set at attach */
    int monitored;          /* 1 while `avg` is a running monitor */
    emg_avg avg;            /* the averaged predictor of the monitor */
    ode_accurate acc;       /* accurate mode */
} ode_gyro;

/* A body on the any-body path (ode_body.c). */
typedef struct ode_body_entry {
    int used;        /* 1 while attached */
    dBodyID body;    /* not owned */
    emg_body model;  /* built from the copied def at attach */
    double saved[6]; /* the body's force and torque accumulators before apply added [N, N m, world] */
} ode_body_entry;

struct emg_ode_gyros {
    dWorldID world; /* not owned */
    int capacity;
    int count;          /* attached gyros */
    ode_gyro *gyros;    /* capacity slots: the records */
    ode_hot *hot;       /* capacity slots: what apply reads (hot[i].body is NULL where gyros[i] is free) */
    double (*loads)[6]; /* capacity slots: apply's scratch, each body's force and torque accumulators as they
                                   were before it added (to put back if a later gyro fails) [N, N m, world] */
    int *free_slots;    /* capacity entries: a stack of the free slot indices */
    int free_count;
    int accurate_count;   /* gyros in accurate mode */
    dWorldID clone_world; /* owned: the private world of the accurate mode's free steps, or NULL */
    int applied;          /* 1 between emg_ode_apply and the accurate finish */
    double applied_t;     /* s: the t of that apply */
    /* the step-size warning of emg_ode_step (ode_set.c) */
    int lorentz_dirty;       /* 1: the gyros or their modes changed since lorentz_rate_max was found */
    double lorentz_rate_max; /* rad/s: the largest lorentz_rate of the gyros not in accurate mode */
    int lorentz_rate_gyro;   /* the index of that gyro (-1 if none) */
    long lorentz_warn_steps; /* steps with h lorentz_rate_max above EMG_ODE_LORENTZ_STEP_RATIO_WARN */
    int lorentz_warn_gyro;   /* the first such step's gyro, t [s], h [s] */
    double lorentz_warn_t, lorentz_warn_h;
    double lorentz_warn_ratio; /* the largest ratio of those steps */
    char warning[400];         /* what emg_ode_warning returns */
    ode_body_entry *bodies;    /* body_slots entries (of body_capacity): the any-body path, in attach order */
    int body_capacity, body_slots, body_count; /* body_count: attached now */
};

static inline int vec3_finite(const double v[3]) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }

static inline int rel_close(double a, double b, double tol) { return fabs(a - b) <= tol * fmax(fabs(a), fabs(b)); }

/* The attached gyro whose index (slot and generation) is `index`, or NULL
 * (out of range, a free slot, or a generation that is not the slot's). */
ode_gyro *ode_priv_gyro_at(const emg_ode_gyros *set, int index);
/* The index of the gyro in `slot` now (slot | generation << ODE_SLOT_BITS). */
static inline int ode_priv_handle(const emg_ode_gyros *set, int slot)
{
    return slot | (set->gyros[slot].generation << ODE_SLOT_BITS);
}
/* EMG_ERR_INVALID (field "index") for an index that is not attached (out of
 * range, detached, or never issued), naming `fn`. */
emg_status ode_priv_bad_index(const emg_ode_gyros *set, int index, const char *fn, emg_error *err);
/* emg_model_validate of `model`, the field prefixed "model.", the caller named. */
emg_status ode_priv_validate_model(const emg_model *model, const char *caller, emg_error *err);
/* EMG_OK if the world's gravity `grav` is (0, 0, -g) to EMG_GRAVITY_REL_TOL. */
emg_status ode_priv_check_world_gravity(const dVector3 grav, double g, emg_error *err);
/* The body's mass against the model's (m, CM at origin, diag(A_cm, A_cm, C)); fields "body.*". */
emg_status ode_priv_check_body_mass(dBodyID body, const emg_model *model, emg_error *err);
/* The body's state about O in the core's conventions; returns 0 if it is not finite. */
int ode_priv_body_state(const ode_gyro *g, double t, emg_state *st);
/* Add the forces and couples of the set's gyro `slot` at time t to `body`
 * (the gyro's body or its accurate-mode clone), read at that body's state. */
void ode_priv_apply_one(const emg_ode_gyros *set, int slot, dBodyID body, double t);
/* Read the pose of `body` (ODE's body origin is its centre of mass; R not
 * set: ODE's pose rotates by q) / set the body's from a pose. */
void ode_priv_pose_get(dBodyID body, emg_accurate_pose *out);
void ode_priv_pose_set(dBodyID body, const emg_accurate_pose *pose);
/* The rate [rad/s] at which the Lorentz term turns gyro g's velocities:
 * |Q B l^2| / A about a fixed point, |Q B| ((l - z_G)^2 / A_cm + 1 / m)
 * for a free body (its rotation about the centre of mass and the
 * cyclotron motion of the centre). */
double ode_priv_lorentz_rate(const ode_gyro *g);
/* emg_ode_step's part: note a step of h [s] at t [s] for the warning. */
void ode_priv_note_step(emg_ode_gyros *set, double t, double h);
/* Accurate mode: free what a detached gyro held, and the whole private world (ode_accurate.c). */
void ode_priv_accurate_release(emg_ode_gyros *set, ode_gyro *g);
void ode_priv_accurate_destroy(emg_ode_gyros *set);
/* Accurate mode's part of emg_ode_validate for one gyro (fields "gyros[i].*"). */
emg_status ode_priv_accurate_validate(const emg_ode_gyros *set, const ode_gyro *g, emg_error *err);

/* The process-wide table of attached bodies (ode_registry.c), guarded by a
 * lock: a body is in at most one set. */
/* Insert body -> (set, index): a gyro's index, or -(i + 1) for body entry i
 * of the any-body path. Returns EMG_OK, EMG_ERR_INVALID (field `field`) if
 * the body is already there (naming its set's index), or EMG_ERR_NOMEM; the
 * messages name `fn`. */
emg_status ode_priv_registry_insert(dBodyID body, const emg_ode_gyros *set, int index, const char *fn,
                                    const char *field, emg_error *err);
/* The any-body path (ode_body.c): add every attached body's loads at time
 * t; on a failure puts back the accumulators of the bodies before it and
 * returns the failure (the caller puts back the gyros'). */
emg_status ode_priv_bodies_apply(emg_ode_gyros *set, double t, emg_error *err);
/* emg_ode_validate's part for the body entries (fields "bodies[i].*"). */
emg_status ode_priv_bodies_validate(const emg_ode_gyros *set, emg_error *err);
/* Forget every body entry of the set (the table's entries too) and free them. */
void ode_priv_bodies_destroy(emg_ode_gyros *set);
/* Remove body (nothing if absent). */
void ode_priv_registry_remove(dBodyID body);
/* Remove every body of `set` in one locked pass. */
void ode_priv_registry_remove_set(const emg_ode_gyros *set);

#endif
