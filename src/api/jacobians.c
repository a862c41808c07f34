/* Bulk derivatives of projection (camproj/jacobians.h): validation, then each point's
 * cp_project_jacobian on the context's threads, into the caller's views or OpenCV's
 * matrix. */
#include "camproj/jacobians.h"

#include <math.h>
#include <omp.h>
#include <string.h>

#include "api/context_internal.h"
#include "api/depth_internal.h"
#include "api/points_internal.h"
#include "api/views.h"
#include "core/error.h"
#include "core/jacobian.h"

/* Points a thread takes at once: their statuses are counted per block. */
#define CP_JACOBIAN_BLOCK 256

/* The derivative outputs in a fixed order, with their components. */
enum { OUT_PIXELS, OUT_POINT, OUT_ROTATION, OUT_TRANSLATION, OUT_INTRINSICS, OUT_LENS, OUT_COUNT };

typedef struct jacobian_pass {
    cp_jacobian_setup setup;
    cp_view points;
    cp_view out[OUT_COUNT];
    cp_view status;
    double *opencv; /* cv::projectPoints' matrix, or NULL */
    size_t opencv_columns;
} jacobian_pass;

/* The values point i writes into output k, in the view's component order. */
static unsigned values_of(const cp_point_jacobian *j, int k, unsigned lens_count,
                          double values[2 * CP_JACOBIAN_MAX_LENS])
{
    switch (k) {
    case OUT_PIXELS: values[0] = j->u, values[1] = j->v; return 2;
    case OUT_POINT: memcpy(values, j->point, sizeof j->point); return 6;
    case OUT_ROTATION: memcpy(values, j->rotation, sizeof j->rotation); return 6;
    case OUT_TRANSLATION: memcpy(values, j->translation, sizeof j->translation); return 6;
    case OUT_INTRINSICS: memcpy(values, j->intrinsics, sizeof j->intrinsics); return 10;
    default:
        for (unsigned i = 0; i < lens_count; i++)
            values[i] = j->lens[0][i], values[lens_count + i] = j->lens[1][i];
        return 2 * lens_count;
    }
}

/* The pixel decides the status, exactly as camproj_project_points decides it: a pixel
 * that is not finite or lies beyond a float32 output makes the point NONFINITE. The
 * derivatives do not: one that overflows (a point at 1e300, or at z = 1e-160) is written
 * as the infinity (or NaN) it is, beside the projection's status and pixel. */
static bool pixel_writable(const jacobian_pass *p, const cp_point_jacobian *j)
{
    if (!isfinite(j->u) || !isfinite(j->v))
        return false;
    const cp_view *px = &p->out[OUT_PIXELS];
    return !px->data || (cp_view_fits_as(j->u, px->type) && cp_view_fits_as(j->v, px->type));
}

static void write_opencv_rows(const jacobian_pass *p, size_t i, const cp_point_jacobian *j)
{
    const size_t cols = p->opencv_columns;
    for (int r = 0; r < 2; r++) {
        double *row = p->opencv + (2 * i + (size_t)r) * cols;
        for (int c = 0; c < 3; c++) {
            row[c] = j->rotation[r][c];
            row[3 + c] = j->translation[r][c];
        }
        for (int c = 0; c < 4; c++) /* fx fy cx cy: no skew column */
            row[6 + c] = j->intrinsics[r][c];
        for (size_t c = 0; c + 10 < cols; c++)
            row[10 + c] = j->lens[r][c];
    }
}

static void jacobian_points(const jacobian_pass *p, size_t k0, size_t k1, size_t *local)
{
    unsigned char st[CP_JACOBIAN_BLOCK];
    double values[2 * CP_JACOBIAN_MAX_LENS];
    for (size_t b0 = k0; b0 < k1; b0 += CP_JACOBIAN_BLOCK) {
        const size_t m = k1 - b0 < CP_JACOBIAN_BLOCK ? k1 - b0 : CP_JACOBIAN_BLOCK;
        for (size_t j = 0; j < m; j++) {
            const size_t i = b0 + j;
            const cp_vec3 w = cp_v3(cp_view_get(&p->points, i, 0), cp_view_get(&p->points, i, 1),
                                    cp_view_get(&p->points, i, 2));
            cp_point_jacobian jac;
            cp_project_jacobian(&p->setup, w, &jac);
            const bool has_pixel =
                jac.status == CAMPROJ_POINT_OK || jac.status == CAMPROJ_POINT_OUTSIDE_IMAGE;
            if (has_pixel && !pixel_writable(p, &jac))
                cp_point_jacobian_invalidate(&jac, CAMPROJ_POINT_NONFINITE);
            for (int k = 0; k < OUT_COUNT; k++) {
                if (!p->out[k].data)
                    continue;
                const unsigned n = values_of(&jac, k, p->setup.lens_count, values);
                for (unsigned c = 0; c < n; c++)
                    cp_view_set(&p->out[k], i, c, values[c]);
            }
            if (p->opencv)
                write_opencv_rows(p, i, &jac);
            if (p->status.data)
                cp_view_set_status(&p->status, i, jac.status);
            st[j] = (unsigned char)jac.status;
        }
        cp_count_statuses(st, m, CAMPROJ_POINT_OUTSIDE_IMAGE, local);
    }
}

static camproj_status run(camproj_context *ctx, const jacobian_pass *p,
                          camproj_point_counts *counts)
{
    const size_t n = p->points.count;
    size_t local[CAMPROJ_POINT_STATUS_COUNT] = {0};
    const int team = cp_host_team(ctx, n, CP_DEPTH_PARALLEL_MIN);
#pragma omp parallel num_threads(team) reduction(+ : local[:CAMPROJ_POINT_STATUS_COUNT])
    {
        const size_t t = (size_t)omp_get_thread_num(), nt = (size_t)omp_get_num_threads();
        jacobian_points(p, n * t / nt, n * (t + 1) / nt, local);
    }
    cp_copy_counts(counts, local);
    return CAMPROJ_OK;
}

static camproj_status prepare(const camproj_camera *camera, const camproj_vec3 *rvec,
                              const camproj_input_view *points, jacobian_pass *p)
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
    jacobian_pass p;
    CP_TRY(prepare(camera, NULL, points, &p));
    const size_t n = p.points.count;
    const camproj_output_view *views[OUT_COUNT] = {&outputs->pixels,     &outputs->point,
                                                   &outputs->rotation,   &outputs->translation,
                                                   &outputs->intrinsics, &outputs->lens};
    static const char *const names[OUT_COUNT + 1] = {
        "outputs.pixels",     "outputs.point", "outputs.rotation", "outputs.translation",
        "outputs.intrinsics", "outputs.lens",  "outputs.status"};
    const unsigned components[OUT_COUNT] = {2, 6, 6, 6, 10, 2 * p.setup.lens_count};
    const bool affine = camera->model == CAMPROJ_CAMERA_AFFINE;
    if (affine && outputs->intrinsics.data)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "outputs.intrinsics: an affine camera has no intrinsics (its matrix "
                        "acts on the camera frame directly)");
    if (outputs->lens.data && p.setup.lens_count == 0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "outputs.lens: the camera has no distortion, so no lens parameters");
    bool any = false;
    for (int k = 0; k < OUT_COUNT; k++) {
        CP_TRY(cp_check_output_view(views[k], components[k] ? components[k] : 1, n, false, false,
                                    names[k], &p.out[k]));
        any = any || p.out[k].data;
    }
    CP_TRY(cp_check_output_view(&outputs->status, 1, n, true, false, names[OUT_COUNT], &p.status));
    if (!any && !p.status.data)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "outputs: every view is empty");
    cp_view all[OUT_COUNT + 1];
    memcpy(all, p.out, sizeof p.out);
    all[OUT_COUNT] = p.status;
    static const char *const in_names[1] = {"points"};
    CP_TRY(cp_check_no_overlap(all, names, OUT_COUNT + 1, &p.points, in_names, 1));
    return run(ctx, &p, counts);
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
    jacobian_pass p;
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
    return run(ctx, &p, counts);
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
