#include "lens_figures.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cli.h"

namespace inspect
{
namespace
{

constexpr double kPi = 3.14159265358979323846;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

// The camera at the origin with no image bounds: projections report where, not whether.
camproj_camera unbounded(const camproj_camera &camera)
{
    camproj_camera c = camera;
    c.extrinsics = camproj_extrinsics_identity();
    c.image_width = c.image_height = 0;
    return c;
}

bool projected(camproj_point_status s)
{
    return s == CAMPROJ_POINT_OK || s == CAMPROJ_POINT_OUTSIDE_IMAGE;
}

// Camera-frame points through the lens, split into polylines where a point has no pixel
// or lands implausibly far from the sensor (`reach` sensor sizes away).
std::vector<Polyline> project_paths(const camproj_camera &camera,
                                    const std::vector<std::vector<camproj_vec3>> &paths,
                                    double reach = 3)
{
    const camproj_camera c = unbounded(camera);
    const double w = camera.image_width, h = camera.image_height;
    std::vector<Polyline> out;
    for (const auto &path : paths) {
        Polyline run;
        for (const camproj_vec3 &p : path) {
            camproj_vec2 px;
            camproj_point_status s;
            cli::check(camproj_project_point(&c, p, &px, nullptr, &s), "projecting a line");
            const bool near =
                std::fabs(px.x - w / 2) < reach * w && std::fabs(px.y - h / 2) < reach * h;
            if (projected(s) && near) {
                run.push_back({px.x, px.y});
            } else {
                if (run.size() >= 2)
                    out.push_back(run);
                run.clear();
            }
        }
        if (run.size() >= 2)
            out.push_back(run);
    }
    return out;
}

// The undistortion map into the new intrinsics `k` (an image of the sensor's size) at
// the pixels the grid samples: an image of the grid's size whose intrinsics are `k` scaled
// by the stride, so its pixel i is pixel stride * i + offset of the full image.
void sample_map(camproj_context *ctx, const camproj_camera &camera, const camproj_intrinsics &k,
                SampledMap *out)
{
    const uint32_t s = share_stride(camera.image_width, camera.image_height);
    out->stride = s;
    out->offset = (s - 1) / 2.0;
    out->width = std::max(1u, camera.image_width / s);
    out->height = std::max(1u, camera.image_height / s);
    const size_t n = size_t(out->width) * out->height;
    out->x.assign(n, 0);
    out->y.assign(n, 0);
    out->status.assign(n, 0);
    camproj_intrinsics scaled = k;
    scaled.fx /= s;
    scaled.fy /= s;
    scaled.skew /= s;
    scaled.cx = (k.cx - out->offset) / s;
    scaled.cy = (k.cy - out->offset) / s;
    camproj_map_outputs maps{};
    maps.x = {out->x.data(),    out->width, out->height, out->width * sizeof(float), 1,
              CAMPROJ_PIXEL_F32};
    maps.y = {out->y.data(),    out->width, out->height, out->width * sizeof(float), 1,
              CAMPROJ_PIXEL_F32};
    maps.status = {out->status.data(), out->width, out->height, out->width, 1, CAMPROJ_PIXEL_U8};
    camproj_map_options options = camproj_map_options_default();
    options.new_intrinsics = &scaled;
    cli::check(camproj_undistort_map(ctx, &camera, &options, &maps, nullptr),
               "the undistortion map");
}

DisplacementField displacement_field(camproj_context *ctx, const camproj_camera &camera)
{
    DisplacementField f;
    sample_map(ctx, camera, camera.intrinsics, &f.map);
    double sum = 0;
    size_t valid = 0;
    for (uint32_t j = 0; j < f.map.height; j++)
        for (uint32_t i = 0; i < f.map.width; i++) {
            const double m = f.sample_magnitude(i, j);
            if (std::isnan(m))
                continue;
            valid++;
            sum += m;
            if (m > f.max) {
                f.max = m;
                f.max_at = {f.map.pixel(i), f.map.pixel(j)};
            }
        }
    const size_t n = f.map.x.size();
    f.mean = valid ? sum / double(valid) : 0;
    f.valid_share = n ? double(valid) / double(n) : 0;
    return f;
}

bool inside_sensor(double x, double y, double w, double h)
{
    return x >= -0.5 && x < w - 0.5 && y >= -0.5 && y < h - 0.5;
}

// The new image of `rule` ("alpha": camproj_new_intrinsics_alpha, "balance":
// camproj_new_intrinsics_balance) at `value`, with its outline and shares.
UndistortedImage undistorted_image(camproj_context *ctx, const camproj_camera &camera,
                                   const char *rule, double value)
{
    UndistortedImage img;
    img.rule = rule;
    img.value = value;
    const uint32_t w = camera.image_width, h = camera.image_height;
    camproj_status s;
    if (img.rule == "alpha") {
        s = camproj_new_intrinsics_alpha(&camera, value, 0, 0, &img.intrinsics, nullptr);
    } else {
        camproj_balance_options options = camproj_balance_options_default();
        options.balance = value;
        s = camproj_new_intrinsics_balance(&camera, &options, &img.intrinsics);
    }
    if (s != CAMPROJ_OK) {
        img.error = camproj_last_error_message();
        return img;
    }
    const camproj_intrinsics &k = img.intrinsics;
    // The border of the new image, 64 points per side, back to the sensor through the lens.
    std::vector<camproj_vec3> border;
    const double corners[5][2] = {
        {-0.5, -0.5}, {w - 0.5, -0.5}, {w - 0.5, h - 0.5}, {-0.5, h - 0.5}, {-0.5, -0.5}};
    for (int side = 0; side < 4; side++)
        for (int i = 0; i < 64 + (side == 3); i++) {
            const double t = i / 64.0;
            const double u = corners[side][0] + t * (corners[side + 1][0] - corners[side][0]);
            const double v = corners[side][1] + t * (corners[side + 1][1] - corners[side][1]);
            const double y = (v - k.cy) / k.fy, x = (u - k.cx - k.skew * y) / k.fx;
            border.push_back({x, y, 1});
        }
    img.outline = project_paths(camera, {border}, 4);

    // kept: the sensor's pixels (the grid's samples) undistorted into the new image.
    const uint32_t stride = share_stride(w, h);
    const double offset = (stride - 1) / 2.0;
    std::vector<double> pixels, ideal;
    for (uint32_t j = 0; j < std::max(1u, h / stride); j++)
        for (uint32_t i = 0; i < std::max(1u, w / stride); i++) {
            pixels.push_back(stride * i + offset);
            pixels.push_back(stride * j + offset);
        }
    const size_t count = pixels.size() / 2;
    ideal.resize(pixels.size());
    std::vector<uint8_t> status(count);
    camproj_undistort_options options = camproj_undistort_options_default();
    options.new_intrinsics = &k;
    const camproj_input_view in =
        camproj_input_packed(pixels.data(), count, 2, CAMPROJ_SCALAR_FLOAT64);
    camproj_undistort_outputs out{
        camproj_output_packed(ideal.data(), count, 2, CAMPROJ_SCALAR_FLOAT64),
        camproj_output_packed(status.data(), count, 1, CAMPROJ_SCALAR_UINT8)};
    cli::check(camproj_undistort_pixels(ctx, &camera, &in, &options, &out, nullptr),
               "undistorting the sensor's pixels");
    size_t kept = 0;
    for (size_t i = 0; i < count; i++)
        kept +=
            status[i] == CAMPROJ_POINT_OK && inside_sensor(ideal[2 * i], ideal[2 * i + 1], w, h);
    img.kept_share = count ? double(kept) / double(count) : 0;

    // filled: the new image's pixels (the grid's samples) whose source lies on the sensor.
    SampledMap map;
    sample_map(ctx, camera, k, &map);
    size_t filled = 0;
    for (size_t i = 0; i < map.status.size(); i++)
        filled += map.status[i] == CAMPROJ_POINT_OK && inside_sensor(map.x[i], map.y[i], w, h);
    img.filled_share = map.status.empty() ? 0 : double(filled) / double(map.status.size());
    return img;
}

// A unit ray from angle-axis coordinates: angle |e| from the optical axis towards (e, 0).
camproj_vec3 ray_of(Point e)
{
    const double theta = std::hypot(e.x, e.y);
    if (theta == 0)
        return {0, 0, 1};
    const double s = std::sin(theta) / theta;
    return {e.x * s, e.y * s, std::cos(theta)};
}

// The angle from the optical axis of the ray through `pixel`, NaN outside the lens's
// domain. In front of the camera's plane the library's undistortion solves for it; a
// wide-angle lens's pixel that sees behind the plane (BEHIND_CAMERA: it has no
// normalised point) is solved for here by Newton's method on the library's projection, in
// angle-axis coordinates (which go past 90 degrees), to 1e-9 px.
double ray_angle(camproj_context *ctx, const camproj_camera &camera, Point pixel,
                 double valid_angle)
{
    const camproj_camera c = unbounded(camera);
    double ideal[2];
    uint8_t status = 0;
    const double px[2] = {pixel.x, pixel.y};
    const camproj_input_view in = camproj_input_packed(px, 1, 2, CAMPROJ_SCALAR_FLOAT64);
    const camproj_undistort_outputs out{camproj_output_packed(ideal, 1, 2, CAMPROJ_SCALAR_FLOAT64),
                                        camproj_output_packed(&status, 1, 1, CAMPROJ_SCALAR_UINT8)};
    cli::check(camproj_undistort_pixels(ctx, &c, &in, nullptr, &out, nullptr),
               "undistorting a pixel");
    if (status == CAMPROJ_POINT_OK)
        return std::atan(std::hypot(ideal[0], ideal[1]));
    if (status != CAMPROJ_POINT_BEHIND_CAMERA)
        return kNaN;
    auto residual = [&](Point e, Point *r) {
        camproj_vec2 q;
        camproj_point_status s;
        cli::check(camproj_project_point(&c, ray_of(e), &q, nullptr, &s), "projecting a ray");
        *r = {q.x - pixel.x, q.y - pixel.y};
        return projected(s);
    };
    // Start beyond 90 degrees in the pixel's direction from the principal point.
    const camproj_intrinsics &k = camera.intrinsics;
    const double ny = (pixel.y - k.cy) / k.fy, nx = (pixel.x - k.cx - k.skew * ny) / k.fx;
    const double n = std::hypot(nx, ny), start = (kPi / 2 + std::min(valid_angle, kPi)) / 2;
    Point e{nx / n * start, ny / n * start};
    for (int i = 0; i < 60; i++) {
        Point r, rx, ry;
        if (!residual(e, &r))
            return kNaN;
        if (std::hypot(r.x, r.y) < 1e-9)
            return std::hypot(e.x, e.y);
        const double h = 1e-7;
        if (!residual({e.x + h, e.y}, &rx) || !residual({e.x, e.y + h}, &ry))
            return kNaN;
        const double a = (rx.x - r.x) / h, b = (ry.x - r.x) / h, cc = (rx.y - r.y) / h,
                     d = (ry.y - r.y) / h, det = a * d - b * cc;
        if (!(std::fabs(det) > 0))
            return kNaN;
        Point step{-(d * r.x - b * r.y) / det, -(-cc * r.x + a * r.y) / det};
        // Stay inside the domain: at most halfway to its edge per step.
        const double len = std::hypot(e.x + step.x, e.y + step.y);
        const double room = valid_angle - std::hypot(e.x, e.y);
        if (len >= valid_angle) {
            const double scale = std::max(0.0, std::hypot(e.x, e.y) + room / 2) / len;
            step = {(e.x + step.x) * scale - e.x, (e.y + step.y) * scale - e.y};
        }
        e = {e.x + step.x, e.y + step.y};
    }
    return kNaN;
}

// The angle of the end of the segment from the principal point to `end`; when `end` lies
// outside the domain, that of the last point inside it along the segment.
double end_angle(camproj_context *ctx, const camproj_camera &camera, double valid_angle, Point end,
                 bool *clipped)
{
    const double a = ray_angle(ctx, camera, end, valid_angle);
    if (!std::isnan(a))
        return a;
    *clipped = true;
    const Point centre{camera.intrinsics.cx, camera.intrinsics.cy};
    double lo = 0, hi = 1, best = 0;
    for (int i = 0; i < 40; i++) {
        const double t = (lo + hi) / 2;
        const double angle = ray_angle(
            ctx, camera, {centre.x + t * (end.x - centre.x), centre.y + t * (end.y - centre.y)},
            valid_angle);
        if (std::isnan(angle)) {
            hi = t;
        } else {
            lo = t;
            best = angle;
        }
    }
    return best;
}

FieldOfView field_of_view(camproj_context *ctx, const camproj_camera &camera, double valid_angle)
{
    FieldOfView f;
    const double w = camera.image_width, h = camera.image_height;
    const double cx = camera.intrinsics.cx, cy = camera.intrinsics.cy;
    auto across = [&](Point a, Point b) {
        return end_angle(ctx, camera, valid_angle, a, &f.clipped) +
               end_angle(ctx, camera, valid_angle, b, &f.clipped);
    };
    f.horizontal = across({-0.5, cy}, {w - 0.5, cy});
    f.vertical = across({cx, -0.5}, {cx, h - 0.5});
    f.diagonal = across({-0.5, -0.5}, {w - 0.5, h - 0.5});
    return f;
}

std::vector<Polyline> domain_edge(const camproj_camera &camera, double valid_angle,
                                  double *edge_angle)
{
    *edge_angle = valid_angle;
    const camproj_distortion &d = camera.distortion;
    std::vector<camproj_vec3> ring;
    const int n = 720;
    if (d.model == CAMPROJ_DISTORTION_BROWN_CONRADY) {
        double radius = 0;
        cli::check(camproj_distortion_valid_domain(&d, &radius, nullptr), "the lens's domain");
        if (!std::isfinite(radius))
            return {};
        radius *= 1 - 1e-9;
        *edge_angle = std::atan(radius);
        for (int i = 0; i <= n; i++) {
            const double phi = 2 * kPi * i / n;
            ring.push_back({radius * std::cos(phi), radius * std::sin(phi), 1});
        }
    } else if (d.model != CAMPROJ_DISTORTION_NONE && valid_angle < kPi) {
        // Just inside the cone (a ray at valid_angle itself is outside).
        const double theta = valid_angle * (1 - 1e-9);
        for (int i = 0; i <= n; i++) {
            const double phi = 2 * kPi * i / n;
            ring.push_back({std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                            std::cos(theta)});
        }
    } else {
        return {};
    }
    return project_paths(camera, {ring}, 4);
}

// Lines on z = 1 over the normalised box the sensor's border undistorts into (each side
// at most tan 80 degrees from the axis), 10 intervals each way.
std::vector<Polyline> straight_lines(camproj_context *ctx, const camproj_camera &camera)
{
    const uint32_t w = camera.image_width, h = camera.image_height;
    std::vector<double> border;
    for (int i = 0; i <= 32; i++) {
        const double t = i / 32.0;
        const double pts[4][2] = {
            {t * (w - 1), 0}, {t * (w - 1), h - 1.0}, {0, t * (h - 1)}, {w - 1.0, t * (h - 1)}};
        for (const auto &p : pts) {
            border.push_back(p[0]);
            border.push_back(p[1]);
        }
    }
    const size_t count = border.size() / 2;
    std::vector<double> ideal(border.size());
    std::vector<uint8_t> status(count);
    const camproj_camera c = unbounded(camera);
    const camproj_input_view in =
        camproj_input_packed(border.data(), count, 2, CAMPROJ_SCALAR_FLOAT64);
    camproj_undistort_outputs out{
        camproj_output_packed(ideal.data(), count, 2, CAMPROJ_SCALAR_FLOAT64),
        camproj_output_packed(status.data(), count, 1, CAMPROJ_SCALAR_UINT8)};
    cli::check(camproj_undistort_pixels(ctx, &c, &in, nullptr, &out, nullptr),
               "undistorting the sensor's border");
    // Where part of the border has no ray in front of the camera, the lines span what
    // the lens models: up to its valid radius (Brown-Conrady's disc, tan of the others'
    // angle), at most 80 degrees off axis.
    double radius = INFINITY;
    cli::check(camproj_distortion_valid_domain(&camera.distortion, &radius, nullptr),
               "the lens's domain");
    const double limit = std::min(std::tan(80 * kPi / 180), radius);
    double x0 = -limit, x1 = limit, y0 = -limit, y1 = limit;
    double bx0 = 1e300, bx1 = -1e300, by0 = 1e300, by1 = -1e300;
    for (size_t i = 0; i < count; i++)
        if (status[i] == CAMPROJ_POINT_OK) {
            bx0 = std::min(bx0, ideal[2 * i]);
            bx1 = std::max(bx1, ideal[2 * i]);
            by0 = std::min(by0, ideal[2 * i + 1]);
            by1 = std::max(by1, ideal[2 * i + 1]);
        }
    // Where the whole border undistorted, its box; sides whose points failed keep the limit.
    const bool all =
        std::all_of(status.begin(), status.end(), [](uint8_t s) { return s == CAMPROJ_POINT_OK; });
    if (all) {
        x0 = std::max(x0, bx0);
        x1 = std::min(x1, bx1);
        y0 = std::max(y0, by0);
        y1 = std::min(y1, by1);
    }
    std::vector<std::vector<camproj_vec3>> lines;
    const int intervals = 10, samples = 400;
    for (int i = 0; i <= intervals; i++) {
        const double x = x0 + (x1 - x0) * i / intervals, y = y0 + (y1 - y0) * i / intervals;
        std::vector<camproj_vec3> vertical, horizontal;
        for (int j = 0; j <= samples; j++) {
            const double t = double(j) / samples;
            vertical.push_back({x, y0 + (y1 - y0) * t, 1});
            horizontal.push_back({x0 + (x1 - x0) * t, y, 1});
        }
        lines.push_back(vertical);
        lines.push_back(horizontal);
    }
    return project_paths(camera, lines);
}

} // namespace

double DisplacementField::sample_magnitude(uint32_t i, uint32_t j) const
{
    const size_t k = size_t(j) * map.width + i;
    if (map.status[k] != CAMPROJ_POINT_OK)
        return kNaN;
    return std::hypot(double(map.x[k]) - map.pixel(i), double(map.y[k]) - map.pixel(j));
}

bool DisplacementField::at(double u, double v, Point *displacement) const
{
    const auto index = [&](double p, uint32_t n) {
        const double i = std::round((p - map.offset) / map.stride);
        return uint32_t(std::clamp(i, 0.0, double(n - 1)));
    };
    const uint32_t i = index(u, map.width), j = index(v, map.height);
    const size_t k = size_t(j) * map.width + i;
    if (map.status[k] != CAMPROJ_POINT_OK)
        return false;
    *displacement = {double(map.x[k]) - map.pixel(i), double(map.y[k]) - map.pixel(j)};
    return true;
}

uint32_t share_stride(uint32_t width, uint32_t height)
{
    const double pixels = double(width) * height;
    return pixels <= 4e6 ? 1u : uint32_t(std::ceil(std::sqrt(pixels / 4e6)));
}

LensFigures compute_lens_figures(camproj_context *ctx, const camproj_camera &camera)
{
    if (camera.image_width == 0 || camera.image_height == 0)
        throw cli::Failure("the calibration has no image size (image_width, image_height)");
    LensFigures f;
    const camproj_camera at_origin = [&] {
        camproj_camera c = camera;
        c.extrinsics = camproj_extrinsics_identity();
        return c;
    }();
    f.field = displacement_field(ctx, at_origin);
    f.alpha0 = undistorted_image(ctx, at_origin, "alpha", 0);
    f.alpha1 = undistorted_image(ctx, at_origin, "alpha", 1);
    // A lens the pinhole cannot hold whole (a pixel sees behind the camera's plane) has no
    // alpha images; cv::fisheye's balance keeps the edges' midpoints instead.
    if (!f.alpha0.error.empty() || !f.alpha1.error.empty()) {
        f.balance0 = undistorted_image(ctx, at_origin, "balance", 0);
        f.balance1 = undistorted_image(ctx, at_origin, "balance", 1);
    }
    cli::check(camproj_distortion_valid_angle(&camera.distortion, &f.valid_angle),
               "the lens's domain");
    f.domain_edge = domain_edge(at_origin, f.valid_angle, &f.edge_angle);
    f.fov = field_of_view(ctx, at_origin, f.valid_angle);
    f.straight_lines = straight_lines(ctx, at_origin);
    return f;
}

} // namespace inspect
