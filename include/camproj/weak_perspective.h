/**
 * @file camproj/weak_perspective.h
 * @brief Choosing the reference depth of a weak perspective camera, and how far its
 *        projection is from the perspective one.
 *
 * For a point at camera-frame depth z, the weak perspective camera at reference depth z0
 * projects (x/z0, y/z0) instead of (x/z, y/z). The ideal (distortion-free) pixel error is
 *   e = K2 (x, y) (z0 - z) / (z z0),  K2 the upper-left 2x2 block of K,
 * so it is bounded, for a set of points, by
 *   |e| <= sigma_max(K2) * rho * dz / (z_min * z0),
 * with rho the largest distance from the optical axis, dz the largest |z - z0| and z_min
 * the smallest depth: small when the scene's depth range is small against its distance.
 *
 * Thread-safety: safe (pure functions).
 */
#ifndef CAMPROJ_WEAK_PERSPECTIVE_H
#define CAMPROJ_WEAK_PERSPECTIVE_H

#include "camproj/camera.h"
#include "camproj/points.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct camproj_weak_perspective_report {
    size_t points_used;     /**< finite points with z > 0; others are ignored */
    double reference_depth; /**< z0 */
    double min_depth;       /**< smallest z of the points used */
    double max_depth;       /**< largest z */
    double max_lateral;     /**< rho, the largest sqrt(x^2 + y^2) in the camera frame */
    double error_bound_px;  /**< the a-priori bound above, pixels */
    double max_error_px;    /**< measured largest |e| over the points used, pixels */
    double mean_error_px;   /**< measured mean |e|, pixels */
} camproj_weak_perspective_report;

/**
 * The usual reference depth: the mean camera-frame depth (the centroid's z) of the finite
 * points in front of the `perspective` camera. Fails with INVALID_ARGUMENT if there is none.
 */
CAMPROJ_API camproj_status camproj_weak_perspective_reference_depth(
    const camproj_camera *perspective, const camproj_input_view *points, double *reference_depth);

/** Fills `report` for the points (3 components, world frame) and the reference depth. */
CAMPROJ_API camproj_status camproj_weak_perspective_error(const camproj_camera *perspective,
                                                          double reference_depth,
                                                          const camproj_input_view *points,
                                                          camproj_weak_perspective_report *report);

#ifdef __cplusplus
}
#endif

#endif
