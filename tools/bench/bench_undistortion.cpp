// Image undistortion benchmark (`camproj bench undistortion`): camproj remap, undistorter (map and
// fused) and map generation, on the CPU and Vulkan backends, against cv::remap (float and
// fixed-point maps), cv::undistort and cv::initUndistortRectifyMap, in one run, same thread count,
// medians of repeated runs: 1920x1080 and 3840x2160, 8-bit 1, 3 and 4 channels, bilinear,
// constant border, through the quick start's camera scaled to each size.
//
//   camproj bench undistortion [--threads T] [--repeats R] [--no-vulkan] [--size WxH] [--json]
#include <camproj/camproj.h>
#define CAMPROJ_EXPERIMENTAL 1 // camproj_last_kernel_time_ns
#include <camproj/experimental.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "harness.h"
#include "../camproj/mat_view.h"

namespace
{

camproj_image_view view_of(const cv::Mat &m)
{
    camproj_pixel_type type = CAMPROJ_PIXEL_U8;
    if (!pixel_type_of(m.depth(), &type)) {
        std::fprintf(stderr, "bench: no camproj pixel type for OpenCV depth %d\n", m.depth());
        std::exit(1);
    }
    return mat_view(m, type);
}

// A textured test frame: smooth gradients plus fine detail, so interpolation matters.
cv::Mat test_frame(int w, int h, int channels)
{
    cv::Mat m(h, w, CV_8UC(channels));
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            for (int c = 0; c < channels; c++)
                m.ptr<uint8_t>(y)[x * channels + c] =
                    static_cast<uint8_t>((x * (c + 1) + y * 3 + ((x / 7 + y / 5) % 2) * 40) & 0xff);
    return m;
}

double max_diff(const cv::Mat &a, const cv::Mat &b)
{
    cv::Mat d;
    cv::absdiff(a, b, d);
    double mx = 0;
    cv::minMaxLoc(d.reshape(1), nullptr, &mx);
    return mx;
}

// camproj's CPU remap against cv::remap with float maps for every pixel type, channel
// count and interpolation (constant border), on the undistortion map.
void remap_matrix(camproj_context *cpu, int w, int h, const cv::Mat &m1, const cv::Mat &m2,
                  const camproj_map_view &map, int repeats, const Report &report)
{
    const double mpx = w * h / 1e6;
    const std::string size = std::to_string(w) + "x" + std::to_string(h);
    report.note(" remap, every type (camproj cpu / cv::remap with float maps):\n");
    struct Interp {
        const char *name;
        camproj_interpolation camproj;
        int cv;
    };
    static const Interp interps[] = {{"nearest", CAMPROJ_INTERPOLATION_NEAREST, cv::INTER_NEAREST},
                                     {"bilinear", CAMPROJ_INTERPOLATION_BILINEAR, cv::INTER_LINEAR},
                                     {"bicubic", CAMPROJ_INTERPOLATION_BICUBIC, cv::INTER_CUBIC}};
    for (int depth : {CV_8U, CV_16U, CV_32F})
        for (const Interp &in : interps)
            for (int channels : {1, 3, 4}) {
                cv::Mat src;
                test_frame(w, h, channels).convertTo(src, depth, depth == CV_16U ? 257.0 : 1.0);
                cv::Mat cv_out, out(h, w, src.type());
                camproj_image_view sv = view_of(src), ov = view_of(out);
                camproj_remap_options opt = camproj_remap_options_default();
                opt.interpolation = in.camproj;
                double t_cv = median_ms(
                    repeats, [&] { cv::remap(src, cv_out, m1, m2, in.cv, cv::BORDER_CONSTANT); });
                double t = median_ms(
                    repeats, [&] { check(camproj_remap(cpu, &sv, &map, &ov, &opt), "remap"); });
                const char *type = depth == CV_8U ? "u8" : (depth == CV_16U ? "u16" : "f32");
                const std::string bench_case =
                    "remap " + size + " " + std::to_string(channels) + "ch " + type + " " + in.name;
                report.note("  %s:\n", bench_case.c_str());
                report.result(bench_case, "cv::remap, float maps", t_cv, mpx / (t_cv / 1e3),
                              "Mpx/s");
                report.result(bench_case, "camproj remap, cpu", t, mpx / (t / 1e3), "Mpx/s",
                              fmt("%.2fx cv::remap", t_cv / t));
            }
}

} // namespace

int bench_undistortion(int argc, char **argv, Report &report)
{
    BenchOptions o;
    o.sizes = {{1920, 1080}, {3840, 2160}};
    if (!parse_bench_options(argc, argv, TAKES_SIZE, o))
        return 2;
    const unsigned threads = o.threads;
    const int repeats = o.repeats;
    const bool want_vulkan = o.want_vulkan;
    const std::vector<std::pair<int, int>> &sizes = o.sizes;
    report.threads = threads;
    cv::setNumThreads(static_cast<int>(threads));

    camproj_context *cpu = nullptr, *gpu = nullptr;
    bench_contexts(threads, want_vulkan, report, &cpu, &gpu);
    report.note("camproj undistortion benchmark: Brown-Conrady 5 coefficients, 8-bit, bilinear, "
                "%u thread%s, median of %d%s%s\n",
                threads, threads == 1 ? "" : "s", repeats, gpu ? ", vulkan on " : "",
                gpu ? camproj_context_device_name(gpu) : "");
    const double D[5] = {-0.26637260909660682, -0.038588898922304653, 0.0017831947042852964,
                         -0.00028122100441115472, 0.23839153080878486};
    for (auto [w, h] : sizes) {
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
        report.note("%dx%d (%.1f Mpx):\n", w, h, w * h / 1e6);
        const double mpx = w * h / 1e6;
        const std::string size = std::to_string(w) + "x" + std::to_string(h);
        const std::string map_case = "undistort map " + size;

        // Maps, planar (CV_32FC1 pairs) and interleaved (CV_32FC2).
        cv::Mat m1, m2, m12, unused, fixed1, fixed2;
        double t_cvmap = median_ms(repeats, [&] {
            cv::initUndistortRectifyMap(K, cvD, cv::noArray(), K, cv::Size(w, h), CV_32FC1, m1, m2);
        });
        double t_cvmap2 = median_ms(repeats, [&] {
            cv::initUndistortRectifyMap(K, cvD, cv::noArray(), K, cv::Size(w, h), CV_32FC2, m12,
                                        unused);
        });
        cv::convertMaps(m1, m2, fixed1, fixed2, CV_16SC2);
        cv::Mat mx(h, w, CV_32F), my(h, w, CV_32F), mxy(h, w, CV_32FC2);
        camproj_map_outputs planar = {{}, view_of(mx), view_of(my), {}};
        camproj_map_outputs inter = {view_of(mxy), {}, {}, {}};
        double t_map = median_ms(repeats, [&] {
            check(camproj_undistort_map(cpu, &cam, nullptr, &planar, nullptr), "map");
        });
        double t_map2 = median_ms(repeats, [&] {
            check(camproj_undistort_map(cpu, &cam, nullptr, &inter, nullptr), "map");
        });
        // Agreement with OpenCV on every 7th pixel, so that the timings compare the same work.
        double agree = 0;
        for (int r = 0; r < h; r += 7)
            for (int c = 0; c < w; c += 7)
                agree =
                    std::max(agree, std::hypot(double(mx.at<float>(r, c)) - m1.at<float>(r, c),
                                               double(my.at<float>(r, c)) - m2.at<float>(r, c)));
        report.result(map_case, "cv::initUndistortRectifyMap (CV_32FC1)", t_cvmap,
                      mpx / (t_cvmap / 1e3), "Mpx/s");
        report.result(map_case, "cv::initUndistortRectifyMap (CV_32FC2)", t_cvmap2,
                      mpx / (t_cvmap2 / 1e3), "Mpx/s");
        report.result(map_case, "camproj map, cpu, planar", t_map, mpx / (t_map / 1e3), "Mpx/s",
                      fmt("%.2fx OpenCV (max %.3g px from it)", t_cvmap / t_map, agree));
        report.result(map_case, "camproj map, cpu, interleaved", t_map2, mpx / (t_map2 / 1e3),
                      "Mpx/s", fmt("%.2fx OpenCV", t_cvmap2 / t_map2));
        if (gpu) {
            std::vector<double> kernel;
            double t_gmap = median_ms(repeats, [&] {
                check(camproj_undistort_map(gpu, &cam, nullptr, &inter, nullptr), "map");
                kernel.push_back(double(camproj_last_kernel_time_ns()) / 1e6);
            });
            std::sort(kernel.begin(), kernel.end());
            report.result(
                map_case, "camproj map, vulkan, interleaved, end-to-end", t_gmap,
                mpx / (t_gmap / 1e3), "Mpx/s",
                fmt("%.2fx OpenCV (kernel %.2f ms)", t_cvmap2 / t_gmap, kernel[kernel.size() / 2]));
        }
        // A compact map (undistorter.h): its creation is its map generation.
        {
            camproj_undistorter_options cu = camproj_undistorter_options_default();
            cu.max_map_error = 0.01;
            camproj_undistorter *u = nullptr;
            double t_compact = median_ms(repeats, [&] {
                camproj_undistorter_destroy(u);
                check(camproj_undistorter_create(cpu, &cam, CAMPROJ_PIXEL_U8, 3, &cu, &u),
                      "compact undistorter");
            });
            camproj_undistorter_info info;
            check(camproj_undistorter_get_info(u, &info), "info");
            camproj_undistorter_destroy(u);
            report.result(map_case, "camproj compact map 0.01 px, cpu", t_compact,
                          mpx / (t_compact / 1e3), "Mpx/s",
                          fmt("%.2fx OpenCV (spacing %.0f, %.4f px, %.0f KB)", t_cvmap2 / t_compact,
                              info.grid_spacing, info.map_error, double(info.map_bytes) / 1024));
        }
        camproj_map_view map = {{}, view_of(mx), view_of(my)};

        for (int channels : {1, 3, 4}) {
            cv::Mat src = test_frame(w, h, channels);
            cv::Mat cv_out, cv_fixed, cv_und, out(h, w, src.type());
            camproj_image_view sv = view_of(src), ov = view_of(out);
            double t_cv = median_ms(repeats, [&] {
                cv::remap(src, cv_out, m1, m2, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
            });
            double t_cvfixed = median_ms(repeats, [&] {
                cv::remap(src, cv_fixed, fixed1, fixed2, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
            });
            double t_cvund = median_ms(repeats, [&] { cv::undistort(src, cv_und, K, cvD); });
            double t_remap = median_ms(
                repeats, [&] { check(camproj_remap(cpu, &sv, &map, &ov, nullptr), "remap"); });
            double d_remap = max_diff(out, cv_out);
            report.note(" %d channel%s:\n", channels, channels == 1 ? "" : "s");
            const std::string remap_case =
                "remap " + size + " " + std::to_string(channels) + "ch u8";
            const std::string und_case =
                "undistort " + size + " " + std::to_string(channels) + "ch u8";
            auto rate = [&](double ms) { return mpx / (ms / 1e3); };
            report.result(remap_case, "cv::remap, float maps", t_cv, rate(t_cv), "Mpx/s");
            report.result(remap_case, "cv::remap, fixed-point maps (CV_16SC2)", t_cvfixed,
                          rate(t_cvfixed), "Mpx/s");
            report.result(und_case, "cv::undistort", t_cvund, rate(t_cvund), "Mpx/s");
            report.result(remap_case, "camproj remap, cpu", t_remap, rate(t_remap), "Mpx/s",
                          fmt("%.2fx float, %.2fx fixed (max diff %g)", t_cv / t_remap,
                              t_cvfixed / t_remap, d_remap));
            // Undistorters: map kept, and fused; against cv::undistort.
            camproj_undistorter_options up = camproj_undistorter_options_default();
            for (camproj_context *ctx : {cpu, gpu}) {
                if (!ctx)
                    continue;
                const char *backend = ctx == cpu ? "cpu" : "vulkan";
                if (ctx == gpu) {
                    // Storage-buffer source (the default), then the sampled-image one.
                    for (const char *source : {"buffer", "image"}) {
                        setenv("CAMPROJ_VULKAN_REMAP", source, 1);
                        std::vector<double> kernel;
                        double t = median_ms(repeats, [&] {
                            check(camproj_remap(gpu, &sv, &map, &ov, nullptr), "remap");
                            kernel.push_back(double(camproj_last_kernel_time_ns()) / 1e6);
                        });
                        std::sort(kernel.begin(), kernel.end());
                        char name[64];
                        std::snprintf(name, sizeof name, "camproj remap, vulkan e2e, %s source",
                                      source);
                        report.result(remap_case, name, t, rate(t), "Mpx/s",
                                      fmt("%.2fx float (kernel %.2f ms, max diff %g)", t_cv / t,
                                          kernel[kernel.size() / 2], max_diff(out, cv_out)));
                    }
                    unsetenv("CAMPROJ_VULKAN_REMAP");
                }
                for (int variant = 0; variant < 3; variant++) {
                    // map, fused, then a compact map of 0.01 px
                    const camproj_undistorter_mode mode =
                        variant == 1 ? CAMPROJ_UNDISTORTER_FUSED : CAMPROJ_UNDISTORTER_MAP;
                    up.mode = mode;
                    up.max_map_error = variant == 2 ? 0.01 : 0.0;
                    camproj_undistorter *u = nullptr;
                    check(camproj_undistorter_create(ctx, &cam, CAMPROJ_PIXEL_U8,
                                                     static_cast<unsigned>(channels), &up, &u),
                          "undistorter");
                    std::vector<double> kernel;
                    double t = median_ms(repeats, [&] {
                        check(camproj_undistorter_run(u, &sv, &ov), "undistort");
                        kernel.push_back(double(camproj_last_kernel_time_ns()) / 1e6);
                    });
                    std::sort(kernel.begin(), kernel.end());
                    char name[64], extra[64] = "";
                    static const char *const variants[3] = {"map", "fused", "compact 0.01 px"};
                    std::snprintf(name, sizeof name, "camproj undistorter, %s, %s", backend,
                                  variants[variant]);
                    if (ctx == gpu)
                        std::snprintf(extra, sizeof extra, "kernel %.2f ms",
                                      kernel[kernel.size() / 2]);
                    else if (variant != 1)
                        std::snprintf(extra, sizeof extra, "%.2fx CV_16SC2 remap", t_cvfixed / t);
                    report.result(und_case, name, t, rate(t), "Mpx/s",
                                  fmt("%.2fx cv::undistort (max diff %g)", t_cvund / t,
                                      max_diff(out, cv_und)) +
                                      (extra[0] ? std::string(", ") + extra : ""));
                    camproj_undistorter_destroy(u);
                }
            }
        }
        remap_matrix(cpu, w, h, m1, m2, map, repeats, report);
    }
    camproj_context_destroy(gpu);
    camproj_context_destroy(cpu);
    return 0;
}
