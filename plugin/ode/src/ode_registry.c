/* The process-wide table of attached bodies, keyed by dBodyID
 * (core/src/body_table.h, the table MuJoCo's adapter keeps too): a body is
 * never in two sets. Its lock is taken only by attach, detach and destroy,
 * never by apply. Freed when it empties (nothing is left at exit once every
 * set is destroyed). */
#include "body_table.h"
#include "ode_internal.h"

static body_table g_bodies = BODY_TABLE_INIT;

emg_status ode_priv_registry_insert(dBodyID body, const emg_ode_gyros *set, int index, const char *fn,
                                    const char *field, emg_error *err)
{
    body_table_lock(&g_bodies);
    const void *holder = NULL;
    int holder_index = 0;
    if (body_table_find(&g_bodies, body, 0, &holder, &holder_index)) {
        body_table_unlock(&g_bodies);
        /* a body entry of the any-body path is stored as -(i + 1) */
        const char *kind = holder_index < 0 ? "body" : "gyro";
        const int shown = holder_index < 0 ? -holder_index - 1 : holder_index;
        if (holder == set)
            return emg_fail(err, EMG_ERR_INVALID, field, "%s: the body is already attached as %s %d", fn, kind, shown);
        return emg_fail(err, EMG_ERR_INVALID, field,
                        "%s: the body is already attached to another set (as its %s %d); a body "
                        "in two sets would get its forces twice",
                        fn, kind, shown);
    }
    if (!body_table_insert(&g_bodies, body, 0, set, index)) {
        size_t wanted = g_bodies.count + 1;
        body_table_unlock(&g_bodies);
        return emg_fail(err, EMG_ERR_NOMEM, NULL, "%s: out of memory for the table of %zu bodies", fn, wanted);
    }
    body_table_unlock(&g_bodies);
    return EMG_OK;
}

void ode_priv_registry_remove(dBodyID body)
{
    body_table_lock(&g_bodies);
    body_table_remove(&g_bodies, body, 0);
    body_table_unlock(&g_bodies);
}

void ode_priv_registry_remove_set(const emg_ode_gyros *set)
{
    body_table_lock(&g_bodies);
    for (int i = 0; i < set->capacity; ++i)
        if (set->gyros[i].used) body_table_remove(&g_bodies, set->gyros[i].body, 0);
    body_table_unlock(&g_bodies);
}
