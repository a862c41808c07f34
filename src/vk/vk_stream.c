/* Streams: the per-call objects (command buffers, fences, descriptor sets, staging) of
 * the Vulkan backend. A call takes a stream from the context's free list, or makes one,
 * and gives it back at the end, so concurrent calls never share mutable state and a
 * steady workload allocates nothing after its first call.
 *
 * And the one submission path of every kernel (vk_internal.h): begin, dispatch, submit,
 * wait, each result checked, slot by slot. */
#include <stdlib.h>
#include <string.h>

#include "core/error.h"
#include "vk/vk_internal.h"

static void stream_destroy(cp_vk *vk, cp_vk_stream *s)
{
    for (int i = 0; i < CP_VK_SLOTS; i++) {
        cp_vk_slot *slot = &s->slots[i];
        for (int b = 0; b < CP_VK_ARRAYS; b++)
            cp_vk_buffer_destroy(vk, &slot->staging[b]);
        cp_vk_buffer_destroy(vk, &slot->counts);
        if (slot->fence)
            vk->fn.vkDestroyFence(vk->device, slot->fence, NULL);
    }
    cp_vk_buffer_destroy(vk, &s->params);
    cp_vk_image_destroy(vk, &s->image);
    if (s->image_pool)
        vk->fn.vkDestroyDescriptorPool(vk->device, s->image_pool, NULL);
    if (s->queries)
        vk->fn.vkDestroyQueryPool(vk->device, s->queries, NULL);
    if (s->descriptor_pool)
        vk->fn.vkDestroyDescriptorPool(vk->device, s->descriptor_pool, NULL);
    if (s->pool)
        vk->fn.vkDestroyCommandPool(vk->device, s->pool, NULL); /* frees its buffers */
    free(s);
}

static camproj_status stream_init(cp_vk *vk, cp_vk_stream *s)
{
    VkCommandPoolCreateInfo pool = {.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO,
                                    .flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT,
                                    .queueFamilyIndex = vk->queue_family};
    CP_VK_CHECK(vk, vk->fn.vkCreateCommandPool(vk->device, &pool, NULL, &s->pool));
    VkDescriptorPoolSize size = {.type = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                 .descriptorCount = CP_BINDING_COUNT * CP_VK_SLOTS};
    VkDescriptorPoolCreateInfo dp = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO,
                                     .maxSets = CP_VK_SLOTS,
                                     .poolSizeCount = 1,
                                     .pPoolSizes = &size};
    CP_VK_CHECK(vk, vk->fn.vkCreateDescriptorPool(vk->device, &dp, NULL, &s->descriptor_pool));
    if (vk->timestamps) {
        VkQueryPoolCreateInfo q = {.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO,
                                   .queryType = VK_QUERY_TYPE_TIMESTAMP,
                                   .queryCount = 2 * CP_VK_SLOTS};
        CP_VK_CHECK(vk, vk->fn.vkCreateQueryPool(vk->device, &q, NULL, &s->queries));
    }
    CP_TRY(cp_vk_buffer_create(vk, sizeof(cp_gpu_params), CP_VK_MEMORY_UPLOAD, &s->params));
    VkCommandBuffer cmds[CP_VK_SLOTS];
    VkCommandBufferAllocateInfo ca = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO,
                                      .commandPool = s->pool,
                                      .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY,
                                      .commandBufferCount = CP_VK_SLOTS};
    CP_VK_CHECK(vk, vk->fn.vkAllocateCommandBuffers(vk->device, &ca, cmds));
    VkDescriptorSetLayout layouts[CP_VK_SLOTS];
    for (int i = 0; i < CP_VK_SLOTS; i++)
        layouts[i] = vk->set_layouts[CP_VK_LAYOUT_BUFFERS];
    VkDescriptorSet sets[CP_VK_SLOTS];
    VkDescriptorSetAllocateInfo da = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO,
                                      .descriptorPool = s->descriptor_pool,
                                      .descriptorSetCount = CP_VK_SLOTS,
                                      .pSetLayouts = layouts};
    CP_VK_CHECK(vk, vk->fn.vkAllocateDescriptorSets(vk->device, &da, sets));
    for (int i = 0; i < CP_VK_SLOTS; i++) {
        cp_vk_slot *slot = &s->slots[i];
        slot->cmd = cmds[i];
        slot->set = sets[i];
        VkFenceCreateInfo f = {.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        CP_VK_CHECK(vk, vk->fn.vkCreateFence(vk->device, &f, NULL, &slot->fence));
        CP_TRY(cp_vk_buffer_create(vk, CP_STATUS_SLOTS * sizeof(uint32_t), CP_VK_MEMORY_READBACK,
                                   &slot->counts));
    }
    return CAMPROJ_OK;
}

camproj_status cp_vk_stream_acquire(cp_vk *vk, cp_vk_stream **out)
{
    pthread_mutex_lock(&vk->stream_mutex);
    cp_vk_stream *s = vk->free_streams;
    if (s)
        vk->free_streams = s->next;
    pthread_mutex_unlock(&vk->stream_mutex);
    if (s == NULL) {
        s = calloc(1, sizeof *s);
        if (s == NULL)
            return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate a Vulkan stream");
        camproj_status st = stream_init(vk, s);
        if (st != CAMPROJ_OK) {
            stream_destroy(vk, s);
            return st;
        }
    }
    s->next = NULL;
    *out = s;
    return CAMPROJ_OK;
}

void cp_vk_stream_release(cp_vk *vk, cp_vk_stream *s)
{
    cp_vk_stream_drain(vk, s);
    if (s->broken) {
        stream_destroy(vk, s);
        return;
    }
    pthread_mutex_lock(&vk->stream_mutex);
    s->next = vk->free_streams;
    vk->free_streams = s;
    pthread_mutex_unlock(&vk->stream_mutex);
}

void cp_vk_streams_destroy(cp_vk *vk)
{
    while (vk->free_streams) {
        cp_vk_stream *s = vk->free_streams;
        vk->free_streams = s->next;
        stream_destroy(vk, s);
    }
}

camproj_status cp_vk_submit(cp_vk *vk, VkCommandBuffer cmd, VkFence fence)
{
    VkSubmitInfo info = {
        .sType = VK_STRUCTURE_TYPE_SUBMIT_INFO, .commandBufferCount = 1, .pCommandBuffers = &cmd};
    if (vk->fault == CP_VK_FAULT_LOST)
        return cp_vk_fail(vk, VK_ERROR_DEVICE_LOST, "vkQueueSubmit (injected)");
    /* vkQueueSubmit needs the queue externally synchronised. */
    pthread_mutex_lock(&vk->queue_mutex);
    if (vk->lock_queue)
        vk->lock_queue(vk->lock_user_data, vk->queue);
    VkResult r = vk->fn.vkQueueSubmit(vk->queue, 1, &info, fence);
    if (vk->unlock_queue)
        vk->unlock_queue(vk->lock_user_data, vk->queue);
    pthread_mutex_unlock(&vk->queue_mutex);
    if (r != VK_SUCCESS)
        return cp_vk_fail(vk, r, "vkQueueSubmit");
    return CAMPROJ_OK;
}

/* ---- the submission path ---- */

camproj_status cp_vk_slot_begin(cp_vk *vk, cp_vk_stream *stream, int s)
{
    cp_vk_slot *slot = &stream->slots[s];
    VkCommandBufferBeginInfo begin = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
                                      .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT};
    VkResult r = vk->fn.vkBeginCommandBuffer(slot->cmd, &begin);
    if (r != VK_SUCCESS) {
        stream->broken = true;
        return cp_vk_fail(vk, r, "vkBeginCommandBuffer");
    }
    slot->timed = false;
    if (stream->queries)
        vk->fn.vkCmdResetQueryPool(slot->cmd, stream->queries, (uint32_t)(2 * s), 2);
    return CAMPROJ_OK;
}

void cp_vk_slot_dispatch(cp_vk *vk, cp_vk_stream *stream, int s, const cp_vk_dispatch_info *d)
{
    cp_vk_slot *slot = &stream->slots[s];
    VkCommandBuffer cmd = slot->cmd;
    VkPipelineLayout layout = cp_vk_pipeline_layout(vk, d->kernel);
    vk->fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, d->pipeline);
    vk->fn.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout, 0, 1, &d->set, 0,
                                   NULL);
    vk->fn.vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, d->push_bytes, d->push);
    if (stream->queries)
        vk->fn.vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, stream->queries,
                                   (uint32_t)(2 * s));
    vk->fn.vkCmdDispatch(cmd, d->groups_x, d->groups_y, 1);
    if (stream->queries) {
        vk->fn.vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, stream->queries,
                                   (uint32_t)(2 * s + 1));
        slot->timed = true;
    }
    VkMemoryBarrier to_host = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER,
                               .srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT,
                               .dstAccessMask = VK_ACCESS_HOST_READ_BIT};
    vk->fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                                VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &to_host, 0, NULL, 0, NULL);
}

camproj_status cp_vk_slot_submit(cp_vk *vk, cp_vk_stream *stream, int s)
{
    cp_vk_slot *slot = &stream->slots[s];
    VkResult r = vk->fn.vkEndCommandBuffer(slot->cmd);
    if (r != VK_SUCCESS) {
        /* The buffer is in the invalid state: the stream must not be reused. */
        stream->broken = true;
        return cp_vk_fail(vk, r, "vkEndCommandBuffer");
    }
    camproj_status st = cp_vk_submit(vk, slot->cmd, slot->fence);
    if (st != CAMPROJ_OK) {
        stream->broken = true;
        return st;
    }
    slot->pending = true;
    return CAMPROJ_OK;
}

camproj_status cp_vk_slot_wait(cp_vk *vk, cp_vk_stream *stream, int s, cp_vk_ticks *ticks)
{
    cp_vk_slot *slot = &stream->slots[s];
    if (ticks)
        ticks->valid = false;
    if (!slot->pending)
        return CAMPROJ_OK;
    slot->pending = false;
    VkResult r = vk->fn.vkWaitForFences(vk->device, 1, &slot->fence, VK_TRUE, UINT64_MAX);
    const char *what = "vkWaitForFences";
    if (r == VK_SUCCESS) {
        r = vk->fn.vkResetFences(vk->device, 1, &slot->fence);
        what = "vkResetFences";
    }
    if (r == VK_SUCCESS) {
        r = vk->fn.vkResetCommandBuffer(slot->cmd, 0);
        what = "vkResetCommandBuffer";
    }
    if (r != VK_SUCCESS) {
        stream->broken = true;
        return cp_vk_fail(vk, r, what);
    }
    if (ticks && slot->timed) {
        uint64_t t[2];
        r = vk->fn.vkGetQueryPoolResults(vk->device, stream->queries, (uint32_t)(2 * s), 2,
                                         sizeof t, t, sizeof t[0],
                                         VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT);
        /* Timestamps only inform the benchmark hook: a failed query leaves them out. */
        if (r == VK_SUCCESS && t[1] >= t[0])
            *ticks = (cp_vk_ticks){true, t[0], t[1]};
    }
    return CAMPROJ_OK;
}

void cp_vk_stream_drain(cp_vk *vk, cp_vk_stream *stream)
{
    for (int s = 0; s < CP_VK_SLOTS; s++) {
        cp_error_saved saved;
        cp_error_save(&saved);
        /* The failure that led here is the one the caller reports. */
        (void)cp_vk_slot_wait(vk, stream, s, NULL);
        cp_error_restore(&saved);
    }
}

uint64_t cp_vk_ticks_to_ns(const cp_vk *vk, uint64_t ticks)
{
    return (uint64_t)((double)ticks * (double)vk->props.limits.timestampPeriod);
}

camproj_status cp_vk_transfer(cp_vk *vk, const cp_vk_transfer_info *t)
{
    cp_vk_stream *stream;
    CP_TRY(cp_vk_stream_acquire(vk, &stream));
    cp_vk_slot *slot = &stream->slots[0];
    cp_vk_buffer *staging = &slot->staging[CP_VK_IN0];
    camproj_status s = CAMPROJ_OK;
    if (t->staging_bytes)
        s = cp_vk_buffer_reserve(vk, staging, t->staging_bytes, t->staging_use);
    if (s == CAMPROJ_OK && t->upload)
        memcpy(staging->mapped, t->upload, (size_t)t->staging_bytes);
    if (s == CAMPROJ_OK)
        s = cp_vk_slot_begin(vk, stream, 0);
    if (s == CAMPROJ_OK) {
        t->record(vk, slot->cmd, staging, t->data);
        s = cp_vk_slot_submit(vk, stream, 0);
    }
    if (s == CAMPROJ_OK)
        s = cp_vk_slot_wait(vk, stream, 0, NULL);
    if (s == CAMPROJ_OK && t->download)
        memcpy(t->download, staging->mapped, (size_t)t->staging_bytes);
    cp_vk_stream_release(vk, stream);
    return s;
}

void cp_vk_barrier(cp_vk *vk, VkCommandBuffer cmd, VkPipelineStageFlags from,
                   VkAccessFlags from_access, VkPipelineStageFlags to, VkAccessFlags to_access)
{
    VkMemoryBarrier b = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER,
                         .srcAccessMask = from_access,
                         .dstAccessMask = to_access};
    vk->fn.vkCmdPipelineBarrier(cmd, from, to, 0, 1, &b, 0, NULL, 0, NULL);
}

/* cp_vk_upload's commands: the staging copy into the buffer, which later kernels read. */
typedef struct upload_to {
    const cp_vk_buffer *dst;
    VkDeviceSize bytes;
} upload_to;

static void record_upload(cp_vk *vk, VkCommandBuffer cmd, cp_vk_buffer *staging, void *data)
{
    const upload_to *u = data;
    VkBufferCopy region = {0, 0, u->bytes};
    vk->fn.vkCmdCopyBuffer(cmd, staging->buffer, u->dst->buffer, 1, &region);
    cp_vk_barrier(vk, cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                  VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
}

camproj_status cp_vk_upload(cp_vk *vk, cp_vk_buffer *dst, const void *data, size_t bytes)
{
    if (dst->mapped) {
        memcpy(dst->mapped, data, bytes);
        return CAMPROJ_OK;
    }
    upload_to u = {dst, bytes};
    cp_vk_transfer_info t = {.staging_bytes = bytes,
                             .staging_use = CP_VK_MEMORY_UPLOAD,
                             .upload = data,
                             .record = record_upload,
                             .data = &u};
    return cp_vk_transfer(vk, &t);
}
