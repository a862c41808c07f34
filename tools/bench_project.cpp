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
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "bench_util.h"
#if CAMPROJ_TOOL_HAVE_VULKAN
#include "vk_bandwidth.h"
#endif

namespace
{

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

// A cloud in front of the camera, spread over its field of view (world frame).
cv::Mat make_cloud(const Scene &sc, size_t n, bool use_float)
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

double value_at(const std::vector<unsigned char> &buf, size_t i, bool use_float)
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
cv::Mat make_pixels(size_t n, bool use_float)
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

// Undistortion of pixels to normalised points: camproj_undistort_pixels with its default
// criteria (converged to 1e-10 px) against cv::undistortPoints with its default criteria
// (5 fixed-point iterations, which leave up to ~1e-3 px near this lens's corners).
void bench_undistort_points(const Scene &sc, camproj_context *cpu, size_t n, bool use_float,
                            int repeats, Report &report)
{
    const camproj_scalar_type type = use_float ? CAMPROJ_SCALAR_FLOAT32 : CAMPROJ_SCALAR_FLOAT64;
    const size_t scalar = use_float ? sizeof(float) : sizeof(double);
    cv::Mat px = make_pixels(n, use_float);
    cv::Mat cvK(3, 3, CV_64F, const_cast<double *>(sc.K)),
        cvD(5, 1, CV_64F, const_cast<double *>(sc.D));
    std::vector<unsigned char> out(2 * scalar * n), status(n);
    camproj_input_view in = camproj_input_packed(px.data, n, 2, type);
    camproj_undistort_outputs outputs = {
        camproj_output_packed(out.data(), n, 2, type),
        camproj_output_packed(status.data(), n, 1, CAMPROJ_SCALAR_UINT8)};
    camproj_point_counts counts{};
    double t_cpu = median_ms(repeats, [&] {
        check(camproj_undistort_pixels(cpu, &sc.cam, &in, nullptr, &outputs, &counts),
              "undistort");
    });
    cv::Mat cv_out;
    double t_cv = median_ms(repeats, [&] { cv::undistortPoints(px, cv_out, cvK, cvD); });
    double mp = static_cast<double>(n) / 1e6;
    const std::string bench_case = "undistortion " + std::to_string(n) + " points";
    report.note("%zu distorted pixels to normalised points:\n", n);
    report.result(bench_case, "cv::undistortPoints (5 iterations)", t_cv, mp / (t_cv / 1e3),
                  "Mpts/s");
    char comment[96];
    std::snprintf(comment, sizeof comment, "%.2fx OpenCV, %zu of %zu converged", t_cv / t_cpu,
                  counts.counts[CAMPROJ_POINT_OK], n);
    report.result(bench_case, "camproj cpu (converged, 1e-10 px)", t_cpu, mp / (t_cpu / 1e3),
                  "Mpts/s", comment);
    // The two agree up to OpenCV's unconverged iterations (in pixels through fx).
    double diff = 0;
    for (size_t i = 0; i < n; i += 97) {
        if (status[i] != CAMPROJ_POINT_OK)
            continue;
        double cx = use_float ? cv_out.at<cv::Vec2f>(int(i))[0] : cv_out.at<cv::Vec2d>(int(i))[0];
        double cy = use_float ? cv_out.at<cv::Vec2f>(int(i))[1] : cv_out.at<cv::Vec2d>(int(i))[1];
        diff = std::max(diff, sc.K[0] * std::hypot(value_at(out, 2 * i, use_float) - cx,
                                                   value_at(out, 2 * i + 1, use_float) - cy));
    }
    report.note("  camproj vs cv::undistortPoints on sampled points: max %.3g px (OpenCV stops "
                "after 5 iterations)\n",
                diff);
}

} // namespace

int bench_projection(int argc, char **argv, Report &report)
{
    std::vector<size_t> sizes = {1000000, 10000000};
    unsigned threads = std::max(1u, std::thread::hardware_concurrency());
    int repeats = 7;
    bool use_float = false, want_vulkan = true;
    for (int i = 1; i < argc; i++) {
        std::string a = argv[i];
        if (a == "--points" && i + 1 < argc) {
            sizes.clear();
            std::string list = argv[++i];
            for (size_t pos = 0; pos < list.size();) {
                size_t end = list.find(',', pos);
                if (end == std::string::npos)
                    end = list.size();
                sizes.push_back(std::strtoull(list.substr(pos, end - pos).c_str(), nullptr, 10));
                pos = end + 1;
            }
        } else if (a == "--threads" && i + 1 < argc) {
            threads = static_cast<unsigned>(std::atoi(argv[++i]));
        } else if (a == "--repeats" && i + 1 < argc) {
            repeats = std::atoi(argv[++i]);
        } else if (a == "--float32") {
            use_float = true;
        } else if (a == "--no-vulkan") {
            want_vulkan = false;
        } else {
            std::fprintf(stderr,
                         "usage: camproj bench %s [--points N[,N...]] [--threads T] [--repeats R] "
                         "[--float32] [--no-vulkan] [--json]\n",
                         argv[0]);
            return 2;
        }
    }
    if (threads < 1 || repeats < 1 || sizes.empty() ||
        std::find(sizes.begin(), sizes.end(), size_t{0}) != sizes.end()) {
        std::fprintf(stderr, "threads, repeats and point counts must be >= 1\n");
        return 2;
    }
    report.threads = threads;
    cv::setNumThreads(static_cast<int>(threads));
    // Same thread count for lavapipe, whose compute threads are Mesa's (read when the
    // device is created); a value the user set wins. No effect on real GPUs.
    setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 0);

    Scene sc;
    camproj_intrinsics k;
    check(camproj_intrinsics_from_pixels(sc.K[0], sc.K[4], sc.K[1], sc.K[2], sc.K[5], &k),
          "intrinsics");
    camproj_extrinsics ext;
    check(camproj_extrinsics_from_rvec_tvec({sc.rvec[0], sc.rvec[1], sc.rvec[2]},
                                            {sc.tvec[0], sc.tvec[1], sc.tvec[2]}, &ext),
          "extrinsics");
    camproj_distortion dist;
    check(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, sc.D, 5, &dist), "distortion");
    check(camproj_camera_init_perspective(&k, &ext, &dist, 640, 480, &sc.cam), "camera");

    camproj_context_params params = camproj_context_params_default();
    params.backend = CAMPROJ_BACKEND_CPU;
    params.num_threads = threads;
    camproj_context *cpu = nullptr;
    check(camproj_context_create(&params, &cpu), "cpu context");

    camproj_context *gpu = nullptr;
    double t_create_cpu = median_ms(5, [&] {
        camproj_context *c = nullptr;
        check(camproj_context_create(&params, &c), "cpu context");
        camproj_context_destroy(c);
    });
    double t_create_vk = -1, t_create_cold = -1;
    if (want_vulkan) {
        camproj_context_params vp = params;
        vp.backend = CAMPROJ_BACKEND_VULKAN;
        auto create_destroy = [&] {
            camproj_context *c = nullptr;
            check(camproj_context_create(&vp, &c), "vulkan context");
            camproj_context_destroy(c);
        };
        if (camproj_context_create(&vp, &gpu) == CAMPROJ_OK) {
            // Creation with the on-disk pipeline cache in a fresh folder: the first context
            // compiles every kernel, the later ones read them back.
            const char *user = std::getenv("CAMPROJ_PIPELINE_CACHE");
            std::string saved = user ? user : "";
            char folder[] = "/tmp/camproj-bench-cache-XXXXXX";
            if (mkdtemp(folder)) {
                setenv("CAMPROJ_PIPELINE_CACHE", folder, 1);
                auto t0 = std::chrono::steady_clock::now();
                create_destroy();
                t_create_cold =
                    std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                        .count();
                t_create_vk = median_ms(5, create_destroy);
                std::error_code ec;
                std::filesystem::remove_all(folder, ec);
                if (user)
                    setenv("CAMPROJ_PIPELINE_CACHE", saved.c_str(), 1);
                else
                    unsetenv("CAMPROJ_PIPELINE_CACHE");
            } else {
                t_create_vk = median_ms(5, create_destroy);
            }
        } else {
            report.note("no Vulkan context: %s\n", camproj_last_error_message());
        }
    }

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
        report.note("vulkan device: %s (host memory import: %s)\n", info.device_name,
                    info.host_memory_import ? "yes" : "no");
    }
    report.note("context creation: cpu %.3f ms", t_create_cpu);
    if (gpu && t_create_cold >= 0)
        report.note(", vulkan %.1f ms the first time (empty pipeline cache), %.1f ms later "
                    "(pipeline cache on disk)",
                    t_create_cold, t_create_vk);
    else if (gpu)
        report.note(", vulkan %.1f ms", t_create_vk);
    report.note("\n");
    if (gpu && t_create_cold >= 0) {
        report.result("vulkan context creation", "first, empty pipeline cache", t_create_cold,
                      1e3 / t_create_cold, "contexts/s");
        report.result("vulkan context creation", "later, pipeline cache on disk", t_create_vk,
                      1e3 / t_create_vk, "contexts/s");
    }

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
        check(camproj_context_vulkan_handles(gpu, &h), "handles");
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
                check(camproj_project_resident_points(gpu, &sc.cam, res, &out, nullptr),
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
    }
    camproj_context_destroy(gpu);
    camproj_context_destroy(cpu);
    return 0;
}
