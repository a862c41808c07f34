/* Internal: the visibility test of camproj_point_visibility() on the host, for every
 * backend: the backend projects, the host compares. */
#ifndef CAMPROJ_HOST_VISIBILITY_H
#define CAMPROJ_HOST_VISIBILITY_H

#include "backend.h"
#include "host/depth_reader.h"
#include "host/pixel_chunks.h"

/* Each point of `in` (validated) projected with `base` (no image bounds) and compared with
 * `reader`'s depth at its pixel: its status into `out` (and added to `counts`), OCCLUDED
 * where it lies behind the surface by more than `vis`'s tolerance. Only the backend can
 * fail, and then after writing the statuses of earlier chunks. */
camproj_status cp_host_visibility(camproj_context *ctx, const cp_project_job *base,
                                  const cp_view *in, const cp_depth_reader *reader,
                                  const cp_visibility_rules *vis, const cp_view *out,
                                  cp_counts counts);

#endif
