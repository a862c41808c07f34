#include <stdarg.h>
#include <stdio.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#define CAMPROJ_EXPERIMENTAL 1
#include "api/context_internal.h"
#include "camproj/experimental.h"
#include "core/error.h"

camproj_context_options camproj_context_options_default(void)
{
    camproj_context_options p;
    memset(&p, 0, sizeof p);
    p.backend = CAMPROJ_BACKEND_AUTO;
    p.log_level = CAMPROJ_LOG_DEFAULT;
    return p;
}

void cp_log(const camproj_context *ctx, camproj_log_level level, const char *fmt, ...)
{
    if (ctx == NULL || ctx->params.log_callback == NULL || level > ctx->params.log_level ||
        level <= CAMPROJ_LOG_NONE)
        return;
    char line[1024];
    va_list args;
    va_start(args, fmt);
    vsnprintf(line, sizeof line, fmt, args);
    va_end(args);
    ctx->params.log_callback(ctx->params.log_user_data, level, line);
}

camproj_status cp_report(const camproj_context *ctx, const char *function, camproj_status status)
{
    if (status != CAMPROJ_OK)
        cp_log(ctx, CAMPROJ_LOG_ERROR, "%s: %s (%s)", function, camproj_last_error_message(),
               camproj_status_string(status));
    return status;
}

camproj_status camproj_context_create(const camproj_context_options *params, camproj_context **out)
{
    CP_CHECK_NOT_NULL(out, "out");
    *out = NULL;
    camproj_context_options p = params ? *params : camproj_context_options_default();
    if (p.backend != CAMPROJ_BACKEND_AUTO && p.backend != CAMPROJ_BACKEND_CPU &&
        p.backend != CAMPROJ_BACKEND_VULKAN)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "params.backend %d is not a backend",
                        (int)p.backend);
    if (p.num_threads > 1024)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "params.num_threads %u exceeds 1024",
                        p.num_threads);
    if (p.log_level < CAMPROJ_LOG_DEFAULT || p.log_level > CAMPROJ_LOG_DEBUG)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "params.log_level %d is not a level",
                        (int)p.log_level);
    if (p.log_level == CAMPROJ_LOG_DEFAULT)
        p.log_level = CAMPROJ_LOG_WARN;
    camproj_context *ctx = calloc(1, sizeof *ctx);
    if (ctx == NULL)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate a context");
    ctx->params = p;
    /* Every backend has a host team: Vulkan contexts run the z-buffer resolve, colours,
     * visibility and Jacobians on the host too. */
    if (p.num_threads > 0) {
        ctx->num_threads = p.num_threads;
    } else {
        const int procs = omp_get_num_procs();
        ctx->num_threads = procs > 0 ? (unsigned)procs : 1u;
    }
    /* A creation that succeeds leaves the thread's message as it was, whatever the set-up
     * recovered from on the way (AUTO's fallback, an optional Vulkan feature). */
    cp_error_saved before;
    cp_error_save(&before);
    camproj_status s;
    if (p.backend == CAMPROJ_BACKEND_VULKAN) {
        s = cp_vulkan_backend_init(ctx);
    } else if (p.backend == CAMPROJ_BACKEND_AUTO) {
        /* Vulkan on a real GPU; a CPU implementation of Vulkan (lavapipe) is slower than
         * the native CPU path and computes in float, so the CPU backend serves then, as it
         * does without Vulkan. A device the caller hands over is used as it is. */
        s = cp_vulkan_backend_init(ctx);
        if (s == CAMPROJ_OK && ctx->device_type == CAMPROJ_DEVICE_VULKAN_CPU &&
            p.vulkan_import == NULL) {
            cp_log(ctx, CAMPROJ_LOG_INFO, "auto backend: %s is a CPU Vulkan device; using the CPU",
                   ctx->device_name);
            ctx->ops->destroy(ctx);
            s = cp_cpu_backend_init(ctx);
        } else if (s != CAMPROJ_OK) {
            cp_log(ctx, CAMPROJ_LOG_INFO, "auto backend: %s; using the CPU",
                   camproj_last_error_message());
            s = cp_cpu_backend_init(ctx);
        }
    } else {
        s = cp_cpu_backend_init(ctx);
    }
    if (s != CAMPROJ_OK) {
        cp_report(ctx, "camproj_context_create", s);
        free(ctx);
        return s;
    }
    cp_error_restore(&before);
    /* Read during creation only: the context must not keep the caller's pointers. */
    ctx->params.vulkan_device = NULL;
    ctx->params.vulkan_import = NULL;
    cp_log(ctx, CAMPROJ_LOG_INFO, "context: %s backend on %s", camproj_backend_name(ctx->backend),
           ctx->device_name);
    *out = ctx;
    return CAMPROJ_OK;
}

void cp_context_retain(camproj_context *ctx)
{
    atomic_fetch_add(&ctx->dependents, 1);
}

void cp_context_release(camproj_context *ctx)
{
    atomic_fetch_sub(&ctx->dependents, 1);
}

void camproj_context_destroy(camproj_context *ctx)
{
    if (ctx == NULL)
        return;
    size_t alive = atomic_load(&ctx->dependents);
    if (alive != 0) {
        /* Freeing the context now would leave those objects pointing at freed memory
         * (and, on Vulkan, at a destroyed device): a use-after-free later, far from its
         * cause. Stopping here, with the reason, is the documented outcome. */
        cp_log(ctx, CAMPROJ_LOG_ERROR,
               "camproj_context_destroy: %zu resident point sets or undistorters still use "
               "this context; destroy them first",
               alive);
        fprintf(stderr,
                "camproj: camproj_context_destroy: %zu resident point sets or undistorters "
                "still use this context; destroy them first (aborting)\n",
                alive);
        abort();
    }
    if (ctx->ops && ctx->ops->destroy)
        ctx->ops->destroy(ctx);
    free(ctx);
}

camproj_backend camproj_context_backend(const camproj_context *ctx)
{
    return ctx ? ctx->backend : CAMPROJ_BACKEND_AUTO;
}

const char *camproj_context_device_name(const camproj_context *ctx)
{
    return ctx ? ctx->device_name : "";
}

unsigned camproj_context_num_threads(const camproj_context *ctx)
{
    return ctx ? ctx->num_threads : 0;
}

static _Thread_local uint64_t last_kernel_time_ns;

void cp_set_last_kernel_time(uint64_t ns)
{
    last_kernel_time_ns = ns;
}

uint64_t camproj_last_kernel_time_ns(void)
{
    return last_kernel_time_ns;
}

camproj_status camproj_list_devices(camproj_device_desc *out, size_t capacity, size_t *count)
{
    CP_CHECK_NOT_NULL(count, "count");
    *count = 0;
    if (capacity > 0 && out == NULL)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "out is NULL but capacity is %zu",
                        capacity);
    cp_error_saved before;
    cp_error_save(&before);
    camproj_status s = cp_vulkan_list_devices(out, capacity, count);
    if (s == CAMPROJ_OK) /* unusable devices are described, not failures of this call */
        cp_error_restore(&before);
    return s;
}

camproj_status camproj_context_get_info(const camproj_context *ctx, camproj_context_info *info)
{
    CP_CHECK_NOT_NULL(ctx, "ctx");
    CP_CHECK_NOT_NULL(info, "info");
    memset(info, 0, sizeof *info);
    info->backend = ctx->backend;
    info->device_type = ctx->device_type;
    info->device_name = ctx->device_name;
    info->num_threads = ctx->num_threads;
    if (ctx->ops->fill_info)
        ctx->ops->fill_info(ctx, info);
    return CAMPROJ_OK;
}
