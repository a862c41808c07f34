/* Remap on the CPU reference path against cv::remap for every pixel type, channel count,
 * interpolation and border; exactness on a ramp; NaN and far-away map entries; odd
 * sizes; a source wider than 32767 pixels and one larger than 128 MiB; bad input. */
#include <stdbool.h>
#include <stdint.h>

#include "image_util.h"
#include "opencv_shim.h"
#include "test_util.h"
#include "tolerances.h"

static const camproj_pixel_type kTypes[3] = {CAMPROJ_PIXEL_U8, CAMPROJ_PIXEL_U16,
                                             CAMPROJ_PIXEL_F32};
static const int kCvDepth[4] = {0, 0, 2, 5}; /* by camproj_pixel_type */
static const int kCvInterp[3] = {0, 1, 2};
static const int kCvBorder[3] = {0, 1, 5};

/* Transparent borders: camproj leaves a pixel whenever a tap of nonzero weight is
 * outside. OpenCV's bilinear leaves it when any tap of the 2 x 2 block is outside, zero
 * weight or not, so the two differ on integer positions next to an edge; OpenCV's bicubic
 * only leaves it when the centre tap is outside and blends the other edge pixels with
 * undefined taps, so they differ wherever the centre is inside but the 4 x 4 block is not.
 * Those pixels are not compared. */
static bool transparent_footprints_differ(float x, float y, uint32_t w, uint32_t h, int interp)
{
    float x0 = floorf(x), y0 = floorf(y);
    if (interp == 2) {
        bool centre_in = x0 >= 0 && x0 < (float)w && y0 >= 0 && y0 < (float)h;
        bool block_in = x0 >= 1 && x0 + 2 < (float)w && y0 >= 1 && y0 + 2 < (float)h;
        return centre_in && !block_in;
    }
    bool x_edge = x == x0 && x0 == (float)w - 1, y_edge = y == y0 && y0 == (float)h - 1;
    return interp == 1 && (x_edge || y_edge);
}

static void remap_case(camproj_context *ctx, test_rng *rng, camproj_pixel_type t, unsigned cn,
                       int interp, int border, uint32_t sw, uint32_t sh, uint32_t dw, uint32_t dh,
                       err_stats *e)
{
    void *src = make_image(rng, sw, sh, cn, t);
    float *map = make_map(rng, dw, dh, sw, sh);
    size_t dn = (size_t)dw * dh * cn, dbytes = dn * scalar_size(t);
    void *mine = malloc(dbytes), *cv = malloc(dbytes);
    /* The same starting contents (TRANSPARENT keeps them). */
    for (size_t i = 0; i < dn; i++)
        set_px(mine, t, i, floor(rng_uniform(rng, 0, type_max(t))));
    memcpy(cv, mine, dbytes);
    camproj_remap_options o = camproj_remap_options_default();
    o.interpolation = interp_of_cv(interp);
    o.border = (camproj_border)border;
    for (int c = 0; c < 4; c++)
        o.border_value[c] = floor(type_max(t) * (0.2 + 0.15 * c));
    camproj_image_view sv = view(src, sw, sh, cn, t), dv = view(mine, dw, dh, cn, t);
    camproj_map_view mv = {{map, dw, dh, 8 * (size_t)dw, 2, CAMPROJ_PIXEL_F32}, {0}, {0}};
    CK_OK(camproj_remap(ctx, &sv, &mv, &dv, &o));
    shim_remap(src, (int)sw, (int)sh, sv.stride, kCvDepth[t], (int)cn, map, cv, (int)dw, (int)dh,
               dv.stride, kCvInterp[interp], kCvBorder[border], o.border_value);
    double scale = t == CAMPROJ_PIXEL_F32 ? type_max(t) : 1.0;
    double worst = 0;
    for (size_t p = 0; p < (size_t)dw * dh; p++) {
        if (border == CAMPROJ_BORDER_TRANSPARENT &&
            transparent_footprints_differ(map[2 * p], map[2 * p + 1], sw, sh, interp))
            continue;
        for (unsigned c = 0; c < cn; c++) {
            size_t i = p * cn + c;
            double d = fabs(get_px(mine, t, i) - get_px(cv, t, i)) / scale;
            worst = d > worst ? d : worst;
            err_add(e, d);
        }
    }
    if (getenv("CAMPROJ_TEST_VERBOSE") && worst > 0)
        fprintf(stderr, "    type %d, %u channels, interpolation %d, border %d: max %g\n", (int)t,
                cn, interp, border, worst);
    free(src), free(map), free(mine), free(cv);
}

START_TEST(remap_vs_opencv)
{
    camproj_context *ctx = cpu_context(2);
    test_rng rng = {808};
    err_stats ei = err_begin("remap vs cv::remap, U8 and U16 (levels)");
    err_stats ef = err_begin("remap vs cv::remap, F32 (relative to max)");
    static const unsigned channels[3] = {1, 3, 4};
    for (int ti = 0; ti < 3; ti++)
        for (int ci = 0; ci < 3; ci++)
            for (int interp = 0; interp < 3; interp++)
                for (int border = 0; border < 3; border++)
                    remap_case(ctx, &rng, kTypes[ti], channels[ci], interp, border, 37, 23, 29, 31,
                               kTypes[ti] == CAMPROJ_PIXEL_F32 ? &ef : &ei);
    /* Odd sizes, and a full HD frame. */
    remap_case(ctx, &rng, CAMPROJ_PIXEL_U8, 3, 1, 0, 1, 1, 1, 1, &ei);
    remap_case(ctx, &rng, CAMPROJ_PIXEL_U8, 1, 2, 1, 3, 7, 7, 3, &ei);
    remap_case(ctx, &rng, CAMPROJ_PIXEL_U8, 4, 1, 2, 1, 1, 5, 5, &ei);
    remap_case(ctx, &rng, CAMPROJ_PIXEL_U8, 3, 1, 0, 1921, 1081, 1921, 1081, &ei);
    remap_case(ctx, &rng, CAMPROJ_PIXEL_U8, 1, 2, 2, 1081, 1921, 1081, 1921, &ei);
    ERR_CHECK(ei, TOL_REMAP_LEVELS);
    ERR_CHECK(ef, TOL_REMAP_FLOAT_RELATIVE);
    camproj_context_destroy(ctx);
}
END_TEST

/* Exact weights: bilinear interpolation of a linear ramp is the ramp itself at any
 * position, not at the nearest 1/32 pixel (OpenCV's would be off by up to 3/64). */
START_TEST(bilinear_is_exact_on_a_ramp)
{
    camproj_context *ctx = cpu_context(1);
    test_rng rng = {909};
    const uint32_t w = 64, h = 48, dw = 100, dh = 10;
    float *src = malloc(sizeof(float) * w * h), *map = malloc(8 * (size_t)dw * dh);
    float *dst = malloc(sizeof(float) * dw * dh);
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t x = 0; x < w; x++)
            src[y * w + x] = 3.0f * (float)x - 2.0f * (float)y + 7.0f;
    for (size_t i = 0; i < (size_t)dw * dh; i++) {
        map[2 * i] = (float)rng_uniform(&rng, 2, w - 3);
        map[2 * i + 1] = (float)rng_uniform(&rng, 2, h - 3);
    }
    camproj_image_view sv = view(src, w, h, 1, CAMPROJ_PIXEL_F32);
    camproj_image_view dv = view(dst, dw, dh, 1, CAMPROJ_PIXEL_F32);
    camproj_map_view mv = {{map, dw, dh, 8 * (size_t)dw, 2, CAMPROJ_PIXEL_F32}, {0}, {0}};
    err_stats e = err_begin("bilinear on a ramp, arbitrary positions");
    CK_OK(camproj_remap(ctx, &sv, &mv, &dv, NULL));
    for (size_t i = 0; i < (size_t)dw * dh; i++)
        err_add(&e, fabs(dst[i] - (3.0 * map[2 * i] - 2.0 * map[2 * i + 1] + 7.0)));
    ERR_CHECK(e, TOL_REMAP_RAMP);
    /* Zero-initialised options are the defaults (bilinear, constant 0): the same pixels. */
    camproj_remap_options zero, defaults = camproj_remap_options_default();
    memset(&zero, 0, sizeof zero);
    ck_assert_int_eq(memcmp(&zero, &defaults, sizeof zero), 0);
    float *again = malloc(sizeof(float) * dw * dh);
    camproj_image_view av = view(again, dw, dh, 1, CAMPROJ_PIXEL_F32);
    CK_OK(camproj_remap(ctx, &sv, &mv, &av, &zero));
    ck_assert_int_eq(memcmp(again, dst, sizeof(float) * dw * dh), 0);
    free(again);
    free(src), free(map), free(dst);
    camproj_context_destroy(ctx);
}
END_TEST

/* NaN entries (no valid source) and positions too far away for any integer type. */
START_TEST(nan_and_far_positions)
{
    camproj_context *ctx = cpu_context(1);
    uint8_t src[4 * 4 * 3];
    for (int i = 0; i < 48; i++)
        src[i] = (uint8_t)(10 + i);
    const float far[6][2] = {{NAN, 1},         {1, NAN},      {1e30f, 1},
                             {-1e30f, -1e30f}, {INFINITY, 0}, {-INFINITY, 2}};
    float map[12];
    memcpy(map, far, sizeof far);
    camproj_image_view sv = view(src, 4, 4, 3, CAMPROJ_PIXEL_U8);
    camproj_map_view mv = {{map, 6, 1, sizeof map, 2, CAMPROJ_PIXEL_F32}, {0}, {0}};
    for (int interp = 0; interp < 3; interp++)
        for (int border = 0; border < 3; border++) {
            uint8_t dst[18];
            memset(dst, 0xAB, sizeof dst);
            camproj_image_view dv = view(dst, 6, 1, 3, CAMPROJ_PIXEL_U8);
            camproj_remap_options o = camproj_remap_options_default();
            o.interpolation = interp_of_cv(interp);
            o.border = (camproj_border)border;
            o.border_value[0] = 1, o.border_value[1] = 2, o.border_value[2] = 300;
            CK_OK(camproj_remap(ctx, &sv, &mv, &dv, &o));
            for (int p = 0; p < 6; p++) {
                const uint8_t *px = dst + 3 * p;
                bool nan = p < 2;
                if (border == CAMPROJ_BORDER_TRANSPARENT)
                    ck_assert(px[0] == 0xAB && px[1] == 0xAB && px[2] == 0xAB);
                else if (border == CAMPROJ_BORDER_CONSTANT || nan)
                    ck_assert(px[0] == 1 && px[1] == 2 && px[2] == 255); /* 300 saturates */
                else /* replicate: an edge pixel of the source */
                    ck_assert(px[0] >= 10 && px[0] <= 57);
            }
        }
    camproj_context_destroy(ctx);
}
END_TEST

/* No 32767-pixel limit: a source 40000 pixels wide, sampled at integer positions, gives
 * back its own pixels exactly (cv::remap cannot address it). */
START_TEST(wider_than_32k)
{
    camproj_context *ctx = cpu_context(2);
    const uint32_t w = 40000, h = 3, dw = 1000;
    uint16_t *src = malloc(2 * (size_t)w * h);
    for (size_t i = 0; i < (size_t)w * h; i++)
        src[i] = (uint16_t)(i * 7919u);
    float *map = malloc(8 * (size_t)dw);
    uint16_t *dst = malloc(2 * (size_t)dw);
    for (uint32_t i = 0; i < dw; i++)
        map[2 * i] = (float)(w - 1 - 37 * i), map[2 * i + 1] = (float)(i % h);
    camproj_image_view sv = view(src, w, h, 1, CAMPROJ_PIXEL_U16);
    camproj_image_view dv = view(dst, dw, 1, 1, CAMPROJ_PIXEL_U16);
    camproj_map_view mv = {{map, dw, 1, 8 * (size_t)dw, 2, CAMPROJ_PIXEL_F32}, {0}, {0}};
    for (int interp = 0; interp < 3; interp++) {
        camproj_remap_options o = camproj_remap_options_default();
        o.interpolation = interp_of_cv(interp);
        CK_OK(camproj_remap(ctx, &sv, &mv, &dv, &o));
        for (uint32_t i = 0; i < dw; i++)
            ck_assert_uint_eq(dst[i], src[(size_t)(i % h) * w + (w - 1 - 37 * i)]);
    }
    free(src), free(map), free(dst);
    camproj_context_destroy(ctx);
}
END_TEST

/* A source larger than 128 MiB (lavapipe's storage-buffer range), against cv::remap. */
START_TEST(source_larger_than_128_mib)
{
    camproj_context *ctx = cpu_context(2);
    test_rng rng = {1001};
    err_stats e = err_begin("remap of a 146 MB source vs cv::remap");
    remap_case(ctx, &rng, CAMPROJ_PIXEL_U8, 4, 1, 0, 6100, 6000, 256, 256, &e);
    ERR_CHECK(e, TOL_REMAP_LEVELS);
    camproj_context_destroy(ctx);
}
END_TEST

/* The SIMD rows of 8-bit bilinear remap (src/cpu/cpu_remap.c) against the scalar rows
 * (CAMPROJ_CPU_SIMD=0): the same exact weights, with fused multiply-adds, so a value may
 * round to the neighbouring level, and rarely. Widths that leave tails, NaN entries,
 * positions outside, both map forms, every border and channel count. */
START_TEST(simd_rows_match_scalar)
{
    camproj_context *ctx = cpu_context(2);
    test_rng rng = {1212};
    static const unsigned channels[3] = {1, 3, 4};
    static const uint32_t widths[4] = {8, 13, 64, 1001};
    size_t compared = 0, off_by_one = 0;
    for (int ci = 0; ci < 3; ci++)
        for (int wi = 0; wi < 4; wi++)
            for (int border = 0; border < 3; border++) {
                unsigned cn = channels[ci];
                uint32_t sw = 57, sh = 41, dw = widths[wi], dh = 9;
                uint8_t *src = make_image(&rng, sw, sh, cn, CAMPROJ_PIXEL_U8);
                float *map = make_map(&rng, dw, dh, sw, sh);
                for (size_t i = 0; i < 2 * (size_t)dw * dh; i++) {
                    map[i] += (float)rng_uniform(&rng, 0, 1.0 / 32);
                    if (rng_next(&rng) % 53 == 0)
                        map[i] = NAN;
                }
                size_t bytes = (size_t)dw * dh * cn;
                uint8_t *a = malloc(bytes), *b = malloc(bytes);
                memset(a, 7, bytes), memset(b, 7, bytes);
                camproj_image_view sv = view(src, sw, sh, cn, CAMPROJ_PIXEL_U8);
                camproj_image_view av = view(a, dw, dh, cn, CAMPROJ_PIXEL_U8);
                camproj_image_view bv = view(b, dw, dh, cn, CAMPROJ_PIXEL_U8);
                camproj_map_view mv = {
                    {map, dw, dh, 8 * (size_t)dw, 2, CAMPROJ_PIXEL_F32}, {0}, {0}};
                camproj_remap_options o = camproj_remap_options_default();
                o.border = (camproj_border)border;
                o.border_value[0] = 200;
                CK_OK(camproj_remap(ctx, &sv, &mv, &av, &o));
                setenv("CAMPROJ_TEST_CPU_SCALAR_ROWS", "1", 1);
                CK_OK(camproj_remap(ctx, &sv, &mv, &bv, &o));
                unsetenv("CAMPROJ_TEST_CPU_SCALAR_ROWS");
                for (size_t i = 0; i < bytes; i++) {
                    int d = abs((int)a[i] - (int)b[i]);
                    ck_assert_int_le(d, TOL_REMAP_LEVELS);
                    off_by_one += d != 0;
                    compared++;
                }
                free(src), free(map), free(a), free(b);
            }
    fprintf(stderr, "  SIMD vs scalar rows: %zu of %zu values one level apart\n", off_by_one,
            compared);
    ck_assert(off_by_one * 100 < compared);
    camproj_context_destroy(ctx);
}
END_TEST

/* The chunked rows (src/cpu/cpu_remap.c: a vectorised pass of positions, taps and weights,
 * then the interior sums) at every instruction set level, and the nearest-neighbour copy,
 * against remap_row pixel by pixel (CAMPROJ_TEST_CPU_GENERIC=1): the same bytes for every pixel
 * type, channel count, interpolation and border, both map forms, widths around the chunk
 * of 64, with NaN, infinite and far entries. (8-bit bilinear's AVX2 rows, which fuse
 * multiply-adds, are left out here: simd_rows_match_scalar bounds them.) */
START_TEST(chunked_rows_match_the_generic_path)
{
    camproj_context *ctx = cpu_context(2);
    test_rng rng = {0xc4c4};
    static const unsigned channels[3] = {1, 3, 4};
    static const camproj_pixel_type types[3] = {CAMPROJ_PIXEL_U8, CAMPROJ_PIXEL_U16,
                                                CAMPROJ_PIXEL_F32};
    static const uint32_t widths[5] = {1, 7, 63, 65, 130};
    static const char *const levels[] = {"baseline", "sse4.2", "avx2", "avx512"};
    size_t compared = 0;
    for (int ti = 0; ti < 3; ti++)
        for (int ci = 0; ci < 3; ci++)
            for (int wi = 0; wi < 5; wi++)
                for (int interp = 0; interp < 3; interp++)
                    for (int border = 0; border < 3; border++) {
                        camproj_pixel_type t = types[ti];
                        unsigned cn = channels[ci];
                        uint32_t sw = 47, sh = 31, dw = widths[wi], dh = 5;
                        void *src = make_image(&rng, sw, sh, cn, t);
                        float *map = make_map(&rng, dw, dh, sw, sh);
                        for (size_t i = 0; i < 2 * (size_t)dw * dh; i++) {
                            map[i] += (float)rng_uniform(&rng, 0, 1.0 / 32);
                            uint64_t r = rng_next(&rng) % 61;
                            if (r == 0)
                                map[i] = NAN;
                            else if (r == 1)
                                map[i] = (i % 3) ? INFINITY : -INFINITY;
                            else if (r == 2)
                                map[i] = (float)rng_uniform(&rng, -1e9, 1e9);
                        }
                        size_t bytes = (size_t)dw * dh * cn * scalar_size(t);
                        unsigned char *a = malloc(bytes), *b = malloc(bytes);
                        camproj_image_view sv = view(src, sw, sh, cn, t);
                        camproj_image_view av = view(a, dw, dh, cn, t);
                        camproj_image_view bv = view(b, dw, dh, cn, t);
                        /* Interleaved, or planar through two strided views of the pairs. */
                        camproj_map_view mv = {
                            {map, dw, dh, 8 * (size_t)dw, 2, CAMPROJ_PIXEL_F32}, {0}, {0}};
                        float *mx = malloc(sizeof(float) * dw * dh),
                              *my = malloc(sizeof(float) * dw * dh);
                        for (size_t i = 0; i < (size_t)dw * dh; i++)
                            mx[i] = map[2 * i], my[i] = map[2 * i + 1];
                        if (wi % 2)
                            mv = (camproj_map_view){
                                {0},
                                {mx, dw, dh, 4 * (size_t)dw, 1, CAMPROJ_PIXEL_F32},
                                {my, dw, dh, 4 * (size_t)dw, 1, CAMPROJ_PIXEL_F32}};
                        camproj_remap_options o = camproj_remap_options_default();
                        o.interpolation = (camproj_interpolation)interp;
                        o.border = (camproj_border)border;
                        o.border_value[0] = 200, o.border_value[1] = 3, o.border_value[2] = 77;
                        memset(b, 0x5c, bytes);
                        setenv("CAMPROJ_TEST_CPU_GENERIC", "1", 1);
                        CK_OK(camproj_remap(ctx, &sv, &mv, &bv, &o));
                        unsetenv("CAMPROJ_TEST_CPU_GENERIC");
                        /* 8-bit bilinear at the AVX2 levels runs the AVX2 rows, which may
                         * differ by a level (simd_rows_match_scalar): the chunked rows of
                         * every level are compared here, without them. */
                        setenv("CAMPROJ_TEST_CPU_SCALAR_ROWS", "1", 1);
                        for (int lv = 0; lv < 4; lv++) {
                            setenv("CAMPROJ_CPU_SIMD", levels[lv], 1);
                            memset(a, 0x5c, bytes);
                            CK_OK(camproj_remap(ctx, &sv, &mv, &av, &o));
                            ck_assert_msg(memcmp(a, b, bytes) == 0,
                                          "type %d, %u channels, width %u, interpolation %d, "
                                          "border %d, level %s: the chunked rows differ",
                                          t, cn, dw, interp, border, levels[lv]);
                            compared += bytes;
                        }
                        unsetenv("CAMPROJ_CPU_SIMD");
                        unsetenv("CAMPROJ_TEST_CPU_SCALAR_ROWS");
                        free(src), free(map), free(mx), free(my), free(a), free(b);
                    }
    ck_assert_uint_gt(compared, 0);
    camproj_context_destroy(ctx);
}
END_TEST

START_TEST(bad_input)
{
    camproj_context *ctx = cpu_context(1);
    uint8_t src[8 * 8 * 4], dst[8 * 8 * 4];
    float map[8 * 8 * 2], mx[64], my[64];
    memset(map, 0, sizeof map);
    memset(dst, 0x5A, sizeof dst);
    uint8_t before[sizeof dst];
    memcpy(before, dst, sizeof dst);
    camproj_image_view sv = view(src, 8, 8, 3, CAMPROJ_PIXEL_U8);
    camproj_image_view dv = view(dst, 8, 8, 3, CAMPROJ_PIXEL_U8);
    camproj_map_view mv = {{map, 8, 8, 64, 2, CAMPROJ_PIXEL_F32}, {0}, {0}};
#define BAD(expected, s, m, d, o)                                                                  \
    do {                                                                                           \
        ck_assert_int_eq(camproj_remap(ctx, s, m, d, o), expected);                                \
        ck_assert_str_ne(camproj_last_error_message(), "");                                        \
        ck_assert(memcmp(dst, before, sizeof dst) == 0);                                           \
    } while (0)
    ck_assert_int_eq(camproj_remap(NULL, &sv, &mv, &dv, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, NULL, &mv, &dv, NULL);
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &sv, NULL, &dv, NULL);
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &sv, &mv, NULL, NULL);
    camproj_image_view b = sv;
    b.data = NULL;
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &b, &mv, &dv, NULL);
    b = sv, b.width = 0;
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &b, &mv, &dv, NULL);
    b = sv, b.stride = 23; /* below a row of 24 bytes */
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &b, &mv, &dv, NULL);
    b = sv, b.channels = 2;
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &b, &mv, &dv, NULL);
    b = sv, b.type = (camproj_pixel_type)9;
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &b, &mv, &dv, NULL);
    b = sv, b.height = UINT32_MAX, b.stride = SIZE_MAX / 4;
    BAD(CAMPROJ_ERROR_SIZE_OVERFLOW, &b, &mv, &dv, NULL);
    b = sv, b.type = CAMPROJ_PIXEL_U16; /* type mismatch with dst */
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &b, &mv, &dv, NULL);
    b = sv, b.channels = 4;
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &b, &mv, &dv, NULL);
    /* Map: wrong size, type, alignment; neither form; planar with one plane. */
    camproj_map_view m = mv;
    m.xy.width = 7;
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &sv, &m, &dv, NULL);
    m = mv, m.xy.type = CAMPROJ_PIXEL_U16, m.xy.stride = 32;
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &sv, &m, &dv, NULL);
    m = mv, m.xy.channels = 1, m.xy.stride = 32;
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &sv, &m, &dv, NULL);
    m = mv, m.xy.data = (unsigned char *)map + 2, m.xy.height = 7;
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &sv, &m, &dv, NULL);
    m = mv, m.xy.stride = 66;
    m.xy.height = 7, m.xy.width = 8;
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &sv, &m, &dv, NULL);
    camproj_map_view none = {{0}, {0}, {0}};
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &sv, &none, &dv, NULL);
    camproj_map_view half = {{0}, {mx, 8, 8, 32, 1, CAMPROJ_PIXEL_F32}, {0}};
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &sv, &half, &dv, NULL);
    camproj_map_view strides = {
        {0}, {mx, 8, 8, 32, 1, CAMPROJ_PIXEL_F32}, {my, 4, 8, 16, 1, CAMPROJ_PIXEL_F32}};
    strides.y.width = 8, strides.y.stride = 36;
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &sv, &strides, &dv, NULL);
    /* Overlaps: dst with src, dst with the map. */
    camproj_image_view same = dv;
    same.data = dst + 8;
    BAD(CAMPROJ_ERROR_BUFFER_OVERLAP, &dv, &mv, &same, NULL);
    camproj_map_view inside = {{dst, 2, 2, 16, 2, CAMPROJ_PIXEL_F32}, {0}, {0}};
    camproj_image_view small_src = view(src, 2, 2, 3, CAMPROJ_PIXEL_U8);
    camproj_image_view small_dst = view(dst + 64, 2, 2, 3, CAMPROJ_PIXEL_U8);
    (void)small_src;
    inside.xy.data = dst + 60;
    BAD(CAMPROJ_ERROR_BUFFER_OVERLAP, &sv, &inside, &small_dst, NULL);
    /* Options. */
    camproj_remap_options o = camproj_remap_options_default();
    o.interpolation = (camproj_interpolation)3;
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &sv, &mv, &dv, &o);
    o = camproj_remap_options_default(), o.border = (camproj_border)7;
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &sv, &mv, &dv, &o);
    o = camproj_remap_options_default(), o.border_value[2] = NAN;
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &sv, &mv, &dv, &o);
    o = camproj_remap_options_default(), o.border_value[0] = INFINITY;
    BAD(CAMPROJ_ERROR_INVALID_ARGUMENT, &sv, &mv, &dv, &o);
#undef BAD
    /* The good call works. */
    CK_OK(camproj_remap(ctx, &sv, &mv, &dv, NULL));
    camproj_context_destroy(ctx);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("remap");
    TCase *tc = tcase_create("remap");
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, remap_vs_opencv);
    tcase_add_test(tc, bilinear_is_exact_on_a_ramp);
    tcase_add_test(tc, nan_and_far_positions);
    tcase_add_test(tc, wider_than_32k);
    tcase_add_test(tc, source_larger_than_128_mib);
    TEST_ADD_HOOKED(tc, simd_rows_match_scalar);
    TEST_ADD_HOOKED(tc, chunked_rows_match_the_generic_path);
    tcase_add_test(tc, bad_input);
    suite_add_tcase(s, tc);
    SRunner *sr = srunner_create(s);
    srunner_run_all(sr, CK_NORMAL);
    int failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
