/* Part "core": torque evaluation per call (each term and the sum), one RK4
 * step of one gyro, and the averaged predictor's closed-form evaluation at a
 * far t against RK4 integrating to the same t. Writes core.csv and
 * averaged.csv. */
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "bench.h"
#include "emgyro/run.h"

#define STATE_RING 64 /* distinct states cycled through by the torque loops */

typedef void torque_fn(const emg_model *model, const emg_state *state, double torque_body[3]);

/* The loop and call overhead alone: same signature, does nothing useful. */
static void torque_none(const emg_model *model, const emg_state *state, double torque_body[3])
{
    (void)model;
    torque_body[0] = state->w_body[0];
    torque_body[1] = 0.0;
    torque_body[2] = 0.0;
}

/* A benchmark-only reference for emg_torque_total (no user perturbation):
 * one rotation matrix from q, then the closed forms of docs/physics.md section 2
 * in body axes, gamma = R^T Z, c = R^T dir, b = R^T B:
 *   weight     k (g2, -g1, 0)
 *   Newtonian  N (C - A) c3 (c2, -c1, 0)          (= N c x (I c), I = diag(A, A, C))
 *   Lorentz    Q l^2 b3 (wy, -wx, 0)              (= r_Q x Q ((w x r_Q) x b), r_Q = (0, 0, l))
 *   dissipative (-I1 wx, -I1 wy, -I3 wz + tau3).
 * It shows what one torque evaluation can cost; the run checks that it
 * equals emg_torque_total (core.torque.lean_reference_max_rel_diff). */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static void
torque_lean_reference(const emg_model *model, const emg_state *state, double out[3])
{
    const double w = state->q[0], x = state->q[1], y = state->q[2], z = state->q[3];
    /* rows of R^T = columns of R (body to world) */
    const double c0[3] = {1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z), 2.0 * (x * z - w * y)};
    const double c1[3] = {2.0 * (x * y - w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z + w * x)};
    const double c2[3] = {2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y)};
    const double *dir = model->newtonian_dir_world, *B = model->field_world;
    const double g1 = c0[2], g2 = c1[2];
    const double d1 = c0[0] * dir[0] + c0[1] * dir[1] + c0[2] * dir[2];
    const double d2 = c1[0] * dir[0] + c1[1] * dir[1] + c1[2] * dir[2];
    const double d3 = c2[0] * dir[0] + c2[1] * dir[1] + c2[2] * dir[2];
    const double b3 = c2[0] * B[0] + c2[1] * B[1] + c2[2] * B[2];
    const double kn = model->N * (model->def.C - model->def.A) * d3;
    const double l = model->def.charge_offset, kl = model->def.charge * l * l * b3;
    const double *wb = state->w_body;
    out[0] = model->k * g2 + kn * d2 + kl * wb[1] - model->def.I1 * wb[0];
    out[1] = -model->k * g1 - kn * d1 - kl * wb[0] - model->def.I1 * wb[1];
    out[2] = -model->def.I3 * wb[2] + model->def.tau3;
}

static void csv_row(FILE *f, const char *figure, const char *unit, bench_stats s, long calls)
{
    if (f) fprintf(f, "%s,%s,%.17g,%.17g,%.17g,%d,%ld\n", figure, unit, s.median, s.min, s.max, s.n, calls);
}

/* ns per call of fn over `calls` calls cycling through ring[], median of reps. */
static bench_stats time_torque(const bench_run *run, torque_fn *fn_in, const emg_model *model,
                               const emg_state ring[STATE_RING], long calls, double *values)
{
    torque_fn *volatile fn_slot = fn_in; /* loaded through volatile: never inlined or hoisted */
    volatile double sink = 0.0;
    int reps = run->config->reps;
    for (int r = -1; r < reps; ++r) {
        torque_fn *fn = fn_slot;
        double acc = 0.0, out[3];
        double t0 = bench_now_ns();
        for (long i = 0; i < calls; ++i) {
            fn(model, &ring[i & (STATE_RING - 1)], out);
            acc += out[0] + out[1] + out[2];
        }
        double t1 = bench_now_ns();
        sink += acc;
        if (r >= 0) values[r] = (t1 - t0) / (double)calls;
    }
    (void)sink;
    return bench_stats_of(values, reps);
}

static int bench_torque(bench_run *run, FILE *csv, const emg_model *model, double *values)
{
    emg_state ring[STATE_RING];
    for (int i = 0; i < STATE_RING; ++i) {
        const double euler[3] = {0.1 * i, 0.2 + 0.04 * i, 0.3 * i};
        const double w[3] = {0.5 - 0.01 * i, 0.2 + 0.02 * i, 20.0 - 0.1 * i};
        emg_state_from_euler(&ring[i], 0.001 * i, euler, w, NULL);
    }
    static const struct {
        const char *name;
        torque_fn *fn;
    } terms[] = {
        {"call_overhead", torque_none},
        {"gravity", emg_torque_gravity},
        {"newtonian", emg_torque_newtonian},
        {"lorentz", emg_torque_lorentz},
        {"dissipative", emg_torque_dissipative},
        {"total", emg_torque_total},
        {"lean_reference", torque_lean_reference},
    };
    /* the reference must give emg_torque_total's numbers */
    double worst = 0.0;
    for (int i = 0; i < STATE_RING; ++i) {
        double a[3], b[3];
        emg_torque_total(model, &ring[i], a);
        torque_lean_reference(model, &ring[i], b);
        const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
        double rel = emg_vec3_norm(d) / fmax(emg_vec3_norm(a), 1e-300);
        if (!(rel <= worst)) worst = rel;
    }
    bench_put(run, "core.torque.lean_reference_max_rel_diff", worst);
    long calls = run->config->smoke ? 100 : 200000;
    printf("\n# core: torque evaluation per call (ns), %ld calls x %d reps\n", calls, run->config->reps);
    for (size_t k = 0; k < sizeof terms / sizeof terms[0]; ++k) {
        bench_stats s = time_torque(run, terms[k].fn, model, ring, calls, values);
        char path[128];
        snprintf(path, sizeof path, "core.torque.%s.ns", terms[k].name);
        bench_put_stats(run, path, s);
        csv_row(csv, path, "ns", s, calls);
        printf("  %-14s median %8.2f  min %8.2f  max %8.2f\n", terms[k].name, s.median, s.min, s.max);
    }
    return 0;
}

/* ns per RK4 step of one gyro; returns the stats. */
static bench_stats time_rk4_step(const bench_run *run, const emg_model *model, const emg_state *s0, double h,
                                 long steps, double *values, int *failed)
{
    int reps = run->config->reps;
    *failed = 0;
    for (int r = -1; r < reps; ++r) {
        emg_state s = *s0;
        emg_error err;
        double t0 = bench_now_ns();
        emg_status st = emg_rk4_integrate(model, &s, h, steps, &err);
        double t1 = bench_now_ns();
        if (st != EMG_OK) {
            fprintf(stderr, "emgyro_bench: core: RK4 failed: %s\n", err.message);
            *failed = 1;
            bench_stats none = {0, 0, 0, 0};
            return none;
        }
        if (r >= 0) values[r] = (t1 - t0) / (double)steps;
    }
    return bench_stats_of(values, reps);
}

static int bench_rk4(bench_run *run, FILE *csv, const emg_model *model, double *values)
{
    emg_state s0;
    bench_state(0, &s0);
    long steps = run->config->smoke ? 10 : 20000;
    int failed;
    bench_stats s = time_rk4_step(run, model, &s0, 1e-3, steps, values, &failed);
    if (failed) return 1;
    bench_put_stats(run, "core.rk4_step.ns", s);
    csv_row(csv, "core.rk4_step.ns", "ns", s, steps);
    printf("\n# core: one RK4 step of one gyro (every term), h = 1e-3 s, %ld steps x %d reps\n", steps,
           run->config->reps);
    printf("  rk4_step       median %8.2f  min %8.2f  max %8.2f ns\n", s.median, s.min, s.max);
    /* what the step would cost with the reference torque: RK4 evaluates the torque 4 times */
    double total, lean;
    if (bench_get(run, "core.torque.total.ns", &total) && bench_get(run, "core.torque.lean_reference.ns", &lean)) {
        double est = s.median - 4.0 * (total - lean);
        bench_put(run, "core.rk4_step.torque_share_pct", 100.0 * 4.0 * total / s.median);
        bench_put(run, "core.rk4_step.estimated_with_lean_torque_ns", est);
        printf("  (4 torque evaluations are %.0f%% of the step; with the lean reference torque the step would be "
               "about %.0f ns)\n",
               100.0 * 4.0 * total / s.median, est);
    }
    return 0;
}

/* The cost [ns] of one emg_avg_init call (model, s0, t_far) into *avg, over the repetitions (values: scratch). */
static bench_stats time_avg_init(const bench_run *run, const emg_model *model, const emg_state *s0, double t_far,
                                 emg_avg *avg, double *values)
{
    int reps = run->config->reps;
    for (int r = -1; r < reps; ++r) {
        const long calls = run->config->smoke ? 2 : 2000;
        double t0 = bench_now_ns();
        for (long i = 0; i < calls; ++i) emg_avg_init(avg, model, s0, t_far, NULL);
        double t1 = bench_now_ns();
        if (r >= 0) values[r] = (t1 - t0) / (double)calls;
    }
    return bench_stats_of(values, reps);
}

/* The cost [ns] of one emg_avg_eval call at (about) t_far, over the repetitions (values: scratch). */
static bench_stats time_avg_eval(const bench_run *run, const emg_avg *avg, double t_far, double *values)
{
    int reps = run->config->reps;
    emg_avg_sample sample;
    volatile double sink = 0.0;
    for (int r = -1; r < reps; ++r) {
        const long calls = run->config->smoke ? 2 : 20000;
        double t0 = bench_now_ns();
        for (long i = 0; i < calls; ++i) {
            emg_avg_eval(avg, t_far * (1.0 - 1e-12 * (double)(i & 7)), &sample, NULL);
            sink += sample.w_body[0];
        }
        double t1 = bench_now_ns();
        if (r >= 0) values[r] = (t1 - t0) / (double)calls;
    }
    (void)sink;
    return bench_stats_of(values, reps);
}

/* The cost [ns] of RK4 from s0 over `steps` steps of dt, over the repetitions (values: scratch), into *stats, and
 * the state it ends in into *s_end; 0, or 1 after printing why RK4 failed. */
static int time_rk4_to(const bench_run *run, const emg_model *model, const emg_state *s0, double dt, long steps,
                       const char *scene_name, double *values, bench_stats *stats, emg_state *s_end)
{
    int reps = run->config->reps;
    emg_error err;
    *s_end = *s0;
    for (int r = -1; r < reps; ++r) {
        emg_state s = *s0;
        double t0 = bench_now_ns();
        emg_status st = emg_rk4_integrate(model, &s, dt, steps, &err);
        double t1 = bench_now_ns();
        if (st != EMG_OK) {
            fprintf(stderr, "emgyro_bench: core: RK4 on %s failed: %s\n", scene_name, err.message);
            return 1;
        }
        if (r >= 0) values[r] = t1 - t0;
        *s_end = s;
    }
    *stats = bench_stats_of(values, reps);
    return 0;
}

/* The averaged predictor's figures on one scene. */
typedef struct avg_figures {
    double t_far, dt;
    long steps;
    bench_stats init, eval, rk4;
    double err_avg, err_rk4; /* axis errors at t_far against the fine RK4 [rad] */
} avg_figures;

/* One scene's figures into the summary (core.averaged.<scene>.*), its row of averaged.csv and its line on stdout. */
static void report_averaged(bench_run *run, FILE *csv, const char *scene_name, const avg_figures *a)
{
    double speedup = a->rk4.median / a->eval.median;
    double speedup_with_init = a->rk4.median / (a->eval.median + a->init.median);
    bench_putf(run, a->t_far, "core.averaged.%s.t_far_s", scene_name);
    bench_putf(run, a->dt, "core.averaged.%s.rk4_dt_s", scene_name);
    bench_put_statsf(run, a->init, "core.averaged.%s.init_ns", scene_name);
    bench_put_statsf(run, a->eval, "core.averaged.%s.eval_ns", scene_name);
    bench_put_statsf(run, a->rk4, "core.averaged.%s.rk4_to_t_far_ns", scene_name);
    bench_putf(run, speedup, "core.averaged.%s.speedup_eval_over_rk4", scene_name);
    bench_putf(run, speedup_with_init, "core.averaged.%s.speedup_init_eval_over_rk4", scene_name);
    bench_putf(run, a->err_avg, "core.averaged.%s.axis_error_avg_rad", scene_name);
    bench_putf(run, a->err_rk4, "core.averaged.%s.axis_error_rk4_rad", scene_name);
    if (csv)
        fprintf(csv, "%s,%.17g,%.17g,%ld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                scene_name, a->t_far, a->dt, a->steps, a->init.median, a->init.min, a->init.max, a->eval.median,
                a->eval.min, a->eval.max, a->rk4.median, a->rk4.min, a->rk4.max, speedup, a->err_avg, a->err_rk4);
    printf("  %-15s t = %5.2f s: init %8.1f ns, eval %8.1f ns; RK4 (%ld steps of %g s) %12.0f ns; "
           "speed-up %.3g (with init %.3g); axis error at t: averaged %.3g rad, RK4 %.3g rad\n",
           scene_name, a->t_far, a->init.median, a->eval.median, a->steps, a->dt, a->rk4.median, speedup,
           speedup_with_init, a->err_avg, a->err_rk4);
}

/* The averaged predictor at t_far = the scene's t_end against RK4 with the scene's dt to the same t, and both
 * against a fine RK4 (dt / 10): the timings and accuracy of bench_averaged_scene (scene loaded); 0 or 1. */
static int measure_averaged(const bench_run *run, const emg_scene *scene, const char *scene_name, double *values,
                            avg_figures *a, emg_avg *avg)
{
    const emg_model *model = &scene->gyros[0].model;
    const emg_state s0 = scene->gyros[0].state0;
    emg_error err;
    a->init = time_avg_init(run, model, &s0, a->t_far, avg, values);
    a->eval = time_avg_eval(run, avg, a->t_far, values);
    emg_avg_sample sample;
    emg_status st = emg_avg_eval(avg, a->t_far, &sample, &err);
    if (st != EMG_OK) {
        fprintf(stderr, "emgyro_bench: core: averaged eval on %s failed: %s\n", scene_name, err.message);
        return 1;
    }
    emg_state s_rk4;
    if (time_rk4_to(run, model, &s0, a->dt, a->steps, scene_name, values, &a->rk4, &s_rk4) != 0) return 1;
    /* accuracy of both at t_far against RK4 with dt / 10 */
    emg_state truth = s0;
    st = emg_rk4_integrate(model, &truth, a->dt / 10.0, 10 * a->steps, &err);
    if (st != EMG_OK) {
        fprintf(stderr, "emgyro_bench: core: RK4 truth on %s failed: %s\n", scene_name, err.message);
        return 1;
    }
    a->err_avg = emg_run_axis_error(&sample.state, &truth);
    a->err_rk4 = emg_run_axis_error(&s_rk4, &truth);
    return 0;
}

/* The averaged predictor on one scene (measure_averaged), or a note that it refuses the scene. */
static int bench_averaged_scene(bench_run *run, FILE *csv, const char *scene_name, double *values)
{
    emg_scene scene;
    memset(&scene, 0, sizeof scene);
    if (bench_load_scene(run, scene_name, &scene) != EMG_OK) return 1;
    avg_figures a;
    memset(&a, 0, sizeof a);
    a.t_far = run->config->smoke ? 10.0 * scene.dt : scene.t_end;
    a.dt = scene.dt;
    a.steps = lround(a.t_far / scene.dt);
    emg_error err;
    emg_avg avg;
    emg_status st = emg_avg_init(&avg, &scene.gyros[0].model, &scene.gyros[0].state0, a.t_far, &err);
    if (st != EMG_OK) {
        printf("  averaged on %s: skipped: the predictor refuses it (%s: %s)\n", scene_name, emg_status_name(st),
               err.message);
        bench_putf(run, 1.0, "core.averaged.%s.skipped", scene_name);
        emg_scene_free(&scene);
        return 0;
    }
    int failed = measure_averaged(run, &scene, scene_name, values, &a, &avg);
    if (!failed) report_averaged(run, csv, scene_name, &a);
    emg_scene_free(&scene);
    return failed;
}

int bench_core_run(bench_run *run)
{
    emg_model model;
    emg_error err;
    if (bench_model(&model, &err) != EMG_OK) {
        fprintf(stderr, "emgyro_bench: core: the benchmark model is invalid: %s\n", err.message);
        return 1;
    }
    double *values = calloc((size_t)run->config->reps, sizeof *values);
    if (!values) return 1;
    int failed = 0;
    FILE *csv = bench_open_csv(run, "core.csv");
    if (!csv) failed = 1;
    if (csv) fprintf(csv, "figure,unit,median,min,max,reps,calls_per_rep\n");
    failed |= bench_torque(run, csv, &model, values);
    failed |= bench_rk4(run, csv, &model, values);
    failed |= bench_close_csv(run, csv, "core.csv", !failed);

    FILE *acsv = bench_open_csv(run, "averaged.csv");
    if (!acsv) failed = 1;
    if (acsv)
        fprintf(acsv,
                "scene,t_far_s,rk4_dt_s,rk4_steps,init_ns_median,init_ns_min,init_ns_max,eval_ns_median,"
                "eval_ns_min,eval_ns_max,rk4_ns_median,rk4_ns_min,rk4_ns_max,speedup_eval_over_rk4,"
                "axis_error_avg_rad,axis_error_rk4_rad\n");
    printf("\n# core: averaged predictor at a far t against RK4 to the same t (axis errors against RK4 at dt/10)\n");
    failed |= bench_averaged_scene(run, acsv, "lagrange-top", values);
    failed |= bench_averaged_scene(run, acsv, "lorentz-strong", values);
    failed |= bench_close_csv(run, acsv, "averaged.csv", !failed);
    free(values);
    return failed;
}
