/* Visibility on the host (visibility.h): chunks of points projected by the context's
 * backend, each compared with the depth image at its pixel. */
#include "host/visibility.h"

#include <stdlib.h>

#include "api/context_internal.h"
#include "core/error.h"
#include "host/simd.h"
#include "host/team.h"

/* What the comparison of a projected chunk with the depth image reads and writes. */
typedef struct visibility_pass {
    const cp_depth_reader *reader;
    const cp_visibility_rules *rules;
    const cp_pixel_chunk *c;
    const cp_view *out;
    size_t first;
} visibility_pass;

/* Points [k0, k1) of the chunk: their visibility into the chunk's and the caller's
 * statuses, and counted. */
static inline __attribute__((always_inline)) void
visibility_points(const void *pass, size_t k0, size_t k1, size_t local[CAMPROJ_POINT_STATUS_COUNT])
{
    const visibility_pass *p = pass;
    const cp_pixel_chunk *c = p->c;
    for (size_t k = k0; k < k1; k++) {
        if (k + CP_VISIBILITY_PREFETCH < k1)
            cp_depth_prefetch(p->reader, c->uv[2 * (k + CP_VISIBILITY_PREFETCH)],
                              c->uv[2 * (k + CP_VISIBILITY_PREFETCH) + 1]);
        unsigned v = cp_visibility_of(p->reader, p->rules, c->uv[2 * k], c->uv[2 * k + 1],
                                      c->depth[k], c->status[k]);
        cp_view_set_status(p->out, p->first + k, v);
        c->status[k] = (unsigned char)v;
    }
    cp_count_statuses(c->status + k0, k1 - k0, CAMPROJ_POINT_OCCLUDED, local);
}

CP_SIMD_VARIANTS(visibility_range, visibility_points,
                 (const void *p, size_t k0, size_t k1, size_t *local), (p, k0, k1, local))

camproj_status cp_host_visibility(camproj_context *ctx, const cp_project_job *base,
                                  const cp_view *in, const cp_depth_reader *reader,
                                  const cp_visibility_rules *vis, const cp_view *out,
                                  cp_counts counts)
{
    const cp_vec3 centre = cp_camera_centre(&base->camera);
    const size_t chunk = in->count < CP_HOST_CHUNK ? in->count : CP_HOST_CHUNK;
    cp_pixel_chunk c;
    camproj_status s = CAMPROJ_OK;
    if (!cp_pixel_chunk_alloc(&c, chunk))
        s = cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate a chunk of %zu points", chunk);
    const cp_host_range_fn run = visibility_range_for(cp_cpu_simd_level());
    for (size_t first = 0; first < in->count && s == CAMPROJ_OK; first += chunk) {
        size_t m = in->count - first < chunk ? in->count - first : chunk;
        s = cp_project_onto_pixels(ctx, base, in, first, m, vis->measure, centre,
                                   reader->image.width, reader->image.height, &c);
        if (s != CAMPROJ_OK)
            break;
        const visibility_pass pass = {reader, vis, &c, out, first};
        cp_host_run(cp_host_team(ctx, m, CP_HOST_PARALLEL_MIN), m, run, &pass, counts);
    }
    cp_pixel_chunk_free(&c);
    return s;
}
