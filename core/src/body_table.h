/* Private to the engine adapters (not installed, no engine types): the
 * process-wide table of attached bodies that ODE's and MuJoCo's adapters
 * each keep, so "is this body attached, to which set" costs O(1) and a body
 * never gets its forces from two sets. An open-addressing hash (linear
 * probing, backward-shift deletion) keyed by (owner, id): ODE's dBodyID
 * with id 0, MuJoCo's mjData with the body id. Freed when it empties.
 * Header-only (static inline), so each adapter library holds its own copy
 * and a static build links both. The caller guards a table with its lock:
 * body_table_lock / body_table_unlock (a C11 atomic_flag spin lock). */
#ifndef EMGYRO_BODY_TABLE_H
#define EMGYRO_BODY_TABLE_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

/* One slot: owner NULL when empty. */
typedef struct body_table_entry {
    const void *owner; /* ODE: the dBodyID; MuJoCo: the mjData */
    long id;           /* ODE: 0; MuJoCo: the body id */
    const void *set;   /* the set holding the body */
    int index;         /* its gyro index in that set */
} body_table_entry;

/* A table: define one with BODY_TABLE_INIT (empty, unlocked). */
typedef struct body_table {
    atomic_flag lock;
    body_table_entry *slots; /* cap slots (a power of two), or NULL */
    size_t cap;
    size_t count;
} body_table;

#define BODY_TABLE_INIT                                                                                                \
    {                                                                                                                  \
        ATOMIC_FLAG_INIT, NULL, 0, 0                                                                                   \
    }

/* Take the table's lock (spins; writers only, never an evaluation). */
static inline void body_table_lock(body_table *t)
{
    while (atomic_flag_test_and_set_explicit(&t->lock, memory_order_acquire)) {
    }
}

/* Release the table's lock. */
static inline void body_table_unlock(body_table *t) { atomic_flag_clear_explicit(&t->lock, memory_order_release); }

/* The home slot of (owner, id) in a table of `cap` slots. */
static inline size_t body_table_hash(const void *owner, long id, size_t cap)
{
    uint64_t x = (uint64_t)(uintptr_t)owner ^ ((uint64_t)(unsigned long)id * 0x9e3779b97f4a7c15ULL);
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdULL;
    x ^= x >> 33;
    return (size_t)x & (cap - 1);
}

/* Slot of (owner, id), or of the empty slot where it would go; t->cap > 0. */
static inline size_t body_table_slot(const body_table *t, const void *owner, long id)
{
    size_t i = body_table_hash(owner, id, t->cap);
    while (t->slots[i].owner && !(t->slots[i].owner == owner && t->slots[i].id == id)) i = (i + 1) & (t->cap - 1);
    return i;
}

/* Double the table (64 slots at first); 1, or 0 when out of memory (the
 * table unchanged). */
static inline int body_table_grow(body_table *t)
{
    size_t cap = t->cap ? 2 * t->cap : 64;
    body_table_entry *slots = calloc(cap, sizeof *slots);
    if (!slots) return 0;
    body_table_entry *old = t->slots;
    size_t old_cap = t->cap;
    t->slots = slots;
    t->cap = cap;
    for (size_t i = 0; i < old_cap; ++i)
        if (old[i].owner) t->slots[body_table_slot(t, old[i].owner, old[i].id)] = old[i];
    free(old);
    return 1;
}

/* 1 and the set and gyro index holding (owner, id), or 0 when absent. */
static inline int body_table_find(const body_table *t, const void *owner, long id, const void **set_out, int *index_out)
{
    if (!t->cap) return 0;
    size_t i = body_table_slot(t, owner, id);
    if (!t->slots[i].owner) return 0;
    *set_out = t->slots[i].set;
    *index_out = t->slots[i].index;
    return 1;
}

/* Add (owner, id) -> (set, index), the key absent; 1, or 0 when out of
 * memory (the table unchanged). */
static inline int body_table_insert(body_table *t, const void *owner, long id, const void *set, int index)
{
    if (2 * (t->count + 1) > t->cap && !body_table_grow(t)) return 0;
    size_t i = body_table_slot(t, owner, id);
    t->slots[i] = (body_table_entry){.owner = owner, .id = id, .set = set, .index = index};
    t->count += 1;
    return 1;
}

/* Remove (owner, id) (no-op when absent) and shift its probe run back. */
static inline void body_table_remove(body_table *t, const void *owner, long id)
{
    if (!t->cap) return;
    size_t i = body_table_slot(t, owner, id), mask = t->cap - 1, j = i;
    if (!t->slots[i].owner) return;
    t->slots[i].owner = NULL;
    for (;;) {
        j = (j + 1) & mask;
        if (!t->slots[j].owner) break;
        size_t home = body_table_hash(t->slots[j].owner, t->slots[j].id, t->cap);
        /* move j back to i unless its home lies cyclically in (i, j] */
        int stays = i <= j ? (i < home && home <= j) : (i < home || home <= j);
        if (stays) continue;
        t->slots[i] = t->slots[j];
        t->slots[j].owner = NULL;
        i = j;
    }
    t->count -= 1;
    if (t->count == 0) {
        free(t->slots);
        t->slots = NULL;
        t->cap = 0;
    }
}

#endif
