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
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <ode/ode.h>
#include "emgyro/emgyro.h"
#include "emgyro/ode.h"

#define TOP_COUNT 3
#define MAX_CONTACTS 8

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
    dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
    if (ba && bb && dAreConnected(ba, bb)) return;
    dContact c[MAX_CONTACTS];
    int n = dCollide(a, b, MAX_CONTACTS, &c[0].geom, sizeof c[0]);
    if (ba && bb && dGeomGetClass(a) == dCylinderClass && dGeomGetClass(b) == dCylinderClass) s->top_top_contacts += n;
    for (int i = 0; i < n; ++i) {
        c[i].surface.mode = dContactApprox1 | dContactSoftCFM | dContactBounce;
        c[i].surface.mu = 0.1;
        c[i].surface.soft_cfm = 1e-6;
        c[i].surface.bounce = 0.2;
        c[i].surface.bounce_vel = 0.05;
        dJointID j = dJointCreateContact(s->world, s->contacts, &c[i]);
        dJointAttach(j, ba, bb);
    }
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

static int parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || end == s || *end) return 0;
    *out = v;
    return 1;
}

int main(int argc, char **argv)
{
    long steps = 3000;
    double h = 1e-3;
    int use_emgyro = 1;
    for (int i = 1; i < argc; ++i) {
        double v;
        if (!strcmp(argv[i], "--steps") && i + 1 < argc && parse_double(argv[i + 1], &v) && v >= 1 && v <= 1e7 &&
            v == floor(v)) {
            steps = (long)v;
            ++i;
        } else if (!strcmp(argv[i], "--h") && i + 1 < argc && parse_double(argv[i + 1], &v) && v > 0 && v <= 0.01) {
            h = v;
            ++i;
        } else if (!strcmp(argv[i], "--no-emgyro")) {
            use_emgyro = 0;
        } else {
            fprintf(stderr,
                    "ode_tops: bad argument '%s' (allowed: --steps N with 1 <= N <= 1e7, --h SECONDS "
                    "with 0 < h <= 0.01, --no-emgyro)\n",
                    argv[i]);
            return 1;
        }
    }
    /* a top: a disc (radius, thickness, mass) whose centre of mass is `stem` above a small spherical tip */
    const double g = 9.81, radius = 0.04, thickness = 0.01, mass = 0.2, stem = 0.04, tip = 0.003;

    /* ---- an existing ODE scene ---- */
    dInitODE2(0);
    dAllocateODEDataForThread(dAllocateMaskAll);
    scene s;
    memset(&s, 0, sizeof s);
    s.world = dWorldCreate();
    dWorldSetGravity(s.world, 0, 0, -g);
    dWorldSetERP(s.world, 0.2);
    dWorldSetCFM(s.world, 1e-9);
    s.space = dHashSpaceCreate(0);
    s.contacts = dJointGroupCreate(0);
    s.floor = dCreatePlane(s.space, 0, 0, 1, 0);
    const double start[TOP_COUNT][2] = {{0.0, 0.0}, {0.1, 0.01}, {-0.2, 0.2}};
    const double slide[TOP_COUNT][2] = {{0.0, 0.0}, {-0.4, 0.0}, {0.0, 0.0}}; /* top 1 slides into top 0 */
    const double tilt[TOP_COUNT] = {0.05, 0.1, 0.15};
    const double spin0[TOP_COUNT] = {150.0, -120.0, 130.0};
    for (int i = 0; i < TOP_COUNT; ++i) {
        s.top[i] = dBodyCreate(s.world);
        dMass m;
        dMassSetCylinderTotal(&m, mass, 3, radius, thickness);
        dBodySetMass(s.top[i], &m);
        dMatrix3 R;
        dRFromAxisAndAngle(R, 1, 0.3 * i, 0, tilt[i]);
        dBodySetRotation(s.top[i], R);
        /* the tip's lowest point on the floor */
        double up = stem + tip;
        dBodySetPosition(s.top[i], start[i][0] + R[2] * up, start[i][1] + R[6] * up, tip + R[10] * stem);
        dBodySetLinearVel(s.top[i], slide[i][0], slide[i][1], 0);
        dBodySetAngularVel(s.top[i], R[2] * spin0[i], R[6] * spin0[i], R[10] * spin0[i]);
        dBodySetGyroscopicMode(s.top[i], 1);
        s.top_disc[i] = dCreateCylinder(s.space, radius, thickness);
        dGeomSetBody(s.top_disc[i], s.top[i]);
        s.top_tip[i] = dCreateSphere(s.space, tip);
        dGeomSetBody(s.top_tip[i], s.top[i]);
        dGeomSetOffsetPosition(s.top_tip[i], 0, 0, -stem);
    }

    /* ---- emgyro: charged tops in a vertical field, in a handful of lines ---- */
    emg_error err;
    emg_error_clear(&err);
    emg_ode_gyros *gyros = NULL;
    emg_model models[TOP_COUNT];
    if (use_emgyro) {
        if (emg_ode_gyros_create(s.world, &gyros, &err) != EMG_OK) goto fail;
        for (int i = 0; i < TOP_COUNT; ++i) {
            emg_model_def def = emg_model_def_default();
            /* O at the tip's centre: the centre of mass is `stem` up the axis */
            if (emg_ode_model_def_from_body(s.top[i], stem, &def, &err) != EMG_OK) goto fail;
            def.gravity = g;
            def.charge = 0.5 * (i + 1); /* C */
            def.charge_offset = stem;   /* m: at the disc's centre */
            def.field_world[2] = 1.0;   /* T */
            if (emg_model_init(&models[i], &def, &err) != EMG_OK) goto fail;
            emg_ode_attach_def ad = emg_ode_attach_def_default();
            ad.model = &models[i];
            ad.body = s.top[i];
            ad.fixed = 0; /* free: it spins on the floor */
            if (emg_ode_attach(gyros, &ad, NULL, &err) != EMG_OK) goto fail;
        }
    }

    /* ---- the ordinary simulation loop ---- */
    double e0 = total_energy(&s, g), e_max = e0, e_min = e0, t = 0.0;
    printf("tops=%d h=%.17g steps=%ld emgyro=%d\n", TOP_COUNT, h, steps, use_emgyro);
    printf("energy_initial=%.17g\n", e0);
    for (long k = 0; k < steps; ++k) {
        dSpaceCollide(s.space, &s, near_callback);
        if (use_emgyro && emg_ode_apply(gyros, t, &err) != EMG_OK) goto fail; /* emgyro: before each step */
        dWorldStep(s.world, h);
        dJointGroupEmpty(s.contacts);
        t += h;
        double e = total_energy(&s, g);
        if (!isfinite(e)) {
            fprintf(stderr, "ode_tops: the energy is not finite at t = %.17g s\n", t);
            return 1;
        }
        e_max = fmax(e_max, e);
        e_min = fmin(e_min, e);
        if ((k + 1) % 100 == 0)
            printf("row t=%.17g energy=%.17g spin0=%.17g spin1=%.17g spin2=%.17g top_top_contacts=%ld\n", t, e,
                   spin(s.top[0]), spin(s.top[1]), spin(s.top[2]), s.top_top_contacts);
    }
    printf("energy_max=%.17g\nenergy_min=%.17g\n", e_max, e_min);
    for (int i = 0; i < TOP_COUNT; ++i)
        printf("spin_initial%d=%.17g\nspin_final%d=%.17g\n", i, spin0[i], i, spin(s.top[i]));
    printf("top_top_contacts=%ld\n", s.top_top_contacts);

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
