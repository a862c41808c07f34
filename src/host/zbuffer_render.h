/* Internal: the z-buffer of depth rendering on the host: the points' keys binned per thread
 * (zbuffer_bins.h) and resolved into the caller's images. The backend only projects (or,
 * with render_depth, fills the keys on its device); every rule of which point wins a pixel
 * is here and in core/zbuffer.h, so the backends cannot differ in it. */
#ifndef CAMPROJ_HOST_ZBUFFER_RENDER_H
#define CAMPROJ_HOST_ZBUFFER_RENDER_H

#include <stdbool.h>
#include <stdint.h>

#include "api/images.h"
#include "backend.h"
#include "camproj/depth.h"
#include "core/zbuffer.h"
#include "host/pixel_chunks.h"

/* camproj_depth_options with their defaults filled in, checked against the image type. */
typedef struct cp_depth_rules {
    camproj_depth_measure measure;
    double min_depth, max_depth; /* max_depth +inf for none */
    int64_t radius;
    double units_per_metre;
    bool u16;
    float empty_f32;
    uint16_t empty_u16;
} cp_depth_rules;

/* Every pixel of `zb` emptied, then the points `in` projected by the context's backend in
 * chunks of `c`'s room, binned and flushed into `zb`; each point's status added to
 * `counts` only once every chunk has succeeded. */
camproj_status cp_host_zbuffer_render(camproj_context *ctx, const cp_project_job *base,
                                      const cp_view *in, const cp_depth_rules *rules,
                                      const cp_zbuffer *zb, const cp_pixel_chunk *c,
                                      cp_counts counts);

/* The z-buffer into the caller's images: `depth` as `rules` says, `index` and `hits` where
 * their data is not NULL. */
void cp_host_zbuffer_resolve(camproj_context *ctx, const cp_zbuffer *zb, const cp_depth_rules *r,
                             const cp_image *depth, const cp_image *index, const cp_image *hits);

#endif
