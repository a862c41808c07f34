/* Built when the Vulkan backend is not: the API still links and answers "unsupported"
 * (libplacebo's src/vulkan/stubs.c does the same). It needs no Vulkan headers, so a build
 * without the backend needs none either: camproj/vulkan.h's one entry point is declared
 * here with its struct left incomplete, and its output is never written. */
#include "backend.h"
#include "core/error.h"

struct camproj_vulkan_handles;
CAMPROJ_API camproj_status camproj_context_get_vulkan_handles(const camproj_context *ctx,
                                                          struct camproj_vulkan_handles *out);

#define CP_NO_VULKAN "camproj was built without the Vulkan backend (-DCAMPROJ_VULKAN=OFF)"

camproj_status cp_vulkan_backend_init(camproj_context *ctx)
{
    (void)ctx;
    return cp_error(CAMPROJ_ERROR_UNSUPPORTED, CP_NO_VULKAN);
}

/* Bad arguments are refused as the real backend refuses them; only then "unsupported". */
camproj_status camproj_context_get_vulkan_handles(const camproj_context *ctx,
                                              struct camproj_vulkan_handles *out)
{
    CP_CHECK_NOT_NULL(ctx, "ctx");
    CP_CHECK_NOT_NULL(out, "out");
    return cp_error(CAMPROJ_ERROR_UNSUPPORTED, CP_NO_VULKAN);
}

camproj_status cp_vulkan_list_devices(camproj_device_desc *out, size_t capacity, size_t *count)
{
    (void)out;
    (void)capacity;
    (void)count;
    return cp_error(CAMPROJ_ERROR_UNSUPPORTED, CP_NO_VULKAN);
}
