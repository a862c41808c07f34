/**
 * @file camproj/vulkan.h
 * @brief Interoperation with an application's own Vulkan objects.
 *
 * Include this header (it includes <vulkan/vulkan.h>) to hand camproj an existing
 * instance, device and queue, or to get the Vulkan objects a context created, for example
 * to share the device with a renderer. camproj itself never links against libvulkan.
 *
 * Requirements on an imported device: Vulkan 1.1 or newer (instance and device), a queue
 * with compute support, and the feature storageBuffer8BitAccess enabled (core in 1.2, or
 * VK_KHR_8bit_storage). VK_EXT_external_memory_host is used when the caller says it
 * enabled it.
 *
 * Ownership: imported objects stay the caller's. They must outlive the context and are
 * never destroyed by camproj. Thread-safety: camproj submits to the imported queue from
 * whichever thread makes a bulk call; if the application uses the same queue, it supplies
 * lock_queue/unlock_queue, which camproj calls around every vkQueueSubmit and
 * vkQueueWaitIdle. Kernels are compiled (vkCreateComputePipelines) on the calling threads
 * and, right after creation, on a thread of the context's own
 * (camproj_context_options::vulkan_compile_on_create); it never touches the queue.
 */
#ifndef CAMPROJ_VULKAN_H
#define CAMPROJ_VULKAN_H

#include <stdbool.h>
#include <vulkan/vulkan.h>

#include "camproj/context.h"

#ifdef __cplusplus
extern "C" {
#endif

/** The caller's Vulkan objects for camproj_context_options::vulkan_import. */
typedef struct camproj_vulkan_import {
    PFN_vkGetInstanceProcAddr get_instance_proc_addr; /**< required */
    VkInstance instance;                              /**< required */
    VkPhysicalDevice physical_device;                 /**< required */
    VkDevice device;                                  /**< required */
    VkQueue queue;                                    /**< required, supports compute */
    uint32_t queue_family;                            /**< family of `queue` */
    /** The caller enabled storageBuffer8BitAccess on the device (required; camproj
     *  cannot query what was enabled). */
    int storage_buffer_8bit_access_enabled;
    /** The caller enabled VK_EXT_external_memory_host on the device. */
    bool external_memory_host_enabled;
    /** Optional pipeline cache to create camproj's pipelines with. camproj uses it from
     *  several threads (the calls' and its kernel warm-up thread's), so it must not have
     *  been created with VK_PIPELINE_CACHE_CREATE_EXTERNALLY_SYNCHRONIZED_BIT. */
    VkPipelineCache pipeline_cache;
    /** Optional queue lock, both or neither. */
    void (*lock_queue)(void *user_data, VkQueue queue);
    void (*unlock_queue)(void *user_data, VkQueue queue);
    void *lock_user_data;
} camproj_vulkan_import;

/** The Vulkan objects behind a context (imported or created by camproj). */
typedef struct camproj_vulkan_handles {
    PFN_vkGetInstanceProcAddr get_instance_proc_addr;
    VkInstance instance;
    VkPhysicalDevice physical_device;
    VkDevice device;
    VkQueue queue;
    uint32_t queue_family;
} camproj_vulkan_handles;

/**
 * Returns the Vulkan objects of a Vulkan context; UNSUPPORTED for another backend. The
 * objects stay owned by the context. An application submitting to the returned queue
 * must not do so while a camproj call on this context is running.
 */
CAMPROJ_API camproj_status camproj_context_get_vulkan_handles(const camproj_context *ctx,
                                                          camproj_vulkan_handles *out);

#ifdef __cplusplus
}
#endif

#endif
