/* The accurate mode with contacts.
 * (3) A pivoted spinning gyro whose tip sphere strikes a free box on a
 *     frictionless floor: the box's velocity after the strike converges as h
 *     falls to the same limit as plain ODE's, the difference from plain ODE
 *     is at most first order in h, and the energy of the whole scene never
 *     rises above its start by more than the contacts' ERP allowance.
 * (4) A free charged top spinning on its tip on a floor with friction. */
#include "emg_test.h"
#include "ode_test_util.h"
#include "emgyro/ode.h"

#define MAX_CONTACTS 4

typedef struct contact_scene {
    dWorldID world;
    dSpaceID space;
    dJointGroupID contacts;
    dGeomID floor, tip, box_geom;
    dBodyID gyro, box;
    emg_ode_gyros *set;
    emg_model model;
    double mu; /* friction of every contact */
} contact_scene;

static void near_cb(void *data, dGeomID a, dGeomID b)
{
    contact_scene *s = data;
    dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
    if (ba && bb && dAreConnected(ba, bb)) return;
    dContact c[MAX_CONTACTS];
    int n = dCollide(a, b, MAX_CONTACTS, &c[0].geom, sizeof c[0]);
    for (int i = 0; i < n; ++i) {
        memset(&c[i].surface, 0, sizeof c[i].surface);
        c[i].surface.mode = s->mu > 0.0 ? dContactApprox1 : 0;
        c[i].surface.mu = s->mu;
        dJointID j = dJointCreateContact(s->world, s->contacts, &c[i]);
        dJointAttach(j, ba, bb);
    }
}

/* Kinetic + potential energy [J] of a body of mass m at height z (g = 9.81). */
static double body_energy(dBodyID b)
{
    dMass m;
    dBodyGetMass(b, &m);
    const dReal *v = dBodyGetLinearVel(b), *w = dBodyGetAngularVel(b), *p = dBodyGetPosition(b);
    const dReal *R = dBodyGetRotation(b);
    double wb[3];
    for (int j = 0; j < 3; ++j) wb[j] = (double)(R[j] * w[0] + R[4 + j] * w[1] + R[8 + j] * w[2]);
    double rot = 0.0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) rot += wb[i] * (double)m.I[4 * i + j] * wb[j];
    double vv = (double)(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    return 0.5 * (double)m.mass * vv + 0.5 * rot + (double)m.mass * 9.81 * (double)p[2];
}

/* An empty scene: a world with g = 9.81 m/s^2 down, a space, a contact
 * group and the floor plane z = 0 with friction mu. */
static void floor_world(contact_scene *s, double mu)
{
    memset(s, 0, sizeof *s);
    s->mu = mu;
    s->world = dWorldCreate();
    dWorldSetGravity(s->world, 0, 0, -9.81);
    s->space = dHashSpaceCreate(0);
    s->contacts = dJointGroupCreate(0);
    s->floor = dCreatePlane(s->space, 0, 0, 1, 0);
}

/* Pivot at O = (0, 0, 0.35); the gyro (A = 0.2, C = 0.15 kg m^2 about O,
 * m = 0.5 kg, z_G = 0.3 m) with its axis 2 rad from the vertical (pointing
 * down), spinning at 15 rad/s, a sphere of radius 0.05 m at 0.5 m along its
 * axis; a 0.2 m cube of 1 kg on a frictionless floor in the sphere's
 * precession path, struck at about t = 0.3 s. */
static void strike_build(contact_scene *s, int accurate)
{
    floor_world(s, 0.0);
    emg_model_def d = emg_model_def_default();
    d.A = 0.2;
    d.C = 0.15;
    d.mass = 0.5;
    d.com_offset = 0.3;
    d.gravity = 9.81;
    emg_error err;
    if (emg_model_init(&s->model, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    emg_ode_build_def bd = emg_ode_build_def_default();
    bd.model = &s->model;
    const double e0[3] = {0.0, 2.0, 0.0}, w0[3] = {0.0, 0.0, 15.0};
    emg_state_from_euler(&bd.state0, 0.0, e0, w0, NULL);
    bd.fixed_point_world[2] = 0.35;
    dJointID joint;
    if (emg_ode_build_gyro(s->world, &bd, &s->gyro, &joint, &err) != EMG_OK) fail_msg("%s", err.message);
    s->tip = dCreateSphere(s->space, 0.05);
    dGeomSetBody(s->tip, s->gyro);
    dGeomSetOffsetPosition(s->tip, 0, 0, 0.5 - d.com_offset);
    if (emg_ode_gyros_create(s->world, &s->set, &err) != EMG_OK) fail_msg("%s", err.message);
    emg_ode_attach_def ad = emg_ode_attach_def_default();
    ad.model = &s->model;
    ad.body = s->gyro;
    ad.fixed_point_world[2] = 0.35;
    int index;
    if (emg_ode_attach(s->set, &ad, &index, &err) != EMG_OK) fail_msg("%s", err.message);
    if (accurate && emg_ode_accurate_enable(s->set, index, NULL, &err) != EMG_OK) fail_msg("%s", err.message);
    /* the tip starts at (0, -0.5 sin 0.6, 0.6 + 0.5 cos 0.6) = (0, -0.282, 1.01) and precesses */
    s->box = dBodyCreate(s->world);
    dMass bm;
    dMassSetBoxTotal(&bm, 1.0, 0.2, 0.2, 0.2);
    dBodySetMass(s->box, &bm);
    s->box_geom = dCreateBox(s->space, 0.2, 0.2, 0.2);
    dGeomSetBody(s->box_geom, s->box);
    dBodySetPosition(s->box, 0.30, -0.43, 0.1);
}

static void scene_free(contact_scene *s)
{
    emg_ode_gyros_destroy(s->set);
    dJointGroupDestroy(s->contacts);
    dSpaceDestroy(s->space);
    dWorldDestroy(s->world);
}

static void scene_step(contact_scene *s, double t, double h)
{
    emg_error err;
    dSpaceCollide(s->space, s, near_cb);
    if (emg_ode_step(s->set, t, h, EMG_ODE_STEPPER_WORLD, &err) != EMG_OK) fail_msg("%s", err.message);
    dJointGroupEmpty(s->contacts);
}

/* A free charged top: a disc (m = 0.2 kg, A_cm = 1.5e-4, C = 2.5e-4 kg m^2)
 * whose centre of mass is 0.04 m above its tip, a sphere of radius 5 mm at
 * the tip, tilted 0.3 rad, spinning at 100 rad/s; Q = 0.1 C at l = 0.04 m in
 * B = 1 T along Z; friction mu = 0.5 on the floor. */
static void top_build(contact_scene *s, int accurate)
{
    floor_world(s, 0.5);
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
    if (emg_model_init(&s->model, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    emg_ode_build_def bd = emg_ode_build_def_default();
    bd.model = &s->model;
    const double e0[3] = {0.0, 0.3, 0.0}, w0[3] = {0.0, 0.0, 100.0};
    emg_state_from_euler(&bd.state0, 0.0, e0, w0, NULL);
    bd.fixed_point_world[2] = 0.005;
    bd.fixed = 0;
    dJointID joint;
    if (emg_ode_build_gyro(s->world, &bd, &s->gyro, &joint, &err) != EMG_OK) fail_msg("%s", err.message);
    s->tip = dCreateSphere(s->space, 0.005);
    dGeomSetBody(s->tip, s->gyro);
    dGeomSetOffsetPosition(s->tip, 0, 0, -d.com_offset);
    if (emg_ode_gyros_create(s->world, &s->set, &err) != EMG_OK) fail_msg("%s", err.message);
    emg_ode_attach_def ad = emg_ode_attach_def_default();
    ad.model = &s->model;
    ad.body = s->gyro;
    ad.fixed = 0;
    int index;
    if (emg_ode_attach(s->set, &ad, &index, &err) != EMG_OK) fail_msg("%s", err.message);
    if (accurate && emg_ode_accurate_enable(s->set, index, NULL, &err) != EMG_OK) fail_msg("%s", err.message);
}

/* Tilt [rad] of the body's symmetry axis from the vertical. */
static double tilt(dBodyID b)
{
    const dReal *R = dBodyGetRotation(b);
    return acos(fmax(-1.0, fmin(1.0, (double)R[10])));
}

/* Largest and smallest tilt over 10 s of the top at step h. */
/* The tilt's range over 10 s, and the lowest height [m] of the centre of
 * mass (the floor holds it up: a top that loses its contact falls through). */
static void top_run(int accurate, double h, double *tmin, double *tmax, double *zmin)
{
    contact_scene s;
    top_build(&s, accurate);
    long steps = lround(10.0 / h);
    *tmin = 10.0;
    *tmax = 0.0;
    *zmin = 1e300;
    for (long k = 0; k < steps; ++k) {
        scene_step(&s, k * h, h);
        double th = tilt(s.gyro);
        *tmax = fmax(*tmax, th);
        *tmin = fmin(*tmin, th);
        *zmin = fmin(*zmin, (double)dBodyGetPosition(s.gyro)[2]);
    }
    scene_free(&s);
}

/* (4) Plain ODE keeps the top up at h = 1e-4 (tilt in [0.235, 0.335] over
 * 10 s from 0.3) and lets it fall at h = 1e-3 (tilt past 2 rad). The accurate
 * mode keeps it up at h = 1e-3, within 0.05 rad of plain ODE's 1e-4 band. At
 * 1/60 s it does not (measured: tilt up to 1.52 rad; 0.53 at 1/240 s): the
 * contact's load is held constant over the step, and the tip's friction
 * changes within a 1/60 s step faster than that (docs/accurate-mode.md). */
static void test_free_top_on_floor(void **unused)
{
    (void)unused;
    dInitODE2(0);
    double ref_min, ref_max, plain_min, plain_max, acc_min, acc_max, ref_z, plain_z, acc_z;
    top_run(0, 1e-4, &ref_min, &ref_max, &ref_z);
    top_run(0, 1e-3, &plain_min, &plain_max, &plain_z);
    top_run(1, 1e-3, &acc_min, &acc_max, &acc_z);
    print_message("tilt over 10 s: plain h=1e-4 [%.4f, %.4f], plain h=1e-3 [%.4f, %.4f], accurate h=1e-3 [%.4f, "
                  "%.4f]; lowest centre of mass %.4f, %.4f, %.4f m\n",
                  ref_min, ref_max, plain_min, plain_max, acc_min, acc_max, ref_z, plain_z, acc_z);
    assert_true(ref_max < 0.4);
    assert_true(plain_max > 1.0);
    assert_true(acc_max <= ref_max + 0.05);
    assert_true(acc_min >= ref_min - 0.05);
    /* the tip stays on the floor: the centre of mass as low as plain ODE's at
     * 1e-4 s holds it, within 1 mm (not falling with the floor ignored) */
    assert_true(ref_z > 0.0);
    assert_true(acc_z >= ref_z - 1e-3);
    dCloseODE();
}

typedef struct strike_result {
    double v[2];        /* m/s: the box's horizontal velocity at t = 1 s */
    double energy_rise; /* J: largest total energy above the start */
    double box_energy;  /* J: the box's kinetic energy at the end */
} strike_result;

static strike_result strike_run(int accurate, double h)
{
    contact_scene s;
    strike_build(&s, accurate);
    double e0 = body_energy(s.gyro) + body_energy(s.box);
    strike_result r = {{0.0, 0.0}, -1e300, 0.0};
    long steps = lround(1.0 / h);
    for (long k = 0; k < steps; ++k) {
        scene_step(&s, k * h, h);
        r.energy_rise = fmax(r.energy_rise, body_energy(s.gyro) + body_energy(s.box) - e0);
    }
    const dReal *v = dBodyGetLinearVel(s.box);
    r.v[0] = (double)v[0];
    r.v[1] = (double)v[1];
    r.box_energy = 0.5 * (r.v[0] * r.v[0] + r.v[1] * r.v[1]);
    scene_free(&s);
    return r;
}

static double dist2(const double a[2], const double b[2]) { return hypot(a[0] - b[0], a[1] - b[1]); }

/* (3) The strike: at h = 1/120, 1/240, 1/480 s. */
static void test_strike_converges_to_plain_odes_limit(void **unused)
{
    (void)unused;
    dInitODE2(0);
    strike_result plain[3], acc[3];
    double h[3];
    for (int k = 0; k < 3; ++k) {
        h[k] = 1.0 / (120.0 * (1 << k));
        plain[k] = strike_run(0, h[k]);
        acc[k] = strike_run(1, h[k]);
        print_message("h = 1/%d s: box v plain (%.9f, %.9f), accurate (%.9f, %.9f) m/s; energy rise plain %.3e, "
                      "accurate %.3e J\n",
                      120 << k, plain[k].v[0], plain[k].v[1], acc[k].v[0], acc[k].v[1], plain[k].energy_rise,
                      acc[k].energy_rise);
    }
    /* the strike happened: the box moves at about 0.37 m/s */
    assert_true(acc[2].v[0] > 0.3 && plain[2].v[0] > 0.3);
    /* both converge: the change between levels shrinks */
    assert_true(dist2(acc[1].v, acc[2].v) < 0.75 * dist2(acc[0].v, acc[1].v));
    assert_true(dist2(plain[1].v, plain[2].v) < 0.75 * dist2(plain[0].v, plain[1].v));
    /* the same limit, the difference at most first order in h: d(h) / h does not grow as h falls */
    double d[3];
    for (int k = 0; k < 3; ++k) d[k] = dist2(acc[k].v, plain[k].v);
    print_message("accurate - plain: %.3e, %.3e, %.3e m/s (d/h %.3f, %.3f, %.3f)\n", d[0], d[1], d[2], d[0] / h[0],
                  d[1] / h[1], d[2] / h[2]);
    assert_true(d[2] < 0.5 * d[0]);
    assert_true(d[1] / h[1] <= 1.1 * d[0] / h[0]);
    assert_true(d[2] / h[2] <= 1.1 * d[0] / h[0]);
    /* energy: never above the start by more than the contact ERP allowance,
     * ERP (0.2, the world's default) times the kinetic energy the box receives */
    for (int k = 0; k < 3; ++k) {
        double allowance = 0.2 * acc[k].box_energy;
        assert_true(acc[k].energy_rise <= allowance);
        assert_true(plain[k].energy_rise <= allowance);
    }
    /* and the accurate mode's rise falls with h (measured 3.4e-3, 1.2e-3, 2.0e-5 J) */
    assert_true(acc[2].energy_rise < 0.1 * acc[0].energy_rise);
    dCloseODE();
}

/* The strike of (3) with the whole scene turned by `alpha` about the vertical (the gyro's psi, the box's
 * place and heading; the pivot is on the axis, the floor and gravity are unchanged). */
static void strike_build_turned(contact_scene *s, int accurate, double alpha)
{
    floor_world(s, 0.0);
    emg_model_def d = emg_model_def_default();
    d.A = 0.2;
    d.C = 0.15;
    d.mass = 0.5;
    d.com_offset = 0.3;
    d.gravity = 9.81;
    emg_error err;
    if (emg_model_init(&s->model, &d, &err) != EMG_OK) fail_msg("%s", err.message);
    emg_ode_build_def bd = emg_ode_build_def_default();
    bd.model = &s->model;
    const double e0[3] = {alpha, 2.0, 0.0}, w0[3] = {0.0, 0.0, 15.0};
    emg_state_from_euler(&bd.state0, 0.0, e0, w0, NULL);
    bd.fixed_point_world[2] = 0.35;
    dJointID joint;
    if (emg_ode_build_gyro(s->world, &bd, &s->gyro, &joint, &err) != EMG_OK) fail_msg("%s", err.message);
    s->tip = dCreateSphere(s->space, 0.05);
    dGeomSetBody(s->tip, s->gyro);
    dGeomSetOffsetPosition(s->tip, 0, 0, 0.5 - d.com_offset);
    if (emg_ode_gyros_create(s->world, &s->set, &err) != EMG_OK) fail_msg("%s", err.message);
    emg_ode_attach_def ad = emg_ode_attach_def_default();
    ad.model = &s->model;
    ad.body = s->gyro;
    ad.fixed_point_world[2] = 0.35;
    int index;
    if (emg_ode_attach(s->set, &ad, &index, &err) != EMG_OK) fail_msg("%s", err.message);
    if (accurate && emg_ode_accurate_enable(s->set, index, NULL, &err) != EMG_OK) fail_msg("%s", err.message);
    s->box = dBodyCreate(s->world);
    dMass bm;
    dMassSetBoxTotal(&bm, 1.0, 0.2, 0.2, 0.2);
    dBodySetMass(s->box, &bm);
    s->box_geom = dCreateBox(s->space, 0.2, 0.2, 0.2);
    dGeomSetBody(s->box_geom, s->box);
    const double ca = cos(alpha), sa = sin(alpha);
    dBodySetPosition(s->box, ca * 0.30 + sa * 0.43, sa * 0.30 - ca * 0.43, 0.1);
    dMatrix3 R;
    dRFromAxisAndAngle(R, 0, 0, 1, alpha);
    dBodySetRotation(s->box, R);
}

/* The strike at h = 1/240 s over 1 s, turned by alpha: the gyro's quaternion and the box's velocity. */
static void strike_turned_run(int accurate, double alpha, double q_out[4], double v_out[3])
{
    contact_scene s;
    strike_build_turned(&s, accurate, alpha);
    const double h = 1.0 / 240.0;
    for (long k = 0; k < 240; ++k) scene_step(&s, k * h, h);
    const dReal *q = dBodyGetQuaternion(s.gyro), *v = dBodyGetLinearVel(s.box);
    for (int i = 0; i < 4; ++i) q_out[i] = (double)q[i];
    for (int i = 0; i < 3; ++i) v_out[i] = (double)v[i];
    scene_free(&s);
}

/* (5) The laws do not depend on the frame: the strike of (3), turned by 1.9 rad about the vertical, gives
 * the unturned run's result turned by 1.9 rad (the gyro's orientation Q_z q, the box's velocity R_z v). Plain
 * ODE does to round-off (measured 4e-15 rad, 2e-15 m/s); the accurate mode to 5e-9 rad and 1e-10 m/s
 * (measured: all of it appears in the first step of the tip's contact with the box, 1e-10 rad, then grows),
 * bound 1e-6. A frame-dependent step in the accurate mode's contact path (a load taken in the wrong axes,
 * a correction that depends on the gyro's absolute orientation, tilted 2 rad here) is off by far more. */
static void test_strike_is_the_same_in_a_turned_frame(void **unused)
{
    (void)unused;
    dInitODE2(0);
    const double alpha = 1.9, qz[4] = {cos(0.5 * alpha), 0.0, 0.0, sin(0.5 * alpha)};
    for (int accurate = 0; accurate < 2; ++accurate) {
        double q0[4], v0[3], q1[4], v1[3], q0_turned[4];
        strike_turned_run(accurate, 0.0, q0, v0);
        strike_turned_run(accurate, alpha, q1, v1);
        emg_quat_mul(qz, q0, q0_turned);
        const double v0_turned[3] = {cos(alpha) * v0[0] - sin(alpha) * v0[1], sin(alpha) * v0[0] + cos(alpha) * v0[1],
                                     v0[2]};
        const double sign = emg_vec3_dot(q1 + 1, q0_turned + 1) + q1[0] * q0_turned[0] < 0.0 ? -1.0 : 1.0;
        double dq = 0.0, dv = 0.0;
        for (int i = 0; i < 4; ++i) dq = fmax(dq, fabs(q1[i] - sign * q0_turned[i]));
        for (int i = 0; i < 3; ++i) dv = fmax(dv, fabs(v1[i] - v0_turned[i]));
        const double d_axis = emg_axis_angle(q1, q0_turned);
        print_message("%s: box v (%.9f, %.9f) m/s; the turned run against the run turned: axis %.3e rad, "
                      "quaternion %.3e, box v %.3e m/s\n",
                      accurate ? "accurate" : "plain", v0[0], v0[1], d_axis, dq, dv);
        assert_true(hypot(v0[0], v0[1]) > 0.3); /* the strike happened */
        EMG_ASSERT_IN(d_axis, 0.0, accurate ? 1e-6 : 1e-12);
        EMG_ASSERT_IN(dq, 0.0, accurate ? 1e-6 : 1e-12);
        EMG_ASSERT_IN(dv, 0.0, accurate ? 1e-6 : 1e-12);
    }
    dCloseODE();
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_strike_converges_to_plain_odes_limit),
        cmocka_unit_test(test_free_top_on_floor),
        cmocka_unit_test(test_strike_is_the_same_in_a_turned_frame),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
