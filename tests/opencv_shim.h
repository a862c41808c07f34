/* A C interface to the OpenCV functions the tests compare camproj against. All matrices
 * are row-major doubles; points are packed. */
#ifndef CAMPROJ_TESTS_OPENCV_SHIM_H
#define CAMPROJ_TESTS_OPENCV_SHIM_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* cv::projectPoints. K[9]; dist may be NULL when ndist is 0. uv: 2n doubles. */
void shim_project_points(const double *xyz, size_t n, const double rvec[3], const double tvec[3],
                         const double K[9], const double *dist, int ndist, double *uv);

/* cv::fisheye::projectPoints; alpha is the fisheye skew (K[0][1] = alpha * fx). */
void shim_fisheye_project_points(const double *xyz, size_t n, const double rvec[3],
                                 const double tvec[3], const double K[9], const double D[4],
                                 double alpha, double *uv);

/* cv::omnidir::projectPoints (Mei's model): K[9] with its skew K[1], D = k1 k2 p1 p2. */
void shim_omnidir_project_points(const double *xyz, size_t n, const double rvec[3],
                                 const double tvec[3], const double K[9], double xi,
                                 const double D[4], double *uv);

/* cv::omnidir::projectPoints with its Jacobian, 2n x 16 in OpenCV 4.6's column order: rvec
 * (3), tvec (3), fx fy, s, cx cy, xi, k1 k2, p1 p2 (its documentation lists another). */
void shim_omnidir_project_points_jacobian(const double *xyz, size_t n, const double rvec[3],
                                          const double tvec[3], const double K[9], double xi,
                                          const double D[4], double *uv, double *jacobian);

/* cv::omnidir::undistortPoints with R = I: normalised points (x/z, y/z), 2n doubles. */
void shim_omnidir_undistort_points(const double *uv, size_t n, const double K[9], double xi,
                                   const double D[4], double *xy);

/* cv::omnidir::initUndistortRectifyMap into two float maps of width x height, row-major;
 * flags one of cv::omnidir's RECTIFY_PERSPECTIVE (1), CYLINDRICAL (2), LONGLATI (3),
 * STEREOGRAPHIC (4). */
void shim_omnidir_undistort_map(const double K[9], double xi, const double D[4],
                                const double R[9], const double new_K[9], int width, int height,
                                int flags, float *map_x, float *map_y);

/* cv::projectPoints with its Jacobian (2n rows of its columns, 10 + ndist, written into
 * rows of `max_cols` doubles); returns OpenCV's column count. */
int shim_project_points_jacobian(const double *xyz, size_t n, const double rvec[3],
                                 const double tvec[3], const double K[9], const double *dist,
                                 int ndist, double *uv, double *jacobian, int max_cols);

/* cv::fisheye::projectPoints with its Jacobian: 2n x 15 (fx fy, cx cy, k1..k4, alpha,
 * rvec, tvec). */
void shim_fisheye_project_points_jacobian(const double *xyz, size_t n, const double rvec[3],
                                          const double tvec[3], const double K[9],
                                          const double D[4], double alpha, double *uv,
                                          double *jacobian);

/* cv::stereoRectify (flags CALIB_ZERO_DISPARITY or 0); new_width x new_height 0 x 0 for
 * the source size. Matrices row-major; ROIs x y w h. */
void shim_stereo_rectify(const double K1[9], const double *D1, int n1, const double K2[9],
                         const double *D2, int n2, int width, int height, const double R[9],
                         const double T[3], int zero_disparity, double alpha, int new_width,
                         int new_height, double R1[9], double R2[9], double P1[12], double P2[12],
                         double Q[16], int roi1[4], int roi2[4]);

/* Calibrates opencv-doc's stereo pair (left/rightNN.jpg in `dir`, a board of board_w x
 * board_h inner corners): each camera by cv::calibrateCamera, then R and T by
 * cv::stereoCalibrate with the intrinsics fixed. Returns the pairs whose corners were found
 * in both images (-1 if an image is missing); their corners, 2 doubles a corner in the
 * board's order, pair after pair, in malloc'd arrays the caller frees. */
int shim_stereo_calibrate_samples(const char *dir, int board_w, int board_h, double K1[9],
                                  double D1[5], double K2[9], double D2[5], double R[9],
                                  double T[3], int *width, int *height, double **corners1,
                                  double **corners2, double *rms);

/* cv::undistortPoints with R and P (3 x 4), its default criteria. */
void shim_undistort_points_rectified(const double *uv, size_t n, const double K[9],
                                     const double *dist, int ndist, const double R[9],
                                     const double P[12], double *out_uv);

/* cv::fisheye::stereoRectify, the same way. */
void shim_fisheye_stereo_rectify(const double K1[9], const double D1[4], const double K2[9],
                                 const double D2[4], int width, int height, const double R[9],
                                 const double T[3], int zero_disparity, int new_width,
                                 int new_height, double balance, double fov_scale, double R1[9],
                                 double R2[9], double P1[12], double P2[12], double Q[16]);

/* cv::Rodrigues in both directions. */
void shim_rodrigues_to_matrix(const double rvec[3], double R[9]);
void shim_rodrigues_to_vector(const double R[9], double rvec[3]);

/* cv::undistortPoints with criteria (COUNT + EPS, max_iter, eps) and P = K, so results are
 * pixels of the ideal camera. */
void shim_undistort_points(const double *uv, size_t n, const double K[9], const double *dist,
                           int ndist, int max_iter, double eps, double *out_uv);

/* cv::fisheye::undistortPoints with P = K. */
void shim_fisheye_undistort_points(const double *uv, size_t n, const double K[9], const double D[4],
                                   int max_iter, double eps, double *out_uv);

/* cv::decomposeProjectionMatrix: K, R, and the homogeneous camera centre C[4]. */
void shim_decompose_projection_matrix(const double P[12], double K[9], double R[9], double C[4]);

/* cv::getOptimalNewCameraMatrix (centerPrincipalPoint false): newK[9], roi = x y w h. */
void shim_optimal_new_camera_matrix(const double K[9], const double *dist, int ndist, int width,
                                    int height, double alpha, int new_width, int new_height,
                                    double newK[9], int roi[4]);

/* cv::fisheye::estimateNewCameraMatrixForUndistortRectify; R may be NULL (identity);
 * new_width = new_height = 0 for the source size. */
void shim_fisheye_new_camera_matrix(const double K[9], const double D[4], int width, int height,
                                    const double *R, double balance, int new_width, int new_height,
                                    double fov_scale, double P[9]);

/* cv::initUndistortRectifyMap into an interleaved float map (CV_32FC2, w * h pairs);
 * R may be NULL (identity). */
void shim_init_undistort_rectify_map(const double K[9], const double *dist, int ndist,
                                     const double *R, const double newK[9], int width, int height,
                                     float *map_xy);

/* cv::fisheye::initUndistortRectifyMap, the same way. */
void shim_fisheye_init_undistort_rectify_map(const double K[9], const double D[4], const double *R,
                                             const double newK[9], int width, int height,
                                             float *map_xy);

/* cv::remap with an interleaved float map (CV_32FC2). depth: 0 = CV_8U, 2 = CV_16U,
 * 5 = CV_32F (OpenCV's numbers); interpolation 0 nearest, 1 linear, 2 cubic; border 0
 * constant, 1 replicate, 5 transparent (OpenCV's numbers). Strides in bytes. */
void shim_remap(const void *src, int sw, int sh, size_t sstride, int depth, int channels,
                const float *map_xy, void *dst, int dw, int dh, size_t dstride, int interpolation,
                int border, const double value[4]);

/* cv::undistort of an 8-bit image (strides in bytes), newK NULL for K. */
void shim_undistort(const unsigned char *src, int w, int h, size_t stride, int channels,
                    const double K[9], const double *dist, int ndist, const double *newK,
                    unsigned char *dst);

/* cv::imread as 8-bit BGR (channels 3) or grey (1) into a malloc'd packed buffer, NULL if
 * the file cannot be read. */
unsigned char *shim_imread(const char *path, int channels, int *w, int *h);

/* A calibration as cv::FileStorage sees it (the keys of OpenCV's calibration sample). */
typedef struct shim_calibration {
    double K[9];
    double dist[14];
    int ndist;
    int width, height;
    int nviews;       /* rows of extrinsic_parameters */
    double views[64][6];
    int fisheye_model;
} shim_calibration;

/* Reads `path` (YAML or JSON by extension) with cv::FileStorage; 0 if it cannot. */
int shim_filestorage_read(const char *path, shim_calibration *out);
/* Writes `c` with cv::FileStorage (YAML or JSON by extension). */
void shim_filestorage_write(const char *path, const shim_calibration *c);

#ifdef __cplusplus
}
#endif

#endif
