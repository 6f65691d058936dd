/* Part "ode", continued: attach + detach cost per gyro at N = 1e3, 1e4,
 * 1e5 (O(1) amortised: flat in N), keys ode.attach_detach.N<N>.ns_per_gyro
 * (attach all, detach all, attach all again, detach all: the second round
 * reuses freed slots; the figure is the median over reps of (total time) /
 * (2 N)). Beside it, ode.attach_detach.N<N>.body_read_ns_per_gyro: one read
 * of each body's mass and pose in the same order, the part of the cost that
 * is the memory hierarchy (N = 1e5 bodies do not fit in the caches), not
 * the algorithm. In a smoke run N = 1e3 only.
 * The accurate mode's cost: ode.accurate.<stepper>.<h60Hz|h1kHz>.{plain,
 * accurate}_ns_per_gyro and .cost_ratio, emg_ode_step on 100 pivoted gyros
 * with and without every gyro in accurate mode (default settings). */
#include <stdio.h>
#include <stdlib.h>
#include "bench.h"

#ifdef EMGYRO_BENCH_HAVE_ODE
#include <ode/ode.h>
#include "emgyro/ode.h"

static int attach_cell(bench_run *run, const emg_model *model, int n)
{
    dWorldID world = dWorldCreate();
    dWorldSetGravity(world, 0, 0, -model->def.gravity);
    dBodyID *bodies = malloc((size_t)n * sizeof(dBodyID));
    int *index = malloc((size_t)n * sizeof *index);
    int reps = run->config->smoke ? 1 : run->config->reps;
    double *ns = malloc((size_t)reps * sizeof *ns);
    double *touch = malloc((size_t)reps * sizeof *touch);
    emg_ode_gyros *set = NULL;
    emg_error err;
    int failed = !bodies || !index || !ns || !touch || emg_ode_gyros_create(world, &set, &err) != EMG_OK;
    for (int i = 0; i < n && !failed; ++i) {
        emg_ode_build_def bd = emg_ode_build_def_default();
        bd.model = model;
        bench_state(i, &bd.state0);
        bd.fixed_point_world[0] = (double)i;
        dJointID joint;
        failed = emg_ode_build_gyro(world, &bd, &bodies[i], &joint, &err) != EMG_OK;
    }
    for (int r = 0; r < reps && !failed; ++r) {
        double t0 = bench_now_ns();
        for (int round = 0; round < 2 && !failed; ++round) {
            for (int i = 0; i < n && !failed; ++i) {
                emg_ode_attach_def ad = emg_ode_attach_def_default();
                ad.model = model;
                ad.body = bodies[i];
                ad.fixed_point_world[0] = (double)i;
                failed = emg_ode_attach(set, &ad, &index[i], &err) != EMG_OK;
            }
            for (int i = 0; i < n && !failed; ++i) failed = emg_ode_detach(set, index[i], &err) != EMG_OK;
        }
        ns[r] = (bench_now_ns() - t0) / (2.0 * n);
        /* the memory part: reading each body's mass and pose once, in the same order */
        double sum = 0.0;
        t0 = bench_now_ns();
        for (int i = 0; i < n; ++i) {
            dMass m;
            dBodyGetMass(bodies[i], &m);
            sum += (double)m.mass + (double)dBodyGetQuaternion(bodies[i])[0] + (double)dBodyGetGravityMode(bodies[i]);
        }
        touch[r] = (bench_now_ns() - t0) / (double)n;
        if (!(sum > 0.0)) failed = 1;
    }
    if (failed) {
        fprintf(stderr, "emgyro_bench: ode attach N=%d: %s\n", n, err.message);
    } else {
        bench_stats s = bench_stats_of(ns, reps);
        bench_stats b = bench_stats_of(touch, reps);
        bench_put_statsf(run, s, "ode.attach_detach.N%d.ns_per_gyro", n);
        bench_put_statsf(run, b, "ode.attach_detach.N%d.body_read_ns_per_gyro", n);
        printf("  attach+detach N=%-7d %.1f ns per gyro (median of %d); reading each body's mass and pose alone: "
               "%.1f ns\n",
               n, s.median, reps, b.median);
    }
    emg_ode_gyros_destroy(set);
    dWorldDestroy(world);
    free(bodies);
    free(index);
    free(ns);
    free(touch);
    return failed;
}

/* One world of n benchmark gyros stepped by emg_ode_step at h, plain or
 * with every gyro in accurate mode: the median over reps of the ns per gyro
 * and step (the world step, apply and, when accurate, the correction). */
static int accurate_cell(bench_run *run, const emg_model *model, int n, int quick, double h, int accurate,
                         double *ns_out)
{
    dWorldID world = dWorldCreate();
    dWorldSetGravity(world, 0, 0, -model->def.gravity);
    emg_ode_gyros *set = NULL;
    emg_error err;
    int failed = emg_ode_gyros_create(world, &set, &err) != EMG_OK;
    for (int i = 0; i < n && !failed; ++i) {
        emg_ode_build_def bd = emg_ode_build_def_default();
        bd.model = model;
        bench_state(i, &bd.state0);
        bd.fixed_point_world[0] = (double)i;
        dBodyID body;
        dJointID joint;
        emg_ode_attach_def ad = emg_ode_attach_def_default();
        ad.model = model;
        ad.fixed_point_world[0] = (double)i;
        int index;
        failed = emg_ode_build_gyro(world, &bd, &body, &joint, &err) != EMG_OK;
        ad.body = body;
        failed = failed || emg_ode_attach(set, &ad, &index, &err) != EMG_OK;
        failed = failed || (accurate && emg_ode_accurate_enable(set, index, NULL, &err) != EMG_OK);
    }
    int reps = run->config->smoke ? 1 : run->config->reps;
    long steps = run->config->smoke ? 2 : 200;
    double samples[1000];
    emg_ode_stepper stepper = quick ? EMG_ODE_STEPPER_QUICK : EMG_ODE_STEPPER_WORLD;
    double t = 0.0;
    for (int r = 0; r <= reps && r < 1000 && !failed; ++r) {
        double t0 = bench_now_ns();
        for (long k = 0; k < steps && !failed; ++k, t += h) failed = emg_ode_step(set, t, h, stepper, &err) != EMG_OK;
        if (r > 0) samples[r - 1] = (bench_now_ns() - t0) / (double)(steps * n); /* r = 0: warm-up */
    }
    if (failed) fprintf(stderr, "emgyro_bench: ode accurate: %s\n", err.message);
    else *ns_out = bench_stats_of(samples, reps).median;
    emg_ode_gyros_destroy(set);
    dWorldDestroy(world);
    return failed;
}

int bench_ode_extra_run(bench_run *run, const emg_model *model)
{
    printf("\n# ode: attach + detach per gyro (two rounds, the second on freed slots)\n");
    int failed = 0;
    int top = run->config->smoke ? 1000 : 100000;
    for (int n = 1000; n <= top && !failed; n *= 10) failed |= attach_cell(run, model, n);
    printf("\n# ode: accurate mode, per gyro and step (100 pivoted gyros, the benchmark model)\n");
    const int n = run->config->smoke ? 2 : 100;
    const double hs[2] = {1.0 / 60.0, 1e-3};
    const char *h_names[2] = {"h60Hz", "h1kHz"};
    for (int quick = 0; quick <= 1 && !failed; ++quick)
        for (int k = 0; k < 2 && !failed; ++k) {
            const char *stepper = quick ? "dWorldQuickStep" : "dWorldStep";
            double plain = 0.0, acc = 0.0;
            failed |= accurate_cell(run, model, n, quick, hs[k], 0, &plain);
            failed |= !failed && accurate_cell(run, model, n, quick, hs[k], 1, &acc);
            if (failed) break;
            bench_putf(run, plain, "ode.accurate.%s.%s.plain_ns_per_gyro", stepper, h_names[k]);
            bench_putf(run, acc, "ode.accurate.%s.%s.accurate_ns_per_gyro", stepper, h_names[k]);
            bench_putf(run, acc / plain, "ode.accurate.%s.%s.cost_ratio", stepper, h_names[k]);
            printf("  %-15s %s: plain %.0f ns, accurate %.0f ns per gyro and step (x%.2f)\n", stepper, h_names[k],
                   plain, acc, acc / plain);
        }
    return failed;
}

#endif
