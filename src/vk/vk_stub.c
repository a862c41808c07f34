/* Built when the Vulkan backend is not: the API still links and answers "unsupported"
 * (libplacebo's src/vulkan/stubs.c does the same). */
#include "backend.h"
#include "core/error.h"

camproj_status cp_vulkan_backend_init(camproj_context *ctx)
{
    (void)ctx;
    return cp_error(CAMPROJ_ERROR_UNSUPPORTED, "camproj was built without the Vulkan backend");
}
