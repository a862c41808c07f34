// Every layout of camproj_project_points (pinhole, Brown-Conrady of each coefficient count,
// Kannala-Brandt, weak perspective, affine) against a plain loop of its own formulas, run by
// `camproj bench projection` on its first cloud.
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

namespace
{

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

} // namespace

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
