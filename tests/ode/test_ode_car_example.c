/* The example program scenes/examples/ode_car.c (ODE's demo_buggy car, its
 * front wheel on a hinge2 carrying a charge on the rim in a vertical field,
 * attached on the any-body path) against the truth it prints: before every
 * step the force emgyro added to the wheel (ODE's accumulators after
 * emg_ode_apply) equals Q (v x B) with v ODE's own
 * velocity of the charge's point (dBodyGetPointVel), and the couple its
 * moment about the wheel's centre, to 1e-12 of the largest; the force does
 * no work on its point (|F . v| <= 1e-12 |F| |v|). The car drives (more
 * than 1 m in 10 s); without emgyro it goes straight (|y| < 1e-9 m: the
 * car is symmetric), with it the Lorentz force on the wheel turns it aside
 * (|y| > 1e-2 m). A bad argument is refused with a non-zero exit.
 */
#define _POSIX_C_SOURCE 200809L /* popen, pclose */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "emg_test.h"

#ifndef EMG_ODE_CAR_EXE
#error "EMG_ODE_CAR_EXE must be defined by CMake (the example program's path)"
#endif

typedef struct car_output {
    double x[3], force_max, couple_max, force_error, couple_error, power_max;
    int rows;
} car_output;

/* Run the example with `args` and read its key=value lines; fails the test if it exits non-zero. */
static void run_car(const char *args, car_output *o)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "'%s' %s", EMG_ODE_CAR_EXE, args);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    o->x[0] = o->x[1] = o->x[2] = NAN;
    o->force_max = o->couple_max = o->force_error = o->couple_error = o->power_max = NAN;
    o->rows = 0;
    char line[1024];
    while (fgets(line, sizeof line, p)) {
        if (!strncmp(line, "row ", 4)) o->rows++;
        (void)sscanf(line, "chassis_final=%lf %lf %lf", &o->x[0], &o->x[1], &o->x[2]);
        (void)sscanf(line, "lorentz_force_max=%lf", &o->force_max);
        (void)sscanf(line, "lorentz_couple_max=%lf", &o->couple_max);
        (void)sscanf(line, "force_error_max=%lf", &o->force_error);
        (void)sscanf(line, "couple_error_max=%lf", &o->couple_error);
        (void)sscanf(line, "lorentz_power_max=%lf", &o->power_max);
    }
    int status = pclose(p);
    if (status != 0) fail_msg("%s exited with status %d", cmd, status);
}

static void test_example_reaches_its_truth(void **u)
{
    (void)u;
    car_output o, plain;
    run_car("", &o);
    printf("chassis at (%.6f, %.6f, %.6f) m; |F| <= %.4g N, |r x F| <= %.4g N m; errors %.3g N, %.3g N m; power %.3g\n",
           o.x[0], o.x[1], o.x[2], o.force_max, o.couple_max, o.force_error, o.couple_error, o.power_max);
    assert_int_equal(o.rows, 10);
    assert_true(o.force_max > 1e-2 && o.couple_max > 1e-3); /* the charge moves */
    assert_true(o.force_error <= 1e-12 * o.force_max);
    assert_true(o.couple_error <= 1e-12 * o.couple_max);
    assert_true(o.power_max <= 1e-12);
    assert_true(fabs(o.x[0]) > 1.0);
    run_car("--no-emgyro", &plain);
    printf("without emgyro: chassis at (%.6f, %.6g, %.6f) m\n", plain.x[0], plain.x[1], plain.x[2]);
    assert_true(fabs(plain.x[0]) > 1.0);
    assert_true(fabs(plain.x[1]) < 1e-9);
    assert_true(fabs(o.x[1]) > 1e-2);
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "'%s' --h -1 2>/dev/null", EMG_ODE_CAR_EXE);
    assert_int_not_equal(system(cmd), 0);
    snprintf(cmd, sizeof cmd, "'%s' --steps 2.5 2>/dev/null", EMG_ODE_CAR_EXE);
    assert_int_not_equal(system(cmd), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_example_reaches_its_truth),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
