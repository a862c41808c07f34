/* Chunks of points projected onto an image's pixels (pixel_chunks.h). */
#include "host/pixel_chunks.h"

#include <stdlib.h>

#include "api/context_internal.h"
#include "core/error.h"
#include "host/simd.h"
#include "host/team.h"

bool cp_pixel_chunk_alloc(cp_pixel_chunk *c, size_t n)
{
    if (n == 0)
        n = 1;
    c->uv = malloc(n * 2 * sizeof(double));
    c->depth = malloc(n * sizeof(double));
    c->status = malloc(n);
    return c->uv && c->depth && c->status;
}

void cp_pixel_chunk_free(cp_pixel_chunk *c)
{
    free(c->uv);
    free(c->depth);
    free(c->status);
}

camproj_status cp_project_chunk(camproj_context *ctx, const cp_project_job *base,
                                const cp_view *points, size_t first, size_t m,
                                const cp_pixel_chunk *c)
{
    cp_project_job job = *base;
    job.points = *points;
    job.points.data = points->data + first * points->stride;
    job.points.count = m;
    job.pixels = (cp_view){(unsigned char *)c->uv, m, 2 * sizeof(double), CAMPROJ_SCALAR_FLOAT64,
                           2, 2 * sizeof(double)};
    job.depth = (cp_view){(unsigned char *)c->depth, m, sizeof(double), CAMPROJ_SCALAR_FLOAT64, 1,
                          sizeof(double)};
    job.status = (cp_view){c->status, m, 1, CAMPROJ_SCALAR_UINT8, 1, 1};
    cp_counts ignored = {0};
    return ctx->ops->project_points(ctx, &job, ignored);
}

typedef struct classify_pass {
    const cp_pixel_chunk *c;
    const cp_view *points;
    size_t first;
    camproj_depth_measure measure;
    cp_vec3 centre;
    size_t width, height;
} classify_pass;

static inline __attribute__((always_inline)) void classify_points(const void *pass, size_t k0,
                                                                  size_t k1, size_t *local)
{
    const classify_pass *p = pass;
    (void)local;
    for (size_t k = k0; k < k1; k++)
        p->c->status[k] = (unsigned char)cp_pixel_chunk_classify(
            p->c, k, p->points, p->first, p->measure, p->centre, p->width, p->height);
}

CP_SIMD_VARIANTS(classify_range, classify_points,
                 (const void *p, size_t k0, size_t k1, size_t *local), (p, k0, k1, local))

camproj_status cp_project_onto_pixels(camproj_context *ctx, const cp_project_job *base,
                                      const cp_view *points, size_t first, size_t m,
                                      camproj_depth_measure measure, cp_vec3 centre, size_t width,
                                      size_t height, const cp_pixel_chunk *c)
{
    CP_TRY(cp_project_chunk(ctx, base, points, first, m, c));
    const classify_pass pass = {c, points, first, measure, centre, width, height};
    cp_counts unused = {0};
    cp_host_run(cp_host_team(ctx, m, CP_HOST_PARALLEL_MIN), m,
                classify_range_for(cp_cpu_simd_level()), &pass, unused);
    return CAMPROJ_OK;
}
