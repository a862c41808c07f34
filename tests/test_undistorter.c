/* Undistorters on the CPU reference path: a real photograph (a chessboard view shipped by
 * Debian's opencv-doc, with its calibration) against cv::undistort; map and fused modes
 * against camproj_undistort_map + camproj_remap; frame after frame; odd sizes; bad input. */
#include <stdbool.h>
#include <stdint.h>

#include "image_util.h"
#include "opencv_shim.h"
#include "tolerances.h"

#ifndef CAMPROJ_SAMPLE_DATA
#define CAMPROJ_SAMPLE_DATA "/usr/share/doc/opencv-doc/examples/data"
#endif

/* left_intrinsics.yml of the same directory (camera_matrix, distortion_coefficients). */
static const double kLeftK[9] = {5.3591573396163199e+02,
                                 0.,
                                 3.4228315473308373e+02,
                                 0.,
                                 5.3591573396163199e+02,
                                 2.3557082909788173e+02,
                                 0.,
                                 0.,
                                 1.};
static const double kLeftD[5] = {-2.6637260909660682e-01, -3.8588898922304653e-02,
                                 1.7831947042852964e-03, -2.8122100441115472e-04,
                                 2.3839153080878486e-01};

static camproj_camera left_camera(uint32_t w, uint32_t h)
{
    camproj_intrinsics k = {kLeftK[0], kLeftK[4], kLeftK[1], kLeftK[2], kLeftK[5]};
    camproj_distortion d;
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, kLeftD, 5, &d));
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&k, NULL, &d, w, h, &cam));
    return cam;
}

START_TEST(photograph_vs_cv_undistort)
{
    char path[512];
    snprintf(path, sizeof path, "%s/left%02d.jpg", CAMPROJ_SAMPLE_DATA, 1 + _i);
    int w = 0, h = 0;
    unsigned char *src = shim_imread(path, 3, &w, &h);
    if (src == NULL) {
        TEST_SAMPLE_MISSING("%s is missing (install opencv-doc)", path);
    }
    camproj_context *ctx = cpu_context(2);
    camproj_camera cam = left_camera((uint32_t)w, (uint32_t)h);
    size_t bytes = (size_t)w * (size_t)h * 3;
    unsigned char *cv = malloc(bytes), *mine = malloc(bytes);
    shim_undistort(src, w, h, 3 * (size_t)w, 3, kLeftK, kLeftD, 5, NULL, cv);
    camproj_image_view sv = view(src, (uint32_t)w, (uint32_t)h, 3, CAMPROJ_PIXEL_U8);
    camproj_image_view dv = view(mine, (uint32_t)w, (uint32_t)h, 3, CAMPROJ_PIXEL_U8);
    for (int mode = 0; mode < 2; mode++) {
        undistorter_case p = undistorter_case_default();
        p.o.mode = (camproj_undistorter_mode)mode;
        camproj_undistorter *u = NULL;
        CK_OK(camproj_undistorter_create(ctx, &cam, p.type, p.channels, &p.o, &u));
        CK_OK(camproj_undistorter_run(u, &sv, &dv));
        camproj_undistorter_destroy(u);
        err_stats e = err_begin(mode ? "left photo, fused vs cv::undistort (levels)"
                                     : "left photo, map vs cv::undistort (levels)");
        size_t over = 0;
        for (size_t i = 0; i < bytes; i++) {
            double d = fabs((double)mine[i] - cv[i]);
            over += d > 1;
            err_add(&e, d);
        }
        ERR_CHECK(e, TOL_UNDISTORT_PHOTO_MAX_LEVELS);
        double fraction = (double)over / (double)bytes;
        fprintf(stderr, "    %.4f%% of values more than 1 level apart (bound %.2f%%)\n",
                100 * fraction, 100 * TOL_UNDISTORT_PHOTO_FRACTION_OVER_1);
        ck_assert(fraction <= TOL_UNDISTORT_PHOTO_FRACTION_OVER_1);
    }
    free(src), free(cv), free(mine);
    camproj_context_destroy(ctx);
}
END_TEST

/* Both modes give exactly what camproj_undistort_map + camproj_remap give (on the CPU the
 * fused loop computes the same positions with the same row kernel), frame after frame. */
static void modes_case(camproj_context *ctx, test_rng *rng, const camproj_camera *cam,
                       const undistorter_case *p)
{
    uint32_t sw = cam->image_width, sh = cam->image_height;
    uint32_t dw = p->o.width ? p->o.width : sw, dh = p->o.height ? p->o.height : sh;
    void *src = make_image(rng, sw, sh, p->channels, p->type);
    size_t n = (size_t)dw * dh, bytes = n * p->channels * scalar_size(p->type);
    float *map = malloc(8 * n);
    void *want = malloc(bytes), *got = malloc(bytes);
    memset(want, 0x3C, bytes);
    camproj_map_outputs mo = {{map, dw, dh, 8 * (size_t)dw, 2, CAMPROJ_PIXEL_F32}, {0}, {0}, {0}};
    CK_OK(camproj_undistort_map(ctx, cam, &p->o.map, &mo, NULL));
    camproj_image_view sv = view(src, sw, sh, p->channels, p->type);
    camproj_image_view wv = view(want, dw, dh, p->channels, p->type);
    camproj_image_view gv = view(got, dw, dh, p->channels, p->type);
    camproj_map_view mv = {mo.xy, {0}, {0}};
    CK_OK(camproj_remap(ctx, &sv, &mv, &wv, &p->o.remap));
    camproj_undistorter *u = NULL;
    CK_OK(camproj_undistorter_create(ctx, cam, p->type, p->channels, &p->o, &u));
    for (int frame = 0; frame < 3; frame++) {
        memset(got, 0x3C, bytes); /* TRANSPARENT keeps this */
        CK_OK(camproj_undistorter_run(u, &sv, &gv));
        ck_assert_msg(memcmp(want, got, bytes) == 0, "mode %d, frame %d differs from map + remap",
                      (int)p->o.mode, frame);
    }
    camproj_undistorter_destroy(u);
    free(src), free(map), free(want), free(got);
}

START_TEST(modes_match_map_and_remap)
{
    camproj_context *ctx = cpu_context(2);
    test_rng rng = {3131};
    camproj_mat3 R;
    CK_OK(camproj_rotation_from_rvec(rng_rvec(&rng, 0.05), &R));
    static const double kb[4] = {-0.02, 0.003, -0.001, 0.0002};
    for (int c = 0; c < 12; c++) {
        camproj_camera cam = left_camera(640, 480);
        if (c % 4 == 3) {
            camproj_distortion d;
            CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, kb, 4, &d));
            cam.distortion = d;
        }
        camproj_intrinsics nk = cam.intrinsics;
        nk.fx *= 0.7, nk.fy *= 0.7, nk.cx *= 0.5, nk.cy *= 0.5;
        undistorter_case p = undistorter_case_default();
        p.o.mode = (camproj_undistorter_mode)(c % 2);
        p.type = (camproj_pixel_type)(1 + c % 3);
        p.channels = c % 3 == 0 ? 1 : (c % 3 == 1 ? 3 : 4);
        p.o.remap.interpolation = (camproj_interpolation)((c / 2) % 3);
        p.o.remap.border = (camproj_border)((c / 3) % 3);
        p.o.remap.border_value[0] = 17, p.o.remap.border_value[1] = 99;
        modes_case(ctx, &rng, &cam, &p);
        p.o.map.rectification = &R, p.o.map.new_intrinsics = &nk;
        p.o.width = 321, p.o.height = 241;
        modes_case(ctx, &rng, &cam, &p);
    }
    /* Odd sizes. */
    undistorter_case p = undistorter_case_default();
    camproj_camera one = left_camera(1, 1), odd = left_camera(3, 7);
    modes_case(ctx, &rng, &one, &p);
    p.o.mode = CAMPROJ_UNDISTORTER_FUSED;
    modes_case(ctx, &rng, &odd, &p);
    camproj_camera hd = left_camera(1921, 1081);
    modes_case(ctx, &rng, &hd, &p);
    camproj_context_destroy(ctx);
}
END_TEST

START_TEST(bad_input)
{
    camproj_context *ctx = cpu_context(1);
    camproj_camera cam = left_camera(8, 6);
    undistorter_case p = undistorter_case_default();
    camproj_undistorter *u = (camproj_undistorter *)&cam; /* must become NULL */
#define BAD_CREATE(expected, c, params)                                                            \
    do {                                                                                           \
        u = (camproj_undistorter *)&cam;                                                           \
        ck_assert_int_eq(camproj_undistorter_create(ctx, c, (params)->type, (params)->channels,    \
                                                    &(params)->o, &u),                             \
                         expected);                                                                \
        ck_assert_ptr_null(u);                                                                     \
        ck_assert_str_ne(camproj_last_error_message(), "");                                        \
    } while (0)
    ck_assert_int_eq(camproj_undistorter_create(NULL, &cam, p.type, p.channels, &p.o, &u),
                     CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_ptr_null(u);
    ck_assert_int_eq(camproj_undistorter_create(ctx, &cam, p.type, p.channels, &p.o, NULL),
                     CAMPROJ_ERROR_INVALID_ARGUMENT);
    BAD_CREATE(CAMPROJ_ERROR_INVALID_ARGUMENT, NULL, &p);
    camproj_camera no_size = cam;
    no_size.image_width = no_size.image_height = 0;
    BAD_CREATE(CAMPROJ_ERROR_INVALID_ARGUMENT, &no_size, &p);
    camproj_camera bad_k = cam;
    bad_k.intrinsics.fx = 0;
    BAD_CREATE(CAMPROJ_ERROR_INVALID_ARGUMENT, &bad_k, &p);
    camproj_camera affine;
    CK_OK(camproj_camera_init_orthographic(100, 100, 2, 2, NULL, 4, 4, &affine));
    BAD_CREATE(CAMPROJ_ERROR_INVALID_ARGUMENT, &affine, &p);
    undistorter_case b = p;
    b.o.mode = (camproj_undistorter_mode)5;
    BAD_CREATE(CAMPROJ_ERROR_INVALID_ARGUMENT, &cam, &b);
    b = p, b.channels = 2;
    BAD_CREATE(CAMPROJ_ERROR_INVALID_ARGUMENT, &cam, &b);
    /* The frames' type and channels have no default: zero is refused (undistorter.h). */
    b = p, b.channels = 0;
    BAD_CREATE(CAMPROJ_ERROR_INVALID_ARGUMENT, &cam, &b);
    b = p, b.type = (camproj_pixel_type)0;
    BAD_CREATE(CAMPROJ_ERROR_INVALID_ARGUMENT, &cam, &b);
    b = p, b.o.remap.interpolation = (camproj_interpolation)9;
    BAD_CREATE(CAMPROJ_ERROR_INVALID_ARGUMENT, &cam, &b);
    b = p, b.o.remap.border_value[3] = NAN;
    BAD_CREATE(CAMPROJ_ERROR_INVALID_ARGUMENT, &cam, &b);
    camproj_mat3 singular = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 0}}};
    b = p, b.o.map.rectification = &singular;
    BAD_CREATE(CAMPROJ_ERROR_INVALID_ARGUMENT, &cam, &b);
    camproj_intrinsics zero = {0, 0, 0, 0, 0};
    b = p, b.o.map.new_intrinsics = &zero;
    BAD_CREATE(CAMPROJ_ERROR_INVALID_ARGUMENT, &cam, &b);
    b = p, b.o.width = UINT32_MAX, b.o.height = UINT32_MAX;
    BAD_CREATE(CAMPROJ_ERROR_SIZE_OVERFLOW, &cam, &b);
    b = p, b.o.width = 10, b.o.height = 0;
    BAD_CREATE(CAMPROJ_ERROR_INVALID_ARGUMENT, &cam, &b);
#undef BAD_CREATE

    /* Runs: frames of the wrong size, type, channels; overlap; NULL. Nothing is written. */
    CK_OK(camproj_undistorter_create(ctx, &cam, p.type, p.channels, &p.o, &u));
    uint8_t src[8 * 6 * 4], dst[8 * 6 * 4], before[sizeof dst];
    memset(src, 1, sizeof src);
    memset(dst, 0x5A, sizeof dst);
    memcpy(before, dst, sizeof dst);
    camproj_image_view sv = view(src, 8, 6, 3, CAMPROJ_PIXEL_U8);
    camproj_image_view dv = view(dst, 8, 6, 3, CAMPROJ_PIXEL_U8);
#define BAD_RUN(expected, s, d)                                                                    \
    do {                                                                                           \
        ck_assert_int_eq(camproj_undistorter_run(u, s, d), expected);                              \
        ck_assert_str_ne(camproj_last_error_message(), "");                                        \
        ck_assert(memcmp(dst, before, sizeof dst) == 0);                                           \
    } while (0)
    ck_assert_int_eq(camproj_undistorter_run(NULL, &sv, &dv), CAMPROJ_ERROR_INVALID_ARGUMENT);
    BAD_RUN(CAMPROJ_ERROR_INVALID_ARGUMENT, NULL, &dv);
    BAD_RUN(CAMPROJ_ERROR_INVALID_ARGUMENT, &sv, NULL);
    camproj_image_view v = sv;
    v.width = 7;
    BAD_RUN(CAMPROJ_ERROR_INVALID_ARGUMENT, &v, &dv);
    v = dv, v.height = 5;
    BAD_RUN(CAMPROJ_ERROR_INVALID_ARGUMENT, &sv, &v);
    camproj_image_view s4 = view(src, 8, 6, 4, CAMPROJ_PIXEL_U8),
                       d4 = view(dst, 8, 6, 4, CAMPROJ_PIXEL_U8);
    BAD_RUN(CAMPROJ_ERROR_INVALID_ARGUMENT, &s4, &d4);
    camproj_image_view s16 = view(src, 8, 6, 1, CAMPROJ_PIXEL_U16),
                       d16 = view(dst, 8, 6, 1, CAMPROJ_PIXEL_U16);
    BAD_RUN(CAMPROJ_ERROR_INVALID_ARGUMENT, &s16, &d16);
    v = dv, v.stride = 10;
    BAD_RUN(CAMPROJ_ERROR_INVALID_ARGUMENT, &sv, &v);
    camproj_image_view overlapping = view(dst + 3, 8, 6, 3, CAMPROJ_PIXEL_U8);
    v = view(dst, 8, 6, 3, CAMPROJ_PIXEL_U8);
    ck_assert_int_eq(camproj_undistorter_run(u, &overlapping, &v), CAMPROJ_ERROR_BUFFER_OVERLAP);
    ck_assert(memcmp(dst, before, sizeof dst) == 0);
#undef BAD_RUN
    CK_OK(camproj_undistorter_run(u, &sv, &dv));
    camproj_undistorter_destroy(u);
    camproj_undistorter_destroy(NULL);
    camproj_context_destroy(ctx);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("undistorter");
    TCase *tc = tcase_create("undistorter");
    tcase_set_timeout(tc, 300);
    tcase_add_loop_test(tc, photograph_vs_cv_undistort, 0, 3);
    tcase_add_test(tc, modes_match_map_and_remap);
    tcase_add_test(tc, bad_input);
    suite_add_tcase(s, tc);
    return run_suite(s); /* a skipped photograph reports a skip (77) */
}
