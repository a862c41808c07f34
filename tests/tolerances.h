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

/* cv::getOptimalNewCameraMatrix vs camproj, relative. Both undistort the same 81 samples
 * of the image, but cv::undistortPoints stops after 5 fixed-point iterations where camproj
 * converges to 1e-10 px; that residue, not rounding, sets this bound (measured 3.1e-5). */
#define TOL_NEW_CAMERA_RELATIVE 1e-4

/* cv::fisheye::estimateNewCameraMatrixForUndistortRectify converges fully (Newton), so
 * for square pixels (fx = fy) the two agree to rounding... */
#define TOL_NEW_CAMERA_FISHEYE_SQUARE 1e-12

/* ...but for fx != fy OpenCV 4.6 moves the edge midpoints to square pixels and not the
 * centre of mass the same way (camproj scales both), which shifts its answer by a few
 * 1e-4 relative per percent of aspect difference (measured 1.26e-3 at |fx/fy - 1| <= 2%).
 * Agreement then only shows the semantics are the same otherwise. */
#define TOL_NEW_CAMERA_FISHEYE_ANISOTROPIC 3e-3

/* The valid-pixel rectangle is rounded to whole pixels from those slightly different
 * rectangles, so a field may land one pixel apart. */
#define TOL_NEW_CAMERA_ROI_PX 1

/* CPU maps vs cv::initUndistortRectifyMap (and the fisheye one): both compute in double
 * and store float32, so they agree to the last float bit almost everywhere (measured
 * 3.7e-9 px Brown-Conrady, 1.9e-6 px fisheye); the bound. */
#define TOL_MAP_VS_OPENCV_PX 1e-3
/* The map's vectorised row kernel against the per-point path, relative to 1 + |pixel|: the
 * map is float (half an ulp is 6e-8 relative) and the two double formulations of the ray
 * differ by a few 1e-16. */
#define TOL_MAP_ROW_KERNEL_REL 1e-6
/* Remap against cv::remap on maps on OpenCV's 1/32-pixel grid (where its fixed-point
 * tables are exact): integer pixels may differ by one level (OpenCV rounds 15-bit
 * fixed-point weights, camproj rounds float32 sums), float pixels by float rounding of a
 * 16-tap sum, relative to the image's largest magnitude. */
#define TOL_REMAP_LEVELS         1
#define TOL_REMAP_FLOAT_RELATIVE 1e-3
/* Bilinear interpolation reproduces a linear ramp exactly, up to float32 rounding of the
 * weights and sums (values up to 1e3: a few ulp of 1e3). */
#define TOL_REMAP_RAMP 1e-3
/* A real photograph undistorted by camproj and by cv::undistort: their maps agree to
 * 1e-3 px (TOL_MAP_VS_OPENCV_PX), then OpenCV quantises positions to 1/32 px, which moves
 * a value by up to |gradient| / 64: one level, plus one for rounding, on all but the
 * sharpest edges. Bounds: the worst value and the share of values more than 1 level off
 * (measured on left01..03: 3 levels, 0.26%). */
#define TOL_UNDISTORT_PHOTO_MAX_LEVELS      4
#define TOL_UNDISTORT_PHOTO_FRACTION_OVER_1 0.005

/* Vulkan (float32) against the CPU reference (float64), pixels, for points inside a
 * 4000 x 3000 image with focal lengths of 1800-3000 px. A float carries 24 bits: a pixel
 * coordinate near 4000 is rounded to 2.4e-4 px, so the 1e-3 px is 4 ulps of the
 * result for the whole chain (world -> camera, division, lens, K). The kernels evaluate the
 * affine maps with compensated dot products (camproj_model.h) to stay inside it: measured
 * maxima are 3.5e-4 to 9.2e-4 px for every model... */
#define TOL_GPU_PROJECT_PX 1e-3
/* Fisheye undistortion far off the axis, compared as the angle of the ray: near 90
 * degrees the normalised radius tan(theta) explodes, so radii are no fair measure; a
 * pixel of 1e-3 px at f = 400 px is 2.5e-6 rad, and float's theta near 1.5 rad has an
 * ulp of 1.2e-7 rad, which cp_tan's few ulp and the solver's residual floor multiply. */
#define TOL_GPU_FISHEYE_ANGLE_RAD 2e-6 /* measured 3.5e-7 on lavapipe */

/* ...except the corners of a wide-angle (f = 1800 px, corner radius 1.4) lens with all 14
 * coefficients including the tilted sensor, where the 12-term polynomial and the tilt
 * homography magnify float rounding to 1.16e-3 px (4.8 ulps). That one case is held to
 * 6 ulps of a 4000 px coordinate; see docs/architecture.md, "Precision of the Vulkan backend". */
#define TOL_GPU_PROJECT_TILT_WIDE_PX 1.5e-3

/* Strong wide-angle lenses (test_vulkan_models.c, strong_wide_angle_lenses): 14
 * coefficients several times larger than typical calibrations, a tilted sensor and
 * corner radii near 2, where the float polynomial's terms cancel. Inside the image
 * and in its outer 10% band with 2% beyond the edges; and the undistortion's backward
 * error over both. */
#define TOL_GPU_STRONG_LENS_PX          4e-3 /* measured 2.65e-3 on lavapipe */
#define TOL_GPU_STRONG_LENS_BAND_PX     6e-3 /* measured 4.29e-3 */
#define TOL_GPU_STRONG_LENS_BACKWARD_PX 6e-3 /* measured 4.52e-3 */

/* GPU maps vs CPU maps, pixels, for sources inside the camera's image. A map is a
 * projection of every pixel's ray, so the projection's float floor applies; a map samples
 * every pixel up to the extreme corners (13 million at 5000 x 3500), and its worst tail
 * reaches 1.02e-3 px (4.2 ulps at 4000 px). Remap, the map's user, needs far less: a
 * thousandth of a pixel moves an 8-bit bilinear result by at most 0.26 levels. */
#define TOL_GPU_MAP_PX 1.5e-3
/* Remap and undistorters, GPU against CPU: both interpolate with exact float weights,
 * summed in another order, so an integer pixel may round one level apart; the fused
 * kernel's float positions (within TOL_GPU_MAP_PX) move a value by |gradient| * 1.5e-3,
 * well under a level for the test images. Float pixels: relative to the largest value. */
#define TOL_GPU_REMAP_LEVELS 1
/* 16-bit undistorters: where the GPU computes its own map, positions differ by up to
 * TOL_GPU_MAP_PX, and the test images' steepest step (their noise, 0.2 * 65535 levels per
 * pixel) turns 1.5e-3 px into 20 levels; plus one for rounding. Measured: 2. */
#define TOL_GPU_UNDISTORT_U16_LEVELS 21
#define TOL_GPU_REMAP_FLOAT_RELATIVE 1e-5

/* Depth X_c.z from float32 arithmetic, relative to max(1, |X_w|): a few float ulp. */
#define TOL_GPU_DEPTH_RELATIVE 1e-6
/* Depth to points with the rays on the device against the host: the two backends' rays
 * (each one's unprojection) and the kernel's float32 multiply, relative to the point's
 * distance. */
#define TOL_GPU_CLOUD_RELATIVE 2e-5

/* Unprojection and undistortion on the GPU, judged by their backward error: the GPU's
 * answer reprojected by the CPU reference must land within this of the input pixel. The
 * float solver stops at its rounding floor and takes one polishing Newton step, so the
 * residual is the float evaluation noise of the forward map (the few ulps a projection
 * has, TOL_GPU_PROJECT_*), plus the rounding of the float answer itself. Measured up to
 * 1.05e-3 px for 12- and 14-coefficient lenses, 7e-4 px for the others. */
#define TOL_GPU_INVERSE_BACKWARD_PX 1.5e-3

/* The same answers compared directly with the CPU's are held to a bound from the lens's
 * conditioning (test_vulkan.c, forward_bound_px): TOL_GPU_INVERSE_BACKWARD_PX over the
 * smallest singular value of the lens Jacobian, plus output rounding. Where a lens
 * compresses the image (near a fold) a residual of 1e-3 px allows a much larger difference
 * in the solution, and both answers are equally right. This constant is used only for the
 * affine camera, which has no lens: its inverse is a fixed linear map. */
#define TOL_GPU_INVERSE_FORWARD_PX 3e-3

/* ---- the camproj tool, end to end (tests/cli) ---- */
/* `camproj project --view N` against cv::projectPoints on the same file: the bound.
 * Both evaluate the same double formulas; CSV prints 17 digits, so only rounding differs. */
#define TOL_CLI_PROJECT_VS_OPENCV_PX 1e-6
/* `camproj undistort` of a photograph against bilinear interpolation computed in double at
 * source positions from OpenCV's model: camproj keeps positions and weights in float32
 * and rounds once, so a value can only fall on the other side of a half level. */
#define TOL_CLI_UNDISTORT_VS_EXACT_LEVELS 1.0
/* ... and against cv::undistort, whose bilinear weights are quantised to 1/32 pixel: 2
 * levels wherever that quantisation costs OpenCV at most 1 level against the exact value.
 * At the chessboard's edges (about 200 levels per pixel) its up to 1/64 pixel of position
 * error is worth 3 levels (measured: cv::undistort is 3.2 levels from exact there), so
 * over every value the bound is that error plus camproj's half level. */
#define TOL_CLI_UNDISTORT_VS_OPENCV_LEVELS     2.0
#define TOL_CLI_UNDISTORT_VS_OPENCV_ANY_LEVELS 4.0

/* `camproj inspect --json` against OpenCV's maps and solvers and the models' closed forms
 * (tests/cli/inspect_check.cpp). The maximum displacement: both maps are float32, whose
 * rounding at coordinates below 4096 is 2.4e-4 px. The shares count pixel centres on either
 * side of an outline; the two sides' solvers differ by ~1e-9 px, so a share can only
 * differ by the pixels lying that close to it (measured: none). The new intrinsics
 * against cv::getOptimalNewCameraMatrix are held to TOL_NEW_CAMERA_RELATIVE. Angles: both
 * sides solve to ~1e-10 px or have closed forms (measured up to 5e-8 degrees). */
#define TOL_INSPECT_DISPLACEMENT_PX 1e-3
#define TOL_INSPECT_SHARE           2e-4
#define TOL_INSPECT_ANGLE_DEG       1e-6
/* View centres -R^T t: both sides in double from the same numbers; the JSON prints 10
 * significant digits, so the bound is that rounding, relative to the centre's size. */
#define TOL_INSPECT_CENTRE_RELATIVE 1e-9

/* Depth image -> cloud (camproj/depth_cloud.h): the rays are float32, so a point comes
 * back within float precision of its pixel centre (measured 1.7e-6 px on a 64-px wide image)
 * and its depth within a few float ulp (measured: the same float in every pixel). */
#define TOL_DEPTH_CLOUD_PX             1e-5
#define TOL_DEPTH_CLOUD_DEPTH_RELATIVE 4e-7

/* Projection Jacobians (camproj/jacobians.h). Against central differences of
 * camproj_project_points, relative to the larger of the parameter's two entries (u and v
 * rows; at least 1% of the parameter's largest entry): the truncation error h^2 f''' / 6
 * and the rounding 1e-16 |u| / h of the steps (1e-7 rad, 1e-6 lens and world units,
 * 1e-4 px) stay below this. */
#define TOL_JACOBIAN_FD_RELATIVE 1e-5
/* Against OpenCV's analytic Jacobians (cv::projectPoints, cv::fisheye::projectPoints),
 * both in double: rounding in different orders of the same formulas, relative to the
 * entry (or to 1e-6 of its row's largest, for entries near zero). */
#define TOL_JACOBIAN_OPENCV_RELATIVE 1e-8

/* Stereo rectification against cv::stereoRectify: the rotations are the same formulas in
 * double; the focal length and principal points come from undistorted corners and border
 * samples, which OpenCV undistorts as float points with 5 fixed-point iterations (camproj:
 * double, converged), so they differ by that undistortion's error (measured up to 0.013 px
 * with k1 down to -0.15 at 1000 px focal length); the regions' integer corners by one
 * pixel where a bound falls near an integer. */
#define TOL_STEREO_ROTATION  1e-12
#define TOL_STEREO_MATRIX_PX 0.05
#define TOL_STEREO_ROI_PX    1
/* Rectified correspondences: rows (or columns) equal to the solver's tolerance through
 * the new focal length; Q's reprojection to the points' relative rounding. */
#define TOL_STEREO_ROWS_PX    1e-6
#define TOL_STEREO_Q_RELATIVE 1e-8
/* opencv-doc's stereo pair calibrated by OpenCV in the test (stereoCalibrate's RMS 0.45 px
 * there): the rectified board corners' mean row difference, the calibration's accuracy
 * (measured 0.15 px). */
#define TOL_STEREO_REAL_ROWS_MEAN_PX 0.5
/* ... and its alpha = 1 matrices, scaled from the undistorted image corners, where that lens
 * (k1 = -0.27, -0.28) leaves OpenCV's 5 fixed-point iterations 0.25 px (6e-4 of the focal length)
 * from the converged answer. */
#define TOL_STEREO_REAL_OUTER_RELATIVE 1e-3

/* Wide-angle lenses (test_wide_angle.c): camproj's pixels against the publications'
 * formulas written in the test, relative to 1 + |pixel| (both double, arranged
 * differently; near a pole or a fold the radius amplifies their rounding: measured up to
 * 6e-13). */
#define TOL_WIDE_ANGLE_VS_PUBLICATION_RELATIVE 2e-12
/* world -> pixel -> world, relative to the point's distance. */
#define TOL_WIDE_ANGLE_ROUNDTRIP_RELATIVE 1e-10
/* Mei's undistortion against cv::omnidir::undistortPoints (normalised units): OpenCV stops
 * after 20 fixed-point iterations, which for the test's lenses is converged (measured
 * 1.4e-14); camproj's answer is also checked against the truth to 1e-9. */
#define TOL_MEI_UNDISTORT_VS_OMNIDIR 1e-12

/* Wide-angle lenses, Vulkan against the CPU (test_vulkan_models.c, wide_angle_lenses):
 * pixel differences relative to the scale float32 rounds them at (1 + |pixel| +
 * |pixel - principal point|). Projection and the equirectangular map: measured up to
 * 4e-6 on lavapipe; the reprojection of unprojected points and pinhole maps: 1.5e-7. */
#define TOL_GPU_WIDE_ANGLE_PROJECT_RELATIVE 1e-5
#define TOL_GPU_WIDE_ANGLE_INVERSE_RELATIVE 1e-6

#endif
