/* Numeric faults: a step that blows up stops with an error naming the gyro,
 * the time and the quantity, and no absurd or NaN row is printed.
 *
 * Truth used: RK4's stability function on the imaginary axis. A free
 * symmetric top (no torque) turns its transverse w at the body nutation
 * rate n = (C - A) wz / A, and one RK4 step multiplies w_perp by
 * R(i y) = 1 - y^2/2 + y^4/24 + i (y - y^3/6), y = n h, with
 * |R(iy)|^2 = 1 - y^6/72 + y^8/576: at most 1 (stable) for y <= 2 sqrt(2),
 * |R(4i)| = |11/3 - 20/3 i| = 7.6085 per step beyond it. And for the engines: the kinetic energy
 * can never exceed T0 + 2 Vmax + |tau3| t (|wz0| + |tau3| t / C) (the
 * Lorentz torque does no work, damping only removes energy): the core's RK4
 * refuses a step ten times over that bound, the command a sampled state. */
#include <stdlib.h>
#include <string.h>
#include "emg_test.h"
#include "emgyro/emgyro.h"
#include "rel_spawn.h"
#include "rel_tmp.h"

#ifndef EMGYRO_BIN
#error "EMGYRO_BIN: the path of the emgyro binary"
#endif

static double rk4_amplification(double y) { return sqrt(1.0 - pow(y, 6) / 72.0 + pow(y, 8) / 576.0); }

/* A free top: A = 1, C = 1.5, no gravity; wz = 60, so n = 30 rad/s. */
static void free_top(emg_model *m, emg_state *s)
{
    emg_model_def d = emg_model_def_default();
    d.C = 1.5;
    d.gravity = 0.0;
    assert_int_equal(emg_model_init(m, &d, NULL), EMG_OK);
    const double euler[3] = {0.0, 0.4, 0.0}, w[3] = {0.5, 0.0, 60.0};
    assert_int_equal(emg_state_from_euler(s, 0.0, euler, w, NULL), EMG_OK);
}

/* Inside RK4's stability limit (y = 2 < 2 sqrt 2) a coarse step is kept:
 * 2000 steps, |w_perp| shrinks as |R(2i)|^k = 0.745^k, never an error. */
static void test_rk4_stable_coarse_step_is_kept(void **unused)
{
    (void)unused;
    emg_model m;
    emg_state s;
    free_top(&m, &s);
    const double n = 0.5 * 60.0, h = 2.0 / n;
    emg_error err;
    for (int k = 0; k < 2000; ++k) {
        emg_status st = emg_rk4_step(&m, &s, h, &err);
        if (st != EMG_OK) fail_msg("step %d refused inside the stability limit: %s", k, err.message);
    }
    double wp0 = 0.5, wp = hypot(s.w_body[0], s.w_body[1]);
    /* after 10 steps the exact RK4 factor applies; after 2000 it is round-off small */
    assert_true(wp <= wp0 * pow(rk4_amplification(2.0), 10) + 1e-12);
    EMG_ASSERT_NEAR(s.w_body[2], 60.0, 1e-9); /* no axial torque: wz exact */
}

/* Beyond it (y = 4, |R| = 7.6 a step) the blow-up is refused within a few
 * steps, with the time in the message, and the state is the last good one. */
static void test_rk4_unstable_step_is_refused(void **unused)
{
    (void)unused;
    emg_model m;
    emg_state s;
    free_top(&m, &s);
    const double n = 30.0, h = 4.0 / n;
    EMG_ASSERT_NEAR(rk4_amplification(4.0), 7.6085, 1e-4); /* |3.667 - 6.667 i| */
    emg_error err;
    int k = 0;
    emg_status st = EMG_OK;
    for (; k < 50 && st == EMG_OK; ++k) {
        emg_state before = s;
        st = emg_rk4_step(&m, &s, h, &err);
        if (st != EMG_OK) {
            assert_memory_equal(&before, &s, sizeof s); /* left as it was */
        }
    }
    assert_int_equal(st, EMG_ERR_NONFINITE);
    assert_string_equal(err.field, "state");
    assert_non_null(strstr(err.message, "blew up"));
    assert_non_null(strstr(err.message, "RK4 step from t = "));
    print_message("refused at step %d: %s\n", k, err.message);
    /* 7.6^k growth from 0.5: refused long before w overflows, and the kept
     * state is still of the size of the initial one times a few steps' growth */
    assert_true(k <= 6);
    assert_true(emg_vec3_norm(s.w_body) < 60.0 * pow(7.61, 2));
}

/* Run emgyro with argv; collect. */
static rel_result run_cli(char **argv, const char *dir)
{
    pid_t pid = rel_start(argv, dir, dir);
    assert_true(pid > 0);
    return rel_wait(pid, 120.0, dir);
}

/* The largest value of CSV column `col` (0-based) over the data rows. */
static double csv_max_abs(const char *csv, int col, int *rows)
{
    double mx = 0.0;
    *rows = 0;
    const char *line = strchr(csv, '\n'); /* skip the header */
    while (line && line[1]) {
        ++line;
        const char *p = line;
        for (int c = 0; c < col && p; ++c) {
            p = strchr(p, ',');
            if (p) ++p;
        }
        if (p) {
            double v = fabs(strtod(p, NULL));
            if (!(v <= mx)) mx = v; /* NaN propagates */
            ++*rows;
        }
        line = strchr(line, '\n');
    }
    return mx;
}

/* The command on a blow-up: ODE on lorentz-strong at h = 0.5 s (the Lorentz
 * force applied explicitly grows w 12 times a step) and RK4 on many-gyros at
 * h = 0.2 s (gyro 3 spins at 60 rad/s with C/A = 1.5: y = 6). Each stops
 * with exit status 1 naming the engine, the gyro, the time and the kinetic
 * energy; the rows printed before stay within the energy bound; with --csv
 * no file is left. */
static void test_cli_blow_up_stops_with_a_message(void **unused)
{
    (void)unused;
    rel_sanitizer_exit_codes();
    char dir[4096];
    assert_int_equal(rel_tmpdir(dir, sizeof dir), 0);
    static const struct {
        const char *scene, *engine, *dt, *needle;
        double energy_bound; /* J: T0 + 2 Vmax + 0 (no tau3), with V as in the scene */
    } cases[] = {
        {"lorentz-strong.json", "ode", "0.5", "ode: gyro 0 blew up at t = ", 262.0},
        {"lorentz-strong.json", "ode-quick", "0.5", "ode-quick: gyro 0 blew up at t = ", 262.0},
        {"many-gyros.json", "rk4", "0.2", "gyro 3", 1e3},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        char scene[1024];
        snprintf(scene, sizeof scene, "%s/%s", EMGYRO_SCENES_DIR, cases[i].scene);
        char *argv[] = {
            EMGYRO_BIN, "run",     scene, "--engine", (char *)cases[i].engine, "--dt", (char *)cases[i].dt, "--t-end",
            "50",       "--every", "1",   NULL};
        rel_result r = run_cli(argv, dir);
        print_message("%s %s h=%s: %s", cases[i].scene, cases[i].engine, cases[i].dt, r.err);
        assert_true(r.exited);
        assert_int_equal(r.exit_status, 1);
        assert_non_null(strstr(r.err, cases[i].needle));
        assert_non_null(strstr(r.err, "kinetic energy"));
        assert_false(rel_sanitizer_report(r.err));
        int rows = 0;
        double emax = csv_max_abs(r.out, 8, &rows);
        assert_true(rows >= 1);
        if (!(emax <= 10.0 * cases[i].energy_bound))
            fail_msg("a printed energy %.17g J is above 10 x %.17g J", emax, cases[i].energy_bound);
        rel_result_free(&r);

        /* the same with --csv: the run fails, no file under any name */
        char csv[4200];
        rel_join(csv, sizeof csv, dir, "out.csv");
        char *argv2[] = {
            EMGYRO_BIN, "run",   scene, "--engine", (char *)cases[i].engine, "--dt", (char *)cases[i].dt, "--t-end",
            "50",       "--csv", csv,   NULL};
        r = run_cli(argv2, dir);
        assert_int_equal(r.exit_status, 1);
        rel_result_free(&r);
        DIR *d = opendir(dir);
        assert_non_null(d);
        struct dirent *e;
        while ((e = readdir(d)) != NULL)
            if (e->d_name[0] != '.') fail_msg("left %s behind after a failed run", e->d_name);
        closedir(d);
    }
    rel_rmdir(dir);
}

/* The energy check does not trip on sound runs: every shipped scene with
 * every ODE engine and RK4 at its own dt for 1 s. */
static void test_cli_sound_runs_pass(void **unused)
{
    (void)unused;
    char dir[4096];
    assert_int_equal(rel_tmpdir(dir, sizeof dir), 0);
    static const char *const scenes[] = {"paper-fig3.json",    "paper-fig4.json", "lagrange-top.json",
                                         "damped.json",        "newtonian.json",  "lorentz-strong.json",
                                         "resonance-3-2.json", "many-gyros.json"};
    static const char *const engines[] = {"rk4", "ode", "ode-quick"};
    for (size_t i = 0; i < sizeof scenes / sizeof scenes[0]; ++i)
        for (size_t j = 0; j < sizeof engines / sizeof engines[0]; ++j) {
            char scene[1024];
            snprintf(scene, sizeof scene, "%s/%s", EMGYRO_SCENES_DIR, scenes[i]);
            char *argv[] = {EMGYRO_BIN, "run", scene, "--engine", (char *)engines[j], "--t-end", "1", NULL};
            rel_result r = run_cli(argv, dir);
            if (!r.exited || r.exit_status != 0)
                fail_msg("%s with %s: exit %d: %s", scenes[i], engines[j], r.exit_status, r.err);
            rel_result_free(&r);
        }
    rel_rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rk4_stable_coarse_step_is_kept),
        cmocka_unit_test(test_rk4_unstable_step_is_refused),
        cmocka_unit_test(test_cli_blow_up_stops_with_a_message),
        cmocka_unit_test(test_cli_sound_runs_pass),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
