// Free bodies (attach with fixed = 0), against hand formulas and exact
// motions:
// - the Newtonian couple about the centre of mass uses the inertia about
//   it, N c x (I_cm c), torque for torque;
// - the Lorentz force Q (v_Q x B) acts at the charge with that point's
//   velocity v + w x r: the accumulated force and the torque about the
//   centre of mass r x F, component for component;
// - a charge at the centre of mass in a uniform field: the centre of mass
//   follows the exact cyclotron circle (radius m v / (Q B), frequency
//   Q B / m) with Bullet's first-order error, the order observed from the
//   error ratios of three steps;
// - free fall: Bullet's semi-implicit Euler gives v_z = -g t exactly;
// - build makes no constraint, the monitor refuses a free body, `fixed`
//   outside {0, 1} is refused.
#include <cstring>

#include "bullet_fixture.h"

namespace {

const double kRelTol = 1e-12;

emg_model free_model(unsigned terms)
{
    emg_model_def d = emg_model_def_default();
    d.A = 0.08;
    d.C = 0.1;
    d.mass = 1.5;
    d.com_offset = 0.1;
    d.gravity = 0;
    if (terms & EMG_TERM_NEWTONIAN) {
        d.newtonian = EMG_NEWTONIAN_N;
        d.newtonian_N = 3.0;
        d.newtonian_dir_world[0] = 0.3;
        d.newtonian_dir_world[1] = -0.2;
        d.newtonian_dir_world[2] = -0.9;
    }
    if (terms & EMG_TERM_LORENTZ) {
        d.charge = 0.7;
        d.charge_offset = 0.25;
        d.field_world[0] = 0.2;
        d.field_world[1] = 0.5;
        d.field_world[2] = 1.1;
    }
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, &d, &err) != EMG_OK) fail_msg("model: %s", err.message);
    return m;
}

emg_state general_state()
{
    emg_state s;
    emg_error err;
    const double euler[3] = {0.4, 0.9, -0.3}, w[3] = {1.5, -2.0, 30.0};
    if (emg_state_from_euler(&s, 0, euler, w, &err) != EMG_OK) fail_msg("%s", err.message);
    return s;
}

// A world with one free gyro of `m` at state s0, attached to a set whose
// callbacks the test drives (install_callbacks = 0).
struct FreeGyro {
    TestWorld tw;
    emg_bullet_gyros *set = nullptr;
    emg_bullet_built built{};
    int index = -1;
    FreeGyro(const emg_model &m, const emg_state &s0, int install_callbacks, double world_g) : tw(world_g)
    {
        emg_error err;
        emg_bullet_gyros_def gd = emg_bullet_gyros_def_default();
        gd.install_callbacks = install_callbacks;
        if (emg_bullet_gyros_create(&tw.world, &gd, &set, &err) != EMG_OK) fail_msg("create: %s", err.message);
        emg_bullet_build_def bd = emg_bullet_build_def_default();
        bd.model = &m;
        bd.state0 = s0;
        bd.fixed = 0;
        bd.fixed_point_world[2] = 1.0;
        if (emg_bullet_build_gyro(&tw.world, &bd, &built, &err) != EMG_OK) fail_msg("build: %s", err.message);
        emg_bullet_attach_def ad = emg_bullet_attach_def_default();
        ad.model = &m;
        ad.body = built.body;
        ad.fixed = 0;
        if (emg_bullet_attach(set, &ad, &index, &err) != EMG_OK) fail_msg("attach: %s: %s", err.field, err.message);
    }
    ~FreeGyro()
    {
        emg_bullet_gyros_destroy(set);
        emg_bullet_destroy_gyro(&tw.world, &built);
    }
};

void assert_rel3(const btVector3 &got, const double want[3], double scale, const char *what)
{
    for (int i = 0; i < 3; ++i)
        if (!(std::fabs(got[i] - want[i]) <= kRelTol * scale))
            fail_msg("%s[%d] = %.17g, want %.17g (scale %.3g)", what, i, got[i], want[i], scale);
}

void test_newtonian_couple_about_com(void **)
{
    const emg_model m = free_model(EMG_TERM_NEWTONIAN);
    const emg_state s0 = general_state();
    FreeGyro f(m, s0, 0, 0);
    assert_null(f.built.joint);
    assert_int_equal(f.built.body->getNumConstraintRefs(), 0);
    emg_bullet_pre_tick(f.set, 1e-3);
    // Hand formula: c = R^T d, I_cm = diag(A - m z_G^2, A - m z_G^2, C).
    double c[3], ic[3], tn_body[3], tn_world[3];
    emg_quat_rotate_inv(s0.q, m.newtonian_dir_world, c);
    const double a_cm = m.def.A - m.def.mass * m.def.com_offset * m.def.com_offset;
    ic[0] = a_cm * c[0];
    ic[1] = a_cm * c[1];
    ic[2] = m.def.C * c[2];
    emg_vec3_cross(c, ic, tn_body);
    for (double &x : tn_body) x *= m.N;
    emg_quat_rotate(s0.q, tn_body, tn_world);
    assert_rel3(f.built.body->getTotalTorque(), tn_world, emg_vec3_norm(tn_world), "newtonian torque");
    const double zero[3] = {0, 0, 0};
    assert_rel3(f.built.body->getTotalForce(), zero, 1, "force");
    // model_torque says the same (the couple the pre-tick adds).
    double mt[3];
    emg_error err;
    assert_int_equal(emg_bullet_model_torque(f.set, f.index, EMG_TERM_NEWTONIAN, mt, &err), EMG_OK);
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(mt[i], tn_body[i], kRelTol * emg_vec3_norm(tn_body));
    emg_bullet_post_tick(f.set, 1e-3);
}

void test_lorentz_at_the_charge(void **)
{
    const emg_model m = free_model(EMG_TERM_LORENTZ);
    const emg_state s0 = general_state();
    FreeGyro f(m, s0, 0, 0);
    // Give the centre of mass its own velocity too (a free body translates).
    const btVector3 v_com(0.3, -1.2, 0.8);
    f.built.body->setLinearVelocity(v_com);
    emg_bullet_pre_tick(f.set, 1e-3);
    double z[3], r[3], w_world[3], wxr[3], vq[3], vxb[3], force[3], torque[3];
    const double e_z[3] = {0, 0, 1};
    emg_quat_rotate(s0.q, e_z, z);
    emg_quat_rotate(s0.q, s0.w_body, w_world);
    for (int i = 0; i < 3; ++i) r[i] = (m.def.charge_offset - m.def.com_offset) * z[i];
    emg_vec3_cross(w_world, r, wxr);
    for (int i = 0; i < 3; ++i) vq[i] = v_com[i] + wxr[i];
    emg_vec3_cross(vq, m.field_world, vxb);
    for (int i = 0; i < 3; ++i) force[i] = m.def.charge * vxb[i];
    emg_vec3_cross(r, force, torque);
    assert_rel3(f.built.body->getTotalForce(), force, emg_vec3_norm(force), "lorentz force");
    assert_rel3(f.built.body->getTotalTorque(), torque, emg_vec3_norm(force) * 0.15, "lorentz torque");
    // The force does no work at the charge.
    EMG_ASSERT_NEAR(emg_vec3_dot(force, vq), 0.0, kRelTol * emg_vec3_norm(force) * emg_vec3_norm(vq));
    emg_bullet_post_tick(f.set, 1e-3);
    // The post-tick restored the accumulators.
    assert_true(f.built.body->getTotalForce().length() == 0);
}

// Largest distance over [0, T] of the centre of mass from the exact circle
// motion, at step h.
double cyclotron_error(double h)
{
    emg_model_def d = emg_model_def_default();
    d.A = 0.1;
    d.C = 0.08;
    d.mass = 2.0;
    d.com_offset = 0.1;
    d.gravity = 0;
    d.charge = 4.0;
    d.charge_offset = 0.1;   // at the centre of mass: no torque, a pure force
    d.field_world[2] = 0.5;  // omega = Q B / m = 1 rad/s
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    emg_state s0;
    const double euler[3] = {0, 0.3, 0}, w[3] = {0, 0, 0};
    if (emg_state_from_euler(&s0, 0, euler, w, &err) != EMG_OK) fail_msg("%s", err.message);
    FreeGyro f(m, s0, 1, 0);
    const btVector3 p0 = f.built.body->getCenterOfMassPosition();
    const double v0 = 0.5;  // m/s along x: radius m v / (Q B) = 0.5 m, centre at p0 + (0, -0.5, 0) for Q B > 0
    f.built.body->setLinearVelocity(btVector3(v0, 0, 0));
    const double omega = d.charge * d.field_world[2] / d.mass, radius = v0 / omega;
    const double t_end = 2.0;
    const long steps = std::lround(t_end / h);
    double worst = 0;
    for (long k = 1; k <= steps; ++k) {
        if (f.tw.world.stepSimulation(h, 1, h) != 1) fail_msg("not one substep");
        const double t = k * h;
        // x' = v0 cos(wt), y' = -v0 sin(wt) (F = Q v x B with B along +z turns +x towards -y).
        const btVector3 want = p0 + btVector3(radius * std::sin(omega * t), radius * (std::cos(omega * t) - 1), 0);
        const double e = (f.built.body->getCenterOfMassPosition() - want).length();
        if (e > worst) worst = e;
    }
    assert_int_equal(emg_bullet_status(f.set, &err), EMG_OK);
    return worst;
}

void test_cyclotron_first_order(void **)
{
    const double h[3] = {4e-3, 2e-3, 1e-3};
    double e[3];
    for (int i = 0; i < 3; ++i) e[i] = cyclotron_error(h[i]);
    const double p1 = std::log2(e[0] / e[1]), p2 = std::log2(e[1] / e[2]);
    std::printf("cyclotron: errors %.3e %.3e %.3e m, orders %.3f %.3f\n", e[0], e[1], e[2], p1, p2);
    EMG_ASSERT_IN(p1, 0.9, 1.1);
    EMG_ASSERT_IN(p2, 0.9, 1.1);
    assert_true(e[2] < 2e-3);  // and small: 1 ms steps over two seconds
}

void test_free_fall_velocity_exact(void **)
{
    emg_model_def d = emg_model_def_default();
    d.A = 0.05;
    d.C = 0.08;
    d.mass = 1.0;
    d.com_offset = 0.1;
    d.gravity = 9.81;
    emg_model m;
    emg_error err;
    assert_int_equal(emg_model_init(&m, &d, &err), EMG_OK);
    emg_state s0;
    const double euler[3] = {0, 0.2, 0}, w[3] = {0, 0, 50};
    assert_int_equal(emg_state_from_euler(&s0, 0, euler, w, &err), EMG_OK);
    FreeGyro f(m, s0, 1, 9.81);
    f.built.body->setLinearVelocity(btVector3(0, 0, 0));
    const double h = 1e-3;
    for (int k = 1; k <= 500; ++k) {
        f.tw.world.stepSimulation(h, 1, h);
        EMG_ASSERT_NEAR(f.built.body->getLinearVelocity().z(), -9.81 * k * h, 1e-12);
    }
    // The spin about the symmetry axis stays (no torque on a free body in uniform gravity).
    emg_bullet_reading r;
    assert_int_equal(emg_bullet_read(f.set, f.index, &r, &err), EMG_OK);
    EMG_ASSERT_NEAR(r.state.w_body[2], 50.0, 1e-9);
    assert_true(r.joint_drift == 0.0);
    assert_int_equal(emg_bullet_status(f.set, &err), EMG_OK);
}

void test_free_body_refusals(void **)
{
    const emg_model m = free_model(EMG_TERM_NEWTONIAN);
    FreeGyro f(m, general_state(), 1, 0);
    emg_error err;
    assert_int_equal(emg_bullet_monitor_start(f.set, f.index, 1.0, nullptr, &err), EMG_ERR_UNSUPPORTED);
    assert_string_equal(err.field, "fixed");
    emg_bullet_attach_def ad = emg_bullet_attach_def_default();
    ad.model = &m;
    ad.body = f.built.body;
    ad.fixed = 2;
    assert_int_equal(emg_bullet_detach(f.set, f.index, &err), EMG_OK);
    assert_int_equal(emg_bullet_attach(f.set, &ad, nullptr, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "fixed");
    // A free body is not held to a fixed point: attach with fixed = 1 at a
    // point the centre of mass is not above is refused.
    ad.fixed = 1;
    ad.fixed_point_world[0] = 5.0;
    assert_int_equal(emg_bullet_attach(f.set, &ad, nullptr, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "body.com");
    ad.fixed = 0;
    assert_int_equal(emg_bullet_attach(f.set, &ad, &f.index, &err), EMG_OK);
    emg_bullet_build_def bd = emg_bullet_build_def_default();
    bd.model = &m;
    bd.fixed = -1;
    emg_bullet_built built{};
    assert_int_equal(emg_bullet_build_gyro(&f.tw.world, &bd, &built, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "fixed");
}

}  // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_newtonian_couple_about_com), cmocka_unit_test(test_lorentz_at_the_charge),
        cmocka_unit_test(test_cyclotron_first_order),      cmocka_unit_test(test_free_fall_velocity_exact),
        cmocka_unit_test(test_free_body_refusals),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
