/* The Vulkan backend: set-up, the ops table, context info and teardown. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/error.h"
#include "core/settings.h"
#include "vk/vk_internal.h"
#include "vk/vk_points.h"

static void vk_destroy(camproj_context *ctx);
static void vk_fill_info(const camproj_context *ctx, camproj_context_info *info);

static const cp_backend_ops vulkan_ops = {
    .project_points = cp_vk_project_points,
    .unproject_pixels = cp_vk_unproject_pixels,
    .undistort_pixels = cp_vk_undistort_pixels,
    .undistort_map = cp_vk_undistort_map,
    .remap = cp_vk_remap,
    .undistorter_create = cp_vk_undistorter_create,
    .undistorter_destroy = cp_vk_undistorter_destroy,
    .resident_create = cp_vk_resident_create,
    .resident_destroy = cp_vk_resident_destroy,
    .project_resident = cp_vk_project_resident,
    .render_depth = cp_vk_render_depth,
    .depth_to_points = cp_vk_depth_to_points,
    .fill_info = vk_fill_info,
    .destroy = vk_destroy,
};

/* Depth rays in device memory (camproj_depth_rays_create) save each frame the rays' host
 * read where the device has memory and arithmetic of its own. On a CPU device (lavapipe)
 * its memory is the host's, so the packed depths and the points cross it twice more and a
 * 1080p frame took 42-45 ms against 4.5-7 ms multiplied on the host (decision record
 * 0006): there the rays stay on the host. CAMPROJ_VULKAN_DEPTH_RAYS=device or =host
 * overrides the choice (for tests of the kernel, and comparisons). */
static bool rays_on_device(const cp_vk *vk)
{
    const char *env = cp_setting(CP_SETTING_VULKAN_DEPTH_RAYS);
    if (env && strcmp(env, "device") == 0)
        return true;
    if (env && strcmp(env, "host") == 0)
        return false;
    return vk->props.deviceType != VK_PHYSICAL_DEVICE_TYPE_CPU;
}

static void teardown(cp_vk *vk)
{
    /* First: the warm-up thread uses the device and the pipeline lists. */
    cp_vk_pipelines_finish_warm(vk);
    /* The device's functions exist only once it was fully adopted or created. */
    if (vk->device && vk->fn.vkDeviceWaitIdle) {
        /* Calls are synchronous, so nothing is in flight unless a call failed midway. */
        vk->fn.vkDeviceWaitIdle(vk->device);
        cp_vk_depth_cache_destroy(vk);
        cp_vk_streams_destroy(vk);
        cp_vk_buffer_destroy(vk, &vk->dummy);
        cp_vk_pipelines_destroy(vk);
    }
    cp_vk_device_destroy(vk);
    pthread_mutex_destroy(&vk->queue_mutex);
    pthread_mutex_destroy(&vk->stream_mutex);
    pthread_mutex_destroy(&vk->pipeline_mutex);
    pthread_cond_destroy(&vk->pipeline_ready);
    free(vk);
}

static camproj_status setup(camproj_context *ctx, cp_vk *vk)
{
    const camproj_vulkan_import *im = ctx->params.vulkan_import;
    if (im)
        CP_TRY(cp_vk_device_import(vk, im));
    else
        CP_TRY(cp_vk_device_create(vk, &ctx->params));
    CP_TRY(cp_vk_pipelines_create(vk, im ? im->pipeline_cache : VK_NULL_HANDLE,
                                   ctx->params.vulkan_compile_on_create != 0));
    CP_TRY(cp_vk_buffer_create(vk, 16, CP_VK_MEMORY_DEVICE, &vk->dummy));
    ctx->device_type = cp_vk_device_type(vk->props.deviceType);
    snprintf(ctx->device_name, sizeof ctx->device_name, "%s", vk->props.deviceName);
    cp_log(ctx, CAMPROJ_LOG_INFO,
           "vulkan: %s (API %u.%u.%u), subgroup %u, storage range %u bytes, host import %s, "
           "validation %s",
           vk->props.deviceName, VK_API_VERSION_MAJOR(vk->api_version),
           VK_API_VERSION_MINOR(vk->api_version), VK_API_VERSION_PATCH(vk->api_version),
           vk->subgroup_size, vk->props.limits.maxStorageBufferRange,
           vk->host_import ? "yes" : "no", vk->validation ? "on" : "off");
    return CAMPROJ_OK;
}

camproj_status cp_vulkan_backend_init(camproj_context *ctx)
{
    cp_vk *vk = calloc(1, sizeof *vk);
    if (vk == NULL)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate the Vulkan backend");
    vk->ctx = ctx;
    atomic_init(&vk->validation_errors, 0);
    atomic_init(&vk->lost, false);
    atomic_init(&vk->warm_cancel, false);
    pthread_mutex_init(&vk->queue_mutex, NULL);
    pthread_mutex_init(&vk->stream_mutex, NULL);
    pthread_mutex_init(&vk->pipeline_mutex, NULL);
    pthread_cond_init(&vk->pipeline_ready, NULL);
    camproj_status s = setup(ctx, vk);
    if (s != CAMPROJ_OK) {
        teardown(vk);
        return s;
    }
    const char *fault = cp_test_hook(CP_SETTING_TEST_VULKAN_FAULT);
    if (fault && strcmp(fault, "alloc") == 0)
        vk->fault = CP_VK_FAULT_ALLOC;
    else if (fault && strcmp(fault, "lost") == 0)
        vk->fault = CP_VK_FAULT_LOST;
    else if (fault && strcmp(fault, "unmapped") == 0)
        vk->fault = CP_VK_FAULT_UNMAPPED;
    ctx->backend_data = vk;
    ctx->backend = CAMPROJ_BACKEND_VULKAN;
    vk->ops = vulkan_ops;
    if (!rays_on_device(vk))
        vk->ops.depth_to_points = NULL;
    ctx->ops = &vk->ops;
    return CAMPROJ_OK;
}

static void vk_destroy(camproj_context *ctx)
{
    teardown(cp_vk_of(ctx));
    ctx->backend_data = NULL;
}

static void vk_fill_info(const camproj_context *ctx, camproj_context_info *info)
{
    const cp_vk *vk = cp_vk_of(ctx);
    info->vulkan_api_version = vk->api_version;
    info->vendor_id = vk->props.vendorID;
    info->device_id = vk->props.deviceID;
    info->subgroup_size = vk->subgroup_size;
    info->max_storage_buffer_range = vk->props.limits.maxStorageBufferRange;
    info->host_memory_import = vk->host_import;
    info->depth_atomics_64 = vk->int64_atomics;
    info->validation_enabled = vk->validation;
    info->imported = !vk->owns_device;
    info->validation_errors = atomic_load(&((cp_vk *)vk)->validation_errors);
}

camproj_status camproj_context_get_vulkan_handles(const camproj_context *ctx,
                                              camproj_vulkan_handles *out)
{
    CP_CHECK_NOT_NULL(ctx, "ctx");
    CP_CHECK_NOT_NULL(out, "out");
    memset(out, 0, sizeof *out);
    if (ctx->backend != CAMPROJ_BACKEND_VULKAN)
        return cp_error(CAMPROJ_ERROR_UNSUPPORTED, "the context uses the %s backend",
                        camproj_backend_name(ctx->backend));
    const cp_vk *vk = cp_vk_of(ctx);
    out->get_instance_proc_addr = vk->fn.vkGetInstanceProcAddr;
    out->instance = vk->instance;
    out->physical_device = vk->physical_device;
    out->device = vk->device;
    out->queue = vk->queue;
    out->queue_family = vk->queue_family;
    return CAMPROJ_OK;
}
