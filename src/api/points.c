/* Public bulk entry points: validate everything once, then hand a job to the backend. */
#include "camproj/points.h"

#include <math.h>
#include <string.h>

#include "api/context_internal.h"
#include "api/points_internal.h"
#include "core/camera_internal.h"
#include "core/error.h"
#include "core/lens.h"
#include "core/linalg.h"

void cp_copy_counts(camproj_point_counts *counts, const cp_counts local)
{
    if (counts)
        memcpy(counts->counts, local, sizeof counts->counts);
}

static camproj_status check_projection_outputs(const camproj_projection_outputs *outputs, size_t n,
                                               const cp_view *points, cp_project_job *job)
{
    CP_TRY(
        cp_check_output_view(&outputs->pixels, 2, n, false, true, "outputs.pixels", &job->pixels));
    CP_TRY(cp_check_output_view(&outputs->depth, 1, n, false, false, "outputs.depth", &job->depth));
    CP_TRY(
        cp_check_output_view(&outputs->status, 1, n, true, false, "outputs.status", &job->status));
    cp_view outs[3] = {job->pixels, job->depth, job->status};
    static const char *const out_names[3] = {"outputs.pixels", "outputs.depth", "outputs.status"};
    static const char *const in_names[1] = {"points"};
    return cp_check_no_overlap(outs, out_names, 3, points, in_names, points ? 1 : 0);
}

camproj_status cp_prepare_projection(const camproj_camera *camera, size_t n, const cp_view *points,
                                     const camproj_projection_outputs *outputs, cp_project_job *job)
{
    cp_set_last_kernel_time(0);
    CP_CHECK_NOT_NULL(camera, "camera");
    CP_CHECK_NOT_NULL(outputs, "outputs");
    memset(job, 0, sizeof *job);
    CP_TRY(cp_prepare_camera(camera, &job->camera));
    if (points)
        job->points = *points;
    return check_projection_outputs(outputs, n, points, job);
}

static camproj_status project_checked(camproj_context *ctx, const camproj_camera *camera,
                                      const camproj_input_view *points,
                                      const camproj_projection_outputs *outputs,
                                      camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(points, "points");
    cp_view in;
    CP_TRY(cp_check_input_view(points, 3, "points", &in));
    size_t n = in.count;
    cp_project_job job;
    CP_TRY(cp_prepare_projection(camera, n, &in, outputs, &job));
    cp_counts local = {0};
    if (n > 0)
        CP_TRY(ctx->ops->project_points(ctx, &job, local));
    cp_copy_counts(counts, local);
    return CAMPROJ_OK;
}

camproj_status camproj_project_points(camproj_context *ctx, const camproj_camera *camera,
                                      const camproj_input_view *points,
                                      const camproj_projection_outputs *outputs,
                                      camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(ctx, "ctx");
    return cp_report(ctx, __func__, project_checked(ctx, camera, points, outputs, counts));
}

/* The outputs of the inverse operations: `components`-vector points and optional
 * statuses for `n` inputs, overlapping neither each other nor any of the inputs. */
static camproj_status check_inverse_outputs(const camproj_output_view *points,
                                            const camproj_output_view *status, unsigned components,
                                            size_t n, const cp_view *inputs,
                                            const char *const *input_names, size_t n_inputs,
                                            cp_view *points_out, cp_view *status_out)
{
    CP_TRY(cp_check_output_view(points, components, n, false, true, "outputs.points", points_out));
    CP_TRY(cp_check_output_view(status, 1, n, true, false, "outputs.status", status_out));
    cp_view outs[2] = {*points_out, *status_out};
    static const char *const out_names[2] = {"outputs.points", "outputs.status"};
    return cp_check_no_overlap(outs, out_names, 2, inputs, input_names, n_inputs);
}

static camproj_status unproject_checked(camproj_context *ctx, const camproj_camera *camera,
                                        const camproj_input_view *pixels,
                                        const camproj_input_view *depths,
                                        const camproj_solver_options *criteria,
                                        const camproj_unprojection_outputs *outputs,
                                        camproj_point_counts *counts)
{
    cp_set_last_kernel_time(0);
    CP_CHECK_NOT_NULL(camera, "camera");
    CP_CHECK_NOT_NULL(pixels, "pixels");
    CP_CHECK_NOT_NULL(depths, "depths");
    CP_CHECK_NOT_NULL(outputs, "outputs");
    cp_unproject_job job;
    CP_TRY(cp_prepare_camera(camera, &job.camera));
    CP_TRY(cp_check_unprojectable(camera));
    camproj_solver_options crit = {0, 0.0};
    CP_TRY(cp_check_criteria(criteria, &crit));
    job.max_iterations = crit.max_iterations;
    job.tolerance = crit.tolerance;
    CP_TRY(cp_check_input_view(pixels, 2, "pixels", &job.pixels));
    CP_TRY(cp_check_input_view(depths, 1, "depths", &job.depths));
    size_t n = job.pixels.count;
    if (job.depths.count != n)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%zu pixels but %zu depths", n,
                        job.depths.count);
    cp_view ins[2] = {job.pixels, job.depths};
    static const char *const in_names[2] = {"pixels", "depths"};
    CP_TRY(check_inverse_outputs(&outputs->points, &outputs->status, 3, n, ins, in_names, 2,
                                 &job.points, &job.status));
    cp_counts local = {0};
    if (n > 0)
        CP_TRY(ctx->ops->unproject_pixels(ctx, &job, local));
    cp_copy_counts(counts, local);
    return CAMPROJ_OK;
}

camproj_status camproj_unproject_pixels(camproj_context *ctx, const camproj_camera *camera,
                                        const camproj_input_view *pixels,
                                        const camproj_input_view *depths,
                                        const camproj_solver_options *criteria,
                                        const camproj_unprojection_outputs *outputs,
                                        camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(ctx, "ctx");
    return cp_report(ctx, __func__,
                     unproject_checked(ctx, camera, pixels, depths, criteria, outputs, counts));
}

/* cv::undistortPoints' R and P, in the form the shared model math takes. */
static camproj_status prepare_rectify(const camproj_undistort_options *o, cp_rectify *r)
{
    memset(r, 0, sizeof *r);
    if (o == NULL)
        return CAMPROJ_OK;
    if (o->rectification) {
        const camproj_mat3 *m = o->rectification;
        if (!cp_all_finite(&m->m[0][0], 9))
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                            "options.rectification has a non-finite entry");
        double scale = 0.0;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                scale = fmax(scale, fabs(m->m[i][j]));
        if (!(fabs(cp_mat3_det(*m)) > CP_SINGULAR_TOLERANCE * scale * scale * scale))
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "options.rectification is singular");
        r->has_rotation = 1u;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                r->rot[i * 3 + j] = m->m[i][j];
    }
    if (o->new_intrinsics) {
        CP_TRY(cp_check_intrinsics(o->new_intrinsics, "options.new_intrinsics"));
        r->to_pixels = 1u;
        r->fx = o->new_intrinsics->fx;
        r->fy = o->new_intrinsics->fy;
        r->skew = o->new_intrinsics->skew;
        r->cx = o->new_intrinsics->cx;
        r->cy = o->new_intrinsics->cy;
    }
    return CAMPROJ_OK;
}

static camproj_status undistort_checked(camproj_context *ctx, const camproj_camera *camera,
                                        const camproj_input_view *pixels,
                                        const camproj_undistort_options *options,
                                        const camproj_undistort_outputs *outputs,
                                        camproj_point_counts *counts)
{
    cp_set_last_kernel_time(0);
    CP_CHECK_NOT_NULL(camera, "camera");
    CP_CHECK_NOT_NULL(pixels, "pixels");
    CP_CHECK_NOT_NULL(outputs, "outputs");
    cp_undistort_job job;
    CP_TRY(cp_prepare_camera(camera, &job.camera));
    if (camera->model == CAMPROJ_CAMERA_AFFINE)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "an affine camera has no lens and no normalised image plane to "
                        "undistort to");
    camproj_solver_options crit = {0, 0.0};
    CP_TRY(cp_check_criteria(options ? options->solver : NULL, &crit));
    job.max_iterations = crit.max_iterations;
    job.tolerance = crit.tolerance;
    CP_TRY(prepare_rectify(options, &job.rectify));
    CP_TRY(cp_check_input_view(pixels, 2, "pixels", &job.pixels));
    size_t n = job.pixels.count;
    static const char *const in_names[1] = {"pixels"};
    CP_TRY(check_inverse_outputs(&outputs->points, &outputs->status, 2, n, &job.pixels, in_names, 1,
                                 &job.points, &job.status));
    cp_counts local = {0};
    if (n > 0)
        CP_TRY(ctx->ops->undistort_pixels(ctx, &job, local));
    cp_copy_counts(counts, local);
    return CAMPROJ_OK;
}

camproj_undistort_options camproj_undistort_options_default(void)
{
    camproj_undistort_options o;
    memset(&o, 0, sizeof o);
    return o;
}

camproj_status camproj_undistort_pixels(camproj_context *ctx, const camproj_camera *camera,
                                        const camproj_input_view *pixels,
                                        const camproj_undistort_options *options,
                                        const camproj_undistort_outputs *outputs,
                                        camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(ctx, "ctx");
    return cp_report(ctx, __func__,
                     undistort_checked(ctx, camera, pixels, options, outputs, counts));
}
