/* The reference of a comparison (emgyro/run.h): DOP853 with dense output at
 * the samples, or RK4 refined by halving its step; and the work and storage
 * checks made before any work. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "emgyro/dop853.h"
#include "emgyro/emgyro.h"
#include "emgyro/run.h"
#include "run_internal.h"

void emg_reference_free(emg_reference *ref)
{
    emg_traj_free(&ref->tr);
    memset(ref, 0, sizeof *ref);
}

const char *emg_reference_kind_name(emg_reference_kind kind) { return kind == EMG_REF_RK4_HALVING ? "rk4" : "dop853"; }

/* The tolerance DOP853 is given for a reference tolerance `tol`. */
static double dop853_tol(double tol) { return tol * EMG_REF_DOP853_TOL_FACTOR; }

/* Sample i of a run of `steps` steps sampled every `every`: its step number
 * (the engines' runner samples at the same steps, at t = step * dt). */
static long sample_step(long i, long n, long steps, long every) { return i == n - 1 ? steps : i * every; }

/* ---- checks before any work --------------------------------------------- */

/* RK4 steps of the reference levels k_min .. k_max: steps (2^(k_max+1) - 2^k_min). */
static double rk4_reference_work(const emg_compare_opts *o)
{
    return (double)o->steps * (ldexp(1.0, o->ref_k_max + 1) - ldexp(1.0, o->ref_k_min));
}

/* DOP853 steps (accepted and rejected) each gyro's reference may take: the
 * work left after the engines, one DOP853 step counted as
 * EMG_REF_DOP853_STEP_COST gyro-steps, at most 1e8. */
static double dop853_budget(int gyro_count, double engine_steps)
{
    double left = (EMG_RUN_MAX_WORK - engine_steps * gyro_count) / EMG_REF_DOP853_STEP_COST / gyro_count;
    return fmin(left, 1e8);
}

static emg_status check_common(const emg_scene *scene, double engine_steps, double stored_runs,
                               const emg_compare_opts *o, emg_error *err)
{
    int G = scene->gyro_count;
    if (o->ref_kind == EMG_REF_DOP853) {
        char tol_text[32], min_text[32];
        if (!(dop853_tol(o->ref_tol) >= EMG_REF_DOP853_MIN_RTOL))
            return emg_fail(err, EMG_ERR_INVALID, "ref_tol",
                            "reference tolerance %s is not allowed with the dop853 reference (allowed: >= %s, "
                            "its rtol = atol = tol x %g must stay above what double precision resolves; the rk4 "
                            "reference takes any tolerance)",
                            emg_run_fmt_shortest(o->ref_tol, tol_text),
                            emg_run_fmt_shortest(EMG_REF_DOP853_MIN_RTOL / EMG_REF_DOP853_TOL_FACTOR, min_text),
                            EMG_REF_DOP853_TOL_FACTOR);
        double budget = dop853_budget(G, engine_steps);
        char budget_text[32];
        if (!(budget >= EMG_REF_DOP853_MIN_STEPS))
            return emg_fail(err, EMG_ERR_INVALID, "work",
                            "this command may take %.3g gyro-steps (%d gyro%s x %.3g engine steps), which leaves the "
                            "dop853 reference %s steps a gyro (it needs at least %g) of the %.3g allowed: shorten "
                            "--t-end or raise --dt",
                            engine_steps * G, G, G == 1 ? "" : "s", engine_steps,
                            emg_run_fmt_shortest(fmax(budget, 0.0), budget_text), (double)EMG_REF_DOP853_MIN_STEPS,
                            (double)EMG_RUN_MAX_WORK);
    } else {
        double ref_steps = rk4_reference_work(o);
        double work = (engine_steps + ref_steps) * G;
        char text[32];
        if (!(work <= EMG_RUN_MAX_WORK))
            return emg_fail(err, EMG_ERR_INVALID, "work",
                            "this command may take %s gyro-steps (%d gyro%s x (%.3g engine steps + up to %.3g steps "
                            "of the rk4 reference's %d levels, dt/2^%d to dt/2^%d)), more than the %.3g allowed: "
                            "lower --ref-max-halvings, shorten --t-end or raise --dt",
                            emg_run_fmt_shortest(work, text), G, G == 1 ? "" : "s", engine_steps, ref_steps,
                            o->ref_k_max - o->ref_k_min + 1, o->ref_k_min, o->ref_k_max, (double)EMG_RUN_MAX_WORK);
    }
    double samples = (double)emg_run_sample_count(o->steps, o->every);
    double states = samples * G * stored_runs;
    char text[32];
    if (!(states <= (double)EMG_RUN_MAX_STORED_STATES))
        return emg_fail(err, EMG_ERR_NOMEM, "every",
                        "%.0f samples x %d gyros x %.0f trajectories held at once is %s states, more than the %ld a "
                        "command may store; sample less often (raise --every) or shorten --t-end",
                        samples, G, stored_runs, emg_run_fmt_shortest(states, text), EMG_RUN_MAX_STORED_STATES);
    return EMG_OK;
}

/* Trajectories the reference holds at once. */
static double reference_stored(const emg_compare_opts *o)
{
    (void)o;
    return 2.0; /* rk4: two levels while it refines; dop853: the run and its check */
}

emg_status emg_compare_check(const emg_scene *scene, int engine_count, const emg_compare_opts *opts, emg_error *err)
{
    /* the engines' runs are streamed into their errors unless kept for a plot */
    double stored = reference_stored(opts) + (opts->keep_trajectories ? engine_count : 0);
    return check_common(scene, (double)engine_count * (double)opts->steps, stored, opts, err);
}

emg_status emg_converge_check(const emg_scene *scene, int engine_count, int levels, const emg_compare_opts *opts,
                              emg_error *err)
{
    double per_engine = (double)opts->steps * (ldexp(1.0, levels) - 1.0);
    return check_common(scene, (double)engine_count * per_engine, reference_stored(opts), opts, err);
}

/* ---- RK4 refined by halving ---------------------------------------------- */

static emg_status rk4_reference(const emg_scene *scene, const emg_compare_opts *o, emg_reference *ref, emg_error *err)
{
    const emg_run_hooks *hooks = o->hooks;
    if (o->ref_k_min < 0 || o->ref_k_max < o->ref_k_min || o->ref_k_max > 30)
        return emg_fail(err, EMG_ERR_INVALID, "halvings",
                        "reference halvings from %d to %d are not allowed (allowed: 0 <= first <= last <= 30)",
                        o->ref_k_min, o->ref_k_max);
    emg_traj prev = {0};
    int have_prev = 0;
    for (int k = o->ref_k_min; k <= o->ref_k_max; ++k) {
        long scale = 1L << k;
        long s = o->steps * scale, ev = o->every * scale;
        emg_traj cur;
        emg_status st = emg_traj_init(&cur, scene->gyro_count, emg_run_sample_count(o->steps, o->every), err);
        if (st != EMG_OK) {
            emg_traj_free(&prev);
            return st;
        }
        char label[64];
        snprintf(label, sizeof label, "reference h=dt/%ld", scale);
        if (hooks && hooks->begin) hooks->begin(hooks->ctx, label);
        emg_run_info info;
        st = emg_run_engine(&emg_engine_rk4, scene, o->dt / (double)scale, s, ev, emg_traj_append, &cur, hooks, &info,
                            err);
        if (hooks && hooks->end) hooks->end(hooks->ctx);
        ref->wall_s += info.wall_s;
        ref->total_steps += info.steps_done;
        if (st != EMG_OK) {
            emg_traj_free(&cur);
            emg_traj_free(&prev);
            return st;
        }
        if (have_prev) {
            ref->change = emg_traj_diff(&prev, &cur);
            emg_traj_free(&prev);
        }
        prev = cur;
        have_prev = 1;
        ref->h = o->dt / (double)scale;
        ref->halvings = k;
        ref->steps = s;
        if (hooks && hooks->reference_level) hooks->reference_level(hooks->ctx, ref);
        if (ref->change < o->ref_tol) {
            ref->converged = 1;
            break;
        }
    }
    ref->tr = prev;
    /* Richardson: for a fourth-order method the finer level's own error is
     * about the change on halving / (2^4 - 1) */
    ref->error_estimate = ref->change / 15.0;
    return EMG_OK;
}

/* ---- DOP853 with dense output ---------------------------------------------- */

/* Samples of the main run published to the engines that wait for them
 * (NULL: nobody waits). */
static void publish(emg_ref_progress *pr, long ready, int failed)
{
    if (!pr) return;
    pthread_mutex_lock(&pr->lock);
    if (ready > pr->ready) pr->ready = ready;
    if (failed) pr->failed = 1;
    pthread_cond_broadcast(&pr->cond);
    pthread_mutex_unlock(&pr->lock);
}

/* Gyro g's reference at every sample time into out (sample i at
 * out->s[i * G + g]); its statistics into stats. The last gyro's samples are
 * published to `pr` as they come (every sample of the others is then done). */
static emg_status dop853_gyro(const emg_scene *scene, int g, const double *times, long n,
                              const emg_dop853_options *dopts, const emg_run_hooks *hooks, emg_traj *out,
                              emg_reference *stats, emg_ref_progress *pr, emg_error *err)
{
    const emg_scene_gyro *sg = &scene->gyros[g];
    int G = scene->gyro_count;
    emg_dop853 ig;
    emg_status st = emg_dop853_init(&ig, &sg->model, &sg->state0, dopts, err);
    long since_update = 0;
    for (long i = 0; st == EMG_OK && i < n; ++i) {
        while (st == EMG_OK && ig.t < times[i]) {
            st = emg_dop853_step(&ig, times[n - 1], err);
            if (++since_update == 256 && hooks && hooks->update) {
                hooks->update(hooks->ctx, ((double)g + ig.t / times[n - 1]) / (double)G);
                since_update = 0;
            }
        }
        if (st != EMG_OK) break;
        emg_state *o = &out->s[i * G + g];
        st = ig.stats.accepted == 0 ? emg_dop853_current(&ig, o, err) : emg_dop853_dense(&ig, times[i], o, err);
        if (st == EMG_OK && emg_kinetic_energy_blew_up(&sg->model, &sg->state0, times[i], o))
            st = emg_fail(err, EMG_ERR_NONFINITE, "state", "dop853: gyro %d blew up at t = %.17g s", g, times[i]);
        if (st == EMG_OK && g == G - 1 && ((i & 63) == 63 || i == n - 1)) publish(pr, i + 1, 0);
    }
    stats->total_steps += ig.stats.accepted + ig.stats.rejected;
    stats->rejected += ig.stats.rejected;
    stats->steps += ig.stats.accepted;
    if (ig.stats.accepted > 0) {
        stats->h_min = stats->h_min > 0.0 ? fmin(stats->h_min, ig.stats.h_min) : ig.stats.h_min;
        stats->h_max = fmax(stats->h_max, ig.stats.h_max);
    }
    stats->error_estimate = fmax(stats->error_estimate, ig.stats.error_estimate);
    return st;
}

/* One DOP853 run of every gyro at tolerance rtol into out (allocated by the
 * caller, n samples at `times`); its statistics into stats. */
static emg_status dop853_run(const emg_scene *scene, const emg_run_hooks *hooks, const double *times, long n,
                             double rtol, long max_steps, const char *label, emg_traj *out, emg_reference *stats,
                             emg_ref_progress *pr, emg_error *err)
{
    int G = scene->gyro_count;
    emg_dop853_options dopts = emg_dop853_options_default();
    dopts.rtol = dopts.atol = rtol;
    dopts.max_steps = max_steps;
    if (hooks && hooks->begin) hooks->begin(hooks->ctx, label);
    double t_start = emg_run_now_s();
    emg_status st = EMG_OK;
    for (int g = 0; st == EMG_OK && g < G; ++g)
        st = dop853_gyro(scene, g, times, n, &dopts, hooks, out, stats, pr, err);
    if (st != EMG_OK) publish(pr, 0, 1);
    stats->wall_s += emg_run_now_s() - t_start;
    emg_run_profile(label, t_start, emg_run_now_s());
    if (hooks && hooks->end) hooks->end(hooks->ctx);
    return st;
}

void emg_dop853_plan_free(emg_dop853_plan *plan)
{
    free(plan->times);
    emg_traj_free(&plan->check);
    memset(plan, 0, sizeof *plan);
}

emg_status emg_dop853_plan_init(const emg_scene *scene, const emg_compare_opts *o, double engine_steps,
                                emg_reference *ref, emg_dop853_plan *plan, emg_error *err)
{
    memset(plan, 0, sizeof *plan);
    int G = scene->gyro_count;
    long n = emg_run_sample_count(o->steps, o->every);
    plan->scene = scene;
    plan->n = n;
    plan->rtol = dop853_tol(o->ref_tol);
    /* the budget covers both runs (the check run takes fewer steps) */
    plan->budget = (long)(dop853_budget(G, engine_steps) / 2.0);
    plan->ref_tol = o->ref_tol;
    plan->times = malloc((size_t)n * sizeof *plan->times);
    if (!plan->times) return emg_fail(err, EMG_ERR_NOMEM, NULL, "out of memory for %ld sample times", n);
    for (long i = 0; i < n; ++i) plan->times[i] = (double)sample_step(i, n, o->steps, o->every) * o->dt;
    emg_status st = emg_traj_init(&ref->tr, G, n, err);
    if (st == EMG_OK) st = emg_traj_init(&plan->check, G, n, err);
    if (st != EMG_OK) {
        emg_dop853_plan_free(plan);
        emg_traj_free(&ref->tr);
        return st;
    }
    for (emg_traj *tr = &ref->tr; tr; tr = tr == &ref->tr ? &plan->check : NULL) {
        memcpy(tr->t, plan->times, (size_t)n * sizeof *plan->times);
        tr->n = n;
    }
    return EMG_OK;
}

emg_status emg_dop853_plan_main(emg_dop853_plan *plan, emg_reference *ref, const emg_run_hooks *hooks,
                                emg_ref_progress *pr, emg_error *err)
{
    return dop853_run(plan->scene, hooks, plan->times, plan->n, plan->rtol, plan->budget, "reference dop853", &ref->tr,
                      ref, pr, err);
}

emg_status emg_dop853_plan_check(emg_dop853_plan *plan, const emg_run_hooks *hooks, emg_error *err)
{
    return dop853_run(plan->scene, hooks, plan->times, plan->n, plan->rtol * EMG_REF_DOP853_CHECK_FACTOR, plan->budget,
                      "reference dop853 check", &plan->check, &plan->check_stats, NULL, err);
}

void emg_dop853_plan_finish(emg_dop853_plan *plan, emg_reference *ref)
{
    ref->wall_s += plan->check_stats.wall_s;
    ref->total_steps += plan->check_stats.total_steps;
    ref->integrator_estimate = ref->error_estimate;
    ref->change = emg_traj_diff(&plan->check, &ref->tr);
    /* global error ~ tol^(8/9) for an order-8 pair with error-per-step
     * control: the looser run's error is F^(8/9) times this one's */
    ref->error_estimate = ref->change / (pow(EMG_REF_DOP853_CHECK_FACTOR, 8.0 / 9.0) - 1.0);
    ref->converged = ref->error_estimate < plan->ref_tol;
}

/* The samples at rtol, and again at EMG_REF_DOP853_CHECK_FACTOR x rtol: their
 * difference (emg_traj_diff) measures the reference's own error. */
static emg_status dop853_reference(const emg_scene *scene, const emg_compare_opts *o, double engine_steps,
                                   emg_reference *ref, emg_error *err)
{
    emg_dop853_plan plan;
    emg_status st = emg_dop853_plan_init(scene, o, engine_steps, ref, &plan, err);
    if (st != EMG_OK) return st;
    st = emg_dop853_plan_main(&plan, ref, o->hooks, NULL, err);
    if (st == EMG_OK) st = emg_dop853_plan_check(&plan, o->hooks, err);
    if (st == EMG_OK) emg_dop853_plan_finish(&plan, ref);
    emg_dop853_plan_free(&plan);
    if (st != EMG_OK) {
        emg_traj_free(&ref->tr);
        return st;
    }
    if (o->hooks && o->hooks->reference_level) o->hooks->reference_level(o->hooks->ctx, ref);
    return EMG_OK;
}

emg_status emg_reference_build(const emg_scene *scene, const emg_compare_opts *opts, double engine_steps,
                               emg_reference *ref, emg_error *err)
{
    memset(ref, 0, sizeof *ref);
    ref->kind = opts->ref_kind;
    ref->tol = opts->ref_tol;
    ref->change = INFINITY;
    emg_status st = opts->ref_kind == EMG_REF_RK4_HALVING ? rk4_reference(scene, opts, ref, err)
                                                          : dop853_reference(scene, opts, engine_steps, ref, err);
    if (st != EMG_OK) {
        emg_traj_free(&ref->tr);
        ref->converged = 0;
    }
    return st;
}
