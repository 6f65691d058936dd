/* Links against an installed emgyro::ode (or emgyro-ode.pc): builds the
 * paper's gyro in an ODE world, applies the torques before every
 * dWorldStep for 0.5 s, and checks that theta stays inside the exact
 * nutation bounds of the initial state (emg_nutation_eval) to within a
 * first-order step error, and that it moved (the torques were applied). */
#include <math.h>
#include <stdio.h>
#include <ode/ode.h>
#include <emgyro/emgyro.h>
#include <emgyro/ode.h>

int main(void)
{
    dInitODE2(0);
    dWorldID world = dWorldCreate();
    dWorldSetGravity(world, 0, 0, -9.81);
    emg_model_def def = emg_model_def_default();
    def.com_offset = 0.1;
    emg_model model;
    emg_error err;
    int rc = 1;
    if (emg_model_init(&model, &def, &err) != EMG_OK) goto fail;
    emg_ode_build_def build = emg_ode_build_def_default();
    build.model = &model;
    const double euler[3] = {0.0, 0.5, 0.0}, w_body[3] = {0.0, 0.0, 10.0};
    emg_state_from_euler(&build.state0, 0.0, euler, w_body, NULL);
    emg_nutation nut;
    if (emg_nutation_eval(&model, &build.state0, &nut, &err) != EMG_OK) goto fail;
    dBodyID body;
    dJointID joint;
    if (emg_ode_build_gyro(world, &build, &body, &joint, &err) != EMG_OK) goto fail;
    emg_ode_gyros *gyros;
    if (emg_ode_gyros_create(world, &gyros, &err) != EMG_OK) goto fail;
    emg_ode_attach_def att = emg_ode_attach_def_default();
    att.model = &model;
    att.body = body;
    if (emg_ode_attach(gyros, &att, NULL, &err) != EMG_OK) goto fail;
    const double h = 1e-3;
    double t = 0.0, theta_lo = 10.0, theta_hi = -10.0;
    for (int i = 0; i < 500; ++i) {
        if (emg_ode_apply(gyros, t, &err) != EMG_OK) goto fail;
        dWorldStep(world, h);
        t += h;
        emg_ode_reading r;
        if (emg_ode_read(gyros, 0, t, &r, &err) != EMG_OK) goto fail;
        theta_lo = fmin(theta_lo, r.euler[1]);
        theta_hi = fmax(theta_hi, r.euler[1]);
    }
    printf("emgyro-ode: theta in [%.6f, %.6f], exact bounds [%.6f, %.6f]\n", theta_lo, theta_hi, nut.theta_min,
           nut.theta_max);
    rc = (theta_lo > nut.theta_min - 1e-3 && theta_hi < nut.theta_max + 1e-3 && theta_hi - theta_lo > 1e-4) ? 0 : 1;
    emg_ode_gyros_destroy(gyros);
    dWorldDestroy(world);
    dCloseODE();
    return rc;
fail:
    fprintf(stderr, "emgyro-ode: %s\n", err.message);
    return 2;
}
