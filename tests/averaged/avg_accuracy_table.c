/* Prints the averaged predictor's accuracy table (docs/averaged-accuracy.md):
 * the test cases at eps and eps/2 against RK4, and the shipped scenes
 * (those the predictor accepts) against RK4 at the scene's own step.
 * Usage: avg_accuracy_table [scenes-dir]  (default: the source tree's scenes/) */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "avg_cases.h"
#include "emgyro/scene.h"

#ifndef EMGYRO_SCENES_DIR
#define EMGYRO_SCENES_DIR "scenes"
#endif

static void scene_row(const char *dir, const char *name)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s.json", dir, name);
    emg_scene sc = {0};
    emg_error err;
    if (emg_scene_load_file(path, &sc, &err) != EMG_OK) {
        printf("| %s | not loaded: %s | | | | | |\n", name, err.message);
        return;
    }
    for (int g = 0; g < sc.gyro_count; ++g) {
        const emg_scene_gyro *gy = &sc.gyros[g];
        emg_avg avg;
        if (emg_avg_init(&avg, &gy->model, &gy->state0, sc.t_end, &err) != EMG_OK) {
            printf("| %s[%d] | refused (%s): %s | | | | | |\n", name, g, err.field, err.message);
            continue;
        }
        emg_state st = gy->state0;
        /* RK4 at a tenth of the scene's step: converged for these scenes */
        double h = sc.dt / 10.0;
        long steps = (long)llround(sc.t_end / h);
        double e_psi = 0, e_th = 0, e_w = 0, e_wp = 0, e_axis = 0;
        int ok = 1;
        for (long i = 1; i <= steps && ok; ++i) {
            if (emg_rk4_step(&gy->model, &st, h, &err) != EMG_OK) ok = 0;
            st.t = (double)i * h;
            emg_avg_deviation d;
            if (ok && emg_avg_deviation_eval(&avg, &st, &d, &err) != EMG_OK) ok = 0;
            if (!ok) break;
            emg_avg_sample p;
            emg_avg_eval(&avg, st.t, &p, NULL);
            e_psi = fmax(e_psi, fabs(d.d_psi));
            e_th = fmax(e_th, fabs(d.d_theta));
            e_w = fmax(e_w, fabs(d.d_w_norm_rel));
            e_wp = fmax(e_wp, hypot(st.w_body[0] - p.w_body[0], st.w_body[1] - p.w_body[1]) / fabs(p.w_body[2]));
            e_axis = fmax(e_axis, d.d_axis);
        }
        if (!ok) {
            printf("| %s[%d] | failed: %s | | | | | |\n", name, g, err.message);
            continue;
        }
        printf("| %s[%d] | %.3g | %.4g | %.3e | %.3e | %.3e | %.3e | %.3e |\n", name, g, avg.eps, sc.t_end, e_psi, e_th,
               e_axis, e_w, e_wp);
    }
    emg_scene_free(&sc);
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : EMGYRO_SCENES_DIR;
    int n;
    const avg_case *cs = avg_cases(&n);
    printf("### Orders: each case at eps, eps/2, eps/4 over [0, T/eps], RK4 (400 steps per fastest period) as "
           "truth\n\n");
    printf("| case | eps | horizon [s] | RK4 steps | max err psi [rad] | ratio | max err theta [rad] | ratio | "
           "max rel err abs(w) | ratio | max err w_perp / wz | ratio | max rel err wz |\n");
    printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int i = 0; i < n; ++i) {
        avg_errors e[3];
        emg_error err;
        int ok = 1;
        double f = 1.0;
        for (int k = 0; k < 3 && ok; ++k, f *= 0.5) ok = avg_case_run(&cs[i], f, 400, &e[k], &err) == EMG_OK;
        if (!ok) {
            printf("| %s | failed: %s |\n", cs[i].name, err.message);
            continue;
        }
        for (int k = 0; k < 3; ++k) {
            char r[4][32] = {"", "", "", ""};
            if (k > 0) {
                snprintf(r[0], sizeof r[0], "%.2f", e[k - 1].psi / e[k].psi);
                snprintf(r[1], sizeof r[1], "%.2f", e[k - 1].theta / e[k].theta);
                snprintf(r[2], sizeof r[2], "%.2f", e[k - 1].w_norm_rel / e[k].w_norm_rel);
                snprintf(r[3], sizeof r[3], "%.2f", e[k - 1].w_perp_rel / e[k].w_perp_rel);
            }
            printf("| %s | %.4g | %.4g | %ld | %.3e | %s | %.3e | %s | %.3e | %s | %.3e | %s | %.1e |\n",
                   k ? "" : cs[i].name, e[k].eps, e[k].horizon, e[k].steps, e[k].psi, r[0], e[k].theta, r[1],
                   e[k].w_norm_rel, r[2], e[k].w_perp_rel, r[3], e[k].wz_rel);
        }
    }
    printf("\n### Shipped scenes: the predictor against RK4 (step dt/10) over the scene's t_end\n\n");
    printf("| scene[gyro] | eps | t_end [s] | max err psi [rad] | max err theta [rad] | max err axis [rad] | "
           "max rel err abs(w) | max err w_perp / wz |\n");
    printf("|---|---|---|---|---|---|---|---|\n");
    const char *scenes[] = {"paper-fig3", "paper-fig4",     "lagrange-top",  "damped",
                            "newtonian",  "lorentz-strong", "resonance-3-2", "many-gyros"};
    for (size_t i = 0; i < sizeof scenes / sizeof scenes[0]; ++i) scene_row(dir, scenes[i]);
    return 0;
}
