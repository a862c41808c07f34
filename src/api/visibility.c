/* Visibility (camproj/visibility.h): a depth image, the caller's or rendered from the cloud,
 * then chunks of points projected by the context's backend and compared on the host. */
#include "camproj/visibility.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "api/context_internal.h"
#include "api/depth_internal.h"
#include "api/host_variants.h"
#include "api/points_internal.h"
#include "api/views.h"
#include "core/camera_internal.h"
#include "core/error.h"

camproj_visibility_options camproj_visibility_options_default(void)
{
    camproj_visibility_options o;
    memset(&o, 0, sizeof o);
    return o;
}

camproj_status cp_check_visibility_options(const camproj_visibility_options *o,
                                           cp_visibility_rules *out)
{
    if (!(isfinite(o->tolerance) && o->tolerance >= 0.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.tolerance must be finite and >= 0, not %g", o->tolerance);
    if (!(isfinite(o->relative_tolerance) && o->relative_tolerance >= 0.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.relative_tolerance must be finite and >= 0, not %g",
                        o->relative_tolerance);
    if (o->depth.measure != CAMPROJ_DEPTH_Z && o->depth.measure != CAMPROJ_DEPTH_RANGE)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.depth.measure %d is not a camproj_depth_measure",
                        (int)o->depth.measure);
    out->measure = o->depth.measure;
    out->tolerance = o->tolerance;
    out->relative_tolerance = o->relative_tolerance;
    return CAMPROJ_OK;
}

camproj_status cp_visibility_image(camproj_context *ctx, const camproj_camera *camera,
                                   const cp_project_job *base, const cp_view *points,
                                   const camproj_image_view *given, const char *given_name,
                                   const camproj_visibility_options *options, float **owned,
                                   cp_depth_reader *reader)
{
    *owned = NULL;
    if (given) {
        CP_TRY(cp_depth_reader_init(given, given_name, options->depth.units_per_metre,
                                    options->depth.empty_value, reader));
        if (camera->image_width > 0 && (reader->image.width != camera->image_width ||
                                        reader->image.height != camera->image_height))
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                            "%s is %zux%zu but the camera's image is %ux%u", given_name,
                            reader->image.width, reader->image.height, camera->image_width,
                            camera->image_height);
        return CAMPROJ_OK;
    }
    if (camera->image_width == 0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "rendering the depth image needs a camera with an image size (or pass "
                        "%s)",
                        given_name);
    if (points->count > (size_t)UINT32_MAX - 1)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "%zu points: depth rendering takes at most %zu (32-bit indices)",
                        points->count, (size_t)UINT32_MAX - 1);
    camproj_depth_options o = options->depth;
    o.empty_value = NAN;
    cp_depth_rules rules;
    CP_TRY(cp_check_depth_options(&o, false, &rules));
    const size_t w = camera->image_width, h = camera->image_height;
    if (w * h > SIZE_MAX / (3 * sizeof(float)))
        return cp_error(CAMPROJ_ERROR_SIZE_OVERFLOW, "a %zux%zu depth image overflows", w, h);
    float *pixels = malloc(w * h * sizeof(float));
    if (!pixels)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate a %zux%zu depth image", w,
                        h);
    camproj_image_view view = {pixels, camera->image_width, camera->image_height,
                               w * sizeof(float), 1, CAMPROJ_PIXEL_F32};
    cp_image depth, none;
    memset(&none, 0, sizeof none);
    camproj_status s = cp_check_image(&view, 1, "the rendered depth image", &depth);
    cp_counts ignored = {0};
    if (s == CAMPROJ_OK)
        s = cp_render_depth_checked(ctx, base, points, NULL, &rules, &depth, &none, &none, ignored);
    if (s == CAMPROJ_OK)
        s = cp_depth_reader_init(&view, "the rendered depth image", 0.0, NAN, reader);
    if (s != CAMPROJ_OK) {
        free(pixels);
        return s;
    }
    *owned = pixels;
    return CAMPROJ_OK;
}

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
visibility_points(const visibility_pass *p, size_t k0, size_t k1,
                  size_t local[CAMPROJ_POINT_STATUS_COUNT])
{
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

CP_HOST_VARIANTS(visibility_range, visibility_points,
                 (const visibility_pass *p, size_t k0, size_t k1, size_t *local),
                 (p, k0, k1, local))

static camproj_status visibility_checked(camproj_context *ctx, const camproj_camera *camera,
                                         const camproj_input_view *points,
                                         const camproj_image_view *depth,
                                         const camproj_visibility_options *options,
                                         const camproj_output_view *status,
                                         camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(camera, "camera");
    CP_CHECK_NOT_NULL(points, "points");
    CP_CHECK_NOT_NULL(status, "status");
    camproj_visibility_options defaults = camproj_visibility_options_default();
    const camproj_visibility_options *o = options ? options : &defaults;
    cp_visibility_rules vis = {CAMPROJ_DEPTH_Z, 0.0, 0.0};
    CP_TRY(cp_check_visibility_options(o, &vis));
    cp_view in, out;
    CP_TRY(cp_check_input_view(points, 3, "points", &in));
    CP_TRY(cp_check_output_view(status, 1, in.count, true, true, "status", &out));
    const char *const out_name = "status", *const in_name = "points";
    CP_TRY(cp_check_no_overlap(&out, &out_name, 1, &in, &in_name, 1));
    cp_project_job base;
    CP_TRY(cp_prepare_unbounded_camera(camera, &base));
    if (depth) {
        cp_image image;
        CP_TRY(cp_check_image(depth, 1, "depth", &image));
        cp_image mine = {.data = out.data,
                         .extent = out.count ? (out.count - 1) * out.stride + 1 : 0};
        if (mine.extent && cp_images_overlap(&mine, &image))
            return cp_error(CAMPROJ_ERROR_BUFFER_OVERLAP, "status overlaps depth");
    }
    float *owned;
    cp_depth_reader reader;
    memset(&reader, 0, sizeof reader);
    CP_TRY(cp_visibility_image(ctx, camera, &base, &in, depth, "depth", o, &owned, &reader));

    const cp_vec3 centre = cp_camera_centre(&base.camera);
    const size_t chunk = in.count < CP_DEPTH_CHUNK ? in.count : CP_DEPTH_CHUNK;
    cp_pixel_chunk c;
    camproj_status s = CAMPROJ_OK;
    cp_counts local = {0};
    if (!cp_pixel_chunk_alloc(&c, chunk))
        s = cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate a chunk of %zu points", chunk);
    void (*const run)(const visibility_pass *, size_t, size_t, size_t *) =
        visibility_range_for(cp_cpu_simd_level());
    /* Every argument has been checked: from here on only the backend can fail (a lost
     * device), and then, as every streamed bulk call, after writing earlier chunks. */
    for (size_t first = 0; first < in.count && s == CAMPROJ_OK; first += chunk) {
        size_t m = in.count - first < chunk ? in.count - first : chunk;
        s = cp_project_onto_pixels(ctx, &base, &in, first, m, vis.measure, centre,
                                   reader.image.width, reader.image.height, &c);
        if (s != CAMPROJ_OK)
            break;
        const visibility_pass pass = {&reader, &vis, &c, &out, first};
        const int team = cp_host_team(ctx, m, CP_DEPTH_PARALLEL_MIN);
#pragma omp parallel num_threads(team) reduction(+ : local[:CAMPROJ_POINT_STATUS_COUNT])
        {
            const size_t t = (size_t)omp_get_thread_num(), nt = (size_t)omp_get_num_threads();
            run(&pass, m * t / nt, m * (t + 1) / nt, local);
        }
    }
    if (s == CAMPROJ_OK)
        cp_copy_counts(counts, local);
    cp_pixel_chunk_free(&c);
    free(owned);
    return s;
}

camproj_status camproj_point_visibility(camproj_context *ctx, const camproj_camera *camera,
                                        const camproj_input_view *points,
                                        const camproj_image_view *depth,
                                        const camproj_visibility_options *options,
                                        const camproj_output_view *status,
                                        camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(ctx, "ctx");
    return cp_report(ctx, __func__,
                     visibility_checked(ctx, camera, points, depth, options, status, counts));
}
