/**
 * @file camproj/visibility.h
 * @brief Which points of a cloud a camera actually sees: each point against a depth image.
 *
 * A point is OCCLUDED when another surface lies in front of it: its depth is behind the
 * depth image's at the pixel it projects to, by more than a tolerance. The depth image is
 * the caller's (from a depth camera, or camproj_render_depth() of another cloud) or is
 * rendered from the same cloud in the same call, so that a lidar scan finds which of its
 * points a camera sees. The projection runs on the context's backend; the comparison on
 * the host, in chunks, so memory stays bounded for clouds of any size.
 *
 * Thread-safety: safe; concurrent calls on one context are allowed.
 */
#ifndef CAMPROJ_VISIBILITY_H
#define CAMPROJ_VISIBILITY_H

#include "camproj/camera.h"
#include "camproj/context.h"
#include "camproj/depth.h"
#include "camproj/image.h"
#include "camproj/points.h"
#include "camproj/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Options of camproj_point_visibility() (zero-initialised: the defaults).
 *
 * A point at depth d whose pixel holds depth D is occluded when
 * d > D + tolerance + relative_tolerance * |D| + rounding, where rounding is half a unit
 * of a U16 image (0 for F32, which compares d rounded to float32, as rendering stores it).
 * With the default tolerances of 0 only the points on the front surface are visible; the
 * points of a lidar surface that share a pixel but lie a few centimetres apart need a
 * tolerance of that size (or a relative one: 1% is common).
 */
typedef struct camproj_visibility_options {
    /** Rendering, when no depth image is given: measure, depth limits, splat radius. A
     *  splat radius above 0 lets near surfaces hide the points behind them through the
     *  gaps of a sparse cloud. Reading a given image: `measure` must be what it holds
     *  (the comparison is in that measure), and a U16 image is read with
     *  `units_per_metre` and `empty_value`, as rendering writes it; an F32 image's empty
     *  pixels are `empty_value` or NaN. */
    camproj_depth_options depth;
    /** World units (metres for lidar), finite and >= 0. */
    double tolerance;
    /** A fraction of the image's depth, finite and >= 0. */
    double relative_tolerance;
} camproj_visibility_options;

/** The defaults (the zero-initialised struct). */
CAMPROJ_API camproj_visibility_options camproj_visibility_options_default(void);

/**
 * Writes each point's visibility into `status` (1 byte per point, capacity at least the
 * point count): OK (visible), OCCLUDED, OUTSIDE_IMAGE (its pixel, floor(u + 0.5),
 * floor(v + 0.5), is outside the image), or the projection's failure (BEHIND_CAMERA,
 * NONFINITE, OUT_OF_DOMAIN). A point whose pixel is empty in the depth image is visible.
 *
 * `depth` is the image to test against (1 channel F32 or U16, of the camera's size when the
 * camera has one), or NULL to render one from `points` with options->depth (the camera
 * must then have an image size). `options` may be NULL. `counts` may be NULL.
 *
 * Fails, with nothing written, on: invalid views; an image of the wrong size or type;
 * `status` overlapping the points or the image; invalid options; more than 4294967294
 * points when rendering (32-bit indices).
 * Memory: when rendering, 12 bytes per pixel of host scratch (the image and its z-buffer),
 * plus a bounded chunk.
 */
CAMPROJ_API camproj_status camproj_point_visibility(camproj_context *ctx,
                                                    const camproj_camera *camera,
                                                    const camproj_input_view *points,
                                                    const camproj_image_view *depth,
                                                    const camproj_visibility_options *options,
                                                    const camproj_output_view *status,
                                                    camproj_point_counts *counts);

#ifdef __cplusplus
}
#endif

#endif
