/* emgyro/rotation.h: quaternions, rotation matrices and z-x-z Euler angles.
 *
 * Conventions (used by the whole library):
 * - A quaternion is double[4] = (w, x, y, z), scalar first, unit length,
 *   the rotation from BODY to WORLD: v_world = q v_body q^*. This is ODE's
 *   dQuaternion order; Bullet's btQuaternion is (x, y, z, w).
 * - A rotation matrix is double[9], row-major, body to world:
 *   v_world[i] = sum_j R[3 i + j] v_body[j].
 * - Euler angles are double[3] = (psi, theta, phi), z-x-z (Goldstein):
 *   R = Rz(psi) Rx(theta) Rz(phi); psi precession about world Z, theta
 *   nutation, phi proper rotation about the body z axis. Radians.
 */
#ifndef EMGYRO_ROTATION_H
#define EMGYRO_ROTATION_H

#include "emgyro/export.h"

#ifdef __cplusplus
extern "C" {
#endif

/* pi, to double precision; the one definition the library and its users share. */
#define EMG_PI 3.14159265358979323846

/* Quaternion (body to world) of the z-x-z Euler angles euler = (psi, theta, phi) [rad]. */
EMG_API void emg_quat_from_euler(const double euler[3], double q_out[4]);

/* z-x-z Euler angles (psi, theta, phi) [rad] of a unit quaternion, theta in
 * [0, pi], psi and phi in (-pi, pi]. At theta = 0 or pi only psi + phi
 * (resp. psi - phi) is defined: phi is then set to 0. */
EMG_API void emg_euler_from_quat(const double q[4], double euler_out[3]);

/* Rotation matrix (row-major, body to world) of the z-x-z Euler angles [rad]. */
EMG_API void emg_mat_from_euler(const double euler[3], double R_out[9]);

/* Rotation matrix (row-major, body to world) of a unit quaternion. */
EMG_API void emg_mat_from_quat(const double q[4], double R_out[9]);

/* Unit quaternion (w >= 0) of a proper rotation matrix (row-major, body to world). */
EMG_API void emg_quat_from_mat(const double R[9], double q_out[4]);

/* Hamilton product out = a * b. `out` may alias neither input. */
EMG_API void emg_quat_mul(const double a[4], const double b[4], double out[4]);

/* Normalize q in place; returns its norm before normalizing (0 leaves q unchanged). */
EMG_API double emg_quat_normalize(double q[4]);

/* v_world = R(q) v_body. `v_world` may alias `v_body`. */
EMG_API void emg_quat_rotate(const double q[4], const double v_body[3], double v_world[3]);

/* v_body = R(q)^T v_world. `v_body` may alias `v_world`. */
EMG_API void emg_quat_rotate_inv(const double q[4], const double v_world[3], double v_body[3]);

/* Angle [rad] nearest to `previous` that equals `wrapped` modulo 2 pi: used
 * to print psi and phi as continuous functions of time. */
EMG_API double emg_angle_unwrap(double previous, double wrapped);

/* Angle [rad, in [0, pi]] between the body z (symmetry) axes of two
 * orientations q_a and q_b (unit quaternions, body to world), computed as
 * atan2(|a x b|, a . b) from the two world axes a and b: accurate at every
 * angle (the chord |a - b| and acos(a . b) lose digits near 0 and pi).
 * The project's axis error. */
EMG_API double emg_axis_angle(const double q_a[4], const double q_b[4]);

/* 3-vector helpers: out = a x b (out may not alias), a . b, |a|. */
EMG_API void emg_vec3_cross(const double a[3], const double b[3], double out[3]);
EMG_API double emg_vec3_dot(const double a[3], const double b[3]);
EMG_API double emg_vec3_norm(const double a[3]);

#ifdef __cplusplus
}
#endif
#endif
