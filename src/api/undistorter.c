/* Undistorters: everything validated and prepared once at creation; a run only checks its
 * two frames and hands the backend the prepared job. */
#include "camproj/undistorter.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "api/context_internal.h"
#include "api/maps_internal.h"
#include "api/remap_internal.h"
#include "core/error.h"
#include "host/compact_map.h"

struct camproj_undistorter {
    camproj_context *ctx;
    cp_remap_job job; /* template: sizes, formats, camera, options; no pixel data */
    float *map_xy;    /* the host map, x plane then y (MAP mode on backends that keep none) */
    void *backend_data;
    cp_compact_map grid; /* compact maps (nodes NULL otherwise) */
    camproj_undistorter_mode mode;
};

camproj_undistorter_options camproj_undistorter_options_default(void)
{
    camproj_undistorter_options o;
    memset(&o, 0, sizeof o);
    return o;
}

/* A frame's geometry without pixels, for the job template. */
static camproj_status template_image(uint32_t w, uint32_t h, camproj_pixel_type type,
                                     unsigned channels, const char *name, cp_image *out)
{
    /* A stand-in pointer: cp_check_image wants data, which the template never reads. A
     * bad type or channel count is refused there before the (then meaningless) stride. */
    static unsigned char stand_in;
    camproj_image_view v = {&stand_in, w,   h, (size_t)w * channels * cp_pixel_scalar_size(type),
                            channels,  type};
    CP_TRY(cp_check_image(&v, 0, name, out));
    out->data = NULL;
    return CAMPROJ_OK;
}

/* The positions the undistorter reads, as one packed interleaved map of the output size
 * (malloc'd into *out): the exact map from the backend, or a compact map's rows, the
 * positions the CPU's rows read. */
static camproj_status read_map(const camproj_undistorter *u, float **out)
{
    *out = NULL;
    const uint32_t w = (uint32_t)u->job.dst.width, h = (uint32_t)u->job.dst.height;
    const size_t n = (size_t)w * h;
    if (n > SIZE_MAX / (2 * sizeof(float)))
        return cp_error(CAMPROJ_ERROR_SIZE_OVERFLOW, "a %ux%u map does not fit in memory", w, h);
    float *map = malloc(n * 2 * sizeof(float));
    if (map == NULL)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate the %ux%u map", w, h);
    if (u->grid.nodes) {
        const cp_simd_level level = cp_cpu_simd_level();
        for (uint32_t v = 0; v < h; v++)
            cp_compact_map_row(&u->grid, level, v, map + 2 * (size_t)w * v,
                               map + 2 * (size_t)w * v + 1, 2);
        *out = map;
        return CAMPROJ_OK;
    }
    cp_map_job mj;
    memset(&mj, 0, sizeof mj);
    mj.camera = u->job.camera;
    mj.ideal = u->job.ideal;
    mj.width = w;
    mj.height = h;
    mj.xy = (cp_view){(unsigned char *)map,   n, 2 * sizeof(float),
                      CAMPROJ_SCALAR_FLOAT32, 2, 2 * sizeof(float)};
    cp_counts counts = {0};
    camproj_status s = u->ctx->ops->undistort_map(u->ctx, &mj, counts);
    if (s != CAMPROJ_OK) {
        free(map);
        return s;
    }
    *out = map;
    return CAMPROJ_OK;
}

static camproj_status create_checked(camproj_context *ctx, const camproj_camera *camera,
                                     camproj_pixel_type type, unsigned channels,
                                     const camproj_undistorter_options *options,
                                     camproj_undistorter *u)
{
    CP_CHECK_NOT_NULL(camera, "camera");
    const camproj_undistorter_options defaults = camproj_undistorter_options_default();
    const camproj_undistorter_options *params = options ? options : &defaults;
    if ((unsigned)params->mode > CAMPROJ_UNDISTORTER_FUSED)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.mode %d is not a camproj_undistorter_mode", (int)params->mode);
    const double max_error = params->max_map_error;
    if (!(max_error >= 0.0 && max_error <= 1.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.max_map_error %g is not in [0, 1] pixels (0: the exact map)",
                        max_error);
    const bool compact = max_error > 0.0;
    if (compact && params->mode == CAMPROJ_UNDISTORTER_FUSED)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.max_map_error asks for a compact map, which is MAP mode; "
                        "FUSED keeps no map");
    u->mode = params->mode;
    if (camera->image_width == 0 || camera->image_height == 0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "the camera needs an image size: it is the size of the source frames");
    cp_remap_job *job = &u->job;
    CP_TRY(cp_prepare_map_camera(camera, &params->map, &job->camera, &job->ideal));
    uint32_t w = params->width, h = params->height;
    if (w == 0 && h == 0)
        w = camera->image_width, h = camera->image_height;
    CP_TRY(template_image(camera->image_width, camera->image_height, type, channels,
                          "source frames", &job->src));
    CP_TRY(template_image(w, h, type, channels, "options (output size)", &job->dst));
    CP_TRY(cp_check_remap_options(&params->remap, type, job));
    const bool fused = params->mode == CAMPROJ_UNDISTORTER_FUSED;
    job->source = fused ? CP_REMAP_FUSED : CP_REMAP_FROM_MAP;
    if (compact) {
        CP_TRY(cp_compact_map_build(ctx, &job->camera, &job->ideal, w, h, max_error,
                                    params->check_every_pixel, &u->grid));
        if (ctx->ops->remap_reads_grid) {
            job->source = CP_REMAP_FROM_GRID;
            job->grid = &u->grid;
            return CAMPROJ_OK;
        }
    }

    /* The map: kept on the host (MAP mode without backend state), or handed to the
     * backend, which keeps it in its memory or plans its tiles with it. */
    bool backend_state = ctx->ops->undistorter_create != NULL;
    if (fused && !backend_state)
        return CAMPROJ_OK;
    float *map = NULL;
    camproj_status s = read_map(u, &map);
    if (s == CAMPROJ_OK && backend_state) {
        s = ctx->ops->undistorter_create(ctx, job, map, !fused, &u->backend_data);
        if (s == CAMPROJ_OK && !fused)
            job->source = CP_REMAP_FROM_RESIDENT;
        job->resident = u->backend_data;
        free(map);
        return s;
    }
    if (s != CAMPROJ_OK) {
        free(map);
        return s;
    }
    /* Kept planar, x then y: the CPU's rows read planar maps up to a fifth faster than
     * interleaved ones (1080p, 3 channels, 2 threads: 5.4 against 7.0 ms). */
    const size_t n = (size_t)w * h;
    float *planes = malloc(n * 2 * sizeof(float));
    if (planes == NULL) {
        free(map);
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate the %ux%u map", w, h);
    }
    for (size_t i = 0; i < n; i++) {
        planes[i] = map[2 * i];
        planes[n + i] = map[2 * i + 1];
    }
    free(map);
    u->map_xy = planes;
    job->map_x = planes;
    job->map_y = planes + n;
    job->map_step = 1;
    job->map_stride = (size_t)w;
    return CAMPROJ_OK;
}

camproj_status camproj_undistorter_create(camproj_context *ctx, const camproj_camera *camera,
                                          camproj_pixel_type type, unsigned channels,
                                          const camproj_undistorter_options *options,
                                          camproj_undistorter **out)
{
    CP_CHECK_NOT_NULL(out, "out");
    *out = NULL;
    CP_CHECK_NOT_NULL(ctx, "ctx");
    camproj_undistorter *u = calloc(1, sizeof *u);
    if (u == NULL)
        return cp_report(ctx, __func__,
                         cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate an undistorter"));
    u->ctx = ctx;
    cp_context_retain(ctx);
    camproj_status s = create_checked(ctx, camera, type, channels, options, u);
    if (s != CAMPROJ_OK) {
        camproj_undistorter_destroy(u);
        return cp_report(ctx, __func__, s);
    }
    *out = u;
    return CAMPROJ_OK;
}

static camproj_status frame_matches(const cp_image *frame, const cp_image *expected,
                                    const char *name)
{
    if (frame->width != expected->width || frame->height != expected->height ||
        frame->type != expected->type || frame->channels != expected->channels)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "%s is %zux%zu, type %d, %u channels; the undistorter's are %zux%zu, type "
                        "%d, %u channels",
                        name, frame->width, frame->height, (int)frame->type, frame->channels,
                        expected->width, expected->height, (int)expected->type, expected->channels);
    return CAMPROJ_OK;
}

static camproj_status run_checked(const camproj_undistorter *u, const camproj_image_view *src,
                                  const camproj_image_view *dst)
{
    cp_set_last_kernel_time(0);
    cp_remap_job job = u->job;
    CP_TRY(cp_check_remap_images(src, dst, &job));
    CP_TRY(frame_matches(&job.src, &u->job.src, "src"));
    CP_TRY(frame_matches(&job.dst, &u->job.dst, "dst"));
    return u->ctx->ops->remap(u->ctx, &job);
}

camproj_status camproj_undistorter_run(const camproj_undistorter *undistorter,
                                       const camproj_image_view *src, const camproj_image_view *dst)
{
    CP_CHECK_NOT_NULL(undistorter, "undistorter");
    return cp_report(undistorter->ctx, __func__, run_checked(undistorter, src, dst));
}

static camproj_status get_map_checked(const camproj_undistorter *u, const camproj_image_view *xy)
{
    CP_CHECK_NOT_NULL(xy, "xy");
    const size_t w = u->job.dst.width, h = u->job.dst.height;
    if (xy->width != w || xy->height != h || xy->type != CAMPROJ_PIXEL_F32 || xy->channels != 2)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "xy is %ux%u, type %d, %u channels; the map is %zux%zu F32 with 2 "
                        "channels",
                        xy->width, xy->height, (int)xy->type, xy->channels, w, h);
    cp_image out;
    CP_TRY(cp_check_image(xy, 2, "xy", &out));
    float *map = NULL;
    CP_TRY(read_map(u, &map));
    for (size_t v = 0; v < h; v++)
        memcpy(cp_image_row(&out, v), map + 2 * w * v, 2 * sizeof(float) * w);
    free(map);
    return CAMPROJ_OK;
}

camproj_status camproj_undistorter_get_map(const camproj_undistorter *undistorter,
                                           const camproj_image_view *xy)
{
    CP_CHECK_NOT_NULL(undistorter, "undistorter");
    return cp_report(undistorter->ctx, __func__, get_map_checked(undistorter, xy));
}

camproj_status camproj_undistorter_get_info(const camproj_undistorter *undistorter,
                                            camproj_undistorter_info *info)
{
    CP_CHECK_NOT_NULL(undistorter, "undistorter");
    CP_CHECK_NOT_NULL(info, "info");
    memset(info, 0, sizeof *info);
    const camproj_undistorter *u = undistorter;
    info->mode = u->mode;
    const size_t pixels = u->job.dst.width * u->job.dst.height;
    if (u->map_xy)
        info->map_bytes = pixels * 2 * sizeof(float);
    if (u->grid.nodes) {
        info->grid_spacing = u->grid.spacing;
        info->map_error = u->grid.error;
        info->exact_share = (double)u->grid.exact_pixels / (double)pixels;
        info->checked_pixels = u->grid.checked;
        if (u->job.source == CP_REMAP_FROM_GRID)
            info->map_bytes = cp_compact_map_bytes(&u->grid);
    }
    return CAMPROJ_OK;
}

void camproj_undistorter_destroy(camproj_undistorter *undistorter)
{
    if (undistorter == NULL)
        return;
    if (undistorter->backend_data && undistorter->ctx->ops->undistorter_destroy)
        undistorter->ctx->ops->undistorter_destroy(undistorter->ctx, undistorter->backend_data);
    free(undistorter->map_xy);
    cp_compact_map_free(&undistorter->grid);
    cp_context_release(undistorter->ctx);
    free(undistorter);
}
