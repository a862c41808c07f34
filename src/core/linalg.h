/* Internal: small dense linear algebra shared by the core modules. */
#ifndef CAMPROJ_CORE_LINALG_H
#define CAMPROJ_CORE_LINALG_H

#include <math.h>
#include <stdbool.h>
#include <stddef.h>

#include "camproj/status.h"
#include "camproj/types.h"

/* Largest |R^T R - I| entry accepted for a rotation: loose enough for rotations that went
 * through float (files, GPUs), tight enough that they still preserve lengths to 1e-6. */
#define CP_ROTATION_TOLERANCE 1e-6
/* Relative tolerance for the zero / one entries of structured matrices (translations,
 * scalings, the last row of rigid transforms). */
#define CP_STRUCTURE_TOLERANCE 1e-9
/* Pivot below this times the largest entry: singular to working precision. */
#define CP_SINGULAR_TOLERANCE 1e-12

static inline bool cp_all_finite(const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return false;
    return true;
}

static inline camproj_mat3 cp_mat3_mul(camproj_mat3 a, camproj_mat3 b)
{
    camproj_mat3 r;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
    return r;
}

static inline camproj_mat3 cp_mat3_t(camproj_mat3 a)
{
    camproj_mat3 r;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r.m[i][j] = a.m[j][i];
    return r;
}

static inline camproj_vec3 cp_mat3_apply(camproj_mat3 a, camproj_vec3 v)
{
    camproj_vec3 r = {a.m[0][0] * v.x + a.m[0][1] * v.y + a.m[0][2] * v.z,
                      a.m[1][0] * v.x + a.m[1][1] * v.y + a.m[1][2] * v.z,
                      a.m[2][0] * v.x + a.m[2][1] * v.y + a.m[2][2] * v.z};
    return r;
}

static inline double cp_mat3_det(camproj_mat3 a)
{
    return a.m[0][0] * (a.m[1][1] * a.m[2][2] - a.m[1][2] * a.m[2][1]) -
           a.m[0][1] * (a.m[1][0] * a.m[2][2] - a.m[1][2] * a.m[2][0]) +
           a.m[0][2] * (a.m[1][0] * a.m[2][1] - a.m[1][1] * a.m[2][0]);
}

static inline double cp_vec3_dot(camproj_vec3 a, camproj_vec3 b)
{
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

static inline camproj_vec3 cp_vec3_cross(camproj_vec3 a, camproj_vec3 b)
{
    camproj_vec3 r = {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
    return r;
}

static inline double cp_vec3_norm(camproj_vec3 a)
{
    return sqrt(cp_vec3_dot(a, a));
}

static inline camproj_vec3 cp_vec3_scale(camproj_vec3 a, double s)
{
    camproj_vec3 r = {a.x * s, a.y * s, a.z * s};
    return r;
}

static inline camproj_vec3 cp_vec3_sub(camproj_vec3 a, camproj_vec3 b)
{
    camproj_vec3 r = {a.x - b.x, a.y - b.y, a.z - b.z};
    return r;
}

static inline camproj_mat3 cp_mat3_eye(void)
{
    camproj_mat3 r = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
    return r;
}

/* The rigid map x -> R x + t: its inverse (R^T, -R^T t), and `a` after `b`
 * (Ra Rb, Ra tb + ta). Poses, extrinsics and rigs all convert through these two. */
static inline void cp_rigid_inverse(camproj_mat3 r, camproj_vec3 t, camproj_mat3 *ri,
                                    camproj_vec3 *ti)
{
    *ri = cp_mat3_t(r);
    *ti = cp_vec3_scale(cp_mat3_apply(*ri, t), -1.0);
}

static inline void cp_rigid_compose(camproj_mat3 ra, camproj_vec3 ta, camproj_mat3 rb,
                                    camproj_vec3 tb, camproj_mat3 *r, camproj_vec3 *t)
{
    const camproj_vec3 moved = cp_mat3_apply(ra, tb);
    *r = cp_mat3_mul(ra, rb);
    *t = (camproj_vec3){moved.x + ta.x, moved.y + ta.y, moved.z + ta.z};
}

/* Gauss-Jordan inverse with partial pivoting of an n x n row-major matrix (n <= 4). */
camproj_status cp_invert(const double *a, double *inverse, int n);

/* OK if `r` is a rotation within CP_ROTATION_TOLERANCE; else INVALID_ARGUMENT with a
 * message that starts with `name`. */
camproj_status cp_check_rotation(camproj_mat3 r, const char *name);

#endif
