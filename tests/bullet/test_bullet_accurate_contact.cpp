// The Bullet accurate mode with contacts.
// (3) A pivoted spinning gyro whose tip sphere strikes a free box on a
//     frictionless floor: the box's velocity after the strike converges as h
//     falls to the same limit as plain Bullet's, the difference from plain
//     Bullet is at most first order in h, and the energy of the whole scene
//     never rises above its start by more than the allowance stated below.
// (4) A free charged top spinning on its tip on a floor with friction.
#include <memory>

#include "bullet_fixture.h"

namespace {

// A floor (static plane z = 0), a gyro whose collision shape is a tip sphere
// on its axis, and for the strike a box.
struct ContactScene {
    TestWorld tw{9.81};
    btStaticPlaneShape floor_shape{btVector3(0, 0, 1), 0};
    std::unique_ptr<btRigidBody> floor;
    btSphereShape tip_sphere{0.05};
    btCompoundShape tip_shape;
    btBoxShape box_shape{btVector3(0.1, 0.1, 0.1)};
    std::unique_ptr<btRigidBody> box;
    emg_model model{};
    emg_bullet_built built{};
    emg_bullet_gyros *set = nullptr;
    int index = -1;

    ContactScene()
    {
        floor.reset(new btRigidBody(0, nullptr, &floor_shape));
        tw.world.addRigidBody(floor.get());
    }
    ~ContactScene()
    {
        emg_bullet_gyros_destroy(set);
        emg_bullet_destroy_gyro(&tw.world, &built);
        if (box) tw.world.removeRigidBody(box.get());
        tw.world.removeRigidBody(floor.get());
    }
    ContactScene(const ContactScene &) = delete;
    ContactScene &operator=(const ContactScene &) = delete;

    // Build and attach the gyro with its tip sphere of `radius` at `tip_from_com` on body z.
    void add_gyro(const emg_state &s0, const double O[3], int fixed, double radius, double tip_from_com,
                  double friction, bool accurate)
    {
        emg_bullet_build_def bd = emg_bullet_build_def_default();
        bd.model = &model;
        bd.state0 = s0;
        std::memcpy(bd.fixed_point_world, O, 3 * sizeof(double));
        bd.fixed = fixed;
        bd.collision_group = 1;
        bd.collision_mask = -1;
        emg_error err;
        if (emg_bullet_build_gyro(&tw.world, &bd, &built, &err) != EMG_OK) fail_msg("build: %s", err.message);
        tip_sphere.setUnscaledRadius(radius);
        tip_shape.addChildShape(btTransform(btQuaternion::getIdentity(), btVector3(0, 0, tip_from_com)), &tip_sphere);
        tw.world.removeRigidBody(built.body);
        built.body->setCollisionShape(&tip_shape);
        built.body->setFriction(friction);
        tw.world.addRigidBody(built.body, 1, -1);
        if (emg_bullet_gyros_create(&tw.world, nullptr, &set, &err) != EMG_OK) fail_msg("%s", err.message);
        emg_bullet_attach_def ad = emg_bullet_attach_def_default();
        ad.model = &model;
        ad.body = built.body;
        ad.fixed = fixed;
        std::memcpy(ad.fixed_point_world, O, 3 * sizeof(double));
        if (emg_bullet_attach(set, &ad, &index, &err) != EMG_OK) fail_msg("attach: %s", err.message);
        if (accurate && emg_bullet_accurate_enable(set, index, nullptr, &err) != EMG_OK)
            fail_msg("enable: %s: %s", err.field, err.message);
    }

    void step(double h)
    {
        if (tw.world.stepSimulation(h, 1, h) != 1) fail_msg("stepSimulation took no substep");
        emg_error err;
        if (emg_bullet_status(set, &err) != EMG_OK) fail_msg("%s: %s", err.field, err.message);
    }
};

// Kinetic + potential energy [J] of a body (g = 9.81 along -Z).
double body_energy(const btRigidBody *b)
{
    const double m = 1.0 / b->getInvMass();
    const btMatrix3x3 &R = b->getCenterOfMassTransform().getBasis();
    const btVector3 wb = R.transpose() * b->getAngularVelocity();
    const btVector3 inv_i = b->getInvInertiaDiagLocal();
    double rot = 0;
    for (int k = 0; k < 3; ++k) rot += wb[k] * wb[k] / inv_i[k];
    return 0.5 * m * b->getLinearVelocity().length2() + 0.5 * rot + m * 9.81 * b->getCenterOfMassPosition().z();
}

// Pivot at O = (0, 0, 0.35); the gyro (A = 0.2, C = 0.15 kg m^2 about O,
// m = 0.5 kg, z_G = 0.3 m) with its axis 2 rad from the vertical (pointing
// down), spinning at 15 rad/s, a sphere of radius 0.05 m at 0.5 m along its
// axis; a 0.2 m cube of 1 kg on a frictionless floor in the sphere's
// precession path, struck at about t = 0.3 s (the scene of the ODE test).
void strike_build(ContactScene &s, bool accurate)
{
    emg_model_def d = emg_model_def_default();
    d.A = 0.2;
    d.C = 0.15;
    d.mass = 0.5;
    d.com_offset = 0.3;
    d.gravity = 9.81;
    emg_error err;
    if (emg_model_init(&s.model, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    emg_state s0;
    const double e0[3] = {0.0, 2.0, 0.0}, w0[3] = {0.0, 0.0, 15.0};
    emg_state_from_euler(&s0, 0.0, e0, w0, nullptr);
    const double O[3] = {0, 0, 0.35};
    s.add_gyro(s0, O, 1, 0.05, 0.5 - d.com_offset, 0.0, accurate);
    btVector3 inertia;
    s.box_shape.calculateLocalInertia(1.0, inertia);
    s.box.reset(new btRigidBody(1.0, nullptr, &s.box_shape, inertia));
    s.box->setWorldTransform(btTransform(btQuaternion::getIdentity(), btVector3(0.30, -0.43, 0.1)));
    s.box->setFriction(0.0);
    s.box->forceActivationState(DISABLE_DEACTIVATION);
    s.tw.world.addRigidBody(s.box.get());
    s.floor->setFriction(0.0);
}

struct StrikeResult {
    double v[2] = {0, 0};         // m/s: the box's horizontal velocity at t = 1 s
    double energy_rise = -1e300;  // J: largest total energy above the start
    double box_energy = 0;        // J: the box's kinetic energy at the end
};

StrikeResult strike_run(bool accurate, double h)
{
    ContactScene s;
    strike_build(s, accurate);
    const double e0 = body_energy(s.built.body) + body_energy(s.box.get());
    StrikeResult r;
    const long steps = std::lround(1.0 / h);
    for (long k = 0; k < steps; ++k) {
        s.step(h);
        r.energy_rise = std::fmax(r.energy_rise, body_energy(s.built.body) + body_energy(s.box.get()) - e0);
    }
    const btVector3 &v = s.box->getLinearVelocity();
    r.v[0] = v.x();
    r.v[1] = v.y();
    r.box_energy = 0.5 * (r.v[0] * r.v[0] + r.v[1] * r.v[1]);
    return r;
}

double dist2(const double a[2], const double b[2]) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

void top_run(bool accurate, double h, double *tmin, double *tmax, double *off_floor = nullptr);

// (3) The strike at h = 1/120, 1/240, 1/480 s, against plain Bullet at
// 1/3840 s as the limit. Bullet's own contact handling has a floor of its
// own: plain Bullet's box velocity at 1/960, 1/1920, 1/3840 and 1/7680 s
// varies by up to 3e-4 m/s (measured), so the limits agree to that.
void test_strike_converges_to_plain_bullets_limit(void **)
{
    StrikeResult plain[3], acc[3];
    double h[3], e_plain[3], e_acc[3];
    const StrikeResult limit = strike_run(false, 1.0 / 3840);
    const StrikeResult acc_fine = strike_run(true, 1.0 / 3840);
    for (int k = 0; k < 3; ++k) {
        h[k] = 1.0 / (120.0 * (1 << k));
        plain[k] = strike_run(false, h[k]);
        acc[k] = strike_run(true, h[k]);
        e_plain[k] = dist2(plain[k].v, limit.v);
        e_acc[k] = dist2(acc[k].v, limit.v);
        print_message("h = 1/%d s: box v plain (%.9f, %.9f), accurate (%.9f, %.9f) m/s, from the limit %.3e, %.3e; "
                      "energy rise plain %.3e, accurate %.3e J (box energy %.3e J)\n",
                      120 << k, plain[k].v[0], plain[k].v[1], acc[k].v[0], acc[k].v[1], e_plain[k], e_acc[k],
                      plain[k].energy_rise, acc[k].energy_rise, acc[k].box_energy);
    }
    print_message("limit (plain, 1/3840 s): (%.9f, %.9f) m/s; accurate there (%.9f, %.9f)\n", limit.v[0], limit.v[1],
                  acc_fine.v[0], acc_fine.v[1]);
    // the strike happened: the box moves at about 0.37 m/s
    assert_true(acc[2].v[0] > 0.3 && plain[2].v[0] > 0.3);
    // both converge to the limit as h falls
    for (int k = 1; k < 3; ++k) {
        assert_true(e_acc[k] < 0.75 * e_acc[k - 1]);
        assert_true(e_plain[k] < 0.75 * e_plain[k - 1]);
    }
    // the same limit, to Bullet's own floor
    assert_true(dist2(acc_fine.v, limit.v) <= 5e-4);
    // the difference from plain Bullet at most first order in h: d(h) / h does not grow as h falls
    double d[3];
    for (int k = 0; k < 3; ++k) d[k] = dist2(acc[k].v, plain[k].v);
    print_message("accurate - plain: %.3e, %.3e, %.3e m/s (d/h %.3f, %.3f, %.3f)\n", d[0], d[1], d[2], d[0] / h[0],
                  d[1] / h[1], d[2] / h[2]);
    assert_true(d[2] < 0.5 * d[0]);
    assert_true(d[1] / h[1] <= 1.1 * d[0] / h[0]);
    assert_true(d[2] / h[2] <= 1.1 * d[0] / h[0]);
    // energy: the accurate scene's total never rises above its start by more
    // than 1 % of the kinetic energy the box receives (the contacts' position
    // correction; measured at most 5e-4 of it). Plain Bullet's rises by its
    // gyro's own first-order integration, 2 % of it (measured), which the
    // accurate mode removes.
    for (int k = 0; k < 3; ++k) assert_true(acc[k].energy_rise <= 0.01 * acc[k].box_energy);
    assert_true(plain[0].energy_rise > 0.01 * plain[0].box_energy);
}

// A free charged top: a disc (m = 0.2 kg, A_cm = 1.5e-4, C = 2.5e-4 kg m^2)
// whose centre of mass is 0.04 m above its tip, a sphere of radius 5 mm at
// the tip, tilted 0.3 rad, spinning at 100 rad/s; Q = 0.1 C at l = 0.04 m in
// B = 1 T along Z; friction 0.5 on the floor (the scene of the ODE test).
void top_build(ContactScene &s, bool accurate)
{
    emg_model_def d = emg_model_def_default();
    d.mass = 0.2;
    d.com_offset = 0.04;
    d.A = 1.5e-4 + d.mass * d.com_offset * d.com_offset;
    d.C = 2.5e-4;
    d.gravity = 9.81;
    d.charge = 0.1;
    d.charge_offset = 0.04;
    d.field_world[2] = 1.0;
    emg_error err;
    if (emg_model_init(&s.model, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    emg_state s0;
    const double e0[3] = {0.0, 0.3, 0.0}, w0[3] = {0.0, 0.0, 100.0};
    emg_state_from_euler(&s0, 0.0, e0, w0, nullptr);
    const double O[3] = {0, 0, 0.005};
    s.floor->setFriction(0.5);
    s.add_gyro(s0, O, 0, 0.005, -d.com_offset, 1.0, accurate);
}

double tilt(const btRigidBody *b)
{
    const double zz = b->getCenterOfMassTransform().getBasis()[2].z();
    return std::acos(std::fmax(-1.0, std::fmin(1.0, zz)));
}

// Largest and smallest tilt over 10 s of the top at step h, and the
// largest distance of its centre of mass from where its tip on the floor
// puts it: the tip sphere's centre 5 mm up, the centre of mass 0.04 m from
// it along the axis (the floor carries the top: the contact is seen at
// every step).
void top_run(bool accurate, double h, double *tmin, double *tmax, double *off_floor)
{
    ContactScene s;
    top_build(s, accurate);
    const long steps = std::lround(10.0 / h);
    *tmin = 10.0;
    *tmax = 0.0;
    double off = 0;
    for (long k = 0; k < steps; ++k) {
        s.step(h);
        const double th = tilt(s.built.body);
        *tmax = std::fmax(*tmax, th);
        *tmin = std::fmin(*tmin, th);
        const double z_on_floor = 0.005 + 0.04 * std::cos(th);
        off = std::fmax(off, std::fabs(s.built.body->getCenterOfMassPosition().z() - z_on_floor));
    }
    if (off_floor) *off_floor = off;
}

// (4) Plain Bullet keeps the top up at h = 1e-4 s (tilt in [0.234, 0.301]
// over 10 s from 0.3) and lets it fall at 1/360 s (tilt past 2.7 rad;
// measured: 0.84 at 1e-3, 2.08 at 2e-3, pi at 1/60). The accurate mode
// keeps it within 0.05 rad of that band up to h = 1/360 s (measured: within
// 0.005 at 1e-3 s, 0.033 at 1/360, 0.054 at 1/300, 0.086 at 1/240); at
// 1/60 s it stays up (tilt up to 0.83 rad) where plain Bullet falls, but not
// within the band: the contact's load is held constant over the step, and
// the tip's friction changes within a 1/60 s step faster than that. Its tip
// stays on the floor throughout.
void test_free_top_on_floor(void **)
{
    double ref_min, ref_max, plain_min, plain_max, acc_min, acc_max, acc60_min, acc60_max, p60_min, p60_max;
    const double h_largest = 1.0 / 360;
    top_run(false, 1e-4, &ref_min, &ref_max);
    top_run(false, h_largest, &plain_min, &plain_max);
    double acc_off = 0, acc60_off = 0;
    top_run(true, h_largest, &acc_min, &acc_max, &acc_off);
    top_run(true, 1.0 / 60, &acc60_min, &acc60_max, &acc60_off);
    top_run(false, 1.0 / 60, &p60_min, &p60_max);
    print_message("tilt over 10 s: plain h=1e-4 [%.4f, %.4f]; h=1/360 plain [%.4f, %.4f], accurate [%.4f, %.4f]; "
                  "h=1/60 plain [%.4f, %.4f], accurate [%.4f, %.4f]\n",
                  ref_min, ref_max, plain_min, plain_max, acc_min, acc_max, p60_min, p60_max, acc60_min, acc60_max);
    print_message("accurate top's centre of mass off the floor by up to %.3e m (1/360 s), %.3e m (1/60 s)\n", acc_off,
                  acc60_off);
    assert_true(ref_max < 0.4);
    assert_true(plain_max > 2.0);
    assert_true(acc_max <= ref_max + 0.05);
    assert_true(acc_min >= ref_min - 0.05);
    assert_true(p60_max > 2.0);
    assert_true(acc60_max < 1.0);
    // the floor carries the accurate top: its tip stays on it (measured 6e-5 m off at 1/360 s; at 1/60 s the
    // tip hops, 0.012 m)
    assert_true(acc_off <= 1e-3);
    assert_true(acc60_off <= 0.03);
}

// The pivoted gyro of (3) (axis 2 rad from the vertical, 15 rad/s) whose tip sphere starts `depth` [m]
// inside the -x face of a static 0.2 m box (none when depth < 0): one step of h = 1/240 s. Returns the
// gyro's symmetry axis after it.
btVector3 deep_contact_axis(bool accurate, double depth)
{
    ContactScene s;
    emg_model_def d = emg_model_def_default();
    d.A = 0.2;
    d.C = 0.15;
    d.mass = 0.5;
    d.com_offset = 0.3;
    d.gravity = 9.81;
    emg_error err;
    if (emg_model_init(&s.model, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    emg_state s0;
    const double e0[3] = {0.0, 2.0, 0.0}, w0[3] = {0.0, 0.0, 15.0};
    emg_state_from_euler(&s0, 0.0, e0, w0, nullptr);
    const double O[3] = {0, 0, 0.35};
    s.add_gyro(s0, O, 1, 0.05, 0.5 - d.com_offset, 0.0, accurate);
    if (depth >= 0) {
        const btVector3 tip(0, -0.5 * std::sin(2.0), 0.35 + 0.5 * std::cos(2.0));
        s.box.reset(new btRigidBody(0.0, nullptr, &s.box_shape));
        s.box->setWorldTransform(btTransform(btQuaternion::getIdentity(), tip + btVector3(0.15 - depth, 0, 0)));
        s.box->setFriction(0.0);
        s.tw.world.addRigidBody(s.box.get());
    }
    s.step(1.0 / 240);
    return s.built.body->getCenterOfMassTransform().getBasis().getColumn(2);
}

// (5) A contact Bullet resolves by moving the body, not its velocity: the tip 6 cm inside a static box,
// deeper than the solver's split-impulse threshold (4 cm), so the push-out is a pseudo-velocity that turns the
// gyro without changing w. The accurate mode keeps the engine's contact response and corrects only the free
// flow, so after one step it is as far from plain Bullet as without the box: the core's step against Bullet's
// (5.8e-5 rad both, measured equal to 1e-10). The orientation correction carries that push-out as the
// body-frame rotation q_free^-1 q_engine; taken the other way round (q_engine q_free^-1, a world-frame
// rotation), on this gyro tilted 2 rad from the identity it turns the axis about the wrong line (measured
// 9.7e-4 rad from plain Bullet). Shallower contacts (1 mm, 3 cm) are velocity impulses, which the held
// load reproduces in the copy.
void test_deep_contact_pushes_the_tilted_gyro_as_bullet_does(void **)
{
    const btVector3 start(0, -std::sin(2.0), std::cos(2.0));
    const btVector3 plain_free = deep_contact_axis(false, -1.0), acc_free = deep_contact_axis(true, -1.0);
    const btVector3 plain = deep_contact_axis(false, 0.06), acc = deep_contact_axis(true, 0.06);
    const double flow_gap = acc_free.angle(plain_free), gap = acc.angle(plain);
    print_message("one step of 1/240 s: no box, plain turns the axis by %.6e rad, accurate by %.6e (apart %.6e); "
                  "tip 6 cm deep, plain %.6e, accurate %.6e (apart %.6e)\n",
                  plain_free.angle(start), acc_free.angle(start), flow_gap, plain.angle(start), acc.angle(start), gap);
    assert_true(plain.angle(plain_free) > 5e-4);  // the push-out moved plain Bullet's gyro
    assert_true(acc.angle(acc_free) > 5e-4);      // and the accurate one
    assert_true(flow_gap > 1e-5);
    EMG_ASSERT_IN(gap, 0.0, 1.01 * flow_gap);
}

}  // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_strike_converges_to_plain_bullets_limit),
        cmocka_unit_test(test_free_top_on_floor),
        cmocka_unit_test(test_deep_contact_pushes_the_tilted_gyro_as_bullet_does),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
