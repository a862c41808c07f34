/* Internal: which instruction set the CPU backend's vectorised loops run with, chosen at run
 * time (the library is built for the x86-64 baseline and carries SSE4.2, AVX2 and AVX-512
 * variants of those loops). */
#ifndef CAMPROJ_CPU_SIMD_H
#define CAMPROJ_CPU_SIMD_H

typedef enum cp_simd_level {
    CP_SIMD_BASELINE = 0, /* SSE2 on x86-64; the compiler's baseline elsewhere */
    CP_SIMD_SSE42 = 1,    /* the x86-64-v2 level: SSE3, SSSE3, SSE4.1, SSE4.2, POPCNT */
    CP_SIMD_AVX2 = 2,     /* the x86-64-v3 level: AVX2, FMA, BMI2 */
    CP_SIMD_AVX512 = 3,   /* the x86-64-v4 level: AVX-512 F, BW, DQ, VL, CD */
} cp_simd_level;

/* The widest level this CPU has, lowered to the one CAMPROJ_CPU_SIMD names ("baseline",
 * "sse4.2", "avx2" or "avx512"; a level the CPU lacks is never chosen), for tests and for
 * users who hit a problem with a wider one. */
cp_simd_level cp_cpu_simd_level(void);

/* "baseline", "sse4.2", "avx2" or "avx512". */
const char *cp_cpu_simd_name(cp_simd_level level);

#endif
