/* 8-bit bilinear remap rows with AVX2 (cpu_remap.h): the common case of undistortion
 * pipelines, chosen by cpu_remap.c where the CPU's level has AVX2. */
#include "cpu/cpu_remap.h"

#include "cpu/remap_pixels.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

/* Eight 32-bit words at byte offsets off[i]. Scalar loads, not vpgatherdd: on the
 * AMD Zen cores this was measured on, a gather stalls for longer than eight loads take. */
__attribute__((target("avx2,fma"))) static inline __m256i
gather_words(const unsigned char *base, const int32_t off[8])
{
    uint32_t w[8];
    for (int i = 0; i < 8; i++)
        memcpy(&w[i], base + off[i], sizeof w[i]);
    return _mm256_loadu_si256((const __m256i *)(const void *)w);
}

/* Four pixels' top-left tap and the tap right of it, for 3 or 4 channels: one 8-byte load
 * each at byte offsets off[0..3], as the four 64-bit words of a vector. Half the loads and
 * lane inserts of fetching each tap as its own word. */
__attribute__((target("avx2,fma"))) static inline __m256i
gather_pairs(const unsigned char *base, const int32_t off[4])
{
    uint64_t q[4];
    for (int i = 0; i < 4; i++)
        memcpy(&q[i], base + off[i], sizeof q[i]);
    return _mm256_set_epi64x((long long)q[3], (long long)q[2], (long long)q[1], (long long)q[0]);
}

/* Eight pixels' channel from its four taps, as remap_row weighs them: rounded to the
 * nearest integer (the values are >= 0). */
__attribute__((target("avx2,fma"))) static inline __m256i
bilinear(__m256 t0, __m256 t1, __m256 b0, __m256 b1, __m256 ax, __m256 ay)
{
    __m256 top = _mm256_fmadd_ps(ax, _mm256_sub_ps(t1, t0), t0);
    __m256 bottom = _mm256_fmadd_ps(ax, _mm256_sub_ps(b1, b0), b0);
    __m256 value = _mm256_fmadd_ps(ay, _mm256_sub_ps(bottom, top), top);
    return _mm256_cvttps_epi32(_mm256_add_ps(value, _mm256_set1_ps(0.5f)));
}

/* memcpy of a pixel of 1, 3 or 4 bytes with constant sizes: a variable one became a
 * library call per pixel. */
static inline void copy_pixels(unsigned char *d, const unsigned char *from, unsigned cn,
                               unsigned count)
{
    if (cn == 4)
        memcpy(d, from, 4 * (size_t)count);
    else if (cn == 3)
        memcpy(d, from, 3 * (size_t)count);
    else
        memcpy(d, from, count);
}

/* 8-bit bilinear, the common case of undistortion pipelines, eight pixels at a time with
 * AVX2: positions, weights and offsets in vectors, the taps of each row fetched with one
 * load per pixel (a 32-bit word holds two neighbouring 1-channel pixels, a 64-bit one two
 * pixels of 3 or 4 channels), weights exact in float as in remap_row. Blocks with a
 * tap outside the image, a NaN, or a gather that could read past the image's last byte
 * go through remap_row. */
__attribute__((target("avx2,fma"))) void
cp_cpu_remap_row_u8_bilinear_avx2(const cp_remap_job *job, size_t v, const float *xs,
                                  const float *ys, size_t step, unsigned cn)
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
    const __m256 zero = _mm256_setzero_ps();
    const __m256 wm1 = _mm256_set1_ps((float)(s->width - 1)),
                 hm1 = _mm256_set1_ps((float)(s->height - 1));
    const __m256i stride = _mm256_set1_epi32((int)s->stride), cnv = _mm256_set1_epi32((int)cn);
    const __m256i mask8 = _mm256_set1_epi32(0xff);
    /* The last load of a block reads 4 bytes at off1 (cn = 1) or 8 (cn > 1). */
    const __m256i last = _mm256_set1_epi32((int)(s->extent - (cn == 1 ? 4 : 8)));
    /* With 3 or 4 channels, per channel c, the bytes of two pixels' 8-byte pairs (pixel A
     * at bytes 0-7 of a 128-bit lane, B at 8-15) into 32-bit words: A's left tap, B's left
     * tap, A's right tap, B's right tap. */
    __m256i pick[4];
    for (unsigned c = 0; c < 4; c++) {
        const char l = (char)c, r = (char)(cn + c);
        pick[c] = _mm256_setr_epi8(l, -1, -1, -1, (char)(8 + l), -1, -1, -1, r, -1, -1, -1,
                                   (char)(8 + r), -1, -1, -1, l, -1, -1, -1, (char)(8 + l), -1,
                                   -1, -1, r, -1, -1, -1, (char)(8 + r), -1, -1, -1);
    }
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
        /* Pixels with a tap outside (or NaN) take remap_row one by one after the block, the
         * others the vector path: interleaved inside and outside pixels (colour sampling
         * with points beside the view) sent whole blocks to remap_row, 1.6x slower. Their
         * lanes read pixel (0, 0) meanwhile. */
        const int in_lanes = _mm256_movemask_ps(inside);
        if (in_lanes == 0) {
            remap_row(job, v, xs, ys, step, cn, CAMPROJ_PIXEL_U8, CAMPROJ_INTERPOLATION_BILINEAR, u,
                      u + 8);
            continue;
        }
        /* NaN lanes (no source) only get the border: remap_row's first test, without its
         * call per pixel. */
        const int nan_lanes = _mm256_movemask_ps(_mm256_cmp_ps(x, y, _CMP_UNORD_Q));
        if (in_lanes != 0xff) {
            x = _mm256_and_ps(x, inside);
            y = _mm256_and_ps(y, inside);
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
        __m256i q[4] = {_mm256_setzero_si256(), _mm256_setzero_si256(), _mm256_setzero_si256(),
                        _mm256_setzero_si256()};
        if (cn == 1) {
            const __m256i t0w = gather_words(bytes, o0), b0w = gather_words(bytes, o1);
            const __m256i t1w = _mm256_srli_epi32(t0w, 8), b1w = _mm256_srli_epi32(b0w, 8);
            __m256 t0 = _mm256_cvtepi32_ps(_mm256_and_si256(t0w, mask8));
            __m256 t1 = _mm256_cvtepi32_ps(_mm256_and_si256(t1w, mask8));
            __m256 b0 = _mm256_cvtepi32_ps(_mm256_and_si256(b0w, mask8));
            __m256 b1 = _mm256_cvtepi32_ps(_mm256_and_si256(b1w, mask8));
            q[0] = bilinear(t0, t1, b0, b1, ax, ay);
        } else {
            /* Both taps of a row from one load per pixel; the channels' words come out in
             * the pixel order 0 1 4 5 2 3 6 7 (the 64-bit unpacks of two vectors of four
             * pixels), so the weights take that order and the pixels are put back before
             * the store. The arithmetic is the one-word-per-tap path's, to the bit. */
            const __m256i ta = gather_pairs(bytes, o0), tb = gather_pairs(bytes, o0 + 4);
            const __m256i ba = gather_pairs(bytes, o1), bb = gather_pairs(bytes, o1 + 4);
            const __m256 axp = _mm256_castpd_ps(
                _mm256_permute4x64_pd(_mm256_castps_pd(ax), _MM_SHUFFLE(3, 1, 2, 0)));
            const __m256 ayp = _mm256_castpd_ps(
                _mm256_permute4x64_pd(_mm256_castps_pd(ay), _MM_SHUFFLE(3, 1, 2, 0)));
            for (unsigned c = 0; c < cn; c++) {
                const __m256i tra = _mm256_shuffle_epi8(ta, pick[c]),
                              trb = _mm256_shuffle_epi8(tb, pick[c]);
                const __m256i bra = _mm256_shuffle_epi8(ba, pick[c]),
                              brb = _mm256_shuffle_epi8(bb, pick[c]);
                __m256 t0 = _mm256_cvtepi32_ps(_mm256_unpacklo_epi64(tra, trb));
                __m256 t1 = _mm256_cvtepi32_ps(_mm256_unpackhi_epi64(tra, trb));
                __m256 b0 = _mm256_cvtepi32_ps(_mm256_unpacklo_epi64(bra, brb));
                __m256 b1 = _mm256_cvtepi32_ps(_mm256_unpackhi_epi64(bra, brb));
                q[c] = _mm256_permute4x64_epi64(bilinear(t0, t1, b0, b1, axp, ayp),
                                                _MM_SHUFFLE(3, 1, 2, 0));
            }
        }
        unsigned char *d = drow + u * cn;
        /* The outside lanes' pixels as they were: the stores below write all eight, and a
         * transparent border must leave them. */
        unsigned char kept[8 * 4];
        if (in_lanes != 0xff)
            copy_pixels(kept, d, cn, 8);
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
        if (in_lanes != 0xff)
            for (unsigned lane = 0; lane < 8; lane++)
                if (!(in_lanes >> lane & 1)) {
                    copy_pixels(d + lane * cn, kept + lane * cn, cn, 1);
                    if (nan_lanes >> lane & 1)
                        write_border(job, drow, u + lane, cn, CAMPROJ_PIXEL_U8);
                    else
                        remap_row(job, v, xs, ys, step, cn, CAMPROJ_PIXEL_U8,
                                  CAMPROJ_INTERPOLATION_BILINEAR, u + lane, u + lane + 1);
                }
    }
    remap_row(job, v, xs, ys, step, cn, CAMPROJ_PIXEL_U8, CAMPROJ_INTERPOLATION_BILINEAR, u, n);
}

#endif
