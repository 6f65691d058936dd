/* mujoco_gimbal: a gimbal gyroscope in MJCF (an outer ring hinged about
 * world z, an inner ring hinged about the outer's x, a rotor hinged about
 * the inner's z, all through the pivot O) whose rotor carries a charge on
 * its axis in a vertical magnetic field. emgyro is added to the existing
 * model in a handful of lines, marked "emgyro:" below: the rotor is
 * attached by name (emgyro/mujoco_body.h), its mass, inertia and centre of
 * mass read from the model; the user gives only the charge, its point and
 * the field.
 *
 * The rings are nearly massless (inertia 1e-9 kg m^2), so the rotor is the
 * paper's heavy top and the three hinge angles are its z-x-z Euler angles:
 * the pitch hinge's angle is the nutation angle theta. The program prints
 * what it simulates (theta's smallest and largest value after each step, the
 * total mechanical energy) next to the truth: the exact nutation bounds of
 * the equivalent heavy top with the Lorentz term (emg_nutation_eval), and
 * the energy at the start (the Lorentz force does no work).
 *
 * Usage: emgyro_mujoco_gimbal [--steps N] [--h SECONDS] [--no-emgyro]
 * (defaults 4000 steps of 2.5e-4 s, MuJoCo's RK4). Prints key=value lines
 * (full precision). Exit status 0, or 1 with a message on stderr for a bad
 * argument or a failure.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <mujoco/mujoco.h>
#include "emgyro/emgyro.h"
#include "emgyro/mujoco_body.h"
#include "example_tops.h"

/* The rotor: A = 1 kg m^2 about O (0.84 about G), C = 1.3 kg m^2, 1 kg,
 * G 0.4 m up the axis. */
/* clang-format off */
static const char k_mjcf[] =
    "<mujoco model=\"gimbal\">\n"
    "  <option timestep=\"0.00025\" gravity=\"0 0 -9.81\" integrator=\"RK4\">\n"
    "    <flag energy=\"enable\" contact=\"disable\"/>\n"
    "  </option>\n"
    "  <worldbody>\n"
    "    <body name=\"outer\">\n"
    "      <joint name=\"yaw\" type=\"hinge\" axis=\"0 0 1\"/>\n"
    "      <inertial pos=\"0 0 0\" mass=\"1e-9\" diaginertia=\"1e-9 1e-9 1e-9\"/>\n"
    "      <body name=\"inner\">\n"
    "        <joint name=\"pitch\" type=\"hinge\" axis=\"1 0 0\"/>\n"
    "        <inertial pos=\"0 0 0\" mass=\"1e-9\" diaginertia=\"1e-9 1e-9 1e-9\"/>\n"
    "        <body name=\"rotor\">\n"
    "          <joint name=\"spin\" type=\"hinge\" axis=\"0 0 1\"/>\n"
    "          <inertial pos=\"0 0 0.4\" mass=\"1\" diaginertia=\"0.84 0.84 1.3\"/>\n"
    "          <site name=\"charge\" pos=\"0 0 0.1\"/>\n"
    "        </body>\n"
    "      </body>\n"
    "    </body>\n"
    "  </worldbody>\n"
    "</mujoco>\n";
/* clang-format on */

#define CHARGE 100.0 /* C, at the site "charge" */
#define FIELD_Z 0.05 /* T, along world z */

static mjModel *load_model(char *msg, int msg_size)
{
    mjVFS *vfs = malloc(sizeof *vfs);
    if (!vfs) return NULL;
    mj_defaultVFS(vfs);
    mjModel *m = NULL;
    if (mj_makeEmptyFileVFS(vfs, "gimbal.xml", (int)strlen(k_mjcf)) == 0) {
        memcpy(vfs->filedata[mj_findFileVFS(vfs, "gimbal.xml")], k_mjcf, strlen(k_mjcf));
        m = mj_loadXML("gimbal.xml", vfs, msg, msg_size);
    }
    mj_deleteVFS(vfs);
    free(vfs);
    return m;
}

/* Reads the command line into *args: 1, or 0 after printing the bad argument. */
static int parse_args(int argc, char **argv, example_tops_args *args)
{
    *args = example_tops_args_default();
    args->steps = 4000;
    args->h = 2.5e-4;
    for (int i = 1; i < argc; ++i) {
        if (example_tops_common_arg(argc, argv, &i, args)) continue;
        fprintf(stderr,
                "mujoco_gimbal: bad argument '%s' (allowed: --steps N with 1 <= N <= 1e7, --h SECONDS "
                "with 0 < h <= 0.01, --no-emgyro)\n",
                argv[i]);
        return 0;
    }
    return 1;
}

/* theta0 = 0.7 rad, the rotor's w_body = (0, 0.5, 20) rad/s: a turning point of theta. */
static void set_initial_state(const mjModel *m, mjData *d)
{
    double theta0 = 0.7, psi_dot = 0.5 / sin(theta0);
    d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "pitch")]] = theta0;
    d->qvel[m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "yaw")]] = psi_dot;
    d->qvel[m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "spin")]] = 20.0 - psi_dot * cos(theta0);
    mj_forward(m, d);
}

/* emgyro: the rotor's def, the engine's fields from the model and the user's charge and field. */
static emg_status rotor_def(const mjModel *m, emg_body_def *def, emg_error *err)
{
    *def = emg_body_def_default();
    emg_status st = emg_mujoco_body_def_from_body(m, mj_name2id(m, mjOBJ_BODY, "rotor"), def, err);
    if (st != EMG_OK) return st;
    const mjtNum *site = m->site_pos + 3 * mj_name2id(m, mjOBJ_SITE, "charge");
    def->charge = CHARGE;
    for (int k = 0; k < 3; ++k) def->charge_body[k] = site[k];
    def->field_world[2] = FIELD_Z;
    return EMG_OK;
}

/* The truth: the exact nutation of the heavy top the rotor is, at d's state. */
static emg_status oracle(const mjModel *m, const mjData *d, emg_nutation *out, emg_error *err)
{
    emg_body_def def;
    emg_status st = rotor_def(m, &def, err);
    if (st != EMG_OK) return st;
    def.has_pivot = 1; /* it turns about O, the body origin */
    emg_body body;
    if ((st = emg_body_init(&body, &def, err)) != EMG_OK) return st;
    int b = mj_name2id(m, mjOBJ_BODY, "rotor");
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
    if ((st = emg_body_to_model_def(&body, &pose, &top, err)) != EMG_OK) return st;
    emg_model model;
    if ((st = emg_model_init(&model, &top.model_def, err)) != EMG_OK) return st;
    emg_state s;
    emg_body_top_state(&top, &pose, &s);
    return emg_nutation_eval(&model, &s, out, err);
}

/* emgyro: attach the rotor by name. */
static emg_status add_emgyro(const mjModel *m, mjData *d, emg_mujoco_gyros **set, emg_error *err)
{
    emg_body_def def;
    emg_status st = rotor_def(m, &def, err);
    if (st != EMG_OK) return st;
    if ((st = emg_mujoco_gyros_create(m, d, set, err)) != EMG_OK) return st;
    emg_mujoco_body_def attach = emg_mujoco_body_def_default();
    attach.body_name = "rotor";
    attach.body = &def;
    return emg_mujoco_attach_body(*set, &attach, NULL, err);
}

/* Steps the model; prints theta's range and the energy's largest deviation. 0, or 1 for a failure. */
static int simulate(const mjModel *m, mjData *d, long steps, emg_mujoco_gyros *set, emg_error *err)
{
    int pitch = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "pitch")];
    double theta_min = INFINITY, theta_max = -INFINITY; /* over the steps' states, not the start's */
    double e0 = d->energy[0] + d->energy[1], e_dev = 0.0;
    for (long i = 0; i < steps; ++i) {
        mj_step(m, d);
        mj_forward(m, d); /* the energy of the state after the step */
        if (set && emg_mujoco_check(set, err) != EMG_OK) return 1;
        double theta = d->qpos[pitch];
        if (!isfinite(theta)) {
            fprintf(stderr, "mujoco_gimbal: the state is not finite at t = %.17g s\n", d->time);
            return 1;
        }
        theta_min = fmin(theta_min, theta);
        theta_max = fmax(theta_max, theta);
        e_dev = fmax(e_dev, fabs(d->energy[0] + d->energy[1] - e0));
    }
    printf("t_end=%.17g\ntheta_min=%.17g\ntheta_max=%.17g\n", d->time, theta_min, theta_max);
    printf("energy_initial=%.17g\nenergy_max_deviation=%.17g\n", e0, e_dev);
    return 0;
}

int main(int argc, char **argv)
{
    example_tops_args args;
    if (!parse_args(argc, argv, &args)) return 1;
    char msg[300] = "";
    mjModel *m = load_model(msg, (int)sizeof msg);
    if (!m) {
        fprintf(stderr, "mujoco_gimbal: MuJoCo refused the model: %s\n", msg);
        return 1;
    }
    m->opt.timestep = args.h;
    mjData *d = mj_makeData(m);
    set_initial_state(m, d);
    emg_error err;
    emg_error_clear(&err);
    emg_nutation truth;
    emg_mujoco_gyros *set = NULL;
    int failed = oracle(m, d, &truth, &err) != EMG_OK;
    if (!failed)
        printf("oracle_theta_min=%.17g\noracle_theta_max=%.17g\noracle_period=%.17g\n", truth.theta_min,
               truth.theta_max, truth.period);
    if (!failed && args.use_emgyro) failed = add_emgyro(m, d, &set, &err) != EMG_OK;
    if (failed) fprintf(stderr, "mujoco_gimbal: %s: %s\n", err.field, err.message);
    else if (simulate(m, d, args.steps, set, &err) != 0) {
        if (err.message[0]) fprintf(stderr, "mujoco_gimbal: %s: %s\n", err.field, err.message);
        failed = 1;
    }
    emg_mujoco_gyros_destroy(set); /* emgyro: before the model and data go */
    mj_deleteData(d);
    mj_deleteModel(m);
    return failed;
}
