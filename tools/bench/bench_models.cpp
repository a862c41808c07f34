// The lens models benchmark (`camproj bench models`): each model's projection of a cloud
// all around a 1080p camera (rays up to 110 degrees off axis) and its 1080p pinhole
// undistortion map, on the CPU and Vulkan, against Kannala-Brandt's on the same work, and
// Mei's against cv::omnidir (projectPoints and initUndistortRectifyMap) in the same run
// with the same threads.
//
//   camproj bench models [--points N] [--threads T] [--repeats R] [--no-vulkan] [--json]
#include <camproj/camproj.h>

#include <opencv2/ccalib/omnidir.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdlib>
#include <random>
#include <thread>
#include <string>
#include <vector>

#include "harness.h"

namespace
{

struct Model {
    const char *name;
    camproj_distortion_model model;
    std::vector<double> coeffs;
    double focal_scale; // Mei's focal length is in its xi form
};

const Model models[] = {
    {"Brown-Conrady 5", CAMPROJ_DISTORTION_BROWN_CONRADY, {-0.05, 0.01, 1e-4, -1e-4, 0}, 1},
    {"Kannala-Brandt", CAMPROJ_DISTORTION_KANNALA_BRANDT, {0.02, -0.004, 1e-3, -2e-4}, 1},
    {"UCM", CAMPROJ_DISTORTION_UNIFIED, {0.6}, 1},
    {"EUCM", CAMPROJ_DISTORTION_EXTENDED_UNIFIED, {0.63, 1.1}, 1},
    {"double sphere", CAMPROJ_DISTORTION_DOUBLE_SPHERE, {-0.2, 0.59}, 1},
    {"FOV", CAMPROJ_DISTORTION_FOV, {0.9}, 1},
    {"Mei", CAMPROJ_DISTORTION_MEI, {1.2, -0.05, 0.004, -2e-4, 3e-4}, 2.2},
    {"Fisheye624",
     CAMPROJ_DISTORTION_FISHEYE624,
     {0.02, -0.004, 1e-3, -2e-4, 3e-5, -2e-6, 4e-4, -3e-4, 2e-4, -1e-5, -1e-4, 2e-5},
     1},
    {"thin-prism fisheye",
     CAMPROJ_DISTORTION_THIN_PRISM_FISHEYE,
     {0.015, -0.003, 3e-4, -2e-4, 4e-4, -3e-5, 2e-4, -1e-4},
     1},
};

camproj_camera model_camera(const Model &m)
{
    camproj_distortion d;
    check(camproj_distortion_init(m.model, m.coeffs.data(), unsigned(m.coeffs.size()), &d),
          m.name);
    const double f = 600 * m.focal_scale;
    camproj_intrinsics k{f, f, 0, 959.5, 539.5};
    camproj_camera cam;
    check(camproj_camera_init_perspective(&k, nullptr, &d, 1920, 1080, &cam), "camera");
    return cam;
}

} // namespace

void bench_wide_angle(camproj_context *cpu, camproj_context *gpu, size_t n, int repeats,
                      const Report &report);

int bench_models(int argc, char **argv, Report &report)
{
    BenchOptions o;
    o.points = {1000000};
    if (!parse_bench_options(argc, argv, TAKES_POINTS, o))
        return 2;
    const size_t n = o.points.front();
    const unsigned threads = o.threads;
    const int repeats = o.repeats;
    const bool want_vulkan = o.want_vulkan;
    report.threads = threads;
    cv::setNumThreads(int(threads));
    camproj_context *cpu = nullptr, *gpu = nullptr;
    bench_contexts(threads, want_vulkan, report, &cpu, &gpu);
    report.note("camproj lens models benchmark: %u thread%s, median of %d\n", threads,
                threads == 1 ? "" : "s", repeats);
    bench_wide_angle(cpu, gpu, n, repeats, report);
    camproj_context_destroy(gpu);
    camproj_context_destroy(cpu);
    return 0;
}

void bench_wide_angle(camproj_context *cpu, camproj_context *gpu, size_t n, int repeats,
                      const Report &report)
{
    // Rays up to 110 degrees off axis (Brown-Conrady and Kannala-Brandt see only those in
    // front: their work is the same loop, with BEHIND for the rest).
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> theta(0, 110 * M_PI / 180), phi(-M_PI, M_PI),
        range(0.5, 20);
    std::vector<double> xyz(3 * n);
    for (size_t i = 0; i < n; i++) {
        double t = theta(rng), p = phi(rng), r = range(rng);
        xyz[3 * i] = r * std::sin(t) * std::cos(p);
        xyz[3 * i + 1] = r * std::sin(t) * std::sin(p);
        xyz[3 * i + 2] = r * std::cos(t);
    }
    std::vector<double> uv(2 * n);
    std::vector<unsigned char> status(n);
    camproj_input_view in = camproj_input_packed(xyz.data(), n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs out = {camproj_output_packed(uv.data(), n, 2, CAMPROJ_SCALAR_FLOAT64),
                                      {},
                                      camproj_output_packed(status.data(), n, 1, CAMPROJ_SCALAR_UINT8)};
    const uint32_t W = 1920, H = 1080;
    std::vector<float> map(2 * size_t(W) * H);
    camproj_intrinsics view{500, 500, 0, 959.5, 539.5};
    camproj_map_options mo{nullptr, &view};
    camproj_map_outputs mout{};
    mout.xy = {map.data(), W, H, W * 2 * sizeof(float), 2, CAMPROJ_PIXEL_F32};

    report.note("wide-angle lens models, %zu points up to 110 degrees off axis and a 1920x1080 "
                "pinhole map (500 px focal length) of a 1920x1080 camera:\n",
                n);
    const double mp = double(n) / 1e6, mpix = double(W) * H / 1e6;
    double ref_project = 0, ref_map = 0;
    {
        // The first timed case must not pay for the outputs' first touch and the thread
        // pool's start: one untimed round on the reference camera.
        camproj_camera warm = model_camera(models[0]);
        check(camproj_project_points(cpu, &warm, &in, &out, nullptr), "project");
        check(camproj_undistort_map(cpu, &warm, &mo, &mout, nullptr), "map");
    }
    for (const Model &m : models) {
        camproj_camera cam = model_camera(m);
        const std::string project_case = std::string("wide-angle projection ") + m.name;
        const std::string map_case = std::string("wide-angle map ") + m.name;
        double t = median_ms(repeats, [&] {
            check(camproj_project_points(cpu, &cam, &in, &out, nullptr), "project");
        });
        // Against Kannala-Brandt, the fisheye camproj had before; Brown-Conrady's rows show
        // the pinhole lens on the same (for it mostly out-of-domain) cloud.
        if (m.model == CAMPROJ_DISTORTION_KANNALA_BRANDT)
            ref_project = t;
        report.result(project_case, std::string(m.name) + ": projection, cpu", t, mp / (t / 1e3),
                      "Mpts/s",
                      ref_project > 0 ? fmt("%.2fx the Kannala-Brandt time", t / ref_project) : "");
        double tm = median_ms(repeats, [&] {
            check(camproj_undistort_map(cpu, &cam, &mo, &mout, nullptr), "map");
        });
        if (m.model == CAMPROJ_DISTORTION_KANNALA_BRANDT)
            ref_map = tm;
        report.result(map_case, std::string(m.name) + ": map, cpu", tm, mpix / (tm / 1e3), "Mpix/s",
                      ref_map > 0 ? fmt("%.2fx the Kannala-Brandt time", tm / ref_map) : "");
        if (gpu) {
            double tg = median_ms(repeats, [&] {
                check(camproj_project_points(gpu, &cam, &in, &out, nullptr), "project");
            });
            report.result(project_case, std::string(m.name) + ": projection, vulkan", tg,
                          mp / (tg / 1e3), "Mpts/s");
            double tgm = median_ms(repeats, [&] {
                check(camproj_undistort_map(gpu, &cam, &mo, &mout, nullptr), "map");
            });
            report.result(map_case, std::string(m.name) + ": map, vulkan", tgm, mpix / (tgm / 1e3),
                          "Mpix/s");
        }
        if (m.model != CAMPROJ_DISTORTION_MEI)
            continue;
        // cv::omnidir on the same points and map (it has no domain check and no status).
        const camproj_intrinsics &k = cam.intrinsics;
        cv::Matx33d K(k.fx, k.skew, k.cx, 0, k.fy, k.cy, 0, 0, 1);
        cv::Mat D(1, 4, CV_64F, const_cast<double *>(m.coeffs.data() + 1));
        double xi = m.coeffs[0];
        cv::Mat pts(1, int(n), CV_64FC3, xyz.data()), img;
        double tc = median_ms(repeats, [&] {
            cv::omnidir::projectPoints(pts, img, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, xi, D);
        });
        report.result(project_case, "cv::omnidir::projectPoints", tc, mp / (tc / 1e3), "Mpts/s",
                      fmt("camproj cpu %.2fx its throughput", tc / t));
        cv::Matx33d P(view.fx, 0, view.cx, 0, view.fy, view.cy, 0, 0, 1);
        cv::Mat mx, my;
        double tcm = median_ms(repeats, [&] {
            cv::omnidir::initUndistortRectifyMap(K, D, cv::Mat(1, 1, CV_64F, &xi), cv::Matx33d::eye(),
                                                 P, cv::Size(int(W), int(H)), CV_32F, mx, my,
                                                 cv::omnidir::RECTIFY_PERSPECTIVE);
        });
        report.result(map_case, "cv::omnidir::initUndistortRectifyMap", tcm, mpix / (tcm / 1e3),
                      "Mpix/s", fmt("camproj cpu %.2fx its throughput", tcm / tm));
    }
}
