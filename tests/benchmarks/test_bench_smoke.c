/* Smoke test of emgyro_bench (benchmarks/): one run with --smoke (tiny
 * sizes), then checks on what it wrote. No timing asserts: only that every
 * figure exists and is a finite number with min <= median <= max, that the
 * apply paths allocate nothing per step (counted by the benchmark's malloc
 * hook), that destroying a set gives back every byte its attaches took, that
 * RK4 (fourth order) beats the first-order engines at the same step, that
 * the benchmark's reference apply adds the same ODE forces as the adapter, and
 * that bad command lines are refused with exit status 2 and no files. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cjson/cJSON.h>
#include "emg_test.h"

#ifndef EMGYRO_BENCH_HAVE_ODE_EXPECTED
#define EMGYRO_BENCH_HAVE_ODE_EXPECTED 0
#endif
#ifndef EMGYRO_BENCH_HAVE_BULLET_EXPECTED
#define EMGYRO_BENCH_HAVE_BULLET_EXPECTED 0
#endif
#ifndef EMGYRO_BENCH_HAVE_MUJOCO_EXPECTED
#define EMGYRO_BENCH_HAVE_MUJOCO_EXPECTED 0
#endif

/* Run the benchmark with argv (NULL-terminated, argv[0] ignored); returns its exit status or -1. */
static int run_bench(char *const argv[])
{
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        execv(EMGYRO_BENCH_EXE, argv);
        _exit(127);
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

static char *read_text(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *text = malloc((size_t)n + 1);
    if (text && fread(text, 1, (size_t)n, f) != (size_t)n) {
        free(text);
        text = NULL;
    }
    if (text) text[n] = 0;
    fclose(f);
    return text;
}

static void path_in(char *out, size_t size, const char *dir, const char *name)
{
    int n = snprintf(out, size, "%s/%s", dir, name);
    if (n < 0 || (size_t)n >= size) abort(); /* test paths are short */
}

static const char *const k_files[] = {"summary.json",      "summary.md", "core.csv",       "averaged.csv",
                                      "precision.csv",     "ode.csv",    "memory_ode.csv", "bullet.csv",
                                      "memory_bullet.csv", "mujoco.csv"};

static void remove_results(const char *dir)
{
    char p[4096];
    for (size_t i = 0; i < sizeof k_files / sizeof k_files[0]; ++i) {
        path_in(p, sizeof p, dir, k_files[i]);
        remove(p);
    }
}

/* This run's output folder, <EMGYRO_BENCH_SMOKE_DIR>-XXXXXX (mkdtemp): two
 * ctest runs of one build at once never write or clear each other's files.
 * g_bad_out: a folder that is never created (the refused command lines). */
static char g_out[4096];
static char g_bad_out[4200];

/* What the smoke run wrote, read once in the group setup (the group state). */
typedef struct smoke_results {
    cJSON *summary;      /* summary.json, parsed */
    char *precision_csv; /* precision.csv, text */
} smoke_results;

static int setup(void **state)
{
    smoke_results *results = calloc(1, sizeof *results);
    if (!results) return -1;
    *state = results;
    snprintf(g_out, sizeof g_out, "%s-XXXXXX", EMGYRO_BENCH_SMOKE_DIR);
    if (!mkdtemp(g_out)) {
        fprintf(stderr, "cannot create %s: %s\n", g_out, strerror(errno));
        return -1;
    }
    snprintf(g_bad_out, sizeof g_bad_out, "%s/refused", g_out);
    char *argv[] = {"emgyro_bench", "--smoke", "--out", g_out, NULL};
    int rc = run_bench(argv);
    if (rc != 0) {
        fprintf(stderr, "emgyro_bench --smoke exited with %d\n", rc);
        return -1;
    }
    char p[4096];
    path_in(p, sizeof p, g_out, "summary.json");
    char *text = read_text(p);
    if (!text) return -1;
    results->summary = cJSON_Parse(text);
    free(text);
    path_in(p, sizeof p, g_out, "precision.csv");
    results->precision_csv = read_text(p);
    return results->summary && results->precision_csv ? 0 : -1;
}

static int teardown(void **state)
{
    smoke_results *r = *state;
    cJSON_Delete(r->summary);
    free(r->precision_csv);
    free(r);
    if (g_out[0]) {
        remove_results(g_bad_out);
        rmdir(g_bad_out); /* a refused command line may have created it, empty */
        remove_results(g_out);
        rmdir(g_out);
    }
    return 0;
}

static double num(const smoke_results *r, const char *path)
{
    const cJSON *item = cJSON_GetObjectItemCaseSensitive(r->summary, path);
    if (!cJSON_IsNumber(item)) fail_msg("summary.json has no number under '%s'", path);
    return item->valuedouble;
}

/* path exists with a finite median and path_min <= path <= path_max. */
static void check_stats(const smoke_results *r, const char *path)
{
    char k[256];
    double med = num(r, path);
    snprintf(k, sizeof k, "%s_min", path);
    double mn = num(r, k);
    snprintf(k, sizeof k, "%s_max", path);
    double mx = num(r, k);
    if (!(isfinite(med) && mn <= med && med <= mx))
        fail_msg("%s: median %.17g, min %.17g, max %.17g (need finite, min <= median <= max)", path, med, mn, mx);
}

static void test_every_value_is_finite_or_text(void **state)
{
    const smoke_results *r = *state;
    int count = 0;
    for (const cJSON *item = r->summary->child; item; item = item->next, ++count) {
        if (cJSON_IsString(item)) continue;
        /* cJSON writes NaN and infinities as null: a null here is a NaN figure */
        if (!cJSON_IsNumber(item) || !isfinite(item->valuedouble))
            fail_msg("summary.json: '%s' is not a finite number or a string", item->string);
    }
    assert_true(count > 20);
    const cJSON *cpu = cJSON_GetObjectItemCaseSensitive(r->summary, "machine.cpu");
    assert_true(cJSON_IsString(cpu) && strlen(cpu->valuestring) > 0);
    assert_true(cJSON_IsString(cJSON_GetObjectItemCaseSensitive(r->summary, "machine.compiler")));
    assert_true(cJSON_IsString(cJSON_GetObjectItemCaseSensitive(r->summary, "machine.flags")));
    assert_int_equal((int)num(r, "run.failed"), 0);
}

static void test_core_figures(void **state)
{
    const smoke_results *r = *state;
    static const char *const terms[] = {"gravity", "newtonian", "lorentz", "dissipative", "total", "call_overhead"};
    char k[128];
    for (size_t i = 0; i < sizeof terms / sizeof terms[0]; ++i) {
        snprintf(k, sizeof k, "core.torque.%s.ns", terms[i]);
        check_stats(r, k);
        assert_true(num(r, k) > 0.0);
    }
    /* the benchmark's closed-form reference torque equals emg_torque_total
     * (two independent derivations of docs/physics.md section 2) */
    EMG_ASSERT_IN(num(r, "core.torque.lean_reference_max_rel_diff"), 0.0, 1e-12);
    check_stats(r, "core.torque.lean_reference.ns");
    check_stats(r, "core.rk4_step.ns");
    assert_true(num(r, "core.rk4_step.ns") > 0.0);
    /* the averaged predictor, unless it refused the scene (then it says so) */
    const cJSON *skipped = cJSON_GetObjectItemCaseSensitive(r->summary, "core.averaged.lagrange-top.skipped");
    if (!skipped) {
        check_stats(r, "core.averaged.lagrange-top.eval_ns");
        assert_true(num(r, "core.averaged.lagrange-top.speedup_eval_over_rk4") > 0.0);
    }
}

/* The sweep cells of one engine at N = 1 and 10, the allocation and memory checks. */
static void check_engine(const smoke_results *r, const char *engine, const char *stepper, const char *memory_engine)
{
    int hook = num(r, "machine.alloc_hook") == 1.0;
    char p[160], k[224];
    for (int n = 1; n <= 10; n *= 10) {
        snprintf(p, sizeof p, "%s.%s.N%d", engine, stepper, n);
        snprintf(k, sizeof k, "%s.step_off_ns", p);
        check_stats(r, k);
        assert_true(num(r, k) > 0.0);
        snprintf(k, sizeof k, "%s.apply_ns", p);
        check_stats(r, k);
        snprintf(k, sizeof k, "%s.overhead_pct", p);
        assert_true(isfinite(num(r, k)));
        snprintf(k, sizeof k, "%s.overhead_ns_per_gyro", p);
        assert_true(isfinite(num(r, k)));
        if (hook) {
            snprintf(k, sizeof k, "%s.apply_allocs_per_step", p);
            if (num(r, k) != 0.0) fail_msg("%s = %.17g: the apply path allocates", k, num(r, k));
        }
        if (hook && memory_engine) {
            snprintf(k, sizeof k, "memory.%s.N%d.attach_bytes_per_gyro", memory_engine, n);
            assert_true(num(r, k) > 0.0);
            snprintf(k, sizeof k, "memory.%s.N%d.bytes_kept_after_destroy", memory_engine, n);
            if (num(r, k) != 0.0)
                fail_msg("%s = %.17g: destroying the set does not free what attach took", k, num(r, k));
        }
    }
}

static void test_ode_figures(void **state)
{
    const smoke_results *r = *state;
    if (!EMGYRO_BENCH_HAVE_ODE_EXPECTED) skip();
    check_engine(r, "ode", "dWorldStep", "ode");
    check_engine(r, "ode", "dWorldQuickStep", NULL);
    /* the benchmark's hand-written reference apply (world frame, ODE's own
     * rotation matrix) adds the same forces and torques as emg_ode_apply:
     * two independent derivations of docs/physics.md sections 2 and 7 */
    static const char *const cells[] = {"ode.dWorldStep.N1", "ode.dWorldStep.N10", "ode.dWorldQuickStep.N10"};
    for (size_t i = 0; i < sizeof cells / sizeof cells[0]; ++i) {
        char k[160];
        snprintf(k, sizeof k, "%s.lean_reference_max_rel_diff", cells[i]);
        EMG_ASSERT_IN(num(r, k), 0.0, 1e-12);
        snprintf(k, sizeof k, "%s.lean_reference_ns_per_gyro", cells[i]);
        assert_true(isfinite(num(r, k)));
    }
    assert_true(num(r, "ratio.ode_step_over_rk4_step.dWorldStep.N1") > 0.0);
}

static void test_bullet_figures(void **state)
{
    const smoke_results *r = *state;
    if (!EMGYRO_BENCH_HAVE_BULLET_EXPECTED) skip();
    check_engine(r, "bullet", "stepSimulation", "bullet");
}

/* MuJoCo's three integrators: every figure, and no allocation in a whole
 * mj_step with the emgyro dispatcher on. */
static void test_mujoco_figures(void **state)
{
    const smoke_results *r = *state;
    if (!EMGYRO_BENCH_HAVE_MUJOCO_EXPECTED) skip();
    check_engine(r, "mujoco", "euler", NULL);
    check_engine(r, "mujoco", "implicit", NULL);
    check_engine(r, "mujoco", "rk4", NULL);
}

/* The max axis error of `engine` in precision.csv on `scene` (first row), or -1 if absent. */
static double precision_axis_error(const smoke_results *r, const char *scene, const char *engine, double *h_out)
{
    char prefix[128];
    snprintf(prefix, sizeof prefix, "%s,%s,", scene, engine);
    for (const char *line = r->precision_csv; line && *line;
         line = strchr(line, '\n') ? strchr(line, '\n') + 1 : NULL) {
        if (strncmp(line, prefix, strlen(prefix)) != 0) continue;
        /* h_s,steps,t_end_s,wall_s_median,wall_s_min,wall_s_max,reps,max_axis_error_rad */
        const char *c = line + strlen(prefix);
        double v[8];
        for (int i = 0; i < 8; ++i) {
            char *end;
            v[i] = strtod(c, &end);
            if (end == c) return -1.0;
            c = end + 1;
        }
        *h_out = v[0];
        return v[7];
    }
    return -1.0;
}

static void test_precision_rows(void **state)
{
    const smoke_results *r = *state;
    assert_non_null(strstr(r->precision_csv, "scene,engine,h_s,steps,"));
    static const char *const scenes[] = {"lagrange-top", "lorentz-strong"};
    for (int s = 0; s < 2; ++s) {
        double h_rk4 = 0.0, h_ode = 0.0;
        double e_rk4 = precision_axis_error(r, scenes[s], "rk4", &h_rk4);
        assert_true(e_rk4 >= 0.0 && isfinite(e_rk4));
        if (!EMGYRO_BENCH_HAVE_ODE_EXPECTED) continue;
        double e_ode = precision_axis_error(r, scenes[s], "ode", &h_ode);
        assert_true(e_ode >= 0.0 && isfinite(e_ode));
        /* RK4 is fourth order, ODE first order: at RK4's coarsest step (no finer
         * than ODE's) RK4 must still be the more accurate by far. */
        assert_true(h_rk4 >= h_ode);
        if (!(e_rk4 < 1e-2 * e_ode))
            fail_msg("%s: RK4 (h = %g) axis error %.3g is not 100x below ODE's (h = %g) %.3g", scenes[s], h_rk4, e_rk4,
                     h_ode, e_ode);
    }
}

static void expect_refused(char *const argv[])
{
    remove_results(g_bad_out);
    int rc = run_bench(argv);
    if (rc != 2) fail_msg("emgyro_bench %s %s: exit status %d, expected 2", argv[1], argv[2] ? argv[2] : "", rc);
    char p[4096];
    path_in(p, sizeof p, g_bad_out, "summary.json");
    struct stat sb;
    assert_true(stat(p, &sb) != 0); /* nothing written */
}

static void test_bad_command_lines(void **state)
{
    (void)state;
    char *const no_out[] = {"emgyro_bench", "--smoke", NULL};
    char *const reps0[] = {"emgyro_bench", "--reps", "0", "--out", g_bad_out, NULL};
    char *const reps_text[] = {"emgyro_bench", "--reps", "3x", "--out", g_bad_out, NULL};
    char *const part[] = {"emgyro_bench", "--parts", "core,warp", "--out", g_bad_out, NULL};
    char *const gyros[] = {"emgyro_bench", "--max-gyros", "1000000", "--out", g_bad_out, NULL};
    char *const gyros_order[] = {"emgyro_bench", "--gyros", "100", "--max-gyros", "10", "--out", g_bad_out, NULL};
    char *const unknown[] = {"emgyro_bench", "--fast", "--out", g_bad_out, NULL};
    char *const missing[] = {"emgyro_bench", "--out", NULL};
    char bad_dir_path[4300];
    snprintf(bad_dir_path, sizeof bad_dir_path, "%s/no/such/folder", g_out);
    char *const bad_dir[] = {"emgyro_bench", "--out", bad_dir_path, NULL};
    expect_refused(no_out);
    expect_refused(reps0);
    expect_refused(reps_text);
    expect_refused(part);
    expect_refused(gyros);
    expect_refused(gyros_order);
    expect_refused(unknown);
    expect_refused(missing);
    expect_refused(bad_dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_value_is_finite_or_text),
        cmocka_unit_test(test_core_figures),
        cmocka_unit_test(test_ode_figures),
        cmocka_unit_test(test_bullet_figures),
        cmocka_unit_test(test_mujoco_figures),
        cmocka_unit_test(test_precision_rows),
        cmocka_unit_test(test_bad_command_lines),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
