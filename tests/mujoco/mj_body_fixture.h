/* Shared helpers for the tests of the MuJoCo any-body path (header-only):
 * a deterministic state for any model, the body def of a body with the
 * user's fields, and the independent truth: the loads computed here by hand
 * from MuJoCo's own xipos/ximat and the velocity of a site or geom at
 * the charge (mj_objectVelocity of it), put in by mj_applyFT. */
#ifndef MJ_BODY_FIXTURE_H
#define MJ_BODY_FIXTURE_H

#include <math.h>
#include <stdlib.h>
#include "emg_test.h"
#include "emgyro/emgyro.h"
#include "emgyro/mujoco_body.h"

/* The user's fields the tests give every body. */
typedef struct mjb_user {
    double charge, field[3];
    double lambda, centre[3];
    double damping[3], torque[3];
} mjb_user;

static inline mjb_user mjb_user_default(void)
{
    mjb_user u = {0.7, {0.3, -0.4, 1.1}, 2.5, {3.0, -2.0, 4.0}, {0.05, 0.02, 0.09}, {0.01, -0.03, 0.02}};
    return u;
}

/* A state away from every symmetry: each hinge/slide qpos and every qvel
 * from sines; ball and free quaternions a fixed unit quaternion. */
static inline void mjb_set_state(const mjModel *m, mjData *d)
{
    mj_resetData(m, d);
    for (int j = 0; j < m->njnt; ++j) {
        int a = m->jnt_qposadr[j], t = m->jnt_type[j];
        if (t == mjJNT_HINGE || t == mjJNT_SLIDE) d->qpos[a] = 0.8 * sin(1.7 * j + 0.3);
        if (t == mjJNT_FREE) {
            d->qpos[a] += 0.1;
            d->qpos[a + 1] -= 0.2;
            a += 3;
        }
        if (t == mjJNT_FREE || t == mjJNT_BALL) {
            double q[4] = {0.8, 0.3, -0.4, 0.2}, n = sqrt(0.64 + 0.09 + 0.16 + 0.04);
            for (int k = 0; k < 4; ++k) d->qpos[a + k] = q[k] / n;
        }
    }
    for (int i = 0; i < m->nv; ++i) d->qvel[i] = 1.3 * sin(2.1 * i + 0.7) + 0.4;
}

/* The charge's point: a site or a geom of the body (its frame origin). */
typedef struct mjb_point {
    int type; /* mjOBJ_SITE or mjOBJ_GEOM */
    int id;
} mjb_point;

static inline int mjb_point_body(const mjModel *m, mjb_point p)
{
    return p.type == mjOBJ_SITE ? m->site_bodyid[p.id] : m->geom_bodyid[p.id];
}

/* The point in its body's frame [m] and in the world [m] at d's state. */
static inline const mjtNum *mjb_point_body_pos(const mjModel *m, mjb_point p)
{
    return p.type == mjOBJ_SITE ? m->site_pos + 3 * p.id : m->geom_pos + 3 * p.id;
}

static inline const mjtNum *mjb_point_world(const mjData *d, mjb_point p)
{
    return p.type == mjOBJ_SITE ? d->site_xpos + 3 * p.id : d->geom_xpos + 3 * p.id;
}

/* The body def of body b (the model's fields) with the user's, the charge at point `p`. */
static inline emg_body_def mjb_def(const mjModel *m, int b, mjb_point p, const mjb_user *u)
{
    emg_body_def def = emg_body_def_default();
    emg_error err;
    assert_int_equal(emg_mujoco_body_def_from_body(m, b, &def, &err), EMG_OK);
    assert_int_equal(mjb_point_body(m, p), b);
    def.charge = u->charge;
    for (int k = 0; k < 3; ++k) {
        def.charge_body[k] = mjb_point_body_pos(m, p)[k];
        def.field_world[k] = u->field[k];
        def.newtonian_centre_world[k] = u->centre[k];
        def.damping[k] = u->damping[k];
        def.torque_principal[k] = u->torque[k];
    }
    def.newtonian_lambda = u->lambda;
    return def;
}

/* The truth of body b's generalized force at d's state, added to qfrc[nv]:
 * the Lorentz force at the point with the point's own velocity, and about G
 * the Newtonian couple (inertia ximat diag(body_inertia) ximat^T), the
 * dissipative couple along the columns of ximat and the constant couple,
 * each through mj_applyFT. */
static inline void mjb_truth(const mjModel *m, mjData *d, int b, mjb_point p, const mjb_user *u, mjtNum *qfrc)
{
    mjtNum vel[6], f[3], tau[3] = {0.0, 0.0, 0.0};
    mj_objectVelocity(m, d, p.type, p.id, vel, 0);
    const mjtNum *v = vel + 3, *B = u->field;
    f[0] = u->charge * (v[1] * B[2] - v[2] * B[1]);
    f[1] = u->charge * (v[2] * B[0] - v[0] * B[2]);
    f[2] = u->charge * (v[0] * B[1] - v[1] * B[0]);
    mj_applyFT(m, d, f, NULL, mjb_point_world(d, p), b, qfrc);
    const mjtNum *E = d->ximat + 9 * b, *G = d->xipos + 3 * b, *I = m->body_inertia + 3 * b;
    double n[3], R = 0.0;
    for (int k = 0; k < 3; ++k) {
        n[k] = u->centre[k] - G[k];
        R += n[k] * n[k];
    }
    R = sqrt(R);
    for (int k = 0; k < 3; ++k) n[k] /= R;
    double In[3] = {0.0, 0.0, 0.0}; /* I n = sum_i I_i (e_i . n) e_i */
    for (int i = 0; i < 3; ++i) {
        double e[3] = {E[i], E[3 + i], E[6 + i]}, en = e[0] * n[0] + e[1] * n[1] + e[2] * n[2];
        double we = vel[0] * e[0] + vel[1] * e[1] + vel[2] * e[2];
        for (int k = 0; k < 3; ++k) {
            In[k] += I[i] * en * e[k];
            tau[k] += -u->damping[i] * we * e[k] + u->torque[i] * e[k];
        }
    }
    double c = 3.0 * u->lambda / (R * R * R);
    tau[0] += c * (n[1] * In[2] - n[2] * In[1]);
    tau[1] += c * (n[2] * In[0] - n[0] * In[2]);
    tau[2] += c * (n[0] * In[1] - n[1] * In[0]);
    mj_applyFT(m, d, NULL, tau, G, b, qfrc);
}

#endif
