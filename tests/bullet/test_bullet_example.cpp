// The example program scenes/examples/bullet_tops.cpp runs (a floor, a box,
// a pivoted gyro and a free charged top spinning on the floor):
// - the total mechanical energy of the scene never rises above its start
//   (the Lorentz force does no work, the weight is conservative, contacts
//   and friction only dissipate; 1e-9 relative slack for rounding);
// - the pivoted gyro keeps its spin C w_z (no torque about its axis: the
//   invariant of the Lagrange top, to 1e-9 relative over 3000 steps);
// - the box rests on the floor (its centre 0.1 m up, within 1 mm);
// - emgyro changes the motion (the free top ends elsewhere without it);
// - the same with --accurate (both gyros in accurate mode), whose free top
//   ends elsewhere than plain Bullet's;
// - a bad argument is refused with a non-zero exit.
#include <cstdlib>
#include <cstring>
#include <string>

#include "bullet_fixture.h"

#ifndef EMG_BULLET_TOPS_EXE
#error "EMG_BULLET_TOPS_EXE must be defined by CMake (the example program's path)"
#endif

namespace {

struct TopsOutput {
    double energy_initial = NAN, energy_max = NAN, spin_initial[2] = {NAN, NAN}, spin_final[2] = {NAN, NAN};
    double top_final[3] = {NAN, NAN, NAN}, box_final_z = NAN;
    int rows = 0;
};

TopsOutput run_tops(const char *args)
{
    char cmd[2048];
    std::snprintf(cmd, sizeof cmd, "'%s' %s", EMG_BULLET_TOPS_EXE, args);
    FILE *p = popen(cmd, "r");
    if (!p) fail_msg("popen %s", cmd);
    TopsOutput o;
    char line[1024];
    while (std::fgets(line, sizeof line, p)) {
        int i;
        double v;
        if (!std::strncmp(line, "row ", 4)) o.rows++;
        else if (std::sscanf(line, "energy_initial=%lf", &v) == 1) o.energy_initial = v;
        else if (std::sscanf(line, "energy_max=%lf", &v) == 1) o.energy_max = v;
        else if (std::sscanf(line, "spin_initial%d=%lf", &i, &v) == 2 && i >= 0 && i < 2) o.spin_initial[i] = v;
        else if (std::sscanf(line, "spin_final%d=%lf", &i, &v) == 2 && i >= 0 && i < 2) o.spin_final[i] = v;
        else if (std::sscanf(line, "box_final_z=%lf", &v) == 1) o.box_final_z = v;
        else std::sscanf(line, "top_final=%lf,%lf,%lf", &o.top_final[0], &o.top_final[1], &o.top_final[2]);
    }
    const int status = pclose(p);
    if (status != 0) fail_msg("%s exited with status %d", cmd, status);
    return o;
}

void test_example_runs(void **)
{
    const TopsOutput o = run_tops("--steps 3000 --h 1e-3");
    std::printf("energy initial %.17g max %.17g; spins %.17g -> %.17g, %.17g -> %.17g; box z %.17g\n", o.energy_initial,
                o.energy_max, o.spin_initial[0], o.spin_final[0], o.spin_initial[1], o.spin_final[1], o.box_final_z);
    assert_int_equal(o.rows, 30);
    assert_true(std::isfinite(o.energy_initial) && o.energy_initial > 0);
    EMG_ASSERT_IN(o.energy_max, o.energy_initial, o.energy_initial * (1 + 1e-9));
    EMG_ASSERT_NEAR(o.spin_final[0], o.spin_initial[0], 1e-9 * std::fabs(o.spin_initial[0]));
    assert_true(std::fabs(o.spin_final[1]) > 1.0);  // the top still spins
    EMG_ASSERT_NEAR(o.box_final_z, 0.1, 1e-3);
    const TopsOutput plain = run_tops("--steps 3000 --h 1e-3 --no-emgyro");
    const double moved = dist3(o.top_final, plain.top_final);
    std::printf("free top's final position with and without emgyro differs by %.3e m\n", moved);
    assert_true(moved > 1e-6);
    // --accurate: the same checks, and the free top's motion is not plain Bullet's
    const TopsOutput acc = run_tops("--steps 3000 --h 1e-3 --accurate");
    assert_int_equal(acc.rows, 30);
    EMG_ASSERT_IN(acc.energy_max, acc.energy_initial, acc.energy_initial * (1 + 1e-9));
    EMG_ASSERT_NEAR(acc.spin_final[0], acc.spin_initial[0], 1e-9 * std::fabs(acc.spin_initial[0]));
    assert_true(std::fabs(acc.spin_final[1]) > 1.0);
    EMG_ASSERT_NEAR(acc.box_final_z, 0.1, 1e-3);
    const double moved_acc = dist3(acc.top_final, o.top_final);
    std::printf("free top's final position in accurate mode and without differs by %.3e m\n", moved_acc);
    assert_true(moved_acc > 1e-6);
    char cmd[2048];
    std::snprintf(cmd, sizeof cmd, "'%s' --h -1 2>/dev/null", EMG_BULLET_TOPS_EXE);
    assert_int_not_equal(std::system(cmd), 0);
}

}  // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_example_runs)};
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
