/* The example program scenes/examples/mujoco_gimbal.c (a gimbal gyroscope
 * in MJCF, its charged rotor attached by name, RK4) against the truth it
 * prints: over 1 s (about four nutation periods) theta's sampled range
 * reaches the exact oracle's bounds within 2e-6 rad (sampling at h =
 * 2.5e-4 s misses an extreme by at most theta'' h^2 / 8, about 1e-7 rad),
 * and the total mechanical energy stays at its start within 1e-9 relative
 * (the Lorentz force does no work). Without emgyro (--no-emgyro) the range
 * misses the charged oracle's bounds by more than 1e-5 rad: the example's
 * check sees the Lorentz term. A bad argument is refused with a non-zero
 * exit.
 */
#define _POSIX_C_SOURCE 200809L /* popen, pclose */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "emg_test.h"

#ifndef EMG_MUJOCO_GIMBAL_EXE
#error "EMG_MUJOCO_GIMBAL_EXE must be defined by CMake (the example program's path)"
#endif

typedef struct gimbal_output {
    double t_end, theta_min, theta_max, oracle_min, oracle_max, oracle_period, energy_initial, energy_dev;
} gimbal_output;

/* Run the example with `args` and read its key=value lines; fails the test if it exits non-zero. */
static void run_gimbal(const char *args, gimbal_output *o)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "'%s' %s", EMG_MUJOCO_GIMBAL_EXE, args);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    o->t_end = o->theta_min = o->theta_max = o->oracle_min = o->oracle_max = o->oracle_period = NAN;
    o->energy_initial = o->energy_dev = NAN;
    char line[1024];
    while (fgets(line, sizeof line, p)) {
        if (sscanf(line, "t_end=%lf", &o->t_end) == 1) continue;
        if (sscanf(line, "theta_min=%lf", &o->theta_min) == 1) continue;
        if (sscanf(line, "theta_max=%lf", &o->theta_max) == 1) continue;
        if (sscanf(line, "oracle_theta_min=%lf", &o->oracle_min) == 1) continue;
        if (sscanf(line, "oracle_theta_max=%lf", &o->oracle_max) == 1) continue;
        if (sscanf(line, "oracle_period=%lf", &o->oracle_period) == 1) continue;
        if (sscanf(line, "energy_initial=%lf", &o->energy_initial) == 1) continue;
        (void)sscanf(line, "energy_max_deviation=%lf", &o->energy_dev);
    }
    int status = pclose(p);
    if (status != 0) fail_msg("%s exited with status %d", cmd, status);
}

static void test_example_reaches_its_truth(void **u)
{
    (void)u;
    gimbal_output o, plain;
    run_gimbal("", &o);
    printf("theta [%.12f, %.12f], oracle [%.12f, %.12f], period %.6f s; energy %.12g J, max deviation %.3g J\n",
           o.theta_min, o.theta_max, o.oracle_min, o.oracle_max, o.oracle_period, o.energy_initial, o.energy_dev);
    EMG_ASSERT_NEAR(o.t_end, 1.0, 1e-12);
    assert_true(o.oracle_period > 0.0 && o.t_end > 3.0 * o.oracle_period);
    assert_true(o.oracle_max - o.oracle_min > 1e-2); /* a nutation to see */
    EMG_ASSERT_NEAR(o.theta_min, o.oracle_min, 2e-6);
    EMG_ASSERT_NEAR(o.theta_max, o.oracle_max, 2e-6);
    assert_true(isfinite(o.energy_initial) && o.energy_dev <= 1e-9 * fabs(o.energy_initial));
    run_gimbal("--no-emgyro", &plain);
    double miss = fmax(fabs(plain.theta_min - plain.oracle_min), fabs(plain.theta_max - plain.oracle_max));
    printf("without emgyro: theta [%.12f, %.12f], misses the charged oracle by %.3g rad\n", plain.theta_min,
           plain.theta_max, miss);
    assert_true(miss > 1e-5);
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "'%s' --h -1 2>/dev/null", EMG_MUJOCO_GIMBAL_EXE);
    assert_int_not_equal(system(cmd), 0);
    snprintf(cmd, sizeof cmd, "'%s' --integrator rk4 2>/dev/null", EMG_MUJOCO_GIMBAL_EXE);
    assert_int_not_equal(system(cmd), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_example_reaches_its_truth),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
