/* Stereo rectification (camproj/stereo.h): against cv::stereoRectify for horizontal and
 * vertical pairs, every alpha, both principal-point rules and a new size; corresponding
 * points on the same rows after rectification and back to 3D through Q; bad input. */
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#include "opencv_shim.h"
#include "test_util.h"
#include "tolerances.h"

#ifndef CAMPROJ_SAMPLE_DATA
#define CAMPROJ_SAMPLE_DATA "/usr/share/doc/opencv-doc/examples/data"
#endif

enum { W = 1280, H = 960 };

typedef struct pair {
    camproj_camera cam[2];
    camproj_extrinsics relative;
} pair;

static pair make_pair(test_rng *rng, bool vertical)
{
    pair p;
    for (int k = 0; k < 2; k++) {
        /* Lenses whose valid domain covers the 1280 x 960 image's corners. */
        camproj_intrinsics K = random_intrinsics(rng, 0.0);
        K.fx = rng_uniform(rng, 1000, 1400);
        K.fy = K.fx * rng_uniform(rng, 0.99, 1.01);
        double d[5] = {rng_uniform(rng, -0.15, 0.03), rng_uniform(rng, -0.02, 0.04),
                       rng_uniform(rng, -1e-3, 1e-3), rng_uniform(rng, -1e-3, 1e-3), 0.0};
        camproj_distortion dist;
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, d, 5, &dist));
        CK_OK(camproj_camera_init_perspective(&K, NULL, &dist, W, H, &p.cam[k]));
    }
    camproj_vec3 rv = {rng_uniform(rng, -0.05, 0.05), rng_uniform(rng, -0.05, 0.05),
                       rng_uniform(rng, -0.05, 0.05)};
    CK_OK(camproj_rotation_from_rvec(rv, &p.relative.R));
    const double b = rng_uniform(rng, 0.08, 0.3) * (rng_uniform(rng, 0, 1) < 0.5 ? -1 : 1);
    const double side = rng_uniform(rng, -0.01, 0.01), depth = rng_uniform(rng, -0.01, 0.01);
    p.relative.t = vertical ? (camproj_vec3){side, b, depth} : (camproj_vec3){b, side, depth};
    return p;
}

static void dist_of(const camproj_camera *c, double *d)
{
    memcpy(d, c->distortion.coeffs, 5 * sizeof *d);
}

/* OpenCV's rectification against camproj's: the rotations' entries into `er`; the focal
 * lengths and principal points in pixels, P2's baseline term and Q's entries relative to
 * their size (per 1000), into `ep`. */
static void add_differences(const camproj_stereo_rectification *r, const double R1[9],
                            const double R2[9], const double P1[12], const double P2[12],
                            const double Q[16], err_stats *er, err_stats *ep)
{
    for (int i = 0; i < 9; i++) {
        err_add(er, fabs(r->R1.m[i / 3][i % 3] - R1[i]));
        err_add(er, fabs(r->R2.m[i / 3][i % 3] - R2[i]));
    }
    for (int i = 0; i < 12; i++) {
        const double scale = i % 4 == 3 ? fmax(1.0, fabs(P2[i]) / 1000.0) : 1.0;
        err_add(ep, fabs(r->P1.m[i / 4][i % 4] - P1[i]));
        err_add(ep, fabs(r->P2.m[i / 4][i % 4] - P2[i]) / scale);
    }
    for (int i = 0; i < 16; i++)
        err_add(ep, fabs(r->Q.m[i / 4][i % 4] - Q[i]) / fmax(1.0, fabs(Q[i]) / 1000.0));
}

/* Every option against OpenCV: the rotations exactly (the same formulas in double), the
 * matrices and regions to what OpenCV's 5-iteration undistortion of float corners leaves. */
START_TEST(matches_opencv)
{
    const bool vertical = _i % 2 == 1;
    test_rng rng = {300u + (uint64_t)_i};
    pair p = make_pair(&rng, vertical);
    static const double alphas[4] = {-1.0, 0.0, 0.5, 1.0};
    err_stats er =
        err_begin(vertical ? "vertical: R1, R2 vs OpenCV" : "horizontal: R1, R2 vs OpenCV");
    err_stats ep = err_begin(vertical ? "vertical: P1, P2, Q vs OpenCV (px)"
                                      : "horizontal: P1, P2, Q vs OpenCV (px)");
    for (int a = 0; a < 4; a++)
        for (int zero = 0; zero < 2; zero++)
            for (int resize = 0; resize < 2; resize++) {
                camproj_stereo_options o = camproj_stereo_options_default();
                o.use_alpha = alphas[a] >= 0.0;
                o.alpha = o.use_alpha ? alphas[a] : 0.0;
                o.nonzero_disparity = zero == 0;
                if (resize)
                    o.new_width = 1600, o.new_height = 1000;
                camproj_stereo_rectification r;
                CK_OK(camproj_stereo_rectify(&p.cam[0], &p.cam[1], &p.relative, &o, &r));
                ck_assert(r.vertical == vertical);
                double K1[9], K2[9], D1[5], D2[5], R[9],
                    T[3] = {p.relative.t.x, p.relative.t.y, p.relative.t.z};
                intrinsics_to_array(&p.cam[0].intrinsics, K1);
                intrinsics_to_array(&p.cam[1].intrinsics, K2);
                dist_of(&p.cam[0], D1);
                dist_of(&p.cam[1], D2);
                mat3_to_array(&p.relative.R, R);
                double R1[9], R2[9], P1[12], P2[12], Q[16];
                int roi1[4], roi2[4];
                shim_stereo_rectify(K1, D1, 5, K2, D2, 5, W, H, R, T, zero, alphas[a],
                                    (int)o.new_width, (int)o.new_height, R1, R2, P1, P2, Q, roi1,
                                    roi2);
                add_differences(&r, R1, R2, P1, P2, Q, &er, &ep);
                const camproj_roi *mine[2] = {&r.roi1, &r.roi2};
                const int *theirs[2] = {roi1, roi2};
                for (int k = 0; k < 2; k++) {
                    const int32_t got[4] = {mine[k]->x, mine[k]->y, mine[k]->width,
                                            mine[k]->height};
                    for (int c = 0; c < 4; c++)
                        ck_assert_msg(abs(got[c] - theirs[k][c]) <= TOL_STEREO_ROI_PX,
                                      "alpha %g zero %d resize %d roi%d[%d]: %d, OpenCV %d",
                                      alphas[a], zero, resize, k + 1, c, got[c], theirs[k][c]);
                }
            }
    ERR_CHECK(er, TOL_STEREO_ROTATION);
    ERR_CHECK(ep, TOL_STEREO_MATRIX_PX);
}
END_TEST

/* A fisheye pair against cv::fisheye::stereoRectify: balance, fov scale, both
 * principal-point rules and a new size; then its rectified correspondences on one row. */
START_TEST(fisheye_matches_opencv)
{
    test_rng rng = {555u};
    camproj_camera cam[2];
    double K[2][9], D[2][4];
    for (int k = 0; k < 2; k++) {
        /* Image corners inside the lens's image circle, so that the regions are known. */
        camproj_intrinsics in = {rng_uniform(&rng, 560, 600), 0, 0, rng_uniform(&rng, 630, 650),
                                 rng_uniform(&rng, 470, 490)};
        in.fy = in.fx; /* OpenCV 4.6 handles fx != fy differently (new_camera.h) */
        random_kannala_brandt(&rng, D[k]);
        camproj_distortion d;
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, D[k], 4, &d));
        CK_OK(camproj_camera_init_perspective(&in, NULL, &d, W, H, &cam[k]));
        intrinsics_to_array(&in, K[k]);
    }
    camproj_extrinsics relative;
    CK_OK(camproj_rotation_from_rvec((camproj_vec3){0.02, -0.03, 0.01}, &relative.R));
    relative.t = (camproj_vec3){-0.12, 0.004, -0.003};
    double R[9], T[3] = {relative.t.x, relative.t.y, relative.t.z};
    mat3_to_array(&relative.R, R);
    err_stats er = err_begin("fisheye: R1, R2 vs OpenCV");
    err_stats ep = err_begin("fisheye: P1, P2, Q vs OpenCV (px)");
    static const double balances[3] = {0.0, 0.5, 1.0}, scales[2] = {1.0, 1.3};
    for (int b = 0; b < 3; b++)
        for (int f = 0; f < 2; f++)
            for (int zero = 0; zero < 2; zero++)
                for (int resize = 0; resize < 2; resize++) {
                    camproj_stereo_options o = camproj_stereo_options_default();
                    o.balance = balances[b];
                    o.fov_scale = scales[f];
                    o.nonzero_disparity = zero == 0;
                    if (resize)
                        o.new_width = 1600, o.new_height = 1000;
                    camproj_stereo_rectification r;
                    CK_OK(camproj_stereo_rectify(&cam[0], &cam[1], &relative, &o, &r));
                    double R1[9], R2[9], P1[12], P2[12], Q[16];
                    shim_fisheye_stereo_rectify(K[0], D[0], K[1], D[1], W, H, R, T, zero,
                                                (int)o.new_width, (int)o.new_height, o.balance,
                                                o.fov_scale, R1, R2, P1, P2, Q);
                    add_differences(&r, R1, R2, P1, P2, Q, &er, &ep);
                    ck_assert_int_gt(r.roi1.width, 0);
                    ck_assert_int_gt(r.roi2.height, 0);
                }
    ERR_CHECK(er, TOL_STEREO_ROTATION);
    ERR_CHECK(ep, TOL_STEREO_MATRIX_PX);
    /* An equidistant lens (theta_d = theta) whose image corners, 1.67 from the axis in
     * normalised units, lie outside its circle (pi / 2): rectified, with no region. */
    const double equidistant[4] = {0, 0, 0, 0};
    for (int k = 0; k < 2; k++) {
        cam[k].intrinsics.fx = cam[k].intrinsics.fy = 480;
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, equidistant, 4,
                                      &cam[k].distortion));
    }
    camproj_stereo_rectification wide;
    CK_OK(camproj_stereo_rectify(&cam[0], &cam[1], &relative, NULL, &wide));
    ck_assert(wide.roi1.width == 0 && wide.roi1.height == 0 && wide.roi2.width == 0);
    ck_assert(wide.P1.m[0][0] > 0.0);
}
END_TEST

/* What rectification is for: a scene point's two rectified pixels share a row (column,
 * vertically), their disparity through Q gives the point back in the first rectified
 * frame, and at infinity the disparity is zero with zero disparity (the default). */
START_TEST(rows_align_and_q_reprojects)
{
    const bool vertical = _i == 1, fisheye = _i == 2;
    test_rng rng = {900u + (uint64_t)_i};
    pair p = make_pair(&rng, vertical);
    if (fisheye)
        for (int k = 0; k < 2; k++) {
            double kb[4];
            random_kannala_brandt(&rng, kb);
            CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, kb, 4,
                                          &p.cam[k].distortion));
        }
    camproj_stereo_rectification r;
    camproj_stereo_options o = camproj_stereo_options_default();
    o.use_alpha = true;
    o.alpha = 0.0;
    CK_OK(camproj_stereo_rectify(&p.cam[0], &p.cam[1], &p.relative, &o, &r));
    camproj_context *ctx = cpu_context(1);
    enum { N = 400 };
    static double world[N][3], px[2][N][2], rect[2][N][2];
    for (int i = 0; i < N; i++) {
        const double z = rng_uniform(&rng, 1.0, 10.0);
        world[i][0] = rng_uniform(&rng, -0.3, 0.3) * z;
        world[i][1] = rng_uniform(&rng, -0.25, 0.25) * z;
        world[i][2] = z;
    }
    camproj_camera second = p.cam[1];
    second.extrinsics = p.relative; /* the first camera's frame is the world */
    const camproj_camera *cams[2] = {&p.cam[0], &second};
    const camproj_mat3 *rots[2] = {&r.R1, &r.R2};
    const camproj_intrinsics *ks[2] = {&r.K1, &r.K2};
    camproj_input_view in = camproj_input_packed(world, N, 3, CAMPROJ_SCALAR_FLOAT64);
    for (int k = 0; k < 2; k++) {
        camproj_camera unbounded = *cams[k];
        unbounded.image_width = unbounded.image_height = 0;
        camproj_projection_outputs po = {
            camproj_output_packed(px[k], N, 2, CAMPROJ_SCALAR_FLOAT64), {0}, {0}};
        CK_OK(camproj_project_points(ctx, &unbounded, &in, &po, NULL));
        camproj_undistort_options uo = {NULL, rots[k], ks[k]};
        camproj_input_view pin = camproj_input_packed(px[k], N, 2, CAMPROJ_SCALAR_FLOAT64);
        camproj_undistort_outputs uout = {
            camproj_output_packed(rect[k], N, 2, CAMPROJ_SCALAR_FLOAT64), {0}};
        camproj_point_counts counts;
        CK_OK(camproj_undistort_pixels(ctx, &unbounded, &pin, &uo, &uout, &counts));
        ck_assert_uint_eq(counts.counts[CAMPROJ_POINT_OK], N);
    }
    const int along = vertical ? 1 : 0, across = 1 - along;
    err_stats row = err_begin(vertical ? "same column after rectification (px)"
                                       : "same row after rectification (px)");
    err_stats back = err_begin("Q reprojection (relative)");
    for (int i = 0; i < N; i++) {
        err_add(&row, fabs(rect[0][i][across] - rect[1][i][across]));
        const double d = rect[0][i][along] - rect[1][i][along];
        const double v[4] = {rect[0][i][0], rect[0][i][1], d, 1.0};
        double h[4] = {0};
        for (int a = 0; a < 4; a++)
            for (int b = 0; b < 4; b++)
                h[a] += r.Q.m[a][b] * v[b];
        camproj_vec3 want = {0};
        const double *w = world[i];
        want.x = r.R1.m[0][0] * w[0] + r.R1.m[0][1] * w[1] + r.R1.m[0][2] * w[2];
        want.y = r.R1.m[1][0] * w[0] + r.R1.m[1][1] * w[1] + r.R1.m[1][2] * w[2];
        want.z = r.R1.m[2][0] * w[0] + r.R1.m[2][1] * w[1] + r.R1.m[2][2] * w[2];
        const double err =
            hypot(hypot(h[0] / h[3] - want.x, h[1] / h[3] - want.y), h[2] / h[3] - want.z);
        err_add(&back, err / hypot(hypot(want.x, want.y), want.z));
    }
    ERR_CHECK(row, TOL_STEREO_ROWS_PX);
    ERR_CHECK(back, TOL_STEREO_Q_RELATIVE);
    camproj_context_destroy(ctx);
}
END_TEST

/* Real data: opencv-doc's stereo pair (13 views of a 9 x 6 board, 640 x 480), calibrated
 * by OpenCV in the test. camproj's rectification against OpenCV's, and every detected
 * board corner on the same row in both rectified images, to the calibration's accuracy. */
START_TEST(real_pair_rows_align)
{
    double K1[9], D1[5], K2[9], D2[5], R[9], T[3], rms = 0, *c1 = NULL, *c2 = NULL;
    int w = 0, h = 0;
    const int pairs = shim_stereo_calibrate_samples(CAMPROJ_SAMPLE_DATA, 9, 6, K1, D1, K2, D2, R, T,
                                                    &w, &h, &c1, &c2, &rms);
    if (pairs < 0) {
        TEST_SAMPLE_MISSING("opencv-doc's stereo pair is missing (install opencv-doc)");
    }
    ck_assert_int_ge(pairs, 10);
    fprintf(stderr,
            "  opencv-doc stereo pair: %d pairs, stereoCalibrate RMS %.3f px, baseline %.3f "
            "squares, k1 %.3f and %.3f\n",
            pairs, rms, sqrt(T[0] * T[0] + T[1] * T[1] + T[2] * T[2]), D1[0], D2[0]);
    camproj_camera cam[2];
    const double *Ks[2] = {K1, K2}, *Ds[2] = {D1, D2};
    for (int k = 0; k < 2; k++) {
        camproj_intrinsics K = {Ks[k][0], Ks[k][4], Ks[k][1], Ks[k][2], Ks[k][5]};
        camproj_distortion d;
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, Ds[k], 5, &d));
        CK_OK(camproj_camera_init_perspective(&K, NULL, &d, (uint32_t)w, (uint32_t)h, &cam[k]));
    }
    camproj_extrinsics relative;
    memcpy(&relative.R.m[0][0], R, sizeof R);
    relative.t = (camproj_vec3){T[0], T[1], T[2]};
    camproj_context *ctx = cpu_context(1);
    for (int alpha = -1; alpha <= 1; alpha++) {
        camproj_stereo_options o = camproj_stereo_options_default();
        o.use_alpha = alpha >= 0;
        o.alpha = o.use_alpha ? alpha : 0.0;
        camproj_stereo_rectification r;
        CK_OK(camproj_stereo_rectify(&cam[0], &cam[1], &relative, &o, &r));
        ck_assert(!r.vertical);
        double R1[9], R2[9], P1[12], P2[12], Q[16];
        int roi1[4], roi2[4];
        shim_stereo_rectify(K1, D1, 5, K2, D2, 5, w, h, R, T, 1, (double)alpha, 0, 0, R1, R2, P1, P2, Q,
                            roi1, roi2);
        /* alpha 1 keeps the whole source image: its scale comes from the image's corners,
         * where these lenses (k1 = -0.27, -0.28) leave OpenCV's 5 iterations furthest from the
         * answer. */
        const double tol =
            alpha == 1 ? TOL_STEREO_REAL_OUTER_RELATIVE * P1[0] : TOL_STEREO_MATRIX_PX;
        for (int i = 0; i < 12; i++) {
            ck_assert_double_eq_tol(r.P1.m[i / 4][i % 4], P1[i], i % 4 == 3 ? 1e-6 : tol);
            ck_assert_double_eq_tol(r.P2.m[i / 4][i % 4], P2[i],
                                    i % 4 == 3 ? tol * fabs(P2[3]) / fabs(P2[0]) : tol);
        }
        const size_t n = (size_t)pairs * 54;
        double *rect[2] = {malloc(2 * n * sizeof(double)), malloc(2 * n * sizeof(double))};
        const double *corners[2] = {c1, c2};
        const camproj_mat3 *rots[2] = {&r.R1, &r.R2};
        const camproj_intrinsics *ks[2] = {&r.K1, &r.K2};
        for (int k = 0; k < 2; k++) {
            camproj_undistort_options uo = {NULL, rots[k], ks[k]};
            camproj_input_view in = camproj_input_packed(corners[k], n, 2, CAMPROJ_SCALAR_FLOAT64);
            camproj_undistort_outputs out = {
                camproj_output_packed(rect[k], n, 2, CAMPROJ_SCALAR_FLOAT64), {0}};
            CK_OK(camproj_undistort_pixels(ctx, &cam[k], &in, &uo, &out, NULL));
        }
        /* OpenCV's rectification of the same corners (cv::undistortPoints with R_k, P_k). */
        double *theirs[2] = {malloc(2 * n * sizeof(double)), malloc(2 * n * sizeof(double))};
        shim_undistort_points_rectified(c1, n, K1, D1, 5, R1, P1, theirs[0]);
        shim_undistort_points_rectified(c2, n, K2, D2, 5, R2, P2, theirs[1]);
        err_stats e = err_begin("board corners, row difference after rectification (px)");
        err_stats eo = err_begin("... against OpenCV's row difference (px)");
        for (size_t i = 0; i < n; i++) {
            const double mine = rect[0][2 * i + 1] - rect[1][2 * i + 1];
            err_add(&e, fabs(mine));
            err_add(&eo, fabs(mine - (theirs[0][2 * i + 1] - theirs[1][2 * i + 1])));
            ck_assert(rect[0][2 * i] > rect[1][2 * i]); /* positive disparity: the left is left */
        }
        /* A few detected corners are off by pixels (the calibration's outliers, the same in
         * OpenCV's rectification): the mean is the calibration's accuracy, the agreement
         * with OpenCV per corner is the rectification's. */
        ck_assert_msg(e.sum / (double)e.n <= TOL_STEREO_REAL_ROWS_MEAN_PX,
                      "mean row difference %g px", e.sum / (double)e.n);
        fprintf(stderr, "  %-58s n=%-6zu max=%.3e mean=%.3e\n", e.what, e.n, e.max,
                e.sum / (double)e.n);
        ERR_CHECK(eo, TOL_STEREO_MATRIX_PX);
        free(theirs[0]);
        free(theirs[1]);
        free(rect[0]);
        free(rect[1]);
    }
    camproj_context_destroy(ctx);
    free(c1);
    free(c2);
}
END_TEST

START_TEST(bad_input_writes_nothing)
{
    test_rng rng = {17u};
    pair p = make_pair(&rng, false);
    camproj_stereo_rectification r, untouched;
    memset(&r, 0x5a, sizeof r);
    untouched = r;
    camproj_stereo_options o = camproj_stereo_options_default();
    CK_STATUS(camproj_stereo_rectify(NULL, &p.cam[1], &p.relative, &o, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_stereo_rectify(&p.cam[0], NULL, &p.relative, &o, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_stereo_rectify(&p.cam[0], &p.cam[1], NULL, &o, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_stereo_rectify(&p.cam[0], &p.cam[1], &p.relative, &o, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_extrinsics same_centre = p.relative;
    same_centre.t = (camproj_vec3){0, 0, 0};
    CK_STATUS(camproj_stereo_rectify(&p.cam[0], &p.cam[1], &same_centre, &o, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_extrinsics skewed = p.relative;
    skewed.R.m[0][0] *= 1.5;
    CK_STATUS(camproj_stereo_rectify(&p.cam[0], &p.cam[1], &skewed, &o, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_stereo_options bad = o;
    bad.use_alpha = true;
    bad.alpha = 1.5;
    CK_STATUS(camproj_stereo_rectify(&p.cam[0], &p.cam[1], &p.relative, &bad, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    bad = o; /* an alpha that would be ignored */
    bad.use_alpha = false;
    bad.alpha = 0.5;
    CK_STATUS(camproj_stereo_rectify(&p.cam[0], &p.cam[1], &p.relative, &bad, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    bad = o;
    bad.new_width = 100;
    CK_STATUS(camproj_stereo_rectify(&p.cam[0], &p.cam[1], &p.relative, &bad, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_camera smaller = p.cam[1];
    smaller.image_width = 640;
    CK_STATUS(camproj_stereo_rectify(&p.cam[0], &smaller, &p.relative, &o, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_camera fisheye = p.cam[1];
    double kb[4] = {0.01, 0, 0, 0};
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, kb, 4, &fisheye.distortion));
    CK_STATUS(camproj_stereo_rectify(&p.cam[0], &fisheye, &p.relative, &o, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_camera fisheye0 = p.cam[0];
    fisheye0.distortion = fisheye.distortion;
    bad = o;
    bad.balance = -0.5;
    CK_STATUS(camproj_stereo_rectify(&fisheye0, &fisheye, &p.relative, &bad, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_extrinsics upright = p.relative;
    upright.t = (camproj_vec3){0.001, 0.2, 0.0};
    CK_STATUS(camproj_stereo_rectify(&fisheye0, &fisheye, &upright, &o, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_camera inverted = p.cam[0];
    inverted.image_plane = CAMPROJ_IMAGE_PLANE_INVERTED;
    CK_STATUS(camproj_stereo_rectify(&inverted, &p.cam[1], &p.relative, &o, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_camera broken = p.cam[0];
    broken.intrinsics.fx = NAN;
    CK_STATUS(camproj_stereo_rectify(&broken, &p.cam[1], &p.relative, &o, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_mem_eq(&r, &untouched, sizeof r);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("stereo");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 120);
    tcase_add_loop_test(tc, matches_opencv, 0, 6);
    tcase_add_test(tc, fisheye_matches_opencv);
    tcase_add_loop_test(tc, rows_align_and_q_reprojects, 0, 3);
    tcase_add_test(tc, real_pair_rows_align);
    tcase_add_test(tc, bad_input_writes_nothing);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
