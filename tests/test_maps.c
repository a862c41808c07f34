/* Undistortion maps on the CPU reference path against cv::initUndistortRectifyMap and
 * cv::fisheye::initUndistortRectifyMap, for every lens model, with and without R and a new
 * camera matrix, planar and interleaved, padded rows, odd sizes, and bad input. */
#include <stdbool.h>

#include "opencv_shim.h"
#include "test_util.h"
#include "tolerances.h"

static camproj_image_view f32_view(float *data, uint32_t w, uint32_t h, unsigned channels,
                                   size_t stride)
{
    camproj_image_view v = {data, w, h, stride, channels, CAMPROJ_PIXEL_F32};
    return v;
}

/* Compares camproj's interleaved map with OpenCV's where camproj says the pixel is valid;
 * invalid pixels must be NaN. Returns the number of valid pixels. */
static size_t compare_maps(const float *mine, const unsigned char *status, const float *cv,
                           size_t n, err_stats *e)
{
    size_t valid = 0;
    for (size_t i = 0; i < n; i++) {
        if (status[i] != CAMPROJ_POINT_OK) {
            ck_assert(isnan(mine[2 * i]) && isnan(mine[2 * i + 1]));
            continue;
        }
        valid++;
        err_add(e, hypot((double)mine[2 * i] - cv[2 * i], (double)mine[2 * i + 1] - cv[2 * i + 1]));
    }
    return valid;
}

static void map_case(camproj_context *ctx, test_rng *rng, camproj_distortion_model model,
                     unsigned count, uint32_t w, uint32_t h, bool with_r, bool new_k, err_stats *e)
{
    double coeffs[14] = {0};
    if (model == CAMPROJ_DISTORTION_KANNALA_BRANDT)
        random_kannala_brandt(rng, coeffs);
    else
        random_brown_conrady(rng, count, coeffs);
    double f = (w > h ? w : h) * rng_uniform(rng, 0.7, 1.2);
    camproj_intrinsics k = {f, f * rng_uniform(rng, 0.98, 1.02), 0,
                            w / 2.0 + rng_uniform(rng, -10, 10),
                            h / 2.0 + rng_uniform(rng, -10, 10)};
    camproj_distortion d;
    CK_OK(camproj_distortion_init(model, coeffs, count, &d));
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&k, NULL, &d, w, h, &cam));
    camproj_mat3 R;
    CK_OK(camproj_rotation_from_rvec(rng_rvec(rng, 0.05), &R));
    camproj_intrinsics nk = k;
    if (new_k) {
        nk.fx *= 0.8, nk.fy *= 0.8, nk.cx += 5, nk.cy -= 3;
    }
    size_t n = (size_t)w * h;
    float *mine = malloc(2 * sizeof(float) * n), *cv = malloc(2 * sizeof(float) * n);
    float *px = malloc(sizeof(float) * n), *py = malloc(sizeof(float) * n);
    unsigned char *st = malloc(n);
    camproj_map_options opt = {with_r ? &R : NULL, new_k ? &nk : NULL, CAMPROJ_VIEW_PINHOLE};
    camproj_map_outputs out = {
        f32_view(mine, w, h, 2, 8 * (size_t)w), {0}, {0}, {st, w, h, w, 1, CAMPROJ_PIXEL_U8}};
    CK_OK(camproj_undistort_map(ctx, &cam, &opt, &out, NULL));
    /* Planar maps hold the same numbers. */
    camproj_map_outputs planar = {
        {0}, f32_view(px, w, h, 1, 4 * (size_t)w), f32_view(py, w, h, 1, 4 * (size_t)w), {0}};
    CK_OK(camproj_undistort_map(ctx, &cam, &opt, &planar, NULL));
    for (size_t i = 0; i < n; i++)
        ck_assert((isnan(px[i]) && isnan(mine[2 * i])) ||
                  (px[i] == mine[2 * i] && py[i] == mine[2 * i + 1]));
    double K[9], NK[9], Ra[9];
    intrinsics_to_array(&k, K);
    intrinsics_to_array(&nk, NK);
    mat3_to_array(&R, Ra);
    if (model == CAMPROJ_DISTORTION_KANNALA_BRANDT)
        shim_fisheye_init_undistort_rectify_map(K, coeffs, with_r ? Ra : NULL, NK, (int)w, (int)h,
                                                cv);
    else
        shim_init_undistort_rectify_map(K, coeffs, (int)count, with_r ? Ra : NULL, NK, (int)w,
                                        (int)h, cv);
    compare_maps(mine, st, cv, n, e);
    free(mine), free(cv), free(px), free(py), free(st);
}

START_TEST(maps_vs_opencv)
{
    camproj_context *ctx = cpu_context(2);
    test_rng rng = {606};
    static const unsigned counts[5] = {4, 5, 8, 12, 14};
    err_stats e = err_begin("map vs cv::initUndistortRectifyMap (Brown-Conrady)");
    err_stats ef = err_begin("map vs cv::fisheye::initUndistortRectifyMap");
    for (int c = 0; c < 5; c++)
        for (int variant = 0; variant < 4; variant++)
            map_case(ctx, &rng, CAMPROJ_DISTORTION_BROWN_CONRADY, counts[c], 640, 480, variant & 1,
                     variant & 2, &e);
    for (int variant = 0; variant < 4; variant++)
        map_case(ctx, &rng, CAMPROJ_DISTORTION_KANNALA_BRANDT, 4, 640, 480, variant & 1,
                 variant & 2, &ef);
    /* Odd sizes, and one large frame. */
    map_case(ctx, &rng, CAMPROJ_DISTORTION_BROWN_CONRADY, 5, 1, 1, false, false, &e);
    map_case(ctx, &rng, CAMPROJ_DISTORTION_BROWN_CONRADY, 8, 3, 7, true, true, &e);
    map_case(ctx, &rng, CAMPROJ_DISTORTION_BROWN_CONRADY, 14, 1921, 1081, true, true, &e);
    ERR_CHECK(e, TOL_MAP_VS_OPENCV_PX);
    ERR_CHECK(ef, TOL_MAP_VS_OPENCV_PX);
    camproj_context_destroy(ctx);
}
END_TEST

/* A lens that folds back inside the new image: those pixels are NaN with OUT_OF_DOMAIN,
 * never mapped to the wrong source pixel; padded rows keep their padding. */
START_TEST(folding_lens_and_padded_rows)
{
    camproj_context *ctx = cpu_context(1);
    camproj_camera cam = special_camera();             /* folds at r = 0.816 */
    camproj_intrinsics wide = {200, 200, 0, 320, 240}; /* the new image sees r up to 1.6 */
    const uint32_t w = 640, h = 480;
    const size_t stride = 8 * w + 24; /* padded rows */
    unsigned char *buf = malloc(stride * h);
    memset(buf, 0x77, stride * h);
    unsigned char *st = malloc((size_t)w * h);
    camproj_map_options opt = {NULL, &wide, CAMPROJ_VIEW_PINHOLE};
    camproj_map_outputs out = {
        f32_view((float *)buf, w, h, 2, stride), {0}, {0}, {st, w, h, w, 1, CAMPROJ_PIXEL_U8}};
    camproj_point_counts counts;
    CK_OK(camproj_undistort_map(ctx, &cam, &opt, &out, &counts));
    ck_assert(counts.counts[CAMPROJ_POINT_OUT_OF_DOMAIN] > 0 &&
              counts.counts[CAMPROJ_POINT_OK] > 0);
    ck_assert_uint_eq(counts.counts[CAMPROJ_POINT_OK] + counts.counts[CAMPROJ_POINT_OUT_OF_DOMAIN],
                      (size_t)w * h);
    for (uint32_t y = 0; y < h; y++) {
        const float *row = (const float *)(buf + y * stride);
        for (uint32_t x = 0; x < w; x++) {
            double r = hypot((x - 320.0) / 200, (y - 240.0) / 200);
            unsigned char s = st[(size_t)y * w + x];
            if (fabs(r - test_valid_radius(&cam.distortion)) > 1e-3)
                ck_assert_uint_eq(s, r < test_valid_radius(&cam.distortion)
                                         ? CAMPROJ_POINT_OK
                                         : CAMPROJ_POINT_OUT_OF_DOMAIN);
            if (s != CAMPROJ_POINT_OK)
                ck_assert(isnan(row[2 * x]) && isnan(row[2 * x + 1]));
        }
        for (size_t p = 8 * (size_t)w; p < stride; p++)
            ck_assert_uint_eq(buf[y * stride + p], 0x77);
    }
    free(buf), free(st);
    camproj_context_destroy(ctx);
}
END_TEST

/* The map's row kernel (vectorised, src/cpu/cpu_map_rows.c) against the per-point path of
 * camproj_project_points on the same rays: a camera whose extrinsics are R^-1 and whose
 * world points are the new pixels' rays (the definition of the map, camproj/maps.h). Both
 * are double precision; the map is float, so they agree to float rounding, and the
 * statuses are identical. Covers every branch of the row kernel: no lens, Brown-Conrady
 * polynomial and rational, tilt, folding lenses, weak perspective, the inverted pinhole. */
static void rows_case(camproj_context *ctx, camproj_camera cam, const camproj_intrinsics *nk,
                      const camproj_mat3 *R, uint32_t w, uint32_t h, err_stats *e)
{
    size_t n = (size_t)w * h;
    float *map = malloc(2 * sizeof(float) * n);
    unsigned char *st = malloc(n), *pst = malloc(n);
    double *rays = malloc(3 * sizeof(double) * n), *px = malloc(2 * sizeof(double) * n);
    camproj_map_options opt = {R, nk, CAMPROJ_VIEW_PINHOLE};
    camproj_map_outputs out = {
        f32_view(map, w, h, 2, 8 * (size_t)w), {0}, {0}, {st, w, h, w, 1, CAMPROJ_PIXEL_U8}};
    CK_OK(camproj_undistort_map(ctx, &cam, &opt, &out, NULL));
    const camproj_intrinsics *k = nk ? nk : &cam.intrinsics;
    double sign = cam.image_plane == CAMPROJ_IMAGE_PLANE_INVERTED ? -1.0 : 1.0;
    double d = cam.model == CAMPROJ_CAMERA_WEAK_PERSPECTIVE ? cam.reference_depth : 1.0;
    for (size_t i = 0; i < n; i++) {
        double u = (double)(i % w), v = (double)(i / w);
        double ny = (v - k->cy) / k->fy, nx = (u - k->cx - k->skew * ny) / k->fx;
        rays[3 * i] = sign * nx * d, rays[3 * i + 1] = sign * ny * d, rays[3 * i + 2] = d;
    }
    camproj_camera ray_cam = cam;
    ray_cam.image_width = ray_cam.image_height = 0;
    ray_cam.extrinsics = camproj_extrinsics_identity();
    if (R)
        CK_OK(camproj_mat3_inverse(*R, &ray_cam.extrinsics.R));
    camproj_input_view in = camproj_input_packed(rays, n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs po = {camproj_output_packed(px, n, 2, CAMPROJ_SCALAR_FLOAT64),
                                     {0},
                                     camproj_output_packed(pst, n, 1, CAMPROJ_SCALAR_UINT8)};
    CK_OK(camproj_project_points(ctx, &ray_cam, &in, &po, NULL));
    for (size_t i = 0; i < n; i++) {
        ck_assert_uint_eq(st[i], pst[i]);
        if (st[i] != CAMPROJ_POINT_OK) {
            ck_assert(isnan(map[2 * i]) && isnan(map[2 * i + 1]));
            continue;
        }
        double du = fabs(map[2 * i] - px[2 * i]), dv = fabs(map[2 * i + 1] - px[2 * i + 1]);
        /* float rounding of the result, plus double rounding of two formulations */
        ck_assert(du <= TOL_MAP_ROW_KERNEL_REL * (1.0 + fabs(px[2 * i])) &&
                  dv <= TOL_MAP_ROW_KERNEL_REL * (1.0 + fabs(px[2 * i + 1])));
        err_add(e, hypot(du, dv) / (1.0 + hypot(px[2 * i], px[2 * i + 1])));
    }
    free(map), free(st), free(pst), free(rays), free(px);
}

START_TEST(row_kernel_matches_point_path)
{
    camproj_context *ctx = cpu_context(2);
    test_rng rng = {707};
    err_stats e = err_begin("map row kernel vs camproj_project_points (relative)");
    static const unsigned counts[5] = {4, 5, 8, 12, 14};
    camproj_mat3 R;
    CK_OK(camproj_rotation_from_rvec(rng_rvec(&rng, 0.1), &R));
    camproj_intrinsics nk = {300, 310, 2.5, 330, 250};
    for (int c = 0; c < 6; c++) {
        double coeffs[14] = {0};
        camproj_distortion_model model =
            c < 5 ? CAMPROJ_DISTORTION_BROWN_CONRADY : CAMPROJ_DISTORTION_KANNALA_BRANDT;
        if (c < 5)
            random_brown_conrady(&rng, counts[c], coeffs);
        else
            random_kannala_brandt(&rng, coeffs);
        camproj_distortion dist;
        CK_OK(camproj_distortion_init(model, coeffs, c < 5 ? counts[c] : 4, &dist));
        camproj_intrinsics k = {500, 505, 1.5, 320, 240};
        camproj_camera cam;
        CK_OK(camproj_camera_init_perspective(&k, NULL, &dist, 640, 480, &cam));
        for (int variant = 0; variant < 4; variant++)
            rows_case(ctx, cam, variant & 2 ? &nk : NULL, variant & 1 ? &R : NULL, 203, 97, &e);
        cam.image_plane = CAMPROJ_IMAGE_PLANE_INVERTED;
        rows_case(ctx, cam, &nk, &R, 61, 33, &e);
        camproj_camera weak;
        CK_OK(camproj_camera_init_weak_perspective(&cam, 3.0, &weak));
        rows_case(ctx, weak, &nk, &R, 61, 33, &e);
    }
    /* No lens; a folding lens seen through a wide new camera (OUT_OF_DOMAIN pixels). */
    camproj_intrinsics k = {500, 500, 0, 320, 240};
    camproj_camera plain;
    CK_OK(camproj_camera_init_perspective(&k, NULL, NULL, 640, 480, &plain));
    rows_case(ctx, plain, &nk, &R, 129, 7, &e);
    rows_case(ctx, plain, NULL, NULL, 129, 7, &e);
    camproj_intrinsics wide = {200, 200, 0, 320, 240};
    rows_case(ctx, special_camera(), &wide, NULL, 640, 480, &e);
    rows_case(ctx, special_camera(), &wide, &R, 640, 480, &e);
    ERR_CHECK(e, TOL_MAP_ROW_KERNEL_REL);
    camproj_context_destroy(ctx);
}
END_TEST

START_TEST(bad_input)
{
    camproj_context *ctx = cpu_context(1);
    camproj_camera cam = special_camera();
    float map[2 * 16], other[16];
    unsigned char st[16];
    camproj_map_outputs ok = {f32_view(map, 4, 4, 2, 32), {0}, {0}, {0}};
    CK_OK(camproj_undistort_map(ctx, &cam, NULL, &ok, NULL));
    CK_STATUS(camproj_undistort_map(NULL, &cam, NULL, &ok, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_undistort_map(ctx, NULL, NULL, &ok, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_undistort_map(ctx, &cam, NULL, NULL, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_map_outputs none = {{0}, {0}, {0}, {0}};
    CK_STATUS(camproj_undistort_map(ctx, &cam, NULL, &none, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_map_outputs zero = {f32_view(map, 0, 4, 2, 32), {0}, {0}, {0}};
    CK_STATUS(camproj_undistort_map(ctx, &cam, NULL, &zero, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_map_outputs channels = {f32_view(map, 4, 4, 1, 32), {0}, {0}, {0}};
    CK_STATUS(camproj_undistort_map(ctx, &cam, NULL, &channels, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_map_outputs narrow = {f32_view(map, 4, 4, 2, 31), {0}, {0}, {0}};
    CK_STATUS(camproj_undistort_map(ctx, &cam, NULL, &narrow, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_map_outputs type = ok;
    type.xy.type = CAMPROJ_PIXEL_U16;
    CK_STATUS(camproj_undistort_map(ctx, &cam, NULL, &type, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_map_outputs huge = {f32_view(map, 4, 0xffffffffu, 2, SIZE_MAX / 4), {0}, {0}, {0}};
    CK_STATUS(camproj_undistort_map(ctx, &cam, NULL, &huge, NULL), CAMPROJ_ERROR_SIZE_OVERFLOW);
    camproj_map_outputs sizes = {
        f32_view(map, 4, 4, 2, 32), {0}, {0}, {st, 4, 3, 4, 1, CAMPROJ_PIXEL_U8}};
    CK_STATUS(camproj_undistort_map(ctx, &cam, NULL, &sizes, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_map_outputs half = {{0}, f32_view(other, 4, 4, 1, 16), {0}, {0}};
    CK_STATUS(camproj_undistort_map(ctx, &cam, NULL, &half, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_map_outputs same = {
        {0}, f32_view(other, 4, 4, 1, 16), f32_view(other, 4, 4, 1, 16), {0}};
    CK_STATUS(camproj_undistort_map(ctx, &cam, NULL, &same, NULL), CAMPROJ_ERROR_BUFFER_OVERLAP);
    camproj_mat3 singular = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 0}}};
    camproj_map_options so = {&singular, NULL, CAMPROJ_VIEW_PINHOLE};
    CK_STATUS(camproj_undistort_map(ctx, &cam, &so, &ok, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_intrinsics badk = {0, 100, 0, 2, 2};
    camproj_map_options ko = {NULL, &badk, CAMPROJ_VIEW_PINHOLE};
    CK_STATUS(camproj_undistort_map(ctx, &cam, &ko, &ok, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_camera affine;
    CK_OK(camproj_camera_init_orthographic(100, 100, 2, 2, NULL, 4, 4, &affine));
    CK_STATUS(camproj_undistort_map(ctx, &affine, NULL, &ok, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_context_destroy(ctx);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("maps");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, maps_vs_opencv);
    tcase_add_test(tc, folding_lens_and_padded_rows);
    tcase_add_test(tc, row_kernel_matches_point_path);
    tcase_add_test(tc, bad_input);
    tcase_set_timeout(tc, 120);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
