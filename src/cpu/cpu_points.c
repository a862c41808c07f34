/* The CPU backend's bulk loops: one loop (cp_cpu_for_each_point) that every operation
 * instantiates with its per-point function. Each point is independent, so the results are
 * bit-identical for any thread count and any split of the index range; the per-status
 * counters are integer sums, equally deterministic. */
#include "cpu/cpu_points.h"

#include <stdlib.h>
#include <string.h>

#include "api/context_internal.h"
#include "core/settings.h"
#include "cpu/cpu_project_simd.h"
#include "cpu/cpu_solve_simd.h"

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

/* The optional outputs (depth, status) are written only where the caller gave them. */
CP_INLINE void set_status(const cp_view *status, size_t i, cp_uint s)
{
    if (status->data)
        cp_view_set_status(status, i, s);
}

/* Writes projection p of point i and returns its status. A result that does not fit its
 * output's type (beyond float's range, into a float32 view) is written as NaN with status
 * NONFINITE, never as an infinity (cp_view_fits); cpu_project_simd.c's store pass applies
 * the same rule. */
CP_INLINE cp_uint write_projection(const cp_project_job *job, size_t i, cp_projection p)
{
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

/* Whether the test hook CAMPROJ_TEST_CPU_GENERIC=1 asks for the generic loops only (the
 * tests compare). */
static bool generic_only(void)
{
    return cp_test_hook_on(CP_SETTING_TEST_CPU_GENERIC);
}

/* ---- projection: blocks through the vectorised loops ----
 * Every projection goes through cpu_project_simd.c (load, compute and store passes over
 * the shared formulas, vectorised whatever the layout), in blocks of 4096 points split
 * evenly over the team; CAMPROJ_TEST_CPU_GENERIC=1 forces the generic loop below, and
 * tests/test_points.c (every_layout_matches_the_generic_path) requires the same bytes and
 * counts from both. */
#define CP_PROJECT_BLOCK ((size_t)4096)

static void project_blocks(const camproj_context *ctx, const cp_project_job *job, cp_counts counts)
{
    size_t n = job->points.count, blocks = (n + CP_PROJECT_BLOCK - 1) / CP_PROJECT_BLOCK;
    const cp_simd_level level = cp_cpu_simd_level();
    size_t local[CAMPROJ_POINT_STATUS_COUNT] = {0};
#pragma omp parallel for num_threads(cp_cpu_team_size(ctx, n)) schedule(static)                    \
    reduction(+ : local[:CAMPROJ_POINT_STATUS_COUNT])
    for (size_t b = 0; b < blocks; b++) {
        size_t begin = b * CP_PROJECT_BLOCK;
        size_t end = begin + CP_PROJECT_BLOCK < n ? begin + CP_PROJECT_BLOCK : n;
        unsigned char st[CP_PROJECT_BLOCK];
        cp_cpu_project_block(job, level, begin, end, st);
        for (size_t i = 0; i < end - begin; i++)
            local[st[i]]++;
        if (job->status.data)
            for (size_t i = 0; i < end - begin; i++)
                cp_view_set_status(&job->status, begin + i, st[i]);
    }
    cp_cpu_add_counts(counts, local);
}

CP_INLINE cp_uint project_one(const void *opaque, size_t i)
{
    const cp_project_job *job = opaque;
    const cp_view *in = &job->points;
    cp_vec3 w = cp_v3(cp_view_get(in, i, 0), cp_view_get(in, i, 1), cp_view_get(in, i, 2));
    return write_projection(job, i, cp_project(job->camera, w));
}

/* Writes unprojection u of point i (NaN and NONFINITE where it does not fit the output)
 * and returns its status. */
CP_INLINE cp_uint write_unprojection(const cp_unproject_job *job, size_t i, cp_unprojection u)
{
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

/* Writes undistortion s of point i, as write_unprojection. */
CP_INLINE cp_uint write_undistortion(const cp_undistort_job *job, size_t i, cp_solve_out s)
{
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

CP_INLINE cp_uint unproject_one(const void *opaque, size_t i)
{
    const cp_unproject_job *job = opaque;
    cp_vec2 px = cp_v2(cp_view_get(&job->pixels, i, 0), cp_view_get(&job->pixels, i, 1));
    return write_unprojection(job, i,
                              cp_unproject(job->camera, px, cp_view_get(&job->depths, i, 0),
                                           job->max_iterations, job->tolerance));
}

CP_INLINE cp_uint undistort_one(const void *opaque, size_t i)
{
    const cp_undistort_job *job = opaque;
    cp_vec2 px = cp_v2(cp_view_get(&job->pixels, i, 0), cp_view_get(&job->pixels, i, 1));
    return write_undistortion(
        job, i,
        cp_undistort_pixel(job->camera, job->rectify, px, job->max_iterations, job->tolerance));
}

/* ---- undistortion and unprojection: blocks through the vectorised solver ----
 * Each block's pixels are read into arrays, solved together (cpu_solve_simd.c, the same
 * bits as cp_undistort) and finished point by point with the shared tails of
 * cp_undistort_pixel and cp_unproject. Blocks are handed out dynamically: the solver's
 * work varies along the input (many more steps near a fold). */
#define CP_SOLVE_BLOCK ((size_t)256)

typedef struct solved_block {
    double pu[CP_SOLVE_BLOCK], pv[CP_SOLVE_BLOCK], x[CP_SOLVE_BLOCK], y[CP_SOLVE_BLOCK];
    unsigned char status[CP_SOLVE_BLOCK];
} solved_block;

/* Pixels [begin, begin + n) of `pixels`, solved into `b`. */
CP_INLINE void solve_block(const cp_camera *c, cp_simd_level level, const cp_view *pixels,
                           size_t begin, size_t n, cp_uint max_iter, double tol, solved_block *b)
{
    for (size_t k = 0; k < n; k++) {
        b->pu[k] = cp_view_get(pixels, begin + k, 0);
        b->pv[k] = cp_view_get(pixels, begin + k, 1);
    }
    cp_cpu_undistort_block(c, level, n, b->pu, b->pv, max_iter, tol, b->x, b->y, b->status);
}

CP_INLINE cp_solve_out solution(const solved_block *b, size_t k)
{
    cp_solve_out s;
    s.p = cp_v2(b->x[k], b->y[k]);
    s.status = b->status[k];
    s.iterations = 0u;
    return s;
}

/* Writes point i from entry k of its solved block and returns its status. */
typedef cp_uint (*finish_fn)(const void *job, size_t i, const solved_block *b, size_t k);

/* The pixels solved block by block, each point finished by `finish` (a constant of each
 * caller, inlined). */
CP_INLINE void solve_blocks(const camproj_context *ctx, const cp_camera *camera,
                            const cp_view *pixels, cp_uint max_iter, double tol, const void *job,
                            finish_fn finish, cp_counts counts)
{
    const size_t n = pixels->count, blocks = (n + CP_SOLVE_BLOCK - 1) / CP_SOLVE_BLOCK;
    const cp_simd_level level = cp_cpu_simd_level();
    size_t local[CAMPROJ_POINT_STATUS_COUNT] = {0};
#pragma omp parallel for num_threads(cp_cpu_team_size(ctx, n)) schedule(dynamic, 4)                \
    reduction(+ : local[:CAMPROJ_POINT_STATUS_COUNT])
    for (size_t blk = 0; blk < blocks; blk++) {
        const size_t begin = blk * CP_SOLVE_BLOCK;
        const size_t m = n - begin < CP_SOLVE_BLOCK ? n - begin : CP_SOLVE_BLOCK;
        solved_block b;
        solve_block(camera, level, pixels, begin, m, max_iter, tol, &b);
        for (size_t k = 0; k < m; k++)
            local[finish(job, begin + k, &b, k)]++;
    }
    cp_cpu_add_counts(counts, local);
}

CP_INLINE cp_uint finish_undistortion(const void *opaque, size_t i, const solved_block *b, size_t k)
{
    const cp_undistort_job *job = opaque;
    return write_undistortion(job, i, cp_rectify_solution(job->rectify, solution(b, k)));
}

/* Every pixel was solved; cp_unproject_solved reads the answer only where cp_unproject
 * would have solved (finite input in front of the camera). */
CP_INLINE cp_uint finish_unprojection(const void *opaque, size_t i, const solved_block *b, size_t k)
{
    const cp_unproject_job *job = opaque;
    cp_vec2 px = cp_v2(b->pu[k], b->pv[k]);
    double depth = cp_view_get(&job->depths, i, 0);
    return write_unprojection(job, i, cp_unproject_solved(job->camera, px, depth, solution(b, k)));
}

camproj_status cp_cpu_project_points(camproj_context *ctx, const cp_project_job *job,
                                     cp_counts counts)
{
    if (!generic_only()) {
        project_blocks(ctx, job, counts);
        return CAMPROJ_OK;
    }
    for_each_point(ctx, job->points.count, false, job, project_one, counts);
    return CAMPROJ_OK;
}

camproj_status cp_cpu_unproject_pixels(camproj_context *ctx, const cp_unproject_job *job,
                                       cp_counts counts)
{
    if (!generic_only() && job->camera.model != CP_MODEL_AFFINE) {
        solve_blocks(ctx, &job->camera, &job->pixels, job->max_iterations, job->tolerance, job,
                     finish_unprojection, counts);
        return CAMPROJ_OK;
    }
    for_each_point(ctx, job->pixels.count, true, job, unproject_one, counts);
    return CAMPROJ_OK;
}

camproj_status cp_cpu_undistort_pixels(camproj_context *ctx, const cp_undistort_job *job,
                                       cp_counts counts)
{
    if (!generic_only()) {
        solve_blocks(ctx, &job->camera, &job->pixels, job->max_iterations, job->tolerance, job,
                     finish_undistortion, counts);
        return CAMPROJ_OK;
    }
    for_each_point(ctx, job->pixels.count, true, job, undistort_one, counts);
    return CAMPROJ_OK;
}
