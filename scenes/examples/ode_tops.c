/* ode_tops: an ordinary ODE program (a floor, three spinning tops, each a
 * disc (cylinder geom) on a spherical tip, contacts through dSpaceCollide;
 * the disc-disc (cylinder-cylinder) pairs use ODE's libccd colliders) to
 * which emgyro is added in a handful of lines, marked "emgyro:" below. The tops carry a charge in a vertical
 * magnetic field; they are free bodies (no fixed point): weight by the
 * world's gravity, the Lorentz force at the charge, no other torque.
 *
 * Usage: emgyro_ode_tops [--steps N] [--h SECONDS] [--no-emgyro]
 * Prints key=value lines (full precision), one `row` per 100 steps and a
 * summary: the largest total mechanical energy reached, the spins at the
 * end and the number of contact points between two tops. Exit status 0,
 * or 1 with a message on stderr for a bad argument or a failure.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <ode/ode.h>
#include "emgyro/emgyro.h"
#include "emgyro/ode.h"
#include "example_ode.h"
#include "example_tops.h"

#define TOP_COUNT 3
#define MAX_CONTACTS 8

/* a top: a disc (radius, thickness, mass) whose centre of mass is `stem` above a small spherical tip */
static const double k_g = 9.81, k_radius = 0.04, k_thickness = 0.01, k_mass = 0.2, k_stem = 0.04, k_tip = 0.003;
static const double k_spin0[TOP_COUNT] = {150.0, -120.0, 130.0}; /* rad/s, about each top's axis */

typedef struct scene {
    dWorldID world;
    dSpaceID space;
    dJointGroupID contacts;
    dGeomID floor;
    dBodyID top[TOP_COUNT];
    dGeomID top_disc[TOP_COUNT];
    dGeomID top_tip[TOP_COUNT];
    long top_top_contacts; /* contact points between two tops, whole run */
} scene;

/* The usual ODE near callback: contact joints with friction. */
static void near_callback(void *data, dGeomID a, dGeomID b)
{
    scene *s = data;
    dSurfaceParameters surface;
    memset(&surface, 0, sizeof surface);
    surface.mode = dContactApprox1 | dContactSoftCFM | dContactBounce;
    surface.mu = 0.1;
    surface.soft_cfm = 1e-6;
    surface.bounce = 0.2;
    surface.bounce_vel = 0.05;
    int n = example_ode_collide(s->world, s->contacts, a, b, MAX_CONTACTS, &surface);
    if (dGeomGetBody(a) && dGeomGetBody(b) && dGeomGetClass(a) == dCylinderClass && dGeomGetClass(b) == dCylinderClass)
        s->top_top_contacts += n;
}

/* Total mechanical energy [J]: kinetic (translation + rotation) + m g z. */
static double total_energy(const scene *s, double g)
{
    double e = 0.0;
    for (int i = 0; i < TOP_COUNT; ++i) {
        dMass m;
        dBodyGetMass(s->top[i], &m);
        const dReal *v = dBodyGetLinearVel(s->top[i]), *w = dBodyGetAngularVel(s->top[i]);
        const dReal *p = dBodyGetPosition(s->top[i]), *q = dBodyGetQuaternion(s->top[i]);
        double qd[4] = {q[0], q[1], q[2], q[3]}, ww[3] = {w[0], w[1], w[2]}, wb[3];
        emg_quat_rotate_inv(qd, ww, wb);
        e += 0.5 * m.mass * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        e += 0.5 * (m.I[0] * wb[0] * wb[0] + m.I[5] * wb[1] * wb[1] + m.I[10] * wb[2] * wb[2]);
        e += m.mass * g * p[2];
    }
    return e;
}

/* Spin about the body's own axis [rad/s]. */
static double spin(dBodyID b)
{
    const dReal *w = dBodyGetAngularVel(b), *q = dBodyGetQuaternion(b);
    double qd[4] = {q[0], q[1], q[2], q[3]}, ww[3] = {w[0], w[1], w[2]}, wb[3];
    emg_quat_rotate_inv(qd, ww, wb);
    return wb[2];
}

/* Each top's spin now [rad/s]. */
static void spins(const scene *s, double out[TOP_COUNT])
{
    for (int i = 0; i < TOP_COUNT; ++i) out[i] = spin(s->top[i]);
}

/* Reads the command line into *args: 1, or 0 after printing the bad argument. */
static int parse_args(int argc, char **argv, example_tops_args *args)
{
    *args = example_tops_args_default();
    for (int i = 1; i < argc; ++i) {
        if (example_tops_common_arg(argc, argv, &i, args)) continue;
        fprintf(stderr,
                "ode_tops: bad argument '%s' (allowed: --steps N with 1 <= N <= 1e7, --h SECONDS "
                "with 0 < h <= 0.01, --no-emgyro)\n",
                argv[i]);
        return 0;
    }
    return 1;
}

/* ---- an existing ODE scene: a floor and three tops standing on their tips, spinning ---- */
static void build_scene(scene *s)
{
    memset(s, 0, sizeof *s);
    s->world = dWorldCreate();
    dWorldSetGravity(s->world, 0, 0, -k_g);
    dWorldSetERP(s->world, 0.2);
    dWorldSetCFM(s->world, 1e-9);
    s->space = dHashSpaceCreate(0);
    s->contacts = dJointGroupCreate(0);
    s->floor = dCreatePlane(s->space, 0, 0, 1, 0);
    const double start[TOP_COUNT][2] = {{0.0, 0.0}, {0.1, 0.01}, {-0.2, 0.2}};
    const double slide[TOP_COUNT][2] = {{0.0, 0.0}, {-0.4, 0.0}, {0.0, 0.0}}; /* top 1 slides into top 0 */
    const double tilt[TOP_COUNT] = {0.05, 0.1, 0.15};
    for (int i = 0; i < TOP_COUNT; ++i) {
        s->top[i] = dBodyCreate(s->world);
        dMass m;
        dMassSetCylinderTotal(&m, k_mass, 3, k_radius, k_thickness);
        dBodySetMass(s->top[i], &m);
        dMatrix3 R;
        dRFromAxisAndAngle(R, 1, 0.3 * i, 0, tilt[i]);
        dBodySetRotation(s->top[i], R);
        /* the tip's lowest point on the floor */
        double up = k_stem + k_tip;
        dBodySetPosition(s->top[i], start[i][0] + R[2] * up, start[i][1] + R[6] * up, k_tip + R[10] * k_stem);
        dBodySetLinearVel(s->top[i], slide[i][0], slide[i][1], 0);
        dBodySetAngularVel(s->top[i], R[2] * k_spin0[i], R[6] * k_spin0[i], R[10] * k_spin0[i]);
        dBodySetGyroscopicMode(s->top[i], 1);
        s->top_disc[i] = dCreateCylinder(s->space, k_radius, k_thickness);
        dGeomSetBody(s->top_disc[i], s->top[i]);
        s->top_tip[i] = dCreateSphere(s->space, k_tip);
        dGeomSetBody(s->top_tip[i], s->top[i]);
        dGeomSetOffsetPosition(s->top_tip[i], 0, 0, -k_stem);
    }
}

/* ---- emgyro: charged tops in a vertical field, in a handful of lines ---- (0, or 1 with *err) */
static int add_emgyro(const scene *s, emg_model models[TOP_COUNT], emg_ode_gyros **gyros, emg_error *err)
{
    if (emg_ode_gyros_create(s->world, gyros, err) != EMG_OK) return 1;
    for (int i = 0; i < TOP_COUNT; ++i) {
        emg_model_def def = emg_model_def_default();
        /* O at the tip's centre: the centre of mass is `stem` up the axis */
        if (emg_ode_model_def_from_body(s->top[i], k_stem, &def, err) != EMG_OK) return 1;
        def.gravity = k_g;
        def.charge = 0.5 * (i + 1); /* C */
        def.charge_offset = k_stem; /* m: at the disc's centre */
        def.field_world[2] = 1.0;   /* T */
        if (emg_model_init(&models[i], &def, err) != EMG_OK) return 1;
        emg_ode_attach_def ad = emg_ode_attach_def_default();
        ad.model = &models[i];
        ad.body = s->top[i];
        ad.fixed = 0; /* free: it spins on the floor */
        if (emg_ode_attach(*gyros, &ad, NULL, err) != EMG_OK) return 1;
    }
    return 0;
}

/* ---- the ordinary simulation loop ---- with its output; 0, 1 after a failure of emgyro's (in *err), or 2 after
 * printing that the energy is not finite. */
static int simulate(scene *s, const example_tops_args *args, emg_ode_gyros *gyros, emg_error *err)
{
    double e0 = total_energy(s, k_g), t = 0.0, spin_now[TOP_COUNT];
    example_energy_range range = {e0, e0};
    printf("tops=%d h=%.17g steps=%ld emgyro=%d\n", TOP_COUNT, args->h, args->steps, args->use_emgyro);
    printf("energy_initial=%.17g\n", e0);
    for (long k = 0; k < args->steps; ++k) {
        dSpaceCollide(s->space, s, near_callback);
        if (args->use_emgyro && emg_ode_apply(gyros, t, err) != EMG_OK) return 1; /* emgyro: before each step */
        dWorldStep(s->world, args->h);
        dJointGroupEmpty(s->contacts);
        t += args->h;
        double e = total_energy(s, k_g);
        if (!isfinite(e)) {
            fprintf(stderr, "ode_tops: the energy is not finite at t = %.17g s\n", t);
            return 2;
        }
        example_energy_seen(&range, e);
        if ((k + 1) % 100 == 0) {
            spins(s, spin_now);
            example_tops_row(t, e, spin_now, s->top_top_contacts);
        }
    }
    spins(s, spin_now);
    example_tops_summary(&range, k_spin0, spin_now, s->top_top_contacts);
    return 0;
}

int main(int argc, char **argv)
{
    example_tops_args args;
    if (!parse_args(argc, argv, &args)) return 1;
    dInitODE2(0);
    dAllocateODEDataForThread(dAllocateMaskAll);
    scene s;
    build_scene(&s);
    emg_error err;
    emg_error_clear(&err);
    emg_ode_gyros *gyros = NULL;
    emg_model models[TOP_COUNT];
    if (args.use_emgyro && add_emgyro(&s, models, &gyros, &err) != 0) goto fail;
    switch (simulate(&s, &args, gyros, &err)) {
    case 0: break;
    case 1: goto fail;
    default: return 1;
    }

    emg_ode_gyros_destroy(gyros); /* emgyro: before the bodies go */
    dJointGroupDestroy(s.contacts);
    dSpaceDestroy(s.space);
    dWorldDestroy(s.world);
    dCloseODE();
    return 0;
fail:
    fprintf(stderr, "ode_tops: %s: %s\n", err.field, err.message);
    return 1;
}
