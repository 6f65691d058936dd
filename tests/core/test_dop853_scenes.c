/* The DOP853 reference against RK4's refinement on every shipped scene:
 * RK4 at dt/2, dt/4, ... until halving the step changes the sampled states
 * by less than 1e-10 (the world symmetry axis as an angle, body w relative
 * to max(1, |w|): the measure of `emgyro compare`), then DOP853 at
 * rtol = atol = 1e-13 must agree with that RK4 run to 1e-10 at every
 * sample. paper-fig3 and paper-fig4 run over their first 30 s, not 300 s
 * (the RK4 refinement alone would take a minute there). */
#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include "emg_test.h"
#include "emgyro/emgyro.h"
#include "emgyro/scene.h"

#ifndef EMGYRO_SCENES_DIR
#error "EMGYRO_SCENES_DIR must name the scenes folder"
#endif

enum { MAX_SCENES = 64 };

static double state_change(const emg_state *a, const emg_state *b)
{
    double d = emg_axis_angle(a->q, b->q);
    double wn = fmax(1.0, emg_vec3_norm(b->w_body));
    for (int i = 0; i < 3; ++i) d = fmax(d, fabs(a->w_body[i] - b->w_body[i]) / wn);
    return d;
}

/* RK4 at step h sampled every `every` steps: out[0..n-1] (out[0] the start). */
static void rk4_samples(const emg_model *m, const emg_state *s0, double h, long every, long n, emg_state *out)
{
    emg_state s = *s0;
    out[0] = s;
    for (long i = 1; i < n; ++i) {
        emg_error err;
        if (emg_rk4_integrate(m, &s, h, every, &err) != EMG_OK) fail_msg("RK4: %s", err.message);
        s.t = (double)(i * every) * h; /* on the sample grid, no round-off drift */
        out[i] = s;
    }
}

static void check_scene(const char *path)
{
    emg_scene scene;
    emg_error err;
    if (emg_scene_load_file(path, &scene, &err) != EMG_OK) fail_msg("%s: %s", path, err.message);
    double t_end = scene.t_end;
    if (t_end > 30.0) t_end = 30.0;
    const long every0 = scene.output_every;
    const long n = (long)(t_end / (scene.dt * (double)every0) + 0.5) + 1;
    emg_state *prev = malloc((size_t)n * sizeof *prev), *cur = malloc((size_t)n * sizeof *cur);
    emg_state *dp = malloc((size_t)n * sizeof *dp);
    double *times = malloc((size_t)n * sizeof *times);
    assert_true(prev && cur && dp && times);
    for (int g = 0; g < scene.gyro_count; ++g) {
        const emg_model *m = &scene.gyros[g].model;
        const emg_state *s0 = &scene.gyros[g].state0;
        double change = INFINITY, h = scene.dt;
        long every = every0;
        int k = 0;
        rk4_samples(m, s0, h, every, n, prev);
        while (change >= 1e-10 && k < 12) {
            h *= 0.5;
            every *= 2;
            ++k;
            rk4_samples(m, s0, h, every, n, cur);
            change = 0.0;
            for (long i = 0; i < n; ++i) change = fmax(change, state_change(&prev[i], &cur[i]));
            emg_state *tmp = prev;
            prev = cur;
            cur = tmp;
        }
        if (!(change < 1e-10)) fail_msg("%s gyro %d: RK4 did not converge (change %.3g at h = %g)", path, g, change, h);
        for (long i = 0; i < n; ++i) times[i] = (double)(i * every0) * scene.dt;
        emg_dop853_options o = emg_dop853_options_default();
        o.rtol = o.atol = 1e-13;
        emg_dop853_stats st;
        if (emg_dop853_sample(m, s0, times, n, dp, &o, &st, &err) != EMG_OK)
            fail_msg("%s gyro %d: DOP853: %s", path, g, err.message);
        double worst = 0.0;
        for (long i = 0; i < n; ++i) worst = fmax(worst, state_change(&dp[i], &prev[i]));
        long rk4_steps = (long)(t_end / h + 0.5);
        print_message("%-22s gyro %d, %6.1f s: RK4 h = dt/2^%d (%ld steps, change %.2e); DOP853 %ld steps (+%ld "
                      "rejected, %ld evaluations, estimate %.1e): largest difference %.2e\n",
                      scene.name, g, t_end, k, rk4_steps, change, st.accepted, st.rejected, st.rhs_evals,
                      st.error_estimate, worst);
        if (!(worst <= 1e-10))
            fail_msg("%s gyro %d: DOP853 differs from converged RK4 by %.3g > 1e-10", path, g, worst);
    }
    free(prev);
    free(cur);
    free(dp);
    free(times);
    emg_scene_free(&scene);
}

static int by_name(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

static void test_every_shipped_scene(void **unused)
{
    (void)unused;
    DIR *dir = opendir(EMGYRO_SCENES_DIR);
    assert_non_null(dir);
    char *names[MAX_SCENES];
    int count = 0;
    struct dirent *e;
    while ((e = readdir(dir)) != NULL && count < MAX_SCENES) {
        size_t len = strlen(e->d_name);
        if (len > 5 && strcmp(e->d_name + len - 5, ".json") == 0) {
            size_t need = strlen(EMGYRO_SCENES_DIR) + len + 2;
            names[count] = malloc(need);
            assert_non_null(names[count]);
            snprintf(names[count], need, "%s/%s", EMGYRO_SCENES_DIR, e->d_name);
            ++count;
        }
    }
    closedir(dir);
    assert_true(count >= 8); /* the eight shipped scenes at least */
    qsort(names, (size_t)count, sizeof names[0], by_name);
    for (int i = 0; i < count; ++i) {
        check_scene(names[i]);
        free(names[i]);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_shipped_scene),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
