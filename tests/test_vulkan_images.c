/* Remap and undistorters on the Vulkan backend against the CPU backend: every format,
 * interpolation and border, both sources (buffer and sampled image), tiling on small
 * images with a test-only cap, frames from several threads, and sources over 128 MiB
 * (plain build only: under the sanitizers their host loops take minutes, and
 * tiling_on_small_images reaches the same code). */
#include <float.h>

#include "vk_test_util.h"

/* ---- images: remap and undistorters against the CPU backend ---- */

/* Integer pixels: GPU and CPU both use exact float weights but sum in a different order,
 * so a result may round to the neighbouring level; float pixels agree to float rounding
 * of a 16-tap sum (relative to the image's largest magnitude). */
static void compare_images_within(const char *what, const void *gpu, const void *cpu, size_t n,
                                  camproj_pixel_type t, double tol)
{
    double worst = 0, scale = t == CAMPROJ_PIXEL_F32 ? type_max(t) : 1.0;
    for (size_t i = 0; i < n; i++) {
        double d = fabs(get_px(gpu, t, i) - get_px(cpu, t, i)) / scale;
        if (d > worst && getenv("CAMPROJ_TEST_VERBOSE"))
            fprintf(stderr, "  %s: element %zu: %g vs %g\n", what, i, get_px(gpu, t, i),
                    get_px(cpu, t, i));
        worst = d > worst ? d : worst;
    }
    ck_assert_msg(worst <= tol, "%s: GPU and CPU differ by %g (bound %g)", what, worst, tol);
}

static void compare_images(const char *what, const void *gpu, const void *cpu, size_t n,
                           camproj_pixel_type t)
{
    compare_images_within(what, gpu, cpu, n, t,
                          t == CAMPROJ_PIXEL_F32 ? TOL_GPU_REMAP_FLOAT_RELATIVE
                                                 : TOL_GPU_REMAP_LEVELS);
}

static void gpu_remap_case(camproj_context *gpu, camproj_context *cpu, test_rng *rng,
                           camproj_pixel_type t, unsigned cn, int interp, int border, bool planar,
                           uint32_t sw, uint32_t sh, uint32_t dw, uint32_t dh)
{
    void *src = make_image(rng, sw, sh, cn, t);
    float *map = make_map(rng, dw, dh, sw, sh);
    size_t n = (size_t)dw * dh;
    /* Arbitrary positions (not on OpenCV's grid), and some pixels without a source. */
    for (size_t i = 0; i < 2 * n; i++) {
        map[i] += (float)rng_uniform(rng, 0, 1.0 / 32);
        if (rng_next(rng) % 41 == 0)
            map[i] = NAN;
    }
    float *mx = malloc(sizeof(float) * n), *my = malloc(sizeof(float) * n);
    for (size_t i = 0; i < n; i++)
        mx[i] = map[2 * i], my[i] = map[2 * i + 1];
    size_t dn = n * cn, bytes = dn * scalar_size(t);
    void *g = malloc(bytes), *c = malloc(bytes);
    for (size_t i = 0; i < dn; i++)
        set_px(g, t, i, floor(rng_uniform(rng, 0, type_max(t))));
    memcpy(c, g, bytes);
    camproj_remap_options o = camproj_remap_options_default();
    o.interpolation = interp_of_cv(interp);
    o.border = (camproj_border)border;
    for (int k = 0; k < 4; k++)
        o.border_value[k] = floor(type_max(t) * (0.1 + 0.2 * k));
    camproj_image_view sv = view(src, sw, sh, cn, t);
    camproj_image_view gv = view(g, dw, dh, cn, t), cv = view(c, dw, dh, cn, t);
    camproj_map_view mv = {{map, dw, dh, 8 * (size_t)dw, 2, CAMPROJ_PIXEL_F32}, {0}, {0}};
    if (planar) {
        mv.xy.data = NULL;
        mv.x = (camproj_image_view){mx, dw, dh, 4 * (size_t)dw, 1, CAMPROJ_PIXEL_F32};
        mv.y = (camproj_image_view){my, dw, dh, 4 * (size_t)dw, 1, CAMPROJ_PIXEL_F32};
    }
    CK_OK(camproj_remap(gpu, &sv, &mv, &gv, &o));
    CK_OK(camproj_remap(cpu, &sv, &mv, &cv, &o));
    char what[96];
    snprintf(what, sizeof what, "remap type %d, %u channels, interpolation %d, border %d, %s",
             (int)t, cn, interp, border, planar ? "planar" : "interleaved");
    compare_images(what, g, c, dn, t);
    free(src), free(map), free(mx), free(my), free(g), free(c);
}

/* An odd frame: 1921 x 1081 in the plain build; under the sanitizers, whose CPU reference is
 * 3-5x slower, 321 x 181, which breaks the same pixel groups and workgroup rows. */
#ifdef CAMPROJ_TEST_SANITIZED
enum { ODD_W = 321, ODD_H = 181 };
#else
enum { ODD_W = 1921, ODD_H = 1081 };
#endif

START_TEST(remap_matches_cpu)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {4242};
    static const camproj_pixel_type types[3] = {CAMPROJ_PIXEL_U8, CAMPROJ_PIXEL_U16,
                                                CAMPROJ_PIXEL_F32};
    static const unsigned channels[3] = {1, 3, 4};
    for (int ti = 0; ti < 3; ti++)
        for (int ci = 0; ci < 3; ci++)
            for (int interp = 0; interp < 3; interp++)
                for (int border = 0; border < 3; border++)
                    gpu_remap_case(gpu, cpu, &rng, types[ti], channels[ci], interp, border,
                                   (ti + ci + interp + border) % 2 == 1, 37, 23, 29, 31);
    /* Sizes that break the pixel groups and the rows of a workgroup. */
    gpu_remap_case(gpu, cpu, &rng, CAMPROJ_PIXEL_U8, 1, 1, 0, false, 1, 1, 1, 1);
    gpu_remap_case(gpu, cpu, &rng, CAMPROJ_PIXEL_U8, 3, 2, 2, true, 3, 7, 7, 3);
    gpu_remap_case(gpu, cpu, &rng, CAMPROJ_PIXEL_U16, 3, 1, 1, false, 5, 5, 3, 7);
    gpu_remap_case(gpu, cpu, &rng, CAMPROJ_PIXEL_U8, 3, 1, 0, false, ODD_W, ODD_H, ODD_W, ODD_H);
    gpu_remap_case(gpu, cpu, &rng, CAMPROJ_PIXEL_U8, 1, 2, 2, true, ODD_H, ODD_W, ODD_H, ODD_W);
    /* Bad input is refused on this backend as on the CPU (one validation for both), with
     * nothing written. */
    uint8_t src[4 * 4], dst[4 * 4];
    float map[4 * 4 * 2];
    memset(dst, 0x5A, sizeof dst), memset(map, 0, sizeof map);
    camproj_image_view sv = view(src, 4, 4, 1, CAMPROJ_PIXEL_U8);
    camproj_image_view dv = view(dst, 4, 3, 1, CAMPROJ_PIXEL_U8); /* the map is 4 x 4 */
    camproj_map_view mv = {{map, 4, 4, 32, 2, CAMPROJ_PIXEL_F32}, {0}, {0}};
    ck_assert_int_eq(camproj_remap(gpu, &sv, &mv, &dv, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    dv.height = 4;
    camproj_image_view overlap = view(dst + 1, 4, 4, 1, CAMPROJ_PIXEL_U8);
    ck_assert_int_eq(camproj_remap(gpu, &overlap, &mv, &dv, NULL), CAMPROJ_ERROR_BUFFER_OVERLAP);
    for (size_t i = 0; i < sizeof dst; i++)
        ck_assert_uint_eq(dst[i], 0x5A);
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

static camproj_camera undistort_camera(int kind, uint32_t w, uint32_t h);
static void gpu_undistorter_case(camproj_context *gpu, camproj_context *cpu, test_rng *rng,
                                 const camproj_camera *cam, const undistorter_case *p);

/* Both sources for every format (remap.comp and remap_image.comp; by default 4-channel
 * pixels take the image and the others the buffer, docs/architecture.md "Remap on Vulkan"): the
 * other source here, forced, gives the same results. */
START_TEST(remap_other_source_matches_cpu)
{
    setenv("CAMPROJ_VULKAN_REMAP", _i == 0 ? "image" : "buffer", 1);
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {4343};
    static const camproj_pixel_type types[3] = {CAMPROJ_PIXEL_U8, CAMPROJ_PIXEL_U16,
                                                CAMPROJ_PIXEL_F32};
    static const unsigned channels[3] = {1, 3, 4};
    for (int ti = 0; ti < 3; ti++)
        for (int ci = 0; ci < 3; ci++)
            for (int interp = 0; interp < 3; interp++)
                gpu_remap_case(gpu, cpu, &rng, types[ti], channels[ci], interp,
                               (ti + ci + interp) % 3, interp == 1, 37, 23, 29, 31);
    gpu_remap_case(gpu, cpu, &rng, CAMPROJ_PIXEL_U8, 3, 1, 0, false, ODD_W, ODD_H, ODD_W, ODD_H);
    camproj_camera cam = undistort_camera(0, 640, 480);
    undistorter_case p = undistorter_case_default();
    gpu_undistorter_case(gpu, cpu, &rng, &cam, &p);
    p.o.mode = CAMPROJ_UNDISTORTER_FUSED;
    gpu_undistorter_case(gpu, cpu, &rng, &cam, &p);
    unsetenv("CAMPROJ_VULKAN_REMAP");
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

/* The tiling of remap and undistorters on small images: a test-only cap of 64 KiB per
 * binding (CAMPROJ_TEST_VULKAN_TILE_BYTES) splits a 301 x 207 x 4 source into many tiles,
 * for both sources, every border and both undistorter modes. */
START_TEST(tiling_on_small_images)
{
    setenv("CAMPROJ_TEST_VULKAN_TILE_BYTES", "65536", 1);
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {8181};
    const uint32_t sw = 301, sh = 207, dw = 253, dh = 171;
    for (int source = 0; source < 2; source++) {
        setenv("CAMPROJ_VULKAN_REMAP", source ? "image" : "buffer", 1);
        for (int border = 0; border < 3; border++) {
            uint8_t *src = make_image(&rng, sw, sh, 4, CAMPROJ_PIXEL_U8);
            float *map = malloc(8 * (size_t)dw * dh);
            for (uint32_t y = 0; y < dh; y++)
                for (uint32_t x = 0; x < dw; x++) { /* a smooth warp past the edges */
                    size_t i = (size_t)y * dw + x;
                    map[2 * i] = 1.21f * (float)x - 4.0f + 0.03f * (float)y;
                    map[2 * i + 1] = 1.25f * (float)y - 3.0f - 0.02f * (float)x;
                }
            size_t bytes = (size_t)dw * dh * 4;
            uint8_t *g = malloc(bytes), *c = malloc(bytes);
            memset(g, 9, bytes), memset(c, 9, bytes);
            camproj_image_view sv = view(src, sw, sh, 4, CAMPROJ_PIXEL_U8);
            camproj_image_view gv = view(g, dw, dh, 4, CAMPROJ_PIXEL_U8);
            camproj_image_view cv = view(c, dw, dh, 4, CAMPROJ_PIXEL_U8);
            camproj_map_view mv = {{map, dw, dh, 8 * (size_t)dw, 2, CAMPROJ_PIXEL_F32}, {0}, {0}};
            camproj_remap_options o = camproj_remap_options_default();
            o.border = (camproj_border)border;
            o.interpolation = (camproj_interpolation)(border % 3);
            CK_OK(camproj_remap(gpu, &sv, &mv, &gv, &o));
            CK_OK(camproj_remap(cpu, &sv, &mv, &cv, &o));
            compare_images("remap in small tiles", g, c, bytes, CAMPROJ_PIXEL_U8);
            free(src), free(map), free(g), free(c);
        }
        camproj_camera cam = undistort_camera(0, 640, 480);
        camproj_intrinsics nk = cam.intrinsics;
        nk.fx /= 2, nk.fy /= 2, nk.cx /= 2, nk.cy /= 2;
        for (int mode = 0; mode < 2; mode++) {
            undistorter_case p = undistorter_case_default();
            p.o.mode = (camproj_undistorter_mode)mode;
            p.channels = 4;
            p.o.map.new_intrinsics = &nk;
            p.o.width = 320, p.o.height = 240;
            gpu_undistorter_case(gpu, cpu, &rng, &cam, &p);
        }
    }
    unsetenv("CAMPROJ_VULKAN_REMAP");
    unsetenv("CAMPROJ_TEST_VULKAN_TILE_BYTES");
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

/* One undistorter, run from four threads at once on each backend: an undistorter is
 * never modified after creation (camproj/undistorter.h), so every frame is the same. */
typedef struct frame_worker {
    const camproj_undistorter *u;
    camproj_image_view src;
    const uint8_t *want;
    size_t bytes;
    int ok;
} frame_worker;

static void *undistort_frames(void *arg)
{
    frame_worker *w = arg;
    uint8_t *out = malloc(w->bytes);
    camproj_image_view dv =
        view(out, w->src.width, w->src.height, w->src.channels, CAMPROJ_PIXEL_U8);
    w->ok = 1;
    for (int rep = 0; rep < 3 && w->ok; rep++) {
        memset(out, 0, w->bytes);
        w->ok = camproj_undistorter_run(w->u, &w->src, &dv) == CAMPROJ_OK &&
                memcmp(out, w->want, w->bytes) == 0;
    }
    free(out);
    return NULL;
}

START_TEST(undistorter_from_several_threads)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {9191};
    camproj_camera cam = undistort_camera(0, 320, 240);
    uint8_t *src = make_image(&rng, 320, 240, 3, CAMPROJ_PIXEL_U8);
    size_t bytes = 320 * 240 * 3;
    uint8_t *want = malloc(bytes);
    camproj_image_view sv = view(src, 320, 240, 3, CAMPROJ_PIXEL_U8);
    camproj_image_view wv = view(want, 320, 240, 3, CAMPROJ_PIXEL_U8);
    camproj_context *ctxs[2] = {gpu, cpu};
    for (int c = 0; c < 2; c++)
        for (int mode = 0; mode < 2; mode++) {
            undistorter_case p = undistorter_case_default();
            p.o.mode = (camproj_undistorter_mode)mode;
            camproj_undistorter *u = NULL;
            CK_OK(camproj_undistorter_create(ctxs[c], &cam, p.type, p.channels, &p.o, &u));
            CK_OK(camproj_undistorter_run(u, &sv, &wv)); /* the single-threaded answer */
            enum { T = 4 };
            frame_worker w[T];
            pthread_t th[T];
            for (int t = 0; t < T; t++) {
                w[t] = (frame_worker){u, sv, want, bytes, 0};
                ck_assert_int_eq(pthread_create(&th[t], NULL, undistort_frames, &w[t]), 0);
            }
            for (int t = 0; t < T; t++)
                pthread_join(th[t], NULL);
            for (int t = 0; t < T; t++)
                ck_assert_msg(w[t].ok, "backend %d, mode %d, thread %d: a different frame", c, mode,
                              t);
            camproj_undistorter_destroy(u);
        }
    free(src), free(want);
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

#ifndef CAMPROJ_TEST_SANITIZED /* plain build only (see the file comment) */
/* A 146 MB source, more than lavapipe's 128 MiB binding: the plan splits the destination
 * into bands whose source rows fit. A smooth map (a 4x reduction with a twist), as an
 * undistortion map is. */
START_TEST(remap_source_larger_than_128_mib)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {5151};
    const uint32_t sw = 6100, sh = 6000, dw = 1525, dh = 1500;
    uint8_t *src = make_image(&rng, sw, sh, 4, CAMPROJ_PIXEL_U8);
    float *map = malloc(8 * (size_t)dw * dh);
    for (uint32_t y = 0; y < dh; y++)
        for (uint32_t x = 0; x < dw; x++) {
            size_t i = (size_t)y * dw + x;
            map[2 * i] = 4.0f * (float)x + 1.3f + 0.002f * (float)y;
            map[2 * i + 1] = 4.0f * (float)y + 1.7f - 0.001f * (float)x;
        }
    size_t bytes = (size_t)dw * dh * 4;
    uint8_t *g = malloc(bytes), *c = malloc(bytes);
    camproj_image_view sv = view(src, sw, sh, 4, CAMPROJ_PIXEL_U8);
    camproj_image_view gv = view(g, dw, dh, 4, CAMPROJ_PIXEL_U8);
    camproj_image_view cv = view(c, dw, dh, 4, CAMPROJ_PIXEL_U8);
    camproj_map_view mv = {{map, dw, dh, 8 * (size_t)dw, 2, CAMPROJ_PIXEL_F32}, {0}, {0}};
    for (int interp = 1; interp <= 2; interp++) {
        camproj_remap_options o = camproj_remap_options_default();
        o.interpolation = interp_of_cv(interp);
        CK_OK(camproj_remap(gpu, &sv, &mv, &gv, &o));
        CK_OK(camproj_remap(cpu, &sv, &mv, &cv, &o));
        compare_images("remap of a 146 MB source", g, c, bytes, CAMPROJ_PIXEL_U8);
    }
    free(src), free(map), free(g), free(c);
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST
#endif

static camproj_camera undistort_camera(int kind, uint32_t w, uint32_t h)
{
    double s = w / 640.0;
    camproj_intrinsics k = {540 * s, 535 * s, 0.5, 322 * s, h / 2.0 + 3};
    static const double bc[14] = {-0.27, -0.04, 0.0018,  -0.0003, 0.24,   0.01, 0.02,
                                  0.003, 0.001, -0.0005, 0.0007,  0.0002, 0.01, -0.02};
    static const double kb[4] = {-0.02, 0.003, -0.001, 0.0002};
    camproj_distortion d;
    if (kind == 0)
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, bc, 5, &d));
    else if (kind == 1)
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, bc, 14, &d));
    else
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, kb, 4, &d));
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&k, NULL, &d, w, h, &cam));
    return cam;
}

/* Nearest neighbour has a jump at every half pixel: where the CPU's position is within
 * the GPU's float error (TOL_GPU_MAP_PX) of a tie, the two may rightly pick neighbouring
 * pixels. Those pixels are made equal before the comparison. */
static void mask_nearest_ties(camproj_context *cpu, const camproj_camera *cam,
                              const undistorter_case *p, void *g, const void *c)
{
    uint32_t dw = p->o.width ? p->o.width : cam->image_width;
    uint32_t dh = p->o.height ? p->o.height : cam->image_height;
    float *m = malloc(8 * (size_t)dw * dh);
    camproj_map_outputs mo = {{m, dw, dh, 8 * (size_t)dw, 2, CAMPROJ_PIXEL_F32}, {0}, {0}, {0}};
    CK_OK(camproj_undistort_map(cpu, cam, &p->o.map, &mo, NULL));
    size_t masked = 0;
    for (size_t i = 0; i < (size_t)dw * dh; i++) {
        bool tie = false;
        for (size_t k = 0; k < 2; k++) {
            double f = m[2 * i + k] - floor(m[2 * i + k]);
            tie = tie || fabs(f - 0.5) < TOL_GPU_MAP_PX;
        }
        if (!tie)
            continue;
        size_t px = p->channels * scalar_size(p->type);
        memcpy((unsigned char *)g + i * px, (const unsigned char *)c + i * px, px);
        masked++;
    }
    ck_assert(masked < (size_t)dw * dh / 20);
    free(m);
}

/* Undistorters on the GPU against the CPU: the kept map (device memory, also through a
 * staging upload) and the fused kernel, which computes positions in float32. */
static void gpu_undistorter_case(camproj_context *gpu, camproj_context *cpu, test_rng *rng,
                                 const camproj_camera *cam, const undistorter_case *p)
{
    uint32_t sw = cam->image_width, sh = cam->image_height;
    uint32_t dw = p->o.width ? p->o.width : sw, dh = p->o.height ? p->o.height : sh;
    void *src = make_image(rng, sw, sh, p->channels, p->type);
    size_t dn = (size_t)dw * dh * p->channels, bytes = dn * scalar_size(p->type);
    void *g = calloc(1, bytes), *c = calloc(1, bytes);
    camproj_image_view sv = view(src, sw, sh, p->channels, p->type);
    camproj_image_view gv = view(g, dw, dh, p->channels, p->type);
    camproj_image_view cv = view(c, dw, dh, p->channels, p->type);
    camproj_undistorter *ug = NULL, *uc = NULL;
    CK_OK(camproj_undistorter_create(gpu, cam, p->type, p->channels, &p->o, &ug));
    CK_OK(camproj_undistorter_create(cpu, cam, p->type, p->channels, &p->o, &uc));
    for (int frame = 0; frame < 2; frame++) { /* nothing is rebuilt or lost between frames */
        CK_OK(camproj_undistorter_run(ug, &sv, &gv));
        CK_OK(camproj_undistorter_run(uc, &sv, &cv));
        if (p->o.remap.interpolation == CAMPROJ_INTERPOLATION_NEAREST)
            mask_nearest_ties(cpu, cam, p, g, c);
        compare_images_within(p->o.mode == CAMPROJ_UNDISTORTER_MAP ? "undistorter, map"
                                                                   : "undistorter, fused",
                              g, c, dn, p->type,
                              p->type == CAMPROJ_PIXEL_U16   ? TOL_GPU_UNDISTORT_U16_LEVELS
                              : p->type == CAMPROJ_PIXEL_F32 ? TOL_GPU_REMAP_FLOAT_RELATIVE
                                                             : TOL_GPU_REMAP_LEVELS);
    }
    camproj_undistorter_destroy(ug);
    camproj_undistorter_destroy(uc);
    free(src), free(g), free(c);
}

START_TEST(undistorters_match_cpu)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {6161};
    camproj_mat3 R;
    CK_OK(camproj_rotation_from_rvec(rng_rvec(&rng, 0.05), &R));
    for (int kind = 0; kind < 3; kind++)
        for (int mode = 0; mode < 2; mode++) {
            camproj_camera cam = undistort_camera(kind, 641, 479);
            camproj_intrinsics nk = cam.intrinsics;
            nk.fx *= 0.6, nk.fy *= 0.6, nk.cx *= 0.75, nk.cy *= 0.75;
            undistorter_case p = undistorter_case_default();
            p.o.mode = (camproj_undistorter_mode)mode;
            p.channels = kind == 2 ? 1 : 3;
            p.type = kind == 1 ? CAMPROJ_PIXEL_U16 : CAMPROJ_PIXEL_U8;
            p.o.remap.interpolation = (camproj_interpolation)(kind % 3);
            p.o.remap.border = (camproj_border)((kind + mode) % 3);
            gpu_undistorter_case(gpu, cpu, &rng, &cam, &p);
            p.o.map.rectification = &R;
            p.o.map.new_intrinsics = &nk;
            p.o.width = 481, p.o.height = 361;
            gpu_undistorter_case(gpu, cpu, &rng, &cam, &p);
        }
#ifdef CAMPROJ_TEST_HOOKS
    /* A device whose memory the host cannot map: the kept map goes through staging. */
    setenv("CAMPROJ_TEST_VULKAN_FAULT", "unmapped", 1);
    camproj_context *unmapped = vulkan_context();
    unsetenv("CAMPROJ_TEST_VULKAN_FAULT");
    camproj_camera cam = undistort_camera(0, 320, 240);
    undistorter_case p = undistorter_case_default();
    gpu_undistorter_case(unmapped, cpu, &rng, &cam, &p);
    vulkan_context_done(unmapped);
#endif
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

/* Compact maps on the GPU: the grid is built from the device's own (float32) map, so its
 * cells' choices can differ from the CPU's; what must hold is that its positions are within
 * the bound of the device's exact map (plus float32's map precision), that pixels without a
 * source are the same, and that the frames are the CPU remap's with those positions
 * (within the GPU's remap bounds). */
START_TEST(compact_undistorters_match_cpu)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {6262};
    camproj_mat3 R;
    CK_OK(camproj_rotation_from_rvec(rng_rvec(&rng, 0.05), &R));
    for (int kind = 0; kind < 3; kind++) {
        camproj_camera cam = undistort_camera(kind, 641, 479);
        camproj_intrinsics nk = cam.intrinsics;
        nk.fx *= 0.6, nk.fy *= 0.6, nk.cx *= 0.75, nk.cy *= 0.75;
        undistorter_case p = undistorter_case_default();
        p.channels = kind == 2 ? 1 : 3;
        p.type = kind == 1 ? CAMPROJ_PIXEL_U16 : CAMPROJ_PIXEL_U8;
        p.o.max_map_error = kind == 0 ? 0.01 : 0.05;
        p.o.map.rectification = &R;
        p.o.map.new_intrinsics = &nk;
        const uint32_t w = cam.image_width, h = cam.image_height;
        const size_t n = (size_t)w * h;
        camproj_undistorter *u = NULL;
        camproj_undistorter_info info;
        CK_OK(camproj_undistorter_create(gpu, &cam, p.type, p.channels, &p.o, &u));
        CK_OK(camproj_undistorter_get_info(u, &info));
        ck_assert_uint_ge(info.grid_spacing, 8);
        ck_assert(info.map_error <= p.o.max_map_error);
        ck_assert_uint_eq(info.map_bytes, 0); /* in device memory */
        float *exact = malloc(8 * n), *got = malloc(8 * n);
        camproj_image_view gm = {got, w, h, 8 * (size_t)w, 2, CAMPROJ_PIXEL_F32};
        camproj_map_outputs mo = {
            {exact, w, h, 8 * (size_t)w, 2, CAMPROJ_PIXEL_F32}, {0}, {0}, {0}};
        CK_OK(camproj_undistort_map(gpu, &cam, &p.o.map, &mo, NULL));
        CK_OK(camproj_undistorter_get_map(u, &gm));
        double worst = 0;
        for (size_t i = 0; i < n; i++) {
            ck_assert(isnan(exact[2 * i]) == isnan(got[2 * i]));
            if (!isnan(exact[2 * i]))
                worst = fmax(worst, hypot((double)got[2 * i] - exact[2 * i],
                                          (double)got[2 * i + 1] - exact[2 * i + 1]));
        }
        ck_assert_msg(worst <= p.o.max_map_error + TOL_GPU_MAP_PX, "%g px", worst);
        void *src = make_image(&rng, w, h, p.channels, p.type);
        const size_t dn = n * p.channels, bytes = dn * scalar_size(p.type);
        void *g = calloc(1, bytes), *c = calloc(1, bytes);
        camproj_image_view sv = view(src, w, h, p.channels, p.type);
        camproj_image_view gv = view(g, w, h, p.channels, p.type),
                           cv = view(c, w, h, p.channels, p.type);
        CK_OK(camproj_undistorter_run(u, &sv, &gv));
        camproj_map_view mv = {gm, {0}, {0}};
        CK_OK(camproj_remap(cpu, &sv, &mv, &cv, NULL));
        compare_images("compact undistorter against the CPU's remap of its map", g, c, dn, p.type);
        camproj_undistorter_destroy(u);
        free(src), free(g), free(c), free(exact), free(got);
    }
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

#ifndef CAMPROJ_TEST_SANITIZED /* plain build only (see the file comment) */
/* A frame of 7000 x 6500 x 3 bytes (137 MB) undistorted to a quarter-size view: both
 * undistorters plan tiles from the map at creation. */
START_TEST(undistorter_frame_larger_than_128_mib)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {7171};
    camproj_camera cam = undistort_camera(0, 7000, 6500);
    camproj_intrinsics nk = cam.intrinsics;
    nk.fx /= 4, nk.fy /= 4, nk.cx /= 4, nk.cy /= 4;
    for (int mode = 0; mode < 2; mode++) {
        undistorter_case p = undistorter_case_default();
        p.o.mode = (camproj_undistorter_mode)mode;
        p.o.map.new_intrinsics = &nk;
        p.o.width = 1750, p.o.height = 1625;
        gpu_undistorter_case(gpu, cpu, &rng, &cam, &p);
    }
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST
#endif

/* The border rule for map entries, the same on both backends (remap.h): NaN is no source
 * (the border value, even under REPLICATE), an infinite coordinate a position far outside
 * (REPLICATE: the edge pixel; CONSTANT: the border value), for every interpolation. */
START_TEST(infinite_and_nan_map_entries)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(1);
    enum { SW = 8, SH = 6, N = 6 };
    uint8_t src[SH][SW];
    for (int y = 0; y < SH; y++)
        for (int x = 0; x < SW; x++)
            src[y][x] = (uint8_t)(10 + 20 * y + 2 * x);
    const float map[N][2] = {{-INFINITY, 2}, {INFINITY, 2}, {3, INFINITY},
                             {3, -INFINITY}, {NAN, 2},      {3, NAN}};
    /* REPLICATE: the edge pixel of row 2 or column 3; the border value for NaN. */
    const double border = 77;
    const uint8_t replicate[N] = {src[2][0], src[2][SW - 1], src[SH - 1][3], src[0][3], 77, 77};
    camproj_image_view sv = {src, SW, SH, SW, 1, CAMPROJ_PIXEL_U8};
    camproj_map_view mv = {{(void *)map, N, 1, sizeof map, 2, CAMPROJ_PIXEL_F32}, {0}, {0}};
    for (int interp = 0; interp < 3; interp++)
        for (int b = 0; b < 2; b++) {
            camproj_remap_options o = camproj_remap_options_default();
            o.interpolation = interp_of_cv(interp);
            o.border = b ? CAMPROJ_BORDER_REPLICATE : CAMPROJ_BORDER_CONSTANT;
            o.border_value[0] = border;
            uint8_t out_gpu[N], out_cpu[N];
            memset(out_gpu, 1, sizeof out_gpu);
            memset(out_cpu, 2, sizeof out_cpu);
            camproj_image_view gv = {out_gpu, N, 1, N, 1, CAMPROJ_PIXEL_U8};
            camproj_image_view cv = {out_cpu, N, 1, N, 1, CAMPROJ_PIXEL_U8};
            CK_OK(camproj_remap(gpu, &sv, &mv, &gv, &o));
            CK_OK(camproj_remap(cpu, &sv, &mv, &cv, &o));
            for (int i = 0; i < N; i++) {
                int expect = b ? replicate[i] : (int)border;
                ck_assert_msg(out_cpu[i] == expect && out_gpu[i] == expect,
                              "interpolation %d, border %s, entry (%g, %g): cpu %d, vulkan %d, "
                              "expected %d",
                              interp, b ? "replicate" : "constant", (double)map[i][0],
                              (double)map[i][1], out_cpu[i], out_gpu[i], expect);
            }
        }
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

/* Float images at the top of float's range: the result of a constant image is that
 * constant, on both backends, for every interpolation, at the border as well as inside
 * (Keys' weights overshoot, so the bicubic sums must not overflow on the way). */
START_TEST(float_images_near_flt_max)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(1);
    enum { SW = 9, SH = 7, DW = 40, DH = 30 };
    static const float levels[] = {3e38f, FLT_MAX, -FLT_MAX};
    test_rng rng = {66};
    float map[DH][DW][2];
    for (int y = 0; y < DH; y++)
        for (int x = 0; x < DW; x++) {
            /* Inside, on the edges and up to two pixels beyond them. */
            map[y][x][0] = (float)rng_uniform(&rng, -2.0, SW + 1.0);
            map[y][x][1] = (float)rng_uniform(&rng, -2.0, SH + 1.0);
        }
    camproj_map_view mv = {{map, DW, DH, sizeof map[0], 2, CAMPROJ_PIXEL_F32}, {0}, {0}};
    for (size_t l = 0; l < sizeof levels / sizeof levels[0]; l++) {
        float src[SH][SW];
        for (int y = 0; y < SH; y++)
            for (int x = 0; x < SW; x++)
                src[y][x] = levels[l];
        camproj_image_view sv = {src, SW, SH, sizeof src[0], 1, CAMPROJ_PIXEL_F32};
        for (int interp = 0; interp < 3; interp++)
            for (int b = 0; b < 2; b++) {
                camproj_remap_options o = camproj_remap_options_default();
                o.interpolation = interp_of_cv(interp);
                o.border = b ? CAMPROJ_BORDER_REPLICATE : CAMPROJ_BORDER_CONSTANT;
                o.border_value[0] = levels[l];
                static float out[2][DH][DW];
                camproj_image_view gv = {out[0], DW, DH, sizeof out[0][0], 1, CAMPROJ_PIXEL_F32};
                camproj_image_view cv = {out[1], DW, DH, sizeof out[1][0], 1, CAMPROJ_PIXEL_F32};
                CK_OK(camproj_remap(gpu, &sv, &mv, &gv, &o));
                CK_OK(camproj_remap(cpu, &sv, &mv, &cv, &o));
                for (int k = 0; k < 2; k++)
                    for (int y = 0; y < DH; y++)
                        for (int x = 0; x < DW; x++)
                            ck_assert_msg(fabs((double)out[k][y][x] / levels[l] - 1) <= 1e-6,
                                          "%s, level %g, interpolation %d, %s border, at (%g, "
                                          "%g): %g",
                                          k ? "cpu" : "vulkan", (double)levels[l], interp,
                                          b ? "replicate" : "constant", (double)map[y][x][0],
                                          (double)map[y][x][1], (double)out[k][y][x]);
            }
    }
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("vulkan images");
    TCase *images = tcase_create("images");
    tcase_add_test(images, remap_matches_cpu);
    tcase_add_test(images, infinite_and_nan_map_entries);
    tcase_add_test(images, float_images_near_flt_max);
    tcase_add_loop_test(images, remap_other_source_matches_cpu, 0, 2);
    TEST_ADD_HOOKED(images, tiling_on_small_images);
    tcase_add_test(images, undistorter_from_several_threads);
    tcase_add_test(images, undistorters_match_cpu);
    tcase_add_test(images, compact_undistorters_match_cpu);
#ifndef CAMPROJ_TEST_SANITIZED
    tcase_add_test(images, remap_source_larger_than_128_mib);
    tcase_add_test(images, undistorter_frame_larger_than_128_mib);
#endif
    tcase_set_timeout(images, 600);
    suite_add_tcase(s, images);
    return vk_run_suite(s);
}
