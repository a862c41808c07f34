/* Internal: the CPU backend's bulk point loops (cpu_points.c) and what the CPU backend's
 * parallel loops share (team size, thread index, per-status totals). */
#ifndef CAMPROJ_CPU_POINTS_H
#define CAMPROJ_CPU_POINTS_H

#include <omp.h>

#include "api/context_internal.h"
#include "backend.h"

/* Below this many elements one thread is faster than waking a team. */
#define CP_PARALLEL_MIN ((size_t)8192)

static inline int cp_cpu_team_size(const camproj_context *ctx, size_t n)
{
    return cp_host_team(ctx, n, CP_PARALLEL_MIN);
}

/* The calling thread's index in its team, for per-thread scratch memory. */
static inline size_t cp_cpu_thread_index(void)
{
    return (size_t)omp_get_thread_num();
}

/* Adds a loop's per-status totals (an OpenMP reduction) to the job's counters. */
static inline void cp_cpu_add_counts(cp_counts counts, const size_t *local)
{
    for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++)
        counts[s] += local[s];
}

camproj_status cp_cpu_project_points(camproj_context *ctx, const cp_project_job *job,
                                     cp_counts counts);
camproj_status cp_cpu_unproject_pixels(camproj_context *ctx, const cp_unproject_job *job,
                                       cp_counts counts);
camproj_status cp_cpu_undistort_pixels(camproj_context *ctx, const cp_undistort_job *job,
                                       cp_counts counts);

#endif
