/**
 * @file camproj/types.h
 * @brief Small value types shared by every module: vectors, matrices and quaternions.
 *
 * Conventions, used everywhere in camproj:
 * - Matrices are row-major: `m[row][col]`, and act on column vectors (`y = M x`).
 *   Composition `A * B` applies B first.
 * - All values are double precision. Units are those of the caller's data (metres, say)
 *   unless a field documents pixels or radians.
 * - These are plain values: copy them freely; no function keeps a pointer to one.
 *   Functions take them by value; only an optional matrix (one that may be absent, such
 *   as a rectification) comes as a const pointer, NULL meaning none.
 */
#ifndef CAMPROJ_TYPES_H
#define CAMPROJ_TYPES_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct camproj_vec2 {
    double x, y;
} camproj_vec2;
typedef struct camproj_vec3 {
    double x, y, z;
} camproj_vec3;
typedef struct camproj_vec4 {
    double x, y, z, w;
} camproj_vec4;

/** 3x3 matrix, row-major. A 2D homogeneous transform or a 3D rotation / linear map. */
typedef struct camproj_mat3 {
    double m[3][3];
} camproj_mat3;
/** 4x4 matrix, row-major. A 3D homogeneous transform. */
typedef struct camproj_mat4 {
    double m[4][4];
} camproj_mat4;
/** 3x4 matrix, row-major. A projection matrix P = K [R | t]. */
typedef struct camproj_mat34 {
    double m[3][4];
} camproj_mat34;

/**
 * Unit quaternion w + x i + y j + z k representing a rotation (Hamilton convention, as
 * Eigen, ROS and most SLAM systems use). Fields are named so that the (x, y, z, w) storage
 * order of ROS messages and the (w, x, y, z) order of Eigen's constructor cannot be confused.
 */
typedef struct camproj_quat {
    double w, x, y, z;
} camproj_quat;

#ifdef __cplusplus
}
#endif

#endif
