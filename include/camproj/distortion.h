/**
 * @file camproj/distortion.h
 * @brief Lens distortion models in OpenCV's conventions, their valid domain, and the
 *        distortion / iterative undistortion of normalised image points.
 *
 * Normalised image coordinates are (x/z, y/z) of a point in the camera frame, before the
 * intrinsic matrix is applied (OpenCV's x', y'). Distortion maps ideal normalised points to
 * distorted ones; undistortion inverts it with Newton's method.
 *
 * Models and coefficient order (exactly OpenCV's):
 * - ::CAMPROJ_DISTORTION_BROWN_CONRADY, 4, 5, 8, 12 or 14 coefficients
 *   k1, k2, p1, p2 [, k3 [, k4, k5, k6 [, s1, s2, s3, s4 [, tau_x, tau_y]]]]:
 *   radial (k1..k3 over 1 + k4 r^2 + k5 r^4 + k6 r^6, the rational model), tangential
 *   (p1, p2), thin prism (s1..s4) and a tilted sensor (tau_x, tau_y, radians), as
 *   cv::projectPoints.
 * - ::CAMPROJ_DISTORTION_KANNALA_BRANDT, 4 coefficients k1..k4, as cv::fisheye:
 *   theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8), theta the
 *   angle from the optical axis (so valid up to 90 degrees off axis, like cv::fisheye).
 *
 * Valid domain. A polynomial distortion model is only physical where it is one-to-one:
 * beyond some radius a real lens calibration usually folds back (the distorted radius
 * shrinks again), and a point there would land on the pixel of a completely different
 * ray. camproj computes, for each set of coefficients, the largest undistorted radius
 * (camproj_distortion_valid_domain()) such that the distortion map is orientation-preserving and
 * one-to-one on the whole disc below it (Jacobian determinant > 0; with tangential or prism terms,
 * a rigorous lower bound on the Jacobian's smallest singular value is used, so the radius can be
 * conservative where the radial part alone nearly folds). Points beyond it are reported as
 * ::CAMPROJ_POINT_OUT_OF_DOMAIN, by projection and by undistortion alike.
 *
 * The domain is derived from the coefficients on use (and remembered per thread for the
 * last few sets of coefficients, so that per-point calls do not recompute it): it cannot
 * go stale when coefficients change, and there is no cached field for a caller to
 * overwrite.
 *
 * Thread-safety: safe. The functions only read the distortion struct.
 */
#ifndef CAMPROJ_DISTORTION_H
#define CAMPROJ_DISTORTION_H

#include "camproj/status.h"
#include "camproj/types.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CAMPROJ_MAX_DISTORTION_COEFFS 14

typedef enum camproj_distortion_model {
    CAMPROJ_DISTORTION_NONE = 0,
    CAMPROJ_DISTORTION_BROWN_CONRADY = 1,  /**< OpenCV's default model (cv::projectPoints) */
    CAMPROJ_DISTORTION_KANNALA_BRANDT = 2, /**< OpenCV's fisheye model (cv::fisheye) */
} camproj_distortion_model;

/**
 * Distortion parameters. Build it with camproj_distortion_init() (which validates them),
 * or fill it yourself: every function validates it again. It is a plain value and may be
 * copied and changed freely.
 */
typedef struct camproj_distortion {
    camproj_distortion_model model;
    unsigned count;                               /**< coefficients in use (see file doc) */
    double coeffs[CAMPROJ_MAX_DISTORTION_COEFFS]; /**< OpenCV order; unused entries 0 */
} camproj_distortion;

/** No distortion. */
CAMPROJ_API camproj_distortion camproj_distortion_none(void);

/**
 * Builds a distortion from OpenCV-ordered coefficients and computes its valid domain.
 * `count` must be 4, 5, 8, 12 or 14 for Brown-Conrady, 4 for Kannala-Brandt, 0 for none
 * (`coeffs` may be NULL when count is 0). Non-finite coefficients or |tau| >= pi/2 give
 * INVALID_ARGUMENT.
 */
CAMPROJ_API camproj_status camproj_distortion_init(camproj_distortion_model model,
                                                   const double *coeffs, unsigned count,
                                                   camproj_distortion *out);

/**
 * The valid domain of `d`: `*valid_radius` receives the largest valid undistorted
 * normalised radius (INFINITY if unbounded; for Kannala-Brandt tan of the largest valid
 * angle), `*valid_distorted_radius` the distorted radius reached there along a pure radial
 * ray. Either pointer may be NULL. INVALID_ARGUMENT for an invalid distortion.
 */
CAMPROJ_API camproj_status camproj_distortion_valid_domain(const camproj_distortion *d,
                                                           double *valid_radius,
                                                           double *valid_distorted_radius);

/** Stopping criterion of the iterative undistortion. A zero field takes its default, so
 *  a zero-initialised struct is camproj_solver_criteria_default(). */
typedef struct camproj_solver_criteria {
    unsigned max_iterations; /**< 1..1000 Newton steps; 0: 50 */
    /** Stop when the forward residual is at most this (> 0; 0: 1e-10). Units: those of
     *  the call's input, pixels for functions taking pixels, normalised units for
     *  normalised points. A tolerance below the rounding noise of the arithmetic is raised
     *  to it (a few ulp of the target times the pixel scale: about 1e-12 px in double on
     *  the CPU, 1e-3 px in float on Vulkan), so it can always be met. */
    double tolerance;
} camproj_solver_criteria;

/** { 50 iterations, 1e-10 }: converges to full double precision for real calibrations. */
CAMPROJ_API camproj_solver_criteria camproj_solver_criteria_default(void);

/**
 * Distorts one normalised point. `*status` receives the point's outcome (OK, NONFINITE,
 * OUT_OF_DOMAIN); `*out` is NaN unless the status is OK. Returns INVALID_ARGUMENT only for
 * bad arguments (NULL pointers, invalid distortion).
 */
CAMPROJ_API camproj_status camproj_distort_normalized(const camproj_distortion *d, camproj_vec2 p,
                                                      camproj_vec2 *out,
                                                      camproj_point_status *status);

/**
 * Undistorts one distorted normalised point by Newton's method, staying inside the valid
 * domain. `criteria` may be NULL for camproj_solver_criteria_default(); its tolerance is
 * in normalised units here. `*status`: OK, NONFINITE, OUT_OF_DOMAIN (the point lies beyond
 * the image of the valid domain) or NOT_CONVERGED. `iterations` may be NULL.
 */
CAMPROJ_API camproj_status camproj_undistort_normalized(const camproj_distortion *d, camproj_vec2 p,
                                                        const camproj_solver_criteria *criteria,
                                                        camproj_vec2 *out,
                                                        camproj_point_status *status,
                                                        unsigned *iterations);

#ifdef __cplusplus
}
#endif

#endif
