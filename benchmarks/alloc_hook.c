/* Allocation counters for emgyro_bench: this file replaces glibc's malloc
 * family in the benchmark executable (the way glibc documents for
 * replacing malloc: define malloc, free, calloc, realloc and the aligned
 * variants) and forwards every call to glibc's own allocator
 * (__libc_malloc etc.), counting calls and live bytes. Because the
 * executable defines the symbols, calls from the shared libraries (ODE,
 * Bullet, libstdc++'s operator new) are counted too.
 *
 * The counters are the program's only mutable globals: malloc has no
 * context pointer to carry them. The benchmark is single-threaded; the
 * counters use relaxed atomics anyway, so a stray library thread cannot
 * corrupt them.
 *
 * Not built into sanitizer builds (AddressSanitizer owns malloc there):
 * bench_alloc_now then reports active = 0.
 */
#define _GNU_SOURCE
#include <stddef.h>
#include <errno.h>
#include <malloc.h>
#include <stdlib.h> /* the prototypes of aligned_alloc and posix_memalign */
#include "bench.h"

#if defined(EMGYRO_BENCH_ALLOC_HOOK) && defined(__GLIBC__)

extern void *__libc_malloc(size_t size);
extern void *__libc_calloc(size_t count, size_t size);
extern void *__libc_realloc(void *ptr, size_t size);
extern void *__libc_memalign(size_t alignment, size_t size);
extern void __libc_free(void *ptr);

static long long g_allocations;
static long long g_frees;
static long long g_live_bytes;

static void count_alloc(void *p)
{
    if (!p) return;
    __atomic_add_fetch(&g_allocations, 1, __ATOMIC_RELAXED);
    __atomic_add_fetch(&g_live_bytes, (long long)malloc_usable_size(p), __ATOMIC_RELAXED);
}

static void count_free(void *p)
{
    if (!p) return;
    __atomic_add_fetch(&g_frees, 1, __ATOMIC_RELAXED);
    __atomic_sub_fetch(&g_live_bytes, (long long)malloc_usable_size(p), __ATOMIC_RELAXED);
}

void *malloc(size_t size)
{
    void *p = __libc_malloc(size);
    count_alloc(p);
    return p;
}

void *calloc(size_t count, size_t size)
{
    void *p = __libc_calloc(count, size);
    count_alloc(p);
    return p;
}

void *realloc(void *ptr, size_t size)
{
    long long old_bytes = ptr ? (long long)malloc_usable_size(ptr) : 0;
    void *p = __libc_realloc(ptr, size);
    if (p) {
        if (ptr) {
            __atomic_add_fetch(&g_frees, 1, __ATOMIC_RELAXED);
            __atomic_sub_fetch(&g_live_bytes, old_bytes, __ATOMIC_RELAXED);
        }
        count_alloc(p);
    } else if (ptr && size == 0) {
        /* glibc's realloc(p, 0) frees p and returns NULL */
        __atomic_add_fetch(&g_frees, 1, __ATOMIC_RELAXED);
        __atomic_sub_fetch(&g_live_bytes, old_bytes, __ATOMIC_RELAXED);
    }
    return p;
}

void free(void *ptr)
{
    count_free(ptr);
    __libc_free(ptr);
}

void *memalign(size_t alignment, size_t size)
{
    void *p = __libc_memalign(alignment, size);
    count_alloc(p);
    return p;
}

void *aligned_alloc(size_t alignment, size_t size) { return memalign(alignment, size); }

int posix_memalign(void **out, size_t alignment, size_t size)
{
    if (alignment < sizeof(void *) || (alignment & (alignment - 1)) != 0) return EINVAL;
    void *p = __libc_memalign(alignment, size);
    if (!p) return ENOMEM;
    count_alloc(p);
    *out = p;
    return 0;
}

bench_alloc_counts bench_alloc_now(void)
{
    bench_alloc_counts c;
    c.active = 1;
    c.allocations = __atomic_load_n(&g_allocations, __ATOMIC_RELAXED);
    c.frees = __atomic_load_n(&g_frees, __ATOMIC_RELAXED);
    c.live_bytes = __atomic_load_n(&g_live_bytes, __ATOMIC_RELAXED);
    return c;
}

#else

bench_alloc_counts bench_alloc_now(void)
{
    bench_alloc_counts c = {0, 0, 0, 0};
    return c;
}

#endif
