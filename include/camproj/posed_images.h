/**
 * @file camproj/posed_images.h
 * @brief Posed photographs: COLMAP's images.txt (the text form of a sparse model's
 *        registered images), read and written.
 *
 * images.txt has two lines per image: `IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME`, then
 * the image's 2D points (`X Y POINT3D_ID ...`, possibly empty), which camproj skips on
 * reading and writes empty. The quaternion (w first) and the translation are the
 * world-to-camera pose, X_c = R(q) X_w + t, camproj_extrinsics' convention (and OpenCV's
 * rvec/tvec); CAMERA_ID names a camera of the model's cameras.txt
 * (camproj_calibration_read() reads its first). Lines starting with '#' before an image
 * line, and blank lines there, are comments.
 *
 * Reading checks every line and names file and line in errors ("images.txt:7: QW QX QY
 * QZ: the quaternion's length is 0.5, not 1 (to 1e-6)"): IMAGE_ID and CAMERA_ID are
 * unsigned 32-bit integers, IMAGE_IDs unique; the quaternion is within 1e-6 of unit
 * length (held as written: camproj_posed_image_extrinsics() normalises it), the numbers
 * finite; NAME is the rest of the line without its
 * surrounding blanks, not empty. (COLMAP's own reader stops a name at its first space;
 * such names are read whole here and refused by the writer.) Files are bounded by
 * ::CAMPROJ_POSED_IMAGES_MAX_FILE_BYTES, whose bulk in a large model is the 2D points.
 *
 * Writing gives COLMAP's header and, per image in the list's order, its line with the
 * shortest digits that read back to the same double (in the "C" locale), and an empty
 * points line: a list written and read back is the same to the bit (the quaternion
 * exactly as held), and a file camproj wrote comes back byte for byte.
 *
 * Ownership and thread-safety: a camproj_posed_images filled by a reader owns its array
 * and the names, freed by camproj_posed_images_clear(). One built by the caller for the
 * writers is read only. The functions may run on different lists from several threads.
 */
#ifndef CAMPROJ_POSED_IMAGES_H
#define CAMPROJ_POSED_IMAGES_H

#include <stddef.h>
#include <stdint.h>

#include "camproj/memory.h"
#include "camproj/pose.h"
#include "camproj/status.h"
#include "camproj/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Files larger than this (1 GiB) are refused (::CAMPROJ_ERROR_PARSE) before parsing. */
#define CAMPROJ_POSED_IMAGES_MAX_FILE_BYTES ((size_t)1 << 30)

/** One registered image: its ids, its world-to-camera pose and its file name. */
typedef struct camproj_posed_image {
    uint32_t image_id;
    uint32_t camera_id;       /**< the camera of cameras.txt it was taken with */
    camproj_quat rotation;    /**< world -> camera, unit length (QW QX QY QZ) */
    camproj_vec3 translation; /**< the world origin in camera coordinates, world units */
    const char *name;         /**< the image's file name, NUL-terminated */
} camproj_posed_image;

/** A list of posed images. A zero-initialised struct is the empty list. */
typedef struct camproj_posed_images {
    size_t count;
    camproj_posed_image *images; /**< `count` entries (owned when a reader filled it) */
} camproj_posed_images;

/**
 * Reads images.txt into `*out`, which must be empty (zero-initialised or cleared); one
 * that holds images is refused with INVALID_ARGUMENT and left as it is. IO when the file
 * cannot be read, PARSE for a malformed one; `*out` is empty after any failure.
 */
CAMPROJ_API camproj_status camproj_posed_images_read(const char *path, camproj_posed_images *out);

/** As camproj_posed_images_read() from `size` bytes at `data` (which need not be
 *  NUL-terminated); `name` (may be NULL) names it in messages. */
CAMPROJ_API camproj_status camproj_posed_images_read_memory(const void *data, size_t size,
                                                            const char *name,
                                                            camproj_posed_images *out);

/** Frees what a reader allocated and empties `*images`. NULL is a no-op. */
CAMPROJ_API void camproj_posed_images_clear(camproj_posed_images *images);

/**
 * Writes `images` as images.txt into a buffer freed with camproj_free() (`*size` bytes,
 * NUL-terminated). INVALID_ARGUMENT for a non-unit or non-finite quaternion, a
 * non-finite translation, a repeated IMAGE_ID, or a name that is empty or holds a blank,
 * or a control character (COLMAP reads a name up to its first space).
 */
CAMPROJ_API camproj_status camproj_posed_images_write_memory(const camproj_posed_images *images,
                                                             char **data, size_t *size);

/** Writes `images` to `path` (replacing it), as camproj_posed_images_write_memory(). */
CAMPROJ_API camproj_status camproj_posed_images_write(const camproj_posed_images *images,
                                                      const char *path);

/** The image's pose as extrinsics (R of its quaternion, its translation). */
CAMPROJ_API camproj_status camproj_posed_image_extrinsics(const camproj_posed_image *image,
                                                          camproj_extrinsics *out);

#ifdef __cplusplus
}
#endif

#endif
