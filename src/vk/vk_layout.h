/* Internal: the data the Vulkan kernels read, in C. The camera and rectification blocks
 * are generated from the same field lists as the shaders' structs (CP_CAMERA_FIELDS and
 * CP_RECTIFY_FIELDS in shaders/camproj_model.h), with every real as float: in std430 a
 * struct of 4-byte scalars and float arrays is tightly packed, exactly like this C struct,
 * which the asserts below pin down. */
#ifndef CAMPROJ_VK_LAYOUT_H
#define CAMPROJ_VK_LAYOUT_H

#include <stddef.h>
#include <stdint.h>

#include "api/views.h"
#include "camproj/image.h"
#include "camproj/remap.h"
#include "camproj/status.h"
#include "core/model.h"

#include "camproj_gpu.h"

#define CP_GPU_UINT(name)           uint32_t name;
#define CP_GPU_REAL(name)           float name;
#define CP_GPU_ARRAY(name, n)       float name[n];
#define CP_GPU_COUNT_ONE(name)      +1
#define CP_GPU_COUNT_ARRAY(name, n) +(n)

typedef struct cp_gpu_camera {
    CP_CAMERA_FIELDS(CP_GPU_UINT, CP_GPU_REAL, CP_GPU_ARRAY)
} cp_gpu_camera;

typedef struct cp_gpu_rectify {
    CP_RECTIFY_FIELDS(CP_GPU_UINT, CP_GPU_REAL, CP_GPU_ARRAY)
} cp_gpu_rectify;

/* The Params block of shaders/kernel_io.glsl. */
typedef struct cp_gpu_params {
    cp_gpu_camera camera;
    cp_gpu_rectify rectify;
} cp_gpu_params;

enum {
    CP_GPU_CAMERA_SCALARS =
        0 CP_CAMERA_FIELDS(CP_GPU_COUNT_ONE, CP_GPU_COUNT_ONE, CP_GPU_COUNT_ARRAY),
    CP_GPU_RECTIFY_SCALARS =
        0 CP_RECTIFY_FIELDS(CP_GPU_COUNT_ONE, CP_GPU_COUNT_ONE, CP_GPU_COUNT_ARRAY),
};

_Static_assert(sizeof(cp_gpu_camera) == 4 * CP_GPU_CAMERA_SCALARS, "std430: no padding");
_Static_assert(sizeof(cp_gpu_rectify) == 4 * CP_GPU_RECTIFY_SCALARS, "std430: no padding");
_Static_assert(offsetof(cp_gpu_params, rectify) == sizeof(cp_gpu_camera),
               "std430: the rectify block follows the camera");
_Static_assert(sizeof(cp_dispatch) == 4 * CP_DISPATCH_WORDS, "push constants: no padding");
_Static_assert(sizeof(cp_dispatch) <= 128, "push constants fit the guaranteed 128 bytes");
_Static_assert(sizeof(cp_remap_dispatch) == 4 * CP_REMAP_DISPATCH_WORDS,
               "push constants: no padding");
_Static_assert(sizeof(cp_remap_dispatch) <= 128, "push constants fit the guaranteed 128 bytes");
_Static_assert(CP_STATUS_SLOTS == CAMPROJ_POINT_STATUS_COUNT, "one counter per status");
_Static_assert(CP_PIXEL_U8 == CAMPROJ_PIXEL_U8 && CP_PIXEL_U16 == CAMPROJ_PIXEL_U16 &&
                   CP_PIXEL_F32 == CAMPROJ_PIXEL_F32,
               "pixel type ids");
_Static_assert(CP_INTERPOLATION_BILINEAR == CAMPROJ_INTERPOLATION_BILINEAR &&
                   CP_INTERPOLATION_NEAREST == CAMPROJ_INTERPOLATION_NEAREST &&
                   CP_INTERPOLATION_BICUBIC == CAMPROJ_INTERPOLATION_BICUBIC,
               "interpolation ids");
_Static_assert(CP_BORDER_CONSTANT == CAMPROJ_BORDER_CONSTANT &&
                   CP_BORDER_REPLICATE == CAMPROJ_BORDER_REPLICATE &&
                   CP_BORDER_TRANSPARENT == CAMPROJ_BORDER_TRANSPARENT,
               "border ids");

/* The double-precision prepared camera, rounded to what the kernels read. */
static inline void cp_gpu_pack(const cp_camera *c, const cp_rectify *r, cp_gpu_params *out)
{
#define CP_PACK_UINT(name) g->name = s->name;
#define CP_PACK_REAL(name) g->name = cp_float_saturated(s->name);
#define CP_PACK_ARRAY(name, n)                                                                     \
    for (int i_ = 0; i_ < (n); i_++)                                                               \
        g->name[i_] = cp_float_saturated(s->name[i_]);
    {
        cp_gpu_camera *g = &out->camera;
        const cp_camera *s = c;
        CP_CAMERA_FIELDS(CP_PACK_UINT, CP_PACK_REAL, CP_PACK_ARRAY)
    }
    {
        cp_gpu_rectify *g = &out->rectify;
        const cp_rectify *s = r;
        CP_RECTIFY_FIELDS(CP_PACK_UINT, CP_PACK_REAL, CP_PACK_ARRAY)
    }
#undef CP_PACK_UINT
#undef CP_PACK_REAL
#undef CP_PACK_ARRAY
}

#endif
