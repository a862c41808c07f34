/**
 * @file camproj/calibration.h
 * @brief Calibration files: OpenCV FileStorage (YAML and JSON), ROS camera_info YAML and
 *        COLMAP cameras.txt, read into and written from one plain struct.
 *
 * Formats and what is read from each:
 * - ::CAMPROJ_CALIBRATION_OPENCV_YAML / ::CAMPROJ_CALIBRATION_OPENCV_JSON: what OpenCV's
 *   calibration samples and cv::FileStorage write. `camera_matrix` (3 x 3),
 *   `distortion_coefficients` (4, 5, 8, 12 or 14 values in OpenCV's order, or k1..k4
 *   when `fisheye_model` is nonzero; any other count is an error that names it), `image_width`, `image_height`, `extrinsic_parameters`
 *   (N x 6 rows rvec | tvec, world to camera), and the calibration target's `board_width`,
 *   `board_height`, `square_size` where present. The "%YAML:1.0" header and the
 *   `!!opencv-matrix` tag (JSON: `"type_id": "opencv-matrix"`) are accepted; matrices may
 *   also be plain sequences. Unknown keys are ignored. camproj also writes (and reads)
 *   `rectification_matrix` and `projection_matrix` so that a ROS file survives a trip
 *   through OpenCV's format.
 * - ::CAMPROJ_CALIBRATION_ROS_YAML: a sensor_msgs/CameraInfo calibration file
 *   (camera_calibration_parsers): `image_width`, `image_height`, `camera_name`,
 *   `camera_matrix`, `distortion_model` (plumb_bob: 5 coefficients, rational_polynomial:
 *   8, equidistant: k1..k4), `distortion_coefficients`, `rectification_matrix`,
 *   `projection_matrix`. ROS puts pixel centres at integer coordinates, like OpenCV.
 * - ::CAMPROJ_CALIBRATION_COLMAP_TEXT: COLMAP's cameras.txt, lines
 *   `CAMERA_ID MODEL WIDTH HEIGHT PARAMS...`; the first camera is read. Models and their
 *   parameters, in COLMAP's order, and camproj's lens:
 *   - SIMPLE_PINHOLE `f cx cy`: no lens, fx = fy = f
 *   - PINHOLE `fx fy cx cy`: no lens
 *   - SIMPLE_RADIAL `f cx cy k`: Brown-Conrady k1 = k
 *   - RADIAL `f cx cy k1 k2`: Brown-Conrady k1, k2
 *   - OPENCV `fx fy cx cy k1 k2 p1 p2`: Brown-Conrady, 4 coefficients
 *   - FULL_OPENCV `fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6`: Brown-Conrady, 8 coefficients
 *     (5 when k4 = k5 = k6 = 0)
 *   - SIMPLE_RADIAL_FISHEYE `f cx cy k`: Kannala-Brandt k1 = k
 *   - RADIAL_FISHEYE `f cx cy k1 k2`: Kannala-Brandt k1, k2
 *   - OPENCV_FISHEYE `fx fy cx cy k1 k2 k3 k4`: Kannala-Brandt k1..k4
 *   - FOV `fx fy cx cy omega`: ::CAMPROJ_DISTORTION_FOV (omega = 0: no lens)
 *   - THIN_PRISM_FISHEYE `fx fy cx cy k1 k2 p1 p2 k3 k4 sx1 sy1`:
 *     ::CAMPROJ_DISTORTION_THIN_PRISM_FISHEYE, the same order
 *   - RAD_TAN_THIN_PRISM_FISHEYE `fx fy cx cy k0..k5 p0 p1 s0..s3`:
 *     ::CAMPROJ_DISTORTION_FISHEYE624, the same order
 *   COLMAP puts the centre of the top-left pixel at (0.5, 0.5) where OpenCV puts it at
 *   (0, 0): reading subtracts 0.5 from cx and cy, writing adds it back (exact unless that
 *   crosses a power of two). Writing a camera with skew, a nonzero Brown-Conrady
 *   thin-prism or tilt term, or a lens COLMAP has no model for (UCM, EUCM, double sphere,
 *   Mei) gives ::CAMPROJ_ERROR_UNSUPPORTED. The writer picks the smallest model that holds
 *   the camera exactly. (COLMAP evaluates FOV near omega = 0 and near the image centre by
 *   truncated series; camproj uses the formula itself, which those approximate to about
 *   3e-9 relative.)
 * OpenCV's files and ROS camera_info hold Brown-Conrady and Kannala-Brandt lenses only:
 * writing another lens to them gives ::CAMPROJ_ERROR_UNSUPPORTED.
 *
 * Numbers are read and written in the "C" locale whatever the process's locale is, and
 * written with the fewest digits that read back to the same double, so that every format
 * round-trips the values it holds bit for bit.
 *
 * Errors: a file that cannot be read gives ::CAMPROJ_ERROR_IO; a malformed one
 * ::CAMPROJ_ERROR_PARSE, with camproj_last_error_message() naming the file, the line and
 * what was expected ("left.yml:14: camera_matrix: expected 9 numbers (3 x 3), found 8").
 * Inputs are bounded (::CAMPROJ_CALIBRATION_MAX_FILE_BYTES, nesting depth, no YAML
 * aliases), so no file makes the reader hang or exhaust memory.
 *
 * Ownership and thread-safety: a camproj_calibration owns its `views` array, freed by
 * camproj_calibration_clear(). The functions may run on different structs from several
 * threads at once; none changes the process's locale.
 */
#ifndef CAMPROJ_CALIBRATION_H
#define CAMPROJ_CALIBRATION_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "camproj/camera.h"
#include "camproj/memory.h"
#include "camproj/status.h"
#include "camproj/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Files larger than this are refused (::CAMPROJ_ERROR_PARSE) before they are parsed. */
#define CAMPROJ_CALIBRATION_MAX_FILE_BYTES (16u << 20)

/** A board of more inner corners (board_width x board_height) is no calibration target:
 *  such a file is refused (::CAMPROJ_ERROR_PARSE) rather than handed to code that
 *  allocates a point per corner. */
#define CAMPROJ_CALIBRATION_MAX_BOARD_CORNERS 1000000u

typedef enum camproj_calibration_format {
    /** Reading: from the content (and the extension); writing: from the extension
     *  (.yml / .yaml: OpenCV YAML, .json: OpenCV JSON, .txt: COLMAP). */
    CAMPROJ_CALIBRATION_AUTO = 0,
    CAMPROJ_CALIBRATION_OPENCV_YAML = 1,
    CAMPROJ_CALIBRATION_OPENCV_JSON = 2,
    CAMPROJ_CALIBRATION_ROS_YAML = 3,
    CAMPROJ_CALIBRATION_COLMAP_TEXT = 4,
} camproj_calibration_format;

/** One calibration view's pose, OpenCV's rvec | tvec (world, i.e. board, to camera). */
typedef struct camproj_calibration_view {
    camproj_vec3 rvec; /**< Rodrigues rotation vector, radians */
    camproj_vec3 tvec; /**< world origin in camera coordinates, world units */
} camproj_calibration_view;

typedef struct camproj_calibration {
    camproj_intrinsics intrinsics;   /**< pixels, OpenCV's pixel-centre convention */
    camproj_distortion distortion;   /**< OpenCV coefficient order */
    uint32_t image_width;            /**< pixels; 0 when the file has none */
    uint32_t image_height;           /**< pixels; 0 when the file has none */
    bool has_rectification;           /**< true when `rectification` came from the file */
    camproj_mat3 rectification;      /**< ROS R (identity when absent) */
    bool has_projection;              /**< true when `projection` came from the file */
    camproj_mat34 projection;        /**< ROS P, pixels (zero when absent) */
    size_t view_count;               /**< rows of extrinsic_parameters */
    camproj_calibration_view *views; /**< owned, `view_count` entries, or NULL */
    uint32_t board_width;            /**< inner corners per row of the target; 0: unknown */
    uint32_t board_height;           /**< inner corners per column; 0: unknown */
    double square_size;              /**< world units; 0: unknown */
    char camera_name[128];           /**< ROS camera_name, NUL-terminated; "" when absent */
    uint32_t camera_id;              /**< COLMAP CAMERA_ID; 1 when absent */
} camproj_calibration;

/** An empty calibration: zeros, identity rectification, no views, camera_id 1. */
CAMPROJ_API camproj_calibration camproj_calibration_empty(void);

/** Frees `views` and resets `*cal` to camproj_calibration_empty(). NULL is a no-op. */
CAMPROJ_API void camproj_calibration_clear(camproj_calibration *cal);

/**
 * Reads a calibration file into `*out`, which must not own views: pass one that is
 * camproj_calibration_empty(), zero-initialised or cleared (camproj_calibration_clear()).
 * One that still holds views is refused with INVALID_ARGUMENT and left as it is, so
 * that nothing is leaked; after any other failure `*out` is camproj_calibration_empty(). `format`
 * AUTO recognises the format from the content: OpenCV's "%YAML" header, a JSON object, a ROS file
 * by its `distortion_model` / `camera_name` / `projection_matrix` keys, COLMAP's columns.
 */
CAMPROJ_API camproj_status camproj_calibration_read(const char *path,
                                                    camproj_calibration_format format,
                                                    camproj_calibration *out);

/**
 * As camproj_calibration_read() from `size` bytes at `data` (which need not be
 * NUL-terminated); `name` (may be NULL) stands for the file in error messages.
 */
CAMPROJ_API camproj_status camproj_calibration_read_memory(const void *data, size_t size,
                                                           const char *name,
                                                           camproj_calibration_format format,
                                                           camproj_calibration *out);

/**
 * Writes `cal` to `path` (replacing it) in `format` (AUTO: by the extension).
 * UNSUPPORTED where the format cannot hold the camera exactly (COLMAP, see above; ROS
 * has no tilt or thin-prism terms); INVALID_ARGUMENT for a calibration that does not
 * validate (camproj_calibration_get_camera()); ERROR_IO when the file cannot be written.
 */
CAMPROJ_API camproj_status camproj_calibration_write(const camproj_calibration *cal,
                                                     const char *path,
                                                     camproj_calibration_format format);

/**
 * Writes `cal` into a buffer the library allocates: `*data` (NUL-terminated, `*size`
 * bytes without the NUL) is freed with camproj_free().
 */
CAMPROJ_API camproj_status camproj_calibration_write_memory(const camproj_calibration *cal,
                                                            camproj_calibration_format format,
                                                            char **data, size_t *size);

/**
 * The perspective camera of the calibration: its intrinsics, distortion and image size,
 * placed by view `view` (0-based row of extrinsic_parameters), or at the identity when
 * `view` is CAMPROJ_CALIBRATION_NO_VIEW. INVALID_ARGUMENT for a view out of range or a
 * calibration whose intrinsics or distortion do not validate.
 */
#define CAMPROJ_CALIBRATION_NO_VIEW ((size_t)-1)
CAMPROJ_API camproj_status camproj_calibration_get_camera(const camproj_calibration *cal, size_t view,
                                                      camproj_camera *out);

/** The format AUTO would write `path` in, from its extension; AUTO when unknown. */
CAMPROJ_API camproj_calibration_format camproj_calibration_format_from_path(const char *path);

/** "opencv-yaml", "opencv-json", "ros", "colmap", "auto"; never NULL. */
CAMPROJ_API const char *camproj_calibration_format_name(camproj_calibration_format format);

/** The inverse of camproj_calibration_format_name() (also "yaml", "yml", "json", "txt");
 *  returns false and leaves `*out` alone for an unknown name. */
CAMPROJ_API bool camproj_calibration_format_parse(const char *name, camproj_calibration_format *out);

#ifdef __cplusplus
}
#endif

#endif
