/* Colour sampling on the host (color_maps.h): chunks of points projected by the context's
 * backend, (optionally) tested against a depth image, then sampled by the backend's remap
 * through a map whose entries are the points' projections. */
#include "host/color_maps.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "api/context_internal.h"
#include "core/error.h"
#include "host/simd.h"
#include "host/team.h"

/* The chunk's map is this many entries wide (and CP_HOST_CHUNK / this high), so that a
 * backend's remap shares its rows between threads or workgroups as for an image. */
#define CP_COLOR_MAP_WIDTH ((size_t)256)
/* Points per chunk on a device backend (see colors_checked). */
#define CP_COLOR_DEVICE_CHUNK ((size_t)1 << 20)

typedef struct color_scratch {
    cp_pixel_chunk points;
    float *map;             /* x, y per entry; NaN for points not sampled */
    unsigned char *samples; /* the remap's destination, one pixel per entry */
} color_scratch;

/* What the pass from a projected chunk to its map reads and writes. */
typedef struct map_pass {
    const color_scratch *c;
    const cp_view *points;
    size_t first, m;
    const camproj_color_options *o;
    const cp_visibility_rules *vis;
    const cp_depth_reader *reader;
    cp_vec3 centre;
    const cp_remap_job *sampling;
    const cp_view *values;
} map_pass;

/* Map entries [k0, k1): the point's status, and its projection where it is sampled (NaN,
 * which samples nothing, elsewhere and past the chunk's last point). */
static inline __attribute__((always_inline)) void map_points(const void *pass, size_t k0, size_t k1,
                                                             size_t *local)
{
    const map_pass *p = pass;
    (void)local;
    const color_scratch *c = p->c;
    const cp_image *image = &p->sampling->src;
    const size_t pixel = image->channels * image->scalar_size, m = p->m;
    const bool occlusion = p->o->occlusion_aware;
    for (size_t k = k0; k < k1; k++) {
        unsigned s = CAMPROJ_POINT_OUTSIDE_IMAGE;
        if (k < m) {
            s = cp_pixel_chunk_classify(&c->points, k, p->points, p->first, p->vis->measure,
                                        p->centre, image->width, image->height);
            if (occlusion && k + CP_VISIBILITY_PREFETCH < m)
                cp_depth_prefetch(p->reader, c->points.uv[2 * (k + CP_VISIBILITY_PREFETCH)],
                                  c->points.uv[2 * (k + CP_VISIBILITY_PREFETCH) + 1]);
            if (occlusion)
                s = cp_visibility_of(p->reader, p->vis, c->points.uv[2 * k],
                                     c->points.uv[2 * k + 1], c->points.depth[k], s);
            c->points.status[k] = (unsigned char)s;
        }
        /* Selects, not a branch: with sampled and unsampled points interleaved a branch
         * here mispredicted every other point. */
        const bool sampled = s == CAMPROJ_POINT_OK;
        const float u = k < m ? (float)c->points.uv[2 * k] : NAN;
        const float w = k < m ? (float)c->points.uv[2 * k + 1] : NAN;
        c->map[2 * k] = sampled ? u : NAN;
        c->map[2 * k + 1] = sampled ? w : NAN;
        /* TRANSPARENT leaves the destination as it was: start from the caller's value. */
        if (sampled && p->sampling->border == CAMPROJ_BORDER_TRANSPARENT)
            cp_copy_pixel(c->samples + k * pixel,
                          p->values->data + (p->first + k) * p->values->stride, pixel);
    }
}

CP_SIMD_VARIANTS(map_range, map_points, (const void *p, size_t k0, size_t k1, size_t *local),
                 (p, k0, k1, local))

/* What the pass from the samples to the caller's outputs reads and writes. */
typedef struct write_pass {
    const color_scratch *c;
    size_t first, pixel;
    const unsigned char *unsampled;
    const cp_view *values, *status;
} write_pass;

/* Points [k0, k1) of the chunk: their sample (or the unsampled value) and status into the
 * caller's outputs, and counted. */
static void write_points(const void *pass, size_t k0, size_t k1, size_t *local)
{
    const write_pass *p = pass;
    const color_scratch *c = p->c;
    for (size_t k = k0; k < k1; k++) {
        const unsigned s = c->points.status[k];
        unsigned char *out = p->values->data + (p->first + k) * p->values->stride;
        cp_copy_pixel(out, s == CAMPROJ_POINT_OK ? c->samples + k * p->pixel : p->unsampled,
                      p->pixel);
        if (p->status->data)
            cp_view_set_status(p->status, p->first + k, s);
    }
    cp_count_statuses(c->points.status + k0, k1 - k0, CAMPROJ_POINT_OUTSIDE_IMAGE, local);
}

static camproj_status sample_chunk(camproj_context *ctx, const cp_project_job *base,
                                   const cp_view *points, size_t first, size_t m,
                                   const camproj_color_options *o, const cp_visibility_rules *vis,
                                   const cp_depth_reader *reader, cp_vec3 centre,
                                   const cp_remap_job *sampling, const cp_view *values,
                                   const cp_view *status, const color_scratch *c, cp_counts counts)
{
    const cp_image *image = &sampling->src;
    CP_TRY(cp_project_chunk(ctx, base, points, first, m, &c->points));
    const size_t pixel = image->channels * image->scalar_size;
    const size_t rows = (m + CP_COLOR_MAP_WIDTH - 1) / CP_COLOR_MAP_WIDTH;
    const int team = cp_host_team(ctx, m, CP_HOST_PARALLEL_MIN);
    /* One pass: each point's status on the image (and against the depth image), and its
     * map entry. */
    const map_pass pass = {c, points, first, m, o, vis, reader, centre, sampling, values};
    cp_counts unused = {0};
    cp_host_run(team, rows * CP_COLOR_MAP_WIDTH, map_range_for(cp_cpu_simd_level()), &pass, unused);
    cp_remap_job job = *sampling;
    job.dst.data = c->samples;
    job.dst.width = CP_COLOR_MAP_WIDTH;
    job.dst.height = rows;
    job.dst.stride = job.dst.row_bytes = CP_COLOR_MAP_WIDTH * pixel;
    job.dst.extent = rows * job.dst.stride;
    job.map_x = c->map;
    job.map_y = c->map + 1;
    job.map_step = 2;
    job.map_stride = 2 * CP_COLOR_MAP_WIDTH;
    CP_TRY(ctx->ops->remap(ctx, &job));
    /* The value of a point that is not sampled: zeros, or NaN for float images. */
    unsigned char unsampled[4 * sizeof(float)];
    memset(unsampled, 0, sizeof unsampled);
    if (image->type == CAMPROJ_PIXEL_F32) {
        const float nan = NAN;
        for (unsigned ch = 0; ch < image->channels; ch++)
            memcpy(unsampled + ch * sizeof nan, &nan, sizeof nan);
    }
    const write_pass out = {c, first, pixel, unsampled, values, status};
    cp_host_run(team, m, write_points, &out, counts);
    return CAMPROJ_OK;
}

camproj_status cp_host_sample_colors(camproj_context *ctx, const cp_project_job *base,
                                     const cp_view *in, const camproj_color_options *o,
                                     const cp_visibility_rules *vis, const cp_depth_reader *reader,
                                     const cp_remap_job *sampling, const cp_view *values,
                                     const cp_view *status, cp_counts counts)
{
    const size_t pixel = sampling->src.channels * sampling->src.scalar_size;
    /* The backend's remap reads the whole photograph per call: on a device that is an
     * upload, which long chunks amortise (10M points on lavapipe: 1.24x faster with 2^20
     * than with 2^16); the CPU keeps cache-sized chunks. */
    const size_t longest =
        ctx->backend == CAMPROJ_BACKEND_CPU ? CP_HOST_CHUNK : CP_COLOR_DEVICE_CHUNK;
    const size_t chunk = in->count < longest ? in->count : longest;
    const size_t entries =
        ((chunk ? chunk : 1) + CP_COLOR_MAP_WIDTH - 1) / CP_COLOR_MAP_WIDTH * CP_COLOR_MAP_WIDTH;
    color_scratch c;
    bool ok = cp_pixel_chunk_alloc(&c.points, chunk);
    c.map = malloc(entries * 2 * sizeof(float));
    c.samples = malloc(entries * pixel);
    camproj_status s = CAMPROJ_OK;
    if (!ok || !c.map || !c.samples)
        s = cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate a chunk of %zu points", chunk);
    const cp_vec3 centre = cp_camera_centre(&base->camera);
    for (size_t first = 0; first < in->count && s == CAMPROJ_OK; first += chunk) {
        size_t m = in->count - first < chunk ? in->count - first : chunk;
        s = sample_chunk(ctx, base, in, first, m, o, vis, reader, centre, sampling, values, status,
                         &c, counts);
    }
    cp_pixel_chunk_free(&c.points);
    free(c.map);
    free(c.samples);
    return s;
}
