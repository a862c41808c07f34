/* Undistortion maps on the CPU backend: one independent point per pixel, like projection. */
#include "api/context_internal.h"
#include "cpu/cpu_points.h"

camproj_status cp_cpu_undistort_map(camproj_context *ctx, const cp_map_job *job, cp_counts counts)
{
    const size_t w = job->width, n = (size_t)job->width * job->height;
    const cp_camera cam = job->camera;
    const cp_rectify ideal = job->ideal;
    const cp_view xy = job->xy, x = job->x, y = job->y, status = job->status;
    size_t local[CAMPROJ_POINT_STATUS_COUNT] = {0};
#pragma omp parallel for num_threads(cp_cpu_team_size(ctx, n)) schedule(static)                                   \
    reduction(+ : local[:CAMPROJ_POINT_STATUS_COUNT])
    for (size_t i = 0; i < n; i++) {
        cp_projection p = cp_map_source(cam, ideal, (double)(i % w), (double)(i / w));
        if (xy.data) {
            cp_view_set(&xy, i, 0, p.u);
            cp_view_set(&xy, i, 1, p.v);
        } else {
            cp_view_set(&x, i, 0, p.u);
            cp_view_set(&y, i, 0, p.v);
        }
        if (status.data)
            cp_view_set_status(&status, i, p.status);
        local[p.status]++;
    }
    cp_cpu_add_counts(counts, local);
    return CAMPROJ_OK;
}
