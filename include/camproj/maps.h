/**
 * @file camproj/maps.h
 * @brief Undistortion and rectification maps, as cv::initUndistortRectifyMap and
 *        cv::fisheye::initUndistortRectifyMap compute them.
 *
 * For every pixel (u, v) of a new, distortion-free image (the size of the output views),
 * the map holds the pixel of the camera's distorted image that sees the same ray: the ray
 * of (u, v) through the new intrinsics, turned by the inverse of the optional rectification
 * R, projected through the camera's lens and intrinsics. Remapping the distorted image
 * with it gives the undistorted one. Pixel centres are at integer coordinates, as in
 * OpenCV. Any perspective or weak perspective camera and any lens model; the camera's
 * extrinsics are not used.
 *
 * Float maps only: one 2-channel F32 image of (x, y) pairs (OpenCV's CV_32FC2), or two
 * 1-channel F32 images (a CV_32FC1 pair). A pixel whose ray has no valid source (outside
 * the lens model's valid domain, turned behind the camera by R, or beyond float's range:
 * NONFINITE, never an infinity in the map) gets NaN in both maps
 * and its reason in the optional status image (one camproj_point_status byte per pixel),
 * never a wrong pixel; sources outside the distorted image are valid entries (remap's
 * border rule decides). On the Vulkan backend the map is computed in float32.
 *
 * Thread-safety: like points.h; the outputs must not overlap one another.
 */
#ifndef CAMPROJ_MAPS_H
#define CAMPROJ_MAPS_H

#include "camproj/camera.h"
#include "camproj/context.h"
#include "camproj/image.h"
#include "camproj/points.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct camproj_map_options {
    /** Rectification rotation R (NULL: none), as cv::initUndistortRectifyMap's R. */
    const camproj_mat3 *rectification;
    /** Intrinsics of the new image (NULL: the camera's own, as cv::undistort). */
    const camproj_intrinsics *new_intrinsics;
} camproj_map_options;

typedef struct camproj_map_outputs {
    /** Interleaved map: F32, 2 channels. Leave data NULL to use `x` and `y` instead. */
    camproj_image_view xy;
    /** Planar maps: F32, 1 channel each, the same size (used when xy.data is NULL). */
    camproj_image_view x, y;
    /** Optional: U8, 1 channel, the same size. */
    camproj_image_view status;
} camproj_map_outputs;

/**
 * Computes the map for the new image of the outputs' size. `options` may be NULL. Counts
 * (may be NULL) are per status over all pixels. INVALID_ARGUMENT for an affine camera,
 * sizes that differ, wrong types or channel counts, strides below a row; SIZE_OVERFLOW
 * for extents that do not fit; BUFFER_OVERLAP if outputs share memory.
 */
CAMPROJ_API camproj_status camproj_undistort_map(camproj_context *ctx, const camproj_camera *camera,
                                                 const camproj_map_options *options,
                                                 const camproj_map_outputs *outputs,
                                                 camproj_point_counts *counts);

#ifdef __cplusplus
}
#endif

#endif
