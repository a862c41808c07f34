/* Internal: the API layer's own loops over points and pixels (the z-buffer's keys, depth to
 * cloud, visibility, colour maps) compiled at the SIMD levels the CPU backend dispatches
 * to (cpu/cpu_simd.h), and chosen at run time the same way. Most are scalar code, but the
 * x86-64 baseline rounds (floor) and converts doubles to unsigned integers with sequences
 * of instructions, or library calls, where x86-64-v2 and v3 have one instruction each:
 * 10M random reads at projected pixels took 125 ms at the baseline and 23 ms at v3. The
 * results are the same bytes at every level (no contraction: -ffp-contract=off). */
#ifndef CAMPROJ_API_HOST_VARIANTS_H
#define CAMPROJ_API_HOST_VARIANTS_H

#include "cpu/cpu_simd.h"

/* Defines name_baseline and name_x86_64_v2, _v3 and _v4, each `body args` compiled for its
 * level (`body` must be always_inline), and name_for(level) returning the one to run. The
 * loops the compiler vectorises gain from AVX-512 too: depth to cloud in the world frame
 * took 2.3 ms a 1080p frame at v3 and 1.35 ms at v4 (docs/benchmarks.md, "Issue 13"). */
#if defined(__x86_64__) && defined(__GNUC__)
#define CP_HOST_VARIANTS(name, body, params, args)                                                 \
    static void name##_baseline params { body args; }                                              \
    __attribute__((target("arch=x86-64-v2"))) static void name##_x86_64_v2 params { body args; }   \
    __attribute__((target("arch=x86-64-v3"))) static void name##_x86_64_v3 params { body args; }   \
    __attribute__((target("arch=x86-64-v4"))) static void name##_x86_64_v4 params { body args; }   \
    static void (*name##_for(cp_simd_level level)) params                                          \
    {                                                                                              \
        return level >= CP_SIMD_AVX512  ? name##_x86_64_v4                                         \
               : level == CP_SIMD_AVX2  ? name##_x86_64_v3                                         \
               : level == CP_SIMD_SSE42 ? name##_x86_64_v2                                         \
                                        : name##_baseline;                                         \
    }
#else
#define CP_HOST_VARIANTS(name, body, params, args)                                                 \
    static void name##_baseline params { body args; }                                              \
    static void (*name##_for(cp_simd_level level)) params                                          \
    {                                                                                              \
        (void)level;                                                                               \
        return name##_baseline;                                                                    \
    }
#endif

#endif
