/* Points kept in device memory: packed float32 xyz, in segments that each fit one
 * storage-buffer binding, so projecting them needs no transfer at all. */
#include <stdlib.h>
#include <string.h>

#include "core/error.h"
#include "vk/vk_dispatch.h"
#include "vk/vk_points.h"

static void pack_points(const cp_view *in, size_t first, size_t m, float *dst)
{
    for (size_t i = 0; i < m; i++)
        for (unsigned c = 0; c < 3; c++)
            dst[3 * i + c] = cp_float_saturated(cp_view_get(in, first + i, c));
}

/* Device-local memory the host cannot map gets its data through a staging copy. */
static camproj_status upload_segment(cp_vk *vk, const cp_view *in, size_t first, size_t m,
                                     cp_vk_buffer *seg)
{
    if (seg->mapped) {
        pack_points(in, first, m, seg->mapped);
        return CAMPROJ_OK;
    }
    cp_vk_stream *stream;
    CP_TRY(cp_vk_stream_acquire(vk, &stream));
    cp_vk_slot *slot = &stream->slots[0];
    VkDeviceSize bytes = (VkDeviceSize)m * 3 * sizeof(float);
    camproj_status s = cp_vk_buffer_reserve(vk, &slot->staging[0], bytes, CP_VK_MEMORY_UPLOAD);
    if (s == CAMPROJ_OK) {
        pack_points(in, first, m, slot->staging[0].mapped);
        VkCommandBufferBeginInfo begin = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
                                          .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT};
        vk->fn.vkBeginCommandBuffer(slot->cmd, &begin);
        VkBufferCopy region = {0, 0, bytes};
        vk->fn.vkCmdCopyBuffer(slot->cmd, slot->staging[0].buffer, seg->buffer, 1, &region);
        /* Later kernels on this queue read the copy. */
        VkMemoryBarrier done = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER,
                                .srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
                                .dstAccessMask = VK_ACCESS_SHADER_READ_BIT};
        vk->fn.vkCmdPipelineBarrier(slot->cmd, VK_PIPELINE_STAGE_TRANSFER_BIT,
                                    VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &done, 0, NULL, 0,
                                    NULL);
        VkResult r = vk->fn.vkEndCommandBuffer(slot->cmd);
        s = r == VK_SUCCESS ? cp_vk_submit(vk, slot->cmd, slot->fence)
                            : cp_vk_fail(vk, r, "vkEndCommandBuffer");
        if (s == CAMPROJ_OK) {
            r = vk->fn.vkWaitForFences(vk->device, 1, &slot->fence, VK_TRUE, UINT64_MAX);
            if (r != VK_SUCCESS)
                s = cp_vk_fail(vk, r, "vkWaitForFences");
            vk->fn.vkResetFences(vk->device, 1, &slot->fence);
        }
        vk->fn.vkResetCommandBuffer(slot->cmd, 0);
    }
    cp_vk_stream_release(vk, stream);
    return s;
}

static void resident_free(cp_vk *vk, cp_vk_resident *r)
{
    if (r->segments)
        for (size_t i = 0; i < r->n_segments; i++)
            cp_vk_buffer_destroy(vk, &r->segments[i]);
    free(r->segments);
    free(r);
}

camproj_status cp_vk_resident_create(camproj_context *ctx, const cp_view *points,
                                     camproj_resident_points *resident)
{
    cp_vk *vk = cp_vk_of(ctx);
    if (atomic_load(&vk->lost))
        return cp_error(CAMPROJ_ERROR_DEVICE_LOST, "the Vulkan device was lost earlier");
    const VkPhysicalDeviceLimits *lim = &vk->props.limits;
    size_t seg = lim->maxStorageBufferRange / (3 * sizeof(float));
    size_t groups = (size_t)lim->maxComputeWorkGroupCount[0] *
                    vk->local_size[CP_VK_SHADER_PROJECT] * vk->batch[CP_VK_SHADER_PROJECT];
    if (seg > groups)
        seg = groups;
    if (seg > vk->max_allocation / (3 * sizeof(float)))
        seg = (size_t)(vk->max_allocation / (3 * sizeof(float)));
    cp_vk_resident *r = calloc(1, sizeof *r);
    if (r == NULL)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate resident points");
    r->count = points->count;
    r->segment_points = seg;
    r->n_segments = (points->count + seg - 1) / seg;
    r->segments = calloc(r->n_segments, sizeof *r->segments);
    if (r->segments == NULL) {
        free(r);
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate resident points");
    }
    for (size_t i = 0; i < r->n_segments; i++) {
        size_t first = i * seg;
        size_t m = points->count - first < seg ? points->count - first : seg;
        camproj_status s = cp_vk_buffer_create(vk, (VkDeviceSize)m * 3 * sizeof(float),
                                               CP_VK_MEMORY_DEVICE, &r->segments[i]);
        if (s == CAMPROJ_OK)
            s = upload_segment(vk, points, first, m, &r->segments[i]);
        if (s != CAMPROJ_OK) {
            resident_free(vk, r);
            return s;
        }
    }
    resident->backend_data = r;
    return CAMPROJ_OK;
}

void cp_vk_resident_destroy(camproj_context *ctx, camproj_resident_points *resident)
{
    resident_free(cp_vk_of(ctx), resident->backend_data);
    resident->backend_data = NULL;
}
