/* A gimbal gyroscope with nearly massless rings is the paper's heavy top
 * (emgyro/mujoco_body.h): the outer ring hinged about world z (psi), the
 * inner about the outer's x (theta), the rotor about the inner's z (phi),
 * all through O, so the three hinge angles are the z-x-z Euler angles and
 * the pitch hinge's qpos and qvel are theta and theta'. The rotor is
 * lagrange-top's (A = 1 kg m^2 about O, C = 1.3 kg m^2, 1 kg, z_G = 0.4 m,
 * theta0 = 0.7 rad, w_body = (0, 0.5, 20) rad/s) with paper-fig3's charge
 * (Q = 100 C at l = 0.1 m on the axis, B = 0.05 T along z), attached by
 * name; the rings have inertia eps = 1e-10 kg m^2 and mass 1e-9 kg.
 * mjINT_RK4. Truth: the exact oracle (emg_nutation_eval) of the
 * equivalent model (emg_body_to_model_def) at the initial state, with the
 * Lorentz term Q Bz l^2 / 2 in its quartic. Every theta extreme over about
 * four nutation periods (found between steps by cubic Hermite interpolation
 * of theta and theta', O(h^4)) reaches the oracle's bound within
 * c1 h^4 + c2 eps/A (c1 = 200 rad s^-4, c2 = 1 rad): the error falls by
 * more than 10 (order > 3.3) each time h halves down to 1 ms, then meets a
 * floor set by eps (ten times the ring inertia: several times the error at
 * h = 0.5 ms); the bounds without the charge differ from the truth by more
 * than 1e4 times the error at the smallest h (a missing Lorentz term is
 * seen). */
#include <stdio.h>
#include "mj_body_fixture.h"
#include "mj_fixture.h"

/* The MJCF with ring inertia eps [kg m^2] (the %g's). */
static const char *k_gimbal_xml_format =
    "<mujoco><option gravity='0 0 -9.81' integrator='RK4'><flag contact='disable'/></option>"
    "<worldbody><body name='outer'><joint name='yaw' type='hinge' axis='0 0 1'/>"
    "<inertial pos='0 0 0' mass='1e-9' diaginertia='%g %g %g'/>"
    "<body name='inner'><joint name='pitch' type='hinge' axis='1 0 0'/>"
    "<inertial pos='0 0 0' mass='1e-9' diaginertia='%g %g %g'/>"
    "<body name='rotor'><joint name='spin' type='hinge' axis='0 0 1'/>"
    "<inertial pos='0 0 0.4' mass='1' diaginertia='0.84 0.84 1.3'/>"
    "</body></body></body></worldbody></mujoco>";

/* The cubic Hermite of theta on one step (values y0, y1, rates m0, m1,
 * step h) at its turning point between the two samples (m0 m1 < 0). */
static double hermite_extreme(double y0, double y1, double m0, double m1, double h)
{
    double b = h * m0, c = 3.0 * (y1 - y0) - h * (2.0 * m0 + m1), d = 2.0 * (y0 - y1) + h * (m0 + m1);
    double lo = 0.0, hi = 1.0;
    for (int i = 0; i < 80; ++i) { /* p'(s) = b + 2 c s + 3 d s^2 changes sign once on [0, 1] */
        double s = 0.5 * (lo + hi), slope = b + s * (2.0 * c + 3.0 * d * s);
        if ((slope > 0.0) == (b > 0.0)) lo = s;
        else hi = s;
    }
    double s = 0.5 * (lo + hi);
    return y0 + s * (b + s * (c + s * d));
}

typedef struct gimbal_run {
    double err;             /* rad: max over the extremes of |theta_ext - the oracle's bound| */
    int extremes;           /* how many extremes were found */
    emg_nutation truth;     /* the oracle with the charge */
    emg_nutation uncharged; /* the oracle of the same state without it */
} gimbal_run;

/* The oracle's bounds of the rotor at d's state, with `charge` [C]. */
static void oracle_of(const mjModel *m, const mjData *d, int b, double charge, emg_nutation *out)
{
    emg_body_def def = emg_body_def_default();
    emg_error err;
    assert_int_equal(emg_mujoco_body_def_from_body(m, b, &def, &err), EMG_OK);
    def.charge = charge;
    def.charge_body[2] = 0.1;
    def.field_world[2] = 0.05;
    def.has_pivot = 1;
    emg_body body;
    assert_int_equal(emg_body_init(&body, &def, &err), EMG_OK);
    emg_body_pose pose = {.t = d->time};
    mjtNum vel[6];
    mj_objectVelocity(m, d, mjOBJ_XBODY, b, vel, 0);
    for (int k = 0; k < 3; ++k) {
        pose.origin_world[k] = d->xpos[3 * b + k];
        pose.w_world[k] = vel[k];
        pose.v_origin_world[k] = vel[3 + k];
    }
    for (int k = 0; k < 4; ++k) pose.q[k] = d->xquat[4 * b + k];
    emg_body_top top;
    if (emg_body_to_model_def(&body, &pose, &top, &err) != EMG_OK) fail_msg("%s: %s", err.field, err.message);
    emg_model model;
    assert_int_equal(emg_model_init(&model, &top.model_def, &err), EMG_OK);
    emg_state s;
    emg_body_top_state(&top, &pose, &s);
    if (emg_nutation_eval(&model, &s, out, &err) != EMG_OK) fail_msg("%s: %s", err.field, err.message);
}

static void attach_rotor(emg_mujoco_gyros *set, const mjModel *m, int b)
{
    emg_body_def def = emg_body_def_default();
    emg_error err;
    assert_int_equal(emg_mujoco_body_def_from_body(m, b, &def, &err), EMG_OK);
    def.charge = 100.0;
    def.charge_body[2] = 0.1;
    def.field_world[2] = 0.05;
    emg_mujoco_body_def bd = emg_mujoco_body_def_default();
    bd.body_name = "rotor";
    bd.body = &def;
    if (emg_mujoco_attach_body(set, &bd, NULL, &err) != EMG_OK) fail_msg("%s: %s", err.field, err.message);
}

static gimbal_run run_gimbal(double h, double eps)
{
    char xml[1024];
    snprintf(xml, sizeof xml, k_gimbal_xml_format, eps, eps, eps, eps, eps, eps);
    mjModel *m = mj_load_mjcf(xml);
    m->opt.timestep = h;
    mjData *d = mj_makeData(m);
    int pitch_q = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "pitch")];
    int pitch_v = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "pitch")];
    double theta0 = 0.7, psi_dot = 0.5 / sin(theta0); /* w_body = (0, 0.5, 20) at a turning point */
    d->qpos[pitch_q] = theta0;
    d->qvel[m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "yaw")]] = psi_dot;
    d->qvel[m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "spin")]] = 20.0 - psi_dot * cos(theta0);
    int b = mj_name2id(m, mjOBJ_BODY, "rotor");
    mj_forward(m, d);
    gimbal_run r = {0};
    oracle_of(m, d, b, 100.0, &r.truth);
    oracle_of(m, d, b, 0.0, &r.uncharged);
    EMG_ASSERT_NEAR(acos(d->xmat[9 * b + 8]), theta0, 1e-15); /* the pitch angle is theta */
    emg_error err;
    emg_mujoco_gyros *set = NULL;
    assert_int_equal(emg_mujoco_gyros_create(m, d, &set, &err), EMG_OK);
    attach_rotor(set, m, b);
    long steps = lround(1.0 / h);
    double y0 = d->qpos[pitch_q], m0 = d->qvel[pitch_v];
    for (long i = 0; i < steps; ++i) {
        mj_step(m, d);
        double y1 = d->qpos[pitch_q], m1 = d->qvel[pitch_v];
        if (m0 * m1 < 0.0) {
            double ext = hermite_extreme(y0, y1, m0, m1, h);
            double bound = m0 > 0.0 ? r.truth.theta_max : r.truth.theta_min;
            r.err = fmax(r.err, fabs(ext - bound));
            ++r.extremes;
        }
        y0 = y1;
        m0 = m1;
    }
    assert_int_equal(emg_mujoco_check(set, &err), EMG_OK);
    emg_mujoco_gyros_destroy(set);
    mj_deleteData(d);
    mj_deleteModel(m);
    return r;
}

static void test_theta_bounds_reach_the_oracle(void **state)
{
    (void)state;
    const double h[4] = {4e-3, 2e-3, 1e-3, 5e-4}, eps = 1e-10, A = 1.0;
    const double c1 = 200.0, c2 = 1.0; /* rad s^-4 and rad: the bound c1 h^4 + c2 eps/A */
    gimbal_run r[4];
    for (int i = 0; i < 4; ++i) {
        r[i] = run_gimbal(h[i], eps);
        printf("h = %g s: %d extremes, max |theta_ext - bound| = %.3e rad (oracle [%.12f, %.12f], period %.6f s)\n",
               h[i], r[i].extremes, r[i].err, r[i].truth.theta_min, r[i].truth.theta_max, r[i].truth.period);
        assert_true(r[i].extremes >= 6); /* about four nutation periods: both bounds, several times */
        assert_true(r[i].err <= c1 * pow(h[i], 4.0) + c2 * eps / A);
    }
    for (int i = 0; i + 1 < 4; ++i) printf("order observed %.2f\n", log2(r[i].err / r[i + 1].err));
    assert_true(r[1].err < r[0].err / 10.0); /* order > 3.3 while above the floor */
    assert_true(r[2].err < r[1].err / 10.0);
    /* the floor is the rings': ten times the inertia, several times the error at the smallest h */
    gimbal_run heavier = run_gimbal(h[3], 10.0 * eps);
    printf("h = %g s, eps = %g kg m^2: max |theta_ext - bound| = %.3e rad\n", h[3], 10.0 * eps, heavier.err);
    assert_true(heavier.err > 3.0 * r[3].err);
    assert_true(heavier.err <= c1 * pow(h[3], 4.0) + c2 * 10.0 * eps / A);
    double lorentz_shift = fmax(fabs(r[3].truth.theta_max - r[3].uncharged.theta_max),
                                fabs(r[3].truth.theta_min - r[3].uncharged.theta_min));
    printf("bounds without the charge differ by %.3e rad\n", lorentz_shift);
    assert_true(lorentz_shift > 1e4 * r[3].err); /* the charge's term is seen */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_theta_bounds_reach_the_oracle),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
