// The any-body path (emgyro/bullet_body.h) against hand-computed truth, in
// a Y-up world (gravity (0, -10, 0), Bullet's HelloWorld):
// - emg_bullet_body_def_from_body reads 1 / getInvMass, getLocalInertia and
//   getGravity;
// - the force and torque the set's pre-tick adds to the accumulators (read
//   in a pre-tick callback around emg_bullet_pre_tick) equal the Lorentz
//   force at the charge with the charge's true velocity v + w x r, its
//   moment about G, the Newtonian couple 3 lambda / R^3 n x I n with the
//   world inertia R diag(I) R^T, the dissipative couple -sum c_i (w . e_i)
//   e_i and the constant couple R tau, computed here from Bullet's basis
//   (to 1e-12 of their size), with the body's own damping on; the
//   post-tick puts back the program's own force exactly;
// - stepSimulation(4h, 4, h) gives the state of four stepSimulation(h, 1, h)
//   (forces once per internal substep, not piled up), to 1e-12.
#include "bullet_body_fixture.h"

namespace {

// The box's principal moments [kg m^2].
btVector3 box_inertia() { return btVector3(0.3, 0.5, 0.7); }
constexpr double k_mass = 2.0;

// What the callbacks saw in the last substep.
struct Seen {
    emg_bullet_gyros *set = nullptr;
    btRigidBody *body = nullptr;
    btVector3 added_force{0, 0, 0}, added_torque{0, 0, 0};
    btVector3 before_force{0, 0, 0}, after_restore_force{0, 0, 0}, after_restore_torque{0, 0, 0};
    btVector3 before_torque{0, 0, 0};
};

void pre_cb(btDynamicsWorld *world, btScalar dt)
{
    Seen *s = static_cast<Seen *>(world->getWorldUserInfo());
    s->before_force = s->body->getTotalForce();
    s->before_torque = s->body->getTotalTorque();
    emg_bullet_pre_tick(s->set, dt);
    s->added_force = s->body->getTotalForce() - s->before_force;
    s->added_torque = s->body->getTotalTorque() - s->before_torque;
}

void post_cb(btDynamicsWorld *world, btScalar dt)
{
    Seen *s = static_cast<Seen *>(world->getWorldUserInfo());
    emg_bullet_post_tick(s->set, dt);
    s->after_restore_force = s->body->getTotalForce();
    s->after_restore_torque = s->body->getTotalTorque();
}

// Every term: the charge, a Newtonian centre, damping, a constant couple.
emg_body_def full_def(const btRigidBody *rb)
{
    emg_body_def bd = emg_body_def_default();
    emg_error err;
    if (emg_bullet_body_def_from_body(rb, &bd, &err) != EMG_OK) fail_msg("def_from_body: %s", err.message);
    add_charge(&bd);
    bd.newtonian_lambda = 5.0;
    const double c[3] = {3, 4, -2}, damp[3] = {0.01, 0.02, 0.03}, tau[3] = {0.1, 0, -0.05};
    std::memcpy(bd.newtonian_centre_world, c, sizeof c);
    std::memcpy(bd.damping, damp, sizeof damp);
    std::memcpy(bd.torque_principal, tau, sizeof tau);
    return bd;
}

// The loads by hand from Bullet's state: force at G, couple about G (world).
void hand_loads(const btRigidBody *rb, const emg_body_def &bd, btVector3 &force, btVector3 &couple)
{
    const btMatrix3x3 &R = rb->getCenterOfMassTransform().getBasis();
    const btVector3 G = rb->getCenterOfMassTransform().getOrigin();
    const btVector3 v = rb->getLinearVelocity(), w = rb->getAngularVelocity();
    const btVector3 r = R * btVector3(bd.charge_body[0], bd.charge_body[1], bd.charge_body[2]);
    const btVector3 B(bd.field_world[0], bd.field_world[1], bd.field_world[2]);
    force = bd.charge * (v + w.cross(r)).cross(B);
    couple = r.cross(force);
    const btVector3 d = btVector3(bd.newtonian_centre_world[0], bd.newtonian_centre_world[1],
                                  bd.newtonian_centre_world[2]) -
        G;
    const double dist = d.length();
    const btVector3 n = d / dist;
    const btVector3 I = box_inertia();
    const btMatrix3x3 I_world = R * btMatrix3x3(I.x(), 0, 0, 0, I.y(), 0, 0, 0, I.z()) * R.transpose();
    couple += 3 * bd.newtonian_lambda / (dist * dist * dist) * n.cross(I_world * n);
    for (int i = 0; i < 3; ++i) {
        const btVector3 e = R.getColumn(i);
        couple += -bd.damping[i] * w.dot(e) * e + bd.torque_principal[i] * e;
    }
}

void assert_vec_near(const btVector3 &a, const btVector3 &b, double scale, const char *what)
{
    for (int i = 0; i < 3; ++i)
        if (!(std::fabs(a[i] - b[i]) <= 1e-12 * scale))
            fail_msg("%s[%d] = %.17g, by hand %.17g (off by %.3g, scale %.3g)", what, i, a[i], b[i],
                     std::fabs(a[i] - b[i]), scale);
}

void test_def_from_body(void **)
{
    YUpWorld yw;
    btRigidBody *rb = yw.add(k_mass, box_inertia(), btVector3(0, 0, 0), btVector3(0, 0, 0));
    emg_body_def bd = emg_body_def_default();
    bd.charge = 0.25;  // the user's fields stay
    emg_error err;
    assert_int_equal(emg_bullet_body_def_from_body(rb, &bd, &err), EMG_OK);
    EMG_ASSERT_NEAR(bd.mass, 2.0, 1e-15);
    EMG_ASSERT_NEAR(bd.principal_moments[0], 0.3, 1e-15);
    EMG_ASSERT_NEAR(bd.principal_moments[1], 0.5, 1e-15);
    EMG_ASSERT_NEAR(bd.principal_moments[2], 0.7, 1e-15);
    for (int i = 0; i < 9; ++i) EMG_ASSERT_NEAR(bd.principal_axes_body[i], i % 4 == 0 ? 1.0 : 0.0, 0);
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(bd.com_body[i], 0, 0);
    EMG_ASSERT_NEAR(bd.gravity_world[0], 0, 0);
    EMG_ASSERT_NEAR(bd.gravity_world[1], -10, 0);
    EMG_ASSERT_NEAR(bd.gravity_world[2], 0, 0);
    assert_int_equal(bd.engine_applies_weight, 1);
    EMG_ASSERT_NEAR(bd.charge, 0.25, 0);
}

// One substep: the accumulators gain the hand loads; the program's own force comes back.
void test_loads_one_substep(void **)
{
    YUpWorld yw;
    btRigidBody *rb = yw.add(k_mass, box_inertia(), btVector3(1.0, 0.5, -0.3), btVector3(2.0, -3.0, 4.0));
    rb->setDamping(0.1, 0.2);  // Bullet's own damping: applied by Bullet, nothing to refuse
    emg_bullet_gyros_def gdef = emg_bullet_gyros_def_default();
    gdef.install_callbacks = 0;
    emg_bullet_gyros *set = nullptr;
    emg_error err;
    assert_int_equal(emg_bullet_gyros_create(&yw.world, &gdef, &set, &err), EMG_OK);
    const emg_body_def bd = full_def(rb);
    assert_int_equal(attach_or_fail(set, rb, &bd), 0);
    assert_int_equal(emg_bullet_body_count(set), 1);
    Seen seen;
    seen.set = set;
    seen.body = rb;
    yw.world.setInternalTickCallback(pre_cb, &seen, true);
    yw.world.setInternalTickCallback(post_cb, &seen, false);
    for (int step = 0; step < 3; ++step) {
        btVector3 force, couple;
        hand_loads(rb, bd, force, couple);  // the state the next substep starts from
        const btVector3 own(1.0, 2.0, 3.0), own_torque(-0.5, 0.25, 0.125);
        rb->applyCentralForce(own);
        rb->applyTorque(own_torque);
        yw.world.stepSimulation(1e-3, 1, 1e-3);
        assert_vec_near(seen.added_force, force, force.length(), "force");
        assert_vec_near(seen.added_torque, couple, couple.length(), "torque");
        for (int i = 0; i < 3; ++i) {  // exactly what was there: gravity m g plus the program's own
            EMG_ASSERT_NEAR(seen.after_restore_force[i], seen.before_force[i], 0);
            EMG_ASSERT_NEAR(seen.after_restore_torque[i], seen.before_torque[i], 0);
        }
        EMG_ASSERT_NEAR(seen.before_force.y(), -10 * k_mass + 2.0, 1e-15);
    }
    assert_int_equal(emg_bullet_status(set, &err), EMG_OK);
    emg_bullet_gyros_destroy(set);
}

// The final state of `calls` stepSimulation(k h, k, h) calls in a fresh world.
void run_substeps(int calls, int k, double out[13])
{
    const double h = 1.0 / 1024;
    YUpWorld yw;
    btRigidBody *rb = yw.add(k_mass, box_inertia(), btVector3(1.0, 0.5, -0.3), btVector3(2.0, -3.0, 4.0));
    emg_bullet_gyros *set = nullptr;
    emg_error err;
    assert_int_equal(emg_bullet_gyros_create(&yw.world, nullptr, &set, &err), EMG_OK);
    const emg_body_def bd = full_def(rb);
    attach_or_fail(set, rb, &bd);
    for (int c = 0; c < calls; ++c) assert_int_equal(yw.world.stepSimulation(k * h, k, h), k);
    assert_int_equal(emg_bullet_status(set, &err), EMG_OK);
    const btTransform &tr = rb->getCenterOfMassTransform();
    const btQuaternion q = tr.getRotation();
    for (int i = 0; i < 3; ++i) {
        out[i] = tr.getOrigin()[i];
        out[3 + i] = rb->getLinearVelocity()[i];
        out[6 + i] = rb->getAngularVelocity()[i];
    }
    out[9] = q.w();
    out[10] = q.x();
    out[11] = q.y();
    out[12] = q.z();
    EMG_ASSERT_NEAR(emg_bullet_time(set), calls * k * h, 1e-12);
    emg_bullet_gyros_destroy(set);
}

void test_substeps_not_piled_up(void **)
{
    double four[13], one[13];
    run_substeps(50, 4, four);
    run_substeps(200, 1, one);
    for (int i = 0; i < 13; ++i) EMG_ASSERT_NEAR(four[i], one[i], 1e-12 * (1 + std::fabs(one[i])));
    // the loads matter: the uncharged box's linear velocity after 200 substeps is (1, 0.5 - 10 t, -0.3)
    const double t = 200.0 / 1024;
    const double vx_free = 1.0, vy_free = 0.5 - 10 * t;
    if (!(std::fabs(one[3] - vx_free) + std::fabs(one[4] - vy_free) > 1e-3))
        fail_msg("the loads did not change the velocity: (%.17g, %.17g)", one[3], one[4]);
}

}  // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_def_from_body),
        cmocka_unit_test(test_loads_one_substep),
        cmocka_unit_test(test_substeps_not_piled_up),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
