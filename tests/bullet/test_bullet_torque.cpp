// One step, torque for torque: inside a real stepSimulation substep, the
// force and torque Bullet has accumulated on the gyro body, taken about the
// fixed point O, equal the core's torque about O (emg_torque_terms, an
// independent evaluation from the snapshot state) plus the weight, to 1e-12
// relative: each term alone and all together. The weight is Bullet's
// gravity: the accumulated force less the Lorentz force is m g exactly, and
// its torque about O is the core's weight torque. After the post-tick the
// accumulators are back to gravity alone, bit for bit.
#include "bullet_fixture.h"

namespace {

constexpr double k_h = 1e-3;

// A state-dependent perturbation [N m, body].
void perturb_fn(const emg_model *, const emg_state *s, double out[3], void *)
{
    out[0] += 0.1 * s->w_body[0] + 0.03;
    out[1] += -0.2 + 0.01 * s->w_body[2];
    out[2] += 0.05 * s->q[1];
}

enum Case { GRAVITY, NEWTONIAN, LORENTZ, DISSIPATIVE, PERTURB, ALL };

emg_model make_model(Case c)
{
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.3;
    d.mass = 1.2;
    d.com_offset = 0.3;
    d.gravity = (c == GRAVITY || c == ALL) ? 9.81 : 0.0;
    if (c == LORENTZ || c == ALL) {
        d.charge = 500;
        d.charge_offset = 0.25;
        d.field_world[0] = 0.2;
        d.field_world[1] = -0.1;
        d.field_world[2] = 1.0;
    }
    if (c == NEWTONIAN || c == ALL) {
        d.newtonian = EMG_NEWTONIAN_N;
        d.newtonian_N = 20;
        d.newtonian_dir_world[0] = 0.3;
        d.newtonian_dir_world[1] = -0.2;
        d.newtonian_dir_world[2] = -1;
    }
    if (c == DISSIPATIVE || c == ALL) {
        d.I1 = 0.05;
        d.I3 = 0.02;
        d.tau3 = 0.5;
    }
    if (c == PERTURB || c == ALL) d.perturb = perturb_fn;
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    return m;
}

// What the test's own tick callbacks capture inside the substep.
struct Snapshot {
    emg_bullet_gyros *set = nullptr;
    btRigidBody *body = nullptr;
    int pre_calls = 0, post_calls = 0;
    btVector3 force, torque;  // accumulated [N, N m about the centre of mass, world] after pre-tick
    btVector3 com, w_world;   // body pose and angular velocity at the substep's start
    btQuaternion rot;
    btVector3 force_after, torque_after;  // after post-tick
};

void pre_cb(btDynamicsWorld *world, btScalar dt)
{
    Snapshot *s = static_cast<Snapshot *>(world->getWorldUserInfo());
    emg_bullet_pre_tick(s->set, dt);
    s->pre_calls += 1;
    s->force = s->body->getTotalForce();
    s->torque = s->body->getTotalTorque();
    s->com = s->body->getCenterOfMassPosition();
    s->rot = s->body->getOrientation();
    s->w_world = s->body->getAngularVelocity();
}

void post_cb(btDynamicsWorld *world, btScalar dt)
{
    Snapshot *s = static_cast<Snapshot *>(world->getWorldUserInfo());
    emg_bullet_post_tick(s->set, dt);
    s->post_calls += 1;
    s->force_after = s->body->getTotalForce();
    s->torque_after = s->body->getTotalTorque();
}

double norm3(const double v[3]) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

void check_case(Case c, const char *label)
{
    const emg_model model = make_model(c);
    const double euler0[3] = {0.4, 0.9, -0.3};
    const double w0[3] = {0.7, -0.4, 15.0};
    emg_state s0;
    emg_error err;
    assert_int_equal(emg_state_from_euler(&s0, 0.0, euler0, w0, &err), EMG_OK);
    const double O[3] = {0.5, -0.25, 1.0};
    emg_bullet_gyros_def gd = emg_bullet_gyros_def_default();
    gd.install_callbacks = 0;
    TestGyro g(model, s0, O, &gd);
    Snapshot snap;
    snap.set = g.set;
    snap.body = g.built.body;
    g.tw.world.setInternalTickCallback(pre_cb, &snap, true);
    g.tw.world.setInternalTickCallback(post_cb, &snap, false);
    assert_int_equal(g.tw.world.stepSimulation(k_h, 1, k_h), 1);
    assert_int_equal(snap.pre_calls, 1);
    assert_int_equal(snap.post_calls, 1);

    // The snapshot state in the core's conventions, converted here.
    emg_state s;
    s.t = 0.0;
    s.q[0] = snap.rot.w();
    s.q[1] = snap.rot.x();
    s.q[2] = snap.rot.y();
    s.q[3] = snap.rot.z();
    double w_world[3] = {snap.w_world.x(), snap.w_world.y(), snap.w_world.z()};
    emg_quat_rotate_inv(s.q, w_world, s.w_body);
    // The state Bullet started the substep from is the one built.
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(s.w_body[i], s0.w_body[i], 1e-13);

    // The core's torque about O, weight excluded, in world axes.
    double tau_body[3], tau_world[3], weight_body[3], weight_world[3];
    emg_torque_terms(&model, &s, EMG_TERM_ALL & ~static_cast<unsigned>(EMG_TERM_GRAVITY), tau_body);
    emg_quat_rotate(s.q, tau_body, tau_world);
    emg_torque_gravity(&model, &s, weight_body);
    emg_quat_rotate(s.q, weight_body, weight_world);

    // Bullet's accumulators taken about O.
    const btVector3 r_g = snap.com - btVector3(O[0], O[1], O[2]);
    const btVector3 t_o = snap.torque + r_g.cross(snap.force);
    const btVector3 weight_force = btVector3(0, 0, -model.def.gravity) * model.def.mass;
    const btVector3 weight_torque = r_g.cross(weight_force);
    const double scale = std::fmax(norm3(tau_world), norm3(weight_world));
    double diff[3], wdiff[3];
    for (int i = 0; i < 3; ++i) {
        diff[i] = (t_o[i] - weight_torque[i]) - tau_world[i];
        wdiff[i] = weight_torque[i] - weight_world[i];
    }
    std::printf("%-12s |core torque about O| = %.17g, |weight torque| = %.17g, |Bullet - core| = %.3g, "
                "|weight - core weight| = %.3g\n",
                label, norm3(tau_world), norm3(weight_world), norm3(diff), norm3(wdiff));
    assert_true(scale > 0.1);  // the term is really there
    EMG_ASSERT_NEAR(norm3(diff), 0.0, 1e-12 * scale);
    EMG_ASSERT_NEAR(norm3(wdiff), 0.0, 1e-12 * std::fmax(norm3(weight_world), 1e-300));

    // Force: m g plus the Lorentz force Q (v_Q x B), v_Q = w x (x_Q - O).
    double v_q[3], f_l[3];
    const double rq_body[3] = {0, 0, model.def.charge_offset};
    double rq_world[3];
    emg_quat_rotate(s.q, rq_body, rq_world);
    emg_vec3_cross(w_world, rq_world, v_q);
    emg_lorentz_force_world(&model, v_q, f_l);
    double fdiff[3];
    for (int i = 0; i < 3; ++i) fdiff[i] = (snap.force[i] - weight_force[i]) - f_l[i];
    EMG_ASSERT_NEAR(norm3(fdiff), 0.0, 1e-12 * std::fmax(norm3(f_l) + model.def.mass * model.def.gravity, 1e-300));

    // After post-tick: gravity alone, exactly.
    for (int i = 0; i < 3; ++i) {
        assert_true(snap.force_after[i] == weight_force[i]);
        assert_true(snap.torque_after[i] == 0.0);
    }
    g.tw.world.setInternalTickCallback(nullptr, nullptr, true);
    g.tw.world.setInternalTickCallback(nullptr, nullptr, false);
}

void test_gravity_alone(void **) { check_case(GRAVITY, "gravity"); }
void test_newtonian_alone(void **) { check_case(NEWTONIAN, "newtonian"); }
void test_lorentz_alone(void **) { check_case(LORENTZ, "lorentz"); }
void test_dissipative_alone(void **) { check_case(DISSIPATIVE, "dissipative"); }
void test_perturb_alone(void **) { check_case(PERTURB, "perturb"); }
void test_all_terms(void **) { check_case(ALL, "all"); }

}  // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gravity_alone), cmocka_unit_test(test_newtonian_alone),
        cmocka_unit_test(test_lorentz_alone), cmocka_unit_test(test_dissipative_alone),
        cmocka_unit_test(test_perturb_alone), cmocka_unit_test(test_all_terms),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
