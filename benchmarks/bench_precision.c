/* Part "precision": work against precision. For every engine built in
 * (rk4, averaged, ode, ode-quick, bullet, mujoco-euler, mujoco-implicit,
 * mujoco-rk4) on lagrange-top and
 * lorentz-strong, steps from coarse to fine: the wall time of the run to
 * the scene's t_end against its error with respect to an RK4 truth.
 *
 * The error is measured as docs/physics.md section 8 says: the maximum over the
 * run (samples every SAMPLE_DT) of the angle between the engine's and the
 * truth's world-frame symmetry axes, and of |w_body - w_body,truth|. The
 * axis error at t_end alone is written too. The truth is RK4 with
 * h = TRUTH_H (fourth order: its own error is below 1e-13 rad here).
 * The wall time is the median of the repetitions of the stepping loop
 * (engine steps plus one read per sample), not counting create/destroy.
 * Writes precision.csv (benchmarks/precision.gp draws it).
 */
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "bench.h"
#include "emgyro/run.h"

#define SAMPLE_DT 0.02 /* s: error samples (every h below divides it) */
#define TRUTH_H 2.5e-5 /* s: the RK4 truth's step */
#define MAX_PRECISION_REPS 5

static const double k_h_rk4[] = {2e-2, 1e-2, 5e-3, 2e-3, 1e-3};
static const double k_h_averaged[] = {2e-2, 2e-3, 2e-4};
static const double k_h_engine[] = {1e-2, 5e-3, 2e-3, 1e-3, 5e-4, 2e-4, 1e-4};

typedef struct truth_table {
    int samples;      /* t_k = k * SAMPLE_DT, k = 0 .. samples - 1 */
    emg_state *state; /* samples entries, owned */
} truth_table;

static int make_truth(const emg_scene *scene, double t_end, double sample_dt, truth_table *out)
{
    out->samples = (int)lround(t_end / sample_dt) + 1;
    out->state = malloc((size_t)out->samples * sizeof *out->state);
    if (!out->state) return 1;
    emg_state s = scene->gyros[0].state0;
    long per_sample = lround(sample_dt / TRUTH_H);
    emg_error err;
    out->state[0] = s;
    for (int k = 1; k < out->samples; ++k) {
        if (emg_rk4_integrate(&scene->gyros[0].model, &s, TRUTH_H, per_sample, &err) != EMG_OK) {
            fprintf(stderr, "emgyro_bench: precision: the RK4 truth failed: %s\n", err.message);
            return 1;
        }
        out->state[k] = s;
    }
    return 0;
}

typedef struct run_result {
    double wall_ns;
    double max_axis, max_w, end_axis;
} run_result;

/* One run of `engine` on `scene` with step h to t_end; 0 on success, 1 if
 * the engine failed (message printed), -1 if it refused to be created. */
static int run_engine(const emg_engine *engine, const emg_scene *scene, const truth_table *truth, double h,
                      double sample_dt, int want_errors, run_result *res)
{
    emg_error err;
    void *inst = NULL;
    emg_status st = engine->create(scene, &inst, &err);
    if (st != EMG_OK) {
        printf("  %-10s %-15s skipped: %s: %s\n", engine->name, scene->name, emg_status_name(st), err.message);
        return -1;
    }
    long per_sample = lround(sample_dt / h);
    emg_state s;
    double max_axis = 0.0, max_w = 0.0, end_axis = 0.0;
    double t0 = bench_now_ns();
    for (int k = 1; k < truth->samples; ++k) {
        for (long j = 0; j < per_sample; ++j) {
            st = engine->step(inst, h, &err);
            if (st != EMG_OK) {
                printf("  %-10s %-15s h = %g s: the run failed at sample %d: %s\n", engine->name, scene->name, h, k,
                       err.message);
                engine->destroy(inst);
                return 1;
            }
        }
        st = engine->read(inst, 0, &s, &err);
        if (st != EMG_OK) {
            printf("  %-10s %-15s h = %g s: read failed: %s\n", engine->name, scene->name, h, err.message);
            engine->destroy(inst);
            return 1;
        }
        if (want_errors) {
            double ea = emg_run_axis_error(&s, &truth->state[k]);
            double ew = emg_run_w_body_error(&s, &truth->state[k]);
            if (!(ea <= max_axis)) max_axis = ea; /* a NaN propagates */
            if (!(ew <= max_w)) max_w = ew;
            end_axis = ea;
        }
    }
    double t1 = bench_now_ns();
    engine->destroy(inst);
    res->wall_ns = t1 - t0;
    if (want_errors) {
        res->max_axis = max_axis;
        res->max_w = max_w;
        res->end_axis = end_axis;
    }
    return 0;
}

static int interface_overhead(bench_run *run, const emg_scene *scene, const truth_table *truth, int reps);

static int precision_scene(bench_run *run, FILE *csv, const char *scene_name)
{
    emg_scene scene;
    memset(&scene, 0, sizeof scene);
    if (bench_load_scene(run, scene_name, &scene) != EMG_OK) return 1;
    const int smoke = run->config->smoke;
    const double t_end = smoke ? 2.0 * SAMPLE_DT : scene.t_end;
    int reps = run->config->reps < MAX_PRECISION_REPS ? run->config->reps : MAX_PRECISION_REPS;
    truth_table truth = {0, NULL};
    if (make_truth(&scene, t_end, SAMPLE_DT, &truth) != 0) {
        free(truth.state);
        emg_scene_free(&scene);
        return 1;
    }
    double *wall = calloc((size_t)reps, sizeof *wall);
    if (!wall) {
        free(truth.state);
        emg_scene_free(&scene);
        return 1;
    }
    int failed = 0;
    if (strcmp(scene_name, "lagrange-top") == 0) interface_overhead(run, &scene, &truth, reps);
    for (int e = 0; e < emg_engine_count(); ++e) {
        const emg_engine *engine = emg_engine_at(e);
        const double *hs = k_h_engine;
        int nh = (int)(sizeof k_h_engine / sizeof k_h_engine[0]);
        if (strcmp(engine->name, "rk4") == 0) {
            hs = k_h_rk4;
            nh = (int)(sizeof k_h_rk4 / sizeof k_h_rk4[0]);
        } else if (strcmp(engine->name, "averaged") == 0) {
            hs = k_h_averaged;
            nh = (int)(sizeof k_h_averaged / sizeof k_h_averaged[0]);
        }
        if (smoke) nh = 1;
        for (int i = 0; i < nh; ++i) {
            const double h = hs[i];
            run_result res = {0, 0, 0, 0};
            int rc = 0;
            for (int r = 0; r < reps && rc == 0; ++r) {
                rc = run_engine(engine, &scene, &truth, h, SAMPLE_DT, r == 0, &res);
                wall[r] = res.wall_ns * 1e-9;
            }
            if (rc < 0) {
                bench_putf(run, 1.0, "precision.%s.%s.skipped", scene_name, engine->name);
                break;
            }
            if (rc > 0) {
                bench_putf(run, h, "precision.%s.%s.failed_at_h", scene_name, engine->name);
                continue; /* a coarse step may blow up; the finer ones still count */
            }
            bench_stats s = bench_stats_of(wall, reps);
            long steps = lround(t_end / h);
            char p[192];
            snprintf(p, sizeof p, "precision.%s.%s.steps%ld", scene_name, engine->name, steps);
            bench_putf(run, h, "%s.h_s", p);
            bench_put_statsf(run, s, "%s.wall_s", p);
            bench_putf(run, res.max_axis, "%s.max_axis_error_rad", p);
            bench_putf(run, res.max_w, "%s.max_w_error_rad_s", p);
            bench_putf(run, res.end_axis, "%s.end_axis_error_rad", p);
            if (csv)
                fprintf(csv, "%s,%s,%.17g,%ld,%.17g,%.17g,%.17g,%.17g,%d,%.17g,%.17g,%.17g\n", scene_name, engine->name,
                        h, steps, t_end, s.median, s.min, s.max, reps, res.max_axis, res.max_w, res.end_axis);
            printf("  %-10s %-15s h = %-7g %7ld steps: wall %10.6f s [%.6f, %.6f]; max axis error %.3e rad, "
                   "max |w| error %.3e rad/s, axis error at t_end %.3e rad\n",
                   engine->name, scene_name, h, steps, s.median, s.min, s.max, res.max_axis, res.max_w, res.end_axis);
        }
    }
    free(wall);
    free(truth.state);
    emg_scene_free(&scene);
    return failed;
}

/* The engine interface's cost: each engine on `scene` at h = INTERFACE_H to
 * t_end, stepped directly (run_engine above: steps and a read per sample)
 * and through the run layer (emg_run_engine, what compare uses: the same
 * steps and reads, plus its finiteness and blow-up checks per sample), the
 * ratio of the median wall times: engine_interface.<engine>.overhead_ratio. */
#define INTERFACE_H 1e-3

static int interface_overhead(bench_run *run, const emg_scene *scene, const truth_table *truth, int reps)
{
    double direct[MAX_PRECISION_REPS], layered[MAX_PRECISION_REPS];
    long steps = lround((double)(truth->samples - 1) * SAMPLE_DT / INTERFACE_H);
    long every = lround(SAMPLE_DT / INTERFACE_H);
    for (int e = 0; e < emg_engine_count(); ++e) {
        const emg_engine *engine = emg_engine_at(e);
        int ok = 1;
        for (int r = 0; r < reps && ok; ++r) {
            run_result res = {0, 0, 0, 0};
            ok = run_engine(engine, scene, truth, INTERFACE_H, SAMPLE_DT, 0, &res) == 0;
            direct[r] = res.wall_ns * 1e-9;
            emg_run_info info = {0};
            ok = ok &&
                emg_run_engine(engine, scene, INTERFACE_H, steps, every, NULL, NULL, NULL, &info, NULL) == EMG_OK;
            layered[r] = info.wall_s;
        }
        if (!ok) continue; /* refused or failed: reported by the precision runs */
        bench_stats sd = bench_stats_of(direct, reps), sl = bench_stats_of(layered, reps);
        double ratio = sd.median > 0.0 ? sl.median / sd.median : 0.0;
        bench_putf(run, ratio, "engine_interface.%s.overhead_ratio", engine->name);
        printf("  %-18s through the run layer / stepped directly: %.3f (%.6f s / %.6f s, %ld steps)\n", engine->name,
               ratio, sl.median, sd.median, steps);
    }
    return 0;
}

int bench_precision_run(bench_run *run)
{
    FILE *csv = bench_open_csv(run, "precision.csv");
    if (!csv) return 1;
    fprintf(csv,
            "scene,engine,h_s,steps,t_end_s,wall_s_median,wall_s_min,wall_s_max,reps,max_axis_error_rad,"
            "max_w_error_rad_s,end_axis_error_rad\n");
    printf("\n# precision: error against RK4 (h = %g s) vs wall time to t_end; errors = max over samples every %g s\n",
           TRUTH_H, SAMPLE_DT);
    bench_put(run, "precision.truth_h_s", TRUTH_H);
    bench_put(run, "precision.sample_dt_s", SAMPLE_DT);
    bench_put_str(
        run, "precision.error_measure",
        "max over the run (samples every sample_dt_s) of the world-frame symmetry axis angle error and of "
        "|w_body error| against RK4 with truth_h_s (docs/physics.md section 8); end_axis_error_rad is the axis "
        "error at t_end");
    int failed = 0;
    failed |= precision_scene(run, csv, "lagrange-top");
    failed |= precision_scene(run, csv, "lorentz-strong");
    failed |= bench_close_csv(run, csv, "precision.csv", !failed);
    return failed;
}
