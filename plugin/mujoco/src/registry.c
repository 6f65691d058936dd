/* The MuJoCo adapter's process-wide state besides mjcb_passive: the
 * writers' lock, taken by create, destroy and attach (never by an
 * evaluation), and the table of attached bodies keyed by (mjData, body id)
 * (core/src/body_table.h, the table ODE's adapter keeps too). */
#include "body_table.h"
#include "internal.h"
#include "emgyro/status.h"

static body_table g_bodies = BODY_TABLE_INIT;

void mj_priv_lock(void) { body_table_lock(&g_bodies); }

void mj_priv_unlock(void) { body_table_unlock(&g_bodies); }

int mj_priv_registry_find(const mjData *d, int body, const emg_mujoco_gyros **set_out, int *index_out)
{
    const void *set = NULL;
    if (!body_table_find(&g_bodies, d, body, &set, index_out)) return 0;
    *set_out = set;
    return 1;
}

int mj_priv_registry_insert(const mjData *d, int body, const emg_mujoco_gyros *set, int index)
{
    return body_table_insert(&g_bodies, d, body, set, index);
}

void mj_priv_registry_remove(const mjData *d, int body) { body_table_remove(&g_bodies, d, body); }

emg_status mj_priv_body_taken(const emg_mujoco_gyros *set, int b, const char *fn, emg_error *err)
{
    const emg_mujoco_gyros *holder = NULL;
    int holder_index = -1;
    if (!mj_priv_registry_find(set->d, b, &holder, &holder_index)) return EMG_OK;
    const mjModel *m = set->m;
    const char *name = m->names + m->name_bodyadr[b];
    /* a body of emg_mujoco_attach_body is kept as index -2 - k (MJ_BODY_INDEX) */
    const char *kind = holder_index < -1 ? "attached body" : "gyro";
    int index = holder_index < -1 ? MJ_BODY_INDEX(holder_index) : holder_index;
    if (holder == set)
        return emg_fail(err, EMG_ERR_INVALID, "body_id", "%s: body %d (\"%s\") is already %s %d of this set", fn, b,
                        name, kind, index);
    return emg_fail(err, EMG_ERR_INVALID, "body_id",
                    "%s: body %d (\"%s\") of this mjData is already %s %d of another set (%p) "
                    "created for the same mjData; a body in two sets would get its forces twice",
                    fn, b, name, kind, index, (const void *)holder);
}
