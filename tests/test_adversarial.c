/* The standing adversarial suite of the host-side entry points (its Vulkan sibling is
 * test_vulkan_adversarial.c): stereo rectification of degenerate, badly scaled, rolled and
 * wide-angle pairs against cv::stereoRectify; Jacobians of points at 1e-300 and 1e300,
 * behind the camera, at a lens's domain edge and of cameras with NaN parameters against
 * camproj_project_points; the rotation vector of cv::projectPoints' layout; the domain
 * that distortion.h states for the double sphere; the names messages give lenses and
 * fields of view. Each case gives an error, or NaN with the right status, never a finite
 * wrong number with OK. */
#include <float.h>
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#include "opencv_shim.h"
#include "test_util.h"
#include "tolerances.h"

enum { W = 640, H = 480 };

static camproj_camera pinhole(double k1)
{
    camproj_intrinsics K;
    CK_OK(camproj_intrinsics_from_pixels(500, 500, 0, 319.5, 239.5, &K));
    camproj_distortion d = camproj_distortion_none();
    if (k1 != 0.0) {
        const double c[5] = {k1, 0.01, 0, 0, 0};
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, c, 5, &d));
    }
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&K, NULL, &d, W, H, &cam));
    return cam;
}

static camproj_extrinsics relative_pose(camproj_vec3 rvec, camproj_vec3 t)
{
    camproj_extrinsics e;
    CK_OK(camproj_extrinsics_from_rvec_tvec(rvec, t, &e));
    return e;
}

static bool message_has(const char *text)
{
    return strstr(camproj_last_error_message(), text) != NULL;
}

/* camproj's rectification against cv::stereoRectify's, both with alpha `alpha`: rotations to
 * the rotation bound, matrices to the matrix bound relative to their size, regions exactly
 * within the region bound. */
static void check_against_opencv(const camproj_camera *a, const camproj_camera *b,
                                 const camproj_extrinsics *rel, double alpha, const char *what)
{
    camproj_stereo_options o = camproj_stereo_options_default();
    o.use_alpha = alpha >= 0.0;
    o.alpha = o.use_alpha ? alpha : 0.0;
    camproj_stereo_rectification r;
    camproj_status s = camproj_stereo_rectify(a, b, rel, &o, &r);
    ck_assert_msg(s == CAMPROJ_OK, "%s: %s (%s)", what, camproj_status_string(s),
                  camproj_last_error_message());
    double K1[9], K2[9], D1[5] = {0}, D2[5] = {0}, R[9], T[3] = {rel->t.x, rel->t.y, rel->t.z};
    intrinsics_to_array(&a->intrinsics, K1);
    intrinsics_to_array(&b->intrinsics, K2);
    memcpy(D1, a->distortion.coeffs, sizeof D1);
    memcpy(D2, b->distortion.coeffs, sizeof D2);
    mat3_to_array(&rel->R, R);
    double R1[9], R2[9], P1[12], P2[12], Q[16];
    int roi1[4], roi2[4];
    shim_stereo_rectify(K1, D1, 5, K2, D2, 5, W, H, R, T, 1, alpha, 0, 0, R1, R2, P1, P2, Q, roi1,
                        roi2);
    for (int i = 0; i < 9; i++) {
        ck_assert_msg(fabs(r.R1.m[i / 3][i % 3] - R1[i]) <= TOL_STEREO_ROTATION,
                      "%s: R1[%d] %.17g, OpenCV %.17g", what, i, r.R1.m[i / 3][i % 3], R1[i]);
        ck_assert_msg(fabs(r.R2.m[i / 3][i % 3] - R2[i]) <= TOL_STEREO_ROTATION,
                      "%s: R2[%d] %.17g, OpenCV %.17g", what, i, r.R2.m[i / 3][i % 3], R2[i]);
    }
    for (int i = 0; i < 12; i++) {
        const double s1 = fmax(1.0, fabs(P1[i]) / 1000.0), s2 = fmax(1.0, fabs(P2[i]) / 1000.0);
        ck_assert_msg(fabs(r.P1.m[i / 4][i % 4] - P1[i]) / s1 <= TOL_STEREO_MATRIX_PX,
                      "%s: P1[%d] %.17g, OpenCV %.17g", what, i, r.P1.m[i / 4][i % 4], P1[i]);
        ck_assert_msg(fabs(r.P2.m[i / 4][i % 4] - P2[i]) / s2 <= TOL_STEREO_MATRIX_PX,
                      "%s: P2[%d] %.17g, OpenCV %.17g", what, i, r.P2.m[i / 4][i % 4], P2[i]);
    }
    for (int i = 0; i < 16; i++)
        ck_assert_msg(fabs(r.Q.m[i / 4][i % 4] - Q[i]) / fmax(1.0, fabs(Q[i]) / 1000.0) <=
                          TOL_STEREO_MATRIX_PX,
                      "%s: Q[%d] %.17g, OpenCV %.17g", what, i, r.Q.m[i / 4][i % 4], Q[i]);
    const camproj_roi *mine[2] = {&r.roi1, &r.roi2};
    const int *theirs[2] = {roi1, roi2};
    for (int k = 0; k < 2; k++) {
        const int32_t got[4] = {mine[k]->x, mine[k]->y, mine[k]->width, mine[k]->height};
        /* An empty region is empty whatever its corner (OpenCV keeps the corner of an
         * empty intersection, camproj 0, 0). */
        if (theirs[k][2] <= 0 || theirs[k][3] <= 0) {
            ck_assert_msg(got[2] == 0 && got[3] == 0, "%s: roi%d %dx%d where OpenCV's is empty",
                          what, k + 1, got[2], got[3]);
            continue;
        }
        for (int c = 0; c < 4; c++)
            ck_assert_msg(abs(got[c] - theirs[k][c]) <= TOL_STEREO_ROI_PX,
                          "%s: roi%d[%d] %d, OpenCV %d", what, k + 1, c, got[c], theirs[k][c]);
    }
}

/* Rolls up to a camera mounted upside down, and baselines far off the x axis, are
 * rectified as OpenCV rectifies them (they were refused, blaming the lens). */
START_TEST(stereo_rolls_and_oblique_baselines_match_opencv)
{
    const camproj_camera a = pinhole(0.0), b = pinhole(0.0), ad = pinhole(-0.05),
                         bd = pinhole(-0.04);
    const double pi = 3.14159265358979323846;
    const double rolls[] = {0.7, 1.0, pi / 2, 2.5, pi};
    for (size_t i = 0; i < sizeof rolls / sizeof rolls[0]; i++) {
        char what[96];
        const camproj_extrinsics rel =
            relative_pose((camproj_vec3){0, 0, rolls[i]}, (camproj_vec3){0.1, 0.002, 0.001});
        snprintf(what, sizeof what, "roll %.3f rad, no lens", rolls[i]);
        check_against_opencv(&a, &b, &rel, -1.0, what);
        snprintf(what, sizeof what, "roll %.3f rad, brown_conrady", rolls[i]);
        check_against_opencv(&ad, &bd, &rel, -1.0, what);
    }
    const double angles[] = {0.7, 0.9, 1.2};
    for (size_t i = 0; i < sizeof angles / sizeof angles[0]; i++) {
        char what[96];
        const camproj_extrinsics rel = relative_pose(
            (camproj_vec3){0.01, -0.02, 0.01},
            (camproj_vec3){0.1 * cos(angles[i]), 0.1 * sin(angles[i]), 0.003});
        snprintf(what, sizeof what, "baseline %.2f rad off x", angles[i]);
        check_against_opencv(&a, &b, &rel, -1.0, what);
    }
}
END_TEST

/* R1 and R2 depend on T's direction only: a T of 1e-200 or 1e200 m gives the rotations of
 * 0.1 m, and P2, Q carry the scale; a T whose baseline has no finite inverse is refused. */
START_TEST(stereo_is_scale_free)
{
    const camproj_camera a = pinhole(-0.05), b = pinhole(-0.04);
    const camproj_vec3 rv = {0.01, -0.02, 0.25}, dir = {0.1, 0.03, 0.004};
    camproj_stereo_rectification ref;
    const camproj_extrinsics unit = relative_pose(rv, dir);
    CK_OK(camproj_stereo_rectify(&a, &b, &unit, NULL, &ref));
    const double scales[] = {1e-200, 1e-160, 1e154, 1e200, 1e300, 1e308};
    for (size_t i = 0; i < sizeof scales / sizeof scales[0]; i++) {
        const double k = scales[i];
        const camproj_extrinsics rel =
            relative_pose(rv, (camproj_vec3){dir.x * k, dir.y * k, dir.z * k});
        camproj_stereo_rectification r;
        camproj_status s = camproj_stereo_rectify(&a, &b, &rel, NULL, &r);
        if (k > 1e307) { /* f times a baseline of 1e307 overflows P2: refused, not inf */
            ck_assert_int_eq(s, CAMPROJ_ERROR_INVALID_ARGUMENT);
            ck_assert(message_has("overflows P2"));
            continue;
        }
        ck_assert_msg(s == CAMPROJ_OK, "scale %g: %s", k, camproj_last_error_message());
        for (int e = 0; e < 9; e++) {
            ck_assert_msg(fabs(r.R1.m[e / 3][e % 3] - ref.R1.m[e / 3][e % 3]) <= 1e-14,
                          "scale %g: R1[%d] %.17g, unscaled %.17g", k, e, r.R1.m[e / 3][e % 3],
                          ref.R1.m[e / 3][e % 3]);
            ck_assert(fabs(r.R2.m[e / 3][e % 3] - ref.R2.m[e / 3][e % 3]) <= 1e-14);
        }
        const double p2 = r.P2.m[0][3] / k, p2_ref = ref.P2.m[0][3];
        ck_assert_msg(fabs(p2 - p2_ref) <= 1e-12 * fabs(p2_ref), "scale %g: P2 %.17g / %.17g", k,
                      p2, p2_ref);
        ck_assert(isfinite(r.Q.m[3][2]) && fabs(r.Q.m[3][2] * k - ref.Q.m[3][2]) <=
                                              1e-12 * fabs(ref.Q.m[3][2]));
    }
    const double tiny[] = {1e-310, 5e-324};
    for (size_t i = 0; i < 2; i++) {
        const camproj_extrinsics rel = relative_pose(rv, (camproj_vec3){tiny[i], 0, 0});
        camproj_stereo_rectification r;
        memset(&r, 0x5a, sizeof r);
        CK_STATUS(camproj_stereo_rectify(&a, &b, &rel, NULL, &r), CAMPROJ_ERROR_INVALID_ARGUMENT);
        ck_assert(message_has("no finite inverse"));
        for (size_t byte = 0; byte < sizeof r; byte++)
            ck_assert_uint_eq(((unsigned char *)&r)[byte], 0x5a);
    }
}
END_TEST

START_TEST(stereo_refusals_say_why)
{
    const camproj_camera a = pinhole(-0.05), b = pinhole(-0.04);
    const camproj_extrinsics rel = relative_pose((camproj_vec3){0, 0, 0}, (camproj_vec3){0.1, 0, 0});
    camproj_stereo_rectification r;
    /* A new size whose regions int32 cannot hold (the region was 0,0,-2^31 x -2^31). */
    camproj_stereo_options o = camproj_stereo_options_default();
    o.new_width = 3000000000u, o.new_height = 2000;
    CK_STATUS(camproj_stereo_rectify(&a, &b, &rel, &o, &r), CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert(message_has("INT32_MAX") || message_has("2147483647"));
    o.new_width = 2147483647u, o.new_height = 2147483647u; /* the largest held */
    CK_OK(camproj_stereo_rectify(&a, &b, &rel, &o, &r));
    ck_assert(r.roi1.width >= 0 && r.roi1.height >= 0);
    /* The wide-angle lenses, alone or mixed with a pinhole lens. */
    static const struct {
        camproj_distortion_model model;
        double k[12];
        unsigned n;
    } lenses[] = {
        {CAMPROJ_DISTORTION_UNIFIED, {0.6}, 1},
        {CAMPROJ_DISTORTION_EXTENDED_UNIFIED, {0.6, 1.1}, 2},
        {CAMPROJ_DISTORTION_DOUBLE_SPHERE, {-0.2, 0.59}, 2},
        {CAMPROJ_DISTORTION_FOV, {0.9}, 1},
        {CAMPROJ_DISTORTION_MEI, {0.8, 0.01, 0, 0, 0}, 5},
        {CAMPROJ_DISTORTION_FISHEYE624, {0.01}, 12},
        {CAMPROJ_DISTORTION_THIN_PRISM_FISHEYE, {0.01}, 8},
    };
    for (size_t i = 0; i < sizeof lenses / sizeof lenses[0]; i++) {
        camproj_camera wide = a;
        CK_OK(camproj_distortion_init(lenses[i].model, lenses[i].k, lenses[i].n, &wide.distortion));
        const camproj_camera *pairs[3][2] = {{&wide, &wide}, {&wide, &b}, {&a, &wide}};
        for (int p = 0; p < 3; p++) {
            CK_STATUS(camproj_stereo_rectify(pairs[p][0], pairs[p][1], &rel, NULL, &r),
                      CAMPROJ_ERROR_INVALID_ARGUMENT);
            ck_assert_msg(message_has(camproj_distortion_model_name(lenses[i].model)),
                          "\"%s\" does not name the lens", camproj_last_error_message());
        }
    }
    /* Zero baseline; identical cameras at one centre. */
    const camproj_extrinsics same = relative_pose((camproj_vec3){0, 0, 0}, (camproj_vec3){0, 0, 0});
    CK_STATUS(camproj_stereo_rectify(&a, &a, &same, NULL, &r), CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert(message_has("no baseline"));
}
END_TEST

/* Degenerate geometry: 90 and 180 degree turns between the cameras, a pair that shares no
 * pixel (back to back), a baseline along the optical axis. Each is refused, or rectified
 * as OpenCV rectifies it; never finite matrices that differ from OpenCV's. */
START_TEST(stereo_degenerate_pairs)
{
    const camproj_camera a = pinhole(0.0), b = pinhole(0.0);
    const double pi = 3.14159265358979323846;
    const struct {
        camproj_vec3 rvec, t;
        const char *what;
    } cases[] = {
        {{0, pi / 2, 0}, {0.1, 0, 0}, "a 90 degree turn about y"},
        {{0, pi, 0}, {0.1, 0, 0}, "back to back (no shared pixel)"},
        {{pi / 2, 0, 0}, {0.1, 0, 0}, "a 90 degree turn about x"},
        {{0, 0, 0}, {0, 0, 0.1}, "a baseline along the axis"},
        {{0, 0, 0}, {0.1, 0, 0}, "identical cameras side by side"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const camproj_extrinsics rel = relative_pose(cases[i].rvec, cases[i].t);
        camproj_stereo_rectification r;
        camproj_status s = camproj_stereo_rectify(&a, &b, &rel, NULL, &r);
        if (s != CAMPROJ_OK) {
            ck_assert_int_eq(s, CAMPROJ_ERROR_INVALID_ARGUMENT);
            ck_assert(strlen(camproj_last_error_message()) > 10);
            continue;
        }
        const double *all = &r.R1.m[0][0];
        for (int e = 0; e < 9; e++)
            ck_assert(isfinite(all[e]));
        check_against_opencv(&a, &b, &rel, -1.0, cases[i].what);
    }
}
END_TEST

/* ---- Jacobians ---- */

/* The Jacobian call's status and pixel of each point are projection's, whatever the size
 * of its derivatives; points without a pixel have NaN everywhere. */
static void jacobian_matches_projection(const camproj_camera *cam, const double *xyz, size_t n,
                                        const char *what)
{
    camproj_context *ctx = cpu_context(1);
    enum { MAXN = 32 };
    ck_assert(n <= MAXN);
    double uv[2 * MAXN], depth[MAXN], juv[2 * MAXN], point[6 * MAXN], rot[6 * MAXN],
        lens[28 * MAXN];
    unsigned char st[MAXN], jst[MAXN];
    camproj_input_view in = camproj_input_packed(xyz, n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs po = {camproj_output_packed(uv, n, 2, CAMPROJ_SCALAR_FLOAT64),
                                     camproj_output_packed(depth, n, 1, CAMPROJ_SCALAR_FLOAT64),
                                     camproj_output_packed(st, n, 1, CAMPROJ_SCALAR_UINT8)};
    CK_OK(camproj_project_points(ctx, cam, &in, &po, NULL));
    const unsigned lc = cam->distortion.model == CAMPROJ_DISTORTION_NONE ? 0 : cam->distortion.count;
    camproj_jacobian_outputs jo;
    memset(&jo, 0, sizeof jo);
    jo.pixels = camproj_output_packed(juv, n, 2, CAMPROJ_SCALAR_FLOAT64);
    jo.point = camproj_output_packed(point, n, 6, CAMPROJ_SCALAR_FLOAT64);
    jo.rotation = camproj_output_packed(rot, n, 6, CAMPROJ_SCALAR_FLOAT64);
    if (lc)
        jo.lens = camproj_output_packed(lens, n, 2 * lc, CAMPROJ_SCALAR_FLOAT64);
    jo.status = camproj_output_packed(jst, n, 1, CAMPROJ_SCALAR_UINT8);
    CK_OK(camproj_project_jacobians(ctx, cam, &in, &jo, NULL));
    for (size_t i = 0; i < n; i++) {
        ck_assert_msg(jst[i] == st[i], "%s, point %zu (%g, %g, %g): Jacobian status %s, projection %s",
                      what, i, xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2],
                      camproj_point_status_name(jst[i]), camproj_point_status_name(st[i]));
        const bool has_pixel = st[i] == CAMPROJ_POINT_OK || st[i] == CAMPROJ_POINT_OUTSIDE_IMAGE;
        if (has_pixel) {
            ck_assert_msg(juv[2 * i] == uv[2 * i] && juv[2 * i + 1] == uv[2 * i + 1],
                          "%s, point %zu: pixel (%g, %g), projection (%g, %g)", what, i,
                          juv[2 * i], juv[2 * i + 1], uv[2 * i], uv[2 * i + 1]);
        } else {
            ck_assert(isnan(juv[2 * i]) && isnan(juv[2 * i + 1]));
            for (int c = 0; c < 6; c++)
                ck_assert(isnan(point[6 * i + (size_t)c]) && isnan(rot[6 * i + (size_t)c]));
            for (unsigned c = 0; c < 2 * lc; c++)
                ck_assert(isnan(lens[2 * lc * i + c]));
        }
    }
    camproj_context_destroy(ctx);
}

START_TEST(jacobian_statuses_are_projections)
{
    static const double xyz[] = {
        1e300, 0, 1,     /* u = 5e302: OUTSIDE_IMAGE, lens derivatives overflow */
        0.1,   0, 1e-160, /* x = 1e159 */
        1e-300, 1e-300, 1e-300, 0.1, 0.1, 1e-300, 1e300, 1e300, 1e300, -1e300, 1e-300, 1,
        0,     0, -1,    /* behind the camera */
        0.3,   0.2, -0.5, NAN, 0, 1, 0, INFINITY, 1, 0.01, 0.02, 1, /* a plain point */
        5,     0, 1,     /* far off axis: outside the lens's valid domain */
        DBL_MAX, 0, 1, 0, 0, 0,
    };
    const size_t n = sizeof xyz / sizeof xyz[0] / 3;
    camproj_camera none = pinhole(0.0), bc = pinhole(-0.2);
    jacobian_matches_projection(&none, xyz, n, "no lens");
    jacobian_matches_projection(&bc, xyz, n, "brown_conrady");
    camproj_camera kb = pinhole(0.0);
    const double k4[4] = {0.01, -0.002, 0.001, 0};
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, k4, 4, &kb.distortion));
    jacobian_matches_projection(&kb, xyz, n, "kannala_brandt");
    camproj_camera ds = pinhole(0.0);
    const double dsk[2] = {-0.2, 0.59};
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_DOUBLE_SPHERE, dsk, 2, &ds.distortion));
    jacobian_matches_projection(&ds, xyz, n, "double_sphere");
    /* At the double sphere's domain edge, just inside and just outside. */
    double theta = 0;
    CK_OK(camproj_distortion_valid_angle(&ds.distortion, &theta));
    const double edge[] = {sin(theta * (1 - 1e-9)), 0, cos(theta * (1 - 1e-9)),
                           sin(theta * (1 + 1e-9)), 0, cos(theta * (1 + 1e-9)),
                           sin(theta), 0, cos(theta)};
    jacobian_matches_projection(&ds, edge, 3, "double_sphere's edge");
    /* A camera with a NaN parameter is refused by both, writing nothing. */
    camproj_camera broken = bc;
    broken.distortion.coeffs[1] = NAN;
    camproj_context *ctx = cpu_context(1);
    double out[6] = {7, 7, 7, 7, 7, 7};
    camproj_input_view in = camproj_input_packed(xyz, 1, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_jacobian_outputs jo;
    memset(&jo, 0, sizeof jo);
    jo.point = camproj_output_packed(out, 1, 6, CAMPROJ_SCALAR_FLOAT64);
    CK_STATUS(camproj_project_jacobians(ctx, &broken, &in, &jo, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    for (int c = 0; c < 6; c++)
        ck_assert(out[c] == 7);
    camproj_context_destroy(ctx);
}
END_TEST

/* cv::projectPoints' layout takes the caller's rvec: at |rvec| = 4 (beyond pi) the rotation
 * columns are OpenCV's, where R's own rotation vector gives other ones. */
START_TEST(opencv_jacobian_takes_the_callers_rvec)
{
    camproj_camera cam = pinhole(-0.1);
    const double rv[3] = {4.0 * 0.6, 4.0 * -0.48, 4.0 * 0.64}, tv[3] = {0.1, -0.2, 3.0};
    CK_OK(camproj_extrinsics_from_rvec_tvec((camproj_vec3){rv[0], rv[1], rv[2]},
                                            (camproj_vec3){tv[0], tv[1], tv[2]}, &cam.extrinsics));
    const double xyz[] = {0.1, 0.2, 0.3, -0.2, 0.1, -0.1, 0.05, -0.1, 0.2};
    const size_t n = 3, cols = 15;
    double K[9], theirs[2 * 3 * 15], uv[6], ours[2 * 3 * 15], own[2 * 3 * 15];
    intrinsics_to_array(&cam.intrinsics, K);
    ck_assert_int_eq(shim_project_points_jacobian(xyz, n, rv, tv, K, cam.distortion.coeffs, 5, uv,
                                                  theirs, (int)cols),
                     (int)cols);
    camproj_context *ctx = cpu_context(1);
    camproj_input_view in = camproj_input_packed(xyz, n, 3, CAMPROJ_SCALAR_FLOAT64);
    const camproj_vec3 rvec = {rv[0], rv[1], rv[2]};
    CK_OK(camproj_project_jacobian_opencv(ctx, &cam, &rvec, &in, ours, 2 * n * cols, NULL, NULL));
    CK_OK(camproj_project_jacobian_opencv(ctx, &cam, NULL, &in, own, 2 * n * cols, NULL, NULL));
    double worst = 0, own_worst = 0;
    for (size_t r = 0; r < 2 * n; r++)
        for (size_t c = 0; c < cols; c++) {
            const double scale = fmax(1.0, fabs(theirs[r * cols + c]));
            worst = fmax(worst, fabs(ours[r * cols + c] - theirs[r * cols + c]) / scale);
            if (c < 3)
                own_worst = fmax(own_worst, fabs(own[r * cols + c] - theirs[r * cols + c]) / scale);
        }
    ck_assert_msg(worst <= TOL_JACOBIAN_OPENCV_RELATIVE, "rvec columns differ from OpenCV's by %g",
                  worst);
    /* R's own vector (|r| <= pi) is another parametrisation: its columns differ. */
    ck_assert_msg(own_worst > 0.1, "the own-vector columns matched (%g)", own_worst);
    /* An rvec that is not the camera's rotation is refused, naming it. */
    const camproj_vec3 wrong = {rv[0], rv[1], rv[2] + 0.01};
    CK_STATUS(camproj_project_jacobian_opencv(ctx, &cam, &wrong, &in, ours, 2 * n * cols, NULL,
                                              NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert(message_has("is not the camera's rotation"));
    const camproj_vec3 nan_rvec = {NAN, 0, 0};
    CK_STATUS(camproj_project_jacobian_opencv(ctx, &cam, &nan_rvec, &in, ours, 2 * n * cols, NULL,
                                              NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_context_destroy(ctx);
}
END_TEST

/* ---- what headers and messages say ---- */

/* distortion.h's domain of the double sphere: cos(theta) above
 * -xi (1 - w1^2) - w1 sqrt(1 - xi^2 (1 - w1^2)), w1 = alpha / (1 - alpha) for alpha <= 1/2,
 * (1 - alpha) / alpha above. The header's two examples hold: for xi = -0.9, alpha = 0.1 a
 * ray 45 degrees off axis is outside; for xi = 0.9, alpha = 0.9 one at 150 degrees is
 * projected. */
START_TEST(double_sphere_domain_is_the_headers)
{
    const double pi = 3.14159265358979323846;
    const double xis[] = {-0.9, -0.5, 0.0, 0.3, 0.9}, alphas[] = {0.1, 0.3, 0.5, 0.7, 0.9};
    for (size_t i = 0; i < 5; i++)
        for (size_t j = 0; j < 5; j++) {
            const double xi = xis[i], alpha = alphas[j];
            const double w1 = alpha <= 0.5 ? alpha / (1 - alpha) : (1 - alpha) / alpha;
            const double q = 1 - w1 * w1;
            const double edge = acos(fmax(-1.0, -xi * q - w1 * sqrt(1 - xi * xi * q)));
            camproj_distortion d;
            const double k[2] = {xi, alpha};
            CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_DOUBLE_SPHERE, k, 2, &d));
            double theta;
            CK_OK(camproj_distortion_valid_angle(&d, &theta));
            ck_assert_msg(fabs(theta - edge) <= 1e-12, "xi %g alpha %g: %.17g, header %.17g", xi,
                          alpha, theta, edge);
        }
    camproj_camera cam = pinhole(0.0);
    const double examples[2][3] = {{-0.9, 0.1, 45.0}, {0.9, 0.9, 150.0}};
    const camproj_point_status expected[2] = {CAMPROJ_POINT_OUT_OF_DOMAIN, CAMPROJ_POINT_OK};
    camproj_context *ctx = cpu_context(1);
    for (int e = 0; e < 2; e++) {
        const double k[2] = {examples[e][0], examples[e][1]};
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_DOUBLE_SPHERE, k, 2, &cam.distortion));
        cam.image_width = cam.image_height = 0; /* no image: only the domain decides */
        const double a = examples[e][2] * pi / 180;
        const double xyz[3] = {sin(a), 0, cos(a)};
        double uv[2];
        unsigned char st;
        camproj_input_view in = camproj_input_packed(xyz, 1, 3, CAMPROJ_SCALAR_FLOAT64);
        camproj_projection_outputs o = {camproj_output_packed(uv, 1, 2, CAMPROJ_SCALAR_FLOAT64),
                                        {0},
                                        camproj_output_packed(&st, 1, 1, CAMPROJ_SCALAR_UINT8)};
        CK_OK(camproj_project_points(ctx, &cam, &in, &o, NULL));
        ck_assert_msg(st == expected[e], "xi %g alpha %g, %g degrees: %s", k[0], k[1],
                      examples[e][2], camproj_point_status_name(st));
    }
    camproj_context_destroy(ctx);
}
END_TEST

START_TEST(names_and_units_in_messages)
{
    /* Every lens has a name, parsed back to itself; counts in messages name the lens. */
    for (int m = 0; m <= CAMPROJ_DISTORTION_THIN_PRISM_FISHEYE; m++) {
        const char *name = camproj_distortion_model_name((camproj_distortion_model)m);
        ck_assert_str_ne(name, "unknown");
        camproj_distortion_model back = (camproj_distortion_model)99;
        ck_assert(camproj_distortion_model_parse(name, &back));
        ck_assert_int_eq(back, m);
    }
    ck_assert_str_eq(camproj_distortion_model_name((camproj_distortion_model)77), "unknown");
    camproj_distortion_model untouched = CAMPROJ_DISTORTION_FOV;
    ck_assert(!camproj_distortion_model_parse("double sphere", &untouched));
    ck_assert_int_eq(untouched, CAMPROJ_DISTORTION_FOV);
    ck_assert_uint_eq(camproj_distortion_model_count(CAMPROJ_DISTORTION_MEI), 5);
    camproj_distortion d;
    const double k[3] = {0.1, 0.2, 0.3};
    CK_STATUS(camproj_distortion_init(CAMPROJ_DISTORTION_DOUBLE_SPHERE, k, 3, &d),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert(message_has("double_sphere, which takes 2 coefficients"));
    ck_assert_str_eq(camproj_device_type_name(CAMPROJ_DEVICE_VULKAN_CPU), "vulkan_cpu");
    ck_assert_str_eq(camproj_device_type_name((camproj_device_type)42), "unknown");
    /* A field of view at an exclusive bound says "less than"; a closed one "at most". */
    const double pi = 3.14159265358979323846;
    camproj_intrinsics K;
    CK_STATUS(camproj_view_intrinsics(CAMPROJ_VIEW_PINHOLE, 100, 100, pi, 1.0, &K),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert(message_has("horizontal field of view 3.14159 rad must be greater than 0 and less "
                          "than 3.14159 rad"));
    CK_STATUS(camproj_view_intrinsics(CAMPROJ_VIEW_EQUIRECTANGULAR, 100, 100, 1.0, 3.2, &K),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert(message_has("vertical field of view 3.2 rad must be greater than 0 and at most"));
    CK_OK(camproj_view_intrinsics(CAMPROJ_VIEW_EQUIRECTANGULAR, 100, 100, 2 * pi, pi, &K));
    camproj_view_fov_limits lim;
    CK_OK(camproj_view_fov_limits_of(CAMPROJ_VIEW_CYLINDRICAL, &lim));
    ck_assert(lim.max_x == 2 * pi && lim.max_x_included && lim.max_y == pi && !lim.max_y_included);
    CK_STATUS(camproj_view_fov_limits_of((camproj_view_projection)9, &lim),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
}
END_TEST

/* The C library's views refuse outputs whose elements overlap each other (a stride smaller
 * than an element, an image stride smaller than a row), writing nothing. */
START_TEST(views_whose_elements_overlap)
{
    camproj_context *ctx = cpu_context(1);
    const camproj_camera cam = pinhole(-0.1);
    const double xyz[9] = {0, 0, 1, 0.1, 0, 1, 0, 0.1, 2};
    double uv[8] = {7, 7, 7, 7, 7, 7, 7, 7};
    unsigned char st[4] = {9, 9, 9, 9};
    camproj_input_view in = camproj_input_packed(xyz, 3, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs o = {{uv, 3, 8, CAMPROJ_SCALAR_FLOAT64}, {0}, {st, 3, 1,
                                                                            CAMPROJ_SCALAR_UINT8}};
    CK_STATUS(camproj_project_points(ctx, &cam, &in, &o, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert(message_has("stride 8 is smaller than one element (16 bytes)"));
    o.pixels.stride = 16;
    o.status.stride = 0;
    CK_STATUS(camproj_project_points(ctx, &cam, &in, &o, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    for (int i = 0; i < 8; i++)
        ck_assert(uv[i] == 7);
    for (int i = 0; i < 4; i++)
        ck_assert_uint_eq(st[i], 9);
    /* An image whose rows overlap. */
    unsigned char src[64] = {0}, dst[64];
    memset(dst, 5, sizeof dst);
    float mx[16] = {0}, my[16] = {0};
    camproj_image_view s = {src, 4, 4, 4, 1, CAMPROJ_PIXEL_U8};
    camproj_image_view d = {dst, 4, 4, 3, 1, CAMPROJ_PIXEL_U8};
    camproj_map_view map;
    memset(&map, 0, sizeof map);
    map.x = (camproj_image_view){mx, 4, 4, 16, 1, CAMPROJ_PIXEL_F32};
    map.y = (camproj_image_view){my, 4, 4, 16, 1, CAMPROJ_PIXEL_F32};
    camproj_status st_remap = camproj_remap(ctx, &s, &map, &d, NULL);
    ck_assert_int_eq(st_remap, CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert(message_has("stride 3 is smaller than a row (4 bytes)"));
    for (int i = 0; i < 64; i++)
        ck_assert_uint_eq(dst[i], 5);
    camproj_context_destroy(ctx);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("adversarial");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, stereo_rolls_and_oblique_baselines_match_opencv);
    tcase_add_test(tc, stereo_is_scale_free);
    tcase_add_test(tc, stereo_refusals_say_why);
    tcase_add_test(tc, stereo_degenerate_pairs);
    tcase_add_test(tc, jacobian_statuses_are_projections);
    tcase_add_test(tc, opencv_jacobian_takes_the_callers_rvec);
    tcase_add_test(tc, double_sphere_domain_is_the_headers);
    tcase_add_test(tc, names_and_units_in_messages);
    tcase_add_test(tc, views_whose_elements_overlap);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
