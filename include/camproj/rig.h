/**
 * @file camproj/rig.h
 * @brief Multi-camera calibrations (rigs) as the calibration tools of robotics write them:
 *        Kalibr's camchain.yaml and Basalt's calibration JSON, read and written.
 *
 * A rig is up to ::CAMPROJ_RIG_MAX_CAMERAS cameras, each with its intrinsics, lens, image
 * size and its pose in the rig's frame: camera 0's own frame for a Kalibr camchain (whose
 * `T_cn_cnm1` chain gives each camera relative to the one before) or the IMU's for a
 * camchain-imucam, and the IMU's for Basalt (`T_imu_cam`). A stereo pair reads in one go; camproj_rig_relative_pose() gives the pose
 * camproj_stereo_rectify() takes.
 *
 * Kalibr (`camN:` mappings, N from 0 without gaps): `camera_model` and `intrinsics`
 * - pinhole `[fu, fv, pu, pv]`, omni `[xi, fu, fv, pu, pv]` (Mei's model),
 *   ds `[xi, alpha, fu, fv, pu, pv]`, eucm `[alpha, beta, fu, fv, pu, pv]`;
 * `distortion_model` and `distortion_coeffs`: radtan `[k1, k2, r1, r2]` (Brown-Conrady's
 * k1 k2 p1 p2), equidistant `[k1, k2, k3, k4]` (Kannala-Brandt), fov `[w]`, none `[]`;
 * `resolution: [width, height]`; `T_cn_cnm1` (4 x 4, camera n-1 to camera n) for n >= 1;
 * camchain-imucam's `T_cam_imu` (IMU to camera): cam0's, when present, makes the IMU's frame
 * the rig's (the others' follow the T_cn_cnm1 chain; the writer writes T_cam_imu for every
 * camera when camera 0 is not at the rig's origin, so a Basalt rig keeps its IMU frame).
 * camproj reads the combinations that are one of its lenses: pinhole with any of the four
 * distortions, omni with radtan or none (Mei with zero k1 k2 p1 p2), ds and eucm with none.
 * Other keys (rostopic, cam_overlaps, timeshift_cam_imu, ...) are ignored.
 *
 * Basalt (`value0` with `T_imu_cam`, a list of {px, py, pz, qx, qy, qz, qw}; `intrinsics`,
 * a list of {camera_type, intrinsics: {named parameters}}; `resolution`, a list of
 * [width, height]): camera_type pinhole `fx fy cx cy`, kb4 `+ k1 k2 k3 k4`, ucm `+ alpha`,
 * eucm `+ alpha beta`, ds `+ xi alpha`, fov `+ w`, pinhole-radtan8 `+ k1 k2 p1 p2 k3 k4 k5
 * k6 rpmax` (OpenCV's 8-coefficient model; rpmax, Basalt's validity radius, is read and
 * checked for a number but camproj uses its own valid domain, distortion.h, and writes
 * that as rpmax). Quaternions are normalised when within 1e-6 of unit length, refused
 * otherwise. Other keys (vignette, IMU calibration, ...) are ignored.
 *
 * Both tools put pixel centres at integer coordinates, as OpenCV and camproj do. Neither
 * format has skew; UCM written to Kalibr becomes eucm with beta = 1 (the same camera).
 * Writing a camera a format cannot hold is ::CAMPROJ_ERROR_UNSUPPORTED naming it. Numbers
 * are read and written as in calibration.h (the "C" locale, shortest round-trip digits),
 * so a rig written and read back is the same to the bit. Errors name file and line.
 *
 * Thread-safety: pure functions on caller-owned values. A camproj_rig owns no memory.
 */
#ifndef CAMPROJ_RIG_H
#define CAMPROJ_RIG_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "camproj/camera.h"
#include "camproj/memory.h"
#include "camproj/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CAMPROJ_RIG_MAX_CAMERAS 16

typedef enum camproj_rig_format {
    CAMPROJ_RIG_AUTO = 0,   /**< reading: from the content; writing: from the extension */
    CAMPROJ_RIG_KALIBR = 1, /**< camchain.yaml (.yaml, .yml) */
    CAMPROJ_RIG_BASALT = 2, /**< calibration JSON (.json) */
} camproj_rig_format;

/** "kalibr", "basalt", "auto"; "unknown" otherwise. Never NULL. */
CAMPROJ_API const char *camproj_rig_format_name(camproj_rig_format format);
/** The inverse of camproj_rig_format_name(); false (and *out untouched) otherwise. */
CAMPROJ_API bool camproj_rig_format_parse(const char *name, camproj_rig_format *out);

typedef struct camproj_rig_camera {
    camproj_intrinsics intrinsics; /**< pixels, zero skew */
    camproj_distortion distortion;
    uint32_t image_width, image_height; /**< pixels */
    /** Rig frame -> this camera (X_c = R X_rig + t); the identity for Kalibr's cam0. */
    camproj_extrinsics from_rig;
} camproj_rig_camera;

typedef struct camproj_rig {
    size_t camera_count;
    camproj_rig_camera cameras[CAMPROJ_RIG_MAX_CAMERAS];
} camproj_rig;

/** Reads a rig file; `*out` is zeroed on failure. PARSE errors name file and line; IO
 *  when the file cannot be read. Files are bounded as calibration.h's. */
CAMPROJ_API camproj_status camproj_rig_read(const char *path, camproj_rig_format format,
                                            camproj_rig *out);

/** As camproj_rig_read() from `size` bytes at `data`; `name` (may be NULL) names it in
 *  messages. */
CAMPROJ_API camproj_status camproj_rig_read_memory(const void *data, size_t size, const char *name,
                                                   camproj_rig_format format, camproj_rig *out);

/** Writes `rig` into a buffer freed with camproj_free() (`*size`
 *  bytes, NUL-terminated). INVALID_ARGUMENT for a rig whose cameras do not validate;
 *  UNSUPPORTED for a camera the format cannot hold. */
CAMPROJ_API camproj_status camproj_rig_write_memory(const camproj_rig *rig,
                                                    camproj_rig_format format, char **data,
                                                    size_t *size);

/** Writes `rig` to `path` (AUTO: .yaml / .yml Kalibr, .json Basalt). */
CAMPROJ_API camproj_status camproj_rig_write(const camproj_rig *rig, const char *path,
                                             camproj_rig_format format);

/** Camera `index` of the rig as a perspective camera whose world frame is the rig's. */
CAMPROJ_API camproj_status camproj_rig_get_camera(const camproj_rig *rig, size_t index,
                                                  camproj_camera *out);

/** The pose of camera `to` relative to camera `from` (X_to = R X_from + t), as
 *  camproj_stereo_rectify() takes for the pair (from, to). */
CAMPROJ_API camproj_status camproj_rig_relative_pose(const camproj_rig *rig, size_t from,
                                                     size_t to, camproj_extrinsics *out);

#ifdef __cplusplus
}
#endif

#endif
