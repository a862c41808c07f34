/* Cameras: intrinsics from pixels and physical units, the front and inverted pinhole,
 * projection matrices and their decomposition, weak perspective and affine cameras. */
#include "opencv_shim.h"
#include "test_util.h"
#include "tolerances.h"

static camproj_camera random_camera(test_rng *rng, double skew_max)
{
    camproj_intrinsics k = random_intrinsics(rng, skew_max);
    camproj_extrinsics e = random_extrinsics(rng);
    camproj_camera c;
    CK_OK(camproj_camera_init_perspective(&k, &e, NULL, 0, 0, &c));
    return c;
}

/* P (X, 1), dehomogenised. */
static camproj_vec2 apply_p(const camproj_mat34 *p, camproj_vec3 x)
{
    double h[3];
    for (int i = 0; i < 3; i++)
        h[i] = p->m[i][0] * x.x + p->m[i][1] * x.y + p->m[i][2] * x.z + p->m[i][3];
    camproj_vec2 r = {h[0] / h[2], h[1] / h[2]};
    return r;
}

START_TEST(intrinsics_from_physical)
{
    camproj_intrinsics k;
    /* 8 mm lens, 3.45 um square pixels (289.855 px/mm), rectangular pixels. */
    CK_OK(
        camproj_intrinsics_from_physical(8.0, 1 / 3.45e-3, 1 / 3.45e-3, 1224, 1024, M_PI / 2, &k));
    ck_assert_double_eq_tol(k.fx, 8.0 / 3.45e-3, 1e-9);
    ck_assert_double_eq_tol(k.fy, 8.0 / 3.45e-3, 1e-9);
    ck_assert(k.skew == 0.0);
    ck_assert(k.cx == 1224 && k.cy == 1024);
    /* Skewed axes: alpha = f k_u, skew = -alpha cot(theta), fy = f k_v / sin(theta). */
    double theta = 80.0 * M_PI / 180.0;
    CK_OK(camproj_intrinsics_from_physical(4.0, 200, 250, 320, 240, theta, &k));
    ck_assert_double_eq_tol(k.fx, 800, 1e-12);
    ck_assert_double_eq_tol(k.skew, -800 * cos(theta) / sin(theta), 1e-9);
    ck_assert_double_eq_tol(k.fy, 1000 / sin(theta), 1e-9);
    /* Round trip through the 3x3 matrix, also from a scaled K. */
    camproj_mat3 m;
    CK_OK(camproj_intrinsics_to_matrix(&k, &m));
    ck_assert(m.m[0][1] == k.skew && m.m[2][2] == 1 && m.m[1][0] == 0);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            m.m[i][j] *= -2.5;
    camproj_intrinsics k2;
    CK_OK(camproj_intrinsics_from_matrix(m, &k2));
    ck_assert_double_eq_tol(k2.fx, k.fx, 1e-12);
    ck_assert_double_eq_tol(k2.skew, k.skew, 1e-12);
    ck_assert_double_eq_tol(k2.cy, k.cy, 1e-12);
}
END_TEST

/* The physical pinhole's image is the front image turned by 180 degrees about the
 * principal point. */
START_TEST(front_and_inverted_pinhole)
{
    test_rng rng = {41};
    for (int i = 0; i < 500; i++) {
        camproj_camera front = random_camera(&rng, 5.0), inverted = front;
        inverted.image_plane = CAMPROJ_IMAGE_PLANE_INVERTED;
        camproj_vec3 w = random_point_in_view(&rng, &front.extrinsics, 0.7, 1, 20);
        camproj_vec2 a, b;
        camproj_point_status sa, sb;
        double da, db;
        CK_OK(camproj_project_point(&front, w, &a, &da, &sa));
        CK_OK(camproj_project_point(&inverted, w, &b, &db, &sb));
        ck_assert(sa == CAMPROJ_POINT_OK && sb == CAMPROJ_POINT_OK);
        const camproj_intrinsics *k = &front.intrinsics;
        ck_assert_double_eq_tol(b.x - k->cx, -(a.x - k->cx), 1e-9);
        ck_assert_double_eq_tol(b.y - k->cy, -(a.y - k->cy), 1e-9);
        ck_assert(da == db && da > 0);
        /* u = f x / z by hand, for the front form. */
        camproj_vec3 c;
        CK_OK(camproj_world_to_camera(&front.extrinsics, w, &c));
        ck_assert_double_eq_tol(a.x, k->fx * c.x / c.z + k->skew * c.y / c.z + k->cx, 1e-9);
        ck_assert_double_eq_tol(a.y, k->fy * c.y / c.z + k->cy, 1e-9);
    }
}
END_TEST

/* Projecting through P = K [R | t] equals the camera pipeline, for every linear model. */
START_TEST(projection_matrix_matches_pipeline)
{
    test_rng rng = {42};
    err_stats e = err_begin("P (X, 1) vs camera pipeline, every model");
    for (int i = 0; i < 300; i++) {
        camproj_camera cams[4];
        cams[0] = random_camera(&rng, 5.0);
        cams[1] = cams[0];
        cams[1].image_plane = CAMPROJ_IMAGE_PLANE_INVERTED;
        CK_OK(camproj_camera_init_weak_perspective(&cams[0], rng_uniform(&rng, 2, 8), &cams[2]));
        camproj_mat34 a = {{{rng_uniform(&rng, -100, 100), rng_uniform(&rng, -100, 100),
                             rng_uniform(&rng, -100, 100), 300},
                            {rng_uniform(&rng, -100, 100), rng_uniform(&rng, -100, 100),
                             rng_uniform(&rng, -100, 100), 200},
                            {0, 0, 0, 1}}};
        CK_OK(camproj_camera_init_affine(a, 0, 0, &cams[3]));
        for (int m = 0; m < 4; m++) {
            camproj_mat34 p;
            CK_OK(camproj_camera_projection_matrix(&cams[m], &p));
            camproj_vec3 w = random_point_in_view(&rng, &cams[m].extrinsics, 0.5, 1, 10);
            camproj_vec2 px, pp = apply_p(&p, w);
            camproj_point_status s;
            CK_OK(camproj_project_point(&cams[m], w, &px, NULL, &s));
            ck_assert_int_eq(s, CAMPROJ_POINT_OK);
            err_add(&e, hypot(px.x - pp.x, px.y - pp.y));
        }
    }
    ERR_CHECK(e, TOL_PMATRIX_PX);
}
END_TEST

static double rel_diff(double a, double b, double scale)
{
    return fabs(a - b) / fmax(1.0, scale);
}

/* P -> K, R, t recovers the camera, and matches cv::decomposeProjectionMatrix. */
START_TEST(decompose_projection_matrix)
{
    test_rng rng = {43};
    err_stats self = err_begin("decompose(P(K, R, t)) vs K, R, t, relative");
    err_stats cv = err_begin("decompose vs cv::decomposeProjectionMatrix, relative");
    for (int i = 0; i < 500; i++) {
        camproj_camera cam = random_camera(&rng, i % 2 ? 0.0 : 3.0);
        camproj_mat34 p;
        CK_OK(camproj_camera_projection_matrix(&cam, &p));
        /* Any non-zero scale, either sign, is the same camera: also scales whose determinant
         * overflows or underflows double. */
        double extreme = i % 5 == 1 ? 1e200 : (i % 5 == 2 ? 1e-200 : 1.0);
        double scale = (i % 3 == 0 ? -1 : 1) * rng_uniform(&rng, 1e-3, 1e3) * extreme;
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 4; c++)
                p.m[r][c] *= scale;
        camproj_intrinsics k;
        camproj_extrinsics ext;
        camproj_vec3 centre;
        CK_OK(camproj_decompose_projection_matrix(p, &k, &ext, &centre));
        const camproj_intrinsics *k0 = &cam.intrinsics;
        double d = fmax(rel_diff(k.fx, k0->fx, k0->fx), rel_diff(k.fy, k0->fy, k0->fy));
        d = fmax(d, fmax(rel_diff(k.skew, k0->skew, k0->fx), rel_diff(k.cx, k0->cx, k0->cx)));
        d = fmax(d, rel_diff(k.cy, k0->cy, k0->cy));
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                d = fmax(d, fabs(ext.R.m[r][c] - cam.extrinsics.R.m[r][c]));
        d = fmax(d, fabs(ext.t.x - cam.extrinsics.t.x) + fabs(ext.t.y - cam.extrinsics.t.y) +
                        fabs(ext.t.z - cam.extrinsics.t.z));
        err_add(&self, d);

        if (scale < 0 || extreme != 1.0)
            continue; /* OpenCV keeps the sign of P in R; camproj normalises it away */
        double P[12], K[9], R[9], C[4];
        memcpy(P, &p.m[0][0], sizeof P);
        shim_decompose_projection_matrix(P, K, R, C);
        double kk[9];
        intrinsics_to_array(&k, kk);
        double dc = 0;
        for (int j = 0; j < 9; j++)
            dc = fmax(dc, rel_diff(kk[j], K[j] / K[8], fabs(K[j] / K[8])));
        for (int j = 0; j < 9; j++)
            dc = fmax(dc, fabs((&ext.R.m[0][0])[j] - R[j]));
        dc = fmax(dc, fabs(centre.x - C[0] / C[3]) + fabs(centre.y - C[1] / C[3]) +
                          fabs(centre.z - C[2] / C[3]));
        err_add(&cv, dc);
    }
    ERR_CHECK(self, TOL_DECOMPOSE_RELATIVE);
    ERR_CHECK(cv, TOL_DECOMPOSE_RELATIVE);
    camproj_mat34 affine = {{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 0, 1}}};
    camproj_intrinsics k;
    camproj_extrinsics ext;
    CK_STATUS(camproj_decompose_projection_matrix(affine, &k, &ext, NULL), CAMPROJ_ERROR_SINGULAR);
}
END_TEST

/* The reference depth is the centroid depth; the reported bound bounds the error actually
 * measured by projecting with both cameras; a thin scene far away has a small error. */
START_TEST(weak_perspective)
{
    {
        /* Finite depths have a finite mean, even where their sum overflows. */
        camproj_intrinsics k = {500, 500, 0, 320, 240};
        camproj_camera cam;
        CK_OK(camproj_camera_init_perspective(&k, NULL, NULL, 0, 0, &cam));
        double far[6] = {0, 0, 1e308, 0, 0, 1.5e308};
        camproj_input_view view = camproj_input_packed(far, 2, 3, CAMPROJ_SCALAR_FLOAT64);
        double z0 = 0;
        CK_OK(camproj_weak_perspective_reference_depth(&cam, &view, &z0));
        ck_assert_double_eq_tol(z0, 1.25e308, 1e293);
    }
    test_rng rng = {44};
    for (int trial = 0; trial < 50; trial++) {
        camproj_camera cam = random_camera(&rng, 3.0);
        enum { N = 500 };
        double pts[3 * N];
        double depth_range = rng_uniform(&rng, 0.01, 2.0), z_mid = rng_uniform(&rng, 3, 30);
        double zsum = 0;
        for (int i = 0; i < N; i++) {
            camproj_vec3 w = random_point_in_view(&rng, &cam.extrinsics, 0.3,
                                                  z_mid - depth_range / 2, z_mid + depth_range / 2),
                         c;
            CK_OK(camproj_world_to_camera(&cam.extrinsics, w, &c));
            zsum += c.z;
            pts[3 * i] = w.x;
            pts[3 * i + 1] = w.y;
            pts[3 * i + 2] = w.z;
        }
        camproj_input_view view = camproj_input_packed(pts, N, 3, CAMPROJ_SCALAR_FLOAT64);
        double z0;
        CK_OK(camproj_weak_perspective_reference_depth(&cam, &view, &z0));
        ck_assert_double_eq_tol(z0, zsum / N, 1e-9);
        camproj_camera weak;
        CK_OK(camproj_camera_init_weak_perspective(&cam, z0, &weak));
        camproj_weak_perspective_report rep;
        CK_OK(camproj_weak_perspective_error(&cam, z0, &view, &rep));
        ck_assert_uint_eq(rep.points_used, N);
        double measured = 0;
        for (int i = 0; i < N; i++) {
            camproj_vec3 w = {pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]};
            camproj_vec2 a, b;
            camproj_point_status sa, sb;
            CK_OK(camproj_project_point(&cam, w, &a, NULL, &sa));
            CK_OK(camproj_project_point(&weak, w, &b, NULL, &sb));
            ck_assert(sa == CAMPROJ_POINT_OK && sb == CAMPROJ_POINT_OK);
            measured = fmax(measured, hypot(a.x - b.x, a.y - b.y));
        }
        ck_assert_double_eq_tol(rep.max_error_px, measured, 1e-9 * fmax(1, measured));
        ck_assert_msg(rep.max_error_px <= rep.error_bound_px * (1 + TOL_BOUND_SLACK),
                      "measured %g exceeds the bound %g", rep.max_error_px, rep.error_bound_px);
        ck_assert(rep.mean_error_px <= rep.max_error_px);
        ck_assert(rep.min_depth <= z0 && z0 <= rep.max_depth);
    }
    /* A scene with no depth range is projected exactly. */
    camproj_camera cam = random_camera(&rng, 0.0);
    double flat[6];
    camproj_vec3 a = {0.1, 0.2, 5}, b = {-0.3, 0.1, 5}, wa, wb;
    CK_OK(camproj_camera_to_world(&cam.extrinsics, a, &wa));
    CK_OK(camproj_camera_to_world(&cam.extrinsics, b, &wb));
    memcpy(flat, &wa, sizeof wa);
    memcpy(flat + 3, &wb, sizeof wb);
    camproj_input_view fv = camproj_input_packed(flat, 2, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_weak_perspective_report rep;
    CK_OK(camproj_weak_perspective_error(&cam, 5.0, &fv, &rep));
    ck_assert(rep.max_error_px < 1e-9 && rep.error_bound_px < 1e-9);
}
END_TEST

START_TEST(affine_and_orthographic)
{
    camproj_extrinsics e;
    CK_OK(camproj_extrinsics_from_rvec_tvec((camproj_vec3){0.1, -0.2, 0.3},
                                            (camproj_vec3){1, 2, 10}, &e));
    camproj_camera ortho;
    CK_OK(camproj_camera_init_orthographic(100, 120, 320, 240, &e, 640, 480, &ortho));
    camproj_vec3 w = {0.3, -0.4, 1.0}, c;
    CK_OK(camproj_world_to_camera(&e, w, &c));
    camproj_vec2 px;
    double depth;
    camproj_point_status s;
    CK_OK(camproj_project_point(&ortho, w, &px, &depth, &s));
    ck_assert_int_eq(s, CAMPROJ_POINT_OK);
    ck_assert_double_eq_tol(px.x, 100 * c.x + 320, 1e-12);
    ck_assert_double_eq_tol(px.y, 120 * c.y + 240, 1e-12);
    ck_assert_double_eq_tol(depth, c.z, 1e-12);
    /* Orthographic ignores depth: moving along the optical axis changes nothing. */
    camproj_vec3 c2 = {c.x, c.y, c.z + 50}, w2;
    camproj_vec2 px2;
    CK_OK(camproj_camera_to_world(&e, c2, &w2));
    CK_OK(camproj_project_point(&ortho, w2, &px2, NULL, &s));
    ck_assert_double_eq_tol(px2.x, px.x, 1e-9);
    /* Affine cameras have no "behind": a point at negative depth still projects. */
    camproj_vec3 behind = {c.x, c.y, -5}, wb;
    CK_OK(camproj_camera_to_world(&e, behind, &wb));
    CK_OK(camproj_project_point(&ortho, wb, &px2, NULL, &s));
    ck_assert_int_eq(s, CAMPROJ_POINT_OK);
    /* Unprojection of an affine camera with the depth given. */
    camproj_vec3 back;
    CK_OK(camproj_unproject_pixel(&ortho, px, depth, NULL, &back, &s));
    ck_assert_int_eq(s, CAMPROJ_POINT_OK);
    ck_assert_double_eq_tol(back.x, w.x, 1e-9);
    ck_assert_double_eq_tol(back.z, w.z, 1e-9);

    camproj_mat34 m = {{{2, 0.5, 0.1, 10}, {-0.3, 3, 0.2, 20}, {0, 0, 0, 1}}};
    camproj_camera aff;
    CK_OK(camproj_camera_init_affine(m, 0, 0, &aff));
    CK_OK(camproj_project_point(&aff, (camproj_vec3){1, 2, 3}, &px, &depth, &s));
    ck_assert_double_eq_tol(px.x, 2 + 1 + 0.3 + 10, 1e-12);
    ck_assert_double_eq_tol(px.y, -0.3 + 6 + 0.6 + 20, 1e-12);
    ck_assert(depth == 3); /* identity extrinsics: world z */
    m.m[2][2] = 0.5;
    CK_STATUS(camproj_camera_init_affine(m, 0, 0, &aff), CAMPROJ_ERROR_INVALID_ARGUMENT);
    /* A degenerate affine camera projects, but cannot be inverted. */
    camproj_mat34 degenerate = {{{1, 1, 0, 0}, {2, 2, 0, 0}, {0, 0, 0, 1}}};
    CK_OK(camproj_camera_init_affine(degenerate, 0, 0, &aff));
    CK_STATUS(camproj_unproject_pixel(&aff, px, 1.0, NULL, &back, &s),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    /* Lens distortion is meaningless for an affine camera. */
    double k[4] = {0.1, 0, 0, 0};
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, k, 4, &ortho.distortion));
    CK_STATUS(camproj_camera_validate(&ortho), CAMPROJ_ERROR_INVALID_ARGUMENT);
}
END_TEST

/* project -> unproject with the depth returned: every model and lens gives the point back. */
START_TEST(unproject_roundtrip)
{
    test_rng rng = {45};
    err_stats e = err_begin("unproject(project(X), depth) vs X, every model and lens");
    for (int i = 0; i < 400; i++) {
        camproj_camera cam = random_camera(&rng, 3.0);
        int variant = i % 6;
        double k[14];
        if (variant == 1 || variant == 2) {
            random_brown_conrady(&rng, 14, k);
            CK_OK(
                camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, k, 14, &cam.distortion));
        } else if (variant == 3) {
            random_kannala_brandt(&rng, k);
            CK_OK(
                camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, k, 4, &cam.distortion));
        }
        if (variant == 2)
            cam.image_plane = CAMPROJ_IMAGE_PLANE_INVERTED;
        if (variant == 4)
            CK_OK(camproj_camera_init_weak_perspective(&cam, 4.0, &cam));
        if (variant == 5)
            CK_OK(camproj_camera_init_orthographic(50, 60, 100, 100, &cam.extrinsics, 0, 0, &cam));
        camproj_vec3 w = random_point_in_view(&rng, &cam.extrinsics, 0.6, 0.5, 12), back;
        camproj_vec2 px;
        double depth;
        camproj_point_status s;
        CK_OK(camproj_project_point(&cam, w, &px, &depth, &s));
        ck_assert_int_eq(s, CAMPROJ_POINT_OK);
        CK_OK(camproj_unproject_pixel(&cam, px, depth, NULL, &back, &s));
        ck_assert_int_eq(s, CAMPROJ_POINT_OK);
        err_add(&e, sqrt((back.x - w.x) * (back.x - w.x) + (back.y - w.y) * (back.y - w.y) +
                         (back.z - w.z) * (back.z - w.z)));
    }
    ERR_CHECK(e, TOL_UNPROJECT_WORLD);
}
END_TEST

/* Statuses of single-point projection: z = 0, z < 0, NaN, Inf, outside the image. */
START_TEST(point_statuses)
{
    camproj_intrinsics k = {500, 500, 0, 320, 240};
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&k, NULL, NULL, 640, 480, &cam));
    struct {
        camproj_vec3 p;
        camproj_point_status expect;
    } cases[] = {
        {{0, 0, 1}, CAMPROJ_POINT_OK},
        {{0, 0, 0}, CAMPROJ_POINT_BEHIND_CAMERA},
        {{0.1, 0.1, -1}, CAMPROJ_POINT_BEHIND_CAMERA},
        {{NAN, 0, 1}, CAMPROJ_POINT_NONFINITE},
        {{0, INFINITY, 1}, CAMPROJ_POINT_NONFINITE},
        {{0, 0, -INFINITY}, CAMPROJ_POINT_NONFINITE},
        {{1, 0, 1}, CAMPROJ_POINT_OUTSIDE_IMAGE}, /* u = 820 */
        {{-0.6409, 0, 1}, CAMPROJ_POINT_OK},      /* u = -0.45: inside the first pixel */
        {{-0.643, 0, 1}, CAMPROJ_POINT_OUTSIDE_IMAGE},
        {{1e-300, 0, 1e-300}, CAMPROJ_POINT_OUTSIDE_IMAGE},
        {{1e300, 0, 1e-300}, CAMPROJ_POINT_NONFINITE}, /* overflows: never an infinite pixel */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        camproj_vec2 px;
        camproj_point_status s;
        CK_OK(camproj_project_point(&cam, cases[i].p, &px, NULL, &s));
        ck_assert_msg(s == cases[i].expect, "case %zu: status %s, expected %s", i,
                      camproj_point_status_name(s), camproj_point_status_name(cases[i].expect));
        if (s == CAMPROJ_POINT_OK || s == CAMPROJ_POINT_OUTSIDE_IMAGE)
            ck_assert(isfinite(px.x) && isfinite(px.y));
        else
            ck_assert(isnan(px.x) && isnan(px.y));
    }
}
END_TEST

START_TEST(bad_input)
{
    const camproj_status E = CAMPROJ_ERROR_INVALID_ARGUMENT;
    camproj_intrinsics k;
    CK_STATUS(camproj_intrinsics_from_pixels(0, 500, 0, 1, 1, &k), E);
    CK_STATUS(camproj_intrinsics_from_pixels(-500, 500, 0, 1, 1, &k), E);
    CK_STATUS(camproj_intrinsics_from_pixels(500, NAN, 0, 1, 1, &k), E);
    CK_STATUS(camproj_intrinsics_from_pixels(INFINITY, 500, 0, 1, 1, &k), E);
    CK_STATUS(camproj_intrinsics_from_pixels(500, 500, NAN, 1, 1, &k), E);
    CK_STATUS(camproj_intrinsics_from_pixels(500, 500, 0, INFINITY, 1, &k), E);
    CK_STATUS(camproj_intrinsics_from_pixels(500, 500, 0, 1, 1, NULL), E);
    CK_STATUS(camproj_intrinsics_from_physical(0, 100, 100, 1, 1, M_PI / 2, &k), E);
    CK_STATUS(camproj_intrinsics_from_physical(4, -100, 100, 1, 1, M_PI / 2, &k), E);
    CK_STATUS(camproj_intrinsics_from_physical(4, 100, 0, 1, 1, M_PI / 2, &k), E);
    CK_STATUS(camproj_intrinsics_from_physical(4, 100, 100, 1, 1, 0, &k), E);
    CK_STATUS(camproj_intrinsics_from_physical(4, 100, 100, 1, 1, M_PI, &k), E);
    CK_STATUS(camproj_intrinsics_from_physical(4, 100, 100, 1, 1, NAN, &k), E);
    CK_STATUS(camproj_intrinsics_from_physical(4, 100, 100, NAN, 1, M_PI / 2, &k), E);
    CK_STATUS(camproj_intrinsics_from_physical(4, 100, 100, 1, 1, M_PI / 2, NULL), E);
    camproj_mat3 lower = {{{500, 0, 320}, {1, 500, 240}, {0, 0, 1}}};
    CK_STATUS(camproj_intrinsics_from_matrix(lower, &k), E);
    camproj_mat3 zero_w = {{{500, 0, 320}, {0, 500, 240}, {0, 0, 0}}};
    CK_STATUS(camproj_intrinsics_from_matrix(zero_w, &k), E);
    camproj_mat3 neg_f = {{{-500, 0, 320}, {0, 500, 240}, {0, 0, 1}}};
    CK_STATUS(camproj_intrinsics_from_matrix(neg_f, &k), E);
    CK_STATUS(camproj_intrinsics_from_matrix(neg_f, NULL), E);
    CK_STATUS(camproj_intrinsics_to_matrix(NULL, &lower), E);

    camproj_intrinsics good = {500, 500, 0, 320, 240}, zero_f = {0, 500, 0, 320, 240};
    camproj_camera cam, out;
    CK_OK(camproj_camera_init_perspective(&good, NULL, NULL, 0, 0, &cam));
    CK_STATUS(camproj_camera_init_perspective(&zero_f, NULL, NULL, 0, 0, &out), E);
    CK_STATUS(camproj_camera_init_perspective(NULL, NULL, NULL, 0, 0, &out), E);
    CK_STATUS(camproj_camera_init_perspective(&good, NULL, NULL, 0, 0, NULL), E);
    CK_STATUS(camproj_camera_init_perspective(&good, NULL, NULL, 640, 0, &out), E);
    camproj_extrinsics not_rigid = camproj_extrinsics_identity();
    not_rigid.R.m[0][1] = 0.5;
    CK_STATUS(camproj_camera_init_perspective(&good, &not_rigid, NULL, 0, 0, &out), E);
    camproj_distortion bad_d = camproj_distortion_none();
    bad_d.model = CAMPROJ_DISTORTION_BROWN_CONRADY;
    bad_d.count = 7;
    CK_STATUS(camproj_camera_init_perspective(&good, NULL, &bad_d, 0, 0, &out), E);
    CK_STATUS(camproj_camera_init_weak_perspective(&cam, 0.0, &out), E);
    CK_STATUS(camproj_camera_init_weak_perspective(&cam, -1.0, &out), E);
    CK_STATUS(camproj_camera_init_weak_perspective(&cam, NAN, &out), E);
    CK_STATUS(camproj_camera_init_weak_perspective(NULL, 1.0, &out), E);
    CK_STATUS(camproj_camera_init_weak_perspective(&cam, 1.0, NULL), E);
    camproj_mat34 nan_m = {{{NAN, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 0, 1}}};
    CK_STATUS(camproj_camera_init_affine(nan_m, 0, 0, &out), E);
    CK_STATUS(camproj_camera_init_orthographic(0, 1, 0, 0, NULL, 0, 0, &out), E);
    CK_STATUS(camproj_camera_init_orthographic(1, NAN, 0, 0, NULL, 0, 0, &out), E);
    CK_STATUS(camproj_camera_init_orthographic(1, 1, INFINITY, 0, NULL, 0, 0, &out), E);
    CK_STATUS(camproj_camera_init_orthographic(1, 1, 0, 0, NULL, 0, 0, NULL), E);
    CK_STATUS(camproj_camera_validate(NULL), E);
    camproj_camera broken = cam;
    broken.model = (camproj_camera_model)9;
    CK_STATUS(camproj_camera_validate(&broken), E);
    broken = cam;
    broken.image_plane = (camproj_image_plane)3;
    CK_STATUS(camproj_camera_validate(&broken), E);
    broken = cam;
    broken.intrinsics.fy = -1;
    CK_STATUS(camproj_camera_validate(&broken), E);
    broken = cam;
    broken.extrinsics.t.z = INFINITY;
    CK_STATUS(camproj_camera_validate(&broken), E);
    broken = cam;
    broken.model = CAMPROJ_CAMERA_WEAK_PERSPECTIVE;
    broken.reference_depth = 0;
    CK_STATUS(camproj_camera_validate(&broken), E);

    camproj_mat34 p;
    CK_STATUS(camproj_camera_projection_matrix(NULL, &p), E);
    CK_STATUS(camproj_camera_projection_matrix(&cam, NULL), E);
    CK_STATUS(camproj_camera_projection_matrix(&broken, &p), E);
    camproj_extrinsics ext;
    CK_OK(camproj_camera_projection_matrix(&cam, &p));
    CK_STATUS(camproj_decompose_projection_matrix(p, NULL, &ext, NULL), E);
    CK_STATUS(camproj_decompose_projection_matrix(p, &k, NULL, NULL), E);
    p.m[1][1] = NAN;
    CK_STATUS(camproj_decompose_projection_matrix(p, &k, &ext, NULL), E);

    camproj_vec2 px = {1, 2};
    camproj_vec3 w;
    camproj_point_status s;
    CK_STATUS(camproj_project_point(NULL, (camproj_vec3){0, 0, 1}, &px, NULL, &s), E);
    CK_STATUS(camproj_project_point(&broken, (camproj_vec3){0, 0, 1}, &px, NULL, &s), E);
    CK_STATUS(camproj_project_point(&cam, (camproj_vec3){0, 0, 1}, NULL, NULL, &s), E);
    CK_STATUS(camproj_project_point(&cam, (camproj_vec3){0, 0, 1}, &px, NULL, NULL), E);
    ck_assert(px.x == 1 && px.y == 2);
    CK_STATUS(camproj_unproject_pixel(NULL, px, 1, NULL, &w, &s), E);
    CK_STATUS(camproj_unproject_pixel(&broken, px, 1, NULL, &w, &s), E);
    CK_STATUS(camproj_unproject_pixel(&cam, px, 1, NULL, NULL, &s), E);
    CK_STATUS(camproj_unproject_pixel(&cam, px, 1, NULL, &w, NULL), E);
    camproj_solver_options bad_c = {1001, 1e-9};
    CK_STATUS(camproj_unproject_pixel(&cam, px, 1, &bad_c, &w, &s), E);
    /* Point-level problems are statuses, not errors. */
    CK_OK(camproj_unproject_pixel(&cam, px, -1, NULL, &w, &s));
    ck_assert_int_eq(s, CAMPROJ_POINT_BEHIND_CAMERA);
    CK_OK(camproj_unproject_pixel(&cam, px, NAN, NULL, &w, &s));
    ck_assert_int_eq(s, CAMPROJ_POINT_NONFINITE);

    camproj_weak_perspective_report rep;
    double z0, pts[3] = {0, 0, 1};
    camproj_input_view v = camproj_input_packed(pts, 1, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_input_view empty = camproj_input_packed(NULL, 0, 3, CAMPROJ_SCALAR_FLOAT64);
    CK_STATUS(camproj_weak_perspective_reference_depth(NULL, &v, &z0), E);
    CK_STATUS(camproj_weak_perspective_reference_depth(&cam, NULL, &z0), E);
    CK_STATUS(camproj_weak_perspective_reference_depth(&cam, &v, NULL), E);
    CK_STATUS(camproj_weak_perspective_reference_depth(&cam, &empty, &z0), E);
    CK_STATUS(camproj_weak_perspective_error(&cam, 0.0, &v, &rep), E);
    CK_STATUS(camproj_weak_perspective_error(&cam, 1.0, NULL, &rep), E);
    CK_STATUS(camproj_weak_perspective_error(&cam, 1.0, &v, NULL), E);
    CK_STATUS(camproj_weak_perspective_error(NULL, 1.0, &v, &rep), E);
    camproj_camera weak;
    CK_OK(camproj_camera_init_weak_perspective(&cam, 2.0, &weak));
    CK_STATUS(camproj_weak_perspective_error(&weak, 1.0, &v, &rep), E);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("camera");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, intrinsics_from_physical);
    tcase_add_test(tc, front_and_inverted_pinhole);
    tcase_add_test(tc, projection_matrix_matches_pipeline);
    tcase_add_test(tc, decompose_projection_matrix);
    tcase_add_test(tc, weak_perspective);
    tcase_add_test(tc, affine_and_orthographic);
    tcase_add_test(tc, unproject_roundtrip);
    tcase_add_test(tc, point_statuses);
    tcase_add_test(tc, bad_input);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
