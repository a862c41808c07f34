/* Internal: the host z-buffer of depth rendering (camproj/depth.h), shared by both
 * backends: they project, this keeps the nearest point per pixel. */
#ifndef CAMPROJ_CORE_ZBUFFER_H
#define CAMPROJ_CORE_ZBUFFER_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

/* A pixel's key: the depth's float32 bits mapped to an unsigned order (negative depths,
 * which affine cameras give, below positive ones), then the point's index. The smallest
 * key is the nearest point, the lowest index among equal depths: one 64-bit minimum
 * decides both, so the winner does not depend on the order of the points. */
#define CP_ZBUFFER_EMPTY UINT64_MAX

static inline uint64_t cp_zbuffer_key(float depth, uint32_t index)
{
    uint32_t b;
    memcpy(&b, &depth, sizeof b);
    b = (b & 0x80000000u) ? ~b : (b | 0x80000000u);
    return ((uint64_t)b << 32) | index;
}

static inline float cp_zbuffer_depth(uint64_t key)
{
    uint32_t b = (uint32_t)(key >> 32);
    b = (b & 0x80000000u) ? (b & 0x7fffffffu) : ~b;
    float d;
    memcpy(&d, &b, sizeof d);
    return d;
}

typedef struct cp_zbuffer {
    /* width * height, row-major: the keys, or, when no index image is asked for (`keys`
     * NULL), only their upper halves, the depth order bits (`depths`): ties then do not
     * matter, and half the memory takes half the cache misses. */
    uint64_t *keys;
    uint32_t *depths;
    uint32_t *hits;  /* optional (NULL), the same layout */
    size_t width, height;
    int64_t radius;  /* the footprint is (2 radius + 1)^2 pixels */
} cp_zbuffer;

/* The pixels a projection's footprint covers, clipped to the image: [x0, x1) x [y0, y1).
 * False when it misses the image (or u, v are not finite). */
static inline bool cp_zbuffer_footprint(const cp_zbuffer *z, double u, double v, int64_t *x0,
                                        int64_t *x1, int64_t *y0, int64_t *y1)
{
    /* Pixel centres at integers: (u, v) lies in pixel (floor(u + 0.5), floor(v + 0.5)). The
     * comparisons in double come first, so that no far value is converted to an integer. */
    const double r = (double)z->radius;
    double fu = __builtin_floor(u + 0.5), fv = __builtin_floor(v + 0.5);
    if (!(fu + r >= 0.0 && fu - r < (double)z->width && fv + r >= 0.0 &&
          fv - r < (double)z->height))
        return false;
    int64_t iu = (int64_t)fu, iv = (int64_t)fv;
    *x0 = iu - z->radius < 0 ? 0 : iu - z->radius;
    *y0 = iv - z->radius < 0 ? 0 : iv - z->radius;
    *x1 = iu + z->radius + 1 > (int64_t)z->width ? (int64_t)z->width : iu + z->radius + 1;
    *y1 = iv + z->radius + 1 > (int64_t)z->height ? (int64_t)z->height : iv + z->radius + 1;
    return true;
}

/* The narrow z-buffer's value of a key, and the key of a value (index 0: unused). */
static inline uint32_t cp_zbuffer_narrow(uint64_t key)
{
    return (uint32_t)(key >> 32);
}

static inline uint64_t cp_zbuffer_widen(uint32_t depth_bits)
{
    return depth_bits == UINT32_MAX ? CP_ZBUFFER_EMPTY : (uint64_t)depth_bits << 32;
}

#endif
