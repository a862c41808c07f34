/* Internal: the CPU remap's pixel arithmetic, written once for every pixel type, channel
 * count and interpolation and inlined with those as constants: loads and stores, cubic
 * weights, index clamps, the border rule and remap_row, the reference row every faster
 * row falls back to. The formulas (weights, the clamp of far positions, rounding) are
 * shaders/camproj_remap.h's, shared with the remap kernels. Included by the files of the
 * remap: cpu_remap_rows.c (the rows at each SIMD level), cpu_remap_avx2.c (8-bit bilinear
 * with AVX2). */
#ifndef CAMPROJ_CPU_REMAP_PIXELS_H
#define CAMPROJ_CPU_REMAP_PIXELS_H

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "backend.h"
#include "camproj/remap.h"

#include "camproj_remap.h"

#define CP_INLINE static inline __attribute__((always_inline))

CP_INLINE float load(const unsigned char *p, size_t i, camproj_pixel_type type)
{
    switch (type) {
    case CAMPROJ_PIXEL_U8: return (float)p[i];
    case CAMPROJ_PIXEL_U16: {
        uint16_t v;
        memcpy(&v, p + 2 * i, sizeof v);
        return (float)v;
    }
    default: {
        float v;
        memcpy(&v, p + 4 * i, sizeof v);
        return v;
    }
    }
}

CP_INLINE void store(unsigned char *p, size_t i, camproj_pixel_type type, float v)
{
    switch (type) {
    /* NaN cannot occur: finite pixels, finite weights. */
    case CAMPROJ_PIXEL_U8: p[i] = (unsigned char)cp_remap_round_saturate(v, 255.0f); break;
    case CAMPROJ_PIXEL_U16: {
        uint16_t o = (uint16_t)cp_remap_round_saturate(v, 65535.0f);
        memcpy(p + 2 * i, &o, sizeof o);
        break;
    }
    default: memcpy(p + 4 * i, &v, sizeof v); break;
    }
}

/* A convex combination of pixels cannot leave the type's range except by rounding error,
 * which the conversion absorbs: cp_remap_round_saturate without its clamp (bilinear). */
CP_INLINE void store_convex(unsigned char *p, size_t i, camproj_pixel_type type, float v)
{
    if (type == CAMPROJ_PIXEL_U8)
        p[i] = (unsigned char)(v + 0.5f);
    else if (type == CAMPROJ_PIXEL_U16) {
        uint16_t o = (uint16_t)(v + 0.5f);
        memcpy(p + 2 * i, &o, sizeof o);
    } else
        memcpy(p + 4 * i, &v, sizeof v);
}

/* Bytes per pixel, a constant of each instance (s->scalar_size is not). */
CP_INLINE size_t pixel_bytes(unsigned cn, camproj_pixel_type type)
{
    return cn * (type == CAMPROJ_PIXEL_U8 ? 1u : (type == CAMPROJ_PIXEL_U16 ? 2u : 4u));
}

CP_INLINE void cubic_weights(float t, float w[4])
{
    cp_cubic4 c = cp_cubic_weights(t);
    w[0] = c.w0, w[1] = c.w1, w[2] = c.w2, w[3] = c.w3;
}

/* floor and round-half-even of a clamped coordinate, without libm calls (the baseline
 * x86-64 has no rounding instruction, and these run twice per pixel). */
CP_INLINE int64_t floor_index(float x)
{
    int64_t t = (int64_t)x; /* truncates toward zero */
    return t - ((float)t > x);
}

CP_INLINE int64_t clamp_index(int64_t i, int64_t n)
{
    return i < 0 ? 0 : (i >= n ? n - 1 : i);
}

CP_INLINE void write_border(const cp_remap_job *job, unsigned char *drow, size_t u, unsigned cn,
                            camproj_pixel_type type)
{
    if (job->border == CAMPROJ_BORDER_TRANSPARENT)
        return;
    for (unsigned c = 0; c < cn; c++)
        store(drow, u * cn + c, type, job->border_value[c]);
}

/* The border path for any interpolation: taps [ix0, ix0 + taps) x [iy0, iy0 + taps) with
 * weights wx, wy; taps of zero weight are not part of the footprint. */
CP_INLINE void border_pixel(const cp_remap_job *job, unsigned char *drow, size_t u, unsigned cn,
                            camproj_pixel_type type, int64_t ix0, int64_t iy0, const float *wx,
                            const float *wy, int taps)
{
    const cp_image *s = &job->src;
    const int64_t w = (int64_t)s->width, h = (int64_t)s->height;
    if (job->border == CAMPROJ_BORDER_TRANSPARENT) {
        for (int j = 0; j < taps; j++)
            for (int i = 0; i < taps; i++)
                if (wx[i] != 0.0f && wy[j] != 0.0f &&
                    (ix0 + i < 0 || ix0 + i >= w || iy0 + j < 0 || iy0 + j >= h))
                    return;
    }
    /* The taps' values (the border value where a tap is outside), then the same sums as
     * the interior and the Vulkan kernels: lerps for bilinear, rows then columns for
     * bicubic, so that the border is no less exact than the inside. */
    float tap[4][4][4];
    for (int j = 0; j < taps; j++) {
        int64_t y = iy0 + j;
        bool y_in = y >= 0 && y < h;
        if (job->border == CAMPROJ_BORDER_REPLICATE)
            y = clamp_index(y, h), y_in = true;
        for (int i = 0; i < taps; i++) {
            int64_t x = ix0 + i;
            bool in = y_in && x >= 0 && x < w;
            if (job->border == CAMPROJ_BORDER_REPLICATE)
                x = clamp_index(x, w), in = true;
            if (in) {
                const unsigned char *p = cp_image_row(s, (size_t)y);
                for (unsigned c = 0; c < cn; c++)
                    tap[j][i][c] = load(p, (size_t)x * cn + c, type);
            } else {
                /* All four: with cn's trip count the compiler made this a memcpy call
                 * for every tap outside the source. */
                for (unsigned c = 0; c < 4; c++)
                    tap[j][i][c] = job->border_value[c];
            }
        }
    }
    for (unsigned c = 0; c < cn; c++) {
        float v;
        if (taps == 1) {
            v = tap[0][0][c];
        } else if (taps == 2) {
            v = cp_remap_lerp(cp_remap_lerp(tap[0][0][c], tap[0][1][c], wx[1]),
                              cp_remap_lerp(tap[1][0][c], tap[1][1][c], wx[1]), wy[1]);
        } else {
            v = 0.0f;
            for (int j = 0; j < 4; j++)
                v += wy[j] * (wx[0] * tap[j][0][c] + wx[1] * tap[j][1][c] + wx[2] * tap[j][2][c] +
                              wx[3] * tap[j][3][c]);
            v /= CP_BICUBIC_SUM_SCALE;
        }
        store(drow, u * cn + c, type, v);
    }
}

/* Pixels [u0, u1) of row v. */
CP_INLINE void remap_row(const cp_remap_job *job, size_t v, const float *xs, const float *ys,
                         size_t step, unsigned cn, camproj_pixel_type type, unsigned interp,
                         size_t u0, size_t u1)
{
    const cp_image *s = &job->src;
    unsigned char *drow = cp_image_row(&job->dst, v);
    const unsigned char *src = s->data;
    const size_t stride = s->stride;
    const int64_t w = (int64_t)s->width, h = (int64_t)s->height;
    const size_t pixel_size = pixel_bytes(cn, type);
    /* Bilinear taps x and x + 1 are both inside for x in [0, w - 1): as floats, exact
     * (a width above 2^24 only makes the test stricter, never wrong). */
    const float wm1 = (float)(w - 1), hm1 = (float)(h - 1);
    for (size_t u = u0; u < u1; u++) {
        float x = xs[u * step], y = ys[u * step];
        if (!(x == x && y == y)) { /* NaN: no source (cp_remap_clamp) */
            write_border(job, drow, u, cn, type);
            continue;
        }
        if (interp == CAMPROJ_INTERPOLATION_BILINEAR && x >= 0.0f && y >= 0.0f && x < wm1 &&
            y < hm1) {
            /* The common case first, with nothing to clamp: x >= 0, so truncation floors. */
            size_t ix = (size_t)x, iy = (size_t)y;
            float ax = x - (float)ix, ay = y - (float)iy;
            const unsigned char *p0 = src + iy * stride + ix * pixel_size;
            const unsigned char *p1 = p0 + stride;
            for (unsigned c = 0; c < cn; c++) {
                float t0 = load(p0, c, type), t1 = load(p0, cn + c, type);
                float b0 = load(p1, c, type), b1 = load(p1, cn + c, type);
                float top = cp_remap_lerp(t0, t1, ax), bottom = cp_remap_lerp(b0, b1, ax);
                store_convex(drow, u * cn + c, type, cp_remap_lerp(top, bottom, ay));
            }
            continue;
        }
        x = cp_remap_clamp(x, (float)w);
        y = cp_remap_clamp(y, (float)h);
        if (interp == CAMPROJ_INTERPOLATION_NEAREST) {
            int64_t ix = (int64_t)rintf(x), iy = (int64_t)rintf(y);
            if (ix >= 0 && ix < w && iy >= 0 && iy < h) {
                /* The pixel itself: load and store would convert each channel to float and
                 * back, which for a source pixel gives back the same bytes. */
                memcpy(drow + u * pixel_size, src + (size_t)iy * stride + (size_t)ix * pixel_size,
                       pixel_size);
            } else {
                const float one = 1.0f;
                border_pixel(job, drow, u, cn, type, ix, iy, &one, &one, 1);
            }
            continue;
        }
        int64_t ix = floor_index(x), iy = floor_index(y);
        float ax = x - (float)ix, ay = y - (float)iy;
        if (interp == CAMPROJ_INTERPOLATION_BILINEAR) {
            /* Positions with all four taps inside took the fast path above (but for widths
             * beyond 2^24, where its float test is stricter; border_pixel is right there too). */
            const float wx[2] = {1.0f - ax, ax}, wy[2] = {1.0f - ay, ay};
            border_pixel(job, drow, u, cn, type, ix, iy, wx, wy, 2);
            continue;
        }
        float wx[4], wy[4];
        cubic_weights(ax, wx);
        cubic_weights(ay, wy);
        for (int k = 0; k < 4; k++)
            wx[k] *= CP_BICUBIC_SUM_SCALE;
        if (ix >= 1 && iy >= 1 && ix < w - 2 && iy < h - 2) {
            const unsigned char *p =
                src + (size_t)(iy - 1) * stride + (size_t)(ix - 1) * cn * s->scalar_size;
            float acc[4] = {0, 0, 0, 0};
            for (int j = 0; j < 4; j++, p += stride)
                for (unsigned c = 0; c < cn; c++) {
                    float r = wx[0] * load(p, c, type) + wx[1] * load(p, cn + c, type) +
                              wx[2] * load(p, 2 * cn + c, type) + wx[3] * load(p, 3 * cn + c, type);
                    acc[c] += wy[j] * r;
                }
            for (unsigned c = 0; c < cn; c++)
                store(drow, u * cn + c, type, acc[c] / CP_BICUBIC_SUM_SCALE);
        } else {
            border_pixel(job, drow, u, cn, type, ix - 1, iy - 1, wx, wy, 4);
        }
    }
}


/* Chunks of CP_REMAP_CHUNK pixels: their taps are 32-bit integers (positions are clamped
 * to 16 pixels outside the image), so sources this wide or tall take remap_pixels_any. */
#define CP_REMAP_CHUNK 64
CP_INLINE bool taps_fit_32_bits(const cp_image *s)
{
    return s->width < (1u << 30) && s->height < (1u << 30);
}

/* The positions of pixels [u, u + m) of a map row as contiguous arrays: the planar map's
 * own, or the interleaved map's copied into bx, by. With the map's step (1 planar, 2
 * interleaved) a variable, the passes over them would stay scalar; copying planar maps
 * too (a rep movsq per array and chunk) cost a fifth of a nearest-neighbour row. */
CP_INLINE void chunk_positions(const float *xs, const float *ys, size_t step, size_t u, size_t m,
                               float *restrict bx, float *restrict by, const float **px,
                               const float **py)
{
    if (step == 1) {
        *px = xs + u;
        *py = ys + u;
        return;
    }
    for (size_t i = 0; i < m; i++) {
        bx[i] = xs[(u + i) * step];
        by[i] = ys[(u + i) * step];
    }
    *px = bx;
    *py = by;
}

/* Source lines CP_REMAP_PREFETCH_ROWS rows below each chunk's taps are prefetched, one
 * per 64 bytes of pixels. A map that bends, as undistortion maps do, walks each dest row
 * along a curve in the source, and the lines a row meets first are ones no earlier row
 * loaded, met in an order the hardware prefetcher does not follow: the nearest-neighbour
 * float rows spent half their time waiting for them. The rows below are the ones the next
 * dest rows read when the source moves down the image with the dest row, as it does for
 * undistortion and rectification; for a map that moves up (a vertical flip) the lines
 * are already loaded and the prefetches cost nothing measurable (decision record
 * 0007). */
#define CP_REMAP_PREFETCH_ROWS 3

/* The address as an integer: a prefetch never faults, and one past the image's last row
 * is harmless, but as pointer arithmetic it would be undefined behaviour. */
CP_INLINE void prefetch_below(const unsigned char *src, size_t offset, size_t stride)
{
    __builtin_prefetch(
        (const void *)((uintptr_t)src + offset + (size_t)CP_REMAP_PREFETCH_ROWS * stride));
}

/* One prefetch per this many pixels: a 64-byte line's worth. */
CP_INLINE size_t prefetch_every(size_t pixel_size)
{
    return pixel_size >= 64 ? 1 : 64 / pixel_size;
}

#endif
