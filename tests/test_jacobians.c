/* Derivatives of projection (camproj/jacobians.h): against cv::projectPoints' and
 * cv::fisheye::projectPoints' Jacobians, against central finite differences of
 * camproj_project_points for every camera model, lens and parameter, their statuses, and
 * bad input. */
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#include "opencv_shim.h"
#include "test_util.h"
#include "tolerances.h"
#include "wide_angle_lenses.h"

enum { N_POINTS = 300 };

typedef enum camera_kind {
    KIND_PINHOLE,
    KIND_INVERTED_SKEW,
    KIND_BC4,
    KIND_BC5,
    KIND_BC8,
    KIND_BC12,
    KIND_BC14,
    KIND_KB,
    KIND_WEAK_BC5,
    KIND_AFFINE,
    KIND_COUNT
} camera_kind;

static const char *const kind_names[KIND_COUNT] = {
    "pinhole",        "inverted + skew",        "bc 4",  "bc 5", "bc 8", "bc 12", "bc 14 + tilt",
    "kannala-brandt", "weak perspective, bc 5", "affine"};

static camproj_camera make_camera(test_rng *rng, camera_kind kind)
{
    camproj_intrinsics k = random_intrinsics(rng, kind == KIND_INVERTED_SKEW ? 5.0 : 0.0);
    camproj_extrinsics e = random_extrinsics(rng);
    static const unsigned bc_counts[KIND_COUNT] = {0, 0, 4, 5, 8, 12, 14, 0, 5, 0};
    camproj_distortion d = camproj_distortion_none();
    double c[14];
    if (bc_counts[kind]) {
        random_brown_conrady(rng, bc_counts[kind], c);
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, c, bc_counts[kind], &d));
    } else if (kind == KIND_KB) {
        random_kannala_brandt(rng, c);
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, c, 4, &d));
    }
    camproj_camera cam;
    if (kind == KIND_AFFINE) {
        camproj_mat34 m = {{{rng_uniform(rng, 300, 500), rng_uniform(rng, -20, 20),
                             rng_uniform(rng, -30, 30), 640},
                            {rng_uniform(rng, -20, 20), rng_uniform(rng, 300, 500),
                             rng_uniform(rng, -30, 30), 480},
                            {0, 0, 0, 1}}};
        CK_OK(camproj_camera_init_affine(m, 0, 0, &cam));
        cam.extrinsics = e; /* a pose of its own, so that its derivatives are tested too */
        return cam;
    }
    CK_OK(camproj_camera_init_perspective(&k, &e, &d, 0, 0, &cam));
    if (kind == KIND_INVERTED_SKEW)
        cam.image_plane = CAMPROJ_IMAGE_PLANE_INVERTED;
    if (kind == KIND_WEAK_BC5) {
        camproj_camera weak;
        CK_OK(camproj_camera_init_weak_perspective(&cam, 3.0, &weak));
        cam = weak;
    }
    return cam;
}

static double *points_in_view(test_rng *rng, const camproj_camera *cam, size_t n)
{
    double *pts = malloc(3 * n * sizeof *pts);
    ck_assert_ptr_nonnull(pts);
    /* Within the lens's valid domain: about 30 degrees from the axis. */
    for (size_t i = 0; i < n; i++) {
        camproj_vec3 w = random_point_in_view(rng, &cam->extrinsics, 0.5, 1.0, 6.0);
        pts[3 * i] = w.x, pts[3 * i + 1] = w.y, pts[3 * i + 2] = w.z;
    }
    return pts;
}

static void project_uv(camproj_context *ctx, const camproj_camera *cam, const double *pts, size_t n,
                       double *uv)
{
    camproj_input_view in = camproj_input_packed(pts, n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs out = {
        camproj_output_packed(uv, n, 2, CAMPROJ_SCALAR_FLOAT64), {0}, {0}};
    camproj_point_counts counts;
    CK_OK(camproj_project_points(ctx, cam, &in, &out, &counts));
    ck_assert_uint_eq(counts.counts[CAMPROJ_POINT_OK], n);
}

/* Every derivative block of every point, float64. */
typedef struct blocks {
    double uv[2 * N_POINTS], point[6 * N_POINTS], rotation[6 * N_POINTS], translation[6 * N_POINTS],
        intrinsics[10 * N_POINTS], lens[28 * N_POINTS];
    unsigned char status[N_POINTS];
} blocks;

static void all_blocks(camproj_context *ctx, const camproj_camera *cam, const double *pts, size_t n,
                       blocks *b, camproj_point_counts *counts)
{
    const bool affine = cam->model == CAMPROJ_CAMERA_AFFINE;
    const unsigned lens =
        cam->distortion.model == CAMPROJ_DISTORTION_NONE ? 0 : cam->distortion.count;
    camproj_input_view in = camproj_input_packed(pts, n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_jacobian_outputs out = {
        camproj_output_packed(b->uv, n, 2, CAMPROJ_SCALAR_FLOAT64),
        camproj_output_packed(b->point, n, 6, CAMPROJ_SCALAR_FLOAT64),
        camproj_output_packed(b->rotation, n, 6, CAMPROJ_SCALAR_FLOAT64),
        camproj_output_packed(b->translation, n, 6, CAMPROJ_SCALAR_FLOAT64),
        affine ? (camproj_output_view){0}
               : camproj_output_packed(b->intrinsics, n, 10, CAMPROJ_SCALAR_FLOAT64),
        lens ? camproj_output_packed(b->lens, n, 2 * lens, CAMPROJ_SCALAR_FLOAT64)
             : (camproj_output_view){0},
        camproj_output_packed(b->status, n, 1, CAMPROJ_SCALAR_UINT8)};
    CK_OK(camproj_project_jacobians(ctx, cam, &in, &out, counts));
}

/* A parameter of the camera or of the points, set to base + h. */
typedef enum param_kind { P_POINT, P_ROTATION, P_TRANSLATION, P_INTRINSIC, P_LENS } param_kind;

static void perturbed(const camproj_camera *cam, const double *pts, size_t n, param_kind kind,
                      unsigned index, double h, camproj_camera *out_cam, double *out_pts)
{
    *out_cam = *cam;
    memcpy(out_pts, pts, 3 * n * sizeof *pts);
    switch (kind) {
    case P_POINT:
        for (size_t i = 0; i < n; i++)
            out_pts[3 * i + index] += h;
        break;
    case P_ROTATION: {
        camproj_vec3 r;
        CK_OK(camproj_rotation_to_rvec(cam->extrinsics.R, &r));
        double *c[3] = {&r.x, &r.y, &r.z};
        *c[index] += h;
        CK_OK(camproj_rotation_from_rvec(r, &out_cam->extrinsics.R));
        break;
    }
    case P_TRANSLATION: {
        double *c[3] = {&out_cam->extrinsics.t.x, &out_cam->extrinsics.t.y,
                        &out_cam->extrinsics.t.z};
        *c[index] += h;
        break;
    }
    case P_INTRINSIC: {
        camproj_intrinsics *k = &out_cam->intrinsics;
        double *c[5] = {&k->fx, &k->fy, &k->cx, &k->cy, &k->skew};
        *c[index] += h;
        break;
    }
    case P_LENS: out_cam->distortion.coeffs[index] += h; break;
    }
}

/* Every derivative of `cam` at `pts` (all of which project OK) against central
 * differences of camproj_project_points; frees `pts`. */
static void check_finite_differences(const char *name, const camproj_camera *camera, double *pts,
                                     size_t n)
{
    camproj_context *ctx = cpu_context(2);
    const camproj_camera cam = *camera;
    blocks *b = malloc(sizeof *b);
    ck_assert_ptr_nonnull(b);
    camproj_point_counts counts;
    all_blocks(ctx, &cam, pts, n, b, &counts);
    ck_assert_uint_eq(counts.counts[CAMPROJ_POINT_OK], n);
    /* The pixels are camproj_project_points' own. */
    double *uv = malloc(2 * n * sizeof *uv), *plus = malloc(2 * n * sizeof *plus),
           *minus = malloc(2 * n * sizeof *minus), *moved = malloc(3 * n * sizeof *moved);
    ck_assert(uv && plus && minus && moved);
    project_uv(ctx, &cam, pts, n, uv);
    ck_assert_mem_eq(uv, b->uv, 2 * n * sizeof *uv);
    const bool affine = cam.model == CAMPROJ_CAMERA_AFFINE;
    const unsigned lens =
        cam.distortion.model == CAMPROJ_DISTORTION_NONE ? 0 : cam.distortion.count;
    const struct {
        param_kind kind;
        unsigned params;
        double h;
        const double *block;
        unsigned width; /* values a point: 2 rows of width / 2 */
        const char *name;
    } groups[5] = {{P_POINT, 3, 1e-6, b->point, 6, "point"},
                   {P_ROTATION, 3, 1e-7, b->rotation, 6, "rotation"},
                   {P_TRANSLATION, 3, 1e-6, b->translation, 6, "translation"},
                   {P_INTRINSIC, affine ? 0 : 5, 1e-4, b->intrinsics, 10, "intrinsics"},
                   {P_LENS, lens, 1e-6, b->lens, 2 * lens, "lens"}};
    err_stats e = err_begin(name);
    for (int g = 0; g < 5; g++)
        for (unsigned p = 0; p < groups[g].params; p++) {
            camproj_camera cp, cm;
            double h = groups[g].h;
            perturbed(&cam, pts, n, groups[g].kind, p, h, &cp, moved);
            project_uv(ctx, &cp, moved, n, plus);
            perturbed(&cam, pts, n, groups[g].kind, p, -h, &cm, moved);
            project_uv(ctx, &cm, moved, n, minus);
            const unsigned half = groups[g].width / 2;
            /* Relative to the larger of the point's two entries for this parameter, or for
             * entries near zero (a lens term at the centre) to 1% of its largest anywhere:
             * the differences' rounding does not shrink with the entry. */
            double largest = 0.0;
            for (size_t i = 0; i < n; i++)
                for (unsigned r = 0; r < 2; r++)
                    largest =
                        fmax(largest, fabs(groups[g].block[i * groups[g].width + r * half + p]));
            for (size_t i = 0; i < n; i++) {
                const double *row = groups[g].block + i * groups[g].width;
                const double scale = fmax(fmax(fabs(row[p]), fabs(row[half + p])), 1e-2 * largest);
                for (int r = 0; r < 2; r++) {
                    const double fd =
                        (plus[2 * i + (size_t)r] - minus[2 * i + (size_t)r]) / (2.0 * h);
                    const double an = row[(size_t)r * half + p];
                    ck_assert_msg(isfinite(an), "%s: %s %u of point %zu is not finite", name,
                                  groups[g].name, p, i);
                    /* An entry that is zero everywhere (weak perspective's depth) must
                     * come out zero. */
                    const double rel = scale > 0.0 ? fabs(fd - an) / scale : fabs(fd - an);
                    ck_assert_msg(rel <= TOL_JACOBIAN_FD_RELATIVE,
                                  "%s: d%c/d %s %u at point %zu: %.12g analytic, %.12g central "
                                  "difference",
                                  name, r ? 'v' : 'u', groups[g].name, p, i, an, fd);
                    err_add(&e, rel);
                }
            }
        }
    ERR_CHECK(e, TOL_JACOBIAN_FD_RELATIVE);
    free(uv);
    free(plus);
    free(minus);
    free(moved);
    free(pts);
    free(b);
    camproj_context_destroy(ctx);
}

START_TEST(matches_finite_differences)
{
    const camera_kind kind = (camera_kind)_i;
    test_rng rng = {1000u + (uint64_t)_i};
    camproj_camera cam = make_camera(&rng, kind);
    check_finite_differences(kind_names[kind], &cam, points_in_view(&rng, &cam, N_POINTS),
                             N_POINTS);
}
END_TEST

/* The wide-angle lenses: points all over their domain (behind the camera's plane too, 15%
 * inside the edge: a high-order fisheye term's fold moves a long way when the difference
 * steps nudge it), and three more cameras: inverted, weak perspective, skew. */
START_TEST(wide_angle_matches_finite_differences)
{
    const int lens_index = _i % WIDE_LENSES, variant = _i / WIDE_LENSES;
    const lens_case *l = &wide_lenses[lens_index];
    test_rng rng = {2000u + (uint64_t)_i};
    camproj_intrinsics k = random_intrinsics(&rng, variant == 3 ? 5.0 : 0.0);
    camproj_extrinsics e = random_extrinsics(&rng);
    camproj_distortion d = lens_of(l);
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&k, &e, &d, 0, 0, &cam));
    if (variant == 1)
        cam.image_plane = CAMPROJ_IMAGE_PLANE_INVERTED;
    if (variant == 2) {
        camproj_camera weak;
        CK_OK(camproj_camera_init_weak_perspective(&cam, 3.0, &weak));
        cam = weak;
    }
    double edge = valid_angle(&d);
    double *pts = malloc(3 * N_POINTS * sizeof *pts);
    ck_assert_ptr_nonnull(pts);
    for (size_t i = 0; i < N_POINTS;) {
        /* Weak perspective flattens points at z0 = 3: rays up to 1.2 there, in front. */
        camproj_vec3 c = variant == 2 ? (camproj_vec3){rng_uniform(&rng, -1.2, 1.2) * 3,
                                                        rng_uniform(&rng, -1.2, 1.2) * 3,
                                                        rng_uniform(&rng, 1, 5)}
                                      : ray_at(rng_uniform(&rng, 0, 0.85 * edge),
                                               rng_uniform(&rng, -M_PI, M_PI),
                                               rng_uniform(&rng, 0.5, 6));
        camproj_vec3 w;
        CK_OK(camproj_camera_to_world(&e, c, &w));
        camproj_vec2 px;
        camproj_point_status st;
        CK_OK(camproj_project_point(&cam, w, &px, NULL, &st));
        /* Near a pole the pixel (and every derivative) runs off: keep to 20 focal lengths. */
        if (st != CAMPROJ_POINT_OK || hypot(px.x - k.cx, px.y - k.cy) > 20 * k.fx)
            continue;
        pts[3 * i] = w.x, pts[3 * i + 1] = w.y, pts[3 * i + 2] = w.z;
        i++;
    }
    static const char *const variants[4] = {"", ", inverted", ", weak perspective", ", skew"};
    char name[128];
    snprintf(name, sizeof name, "%s%s", l->name, variants[variant]);
    check_finite_differences(name, &cam, pts, N_POINTS / TEST_SANITIZED_SHARE);
}
END_TEST

/* Mei's model against cv::omnidir::projectPoints' Jacobian (its columns rvec, tvec, fx fy,
 * skew, cx cy, xi, k1 k2, p1 p2), points in front and beyond 90 degrees. */
START_TEST(mei_matches_omnidir)
{
    test_rng rng = {0x3e1};
    camproj_intrinsics k = {880, 884, 1.5, 320, 240};
    camproj_extrinsics e = random_extrinsics(&rng);
    const double coeffs[5] = {1.2, -0.05, 0.004, -2e-4, 3e-4};
    camproj_distortion d;
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_MEI, coeffs, 5, &d));
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&k, &e, &d, 0, 0, &cam));
    enum { N = 200 };
    static double pts[N][3], uv[N][2], cv_jac[2 * N][16];
    const double edge = valid_angle(&d);
    for (int i = 0; i < N; i++) {
        camproj_vec3 c = ray_at(rng_uniform(&rng, 0, 0.9 * edge), rng_uniform(&rng, -M_PI, M_PI),
                                rng_uniform(&rng, 0.5, 6));
        camproj_vec3 w;
        CK_OK(camproj_camera_to_world(&e, c, &w));
        pts[i][0] = w.x, pts[i][1] = w.y, pts[i][2] = w.z;
    }
    camproj_vec3 rvec;
    CK_OK(camproj_rotation_to_rvec(e.R, &rvec));
    const double rv[3] = {rvec.x, rvec.y, rvec.z}, tv[3] = {e.t.x, e.t.y, e.t.z};
    const double K[9] = {k.fx, k.skew, k.cx, 0, k.fy, k.cy, 0, 0, 1};
    shim_omnidir_project_points_jacobian(&pts[0][0], N, rv, tv, K, coeffs[0], coeffs + 1,
                                         &uv[0][0], &cv_jac[0][0]);
    camproj_context *ctx = cpu_context(2);
    blocks *b = malloc(sizeof *b);
    ck_assert_ptr_nonnull(b);
    camproj_point_counts counts;
    all_blocks(ctx, &cam, &pts[0][0], N, b, &counts);
    ck_assert_uint_eq(counts.counts[CAMPROJ_POINT_OK], N);
    err_stats err = err_begin("Mei vs cv::omnidir::projectPoints' Jacobian (relative)");
    for (int i = 0; i < N; i++)
        for (int r = 0; r < 2; r++) {
            const double *row = cv_jac[2 * i + r];
            /* camproj's blocks in omnidir's column order */
            const double ours[16] = {b->rotation[6 * i + 3 * r], b->rotation[6 * i + 3 * r + 1],
                                     b->rotation[6 * i + 3 * r + 2],
                                     b->translation[6 * i + 3 * r],
                                     b->translation[6 * i + 3 * r + 1],
                                     b->translation[6 * i + 3 * r + 2],
                                     b->intrinsics[10 * i + 5 * r + 0],
                                     b->intrinsics[10 * i + 5 * r + 1],
                                     b->intrinsics[10 * i + 5 * r + 4],
                                     b->intrinsics[10 * i + 5 * r + 2],
                                     b->intrinsics[10 * i + 5 * r + 3],
                                     b->lens[10 * i + 5 * r + 0],
                                     b->lens[10 * i + 5 * r + 1],
                                     b->lens[10 * i + 5 * r + 2],
                                     b->lens[10 * i + 5 * r + 3],
                                     b->lens[10 * i + 5 * r + 4]};
            double scale = 0;
            for (int c = 0; c < 16; c++)
                scale = fmax(scale, fabs(row[c]));
            for (int c = 0; c < 16; c++) {
                err_add(&err, fabs(ours[c] - row[c]) / scale);
            }
        }
    ERR_CHECK(err, TOL_JACOBIAN_OPENCV_RELATIVE);
    free(b);
    camproj_context_destroy(ctx);
}
END_TEST

/* cv::projectPoints' Jacobian, in its own layout, for every coefficient count. */
START_TEST(matches_opencv_project_points)
{
    static const unsigned counts_of[6] = {0, 4, 5, 8, 12, 14};
    const unsigned ndist = counts_of[_i];
    test_rng rng = {77u + (uint64_t)_i};
    camproj_context *ctx = cpu_context(2);
    camproj_intrinsics k = random_intrinsics(&rng, 0.0);
    camproj_extrinsics e = random_extrinsics(&rng);
    double dist[14] = {0};
    camproj_distortion d = camproj_distortion_none();
    if (ndist) {
        random_brown_conrady(&rng, ndist, dist);
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, dist, ndist, &d));
    }
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&k, &e, &d, 0, 0, &cam));
    const size_t n = N_POINTS, cols = 10 + ndist;
    double *pts = points_in_view(&rng, &cam, n);
    double *ours = malloc(2 * n * cols * sizeof *ours),
           *theirs = malloc(2 * n * 24 * sizeof *theirs), *uv = malloc(2 * n * sizeof *uv);
    ck_assert(ours && theirs && uv);
    camproj_input_view in = camproj_input_packed(pts, n, 3, CAMPROJ_SCALAR_FLOAT64);
    CK_OK(camproj_project_jacobian_opencv(ctx, &cam, NULL, &in, ours, 2 * n * cols, NULL, NULL));
    camproj_vec3 rv, tv;
    CK_OK(camproj_extrinsics_to_rvec_tvec(&e, &rv, &tv));
    double rvec[3] = {rv.x, rv.y, rv.z}, tvec[3] = {tv.x, tv.y, tv.z}, K[9];
    intrinsics_to_array(&k, K);
    const int cv_cols =
        shim_project_points_jacobian(pts, n, rvec, tvec, K, dist, (int)ndist, uv, theirs, 24);
    ck_assert_int_ge(cv_cols, (int)cols);
    err_stats er = err_begin(ndist ? "cv::projectPoints Jacobian (relative)"
                                   : "cv::projectPoints Jacobian, no lens");
    for (size_t row = 0; row < 2 * n; row++) {
        double scale = 0.0;
        for (size_t c = 0; c < cols; c++)
            scale = fmax(scale, fabs(theirs[row * 24 + c]));
        for (size_t c = 0; c < cols; c++) {
            const double a = ours[row * cols + c], b = theirs[row * 24 + c];
            const double rel = fabs(a - b) / fmax(fabs(b), 1e-6 * scale);
            ck_assert_msg(rel <= TOL_JACOBIAN_OPENCV_RELATIVE,
                          "%u coefficients, row %zu column %zu: %.15g, OpenCV %.15g", ndist, row, c,
                          a, b);
            err_add(&er, rel);
        }
        /* OpenCV's extra columns (none without a lens, in OpenCV 4.6) are its own. */
    }
    ERR_CHECK(er, TOL_JACOBIAN_OPENCV_RELATIVE);
    free(ours);
    free(theirs);
    free(uv);
    free(pts);
    camproj_context_destroy(ctx);
}
END_TEST

/* cv::fisheye::projectPoints' Jacobian (fx fy, cx cy, k1..k4, rvec, tvec, alpha) from the
 * blocks; alpha is the skew over fx. */
START_TEST(matches_opencv_fisheye)
{
    test_rng rng = {4711u};
    camproj_context *ctx = cpu_context(1);
    camproj_intrinsics k = random_intrinsics(&rng, 0.0);
    camproj_extrinsics e = random_extrinsics(&rng);
    double D[4];
    random_kannala_brandt(&rng, D);
    camproj_distortion d;
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, D, 4, &d));
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&k, &e, &d, 0, 0, &cam));
    const size_t n = N_POINTS;
    double *pts = points_in_view(&rng, &cam, n);
    blocks *b = malloc(sizeof *b);
    double *theirs = malloc(2 * n * 15 * sizeof *theirs), *uv = malloc(2 * n * sizeof *uv);
    ck_assert(b && theirs && uv);
    camproj_point_counts counts;
    all_blocks(ctx, &cam, pts, n, b, &counts);
    camproj_vec3 rv, tv;
    CK_OK(camproj_extrinsics_to_rvec_tvec(&e, &rv, &tv));
    double rvec[3] = {rv.x, rv.y, rv.z}, tvec[3] = {tv.x, tv.y, tv.z}, K[9];
    intrinsics_to_array(&k, K);
    shim_fisheye_project_points_jacobian(pts, n, rvec, tvec, K, D, 0.0, uv, theirs);
    err_stats er = err_begin("cv::fisheye::projectPoints Jacobian (relative)");
    for (size_t i = 0; i < n; i++)
        for (int r = 0; r < 2; r++) {
            const double *row = theirs + (2 * i + (size_t)r) * 15;
            const double *intr = b->intrinsics + 10 * i + 5 * (size_t)r;
            double ours[15] = {intr[0], intr[1], intr[2], intr[3]};
            for (int c = 0; c < 4; c++)
                ours[4 + c] = b->lens[8 * i + 4 * (size_t)r + (size_t)c];
            for (int c = 0; c < 3; c++) {
                ours[8 + c] = b->rotation[6 * i + 3 * (size_t)r + (size_t)c];
                ours[11 + c] = b->translation[6 * i + 3 * (size_t)r + (size_t)c];
            }
            ours[14] = k.fx * intr[4];
            double scale = 0.0;
            for (int c = 0; c < 15; c++)
                scale = fmax(scale, fabs(row[c]));
            for (int c = 0; c < 15; c++) {
                const double rel = fabs(ours[c] - row[c]) / fmax(fabs(row[c]), 1e-6 * scale);
                ck_assert_msg(rel <= TOL_JACOBIAN_OPENCV_RELATIVE,
                              "point %zu row %d column %d: %.15g, OpenCV %.15g", i, r, c, ours[c],
                              row[c]);
                err_add(&er, rel);
            }
        }
    ERR_CHECK(er, TOL_JACOBIAN_OPENCV_RELATIVE);
    free(b);
    free(theirs);
    free(uv);
    free(pts);
    camproj_context_destroy(ctx);
}
END_TEST

/* Points without a pixel get NaN derivatives and their status; OUTSIDE_IMAGE points keep
 * theirs; float32 outputs round the same values; the counts are the statuses'. */
START_TEST(statuses_and_float32)
{
    camproj_context *ctx = cpu_context(2);
    camproj_camera cam = special_camera();
    camproj_input_view in =
        camproj_input_packed(special_points, SPECIAL_POINTS, 3, CAMPROJ_SCALAR_FLOAT64);
    double point[6 * SPECIAL_POINTS], lens[2 * 14 * SPECIAL_POINTS];
    float point32[6 * SPECIAL_POINTS];
    unsigned char st[SPECIAL_POINTS];
    const unsigned nl = cam.distortion.count;
    camproj_jacobian_outputs out = {
        {0},
        camproj_output_packed(point, SPECIAL_POINTS, 6, CAMPROJ_SCALAR_FLOAT64),
        {0},
        {0},
        {0},
        camproj_output_packed(lens, SPECIAL_POINTS, 2 * nl, CAMPROJ_SCALAR_FLOAT64),
        camproj_output_packed(st, SPECIAL_POINTS, 1, CAMPROJ_SCALAR_UINT8)};
    camproj_point_counts counts;
    CK_OK(camproj_project_jacobians(ctx, &cam, &in, &out, &counts));
    size_t tally[CAMPROJ_POINT_STATUS_COUNT] = {0};
    for (int i = 0; i < SPECIAL_POINTS; i++) {
        ck_assert_uint_eq(st[i], special_expect[i]);
        tally[st[i]]++;
        const bool has = st[i] == CAMPROJ_POINT_OK || st[i] == CAMPROJ_POINT_OUTSIDE_IMAGE;
        for (int c = 0; c < 6; c++)
            ck_assert_msg(has ? isfinite(point[6 * i + c]) : isnan(point[6 * i + c]),
                          "point %d (status %u): derivative %d is %g", i, st[i], c,
                          point[6 * i + c]);
        for (unsigned c = 0; c < 2 * nl; c++)
            ck_assert(has ? isfinite(lens[2 * nl * (unsigned)i + c])
                          : isnan(lens[2 * nl * (unsigned)i + c]));
    }
    for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++)
        ck_assert_uint_eq(counts.counts[s], tally[s]);
    camproj_jacobian_outputs out32 = {
        {0}, camproj_output_packed(point32, SPECIAL_POINTS, 6, CAMPROJ_SCALAR_FLOAT32),
        {0}, {0},
        {0}, {0},
        {0}};
    CK_OK(camproj_project_jacobians(ctx, &cam, &in, &out32, NULL));
    for (int i = 0; i < 6 * SPECIAL_POINTS; i++)
        ck_assert(isnan(point[i]) ? isnan(point32[i]) : point32[i] == (float)point[i]);
    camproj_context_destroy(ctx);
}
END_TEST

#if CAMPROJ_TEST_HAVE_VULKAN
/* The derivatives are the host's on every backend: a Vulkan context, whose host team runs
 * them, gives the CPU context's bytes. (Not in a build without Vulkan, where there
 * is no other backend.) */
START_TEST(same_on_every_backend)
{
    camproj_context_options params = camproj_context_options_default();
    params.backend = CAMPROJ_BACKEND_VULKAN;
    camproj_context *gpu = NULL;
    if (camproj_context_create(&params, &gpu) != CAMPROJ_OK)
        TEST_SKIP("no Vulkan device: %s", camproj_last_error_message());
    camproj_context *cpu = cpu_context(2);
    test_rng rng = {99u};
    camproj_camera cam = make_camera(&rng, KIND_BC8);
    /* More points than one thread takes, so that the Vulkan context's team splits them. */
    const size_t n = 20000;
    double *pts = points_in_view(&rng, &cam, n);
    const size_t cols = 10 + 8;
    double *a = malloc(2 * n * cols * sizeof *a), *b = malloc(2 * n * cols * sizeof *b);
    ck_assert(a && b);
    camproj_input_view in = camproj_input_packed(pts, n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_point_counts ca, cb;
    CK_OK(camproj_project_jacobian_opencv(cpu, &cam, NULL, &in, a, 2 * n * cols, NULL, &ca));
    CK_OK(camproj_project_jacobian_opencv(gpu, &cam, NULL, &in, b, 2 * n * cols, NULL, &cb));
    ck_assert_mem_eq(a, b, 2 * n * cols * sizeof *a);
    ck_assert_mem_eq(ca.counts, cb.counts, sizeof ca.counts);
    ck_assert_uint_eq(ca.counts[CAMPROJ_POINT_OK], n);
    free(a);
    free(b);
    free(pts);
    camproj_context_destroy(cpu);
    camproj_context_destroy(gpu);
}
END_TEST
#endif

START_TEST(bad_input_writes_nothing)
{
    camproj_context *ctx = cpu_context(1);
    test_rng rng = {5u};
    camproj_camera cam = make_camera(&rng, KIND_BC5);
    const size_t n = 16;
    double *pts = points_in_view(&rng, &cam, n);
    camproj_input_view in = camproj_input_packed(pts, n, 3, CAMPROJ_SCALAR_FLOAT64);
    static double buf[64 * 16];
    const double sentinel = 12345.0;
    for (size_t i = 0; i < sizeof buf / sizeof buf[0]; i++)
        buf[i] = sentinel;
    camproj_jacobian_outputs empty;
    memset(&empty, 0, sizeof empty);
    camproj_jacobian_outputs o = empty;
    /* Nothing wanted. */
    CK_STATUS(camproj_project_jacobians(ctx, &cam, &in, &o, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    /* Wrong component count, too small, overlapping each other or the input. */
    o.point = camproj_output_packed(buf, n, 5, CAMPROJ_SCALAR_FLOAT64);
    CK_STATUS(camproj_project_jacobians(ctx, &cam, &in, &o, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    o.point = camproj_output_packed(buf, n - 1, 6, CAMPROJ_SCALAR_FLOAT64);
    CK_STATUS(camproj_project_jacobians(ctx, &cam, &in, &o, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    o.point = camproj_output_packed(buf, n, 6, CAMPROJ_SCALAR_FLOAT64);
    o.rotation = camproj_output_packed(buf + 30, n, 6, CAMPROJ_SCALAR_FLOAT64);
    CK_STATUS(camproj_project_jacobians(ctx, &cam, &in, &o, NULL), CAMPROJ_ERROR_BUFFER_OVERLAP);
    o = empty;
    o.point = camproj_output_packed(pts, n, 6, CAMPROJ_SCALAR_FLOAT64);
    CK_STATUS(camproj_project_jacobians(ctx, &cam, &in, &o, NULL), CAMPROJ_ERROR_BUFFER_OVERLAP);
    /* A lens output of the wrong width; lens and intrinsics where there are none. */
    o = empty;
    o.lens = camproj_output_packed(buf, n, 8, CAMPROJ_SCALAR_FLOAT64);
    CK_STATUS(camproj_project_jacobians(ctx, &cam, &in, &o, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_camera plain = make_camera(&rng, KIND_PINHOLE), affine = make_camera(&rng, KIND_AFFINE);
    o.lens = camproj_output_packed(buf, n, 2, CAMPROJ_SCALAR_FLOAT64);
    CK_STATUS(camproj_project_jacobians(ctx, &plain, &in, &o, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    o = empty;
    o.intrinsics = camproj_output_packed(buf, n, 10, CAMPROJ_SCALAR_FLOAT64);
    CK_STATUS(camproj_project_jacobians(ctx, &affine, &in, &o, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    /* A NaN camera; NULL arguments. */
    camproj_camera broken = cam;
    broken.intrinsics.fx = NAN;
    CK_STATUS(camproj_project_jacobians(ctx, &broken, &in, &o, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_project_jacobians(ctx, NULL, &in, &o, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_project_jacobians(ctx, &cam, NULL, &o, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_project_jacobians(ctx, &cam, &in, NULL, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_project_jacobians(NULL, &cam, &in, &o, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    /* OpenCV's layout: too small, the wrong models, overlapping the points. */
    CK_STATUS(camproj_project_jacobian_opencv(ctx, &cam, NULL, &in, buf, 2 * n * 15 - 1, NULL, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_project_jacobian_opencv(ctx, &cam, NULL, &in, NULL, 0, NULL, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_camera kb = make_camera(&rng, KIND_KB), weak = make_camera(&rng, KIND_WEAK_BC5);
    CK_STATUS(
        camproj_project_jacobian_opencv(ctx, &kb, NULL, &in, buf, sizeof buf / sizeof buf[0], NULL, NULL),
        CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_project_jacobian_opencv(ctx, &weak, NULL, &in, buf, sizeof buf / sizeof buf[0],
                                              NULL, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_project_jacobian_opencv(ctx, &affine, NULL, &in, buf, sizeof buf / sizeof buf[0],
                                              NULL, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_project_jacobian_opencv(ctx, &cam, NULL, &in, pts, 2 * n * 15, NULL, NULL),
              CAMPROJ_ERROR_BUFFER_OVERLAP);
    for (size_t i = 0; i < sizeof buf / sizeof buf[0]; i++)
        ck_assert(buf[i] == sentinel);
    /* No points: nothing to do, nothing written, and OK. */
    camproj_input_view none = camproj_input_packed(pts, 0, 3, CAMPROJ_SCALAR_FLOAT64);
    CK_OK(camproj_project_jacobian_opencv(ctx, &cam, NULL, &none, NULL, 0, NULL, NULL));
    free(pts);
    camproj_context_destroy(ctx);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("jacobians");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 120);
    tcase_add_loop_test(tc, matches_finite_differences, 0, KIND_COUNT);
    tcase_add_loop_test(tc, wide_angle_matches_finite_differences, 0, 4 * WIDE_LENSES);
    tcase_add_test(tc, mei_matches_omnidir);
    tcase_add_loop_test(tc, matches_opencv_project_points, 0, 6);
    tcase_add_test(tc, matches_opencv_fisheye);
    tcase_add_test(tc, statuses_and_float32);
#if CAMPROJ_TEST_HAVE_VULKAN
    tcase_add_test(tc, same_on_every_backend);
#endif
    tcase_add_test(tc, bad_input_writes_nothing);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
