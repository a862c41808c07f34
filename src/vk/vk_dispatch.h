/* Internal: one kernel over arrays of any length, in chunks that respect the device's
 * limits, with host staging overlapped with the device's work. */
#ifndef CAMPROJ_VK_DISPATCH_H
#define CAMPROJ_VK_DISPATCH_H

#include "vk/vk_internal.h"

/* Points in device memory (vk_resident.c): packed float32 xyz in segments that each fit
 * one storage-buffer binding. */
typedef struct cp_vk_resident {
    size_t count;
    size_t segment_points;
    size_t n_segments;
    cp_vk_buffer *segments;
} cp_vk_resident;

/* The depth kernels' z-buffer band (vk_depth.c), bound at OUT0, OUT1 and STATUS in place of
 * arrays; a VK_NULL_HANDLE buffer binds the dummy. */
typedef struct cp_vk_zbuffer_band {
    VkBuffer keys, index, hits;
    uint32_t width, height, row0, rows, radius, mode; /* cp_dispatch's zb_* */
    float min_depth, max_depth;
} cp_vk_zbuffer_band;

typedef struct cp_vk_run {
    cp_vk_shader_id kernel;
    cp_camera camera;
    cp_rectify rectify;
    size_t count;
    /* The caller's arrays, by CP_VK_* slot; data NULL when absent. */
    cp_view arrays[CP_VK_ARRAYS];
    /* Replaces arrays[CP_VK_IN0] when not NULL. */
    const cp_vk_resident *resident;
    uint32_t max_iterations;
    float tolerance;
    /* Image kernels: elements per row; chunks then start at whole rows. 0 otherwise. */
    uint32_t row_width;
    /* The depth kernels: the band they write. */
    const cp_vk_zbuffer_band *zbuffer;
} cp_vk_run;

camproj_status cp_vk_execute(cp_vk *vk, const cp_vk_run *run, cp_counts counts);

#endif
