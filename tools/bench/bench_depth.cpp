// Depth images from clouds (camproj_render_depth) against the devkits' numpy-style code and
// Open3D, run by `camproj bench projection` for each cloud.
#include <camproj/camproj.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "harness.h"
#include "scene.h"
#include <filesystem>
#include <functional>
#include <unistd.h>

// The same depth image against Open3D's project_to_depth_image, which has no lens: both on
// the pinhole form of the camera, the points in its camera frame as float32 (Open3D's
// type), Open3D timed by tools/scripts/open3d_depth_bench.py in a child process of this
// run with the same thread count. Skipped with a note where /usr/bin/python3 has no Open3D.
void bench_depth_open3d(const camproj_camera &lens_cam, camproj_context *cpu, const cv::Mat &pts,
                        size_t n, bool use_float, int repeats, const Report &report)
{
    camproj_camera cam = lens_cam;
    cam.distortion = camproj_distortion_none();
    std::vector<float> local(3 * n);
    for (size_t i = 0; i < n; i++) {
        cv::Vec3d X = use_float ? cv::Vec3d(pts.at<cv::Vec3f>(int(i))) : pts.at<cv::Vec3d>(int(i));
        camproj_vec3 q;
        check(camproj_world_to_camera(&cam.extrinsics, {X[0], X[1], X[2]}, &q), "to camera");
        local[3 * i] = float(q.x), local[3 * i + 1] = float(q.y), local[3 * i + 2] = float(q.z);
    }
    cam.extrinsics = camproj_extrinsics_identity();
    char path[] = "/tmp/camproj-open3d-XXXXXX";
    int fd = mkstemp(path);
    if (fd < 0)
        return;
    bool written = write(fd, local.data(), local.size() * 4) == ssize_t(local.size() * 4);
    close(fd);
    const std::string script = std::string(CAMPROJ_TOOL_SCRIPTS_DIR) + "/open3d_depth_bench.py";
    char command[1024];
    std::snprintf(command, sizeof command,
                  "OMP_NUM_THREADS=%u /usr/bin/python3 %s %s %u %u %.17g %.17g %.17g %.17g %d "
                  "2>/dev/null",
                  report.threads, script.c_str(), path, cam.image_width, cam.image_height,
                  cam.intrinsics.fx, cam.intrinsics.fy, cam.intrinsics.cx, cam.intrinsics.cy,
                  repeats);
    double o3d_ms = -1;
    size_t o3d_filled = 0;
    if (written && access("/usr/bin/python3", X_OK) == 0 && access(script.c_str(), R_OK) == 0) {
        if (std::FILE *p = popen(command, "r")) {
            if (std::fscanf(p, "%lf %zu", &o3d_ms, &o3d_filled) != 2)
                o3d_ms = -1;
            pclose(p);
        }
    }
    unlink(path);
    if (o3d_ms < 0) {
        report.note("  Open3D: not measured (no Open3D for /usr/bin/python3: python3-open3d)\n");
        return;
    }
    const int w = int(cam.image_width), h = int(cam.image_height);
    std::vector<float> depth(size_t(w) * h);
    camproj_depth_outputs out = {
        {depth.data(), uint32_t(w), uint32_t(h), size_t(w) * 4, 1, CAMPROJ_PIXEL_F32}, {}, {}};
    camproj_input_view in = camproj_input_packed(local.data(), n, 3, CAMPROJ_SCALAR_FLOAT32);
    double t = median_ms(repeats, [&] {
        check(camproj_render_depth(cpu, &cam, &in, nullptr, &out, nullptr), "render depth");
    });
    size_t filled = 0;
    for (float d : depth)
        filled += d != 0.0f;
    const std::string bench_case =
        "depth image " + std::to_string(n) + " points 1920x1080 pinhole float32";
    const double mp = double(n) / 1e6;
    report.result(bench_case, "Open3D project_to_depth_image", o3d_ms, mp / (o3d_ms / 1e3),
                  "Mpts/s", fmt("%.0f pixels filled", double(o3d_filled)));
    report.result(bench_case, "camproj render_depth, cpu", t, mp / (t / 1e3), "Mpts/s",
                  fmt("%.2fx Open3D; %.0f pixels filled", o3d_ms / t, double(filled)));
}

// Depth images: n points into a 1920x1080 camera (the scene's K scaled by 3), nearest point
// per pixel. The usual user code, as the KITTI and nuScenes devkits do it in numpy:
// cv::projectPoints for the pixels, the camera-frame z from R X + t, then a per-pixel
// minimum over the points that land in the image.
void bench_depth(const Scene &sc, camproj_context *cpu, camproj_context *gpu, const cv::Mat &pts,
                 size_t n, bool use_float, int repeats, const Report &report)
{
    const int w = 1920, h = 1080;
    const camproj_camera cam = camera_1080p(sc);
    const camproj_intrinsics k = cam.intrinsics;
    cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    cv::Mat cvD(5, 1, CV_64F, const_cast<double *>(sc.D));
    cv::Matx33d R;
    cv::Rodrigues(cv::Vec3d(sc.rvec[0], sc.rvec[1], sc.rvec[2]), R);
    const cv::Vec3d t(sc.tvec[0], sc.tvec[1], sc.tvec[2]);
    cv::Mat cv_uv;
    std::vector<float> user(size_t(w) * h);
    double t_user = median_ms(repeats, [&] {
        cv::projectPoints(pts, cv::Vec3d(sc.rvec[0], sc.rvec[1], sc.rvec[2]), t, K, cvD, cv_uv);
        std::fill(user.begin(), user.end(), std::numeric_limits<float>::infinity());
        for (size_t i = 0; i < n; i++) {
            cv::Vec3d X = use_float ? cv::Vec3d(pts.at<cv::Vec3f>(int(i))) : pts.at<cv::Vec3d>(int(i));
            double z = R(2, 0) * X[0] + R(2, 1) * X[1] + R(2, 2) * X[2] + t[2];
            double u = use_float ? cv_uv.at<cv::Vec2f>(int(i))[0] : cv_uv.at<cv::Vec2d>(int(i))[0];
            double v = use_float ? cv_uv.at<cv::Vec2f>(int(i))[1] : cv_uv.at<cv::Vec2d>(int(i))[1];
            double x = std::floor(u + 0.5), y = std::floor(v + 0.5);
            if (!(z > 0 && x >= 0 && x < w && y >= 0 && y < h))
                continue;
            float &d = user[size_t(y) * w + size_t(x)];
            d = std::min(d, float(z));
        }
    });
    std::vector<float> depth(size_t(w) * h);
    camproj_depth_outputs out = {
        {depth.data(), uint32_t(w), uint32_t(h), size_t(w) * 4, 1, CAMPROJ_PIXEL_F32}, {}, {}};
    camproj_input_view in = camproj_input_packed(pts.data, n, 3,
                                                 use_float ? CAMPROJ_SCALAR_FLOAT32 : CAMPROJ_SCALAR_FLOAT64);
    double t_cpu = median_ms(repeats, [&] {
        check(camproj_render_depth(cpu, &cam, &in, nullptr, &out, nullptr), "render depth");
    });
    // The same pixels as the user code (its empty pixels are +inf, camproj's 0), except
    // where a projection lies within rounding of a pixel edge.
    size_t same = 0, filled = 0;
    for (size_t p = 0; p < depth.size(); p++) {
        bool empty = std::isinf(user[p]);
        filled += !empty;
        same += empty ? depth[p] == 0.0f : std::fabs(depth[p] - user[p]) <= 1e-6f * user[p];
    }
    const std::string bench_case = "depth image " + std::to_string(n) + " points 1920x1080";
    const double mp = double(n) / 1e6;
    report.note("%zu points into a 1920x1080 depth image:\n", n);
    report.result(bench_case, "cv::projectPoints + per-pixel minimum", t_user, mp / (t_user / 1e3),
                  "Mpts/s");
    report.result(bench_case, "camproj render_depth, cpu", t_cpu, mp / (t_cpu / 1e3), "Mpts/s",
                  fmt("%.2fx the user code", t_user / t_cpu));
    if (gpu) {
        std::vector<float> gdepth(depth.size());
        camproj_depth_outputs gout = out;
        gout.depth.data = gdepth.data();
        double t_gpu = median_ms(repeats, [&] {
            check(camproj_render_depth(gpu, &cam, &in, nullptr, &gout, nullptr), "render depth");
        });
        size_t gsame = 0;
        for (size_t p = 0; p < depth.size(); p++)
            gsame += gdepth[p] == depth[p] ||
                     std::fabs(gdepth[p] - depth[p]) <= 1e-6f * std::fabs(depth[p]);
        report.result(bench_case, "camproj render_depth, vulkan", t_gpu, mp / (t_gpu / 1e3),
                      "Mpts/s", fmt("%.2fx the user code", t_user / t_gpu));
        report.note("  vulkan vs cpu: %zu of %zu pixels the same\n", gsame, depth.size());
    }
    report.note("  cpu vs the user code: %zu of %zu pixels the same (%zu filled)\n", same,
                depth.size(), filled);
    bench_depth_open3d(cam, cpu, pts, n, use_float, repeats, report);
}
