/* Remap on the Vulkan backend: the remap kernel over rectangles ("tiles") of the
 * destination, each with the rectangle of the source that holds every tap it reads.
 *
 * Images of any size go through: a tile's source, destination and map each fit one
 * storage-buffer binding (maxStorageBufferRange, and a staging cap that bounds memory),
 * and its extent fits the dispatch limits. When the whole source fits, there is one tile
 * per band of destination rows and no map is scanned; otherwise the plan splits the
 * destination until the source box of each part, found from the map, fits. Undistorters
 * keep their plan and, for map undistorters, each tile's map in device memory. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "camproj/remap.h"
#include "core/error.h"
#include "core/settings.h"
#include "vk/vk_internal.h"
#include "vk/vk_points.h"

/* Staging per binding stays below this, so that a call's memory use is bounded. */
#define CP_VK_REMAP_TILE_BYTES ((size_t)64 << 20)

/* What a tile's staging holds, named by the array (and so the binding) the remap kernel
 * reads or writes it at (remap_body.glsl). */
enum {
    TILE_SOURCE = CP_VK_IN0, /* the source tile (buffer source), or the image's upload */
    TILE_MAP = CP_VK_IN1,    /* the map: (x, y) pairs, or x of a planar map */
    TILE_DEST = CP_VK_OUT0,  /* the destination rectangle */
    TILE_MAP_Y = CP_VK_OUT1, /* y of a planar map */
};

typedef struct cp_vk_tile {
    uint32_t dst_c0, dst_r0, dst_w, dst_h;
    uint32_t src_x0, src_y0, src_w, src_h; /* src_w == 0: no source pixel is read */
    cp_vk_buffer map;                      /* map undistorters: the tile's (x, y) pairs */
} cp_vk_tile;

typedef struct cp_vk_remap_plan {
    size_t n, cap;
    cp_vk_tile *tiles;
    bool resident_maps;
    bool image_source; /* the tiles go through the sampled-image kernel */
} cp_vk_remap_plan;

typedef struct geometry {
    size_t pixel_bytes;
    bool image;         /* source tiles as sampled images (remap_image.comp) */
    VkFormat format;    /* their format */
    size_t texel_bytes; /* bytes per texel: 3 channels travel as 4 */
    uint32_t max_image; /* maxImageDimension2D */
    size_t group;       /* destination pixels per invocation (camproj_gpu.h, remap.comp) */
    size_t limit;       /* bytes per binding */
    const cp_remap_job *job;
    const float *map_x, *map_y; /* host map for planning, or NULL */
    size_t map_step, map_stride;
} geometry;

static size_t tile_pitch(const geometry *g, size_t width)
{
    if (g->image)
        return width * g->texel_bytes;
    return (width * g->pixel_bytes + 3) / 4 * 4;
}

/* The sampled-image source (CAMPROJ_VULKAN_REMAP=image): unsigned-integer texels read with
 * texelFetch, so no filtering can creep in; 3 channels as RGBA, as 3-component formats
 * are rarely sampleable. VK_FORMAT_UNDEFINED when the device cannot sample the format. */
static VkFormat image_format(const cp_vk *vk, camproj_pixel_type type, unsigned channels)
{
    static const VkFormat one[4] = {VK_FORMAT_UNDEFINED, VK_FORMAT_R8_UINT, VK_FORMAT_R16_UINT,
                                    VK_FORMAT_R32_UINT};
    static const VkFormat four[4] = {VK_FORMAT_UNDEFINED, VK_FORMAT_R8G8B8A8_UINT,
                                     VK_FORMAT_R16G16B16A16_UINT, VK_FORMAT_R32G32B32A32_UINT};
    VkFormat f = channels == 1 ? one[type] : four[type];
    VkFormatProperties props;
    vk->fn.vkGetPhysicalDeviceFormatProperties(vk->physical_device, f, &props);
    const VkFormatFeatureFlags need =
        VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT | VK_FORMAT_FEATURE_TRANSFER_DST_BIT;
    return (props.optimalTilingFeatures & need) == need ? f : VK_FORMAT_UNDEFINED;
}

/* Which source a job's tiles use. Measured on lavapipe (docs/architecture.md "Remap on Vulkan"):
 * the sampled image is faster for 4-channel pixels, whose texelFetch brings a whole pixel, and
 * slower for 1 channel and, end to end, for 3 (the host widens RGB to RGBA texels).
 * CAMPROJ_VULKAN_REMAP=buffer or =image overrides the choice (for comparisons and for
 * devices whose texture caches change the balance). */
static bool image_source_wanted(const cp_remap_job *job)
{
    const char *env = cp_setting(CP_SETTING_VULKAN_REMAP);
    if (env && strcmp(env, "image") == 0)
        return true;
    if (env && strcmp(env, "buffer") == 0)
        return false;
    return job->src.channels == 4;
}

static size_t dst_pitch_words(const geometry *g, size_t width)
{
    return ((width + g->group - 1) / g->group * g->group * g->pixel_bytes + 3) / 4;
}

static geometry geometry_of(const cp_vk *vk, const cp_remap_job *job)
{
    geometry g;
    memset(&g, 0, sizeof g);
    g.job = job;
    g.pixel_bytes = job->src.channels * job->src.scalar_size;
    /* remap.comp: 8-bit pixels one per invocation, 16-bit ones in pairs. */
    g.group = (job->src.type == CAMPROJ_PIXEL_U8 || g.pixel_bytes % 4 == 0) ? 1 : 2;
    size_t limit = vk->props.limits.maxStorageBufferRange;
    if (vk->max_allocation && limit > vk->max_allocation)
        limit = (size_t)vk->max_allocation;
    g.limit = limit < CP_VK_REMAP_TILE_BYTES ? limit : CP_VK_REMAP_TILE_BYTES;
    /* Test hook CAMPROJ_TEST_VULKAN_TILE_BYTES: a smaller cap (at least a few pixels'
     * taps), so that tests reach the tiling paths with small images. */
    const char *cap = cp_test_hook(CP_SETTING_TEST_VULKAN_TILE_BYTES);
    if (cap) {
        size_t bytes = (size_t)strtoull(cap, NULL, 10);
        if (bytes >= 4096 && bytes < g.limit)
            g.limit = bytes;
    }
    g.max_image = vk->props.limits.maxImageDimension2D;
    g.texel_bytes = job->src.scalar_size * (job->src.channels == 1 ? 1 : 4);
    return g;
}

static geometry geometry_for(const cp_vk *vk, const cp_remap_job *job, bool image)
{
    geometry g = geometry_of(vk, job);
    if (image) {
        g.format = image_format(vk, job->src.type, job->src.channels);
        g.image = g.format != VK_FORMAT_UNDEFINED;
        if (!g.image)
            cp_log(vk->ctx, CAMPROJ_LOG_DEBUG,
                   "vulkan: the device cannot sample this pixel format; remap from buffers");
    }
    return g;
}

/* The source box the taps of destination rectangle `t` read (inside the image), with a
 * pixel of margin for the float positions a fused kernel computes itself. */
static void source_box(const geometry *g, cp_vk_tile *t)
{
    const cp_remap_job *job = g->job;
    const int64_t w = (int64_t)job->src.width, h = (int64_t)job->src.height;
    if (g->map_x == NULL) {
        t->src_x0 = t->src_y0 = 0;
        t->src_w = (uint32_t)w, t->src_h = (uint32_t)h;
        return;
    }
    int lo = job->interpolation == CAMPROJ_INTERPOLATION_BICUBIC ? -2 : -1;
    int hi = job->interpolation == CAMPROJ_INTERPOLATION_BICUBIC ? 3 : 2;
    bool replicate = job->border == CAMPROJ_BORDER_REPLICATE;
    int64_t x0 = INT64_MAX, y0 = INT64_MAX, x1 = INT64_MIN, y1 = INT64_MIN;
    for (size_t r = t->dst_r0; r < (size_t)t->dst_r0 + t->dst_h; r++) {
        const float *xs = g->map_x + r * g->map_stride, *ys = g->map_y + r * g->map_stride;
        for (size_t c = t->dst_c0; c < (size_t)t->dst_c0 + t->dst_w; c++) {
            float x = xs[c * g->map_step], y = ys[c * g->map_step];
            if (isnan(x) || isnan(y))
                continue; /* no source; an infinity is a position far outside */
            x = fminf(fmaxf(x, -16.0f), (float)w + 16.0f);
            y = fminf(fmaxf(y, -16.0f), (float)h + 16.0f);
            int64_t ax = (int64_t)floorf(x) + lo, bx = (int64_t)floorf(x) + hi;
            int64_t ay = (int64_t)floorf(y) + lo, by = (int64_t)floorf(y) + hi;
            if (replicate) {
                ax = ax < 0 ? 0 : (ax >= w ? w - 1 : ax), bx = bx < 0 ? 0 : (bx >= w ? w - 1 : bx);
                ay = ay < 0 ? 0 : (ay >= h ? h - 1 : ay), by = by < 0 ? 0 : (by >= h ? h - 1 : by);
            } else {
                ax = ax < 0 ? 0 : ax, ay = ay < 0 ? 0 : ay;
                bx = bx >= w ? w - 1 : bx, by = by >= h ? h - 1 : by;
                if (ax > bx || ay > by)
                    continue; /* every tap outside: border value, nothing read */
            }
            x0 = ax < x0 ? ax : x0, x1 = bx > x1 ? bx : x1;
            y0 = ay < y0 ? ay : y0, y1 = by > y1 ? by : y1;
        }
    }
    if (x0 > x1) {
        t->src_x0 = t->src_y0 = t->src_w = t->src_h = 0;
        return;
    }
    t->src_x0 = (uint32_t)x0, t->src_y0 = (uint32_t)y0;
    t->src_w = (uint32_t)(x1 - x0 + 1), t->src_h = (uint32_t)(y1 - y0 + 1);
}

static bool tile_fits(const cp_vk *vk, const geometry *g, const cp_vk_tile *t)
{
    const VkPhysicalDeviceLimits *lim = &vk->props.limits;
    size_t local = vk->local_size[g->image ? CP_VK_SHADER_REMAP_IMAGE : CP_VK_SHADER_REMAP];
    size_t groups = ((size_t)t->dst_w + g->group - 1) / g->group;
    if ((groups + local - 1) / local > lim->maxComputeWorkGroupCount[0] ||
        t->dst_h > lim->maxComputeWorkGroupCount[1])
        return false;
    if (dst_pitch_words(g, t->dst_w) * 4 * t->dst_h > g->limit)
        return false;
    if ((size_t)t->dst_w * t->dst_h * 2 * sizeof(float) > g->limit)
        return false;
    if (g->image && (t->src_w > g->max_image || t->src_h > g->max_image))
        return false;
    return tile_pitch(g, t->src_w) * t->src_h <= g->limit;
}

static camproj_status plan_push(cp_vk_remap_plan *p, const cp_vk_tile *t)
{
    if (p->n == p->cap) {
        size_t cap = p->cap ? 2 * p->cap : 4;
        cp_vk_tile *grown = realloc(p->tiles, cap * sizeof *grown);
        if (grown == NULL)
            return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot grow the tile plan");
        p->tiles = grown;
        p->cap = cap;
    }
    p->tiles[p->n++] = *t;
    return CAMPROJ_OK;
}

/* Splits `t` (rows first, then columns) until every part fits. The source box only
 * shrinks with the rectangle, so this ends, at worst at single pixels whose few taps
 * always fit. */
static camproj_status plan_rect(const cp_vk *vk, const geometry *g, cp_vk_tile t,
                                bool whole_source_fits, cp_vk_remap_plan *p)
{
    if (whole_source_fits) {
        t.src_x0 = t.src_y0 = 0;
        t.src_w = (uint32_t)g->job->src.width, t.src_h = (uint32_t)g->job->src.height;
    } else {
        source_box(g, &t);
    }
    if (tile_fits(vk, g, &t))
        return plan_push(p, &t);
    cp_vk_tile a = t, b = t;
    if (t.dst_h > 1) {
        a.dst_h = t.dst_h / 2;
        b.dst_r0 = t.dst_r0 + a.dst_h, b.dst_h = t.dst_h - a.dst_h;
    } else if (t.dst_w > 1) {
        a.dst_w = t.dst_w / 2;
        b.dst_c0 = t.dst_c0 + a.dst_w, b.dst_w = t.dst_w - a.dst_w;
    } else {
        return cp_error(CAMPROJ_ERROR_UNSUPPORTED,
                        "one destination pixel needs more than a storage buffer can bind");
    }
    CP_TRY(plan_rect(vk, g, a, whole_source_fits, p));
    return plan_rect(vk, g, b, whole_source_fits, p);
}

static void plan_free(cp_vk *vk, cp_vk_remap_plan *p)
{
    if (p == NULL)
        return;
    for (size_t i = 0; i < p->n; i++)
        cp_vk_buffer_destroy(vk, &p->tiles[i].map);
    free(p->tiles);
    free(p);
}

/* The plan for a job; `map_*` (a host map) is needed only when the source is too large
 * for one binding. */
static camproj_status plan_make(cp_vk *vk, const cp_remap_job *job, const float *map_x,
                                const float *map_y, size_t map_step, size_t map_stride,
                                cp_vk_remap_plan **out)
{
    *out = NULL;
    geometry g = geometry_for(vk, job, image_source_wanted(job));
    g.map_x = map_x, g.map_y = map_y, g.map_step = map_step, g.map_stride = map_stride;
    cp_vk_tile whole;
    memset(&whole, 0, sizeof whole);
    whole.dst_w = (uint32_t)job->dst.width, whole.dst_h = (uint32_t)job->dst.height;
    whole.src_w = (uint32_t)job->src.width, whole.src_h = (uint32_t)job->src.height;
    bool fits = tile_pitch(&g, job->src.width) * job->src.height <= g.limit &&
                (!g.image || (job->src.width <= g.max_image && job->src.height <= g.max_image));
    if (!fits && map_x == NULL)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "internal: a source larger than a binding needs a map to plan tiles");
    cp_vk_remap_plan *p = calloc(1, sizeof *p);
    if (p == NULL)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate a tile plan");
    p->image_source = g.image;
    camproj_status s = plan_rect(vk, &g, whole, fits, p);
    if (s != CAMPROJ_OK) {
        plan_free(vk, p);
        return s;
    }
    if (p->n > 1)
        cp_log(vk->ctx, CAMPROJ_LOG_DEBUG, "vulkan: remap in %zu tiles", p->n);
    *out = p;
    return CAMPROJ_OK;
}

static uint32_t remap_variant(const cp_remap_job *job, uint32_t map_form)
{
    uint32_t v = CP_VK_VARIANT_REMAP(job->src.type, job->src.channels, job->interpolation,
                                     job->border, map_form);
    if (map_form == CP_MAP_FUSED)
        v |= CP_VK_VARIANT_CAMERA(job->camera.model, job->camera.lens, job->camera.flags);
    return v;
}

typedef struct exec {
    cp_vk *vk;
    const cp_remap_job *job;
    geometry g;
    uint32_t map_form;
    cp_vk_stream *stream;
    cp_vk_shader_id kernel;
    VkPipeline pipeline;
    uint64_t kernel_ticks;
    /* Image source: the stream's image (as large as the largest tile) and descriptor set. */
    cp_vk_image *image;
    VkDescriptorSet set;
} exec;

static void copy_rows(unsigned char *dst, size_t dst_pitch, const unsigned char *src,
                      size_t src_pitch, size_t bytes, size_t rows)
{
    for (size_t r = 0; r < rows; r++)
        memcpy(dst + r * dst_pitch, src + r * src_pitch, bytes);
}

static camproj_status stage_tile(exec *e, cp_vk_slot *slot, const cp_vk_tile *t)
{
    cp_vk *vk = e->vk;
    const cp_remap_job *job = e->job;
    const geometry *g = &e->g;
    size_t src_pitch = tile_pitch(g, t->src_w);
    if (t->src_w > 0) {
        CP_TRY(cp_vk_buffer_reserve(vk, &slot->staging[TILE_SOURCE], src_pitch * t->src_h,
                                    CP_VK_MEMORY_UPLOAD));
        const unsigned char *first =
            cp_image_row(&job->src, t->src_y0) + (size_t)t->src_x0 * g->pixel_bytes;
        if (g->image && job->src.channels == 3) {
            /* RGB to RGBA texels; the fourth channel is never read. */
            size_t scalar = job->src.scalar_size;
            unsigned char *out = slot->staging[TILE_SOURCE].mapped;
            for (size_t r = 0; r < t->src_h; r++) {
                const unsigned char *in = first + r * job->src.stride;
                unsigned char *o = out + r * src_pitch;
                for (size_t x = 0; x < t->src_w; x++) {
                    memcpy(o + x * 4 * scalar, in + x * 3 * scalar, 3 * scalar);
                    memset(o + x * 4 * scalar + 3 * scalar, 0, scalar);
                }
            }
        } else {
            copy_rows(slot->staging[TILE_SOURCE].mapped, src_pitch, first, job->src.stride,
                      (size_t)t->src_w * g->pixel_bytes, t->src_h);
        }
    }
    if (job->source == CP_REMAP_FROM_MAP) {
        size_t floats = job->map_step == 2 ? 2 : 1;
        size_t row = (size_t)t->dst_w * floats * sizeof(float);
        size_t stride = job->map_stride * sizeof(float);
        size_t first = (size_t)t->dst_r0 * job->map_stride + (size_t)t->dst_c0 * floats;
        CP_TRY(cp_vk_buffer_reserve(vk, &slot->staging[TILE_MAP], row * t->dst_h,
                                    CP_VK_MEMORY_UPLOAD));
        copy_rows(slot->staging[TILE_MAP].mapped, row, (const unsigned char *)(job->map_x + first),
                  stride, row, t->dst_h);
        if (floats == 1) {
            CP_TRY(cp_vk_buffer_reserve(vk, &slot->staging[TILE_MAP_Y], row * t->dst_h,
                                        CP_VK_MEMORY_UPLOAD));
            copy_rows(slot->staging[TILE_MAP_Y].mapped, row,
                      (const unsigned char *)(job->map_y + first), stride, row, t->dst_h);
        }
    }
    size_t dst_pitch = dst_pitch_words(g, t->dst_w) * 4;
    CP_TRY(cp_vk_buffer_reserve(vk, &slot->staging[TILE_DEST], dst_pitch * t->dst_h,
                                CP_VK_MEMORY_READBACK));
    /* TRANSPARENT keeps what the destination held. */
    if (job->border == CAMPROJ_BORDER_TRANSPARENT)
        copy_rows(slot->staging[TILE_DEST].mapped, dst_pitch,
                  cp_image_row(&job->dst, t->dst_r0) + (size_t)t->dst_c0 * g->pixel_bytes,
                  job->dst.stride, (size_t)t->dst_w * g->pixel_bytes, t->dst_h);
    return CAMPROJ_OK;
}

/* The tile into the call's image: its old contents are discarded (UNDEFINED), the copy
 * lands in TRANSFER_DST layout, and the kernel reads it in SHADER_READ_ONLY layout. */
static void record_image_upload(exec *e, cp_vk_slot *slot, const cp_vk_tile *t)
{
    cp_vk *vk = e->vk;
    VkImageMemoryBarrier to_copy = {.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER,
                                    .srcAccessMask = VK_ACCESS_SHADER_READ_BIT,
                                    .dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
                                    .oldLayout = VK_IMAGE_LAYOUT_UNDEFINED,
                                    .newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                    .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                                    .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                                    .image = e->image->image,
                                    .subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}};
    vk->fn.vkCmdPipelineBarrier(slot->cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                                VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, NULL, 0, NULL, 1, &to_copy);
    if (t->src_w > 0) {
        VkBufferImageCopy region = {.bufferOffset = 0,
                                    .bufferRowLength = t->src_w,
                                    .bufferImageHeight = t->src_h,
                                    .imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1},
                                    .imageOffset = {0, 0, 0},
                                    .imageExtent = {t->src_w, t->src_h, 1}};
        vk->fn.vkCmdCopyBufferToImage(slot->cmd, slot->staging[TILE_SOURCE].buffer, e->image->image,
                                      VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    }
    VkImageMemoryBarrier to_read = to_copy;
    to_read.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    to_read.dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
    to_read.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    to_read.newLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    vk->fn.vkCmdPipelineBarrier(slot->cmd, VK_PIPELINE_STAGE_TRANSFER_BIT,
                                VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0, NULL, 0, NULL, 1,
                                &to_read);
}

static camproj_status record_tile(exec *e, cp_vk_slot *slot, const cp_vk_tile *t)
{
    cp_vk *vk = e->vk;
    const cp_remap_job *job = e->job;
    cp_vk_stream *stream = e->stream;
    VkDescriptorBufferInfo dummy = {vk->dummy.buffer, 0, VK_WHOLE_SIZE};
    VkDescriptorBufferInfo infos[CP_BINDING_COUNT];
    for (int i = 0; i < CP_BINDING_COUNT; i++)
        infos[i] = dummy;
    infos[CP_BINDING_PARAMS] = (VkDescriptorBufferInfo){stream->params.buffer, 0, VK_WHOLE_SIZE};
    if (t->src_w > 0 && !e->g.image)
        infos[cp_vk_array_binding[TILE_SOURCE]] =
            (VkDescriptorBufferInfo){slot->staging[TILE_SOURCE].buffer, 0,
                                     (VkDeviceSize)(tile_pitch(&e->g, t->src_w) * t->src_h)};
    if (job->source == CP_REMAP_FROM_MAP) {
        infos[cp_vk_array_binding[TILE_MAP]] =
            (VkDescriptorBufferInfo){slot->staging[TILE_MAP].buffer, 0, VK_WHOLE_SIZE};
        if (e->map_form == CP_MAP_PLANAR)
            infos[cp_vk_array_binding[TILE_MAP_Y]] =
                (VkDescriptorBufferInfo){slot->staging[TILE_MAP_Y].buffer, 0, VK_WHOLE_SIZE};
    } else if (e->map_form == CP_MAP_INTERLEAVED) {
        infos[cp_vk_array_binding[TILE_MAP]] =
            (VkDescriptorBufferInfo){t->map.buffer, 0, VK_WHOLE_SIZE};
    }
    infos[cp_vk_array_binding[TILE_DEST]] =
        (VkDescriptorBufferInfo){slot->staging[TILE_DEST].buffer, 0,
                                 (VkDeviceSize)(dst_pitch_words(&e->g, t->dst_w) * 4 * t->dst_h)};
    VkDescriptorSet set = e->g.image ? e->set : slot->set;
    VkWriteDescriptorSet writes[CP_BINDING_COUNT];
    for (uint32_t i = 0; i < CP_BINDING_COUNT; i++)
        writes[i] = (VkWriteDescriptorSet){.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET,
                                           .dstSet = set,
                                           .dstBinding = i,
                                           .descriptorCount = 1,
                                           .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                           .pBufferInfo = &infos[i]};
    VkDescriptorImageInfo image_info = {VK_NULL_HANDLE,
                                        e->g.image ? e->image->view : VK_NULL_HANDLE,
                                        VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    if (e->g.image) {
        VkWriteDescriptorSet *source = &writes[cp_vk_array_binding[TILE_SOURCE]];
        source->descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        source->pBufferInfo = NULL;
        source->pImageInfo = &image_info;
    }
    vk->fn.vkUpdateDescriptorSets(vk->device, CP_BINDING_COUNT, writes, 0, NULL);

    cp_remap_dispatch pc = {
        .src_width = (uint32_t)job->src.width,
        .src_height = (uint32_t)job->src.height,
        .tile_x0 = t->src_x0,
        .tile_y0 = t->src_y0,
        .tile_width = t->src_w ? t->src_w : 1u,
        .tile_height = t->src_h ? t->src_h : 1u,
        .tile_pitch = (uint32_t)tile_pitch(&e->g, t->src_w),
        .dst_col0 = t->dst_c0,
        .dst_row0 = t->dst_r0,
        .dst_width = t->dst_w,
        .dst_pitch = (uint32_t)dst_pitch_words(&e->g, t->dst_w),
        .map_pitch = t->dst_w * (e->map_form == CP_MAP_INTERLEAVED ? 2u : 1u),
        .border0 = job->border_value[0],
        .border1 = job->border_value[1],
        .border2 = job->border_value[2],
        .border3 = job->border_value[3],
    };
    CP_TRY(cp_vk_slot_begin(vk, stream, 0));
    if (e->g.image)
        record_image_upload(e, slot, t);
    size_t local = vk->local_size[e->kernel];
    size_t groups = ((size_t)t->dst_w + e->g.group - 1) / e->g.group;
    cp_vk_dispatch_info d = {.kernel = e->kernel,
                             .pipeline = e->pipeline,
                             .set = set,
                             .push = &pc,
                             .push_bytes = sizeof pc,
                             .groups_x = (uint32_t)((groups + local - 1) / local),
                             .groups_y = t->dst_h};
    cp_vk_slot_dispatch(vk, stream, 0, &d);
    return CAMPROJ_OK;
}

/* One tile, start to end: stage, record, submit, wait, read back. Tiles run one after the
 * other (an image-source call reuses one image for all of them). */
static camproj_status run_tile(exec *e, const cp_vk_tile *t)
{
    cp_vk *vk = e->vk;
    cp_vk_slot *slot = &e->stream->slots[0];
    CP_TRY(stage_tile(e, slot, t));
    CP_TRY(record_tile(e, slot, t));
    CP_TRY(cp_vk_slot_submit(vk, e->stream, 0));
    cp_vk_ticks ticks;
    CP_TRY(cp_vk_slot_wait(vk, e->stream, 0, &ticks));
    if (ticks.valid)
        e->kernel_ticks += ticks.end - ticks.begin;
    const geometry *g = &e->g;
    copy_rows(cp_image_row(&e->job->dst, t->dst_r0) + (size_t)t->dst_c0 * g->pixel_bytes,
              e->job->dst.stride, slot->staging[TILE_DEST].mapped, dst_pitch_words(g, t->dst_w) * 4,
              (size_t)t->dst_w * g->pixel_bytes, t->dst_h);
    return CAMPROJ_OK;
}

/* The image-source call's image, sized for its largest tile, and its descriptor set. */
static camproj_status image_resources_create(exec *e, const cp_vk_remap_plan *plan)
{
    cp_vk *vk = e->vk;
    cp_vk_stream *st = e->stream;
    uint32_t w = 1, h = 1;
    for (size_t i = 0; i < plan->n; i++) {
        w = plan->tiles[i].src_w > w ? plan->tiles[i].src_w : w;
        h = plan->tiles[i].src_h > h ? plan->tiles[i].src_h : h;
    }
    bool fits = st->image.image && st->image_format == e->g.format && st->image.width >= w &&
                st->image.height >= h;
    if (!fits) {
        cp_vk_image_destroy(vk, &st->image);
        CP_TRY(cp_vk_image_create(vk, e->g.format, w, h, &st->image));
        st->image_format = e->g.format;
    }
    if (st->image_pool == VK_NULL_HANDLE) {
        VkDescriptorPoolSize sizes[2] = {
            {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, CP_BINDING_COUNT - 1}, /* all but the source */
            {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1},
        };
        VkDescriptorPoolCreateInfo dp = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO,
                                         .maxSets = 1,
                                         .poolSizeCount = 2,
                                         .pPoolSizes = sizes};
        CP_VK_CHECK(vk, vk->fn.vkCreateDescriptorPool(vk->device, &dp, NULL, &st->image_pool));
        VkDescriptorSetAllocateInfo alloc = {.sType =
                                                 VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO,
                                             .descriptorPool = st->image_pool,
                                             .descriptorSetCount = 1,
                                             .pSetLayouts = &vk->set_layouts[CP_VK_LAYOUT_IMAGE]};
        CP_VK_CHECK(vk, vk->fn.vkAllocateDescriptorSets(vk->device, &alloc, &st->image_set));
    }
    e->image = &st->image;
    e->set = st->image_set;
    return CAMPROJ_OK;
}

static camproj_status execute(cp_vk *vk, const cp_remap_job *job, const cp_vk_remap_plan *plan,
                              uint32_t map_form)
{
    CP_TRY(cp_vk_check_alive(vk));
    exec e;
    memset(&e, 0, sizeof e);
    e.vk = vk;
    e.job = job;
    e.g = geometry_for(vk, job, plan->image_source);
    e.map_form = map_form;
    e.kernel = e.g.image ? CP_VK_SHADER_REMAP_IMAGE : CP_VK_SHADER_REMAP;
    CP_TRY(cp_vk_pipeline_get(vk, e.kernel, remap_variant(job, map_form), &e.pipeline));
    CP_TRY(cp_vk_stream_acquire(vk, &e.stream));
    camproj_status s = e.g.image ? image_resources_create(&e, plan) : CAMPROJ_OK;
    if (s == CAMPROJ_OK) {
        cp_gpu_pack(&job->camera, &job->ideal, e.stream->params.mapped);
        for (size_t i = 0; i < plan->n && s == CAMPROJ_OK; i++)
            s = run_tile(&e, &plan->tiles[i]);
    }
    cp_vk_stream_release(vk, e.stream);
    if (s == CAMPROJ_OK)
        cp_set_last_kernel_time(cp_vk_ticks_to_ns(vk, e.kernel_ticks));
    return s;
}

camproj_status cp_vk_remap(camproj_context *ctx, const cp_remap_job *job)
{
    cp_vk *vk = cp_vk_of(ctx);
    if (job->source != CP_REMAP_FROM_MAP) {
        const cp_vk_remap_plan *plan = job->resident;
        return execute(vk, job, plan, plan->resident_maps ? CP_MAP_INTERLEAVED : CP_MAP_FUSED);
    }
    cp_vk_remap_plan *plan;
    CP_TRY(plan_make(vk, job, job->map_x, job->map_y, job->map_step, job->map_stride, &plan));
    camproj_status s =
        execute(vk, job, plan, job->map_step == 2 ? CP_MAP_INTERLEAVED : CP_MAP_PLANAR);
    plan_free(vk, plan);
    return s;
}

/* An undistorter: the plan, and for map undistorters each tile's map in device memory
 * (written once here, read by every frame). */
camproj_status cp_vk_undistorter_create(camproj_context *ctx, const cp_remap_job *job,
                                        const float *map_xy, bool keep_map, void **out)
{
    cp_vk *vk = cp_vk_of(ctx);
    *out = NULL;
    if (job->source == CP_REMAP_FUSED)
        CP_TRY(cp_vk_check_float_range(&job->camera, &job->ideal));
    cp_vk_remap_plan *plan;
    size_t stride = 2 * job->dst.width;
    CP_TRY(plan_make(vk, job, map_xy, map_xy + 1, 2, stride, &plan));
    plan->resident_maps = keep_map;
    camproj_status s = CAMPROJ_OK;
    for (size_t i = 0; i < plan->n && keep_map && s == CAMPROJ_OK; i++) {
        cp_vk_tile *t = &plan->tiles[i];
        size_t row = (size_t)t->dst_w * 2 * sizeof(float), bytes = row * t->dst_h;
        float *packed = malloc(bytes);
        if (packed == NULL) {
            s = cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate %zu bytes", bytes);
            break;
        }
        copy_rows((unsigned char *)packed, row,
                  (const unsigned char *)(map_xy + (size_t)t->dst_r0 * stride + 2 * t->dst_c0),
                  stride * sizeof(float), row, t->dst_h);
        s = cp_vk_buffer_create(vk, bytes, CP_VK_MEMORY_DEVICE, &t->map);
        if (s == CAMPROJ_OK)
            s = cp_vk_upload(vk, &t->map, packed, bytes);
        free(packed);
    }
    if (s != CAMPROJ_OK) {
        plan_free(vk, plan);
        return s;
    }
    *out = plan;
    return CAMPROJ_OK;
}

void cp_vk_undistorter_destroy(camproj_context *ctx, void *data)
{
    plan_free(cp_vk_of(ctx), data);
}
