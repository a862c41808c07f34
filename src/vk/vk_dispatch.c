/* Chunked execution of one kernel.
 *
 * Each array of a call is bound in one of three ways:
 * - imported: the caller's memory itself, through VK_EXT_external_memory_host (large,
 *   4-byte aligned arrays); the kernel reads and writes the caller's layout directly and
 *   no byte is copied;
 * - resident: device memory filled earlier (camproj_resident_points);
 * - staged: packed into host-visible staging memory per chunk (inputs) or scattered from
 *   it into the caller's layout (outputs). Two slots alternate, so the host packs chunk
 *   k + 1 while the device runs chunk k.
 * Chunks are as long as every binding allows: maxStorageBufferRange, the workgroup count
 * limit and, for staged arrays, a staging size that keeps memory use bounded. */
#include <string.h>

#include "core/error.h"
#include "vk/vk_dispatch.h"

/* Arrays smaller than this are staged: importing costs a few system calls and page
 * pinning, which only pays off for large arrays. */
#define CP_VK_IMPORT_MIN ((size_t)1 << 18)
/* Elements per chunk when some array is staged: 1 Mi points keeps staging below 24 MiB
 * per array and slot, and chunks long enough that submission overhead stays small. */
#define CP_VK_STAGED_CHUNK ((size_t)1 << 20)

typedef enum { MODE_ABSENT, MODE_STAGED, MODE_IMPORTED, MODE_RESIDENT } array_mode;

typedef struct bound_array {
    array_mode mode;
    const cp_view *view;
    bool output;
    bool bytes; /* the status array: byte-addressed */
    cp_vk_buffer imported;
    VkDeviceSize base; /* byte offset of element 0 in `imported` */
} bound_array;

typedef struct exec_state {
    cp_vk *vk;
    const cp_vk_run *run;
    cp_vk_stream *stream;
    bound_array arrays[CP_VK_ARRAYS];
    cp_counts *counts;
    VkPipeline pipeline;
    size_t chunk_max;      /* elements per chunk, fixed for the call (run_chunks) */
    uint64_t kernel_begin; /* timestamps of the first and last dispatch, in ticks */
    uint64_t kernel_end;
} exec_state;

/* The pipeline variant for the arrays' formats and presence (camproj_gpu.h). */
static uint32_t variant_of(const exec_state *st)
{
    static const uint32_t f64_bit[CP_VK_ARRAYS] = {
        CP_VK_VARIANT(CP_SPEC_IN0_F64), CP_VK_VARIANT(CP_SPEC_IN1_F64),
        CP_VK_VARIANT(CP_SPEC_OUT0_F64), CP_VK_VARIANT(CP_SPEC_OUT1_F64), 0};
    uint32_t v = 0;
    for (int a = 0; a < CP_VK_ARRAYS; a++) {
        const bound_array *b = &st->arrays[a];
        /* Resident points are float32. */
        if (b->mode != MODE_ABSENT && b->mode != MODE_RESIDENT &&
            b->view->type == CAMPROJ_SCALAR_FLOAT64)
            v |= f64_bit[a];
    }
    if (st->arrays[CP_VK_OUT1].mode != MODE_ABSENT)
        v |= CP_VK_VARIANT(CP_SPEC_HAS_OUT1);
    if (st->arrays[CP_VK_STATUS].mode != MODE_ABSENT)
        v |= CP_VK_VARIANT(CP_SPEC_HAS_STATUS);
    const cp_camera *c = &st->run->camera;
    return v | CP_VK_VARIANT_CAMERA(c->model, c->lens, c->flags);
}

static bool is_output(int slot)
{
    return slot >= CP_VK_OUT0;
}

static size_t span_bytes(const cp_view *v, size_t n)
{
    return (n - 1) * v->stride + v->element_size;
}

static void resolve_arrays(exec_state *st)
{
    cp_vk *vk = st->vk;
    const cp_vk_run *run = st->run;
    for (int a = 0; a < CP_VK_ARRAYS; a++) {
        bound_array *b = &st->arrays[a];
        memset(b, 0, sizeof *b);
        b->view = &run->arrays[a];
        b->output = is_output(a);
        b->bytes = a == CP_VK_STATUS;
        if (a == CP_VK_IN0 && run->resident) {
            b->mode = MODE_RESIDENT;
            continue;
        }
        if (b->view->data == NULL) {
            b->mode = MODE_ABSENT;
            continue;
        }
        b->mode = MODE_STAGED;
        bool word_layout = b->bytes || (((uintptr_t)b->view->data | b->view->stride) & 3u) == 0;
        size_t span = span_bytes(b->view, run->count);
        if (vk->host_import && word_layout && span >= CP_VK_IMPORT_MIN) {
            cp_error_saved before;
            cp_error_save(&before);
            if (cp_vk_buffer_import(vk, b->view->data, span, &b->imported, &b->base) ==
                CAMPROJ_OK) {
                b->mode = MODE_IMPORTED;
            } else {
                cp_log(vk->ctx, CAMPROJ_LOG_DEBUG, "vulkan: staging instead of importing: %s",
                       camproj_last_error_message());
                /* Staging serves instead: the call has not failed. */
                cp_error_restore(&before);
            }
        }
    }
}

static void release_arrays(exec_state *st)
{
    for (int a = 0; a < CP_VK_ARRAYS; a++)
        if (st->arrays[a].mode == MODE_IMPORTED)
            cp_vk_buffer_destroy(st->vk, &st->arrays[a].imported);
}

/* The longest chunk every binding and the dispatch limits allow. */
static size_t chunk_limit(const exec_state *st)
{
    const cp_vk *vk = st->vk;
    const VkPhysicalDeviceLimits *lim = &vk->props.limits;
    size_t limit = (size_t)lim->maxComputeWorkGroupCount[0] * vk->local_size[st->run->kernel] *
                   vk->batch[st->run->kernel];
    size_t range = lim->maxStorageBufferRange;
    size_t slack = (size_t)lim->minStorageBufferOffsetAlignment;
    for (int a = 0; a < CP_VK_ARRAYS; a++) {
        const bound_array *b = &st->arrays[a];
        size_t m = limit;
        if (b->mode == MODE_STAGED) {
            m = range / b->view->element_size;
            if (m > CP_VK_STAGED_CHUNK)
                m = CP_VK_STAGED_CHUNK;
        } else if (b->mode == MODE_IMPORTED) {
            m = (range - slack - b->view->element_size) / b->view->stride + 1;
        } else if (b->mode == MODE_RESIDENT) {
            m = st->run->resident->segment_points;
        }
        if (m < limit)
            limit = m;
    }
    return limit;
}

/* Where one array of a chunk lives: buffer, descriptor range and the kernel's offset and
 * stride (words; bytes for statuses). */
typedef struct chunk_binding {
    VkDescriptorBufferInfo info;
    uint32_t offset;
    uint32_t stride;
} chunk_binding;

static chunk_binding bind_array(exec_state *st, cp_vk_slot *slot, int a, size_t first, size_t m)
{
    cp_vk *vk = st->vk;
    const bound_array *b = &st->arrays[a];
    chunk_binding c;
    memset(&c, 0, sizeof c);
    uint32_t unit = b->bytes ? 1u : 4u;
    switch (b->mode) {
    case MODE_ABSENT: c.info = (VkDescriptorBufferInfo){vk->dummy.buffer, 0, VK_WHOLE_SIZE}; break;
    case MODE_STAGED:
        c.info = (VkDescriptorBufferInfo){slot->staging[a].buffer, 0,
                                          (VkDeviceSize)(m * b->view->element_size)};
        c.stride = (uint32_t)(b->view->element_size / unit);
        break;
    case MODE_IMPORTED: {
        VkDeviceSize align = vk->props.limits.minStorageBufferOffsetAlignment;
        VkDeviceSize p = b->base + (VkDeviceSize)first * b->view->stride;
        VkDeviceSize start = p / align * align;
        c.info =
            (VkDescriptorBufferInfo){b->imported.buffer, start, p - start + span_bytes(b->view, m)};
        c.offset = (uint32_t)((p - start) / unit);
        c.stride = (uint32_t)(b->view->stride / unit);
        break;
    }
    case MODE_RESIDENT: {
        const cp_vk_resident *r = st->run->resident;
        size_t seg = first / r->segment_points;
        c.info = (VkDescriptorBufferInfo){r->segments[seg].buffer, 0, VK_WHOLE_SIZE};
        c.offset = (uint32_t)((first - seg * r->segment_points) * 3);
        c.stride = 3;
        break;
    }
    }
    return c;
}

static camproj_status stage_inputs(exec_state *st, cp_vk_slot *slot, size_t first, size_t m)
{
    cp_vk *vk = st->vk;
    for (int a = 0; a < CP_VK_ARRAYS; a++) {
        const bound_array *b = &st->arrays[a];
        if (b->mode != MODE_STAGED)
            continue;
        size_t elem = b->view->element_size;
        cp_vk_memory_use use = b->output ? CP_VK_MEMORY_READBACK : CP_VK_MEMORY_UPLOAD;
        /* Sized for a whole chunk (not this one) so that buffers do not shrink and grow. */
        CP_TRY(
            cp_vk_buffer_reserve(vk, &slot->staging[a], (VkDeviceSize)(st->chunk_max * elem), use));
        if (b->output)
            continue;
        unsigned char *dst = slot->staging[a].mapped;
        const unsigned char *src = b->view->data + first * b->view->stride;
        if (b->view->stride == elem) {
            memcpy(dst, src, m * elem);
        } else {
            for (size_t i = 0; i < m; i++)
                memcpy(dst + i * elem, src + i * b->view->stride, elem);
        }
    }
    return CAMPROJ_OK;
}

/* Binds the chunk's arrays to the slot's descriptor set and records fill, dispatch and
 * read-back barrier into its command buffer. */
static camproj_status record(exec_state *st, int s, size_t first, size_t m)
{
    cp_vk *vk = st->vk;
    cp_vk_stream *stream = st->stream;
    cp_vk_slot *slot = &stream->slots[s];
    const cp_vk_run *run = st->run;

    chunk_binding cb[CP_VK_ARRAYS];
    VkDescriptorBufferInfo infos[CP_BINDING_COUNT];
    for (int a = 0; a < CP_VK_ARRAYS; a++) {
        cb[a] = bind_array(st, slot, a, first, m);
        infos[cp_vk_array_binding[a]] = cb[a].info;
    }
    if (run->zbuffer) {
        const cp_vk_zbuffer_band *z = run->zbuffer;
        const VkBuffer bound[3] = {z->keys, z->index, z->hits};
        const uint32_t at[3] = {CP_BINDING_OUT0, CP_BINDING_OUT1, CP_BINDING_STATUS};
        for (int b = 0; b < 3; b++)
            infos[at[b]] = (VkDescriptorBufferInfo){bound[b] ? bound[b] : vk->dummy.buffer, 0,
                                                    VK_WHOLE_SIZE};
    }
    infos[CP_BINDING_PARAMS] = (VkDescriptorBufferInfo){stream->params.buffer, 0, VK_WHOLE_SIZE};
    infos[CP_BINDING_COUNTS] = (VkDescriptorBufferInfo){slot->counts.buffer, 0, VK_WHOLE_SIZE};
    VkWriteDescriptorSet writes[CP_BINDING_COUNT];
    for (uint32_t i = 0; i < CP_BINDING_COUNT; i++)
        writes[i] = (VkWriteDescriptorSet){.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET,
                                           .dstSet = slot->set,
                                           .dstBinding = i,
                                           .descriptorCount = 1,
                                           .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                           .pBufferInfo = &infos[i]};
    vk->fn.vkUpdateDescriptorSets(vk->device, CP_BINDING_COUNT, writes, 0, NULL);

    cp_dispatch pc = {
        .count = (uint32_t)m,
        .max_iterations = run->max_iterations,
        .tolerance = run->tolerance,
        .in0_offset = cb[CP_VK_IN0].offset,
        .in0_stride = cb[CP_VK_IN0].stride,
        .in1_offset = cb[CP_VK_IN1].offset,
        .in1_stride = cb[CP_VK_IN1].stride,
        .out0_offset = cb[CP_VK_OUT0].offset,
        .out0_stride = cb[CP_VK_OUT0].stride,
        .out1_offset = cb[CP_VK_OUT1].offset,
        .out1_stride = cb[CP_VK_OUT1].stride,
        .status_offset = cb[CP_VK_STATUS].offset,
        .status_stride = cb[CP_VK_STATUS].stride,
        .row0 = run->row_width ? (uint32_t)(first / run->row_width) : 0u,
        .width = run->row_width ? run->row_width : 1u,
    };
    if (run->zbuffer) {
        const cp_vk_zbuffer_band *z = run->zbuffer;
        pc.zb_width = z->width;
        pc.zb_height = z->height;
        pc.zb_row0 = z->row0;
        pc.zb_rows = z->rows;
        pc.zb_radius = z->radius;
        pc.zb_index0 = (uint32_t)first; /* point indices are below 2^32 (depth.c) */
        pc.zb_min_depth = z->min_depth;
        pc.zb_max_depth = z->max_depth;
        pc.zb_mode = z->mode;
    }

    CP_TRY(cp_vk_slot_begin(vk, stream, s));
    VkCommandBuffer cmd = slot->cmd;
    vk->fn.vkCmdFillBuffer(cmd, slot->counts.buffer, 0, VK_WHOLE_SIZE, 0);
    VkMemoryBarrier fill_done = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER,
                                 .srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
                                 .dstAccessMask =
                                     VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT};
    vk->fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT,
                                VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &fill_done, 0, NULL, 0,
                                NULL);
    size_t per_group = (size_t)vk->local_size[run->kernel] * vk->batch[run->kernel];
    cp_vk_dispatch_info d = {.kernel = run->kernel,
                             .pipeline = st->pipeline,
                             .set = slot->set,
                             .push = &pc,
                             .push_bytes = sizeof pc,
                             .groups_x = (uint32_t)((m + per_group - 1) / per_group),
                             .groups_y = 1};
    cp_vk_slot_dispatch(vk, stream, s, &d);
    return CAMPROJ_OK;
}

static camproj_status submit_chunk(exec_state *st, int s, size_t first, size_t m)
{
    cp_vk_slot *slot = &st->stream->slots[s];
    CP_TRY(stage_inputs(st, slot, first, m));
    CP_TRY(record(st, s, first, m));
    CP_TRY(cp_vk_slot_submit(st->vk, st->stream, s));
    slot->first = first;
    slot->count = m;
    return CAMPROJ_OK;
}

/* Waits for a slot's chunk, then collects its counts, time and staged outputs. */
static camproj_status finish_chunk(exec_state *st, int s)
{
    cp_vk_slot *slot = &st->stream->slots[s];
    if (!slot->pending)
        return CAMPROJ_OK;
    cp_vk_ticks ticks;
    CP_TRY(cp_vk_slot_wait(st->vk, st->stream, s, &ticks));

    const uint32_t *n = slot->counts.mapped;
    size_t not_ok = 0;
    for (uint32_t k = 1; k < CP_STATUS_SLOTS; k++) {
        (*st->counts)[k] += n[k];
        not_ok += n[k];
    }
    (*st->counts)[CP_STATUS_OK] += slot->count - not_ok;

    /* The span from the first dispatch's start to the last one's end: chunks in flight
     * together overlap, so their durations must not be added up. */
    if (ticks.valid) {
        if (st->kernel_begin == 0 || ticks.begin < st->kernel_begin)
            st->kernel_begin = ticks.begin;
        if (ticks.end > st->kernel_end)
            st->kernel_end = ticks.end;
    }

    for (int a = CP_VK_OUT0; a < CP_VK_ARRAYS; a++) {
        const bound_array *b = &st->arrays[a];
        if (b->mode != MODE_STAGED)
            continue;
        size_t elem = b->view->element_size;
        const unsigned char *src = slot->staging[a].mapped;
        unsigned char *dst = b->view->data + slot->first * b->view->stride;
        if (b->view->stride == elem) {
            memcpy(dst, src, slot->count * elem);
        } else {
            for (size_t i = 0; i < slot->count; i++)
                memcpy(dst + i * b->view->stride, src + i * elem, elem);
        }
    }
    return CAMPROJ_OK;
}

static camproj_status run_chunks(exec_state *st)
{
    size_t limit = chunk_limit(st);
    uint32_t row = st->run->row_width;
    if (row) {
        if (limit < row)
            return cp_error(CAMPROJ_ERROR_UNSUPPORTED,
                            "a row of %u elements exceeds what one dispatch can bind (%zu)", row,
                            limit);
        limit = limit / row * row;
    }
    st->chunk_max = limit < st->run->count ? limit : st->run->count;
    const cp_vk_resident *res = st->run->resident;
    size_t first = 0;
    int k = 0;
    while (first < st->run->count) {
        size_t m = st->run->count - first;
        if (m > limit)
            m = limit;
        if (res) {
            /* A chunk never straddles two resident segments. */
            size_t left = res->segment_points - first % res->segment_points;
            if (m > left)
                m = left;
        }
        int s = k % CP_VK_SLOTS;
        CP_TRY(finish_chunk(st, s));
        CP_TRY(submit_chunk(st, s, first, m));
        first += m;
        k++;
    }
    for (int i = 0; i < CP_VK_SLOTS; i++)
        CP_TRY(finish_chunk(st, (k + i) % CP_VK_SLOTS));
    return CAMPROJ_OK;
}

camproj_status cp_vk_execute(cp_vk *vk, const cp_vk_run *run, cp_counts counts)
{
    CP_TRY(cp_vk_check_alive(vk));
    CP_TRY(cp_vk_check_float_range(&run->camera, &run->rectify));
    exec_state st;
    memset(&st, 0, sizeof st);
    st.vk = vk;
    st.run = run;
    st.counts = (cp_counts *)counts;
    CP_TRY(cp_vk_stream_acquire(vk, &st.stream));
    cp_gpu_pack(&run->camera, &run->rectify, st.stream->params.mapped);
    resolve_arrays(&st);
    camproj_status s = cp_vk_pipeline_get(vk, run->kernel, variant_of(&st), &st.pipeline);
    if (s == CAMPROJ_OK)
        s = run_chunks(&st);
    /* Nothing may still use the stream or the imported memory when they go. */
    cp_vk_stream_drain(vk, st.stream);
    release_arrays(&st);
    cp_vk_stream_release(vk, st.stream);
    if (s == CAMPROJ_OK)
        cp_set_last_kernel_time(st.kernel_end > st.kernel_begin
                                    ? cp_vk_ticks_to_ns(vk, st.kernel_end - st.kernel_begin)
                                    : 0);
    return s;
}
