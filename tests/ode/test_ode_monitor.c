/* The averaged predictor's deviation per attached body
 * (emg_ode_monitor_*), on lagrange-top and the paper's Figure 3 set-up
 * (paper-fig3), where the predictor's fast-spin assumptions hold:
 * - at the start the deviation is zero (the predictor starts from the body);
 * - it equals emg_avg_deviation_eval of a predictor built independently
 *   from the scene's initial state, applied to the body's state;
 * - on lagrange-top, over 2 s the ODE body's deviation differs from the
 *   fine-step RK4 truth's deviation by no more than ODE's own first-order
 *   error (the bound of test_ode_crossval, 15 h for the axis), and that
 *   difference halves with h. (Not on paper-fig3: there ODE damps the fast
 *   nutation away at these steps, see test_ode_world's
 *   test_nutation_damped, and the difference saturates near the nutation
 *   amplitude, 4e-3 rad; measured 3.9e-3 at h = 1e-3, 3.7e-3 at 5e-4.)
 * - refusals: free body, no running monitor, a scene the predictor refuses.
 */
#include "emg_test.h"
#include "ode_test_util.h"
#include "emgyro/ode.h"

typedef struct mon_world {
    dWorldID world;
    emg_ode_gyros *set;
    dBodyID body;
    int idx;
} mon_world;

static void mon_make(mon_world *w, const emg_scene_gyro *g, int fixed)
{
    w->world = dWorldCreate();
    dWorldSetGravity(w->world, 0, 0, -g->model.def.gravity);
    assert_int_equal(emg_ode_gyros_create(w->world, &w->set, NULL), EMG_OK);
    emg_ode_build_def bd = emg_ode_build_def_default();
    bd.model = &g->model;
    bd.state0 = g->state0;
    bd.fixed = fixed;
    memcpy(bd.fixed_point_world, g->fixed_point, sizeof bd.fixed_point_world);
    dJointID joint;
    assert_int_equal(emg_ode_build_gyro(w->world, &bd, &w->body, &joint, NULL), EMG_OK);
    emg_ode_attach_def ad = emg_ode_attach_def_default();
    ad.model = &g->model;
    ad.body = w->body;
    ad.fixed = fixed;
    memcpy(ad.fixed_point_world, g->fixed_point, sizeof ad.fixed_point_world);
    assert_int_equal(emg_ode_attach(w->set, &ad, &w->idx, NULL), EMG_OK);
}

static void mon_free(mon_world *w)
{
    emg_ode_gyros_destroy(w->set);
    dWorldDestroy(w->world);
}

/* Run ODE at step h for t_end with the monitor on; return the largest
 * |d_axis_ode - d_axis_rk4| and |d_theta_ode - d_theta_rk4| over the run,
 * the RK4 truth stepped alongside at h / 50. */
static void monitored_run(const emg_scene_gyro *g, double h, double t_end, double *axis_gap, double *theta_gap,
                          double *max_dev_axis)
{
    mon_world w;
    mon_make(&w, g, 1);
    emg_error err;
    if (emg_ode_monitor_start(w.set, w.idx, 0.0, t_end, NULL, &err) != EMG_OK) fail_msg("%s", err.message);
    emg_avg indep;
    assert_int_equal(emg_avg_init(&indep, &g->model, &g->state0, t_end, &err), EMG_OK);
    emg_avg_deviation d0;
    assert_int_equal(emg_ode_monitor_deviation(w.set, w.idx, 0.0, &d0, &err), EMG_OK);
    EMG_ASSERT_NEAR(d0.d_axis, 0.0, 1e-12);
    EMG_ASSERT_NEAR(d0.d_theta, 0.0, 1e-12);
    EMG_ASSERT_NEAR(d0.d_w_body, 0.0, 1e-12);
    emg_state truth = g->state0;
    *axis_gap = *theta_gap = *max_dev_axis = 0.0;
    long steps = lround(t_end / h);
    double t = 0.0;
    for (long k = 1; k <= steps; ++k) {
        assert_int_equal(emg_ode_apply(w.set, t, &err), EMG_OK);
        assert_int_equal(dWorldStep(w.world, h), 1);
        t = (double)k * h;
        assert_int_equal(emg_rk4_integrate(&g->model, &truth, h / 50.0, 50, &err), EMG_OK);
        truth.t = t;
        emg_avg_deviation d, di, dt;
        if (emg_ode_monitor_deviation(w.set, w.idx, t, &d, &err) != EMG_OK) fail_msg("%s", err.message);
        emg_ode_reading r;
        assert_int_equal(emg_ode_read(w.set, w.idx, t, &r, &err), EMG_OK);
        assert_int_equal(emg_avg_deviation_eval(&indep, &r.state, &di, &err), EMG_OK);
        EMG_ASSERT_NEAR(d.d_axis, di.d_axis, 1e-9);
        EMG_ASSERT_NEAR(d.d_theta, di.d_theta, 1e-9);
        EMG_ASSERT_NEAR(d.d_w_body, di.d_w_body, 1e-9);
        assert_int_equal(emg_avg_deviation_eval(&indep, &truth, &dt, &err), EMG_OK);
        *axis_gap = fmax(*axis_gap, fabs(d.d_axis - dt.d_axis));
        *theta_gap = fmax(*theta_gap, fabs(d.d_theta - dt.d_theta));
        *max_dev_axis = fmax(*max_dev_axis, d.d_axis);
    }
    mon_free(&w);
}

static void monitor_case(const char *name, int check_order)
{
    emg_scene scene;
    memset(&scene, 0, sizeof scene);
    ode_test_load_scene(name, &scene);
    double hs[2] = {1e-3, 5e-4}, ga[2], gt[2], dev[2];
    for (int i = 0; i < 2; ++i) {
        monitored_run(&scene.gyros[0], hs[i], 2.0, &ga[i], &gt[i], &dev[i]);
        printf("%s h=%.17g: max ODE deviation from the prediction (axis) %.17g; |dev_ode - dev_rk4| axis "
               "%.17g theta %.17g\n",
               name, hs[i], dev[i], ga[i], gt[i]);
        if (check_order) {
            EMG_ASSERT_IN(ga[i], 0.0, 15.0 * hs[i]);
            EMG_ASSERT_IN(gt[i], 0.0, 15.0 * hs[i]);
        } else {
            EMG_ASSERT_IN(ga[i], 0.0, 6e-3);
            EMG_ASSERT_IN(gt[i], 0.0, 6e-3);
        }
    }
    printf("%s ratios axis %.17g theta %.17g\n", name, ga[0] / ga[1], gt[0] / gt[1]);
    if (check_order) {
        EMG_ASSERT_IN(ga[0] / ga[1], 1.7, 2.3);
        EMG_ASSERT_IN(gt[0] / gt[1], 1.7, 2.3);
    }
    emg_scene_free(&scene);
}

static void test_monitor_lagrange_top(void **u)
{
    (void)u;
    monitor_case("lagrange-top", 1);
}

static void test_monitor_paper_fig3(void **u)
{
    (void)u;
    monitor_case("paper-fig3", 0);
}

static void test_monitor_refusals(void **u)
{
    (void)u;
    emg_scene scene;
    memset(&scene, 0, sizeof scene);
    ode_test_load_scene("paper-fig3", &scene);
    emg_error err;
    mon_world w;
    /* free body */
    mon_make(&w, &scene.gyros[0], 0);
    assert_int_equal(emg_ode_monitor_start(w.set, w.idx, 0.0, 1.0, NULL, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "fixed");
    mon_free(&w);
    /* no running monitor; stopped monitor; bad index */
    mon_make(&w, &scene.gyros[0], 1);
    emg_avg_deviation d;
    assert_int_equal(emg_ode_monitor_deviation(w.set, w.idx, 0.0, &d, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "monitor");
    assert_null(emg_ode_monitor_predictor(w.set, w.idx));
    assert_int_equal(emg_ode_monitor_start(w.set, w.idx, 0.0, 1.0, NULL, &err), EMG_OK);
    assert_non_null(emg_ode_monitor_predictor(w.set, w.idx));
    assert_int_equal(emg_ode_monitor_deviation(w.set, w.idx, 2.0, &d, &err), EMG_ERR_INVALID); /* past the horizon */
    assert_int_equal(emg_ode_monitor_stop(w.set, w.idx, &err), EMG_OK);
    assert_int_equal(emg_ode_monitor_deviation(w.set, w.idx, 0.5, &d, &err), EMG_ERR_INVALID);
    assert_int_equal(emg_ode_monitor_start(w.set, 9, 0.0, 1.0, NULL, &err), EMG_ERR_INVALID);
    /* a stale index: the body detached and attached again takes the same
     * slot under a new index; the old one reaches nothing */
    const int stale = w.idx;
    assert_int_equal(emg_ode_detach(w.set, stale, &err), EMG_OK);
    emg_ode_attach_def ad = emg_ode_attach_def_default();
    ad.model = &scene.gyros[0].model;
    ad.body = w.body;
    ad.fixed = 1;
    memcpy(ad.fixed_point_world, scene.gyros[0].fixed_point, sizeof ad.fixed_point_world);
    assert_int_equal(emg_ode_attach(w.set, &ad, &w.idx, &err), EMG_OK);
    assert_int_equal(w.idx, stale | (1 << 24)); /* slot 0, generation 1 */
    assert_int_equal(emg_ode_monitor_start(w.set, stale, 0.0, 1.0, NULL, &err), EMG_ERR_INVALID);
    assert_non_null(strstr(err.message, "was detached"));
    assert_null(emg_ode_monitor_predictor(w.set, stale));
    assert_int_equal(emg_ode_monitor_start(w.set, w.idx, 0.0, 1.0, NULL, &err), EMG_OK);
    assert_int_equal(emg_ode_monitor_stop(w.set, stale, &err), EMG_ERR_INVALID);
    assert_non_null(emg_ode_monitor_predictor(w.set, w.idx));
    mon_free(&w);
    emg_scene_free(&scene);
    /* a gyro the predictor refuses: a slow top (eps too large) */
    ode_test_load_scene("lagrange-top", &scene);
    emg_scene_gyro slow = scene.gyros[0];
    const double euler[3] = {0.0, 0.7, 0.0}, wb[3] = {0.0, 0.5, 2.0};
    assert_int_equal(emg_state_from_euler(&slow.state0, 0.0, euler, wb, NULL), EMG_OK);
    mon_make(&w, &slow, 1);
    emg_status st = emg_ode_monitor_start(w.set, w.idx, 0.0, 10.0, NULL, &err);
    printf("slow top: %s (%s): %s\n", emg_status_name(st), err.field, err.message);
    assert_int_equal(st, EMG_ERR_REFUSED);
    assert_null(emg_ode_monitor_predictor(w.set, w.idx));
    mon_free(&w);
    emg_scene_free(&scene);
}

int main(void)
{
    dInitODE2(0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_monitor_lagrange_top),
        cmocka_unit_test(test_monitor_paper_fig3),
        cmocka_unit_test(test_monitor_refusals),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    dCloseODE();
    return rc;
}
