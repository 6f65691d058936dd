// Part "bullet": btDiscreteDynamicsWorld::stepSimulation with one internal
// substep, for N gyros held by btPoint2PointConstraints
// (emg_bullet_build_gyro + emg_bullet_attach), with and without the
// adapter's per-substep work, interleaved in one run. Same method as the ODE
// part (bench_ode.c): the set is created with install_callbacks = 0 and the
// benchmark's own pre-tick and post-tick callbacks call emg_bullet_pre_tick /
// emg_bullet_post_tick in "on" repetitions only, timing themselves in both
// kinds; the adapter's cost is (callback time)_on - (callback time)_off of
// the same pair, its overhead that over the "off" step time (stepSimulation
// minus the callbacks). Writes bullet.csv and memory_bullet.csv.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <vector>

#include "emgyro/bullet.h"
#include "bench.h"

namespace {

const double kBulletH = 1e-3;  // s: the step (= the one substep)

struct TickContext {
    emg_bullet_gyros *set = nullptr;
    int on = 0;
    double cb_ns = 0.0;       // time inside the two callbacks
    long long cb_allocs = 0;  // allocations inside the two callbacks
};

// Run one of the adapter's tick callbacks, adding its time and allocations to the context's.
void timed_tick(btDynamicsWorld *world, btScalar dt, void (*tick)(emg_bullet_gyros *, double))
{
    TickContext *ctx = static_cast<TickContext *>(world->getWorldUserInfo());
    bench_alloc_counts c0 = bench_alloc_now();
    double t0 = bench_now_ns();
    if (ctx->on) tick(ctx->set, dt);
    double t1 = bench_now_ns();
    bench_alloc_counts c1 = bench_alloc_now();
    ctx->cb_ns += t1 - t0;
    ctx->cb_allocs += c1.allocations - c0.allocations;
}

void pre_tick(btDynamicsWorld *world, btScalar dt) { timed_tick(world, dt, emg_bullet_pre_tick); }

void post_tick(btDynamicsWorld *world, btScalar dt) { timed_tick(world, dt, emg_bullet_post_tick); }

struct BulletWorld {
    btDefaultCollisionConfiguration *config = nullptr;
    btCollisionDispatcher *dispatcher = nullptr;
    btDbvtBroadphase *broadphase = nullptr;
    btSequentialImpulseConstraintSolver *solver = nullptr;
    btDiscreteDynamicsWorld *world = nullptr;
    std::vector<emg_bullet_built> built;
    TickContext ctx;
    long long build_bytes = 0, build_allocs = 0, attach_bytes = 0, attach_allocs = 0;

    ~BulletWorld()
    {
        emg_bullet_gyros_destroy(ctx.set);
        for (emg_bullet_built &b : built) emg_bullet_destroy_gyro(world, &b);
        delete world;
        delete solver;
        delete broadphase;
        delete dispatcher;
        delete config;
    }
};

// An empty dynamics world with the model's gravity, room for n bodies.
void empty_world(BulletWorld &w, const emg_model *model, int n)
{
    w.config = new btDefaultCollisionConfiguration();
    w.dispatcher = new btCollisionDispatcher(w.config);
    w.broadphase = new btDbvtBroadphase();
    w.solver = new btSequentialImpulseConstraintSolver();
    w.world = new btDiscreteDynamicsWorld(w.dispatcher, w.broadphase, w.solver, w.config);
    w.world->setGravity(btVector3(0, 0, -model->def.gravity));
    w.built.reserve(static_cast<size_t>(n));
}

int build_world(BulletWorld &w, const emg_model *model, int n)
{
    emg_error err;
    empty_world(w, model, n);
    bench_alloc_counts c0 = bench_alloc_now();
    for (int i = 0; i < n; ++i) {
        emg_bullet_build_def bd = emg_bullet_build_def_default();
        bd.model = model;
        bench_state(i, &bd.state0);
        bd.fixed_point_world[0] = 2.0 * static_cast<double>(i % 100);
        bd.fixed_point_world[1] = 2.0 * static_cast<double>(i / 100);
        bd.fixed_point_world[2] = 0.0;
        emg_bullet_built built{};
        if (emg_bullet_build_gyro(w.world, &bd, &built, &err) != EMG_OK) {
            std::fprintf(stderr, "emgyro_bench: bullet: build gyro %d: %s\n", i, err.message);
            return 1;
        }
        w.built.push_back(built);
    }
    bench_alloc_counts c1 = bench_alloc_now();
    emg_bullet_gyros_def sd = emg_bullet_gyros_def_default();
    sd.install_callbacks = 0;
    if (emg_bullet_gyros_create(w.world, &sd, &w.ctx.set, &err) != EMG_OK) {
        std::fprintf(stderr, "emgyro_bench: bullet: %s\n", err.message);
        return 1;
    }
    for (int i = 0; i < n; ++i) {
        emg_bullet_attach_def ad = emg_bullet_attach_def_default();
        ad.model = model;
        ad.body = w.built[static_cast<size_t>(i)].body;
        ad.fixed_point_world[0] = 2.0 * static_cast<double>(i % 100);
        ad.fixed_point_world[1] = 2.0 * static_cast<double>(i / 100);
        ad.fixed_point_world[2] = 0.0;
        if (emg_bullet_attach(w.ctx.set, &ad, nullptr, &err) != EMG_OK) {
            std::fprintf(stderr, "emgyro_bench: bullet: attach gyro %d: %s\n", i, err.message);
            return 1;
        }
    }
    bench_alloc_counts c2 = bench_alloc_now();
    w.build_bytes = c1.live_bytes - c0.live_bytes;
    w.build_allocs = c1.allocations - c0.allocations;
    w.attach_bytes = c2.live_bytes - c1.live_bytes;
    w.attach_allocs = c2.allocations - c1.allocations;
    w.world->setInternalTickCallback(pre_tick, &w.ctx, true);
    w.world->setInternalTickCallback(post_tick, &w.ctx, false);
    return 0;
}

struct Rep {
    double total_ns = 0.0, cb_ns = 0.0;
    long long cb_allocs = 0, step_allocs = 0;
};

int run_rep(BulletWorld &w, int on, long steps, Rep &rep)
{
    rep = Rep();
    w.ctx.on = on;
    for (long k = 0; k < steps; ++k) {
        w.ctx.cb_ns = 0.0;
        w.ctx.cb_allocs = 0;
        bench_alloc_counts c0 = bench_alloc_now();
        double t0 = bench_now_ns();
        int substeps = w.world->stepSimulation(kBulletH, 1, kBulletH);
        double t1 = bench_now_ns();
        bench_alloc_counts c1 = bench_alloc_now();
        if (substeps != 1) {
            std::fprintf(stderr, "emgyro_bench: bullet: stepSimulation took %d substeps, not 1\n", substeps);
            return 1;
        }
        rep.total_ns += t1 - t0;
        rep.cb_ns += w.ctx.cb_ns;
        rep.cb_allocs += w.ctx.cb_allocs;
        rep.step_allocs += (c1.allocations - c0.allocations) - w.ctx.cb_allocs;
    }
    emg_error err;
    if (on && emg_bullet_status(w.ctx.set, &err) != EMG_OK) {
        std::fprintf(stderr, "emgyro_bench: bullet: %s\n", err.message);
        return 1;
    }
    return 0;
}

// The per-pair figures of one cell (reps entries each) and its allocation counts.
struct CellSamples {
    std::vector<double> off_step, on_step, apply, pct, diff;
    long long apply_allocs = 0, step_allocs = 0;  // in the callbacks (on), in the steps (on and off)
    explicit CellSamples(int reps)
        : off_step(static_cast<size_t>(reps)), on_step(off_step), apply(off_step), pct(off_step), diff(off_step)
    {}
};

// The pairs of one cell, off and on alternating after a warm-up pair; 0, or 1 when a repetition failed.
int measure_cell(BulletWorld &w, long steps, int reps, CellSamples &s)
{
    for (int r = -1; r < reps; ++r) {
        Rep off, on;
        int failed;
        if (r >= 0 && r % 2 == 1) failed = run_rep(w, 1, steps, on) | run_rep(w, 0, steps, off);
        else failed = run_rep(w, 0, steps, off) | run_rep(w, 1, steps, on);
        if (failed) return 1;
        if (r < 0) continue;
        const double per = 1.0 / static_cast<double>(steps);
        const size_t i = static_cast<size_t>(r);
        s.off_step[i] = (off.total_ns - off.cb_ns) * per;
        s.on_step[i] = (on.total_ns - on.cb_ns) * per;
        s.apply[i] = (on.cb_ns - off.cb_ns) * per;
        s.pct[i] = 100.0 * s.apply[i] / s.off_step[i];
        s.diff[i] = 100.0 * (on.total_ns - off.total_ns) / off.total_ns;
        s.apply_allocs += on.cb_allocs;
        s.step_allocs += on.step_allocs + off.step_allocs;
    }
    return 0;
}

// One cell's figures into the summary (bullet.stepSimulation.N<n>.*), its row of bullet.csv and its line on stdout.
void report_cell(bench_run *run, FILE *csv, int n, long steps, CellSamples &samples)
{
    const int reps = run->config->reps;
    bench_stats s_off = bench_stats_of(samples.off_step.data(), reps),
                s_on = bench_stats_of(samples.on_step.data(), reps);
    bench_stats s_apply = bench_stats_of(samples.apply.data(), reps), s_pct = bench_stats_of(samples.pct.data(), reps);
    bench_stats s_diff = bench_stats_of(samples.diff.data(), reps);
    const double apply_per_gyro = s_apply.median / n;
    const double apply_allocs_per_step = static_cast<double>(samples.apply_allocs) /
        (reps * static_cast<double>(steps));
    const double step_allocs_per_step = static_cast<double>(samples.step_allocs) /
        (2.0 * reps * static_cast<double>(steps));
    const int alloc_active = bench_alloc_now().active;

    char p[160];
    std::snprintf(p, sizeof p, "bullet.stepSimulation.N%d", n);
    bench_putf(run, static_cast<double>(steps), "%s.steps_per_rep", p);
    bench_putf(run, reps, "%s.reps", p);
    bench_put_statsf(run, s_off, "%s.step_off_ns", p);
    bench_put_statsf(run, s_on, "%s.step_on_ns", p);
    bench_put_statsf(run, s_apply, "%s.apply_ns", p);
    bench_putf(run, s_off.median / n, "%s.step_off_ns_per_gyro", p);
    bench_putf(run, apply_per_gyro, "%s.overhead_ns_per_gyro", p);
    bench_putf(run, s_pct.median, "%s.overhead_pct", p);
    bench_putf(run, s_pct.min, "%s.overhead_pct_min", p);
    bench_putf(run, s_pct.max, "%s.overhead_pct_max", p);
    bench_put_statsf(run, s_diff, "%s.total_diff_pct", p);
    if (alloc_active) {
        bench_putf(run, apply_allocs_per_step, "%s.apply_allocs_per_step", p);
        bench_putf(run, step_allocs_per_step, "%s.step_allocs_per_step", p);
    }
    if (csv)
        std::fprintf(csv,
                     "stepSimulation,%d,%ld,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
                     "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                     n, steps, reps, s_off.median, s_off.min, s_off.max, s_on.median, s_on.min, s_on.max,
                     s_apply.median, s_apply.min, s_apply.max, s_off.median / n, apply_per_gyro, s_pct.median,
                     s_pct.min, s_pct.max, s_diff.median, alloc_active ? apply_allocs_per_step : NAN,
                     alloc_active ? step_allocs_per_step : NAN);
    std::printf("  %-15s N=%-6d %6ld steps x %2d: step %12.1f ns (%8.1f ns/gyro), apply %10.1f ns (%6.1f ns/gyro), "
                "overhead %6.2f%% [%.2f, %.2f] (on-off totals %+.2f%%), allocs/step in apply %g\n",
                "stepSimulation", n, steps, reps, s_off.median, s_off.median / n, s_apply.median, apply_per_gyro,
                s_pct.median, s_pct.min, s_pct.max, s_diff.median, alloc_active ? apply_allocs_per_step : NAN);
}

// The memory figures of a world of n gyros (memory.bullet.N<n>.*, a row of memory_bullet.csv): what the set's
// attaches took, and what destroying the set (done here) gives back.
void report_memory(bench_run *run, FILE *mem_csv, BulletWorld &w, int n)
{
    const double attach_b = static_cast<double>(w.attach_bytes) / n;
    const double attach_a = static_cast<double>(w.attach_allocs) / n;
    const double build_b = static_cast<double>(w.build_bytes) / n;
    const double build_a = static_cast<double>(w.build_allocs) / n;
    bench_alloc_counts before = bench_alloc_now();
    emg_bullet_gyros_destroy(w.ctx.set);
    w.ctx.set = nullptr;
    bench_alloc_counts after = bench_alloc_now();
    const double kept = static_cast<double>(w.attach_bytes) - static_cast<double>(before.live_bytes - after.live_bytes);
    bench_putf(run, attach_b, "memory.bullet.N%d.attach_bytes_per_gyro", n);
    bench_putf(run, attach_a, "memory.bullet.N%d.attach_allocs_per_gyro", n);
    bench_putf(run, build_b, "memory.bullet.N%d.bullet_body_constraint_bytes_per_gyro", n);
    bench_putf(run, kept, "memory.bullet.N%d.bytes_kept_after_destroy", n);
    if (mem_csv)
        std::fprintf(mem_csv, "bullet,%d,%.17g,%.17g,%.17g,%.17g,%.17g\n", n, attach_b, attach_a, build_b, build_a,
                     kept);
    std::printf("  %-15s N=%-6d memory: %.1f bytes and %.3g allocations per attached gyro (set), "
                "%.1f bytes per Bullet body + constraint + shape\n",
                "", n, attach_b, attach_a, build_b);
}

int bullet_cell(bench_run *run, FILE *csv, FILE *mem_csv, const emg_model *model, int n)
{
    const int reps = run->config->reps;
    long steps = std::lround(run->config->gyro_steps / static_cast<double>(n));
    if (steps < 2) steps = 2;
    BulletWorld w;
    if (build_world(w, model, n) != 0) return 1;
    CellSamples samples(reps);
    if (measure_cell(w, steps, reps, samples) != 0) return 1;
    report_cell(run, csv, n, steps, samples);
    if (bench_alloc_now().active) report_memory(run, mem_csv, w, n);
    return 0;
}

// Attach + detach cost per gyro at N gyros: N bodies built (without
// constraints: attach checks the pose, not the joint), then per repetition
// every body attached, every one detached, and the same again into the
// freed slots (the free list). Flat in N when both are O(1) amortised.
int attach_detach_cell(bench_run *run, const emg_model *model, int n)
{
    BulletWorld w;
    emg_error err;
    empty_world(w, model, n);
    std::vector<emg_bullet_attach_def> defs(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
        emg_bullet_build_def bd = emg_bullet_build_def_default();
        bd.model = model;
        bench_state(i, &bd.state0);
        bd.fixed = 0;
        bd.fixed_point_world[0] = 2.0 * static_cast<double>(i % 1000);
        bd.fixed_point_world[1] = 2.0 * static_cast<double>(i / 1000);
        emg_bullet_built built{};
        if (emg_bullet_build_gyro(w.world, &bd, &built, &err) != EMG_OK) {
            std::fprintf(stderr, "emgyro_bench: bullet: build gyro %d: %s\n", i, err.message);
            return 1;
        }
        w.built.push_back(built);
        emg_bullet_attach_def &ad = defs[static_cast<size_t>(i)];
        ad = emg_bullet_attach_def_default();
        ad.model = model;
        ad.body = built.body;
        std::memcpy(ad.fixed_point_world, bd.fixed_point_world, sizeof ad.fixed_point_world);
    }
    if (emg_bullet_gyros_create(w.world, nullptr, &w.ctx.set, &err) != EMG_OK) {
        std::fprintf(stderr, "emgyro_bench: bullet: %s\n", err.message);
        return 1;
    }
    const int reps = run->config->reps < 3 ? 3 : run->config->reps;
    std::vector<double> first(static_cast<size_t>(reps)), again(first);
    std::vector<int> index(static_cast<size_t>(n));
    for (int r = 0; r < reps; ++r) {
        for (int pass = 0; pass < 2; ++pass) {  // 0: into a set grown from empty (first rep) or freed slots
            const double t0 = bench_now_ns();
            for (int i = 0; i < n; ++i)
                if (emg_bullet_attach(w.ctx.set, &defs[static_cast<size_t>(i)], &index[static_cast<size_t>(i)], &err) !=
                    EMG_OK) {
                    std::fprintf(stderr, "emgyro_bench: bullet: attach gyro %d: %s\n", i, err.message);
                    return 1;
                }
            for (int i = n - 1; i >= 0; --i)
                if (emg_bullet_detach(w.ctx.set, index[static_cast<size_t>(i)], &err) != EMG_OK) {
                    std::fprintf(stderr, "emgyro_bench: bullet: detach gyro %d: %s\n", i, err.message);
                    return 1;
                }
            const double per = (bench_now_ns() - t0) / n;
            (pass == 0 ? first : again)[static_cast<size_t>(r)] = per;
        }
    }
    const bench_stats s1 = bench_stats_of(first.data(), reps), s2 = bench_stats_of(again.data(), reps);
    bench_putf(run, s1.median, "bullet.attach_detach.N%d.ns_per_gyro", n);
    bench_putf(run, s2.median, "bullet.attach_detach.N%d.reattach_ns_per_gyro", n);
    std::printf("  %-15s N=%-6d attach + detach %8.1f ns/gyro (again into freed slots %8.1f ns/gyro), %d reps\n",
                "attach_detach", n, s1.median, s2.median, reps);
    return 0;
}

// One world of n benchmark gyros stepped by stepSimulation(h, 1, h) with the
// set's own tick callbacks, plain or with every gyro in accurate mode: the
// median over reps of the ns per gyro and step (the world's step, the
// adapter's callbacks and, when accurate, the correction).
int accurate_cell(bench_run *run, const emg_model *model, int n, double h, bool accurate, double *ns_out)
{
    btDefaultCollisionConfiguration config;
    btCollisionDispatcher dispatcher(&config);
    btDbvtBroadphase broadphase;
    btSequentialImpulseConstraintSolver solver;
    btDiscreteDynamicsWorld world(&dispatcher, &broadphase, &solver, &config);
    world.setGravity(btVector3(0, 0, -model->def.gravity));
    std::vector<emg_bullet_built> built(static_cast<size_t>(n));
    emg_bullet_gyros *set = nullptr;
    emg_error err;
    int failed = emg_bullet_gyros_create(&world, nullptr, &set, &err) != EMG_OK;
    for (int i = 0; i < n && !failed; ++i) {
        emg_bullet_build_def bd = emg_bullet_build_def_default();
        bd.model = model;
        bench_state(i, &bd.state0);
        bd.fixed_point_world[0] = static_cast<double>(i);
        emg_bullet_attach_def ad = emg_bullet_attach_def_default();
        ad.model = model;
        ad.fixed_point_world[0] = static_cast<double>(i);
        int index = -1;
        failed = emg_bullet_build_gyro(&world, &bd, &built[static_cast<size_t>(i)], &err) != EMG_OK;
        ad.body = built[static_cast<size_t>(i)].body;
        failed = failed || emg_bullet_attach(set, &ad, &index, &err) != EMG_OK;
        failed = failed || (accurate && emg_bullet_accurate_enable(set, index, nullptr, &err) != EMG_OK);
    }
    const int reps = run->config->smoke ? 1 : run->config->reps;
    const long steps = run->config->smoke ? 2 : 200;
    std::vector<double> samples(static_cast<size_t>(reps));
    for (int r = 0; r <= reps && !failed; ++r) {
        const double t0 = bench_now_ns();
        for (long k = 0; k < steps && !failed; ++k) failed = world.stepSimulation(h, 1, h) != 1;
        if (r > 0) samples[static_cast<size_t>(r - 1)] = (bench_now_ns() - t0) / static_cast<double>(steps * n);
    }
    if (!failed && emg_bullet_status(set, &err) != EMG_OK) failed = 1;
    if (failed) std::fprintf(stderr, "emgyro_bench: bullet accurate: %s\n", err.message);
    else *ns_out = bench_stats_of(samples.data(), reps).median;
    emg_bullet_gyros_destroy(set);
    for (emg_bullet_built &b : built) emg_bullet_destroy_gyro(&world, &b);
    return failed;
}

// The accurate mode's cost: bullet.accurate.stepSimulation.<h60Hz|h1kHz>.
// {plain,accurate}_ns_per_gyro and .cost_ratio, 100 pivoted gyros (the
// names of the ODE part's ode.accurate.* keys).
int accurate_part(bench_run *run, const emg_model *model)
{
    std::printf("\n# bullet: accurate mode, per gyro and step (100 pivoted gyros, the benchmark model)\n");
    const int n = run->config->smoke ? 2 : 100;
    const double hs[2] = {1.0 / 60.0, 1e-3};
    const char *h_names[2] = {"h60Hz", "h1kHz"};
    int failed = 0;
    for (int k = 0; k < 2 && !failed; ++k) {
        double plain = 0.0, acc = 0.0;
        failed |= accurate_cell(run, model, n, hs[k], false, &plain);
        failed |= !failed && accurate_cell(run, model, n, hs[k], true, &acc);
        if (failed) break;
        bench_putf(run, plain, "bullet.accurate.stepSimulation.%s.plain_ns_per_gyro", h_names[k]);
        bench_putf(run, acc, "bullet.accurate.stepSimulation.%s.accurate_ns_per_gyro", h_names[k]);
        bench_putf(run, acc / plain, "bullet.accurate.stepSimulation.%s.cost_ratio", h_names[k]);
        std::printf("  stepSimulation %s: plain %.0f ns, accurate %.0f ns per gyro and step (x%.2f)\n", h_names[k],
                    plain, acc, acc / plain);
    }
    return failed;
}

}  // namespace

extern "C" int bench_bullet_run(bench_run *run)
{
    emg_model model;
    emg_error err;
    if (bench_model(&model, &err) != EMG_OK) {
        std::fprintf(stderr, "emgyro_bench: bullet: the benchmark model is invalid: %s\n", err.message);
        return 1;
    }
    if (emg_bullet_check_build(&err) != EMG_OK) {
        std::fprintf(stderr, "emgyro_bench: bullet: %s\n", err.message);
        return 1;
    }
    char version[32];
    std::snprintf(version, sizeof version, "%d", btGetVersion());
    bench_put_str(run, "machine.bullet_version", version);
    FILE *csv = bench_open_csv(run, "bullet.csv");
    FILE *mem_csv = bench_open_csv(run, "memory_bullet.csv");
    int failed = !csv || !mem_csv;
    if (csv)
        std::fprintf(csv,
                     "stepper,N,steps_per_rep,reps,step_off_ns_median,step_off_ns_min,step_off_ns_max,"
                     "step_on_ns_median,step_on_ns_min,step_on_ns_max,apply_ns_median,apply_ns_min,apply_ns_max,"
                     "step_off_ns_per_gyro,overhead_ns_per_gyro,overhead_pct,overhead_pct_min,overhead_pct_max,"
                     "total_diff_pct,apply_allocs_per_step,step_allocs_per_step\n");
    if (mem_csv)
        std::fprintf(mem_csv,
                     "engine,N,attach_bytes_per_gyro,attach_allocs_per_gyro,engine_bytes_per_gyro,"
                     "engine_allocs_per_gyro,bytes_kept_after_destroy\n");
    std::printf("\n# bullet: stepSimulation(h, 1, h), N gyros with point constraints, h = %g s, plugin off/on "
                "interleaved (%d reps after a warm-up)\n",
                kBulletH, run->config->reps);
    try {
        for (int n = run->config->min_gyros; n <= run->config->max_gyros && !failed; n *= 10)
            failed |= bullet_cell(run, csv, mem_csv, &model, n);
        // Attach + detach at 1e3, 1e4, 1e5 gyros in a full run (up to 10 max_gyros).
        for (int n = 1000; n <= 10 * run->config->max_gyros && n <= 100000 && !failed; n *= 10)
            failed |= attach_detach_cell(run, &model, n);
        if (!failed) failed |= accurate_part(run, &model);
    } catch (const std::bad_alloc &) {
        std::fprintf(stderr, "emgyro_bench: bullet: out of memory\n");
        failed = 1;
    }
    double rk4_ns, off, apply;
    if (!failed && bench_get(run, "core.rk4_step.ns", &rk4_ns) && rk4_ns > 0.0 &&
        bench_get(run, "bullet.stepSimulation.N1.step_off_ns", &off) &&
        bench_get(run, "bullet.stepSimulation.N1.apply_ns", &apply)) {
        bench_put(run, "ratio.bullet_step_over_rk4_step.stepSimulation.N1", (off + apply) / rk4_ns);
        std::printf("  stepSimulation N=1: Bullet step (+ plugin) / RK4 step = %.3g\n", (off + apply) / rk4_ns);
    }
    failed |= bench_close_csv(run, csv, "bullet.csv", !failed);
    failed |= bench_close_csv(run, mem_csv, "memory_bullet.csv", !failed);
    return failed;
}
