/* The MuJoCo adapter's process-wide state besides mjcb_passive:
 * - the writers' lock, taken by create, destroy and attach (never by an
 *   evaluation): a C11 atomic_flag spin lock, as ODE's registry;
 * - the table of attached bodies: an open-addressing hash (linear probing,
 *   backward-shift deletion) keyed by (mjData, body id), so "is this body
 *   of this mjData in a set, which" costs O(1) and a body never gets its
 *   forces from two sets. Freed when it empties. */
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#include "internal.h"

typedef struct reg_entry {
    const mjData *d; /* NULL: empty slot */
    int body;
    const emg_mujoco_gyros *set;
    int index;
} reg_entry;

static atomic_flag reg_lock = ATOMIC_FLAG_INIT;
static reg_entry *reg_slots; /* reg_cap slots (a power of two), or NULL */
static size_t reg_cap;
static size_t reg_count;

void mj_priv_lock(void)
{
    while (atomic_flag_test_and_set_explicit(&reg_lock, memory_order_acquire)) {
    }
}

void mj_priv_unlock(void) { atomic_flag_clear_explicit(&reg_lock, memory_order_release); }

static size_t hash_key(const mjData *d, int body, size_t cap)
{
    uint64_t x = (uint64_t)(uintptr_t)d ^ ((uint64_t)(unsigned)body * 0x9e3779b97f4a7c15ULL);
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdULL;
    x ^= x >> 33;
    return (size_t)x & (cap - 1);
}

/* Slot of (d, body), or of the empty slot where it would go. reg_cap > 0. */
static size_t find_slot(const mjData *d, int body)
{
    size_t i = hash_key(d, body, reg_cap);
    while (reg_slots[i].d && !(reg_slots[i].d == d && reg_slots[i].body == body)) i = (i + 1) & (reg_cap - 1);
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
        if (old[i].d) reg_slots[find_slot(old[i].d, old[i].body)] = old[i];
    free(old);
    return 1;
}

int mj_priv_registry_find(const mjData *d, int body, const emg_mujoco_gyros **set_out, int *index_out)
{
    if (!reg_cap) return 0;
    size_t i = find_slot(d, body);
    if (!reg_slots[i].d) return 0;
    *set_out = reg_slots[i].set;
    *index_out = reg_slots[i].index;
    return 1;
}

int mj_priv_registry_insert(const mjData *d, int body, const emg_mujoco_gyros *set, int index)
{
    if (2 * (reg_count + 1) > reg_cap && !grow()) return 0;
    size_t i = find_slot(d, body);
    reg_slots[i].d = d;
    reg_slots[i].body = body;
    reg_slots[i].set = set;
    reg_slots[i].index = index;
    reg_count += 1;
    return 1;
}

void mj_priv_registry_remove(const mjData *d, int body)
{
    if (!reg_cap) return;
    size_t i = find_slot(d, body), mask = reg_cap - 1, j = i;
    if (!reg_slots[i].d) return;
    reg_slots[i].d = NULL;
    for (;;) {
        j = (j + 1) & mask;
        if (!reg_slots[j].d) break;
        size_t home = hash_key(reg_slots[j].d, reg_slots[j].body, reg_cap);
        /* move j back to i unless its home lies cyclically in (i, j] */
        int stays = i <= j ? (i < home && home <= j) : (i < home || home <= j);
        if (stays) continue;
        reg_slots[i] = reg_slots[j];
        reg_slots[j].d = NULL;
        i = j;
    }
    reg_count -= 1;
    if (reg_count == 0) {
        free(reg_slots);
        reg_slots = NULL;
        reg_cap = 0;
    }
}
