// Projection benchmark: camproj's CPU path against cv::projectPoints, in one run, with the
// same thread count, on the same points and camera. Prints medians and the ratio.
//
//   bench_project [--points N] [--threads T] [--repeats R] [--float32]
#include <camproj/camproj.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace
{

double median_ms(int repeats, const std::function<void()> &fn)
{
    std::vector<double> ms;
    fn(); // warm-up: page in buffers, wake thread pools
    for (int i = 0; i < repeats; i++) {
        auto t0 = std::chrono::steady_clock::now();
        fn();
        auto t1 = std::chrono::steady_clock::now();
        ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    std::sort(ms.begin(), ms.end());
    return ms[ms.size() / 2];
}

void check(camproj_status s, const char *what)
{
    if (s != CAMPROJ_OK) {
        std::fprintf(stderr, "%s: %s (%s)\n", what, camproj_status_string(s),
                     camproj_last_error_message());
        std::exit(1);
    }
}

} // namespace

int main(int argc, char **argv)
{
    size_t n = 10000000;
    unsigned threads = std::max(1u, std::thread::hardware_concurrency());
    int repeats = 7;
    bool use_float = false;
    for (int i = 1; i < argc; i++) {
        std::string a = argv[i];
        if (a == "--points" && i + 1 < argc)
            n = std::strtoull(argv[++i], nullptr, 10);
        else if (a == "--threads" && i + 1 < argc)
            threads = static_cast<unsigned>(std::atoi(argv[++i]));
        else if (a == "--repeats" && i + 1 < argc)
            repeats = std::atoi(argv[++i]);
        else if (a == "--float32")
            use_float = true;
        else {
            std::fprintf(stderr, "usage: %s [--points N] [--threads T] [--repeats R] [--float32]\n",
                         argv[0]);
            return 2;
        }
    }
    if (threads < 1 || repeats < 1) {
        std::fprintf(stderr, "threads and repeats must be >= 1\n");
        return 2;
    }
    cv::setNumThreads(static_cast<int>(threads));

    // The calibration of OpenCV's sample chessboard camera (left_intrinsics.yml), 640x480.
    const double K[9] = {535.91573396163199,
                         0,
                         342.28315473308373,
                         0,
                         535.91573396163199,
                         235.57082909788173,
                         0,
                         0,
                         1};
    const double D[5] = {-0.26637260909660682, -0.038588898922304653, 0.0017831947042852964,
                         -0.00028122100441115472, 0.23839153080878486};
    const double rvec[3] = {0.16866673097722978, 0.27567195383689680, 0.013463666677617407};
    const double tvec[3] = {-0.075217911266918208, -0.10895943925991841, 0.39970206949907272};

    // A cloud in front of the camera, spread over its field of view.
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> lateral(-0.5, 0.5), depth(0.5, 3.0);
    cv::Mat pts(static_cast<int>(n), 1, use_float ? CV_32FC3 : CV_64FC3);
    {
        cv::Mat R;
        cv::Rodrigues(cv::Mat(3, 1, CV_64F, const_cast<double *>(rvec)), R);
        for (size_t i = 0; i < n; i++) {
            double z = depth(rng);
            cv::Vec3d c(lateral(rng) * z, lateral(rng) * z * 0.75, z);
            cv::Vec3d t(tvec[0], tvec[1], tvec[2]);
            cv::Mat w = R.t() * (cv::Mat(c) - cv::Mat(t));
            if (use_float)
                pts.at<cv::Vec3f>(static_cast<int>(i)) = cv::Vec3f(
                    static_cast<float>(w.at<double>(0)), static_cast<float>(w.at<double>(1)),
                    static_cast<float>(w.at<double>(2)));
            else
                pts.at<cv::Vec3d>(static_cast<int>(i)) =
                    cv::Vec3d(w.at<double>(0), w.at<double>(1), w.at<double>(2));
        }
    }

    camproj_intrinsics k;
    check(camproj_intrinsics_from_pixels(K[0], K[4], K[1], K[2], K[5], &k), "intrinsics");
    camproj_extrinsics ext;
    check(camproj_extrinsics_from_rvec_tvec({rvec[0], rvec[1], rvec[2]},
                                            {tvec[0], tvec[1], tvec[2]}, &ext),
          "extrinsics");
    camproj_distortion dist;
    check(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, D, 5, &dist), "distortion");
    camproj_camera cam;
    check(camproj_camera_init_perspective(&k, &ext, &dist, 640, 480, &cam), "camera");

    camproj_context_params params = camproj_context_params_default();
    params.backend = CAMPROJ_BACKEND_CPU;
    params.num_threads = threads;
    camproj_context *ctx = nullptr;
    check(camproj_context_create(&params, &ctx), "context");

    const camproj_scalar_type type = use_float ? CAMPROJ_SCALAR_FLOAT32 : CAMPROJ_SCALAR_FLOAT64;
    const size_t scalar = use_float ? sizeof(float) : sizeof(double);
    std::vector<unsigned char> uv(2 * scalar * n);
    std::vector<unsigned char> status(n);
    camproj_input_view in = camproj_input_packed(pts.data, n, 3, type);
    camproj_projection_outputs out = {
        camproj_output_packed(uv.data(), n, 2, type),
        {},
        camproj_output_packed(status.data(), n, 1, CAMPROJ_SCALAR_UINT8)};

    cv::Mat cvK(3, 3, CV_64F, const_cast<double *>(K)), cvD(5, 1, CV_64F, const_cast<double *>(D));
    cv::Mat cvR(3, 1, CV_64F, const_cast<double *>(rvec)),
        cvT(3, 1, CV_64F, const_cast<double *>(tvec));
    cv::Mat cv_uv;

    double t_camproj = median_ms(
        repeats, [&] { check(camproj_project_points(ctx, &cam, &in, &out, nullptr), "project"); });
    double t_opencv =
        median_ms(repeats, [&] { cv::projectPoints(pts, cvR, cvT, cvK, cvD, cv_uv); });

    // The two must agree, or the timing compares different work.
    double max_diff = 0;
    size_t compared = 0;
    for (size_t i = 0; i < n; i += 97) {
        if (status[i] != CAMPROJ_POINT_OK)
            continue;
        double u, v, cu, cv_;
        if (use_float) {
            float f[2];
            std::memcpy(f, &uv[i * 2 * scalar], sizeof f);
            u = f[0], v = f[1];
            cv::Vec2f c = cv_uv.at<cv::Vec2f>(static_cast<int>(i));
            cu = c[0], cv_ = c[1];
        } else {
            double d[2];
            std::memcpy(d, &uv[i * 2 * scalar], sizeof d);
            u = d[0], v = d[1];
            cv::Vec2d c = cv_uv.at<cv::Vec2d>(static_cast<int>(i));
            cu = c[0], cv_ = c[1];
        }
        max_diff = std::max(max_diff, std::hypot(u - cu, v - cv_));
        compared++;
    }

    double mp = static_cast<double>(n) / 1e6;
    std::printf(
        "projection of %zu points (%s), Brown-Conrady 5 coefficients, %u thread%s, median of %d\n",
        n, use_float ? "float32" : "float64", threads, threads == 1 ? "" : "s", repeats);
    std::printf("  %-32s %10.2f ms  %8.1f Mpts/s\n", "camproj cpu", t_camproj,
                mp / (t_camproj / 1e3));
    std::printf("  %-32s %10.2f ms  %8.1f Mpts/s\n", "cv::projectPoints", t_opencv,
                mp / (t_opencv / 1e3));
    std::printf("  ratio camproj / OpenCV throughput: %.2fx\n", t_opencv / t_camproj);
    std::printf("  agreement on %zu sampled points: max %.3g px\n", compared, max_diff);
    camproj_context_destroy(ctx);
    return 0;
}
