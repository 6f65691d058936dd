/* emgyro/body.h: emg_body_def_set_inertia, the principal moments and axes of
 * an inertia tensor (as engines that store the full tensor give it) by the
 * cyclic Jacobi method. */
#include <math.h>
#include <string.h>
#include "emgyro/emgyro.h"

/* Jacobi sweeps allowed: a 3 x 3 symmetric matrix converges quadratically, in 4 to 6 sweeps to round-off. */
#define JACOBI_MAX_SWEEPS 64

/* One Jacobi rotation in the (p, r) plane zeroing a[p][r]: a = J^T a J, v = v J (row-major 3 x 3). */
static void jacobi_rotate(double a[9], double v[9], int p, int r)
{
    const double apr = a[3 * p + r];
    const double theta = (a[3 * r + r] - a[3 * p + p]) / (2.0 * apr);
    /* the smaller root of t^2 + 2 theta t - 1 = 0 (rotation angle <= pi/4): stable */
    const double t = (theta >= 0.0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1.0));
    const double c = 1.0 / sqrt(t * t + 1.0), s = t * c;
    for (int k = 0; k < 3; ++k) { /* columns p and r: a J */
        const double akp = a[3 * k + p], akr = a[3 * k + r];
        a[3 * k + p] = c * akp - s * akr;
        a[3 * k + r] = s * akp + c * akr;
    }
    for (int k = 0; k < 3; ++k) { /* rows p and r: J^T (a J) */
        const double apk = a[3 * p + k], ark = a[3 * r + k];
        a[3 * p + k] = c * apk - s * ark;
        a[3 * r + k] = s * apk + c * ark;
    }
    a[3 * p + r] = a[3 * r + p] = 0.0;
    for (int k = 0; k < 3; ++k) {
        const double vkp = v[3 * k + p], vkr = v[3 * k + r];
        v[3 * k + p] = c * vkp - s * vkr;
        v[3 * k + r] = s * vkp + c * vkr;
    }
}

/* The eigenvalues d and orthonormal eigenvectors (the columns of v) of the symmetric a (destroyed). */
static void jacobi_eigen(double a[9], double v[9], double d[3])
{
    memset(v, 0, 9 * sizeof *v);
    v[0] = v[4] = v[8] = 1.0;
    for (int sweep = 0; sweep < JACOBI_MAX_SWEEPS; ++sweep) {
        const double off = fabs(a[1]) + fabs(a[2]) + fabs(a[5]);
        const double diag = fabs(a[0]) + fabs(a[4]) + fabs(a[8]);
        if (off == 0.0 || off <= 1e-300 || diag + off == diag) break;
        for (int p = 0; p < 2; ++p)
            for (int r = p + 1; r < 3; ++r)
                if (a[3 * p + r] != 0.0) jacobi_rotate(a, v, p, r);
    }
    for (int i = 0; i < 3; ++i) d[i] = a[4 * i];
}

emg_status emg_body_def_set_inertia(emg_body_def *def, const double inertia_body[9], emg_error *err)
{
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "emg_body_def_set_inertia: the def is NULL");
    if (!inertia_body)
        return emg_fail(err, EMG_ERR_INVALID, "inertia_body", "emg_body_def_set_inertia: the inertia tensor is NULL");
    double scale = 0.0;
    for (int i = 0; i < 9; ++i) {
        if (!isfinite(inertia_body[i]))
            return emg_fail(err, EMG_ERR_INVALID, "inertia_body",
                            "emg_body_def_set_inertia: inertia_body[%d] = %g kg m^2 is not finite", i, inertia_body[i]);
        scale = fmax(scale, fabs(inertia_body[i]));
    }
    for (int i = 0; i < 3; ++i)
        for (int j = i + 1; j < 3; ++j)
            if (!(fabs(inertia_body[3 * i + j] - inertia_body[3 * j + i]) <= EMG_BODY_ROUNDOFF * scale))
                return emg_fail(err, EMG_ERR_INVALID, "inertia_body",
                                "emg_body_def_set_inertia: the tensor is not symmetric: inertia_body[%d][%d] = %.17g "
                                "but [%d][%d] = %.17g kg m^2 (allowed: equal within %g of the largest entry)",
                                i, j, inertia_body[3 * i + j], j, i, inertia_body[3 * j + i], EMG_BODY_ROUNDOFF);
    double a[9], v[9], d[3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) a[3 * i + j] = 0.5 * (inertia_body[3 * i + j] + inertia_body[3 * j + i]);
    jacobi_eigen(a, v, d);
    for (int i = 0; i < 3; ++i)
        if (!(d[i] > 0.0))
            return emg_fail(err, EMG_ERR_INVALID, "inertia_body",
                            "emg_body_def_set_inertia: the tensor's principal moment %d is %.17g kg m^2 (allowed: > 0, "
                            "a positive definite tensor)",
                            i, d[i]);
    /* right-handed: e3 = e1 x e2 (a Jacobi product of rotations has det +1; this guards the round-off sign) */
    const double det = v[0] * (v[4] * v[8] - v[5] * v[7]) - v[1] * (v[3] * v[8] - v[5] * v[6]) +
        v[2] * (v[3] * v[7] - v[4] * v[6]);
    if (det < 0.0)
        for (int k = 0; k < 3; ++k) v[3 * k + 2] = -v[3 * k + 2];
    memcpy(def->principal_moments, d, sizeof d);
    memcpy(def->principal_axes_body, v, sizeof v);
    emg_error_clear(err);
    return EMG_OK;
}
