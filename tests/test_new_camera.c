/* New camera matrices against cv::getOptimalNewCameraMatrix and
 * cv::fisheye::estimateNewCameraMatrixForUndistortRectify, their identities, and bad input. */
#include <stdbool.h>

#include "opencv_shim.h"
#include "test_util.h"
#include "tolerances.h"

/* OpenCV's sample camera (left_intrinsics.yml, 640 x 480). */
static camproj_camera sample_camera(void)
{
    camproj_intrinsics k = {535.91573396163199, 535.91573396163199, 0, 342.28315473308373,
                            235.57082909788173};
    double d[5] = {-0.26637260909660682, -0.038588898922304653, 0.0017831947042852964,
                   -0.00028122100441115472, 0.23839153080878486};
    camproj_distortion dist;
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, d, 5, &dist));
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&k, NULL, &dist, 640, 480, &cam));
    return cam;
}

static double rel(double a, double b)
{
    return fabs(a - b) / fmax(1.0, fabs(b));
}

static void check_alpha(const camproj_camera *cam, double alpha, uint32_t nw, uint32_t nh,
                        err_stats *e, int *roi_diff)
{
    double K[9];
    intrinsics_to_array(&cam->intrinsics, K);
    double newK[9];
    int roi[4];
    shim_optimal_new_camera_matrix(K, cam->distortion.coeffs, (int)cam->distortion.count,
                                   (int)cam->image_width, (int)cam->image_height, alpha, (int)nw,
                                   (int)nh, newK, roi);
    camproj_intrinsics k;
    camproj_roi r;
    CK_OK(camproj_new_intrinsics_alpha(cam, alpha, nw, nh, &k, &r));
    err_add(e, rel(k.fx, newK[0]));
    err_add(e, rel(k.fy, newK[4]));
    err_add(e, rel(k.cx, newK[2]));
    err_add(e, rel(k.cy, newK[5]));
    ck_assert(k.skew == 0 && newK[1] == 0);
    int d = abs(r.x - roi[0]);
    d = d > abs(r.y - roi[1]) ? d : abs(r.y - roi[1]);
    d = d > abs(r.width - roi[2]) ? d : abs(r.width - roi[2]);
    d = d > abs(r.height - roi[3]) ? d : abs(r.height - roi[3]);
    if (d > *roi_diff)
        *roi_diff = d;
}

START_TEST(alpha_vs_opencv)
{
    err_stats e = err_begin("new intrinsics (alpha) vs cv::getOptimalNewCameraMatrix, relative");
    int roi_diff = 0;
    static const double alphas[] = {0, 0.25, 0.5, 0.8, 1};
    camproj_camera sample = sample_camera();
    test_rng rng = {2024};
    for (int c = 0; c < 12; c++) {
        camproj_camera cam = sample;
        if (c > 0) {
            /* Random mild lenses (4, 5 or 8 coefficients) on 640x480 or 1280x960. */
            static const unsigned counts[3] = {4, 5, 8};
            double coeffs[14];
            unsigned n = counts[c % 3];
            random_brown_conrady(&rng, n, coeffs);
            coeffs[0] *= 0.5;
            uint32_t w = c % 2 ? 1280 : 640, h = c % 2 ? 960 : 480;
            double f = w * rng_uniform(&rng, 0.8, 1.4);
            camproj_intrinsics k = {f, f * rng_uniform(&rng, 0.98, 1.02), 0,
                                    w / 2.0 + rng_uniform(&rng, -20, 20),
                                    h / 2.0 + rng_uniform(&rng, -20, 20)};
            camproj_distortion d;
            CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, coeffs, n, &d));
            CK_OK(camproj_camera_init_perspective(&k, NULL, &d, w, h, &cam));
        }
        for (size_t a = 0; a < sizeof alphas / sizeof alphas[0]; a++) {
            check_alpha(&cam, alphas[a], 0, 0, &e, &roi_diff);
            check_alpha(&cam, alphas[a], 800, 600, &e, &roi_diff);
        }
    }
    ERR_CHECK(e, TOL_NEW_CAMERA_RELATIVE);
    fprintf(stderr, "  valid ROI: largest difference from OpenCV %d px (bound %d)\n", roi_diff,
            TOL_NEW_CAMERA_ROI_PX);
    ck_assert_int_le(roi_diff, TOL_NEW_CAMERA_ROI_PX);
}
END_TEST

/* Without distortion every alpha gives back K, and the whole image is valid. */
START_TEST(alpha_identities)
{
    camproj_intrinsics k = {600, 610, 0, 320.5, 239.5};
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&k, NULL, NULL, 640, 480, &cam));
    for (double alpha = 0; alpha <= 1.0; alpha += 0.25) {
        camproj_intrinsics n;
        camproj_roi r;
        CK_OK(camproj_new_intrinsics_alpha(&cam, alpha, 0, 0, &n, &r));
        /* OpenCV 4's samples span [0, w]; the new image spans w - 1 pixel steps: K shrinks by
         * (w - 1) / w about the origin, the whole image stays valid. */
        ck_assert(rel(n.fx, k.fx * 639 / 640) < 1e-12 && rel(n.fy, k.fy * 479 / 480) < 1e-12);
        ck_assert(rel(n.cx, k.cx * 639 / 640) < 1e-12 && rel(n.cy, k.cy * 479 / 480) < 1e-12);
        ck_assert(r.x == 0 && r.y == 0 && r.width == 639 && r.height == 479);
    }
    /* Alpha 0 keeps only valid pixels: its ROI is (nearly) the whole image; alpha 1 keeps
     * every source pixel, so barrel distortion leaves invalid corners. */
    camproj_camera s = sample_camera();
    camproj_intrinsics k0, k1;
    camproj_roi r0, r1;
    CK_OK(camproj_new_intrinsics_alpha(&s, 0, 0, 0, &k0, &r0));
    CK_OK(camproj_new_intrinsics_alpha(&s, 1, 0, 0, &k1, &r1));
    ck_assert(k1.fx < k0.fx);
    ck_assert(r0.width >= 630 && r0.height >= 470);
    ck_assert(r1.width < r0.width && r1.height < r0.height);
}
END_TEST

START_TEST(balance_vs_opencv)
{
    err_stats e = err_begin("new intrinsics (balance) vs cv::fisheye estimate, fx = fy");
    err_stats ea = err_begin("new intrinsics (balance) vs cv::fisheye estimate, fx != fy");
    test_rng rng = {77};
    for (int c = 0; c < 12; c++) {
        double D[4];
        random_kannala_brandt(&rng, D);
        camproj_distortion d;
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, D, 4, &d));
        /* A real fisheye whose lens still covers the image's edge midpoints: at most 85% of
         * the distorted radius the model is valid to (some random lenses fold early). */
        double f =
            680 / (0.85 * fmin(test_valid_distorted_radius(&d), 1.3)) * rng_uniform(&rng, 1, 1.3);
        /* Even cameras have square pixels, odd ones fx != fy (see tolerances.h). */
        bool square = c % 2 == 0;
        double aspect_jitter = square ? 1.0 : rng_uniform(&rng, 0.98, 1.02);
        camproj_intrinsics k = {f, f * aspect_jitter, 0, 640 + rng_uniform(&rng, -20, 20),
                                480 + rng_uniform(&rng, -20, 20)};
        camproj_camera cam;
        CK_OK(camproj_camera_init_perspective(&k, NULL, &d, 1280, 960, &cam));
        camproj_mat3 R;
        CK_OK(camproj_rotation_from_rvec(rng_rvec(&rng, 0.1), &R));
        double K[9], Ra[9], P[9];
        intrinsics_to_array(&k, K);
        mat3_to_array(&R, Ra);
        static const double balances[] = {0, 0.3, 1};
        for (int b = 0; b < 3; b++) {
            for (int variant = 0; variant < 4; variant++) {
                const camproj_mat3 *rot = variant & 1 ? &R : NULL;
                double fov = variant & 2 ? 1.3 : 1.0;
                uint32_t nw = variant == 3 ? 800 : 0, nh = variant == 3 ? 600 : 0;
                shim_fisheye_new_camera_matrix(K, D, 1280, 960, rot ? Ra : NULL, balances[b],
                                               (int)nw, (int)nh, fov, P);
                camproj_intrinsics n;
                const camproj_balance_options o = {rot, balances[b], fov, nw, nh};
                CK_OK(camproj_new_intrinsics_balance(&cam, &o, &n));
                err_stats *t = square ? &e : &ea;
                err_add(t, rel(n.fx, P[0]));
                err_add(t, rel(n.fy, P[4]));
                err_add(t, rel(n.cx, P[2]));
                err_add(t, rel(n.cy, P[5]));
            }
        }
    }
    ERR_CHECK(e, TOL_NEW_CAMERA_FISHEYE_SQUARE);
    ERR_CHECK(ea, TOL_NEW_CAMERA_FISHEYE_ANISOTROPIC);
}
END_TEST

START_TEST(bad_input)
{
    camproj_camera cam = sample_camera();
    camproj_intrinsics k;
    camproj_roi r;
    CK_STATUS(camproj_new_intrinsics_alpha(NULL, 0.5, 0, 0, &k, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_new_intrinsics_alpha(&cam, 0.5, 0, 0, NULL, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_new_intrinsics_alpha(&cam, NAN, 0, 0, &k, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_new_intrinsics_alpha(&cam, 1.5, 0, 0, &k, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_new_intrinsics_alpha(&cam, 0.5, 800, 0, &k, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    const camproj_balance_options negative = {NULL, -0.1, 1, 0, 0};
    CK_STATUS(camproj_new_intrinsics_balance(&cam, &negative, &k), CAMPROJ_ERROR_INVALID_ARGUMENT);
    const camproj_balance_options below = {NULL, 0.5, -1, 0, 0};
    CK_STATUS(camproj_new_intrinsics_balance(&cam, &below, &k), CAMPROJ_ERROR_INVALID_ARGUMENT);
    const camproj_balance_options infinite = {NULL, 0.5, INFINITY, 0, 0};
    CK_STATUS(camproj_new_intrinsics_balance(&cam, &infinite, &k), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_mat3 bad = {{{1, 0, 0}, {0, NAN, 0}, {0, 0, 1}}};
    const camproj_balance_options nan_rotation = {&bad, 0.5, 1, 0, 0};
    CK_STATUS(camproj_new_intrinsics_balance(&cam, &nan_rotation, &k),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    /* fov_scale 0 is 1 (zero-initialised is the default), as NULL options are. */
    camproj_intrinsics k0, k1, knull;
    const camproj_balance_options zero_scale = {NULL, 0.5, 0, 0, 0}, one_scale = {NULL, 0.5, 1, 0, 0};
    CK_OK(camproj_new_intrinsics_balance(&cam, &zero_scale, &k0));
    CK_OK(camproj_new_intrinsics_balance(&cam, &one_scale, &k1));
    ck_assert(memcmp(&k0, &k1, sizeof k0) == 0);
    const camproj_balance_options zeroed = {0};
    CK_OK(camproj_new_intrinsics_balance(&cam, &zeroed, &k0));
    CK_OK(camproj_new_intrinsics_balance(&cam, NULL, &knull));
    ck_assert(memcmp(&k0, &knull, sizeof k0) == 0);
    camproj_camera nosize = cam;
    nosize.image_width = 0;
    CK_STATUS(camproj_new_intrinsics_alpha(&nosize, 0.5, 0, 0, &k, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_camera zero_f = cam;
    zero_f.intrinsics.fx = 0;
    CK_STATUS(camproj_new_intrinsics_alpha(&zero_f, 0.5, 0, 0, &k, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_camera affine;
    CK_OK(camproj_camera_init_orthographic(100, 100, 320, 240, NULL, 640, 480, &affine));
    CK_STATUS(camproj_new_intrinsics_alpha(&affine, 0.5, 0, 0, &k, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    /* A lens that folds back inside the image: its corners have no valid ray. */
    camproj_intrinsics kk = {300, 300, 0, 320, 240};
    double fold[5] = {-0.5, 0, 0, 0, 0};
    camproj_distortion d;
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, fold, 5, &d));
    camproj_camera folding;
    CK_OK(camproj_camera_init_perspective(&kk, NULL, &d, 640, 480, &folding));
    k.fx = 12345;
    CK_STATUS(camproj_new_intrinsics_alpha(&folding, 0.5, 0, 0, &k, &r),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert(strstr(camproj_last_error_message(), "cannot be undistorted") != NULL);
    ck_assert(k.fx == 12345); /* nothing written on failure */
}
END_TEST

int main(void)
{
    Suite *s = suite_create("new_camera");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, alpha_vs_opencv);
    tcase_add_test(tc, alpha_identities);
    tcase_add_test(tc, balance_vs_opencv);
    tcase_add_test(tc, bad_input);
    tcase_set_timeout(tc, 60);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
