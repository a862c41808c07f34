/**
 * @file camproj/stereo.h
 * @brief Stereo rectification, as cv::stereoRectify computes it (Bouguet's method): the
 *        rotations that make two cameras' image rows (or columns) line up, their new
 *        projection matrices, the disparity-to-depth matrix and the valid regions.
 *
 * The two cameras are perspective cameras (image plane in front) with the same image size,
 * both with no or Brown-Conrady distortion (cv::stereoRectify) or both Kannala-Brandt
 * (cv::fisheye::stereoRectify: the new intrinsics of each from
 * camproj_new_intrinsics_balance, the smaller focal length, horizontal pairs only; the
 * wide-angle lenses are refused, see camproj_stereo_rectify()); only
 * their intrinsics, lens and size are used. `relative` is the pose of the second camera relative to
 * the first, as cv::stereoRectify's R and T: X_2 = R X_1 + T (world units of T). Each camera is
 * turned half of R, then both about the axis that aligns the baseline with x (horizontal stereo,
 * |T_x| >= |T_y| after the half turn) or y (vertical stereo).
 *
 * The choices are OpenCV 4.6's: the new focal length is the mean of the two cameras' focal
 * lengths across the baseline (fy for horizontal stereo), scaled by the new size; each
 * principal point puts the mean of the undistorted, rotated corner pixel centres at the
 * image centre ((w - 1) / 2, (h - 1) / 2); alpha's scale and the valid regions come from
 * a 9 x 9 grid over the source border.
 *
 * The rectified images come from the existing maps and undistorters: camera k with
 * rectification R_k and the new intrinsics K_k (P_k's left 3x3, zero skew). Source points
 * are undistorted with camproj's converged solver, where OpenCV stops after a fixed number
 * of iterations, so the new matrices agree with OpenCV's to the precision OpenCV's
 * undistortion reaches. A sample the lens model cannot undistort (a lens that folds back
 * inside the image) is an INVALID_ARGUMENT naming it.
 *
 * Thread-safety: a pure function, safe from any thread.
 */
#ifndef CAMPROJ_STEREO_H
#define CAMPROJ_STEREO_H

#include <stdbool.h>
#include <stdint.h>

#include "camproj/camera.h"
#include "camproj/new_camera.h"
#include "camproj/pose.h"
#include "camproj/status.h"
#include "camproj/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Options of camproj_stereo_rectify(). A zero-initialised struct is the default, and
 *  the default is OpenCV's: zero disparity, no alpha scaling, the source size. */
typedef struct camproj_stereo_options {
    /** False (the default): both cameras get the same principal point, so that a point at
     *  infinity has zero disparity (cv::CALIB_ZERO_DISPARITY, OpenCV's default flag).
     *  True: only the coordinate along the baseline is shared (OpenCV without the flag). */
    bool nonzero_disparity;
    /** False (the default): no scaling, the focal length as it is (OpenCV's alpha = -1).
     *  True: scale by `alpha`, which must then be in [0, 1]: 0 keeps only valid pixels in
     *  both rectified images, 1 keeps every source pixel, values between blend the two.
     *  A non-zero alpha without use_alpha is refused (it would be ignored). */
    bool use_alpha;
    double alpha;
    /** The rectified images' size; 0 x 0 for the source size. */
    uint32_t new_width, new_height;
    /** Kannala-Brandt pairs (cv::fisheye::stereoRectify; alpha is not used): `balance` in
     *  [0, 1] as camproj_new_intrinsics_balance (0, the default, fills the image), and
     *  `fov_scale` > 0 (0 means 1). */
    double balance, fov_scale;
} camproj_stereo_options;

/** A zero-initialised struct: OpenCV's defaults. */
CAMPROJ_API camproj_stereo_options camproj_stereo_options_default(void);

typedef struct camproj_stereo_rectification {
    /** Rectification rotations: a ray of camera k in its own frame to the rectified one. */
    camproj_mat3 R1, R2;
    /** New projection matrices in the first camera's rectified frame: P_k = K_k [I | b_k],
     *  with P2's baseline term f * T_rect in column 3 of row 0 (horizontal) or 1. */
    camproj_mat34 P1, P2;
    /** The new intrinsics (P_k's left 3x3: fx = fy, zero skew), for the maps. */
    camproj_intrinsics K1, K2;
    /** Disparity-to-depth: [x y d 1] -> homogeneous 3D point in the first rectified frame
     *  (cv::reprojectImageTo3D's Q). */
    camproj_mat4 Q;
    /** Each rectified image's rectangle of valid pixels (computed for every alpha); for a
     *  fisheye pair whose source border leaves the lens's valid domain (corners outside
     *  the image circle), empty (0 x 0): no such rectangle is known. */
    camproj_roi roi1, roi2;
    /** True when the baseline is vertical (rows of the first camera are columns). */
    bool vertical;
} camproj_stereo_rectification;

/**
 * Rectifies the pair `first`, `second` with `relative` (the second camera's pose from the
 * first's frame; T must not be zero). `options` may be NULL for the defaults. R1 and R2
 * depend on T's direction only, whatever its length; P2 and Q carry its length.
 *
 * Every pair cv::stereoRectify rectifies is rectified, an in-plane roll of 180 degrees (a
 * camera mounted upside down) and a baseline far off the x axis included; where the
 * rectified border encloses no rectangle (rolls of about 45 degrees or more), the valid
 * regions are empty (0 x 0), as OpenCV's are.
 *
 * Fails with INVALID_ARGUMENT (nothing written) on, and only on:
 * - invalid cameras, cameras that are not perspective with the image plane in front, or
 *   without an image size, or of two sizes;
 * - a lens other than none or brown_conrady for both (cv::stereoRectify) or kannala_brandt
 *   for both (cv::fisheye::stereoRectify): the wide-angle lenses (unified,
 *   extended_unified, double_sphere, fov, mei, fisheye624, thin_prism_fisheye) are refused,
 *   as are mixed pairs;
 * - a vertical fisheye pair (OpenCV's fisheye method lays the baseline on x only);
 * - a corner pixel the lens cannot undistort (a lens that folds back inside the image);
 * - a non-rigid `relative`, a non-finite or zero T, or a T so short that the rectified
 *   baseline has no finite inverse (Q), or so long that it overflows P2;
 * - rectified cameras of no positive focal length (an alpha scale that collapses);
 * - invalid options, and a new size above INT32_MAX (the regions are int32).
 */
CAMPROJ_API camproj_status camproj_stereo_rectify(const camproj_camera *first,
                                                  const camproj_camera *second,
                                                  const camproj_extrinsics *relative,
                                                  const camproj_stereo_options *options,
                                                  camproj_stereo_rectification *out);

#ifdef __cplusplus
}
#endif

#endif
