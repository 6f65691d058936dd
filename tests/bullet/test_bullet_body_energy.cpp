// Energy of a charged free box (asymmetric inertia (0.3, 0.5, 0.7) kg m^2,
// 2 kg, 0.5 C at (0.1, -0.2, 0.15) m from G) in a Y-up world (gravity
// (0, -10, 0)) and a uniform B, attached by emg_bullet_attach_body. The
// Lorentz force does no work (F . v_Q = 0 at the charge's true velocity),
// so E = m |v|^2 / 2 + w . I w / 2 - m g . x is conserved to Bullet's
// integrator's accuracy: first order, so the largest drift over 0.5 s
// falls about linearly with h (ratios in [1.6, 2.5] for h halved) and is
// small at the smallest h (<= 0.03 J at 0.5 ms). A pose without the origin's velocity (the
// charge's v_Q = w x r) does work: its drift does not fall.
#include "bullet_body_fixture.h"

namespace {

// The box's principal moments [kg m^2].
btVector3 box_inertia() { return btVector3(0.3, 0.5, 0.7); }
constexpr double k_mass = 2.0;

double energy(const btRigidBody *rb)
{
    const btMatrix3x3 &R = rb->getCenterOfMassTransform().getBasis();
    const btVector3 w_body = R.transpose() * rb->getAngularVelocity();
    const btVector3 v = rb->getLinearVelocity();
    const btVector3 I = box_inertia();
    const double rot = 0.5 *
        (I.x() * w_body.x() * w_body.x() + I.y() * w_body.y() * w_body.y() + I.z() * w_body.z() * w_body.z());
    return 0.5 * k_mass * v.length2() + rot + k_mass * 10 * rb->getCenterOfMassTransform().getOrigin().y();
}

// The largest |E - E0| [J] over 0.5 s at substep h.
double drift(double h)
{
    YUpWorld yw;
    btRigidBody *rb = yw.add(k_mass, box_inertia(), btVector3(1.0, 0.5, -0.3), btVector3(2.0, -3.0, 4.0));
    emg_bullet_gyros *set = nullptr;
    emg_error err;
    assert_int_equal(emg_bullet_gyros_create(&yw.world, nullptr, &set, &err), EMG_OK);
    emg_body_def bd = emg_body_def_default();
    assert_int_equal(emg_bullet_body_def_from_body(rb, &bd, &err), EMG_OK);
    add_charge(&bd);
    bd.charge = 4.0;  // strong: |Q B| ~ 9 N s/m against m = 2 kg
    attach_or_fail(set, rb, &bd);
    const double e0 = energy(rb);
    double worst = 0;
    const int n = static_cast<int>(std::lround(0.5 / h));
    for (int i = 0; i < n; ++i) {
        yw.world.stepSimulation(h, 1, h);
        worst = std::fmax(worst, std::fabs(energy(rb) - e0));
    }
    assert_int_equal(emg_bullet_status(set, &err), EMG_OK);
    emg_bullet_gyros_destroy(set);
    return worst;
}

void test_energy_drift_first_order(void **)
{
    const double d1 = drift(1.0 / 500), d2 = drift(1.0 / 1000), d3 = drift(1.0 / 2000);
    std::printf("energy drift: %.6g %.6g %.6g J at h = 2, 1, 0.5 ms (ratios %.4g %.4g)\n", d1, d2, d3, d1 / d2,
                d2 / d3);
    EMG_ASSERT_IN(d1 / d2, 1.6, 2.5);
    EMG_ASSERT_IN(d2 / d3, 1.6, 2.5);
    EMG_ASSERT_IN(d3, 0, 0.03);  // J: measured 0.022 of E ~ 33 J
}

}  // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_energy_drift_first_order),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
