/**
 * @file camproj/colors.h
 * @brief The colour of each point of a cloud, sampled from a photograph, occlusion-aware.
 *
 * camproj_sample_colors() projects each point through the camera and samples the image at
 * its projection with camproj_remap()'s interpolation and border rules (camproj/remap.h):
 * the values are exactly those camproj_remap() gives at that position (rounded to float32,
 * as a remap map holds it), on either backend, since it is the backend's remap that
 * samples. Nearest sampling therefore rounds halves to even, as remap does, while the
 * pixel that decides OUTSIDE_IMAGE and visibility is floor(u + 0.5), floor(v + 0.5). With occlusion on, a point another
 * surface hides (camproj/visibility.h) is not sampled, so a lidar cloud takes no colour
 * from the object in front of it.
 *
 * Thread-safety: safe; concurrent calls on one context are allowed.
 */
#ifndef CAMPROJ_COLORS_H
#define CAMPROJ_COLORS_H

#include <stdbool.h>
#include <stddef.h>

#include "camproj/camera.h"
#include "camproj/context.h"
#include "camproj/image.h"
#include "camproj/points.h"
#include "camproj/remap.h"
#include "camproj/status.h"
#include "camproj/visibility.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Options of camproj_sample_colors() (zero-initialised: bilinear, constant border 0, no
 *  occlusion test). */
typedef struct camproj_color_options {
    /** Interpolation and border rule, as camproj_remap(). Under TRANSPARENT a point whose
     *  taps leave the image keeps the value its output element held. */
    camproj_remap_options sampling;
    /** Sample only visible points: occluded ones get OCCLUDED and are not sampled. */
    bool occlusion_aware;
    /** The occlusion test's tolerances and, when `depth` is NULL, how the depth image is
     *  rendered from the points (camproj/visibility.h). */
    camproj_visibility_options visibility;
    /** Occlusion-aware only: the depth image to test against (as
     *  camproj_point_visibility()), or NULL to render it from the points (the camera then
     *  needs an image size, which must be the image's). */
    const camproj_image_view *depth;
} camproj_color_options;

/** The defaults (the zero-initialised struct). */
CAMPROJ_API camproj_color_options camproj_color_options_default(void);

/** Where camproj_sample_colors() writes. */
typedef struct camproj_color_outputs {
    /** Required: per point, the image's channel count of values of the image's pixel type
     *  (3 bytes for an RGB U8 image), `stride` bytes apart (at least one element), room for
     *  `count` points. So colours can land in the caller's own point records. Points that
     *  are not sampled get zeros (U8, U16) or NaN (F32). */
    void *values;
    size_t count;
    size_t stride;
    /** Optional (NULL data): one camproj_point_status byte per point. */
    camproj_output_view status;
} camproj_color_outputs;

/**
 * Samples `image` (U8, U16 or F32; 1, 3 or 4 channels; the camera's size when the camera
 * has one) at each point's projection. Status per point: OK (sampled), OUTSIDE_IMAGE (its
 * pixel, floor(u + 0.5), floor(v + 0.5), is outside the image: not sampled), OCCLUDED
 * (occlusion-aware only: not sampled), or the projection's failure (BEHIND_CAMERA,
 * NONFINITE, OUT_OF_DOMAIN: not sampled). A point inside the image whose taps reach past
 * its edge takes the border rule for those taps. `options` and `counts` may be NULL.
 *
 * Fails, with nothing written, on: invalid views; an image or depth image of the wrong size
 * or type; outputs that overlap each other, the points or the images; invalid options.
 * Memory: a bounded chunk, plus when rendering the depth image 12 bytes per pixel.
 */
CAMPROJ_API camproj_status camproj_sample_colors(camproj_context *ctx, const camproj_camera *camera,
                                                 const camproj_input_view *points,
                                                 const camproj_image_view *image,
                                                 const camproj_color_options *options,
                                                 const camproj_color_outputs *outputs,
                                                 camproj_point_counts *counts);

#ifdef __cplusplus
}
#endif

#endif
