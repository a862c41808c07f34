/* Instance and device: created and chosen here, or adopted from the caller. */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/error.h"
#include "core/settings.h"
#include "vk/vk_internal.h"

#define CP_VK_VALIDATION_LAYER "VK_LAYER_KHRONOS_validation"
#define CP_VK_MIN_API          VK_API_VERSION_1_1

camproj_status cp_vk_fail(cp_vk *vk, VkResult result, const char *what)
{
    if (result == VK_ERROR_DEVICE_LOST && vk)
        atomic_store(&vk->lost, true);
    return cp_error(cp_vk_status(result), "%s failed: %s", what, cp_vk_result_name(result));
}

camproj_status cp_vk_check_alive(cp_vk *vk)
{
    if (atomic_load(&vk->lost))
        return cp_error(CAMPROJ_ERROR_DEVICE_LOST,
                        "the Vulkan device was lost earlier; destroy this context");
    return CAMPROJ_OK;
}

static VKAPI_ATTR VkBool32 VKAPI_CALL debug_message(
    VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT types,
    const VkDebugUtilsMessengerCallbackDataEXT *data, void *user)
{
    (void)types;
    cp_vk *vk = user;
    camproj_log_level level = CAMPROJ_LOG_DEBUG;
    if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) {
        level = CAMPROJ_LOG_ERROR;
        atomic_fetch_add(&vk->validation_errors, 1);
    } else if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
        level = CAMPROJ_LOG_WARN;
    } /* info messages (mostly the loader's) stay at debug level */
    cp_log(vk->ctx, level, "vulkan: %s", data && data->pMessage ? data->pMessage : "(no text)");
    return VK_FALSE; /* never abort the call that triggered the message */
}

static bool has_layer(cp_vk *vk, const char *name)
{
    uint32_t n = 0;
    if (vk->fn.vkEnumerateInstanceLayerProperties(&n, NULL) != VK_SUCCESS || n == 0)
        return false;
    VkLayerProperties *layers = calloc(n, sizeof *layers);
    if (layers == NULL)
        return false;
    bool found = false;
    if (vk->fn.vkEnumerateInstanceLayerProperties(&n, layers) == VK_SUCCESS)
        for (uint32_t i = 0; i < n && !found; i++)
            found = strcmp(layers[i].layerName, name) == 0;
    free(layers);
    return found;
}

static bool has_instance_extension(cp_vk *vk, const char *layer, const char *name)
{
    uint32_t n = 0;
    if (vk->fn.vkEnumerateInstanceExtensionProperties(layer, &n, NULL) != VK_SUCCESS || n == 0)
        return false;
    VkExtensionProperties *ext = calloc(n, sizeof *ext);
    if (ext == NULL)
        return false;
    bool found = false;
    if (vk->fn.vkEnumerateInstanceExtensionProperties(layer, &n, ext) == VK_SUCCESS)
        for (uint32_t i = 0; i < n && !found; i++)
            found = strcmp(ext[i].extensionName, name) == 0;
    free(ext);
    return found;
}

static bool has_device_extension(cp_vk *vk, VkPhysicalDevice dev, const char *name)
{
    uint32_t n = 0;
    if (vk->fn.vkEnumerateDeviceExtensionProperties(dev, NULL, &n, NULL) != VK_SUCCESS || n == 0)
        return false;
    VkExtensionProperties *ext = calloc(n, sizeof *ext);
    if (ext == NULL)
        return false;
    bool found = false;
    if (vk->fn.vkEnumerateDeviceExtensionProperties(dev, NULL, &n, ext) == VK_SUCCESS)
        for (uint32_t i = 0; i < n && !found; i++)
            found = strcmp(ext[i].extensionName, name) == 0;
    free(ext);
    return found;
}

static void messenger_info(cp_vk *vk, VkDebugUtilsMessengerCreateInfoEXT *info)
{
    memset(info, 0, sizeof *info);
    info->sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT;
    info->messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT |
                            VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                            VK_DEBUG_UTILS_MESSAGE_SEVERITY_INFO_BIT_EXT;
    info->messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                        VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                        VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    info->pfnUserCallback = debug_message;
    info->pUserData = vk;
}

static camproj_status create_instance(cp_vk *vk, bool want_validation)
{
    uint32_t loader_version = VK_API_VERSION_1_0;
    if (vk->fn.vkEnumerateInstanceVersion)
        vk->fn.vkEnumerateInstanceVersion(&loader_version);
    if (loader_version < CP_VK_MIN_API)
        return cp_error(CAMPROJ_ERROR_NO_DEVICE,
                        "the Vulkan loader supports version %u.%u; camproj needs 1.1",
                        VK_API_VERSION_MAJOR(loader_version), VK_API_VERSION_MINOR(loader_version));
    const char *layers[1];
    uint32_t n_layers = 0;
    const char *extensions[1];
    uint32_t n_extensions = 0;
    if (want_validation) {
        if (has_layer(vk, CP_VK_VALIDATION_LAYER)) {
            layers[n_layers++] = CP_VK_VALIDATION_LAYER;
            vk->validation = true;
        } else {
            cp_log(vk->ctx, CAMPROJ_LOG_WARN,
                   "vulkan: validation requested but %s is not installed", CP_VK_VALIDATION_LAYER);
        }
    }
    bool debug_utils =
        has_instance_extension(vk, NULL, VK_EXT_DEBUG_UTILS_EXTENSION_NAME) ||
        (vk->validation &&
         has_instance_extension(vk, CP_VK_VALIDATION_LAYER, VK_EXT_DEBUG_UTILS_EXTENSION_NAME));
    if (debug_utils)
        extensions[n_extensions++] = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;

    VkApplicationInfo app = {
        .sType = VK_STRUCTURE_TYPE_APPLICATION_INFO,
        .pApplicationName = "camproj",
        .pEngineName = "camproj",
        .apiVersion = loader_version >= VK_API_VERSION_1_3 ? VK_API_VERSION_1_3 : loader_version,
    };
    VkDebugUtilsMessengerCreateInfoEXT dbg;
    messenger_info(vk, &dbg);
    VkInstanceCreateInfo info = {
        .sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO,
        /* Messages of vkCreateInstance itself reach the callback through pNext. */
        .pNext = debug_utils ? &dbg : NULL,
        .pApplicationInfo = &app,
        .enabledLayerCount = n_layers,
        .ppEnabledLayerNames = layers,
        .enabledExtensionCount = n_extensions,
        .ppEnabledExtensionNames = extensions,
    };
    VkResult r = vk->fn.vkCreateInstance(&info, NULL, &vk->instance);
    if (r == VK_ERROR_INCOMPATIBLE_DRIVER || r == VK_ERROR_INITIALIZATION_FAILED)
        return cp_error(CAMPROJ_ERROR_NO_DEVICE, "no Vulkan driver: vkCreateInstance: %s",
                        cp_vk_result_name(r));
    if (r != VK_SUCCESS)
        return cp_vk_fail(vk, r, "vkCreateInstance");
    vk->owns_instance = true;
    CP_TRY(cp_vk_load_instance(&vk->fn, vk->instance));
    if (debug_utils && vk->fn.vkCreateDebugUtilsMessengerEXT)
        CP_VK_CHECK(
            vk, vk->fn.vkCreateDebugUtilsMessengerEXT(vk->instance, &dbg, NULL, &vk->messenger));
    return CAMPROJ_OK;
}

static int device_rank(VkPhysicalDeviceType type)
{
    switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 4;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 3;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 1;
    default: return 0;
    }
}

static bool compute_family(cp_vk *vk, VkPhysicalDevice dev, uint32_t *family)
{
    uint32_t n = 0;
    vk->fn.vkGetPhysicalDeviceQueueFamilyProperties(dev, &n, NULL);
    VkQueueFamilyProperties *q = calloc(n ? n : 1, sizeof *q);
    if (q == NULL)
        return false;
    vk->fn.vkGetPhysicalDeviceQueueFamilyProperties(dev, &n, q);
    /* Prefer a compute-only family (an async compute queue), then any with compute. */
    int best = -1;
    for (uint32_t i = 0; i < n; i++) {
        if (!(q[i].queueFlags & VK_QUEUE_COMPUTE_BIT) || q[i].queueCount == 0)
            continue;
        if (best < 0 || !(q[i].queueFlags & VK_QUEUE_GRAPHICS_BIT))
            best = (int)i;
        if (!(q[i].queueFlags & VK_QUEUE_GRAPHICS_BIT))
            break;
    }
    free(q);
    if (best < 0)
        return false;
    *family = (uint32_t)best;
    return true;
}

/* Why a device cannot serve camproj, or NULL if it can. */
static const char *unusable_reason(cp_vk *vk, VkPhysicalDevice dev, uint32_t *family)
{
    VkPhysicalDeviceProperties p;
    vk->fn.vkGetPhysicalDeviceProperties(dev, &p);
    if (p.apiVersion < CP_VK_MIN_API)
        return "Vulkan 1.0 only (camproj needs 1.1)";
    if (!compute_family(vk, dev, family))
        return "no compute queue";
    if (p.apiVersion < VK_API_VERSION_1_2 &&
        !has_device_extension(vk, dev, VK_KHR_8BIT_STORAGE_EXTENSION_NAME))
        return "no VK_KHR_8bit_storage";
    VkPhysicalDevice8BitStorageFeatures f8 = {
        .sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_8BIT_STORAGE_FEATURES};
    VkPhysicalDeviceFeatures2 f = {.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2,
                                   .pNext = &f8};
    vk->fn.vkGetPhysicalDeviceFeatures2(dev, &f);
    if (!f8.storageBuffer8BitAccess)
        return "no storageBuffer8BitAccess";
    return NULL;
}

static bool all_digits(const char *s)
{
    if (*s == '\0')
        return false;
    for (; *s; s++)
        if (!isdigit((unsigned char)*s))
            return false;
    return true;
}

static bool name_contains(const char *name, const char *part)
{
    size_t n = strlen(name), m = strlen(part);
    for (size_t i = 0; i + m <= n; i++) {
        size_t j = 0;
        while (j < m && tolower((unsigned char)name[i + j]) == tolower((unsigned char)part[j]))
            j++;
        if (j == m)
            return true;
    }
    return false;
}

static camproj_status choose_device(cp_vk *vk, const char *wanted)
{
    uint32_t n = 0;
    CP_VK_CHECK(vk, vk->fn.vkEnumeratePhysicalDevices(vk->instance, &n, NULL));
    if (n == 0)
        return cp_error(CAMPROJ_ERROR_NO_DEVICE, "Vulkan reports no devices");
    VkPhysicalDevice *devs = calloc(n, sizeof *devs);
    if (devs == NULL)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot list Vulkan devices");
    VkResult r = vk->fn.vkEnumeratePhysicalDevices(vk->instance, &n, devs);
    if (r != VK_SUCCESS && r != VK_INCOMPLETE) {
        free(devs);
        return cp_vk_fail(vk, r, "vkEnumeratePhysicalDevices");
    }
    int best = -1, best_rank = -1;
    uint32_t best_family = 0;
    char why[512] = "";
    for (uint32_t i = 0; i < n; i++) {
        VkPhysicalDeviceProperties p;
        vk->fn.vkGetPhysicalDeviceProperties(devs[i], &p);
        if (wanted) {
            bool match = all_digits(wanted) ? strtoul(wanted, NULL, 10) == i
                                            : name_contains(p.deviceName, wanted);
            if (!match)
                continue;
        }
        uint32_t family = 0;
        const char *reason = unusable_reason(vk, devs[i], &family);
        if (reason) {
            size_t len = strlen(why);
            snprintf(why + len, sizeof why - len, "%s%u \"%s\": %s", len ? "; " : "", i,
                     p.deviceName, reason);
            cp_log(vk->ctx, CAMPROJ_LOG_INFO, "vulkan: device %u (%s) skipped: %s", i, p.deviceName,
                   reason);
            continue;
        }
        int rank = device_rank(p.deviceType);
        if (rank > best_rank) {
            best = (int)i;
            best_rank = rank;
            best_family = family;
        }
    }
    if (best >= 0) {
        vk->physical_device = devs[best];
        vk->queue_family = best_family;
    }
    free(devs);
    if (best < 0) {
        if (wanted && why[0] == '\0')
            return cp_error(CAMPROJ_ERROR_NO_DEVICE,
                            "no Vulkan device matches \"%s\" (%u device%s present)", wanted, n,
                            n == 1 ? "" : "s");
        return cp_error(CAMPROJ_ERROR_NO_DEVICE, "no usable Vulkan device: %s", why);
    }
    return CAMPROJ_OK;
}

/* Limits and properties every later step relies on. */
static void query_device(cp_vk *vk)
{
    VkPhysicalDeviceExternalMemoryHostPropertiesEXT host = {
        .sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_EXTERNAL_MEMORY_HOST_PROPERTIES_EXT};
    VkPhysicalDeviceMaintenance3Properties m3 = {
        .sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES,
        .pNext = vk->host_import ? &host : NULL};
    VkPhysicalDeviceSubgroupProperties sub = {
        .sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES, .pNext = &m3};
    VkPhysicalDeviceProperties2 p2 = {.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2,
                                      .pNext = &sub};
    vk->fn.vkGetPhysicalDeviceProperties2(vk->physical_device, &p2);
    vk->props = p2.properties;
    vk->api_version = vk->props.apiVersion;
    vk->subgroup_size = sub.subgroupSize;
    /* Before Vulkan 1.1 drivers reported nothing here; 1 GiB is the conservative guess. */
    vk->max_allocation = m3.maxMemoryAllocationSize ? m3.maxMemoryAllocationSize : (1u << 30);
    vk->import_alignment = vk->host_import ? host.minImportedHostPointerAlignment : 0;
    if (vk->host_import &&
        (vk->import_alignment == 0 || (vk->import_alignment & (vk->import_alignment - 1)) != 0))
        vk->host_import = false;
    vk->fn.vkGetPhysicalDeviceMemoryProperties(vk->physical_device, &vk->memory);
    uint32_t n = 0;
    vk->fn.vkGetPhysicalDeviceQueueFamilyProperties(vk->physical_device, &n, NULL);
    VkQueueFamilyProperties *q = calloc(n ? n : 1, sizeof *q);
    vk->timestamps = false;
    if (q) {
        vk->fn.vkGetPhysicalDeviceQueueFamilyProperties(vk->physical_device, &n, q);
        vk->timestamps = vk->queue_family < n && q[vk->queue_family].timestampValidBits > 0 &&
                         vk->props.limits.timestampPeriod > 0.0f;
        free(q);
    }
}

camproj_status cp_vk_device_create(cp_vk *vk, const camproj_context_options *params)
{
    CP_TRY(cp_vk_load_global(&vk->fn, NULL));
    bool validation = params->vulkan_validation != 0 || cp_setting_on(CP_SETTING_VULKAN_VALIDATION);
    CP_TRY(create_instance(vk, validation));
    const char *wanted = cp_setting(CP_SETTING_VULKAN_DEVICE);
    if (wanted == NULL || *wanted == '\0')
        wanted = params->vulkan_device;
    CP_TRY(choose_device(vk, wanted));

    VkPhysicalDeviceProperties p;
    vk->fn.vkGetPhysicalDeviceProperties(vk->physical_device, &p);
    const char *extensions[4];
    uint32_t n_ext = 0;
    if (p.apiVersion < VK_API_VERSION_1_2)
        extensions[n_ext++] = VK_KHR_8BIT_STORAGE_EXTENSION_NAME;
    vk->host_import =
        has_device_extension(vk, vk->physical_device, VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME);
    if (vk->host_import)
        extensions[n_ext++] = VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME;

    float priority = 1.0f;
    VkDeviceQueueCreateInfo queue = {.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO,
                                     .queueFamilyIndex = vk->queue_family,
                                     .queueCount = 1,
                                     .pQueuePriorities = &priority};
    /* 64-bit atomics, when the device has them, make depth images one pass (vk_depth.c);
     * the test hook CAMPROJ_TEST_VULKAN_NO_INT64_ATOMICS=1 keeps them off, for testing the two-pass form. */
    bool atomic64_ext =
        has_device_extension(vk, vk->physical_device, VK_KHR_SHADER_ATOMIC_INT64_EXTENSION_NAME);
    VkPhysicalDeviceShaderAtomicInt64Features a64 = {
        .sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_INT64_FEATURES};
    VkPhysicalDeviceFeatures2 supported = {.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2,
                                           .pNext = &a64};
    if (p.apiVersion >= VK_API_VERSION_1_2 || atomic64_ext)
        vk->fn.vkGetPhysicalDeviceFeatures2(vk->physical_device, &supported);
    vk->int64_atomics = (p.apiVersion >= VK_API_VERSION_1_2 || atomic64_ext) &&
                        supported.features.shaderInt64 && a64.shaderBufferInt64Atomics &&
                        !cp_test_hook_on(CP_SETTING_TEST_VULKAN_NO_INT64_ATOMICS);
    if (vk->int64_atomics && p.apiVersion < VK_API_VERSION_1_2)
        extensions[n_ext++] = VK_KHR_SHADER_ATOMIC_INT64_EXTENSION_NAME;
    VkPhysicalDeviceShaderAtomicInt64Features a64_on = {
        .sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_INT64_FEATURES,
        .shaderBufferInt64Atomics = VK_TRUE};
    VkPhysicalDevice8BitStorageFeatures f8 = {
        .sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_8BIT_STORAGE_FEATURES,
        .pNext = vk->int64_atomics ? &a64_on : NULL,
        .storageBuffer8BitAccess = VK_TRUE};
    VkPhysicalDeviceFeatures2 features = {.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2,
                                          .pNext = &f8};
    features.features.shaderInt64 = vk->int64_atomics ? VK_TRUE : VK_FALSE;
    VkDeviceCreateInfo info = {.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO,
                               .pNext = &features,
                               .queueCreateInfoCount = 1,
                               .pQueueCreateInfos = &queue,
                               .enabledExtensionCount = n_ext,
                               .ppEnabledExtensionNames = extensions};
    CP_VK_CHECK(vk, vk->fn.vkCreateDevice(vk->physical_device, &info, NULL, &vk->device));
    vk->owns_device = true;
    CP_TRY(cp_vk_load_device(&vk->fn, vk->device));
    if (vk->host_import && vk->fn.vkGetMemoryHostPointerPropertiesEXT == NULL)
        vk->host_import = false;
    vk->fn.vkGetDeviceQueue(vk->device, vk->queue_family, 0, &vk->queue);
    query_device(vk);
    return CAMPROJ_OK;
}

camproj_status cp_vk_device_import(cp_vk *vk, const camproj_vulkan_import *im)
{
    if (im->get_instance_proc_addr == NULL || im->instance == VK_NULL_HANDLE ||
        im->physical_device == VK_NULL_HANDLE || im->device == VK_NULL_HANDLE ||
        im->queue == VK_NULL_HANDLE)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "vulkan_import needs get_instance_proc_addr, instance, "
                        "physical_device, device and queue");
    if ((im->lock_queue == NULL) != (im->unlock_queue == NULL))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "vulkan_import: lock_queue and unlock_queue go together");
    if (!im->storage_buffer_8bit_access_enabled)
        return cp_error(CAMPROJ_ERROR_UNSUPPORTED,
                        "vulkan_import: camproj's kernels need storageBuffer8BitAccess enabled");
    CP_TRY(cp_vk_load_global(&vk->fn, im->get_instance_proc_addr));
    vk->instance = im->instance;
    CP_TRY(cp_vk_load_instance(&vk->fn, vk->instance));
    vk->physical_device = im->physical_device;
    vk->device = im->device;
    vk->queue = im->queue;
    vk->queue_family = im->queue_family;
    VkPhysicalDeviceProperties p;
    vk->fn.vkGetPhysicalDeviceProperties(vk->physical_device, &p);
    if (p.apiVersion < CP_VK_MIN_API)
        return cp_error(CAMPROJ_ERROR_UNSUPPORTED, "vulkan_import: the device is Vulkan 1.0");
    uint32_t n = 0;
    vk->fn.vkGetPhysicalDeviceQueueFamilyProperties(vk->physical_device, &n, NULL);
    if (im->queue_family >= n)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "vulkan_import: queue_family %u does not exist (%u families)",
                        im->queue_family, n);
    VkQueueFamilyProperties *families = calloc(n, sizeof *families);
    if (families == NULL)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot list queue families");
    vk->fn.vkGetPhysicalDeviceQueueFamilyProperties(vk->physical_device, &n, families);
    bool compute = (families[im->queue_family].queueFlags & VK_QUEUE_COMPUTE_BIT) != 0;
    free(families);
    if (!compute)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "vulkan_import: queue family %u has no compute support", im->queue_family);
    CP_TRY(cp_vk_load_device(&vk->fn, vk->device));
    vk->host_import =
        im->external_memory_host_enabled && vk->fn.vkGetMemoryHostPointerPropertiesEXT != NULL;
    vk->lock_queue = im->lock_queue;
    vk->unlock_queue = im->unlock_queue;
    vk->lock_user_data = im->lock_user_data;
    query_device(vk);
    return CAMPROJ_OK;
}

void cp_vk_device_destroy(cp_vk *vk)
{
    if (vk->device && vk->owns_device)
        vk->fn.vkDestroyDevice(vk->device, NULL);
    if (vk->messenger && vk->fn.vkDestroyDebugUtilsMessengerEXT)
        vk->fn.vkDestroyDebugUtilsMessengerEXT(vk->instance, vk->messenger, NULL);
    if (vk->instance && vk->owns_instance)
        vk->fn.vkDestroyInstance(vk->instance, NULL);
    cp_vk_unload(&vk->fn);
}

camproj_device_type cp_vk_device_type(VkPhysicalDeviceType type)
{
    switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return CAMPROJ_DEVICE_DISCRETE_GPU;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return CAMPROJ_DEVICE_INTEGRATED_GPU;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return CAMPROJ_DEVICE_VIRTUAL_GPU;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return CAMPROJ_DEVICE_VULKAN_CPU;
    default: return CAMPROJ_DEVICE_OTHER;
    }
}

static void describe_device(cp_vk *vk, VkPhysicalDevice dev, camproj_device_desc *d)
{
    memset(d, 0, sizeof *d);
    VkPhysicalDeviceMaintenance3Properties m3 = {
        .sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
    VkPhysicalDeviceSubgroupProperties sub = {
        .sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES, .pNext = &m3};
    VkPhysicalDeviceProperties2 p2 = {.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2,
                                      .pNext = &sub};
    VkPhysicalDeviceProperties p;
    vk->fn.vkGetPhysicalDeviceProperties(dev, &p);
    if (p.apiVersion >= CP_VK_MIN_API)
        vk->fn.vkGetPhysicalDeviceProperties2(dev, &p2);
    snprintf(d->name, sizeof d->name, "%s", p.deviceName);
    d->type = cp_vk_device_type(p.deviceType);
    d->vulkan_api_version = p.apiVersion;
    d->vendor_id = p.vendorID;
    d->device_id = p.deviceID;
    d->subgroup_size = sub.subgroupSize;
    d->max_workgroup_invocations = p.limits.maxComputeWorkGroupInvocations;
    d->max_workgroup_count_x = p.limits.maxComputeWorkGroupCount[0];
    d->max_image_dimension_2d = p.limits.maxImageDimension2D;
    d->max_storage_buffer_range = p.limits.maxStorageBufferRange;
    d->max_memory_allocation = m3.maxMemoryAllocationSize;
    VkPhysicalDeviceMemoryProperties mem;
    vk->fn.vkGetPhysicalDeviceMemoryProperties(dev, &mem);
    for (uint32_t h = 0; h < mem.memoryHeapCount; h++)
        if ((mem.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) &&
            mem.memoryHeaps[h].size > d->device_local_bytes)
            d->device_local_bytes = mem.memoryHeaps[h].size;
    uint32_t family = 0;
    const char *reason = unusable_reason(vk, dev, &family);
    d->usable = reason == NULL;
    if (reason)
        snprintf(d->unusable_reason, sizeof d->unusable_reason, "%s", reason);
}

camproj_status cp_vulkan_list_devices(camproj_device_desc *out, size_t capacity, size_t *count)
{
    cp_vk *vk = calloc(1, sizeof *vk);
    if (vk == NULL)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot list Vulkan devices");
    camproj_status status = cp_vk_load_global(&vk->fn, NULL);
    if (status == CAMPROJ_OK)
        status = create_instance(vk, false);
    uint32_t n = 0;
    VkPhysicalDevice *devs = NULL;
    if (status == CAMPROJ_OK) {
        VkResult r = vk->fn.vkEnumeratePhysicalDevices(vk->instance, &n, NULL);
        devs = r == VK_SUCCESS && n ? calloc(n, sizeof *devs) : NULL;
        if (r != VK_SUCCESS)
            status = cp_vk_fail(vk, r, "vkEnumeratePhysicalDevices");
        else if (n && devs == NULL)
            status = cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot list Vulkan devices");
        else if (n &&
                 (r = vk->fn.vkEnumeratePhysicalDevices(vk->instance, &n, devs)) != VK_SUCCESS &&
                 r != VK_INCOMPLETE)
            status = cp_vk_fail(vk, r, "vkEnumeratePhysicalDevices");
    }
    if (status == CAMPROJ_OK) {
        for (uint32_t i = 0; i < n && i < capacity; i++)
            describe_device(vk, devs[i], &out[i]);
        *count = n;
    }
    free(devs);
    cp_vk_device_destroy(vk);
    free(vk);
    return status;
}
