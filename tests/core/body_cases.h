/* The bodies and poses the tests of emgyro/body.h share (test_body.c, test_body_top.c): the hand-computed
 * asymmetric body, random bodies and poses, a symmetric top as an engine might store it. Header-only. */
#ifndef EMG_BODY_CASES_H
#define EMG_BODY_CASES_H

#include <stdlib.h>
#include <string.h>
#include "emg_test.h"
#include "emgyro/emgyro.h"

static inline double uniform(double lo, double hi) { return lo + (hi - lo) * ((double)rand() / (double)RAND_MAX); }

static inline double norm3(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

static inline emg_body make(const emg_body_def *d)
{
    emg_body b;
    emg_error err;
    if (emg_body_init(&b, d, &err) != EMG_OK) fail_msg("body: %s", err.message);
    return b;
}

static inline emg_body_loads loads_of(const emg_body *b, const emg_body_pose *p, unsigned terms)
{
    emg_body_loads l;
    emg_error err;
    if (emg_body_loads_terms(b, p, terms, &l, &err) != EMG_OK) fail_msg("loads: %s", err.message);
    return l;
}

static inline void assert_vec_near(const double a[3], const double b[3], double tol)
{
    for (int i = 0; i < 3; ++i) EMG_ASSERT_NEAR(a[i], b[i], tol);
}

/* The hand-computed body: m = 2, principal moments (1, 2, 2.5) along e1 = (0.6, 0.8, 0), e2 = (-0.8, 0.6, 0),
 * e3 = (0, 0, 1) (the body frame), G = (0, 0, 0.5), Q = 3 at (1, 0, 0), B = (0, 0, 0.5), lambda = 4,
 * damping (0.1, 0.2, 0.3), constant couple (0.01, 0.02, 0.03) in the principal axes, g = (0, -10, 0) (Y up)
 * as a force. Pose: origin (1, 2, 3), turned 90 degrees about world Z (body (a, b, c) is world (-b, a, c)),
 * v_origin = (1, 0, 0), w = (1, 0, 2), t = 0.5. */
static inline emg_body_def hand_def(void)
{
    emg_body_def d = emg_body_def_default();
    const double E[9] = {0.6, -0.8, 0.0, 0.8, 0.6, 0.0, 0.0, 0.0, 1.0};
    memcpy(d.principal_axes_body, E, sizeof E);
    d.mass = 2.0;
    d.principal_moments[0] = 1.0;
    d.principal_moments[1] = 2.0;
    d.principal_moments[2] = 2.5;
    d.com_body[2] = 0.5;
    d.charge = 3.0;
    d.charge_body[0] = 1.0;
    d.field_world[2] = 0.5;
    d.newtonian_lambda = 4.0;
    for (int i = 0; i < 3; ++i) {
        d.damping[i] = 0.1 * (i + 1);
        d.torque_principal[i] = 0.01 * (i + 1);
    }
    d.gravity_world[1] = -10.0;
    d.gravity_world[2] = 0.0;
    d.engine_applies_weight = 0;
    return d;
}

static inline emg_body_pose hand_pose(void)
{
    emg_body_pose p = {.t = 0.5,
                       .origin_world = {1.0, 2.0, 3.0},
                       .q = {sqrt(0.5), 0.0, 0.0, sqrt(0.5)},
                       .v_origin_world = {1.0, 0.0, 0.0},
                       .w_world = {1.0, 0.0, 2.0}};
    return p;
}

/* A random unit quaternion. */
static inline void random_quat(double q[4])
{
    for (int i = 0; i < 4; ++i) q[i] = uniform(-1.0, 1.0);
    (void)emg_quat_normalize(q);
}

static inline emg_body_pose random_pose(void)
{
    emg_body_pose p;
    p.t = uniform(0.0, 10.0);
    random_quat(p.q);
    for (int i = 0; i < 3; ++i) {
        p.origin_world[i] = uniform(-2.0, 2.0);
        p.v_origin_world[i] = uniform(-3.0, 3.0);
        p.w_world[i] = uniform(-30.0, 30.0);
    }
    return p;
}

/* The size of the loads' round-off: the sum of every term's force and couple, and the Lorentz force times the
 * charge's and G's distances from the origin (its moment about G is their difference). */
static inline double loads_scale(const emg_body *b, const emg_body_pose *p)
{
    static const unsigned terms[] = {EMG_TERM_GRAVITY, EMG_TERM_NEWTONIAN, EMG_TERM_LORENTZ, EMG_TERM_DISSIPATIVE};
    double scale = 0.0;
    for (int k = 0; k < 4; ++k) {
        const emg_body_loads l = loads_of(b, p, terms[k]);
        scale += norm3(l.force_world) + norm3(l.couple_world);
        if (terms[k] == EMG_TERM_LORENTZ)
            scale += norm3(l.force_world) * (norm3(b->def.charge_body) + norm3(b->def.com_body));
    }
    return scale;
}

/* An asymmetric body with its principal axes turned, everything general. */
static inline emg_body_def random_def(void)
{
    emg_body_def d = emg_body_def_default();
    double rot[4];
    random_quat(rot);
    emg_mat_from_quat(rot, d.principal_axes_body);
    d.mass = uniform(0.5, 3.0);
    d.principal_moments[0] = uniform(1.0, 2.0);
    d.principal_moments[1] = uniform(1.0, 2.0);
    d.principal_moments[2] = uniform(1.0, 2.0);
    for (int i = 0; i < 3; ++i) {
        d.com_body[i] = uniform(-0.5, 0.5);
        d.charge_body[i] = uniform(-1.0, 1.0);
        d.pivot_body[i] = uniform(-0.5, 0.5);
        d.field_world[i] = uniform(-1.0, 1.0);
        d.newtonian_centre_world[i] = uniform(5.0, 9.0);
        d.damping[i] = uniform(0.0, 0.5);
        d.torque_principal[i] = uniform(-0.5, 0.5);
        d.gravity_world[i] = uniform(-10.0, 10.0);
    }
    d.charge = uniform(-5.0, 5.0);
    d.newtonian_lambda = uniform(10.0, 100.0);
    d.has_pivot = rand() % 2;
    d.engine_applies_weight = rand() % 2;
    return d;
}

/* A symmetric top written as an engine might store it: the symmetry axis along principal axis 1 (moments
 * (1.2, 0.8, 0.8)), the principal axes turned by `rot` in the body frame, the body origin off G, the charge and
 * the pivot on the axis, field and Newtonian centre in general directions, damping (I3, I1, I1). */
static inline emg_body_def symmetric_def(const double rot[4], int has_pivot, const double gravity[3])
{
    emg_body_def d = emg_body_def_default();
    double R[9], e1[3], off[3] = {0.1, -0.2, 0.3};
    emg_mat_from_quat(rot, R);
    memcpy(d.principal_axes_body, R, sizeof R);
    for (int i = 0; i < 3; ++i) e1[i] = R[3 * i];
    d.mass = 1.5;
    d.principal_moments[0] = 1.2;
    d.principal_moments[1] = 0.8;
    d.principal_moments[2] = 0.8;
    for (int i = 0; i < 3; ++i) {
        d.com_body[i] = off[i];
        d.charge_body[i] = off[i] + 0.7 * e1[i];
        d.pivot_body[i] = off[i] - 0.25 * e1[i];
        d.gravity_world[i] = gravity[i];
    }
    d.has_pivot = has_pivot;
    d.charge = 4.0;
    d.field_world[0] = 0.3;
    d.field_world[1] = -0.7;
    d.field_world[2] = 0.4;
    d.newtonian_lambda = 30.0;
    d.newtonian_centre_world[0] = 1.0;
    d.newtonian_centre_world[1] = 2.5;
    d.newtonian_centre_world[2] = -5.0;
    d.damping[0] = 0.2;
    d.damping[1] = d.damping[2] = 0.3;
    d.torque_principal[0] = -0.4;
    d.engine_applies_weight = 0;
    return d;
}

#endif
