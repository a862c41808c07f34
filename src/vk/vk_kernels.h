/* Internal: the compute kernels, listed once. Everything that must agree with this list
 * is generated from it:
 * - the shader ids below (cp_vk_shader_id);
 * - the shaders the build compiles, in this order: src/CMakeLists.txt reads the
 *   CP_VK_KERNEL(...) lines of this file (one kernel a line, its file name second);
 * - the embedded binaries (cmake/embed_spirv.cmake writes them indexed by these ids);
 * - each kernel's tuning and pipeline set-up (vk_pipelines.c).
 *
 * CP_VK_KERNEL(ID, file, local_size, batch, layout, variant_bits, warm_variant):
 *   ID            CP_VK_SHADER_<ID>
 *   file          shaders/<file>.comp
 *   local_size    default workgroup width. Measured on lavapipe (decision record 0013):
 *                 projection and maps are bandwidth-bound and like
 *                 wide groups; the iterative solvers diverge per point and prefer narrow
 *                 ones; real GPUs are fine with either. CAMPROJ_VULKAN_LOCAL_SIZE
 *                 overrides it (vk_pipelines.c).
 *   batch         elements per invocation (CP_SPEC_BATCH; remap covers rows with its x
 *                 axis and needs none). CAMPROJ_VULKAN_BATCH overrides it.
 *   layout        BUFFERS (every binding a storage buffer) or IMAGE (binding IN0 a
 *                 sampled image, for remap_image.comp)
 *   variant_bits  the CP_VK_VARIANT bits the kernel reads (others are cleared so that
 *                 equal work shares one pipeline); the camera kind always counts
 *   warm_variant  the pipeline made when the context is created, so that a context that
 *                 cannot build its kernels fails then rather than at its first call: the
 *                 most common use, or CP_VK_NO_WARM_VARIANT for an alternative that is
 *                 selected by the environment and made on first use.
 */
#ifndef CAMPROJ_VK_KERNELS_H
#define CAMPROJ_VK_KERNELS_H

#include "camproj/image.h"
#include "camproj/remap.h"
#include "core/lens_models.h"
#include "core/model.h"

#include "camproj_gpu.h"

/* A variant key: bit (id - 1) for each boolean specialization constant 1..
 * CP_SPEC_VARIANT_BITS, then the fields below, each (CP_SPEC_<name>, first bit, mask);
 * vk_pipelines.c turns a key back into constants with the same list. */
#define CP_VK_VARIANT(spec_id) (1u << ((spec_id)-1))
#define CP_VK_VARIANT_FIELDS(X)                                                                    \
    X(MODEL, 8, 3u)                                                                                \
    X(LENS, 10, 15u)                                                                               \
    X(CAMERA_FLAGS, 14, 7u)                                                                        \
    X(PIXEL_TYPE, 17, 3u)                                                                          \
    X(CHANNELS, 19, 7u)                                                                            \
    X(INTERPOLATION, 22, 3u)                                                                       \
    X(BORDER, 24, 3u)                                                                              \
    X(MAP_FORM, 26, 3u)
enum {
#define CP_VK_FIELD_CONSTANTS(name, shift, mask)                                                   \
    CP_VK_SHIFT_##name = shift, CP_VK_MASK_##name = mask,
    CP_VK_VARIANT_FIELDS(CP_VK_FIELD_CONSTANTS)
#undef CP_VK_FIELD_CONSTANTS
};
_Static_assert(CP_SPEC_VARIANT_BITS <= 8, "the boolean bits end where the fields begin");
_Static_assert(CP_VK_MASK_CAMERA_FLAGS >= (CP_FLAG_TILT | CP_FLAG_IMAGE_BOUNDS | CP_FLAG_RATIONAL),
               "every camera flag is part of the variant key");
_Static_assert(CP_VK_MASK_LENS >= CP_LENS_MODEL_COUNT - 1, "every lens is part of the key");
#define CP_VK_FIELD(name, value) (((uint32_t)(value)&CP_VK_MASK_##name) << CP_VK_SHIFT_##name)
/* The camera-kind part of a variant key. */
#define CP_VK_VARIANT_CAMERA(model, lens, flags)                                                   \
    (CP_VK_FIELD(MODEL, model) | CP_VK_FIELD(LENS, lens) | CP_VK_FIELD(CAMERA_FLAGS, flags))
/* The remap kernel's part of a variant key. */
#define CP_VK_VARIANT_REMAP(type, channels, interpolation, border, map_form)                       \
    (CP_VK_FIELD(PIXEL_TYPE, type) | CP_VK_FIELD(CHANNELS, channels) |                             \
     CP_VK_FIELD(INTERPOLATION, interpolation) | CP_VK_FIELD(BORDER, border) |                     \
     CP_VK_FIELD(MAP_FORM, map_form))
#define CP_VK_VARIANT_REMAP_ALL CP_VK_VARIANT_REMAP(~0u, ~0u, ~0u, ~0u, ~0u)
#define CP_VK_NO_WARM_VARIANT   UINT32_MAX

#define CP_VK_F64(spec) CP_VK_VARIANT(CP_SPEC_##spec##_F64)
#define CP_VK_HAS(spec) CP_VK_VARIANT(CP_SPEC_HAS_##spec)
/* float32 arrays with a status output, for a Brown-Conrady perspective camera (with image
 * bounds, except for maps, whose camera never has them: cp_map_source). */
#define CP_VK_WARM_POINTS                                                                          \
    (CP_VK_HAS(STATUS) |                                                                           \
     CP_VK_VARIANT_CAMERA(CP_MODEL_PERSPECTIVE, CP_LENS_BROWN_CONRADY, CP_FLAG_IMAGE_BOUNDS))
#define CP_VK_WARM_MAP                                                                             \
    (CP_VK_HAS(STATUS) | CP_VK_VARIANT_CAMERA(CP_MODEL_PERSPECTIVE, CP_LENS_BROWN_CONRADY, 0u))
#define CP_VK_WARM_REMAP                                                                           \
    CP_VK_VARIANT_REMAP(CAMPROJ_PIXEL_U8, 3u, CAMPROJ_INTERPOLATION_BILINEAR,                      \
                        CAMPROJ_BORDER_CONSTANT, CP_MAP_INTERLEAVED)

/* clang-format off */
#define CP_VK_KERNELS(CP_VK_KERNEL)                                                                \
    CP_VK_KERNEL(PROJECT, project, 256, 4, BUFFERS,                                                \
                 CP_VK_F64(IN0) | CP_VK_F64(OUT0) | CP_VK_F64(OUT1) | CP_VK_HAS(OUT1) |            \
                     CP_VK_HAS(STATUS),                                                            \
                 CP_VK_WARM_POINTS)                                                                \
    CP_VK_KERNEL(UNPROJECT, unproject, 64, 4, BUFFERS,                                             \
                 CP_VK_F64(IN0) | CP_VK_F64(IN1) | CP_VK_F64(OUT0) | CP_VK_HAS(STATUS),            \
                 CP_VK_WARM_POINTS)                                                                \
    CP_VK_KERNEL(UNDISTORT, undistort, 64, 4, BUFFERS,                                             \
                 CP_VK_F64(IN0) | CP_VK_F64(OUT0) | CP_VK_HAS(STATUS), CP_VK_WARM_POINTS)          \
    CP_VK_KERNEL(MAP, map, 256, 4, BUFFERS, CP_VK_HAS(OUT1) | CP_VK_HAS(STATUS), CP_VK_WARM_MAP)   \
    CP_VK_KERNEL(REMAP, remap, 64, 1, BUFFERS, CP_VK_VARIANT_REMAP_ALL, CP_VK_WARM_REMAP)          \
    CP_VK_KERNEL(REMAP_IMAGE, remap_image, 64, 1, IMAGE, CP_VK_VARIANT_REMAP_ALL,                  \
                 CP_VK_NO_WARM_VARIANT)                                                            \
    CP_VK_KERNEL(DEPTH64, depth64, 256, 1, BUFFERS, CP_VK_F64(IN0), CP_VK_NO_WARM_VARIANT)        \
    CP_VK_KERNEL(DEPTH32, depth32, 256, 1, BUFFERS, CP_VK_F64(IN0), CP_VK_NO_WARM_VARIANT)        \
    CP_VK_KERNEL(TO_POINTS, to_points, 256, 4, BUFFERS, CP_VK_F64(OUT0) | CP_VK_HAS(STATUS),      \
                 CP_VK_NO_WARM_VARIANT)
/* clang-format on */

typedef enum cp_vk_shader_id {
#define CP_VK_KERNEL_ID(ID, file, local_size, batch, layout, bits, warm) CP_VK_SHADER_##ID,
    CP_VK_KERNELS(CP_VK_KERNEL_ID)
#undef CP_VK_KERNEL_ID
        CP_VK_SHADER_COUNT
} cp_vk_shader_id;

typedef enum cp_vk_set_layout {
    CP_VK_LAYOUT_BUFFERS = 0,
    CP_VK_LAYOUT_IMAGE = 1,
    CP_VK_LAYOUT_COUNT
} cp_vk_set_layout;

typedef struct cp_vk_shader_binary {
    const char *name;
    const uint32_t *code;
    size_t size; /* bytes */
} cp_vk_shader_binary;

/* Generated (vk_shaders.c), indexed by cp_vk_shader_id. */
extern const cp_vk_shader_binary cp_vk_shader_binaries[CP_VK_SHADER_COUNT];

#endif
