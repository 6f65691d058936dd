/* The process-wide table of attached bodies: an open-addressing hash
 * (linear probing, backward-shift deletion) keyed by dBodyID, so "is this
 * body attached, to which set" costs O(1) and a body is never in two sets.
 * Guarded by a spin lock (C11 atomic_flag); taken only by attach, detach
 * and destroy, never by apply. Freed when it empties (nothing is left at
 * exit once every set is destroyed). */
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#include "ode_internal.h"

typedef struct reg_entry {
    dBodyID body; /* NULL: empty slot */
    const emg_ode_gyros *set;
    int index;
} reg_entry;

static atomic_flag reg_lock = ATOMIC_FLAG_INIT;
static reg_entry *reg_slots; /* reg_cap slots (a power of two), or NULL */
static size_t reg_cap;
static size_t reg_count;

static void lock(void)
{
    while (atomic_flag_test_and_set_explicit(&reg_lock, memory_order_acquire)) {
    }
}

static void unlock(void) { atomic_flag_clear_explicit(&reg_lock, memory_order_release); }

static size_t hash_body(dBodyID body, size_t cap)
{
    uint64_t x = (uint64_t)(uintptr_t)body;
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdULL;
    x ^= x >> 33;
    return (size_t)x & (cap - 1);
}

/* Slot of `body`, or of the empty slot where it would go. reg_cap > 0. */
static size_t find_slot(dBodyID body)
{
    size_t i = hash_body(body, reg_cap);
    while (reg_slots[i].body && reg_slots[i].body != body) i = (i + 1) & (reg_cap - 1);
    return i;
}

static int grow(void)
{
    size_t cap = reg_cap ? 2 * reg_cap : 64;
    reg_entry *slots = calloc(cap, sizeof *slots);
    if (!slots) return 0;
    reg_entry *old = reg_slots;
    size_t old_cap = reg_cap;
    reg_slots = slots;
    reg_cap = cap;
    for (size_t i = 0; i < old_cap; ++i)
        if (old[i].body) reg_slots[find_slot(old[i].body)] = old[i];
    free(old);
    return 1;
}

emg_status ode_priv_registry_insert(dBodyID body, const emg_ode_gyros *set, int index, emg_error *err)
{
    lock();
    if (reg_cap) {
        size_t i = find_slot(body);
        if (reg_slots[i].body) {
            const reg_entry e = reg_slots[i];
            unlock();
            if (e.set == set)
                return emg_fail(err, EMG_ERR_INVALID, "body", "emg_ode_attach: the body is already attached as gyro %d",
                                e.index);
            return emg_fail(err, EMG_ERR_INVALID, "body",
                            "emg_ode_attach: the body is already attached to another set (as its gyro %d); a body "
                            "in two sets would get its forces twice",
                            e.index);
        }
    }
    if (2 * (reg_count + 1) > reg_cap && !grow()) {
        unlock();
        return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_ode_attach: out of memory for the table of %zu bodies",
                        reg_count + 1);
    }
    size_t i = find_slot(body);
    reg_slots[i].body = body;
    reg_slots[i].set = set;
    reg_slots[i].index = index;
    reg_count += 1;
    unlock();
    return EMG_OK;
}

/* Remove the entry at slot i and shift its probe run back (locked). */
static void remove_at(size_t i)
{
    size_t mask = reg_cap - 1, j = i;
    reg_slots[i].body = NULL;
    for (;;) {
        j = (j + 1) & mask;
        if (!reg_slots[j].body) break;
        size_t home = hash_body(reg_slots[j].body, reg_cap);
        /* move j back to i unless its home lies cyclically in (i, j] */
        int stays = i <= j ? (i < home && home <= j) : (i < home || home <= j);
        if (stays) continue;
        reg_slots[i] = reg_slots[j];
        reg_slots[j].body = NULL;
        i = j;
    }
    reg_count -= 1;
    if (reg_count == 0) {
        free(reg_slots);
        reg_slots = NULL;
        reg_cap = 0;
    }
}

static void remove_locked(dBodyID body)
{
    if (!reg_cap) return;
    size_t i = find_slot(body);
    if (reg_slots[i].body) remove_at(i);
}

void ode_priv_registry_remove(dBodyID body)
{
    lock();
    remove_locked(body);
    unlock();
}

void ode_priv_registry_remove_set(const emg_ode_gyros *set)
{
    lock();
    for (int i = 0; i < set->capacity; ++i)
        if (set->gyros[i].used) remove_locked(set->gyros[i].body);
    unlock();
}
