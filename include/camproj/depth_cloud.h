/**
 * @file camproj/depth_cloud.h
 * @brief Depth images back to point clouds, through the lens, one multiply per pixel.
 *
 * A camproj_depth_rays object holds, for every pixel of a camera's image, the ray through
 * the pixel's centre: computed once by the context's backend (the lens's undistortion
 * solver, or its closed form), with each pixel's status. Every depth frame is then turned
 * into points by scaling the rays by the depths: X_c = depth * ray, with the ray scaled so
 * that its z is 1 (CAMPROJ_DEPTH_Z, the depth is X_c.z) or its length is 1
 * (CAMPROJ_DEPTH_RANGE, the depth is |X_c|). This is the inverse of camproj_render_depth():
 * a depth image rendered from a cloud comes back as the points at the pixel centres.
 *
 * Where the rays live (12 bytes per pixel, float32, plus a status byte on the host):
 * - CPU backend: in host memory; each frame is multiplied on the context's threads, and
 *   the rays may be used with any context.
 * - Vulkan on a GPU: in the device's memory, uploaded once; each frame's depths go to the
 *   device, a kernel multiplies (in float32: the points differ from the CPU's by float
 *   rounding, the statuses and colours are the same) and the points come back. Such rays
 *   belong to the context that made them: camproj_depth_to_points() with another context
 *   fails.
 * - Vulkan on a CPU device (device type CAMPROJ_DEVICE_VULKAN_CPU, such as Mesa's
 *   lavapipe): the device's memory is the host's, so the kernel would only add two passes
 *   over it; the rays (computed by the device) stay on the host and behave as the CPU
 *   backend's. The environment variable CAMPROJ_VULKAN_DEPTH_RAYS=device or =host, read
 *   when a Vulkan context is created, overrides this choice for that context.
 *
 * Ownership: camproj_depth_rays_create() makes the object, camproj_depth_rays_destroy()
 * frees it (NULL is a no-op). Rays in device memory are counted by their context, as
 * resident points are: destroy them before it, or camproj_context_destroy() stops the
 * process with a message (context.h). Host rays refer to no context and may outlive it.
 * Thread-safety: immutable after creation; may be used by concurrent calls.
 */
#ifndef CAMPROJ_DEPTH_CLOUD_H
#define CAMPROJ_DEPTH_CLOUD_H

#include <stddef.h>

#include "camproj/camera.h"
#include "camproj/context.h"
#include "camproj/depth.h"
#include "camproj/distortion.h"
#include "camproj/image.h"
#include "camproj/points.h"
#include "camproj/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct camproj_depth_rays camproj_depth_rays;

/** Options of camproj_depth_rays_create(); a zero-initialised struct (or NULL) is the
 *  default: depth images that hold z, the solver's defaults. */
typedef struct camproj_depth_rays_options {
    /** What the depth images hold: camera-frame z (CAMPROJ_DEPTH_Z, the default) or the
     *  distance to the camera centre (CAMPROJ_DEPTH_RANGE). */
    camproj_depth_measure measure;
    /** Stops the undistortion solver; tolerance in pixels. */
    camproj_solver_options solver;
} camproj_depth_rays_options;

/** A zero-initialised struct: the defaults above. */
CAMPROJ_API camproj_depth_rays_options camproj_depth_rays_options_default(void);

/**
 * Computes the rays of every pixel of `camera`'s image (the camera must have an image
 * size and be a perspective camera: only its rays scale with depth). `options` may be
 * NULL (the defaults). Pixels outside the lens's valid domain get OUT_OF_DOMAIN, those the
 * solver missed NOT_CONVERGED; their points are always NaN. `*out` is NULL on failure.
 * Memory: 13 bytes per pixel.
 */
CAMPROJ_API camproj_status camproj_depth_rays_create(camproj_context *ctx,
                                                     const camproj_camera *camera,
                                                     const camproj_depth_rays_options *options,
                                                     camproj_depth_rays **out);

CAMPROJ_API void camproj_depth_rays_destroy(camproj_depth_rays *rays);

/** The image size the rays were made for (0 x 0 for NULL). */
CAMPROJ_API void camproj_depth_rays_get_size(const camproj_depth_rays *rays, uint32_t *width,
                                         uint32_t *height);

/** Which frame camproj_depth_to_points() writes points in. */
typedef enum camproj_cloud_frame {
    CAMPROJ_FRAME_WORLD = 0,  /**< through the camera's pose: X_w = R*^T (X_c - T*) */
    CAMPROJ_FRAME_CAMERA = 1, /**< X_c itself */
} camproj_cloud_frame;

/** Options of camproj_depth_to_points() (zero-initialised: the defaults, which read the
 *  images camproj_render_depth() writes with its defaults). */
typedef struct camproj_cloud_options {
    camproj_cloud_frame frame;
    /** U16 depth images hold depth * units_per_metre (0 means 1000: millimetres). */
    double units_per_metre;
    /** The value of empty pixels (default 0). NaN, non-finite values and depths <= 0 are
     *  also empty. */
    double empty_value;
} camproj_cloud_options;

/** The defaults (the zero-initialised struct). */
CAMPROJ_API camproj_cloud_options camproj_cloud_options_default(void);

/** Where camproj_depth_to_points() writes: one element per pixel, row-major (pixel (x, y)
 *  is element y * width + x). */
typedef struct camproj_cloud_outputs {
    /** Required: 3 components, float32 or float64; NaN where the status is not OK. */
    camproj_output_view points;
    /** Optional (NULL data): OK, NO_DEPTH (an empty pixel), or the ray's OUT_OF_DOMAIN,
     *  NOT_CONVERGED, NONFINITE (also a ray beyond float32, near 90 degrees from the axis
     *  with CAMPROJ_DEPTH_Z); NONFINITE also for a point beyond the output's type (float32,
     *  or float64 with a U16 scale near DBL_MAX). Every layout of the outputs gets the
     *  same statuses, and the same values in the same type. */
    camproj_output_view status;
    /** With a colour image: per pixel its channels of its type, `colors_stride` bytes
     *  apart, room for `colors_count` elements; zeros (NaN for F32) where the status is
     *  not OK. */
    void *colors;
    size_t colors_count;
    size_t colors_stride;
} camproj_cloud_outputs;

/**
 * Turns `depth` (1 channel, F32 in world units or U16 as options->units_per_metre says, of
 * the rays' size) into points. `color` may be NULL, or an image of the same size aligned
 * with the depth image (U8, U16 or F32, 1, 3 or 4 channels), whose pixels are copied into
 * outputs->colors. `options` and `counts` may be NULL.
 *
 * Fails, with nothing written, on: invalid views; images of another size than the rays;
 * outputs smaller than width * height elements; outputs that overlap each other or the
 * images; invalid options; rays in the device memory of another context. On Vulkan a
 * device failure after the kernel started may leave points partly written, as every
 * streamed bulk call.
 */
CAMPROJ_API camproj_status camproj_depth_to_points(camproj_context *ctx,
                                                   const camproj_depth_rays *rays,
                                                   const camproj_image_view *depth,
                                                   const camproj_image_view *color,
                                                   const camproj_cloud_options *options,
                                                   const camproj_cloud_outputs *outputs,
                                                   camproj_point_counts *counts);

#ifdef __cplusplus
}
#endif

#endif
