/* The job pool of the run layer: independent engine runs on threads (one
 * engine instance per job, created and destroyed in the job's thread). */
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "emgyro/emgyro.h"
#include "emgyro/run.h"
#include "run_internal.h"

/* A chain: jobs run one after the other in one thread (a single job, or
 * every job of the engines marked one_at_a_time). */
typedef struct chain {
    int first; /* index into pool.order */
    int count;
} chain;

/* Progress hooks shared by the threads: one run at a time is on display
 * and only its thread reports, under the lock. When it ends, the next
 * update of a run still going takes the display over (begun anew with its
 * label), so a long run that began while a short one was shown is shown. */
typedef struct shared_hooks {
    pthread_mutex_t lock;
    const emg_run_hooks *real;
    const void *owner; /* the thread's view that is on display, or NULL */
} shared_hooks;

/* One thread's view of the shared hooks. */
typedef struct thread_hooks {
    emg_run_hooks hooks; /* ctx points to this struct */
    shared_hooks *shared;
    int running;    /* between this thread's begin and end */
    char label[64]; /* the running run's label */
} thread_hooks;

typedef struct pool {
    pthread_mutex_t lock;
    int next_chain; /* next chain to take */
    int chain_count;
    chain *chains;
    int *order; /* job indices, chain by chain */
    emg_job_fn *fn;
    emg_job_engine_fn *engine_of;
    void *ctx;
    shared_hooks *shared; /* NULL: no hooks */
} pool;

static void th_begin(void *ctx, const char *label)
{
    thread_hooks *t = ctx;
    pthread_mutex_lock(&t->shared->lock);
    t->running = 1;
    snprintf(t->label, sizeof t->label, "%s", label);
    if (!t->shared->owner) {
        t->shared->owner = t;
        if (t->shared->real->begin) t->shared->real->begin(t->shared->real->ctx, label);
    }
    pthread_mutex_unlock(&t->shared->lock);
}

static void th_update(void *ctx, double fraction)
{
    thread_hooks *t = ctx;
    pthread_mutex_lock(&t->shared->lock);
    if (!t->shared->owner && t->running) {
        t->shared->owner = t;
        if (t->shared->real->begin) t->shared->real->begin(t->shared->real->ctx, t->label);
    }
    if (t->shared->owner == t && t->shared->real->update) t->shared->real->update(t->shared->real->ctx, fraction);
    pthread_mutex_unlock(&t->shared->lock);
}

static void th_end(void *ctx)
{
    thread_hooks *t = ctx;
    pthread_mutex_lock(&t->shared->lock);
    t->running = 0;
    if (t->shared->owner == t) {
        t->shared->owner = NULL;
        if (t->shared->real->end) t->shared->real->end(t->shared->real->ctx);
    }
    pthread_mutex_unlock(&t->shared->lock);
}

/* Engines this thread has begun (thread_begin called), to end them. */
enum { MAX_BEGUN = 2 * EMG_COMPARE_MAX_ENGINES };

/* Call an engine's thread hook (may be NULL) under the engine lock. */
static void call_locked(void (*hook)(void))
{
    if (!hook) return;
    emg_run_engine_lock(1);
    hook();
    emg_run_engine_lock(0);
}

/* Take chains until none is left and run their jobs; begin each engine in
 * this thread before its first job, end them all at the end. */
static void run_chains(pool *p, const emg_run_hooks *hooks)
{
    const emg_engine *begun[MAX_BEGUN];
    int nbegun = 0;
    for (;;) {
        pthread_mutex_lock(&p->lock);
        int c = p->next_chain < p->chain_count ? p->next_chain++ : -1;
        pthread_mutex_unlock(&p->lock);
        if (c < 0) break;
        for (int i = 0; i < p->chains[c].count; ++i) {
            int job = p->order[p->chains[c].first + i];
            const emg_engine *e = p->engine_of(p->ctx, job);
            int known = 0;
            for (int b = 0; b < nbegun; ++b) known |= begun[b] == e;
            if (!known && nbegun < MAX_BEGUN) {
                call_locked(e->thread_begin);
                begun[nbegun++] = e;
            }
            p->fn(p->ctx, job, hooks);
        }
    }
    for (int b = 0; b < nbegun; ++b) call_locked(begun[b]->thread_end);
}

static void *worker(void *arg)
{
    pool *p = arg;
    thread_hooks th;
    memset(&th, 0, sizeof th);
    const emg_run_hooks *hooks = NULL;
    if (p->shared) {
        th.shared = p->shared;
        th.hooks.begin = th_begin;
        th.hooks.update = th_update;
        th.hooks.end = th_end;
        th.hooks.ctx = &th;
        hooks = &th.hooks;
    }
    run_chains(p, hooks);
    return NULL;
}

static int online_cpus(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n >= 1 && n < 1024 ? (int)n : 1;
}

double emg_run_job_cost(const emg_engine *engine, double steps, int gyro_count)
{
    double c = engine->relative_cost > 0.0 ? engine->relative_cost : 1.0;
    return c * steps * (double)gyro_count;
}

/* Put the chains in order of decreasing cost (stable: equal costs keep job
 * order; an infinite cost goes first). */
static void order_chains(pool *p, emg_job_cost_fn *cost_of, void *ctx)
{
    if (!cost_of) return;
    double *cost = calloc((size_t)p->chain_count, sizeof *cost);
    if (!cost) return;
    for (int c = 0; c < p->chain_count; ++c)
        for (int i = 0; i < p->chains[c].count; ++i) cost[c] += cost_of(ctx, p->order[p->chains[c].first + i]);
    for (int c = 1; c < p->chain_count; ++c) {
        chain moving = p->chains[c];
        double mc = cost[c];
        int k = c;
        for (; k > 0 && cost[k - 1] < mc; --k) {
            p->chains[k] = p->chains[k - 1];
            cost[k] = cost[k - 1];
        }
        p->chains[k] = moving;
        cost[k] = mc;
    }
    free(cost);
}

void emg_run_jobs(int job_count, int jobs, emg_job_fn *fn, emg_job_engine_fn *engine_of, emg_job_cost_fn *cost_of,
                  void *ctx, const emg_run_hooks *hooks)
{
    if (job_count <= 0) return;
    if (jobs <= 0) jobs = online_cpus();
    if (jobs > job_count) jobs = job_count;
    pool p;
    memset(&p, 0, sizeof p);
    p.chains = calloc((size_t)job_count, sizeof *p.chains);
    p.order = calloc((size_t)job_count, sizeof *p.order);
    if (!p.chains || !p.order) {
        /* out of memory: in the calling thread, in order, as bare jobs */
        free(p.chains);
        free(p.order);
        for (int j = 0; j < job_count; ++j) fn(ctx, j, hooks);
        return;
    }
    p.fn = fn;
    p.engine_of = engine_of;
    p.ctx = ctx;
    pthread_mutex_init(&p.lock, NULL);
    if (jobs <= 1) {
        /* in the calling thread, in order, with the real hooks */
        p.chain_count = 1;
        p.chains[0].count = job_count;
        for (int j = 0; j < job_count; ++j) p.order[j] = j;
        run_chains(&p, hooks);
        pthread_mutex_destroy(&p.lock);
        free(p.chains);
        free(p.order);
        return;
    }
    /* the chains: one per job, but a single one for every job of the
     * one_at_a_time engines (they share process-wide state), in job order,
     * placed where the first of them comes */
    int placed = 0, shared_placed = 0;
    for (int j = 0; j < job_count; ++j) {
        const emg_engine *e = engine_of(ctx, j);
        if (e->one_at_a_time) {
            if (shared_placed) continue;
            shared_placed = 1;
            chain *c = &p.chains[p.chain_count++];
            c->first = placed;
            for (int k = j; k < job_count; ++k)
                if (engine_of(ctx, k)->one_at_a_time) p.order[placed++] = k, c->count++;
        } else {
            chain *c = &p.chains[p.chain_count++];
            c->first = placed;
            c->count = 1;
            p.order[placed++] = j;
        }
    }
    order_chains(&p, cost_of, ctx);
    shared_hooks shared;
    if (hooks) {
        memset(&shared, 0, sizeof shared);
        pthread_mutex_init(&shared.lock, NULL);
        shared.real = hooks;
        p.shared = &shared;
    }
    pthread_t threads[64];
    if (jobs > 64) jobs = 64;
    int started = 0;
    for (int t = 0; t < jobs; ++t)
        if (pthread_create(&threads[started], NULL, worker, &p) == 0) ++started;
    if (started == 0) worker(&p); /* no thread could start: do the work here */
    for (int t = 0; t < started; ++t) pthread_join(threads[t], NULL);
    pthread_mutex_destroy(&p.lock);
    if (hooks) pthread_mutex_destroy(&shared.lock);
    free(p.chains);
    free(p.order);
}
