/* The MuJoCo adapter's process-wide state besides mjcb_passive: the
 * writers' lock, taken by create, destroy and attach (never by an
 * evaluation), and the table of attached bodies keyed by (mjData, body id)
 * (core/src/body_table.h, the table ODE's adapter keeps too). */
#include "body_table.h"
#include "internal.h"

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
