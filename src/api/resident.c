/* Resident points: validated once here, stored by the backend (or as a host copy). */
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#include "api/context_internal.h"
#include "api/points_internal.h"
#include "core/camera_internal.h"
#include "core/error.h"
#include "core/large_alloc.h"

/* Points below which one thread copies faster than waking a team. */
#define CP_RESIDENT_PARALLEL_MIN ((size_t)65536)

camproj_status cp_resident_points_create(camproj_context *ctx, const camproj_input_view *points,
                                        camproj_resident_points **out)
{
    CP_CHECK_NOT_NULL(points, "points");
    cp_view in;
    CP_TRY(cp_check_input_view(points, 3, "points", &in));
    camproj_resident_points *r = calloc(1, sizeof *r);
    if (r == NULL)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate resident points");
    r->ctx = ctx;
    r->count = in.count;
    cp_context_retain(ctx);
    if (in.count > 0 && ctx->ops->resident_create) {
        camproj_status s = ctx->ops->resident_create(ctx, &in, r);
        if (s != CAMPROJ_OK) {
            camproj_resident_points_destroy(r);
            return s;
        }
    } else if (in.count > 0) {
        /* The caller's extent was checked for its own stride; the packed float64 copy can
         * still be larger (float32 input), so it gets its own check. */
        if (in.count > SIZE_MAX / (3 * sizeof(double))) {
            camproj_resident_points_destroy(r);
            return cp_error(CAMPROJ_ERROR_SIZE_OVERFLOW, "%zu points do not fit in memory",
                            in.count);
        }
        double *copy = cp_large_alloc(in.count * 3 * sizeof(double));
        if (copy == NULL) {
            camproj_resident_points_destroy(r);
            return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot copy %zu points", in.count);
        }
        r->host = (cp_view){(unsigned char *)copy,  in.count, 3 * sizeof(double),
                            CAMPROJ_SCALAR_FLOAT64, 3,        3 * sizeof(double)};
        /* In parallel, so that the first touch of the fresh pages (the most of the time
         * for a large cloud) is shared by the threads too. */
        const size_t n = in.count;
        const int team = cp_host_team(ctx, n, CP_RESIDENT_PARALLEL_MIN);
        const bool f64 = in.type == CAMPROJ_SCALAR_FLOAT64;
#pragma omp parallel for num_threads(team) schedule(static)
        for (size_t i = 0; i < n; i++)
            for (unsigned c = 0; c < 3; c++)
                copy[3 * i + c] = f64 ? cp_view_get_as(&in, i, c, CAMPROJ_SCALAR_FLOAT64)
                                      : cp_view_get_as(&in, i, c, CAMPROJ_SCALAR_FLOAT32);
    }
    *out = r;
    return CAMPROJ_OK;
}

camproj_status camproj_resident_points_create(camproj_context *ctx,
                                              const camproj_input_view *points,
                                              camproj_resident_points **out)
{
    CP_CHECK_NOT_NULL(out, "out");
    *out = NULL;
    CP_CHECK_NOT_NULL(ctx, "ctx");
    return cp_report(ctx, __func__, cp_resident_points_create(ctx, points, out));
}

void camproj_resident_points_destroy(camproj_resident_points *points)
{
    if (points == NULL)
        return;
    camproj_context *ctx = points->ctx;
    if (points->backend_data && ctx->ops->resident_destroy)
        ctx->ops->resident_destroy(ctx, points);
    free(points->host.data);
    cp_context_release(ctx);
    free(points);
}

size_t camproj_resident_points_count(const camproj_resident_points *points)
{
    return points ? points->count : 0;
}

static camproj_status project_resident_checked(camproj_context *ctx, const camproj_camera *camera,
                                               const camproj_resident_points *points,
                                               const camproj_projection_outputs *outputs,
                                               camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(points, "points");
    if (points->ctx != ctx)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "the resident points belong to another context");
    size_t n = points->count;
    cp_project_job job;
    CP_TRY(cp_prepare_projection(camera, n, NULL, outputs, &job));
    cp_counts local = {0};
    if (n > 0) {
        if (points->backend_data) {
            CP_TRY(ctx->ops->project_resident(ctx, &job, points, local));
        } else {
            job.points = points->host;
            CP_TRY(ctx->ops->project_points(ctx, &job, local));
        }
    }
    cp_copy_counts(counts, local);
    return CAMPROJ_OK;
}

camproj_status camproj_project_points_resident(camproj_context *ctx, const camproj_camera *camera,
                                               const camproj_resident_points *points,
                                               const camproj_projection_outputs *outputs,
                                               camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(ctx, "ctx");
    return cp_report(ctx, __func__, project_resident_checked(ctx, camera, points, outputs, counts));
}
