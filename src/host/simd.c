/* The run-time choice of the host loops' instruction set (simd.h). A plain function
 * rather than target_clones: an ifunc resolver runs before the sanitizers' runtimes are set
 * up (ThreadSanitizer crashed in it). Asking the CPU is cheap and the answer constant, so
 * every call may ask: no shared state, nothing to initialise. */
#include "host/simd.h"

#include <string.h>

#include "core/settings.h"

static cp_simd_level cpu_level(void)
{
#if defined(__x86_64__) && defined(__GNUC__)
    __builtin_cpu_init();
    /* The feature sets of the x86-64-v4 and -v3 levels (their AVX-512 and AVX2 parts). */
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
        __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") &&
        __builtin_cpu_supports("avx512cd"))
        return CP_SIMD_AVX512;
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
        __builtin_cpu_supports("bmi2"))
        return CP_SIMD_AVX2;
    if (__builtin_cpu_supports("sse4.2") && __builtin_cpu_supports("sse4.1") &&
        __builtin_cpu_supports("ssse3") && __builtin_cpu_supports("sse3") &&
        __builtin_cpu_supports("popcnt"))
        return CP_SIMD_SSE42;
#endif
    return CP_SIMD_BASELINE;
}

cp_simd_level cp_cpu_simd_level(void)
{
    cp_simd_level level = cpu_level();
    const char *forced = cp_setting(CP_SETTING_CPU_SIMD);
    if (forced && strcmp(forced, "baseline") == 0)
        return CP_SIMD_BASELINE;
    if (forced && strcmp(forced, "sse4.2") == 0 && level > CP_SIMD_SSE42)
        return CP_SIMD_SSE42;
    if (forced && strcmp(forced, "avx2") == 0 && level > CP_SIMD_AVX2)
        return CP_SIMD_AVX2;
    return level;
}

const char *cp_cpu_simd_name(cp_simd_level level)
{
    switch (level) {
    case CP_SIMD_AVX512: return "avx512";
    case CP_SIMD_AVX2: return "avx2";
    case CP_SIMD_SSE42: return "sse4.2";
    default: return "baseline";
    }
}
