/* Images and maps for the remap and undistortion suites. */
#ifndef CAMPROJ_TESTS_IMAGE_UTIL_H
#define CAMPROJ_TESTS_IMAGE_UTIL_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "test_util.h"

/* An undistorter case as the suites draw it: its frames' type and channels (arguments of
 * camproj_undistorter_create) beside its options. */
typedef struct undistorter_case {
    camproj_pixel_type type;
    unsigned channels;
    camproj_undistorter_options o;
} undistorter_case;

/* U8 frames of 3 channels, the default options. */
static inline undistorter_case undistorter_case_default(void)
{
    undistorter_case c;
    memset(&c, 0, sizeof c);
    c.type = CAMPROJ_PIXEL_U8;
    c.channels = 3;
    return c;
}

/* camproj's interpolation for OpenCV's number of it (0 nearest, 1 linear, 2 cubic): the
 * suites loop over OpenCV's numbers, which differ from camproj's (bilinear is camproj's 0
 * so that zeroed options are the default). */
static inline camproj_interpolation interp_of_cv(int cv_interpolation)
{
    static const camproj_interpolation by_cv[3] = {CAMPROJ_INTERPOLATION_NEAREST,
                                                   CAMPROJ_INTERPOLATION_BILINEAR,
                                                   CAMPROJ_INTERPOLATION_BICUBIC};
    return by_cv[cv_interpolation];
}

static inline size_t scalar_size(camproj_pixel_type t)
{
    return t == CAMPROJ_PIXEL_U8 ? 1 : (t == CAMPROJ_PIXEL_U16 ? 2 : 4);
}

static inline double get_px(const void *data, camproj_pixel_type t, size_t i)
{
    if (t == CAMPROJ_PIXEL_U8)
        return ((const uint8_t *)data)[i];
    if (t == CAMPROJ_PIXEL_U16)
        return ((const uint16_t *)data)[i];
    return ((const float *)data)[i];
}

static inline void set_px(void *data, camproj_pixel_type t, size_t i, double v)
{
    if (t == CAMPROJ_PIXEL_U8)
        ((uint8_t *)data)[i] = (uint8_t)v;
    else if (t == CAMPROJ_PIXEL_U16)
        ((uint16_t *)data)[i] = (uint16_t)v;
    else
        ((float *)data)[i] = (float)v;
}

static inline double type_max(camproj_pixel_type t)
{
    return t == CAMPROJ_PIXEL_U8 ? 255 : (t == CAMPROJ_PIXEL_U16 ? 65535 : 1000);
}

/* A smooth image with some texture (random values would make every comparison a test
 * of rounding only). */
static inline void *make_image(test_rng *rng, uint32_t w, uint32_t h, unsigned cn,
                               camproj_pixel_type t)
{
    size_t n = (size_t)w * h * cn;
    void *data = malloc(n * scalar_size(t));
    double top = type_max(t);
    for (size_t i = 0; i < n; i++) {
        size_t p = i / cn, c = i % cn;
        double x = (double)(p % w), y = (double)(p / w);
        double v =
            0.5 + 0.35 * sin(0.3 * x + (double)c) * cos(0.23 * y) + 0.1 * rng_uniform(rng, -1, 1);
        set_px(data, t, i, t == CAMPROJ_PIXEL_F32 ? v * top - 0.3 * top : floor(v * top));
    }
    return data;
}

/* Positions on the 1/32 grid over [-3, w + 3) x [-3, h + 3), with exact integers and
 * halves mixed in. */
static inline float *make_map(test_rng *rng, uint32_t dw, uint32_t dh, uint32_t sw, uint32_t sh)
{
    size_t n = (size_t)dw * dh;
    float *m = malloc(2 * sizeof(float) * n);
    for (size_t i = 0; i < 2 * n; i++) {
        double extent = (i % 2 ? sh : sw) + 6.0;
        double v = floor(rng_uniform(rng, 0, extent) * 32.0) / 32.0 - 3.0;
        if (rng_next(rng) % 8 == 0)
            v = floor(v);
        m[i] = (float)v;
    }
    return m;
}

static inline camproj_image_view view(void *data, uint32_t w, uint32_t h, unsigned cn,
                                      camproj_pixel_type t)
{
    camproj_image_view v = {data, w, h, (size_t)w * cn * scalar_size(t), cn, t};
    return v;
}

#endif
