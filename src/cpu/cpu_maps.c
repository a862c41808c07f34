/* Undistortion maps on the CPU backend: rows in parallel, each through cp_cpu_map_row. */
#include <stdlib.h>

#include "core/error.h"
#include "cpu/cpu_maps.h"
#include "cpu/cpu_points.h"

camproj_status cp_cpu_undistort_map(camproj_context *ctx, const cp_map_job *job, cp_counts counts)
{
    const size_t w = job->width, h = job->height;
    const cp_camera cam = job->camera;
    const cp_rectify ideal = job->ideal;
    const bool interleaved = job->xy.data != NULL;
    float *xs = (float *)(void *)(interleaved ? job->xy.data : job->x.data);
    float *ys = interleaved ? xs + 1 : (float *)(void *)job->y.data;
    const size_t step = interleaved ? 2 : 1;
    unsigned char *status = job->status.data;
    const int team = cp_cpu_team_size(ctx, w * h);
    const cp_simd_level level = cp_cpu_simd_level();
    /* Rows without a status output count theirs in a scratch row per thread. */
    unsigned char *scratch = NULL;
    if (status == NULL) {
        scratch = malloc(w * (size_t)team);
        if (scratch == NULL)
            return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate %zu bytes of scratch",
                            w * (size_t)team);
    }
    size_t local[CAMPROJ_POINT_STATUS_COUNT] = {0};
#pragma omp parallel for num_threads(team) schedule(static) reduction(+ : local[:CAMPROJ_POINT_STATUS_COUNT])
    for (size_t v = 0; v < h; v++) {
        size_t first = v * w;
        unsigned char *st = status ? status + first : scratch + w * (size_t)cp_cpu_thread_index();
        size_t not_ok = cp_cpu_map_row(&cam, &ideal, level, (uint32_t)v, 0, w, xs + first * step,
                                       ys + first * step, step, st);
        if (not_ok != 0)
            for (size_t i = 0; i < w; i++)
                local[st[i]]++;
        else
            local[CAMPROJ_POINT_OK] += w;
    }
    free(scratch);
    cp_cpu_add_counts(counts, local);
    return CAMPROJ_OK;
}
