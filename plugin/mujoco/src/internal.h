/* Helpers shared by the MuJoCo adapter's sources (not installed). */
#ifndef EMGYRO_MUJOCO_INTERNAL_H
#define EMGYRO_MUJOCO_INTERNAL_H

#include "emgyro/model.h"
#include "emgyro/mujoco.h"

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

#endif
