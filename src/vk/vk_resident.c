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
    size_t bytes = m * 3 * sizeof(float);
    float *packed = malloc(bytes);
    if (packed == NULL)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate %zu bytes", bytes);
    pack_points(in, first, m, packed);
    camproj_status s = cp_vk_upload(vk, seg, packed, bytes);
    free(packed);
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
    CP_TRY(cp_vk_check_alive(vk));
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
