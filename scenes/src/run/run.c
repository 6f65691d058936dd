/* The runner of emgyro/run.h: one engine over a scene with sampling and the
 * blow-up guard, and the trajectory store. */
#define _POSIX_C_SOURCE 200809L
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "emgyro/emgyro.h"
#include "emgyro/run.h"
#include "run_internal.h"

double emg_run_now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- the phase profile ---------------------------------------------------- */

static pthread_once_t g_profile_once = PTHREAD_ONCE_INIT;
static int g_profile_on;
static double g_profile_t0;
static int g_profile_threads;
static pthread_mutex_t g_profile_lock = PTHREAD_MUTEX_INITIALIZER; /* the output, g_profile_t0 once set */
static _Thread_local int t_profile_thread;                         /* 1-based once numbered */

static void profile_init(void)
{
    const char *on = getenv("EMGYRO_PROFILE");
    g_profile_on = on && on[0] && strcmp(on, "0") != 0;
    g_profile_t0 = emg_run_now_s();
}

int emg_run_profiling(void)
{
    pthread_once(&g_profile_once, profile_init);
    return g_profile_on;
}

int emg_run_profile_start(double t0_s)
{
    int on = emg_run_profiling();
    pthread_mutex_lock(&g_profile_lock);
    g_profile_t0 = t0_s;
    pthread_mutex_unlock(&g_profile_lock);
    return on;
}

void emg_run_profile(const char *what, double t_start_s, double t_end_s)
{
    if (!emg_run_profiling()) return;
    pthread_mutex_lock(&g_profile_lock);
    if (!t_profile_thread) t_profile_thread = ++g_profile_threads;
    fprintf(stderr, "emgyro profile: %-34s thread %d %8.3f .. %8.3f s (%.3f s)\n", what, t_profile_thread,
            t_start_s - g_profile_t0, t_end_s - g_profile_t0, t_end_s - t_start_s);
    pthread_mutex_unlock(&g_profile_lock);
}

static pthread_mutex_t g_engine_lock = PTHREAD_MUTEX_INITIALIZER;

void emg_run_engine_lock(int take)
{
    if (take) pthread_mutex_lock(&g_engine_lock);
    else pthread_mutex_unlock(&g_engine_lock);
}

long emg_run_steps_for(double t_end, double h)
{
    double n = floor(t_end / h + 0.5);
    if (!(n >= 1.0)) n = 1.0;
    if (n > (double)LONG_MAX / 4) n = (double)LONG_MAX / 4;
    return (long)n;
}

const char *emg_run_fmt_shortest(double value, char buf[32])
{
    for (int digits = 15; digits <= 17; ++digits) {
        snprintf(buf, 32, "%.*g", digits, value);
        if (digits == 17 || strtod(buf, NULL) == value) break;
    }
    return buf;
}

long emg_run_sample_count(long steps, long every) { return steps / every + 1 + (steps % every != 0); }

/* ---- the blow-up guard -------------------------------------------------- */

static int state_finite(const emg_state *s)
{
    for (int i = 0; i < 4; ++i)
        if (!isfinite(s->q[i])) return 0;
    for (int i = 0; i < 3; ++i)
        if (!isfinite(s->w_body[i])) return 0;
    return 1;
}

static emg_status read_all(const emg_engine *engine, void *inst, const emg_scene *scene, double t, emg_state *states,
                           emg_error *err)
{
    for (int g = 0; g < scene->gyro_count; ++g) {
        emg_status st = engine->read(inst, g, &states[g], err);
        if (st != EMG_OK) return st;
        if (!state_finite(&states[g]))
            return emg_fail(err, EMG_ERR_NONFINITE, "state", "%s: gyro %d has a non-finite state at t = %.17g s",
                            engine->name, g, t);
        /* a blow-up: the kinetic energy an order of magnitude above what the
         * torques can give (the core's one test) */
        const emg_scene_gyro *sg = &scene->gyros[g];
        if (emg_kinetic_energy_blew_up(&sg->model, &sg->state0, t, &states[g]))
            return emg_fail(err, EMG_ERR_NONFINITE, "state",
                            "%s: gyro %d blew up at t = %.17g s: kinetic energy %.3g J, more than %g times the %.3g J "
                            "its torques can give (|w| = %.3g rad/s; a step too large for this engine?)",
                            engine->name, g, t, emg_kinetic_energy(&sg->model, &states[g]), EMG_BLOWUP_FACTOR,
                            emg_kinetic_energy_bound(&sg->model, &sg->state0, t), emg_vec3_norm(states[g].w_body));
    }
    return EMG_OK;
}

/* ---- the runner ---------------------------------------------------------- */

emg_status emg_run_engine(const emg_engine *engine, const emg_scene *scene, double h, long steps, long sample_every,
                          emg_sample_fn *on_sample, void *ctx, const emg_run_hooks *hooks, emg_run_info *info,
                          emg_error *err)
{
    memset(info, 0, sizeof *info);
    emg_error_clear(err);
    if (sample_every < 1) sample_every = 1;
    int n = scene->gyro_count;
    emg_state *states = malloc((size_t)n * sizeof *states);
    if (!states) return emg_fail(err, EMG_ERR_NOMEM, NULL, "out of memory for %d states", n);
    void *inst = NULL;
    emg_run_engine_lock(1);
    emg_status st = engine->create(scene, &inst, err);
    emg_run_engine_lock(0);
    if (st != EMG_OK || !inst) {
        free(states);
        if (st == EMG_OK) st = emg_fail(err, EMG_ERR_INVALID, NULL, "%s: create returned no instance", engine->name);
        return st;
    }
    info->created = 1;
    double t0 = emg_run_now_s();
    st = read_all(engine, inst, scene, 0.0, states, err);
    if (st == EMG_OK && on_sample && on_sample(ctx, 0, 0.0, states, n, err) != 0) st = EMG_ERR_INVALID;
    for (long k = 1; st == EMG_OK && k <= steps; ++k) {
        st = engine->step(inst, h, err);
        if (st != EMG_OK) break;
        info->steps_done = k;
        if (k % sample_every == 0 || k == steps) {
            double t = (double)k * h;
            st = read_all(engine, inst, scene, t, states, err);
            if (st != EMG_OK) break;
            if (on_sample && on_sample(ctx, k, t, states, n, err) != 0) {
                st = EMG_ERR_INVALID;
                break;
            }
        }
        if ((k & 1023) == 0 && hooks && hooks->update) hooks->update(hooks->ctx, (double)k / (double)steps);
    }
    info->wall_s = emg_run_now_s() - t0;
    if (engine->stats) {
        engine->stats(inst, &info->stats);
        info->has_stats = 1;
    }
    if (engine->warning) {
        const char *w = engine->warning(inst);
        if (w) snprintf(info->warning, sizeof info->warning, "%s", w);
    }
    emg_run_engine_lock(1);
    engine->destroy(inst);
    emg_run_engine_lock(0);
    free(states);
    return st;
}

/* ---- trajectories -------------------------------------------------------- */

void emg_traj_free(emg_traj *tr)
{
    free(tr->t);
    free(tr->s);
    memset(tr, 0, sizeof *tr);
}

emg_status emg_traj_init(emg_traj *tr, int gyro_count, long samples, emg_error *err)
{
    memset(tr, 0, sizeof *tr);
    tr->gyro_count = gyro_count;
    tr->cap = samples;
    tr->t = malloc((size_t)samples * sizeof *tr->t);
    tr->s = malloc((size_t)samples * (size_t)gyro_count * sizeof *tr->s);
    if (!tr->t || !tr->s) {
        emg_traj_free(tr);
        return emg_fail(err, EMG_ERR_NOMEM, NULL, "out of memory for %ld samples of %d gyros", samples, gyro_count);
    }
    return EMG_OK;
}

int emg_traj_append(void *ctx, long step, double t, const emg_state *states, int gyro_count, emg_error *err)
{
    emg_traj *tr = ctx;
    (void)step;
    if (tr->n >= tr->cap) {
        emg_fail(err, EMG_ERR_INVALID, NULL, "internal: more samples than expected (%ld)", tr->cap);
        return 1;
    }
    tr->t[tr->n] = t;
    memcpy(&tr->s[tr->n * gyro_count], states, (size_t)gyro_count * sizeof *states);
    tr->n += 1;
    return 0;
}
