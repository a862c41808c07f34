/* Depth images on the device: the z-buffer in device memory, in bands of rows that fit a
 * storage-buffer binding, filled by the depth kernels through the chunked execution of
 * vk_dispatch.c (the caller's points streamed, or resident ones), then read back as the
 * keys of src/core/zbuffer.h, which the API resolves into the caller's images.
 *
 * With shaderBufferInt64Atomics a pass keeps each pixel's smallest 64-bit key (depth
 * order bits, point index) with one atomicMin (depth64.comp). Without it, two passes
 * over the points (depth32.comp): the smallest depth bits, then the smallest index among
 * the points at that depth; the pair is the same key. Without an index image only the
 * depth bits are kept: depth32's first pass alone. */
#include <stdlib.h>
#include <string.h>

#include "core/error.h"
#include "core/settings.h"
#include "core/zbuffer.h"
#include "vk/vk_dispatch.h"
#include "vk/vk_points.h"

/* One band's device buffers. */
typedef struct cp_vk_zbuffer_buffers {
    cp_vk_buffer keys;  /* 8 (depth64) or 4 (depth32: depth bits) bytes per pixel */
    cp_vk_buffer index; /* depth32: 4 bytes per pixel */
    cp_vk_buffer hits;  /* optional: 4 bytes per pixel */
} band_buffers;

/* The cached buffers, or an empty set (zeroed) to be created. */
static void take_cached(cp_vk *vk, band_buffers *b)
{
    memset(b, 0, sizeof *b);
    pthread_mutex_lock(&vk->stream_mutex);
    if (vk->zbuffer_cache) {
        *b = *vk->zbuffer_cache;
        free(vk->zbuffer_cache);
        vk->zbuffer_cache = NULL;
    }
    pthread_mutex_unlock(&vk->stream_mutex);
}

static void band_free(cp_vk *vk, band_buffers *b);

/* Keeps `b` for the next call, unless another call already put its own back. */
static void give_back(cp_vk *vk, band_buffers *b)
{
    band_buffers *keep = malloc(sizeof *keep);
    pthread_mutex_lock(&vk->stream_mutex);
    if (keep && vk->zbuffer_cache == NULL) {
        *keep = *b;
        vk->zbuffer_cache = keep;
        keep = NULL;
        memset(b, 0, sizeof *b);
    }
    pthread_mutex_unlock(&vk->stream_mutex);
    free(keep);
    band_free(vk, b);
}

void cp_vk_depth_cache_destroy(cp_vk *vk)
{
    if (vk->zbuffer_cache) {
        band_free(vk, vk->zbuffer_cache);
        free(vk->zbuffer_cache);
        vk->zbuffer_cache = NULL;
    }
}

/* fill_buffer's and read_buffer's commands. */
typedef struct transfer_of {
    const cp_vk_buffer *buffer;
    VkDeviceSize bytes;
    uint32_t value;
} transfer_of;

static void record_fill(cp_vk *vk, VkCommandBuffer cmd, cp_vk_buffer *staging, void *data)
{
    (void)staging;
    const transfer_of *t = data;
    vk->fn.vkCmdFillBuffer(cmd, t->buffer->buffer, 0, t->bytes, t->value);
    cp_vk_barrier(vk, cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                  VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                  VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
}

static void record_read(cp_vk *vk, VkCommandBuffer cmd, cp_vk_buffer *staging, void *data)
{
    const transfer_of *t = data;
    cp_vk_barrier(vk, cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    VkBufferCopy region = {0, 0, t->bytes};
    vk->fn.vkCmdCopyBuffer(cmd, t->buffer->buffer, staging->buffer, 1, &region);
    cp_vk_barrier(vk, cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                  VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
}

/* Sets every 32-bit word of a buffer to `value` (0 or all ones): on the host where the
 * memory is mapped, else with vkCmdFillBuffer. */
static camproj_status fill_buffer(cp_vk *vk, const cp_vk_buffer *b, uint32_t value)
{
    if (b->mapped) {
        memset(b->mapped, value ? 0xff : 0, (size_t)b->size);
        return CAMPROJ_OK;
    }
    transfer_of t = {b, VK_WHOLE_SIZE, value};
    cp_vk_transfer_info info = {.record = record_fill, .data = &t};
    return cp_vk_transfer(vk, &info);
}

/* Copies `bytes` of a device buffer to `out`: directly where it is mapped, else through a
 * read-back buffer. */
static camproj_status read_buffer(cp_vk *vk, const cp_vk_buffer *b, void *out, VkDeviceSize bytes)
{
    if (b->mapped) {
        memcpy(out, b->mapped, (size_t)bytes);
        return CAMPROJ_OK;
    }
    transfer_of t = {b, bytes, 0};
    cp_vk_transfer_info info = {.staging_bytes = bytes,
                                .staging_use = CP_VK_MEMORY_READBACK,
                                .download = out,
                                .record = record_read,
                                .data = &t};
    return cp_vk_transfer(vk, &info);
}

static void band_free(cp_vk *vk, band_buffers *b)
{
    cp_vk_buffer_destroy(vk, &b->keys);
    cp_vk_buffer_destroy(vk, &b->index);
    cp_vk_buffer_destroy(vk, &b->hits);
}

/* Rows per band: as many as one binding (and one allocation) holds.
 * The test hook CAMPROJ_TEST_VULKAN_ZBUFFER_ROWS=N lowers it, so that tests cover bands on small images. */
static size_t band_rows(const cp_vk *vk, size_t width, size_t bytes_per_pixel)
{
    VkDeviceSize limit = vk->props.limits.maxStorageBufferRange;
    if (vk->max_allocation < limit)
        limit = vk->max_allocation;
    size_t rows = (size_t)(limit / ((VkDeviceSize)width * bytes_per_pixel));
    const char *test = cp_test_hook(CP_SETTING_TEST_VULKAN_ZBUFFER_ROWS);
    if (test && strtoul(test, NULL, 10) > 0 && strtoul(test, NULL, 10) < rows)
        rows = strtoul(test, NULL, 10);
    return rows;
}

/* One band: its buffers filled, the passes over every point, the keys back on the host. */
static camproj_status render_band(cp_vk *vk, const cp_depth_job *job, cp_vk_run *run,
                                  cp_vk_zbuffer_band *z, band_buffers *b, bool first_band,
                                  cp_counts counts)
{
    const size_t pixels = (size_t)z->rows * job->width;
    const bool narrow = job->keys == NULL, two_pass = !narrow && !vk->int64_atomics;
    /* Keys and indices start at all ones (no point), hit counts at zero. */
    CP_TRY(fill_buffer(vk, &b->keys, UINT32_MAX));
    if (two_pass)
        CP_TRY(fill_buffer(vk, &b->index, UINT32_MAX));
    if (job->hits)
        CP_TRY(fill_buffer(vk, &b->hits, 0));
    /* Every band counts every point: the first band's counts are the call's. */
    cp_counts ignored = {0};
    run->zbuffer = z;
    z->mode &= ~CP_ZB_INDEX_PASS;
    CP_TRY(cp_vk_execute(vk, run, first_band ? counts : ignored));
    if (two_pass) {
        z->mode |= CP_ZB_INDEX_PASS;
        cp_counts again = {0};
        CP_TRY(cp_vk_execute(vk, run, again));
    }
    if (narrow) {
        CP_TRY(read_buffer(vk, &b->keys, job->depths + (size_t)z->row0 * job->width,
                           (VkDeviceSize)pixels * 4));
    } else if (two_pass) {
        uint64_t *keys = job->keys + (size_t)z->row0 * job->width;
        /* The depth bits and the indices, joined into keys. */
        uint32_t *bits = malloc(pixels * 2 * sizeof *bits);
        if (!bits)
            return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot read back a band of %zu pixels",
                            pixels);
        camproj_status s = read_buffer(vk, &b->keys, bits, (VkDeviceSize)pixels * 4);
        if (s == CAMPROJ_OK)
            s = read_buffer(vk, &b->index, bits + pixels, (VkDeviceSize)pixels * 4);
        for (size_t p = 0; s == CAMPROJ_OK && p < pixels; p++)
            keys[p] = ((uint64_t)bits[p] << 32) | bits[pixels + p];
        free(bits);
        CP_TRY(s);
    } else {
        CP_TRY(read_buffer(vk, &b->keys, job->keys + (size_t)z->row0 * job->width,
                           (VkDeviceSize)pixels * 8));
    }
    if (job->hits)
        CP_TRY(read_buffer(vk, &b->hits, job->hits + (size_t)z->row0 * job->width,
                           (VkDeviceSize)pixels * 4));
    return CAMPROJ_OK;
}

camproj_status cp_vk_render_depth(camproj_context *ctx, const cp_depth_job *job, cp_counts counts)
{
    cp_vk *vk = cp_vk_of(ctx);
    CP_TRY(cp_vk_check_alive(vk));
    const bool narrow = job->keys == NULL, two_pass = !narrow && !vk->int64_atomics;
    const size_t key_bytes = narrow || two_pass ? 4 : 8;
    size_t rows = band_rows(vk, job->width, key_bytes);
    if (rows == 0)
        return cp_error(CAMPROJ_ERROR_UNSUPPORTED,
                        "a depth image row of %zu pixels exceeds one Vulkan storage buffer "
                        "(%u bytes)",
                        job->width, vk->props.limits.maxStorageBufferRange);
    if (rows > job->height)
        rows = job->height;
    if (job->points.count > UINT32_MAX || (job->resident && job->resident->count > UINT32_MAX))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "internal: more points than 32-bit indices");

    band_buffers b;
    take_cached(vk, &b);
    const VkDeviceSize band_pixels = (VkDeviceSize)rows * job->width;
    camproj_status s =
        cp_vk_buffer_reserve(vk, &b.keys, band_pixels * key_bytes, CP_VK_MEMORY_DEVICE);
    if (s == CAMPROJ_OK && two_pass)
        s = cp_vk_buffer_reserve(vk, &b.index, band_pixels * 4, CP_VK_MEMORY_DEVICE);
    if (s == CAMPROJ_OK && job->hits)
        s = cp_vk_buffer_reserve(vk, &b.hits, band_pixels * 4, CP_VK_MEMORY_DEVICE);

    cp_vk_run run;
    memset(&run, 0, sizeof run);
    run.kernel = narrow || two_pass ? CP_VK_SHADER_DEPTH32 : CP_VK_SHADER_DEPTH64;
    run.camera = job->camera;
    if (job->resident) {
        run.resident = job->resident->backend_data;
        run.count = job->resident->count;
    } else {
        run.arrays[CP_VK_IN0] = job->points;
        run.count = job->points.count;
    }
    cp_vk_zbuffer_band z = {
        .keys = b.keys.buffer,
        .index = b.index.buffer,
        .hits = b.hits.buffer,
        .width = (uint32_t)job->width,
        .height = (uint32_t)job->height,
        .radius = job->radius,
        .mode = (job->measure == CAMPROJ_DEPTH_RANGE ? CP_ZB_RANGE : 0u) |
                (job->hits ? CP_ZB_HITS : 0u) | (job->min_depth == 0.0 ? CP_ZB_SKIP_ZERO : 0u),
        .min_depth = cp_float_saturated(job->min_depth),
        .max_depth = cp_float_saturated(job->max_depth),
    };
    for (size_t y0 = 0; s == CAMPROJ_OK && y0 < job->height; y0 += rows) {
        z.row0 = (uint32_t)y0;
        z.rows = (uint32_t)(job->height - y0 < rows ? job->height - y0 : rows);
        if (run.count == 0) { /* nothing writes: the band is empty */
            for (size_t p = 0; p < (size_t)z.rows * job->width; p++) {
                if (narrow)
                    job->depths[y0 * job->width + p] = UINT32_MAX;
                else
                    job->keys[y0 * job->width + p] = CP_ZBUFFER_EMPTY;
            }
            if (job->hits)
                memset(job->hits + y0 * job->width, 0, (size_t)z.rows * job->width * 4);
            continue;
        }
        s = render_band(vk, job, &run, &z, &b, y0 == 0, counts);
    }
    if (s == CAMPROJ_OK)
        give_back(vk, &b);
    else
        band_free(vk, &b);
    return s;
}
