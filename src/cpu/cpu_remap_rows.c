/* The CPU remap's rows (cpu_remap.h): nearest-neighbour, bilinear and bicubic rows in
 * chunks whose interior pixels read their taps without checks, built at every SIMD level,
 * and the generic rows (remap_row pixel by pixel) the tests compare them with. */
#include "cpu/cpu_remap.h"

#include "cpu/remap_pixels.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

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
 * and conversion instructions (the baseline's rintf and floor are library calls). The
 * chunked rows' AVX2 helpers are used at the levels that have AVX2. */
#define CP_REMAP_AVX2_HELPERS_baseline false
#define CP_REMAP_AVX2_HELPERS_x86_64_v2 false
#define CP_REMAP_AVX2_HELPERS_x86_64_v3 true
#define CP_REMAP_AVX2_HELPERS_x86_64_v4 true
#define CP_REMAP_VARIANT(suffix, attributes, name)                                                 \
    attributes static void name##_##suffix(const cp_remap_job *job, size_t v, const float *xs,     \
                                           const float *ys, size_t step)                           \
    {                                                                                              \
        remap_rows_scalar(job, v, xs, ys, step, CP_REMAP_AVX2_HELPERS_##suffix);                   \
    }
CP_SIMD_EACH_LEVEL(CP_REMAP_VARIANT, remap_rows)

cp_remap_rows_fn cp_cpu_remap_rows_for(cp_simd_level level)
{
    return CP_SIMD_PICK(remap_rows, level);
}

void cp_cpu_remap_rows_generic(const cp_remap_job *job, size_t v, const float *xs, const float *ys,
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
