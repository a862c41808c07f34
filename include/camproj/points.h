/**
 * @file camproj/points.h
 * @brief Bulk operations on arrays of points: projection, unprojection and undistortion,
 *        with a status per point.
 *
 * Arrays are described by views, never owned or kept: a view names the first element,
 * the number of elements, the stride in bytes from one element to the next, and the
 * scalar type. Each element has a fixed number of components given by its role: 3 for
 * world points (x, y, z), 2 for pixels (u, v), 1 for depths, 1 byte for statuses. So a
 * lidar record { float x, y, z, intensity; } is read with stride 16, and results can be
 * written into fields of the caller's own records.
 *
 * Rules every bulk function enforces, failing with nothing written:
 * - data may be NULL only when count is 0; strides must be at least one element
 *   (a zero stride is refused); byte extents must not overflow (SIZE_OVERFLOW);
 * - every output view must hold at least as many elements as the input;
 * - no output may share a byte with an input or another output (BUFFER_OVERLAP);
 *   interleaved fields of one record array (same stride, disjoint fields) are fine.
 * There is no alignment requirement. Inputs are never modified. On the Vulkan backend a
 * camera beyond float32's range is refused with UNSUPPORTED (context.h).
 *
 * Per-point results: where a point's status is not OK (or OUTSIDE_IMAGE for projections),
 * its coordinates are written as NaN, so invalid points cannot pass for valid ones. The
 * status describes the value written: no infinity is ever written, a result that does
 * not fit its output (beyond +-FLT_MAX into a float32 view, for a depth as for a pixel)
 * is NaN with status NONFINITE.
 *
 * Thread-safety: safe; concurrent calls on one context are allowed.
 */
#ifndef CAMPROJ_POINTS_H
#define CAMPROJ_POINTS_H

#include <stddef.h>
#include <stdint.h>

#include "camproj/camera.h"
#include "camproj/context.h"
#include "camproj/distortion.h"
#include "camproj/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum camproj_scalar_type {
    CAMPROJ_SCALAR_FLOAT32 = 1,
    CAMPROJ_SCALAR_FLOAT64 = 2,
    CAMPROJ_SCALAR_UINT8 = 3, /**< status arrays only */
} camproj_scalar_type;

/** A read-only array the library reads from during the call. */
typedef struct camproj_input_view {
    const void *data;
    size_t count;  /**< elements */
    size_t stride; /**< bytes from one element to the next (>= one element) */
    camproj_scalar_type type;
} camproj_input_view;

/** An array the library writes to during the call. `count` is its capacity in elements. */
typedef struct camproj_output_view {
    void *data;
    size_t count;
    size_t stride;
    camproj_scalar_type type;
} camproj_output_view;

/** Packed input view of `count` elements of `components` scalars of `type`. */
CAMPROJ_API camproj_input_view camproj_input_packed(const void *data, size_t count,
                                                    unsigned components, camproj_scalar_type type);
/** Packed output view of `count` elements of `components` scalars of `type`. */
CAMPROJ_API camproj_output_view camproj_output_packed(void *data, size_t count, unsigned components,
                                                      camproj_scalar_type type);

/** Optional per-status counters a bulk call fills in: counts[s] points got status s. */
typedef struct camproj_point_counts {
    size_t counts[CAMPROJ_POINT_STATUS_COUNT];
} camproj_point_counts;

/** Outputs of camproj_project_points(). `depth` and `status` may have NULL data. */
typedef struct camproj_projection_outputs {
    camproj_output_view pixels; /**< required: 2 components (u, v), float32 or float64 */
    camproj_output_view depth;  /**< optional: X_c.z, 1 component, float32 or float64 */
    camproj_output_view status; /**< optional: one camproj_point_status byte per point */
} camproj_projection_outputs;

/**
 * Projects `points` (3 components, world frame) through `camera`. Per point: pixel (u, v),
 * depth X_c.z (for every finite input), and status OK, BEHIND_CAMERA, NONFINITE,
 * OUT_OF_DOMAIN or OUTSIDE_IMAGE (when the camera has an image size). `counts` may be NULL.
 */
CAMPROJ_API camproj_status camproj_project_points(camproj_context *ctx,
                                                  const camproj_camera *camera,
                                                  const camproj_input_view *points,
                                                  const camproj_projection_outputs *outputs,
                                                  camproj_point_counts *counts);

/** Outputs of camproj_unproject_pixels(). */
typedef struct camproj_unprojection_outputs {
    camproj_output_view points; /**< required: 3 components, world frame */
    camproj_output_view status; /**< optional */
} camproj_unprojection_outputs;

/**
 * Back-projects pixels (2 components) with depths (1 component, X_c.z in world units, the
 * same count) to world points. `solver` may be NULL (tolerance in pixels). Status per
 * point: OK, NONFINITE, BEHIND_CAMERA (depth <= 0), OUT_OF_DOMAIN, NOT_CONVERGED.
 */
CAMPROJ_API camproj_status camproj_unproject_pixels(
    camproj_context *ctx, const camproj_camera *camera, const camproj_input_view *pixels,
    const camproj_input_view *depths, const camproj_solver_options *solver,
    const camproj_unprojection_outputs *outputs, camproj_point_counts *counts);

/**
 * Options of camproj_undistort_pixels(), as cv::undistortPoints' R and P arguments. A
 * zero-initialised struct (or NULL) is the default: the solver's defaults, no
 * rectification, normalised output.
 */
typedef struct camproj_undistort_options {
    /** Stops the solver, tolerance in pixels; NULL for camproj_solver_options_default(). */
    const camproj_solver_options *solver;
    /** Optional rectification rotation applied to the ideal ray (NULL for none). */
    const camproj_mat3 *rectification;
    /** Output pixels in this ideal (distortion-free) camera; NULL for normalised output. */
    const camproj_intrinsics *new_intrinsics;
} camproj_undistort_options;

/** A zero-initialised struct: the defaults above. */
CAMPROJ_API camproj_undistort_options camproj_undistort_options_default(void);

/** Outputs of camproj_undistort_pixels(). */
typedef struct camproj_undistort_outputs {
    camproj_output_view points; /**< required: 2 components */
    camproj_output_view status; /**< optional */
} camproj_undistort_outputs;

/**
 * Removes lens distortion from pixel coordinates (2 components) of a perspective or weak
 * perspective camera: the output is the ideal normalised image point (in the camera's
 * image-plane convention), optionally rotated by `rectification`, optionally mapped to
 * pixels of `new_intrinsics`. Status per point: OK, NONFINITE, OUT_OF_DOMAIN,
 * NOT_CONVERGED, BEHIND_CAMERA (rectification turned the ray backwards).
 * `options` may be NULL. Affine cameras have no lens and give INVALID_ARGUMENT.
 */
CAMPROJ_API camproj_status camproj_undistort_pixels(camproj_context *ctx,
                                                    const camproj_camera *camera,
                                                    const camproj_input_view *pixels,
                                                    const camproj_undistort_options *options,
                                                    const camproj_undistort_outputs *outputs,
                                                    camproj_point_counts *counts);

/**
 * Points kept by the context's backend across calls: on Vulkan, in device memory (as
 * float32, the precision the kernels compute in); on the CPU, as a float64 copy. For
 * pipelines that project one cloud into many frames or through many cameras, this removes
 * the upload from every call.
 *
 * Ownership: created by camproj_resident_points_create(), freed by
 * camproj_resident_points_destroy() (NULL is a no-op), which must come before the
 * context's destruction (camproj_context_destroy() aborts with a message otherwise). The caller's
 * input is copied; it need not outlive the call. Thread-safety: immutable after creation; may be
 * used by concurrent calls.
 */
typedef struct camproj_resident_points camproj_resident_points;

/** Copies `points` (3 components, world frame, float32 or float64, any stride) into the
 *  backend. Fails with DEVICE_OUT_OF_MEMORY if the device cannot hold them; `*out` is
 *  then NULL. A count of 0 is allowed. */
CAMPROJ_API camproj_status camproj_resident_points_create(camproj_context *ctx,
                                                          const camproj_input_view *points,
                                                          camproj_resident_points **out);

CAMPROJ_API void camproj_resident_points_destroy(camproj_resident_points *points);

/** Number of points held (0 for NULL). */
CAMPROJ_API size_t camproj_resident_points_count(const camproj_resident_points *points);

/** camproj_project_points() on resident points; they must belong to `ctx`. */
CAMPROJ_API camproj_status camproj_project_points_resident(
    camproj_context *ctx, const camproj_camera *camera, const camproj_resident_points *points,
    const camproj_projection_outputs *outputs, camproj_point_counts *counts);

#ifdef __cplusplus
}
#endif

#endif
