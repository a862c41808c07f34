/* Internal: the instruction-set levels of the host's vectorised loops, and the one way a
 * loop is built at each of them and chosen at run time.
 *
 * The library is built for the x86-64 baseline and carries x86-64-v2, -v3 and -v4 variants
 * of its hot loops: the CPU backend's projection, solver, maps and remap, and the host
 * layer's passes (the z-buffer's keys, depth to cloud, visibility, colour maps). Most are
 * scalar code the compiler vectorises; even where it does not, the baseline rounds (floor)
 * and converts doubles to unsigned integers with sequences of instructions or library calls
 * where v2 and v3 have one instruction each. Every level gives the same bytes (no
 * contraction: -ffp-contract=off); decision record 0004 has the measurements. */
#ifndef CAMPROJ_HOST_SIMD_H
#define CAMPROJ_HOST_SIMD_H

typedef enum cp_simd_level {
    CP_SIMD_BASELINE = 0, /* SSE2 on x86-64; the compiler's baseline elsewhere */
    CP_SIMD_SSE42 = 1,    /* the x86-64-v2 level: SSE3, SSSE3, SSE4.1, SSE4.2, POPCNT */
    CP_SIMD_AVX2 = 2,     /* the x86-64-v3 level: AVX2, FMA, BMI2 */
    CP_SIMD_AVX512 = 3,   /* the x86-64-v4 level: AVX-512 F, BW, DQ, VL, CD */
} cp_simd_level;

/* The widest level this CPU has, lowered to the one CAMPROJ_CPU_SIMD names ("baseline",
 * "sse4.2", "avx2" or "avx512"; a level the CPU lacks is never chosen). The variable is a
 * user setting (docs/architecture.md, "Environment"), read on every call, as every setting
 * is (core/settings.h). */
cp_simd_level cp_cpu_simd_level(void);

/* "baseline", "sse4.2", "avx2" or "avx512". */
const char *cp_cpu_simd_name(cp_simd_level level);

/* The one way a function is built at every level: CP_SIMD_EACH_LEVEL(X, name, ...) expands
 * X(suffix, attributes, name, ...) once per level this compiler and target build, X
 * defining `name##_##suffix` with `attributes` (the level's target) in front:
 * X(baseline, , ...) everywhere, X(x86_64_v2 | x86_64_v3 | x86_64_v4, ...) on x86-64.
 * CP_SIMD_PICK(name, level) is the variant to run at `level`. */
#if defined(__x86_64__) && defined(__GNUC__)
#define CP_SIMD_EACH_LEVEL(X, ...)                                                                 \
    X(baseline, , __VA_ARGS__)                                                                     \
    X(x86_64_v2, __attribute__((target("arch=x86-64-v2"))), __VA_ARGS__)                          \
    X(x86_64_v3, __attribute__((target("arch=x86-64-v3"))), __VA_ARGS__)                          \
    X(x86_64_v4, __attribute__((target("arch=x86-64-v4"))), __VA_ARGS__)
#define CP_SIMD_PICK(name, level)                                                                  \
    ((level) >= CP_SIMD_AVX512  ? name##_x86_64_v4                                                 \
     : (level) == CP_SIMD_AVX2  ? name##_x86_64_v3                                                 \
     : (level) == CP_SIMD_SSE42 ? name##_x86_64_v2                                                 \
                                : name##_baseline)
#else
#define CP_SIMD_EACH_LEVEL(X, ...) X(baseline, , __VA_ARGS__)
#define CP_SIMD_PICK(name, level) ((void)(level), name##_baseline)
#endif

/* The common case: `static void name_##suffix params { body args; }` at each level, where
 * `body` is an always_inline function holding the loop, and name_for(level) returning the
 * variant to run. */
#define CP_SIMD_BODY_VARIANT(suffix, attributes, name, body, params, args)                       \
    attributes static void name##_##suffix params { body args; }
#define CP_SIMD_VARIANTS(name, body, params, args)                                                 \
    CP_SIMD_EACH_LEVEL(CP_SIMD_BODY_VARIANT, name, body, params, args)                             \
    static void (*name##_for(cp_simd_level level)) params { return CP_SIMD_PICK(name, level); }

#endif
