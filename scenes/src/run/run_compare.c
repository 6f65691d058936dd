/* Comparisons and convergence studies of emgyro/run.h: the engine runs
 * against the reference (run_reference.c), concurrent (run_jobs.c). */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "emgyro/emgyro.h"
#include "emgyro/run.h"
#include "run_internal.h"

static void hooks_begin(const emg_run_hooks *h, const char *label)
{
    if (h && h->begin) h->begin(h->ctx, label);
}

static void hooks_end(const emg_run_hooks *h)
{
    if (h && h->end) h->end(h->ctx);
}

/* ---- one engine run against the reference -------------------------------- */

/* Sample callback of an engine run: the errors, and the trajectory if kept. */
typedef struct row_ctx {
    emg_run_errors_acc acc;
    emg_traj *keep;       /* NULL: not kept */
    emg_ref_progress *pr; /* the reference still being made (NULL: it is complete) */
    long ready;           /* reference samples known to be written */
} row_ctx;

/* Wait until the reference's sample i is written; 0, or -1 when the
 * reference failed (the comparison reports that). */
static int wait_reference(row_ctx *c, long i, emg_error *err)
{
    if (!c->pr || i < c->ready) return 0;
    pthread_mutex_lock(&c->pr->lock);
    while (c->pr->ready <= i && !c->pr->failed) pthread_cond_wait(&c->pr->cond, &c->pr->lock);
    c->ready = c->pr->ready;
    int failed = c->pr->failed && c->pr->ready <= i;
    pthread_mutex_unlock(&c->pr->lock);
    if (failed) emg_fail(err, EMG_ERR_INVALID, "reference", "the reference failed");
    return failed ? -1 : 0;
}

static int row_sample(void *ctx, long step, double t, const emg_state *states, int gyro_count, emg_error *err)
{
    row_ctx *c = ctx;
    if (c->acc.next < c->acc.ref->n && wait_reference(c, c->acc.next, err) != 0) return 1;
    emg_run_errors_acc_add(&c->acc, step, t, states, gyro_count, err);
    return c->keep ? emg_traj_append(c->keep, step, t, states, gyro_count, err) : 0;
}

/* Run `row->engine` at h for `steps` steps sampled every `every`, and its
 * errors against ref (still being made when pr is not NULL). */
static void row_run(emg_compare_row *row, const emg_scene *scene, double h, long steps, long every,
                    const emg_reference *ref, emg_ref_progress *pr, int keep, const emg_run_hooks *hooks)
{
    emg_error err;
    row_ctx c;
    memset(&c, 0, sizeof c);
    c.pr = pr;
    row->per_gyro = calloc((size_t)scene->gyro_count, sizeof *row->per_gyro);
    if (!row->per_gyro || emg_run_errors_acc_init(&c.acc, scene, &ref->tr, &err) != EMG_OK ||
        (keep && emg_traj_init(&row->tr, scene->gyro_count, emg_run_sample_count(steps, every), &err) != EMG_OK)) {
        snprintf(row->reason, sizeof row->reason, "out of memory for its samples");
        emg_run_errors_acc_free(&c.acc);
        return;
    }
    if (keep) c.keep = &row->tr;
    char label[64];
    snprintf(label, sizeof label, "engine %s", row->engine->name);
    double t_start = emg_run_now_s();
    hooks_begin(hooks, label);
    emg_run_info info;
    emg_status st = emg_run_engine(row->engine, scene, h, steps, every, row_sample, &c, hooks, &info, &err);
    hooks_end(hooks);
    row->created = info.created;
    row->steps = info.steps_done;
    row->wall_s = info.wall_s;
    row->wall_per_step_s = info.steps_done > 0 ? info.wall_s / (double)info.steps_done : 0.0;
    snprintf(row->warning, sizeof row->warning, "%s", info.warning);
    if (st != EMG_OK) {
        if (!info.created) snprintf(row->reason, sizeof row->reason, "cannot run this scene: %s", err.message);
        else
            snprintf(row->reason, sizeof row->reason, "failed after %ld steps (t = %.17g s): %s", info.steps_done,
                     (double)info.steps_done * h, err.message);
    } else {
        row->ok = 1;
    }
    row->samples = c.acc.next;
    row->errors = c.acc.merged;
    memcpy(row->per_gyro, c.acc.per_gyro, (size_t)scene->gyro_count * sizeof *row->per_gyro);
    emg_run_errors_acc_free(&c.acc);
    emg_run_profile(label, t_start, emg_run_now_s());
}

static void row_free(emg_compare_row *row)
{
    free(row->per_gyro);
    emg_traj_free(&row->tr);
    row->per_gyro = NULL;
}

/* ---- comparison ---------------------------------------------------------- */

/* The jobs of a comparison: with a DOP853 reference, job 0 makes the
 * reference while the engines (jobs 1 .. n) compare with it as its samples
 * come, and job n + 1 runs its check; with the RK4 reference, made first,
 * the jobs are the engines. */
typedef struct compare_job_ctx {
    const emg_scene *scene;
    const emg_compare_opts *opts;
    emg_comparison *out;
    int first_engine; /* 1 with the DOP853 jobs, else 0 */
    emg_dop853_plan plan;
    emg_ref_progress pr;
    emg_status ref_status, check_status;
    emg_error ref_err, check_err;
} compare_job_ctx;

/* What emg_run_jobs sees of a reference job: no thread hooks, not one at a time. */
static const emg_engine k_reference_job = {.name = "reference"};

static void compare_job(void *ctx_, int job, const emg_run_hooks *hooks)
{
    compare_job_ctx *c = ctx_;
    const emg_compare_opts *o = c->opts;
    int row = job - c->first_engine;
    if (c->first_engine && job == 0) {
        c->ref_status = emg_dop853_plan_main(&c->plan, &c->out->ref, hooks, &c->pr, &c->ref_err);
    } else if (c->first_engine && row == c->out->row_count) {
        c->check_status = emg_dop853_plan_check(&c->plan, hooks, &c->check_err);
    } else {
        row_run(&c->out->rows[row], c->scene, o->dt, o->steps, o->every, &c->out->ref, c->first_engine ? &c->pr : NULL,
                o->keep_trajectories, hooks);
    }
}

static const emg_engine *compare_job_engine(void *ctx_, int job)
{
    compare_job_ctx *c = ctx_;
    int row = job - c->first_engine;
    return row < 0 || row >= c->out->row_count ? &k_reference_job : c->out->rows[row].engine;
}

static double compare_job_cost(void *ctx_, int job)
{
    compare_job_ctx *c = ctx_;
    int row = job - c->first_engine, G = c->scene->gyro_count;
    double steps = (double)c->opts->steps;
    if (row < 0) return INFINITY; /* the reference: the engines wait for it */
    /* the check run: about a DOP853 step (EMG_REF_DOP853_STEP_COST RK4
     * steps) per engine step at the usual tolerances */
    if (row >= c->out->row_count) return EMG_REF_DOP853_STEP_COST * 0.25 * steps * G;
    return emg_run_job_cost(c->out->rows[row].engine, steps, G);
}

emg_compare_opts emg_compare_opts_default(void)
{
    emg_compare_opts o = {.dt = 0.0,
                          .steps = 0,
                          .every = 1,
                          .ref_kind = EMG_REF_DOP853,
                          .ref_k_min = 1,
                          .ref_k_max = 10,
                          .ref_tol = 1e-10,
                          .keep_trajectories = 0,
                          .jobs = 0,
                          .hooks = NULL};
    return o;
}

emg_status emg_compare(const emg_scene *scene, const emg_engine *const *engines, int engine_count,
                       const emg_compare_opts *opts, emg_comparison *out, emg_error *err)
{
    memset(out, 0, sizeof *out);
    if (engine_count < 0 || engine_count > EMG_COMPARE_MAX_ENGINES)
        return emg_fail(err, EMG_ERR_INVALID, "engines", "%d engines is not allowed (allowed: 0 to %d)", engine_count,
                        EMG_COMPARE_MAX_ENGINES);
    emg_status st = emg_compare_check(scene, engine_count, opts, err);
    if (st != EMG_OK) return st;
    double engine_steps = (double)engine_count * (double)opts->steps;
    compare_job_ctx *c = calloc(1, sizeof *c);
    if (!c) return emg_fail(err, EMG_ERR_NOMEM, NULL, "out of memory");
    c->scene = scene;
    c->opts = opts;
    c->out = out;
    out->gyro_count = scene->gyro_count;
    out->row_count = engine_count;
    for (int r = 0; r < engine_count; ++r) out->rows[r].engine = engines[r];
    if (opts->ref_kind == EMG_REF_DOP853) {
        /* the reference as jobs beside the engines */
        memset(&out->ref, 0, sizeof out->ref);
        out->ref.kind = opts->ref_kind;
        out->ref.tol = opts->ref_tol;
        out->ref.change = INFINITY;
        st = emg_dop853_plan_init(scene, opts, engine_steps, &out->ref, &c->plan, err);
        if (st != EMG_OK) {
            free(c);
            memset(out, 0, sizeof *out);
            return st;
        }
        c->first_engine = 1;
        pthread_mutex_init(&c->pr.lock, NULL);
        pthread_cond_init(&c->pr.cond, NULL);
        emg_run_jobs(engine_count + 2, opts->jobs, compare_job, compare_job_engine, compare_job_cost, c, opts->hooks);
        pthread_mutex_destroy(&c->pr.lock);
        pthread_cond_destroy(&c->pr.cond);
        st = c->ref_status != EMG_OK ? c->ref_status : c->check_status;
        if (st != EMG_OK) {
            if (err) *err = c->ref_status != EMG_OK ? c->ref_err : c->check_err;
        } else {
            emg_dop853_plan_finish(&c->plan, &out->ref);
            if (opts->hooks && opts->hooks->reference_level) opts->hooks->reference_level(opts->hooks->ctx, &out->ref);
        }
        emg_dop853_plan_free(&c->plan);
    } else {
        st = emg_reference_build(scene, opts, engine_steps, &out->ref, err);
        if (st == EMG_OK)
            emg_run_jobs(engine_count, opts->jobs, compare_job, compare_job_engine, compare_job_cost, c, opts->hooks);
    }
    free(c);
    if (st != EMG_OK) {
        emg_comparison_free(out);
        return st;
    }
    return EMG_OK;
}

void emg_comparison_free(emg_comparison *cmp)
{
    for (int r = 0; r < cmp->row_count; ++r) row_free(&cmp->rows[r]);
    emg_reference_free(&cmp->ref);
    memset(cmp, 0, sizeof *cmp);
}

/* ---- convergence ----------------------------------------------------------- */

typedef struct converge_job_ctx {
    const emg_scene *scene;
    const emg_compare_opts *opts;
    int levels;
    emg_convergence *out;
    emg_compare_row *runs; /* [row_count * levels] */
} converge_job_ctx;

static void converge_job(void *ctx_, int job, const emg_run_hooks *hooks)
{
    converge_job_ctx *c = ctx_;
    const emg_compare_opts *o = c->opts;
    int j = job % c->levels;
    long scale = 1L << j;
    row_run(&c->runs[job], c->scene, o->dt / (double)scale, o->steps * scale, o->every * scale, &c->out->ref, NULL, 0,
            hooks);
}

static const emg_engine *converge_job_engine(void *ctx_, int job)
{
    converge_job_ctx *c = ctx_;
    return c->runs[job].engine;
}

static double converge_job_cost(void *ctx_, int job)
{
    converge_job_ctx *c = ctx_;
    return emg_run_job_cost(c->runs[job].engine, (double)c->opts->steps * ldexp(1.0, job % c->levels),
                            c->scene->gyro_count);
}

/* Is x more than `tol` from every whole number >= 1? */
static int far_from_whole(double x, double tol)
{
    double nearest = fmax(1.0, floor(x + 0.5));
    return !(fabs(x - nearest) <= tol);
}

/* The orders and the flags of one engine from its level runs: every level
 * is kept, a failed one with its reason; an order needs two successive
 * levels that ran. */
static void converge_row_fill(emg_converge_row *row, const emg_compare_row *runs, int levels)
{
    row->status = "ok";
    double max_abs_order = 0.0;
    int orders = 0, last = -1, before = -1; /* the levels ending the last two orders */
    for (int j = 0; j < levels; ++j) {
        const emg_compare_row *r = &runs[j];
        emg_converge_level *l = &row->levels[j];
        l->steps = r->steps;
        l->wall_per_step_s = r->wall_per_step_s;
        if (!r->ok) {
            if (!r->created) { /* the engine cannot run the scene: no level runs */
                row->status = "unavailable";
                snprintf(row->reason, sizeof row->reason, "%s", r->reason);
                row->levels_done = 0;
                return;
            }
            if (strcmp(row->status, "ok") == 0) {
                row->status = "failed";
                snprintf(row->reason, sizeof row->reason, "%s", r->reason);
            }
            l->failed = 1;
            snprintf(l->reason, sizeof l->reason, "%s", r->reason);
            l->err_axis = l->err_w_body = l->order_axis = l->order_w_body = NAN;
            row->levels_done = j + 1;
            continue;
        }
        l->err_axis = r->errors.axis;
        l->err_w_body = r->errors.w_body;
        int previous_ran = j > 0 && !row->levels[j - 1].failed;
        l->order_axis = previous_ran ? log2(row->levels[j - 1].err_axis / l->err_axis) : NAN;
        l->order_w_body = previous_ran ? log2(row->levels[j - 1].err_w_body / l->err_w_body) : NAN;
        if (previous_ran) {
            max_abs_order = fmax(max_abs_order, fmax(fabs(l->order_axis), fabs(l->order_w_body)));
            ++orders;
            before = last;
            last = j;
        }
        row->levels_done = j + 1;
    }
    row->has_order = orders > 0;
    /* An error that does not move with h (the averaged predictor: a closed
     * form, h only sets the output times) has no order of convergence. */
    row->h_independent = orders > 0 && max_abs_order < 0.05;
    if (orders > 0 && !row->h_independent) {
        int unsettled = far_from_whole(row->levels[last].order_axis, 0.5);
        if (before >= 0) unsettled |= !(fabs(row->levels[last].order_axis - row->levels[before].order_axis) <= 0.5);
        row->not_asymptotic = unsettled;
    }
}

emg_status emg_converge(const emg_scene *scene, const emg_engine *const *engines, int engine_count, int levels,
                        const emg_compare_opts *opts, emg_convergence *out, emg_error *err)
{
    memset(out, 0, sizeof *out);
    if (engine_count < 0 || engine_count > EMG_COMPARE_MAX_ENGINES)
        return emg_fail(err, EMG_ERR_INVALID, "engines", "%d engines is not allowed (allowed: 0 to %d)", engine_count,
                        EMG_COMPARE_MAX_ENGINES);
    if (levels < 2 || levels > EMG_CONVERGE_MAX_LEVELS)
        return emg_fail(err, EMG_ERR_INVALID, "levels", "levels = %d is not allowed (allowed: 2 to %d)", levels,
                        EMG_CONVERGE_MAX_LEVELS);
    emg_status st = emg_converge_check(scene, engine_count, levels, opts, err);
    if (st != EMG_OK) return st;
    emg_compare_row *runs = calloc((size_t)(engine_count * levels) + 1, sizeof *runs);
    if (!runs) return emg_fail(err, EMG_ERR_NOMEM, NULL, "out of memory for %d runs", engine_count * levels);
    st = emg_reference_build(scene, opts, (double)engine_count * (double)opts->steps * (ldexp(1.0, levels) - 1.0),
                             &out->ref, err);
    if (st != EMG_OK) {
        free(runs);
        return st;
    }
    out->level_count = levels;
    out->row_count = engine_count;
    for (int i = 0; i < engine_count * levels; ++i) runs[i].engine = engines[i / levels];
    converge_job_ctx c = {scene, opts, levels, out, runs};
    emg_run_jobs(engine_count * levels, opts->jobs, converge_job, converge_job_engine, converge_job_cost, &c,
                 opts->hooks);
    for (int r = 0; r < engine_count; ++r) {
        emg_converge_row *row = &out->rows[r];
        row->engine = engines[r];
        converge_row_fill(row, &runs[r * levels], levels);
        for (int j = 0; j < levels; ++j) row->levels[j].h = opts->dt / ldexp(1.0, j);
        for (int j = 0; j < levels && strcmp(row->status, "failed") == 0; ++j)
            if (row->levels[j].failed) {
                row->failed_h = row->levels[j].h;
                break;
            }
        if (strcmp(row->status, "unavailable") == 0) row->failed_h = opts->dt;
    }
    for (int i = 0; i < engine_count * levels; ++i) row_free(&runs[i]);
    free(runs);
    return EMG_OK;
}

void emg_convergence_free(emg_convergence *cv)
{
    emg_reference_free(&cv->ref);
    memset(cv, 0, sizeof *cv);
}
