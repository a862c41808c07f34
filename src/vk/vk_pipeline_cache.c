/* The pipeline cache kept on disk, so that a context made after the first one on a machine
 * does not compile its kernels again (on lavapipe that compilation is most of a context's
 * creation time).
 *
 * Where: $CAMPROJ_PIPELINE_CACHE if set (a folder; "0" or "off" turns the cache off), else
 * $XDG_CACHE_HOME/camproj, else $HOME/.cache/camproj; with none of them, no cache. One file
 * per device, driver and camproj version, named by the device's vendor and device ids, its
 * driver version and its pipelineCacheUUID, so that a cache is never handed to a device it
 * was not made by.
 *
 * The file is camproj's header (magic, version, payload size, 64-bit FNV-1a hash of the
 * payload) and the payload vkGetPipelineCacheData gave. A file that is short, foreign,
 * corrupt or made by another device (the payload's own Vulkan header is checked as well) is
 * ignored: the context starts with an empty cache and writes a good file when it goes.
 * Files are written to a temporary name and renamed, so concurrent contexts and processes
 * never see half a file. Failures to read or write only cost the time the cache saves:
 * they are logged, never an error of the call. A cache the caller imports with its device
 * (camproj_vulkan_import) is used as it is and never written. */
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "camproj/version.h"
#include "core/settings.h"
#include "vk/vk_internal.h"

#define CACHE_MAGIC   0x43505043u /* "CPPC" */
#define CACHE_VERSION 1u
/* A cache beyond this is not a cache of camproj's dozen pipelines: refuse to read it. */
#define CACHE_MAX_BYTES ((size_t)64 << 20)

typedef struct cache_header {
    uint32_t magic;
    uint32_t version;
    uint64_t payload_size;
    uint64_t payload_hash;
} cache_header;

static uint64_t fnv1a(const unsigned char *p, size_t n)
{
    uint64_t h = 0xcbf29ce484222325ull;
    for (size_t i = 0; i < n; i++)
        h = (h ^ p[i]) * 0x100000001b3ull;
    return h;
}

/* The cache folder, or false when caching is off or there is nowhere to put it. */
static bool cache_folder(char *out, size_t size)
{
    const char *dir = cp_setting(CP_SETTING_PIPELINE_CACHE);
    int n;
    if (dir && *dir) {
        if (strcmp(dir, "0") == 0 || strcmp(dir, "off") == 0)
            return false;
        n = snprintf(out, size, "%s", dir);
    } else if ((dir = getenv("XDG_CACHE_HOME")) && *dir) {
        n = snprintf(out, size, "%s/camproj", dir);
    } else if ((dir = getenv("HOME")) && *dir) {
        n = snprintf(out, size, "%s/.cache/camproj", dir);
    } else {
        return false;
    }
    return n > 0 && (size_t)n < size;
}

/* mkdir -p of `path`'s folders and `path` itself (0700: a cache is the user's own). */
static bool make_folders(char *path)
{
    for (char *p = path + 1; *p; p++) {
        if (*p != '/')
            continue;
        *p = '\0';
        bool ok = mkdir(path, 0700) == 0 || errno == EEXIST;
        *p = '/';
        if (!ok)
            return false;
    }
    return mkdir(path, 0700) == 0 || errno == EEXIST;
}

static bool cache_file(const cp_vk *vk, char *out, size_t size)
{
    char folder[3072];
    if (!cache_folder(folder, sizeof folder))
        return false;
    char uuid[2 * VK_UUID_SIZE + 1];
    for (unsigned i = 0; i < VK_UUID_SIZE; i++)
        snprintf(uuid + 2 * i, 3, "%02x", vk->props.pipelineCacheUUID[i]);
    int n = snprintf(out, size, "%s/pipelines-%04x-%04x-%08x-%s-%d.%d.%d.bin", folder,
                     vk->props.vendorID, vk->props.deviceID, vk->props.driverVersion, uuid,
                     CAMPROJ_VERSION_MAJOR, CAMPROJ_VERSION_MINOR, CAMPROJ_VERSION_PATCH);
    return n > 0 && (size_t)n < size;
}

/* The payload of a good cache file for this device, or NULL (and why, for the log). */
static unsigned char *read_cache(const cp_vk *vk, const char *path, size_t *size, const char **why)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        *why = "no cache file yet";
        return NULL;
    }
    cache_header h;
    unsigned char *payload = NULL;
    *why = "not a camproj pipeline cache, or made by another version";
    if (fread(&h, sizeof h, 1, f) == 1 && h.magic == CACHE_MAGIC && h.version == CACHE_VERSION &&
        h.payload_size >= 32 && h.payload_size <= CACHE_MAX_BYTES) {
        payload = malloc((size_t)h.payload_size);
        *why = "truncated";
        if (payload && fread(payload, 1, (size_t)h.payload_size, f) == h.payload_size) {
            /* The hash, then Vulkan's own header (VkPipelineCacheHeaderVersionOne): its
             * length, version, vendor, device and cache UUID must be this device's. */
            uint32_t vh[4];
            memcpy(vh, payload, sizeof vh);
            *why = "corrupt (its checksum does not match)";
            if (fnv1a(payload, (size_t)h.payload_size) == h.payload_hash) {
                *why = "made by another device or driver";
                if (vh[0] >= 32 && vh[1] == VK_PIPELINE_CACHE_HEADER_VERSION_ONE &&
                    vh[2] == vk->props.vendorID && vh[3] == vk->props.deviceID &&
                    memcmp(payload + 16, vk->props.pipelineCacheUUID, VK_UUID_SIZE) == 0) {
                    fclose(f);
                    *size = (size_t)h.payload_size;
                    return payload;
                }
            }
        }
    }
    free(payload);
    fclose(f);
    return NULL;
}

void cp_vk_pipeline_cache_open(cp_vk *vk)
{
    vk->owns_pipeline_cache = false;
    char path[4096];
    size_t size = 0;
    const char *why = "caching is off (CAMPROJ_PIPELINE_CACHE) or there is no cache folder";
    unsigned char *data =
        cache_file(vk, path, sizeof path) ? read_cache(vk, path, &size, &why) : NULL;
    VkPipelineCacheCreateInfo info = {.sType = VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO,
                                      .initialDataSize = data ? size : 0,
                                      .pInitialData = data};
    VkResult r = vk->fn.vkCreatePipelineCache(vk->device, &info, NULL, &vk->pipeline_cache);
    if (r != VK_SUCCESS && data) {
        /* A driver may still refuse what it wrote: start empty. */
        why = "refused by the driver";
        info.initialDataSize = 0;
        info.pInitialData = NULL;
        r = vk->fn.vkCreatePipelineCache(vk->device, &info, NULL, &vk->pipeline_cache);
    }
    free(data);
    if (r != VK_SUCCESS) {
        vk->pipeline_cache = VK_NULL_HANDLE; /* pipelines are then made without a cache */
        return;
    }
    vk->owns_pipeline_cache = true;
    vk->pipeline_cache_loaded = data != NULL && info.pInitialData != NULL;
    if (vk->pipeline_cache_loaded)
        cp_log(vk->ctx, CAMPROJ_LOG_DEBUG, "vulkan: pipeline cache read from %s (%zu bytes)", path,
               size);
    else
        cp_log(vk->ctx, CAMPROJ_LOG_DEBUG, "vulkan: pipeline cache starts empty: %s", why);
}

void cp_vk_pipeline_cache_save(cp_vk *vk)
{
    char path[4096];
    if (!vk->owns_pipeline_cache || !cache_file(vk, path, sizeof path))
        return;
    size_t size = 0;
    if (vk->fn.vkGetPipelineCacheData(vk->device, vk->pipeline_cache, &size, NULL) != VK_SUCCESS ||
        size < 32 || size > CACHE_MAX_BYTES)
        return;
    unsigned char *data = malloc(sizeof(cache_header) + size);
    if (!data)
        return;
    unsigned char *payload = data + sizeof(cache_header);
    if (vk->fn.vkGetPipelineCacheData(vk->device, vk->pipeline_cache, &size, payload) !=
        VK_SUCCESS) {
        free(data);
        return;
    }
    cache_header h = {CACHE_MAGIC, CACHE_VERSION, size, fnv1a(payload, size)};
    memcpy(data, &h, sizeof h);
    char folder[4096], tmp[4200];
    snprintf(folder, sizeof folder, "%s", path);
    char *slash = strrchr(folder, '/');
    if (slash)
        *slash = '\0';
    snprintf(tmp, sizeof tmp, "%s.%ld.%p.tmp", path, (long)getpid(), (void *)vk);
    bool ok = (!slash || make_folders(folder));
    FILE *f = ok ? fopen(tmp, "wb") : NULL;
    ok = f && fwrite(data, 1, sizeof h + size, f) == sizeof h + size;
    if (f && fclose(f) != 0)
        ok = false;
    if (ok && rename(tmp, path) != 0)
        ok = false;
    if (!ok) {
        remove(tmp);
        cp_log(vk->ctx, CAMPROJ_LOG_DEBUG, "vulkan: could not write the pipeline cache %s: %s",
               path, strerror(errno));
    } else {
        cp_log(vk->ctx, CAMPROJ_LOG_DEBUG, "vulkan: pipeline cache written to %s (%zu bytes)",
               path, size);
    }
    free(data);
}

void cp_vk_pipeline_cache_close(cp_vk *vk)
{
    if (vk->owns_pipeline_cache && vk->pipeline_cache)
        vk->fn.vkDestroyPipelineCache(vk->device, vk->pipeline_cache, NULL);
    vk->pipeline_cache = VK_NULL_HANDLE;
    vk->owns_pipeline_cache = false;
}
