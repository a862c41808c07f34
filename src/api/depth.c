/* Depth rendering (camproj/depth.h): validation, then the z-buffer on the backend's device
 * (render_depth) or on the host (host/zbuffer_render.c), resolved into the caller's
 * images. */
#include "camproj/depth.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "api/context_internal.h"
#include "api/depth_internal.h"
#include "api/images.h"
#include "api/points_internal.h"
#include "api/views.h"
#include "backend.h"
#include "core/camera_internal.h"
#include "core/error.h"
#include "core/zbuffer.h"
#include "host/zbuffer_render.h"

#define CP_DEPTH_MAX_RADIUS 64u
#define CP_DEPTH_MAX_POINTS ((size_t)UINT32_MAX - 1)

camproj_depth_options camproj_depth_options_default(void)
{
    camproj_depth_options o;
    memset(&o, 0, sizeof o);
    return o;
}

camproj_status cp_check_depth_options(const camproj_depth_options *o, bool u16, cp_depth_rules *r)
{
    if (o->measure != CAMPROJ_DEPTH_Z && o->measure != CAMPROJ_DEPTH_RANGE)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.measure %d is not a camproj_depth_measure", (int)o->measure);
    if (isnan(o->min_depth) || o->min_depth == INFINITY)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.min_depth must be finite or -INFINITY, not %g", o->min_depth);
    if (o->max_depth != 0.0 && !(isfinite(o->max_depth) && o->max_depth > o->min_depth))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.max_depth %g must be 0 (no limit) or finite and above "
                        "min_depth %g",
                        o->max_depth, o->min_depth);
    if (o->splat_radius > CP_DEPTH_MAX_RADIUS)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "options.splat_radius %u is above %u",
                        o->splat_radius, CP_DEPTH_MAX_RADIUS);
    if (o->units_per_metre != 0.0 && !(isfinite(o->units_per_metre) && o->units_per_metre > 0.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.units_per_metre must be finite and positive, not %g",
                        o->units_per_metre);
    r->measure = o->measure;
    r->min_depth = o->min_depth;
    r->max_depth = o->max_depth == 0.0 ? INFINITY : o->max_depth;
    r->radius = (int64_t)o->splat_radius;
    r->units_per_metre = o->units_per_metre == 0.0 ? 1000.0 : o->units_per_metre;
    r->u16 = u16;
    if (u16) {
        double e = o->empty_value;
        if (!(e >= 0.0 && e <= 65535.0 && e == floor(e)))
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                            "options.empty_value %g must be an integer in [0, 65535] for a U16 "
                            "depth image",
                            e);
        r->empty_u16 = (uint16_t)e;
        /* What a U16 pixel can hold: 0 .. 65535 units, rounded (half-way rounds up). */
        if (r->min_depth < 0.0)
            r->min_depth = 0.0;
        double top = 65535.5 / r->units_per_metre;
        if (top < r->max_depth)
            r->max_depth = nextafter(top, 0.0);
    } else {
        double e = o->empty_value;
        if (isfinite(e) && fabs(e) > (double)FLT_MAX)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                            "options.empty_value %g is beyond float32's range", e);
        r->empty_f32 = (float)e;
    }
    return CAMPROJ_OK;
}

static camproj_status check_outputs(const camproj_camera *camera, const cp_view *points,
                                    const camproj_depth_outputs *outputs, cp_image *depth,
                                    cp_image *index, cp_image *hits)
{
    CP_TRY(cp_check_image(&outputs->depth, 1, "outputs.depth", depth));
    if (depth->type != CAMPROJ_PIXEL_F32 && depth->type != CAMPROJ_PIXEL_U16)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "outputs.depth must be F32 or U16");
    cp_image *optional[2] = {index, hits};
    const camproj_image_view *views[2] = {&outputs->index, &outputs->hits};
    static const char *const names[3] = {"outputs.depth", "outputs.index", "outputs.hits"};
    for (int i = 0; i < 2; i++) {
        memset(optional[i], 0, sizeof *optional[i]);
        if (views[i]->data == NULL)
            continue;
        CP_TRY(cp_check_index_image(views[i], names[i + 1], optional[i]));
        if (optional[i]->width != depth->width || optional[i]->height != depth->height)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s is %zux%zu, outputs.depth %zux%zu",
                            names[i + 1], optional[i]->width, optional[i]->height, depth->width,
                            depth->height);
    }
    if (camera->image_width > 0 &&
        (depth->width != camera->image_width || depth->height != camera->image_height))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "outputs.depth is %zux%zu but the camera's image is %ux%u", depth->width,
                        depth->height, camera->image_width, camera->image_height);
    const cp_image *all[3] = {depth, index, hits};
    cp_image in = {0};
    if (points->count > 0) {
        in.data = points->data;
        in.extent = (points->count - 1) * points->stride + points->element_size;
    }
    for (int i = 0; i < 3; i++) {
        if (all[i]->data == NULL)
            continue;
        if (in.data && cp_images_overlap(all[i], &in))
            return cp_error(CAMPROJ_ERROR_BUFFER_OVERLAP, "%s overlaps points", names[i]);
        for (int j = 0; j < i; j++)
            if (all[j]->data && cp_images_overlap(all[i], all[j]))
                return cp_error(CAMPROJ_ERROR_BUFFER_OVERLAP, "%s overlaps %s", names[i],
                                names[j]);
    }
    return CAMPROJ_OK;
}

/* The z-buffer on the backend's device: the backend fills the keys (and hits). */
static camproj_status render_on_device(camproj_context *ctx, const cp_project_job *base,
                                       const cp_view *points,
                                       const camproj_resident_points *resident,
                                       const cp_depth_rules *rules, const cp_zbuffer *zb,
                                       cp_counts counts)
{
    cp_depth_job job;
    memset(&job, 0, sizeof job);
    job.camera = base->camera;
    if (resident)
        job.resident = resident;
    else
        job.points = *points;
    job.width = zb->width;
    job.height = zb->height;
    job.radius = (uint32_t)rules->radius;
    job.measure = rules->measure;
    job.min_depth = rules->min_depth;
    job.max_depth = rules->max_depth;
    job.keys = zb->keys;
    job.depths = zb->depths;
    job.hits = zb->hits;
    return ctx->ops->render_depth(ctx, &job, counts);
}

camproj_status cp_render_depth_checked(camproj_context *ctx, const cp_project_job *base,
                                       const cp_view *points,
                                       const camproj_resident_points *resident,
                                       const cp_depth_rules *rules, const cp_image *depth,
                                       const cp_image *index, const cp_image *hits,
                                       cp_counts counts)
{
    const size_t pixels = depth->width * depth->height;
    if (pixels > SIZE_MAX / sizeof(uint64_t))
        return cp_error(CAMPROJ_ERROR_SIZE_OVERFLOW, "a %zux%zu z-buffer overflows", depth->width,
                        depth->height);
    /* Without an index image only the depth is kept (zbuffer.h). */
    const bool narrow = index->data == NULL;
    cp_zbuffer zb = {narrow ? NULL : malloc(pixels * sizeof(uint64_t)),
                     narrow ? malloc(pixels * sizeof(uint32_t)) : NULL,
                     hits->data ? calloc(pixels, sizeof(uint32_t)) : NULL, depth->width,
                     depth->height, rules->radius};
    const size_t n = resident ? resident->count : points->count;
    const size_t chunk = n < CP_HOST_CHUNK ? n : CP_HOST_CHUNK;
    cp_pixel_chunk c;
    const bool have_chunk = cp_pixel_chunk_alloc(&c, chunk);
    camproj_status s = CAMPROJ_OK;
    if ((!zb.keys && !zb.depths) || (hits->data && !zb.hits) || !have_chunk) {
        s = cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate a %zux%zu z-buffer",
                     depth->width, depth->height);
    } else if (ctx->ops->render_depth && (resident == NULL || resident->backend_data)) {
        cp_counts local = {0};
        s = render_on_device(ctx, base, points, resident, rules, &zb, local);
        if (s == CAMPROJ_OK) {
            cp_host_zbuffer_resolve(ctx, &zb, rules, depth, index, hits);
            for (int k = 0; k < CAMPROJ_POINT_STATUS_COUNT; k++)
                counts[k] += local[k];
        }
    } else {
        s = cp_host_zbuffer_render(ctx, base, resident ? &resident->host : points, rules, &zb,
                                   &c, counts);
        /* Nothing reaches the caller's images before every chunk has succeeded. */
        if (s == CAMPROJ_OK)
            cp_host_zbuffer_resolve(ctx, &zb, rules, depth, index, hits);
    }
    free(zb.keys);
    free(zb.depths);
    free(zb.hits);
    cp_pixel_chunk_free(&c);
    return s;
}

/* The points (at most 2^32 - 1, so that indices fit) and the prepared camera without
 * image bounds: footprints are clipped to the image instead, since a point just outside
 * still covers pixels inside. */
static camproj_status prepare_points(const camproj_camera *camera, const camproj_input_view *points,
                                     cp_view *in, cp_project_job *base)
{
    CP_CHECK_NOT_NULL(camera, "camera");
    CP_CHECK_NOT_NULL(points, "points");
    CP_TRY(cp_check_input_view(points, 3, "points", in));
    if (in->count > CP_DEPTH_MAX_POINTS)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "%zu points: depth rendering takes at most %zu (32-bit indices)", in->count,
                        CP_DEPTH_MAX_POINTS);
    return cp_prepare_unbounded_camera(camera, base);
}

camproj_status cp_prepare_unbounded_camera(const camproj_camera *camera, cp_project_job *base)
{
    memset(base, 0, sizeof *base);
    CP_TRY(cp_prepare_camera(camera, &base->camera));
    base->camera.flags &= ~CP_FLAG_IMAGE_BOUNDS;
    return CAMPROJ_OK;
}

/* The outputs and options checked, then the render: the points are `in`, or `resident`
 * when it is not NULL (`in` then holds no points, for the overlap checks). */
static camproj_status render_prepared(camproj_context *ctx, const camproj_camera *camera,
                                      const cp_project_job *base, const cp_view *in,
                                      const camproj_resident_points *resident,
                                      const camproj_depth_options *options,
                                      const camproj_depth_outputs *outputs,
                                      camproj_point_counts *counts)
{
    cp_image depth, index, hits;
    CP_TRY(check_outputs(camera, in, outputs, &depth, &index, &hits));
    camproj_depth_options defaults = camproj_depth_options_default();
    cp_depth_rules rules;
    CP_TRY(cp_check_depth_options(options ? options : &defaults, depth.type == CAMPROJ_PIXEL_U16,
                                  &rules));
    cp_counts local = {0};
    CP_TRY(cp_render_depth_checked(ctx, base, resident ? NULL : in, resident, &rules, &depth,
                                   &index, &hits, local));
    cp_copy_counts(counts, local);
    return CAMPROJ_OK;
}

static camproj_status render_checked(camproj_context *ctx, const camproj_camera *camera,
                                     const camproj_input_view *points,
                                     const camproj_depth_options *options,
                                     const camproj_depth_outputs *outputs,
                                     camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(outputs, "outputs");
    cp_view in;
    cp_project_job base;
    CP_TRY(prepare_points(camera, points, &in, &base));
    return render_prepared(ctx, camera, &base, &in, NULL, options, outputs, counts);
}

static camproj_status render_resident_checked(camproj_context *ctx, const camproj_camera *camera,
                                              const camproj_resident_points *points,
                                              const camproj_depth_options *options,
                                              const camproj_depth_outputs *outputs,
                                              camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(camera, "camera");
    CP_CHECK_NOT_NULL(points, "points");
    CP_CHECK_NOT_NULL(outputs, "outputs");
    if (points->ctx != ctx)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "the resident points belong to another context");
    if (points->count > CP_DEPTH_MAX_POINTS)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "%zu points: depth rendering takes at most %zu (32-bit indices)",
                        points->count, CP_DEPTH_MAX_POINTS);
    cp_project_job base;
    CP_TRY(cp_prepare_unbounded_camera(camera, &base));
    cp_view none;
    memset(&none, 0, sizeof none);
    return render_prepared(ctx, camera, &base, &none, points, options, outputs, counts);
}

camproj_status camproj_render_depth_resident(camproj_context *ctx, const camproj_camera *camera,
                                             const camproj_resident_points *points,
                                             const camproj_depth_options *options,
                                             const camproj_depth_outputs *outputs,
                                             camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(ctx, "ctx");
    return cp_report(ctx, __func__,
                     render_resident_checked(ctx, camera, points, options, outputs, counts));
}

camproj_status camproj_render_depth(camproj_context *ctx, const camproj_camera *camera,
                                    const camproj_input_view *points,
                                    const camproj_depth_options *options,
                                    const camproj_depth_outputs *outputs,
                                    camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(ctx, "ctx");
    return cp_report(ctx, __func__, render_checked(ctx, camera, points, options, outputs, counts));
}

camproj_status cp_depth_reader_init(const camproj_image_view *view, const char *name,
                                    double units_per_metre, double empty_value,
                                    cp_depth_reader *out)
{
    memset(out, 0, sizeof *out);
    CP_TRY(cp_check_image(view, 1, name, &out->image));
    if (out->image.type != CAMPROJ_PIXEL_F32 && out->image.type != CAMPROJ_PIXEL_U16)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s must be F32 or U16", name);
    camproj_depth_options o = camproj_depth_options_default();
    o.units_per_metre = units_per_metre;
    o.empty_value = empty_value;
    cp_depth_rules rules;
    memset(&rules, 0, sizeof rules);
    CP_TRY(cp_check_depth_options(&o, out->image.type == CAMPROJ_PIXEL_U16, &rules));
    out->u16 = rules.u16;
    out->metres_per_unit = 1.0 / rules.units_per_metre;
    out->empty = empty_value;
    out->rounding = rules.u16 ? 0.5 * out->metres_per_unit : 0.0;
    return CAMPROJ_OK;
}
