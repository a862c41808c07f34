/* Internal: every environment variable the library reads, in one list.
 *
 * User settings are read in every build and documented for users (docs/architecture.md,
 * "Environment"). Test hooks force paths the tests compare or faults they inject; they are
 * compiled in only with -DCAMPROJ_TEST_HOOKS=ON (tools/run-tests.sh and CI set it), so a
 * library built for shipping reads none of them and cp_test_hook() is a constant NULL the
 * compiler removes with the code behind it.
 *
 *   X(id, variable, kind, values)
 */
#ifndef CAMPROJ_CORE_SETTINGS_H
#define CAMPROJ_CORE_SETTINGS_H

#include <stdbool.h>

#define CP_SETTINGS(X)                                                                             \
    X(CPU_SIMD, "CAMPROJ_CPU_SIMD", USER, "baseline | sse4.2 | avx2: lowers the SIMD level")      \
    X(PIPELINE_CACHE, "CAMPROJ_PIPELINE_CACHE", USER, "a folder, or 0 / off")                     \
    X(VULKAN_BATCH, "CAMPROJ_VULKAN_BATCH", USER, "kernel=N,...: items per invocation")           \
    X(VULKAN_DEPTH_RAYS, "CAMPROJ_VULKAN_DEPTH_RAYS", USER, "device | host")                      \
    X(VULKAN_DEVICE, "CAMPROJ_VULKAN_DEVICE", USER, "an index or part of a device name")          \
    X(VULKAN_LOADER, "CAMPROJ_VULKAN_LOADER", USER, "the Vulkan loader library to open")          \
    X(VULKAN_LOCAL_SIZE, "CAMPROJ_VULKAN_LOCAL_SIZE", USER, "kernel=N,...: workgroup widths")     \
    X(VULKAN_REMAP, "CAMPROJ_VULKAN_REMAP", USER, "buffer | image: the remap's source")           \
    X(VULKAN_VALIDATION, "CAMPROJ_VULKAN_VALIDATION", USER, "1: the validation layer")            \
    X(TEST_CPU_GENERIC, "CAMPROJ_TEST_CPU_GENERIC", TEST, "1: the CPU's generic loops only")      \
    X(TEST_CPU_SCALAR_ROWS, "CAMPROJ_TEST_CPU_SCALAR_ROWS", TEST, "1: remap without SIMD rows")   \
    X(TEST_VULKAN_FAULT, "CAMPROJ_TEST_VULKAN_FAULT", TEST, "alloc | lost | unmapped")            \
    X(TEST_VULKAN_NO_INT64_ATOMICS, "CAMPROJ_TEST_VULKAN_NO_INT64_ATOMICS", TEST,                 \
      "1: the two-pass z-buffer")                                                                  \
    X(TEST_VULKAN_TILE_BYTES, "CAMPROJ_TEST_VULKAN_TILE_BYTES", TEST, "N: a smaller remap tile")  \
    X(TEST_VULKAN_ZBUFFER_ROWS, "CAMPROJ_TEST_VULKAN_ZBUFFER_ROWS", TEST,                         \
      "N: fewer rows per z-buffer band")

typedef enum cp_setting_id {
#define CP_SETTING_ID(id, variable, kind, values) CP_SETTING_##id,
    CP_SETTINGS(CP_SETTING_ID)
#undef CP_SETTING_ID
        CP_SETTING_COUNT
} cp_setting_id;

/* The value of a user setting, or NULL when it is unset or empty. Read on every call: a
 * getenv is cheap beside any call that asks. */
const char *cp_setting(cp_setting_id id);

/* Whether a user setting is a flag that is on: set, not empty and not "0". */
bool cp_setting_on(cp_setting_id id);

/* The value of a test hook, or NULL: always NULL without CAMPROJ_TEST_HOOKS. */
#ifdef CAMPROJ_TEST_HOOKS
const char *cp_test_hook(cp_setting_id id);
#else
static inline const char *cp_test_hook(cp_setting_id id)
{
    (void)id;
    return (const char *)0;
}
#endif

/* Whether a test hook is a flag that is on (see cp_setting_on). */
static inline bool cp_test_hook_on(cp_setting_id id)
{
    const char *v = cp_test_hook(id);
    return v && v[0] != '\0' && !(v[0] == '0' && v[1] == '\0');
}

#endif
