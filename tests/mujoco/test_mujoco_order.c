/* Observed order of MuJoCo's three integrators (engines mujoco-euler,
 * mujoco-implicit, mujoco-rk4) on lagrange-top, newtonian, lorentz-strong
 * and damped, against the core's RK4 with a fine step, from three step
 * sizes: order = log2(e(h) / e(h/2)) of the maximum over 2 s of the axis
 * error and of the w_body error (tests/mujoco/mj_fixture.h).
 *
 * What MuJoCo 2.2.2 does, and so what is asserted:
 * - Euler (semi-implicit) and implicit: first order.
 * - RK4: SECOND order on a ball joint, not fourth. mj_RungeKutta
 *   (engine_forward.c) forms each stage's position as
 *   qpos0 (+) h sum_j a_ij qvel_j with mj_integratePos, i.e. it adds up the
 *   stages' body-frame angular velocities as if they were derivatives of
 *   one set of coordinates and rotates qpos0 once by their sum. On the
 *   rotation group the derivative of those coordinates is
 *   w - [xi, w]/2 + ..., not w; the missing commutator term, xi x w with
 *   xi ~ t w, integrates to (h^3/12) w x w' per step, so the local error is
 *   O(h^3) whenever w changes direction (every nutating top): global
 *   order 2. The forces are evaluated at every stage (4 per step, counted
 *   below): a version that freezes them per step is first order and fails
 *   the same assertion (test_rk4_frozen_forces_fail).
 *
 * Each error must also stay below 1.5x the constant measured (err / h^p at
 * the middle step), so a change that makes an integrator less accurate
 * fails. The measured values are in the table and in docs/mujoco.md.
 */
#include "mj_fixture.h"
#include "emgyro/mujoco.h"

#define T_END 2.0
#define DT_SAMPLE 2e-3
#define TRUTH_SUBSTEPS 100

typedef struct order_case {
    const char *scene;
    const char *engine;
    double h0;          /* steps h0, h0/2, h0/4 */
    double order;       /* asserted order of both errors (within 0.12) */
    double c_axis, c_w; /* measured err / h^order at h0/2 (bound: 1.5x) */
} order_case;

static const order_case k_cases[] = {
    {"lagrange-top", "mujoco-euler", 1e-3, 1.0, 0.9775, 15.16},
    {"lagrange-top", "mujoco-implicit", 1e-3, 1.0, 0.9679, 14.7},
    {"lagrange-top", "mujoco-rk4", 2e-3, 2.0, 6.268, 1.651},
    {"newtonian", "mujoco-euler", 1e-3, 1.0, 1.465, 12.65},
    {"newtonian", "mujoco-implicit", 1e-3, 1.0, 1.387, 9.825},
    {"newtonian", "mujoco-rk4", 2e-3, 2.0, 15.2, 3.986},
    {"lorentz-strong", "mujoco-euler", 1e-3, 1.0, 0.2085, 3.405},
    {"lorentz-strong", "mujoco-implicit", 1e-3, 1.0, 1.376, 18.69},
    {"lorentz-strong", "mujoco-rk4", 2e-3, 2.0, 2.079, 0.3918},
    {"damped", "mujoco-euler", 1e-3, 1.0, 0.9305, 13.62},
    {"damped", "mujoco-implicit", 1e-3, 1.0, 0.9215, 13.43},
    {"damped", "mujoco-rk4", 2e-3, 2.0, 6.263, 1.571},
};

/* Errors at h0, h0/2, h0/4 of engine `eng` on `scene`, printed. */
static void measure(const emg_engine *eng, const emg_scene *scene, const mj_truth *tr, double h0, mj_error e[3],
                    mj_step_hook *hook, void *ctx)
{
    for (int i = 0; i < 3; ++i) e[i] = mj_engine_error_gyro(eng, scene, 0, tr, h0 / (1 << i), hook, ctx);
    printf("%-15s %-16s axis %.6e %.6e %.6e orders %.4f %.4f   w %.6e %.6e %.6e orders %.4f %.4f\n", scene->name,
           eng->name, e[0].axis, e[1].axis, e[2].axis, log2(e[0].axis / e[1].axis), log2(e[1].axis / e[2].axis), e[0].w,
           e[1].w, e[2].w, log2(e[0].w / e[1].w), log2(e[1].w / e[2].w));
}

/* 1 if both errors show `order` (within 0.12) at both halvings. */
static int shows_order(const mj_error e[3], double order)
{
    for (int i = 0; i < 2; ++i) {
        if (fabs(log2(e[i].axis / e[i + 1].axis) - order) > 0.12) return 0;
        if (fabs(log2(e[i].w / e[i + 1].w) - order) > 0.12) return 0;
    }
    return 1;
}

static void test_orders(void **state)
{
    (void)state;
    for (size_t c = 0; c < sizeof k_cases / sizeof k_cases[0]; ++c) {
        const order_case *oc = &k_cases[c];
        emg_scene scene;
        mj_load_scene(oc->scene, &scene);
        mj_truth tr;
        mj_truth_make(&scene, T_END, DT_SAMPLE, TRUTH_SUBSTEPS, &tr);
        mj_error e[3];
        measure(mj_engine(oc->engine), &scene, &tr, oc->h0, e, NULL, NULL);
        double h1 = oc->h0 / 2;
        printf("    constants at h = %g: axis %.4g w %.4g\n", h1, e[1].axis / pow(h1, oc->order),
               e[1].w / pow(h1, oc->order));
        if (!shows_order(e, oc->order))
            fail_msg("%s on %s: orders %.3f %.3f (axis), %.3f %.3f (w), expected %.0f", oc->engine, oc->scene,
                     log2(e[0].axis / e[1].axis), log2(e[1].axis / e[2].axis), log2(e[0].w / e[1].w),
                     log2(e[1].w / e[2].w), oc->order);
        if (oc->c_axis > 0.0)
            for (int i = 0; i < 3; ++i) {
                double h = oc->h0 / (1 << i);
                EMG_ASSERT_IN(e[i].axis, 0.0, 1.5 * oc->c_axis * pow(h, oc->order));
                EMG_ASSERT_IN(e[i].w, 0.0, 1.5 * oc->c_w * pow(h, oc->order));
            }
        mj_truth_free(&tr);
        emg_scene_free(&scene);
    }
}

/* ---- forces at every RK4 stage ------------------------------------------ */

/* A frozen variant of the emgyro dispatcher: the forces of the first
 * evaluation of each step (its start) are reused at the three other
 * stages. Installed over the dispatcher in mjcb_passive. */
static mjfGeneric g_dispatch;  /* the emgyro dispatcher */
static int g_fresh_needed = 1; /* set after each step: the next evaluation starts a step */
static mjtNum g_cache[64];

static void frozen_passive(const mjModel *m, mjData *d)
{
    assert_true(m->nv <= 64);
    if (g_fresh_needed) {
        mjtNum before[64];
        for (int i = 0; i < m->nv; ++i) before[i] = d->qfrc_passive[i];
        g_dispatch(m, d);
        for (int i = 0; i < m->nv; ++i) g_cache[i] = d->qfrc_passive[i] - before[i];
        g_fresh_needed = 0;
    } else {
        for (int i = 0; i < m->nv; ++i) d->qfrc_passive[i] += g_cache[i];
    }
}

static void after_step(void *instance, void *ctx)
{
    (void)instance;
    (void)ctx;
    g_fresh_needed = 1;
}

/* With the forces frozen per step, MuJoCo's RK4 loses its second order on
 * every scene whose forces go through the dispatcher (lagrange-top's
 * weight is MuJoCo's own gravity): the assertion of test_orders fails. */
static void test_rk4_frozen_forces_fail(void **state)
{
    (void)state;
    /* a set with no gyros keeps the dispatcher installed while the engines come and go */
    emg_mujoco_build_gyro bg;
    memset(&bg, 0, sizeof bg);
    emg_scene scene;
    mj_load_scene("lagrange-top", &scene);
    bg.model = &scene.gyros[0].model;
    bg.state0 = scene.gyros[0].state0;
    bg.fixed = 1;
    emg_mujoco_build_def bd = emg_mujoco_build_def_default();
    bd.gyros = &bg;
    bd.gyro_count = 1;
    mjModel *m = NULL;
    mjData *d = NULL;
    emg_mujoco_gyros *keep = NULL;
    assert_int_equal(emg_mujoco_build(&bd, &m, &d, NULL, NULL), EMG_OK);
    assert_int_equal(emg_mujoco_gyros_create(m, d, &keep, NULL), EMG_OK);
    emg_scene_free(&scene);
    g_dispatch = mjcb_passive;
    mjcb_passive = frozen_passive;
    const char *scenes[] = {"newtonian", "lorentz-strong", "damped"};
    mj_error e[3][3];
    for (int c = 0; c < 3; ++c) {
        mj_load_scene(scenes[c], &scene);
        mj_truth tr;
        mj_truth_make(&scene, T_END, DT_SAMPLE, TRUTH_SUBSTEPS, &tr);
        g_fresh_needed = 1;
        measure(mj_engine("mujoco-rk4"), &scene, &tr, 2e-3, e[c], after_step, NULL);
        mj_truth_free(&tr);
        emg_scene_free(&scene);
    }
    mjcb_passive = g_dispatch;
    emg_mujoco_gyros_destroy(keep);
    assert_null(mjcb_passive);
    mj_deleteData(d);
    mj_deleteModel(m);
    /* measured: w orders 0.997 0.998 (newtonian), 1.016 1.008 (lorentz-strong), 0.999 0.999 (damped) */
    for (int c = 0; c < 3; ++c) {
        assert_false(shows_order(e[c], 2.0));
        EMG_ASSERT_IN(log2(e[c][0].w / e[c][1].w), 0.9, 1.1);
        EMG_ASSERT_IN(log2(e[c][1].w / e[c][2].w), 0.9, 1.1);
    }
}

/* ---- the cause of the second order: w changing direction ---------------- */

/* The angle [rad] of the rotation from q_b to q_a, 2 atan2(|v|, |w|) of
 * q_b^* q_a (accurate near zero, where acos loses half the digits). */
static double rotation_angle(const double q_a[4], const double q_b[4])
{
    double conj_b[4] = {q_b[0], -q_b[1], -q_b[2], -q_b[3]}, r[4];
    emg_quat_mul(conj_b, q_a, r);
    return 2.0 * atan2(sqrt(r[1] * r[1] + r[2] * r[2] + r[3] * r[3]), fabs(r[0]));
}

/* A top standing upright (theta = 0) and spun down by a strong axial
 * damping and torque: w stays along the fixed axis (w x w' = 0), so the
 * commutator term MuJoCo's RK4 drops is zero, and its order is four. */
static void test_rk4_fourth_order_on_a_fixed_axis(void **state)
{
    (void)state;
    static const char json[] =
        "{\"name\": \"spin-down\", \"gravity\": 9.81, \"dt\": 4e-3, \"t_end\": 2.0, \"gyros\": [{"
        "\"A\": 1.0, \"C\": 1.3, \"mass\": 1.0, \"com_offset\": 0.4, \"euler\": [0.0, 0.0, 0.0],"
        "\"w_body\": [0.0, 0.0, 20.0], \"damping\": {\"I1\": 0.0, \"I3\": 2.0, \"tau3\": 5.0}}]}";
    emg_scene scene;
    emg_error err;
    assert_int_equal(emg_scene_load_string(json, sizeof json - 1, "spin-down", &scene, &err), EMG_OK);
    double e[3];
    for (int i = 0; i < 3; ++i) {
        double h = 8e-3 / (1 << i);
        long n = lround(T_END / h);
        const emg_engine *eng = mj_engine("mujoco-rk4");
        void *inst = NULL;
        assert_int_equal(eng->create(&scene, &inst, &err), EMG_OK);
        emg_state truth = scene.gyros[0].state0, s;
        e[i] = 0.0;
        for (long k = 1; k <= n; ++k) {
            assert_int_equal(eng->step(inst, h, &err), EMG_OK);
            assert_int_equal(emg_rk4_integrate(&scene.gyros[0].model, &truth, h / 50, 50, NULL), EMG_OK);
            assert_int_equal(eng->read(inst, 0, &s, &err), EMG_OK);
            e[i] = fmax(e[i], rotation_angle(s.q, truth.q));
        }
        eng->destroy(inst);
    }
    printf("fixed axis, mujoco-rk4: rotation error %.6e %.6e %.6e orders %.4f %.4f\n", e[0], e[1], e[2],
           log2(e[0] / e[1]), log2(e[1] / e[2]));
    EMG_ASSERT_IN(log2(e[0] / e[1]), 3.8, 4.2);
    EMG_ASSERT_IN(log2(e[1] / e[2]), 3.8, 4.2);
    emg_scene_free(&scene);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_orders),
        cmocka_unit_test(test_rk4_frozen_forces_fail),
        cmocka_unit_test(test_rk4_fourth_order_on_a_fixed_axis),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
