/* Helpers shared by the MuJoCo adapter's sources (not installed). */
#ifndef EMGYRO_MUJOCO_INTERNAL_H
#define EMGYRO_MUJOCO_INTERNAL_H

#include "emgyro/body.h"
#include "emgyro/model.h"
#include "emgyro/mujoco.h"

/* What the dispatcher needs per body of emg_mujoco_attach_body (body.c). */
typedef struct mj_body {
    emg_body body; /* copy of the attached body */
    int body_id;   /* the MuJoCo body */
    int last_dof;  /* the last dof of the body or of its nearest ancestor with dofs (>= 0) */
    int root_id;   /* m->body_rootid[body_id]: cdof is taken at subtree_com of this body */
} mj_body;

/* What the dispatcher needs per gyro, fixed at attach. */
typedef struct mj_gyro {
    emg_model model; /* copy of the attached model */
    int body_id;
    int free;                /* 1: free joint, 0: ball joint */
    int qpos_adr, dof_adr;   /* the joint's first qpos and dof */
    int body_quat_identity;  /* ball joint: body_quat is the identity (world rotation = qpos) */
    double body_quat[4];     /* ball joint: the body's rotation in the world before the joint's */
    double point_o_world[3]; /* m: ball joint: O (the body origin, fixed) */
    unsigned terms;          /* ball joint: the core terms the dispatcher adds (0: nothing to do) */
    double newton_coeff;     /* free: N (C - A_cm), the couple's coefficient about the centre of mass */
    int weight_force;        /* 1: EMG_MUJOCO_WEIGHT_FORCE */
    double lorentz_rate;     /* 1/s: |Q| |B| l^2 / A (A_cm for a free joint), the Lorentz term's rate */
} mj_gyro;

struct emg_mujoco_gyros {
    const mjModel *m; /* not owned */
    mjData *d;        /* not owned */
    mj_gyro *gyros;   /* count used of capacity, owned */
    int count, capacity;
    long evaluations;
    emg_error pending;  /* first problem met by an evaluation (status EMG_OK if none) */
    double eval_time;   /* d->time at the last evaluation */
    double reset_time;  /* d->time before MuJoCo reset the mjData (time went back), NAN if not seen */
    int broken;         /* 1 after a MuJoCo error jumped out of emg_mujoco_step */
    int fastest;        /* the gyro with the largest lorentz_rate (-1: none) */
    double worst_ratio; /* largest opt.timestep x lorentz_rate seen by a check, 0 if none */
    char warning[400];  /* emg_mujoco_warning's text ("" if none) */
    mj_body *bodies;    /* body_count used of body_capacity (emg_mujoco_attach_body), owned */
    int body_count, body_capacity;
};

/* Add the loads of every body of the set attached by emg_mujoco_attach_body
 * to d->qfrc_passive (one evaluation; body.c). */
void mj_priv_bodies_apply(emg_mujoco_gyros *set, mjData *d);

/* Re-validate a model's definition (emg_model_validate); on failure the
 * field becomes "<prefix><field>" and the message starts with `fn`. */
emg_status emg_mujoco_validate_model(const emg_model *model, const char *fn, const char *prefix, emg_error *err);

/* Check that body b of m can carry the gyro md with the weight mode
 * `weight` (check.c; what emg_mujoco_attach requires of the body, its
 * joint and the model's options): EMG_OK, or EMG_ERR_INVALID naming the
 * MuJoCo field (body_mass, jnt_type, opt.gravity, ...) and the value. */
emg_status mj_priv_check_body(const mjModel *m, int b, const emg_model *md, emg_mujoco_weight weight, emg_error *err);

/* The writers' lock (registry.c): create, destroy and attach hold it
 * while they change the list of sets or the table of bodies; an
 * evaluation never takes it. */
void mj_priv_lock(void);
void mj_priv_unlock(void);

/* The table of attached bodies, keyed by (mjData, body id); call with the
 * lock held. find: 1 and the set and gyro index holding it, or 0. insert:
 * 1, or 0 when out of memory. remove: no-op for an absent key. */
int mj_priv_registry_find(const mjData *d, int body, const emg_mujoco_gyros **set_out, int *index_out);
int mj_priv_registry_insert(const mjData *d, int body, const emg_mujoco_gyros *set, int index);
void mj_priv_registry_remove(const mjData *d, int body);

/* The table's index of body k of emg_mujoco_attach_body (gyros are 0, 1, ...),
 * and back: -2 - k both ways. */
#define MJ_BODY_INDEX(k) (-2 - (k))

/* EMG_OK if body b of the set's mjData is in no set yet (as a gyro or an
 * attached body), else EMG_ERR_INVALID (field "body_id", the message
 * starting with `fn`) naming the set holding it. Call with the lock held.
 * One set per body of an mjData: a second would add its forces again. */
emg_status mj_priv_body_taken(const emg_mujoco_gyros *set, int b, const char *fn, emg_error *err);

#endif
