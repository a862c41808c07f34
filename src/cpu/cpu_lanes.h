/* Internal: selects for the CPU backend's vectorised loops (cpu_project_simd.c,
 * cpu_solve_simd.c, cpu_map_rows.c), as bit masks on 64-bit lanes.
 *
 * Written as `flag ? a : b`, GCC 12 turns a select whose one side is the array element it
 * replaces (x[l] = accept ? xn : x[l]) or a constant into a conditional store; a
 * vectorised conditional store needs AVX's masked stores, so below AVX2 such loops stayed
 * scalar, at 0.4-0.8x a plain scalar loop. A mask select has no store to sink. The flags
 * are 64-bit (0 or 1), the lanes' width, so that no mask needs converting between widths
 * either (SSE2 has no 64-bit compare). The same values as the ?: they replace. */
#ifndef CAMPROJ_CPU_LANES_H
#define CAMPROJ_CPU_LANES_H

#include <math.h>
#include <stdint.h>
#include <string.h>

typedef int64_t cp_flag;

static inline __attribute__((always_inline)) int64_t cp_pick(cp_flag keep, int64_t a, int64_t b)
{
    const int64_t mask = -keep;
    return (a & mask) | (b & ~mask);
}

static inline __attribute__((always_inline)) double cp_pick_double(cp_flag keep, double a, double b)
{
    int64_t ia, ib;
    memcpy(&ia, &a, sizeof ia);
    memcpy(&ib, &b, sizeof ib);
    ia = cp_pick(keep, ia, ib);
    memcpy(&a, &ia, sizeof a);
    return a;
}

/* keep ? x : NAN, with NAN's bits. */
static inline __attribute__((always_inline)) double cp_keep_or_nan(cp_flag keep, double x)
{
    return cp_pick_double(keep, x, (double)NAN);
}

#endif
