// Checks of `camproj inspect` for the end-to-end tests (test_cli.sh), each figure of its
// --json against a computation that does not go through camproj's lens code: OpenCV's maps
// and solvers (cv::initUndistortRectifyMap, cv::fisheye, cv::omnidir,
// cv::getOptimalNewCameraMatrix) where OpenCV has the lens, and otherwise the published
// forms of the models (their projection in double at every pixel, their unprojection in
// closed form or by Newton's method here, the edge of their domain). Exits 0 when every bound
// holds, 1 when one does not, 2 on bad usage.
//
//   inspect_check figures CALIB JSON      every camera of JSON (camproj inspect --json) vs CALIB
//   inspect_check picture REPORT          a PNG or SVG report: its size, and not blank
//   inspect_check views SOURCE JSON [ID]  JSON's view centres vs OpenCV's extrinsic_parameters
//                                         (SOURCE a .yml) or COLMAP's images.txt (of camera
//                                         ID), each centre -R^T t
//
// The calibration's numbers are read with camproj's reader (tested on its own); only the
// lens arithmetic is independent.
#include <camproj/camproj.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/ccalib/omnidir.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../tolerances.h"

namespace
{

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = 180 / kPi;

struct Lens {
    camproj_intrinsics k;
    camproj_distortion d;
    int w = 0, h = 0;
};

std::vector<Lens> read_lenses(const std::string &path)
{
    std::vector<Lens> lenses;
    camproj_rig rig;
    if (camproj_rig_read(path.c_str(), CAMPROJ_RIG_AUTO, &rig) == CAMPROJ_OK) {
        for (size_t i = 0; i < rig.camera_count; i++)
            lenses.push_back({rig.cameras[i].intrinsics, rig.cameras[i].distortion,
                              int(rig.cameras[i].image_width), int(rig.cameras[i].image_height)});
        return lenses;
    }
    camproj_calibration cal = camproj_calibration_empty();
    if (camproj_calibration_read(path.c_str(), CAMPROJ_CALIBRATION_AUTO, &cal) != CAMPROJ_OK) {
        std::fprintf(stderr, "%s: %s\n", path.c_str(), camproj_last_error_message());
        std::exit(2);
    }
    lenses.push_back({cal.intrinsics, cal.distortion, int(cal.image_width), int(cal.image_height)});
    camproj_calibration_clear(&cal);
    return lenses;
}

cv::Matx33d matrix(const camproj_intrinsics &k)
{
    return {k.fx, k.skew, k.cx, 0, k.fy, k.cy, 0, 0, 1};
}

cv::Mat coefficients(const camproj_distortion &d, unsigned first, unsigned count)
{
    if (count == 0)
        return cv::Mat::zeros(1, 4, CV_64F); // no distortion, in a form every call takes
    cv::Mat m(1, int(count), CV_64F);
    for (unsigned i = 0; i < count; i++)
        m.at<double>(0, int(i)) = d.coeffs[first + i];
    return m;
}

// Distorted normalised point of a pixel (the intrinsics' inverse).
cv::Vec2d normalised(const camproj_intrinsics &k, double u, double v)
{
    const double y = (v - k.cy) / k.fy;
    return {(u - k.cx - k.skew * y) / k.fx, y};
}

// ---- the models' published forms (distortion.h), for the lenses OpenCV has none of ----

// The ray (X, Y, Z) -> distorted normalised point; false outside where the form is defined.
bool model_project(const camproj_distortion &d, cv::Vec3d q, cv::Vec2d *m)
{
    const double *c = d.coeffs;
    const double X = q[0], Y = q[1], Z = q[2], r2 = X * X + Y * Y, dist = std::sqrt(r2 + Z * Z);
    double den;
    switch (d.model) {
    case CAMPROJ_DISTORTION_UNIFIED: den = c[0] * dist + (1 - c[0]) * Z; break;
    case CAMPROJ_DISTORTION_EXTENDED_UNIFIED:
        den = c[0] * std::sqrt(c[1] * r2 + Z * Z) + (1 - c[0]) * Z;
        break;
    case CAMPROJ_DISTORTION_DOUBLE_SPHERE: {
        const double z2 = c[0] * dist + Z;
        den = c[1] * std::sqrt(r2 + z2 * z2) + (1 - c[1]) * z2;
        break;
    }
    case CAMPROJ_DISTORTION_FOV: {
        const double r = std::sqrt(r2);
        const double rd = std::atan2(2 * std::tan(c[0] / 2) * r, Z) / c[0];
        *m = r > 0 ? cv::Vec2d(X / r * rd, Y / r * rd) : cv::Vec2d(0, 0);
        return true;
    }
    case CAMPROJ_DISTORTION_MEI: {
        const double s = Z + c[0] * dist;
        const double x = X / s, y = Y / s, rr = x * x + y * y,
                     radial = 1 + c[1] * rr + c[2] * rr * rr;
        *m = {x * radial + 2 * c[3] * x * y + c[4] * (rr + 2 * x * x),
              y * radial + c[3] * (rr + 2 * y * y) + 2 * c[4] * x * y};
        return s > 0;
    }
    case CAMPROJ_DISTORTION_FISHEYE624:
    case CAMPROJ_DISTORTION_THIN_PRISM_FISHEYE: {
        const double r = std::sqrt(r2), theta = std::atan2(r, Z);
        const double ex = r > 0 ? theta * X / r : 0, ey = r > 0 ? theta * Y / r : 0;
        const double t2 = theta * theta;
        if (d.model == CAMPROJ_DISTORTION_FISHEYE624) {
            double poly = 1, power = 1;
            for (int i = 0; i < 6; i++) {
                power *= t2;
                poly += c[i] * power;
            }
            const double px = ex * poly, py = ey * poly, s = px * px + py * py;
            *m = {px + 2 * c[7] * px * py + c[6] * (s + 2 * px * px) + c[8] * s + c[9] * s * s,
                  py + 2 * c[6] * px * py + c[7] * (s + 2 * py * py) + c[10] * s + c[11] * s * s};
        } else {
            const double s = t2, radial = 1 + c[0] * s + c[1] * s * s + c[4] * s * s * s +
                                          c[5] * s * s * s * s;
            *m = {ex * radial + 2 * c[2] * ex * ey + c[3] * (s + 2 * ex * ex) + c[6] * s,
                  ey * radial + c[2] * (s + 2 * ey * ey) + 2 * c[3] * ex * ey + c[7] * s};
        }
        return true;
    }
    default: return false;
    }
    *m = {X / den, Y / den};
    return den > 0;
}

// The angle from the axis of the ray of a distorted normalised point, for the models whose
// unprojection has a closed form (Khomutenko et al. 2016; Usenko et al. 2018; Devernay and
// Faugeras 2001); NaN for the others.
double model_unproject_angle(const camproj_distortion &d, cv::Vec2d m)
{
    const double *c = d.coeffs;
    const double r2 = m[0] * m[0] + m[1] * m[1];
    if (d.model == CAMPROJ_DISTORTION_FOV) {
        const double a = std::sqrt(r2) * c[0];
        return std::atan2(std::sin(a), 2 * std::tan(c[0] / 2) * std::cos(a));
    }
    double alpha, beta = 1;
    if (d.model == CAMPROJ_DISTORTION_UNIFIED) {
        alpha = c[0];
    } else if (d.model == CAMPROJ_DISTORTION_EXTENDED_UNIFIED) {
        alpha = c[0];
        beta = c[1];
    } else if (d.model == CAMPROJ_DISTORTION_DOUBLE_SPHERE) {
        alpha = c[1];
    } else {
        return NAN;
    }
    const double mz = (1 - beta * alpha * alpha * r2) /
                      (alpha * std::sqrt(1 - (2 * alpha - 1) * beta * r2) + 1 - alpha);
    if (d.model != CAMPROJ_DISTORTION_DOUBLE_SPHERE)
        return std::atan2(std::sqrt(r2), mz);
    const double xi = c[0];
    const double s = (mz * xi + std::sqrt(mz * mz + (1 - xi * xi) * r2)) / (mz * mz + r2);
    return std::atan2(s * std::sqrt(r2), s * mz - xi);
}

// The largest angle from the axis of the valid domain, closed forms from distortion.h's
// model descriptions; NaN for the models whose edge is a polynomial's fold.
double model_valid_angle(const camproj_distortion &d)
{
    const double *c = d.coeffs;
    auto w_of = [](double alpha) {
        return alpha <= 0.5 ? alpha / (1 - alpha) : (1 - alpha) / alpha;
    };
    switch (d.model) {
    case CAMPROJ_DISTORTION_NONE:
    case CAMPROJ_DISTORTION_BROWN_CONRADY: return kPi / 2;
    case CAMPROJ_DISTORTION_UNIFIED: return std::acos(-w_of(c[0]));
    case CAMPROJ_DISTORTION_EXTENDED_UNIFIED: {
        // Z > -w rho with rho^2 = beta r^2 + Z^2: on the unit sphere Z^2 (1 - w^2 (1 - beta))
        // = w^2 beta at the edge.
        const double w = w_of(c[0]);
        return std::acos(-w * std::sqrt(c[1] / (1 + w * w * (c[1] - 1))));
    }
    case CAMPROJ_DISTORTION_DOUBLE_SPHERE: {
        const double xi = c[0], w1 = w_of(c[1]);
        return std::acos(-xi * (1 - w1 * w1) - w1 * std::sqrt(1 - xi * xi * (1 - w1 * w1)));
    }
    case CAMPROJ_DISTORTION_FOV: return kPi;
    default: return NAN;
    }
}

// Brown-Conrady with k1, k2 alone: the radial map r (1 + k1 r^2 + k2 r^4) folds where its
// derivative 1 + 3 k1 r^2 + 5 k2 r^4 first vanishes. False for other lenses; *radius is
// INFINITY when it never folds.
bool radial_fold(const camproj_distortion &d, double *radius)
{
    const double *c = d.coeffs;
    *radius = INFINITY;
    if (!(d.model == CAMPROJ_DISTORTION_BROWN_CONRADY && (d.count == 4 || d.count == 5) &&
          c[2] == 0 && c[3] == 0 && (d.count == 4 || c[4] == 0)))
        return false;
    double r2 = INFINITY;
    if (c[1] != 0 && 9 * c[0] * c[0] - 20 * c[1] >= 0) {
        const double q = std::sqrt(9 * c[0] * c[0] - 20 * c[1]);
        for (double root : {(-3 * c[0] - q) / (10 * c[1]), (-3 * c[0] + q) / (10 * c[1])})
            if (root > 0)
                r2 = std::min(r2, root);
    } else if (c[1] == 0 && c[0] < 0) {
        r2 = -1 / (3 * c[0]);
    }
    *radius = std::sqrt(r2);
    return true;
}

// ---- the JSON --------------------------------------------------------------------------

int failures = 0;

void expect_near(const std::string &what, double got, double want, double bound)
{
    const double diff = std::fabs(got - want);
    const bool ok = diff <= bound;
    std::printf("  %-34s %.10g vs %.10g (|diff| %.3g, bound %g)%s\n", what.c_str(), got, want, diff,
                bound, ok ? "" : "  FAIL");
    if (!ok)
        failures++;
}

double real(const cv::FileNode &n, const char *key)
{
    const cv::FileNode v = n[key];
    if (v.empty() || !v.isReal()) {
        if (!v.empty() && v.isInt())
            return double(int(v));
        std::printf("  FAIL: no number \"%s\"\n", key);
        failures++;
        return NAN;
    }
    return double(v);
}

// The OpenCV map (or the models' forms at every pixel) of the undistorted image with new
// intrinsics `knew`: where the lens puts each of its pixels.
void reference_map(const Lens &l, const camproj_intrinsics &knew, cv::Mat *mx, cv::Mat *my)
{
    const cv::Size size(l.w, l.h);
    const cv::Matx33d K = matrix(l.k), P = matrix(knew), I = cv::Matx33d::eye();
    switch (l.d.model) {
    case CAMPROJ_DISTORTION_NONE:
    case CAMPROJ_DISTORTION_BROWN_CONRADY:
        cv::initUndistortRectifyMap(K, coefficients(l.d, 0, l.d.count), I, P, size, CV_32FC1, *mx,
                                    *my);
        return;
    case CAMPROJ_DISTORTION_KANNALA_BRANDT:
        cv::fisheye::initUndistortRectifyMap(K, coefficients(l.d, 0, 4), I, P, size, CV_32FC1, *mx,
                                             *my);
        return;
    case CAMPROJ_DISTORTION_MEI: {
        cv::Mat xi(1, 1, CV_64F, cv::Scalar(l.d.coeffs[0]));
        cv::omnidir::initUndistortRectifyMap(K, coefficients(l.d, 1, 4), xi, I, P, size, CV_32FC1,
                                             *mx, *my, cv::omnidir::RECTIFY_PERSPECTIVE);
        return;
    }
    default: break;
    }
    mx->create(size, CV_32FC1);
    my->create(size, CV_32FC1);
    for (int v = 0; v < l.h; v++)
        for (int u = 0; u < l.w; u++) {
            const cv::Vec2d n = normalised(knew, u, v);
            cv::Vec2d m;
            const bool ok = model_project(l.d, {n[0], n[1], 1}, &m);
            mx->at<float>(v, u) = ok ? float(l.k.fx * m[0] + l.k.skew * m[1] + l.k.cx) : NAN;
            my->at<float>(v, u) = ok ? float(l.k.fy * m[1] + l.k.cy) : NAN;
        }
}

// Undistorted positions (in `knew`'s pixels) of the sensor's pixels, by OpenCV; false for
// the lenses it has no solver for.
bool reference_undistort(const Lens &l, const camproj_intrinsics &knew,
                         const std::vector<cv::Point2d> &in, std::vector<cv::Point2d> *out)
{
    const cv::Matx33d K = matrix(l.k), P = matrix(knew), I = cv::Matx33d::eye();
    switch (l.d.model) {
    case CAMPROJ_DISTORTION_NONE:
    case CAMPROJ_DISTORTION_BROWN_CONRADY:
        // To 1e-9, as far below the pixel grid as counting pixel centres needs.
        cv::undistortPoints(
            in, *out, K, coefficients(l.d, 0, l.d.count), I, P,
            cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-9));
        return true;
    case CAMPROJ_DISTORTION_KANNALA_BRANDT:
        cv::fisheye::undistortPoints(in, *out, K, coefficients(l.d, 0, 4), I, P);
        return true;
    default: return false;
    }
}

// The angle from the axis of the ray through pixel (u, v), independently of camproj.
double reference_angle(const Lens &l, double u, double v)
{
    std::vector<cv::Point2d> in{{u, v}}, out;
    const cv::Matx33d K = matrix(l.k), I = cv::Matx33d::eye();
    switch (l.d.model) {
    case CAMPROJ_DISTORTION_NONE:
    case CAMPROJ_DISTORTION_BROWN_CONRADY:
        cv::undistortPoints(
            in, out, K, coefficients(l.d, 0, l.d.count), I, cv::noArray(),
            cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-14));
        return std::atan(std::hypot(out[0].x, out[0].y));
    case CAMPROJ_DISTORTION_KANNALA_BRANDT:
        cv::fisheye::undistortPoints(in, out, K, coefficients(l.d, 0, 4));
        return std::atan(std::hypot(out[0].x, out[0].y));
    case CAMPROJ_DISTORTION_MEI: {
        // OpenCV's Brown-Conrady solver for k1 k2 p1 p2 on the sphere-projected point, then
        // Mei's closed-form lift to the unit sphere (cv::omnidir::undistortPoints divides
        // by the sphere point's z, which loses rays past 90 degrees).
        const cv::Vec2d m = normalised(l.k, u, v);
        std::vector<cv::Point2d> dm{{m[0], m[1]}}, um;
        cv::undistortPoints(
            dm, um, cv::Matx33d::eye(), coefficients(l.d, 1, 4), I, cv::noArray(),
            cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-14));
        const double xi = l.d.coeffs[0], r2 = um[0].x * um[0].x + um[0].y * um[0].y;
        const double lambda = (xi + std::sqrt(1 + (1 - xi * xi) * r2)) / (1 + r2);
        return std::atan2(lambda * std::sqrt(r2), lambda - xi);
    }
    default: break;
    }
    const cv::Vec2d target = normalised(l.k, u, v);
    const double closed = model_unproject_angle(l.d, target);
    if (!std::isnan(closed))
        return closed;
    // The fisheye polynomials: Newton's method on the published forward form, in
    // angle-axis coordinates e (the ray at angle |e| from the axis towards e).
    auto forward = [&](cv::Vec2d e) {
        const double t = cv::norm(e), s = t > 0 ? std::sin(t) / t : 1;
        cv::Vec2d m;
        model_project(l.d, {e[0] * s, e[1] * s, std::cos(t)}, &m);
        return m;
    };
    cv::Vec2d e = target;
    for (int i = 0; i < 100; i++) {
        const cv::Vec2d r = forward(e) - target;
        if (cv::norm(r) < 1e-15)
            break;
        const double h = 1e-7;
        const cv::Vec2d jx =
            (forward(e + cv::Vec2d(h, 0)) - forward(e - cv::Vec2d(h, 0))) / (2 * h);
        const cv::Vec2d jy =
            (forward(e + cv::Vec2d(0, h)) - forward(e - cv::Vec2d(0, h))) / (2 * h);
        const double det = jx[0] * jy[1] - jy[0] * jx[1];
        e -= cv::Vec2d(jy[1] * r[0] - jy[0] * r[1], -jx[1] * r[0] + jx[0] * r[1]) / det;
    }
    return cv::norm(e);
}

bool inside(double x, double y, int w, int h)
{
    return x >= -0.5 && x < w - 0.5 && y >= -0.5 && y < h - 0.5;
}

void check_undistorted(const Lens &l, const cv::FileNode &n, const char *name, double alpha)
{
    if (n.empty() || !n["error"].empty()) {
        std::printf("  %s: none (%s)\n", name,
                    n.empty() ? "absent" : std::string(n["error"]).c_str());
        return;
    }
    camproj_intrinsics knew{real(n, "fx"), real(n, "fy"), 0, real(n, "cx"), real(n, "cy")};
    if (!std::isnan(alpha) &&
        (l.d.model == CAMPROJ_DISTORTION_BROWN_CONRADY || l.d.model == CAMPROJ_DISTORTION_NONE)) {
        const cv::Matx33d P = cv::getOptimalNewCameraMatrix(
            matrix(l.k), coefficients(l.d, 0, l.d.count), cv::Size(l.w, l.h), alpha);
        expect_near(std::string(name) + " fx vs OpenCV", knew.fx, P(0, 0),
                    TOL_NEW_CAMERA_RELATIVE * P(0, 0));
        expect_near(std::string(name) + " cx vs OpenCV", knew.cx, P(0, 2),
                    TOL_NEW_CAMERA_RELATIVE * P(0, 0));
    }
    cv::Mat mx, my;
    reference_map(l, knew, &mx, &my);
    size_t filled = 0;
    for (int v = 0; v < l.h; v++)
        for (int u = 0; u < l.w; u++)
            filled += inside(mx.at<float>(v, u), my.at<float>(v, u), l.w, l.h);
    expect_near(std::string(name) + " filled share", real(n, "filled_share"),
                double(filled) / (double(l.w) * l.h), TOL_INSPECT_SHARE);
    std::vector<cv::Point2d> pixels, ideal;
    for (int v = 0; v < l.h; v++)
        for (int u = 0; u < l.w; u++)
            pixels.emplace_back(u, v);
    if (reference_undistort(l, knew, pixels, &ideal)) {
        size_t kept = 0;
        for (const cv::Point2d &p : ideal)
            kept += inside(p.x, p.y, l.w, l.h);
        expect_near(std::string(name) + " kept share", real(n, "kept_share"),
                    double(kept) / double(pixels.size()), TOL_INSPECT_SHARE);
    }
}

int figures(const std::string &calib, const std::string &json)
{
    const std::vector<Lens> lenses = read_lenses(calib);
    cv::FileStorage fs(json, cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
    if (!fs.isOpened()) {
        std::fprintf(stderr, "%s: cv::FileStorage cannot read it as JSON\n", json.c_str());
        return 1;
    }
    const cv::FileNode cameras = fs["cameras"];
    if (cameras.empty() || !cameras.isSeq() || cameras.size() == 0) {
        std::fprintf(stderr, "%s: no \"cameras\"\n", json.c_str());
        return 1;
    }
    for (const cv::FileNode &cam : cameras) {
        const size_t index = size_t(int(cam["index"]));
        if (index >= lenses.size()) {
            std::fprintf(stderr, "%s: camera %zu, the file has %zu\n", json.c_str(), index,
                         lenses.size());
            return 1;
        }
        const Lens &l = lenses[index];
        std::printf("camera %zu (%s, %d x %d):\n", index, camproj_distortion_model_name(l.d.model),
                    l.w, l.h);
        if (int(cam["image_width"]) != l.w || int(cam["image_height"]) != l.h ||
            std::string(cam["model"]) != camproj_distortion_model_name(l.d.model)) {
            std::printf("  FAIL: size or model differs from the file\n");
            failures++;
        }
        // The displacement field: its maximum over a dense evaluation of the map, on the
        // pixels inside the lens's domain (all of them, but where a Brown-Conrady fold
        // is known to lie inside the image).
        double fold = INFINITY;
        const bool fold_known = radial_fold(l.d, &fold);
        cv::Mat mx, my;
        reference_map(l, l.k, &mx, &my);
        double max = 0;
        size_t valid = 0;
        for (int v = 0; v < l.h; v++)
            for (int u = 0; u < l.w; u++) {
                const cv::Vec2d n = normalised(l.k, u, v);
                if (!(cv::norm(n) < fold))
                    continue;
                valid++;
                const double m = std::hypot(mx.at<float>(v, u) - u, my.at<float>(v, u) - v);
                if (!std::isnan(m))
                    max = std::max(max, m);
            }
        expect_near("max displacement (px)", real(cam, "max_displacement"), max,
                    TOL_INSPECT_DISPLACEMENT_PX);
        expect_near("map valid share", real(cam, "map_valid_share"),
                    double(valid) / (double(l.w) * l.h), TOL_INSPECT_SHARE);
        check_undistorted(l, cam["alpha0"], "alpha 0", 0);
        check_undistorted(l, cam["alpha1"], "alpha 1", 1);
        check_undistorted(l, cam["balance0"], "balance 0", NAN);
        check_undistorted(l, cam["balance1"], "balance 1", NAN);
        // The fields of view, from the rays of the edges' pixels.
        const double w = l.w, h = l.h, cx = l.k.cx, cy = l.k.cy;
        const double across[3][4] = {
            {-0.5, cy, w - 0.5, cy}, {cx, -0.5, cx, h - 0.5}, {-0.5, -0.5, w - 0.5, h - 0.5}};
        const char *names[3] = {"horizontal", "vertical", "diagonal"};
        const cv::FileNode fov = cam["fov"];
        for (int i = 0; i < 3 && int(fov["clipped"]) == 0; i++) {
            const double want = (reference_angle(l, across[i][0], across[i][1]) +
                                 reference_angle(l, across[i][2], across[i][3])) *
                                kDegree;
            if (std::isnan(want))
                std::printf("  fov %s: no reference for the lens\n", names[i]);
            else
                expect_near(std::string("fov ") + names[i] + " (deg)", real(fov, names[i]), want,
                            TOL_INSPECT_ANGLE_DEG);
        }
        const double domain = model_valid_angle(l.d);
        if (!std::isnan(domain))
            expect_near("valid angle (deg)", real(cam, "valid_angle"), domain * kDegree,
                        TOL_INSPECT_ANGLE_DEG);
        if (fold_known)
            expect_near("domain edge angle (deg)", real(cam, "domain_edge_angle"),
                        std::atan(fold) * kDegree, TOL_INSPECT_ANGLE_DEG);
        if (int(fov["clipped"]) != 0) {
            // The sides beyond the domain count to its edge: no field of view is wider than
            // twice the edge's angle.
            const double edge = real(cam, "domain_edge_angle");
            for (const char *name : names) {
                const bool ok = real(fov, name) <= 2 * edge * (1 + 1e-12) && real(fov, name) > 0;
                std::printf("  fov %s %.10g, clipped to twice %.10g%s\n", name, real(fov, name),
                            edge, ok ? "" : "  FAIL");
                failures += !ok;
            }
            continue;
        }
    }
    return failures ? 1 : 0;
}

// A report: a PNG of at least 1000 x 1000 pixels with drawing on a good part of it in many
// colours, or an SVG document with its text, lines and colour map.
int picture(const std::string &path)
{
    if (path.size() > 4 && path.compare(path.size() - 4, 4, ".svg") == 0) {
        std::ifstream in(path);
        std::stringstream ss;
        ss << in.rdbuf();
        const std::string svg = ss.str();
        auto count = [&](const char *tag) {
            size_t n = 0;
            for (size_t at = svg.find(tag); at != std::string::npos; at = svg.find(tag, at + 1))
                n++;
            return n;
        };
        const bool ok = svg.rfind("<?xml", 0) == 0 && svg.find("<svg ") != std::string::npos &&
                        svg.size() > 20 && svg.compare(svg.size() - 7, 7, "</svg>\n") == 0 &&
                        count("<text") >= 10 && count("<polyline") >= 20 && count("<image") >= 2;
        std::printf("%s: %zu bytes, %zu texts, %zu polylines, %zu images\n", path.c_str(),
                    svg.size(), count("<text"), count("<polyline"), count("<image"));
        return ok ? 0 : 1;
    }
    const cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
    if (m.empty()) {
        std::fprintf(stderr, "%s: not an image OpenCV reads\n", path.c_str());
        return 1;
    }
    size_t drawn = 0;
    std::set<int> colours;
    for (int y = 0; y < m.rows; y++)
        for (int x = 0; x < m.cols; x++) {
            const cv::Vec3b p = m.at<cv::Vec3b>(y, x);
            drawn += p != cv::Vec3b(255, 255, 255);
            colours.insert(p[0] << 16 | p[1] << 8 | p[2]);
        }
    const double share = double(drawn) / (double(m.rows) * m.cols);
    std::printf("%s: %d x %d, %.1f%% drawn, %zu colours\n", path.c_str(), m.cols, m.rows,
                100 * share, colours.size());
    return m.cols >= 1000 && m.rows >= 1000 && share > 0.1 && colours.size() >= 200 ? 0 : 1;
}

// The view centres C = -R^T t of `source`: cv::Rodrigues of an OpenCV file's
// extrinsic_parameters, or the quaternions of COLMAP's images.txt (parsed here) of camera
// `camera_id` (0: all), R from the quaternion's closed form.
int views(const std::string &source, const std::string &json, unsigned camera_id)
{
    std::vector<cv::Vec3d> centres;
    size_t others = 0;
    if (source.size() > 4 && source.compare(source.size() - 4, 4, ".txt") == 0) {
        std::ifstream in(source);
        std::string line;
        while (std::getline(in, line)) {
            if (line.empty() || line[0] == '#')
                continue;
            std::istringstream ss(line);
            unsigned id, camera;
            double w, x, y, z;
            cv::Vec3d t;
            ss >> id >> w >> x >> y >> z >> t[0] >> t[1] >> t[2] >> camera;
            std::getline(in, line); // the 2D points
            if (camera_id && camera != camera_id) {
                others++;
                continue;
            }
            const double n = std::sqrt(w * w + x * x + y * y + z * z);
            w /= n, x /= n, y /= n, z /= n;
            const cv::Matx33d R(1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                                2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                                2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y));
            centres.push_back(-(R.t() * t));
        }
    } else {
        cv::FileStorage fs(source, cv::FileStorage::READ);
        cv::Mat e;
        fs["extrinsic_parameters"] >> e;
        for (int v = 0; v < e.rows; v++) {
            cv::Matx33d R;
            cv::Rodrigues(cv::Vec3d(e.at<double>(v, 0), e.at<double>(v, 1), e.at<double>(v, 2)), R);
            centres.push_back(
                -(R.t() * cv::Vec3d(e.at<double>(v, 3), e.at<double>(v, 4), e.at<double>(v, 5))));
        }
    }
    cv::FileStorage fs(json, cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
    const cv::FileNode got = fs["view_centres"];
    expect_near("view count", double(int(fs["view_count"])), double(centres.size()), 0);
    if (!fs["views_of_other_cameras"].empty() || others)
        expect_near("views of other cameras", double(int(fs["views_of_other_cameras"])),
                    double(others), 0);
    if (got.size() != centres.size())
        return 1;
    double worst = 0;
    for (size_t i = 0; i < centres.size(); i++)
        for (int k = 0; k < 3; k++)
            worst = std::max(worst, std::fabs(double(got[int(i)][k]) - centres[i][k]) /
                                        (1 + cv::norm(centres[i])));
    expect_near("view centres (relative)", worst, 0, TOL_INSPECT_CENTRE_RELATIVE);
    return failures ? 1 : 0;
}

} // namespace

int main(int argc, char **argv)
{
    const std::string cmd = argc > 1 ? argv[1] : "";
    if (cmd == "figures" && argc == 4)
        return figures(argv[2], argv[3]);
    if (cmd == "picture" && argc == 3)
        return picture(argv[2]);
    if (cmd == "views" && (argc == 4 || argc == 5))
        return views(argv[2], argv[3], argc == 5 ? unsigned(std::atoi(argv[4])) : 0u);
    std::fprintf(stderr, "usage: see the top of tests/cli/inspect_check.cpp\n");
    return 2;
}
