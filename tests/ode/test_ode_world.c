/* Whole-world behaviour of the ODE adapter and engines:
 * - invariant drift (energy, C wz, p_psi) falls linearly with h;
 * - the ball joint's drift stays below a stated bound;
 * - gyroscopic mode off gives the wrong precession (documented here so
 *   nobody switches it off by accident);
 * - many gyros in one world evolve exactly as each alone;
 * - weight as a force (gyros with different g) equals weight by gravity;
 * - reading back a built body returns the state it was built from;
 * - every shipped scene runs in ode and ode-quick (what `emgyro compare` needs);
 * - engine instances coexist (ODE's dInitODE2/dCloseODE counting);
 * - ODE's implicit gyroscopic step damps a fast nutation at a rate
 *   proportional to h (documented: on paper-fig3 at its own dt the
 *   nutation is gone within a second).
 */
#define _POSIX_C_SOURCE 200809L /* opendir */
#include <dirent.h>
#include "emg_test.h"
#include "ode_test_util.h"
#include "emgyro/ode.h"

/* A one-gyro world built by the adapter, for tests that need the adapter
 * itself rather than the engine interface. */
typedef struct one_world {
    dWorldID world;
    emg_ode_gyros *set;
    dBodyID body;
    dJointID joint;
    int idx;
} one_world;

static void one_world_make(one_world *w, const emg_scene_gyro *g, int quick_iterations)
{
    w->world = dWorldCreate();
    dWorldSetGravity(w->world, 0, 0, -g->model.def.gravity);
    if (quick_iterations > 0) dWorldSetQuickStepNumIterations(w->world, quick_iterations);
    emg_error err;
    assert_int_equal(emg_ode_gyros_create(w->world, &w->set, &err), EMG_OK);
    emg_ode_build_def bd = emg_ode_build_def_default();
    bd.model = &g->model;
    bd.state0 = g->state0;
    memcpy(bd.fixed_point_world, g->fixed_point, sizeof bd.fixed_point_world);
    if (emg_ode_build_gyro(w->world, &bd, &w->body, &w->joint, &err) != EMG_OK) fail_msg("%s", err.message);
    emg_ode_attach_def ad = emg_ode_attach_def_default();
    ad.model = &g->model;
    ad.body = w->body;
    memcpy(ad.fixed_point_world, g->fixed_point, sizeof ad.fixed_point_world);
    if (emg_ode_attach(w->set, &ad, &w->idx, &err) != EMG_OK) fail_msg("%s", err.message);
}

static void one_world_free(one_world *w)
{
    emg_ode_gyros_destroy(w->set);
    dWorldDestroy(w->world);
}

/* Maximum relative invariant drift over [0, t_end] of the engine on gyro 0. */
typedef struct drift {
    double energy, axial, p_psi; /* max |I(t) - I(0)| / scale */
} drift;

static drift engine_invariant_drift(const char *engine, const emg_scene *scene, double h, double t_end)
{
    const emg_engine *eng = emg_engine_find(engine);
    assert_non_null(eng);
    void *inst = NULL;
    emg_error err;
    if (eng->create(scene, &inst, &err) != EMG_OK) fail_msg("%s", err.message);
    const emg_model *m = &scene->gyros[0].model;
    emg_invariants i0, it;
    emg_invariants_eval(m, &scene->gyros[0].state0, &i0);
    /* scales: the kinetic energy and the angular momentum |I w| at t = 0 */
    const double *w0 = scene->gyros[0].state0.w_body;
    double ke = 0.5 * (m->def.A * (w0[0] * w0[0] + w0[1] * w0[1]) + m->def.C * w0[2] * w0[2]);
    double lm = sqrt(m->def.A * m->def.A * (w0[0] * w0[0] + w0[1] * w0[1]) + m->def.C * m->def.C * w0[2] * w0[2]);
    drift d = {0, 0, 0};
    long steps = lround(t_end / h);
    for (long k = 0; k < steps; ++k) {
        assert_int_equal(eng->step(inst, h, &err), EMG_OK);
        emg_state s;
        assert_int_equal(eng->read(inst, 0, &s, &err), EMG_OK);
        emg_invariants_eval(m, &s, &it);
        d.energy = fmax(d.energy, fabs(it.energy - i0.energy) / ke);
        d.axial = fmax(d.axial, fabs(it.axial_momentum - i0.axial_momentum) / lm);
        d.p_psi = fmax(d.p_psi, fabs(it.p_psi - i0.p_psi) / lm);
    }
    eng->destroy(inst);
    return d;
}

/* Stated bounds: relative drift <= c h [c in 1/s] for h in {5e-4, 2.5e-4,
 * 1.25e-4} over 2 s, about 1.5x the measured constants (ODE 0.16.2;
 * drift / h at h = 5e-4 / 1.25e-4: lagrange-top energy 0.086 / 0.10,
 * axial 0.097 / 0.12, p_psi 1.81 / 1.82; lorentz-strong energy 0.20 / 0.24,
 * axial 0.11 / 0.13, p_psi 0.69 / 0.73; newtonian energy 0.060 / 0.062,
 * axial 0.063 / 0.068, p_psi 3.17 / 3.17). At h = 1e-3 the energy ratio is
 * still 1.62-1.67 (pre-asymptotic), so the steps start at 5e-4. */
typedef struct drift_bound {
    const char *scene;
    double c_energy, c_axial, c_p_psi;
} drift_bound;

static void invariant_drift_linear(const drift_bound *b)
{
    const char *scene_name = b->scene;
    emg_scene scene;
    memset(&scene, 0, sizeof scene);
    ode_test_load_scene(scene_name, &scene);
    const char *engines[2] = {"ode", "ode-quick"};
    for (int e = 0; e < 2; ++e) {
        drift d[3];
        double hs[3] = {5e-4, 2.5e-4, 1.25e-4};
        for (int i = 0; i < 3; ++i) {
            d[i] = engine_invariant_drift(engines[e], &scene, hs[i], 2.0);
            printf("%s %s h=%.17g drift energy=%.17g axial=%.17g p_psi=%.17g\n", scene_name, engines[e], hs[i],
                   d[i].energy, d[i].axial, d[i].p_psi);
        }
        for (int i = 0; i < 2; ++i) {
            printf("%s %s ratio energy=%.17g axial=%.17g p_psi=%.17g\n", scene_name, engines[e],
                   d[i].energy / d[i + 1].energy, d[i].axial / d[i + 1].axial, d[i].p_psi / d[i + 1].p_psi);
            EMG_ASSERT_IN(d[i].energy / d[i + 1].energy, 1.7, 2.3);
            EMG_ASSERT_IN(d[i].axial / d[i + 1].axial, 1.7, 2.3);
            EMG_ASSERT_IN(d[i].p_psi / d[i + 1].p_psi, 1.7, 2.3);
        }
        for (int i = 0; i < 3; ++i) {
            EMG_ASSERT_IN(d[i].energy, 0.0, b->c_energy * hs[i]);
            EMG_ASSERT_IN(d[i].axial, 0.0, b->c_axial * hs[i]);
            EMG_ASSERT_IN(d[i].p_psi, 0.0, b->c_p_psi * hs[i]);
        }
    }
    emg_scene_free(&scene);
}

static void test_invariant_drift(void **u)
{
    (void)u;
    const drift_bound bounds[3] = {
        {"lagrange-top", 0.16, 0.17, 2.8},
        {"lorentz-strong", 0.36, 0.19, 1.1},
        {"newtonian", 0.1, 0.11, 4.8},
    };
    for (int i = 0; i < 3; ++i) invariant_drift_linear(&bounds[i]);
}

/* Run a one-gyro adapter world for `steps` steps of h; returns the largest
 * joint drift seen [m]. */
static double run_one_world(one_world *w, int quick, double h, long steps)
{
    double max_drift = 0.0;
    double t = 0.0;
    emg_error err;
    for (long k = 0; k < steps; ++k) {
        assert_int_equal(emg_ode_apply(w->set, t, &err), EMG_OK);
        if (quick) assert_int_equal(dWorldQuickStep(w->world, h), 1);
        else assert_int_equal(dWorldStep(w->world, h), 1);
        t += h;
        emg_ode_reading r;
        assert_int_equal(emg_ode_read(w->set, w->idx, t, &r, &err), EMG_OK);
        max_drift = fmax(max_drift, r.joint_drift);
    }
    return max_drift;
}

/* The ball joint holds O: the body's point O stays near the anchor. With
 * the joint's ERP 0.2 the drift is second order in h (each step's position
 * error of the first-order integrator is O(h^2) and ERP removes a fixed
 * fraction of it per step). Stated bound over 10 s: drift <= 20 h^2 m/s^2
 * (2e-5 m at h = 1e-3; measured 9.7e-6 m on lagrange-top), and halving h
 * divides it by 4 (ratio in [3.4, 4.6]). */
static void test_joint_drift(void **u)
{
    (void)u;
    const char *names[3] = {"lagrange-top", "lorentz-strong", "newtonian"};
    for (int i = 0; i < 3; ++i) {
        emg_scene scene;
        memset(&scene, 0, sizeof scene);
        ode_test_load_scene(names[i], &scene);
        for (int quick = 0; quick < 2; ++quick) {
            double d[2], hs[2] = {1e-3, 5e-4};
            for (int k = 0; k < 2; ++k) {
                one_world w;
                one_world_make(&w, &scene.gyros[0], quick ? 20 : 0);
                d[k] = run_one_world(&w, quick, hs[k], lround(10.0 / hs[k]));
                one_world_free(&w);
                printf("%s %s joint drift over 10 s at h = %.17g: %.17g m (%.17g h^2)\n", names[i],
                       quick ? "quick" : "step", hs[k], d[k], d[k] / (hs[k] * hs[k]));
                EMG_ASSERT_IN(d[k], 0.0, 20.0 * hs[k] * hs[k]);
            }
            EMG_ASSERT_IN(d[0] / d[1], 3.4, 4.6);
        }
        emg_scene_free(&scene);
    }
}

/* Precession psi(t) (unwrapped) and axis of a run. */
static void truth_at(const emg_scene_gyro *g, double t_end, emg_state *out)
{
    emg_state s = g->state0;
    long n = lround(t_end / 1e-5);
    assert_int_equal(emg_rk4_integrate(&g->model, &s, 1e-5, n, NULL), EMG_OK);
    *out = s;
}

/* Gyroscopic mode off drops ODE's w x (I w) term: the fast top's precession
 * goes badly wrong. Documented here so nobody switches it off by accident
 * (emg_ode_attach refuses a body with it off; this test turns it off after
 * attaching, to show why). */
static void test_gyroscopic_mode_off_is_wrong(void **u)
{
    (void)u;
    emg_scene scene;
    memset(&scene, 0, sizeof scene);
    ode_test_load_scene("lagrange-top", &scene);
    const double h = 1e-3, t_end = 2.0;
    emg_state truth;
    truth_at(&scene.gyros[0], t_end, &truth);
    double axis_true[3], euler_true[3];
    ode_test_axis(&truth, axis_true);
    emg_euler_from_quat(truth.q, euler_true);
    double axis_err[2], psi_err[2];
    for (int off = 0; off < 2; ++off) {
        one_world w;
        one_world_make(&w, &scene.gyros[0], 0);
        if (off) dBodySetGyroscopicMode(w.body, 0);
        run_one_world(&w, 0, h, lround(t_end / h));
        emg_ode_reading r;
        assert_int_equal(emg_ode_read(w.set, w.idx, t_end, &r, NULL), EMG_OK);
        double a[3];
        ode_test_axis(&r.state, a);
        axis_err[off] = ode_test_dist3(a, axis_true);
        psi_err[off] = fabs(emg_angle_unwrap(euler_true[0], r.euler[0]) - euler_true[0]);
        printf("gyroscopic mode %s: psi(2 s) = %.17g rad (truth %.17g), axis error %.17g\n", off ? "off" : "on",
               r.euler[0], euler_true[0], axis_err[off]);
        one_world_free(&w);
    }
    /* on: first-order accurate (about 8.5 h, see test_ode_crossval); off: wrong by O(1) */
    EMG_ASSERT_IN(axis_err[0], 0.0, 15.0 * h);
    EMG_ASSERT_IN(psi_err[0], 0.0, 15.0 * h);
    /* measured (h = 1e-3, 2 s): on psi = 0.3171 rad against the truth 0.3266, axis error 0.0061;
     * off psi = 0.5055 rad (55 % too much precession), axis error 0.113 */
    if (!(axis_err[1] > 0.05 && axis_err[1] > 10.0 * axis_err[0]))
        fail_msg("gyroscopic mode off should give a badly wrong axis; error %.17g (on: %.17g)", axis_err[1],
                 axis_err[0]);
    if (!(psi_err[1] > 0.1 && psi_err[1] > 10.0 * psi_err[0]))
        fail_msg("gyroscopic mode off should give a wrong precession; psi error %.17g (on: %.17g)", psi_err[1],
                 psi_err[0]);
    emg_scene_free(&scene);
}

/* Max |q - q'| + |w - w'| between gyro i of a multi-gyro engine run and the
 * same gyro alone, over `steps` steps of h. */
static double multi_vs_alone(const char *engine, const emg_scene *scene, double h, long steps)
{
    const emg_engine *eng = emg_engine_find(engine);
    assert_non_null(eng);
    emg_error err;
    int n = scene->gyro_count;
    void *all = NULL;
    if (eng->create(scene, &all, &err) != EMG_OK) fail_msg("%s", err.message);
    void **alone = calloc((size_t)n, sizeof *alone);
    assert_non_null(alone);
    for (int i = 0; i < n; ++i) {
        emg_scene one = *scene;
        one.gyro_count = 1;
        one.gyros = &scene->gyros[i];
        if (eng->create(&one, &alone[i], &err) != EMG_OK) fail_msg("%s", err.message);
    }
    double worst = 0.0;
    for (long k = 0; k < steps; ++k) {
        assert_int_equal(eng->step(all, h, &err), EMG_OK);
        for (int i = 0; i < n; ++i) {
            assert_int_equal(eng->step(alone[i], h, &err), EMG_OK);
            emg_state a, b;
            assert_int_equal(eng->read(all, i, &a, &err), EMG_OK);
            assert_int_equal(eng->read(alone[i], 0, &b, &err), EMG_OK);
            double d = 0.0;
            for (int j = 0; j < 4; ++j) d = fmax(d, fabs(a.q[j] - b.q[j]));
            for (int j = 0; j < 3; ++j) d = fmax(d, fabs(a.w_body[j] - b.w_body[j]) / (1.0 + fabs(b.w_body[j])));
            worst = fmax(worst, d);
        }
    }
    for (int i = 0; i < n; ++i) eng->destroy(alone[i]);
    free(alone);
    eng->destroy(all);
    return worst;
}

/* Many gyros in one world evolve exactly as each alone: the shipped
 * many-gyros scene (4 different gyros) and 40 varied Lagrange tops. */
static void test_many_gyros_as_each_alone(void **u)
{
    (void)u;
    emg_scene scene;
    memset(&scene, 0, sizeof scene);
    ode_test_load_scene("many-gyros", &scene);
    emg_scene lag;
    memset(&lag, 0, sizeof lag);
    ode_test_load_scene("lagrange-top", &lag);
    /* 40 Lagrange tops side by side, each with its own spin and tilt */
    emg_scene crowd = lag;
    crowd.gyro_count = 40;
    crowd.gyros = calloc(40, sizeof *crowd.gyros);
    assert_non_null(crowd.gyros);
    for (int i = 0; i < 40; ++i) {
        emg_scene_gyro g = lag.gyros[0];
        double euler[3] = {0.1 * i, 0.3 + 0.02 * i, -0.05 * i}, w[3] = {0.01 * i, 0.5 - 0.01 * i, 10.0 + i};
        assert_int_equal(emg_state_from_euler(&g.state0, 0.0, euler, w, NULL), EMG_OK);
        g.fixed_point[0] = 1.5 * (i % 8);
        g.fixed_point[1] = 1.5 * (i / 8);
        crowd.gyros[i] = g;
    }
    const char *engines[2] = {"ode", "ode-quick"};
    for (int e = 0; e < 2; ++e) {
        double d1 = multi_vs_alone(engines[e], &scene, 1e-3, 1000);
        double d2 = multi_vs_alone(engines[e], &crowd, 1e-3, 500);
        printf("%s: many-gyros vs alone max diff %.17g, 40 tops vs alone %.17g\n", engines[e], d1, d2);
        /* dWorldStep solves each island (one body and its ball joint) by
         * itself: bit for bit. dWorldQuickStep's SOR visits the constraint
         * rows in an order shuffled with ODE's process-wide random
         * generator (dRandInt), so an island's sweep order depends on the
         * other islands' draws: the same answer up to the solver's
         * rounding (measured 1.6e-13 and 3.6e-13). */
        if (e == 0) {
            EMG_ASSERT_IN(d1, 0.0, 0.0);
            EMG_ASSERT_IN(d2, 0.0, 0.0);
        } else {
            EMG_ASSERT_IN(d1, 0.0, 1e-11);
            EMG_ASSERT_IN(d2, 0.0, 1e-11);
        }
    }
    free(crowd.gyros);
    emg_scene_free(&lag);
    emg_scene_free(&scene);
}

/* Gyros with different g in one world (weight as a force, world gravity
 * zero) evolve as each alone under the world's gravity. */
static void test_different_gravity(void **u)
{
    (void)u;
    emg_scene lag;
    memset(&lag, 0, sizeof lag);
    ode_test_load_scene("lagrange-top", &lag);
    emg_scene two = lag;
    emg_scene_gyro gyros[2] = {lag.gyros[0], lag.gyros[0]};
    emg_model_def d = lag.gyros[0].model.def;
    d.gravity = 3.71; /* a top on Mars next to one on Earth */
    assert_int_equal(emg_model_init(&gyros[1].model, &d, NULL), EMG_OK);
    gyros[1].fixed_point[0] = 2.0;
    two.gyro_count = 2;
    two.gyros = gyros;
    for (int e = 0; e < 2; ++e) {
        double diff = multi_vs_alone(e ? "ode-quick" : "ode", &two, 1e-3, 2000);
        printf("%s: two g in one world vs alone: %.17g\n", e ? "ode-quick" : "ode", diff);
        /* the same force, added in another order: rounding only (measured: 0 for dWorldStep,
         * 1.7e-13 for dWorldQuickStep, see test_many_gyros_as_each_alone) */
        EMG_ASSERT_IN(diff, 0.0, 1e-11);
    }
    emg_scene_free(&lag);
}

/* Reading back a body just built returns the state it was built from, in
 * the core's conventions (w_body = R^T w_world), with O on the anchor. */
static void test_read_back(void **u)
{
    (void)u;
    emg_scene scene;
    memset(&scene, 0, sizeof scene);
    ode_test_load_scene("newtonian", &scene);
    emg_scene_gyro g = scene.gyros[0];
    g.fixed_point[0] = 0.3;
    g.fixed_point[1] = -0.7;
    g.fixed_point[2] = 1.1;
    one_world w;
    one_world_make(&w, &g, 0);
    emg_ode_reading r;
    assert_int_equal(emg_ode_read(w.set, w.idx, 0.25, &r, NULL), EMG_OK);
    EMG_ASSERT_NEAR(r.state.t, 0.25, 0.0);
    for (int i = 0; i < 4; ++i) EMG_ASSERT_NEAR(r.state.q[i], g.state0.q[i], 1e-15);
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(r.state.w_body[i], g.state0.w_body[i], 1e-13);
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(r.euler[i], g.euler0[i], 1e-13);
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(r.point_o_world[i], g.fixed_point[i], 1e-15);
    EMG_ASSERT_NEAR(r.joint_drift, 0.0, 1e-15);
    emg_invariants inv;
    emg_invariants_eval(&g.model, &g.state0, &inv);
    EMG_ASSERT_NEAR(r.invariants.energy, inv.energy, 1e-12 * fabs(inv.energy));
    EMG_ASSERT_NEAR(r.invariants.p_psi, inv.p_psi, 1e-12 * fabs(inv.p_psi));
    /* the body itself: CM at O + R (0,0,z_G), inertia about the CM by parallel axes */
    dMass m;
    dBodyGetMass(w.body, &m);
    double zg = g.model.def.com_offset;
    EMG_ASSERT_NEAR(m.I[0], g.model.def.A - g.model.def.mass * zg * zg, 1e-15);
    EMG_ASSERT_NEAR(m.I[10], g.model.def.C, 1e-15);
    assert_true(dBodyGetGyroscopicMode(w.body) != 0);
    assert_int_equal(dJointGetType(w.joint), dJointTypeBall);
    EMG_ASSERT_NEAR(dJointGetBallParam(w.joint, dParamERP), 0.2, 0.0);
    EMG_ASSERT_NEAR(dJointGetBallParam(w.joint, dParamCFM), 1e-10, 0.0);
    one_world_free(&w);
    emg_scene_free(&scene);
}

/* Engine instances coexist with each other and with the test's own
 * dInitODE2: destroying one (its dCloseODE) leaves the other working, and
 * the survivor matches a fresh run step for step. Also the engines'
 * refusals. */
static void test_engine_instances(void **u)
{
    (void)u;
    emg_scene scene;
    memset(&scene, 0, sizeof scene);
    ode_test_load_scene("lorentz-strong", &scene);
    const emg_engine *eng = emg_engine_find("ode");
    assert_non_null(eng);
    emg_error err;
    void *a = NULL, *b = NULL, *c = NULL;
    assert_int_equal(eng->create(&scene, &a, &err), EMG_OK);
    assert_int_equal(eng->create(&scene, &b, &err), EMG_OK);
    for (int k = 0; k < 100; ++k) {
        assert_int_equal(eng->step(a, 1e-3, &err), EMG_OK);
        assert_int_equal(eng->step(b, 1e-3, &err), EMG_OK);
    }
    eng->destroy(a);
    assert_int_equal(eng->create(&scene, &c, &err), EMG_OK);
    for (int k = 0; k < 200; ++k) assert_int_equal(eng->step(c, 1e-3, &err), EMG_OK);
    for (int k = 0; k < 100; ++k) assert_int_equal(eng->step(b, 1e-3, &err), EMG_OK);
    emg_state sb, sc;
    assert_int_equal(eng->read(b, 0, &sb, &err), EMG_OK);
    assert_int_equal(eng->read(c, 0, &sc, &err), EMG_OK);
    for (int i = 0; i < 4; ++i) EMG_ASSERT_NEAR(sb.q[i], sc.q[i], 0.0);
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(sb.w_body[i], sc.w_body[i], 0.0);
    EMG_ASSERT_NEAR(sb.t, 0.2, 1e-12);
    emg_engine_stats st;
    eng->stats(b, &st);
    assert_int_equal(st.steps, 200);
    assert_int_equal(st.torque_evals, 200);
    assert_int_equal(eng->step(b, 0.0, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "h");
    assert_int_equal(eng->read(b, 1, &sb, &err), EMG_ERR_INVALID);
    eng->destroy(b);
    eng->destroy(c);
    eng->destroy(NULL);
    emg_scene empty = scene;
    empty.gyro_count = 0;
    void *d = (void *)&scene;
    assert_int_equal(eng->create(&empty, &d, &err), EMG_ERR_INVALID);
    assert_null(d);
    emg_scene_free(&scene);
}

/* ODE's implicit gyroscopic integration damps the fast nutation
 * numerically (like implicit Euler on an oscillator): on paper-fig3
 * (wz = 100 rad/s, nutation 130 rad/s in space) the transverse spin
 * |w_perp| (0.5 rad/s, almost all free nutation) decays as exp(-lambda t)
 * with lambda proportional to h, while RK4 keeps it (within 1 %).
 * Measured lambda over the first 0.5 s: 3.5 /s at h = 1e-3, 0.88 /s at
 * h = 2.5e-4 (lambda / h = 3.5e3 /s^2). Consequence: at the scene's dt =
 * 1e-3 ODE's error saturates at the nutation amplitude (about 4e-3 rad)
 * and halving h hardly changes it; ODE is first order on paper-fig3 only
 * for h below about 1e-4. */
static void test_nutation_damped(void **u)
{
    (void)u;
    emg_scene scene;
    memset(&scene, 0, sizeof scene);
    ode_test_load_scene("paper-fig3", &scene);
    const emg_scene_gyro *g = &scene.gyros[0];
    const double t_end = 0.5;
    double wp0 = hypot(g->state0.w_body[0], g->state0.w_body[1]);
    emg_state truth = g->state0;
    assert_int_equal(emg_rk4_integrate(&g->model, &truth, 1e-5, lround(t_end / 1e-5), NULL), EMG_OK);
    double wp_truth = hypot(truth.w_body[0], truth.w_body[1]);
    printf("paper-fig3 RK4: |w_perp| %.17g -> %.17g over %.3g s\n", wp0, wp_truth, t_end);
    EMG_ASSERT_IN(wp_truth / wp0, 0.99, 1.01);
    double hs[3] = {1e-3, 5e-4, 2.5e-4}, lambda[3];
    for (int i = 0; i < 3; ++i) {
        one_world w;
        one_world_make(&w, g, 0);
        run_one_world(&w, 0, hs[i], lround(t_end / hs[i]));
        emg_ode_reading r;
        assert_int_equal(emg_ode_read(w.set, w.idx, t_end, &r, NULL), EMG_OK);
        double wp = hypot(r.state.w_body[0], r.state.w_body[1]);
        lambda[i] = -log(wp / wp_truth) / t_end;
        printf("paper-fig3 ODE h=%.17g: |w_perp|(%.3g s) = %.17g, lambda = %.17g /s, lambda/h = %.17g\n", hs[i], t_end,
               wp, lambda[i], lambda[i] / hs[i]);
        EMG_ASSERT_IN(lambda[i] / hs[i], 2.5e3, 4.5e3);
        one_world_free(&w);
    }
    for (int i = 0; i < 2; ++i) EMG_ASSERT_IN(lambda[i] / lambda[i + 1], 1.7, 2.3);
    emg_scene_free(&scene);
}

/* Every shipped scene (the .json files in scenes/) builds and runs in both engines: 200
 * steps at the scene's dt, every gyro finite with a unit quaternion and
 * its symmetry axis within 0.01 rad of RK4's (measured: 7.5e-4 to 1.9e-3
 * on the one-gyro scenes, 3.3e-3 on many-gyros, whose fast top spins at
 * 60 rad/s). */
static void test_every_shipped_scene(void **u)
{
    (void)u;
    DIR *dir = opendir(EMGYRO_SCENES_DIR);
    assert_non_null(dir);
    struct dirent *de;
    int count = 0;
    const emg_engine *rk4 = emg_engine_find("rk4");
    assert_non_null(rk4);
    while ((de = readdir(dir)) != NULL) {
        size_t len = strlen(de->d_name);
        if (len < 6 || strcmp(de->d_name + len - 5, ".json") != 0) continue;
        char name[256];
        snprintf(name, sizeof name, "%.*s", (int)(len - 5), de->d_name);
        emg_scene scene;
        memset(&scene, 0, sizeof scene);
        ode_test_load_scene(name, &scene);
        ++count;
        for (int e = 0; e < 2; ++e) {
            const emg_engine *eng = emg_engine_find(e ? "ode-quick" : "ode");
            void *inst = NULL, *ref = NULL;
            emg_error err;
            if (eng->create(&scene, &inst, &err) != EMG_OK) fail_msg("%s on %s: %s", eng->name, name, err.message);
            assert_int_equal(rk4->create(&scene, &ref, &err), EMG_OK);
            for (int k = 0; k < 200; ++k) {
                if (eng->step(inst, scene.dt, &err) != EMG_OK) fail_msg("%s on %s: %s", eng->name, name, err.message);
                assert_int_equal(rk4->step(ref, scene.dt, &err), EMG_OK);
            }
            double worst = 0.0;
            for (int i = 0; i < scene.gyro_count; ++i) {
                emg_state s, r;
                assert_int_equal(eng->read(inst, i, &s, &err), EMG_OK);
                assert_int_equal(rk4->read(ref, i, &r, &err), EMG_OK);
                double qn = sqrt(s.q[0] * s.q[0] + s.q[1] * s.q[1] + s.q[2] * s.q[2] + s.q[3] * s.q[3]);
                EMG_ASSERT_NEAR(qn, 1.0, 1e-12);
                EMG_ASSERT_NEAR(s.t, r.t, 1e-12);
                double a[3], b[3];
                ode_test_axis(&s, a);
                ode_test_axis(&r, b);
                worst = fmax(worst, ode_test_dist3(a, b));
            }
            printf("%s %s: %d gyros, dt %.17g, axis error after 200 steps %.17g\n", name, eng->name, scene.gyro_count,
                   scene.dt, worst);
            EMG_ASSERT_IN(worst, 0.0, 0.01);
            eng->destroy(inst);
            rk4->destroy(ref);
        }
        emg_scene_free(&scene);
    }
    closedir(dir);
    printf("%d shipped scenes\n", count);
    assert_true(count >= 8);
}

int main(void)
{
    dInitODE2(0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_invariant_drift),
        cmocka_unit_test(test_joint_drift),
        cmocka_unit_test(test_gyroscopic_mode_off_is_wrong),
        cmocka_unit_test(test_many_gyros_as_each_alone),
        cmocka_unit_test(test_different_gravity),
        cmocka_unit_test(test_read_back),
        cmocka_unit_test(test_engine_instances),
        cmocka_unit_test(test_nutation_damped),
        cmocka_unit_test(test_every_shipped_scene),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    dCloseODE();
    return rc;
}
