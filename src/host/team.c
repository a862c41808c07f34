/* The host passes' team (team.h). */
#include "host/team.h"

#include <omp.h>

void cp_host_run(int team, size_t n, cp_host_range_fn range, const void *pass,
                 size_t counts[CAMPROJ_POINT_STATUS_COUNT])
{
    size_t local[CAMPROJ_POINT_STATUS_COUNT] = {0};
#pragma omp parallel num_threads(team) reduction(+ : local[:CAMPROJ_POINT_STATUS_COUNT])
    {
        const size_t t = (size_t)omp_get_thread_num(), nt = (size_t)omp_get_num_threads();
        range(pass, n * t / nt, n * (t + 1) / nt, local);
    }
    for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++)
        counts[s] += local[s];
}
