/**
 * @file camproj/image.h
 * @brief Image views: the caller's pixels, described, never owned.
 *
 * A view names the first pixel, the size in pixels, the row stride in bytes (at least
 * width * channels * the pixel size; rows may be padded), the channel count and the pixel
 * type. Channels are interleaved (RGBRGB...). The library never keeps a view past a call.
 */
#ifndef CAMPROJ_IMAGE_H
#define CAMPROJ_IMAGE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum camproj_pixel_type {
    CAMPROJ_PIXEL_U8 = 1,  /**< unsigned 8-bit */
    CAMPROJ_PIXEL_U16 = 2, /**< unsigned 16-bit, host byte order */
    CAMPROJ_PIXEL_F32 = 3, /**< 32-bit float */
    /** unsigned 32-bit, host byte order: the index and hit-count images of
     *  camproj_render_depth() (camproj/depth.h); maps, remap and undistorters refuse it. */
    CAMPROJ_PIXEL_U32 = 4,
} camproj_pixel_type;

typedef struct camproj_image_view {
    void *data;
    uint32_t width, height; /**< pixels */
    size_t stride;          /**< bytes from one row to the next */
    unsigned channels;      /**< interleaved channels per pixel */
    camproj_pixel_type type;
} camproj_image_view;

#ifdef __cplusplus
}
#endif

#endif
