/* Private to libemgyro: the hot arithmetic of the torque sum and the
 * equations of motion as inline functions, so that emg_torque_terms,
 * emg_motion_rhs_quat and the RK4 stages share one copy of it (and give
 * the same bits) without a call per rotation matrix, cross product or
 * quaternion product. */
#ifndef EMGYRO_KERNEL_H
#define EMGYRO_KERNEL_H

#include "emgyro/model.h"
#include "emgyro/torque.h"

/* Inlined at every call, whatever the compiler's size heuristics say, so
 * that a caller's constant arguments (the terms) fold into straight-line
 * code. */
#if defined(__GNUC__)
#define KERNEL_INLINE static inline __attribute__((always_inline))
#else
#define KERNEL_INLINE static inline
#endif

/* R (body to world, row-major) of a unit quaternion (w, x, y, z); emg_mat_from_quat is this. */
static inline void kernel_mat_from_quat(const double q[4], double R[9])
{
    const double w = q[0], x = q[1], y = q[2], z = q[3];
    R[0] = 1.0 - 2.0 * (y * y + z * z);
    R[1] = 2.0 * (x * y - w * z);
    R[2] = 2.0 * (x * z + w * y);
    R[3] = 2.0 * (x * y + w * z);
    R[4] = 1.0 - 2.0 * (x * x + z * z);
    R[5] = 2.0 * (y * z - w * x);
    R[6] = 2.0 * (x * z - w * y);
    R[7] = 2.0 * (y * z + w * x);
    R[8] = 1.0 - 2.0 * (x * x + y * y);
}

/* The torque terms `terms` in one pass, body axes, about O. A world vector v
 * has body components v_body[j] = sum_i R[3i + j] v[i]; gamma = the third
 * row of R. The per-term functions of torque.c are the independent vector
 * forms this is tested against. */
KERNEL_INLINE void kernel_torque_terms(const emg_model *model, const emg_state *state, unsigned terms, double out[3])
{
    double R[9];
    kernel_mat_from_quat(state->q, R);
    const double *w = state->w_body;
    /* each term apart, then one sum (a tree: the terms do not wait for each other) */
    double gx = 0.0, gy = 0.0, nx = 0.0, ny = 0.0, nz = 0.0, lx = 0.0, ly = 0.0, dx = 0.0, dy = 0.0, dz = 0.0;
    if (terms & EMG_TERM_GRAVITY) { /* k (g2, -g1, 0) */
        gx = model->k * R[7];
        gy = -model->k * R[6];
    }
    if ((terms & EMG_TERM_NEWTONIAN) && model->N != 0.0) { /* N c x (I c) */
        const double *d = model->newtonian_dir_world, *I = model->inertia_body;
        double c0 = R[0] * d[0] + R[3] * d[1] + R[6] * d[2];
        double c1 = R[1] * d[0] + R[4] * d[1] + R[7] * d[2];
        double c2 = R[2] * d[0] + R[5] * d[1] + R[8] * d[2];
        nx = model->N * (I[2] - I[1]) * (c1 * c2);
        ny = model->N * (I[0] - I[2]) * (c2 * c0);
        nz = model->N * (I[1] - I[0]) * (c0 * c1);
    }
    if ((terms & EMG_TERM_LORENTZ) && model->def.charge != 0.0) {
        /* r_Q x Q ((w x r_Q) x B) = Q l^2 B_z,body (wy, -wx, 0) for r_Q = (0, 0, l) */
        const double *B = model->field_world;
        double l = model->def.charge_offset;
        double a = model->def.charge * l * l * (R[2] * B[0] + R[5] * B[1] + R[8] * B[2]);
        lx = a * w[1];
        ly = -a * w[0];
    }
    if (terms & EMG_TERM_DISSIPATIVE) {
        dx = -model->def.I1 * w[0];
        dy = -model->def.I1 * w[1];
        dz = model->def.tau3 - model->def.I3 * w[2];
    }
    out[0] = (gx + nx) + (lx + dx);
    out[1] = (gy + ny) + (ly + dy);
    out[2] = nz + dz;
    if ((terms & EMG_TERM_PERTURB) && model->def.perturb) model->def.perturb(model, state, out, model->def.perturb_ctx);
}

/* The inertia constants of Euler's equations, I = diag(A, A, C): folded
 * once per step (RK4) or call, so the stages multiply instead of divide. */
typedef struct kernel_inertia {
    double c_minus_a; /* kg m^2: C - A */
    double inv_a;     /* 1/kg m^2: 1 / A */
    double inv_c;     /* 1/kg m^2: 1 / C */
} kernel_inertia;

static inline kernel_inertia kernel_inertia_of(const emg_model *model)
{
    const double *I = model->inertia_body;
    kernel_inertia k = {I[2] - I[0], 1.0 / I[0], 1.0 / I[2]};
    return k;
}

/* Euler's equations dw = I^-1 (torque - w x I w) for the symmetric body
 * I = diag(A, A, C), where w x I w = (C - A) wz (wy, -wx, 0). */
static inline void kernel_euler_equations(const kernel_inertia *k, const double w[3], const double torque[3],
                                          double dw[3])
{
    const double a = k->c_minus_a * w[2];
    dw[0] = (torque[0] - a * w[1]) * k->inv_a;
    dw[1] = (torque[1] + a * w[0]) * k->inv_a;
    dw[2] = torque[2] * k->inv_c;
}

/* The rate of q doubled: dq2 = q * (0, w) = 2 dq (RK4 folds the 1/2 into its
 * step factors, exactly: a product by a power of two). emg_quat_mul(q, (0,
 * w)) without its products by the zero scalar part (x + 0 * y = x). */
static inline void kernel_quat_rate2(const double q[4], const double w[3], double dq2[4])
{
    dq2[0] = -q[1] * w[0] - q[2] * w[1] - q[3] * w[2];
    dq2[1] = q[0] * w[0] + q[2] * w[2] - q[3] * w[1];
    dq2[2] = q[0] * w[1] - q[1] * w[2] + q[3] * w[0];
    dq2[3] = q[0] * w[2] + q[1] * w[1] - q[2] * w[0];
}

/* The quaternion form: dq = q * (0, w) / 2, dw from every torque term at `state`. */
static inline void kernel_rhs_quat(const emg_model *model, const kernel_inertia *k, const emg_state *state,
                                   double dq[4], double dw[3])
{
    double torque[3];
    kernel_torque_terms(model, state, EMG_TERM_ALL, torque);
    kernel_euler_equations(k, state->w_body, torque, dw);
    kernel_quat_rate2(state->q, state->w_body, dq);
    for (int i = 0; i < 4; ++i) dq[i] *= 0.5;
}

#endif
