/* The CPU backend's bulk loops: one loop (cp_cpu_for_each_point) that every operation
 * instantiates with its per-point function. Each point is independent, so the results are
 * bit-identical for any thread count and any split of the index range; the per-status
 * counters are integer sums, equally deterministic. */
#include "cpu/cpu_points.h"

#include "api/context_internal.h"

#define CP_INLINE static inline __attribute__((always_inline))

/* Writes point i's outputs and returns its status. */
typedef cp_uint (*point_fn)(const void *job, size_t i);

/* Point by point over [0, n), in parallel. always_inline with a constant `point`: each
 * operation gets its own loop with its per-point code inlined. `uneven`: the work per
 * point varies (iterative solvers take many more Newton steps near a fold), so chunks are
 * handed out dynamically instead of split evenly up front. */
CP_INLINE void for_each_point(const camproj_context *ctx, size_t n, bool uneven, const void *job,
                              point_fn point, cp_counts counts)
{
    size_t local[CAMPROJ_POINT_STATUS_COUNT] = {0};
    if (uneven) {
#pragma omp parallel for num_threads(cp_cpu_team_size(ctx, n)) schedule(dynamic, 1024)             \
    reduction(+ : local[:CAMPROJ_POINT_STATUS_COUNT])
        for (size_t i = 0; i < n; i++)
            local[point(job, i)]++;
    } else {
#pragma omp parallel for num_threads(cp_cpu_team_size(ctx, n)) schedule(static)                    \
    reduction(+ : local[:CAMPROJ_POINT_STATUS_COUNT])
        for (size_t i = 0; i < n; i++)
            local[point(job, i)]++;
    }
    cp_cpu_add_counts(counts, local);
}

/* A result that does not fit its output's type (beyond float's range, into a float32
 * view) is written as NaN with status NONFINITE, never as an infinity: see cp_view_fits. */

/* The optional outputs (depth, status) are written only where the caller gave them. */
CP_INLINE void set_status(const cp_view *status, size_t i, cp_uint s)
{
    if (status->data)
        cp_view_set_status(status, i, s);
}

CP_INLINE cp_uint project_one(const void *opaque, size_t i)
{
    const cp_project_job *job = opaque;
    const cp_view *in = &job->points;
    cp_vec3 w = cp_v3(cp_view_get(in, i, 0), cp_view_get(in, i, 1), cp_view_get(in, i, 2));
    cp_projection p = cp_project(job->camera, w);
    bool has_pixel = p.status == CP_STATUS_OK || p.status == CP_STATUS_OUTSIDE_IMAGE;
    bool depth_fits = !job->depth.data || cp_view_fits(&job->depth, p.depth);
    if ((has_pixel && !(cp_view_fits(&job->pixels, p.u) && cp_view_fits(&job->pixels, p.v))) ||
        !depth_fits) {
        p.u = p.v = NAN;
        p.depth = depth_fits ? p.depth : NAN;
        p.status = CP_STATUS_NONFINITE;
    }
    cp_view_set(&job->pixels, i, 0, p.u);
    cp_view_set(&job->pixels, i, 1, p.v);
    if (job->depth.data)
        cp_view_set(&job->depth, i, 0, p.depth);
    set_status(&job->status, i, p.status);
    return p.status;
}

CP_INLINE cp_uint unproject_one(const void *opaque, size_t i)
{
    const cp_unproject_job *job = opaque;
    cp_vec2 px = cp_v2(cp_view_get(&job->pixels, i, 0), cp_view_get(&job->pixels, i, 1));
    cp_unprojection u = cp_unproject(job->camera, px, cp_view_get(&job->depths, i, 0),
                                     job->max_iterations, job->tolerance);
    if (u.status == CP_STATUS_OK &&
        !(cp_view_fits(&job->points, u.p.x) && cp_view_fits(&job->points, u.p.y) &&
          cp_view_fits(&job->points, u.p.z))) {
        u.p = cp_v3(NAN, NAN, NAN);
        u.status = CP_STATUS_NONFINITE;
    }
    cp_view_set(&job->points, i, 0, u.p.x);
    cp_view_set(&job->points, i, 1, u.p.y);
    cp_view_set(&job->points, i, 2, u.p.z);
    set_status(&job->status, i, u.status);
    return u.status;
}

CP_INLINE cp_uint undistort_one(const void *opaque, size_t i)
{
    const cp_undistort_job *job = opaque;
    cp_vec2 px = cp_v2(cp_view_get(&job->pixels, i, 0), cp_view_get(&job->pixels, i, 1));
    cp_solve_out s =
        cp_undistort_pixel(job->camera, job->rectify, px, job->max_iterations, job->tolerance);
    if (s.status == CP_STATUS_OK &&
        !(cp_view_fits(&job->points, s.p.x) && cp_view_fits(&job->points, s.p.y))) {
        s.p = cp_v2(NAN, NAN);
        s.status = CP_STATUS_NONFINITE;
    }
    cp_view_set(&job->points, i, 0, s.p.x);
    cp_view_set(&job->points, i, 1, s.p.y);
    set_status(&job->status, i, s.status);
    return s.status;
}

camproj_status cp_cpu_project_points(camproj_context *ctx, const cp_project_job *job,
                                     cp_counts counts)
{
    for_each_point(ctx, job->points.count, false, job, project_one, counts);
    return CAMPROJ_OK;
}

camproj_status cp_cpu_unproject_pixels(camproj_context *ctx, const cp_unproject_job *job,
                                       cp_counts counts)
{
    for_each_point(ctx, job->pixels.count, true, job, unproject_one, counts);
    return CAMPROJ_OK;
}

camproj_status cp_cpu_undistort_pixels(camproj_context *ctx, const cp_undistort_job *job,
                                       cp_counts counts)
{
    for_each_point(ctx, job->pixels.count, true, job, undistort_one, counts);
    return CAMPROJ_OK;
}
