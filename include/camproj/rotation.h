/**
 * @file camproj/rotation.h
 * @brief 3x3 rotation matrices: elementary rotations, axis-angle and rotation vectors
 *        (Rodrigues, with OpenCV's cv::Rodrigues convention), and unit quaternions.
 *
 * A rotation vector r = theta * a has the unit axis a as its direction and the angle theta
 * (radians, >= 0) as its length, exactly like OpenCV's rvec. Conversions from a matrix back
 * to axis-angle are accurate near theta = 0 (no division by sin(theta)) and near theta = pi
 * (the axis is taken from the symmetric part of R). At theta = pi exactly, r and -r are the
 * same rotation; camproj returns the one whose first non-zero component is positive.
 *
 * Inputs documented as rotation matrices must be orthonormal with determinant +1 within
 * 1e-6 (max |R^T R - I|); others give INVALID_ARGUMENT.
 *
 * Thread-safety: safe (pure functions).
 */
#ifndef CAMPROJ_ROTATION_H
#define CAMPROJ_ROTATION_H

#include "camproj/status.h"
#include "camproj/types.h"

#ifdef __cplusplus
extern "C" {
#endif

CAMPROJ_API camproj_status camproj_rotation_x(double angle, camproj_mat3 *out);
CAMPROJ_API camproj_status camproj_rotation_y(double angle, camproj_mat3 *out);
CAMPROJ_API camproj_status camproj_rotation_z(double angle, camproj_mat3 *out);

/** Rodrigues' formula about a non-zero axis (normalised here). */
CAMPROJ_API camproj_status camproj_rotation_from_axis_angle(camproj_vec3 axis, double angle,
                                                            camproj_mat3 *out);
/** Unit axis and angle in [0, pi] of a rotation matrix. For the identity the axis is (0,0,1). */
CAMPROJ_API camproj_status camproj_rotation_to_axis_angle(camproj_mat3 r, camproj_vec3 *axis,
                                                          double *angle);

/** Rotation matrix from an OpenCV-style rotation vector (cv::Rodrigues, vector -> matrix). */
CAMPROJ_API camproj_status camproj_rotation_from_rvec(camproj_vec3 rvec, camproj_mat3 *out);
/** Rotation vector of a rotation matrix (cv::Rodrigues, matrix -> vector). */
CAMPROJ_API camproj_status camproj_rotation_to_rvec(camproj_mat3 r, camproj_vec3 *out);

/**
 * Rotation matrix of a quaternion. The quaternion is normalised first (so any non-zero
 * multiple works); a zero or non-finite quaternion gives INVALID_ARGUMENT.
 */
CAMPROJ_API camproj_status camproj_rotation_from_quaternion(camproj_quat q, camproj_mat3 *out);
/** Unit quaternion of a rotation matrix, with w >= 0 (Shepperd's method, accurate everywhere). */
CAMPROJ_API camproj_status camproj_rotation_to_quaternion(camproj_mat3 r, camproj_quat *out);

/** Checks that `r` is a rotation (orthonormal, det +1, within 1e-6). OK or INVALID_ARGUMENT. */
CAMPROJ_API camproj_status camproj_rotation_validate(camproj_mat3 r);

#ifdef __cplusplus
}
#endif

#endif
