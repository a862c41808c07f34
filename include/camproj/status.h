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
 * "camproj_project_points: points.stride 8 is smaller than one point (24 bytes)").
 * Empty string if no call has failed in this thread. Never NULL. The text is valid until
 * the next camproj call in the same thread.
 */
CAMPROJ_API const char *camproj_last_error_message(void);

/**
 * Outcome for one point of a bulk or single-point operation. Stored as one byte per point.
 * The CPU and GPU backends produce identical codes for the same input.
 */
typedef enum camproj_point_status {
    CAMPROJ_POINT_OK = 0,            /**< result valid */
    CAMPROJ_POINT_BEHIND_CAMERA = 1, /**< z <= 0 in the camera frame (perspective models), or
                                          depth <= 0 given to an unprojection */
    CAMPROJ_POINT_NONFINITE = 2,     /**< input had NaN/Inf, or the result overflowed */
    CAMPROJ_POINT_OUT_OF_DOMAIN = 3, /**< outside the lens model's valid (monotonic) domain */
    CAMPROJ_POINT_NOT_CONVERGED = 4, /**< the iterative undistortion missed its criterion */
    CAMPROJ_POINT_OUTSIDE_IMAGE = 5, /**< valid projection, but outside the image bounds */
} camproj_point_status;

/** Number of distinct camproj_point_status values (for per-status counters). */
#define CAMPROJ_POINT_STATUS_COUNT 6

/** Lower-case name of a point status: "ok", "behind", "nonfinite", "out_of_domain",
 *  "not_converged", "out_of_image"; "unknown" for other values. Never NULL. */
CAMPROJ_API const char *camproj_point_status_name(camproj_point_status status);

#ifdef __cplusplus
}
#endif

#endif
