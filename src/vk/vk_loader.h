/* Internal: the Vulkan loader, opened at run time.
 *
 * camproj does not link against libvulkan: a machine without a Vulkan loader must still
 * run the CPU backend, and `auto` must fall back to it. The loader is dlopen()ed when a
 * Vulkan context is created, or the caller hands over its own vkGetInstanceProcAddr, and
 * every entry point is fetched into a table (instance- and device-level pointers, so
 * device calls skip the loader's trampoline). */
#ifndef CAMPROJ_VK_LOADER_H
#define CAMPROJ_VK_LOADER_H

#include <vulkan/vulkan.h>

#include "camproj/status.h"

#define CP_VK_GLOBAL_FUNCTIONS(X)                                                                  \
    X(vkCreateInstance)                                                                            \
    X(vkEnumerateInstanceVersion)                                                                  \
    X(vkEnumerateInstanceLayerProperties)                                                          \
    X(vkEnumerateInstanceExtensionProperties)

#define CP_VK_INSTANCE_FUNCTIONS(X)                                                                \
    X(vkDestroyInstance)                                                                           \
    X(vkEnumeratePhysicalDevices)                                                                  \
    X(vkGetPhysicalDeviceProperties)                                                               \
    X(vkGetPhysicalDeviceProperties2)                                                              \
    X(vkGetPhysicalDeviceFeatures2)                                                                \
    X(vkGetPhysicalDeviceQueueFamilyProperties)                                                    \
    X(vkGetPhysicalDeviceMemoryProperties)                                                         \
    X(vkGetPhysicalDeviceFormatProperties)                                                         \
    X(vkEnumerateDeviceExtensionProperties)                                                        \
    X(vkCreateDevice)                                                                              \
    X(vkGetDeviceProcAddr)

/* Optional instance functions (extensions): NULL when absent. */
#define CP_VK_INSTANCE_OPTIONAL_FUNCTIONS(X)                                                       \
    X(vkCreateDebugUtilsMessengerEXT)                                                              \
    X(vkDestroyDebugUtilsMessengerEXT)

#define CP_VK_DEVICE_FUNCTIONS(X)                                                                  \
    X(vkDestroyDevice)                                                                             \
    X(vkGetDeviceQueue)                                                                            \
    X(vkDeviceWaitIdle)                                                                            \
    X(vkCreateBuffer)                                                                              \
    X(vkDestroyBuffer)                                                                             \
    X(vkGetBufferMemoryRequirements)                                                               \
    X(vkAllocateMemory)                                                                            \
    X(vkFreeMemory)                                                                                \
    X(vkBindBufferMemory)                                                                          \
    X(vkMapMemory)                                                                                 \
    X(vkUnmapMemory)                                                                               \
    X(vkCreateShaderModule)                                                                        \
    X(vkDestroyShaderModule)                                                                       \
    X(vkCreateDescriptorSetLayout)                                                                 \
    X(vkDestroyDescriptorSetLayout)                                                                \
    X(vkCreatePipelineLayout)                                                                      \
    X(vkDestroyPipelineLayout)                                                                     \
    X(vkCreatePipelineCache)                                                                       \
    X(vkDestroyPipelineCache)                                                                      \
    X(vkGetPipelineCacheData)                                                                      \
    X(vkCreateComputePipelines)                                                                    \
    X(vkDestroyPipeline)                                                                           \
    X(vkCreateDescriptorPool)                                                                      \
    X(vkDestroyDescriptorPool)                                                                     \
    X(vkAllocateDescriptorSets)                                                                    \
    X(vkUpdateDescriptorSets)                                                                      \
    X(vkCreateCommandPool)                                                                         \
    X(vkDestroyCommandPool)                                                                        \
    X(vkAllocateCommandBuffers)                                                                    \
    X(vkBeginCommandBuffer)                                                                        \
    X(vkEndCommandBuffer)                                                                          \
    X(vkResetCommandBuffer)                                                                        \
    X(vkCmdBindPipeline)                                                                           \
    X(vkCmdBindDescriptorSets)                                                                     \
    X(vkCmdPushConstants)                                                                          \
    X(vkCmdDispatch)                                                                               \
    X(vkCmdFillBuffer)                                                                             \
    X(vkCmdCopyBuffer)                                                                             \
    X(vkCmdPipelineBarrier)                                                                        \
    X(vkCmdWriteTimestamp)                                                                         \
    X(vkCmdResetQueryPool)                                                                         \
    X(vkCreateQueryPool)                                                                           \
    X(vkDestroyQueryPool)                                                                          \
    X(vkGetQueryPoolResults)                                                                       \
    X(vkCreateFence)                                                                               \
    X(vkDestroyFence)                                                                              \
    X(vkResetFences)                                                                               \
    X(vkWaitForFences)                                                                             \
    X(vkQueueSubmit)                                                                               \
    X(vkCreateImage)                                                                               \
    X(vkDestroyImage)                                                                              \
    X(vkGetImageMemoryRequirements)                                                                \
    X(vkBindImageMemory)                                                                           \
    X(vkCreateImageView)                                                                           \
    X(vkDestroyImageView)                                                                          \
    X(vkCreateSampler)                                                                             \
    X(vkDestroySampler)                                                                            \
    X(vkCmdCopyBufferToImage)

#define CP_VK_DEVICE_OPTIONAL_FUNCTIONS(X) X(vkGetMemoryHostPointerPropertiesEXT)

#define CP_VK_DECLARE(name) PFN_##name name;

typedef struct cp_vk_functions {
    void *library; /* dlopen handle, NULL when the caller supplied vkGetInstanceProcAddr */
    PFN_vkGetInstanceProcAddr vkGetInstanceProcAddr;
    CP_VK_GLOBAL_FUNCTIONS(CP_VK_DECLARE)
    CP_VK_INSTANCE_FUNCTIONS(CP_VK_DECLARE)
    CP_VK_INSTANCE_OPTIONAL_FUNCTIONS(CP_VK_DECLARE)
    CP_VK_DEVICE_FUNCTIONS(CP_VK_DECLARE)
    CP_VK_DEVICE_OPTIONAL_FUNCTIONS(CP_VK_DECLARE)
} cp_vk_functions;

/* Opens the loader (or adopts `gipa`, if not NULL) and fetches the global functions. */
camproj_status cp_vk_load_global(cp_vk_functions *vk, PFN_vkGetInstanceProcAddr gipa);
camproj_status cp_vk_load_instance(cp_vk_functions *vk, VkInstance instance);
camproj_status cp_vk_load_device(cp_vk_functions *vk, VkDevice device);
void cp_vk_unload(cp_vk_functions *vk);

/* A VkResult as a camproj status (out of memory, device lost, other device errors). */
camproj_status cp_vk_status(VkResult result);
const char *cp_vk_result_name(VkResult result);

#endif
