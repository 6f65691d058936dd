/* The "averaged" engine through the engine interface: it evaluates the
 * predictor (the same numbers as emg_avg_eval), h sets only the output
 * time, a scene whose gyro breaks the assumptions is refused with the gyro
 * and the reason, and a run past the scene's t_end is re-checked. */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>
#include "emgyro/emgyro.h"
#include "emgyro/engine.h"

/* a fast heavy top with a charge and damping (eps ~ 0.03) */
static void make_gyro(emg_scene_gyro *g, double A, double C, double tau3)
{
    emg_model_def d = emg_model_def_default();
    d.A = A;
    d.C = C;
    d.com_offset = 0.2;
    d.charge = 100.0;
    d.charge_offset = 0.1;
    d.field_world[2] = 1.0;
    d.I1 = 0.1;
    d.I3 = 0.0;
    d.tau3 = tau3;
    emg_error err;
    memset(g, 0, sizeof *g);
    assert_int_equal(emg_model_init(&g->model, &d, &err), EMG_OK);
    g->euler0[0] = 0.1;
    g->euler0[1] = 0.6;
    g->euler0[2] = 0.0;
    const double w[3] = {0.2, 0.1, 20.0};
    assert_int_equal(emg_state_from_euler(&g->state0, 0.0, g->euler0, w, &err), EMG_OK);
}

static emg_scene make_scene(emg_scene_gyro *gyros, int n, double t_end)
{
    emg_scene s;
    memset(&s, 0, sizeof s);
    snprintf(s.name, sizeof s.name, "test");
    s.description = NULL;
    s.dt = 1e-2;
    s.t_end = t_end;
    s.output_every = 1;
    s.gyro_count = n;
    s.gyros = gyros;
    return s;
}

static void test_engine_reads_the_prediction(void **state)
{
    (void)state;
    const emg_engine *e = emg_engine_find("averaged");
    assert_non_null(e);
    emg_scene_gyro g[2];
    make_gyro(&g[0], 1.0, 1.3, 0.0);
    make_gyro(&g[1], 1.0, 1.5, 1.0);
    emg_scene sc = make_scene(g, 2, 2.0);
    void *inst = NULL;
    emg_error err;
    emg_status st = e->create(&sc, &inst, &err);
    if (st != EMG_OK) fail_msg("%s", err.message);
    for (int i = 0; i < 150; ++i) assert_int_equal(e->step(inst, 1e-2, &err), EMG_OK);
    for (int k = 0; k < 2; ++k) {
        emg_state s;
        assert_int_equal(e->read(inst, k, &s, &err), EMG_OK);
        emg_avg avg;
        assert_int_equal(emg_avg_init(&avg, &g[k].model, &g[k].state0, 2.0 + 1e-2, &err), EMG_OK);
        emg_avg_sample p;
        assert_int_equal(emg_avg_eval(&avg, s.t, &p, &err), EMG_OK);
        assert_true(fabs(s.t - 1.5) < 1e-12);
        for (int i = 0; i < 4; ++i) assert_true(s.q[i] == p.state.q[i]);
        for (int i = 0; i < 3; ++i) assert_true(s.w_body[i] == p.w_body[i]);
    }
    emg_engine_stats stats;
    e->stats(inst, &stats);
    assert_int_equal(stats.steps, 150);
    assert_int_equal(stats.torque_evals, 0);
    emg_state s;
    assert_int_equal(e->read(inst, 2, &s, &err), EMG_ERR_INVALID);
    assert_int_equal(e->step(inst, 0.0, &err), EMG_ERR_INVALID);
    assert_int_equal(e->step(inst, NAN, &err), EMG_ERR_INVALID);
    e->destroy(inst);
    e->destroy(NULL);
}

/* h sets only the time: ten steps of 0.1 s and one of 1 s give the same state. */
static void test_h_sets_only_the_time(void **state)
{
    (void)state;
    const emg_engine *e = emg_engine_find("averaged");
    emg_scene_gyro g;
    make_gyro(&g, 1.0, 1.3, 0.5);
    emg_scene sc = make_scene(&g, 1, 2.0);
    void *a = NULL, *b = NULL;
    emg_error err;
    assert_int_equal(e->create(&sc, &a, &err), EMG_OK);
    assert_int_equal(e->create(&sc, &b, &err), EMG_OK);
    for (int i = 0; i < 10; ++i) assert_int_equal(e->step(a, 0.1, &err), EMG_OK);
    assert_int_equal(e->step(b, 1.0, &err), EMG_OK);
    emg_state sa, sb;
    assert_int_equal(e->read(a, 0, &sa, &err), EMG_OK);
    assert_int_equal(e->read(b, 0, &sb, &err), EMG_OK);
    for (int i = 0; i < 4; ++i) assert_true(fabs(sa.q[i] - sb.q[i]) < 1e-12);
    for (int i = 0; i < 3; ++i) assert_true(fabs(sa.w_body[i] - sb.w_body[i]) < 1e-11);
    e->destroy(a);
    e->destroy(b);
}

/* A scene whose second gyro is a spherical top (A = C) is refused, naming it. */
static void test_refuses_a_bad_gyro(void **state)
{
    (void)state;
    const emg_engine *e = emg_engine_find("averaged");
    emg_scene_gyro g[2];
    make_gyro(&g[0], 1.0, 1.3, 0.0);
    make_gyro(&g[1], 1.0, 1.0, 0.0);
    emg_scene sc = make_scene(g, 2, 2.0);
    void *inst = (void *)&sc;
    emg_error err;
    assert_int_equal(e->create(&sc, &inst, &err), EMG_ERR_REFUSED);
    assert_null(inst);
    printf("refused: %s: %s\n", err.field, err.message);
    assert_string_equal(err.field, "gyros[1].C");
    assert_non_null(strstr(err.message, "gyro 1"));
    assert_non_null(strstr(err.message, "A = C"));
    emg_scene empty = make_scene(g, 0, 1.0);
    assert_int_equal(e->create(&empty, &inst, &err), EMG_ERR_INVALID);
}

/* Past t_end the predictor is rebuilt for the longer run and re-checked:
 * a braking torque (wz = 20 - 5 t, C wz - q crosses zero near t = 3.9 s)
 * is accepted for t_end = 1 s, still fine at 1.5 s, refused once the rebuilt horizon reaches it. */
static void test_run_past_t_end(void **state)
{
    (void)state;
    const emg_engine *e = emg_engine_find("averaged");
    emg_scene_gyro g;
    make_gyro(&g, 1.0, 1.3, -1.3 * 5.0);
    emg_scene sc = make_scene(&g, 1, 1.0);
    void *inst = NULL;
    emg_error err;
    emg_status st = e->create(&sc, &inst, &err);
    if (st != EMG_OK) fail_msg("%s", err.message);
    for (int i = 0; i < 15; ++i) assert_int_equal(e->step(inst, 0.1, &err), EMG_OK);
    emg_state s;
    assert_int_equal(e->read(inst, 0, &s, &err), EMG_OK);
    assert_true(fabs(s.w_body[2] - (20.0 - 5.0 * 1.5)) < 1e-12);
    st = EMG_OK;
    for (int i = 0; i < 20 && st == EMG_OK; ++i) st = e->step(inst, 0.1, &err);
    printf("past t_end: %s: %s\n", err.field, err.message);
    assert_int_equal(st, EMG_ERR_REFUSED);
    assert_string_equal(err.field, "gyros[0].beta");
    e->destroy(inst);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_engine_reads_the_prediction),
        cmocka_unit_test(test_h_sets_only_the_time),
        cmocka_unit_test(test_refuses_a_bad_gyro),
        cmocka_unit_test(test_run_past_t_end),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
