// Benchmarks of clouds against images (`camproj bench projection` runs them after the depth
// image): colour sampling of n points from a 1920x1080 photograph, and a 1920x1080 depth
// image back to a cloud, in Mpts/s and as a fraction of the host memory bandwidth measured
// in the same run (a parallel copy: the bound a pass that reads and writes memory meets).
#include <camproj/camproj.h>

#include <omp.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "harness.h"

namespace
{

// Read + write bytes per second of a parallel memcpy of 512 MiB, as the library's passes
// use the machine: `threads` threads, each its own contiguous part.
double host_copy_bandwidth(unsigned threads)
{
    const size_t bytes = size_t{512} << 20;
    std::vector<unsigned char> a(bytes, 1), b(bytes, 2);
    double ms = median_ms(5, [&] {
#pragma omp parallel for num_threads(int(threads)) schedule(static)
        for (int part = 0; part < 64; part++) {
            size_t lo = bytes / 64 * size_t(part);
            std::memcpy(b.data() + lo, a.data() + lo, bytes / 64);
        }
    });
    return 2.0 * double(bytes) / (ms / 1e3) / 1e9;
}

// The floor of bilinear sampling at random positions: each point's four taps gathered at
// its projection (given, in float64 pixels) and averaged into 3 bytes, in a plain OpenMP
// loop. Any sampler of these points pays these cache misses into the photograph, so this,
// not a sequential copy, is what colour sampling is measured against.
double gather_floor_ms(const std::vector<double> &uv, const std::vector<unsigned char> &photo,
                       uint32_t w, uint32_t h, std::vector<unsigned char> &rgb, int repeats,
                       unsigned threads)
{
    const size_t n = uv.size() / 2, row = size_t(w) * 3;
    return median_ms(repeats, [&] {
#pragma omp parallel for num_threads(int(threads)) schedule(static)
        for (size_t i = 0; i < n; i++) {
            double x = std::floor(uv[2 * i]), y = std::floor(uv[2 * i + 1]);
            unsigned char *out = rgb.data() + 3 * i;
            if (!(x >= 0 && y >= 0 && x + 1 < w && y + 1 < h)) {
                out[0] = out[1] = out[2] = 0;
                continue;
            }
            const unsigned char *p = photo.data() + size_t(y) * row + size_t(x) * 3;
            for (int c = 0; c < 3; c++)
                out[c] = static_cast<unsigned char>(
                    (p[c] + p[c + 3] + p[row + c] + p[row + c + 3] + 2) / 4);
        }
    });
}

// The floor of depth to cloud: the same bytes read and written (a float depth and a
// float32 ray and its status byte in, a float32 point and a status byte out, per pixel) by
// a plain OpenMP loop that multiplies and copies the status, with no empty pixels, no
// range and no pose.
double multiply_floor_ms(const std::vector<float> &depth, const std::vector<float> &rays,
                         const std::vector<unsigned char> &ray_status, std::vector<float> &points,
                         std::vector<unsigned char> &status, int repeats, unsigned threads)
{
    const size_t n = depth.size();
    const float *d = depth.data(), *r = rays.data();
    const unsigned char *rs = ray_status.data();
    float *p = points.data();
    unsigned char *s = status.data();
    return median_ms(repeats, [&] {
#pragma omp parallel for num_threads(int(threads)) schedule(static)
        for (size_t i = 0; i < n; i++) {
            p[3 * i] = d[i] * r[3 * i];
            p[3 * i + 1] = d[i] * r[3 * i + 1];
            p[3 * i + 2] = d[i] * r[3 * i + 2];
            s[i] = rs[i];
        }
    });
}

} // namespace

struct Backend {
    camproj_context *ctx;
    const char *name;
};

// Measured once per run, when first needed.
double bandwidth_of_run(const Report &report)
{
    static double bandwidth = -1;
    if (bandwidth < 0) {
        bandwidth = host_copy_bandwidth(report.threads);
        report.note("host memory bandwidth: %.1f GB/s (median parallel memcpy of 512 MiB, read "
                    "+ write, %u threads)\n",
                    bandwidth, report.threads);
    }
    return bandwidth;
}

void bench_color_sampling(camproj_context *cpu, camproj_context *gpu, const camproj_camera &cam,
                          const void *points, size_t n, bool use_float, int repeats,
                          const Report &report)
{
    const double bandwidth = bandwidth_of_run(report);
    const uint32_t w = cam.image_width, h = cam.image_height;
    std::vector<unsigned char> photo(size_t(w) * h * 3);
    std::mt19937 rng(5);
    for (auto &p : photo)
        p = static_cast<unsigned char>(rng());
    camproj_image_view image = {photo.data(), w, h, size_t(w) * 3, 3, CAMPROJ_PIXEL_U8};
    const camproj_scalar_type type = use_float ? CAMPROJ_SCALAR_FLOAT32 : CAMPROJ_SCALAR_FLOAT64;
    const size_t scalar = use_float ? 4 : 8;
    camproj_input_view in = camproj_input_packed(points, n, 3, type);
    std::vector<unsigned char> rgb(3 * n), status(n);
    camproj_color_outputs out = {rgb.data(), n, 3,
                                 camproj_output_packed(status.data(), n, 1, CAMPROJ_SCALAR_UINT8)};
    const double mp = double(n) / 1e6;
    // Points in, colours and statuses out (the photograph's lines stay in cache).
    const double bytes_per_point = 3.0 * double(scalar) + 3 + 1;
    const std::string sample_case =
        "colour sampling " + std::to_string(n) + " points 1920x1080 rgb8";
    report.note("%zu points coloured from a 1920x1080 RGB photograph (bilinear):\n", n);
    std::vector<double> uv(2 * n);
    camproj_projection_outputs proj = {
        camproj_output_packed(uv.data(), n, 2, CAMPROJ_SCALAR_FLOAT64), {}, {}};
    check(camproj_project_points(cpu, &cam, &in, &proj, nullptr), "project");
    const double t_floor = gather_floor_ms(uv, photo, w, h, rgb, repeats, report.threads);
    report.result(sample_case, "gather floor: four taps at each given pixel (plain loop)", t_floor,
                  mp / (t_floor / 1e3), "Mpts/s", "reads no points, projects nothing");
    for (Backend b : {Backend{cpu, "cpu"}, Backend{gpu, "vulkan"}}) {
        if (!b.ctx)
            continue;
        for (bool occlusion : {false, true}) {
            camproj_color_options o = camproj_color_options_default();
            o.occlusion_aware = occlusion;
            o.visibility.relative_tolerance = 0.01;
            double t = median_ms(repeats, [&] {
                check(camproj_sample_colors(b.ctx, &cam, &in, &image, &o, &out, nullptr),
                      "sample colours");
            });
            double gbs = bytes_per_point * double(n) / (t / 1e3) / 1e9;
            report.result(sample_case,
                          std::string("camproj sample_colors, ") + b.name +
                              (occlusion ? ", occlusion-aware" : ""),
                          t, mp / (t / 1e3), "Mpts/s",
                          occlusion ? std::string("renders the depth image first")
                                    : fmt("%.1f GB/s = %.0f%% of host bandwidth; %.0f%% of the "
                                          "gather floor's speed",
                                          gbs, 100.0 * gbs / bandwidth, 100.0 * t_floor / t));
        }
    }
    // Every other point turned out of the view (x times 100): the classify and remap passes
    // then see inside and outside points interleaved, the worst case for their branches.
    std::vector<unsigned char> mixed(static_cast<const unsigned char *>(points),
                                     static_cast<const unsigned char *>(points) + 3 * scalar * n);
    for (size_t i = 1; i < n; i += 2) {
        unsigned char *x = mixed.data() + 3 * scalar * i;
        if (use_float) {
            float v;
            std::memcpy(&v, x, sizeof v);
            v *= 100.0f;
            std::memcpy(x, &v, sizeof v);
        } else {
            double v;
            std::memcpy(&v, x, sizeof v);
            v *= 100.0;
            std::memcpy(x, &v, sizeof v);
        }
    }
    camproj_input_view half = camproj_input_packed(mixed.data(), n, 3, type);
    double t_all = 0, t_half = 0;
    for (int round = 0; round < 2; round++) { /* alternated, so slow spells hit both */
        const double a = median_ms(repeats, [&] {
            check(camproj_sample_colors(cpu, &cam, &in, &image, nullptr, &out, nullptr), "colours");
        });
        const double b = median_ms(repeats, [&] {
            check(camproj_sample_colors(cpu, &cam, &half, &image, nullptr, &out, nullptr),
                  "colours");
        });
        t_all = round ? std::min(t_all, a) : a;
        t_half = round ? std::min(t_half, b) : b;
    }
    report.result(
        sample_case, "camproj sample_colors, cpu, every other point outside", t_half,
        mp / (t_half / 1e3), "Mpts/s",
        fmt("%.2fx the time of the same points unmoved (%.1f ms)", t_half / t_all, t_all));
}

void bench_depth_to_cloud(camproj_context *cpu, camproj_context *gpu, const camproj_camera &cam,
                          int repeats, const Report &report)
{
    const double bandwidth = bandwidth_of_run(report);
    const uint32_t w = cam.image_width, h = cam.image_height;
    std::mt19937 rng(7);
    // A depth image back to a cloud: the rays once, then each frame.
    std::vector<float> depth(size_t(w) * h);
    std::uniform_real_distribution<float> d(0.5f, 20.0f);
    for (auto &v : depth)
        v = d(rng);
    const size_t pixels = depth.size();
    std::vector<float> cloud(3 * pixels);
    std::vector<unsigned char> valid(pixels);
    camproj_image_view dv = {depth.data(), w, h, size_t(w) * 4, 1, CAMPROJ_PIXEL_F32};
    camproj_cloud_outputs cout = {
        camproj_output_packed(cloud.data(), pixels, 3, CAMPROJ_SCALAR_FLOAT32),
        camproj_output_packed(valid.data(), pixels, 1, CAMPROJ_SCALAR_UINT8), nullptr, 0, 0};
    // Depth, ray and the ray's status in, point and status out.
    const double bytes_per_pixel = 4 + 12 + 1 + 12 + 1;
    const std::string cloud_case = "depth to cloud 1920x1080 float32";
    report.note("a 1920x1080 float depth image back to a float32 cloud:\n");
    double t_floor;
    {
        std::vector<float> rays(3 * pixels);
        std::vector<unsigned char> ray_status(pixels, 0);
        for (size_t i = 0; i < pixels; i++) {
            rays[3 * i] = float(i % w) * 1e-3f - 0.9f;
            rays[3 * i + 1] = float(i / w) * 1e-3f - 0.5f;
            rays[3 * i + 2] = 1.0f;
        }
        t_floor = multiply_floor_ms(depth, rays, ray_status, cloud, valid, repeats, report.threads);
        const double gbs = bytes_per_pixel * double(pixels) / (t_floor / 1e3) / 1e9;
        report.result(cloud_case, "multiply floor: depth times ray, status copied (plain loop)",
                      t_floor, double(pixels) / 1e6 / (t_floor / 1e3), "Mpts/s",
                      fmt("%.1f GB/s = %.0f%% of host bandwidth", gbs, 100.0 * gbs / bandwidth));
    }
    for (Backend b : {Backend{cpu, "cpu"}, Backend{gpu, "vulkan"}}) {
        if (!b.ctx)
            continue;
        camproj_depth_rays *rays = nullptr;
        double t_rays = median_ms(3, [&] {
            camproj_depth_rays_destroy(rays);
            rays = nullptr;
            check(camproj_depth_rays_create(b.ctx, &cam, nullptr, &rays), "rays");
        });
        report.result(cloud_case, std::string("camproj depth_rays_create, ") + b.name, t_rays,
                      double(pixels) / 1e6 / (t_rays / 1e3), "Mpx/s", "once per camera");
        for (camproj_cloud_frame frame : {CAMPROJ_FRAME_CAMERA, CAMPROJ_FRAME_WORLD}) {
            camproj_cloud_options o = camproj_cloud_options_default();
            o.frame = frame;
            double t = median_ms(repeats, [&] {
                check(camproj_depth_to_points(b.ctx, rays, &dv, nullptr, &o, &cout, nullptr),
                      "depth to points");
            });
            double gbs = bytes_per_pixel * double(pixels) / (t / 1e3) / 1e9;
            report.result(cloud_case,
                          std::string("camproj depth_to_points, ") + b.name +
                              (frame == CAMPROJ_FRAME_WORLD ? ", world frame" : ", camera frame"),
                          t, double(pixels) / 1e6 / (t / 1e3), "Mpts/s",
                          fmt("%.1f GB/s = %.0f%% of host bandwidth; %.0f%% of the multiply "
                              "floor's speed",
                              gbs, 100.0 * gbs / bandwidth, 100.0 * t_floor / t));
        }
        camproj_depth_rays_destroy(rays);
    }
}

void bench_rig(camproj_context *cpu, camproj_context *gpu, const camproj_camera &cam,
               const void *points, size_t n, bool use_float, int repeats, const Report &report)
{
    // Three cameras of a rig: the scene's, and two turned 10 degrees left and right.
    camproj_camera rig[3] = {cam, cam, cam};
    for (int c = 1; c < 3; c++) {
        camproj_mat3 turn;
        check(camproj_rotation_from_axis_angle({0, 1, 0}, (c == 1 ? 1 : -1) * 0.1745, &turn),
              "turn");
        camproj_extrinsics e = cam.extrinsics;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double s = 0;
                for (int k = 0; k < 3; k++)
                    s += turn.m[i][k] * cam.extrinsics.R.m[k][j];
                e.R.m[i][j] = s;
            }
        e.t = {turn.m[0][0] * cam.extrinsics.t.x + turn.m[0][1] * cam.extrinsics.t.y +
                   turn.m[0][2] * cam.extrinsics.t.z,
               turn.m[1][0] * cam.extrinsics.t.x + turn.m[1][1] * cam.extrinsics.t.y +
                   turn.m[1][2] * cam.extrinsics.t.z,
               turn.m[2][0] * cam.extrinsics.t.x + turn.m[2][1] * cam.extrinsics.t.y +
                   turn.m[2][2] * cam.extrinsics.t.z};
        rig[c].extrinsics = e;
    }
    const uint32_t w = cam.image_width, h = cam.image_height;
    std::vector<float> depth(size_t(w) * h);
    camproj_depth_outputs out = {{depth.data(), w, h, size_t(w) * 4, 1, CAMPROJ_PIXEL_F32}, {}, {}};
    camproj_input_view in = camproj_input_packed(
        points, n, 3, use_float ? CAMPROJ_SCALAR_FLOAT32 : CAMPROJ_SCALAR_FLOAT64);
    const std::string rig_case = "rig of 3 cameras, " + std::to_string(n) + " points 1920x1080";
    const double mp = double(n) / 1e6;
    report.note("one cloud of %zu points rendered into each camera of a 3-camera rig:\n", n);
    for (Backend b : {Backend{cpu, "cpu"}, Backend{gpu, "vulkan"}}) {
        if (!b.ctx)
            continue;
        camproj_resident_points *res = nullptr;
        double t_upload = median_ms(repeats, [&] {
            camproj_resident_points_destroy(res);
            res = nullptr;
            check(camproj_resident_points_create(b.ctx, &in, &res), "resident points");
        });
        double t_resident = median_ms(repeats, [&] {
            for (const camproj_camera &c : rig)
                check(camproj_render_depth_resident(b.ctx, &c, res, nullptr, &out, nullptr),
                      "render resident");
        });
        double t_passed = median_ms(repeats, [&] {
            for (const camproj_camera &c : rig)
                check(camproj_render_depth(b.ctx, &c, &in, nullptr, &out, nullptr), "render");
        });
        report.result(rig_case, std::string("camproj resident_points_create, ") + b.name, t_upload,
                      mp / (t_upload / 1e3), "Mpts/s", "once per cloud: the upload");
        report.result(rig_case, std::string("camproj render_depth_resident x3, ") + b.name,
                      t_resident, 3 * mp / (t_resident / 1e3), "Mpts/s",
                      fmt("%.2f ms a camera, no upload", t_resident / 3));
        report.result(rig_case, std::string("camproj render_depth x3, ") + b.name, t_passed,
                      3 * mp / (t_passed / 1e3), "Mpts/s",
                      fmt("%.2f ms a camera, the points passed each time", t_passed / 3));
        camproj_resident_points_destroy(res);
    }
}
