#include <math.h>
#include "emgyro/rotation.h"

#include "kernel.h"

void emg_vec3_cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

double emg_vec3_dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

double emg_vec3_norm(const double a[3]) { return sqrt(emg_vec3_dot(a, a)); }

void emg_quat_mul(const double a[4], const double b[4], double out[4])
{
    out[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    out[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    out[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    out[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

double emg_quat_normalize(double q[4])
{
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (n > 0.0) {
        for (int i = 0; i < 4; ++i) q[i] /= n;
    }
    return n;
}

void emg_quat_from_euler(const double euler[3], double q_out[4])
{
    /* q = qz(psi) qx(theta) qz(phi) */
    double cpsi = cos(0.5 * euler[0]), spsi = sin(0.5 * euler[0]);
    double cth = cos(0.5 * euler[1]), sth = sin(0.5 * euler[1]);
    double cphi = cos(0.5 * euler[2]), sphi = sin(0.5 * euler[2]);
    double qz1[4] = {cpsi, 0.0, 0.0, spsi};
    double qx[4] = {cth, sth, 0.0, 0.0};
    double qz2[4] = {cphi, 0.0, 0.0, sphi};
    double tmp[4];
    emg_quat_mul(qz1, qx, tmp);
    emg_quat_mul(tmp, qz2, q_out);
}

void emg_mat_from_quat(const double q[4], double R[9]) { kernel_mat_from_quat(q, R); }

void emg_mat_from_euler(const double euler[3], double R[9])
{
    double cps = cos(euler[0]), sps = sin(euler[0]);
    double cth = cos(euler[1]), sth = sin(euler[1]);
    double cph = cos(euler[2]), sph = sin(euler[2]);
    /* Rz(psi) Rx(theta) Rz(phi), Goldstein's z-x-z, body to world */
    R[0] = cps * cph - sps * cth * sph;
    R[1] = -cps * sph - sps * cth * cph;
    R[2] = sps * sth;
    R[3] = sps * cph + cps * cth * sph;
    R[4] = -sps * sph + cps * cth * cph;
    R[5] = -cps * sth;
    R[6] = sth * sph;
    R[7] = sth * cph;
    R[8] = cth;
}

void emg_quat_from_mat(const double R[9], double q[4])
{
    /* Shepperd's method: pick the largest of the four squared components. */
    double tr = R[0] + R[4] + R[8];
    if (tr >= R[0] && tr >= R[4] && tr >= R[8]) {
        double s = 2.0 * sqrt(1.0 + tr);
        q[0] = 0.25 * s;
        q[1] = (R[7] - R[5]) / s;
        q[2] = (R[2] - R[6]) / s;
        q[3] = (R[3] - R[1]) / s;
    } else if (R[0] >= R[4] && R[0] >= R[8]) {
        double s = 2.0 * sqrt(1.0 + R[0] - R[4] - R[8]);
        q[0] = (R[7] - R[5]) / s;
        q[1] = 0.25 * s;
        q[2] = (R[1] + R[3]) / s;
        q[3] = (R[2] + R[6]) / s;
    } else if (R[4] >= R[8]) {
        double s = 2.0 * sqrt(1.0 + R[4] - R[0] - R[8]);
        q[0] = (R[2] - R[6]) / s;
        q[1] = (R[1] + R[3]) / s;
        q[2] = 0.25 * s;
        q[3] = (R[5] + R[7]) / s;
    } else {
        double s = 2.0 * sqrt(1.0 + R[8] - R[0] - R[4]);
        q[0] = (R[3] - R[1]) / s;
        q[1] = (R[2] + R[6]) / s;
        q[2] = (R[5] + R[7]) / s;
        q[3] = 0.25 * s;
    }
    if (q[0] < 0.0)
        for (int i = 0; i < 4; ++i) q[i] = -q[i];
    emg_quat_normalize(q);
}

void emg_euler_from_quat(const double q[4], double euler_out[3])
{
    double R[9];
    emg_mat_from_quat(q, R);
    /* R[8] = cos th, R[2] = sps sth, R[5] = -cps sth, R[6] = sth sph, R[7] = sth cph */
    double sth = hypot(R[6], R[7]);
    double th = atan2(sth, R[8]);
    double psi, phi;
    if (sth > 1e-12) {
        psi = atan2(R[2], -R[5]);
        phi = atan2(R[6], R[7]);
    } else {
        /* gimbal lock: R = Rz(psi +/- phi); put it all in psi */
        phi = 0.0;
        psi = atan2(R[3], R[0]);
    }
    euler_out[0] = psi;
    euler_out[1] = th;
    euler_out[2] = phi;
}

void emg_quat_rotate(const double q[4], const double v[3], double out[3])
{
    /* v' = v + 2 w (u x v) + 2 u x (u x v), u = vector part */
    const double u[3] = {q[1], q[2], q[3]};
    double t[3], t2[3];
    emg_vec3_cross(u, v, t);
    for (int i = 0; i < 3; ++i) t[i] *= 2.0;
    emg_vec3_cross(u, t, t2);
    double r[3];
    for (int i = 0; i < 3; ++i) r[i] = v[i] + q[0] * t[i] + t2[i];
    for (int i = 0; i < 3; ++i) out[i] = r[i];
}

void emg_quat_rotate_inv(const double q[4], const double v[3], double out[3])
{
    const double qc[4] = {q[0], -q[1], -q[2], -q[3]};
    emg_quat_rotate(qc, v, out);
}

double emg_angle_unwrap(double previous, double wrapped)
{
    const double two_pi = 6.283185307179586476925286766559;
    double k = nearbyint((previous - wrapped) / two_pi);
    return wrapped + k * two_pi;
}

double emg_axis_angle(const double q_a[4], const double q_b[4])
{
    static const double z_body[3] = {0.0, 0.0, 1.0};
    double a[3], b[3], c[3];
    emg_quat_rotate(q_a, z_body, a);
    emg_quat_rotate(q_b, z_body, b);
    emg_vec3_cross(a, b, c);
    return atan2(emg_vec3_norm(c), emg_vec3_dot(a, b));
}
