// The projection benchmarks' scene: OpenCV's sample calibration (left camera, view 0) as
// a camproj camera, clouds and pixels spread over its view, and the plain loop every
// projection figure is compared with. Shared by bench_projection.cpp and the benchmarks it
// runs (layouts, Jacobians, undistorted pixels, depth images).
#pragma once

#include <camproj/camproj.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "harness.h"

struct Scene {
    double K[9] = {535.91573396163199,
                   0,
                   342.28315473308373,
                   0,
                   535.91573396163199,
                   235.57082909788173,
                   0,
                   0,
                   1};

    double D[5] = {-0.26637260909660682, -0.038588898922304653, 0.0017831947042852964,
                   -0.00028122100441115472, 0.23839153080878486};
    double rvec[3] = {0.16866673097722978, 0.27567195383689680, 0.013463666677617407};
    double tvec[3] = {-0.075217911266918208, -0.10895943925991841, 0.39970206949907272};
    camproj_camera cam{};
};

// The scene's 640x480 camera (its K, rvec and tvec) with lens `dist`.
inline camproj_camera scene_camera(const Scene &sc, const camproj_distortion &dist)
{
    camproj_intrinsics k;
    check(camproj_intrinsics_from_pixels(sc.K[0], sc.K[4], sc.K[1], sc.K[2], sc.K[5], &k),
          "intrinsics");
    camproj_extrinsics ext;
    check(camproj_extrinsics_from_rvec_tvec({sc.rvec[0], sc.rvec[1], sc.rvec[2]},
                                            {sc.tvec[0], sc.tvec[1], sc.tvec[2]}, &ext),
          "extrinsics");
    camproj_camera cam;
    check(camproj_camera_init_perspective(&k, &ext, &dist, 640, 480, &cam), "camera");
    return cam;
}

// A cloud in front of the camera, spread over its field of view (world frame).
inline cv::Mat make_cloud(const Scene &sc, size_t n, bool use_float)
{
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> lateral(-0.5, 0.5), depth(0.5, 3.0);
    cv::Mat pts(static_cast<int>(n), 1, use_float ? CV_32FC3 : CV_64FC3);
    cv::Matx33d R;
    cv::Rodrigues(cv::Vec3d(sc.rvec[0], sc.rvec[1], sc.rvec[2]), R);
    cv::Vec3d t(sc.tvec[0], sc.tvec[1], sc.tvec[2]);
    for (size_t i = 0; i < n; i++) {
        double z = depth(rng);
        cv::Vec3d c(lateral(rng) * z, lateral(rng) * z * 0.75, z);
        cv::Vec3d w = R.t() * (c - t);
        if (use_float)
            pts.at<cv::Vec3f>(static_cast<int>(i)) = cv::Vec3f(w);
        else
            pts.at<cv::Vec3d>(static_cast<int>(i)) = w;
    }
    return pts;
}

// The baseline a user would write in an afternoon: the same Brown-Conrady formulas in
// double, one OpenMP loop, no SIMD, with the statuses camproj gives (behind the camera,
// outside the image). It does not check the lens domain or non-finite input, so it does
// less than camproj; it is the speed camproj's general code must at least reach.
template <typename T>
void plain_loop(const Scene &sc, const T *xyz, size_t n, T *uv, unsigned char *status,
                unsigned threads)
{
    cv::Matx33d R;
    cv::Rodrigues(cv::Vec3d(sc.rvec[0], sc.rvec[1], sc.rvec[2]), R);
    const double fx = sc.K[0], fy = sc.K[4], cx = sc.K[2], cy = sc.K[5];
    const double k1 = sc.D[0], k2 = sc.D[1], p1 = sc.D[2], p2 = sc.D[3], k3 = sc.D[4];
    const long long count = static_cast<long long>(n);
#pragma omp parallel for num_threads(threads) schedule(static)
    for (long long i = 0; i < count; i++) {
        const double X = xyz[3 * i], Y = xyz[3 * i + 1], Z = xyz[3 * i + 2];
        const double x = R(0, 0) * X + R(0, 1) * Y + R(0, 2) * Z + sc.tvec[0];
        const double y = R(1, 0) * X + R(1, 1) * Y + R(1, 2) * Z + sc.tvec[1];
        const double z = R(2, 0) * X + R(2, 1) * Y + R(2, 2) * Z + sc.tvec[2];
        if (!(z > 0)) {
            uv[2 * i] = uv[2 * i + 1] = T(NAN);
            status[i] = CAMPROJ_POINT_BEHIND_CAMERA;
            continue;
        }
        const double a = x / z, b = y / z, r2 = a * a + b * b;
        const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
        const double xd = a * radial + 2 * p1 * a * b + p2 * (r2 + 2 * a * a);
        const double yd = b * radial + p1 * (r2 + 2 * b * b) + 2 * p2 * a * b;
        const double u = fx * xd + cx, v = fy * yd + cy;
        uv[2 * i] = T(u);
        uv[2 * i + 1] = T(v);
        status[i] = u >= -0.5 && u < 639.5 && v >= -0.5 && v < 479.5 ? CAMPROJ_POINT_OK
                                                                     : CAMPROJ_POINT_OUTSIDE_IMAGE;
    }
}

inline double value_at(const std::vector<unsigned char> &buf, size_t i, bool use_float)
{
    if (use_float) {
        float f;
        std::memcpy(&f, &buf[i * sizeof f], sizeof f);
        return f;
    }
    double d;
    std::memcpy(&d, &buf[i * sizeof d], sizeof d);
    return d;
}

// Distorted pixels spread over the image (as a detector's corners or features would be).
inline cv::Mat make_pixels(size_t n, bool use_float)
{
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 640.0), v(0.0, 480.0);
    cv::Mat px(static_cast<int>(n), 1, use_float ? CV_32FC2 : CV_64FC2);
    for (size_t i = 0; i < n; i++) {
        if (use_float)
            px.at<cv::Vec2f>(static_cast<int>(i)) = cv::Vec2f(float(u(rng)), float(v(rng)));
        else
            px.at<cv::Vec2d>(static_cast<int>(i)) = cv::Vec2d(u(rng), v(rng));
    }
    return px;
}

// The scene's camera made 1920x1080: its K scaled by 3 (the lens unchanged).
inline camproj_camera camera_1080p(const Scene &sc)
{
    camproj_intrinsics k;
    check(camproj_intrinsics_from_pixels(sc.K[0] * 3, sc.K[4] * 3, 0, sc.K[2] * 3, sc.K[5] * 3 - 180,
                                         &k),
          "intrinsics");
    camproj_camera cam = sc.cam;
    cam.intrinsics = k;
    cam.image_width = 1920;
    cam.image_height = 1080;
    return cam;
}

// The benchmarks bench_projection runs for each cloud (their files name them).
void bench_layouts(const Scene &sc, camproj_context *cpu, const cv::Mat &pts, size_t n,
                   bool use_float, unsigned threads, int repeats, Report &report);
void bench_jacobians(const Scene &sc, camproj_context *cpu, const cv::Mat &pts, size_t n,
                     bool use_float, int repeats, Report &report);
void bench_undistort_points(const Scene &sc, camproj_context *cpu, size_t n, bool use_float,
                            int repeats, Report &report);
void bench_depth(const Scene &sc, camproj_context *cpu, camproj_context *gpu, const cv::Mat &pts,
                 size_t n, bool use_float, int repeats, const Report &report);
