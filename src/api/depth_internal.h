/* Internal: the validation that depth rendering (depth.c), visibility (visibility.c),
 * colour sampling (colors.c) and depth images to clouds (depth_cloud.c) share: the checked
 * options, the render after validation, and the depth image a visibility test reads. */
#ifndef CAMPROJ_API_DEPTH_INTERNAL_H
#define CAMPROJ_API_DEPTH_INTERNAL_H

#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#include "api/images.h"
#include "backend.h"
#include "camproj/depth.h"
#include "camproj/visibility.h"
#include "host/depth_reader.h"
#include "host/pixel_chunks.h"
#include "host/zbuffer_render.h"

camproj_status cp_check_depth_options(const camproj_depth_options *o, bool u16, cp_depth_rules *r);

/* camproj_render_depth() after validation: the points are `points`, or `resident` when it
 * is not NULL (then `points` is unused); `base` is the prepared camera without image
 * bounds, `depth` F32 or U16 as `rules` says, `index` and `hits` absent (data NULL) or
 * U32 of the same size. Nothing reaches the images unless every chunk succeeds. */
camproj_status cp_render_depth_checked(camproj_context *ctx, const cp_project_job *base,
                                       const cp_view *points,
                                       const camproj_resident_points *resident,
                                       const cp_depth_rules *rules, const cp_image *depth,
                                       const cp_image *index, const cp_image *hits,
                                       cp_counts counts);

/* The prepared camera without image bounds (footprints and pixels are clipped to the image
 * instead), in an otherwise empty projection job. */
camproj_status cp_prepare_unbounded_camera(const camproj_camera *camera, cp_project_job *base);

/* Checks `view` (1 channel, F32 or U16) and the units and empty value it is read with
 * (units_per_metre 0 means 1000, as camproj_depth_options). */
camproj_status cp_depth_reader_init(const camproj_image_view *view, const char *name,
                                    double units_per_metre, double empty_value,
                                    cp_depth_reader *out);

camproj_status cp_check_visibility_options(const camproj_visibility_options *o,
                                           cp_visibility_rules *out);

/* The depth image visibility tests against: the caller's (`given`, not NULL), or one
 * rendered from `points` with options->depth into `*owned` (F32, NaN where empty), which
 * the caller frees. The camera gives the rendered image's size. */
camproj_status cp_visibility_image(camproj_context *ctx, const camproj_camera *camera,
                                   const cp_project_job *base, const cp_view *points,
                                   const camproj_image_view *given, const char *given_name,
                                   const camproj_visibility_options *options, float **owned,
                                   cp_depth_reader *reader);

#endif
