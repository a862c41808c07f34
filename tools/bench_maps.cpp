// Map-generation benchmark: camproj_undistort_map on the CPU and Vulkan backends against
// cv::initUndistortRectifyMap (CV_32FC1 pairs and CV_32FC2), in one run, same thread count,
// medians of repeated runs, for 1920x1080 and 3840x2160 through the quick start's camera
// scaled to each size.
//
//   bench_maps [--threads T] [--repeats R] [--no-vulkan]
#include <camproj/camproj.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "bench_util.h"

int main(int argc, char **argv)
{
    unsigned threads = std::max(1u, std::thread::hardware_concurrency());
    int repeats = 7;
    bool want_vulkan = true;
    for (int i = 1; i < argc; i++) {
        std::string a = argv[i];
        if (a == "--threads" && i + 1 < argc)
            threads = static_cast<unsigned>(std::atoi(argv[++i]));
        else if (a == "--repeats" && i + 1 < argc)
            repeats = std::atoi(argv[++i]);
        else if (a == "--no-vulkan")
            want_vulkan = false;
        else {
            std::fprintf(stderr, "usage: %s [--threads T] [--repeats R] [--no-vulkan]\n", argv[0]);
            return 2;
        }
    }
    if (threads < 1 || repeats < 1)
        return 2;
    cv::setNumThreads(static_cast<int>(threads));
    setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 0);

    camproj_context_params params = camproj_context_params_default();
    params.backend = CAMPROJ_BACKEND_CPU;
    params.num_threads = threads;
    camproj_context *cpu = nullptr, *gpu = nullptr;
    check(camproj_context_create(&params, &cpu), "cpu context");
    if (want_vulkan) {
        camproj_context_params vp = params;
        vp.backend = CAMPROJ_BACKEND_VULKAN;
        if (camproj_context_create(&vp, &gpu) != CAMPROJ_OK)
            std::printf("no Vulkan context: %s\n", camproj_last_error_message());
    }
    std::printf("camproj map benchmark: Brown-Conrady 5 coefficients, float maps, %u thread%s, "
                "median of %d%s%s\n",
                threads, threads == 1 ? "" : "s", repeats, gpu ? ", vulkan on " : "",
                gpu ? camproj_context_device_name(gpu) : "");
    const double D[5] = {-0.26637260909660682, -0.038588898922304653, 0.0017831947042852964,
                         -0.00028122100441115472, 0.23839153080878486};
    const int sizes[2][2] = {{1920, 1080}, {3840, 2160}};
    for (const auto &sz : sizes) {
        int w = sz[0], h = sz[1];
        // The sample camera (640x480) scaled to this image size.
        double s = w / 640.0;
        camproj_intrinsics k = {535.91573396163199 * s, 535.91573396163199 * s, 0,
                                342.28315473308373 * s, h / 2.0};
        camproj_distortion dist;
        check(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, D, 5, &dist), "lens");
        camproj_camera cam;
        check(camproj_camera_init_perspective(&k, nullptr, &dist, static_cast<uint32_t>(w),
                                              static_cast<uint32_t>(h), &cam),
              "camera");
        cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
        cv::Mat cvD(1, 5, CV_64F, const_cast<double *>(D));
        cv::Mat m1, m2, m12, unused;
        double t_cv1 = median_ms(repeats, [&] {
            cv::initUndistortRectifyMap(K, cvD, cv::noArray(), K, cv::Size(w, h), CV_32FC1, m1, m2);
        });
        double t_cv2 = median_ms(repeats, [&] {
            cv::initUndistortRectifyMap(K, cvD, cv::noArray(), K, cv::Size(w, h), CV_32FC2, m12,
                                        unused);
        });
        std::vector<float> x(static_cast<size_t>(w) * h), y(x.size()), xy(2 * x.size());
        camproj_map_outputs planar = {{},
                                      {x.data(), static_cast<uint32_t>(w), static_cast<uint32_t>(h),
                                       4 * size_t(w), 1, CAMPROJ_PIXEL_F32},
                                      {y.data(), static_cast<uint32_t>(w), static_cast<uint32_t>(h),
                                       4 * size_t(w), 1, CAMPROJ_PIXEL_F32},
                                      {}};
        camproj_map_outputs inter = {{xy.data(), static_cast<uint32_t>(w), static_cast<uint32_t>(h),
                                      8 * size_t(w), 2, CAMPROJ_PIXEL_F32},
                                     {},
                                     {},
                                     {}};
        double t_c1 = median_ms(repeats, [&] {
            check(camproj_undistort_map(cpu, &cam, nullptr, &planar, nullptr), "map");
        });
        double t_c2 = median_ms(repeats, [&] {
            check(camproj_undistort_map(cpu, &cam, nullptr, &inter, nullptr), "map");
        });
        // Agreement with OpenCV, so that the timings compare the same work.
        double diff = 0;
        for (int r = 0; r < h; r += 7)
            for (int c = 0; c < w; c += 7) {
                size_t i = size_t(r) * w + c;
                diff = std::max(diff, std::hypot(double(x[i]) - m1.at<float>(r, c),
                                                 double(y[i]) - m2.at<float>(r, c)));
            }
        std::printf("%dx%d (%.1f Mpx):\n", w, h, w * h / 1e6);
        std::printf("  %-44s %8.2f ms\n", "cv::initUndistortRectifyMap CV_32FC1", t_cv1);
        std::printf("  %-44s %8.2f ms\n", "cv::initUndistortRectifyMap CV_32FC2", t_cv2);
        std::printf("  %-44s %8.2f ms  %.2fx\n", "camproj cpu, planar", t_c1, t_cv1 / t_c1);
        std::printf("  %-44s %8.2f ms  %.2fx\n", "camproj cpu, interleaved", t_c2, t_cv2 / t_c2);
        if (gpu) {
            std::vector<double> kernel;
            double t_g = median_ms(repeats, [&] {
                check(camproj_undistort_map(gpu, &cam, nullptr, &inter, nullptr), "map");
                kernel.push_back(double(camproj_last_kernel_time_ns()) / 1e6);
            });
            std::sort(kernel.begin(), kernel.end());
            std::printf("  %-44s %8.2f ms  %.2fx (kernel %.2f ms)\n",
                        "camproj vulkan, interleaved, end-to-end", t_g, t_cv2 / t_g,
                        kernel[kernel.size() / 2]);
        }
        std::printf("  camproj vs OpenCV on sampled pixels: max %.3g px\n", diff);
    }
    camproj_context_destroy(gpu);
    camproj_context_destroy(cpu);
    return 0;
}
