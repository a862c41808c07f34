#include <cstdlib>
#include <cstring>
// The only C++ in the test suite: thin wrappers over OpenCV's calib3d.
#include "opencv_shim.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/ccalib/omnidir.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace
{

cv::Mat mat33(const double *m)
{
    return cv::Mat(3, 3, CV_64F, const_cast<double *>(m)).clone();
}

cv::Mat column(const double *v, int n)
{
    return cv::Mat(n, 1, CV_64F, const_cast<double *>(v)).clone();
}

// A float64 matrix's entries, row after row.
void to_row_major(const cv::Mat &m, double *dst)
{
    for (int r = 0; r < m.rows; r++)
        for (int c = 0; c < m.cols; c++)
            dst[r * m.cols + c] = m.at<double>(r, c);
}

void copy_points(const cv::Mat &src, double *dst, size_t n)
{
    cv::Mat m = src.reshape(1, static_cast<int>(n));
    for (size_t i = 0; i < n; i++) {
        dst[2 * i] = m.at<double>(static_cast<int>(i), 0);
        dst[2 * i + 1] = m.at<double>(static_cast<int>(i), 1);
    }
}

} // namespace

extern "C" void shim_project_points(const double *xyz, size_t n, const double rvec[3],
                                    const double tvec[3], const double K[9], const double *dist,
                                    int ndist, double *uv)
{
    cv::Mat pts(static_cast<int>(n), 1, CV_64FC3, const_cast<double *>(xyz));
    cv::Mat out;
    cv::Mat d = ndist > 0 ? column(dist, ndist) : cv::Mat();
    cv::projectPoints(pts, column(rvec, 3), column(tvec, 3), mat33(K), d, out);
    copy_points(out, uv, n);
}

extern "C" void shim_fisheye_project_points(const double *xyz, size_t n, const double rvec[3],
                                            const double tvec[3], const double K[9],
                                            const double D[4], double alpha, double *uv)
{
    cv::Mat pts(static_cast<int>(n), 1, CV_64FC3, const_cast<double *>(xyz));
    cv::Mat out;
    cv::fisheye::projectPoints(pts, out, column(rvec, 3), column(tvec, 3), mat33(K), column(D, 4),
                               alpha);
    copy_points(out, uv, n);
}

extern "C" int shim_project_points_jacobian(const double *xyz, size_t n, const double rvec[3],
                                            const double tvec[3], const double K[9],
                                            const double *dist, int ndist, double *uv,
                                            double *jacobian, int max_cols)
{
    cv::Mat pts(static_cast<int>(n), 1, CV_64FC3, const_cast<double *>(xyz));
    cv::Mat out, jac;
    cv::Mat d = ndist > 0 ? column(dist, ndist) : cv::Mat();
    cv::projectPoints(pts, column(rvec, 3), column(tvec, 3), mat33(K), d, out, jac);
    copy_points(out, uv, n);
    const int cols = jac.cols < max_cols ? jac.cols : max_cols;
    for (int r = 0; r < jac.rows; r++)
        for (int c = 0; c < cols; c++)
            jacobian[static_cast<size_t>(r) * static_cast<size_t>(max_cols) + static_cast<size_t>(c)] =
                jac.at<double>(r, c);
    return jac.cols;
}

extern "C" void shim_fisheye_project_points_jacobian(const double *xyz, size_t n,
                                                     const double rvec[3], const double tvec[3],
                                                     const double K[9], const double D[4],
                                                     double alpha, double *uv, double *jacobian)
{
    cv::Mat pts(static_cast<int>(n), 1, CV_64FC3, const_cast<double *>(xyz));
    cv::Mat out, jac;
    cv::fisheye::projectPoints(pts, out, column(rvec, 3), column(tvec, 3), mat33(K), column(D, 4),
                               alpha, jac);
    copy_points(out, uv, n);
    for (int r = 0; r < jac.rows; r++)
        for (int c = 0; c < 15; c++)
            jacobian[static_cast<size_t>(r) * 15 + static_cast<size_t>(c)] = jac.at<double>(r, c);
}

extern "C" void shim_stereo_rectify(const double K1[9], const double *D1, int n1, const double K2[9],
                                    const double *D2, int n2, int width, int height,
                                    const double R[9], const double T[3], int zero_disparity,
                                    double alpha, int new_width, int new_height, double R1[9],
                                    double R2[9], double P1[12], double P2[12], double Q[16],
                                    int roi1[4], int roi2[4])
{
    cv::Mat r1, r2, p1, p2, q;
    cv::Rect v1, v2;
    cv::stereoRectify(mat33(K1), n1 > 0 ? column(D1, n1) : cv::Mat(), mat33(K2),
                      n2 > 0 ? column(D2, n2) : cv::Mat(), cv::Size(width, height), mat33(R),
                      column(T, 3), r1, r2, p1, p2, q, zero_disparity ? cv::CALIB_ZERO_DISPARITY : 0,
                      alpha, cv::Size(new_width, new_height), &v1, &v2);
    to_row_major(r1, R1);
    to_row_major(r2, R2);
    to_row_major(p1, P1);
    to_row_major(p2, P2);
    to_row_major(q, Q);
    const int a[4] = {v1.x, v1.y, v1.width, v1.height}, b[4] = {v2.x, v2.y, v2.width, v2.height};
    for (int i = 0; i < 4; i++)
        roi1[i] = a[i], roi2[i] = b[i];
}

extern "C" int shim_stereo_calibrate_samples(const char *dir, int board_w, int board_h,
                                             double K1[9], double D1[5], double K2[9],
                                             double D2[5], double R[9], double T[3], int *width,
                                             int *height, double **corners1, double **corners2,
                                             double *rms)
{
    const cv::Size board(board_w, board_h);
    std::vector<std::vector<cv::Point3f>> object;
    std::vector<std::vector<cv::Point2f>> found[2];
    static const int views[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14};
    cv::Size size;
    for (int v : views) {
        std::vector<cv::Point2f> pts[2];
        bool ok = true;
        for (int k = 0; k < 2 && ok; k++) {
            char path[600];
            std::snprintf(path, sizeof path, "%s/%s%02d.jpg", dir, k ? "right" : "left", v);
            cv::Mat grey = cv::imread(path, cv::IMREAD_GRAYSCALE);
            if (grey.empty())
                return -1;
            size = grey.size();
            ok = cv::findChessboardCorners(grey, board, pts[k],
                                           cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
            if (ok)
                cv::cornerSubPix(grey, pts[k], cv::Size(11, 11), cv::Size(-1, -1),
                                 cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
        }
        if (!ok)
            continue;
        std::vector<cv::Point3f> obj;
        for (int y = 0; y < board_h; y++)
            for (int x = 0; x < board_w; x++)
                obj.emplace_back(float(x), float(y), 0.0f);
        object.push_back(obj);
        found[0].push_back(pts[0]);
        found[1].push_back(pts[1]);
    }
    const int pairs = int(object.size());
    if (pairs < 3)
        return pairs;
    cv::Mat k[2], d[2];
    for (int c = 0; c < 2; c++) {
        std::vector<cv::Mat> rv, tv;
        cv::calibrateCamera(object, found[c], size, k[c], d[c], rv, tv);
    }
    cv::Mat r, t, e, f;
    *rms = cv::stereoCalibrate(object, found[0], found[1], k[0], d[0], k[1], d[1], size, r, t, e, f,
                               cv::CALIB_FIX_INTRINSIC);
    to_row_major(k[0], K1);
    to_row_major(k[1], K2);
    to_row_major(r, R);
    for (int i = 0; i < 5; i++) {
        D1[i] = d[0].at<double>(i);
        D2[i] = d[1].at<double>(i);
    }
    for (int i = 0; i < 3; i++)
        T[i] = t.at<double>(i);
    *width = size.width;
    *height = size.height;
    const size_t n = size_t(pairs) * size_t(board_w) * size_t(board_h);
    *corners1 = static_cast<double *>(std::malloc(2 * n * sizeof(double)));
    *corners2 = static_cast<double *>(std::malloc(2 * n * sizeof(double)));
    size_t at = 0;
    for (int p = 0; p < pairs; p++)
        for (size_t i = 0; i < found[0][size_t(p)].size(); i++, at++) {
            (*corners1)[2 * at] = found[0][size_t(p)][i].x;
            (*corners1)[2 * at + 1] = found[0][size_t(p)][i].y;
            (*corners2)[2 * at] = found[1][size_t(p)][i].x;
            (*corners2)[2 * at + 1] = found[1][size_t(p)][i].y;
        }
    return pairs;
}

extern "C" void shim_undistort_points_rectified(const double *uv, size_t n, const double K[9],
                                                const double *dist, int ndist, const double R[9],
                                                const double P[12], double *out_uv)
{
    cv::Mat in(static_cast<int>(n), 1, CV_64FC2, const_cast<double *>(uv)), out;
    cv::Mat p(3, 4, CV_64F, const_cast<double *>(P));
    cv::undistortPoints(in, out, mat33(K), ndist > 0 ? column(dist, ndist) : cv::Mat(), mat33(R),
                        p);
    copy_points(out, out_uv, n);
}

extern "C" void shim_fisheye_stereo_rectify(const double K1[9], const double D1[4],
                                            const double K2[9], const double D2[4], int width,
                                            int height, const double R[9], const double T[3],
                                            int zero_disparity, int new_width, int new_height,
                                            double balance, double fov_scale, double R1[9],
                                            double R2[9], double P1[12], double P2[12],
                                            double Q[16])
{
    cv::Mat r1, r2, p1, p2, q;
    cv::fisheye::stereoRectify(mat33(K1), column(D1, 4), mat33(K2), column(D2, 4),
                               cv::Size(width, height), mat33(R), column(T, 3), r1, r2, p1, p2, q,
                               zero_disparity ? cv::CALIB_ZERO_DISPARITY : 0,
                               cv::Size(new_width, new_height), balance, fov_scale);
    to_row_major(r1, R1);
    to_row_major(r2, R2);
    to_row_major(p1, P1);
    to_row_major(p2, P2);
    to_row_major(q, Q);
}

extern "C" void shim_rodrigues_to_matrix(const double rvec[3], double R[9])
{
    cv::Mat r;
    cv::Rodrigues(column(rvec, 3), r);
    to_row_major(r, R);
}

extern "C" void shim_rodrigues_to_vector(const double R[9], double rvec[3])
{
    cv::Mat v;
    cv::Rodrigues(mat33(R), v);
    for (int i = 0; i < 3; i++)
        rvec[i] = v.at<double>(i);
}

extern "C" void shim_undistort_points(const double *uv, size_t n, const double K[9],
                                      const double *dist, int ndist, int max_iter, double eps,
                                      double *out_uv)
{
    cv::Mat pts(static_cast<int>(n), 1, CV_64FC2, const_cast<double *>(uv));
    cv::Mat out;
    cv::Mat d = ndist > 0 ? column(dist, ndist) : cv::Mat();
    cv::undistortPoints(
        pts, out, mat33(K), d, cv::noArray(), mat33(K),
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, max_iter, eps));
    copy_points(out, out_uv, n);
}

extern "C" void shim_fisheye_undistort_points(const double *uv, size_t n, const double K[9],
                                              const double D[4], int max_iter, double eps,
                                              double *out_uv)
{
    cv::Mat pts(static_cast<int>(n), 1, CV_64FC2, const_cast<double *>(uv));
    cv::Mat out;
    cv::fisheye::undistortPoints(
        pts, out, mat33(K), column(D, 4), cv::noArray(), mat33(K),
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, max_iter, eps));
    copy_points(out, out_uv, n);
}

extern "C" void shim_decompose_projection_matrix(const double P[12], double K[9], double R[9],
                                                 double C[4])
{
    cv::Mat p(3, 4, CV_64F, const_cast<double *>(P));
    cv::Mat k, r, c;
    cv::decomposeProjectionMatrix(p.clone(), k, r, c);
    to_row_major(k, K);
    to_row_major(r, R);
    for (int i = 0; i < 4; i++)
        C[i] = c.at<double>(i);
}

extern "C" void shim_optimal_new_camera_matrix(const double K[9], const double *dist, int ndist,
                                               int width, int height, double alpha, int new_width,
                                               int new_height, double newK[9], int roi[4])
{
    cv::Mat k(3, 3, CV_64F, const_cast<double *>(K));
    cv::Mat d = ndist ? cv::Mat(1, ndist, CV_64F, const_cast<double *>(dist)) : cv::Mat();
    cv::Rect r;
    cv::Mat m = cv::getOptimalNewCameraMatrix(k, d, cv::Size(width, height), alpha,
                                              cv::Size(new_width, new_height), &r, false);
    to_row_major(m, newK);
    roi[0] = r.x, roi[1] = r.y, roi[2] = r.width, roi[3] = r.height;
}

extern "C" void shim_fisheye_new_camera_matrix(const double K[9], const double D[4], int width,
                                               int height, const double *R, double balance,
                                               int new_width, int new_height, double fov_scale,
                                               double P[9])
{
    cv::Mat k(3, 3, CV_64F, const_cast<double *>(K)), d(1, 4, CV_64F, const_cast<double *>(D));
    cv::Mat rot = R ? cv::Mat(3, 3, CV_64F, const_cast<double *>(R)) : cv::Mat::eye(3, 3, CV_64F);
    cv::Mat p;
    cv::fisheye::estimateNewCameraMatrixForUndistortRectify(
        k, d, cv::Size(width, height), rot, p, balance, cv::Size(new_width, new_height), fov_scale);
    to_row_major(p, P);
}

extern "C" void shim_init_undistort_rectify_map(const double K[9], const double *dist, int ndist,
                                                const double *R, const double newK[9], int width,
                                                int height, float *map_xy)
{
    cv::Mat k(3, 3, CV_64F, const_cast<double *>(K)), nk(3, 3, CV_64F, const_cast<double *>(newK));
    cv::Mat d = ndist ? cv::Mat(1, ndist, CV_64F, const_cast<double *>(dist)) : cv::Mat();
    cv::Mat r = R ? cv::Mat(3, 3, CV_64F, const_cast<double *>(R)) : cv::Mat();
    cv::Mat m1, m2;
    cv::initUndistortRectifyMap(k, d, r, nk, cv::Size(width, height), CV_32FC2, m1, m2);
    for (int y = 0; y < height; y++)
        std::memcpy(map_xy + (size_t)y * width * 2, m1.ptr<float>(y), sizeof(float) * 2 * width);
}

extern "C" void shim_fisheye_init_undistort_rectify_map(const double K[9], const double D[4],
                                                        const double *R, const double newK[9],
                                                        int width, int height, float *map_xy)
{
    cv::Mat k(3, 3, CV_64F, const_cast<double *>(K)), nk(3, 3, CV_64F, const_cast<double *>(newK));
    cv::Mat d(1, 4, CV_64F, const_cast<double *>(D));
    cv::Mat r = R ? cv::Mat(3, 3, CV_64F, const_cast<double *>(R)) : cv::Mat::eye(3, 3, CV_64F);
    cv::Mat m1, m2;
    /* The fisheye version makes planar float maps only. */
    cv::fisheye::initUndistortRectifyMap(k, d, r, nk, cv::Size(width, height), CV_32F, m1, m2);
    for (int y = 0; y < height; y++)
        for (int x = 0; x < width; x++) {
            map_xy[((size_t)y * width + x) * 2] = m1.at<float>(y, x);
            map_xy[((size_t)y * width + x) * 2 + 1] = m2.at<float>(y, x);
        }
}

void shim_remap(const void *src, int sw, int sh, size_t sstride, int depth, int channels,
                const float *map_xy, void *dst, int dw, int dh, size_t dstride, int interpolation,
                int border, const double value[4])
{
    int type = CV_MAKETYPE(depth, channels);
    cv::Mat s(sh, sw, type, const_cast<void *>(src), sstride);
    cv::Mat m(dh, dw, CV_32FC2, const_cast<float *>(map_xy));
    cv::Mat d(dh, dw, type, dst, dstride);
    cv::remap(s, d, m, cv::noArray(), interpolation, border,
              cv::Scalar(value[0], value[1], value[2], value[3]));
}

void shim_undistort(const unsigned char *src, int w, int h, size_t stride, int channels,
                    const double K[9], const double *dist, int ndist, const double *newK,
                    unsigned char *dst)
{
    cv::Mat s(h, w, CV_8UC(channels), const_cast<unsigned char *>(src), stride);
    cv::Mat d(h, w, CV_8UC(channels), dst, stride);
    cv::Mat k(3, 3, CV_64F, const_cast<double *>(K));
    cv::Mat dd(1, ndist, CV_64F, const_cast<double *>(dist));
    cv::Mat nk = newK ? cv::Mat(3, 3, CV_64F, const_cast<double *>(newK)) : cv::Mat();
    cv::undistort(s, d, k, dd, nk);
}

unsigned char *shim_imread(const char *path, int channels, int *w, int *h)
{
    cv::Mat m = cv::imread(path, channels == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
    if (m.empty())
        return nullptr;
    size_t row = static_cast<size_t>(m.cols) * m.channels();
    auto *out = static_cast<unsigned char *>(std::malloc(row * m.rows));
    if (!out)
        return nullptr;
    for (int y = 0; y < m.rows; y++)
        std::memcpy(out + row * y, m.ptr(y), row);
    *w = m.cols;
    *h = m.rows;
    return out;
}

int shim_filestorage_read(const char *path, shim_calibration *out)
{
    try {
        cv::FileStorage fs(path, cv::FileStorage::READ);
        if (!fs.isOpened())
            return 0;
        *out = shim_calibration{};
        cv::Mat k, d, e;
        fs["camera_matrix"] >> k;
        fs["distortion_coefficients"] >> d;
        fs["extrinsic_parameters"] >> e;
        fs["image_width"] >> out->width;
        fs["image_height"] >> out->height;
        if (!fs["fisheye_model"].empty())
            fs["fisheye_model"] >> out->fisheye_model;
        if (k.rows != 3 || k.cols != 3 || d.total() > 14 || e.rows > 64)
            return 0;
        k.convertTo(k, CV_64F);
        std::memcpy(out->K, k.ptr<double>(), sizeof out->K);
        if (!d.empty()) {
            d = d.reshape(1, 1);
            d.convertTo(d, CV_64F);
            out->ndist = d.cols;
            std::memcpy(out->dist, d.ptr<double>(), sizeof(double) * d.cols);
        }
        out->nviews = e.rows;
        if (!e.empty()) {
            e.convertTo(e, CV_64F);
            for (int i = 0; i < e.rows; i++)
                std::memcpy(out->views[i], e.ptr<double>(i), sizeof out->views[i]);
        }
        return 1;
    } catch (const cv::Exception &) {
        return 0;
    }
}

void shim_filestorage_write(const char *path, const shim_calibration *c)
{
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    fs << "image_width" << c->width << "image_height" << c->height;
    if (c->fisheye_model)
        fs << "fisheye_model" << 1;
    fs << "camera_matrix" << cv::Mat(3, 3, CV_64F, const_cast<double *>(c->K));
    fs << "distortion_coefficients" << cv::Mat(c->ndist, 1, CV_64F, const_cast<double *>(c->dist));
    if (c->nviews)
        fs << "extrinsic_parameters"
           << cv::Mat(c->nviews, 6, CV_64F, const_cast<double *>(&c->views[0][0]));
}

extern "C" void shim_omnidir_project_points(const double *xyz, size_t n, const double rvec[3],
                                            const double tvec[3], const double K[9], double xi,
                                            const double D[4], double *uv)
{
    cv::Mat pts(1, static_cast<int>(n), CV_64FC3, const_cast<double *>(xyz));
    cv::Mat out;
    cv::omnidir::projectPoints(pts, out, column(rvec, 3), column(tvec, 3), mat33(K), xi,
                               cv::Mat(1, 4, CV_64F, const_cast<double *>(D)));
    copy_points(out, uv, n);
}

extern "C" void shim_omnidir_undistort_points(const double *uv, size_t n, const double K[9],
                                              double xi, const double D[4], double *xy)
{
    cv::Mat in(1, static_cast<int>(n), CV_64FC2, const_cast<double *>(uv));
    cv::Mat out;
    cv::Mat xi_m(1, 1, CV_64F, &xi);
    cv::omnidir::undistortPoints(in, out, mat33(K), cv::Mat(1, 4, CV_64F, const_cast<double *>(D)),
                                 xi_m, cv::Mat::eye(3, 3, CV_64F));
    copy_points(out, xy, n);
}

extern "C" void shim_omnidir_undistort_map(const double K[9], double xi, const double D[4],
                                           const double R[9], const double new_K[9], int width,
                                           int height, int flags, float *map_x, float *map_y)
{
    cv::Mat mx, my;
    cv::omnidir::initUndistortRectifyMap(mat33(K), cv::Mat(1, 4, CV_64F, const_cast<double *>(D)),
                                         cv::Mat(1, 1, CV_64F, &xi), mat33(R), mat33(new_K),
                                         cv::Size(width, height), CV_32FC1, mx, my, flags);
    for (int v = 0; v < height; v++)
        for (int u = 0; u < width; u++) {
            map_x[static_cast<size_t>(v) * static_cast<size_t>(width) + static_cast<size_t>(u)] = mx.at<float>(v, u);
            map_y[static_cast<size_t>(v) * static_cast<size_t>(width) + static_cast<size_t>(u)] = my.at<float>(v, u);
        }
}

extern "C" void shim_omnidir_project_points_jacobian(const double *xyz, size_t n,
                                                     const double rvec[3], const double tvec[3],
                                                     const double K[9], double xi,
                                                     const double D[4], double *uv,
                                                     double *jacobian)
{
    cv::Mat pts(1, static_cast<int>(n), CV_64FC3, const_cast<double *>(xyz));
    cv::Mat out, jac;
    cv::omnidir::projectPoints(pts, out, column(rvec, 3), column(tvec, 3), mat33(K), xi,
                               cv::Mat(1, 4, CV_64F, const_cast<double *>(D)), jac);
    copy_points(out, uv, n);
    for (int r = 0; r < jac.rows; r++)
        for (int c = 0; c < 16; c++)
            jacobian[static_cast<size_t>(r) * 16 + static_cast<size_t>(c)] = jac.at<double>(r, c);
}
