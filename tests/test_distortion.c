/* Lens distortion: OpenCV agreement for every Brown-Conrady variant and Kannala-Brandt,
 * undistortion against OpenCV, round trips over the valid domain, and fold-back detection. */
#include "opencv_shim.h"
#include "test_util.h"
#include "tolerances.h"

#define POINTS_PER_CAMERA 400
#define CAMERAS           25

typedef struct scene {
    camproj_camera cam;
    camproj_vec3 rvec, tvec;
    double K[9];
    double dist[14];
    unsigned ndist;
    double xyz[3 * POINTS_PER_CAMERA];
} scene;

/* A random camera with the given lens and points in its view. Skew is zero because
 * cv::projectPoints and cv::undistortPoints ignore K[0][1]. */
static void make_scene(test_rng *rng, camproj_distortion_model model, unsigned ndist, scene *s)
{
    camproj_intrinsics k = random_intrinsics(rng, 0.0);
    s->rvec = rng_rvec(rng, 3.0);
    s->tvec =
        (camproj_vec3){rng_uniform(rng, -1, 1), rng_uniform(rng, -1, 1), rng_uniform(rng, -1, 1)};
    camproj_extrinsics e;
    CK_OK(camproj_extrinsics_from_rvec_tvec(s->rvec, s->tvec, &e));
    s->ndist = ndist;
    if (model == CAMPROJ_DISTORTION_BROWN_CONRADY)
        random_brown_conrady(rng, ndist, s->dist);
    else
        random_kannala_brandt(rng, s->dist);
    camproj_distortion d;
    CK_OK(camproj_distortion_init(model, s->dist, ndist, &d));
    CK_OK(camproj_camera_init_perspective(&k, &e, &d, 0, 0, &s->cam));
    intrinsics_to_array(&k, s->K);
    for (int i = 0; i < POINTS_PER_CAMERA; i++) {
        camproj_vec3 w = random_point_in_view(rng, &e, 0.8, 0.5, 10.0);
        s->xyz[3 * i] = w.x;
        s->xyz[3 * i + 1] = w.y;
        s->xyz[3 * i + 2] = w.z;
    }
}

static void project_scene(camproj_context *ctx, const scene *s, double *uv, unsigned char *status)
{
    camproj_input_view in =
        camproj_input_packed(s->xyz, POINTS_PER_CAMERA, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs out = {
        camproj_output_packed(uv, POINTS_PER_CAMERA, 2, CAMPROJ_SCALAR_FLOAT64),
        {0},
        camproj_output_packed(status, POINTS_PER_CAMERA, 1, CAMPROJ_SCALAR_UINT8)};
    CK_OK(camproj_project_points(ctx, &s->cam, &in, &out, NULL));
}

static void check_projection_vs_opencv(camproj_distortion_model model, unsigned ndist,
                                       const char *what)
{
    test_rng rng = {1000u + ndist + 17u * (unsigned)model};
    camproj_context *ctx = cpu_context(1);
    err_stats e = err_begin(what);
    size_t ok = 0, total = 0;
    static scene s;
    static double uv[2 * POINTS_PER_CAMERA], uv_cv[2 * POINTS_PER_CAMERA];
    static unsigned char status[POINTS_PER_CAMERA];
    for (int c = 0; c < CAMERAS; c++) {
        make_scene(&rng, model, ndist, &s);
        project_scene(ctx, &s, uv, status);
        double rv[3] = {s.rvec.x, s.rvec.y, s.rvec.z}, tv[3] = {s.tvec.x, s.tvec.y, s.tvec.z};
        if (model == CAMPROJ_DISTORTION_BROWN_CONRADY)
            shim_project_points(s.xyz, POINTS_PER_CAMERA, rv, tv, s.K, s.dist, (int)ndist, uv_cv);
        else
            shim_fisheye_project_points(s.xyz, POINTS_PER_CAMERA, rv, tv, s.K, s.dist, 0.0, uv_cv);
        for (int i = 0; i < POINTS_PER_CAMERA; i++) {
            total++;
            if (status[i] != CAMPROJ_POINT_OK)
                continue;
            ok++;
            err_add(&e, hypot(uv[2 * i] - uv_cv[2 * i], uv[2 * i + 1] - uv_cv[2 * i + 1]));
        }
    }
    ERR_CHECK(e, TOL_PROJECT_VS_OPENCV_PX);
    /* Random coefficients with k1 near -0.3 fold inside a 48-degree field for some cameras;
     * those points are rightly refused, but they must stay rare. */
    ck_assert_msg(ok >= total * 98 / 100, "only %zu of %zu points were in the valid domain", ok,
                  total);
    camproj_context_destroy(ctx);
}

START_TEST(project_bc4_vs_opencv)
{
    check_projection_vs_opencv(CAMPROJ_DISTORTION_BROWN_CONRADY, 4,
                               "cv::projectPoints, 4 coefficients");
}
END_TEST
START_TEST(project_bc5_vs_opencv)
{
    check_projection_vs_opencv(CAMPROJ_DISTORTION_BROWN_CONRADY, 5,
                               "cv::projectPoints, 5 coefficients");
}
END_TEST
START_TEST(project_bc8_vs_opencv)
{
    check_projection_vs_opencv(CAMPROJ_DISTORTION_BROWN_CONRADY, 8,
                               "cv::projectPoints, 8 coefficients (rational)");
}
END_TEST
START_TEST(project_bc12_vs_opencv)
{
    check_projection_vs_opencv(CAMPROJ_DISTORTION_BROWN_CONRADY, 12,
                               "cv::projectPoints, 12 coefficients (thin prism)");
}
END_TEST
START_TEST(project_bc14_vs_opencv)
{
    check_projection_vs_opencv(CAMPROJ_DISTORTION_BROWN_CONRADY, 14,
                               "cv::projectPoints, 14 coefficients (tilted)");
}
END_TEST
START_TEST(project_kb_vs_opencv)
{
    check_projection_vs_opencv(CAMPROJ_DISTORTION_KANNALA_BRANDT, 4, "cv::fisheye::projectPoints");
}
END_TEST

/* cv::fisheye's skew alpha is K[0][1] / fx in camproj's general K. */
START_TEST(project_kb_skew_vs_opencv)
{
    test_rng rng = {99};
    camproj_context *ctx = cpu_context(1);
    err_stats e = err_begin("cv::fisheye::projectPoints with skew alpha");
    static scene s;
    static double uv[2 * POINTS_PER_CAMERA], uv_cv[2 * POINTS_PER_CAMERA];
    static unsigned char status[POINTS_PER_CAMERA];
    for (int c = 0; c < CAMERAS; c++) {
        make_scene(&rng, CAMPROJ_DISTORTION_KANNALA_BRANDT, 4, &s);
        double alpha = rng_uniform(&rng, -0.01, 0.01);
        s.cam.intrinsics.skew = alpha * s.cam.intrinsics.fx;
        project_scene(ctx, &s, uv, status);
        double rv[3] = {s.rvec.x, s.rvec.y, s.rvec.z}, tv[3] = {s.tvec.x, s.tvec.y, s.tvec.z};
        shim_fisheye_project_points(s.xyz, POINTS_PER_CAMERA, rv, tv, s.K, s.dist, alpha, uv_cv);
        for (int i = 0; i < POINTS_PER_CAMERA; i++)
            if (status[i] == CAMPROJ_POINT_OK)
                err_add(&e, hypot(uv[2 * i] - uv_cv[2 * i], uv[2 * i + 1] - uv_cv[2 * i + 1]));
    }
    ERR_CHECK(e, TOL_PROJECT_VS_OPENCV_PX);
    camproj_context_destroy(ctx);
}
END_TEST

/* Distorted pixels (projections of random points) undistorted by both libraries to ideal
 * pixels of the same K. */
static void check_undistort_vs_opencv(camproj_distortion_model model, unsigned ndist,
                                      const char *what)
{
    test_rng rng = {5000u + ndist + 31u * (unsigned)model};
    camproj_context *ctx = cpu_context(1);
    err_stats e = err_begin(what);
    size_t compared = 0, total = 0;
    static scene s;
    static double uv[2 * POINTS_PER_CAMERA], ideal[2 * POINTS_PER_CAMERA],
        ideal_cv[2 * POINTS_PER_CAMERA];
    static unsigned char status[POINTS_PER_CAMERA], ustatus[POINTS_PER_CAMERA];
    for (int c = 0; c < CAMERAS; c++) {
        make_scene(&rng, model, ndist, &s);
        project_scene(ctx, &s, uv, status);
        camproj_input_view in =
            camproj_input_packed(uv, POINTS_PER_CAMERA, 2, CAMPROJ_SCALAR_FLOAT64);
        camproj_undistort_outputs out = {
            camproj_output_packed(ideal, POINTS_PER_CAMERA, 2, CAMPROJ_SCALAR_FLOAT64),
            camproj_output_packed(ustatus, POINTS_PER_CAMERA, 1, CAMPROJ_SCALAR_UINT8)};
        camproj_undistort_options opt = {NULL, NULL, &s.cam.intrinsics};
        CK_OK(camproj_undistort_pixels(ctx, &s.cam, &in, &opt, &out, NULL));
        if (model == CAMPROJ_DISTORTION_BROWN_CONRADY)
            shim_undistort_points(uv, POINTS_PER_CAMERA, s.K, s.dist, (int)ndist, 1000, 1e-12,
                                  ideal_cv);
        else
            shim_fisheye_undistort_points(uv, POINTS_PER_CAMERA, s.K, s.dist, 1000, 1e-14,
                                          ideal_cv);
        /* Where OpenCV converged: its answer, projected again, lands on the input pixel. */
        camproj_camera at_origin = s.cam;
        at_origin.extrinsics = camproj_extrinsics_identity();
        for (int i = 0; i < POINTS_PER_CAMERA; i++) {
            if (status[i] != CAMPROJ_POINT_OK)
                continue;
            total++;
            ck_assert_int_eq(ustatus[i], CAMPROJ_POINT_OK);
            const camproj_intrinsics *k = &s.cam.intrinsics;
            camproj_vec3 ray = {(ideal_cv[2 * i] - k->cx) / k->fx,
                                (ideal_cv[2 * i + 1] - k->cy) / k->fy, 1.0};
            camproj_vec2 again;
            camproj_point_status ps;
            CK_OK(camproj_project_point(&at_origin, ray, &again, NULL, &ps));
            if (ps != CAMPROJ_POINT_OK ||
                hypot(again.x - uv[2 * i], again.y - uv[2 * i + 1]) > TOL_OPENCV_CONVERGED_PX)
                continue;
            compared++;
            err_add(&e,
                    hypot(ideal[2 * i] - ideal_cv[2 * i], ideal[2 * i + 1] - ideal_cv[2 * i + 1]));
        }
    }
    ERR_CHECK(e, TOL_UNDISTORT_VS_OPENCV_PX);
    fprintf(stderr, "    (OpenCV converged on %zu of %zu points)\n", compared, total);
    ck_assert_msg(compared >= total / 2, "OpenCV converged on too few points to compare");
    camproj_context_destroy(ctx);
}

START_TEST(undistort_bc4_vs_opencv)
{
    check_undistort_vs_opencv(CAMPROJ_DISTORTION_BROWN_CONRADY, 4,
                              "cv::undistortPoints, 4 coefficients");
}
END_TEST
START_TEST(undistort_bc5_vs_opencv)
{
    check_undistort_vs_opencv(CAMPROJ_DISTORTION_BROWN_CONRADY, 5,
                              "cv::undistortPoints, 5 coefficients");
}
END_TEST
START_TEST(undistort_bc8_vs_opencv)
{
    check_undistort_vs_opencv(CAMPROJ_DISTORTION_BROWN_CONRADY, 8,
                              "cv::undistortPoints, 8 coefficients");
}
END_TEST
START_TEST(undistort_bc12_vs_opencv)
{
    check_undistort_vs_opencv(CAMPROJ_DISTORTION_BROWN_CONRADY, 12,
                              "cv::undistortPoints, 12 coefficients");
}
END_TEST
START_TEST(undistort_bc14_vs_opencv)
{
    check_undistort_vs_opencv(CAMPROJ_DISTORTION_BROWN_CONRADY, 14,
                              "cv::undistortPoints, 14 coefficients");
}
END_TEST
START_TEST(undistort_kb_vs_opencv)
{
    check_undistort_vs_opencv(CAMPROJ_DISTORTION_KANNALA_BRANDT, 4, "cv::fisheye::undistortPoints");
}
END_TEST

/* Ideal pixel -> distorted pixel -> ideal pixel over the whole valid domain (radii up to
 * 95% of valid_radius, capped at 60 degrees off axis). */
static void check_roundtrip(camproj_distortion_model model, unsigned ndist, const char *what)
{
    test_rng rng = {77u + ndist + 13u * (unsigned)model};
    camproj_context *ctx = cpu_context(1);
    err_stats e = err_begin(what);
    enum { N = 2000 };
    static double rays[3 * N], uv[2 * N], ideal[2 * N], back[2 * N];
    static unsigned char st[N], st2[N];
    for (int c = 0; c < 10; c++) {
        double dist[14];
        if (model == CAMPROJ_DISTORTION_BROWN_CONRADY)
            random_brown_conrady(&rng, ndist, dist);
        else
            random_kannala_brandt(&rng, dist);
        if (c == 0 && model == CAMPROJ_DISTORTION_BROWN_CONRADY)
            dist[0] = -0.45; /* strong barrel: a fold inside the sampled field */
        camproj_distortion d;
        CK_OK(camproj_distortion_init(model, dist, ndist, &d));
        camproj_intrinsics k = random_intrinsics(&rng, 2.0);
        camproj_camera cam;
        CK_OK(camproj_camera_init_perspective(&k, NULL, &d, 0, 0, &cam));
        double rmax = fmin(0.95 * test_valid_radius(&d), tan(60.0 * M_PI / 180.0));
        for (int i = 0; i < N; i++) {
            double r = rmax * sqrt(rng_uniform(&rng, 0, 1)), phi = rng_uniform(&rng, 0, 2 * M_PI);
            rays[3 * i] = r * cos(phi);
            rays[3 * i + 1] = r * sin(phi);
            rays[3 * i + 2] = 1.0;
            ideal[2 * i] = k.fx * rays[3 * i] + k.skew * rays[3 * i + 1] + k.cx;
            ideal[2 * i + 1] = k.fy * rays[3 * i + 1] + k.cy;
        }
        camproj_input_view in = camproj_input_packed(rays, N, 3, CAMPROJ_SCALAR_FLOAT64);
        camproj_projection_outputs po = {camproj_output_packed(uv, N, 2, CAMPROJ_SCALAR_FLOAT64),
                                         {0},
                                         camproj_output_packed(st, N, 1, CAMPROJ_SCALAR_UINT8)};
        CK_OK(camproj_project_points(ctx, &cam, &in, &po, NULL));
        camproj_input_view pin = camproj_input_packed(uv, N, 2, CAMPROJ_SCALAR_FLOAT64);
        camproj_undistort_options opt = {NULL, NULL, &k};
        camproj_undistort_outputs uo = {camproj_output_packed(back, N, 2, CAMPROJ_SCALAR_FLOAT64),
                                        camproj_output_packed(st2, N, 1, CAMPROJ_SCALAR_UINT8)};
        CK_OK(camproj_undistort_pixels(ctx, &cam, &pin, &opt, &uo, NULL));
        for (int i = 0; i < N; i++) {
            ck_assert_msg(st[i] == CAMPROJ_POINT_OK && st2[i] == CAMPROJ_POINT_OK,
                          "point %d inside the valid domain got status %d / %d", i, st[i], st2[i]);
            err_add(&e, hypot(back[2 * i] - ideal[2 * i], back[2 * i + 1] - ideal[2 * i + 1]));
        }
    }
    ERR_CHECK(e, TOL_ROUNDTRIP_PX);
    camproj_context_destroy(ctx);
}

START_TEST(roundtrip_bc4)
{
    check_roundtrip(CAMPROJ_DISTORTION_BROWN_CONRADY, 4, "round trip, Brown-Conrady 4, pixels");
}
END_TEST
START_TEST(roundtrip_bc5)
{
    check_roundtrip(CAMPROJ_DISTORTION_BROWN_CONRADY, 5, "round trip, Brown-Conrady 5, pixels");
}
END_TEST
START_TEST(roundtrip_bc8)
{
    check_roundtrip(CAMPROJ_DISTORTION_BROWN_CONRADY, 8, "round trip, Brown-Conrady 8, pixels");
}
END_TEST
START_TEST(roundtrip_bc12)
{
    check_roundtrip(CAMPROJ_DISTORTION_BROWN_CONRADY, 12, "round trip, Brown-Conrady 12, pixels");
}
END_TEST
START_TEST(roundtrip_bc14)
{
    check_roundtrip(CAMPROJ_DISTORTION_BROWN_CONRADY, 14, "round trip, Brown-Conrady 14, pixels");
}
END_TEST
START_TEST(roundtrip_kb)
{
    check_roundtrip(CAMPROJ_DISTORTION_KANNALA_BRANDT, 4, "round trip, Kannala-Brandt, pixels");
}
END_TEST

START_TEST(roundtrip_normalized)
{
    test_rng rng = {4242};
    err_stats e = err_begin("round trip, normalised, every model");
    static const unsigned counts[] = {4, 5, 8, 12, 14};
    for (int m = 0; m < 6; m++) {
        camproj_distortion_model model =
            m < 5 ? CAMPROJ_DISTORTION_BROWN_CONRADY : CAMPROJ_DISTORTION_KANNALA_BRANDT;
        unsigned n = m < 5 ? counts[m] : 4;
        double k[14];
        if (m < 5)
            random_brown_conrady(&rng, n, k);
        else
            random_kannala_brandt(&rng, k);
        camproj_distortion d;
        CK_OK(camproj_distortion_init(model, k, n, &d));
        double rmax = fmin(0.95 * test_valid_radius(&d), 1.5);
        for (int i = 0; i < 2000; i++) {
            double r = rmax * sqrt(rng_uniform(&rng, 0, 1)), phi = rng_uniform(&rng, 0, 2 * M_PI);
            camproj_vec2 p = {r * cos(phi), r * sin(phi)}, dp, back;
            camproj_point_status s1, s2;
            CK_OK(camproj_distort_normalized(&d, p, &dp, &s1));
            CK_OK(camproj_undistort_normalized(&d, dp, NULL, &back, &s2, NULL));
            ck_assert_int_eq(s1, CAMPROJ_POINT_OK);
            ck_assert_int_eq(s2, CAMPROJ_POINT_OK);
            err_add(&e, hypot(back.x - p.x, back.y - p.y));
        }
    }
    ERR_CHECK(e, TOL_ROUNDTRIP_NORMALIZED);
}
END_TEST

/* f(r) = r (1 + k1 r^2) with k1 < 0 peaks at r = 1/sqrt(-3 k1): beyond it the image folds. */
START_TEST(foldback_radial_exact)
{
    double k[5] = {-0.5, 0, 0, 0, 0};
    camproj_distortion d;
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, k, 5, &d));
    double expected = 1.0 / sqrt(1.5);
    ck_assert_double_eq_tol(test_valid_radius(&d), expected, 1e-12);
    ck_assert_double_eq_tol(test_valid_distorted_radius(&d), expected * (1 - 0.5 / 1.5), 1e-12);

    camproj_point_status s;
    camproj_vec2 out;
    CK_OK(camproj_distort_normalized(&d, (camproj_vec2){0.99 * expected, 0}, &out, &s));
    ck_assert_int_eq(s, CAMPROJ_POINT_OK);
    /* Past the fold the polynomial maps back inside the image: must be refused. */
    CK_OK(camproj_distort_normalized(&d, (camproj_vec2){0, 1.2}, &out, &s));
    ck_assert_int_eq(s, CAMPROJ_POINT_OUT_OF_DOMAIN);
    ck_assert(isnan(out.x) && isnan(out.y));
    /* A distorted radius no valid ray reaches: out of domain, not a wrong answer. */
    CK_OK(camproj_undistort_normalized(&d, (camproj_vec2){0.6, 0}, NULL, &out, &s, NULL));
    ck_assert_int_eq(s, CAMPROJ_POINT_OUT_OF_DOMAIN);
    /* Just inside, the solver finds the ray on the near side of the fold. */
    camproj_vec2 near = {0.5, 0};
    CK_OK(camproj_undistort_normalized(&d, near, NULL, &out, &s, NULL));
    ck_assert_int_eq(s, CAMPROJ_POINT_OK);
    ck_assert(out.x < expected);
    ck_assert_double_eq_tol(out.x * (1 - 0.5 * out.x * out.x), 0.5, 1e-12);
}
END_TEST

/* The domain of pure radial models is tight: f' > 0 just inside, < 0 just outside. */
START_TEST(foldback_domain_is_tight)
{
    test_rng rng = {31337};
    for (int c = 0; c < 200; c++) {
        double k[8] = {rng_uniform(&rng, -0.6, 0.3),
                       rng_uniform(&rng, -0.3, 0.3),
                       0,
                       0,
                       rng_uniform(&rng, -0.2, 0.2),
                       rng_uniform(&rng, -0.2, 0.2),
                       rng_uniform(&rng, -0.1, 0.1),
                       rng_uniform(&rng, -0.05, 0.05)};
        camproj_distortion d;
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, k, 8, &d));
        if (isinf(test_valid_radius(&d)))
            continue;
        double r = test_valid_radius(&d);
        camproj_vec2 a, b, c1, c2;
        camproj_point_status s;
        double h = 1e-6 * r;
        CK_OK(camproj_distort_normalized(&d, (camproj_vec2){r - 2 * h, 0}, &a, &s));
        ck_assert_int_eq(s, CAMPROJ_POINT_OK);
        CK_OK(camproj_distort_normalized(&d, (camproj_vec2){r - h, 0}, &b, &s));
        ck_assert_int_eq(s, CAMPROJ_POINT_OK);
        ck_assert_msg(b.x > a.x, "distortion must still increase just inside the domain");
        CK_OK(camproj_distort_normalized(&d, (camproj_vec2){r + h, 0}, &c1, &s));
        ck_assert_int_eq(s, CAMPROJ_POINT_OUT_OF_DOMAIN);
        /* Evaluate the raw polynomial outside to confirm it really turns there. */
        double s1 = (r + h) * (r + h), s2 = (r + 2 * h) * (r + 2 * h);
        double f1 = (r + h) * (1 + k[0] * s1 + k[1] * s1 * s1 + k[4] * s1 * s1 * s1) /
                    (1 + k[5] * s1 + k[6] * s1 * s1 + k[7] * s1 * s1 * s1);
        double f2 = (r + 2 * h) * (1 + k[0] * s2 + k[1] * s2 * s2 + k[4] * s2 * s2 * s2) /
                    (1 + k[5] * s2 + k[6] * s2 * s2 + k[7] * s2 * s2 * s2);
        double den2 = 1 + k[5] * s2 + k[6] * s2 * s2 + k[7] * s2 * s2 * s2;
        ck_assert_msg(f2 <= f1 || den2 <= 0 || f1 / (r + h) <= 0,
                      "case %d: the model is still monotonic past valid_radius %g", c, r);
        (void)c2;
    }
}
END_TEST

/* Kannala-Brandt folds where d theta_d / d theta = 0: 1 + 3 k1 theta^2 = 0. */
START_TEST(foldback_kannala_brandt)
{
    double k[4] = {-0.3, 0, 0, 0};
    camproj_distortion d;
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, k, 4, &d));
    double theta_max = sqrt(1.0 / 0.9);
    ck_assert_double_eq_tol(atan(test_valid_radius(&d)), theta_max, 1e-12);
    camproj_vec2 out;
    camproj_point_status s;
    double r_out = tan(theta_max + 0.05);
    CK_OK(camproj_distort_normalized(&d, (camproj_vec2){r_out, 0}, &out, &s));
    ck_assert_int_eq(s, CAMPROJ_POINT_OUT_OF_DOMAIN);
    CK_OK(camproj_distort_normalized(&d, (camproj_vec2){tan(theta_max - 0.05), 0}, &out, &s));
    ck_assert_int_eq(s, CAMPROJ_POINT_OK);
    CK_OK(camproj_undistort_normalized(
        &d, (camproj_vec2){0, test_valid_distorted_radius(&d) * 1.01}, NULL, &out, &s, NULL));
    ck_assert_int_eq(s, CAMPROJ_POINT_OUT_OF_DOMAIN);
    /* Monotonic coefficients: valid up to 90 degrees. */
    double mono[4] = {0.01, 0, 0, 0};
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, mono, 4, &d));
    ck_assert(isinf(test_valid_radius(&d)));
}
END_TEST

/* The rational model's denominator vanishing is a pole, also outside the domain. */
START_TEST(foldback_rational_pole)
{
    double k[8] = {0, 0, 0, 0, 0, -1.0, 0, 0};
    camproj_distortion d;
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, k, 8, &d));
    ck_assert(test_valid_radius(&d) <= 1.0);
    camproj_vec2 out;
    camproj_point_status s;
    CK_OK(camproj_distort_normalized(&d, (camproj_vec2){1.5, 0}, &out, &s));
    ck_assert_int_eq(s, CAMPROJ_POINT_OUT_OF_DOMAIN);
}
END_TEST

/* With tangential and prism terms, the Jacobian determinant is positive throughout the
 * disc, and the bound costs little of the radial domain. */
START_TEST(domain_with_tangential_terms)
{
    test_rng rng = {2024};
    for (int c = 0; c < 100; c++) {
        double k[12];
        random_brown_conrady(&rng, 12, k);
        k[0] = rng_uniform(&rng, -0.5, -0.2);
        camproj_distortion d, radial;
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, k, 12, &d));
        double kr[12];
        memcpy(kr, k, sizeof kr);
        kr[2] = kr[3] = kr[8] = kr[9] = kr[10] = kr[11] = 0;
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, kr, 12, &radial));
        ck_assert(test_valid_radius(&d) <= test_valid_radius(&radial));
        /* Up to 70 degrees off axis (r = 2.75) the bound must cost little of the domain;
         * beyond, the prism terms' r^3 growth may legitimately end it. */
        double usable = fmin(test_valid_radius(&radial), 2.75);
        ck_assert_msg(test_valid_radius(&d) > 0.9 * usable,
                      "tangential bound too conservative: %g vs %g", test_valid_radius(&d),
                      test_valid_radius(&radial));
        /* det J > 0 by finite differences at random points of the disc. */
        for (int i = 0; i < 200; i++) {
            double r = test_valid_radius(&d) * sqrt(rng_uniform(&rng, 0, 0.999)),
                   phi = rng_uniform(&rng, 0, 2 * M_PI);
            camproj_vec2 p = {r * cos(phi), r * sin(phi)}, f0, fx, fy;
            camproj_point_status s;
            double h = 1e-7;
            CK_OK(camproj_distort_normalized(&d, p, &f0, &s));
            CK_OK(camproj_distort_normalized(&d, (camproj_vec2){p.x + h, p.y}, &fx, &s));
            CK_OK(camproj_distort_normalized(&d, (camproj_vec2){p.x, p.y + h}, &fy, &s));
            double det = (fx.x - f0.x) * (fy.y - f0.y) - (fx.y - f0.y) * (fy.x - f0.x);
            ck_assert_msg(det > 0, "Jacobian determinant %g <= 0 inside the domain", det);
        }
    }
}
END_TEST

/* Changing coefficients after init must not keep the old domain. */
START_TEST(domain_follows_coefficients)
{
    double k[5] = {0.0, 0, 0, 0, 0};
    camproj_distortion d;
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, k, 5, &d));
    ck_assert(isinf(test_valid_radius(&d)));
    d.coeffs[0] = -0.5; /* now folds at 0.816 */
    camproj_vec2 out;
    camproj_point_status s;
    CK_OK(camproj_distort_normalized(&d, (camproj_vec2){1.2, 0}, &out, &s));
    ck_assert_int_eq(s, CAMPROJ_POINT_OUT_OF_DOMAIN);
    ck_assert_double_eq_tol(test_valid_radius(&d), 1.0 / sqrt(1.5), 1e-12);
    /* And back: the remembered domain of the first coefficients is theirs again. */
    d.coeffs[0] = 0.0;
    ck_assert(isinf(test_valid_radius(&d)));
    CK_OK(camproj_distort_normalized(&d, (camproj_vec2){1.2, 0}, &out, &s));
    ck_assert_int_eq(s, CAMPROJ_POINT_OK);
    /* More distortions than a thread remembers: each still gets its own domain. */
    for (int i = 1; i <= 20; i++) {
        d.coeffs[0] = -0.01 * i;
        ck_assert_double_eq_tol(test_valid_radius(&d), 1.0 / sqrt(0.03 * i), 1e-9);
    }
    for (int i = 20; i >= 1; i--) {
        d.coeffs[0] = -0.01 * i;
        ck_assert_double_eq_tol(test_valid_radius(&d), 1.0 / sqrt(0.03 * i), 1e-9);
    }
}
END_TEST

START_TEST(nonfinite_and_not_converged)
{
    double k[5] = {-0.4, 0.2, 0.01, -0.01, 0.05};
    camproj_distortion d;
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, k, 5, &d));
    camproj_vec2 out;
    camproj_point_status s;
    CK_OK(camproj_distort_normalized(&d, (camproj_vec2){NAN, 0}, &out, &s));
    ck_assert_int_eq(s, CAMPROJ_POINT_NONFINITE);
    CK_OK(camproj_undistort_normalized(&d, (camproj_vec2){INFINITY, 0}, NULL, &out, &s, NULL));
    ck_assert_int_eq(s, CAMPROJ_POINT_NONFINITE);
    /* One Newton step cannot reach 1e-15 from far away. */
    camproj_solver_options one = {1, 1e-15};
    unsigned iters = 99;
    CK_OK(camproj_undistort_normalized(&d, (camproj_vec2){0.4, 0.3}, &one, &out, &s, &iters));
    ck_assert_int_eq(s, CAMPROJ_POINT_NOT_CONVERGED);
    ck_assert_uint_eq(iters, 1);
    ck_assert(isnan(out.x));
    CK_OK(camproj_undistort_normalized(&d, (camproj_vec2){0.4, 0.3}, NULL, &out, &s, &iters));
    ck_assert_int_eq(s, CAMPROJ_POINT_OK);
    ck_assert(iters > 1 && iters < 50);
}
END_TEST

START_TEST(bad_input)
{
    double k[14] = {0.1, 0.01, 0, 0, 0};
    camproj_distortion d;
    CK_STATUS(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, k, 6, &d),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, k, 3, &d),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, k, 15, &d),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, k, 5, &d),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_distortion_init(CAMPROJ_DISTORTION_NONE, k, 4, &d),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_distortion_init((camproj_distortion_model)7, k, 4, &d),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, NULL, 5, &d),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, k, 5, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    k[1] = NAN;
    CK_STATUS(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, k, 5, &d),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    k[1] = INFINITY;
    CK_STATUS(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, k, 5, &d),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    k[1] = 0;
    k[12] = 1.6; /* tau beyond 90 degrees */
    CK_STATUS(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, k, 14, &d),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    k[12] = 0;
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_NONE, NULL, 0, &d));
    double radius = 7;
    CK_STATUS(camproj_distortion_valid_domain(NULL, &radius, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_distortion bad_count = d;
    bad_count.count = 3;
    CK_STATUS(camproj_distortion_valid_domain(&bad_count, &radius, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_double_eq(radius, 7); /* nothing written on error */

    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, k, 5, &d));
    camproj_vec2 out = {123, 456};
    camproj_point_status s = CAMPROJ_POINT_OK;
    CK_STATUS(camproj_distort_normalized(NULL, out, &out, &s), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_distort_normalized(&d, out, NULL, &s), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_distort_normalized(&d, out, &out, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_undistort_normalized(NULL, out, NULL, &out, &s, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_undistort_normalized(&d, out, NULL, NULL, &s, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_undistort_normalized(&d, out, NULL, &out, NULL, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_solver_options bad[] = {{1001, 1e-9}, {10, -1.0}, {10, NAN}, {10, INFINITY}};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        CK_STATUS(camproj_undistort_normalized(&d, out, &bad[i], &out, &s, NULL),
                  CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert(out.x == 123 && out.y == 456);
    /* A zero field is its default: a zeroed struct is camproj_solver_options_default(). */
    camproj_vec2 by_zero, by_default;
    unsigned it_zero = 0, it_default = 1;
    camproj_solver_options zero = {0, 0.0}, defaults = camproj_solver_options_default();
    camproj_vec2 target = {0.1, 0.05};
    CK_OK(camproj_undistort_normalized(&d, target, &zero, &by_zero, &s, &it_zero));
    CK_OK(camproj_undistort_normalized(&d, target, &defaults, &by_default, &s, &it_default));
    ck_assert(by_zero.x == by_default.x && by_zero.y == by_default.y);
    ck_assert_uint_eq(it_zero, it_default);
    camproj_distortion broken = d;
    broken.count = 9;
    CK_STATUS(camproj_distort_normalized(&broken, out, &out, &s), CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert(out.x == 123 && out.y == 456);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("distortion");
    TCase *opencv = tcase_create("opencv");
    tcase_set_timeout(opencv, 120);
    tcase_add_test(opencv, project_bc4_vs_opencv);
    tcase_add_test(opencv, project_bc5_vs_opencv);
    tcase_add_test(opencv, project_bc8_vs_opencv);
    tcase_add_test(opencv, project_bc12_vs_opencv);
    tcase_add_test(opencv, project_bc14_vs_opencv);
    tcase_add_test(opencv, project_kb_vs_opencv);
    tcase_add_test(opencv, project_kb_skew_vs_opencv);
    tcase_add_test(opencv, undistort_bc4_vs_opencv);
    tcase_add_test(opencv, undistort_bc5_vs_opencv);
    tcase_add_test(opencv, undistort_bc8_vs_opencv);
    tcase_add_test(opencv, undistort_bc12_vs_opencv);
    tcase_add_test(opencv, undistort_bc14_vs_opencv);
    tcase_add_test(opencv, undistort_kb_vs_opencv);
    suite_add_tcase(s, opencv);
    TCase *ident = tcase_create("identities");
    tcase_set_timeout(ident, 120);
    tcase_add_test(ident, roundtrip_bc4);
    tcase_add_test(ident, roundtrip_bc5);
    tcase_add_test(ident, roundtrip_bc8);
    tcase_add_test(ident, roundtrip_bc12);
    tcase_add_test(ident, roundtrip_bc14);
    tcase_add_test(ident, roundtrip_kb);
    tcase_add_test(ident, roundtrip_normalized);
    suite_add_tcase(s, ident);
    TCase *domain = tcase_create("domain");
    tcase_set_timeout(domain, 60);
    tcase_add_test(domain, foldback_radial_exact);
    tcase_add_test(domain, foldback_domain_is_tight);
    tcase_add_test(domain, foldback_kannala_brandt);
    tcase_add_test(domain, foldback_rational_pole);
    tcase_add_test(domain, domain_with_tangential_terms);
    tcase_add_test(domain, domain_follows_coefficients);
    tcase_add_test(domain, nonfinite_and_not_converged);
    tcase_add_test(domain, bad_input);
    suite_add_tcase(s, domain);
    return run_suite(s);
}
