/* Depth images to clouds (camproj/depth_cloud.h): the rays of every pixel from the
 * backend's unprojection, once; then one multiply per pixel and frame, on the host
 * (cloud_rows.c) or on the device. */
#include "camproj/depth_cloud.h"

#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "api/context_internal.h"
#include "api/depth_internal.h"
#include "api/points_internal.h"
#include "api/views.h"
#include "core/camera_internal.h"
#include "core/error.h"
#include "core/lens.h"
#include "host/cloud_rays.h"
#include "host/cloud_rows.h"

struct camproj_depth_rays {
    cp_camera camera; /* prepared, for the world frame */
    size_t width, height;
    float *rays;           /* 3 per pixel, row-major; NULL once they are on the device */
    unsigned char *status; /* 1 per pixel */
    double ray_max;        /* the largest |component| of an OK ray (cp_to_points_pass) */
    /* The rays in the backend's memory, on a backend with depth_to_points (Vulkan): each
     * frame then reads them there. */
    camproj_resident_points *device;
    /* With `device`: a frame's host scratch (packed float depths, then the kernel's
     * statuses; 5 bytes a pixel), kept between frames so that a stream of frames
     * allocates (and faults in) none. A call takes it, or allocates its own while
     * another call holds it (the rays may be used by concurrent calls). */
    _Atomic(unsigned char *) scratch;
};

static unsigned char *take_scratch(const camproj_depth_rays *rays)
{
    camproj_depth_rays *r = (camproj_depth_rays *)rays;
    unsigned char *s = atomic_exchange(&r->scratch, NULL);
    return s ? s : malloc(rays->width * rays->height * (sizeof(float) + 1));
}

static void give_back_scratch(const camproj_depth_rays *rays, unsigned char *s)
{
    camproj_depth_rays *r = (camproj_depth_rays *)rays;
    unsigned char *none = NULL;
    if (!atomic_compare_exchange_strong(&r->scratch, &none, s))
        free(s);
}

camproj_depth_rays_options camproj_depth_rays_options_default(void)
{
    camproj_depth_rays_options o;
    memset(&o, 0, sizeof o);
    return o;
}

static camproj_status rays_create_checked(camproj_context *ctx, const camproj_camera *camera,
                                          const camproj_depth_rays_options *options,
                                          camproj_depth_rays **out)
{
    CP_CHECK_NOT_NULL(out, "out");
    *out = NULL;
    CP_CHECK_NOT_NULL(camera, "camera");
    const camproj_depth_rays_options defaults = camproj_depth_rays_options_default();
    const camproj_depth_rays_options *o = options ? options : &defaults;
    const camproj_depth_measure measure = o->measure;
    if (measure != CAMPROJ_DEPTH_Z && measure != CAMPROJ_DEPTH_RANGE)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.measure %d is not a camproj_depth_measure", (int)measure);
    cp_camera prepared;
    CP_TRY(cp_prepare_camera(camera, &prepared));
    if (camera->model != CAMPROJ_CAMERA_PERSPECTIVE)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "depth images turn into points through a perspective camera only: the "
                        "rays of weak perspective and affine cameras do not scale with depth");
    if (camera->image_width == 0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "camera has no image size: the rays are made per pixel of its image");
    camproj_solver_options crit;
    CP_TRY(cp_check_criteria(&o->solver, &crit));
    const size_t w = camera->image_width, h = camera->image_height;
    if (w * h > SIZE_MAX / (3 * sizeof(float)))
        return cp_error(CAMPROJ_ERROR_SIZE_OVERFLOW, "%zux%zu rays overflow", w, h);
    camproj_depth_rays *r = calloc(1, sizeof *r);
    if (!r)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate depth rays");
    r->camera = prepared;
    atomic_init(&r->scratch, NULL);
    r->width = w, r->height = h;
    r->rays = malloc(w * h * 3 * sizeof(float));
    r->status = malloc(w * h);
    camproj_status s = (!r->rays || !r->status)
                           ? cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY,
                                      "cannot allocate the rays of %zux%zu pixels", w, h)
                           : cp_host_compute_rays(ctx, &prepared, &crit, measure, w, h, r->rays,
                                                   r->status, &r->ray_max);
    if (s == CAMPROJ_OK && ctx->ops->depth_to_points && ctx->ops->resident_create) {
        const camproj_input_view view = camproj_input_packed(r->rays, w * h, 3, CAMPROJ_SCALAR_FLOAT32);
        s = cp_resident_points_create(ctx, &view, &r->device);
        if (s == CAMPROJ_OK) {
            free(r->rays);
            r->rays = NULL;
        }
    }
    if (s != CAMPROJ_OK) {
        camproj_depth_rays_destroy(r);
        return s;
    }
    *out = r;
    return CAMPROJ_OK;
}

camproj_status camproj_depth_rays_create(camproj_context *ctx, const camproj_camera *camera,
                                         const camproj_depth_rays_options *options,
                                         camproj_depth_rays **out)
{
    CP_CHECK_NOT_NULL(ctx, "ctx");
    return cp_report(ctx, __func__, rays_create_checked(ctx, camera, options, out));
}

void camproj_depth_rays_destroy(camproj_depth_rays *rays)
{
    if (!rays)
        return;
    camproj_resident_points_destroy(rays->device);
    free(atomic_load(&rays->scratch));
    free(rays->rays);
    free(rays->status);
    free(rays);
}

void camproj_depth_rays_get_size(const camproj_depth_rays *rays, uint32_t *width, uint32_t *height)
{
    if (width)
        *width = rays ? (uint32_t)rays->width : 0;
    if (height)
        *height = rays ? (uint32_t)rays->height : 0;
}

camproj_cloud_options camproj_cloud_options_default(void)
{
    camproj_cloud_options o;
    memset(&o, 0, sizeof o);
    return o;
}

/* camproj_depth_to_points() after validation, with the rays in the backend's memory: the
 * depth image becomes the kernel's packed float32 depths, the backend multiplies, and each
 * pixel then gets its ray's own status where the ray failed, its colour, and is counted. */
static camproj_status to_points_on_device(camproj_context *ctx, const camproj_depth_rays *rays,
                                          const cp_depth_reader *reader, const cp_view *points,
                                          const cp_view *status, const cp_view *colors,
                                          const cp_image *color, bool world,
                                          camproj_point_counts *counts)
{
    const size_t w = rays->width, h = rays->height, n = w * h;
    unsigned char *scratch = take_scratch(rays);
    if (!scratch)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate the depths of %zux%zu pixels",
                        w, h);
    float *depth = (float *)(void *)scratch;
    unsigned char *from_kernel = scratch + n * sizeof(float);
    const int team = cp_host_team(ctx, n, CP_HOST_PARALLEL_MIN);
    cp_host_packed_depths(reader, depth, team);
    cp_to_points_job job;
    memset(&job, 0, sizeof job);
    job.camera = rays->camera;
    if (!world) { /* the identity pose: the camera frame */
        for (int i = 0; i < 9; i++)
            job.camera.rot[i] = (i % 4 == 0) ? 1.0 : 0.0;
        job.camera.trans[0] = job.camera.trans[1] = job.camera.trans[2] = 0.0;
    }
    job.rays = rays->device;
    job.depth = (cp_view){(unsigned char *)depth, n, sizeof(float), CAMPROJ_SCALAR_FLOAT32, 1,
                          sizeof(float)};
    job.points = *points;
    job.status = (cp_view){from_kernel, n, 1, CAMPROJ_SCALAR_UINT8, 1, 1};
    camproj_status s = ctx->ops->depth_to_points(ctx, &job);
    if (s == CAMPROJ_OK) {
        cp_counts total = {0};
        cp_host_device_cloud_finish(rays->status, from_kernel, w, h, status, colors, color, team,
                                    total);
        cp_copy_counts(counts, total);
    }
    give_back_scratch(rays, scratch);
    return s;
}

static camproj_status to_points_checked(camproj_context *ctx, const camproj_depth_rays *rays,
                                        const camproj_image_view *depth_view,
                                        const camproj_image_view *color_view,
                                        const camproj_cloud_options *options,
                                        const camproj_cloud_outputs *outputs,
                                        camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(rays, "rays");
    CP_CHECK_NOT_NULL(depth_view, "depth");
    CP_CHECK_NOT_NULL(outputs, "outputs");
    camproj_cloud_options defaults = camproj_cloud_options_default();
    const camproj_cloud_options *o = options ? options : &defaults;
    if (o->frame != CAMPROJ_FRAME_WORLD && o->frame != CAMPROJ_FRAME_CAMERA)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "options.frame %d is not a camproj_cloud_frame",
                        (int)o->frame);
    cp_depth_reader reader;
    memset(&reader, 0, sizeof reader);
    CP_TRY(cp_depth_reader_init(depth_view, "depth", o->units_per_metre, o->empty_value, &reader));
    const size_t w = rays->width, h = rays->height, n = w * h;
    if (reader.image.width != w || reader.image.height != h)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "depth is %zux%zu but the rays are %zux%zu",
                        reader.image.width, reader.image.height, w, h);
    cp_image color;
    memset(&color, 0, sizeof color);
    if (color_view) {
        CP_TRY(cp_check_image(color_view, 0, "color", &color));
        if (color.width != w || color.height != h)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "color is %zux%zu but the rays are %zux%zu",
                            color.width, color.height, w, h);
    } else if (outputs->colors) {
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "outputs.colors is set but there is no color image");
    }
    cp_view outs[3];
    memset(&outs[2], 0, sizeof outs[2]);
    CP_TRY(cp_check_output_view(&outputs->points, 3, n, false, true, "outputs.points", &outs[0]));
    CP_TRY(cp_check_output_view(&outputs->status, 1, n, true, false, "outputs.status", &outs[1]));
    if (color.data)
        CP_TRY(cp_check_record_view(outputs->colors, outputs->colors_count, outputs->colors_stride,
                                    color.channels * color.scalar_size, n, "outputs.colors",
                                    &outs[2]));
    static const char *const names[3] = {"outputs.points", "outputs.status", "outputs.colors"};
    CP_TRY(cp_check_no_overlap(outs, names, 3, NULL, NULL, 0));
    for (int i = 0; i < 3; i++) {
        cp_image span = cp_view_span(&outs[i]);
        if (!span.data)
            continue;
        if (cp_images_overlap(&span, &reader.image))
            return cp_error(CAMPROJ_ERROR_BUFFER_OVERLAP, "%s overlaps depth", names[i]);
        if (color.data && cp_images_overlap(&span, &color))
            return cp_error(CAMPROJ_ERROR_BUFFER_OVERLAP, "%s overlaps color", names[i]);
    }

    if (rays->device) {
        if (rays->device->ctx != ctx)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                            "the rays are in the device memory of another context");
        return to_points_on_device(ctx, rays, &reader, &outs[0], &outs[1], &outs[2], &color,
                                   o->frame == CAMPROJ_FRAME_WORLD, counts);
    }
    const cp_to_points_pass pass = {rays->rays,   rays->status, w,        h,
                                    rays->ray_max, rays->camera, o->frame == CAMPROJ_FRAME_WORLD,
                                    &reader,       &outs[0],     &outs[1], &outs[2],
                                    &color};
    cp_counts total = {0};
    cp_to_points_on_host(&pass, cp_host_team(ctx, n, CP_HOST_PARALLEL_MIN), total);
    cp_copy_counts(counts, total);
    return CAMPROJ_OK;
}

camproj_status camproj_depth_to_points(camproj_context *ctx, const camproj_depth_rays *rays,
                                       const camproj_image_view *depth,
                                       const camproj_image_view *color,
                                       const camproj_cloud_options *options,
                                       const camproj_cloud_outputs *outputs,
                                       camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(ctx, "ctx");
    return cp_report(ctx, __func__,
                     to_points_checked(ctx, rays, depth, color, options, outputs, counts));
}
