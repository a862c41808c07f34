/**
 * @file camproj/homogeneous.h
 * @brief Cartesian <-> homogeneous coordinates in 2D and 3D.
 *
 * A homogeneous point (kx, ky, k) with k != 0 represents the Cartesian point (x, y); all
 * non-zero multiples are the same point (an equivalence class). A homogeneous point with
 * w = 0 is a point at infinity (a direction), and has no Cartesian equivalent: functions
 * here report it with ::CAMPROJ_ERROR_AT_INFINITY instead of dividing by zero.
 *
 * "At infinity" means w == 0, or w so small that dividing by it overflows a double.
 *
 * Thread-safety: safe (pure functions).
 */
#ifndef CAMPROJ_HOMOGENEOUS_H
#define CAMPROJ_HOMOGENEOUS_H

#include "camproj/status.h"
#include "camproj/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** (x, y) -> (x, y, 1). Fails with INVALID_ARGUMENT on non-finite input. */
CAMPROJ_API camproj_status camproj_to_homogeneous2(camproj_vec2 p, camproj_vec3 *out);
/** (x, y, z) -> (x, y, z, 1). Fails with INVALID_ARGUMENT on non-finite input. */
CAMPROJ_API camproj_status camproj_to_homogeneous3(camproj_vec3 p, camproj_vec4 *out);

/**
 * (kx, ky, k) -> (x, y). Returns ::CAMPROJ_ERROR_AT_INFINITY for a point at infinity, and
 * leaves `*out` unchanged then.
 */
CAMPROJ_API camproj_status camproj_from_homogeneous2(camproj_vec3 h, camproj_vec2 *out);
/** (kx, ky, kz, k) -> (x, y, z); AT_INFINITY as camproj_from_homogeneous2(). */
CAMPROJ_API camproj_status camproj_from_homogeneous3(camproj_vec4 h, camproj_vec3 *out);

/**
 * Canonical representative of the equivalence class: (kx, ky, k) -> (x, y, 1).
 * For a point at infinity, writes the unit direction (x, y, 0) / |(x, y)| to `*out` and
 * returns ::CAMPROJ_ERROR_AT_INFINITY, so that directions are normalised too.
 * The zero vector (0, 0, 0) represents no point and gives INVALID_ARGUMENT.
 */
CAMPROJ_API camproj_status camproj_normalize_homogeneous2(camproj_vec3 h, camproj_vec3 *out);
/** As camproj_normalize_homogeneous2() in 3D: (kx, ky, kz, k) -> (x, y, z, 1). */
CAMPROJ_API camproj_status camproj_normalize_homogeneous3(camproj_vec4 h, camproj_vec4 *out);

/**
 * Whether two homogeneous 3-vectors represent the same point: a = s b for some s != 0,
 * within a relative tolerance `rel_tol` (>= 0) of the larger norm. Writes 1 or 0.
 */
CAMPROJ_API camproj_status camproj_homogeneous2_equivalent(camproj_vec3 a, camproj_vec3 b,
                                                           double rel_tol, int *out);
/** As camproj_homogeneous2_equivalent() for homogeneous 4-vectors. */
CAMPROJ_API camproj_status camproj_homogeneous3_equivalent(camproj_vec4 a, camproj_vec4 b,
                                                           double rel_tol, int *out);

#ifdef __cplusplus
}
#endif

#endif
