/* Visibility (camproj/visibility.h): validation and the depth image, the caller's or
 * rendered from the cloud; the comparison runs on the host (host/visibility.c). */
#include "camproj/visibility.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "api/context_internal.h"
#include "api/depth_internal.h"
#include "api/points_internal.h"
#include "api/views.h"
#include "core/camera_internal.h"
#include "core/error.h"
#include "host/visibility.h"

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

    /* Every argument has been checked: from here on only the backend can fail (a lost
     * device), and then, as every streamed bulk call, after writing earlier chunks. */
    cp_counts local = {0};
    camproj_status s = cp_host_visibility(ctx, &base, &in, &reader, &vis, &out, local);
    if (s == CAMPROJ_OK)
        cp_copy_counts(counts, local);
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
