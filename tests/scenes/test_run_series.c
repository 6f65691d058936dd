/* The series a plot draws (emgyro/run.h, run_series.c) against hand-made
 * states: |w| of a 3-4-12 vector is 13, theta and psi as given (psi
 * unwrapped across +-pi), the axis error of a tilt d within one plane is
 * |d|, each engine's largest error and the smallest positive one, NaN past
 * a failed engine's last sample; and the undamped nutation period of a
 * fast top against its fast-spin value 2 pi A / (C w3). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "emg_test.h"
#include "emgyro/emgyro.h"
#include "emgyro/run.h"

static const double k_pi = 3.14159265358979323846;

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

/* One state: |w_body| = 13 for (3, 4, 12), theta and psi from the angles
 * given, the axis error against a state tilted by 0.25 rad more (psi = 0:
 * both axes in one vertical plane) is 0.25, and NaN without a reference. */
static void test_values_of_a_state(void **state)
{
    (void)state;
    const double w[3] = {3.0, 4.0, 12.0};
    emg_state s = state_of(0.0, 0.5, 0.2, w), tilted = state_of(0.0, 0.75, 0.2, w);
    const double euler[3] = {0.3, 0.5, 0.2};
    double v[EMG_RUN_SERIES_QUANTITIES];
    emg_run_series_values(&s, euler, &tilted, v);
    EMG_ASSERT_NEAR(v[EMG_RUN_SERIES_W_NORM], 13.0, 1e-14);
    assert_true(v[EMG_RUN_SERIES_THETA] == 0.5 && v[EMG_RUN_SERIES_PSI] == 0.3);
    EMG_ASSERT_NEAR(v[EMG_RUN_SERIES_ERR_AXIS], 0.25, 1e-14);
    emg_run_series_values(&s, euler, NULL, v);
    assert_true(isnan(v[EMG_RUN_SERIES_ERR_AXIS]));
}

/* A comparison by hand: a reference of 3 samples at theta = 0.5, psi 3.0
 * then -3.0 (across pi); one engine that failed after 2 samples, tilted by
 * 1e-3 then 4e-3 rad. Its errors are 1e-3 and 4e-3 (largest 4e-3, smallest
 * positive 1e-3), the reference's 0; psi unwraps to 2 pi - 3; the engine's
 * third sample is NaN; dt is the options'. */
static void test_series_of_a_comparison(void **state)
{
    (void)state;
    emg_scene scene;
    scene_load("lagrange-top", &scene);
    const double e0[3] = {0.0, 0.5, 0.0};
    memcpy(scene.gyros[0].euler0, e0, sizeof e0);
    emg_comparison *cmp = calloc(1, sizeof *cmp);
    assert_non_null(cmp);
    emg_error err;
    const double w[3] = {0.0, 0.0, 50.0}, psi[3] = {0.0, 3.0, -3.0}, tilt[2] = {1e-3, 4e-3};
    assert_int_equal(emg_traj_init(&cmp->ref.tr, 1, 3, &err), EMG_OK);
    assert_int_equal(emg_traj_init(&cmp->rows[0].tr, 1, 3, &err), EMG_OK);
    for (int i = 0; i < 3; ++i) {
        emg_state r = state_of(psi[i], 0.5, 0.0, w);
        assert_int_equal(emg_traj_append(&cmp->ref.tr, i, 0.1 * i, &r, 1, &err), 0);
        if (i < 2) {
            emg_state s = state_of(psi[i], 0.5 + tilt[i], 0.0, w);
            assert_int_equal(emg_traj_append(&cmp->rows[0].tr, i, 0.1 * i, &s, 1, &err), 0);
        }
    }
    cmp->gyro_count = 1;
    cmp->row_count = 1;
    cmp->rows[0].engine = emg_engine_find("rk4");
    cmp->rows[0].ok = 0;
    emg_compare_opts opts;
    memset(&opts, 0, sizeof opts);
    opts.dt = 0.025;
    emg_run_series series;
    assert_int_equal(emg_run_series_compute(&scene, cmp, &opts, &series, &err), EMG_OK);
    assert_int_equal(series.series_count, 2);
    assert_int_equal(series.n, 3);
    assert_true(series.len[0] == 3 && series.len[1] == 2 && series.ok[0] == 1 && series.ok[1] == 0);
    assert_string_equal(series.names[0], "reference");
    assert_string_equal(series.names[1], "rk4");
    assert_true(series.dt == 0.025);
    const int Q = EMG_RUN_SERIES_QUANTITIES;
    for (int i = 0; i < 3; ++i) {
        const double *ref = &series.v[(size_t)(i * 2) * Q], *eng = &series.v[(size_t)(i * 2 + 1) * Q];
        EMG_ASSERT_NEAR(ref[EMG_RUN_SERIES_THETA], 0.5, 1e-12);
        assert_true(ref[EMG_RUN_SERIES_ERR_AXIS] == 0.0);
        EMG_ASSERT_NEAR(ref[EMG_RUN_SERIES_W_NORM], 50.0, 1e-12);
        if (i < 2) EMG_ASSERT_NEAR(eng[EMG_RUN_SERIES_ERR_AXIS], tilt[i], 1e-12);
        else
            for (int q = 0; q < Q; ++q) assert_true(isnan(eng[q]));
    }
    EMG_ASSERT_NEAR(series.v[(size_t)(2 * 2) * Q + EMG_RUN_SERIES_PSI], 2.0 * k_pi - 3.0, 1e-12);
    assert_true(series.max_err_axis[0] == 0.0);
    EMG_ASSERT_NEAR(series.max_err_axis[1], 4e-3, 1e-12);
    EMG_ASSERT_NEAR(series.min_pos_err_axis, 1e-3, 1e-12);
    emg_run_series_free(&series);
    assert_null(series.v);
    emg_traj_free(&cmp->ref.tr);
    emg_traj_free(&cmp->rows[0].tr);
    free(cmp);
    emg_scene_free(&scene);
}

/* paper-fig3 is damped (I1, I3, tau3): its period is the undamped initial
 * motion's, within 1 % of the fast top's 2 pi A / (C w3) = 2 pi / 130 s;
 * lagrange-top has no damping. */
static void test_undamped_nutation_period(void **state)
{
    (void)state;
    emg_scene scene;
    scene_load("paper-fig3", &scene);
    double period = 0.0;
    int damped = -1;
    emg_error err;
    assert_int_equal(
        emg_run_undamped_nutation_period(&scene.gyros[0].model, &scene.gyros[0].state0, &period, &damped, &err),
        EMG_OK);
    assert_int_equal(damped, 1);
    EMG_ASSERT_NEAR(period, 2.0 * k_pi * 1.0 / (1.3 * 100.0), 0.01 * 2.0 * k_pi / 130.0);
    emg_scene_free(&scene);
    scene_load("lagrange-top", &scene);
    assert_int_equal(
        emg_run_undamped_nutation_period(&scene.gyros[0].model, &scene.gyros[0].state0, &period, &damped, &err),
        EMG_OK);
    assert_int_equal(damped, 0);
    assert_true(period > 0.0);
    emg_scene_free(&scene);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_values_of_a_state),
        cmocka_unit_test(test_series_of_a_comparison),
        cmocka_unit_test(test_undamped_nutation_period),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
