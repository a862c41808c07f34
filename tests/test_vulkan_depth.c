/* Depth images and the products of clouds against images on the Vulkan backend, against the
 * CPU reference: the device z-buffer in each of its forms (64-bit atomics, two 32-bit
 * passes, bands of rows, resident points), images larger than one binding and than one
 * allocation, 50M points streamed into 4K, and visibility, colours and depth-to-cloud. */
#include <signal.h>
#include <sys/resource.h>

#include "vk_test_util.h"

/* Whether a projection lies within the GPU/CPU projection bound of a pixel edge, where
 * the backends may put it in neighbouring pixels. */
static bool near_pixel_edge(const double *uv)
{
    for (int c = 0; c < 2; c++) {
        double f = uv[c] + 0.5 - floor(uv[c] + 0.5);
        if (f < TOL_GPU_PROJECT_TILT_WIDE_PX || f > 1.0 - TOL_GPU_PROJECT_TILT_WIDE_PX)
            return true;
    }
    return false;
}

/* Depth images on the GPU against the CPU: the same winner in every pixel, except where a
 * winning point's projection lies within the projection bound of a pixel edge, or two
 * candidates' depths are within the GPU's depth bound of each other. Those exceptions are
 * counted and each one is checked, not skipped. */
START_TEST(depth_images_match_cpu)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {2024};
    static const camera_kind kinds[] = {CAM_BC5, CAM_KB, CAM_BC14_TILT, CAM_WEAK};
#if CAMPROJ_TEST_SANITIZED
    const size_t n = 60000; /* the sanitizers make the host's loops 3-5x slower */
#else
    const size_t n = 300000;
#endif
    const size_t pixels = (size_t)IMAGE_W * IMAGE_H;
    float *dc = malloc(pixels * sizeof *dc), *dg = malloc(pixels * sizeof *dg);
    uint32_t *ic = malloc(pixels * sizeof *ic), *ig = malloc(pixels * sizeof *ig);
    ck_assert(dc && dg && ic && ig);
    for (size_t k = 0; k < sizeof kinds / sizeof kinds[0]; k++) {
        camproj_camera cam = make_camera(&rng, kinds[k]);
        double *xyz = generate_points(&rng, &cam, n);
        camproj_input_view in = camproj_input_packed(xyz, n, 3, CAMPROJ_SCALAR_FLOAT64);
        projection ref = project_with(cpu, &cam, &in, n);
        for (unsigned r = 0; r <= 2; r += 2) {
            camproj_depth_options o = camproj_depth_options_default();
            o.splat_radius = r;
            camproj_depth_outputs oc = {{dc, IMAGE_W, IMAGE_H, IMAGE_W * 4, 1, CAMPROJ_PIXEL_F32},
                                        {ic, IMAGE_W, IMAGE_H, IMAGE_W * 4, 1, CAMPROJ_PIXEL_U32},
                                        {0}};
            camproj_depth_outputs og = oc;
            og.depth.data = dg;
            og.index.data = ig;
            camproj_point_counts cc, cg;
            CK_OK(camproj_render_depth(cpu, &cam, &in, &o, &oc, &cc));
            CK_OK(camproj_render_depth(gpu, &cam, &in, &o, &og, &cg));
            for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++)
                ck_assert_uint_eq(cc.counts[s], cg.counts[s]);
            size_t filled = 0, edges = 0, ties = 0;
            for (size_t p = 0; p < pixels; p++) {
                filled += ic[p] != CAMPROJ_DEPTH_NO_POINT;
                if (ic[p] == ig[p]) {
                    if (ic[p] != CAMPROJ_DEPTH_NO_POINT)
                        ck_assert_msg(fabs((double)dg[p] - (double)dc[p]) <=
                                          TOL_GPU_DEPTH_RELATIVE * fabs((double)dc[p]),
                                      "%s: pixel %zu depth %.9g on the GPU, %.9g on the CPU",
                                      kind_names[kinds[k]], p, (double)dg[p], (double)dc[p]);
                    continue;
                }
                uint32_t a = ic[p], b = ig[p];
                if ((a != CAMPROJ_DEPTH_NO_POINT && near_pixel_edge(ref.uv + 2 * (size_t)a)) ||
                    (b != CAMPROJ_DEPTH_NO_POINT && near_pixel_edge(ref.uv + 2 * (size_t)b))) {
                    edges++;
                    continue;
                }
                ck_assert_msg(a != CAMPROJ_DEPTH_NO_POINT && b != CAMPROJ_DEPTH_NO_POINT,
                              "%s: pixel %zu empty on one backend only, its point far from an "
                              "edge", kind_names[kinds[k]], p);
                ck_assert_msg(fabs(ref.depth[a] - ref.depth[b]) <=
                                  2 * TOL_GPU_DEPTH_RELATIVE * fabs(ref.depth[a]),
                              "%s: pixel %zu won by point %u on the CPU, %u on the GPU",
                              kind_names[kinds[k]], p, a, b);
                ties++;
            }
            ck_assert_uint_gt(filled, n / 10);
            ck_assert_msg(edges + ties <= filled / 100, "%s: %zu + %zu exceptions in %zu pixels",
                          kind_names[kinds[k]], edges, ties, filled);
            fprintf(stderr, "  depth image, %-18s radius %u: %zu pixels filled, %zu differ at pixel edges, %zu at near-ties\n",
                    kind_names[kinds[k]], r, filled, edges, ties);
        }
        projection_free(&ref);
        free(xyz);
    }
    free(dc);
    free(dg);
    free(ic);
    free(ig);
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

/* The device z-buffer's forms give the same images bit for bit: one pass with 64-bit
 * atomics (lavapipe has them), two passes with 32-bit ones (CAMPROJ_TEST_VULKAN_NO_INT64_ATOMICS),
 * each in one band and in bands of 7 rows, from the caller's points and from resident ones;
 * and their hit counts are the CPU's except at pixel edges. Then an image whose z-buffer
 * is larger than one storage-buffer binding (6000 x 4000 x 8 bytes: 183 MiB, lavapipe binds
 * 128 MiB) renders in bands as the CPU does. */
typedef struct depth_images {
    float *depth;
    uint32_t *index, *hits;
} depth_images;

static depth_images depth_images_alloc(size_t pixels)
{
    depth_images d = {malloc(pixels * 4), malloc(pixels * 4), malloc(pixels * 4)};
    ck_assert(d.depth && d.index && d.hits);
    return d;
}

static void depth_images_free(depth_images *d)
{
    free(d->depth);
    free(d->index);
    free(d->hits);
}

static void render_into(camproj_context *ctx, const camproj_camera *cam,
                        const camproj_input_view *in, const camproj_resident_points *res,
                        const camproj_depth_options *o, const depth_images *d,
                        camproj_point_counts *counts)
{
    const uint32_t w = cam->image_width, h = cam->image_height;
    camproj_depth_outputs out = {{d->depth, w, h, (size_t)w * 4, 1, CAMPROJ_PIXEL_F32},
                                 {d->index, w, h, (size_t)w * 4, 1, CAMPROJ_PIXEL_U32},
                                 {d->hits, w, h, (size_t)w * 4, 1, CAMPROJ_PIXEL_U32}};
    if (res)
        CK_OK(camproj_render_depth_resident(ctx, cam, res, o, &out, counts));
    else
        CK_OK(camproj_render_depth(ctx, cam, in, o, &out, counts));
}

START_TEST(device_zbuffer_forms_agree)
{
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {777};
    camproj_camera cam = make_camera(&rng, CAM_BC5);
#if CAMPROJ_TEST_SANITIZED
    const size_t n = 60000;
#else
    const size_t n = 200000;
#endif
    double *xyz = generate_points(&rng, &cam, n);
    /* The top-left quarter of the view: a quarter of the points land in it. */
    cam.image_width = IMAGE_W / 2, cam.image_height = IMAGE_H / 2;
    const size_t pixels = (size_t)cam.image_width * cam.image_height;
    float *f = malloc(3 * n * sizeof *f);
    ck_assert_ptr_nonnull(f);
    for (size_t i = 0; i < 3 * n; i++)
        f[i] = (float)xyz[i];
    camproj_input_view in = camproj_input_packed(f, n, 3, CAMPROJ_SCALAR_FLOAT32);
    camproj_depth_options o = camproj_depth_options_default();
    o.splat_radius = 2;
    o.measure = CAMPROJ_DEPTH_RANGE;
    depth_images ref = depth_images_alloc(pixels), cpu_img = depth_images_alloc(pixels);
    camproj_point_counts ref_counts = {{0}}, counts;
    bool have_ref = false;
    /* Forms 0-3: 64-bit or 32-bit atomics, one band or bands of 7 rows; form 4: device
     * memory the host cannot map (fills and read-backs through transfers). */
    for (int form = 0; form < 5; form++) {
        if (form & 1)
            setenv("CAMPROJ_TEST_VULKAN_NO_INT64_ATOMICS", "1", 1);
        if (form & 2)
            setenv("CAMPROJ_TEST_VULKAN_ZBUFFER_ROWS", "7", 1);
        if (form == 4)
            setenv("CAMPROJ_TEST_VULKAN_FAULT", "unmapped", 1);
        camproj_context *gpu = vulkan_context();
        unsetenv("CAMPROJ_TEST_VULKAN_NO_INT64_ATOMICS");
        unsetenv("CAMPROJ_TEST_VULKAN_FAULT");
        camproj_resident_points *res = NULL;
        CK_OK(camproj_resident_points_create(gpu, &in, &res));
        for (int resident = 0; resident < 2; resident++) {
            depth_images got = depth_images_alloc(pixels);
            render_into(gpu, &cam, &in, resident ? res : NULL, &o, &got, &counts);
            if (!have_ref) {
                memcpy(ref.depth, got.depth, pixels * 4);
                memcpy(ref.index, got.index, pixels * 4);
                memcpy(ref.hits, got.hits, pixels * 4);
                ref_counts = counts;
                have_ref = true;
            } else {
                ck_assert_msg(memcmp(ref.depth, got.depth, pixels * 4) == 0 &&
                                  memcmp(ref.index, got.index, pixels * 4) == 0 &&
                                  memcmp(ref.hits, got.hits, pixels * 4) == 0,
                              "form %d (resident %d) differs from the one-pass image", form,
                              resident);
                for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++)
                    ck_assert_uint_eq(counts.counts[s], ref_counts.counts[s]);
            }
            /* Depth alone (no index image): the 32-bit z-buffer, the same depths. */
            float *alone = malloc(pixels * 4);
            ck_assert_ptr_nonnull(alone);
            camproj_depth_outputs only = {
                {alone, cam.image_width, cam.image_height, (size_t)cam.image_width * 4, 1,
                 CAMPROJ_PIXEL_F32},
                {0},
                {0}};
            if (resident)
                CK_OK(camproj_render_depth_resident(gpu, &cam, res, &o, &only, NULL));
            else
                CK_OK(camproj_render_depth(gpu, &cam, &in, &o, &only, NULL));
            ck_assert_msg(memcmp(alone, ref.depth, pixels * 4) == 0,
                          "form %d (resident %d): the depth-only image differs", form, resident);
            free(alone);
            depth_images_free(&got);
        }
        camproj_resident_points_destroy(res);
        vulkan_context_done(gpu);
        unsetenv("CAMPROJ_TEST_VULKAN_ZBUFFER_ROWS");
    }
    render_into(cpu, &cam, &in, NULL, &o, &cpu_img, &counts);
    size_t hits_differ = 0, filled = 0;
    for (size_t p = 0; p < pixels; p++) {
        filled += cpu_img.hits[p] != 0;
        hits_differ += cpu_img.hits[p] != ref.hits[p];
    }
    fprintf(stderr, "  device z-buffer: 5 forms x 2 inputs identical; hits differ from the CPU's in %zu of %zu filled pixels\n",
            hits_differ, filled);
    ck_assert_uint_gt(filled, n / 4);
    ck_assert_msg(hits_differ <= filled / 100, "%zu hit counts differ", hits_differ);
    depth_images_free(&ref);
    depth_images_free(&cpu_img);
    free(xyz);
    free(f);

#if !CAMPROJ_TEST_SANITIZED
    /* Larger than one binding: 6000 x 4000, two bands of 64-bit keys on lavapipe (under the
     * sanitizers, the forced bands above cover the same code). */
    camproj_camera big = cam;
    big.image_width = 6000, big.image_height = 4000;
    const size_t m = 1000000, big_pixels = (size_t)6000 * 4000;
    double *pts = generate_points(&rng, &big, m);
    camproj_input_view bin = camproj_input_packed(pts, m, 3, CAMPROJ_SCALAR_FLOAT64);
    depth_images g = depth_images_alloc(big_pixels), c = depth_images_alloc(big_pixels);
    camproj_context *gpu = vulkan_context();
    camproj_depth_options plain = camproj_depth_options_default();
    camproj_point_counts cg, cc;
    render_into(gpu, &big, &bin, NULL, &plain, &g, &cg);
    render_into(cpu, &big, &bin, NULL, &plain, &c, &cc);
    size_t differ = 0, big_filled = 0;
    for (size_t p = 0; p < big_pixels; p++) {
        big_filled += c.index[p] != CAMPROJ_DEPTH_NO_POINT;
        differ += c.index[p] != g.index[p];
    }
    fprintf(stderr, "  6000x4000 depth image in bands: %zu of %zu filled pixels differ from the CPU's (pixel edges)\n",
            differ, big_filled);
    ck_assert_uint_gt(big_filled, m / 4);
    ck_assert_msg(differ <= big_filled / 100, "%zu pixels differ", differ);
    depth_images_free(&g);
    depth_images_free(&c);
    free(pts);
    vulkan_context_done(gpu);
#endif
    camproj_context_destroy(cpu);
}
END_TEST

/* 50M points into a 4K depth image on both backends, streamed: the memory a call adds to
 * the process stays bounded (the input alone is 572 MiB of float32; each call may add its
 * z-buffer, images and chunks, far less), and the images agree except at pixel edges. */
static size_t peak_rss_kib(void)
{
    struct rusage u;
    getrusage(RUSAGE_SELF, &u);
    return (size_t)u.ru_maxrss;
}

START_TEST(fifty_million_points_into_4k)
{
    camproj_context *cpu = cpu_context(2);
    camproj_context *gpu = vulkan_context();
    test_rng rng = {5050};
    camproj_camera cam = make_camera(&rng, CAM_BC5);
    cam.image_width = 3840, cam.image_height = 2160;
#if CAMPROJ_TEST_SANITIZED
    /* Under the sanitizers the same streaming on a tenth of the points. */
    const size_t n = 5000000, pixels = (size_t)3840 * 2160;
#else
    const size_t n = 50000000, pixels = (size_t)3840 * 2160;
#endif
    float *f = malloc(3 * n * sizeof *f);
    ck_assert_ptr_nonnull(f);
    /* The camera at the world origin, so that the points are written where they are seen. */
    cam.extrinsics = camproj_extrinsics_identity();
    for (size_t i = 0; i < n; i++) {
        float z = 1.0f + (float)(i % 1901) * 0.01f;
        f[3 * i] = ((float)(i % 2003) / 2003.0f - 0.5f) * 2.2f * z;
        f[3 * i + 1] = ((float)(i % 1499) / 1499.0f - 0.5f) * 1.3f * z;
        f[3 * i + 2] = z;
    }
    camproj_input_view in = camproj_input_packed(f, n, 3, CAMPROJ_SCALAR_FLOAT32);
    float *dc = malloc(pixels * 4), *dg = malloc(pixels * 4);
    ck_assert(dc && dg);
    memset(dc, 0, pixels * 4);
    memset(dg, 0, pixels * 4);
    camproj_depth_outputs oc = {{dc, 3840, 2160, 3840 * 4, 1, CAMPROJ_PIXEL_F32}, {0}, {0}};
    camproj_depth_outputs og = oc;
    og.depth.data = dg;
    size_t before = peak_rss_kib();
    camproj_point_counts cc, cg;
    CK_OK(camproj_render_depth(cpu, &cam, &in, NULL, &oc, &cc));
    size_t after_cpu = peak_rss_kib();
    CK_OK(camproj_render_depth(gpu, &cam, &in, NULL, &og, &cg));
    size_t after_gpu = peak_rss_kib();
    size_t filled = 0, differ = 0;
    for (size_t p = 0; p < pixels; p++) {
        filled += dc[p] != 0.0f;
        differ += fabsf(dc[p] - dg[p]) > 1e-5f * dc[p];
    }
    fprintf(stderr, "  %zu points into 3840x2160: %zu pixels filled, %zu differ; peak memory "
                    "grew by %zu MiB (cpu) and %zu MiB (vulkan) over the %zu MiB input\n",
            n, filled, differ, (after_cpu - before) / 1024, (after_gpu - after_cpu) / 1024,
            3 * n * sizeof(float) >> 20);
    size_t ok_c = cc.counts[CAMPROJ_POINT_OK], ok_g = cg.counts[CAMPROJ_POINT_OK];
    ck_assert_uint_le(ok_c > ok_g ? ok_c - ok_g : ok_g - ok_c, n / 10000); /* image edges */
    ck_assert_uint_gt(filled, pixels / 8);
    ck_assert_msg(differ <= filled / 1000, "%zu pixels differ", differ);
    /* Bounded: the z-buffer (4 bytes a pixel without an index image), chunk scratch and the
     * backends' staging, not anything per point. Plain build only: AddressSanitizer keeps
     * freed blocks in its quarantine (256 MiB by default) and maps shadow memory, so there
     * the peak measures the sanitizer (a CI run saw 260 MiB for the CPU's call). */
#if !CAMPROJ_TEST_SANITIZED
    ck_assert_uint_lt((after_cpu - before) / 1024, 256);
    ck_assert_uint_lt((after_gpu - after_cpu) / 1024, 256);
#endif
    free(dc);
    free(dg);
    free(f);
    vulkan_context_done(gpu);
    camproj_context_destroy(cpu);
}
END_TEST

/* Visibility, colour sampling and depth images to clouds on the GPU against the CPU: the
 * same statuses except for points within the projection bound of a pixel edge (which may
 * land in the neighbouring pixel, or outside, on the other backend) or near the occlusion
 * threshold; the same colours to a level of a smooth image; clouds whose points reproject
 * to their pixel centres within the GPU's bound. */
/* One thread's frames through shared device rays: each into its own outputs, which must
 * come out as the serial call's (the rays' host scratch is taken by one call at a time). */
typedef struct cloud_thread {
    camproj_context *ctx;
    const camproj_depth_rays *rays;
    const camproj_image_view *depth, *color;
    const camproj_cloud_options *options;
    size_t pixels;
    const double *want_points;
    const unsigned char *want_status, *want_colors;
    bool same;
} cloud_thread;

static void *cloud_frames(void *arg)
{
    cloud_thread *t = arg;
    double *pts = malloc(3 * t->pixels * sizeof *pts);
    unsigned char *st = malloc(t->pixels), *col = malloc(3 * t->pixels);
    t->same = pts && st && col;
    camproj_cloud_outputs out = {camproj_output_packed(pts, t->pixels, 3, CAMPROJ_SCALAR_FLOAT64),
                                 camproj_output_packed(st, t->pixels, 1, CAMPROJ_SCALAR_UINT8),
                                 col, t->pixels, 3};
    for (int frame = 0; t->same && frame < 4; frame++) {
        t->same = camproj_depth_to_points(t->ctx, t->rays, t->depth, t->color, t->options, &out,
                                          NULL) == CAMPROJ_OK &&
                  memcmp(st, t->want_status, t->pixels) == 0 &&
                  memcmp(col, t->want_colors, 3 * t->pixels) == 0;
        for (size_t i = 0; t->same && i < 3 * t->pixels; i++)
            t->same = st[i / 3] != CAMPROJ_POINT_OK || pts[i] == t->want_points[i];
    }
    free(pts);
    free(st);
    free(col);
    return NULL;
}

START_TEST(scene_products_match_cpu)
{
    camproj_context *gpu = vulkan_context();
    /* Rays in device memory whatever the device (a CPU device keeps them on the host by
     * default), so that the kernel is tested on lavapipe too. */
    setenv("CAMPROJ_VULKAN_DEPTH_RAYS", "device", 1);
    camproj_context *gpu_rays = vulkan_context();
    unsetenv("CAMPROJ_VULKAN_DEPTH_RAYS");
    camproj_context_info gpu_info;
    CK_OK(camproj_context_get_info(gpu, &gpu_info));
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {4242};
    static const camera_kind kinds[] = {CAM_BC5, CAM_KB};
    const size_t n = 200000;
    const size_t pixels = (size_t)IMAGE_W * IMAGE_H;
    unsigned char *rgb = malloc(pixels * 3);
    ck_assert_ptr_nonnull(rgb);
    for (size_t y = 0; y < IMAGE_H; y++)
        for (size_t x = 0; x < IMAGE_W; x++)
            for (size_t c = 0; c < 3; c++)
                rgb[3 * (y * IMAGE_W + x) + c] =
                    (unsigned char)(127.5 + 120.0 * sin(0.01 * (double)x + 0.013 * (double)y +
                                                        (double)c));
    camproj_image_view image = {rgb, IMAGE_W, IMAGE_H, IMAGE_W * 3, 3, CAMPROJ_PIXEL_U8};
    unsigned char *vc = malloc(n), *vg = malloc(n), *cc = malloc(3 * n), *cg = malloc(3 * n);
    ck_assert(vc && vg && cc && cg);
    for (size_t k = 0; k < sizeof kinds / sizeof kinds[0]; k++) {
        camproj_camera cam = make_camera(&rng, kinds[k]);
        double *xyz = generate_points(&rng, &cam, n);
        camproj_input_view in = camproj_input_packed(xyz, n, 3, CAMPROJ_SCALAR_FLOAT64);
        projection ref = project_with(cpu, &cam, &in, n);
        camproj_visibility_options o = camproj_visibility_options_default();
        o.depth.splat_radius = 3;
        o.relative_tolerance = 0.01;
        camproj_output_view oc = camproj_output_packed(vc, n, 1, CAMPROJ_SCALAR_UINT8);
        camproj_output_view og = camproj_output_packed(vg, n, 1, CAMPROJ_SCALAR_UINT8);
        CK_OK(camproj_point_visibility(cpu, &cam, &in, NULL, &o, &oc, NULL));
        CK_OK(camproj_point_visibility(gpu, &cam, &in, NULL, &o, &og, NULL));
        size_t differ = 0, occluded = 0;
        for (size_t i = 0; i < n; i++) {
            occluded += vc[i] == CAMPROJ_POINT_OCCLUDED;
            if (vc[i] == vg[i])
                continue;
            ck_assert_msg(vc[i] <= CAMPROJ_POINT_OCCLUDED && vg[i] <= CAMPROJ_POINT_OCCLUDED &&
                              (vc[i] == CAMPROJ_POINT_OCCLUDED || vg[i] == CAMPROJ_POINT_OCCLUDED ||
                               near_pixel_edge(ref.uv + 2 * i)),
                          "%s: point %zu %s on the CPU, %s on the GPU", kind_names[kinds[k]], i,
                          camproj_point_status_name(vc[i]), camproj_point_status_name(vg[i]));
            differ++;
        }
        ck_assert_uint_gt(occluded, 0);
        ck_assert_msg(differ <= n / 100, "%s: %zu visibilities differ", kind_names[kinds[k]],
                      differ);

        camproj_color_options co = camproj_color_options_default();
        camproj_color_outputs outc = {cc, n, 3, camproj_output_packed(vc, n, 1, CAMPROJ_SCALAR_UINT8)};
        camproj_color_outputs outg = {cg, n, 3, camproj_output_packed(vg, n, 1, CAMPROJ_SCALAR_UINT8)};
        CK_OK(camproj_sample_colors(cpu, &cam, &in, &image, &co, &outc, NULL));
        CK_OK(camproj_sample_colors(gpu, &cam, &in, &image, &co, &outg, NULL));
        size_t sampled = 0, edge = 0;
        for (size_t i = 0; i < n; i++) {
            if (vc[i] != vg[i]) {
                ck_assert_msg(near_pixel_edge(ref.uv + 2 * i), "%s: point %zu sampled on one backend only",
                              kind_names[kinds[k]], i);
                edge++;
                continue;
            }
            if (vc[i] != CAMPROJ_POINT_OK)
                continue;
            sampled++;
            for (size_t c = 0; c < 3; c++)
                ck_assert_msg(abs((int)cc[3 * i + c] - (int)cg[3 * i + c]) <= 1,
                              "%s: point %zu channel %zu: %u on the CPU, %u on the GPU",
                              kind_names[kinds[k]], i, c, cc[3 * i + c], cg[3 * i + c]);
        }
        ck_assert_uint_gt(sampled, n / 4);
        fprintf(stderr, "  scene, %-18s %zu visibilities differ, %zu occluded; %zu sampled, %zu at image edges\n",
                kind_names[kinds[k]], differ, occluded, sampled, edge);
        free(xyz);
        projection_free(&ref);

        /* Rays of an 800 x 600 corner of the image, made by each backend. */
        camproj_camera corner = cam;
        corner.image_width = 800, corner.image_height = 600;
        const size_t m = 800 * 600;
        camproj_depth_rays *rc = NULL, *rg = NULL;
        CK_OK(camproj_depth_rays_create(cpu, &corner, NULL, &rc));
        CK_OK(camproj_depth_rays_create(gpu_rays, &corner, NULL, &rg));
        float *depth = malloc(m * sizeof *depth);
        double *pc = malloc(3 * m * sizeof *pc), *pg = malloc(3 * m * sizeof *pg);
        unsigned char *sc = malloc(m), *sg = malloc(m);
        ck_assert(depth && pc && pg && sc && sg);
        for (size_t i = 0; i < m; i++)
            depth[i] = (float)rng_uniform(&rng, 1.0, 20.0);
        camproj_image_view dv = {depth, 800, 600, 800 * 4, 1, CAMPROJ_PIXEL_F32};
        camproj_cloud_outputs ocl = {camproj_output_packed(pc, m, 3, CAMPROJ_SCALAR_FLOAT64),
                                     camproj_output_packed(sc, m, 1, CAMPROJ_SCALAR_UINT8), NULL, 0, 0};
        camproj_cloud_outputs ogl = ocl;
        ogl.points.data = pg, ogl.status.data = sg;
        CK_OK(camproj_depth_to_points(cpu, rc, &dv, NULL, NULL, &ocl, NULL));
        CK_OK(camproj_depth_to_points(gpu_rays, rg, &dv, NULL, NULL, &ogl, NULL));
        camproj_camera unbounded = corner;
        unbounded.image_width = unbounded.image_height = 0;
        camproj_input_view back = camproj_input_packed(pg, m, 3, CAMPROJ_SCALAR_FLOAT64);
        projection again = project_with(cpu, &unbounded, &back, m);
        err_stats e = err_begin("GPU rays, back to the pixel centre");
        size_t status_differ = 0;
        for (size_t i = 0; i < m; i++) {
            if (sc[i] != sg[i]) {
                status_differ++;
                continue;
            }
            if (sg[i] == CAMPROJ_POINT_OK)
                err_add(&e, hypot(again.uv[2 * i] - (double)(i % 800), again.uv[2 * i + 1] - (double)(i / 800)));
        }
        ERR_CHECK(e, TOL_GPU_PROJECT_PX);
        ck_assert_msg(status_differ <= m / 1000, "%s: %zu ray statuses differ", kind_names[kinds[k]],
                      status_differ);
        projection_free(&again);

        /* The kernel against the host's multiply: U16 depths in the camera frame with the
         * colours of an aligned image; the same statuses and colours, the points apart by
         * float rounding and the two backends' rays. */
        uint16_t *mm = malloc(m * sizeof *mm);
        unsigned char *photo = malloc(3 * m), *kc = malloc(3 * m), *kg = malloc(3 * m);
        ck_assert(mm && photo && kc && kg);
        for (size_t i = 0; i < m; i++) {
            mm[i] = (uint16_t)(i % 11 == 0 ? 0.0f : depth[i] * 1000.0f);
            for (size_t c = 0; c < 3; c++)
                photo[3 * i + c] = (unsigned char)(i * 5 + c);
        }
        camproj_image_view mv = {mm, 800, 600, 800 * 2, 1, CAMPROJ_PIXEL_U16};
        camproj_image_view pv = {photo, 800, 600, 800 * 3, 3, CAMPROJ_PIXEL_U8};
        camproj_cloud_options frame = camproj_cloud_options_default();
        frame.frame = CAMPROJ_FRAME_CAMERA;
        ocl.colors = kc, ocl.colors_count = m, ocl.colors_stride = 3;
        ogl.colors = kg, ogl.colors_count = m, ogl.colors_stride = 3;
        camproj_point_counts ccl, cgl;
        CK_OK(camproj_depth_to_points(cpu, rc, &mv, &pv, &frame, &ocl, &ccl));
        CK_OK(camproj_depth_to_points(gpu_rays, rg, &mv, &pv, &frame, &ogl, &cgl));
        err_stats er = err_begin("depth to points, GPU kernel vs CPU (relative)");
        size_t kernel_status_differ = 0;
        for (size_t i = 0; i < m; i++) {
            if (sc[i] != sg[i]) {
                kernel_status_differ++;
                continue;
            }
            ck_assert_mem_eq(kc + 3 * i, kg + 3 * i, 3);
            if (sg[i] != CAMPROJ_POINT_OK)
                continue;
            const double *a = pc + 3 * i, *b = pg + 3 * i;
            err_add(&er, hypot(hypot(a[0] - b[0], a[1] - b[1]), a[2] - b[2]) /
                             hypot(hypot(a[0], a[1]), a[2]));
        }
        ERR_CHECK(er, TOL_GPU_CLOUD_RELATIVE);
        ck_assert_uint_eq(kernel_status_differ, status_differ);
        /* Three threads through the same device rays give the serial call's frames. */
        {
            cloud_thread threads[3];
            pthread_t ids[3];
            for (int i = 0; i < 3; i++) {
                threads[i] = (cloud_thread){gpu_rays, rg, &mv, &pv, &frame, m, pg, sg, kg, false};
                ck_assert_int_eq(pthread_create(&ids[i], NULL, cloud_frames, &threads[i]), 0);
            }
            for (int i = 0; i < 3; i++) {
                pthread_join(ids[i], NULL);
                ck_assert_msg(threads[i].same, "thread %d's frames differ from the serial call's", i);
            }
        }
        ck_assert_uint_gt(ccl.counts[CAMPROJ_POINT_NO_DEPTH], m / 40);
        /* Only where the rays' statuses differ (a ray at the lens's domain edge). */
        const size_t no_depth_c = ccl.counts[CAMPROJ_POINT_NO_DEPTH],
                     no_depth_g = cgl.counts[CAMPROJ_POINT_NO_DEPTH];
        ck_assert_uint_le(no_depth_c > no_depth_g ? no_depth_c - no_depth_g : no_depth_g - no_depth_c,
                          status_differ);
        /* Rays in device memory belong to their context; host rays go anywhere. */
        CK_STATUS(camproj_depth_to_points(cpu, rg, &mv, &pv, &frame, &ocl, NULL),
                  CAMPROJ_ERROR_INVALID_ARGUMENT);
        CK_OK(camproj_depth_to_points(gpu, rc, &mv, &pv, &frame, &ocl, NULL));
        CK_OK(camproj_depth_to_points(gpu_rays, rc, &mv, &pv, &frame, &ocl, NULL));
        /* By default the rays are on the device only where it is not the host's CPU: on a
         * CPU device they are host rays, which any context may use, with the same
         * statuses and colours as the kernel's and the points of the host's multiply. */
        camproj_depth_rays *rd = NULL;
        CK_OK(camproj_depth_rays_create(gpu, &corner, NULL, &rd));
        const bool host_rays = gpu_info.device_type == CAMPROJ_DEVICE_VULKAN_CPU;
        CK_STATUS(camproj_depth_to_points(cpu, rd, &mv, &pv, &frame, &ocl, NULL),
                  host_rays ? CAMPROJ_OK : CAMPROJ_ERROR_INVALID_ARGUMENT);
        if (host_rays) {
            /* The same rays (this device's unprojection) as the kernel's: the same
             * statuses and colours, the points apart by the kernel's float rounding. */
            CK_OK(camproj_depth_to_points(gpu, rd, &mv, &pv, &frame, &ocl, NULL));
            err_stats eh = err_begin("depth to points, kernel vs host multiply (relative)");
            for (size_t i = 0; i < m; i++) {
                ck_assert_uint_eq(sc[i], sg[i]);
                ck_assert_mem_eq(kc + 3 * i, kg + 3 * i, 3);
                if (sg[i] != CAMPROJ_POINT_OK)
                    continue;
                const double *a = pc + 3 * i, *b = pg + 3 * i;
                err_add(&eh, hypot(hypot(a[0] - b[0], a[1] - b[1]), a[2] - b[2]) /
                                 hypot(hypot(a[0], a[1]), a[2]));
            }
            ERR_CHECK(eh, TOL_GPU_DEPTH_RELATIVE);
        }
        camproj_depth_rays_destroy(rd);
        free(mm);
        free(photo);
        free(kc);
        free(kg);
        free(depth);
        free(pc);
        free(pg);
        free(sc);
        free(sg);
        camproj_depth_rays_destroy(rc);
        camproj_depth_rays_destroy(rg);
    }
    free(rgb);
    free(vc);
    free(vg);
    free(cc);
    free(cg);
    vulkan_context_done(gpu_rays);
    camproj_context_destroy(gpu);
    camproj_context_destroy(cpu);
}
END_TEST

/* A depth image whose z-buffer is larger than one Vulkan allocation
 * (maxMemoryAllocationSize, 2 GiB on lavapipe): 64-bit keys of more pixels than that
 * allocation holds, rendered band by band on the device, against the CPU. Plain build
 * only: it needs about 7 GB of host memory (the sanitizer builds cover bands with the
 * forced small ones of device_zbuffer_forms_agree). */
START_TEST(larger_than_one_allocation)
{
#if CAMPROJ_TEST_SANITIZED
    fprintf(stderr, "  larger than one allocation: plain build only\n");
#else
    camproj_context *gpu = vulkan_context();
    camproj_context_info info;
    CK_OK(camproj_context_get_info(gpu, &info));
    camproj_device_desc devices[8];
    size_t count = 0;
    CK_OK(camproj_list_devices(devices, 8, &count));
    uint64_t allocation = 0;
    for (size_t i = 0; i < count && i < 8; i++)
        if (strcmp(devices[i].name, info.device_name) == 0)
            allocation = devices[i].max_memory_allocation;
    ck_assert_uint_gt(allocation, 0);
    const uint32_t w = 16384;
    const uint64_t rows = allocation / 8 / w + 16; /* 16 rows more than one allocation */
    if (rows > 24576) { /* more than 3 GiB of keys: beyond what a test should take */
        fprintf(stderr, "  larger than one allocation: skipped, %llu bytes is one allocation here\n",
                (unsigned long long)allocation);
        vulkan_context_done(gpu);
        return;
    }
    const uint32_t h = (uint32_t)rows;
    const size_t pixels = (size_t)w * h;
    ck_assert_uint_gt((uint64_t)pixels * 8, allocation);
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {4242};
    camproj_camera cam = make_camera(&rng, CAM_BC5);
    /* The test camera's intrinsics scaled to the large image. */
    const double sx = (double)w / cam.image_width, sy = (double)h / cam.image_height;
    cam.intrinsics.fx *= sx, cam.intrinsics.cx *= sx;
    cam.intrinsics.fy *= sy, cam.intrinsics.cy *= sy;
    cam.image_width = w, cam.image_height = h;
    const size_t n = 2000000;
    double *pts = generate_points(&rng, &cam, n);
    camproj_input_view in = camproj_input_packed(pts, n, 3, CAMPROJ_SCALAR_FLOAT64);
    uint16_t *dg = malloc(pixels * 2), *dc = malloc(pixels * 2);
    uint32_t *ig = malloc(pixels * 4), *ic = malloc(pixels * 4);
    ck_assert(dg && dc && ig && ic);
    camproj_depth_outputs og = {{dg, w, h, (size_t)w * 2, 1, CAMPROJ_PIXEL_U16},
                                {ig, w, h, (size_t)w * 4, 1, CAMPROJ_PIXEL_U32},
                                {0}};
    camproj_depth_outputs oc = og;
    oc.depth.data = dc, oc.index.data = ic;
    camproj_point_counts cg, cc;
    CK_OK(camproj_render_depth(gpu, &cam, &in, NULL, &og, &cg));
    CK_OK(camproj_render_depth(cpu, &cam, &in, NULL, &oc, &cc));
    size_t filled = 0, differ = 0, last_band_filled = 0;
    for (size_t p = 0; p < pixels; p++) {
        filled += ic[p] != CAMPROJ_DEPTH_NO_POINT;
        differ += ic[p] != ig[p];
    }
    /* The rows past the first allocation's worth are written too. */
    for (size_t p = (size_t)(allocation / 8); p < pixels; p++)
        last_band_filled += ig[p] != CAMPROJ_DEPTH_NO_POINT;
    fprintf(stderr, "  %ux%u depth image (%.3f GiB of keys, one allocation %.3f GiB): %zu of %zu "
                    "filled pixels differ from the CPU's (pixel edges), %zu filled past the "
                    "first allocation\n",
            w, h, (double)pixels * 8 / (1u << 30), (double)allocation / (1u << 30), differ, filled,
            last_band_filled);
    ck_assert_uint_gt(filled, n / 4);
    ck_assert_uint_gt(last_band_filled, 0);
    ck_assert_msg(differ <= filled / 100, "%zu pixels differ", differ);
    ck_assert_uint_eq(cg.counts[CAMPROJ_POINT_OK], cc.counts[CAMPROJ_POINT_OK]);
    free(dg);
    free(dc);
    free(ig);
    free(ic);
    free(pts);
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
#endif
}
END_TEST

/* depth_cloud.h's ownership rule: rays in device memory are counted by their context, so
 * destroying the context first stops the process with a message (context.h); host rays
 * refer to no context and outlive it. */
/* A Vulkan context whose depth rays live `where` ("device" or "host"), and rays of `cam`
 * made on it. */
static camproj_context *context_with_rays(const char *where, const camproj_camera *cam,
                                          camproj_depth_rays **rays)
{
    setenv("CAMPROJ_VULKAN_DEPTH_RAYS", where, 1);
    camproj_context *gpu = vulkan_context();
    unsetenv("CAMPROJ_VULKAN_DEPTH_RAYS");
    *rays = NULL;
    CK_OK(camproj_depth_rays_create(gpu, cam, NULL, rays));
    return gpu;
}

START_TEST(device_rays_before_their_context_abort)
{
    test_rng rng = {5150};
    camproj_camera cam = make_camera(&rng, CAM_BC5);
    camproj_depth_rays *rays;
    camproj_context *gpu = context_with_rays("device", &cam, &rays);
    camproj_context_destroy(gpu); /* aborts */
    ck_abort_msg("camproj_context_destroy returned with device rays alive");
}
END_TEST

START_TEST(host_rays_outlive_their_context)
{
    test_rng rng = {5151};
    camproj_camera cam = make_camera(&rng, CAM_BC5);
    camproj_depth_rays *rays;
    camproj_context *gpu = context_with_rays("host", &cam, &rays);
    vulkan_context_done(gpu);
    uint32_t w = 0, h = 0;
    camproj_depth_rays_get_size(rays, &w, &h);
    ck_assert_uint_eq(w, cam.image_width);
    camproj_depth_rays_destroy(rays);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("vulkan depth");
    TCase *depth = tcase_create("depth");
    tcase_add_test(depth, depth_images_match_cpu);
    TEST_ADD_HOOKED(depth, device_zbuffer_forms_agree);
    tcase_add_test(depth, fifty_million_points_into_4k);
    tcase_add_test(depth, scene_products_match_cpu);
    tcase_add_test(depth, larger_than_one_allocation);
    tcase_add_test_raise_signal(depth, device_rays_before_their_context_abort, SIGABRT);
    tcase_add_test(depth, host_rays_outlive_their_context);
    tcase_set_timeout(depth, 600);
    suite_add_tcase(s, depth);
    return vk_run_suite(s);
}
