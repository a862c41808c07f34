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
#include "core/error.h"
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
/* The kernels count the statuses they can give; OCCLUDED and NO_DEPTH come from the
 * host's depth-image passes (src/api/depth*.c), after the kernels, and need no slot. */
_Static_assert(CP_STATUS_SLOTS == CAMPROJ_POINT_OUTSIDE_IMAGE + 1, "one counter per kernel status");
_Static_assert(CP_STATUS_SLOTS <= CAMPROJ_POINT_STATUS_COUNT, "kernel statuses are statuses");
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

/* The largest parameter magnitude the float32 kernels take, and the smallest nonzero
 * scale: squares of 1e19 overflow float and squares of 1e-19 fall below its normal range,
 * so beyond these the kernels' arithmetic is not the camera's any more (a focal length of
 * 3e38 px makes every residual's rounding larger than the image). The CPU backend, in
 * double, takes any finite camera. */
#define CP_VK_PARAMETER_MAX 1e18
#define CP_VK_SCALE_MIN     1e-18

static inline camproj_status cp_vk_check_magnitude(const char *what, double x, bool is_scale)
{
    double a = fabs(x);
    if (a > CP_VK_PARAMETER_MAX || (is_scale && a < CP_VK_SCALE_MIN))
        return cp_error(CAMPROJ_ERROR_UNSUPPORTED,
                        "%s = %g is beyond what the Vulkan backend computes in float32 (scales "
                        "%g to %g, other parameters up to %g in magnitude); use the CPU backend",
                        what, x, CP_VK_SCALE_MIN, CP_VK_PARAMETER_MAX, CP_VK_PARAMETER_MAX);
    return CAMPROJ_OK;
}

/* UNSUPPORTED, naming the parameter, for a camera (and rectification / new camera matrix)
 * outside the float32 range above. The rotation is orthonormal and the tilt and domain
 * are derived, so they need no check. */
static inline camproj_status cp_vk_check_float_range(const cp_camera *c, const cp_rectify *r)
{
    static const char *const coeffs[12] = {"k1", "k2", "p1", "p2", "k3", "k4",
                                           "k5", "k6", "s1", "s2", "s3", "s4"};
    if (c->model == CP_MODEL_AFFINE) {
        for (int i = 0; i < 8; i++)
            CP_TRY(cp_vk_check_magnitude("an affine matrix entry", c->affine[i], false));
    } else {
        CP_TRY(cp_vk_check_magnitude("the focal length fx", c->fx, true));
        CP_TRY(cp_vk_check_magnitude("the focal length fy", c->fy, true));
        CP_TRY(cp_vk_check_magnitude("the skew", c->skew, false));
        CP_TRY(cp_vk_check_magnitude("the principal point cx", c->cx, false));
        CP_TRY(cp_vk_check_magnitude("the principal point cy", c->cy, false));
        CP_TRY(cp_vk_check_magnitude("the reference depth", c->z_ref, true));
        for (int i = 0; i < 12; i++)
            CP_TRY(cp_vk_check_magnitude(coeffs[i], c->k[i], false));
    }
    for (int i = 0; i < 3; i++)
        CP_TRY(cp_vk_check_magnitude("a translation component", c->trans[i], false));
    if (r->to_pixels != 0u || r->fx != 0.0) { /* new intrinsics, or a map's ideal camera */
        CP_TRY(cp_vk_check_magnitude("the new focal length fx", r->fx, true));
        CP_TRY(cp_vk_check_magnitude("the new focal length fy", r->fy, true));
        CP_TRY(cp_vk_check_magnitude("the new skew", r->skew, false));
        CP_TRY(cp_vk_check_magnitude("the new principal point cx", r->cx, false));
        CP_TRY(cp_vk_check_magnitude("the new principal point cy", r->cy, false));
    }
    return CAMPROJ_OK;
}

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
