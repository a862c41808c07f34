/* Bulk derivatives of projection (camproj/jacobians.h): validation; the derivatives run on
 * the host (host/jacobian_rows.c). */
#include "camproj/jacobians.h"

#include <math.h>
#include <string.h>

#include "api/context_internal.h"
#include "api/points_internal.h"
#include "api/views.h"
#include "core/error.h"
#include "core/jacobian.h"
#include "host/jacobian_rows.h"

/* The derivatives on the host, and their counts into the caller's (which may be NULL). */
static camproj_status host_jacobians(camproj_context *ctx, const cp_jacobian_pass *p,
                                     camproj_point_counts *counts)
{
    cp_counts local = {0};
    cp_host_jacobians(ctx, p, local);
    cp_copy_counts(counts, local);
    return CAMPROJ_OK;
}

static camproj_status prepare(const camproj_camera *camera, const camproj_vec3 *rvec,
                              const camproj_input_view *points, cp_jacobian_pass *p)
{
    CP_CHECK_NOT_NULL(points, "points");
    memset(p, 0, sizeof *p);
    /* checks the camera, NULL included */
    CP_TRY(cp_jacobian_setup_init(camera, rvec, &p->setup));
    return cp_check_input_view(points, 3, "points", &p->points);
}

static camproj_status jacobians_checked(camproj_context *ctx, const camproj_camera *camera,
                                        const camproj_input_view *points,
                                        const camproj_jacobian_outputs *outputs,
                                        camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(outputs, "outputs");
    cp_jacobian_pass p;
    CP_TRY(prepare(camera, NULL, points, &p));
    const size_t n = p.points.count;
    const camproj_output_view *views[CP_JAC_COUNT] = {&outputs->pixels,     &outputs->point,
                                                   &outputs->rotation,   &outputs->translation,
                                                   &outputs->intrinsics, &outputs->lens};
    static const char *const names[CP_JAC_COUNT + 1] = {
        "outputs.pixels",     "outputs.point", "outputs.rotation", "outputs.translation",
        "outputs.intrinsics", "outputs.lens",  "outputs.status"};
    const unsigned components[CP_JAC_COUNT] = {2, 6, 6, 6, 10, 2 * p.setup.lens_count};
    const bool affine = camera->model == CAMPROJ_CAMERA_AFFINE;
    if (affine && outputs->intrinsics.data)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "outputs.intrinsics: an affine camera has no intrinsics (its matrix "
                        "acts on the camera frame directly)");
    if (outputs->lens.data && p.setup.lens_count == 0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "outputs.lens: the camera has no distortion, so no lens parameters");
    bool any = false;
    for (int k = 0; k < CP_JAC_COUNT; k++) {
        CP_TRY(cp_check_output_view(views[k], components[k] ? components[k] : 1, n, false, false,
                                    names[k], &p.out[k]));
        any = any || p.out[k].data;
    }
    CP_TRY(cp_check_output_view(&outputs->status, 1, n, true, false, names[CP_JAC_COUNT], &p.status));
    if (!any && !p.status.data)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "outputs: every view is empty");
    cp_view all[CP_JAC_COUNT + 1];
    memcpy(all, p.out, sizeof p.out);
    all[CP_JAC_COUNT] = p.status;
    static const char *const in_names[1] = {"points"};
    CP_TRY(cp_check_no_overlap(all, names, CP_JAC_COUNT + 1, &p.points, in_names, 1));
    return host_jacobians(ctx, &p, counts);
}

camproj_status camproj_project_jacobians(camproj_context *ctx, const camproj_camera *camera,
                                         const camproj_input_view *points,
                                         const camproj_jacobian_outputs *outputs,
                                         camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(ctx, "ctx");
    return cp_report(ctx, __func__, jacobians_checked(ctx, camera, points, outputs, counts));
}

static camproj_status opencv_checked(camproj_context *ctx, const camproj_camera *camera,
                                     const camproj_vec3 *rvec,
                                     const camproj_input_view *points, double *jacobian,
                                     size_t capacity, const camproj_output_view *status,
                                     camproj_point_counts *counts)
{
    cp_jacobian_pass p;
    CP_TRY(prepare(camera, rvec, points, &p));
    if (camera->model != CAMPROJ_CAMERA_PERSPECTIVE)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "cv::projectPoints' layout is for perspective cameras");
    if (camera->distortion.model == CAMPROJ_DISTORTION_KANNALA_BRANDT)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "a Kannala-Brandt camera has cv::fisheye::projectPoints' layout, not "
                        "cv::projectPoints': use camproj_project_jacobians()");
    if (camera->distortion.model != CAMPROJ_DISTORTION_NONE &&
        camera->distortion.model != CAMPROJ_DISTORTION_BROWN_CONRADY)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "cv::projectPoints has no layout for the lens %s: use "
                        "camproj_project_jacobians()",
                        camproj_distortion_model_name(camera->distortion.model));
    const size_t n = p.points.count;
    p.opencv_columns = 10 + p.setup.lens_count;
    const size_t row_bytes = 2 * p.opencv_columns * sizeof(double);
    if (n > 0 && capacity / (2 * p.opencv_columns) < n)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "jacobian holds %zu doubles; %zu points need %zu x %zu", capacity, n, 2 * n,
                        p.opencv_columns);
    /* The matrix as a view of one element (two rows) a point, for the overlap checks. */
    const camproj_output_view matrix = {jacobian, capacity / (2 * p.opencv_columns), row_bytes,
                                        CAMPROJ_SCALAR_FLOAT64};
    cp_view outs[2];
    CP_TRY(cp_check_output_view(&matrix, (unsigned)(2 * p.opencv_columns), n, false, n > 0,
                                "jacobian", &outs[0]));
    camproj_output_view none;
    memset(&none, 0, sizeof none);
    CP_TRY(cp_check_output_view(status ? status : &none, 1, n, true, false, "status", &outs[1]));
    static const char *const names[2] = {"jacobian", "status"};
    static const char *const in_names[1] = {"points"};
    CP_TRY(cp_check_no_overlap(outs, names, 2, &p.points, in_names, 1));
    p.opencv = n > 0 ? jacobian : NULL;
    p.status = outs[1];
    return host_jacobians(ctx, &p, counts);
}

camproj_status camproj_project_jacobian_opencv(camproj_context *ctx, const camproj_camera *camera,
                                               const camproj_vec3 *rvec,
                                               const camproj_input_view *points, double *jacobian,
                                               size_t capacity, const camproj_output_view *status,
                                               camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(ctx, "ctx");
    return cp_report(ctx, __func__,
                     opencv_checked(ctx, camera, rvec, points, jacobian, capacity, status, counts));
}
