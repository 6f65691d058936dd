/* The same scene in the three engines (ODE, Bullet, MuJoCo) agrees as h
 * falls, within the bounds of their orders: on lorentz-strong, newtonian
 * and damped (weight, Lorentz force, Newtonian couple and damping all
 * through the adapters), each engine's error against the core's RK4 with a
 * fine step stays below C h^p (its order p: 1 for ode, bullet,
 * mujoco-euler, mujoco-implicit, 2 for mujoco-rk4; C 1.5x the constant
 * measured), and the largest distance between any two engines' axes over
 * the run stays below the sum of their bounds and falls with h at least as
 * fast as the first-order bounds (ratio >= 1.75 per halving; measured
 * 1.83-1.97). Engines that
 * are not built (no ODE or Bullet) are left out.
 *
 * Measured (max axis error / h^p, h = 1e-3, 5e-4, 2.5e-4; 2 s):
 *   lorentz-strong ode 12.3 13.6 14.3, bullet 6.71 7.03 7.21, mujoco-euler 0.209 (all three),
 *                  mujoco-implicit 1.38 1.38 1.37, mujoco-rk4 2.08 (all three)
 *   newtonian      ode 7.24 7.48 7.60, bullet 2.47 2.48 2.48, mujoco-euler 1.47, mujoco-implicit 1.39,
 *                  mujoco-rk4 15.2
 *   damped         ode 7.99 8.62 8.97, bullet 3.14 3.19 3.22, mujoco-euler 0.93, mujoco-implicit 0.92,
 *                  mujoco-rk4 6.26
 */
#include "mj_fixture.h"

#define T_END 2.0
#define DT_SAMPLE 2e-3
#define N_ENGINES 5
#define N_H 3

static const char *const k_engines[N_ENGINES] = {"ode", "bullet", "mujoco-euler", "mujoco-implicit", "mujoco-rk4"};
static const double k_order[N_ENGINES] = {1, 1, 1, 1, 2};

typedef struct scene_case {
    const char *scene;
    double c_axis[N_ENGINES]; /* measured max axis error / h^p at h = 5e-4 */
} scene_case;

static const scene_case k_cases[] = {
    {"lorentz-strong", {13.57, 7.029, 0.2085, 1.376, 2.079}},
    {"newtonian", {7.475, 2.48, 1.465, 1.387, 15.2}},
    {"damped", {8.615, 3.192, 0.9305, 0.9215, 6.263}},
};

/* World axes of gyro 0 at the samples, n of them. */
static double *run_axes(const emg_engine *eng, const emg_scene *scene, double h, long n)
{
    double *axes = calloc((size_t)(3 * n), sizeof *axes);
    assert_non_null(axes);
    void *inst = NULL;
    emg_error err;
    if (eng->create(scene, &inst, &err) != EMG_OK) fail_msg("%s: %s", eng->name, err.message);
    long per = lround(DT_SAMPLE / h);
    double ez[3] = {0.0, 0.0, 1.0};
    for (long i = 0; i < n; ++i) {
        for (long k = 0; i > 0 && k < per; ++k)
            if (eng->step(inst, h, &err) != EMG_OK) fail_msg("%s: %s", eng->name, err.message);
        emg_state s;
        assert_int_equal(eng->read(inst, 0, &s, &err), EMG_OK);
        emg_quat_rotate(s.q, ez, axes + 3 * i);
    }
    eng->destroy(inst);
    return axes;
}

static double max_distance(const double *a, const double *b, long n)
{
    double worst = 0.0;
    for (long i = 0; i < n; ++i) {
        double d2 = 0.0;
        for (int k = 0; k < 3; ++k) d2 += (a[3 * i + k] - b[3 * i + k]) * (a[3 * i + k] - b[3 * i + k]);
        worst = fmax(worst, sqrt(d2));
    }
    return worst;
}

static void test_three_engines_agree(void **state)
{
    (void)state;
    for (size_t c = 0; c < sizeof k_cases / sizeof k_cases[0]; ++c) {
        emg_scene scene;
        mj_load_scene(k_cases[c].scene, &scene);
        mj_truth tr;
        mj_truth_make(&scene, T_END, DT_SAMPLE, 100, &tr);
        double *truth = calloc((size_t)(3 * tr.n), sizeof *truth), ez[3] = {0.0, 0.0, 1.0};
        assert_non_null(truth);
        for (long i = 0; i < tr.n; ++i) emg_quat_rotate(tr.s[i].q, ez, truth + 3 * i);
        double spread[N_H] = {0, 0, 0};
        for (int ih = 0; ih < N_H; ++ih) {
            double h = 1e-3 / (1 << ih);
            double *axes[N_ENGINES] = {NULL};
            double bound[N_ENGINES] = {0};
            for (int e = 0; e < N_ENGINES; ++e) {
                const emg_engine *eng = emg_engine_find(k_engines[e]);
                if (!eng) continue;
                axes[e] = run_axes(eng, &scene, h, tr.n);
                double err = max_distance(axes[e], truth, tr.n);
                printf("%-15s h %-8g %-16s axis error %.6e  err/h^p %.4g\n", scene.name, h, eng->name, err,
                       err / pow(h, k_order[e]));
                bound[e] = 1.5 * k_cases[c].c_axis[e] * pow(h, k_order[e]);
                if (k_cases[c].c_axis[e] > 0.0) EMG_ASSERT_IN(err, 0.0, bound[e]);
            }
            for (int a = 0; a < N_ENGINES; ++a)
                for (int b = a + 1; b < N_ENGINES; ++b) {
                    if (!axes[a] || !axes[b]) continue;
                    double d = max_distance(axes[a], axes[b], tr.n);
                    spread[ih] = fmax(spread[ih], d);
                    if (k_cases[c].c_axis[a] > 0.0 && k_cases[c].c_axis[b] > 0.0)
                        EMG_ASSERT_IN(d, 0.0, bound[a] + bound[b]);
                }
            for (int e = 0; e < N_ENGINES; ++e) free(axes[e]);
        }
        printf("%-15s largest distance between two engines: %.6e %.6e %.6e\n", scene.name, spread[0], spread[1],
               spread[2]);
        EMG_ASSERT_IN(spread[0] / spread[1], 1.75, 2.3);
        EMG_ASSERT_IN(spread[1] / spread[2], 1.75, 2.3);
        free(truth);
        mj_truth_free(&tr);
        emg_scene_free(&scene);
    }
}

/* A free charged gyro (free joint) in MuJoCo against the core's free rigid body (emg_free_rk4_integrate at
 * 1e-5 s, the truth): the charge (20 C at z = -0.3 m) is away from the centre of mass (z_G = 0.4 m) and from
 * O, in a tilted field, with weight and transverse damping, starting tilted at 15 rad/s of spin. Its Lorentz
 * force depends on the charge's velocity v_O + w x r and its torques act in the body's axes; mujoco-euler
 * converges to the truth at first order: the largest errors over 1 s (O's position, the axis, w_body) fall
 * by 1.8-2.3 per halving of h = 1e-3, 5e-4, 2.5e-4 s (measured 2.07-2.15) and stay below 1.5x the
 * constants measured (error / h at 5e-4 s: 2.195 m/s for O, 1.407 /s for the axis, 29.45 rad/s^2 for w_body). */
static void free_gyro_errors(double h, double errors[3])
{
    emg_model_def def = emg_model_def_default();
    def.A = 1.0;
    def.C = 1.3;
    def.mass = 1.0;
    def.com_offset = 0.4;
    def.gravity = 9.81;
    def.charge = 20.0;
    def.charge_offset = -0.3;
    def.field_world[0] = 0.4;
    def.field_world[2] = 1.0;
    def.I1 = 0.05;
    emg_model model;
    assert_int_equal(emg_model_init(&model, &def, NULL), EMG_OK);
    emg_mujoco_build_gyro g;
    memset(&g, 0, sizeof g);
    g.model = &model;
    const double e0[3] = {0.3, 0.8, -1.1}, w0[3] = {0.7, -0.4, 15.0};
    assert_int_equal(emg_state_from_euler(&g.state0, 0.0, e0, w0, NULL), EMG_OK);
    g.fixed_point_world[2] = 1.0;
    g.fixed = 0;
    emg_mujoco_build_def bd = emg_mujoco_build_def_default();
    bd.gyros = &g;
    bd.gyro_count = 1;
    bd.integrator = mjINT_EULER;
    bd.timestep = h;
    mjModel *m;
    mjData *d;
    int body;
    emg_error err;
    if (emg_mujoco_build(&bd, &m, &d, &body, &err) != EMG_OK) fail_msg("build: %s", err.message);
    emg_mujoco_gyros *set;
    assert_int_equal(emg_mujoco_gyros_create(m, d, &set, NULL), EMG_OK);
    emg_mujoco_attach_def ad = emg_mujoco_attach_def_default();
    ad.model = &model;
    ad.body_id = body;
    if (emg_mujoco_attach(set, &ad, NULL, &err) != EMG_OK) fail_msg("attach: %s", err.message);
    emg_free_state truth;
    const double rest[3] = {0.0, 0.0, 0.0};
    emg_free_state_from_state(&model, &g.state0, g.fixed_point_world, rest, &truth);
    const long per_sample = lround(0.05 / h), samples = 20;
    for (int k = 0; k < 3; ++k) errors[k] = 0.0;
    for (long i = 1; i <= samples; ++i) {
        for (long k = 0; k < per_sample; ++k) mj_step(m, d);
        if (emg_mujoco_check(set, &err) != EMG_OK) fail_msg("%s", err.message);
        assert_int_equal(emg_free_rk4_integrate(&model, &truth, 1e-5, 5000, NULL), EMG_OK);
        emg_mujoco_reading r;
        assert_int_equal(emg_mujoco_read(set, 0, &r, NULL), EMG_OK);
        double o_true[3];
        emg_state s_true;
        emg_free_state_split(&model, &truth, o_true, &s_true);
        double dx[3] = {r.point_o_world[0] - o_true[0], r.point_o_world[1] - o_true[1], r.point_o_world[2] - o_true[2]};
        mj_error e = mj_state_error(&r.state, &s_true);
        errors[0] = fmax(errors[0], emg_vec3_norm(dx));
        errors[1] = fmax(errors[1], e.axis);
        errors[2] = fmax(errors[2], e.w);
    }
    emg_mujoco_gyros_destroy(set);
    mj_deleteData(d);
    mj_deleteModel(m);
}

static void test_free_charged_gyro_against_the_core(void **unused)
{
    (void)unused;
    static const char *const names[3] = {"position of O [m]", "axis", "w_body [rad/s]"};
    const double measured[3] = {2.195, 1.407, 29.45}; /* max error / h at h = 5e-4 */
    double e[3][3];
    for (int ih = 0; ih < 3; ++ih) {
        double h = 1e-3 / (double)(1 << ih);
        free_gyro_errors(h, e[ih]);
        print_message("free charged gyro, mujoco-euler at h = %g: O %.4e m, axis %.4e, w_body %.4e rad/s (/h: %.4g "
                      "%.4g %.4g)\n",
                      h, e[ih][0], e[ih][1], e[ih][2], e[ih][0] / h, e[ih][1] / h, e[ih][2] / h);
    }
    for (int k = 0; k < 3; ++k) {
        print_message("%s: ratios %.3f %.3f\n", names[k], e[0][k] / e[1][k], e[1][k] / e[2][k]);
        EMG_ASSERT_IN(e[0][k] / e[1][k], 1.8, 2.3);
        EMG_ASSERT_IN(e[1][k] / e[2][k], 1.8, 2.3);
        for (int ih = 0; ih < 3; ++ih) EMG_ASSERT_IN(e[ih][k], 0.0, 1.5 * measured[k] * 1e-3 / (double)(1 << ih));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_three_engines_agree),
        cmocka_unit_test(test_free_charged_gyro_against_the_core),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
