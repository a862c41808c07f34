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

#include <stdbool.h>

#include "camproj/camera.h"
#include "camproj/context.h"
#include "camproj/image.h"
#include "camproj/points.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * The projection of a map's new image. A lens that sees 180 degrees or more cannot be
 * undistorted into one pinhole image; these target projections can hold it, as
 * cv::omnidir's rectification types do. Each pixel (u, v) of the new image has view
 * coordinates (a, b) = K^-1 (u, v, 1), K the new intrinsics, and sees the ray (in the frame
 * of the view, x right, y down, z forward, then turned by R^-1 as for the pinhole):
 * - ::CAMPROJ_VIEW_PINHOLE: (a, b, 1), cv::initUndistortRectifyMap's;
 * - ::CAMPROJ_VIEW_CYLINDRICAL: (sin a, b, cos a): a the longitude about the y axis
 *   (radians, positive to the right), b the height on the unit cylinder (down positive);
 * - ::CAMPROJ_VIEW_EQUIRECTANGULAR: (cos b sin a, sin b, cos b cos a): longitude a and
 *   latitude b (radians, down positive), a longitude-latitude panorama;
 * - ::CAMPROJ_VIEW_STEREOGRAPHIC: the point of the unit sphere that the stereographic
 *   projection from its back pole takes to (a, b) on the plane tangent at the front pole:
 *   (4a, 4b, 4 - a^2 - b^2) / (4 + a^2 + b^2).
 * camproj_view_intrinsics() makes K for a field of view, camproj_view_rotation() R for a
 * yaw, pitch and roll. The views other than the pinhole need a perspective camera.
 */
typedef enum camproj_view_projection {
    CAMPROJ_VIEW_PINHOLE = 0,
    CAMPROJ_VIEW_CYLINDRICAL = 1,
    CAMPROJ_VIEW_EQUIRECTANGULAR = 2,
    CAMPROJ_VIEW_STEREOGRAPHIC = 3,
} camproj_view_projection;

/** "pinhole", "cylindrical", "equirectangular", "stereographic"; "unknown" otherwise. */
CAMPROJ_API const char *camproj_view_projection_name(camproj_view_projection projection);
/** The projection a name of camproj_view_projection_name() names; false otherwise. */
CAMPROJ_API bool camproj_view_projection_parse(const char *name, camproj_view_projection *out);

/** Options of camproj_undistort_map() and of undistorters; a zero-initialised struct (or
 *  NULL) is the default: no rectification, the camera's own intrinsics, a pinhole view. */
typedef struct camproj_map_options {
    /** Rectification rotation R (NULL: none), as cv::initUndistortRectifyMap's R. */
    const camproj_mat3 *rectification;
    /** Intrinsics of the new image (NULL: the camera's own, as cv::undistort); for the
     *  views other than the pinhole, K of their view coordinates (see above). */
    const camproj_intrinsics *new_intrinsics;
    /** The new image's projection (0: the pinhole). */
    camproj_view_projection projection;
} camproj_map_options;

/** A zero-initialised struct: the defaults above. */
CAMPROJ_API camproj_map_options camproj_map_options_default(void);

/** The fields of view a view projection holds (camproj_view_intrinsics()): each axis in
 *  (0, max), or (0, max] where `*_included` is true. Radians. */
typedef struct camproj_view_fov_limits {
    double max_x, max_y;
    bool max_x_included, max_y_included;
} camproj_view_fov_limits;

/** The limits of `projection`; INVALID_ARGUMENT for an unknown projection. */
CAMPROJ_API camproj_status camproj_view_fov_limits_of(camproj_view_projection projection,
                                                      camproj_view_fov_limits *out);

/**
 * K for a new image of `width` x `height` pixels whose `projection` spans the field of
 * view `fov_x` x `fov_y` (radians, across the image's outer pixel edges) centred on the
 * view's axis: the pinhole's (0, pi) x (0, pi); cylindrical (0, 2 pi] x (0, pi) (fov_y the
 * vertical angle at the centre column); equirectangular (0, 2 pi] x (0, pi];
 * stereographic (0, 2 pi) x (0, 2 pi). Zero skew, centre ((width - 1) / 2,
 * (height - 1) / 2). INVALID_ARGUMENT outside those ranges or for a zero size.
 */
CAMPROJ_API camproj_status camproj_view_intrinsics(camproj_view_projection projection,
                                                   uint32_t width, uint32_t height, double fov_x,
                                                   double fov_y, camproj_intrinsics *out);

/**
 * The rectification R (camproj_map_options) of a view turned by `yaw` (about the camera's
 * y axis, positive to the right), then `pitch` (about the turned x axis, positive up) and
 * `roll` (about the view's own axis, positive clockwise as seen along it), radians: the
 * view's axes in the camera's frame are M = Ry(yaw) Rx(pitch) Rz(roll), and R = M^T.
 * INVALID_ARGUMENT for non-finite angles.
 */
CAMPROJ_API camproj_status camproj_view_rotation(double yaw, double pitch, double roll,
                                                 camproj_mat3 *out);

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
