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
 * Wide-angle models, which map the camera-frame ray (X, Y, Z) itself, so that a
 * perspective camera with one of them sees points beyond 90 degrees off axis (Z <= 0)
 * inside its valid domain. Each gives the distorted normalised point (x_d, y_d) that the
 * intrinsics turn into pixels (u = fx x_d + skew y_d + cx, v = fy y_d + cy), with
 * r^2 = X^2 + Y^2 and d = |(X, Y, Z)|:
 * - ::CAMPROJ_DISTORTION_UNIFIED (UCM, Basalt's "ucm"), 1 coefficient alpha in [0, 1]:
 *   (X, Y) / (alpha d + (1 - alpha) Z). Valid where Z > -w d, w = alpha / (1 - alpha) for
 *   alpha <= 1/2, (1 - alpha) / alpha above. (The xi form of Mei and Kalibr is alpha =
 *   xi / (1 + xi) with focal lengths divided by 1 + xi, or ::CAMPROJ_DISTORTION_MEI.)
 * - ::CAMPROJ_DISTORTION_EXTENDED_UNIFIED (EUCM, Khomutenko et al. 2016), alpha in
 *   [0, 1], beta > 0: (X, Y) / (alpha rho + (1 - alpha) Z), rho^2 = beta r^2 + Z^2. Valid
 *   where Z > -w rho (w as UCM's).
 * - ::CAMPROJ_DISTORTION_DOUBLE_SPHERE (Usenko et al. 2018), xi in (-1, 1), alpha in
 *   [0, 1]: with Z' = xi d + Z and d2 = |(X, Y, Z')|, (X, Y) / (alpha d2 + (1 - alpha) Z').
 *   Valid where the second sphere's point (X, Y, Z') lies inside UCM's cone, that is for
 *   rays at an angle theta from the axis with cos(theta) > -xi (1 - w1^2) -
 *   w1 sqrt(1 - xi^2 (1 - w1^2)), w1 as UCM's w (camproj_distortion_valid_angle()). The
 *   cone Z > -w2 d, w2 = (w1 + xi) / sqrt(2 w1 xi + xi^2 + 1), that Usenko et al. 2018
 *   publish is this edge only at xi = 0: for xi = -0.9, alpha = 0.1 it admits a ray 45
 *   degrees off axis that lies outside; for xi = 0.9, alpha = 0.9 it excludes a ray at 150
 *   degrees that camproj projects.
 * - ::CAMPROJ_DISTORTION_FOV (Devernay and Faugeras 2001), w in (0, pi) radians: the
 *   distorted radius atan2(2 tan(w/2) r, Z) / w along (X, Y) / r (for Z > 0 the classic
 *   atan(2 r_u tan(w/2)) / w of the normalised radius r_u). Valid for every ray but the
 *   one straight back.
 * - ::CAMPROJ_DISTORTION_MEI (Mei and Rives 2007, cv::omnidir, Kalibr's "omni"), 5
 *   coefficients xi, k1, k2, p1, p2 with xi >= 0: m = (X, Y) / (Z + xi d), then
 *   Brown-Conrady's k1 k2 p1 p2 on m. Valid where Z > -min(xi, 1/xi) d and m lies in
 *   Brown-Conrady's own valid disc.
 * - ::CAMPROJ_DISTORTION_FISHEYE624 (Project Aria's Fisheye624, COLMAP's
 *   RAD_TAN_THIN_PRISM_FISHEYE), 12 coefficients k0..k5, p0, p1, s0..s3: with theta the
 *   angle from the axis, e = theta (X, Y) / r, p = e (1 + k0 theta^2 + .. + k5 theta^12),
 *   then x_d = p_x + 2 p1 p_x p_y + p0 (s + 2 p_x^2) + s0 s + s1 s^2 and y_d = p_y +
 *   2 p0 p_x p_y + p1 (s + 2 p_y^2) + s2 s + s3 s^2, s = |p|^2.
 * - ::CAMPROJ_DISTORTION_THIN_PRISM_FISHEYE (COLMAP's THIN_PRISM_FISHEYE), 8 coefficients
 *   k1, k2, p1, p2, k3, k4, sx1, sy1: with e as above and s = theta^2,
 *   x_d = e_x (1 + k1 s + k2 s^2 + k3 s^3 + k4 s^4) + 2 p1 e_x e_y + p2 (s + 2 e_x^2) +
 *   sx1 s, and y_d likewise with p1 (s + 2 e_y^2) + 2 p2 e_x e_y + sy1 s.
 * The two fisheye models are valid up to the first angle (at most 180 degrees) where their
 * map stops being one-to-one, found as for Brown-Conrady below.
 *
 * A pixel of a wide-angle lens may see a ray behind the camera's plane (Z <= 0): it has
 * no normalised coordinates and no point at a positive depth Z, so undistortion and
 * unprojection (which work in those) report it as ::CAMPROJ_POINT_BEHIND_CAMERA. Under
 * weak perspective the ray is (x, y, 1) of the flattened point, and points with Z <= 0
 * are behind the camera as for every lens.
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

#include <stdbool.h>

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
    CAMPROJ_DISTORTION_UNIFIED = 3,            /**< UCM: alpha */
    CAMPROJ_DISTORTION_EXTENDED_UNIFIED = 4,   /**< EUCM: alpha, beta */
    CAMPROJ_DISTORTION_DOUBLE_SPHERE = 5,      /**< double sphere: xi, alpha */
    CAMPROJ_DISTORTION_FOV = 6,                /**< field of view: w (radians) */
    CAMPROJ_DISTORTION_MEI = 7,                /**< Mei / cv::omnidir: xi, k1, k2, p1, p2 */
    CAMPROJ_DISTORTION_FISHEYE624 = 8,         /**< k0..k5, p0, p1, s0..s3 */
    CAMPROJ_DISTORTION_THIN_PRISM_FISHEYE = 9, /**< k1 k2 p1 p2 k3 k4 sx1 sy1 */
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

/** The model's name as the tool, the Python module, the calibration readers and every
 *  message spell it: "none", "brown_conrady", "kannala_brandt", "unified",
 *  "extended_unified", "double_sphere", "fov", "mei", "fisheye624", "thin_prism_fisheye";
 *  "unknown" for another value. Never NULL; static storage. */
CAMPROJ_API const char *camproj_distortion_model_name(camproj_distortion_model model);

/** The model named `name` (camproj_distortion_model_name()'s spelling) into `*out`:
 *  true if known, else false and `*out` untouched. */
CAMPROJ_API bool camproj_distortion_model_parse(const char *name, camproj_distortion_model *out);

/** The fixed coefficient count of `model`: 0 for none, for Brown-Conrady (whose count is
 *  4, 5, 8, 12 or 14) and for an unknown value. */
CAMPROJ_API unsigned camproj_distortion_model_count(camproj_distortion_model model);

/** No distortion. */
CAMPROJ_API camproj_distortion camproj_distortion_none(void);

/**
 * Builds a distortion from OpenCV-ordered coefficients and computes its valid domain.
 * `count` must be 4, 5, 8, 12 or 14 for Brown-Conrady, 4 for Kannala-Brandt, 0 for none
 * (`coeffs` may be NULL when count is 0), and for the wide-angle models the count listed
 * above (UCM 1, EUCM 2, double sphere 2, FOV 1, Mei 5, Fisheye624 12, thin-prism fisheye
 * 8). Non-finite coefficients, |tau| >= pi/2 or a wide-angle parameter outside its range
 * give INVALID_ARGUMENT naming the coefficient.
 */
CAMPROJ_API camproj_status camproj_distortion_init(camproj_distortion_model model,
                                                   const double *coeffs, unsigned count,
                                                   camproj_distortion *out);

/**
 * The valid domain of `d`: `*valid_radius` receives the largest valid undistorted
 * normalised radius (INFINITY if unbounded or if the domain reaches 90 degrees; for
 * Kannala-Brandt and the wide-angle models tan of the largest valid angle),
 * `*valid_distorted_radius` the distorted radius reached at the domain's edge along a pure
 * radial ray (INFINITY if unbounded). Either pointer may be NULL. INVALID_ARGUMENT for an invalid distortion.
 */
CAMPROJ_API camproj_status camproj_distortion_valid_domain(const camproj_distortion *d,
                                                           double *valid_radius,
                                                           double *valid_distorted_radius);

/**
 * The largest angle from the optical axis (radians, in (0, pi]) of a ray inside the valid
 * domain of `d`: pi/2 without distortion and for Brown-Conrady (which work on normalised
 * points; its disc of valid_radius lies inside), the edge of the domain for the others.
 * A ray at exactly this angle is outside. INVALID_ARGUMENT for an invalid distortion.
 */
CAMPROJ_API camproj_status camproj_distortion_valid_angle(const camproj_distortion *d,
                                                          double *max_angle);

/** Stopping criterion of the iterative undistortion. A zero field takes its default, so
 *  a zero-initialised struct is camproj_solver_options_default(). */
typedef struct camproj_solver_options {
    unsigned max_iterations; /**< 1..1000 Newton steps; 0: 50 */
    /** Stop when the forward residual is at most this (> 0; 0: 1e-10). Units: those of
     *  the call's input, pixels for functions taking pixels, normalised units for
     *  normalised points. A tolerance below the rounding noise of the arithmetic is raised
     *  to it (a few ulp of the target times the pixel scale: about 1e-12 px in double on
     *  the CPU, 1e-3 px in float on Vulkan), so it can always be met. */
    double tolerance;
} camproj_solver_options;

/** { 50 iterations, 1e-10 }: converges to full double precision for real calibrations. */
CAMPROJ_API camproj_solver_options camproj_solver_options_default(void);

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
 * domain. `criteria` may be NULL for camproj_solver_options_default(); its tolerance is
 * in normalised units here. `*status`: OK, NONFINITE, OUT_OF_DOMAIN (the point lies beyond
 * the image of the valid domain), NOT_CONVERGED, or for a wide-angle lens BEHIND_CAMERA
 * (the point's ray has no normalised point: see above). `iterations` may be NULL.
 */
CAMPROJ_API camproj_status camproj_undistort_normalized(const camproj_distortion *d, camproj_vec2 p,
                                                        const camproj_solver_options *criteria,
                                                        camproj_vec2 *out,
                                                        camproj_point_status *status,
                                                        unsigned *iterations);

#ifdef __cplusplus
}
#endif

#endif
