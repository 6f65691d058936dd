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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_three_engines_agree),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
