#include "vk/vk_loader.h"

#include <dlfcn.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "core/error.h"
#include "core/settings.h"

/* The Vulkan loader is opened once per process (and name) and never closed. Contexts come
 * and go on any thread; closing the library while another thread's context is inside it,
 * or opening it anew (which re-runs its constructors over its global locks), is a race that
 * ThreadSanitizer caught in the loader's lock. Keeping it loaded is what Vulkan
 * applications do, and it saves every context after the first the cost of loading it. */
static pthread_mutex_t loaders_lock = PTHREAD_MUTEX_INITIALIZER;
static struct {
    char name[256];
    void *handle;
} loaders[4];

static void *open_loader(const char *name)
{
    void *handle = NULL;
    pthread_mutex_lock(&loaders_lock);
    size_t free_slot = sizeof loaders / sizeof loaders[0];
    for (size_t i = 0; i < sizeof loaders / sizeof loaders[0] && !handle; i++) {
        if (loaders[i].handle && strcmp(loaders[i].name, name) == 0)
            handle = loaders[i].handle;
        else if (!loaders[i].handle && free_slot == sizeof loaders / sizeof loaders[0])
            free_slot = i;
    }
    if (!handle) {
        handle = dlopen(name, RTLD_NOW | RTLD_LOCAL);
        /* Without a free slot (more than four loader names) the library is opened once
         * more: dlopen counts references, and this one is simply never dropped. */
        if (handle && free_slot < sizeof loaders / sizeof loaders[0] &&
            strlen(name) < sizeof loaders[0].name) {
            strcpy(loaders[free_slot].name, name);
            loaders[free_slot].handle = handle;
        }
    }
    pthread_mutex_unlock(&loaders_lock);
    return handle;
}

camproj_status cp_vk_load_global(cp_vk_functions *vk, PFN_vkGetInstanceProcAddr gipa)
{
    memset(vk, 0, sizeof *vk);
    if (gipa == NULL) {
        /* An application that ships its own loader names it here. */
        const char *name = cp_setting(CP_SETTING_VULKAN_LOADER);
        if (name && *name) {
            vk->library = open_loader(name);
        } else {
            name = "libvulkan.so.1";
            vk->library = open_loader(name);
            if (vk->library == NULL)
                vk->library = open_loader("libvulkan.so");
        }
        if (vk->library == NULL)
            return cp_error(CAMPROJ_ERROR_NO_DEVICE, "no Vulkan loader (%s): %s", name, dlerror());
        /* POSIX sanctions converting dlsym's object pointer to a function pointer. */
        void *sym = dlsym(vk->library, "vkGetInstanceProcAddr");
        memcpy(&gipa, &sym, sizeof gipa);
        if (gipa == NULL) {
            cp_vk_unload(vk);
            return cp_error(CAMPROJ_ERROR_NO_DEVICE,
                            "the Vulkan loader has no vkGetInstanceProcAddr");
        }
    }
    vk->vkGetInstanceProcAddr = gipa;
#define CP_VK_LOAD_GLOBAL(name) vk->name = (PFN_##name)gipa(VK_NULL_HANDLE, #name);
    CP_VK_GLOBAL_FUNCTIONS(CP_VK_LOAD_GLOBAL)
#undef CP_VK_LOAD_GLOBAL
    if (vk->vkCreateInstance == NULL || vk->vkEnumerateInstanceExtensionProperties == NULL ||
        vk->vkEnumerateInstanceLayerProperties == NULL) {
        cp_vk_unload(vk);
        return cp_error(CAMPROJ_ERROR_NO_DEVICE, "the Vulkan loader lacks core entry points");
    }
    return CAMPROJ_OK;
}

camproj_status cp_vk_load_instance(cp_vk_functions *vk, VkInstance instance)
{
#define CP_VK_LOAD_INSTANCE(name)                                                                  \
    vk->name = (PFN_##name)vk->vkGetInstanceProcAddr(instance, #name);                             \
    if (vk->name == NULL)                                                                          \
        return cp_error(CAMPROJ_ERROR_NO_DEVICE, "Vulkan instance function %s is missing", #name);
    CP_VK_INSTANCE_FUNCTIONS(CP_VK_LOAD_INSTANCE)
#undef CP_VK_LOAD_INSTANCE
#define CP_VK_LOAD_OPTIONAL(name) vk->name = (PFN_##name)vk->vkGetInstanceProcAddr(instance, #name);
    CP_VK_INSTANCE_OPTIONAL_FUNCTIONS(CP_VK_LOAD_OPTIONAL)
#undef CP_VK_LOAD_OPTIONAL
    return CAMPROJ_OK;
}

camproj_status cp_vk_load_device(cp_vk_functions *vk, VkDevice device)
{
#define CP_VK_LOAD_DEVICE(name)                                                                    \
    vk->name = (PFN_##name)vk->vkGetDeviceProcAddr(device, #name);                                 \
    if (vk->name == NULL)                                                                          \
        return cp_error(CAMPROJ_ERROR_NO_DEVICE, "Vulkan device function %s is missing", #name);
    CP_VK_DEVICE_FUNCTIONS(CP_VK_LOAD_DEVICE)
#undef CP_VK_LOAD_DEVICE
#define CP_VK_LOAD_OPTIONAL(name) vk->name = (PFN_##name)vk->vkGetDeviceProcAddr(device, #name);
    CP_VK_DEVICE_OPTIONAL_FUNCTIONS(CP_VK_LOAD_OPTIONAL)
#undef CP_VK_LOAD_OPTIONAL
    return CAMPROJ_OK;
}

void cp_vk_unload(cp_vk_functions *vk)
{
    /* The library itself stays loaded (open_loader). */
    memset(vk, 0, sizeof *vk);
}

camproj_status cp_vk_status(VkResult result)
{
    switch (result) {
    case VK_SUCCESS: return CAMPROJ_OK;
    case VK_ERROR_OUT_OF_HOST_MEMORY: return CAMPROJ_ERROR_OUT_OF_MEMORY;
    case VK_ERROR_OUT_OF_DEVICE_MEMORY:
    case VK_ERROR_TOO_MANY_OBJECTS:
    case VK_ERROR_OUT_OF_POOL_MEMORY:
    case VK_ERROR_FRAGMENTED_POOL: return CAMPROJ_ERROR_DEVICE_OUT_OF_MEMORY;
    case VK_ERROR_DEVICE_LOST: return CAMPROJ_ERROR_DEVICE_LOST;
    default: return CAMPROJ_ERROR_DEVICE;
    }
}

const char *cp_vk_result_name(VkResult result)
{
    switch (result) {
#define CP_VK_RESULT(r)                                                                            \
    case r: return #r;
        CP_VK_RESULT(VK_SUCCESS)
        CP_VK_RESULT(VK_NOT_READY)
        CP_VK_RESULT(VK_TIMEOUT)
        CP_VK_RESULT(VK_INCOMPLETE)
        CP_VK_RESULT(VK_ERROR_OUT_OF_HOST_MEMORY)
        CP_VK_RESULT(VK_ERROR_OUT_OF_DEVICE_MEMORY)
        CP_VK_RESULT(VK_ERROR_INITIALIZATION_FAILED)
        CP_VK_RESULT(VK_ERROR_DEVICE_LOST)
        CP_VK_RESULT(VK_ERROR_MEMORY_MAP_FAILED)
        CP_VK_RESULT(VK_ERROR_LAYER_NOT_PRESENT)
        CP_VK_RESULT(VK_ERROR_EXTENSION_NOT_PRESENT)
        CP_VK_RESULT(VK_ERROR_FEATURE_NOT_PRESENT)
        CP_VK_RESULT(VK_ERROR_INCOMPATIBLE_DRIVER)
        CP_VK_RESULT(VK_ERROR_TOO_MANY_OBJECTS)
        CP_VK_RESULT(VK_ERROR_FORMAT_NOT_SUPPORTED)
        CP_VK_RESULT(VK_ERROR_FRAGMENTED_POOL)
        CP_VK_RESULT(VK_ERROR_OUT_OF_POOL_MEMORY)
        CP_VK_RESULT(VK_ERROR_INVALID_EXTERNAL_HANDLE)
#undef CP_VK_RESULT
    default: return "VkResult error";
    }
}
