/* Part "mujoco": mj_step per step for N ball-jointed gyros (emg_mujoco_build
 * + emg_mujoco_attach) with each of MuJoCo's integrators (Euler, implicit,
 * RK4), the emgyro dispatcher's cost per gyro and as a percentage of the
 * step, and allocations per step. Writes mujoco.csv. N = 1, 10, 100, 1000
 * (capped by --max-gyros; implicit up to N = 100, see bench_mujoco_run).
 *
 * Method. The dispatcher runs inside mj_step (mjcb_passive, 1 evaluation
 * per step with Euler and implicit, 4 with RK4), so it is timed from
 * inside: a timing callback is installed over it in mjcb_passive and
 * calls it ("on") or not ("off"), reading the clock before and after. An
 * "off" repetition measures the timer alone; the dispatcher's cost of pair
 * r is the callback time of "on" minus that of "off", and its overhead is
 * that over the "off" step time without the callback's own time. The two
 * kinds alternate (off,on / on,off ...) so that slow drifts of a shared
 * machine hit both alike. Figures are medians over the pairs, with min
 * and max. Keys mujoco.<euler|implicit|rk4>.N<n>.*.
 *
 * Tree depth (emg_mujoco_attach_body): MJ_TREE_NV hinge dofs as chains of
 * depth d = 1, 4, 16 (MJ_TREE_NV / d chains from the world), a charged body
 * at the end of each of the first MJ_TREE_BODIES chains, Euler; the
 * dispatcher's time per body at fixed nv grows with d (the walk of the
 * ancestor dofs), not with nv. Keys mujoco.tree.depth<d>.ns_per_gyro.
 */
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "bench.h"

#ifdef EMGYRO_BENCH_HAVE_MUJOCO
#include <mujoco/mujoco.h>
#include "emgyro/mujoco.h"
#include "emgyro/mujoco_body.h"

#define MJ_H 1e-3                 /* s: the step */
#define MJ_MAX_GYROS 1000         /* the sweep's largest N */
#define MJ_MAX_IMPLICIT_GYROS 100 /* the implicit sweep's largest N (see bench_mujoco_run) */

/* The timing callback's state (one benchmark cell at a time). */
static mjfGeneric g_dispatch; /* the emgyro dispatcher */
static int g_on;              /* 1: call it */
static double g_callback_ns;  /* time inside the callback, this repetition */

static void timed_passive(const mjModel *m, mjData *d)
{
    double t0 = bench_now_ns();
    if (g_on) g_dispatch(m, d);
    g_callback_ns += bench_now_ns() - t0;
}

typedef struct mj_rep {
    double step_ns, callback_ns;
    long long allocs;
} mj_rep;

static int mj_rep_run(const mjModel *m, mjData *d, emg_mujoco_gyros *set, int on, long steps, mj_rep *rep)
{
    emg_error err;
    g_on = on;
    g_callback_ns = 0.0;
    memset(rep, 0, sizeof *rep);
    for (long k = 0; k < steps; ++k) {
        bench_alloc_counts c0 = bench_alloc_now();
        double t0 = bench_now_ns();
        mj_step(m, d);
        double t1 = bench_now_ns();
        bench_alloc_counts c1 = bench_alloc_now();
        rep->step_ns += t1 - t0;
        rep->allocs += c1.allocations - c0.allocations;
    }
    rep->callback_ns = g_callback_ns;
    if (emg_mujoco_check(set, &err) != EMG_OK) {
        fprintf(stderr, "emgyro_bench: mujoco: %s\n", err.message);
        return 1;
    }
    if (d->warning[mjWARN_BADQACC].number || d->warning[mjWARN_BADQPOS].number || d->warning[mjWARN_BADQVEL].number) {
        fprintf(stderr, "emgyro_bench: mujoco: MuJoCo reset a bad state\n");
        return 1;
    }
    return 0;
}

/* A MuJoCo model of n ball-jointed benchmark gyros with `integrator`, its data and an emgyro set with every gyro
 * attached (*m, *d, *set: owned by the caller, NULL where not made); 0, or 1 after printing why. */
static int mj_world_build(const emg_model *model, mjtIntegrator integrator, int n, mjModel **m, mjData **d,
                          emg_mujoco_gyros **set)
{
    *m = NULL;
    *d = NULL;
    *set = NULL;
    emg_mujoco_build_gyro *bg = calloc((size_t)n, sizeof *bg);
    int *body = calloc((size_t)n, sizeof *body);
    if (!bg || !body) {
        free(bg);
        free(body);
        return 1;
    }
    for (int i = 0; i < n; ++i) {
        bg[i].model = model;
        bench_state(i, &bg[i].state0);
        bg[i].fixed_point_world[0] = 2.0 * (double)(i % 100);
        bg[i].fixed_point_world[1] = 2.0 * (double)(i / 100);
        bg[i].fixed = 1;
    }
    emg_mujoco_build_def bd = emg_mujoco_build_def_default();
    bd.gyros = bg;
    bd.gyro_count = n;
    bd.integrator = integrator;
    bd.timestep = MJ_H;
    emg_error err;
    int failed = emg_mujoco_build(&bd, m, d, body, &err) != EMG_OK;
    if (!failed) failed = emg_mujoco_gyros_create(*m, *d, set, &err) != EMG_OK;
    for (int i = 0; i < n && !failed; ++i) {
        emg_mujoco_attach_def ad = emg_mujoco_attach_def_default();
        ad.model = model;
        ad.body_id = body[i];
        failed = emg_mujoco_attach(*set, &ad, NULL, &err) != EMG_OK;
    }
    if (failed) fprintf(stderr, "emgyro_bench: mujoco: %s\n", err.message);
    free(bg);
    free(body);
    return failed;
}

/* The per-pair figures of one cell (reps entries each) and the allocations in the "on" repetitions. */
typedef struct mj_samples {
    double *off_step, *apply, *pct, *diff_pct;
    long long allocs;
} mj_samples;

/* The pairs of one cell, off and on alternating after a warm-up pair, with the timing callback installed over
 * the dispatcher for their duration; 0, or 1 when a repetition failed. */
static int mj_measure(const mjModel *m, mjData *d, emg_mujoco_gyros *set, long steps, int reps, mj_samples *s)
{
    int failed = 0;
    g_dispatch = mjcb_passive;
    mjcb_passive = timed_passive;
    for (int r = -1; r < reps && !failed; ++r) {
        mj_rep res[2];
        int first = (r < 0 ? 0 : r) % 2;
        failed |= mj_rep_run(m, d, set, first, steps, &res[first]);
        failed |= mj_rep_run(m, d, set, !first, steps, &res[!first]);
        if (failed || r < 0) continue;
        const mj_rep *off = &res[0], *on = &res[1];
        const double per = 1.0 / (double)steps;
        s->off_step[r] = (off->step_ns - off->callback_ns) * per;
        s->apply[r] = (on->callback_ns - off->callback_ns) * per;
        s->pct[r] = 100.0 * s->apply[r] / s->off_step[r];
        s->diff_pct[r] = 100.0 * (on->step_ns - off->step_ns) / off->step_ns;
        s->allocs += on->allocs;
    }
    mjcb_passive = g_dispatch;
    return failed;
}

/* One cell's figures into the summary (under mujoco.<key>.N<n>), its row of mujoco.csv and its line on stdout. */
static void mj_report(bench_run *run, FILE *csv, const char *key, int n, long steps, mj_samples *samples)
{
    int reps = run->config->reps;
    bench_stats s_off = bench_stats_of(samples->off_step, reps), s_apply = bench_stats_of(samples->apply, reps);
    bench_stats s_pct = bench_stats_of(samples->pct, reps), s_diff = bench_stats_of(samples->diff_pct, reps);
    double per_gyro = s_apply.median / (double)n;
    double allocs_per_step = (double)samples->allocs / ((double)reps * (double)steps);
    int alloc_active = bench_alloc_now().active;
    char p[160];
    snprintf(p, sizeof p, "mujoco.%s.N%d", key, n);
    bench_putf(run, (double)steps, "%s.steps_per_rep", p);
    bench_putf(run, (double)reps, "%s.reps", p);
    bench_put_statsf(run, s_off, "%s.step_off_ns", p);
    bench_put_statsf(run, s_apply, "%s.apply_ns", p);
    bench_putf(run, s_off.median / (double)n, "%s.step_off_ns_per_gyro", p);
    bench_putf(run, per_gyro, "%s.overhead_ns_per_gyro", p);
    bench_putf(run, s_pct.median, "%s.overhead_pct", p);
    bench_putf(run, s_pct.min, "%s.overhead_pct_min", p);
    bench_putf(run, s_pct.max, "%s.overhead_pct_max", p);
    bench_put_statsf(run, s_diff, "%s.total_diff_pct", p);
    if (alloc_active) bench_putf(run, allocs_per_step, "%s.apply_allocs_per_step", p);
    if (csv)
        fprintf(csv, "%s,%d,%ld,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", key, n,
                steps, reps, s_off.median, s_off.min, s_off.max, s_apply.median, s_apply.min, s_apply.max,
                s_off.median / (double)n, per_gyro, s_pct.median, s_pct.min, s_pct.max,
                alloc_active ? allocs_per_step : NAN);
    printf("  %-9s N=%-5d %6ld steps x %2d: step %12.1f ns (%8.1f ns/gyro), dispatcher %10.1f ns (%6.1f ns/gyro), "
           "overhead %6.2f%% [%.2f, %.2f] (on-off totals %+.2f%%), allocs/step %g\n",
           key, n, steps, reps, s_off.median, s_off.median / (double)n, s_apply.median, per_gyro, s_pct.median,
           s_pct.min, s_pct.max, s_diff.median, alloc_active ? allocs_per_step : NAN);
}

static int mj_cell(bench_run *run, FILE *csv, const emg_model *model, mjtIntegrator integrator, const char *key, int n)
{
    int reps = run->config->reps;
    long steps = lround(run->config->gyro_steps / (double)n / (integrator == mjINT_RK4 ? 4.0 : 1.0));
    if (steps < 2) steps = 2;
    double *v = calloc((size_t)reps * 4, sizeof *v);
    if (!v) return 1;
    mj_samples samples = {v, v + reps, v + 2 * reps, v + 3 * reps, 0};
    mjModel *m;
    mjData *d;
    emg_mujoco_gyros *set;
    int failed = mj_world_build(model, integrator, n, &m, &d, &set);
    if (!failed) failed = mj_measure(m, d, set, steps, reps, &samples);
    emg_mujoco_gyros_destroy(set);
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
    if (!failed) mj_report(run, csv, key, n, steps, &samples);
    free(v);
    return failed;
}

#define MJ_TREE_NV 192    /* hinge dofs of the tree models */
#define MJ_TREE_BODIES 12 /* attached bodies, one per chain, at its end */

/* MJCF of MJ_TREE_NV / depth chains of `depth` hinged bodies; malloc'd, or NULL. */
static char *mj_tree_xml(int depth)
{
    size_t cap = 4096 + (size_t)MJ_TREE_NV * 200, len = 0;
    char *xml = malloc(cap);
    if (!xml) return NULL;
    len += (size_t)snprintf(xml + len, cap - len,
                            "<mujoco><option timestep='%g' gravity='0 0 -9.81'><flag contact='disable'/></option>"
                            "<size njmax='0' nconmax='0'/><worldbody>",
                            MJ_H);
    for (int c = 0; c < MJ_TREE_NV / depth; ++c) {
        len += (size_t)snprintf(xml + len, cap - len, "<body name='c%d' pos='%d 0 0'>", c, c);
        for (int k = 0; k < depth; ++k)
            len += (size_t)snprintf(xml + len, cap - len,
                                    "%s<joint type='hinge' axis='%d %d 1'/><inertial pos='0 0.02 0.05' mass='0.1' "
                                    "diaginertia='0.001 0.002 0.0025'/>",
                                    k ? "<body pos='0 0 0.1'>" : "", k % 2, (k + 1) % 2);
        for (int k = 0; k < depth; ++k) len += (size_t)snprintf(xml + len, cap - len, "</body>");
    }
    snprintf(xml + len, cap - len, "</worldbody></mujoco>");
    return xml;
}

/* The tree model of `depth`, its data and a set with the end of each of the first MJ_TREE_BODIES chains
 * attached (owned by the caller, NULL where not made); 0, or 1 after printing why. */
static int mj_tree_build(int depth, mjModel **m, mjData **d, emg_mujoco_gyros **set)
{
    *m = NULL;
    *d = NULL;
    *set = NULL;
    char *xml = mj_tree_xml(depth), msg[300] = "";
    mjVFS *vfs = xml ? malloc(sizeof *vfs) : NULL;
    if (vfs) {
        mj_defaultVFS(vfs);
        if (mj_makeEmptyFileVFS(vfs, "tree.xml", (int)strlen(xml)) == 0) {
            /* NOLINTNEXTLINE(bugprone-not-null-terminated-result): a VFS file holds its bytes, not a C string */
            memcpy(vfs->filedata[mj_findFileVFS(vfs, "tree.xml")], xml, strlen(xml));
            *m = mj_loadXML("tree.xml", vfs, msg, (int)sizeof msg);
        }
        mj_deleteVFS(vfs);
    }
    free(vfs);
    free(xml);
    emg_error err;
    int failed = !*m || !(*d = mj_makeData(*m)) || emg_mujoco_gyros_create(*m, *d, set, &err) != EMG_OK;
    for (int c = 0; !failed && c < MJ_TREE_BODIES; ++c) {
        int b = mj_name2id(*m, mjOBJ_BODY, "c0") + c * depth + depth - 1; /* a chain's bodies are consecutive */
        emg_body_def body = emg_body_def_default();
        failed = emg_mujoco_body_def_from_body(*m, b, &body, &err) != EMG_OK;
        body.charge = 1e-3;
        body.charge_body[0] = 0.05;
        body.field_world[2] = 1.0;
        body.damping[2] = 1e-4;
        emg_mujoco_body_def def = emg_mujoco_body_def_default();
        def.body_id = b;
        def.body = &body;
        if (!failed) failed = emg_mujoco_attach_body(*set, &def, NULL, &err) != EMG_OK;
    }
    if (failed) fprintf(stderr, "emgyro_bench: mujoco tree depth %d: %s\n", depth, *m ? err.message : msg);
    return failed;
}

/* Keys mujoco.tree.depth<d>.*: the dispatcher's time per attached body at nv = MJ_TREE_NV. */
static int mj_tree_run(bench_run *run)
{
    int reps = run->config->reps, failed = 0;
    long steps = lround(run->config->gyro_steps / (double)MJ_TREE_NV);
    if (steps < 2) steps = 2;
    printf("\n# mujoco: any body at the end of a chain of depth d, nv = %d, %d bodies, Euler, h = %g s\n", MJ_TREE_NV,
           MJ_TREE_BODIES, MJ_H);
    static const int depths[3] = {1, 4, 16};
    double *v = calloc((size_t)reps * 4, sizeof *v);
    if (!v) return 1;
    for (int i = 0; i < 3 && !failed; ++i) {
        mj_samples samples = {v, v + reps, v + 2 * reps, v + 3 * reps, 0};
        mjModel *m;
        mjData *d;
        emg_mujoco_gyros *set;
        failed = mj_tree_build(depths[i], &m, &d, &set);
        if (!failed) failed = mj_measure(m, d, set, steps, reps, &samples);
        if (!failed) {
            bench_stats s_apply = bench_stats_of(samples.apply, reps), s_off = bench_stats_of(samples.off_step, reps);
            double per = s_apply.median / MJ_TREE_BODIES;
            bench_putf(run, per, "mujoco.tree.depth%d.ns_per_gyro", depths[i]);
            bench_putf(run, (double)m->nv, "mujoco.tree.depth%d.nv", depths[i]);
            bench_putf(run, s_off.median, "mujoco.tree.depth%d.step_off_ns", depths[i]);
            printf("  depth %-2d nv %d: step %10.1f ns, dispatcher %8.1f ns (%6.1f ns per body)\n", depths[i], m->nv,
                   s_off.median, s_apply.median, per);
        }
        emg_mujoco_gyros_destroy(set);
        if (d) mj_deleteData(d);
        if (m) mj_deleteModel(m);
    }
    free(v);
    return failed;
}

int bench_mujoco_run(bench_run *run)
{
    emg_model model;
    emg_error err;
    if (bench_model(&model, &err) != EMG_OK) {
        fprintf(stderr, "emgyro_bench: mujoco: the benchmark model is invalid: %s\n", err.message);
        return 1;
    }
    if (emg_mujoco_check_build(&err) != EMG_OK) {
        fprintf(stderr, "emgyro_bench: mujoco: %s\n", err.message);
        return 1;
    }
    bench_putf(run, (double)mj_version(), "machine.mujoco_version");
    FILE *csv = bench_open_csv(run, "mujoco.csv");
    int failed = !csv;
    if (csv)
        fprintf(csv,
                "integrator,N,steps_per_rep,reps,step_off_ns_median,step_off_ns_min,step_off_ns_max,"
                "apply_ns_median,apply_ns_min,apply_ns_max,step_off_ns_per_gyro,overhead_ns_per_gyro,"
                "overhead_pct,overhead_pct_min,overhead_pct_max,apply_allocs_per_step\n");
    printf("\n# mujoco: mj_step per step, N ball-jointed gyros, h = %g s, dispatcher off/on interleaved (%d reps after "
           "a warm-up)\n",
           MJ_H, run->config->reps);
    static const mjtIntegrator ints[3] = {mjINT_EULER, mjINT_IMPLICIT, mjINT_RK4};
    static const char *const keys[3] = {"euler", "implicit", "rk4"};
    int max_n = run->config->max_gyros < MJ_MAX_GYROS ? run->config->max_gyros : MJ_MAX_GYROS;
    for (int i = 0; i < 3 && !failed; ++i)
        for (int n = run->config->min_gyros; n <= max_n && !failed; n *= 10) {
            if (ints[i] == mjINT_IMPLICIT && n > MJ_MAX_IMPLICIT_GYROS) {
                /* MuJoCo 2.2.2's implicit step grows faster than N (85 us per gyro at N = 100 against 10 at
                 * N = 10) and overflows its stack at N = 1000 (mj_loadXML: "engine error: Stack overflow") */
                printf("  %-9s N=%-5d skipped: MuJoCo 2.2.2's implicit step does not scale to it (stack overflow at "
                       "N = 1000)\n",
                       keys[i], n);
                bench_putf(run, 1.0, "mujoco.%s.N%d.skipped", keys[i], n);
                continue;
            }
            failed |= mj_cell(run, csv, &model, ints[i], keys[i], n);
        }
    failed |= bench_close_csv(run, csv, "mujoco.csv", !failed);
    if (!failed) failed = mj_tree_run(run);
    return failed;
}
#else
int bench_mujoco_run(bench_run *run)
{
    (void)run;
    printf("\n# mujoco: skipped: the MuJoCo adapter (emgyro_mujoco) is not built\n");
    return 0;
}
#endif
