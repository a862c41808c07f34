/**
 * @file camproj/depth.h
 * @brief Depth images from point clouds: each pixel keeps the nearest point that lands on it.
 *
 * camproj_render_depth() projects a cloud through any camera and lens camproj has and
 * z-buffers it into a W x H image, on the context's backend:
 * - CPU: chunks of points projected in parallel, their writes binned by bands of rows that
 *   fit the L2 cache, each band then z-buffered by one thread in host memory;
 * - Vulkan: the z-buffer in device memory (in bands of rows when the image is larger than
 *   one storage buffer), written by the kernels with a 64-bit atomic minimum per pixel
 *   where the device has shaderBufferInt64Atomics, else in two passes (the nearest depth,
 *   then the lowest index at it); the caller's points are streamed in chunks, so memory
 *   stays bounded for clouds of any size, and resident points never leave the device.
 *
 * The rules, the same on every backend:
 * - Pixel centres are at integers: pixel (i, j) covers [i - 0.5, i + 0.5) x
 *   [j - 0.5, j + 0.5), so a projection (u, v) lands on (floor(u + 0.5), floor(v + 0.5)).
 * - A point writes when its projection's status is OK (projected without image bounds:
 *   a point just outside the image still writes the pixels of its footprint that lie in
 *   it) and its depth is within [min_depth, max_depth]. Its footprint is its pixel, or the
 *   square of (2 r + 1)^2 pixels around it with splat_radius r.
 * - Depths are compared as float32, the depth image's precision. The smallest depth wins
 *   a pixel; points whose depths are the same float32 are a tie, and the lowest point index
 *   wins it. So the result does not depend on the thread count or the backend's order.
 *
 * Thread-safety: safe; concurrent calls on one context are allowed.
 */
#ifndef CAMPROJ_DEPTH_H
#define CAMPROJ_DEPTH_H

#include <stdbool.h>
#include <stdint.h>

#include "camproj/camera.h"
#include "camproj/context.h"
#include "camproj/image.h"
#include "camproj/points.h"
#include "camproj/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** What a depth image stores per pixel. */
typedef enum camproj_depth_measure {
    /** The camera-frame z of the point (X_c.z): what RGB-D sensors, Open3D and the KITTI
     *  and nuScenes devkits store, and the right measure for the perspective, weak
     *  perspective and affine models, whose image planes are perpendicular to z. */
    CAMPROJ_DEPTH_Z = 0,
    /** The distance from the camera centre to the point (|X_c|): what lidar range images
     *  store, and the nearer-surface test for wide fisheye lenses, where z shrinks
     *  towards the edge of the view. A wide-angle lens (distortion.h) also sees points
     *  with z <= 0, which a z image leaves out with the default min_depth: use the range. */
    CAMPROJ_DEPTH_RANGE = 1,
} camproj_depth_measure;

/** "z", "range"; "unknown" otherwise. Never NULL. */
CAMPROJ_API const char *camproj_depth_measure_name(camproj_depth_measure measure);
/** The measure a name of camproj_depth_measure_name() names; false otherwise. */
CAMPROJ_API bool camproj_depth_measure_parse(const char *name, camproj_depth_measure *out);

/**
 * Options of camproj_render_depth(). Zero-initialised it is the default: z, every depth
 * above 0 (and below infinity), one pixel per point, empty pixels 0, U16 in millimetres.
 */
typedef struct camproj_depth_options {
    camproj_depth_measure measure;
    /** Points with depth below min_depth or above max_depth do not write (world units,
     *  metres for lidar). min_depth: any finite value or -INFINITY; its default 0 keeps
     *  only points in front of the camera (points at exactly 0 do not write). max_depth:
     *  0 means no limit; otherwise finite and above min_depth. */
    double min_depth;
    double max_depth;
    /** 0: the pixel under the projection; r (at most 64): the (2 r + 1)^2 square around it,
     *  so that a sparse cloud gives a dense image. */
    uint32_t splat_radius;
    /** U16 depth images store round(depth * units_per_metre) (the default 0 means 1000:
     *  millimetres, as Open3D's depth_scale and the TUM and KITTI PNGs). A point whose
     *  value would not fit (above 65535) does not write: a U16 image cannot hold it, and
     *  a saturated value would pass for a real depth. Negative depths do not write either.
     *  Finite and positive when set; ignored for F32 images. */
    double units_per_metre;
    /** Value of pixels no point wrote: F32 images any float (NaN included), U16 images an
     *  integer in [0, 65535]. Default 0, as Open3D and the devkits use. */
    double empty_value;
} camproj_depth_options;

/** The defaults (the zero-initialised struct). */
CAMPROJ_API camproj_depth_options camproj_depth_options_default(void);

/** Where camproj_render_depth() writes. Each image is 1 channel and of one size, which
 *  must equal the camera's image size when the camera has one. */
typedef struct camproj_depth_outputs {
    /** Required: F32 (world units) or U16 (depth * units_per_metre, rounded). */
    camproj_image_view depth;
    /** Optional (NULL data for none): U32, the index of the point that won the pixel,
     *  CAMPROJ_DEPTH_NO_POINT where none did. */
    camproj_image_view index;
    /** Optional: U32, how many points wrote into the pixel (whether or not they won). */
    camproj_image_view hits;
} camproj_depth_outputs;

/** The index image's value for a pixel no point wrote. */
#define CAMPROJ_DEPTH_NO_POINT UINT32_MAX

/**
 * Renders `points` (3 components, world frame, float32 or float64, any stride) through
 * `camera` into a depth image. `options` may be NULL (the defaults). `counts` (may be
 * NULL) gets each point's projection status; a point whose footprint misses the image
 * entirely counts as OUTSIDE_IMAGE. A point whose depth is outside the limits counts as OK
 * (its projection is valid) and does not write.
 *
 * Fails, with nothing written, on: invalid views; images of different sizes, or not the
 * camera's size; a depth image other than 1-channel F32 or U16, index or hits images other
 * than 1-channel U32; outputs that share a byte with each other or with the points;
 * invalid options; more than 4294967294 points (indices are 32-bit).
 * Memory: 8 bytes per pixel of host scratch with an index image, 4 without (4 more with
 * hits), plus a bounded chunk; on the CPU also the pending writes, binned by bands of rows
 * (about half the z-buffer's size, at most 136 MiB); on Vulkan as much device memory as
 * the z-buffer (in bands of rows no larger than one storage buffer), kept for the next
 * call.
 */
CAMPROJ_API camproj_status camproj_render_depth(camproj_context *ctx, const camproj_camera *camera,
                                                const camproj_input_view *points,
                                                const camproj_depth_options *options,
                                                const camproj_depth_outputs *outputs,
                                                camproj_point_counts *counts);

/**
 * camproj_render_depth() of resident points (camproj/points.h), which must belong to `ctx`:
 * a rig renders one cloud into each of its cameras without uploading it again. On Vulkan
 * the points stay in device memory and the z-buffer is filled there too; only the image
 * comes back. On the CPU backend it reads the host copy. Rules, outputs and errors as
 * camproj_render_depth() (the points are float32 on Vulkan, as resident points are).
 */
CAMPROJ_API camproj_status camproj_render_depth_resident(camproj_context *ctx,
                                                         const camproj_camera *camera,
                                                         const camproj_resident_points *points,
                                                         const camproj_depth_options *options,
                                                         const camproj_depth_outputs *outputs,
                                                         camproj_point_counts *counts);

#ifdef __cplusplus
}
#endif

#endif
