/* The CPU backend's bulk loops: each point is independent, so OpenMP splits the index
 * range statically and results are bit-identical for any thread count; the per-status
 * counters are integer sums, equally deterministic. */
#include "cpu/cpu_points.h"

#include "api/context_internal.h"


camproj_status cp_cpu_project_points(camproj_context *ctx, const cp_project_job *job,
                                     cp_counts counts)
{
    const size_t n = job->points.count;
    const cp_camera cam = job->camera;
    const cp_view in = job->points, px = job->pixels, depth = job->depth, status = job->status;
    size_t local[CAMPROJ_POINT_STATUS_COUNT] = {0};
#pragma omp parallel for num_threads(cp_cpu_team_size(ctx, n)) schedule(static)                    \
    reduction(+ : local[:CAMPROJ_POINT_STATUS_COUNT])
    for (size_t i = 0; i < n; i++) {
        cp_vec3 w = cp_v3(cp_view_get(&in, i, 0), cp_view_get(&in, i, 1), cp_view_get(&in, i, 2));
        cp_projection p = cp_project(cam, w);
        cp_view_set(&px, i, 0, p.u);
        cp_view_set(&px, i, 1, p.v);
        if (depth.data)
            cp_view_set(&depth, i, 0, p.depth);
        if (status.data)
            cp_view_set_status(&status, i, p.status);
        local[p.status]++;
    }
    cp_cpu_add_counts(counts, local);
    return CAMPROJ_OK;
}

camproj_status cp_cpu_unproject_pixels(camproj_context *ctx, const cp_unproject_job *job,
                                       cp_counts counts)
{
    const size_t n = job->pixels.count;
    const cp_camera cam = job->camera;
    const cp_view px = job->pixels, dv = job->depths, out = job->points, status = job->status;
    const cp_uint iters = job->max_iterations;
    const double tol = job->tolerance;
    size_t local[CAMPROJ_POINT_STATUS_COUNT] = {0};
#pragma omp parallel for num_threads(cp_cpu_team_size(ctx, n)) schedule(dynamic, 1024)             \
    reduction(+ : local[:CAMPROJ_POINT_STATUS_COUNT])
    for (size_t i = 0; i < n; i++) {
        cp_unprojection u = cp_unproject(cam, cp_v2(cp_view_get(&px, i, 0), cp_view_get(&px, i, 1)),
                                         cp_view_get(&dv, i, 0), iters, tol);
        cp_view_set(&out, i, 0, u.p.x);
        cp_view_set(&out, i, 1, u.p.y);
        cp_view_set(&out, i, 2, u.p.z);
        if (status.data)
            cp_view_set_status(&status, i, u.status);
        local[u.status]++;
    }
    cp_cpu_add_counts(counts, local);
    return CAMPROJ_OK;
}

camproj_status cp_cpu_undistort_pixels(camproj_context *ctx, const cp_undistort_job *job,
                                       cp_counts counts)
{
    const size_t n = job->pixels.count;
    const cp_camera cam = job->camera;
    const cp_rectify rect = job->rectify;
    const cp_view px = job->pixels, out = job->points, status = job->status;
    const cp_uint iters = job->max_iterations;
    const double tol = job->tolerance;
    size_t local[CAMPROJ_POINT_STATUS_COUNT] = {0};
    /* Dynamic chunks: points near a fold take many more Newton steps than the rest. */
#pragma omp parallel for num_threads(cp_cpu_team_size(ctx, n)) schedule(dynamic, 1024)             \
    reduction(+ : local[:CAMPROJ_POINT_STATUS_COUNT])
    for (size_t i = 0; i < n; i++) {
        cp_solve_out s = cp_undistort_pixel(
            cam, rect, cp_v2(cp_view_get(&px, i, 0), cp_view_get(&px, i, 1)), iters, tol);
        cp_view_set(&out, i, 0, s.p.x);
        cp_view_set(&out, i, 1, s.p.y);
        if (status.data)
            cp_view_set_status(&status, i, s.status);
        local[s.status]++;
    }
    cp_cpu_add_counts(counts, local);
    return CAMPROJ_OK;
}
