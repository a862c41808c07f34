/**
 * @file camproj/transform.h
 * @brief Homogeneous transforms: 4x4 for 3D points, 3x3 for 2D points.
 *
 * Constructors (translation T(t), scaling S(s), rotations about x/y/z and about any axis,
 * shear), composition, the general inverse, the cheap structured inverses
 * (T^-1 = T(-t), S^-1 = S(1/s), R^-1 = R^T, [R|t]^-1 = [R^T | -R^T t]), and rotation or
 * scaling about an arbitrary point, T(p) M T(-p).
 *
 * Angles are in radians; a positive angle turns counter-clockwise when looking from the
 * positive end of the axis towards the origin (right-hand rule). Matrices are row-major and
 * act on column vectors (see types.h).
 *
 * Every function validates its input: non-finite values give INVALID_ARGUMENT and leave
 * the output untouched. The structured inverses check that their input has the structure
 * they assume (within 1e-9, relative) and refuse other matrices with INVALID_ARGUMENT.
 *
 * Thread-safety: safe (pure functions).
 */
#ifndef CAMPROJ_TRANSFORM_H
#define CAMPROJ_TRANSFORM_H

#include "camproj/status.h"
#include "camproj/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- 3D (4x4) constructors ---- */
CAMPROJ_API camproj_mat4 camproj_mat4_identity(void);
CAMPROJ_API camproj_status camproj_mat4_translation(camproj_vec3 t, camproj_mat4 *out);
/** Scaling by (sx, sy, sz); zero factors are allowed (the result is then singular). */
CAMPROJ_API camproj_status camproj_mat4_scaling(camproj_vec3 s, camproj_mat4 *out);
CAMPROJ_API camproj_status camproj_mat4_rotation_x(double angle, camproj_mat4 *out);
CAMPROJ_API camproj_status camproj_mat4_rotation_y(double angle, camproj_mat4 *out);
CAMPROJ_API camproj_status camproj_mat4_rotation_z(double angle, camproj_mat4 *out);
/**
 * Rotation by `angle` about `axis` (Rodrigues: R = I + sin(a) K + (1 - cos(a)) K^2, K the
 * cross-product matrix of the unit axis). `axis` need not be unit length; it is normalised.
 * A zero axis gives INVALID_ARGUMENT.
 */
CAMPROJ_API camproj_status camproj_mat4_rotation_axis(camproj_vec3 axis, double angle,
                                                      camproj_mat4 *out);
/**
 * 3D shear: x' = x + xy*y + xz*z, y' = y + yx*x + yz*z, z' = z + zx*x + zy*y.
 */
typedef struct camproj_shear3 {
    double xy, xz, yx, yz, zx, zy;
} camproj_shear3;
CAMPROJ_API camproj_status camproj_mat4_shear(camproj_shear3 shear, camproj_mat4 *out);
/** [R | t; 0 0 0 1] from a 3x3 linear part (not checked to be a rotation) and a translation. */
CAMPROJ_API camproj_status camproj_mat4_from_linear(camproj_mat3 linear, camproj_vec3 t,
                                                    camproj_mat4 *out);

/* ---- 2D (3x3) constructors ---- */
CAMPROJ_API camproj_mat3 camproj_mat3_identity(void);
CAMPROJ_API camproj_status camproj_mat3_translation(camproj_vec2 t, camproj_mat3 *out);
CAMPROJ_API camproj_status camproj_mat3_scaling(camproj_vec2 s, camproj_mat3 *out);
/** 2D rotation by `angle` about the origin, counter-clockwise for x right, y up. */
CAMPROJ_API camproj_status camproj_mat3_rotation(double angle, camproj_mat3 *out);
/** 2D shear: x' = x + sx*y, y' = y + sy*x. */
CAMPROJ_API camproj_status camproj_mat3_shear(double sx, double sy, camproj_mat3 *out);

/* ---- composition and application ---- */
/** out = a * b (apply b, then a). `out` may alias neither input nor both: it is a value. */
CAMPROJ_API camproj_status camproj_mat4_multiply(camproj_mat4 a, camproj_mat4 b, camproj_mat4 *out);
CAMPROJ_API camproj_status camproj_mat3_multiply(camproj_mat3 a, camproj_mat3 b, camproj_mat3 *out);
/**
 * out = Cartesian(M * (p, 1)). Returns ::CAMPROJ_ERROR_AT_INFINITY (output untouched) when
 * a projective M maps p to a point at infinity.
 */
CAMPROJ_API camproj_status camproj_mat4_transform_point(camproj_mat4 m, camproj_vec3 p,
                                                        camproj_vec3 *out);
/** out = M * h, for any homogeneous 4-vector (points at infinity included). */
CAMPROJ_API camproj_status camproj_mat4_transform_homogeneous(camproj_mat4 m, camproj_vec4 h,
                                                              camproj_vec4 *out);
/** 2D counterpart of camproj_mat4_transform_point(). */
CAMPROJ_API camproj_status camproj_mat3_transform_point(camproj_mat3 m, camproj_vec2 p,
                                                        camproj_vec2 *out);

/* ---- inverses ---- */
/**
 * General inverse by Gaussian elimination with partial pivoting. Returns
 * ::CAMPROJ_ERROR_SINGULAR (output untouched) when a pivot is below 1e-12 times the largest
 * absolute entry, i.e. the matrix is singular to working precision.
 */
CAMPROJ_API camproj_status camproj_mat4_inverse(camproj_mat4 m, camproj_mat4 *out);
CAMPROJ_API camproj_status camproj_mat3_inverse(camproj_mat3 m, camproj_mat3 *out);
/** Inverse of a pure translation: T(t)^-1 = T(-t). */
CAMPROJ_API camproj_status camproj_mat4_inverse_translation(camproj_mat4 m, camproj_mat4 *out);
/** Inverse of a pure scaling: S(s)^-1 = S(1/s); a zero factor gives SINGULAR. */
CAMPROJ_API camproj_status camproj_mat4_inverse_scaling(camproj_mat4 m, camproj_mat4 *out);
/** Inverse of a pure rotation: R^-1 = R^T. */
CAMPROJ_API camproj_status camproj_mat4_inverse_rotation(camproj_mat4 m, camproj_mat4 *out);
/** Inverse of a rigid transform: [R | t]^-1 = [R^T | -R^T t]. */
CAMPROJ_API camproj_status camproj_mat4_inverse_rigid(camproj_mat4 m, camproj_mat4 *out);

/* ---- about a point ---- */
/** T(p) * M * T(-p): apply the 4x4 transform M (rotation, scaling...) about the point p. */
CAMPROJ_API camproj_status camproj_mat4_about_point(camproj_mat4 m, camproj_vec3 p,
                                                    camproj_mat4 *out);
/** 2D counterpart: T(p) * M * T(-p) with 3x3 matrices. */
CAMPROJ_API camproj_status camproj_mat3_about_point(camproj_mat3 m, camproj_vec2 p,
                                                    camproj_mat3 *out);

/* ---- 3x3 helpers ---- */
CAMPROJ_API camproj_mat3 camproj_mat3_transpose(camproj_mat3 m);
CAMPROJ_API double camproj_mat3_determinant(camproj_mat3 m);
/** The upper-left 3x3 block of a 4x4 matrix. */
CAMPROJ_API camproj_mat3 camproj_mat4_linear_part(camproj_mat4 m);

#ifdef __cplusplus
}
#endif

#endif
