/* Energy of a charged gimbal gyroscope (emgyro/mujoco_body.h): the rotor,
 * on a hinge inside two hinged rings, carries a charge off its axis in a
 * uniform B under MuJoCo's gravity, no damping, mjINT_RK4. The Lorentz
 * force does no work, so E = kinetic + potential (MuJoCo's own
 * mj_energyPos/mj_energyVel, mjENBL_ENERGY) is conserved to the
 * integrator's accuracy: max |E - E0| over the run falls by more than 8
 * each time h halves (RK4: 16). A force at the wrong point or with the
 * wrong velocity does work and the drift stays as h falls. */
#include <stdio.h>
#include "mj_body_fixture.h"
#include "mj_fixture.h"

/* outer ring: hinge about world z; inner: hinge about its x; rotor: hinge
 * about its z, all through (0, 0, 1); the rotor's origin 0.1 m up its axis. */
static const char *k_gyroscope_xml =
    "<mujoco><option gravity='0 0 -9.81' integrator='RK4'><flag energy='enable' contact='disable'/></option>"
    "<worldbody><body name='outer' pos='0 0 1'><joint name='yaw' type='hinge' axis='0 0 1'/>"
    "<inertial pos='0 0 0' mass='0.2' diaginertia='0.004 0.004 0.006'/>"
    "<body name='inner'><joint name='pitch' type='hinge' axis='1 0 0'/>"
    "<inertial pos='0 0 0' mass='0.1' diaginertia='0.002 0.003 0.002'/>"
    "<body name='rotor' pos='0 0 0.1'><joint name='spin' type='hinge' axis='0 0 1' pos='0 0 -0.1'/>"
    "<inertial pos='0 0 0.02' mass='1' diaginertia='0.01 0.01 0.018'/>"
    "<site name='charge' pos='0.03 0.01 0.05'/></body></body></body></worldbody></mujoco>";

/* max |E - E0| [J] over t in [0, 1] s with step h; *e0_out the first energy. */
static double energy_drift(double h, double *e0_out)
{
    mjModel *m = mj_load_mjcf(k_gyroscope_xml);
    m->opt.timestep = h;
    mjData *d = mj_makeData(m);
    d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "pitch")]] = 0.6;
    d->qvel[m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "yaw")]] = 0.5;
    d->qvel[m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "pitch")]] = -0.8;
    d->qvel[m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "spin")]] = 40.0;
    int b = mj_name2id(m, mjOBJ_BODY, "rotor");
    emg_body_def def = emg_body_def_default();
    emg_error err;
    assert_int_equal(emg_mujoco_body_def_from_body(m, b, &def, &err), EMG_OK);
    def.charge = 0.8;
    const mjtNum *q = m->site_pos + 3 * mj_name2id(m, mjOBJ_SITE, "charge");
    double field[3] = {0.6, -0.3, 2.0};
    for (int k = 0; k < 3; ++k) {
        def.charge_body[k] = q[k];
        def.field_world[k] = field[k];
    }
    emg_mujoco_gyros *set = NULL;
    assert_int_equal(emg_mujoco_gyros_create(m, d, &set, &err), EMG_OK);
    emg_mujoco_body_def bd = emg_mujoco_body_def_default();
    bd.body_name = "rotor";
    bd.body = &def;
    if (emg_mujoco_attach_body(set, &bd, NULL, &err) != EMG_OK) fail_msg("%s: %s", err.field, err.message);
    mj_forward(m, d);
    double e0 = d->energy[0] + d->energy[1], drift = 0.0;
    long steps = lround(1.0 / h);
    for (long i = 0; i < steps; ++i) {
        mj_step(m, d);
        mj_forward(m, d); /* the energy of the state after the step */
        drift = fmax(drift, fabs(d->energy[0] + d->energy[1] - e0));
    }
    assert_int_equal(emg_mujoco_check(set, &err), EMG_OK);
    emg_mujoco_gyros_destroy(set);
    mj_deleteData(d);
    mj_deleteModel(m);
    *e0_out = e0;
    return drift;
}

static void test_energy_conserved_as_h_falls(void **state)
{
    (void)state;
    double e0 = 0.0, drift[3], h[3] = {4e-3, 2e-3, 1e-3};
    for (int i = 0; i < 3; ++i) {
        drift[i] = energy_drift(h[i], &e0);
        printf("h = %g s: max |E - E0| = %.3g J (E0 = %.6g J)\n", h[i], drift[i], e0);
    }
    assert_true(drift[0] > 0.0);
    assert_true(drift[1] < drift[0] / 8.0);
    assert_true(drift[2] < drift[1] / 8.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_energy_conserved_as_h_falls),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
