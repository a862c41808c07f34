/* Internal: checked image views. */
#ifndef CAMPROJ_API_IMAGES_H
#define CAMPROJ_API_IMAGES_H

#include <stdbool.h>
#include <stddef.h>
#include <string.h>

#include "camproj/image.h"
#include "camproj/status.h"

/* A view that passed validation: every extent fits in size_t. */
typedef struct cp_image {
    unsigned char *data;
    size_t width, height;
    size_t stride; /* bytes */
    unsigned channels;
    camproj_pixel_type type;
    size_t scalar_size; /* bytes per channel */
    size_t row_bytes;   /* width * channels * scalar_size */
    size_t extent;      /* bytes from the first to one past the last byte of the image */
} cp_image;

size_t cp_pixel_scalar_size(camproj_pixel_type type);

/* Validates a view: data, positive sizes, a known type, 1, 3 or 4 channels (or exactly
 * `channels` when it is not 0), a stride of at least a row, extents that fit in memory. */
camproj_status cp_check_image(const camproj_image_view *v, unsigned channels, const char *name,
                              cp_image *out);

/* The same for an index image: 1 channel of CAMPROJ_PIXEL_U32 (which cp_check_image
 * refuses, so that no pixel path meets it). */
camproj_status cp_check_index_image(const camproj_image_view *v, const char *name, cp_image *out);

bool cp_images_overlap(const cp_image *a, const cp_image *b);

static inline unsigned char *cp_image_row(const cp_image *im, size_t y)
{
    return im->data + y * im->stride;
}

/* One pixel's bytes (at most 16: 4 channels of 4 bytes) copied with the size a constant
 * where it is a common one: memcpy of a size known only at run time is a call per pixel. */
static inline __attribute__((always_inline)) void cp_copy_pixel(unsigned char *dst,
                                                                const unsigned char *src,
                                                                size_t bytes)
{
    switch (bytes) {
    case 1: memcpy(dst, src, 1); break;
    case 2: memcpy(dst, src, 2); break;
    case 3: memcpy(dst, src, 3); break;
    case 4: memcpy(dst, src, 4); break;
    case 6: memcpy(dst, src, 6); break;
    case 8: memcpy(dst, src, 8); break;
    case 12: memcpy(dst, src, 12); break;
    case 16: memcpy(dst, src, 16); break;
    default: memcpy(dst, src, bytes); break;
    }
}

#endif
