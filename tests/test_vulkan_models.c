/* The Vulkan kernels against the CPU reference, model by model: projection of every
 * camera model (float32 and float64, packed and strided), the special points' statuses,
 * unprojection and undistortion with their backward errors. */
#include "vk_test_util.h"
#include "wide_angle_lenses.h"

/* Every camera model, float64 and float32 arrays, packed and strided. */
START_TEST(projection_every_model)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {0x51ab + (uint64_t)_i};
    camera_kind kind = (camera_kind)_i;
    camproj_camera cam = make_camera(&rng, kind);
    const size_t n = 20000;
    double *xyz = generate_points(&rng, &cam, n);
    camproj_input_view in = camproj_input_packed(xyz, n, 3, CAMPROJ_SCALAR_FLOAT64);
    projection ref = project_with(cpu, &cam, &in, n);
    projection got = project_with(gpu, &cam, &in, n);
    double tol = kind == CAM_BC14_TILT ? TOL_GPU_PROJECT_TILT_WIDE_PX : TOL_GPU_PROJECT_PX;
    compare_projections(kind_names[kind], &got, &ref, xyz, n, tol);
    projection_free(&got);

    /* float32 lidar-style records { x, y, z, intensity } in, float32 pixels out into the
     * fields of an output record, status bytes strided too. */
    typedef struct {
        float x, y, z, intensity;
    } lidar;
    typedef struct {
        float u, v, depth;
        unsigned char status, pad[3];
    } result;
    lidar *rec = malloc(n * sizeof *rec);
    result *res = malloc(n * sizeof *res);
    for (size_t i = 0; i < n; i++)
        rec[i] = (lidar){(float)xyz[3 * i], (float)xyz[3 * i + 1], (float)xyz[3 * i + 2], 1.0f};
    camproj_input_view in32 = {rec, n, sizeof *rec, CAMPROJ_SCALAR_FLOAT32};
    /* The CPU reference of the float32 input is the projection of those same floats. */
    double *xyz32 = malloc(3 * sizeof(double) * n);
    for (size_t i = 0; i < n; i++) {
        xyz32[3 * i] = rec[i].x;
        xyz32[3 * i + 1] = rec[i].y;
        xyz32[3 * i + 2] = rec[i].z;
    }
    camproj_input_view in64 = camproj_input_packed(xyz32, n, 3, CAMPROJ_SCALAR_FLOAT64);
    projection_free(&ref);
    ref = project_with(cpu, &cam, &in64, n);
    camproj_projection_outputs out = {{&res[0].u, n, sizeof *res, CAMPROJ_SCALAR_FLOAT32},
                                      {&res[0].depth, n, sizeof *res, CAMPROJ_SCALAR_FLOAT32},
                                      {&res[0].status, n, sizeof *res, CAMPROJ_SCALAR_UINT8}};
    camproj_point_counts counts;
    CK_OK(camproj_project_points(gpu, &cam, &in32, &out, &counts));
    projection g32 = {malloc(2 * sizeof(double) * n), malloc(sizeof(double) * n), malloc(n),
                      counts};
    for (size_t i = 0; i < n; i++) {
        g32.uv[2 * i] = res[i].u;
        g32.uv[2 * i + 1] = res[i].v;
        g32.depth[i] = res[i].depth;
        g32.status[i] = res[i].status;
        ck_assert(rec[i].intensity == 1.0f); /* input untouched */
    }
    char label[64];
    snprintf(label, sizeof label, "%s, float32 records", kind_names[kind]);
    compare_projections(label, &g32, &ref, xyz32, n, tol);
    projection_free(&g32);
    projection_free(&ref);
    free(xyz32);
    free(rec);
    free(res);
    free(xyz);
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

/* The exact special inputs of the issue, on a folding lens, status by status. */
START_TEST(projection_special_points)
{
    camproj_context *gpu = vulkan_context();
    camproj_camera cam = special_camera();
    const unsigned char *expect = special_expect;
    enum { N = SPECIAL_POINTS };
    camproj_input_view in = camproj_input_packed(special_points, N, 3, CAMPROJ_SCALAR_FLOAT64);
    projection p = project_with(gpu, &cam, &in, N);
    for (int i = 0; i < N; i++)
        ck_assert_msg(p.status[i] == expect[i], "point %d: %s, expected %s", i,
                      camproj_point_status_name(p.status[i]), camproj_point_status_name(expect[i]));
    ck_assert(p.depth[2] == -1.0 && isnan(p.uv[4]) && isnan(p.uv[10]) && isnan(p.depth[3]));
    ck_assert_uint_eq(p.counts.counts[CAMPROJ_POINT_BEHIND_CAMERA], 2);
    ck_assert_uint_eq(p.counts.counts[CAMPROJ_POINT_OK], 2);
    projection_free(&p);
    vulkan_context_done(gpu);
}
END_TEST

/* Unprojection of pixels with depths, every model; compared as the pixel distance the
 * world-point difference makes at that depth. */
START_TEST(unprojection_every_model)
{
    camera_kind kind = (camera_kind)_i;
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {0x77 + (uint64_t)_i};
    camproj_camera cam = make_camera(&rng, kind);
    const size_t n = 10000;
    double *px = malloc(2 * sizeof(double) * n), *z = malloc(sizeof(double) * n);
    for (size_t i = 0; i < n; i++) {
        px[2 * i] = rng_uniform(&rng, 0, IMAGE_W - 1);
        px[2 * i + 1] = rng_uniform(&rng, 0, IMAGE_H - 1);
        z[i] = rng_uniform(&rng, 1, 20);
        if (i % 31 == 4)
            z[i] = -1;
        if (i % 31 == 9)
            px[2 * i] = NAN;
    }
    double *wg = malloc(3 * sizeof(double) * n), *wc = malloc(3 * sizeof(double) * n);
    unsigned char *sg = malloc(n), *sc = malloc(n);
    camproj_input_view pin = camproj_input_packed(px, n, 2, CAMPROJ_SCALAR_FLOAT64);
    camproj_input_view zin = camproj_input_packed(z, n, 1, CAMPROJ_SCALAR_FLOAT64);
    camproj_unprojection_outputs og = {camproj_output_packed(wg, n, 3, CAMPROJ_SCALAR_FLOAT64),
                                       camproj_output_packed(sg, n, 1, CAMPROJ_SCALAR_UINT8)};
    camproj_unprojection_outputs oc = {camproj_output_packed(wc, n, 3, CAMPROJ_SCALAR_FLOAT64),
                                       camproj_output_packed(sc, n, 1, CAMPROJ_SCALAR_UINT8)};
    CK_OK(camproj_unproject_pixels(cpu, &cam, &pin, &zin, NULL, &oc, NULL));
    CK_OK(camproj_unproject_pixels(gpu, &cam, &pin, &zin, NULL, &og, NULL));
    char label[96], label2[96];
    snprintf(label, sizeof label, "gpu vs cpu unprojection / conditioned bound: %s",
             kind_names[kind]);
    snprintf(label2, sizeof label2, "  backward error: %s", kind_names[kind]);
    err_stats e = err_begin(label);
    err_stats back = err_begin(label2);
    double f = is_projective(&cam) ? fmax(cam.intrinsics.fx, cam.intrinsics.fy) : 400;
    for (size_t i = 0; i < n; i++) {
        ck_assert_msg(sg[i] == sc[i], "%s: pixel %zu is %s on the GPU, %s on the CPU",
                      kind_names[kind], i, camproj_point_status_name(sg[i]),
                      camproj_point_status_name(sc[i]));
        if (sc[i] != CAMPROJ_POINT_OK) {
            ck_assert(isnan(wg[3 * i]));
            continue;
        }
        double d = sqrt(pow(wg[3 * i] - wc[3 * i], 2) + pow(wg[3 * i + 1] - wc[3 * i + 1], 2) +
                        pow(wg[3 * i + 2] - wc[3 * i + 2], 2));
        double scale = cam.model == CAMPROJ_CAMERA_PERSPECTIVE        ? f / z[i]
                       : cam.model == CAMPROJ_CAMERA_WEAK_PERSPECTIVE ? f / cam.reference_depth
                                                                      : f;
        double bound = TOL_GPU_INVERSE_FORWARD_PX;
        if (is_projective(&cam)) {
            double ideal[2];
            ideal_pixel_of(&cam, wc + 3 * i, ideal);
            bound = forward_bound_px(&cam, NULL, &cam.intrinsics, ideal);
        }
        err_add(&e, d * scale / bound);
        err_add(&back, reprojection_px(&cam, wg + 3 * i, px + 2 * i));
    }
    ERR_CHECK(e, 1.0);
    ERR_CHECK(back, TOL_GPU_INVERSE_BACKWARD_PX);
    free(px), free(z), free(wg), free(wc), free(sg), free(sc);
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

/* Undistortion of pixel arrays with rectification and a new camera matrix, lens models
 * only (an affine camera has no lens). Pixels beyond a folding lens's image must be
 * OUT_OF_DOMAIN on both backends. */
START_TEST(undistortion_every_lens)
{
    static const camera_kind kinds[] = {CAM_PINHOLE,     CAM_SKEW, CAM_BC4,  CAM_BC5,
                                        CAM_BC5_FOLDING, CAM_BC8,  CAM_BC12, CAM_BC14_TILT,
                                        CAM_KB,          CAM_WEAK};
    camera_kind kind = kinds[_i];
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {0x99 + (uint64_t)_i};
    camproj_camera cam = make_camera(&rng, kind);
    const size_t n = 10000;
    double *px = malloc(2 * sizeof(double) * n);
    double rd_edge = test_valid_distorted_radius(&cam.distortion);
    for (size_t i = 0; i < n;) {
        double u = rng_uniform(&rng, -400, IMAGE_W + 400),
               v = rng_uniform(&rng, -300, IMAGE_H + 300);
        /* Not within rounding of the distorted domain's edge (see near_boundary). */
        double y = (v - cam.intrinsics.cy) / cam.intrinsics.fy;
        double x = (u - cam.intrinsics.cx - cam.intrinsics.skew * y) / cam.intrinsics.fx;
        if (isfinite(rd_edge) && fabs(hypot(x, y) - rd_edge) < 2e-3 * rd_edge)
            continue;
        px[2 * i] = u;
        px[2 * i + 1] = i % 37 == 5 ? INFINITY : v;
        i++;
    }
    camproj_mat3 R;
    CK_OK(camproj_rotation_from_rvec(rng_rvec(&rng, 0.1), &R));
    camproj_intrinsics newk = cam.intrinsics;
    newk.fx *= 0.8;
    newk.fy *= 0.8;
    camproj_undistort_options opt = {NULL, &R, &newk};
    double *og = malloc(2 * sizeof(double) * n), *oc = malloc(2 * sizeof(double) * n);
    unsigned char *sg = malloc(n), *sc = malloc(n);
    camproj_input_view in = camproj_input_packed(px, n, 2, CAMPROJ_SCALAR_FLOAT64);
    camproj_undistort_outputs outg = {camproj_output_packed(og, n, 2, CAMPROJ_SCALAR_FLOAT64),
                                      camproj_output_packed(sg, n, 1, CAMPROJ_SCALAR_UINT8)};
    camproj_undistort_outputs outc = {camproj_output_packed(oc, n, 2, CAMPROJ_SCALAR_FLOAT64),
                                      camproj_output_packed(sc, n, 1, CAMPROJ_SCALAR_UINT8)};
    camproj_point_counts cg, cc;
    CK_OK(camproj_undistort_pixels(cpu, &cam, &in, &opt, &outc, &cc));
    CK_OK(camproj_undistort_pixels(gpu, &cam, &in, &opt, &outg, &cg));
    char label[96], label2[96];
    snprintf(label, sizeof label, "gpu vs cpu undistortion / conditioned bound: %s",
             kind_names[kind]);
    snprintf(label2, sizeof label2, "  backward error, pixels in the image: %s", kind_names[kind]);
    err_stats e = err_begin(label);
    err_stats back = err_begin(label2);
    for (size_t i = 0; i < n; i++) {
        ck_assert_msg(sg[i] == sc[i], "%s: pixel %zu (%.2f, %.2f) is %s on the GPU, %s on the CPU",
                      kind_names[kind], i, px[2 * i], px[2 * i + 1],
                      camproj_point_status_name(sg[i]), camproj_point_status_name(sc[i]));
        if (sc[i] == CAMPROJ_POINT_OK) {
            err_add(&e, hypot(og[2 * i] - oc[2 * i], og[2 * i + 1] - oc[2 * i + 1]) /
                            forward_bound_px(&cam, &R, &newk, oc + 2 * i));
            if (px[2 * i] >= 0 && px[2 * i] < IMAGE_W && px[2 * i + 1] >= 0 &&
                px[2 * i + 1] < IMAGE_H)
                err_add(&back, undistort_backward_px(&cam, &R, &newk, og + 2 * i, px + 2 * i));
        } else {
            ck_assert(isnan(og[2 * i]) && isnan(og[2 * i + 1]));
        }
    }
    ck_assert_uint_eq(cg.counts[CAMPROJ_POINT_NOT_CONVERGED],
                      cc.counts[CAMPROJ_POINT_NOT_CONVERGED]);
    if (kind == CAM_BC5_FOLDING)
        ck_assert_msg(cc.counts[CAMPROJ_POINT_OUT_OF_DOMAIN] > 0,
                      "the folding lens test must reach beyond the fold");
    ERR_CHECK(e, 1.0);
    ERR_CHECK(back, TOL_GPU_INVERSE_BACKWARD_PX);
    free(px), free(og), free(oc), free(sg), free(sc);
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

/* Fisheye angles up to 89 degrees off the axis, so that the projection's normalised radius
 * r = tan(theta) crosses tan(3 pi / 8) = 2.414, where the GPU's cp_atan takes its third
 * argument reduction (and the undistortion's cp_tan its reflection): both helpers over
 * their whole range, against the double-precision path. */
START_TEST(fisheye_wide_angles)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    double k[4] = {-0.02, 0.004, -0.001, 0.0002};
    camproj_distortion d;
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, k, 4, &d));
    camproj_intrinsics K = {400, 400, 0, 1000, 1000};
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&K, NULL, &d, 2000, 2000, &cam));
    const size_t n = 20000;
    test_rng rng = {0xfe};
    double *xyz = malloc(3 * sizeof(double) * n);
    size_t beyond = 0;
    for (size_t i = 0; i < n; i++) {
        double theta = rng_uniform(&rng, 0, 89.0 * M_PI / 180.0);
        double phi = rng_uniform(&rng, 0, 2 * M_PI), z = rng_uniform(&rng, 0.5, 5);
        double r = tan(theta);
        xyz[3 * i] = r * z * cos(phi), xyz[3 * i + 1] = r * z * sin(phi), xyz[3 * i + 2] = z;
        beyond += r > 2.414213562373095;
    }
    ck_assert_uint_gt(beyond, n / 5);
    camproj_input_view in = camproj_input_packed(xyz, n, 3, CAMPROJ_SCALAR_FLOAT64);
    projection pg = project_with(gpu, &cam, &in, n), pc = project_with(cpu, &cam, &in, n);
    ck_assert_uint_eq(pc.counts.counts[CAMPROJ_POINT_OK], n);
    compare_projections("fisheye to 89 degrees", &pg, &pc, xyz, n, TOL_GPU_PROJECT_PX);
    /* Back: the CPU's pixels undistorted to normalised points on both backends. */
    double *ng = malloc(2 * sizeof(double) * n), *nc = malloc(2 * sizeof(double) * n);
    unsigned char *sg = malloc(n), *sc = malloc(n);
    camproj_input_view pin = camproj_input_packed(pc.uv, n, 2, CAMPROJ_SCALAR_FLOAT64);
    camproj_undistort_outputs og = {camproj_output_packed(ng, n, 2, CAMPROJ_SCALAR_FLOAT64),
                                    camproj_output_packed(sg, n, 1, CAMPROJ_SCALAR_UINT8)};
    camproj_undistort_outputs oc = {camproj_output_packed(nc, n, 2, CAMPROJ_SCALAR_FLOAT64),
                                    camproj_output_packed(sc, n, 1, CAMPROJ_SCALAR_UINT8)};
    CK_OK(camproj_undistort_pixels(gpu, &cam, &pin, NULL, &og, NULL));
    CK_OK(camproj_undistort_pixels(cpu, &cam, &pin, NULL, &oc, NULL));
    err_stats angle = err_begin("gpu vs cpu undistortion, angle off the axis (rad)");
    for (size_t i = 0; i < n; i++) {
        ck_assert_int_eq(sg[i], sc[i]);
        if (sc[i] != CAMPROJ_POINT_OK)
            continue;
        double tg = atan(hypot(ng[2 * i], ng[2 * i + 1]));
        double tc = atan(hypot(nc[2 * i], nc[2 * i + 1]));
        err_add(&angle, fabs(tg - tc));
    }
    ERR_CHECK(angle, TOL_GPU_FISHEYE_ANGLE_RAD);
    projection_free(&pg), projection_free(&pc);
    free(xyz), free(ng), free(nc), free(sg), free(sc);
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

/* Strong wide-angle lenses: all 14 coefficients at several times the sizes of
 * random_brown_conrady, a tilted sensor, focal lengths of 1000-1400 px on a 4000 x 3000
 * image (corner radius about 2 in normalised units). Points come from pixels all over the
 * image, unprojected by the CPU, so the image's corners are reached. The float polynomial
 * and tilt magnify rounding most where the radius is largest, so the image's outer band
 * has a bound of its own (tolerances.h, TOL_GPU_STRONG_LENS_*). */
START_TEST(strong_wide_angle_lenses)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {0x5f0e};
    err_stats inner = err_begin("strong lenses, projection, inner image (px)");
    err_stats band = err_begin("strong lenses, projection, outer band and 2% beyond (px)");
    err_stats back = err_begin("strong lenses, undistortion backward error (px)");
    int cameras = 0;
    while (cameras < 32) {
        double f = rng_uniform(&rng, 1000, 1400);
        camproj_intrinsics k = {f, f * rng_uniform(&rng, 0.99, 1.01), 0,
                                rng_uniform(&rng, 1950, 2050), rng_uniform(&rng, 1450, 1550)};
        double c[14] = {rng_uniform(&rng, -0.4, 0.3),   rng_uniform(&rng, -0.2, 0.2),
                        rng_uniform(&rng, -5e-3, 5e-3), rng_uniform(&rng, -5e-3, 5e-3),
                        rng_uniform(&rng, -0.1, 0.1),   rng_uniform(&rng, -0.3, 0.3),
                        rng_uniform(&rng, -0.1, 0.1),   rng_uniform(&rng, -0.05, 0.05),
                        rng_uniform(&rng, -5e-3, 5e-3), rng_uniform(&rng, -2e-3, 2e-3),
                        rng_uniform(&rng, -5e-3, 5e-3), rng_uniform(&rng, -2e-3, 2e-3),
                        rng_uniform(&rng, -0.1, 0.1),   rng_uniform(&rng, -0.1, 0.1)};
        camproj_distortion d;
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, c, 14, &d));
        camproj_extrinsics e;
        CK_OK(camproj_rotation_from_rvec(rng_rvec(&rng, 3.0), &e.R));
        e.t = (camproj_vec3){rng_uniform(&rng, -0.5, 0.5), rng_uniform(&rng, -0.5, 0.5),
                             rng_uniform(&rng, -0.5, 0.5)};
        camproj_camera cam;
        CK_OK(camproj_camera_init_perspective(&k, &e, &d, IMAGE_W, IMAGE_H, &cam));
        enum { N = 4000 };
        double px[N][2], z[N], w[N][3];
        for (int i = 0; i < N; i++) {
            /* The image and 2% beyond its edges. */
            px[i][0] = rng_uniform(&rng, -0.02 * IMAGE_W, 1.02 * IMAGE_W);
            px[i][1] = rng_uniform(&rng, -0.02 * IMAGE_H, 1.02 * IMAGE_H);
            z[i] = rng_uniform(&rng, 1, 20);
        }
        unsigned char st[N];
        camproj_input_view pin = camproj_input_packed(px, N, 2, CAMPROJ_SCALAR_FLOAT64);
        camproj_input_view zin = camproj_input_packed(z, N, 1, CAMPROJ_SCALAR_FLOAT64);
        camproj_unprojection_outputs uo = {camproj_output_packed(w, N, 3, CAMPROJ_SCALAR_FLOAT64),
                                           camproj_output_packed(st, N, 1, CAMPROJ_SCALAR_UINT8)};
        CK_OK(camproj_unproject_pixels(cpu, &cam, &pin, &zin, NULL, &uo, NULL));
        /* A lens that folds inside the image is no wide-angle calibration: draw again. */
        size_t ok = 0;
        for (int i = 0; i < N; i++)
            ok += st[i] == CAMPROJ_POINT_OK;
        if (ok < N)
            continue;
        cameras++;
        camproj_input_view win = camproj_input_packed(w, N, 3, CAMPROJ_SCALAR_FLOAT64);
        projection ref = project_with(cpu, &cam, &win, N);
        projection got = project_with(gpu, &cam, &win, N);
        for (int i = 0; i < N; i++) {
            ck_assert_msg(got.status[i] == ref.status[i], "camera %d, point %d: %s vs %s", cameras,
                          i, camproj_point_status_name(got.status[i]),
                          camproj_point_status_name(ref.status[i]));
            /* Pixels within rounding of the border may swap OK / OUTSIDE_IMAGE; none is
             * drawn that close often enough to matter, and a swap fails the test above. */
            double err =
                hypot(got.uv[2 * i] - ref.uv[2 * i], got.uv[2 * i + 1] - ref.uv[2 * i + 1]);
            double bx = fmin(px[i][0], IMAGE_W - 1 - px[i][0]) / IMAGE_W;
            double by = fmin(px[i][1], IMAGE_H - 1 - px[i][1]) / IMAGE_H;
            err_add(fmin(bx, by) < 0.1 ? &band : &inner, err);
        }
        /* Undistortion of the same pixels back to ideal pixels, judged by the CPU. */
        double out[N][2];
        camproj_undistort_outputs o = {camproj_output_packed(out, N, 2, CAMPROJ_SCALAR_FLOAT64),
                                       camproj_output_packed(st, N, 1, CAMPROJ_SCALAR_UINT8)};
        camproj_undistort_options opt = {NULL, NULL, &cam.intrinsics};
        CK_OK(camproj_undistort_pixels(gpu, &cam, &pin, &opt, &o, NULL));
        for (int i = 0; i < N; i++) {
            ck_assert_uint_eq(st[i], CAMPROJ_POINT_OK);
            err_add(&back, undistort_backward_px(&cam, NULL, &cam.intrinsics, out[i], px[i]));
        }
        projection_free(&ref);
        projection_free(&got);
    }
    ERR_CHECK(inner, TOL_GPU_STRONG_LENS_PX);
    ERR_CHECK(band, TOL_GPU_STRONG_LENS_BAND_PX);
    ERR_CHECK(back, TOL_GPU_STRONG_LENS_BACKWARD_PX);
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

/* The scale float32 rounds a wide-angle pixel at: the pixel's own coordinates and its
 * offset from the principal point, fx d_x and fy d_y (both reach thousands of pixels). */
static double wide_scale(double u, double v, const camproj_intrinsics *k)
{
    return 1 + hypot(u, v) + hypot(u - k->cx, v - k->cy);
}

static double wide_error(const double *ref, const double *got, const camproj_intrinsics *k)
{
    return hypot(got[0] - ref[0], got[1] - ref[1]) / wide_scale(ref[0], ref[1], k);
}

static double wide_error_f(const float *ref, const float *got, const camproj_intrinsics *k)
{
    const double r[2] = {ref[0], ref[1]}, g[2] = {got[0], got[1]};
    return wide_error(r, g, k);
}

/* The wide-angle lenses on the GPU against the CPU: projection of rays all around the
 * domain (behind the camera's plane too) with the same statuses, unprojection and
 * undistortion of their pixels (the same statuses: OK in front, BEHIND_CAMERA behind),
 * and a map. Rays are kept off the decision boundaries float and double may see on either
 * side: the domain's edge, the camera's plane, and 20 focal lengths out. Errors relative
 * to wide_scale. */
START_TEST(wide_angle_lenses)
{
    const lens_case *l = &wide_lenses[_i];
#if CAMPROJ_TEST_SANITIZED
    /* Under the sanitizers one lens of each model (each is its own kernel variants). */
    if (_i > 0 && wide_lenses[_i - 1].model == l->model)
        return;
#endif
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {0xa11 + (uint64_t)_i};
    camproj_intrinsics k = {500, 505, 0.8, 2000, 1500};
    camproj_extrinsics e;
    CK_OK(camproj_rotation_from_rvec(rng_rvec(&rng, 3.0), &e.R));
    e.t = (camproj_vec3){rng_uniform(&rng, -0.5, 0.5), rng_uniform(&rng, -0.5, 0.5),
                         rng_uniform(&rng, -0.5, 0.5)};
    camproj_distortion d = lens_of(l);
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&k, &e, &d, IMAGE_W, IMAGE_H, &cam));
    double edge = valid_angle(&d);
#if CAMPROJ_TEST_SANITIZED
    enum { N = 1000 };
#else
    enum { N = 4000 };
#endif
    double *xyz = malloc(3 * sizeof(double) * N);
    camproj_vec3 *rays = malloc(sizeof(camproj_vec3) * N);
    for (size_t i = 0; i < N;) {
        double theta = rng_uniform(&rng, 0, fmin(M_PI, 1.1 * edge));
        if (fabs(theta - edge) < 2e-3 || fabs(theta - M_PI / 2) < 2e-3)
            continue;
        camproj_vec3 c = ray_at(theta, rng_uniform(&rng, -M_PI, M_PI), rng_uniform(&rng, 1, 20));
        camproj_vec3 w;
        CK_OK(camproj_camera_to_world(&e, c, &w));
        camproj_vec2 px;
        camproj_point_status st;
        CK_OK(camproj_project_point(&cam, w, &px, NULL, &st));
        bool valued = st == CAMPROJ_POINT_OK || st == CAMPROJ_POINT_OUTSIDE_IMAGE;
        if (valued && (hypot(px.x - k.cx, px.y - k.cy) > 20 * k.fx ||
                       fabs(px.x + 0.5) < 0.05 || fabs(px.x - IMAGE_W + 0.5) < 0.05 ||
                       fabs(px.y + 0.5) < 0.05 || fabs(px.y - IMAGE_H + 0.5) < 0.05))
            continue;
        xyz[3 * i] = w.x, xyz[3 * i + 1] = w.y, xyz[3 * i + 2] = w.z;
        rays[i++] = c;
    }
    camproj_input_view in = camproj_input_packed(xyz, N, 3, CAMPROJ_SCALAR_FLOAT64);
    projection ref = project_with(cpu, &cam, &in, N);
    projection got = project_with(gpu, &cam, &in, N);
    char label[128];
    snprintf(label, sizeof label, "%s: projection (relative)", l->name);
    err_stats proj = err_begin(label);
    double *px = malloc(2 * sizeof(double) * N), *z = malloc(sizeof(double) * N);
    size_t valued = 0;
    for (size_t i = 0; i < N; i++) {
        ck_assert_msg(got.status[i] == ref.status[i], "%s: point %zu is %s on the GPU, %s on the CPU",
                      l->name, i, camproj_point_status_name(got.status[i]),
                      camproj_point_status_name(ref.status[i]));
        bool ok = ref.status[i] == CAMPROJ_POINT_OK || ref.status[i] == CAMPROJ_POINT_OUTSIDE_IMAGE;
        if (ok)
            err_add(&proj, wide_error(ref.uv + 2 * i, got.uv + 2 * i, &k));
        /* The valued pixels, for the inverse operations; depth 1 for rays behind. */
        px[2 * valued] = ref.uv[2 * i], px[2 * valued + 1] = ref.uv[2 * i + 1];
        z[valued] = rays[i].z > 0 ? ref.depth[i] : 1.0;
        valued += ok;
    }
    ERR_CHECK(proj, TOL_GPU_WIDE_ANGLE_PROJECT_RELATIVE);
    ck_assert(valued > N / 2);
    /* Unprojection: the same statuses; the GPU's points reproject onto their pixels. */
    double *wg = malloc(3 * sizeof(double) * valued), *wc = malloc(3 * sizeof(double) * valued);
    unsigned char *sg = malloc(valued), *sc = malloc(valued);
    camproj_input_view pin = camproj_input_packed(px, valued, 2, CAMPROJ_SCALAR_FLOAT64);
    camproj_input_view zin = camproj_input_packed(z, valued, 1, CAMPROJ_SCALAR_FLOAT64);
    camproj_unprojection_outputs og = {camproj_output_packed(wg, valued, 3, CAMPROJ_SCALAR_FLOAT64),
                                       camproj_output_packed(sg, valued, 1, CAMPROJ_SCALAR_UINT8)};
    camproj_unprojection_outputs oc = {camproj_output_packed(wc, valued, 3, CAMPROJ_SCALAR_FLOAT64),
                                       camproj_output_packed(sc, valued, 1, CAMPROJ_SCALAR_UINT8)};
    CK_OK(camproj_unproject_pixels(cpu, &cam, &pin, &zin, NULL, &oc, NULL));
    CK_OK(camproj_unproject_pixels(gpu, &cam, &pin, &zin, NULL, &og, NULL));
    snprintf(label, sizeof label, "%s: unprojection backward error (relative)", l->name);
    err_stats back = err_begin(label);
    for (size_t i = 0; i < valued; i++) {
        ck_assert_msg(sg[i] == sc[i], "%s: pixel %zu is %s on the GPU, %s on the CPU", l->name, i,
                      camproj_point_status_name(sg[i]), camproj_point_status_name(sc[i]));
        ck_assert(sc[i] == CAMPROJ_POINT_OK || sc[i] == CAMPROJ_POINT_BEHIND_CAMERA);
        if (sc[i] == CAMPROJ_POINT_OK)
            err_add(&back, reprojection_px(&cam, wg + 3 * i, px + 2 * i) /
                               wide_scale(px[2 * i], px[2 * i + 1], &k));
    }
    ERR_CHECK(back, TOL_GPU_WIDE_ANGLE_INVERSE_RELATIVE);
    /* A pinhole view of the lens's middle, as the undistorter would make it. */
#if CAMPROJ_TEST_SANITIZED
    enum { W = 120, H = 90 };
#else
    enum { W = 240, H = 180 };
#endif
    float *mg = malloc(2 * sizeof(float) * W * H), *mc = malloc(2 * sizeof(float) * W * H);
    unsigned char *msg = malloc(W * H), *msc = malloc(W * H);
    camproj_intrinsics nk = {0.375 * W, 0.375 * W, 0, 0.5 * (W - 1), 0.5 * (H - 1)};
    camproj_map_options mo = {NULL, &nk, CAMPROJ_VIEW_PINHOLE};
    camproj_map_outputs mog = {{mg, W, H, W * 8, 2, CAMPROJ_PIXEL_F32}, {0}, {0},
                               {msg, W, H, W, 1, CAMPROJ_PIXEL_U8}};
    camproj_map_outputs moc = {{mc, W, H, W * 8, 2, CAMPROJ_PIXEL_F32}, {0}, {0},
                               {msc, W, H, W, 1, CAMPROJ_PIXEL_U8}};
    CK_OK(camproj_undistort_map(gpu, &cam, &mo, &mog, NULL));
    CK_OK(camproj_undistort_map(cpu, &cam, &mo, &moc, NULL));
    snprintf(label, sizeof label, "%s: map (relative)", l->name);
    err_stats map = err_begin(label);
    for (size_t i = 0; i < (size_t)W * H; i++) {
        ck_assert_int_eq(msg[i], msc[i]);
        if (msc[i] == CAMPROJ_POINT_OK)
            err_add(&map, wide_error_f(mc + 2 * i, mg + 2 * i, &k));
    }
    ERR_CHECK(map, TOL_GPU_WIDE_ANGLE_INVERSE_RELATIVE);
    /* The whole sphere as an equirectangular view (the kernels' own sine and cosine);
     * pixels within rounding of the domain's edge may fall either side. */
    CK_OK(camproj_view_intrinsics(CAMPROJ_VIEW_EQUIRECTANGULAR, W, H, 2 * M_PI, M_PI, &nk));
    mo.projection = CAMPROJ_VIEW_EQUIRECTANGULAR;
    CK_OK(camproj_undistort_map(gpu, &cam, &mo, &mog, NULL));
    CK_OK(camproj_undistort_map(cpu, &cam, &mo, &moc, NULL));
    snprintf(label, sizeof label, "%s: equirectangular map (relative)", l->name);
    err_stats pano = err_begin(label);
    for (size_t i = 0; i < (size_t)W * H; i++) {
        double a = ((double)(i % W) - nk.cx) / nk.fx, b = ((double)(i / W) - nk.cy) / nk.fy;
        if (fabs(acos(cos(a) * cos(b)) - edge) < 2e-3)
            continue;
        ck_assert_msg(msg[i] == msc[i], "%s: equirectangular pixel %zu is %s on the GPU, %s on "
                      "the CPU", l->name, i, camproj_point_status_name(msg[i]),
                      camproj_point_status_name(msc[i]));
        /* As for the points: near a pole, no farther than 20 focal lengths out. */
        if (msc[i] == CAMPROJ_POINT_OK && hypot(mc[2 * i] - k.cx, mc[2 * i + 1] - k.cy) <= 20 * k.fx)
            err_add(&pano, wide_error_f(mc + 2 * i, mg + 2 * i, &k));
    }
    ERR_CHECK(pano, TOL_GPU_WIDE_ANGLE_PROJECT_RELATIVE);
    free(mg), free(mc), free(msg), free(msc);
    free(wg), free(wc), free(sg), free(sc), free(px), free(z), free(xyz), free(rays);
    projection_free(&ref);
    projection_free(&got);
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("vulkan models");
    TCase *models = tcase_create("models");
    tcase_add_loop_test(models, projection_every_model, 0, CAM_KIND_COUNT);
    tcase_add_test(models, projection_special_points);
    tcase_add_test(models, fisheye_wide_angles);
    tcase_add_test(models, strong_wide_angle_lenses);
    tcase_add_loop_test(models, unprojection_every_model, 0, CAM_KIND_COUNT);
    tcase_add_loop_test(models, undistortion_every_lens, 0, 10);
    tcase_add_loop_test(models, wide_angle_lenses, 0, WIDE_LENSES);
    tcase_set_timeout(models, 300);
    suite_add_tcase(s, models);
    return vk_run_suite(s);
}
