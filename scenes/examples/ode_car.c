/* ode_car: an ordinary ODE program, the car of ODE's demo_buggy (a box
 * chassis, three sphere wheels on hinge2 joints with suspension, the front
 * wheel driven by the hinge2's motor, slip contacts on a ground plane,
 * demo_buggy's sizes, masses and gravity), to which emgyro is added in a
 * handful of lines, marked "emgyro:" below: the front wheel carries a
 * charge on its rim in a vertical magnetic field, attached on the any-body
 * path (emg_ode_body_def_from_body + emg_ode_attach_body: mass and inertia
 * read from ODE; the wheel is no symmetric gyro and has no fixed point).
 *
 * The truth it prints: before every step, what emg_ode_apply put on the
 * wheel (ODE's force and torque accumulators) against the Lorentz force
 * computed here from ODE's own velocity of the charge's point
 * (dBodyGetRelPointPos, dBodyGetPointVel): F = Q (v x B) at the centre
 * and its moment about the centre, and the power F . v of that force on
 * its point (zero: the Lorentz force does no work).
 *
 * Usage: emgyro_ode_car [--steps N] [--h SECONDS] [--no-emgyro]
 * (defaults 1000 steps of 0.01 s). Prints key=value lines (full
 * precision), one `row` per 100 steps. Exit status 0, or 1 with a message
 * on stderr for a bad argument or a failure.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <ode/ode.h>
#include "emgyro/emgyro.h"
#include "emgyro/ode.h"
#include "example_ode.h"
#include "example_tops.h"

/* demo_buggy's car [m, kg] and gravity [m/s^2] */
static const double k_length = 0.7, k_width = 0.5, k_height = 0.2, k_radius = 0.18, k_start_z = 0.5;
static const double k_chassis_mass = 1.0, k_wheel_mass = 0.2, k_gravity = 0.5;
static const double k_speed = 3.0; /* rad/s: the front wheel's motor */
/* emgyro: the front wheel's charge [C], on the rim (body frame [m]), and the field [T] */
static const double k_charge = 0.1, k_charge_body[3] = {0.18, 0.0, 0.0}, k_field[3] = {0.0, 0.0, 1.0};

typedef struct car {
    dWorldID world;
    dSpaceID space;
    dJointGroupID contacts;
    dGeomID ground;
    dBodyID chassis, wheel[3];
    dJointID hinge2[3];
    dGeomID geoms[4];
} car;

/* demo_buggy's near callback: slip contacts between the car and the ground. */
static void near_callback(void *data, dGeomID a, dGeomID b)
{
    car *c = data;
    if (a != c->ground && b != c->ground) return;
    dSurfaceParameters surface;
    memset(&surface, 0, sizeof surface);
    surface.mode = dContactSlip1 | dContactSlip2 | dContactSoftERP | dContactSoftCFM | dContactApprox1;
    surface.mu = dInfinity;
    surface.slip1 = surface.slip2 = 0.1;
    surface.soft_erp = 0.5;
    surface.soft_cfm = 0.3;
    (void)example_ode_collide(c->world, c->contacts, a, b, 1, &surface);
}

/* Reads the command line into *args: 1, or 0 after printing the bad argument. */
static int parse_args(int argc, char **argv, example_tops_args *args)
{
    *args = example_tops_args_default();
    args->steps = 1000;
    args->h = 0.01;
    for (int i = 1; i < argc; ++i) {
        if (example_tops_common_arg(argc, argv, &i, args)) continue;
        fprintf(stderr,
                "ode_car: bad argument '%s' (allowed: --steps N with 1 <= N <= 1e7, --h SECONDS with 0 < h <= 0.01, "
                "--no-emgyro)\n",
                argv[i]);
        return 0;
    }
    return 1;
}

/* One wheel at (x, y) under the chassis, on a hinge2 (steering axis z, axle y) with demo_buggy's suspension. */
static void build_wheel(car *c, int i, double x, double y)
{
    dMass mass;
    dQuaternion q;
    c->wheel[i] = dBodyCreate(c->world);
    dQFromAxisAndAngle(q, 1, 0, 0, M_PI * 0.5);
    dBodySetQuaternion(c->wheel[i], q);
    dMassSetSphereTotal(&mass, k_wheel_mass, k_radius);
    dBodySetMass(c->wheel[i], &mass);
    dBodySetPosition(c->wheel[i], x, y, k_start_z - 0.5 * k_height);
    c->geoms[1 + i] = dCreateSphere(c->space, k_radius);
    dGeomSetBody(c->geoms[1 + i], c->wheel[i]);
    c->hinge2[i] = dJointCreateHinge2(c->world, 0);
    dJointAttach(c->hinge2[i], c->chassis, c->wheel[i]);
    dJointSetHinge2Anchor(c->hinge2[i], x, y, k_start_z - 0.5 * k_height);
    const dReal steer[3] = {0, 0, 1}, axle[3] = {0, 1, 0};
    dJointSetHinge2Axes(c->hinge2[i], steer, axle);
    dJointSetHinge2Param(c->hinge2[i], dParamSuspensionERP, 0.4);
    dJointSetHinge2Param(c->hinge2[i], dParamSuspensionCFM, 0.8);
    dJointSetHinge2Param(c->hinge2[i], dParamLoStop, 0); /* no steering */
    dJointSetHinge2Param(c->hinge2[i], dParamHiStop, 0);
}

static void build_car(car *c)
{
    c->world = dWorldCreate();
    c->space = dHashSpaceCreate(0);
    c->contacts = dJointGroupCreate(0);
    dWorldSetGravity(c->world, 0, 0, -k_gravity);
    c->ground = dCreatePlane(c->space, 0, 0, 1, 0);
    dMass mass;
    c->chassis = dBodyCreate(c->world);
    dBodySetPosition(c->chassis, 0, 0, k_start_z);
    dMassSetBoxTotal(&mass, k_chassis_mass, k_length, k_width, k_height);
    dBodySetMass(c->chassis, &mass);
    c->geoms[0] = dCreateBox(c->space, k_length, k_width, k_height);
    dGeomSetBody(c->geoms[0], c->chassis);
    build_wheel(c, 0, 0.5 * k_length, 0.0);
    build_wheel(c, 1, -0.5 * k_length, 0.5 * k_width);
    build_wheel(c, 2, -0.5 * k_length, -0.5 * k_width);
    dJointSetHinge2Param(c->hinge2[0], dParamVel2, -k_speed); /* the front wheel's motor */
    dJointSetHinge2Param(c->hinge2[0], dParamFMax2, 0.1);
}

/* emgyro: attach the front wheel with its charge, in the field. */
static emg_status add_emgyro(const car *c, emg_ode_gyros **set, emg_error *err)
{
    emg_body_def body = emg_body_def_default();
    emg_status st = emg_ode_body_def_from_body(c->wheel[0], &body, err); /* mass, inertia, gravity */
    if (st != EMG_OK) return st;
    body.charge = k_charge;
    memcpy(body.charge_body, k_charge_body, sizeof body.charge_body);
    memcpy(body.field_world, k_field, sizeof body.field_world);
    if ((st = emg_ode_gyros_create(c->world, set, err)) != EMG_OK) return st;
    emg_ode_body_def def = emg_ode_body_def_default();
    def.ode_body = c->wheel[0];
    def.body = &body;
    return emg_ode_attach_body(*set, &def, NULL, err);
}

/* The largest errors of emgyro's loads against the hand-computed Lorentz force, and its largest power. */
typedef struct lorentz_check {
    double force_error, couple_error; /* relative to the largest |F| and |r x F| seen */
    double force_max, couple_max;     /* N, N m */
    double power_max;                 /* |F . v| / (|F| |v|), the largest */
} lorentz_check;

/* Compares what emgyro added to the front wheel's accumulators (dBodyGetForce, dBodyGetTorque: nothing else
 * adds to them before the step) with F = Q (v x B) from ODE's own point velocity, and its moment about the
 * wheel's centre. */
static void check_lorentz(const car *c, int use_emgyro, lorentz_check *chk)
{
    dVector3 p, v;
    dBodyGetRelPointPos(c->wheel[0], k_charge_body[0], k_charge_body[1], k_charge_body[2], p);
    dBodyGetPointVel(c->wheel[0], p[0], p[1], p[2], v);
    const dReal *g = dBodyGetPosition(c->wheel[0]);
    double f[3] = {k_charge * (v[1] * k_field[2] - v[2] * k_field[1]),
                   k_charge * (v[2] * k_field[0] - v[0] * k_field[2]),
                   k_charge * (v[0] * k_field[1] - v[1] * k_field[0])};
    double r[3] = {p[0] - g[0], p[1] - g[1], p[2] - g[2]};
    double m[3] = {r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]};
    double fn = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]), mn = sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    double vn = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    chk->force_max = fmax(chk->force_max, fn);
    chk->couple_max = fmax(chk->couple_max, mn);
    if (fn > 0.0) chk->power_max = fmax(chk->power_max, fabs(f[0] * v[0] + f[1] * v[1] + f[2] * v[2]) / (fn * vn));
    if (!use_emgyro) return;
    const dReal *force = dBodyGetForce(c->wheel[0]), *torque = dBodyGetTorque(c->wheel[0]);
    for (int k = 0; k < 3; ++k) {
        chk->force_error = fmax(chk->force_error, fabs(force[k] - f[k]));
        chk->couple_error = fmax(chk->couple_error, fabs(torque[k] - m[k]));
    }
}

/* ---- the ordinary simulation loop ---- with its output; 0, or 1 after a failure (emgyro's in *err). */
static int simulate(car *c, const example_tops_args *args, emg_ode_gyros *set, emg_error *err)
{
    lorentz_check chk = {0};
    double t = 0.0;
    printf("h=%.17g steps=%ld emgyro=%d\n", args->h, args->steps, args->use_emgyro);
    for (long k = 0; k < args->steps; ++k) {
        dSpaceCollide(c->space, c, near_callback);
        if (set && emg_ode_apply(set, t, err) != EMG_OK) return 1; /* emgyro: before each step */
        check_lorentz(c, set != NULL, &chk);
        dWorldStep(c->world, args->h);
        dJointGroupEmpty(c->contacts);
        t += args->h;
        const dReal *x = dBodyGetPosition(c->chassis);
        if (!isfinite(x[0] + x[1] + x[2])) {
            fprintf(stderr, "ode_car: the state is not finite at t = %.17g s\n", t);
            return 1;
        }
        if ((k + 1) % 100 == 0) printf("row t=%.17g chassis_x=%.17g chassis_y=%.17g\n", t, x[0], x[1]);
    }
    const dReal *x = dBodyGetPosition(c->chassis);
    printf("chassis_final=%.17g %.17g %.17g\n", x[0], x[1], x[2]);
    printf("lorentz_force_max=%.17g\nlorentz_couple_max=%.17g\n", chk.force_max, chk.couple_max);
    printf("force_error_max=%.17g\ncouple_error_max=%.17g\n", chk.force_error, chk.couple_error);
    printf("lorentz_power_max=%.17g\n", chk.power_max);
    return 0;
}

int main(int argc, char **argv)
{
    example_tops_args args;
    if (!parse_args(argc, argv, &args)) return 1;
    dInitODE2(0);
    dAllocateODEDataForThread(dAllocateMaskAll);
    car c;
    build_car(&c);
    emg_error err;
    emg_error_clear(&err);
    emg_ode_gyros *set = NULL;
    int failed = args.use_emgyro && add_emgyro(&c, &set, &err) != EMG_OK;
    if (!failed) failed = simulate(&c, &args, set, &err) != 0;
    if (failed && err.message[0]) fprintf(stderr, "ode_car: %s: %s\n", err.field, err.message);
    emg_ode_gyros_destroy(set); /* emgyro: any time after the last step */
    dJointGroupDestroy(c.contacts);
    dSpaceDestroy(c.space);
    dWorldDestroy(c.world);
    dCloseODE();
    return failed;
}
