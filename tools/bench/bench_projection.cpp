// Projection benchmark (`camproj bench projection`): camproj's CPU and Vulkan paths against
// cv::projectPoints, in one run, with the same thread count, on the same points and camera.
// Prints medians and ratios.
//
//   camproj bench projection [--points N[,N...]] [--threads T] [--repeats R] [--float32]
//                            [--no-vulkan] [--json]
//
// Vulkan figures: "end-to-end" is a camproj_project_points call from host input to host
// output, transfers included; "kernel-only" is the device time of the compute dispatches
// (GPU timestamps) on resident points. Context creation and the latency of a 1000-point
// call are printed too. The Vulkan device is the one the library picks (override with
// CAMPROJ_VULKAN_DEVICE); on lavapipe it shares the CPU's cores with everything else.
#include <camproj/camproj.h>
#define CAMPROJ_EXPERIMENTAL 1 // camproj_last_kernel_time_ns
#include <camproj/experimental.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "harness.h"
#include "bench_contexts.h"
#include "scene.h"
#if CAMPROJ_TOOL_HAVE_VULKAN
#include "vk_bandwidth.h"
#endif
int bench_projection(int argc, char **argv, Report &report)
{
    BenchOptions o;
    o.points = {1000000, 10000000};
    if (!parse_bench_options(argc, argv, TAKES_POINT_LIST | TAKES_FLOAT32, o))
        return 2;
    const std::vector<size_t> &sizes = o.points;
    const unsigned threads = o.threads;
    const int repeats = o.repeats;
    const bool use_float = o.use_float, want_vulkan = o.want_vulkan;
    report.threads = threads;
    cv::setNumThreads(static_cast<int>(threads));
    // Same thread count for lavapipe, whose compute threads are Mesa's (read when the
    // device is created); a value the user set wins. No effect on real GPUs.
    setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 0);

    Scene sc;
    camproj_distortion dist;
    check(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, sc.D, 5, &dist), "distortion");
    sc.cam = scene_camera(sc, dist);

    camproj_context_options params = camproj_context_options_default();
    params.backend = CAMPROJ_BACKEND_CPU;
    params.num_threads = threads;
    camproj_context *cpu = nullptr;
    check(camproj_context_create(&params, &cpu), "cpu context");

    camproj_context *gpu = nullptr;
    const ContextTimes times = time_context_creation(params, sc.cam, want_vulkan, report, &gpu);
    const camproj_scalar_type type = use_float ? CAMPROJ_SCALAR_FLOAT32 : CAMPROJ_SCALAR_FLOAT64;
    const size_t scalar = use_float ? sizeof(float) : sizeof(double);
    cv::Mat cvK(3, 3, CV_64F, sc.K), cvD(5, 1, CV_64F, sc.D);
    cv::Mat cvR(3, 1, CV_64F, sc.rvec), cvT(3, 1, CV_64F, sc.tvec);

    report.note("camproj projection benchmark: Brown-Conrady 5 coefficients, %s input and "
                "output, %u thread%s, median of %d\n",
                use_float ? "float32" : "float64", threads, threads == 1 ? "" : "s", repeats);
    camproj_context_info info{};
    camproj_context_get_info(cpu, &info);
    report.note("cpu backend's vectorised loops: %s (CAMPROJ_CPU_SIMD lowers it)\n", info.cpu_simd);
    if (gpu) {
        camproj_context_get_info(gpu, &info);
        report.note("vulkan device: %s (host memory import: %s, 64-bit depth atomics: %s)\n",
                    info.device_name, info.host_memory_import ? "yes" : "no",
                    info.depth_atomics_64 ? "yes" : "no");
    }
    report_context_creation(times, gpu != nullptr, report);

    // Latency of a small call.
    {
        const size_t m = 1000;
        cv::Mat small = make_cloud(sc, m, use_float);
        std::vector<unsigned char> uv(2 * scalar * m), st(m);
        camproj_input_view in = camproj_input_packed(small.data, m, 3, type);
        camproj_projection_outputs out = {
            camproj_output_packed(uv.data(), m, 2, type),
            {},
            camproj_output_packed(st.data(), m, 1, CAMPROJ_SCALAR_UINT8)};
        cv::Mat cv_uv;
        double l_cpu = median_ms(51, [&] {
            check(camproj_project_points(cpu, &sc.cam, &in, &out, nullptr), "project");
        });
        double l_cv = median_ms(51, [&] { cv::projectPoints(small, cvR, cvT, cvK, cvD, cv_uv); });
        report.note("1000-point call latency: camproj cpu %.1f us, cv::projectPoints %.1f us",
                    l_cpu * 1e3, l_cv * 1e3);
        if (gpu) {
            double l_vk = median_ms(51, [&] {
                check(camproj_project_points(gpu, &sc.cam, &in, &out, nullptr), "project");
            });
            report.note(", camproj vulkan %.1f us", l_vk * 1e3);
        }
        report.note("\n");
    }

    double bandwidth = -1;
#if CAMPROJ_TOOL_HAVE_VULKAN
    if (gpu) {
        camproj_vulkan_handles h;
        check(camproj_context_get_vulkan_handles(gpu, &h), "handles");
        bandwidth = measure_copy_bandwidth(h, size_t{256} << 20);
        if (bandwidth > 0)
            report.note("device memory bandwidth: %.1f GB/s (median 256 MiB device-local "
                        "vkCmdCopyBuffer, read + write, GPU timestamps)\n",
                        bandwidth);
    }
#endif

    for (size_t n : sizes) {
        cv::Mat pts = make_cloud(sc, n, use_float);
        double mp = static_cast<double>(n) / 1e6;
        std::vector<unsigned char> uv(2 * scalar * n), status(n);
        camproj_input_view in = camproj_input_packed(pts.data, n, 3, type);
        camproj_projection_outputs out = {
            camproj_output_packed(uv.data(), n, 2, type),
            {},
            camproj_output_packed(status.data(), n, 1, CAMPROJ_SCALAR_UINT8)};
        cv::Mat cv_uv;
        double t_cpu = median_ms(repeats, [&] {
            check(camproj_project_points(cpu, &sc.cam, &in, &out, nullptr), "project");
        });
        std::vector<unsigned char> uv_cpu = uv, status_cpu = status;
        std::vector<unsigned char> uv_plain(uv.size()), status_plain(n);
        double t_plain = median_ms(repeats, [&] {
            if (use_float)
                plain_loop(sc, reinterpret_cast<const float *>(pts.data), n,
                           reinterpret_cast<float *>(uv_plain.data()), status_plain.data(),
                           threads);
            else
                plain_loop(sc, reinterpret_cast<const double *>(pts.data), n,
                           reinterpret_cast<double *>(uv_plain.data()), status_plain.data(),
                           threads);
        });
        double t_cv =
            median_ms(repeats, [&] { cv::projectPoints(pts, cvR, cvT, cvK, cvD, cv_uv); });

        // The paths must agree, or the timing compares different work.
        double cv_diff = 0;
        for (size_t i = 0; i < n; i += 97) {
            if (status_cpu[i] != CAMPROJ_POINT_OK)
                continue;
            double cu = use_float ? cv_uv.at<cv::Vec2f>(int(i))[0] : cv_uv.at<cv::Vec2d>(int(i))[0];
            double cvv =
                use_float ? cv_uv.at<cv::Vec2f>(int(i))[1] : cv_uv.at<cv::Vec2d>(int(i))[1];
            cv_diff = std::max(cv_diff, std::hypot(value_at(uv_cpu, 2 * i, use_float) - cu,
                                                   value_at(uv_cpu, 2 * i + 1, use_float) - cvv));
        }

        report.note("%zu points:\n", n);
        const std::string bench_case = "projection " + std::to_string(n) + " points";
        auto line = [&](const char *what, double ms, double mpts) {
            report.result(bench_case, what, ms, mpts / (ms / 1e3), "Mpts/s");
        };
        line("cv::projectPoints", t_cv, mp);
        line("plain loop (double, OpenMP)", t_plain, mp);
        line("camproj cpu", t_cpu, mp);
        if (gpu) {
            std::vector<double> kernel_ms;
            double t_vk = median_ms(repeats, [&] {
                check(camproj_project_points(gpu, &sc.cam, &in, &out, nullptr), "project");
                kernel_ms.push_back(double(camproj_last_kernel_time_ns()) / 1e6);
            });
            std::sort(kernel_ms.begin(), kernel_ms.end());
            camproj_resident_points *res = nullptr;
            check(camproj_resident_points_create(gpu, &in, &res), "resident points");
            std::vector<double> resident_kernel_ms;
            double t_res = median_ms(repeats, [&] {
                check(camproj_project_points_resident(gpu, &sc.cam, res, &out, nullptr),
                      "project resident");
                resident_kernel_ms.push_back(double(camproj_last_kernel_time_ns()) / 1e6);
            });
            std::sort(resident_kernel_ms.begin(), resident_kernel_ms.end());
            camproj_resident_points_destroy(res);
            check(camproj_project_points(gpu, &sc.cam, &in, &out, nullptr), "project");
            double gpu_diff = 0;
            size_t status_diff = 0;
            for (size_t i = 0; i < n; i++) {
                if (status[i] != status_cpu[i]) {
                    status_diff++;
                    continue;
                }
                if (status[i] != CAMPROJ_POINT_OK)
                    continue;
                gpu_diff =
                    std::max(gpu_diff, std::hypot(value_at(uv, 2 * i, use_float) -
                                                      value_at(uv_cpu, 2 * i, use_float),
                                                  value_at(uv, 2 * i + 1, use_float) -
                                                      value_at(uv_cpu, 2 * i + 1, use_float)));
            }
            line("camproj vulkan end-to-end", t_vk, mp);
            if (!kernel_ms.empty() && kernel_ms[kernel_ms.size() / 2] > 0)
                line("camproj vulkan end-to-end: its kernels", kernel_ms[kernel_ms.size() / 2], mp);
            line("camproj vulkan resident points", t_res, mp);
            double k_ms =
                resident_kernel_ms.empty() ? 0 : resident_kernel_ms[resident_kernel_ms.size() / 2];
            if (k_ms > 0) {
                line("camproj vulkan kernel-only", k_ms, mp);
                if (bandwidth > 0) {
                    // Bytes the resident kernel moves per point: float32 xyz in, pixels out
                    // in the output type, one status byte.
                    double bytes = 12.0 + 2.0 * double(scalar) + 1.0;
                    double gbs = bytes * double(n) / (k_ms / 1e3) / 1e9;
                    report.note("  kernel-only traffic %.1f GB/s = %.0f%% of the measured "
                                "bandwidth\n",
                                gbs, 100.0 * gbs / bandwidth);
                }
            }
            report.note("  ratio vulkan end-to-end / OpenCV throughput: %.2fx\n", t_cv / t_vk);
            report.note("  vulkan vs cpu: max %.3g px over points ok on both, %zu status "
                        "differences\n",
                        gpu_diff, status_diff);
        }
        report.note("  ratio camproj cpu / OpenCV throughput: %.2fx; camproj cpu / plain loop: "
                    "%.2fx\n",
                    t_cv / t_cpu, t_plain / t_cpu);
        report.note("  cpu vs OpenCV on sampled points: max %.3g px\n", cv_diff);
        double plain_diff = 0;
        for (size_t i = 0; i < n; i += 97)
            if (status_cpu[i] == CAMPROJ_POINT_OK)
                plain_diff =
                    std::max(plain_diff, std::hypot(value_at(uv_cpu, 2 * i, use_float) -
                                                        value_at(uv_plain, 2 * i, use_float),
                                                    value_at(uv_cpu, 2 * i + 1, use_float) -
                                                        value_at(uv_plain, 2 * i + 1, use_float)));
        report.note("  cpu vs the plain loop on sampled points: max %.3g px\n", plain_diff);
        bench_undistort_points(sc, cpu, n, use_float, repeats, report);
        bench_depth(sc, cpu, gpu, pts, n, use_float, repeats, report);
        bench_color_sampling(cpu, gpu, camera_1080p(sc), pts.data, n, use_float, repeats, report);
        bench_rig(cpu, gpu, camera_1080p(sc), pts.data, n, use_float, repeats, report);
        if (n == sizes.front()) {
            bench_layouts(sc, cpu, pts, n, use_float, threads, repeats, report);
            bench_jacobians(sc, cpu, pts, n, use_float, repeats, report);
        }
    }
    bench_depth_to_cloud(cpu, gpu, camera_1080p(sc), repeats, report);
    bench_color_views(cpu, repeats, report);
    camproj_context_destroy(gpu);
    camproj_context_destroy(cpu);
    return 0;
}

