/**
 * @file camproj/undistorter.h
 * @brief Undistortion for video and batches: built once, then frame after frame.
 *
 * An undistorter fixes a camera, the maps.h options (rectification R, new intrinsics),
 * the output size, the pixel format and the remap.h options at creation, and then turns
 * each distorted frame into an undistorted one with nothing rebuilt:
 * - CAMPROJ_UNDISTORTER_MAP computes the map once (camproj_undistort_map) and keeps it; on
 *   the Vulkan backend it stays in device memory, so a frame costs its own upload, one
 *   kernel and its download.
 * - CAMPROJ_UNDISTORTER_FUSED stores no map: every frame computes each pixel's source
 *   position from the camera model itself (cp_map_source, in the remap loop or kernel),
 *   trading arithmetic for the memory traffic of reading a map.
 * Both give what camproj_undistort_map() followed by camproj_remap() gives (to float
 * rounding of the positions on the Vulkan backend, where the fused kernel works in
 * float32).
 *
 * A compact map (MAP mode, options.max_map_error > 0) keeps the map as a grid instead: the
 * exact map at nodes every 8 to 64 pixels, interpolated bilinearly between them as each
 * row is remapped, so that no full-resolution map is read (a 1080p map of 16 MB becomes
 * tens of kilobytes). The undistorter chooses the spacing and measures the position error
 * of every cell against the exact map (each cell's four edges, every pixel along them,
 * and its centre; or every pixel with check_every_pixel); a cell beyond the bound, or
 * one that holds a pixel without a source (outside the lens's valid domain), is
 * evaluated exactly per pixel, so such pixels stay without a source exactly as in the
 * exact map. camproj_undistorter_get_info() reports the spacing and the error achieved.
 * The CPU backend reads the grid in its row loop; the Vulkan backend keeps the full
 * map the grid gives, so there it saves creation time, not memory.
 *
 * Source frames have the camera's image size (camera->image_width x image_height, which
 * must be set); destination frames have the output size.
 *
 * Ownership and thread-safety: the undistorter copies what it needs from its arguments
 * and refers to its context, which must outlive it (camproj_context_destroy() aborts with
 * a message while an undistorter is alive). One undistorter may run frames from
 * several threads at once (it is never modified after creation); frames are the caller's.
 */
#ifndef CAMPROJ_UNDISTORTER_H
#define CAMPROJ_UNDISTORTER_H

#include <stdbool.h>

#include "camproj/camera.h"
#include "camproj/context.h"
#include "camproj/image.h"
#include "camproj/maps.h"
#include "camproj/remap.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum camproj_undistorter_mode {
    CAMPROJ_UNDISTORTER_MAP = 0,   /**< a map computed once and kept */
    CAMPROJ_UNDISTORTER_FUSED = 1, /**< no map: source positions computed per frame */
} camproj_undistorter_mode;

/** "map", "fused"; "unknown" otherwise. Never NULL. */
CAMPROJ_API const char *camproj_undistorter_mode_name(camproj_undistorter_mode mode);
/** The mode a name of camproj_undistorter_mode_name() names; false otherwise. */
CAMPROJ_API bool camproj_undistorter_mode_parse(const char *name, camproj_undistorter_mode *out);

/** Options of camproj_undistorter_create(). A zero-initialised struct is the default (no
 *  rectification, the camera's size, bilinear with a constant 0 border, MAP mode), as is
 *  NULL. */
typedef struct camproj_undistorter_options {
    camproj_map_options map;     /**< rectification and new intrinsics (NULL: none) */
    uint32_t width, height;      /**< output size in pixels; 0 x 0: the camera's */
    camproj_remap_options remap; /**< interpolation and border */
    camproj_undistorter_mode mode;
    /** A compact map (see above) whose position error is at most this many pixels at
     *  every checked pixel, in (0, 1]; 0 (the default): the exact full map. MAP mode
     *  only. For example 0.01: a 50th of OpenCV's fixed-point maps' 1/32-pixel step. */
    double max_map_error;
    /** Compact maps: measure the error at every pixel (a full map's work at creation)
     *  rather than along the cells' edges and at their centres. */
    bool check_every_pixel;
} camproj_undistorter_options;

/** What an undistorter keeps (camproj_undistorter_get_info()). */
typedef struct camproj_undistorter_info {
    camproj_undistorter_mode mode;
    /** Compact maps: the pixels between grid nodes (a power of two, 8 to 64); 0 for an
     *  exact full map and for FUSED. */
    uint32_t grid_spacing;
    /** Compact maps: the largest position error measured (pixels), at most the
     *  requested max_map_error; 0 otherwise. */
    double map_error;
    /** Compact maps: the share of the output's pixels evaluated exactly (0 to 1). */
    double exact_share;
    /** Compact maps: how many pixels the error was measured at. */
    size_t checked_pixels;
    /** Host bytes kept for the map (0 where the backend keeps it, or none). */
    size_t map_bytes;
} camproj_undistorter_info;

typedef struct camproj_undistorter camproj_undistorter;

/** A zero-initialised struct: the defaults above. */
CAMPROJ_API camproj_undistorter_options camproj_undistorter_options_default(void);

/**
 * Creates an undistorter for frames of `type` and `channels` (1, 3 or 4): what the
 * caller's frames are, so required, never guessed. `options` may be NULL (the defaults).
 * `*out` is NULL on failure. INVALID_ARGUMENT for NULL arguments, an affine camera or one
 * without an image size, bad options (as camproj_undistort_map() and camproj_remap()), an
 * unknown mode, type or channel count, a max_map_error outside [0, 1] or with FUSED;
 * SIZE_OVERFLOW for sizes that do not fit;
 * OUT_OF_MEMORY / DEVICE_OUT_OF_MEMORY when the map cannot be kept.
 */
CAMPROJ_API camproj_status camproj_undistorter_create(camproj_context *ctx,
                                                      const camproj_camera *camera,
                                                      camproj_pixel_type type, unsigned channels,
                                                      const camproj_undistorter_options *options,
                                                      camproj_undistorter **out);

/**
 * dst = src undistorted. src: the camera's size; dst: the output size; both of the
 * undistorter's type and channels, any strides, not overlapping. On error nothing is
 * written.
 */
CAMPROJ_API camproj_status camproj_undistorter_run(const camproj_undistorter *undistorter,
                                                   const camproj_image_view *src,
                                                   const camproj_image_view *dst);

/**
 * Writes the source position of every output pixel as the undistorter reads it into `xy`
 * (F32, 2 channels, the output size, any stride; NaN where there is no source): the
 * exact map (camproj_undistort_map()), or a compact map's interpolated positions, so that
 * camproj_remap() with it gives what camproj_undistorter_run() gives. Computes the exact
 * map on every call. INVALID_ARGUMENT for NULL or a view of another size or format.
 */
CAMPROJ_API camproj_status camproj_undistorter_get_map(const camproj_undistorter *undistorter,
                                                       const camproj_image_view *xy);

/** Fills `info`. INVALID_ARGUMENT if either pointer is NULL. */
CAMPROJ_API camproj_status camproj_undistorter_get_info(const camproj_undistorter *undistorter,
                                                        camproj_undistorter_info *info);

/** NULL is a no-op. */
CAMPROJ_API void camproj_undistorter_destroy(camproj_undistorter *undistorter);

#ifdef __cplusplus
}
#endif

#endif
