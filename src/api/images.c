/* Image views: validation shared by maps, remap and the undistorter. */
#include "api/images.h"

#include <stdint.h>

#include "core/error.h"

size_t cp_pixel_scalar_size(camproj_pixel_type type)
{
    switch (type) {
    case CAMPROJ_PIXEL_U8: return 1;
    case CAMPROJ_PIXEL_U16: return 2;
    case CAMPROJ_PIXEL_F32: return 4;
    case CAMPROJ_PIXEL_U32: return 4;
    }
    return 0;
}

static camproj_status check_image(const camproj_image_view *v, unsigned channels, bool index,
                                  const char *name, cp_image *out);

camproj_status cp_check_image(const camproj_image_view *v, unsigned channels, const char *name,
                              cp_image *out)
{
    return check_image(v, channels, false, name, out);
}

camproj_status cp_check_index_image(const camproj_image_view *v, const char *name, cp_image *out)
{
    CP_TRY(check_image(v, 1, true, name, out));
    if (v->type != CAMPROJ_PIXEL_U32)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s must be CAMPROJ_PIXEL_U32", name);
    return CAMPROJ_OK;
}

static camproj_status check_image(const camproj_image_view *v, unsigned channels, bool index,
                                  const char *name, cp_image *out)
{
    if (v == NULL)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s is NULL", name);
    if (v->data == NULL)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s.data is NULL", name);
    if (v->width == 0 || v->height == 0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s is %ux%u: sizes must be positive", name,
                        v->width, v->height);
    size_t scalar = cp_pixel_scalar_size(v->type);
    if (scalar == 0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s.type %d is not a camproj_pixel_type",
                        name, (int)v->type);
    if (v->type == CAMPROJ_PIXEL_U32 && !index)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "%s.type is CAMPROJ_PIXEL_U32, which only depth rendering's index and hit "
                        "images take: U8, U16 or F32 here",
                        name);
    if (channels != 0 ? v->channels != channels
                      : !(v->channels == 1 || v->channels == 3 || v->channels == 4)) {
        if (channels != 0)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s must have %u channel%s, not %u",
                            name, channels, channels == 1 ? "" : "s", v->channels);
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "%s has %u channels: 1, 3 or 4 are supported", name, v->channels);
    }
    size_t pixel = scalar * v->channels;
    if ((size_t)v->width > SIZE_MAX / pixel)
        return cp_error(CAMPROJ_ERROR_SIZE_OVERFLOW, "%s: a row of %u pixels overflows", name,
                        v->width);
    size_t row = pixel * v->width;
    if (v->stride < row)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "%s.stride %zu is smaller than a row (%zu bytes)", name, v->stride, row);
    if ((size_t)(v->height - 1) > (SIZE_MAX - row) / v->stride)
        return cp_error(CAMPROJ_ERROR_SIZE_OVERFLOW, "%s: %u rows of stride %zu overflow", name,
                        v->height, v->stride);
    size_t extent = (size_t)(v->height - 1) * v->stride + row;
    if ((uintptr_t)v->data > UINTPTR_MAX - extent)
        return cp_error(CAMPROJ_ERROR_SIZE_OVERFLOW, "%s runs past the end of the address space",
                        name);
    *out = (cp_image){v->data, v->width, v->height, v->stride, v->channels,
                      v->type, scalar,   row,       extent};
    return CAMPROJ_OK;
}

bool cp_images_overlap(const cp_image *a, const cp_image *b)
{
    const unsigned char *pa = a->data, *pb = b->data;
    return pa < pb + b->extent && pb < pa + a->extent;
}
