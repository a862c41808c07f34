/**
 * @file camproj/status.h
 * @brief Result codes of every entry point, per-point status codes, and error messages.
 *
 * Every function of camproj that can fail returns a ::camproj_status. On failure it writes
 * nothing to its outputs (unless its documentation says otherwise), and a readable message
 * describing the failure is available from camproj_last_error_message() in the same thread
 * (and is also sent to the log callback of the context, for functions taking one).
 *
 * Thread-safety: safe. The last error message is kept per thread.
 */
#ifndef CAMPROJ_STATUS_H
#define CAMPROJ_STATUS_H

#include "camproj/version.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Result of a call. Values are grouped by hundreds and never renumbered:
 * 1xx bad arguments, 2xx numerical outcomes, 3xx unsupported, 4xx resources, 5xx devices,
 * 6xx files.
 */
typedef enum camproj_status {
    CAMPROJ_OK = 0,

    CAMPROJ_ERROR_INVALID_ARGUMENT = 100, /**< NULL pointer, NaN/Inf, out-of-range value */
    CAMPROJ_ERROR_SIZE_OVERFLOW = 101,    /**< a size or stride whose byte extent overflows */
    CAMPROJ_ERROR_BUFFER_OVERLAP = 102,   /**< an output view overlaps an input or another output */

    CAMPROJ_ERROR_SINGULAR = 200,    /**< a matrix that had to be inverted is singular */
    CAMPROJ_ERROR_AT_INFINITY = 201, /**< a homogeneous point has w = 0 (see homogeneous.h) */

    CAMPROJ_ERROR_UNSUPPORTED = 300, /**< valid request this build or backend cannot serve */

    CAMPROJ_ERROR_OUT_OF_MEMORY = 400,        /**< host memory allocation failed */
    CAMPROJ_ERROR_DEVICE_OUT_OF_MEMORY = 401, /**< GPU memory (or a GPU object pool) ran out */

    CAMPROJ_ERROR_DEVICE = 500,      /**< a GPU API call failed */
    CAMPROJ_ERROR_DEVICE_LOST = 501, /**< the GPU device was lost */
    CAMPROJ_ERROR_NO_DEVICE = 502,   /**< no usable GPU device or driver */

    CAMPROJ_ERROR_IO = 600,    /**< a file could not be opened, read or written */
    CAMPROJ_ERROR_PARSE = 601, /**< a file is malformed (the message names file and line) */
} camproj_status;

/** Short English description of a status code. Never NULL, also for unknown values. */
CAMPROJ_API const char *camproj_status_string(camproj_status status);

/**
 * Detailed message of the most recent failing call made by this thread (for example
 * "points.stride 8 is smaller than one element (24 bytes)" from camproj_project_points()
 * given float64 points 8 bytes apart). A call that succeeds leaves the message as it was,
 * also when it recovered from an internal failure on the way (::CAMPROJ_BACKEND_AUTO
 * falling back to the CPU, staging instead of importing host memory): the message is
 * always that of a call that returned an error. Empty string if no call has failed in
 * this thread. Never NULL. The text is valid until the next camproj call in the same
 * thread. Functions that take a context also send it to the context's log callback,
 * prefixed with the function's name.
 */
CAMPROJ_API const char *camproj_last_error_message(void);

/**
 * The per-point outcomes, as one list X(NAME, name, value) from which the enum, the
 * count and camproj_point_status_name() are all generated, so that the C identifier
 * CAMPROJ_POINT_<NAME> and the printed name <name> can never drift apart:
 * - OK: result valid;
 * - BEHIND_CAMERA: z <= 0 in the camera frame (perspective models), or depth <= 0 given
 *   to an unprojection;
 * - NONFINITE: input had NaN/Inf, or a result overflowed: beyond double's range, beyond
 *   the range of the output's type (a float32 output receives no infinities: a value past
 *   +-FLT_MAX gets this status and NaN instead), or, on the Vulkan backend, which computes
 *   in float32, beyond float's range anywhere along the computation (docs/architecture.md,
 *   "Rules", says where the backends may differ);
 * - OUT_OF_DOMAIN: outside the lens model's valid (monotonic) domain;
 * - NOT_CONVERGED: the iterative undistortion missed its criterion;
 * - OUTSIDE_IMAGE: valid projection, but outside the image bounds;
 * - OCCLUDED: valid projection, but behind the depth image at its pixel by more than the
 *   caller's tolerance: another surface hides the point (camproj/depth.h);
 * - NO_DEPTH: a depth image's pixel holds no depth (its empty value, a non-finite value,
 *   or a depth <= 0), so there is no point to unproject (camproj/depth.h).
 */
#define CAMPROJ_POINT_STATUS_LIST(X)                                                               \
    X(OK, ok, 0)                                                                                   \
    X(BEHIND_CAMERA, behind_camera, 1)                                                             \
    X(NONFINITE, nonfinite, 2)                                                                     \
    X(OUT_OF_DOMAIN, out_of_domain, 3)                                                             \
    X(NOT_CONVERGED, not_converged, 4)                                                             \
    X(OUTSIDE_IMAGE, outside_image, 5)                                                             \
    X(OCCLUDED, occluded, 6)                                                                       \
    X(NO_DEPTH, no_depth, 7)

/**
 * Outcome for one point of a bulk or single-point operation (the list above). Stored as
 * one byte per point. The CPU and Vulkan backends give the same code for the same input
 * except in the cases docs/architecture.md lists ("Where the backends may differ": cameras
 * and values beyond float32, the solver far outside any image, thresholds within float
 * rounding, ray lenses at their domain's edge), each asserted by the adversarial suites.
 */
typedef enum camproj_point_status {
#define CAMPROJ_POINT_STATUS_ENUM_(NAME, name, value) CAMPROJ_POINT_##NAME = value,
    CAMPROJ_POINT_STATUS_LIST(CAMPROJ_POINT_STATUS_ENUM_)
#undef CAMPROJ_POINT_STATUS_ENUM_
} camproj_point_status;

/** Number of distinct camproj_point_status values (for per-status counters). */
#define CAMPROJ_POINT_STATUS_COUNT_(NAME, name, value) +1
#define CAMPROJ_POINT_STATUS_COUNT                     (0 CAMPROJ_POINT_STATUS_LIST(CAMPROJ_POINT_STATUS_COUNT_))

/** Lower-case name of a point status, the list's second column: "ok", "behind_camera",
 *  "nonfinite", "out_of_domain", "not_converged", "outside_image", "occluded", "no_depth";
 *  "unknown" for other
 *  values. Never NULL. */
CAMPROJ_API const char *camproj_point_status_name(camproj_point_status status);

#ifdef __cplusplus
}
#endif

#endif
