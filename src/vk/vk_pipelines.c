/* Compute pipelines: the layouts, made once per context, and one pipeline per kernel
 * variant (its array formats, camera kind or remap format as specialization constants,
 * with the workgroup width), each made on its first use and kept until the context goes;
 * the common variants are compiled right after creation, on a thread of their own.
 * Every per-kernel table here is generated from the kernel list (vk_kernels.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "camproj/remap.h"
#include "camproj/status.h"
#include "core/error.h"
#include "core/settings.h"
#include "vk/vk_internal.h"

static const uint32_t default_local_size[CP_VK_SHADER_COUNT] = {
#define CP_VK_KERNEL_LOCAL(ID, file, local, batch, layout, bits, warm) [CP_VK_SHADER_##ID] = local,
    CP_VK_KERNELS(CP_VK_KERNEL_LOCAL)
#undef CP_VK_KERNEL_LOCAL
};
static const uint32_t default_batch[CP_VK_SHADER_COUNT] = {
#define CP_VK_KERNEL_BATCH(ID, file, local, batch, layout, bits, warm) [CP_VK_SHADER_##ID] = batch,
    CP_VK_KERNELS(CP_VK_KERNEL_BATCH)
#undef CP_VK_KERNEL_BATCH
};
static const cp_vk_set_layout kernel_layout[CP_VK_SHADER_COUNT] = {
#define CP_VK_KERNEL_LAYOUT(ID, file, local, batch, layout, bits, warm)                            \
    [CP_VK_SHADER_##ID] = CP_VK_LAYOUT_##layout,
    CP_VK_KERNELS(CP_VK_KERNEL_LAYOUT)
#undef CP_VK_KERNEL_LAYOUT
};
/* The variant bits each kernel reads; others are cleared so that equal work shares one
 * pipeline. */
static const uint32_t variant_mask[CP_VK_SHADER_COUNT] = {
#define CP_VK_KERNEL_MASK(ID, file, local, batch, layout, bits, warm) [CP_VK_SHADER_##ID] = (bits),
    CP_VK_KERNELS(CP_VK_KERNEL_MASK)
#undef CP_VK_KERNEL_MASK
};
static const uint32_t warm_variant[CP_VK_SHADER_COUNT] = {
#define CP_VK_KERNEL_WARM(ID, file, local, batch, layout, bits, warm) [CP_VK_SHADER_##ID] = (warm),
    CP_VK_KERNELS(CP_VK_KERNEL_WARM)
#undef CP_VK_KERNEL_WARM
};

/* CAMPROJ_VULKAN_LOCAL_SIZE="project=128,undistort=32" and CAMPROJ_VULKAN_BATCH="project=8"
 * override the defaults (for tuning on new hardware; not needed otherwise). */
static uint32_t tuning_override(cp_setting_id variable, const char *kernel)
{
    const char *env = cp_setting(variable);
    if (env == NULL)
        return 0;
    size_t len = strlen(kernel);
    for (const char *p = env; (p = strstr(p, kernel)) != NULL; p += len) {
        bool starts = p == env || p[-1] == ',';
        if (starts && p[len] == '=')
            return (uint32_t)strtoul(p + len + 1, NULL, 10);
    }
    return 0;
}

/* A set layout of storage buffers, binding 1 a sampled image when `sampler` is given. */
static camproj_status create_set_layout(cp_vk *vk, const VkSampler *sampler,
                                        VkDescriptorSetLayout *out)
{
    VkDescriptorSetLayoutBinding bindings[CP_BINDING_COUNT];
    for (uint32_t i = 0; i < CP_BINDING_COUNT; i++)
        bindings[i] = (VkDescriptorSetLayoutBinding){
            .binding = i,
            .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
            .descriptorCount = 1,
            .stageFlags = VK_SHADER_STAGE_COMPUTE_BIT,
        };
    if (sampler) {
        bindings[CP_BINDING_IN0].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        bindings[CP_BINDING_IN0].pImmutableSamplers = sampler;
    }
    VkDescriptorSetLayoutCreateInfo set = {.sType =
                                               VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO,
                                           .bindingCount = CP_BINDING_COUNT,
                                           .pBindings = bindings};
    CP_VK_CHECK(vk, vk->fn.vkCreateDescriptorSetLayout(vk->device, &set, NULL, out));
    return CAMPROJ_OK;
}

static camproj_status create_pipeline_layout(cp_vk *vk, const VkDescriptorSetLayout *set,
                                             VkPipelineLayout *out)
{
    /* One range for every kernel: the larger of the two push-constant blocks. */
    uint32_t push_size = sizeof(cp_dispatch) > sizeof(cp_remap_dispatch)
                             ? (uint32_t)sizeof(cp_dispatch)
                             : (uint32_t)sizeof(cp_remap_dispatch);
    VkPushConstantRange push = {
        .stageFlags = VK_SHADER_STAGE_COMPUTE_BIT, .offset = 0, .size = push_size};
    VkPipelineLayoutCreateInfo layout = {.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO,
                                         .setLayoutCount = 1,
                                         .pSetLayouts = set,
                                         .pushConstantRangeCount = 1,
                                         .pPushConstantRanges = &push};
    CP_VK_CHECK(vk, vk->fn.vkCreatePipelineLayout(vk->device, &layout, NULL, out));
    return CAMPROJ_OK;
}

static camproj_status create_layouts(cp_vk *vk)
{
    /* texelFetch ignores filtering; unnormalised coordinates need nearest and clamping. */
    VkSamplerCreateInfo sampler = {.sType = VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO,
                                   .magFilter = VK_FILTER_NEAREST,
                                   .minFilter = VK_FILTER_NEAREST,
                                   .mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST,
                                   .addressModeU = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE,
                                   .addressModeV = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE,
                                   .addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE,
                                   .unnormalizedCoordinates = VK_TRUE};
    CP_VK_CHECK(vk, vk->fn.vkCreateSampler(vk->device, &sampler, NULL, &vk->sampler));
    for (int l = 0; l < CP_VK_LAYOUT_COUNT; l++) {
        const VkSampler *image = l == CP_VK_LAYOUT_IMAGE ? &vk->sampler : NULL;
        CP_TRY(create_set_layout(vk, image, &vk->set_layouts[l]));
        CP_TRY(create_pipeline_layout(vk, &vk->set_layouts[l], &vk->pipeline_layouts[l]));
    }
    return CAMPROJ_OK;
}

VkPipelineLayout cp_vk_pipeline_layout(const cp_vk *vk, cp_vk_shader_id id)
{
    return vk->pipeline_layouts[kernel_layout[id]];
}

static uint32_t normalise_variant(cp_vk_shader_id id, uint32_t variant)
{
    variant &= variant_mask[id] |
               CP_VK_VARIANT_CAMERA(CP_VK_MASK_MODEL, CP_VK_MASK_LENS, CP_VK_MASK_CAMERA_FLAGS);
    if (!(variant & CP_VK_VARIANT(CP_SPEC_HAS_OUT1)))
        variant &= ~CP_VK_VARIANT(CP_SPEC_OUT1_F64);
    return variant;
}

static void choose_local_size(cp_vk *vk, cp_vk_shader_id id)
{
    uint32_t width = tuning_override(CP_SETTING_VULKAN_LOCAL_SIZE, cp_vk_shader_binaries[id].name);
    if (width == 0)
        width = default_local_size[id];
    uint32_t batch = tuning_override(CP_SETTING_VULKAN_BATCH, cp_vk_shader_binaries[id].name);
    vk->batch[id] = batch == 0 ? default_batch[id] : (batch > 64 ? 64 : batch);
    uint32_t max = vk->props.limits.maxComputeWorkGroupSize[0];
    if (vk->props.limits.maxComputeWorkGroupInvocations < max)
        max = vk->props.limits.maxComputeWorkGroupInvocations;
    if (width > max)
        width = max;
    vk->local_size[id] = width;
}

static camproj_status create_pipeline(cp_vk *vk, cp_vk_shader_id id, uint32_t variant,
                                      VkPipeline *out)
{
    const cp_vk_shader_binary *bin = &cp_vk_shader_binaries[id];
    uint32_t width = vk->local_size[id];

    VkShaderModuleCreateInfo mod = {.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO,
                                    .codeSize = bin->size,
                                    .pCode = bin->code};
    VkShaderModule module;
    CP_VK_CHECK(vk, vk->fn.vkCreateShaderModule(vk->device, &mod, NULL, &module));
    /* Constant 0 is the width, 1..6 the variant's booleans (VkBool32), then its fields and
     * the batch (camproj_gpu.h). */
    uint32_t data[CP_SPEC_COUNT];
    VkSpecializationMapEntry entries[CP_SPEC_COUNT];
    data[CP_SPEC_LOCAL_SIZE_X] = width;
    for (uint32_t i = 1; i <= CP_SPEC_VARIANT_BITS; i++)
        data[i] = (variant >> (i - 1)) & 1u;
#define CP_VK_FIELD_DECODE(name, shift, mask) data[CP_SPEC_##name] = (variant >> (shift)) & (mask);
    CP_VK_VARIANT_FIELDS(CP_VK_FIELD_DECODE)
#undef CP_VK_FIELD_DECODE
    data[CP_SPEC_BATCH] = vk->batch[id];
    for (uint32_t i = 0; i < CP_SPEC_COUNT; i++)
        entries[i] = (VkSpecializationMapEntry){
            .constantID = i, .offset = i * (uint32_t)sizeof(uint32_t), .size = sizeof(uint32_t)};
    VkSpecializationInfo spec = {.mapEntryCount = CP_SPEC_COUNT,
                                 .pMapEntries = entries,
                                 .dataSize = sizeof data,
                                 .pData = data};
    VkComputePipelineCreateInfo info = {
        .sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO,
        .stage = {.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
                  .stage = VK_SHADER_STAGE_COMPUTE_BIT,
                  .module = module,
                  .pName = "main",
                  .pSpecializationInfo = &spec},
        .layout = cp_vk_pipeline_layout(vk, id),
    };
    VkResult r =
        vk->fn.vkCreateComputePipelines(vk->device, vk->pipeline_cache, 1, &info, NULL, out);
    /* The pipeline keeps what it needs; the module can go right away. */
    vk->fn.vkDestroyShaderModule(vk->device, module, NULL);
    if (r != VK_SUCCESS)
        return cp_vk_fail(vk, r, "vkCreateComputePipelines");
    cp_log(vk->ctx, CAMPROJ_LOG_DEBUG, "vulkan: pipeline %s variant 0x%x, workgroup %u x %u",
           bin->name, variant, width, vk->batch[id]);
    return CAMPROJ_OK;
}

/* The entry of (id, variant), or NULL; the caller holds the mutex. */
static cp_vk_pipeline_variant *find_variant(cp_vk *vk, cp_vk_shader_id id, uint32_t variant)
{
    /* A handful of variants per kernel in practice: a linear search is enough. */
    for (size_t i = 0; i < vk->n_variants[id]; i++)
        if (vk->variants[id][i].key == variant)
            return &vk->variants[id][i];
    return NULL;
}

/* An entry for (id, variant) with no pipeline yet: the calling thread compiles it, and
 * others that need it wait on pipeline_ready. The caller holds the mutex. */
static camproj_status reserve_variant(cp_vk *vk, cp_vk_shader_id id, uint32_t variant)
{
    if (vk->n_variants[id] == vk->cap_variants[id]) {
        size_t cap = vk->cap_variants[id] ? 2 * vk->cap_variants[id] : 8;
        cp_vk_pipeline_variant *grown = realloc(vk->variants[id], cap * sizeof *grown);
        if (grown == NULL)
            return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot grow the pipeline list");
        vk->variants[id] = grown;
        vk->cap_variants[id] = cap;
    }
    vk->variants[id][vk->n_variants[id]++] = (cp_vk_pipeline_variant){variant, VK_NULL_HANDLE};
    return CAMPROJ_OK;
}

/* cp_vk_pipeline_get; `counted`: whether a pipeline it makes counts as unsaved. */
static camproj_status get_pipeline(cp_vk *vk, cp_vk_shader_id id, uint32_t variant, VkPipeline *out,
                                   bool counted)
{
    variant = normalise_variant(id, variant);
    *out = VK_NULL_HANDLE;
    pthread_mutex_lock(&vk->pipeline_mutex);
    cp_vk_pipeline_variant *entry;
    /* Being compiled by another thread (the warm-up thread, or a concurrent call): wait
     * for it rather than compile it twice. If that fails, the entry goes and this thread
     * tries itself, so that it reports the failure of its own. */
    while ((entry = find_variant(vk, id, variant)) != NULL && entry->pipeline == VK_NULL_HANDLE)
        pthread_cond_wait(&vk->pipeline_ready, &vk->pipeline_mutex);
    if (entry != NULL) {
        *out = entry->pipeline;
        pthread_mutex_unlock(&vk->pipeline_mutex);
        return CAMPROJ_OK;
    }
    camproj_status s = reserve_variant(vk, id, variant);
    pthread_mutex_unlock(&vk->pipeline_mutex);
    if (s != CAMPROJ_OK)
        return s;
    /* Compiled outside the lock: a call never waits for another kernel's compilation. */
    VkPipeline made = VK_NULL_HANDLE;
    s = create_pipeline(vk, id, variant, &made);
    pthread_mutex_lock(&vk->pipeline_mutex);
    entry = find_variant(vk, id, variant);
    if (s == CAMPROJ_OK) {
        entry->pipeline = made;
        vk->pipelines_unsaved += counted;
        *out = made;
    } else {
        *entry = vk->variants[id][--vk->n_variants[id]];
    }
    pthread_cond_broadcast(&vk->pipeline_ready);
    pthread_mutex_unlock(&vk->pipeline_mutex);
    return s;
}

camproj_status cp_vk_pipeline_get(cp_vk *vk, cp_vk_shader_id id, uint32_t variant, VkPipeline *out)
{
    return get_pipeline(vk, id, variant, out, true);
}

/* Compiles every kernel's warm variant (until cancelled), then writes the on-disk cache
 * if it did not start from a file. Returns the first failure, having tried them all.
 * With a cache from a file, the warm kernels came from it, so they do not count as
 * unsaved; a kernel a call compiled meanwhile still does, and is written when the
 * context goes. */
static camproj_status warm_pipelines(cp_vk *vk)
{
    camproj_status first = CAMPROJ_OK;
    const bool counted = !vk->pipeline_cache_loaded;
    for (int id = 0; id < CP_VK_SHADER_COUNT && !atomic_load(&vk->warm_cancel); id++) {
        if (warm_variant[id] == CP_VK_NO_WARM_VARIANT)
            continue;
        VkPipeline p;
        camproj_status s = get_pipeline(vk, (cp_vk_shader_id)id, warm_variant[id], &p, counted);
        if (s != CAMPROJ_OK && first == CAMPROJ_OK)
            first = s;
    }
    pthread_mutex_lock(&vk->pipeline_mutex);
    /* Written now (the warm kernels, and whatever calls made meanwhile, which the cache
     * holds too) and again when the context goes, if it made more. */
    if (vk->pipelines_unsaved > 0 && !vk->pipeline_cache_loaded) {
        cp_vk_pipeline_cache_save(vk);
        vk->pipelines_unsaved = 0;
    }
    pthread_mutex_unlock(&vk->pipeline_mutex);
    return first;
}

static void *warm_thread_main(void *arg)
{
    cp_vk *vk = arg;
    if (warm_pipelines(vk) != CAMPROJ_OK)
        /* Nothing is lost: the first call that needs the kernel compiles it again and
         * returns this failure itself. */
        cp_log(vk->ctx, CAMPROJ_LOG_WARN,
               "vulkan: compiling the kernels after context creation failed: %s",
               camproj_last_error_message());
    return NULL;
}

camproj_status cp_vk_pipelines_create(cp_vk *vk, VkPipelineCache cache, bool compile_now)
{
    CP_TRY(create_layouts(vk));
    /* The caller's cache, or camproj's own on disk, so that the next context (in this
     * process or another) finds the kernels compiled. */
    if (cache)
        vk->pipeline_cache = cache;
    else
        cp_vk_pipeline_cache_open(vk);
    for (int id = 0; id < CP_VK_SHADER_COUNT; id++)
        choose_local_size(vk, (cp_vk_shader_id)id);
    /* Compiling the common kernels is most of a context's creation time (on lavapipe,
     * 200 of 230 ms, and a pipeline cache does not help it: docs/architecture.md,
     * "Context creation"). A thread of its own does it while the caller goes on; a call
     * that needs a kernel before then compiles it itself. */
    if (!compile_now) {
        atomic_store(&vk->warm_cancel, false);
        vk->warm_thread_started = pthread_create(&vk->warm_thread, NULL, warm_thread_main, vk) == 0;
        if (vk->warm_thread_started)
            return CAMPROJ_OK;
        cp_log(vk->ctx, CAMPROJ_LOG_DEBUG,
               "vulkan: no thread for compiling kernels; compiling now");
    }
    return warm_pipelines(vk);
}

void cp_vk_pipelines_finish_warm(cp_vk *vk)
{
    if (!vk->warm_thread_started)
        return;
    atomic_store(&vk->warm_cancel, true);
    pthread_join(vk->warm_thread, NULL);
    vk->warm_thread_started = false;
}

void cp_vk_pipelines_destroy(cp_vk *vk)
{
    if (vk->pipelines_unsaved > 0)
        cp_vk_pipeline_cache_save(vk);
    cp_vk_pipeline_cache_close(vk);
    for (int id = 0; id < CP_VK_SHADER_COUNT; id++) {
        for (size_t i = 0; i < vk->n_variants[id]; i++)
            vk->fn.vkDestroyPipeline(vk->device, vk->variants[id][i].pipeline, NULL);
        free(vk->variants[id]);
        vk->variants[id] = NULL;
        vk->n_variants[id] = vk->cap_variants[id] = 0;
    }
    for (int l = 0; l < CP_VK_LAYOUT_COUNT; l++) {
        if (vk->pipeline_layouts[l])
            vk->fn.vkDestroyPipelineLayout(vk->device, vk->pipeline_layouts[l], NULL);
        if (vk->set_layouts[l])
            vk->fn.vkDestroyDescriptorSetLayout(vk->device, vk->set_layouts[l], NULL);
    }
    if (vk->sampler)
        vk->fn.vkDestroySampler(vk->device, vk->sampler, NULL);
}
