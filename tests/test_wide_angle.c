/* The wide-angle lens models (distortion.h): UCM, EUCM, double sphere, FOV, Mei, Fisheye624
 * and COLMAP's thin-prism fisheye. Each against a reference written here from its
 * publication (in double, independently of camproj's formulas), its valid domain against
 * the published closed-form condition, round trips, the unprojection's domain, Mei's model
 * against cv::omnidir, the bulk paths against the per-point one, and bad input. */
#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "camproj/camproj.h"
#include "opencv_shim.h"
#include "test_util.h"
#include "tolerances.h"
#include "wide_angle_lenses.h"

static const camproj_intrinsics test_k = {400.0, 404.0, 1.5, 640.0, 480.0};

static camproj_camera camera_of(const lens_case *l, const camproj_extrinsics *e)
{
    camproj_distortion d = lens_of(l);
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&test_k, e, &d, 0, 0, &cam));
    return cam;
}

/* ---- the published formulas: ray -> distorted normalised point, and the condition under
 * which each publication calls the projection valid ---- */
static double unified_w(double alpha)
{
    return alpha > 0.5 ? (1 - alpha) / alpha : alpha / (1 - alpha);
}

static bool reference_project(const lens_case *l, double X, double Y, double Z, double *xd,
                              double *yd)
{
    const double *k = l->k;
    double r2 = X * X + Y * Y, r = sqrt(r2), d = sqrt(r2 + Z * Z);
    switch (l->model) {
    case CAMPROJ_DISTORTION_UNIFIED: { /* Basalt's UCM: Mei's with alpha = xi / (1 + xi) */
        double den = k[0] * d + (1 - k[0]) * Z;
        *xd = X / den, *yd = Y / den;
        return Z > -unified_w(k[0]) * d;
    }
    case CAMPROJ_DISTORTION_EXTENDED_UNIFIED: { /* Khomutenko, Garcia, Martinet 2016 */
        double rho = sqrt(k[1] * r2 + Z * Z);
        double den = k[0] * rho + (1 - k[0]) * Z;
        *xd = X / den, *yd = Y / den;
        return Z > -unified_w(k[0]) * rho;
    }
    case CAMPROJ_DISTORTION_DOUBLE_SPHERE: { /* Usenko, Demmel, Cremers 2018, eq. 40-45 */
        double xi = k[0], alpha = k[1];
        double d2 = sqrt(r2 + (xi * d + Z) * (xi * d + Z));
        double den = alpha * d2 + (1 - alpha) * (xi * d + Z);
        *xd = X / den, *yd = Y / den;
        /* The paper's cone Z > -w2 d, w2 = (w1 + xi) / sqrt(2 w1 xi + xi^2 + 1), is not
         * where the model folds or its denominator vanishes unless xi = 0 (checked below,
         * domain_is_tight); the condition that is: the second sphere's UCM(alpha) valid
         * for the point (X, Y, xi d + Z) it projects. */
        return xi * d + Z > -unified_w(alpha) * d2;
    }
    case CAMPROJ_DISTORTION_FOV: { /* Devernay and Faugeras 2001, continued as atan2 */
        double rd = atan2(2 * tan(k[0] / 2) * r, Z) / k[0];
        *xd = r > 0 ? X / r * rd : 0, *yd = r > 0 ? Y / r * rd : 0;
        return r > 0 || Z > 0;
    }
    case CAMPROJ_DISTORTION_MEI: { /* Mei and Rives 2007: the sphere, then k1 k2 p1 p2 */
        double xi = k[0];
        double mx = X / (Z + xi * d), my = Y / (Z + xi * d);
        double s = mx * mx + my * my, radial = 1 + k[1] * s + k[2] * s * s;
        *xd = mx * radial + 2 * k[3] * mx * my + k[4] * (s + 2 * mx * mx);
        *yd = my * radial + k[3] * (s + 2 * my * my) + 2 * k[4] * mx * my;
        return Z > -fmin(xi, 1 / xi) * d;
    }
    case CAMPROJ_DISTORTION_FISHEYE624: { /* Project Aria's Fisheye624 */
        double theta = atan2(r, Z), t2 = theta * theta, radial = 1, t = 1;
        for (int i = 0; i < 6; i++)
            t *= t2, radial += k[i] * t;
        double xr = r > 0 ? theta * radial * X / r : X / Z;
        double yr = r > 0 ? theta * radial * Y / r : Y / Z;
        double s = xr * xr + yr * yr;
        *xd = xr + 2 * k[7] * xr * yr + k[6] * (s + 2 * xr * xr) + k[8] * s + k[9] * s * s;
        *yd = yr + 2 * k[6] * xr * yr + k[7] * (s + 2 * yr * yr) + k[10] * s + k[11] * s * s;
        return true;
    }
    default: { /* COLMAP's THIN_PRISM_FISHEYE */
        double theta = atan2(r, Z);
        double u = r > 0 ? theta * X / r : X / Z, v = r > 0 ? theta * Y / r : Y / Z;
        double s = u * u + v * v;
        double radial = k[0] * s + k[1] * s * s + k[4] * s * s * s + k[5] * s * s * s * s;
        *xd = u + u * radial + 2 * k[2] * u * v + k[3] * (s + 2 * u * u) + k[6] * s;
        *yd = v + v * radial + 2 * k[3] * u * v + k[2] * (s + 2 * v * v) + k[7] * s;
        return true;
    }
    }
}

static camproj_image_view f32_plane(float *data, uint32_t w, uint32_t h)
{
    return (camproj_image_view){data, w, h, w * sizeof(float), 1, CAMPROJ_PIXEL_F32};
}

static camproj_extrinsics test_pose(test_rng *rng)
{
    camproj_extrinsics e;
    CK_OK(camproj_rotation_from_rvec(rng_rvec(rng, 3.0), &e.R));
    e.t = (camproj_vec3){rng_uniform(rng, -1, 1), rng_uniform(rng, -1, 1), rng_uniform(rng, -1, 1)};
    return e;
}

/* Every lens's pixels against its publication, inside the domain (behind the camera's
 * plane included), and the domain's statuses against the publication's condition. */
START_TEST(projection_matches_publications)
{
    const lens_case *l = &wide_lenses[_i];
    test_rng rng = {0x3a1 + (uint64_t)_i};
    camproj_extrinsics e = test_pose(&rng);
    camproj_camera cam = camera_of(l, &e);
    double edge = valid_angle(&cam.distortion);
    ck_assert_msg(edge > 1.2 && edge <= M_PI, "%s: valid angle %g", l->name, edge);
    err_stats err = err_begin(l->name);
    size_t beyond = 0, behind_plane = 0;
    for (int i = 0; i < 4000 / TEST_SANITIZED_SHARE; i++) {
        double theta = rng_uniform(&rng, 0, fmin(M_PI, 1.15 * edge));
        if (fabs(theta - edge) < 1e-6)
            continue;
        camproj_vec3 c = ray_at(theta, rng_uniform(&rng, -M_PI, M_PI), rng_uniform(&rng, 0.3, 30));
        camproj_vec3 w;
        CK_OK(camproj_camera_to_world(&e, c, &w));
        camproj_vec2 px;
        camproj_point_status st;
        CK_OK(camproj_project_point(&cam, w, &px, NULL, &st));
        double xd, yd;
        bool published_valid = reference_project(l, c.x, c.y, c.z, &xd, &yd);
        if (theta > edge) {
            ck_assert_msg(st == CAMPROJ_POINT_OUT_OF_DOMAIN, "%s: theta %.9g beyond %.9g is %s",
                          l->name, theta, edge, camproj_point_status_name(st));
            /* Beyond camproj's edge the publication's condition fails too, or (where the
             * model folds) the map stops being one-to-one: checked by domain_is_tight. */
            beyond++;
            continue;
        }
        ck_assert_msg(st == CAMPROJ_POINT_OK, "%s: theta %.9g inside %.9g is %s", l->name, theta,
                      edge, camproj_point_status_name(st));
        ck_assert_msg(published_valid, "%s: theta %.9g valid in camproj, not in the publication",
                      l->name, theta);
        behind_plane += c.z <= 0;
        double u = test_k.fx * xd + test_k.skew * yd + test_k.cx, v = test_k.fy * yd + test_k.cy;
        err_add(&err, hypot(px.x - u, px.y - v) / (1 + hypot(u, v)));
    }
    ERR_CHECK(err, TOL_WIDE_ANGLE_VS_PUBLICATION_RELATIVE);
    if (edge < 0.99 * M_PI)
        ck_assert_msg(beyond > 100 / TEST_SANITIZED_SHARE, "%s: %zu rays beyond the edge", l->name, beyond);
    if (edge > M_PI / 2 + 0.05)
        ck_assert_msg(behind_plane > 100 / TEST_SANITIZED_SHARE, "%s: %zu rays behind the plane", l->name, behind_plane);
}
END_TEST

/* The radius along a ray at angle theta (azimuth 0), by the publication. */
static double published_radius(const lens_case *l, double theta)
{
    double xd, yd;
    camproj_vec3 c = ray_at(theta, 0.3, 1.0);
    reference_project(l, c.x, c.y, c.z, &xd, &yd);
    return hypot(xd, yd);
}

/* The domain is the publication's: for the unified family and Mei, camproj's edge is where
 * the published condition changes; wherever a model folds (alpha > 1/2, xi > 1, the fisheye
 * polynomials) the radius grows up to the edge and shrinks right after it; elsewhere it
 * grows without bound towards it. */
START_TEST(domain_is_tight)
{
    const lens_case *l = &wide_lenses[_i];
    camproj_distortion d = lens_of(l);
    double edge = valid_angle(&d);
    double xd, yd;
    if (l->model != CAMPROJ_DISTORTION_FISHEYE624 &&
        l->model != CAMPROJ_DISTORTION_THIN_PRISM_FISHEYE && edge < M_PI) {
        camproj_vec3 in = ray_at(edge * (1 - 1e-9), 0.3, 1), out = ray_at(edge * (1 + 1e-9), 0.3, 1);
        ck_assert_msg(reference_project(l, in.x, in.y, in.z, &xd, &yd), "%s: inside", l->name);
        ck_assert_msg(!reference_project(l, out.x, out.y, out.z, &xd, &yd), "%s: outside",
                      l->name);
    }
    /* Monotone up to the edge. */
    double prev = 0;
    for (int i = 1; i <= 2000; i++) {
        double rd = published_radius(l, edge * (1 - 1e-6) * i / 2000);
        ck_assert_msg(rd > prev, "%s: the radius shrinks inside the domain (step %d)", l->name, i);
        prev = rd;
    }
    /* The valid distorted radius is the radial image of the edge: Mei's without p1, p2. */
    lens_case radial = *l;
    if (l->model == CAMPROJ_DISTORTION_MEI)
        radial.k[3] = radial.k[4] = 0;
    double rd_edge = published_radius(&radial, edge * (1 - 1e-7));
    double valid_rd = NAN;
    CK_OK(camproj_distortion_valid_domain(&d, NULL, &valid_rd));
    bool folds = (l->model == CAMPROJ_DISTORTION_UNIFIED && l->k[0] > 0.5) ||
                 (l->model == CAMPROJ_DISTORTION_EXTENDED_UNIFIED && l->k[0] > 0.5) ||
                 (l->model == CAMPROJ_DISTORTION_DOUBLE_SPHERE && l->k[1] > 0.5) ||
                 (l->model == CAMPROJ_DISTORTION_MEI && l->k[0] > 1);
    if (folds) {
        ck_assert_msg(published_radius(&radial, edge * (1 + 1e-4)) < rd_edge, "%s: no fold at the edge",
                      l->name);
        ck_assert_msg(fabs(valid_rd - rd_edge) < 1e-5 * rd_edge, "%s: edge radius %.12g vs %.12g",
                      l->name, valid_rd, rd_edge);
    } else if (l->model != CAMPROJ_DISTORTION_FOV && l->model != CAMPROJ_DISTORTION_FISHEYE624 &&
               l->model != CAMPROJ_DISTORTION_THIN_PRISM_FISHEYE) {
        ck_assert_msg(isinf(valid_rd), "%s: edge radius %g", l->name, valid_rd);
        ck_assert_msg(rd_edge > 100, "%s: the radius stays at %g near the edge", l->name, rd_edge);
    }
}
END_TEST

/* The fisheye polynomials fold where their radial map turns: camproj's edge is there. */
START_TEST(fisheye_polynomials_fold_at_the_edge)
{
    /* Radial terms only, so the fold is exactly where d(theta g) / d theta = 0. */
    const lens_case l624 = {"Fisheye624, radial", CAMPROJ_DISTORTION_FISHEYE624, 12, {-0.2, 0.01}};
    const lens_case ltp = {"thin prism, radial", CAMPROJ_DISTORTION_THIN_PRISM_FISHEYE, 8, {-0.2, 0.01}};
    const lens_case *ls[2] = {&l624, &ltp};
    for (int i = 0; i < 2; i++) {
        camproj_distortion d = lens_of(ls[i]);
        double edge = valid_angle(&d);
        /* theta (1 - 0.2 t^2 + 0.01 t^4)' = 1 - 0.6 t^2 + 0.05 t^4 = 0 */
        double t2 = (0.6 - sqrt(0.36 - 0.2)) / 0.1;
        ck_assert_msg(fabs(edge - sqrt(t2)) < 1e-9, "%s: edge %.12g vs %.12g", ls[i]->name, edge,
                      sqrt(t2));
        double rd;
        CK_OK(camproj_distortion_valid_domain(&d, NULL, &rd));
        ck_assert_msg(fabs(rd - published_radius(ls[i], edge)) < 1e-9, "%s", ls[i]->name);
    }
}
END_TEST

/* Points in front: world -> pixel -> world with the depth. Points behind the camera's plane
 * inside the domain get a pixel, which unprojects as BEHIND_CAMERA: no positive depth z
 * sees it (and it has no normalised point to compare). */
START_TEST(round_trips)
{
    const lens_case *l = &wide_lenses[_i];
    test_rng rng = {0x77 + (uint64_t)_i};
    camproj_extrinsics e = test_pose(&rng);
    camproj_camera cam = camera_of(l, &e);
    double edge = valid_angle(&cam.distortion);
    err_stats world = err_begin(l->name);
    size_t behind = 0;
    for (int i = 0; i < 2000 / TEST_SANITIZED_SHARE; i++) {
        double theta = rng_uniform(&rng, 0, edge * (1 - 1e-3));
        camproj_vec3 c = ray_at(theta, rng_uniform(&rng, -M_PI, M_PI), rng_uniform(&rng, 0.5, 20));
        camproj_vec3 w, back;
        CK_OK(camproj_camera_to_world(&e, c, &w));
        camproj_vec2 px;
        camproj_point_status st;
        double depth;
        CK_OK(camproj_project_point(&cam, w, &px, &depth, &st));
        ck_assert_int_eq(st, CAMPROJ_POINT_OK);
        /* Near a pole (UCM-like models with alpha < 1/2, Mei with xi < 1) pixels run off to
         * 1e12 px; the solvers start from the pixel, and Newton's steps on a quintic take
         * more than the 50 iterations allowed to come back from there (NOT_CONVERGED is
         * what they say). No sensor reaches 20 focal lengths from its centre. */
        if (hypot(px.x - test_k.cx, px.y - test_k.cy) > 20 * test_k.fx)
            continue;
        CK_OK(camproj_unproject_pixel(&cam, px, c.z > 0 ? depth : 1.0, NULL, &back, &st));
        if (c.z <= 1e-6 * hypot(c.x, c.y)) {
            if (c.z < -1e-6 * hypot(c.x, c.y)) {
                ck_assert_msg(st == CAMPROJ_POINT_BEHIND_CAMERA, "%s: %s", l->name,
                              camproj_point_status_name(st));
                behind++;
            }
            continue;
        }
        ck_assert_msg(st == CAMPROJ_POINT_OK, "%s: theta %.17g (edge %.17g) unprojects as %s",
                      l->name, theta, edge, camproj_point_status_name(st));
        err_add(&world, hypot(hypot(back.x - w.x, back.y - w.y), back.z - w.z) /
                            hypot(hypot(c.x, c.y), c.z));
    }
    ERR_CHECK(world, TOL_WIDE_ANGLE_ROUNDTRIP_RELATIVE);
    if (edge > M_PI / 2 + 0.1)
        ck_assert_msg(behind > 50 / TEST_SANITIZED_SHARE, "%s: %zu", l->name, behind);
}
END_TEST

/* Pixels beyond the image of the domain's edge are OUT_OF_DOMAIN; FOV's pixels between
 * 90 degrees and its edge see rays behind the plane. */
START_TEST(unprojection_domain)
{
    const lens_case *l = &wide_lenses[_i];
    camproj_camera cam = camera_of(l, NULL);
    double rd = NAN;
    CK_OK(camproj_distortion_valid_domain(&cam.distortion, NULL, &rd));
    if (!isfinite(rd))
        return;
    /* Tangential terms move the image of the edge off the circle of the radial image by
     * about their size: the models with them are probed farther from it. */
    bool tangential = l->model == CAMPROJ_DISTORTION_MEI ||
                      l->model == CAMPROJ_DISTORTION_FISHEYE624 ||
                      l->model == CAMPROJ_DISTORTION_THIN_PRISM_FISHEYE;
    double margin = tangential ? 1e-2 : 1e-6;
    for (int side = 0; side < 2; side++) {
        double r = rd * (side ? 1 + margin : 1 - margin);
        camproj_vec2 px = {test_k.fx * r * 0.6 + test_k.skew * r * 0.8 + test_k.cx,
                           test_k.fy * r * 0.8 + test_k.cy};
        camproj_vec3 w;
        camproj_point_status st;
        CK_OK(camproj_unproject_pixel(&cam, px, 2.0, NULL, &w, &st));
        if (side)
            ck_assert_msg(st == CAMPROJ_POINT_OUT_OF_DOMAIN, "%s: %s", l->name,
                          camproj_point_status_name(st));
        else
            ck_assert_msg(st != CAMPROJ_POINT_OUT_OF_DOMAIN && st != CAMPROJ_POINT_NOT_CONVERGED,
                          "%s: inside the edge, %s", l->name, camproj_point_status_name(st));
    }
}
END_TEST

/* Mei's model against cv::omnidir: projection (with skew), undistortion to normalised
 * points, and the perspective undistortion map. */
START_TEST(mei_vs_omnidir)
{
    for (int c = 7; c <= 8; c++) {
        const lens_case *l = &wide_lenses[c];
        test_rng rng = {0x0e1 + (uint64_t)c};
        camproj_extrinsics e = test_pose(&rng);
        camproj_camera cam = camera_of(l, &e);
        double edge = valid_angle(&cam.distortion);
        enum { N = 3000 };
        static double xyz[N][3], uv[N][2], ref[N][2];
        for (int i = 0; i < N; i++) {
            camproj_vec3 cp =
                ray_at(rng_uniform(&rng, 0, 0.999 * edge), rng_uniform(&rng, -M_PI, M_PI),
                       rng_uniform(&rng, 0.5, 20));
            camproj_vec3 w;
            CK_OK(camproj_camera_to_world(&e, cp, &w));
            xyz[i][0] = w.x, xyz[i][1] = w.y, xyz[i][2] = w.z;
        }
        camproj_vec3 rvec;
        CK_OK(camproj_rotation_to_rvec(e.R, &rvec));
        double rv[3] = {rvec.x, rvec.y, rvec.z}, tv[3] = {e.t.x, e.t.y, e.t.z};
        double K[9] = {test_k.fx, test_k.skew, test_k.cx, 0, test_k.fy, test_k.cy, 0, 0, 1};
        shim_omnidir_project_points(&xyz[0][0], N, rv, tv, K, l->k[0], l->k + 1, &ref[0][0]);
        err_stats proj = err_begin("Mei vs cv::omnidir::projectPoints (relative)");
        for (int i = 0; i < N; i++) {
            camproj_point_status st;
            camproj_vec2 px;
            CK_OK(camproj_project_point(&cam, (camproj_vec3){xyz[i][0], xyz[i][1], xyz[i][2]}, &px,
                                        NULL, &st));
            ck_assert_int_eq(st, CAMPROJ_POINT_OK);
            uv[i][0] = px.x, uv[i][1] = px.y;
            /* Relative: near Mei's pole (xi < 1) pixels reach 1e12. */
            err_add(&proj, hypot(px.x - ref[i][0], px.y - ref[i][1]) / (1 + hypot(px.x, px.y)));
        }
        ERR_CHECK(proj, TOL_WIDE_ANGLE_VS_PUBLICATION_RELATIVE);
        /* Undistortion of those pixels whose rays are in front (omnidir's answer is x/z). */
        shim_omnidir_undistort_points(&uv[0][0], N, K, l->k[0], l->k + 1, &ref[0][0]);
        camproj_context *ctx = cpu_context(2);
        static double got[N][2];
        unsigned char st[N];
        camproj_input_view in = camproj_input_packed(uv, N, 2, CAMPROJ_SCALAR_FLOAT64);
        camproj_undistort_outputs o = {camproj_output_packed(got, N, 2, CAMPROJ_SCALAR_FLOAT64),
                                       camproj_output_packed(st, N, 1, CAMPROJ_SCALAR_UINT8)};
        CK_OK(camproj_undistort_pixels(ctx, &cam, &in, NULL, &o, NULL));
        err_stats und = err_begin("Mei vs cv::omnidir::undistortPoints (normalised)");
        for (int i = 0; i < N; i++) {
            camproj_vec3 cp;
            CK_OK(camproj_world_to_camera(&e, (camproj_vec3){xyz[i][0], xyz[i][1], xyz[i][2]}, &cp));
            if (cp.z < 0.2 * hypot(cp.x, cp.y) || hypot(uv[i][0] - test_k.cx, uv[i][1] - test_k.cy) > 20 * test_k.fx) {
                if (st[i] == CAMPROJ_POINT_NOT_CONVERGED)
                    continue; /* beyond 20 focal lengths, as in round_trips */
                ck_assert_int_eq(st[i], cp.z > 0 ? CAMPROJ_POINT_OK : CAMPROJ_POINT_BEHIND_CAMERA);
                continue;
            }
            ck_assert_int_eq(st[i], CAMPROJ_POINT_OK);
            /* camproj against the truth, and OpenCV's fixed 20 iterations against it too. */
            double tx = cp.x / cp.z, ty = cp.y / cp.z;
            ck_assert_msg(hypot(got[i][0] - tx, got[i][1] - ty) < 1e-9 * (1 + hypot(tx, ty)),
                          "point %d: %g %g vs %g %g", i, got[i][0], got[i][1], tx, ty);
            err_add(&und, hypot(got[i][0] - ref[i][0], got[i][1] - ref[i][1]));
        }
        ERR_CHECK(und, TOL_MEI_UNDISTORT_VS_OMNIDIR);
        /* The perspective map of a 320 x 240 view. */
        enum { W = 320, H = 240 };
        static float mx[W * H], my[W * H], cx[W * H], cy[W * H];
        double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        camproj_intrinsics nk = {150, 150, 0, 160, 120};
        double NK[9] = {nk.fx, 0, nk.cx, 0, nk.fy, nk.cy, 0, 0, 1};
        shim_omnidir_undistort_map(K, l->k[0], l->k + 1, R, NK, W, H, 1, mx, my);
        camproj_map_options mo = {NULL, &nk, CAMPROJ_VIEW_PINHOLE};
        camproj_map_outputs mout = {{0}, f32_plane(cx, W, H), f32_plane(cy, W, H), {0}};
        CK_OK(camproj_undistort_map(ctx, &cam, &mo, &mout, NULL));
        err_stats map = err_begin("Mei map vs cv::omnidir::initUndistortRectifyMap (px)");
        for (int i = 0; i < W * H; i++) {
            ck_assert(isfinite(cx[i]) && isfinite(cy[i]) && isfinite(mx[i]) && isfinite(my[i]));
            err_add(&map, hypot(cx[i] - mx[i], cy[i] - my[i]));
        }
        ERR_CHECK(map, TOL_MAP_VS_OPENCV_PX);
        camproj_context_destroy(ctx);
    }
}
END_TEST

/* The bulk paths (projection, unprojection, undistortion, maps) give the per-point answer,
 * byte for byte, on the CPU backend. */
START_TEST(bulk_paths_agree)
{
    const lens_case *l = &wide_lenses[_i];
    test_rng rng = {0xb0 + (uint64_t)_i};
    camproj_extrinsics e = test_pose(&rng);
    camproj_camera cam = camera_of(l, &e);
    cam.image_width = 1280, cam.image_height = 960;
    double edge = valid_angle(&cam.distortion);
    enum { N = 3000 / TEST_SANITIZED_SHARE };
    static double xyz[N][3], uv[N][2], depth[N], back[N][3];
    unsigned char st[N], st2[N];
    for (int i = 0; i < N; i++) {
        camproj_vec3 c = ray_at(rng_uniform(&rng, 0, fmin(M_PI, 1.1 * edge)),
                                rng_uniform(&rng, -M_PI, M_PI), rng_uniform(&rng, 0.5, 20));
        camproj_vec3 w;
        CK_OK(camproj_camera_to_world(&e, c, &w));
        xyz[i][0] = w.x, xyz[i][1] = w.y, xyz[i][2] = w.z;
    }
    xyz[5][1] = NAN;
    camproj_context *ctx = cpu_context(2);
    camproj_input_view in = camproj_input_packed(xyz, N, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs po = {camproj_output_packed(uv, N, 2, CAMPROJ_SCALAR_FLOAT64),
                                     camproj_output_packed(depth, N, 1, CAMPROJ_SCALAR_FLOAT64),
                                     camproj_output_packed(st, N, 1, CAMPROJ_SCALAR_UINT8)};
    CK_OK(camproj_project_points(ctx, &cam, &in, &po, NULL));
    size_t counted[CAMPROJ_POINT_STATUS_COUNT] = {0};
    for (int i = 0; i < N; i++) {
        camproj_vec2 px;
        camproj_point_status s;
        double dz;
        CK_OK(camproj_project_point(&cam, (camproj_vec3){xyz[i][0], xyz[i][1], xyz[i][2]}, &px,
                                    &dz, &s));
        ck_assert_int_eq(st[i], s);
        ck_assert(memcmp(&px.x, &uv[i][0], 8) == 0 && memcmp(&px.y, &uv[i][1], 8) == 0);
        counted[s]++;
    }
    ck_assert(counted[CAMPROJ_POINT_OK] > 0);
    ck_assert(counted[CAMPROJ_POINT_OUT_OF_DOMAIN] > 0 || edge > 0.99 * M_PI);
    /* Unprojection of the valued pixels at their depth. */
    camproj_input_view pin = camproj_input_packed(uv, N, 2, CAMPROJ_SCALAR_FLOAT64);
    camproj_input_view zin = camproj_input_packed(depth, N, 1, CAMPROJ_SCALAR_FLOAT64);
    camproj_unprojection_outputs uo = {camproj_output_packed(back, N, 3, CAMPROJ_SCALAR_FLOAT64),
                                       camproj_output_packed(st2, N, 1, CAMPROJ_SCALAR_UINT8)};
    CK_OK(camproj_unproject_pixels(ctx, &cam, &pin, &zin, NULL, &uo, NULL));
    for (int i = 0; i < N; i++) {
        camproj_vec3 w;
        camproj_point_status s;
        CK_OK(camproj_unproject_pixel(&cam, (camproj_vec2){uv[i][0], uv[i][1]}, depth[i], NULL, &w,
                                      &s));
        ck_assert_int_eq(st2[i], s);
        ck_assert(memcmp(&w, back[i], sizeof w) == 0 || s != CAMPROJ_POINT_OK);
    }
    /* The map of a small pinhole view, against the projection of each pixel's ray. */
    enum { W = 64, H = 48 };
    static float mx[W * H], my[W * H];
    unsigned char ms[W * H];
    camproj_intrinsics nk = {30, 30, 0, 31.5, 23.5};
    camproj_map_options mo = {NULL, &nk, CAMPROJ_VIEW_PINHOLE};
    camproj_map_outputs mout = {{0}, f32_plane(mx, W, H), f32_plane(my, W, H),
                                {ms, W, H, W, 1, CAMPROJ_PIXEL_U8}};
    CK_OK(camproj_undistort_map(ctx, &cam, &mo, &mout, NULL));
    camproj_camera lens_only = camera_of(l, NULL);
    for (int v = 0; v < H; v++)
        for (int u = 0; u < W; u++) {
            camproj_vec2 px;
            camproj_point_status s;
            camproj_vec3 ray = {(u - nk.cx) / nk.fx, (v - nk.cy) / nk.fy, 1};
            CK_OK(camproj_project_point(&lens_only, ray, &px, NULL, &s));
            ck_assert_int_eq(ms[v * W + u], s);
            if (s == CAMPROJ_POINT_OK)
                ck_assert(fabs(mx[v * W + u] - px.x) <= 1e-4 * (1 + fabs(px.x)) &&
                          fabs(my[v * W + u] - px.y) <= 1e-4 * (1 + fabs(px.y)));
        }
    camproj_context_destroy(ctx);
}
END_TEST

START_TEST(bad_input)
{
    camproj_distortion d;
    const double a[2] = {1.2, 1.0};
    CK_STATUS(camproj_distortion_init(CAMPROJ_DISTORTION_UNIFIED, a, 1, &d),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_ptr_nonnull(strstr(camproj_last_error_message(), "alpha"));
    const double b[2] = {0.5, 0.0};
    CK_STATUS(camproj_distortion_init(CAMPROJ_DISTORTION_EXTENDED_UNIFIED, b, 2, &d),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_ptr_nonnull(strstr(camproj_last_error_message(), "beta"));
    const double ds[2] = {1.0, 0.5};
    CK_STATUS(camproj_distortion_init(CAMPROJ_DISTORTION_DOUBLE_SPHERE, ds, 2, &d),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_ptr_nonnull(strstr(camproj_last_error_message(), "xi"));
    const double fov[1] = {M_PI};
    CK_STATUS(camproj_distortion_init(CAMPROJ_DISTORTION_FOV, fov, 1, &d),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    const double mei[5] = {-0.1, 0, 0, 0, 0};
    CK_STATUS(camproj_distortion_init(CAMPROJ_DISTORTION_MEI, mei, 5, &d),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_distortion_init(CAMPROJ_DISTORTION_MEI, mei, 4, &d),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_ptr_nonnull(strstr(camproj_last_error_message(), "count 4"));
    const double nan12[12] = {0, 0, 0, NAN};
    CK_STATUS(camproj_distortion_init(CAMPROJ_DISTORTION_FISHEYE624, nan12, 12, &d),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    d.model = (camproj_distortion_model)10;
    d.count = 1;
    double angle;
    CK_STATUS(camproj_distortion_valid_angle(&d, &angle), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_distortion_valid_angle(NULL, &angle), CAMPROJ_ERROR_INVALID_ARGUMENT);
    /* cv::projectPoints' Jacobian layout has no columns for these lenses. */
    camproj_camera cam = camera_of(&wide_lenses[0], NULL);
    camproj_context *ctx = cpu_context(1);
    double xyz[3] = {0.1, 0.2, 1}, jac[22];
    camproj_input_view in = camproj_input_packed(xyz, 1, 3, CAMPROJ_SCALAR_FLOAT64);
    CK_STATUS(camproj_project_jacobian_opencv(ctx, &cam, NULL, &in, jac, 22, NULL, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_ptr_nonnull(strstr(camproj_last_error_message(), "no layout"));
    camproj_context_destroy(ctx);
    /* The valid angles of the plain models. */
    camproj_distortion none = camproj_distortion_none();
    CK_OK(camproj_distortion_valid_angle(&none, &angle));
    ck_assert(angle == M_PI / 2);
}
END_TEST

/* The new-camera helpers with a wide-angle lens: alpha 0's region of the new image has a
 * source inside the photograph at every pixel, alpha 1 keeps the whole border; a sensor
 * whose corners see behind the camera's plane is an error that says so. */
START_TEST(new_camera_helpers)
{
    const lens_case *l = &wide_lenses[_i];
    camproj_distortion d = lens_of(l);
    /* Mei's focal length is in its xi form: 1 + xi times the others' for the same view. */
    double f = l->model == CAMPROJ_DISTORTION_MEI ? 200 * (1 + l->k[0]) : 200;
    camproj_intrinsics k = {f, f, 0, 159.5, 119.5};
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&k, NULL, &d, 320, 240, &cam));
    camproj_intrinsics nk;
    camproj_roi roi;
    CK_OK(camproj_new_intrinsics_alpha(&cam, 0.0, 0, 0, &nk, &roi));
    ck_assert(roi.width > 50 && roi.height > 50);
    enum { W = 320, H = 240 };
    static float mx[W * H], my[W * H];
    camproj_context *ctx = cpu_context(2);
    camproj_map_options mo = {NULL, &nk, CAMPROJ_VIEW_PINHOLE};
    camproj_map_outputs out = {{0}, f32_plane(mx, W, H), f32_plane(my, W, H), {0}};
    CK_OK(camproj_undistort_map(ctx, &cam, &mo, &out, NULL));
    for (int v = roi.y; v < roi.y + roi.height; v++)
        for (int u = roi.x; u < roi.x + roi.width; u++) {
            float x = mx[v * W + u], y = my[v * W + u];
            ck_assert_msg(x >= -0.5f - 1e-3f && x <= W - 0.5f + 1e-3f && y >= -0.5f - 1e-3f &&
                              y <= H - 0.5f + 1e-3f,
                          "%s: pixel %d %d of the region maps to %g %g", l->name, u, v, x, y);
        }
    CK_OK(camproj_new_intrinsics_alpha(&cam, 1.0, 0, 0, &nk, NULL));
    for (int i = 0; i <= 8; i++) {
        /* The border's midpoints and corners, undistorted into the new image. */
        double u = i % 3 * (W - 1) / 2.0, v = i / 3 * (H - 1) / 2.0;
        camproj_vec3 w;
        camproj_point_status st;
        CK_OK(camproj_unproject_pixel(&cam, (camproj_vec2){u, v}, 1.0, NULL, &w, &st));
        ck_assert_int_eq(st, CAMPROJ_POINT_OK);
        double nu = nk.fx * w.x / w.z + nk.cx, nv = nk.fy * w.y / w.z + nk.cy;
        ck_assert_msg(nu > -0.5 - 1e-6 && nu < W - 0.5 + 1e-6 && nv > -0.5 - 1e-6 &&
                          nv < H - 0.5 + 1e-6,
                      "%s: border point %d lands at %g %g", l->name, i, nu, nv);
    }
    /* A focal length that puts the corners beyond 90 degrees. */
    camproj_intrinsics wide = {0.3 * f, 0.3 * f, 0, 159.5, 119.5};
    CK_OK(camproj_camera_init_perspective(&wide, NULL, &d, 320, 240, &cam));
    double edge = valid_angle(&d);
    camproj_vec3 w;
    camproj_point_status st;
    CK_OK(camproj_unproject_pixel(&cam, (camproj_vec2){0, 0}, 1.0, NULL, &w, &st));
    if (st == CAMPROJ_POINT_BEHIND_CAMERA) {
        CK_STATUS(camproj_new_intrinsics_alpha(&cam, 0.5, 0, 0, &nk, NULL),
                  CAMPROJ_ERROR_INVALID_ARGUMENT);
        ck_assert_ptr_nonnull(strstr(camproj_last_error_message(), "behind_camera"));
    } else {
        ck_assert_msg(edge < M_PI / 2 + 0.3 || st == CAMPROJ_POINT_OUT_OF_DOMAIN, "%s: %s",
                      l->name, camproj_point_status_name(st));
    }
    camproj_context_destroy(ctx);
}
END_TEST

/* The map's target projections against cv::omnidir::initUndistortRectifyMap for a Mei
 * camera that sees 290 degrees. omnidir's views have axes of their own (its cylinder is
 * about the optical axis, its longitude-latitude image transposed, its stereographic view
 * looks along -y), so each test finds the omnidir rotation Q^T R and matrix P that ask for
 * the same rays: Q takes omnidir's view frame to camproj's. */
START_TEST(views_vs_omnidir)
{
    const lens_case mei = {"Mei xi 1.2", CAMPROJ_DISTORTION_MEI, 5, {1.2, -0.05, 0.004, -2e-4, 3e-4}};
    camproj_distortion d = lens_of(&mei);
    camproj_intrinsics k = {600 * 2.2, 605 * 2.2, 0.7, 639.5, 479.5};
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&k, NULL, &d, 1280, 960, &cam));
    double K[9] = {k.fx, k.skew, k.cx, 0, k.fy, k.cy, 0, 0, 1};
    camproj_context *ctx = cpu_context(2);
    enum { W = TEST_SANITIZED_SHARE > 1 ? 180 : 360, H = TEST_SANITIZED_SHARE > 1 ? 90 : 180 };
    static float cx[W * H], cy[W * H], ox[W * H], oy[W * H];
    unsigned char st[W * H];
    camproj_mat3 R;
    CK_OK(camproj_view_rotation(0.3, -0.2, 0.1, &R));
    static const struct {
        camproj_view_projection view;
        int omnidir_flag;
        double q[9]; /* Q, row-major: omnidir's view frame -> camproj's */
        double fov_x, fov_y;
        const char *name;
    } views[] = {
        {CAMPROJ_VIEW_PINHOLE, 1, {1, 0, 0, 0, 1, 0, 0, 0, 1}, 2.0, 1.5, "pinhole"},
        {CAMPROJ_VIEW_CYLINDRICAL, 2, {0, 1, 0, 0, 0, 1, 1, 0, 0}, 4.0, 2.0, "cylindrical"},
        {CAMPROJ_VIEW_EQUIRECTANGULAR, 3, {0, -1, 0, 1, 0, 0, 0, 0, 1}, 4.5, 2.5, "equirectangular"},
        {CAMPROJ_VIEW_STEREOGRAPHIC, 4, {1, 0, 0, 0, 0, 1, 0, -1, 0}, 4.0, 3.0, "stereographic"},
    };
    for (size_t v = 0; v < sizeof views / sizeof views[0]; v++) {
        camproj_intrinsics nk;
        CK_OK(camproj_view_intrinsics(views[v].view, W, H, views[v].fov_x, views[v].fov_y, &nk));
        camproj_map_options mo = {&R, &nk, views[v].view};
        camproj_map_outputs out = {{0}, f32_plane(cx, W, H), f32_plane(cy, W, H),
                                   {st, W, H, W, 1, CAMPROJ_PIXEL_U8}};
        CK_OK(camproj_undistort_map(ctx, &cam, &mo, &out, NULL));
        /* omnidir's R = Q^T R; its P asks for the same view coordinates. */
        double Ro[9], P[9] = {nk.fx, 0, nk.cx, 0, nk.fy, nk.cy, 0, 0, 1};
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double sum = 0;
                for (int m = 0; m < 3; m++)
                    sum += views[v].q[3 * m + i] * R.m[m][j];
                Ro[3 * i + j] = sum;
            }
        if (views[v].view == CAMPROJ_VIEW_EQUIRECTANGULAR) {
            /* omnidir's rows are its polar angle b + pi/2, its columns the azimuth
             * pi/2 - a: P^-1 = [0, 1/fy, pi/2 - cy/fy; -1/fx, 0, pi/2 + cx/fx; 0 0 1]. */
            camproj_mat3 pinv = {{{0, 1 / nk.fy, M_PI / 2 - nk.cy / nk.fy},
                                  {-1 / nk.fx, 0, M_PI / 2 + nk.cx / nk.fx},
                                  {0, 0, 1}}},
                         pm;
            CK_OK(camproj_mat3_inverse(pinv, &pm));
            memcpy(P, &pm.m[0][0], sizeof P);
        }
        shim_omnidir_undistort_map(K, mei.k[0], mei.k + 1, Ro, P, W, H, views[v].omnidir_flag,
                                   ox, oy);
        char label[96];
        snprintf(label, sizeof label, "%s view vs cv::omnidir (px)", views[v].name);
        err_stats e = err_begin(label);
        size_t valid = 0;
        for (int i = 0; i < W * H; i++) {
            if (st[i] != CAMPROJ_POINT_OK) {
                ck_assert(isnan(cx[i]) && st[i] == CAMPROJ_POINT_OUT_OF_DOMAIN);
                continue;
            }
            valid++;
            err_add(&e, hypot(cx[i] - ox[i], cy[i] - oy[i]));
        }
        ERR_CHECK(e, TOL_MAP_VS_OPENCV_PX);
        ck_assert_msg(valid > W * H / 2, "%s: %zu valid pixels", views[v].name, valid);
    }
    camproj_context_destroy(ctx);
}
END_TEST

/* camproj_view_intrinsics puts the field of view on the image's outer pixel edges, and
 * camproj_view_rotation turns the view's axis by yaw and pitch as documented. */
START_TEST(view_helpers)
{
    static const camproj_view_projection views[4] = {
        CAMPROJ_VIEW_PINHOLE, CAMPROJ_VIEW_CYLINDRICAL, CAMPROJ_VIEW_EQUIRECTANGULAR,
        CAMPROJ_VIEW_STEREOGRAPHIC};
    const double fov[4][2] = {{2.0, 1.2}, {5.0, 1.5}, {2 * M_PI, M_PI}, {4.0, 3.5}};
    camproj_distortion none = camproj_distortion_none();
    camproj_intrinsics unit = {1, 1, 0, 0, 0};
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&unit, NULL, &none, 0, 0, &cam));
    camproj_context *ctx = cpu_context(1);
    for (int v = 0; v < 4; v++) {
        enum { W = 41, H = 31 };
        camproj_intrinsics nk;
        CK_OK(camproj_view_intrinsics(views[v], W, H, fov[v][0], fov[v][1], &nk));
        ck_assert(nk.cx == 20 && nk.cy == 15 && nk.skew == 0);
        /* The rays of the left edge's middle and the top edge's middle, as the map sees
         * them: the angle off the axis of a point of the identity camera's image plane. */
        double a = (-0.5 - nk.cx) / nk.fx, b = (-0.5 - nk.cy) / nk.fy;
        double ang_x, ang_y;
        switch (views[v]) {
        case CAMPROJ_VIEW_PINHOLE: ang_x = atan(-a), ang_y = atan(-b); break;
        case CAMPROJ_VIEW_CYLINDRICAL: ang_x = -a, ang_y = atan(-b); break;
        case CAMPROJ_VIEW_EQUIRECTANGULAR: ang_x = -a, ang_y = -b; break;
        default: ang_x = 2 * atan(-a / 2), ang_y = 2 * atan(-b / 2); break;
        }
        ck_assert_msg(fabs(ang_x - fov[v][0] / 2) < 1e-14 && fabs(ang_y - fov[v][1] / 2) < 1e-14,
                      "view %d: %g %g", v, ang_x, ang_y);
        /* The map of the identity camera through a view: the centre pixel sees the axis. */
        float mx[W * H], my[W * H];
        camproj_map_options mo = {NULL, &nk, views[v]};
        camproj_map_outputs out = {{0}, f32_plane(mx, W, H), f32_plane(my, W, H), {0}};
        CK_OK(camproj_undistort_map(ctx, &cam, &mo, &out, NULL));
        ck_assert(fabs(mx[15 * W + 20]) < 1e-6 && fabs(my[15 * W + 20]) < 1e-6);
    }
    camproj_mat3 R;
    CK_OK(camproj_view_rotation(0.4, 0.25, 0.3, &R));
    /* R^T z is the view's axis in the camera's frame: yaw to the right, pitch up. */
    const double axis[3] = {cos(0.25) * sin(0.4), -sin(0.25), cos(0.25) * cos(0.4)};
    for (int i = 0; i < 3; i++)
        ck_assert(fabs(R.m[2][i] - axis[i]) < 1e-15);
    camproj_intrinsics nk;
    CK_STATUS(camproj_view_intrinsics(CAMPROJ_VIEW_PINHOLE, 10, 10, M_PI, 1, &nk),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_view_intrinsics(CAMPROJ_VIEW_EQUIRECTANGULAR, 10, 0, 1, 1, &nk),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_view_intrinsics((camproj_view_projection)7, 10, 10, 1, 1, &nk),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_view_rotation(NAN, 0, 0, &R), CAMPROJ_ERROR_INVALID_ARGUMENT);
    /* A weak perspective camera has only the pinhole view; unknown views are refused. */
    camproj_camera weak;
    CK_OK(camproj_camera_init_weak_perspective(&cam, 2.0, &weak));
    float m1[4], m2[4];
    camproj_map_options mo = {NULL, &unit, CAMPROJ_VIEW_EQUIRECTANGULAR};
    camproj_map_outputs out = {{0}, f32_plane(m1, 2, 2), f32_plane(m2, 2, 2), {0}};
    CK_STATUS(camproj_undistort_map(ctx, &weak, &mo, &out, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    mo.projection = (camproj_view_projection)9;
    CK_STATUS(camproj_undistort_map(ctx, &cam, &mo, &out, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_context_destroy(ctx);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("wide angle");
    TCase *t = tcase_create("models");
    tcase_add_loop_test(t, projection_matches_publications, 0, WIDE_LENSES);
    tcase_add_loop_test(t, domain_is_tight, 0, WIDE_LENSES);
    tcase_add_test(t, fisheye_polynomials_fold_at_the_edge);
    tcase_add_loop_test(t, round_trips, 0, WIDE_LENSES);
    tcase_add_loop_test(t, unprojection_domain, 0, WIDE_LENSES);
    tcase_add_test(t, mei_vs_omnidir);
    tcase_add_loop_test(t, bulk_paths_agree, 0, WIDE_LENSES);
    tcase_add_loop_test(t, new_camera_helpers, 0, WIDE_LENSES);
    tcase_add_test(t, views_vs_omnidir);
    tcase_add_test(t, view_helpers);
    tcase_add_test(t, bad_input);
    tcase_set_timeout(t, 120);
    suite_add_tcase(s, t);
    return run_suite(s);
}
