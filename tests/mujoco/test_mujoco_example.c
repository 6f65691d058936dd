/* The example program scenes/examples/mujoco_tops.c runs with each of
 * MuJoCo's integrators: 3 charged tops spinning on a floor, one sliding
 * into another. Its total mechanical energy never rises above the start
 * by more than 1e-3 relative (the Lorentz force does no work; only
 * contacts dissipate), the tops keep spinning (|spin| at the end >= 90 %
 * of the start), two tops touch, and emgyro changes the motion (compared
 * with --no-emgyro). A bad argument is refused with a non-zero exit.
 */
#define _POSIX_C_SOURCE 200809L /* popen, pclose */
#include <stdlib.h>
#include <string.h>
#include "emg_test.h"
#include "tops_example.h"

#ifndef EMG_MUJOCO_TOPS_EXE
#error "EMG_MUJOCO_TOPS_EXE must be defined by CMake (the example program's path)"
#endif

/* Run the example with `args` and read what it printed. */
static void run_tops(const char *args, tops_output *o) { tops_example_run(EMG_MUJOCO_TOPS_EXE, args, o); }

static void test_example_runs(void **u)
{
    (void)u;
    const char *ints[] = {"euler", "implicit", "rk4"};
    for (int k = 0; k < 3; ++k) {
        char args[256];
        tops_output o, plain;
        snprintf(args, sizeof args, "--steps 3000 --h 1e-3 --integrator %s", ints[k]);
        run_tops(args, &o);
        printf("%s: energy initial %.17g max %.17g; contacts %ld; spins", ints[k], o.energy_initial, o.energy_max,
               o.top_top_contacts);
        for (int i = 0; i < 3; ++i) printf(" %.17g->%.17g", o.spin_initial[i], o.spin_final[i]);
        printf("\n");
        assert_int_equal(o.rows, 30);
        assert_true(isfinite(o.energy_initial) && o.energy_initial > 0.0);
        EMG_ASSERT_IN(o.energy_max, o.energy_initial, o.energy_initial * (1.0 + 1e-3));
        for (int i = 0; i < 3; ++i) {
            assert_true(fabs(o.spin_initial[i]) > 50.0);
            EMG_ASSERT_IN(o.spin_final[i] / o.spin_initial[i], 0.9, 1.1);
        }
        assert_true(o.top_top_contacts > 0);
        snprintf(args, sizeof args, "--steps 3000 --h 1e-3 --integrator %s --no-emgyro", ints[k]);
        run_tops(args, &plain);
        double diff = 0.0;
        for (int i = 0; i < 3; ++i) diff = fmax(diff, fabs(plain.spin_final[i] - o.spin_final[i]));
        printf("%s: final spin difference with and without emgyro: %.17g rad/s\n", ints[k], diff);
        assert_true(diff > 1e-6);
    }
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "'%s' --h -1 2>/dev/null", EMG_MUJOCO_TOPS_EXE);
    assert_int_not_equal(system(cmd), 0);
    snprintf(cmd, sizeof cmd, "'%s' --integrator verlet 2>/dev/null", EMG_MUJOCO_TOPS_EXE);
    assert_int_not_equal(system(cmd), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_example_runs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
