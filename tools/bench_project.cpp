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

// The scene's 640x480 camera (its K, rvec and tvec) with lens `dist`.
camproj_camera scene_camera(const Scene &sc, const camproj_distortion &dist)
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

// The layouts of camproj_project_points, each against a plain loop of its own formulas
// (as plain_loop: double, one OpenMP loop, no SIMD, statuses for behind and outside).
enum class Lens { none, brown_conrady, kannala_brandt, weak, affine };

struct Layout {
    const char *name;
    Lens lens;
    unsigned coefficients; // Brown-Conrady 4..14, Kannala-Brandt 4
    bool strided;          // xyz in records of 4 scalars, uv + depth in records of 4
    bool depth, status;
};

struct LayoutCamera {
    cv::Matx33d R;
    cv::Vec3d t;
    double fx, fy, cx, cy;
    double k[14] = {0};
    cv::Matx33d tilt = cv::Matx33d::eye();
    double z_ref = 1.0;
    cv::Matx34d affine;
};

// The tilt homography of OpenCV's model (a rotation of the sensor by tau_x about x and
// tau_y about y, then the projection back along the optical axis), spelled out.
cv::Matx33d tilt_homography(double tau_x, double tau_y)
{
    double cx = std::cos(tau_x), sx = std::sin(tau_x), cy = std::cos(tau_y), sy = std::sin(tau_y);
    cv::Matx33d rx(1, 0, 0, 0, cx, sx, 0, -sx, cx), ry(cy, 0, -sy, 0, 1, 0, sy, 0, cy);
    cv::Matx33d rxy = ry * rx;
    cv::Matx33d proj(rxy(2, 2), 0, -rxy(0, 2), 0, rxy(2, 2), -rxy(1, 2), 0, 0, 1);
    return proj * rxy;
}

// Coeffs: Brown-Conrady's count, so that each loop has only its own terms (the rational
// denominator from 8, the thin prism from 12, the tilt at 14), as its user would write it.
template <Lens L, int Coeffs, typename T>
void plain_layout_loop(const LayoutCamera &c, const T *xyz, size_t in_stride, size_t n, T *uv,
                       size_t out_stride, T *depth, unsigned char *status, unsigned threads)
{
    const long long count = static_cast<long long>(n);
    const double *k = c.k;
#pragma omp parallel for num_threads(threads) schedule(static)
    for (long long i = 0; i < count; i++) {
        const T *p = xyz + i * in_stride;
        const cv::Vec3d q = c.R * cv::Vec3d(p[0], p[1], p[2]) + c.t;
        T *o = uv + i * out_stride;
        if (depth)
            depth[i * (out_stride == 2 ? 1 : out_stride)] = T(q[2]);
        double u, v;
        if (L == Lens::affine) {
            u = c.affine(0, 0) * q[0] + c.affine(0, 1) * q[1] + c.affine(0, 2) * q[2] +
                c.affine(0, 3);
            v = c.affine(1, 0) * q[0] + c.affine(1, 1) * q[1] + c.affine(1, 2) * q[2] +
                c.affine(1, 3);
        } else {
            if (!(q[2] > 0)) {
                o[0] = o[1] = T(NAN);
                if (status)
                    status[i] = CAMPROJ_POINT_BEHIND_CAMERA;
                continue;
            }
            const double z = L == Lens::weak ? c.z_ref : q[2];
            double x = q[0] / z, y = q[1] / z;
            if (L == Lens::brown_conrady || L == Lens::weak) {
                const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
                double radial = 1 + k[0] * r2 + k[1] * r4 + k[4] * r6;
                if (Coeffs >= 8)
                    radial /= 1 + k[5] * r2 + k[6] * r4 + k[7] * r6;
                double xd = x * radial + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x);
                double yd = y * radial + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y;
                if (Coeffs >= 12) {
                    xd += k[8] * r2 + k[9] * r4;
                    yd += k[10] * r2 + k[11] * r4;
                }
                if (Coeffs >= 14) {
                    const cv::Vec3d h = c.tilt * cv::Vec3d(xd, yd, 1);
                    xd = h[0] / h[2], yd = h[1] / h[2];
                }
                x = xd, y = yd;
            } else if (L == Lens::kannala_brandt) {
                const double r = std::sqrt(x * x + y * y), th = std::atan(r), t2 = th * th;
                const double td = th * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
                const double scale = r > 1e-8 ? td / r : 1.0;
                x *= scale, y *= scale;
            }
            u = c.fx * x + c.cx, v = c.fy * y + c.cy;
        }
        o[0] = T(u);
        o[1] = T(v);
        if (status)
            status[i] = u >= -0.5 && u < 639.5 && v >= -0.5 && v < 479.5
                            ? CAMPROJ_POINT_OK
                            : CAMPROJ_POINT_OUTSIDE_IMAGE;
    }
}

// camproj cpu against the plain loop of the same layout, on the cloud `pts`.
void bench_layouts(const Scene &sc, camproj_context *cpu, const cv::Mat &pts, size_t n,
                   bool use_float, unsigned threads, int repeats, Report &report)
{
    static const Layout layouts[] = {
        {"no lens", Lens::none, 0, false, true, true},
        {"Brown-Conrady 4", Lens::brown_conrady, 4, false, true, true},
        {"Brown-Conrady 5", Lens::brown_conrady, 5, false, true, true},
        {"Brown-Conrady 5, uv only", Lens::brown_conrady, 5, false, false, false},
        {"Brown-Conrady 5, strided records", Lens::brown_conrady, 5, true, true, true},
        {"Brown-Conrady 8 (rational)", Lens::brown_conrady, 8, false, true, true},
        {"Brown-Conrady 12 (thin prism)", Lens::brown_conrady, 12, false, true, true},
        {"Brown-Conrady 14 (tilt)", Lens::brown_conrady, 14, false, true, true},
        {"Kannala-Brandt", Lens::kannala_brandt, 4, false, true, true},
        {"weak perspective, Brown-Conrady 5", Lens::weak, 5, false, true, true},
        {"affine", Lens::affine, 0, false, true, true},
    };
    const camproj_scalar_type type = use_float ? CAMPROJ_SCALAR_FLOAT32 : CAMPROJ_SCALAR_FLOAT64;
    const size_t scalar = use_float ? sizeof(float) : sizeof(double);
    // Strided input: each point in a record of 4 scalars (xyz and one unused).
    std::vector<unsigned char> records(4 * scalar * n);
    for (size_t i = 0; i < n; i++)
        std::memcpy(&records[4 * scalar * i], pts.data + 3 * scalar * i, 3 * scalar);
    std::vector<unsigned char> uv(4 * scalar * n), depth(scalar * n), status(n);
    std::vector<unsigned char> uv_plain(uv.size()), depth_plain(depth.size()), status_plain(n);
    const std::string bench_case =
        "projection layouts " + std::to_string(n) + " points" + (use_float ? ", float32" : "");
    report.note("layouts, %zu points (camproj cpu / the plain loop of the same formulas):\n", n);
    for (const Layout &l : layouts) {
        const double extra[] = {-0.001, 0.0005,  0.01,   -0.002, 0.003,
                                0.0008, -0.0004, 0.0002, 0.02,   -0.01};
        LayoutCamera c;
        cv::Rodrigues(cv::Vec3d(sc.rvec[0], sc.rvec[1], sc.rvec[2]), c.R);
        c.t = cv::Vec3d(sc.tvec[0], sc.tvec[1], sc.tvec[2]);
        c.fx = sc.K[0], c.fy = sc.K[4], c.cx = sc.K[2], c.cy = sc.K[5];
        camproj_distortion dist = camproj_distortion_none();
        if (l.lens == Lens::brown_conrady || l.lens == Lens::weak) {
            for (unsigned j = 0; j < l.coefficients; j++)
                c.k[j] = j < 5 ? sc.D[j] : extra[j - 5];
            check(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, c.k, l.coefficients,
                                          &dist),
                  "distortion");
            if (l.coefficients == 14)
                c.tilt = tilt_homography(c.k[12], c.k[13]);
        } else if (l.lens == Lens::kannala_brandt) {
            const double kb[4] = {-0.02, 0.004, -0.001, 0.0002};
            std::memcpy(c.k, kb, sizeof kb);
            check(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, kb, 4, &dist),
                  "distortion");
        }
        camproj_camera cam = sc.cam;
        if (l.lens == Lens::affine) {
            // The perspective camera's affine approximation at 1.5 m.
            c.affine = cv::Matx34d(c.fx / 1.5, 0, 0, c.cx, 0, c.fy / 1.5, 0, c.cy, 0, 0, 0, 1);
            camproj_mat34 m = {{{c.fx / 1.5, 0, 0, c.cx}, {0, c.fy / 1.5, 0, c.cy}, {0, 0, 0, 1}}};
            check(camproj_camera_init_affine(m, 640, 480, &cam), "affine camera");
            // Affine cameras act on world points: the loop's extrinsics are the identity.
            c.R = cv::Matx33d::eye();
            c.t = cv::Vec3d(0, 0, 0);
        } else {
            cam = scene_camera(sc, dist);
            if (l.lens == Lens::weak) {
                c.z_ref = 1.5;
                check(camproj_camera_init_weak_perspective(&cam, 1.5, &cam), "weak camera");
            }
        }
        const size_t in_stride = l.strided ? 4 : 3, out_stride = l.strided ? 4 : 2;
        const unsigned char *in_data = l.strided ? records.data() : pts.data;
        camproj_input_view in = {in_data, n, in_stride * scalar, type};
        camproj_projection_outputs out = {
            {uv.data(), n, out_stride * scalar, type},
            l.depth ? (l.strided ? camproj_output_view{uv.data() + 2 * scalar, n, 4 * scalar, type}
                                 : camproj_output_packed(depth.data(), n, 1, type))
                    : camproj_output_view{},
            l.status ? camproj_output_packed(status.data(), n, 1, CAMPROJ_SCALAR_UINT8)
                     : camproj_output_view{}};
        double t_cpu = median_ms(repeats, [&] {
            check(camproj_project_points(cpu, &cam, &in, &out, nullptr), "project");
        });
        auto run_plain = [&](auto *xyz, auto *o, auto *d) {
            unsigned char *st = l.status ? status_plain.data() : nullptr;
            if (!l.depth)
                d = nullptr;
#define CP_PLAIN(L, C) plain_layout_loop<L, C>(c, xyz, in_stride, n, o, out_stride, d, st, threads)
            switch (l.lens) {
            case Lens::none: CP_PLAIN(Lens::none, 0); break;
            case Lens::brown_conrady:
                if (l.coefficients >= 14)
                    CP_PLAIN(Lens::brown_conrady, 14);
                else if (l.coefficients >= 12)
                    CP_PLAIN(Lens::brown_conrady, 12);
                else if (l.coefficients >= 8)
                    CP_PLAIN(Lens::brown_conrady, 8);
                else
                    CP_PLAIN(Lens::brown_conrady, 5);
                break;
            case Lens::kannala_brandt: CP_PLAIN(Lens::kannala_brandt, 0); break;
            case Lens::weak: CP_PLAIN(Lens::weak, 5); break;
            case Lens::affine: CP_PLAIN(Lens::affine, 0); break;
            }
#undef CP_PLAIN
        };
        double t_plain = median_ms(repeats, [&] {
            if (use_float) {
                float *o = reinterpret_cast<float *>(uv_plain.data());
                run_plain(reinterpret_cast<const float *>(in_data), o,
                          l.strided ? o + 2 : reinterpret_cast<float *>(depth_plain.data()));
            } else {
                double *o = reinterpret_cast<double *>(uv_plain.data());
                run_plain(reinterpret_cast<const double *>(in_data), o,
                          l.strided ? o + 2 : reinterpret_cast<double *>(depth_plain.data()));
            }
        });
        // The loop computes the same pixels (or the comparison would be of different work).
        double diff = 0;
        for (size_t i = 0; i < n; i += 97) {
            double a = value_at(uv, out_stride * i, use_float),
                   b = value_at(uv_plain, out_stride * i, use_float);
            if (std::isfinite(a) && std::isfinite(b))
                diff = std::max(diff, std::fabs(a - b));
        }
        char comment[96];
        std::snprintf(comment, sizeof comment, "%.2fx the plain loop (%.2f ms; max %.2g px apart)",
                      t_plain / t_cpu, t_plain, diff);
        report.result(bench_case, std::string("camproj cpu, ") + l.name, t_cpu,
                      static_cast<double>(n) / 1e6 / (t_cpu / 1e3), "Mpts/s", comment);
    }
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
// Projection with its Jacobian in cv::projectPoints' layout (2N x 15 for the scene's 5
// coefficients), against cv::projectPoints asked for its Jacobian; the points as given.
void bench_jacobians(const Scene &sc, camproj_context *cpu, const cv::Mat &pts, size_t n,
                     bool use_float, int repeats, Report &report)
{
    const camproj_scalar_type type = use_float ? CAMPROJ_SCALAR_FLOAT32 : CAMPROJ_SCALAR_FLOAT64;
    cv::Mat cvK(3, 3, CV_64F, const_cast<double *>(sc.K)),
        cvD(5, 1, CV_64F, const_cast<double *>(sc.D)),
        rvec(3, 1, CV_64F, const_cast<double *>(sc.rvec)),
        tvec(3, 1, CV_64F, const_cast<double *>(sc.tvec));
    cv::Mat img, jac;
    double t_cv = median_ms(repeats, [&] { cv::projectPoints(pts, rvec, tvec, cvK, cvD, img, jac); });
    std::vector<double> ours(2 * n * 15);
    std::vector<unsigned char> status(n);
    camproj_input_view in = camproj_input_packed(pts.data, n, 3, type);
    camproj_output_view st = camproj_output_packed(status.data(), n, 1, CAMPROJ_SCALAR_UINT8);
    double t_cpu = median_ms(repeats, [&] {
        check(camproj_project_jacobian_opencv(cpu, &sc.cam, nullptr, &in, ours.data(), ours.size(), &st,
                                              nullptr),
              "jacobian");
    });
    double worst = 0;
    for (size_t r = 0; r < 2 * n; r += 193) {
        if (status[r / 2] != CAMPROJ_POINT_OK)
            continue;
        for (int c = 0; c < 15; c++) {
            const double b = jac.at<double>(int(r), c);
            worst = std::max(worst, std::abs(ours[r * 15 + size_t(c)] - b) / std::max(std::abs(b), 1e-9));
        }
    }
    const double mp = double(n) / 1e6;
    const std::string bench_case = "jacobian " + std::to_string(n) + " points";
    report.note("%zu points projected with their Jacobian (cv::projectPoints' layout, 2N x 15):\n", n);
    report.result(bench_case, "cv::projectPoints with its Jacobian", t_cv, mp / (t_cv / 1e3), "Mpts/s");
    report.result(bench_case, "camproj project_jacobian_opencv, cpu", t_cpu, mp / (t_cpu / 1e3),
                  "Mpts/s", fmt("%.2fx OpenCV; sampled entries within %.2g relative", t_cv / t_cpu, worst));
}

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
        check(camproj_undistort_pixels(cpu, &sc.cam, &in, nullptr, &outputs, &counts), "undistort");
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


// Depth images: n points into a 1920x1080 camera (the scene's K scaled by 3), nearest point
// per pixel. The usual user code, as the KITTI and nuScenes devkits do it in numpy:
// cv::projectPoints for the pixels, the camera-frame z from R X + t, then a per-pixel
// minimum over the points that land in the image.
// The scene's camera made 1920x1080: its K scaled by 3 (the lens unchanged).
camproj_camera camera_1080p(const Scene &sc)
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
    camproj_distortion dist;
    check(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, sc.D, 5, &dist), "distortion");
    sc.cam = scene_camera(sc, dist);

    camproj_context_options params = camproj_context_options_default();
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
    double t_create_vk = -1, t_create_cold = -1, t_first_result = -1, t_create_compiled = -1;
    if (want_vulkan) {
        camproj_context_options vp = params;
        vp.backend = CAMPROJ_BACKEND_VULKAN;
        auto create_destroy_with = [&](const camproj_context_options &p) {
            camproj_context *c = nullptr;
            check(camproj_context_create(&p, &c), "vulkan context");
            camproj_context_destroy(c);
        };
        auto create_destroy = [&] { create_destroy_with(vp); };
        // Creation is quick because the kernels compile on the context's own thread; what
        // a caller waits for until its first result, and creation that compiles first
        // (vulkan_compile_on_create), are measured too.
        auto create_project_destroy = [&] {
            camproj_context *c = nullptr;
            check(camproj_context_create(&vp, &c), "vulkan context");
            double xyz[3] = {0.1, 0.2, 3.0}, uv[2];
            camproj_input_view in = camproj_input_packed(xyz, 1, 3, CAMPROJ_SCALAR_FLOAT64);
            camproj_projection_outputs o{};
            o.pixels = camproj_output_packed(uv, 1, 2, CAMPROJ_SCALAR_FLOAT64);
            check(camproj_project_points(c, &sc.cam, &in, &o, nullptr), "first projection");
            camproj_context_destroy(c);
        };
        camproj_context_options eager = vp;
        eager.vulkan_compile_on_create = 1;
        auto create_compiled_destroy = [&] { create_destroy_with(eager); };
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
                t_first_result = median_ms(5, create_project_destroy);
                t_create_compiled = median_ms(5, create_compiled_destroy);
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
        report.note("vulkan device: %s (host memory import: %s, 64-bit depth atomics: %s)\n",
                    info.device_name, info.host_memory_import ? "yes" : "no",
                    info.depth_atomics_64 ? "yes" : "no");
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
        report.result("vulkan context creation", "later, then a first projection", t_first_result,
                      1e3 / t_first_result, "contexts/s");
        report.result("vulkan context creation", "later, kernels compiled on creation",
                      t_create_compiled, 1e3 / t_create_compiled, "contexts/s");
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
    camproj_context_destroy(gpu);
    camproj_context_destroy(cpu);
    return 0;
}
