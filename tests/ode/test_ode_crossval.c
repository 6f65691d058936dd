/* Cross-validation of the engines "ode" (dWorldStep) and "ode-quick"
 * (dWorldQuickStep) against the core's RK4 with a fine step (the truth), on
 * the shipped scenes lagrange-top, newtonian, lorentz-strong and damped.
 *
 * Error measure (docs/physics.md section 8): the maximum over the run of the
 * world-frame symmetry axis error |R e_z - R_true e_z| and, separately, of
 * the body angular velocity error |w_body - w_true| / |w_true(0)|.
 * ODE is first order: halving h must halve both (ratio in [1.7, 2.3]),
 * and each must stay below a bound linear in h, stated per scene below
 * (about 1.5x the measured constant, so a change that makes ODE less
 * accurate fails).
 *
 * Measured (ODE 0.16.2, 2 s; both steppers agree to ~1e-12), err / h for
 * h = 2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4:
 *   lagrange-top   axis 7.39 8.48 9.16 9.55 9.75   w 6.56 8.19 9.24 9.83 10.1
 *   newtonian      axis 6.85 7.24 7.48 7.60 7.67   w 3.39 3.93 4.25 4.42 4.51
 *   lorentz-strong axis 10.3 12.3 13.6 14.3 14.7   w 8.30 10.2 11.5 12.2 12.5
 *   damped         axis 7.00 7.99 8.62 8.97 9.16   w 5.91 7.36 8.29 8.82 9.10
 * The constant settles from below: at h = 2e-3 (wz h = 0.04 rad per step)
 * the ratio to h = 1e-3 is only 1.60-1.75, so the tested steps start at
 * 1e-3, where the ratios are 1.77-1.99.
 */
#include "emg_test.h"
#include "ode_test_util.h"

#define T_END 2.0
#define H_MIN 2.5e-4      /* the finest engine step; truth sampled at it */
#define TRUTH_SUBSTEPS 25 /* RK4 truth step H_MIN / 25 = 1e-5 s */
#define N_H 3             /* h = 1e-3, 5e-4, 2.5e-4 */

typedef struct truth_run {
    long n; /* samples at t = i H_MIN, i = 0..n-1 */
    emg_state *s;
} truth_run;

static void truth_make(const emg_scene *scene, truth_run *tr)
{
    tr->n = lround(T_END / H_MIN) + 1;
    tr->s = calloc((size_t)tr->n, sizeof *tr->s);
    assert_non_null(tr->s);
    emg_state st = scene->gyros[0].state0;
    tr->s[0] = st;
    for (long i = 1; i < tr->n; ++i) {
        assert_int_equal(emg_rk4_integrate(&scene->gyros[0].model, &st, H_MIN / TRUTH_SUBSTEPS, TRUTH_SUBSTEPS, NULL),
                         EMG_OK);
        tr->s[i] = st;
    }
}

typedef struct run_error {
    double axis;  /* max |axis - axis_true| */
    double w_rel; /* max |w - w_true| / |w_true(0)| */
} run_error;

static run_error engine_error(const emg_engine *eng, const emg_scene *scene, const truth_run *tr, double h)
{
    void *inst = NULL;
    emg_error err;
    emg_error_clear(&err);
    emg_status st = eng->create(scene, &inst, &err);
    if (st != EMG_OK) fail_msg("%s create: %s", eng->name, err.message);
    long every = lround(h / H_MIN);
    long steps = lround(T_END / h);
    double w0 = emg_vec3_norm(tr->s[0].w_body);
    run_error e = {0.0, 0.0};
    for (long k = 1; k <= steps; ++k) {
        st = eng->step(inst, h, &err);
        if (st != EMG_OK) fail_msg("%s step %ld: %s", eng->name, k, err.message);
        emg_state s;
        assert_int_equal(eng->read(inst, 0, &s, &err), EMG_OK);
        const emg_state *ref = &tr->s[k * every];
        double a[3], b[3];
        ode_test_axis(&s, a);
        ode_test_axis(ref, b);
        e.axis = fmax(e.axis, ode_test_dist3(a, b));
        e.w_rel = fmax(e.w_rel, ode_test_dist3(s.w_body, ref->w_body) / w0);
    }
    eng->destroy(inst);
    return e;
}

/* Per scene: the stated bounds err <= c h for the axis and w errors. */
typedef struct crossval_case {
    const char *scene;
    double c_axis; /* rad/s: axis error bound / h */
    double c_w;    /* 1/s: relative w error bound / h */
} crossval_case;

static void crossval(const crossval_case *cc)
{
    emg_scene scene;
    memset(&scene, 0, sizeof scene);
    ode_test_load_scene(cc->scene, &scene);
    truth_run tr;
    truth_make(&scene, &tr);
    const char *engines[2] = {"ode", "ode-quick"};
    for (int ie = 0; ie < 2; ++ie) {
        const emg_engine *eng = emg_engine_find(engines[ie]);
        assert_non_null(eng);
        run_error e[N_H];
        double hs[N_H];
        for (int i = 0; i < N_H; ++i) {
            hs[i] = H_MIN * (double)(1 << (N_H - 1 - i));
            e[i] = engine_error(eng, &scene, &tr, hs[i]);
            printf("%s %s h=%.17g axis_err=%.17g w_rel_err=%.17g axis_err/h=%.17g w_rel_err/h=%.17g\n", cc->scene,
                   eng->name, hs[i], e[i].axis, e[i].w_rel, e[i].axis / hs[i], e[i].w_rel / hs[i]);
        }
        for (int i = 0; i < N_H; ++i) {
            if (!(e[i].axis <= cc->c_axis * hs[i]))
                fail_msg("%s %s h=%g: axis error %.17g above the bound %.3g h = %.17g", cc->scene, eng->name, hs[i],
                         e[i].axis, cc->c_axis, cc->c_axis * hs[i]);
            if (!(e[i].w_rel <= cc->c_w * hs[i]))
                fail_msg("%s %s h=%g: w error %.17g above the bound %.3g h = %.17g", cc->scene, eng->name, hs[i],
                         e[i].w_rel, cc->c_w, cc->c_w * hs[i]);
        }
        for (int i = 0; i + 1 < N_H; ++i) {
            double ra = e[i].axis / e[i + 1].axis, rw = e[i].w_rel / e[i + 1].w_rel;
            printf("%s %s ratio h=%.17g/h=%.17g axis=%.17g w=%.17g\n", cc->scene, eng->name, hs[i], hs[i + 1], ra, rw);
            EMG_ASSERT_IN(ra, 1.7, 2.3);
            EMG_ASSERT_IN(rw, 1.7, 2.3);
        }
    }
    free(tr.s);
    emg_scene_free(&scene);
}

static void test_lagrange_top(void **unused)
{
    (void)unused;
    crossval_case cc = {"lagrange-top", 15, 15};
    crossval(&cc);
}

static void test_newtonian(void **unused)
{
    (void)unused;
    crossval_case cc = {"newtonian", 12, 7};
    crossval(&cc);
}

static void test_lorentz_strong(void **unused)
{
    (void)unused;
    crossval_case cc = {"lorentz-strong", 22, 19};
    crossval(&cc);
}

static void test_damped(void **unused)
{
    (void)unused;
    crossval_case cc = {"damped", 14, 14};
    crossval(&cc);
}

int main(void)
{
    dInitODE2(0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lagrange_top),
        cmocka_unit_test(test_newtonian),
        cmocka_unit_test(test_lorentz_strong),
        cmocka_unit_test(test_damped),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    dCloseODE();
    return rc;
}
