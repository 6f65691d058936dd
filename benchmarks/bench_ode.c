/* Part "ode": dWorldStep and dWorldQuickStep per step for N ball-jointed
 * gyros (emg_ode_build_gyro + emg_ode_attach), with and without
 * emg_ode_apply, interleaved in one run; the plugin's overhead per gyro and
 * as a percentage of the step; memory per attached gyro and allocations in
 * the apply path. Writes ode.csv and memory_ode.csv.
 *
 * Method. One world of N gyros per (stepper, N). Repetitions alternate
 * "off" (step only) and "on" (emg_ode_apply, then the step), in the order
 * off,on / on,off / off,on ... so that slow drifts of a shared machine hit
 * both alike. Every step is timed in the same way in both kinds:
 *   t0, [apply], t1, step, t2
 * so t1 - t0 in an "off" repetition measures the timer alone; the apply
 * cost of pair r is (t1 - t0)_on - (t1 - t0)_off, and its overhead is that
 * over the "off" step time (t2 - t1)_off of the same pair. Figures are
 * medians over the pairs, with min and max.
 *
 * A third kind of repetition, "lean", applies the same forces with a
 * benchmark-only loop (lean_apply below) to show what the adapter's checks
 * cost; the run checks first that it adds the same forces and torques as
 * emg_ode_apply (ode.lean_reference.max_rel_diff).
 */
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "bench.h"

#ifdef EMGYRO_BENCH_HAVE_ODE
#include <ode/ode.h>
#include "emgyro/ode.h"

#define ODE_H 1e-3              /* s: the step */
#define ODE_QUICK_ITERATIONS 20 /* dWorldQuickStep iterations (ODE's default) */

/* The benchmark-only lean apply: the adapter's reads and its kernel (the
 * core's emg_apply_world on constants folded at set-up, in a compact array)
 * and the adds, and nothing else: no finiteness or gravity checks and no
 * all-or-nothing scratch pass. What it measures that the adapter cannot is
 * the floor of the apply path, so emg_ode_apply minus lean_apply is the
 * cost of the adapter's checks. Never inlined, so that profiles show it
 * apart. */
typedef struct lean_gyro {
    dBodyID body;
    emg_apply_coeffs coeffs;
} lean_gyro;

static void lean_init(lean_gyro *g, dBodyID body, const emg_model *model)
{
    g->body = body;
    emg_apply_coeffs_init(&g->coeffs, model, 1, 0);
}

#if defined(__GNUC__)
__attribute__((noinline))
#endif
static void
lean_apply(const lean_gyro *gyros, int n)
{
    for (int i = 0; i < n; ++i) {
        const lean_gyro *g = &gyros[i];
        const dReal *R = dBodyGetRotation(g->body), *w = dBodyGetAngularVel(g->body);
        const dReal *v = dBodyGetLinearVel(g->body);
        const double z[3] = {R[2], R[6], R[10]}, w_world[3] = {w[0], w[1], w[2]}, v_world[3] = {v[0], v[1], v[2]};
        double f[3], t[3];
        emg_apply_world_inline(&g->coeffs, z, w_world, v_world, f, t);
        dBodyAddForce(g->body, f[0], f[1], f[2]);
        dBodyAddTorque(g->body, t[0], t[1], t[2]);
    }
}

typedef struct ode_world {
    dWorldID world;
    emg_ode_gyros *set;
    lean_gyro *lean; /* n entries, owned: the reference apply's gyros */
    int n;
    double t;
    long long build_bytes, build_allocs;   /* bodies + joints (ODE) */
    long long attach_bytes, attach_allocs; /* set create + N attaches (emgyro) */
} ode_world;

/* Sums over one repetition. */
typedef struct ode_rep {
    double apply_ns, step_ns;
    long long apply_allocs, step_allocs;
} ode_rep;

static void ode_world_destroy(ode_world *w)
{
    if (w->set) emg_ode_gyros_destroy(w->set);
    if (w->world) dWorldDestroy(w->world);
    free(w->lean);
    memset(w, 0, sizeof *w);
}

static int ode_world_build(ode_world *w, const emg_model *model, int n)
{
    emg_error err;
    memset(w, 0, sizeof *w);
    w->n = n;
    w->world = dWorldCreate();
    dWorldSetGravity(w->world, 0, 0, -model->def.gravity);
    dWorldSetQuickStepNumIterations(w->world, ODE_QUICK_ITERATIONS);
    dBodyID *bodies = malloc((size_t)n * sizeof(dBodyID));
    if (!bodies) return 1;
    bench_alloc_counts c0 = bench_alloc_now();
    for (int i = 0; i < n; ++i) {
        emg_ode_build_def bd = emg_ode_build_def_default();
        bd.model = model;
        bench_state(i, &bd.state0);
        bd.fixed_point_world[0] = 2.0 * (double)(i % 100);
        bd.fixed_point_world[1] = 2.0 * (double)(i / 100);
        bd.fixed_point_world[2] = 0.0;
        dJointID joint;
        if (emg_ode_build_gyro(w->world, &bd, &bodies[i], &joint, &err) != EMG_OK) {
            fprintf(stderr, "emgyro_bench: ode: build gyro %d: %s\n", i, err.message);
            free(bodies);
            return 1;
        }
    }
    bench_alloc_counts c1 = bench_alloc_now();
    if (emg_ode_gyros_create(w->world, &w->set, &err) != EMG_OK) {
        fprintf(stderr, "emgyro_bench: ode: %s\n", err.message);
        free(bodies);
        return 1;
    }
    for (int i = 0; i < n; ++i) {
        emg_ode_attach_def ad = emg_ode_attach_def_default();
        ad.model = model;
        ad.body = bodies[i];
        ad.fixed = 1;
        ad.fixed_point_world[0] = 2.0 * (double)(i % 100);
        ad.fixed_point_world[1] = 2.0 * (double)(i / 100);
        ad.fixed_point_world[2] = 0.0;
        if (emg_ode_attach(w->set, &ad, NULL, &err) != EMG_OK) {
            fprintf(stderr, "emgyro_bench: ode: attach gyro %d: %s\n", i, err.message);
            free(bodies);
            return 1;
        }
    }
    bench_alloc_counts c2 = bench_alloc_now();
    w->lean = malloc((size_t)n * sizeof *w->lean);
    if (!w->lean) {
        free(bodies);
        return 1;
    }
    for (int i = 0; i < n; ++i) lean_init(&w->lean[i], bodies[i], model);
    free(bodies);
    w->build_bytes = c1.live_bytes - c0.live_bytes;
    w->build_allocs = c1.allocations - c0.allocations;
    w->attach_bytes = c2.live_bytes - c1.live_bytes;
    w->attach_allocs = c2.allocations - c1.allocations;
    return 0;
}

/* |a - b| / |a| for 3-vectors (|a - b| if a = 0). */
static double rel_diff3(const double *a, const dReal *b)
{
    double d2 = 0.0, a2 = 0.0;
    for (int k = 0; k < 3; ++k) {
        d2 += (a[k] - (double)b[k]) * (a[k] - (double)b[k]);
        a2 += a[k] * a[k];
    }
    return a2 > 0.0 ? sqrt(d2 / a2) : sqrt(d2);
}

/* Check that lean_apply adds what emg_ode_apply adds, at the current state:
 * *max_rel_diff receives the largest relative difference of a body's force
 * or torque. Leaves every accumulator at zero. Returns 0, or 1 on failure. */
static int lean_check(ode_world *w, double *max_rel_diff)
{
    emg_error err;
    double *saved = malloc((size_t)w->n * 6 * sizeof *saved);
    if (!saved) return 1;
    for (int i = 0; i < w->n; ++i) {
        /* NOLINTNEXTLINE(clang-analyzer-core.CallAndMessage): ode_world_build set every w->lean[i] of w->n */
        dBodySetForce(w->lean[i].body, 0, 0, 0);
        dBodySetTorque(w->lean[i].body, 0, 0, 0);
    }
    if (emg_ode_apply(w->set, w->t, &err) != EMG_OK) {
        fprintf(stderr, "emgyro_bench: ode: apply: %s\n", err.message);
        free(saved);
        return 1;
    }
    for (int i = 0; i < w->n; ++i) {
        const dReal *f = dBodyGetForce(w->lean[i].body), *t = dBodyGetTorque(w->lean[i].body);
        for (int k = 0; k < 3; ++k) {
            saved[6 * i + k] = (double)f[k];
            saved[6 * i + 3 + k] = (double)t[k];
        }
        dBodySetForce(w->lean[i].body, 0, 0, 0);
        dBodySetTorque(w->lean[i].body, 0, 0, 0);
    }
    lean_apply(w->lean, w->n);
    double worst = 0.0;
    for (int i = 0; i < w->n; ++i) {
        double df = rel_diff3(&saved[6 * i], dBodyGetForce(w->lean[i].body));
        double dt = rel_diff3(&saved[6 * i + 3], dBodyGetTorque(w->lean[i].body));
        if (!(df <= worst)) worst = df;
        if (!(dt <= worst)) worst = dt;
        dBodySetForce(w->lean[i].body, 0, 0, 0);
        dBodySetTorque(w->lean[i].body, 0, 0, 0);
    }
    free(saved);
    *max_rel_diff = worst;
    return 0;
}

enum { MODE_OFF = 0, MODE_ON = 1, MODE_LEAN = 2 };

static int ode_rep_run(ode_world *w, int quick, int mode, long steps, ode_rep *rep)
{
    emg_error err;
    memset(rep, 0, sizeof *rep);
    for (long k = 0; k < steps; ++k) {
        bench_alloc_counts c0 = bench_alloc_now();
        double t0 = bench_now_ns();
        if (mode == MODE_ON && emg_ode_apply(w->set, w->t, &err) != EMG_OK) {
            fprintf(stderr, "emgyro_bench: ode: apply at t = %.17g s: %s\n", w->t, err.message);
            return 1;
        }
        if (mode == MODE_LEAN) lean_apply(w->lean, w->n);
        double t1 = bench_now_ns();
        bench_alloc_counts c1 = bench_alloc_now();
        int ok = quick ? dWorldQuickStep(w->world, ODE_H) : dWorldStep(w->world, ODE_H);
        double t2 = bench_now_ns();
        bench_alloc_counts c2 = bench_alloc_now();
        if (!ok) {
            fprintf(stderr, "emgyro_bench: ode: the step failed (out of memory)\n");
            return 1;
        }
        w->t += ODE_H;
        rep->apply_ns += t1 - t0;
        rep->step_ns += t2 - t1;
        rep->apply_allocs += c1.allocations - c0.allocations;
        rep->step_allocs += c2.allocations - c1.allocations;
    }
    return 0;
}

static long steps_for(const bench_run *run, int n)
{
    long steps = lround(run->config->gyro_steps / (double)n);
    return steps < 2 ? 2 : steps;
}

/* The per-repetition figures of one cell (reps entries each, in one owned block) and its allocation counts. */
typedef struct ode_samples {
    double *block; /* owned: every array below */
    double *off_step, *on_step, *apply, *pct, *off_total, *on_total, *diff_pct, *lean, *lean_pct;
    long long apply_allocs, step_allocs; /* in the plugin's apply (on) and in the steps (on and off) */
} ode_samples;

static int ode_samples_init(ode_samples *s, int reps)
{
    memset(s, 0, sizeof *s);
    s->block = calloc((size_t)reps * 10, sizeof *s->block);
    if (!s->block) return 1;
    double *v = s->block;
    s->off_step = v;
    s->on_step = v + reps;
    s->apply = v + 2 * reps;
    s->pct = v + 3 * reps;
    s->off_total = v + 4 * reps;
    s->on_total = v + 5 * reps;
    s->diff_pct = v + 6 * reps;
    s->lean = v + 7 * reps;
    s->lean_pct = v + 8 * reps;
    return 0;
}

/* The repetitions of one cell: the plugin off, on and the lean reference in a rotating order after a warm-up;
 * 0, or 1 when a step or an apply failed. */
static int ode_measure(ode_world *w, int quick, long steps, int reps, ode_samples *s)
{
    static const int orders[3][3] = {
        {MODE_OFF, MODE_ON, MODE_LEAN}, {MODE_ON, MODE_LEAN, MODE_OFF}, {MODE_LEAN, MODE_OFF, MODE_ON}};
    int failed = 0;
    for (int r = -1; r < reps && !failed; ++r) {
        ode_rep res[3];
        const int *order = orders[r < 0 ? 0 : r % 3];
        for (int k = 0; k < 3 && !failed; ++k) failed |= ode_rep_run(w, quick, order[k], steps, &res[order[k]]);
        if (failed || r < 0) continue; /* warm-up: ODE sizes its step memory on the first steps */
        const ode_rep *off = &res[MODE_OFF], *on = &res[MODE_ON], *ln = &res[MODE_LEAN];
        const double per = 1.0 / (double)steps;
        s->off_step[r] = off->step_ns * per;
        s->on_step[r] = on->step_ns * per;
        s->apply[r] = (on->apply_ns - off->apply_ns) * per;
        s->pct[r] = 100.0 * s->apply[r] / s->off_step[r];
        s->lean[r] = (ln->apply_ns - off->apply_ns) * per;
        s->lean_pct[r] = 100.0 * s->lean[r] / s->off_step[r];
        s->off_total[r] = (off->apply_ns + off->step_ns) * per;
        s->on_total[r] = (on->apply_ns + on->step_ns) * per;
        s->diff_pct[r] = 100.0 * (s->on_total[r] - s->off_total[r]) / s->off_total[r];
        s->apply_allocs += on->apply_allocs;
        s->step_allocs += on->step_allocs + off->step_allocs;
    }
    return failed;
}

/* The statistics of one cell's samples. */
typedef struct ode_cell_stats {
    bench_stats off, on, apply, pct, diff, off_total, on_total, lean, lean_pct;
    double apply_per_gyro, apply_allocs_per_step, step_allocs_per_step;
    int alloc_active;
} ode_cell_stats;

static ode_cell_stats ode_cell_stats_of(ode_samples *s, int reps, long steps, int n)
{
    ode_cell_stats c;
    c.off = bench_stats_of(s->off_step, reps);
    c.on = bench_stats_of(s->on_step, reps);
    c.apply = bench_stats_of(s->apply, reps);
    c.pct = bench_stats_of(s->pct, reps);
    c.diff = bench_stats_of(s->diff_pct, reps);
    c.off_total = bench_stats_of(s->off_total, reps);
    c.on_total = bench_stats_of(s->on_total, reps);
    c.lean = bench_stats_of(s->lean, reps);
    c.lean_pct = bench_stats_of(s->lean_pct, reps);
    c.apply_per_gyro = c.apply.median / (double)n;
    c.apply_allocs_per_step = (double)s->apply_allocs / ((double)reps * (double)steps);
    c.step_allocs_per_step = (double)s->step_allocs / (2.0 * (double)reps * (double)steps);
    c.alloc_active = bench_alloc_now().active;
    return c;
}

/* One cell's figures into the summary (under ode.<stepper>.N<n>), its row of ode.csv and its lines on stdout. */
static void ode_report(bench_run *run, FILE *csv, const char *stepper, int n, long steps, const ode_cell_stats *c,
                       double lean_rel_diff)
{
    int reps = run->config->reps;
    char p[160];
    snprintf(p, sizeof p, "ode.%s.N%d", stepper, n);
    bench_putf(run, (double)steps, "%s.steps_per_rep", p);
    bench_putf(run, (double)reps, "%s.reps", p);
    bench_put_statsf(run, c->off, "%s.step_off_ns", p);
    bench_put_statsf(run, c->on, "%s.step_on_ns", p);
    bench_put_statsf(run, c->apply, "%s.apply_ns", p);
    bench_putf(run, c->off.median / (double)n, "%s.step_off_ns_per_gyro", p);
    bench_putf(run, c->apply_per_gyro, "%s.overhead_ns_per_gyro", p);
    bench_putf(run, c->apply_per_gyro, "%s.apply_ns_per_gyro", p); /* the same figure under its per-gyro key */
    bench_putf(run, c->pct.median, "%s.overhead_pct", p);
    bench_putf(run, c->pct.min, "%s.overhead_pct_min", p);
    bench_putf(run, c->pct.max, "%s.overhead_pct_max", p);
    bench_put_statsf(run, c->diff, "%s.total_diff_pct", p);
    bench_putf(run, c->lean.median / (double)n, "%s.lean_reference_ns_per_gyro", p);
    bench_put_statsf(run, c->lean_pct, "%s.lean_reference_pct", p);
    bench_putf(run, lean_rel_diff, "%s.lean_reference_max_rel_diff", p);
    if (c->alloc_active) {
        bench_putf(run, c->apply_allocs_per_step, "%s.apply_allocs_per_step", p);
        bench_putf(run, c->step_allocs_per_step, "%s.step_allocs_per_step", p);
    }
    double apply_allocs = c->alloc_active ? c->apply_allocs_per_step : NAN;
    if (csv)
        fprintf(csv,
                "%s,%d,%ld,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
                "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                stepper, n, steps, reps, c->off.median, c->off.min, c->off.max, c->on.median, c->on.min, c->on.max,
                c->apply.median, c->apply.min, c->apply.max, c->off.median / (double)n, c->apply_per_gyro,
                c->pct.median, c->pct.min, c->pct.max, c->diff.median, c->off_total.median, c->on_total.median,
                apply_allocs, c->alloc_active ? c->step_allocs_per_step : NAN, c->lean.median / (double)n,
                c->lean_pct.median, lean_rel_diff);
    printf("  %-15s N=%-6d %6ld steps x %2d: step %12.1f ns (%8.1f ns/gyro), apply %10.1f ns (%6.1f ns/gyro), "
           "overhead %6.2f%% [%.2f, %.2f] (on-off totals %+.2f%%), allocs/step in apply %g\n",
           stepper, n, steps, reps, c->off.median, c->off.median / (double)n, c->apply.median, c->apply_per_gyro,
           c->pct.median, c->pct.min, c->pct.max, c->diff.median, apply_allocs);
    printf("  %-15s N=%-6d lean reference apply: %6.1f ns/gyro, %6.2f%% of the step (same forces within %.1e)\n", "", n,
           c->lean.median / (double)n, c->lean_pct.median, lean_rel_diff);
}

/* The memory figures of a world of n gyros (memory.ode.N<n>.*, a row of memory_ode.csv): what the set's create
 * and attaches took, and what destroying the set (done here) gives back. */
static void ode_memory_report(bench_run *run, FILE *mem_csv, ode_world *w, int n)
{
    double attach_b = (double)w->attach_bytes / (double)n, attach_a = (double)w->attach_allocs / (double)n;
    double build_b = (double)w->build_bytes / (double)n, build_a = (double)w->build_allocs / (double)n;
    /* leak check: destroying the set gives back what create + attach took */
    bench_alloc_counts before = bench_alloc_now();
    emg_ode_gyros_destroy(w->set);
    w->set = NULL;
    bench_alloc_counts after = bench_alloc_now();
    double returned = (double)(before.live_bytes - after.live_bytes);
    bench_putf(run, attach_b, "memory.ode.N%d.attach_bytes_per_gyro", n);
    bench_putf(run, attach_a, "memory.ode.N%d.attach_allocs_per_gyro", n);
    bench_putf(run, build_b, "memory.ode.N%d.ode_body_joint_bytes_per_gyro", n);
    bench_putf(run, (double)w->attach_bytes - returned, "memory.ode.N%d.bytes_kept_after_destroy", n);
    if (mem_csv)
        fprintf(mem_csv, "ode,%d,%.17g,%.17g,%.17g,%.17g,%.17g\n", n, attach_b, attach_a, build_b, build_a,
                (double)w->attach_bytes - returned);
    printf("  %-15s N=%-6d memory: %.1f bytes and %.3g allocations per attached gyro (set), "
           "%.1f bytes per ODE body + ball joint\n",
           "", n, attach_b, attach_a, build_b);
}

/* One (stepper, N) cell of the sweep. */
static int ode_cell(bench_run *run, FILE *csv, FILE *mem_csv, const emg_model *model, int quick, int n)
{
    const char *stepper = quick ? "dWorldQuickStep" : "dWorldStep";
    int reps = run->config->reps;
    long steps = steps_for(run, n);
    ode_world w;
    ode_samples samples;
    if (ode_world_build(&w, model, n) != 0 || ode_samples_init(&samples, reps) != 0) {
        ode_world_destroy(&w);
        return 1;
    }
    double lean_rel_diff = 0.0;
    int failed = lean_check(&w, &lean_rel_diff) || ode_measure(&w, quick, steps, reps, &samples);
    if (!failed) {
        ode_cell_stats stats = ode_cell_stats_of(&samples, reps, steps, n);
        ode_report(run, csv, stepper, n, steps, &stats, lean_rel_diff);
        if (!quick && stats.alloc_active) ode_memory_report(run, mem_csv, &w, n);
    }
    free(samples.block);
    ode_world_destroy(&w);
    return failed;
}

int bench_ode_run(bench_run *run)
{
    emg_model model;
    emg_error err;
    if (bench_model(&model, &err) != EMG_OK) {
        fprintf(stderr, "emgyro_bench: ode: the benchmark model is invalid: %s\n", err.message);
        return 1;
    }
    if (!dInitODE2(0)) {
        fprintf(stderr, "emgyro_bench: ode: dInitODE2 failed\n");
        return 1;
    }
    bench_put_str(run, "machine.ode_configuration", dGetConfiguration());
    if (emg_ode_check_build(&err) != EMG_OK) {
        fprintf(stderr, "emgyro_bench: ode: %s\n", err.message);
        dCloseODE();
        return 1;
    }
    FILE *csv = bench_open_csv(run, "ode.csv");
    FILE *mem_csv = bench_open_csv(run, "memory_ode.csv");
    int failed = !csv || !mem_csv;
    if (csv)
        fprintf(csv,
                "stepper,N,steps_per_rep,reps,step_off_ns_median,step_off_ns_min,step_off_ns_max,"
                "step_on_ns_median,step_on_ns_min,step_on_ns_max,apply_ns_median,apply_ns_min,apply_ns_max,"
                "step_off_ns_per_gyro,overhead_ns_per_gyro,overhead_pct,overhead_pct_min,overhead_pct_max,"
                "total_diff_pct,total_off_ns_median,total_on_ns_median,apply_allocs_per_step,"
                "step_allocs_per_step,lean_reference_ns_per_gyro,lean_reference_pct,lean_reference_max_rel_diff\n");
    if (mem_csv)
        fprintf(mem_csv,
                "engine,N,attach_bytes_per_gyro,attach_allocs_per_gyro,engine_bytes_per_gyro,"
                "engine_allocs_per_gyro,bytes_kept_after_destroy\n");
    printf("\n# ode: per step, N ball-jointed gyros, h = %g s, plugin off/on interleaved (%d reps after a warm-up)\n",
           ODE_H, run->config->reps);
    for (int quick = 0; quick <= 1 && !failed; ++quick)
        for (int n = run->config->min_gyros; n <= run->config->max_gyros && !failed; n *= 10)
            failed |= ode_cell(run, csv, mem_csv, &model, quick, n);
    if (!failed) failed |= bench_ode_extra_run(run, &model);

    /* RK4 against ODE for the same gyro (the benchmark model), same run */
    double rk4_ns;
    if (!failed && bench_get(run, "core.rk4_step.ns", &rk4_ns) && rk4_ns > 0.0) {
        for (int quick = 0; quick <= 1; ++quick) {
            const char *stepper = quick ? "dWorldQuickStep" : "dWorldStep";
            for (int n = 1; n <= run->config->max_gyros; n *= 1000) {
                double off, apply;
                char k1[160], k2[160];
                snprintf(k1, sizeof k1, "ode.%s.N%d.step_off_ns", stepper, n);
                snprintf(k2, sizeof k2, "ode.%s.N%d.apply_ns", stepper, n);
                if (!bench_get(run, k1, &off) || !bench_get(run, k2, &apply)) continue;
                double with_plugin = (off + apply) / (double)n / rk4_ns;
                double bare = off / (double)n / rk4_ns;
                bench_putf(run, with_plugin, "ratio.ode_step_over_rk4_step.%s.N%d", stepper, n);
                bench_putf(run, bare, "ratio.ode_bare_step_over_rk4_step.%s.N%d", stepper, n);
                printf("  %s N=%d: ODE step (+ plugin) per gyro / RK4 step = %.3g (bare step %.3g)\n", stepper, n,
                       with_plugin, bare);
            }
        }
    }
    failed |= bench_close_csv(run, csv, "ode.csv", !failed);
    failed |= bench_close_csv(run, mem_csv, "memory_ode.csv", !failed);
    dCloseODE();
    return failed;
}

#else

int bench_ode_run(bench_run *run)
{
    (void)run;
    printf("\n# ode: skipped: the ODE adapter (emgyro_ode) is not built\n");
    return 0;
}

#endif
