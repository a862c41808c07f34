/* Internal: the one shape of a host pass on the context's threads: n items split evenly,
 * thread t of nt taking [n t / nt, n (t + 1) / nt), and the statuses each thread counted
 * summed (cp_count_statuses counts a share fast). The team comes from cp_host_team
 * (api/context_internal.h), never 0. */
#ifndef CAMPROJ_HOST_TEAM_H
#define CAMPROJ_HOST_TEAM_H

#include <stddef.h>

#include "camproj/status.h"

/* One thread's share: items [k0, k1) of `pass`, its statuses added to `local` (a table of
 * CAMPROJ_POINT_STATUS_COUNT counts, zeroed per thread). */
typedef void (*cp_host_range_fn)(const void *pass, size_t k0, size_t k1, size_t *local);

/* Runs `range` over n items on `team` threads and adds their counts to `counts`. */
void cp_host_run(int team, size_t n, cp_host_range_fn range, const void *pass,
                 size_t counts[CAMPROJ_POINT_STATUS_COUNT]);

/* Adds the statuses of st[0, m) to counts. An increment of the table per point would wait
 * on the one before, and a branch on the status mispredicts where statuses mix, so OK and
 * `common` (the other status the caller expects most of) are sums the compiler vectorises,
 * and a block that holds others is counted into four tables in turn, without branches. */
static inline __attribute__((always_inline)) void
cp_count_statuses(const unsigned char *st, size_t m, unsigned common,
                  size_t counts[CAMPROJ_POINT_STATUS_COUNT])
{
    size_t ok = 0, expected = 0;
    for (size_t j = 0; j < m; j++) {
        ok += st[j] == CAMPROJ_POINT_OK;
        expected += st[j] == common;
    }
    if (ok + expected == m) {
        counts[CAMPROJ_POINT_OK] += ok;
        counts[common] += expected;
        return;
    }
    size_t tables[4][CAMPROJ_POINT_STATUS_COUNT] = {{0}};
    for (size_t j = 0; j < m; j++)
        tables[j & 3][st[j]]++;
    for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++)
        counts[s] += tables[0][s] + tables[1][s] + tables[2][s] + tables[3][s];
}

#endif
