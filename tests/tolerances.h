/* Every numerical tolerance of the test suite, with the reason it is that number. */
#ifndef CAMPROJ_TESTS_TOLERANCES_H
#define CAMPROJ_TESTS_TOLERANCES_H

/* CPU reference vs cv::projectPoints / cv::fisheye::projectPoints. Both evaluate the same
 * formulas in double precision; only the order of operations differs, which moves a
 * ~1000 px coordinate by a few ulp (~1e-13 px). The bound, four decades above that. */
#define TOL_PROJECT_VS_OPENCV_PX 1e-9

/* distort -> undistort round trip in double over the valid domain, pixels. Newton's method
 * converges quadratically, so with the default criterion (1e-10 px) the residual is at
 * rounding level; the bound allows the conditioning of strong distortion near the edge. */
#define TOL_ROUNDTRIP_PX 1e-9

/* Same round trip for normalised coordinates (a 1000 px focal length makes this 1e-9 px). */
#define TOL_ROUNDTRIP_NORMALIZED 1e-12

/* camproj vs cv::undistortPoints / cv::fisheye::undistortPoints where OpenCV converges.
 * OpenCV stops its fixed-point iteration at its own criterion (we ask for 1e-12 px, but it
 * only converges linearly), so agreement is bounded by how far OpenCV got. */
#define TOL_UNDISTORT_VS_OPENCV_PX 1e-6

/* A point counts as converged for OpenCV when reprojecting its answer lands within this
 * of the input pixel. */
#define TOL_OPENCV_CONVERGED_PX 1e-8

/* Rotation matrices / vectors against cv::Rodrigues and identities of unit-norm entries:
 * a few ulp of numbers of size ~1, with headroom for sin/cos implementations. */
#define TOL_ROTATION 1e-12

/* Rotation vectors near 0 and pi: the conversion must keep full relative precision of the
 * angle (1e-9 relative at theta = 1e-10 would still be 1e-19 absolute). */
#define TOL_ROTATION_RELATIVE 1e-9

/* Products and inverses of 4x4 transforms with entries up to ~100: relative to the largest
 * entry, Gaussian elimination with pivoting loses at most a few digits. */
#define TOL_MATRIX_RELATIVE 1e-12

/* decomposeProjectionMatrix: RQ by Givens (OpenCV) vs Gram-Schmidt (camproj) on matrices
 * with entries ~1e3; relative agreement of K, R and the centre. */
#define TOL_DECOMPOSE_RELATIVE 1e-9

/* Projection through P = K [R | t] vs the camera pipeline, pixels (no distortion). */
#define TOL_PMATRIX_PX 1e-9

/* Weak perspective: the measured error must not exceed the a-priori bound; both are sums of
 * a few products, so rounding can only add ulps. */
#define TOL_BOUND_SLACK 1e-12

/* Unprojection round trips in world units (scenes of a few metres). */
#define TOL_UNPROJECT_WORLD 1e-9

#endif
