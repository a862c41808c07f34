/* Colour sampling (camproj/colors.h): validation, and the depth image of occlusion-aware
 * sampling; the points are then sampled on the host through the backend's remap
 * (host/color_maps.c). */
#include "camproj/colors.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "api/context_internal.h"
#include "api/depth_internal.h"
#include "api/points_internal.h"
#include "api/remap_internal.h"
#include "api/views.h"
#include "core/camera_internal.h"
#include "core/error.h"
#include "host/color_maps.h"

camproj_color_options camproj_color_options_default(void)
{
    camproj_color_options o;
    memset(&o, 0, sizeof o);
    o.sampling = camproj_remap_options_default();
    return o;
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

    cp_counts local = {0};
    camproj_status s = cp_host_sample_colors(ctx, &base, &in, o, &vis, &reader, &sampling,
                                             &outs[0], &outs[1], local);
    if (s == CAMPROJ_OK)
        cp_copy_counts(counts, local);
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
