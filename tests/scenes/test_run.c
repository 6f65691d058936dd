/* The run layer (emgyro/run.h): the metrics against hand-computed values,
 * the metric table, the invariants' drift, the phase profile's start,
 * the results of concurrent jobs identical bit for bit to a serial run, the
 * work and storage checks, the DOP853 reference against RK4's refinement,
 * and the flags of a convergence study. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "emg_test.h"
#include "emgyro/emgyro.h"
#include "emgyro/run.h"

static void scene_load(const char *name, emg_scene *scene)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s.json", EMGYRO_SCENES_DIR, name);
    emg_error err;
    if (emg_scene_load_file(path, scene, &err) != EMG_OK) fail_msg("%s", err.message);
}

static emg_state state_of(double psi, double theta, double phi, const double w[3])
{
    emg_state s;
    const double e[3] = {psi, theta, phi};
    assert_int_equal(emg_state_from_euler(&s, 0.0, e, w, NULL), EMG_OK);
    return s;
}

static emg_compare_opts opts_for(const emg_scene *scene, double t_end, long every, int jobs)
{
    emg_compare_opts o = emg_compare_opts_default();
    /* the documented defaults: DOP853 at 1e-10, rk4 halvings 1 to 10, nothing kept, no hooks */
    assert_int_equal(o.ref_kind, EMG_REF_DOP853);
    assert_int_equal(o.ref_k_min, 1);
    assert_int_equal(o.ref_k_max, 10);
    EMG_ASSERT_NEAR(o.ref_tol, 1e-10, 0.0);
    assert_int_equal(o.keep_trajectories, 0);
    assert_null(o.hooks);
    o.dt = scene->dt;
    o.steps = emg_run_steps_for(t_end, scene->dt);
    o.every = every;
    o.jobs = jobs;
    return o;
}

/* The axis error is the angle between the symmetry axes: tilting theta from
 * 0.2 to 0.7 rad at psi = 0 turns the axis by 0.5 rad; from 0.05 to 3.05 by
 * 3.0 rad (where the chord |a - b| = 2 sin 1.5 = 1.995 would be far off). */
static void test_axis_error_is_the_angle(void **unused)
{
    (void)unused;
    const double w[3] = {0.1, 0.2, 30.0};
    emg_state a = state_of(0.0, 0.2, 0.4, w), b = state_of(0.0, 0.7, -1.0, w);
    EMG_ASSERT_NEAR(emg_run_axis_error(&a, &b), 0.5, 1e-15);
    emg_state c = state_of(0.0, 0.05, 0.0, w), d = state_of(0.0, 3.05, 0.0, w);
    EMG_ASSERT_NEAR(emg_run_axis_error(&c, &d), 3.0, 1e-14);
    EMG_ASSERT_NEAR(emg_run_axis_error(&a, &a), 0.0, 0.0);
}

/* Errors of a stored run against a reference: each metric a hand-computed
 * value (theta offset 0.3 rad, psi offset 2 pi + 0.1 read modulo 2 pi as
 * 0.1, a body w offset (0, 0.4, -0.3): 0.5 rad/s); per gyro and merged. */
static void test_errors_against_hand_values(void **unused)
{
    (void)unused;
    emg_scene scene;
    scene_load("many-gyros", &scene); /* 4 gyros */
    int G = scene.gyro_count;
    emg_traj ref, run;
    assert_int_equal(emg_traj_init(&ref, G, 3, NULL), EMG_OK);
    assert_int_equal(emg_traj_init(&run, G, 3, NULL), EMG_OK);
    for (long i = 0; i < 3; ++i) {
        ref.t[i] = run.t[i] = 0.01 * (double)i;
        for (int g = 0; g < G; ++g) {
            const double *e0 = scene.gyros[g].euler0, *w0 = scene.gyros[g].state0.w_body;
            double wr[3] = {w0[0], w0[1], w0[2]}, we[3] = {w0[0], w0[1] + 0.4, w0[2] - 0.3};
            double dtheta = g == 1 && i == 2 ? 0.3 : 0.0;
            ref.s[i * G + g] = state_of(e0[0], e0[1], e0[2], wr);
            run.s[i * G + g] = state_of(e0[0] + (g == 2 ? 0.1 : 0.0), e0[1] + dtheta, e0[2], g == 3 ? we : wr);
        }
        ref.n = run.n = i + 1;
    }
    emg_run_errors per[4], merged;
    assert_int_equal(emg_run_errors_eval(&scene, &run, &ref, per, &merged, NULL), EMG_OK);
    EMG_ASSERT_NEAR(per[0].axis, 0.0, 1e-15);
    EMG_ASSERT_NEAR(per[1].theta, 0.3, 1e-14);
    EMG_ASSERT_NEAR(per[1].axis, 0.3, 1e-14); /* a pure tilt turns the axis by the tilt */
    EMG_ASSERT_NEAR(per[2].psi, 0.1, 1e-14);
    EMG_ASSERT_NEAR(per[3].w_body, 0.5, 1e-14);
    EMG_ASSERT_NEAR(per[3].axis, 0.0, 1e-15);
    EMG_ASSERT_NEAR(merged.theta, 0.3, 1e-14);
    EMG_ASSERT_NEAR(merged.w_body, 0.5, 1e-14);
    EMG_ASSERT_NEAR(merged.axis, fmax(per[1].axis, per[2].axis), 0.0);
    /* every metric of the table merged: the largest over the gyros */
    int count;
    const emg_metric *metrics = emg_metric_table(&count);
    for (int k = 0; k < count; ++k) {
        double largest = 0.0;
        for (int g = 0; g < G; ++g) largest = fmax(largest, emg_metric_value(&metrics[k], &per[g]));
        assert_true(largest > 0.0);
        EMG_ASSERT_NEAR(emg_metric_value(&metrics[k], &merged), largest, 0.0);
    }
    emg_run_errors self;
    assert_int_equal(emg_run_errors_eval(&scene, &ref, &ref, NULL, &self, NULL), EMG_OK);
    EMG_ASSERT_NEAR(self.axis + self.theta + self.psi + self.w_body + self.d_energy + self.d_p_psi, 0.0, 0.0);
    emg_traj_free(&ref);
    emg_traj_free(&run);
    emg_scene_free(&scene);
}

/* The metric table: one row per field of emg_run_errors (as many rows as
 * the struct has doubles), each naming its field by the JSON key and group
 * and the table column of `emgyro compare`, and its unit, and reading that field (distinct values
 * 1 .. 8 set by name, so a row reading another field fails). */
static void test_metric_table_reads_each_field(void **unused)
{
    (void)unused;
    const emg_run_errors e = {.axis = 1.0,
                              .theta = 2.0,
                              .psi = 3.0,
                              .w_norm = 4.0,
                              .w_body = 5.0,
                              .d_energy = 6.0,
                              .d_axial = 7.0,
                              .d_p_psi = 8.0};
    static const struct {
        const char *key, *column, *group, *unit;
    } want[] = {
        {"axis_world", "err_axis_world[rad]", "max_error", "rad"},
        {"theta", "err_theta[rad]", "max_error", "rad"},
        {"psi", "err_psi[rad]", "max_error", "rad"},
        {"w_norm", "err_|w|[rad/s]", "max_error", "rad/s"},
        {"w_body", "err_w_body[rad/s]", "max_error", "rad/s"},
        {"energy", "drift_energy[J]", "max_invariant_drift", "J"},
        {"axial_momentum", "drift_C_wz", "max_invariant_drift", "kg m^2/s"},
        {"p_psi", "drift_p_psi", "max_invariant_drift", "kg m^2/s"},
    };
    int count = -1;
    const emg_metric *metrics = emg_metric_table(&count);
    assert_int_equal(count, 8);
    assert_int_equal(sizeof(emg_run_errors), (size_t)count * sizeof(double));
    for (int i = 0; i < count; ++i) {
        assert_string_equal(metrics[i].key, want[i].key);
        assert_string_equal(metrics[i].column, want[i].column);
        assert_string_equal(metrics[i].group, want[i].group);
        assert_string_equal(metrics[i].unit, want[i].unit);
        EMG_ASSERT_NEAR(emg_metric_value(&metrics[i], &e), (double)(i + 1), 0.0);
    }
}

/* The drift of the invariants over a run: the first sample's values are
 * kept and each drift is the largest |I - I_first| whichever sample holds
 * it (energy 1 -> 1.5 -> 0.2: 0.8 J; C wz 2 -> 1 -> 2: 1; p_psi 3 -> 3 ->
 * 5: 2). */
static void test_drift_is_the_largest_from_the_first(void **unused)
{
    (void)unused;
    const emg_invariants samples[3] = {{1.0, 2.0, 3.0}, {1.5, 1.0, 3.0}, {0.2, 2.0, 5.0}};
    emg_run_drift drift;
    memset(&drift, 0, sizeof drift);
    for (int i = 0; i < 3; ++i) emg_run_drift_add(&drift, &samples[i]);
    assert_int_equal(drift.samples, 3);
    EMG_ASSERT_NEAR(drift.first.energy, 1.0, 0.0);
    EMG_ASSERT_NEAR(drift.first.p_psi, 3.0, 0.0);
    EMG_ASSERT_NEAR(drift.max.energy, 0.8, 1e-15);
    EMG_ASSERT_NEAR(drift.max.axial_momentum, 1.0, 0.0);
    EMG_ASSERT_NEAR(drift.max.p_psi, 2.0, 0.0);
}

/* The phase profile counts from the start the command gives
 * (emg_run_profile_start), not from the first phase: a child with
 * EMGYRO_PROFILE=1 and its stderr in a file sets the start 100 s back and
 * runs a comparison; every line it prints starts at 100 s or later, and a
 * comparison of rk4 has both reference lines and the engine's. */
static void test_profile_counts_from_the_given_start(void **unused)
{
    (void)unused;
    FILE *f = tmpfile();
    assert_non_null(f);
    int fd = fileno(f);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        if (dup2(fd, STDERR_FILENO) < 0 || setenv("EMGYRO_PROFILE", "1", 1) != 0) _exit(3);
        if (emg_run_profile_start(emg_run_now_s() - 100.0) != 1) _exit(4);
        emg_scene scene;
        if (emg_scene_load_file(EMGYRO_SCENES_DIR "/lagrange-top.json", &scene, NULL) != EMG_OK) _exit(5);
        emg_compare_opts o = opts_for(&scene, 0.5, 10, 1);
        const emg_engine *engines[1] = {emg_engine_find("rk4")};
        emg_comparison cmp;
        if (emg_compare(&scene, engines, 1, &o, &cmp, NULL) != EMG_OK) _exit(6);
        emg_comparison_free(&cmp);
        emg_scene_free(&scene);
        _exit(0);
    }
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
    rewind(f);
    char line[256];
    int lines = 0;
    while (fgets(line, sizeof line, f)) {
        const char *thread = strstr(line, " thread ");
        assert_non_null(thread);
        double start = -1.0, end = -1.0;
        int n = 0;
        assert_int_equal(sscanf(thread, " thread %d %lf .. %lf", &n, &start, &end), 3);
        if (!(start >= 100.0 && end >= start)) fail_msg("a profile line counts from elsewhere: %s", line);
        ++lines;
    }
    fclose(f);
    assert_int_equal(lines, 3); /* reference dop853, its check run, engine rk4 */
}

static void assert_rows_equal(const emg_compare_row *a, const emg_compare_row *b, int G)
{
    assert_string_equal(a->engine->name, b->engine->name);
    /* NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): serial and threaded runs agree bit for bit */
    if (memcmp(&a->errors, &b->errors, sizeof a->errors) != 0)
        fail_msg("%s: axis error %.17g serially, %.17g on threads", a->engine->name, a->errors.axis, b->errors.axis);
    assert_int_equal(a->ok, b->ok);
    assert_int_equal(a->steps, b->steps);
    assert_int_equal(a->samples, b->samples);
    assert_memory_equal(&a->errors, &b->errors, sizeof a->errors);
    assert_memory_equal(a->per_gyro, b->per_gyro, (size_t)G * sizeof *a->per_gyro);
}

/* compare with every engine on 1 thread and on 3: the same rows, bit for
 * bit (one engine instance per thread; ODE's per-thread data). 2e-3 of
 * many-gyros every 10 steps. */
static void test_compare_jobs_bit_identical(void **unused)
{
    (void)unused;
    emg_scene scene;
    scene_load("many-gyros", &scene);
    const emg_engine *engines[EMG_COMPARE_MAX_ENGINES];
    int ne = emg_engine_count() < EMG_COMPARE_MAX_ENGINES ? emg_engine_count() : EMG_COMPARE_MAX_ENGINES;
    for (int i = 0; i < ne; ++i) engines[i] = emg_engine_at(i);
    emg_comparison serial, threaded;
    emg_compare_opts o1 = opts_for(&scene, 0.3, 10, 1), o3 = opts_for(&scene, 0.3, 10, 3);
    assert_int_equal(emg_compare(&scene, engines, ne, &o1, &serial, NULL), EMG_OK);
    assert_int_equal(emg_compare(&scene, engines, ne, &o3, &threaded, NULL), EMG_OK);
    assert_int_equal(serial.row_count, ne);
    /* the reference, made beside the engines on threads, is the one
     * emg_reference_build makes alone, bit for bit (samples, change, estimate) */
    emg_reference alone;
    assert_int_equal(emg_reference_build(&scene, &o1, (double)ne * (double)o1.steps, &alone, NULL), EMG_OK);
    const emg_reference *refs[2] = {&serial.ref, &threaded.ref};
    for (int k = 0; k < 2; ++k) {
        assert_int_equal(refs[k]->tr.n, alone.tr.n);
        assert_memory_equal(refs[k]->tr.s, alone.tr.s,
                            (size_t)alone.tr.n * (size_t)scene.gyro_count * sizeof *alone.tr.s);
        assert_memory_equal(&refs[k]->change, &alone.change, sizeof alone.change);
        assert_memory_equal(&refs[k]->error_estimate, &alone.error_estimate, sizeof alone.error_estimate);
        assert_int_equal(refs[k]->total_steps, alone.total_steps);
        assert_int_equal(refs[k]->converged, alone.converged);
    }
    EMG_ASSERT_IN(alone.change, 1e-16, 1e-8);
    emg_reference_free(&alone);
    for (int r = 0; r < ne; ++r) {
        assert_rows_equal(&serial.rows[r], &threaded.rows[r], scene.gyro_count);
        /* and every row is a real comparison: rk4 close, the others not exact */
        if (serial.rows[r].ok && strcmp(serial.rows[r].engine->name, "rk4") == 0)
            EMG_ASSERT_IN(serial.rows[r].errors.axis, 1e-14, 1e-6);
    }
    emg_comparison_free(&serial);
    emg_comparison_free(&threaded);
    emg_scene_free(&scene);
}

/* converge on 1 thread and on 2: the same levels bit for bit. */
static void test_converge_jobs_bit_identical(void **unused)
{
    (void)unused;
    emg_scene scene;
    scene_load("lagrange-top", &scene);
    const emg_engine *engines[3] = {emg_engine_find("rk4"), emg_engine_find("averaged"), NULL};
    int ne = 2;
    if (emg_engine_find("ode")) engines[ne++] = emg_engine_find("ode");
    emg_convergence a, b;
    emg_compare_opts o1 = opts_for(&scene, 0.5, 10, 1), o2 = opts_for(&scene, 0.5, 10, 2);
    o1.dt = o2.dt = 4e-3;
    o1.steps = o2.steps = 125;
    o1.every = o2.every = 5;
    assert_int_equal(emg_converge(&scene, engines, ne, 3, &o1, &a, NULL), EMG_OK);
    assert_int_equal(emg_converge(&scene, engines, ne, 3, &o2, &b, NULL), EMG_OK);
    for (int r = 0; r < ne; ++r) {
        assert_int_equal(a.rows[r].levels_done, b.rows[r].levels_done);
        for (int j = 0; j < a.rows[r].levels_done; ++j) {
            assert_memory_equal(&a.rows[r].levels[j].err_axis, &b.rows[r].levels[j].err_axis, sizeof(double));
            assert_memory_equal(&a.rows[r].levels[j].err_w_body, &b.rows[r].levels[j].err_w_body, sizeof(double));
        }
    }
    /* rk4: order 4 at each level, neither flag */
    EMG_ASSERT_IN(a.rows[0].levels[2].order_axis, 3.7, 4.3);
    assert_false(a.rows[0].h_independent);
    assert_false(a.rows[0].not_asymptotic);
    /* averaged: a closed form, h-independent, not flagged as pre-asymptotic */
    assert_true(a.rows[1].h_independent);
    assert_false(a.rows[1].not_asymptotic);
    emg_convergence_free(&a);
    emg_convergence_free(&b);
    emg_scene_free(&scene);
}

/* ODE on the paper's fast top at dt = 1e-3: orders ~0.1, not yet
 * asymptotic; flagged. */
static void test_converge_flags_pre_asymptotic(void **unused)
{
    (void)unused;
    const emg_engine *ode = emg_engine_find("ode");
    if (!ode) skip();
    emg_scene scene;
    scene_load("paper-fig3", &scene);
    emg_convergence cv;
    emg_compare_opts o = opts_for(&scene, 3.0, 10, 0);
    assert_int_equal(emg_converge(&scene, &ode, 1, 3, &o, &cv, NULL), EMG_OK);
    EMG_ASSERT_IN(cv.rows[0].levels[2].order_axis, 0.0, 0.5);
    assert_true(cv.rows[0].not_asymptotic);
    assert_false(cv.rows[0].h_independent);
    emg_convergence_free(&cv);
    emg_scene_free(&scene);
}

/* The checks before any work: an unbounded rk4 reference (24 halvings of
 * 10^4 steps: 3.4e11 gyro-steps) and a DOP853 tolerance below double
 * precision are refused; so is a plot of 5e6 samples from 2 engines (4
 * trajectories: 2e7 + 4 states). The defaults pass. */
static void test_checks_before_work(void **unused)
{
    (void)unused;
    emg_scene scene;
    scene_load("lagrange-top", &scene);
    emg_compare_opts o = opts_for(&scene, 10.0, 10, 1);
    emg_error err;
    assert_int_equal(emg_compare_check(&scene, 5, &o, &err), EMG_OK);
    o.ref_kind = EMG_REF_RK4_HALVING;
    assert_int_equal(emg_compare_check(&scene, 5, &o, &err), EMG_OK);
    o.ref_k_max = 24;
    o.ref_tol = 1e-300;
    assert_int_equal(emg_compare_check(&scene, 1, &o, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "work");
    o.ref_kind = EMG_REF_DOP853;
    assert_int_equal(emg_compare_check(&scene, 1, &o, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "ref_tol");
    o = opts_for(&scene, 5e3, 1, 1); /* 5e6 + 1 samples, 2 held by the reference */
    o.ref_kind = EMG_REF_RK4_HALVING;
    o.ref_k_max = 1;
    assert_int_equal(emg_compare_check(&scene, 2, &o, &err), EMG_OK);
    o.keep_trajectories = 1;
    assert_int_equal(emg_compare_check(&scene, 2, &o, &err), EMG_ERR_NOMEM);
    assert_string_equal(err.field, "every");
    /* the message gives the count exactly: 4 over the limit, not "2e+07" */
    if (!strstr(err.message, " is 20000004 states, more than the 20000000 ")) fail_msg("%s", err.message);
    /* a tolerance just below the dop853 floor is printed as given */
    o = opts_for(&scene, 10.0, 10, 1);
    o.ref_tol = 0.99999 * EMG_REF_DOP853_MIN_RTOL / EMG_REF_DOP853_TOL_FACTOR;
    assert_int_equal(emg_compare_check(&scene, 1, &o, &err), EMG_ERR_INVALID);
    if (!strstr(err.message, "tolerance 9.9999e-13 is not allowed") || !strstr(err.message, "(allowed: >= 1e-12,"))
        fail_msg("%s", err.message);
    emg_scene_free(&scene);
}

/* The DOP853 reference agrees with RK4's refinement to 1e-10 (the
 * refinement's own tolerance) and says so in its estimate. */
static void test_dop853_reference_matches_rk4_refinement(void **unused)
{
    (void)unused;
    static const char *const names[] = {"lagrange-top", "lorentz-strong", "damped", "newtonian"};
    for (size_t k = 0; k < sizeof names / sizeof names[0]; ++k) {
        emg_scene scene;
        scene_load(names[k], &scene);
        emg_compare_opts o = opts_for(&scene, 2.0, 10, 1);
        emg_reference dop, rk4;
        assert_int_equal(emg_reference_build(&scene, &o, 0.0, &dop, NULL), EMG_OK);
        o.ref_kind = EMG_REF_RK4_HALVING;
        assert_int_equal(emg_reference_build(&scene, &o, 0.0, &rk4, NULL), EMG_OK);
        assert_true(dop.converged && rk4.converged);
        assert_int_equal(dop.tr.n, rk4.tr.n);
        EMG_ASSERT_IN(emg_traj_diff(&dop.tr, &rk4.tr), 0.0, 1e-10);
        EMG_ASSERT_IN(dop.error_estimate, 0.0, 1e-10);
        emg_reference_free(&dop);
        emg_reference_free(&rk4);
        emg_scene_free(&scene);
    }
}

/* The errors are the largest over the samples, not the last sample's: five samples of many-gyros where
 * gyro 0 tilts by 0.1, 0.45, 0.2, 0.05, 0 rad (largest in the middle, none at the end) and gyro 2's body w
 * is off by (0, 0.3, 0.4) in sample 2 only (0.5 rad/s). Per gyro and merged, through emg_run_errors_eval
 * and through the streaming accumulator the runs use. */
static void test_errors_are_the_largest_not_the_last(void **unused)
{
    (void)unused;
    emg_scene scene;
    scene_load("many-gyros", &scene); /* 4 gyros */
    int G = scene.gyro_count;
    enum { SAMPLES = 5 };
    static const double tilt[SAMPLES] = {0.1, 0.45, 0.2, 0.05, 0.0};
    emg_traj ref, run;
    assert_int_equal(emg_traj_init(&ref, G, SAMPLES, NULL), EMG_OK);
    assert_int_equal(emg_traj_init(&run, G, SAMPLES, NULL), EMG_OK);
    for (long i = 0; i < SAMPLES; ++i) {
        ref.t[i] = run.t[i] = 0.01 * (double)i;
        for (int g = 0; g < G; ++g) {
            const double *e0 = scene.gyros[g].euler0, *w0 = scene.gyros[g].state0.w_body;
            double wr[3] = {w0[0], w0[1], w0[2]}, we[3] = {w0[0], w0[1] + 0.3, w0[2] + 0.4};
            ref.s[i * G + g] = state_of(e0[0], e0[1], e0[2], wr);
            run.s[i * G + g] = state_of(e0[0], e0[1] + (g == 0 ? tilt[i] : 0.0), e0[2], g == 2 && i == 2 ? we : wr);
        }
        ref.n = run.n = i + 1;
    }
    emg_run_errors per[4], merged;
    assert_int_equal(emg_run_errors_eval(&scene, &run, &ref, per, &merged, NULL), EMG_OK);
    EMG_ASSERT_NEAR(per[0].axis, 0.45, 1e-14); /* a pure tilt turns the axis by the tilt */
    EMG_ASSERT_NEAR(per[0].theta, 0.45, 1e-14);
    EMG_ASSERT_NEAR(per[2].w_body, 0.5, 1e-14);
    EMG_ASSERT_NEAR(per[2].axis, 0.0, 1e-15);
    EMG_ASSERT_NEAR(merged.axis, 0.45, 1e-14);
    EMG_ASSERT_NEAR(merged.w_body, 0.5, 1e-14);
    /* the accumulator, fed sample by sample */
    emg_run_errors_acc acc;
    assert_int_equal(emg_run_errors_acc_init(&acc, &scene, &ref, NULL), EMG_OK);
    for (long i = 0; i < SAMPLES; ++i)
        assert_int_equal(emg_run_errors_acc_add(&acc, i, run.t[i], &run.s[i * G], G, NULL), 0);
    EMG_ASSERT_NEAR(acc.per_gyro[0].axis, 0.45, 1e-14);
    EMG_ASSERT_NEAR(acc.per_gyro[2].w_body, 0.5, 1e-14);
    EMG_ASSERT_NEAR(acc.merged.axis, 0.45, 1e-14);
    emg_run_errors_acc_free(&acc);
    emg_traj_free(&ref);
    emg_traj_free(&run);
    emg_scene_free(&scene);
}

/* The DOP853 reference's cost pinned (the command's default: rtol = atol = 1e-13, and its check run at
 * 1e-12): over the first 10 s of lagrange-top and of paper-fig3 (sampled every 10 steps), the accepted
 * steps within 2 % of the counts recorded, the rejected ones exactly, and every step (main and check run)
 * within 2 %. A controller or error estimate that drifts from Hairer's moves these counts (a controller
 * exponent of 1/5 rejects steps, a wrong error weight multiplies the steps at 1e-13); the engine work
 * passed in leaves the reference a budget of 20 000 steps, so such a run stops instead of running on. */
static void test_dop853_reference_cost_pinned(void **unused)
{
    (void)unused;
    static const struct {
        const char *scene;
        long steps, rejected, total_steps;
    } recorded[] = {{"lagrange-top", 766, 0, 1341}, {"paper-fig3", 3112, 1, 5447}};
    for (size_t k = 0; k < sizeof recorded / sizeof recorded[0]; ++k) {
        emg_scene scene;
        scene_load(recorded[k].scene, &scene);
        emg_compare_opts o = opts_for(&scene, 10.0, 10, 1);
        /* budget = (EMG_RUN_MAX_WORK - engine_steps G) / EMG_REF_DOP853_STEP_COST / G = 20 000 */
        const double G = scene.gyro_count;
        const double engine_steps = (EMG_RUN_MAX_WORK - 20000.0 * EMG_REF_DOP853_STEP_COST * G) / G;
        emg_reference ref;
        emg_error err;
        emg_status st = emg_reference_build(&scene, &o, engine_steps, &ref, &err);
        if (st != EMG_OK) fail_msg("%s: %s", recorded[k].scene, err.message);
        print_message("%s: DOP853 reference %ld steps (+%ld rejected), %ld in all with the check run (recorded %ld, "
                      "%ld, %ld)\n",
                      recorded[k].scene, ref.steps, ref.rejected, ref.total_steps, recorded[k].steps,
                      recorded[k].rejected, recorded[k].total_steps);
        assert_true(ref.converged);
        EMG_ASSERT_IN((double)ref.steps, 0.98 * (double)recorded[k].steps, 1.02 * (double)recorded[k].steps);
        assert_int_equal(ref.rejected, recorded[k].rejected);
        EMG_ASSERT_IN((double)ref.total_steps, 0.98 * (double)recorded[k].total_steps,
                      1.02 * (double)recorded[k].total_steps);
        emg_reference_free(&ref);
        emg_scene_free(&scene);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_axis_error_is_the_angle),
        cmocka_unit_test(test_errors_against_hand_values),
        cmocka_unit_test(test_metric_table_reads_each_field),
        cmocka_unit_test(test_drift_is_the_largest_from_the_first),
        cmocka_unit_test(test_profile_counts_from_the_given_start),
        cmocka_unit_test(test_compare_jobs_bit_identical),
        cmocka_unit_test(test_converge_jobs_bit_identical),
        cmocka_unit_test(test_converge_flags_pre_asymptotic),
        cmocka_unit_test(test_checks_before_work),
        cmocka_unit_test(test_dop853_reference_matches_rk4_refinement),
        cmocka_unit_test(test_errors_are_the_largest_not_the_last),
        cmocka_unit_test(test_dop853_reference_cost_pinned),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
