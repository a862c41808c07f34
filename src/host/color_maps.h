/* Internal: camproj_sample_colors() on the host, for every backend: the backend projects
 * the points and samples the photograph (its remap), the host builds the map between. */
#ifndef CAMPROJ_HOST_COLOR_MAPS_H
#define CAMPROJ_HOST_COLOR_MAPS_H

#include "backend.h"
#include "camproj/colors.h"
#include "host/depth_reader.h"
#include "host/pixel_chunks.h"

/* Each point of `in` (validated) projected with `base` (no image bounds), tested against
 * `reader` when o->occlusion_aware, and sampled from sampling->src into `values` (records
 * of one pixel); its status into `status` (when its data is set) and added to `counts`.
 * Only the backend can fail, and then after writing earlier chunks. */
camproj_status cp_host_sample_colors(camproj_context *ctx, const cp_project_job *base,
                                     const cp_view *in, const camproj_color_options *o,
                                     const cp_visibility_rules *vis, const cp_depth_reader *reader,
                                     const cp_remap_job *sampling, const cp_view *values,
                                     const cp_view *status, cp_counts counts);

#endif
