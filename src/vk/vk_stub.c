/* Built when the Vulkan backend is not: the API still links and answers "unsupported"
 * (libplacebo's src/vulkan/stubs.c does the same). */
#include <string.h>

#include "backend.h"
#include "camproj/vulkan.h"
#include "core/error.h"

camproj_status cp_vulkan_backend_init(camproj_context *ctx)
{
    (void)ctx;
    return cp_error(CAMPROJ_ERROR_UNSUPPORTED, "camproj was built without the Vulkan backend");
}

camproj_status camproj_context_vulkan_handles(const camproj_context *ctx,
                                              camproj_vulkan_handles *out)
{
    (void)ctx;
    if (out)
        memset(out, 0, sizeof *out);
    return cp_error(CAMPROJ_ERROR_UNSUPPORTED, "camproj was built without the Vulkan backend");
}

camproj_status camproj_list_devices(camproj_device_desc *out, size_t capacity, size_t *count)
{
    (void)out;
    (void)capacity;
    if (count)
        *count = 0;
    return cp_error(CAMPROJ_ERROR_UNSUPPORTED, "camproj was built without the Vulkan backend");
}
