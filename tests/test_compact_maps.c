/* Compact maps (undistorter.h, max_map_error) on the CPU: for every lens model and view,
 * the positions the undistorter reads (camproj_undistorter_get_map) against the exact
 * map at every pixel, the error reported against the one measured here, pixels without a
 * source identical; the frames against camproj_remap with those positions (bytes) and
 * against the exact undistorter on real photographs (one grey level); bad input. */
#include <stdbool.h>
#include <stdint.h>

#include "image_util.h"
#include "opencv_shim.h"
#include "wide_angle_lenses.h"

#ifndef CAMPROJ_SAMPLE_DATA
#define CAMPROJ_SAMPLE_DATA "/usr/share/doc/opencv-doc/examples/data"
#endif

/* left_intrinsics.yml of opencv-doc's data (as test_undistorter.c). */
static const double kLeftD[5] = {-2.6637260909660682e-01, -3.8588898922304653e-02,
                                 1.7831947042852964e-03, -2.8122100441115472e-04,
                                 2.3839153080878486e-01};

static camproj_camera left_camera(uint32_t w, uint32_t h)
{
    const double s = w / 640.0;
    camproj_intrinsics k = {535.91573396163199 * s, 535.91573396163199 * s, 0,
                            342.28315473308373 * s, 235.57082909788173 * s};
    camproj_distortion d;
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, kLeftD, 5, &d));
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&k, NULL, &d, w, h, &cam));
    return cam;
}

/* One camera and view under test. */
typedef struct compact_case {
    char name[96];
    camproj_camera camera;
    camproj_map_options map;
    camproj_intrinsics new_k;
    uint32_t width, height; /* output size */
} compact_case;

/* What one compact undistorter was measured at: the largest distance at every pixel. */
static double check_case(camproj_context *ctx, const compact_case *c, double max_error,
                         bool every_pixel)
{
    const uint32_t w = c->width, h = c->height;
    const size_t n = (size_t)w * h;
    float *exact = malloc(8 * n), *got = malloc(8 * n);
    camproj_map_outputs mo = {{exact, w, h, 8 * (size_t)w, 2, CAMPROJ_PIXEL_F32}, {0}, {0}, {0}};
    CK_OK(camproj_undistort_map(ctx, &c->camera, &c->map, &mo, NULL));
    camproj_undistorter_options o = camproj_undistorter_options_default();
    o.map = c->map;
    o.width = w, o.height = h;
    o.max_map_error = max_error;
    o.check_every_pixel = every_pixel;
    camproj_undistorter *u = NULL;
    CK_OK(camproj_undistorter_create(ctx, &c->camera, CAMPROJ_PIXEL_U8, 3, &o, &u));
    camproj_undistorter_info info;
    CK_OK(camproj_undistorter_get_info(u, &info));
    ck_assert_uint_ge(info.grid_spacing, 8);
    ck_assert_uint_le(info.grid_spacing, 64);
    ck_assert(info.map_error <= max_error);
    ck_assert(info.exact_share >= 0 && info.exact_share <= 1);
    /* The exact cells' positions, and the grid: per cell of at least 16 pixels a node of 8
     * bytes, a flag and an offset of 8 (under 2 bytes a pixel); the full map is 8. */
    ck_assert(info.map_bytes > 0 && (double)info.map_bytes <= 8.0 * (double)n * info.exact_share +
                                                                  2.0 * (double)n + 4096);
    if (every_pixel)
        ck_assert_uint_eq(info.checked_pixels, n);
    camproj_image_view gv = {got, w, h, 8 * (size_t)w, 2, CAMPROJ_PIXEL_F32};
    CK_OK(camproj_undistorter_get_map(u, &gv));
    double worst = 0;
    size_t none = 0;
    for (size_t i = 0; i < n; i++) {
        const bool want_none = isnan(exact[2 * i]), got_none = isnan(got[2 * i]);
        ck_assert_msg(want_none == got_none, "%s: pixel (%zu, %zu) is %s in the exact map", c->name,
                      i % w, i / w, want_none ? "without a source" : "mapped");
        ck_assert(isnan(exact[2 * i + 1]) == want_none && isnan(got[2 * i + 1]) == got_none);
        none += want_none;
        if (!want_none)
            worst = fmax(worst, hypot((double)got[2 * i] - exact[2 * i],
                                      (double)got[2 * i + 1] - exact[2 * i + 1]));
    }
    ck_assert_msg(worst <= max_error, "%s (%s): %.5f px at some pixel, %.5f px asked", c->name,
                  every_pixel ? "every pixel" : "edges and centres", worst, max_error);
    if (every_pixel) /* then the reported error is the measured one */
        ck_assert_msg(fabs(info.map_error - worst) <= 1e-9, "%s: reported %.6f, measured %.6f",
                      c->name, info.map_error, worst);

    /* The frames are camproj_remap's with those positions, byte for byte. */
    test_rng rng = {77};
    const uint32_t sw = c->camera.image_width, sh = c->camera.image_height;
    unsigned char *src = make_image(&rng, sw, sh, 3, CAMPROJ_PIXEL_U8);
    unsigned char *a = malloc(3 * n), *b = malloc(3 * n);
    camproj_image_view sv = view(src, sw, sh, 3, CAMPROJ_PIXEL_U8);
    camproj_image_view av = view(a, w, h, 3, CAMPROJ_PIXEL_U8),
                       bv = view(b, w, h, 3, CAMPROJ_PIXEL_U8);
    CK_OK(camproj_undistorter_run(u, &sv, &av));
    camproj_map_view mv = {gv, {0}, {0}};
    CK_OK(camproj_remap(ctx, &sv, &mv, &bv, NULL));
    ck_assert_msg(memcmp(a, b, 3 * n) == 0, "%s: the frame is not remap's with get_map's map",
                  c->name);
    fprintf(stderr,
            "  %-44s %s: spacing %2u, error %.5f px (asked %.3f), %5.2f%% exact, %zu none\n",
            c->name, every_pixel ? "every pixel" : "edges     ", info.grid_spacing, worst,
            max_error, 100 * info.exact_share, none);
    camproj_undistorter_destroy(u);
    free(src), free(a), free(b), free(exact), free(got);
    return worst;
}

static void run_case(camproj_context *ctx, compact_case *c)
{
    if (c->map.new_intrinsics)
        c->map.new_intrinsics = &c->new_k;
    for (int every = 0; every < 2; every++) {
        check_case(ctx, c, 0.01, every);
        check_case(ctx, c, 0.1, every);
    }
}

static compact_case pinhole_case(const char *name, camproj_camera cam)
{
    compact_case c;
    memset(&c, 0, sizeof c);
    snprintf(c.name, sizeof c.name, "%s", name);
    c.camera = cam;
    c.width = cam.image_width, c.height = cam.image_height;
    return c;
}

START_TEST(every_lens_and_view)
{
    camproj_context *ctx = cpu_context(2);
    /* Brown-Conrady: the photographs' lens at 640x480 (its domain ends inside the
     * image's corners once the view is widened), rectified and rescaled, at odd sizes. */
    compact_case c = pinhole_case("Brown-Conrady", left_camera(640, 480));
    run_case(ctx, &c);
    c = pinhole_case("Brown-Conrady, wide new K, rectified", left_camera(640, 480));
    c.new_k = c.camera.intrinsics;
    c.new_k.fx *= 0.25, c.new_k.fy *= 0.25;
    c.map.new_intrinsics = &c.new_k;
    camproj_mat3 R;
    CK_OK(camproj_view_rotation(0.05, -0.03, 0.02, &R));
    c.map.rectification = &R;
    c.width = 701, c.height = 467;
    run_case(ctx, &c);
    c = pinhole_case("Brown-Conrady 1x1", left_camera(1, 1));
    run_case(ctx, &c);
    c = pinhole_case("Brown-Conrady 67x5", left_camera(67, 5));
    run_case(ctx, &c);
    /* The rational and thin-prism terms, and Kannala-Brandt. */
    static const double rational[8] = {-0.3, 0.1, 1e-3, -5e-4, -0.02, 0.05, -0.01, 0.004};
    camproj_camera cam = left_camera(640, 480);
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, rational, 8, &cam.distortion));
    c = pinhole_case("Brown-Conrady rational", cam);
    run_case(ctx, &c);
    static const double kb[4] = {-0.02, 0.003, -0.001, 0.0002};
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, kb, 4, &cam.distortion));
    c = pinhole_case("Kannala-Brandt", cam);
    run_case(ctx, &c);
    /* Every wide-angle lens, in a pinhole view and a 330-degree equirectangular one,
     * both reaching past the lens's domain. */
    for (int l = 0; l < WIDE_LENSES; l++) {
        camproj_intrinsics k = {230, 232, 0, 319.5, 239.5};
        CK_OK(camproj_camera_init_perspective(&k, NULL, NULL, 640, 480, &cam));
        cam.distortion = lens_of(&wide_lenses[l]);
        c = pinhole_case(wide_lenses[l].name, cam);
        c.new_k = k;
        c.new_k.fx *= 0.3, c.new_k.fy *= 0.3;
        c.map.new_intrinsics = &c.new_k;
        c.width = 320, c.height = 240;
        run_case(ctx, &c);
        snprintf(c.name, sizeof c.name, "%.30s, equirect 330x160 deg", wide_lenses[l].name);
        CK_OK(camproj_view_intrinsics(CAMPROJ_VIEW_EQUIRECTANGULAR, 320, 240, 330 * M_PI / 180,
                                      160 * M_PI / 180, &c.new_k));
        c.map.projection = CAMPROJ_VIEW_EQUIRECTANGULAR;
        run_case(ctx, &c);
    }
    /* The other views. */
    static const camproj_view_projection views[2] = {CAMPROJ_VIEW_CYLINDRICAL,
                                                     CAMPROJ_VIEW_STEREOGRAPHIC};
    for (int v = 0; v < 2; v++) {
        camproj_intrinsics k = {230, 232, 0, 319.5, 239.5};
        CK_OK(camproj_camera_init_perspective(&k, NULL, NULL, 640, 480, &cam));
        cam.distortion = lens_of(&wide_lenses[8]);
        c = pinhole_case(v ? "Mei, stereographic" : "Mei, cylindrical", cam);
        CK_OK(camproj_view_intrinsics(views[v], 320, 240, 3.0, 2.0, &c.new_k));
        c.map.new_intrinsics = &c.new_k;
        c.map.projection = views[v];
        c.width = 320, c.height = 240;
        run_case(ctx, &c);
    }
    camproj_context_destroy(ctx);
}
END_TEST

/* On opencv-doc's chessboard photographs, a compact map of 0.01 px gives the exact map's
 * frames within one grey level, for 1, 3 and 4 channels. */
START_TEST(photographs_within_one_level)
{
    char path[512];
    snprintf(path, sizeof path, "%s/left%02d.jpg", CAMPROJ_SAMPLE_DATA, 1 + _i);
    int w = 0, h = 0;
    unsigned char *src3 = shim_imread(path, 3, &w, &h);
    if (src3 == NULL) {
        TEST_SAMPLE_MISSING("%s is missing (install opencv-doc)", path);
    }
    camproj_context *ctx = cpu_context(2);
    camproj_camera cam = left_camera((uint32_t)w, (uint32_t)h);
    const size_t n = (size_t)w * (size_t)h;
    unsigned char *src = malloc(4 * n), *exact = malloc(4 * n), *compact = malloc(4 * n);
    for (unsigned cn = 1; cn <= 4; cn++) {
        if (cn == 2)
            continue;
        for (size_t i = 0; i < n; i++) /* the photograph's channels, grey from the first */
            for (unsigned ch = 0; ch < cn; ch++)
                src[i * cn + ch] = src3[i * 3 + (ch < 3 ? ch : 0)];
        camproj_image_view sv = view(src, (uint32_t)w, (uint32_t)h, cn, CAMPROJ_PIXEL_U8);
        camproj_image_view ev = view(exact, (uint32_t)w, (uint32_t)h, cn, CAMPROJ_PIXEL_U8);
        camproj_image_view cv = view(compact, (uint32_t)w, (uint32_t)h, cn, CAMPROJ_PIXEL_U8);
        camproj_undistorter_options o = camproj_undistorter_options_default();
        camproj_undistorter *ue = NULL, *uc = NULL;
        CK_OK(camproj_undistorter_create(ctx, &cam, CAMPROJ_PIXEL_U8, cn, &o, &ue));
        o.max_map_error = 0.01;
        CK_OK(camproj_undistorter_create(ctx, &cam, CAMPROJ_PIXEL_U8, cn, &o, &uc));
        CK_OK(camproj_undistorter_run(ue, &sv, &ev));
        CK_OK(camproj_undistorter_run(uc, &sv, &cv));
        int worst = 0;
        size_t differ = 0;
        for (size_t i = 0; i < n * cn; i++) {
            const int d = abs((int)exact[i] - (int)compact[i]);
            worst = d > worst ? d : worst;
            differ += d != 0;
        }
        fprintf(stderr, "  %s, %u channel(s): max %d level(s), %.3f%% of values differ\n", path, cn,
                worst, 100.0 * (double)differ / (double)(n * cn));
        ck_assert_int_le(worst, 1);
        camproj_undistorter_destroy(ue);
        camproj_undistorter_destroy(uc);
    }
    free(src), free(src3), free(exact), free(compact);
    camproj_context_destroy(ctx);
}
END_TEST

START_TEST(bad_input)
{
    camproj_context *ctx = cpu_context(1);
    camproj_camera cam = left_camera(16, 12);
    camproj_undistorter_options o = camproj_undistorter_options_default();
    camproj_undistorter *u = (camproj_undistorter *)&cam; /* must become NULL */
    const double bad[4] = {-0.01, 1.5, NAN, INFINITY};
    for (int i = 0; i < 4; i++) {
        o.max_map_error = bad[i];
        CK_STATUS(camproj_undistorter_create(ctx, &cam, CAMPROJ_PIXEL_U8, 3, &o, &u),
                  CAMPROJ_ERROR_INVALID_ARGUMENT);
        ck_assert_ptr_null(u);
        ck_assert(strstr(camproj_last_error_message(), "max_map_error") != NULL);
    }
    o.max_map_error = 0.01;
    o.mode = CAMPROJ_UNDISTORTER_FUSED;
    CK_STATUS(camproj_undistorter_create(ctx, &cam, CAMPROJ_PIXEL_U8, 3, &o, &u),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert(strstr(camproj_last_error_message(), "FUSED") != NULL);
    o.mode = CAMPROJ_UNDISTORTER_MAP;
    CK_OK(camproj_undistorter_create(ctx, &cam, CAMPROJ_PIXEL_U8, 3, &o, &u));
    /* get_map: a view of another size or format writes nothing. */
    float map[2 * 16 * 12], before[2 * 16 * 12];
    for (size_t i = 0; i < sizeof map / sizeof map[0]; i++)
        map[i] = before[i] = (float)i;
    camproj_image_view small = {map, 15, 12, 8 * 15, 2, CAMPROJ_PIXEL_F32};
    camproj_image_view u8 = {map, 16, 12, 2 * 16, 2, CAMPROJ_PIXEL_U8};
    camproj_image_view one = {map, 16, 12, 4 * 16, 1, CAMPROJ_PIXEL_F32};
    CK_STATUS(camproj_undistorter_get_map(u, &small), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_undistorter_get_map(u, &u8), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_undistorter_get_map(u, &one), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_undistorter_get_map(u, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_undistorter_get_map(NULL, &small), CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert(memcmp(map, before, sizeof map) == 0);
    camproj_undistorter_info info;
    CK_STATUS(camproj_undistorter_get_info(u, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_undistorter_get_info(NULL, &info), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_undistorter_destroy(u);
    /* The exact map and FUSED report no grid. */
    o.max_map_error = 0;
    for (int mode = 0; mode < 2; mode++) {
        o.mode = (camproj_undistorter_mode)mode;
        CK_OK(camproj_undistorter_create(ctx, &cam, CAMPROJ_PIXEL_U8, 3, &o, &u));
        CK_OK(camproj_undistorter_get_info(u, &info));
        ck_assert_int_eq(info.mode, mode);
        ck_assert_uint_eq(info.grid_spacing, 0);
        ck_assert(info.map_error == 0 && info.exact_share == 0);
        ck_assert_uint_eq(info.map_bytes, mode ? 0 : 8 * 16 * 12);
        camproj_image_view full = {map, 16, 12, 8 * 16, 2, CAMPROJ_PIXEL_F32};
        CK_OK(camproj_undistorter_get_map(u, &full));
        float want[2 * 16 * 12];
        camproj_map_outputs mo = {full, {0}, {0}, {0}};
        mo.xy.data = want;
        CK_OK(camproj_undistort_map(ctx, &cam, NULL, &mo, NULL));
        ck_assert(memcmp(map, want, sizeof map) == 0);
        camproj_undistorter_destroy(u);
    }
    camproj_context_destroy(ctx);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("compact_maps");
    TCase *tc = tcase_create("compact_maps");
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, every_lens_and_view);
    tcase_add_loop_test(tc, photographs_within_one_level, 0, 3);
    tcase_add_test(tc, bad_input);
    suite_add_tcase(s, tc);
    return run_suite(s); /* a skipped photograph reports a skip (77) */
}
