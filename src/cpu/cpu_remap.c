/* Remap on the CPU backend: destination rows in parallel; per row, the source positions
 * come from the map or (fused) from cp_cpu_map_row into a per-thread row buffer.
 *
 * Each pixel either takes the fast path, where every tap lies inside the source and is
 * read without checks, or the border path, which applies the border rule tap by tap.
 * remap_row is written once for every pixel type, channel count and interpolation and
 * inlined with those as constants (remap_rows picks the instance), so each instance is a
 * tight loop with its channel loop unrolled. The formulas (weights, the clamp of far
 * positions, rounding) are shaders/camproj_remap.h's, shared with the remap kernels. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "camproj/remap.h"
#include "core/error.h"
#include "cpu/cpu_maps.h"
#include "cpu/cpu_points.h"

#include "camproj_remap.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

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

/* remap_row for pixels [u0, u1) with the job's own type, channels and interpolation, not
 * inlined: the nearest-neighbour rows' path for pixels near the border, and both chunked
 * rows' path for images too wide for their 32-bit taps. One instance instead of one inlined
 * into every nearest instance (compile time under the sanitizers); the same operations,
 * so the same bytes. The bilinear and bicubic chunks keep remap_row inlined for their
 * border pixels: out of line, those rows measured up to 2x slower. */
__attribute__((noinline)) static void remap_pixels_any(const cp_remap_job *job, size_t v,
                                                       const float *xs, const float *ys,
                                                       size_t step, size_t u0, size_t u1)
{
    remap_row(job, v, xs, ys, step, job->src.channels, job->src.type, job->interpolation, u0, u1);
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
 * are already loaded and the prefetches cost nothing measurable (docs/benchmarks.md,
 * "Issue 12, fifth step"). */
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

/* Nearest-neighbour pixels [u0, u1) of row v, in chunks: a branch-free pass (which the
 * compiler vectorises) rounds the clamped positions to taps and marks those inside the
 * source, then each marked pixel is copied and the others take remap_row's border path.
 * The rounding and clamp are remap_row's (cp_remap_clamp, rintf), so the bytes are too. */
CP_INLINE void remap_row_nearest(const cp_remap_job *job, size_t v, const float *xs,
                                 const float *ys, size_t step, unsigned cn, camproj_pixel_type type,
                                 size_t u0, size_t u1)
{
    const cp_image *s = &job->src;
    if (!taps_fit_32_bits(s)) {
        remap_pixels_any(job, v, xs, ys, step, u0, u1);
        return;
    }
    unsigned char *drow = cp_image_row(&job->dst, v);
    /* In locals: the byte stores may alias anything, so fields would be read again. */
    const unsigned char *src = s->data;
    const size_t stride = s->stride;
    const size_t pixel_size = pixel_bytes(cn, type);
    const int32_t w = (int32_t)s->width, h = (int32_t)s->height;
    const float fw = (float)s->width, fh = (float)s->height;
    size_t offset[CP_REMAP_CHUNK];
    int32_t inside[CP_REMAP_CHUNK];
    for (size_t u = u0; u < u1; u += CP_REMAP_CHUNK) {
        const size_t m = u1 - u < CP_REMAP_CHUNK ? u1 - u : CP_REMAP_CHUNK;
        float bx[CP_REMAP_CHUNK], by[CP_REMAP_CHUNK];
        const float *px, *py;
        chunk_positions(xs, ys, step, u, m, bx, by, &px, &py);
        for (size_t i = 0; i < m; i++) {
            float x = px[i], y = py[i];
            int32_t number = (x == x) & (y == y);
            /* A NaN becomes 0 here; `number` keeps it off the fast path. */
            x = number ? cp_remap_clamp(x, fw) : 0.0f;
            y = number ? cp_remap_clamp(y, fh) : 0.0f;
            int32_t cx = (int32_t)rintf(x), cy = (int32_t)rintf(y);
            int32_t in = number & (cx >= 0) & (cx < w) & (cy >= 0) & (cy < h);
            inside[i] = in;
            offset[i] = in ? (size_t)cy * stride + (size_t)cx * pixel_size : 0;
        }
        for (size_t i = 0; i < m; i += prefetch_every(pixel_size))
            prefetch_below(src, offset[i], stride);
        /* A branch here, not a copy of some pixel to every position that the border pass
         * then rewrites: the transparent border must leave those pixels as they are. */
        unsigned char *d = drow + u * pixel_size;
        size_t border[CP_REMAP_CHUNK], nb = 0;
        for (size_t i = 0; i < m; i++) {
            if (inside[i])
                memcpy(d + i * pixel_size, src + offset[i], pixel_size);
            else
                border[nb++] = i;
        }
        /* After the loops: a call inside them makes the compiler keep their values in memory. */
        for (size_t k = 0; k < nb; k++)
            remap_pixels_any(job, v, xs, ys, step, u + border[k], u + border[k] + 1);
    }
}

/* A pixel's channels as a vector of four floats (zero past cn): the interior sums run on
 * whole pixels, each lane the scalar sum of its channel (the same IEEE operations, so the
 * same bytes as remap_row). Loads of exactly the pixel's bytes: never past the source. */
typedef float v4f __attribute__((vector_size(16)));

CP_INLINE v4f load_pixel(const unsigned char *p, unsigned cn, camproj_pixel_type type)
{
    if (type == CAMPROJ_PIXEL_F32 && cn == 4) {
        v4f f;
        memcpy(&f, p, sizeof f);
        return f;
    }
    /* Channel by channel otherwise: a copy narrower than the vector into its memory stalls
     * the load that reads it back (store forwarding), up to 4x slower, and integer
     * vectors' conversions measured slower than the scalar ones. */
    v4f v = {load(p, 0, type), 0, 0, 0};
    if (cn > 1)
        v[1] = load(p, 1, type), v[2] = load(p, 2, type);
    if (cn > 3)
        v[3] = load(p, 3, type);
    return v;
}

/* cp_remap_lerp per lane. */
CP_INLINE v4f lerp4(v4f a, v4f b, float t)
{
    return a + t * (b - a);
}

/* One-channel 8- and 16-bit bicubic pixels of a chunk whose taps are all inside: each
 * tap row is one word (4 pixels of 1 or 2 bytes), loaded once, then a branch-free pass
 * over the chunk (which the compiler vectorises across pixels) takes the taps apart and
 * sums them in remap_row's order, so the bytes are the same. Per pixel, the v4f sums of
 * remap_row_chunked would use one lane of four and convert each tap on its own. */
#define CP_CUBIC_ONE_CHANNEL(word_t, bits, mask)                                                   \
    do {                                                                                           \
        word_t words[4][CP_REMAP_CHUNK];                                                           \
        for (size_t i = 0; i < m; i++)                                                             \
            for (int j = 0; j < 4; j++) {                                                          \
                word_t word = 0;                                                                   \
                if (inside[i])                                                                     \
                    memcpy(&word,                                                                  \
                           src + (size_t)(iy[i] + j) * stride + (size_t)ix[i] * sizeof word / 4,   \
                           sizeof word);                                                           \
                words[j][i] = word;                                                                \
            }                                                                                      \
        for (size_t i = 0; i < m; i++) {                                                           \
            float acc = 0.0f;                                                                      \
            for (int j = 0; j < 4; j++) {                                                          \
                const word_t word = words[j][i];                                                   \
                float r = wx[0][i] * (float)(word & (mask)) +                                      \
                          wx[1][i] * (float)((word >> (bits)) & (mask)) +                          \
                          wx[2][i] * (float)((word >> (2 * (bits))) & (mask)) +                    \
                          wx[3][i] * (float)((word >> (3 * (bits))) & (mask));                     \
                acc += wy[j][i] * r;                                                               \
            }                                                                                      \
            values[i] = acc / CP_BICUBIC_SUM_SCALE;                                                \
        }                                                                                          \
    } while (0)

/* One-channel 8- and 16-bit bilinear pixels of a chunk whose taps are all inside, as
 * CP_CUBIC_ONE_CHANNEL: each tap row's two taps are one word, and the lerps run across the
 * chunk's pixels in remap_row's order. */
#define CP_BILINEAR_ONE_CHANNEL(word_t, bits, mask)                                                \
    do {                                                                                           \
        word_t tops[CP_REMAP_CHUNK], bottoms[CP_REMAP_CHUNK];                                      \
        for (size_t i = 0; i < m; i++) {                                                           \
            word_t top = 0, bottom = 0;                                                            \
            if (inside[i]) {                                                                       \
                const unsigned char *p =                                                           \
                    src + (size_t)iy[i] * stride + (size_t)ix[i] * (sizeof top / 2);               \
                memcpy(&top, p, sizeof top);                                                       \
                memcpy(&bottom, p + stride, sizeof bottom);                                        \
            }                                                                                      \
            tops[i] = top;                                                                         \
            bottoms[i] = bottom;                                                                   \
        }                                                                                          \
        for (size_t i = 0; i < m; i++) {                                                           \
            float t0 = (float)(tops[i] & (mask)), t1 = (float)((tops[i] >> (bits)) & (mask));      \
            float b0 = (float)(bottoms[i] & (mask)),                                               \
                  b1 = (float)((bottoms[i] >> (bits)) & (mask));                                   \
            values[i] =                                                                            \
                cp_remap_lerp(cp_remap_lerp(t0, t1, ax[i]), cp_remap_lerp(b0, b1, ax[i]), ay[i]);  \
        }                                                                                          \
    } while (0)

#if defined(__x86_64__) && defined(__GNUC__)
/* 3- and 4-channel 8- and 16-bit bicubic pixels of a chunk whose taps are all inside
 * (inside[i]), at the AVX2 and AVX-512 levels: each tap row is loaded once, exactly its bytes
 * (12 or 16; 24 or 32), its taps widened to floats by pmovzxbd / pmovzxwd, the sums are
 * remap_row_chunked's (the same operations in the same order) and so is the rounding, so
 * the bytes are too. Its v4f code loads and converts the taps one by one, which GCC 12
 * does not vectorise; a GCC vector shuffle of the row was lowered to scalar extracts as
 * well. Compiled for AVX2, so that these 128-bit instructions are VEX-encoded: legacy SSE
 * code called between AVX-512 code ran 2x slower. Not inlined: the baseline instance of
 * the rows must not contain it. */
#define CP_TAPS_U8(row, s1, s2, s3)                                                                \
    t[0] = _mm_cvtepi32_ps(_mm_cvtepu8_epi32(row));                                                \
    t[1] = _mm_cvtepi32_ps(_mm_cvtepu8_epi32(_mm_srli_si128(row, s1)));                            \
    t[2] = _mm_cvtepi32_ps(_mm_cvtepu8_epi32(_mm_srli_si128(row, s2)));                            \
    t[3] = _mm_cvtepi32_ps(_mm_cvtepu8_epi32(_mm_srli_si128(row, s3)))
__attribute__((target("avx2"), always_inline)) static inline void
cubic_row_taps_avx2(const unsigned char *p, unsigned cn, camproj_pixel_type type, __m128 t[4])
{
    if (type == CAMPROJ_PIXEL_U8 && cn == 4) {
        __m128i row = _mm_loadu_si128((const __m128i *)(const void *)p);
        CP_TAPS_U8(row, 4, 8, 12);
    } else if (type == CAMPROJ_PIXEL_U8) {
        uint32_t last;
        memcpy(&last, p + 8, sizeof last);
        __m128i row =
            _mm_insert_epi32(_mm_loadl_epi64((const __m128i *)(const void *)p), (int)last, 2);
        CP_TAPS_U8(row, 3, 6, 9);
    } else if (cn == 4) { /* 16-bit: taps at bytes 0, 8, 16, 24 */
        __m128i r0 = _mm_loadu_si128((const __m128i *)(const void *)p);
        __m128i r1 = _mm_loadu_si128((const __m128i *)(const void *)(p + 16));
        t[0] = _mm_cvtepi32_ps(_mm_cvtepu16_epi32(r0));
        t[1] = _mm_cvtepi32_ps(_mm_cvtepu16_epi32(_mm_srli_si128(r0, 8)));
        t[2] = _mm_cvtepi32_ps(_mm_cvtepu16_epi32(r1));
        t[3] = _mm_cvtepi32_ps(_mm_cvtepu16_epi32(_mm_srli_si128(r1, 8)));
    } else { /* 16-bit, 3 channels: taps at bytes 0, 6, 12, 18 of 24 */
        __m128i r0 = _mm_loadu_si128((const __m128i *)(const void *)p);
        __m128i r1 = _mm_loadl_epi64((const __m128i *)(const void *)(p + 16));
        t[0] = _mm_cvtepi32_ps(_mm_cvtepu16_epi32(r0));
        t[1] = _mm_cvtepi32_ps(_mm_cvtepu16_epi32(_mm_srli_si128(r0, 6)));
        t[2] = _mm_cvtepi32_ps(_mm_cvtepu16_epi32(_mm_alignr_epi8(r1, r0, 12)));
        t[3] = _mm_cvtepi32_ps(_mm_cvtepu16_epi32(_mm_srli_si128(r1, 2)));
    }
}
#undef CP_TAPS_U8

/* The low 3 or 4 16-bit lanes of q as a pixel, with constant-size copies (a copy of a
 * variable size would be a memcpy call). */
__attribute__((target("avx2"), always_inline)) static inline void
store_u16_pixel(unsigned char *out, __m128i q, unsigned cn)
{
    uint64_t words = (uint64_t)_mm_cvtsi128_si64(q);
    if (cn == 4) {
        memcpy(out, &words, 8);
    } else {
        uint32_t low = (uint32_t)words;
        uint16_t third = (uint16_t)(words >> 32);
        memcpy(out, &low, 4);
        memcpy(out + 4, &third, 2);
    }
}

__attribute__((target("avx2"), always_inline)) static inline void
cubic_pixels_body(const unsigned char *src, size_t stride, unsigned cn, camproj_pixel_type type,
                  size_t m, const int32_t *ix, const int32_t *iy, const int32_t *inside,
                  const float (*wx)[CP_REMAP_CHUNK], const float (*wy)[CP_REMAP_CHUNK],
                  unsigned char *d)
{
    const size_t pixel_size = type == CAMPROJ_PIXEL_U8 ? cn : 2 * cn;
    const __m128 top = _mm_set1_ps(type == CAMPROJ_PIXEL_U8 ? 255.0f : 65535.0f);
    for (size_t i = 0; i < m; i++) {
        if (!inside[i])
            continue;
        const unsigned char *p = src + (size_t)iy[i] * stride + (size_t)ix[i] * pixel_size;
        const __m128 w0 = _mm_set1_ps(wx[0][i]), w1 = _mm_set1_ps(wx[1][i]),
                     w2 = _mm_set1_ps(wx[2][i]), w3 = _mm_set1_ps(wx[3][i]);
        __m128 acc = _mm_setzero_ps();
        for (int j = 0; j < 4; j++, p += stride) {
            __m128 t[4];
            cubic_row_taps_avx2(p, cn, type, t);
            __m128 r = _mm_add_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(w0, t[0]), _mm_mul_ps(w1, t[1])),
                                             _mm_mul_ps(w2, t[2])),
                                  _mm_mul_ps(w3, t[3]));
            acc = _mm_add_ps(acc, _mm_mul_ps(_mm_set1_ps(wy[j][i]), r));
        }
        /* store()'s division and cp_remap_round_saturate per lane (max and min pick as
         * its comparisons do; no NaN can occur), then the values, with constant sizes (a
         * copy of a variable size would be a memcpy call). */
        __m128 value = _mm_div_ps(acc, _mm_set1_ps(CP_BICUBIC_SUM_SCALE));
        value = _mm_add_ps(_mm_min_ps(_mm_max_ps(value, _mm_setzero_ps()), top), _mm_set1_ps(0.5f));
        __m128i q = _mm_packus_epi32(_mm_cvttps_epi32(value), _mm_setzero_si128());
        unsigned char *out = d + i * pixel_size;
        if (type == CAMPROJ_PIXEL_U8) {
            uint32_t bytes = (uint32_t)_mm_cvtsi128_si32(_mm_packus_epi16(q, q));
            if (cn == 4) {
                memcpy(out, &bytes, 4);
            } else {
                memcpy(out, &bytes, 2);
                out[2] = (unsigned char)(bytes >> 16);
            }
        } else {
            store_u16_pixel(out, q, cn);
        }
    }
}

/* One instance per type and channel count, so that no branch on them is left in the loop. */
__attribute__((target("avx2"), noinline)) static void
cubic_pixels_avx2(const unsigned char *src, size_t stride, unsigned cn, camproj_pixel_type type,
                  size_t m, const int32_t *ix, const int32_t *iy, const int32_t *inside,
                  const float (*wx)[CP_REMAP_CHUNK], const float (*wy)[CP_REMAP_CHUNK],
                  unsigned char *d)
{
    if (type == CAMPROJ_PIXEL_U8 && cn == 4)
        cubic_pixels_body(src, stride, 4, CAMPROJ_PIXEL_U8, m, ix, iy, inside, wx, wy, d);
    else if (type == CAMPROJ_PIXEL_U8)
        cubic_pixels_body(src, stride, 3, CAMPROJ_PIXEL_U8, m, ix, iy, inside, wx, wy, d);
    else if (cn == 4)
        cubic_pixels_body(src, stride, 4, CAMPROJ_PIXEL_U16, m, ix, iy, inside, wx, wy, d);
    else
        cubic_pixels_body(src, stride, 3, CAMPROJ_PIXEL_U16, m, ix, iy, inside, wx, wy, d);
}

/* 3- and 4-channel 16-bit bilinear pixels of a chunk whose taps are all inside, at the
 * AVX2 and AVX-512 levels, as cubic_pixels_avx2: each tap row (two pixels, 12 or 16 bytes) is
 * loaded once and widened by pmovzxwd, the lerps are lerp4's and the rounding
 * store_convex's, so the bytes are remap_row_chunked's. Its v4f code converted the
 * channels one by one: 3-channel rows ran slower than bicubic ones. (8-bit bilinear has
 * its own AVX2 rows.) */
__attribute__((target("avx2"), always_inline)) static inline void
bilinear_pixels_body(const unsigned char *src, size_t stride, unsigned cn, size_t m,
                     const int32_t *ix, const int32_t *iy, const int32_t *inside, const float *ax,
                     const float *ay, unsigned char *d)
{
    const size_t pixel_size = 2 * cn;
    for (size_t i = 0; i < m; i++) {
        if (!inside[i])
            continue;
        const unsigned char *p = src + (size_t)iy[i] * stride + (size_t)ix[i] * pixel_size;
        __m128 t[2][2];
        for (int j = 0; j < 2; j++, p += stride) {
            __m128i row;
            if (cn == 4) {
                row = _mm_loadu_si128((const __m128i *)(const void *)p);
            } else {
                uint32_t last;
                memcpy(&last, p + 8, sizeof last);
                row = _mm_insert_epi32(_mm_loadl_epi64((const __m128i *)(const void *)p), (int)last,
                                       2);
            }
            t[j][0] = _mm_cvtepi32_ps(_mm_cvtepu16_epi32(row));
            /* The right pixel: byte shifts are immediates (Clang requires a constant). */
            const __m128i right = cn == 4 ? _mm_srli_si128(row, 8) : _mm_srli_si128(row, 6);
            t[j][1] = _mm_cvtepi32_ps(_mm_cvtepu16_epi32(right));
        }
        const __m128 fx = _mm_set1_ps(ax[i]), fy = _mm_set1_ps(ay[i]);
        __m128 top = _mm_add_ps(t[0][0], _mm_mul_ps(fx, _mm_sub_ps(t[0][1], t[0][0])));
        __m128 bottom = _mm_add_ps(t[1][0], _mm_mul_ps(fx, _mm_sub_ps(t[1][1], t[1][0])));
        __m128 value = _mm_add_ps(top, _mm_mul_ps(fy, _mm_sub_ps(bottom, top)));
        __m128i q = _mm_packus_epi32(_mm_cvttps_epi32(_mm_add_ps(value, _mm_set1_ps(0.5f))),
                                     _mm_setzero_si128());
        store_u16_pixel(d + i * pixel_size, q, cn);
    }
}

__attribute__((target("avx2"), noinline)) static void
bilinear_pixels_avx2(const unsigned char *src, size_t stride, unsigned cn, size_t m,
                     const int32_t *ix, const int32_t *iy, const int32_t *inside, const float *ax,
                     const float *ay, unsigned char *d)
{
    if (cn == 4)
        bilinear_pixels_body(src, stride, 4, m, ix, iy, inside, ax, ay, d);
    else
        bilinear_pixels_body(src, stride, 3, m, ix, iy, inside, ax, ay, d);
}
#endif

/* Bilinear and bicubic pixels [u0, u1) of row v, in chunks as remap_row_nearest: a
 * branch-free pass computes each pixel's top-left tap, fractions (bicubic: Keys' weights)
 * and whether every tap lies inside the source, then the interior pixels are summed as in
 * remap_row's interior paths (the same operations, so the same bytes) and the others take
 * remap_row. */
CP_INLINE void remap_row_chunked(const cp_remap_job *job, size_t v, const float *xs,
                                 const float *ys, size_t step, unsigned cn, camproj_pixel_type type,
                                 unsigned interp, bool avx2_helpers, size_t u0, size_t u1)
{
    const cp_image *s = &job->src;
    if (!taps_fit_32_bits(s)) {
        remap_pixels_any(job, v, xs, ys, step, u0, u1);
        return;
    }
    const bool cubic = interp == CAMPROJ_INTERPOLATION_BICUBIC;
    unsigned char *drow = cp_image_row(&job->dst, v);
    const unsigned char *src = s->data;
    const size_t stride = s->stride;
    const size_t pixel_size = pixel_bytes(cn, type);
    const int32_t w = (int32_t)s->width, h = (int32_t)s->height;
    const float fw = (float)s->width, fh = (float)s->height;
    const float wm1 = (float)(w - 1), hm1 = (float)(h - 1);
    int32_t ix[CP_REMAP_CHUNK], iy[CP_REMAP_CHUNK], inside[CP_REMAP_CHUNK];
    float ax[CP_REMAP_CHUNK], ay[CP_REMAP_CHUNK];
    float wx[4][CP_REMAP_CHUNK], wy[4][CP_REMAP_CHUNK];
    for (size_t u = u0; u < u1; u += CP_REMAP_CHUNK) {
        const size_t m = u1 - u < CP_REMAP_CHUNK ? u1 - u : CP_REMAP_CHUNK;
        float bx[CP_REMAP_CHUNK], by[CP_REMAP_CHUNK];
        const float *px, *py;
        chunk_positions(xs, ys, step, u, m, bx, by, &px, &py);
        for (size_t i = 0; i < m; i++) {
            float x = px[i], y = py[i];
            int32_t number = (x == x) & (y == y);
            if (cubic) {
                /* remap_row's bicubic: clamp, floor, weights (the horizontal ones scaled). */
                x = number ? cp_remap_clamp(x, fw) : 0.0f;
                y = number ? cp_remap_clamp(y, fh) : 0.0f;
                int32_t tx = (int32_t)x, ty = (int32_t)y;
                tx -= (float)tx > x;
                ty -= (float)ty > y;
                cp_cubic4 cx = cp_cubic_weights(x - (float)tx),
                          cy = cp_cubic_weights(y - (float)ty);
                wx[0][i] = cx.w0 * CP_BICUBIC_SUM_SCALE, wx[1][i] = cx.w1 * CP_BICUBIC_SUM_SCALE;
                wx[2][i] = cx.w2 * CP_BICUBIC_SUM_SCALE, wx[3][i] = cx.w3 * CP_BICUBIC_SUM_SCALE;
                wy[0][i] = cy.w0, wy[1][i] = cy.w1, wy[2][i] = cy.w2, wy[3][i] = cy.w3;
                ix[i] = tx - 1;
                iy[i] = ty - 1;
                inside[i] = number & (tx >= 1) & (ty >= 1) & (tx < w - 2) & (ty < h - 2);
            } else {
                /* remap_row's bilinear fast path: all four taps inside, x >= 0 truncates. */
                int32_t in = number & (x >= 0.0f) & (y >= 0.0f) & (x < wm1) & (y < hm1);
                x = in ? x : 0.0f;
                y = in ? y : 0.0f;
                int32_t tx = (int32_t)x, ty = (int32_t)y;
                ax[i] = x - (float)tx;
                ay[i] = y - (float)ty;
                ix[i] = tx;
                iy[i] = ty;
                inside[i] = in;
            }
        }
        for (size_t i = 0; i < m; i += prefetch_every(pixel_size))
            prefetch_below(src, (size_t)iy[i] * stride + (size_t)ix[i] * pixel_size, stride);
        size_t border[CP_REMAP_CHUNK], nb = 0;
#if defined(__x86_64__) && defined(__GNUC__)
        if (avx2_helpers && cn > 1 &&
            (type == CAMPROJ_PIXEL_U16 || (cubic && type == CAMPROJ_PIXEL_U8))) {
            if (cubic)
                cubic_pixels_avx2(src, stride, cn, type, m, ix, iy, inside,
                                  (const float(*)[CP_REMAP_CHUNK])wx,
                                  (const float(*)[CP_REMAP_CHUNK])wy, drow + u * pixel_size);
            else
                bilinear_pixels_avx2(src, stride, cn, m, ix, iy, inside, ax, ay,
                                     drow + u * pixel_size);
            for (size_t i = 0; i < m; i++)
                if (!inside[i])
                    border[nb++] = i;
            for (size_t k = 0; k < nb; k++)
                remap_row(job, v, xs, ys, step, cn, type, interp, u + border[k], u + border[k] + 1);
            continue;
        }
#else
        (void)avx2_helpers;
#endif
        if (cn == 1 && type != CAMPROJ_PIXEL_F32) {
            float values[CP_REMAP_CHUNK];
            if (cubic && type == CAMPROJ_PIXEL_U8)
                CP_CUBIC_ONE_CHANNEL(uint32_t, 8, 0xffu);
            else if (cubic)
                CP_CUBIC_ONE_CHANNEL(uint64_t, 16, 0xffffu);
            else if (type == CAMPROJ_PIXEL_U8)
                CP_BILINEAR_ONE_CHANNEL(uint16_t, 8, 0xffu);
            else
                CP_BILINEAR_ONE_CHANNEL(uint32_t, 16, 0xffffu);
            for (size_t i = 0; i < m; i++) {
                if (!inside[i])
                    border[nb++] = i;
                else if (cubic)
                    store(drow, u + i, type, values[i]);
                else
                    store_convex(drow, u + i, type, values[i]);
            }
            for (size_t k = 0; k < nb; k++)
                remap_row(job, v, xs, ys, step, cn, type, interp, u + border[k], u + border[k] + 1);
            continue;
        }
        for (size_t i = 0; i < m; i++) {
            if (!inside[i]) {
                border[nb++] = i;
                continue;
            }
            const unsigned char *p = src + (size_t)iy[i] * stride + (size_t)ix[i] * pixel_size;
            const size_t d = (u + i) * cn;
            if (!cubic) {
                const unsigned char *p1 = p + stride;
                const size_t q = pixel_size;
                v4f top = lerp4(load_pixel(p, cn, type), load_pixel(p + q, cn, type), ax[i]);
                v4f bottom = lerp4(load_pixel(p1, cn, type), load_pixel(p1 + q, cn, type), ax[i]);
                v4f value = lerp4(top, bottom, ay[i]);
                for (unsigned c = 0; c < cn; c++)
                    store_convex(drow, d + c, type, value[c]);
                continue;
            }
            v4f acc = {0, 0, 0, 0};
            for (int j = 0; j < 4; j++, p += stride) {
                v4f r = wx[0][i] * load_pixel(p, cn, type) +
                        wx[1][i] * load_pixel(p + pixel_size, cn, type) +
                        wx[2][i] * load_pixel(p + 2 * pixel_size, cn, type) +
                        wx[3][i] * load_pixel(p + 3 * pixel_size, cn, type);
                acc += wy[j][i] * r;
            }
            for (unsigned c = 0; c < cn; c++)
                store(drow, d + c, type, acc[c] / CP_BICUBIC_SUM_SCALE);
        }
        /* After the loop, as in remap_row_nearest. */
        for (size_t k = 0; k < nb; k++)
            remap_row(job, v, xs, ys, step, cn, type, interp, u + border[k], u + border[k] + 1);
    }
}

#if defined(__x86_64__) && defined(__GNUC__)
/* Eight 32-bit words at byte offsets off[i] + add. Scalar loads, not vpgatherdd: on the
 * AMD Zen cores this was measured on, a gather stalls for longer than eight loads take. */
__attribute__((target("avx2,fma"))) static inline __m256i
gather_words(const unsigned char *base, const int32_t off[8], unsigned add)
{
    uint32_t w[8];
    for (int i = 0; i < 8; i++)
        memcpy(&w[i], base + off[i] + add, sizeof w[i]);
    return _mm256_loadu_si256((const __m256i *)(const void *)w);
}

/* 8-bit bilinear, the common case of undistortion pipelines, eight pixels at a time with
 * AVX2: positions, weights and offsets in vectors, the four taps of each pixel fetched
 * as 32-bit words (one word holds a whole pixel of up to 4 channels, or two neighbouring
 * 1-channel pixels), weights exact in float as in remap_row. Blocks with a
 * tap outside the image, a NaN, or a gather that could read past the image's last byte
 * go through remap_row. */
__attribute__((target("avx2,fma"))) static void
remap_row_u8_bilinear_avx2(const cp_remap_job *job, size_t v, const float *xs, const float *ys,
                           size_t step, unsigned cn)
{
    const cp_image *s = &job->src;
    const size_t n = job->dst.width;
    /* Offsets are 32-bit lanes. */
    if (s->extent > (size_t)INT32_MAX || s->extent < 8) {
        remap_row(job, v, xs, ys, step, cn, CAMPROJ_PIXEL_U8, CAMPROJ_INTERPOLATION_BILINEAR, 0, n);
        return;
    }
    unsigned char *drow = cp_image_row(&job->dst, v);
    const unsigned char *bytes = s->data;
    const __m256 zero = _mm256_setzero_ps(), half = _mm256_set1_ps(0.5f);
    const __m256 wm1 = _mm256_set1_ps((float)(s->width - 1)),
                 hm1 = _mm256_set1_ps((float)(s->height - 1));
    const __m256i stride = _mm256_set1_epi32((int)s->stride), cnv = _mm256_set1_epi32((int)cn);
    const __m256i mask8 = _mm256_set1_epi32(0xff);
    /* The last gather of a block reads 4 bytes at off1 + cn (cn > 1) or off1 (cn = 1). */
    const __m256i last = _mm256_set1_epi32((int)(s->extent - cn - 4));
    size_t u = 0;
    for (; u + 8 <= n; u += 8) {
        __m256 x, y;
        if (step == 1) {
            x = _mm256_loadu_ps(xs + u);
            y = _mm256_loadu_ps(ys + u);
        } else { /* interleaved (x, y) pairs */
            __m256 a = _mm256_loadu_ps(xs + 2 * u), b = _mm256_loadu_ps(xs + 2 * u + 8);
            __m256 lo = _mm256_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0));
            __m256 hi = _mm256_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1));
            x = _mm256_castpd_ps(
                _mm256_permute4x64_pd(_mm256_castps_pd(lo), _MM_SHUFFLE(3, 1, 2, 0)));
            y = _mm256_castpd_ps(
                _mm256_permute4x64_pd(_mm256_castps_pd(hi), _MM_SHUFFLE(3, 1, 2, 0)));
        }
        /* Ordered comparisons: a NaN is never inside. */
        __m256 inside = _mm256_and_ps(
            _mm256_and_ps(_mm256_cmp_ps(x, zero, _CMP_GE_OQ), _mm256_cmp_ps(x, wm1, _CMP_LT_OQ)),
            _mm256_and_ps(_mm256_cmp_ps(y, zero, _CMP_GE_OQ), _mm256_cmp_ps(y, hm1, _CMP_LT_OQ)));
        if (_mm256_movemask_ps(inside) != 0xff) {
            remap_row(job, v, xs, ys, step, cn, CAMPROJ_PIXEL_U8, CAMPROJ_INTERPOLATION_BILINEAR, u,
                      u + 8);
            continue;
        }
        __m256i ix = _mm256_cvttps_epi32(x), iy = _mm256_cvttps_epi32(y);
        __m256 ax = _mm256_sub_ps(x, _mm256_cvtepi32_ps(ix));
        __m256 ay = _mm256_sub_ps(y, _mm256_cvtepi32_ps(iy));
        __m256i off0 =
            _mm256_add_epi32(_mm256_mullo_epi32(iy, stride), _mm256_mullo_epi32(ix, cnv));
        __m256i off1 = _mm256_add_epi32(off0, stride);
        if (_mm256_movemask_epi8(_mm256_cmpgt_epi32(off1, last)) != 0) {
            remap_row(job, v, xs, ys, step, cn, CAMPROJ_PIXEL_U8, CAMPROJ_INTERPOLATION_BILINEAR, u,
                      u + 8);
            continue;
        }
        int32_t o0[8], o1[8];
        _mm256_storeu_si256((__m256i *)(void *)o0, off0);
        _mm256_storeu_si256((__m256i *)(void *)o1, off1);
        /* Eight pixels are 24 or 32 bytes with three or four channels, 8 with one. */
        if (cn > 1 || (u & 63) == 0)
            prefetch_below(bytes, (size_t)o0[0], s->stride);
        __m256i t0w = gather_words(bytes, o0, 0), b0w = gather_words(bytes, o1, 0);
        __m256i t1w, b1w;
        if (cn == 1) {
            t1w = _mm256_srli_epi32(t0w, 8);
            b1w = _mm256_srli_epi32(b0w, 8);
        } else {
            t1w = gather_words(bytes, o0, cn);
            b1w = gather_words(bytes, o1, cn);
        }
        __m256i q[4];
        for (unsigned c = 0; c < cn; c++) {
            const __m128i shift = _mm_cvtsi32_si128((int)(8 * c));
            __m256 t0 = _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srl_epi32(t0w, shift), mask8));
            __m256 t1 = _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srl_epi32(t1w, shift), mask8));
            __m256 b0 = _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srl_epi32(b0w, shift), mask8));
            __m256 b1 = _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srl_epi32(b1w, shift), mask8));
            __m256 top = _mm256_fmadd_ps(ax, _mm256_sub_ps(t1, t0), t0);
            __m256 bottom = _mm256_fmadd_ps(ax, _mm256_sub_ps(b1, b0), b0);
            __m256 value = _mm256_fmadd_ps(ay, _mm256_sub_ps(bottom, top), top);
            q[c] = _mm256_cvttps_epi32(_mm256_add_ps(value, half));
        }
        unsigned char *d = drow + u * cn;
        if (cn == 4) {
            __m256i px = _mm256_or_si256(
                _mm256_or_si256(q[0], _mm256_slli_epi32(q[1], 8)),
                _mm256_or_si256(_mm256_slli_epi32(q[2], 16), _mm256_slli_epi32(q[3], 24)));
            _mm256_storeu_si256((__m256i *)(void *)d, px);
        } else if (cn == 3) {
            /* One word per pixel, then each 128-bit half's four pixels squeezed to 12
             * bytes, stored as 8 + 4 so that nothing past the block is touched. */
            __m256i px = _mm256_or_si256(_mm256_or_si256(q[0], _mm256_slli_epi32(q[1], 8)),
                                         _mm256_slli_epi32(q[2], 16));
            const __m256i squeeze =
                _mm256_setr_epi8(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1, 0, 1, 2, 4,
                                 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1);
            px = _mm256_shuffle_epi8(px, squeeze);
            __m128i lo = _mm256_castsi256_si128(px), hi = _mm256_extracti128_si256(px, 1);
            _mm_storel_epi64((__m128i *)(void *)d, lo);
            uint32_t tail = (uint32_t)_mm_extract_epi32(lo, 2);
            memcpy(d + 8, &tail, 4);
            _mm_storel_epi64((__m128i *)(void *)(d + 12), hi);
            tail = (uint32_t)_mm_extract_epi32(hi, 2);
            memcpy(d + 20, &tail, 4);
        } else { /* one channel: the eight words (0..255) narrowed to bytes in registers; a
                  * copy through memory became a memcpy call, a tenth of the row's time */
            __m256i b = _mm256_packus_epi16(_mm256_packus_epi32(q[0], q[0]),
                                            _mm256_packus_epi32(q[0], q[0]));
            b = _mm256_permutevar8x32_epi32(b, _mm256_setr_epi32(0, 4, 0, 4, 0, 4, 0, 4));
            _mm_storel_epi64((__m128i *)(void *)d, _mm256_castsi256_si128(b));
        }
    }
    remap_row(job, v, xs, ys, step, cn, CAMPROJ_PIXEL_U8, CAMPROJ_INTERPOLATION_BILINEAR, u, n);
}

#endif

/* CAMPROJ_CPU_SIMD=0 (for tests and comparisons) turns the SIMD rows off: the scalar
 * rows, built for the baseline. */
static bool simd_rows_off(void)
{
    const char *env = getenv("CAMPROJ_CPU_SIMD");
    return env && strcmp(env, "0") == 0;
}

/* One instance per channel count, pixel type and interpolation. */
CP_INLINE void remap_rows_scalar(const cp_remap_job *job, size_t v, const float *xs,
                                 const float *ys, size_t step, bool avx2_helpers)
{
    const camproj_pixel_type type = job->src.type;
    const unsigned interp = job->interpolation;

#define CP_BY_INTERP(cn, type)                                                                     \
    do {                                                                                           \
        if (interp == CAMPROJ_INTERPOLATION_NEAREST)                                               \
            remap_row_nearest(job, v, xs, ys, step, cn, type, 0, job->dst.width);                  \
        else if (interp == CAMPROJ_INTERPOLATION_BILINEAR)                                         \
            remap_row_chunked(job, v, xs, ys, step, cn, type, CAMPROJ_INTERPOLATION_BILINEAR,      \
                              avx2_helpers, 0, job->dst.width);                                    \
        else                                                                                       \
            remap_row_chunked(job, v, xs, ys, step, cn, type, CAMPROJ_INTERPOLATION_BICUBIC,       \
                              avx2_helpers, 0, job->dst.width);                                    \
    } while (0)
#define CP_BY_TYPE(cn)                                                                             \
    do {                                                                                           \
        if (type == CAMPROJ_PIXEL_U8)                                                              \
            CP_BY_INTERP(cn, CAMPROJ_PIXEL_U8);                                                    \
        else if (type == CAMPROJ_PIXEL_U16)                                                        \
            CP_BY_INTERP(cn, CAMPROJ_PIXEL_U16);                                                   \
        else                                                                                       \
            CP_BY_INTERP(cn, CAMPROJ_PIXEL_F32);                                                   \
    } while (0)
    switch (job->src.channels) {
    case 1: CP_BY_TYPE(1); break;
    case 3: CP_BY_TYPE(3); break;
    default: CP_BY_TYPE(4); break;
    }
#undef CP_BY_TYPE
#undef CP_BY_INTERP
}

/* The scalar rows built for each instruction set level: the same operations (no FMA
 * contraction), so the same bytes at every level, but with the wider levels' rounding
 * and conversion instructions (the baseline's rintf and floor are library calls). */
typedef void (*remap_rows_fn)(const cp_remap_job *, size_t, const float *, const float *, size_t);
#define CP_REMAP_VARIANT(attributes, suffix, avx2_helpers)                                         \
    attributes static void remap_rows_##suffix(const cp_remap_job *job, size_t v, const float *xs, \
                                               const float *ys, size_t step)                       \
    {                                                                                              \
        remap_rows_scalar(job, v, xs, ys, step, avx2_helpers);                                     \
    }
CP_REMAP_VARIANT(, baseline, false)

/* CAMPROJ_CPU_GENERIC=1: remap_row pixel by pixel, with no chunks and no SIMD rows, what
 * tests/test_remap.c compares the others with. */
static void remap_rows_generic(const cp_remap_job *job, size_t v, const float *xs, const float *ys,
                               size_t step)
{
    const camproj_pixel_type type = job->src.type;
    const unsigned interp = job->interpolation, cn = job->src.channels;
    const size_t n = job->dst.width;
    if (type == CAMPROJ_PIXEL_U8)
        remap_row(job, v, xs, ys, step, cn, CAMPROJ_PIXEL_U8, interp, 0, n);
    else if (type == CAMPROJ_PIXEL_U16)
        remap_row(job, v, xs, ys, step, cn, CAMPROJ_PIXEL_U16, interp, 0, n);
    else
        remap_row(job, v, xs, ys, step, cn, CAMPROJ_PIXEL_F32, interp, 0, n);
}
#if defined(__x86_64__) && defined(__GNUC__)
CP_REMAP_VARIANT(__attribute__((target("arch=x86-64-v2"))), x86_64_v2, false)
CP_REMAP_VARIANT(__attribute__((target("arch=x86-64-v3"))), x86_64_v3, true)
CP_REMAP_VARIANT(__attribute__((target("arch=x86-64-v4"))), x86_64_v4, true)
#endif

static remap_rows_fn remap_rows_for(cp_simd_level level)
{
    switch (level) {
#if defined(__x86_64__) && defined(__GNUC__)
    case CP_SIMD_AVX512: return remap_rows_x86_64_v4;
    case CP_SIMD_AVX2: return remap_rows_x86_64_v3;
    case CP_SIMD_SSE42: return remap_rows_x86_64_v2;
#endif
    default: return remap_rows_baseline;
    }
}

static void remap_rows(const cp_remap_job *job, size_t v, const float *xs, const float *ys,
                       size_t step, bool simd, remap_rows_fn rows)
{
    (void)simd;
#if defined(__x86_64__) && defined(__GNUC__)
    if (job->src.type == CAMPROJ_PIXEL_U8 && job->interpolation == CAMPROJ_INTERPOLATION_BILINEAR &&
        simd) {
        remap_row_u8_bilinear_avx2(job, v, xs, ys, step, job->src.channels);
        return;
    }
#endif
    rows(job, v, xs, ys, step);
}

camproj_status cp_cpu_remap(camproj_context *ctx, const cp_remap_job *job)
{
    const size_t w = job->dst.width, h = job->dst.height;
    const int team = cp_cpu_team_size(ctx, w * h);
    const bool fused = job->source == CP_REMAP_FUSED;
    const char *generic_env = getenv("CAMPROJ_CPU_GENERIC");
    const bool generic = generic_env && strcmp(generic_env, "0") != 0;
    const bool off = generic || simd_rows_off();
    const cp_simd_level level = cp_cpu_simd_level();
    const remap_rows_fn rows =
        generic ? remap_rows_generic : remap_rows_for(off ? CP_SIMD_BASELINE : level);
    /* The AVX2 rows only where the level in use has AVX2: CAMPROJ_CPU_SIMD=baseline or
     * sse4.2 turns them off too. */
    const bool simd = !off && level >= CP_SIMD_AVX2;
    /* Fused: per thread, one row of x, y and status. Whole rows, not tiles: tiles of
     * 32x128, 16x256 and 8x512 pixels (OpenCV's remap blocks are 32x128) measured no
     * faster at 1080p and 4K, and 8-bit bilinear 1.1-1.7x slower (docs/benchmarks.md,
     * "Issue 12, fourth step"): rows already reuse the source lines their neighbours
     * loaded, and whole map rows keep the prefetcher on long runs. */
    unsigned char *scratch = NULL;
    const size_t row_bytes = (w * (2 * sizeof(float) + 1) + 63) & ~(size_t)63;
    if (fused) {
        scratch = malloc(row_bytes * (size_t)team);
        if (scratch == NULL)
            return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate %zu bytes of scratch",
                            row_bytes * (size_t)team);
    }
#pragma omp parallel for num_threads(team) schedule(static)
    for (size_t v = 0; v < h; v++) {
        if (fused) {
            unsigned char *mine = scratch + row_bytes * cp_cpu_thread_index();
            float *xs = (float *)(void *)mine, *ys = xs + w;
            (void)cp_cpu_map_row(&job->camera, &job->ideal, level, (uint32_t)v, 0, w, xs, ys, 1,
                                 mine + 2 * sizeof(float) * w);
            remap_rows(job, v, xs, ys, 1, simd, rows);
        } else {
            remap_rows(job, v, job->map_x + v * job->map_stride, job->map_y + v * job->map_stride,
                       job->map_step, simd, rows);
        }
    }
    free(scratch);
    return CAMPROJ_OK;
}
