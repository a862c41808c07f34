/* Colour sampling (camproj/colors.h): chunks of points projected by the context's backend,
 * (optionally) tested against a depth image, then sampled by the backend's remap through a
 * map whose entries are the points' projections. */
#include "camproj/colors.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "api/context_internal.h"
#include "api/depth_internal.h"
#include "api/host_variants.h"
#include "api/points_internal.h"
#include "api/remap_internal.h"
#include "api/views.h"
#include "core/camera_internal.h"
#include "core/error.h"

/* The chunk's map is this many entries wide (and CP_DEPTH_CHUNK / this high), so that a
 * backend's remap shares its rows between threads or workgroups as for an image. */
#define CP_COLOR_MAP_WIDTH ((size_t)256)
/* Points per chunk on a device backend (see colors_checked). */
#define CP_COLOR_DEVICE_CHUNK ((size_t)1 << 20)

camproj_color_options camproj_color_options_default(void)
{
    camproj_color_options o;
    memset(&o, 0, sizeof o);
    o.sampling = camproj_remap_options_default();
    return o;
}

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
static inline __attribute__((always_inline)) void map_points(const map_pass *p, size_t k0,
                                                             size_t k1)
{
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
        if (s != CAMPROJ_POINT_OK) {
            c->map[2 * k] = c->map[2 * k + 1] = NAN;
            continue;
        }
        c->map[2 * k] = (float)c->points.uv[2 * k];
        c->map[2 * k + 1] = (float)c->points.uv[2 * k + 1];
        /* TRANSPARENT leaves the destination as it was: start from the caller's value. */
        if (p->sampling->border == CAMPROJ_BORDER_TRANSPARENT)
            cp_copy_pixel(c->samples + k * pixel,
                          p->values->data + (p->first + k) * p->values->stride, pixel);
    }
}

CP_HOST_VARIANTS(map_range, map_points, (const map_pass *p, size_t k0, size_t k1), (p, k0, k1))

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
    const int team = cp_host_team(ctx, m, CP_DEPTH_PARALLEL_MIN);
    /* One pass: each point's status on the image (and against the depth image), and its
     * map entry. */
    const map_pass pass = {c, points, first, m, o, vis, reader, centre, sampling, values};
    void (*const run)(const map_pass *, size_t, size_t) = map_range_for(cp_cpu_simd_level());
    const size_t entries = rows * CP_COLOR_MAP_WIDTH;
#pragma omp parallel num_threads(team)
    {
        const size_t t = (size_t)omp_get_thread_num(), nt = (size_t)omp_get_num_threads();
        run(&pass, entries * t / nt, entries * (t + 1) / nt);
    }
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
    size_t local[CAMPROJ_POINT_STATUS_COUNT] = {0};
#pragma omp parallel num_threads(team) reduction(+ : local[:CAMPROJ_POINT_STATUS_COUNT])
    {
        const size_t t = (size_t)omp_get_thread_num(), nt = (size_t)omp_get_num_threads();
        const size_t k0 = m * t / nt, k1 = m * (t + 1) / nt;
        for (size_t k = k0; k < k1; k++) {
            const unsigned s = c->points.status[k];
            unsigned char *out = values->data + (first + k) * values->stride;
            cp_copy_pixel(out, s == CAMPROJ_POINT_OK ? c->samples + k * pixel : unsampled, pixel);
            if (status->data)
                cp_view_set_status(status, first + k, s);
        }
        cp_count_statuses(c->points.status + k0, k1 - k0, CAMPROJ_POINT_OUTSIDE_IMAGE, local);
    }
    for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++)
        counts[s] += local[s];
    return CAMPROJ_OK;
}

static camproj_status colors_checked(camproj_context *ctx, const camproj_camera *camera,
                                     const camproj_input_view *points,
                                     const camproj_image_view *image_view,
                                     const camproj_color_options *options,
                                     const camproj_color_outputs *outputs,
                                     camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(camera, "camera");
    CP_CHECK_NOT_NULL(points, "points");
    CP_CHECK_NOT_NULL(image_view, "image");
    CP_CHECK_NOT_NULL(outputs, "outputs");
    camproj_color_options defaults = camproj_color_options_default();
    const camproj_color_options *o = options ? options : &defaults;
    cp_remap_job sampling;
    memset(&sampling, 0, sizeof sampling);
    sampling.source = CP_REMAP_FROM_MAP;
    CP_TRY(cp_check_image(image_view, 0, "image", &sampling.src));
    CP_TRY(cp_check_remap_options(&o->sampling, sampling.src.type, &sampling));
    cp_visibility_rules vis = {CAMPROJ_DEPTH_Z, 0.0, 0.0};
    CP_TRY(cp_check_visibility_options(&o->visibility, &vis));
    if (camera->image_width > 0 && (sampling.src.width != camera->image_width ||
                                    sampling.src.height != camera->image_height))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "image is %zux%zu but the camera's image is %ux%u", sampling.src.width,
                        sampling.src.height, camera->image_width, camera->image_height);

    cp_view in, outs[2];
    CP_TRY(cp_check_input_view(points, 3, "points", &in));
    const size_t pixel = sampling.src.channels * sampling.src.scalar_size;
    CP_TRY(cp_check_record_view(outputs->values, outputs->count, outputs->stride, pixel, in.count,
                                "outputs.values", &outs[0]));
    CP_TRY(cp_check_output_view(&outputs->status, 1, in.count, true, false, "outputs.status",
                                &outs[1]));
    static const char *const out_names[2] = {"outputs.values", "outputs.status"};
    const char *const in_name = "points";
    CP_TRY(cp_check_no_overlap(outs, out_names, 2, &in, &in_name, 1));
    cp_image depth_image;
    memset(&depth_image, 0, sizeof depth_image);
    if (o->occlusion_aware && o->depth)
        CP_TRY(cp_check_image(o->depth, 1, "options.depth", &depth_image));
    for (int i = 0; i < 2; i++) {
        cp_image span = cp_view_span(&outs[i]);
        if (!span.data)
            continue;
        if (cp_images_overlap(&span, &sampling.src))
            return cp_error(CAMPROJ_ERROR_BUFFER_OVERLAP, "%s overlaps image", out_names[i]);
        if (depth_image.data && cp_images_overlap(&span, &depth_image))
            return cp_error(CAMPROJ_ERROR_BUFFER_OVERLAP, "%s overlaps options.depth",
                            out_names[i]);
    }
    cp_project_job base;
    CP_TRY(cp_prepare_unbounded_camera(camera, &base));
    float *owned = NULL;
    cp_depth_reader reader;
    memset(&reader, 0, sizeof reader);
    if (o->occlusion_aware) {
        CP_TRY(cp_visibility_image(ctx, camera, &base, &in, o->depth, "options.depth",
                                   &o->visibility, &owned, &reader));
        if (reader.image.width != sampling.src.width || reader.image.height != sampling.src.height) {
            free(owned);
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "options.depth is %zux%zu, image %zux%zu",
                            reader.image.width, reader.image.height, sampling.src.width,
                            sampling.src.height);
        }
    }

    /* The backend's remap reads the whole photograph per call: on a device that is an
     * upload, which long chunks amortise (10M points on lavapipe: 1.24x faster with 2^20
     * than with 2^16); the CPU keeps cache-sized chunks. */
    const size_t longest = ctx->backend == CAMPROJ_BACKEND_CPU ? CP_DEPTH_CHUNK : CP_COLOR_DEVICE_CHUNK;
    const size_t chunk = in.count < longest ? in.count : longest;
    const size_t entries = ((chunk ? chunk : 1) + CP_COLOR_MAP_WIDTH - 1) / CP_COLOR_MAP_WIDTH *
                           CP_COLOR_MAP_WIDTH;
    color_scratch c;
    bool ok = cp_pixel_chunk_alloc(&c.points, chunk);
    c.map = malloc(entries * 2 * sizeof(float));
    c.samples = malloc(entries * pixel);
    camproj_status s = CAMPROJ_OK;
    if (!ok || !c.map || !c.samples)
        s = cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate a chunk of %zu points", chunk);
    const cp_vec3 centre = cp_camera_centre(&base.camera);
    cp_counts local = {0};
    for (size_t first = 0; first < in.count && s == CAMPROJ_OK; first += chunk) {
        size_t m = in.count - first < chunk ? in.count - first : chunk;
        s = sample_chunk(ctx, &base, &in, first, m, o, &vis, &reader, centre, &sampling, &outs[0],
                         &outs[1], &c, local);
    }
    if (s == CAMPROJ_OK)
        cp_copy_counts(counts, local);
    cp_pixel_chunk_free(&c.points);
    free(c.map);
    free(c.samples);
    free(owned);
    return s;
}

camproj_status camproj_sample_colors(camproj_context *ctx, const camproj_camera *camera,
                                     const camproj_input_view *points,
                                     const camproj_image_view *image,
                                     const camproj_color_options *options,
                                     const camproj_color_outputs *outputs,
                                     camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(ctx, "ctx");
    return cp_report(ctx, __func__,
                     colors_checked(ctx, camera, points, image, options, outputs, counts));
}
