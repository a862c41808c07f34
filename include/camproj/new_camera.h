/**
 * @file camproj/new_camera.h
 * @brief New camera matrices for undistorted images: how much of the distorted image an
 *        undistorted one keeps, as OpenCV's two helpers define it.
 *
 * Both take the source image size from `camera->image_width` / `image_height` (which must
 * be set) and work for any perspective or weak perspective camera and any lens model:
 * they undistort sample points of the source image with camproj's own solver (Newton's
 * method to 1e-10 px), where OpenCV uses a fixed number of fixed-point iterations, so
 * results agree with OpenCV's to the precision OpenCV's undistortion reaches. A sample
 * point that falls outside the lens model's valid domain (a lens that folds back inside
 * the image) or does not converge makes the call fail with INVALID_ARGUMENT naming it,
 * rather than return a matrix built from garbage. So does a sample point of a wide-angle
 * lens (distortion.h) that sees a ray behind the camera's plane: no pinhole image holds
 * it, so such a lens needs a smaller source region than its whole image circle (or an
 * explicit new camera for the maps). The new matrices have zero skew.
 *
 * Thread-safety: pure functions, safe from any thread.
 */
#ifndef CAMPROJ_NEW_CAMERA_H
#define CAMPROJ_NEW_CAMERA_H

#include <stdint.h>

#include "camproj/camera.h"
#include "camproj/status.h"
#include "camproj/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** A rectangle of whole pixels: columns [x, x + width), rows [y, y + height). */
typedef struct camproj_roi {
    int32_t x, y, width, height;
} camproj_roi;

/**
 * cv::getOptimalNewCameraMatrix: `alpha` in [0, 1] scales between the matrix whose
 * undistorted image contains only valid pixels (0: the largest axis-aligned rectangle
 * inside the undistorted image border) and the one that keeps every source pixel (1: the
 * bounding box of the undistorted border), both mapped onto an image of
 * `new_width` x `new_height` (0 x 0: the source size). The border is sampled on a 9 x 9
 * grid over [0, w] x [0, h] of the source image, as OpenCV 4 does. `valid_roi` (may be NULL)
 * receives the rectangle of the new image in which every pixel has a source pixel, clipped to the
 * new image, as OpenCV's validPixROI.
 */
CAMPROJ_API camproj_status camproj_new_intrinsics_alpha(const camproj_camera *camera, double alpha,
                                                        uint32_t new_width, uint32_t new_height,
                                                        camproj_intrinsics *out,
                                                        camproj_roi *valid_roi);

/** Options of camproj_new_intrinsics_balance(); a zero-initialised struct (or NULL) is
 *  the default, cv::fisheye's: no rectification, balance 0, fov_scale 1, the source size. */
typedef struct camproj_balance_options {
    /** A rotation applied after undistortion (a stereo rectification); NULL for none. */
    const camproj_mat3 *rectification;
    /** In [0, 1]: the focal length between the one that fills the new image (0, the
     *  default) and the one that keeps the four edge midpoints inside it (1). */
    double balance;
    /** > 0 divides the focal length (a wider view above 1); 0 means 1. */
    double fov_scale;
    /** A non-zero size rescales the result to it; 0 x 0 keeps the source size. */
    uint32_t new_width, new_height;
} camproj_balance_options;

/** A zero-initialised struct: the defaults above. */
CAMPROJ_API camproj_balance_options camproj_balance_options_default(void);

/**
 * cv::fisheye::estimateNewCameraMatrixForUndistortRectify: the midpoints of the source
 * image's four edges are undistorted (then rotated by the options' rectification); the
 * focal length is chosen between the one that keeps all four inside the new image and the
 * one that fills it by `balance`, divided by `fov_scale`, and rescaled to the new size.
 * The aspect ratio fx / fy of the camera is kept. For fx = fy the result equals OpenCV's
 * to rounding; for fx != fy OpenCV 4.6 converts the edge midpoints to square pixels but
 * not their centre of mass, camproj converts both, so the two differ by ~1e-4 relative
 * per percent of aspect difference. `options` may be NULL (the defaults).
 */
CAMPROJ_API camproj_status camproj_new_intrinsics_balance(const camproj_camera *camera,
                                                          const camproj_balance_options *options,
                                                          camproj_intrinsics *out);

#ifdef __cplusplus
}
#endif

#endif
