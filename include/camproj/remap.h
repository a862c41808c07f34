/**
 * @file camproj/remap.h
 * @brief Image warping through a map, as cv::remap does it, with exact weights.
 *
 * For every destination pixel (u, v) the map holds a position (x, y) in the source image
 * (pixel centres at integer coordinates, as in OpenCV and camproj/maps.h); the
 * destination pixel is the source interpolated there:
 * - nearest: the pixel at (round(x), round(y)), halves rounding to even as cvRound;
 * - bilinear: the 2 x 2 neighbours weighted by the fractional parts, computed in float32
 *   and never quantised to 1/32 pixel as OpenCV's fixed-point tables are;
 * - bicubic: the 4 x 4 neighbours with Keys' cubic of a = -0.75 (OpenCV's weights).
 *
 * Source pixels outside the image follow the border rule: CONSTANT reads them as
 * `border_value`, REPLICATE as the nearest edge pixel, and TRANSPARENT leaves the
 * destination pixel as it was whenever one of the source pixels its result depends on
 * (those with a nonzero weight) lies outside. A map entry that is NaN (no valid source,
 * camproj/maps.h) gives `border_value` (CONSTANT and REPLICATE) or leaves the destination
 * pixel unchanged (TRANSPARENT). An infinite coordinate is not "no source" but a position
 * far outside the image: REPLICATE takes the edge pixel, CONSTANT the border value,
 * TRANSPARENT leaves the pixel; both backends follow this rule. Integer results are rounded to
 * nearest and saturated.
 *
 * Pixel types U8, U16 and F32 with 1, 3 or 4 interleaved channels; source and destination
 * have the same type and channel count and any row stride; the map has the destination's
 * size. There is no size limit other than memory: coordinates and offsets are 64-bit, and
 * the Vulkan backend tiles images larger than a storage-buffer binding.
 *
 * Thread-safety: like points.h. The destination must not overlap the source or the map.
 */
#ifndef CAMPROJ_REMAP_H
#define CAMPROJ_REMAP_H

#include <stdbool.h>

#include "camproj/context.h"
#include "camproj/image.h"
#include "camproj/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Bilinear is 0 so that a zero-initialised camproj_remap_options is the default. */
typedef enum camproj_interpolation {
    CAMPROJ_INTERPOLATION_BILINEAR = 0,
    CAMPROJ_INTERPOLATION_NEAREST = 1,
    CAMPROJ_INTERPOLATION_BICUBIC = 2,
} camproj_interpolation;

typedef enum camproj_border {
    CAMPROJ_BORDER_CONSTANT = 0,
    CAMPROJ_BORDER_REPLICATE = 1,
    CAMPROJ_BORDER_TRANSPARENT = 2,
} camproj_border;

/** "bilinear", "nearest", "bicubic"; "unknown" otherwise. Never NULL. */
CAMPROJ_API const char *camproj_interpolation_name(camproj_interpolation interpolation);
/** The interpolation a name of camproj_interpolation_name() names; false otherwise. */
CAMPROJ_API bool camproj_interpolation_parse(const char *name, camproj_interpolation *out);
/** "constant", "replicate", "transparent"; "unknown" otherwise. Never NULL. */
CAMPROJ_API const char *camproj_border_name(camproj_border border);
/** The border a name of camproj_border_name() names; false otherwise. */
CAMPROJ_API bool camproj_border_parse(const char *name, camproj_border *out);

typedef struct camproj_remap_options {
    camproj_interpolation interpolation;
    camproj_border border;
    /** Per channel, in the pixel type's units (rounded and saturated for U8 and U16). */
    double border_value[4];
} camproj_remap_options;

/** Bilinear, constant border of 0: the same as a zero-initialised struct. */
CAMPROJ_API camproj_remap_options camproj_remap_options_default(void);

/** A map to read: interleaved (xy: F32, 2 channels) or, when xy.data is NULL, planar
 *  (x and y: F32, 1 channel each), as camproj_undistort_map() writes them. */
typedef struct camproj_map_view {
    camproj_image_view xy;
    camproj_image_view x, y;
} camproj_map_view;

/**
 * dst(u, v) = src interpolated at map(u, v). `options` NULL means the defaults. Errors:
 * INVALID_ARGUMENT for NULL or empty views, a map of another size than dst, types or
 * channel counts that differ or are unsupported, strides below a row, an interpolation or
 * border out of range, a non-finite border value; SIZE_OVERFLOW for extents that do not
 * fit in memory; BUFFER_OVERLAP if dst shares memory with src or the map. On error
 * nothing is written.
 */
CAMPROJ_API camproj_status camproj_remap(camproj_context *ctx, const camproj_image_view *src,
                                         const camproj_map_view *map, const camproj_image_view *dst,
                                         const camproj_remap_options *options);

#ifdef __cplusplus
}
#endif

#endif
