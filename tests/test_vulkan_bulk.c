/* The Vulkan backend's bulk paths: the sizes that break tails and chunking, one input
 * over 128 MiB, host import and staging, resident points, undistortion maps, bad input,
 * and concurrent calls on one context. */
#include "vk_test_util.h"

static const size_t sizes[] = {0, 1, 2, 3, 7, 33, 129, 257, 10001};

/* Sizes that break vector tails, workgroups and batches, for all three kernels. */
START_TEST(every_size_every_kernel)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {4242};
    camproj_camera cam = make_camera(&rng, CAM_BC14_TILT);
    for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
        size_t n = sizes[s];
        double *xyz = generate_points(&rng, &cam, n);
        camproj_input_view in = camproj_input_packed(xyz, n, 3, CAMPROJ_SCALAR_FLOAT64);
        projection ref = project_with(cpu, &cam, &in, n);
        projection got = project_with(gpu, &cam, &in, n);
        char label[64];
        snprintf(label, sizeof label, "projection, n = %zu", n);
        if (n > 0)
            compare_projections(label, &got, &ref, xyz, n, TOL_GPU_PROJECT_TILT_WIDE_PX);
        /* Back: the CPU's pixels and depths through both unprojections, then undistortion. */
        camproj_input_view pin = camproj_input_packed(ref.uv, n, 2, CAMPROJ_SCALAR_FLOAT64);
        camproj_input_view zin = camproj_input_packed(ref.depth, n, 1, CAMPROJ_SCALAR_FLOAT64);
        double *wg = malloc(3 * sizeof(double) * (n + 1)),
               *wc = malloc(3 * sizeof(double) * (n + 1));
        unsigned char *sg = malloc(n + 1), *sc = malloc(n + 1);
        camproj_unprojection_outputs og = {camproj_output_packed(wg, n, 3, CAMPROJ_SCALAR_FLOAT64),
                                           camproj_output_packed(sg, n, 1, CAMPROJ_SCALAR_UINT8)};
        camproj_unprojection_outputs oc = {camproj_output_packed(wc, n, 3, CAMPROJ_SCALAR_FLOAT64),
                                           camproj_output_packed(sc, n, 1, CAMPROJ_SCALAR_UINT8)};
        CK_OK(camproj_unproject_pixels(cpu, &cam, &pin, &zin, NULL, &oc, NULL));
        CK_OK(camproj_unproject_pixels(gpu, &cam, &pin, &zin, NULL, &og, NULL));
        err_stats e = err_begin("unprojection of the projections / conditioned bound");
        err_stats back = err_begin("  backward error");
        for (size_t i = 0; i < n; i++) {
            ck_assert_msg(sg[i] == sc[i], "n = %zu, pixel %zu: %s vs %s", n, i,
                          camproj_point_status_name(sg[i]), camproj_point_status_name(sc[i]));
            /* Only pixels inside the image: beyond it the lens folds and the inverse is
             * ill-conditioned (tolerances.h). */
            if (sc[i] == CAMPROJ_POINT_OK && ref.status[i] == CAMPROJ_POINT_OK) {
                double ideal[2];
                ideal_pixel_of(&cam, wc + 3 * i, ideal);
                err_add(&e,
                        sqrt(pow(wg[3 * i] - wc[3 * i], 2) + pow(wg[3 * i + 1] - wc[3 * i + 1], 2) +
                             pow(wg[3 * i + 2] - wc[3 * i + 2], 2)) *
                            cam.intrinsics.fx / ref.depth[i] /
                            forward_bound_px(&cam, NULL, &cam.intrinsics, ideal));
                err_add(&back, reprojection_px(&cam, wg + 3 * i, ref.uv + 2 * i));
            }
        }
        if (e.n > 0) {
            ERR_CHECK(e, 1.0);
            ERR_CHECK(back, TOL_GPU_INVERSE_BACKWARD_PX);
        }
        camproj_undistort_outputs ug = {camproj_output_packed(wg, n, 2, CAMPROJ_SCALAR_FLOAT64),
                                        camproj_output_packed(sg, n, 1, CAMPROJ_SCALAR_UINT8)};
        camproj_undistort_outputs uc = {camproj_output_packed(wc, n, 2, CAMPROJ_SCALAR_FLOAT64),
                                        camproj_output_packed(sc, n, 1, CAMPROJ_SCALAR_UINT8)};
        camproj_undistort_options opt = {NULL, NULL, &cam.intrinsics};
        CK_OK(camproj_undistort_pixels(cpu, &cam, &pin, &opt, &uc, NULL));
        CK_OK(camproj_undistort_pixels(gpu, &cam, &pin, &opt, &ug, NULL));
        e = err_begin("undistortion of the projections / conditioned bound");
        back = err_begin("  backward error");
        for (size_t i = 0; i < n; i++) {
            ck_assert_uint_eq(sg[i], sc[i]);
            if (sc[i] == CAMPROJ_POINT_OK && ref.status[i] == CAMPROJ_POINT_OK) {
                err_add(&e, hypot(wg[2 * i] - wc[2 * i], wg[2 * i + 1] - wc[2 * i + 1]) /
                                forward_bound_px(&cam, NULL, &cam.intrinsics, wc + 2 * i));
                err_add(&back, undistort_backward_px(&cam, NULL, &cam.intrinsics, wg + 2 * i,
                                                     ref.uv + 2 * i));
            }
        }
        if (e.n > 0) {
            ERR_CHECK(e, 1.0);
            ERR_CHECK(back, TOL_GPU_INVERSE_BACKWARD_PX);
        }
        free(wg), free(wc), free(sg), free(sc);
        projection_free(&ref);
        projection_free(&got);
        free(xyz);
    }
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

/* 12 million points, 144 MiB of float32 input: more than lavapipe's 128 MiB storage
 * buffer range, so every path chunks: host import (aligned), staging (misaligned copy of
 * the same points) and resident points. */
START_TEST(input_larger_than_128_mib)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {12};
    camproj_camera cam = make_camera(&rng, CAM_BC5);
    const size_t n = 12000000;
    float *xyz = malloc(3 * sizeof(float) * n);
    ck_assert_ptr_nonnull(xyz);
    /* Fast generation: a grid of directions at varied depths (boundary-free by the same
     * margins as generate_point, checked on the CPU results below). */
    for (size_t i = 0; i < n; i++) {
        double z = 1 + (double)(i % 1901) * 0.01;
        camproj_vec3 c = {((double)(i % 2003) / 2003.0 - 0.5) * 1.6 * z,
                          ((double)(i % 1499) / 1499.0 - 0.5) * 1.2 * z, z};
        if (i % 1000003 == 7)
            c.z = -2;
        camproj_vec3 w;
        CK_OK(camproj_camera_to_world(&cam.extrinsics, c, &w));
        xyz[3 * i] = (float)w.x;
        xyz[3 * i + 1] = (float)w.y;
        xyz[3 * i + 2] = (float)w.z;
    }
    camproj_input_view in = camproj_input_packed(xyz, n, 3, CAMPROJ_SCALAR_FLOAT32);
    ck_assert(3 * sizeof(float) * n > ((size_t)128 << 20));
    float *uv_c = malloc(2 * sizeof(float) * n), *uv_g = malloc(2 * sizeof(float) * n);
    unsigned char *st_c = malloc(n), *st_g = malloc(n);
    camproj_projection_outputs oc = {camproj_output_packed(uv_c, n, 2, CAMPROJ_SCALAR_FLOAT32),
                                     {0},
                                     camproj_output_packed(st_c, n, 1, CAMPROJ_SCALAR_UINT8)};
    camproj_projection_outputs og = {camproj_output_packed(uv_g, n, 2, CAMPROJ_SCALAR_FLOAT32),
                                     {0},
                                     camproj_output_packed(st_g, n, 1, CAMPROJ_SCALAR_UINT8)};
    camproj_point_counts cc, cg;
    CK_OK(camproj_project_points(cpu, &cam, &in, &oc, &cc));

    /* A copy shifted by one byte cannot be imported or read as words: it is staged. */
    unsigned char *shifted = malloc(3 * sizeof(float) * n + 1);
    memcpy(shifted + 1, xyz, 3 * sizeof(float) * n);
    camproj_input_view in_staged = {shifted + 1, n, 3 * sizeof(float), CAMPROJ_SCALAR_FLOAT32};
    camproj_resident_points *res = NULL;
    CK_OK(camproj_resident_points_create(gpu, &in, &res));
    ck_assert_uint_eq(camproj_resident_points_count(res), n);

    const char *paths[3] = {"imported or staged by alignment", "staged", "resident"};
    for (int path = 0; path < 3; path++) {
        memset(st_g, 0xff, n);
        if (path == 0)
            CK_OK(camproj_project_points(gpu, &cam, &in, &og, &cg));
        else if (path == 1)
            CK_OK(camproj_project_points(gpu, &cam, &in_staged, &og, &cg));
        else
            CK_OK(camproj_project_points_resident(gpu, &cam, res, &og, &cg));
        err_stats e = err_begin(paths[path]);
        size_t near_edge = 0;
        for (size_t i = 0; i < n; i++) {
            if (st_g[i] != st_c[i]) {
                /* Only a point within rounding of the image border may differ. */
                double u = uv_c[2 * i], v = uv_c[2 * i + 1];
                bool edge = fabs(u + 0.5) < 1e-2 || fabs(u - (IMAGE_W - 0.5)) < 1e-2 ||
                            fabs(v + 0.5) < 1e-2 || fabs(v - (IMAGE_H - 0.5)) < 1e-2;
                ck_assert_msg(edge, "%s: point %zu is %s on the GPU, %s on the CPU", paths[path], i,
                              camproj_point_status_name(st_g[i]),
                              camproj_point_status_name(st_c[i]));
                near_edge++;
                continue;
            }
            if (st_c[i] == CAMPROJ_POINT_OK && (i % 7) == 0)
                err_add(&e, hypot((double)uv_g[2 * i] - uv_c[2 * i],
                                  (double)uv_g[2 * i + 1] - uv_c[2 * i + 1]));
        }
        ck_assert_msg(near_edge < 10, "%zu border points differ", near_edge);
        ERR_CHECK(e, TOL_GPU_PROJECT_PX);
        ck_assert_uint_eq(cg.counts[CAMPROJ_POINT_BEHIND_CAMERA],
                          cc.counts[CAMPROJ_POINT_BEHIND_CAMERA]);
    }
    camproj_resident_points_destroy(res);
    free(shifted), free(xyz), free(uv_c), free(uv_g), free(st_c), free(st_g);
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

/* Resident points give exactly what the same float32 points give through a normal call,
 * frame after frame with different cameras. */
START_TEST(resident_points_match_calls)
{
    camproj_context *gpu = vulkan_context();
    test_rng rng = {31};
    camproj_camera cam = make_camera(&rng, CAM_BC8);
    const size_t n = 50000;
    double *xyz = generate_points(&rng, &cam, n);
    float *f = malloc(3 * sizeof(float) * n);
    for (size_t i = 0; i < 3 * n; i++)
        f[i] = (float)xyz[i];
    camproj_input_view in = camproj_input_packed(f, n, 3, CAMPROJ_SCALAR_FLOAT32);
    camproj_resident_points *res = NULL;
    CK_OK(camproj_resident_points_create(gpu, &in, &res));
    for (int frame = 0; frame < 3; frame++) {
        camproj_camera c = make_camera(&rng, frame == 1 ? CAM_KB : CAM_BC8);
        float *a = malloc(2 * sizeof(float) * n), *b = malloc(2 * sizeof(float) * n);
        unsigned char *sa = malloc(n), *sb = malloc(n);
        camproj_projection_outputs oa = {camproj_output_packed(a, n, 2, CAMPROJ_SCALAR_FLOAT32),
                                         {0},
                                         camproj_output_packed(sa, n, 1, CAMPROJ_SCALAR_UINT8)};
        camproj_projection_outputs ob = {camproj_output_packed(b, n, 2, CAMPROJ_SCALAR_FLOAT32),
                                         {0},
                                         camproj_output_packed(sb, n, 1, CAMPROJ_SCALAR_UINT8)};
        CK_OK(camproj_project_points(gpu, &c, &in, &oa, NULL));
        CK_OK(camproj_project_points_resident(gpu, &c, res, &ob, NULL));
        ck_assert(memcmp(sa, sb, n) == 0);
        for (size_t i = 0; i < 2 * n; i++)
            ck_assert((isnan(a[i]) && isnan(b[i])) || a[i] == b[i]);
        free(a), free(b), free(sa), free(sb);
    }
    /* Resident points belong to their context. */
    camproj_context *cpu = cpu_context(1);
    float uv[2];
    camproj_projection_outputs o1 = {
        camproj_output_packed(uv, 1, 2, CAMPROJ_SCALAR_FLOAT32), {0}, {0}};
    CK_STATUS(camproj_project_points_resident(cpu, &cam, res, &o1, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    /* Too small an output is refused before anything runs. */
    CK_STATUS(camproj_project_points_resident(gpu, &cam, res, &o1, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_resident_points_destroy(res);
    camproj_resident_points_destroy(NULL);
    ck_assert_uint_eq(camproj_resident_points_count(NULL), 0);
    camproj_resident_points *empty = NULL;
    camproj_input_view none = {NULL, 0, 12, CAMPROJ_SCALAR_FLOAT32};
    CK_OK(camproj_resident_points_create(gpu, &none, &empty));
    camproj_projection_outputs o0 = {{NULL, 0, 8, CAMPROJ_SCALAR_FLOAT32}, {0}, {0}};
    CK_OK(camproj_project_points_resident(gpu, &cam, empty, &o0, NULL));
    camproj_resident_points_destroy(empty);
    camproj_context_destroy(cpu);
    free(f), free(xyz);
    vulkan_context_done(gpu);
}
END_TEST

/* Resident points in device memory the host cannot map (a discrete GPU without resizable
 * BAR, forced with CAMPROJ_TEST_VULKAN_FAULT=unmapped): the upload goes through a staging
 * copy, across more than one segment, and projects exactly as a normal call. */
START_TEST(resident_points_through_staging_upload)
{
    setenv("CAMPROJ_TEST_VULKAN_FAULT", "unmapped", 1);
    camproj_context *gpu = vulkan_context();
    unsetenv("CAMPROJ_TEST_VULKAN_FAULT");
    test_rng rng = {313};
    camproj_camera cam = make_camera(&rng, CAM_BC5);
    const size_t n = 12000000; /* two segments of lavapipe's 128 MiB range */
    float *f = malloc(3 * sizeof(float) * n);
    ck_assert_ptr_nonnull(f);
    for (size_t i = 0; i < n; i++) {
        double z = 1 + (double)(i % 1901) * 0.01;
        camproj_vec3 c = {((double)(i % 2003) / 2003.0 - 0.5) * 1.6 * z,
                          ((double)(i % 1499) / 1499.0 - 0.5) * 1.2 * z, z},
                     w;
        CK_OK(camproj_camera_to_world(&cam.extrinsics, c, &w));
        f[3 * i] = (float)w.x, f[3 * i + 1] = (float)w.y, f[3 * i + 2] = (float)w.z;
    }
    camproj_input_view in = camproj_input_packed(f, n, 3, CAMPROJ_SCALAR_FLOAT32);
    camproj_resident_points *res = NULL;
    CK_OK(camproj_resident_points_create(gpu, &in, &res));
    float *a = malloc(2 * sizeof(float) * n), *b = malloc(2 * sizeof(float) * n);
    unsigned char *sa = malloc(n), *sb = malloc(n);
    camproj_projection_outputs oa = {camproj_output_packed(a, n, 2, CAMPROJ_SCALAR_FLOAT32),
                                     {0},
                                     camproj_output_packed(sa, n, 1, CAMPROJ_SCALAR_UINT8)};
    camproj_projection_outputs ob = {camproj_output_packed(b, n, 2, CAMPROJ_SCALAR_FLOAT32),
                                     {0},
                                     camproj_output_packed(sb, n, 1, CAMPROJ_SCALAR_UINT8)};
    CK_OK(camproj_project_points(gpu, &cam, &in, &oa, NULL));
    CK_OK(camproj_project_points_resident(gpu, &cam, res, &ob, NULL));
    ck_assert(memcmp(sa, sb, n) == 0);
    ck_assert(memcmp(a, b, 2 * sizeof(float) * n) == 0);
    camproj_resident_points_destroy(res);
    free(f), free(a), free(b), free(sa), free(sb);
    vulkan_context_done(gpu);
}
END_TEST

/* Undistortion maps on the GPU against the CPU reference: lens models, R and a new K,
 * planar and interleaved, padded rows, odd sizes and a map over 128 MiB (chunked by rows).
 * Statuses must match except for pixels whose ray lies within rounding of the lens
 * domain's edge. */
static void gpu_map_case(camproj_context *gpu, camproj_context *cpu, const camproj_camera *cam,
                         const camproj_map_options *opt, uint32_t w, uint32_t h, bool planar,
                         size_t pad, double tol, const char *what)
{
    size_t n = (size_t)w * h;
    size_t stride = (planar ? 4 : 8) * (size_t)w + pad;
    float *ref = malloc(2 * sizeof(float) * n);
    unsigned char *sref = malloc(n), *sg = malloc(n);
    unsigned char *a = calloc(stride, h), *b = planar ? calloc(stride, h) : NULL;
    ck_assert(ref && sref && sg && a && (!planar || b));
    camproj_map_outputs oc = {{ref, w, h, 8 * (size_t)w, 2, CAMPROJ_PIXEL_F32},
                              {0},
                              {0},
                              {sref, w, h, w, 1, CAMPROJ_PIXEL_U8}};
    CK_OK(camproj_undistort_map(cpu, cam, opt, &oc, NULL));
    camproj_map_outputs og;
    memset(&og, 0, sizeof og);
    if (planar) {
        og.x = (camproj_image_view){a, w, h, stride, 1, CAMPROJ_PIXEL_F32};
        og.y = (camproj_image_view){b, w, h, stride, 1, CAMPROJ_PIXEL_F32};
    } else {
        og.xy = (camproj_image_view){a, w, h, stride, 2, CAMPROJ_PIXEL_F32};
    }
    og.status = (camproj_image_view){sg, w, h, w, 1, CAMPROJ_PIXEL_U8};
    CK_OK(camproj_undistort_map(gpu, cam, opt, &og, NULL));
    char label[96];
    snprintf(label, sizeof label, "gpu vs cpu map: %s %ux%u", what, w, h);
    err_stats e = err_begin(label);
    size_t edge = 0;
    const camproj_intrinsics *k = opt->new_intrinsics ? opt->new_intrinsics : &cam->intrinsics;
    for (uint32_t y = 0; y < h; y++) {
        const float *ra = (const float *)(a + y * stride),
                    *rb = b ? (const float *)(b + y * stride) : NULL;
        for (uint32_t x = 0; x < w; x++) {
            size_t i = (size_t)y * w + x;
            double gx = planar ? ra[x] : ra[2 * x], gy = planar ? rb[x] : ra[2 * x + 1];
            if (sg[i] != sref[i]) {
                double ny = (y - k->cy) / k->fy, nx = (x - k->cx - k->skew * ny) / k->fx;
                double ray[3] = {nx, ny, 1};
                if (opt->rectification) {
                    camproj_mat3 inv;
                    CK_OK(camproj_mat3_inverse(*opt->rectification, &inv));
                    double q[3];
                    for (int r = 0; r < 3; r++)
                        q[r] = inv.m[r][0] * ray[0] + inv.m[r][1] * ray[1] + inv.m[r][2] * ray[2];
                    memcpy(ray, q, sizeof q);
                }
                double rr = hypot(ray[0] / ray[2], ray[1] / ray[2]);
                double vr = test_valid_radius(&cam->distortion);
                ck_assert_msg(fabs(rr - vr) < 1e-3 * vr,
                              "%s: pixel (%u, %u) is %s on the GPU, %s "
                              "on the CPU",
                              label, x, y, camproj_point_status_name(sg[i]),
                              camproj_point_status_name(sref[i]));
                edge++;
                continue;
            }
            /* The bound holds for sources inside the camera's image, the only ones remap
             * reads; farther out (wide new views, strong lenses) float error grows. */
            bool inside = ref[2 * i] >= -0.5 && ref[2 * i] < cam->image_width - 0.5 &&
                          ref[2 * i + 1] >= -0.5 && ref[2 * i + 1] < cam->image_height - 0.5;
            if (sref[i] == CAMPROJ_POINT_OK && inside)
                err_add(&e, hypot(gx - ref[2 * i], gy - ref[2 * i + 1]));
            else if (sref[i] != CAMPROJ_POINT_OK)
                ck_assert(isnan(gx) && isnan(gy));
        }
        for (size_t p = (planar ? 4 : 8) * (size_t)w; p < stride; p++)
            ck_assert_uint_eq(a[y * stride + p], 0); /* padding untouched (calloc-like below) */
    }
    if (e.n)
        ERR_CHECK(e, tol);
    ck_assert_msg(edge <= n / 1000 + 8, "%zu domain-edge differences", edge);
    free(ref), free(sref), free(sg), free(a), free(b);
}

START_TEST(maps_match_cpu)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {1234};
    camproj_mat3 R;
    CK_OK(camproj_rotation_from_rvec(rng_rvec(&rng, 0.05), &R));
    static const camera_kind kinds[] = {CAM_BC5, CAM_BC14_TILT, CAM_KB, CAM_BC5_FOLDING, CAM_WEAK};
    for (size_t c = 0; c < sizeof kinds / sizeof kinds[0]; c++) {
        camproj_camera cam = make_camera(&rng, kinds[c]);
        camproj_intrinsics nk = cam.intrinsics;
        nk.fx *= 0.7, nk.fy *= 0.7;
        camproj_map_options opt = {c % 2 ? &R : NULL, &nk, CAMPROJ_VIEW_PINHOLE};
        double tol = TOL_GPU_MAP_PX;
        gpu_map_case(gpu, cpu, &cam, &opt, 1, 1, false, 0, tol, kind_names[kinds[c]]);
        gpu_map_case(gpu, cpu, &cam, &opt, 7, 3, true, 4, tol, kind_names[kinds[c]]);
        gpu_map_case(gpu, cpu, &cam, &opt, 1921, 1081, c % 2 == 0, c % 2 ? 0 : 12, tol,
                     kind_names[kinds[c]]);
    }
    /* 5000 x 3500 interleaved = 140 MB: more than lavapipe's 128 MiB range. */
    camproj_camera cam = make_camera(&rng, CAM_BC5);
    camproj_map_options opt = {&R, NULL, CAMPROJ_VIEW_PINHOLE};
    gpu_map_case(gpu, cpu, &cam, &opt, 5000, 3500, false, 0, TOL_GPU_MAP_PX, "bc 5, large");
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

/* Bad input is refused on the Vulkan backend exactly as on the CPU, with nothing written. */
START_TEST(bad_input_writes_nothing)
{
    camproj_context *gpu = vulkan_context();
    test_rng rng = {5};
    camproj_camera cam = make_camera(&rng, CAM_BC5);
    double pts[3 * 64];
    for (int i = 0; i < 3 * 64; i++)
        pts[i] = 1.0 + i;
    double uv[2 * 64];
    unsigned char st[64];
    memset(uv, 0x5a, sizeof uv);
    memset(st, 0x5a, sizeof st);
    camproj_input_view in = camproj_input_packed(pts, 64, 3, CAMPROJ_SCALAR_FLOAT64);
    /* Pixels overlapping the input. */
    camproj_projection_outputs overlap = {
        camproj_output_packed(pts + 2, 64, 2, CAMPROJ_SCALAR_FLOAT64), {0}, {0}};
    CK_STATUS(camproj_project_points(gpu, &cam, &in, &overlap, NULL), CAMPROJ_ERROR_BUFFER_OVERLAP);
    ck_assert(pts[2] == 3.0);
    camproj_projection_outputs small = {camproj_output_packed(uv, 63, 2, CAMPROJ_SCALAR_FLOAT64),
                                        {0},
                                        camproj_output_packed(st, 64, 1, CAMPROJ_SCALAR_UINT8)};
    CK_STATUS(camproj_project_points(gpu, &cam, &in, &small, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_camera bad = cam;
    bad.intrinsics.fx = 0;
    camproj_projection_outputs ok = {camproj_output_packed(uv, 64, 2, CAMPROJ_SCALAR_FLOAT64),
                                     {0},
                                     camproj_output_packed(st, 64, 1, CAMPROJ_SCALAR_UINT8)};
    CK_STATUS(camproj_project_points(gpu, &bad, &in, &ok, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_input_view huge = {pts, SIZE_MAX / 8, 24, CAMPROJ_SCALAR_FLOAT64};
    CK_STATUS(camproj_project_points(gpu, &cam, &huge, &ok, NULL), CAMPROJ_ERROR_SIZE_OVERFLOW);
    for (size_t i = 0; i < sizeof st; i++)
        ck_assert_uint_eq(st[i], 0x5a);
    unsigned char *b = (unsigned char *)uv;
    for (size_t i = 0; i < sizeof uv; i++)
        ck_assert_uint_eq(b[i], 0x5a);
    CK_STATUS(camproj_resident_points_create(gpu, NULL, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_resident_points *r = (camproj_resident_points *)1;
    CK_STATUS(camproj_resident_points_create(gpu, &huge, &r), CAMPROJ_ERROR_SIZE_OVERFLOW);
    ck_assert_ptr_null(r);
    vulkan_context_done(gpu);
}
END_TEST

typedef struct worker {
    camproj_context *gpu;
    camproj_camera cam;
    size_t n;
    double *xyz;
    projection ref;
    int ok;
} worker;

static void *work(void *arg)
{
    worker *w = arg;
    camproj_input_view in = camproj_input_packed(w->xyz, w->n, 3, CAMPROJ_SCALAR_FLOAT64);
    w->ok = 1;
    for (int rep = 0; rep < 4 && w->ok; rep++) {
        double *uv = malloc(2 * sizeof(double) * w->n);
        unsigned char *st = malloc(w->n);
        camproj_projection_outputs out = {
            camproj_output_packed(uv, w->n, 2, CAMPROJ_SCALAR_FLOAT64),
            {0},
            camproj_output_packed(st, w->n, 1, CAMPROJ_SCALAR_UINT8)};
        if (camproj_project_points(w->gpu, &w->cam, &in, &out, NULL) != CAMPROJ_OK)
            w->ok = 0;
        for (size_t i = 0; i < w->n && w->ok; i++) {
            if (st[i] != w->ref.status[i])
                w->ok = 0;
            else if (st[i] == CAMPROJ_POINT_OK &&
                     hypot(uv[2 * i] - w->ref.uv[2 * i], uv[2 * i + 1] - w->ref.uv[2 * i + 1]) >
                         TOL_GPU_PROJECT_TILT_WIDE_PX)
                w->ok = 0;
        }
        free(uv);
        free(st);
    }
    return NULL;
}

/* One context, four threads, different cameras and sizes at once. */
START_TEST(concurrent_calls_on_one_context)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(1);
    test_rng rng = {77};
    enum { T = 4 };
    worker w[T];
    pthread_t th[T];
    static const camera_kind kinds[T] = {CAM_BC5, CAM_KB, CAM_BC14_TILT, CAM_WEAK};
    for (int t = 0; t < T; t++) {
        w[t].gpu = gpu;
        w[t].cam = make_camera(&rng, kinds[t]);
        w[t].n = 30000 + 7919 * (size_t)t;
        w[t].xyz = generate_points(&rng, &w[t].cam, w[t].n);
        camproj_input_view in = camproj_input_packed(w[t].xyz, w[t].n, 3, CAMPROJ_SCALAR_FLOAT64);
        w[t].ref = project_with(cpu, &w[t].cam, &in, w[t].n);
    }
    for (int t = 0; t < T; t++)
        ck_assert_int_eq(pthread_create(&th[t], NULL, work, &w[t]), 0);
    for (int t = 0; t < T; t++)
        pthread_join(th[t], NULL);
    for (int t = 0; t < T; t++) {
        ck_assert_msg(w[t].ok, "thread %d got wrong results", t);
        projection_free(&w[t].ref);
        free(w[t].xyz);
    }
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST


int main(void)
{
    Suite *s = suite_create("vulkan bulk");
    TCase *bulk = tcase_create("bulk");
    tcase_add_test(bulk, every_size_every_kernel);
    tcase_add_test(bulk, input_larger_than_128_mib);
    tcase_add_test(bulk, resident_points_match_calls);
    TEST_ADD_HOOKED(bulk, resident_points_through_staging_upload);
    tcase_add_test(bulk, maps_match_cpu);
    tcase_add_test(bulk, bad_input_writes_nothing);
    tcase_add_test(bulk, concurrent_calls_on_one_context);
    tcase_set_timeout(bulk, 600);
    suite_add_tcase(s, bulk);
    return vk_run_suite(s);
}
