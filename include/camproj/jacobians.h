/**
 * @file camproj/jacobians.h
 * @brief Bulk derivatives of projection: of each pixel by the point, the pose, the
 *        intrinsics and the lens parameters, for bundle adjustment and calibration.
 *
 * The pixel is camproj_project_points()' u = fx d_x + skew d_y + cx, v = fy d_y + cy,
 * with d the lens's image of the normalised point (or, for the wide-angle models of
 * distortion.h, of the ray) and the point X_c = R X_w + t in the camera frame. Derivatives are exact (the chain rule through each stage, in double), in
 * pixels per unit of the parameter:
 * - by the world point X_w (pixels per world unit);
 * - by the pose's rotation vector rvec (OpenCV's, R = exp([rvec]x), pixels per radian)
 *   and translation tvec (the extrinsics' t, world units), at the camera's extrinsics. A
 *   camera holds R, not the vector it came from: camproj_project_jacobians() takes the
 *   derivatives by R's own rotation vector, camproj_rotation_to_rvec(R) (|rvec| <= pi).
 *   Two vectors of one R (rvec and rvec (1 - 2 pi / |rvec|)) have different derivatives,
 *   so camproj_project_jacobian_opencv() takes the caller's rvec, as cv::projectPoints;
 * - by the intrinsics fx, fy, cx, cy, skew in pixels (for intrinsics made from physical
 *   units: by the pixel values they give);
 * - by the lens coefficients in the distortion's own order and count (Brown-Conrady as
 *   OpenCV: k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [tau_x tau_y]]]], tau in radians;
 *   Kannala-Brandt k1..k4; the wide-angle models in distortion.h's order, e.g. the double
 *   sphere's xi, alpha or Mei's xi, k1, k2, p1, p2).
 * Weak perspective cameras have the same parameters (with z_ref fixed); affine cameras
 * have only the point and pose derivatives (their matrix is their intrinsics).
 *
 * Statuses and pixels are camproj_project_points()': a point gets derivatives where it
 * gets a pixel (OK, or OUTSIDE_IMAGE when the camera has an image size); every other
 * point's derivatives are NaN, never a value that could pass for one. A derivative that
 * overflows its output (a point at 1e300, or at a depth of 1e-160) is written as the
 * infinity or NaN it evaluates to; it never changes the point's status.
 *
 * Computed on the host on every backend (the work is a few hundred flops a point; on
 * Vulkan the points would cross to the device and back for no gain). The rules of
 * points.h apply to every view. Thread-safety: safe; concurrent calls are allowed.
 */
#ifndef CAMPROJ_JACOBIANS_H
#define CAMPROJ_JACOBIANS_H

#include "camproj/points.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Where camproj_project_jacobians() writes; every view may have NULL data (not wanted).
 *  Each derivative element is two rows, u then v, row-major. */
typedef struct camproj_jacobian_outputs {
    camproj_output_view pixels;      /**< 2 components (u, v) */
    camproj_output_view point;       /**< 6: du/dX du/dY du/dZ, dv/dX dv/dY dv/dZ */
    camproj_output_view rotation;    /**< 6: by rvec x, y, z */
    camproj_output_view translation; /**< 6: by tvec x, y, z */
    camproj_output_view intrinsics;  /**< 10: by fx fy cx cy skew, each row */
    camproj_output_view lens;        /**< 2 x the distortion's count */
    camproj_output_view status;      /**< one camproj_point_status byte per point */
} camproj_jacobian_outputs;

/**
 * The derivatives of projecting `points` (3 components, world frame) through `camera`.
 * At least one output must be given. Fails, with nothing written, on the rules of
 * points.h, on an `intrinsics` or `lens` output for an affine camera, and on a `lens`
 * output for a camera without distortion. `counts` may be NULL.
 */
CAMPROJ_API camproj_status camproj_project_jacobians(camproj_context *ctx,
                                                     const camproj_camera *camera,
                                                     const camproj_input_view *points,
                                                     const camproj_jacobian_outputs *outputs,
                                                     camproj_point_counts *counts);

/**
 * The Jacobian in cv::projectPoints' layout, so that OpenCV code can swap it in, `rvec`
 * being the rotation vector cv::projectPoints was given (any length; the camera's R must
 * be its rotation, exp([rvec]x), to 1e-9 in every entry, else INVALID_ARGUMENT), or NULL
 * for camproj_rotation_to_rvec(R) as camproj_project_jacobians() takes. The result is a
 * row-major float64 matrix of 2N rows (u of point i in row 2i, v in row 2i + 1) and
 * 10 + ndist columns: rvec (3), tvec (3), fx, fy, cx, cy, then the ndist distortion
 * coefficients (the camera's Brown-Conrady count, 0 without distortion). `jacobian` holds
 * `capacity` doubles, at least 2N (10 + ndist). A camera's skew has no column (OpenCV's
 * cameras have none). Only perspective cameras with no or Brown-Conrady distortion; a
 * Kannala-Brandt camera is refused (cv::fisheye::projectPoints has another layout: use
 * camproj_project_jacobians()), and so are the wide-angle models (OpenCV has no layout for
 * them). `status` may have NULL data; `counts` may be NULL.
 */
CAMPROJ_API camproj_status camproj_project_jacobian_opencv(camproj_context *ctx,
                                                           const camproj_camera *camera,
                                                           const camproj_vec3 *rvec,
                                                           const camproj_input_view *points,
                                                           double *jacobian, size_t capacity,
                                                           const camproj_output_view *status,
                                                           camproj_point_counts *counts);

#ifdef __cplusplus
}
#endif

#endif
