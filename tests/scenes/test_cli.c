/* The `emgyro` command end to end: run as a subprocess, its CSV and JSON
 * outputs checked against the core (initial state, emg_invariants_eval,
 * emg_nutation_eval, the closed-form axial spin, RK4's order 4), and every
 * error path checked for its exit status and message. */
#include "cli_proc.h"

#include <math.h>
#include <signal.h>
#include <time.h>

#include <cjson/cJSON.h>

#include "emg_test.h"
#include "emgyro/emgyro.h"
#include "emgyro/engine.h"
#include "emgyro/scene.h"

static char g_scratch[256]; /* per-program scratch folder (test fixture state) */

static const char *const k_scenes[] = {"paper-fig3", "paper-fig4",     "lagrange-top",  "damped",
                                       "newtonian",  "lorentz-strong", "resonance-3-2", "many-gyros"};
#define SCENE_COUNT ((int)(sizeof k_scenes / sizeof k_scenes[0]))

static void scene_path(char *out, size_t size, const char *name)
{
    snprintf(out, size, "%s/%s.json", EMGYRO_SCENES_DIR, name);
}

static void scratch_file(char *out, size_t size, const char *name) { snprintf(out, size, "%s/%s", g_scratch, name); }

static int setup(void **state)
{
    (void)state;
    snprintf(g_scratch, sizeof g_scratch, "/tmp/emgyro-cli-test-XXXXXX");
    return mkdtemp(g_scratch) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    scratch_remove(g_scratch);
    return 0;
}

static void run_ok(proc_result *r, const char *const *args)
{
    assert_int_equal(proc_run(r, g_scratch, NULL, NULL, args), 0);
    if (r->exit_status != 0) fail_msg("emgyro %s ... exited %d: %s", args[0], r->exit_status, r->err);
}

/* ---- CSV parsing ---- */

#define CSV_COLS 11
typedef struct csv {
    int rows;
    double (*v)[CSV_COLS];
} csv;

/* Parse the run CSV: check the header, then CSV_COLS numbers a row, every
 * one finite. */
static void csv_parse(const char *text, csv *out)
{
    const char *header = "t,gyro,wx,wy,wz,psi,theta,phi,energy,axial_momentum,p_psi\n";
    assert_true(strncmp(text, header, strlen(header)) == 0);
    const char *p = text + strlen(header);
    int cap = 1024;
    out->rows = 0;
    out->v = malloc((size_t)cap * sizeof *out->v);
    while (*p) {
        if (out->rows == cap) {
            cap *= 2;
            out->v = realloc(out->v, (size_t)cap * sizeof *out->v);
        }
        for (int c = 0; c < CSV_COLS; ++c) {
            char *end;
            double x = strtod(p, &end);
            if (end == p) fail_msg("row %d column %d: not a number: %.40s", out->rows, c, p);
            if (!isfinite(x)) fail_msg("row %d column %d is not finite", out->rows, c);
            out->v[out->rows][c] = x;
            p = end;
            if (c < CSV_COLS - 1) {
                assert_int_equal(*p, ',');
                ++p;
            }
        }
        assert_int_equal(*p, '\n');
        ++p;
        out->rows += 1;
    }
}

static void load_scene(const char *name, emg_scene *scene)
{
    char path[1024];
    scene_path(path, sizeof path, name);
    emg_error err;
    if (emg_scene_load_file(path, scene, &err) != EMG_OK) fail_msg("%s", err.message);
}

/* ---- version and help ---- */

static void test_version_and_help(void **state)
{
    (void)state;
    proc_result r;
    run_ok(&r, (const char *[]){"--version", NULL});
    char expected[64];
    snprintf(expected, sizeof expected, "emgyro %s\n", emg_version());
    assert_string_equal(r.out, expected);
    proc_free(&r);
    static const char *const cmds[] = {"run", "compare", "converge", "oracle"};
    for (int i = 0; i < 4; ++i) {
        run_ok(&r, (const char *[]){cmds[i], "--help", NULL});
        char usage[64];
        snprintf(usage, sizeof usage, "usage: emgyro %s SCENE", cmds[i]);
        assert_non_null(strstr(r.out, usage));
        proc_free(&r);
    }
    run_ok(&r, (const char *[]){"--help", NULL});
    assert_non_null(strstr(r.out, "usage: emgyro [COMMAND]"));
    /* every built-in engine is listed */
    for (int i = 0; i < emg_engine_count(); ++i) assert_non_null(strstr(r.out, emg_engine_at(i)->name));
    proc_free(&r);
}

/* ---- run ---- */

/* lagrange-top through rk4: header, row count, row 0 = the scene's initial
 * state, invariants = emg_invariants_eval of each row's state, psi and phi
 * continuous; stdout and --csv give the same bytes. */
static void test_run_csv(void **state)
{
    (void)state;
    char path[1024], out_csv[4096];
    scene_path(path, sizeof path, "lagrange-top");
    scratch_file(out_csv, sizeof out_csv, "lagrange.csv");
    proc_result r;
    run_ok(&r, (const char *[]){"run", path, "--engine", "rk4", "--csv", out_csv, NULL});
    assert_string_equal(r.out, "");
    proc_free(&r);
    char *text = proc_slurp(out_csv);
    csv c;
    csv_parse(text, &c);
    emg_scene scene;
    load_scene("lagrange-top", &scene);
    long steps = (long)floor(scene.t_end / scene.dt + 0.5);
    assert_int_equal(c.rows, steps / scene.output_every + 1);
    /* row 0: exactly the initial state and its invariants */
    const emg_state *s0 = &scene.gyros[0].state0;
    emg_invariants inv0;
    emg_invariants_eval(&scene.gyros[0].model, s0, &inv0);
    assert_true(c.v[0][0] == 0.0 && c.v[0][1] == 0.0);
    for (int k = 0; k < 3; ++k) assert_true(c.v[0][2 + k] == s0->w_body[k]);
    for (int k = 0; k < 3; ++k) EMG_ASSERT_NEAR(c.v[0][5 + k], scene.gyros[0].euler0[k], 1e-15);
    assert_true(c.v[0][8] == inv0.energy);
    assert_true(c.v[0][9] == inv0.axial_momentum);
    assert_true(c.v[0][10] == inv0.p_psi);
    for (int i = 1; i < c.rows; ++i) {
        EMG_ASSERT_NEAR(c.v[i][0], (double)i * scene.output_every * scene.dt, 1e-12);
        /* the row's invariants are emg_invariants_eval of the row's state */
        emg_state s;
        assert_int_equal(emg_state_from_euler(&s, c.v[i][0], &c.v[i][5], &c.v[i][2], NULL), EMG_OK);
        emg_invariants inv;
        emg_invariants_eval(&scene.gyros[0].model, &s, &inv);
        EMG_ASSERT_NEAR(c.v[i][8], inv.energy, 1e-12 * fabs(inv.energy));
        EMG_ASSERT_NEAR(c.v[i][9], inv.axial_momentum, 1e-12 * fabs(inv.axial_momentum));
        EMG_ASSERT_NEAR(c.v[i][10], inv.p_psi, 1e-12 * fabs(inv.p_psi));
        /* continuous angles: steps far below pi per 0.01 s */
        assert_true(fabs(c.v[i][5] - c.v[i - 1][5]) < 0.5);
        assert_true(fabs(c.v[i][7] - c.v[i - 1][7]) < 0.5);
    }
    /* unwrapped: phi turns at about wz = 20 rad/s for 10 s, far past pi */
    EMG_ASSERT_NEAR(c.v[c.rows - 1][7], 20.0 * scene.t_end, 0.1 * 20.0 * scene.t_end);
    /* without damping the invariants stay at row 0's (RK4 at h = 1e-3) */
    for (int i = 0; i < c.rows; ++i) EMG_ASSERT_NEAR(c.v[i][8], inv0.energy, 1e-6 * fabs(inv0.energy));

    run_ok(&r, (const char *[]){"run", path, NULL});
    assert_string_equal(r.out, text);
    proc_free(&r);
    free(text);
    free(c.v);
    emg_scene_free(&scene);
}

/* many-gyros with --dt, --t-end, --every: one row per gyro per sample, gyro
 * column in order, row 0 of each gyro its own initial state. */
static void test_run_many_gyros(void **state)
{
    (void)state;
    char path[1024];
    scene_path(path, sizeof path, "many-gyros");
    proc_result r;
    run_ok(&r, (const char *[]){"run", path, "--dt", "2e-3", "--t-end", "0.5", "--every", "25", NULL});
    csv c;
    csv_parse(r.out, &c);
    emg_scene scene;
    load_scene("many-gyros", &scene);
    int G = scene.gyro_count;
    assert_int_equal(G, 4);
    assert_int_equal(c.rows, G * (250 / 25 + 1));
    for (int i = 0; i < c.rows; ++i) {
        assert_true(c.v[i][1] == (double)(i % G));
        EMG_ASSERT_NEAR(c.v[i][0], (double)(i / G) * 25 * 2e-3, 1e-15);
    }
    for (int g = 0; g < G; ++g)
        for (int k = 0; k < 3; ++k) assert_true(c.v[g][2 + k] == scene.gyros[g].state0.w_body[k]);
    free(c.v);
    proc_free(&r);
    emg_scene_free(&scene);
}

/* paper-fig3/4 through rk4: wz(300) is the closed form of the axial
 * equation C wz' = -I3 wz + tau3 (paper 3.4), and |w| reaches about 112
 * and 140 as in the paper's figures. */
static void test_run_paper_spin(void **state)
{
    (void)state;
    static const char *const names[2] = {"paper-fig3", "paper-fig4"};
    static const double w_end[2] = {112.0, 140.0};
    for (int i = 0; i < 2; ++i) {
        char path[1024];
        scene_path(path, sizeof path, names[i]);
        proc_result r;
        run_ok(&r, (const char *[]){"run", path, "--every", "100000", NULL});
        csv c;
        csv_parse(r.out, &c);
        emg_scene scene;
        load_scene(names[i], &scene);
        const emg_model_def *d = &scene.gyros[0].model.def;
        assert_int_equal(c.rows, 4);
        double t = c.v[3][0];
        EMG_ASSERT_NEAR(t, 300.0, 1e-9);
        double ws = d->tau3 / d->I3;
        double wz = ws + (scene.gyros[0].state0.w_body[2] - ws) * exp(-d->I3 * t / d->C);
        EMG_ASSERT_NEAR(c.v[3][4], wz, 1e-9 * wz);
        double wn = sqrt(c.v[3][2] * c.v[3][2] + c.v[3][3] * c.v[3][3] + c.v[3][4] * c.v[3][4]);
        EMG_ASSERT_NEAR(wn, w_end[i], 0.05);
        /* phi is unwrapped step by step even with rows 100 s apart: it is
         * the slow phase int wz dt - cos(theta0) (psi - psi0) (docs/physics.md
         * section 6, O(eps) accurate) to well within pi, i.e. no lost turn */
        double C = d->C, I3 = d->I3, wz0 = scene.gyros[0].state0.w_body[2];
        double int_wz = ws * t + (wz0 - ws) * C / I3 * (1.0 - exp(-I3 * t / C));
        double phi_slow = scene.gyros[0].euler0[2] + int_wz -
            cos(scene.gyros[0].euler0[1]) * (c.v[3][5] - scene.gyros[0].euler0[0]);
        EMG_ASSERT_NEAR(c.v[3][7], phi_slow, 1.0);
        /* and it equals the dense run's last row */
        proc_result dense;
        run_ok(&dense, (const char *[]){"run", path, "--every", "10", NULL});
        const char *last = dense.out + strlen(dense.out) - 1;
        while (last > dense.out && last[-1] != '\n') --last;
        const char *sparse_last = r.out + strlen(r.out) - 1;
        while (sparse_last > r.out && sparse_last[-1] != '\n') --sparse_last;
        assert_string_equal(last, sparse_last);
        proc_free(&dense);
        free(c.v);
        proc_free(&r);
        emg_scene_free(&scene);
    }
}

/* ---- oracle ---- */

static cJSON *parse_json(const char *text)
{
    cJSON *root = cJSON_Parse(text);
    if (!root) fail_msg("not JSON: %.200s", text);
    return root;
}

static double num(const cJSON *obj, const char *key)
{
    const cJSON *it = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!cJSON_IsNumber(it)) fail_msg("key %s is not a number", key);
    return it->valuedouble;
}

/* oracle --json: the same numbers as the core, to the last bit; damped
 * gyros get "nutation": null and the reason. */
static void test_oracle_json(void **state)
{
    (void)state;
    for (int i = 0; i < SCENE_COUNT; ++i) {
        char path[1024];
        scene_path(path, sizeof path, k_scenes[i]);
        proc_result r;
        run_ok(&r, (const char *[]){"oracle", path, "--json", NULL});
        cJSON *root = parse_json(r.out);
        emg_scene scene;
        load_scene(k_scenes[i], &scene);
        assert_string_equal(cJSON_GetObjectItemCaseSensitive(root, "scene")->valuestring, scene.name);
        const cJSON *gyros = cJSON_GetObjectItemCaseSensitive(root, "gyros");
        assert_int_equal(cJSON_GetArraySize(gyros), scene.gyro_count);
        for (int g = 0; g < scene.gyro_count; ++g) {
            const cJSON *o = cJSON_GetArrayItem(gyros, g);
            const emg_scene_gyro *gy = &scene.gyros[g];
            emg_invariants inv;
            emg_invariants_eval(&gy->model, &gy->state0, &inv);
            assert_true(num(o, "energy") == inv.energy);
            assert_true(num(o, "axial_momentum") == inv.axial_momentum);
            assert_true(num(o, "p_psi") == inv.p_psi);
            emg_nutation nut;
            emg_status st = emg_nutation_eval(&gy->model, &gy->state0, &nut, NULL);
            const cJSON *n = cJSON_GetObjectItemCaseSensitive(o, "nutation");
            int damped = gy->model.def.I1 != 0.0 || gy->model.def.I3 != 0.0 || gy->model.def.tau3 != 0.0;
            if (damped) {
                assert_int_not_equal(st, EMG_OK);
                assert_true(cJSON_IsNull(n));
                assert_non_null(
                    strstr(cJSON_GetObjectItemCaseSensitive(o, "nutation_unavailable")->valuestring, "undamped"));
            } else {
                assert_int_equal(st, EMG_OK);
                assert_true(num(n, "theta_min") == nut.theta_min);
                assert_true(num(n, "theta_max") == nut.theta_max);
                assert_true(num(n, "period") == nut.period);
                assert_true(num(n, "small_nutation_period") == nut.small_nutation_period);
                assert_true(cJSON_IsBool(cJSON_GetObjectItemCaseSensitive(n, "theta_constant")));
            }
        }
        cJSON_Delete(root);
        proc_free(&r);
        emg_scene_free(&scene);
    }
}

/* `emgyro oracle` and `emgyro run --engine rk4` agree on the nutation
 * bounds of every undamped gyro of every shipped scene: the extremes of
 * theta sampled every step over at least three periods lie within the
 * sampling bound (theta_max - theta_min) (pi h / T)^2 (+ 1e-7 for RK4) of
 * the exact bounds. */
static void test_oracle_agrees_with_run(void **state)
{
    (void)state;
    int checked = 0;
    for (int i = 0; i < SCENE_COUNT; ++i) {
        char path[1024];
        scene_path(path, sizeof path, k_scenes[i]);
        proc_result r;
        run_ok(&r, (const char *[]){"oracle", path, "--json", NULL});
        cJSON *root = parse_json(r.out);
        proc_free(&r);
        emg_scene scene;
        load_scene(k_scenes[i], &scene);
        const cJSON *gyros = cJSON_GetObjectItemCaseSensitive(root, "gyros");
        double t_run = 0.0;
        for (int g = 0; g < scene.gyro_count; ++g) {
            const cJSON *n = cJSON_GetObjectItemCaseSensitive(cJSON_GetArrayItem(gyros, g), "nutation");
            if (cJSON_IsObject(n)) t_run = fmax(t_run, 3.2 * num(n, "period"));
        }
        if (t_run == 0.0) {
            cJSON_Delete(root);
            emg_scene_free(&scene);
            continue;
        }
        char t_text[64];
        snprintf(t_text, sizeof t_text, "%.17g", t_run);
        run_ok(&r, (const char *[]){"run", path, "--engine", "rk4", "--every", "1", "--t-end", t_text, NULL});
        csv c;
        csv_parse(r.out, &c);
        proc_free(&r);
        int G = scene.gyro_count;
        for (int g = 0; g < G; ++g) {
            const cJSON *n = cJSON_GetObjectItemCaseSensitive(cJSON_GetArrayItem(gyros, g), "nutation");
            if (!cJSON_IsObject(n)) continue;
            double lo = INFINITY, hi = -INFINITY;
            for (int row = g; row < c.rows; row += G) {
                lo = fmin(lo, c.v[row][6]);
                hi = fmax(hi, c.v[row][6]);
            }
            double tmin = num(n, "theta_min"), tmax = num(n, "theta_max"), T = num(n, "period");
            double x = 3.14159265358979323846 * scene.dt / T;
            double tol = (tmax - tmin) * x * x + 1e-7;
            if (!(fabs(lo - tmin) <= tol && fabs(hi - tmax) <= tol))
                fail_msg("%s gyro %d: run theta in [%.17g, %.17g], oracle [%.17g, %.17g], tolerance %.3g", k_scenes[i],
                         g, lo, hi, tmin, tmax, tol);
            ++checked;
        }
        free(c.v);
        cJSON_Delete(root);
        emg_scene_free(&scene);
    }
    /* lagrange-top, newtonian, lorentz-strong, resonance-3-2, 4 of many-gyros */
    assert_int_equal(checked, 8);
}

/* ---- compare and converge ---- */

static const cJSON *engine_entry(const cJSON *root, const char *name)
{
    const cJSON *arr = cJSON_GetObjectItemCaseSensitive(root, "engines");
    for (const cJSON *e = arr ? arr->child : NULL; e; e = e->next)
        if (strcmp(cJSON_GetObjectItemCaseSensitive(e, "engine")->valuestring, name) == 0) return e;
    fail_msg("engine %s missing from the JSON", name);
    return NULL;
}

/* compare --ref rk4 --json: the reference converged at h = dt/2^k with a
 * change below 1e-10, and rk4's errors at dt and dt/2 fall by 2^4 (order 4). */
static void test_compare_json(void **state)
{
    (void)state;
    char path[1024];
    scene_path(path, sizeof path, "lagrange-top");
    double err_axis[2], err_w[2];
    static const char *const dts[2] = {"4e-3", "2e-3"};
    for (int i = 0; i < 2; ++i) {
        proc_result r;
        run_ok(&r,
               (const char *[]){"compare", path, "--engines", "rk4", "--dt", dts[i], "--t-end", "2", "--every", "5",
                                "--ref", "rk4", "--json", NULL});
        cJSON *root = parse_json(r.out);
        const cJSON *ref = cJSON_GetObjectItemCaseSensitive(root, "reference");
        assert_true(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(ref, "converged")));
        assert_true(num(ref, "change_on_halving") < 1e-10);
        assert_true(num(ref, "h") == strtod(dts[i], NULL) / ldexp(1.0, (int)num(ref, "halvings")));
        const cJSON *e = engine_entry(root, "rk4");
        assert_string_equal(cJSON_GetObjectItemCaseSensitive(e, "status")->valuestring, "ok");
        assert_true(num(e, "steps") == floor(2.0 / strtod(dts[i], NULL) + 0.5));
        const cJSON *me = cJSON_GetObjectItemCaseSensitive(e, "max_error");
        err_axis[i] = num(me, "axis_world");
        err_w[i] = num(me, "w_body");
        assert_true(err_axis[i] > 0.0);
        assert_true(num(me, "theta") <= err_axis[i] * 1.0000001);
        /* undamped: drift against the reference is tiny */
        const cJSON *d = cJSON_GetObjectItemCaseSensitive(e, "max_invariant_drift");
        assert_true(num(d, "energy") >= 0.0);
        assert_true(num(d, "axial_momentum") < 1e-9);
        cJSON_Delete(root);
        proc_free(&r);
    }
    EMG_ASSERT_IN(log2(err_axis[0] / err_axis[1]), 3.7, 4.3);
    EMG_ASSERT_IN(log2(err_w[0] / err_w[1]), 3.7, 4.3);
}

/* An engine that refuses the scene gets a row saying why; the others run.
 * The averaged predictor refuses C == A (model.h). */
static void test_compare_engine_refuses(void **state)
{
    (void)state;
    if (!emg_engine_find("averaged")) skip();
    char path[4096];
    scratch_file(path, sizeof path, "sphere.json");
    assert_int_equal(write_text(path,
                                "{\"dt\": 1e-3, \"t_end\": 0.2, \"gyros\": [{\"A\": 1, \"C\": 1, \"mass\": 1, "
                                "\"com_offset\": 0.1, \"euler\": [0, 0.5, 0], \"w_body\": [0, 0, 10]}]}"),
                     0);
    proc_result r;
    run_ok(&r, (const char *[]){"compare", path, "--engines", "averaged,rk4", "--json", NULL});
    cJSON *root = parse_json(r.out);
    const cJSON *a = engine_entry(root, "averaged");
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(a, "status")->valuestring, "unavailable");
    assert_true(strlen(cJSON_GetObjectItemCaseSensitive(a, "reason")->valuestring) > 10);
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(engine_entry(root, "rk4"), "status")->valuestring, "ok");
    cJSON_Delete(root);
    proc_free(&r);
    /* the table says so too */
    run_ok(&r, (const char *[]){"compare", path, "--engines", "averaged,rk4", NULL});
    assert_non_null(strstr(r.out, "averaged   cannot run this scene: "));
    assert_non_null(strstr(r.out, "\nrk4        "));
    proc_free(&r);
}

/* `run` reads the engine at the scene's sampling interval (output_every =
 * 10 steps for paper-fig3), not at every step: mujoco-euler's blow-up on
 * paper-fig3 (near step 14605) is caught at a sample, a multiple of 10. */
static void test_run_samples_at_the_scene_interval(void **state)
{
    (void)state;
    if (!emg_engine_find("mujoco-euler")) skip();
    char path[1024];
    scene_path(path, sizeof path, "paper-fig3");
    proc_result r;
    assert_int_equal(proc_run(&r, g_scratch, NULL, NULL,
                              (const char *[]){"run", path, "--engine", "mujoco-euler", "--t-end", "20", "--csv",
                                               "/dev/null", "--quiet", NULL}),
                     0);
    assert_int_equal(r.exit_status, 1);
    const char *at = strstr(r.err, "failed after ");
    if (!at) fail_msg("no blow-up reported: %s", r.err);
    long steps = strtol(at + strlen("failed after "), NULL, 10);
    EMG_ASSERT_IN((double)steps, 14000.0, 15000.0);
    if (steps % 10 != 0) fail_msg("the blow-up was seen at step %ld, not at a sample (every 10 steps)", steps);
    proc_free(&r);
}

/* Start offsets of the whitespace-separated fields of `line` (up to its
 * newline) into starts[cap]; returns the count. */
static int field_starts(const char *line, int *starts, int cap)
{
    int n = 0;
    for (int i = 0; line[i] && line[i] != '\n'; ++i)
        if (line[i] != ' ' && (i == 0 || line[i - 1] == ' ') && n < cap) starts[n++] = i;
    return n;
}

/* In `table`, every line whose first field is one of the engines and that
 * has as many fields as the header line (which starts with "engine ") has
 * them at the header's offsets; returns the rows checked. */
static int assert_table_aligned(const char *table)
{
    const char *header = strstr(table, "\nengine ");
    assert_non_null(header);
    ++header;
    int hs[32], nh = field_starts(header, hs, 32), checked = 0;
    for (const char *line = table; line; line = strchr(line, '\n') ? strchr(line, '\n') + 1 : NULL) {
        if (!*line) break;
        int rs[32], nr = field_starts(line, rs, 32);
        size_t len = strcspn(line, " \n");
        char name[64];
        snprintf(name, sizeof name, "%.*s", (int)(len < 63 ? len : 63), line);
        if (nr != nh || !emg_engine_find(name)) continue;
        for (int k = 0; k < nh; ++k)
            if (rs[k] != hs[k])
                fail_msg("%s: field %d starts at %d, the header's at %d:\n%s", name, k, rs[k], hs[k], table);
        ++checked;
    }
    return checked;
}

/* The compare and converge tables: the columns after the engine's name line
 * up with the header whatever the engines' names (ode-quick-accurate,
 * mujoco-implicit are longer than 10 characters). */
static void test_tables_aligned(void **state)
{
    (void)state;
    char path[1024];
    scene_path(path, sizeof path, "lagrange-top");
    proc_result r;
    run_ok(&r, (const char *[]){"compare", path, "--t-end", "0.05", NULL});
    int rows = assert_table_aligned(r.out);
    assert_true(rows >= 2 && rows <= emg_engine_count());
    /* the longest built-in name sets the width: its row was checked */
    const char *longest = "rk4";
    for (int i = 0; i < emg_engine_count(); ++i)
        if (strlen(emg_engine_at(i)->name) > strlen(longest)) longest = emg_engine_at(i)->name;
    char row_start[80];
    snprintf(row_start, sizeof row_start, "\n%s ", longest);
    assert_non_null(strstr(r.out, row_start));
    proc_free(&r);
    run_ok(&r,
           (const char *[]){"converge", path, "--engines", "rk4,averaged", "--dt", "1e-2", "--levels", "2", "--t-end",
                            "0.05", NULL});
    assert_true(assert_table_aligned(r.out) >= 2);
    proc_free(&r);
    if (emg_engine_find("ode-quick-accurate")) {
        run_ok(&r,
               (const char *[]){"converge", path, "--engines", "rk4,ode-quick-accurate", "--dt", "1e-2", "--levels",
                                "2", "--t-end", "0.05", NULL});
        assert_true(assert_table_aligned(r.out) >= 4);
        proc_free(&r);
    }
}

/* converge --json: rk4's observed order is 4 at every level; averaged is flagged h-independent. */
static void test_converge_json(void **state)
{
    (void)state;
    char path[1024];
    scene_path(path, sizeof path, "lagrange-top");
    proc_result r;
    run_ok(&r,
           (const char *[]){"converge", path, "--engines", "rk4,averaged", "--dt", "8e-3", "--levels", "3", "--t-end",
                            "2", "--json", NULL});
    cJSON *root = parse_json(r.out);
    /* the averaged predictor's error is the same at every h (a closed form): flagged, not an "order 0" */
    assert_true(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(engine_entry(root, "averaged"), "h_independent")));
    const cJSON *e = engine_entry(root, "rk4");
    assert_true(cJSON_IsFalse(cJSON_GetObjectItemCaseSensitive(e, "h_independent")));
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(e, "status")->valuestring, "ok");
    const cJSON *lv = cJSON_GetObjectItemCaseSensitive(e, "levels");
    assert_int_equal(cJSON_GetArraySize(lv), 3);
    assert_true(cJSON_IsNull(cJSON_GetObjectItemCaseSensitive(cJSON_GetArrayItem(lv, 0), "order_axis_world")));
    for (int j = 0; j < 3; ++j) {
        const cJSON *l = cJSON_GetArrayItem(lv, j);
        assert_true(num(l, "h") == 8e-3 / ldexp(1.0, j));
        if (j > 0) {
            double e0 = num(cJSON_GetArrayItem(lv, j - 1), "err_axis_world"), e1 = num(l, "err_axis_world");
            EMG_ASSERT_NEAR(num(l, "order_axis_world"), log2(e0 / e1), 1e-12);
            EMG_ASSERT_IN(num(l, "order_axis_world"), 3.7, 4.3);
            EMG_ASSERT_IN(num(l, "order_w_body"), 3.7, 4.3);
        }
    }
    cJSON_Delete(root);
    proc_free(&r);
}

/* A comparison that ran is a result, exit 0, with the failed rows marked in
 * every output: mujoco-euler blows up on paper-fig3 at dt = 1e-3 (near
 * t = 14.6 s). The table gives its errors up to the failure and why, the
 * JSON "status": "failed" and the reason, the plot's CSV names its columns
 * mujoco-euler(failed); --strict makes it exit 1. converge runs the halved
 * steps of a level that failed (at 2e-3 and 1e-3 it blows up, at 5e-4 and
 * 2.5e-4 it runs: an order is observed), and exits 1 when no engine gives
 * an order (levels 2e-3 and 1e-3 only). Before, compare and converge
 * exited 0 in every case and converge dropped the levels after a failure. */
/* An engine that fails before its first sample still shows its warning
 * under its row: ODE at h Q B l^2 / A = 9 (charge 180 C at 1 m, B = 1 T,
 * A = 1 kg m^2, h = 0.05 s) blows up within 10 steps, and the warning says
 * why (the step is too large for the Lorentz term) and the step to use,
 * h < A / (Q B l^2) = 0.00556 s. */
static void test_failed_row_keeps_its_warning(void **state)
{
    (void)state;
    char path[1024];
    scratch_file(path, sizeof path, "stiff.json");
    assert_int_equal(write_text(path,
                                "{\"name\": \"stiff\", \"gravity\": 9.81, \"magnetic_field\": [0, 0, 1], "
                                "\"dt\": 0.05, \"t_end\": 1, \"gyros\": [{\"A\": 1, \"C\": 1.3, "
                                "\"mass\": 1, \"com_offset\": 0.4, \"charge\": 180, \"charge_offset\": 1, "
                                "\"euler\": [0, 0.7, 0], \"w_body\": [0, 0.5, 20]}]}\n"),
                     0);
    proc_result r;
    run_ok(&r, (const char *[]){"compare", path, "--engines", "rk4,ode", NULL});
    const char *row = strstr(r.out, "\node ");
    assert_non_null(row);
    assert_non_null(strstr(row, "failed after"));
    const char *warning = strstr(row, "warning: ode: ");
    if (!warning) fail_msg("no warning under the failed ode row:\n%s", r.out);
    assert_non_null(strstr(warning, "too large for a Lorentz term: h |Q B l^2| / A up to 9 > 1"));
    assert_non_null(strstr(warning, "use h < 0.00556 s"));
    proc_free(&r);
}

static void test_failed_rows_and_exit_statuses(void **state)
{
    (void)state;
    if (!emg_engine_find("mujoco-euler")) skip();
    char path[1024], png[4096], data[4096];
    scene_path(path, sizeof path, "paper-fig3");
    scratch_file(png, sizeof png, "failed.png");
    scratch_file(data, sizeof data, "failed.csv");
    proc_result r;
    run_ok(&r, (const char *[]){"compare", path, "--engines", "rk4,mujoco-euler", "--t-end", "20", NULL});
    assert_non_null(strstr(r.out, "(errors up to the failure) failed after 1461"));
    proc_free(&r);
    run_ok(&r, (const char *[]){"compare", path, "--engines", "rk4,mujoco-euler", "--t-end", "20", "--json", NULL});
    cJSON *root = parse_json(r.out);
    const cJSON *e = engine_entry(root, "mujoco-euler");
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(e, "status")->valuestring, "failed");
    assert_non_null(strstr(cJSON_GetObjectItemCaseSensitive(e, "reason")->valuestring, "blew up"));
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(engine_entry(root, "rk4"), "status")->valuestring, "ok");
    cJSON_Delete(root);
    proc_free(&r);
    run_ok(&r,
           (const char *[]){"compare", path, "--engines", "rk4,mujoco-euler", "--t-end", "20", "--plot", png, NULL});
    proc_free(&r);
    char *text = proc_slurp(data);
    assert_non_null(text);
    assert_non_null(strstr(text, ",rk4.g0.w_norm,"));
    assert_non_null(strstr(text, ",mujoco-euler(failed).g0.w_norm,"));
    free(text);
    assert_int_equal(
        proc_run(&r, g_scratch, NULL, NULL,
                 (const char *[]){"compare", path, "--engines", "rk4,mujoco-euler", "--t-end", "20", "--strict", NULL}),
        0);
    assert_int_equal(r.exit_status, 1);
    assert_non_null(strstr(r.err, "emgyro compare: --strict: 1 of 2 engines failed or were unavailable"));
    assert_non_null(strstr(r.out, "(errors up to the failure)")); /* the table is still printed */
    proc_free(&r);

    run_ok(&r,
           (const char *[]){"converge", path, "--engines", "mujoco-euler", "--t-end", "20", "--dt", "2e-3", "--levels",
                            "4", "--json", NULL});
    root = parse_json(r.out);
    e = engine_entry(root, "mujoco-euler");
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(e, "status")->valuestring, "failed");
    assert_true(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(e, "has_order")));
    const cJSON *lv = cJSON_GetObjectItemCaseSensitive(e, "levels");
    assert_int_equal(cJSON_GetArraySize(lv), 4);
    for (int j = 0; j < 4; ++j) {
        const cJSON *l = cJSON_GetArrayItem(lv, j);
        assert_true(num(l, "h") == 2e-3 / ldexp(1.0, j));
        assert_string_equal(cJSON_GetObjectItemCaseSensitive(l, "status")->valuestring, j < 2 ? "failed" : "ok");
    }
    const cJSON *l2 = cJSON_GetArrayItem(lv, 2), *l3 = cJSON_GetArrayItem(lv, 3);
    assert_true(cJSON_IsNull(cJSON_GetObjectItemCaseSensitive(l2, "order_axis_world"))); /* level 1 failed */
    EMG_ASSERT_NEAR(num(l3, "order_axis_world"), log2(num(l2, "err_axis_world") / num(l3, "err_axis_world")), 1e-12);
    cJSON_Delete(root);
    proc_free(&r);
    run_ok(&r,
           (const char *[]){"converge", path, "--engines", "mujoco-euler", "--t-end", "20", "--dt", "2e-3", "--levels",
                            "4", NULL});
    assert_non_null(strstr(r.out, "mujoco-euler 0.002                   FAILED: failed after"));
    proc_free(&r);
    assert_int_equal(proc_run(&r, g_scratch, NULL, NULL,
                              (const char *[]){"converge", path, "--engines", "mujoco-euler", "--t-end", "20", "--dt",
                                               "2e-3", "--levels", "4", "--strict", NULL}),
                     0);
    assert_int_equal(r.exit_status, 1);
    assert_non_null(strstr(r.err, "emgyro converge: --strict: 1 of 1 engines failed"));
    proc_free(&r);
    assert_int_equal(proc_run(&r, g_scratch, NULL, NULL,
                              (const char *[]){"converge", path, "--engines", "mujoco-euler", "--t-end", "20", "--dt",
                                               "2e-3", "--levels", "2", NULL}),
                     0);
    assert_int_equal(r.exit_status, 1);
    assert_non_null(strstr(r.err, "emgyro converge: no engine gave an order"));
    proc_free(&r);
}

/* --plot: a PNG and its data CSV (no temporary files left); without
 * gnuplot on PATH it says so, still writes the CSV and writes no PNG. */
static void test_compare_plot(void **state)
{
    (void)state;
    char path[1024], png[4096], data[4096];
    scene_path(path, sizeof path, "lagrange-top");
    scratch_file(png, sizeof png, "plot.png");
    scratch_file(data, sizeof data, "plot.csv");
    proc_result r;
    run_ok(&r, (const char *[]){"compare", path, "--engines", "rk4", "--t-end", "0.5", "--plot", png, NULL});
    assert_non_null(strstr(r.out, "plot: "));
    proc_free(&r);
    char *bytes = proc_slurp(png);
    assert_memory_equal(bytes, "\x89PNG", 4);
    free(bytes);
    char *text = proc_slurp(data);
    const char *header = "t,reference.g0.w_norm,reference.g0.theta,reference.g0.psi,reference.g0.err_axis,"
                         "rk4.g0.w_norm,rk4.g0.theta,rk4.g0.psi,rk4.g0.err_axis\n";
    assert_true(strncmp(text, header, strlen(header)) == 0);
    int lines = 0;
    for (const char *p = text; *p; ++p) lines += *p == '\n';
    assert_int_equal(lines, 1 + 500 / 10 + 1);
    /* first data row: t = 0, |w| = |w0| = sqrt(0.5^2 + 20^2), reference error 0 */
    double v[9];
    const char *p = text + strlen(header);
    for (int k = 0; k < 9; ++k) {
        char *end;
        v[k] = strtod(p, &end);
        p = end + 1;
    }
    assert_true(v[0] == 0.0);
    EMG_ASSERT_NEAR(v[1], sqrt(0.25 + 400.0), 1e-12);
    assert_true(v[4] == 0.0 && v[8] == 0.0);
    free(text);
    assert_int_equal(dir_count_matching(g_scratch, ".tmp-"), 0);
    remove(png);
    remove(data);

    /* no gnuplot on PATH */
    assert_int_equal(
        proc_run(&r, g_scratch, NULL, "/nonexistent-emgyro-path",
                 (const char *[]){"compare", path, "--engines", "rk4", "--t-end", "0.5", "--plot", png, NULL}),
        0);
    /* a plot asked for and not drawn: exit 1, and stdout says only the CSV was written */
    assert_int_equal(r.exit_status, 1);
    assert_non_null(strstr(r.err, "gnuplot is not installed"));
    assert_non_null(strstr(r.out, "not drawn; wrote only"));
    assert_true(file_exists(data));
    assert_false(file_exists(png));
    assert_int_equal(dir_count_matching(g_scratch, ".tmp-"), 0);
    proc_free(&r);
    remove(data);
}

/* ---- error paths ---- */

typedef struct err_case {
    const char *file;    /* scene file name in the scratch folder (NULL: use `path` as given) */
    const char *text;    /* its content */
    const char *args[8]; /* after the command; "@" is replaced by the scene path */
    int exit_status;
    const char *needle; /* in stderr */
} err_case;

static const err_case k_err[] = {
    {"syntax.json",
     "{\n  \"gyros\": [\n    {\"A\": 1 \"C\": 1.2, \"mass\": 1}\n  ]\n}\n",
     {"run", "@"},
     2,
     "syntax.json:3:13: malformed JSON"},
    {"unknown.json",
     "{\"gyros\": [{\"A\": 1, \"C\": 1.2, \"mass\": 1, \"Cx\": 2}]}",
     {"oracle", "@"},
     2,
     "unknown.json: gyros[0].Cx: unknown key \"Cx\""},
    {"type.json",
     "{\"gyros\": [{\"A\": \"1\", \"C\": 1.2, \"mass\": 1}]}",
     {"compare", "@"},
     2,
     "type.json: gyros[0].A: \"1\" is a string, expected a number"},
    {"range.json",
     "{\"gyros\": [{\"A\": 1, \"C\": 3, \"mass\": 1}]}",
     {"converge", "@"},
     2,
     "range.json: gyros[0].C: C = 3 kg m^2 must be <= 2A = 2"},
    {NULL,
     NULL,
     {"run", "/nonexistent/scene.json"},
     2,
     "/nonexistent/scene.json: cannot open the scene file: No such file or directory"},
    {NULL,
     NULL,
     {"run", EMGYRO_SCENES_DIR "/lagrange-top.json", "--csv", "/nonexistent/dir/out.csv"},
     1,
     "cannot write /nonexistent/dir/out.csv: No such file or directory"},
    {NULL,
     NULL,
     {"compare", EMGYRO_SCENES_DIR "/lagrange-top.json", "--plot", "/nonexistent/dir/p.png"},
     1,
     "cannot write /nonexistent/dir/p.png"},
    {NULL, NULL, {"run", EMGYRO_SCENES_DIR "/lagrange-top.json", "--engine", "nope"}, 2, "unknown engine \"nope\""},
    {NULL,
     NULL,
     {"compare", EMGYRO_SCENES_DIR "/lagrange-top.json", "--engines", "rk4,nope"},
     2,
     "unknown engine \"nope\""},
    {NULL,
     NULL,
     {"run", EMGYRO_SCENES_DIR "/lagrange-top.json", "--dt", "0"},
     2,
     "--dt = \"0\" is not allowed (allowed: a finite number from 2.2250738585072014e-308"},
    {NULL,
     NULL,
     {"run", EMGYRO_SCENES_DIR "/lagrange-top.json", "--every", "1.5"},
     2,
     "--every = \"1.5\" is not allowed"},
    {NULL,
     NULL,
     {"converge", EMGYRO_SCENES_DIR "/lagrange-top.json", "--levels", "1"},
     2,
     "--levels = \"1\" is not allowed (allowed: a whole number from 2 to 12)"},
    {NULL, NULL, {"run", EMGYRO_SCENES_DIR "/lagrange-top.json", "--frobnicate"}, 2, "unknown option \"--frobnicate\""},
    {NULL, NULL, {"run"}, 2, "no scene file given"},
    {NULL, NULL, {"frobnicate"}, 2, "unknown command \"frobnicate\""},
    /* a blow-up: RK4 with |w| ~ 1e150 overflows; no partial CSV */
    {"blowup.json",
     "{\"dt\": 1e-3, \"t_end\": 1, \"gyros\": [{\"A\": 1, \"C\": 1.3, \"mass\": 1, \"euler\": [0, 0.5, 0],"
     " \"w_body\": [1e150, 1e150, 1e150]}]}",
     {"run", "@", "--csv", "@blowup.csv"},
     1,
     "non-finite"},
};

static void test_error_paths(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof k_err / sizeof k_err[0]; ++i) {
        const err_case *c = &k_err[i];
        char scene[4096] = "", extra[4096] = "";
        if (c->file) {
            scratch_file(scene, sizeof scene, c->file);
            assert_int_equal(write_text(scene, c->text), 0);
        }
        const char *args[10];
        int n = 0;
        for (int k = 0; k < 8 && c->args[k]; ++k) {
            if (strcmp(c->args[k], "@") == 0) {
                args[n++] = scene;
            } else if (c->args[k][0] == '@') {
                scratch_file(extra, sizeof extra, c->args[k] + 1);
                args[n++] = extra;
            } else {
                args[n++] = c->args[k];
            }
        }
        args[n] = NULL;
        proc_result r;
        assert_int_equal(proc_run(&r, g_scratch, NULL, NULL, args), 0);
        if (r.exit_status != c->exit_status || !strstr(r.err, c->needle))
            fail_msg("case %zu (emgyro %s %s): exit %d, stderr \"%s\"; expected exit %d and \"%s\"", i, c->args[0],
                     c->args[1] ? c->args[1] : "", r.exit_status, r.err, c->exit_status, c->needle);
        /* errors go to stderr only: nothing (not even a CSV header) on stdout for scene errors */
        if (c->exit_status == 2) assert_string_equal(r.out, "");
        if (extra[0]) assert_false(file_exists(extra));
        assert_int_equal(dir_count_matching(g_scratch, ".tmp-"), 0);
        proc_free(&r);
    }
}

/* `oracle` says which quantities are first integrals, and it is right:
 * with the lorentz-strong top's field tilted (B = (0.6, 0, 0.8) T) p_psi
 * is flagged and does move in an RK4 run (by more than 1e-3 kg m^2/s in
 * 1 s), while the energy and C wz stay conserved (flagged so) to 1e-7;
 * with the shipped vertical field all three are flagged conserved. */
/* A sleeping top (theta = 0, spin only, paper-fig3's body without
 * damping): theta is constant, so `oracle` reports the period as 0 (it
 * printed the small-nutation period, 0.0484 s, as the period while --help
 * said "0 if theta is constant") and the small-nutation period apart:
 * 2 pi A / sqrt((C wz - Q B l^2)^2 - 4 A k) = 0.04835641 s (the axis'
 * two precession rates differ by that root over A), in the text and in
 * --json ("theta_constant": true). */
static void test_oracle_sleeping_top(void **state)
{
    (void)state;
    char path[4096];
    scratch_file(path, sizeof path, "sleeping.json");
    assert_int_equal(write_text(path,
                                "{\"gravity\": 9.81, \"magnetic_field\": [0, 0, 0.05], \"gyros\": [{\"A\": 1, "
                                "\"C\": 1.3, \"mass\": 1, \"com_offset\": 0.1, \"charge\": 100, "
                                "\"charge_offset\": 0.1, \"euler\": [0, 0, 0], \"w_body\": [0, 0, 100]}]}"),
                     0);
    const double k = 1.0 * 9.81 * 0.1, q = 100.0 * 0.05 * 0.01, cwz = 1.3 * 100.0;
    const double expected = 2.0 * EMG_PI / sqrt((cwz - q) * (cwz - q) - 4.0 * k);
    proc_result r;
    run_ok(&r, (const char *[]){"oracle", path, NULL});
    assert_non_null(strstr(r.out, "  period          0 s (theta is constant)\n"));
    const char *sp = strstr(r.out, "  small_nutation_period  ");
    assert_non_null(sp);
    EMG_ASSERT_NEAR(strtod(sp + strlen("  small_nutation_period  "), NULL), expected, 1e-12 * expected);
    proc_free(&r);
    run_ok(&r, (const char *[]){"oracle", path, "--json", NULL});
    cJSON *root = parse_json(r.out);
    const cJSON *n = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(root, "gyros"), 0), "nutation");
    assert_true(num(n, "period") == 0.0 && num(n, "theta_min") == 0.0 && num(n, "theta_max") == 0.0);
    assert_true(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(n, "theta_constant")));
    EMG_ASSERT_NEAR(num(n, "small_nutation_period"), expected, 1e-12 * expected);
    cJSON_Delete(root);
    proc_free(&r);
}

static void test_oracle_conservation_notes(void **state)
{
    (void)state;
    char vertical[1024], tilted[4096];
    scene_path(vertical, sizeof vertical, "lorentz-strong");
    scratch_file(tilted, sizeof tilted, "tilted.json");
    char *text = proc_slurp(vertical);
    char *field = strstr(text, "[0, 0, 1.0]");
    assert_non_null(field);
    /* NOLINTNEXTLINE(bugprone-not-null-terminated-result): overwrites 11 characters inside the text */
    memcpy(field, "[0.6,0,0.8]", 11);
    assert_int_equal(write_text(tilted, text), 0);
    free(text);
    const char *const paths[] = {vertical, tilted};
    for (int k = 0; k < 2; ++k) {
        proc_result r;
        run_ok(&r, (const char *[]){"oracle", paths[k], "--json", NULL});
        cJSON *root = parse_json(r.out);
        const cJSON *g0 = cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(root, "gyros"), 0);
        const cJSON *c = cJSON_GetObjectItemCaseSensitive(g0, "conserved");
        assert_true(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(c, "energy")));
        assert_true(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(c, "axial_momentum")));
        assert_int_equal(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(c, "p_psi")), k == 0);
        const cJSON *note = cJSON_GetObjectItemCaseSensitive(g0, "p_psi_note");
        if (k == 1) assert_non_null(strstr(note->valuestring, "not conserved: the field is not vertical"));
        else assert_null(note);
        cJSON_Delete(root);
        proc_free(&r);
        run_ok(&r, (const char *[]){"oracle", paths[k], NULL});
        assert_int_equal(strstr(r.out, "p_psi") && strstr(strstr(r.out, "p_psi"), "not conserved") != NULL, k == 1);
        proc_free(&r);
        /* the truth: the invariants along an RK4 run of 1 s */
        run_ok(&r, (const char *[]){"run", paths[k], "--t-end", "1", "--dt", "1e-4", NULL});
        csv c_rows;
        csv_parse(r.out, &c_rows);
        double d_energy = 0.0, d_axial = 0.0, d_p_psi = 0.0;
        for (int i = 1; i < c_rows.rows; ++i) {
            d_energy = fmax(d_energy, fabs(c_rows.v[i][8] - c_rows.v[0][8]));
            d_axial = fmax(d_axial, fabs(c_rows.v[i][9] - c_rows.v[0][9]));
            d_p_psi = fmax(d_p_psi, fabs(c_rows.v[i][10] - c_rows.v[0][10]));
        }
        free(c_rows.v);
        proc_free(&r);
        assert_true(d_energy < 1e-7 && d_axial < 1e-7);
        if (k == 0) assert_true(d_p_psi < 1e-7);
        else assert_true(d_p_psi > 1e-3);
    }
}

/* `run --json FILE`: the summary's final state, invariants and largest
 * drifts are those of the CSV of the same run (its last row, and the
 * max |I - I(0)| over its rows), steps = round(t_end / dt); with --json
 * only, nothing on stdout. */
static void test_run_json_summary(void **state)
{
    (void)state;
    char path[1024], json_path[4096];
    scene_path(path, sizeof path, "lagrange-top");
    scratch_file(json_path, sizeof json_path, "summary.json");
    proc_result r;
    run_ok(&r, (const char *[]){"run", path, "--t-end", "0.5", "--json", json_path, "--csv", "-", NULL});
    csv c;
    csv_parse(r.out, &c);
    proc_free(&r);
    char *text = proc_slurp(json_path);
    cJSON *root = parse_json(text);
    free(text);
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(root, "engine")->valuestring, "rk4");
    assert_true(num(root, "steps") == 500.0);
    assert_true(num(root, "wall_time") > 0.0);
    const cJSON *f = cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(root, "final"), 0);
    const double *last = c.v[c.rows - 1];
    assert_true(num(f, "t") == last[0]);
    const cJSON *w = cJSON_GetObjectItemCaseSensitive(f, "w_body");
    const cJSON *e = cJSON_GetObjectItemCaseSensitive(f, "euler");
    for (int k = 0; k < 3; ++k) {
        assert_true(cJSON_GetArrayItem(w, k)->valuedouble == last[2 + k]);
        assert_true(cJSON_GetArrayItem(e, k)->valuedouble == last[5 + k]);
    }
    const cJSON *inv = cJSON_GetObjectItemCaseSensitive(f, "invariants");
    assert_true(num(inv, "energy") == last[8]);
    assert_true(num(inv, "p_psi") == last[10]);
    double d_energy = 0.0, d_p_psi = 0.0;
    for (int i = 0; i < c.rows; ++i) {
        d_energy = fmax(d_energy, fabs(c.v[i][8] - c.v[0][8]));
        d_p_psi = fmax(d_p_psi, fabs(c.v[i][10] - c.v[0][10]));
    }
    const cJSON *d = cJSON_GetObjectItemCaseSensitive(f, "max_drift");
    assert_true(num(d, "energy") == d_energy);
    assert_true(num(d, "p_psi") == d_p_psi);
    assert_true(d_energy > 0.0 && d_energy < 1e-8); /* RK4 at 1e-3 s over 0.5 s */
    cJSON_Delete(root);
    free(c.v);
    /* --json - alone: the summary on stdout, no CSV */
    run_ok(&r, (const char *[]){"run", path, "--t-end", "0.5", "--json", "-", NULL});
    root = parse_json(r.out);
    assert_true(num(root, "steps") == 500.0);
    cJSON_Delete(root);
    proc_free(&r);
}

/* `run --plot`: a PNG (no CSV unless asked); without gnuplot on PATH it
 * says the plot was not drawn and exits 1, its --json summary still
 * written. */
static void test_run_plot(void **state)
{
    (void)state;
    char path[1024], png[4096], json[4096];
    scene_path(path, sizeof path, "many-gyros");
    scratch_file(png, sizeof png, "run.png");
    scratch_file(json, sizeof json, "run.json");
    proc_result r;
    run_ok(&r, (const char *[]){"run", path, "--t-end", "0.5", "--plot", png, NULL});
    assert_string_equal(r.out, "");
    proc_free(&r);
    char *bytes = proc_slurp(png);
    assert_memory_equal(bytes, "\x89PNG", 4);
    free(bytes);
    remove(png);
    assert_int_equal(proc_run(&r, g_scratch, NULL, "/nonexistent-emgyro-path",
                              (const char *[]){"run", path, "--t-end", "0.5", "--plot", png, "--json", json, NULL}),
                     0);
    assert_int_equal(r.exit_status, 1);
    assert_non_null(strstr(r.err, "no plot drawn: gnuplot is not installed"));
    assert_false(file_exists(png));
    assert_true(file_exists(json));
    proc_free(&r);
    remove(json);
    assert_int_equal(dir_count_matching(g_scratch, ".tmp-"), 0);
}

/* An interrupted run (SIGINT while it writes its rows) leaves no file at
 * all: neither the final name of its --json summary nor a temporary one. */
static void test_interrupt_leaves_no_file(void **state)
{
    (void)state;
    char path[1024], out_json[4096];
    scene_path(path, sizeof path, "paper-fig3");
    scratch_file(out_json, sizeof out_json, "interrupted.json");
    int fds[2];
    assert_int_equal(pipe(fds), 0);
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int fd = open("/dev/null", O_WRONLY);
        dup2(fds[1], 1);
        dup2(fd, 2);
        close(fds[0]);
        close(fds[1]);
        /* 3e7 steps: far longer than the test waits */
        execl(EMGYRO_CLI_EXE, EMGYRO_CLI_EXE, "run", path, "--dt", "1e-5", "--csv", "-", "--json", out_json,
              (char *)NULL);
        _exit(127);
    }
    close(fds[1]);
    /* Wait for the event (its first rows on the pipe: its outputs are open),
     * however long a loaded machine takes to get there; a child that ends
     * first gives the end of file. */
    char buf[256];
    ssize_t n;
    while ((n = read(fds[0], buf, sizeof buf)) < 0 && errno == EINTR) {
    }
    if (n <= 0) fail_msg("emgyro run wrote no rows before it ended");
    assert_int_equal(kill(pid, SIGINT), 0);
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    close(fds[0]);
    assert_true(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT);
    assert_int_equal(dir_count_matching(g_scratch, "interrupted.json"), 0);
}

/* `emgyro` with no arguments, in an empty folder: the paper-fig3
 * comparison table, and emgyro-default.png written there and announced. */
static void test_default_command(void **state)
{
    (void)state;
    char dir[1024], png[4096];
    scratch_file(dir, sizeof dir, "default");
    assert_int_equal(mkdir(dir, 0700), 0);
    snprintf(png, sizeof png, "%s/emgyro-default.png", dir);
    proc_result r;
    assert_int_equal(proc_run(&r, g_scratch, dir, NULL, (const char *[]){NULL}), 0);
    if (r.exit_status != 0) fail_msg("emgyro exited %d: %s", r.exit_status, r.err);
    assert_non_null(strstr(r.out, "scene paper-fig3: 1 gyro"));
    assert_non_null(strstr(r.out, "reference: DOP853 (rtol = atol = 1e-13, "));
    assert_non_null(strstr(r.out, "\nrk4        "));
    assert_true(assert_table_aligned(r.out) >= 2);
    assert_non_null(strstr(r.out, "wrote emgyro-default.png"));
    char *bytes = proc_slurp(png);
    assert_memory_equal(bytes, "\x89PNG", 4);
    free(bytes);
    /* rk4's row: its axis error is far below the averaged predictor's O(eps)
     * (eps ~ 5e-3 here, RK4 at h = 1e-3 ~ 1e-5) */
    const char *row = strstr(r.out, "\nrk4        ");
    double e_rk4 = strtod(row + 12, NULL);
    assert_true(e_rk4 > 0.0);
    const char *avg = strstr(r.out, "\naveraged   ");
    if (avg && avg[12] >= '0' && avg[12] <= '9') assert_true(e_rk4 < 1e-2 * strtod(avg + 12, NULL));
    proc_free(&r);
}

/* compare --json on many-gyros (ode, 2 s), per gyro: the axis error is the largest over the samples, so it is
 * at least the largest theta error (the angle between two axes is at least the difference of their polar
 * angles; a last-sample axis error falls below it here, measured 0.0050 < 0.0060 rad for gyro 0), and the
 * merged error is the largest of the gyros'. The DOP853 reference (the default, rtol = 1e-13) takes 792
 * steps for the four gyros with 1 rejected, recorded: within 2 % and exactly. */
static void test_compare_per_gyro_errors_and_reference_cost(void **state)
{
    (void)state;
    if (!emg_engine_find("ode")) skip();
    char path[1024];
    scene_path(path, sizeof path, "many-gyros");
    proc_result r;
    run_ok(&r, (const char *[]){"compare", path, "--engines", "ode", "--t-end", "2", "--json", NULL});
    cJSON *root = parse_json(r.out);
    const cJSON *ref = cJSON_GetObjectItemCaseSensitive(root, "reference");
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(ref, "engine")->valuestring, "dop853");
    EMG_ASSERT_IN(num(ref, "steps"), 0.98 * 792, 1.02 * 792);
    EMG_ASSERT_NEAR(num(ref, "rejected"), 1.0, 0.0);
    const cJSON *e = engine_entry(root, "ode");
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(e, "status")->valuestring, "ok");
    const cJSON *pg = cJSON_GetObjectItemCaseSensitive(e, "per_gyro");
    assert_int_equal(cJSON_GetArraySize(pg), 4);
    double largest = 0.0;
    for (const cJSON *g = pg->child; g; g = g->next) {
        const cJSON *me = cJSON_GetObjectItemCaseSensitive(g, "max_error");
        double axis = num(me, "axis_world"), theta = num(me, "theta");
        print_message("gyro %g: axis error %.6e, theta error %.6e\n", num(g, "gyro"), axis, theta);
        assert_true(theta > 1e-4);
        EMG_ASSERT_IN(theta, 0.0, axis * (1.0 + 1e-12));
        largest = fmax(largest, axis);
    }
    EMG_ASSERT_NEAR(num(cJSON_GetObjectItemCaseSensitive(e, "max_error"), "axis_world"), largest, 0.0);
    cJSON_Delete(root);
    proc_free(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_version_and_help),
        cmocka_unit_test(test_run_csv),
        cmocka_unit_test(test_run_many_gyros),
        cmocka_unit_test(test_run_paper_spin),
        cmocka_unit_test(test_oracle_json),
        cmocka_unit_test(test_oracle_agrees_with_run),
        cmocka_unit_test(test_compare_json),
        cmocka_unit_test(test_compare_engine_refuses),
        cmocka_unit_test(test_converge_json),
        cmocka_unit_test(test_compare_plot),
        cmocka_unit_test(test_error_paths),
        cmocka_unit_test(test_interrupt_leaves_no_file),
        cmocka_unit_test(test_default_command),
        cmocka_unit_test(test_oracle_conservation_notes),
        cmocka_unit_test(test_run_json_summary),
        cmocka_unit_test(test_run_plot),
        cmocka_unit_test(test_tables_aligned),
        cmocka_unit_test(test_run_samples_at_the_scene_interval),
        cmocka_unit_test(test_compare_per_gyro_errors_and_reference_cost),
        cmocka_unit_test(test_failed_rows_and_exit_statuses),
        cmocka_unit_test(test_failed_row_keeps_its_warning),
        cmocka_unit_test(test_oracle_sleeping_top),
    };
    /* EMG_TEST_FILTER=test_interrupt_leaves_no_file: one test (to repeat it under load) */
    if (getenv("EMG_TEST_FILTER")) cmocka_set_test_filter(getenv("EMG_TEST_FILTER"));
    return cmocka_run_group_tests(tests, setup, teardown);
}
