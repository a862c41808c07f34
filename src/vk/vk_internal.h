/* Internal: the Vulkan backend's state, shared by the files of src/vk/.
 *
 *   vk_kernels.h    the list of compute kernels (ids, build list, tuning)
 *   vk_layout.h     the data the kernels read, in C (camera block, push constants)
 *   vk_loader.c     the loader and function tables
 *   vk_device.c     instance, device choice or import, validation messages, limits
 *   vk_backend.c    the backend's ops table, context info and teardown
 *   vk_memory.c     buffers and images: staging, device-local, imported host memory
 *   vk_pipelines.c  descriptor-set and pipeline layouts, and the compute pipelines of
 *                   each kernel variant, each made on its first use and kept
 *   vk_stream.c     per-call command buffers, descriptor sets and staging ("streams"),
 *                   and the one submission path every kernel goes through
 *   vk_dispatch.c   chunked execution of one kernel over arrays of any size
 *   vk_points.c     the bulk operations of points.h on top of vk_dispatch.c
 *   vk_maps.c       undistortion maps on top of vk_dispatch.c
 *   vk_resident.c   points kept in device memory across calls
 *   vk_remap.c      remap and undistorters, in tiles of any image size
 *   vk_stub.c       built instead of all of these without the backend
 */
#ifndef CAMPROJ_VK_INTERNAL_H
#define CAMPROJ_VK_INTERNAL_H

#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>

#include "api/context_internal.h"
#include "camproj/vulkan.h"
#include "vk/vk_kernels.h"
#include "vk/vk_layout.h"
#include "vk/vk_loader.h"

/* Logs a failed Vulkan call and returns its status from the enclosing function. */
#define CP_VK_CHECK(vkb, call)                                                                     \
    do {                                                                                           \
        VkResult cp_vk_r_ = (call);                                                                \
        if (cp_vk_r_ != VK_SUCCESS)                                                                \
            return cp_vk_fail((vkb), cp_vk_r_, #call);                                             \
    } while (0)

typedef struct cp_vk_buffer {
    VkBuffer buffer;
    VkDeviceMemory memory;
    VkDeviceSize size;
    void *mapped; /* host-visible buffers only */
} cp_vk_buffer;

/* A sampled 2D image of one mip level (the remap kernel's image source). */
typedef struct cp_vk_image {
    VkImage image;
    VkDeviceMemory memory;
    VkImageView view;
    uint32_t width, height;
} cp_vk_image;

typedef enum cp_vk_memory_use {
    CP_VK_MEMORY_UPLOAD,   /* host writes, device reads once */
    CP_VK_MEMORY_READBACK, /* device writes, host reads (cached if possible) */
    CP_VK_MEMORY_DEVICE,   /* device-local; host-visible too when the device offers it */
} cp_vk_memory_use;

/* The arrays a kernel reads and writes, each at its own binding of set 0 (camproj_gpu.h)
 * and, when staged, through its own staging buffer of a slot. */
#define CP_VK_ARRAY_LIST(X)                                                                        \
    X(IN0, CP_BINDING_IN0)                                                                         \
    X(IN1, CP_BINDING_IN1)                                                                         \
    X(OUT0, CP_BINDING_OUT0)                                                                       \
    X(OUT1, CP_BINDING_OUT1)                                                                       \
    X(STATUS, CP_BINDING_STATUS)

typedef enum cp_vk_array {
#define CP_VK_ARRAY_ID(name, binding) CP_VK_##name,
    CP_VK_ARRAY_LIST(CP_VK_ARRAY_ID)
#undef CP_VK_ARRAY_ID
        CP_VK_ARRAYS
} cp_vk_array;

/* The descriptor binding of each array. */
static const uint32_t cp_vk_array_binding[CP_VK_ARRAYS] = {
#define CP_VK_ARRAY_BINDING(name, binding) [CP_VK_##name] = binding,
    CP_VK_ARRAY_LIST(CP_VK_ARRAY_BINDING)
#undef CP_VK_ARRAY_BINDING
};

/* One submission in flight: its command buffer, fence, descriptor set and staging. */
typedef struct cp_vk_slot {
    VkCommandBuffer cmd;
    VkFence fence;
    VkDescriptorSet set;
    cp_vk_buffer staging[CP_VK_ARRAYS]; /* by array: what that binding reads or writes */
    cp_vk_buffer counts;                /* CP_STATUS_SLOTS uints */
    bool pending;                       /* submitted, not yet waited for */
    bool timed;                         /* its dispatch is between two timestamps */
    size_t first;                       /* dispatch kernels: the chunk's first element */
    size_t count;
} cp_vk_slot;

#define CP_VK_SLOTS 2

/* Everything one call needs for itself; pooled so that concurrent calls never share. */
typedef struct cp_vk_stream {
    VkCommandPool pool;
    VkDescriptorPool descriptor_pool;
    VkQueryPool queries; /* 2 timestamps per slot, or VK_NULL_HANDLE */
    cp_vk_buffer params; /* cp_gpu_params */
    cp_vk_slot slots[CP_VK_SLOTS];
    /* The image-source remap's image and descriptor set, kept for the next call that
     * fits (same format, no larger), so that a stream of frames allocates nothing. */
    cp_vk_image image;
    VkFormat image_format;
    VkDescriptorPool image_pool;
    VkDescriptorSet image_set;
    /* A Vulkan call on the stream's objects failed (a wait, a reset): it is destroyed on
     * release instead of being reused in an unknown state. */
    bool broken;
    struct cp_vk_stream *next;
} cp_vk_stream;

typedef struct cp_vk_pipeline_variant {
    uint32_t key;
    VkPipeline pipeline; /* VK_NULL_HANDLE while a thread compiles it */
} cp_vk_pipeline_variant;

typedef struct cp_vk {
    camproj_context *ctx;
    cp_vk_functions fn;
    VkInstance instance;
    VkPhysicalDevice physical_device;
    VkDevice device;
    VkQueue queue;
    uint32_t queue_family;
    bool owns_instance;
    bool owns_device;
    VkDebugUtilsMessengerEXT messenger;
    bool validation;
    atomic_ullong validation_errors;

    VkPhysicalDeviceProperties props;
    VkPhysicalDeviceMemoryProperties memory;
    uint32_t api_version;
    uint32_t subgroup_size;
    bool host_import;
    /* shaderInt64 and shaderBufferInt64Atomics enabled: depth images in one pass
     * (depth64.comp) instead of two (depth32.comp). */
    bool int64_atomics;
    VkDeviceSize import_alignment;
    VkDeviceSize max_allocation; /* maxMemoryAllocationSize */
    bool timestamps;

    /* By cp_vk_set_layout: every binding a storage buffer, or (IMAGE, the image-source
     * remap kernel's) binding IN0 a sampled image with an immutable nearest sampler
     * (texelFetch only). */
    VkDescriptorSetLayout set_layouts[CP_VK_LAYOUT_COUNT];
    VkPipelineLayout pipeline_layouts[CP_VK_LAYOUT_COUNT];
    VkSampler sampler;
    /* The caller's (never written), or camproj's own kept on disk (vk_pipeline_cache.c). */
    VkPipelineCache pipeline_cache;
    bool owns_pipeline_cache;
    bool pipeline_cache_loaded; /* it started from a file */
    size_t pipelines_unsaved;   /* pipelines made since the cache was last written */
    /* Pipelines per kernel and variant key (CP_VK_VARIANT bits, camera kind): each is
     * made once, on first use, and kept until the context goes. */
    cp_vk_pipeline_variant *variants[CP_VK_SHADER_COUNT];
    size_t n_variants[CP_VK_SHADER_COUNT];
    size_t cap_variants[CP_VK_SHADER_COUNT];
    uint32_t local_size[CP_VK_SHADER_COUNT];
    uint32_t batch[CP_VK_SHADER_COUNT]; /* elements per invocation */
    pthread_mutex_t pipeline_mutex;
    /* Signalled when a pipeline being compiled (an entry whose pipeline is still
     * VK_NULL_HANDLE) is done or has failed. */
    pthread_cond_t pipeline_ready;
    /* The thread compiling the warm variants after creation (vk_pipelines.c), joined
     * before teardown; warm_cancel asks it to stop after the kernel it is compiling. */
    pthread_t warm_thread;
    bool warm_thread_started;
    atomic_bool warm_cancel;
    cp_vk_buffer dummy; /* bound where a kernel's optional array is absent */

    void (*lock_queue)(void *user_data, VkQueue queue);
    void (*unlock_queue)(void *user_data, VkQueue queue);
    void *lock_user_data;
    pthread_mutex_t queue_mutex;
    pthread_mutex_t stream_mutex;
    cp_vk_stream *free_streams;
    /* The last depth call's z-buffer (vk_depth.c), kept for the next one so that a stream
     * of frames allocates (and faults in) no device memory; under stream_mutex. */
    struct cp_vk_zbuffer_buffers *zbuffer_cache;
    atomic_bool lost;
    /* Test-only fault injection (CAMPROJ_TEST_VULKAN_FAULT, armed once the context is
     * made): "alloc" fails every later device allocation with OUT_OF_DEVICE_MEMORY,
     * "lost" every later submission with DEVICE_LOST, "unmapped" never maps device-local
     * buffers, as on a discrete GPU without resizable BAR (so uploads go through staging). */
    int fault;
    /* This context's operations: vulkan_ops, less depth_to_points where the device's
     * memory is the host's (vk_backend.c, rays_on_device). */
    cp_backend_ops ops;
} cp_vk;

enum {
    CP_VK_FAULT_NONE = 0,
    CP_VK_FAULT_ALLOC = 1,
    CP_VK_FAULT_LOST = 2,
    CP_VK_FAULT_UNMAPPED = 3
};

static inline cp_vk *cp_vk_of(const camproj_context *ctx)
{
    return (cp_vk *)ctx->backend_data;
}

/* Sets the thread's error message for a failed call and returns its status; marks the
 * device lost on VK_ERROR_DEVICE_LOST, after which every call fails the same way. */
camproj_status cp_vk_fail(cp_vk *vk, VkResult result, const char *what);
/* DEVICE_LOST once a call has lost the device (cp_vk_fail), else OK: the first check of
 * every entry point that submits work. */
camproj_status cp_vk_check_alive(cp_vk *vk);

/* vk_device.c */
camproj_status cp_vk_device_create(cp_vk *vk, const camproj_context_options *params);
camproj_status cp_vk_device_import(cp_vk *vk, const camproj_vulkan_import *import);
void cp_vk_device_destroy(cp_vk *vk);
/* camproj's name for a Vulkan device type. */
camproj_device_type cp_vk_device_type(VkPhysicalDeviceType type);

/* vk_memory.c */
camproj_status cp_vk_buffer_create(cp_vk *vk, VkDeviceSize size, cp_vk_memory_use use,
                                   cp_vk_buffer *out);
/* Wraps caller memory [data, data + size) in a buffer (VK_EXT_external_memory_host); the
 * buffer starts `*offset` bytes before `data`, at the import alignment. */
camproj_status cp_vk_buffer_import(cp_vk *vk, const void *data, size_t size, cp_vk_buffer *out,
                                   VkDeviceSize *offset);
void cp_vk_buffer_destroy(cp_vk *vk, cp_vk_buffer *buffer);
/* Grows `buffer` to at least `size` bytes (contents are not kept). */
camproj_status cp_vk_buffer_reserve(cp_vk *vk, cp_vk_buffer *buffer, VkDeviceSize size,
                                    cp_vk_memory_use use);

/* A device-local image for sampling, filled by copies (vkCmdCopyBufferToImage). */
camproj_status cp_vk_image_create(cp_vk *vk, VkFormat format, uint32_t width, uint32_t height,
                                  cp_vk_image *out);
void cp_vk_image_destroy(cp_vk *vk, cp_vk_image *image);

/* vk_pipelines.c. create makes the layouts and starts compiling the common kernels: on a
 * thread of its own, or before it returns when `compile_now` (then failing if the driver
 * cannot build them). finish_warm stops and joins that thread; teardown calls it first. */
camproj_status cp_vk_pipelines_create(cp_vk *vk, VkPipelineCache cache, bool compile_now);
void cp_vk_pipelines_finish_warm(cp_vk *vk);

/* vk_pipeline_cache.c: the on-disk pipeline cache. open makes vk->pipeline_cache (from the
 * file when a good one exists; failures leave no cache, never an error), save writes it
 * (atomically), close destroys it. */
void cp_vk_pipeline_cache_open(cp_vk *vk);
void cp_vk_pipeline_cache_save(cp_vk *vk);
void cp_vk_pipeline_cache_close(cp_vk *vk);
/* The pipeline of a kernel variant (CP_VK_VARIANT* bits, vk_kernels.h), created if this
 * is its first use. */
camproj_status cp_vk_pipeline_get(cp_vk *vk, cp_vk_shader_id id, uint32_t variant, VkPipeline *out);
/* The pipeline layout a kernel's pipelines are made with. */
VkPipelineLayout cp_vk_pipeline_layout(const cp_vk *vk, cp_vk_shader_id id);
void cp_vk_pipelines_destroy(cp_vk *vk);

/* vk_stream.c */
camproj_status cp_vk_stream_acquire(cp_vk *vk, cp_vk_stream **out);
/* Waits for every slot still pending (cp_vk_stream_drain), then gives the stream back
 * for the next call, or destroys it if it is broken. */
void cp_vk_stream_release(cp_vk *vk, cp_vk_stream *stream);
void cp_vk_streams_destroy(cp_vk *vk);
/* Frees the cached z-buffer (vk_depth.c). */
void cp_vk_depth_cache_destroy(cp_vk *vk);

/* The one submission path of every kernel, used slot by slot:
 *   cp_vk_slot_begin     begins the slot's command buffer (and resets its timestamps);
 *   ...                  the caller records its transfers and barriers;
 *   cp_vk_slot_dispatch  binds, pushes and dispatches a kernel between two timestamps,
 *                        then makes its writes visible to the host;
 *   cp_vk_slot_submit    ends the command buffer and submits it with the slot's fence;
 *   cp_vk_slot_wait      waits for the fence and resets fence and command buffer.
 * Every Vulkan result is checked; a failed wait or reset marks the stream broken. */
typedef struct cp_vk_dispatch_info {
    cp_vk_shader_id kernel;
    VkPipeline pipeline;
    VkDescriptorSet set;
    const void *push; /* push constants */
    uint32_t push_bytes;
    uint32_t groups_x, groups_y;
} cp_vk_dispatch_info;

/* The device time a waited-for slot's dispatch took: its two timestamps, in ticks. */
typedef struct cp_vk_ticks {
    bool valid;
    uint64_t begin, end;
} cp_vk_ticks;

camproj_status cp_vk_slot_begin(cp_vk *vk, cp_vk_stream *stream, int slot);
void cp_vk_slot_dispatch(cp_vk *vk, cp_vk_stream *stream, int slot,
                         const cp_vk_dispatch_info *dispatch);
camproj_status cp_vk_slot_submit(cp_vk *vk, cp_vk_stream *stream, int slot);
/* OK at once for a slot that is not pending; `ticks` may be NULL. */
camproj_status cp_vk_slot_wait(cp_vk *vk, cp_vk_stream *stream, int slot, cp_vk_ticks *ticks);
/* For error paths: waits for every pending slot, whatever went wrong before, so that
 * nothing still uses the stream's or the caller's memory when they go. */
void cp_vk_stream_drain(cp_vk *vk, cp_vk_stream *stream);
/* Device ticks to nanoseconds. */
uint64_t cp_vk_ticks_to_ns(const cp_vk *vk, uint64_t ticks);
/* vkQueueSubmit of one command buffer, under the queue's lock (and the caller's). */
camproj_status cp_vk_submit(cp_vk *vk, VkCommandBuffer cmd, VkFence fence);
/* Fills device buffer `dst` with `bytes` of `data`: directly when it is mapped, otherwise
 * through staging and a copy that later kernels see. */
camproj_status cp_vk_upload(cp_vk *vk, cp_vk_buffer *dst, const void *data, size_t bytes);

/* A transfer outside the kernels (uploads, fills, read-backs), submitted on a stream of its
 * own and waited for: `upload` (when not NULL) is copied into the slot's staging buffer,
 * reserved to `staging_bytes` of `staging_use`, before `record` records the commands;
 * `download` (when not NULL) gets the staging buffer's bytes after. */
typedef struct cp_vk_transfer_info {
    VkDeviceSize staging_bytes; /* 0: no staging */
    cp_vk_memory_use staging_use;
    const void *upload;
    void *download;
    void (*record)(cp_vk *vk, VkCommandBuffer cmd, cp_vk_buffer *staging, void *data);
    void *data;
} cp_vk_transfer_info;
camproj_status cp_vk_transfer(cp_vk *vk, const cp_vk_transfer_info *t);

/* One global memory barrier. */
void cp_vk_barrier(cp_vk *vk, VkCommandBuffer cmd, VkPipelineStageFlags from,
                   VkAccessFlags from_access, VkPipelineStageFlags to, VkAccessFlags to_access);

#endif
