/* The example program scenes/examples/ode_tops.c runs, and ODE has the
 * libccd colliders that its top-top contacts need.
 * - The example (3 charged tops spinning on a floor, one sliding into
 *   another): its total mechanical energy never rises above the start (the
 *   Lorentz force does no work; only contacts dissipate; slack 1e-3
 *   relative for the integrator), the tops keep spinning (|spin| at the
 *   end >= 90 % of the start), two tops touch (cylinder-cylinder contact
 *   points > 0), and emgyro changes the motion (compared with --no-emgyro).
 * - Cylinder-cylinder contacts between overlapping geoms: ODE has no
 *   cylinder-cylinder collider of its own, only libccd's (dLIBCCD_CYL_CYL),
 *   so this fails if ODE was built without libccd. Box-cylinder (libccd's
 *   in Debian's build, else ODE's own) is checked too.
 */
#define _POSIX_C_SOURCE 200809L /* popen, pclose */
#include "emg_test.h"
#include "tops_example.h"
#include "ode_test_util.h"

#ifndef EMG_ODE_TOPS_EXE
#error "EMG_ODE_TOPS_EXE must be defined by CMake (the example program's path)"
#endif

/* Run the example with `args` and read what it printed. */
static void run_tops(const char *args, tops_output *o) { tops_example_run(EMG_ODE_TOPS_EXE, args, o); }

static void test_example_runs(void **u)
{
    (void)u;
    tops_output o, plain;
    run_tops("--steps 3000 --h 1e-3", &o);
    printf("energy initial %.17g max %.17g; contacts %ld; spins", o.energy_initial, o.energy_max, o.top_top_contacts);
    for (int i = 0; i < 3; ++i) printf(" %.17g->%.17g", o.spin_initial[i], o.spin_final[i]);
    printf("\n");
    assert_int_equal(o.rows, 30);
    assert_true(isfinite(o.energy_initial) && o.energy_initial > 0.0);
    EMG_ASSERT_IN(o.energy_max, o.energy_initial, o.energy_initial * (1.0 + 1e-3));
    for (int i = 0; i < 3; ++i) {
        assert_true(fabs(o.spin_initial[i]) > 50.0);
        EMG_ASSERT_IN(o.spin_final[i] / o.spin_initial[i], 0.9, 1.1);
    }
    if (!(o.top_top_contacts > 0))
        fail_msg("no contact points between two tops (cylinder-cylinder): %ld; does ODE have libccd?",
                 o.top_top_contacts);
    run_tops("--steps 3000 --h 1e-3 --no-emgyro", &plain);
    double diff = 0.0;
    for (int i = 0; i < 3; ++i) diff = fmax(diff, fabs(plain.spin_final[i] - o.spin_final[i]));
    printf("final spin difference with and without emgyro: %.17g rad/s\n", diff);
    assert_true(diff > 1e-6);
    /* bad arguments: a clear refusal, non-zero exit */
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "'%s' --h -1 2>/dev/null", EMG_ODE_TOPS_EXE);
    assert_int_not_equal(system(cmd), 0);
}

static void test_libccd_colliders(void **u)
{
    (void)u;
    dAllocateODEDataForThread(dAllocateMaskAll);
    dSpaceID space = dSimpleSpaceCreate(0);
    dGeomID c1 = dCreateCylinder(space, 0.05, 0.02), c2 = dCreateCylinder(space, 0.05, 0.02);
    dGeomSetPosition(c2, 0.09, 0.0, 0.005); /* rims overlap by 1 cm */
    dContactGeom cg[8];
    int n = dCollide(c1, c2, 8, cg, sizeof cg[0]);
    printf("cylinder-cylinder contacts: %d, depth %.17g\n", n, n > 0 ? (double)cg[0].depth : 0.0);
    if (n <= 0) fail_msg("ODE found no cylinder-cylinder contact between overlapping cylinders: it lacks libccd");
    EMG_ASSERT_IN(cg[0].depth, 1e-4, 0.02);
    dGeomID box = dCreateBox(space, 0.1, 0.1, 0.1);
    dGeomSetPosition(box, 0.0, 0.0, 0.055); /* 5 mm into the cylinder's top face */
    n = dCollide(box, c1, 8, cg, sizeof cg[0]);
    printf("box-cylinder contacts: %d\n", n);
    if (n <= 0) fail_msg("ODE found no box-cylinder contact: it lacks libccd");
    /* separated: no contact */
    dGeomSetPosition(c2, 0.2, 0.0, 0.0);
    assert_int_equal(dCollide(c1, c2, 8, cg, sizeof cg[0]), 0);
    dSpaceDestroy(space);
}

int main(void)
{
    dInitODE2(0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_example_runs),
        cmocka_unit_test(test_libccd_colliders),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    dCloseODE();
    return rc;
}
