/* Two API rules (docs/architecture.md, "API rules"). Options: for every options struct, a
 * zero-initialised struct, the struct from its _default() function and NULL give the same
 * result, byte for byte, and the same counts; each case runs the call three times on the
 * CPU backend and compares the outputs. Names: every enumeration's _name() and _parse()
 * are inverses. */
#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "camproj/camproj.h"
#include "image_util.h"
#include "test_util.h"

enum { W = 64, H = 48, N = 500 };

/* A Brown-Conrady camera of W x H, posed a little off the world origin. */
static camproj_camera options_camera(void)
{
    const camproj_intrinsics k = {60, 62, 0, 31.5, 24.5};
    static const double d[5] = {-0.12, 0.03, 0.001, -0.0005, 0.0};
    camproj_distortion dist;
    ck_assert_int_eq(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, d, 5, &dist),
                     CAMPROJ_OK);
    camproj_extrinsics e = camproj_extrinsics_identity();
    e.t = (camproj_vec3){0.05, -0.02, 0.1};
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&k, &e, &dist, W, H, &cam));
    return cam;
}

/* N world points in front of the camera, some outside its image. */
static void options_points(double *xyz)
{
    test_rng rng = {2718};
    for (int i = 0; i < N; i++) {
        xyz[3 * i] = rng_uniform(&rng, -1.2, 1.2);
        xyz[3 * i + 1] = rng_uniform(&rng, -0.9, 0.9);
        xyz[3 * i + 2] = rng_uniform(&rng, 1.0, 3.0);
    }
}

/* The three forms of one options struct, as pointers: zeroed, _default(), NULL. */
#define THREE_FORMS(type, default_fn)                                                              \
    type zeroed_, defaults_ = default_fn();                                                        \
    memset(&zeroed_, 0, sizeof zeroed_);                                                           \
    const type *const forms[3] = {&zeroed_, &defaults_, NULL}

static void same_bytes(const void *a, const void *b, size_t n, const char *what, int form)
{
    ck_assert_msg(memcmp(a, b, n) == 0, "%s: form %d differs from the zeroed struct", what, form);
}

static void same_counts(const camproj_point_counts *a, const camproj_point_counts *b,
                        const char *what, int form)
{
    same_bytes(a, b, sizeof *a, what, form);
}

START_TEST(context_options)
{
    THREE_FORMS(camproj_context_options, camproj_context_options_default);
    camproj_context_info first;
    memset(&first, 0, sizeof first);
    for (int f = 0; f < 3; f++) {
        camproj_context *ctx = NULL;
        CK_OK(camproj_context_create(forms[f], &ctx));
        camproj_context_info info;
        CK_OK(camproj_context_get_info(ctx, &info));
        if (f == 0)
            first = info;
        ck_assert_int_eq(info.backend, first.backend);
        ck_assert_uint_eq(info.num_threads, first.num_threads);
        ck_assert_int_eq(info.device_type, first.device_type);
        camproj_context_destroy(ctx);
    }
}
END_TEST

START_TEST(solver_and_undistort_options)
{
    camproj_context *ctx = cpu_context(2);
    camproj_camera cam = options_camera();
    double px[2 * N], depth[N];
    test_rng rng = {11};
    for (int i = 0; i < N; i++) {
        px[2 * i] = rng_uniform(&rng, -5, W + 5), px[2 * i + 1] = rng_uniform(&rng, -5, H + 5);
        depth[i] = rng_uniform(&rng, 0.5, 4);
    }
    camproj_input_view pv = camproj_input_packed(px, N, 2, CAMPROJ_SCALAR_FLOAT64);
    camproj_input_view dv = camproj_input_packed(depth, N, 1, CAMPROJ_SCALAR_FLOAT64);
    {
        THREE_FORMS(camproj_solver_options, camproj_solver_options_default);
        double out[3][3 * N];
        unsigned char st[3][N];
        camproj_point_counts counts[3];
        for (int f = 0; f < 3; f++) {
            camproj_unprojection_outputs o = {camproj_output_packed(out[f], N, 3, CAMPROJ_SCALAR_FLOAT64),
                                              camproj_output_packed(st[f], N, 1, CAMPROJ_SCALAR_UINT8)};
            CK_OK(camproj_unproject_pixels(ctx, &cam, &pv, &dv, forms[f], &o, &counts[f]));
            same_bytes(out[0], out[f], sizeof out[0], "unproject_pixels", f);
            same_bytes(st[0], st[f], sizeof st[0], "unproject_pixels statuses", f);
            same_counts(&counts[0], &counts[f], "unproject_pixels", f);
        }
    }
    {
        THREE_FORMS(camproj_undistort_options, camproj_undistort_options_default);
        double out[3][2 * N];
        camproj_point_counts counts[3];
        for (int f = 0; f < 3; f++) {
            camproj_undistort_outputs o = {camproj_output_packed(out[f], N, 2, CAMPROJ_SCALAR_FLOAT64),
                                           {0}};
            CK_OK(camproj_undistort_pixels(ctx, &cam, &pv, forms[f], &o, &counts[f]));
            same_bytes(out[0], out[f], sizeof out[0], "undistort_pixels", f);
            same_counts(&counts[0], &counts[f], "undistort_pixels", f);
        }
    }
    camproj_context_destroy(ctx);
}
END_TEST

START_TEST(map_remap_and_undistorter_options)
{
    camproj_context *ctx = cpu_context(2);
    camproj_camera cam = options_camera();
    float maps[3][W * H * 2];
    {
        THREE_FORMS(camproj_map_options, camproj_map_options_default);
        for (int f = 0; f < 3; f++) {
            camproj_map_outputs o = {{maps[f], W, H, W * 2 * sizeof(float), 2, CAMPROJ_PIXEL_F32},
                                     {0},
                                     {0},
                                     {0}};
            CK_OK(camproj_undistort_map(ctx, &cam, forms[f], &o, NULL));
            same_bytes(maps[0], maps[f], sizeof maps[0], "undistort_map", f);
        }
    }
    test_rng rng = {5};
    unsigned char *src = make_image(&rng, W, H, 3, CAMPROJ_PIXEL_U8);
    camproj_image_view sv = view(src, W, H, 3, CAMPROJ_PIXEL_U8);
    unsigned char out[3][W * H * 3];
    {
        THREE_FORMS(camproj_remap_options, camproj_remap_options_default);
        camproj_map_view mv = {{maps[0], W, H, W * 2 * sizeof(float), 2, CAMPROJ_PIXEL_F32},
                               {0},
                               {0}};
        for (int f = 0; f < 3; f++) {
            camproj_image_view dv = view(out[f], W, H, 3, CAMPROJ_PIXEL_U8);
            CK_OK(camproj_remap(ctx, &sv, &mv, &dv, forms[f]));
            same_bytes(out[0], out[f], sizeof out[0], "remap", f);
        }
    }
    {
        THREE_FORMS(camproj_undistorter_options, camproj_undistorter_options_default);
        for (int f = 0; f < 3; f++) {
            camproj_undistorter *u = NULL;
            CK_OK(camproj_undistorter_create(ctx, &cam, CAMPROJ_PIXEL_U8, 3, forms[f], &u));
            camproj_image_view dv = view(out[f], W, H, 3, CAMPROJ_PIXEL_U8);
            CK_OK(camproj_undistorter_run(u, &sv, &dv));
            camproj_undistorter_destroy(u);
            same_bytes(out[0], out[f], sizeof out[0], "undistorter", f);
        }
    }
    free(src);
    camproj_context_destroy(ctx);
}
END_TEST

START_TEST(depth_visibility_color_options)
{
    camproj_context *ctx = cpu_context(2);
    camproj_camera cam = options_camera();
    double xyz[3 * N];
    options_points(xyz);
    camproj_input_view in = camproj_input_packed(xyz, N, 3, CAMPROJ_SCALAR_FLOAT64);
    float depth[3][W * H];
    {
        THREE_FORMS(camproj_depth_options, camproj_depth_options_default);
        camproj_point_counts counts[3];
        for (int f = 0; f < 3; f++) {
            camproj_depth_outputs o;
            memset(&o, 0, sizeof o);
            o.depth = (camproj_image_view){depth[f], W, H, W * sizeof(float), 1, CAMPROJ_PIXEL_F32};
            CK_OK(camproj_render_depth(ctx, &cam, &in, forms[f], &o, &counts[f]));
            same_bytes(depth[0], depth[f], sizeof depth[0], "render_depth", f);
            same_counts(&counts[0], &counts[f], "render_depth", f);
        }
    }
    {
        THREE_FORMS(camproj_visibility_options, camproj_visibility_options_default);
        unsigned char st[3][N];
        camproj_point_counts counts[3];
        for (int f = 0; f < 3; f++) {
            camproj_output_view sv = camproj_output_packed(st[f], N, 1, CAMPROJ_SCALAR_UINT8);
            CK_OK(camproj_point_visibility(ctx, &cam, &in, NULL, forms[f], &sv, &counts[f]));
            same_bytes(st[0], st[f], sizeof st[0], "point_visibility", f);
            same_counts(&counts[0], &counts[f], "point_visibility", f);
        }
    }
    {
        THREE_FORMS(camproj_color_options, camproj_color_options_default);
        test_rng rng = {9};
        unsigned char *photo = make_image(&rng, W, H, 3, CAMPROJ_PIXEL_U8);
        camproj_image_view pv = view(photo, W, H, 3, CAMPROJ_PIXEL_U8);
        unsigned char values[3][3 * N], st[3][N];
        camproj_point_counts counts[3];
        for (int f = 0; f < 3; f++) {
            camproj_color_outputs o = {values[f], N, 3,
                                       camproj_output_packed(st[f], N, 1, CAMPROJ_SCALAR_UINT8)};
            CK_OK(camproj_sample_colors(ctx, &cam, &in, &pv, forms[f], &o, &counts[f]));
            same_bytes(values[0], values[f], sizeof values[0], "sample_colors", f);
            same_bytes(st[0], st[f], sizeof st[0], "sample_colors statuses", f);
            same_counts(&counts[0], &counts[f], "sample_colors", f);
        }
        free(photo);
    }
    {
        THREE_FORMS(camproj_color_accumulator_options, camproj_color_accumulator_options_default);
        test_rng rng = {9};
        unsigned char *photo = make_image(&rng, W, H, 3, CAMPROJ_PIXEL_U8);
        camproj_image_view pv = view(photo, W, H, 3, CAMPROJ_PIXEL_U8);
        unsigned char values[3][3 * N], st[3][N];
        camproj_point_counts counts[3];
        uint32_t chosen[3][N];
        for (int f = 0; f < 3; f++) {
            camproj_color_accumulator *acc = NULL;
            CK_OK(camproj_color_accumulator_create(ctx, &in, CAMPROJ_PIXEL_U8, 3, forms[f], &acc));
            CK_OK(camproj_color_accumulator_add_view(acc, 4, &cam, &pv, NULL));
            camproj_color_accumulator_outputs o;
            memset(&o, 0, sizeof o);
            o.values = values[f], o.count = N, o.stride = 3, o.views = chosen[f];
            o.status = camproj_output_packed(st[f], N, 1, CAMPROJ_SCALAR_UINT8);
            CK_OK(camproj_color_accumulator_get_result(acc, &o, &counts[f]));
            camproj_color_accumulator_destroy(acc);
            same_bytes(values[0], values[f], sizeof values[0], "color_accumulator", f);
            same_bytes(chosen[0], chosen[f], sizeof chosen[0], "color_accumulator views", f);
            same_bytes(st[0], st[f], sizeof st[0], "color_accumulator statuses", f);
            same_counts(&counts[0], &counts[f], "color_accumulator", f);
        }
        free(photo);
    }
    camproj_context_destroy(ctx);
}
END_TEST

START_TEST(rays_and_cloud_options)
{
    camproj_context *ctx = cpu_context(2);
    camproj_camera cam = options_camera();
    float depth[W * H];
    test_rng rng = {77};
    for (int i = 0; i < W * H; i++)
        depth[i] = i % 13 == 0 ? 0.0f : (float)rng_uniform(&rng, 0.5, 5.0);
    camproj_image_view dv = {depth, W, H, W * sizeof(float), 1, CAMPROJ_PIXEL_F32};
    double points[3][3 * W * H];
    camproj_depth_rays *rays[3] = {NULL, NULL, NULL};
    {
        THREE_FORMS(camproj_depth_rays_options, camproj_depth_rays_options_default);
        for (int f = 0; f < 3; f++)
            CK_OK(camproj_depth_rays_create(ctx, &cam, forms[f], &rays[f]));
    }
    THREE_FORMS(camproj_cloud_options, camproj_cloud_options_default);
    camproj_point_counts counts[3];
    for (int f = 0; f < 3; f++) {
        camproj_cloud_outputs o;
        memset(&o, 0, sizeof o);
        o.points = camproj_output_packed(points[f], W * H, 3, CAMPROJ_SCALAR_FLOAT64);
        /* The rays of each form, read with each form of the cloud's options. */
        CK_OK(camproj_depth_to_points(ctx, rays[f], &dv, NULL, forms[f], &o, &counts[f]));
        same_bytes(points[0], points[f], sizeof points[0], "depth_to_points", f);
        same_counts(&counts[0], &counts[f], "depth_to_points", f);
    }
    for (int f = 0; f < 3; f++)
        camproj_depth_rays_destroy(rays[f]);
    camproj_context_destroy(ctx);
}
END_TEST

START_TEST(new_camera_and_stereo_options)
{
    camproj_camera cam = options_camera();
    camproj_distortion kb;
    static const double k[4] = {-0.02, 0.003, -0.001, 0.0002};
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, k, 4, &kb));
    camproj_camera fisheye = cam;
    fisheye.distortion = kb;
    {
        THREE_FORMS(camproj_balance_options, camproj_balance_options_default);
        camproj_intrinsics out[3];
        for (int f = 0; f < 3; f++) {
            CK_OK(camproj_new_intrinsics_balance(&fisheye, forms[f], &out[f]));
            same_bytes(&out[0], &out[f], sizeof out[0], "new_intrinsics_balance", f);
        }
    }
    {
        THREE_FORMS(camproj_stereo_options, camproj_stereo_options_default);
        camproj_camera second = cam;
        camproj_extrinsics relative = camproj_extrinsics_identity();
        relative.t = (camproj_vec3){-0.12, 0.001, 0.002};
        camproj_stereo_rectification r[3];
        for (int f = 0; f < 3; f++) {
            CK_OK(camproj_stereo_rectify(&cam, &second, &relative, forms[f], &r[f]));
            same_bytes(&r[0], &r[f], sizeof r[0], "stereo_rectify", f);
        }
        /* The default is OpenCV's: zero disparity, so both principal points agree. */
        ck_assert(r[0].P1.m[0][2] == r[0].P2.m[0][2]);
    }
}
END_TEST

/* The other API rule of this suite: every enumeration's name parses back to its value, an
 * unknown value is "unknown", and a name of no value is refused, leaving *out alone. */
#define NAMES_ROUND_TRIP(type, prefix, first)                                                     \
    do {                                                                                           \
        int n_ = 0;                                                                                \
        for (int v = (first); strcmp(camproj_##prefix##_name((type)v), "unknown") != 0; v++) {    \
            type back = (type)-1;                                                                  \
            ck_assert_msg(camproj_##prefix##_parse(camproj_##prefix##_name((type)v), &back),       \
                          #prefix " %d", v);                                                       \
            ck_assert_int_eq((int)back, v);                                                        \
            n_++;                                                                                  \
        }                                                                                          \
        ck_assert_int_gt(n_, 1);                                                                   \
        type kept = (type)(first);                                                                 \
        ck_assert(!camproj_##prefix##_parse("no such name", &kept));                              \
        ck_assert(!camproj_##prefix##_parse(NULL, &kept));                                        \
        ck_assert_int_eq((int)kept, (first));                                                      \
        ck_assert_str_eq(camproj_##prefix##_name((type)999), "unknown");                           \
    } while (0)

START_TEST(names_round_trip)
{
    NAMES_ROUND_TRIP(camproj_backend, backend, 0);
    NAMES_ROUND_TRIP(camproj_device_type, device_type, 0);
    NAMES_ROUND_TRIP(camproj_interpolation, interpolation, 0);
    NAMES_ROUND_TRIP(camproj_border, border, 0);
    NAMES_ROUND_TRIP(camproj_view_projection, view_projection, 0);
    NAMES_ROUND_TRIP(camproj_depth_measure, depth_measure, 0);
    NAMES_ROUND_TRIP(camproj_undistorter_mode, undistorter_mode, 0);
    NAMES_ROUND_TRIP(camproj_camera_model, camera_model, 0);
    NAMES_ROUND_TRIP(camproj_view_choice, view_choice, 0);
    NAMES_ROUND_TRIP(camproj_distortion_model, distortion_model, 0);
    NAMES_ROUND_TRIP(camproj_calibration_format, calibration_format, 0);
    NAMES_ROUND_TRIP(camproj_rig_format, rig_format, 0);
    /* Every lens has its name in the list, and the list's count is the coefficients'. */
    ck_assert_uint_eq(camproj_distortion_model_count(CAMPROJ_DISTORTION_MEI), 5);
    ck_assert_str_eq(camproj_distortion_model_name(CAMPROJ_DISTORTION_THIN_PRISM_FISHEYE),
                     "thin_prism_fisheye");
}
END_TEST

int main(void)
{
    Suite *s = suite_create("options");
    TCase *tc = tcase_create("zeroed == default == NULL");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, context_options);
    tcase_add_test(tc, solver_and_undistort_options);
    tcase_add_test(tc, map_remap_and_undistorter_options);
    tcase_add_test(tc, depth_visibility_color_options);
    tcase_add_test(tc, rays_and_cloud_options);
    tcase_add_test(tc, new_camera_and_stereo_options);
    suite_add_tcase(s, tc);
    TCase *names = tcase_create("names");
    tcase_add_test(names, names_round_trip);
    suite_add_tcase(s, names);
    return run_suite(s);
}
