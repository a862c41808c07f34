// camproj inspect: one picture (PNG or SVG) of what a calibration means, and its figures
// as JSON: the lens's displacement field, what undistortion keeps of the sensor, the valid
// domain and the fields of view, straight lines through the lens, the calibration's views
// and a rig's layout.
#include <camproj/camproj.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli.h"
#include "commands.h"
#include "lens_figures.h"
#include "report_canvas.h"

namespace
{

const char *kUsage =
    "usage: camproj inspect --calib FILE [--camera N|all] [--images FILE]\n"
    "                       [-o REPORT.png|REPORT.svg] [--json]\n\n"
    "Draws what a calibration does into one picture (the format from the extension; SVG is\n"
    "vector and stays sharp when zoomed): the lens's displacement field (the distance between\n"
    "each pixel of the undistorted image and where the lens puts it on the sensor, as colour\n"
    "with arrows), the outlines of the undistorted images of alpha 0 and alpha 1\n"
    "(cv::getOptimalNewCameraMatrix; for a lens whose pixels see behind the camera, balance\n"
    "0 and 1 of cv::fisheye) on the sensor with the share of the sensor each keeps,\n"
    "the edge of the lens's valid domain, the fields of view, a grid of straight lines\n"
    "through the lens, the calibration's views (OpenCV's extrinsic_parameters with the\n"
    "board, or COLMAP's images: camera positions from above and from the side) and a\n"
    "legend. With --json, the same figures go to standard output.\n\n"
    "  --calib FILE   OpenCV YAML/JSON, ROS camera_info, COLMAP cameras.txt, or a rig\n"
    "                 (Kalibr camchain, Basalt calibration)\n"
    "  --images FILE  COLMAP's images.txt: its images of the camera are the views (default:\n"
    "                 the images.txt beside a COLMAP cameras.txt, when there is one)\n"
    "  --camera N     the rig's camera N (default 0); \"all\" draws every camera and the\n"
    "                 rig's layout (camera poses, baselines in metres, the angles between\n"
    "                 the cameras' orientations)\n"
    "  -o REPORT      the picture: .png or .svg\n"
    "  --json         print the figures as JSON (angles in degrees, displacements in pixels)\n"
    "At least one of -o and --json. Nothing is written when the file cannot be read.\n";

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = 180 / kPi;

using inspect::LensFigures;
using inspect::Polyline;
using report::Anchor;
using report::Canvas;
using report::Colour;
using report::Point;

// One camera of the file, with what is drawn of it.
struct Subject {
    size_t index = 0;
    camproj_camera camera{}; // at the origin of its own frame
    LensFigures figures;
};

// The calibration's views: its poses (world = the board's frame) and its board.
struct Views {
    std::vector<camproj_extrinsics> poses;
    std::vector<std::string> names; // COLMAP's image names (empty for OpenCV's views)
    std::string source;             // "extrinsic_parameters" or the images.txt read
    size_t skipped = 0;             // images of images.txt taken with other cameras
    uint32_t board_width = 0, board_height = 0;
    double square = 0;
};

// Everything the report shows.
struct Report {
    std::string path;
    bool rig = false;
    size_t camera_count = 1;
    std::vector<Subject> subjects;
    std::vector<camproj_extrinsics> rig_poses; // rig frame -> camera, every camera of a rig
    Views views;
};

// ---- reading -------------------------------------------------------------------------

camproj_camera camera_of(const camproj_intrinsics &k, const camproj_distortion &d, uint32_t w,
                         uint32_t h, const std::string &path)
{
    camproj_camera c;
    if (camproj_camera_init_perspective(&k, nullptr, &d, w, h, &c) != CAMPROJ_OK)
        throw cli::Failure(path + ": " + camproj_last_error_message());
    if (w == 0 || h == 0)
        throw cli::Failure(path + ": the calibration has no image size (image_width, "
                                  "image_height), which the report is drawn over");
    return c;
}

// The images of COLMAP's images.txt at `path` taken with the camera `camera_id` (every
// image when the calibration is no COLMAP camera: `camera_id` 0 matches all).
void read_colmap_views(const std::string &path, uint32_t camera_id, Views *views)
{
    camproj_posed_images images = {};
    if (camproj_posed_images_read(path.c_str(), &images) != CAMPROJ_OK)
        throw cli::Failure(camproj_last_error_message());
    views->source = path;
    for (size_t i = 0; i < images.count; i++) {
        const camproj_posed_image &im = images.images[i];
        if (camera_id != 0 && im.camera_id != camera_id) {
            views->skipped++;
            continue;
        }
        camproj_extrinsics e;
        if (camproj_posed_image_extrinsics(&im, &e) != CAMPROJ_OK) {
            camproj_posed_images_clear(&images);
            throw cli::Failure(path + ": image " + std::to_string(im.image_id) + ": " +
                               camproj_last_error_message());
        }
        views->poses.push_back(e);
        views->names.push_back(im.name);
    }
    camproj_posed_images_clear(&images);
}

Report read_report(const std::string &path, const std::string &camera_choice,
                   const std::string &images_path)
{
    Report r;
    r.path = path;
    const bool all = camera_choice == "all";
    const long long index = all ? 0 : cli::parse_integer(camera_choice, "--camera", 0, 1 << 20);
    if (cli::looks_like_rig(path)) {
        camproj_rig rig;
        if (camproj_rig_read(path.c_str(), CAMPROJ_RIG_AUTO, &rig) != CAMPROJ_OK)
            throw cli::Failure(camproj_last_error_message());
        r.rig = true;
        r.camera_count = rig.camera_count;
        if (!all && size_t(index) >= rig.camera_count)
            throw cli::Failure(path + ": --camera " + camera_choice + ": the rig has " +
                               std::to_string(rig.camera_count) + " camera" +
                               (rig.camera_count == 1 ? "" : "s") + " (0 to " +
                               std::to_string(rig.camera_count - 1) + ")");
        for (size_t i = 0; i < rig.camera_count; i++) {
            const camproj_rig_camera &c = rig.cameras[i];
            r.rig_poses.push_back(c.from_rig);
            if (all || i == size_t(index))
                r.subjects.push_back(
                    {i,
                     camera_of(c.intrinsics, c.distortion, c.image_width, c.image_height, path),
                     {}});
        }
        return r;
    }
    cli::Calibration cal(path);
    const camproj_calibration &c = cal.get();
    if (index != 0)
        throw cli::Failure(path + ": --camera " + camera_choice +
                           ": the file holds one camera (camera 0)");
    r.subjects.push_back(
        {0, camera_of(c.intrinsics, c.distortion, c.image_width, c.image_height, path), {}});
    for (size_t v = 0; v < c.view_count; v++) {
        camproj_extrinsics e;
        cli::check(camproj_extrinsics_from_rvec_tvec(c.views[v].rvec, c.views[v].tvec, &e),
                   path + ": view " + std::to_string(v));
        r.views.poses.push_back(e);
        r.views.source = "extrinsic_parameters";
    }
    // A COLMAP camera's views are its images in the model's images.txt: the one named, or
    // the one beside cameras.txt.
    const bool colmap =
        camproj_calibration_format_from_path(path.c_str()) == CAMPROJ_CALIBRATION_COLMAP_TEXT;
    std::string images = images_path;
    if (images.empty() && colmap) {
        const std::filesystem::path beside =
            std::filesystem::path(path).parent_path() / "images.txt";
        std::error_code ec;
        if (std::filesystem::is_regular_file(beside, ec) &&
            !std::filesystem::equivalent(beside, path, ec))
            images = beside.string();
    }
    if (!images.empty()) {
        r.views.poses.clear();
        read_colmap_views(images, colmap ? c.camera_id : 0, &r.views);
    }
    r.views.board_width = c.board_width;
    r.views.board_height = c.board_height;
    r.views.square = c.square_size;
    return r;
}

// ---- geometry ------------------------------------------------------------------------

camproj_vec3 centre_of(const camproj_extrinsics &e)
{
    // C = -R^T t
    camproj_vec3 c;
    c.x = -(e.R.m[0][0] * e.t.x + e.R.m[1][0] * e.t.y + e.R.m[2][0] * e.t.z);
    c.y = -(e.R.m[0][1] * e.t.x + e.R.m[1][1] * e.t.y + e.R.m[2][1] * e.t.z);
    c.z = -(e.R.m[0][2] * e.t.x + e.R.m[1][2] * e.t.y + e.R.m[2][2] * e.t.z);
    return c;
}

// A camera-frame direction in the world: R^T d.
camproj_vec3 to_world(const camproj_extrinsics &e, camproj_vec3 d)
{
    return {e.R.m[0][0] * d.x + e.R.m[1][0] * d.y + e.R.m[2][0] * d.z,
            e.R.m[0][1] * d.x + e.R.m[1][1] * d.y + e.R.m[2][1] * d.z,
            e.R.m[0][2] * d.x + e.R.m[1][2] * d.y + e.R.m[2][2] * d.z};
}

double distance(camproj_vec3 a, camproj_vec3 b)
{
    return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                     (a.z - b.z) * (a.z - b.z));
}

// The angle (radians) of the rotation from camera a's frame to camera b's: R_b R_a^T.
double relative_angle(const camproj_extrinsics &a, const camproj_extrinsics &b)
{
    camproj_mat3 r;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r.m[i][j] =
                b.R.m[i][0] * a.R.m[j][0] + b.R.m[i][1] * a.R.m[j][1] + b.R.m[i][2] * a.R.m[j][2];
    camproj_vec3 axis;
    double angle = 0;
    cli::check(camproj_rotation_to_axis_angle(r, &axis, &angle), "the rig's rotations");
    return angle;
}

// ---- JSON ----------------------------------------------------------------------------

std::string number(double v)
{
    if (!std::isfinite(v))
        return "null";
    char s[32];
    std::snprintf(s, sizeof s, "%.10g", v);
    return s;
}

std::string quoted(const std::string &s)
{
    std::string out = "\"";
    for (unsigned char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += char(c);
        } else if (c < 0x20) {
            char e[8];
            std::snprintf(e, sizeof e, "\\u%04x", c);
            out += e;
        } else {
            out += char(c);
        }
    }
    return out + "\"";
}

std::string undistorted_json(const inspect::UndistortedImage &img)
{
    if (!img.error.empty())
        return "{\"error\": " + quoted(img.error) + "}";
    const camproj_intrinsics &k = img.intrinsics;
    return "{\"kept_share\": " + number(img.kept_share) +
           ", \"filled_share\": " + number(img.filled_share) + ", \"fx\": " + number(k.fx) +
           ", \"fy\": " + number(k.fy) + ", \"cx\": " + number(k.cx) + ", \"cy\": " + number(k.cy) +
           "}";
}

void print_json(const Report &r)
{
    std::printf("{\n  \"file\": %s,\n  \"rig\": %s,\n  \"camera_count\": %zu,\n  \"cameras\": [",
                quoted(r.path).c_str(), r.rig ? "true" : "false", r.camera_count);
    for (size_t i = 0; i < r.subjects.size(); i++) {
        const Subject &s = r.subjects[i];
        const LensFigures &f = s.figures;
        const camproj_camera &c = s.camera;
        std::string coeffs;
        for (unsigned j = 0; j < c.distortion.count; j++)
            coeffs += (j ? ", " : "") + number(c.distortion.coeffs[j]);
        std::printf(
            "%s\n    {\n      \"index\": %zu,\n      \"image_width\": %u,\n"
            "      \"image_height\": %u,\n      \"fx\": %s, \"fy\": %s, \"cx\": %s, \"cy\": %s,"
            " \"skew\": %s,\n      \"model\": %s,\n      \"coefficients\": [%s],\n",
            i ? "," : "", s.index, c.image_width, c.image_height, number(c.intrinsics.fx).c_str(),
            number(c.intrinsics.fy).c_str(), number(c.intrinsics.cx).c_str(),
            number(c.intrinsics.cy).c_str(), number(c.intrinsics.skew).c_str(),
            quoted(camproj_distortion_model_name(c.distortion.model)).c_str(), coeffs.c_str());
        std::printf("      \"max_displacement\": %s,\n      \"max_displacement_at\": [%s, %s],\n"
                    "      \"mean_displacement\": %s,\n      \"map_valid_share\": %s,\n",
                    number(f.field.max).c_str(), number(f.field.max_at.x).c_str(),
                    number(f.field.max_at.y).c_str(), number(f.field.mean).c_str(),
                    number(f.field.valid_share).c_str());
        std::printf("      \"alpha0\": %s,\n      \"alpha1\": %s,\n",
                    undistorted_json(f.alpha0).c_str(), undistorted_json(f.alpha1).c_str());
        if (!f.balance0.rule.empty())
            std::printf("      \"balance0\": %s,\n      \"balance1\": %s,\n",
                        undistorted_json(f.balance0).c_str(), undistorted_json(f.balance1).c_str());
        std::printf("      \"valid_angle\": %s,\n      \"domain_edge_angle\": %s,\n"
                    "      \"fov\": {\"horizontal\": %s, \"vertical\": %s,"
                    " \"diagonal\": %s, \"clipped\": %s}\n    }",
                    number(f.valid_angle * kDegree).c_str(), number(f.edge_angle * kDegree).c_str(),
                    number(f.fov.horizontal * kDegree).c_str(),
                    number(f.fov.vertical * kDegree).c_str(),
                    number(f.fov.diagonal * kDegree).c_str(), f.fov.clipped ? "true" : "false");
    }
    std::printf("\n  ],\n  \"view_count\": %zu", r.views.poses.size());
    if (!r.views.source.empty())
        std::printf(",\n  \"views_from\": %s", quoted(r.views.source).c_str());
    if (!r.views.names.empty() || r.views.skipped) {
        std::printf(",\n  \"views_of_other_cameras\": %zu,\n  \"view_names\": [", r.views.skipped);
        for (size_t v = 0; v < r.views.names.size(); v++)
            std::printf("%s%s", v ? ", " : "", quoted(r.views.names[v]).c_str());
        std::printf("]");
    }
    if (!r.views.poses.empty()) {
        std::printf(",\n  \"view_centres\": [");
        for (size_t v = 0; v < r.views.poses.size(); v++) {
            const camproj_vec3 c = centre_of(r.views.poses[v]);
            std::printf("%s[%s, %s, %s]", v ? ", " : "", number(c.x).c_str(), number(c.y).c_str(),
                        number(c.z).c_str());
        }
        std::printf("]");
    }
    if (r.rig) {
        std::printf(",\n  \"baselines\": [");
        bool first = true;
        for (size_t a = 0; a < r.rig_poses.size(); a++)
            for (size_t b = a + 1; b < r.rig_poses.size(); b++) {
                std::printf(
                    "%s{\"from\": %zu, \"to\": %zu, \"metres\": %s, \"degrees\": %s}",
                    first ? "" : ", ", a, b,
                    number(distance(centre_of(r.rig_poses[a]), centre_of(r.rig_poses[b]))).c_str(),
                    number(relative_angle(r.rig_poses[a], r.rig_poses[b]) * kDegree).c_str());
                first = false;
            }
        std::printf("]");
    }
    std::printf("\n}\n");
}

// ---- drawing -------------------------------------------------------------------------

const Colour kInk{30, 30, 30}, kGrey{150, 150, 150}, kLight{235, 235, 235};
const Colour kBlue{31, 119, 180}, kOrange{255, 127, 14}, kRed{214, 39, 40}, kGreen{44, 160, 44};
const double kTitle = 22, kText = 17, kSmall = 14;

// Maps a data rectangle into a panel's drawing area, one scale for both axes.
struct Frame {
    double x0, y0, scale; // panel position of data (dx0, dy0), pixels per data unit
    double dx0, dy0;
    bool flip_y = false; // data y grows upward
    double dy1 = 0;
    Point at(double x, double y) const
    {
        return {x0 + (x - dx0) * scale, flip_y ? y0 + (dy1 - y) * scale : y0 + (y - dy0) * scale};
    }
};

Frame fit(double px, double py, double pw, double ph, double dx0, double dy0, double dx1,
          double dy1, bool flip_y = false)
{
    const double scale = std::min(pw / std::max(dx1 - dx0, 1e-12), ph / std::max(dy1 - dy0, 1e-12));
    Frame f;
    f.scale = scale;
    f.x0 = px + (pw - (dx1 - dx0) * scale) / 2;
    f.y0 = py + (ph - (dy1 - dy0) * scale) / 2;
    f.dx0 = dx0;
    f.dy0 = dy0;
    f.dy1 = dy1;
    f.flip_y = flip_y;
    return f;
}

Polyline mapped(const Frame &f, const Polyline &p)
{
    Polyline out;
    for (const Point &q : p)
        out.push_back(f.at(q.x, q.y));
    return out;
}

// A round step near range / target: 1, 2 or 5 times a power of ten.
double nice_step(double range, double target)
{
    const double raw = range / target, power = std::pow(10, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 5.0, 10.0})
        if (m * power >= raw)
            return m * power;
    return 10 * power;
}

std::string fixed(double v, int decimals)
{
    if (std::fabs(v) < 0.5 * std::pow(10.0, -decimals))
        v = 0; // no "-0.0000"
    char s[64];
    std::snprintf(s, sizeof s, "%.*f", decimals, v);
    return s;
}

std::string general(double v)
{
    char s[64];
    std::snprintf(s, sizeof s, "%.6g", v);
    return s;
}

std::string percent(double share)
{
    return fixed(100 * share, 1) + "%";
}

// A panel: its box and title.
struct Box {
    double x, y, w, h;
};

void panel_title(Canvas &c, const Box &b, const std::string &title)
{
    c.text(b.x, b.y + kTitle, title, kTitle, kInk, Anchor::Start, true);
}

Box body(const Box &b)
{
    return {b.x, b.y + kTitle + 14, b.w, b.h - kTitle - 14};
}

void sensor_rect(Canvas &c, const Frame &f, const camproj_camera &cam, Colour colour, double width)
{
    const Point a = f.at(-0.5, -0.5), b = f.at(cam.image_width - 0.5, cam.image_height - 0.5);
    c.stroke_rect(a.x, a.y, b.x - a.x, b.y - a.y, colour, width);
}

void draw_field(Canvas &c, const Box &box, const Subject &s)
{
    const LensFigures &f = s.figures;
    const double w = s.camera.image_width, h = s.camera.image_height;
    panel_title(c, box, "Displacement: undistorted pixel to sensor (px)");
    const Box area = body(box);
    const double bar = 90;
    const Frame fr = fit(area.x, area.y, area.w - bar, area.h - 10, -0.5, -0.5, w - 0.5, h - 0.5);
    const double top = std::max(
        nice_step(std::max(f.field.max, 1e-6), 5) *
            std::ceil(std::max(f.field.max, 1e-6) / nice_step(std::max(f.field.max, 1e-6), 5)),
        1e-6);
    // The colour map, sampled at the picture's resolution.
    const Point p0 = fr.at(-0.5, -0.5), p1 = fr.at(w - 0.5, h - 0.5);
    const int iw = std::max(1, std::min(int(w), int(p1.x - p0.x))),
              ih = std::max(1, std::min(int(h), int(p1.y - p0.y)));
    cv::Mat picture(ih, iw, CV_8UC3);
    const auto &map = report::viridis();
    for (int y = 0; y < ih; y++)
        for (int x = 0; x < iw; x++) {
            Point d;
            Colour col = kLight;
            if (f.field.at((x + 0.5) * w / iw - 0.5, (y + 0.5) * h / ih - 0.5, &d))
                col = map[size_t(std::clamp(std::hypot(d.x, d.y) / top, 0.0, 1.0) * 255 + 0.5)];
            picture.at<cv::Vec3b>(y, x) = {col.b, col.g, col.r};
        }
    c.image(p0.x, p0.y, p1.x - p0.x, p1.y - p0.y, picture);
    // Arrows on a coarse grid, from the undistorted pixel towards where the lens puts it.
    const int columns = 12, rows = std::max(2, int(std::lround(columns * h / w)));
    const double spacing = (p1.x - p0.x) / columns;
    const double gain = f.field.max > 0 ? 0.9 * spacing / (f.field.max * fr.scale) : 1;
    for (int j = 0; j < rows; j++)
        for (int i = 0; i < columns; i++) {
            const double u = std::floor((i + 0.5) * w / columns),
                         v = std::floor((j + 0.5) * h / rows);
            Point d;
            if (!f.field.at(u, v, &d))
                continue;
            const Point a = fr.at(u, v);
            const Point b{a.x + d.x * gain * fr.scale, a.y + d.y * gain * fr.scale};
            c.fill_circle(a.x, a.y, 1.8, {255, 255, 255});
            c.arrow(a, b, {255, 255, 255}, 1.5, 7);
        }
    const Point mx = fr.at(f.field.max_at.x, f.field.max_at.y);
    c.fill_circle(mx.x, mx.y, 5, kRed);
    sensor_rect(c, fr, s.camera, kInk, 1);
    // The colour bar and its labels.
    const double bx = area.x + area.w - bar + 14, by = p0.y, bh = p1.y - p0.y;
    cv::Mat ramp(256, 1, CV_8UC3);
    for (int i = 0; i < 256; i++) {
        const Colour col = map[size_t(255 - i)];
        ramp.at<cv::Vec3b>(i, 0) = {col.b, col.g, col.r};
    }
    c.image(bx, by, 18, bh, ramp);
    c.stroke_rect(bx, by, 18, bh, kInk, 1);
    const double step = nice_step(top, 5);
    for (double t = 0; t <= top + 1e-9 * top; t += step) {
        const double y = by + bh * (1 - t / top);
        c.polyline({{bx + 18, y}, {bx + 24, y}}, kInk, 1);
        c.text(bx + 27, y + kSmall / 3, general(t), kSmall, kInk);
    }
    c.text(area.x, area.y + area.h,
           "max " + fixed(f.field.max, 2) + " px (red dot), mean " + fixed(f.field.mean, 2) +
               " px; arrows x" + fixed(gain, gain < 1 ? 3 : 1),
           kSmall, kInk);
}

void legend_line(Canvas &c, double x, double y, Colour colour, double dash,
                 const std::string &label)
{
    c.polyline({{x, y - 5}, {x + 30, y - 5}}, colour, 2.5, false, dash);
    c.text(x + 38, y, label, kSmall, kInk);
}

std::string undistorted_label(const inspect::UndistortedImage &img)
{
    if (!img.error.empty())
        return img.rule + " " + general(img.value) + ": none (" + img.error.substr(0, 60) + ")";
    return img.rule + " " + general(img.value) + ": keeps " + percent(img.kept_share) +
           " of the sensor, " + percent(img.filled_share) + " of it filled";
}

void draw_outlines(Canvas &c, const Box &box, const Subject &s)
{
    const LensFigures &f = s.figures;
    const double w = s.camera.image_width, h = s.camera.image_height;
    panel_title(c, box, "Undistorted images on the sensor, valid domain");
    const Box area = body(box);
    // The sensor and what lies near it (up to half a sensor beyond each side).
    double x0 = -0.5, y0 = -0.5, x1 = w - 0.5, y1 = h - 0.5;
    const inspect::UndistortedImage &tight = f.drawn(0), &full = f.drawn(1);
    for (const auto *lines : {&tight.outline, &full.outline})
        for (const Polyline &p : *lines)
            for (const Point &q : p) {
                x0 = std::min(x0, std::max(q.x, -0.5 - w / 2));
                x1 = std::max(x1, std::min(q.x, w * 1.5));
                y0 = std::min(y0, std::max(q.y, -0.5 - h / 2));
                y1 = std::max(y1, std::min(q.y, h * 1.5));
            }
    // The domain's edge only where it lies close to the sensor (a fifth of it beyond).
    for (const Polyline &p : f.domain_edge)
        for (const Point &q : p) {
            x0 = std::min(x0, std::max(q.x, -0.5 - w / 5));
            x1 = std::max(x1, std::min(q.x, w * 1.2));
            y0 = std::min(y0, std::max(q.y, -0.5 - h / 5));
            y1 = std::max(y1, std::min(q.y, h * 1.2));
        }
    const double legend = 3 * (kSmall + 8) + 8;
    const Frame fr = fit(area.x, area.y, area.w, area.h - legend, x0, y0, x1, y1);
    const Point a = fr.at(-0.5, -0.5), b = fr.at(w - 0.5, h - 0.5);
    c.fill_rect(a.x, a.y, b.x - a.x, b.y - a.y, {246, 246, 246});
    const Point q0 = fr.at(x0, y0), q1 = fr.at(x1, y1);
    c.clip_begin(q0.x, q0.y, q1.x - q0.x, q1.y - q0.y);
    for (const Polyline &p : full.outline)
        c.polyline(mapped(fr, p), kOrange, 2.5);
    for (const Polyline &p : tight.outline)
        c.polyline(mapped(fr, p), kBlue, 2.5);
    for (const Polyline &p : f.domain_edge)
        c.polyline(mapped(fr, p), kRed, 2, false, 8);
    c.clip_end();
    sensor_rect(c, fr, s.camera, kInk, 2);
    double y = area.y + area.h - legend + kSmall + 10;
    legend_line(c, area.x, y, kBlue, 0, undistorted_label(tight));
    y += kSmall + 8;
    legend_line(c, area.x, y, kOrange, 0, undistorted_label(full));
    y += kSmall + 8;
    bool edge_shown = false;
    for (const Polyline &p : f.domain_edge)
        for (const Point &q : p)
            edge_shown = edge_shown || (q.x >= x0 && q.x <= x1 && q.y >= y0 && q.y <= y1);
    const std::string edge = fixed(f.edge_angle * kDegree, 1) + " deg from the axis";
    const std::string domain = f.domain_edge.empty() ? "valid domain: no edge near the sensor"
                               : edge_shown          ? "valid domain's edge (" + edge + ")"
                                            : "valid domain's edge: " + edge + ", beyond this view";
    legend_line(c, area.x, y, edge_shown ? kRed : kGrey, 8, domain);
}

void draw_lines(Canvas &c, const Box &box, const Subject &s)
{
    const double w = s.camera.image_width, h = s.camera.image_height;
    panel_title(c, box, "Straight lines through the lens");
    const Box area = body(box);
    const Frame fr = fit(area.x, area.y, area.w, area.h - 10, -0.5, -0.5, w - 0.5, h - 0.5);
    const Point a = fr.at(-0.5, -0.5), b = fr.at(w - 0.5, h - 0.5);
    c.fill_rect(a.x, a.y, b.x - a.x, b.y - a.y, {250, 250, 250});
    c.clip_begin(a.x, a.y, b.x - a.x, b.y - a.y);
    for (const Polyline &p : s.figures.straight_lines)
        c.polyline(mapped(fr, p), kBlue, 1.5);
    c.clip_end();
    sensor_rect(c, fr, s.camera, kInk, 2);
}

// Text lines, wrapped to the panel's width.
void draw_text(Canvas &c, const Box &box, const std::string &title,
               const std::vector<std::string> &lines)
{
    panel_title(c, box, title);
    double y = box.y + kTitle + 14 + kText;
    for (const std::string &line : lines) {
        std::string rest = line;
        while (!rest.empty()) {
            size_t n = rest.size();
            while (n > 0 && Canvas::text_width(rest.substr(0, n), kText) > box.w) {
                const size_t space = rest.rfind(' ', n - 1);
                n = space == std::string::npos || space == 0 ? n - 1 : space;
            }
            c.text(box.x, y, rest.substr(0, n), kText, kInk);
            rest = rest.substr(n);
            while (!rest.empty() && rest[0] == ' ')
                rest.erase(0, 1);
            if (!rest.empty())
                rest = "    " + rest;
            y += kText + 7;
        }
    }
}

std::vector<std::string> legend_of(const Report &r, const Subject &s)
{
    const camproj_camera &c = s.camera;
    const LensFigures &f = s.figures;
    std::vector<std::string> lines;
    lines.push_back("file: " + std::filesystem::path(r.path).filename().string() +
                    (r.rig ? "  (rig of " + std::to_string(r.camera_count) + " cameras)" : ""));
    lines.push_back("image: " + std::to_string(c.image_width) + " x " +
                    std::to_string(c.image_height) + " px");
    lines.push_back("fx " + general(c.intrinsics.fx) + "  fy " + general(c.intrinsics.fy) +
                    "  cx " + general(c.intrinsics.cx) + "  cy " + general(c.intrinsics.cy) +
                    (c.intrinsics.skew != 0 ? "  skew " + general(c.intrinsics.skew) : ""));
    std::string coeffs = "lens: " + std::string(camproj_distortion_model_name(c.distortion.model));
    for (unsigned j = 0; j < c.distortion.count; j++)
        coeffs += (j ? ", " : "  ") + general(c.distortion.coeffs[j]);
    lines.push_back(coeffs);
    lines.push_back("displacement: max " + fixed(f.field.max, 2) + " px at (" +
                    general(f.field.max_at.x) + ", " + general(f.field.max_at.y) + "), mean " +
                    fixed(f.field.mean, 2) + " px");
    lines.push_back("field of view: " + fixed(f.fov.horizontal * kDegree, 1) + " x " +
                    fixed(f.fov.vertical * kDegree, 1) + " deg, diagonal " +
                    fixed(f.fov.diagonal * kDegree, 1) + " deg" +
                    (f.fov.clipped ? " (to the valid domain's edge)" : ""));
    lines.push_back(
        "valid domain: rays up to " + fixed(f.valid_angle * kDegree, 1) + " deg from the axis" +
        (f.edge_angle < f.valid_angle ? ", the lens's up to " + fixed(f.edge_angle * kDegree, 1)
                                      : std::string()));
    if (!r.views.poses.empty() || r.views.skipped) {
        std::string board = std::to_string(r.views.poses.size()) + " views";
        if (!r.views.names.empty() || r.views.skipped)
            board += " of " + std::filesystem::path(r.views.source).filename().string() +
                     (r.views.skipped
                          ? " (" + std::to_string(r.views.skipped) + " more of other cameras)"
                          : "");
        if (r.views.board_width && r.views.board_height)
            board += ", board " + std::to_string(r.views.board_width) + " x " +
                     std::to_string(r.views.board_height) + " inner corners";
        if (r.views.square > 0)
            board += ", squares " + general(r.views.square);
        lines.push_back(board);
    }
    return lines;
}

// Orthographic views of cameras (frustums) and the board: axis a across, axis b down
// (or up when `b_up`).
struct Glyph {
    camproj_extrinsics pose;
    camproj_intrinsics k;
    uint32_t w, h;
    std::string label;
};

double component(camproj_vec3 v, int axis)
{
    return axis == 0 ? v.x : axis == 1 ? v.y : v.z;
}

void draw_scene(Canvas &c, const Box &box, const std::string &title, const std::vector<Glyph> &cams,
                const std::vector<std::vector<camproj_vec3>> &board, int ax, int ay, bool up,
                const char *names, double frustum_depth, const std::string &unit)
{
    panel_title(c, box, title);
    const Box area = body(box);
    std::vector<std::vector<camproj_vec3>> shapes = board;
    std::vector<camproj_vec3> centres;
    std::vector<std::vector<camproj_vec3>> frustums;
    for (const Glyph &g : cams) {
        const camproj_vec3 o = centre_of(g.pose);
        centres.push_back(o);
        std::vector<camproj_vec3> corners;
        const double px[4][2] = {
            {-0.5, -0.5}, {g.w - 0.5, -0.5}, {g.w - 0.5, g.h - 0.5}, {-0.5, g.h - 0.5}};
        for (const auto &p : px) {
            const double y = (p[1] - g.k.cy) / g.k.fy, x = (p[0] - g.k.cx - g.k.skew * y) / g.k.fx;
            const camproj_vec3 d =
                to_world(g.pose, {x * frustum_depth, y * frustum_depth, frustum_depth});
            corners.push_back({o.x + d.x, o.y + d.y, o.z + d.z});
        }
        frustums.push_back(corners);
    }
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    auto grow = [&](camproj_vec3 p) {
        x0 = std::min(x0, component(p, ax));
        x1 = std::max(x1, component(p, ax));
        y0 = std::min(y0, component(p, ay));
        y1 = std::max(y1, component(p, ay));
    };
    for (const auto &s : shapes)
        for (const auto &p : s)
            grow(p);
    for (size_t i = 0; i < centres.size(); i++) {
        grow(centres[i]);
        for (const auto &p : frustums[i])
            grow(p);
    }
    const double pad = 0.08 * std::max({x1 - x0, y1 - y0, 1e-9});
    x0 -= pad;
    x1 += pad;
    y0 -= pad;
    y1 += pad;
    const double axes = 2 * kSmall + 14;
    const Frame fr = fit(area.x, area.y, area.w, area.h - axes, x0, y0, x1, y1, up);
    auto at = [&](camproj_vec3 p) { return fr.at(component(p, ax), component(p, ay)); };
    for (const auto &s : shapes) {
        Polyline p;
        for (const auto &q : s)
            p.push_back(at(q));
        c.polyline(p, kInk, 3, true);
    }
    for (size_t i = 0; i < centres.size(); i++) {
        const Point o = at(centres[i]);
        Polyline rim;
        for (const auto &q : frustums[i]) {
            rim.push_back(at(q));
            c.polyline({o, at(q)}, kBlue, 1.2);
        }
        c.polyline(rim, kBlue, 1.2, true);
        c.fill_circle(o.x, o.y, 4, kOrange);
        c.text(o.x + 6, o.y - 6, cams[i].label, kSmall, kInk);
    }
    // Axis names and a scale bar of a round length.
    const std::string across(1, names[0]), down(1, names[1]);
    const double ybase = area.y + area.h - kSmall;
    c.text(area.x, ybase, across + " to the right, " + down + (up ? " up" : " down"), kSmall, kInk);
    const double bar = nice_step(x1 - x0, 4);
    const double bx = area.x + area.w - bar * fr.scale - 10;
    c.polyline({{bx, ybase - 5}, {bx + bar * fr.scale, ybase - 5}}, kInk, 3);
    c.text(bx + bar * fr.scale / 2, ybase + kSmall + 2,
           general(bar) + (unit.empty() ? "" : " " + unit), kSmall, kInk, Anchor::Middle);
}

std::vector<std::vector<camproj_vec3>> board_of(const Views &v)
{
    if (v.board_width == 0 || v.board_height == 0 || !(v.square > 0))
        return {};
    // The inner corners' rectangle and the board's outer edge one square beyond them.
    const double w = (v.board_width - 1) * v.square, h = (v.board_height - 1) * v.square,
                 s = v.square;
    return {{{0, 0, 0}, {w, 0, 0}, {w, h, 0}, {0, h, 0}},
            {{-s, -s, 0}, {w + s, -s, 0}, {w + s, h + s, 0}, {-s, h + s, 0}}};
}

// Rows of panels two wide.
constexpr double kPanelWidth = 760, kMargin = 36, kGap = 40;

double panel_height(const camproj_camera &c)
{
    const double aspect = double(c.image_height) / double(c.image_width);
    return std::clamp((kPanelWidth - 90) * aspect, 300.0, 760.0) + kTitle + 14 + 3 * (kSmall + 8) +
           30;
}

void draw_report(const Report &r, const std::string &out)
{
    // The layout first: one block of two rows per camera, then the views or the rig.
    std::vector<double> block_heights;
    for (const Subject &s : r.subjects)
        block_heights.push_back(2 * panel_height(s.camera) + kGap);
    const bool views = !r.views.poses.empty();
    const bool layout = r.rig && r.subjects.size() > 1;
    const double scene_height = 560;
    double height = kMargin + 40 + 14;
    for (double h : block_heights)
        height += h + kGap;
    if (views || layout)
        height += scene_height + kGap;
    height += kMargin;
    const double width = 2 * kPanelWidth + kGap + 2 * kMargin;
    auto canvas = report::make_canvas(out, int(width), int(std::ceil(height)));
    Canvas &c = *canvas;
    c.text(kMargin, kMargin + 20,
           "camproj inspect: " + std::filesystem::path(r.path).filename().string(), 28, kInk,
           Anchor::Start, true);
    double y = kMargin + 40 + 24;
    for (size_t i = 0; i < r.subjects.size(); i++) {
        const Subject &s = r.subjects[i];
        const double ph = panel_height(s.camera);
        const double x0 = kMargin, x1 = kMargin + kPanelWidth + kGap;
        if (r.rig)
            c.text(x0, y, "camera " + std::to_string(s.index), 24, kBlue, Anchor::Start, true);
        const double top = y + (r.rig ? 16 : 0);
        draw_field(c, {x0, top, kPanelWidth, ph}, s);
        draw_outlines(c, {x1, top, kPanelWidth, ph}, s);
        draw_lines(c, {x0, top + ph + kGap, kPanelWidth, ph}, s);
        draw_text(c, {x1, top + ph + kGap, kPanelWidth, ph}, "Legend", legend_of(r, s));
        y += block_heights[i] + kGap;
    }
    const double x0 = kMargin, x1 = kMargin + kPanelWidth + kGap;
    if (views) {
        const Subject &s = r.subjects.front();
        std::vector<Glyph> cams;
        for (size_t v = 0; v < r.views.poses.size(); v++)
            cams.push_back({r.views.poses[v], s.camera.intrinsics, s.camera.image_width,
                            s.camera.image_height,
                            r.views.names.empty() ? std::to_string(v) : r.views.names[v]});
        const auto board = board_of(r.views);
        double extent = 0;
        for (const auto &e : r.views.poses)
            extent = std::max(extent, std::sqrt(e.t.x * e.t.x + e.t.y * e.t.y + e.t.z * e.t.z));
        const double depth = 0.15 * std::max(extent, 1e-9);
        const char *frame = r.views.names.empty() ? "the board's frame" : "the model's frame";
        draw_scene(c, {x0, y, kPanelWidth, scene_height},
                   std::string("Views from above (") + frame + ")", cams, board, 0, 2, true, "XZ",
                   depth, "");
        draw_scene(c, {x1, y, kPanelWidth, scene_height}, "Views from the side", cams, board, 2, 1,
                   false, "ZY", depth, "");
    } else if (layout) {
        std::vector<Glyph> cams;
        double baseline = 0;
        for (size_t i = 0; i < r.rig_poses.size(); i++)
            for (size_t j = i + 1; j < r.rig_poses.size(); j++)
                baseline = std::max(baseline,
                                    distance(centre_of(r.rig_poses[i]), centre_of(r.rig_poses[j])));
        for (const Subject &s : r.subjects)
            cams.push_back({r.rig_poses[s.index], s.camera.intrinsics, s.camera.image_width,
                            s.camera.image_height, "cam" + std::to_string(s.index)});
        draw_scene(c, {x0, y, kPanelWidth, scene_height}, "Rig from above (the rig's frame, m)",
                   cams, {}, 0, 2, true, "XZ", 0.3 * std::max(baseline, 0.01), "m");
        std::vector<std::string> lines;
        for (size_t i = 0; i < r.rig_poses.size(); i++)
            for (size_t j = i + 1; j < r.rig_poses.size(); j++)
                lines.push_back(
                    "cam" + std::to_string(i) + " - cam" + std::to_string(j) + ": " +
                    fixed(distance(centre_of(r.rig_poses[i]), centre_of(r.rig_poses[j])), 4) +
                    " m apart, turned " +
                    fixed(relative_angle(r.rig_poses[i], r.rig_poses[j]) * kDegree, 2) + " deg");
        for (size_t i = 0; i < r.rig_poses.size(); i++) {
            const camproj_vec3 o = centre_of(r.rig_poses[i]);
            lines.push_back("cam" + std::to_string(i) + " at (" + fixed(o.x, 4) + ", " +
                            fixed(o.y, 4) + ", " + fixed(o.z, 4) + ") m");
        }
        draw_text(c, {x1, y, kPanelWidth, scene_height}, "Baselines", lines);
    }
    c.save(out);
}

} // namespace

int cmd_inspect(int argc, char **argv)
{
    cli::Args args(argc, argv,
                   {{"--calib", true},
                    {"--camera", true},
                    {"--images", true},
                    {"-o", true},
                    {"--json", false}});
    if (args.help()) {
        std::fputs(kUsage, stdout);
        return cli::kExitOk;
    }
    if (!args.has("--calib"))
        throw cli::UsageError("--calib FILE is required (see --help)");
    if (!args.has("-o") && !args.has("--json"))
        throw cli::UsageError("give -o REPORT.png|REPORT.svg, --json or both (see --help)");
    const std::string out = args.get("-o");
    if (args.has("-o") && !report::is_report_path(out))
        throw cli::UsageError("-o " + out + ": expected a .png or .svg report");
    if (!args.positional().empty())
        throw cli::UsageError("unexpected argument \"" + args.positional().front() + "\"");
    const std::string calib = args.get("--calib");
    const std::string images = args.get("--images");
    if (args.has("--images") && cli::looks_like_rig(calib))
        throw cli::UsageError("--images: a rig's file has no images (COLMAP's images.txt goes "
                              "with its cameras.txt or an OpenCV calibration)");
    if (args.has("-o"))
        cli::refuse_overwriting_inputs(out, {{calib, "the calibration"}, {images, "the images"}});
    Report r = read_report(calib, args.get("--camera", "0"), images);
    cli::Context ctx = cli::make_context(CAMPROJ_BACKEND_CPU);
    for (Subject &s : r.subjects)
        s.figures = inspect::compute_lens_figures(ctx.get(), s.camera);
    if (args.has("-o")) {
        draw_report(r, out);
        // What the picture shows, in one line per camera (standard error: --json owns
        // standard output).
        for (const Subject &s : r.subjects) {
            const LensFigures &f = s.figures;
            const inspect::UndistortedImage &tight = f.drawn(0);
            std::fprintf(
                stderr,
                "camproj inspect: camera %zu (%s): max displacement %.2f px, field of view "
                "%.1f x %.1f deg (diagonal %.1f), %s\n",
                s.index, camproj_distortion_model_name(s.camera.distortion.model), f.field.max,
                f.fov.horizontal * kDegree, f.fov.vertical * kDegree, f.fov.diagonal * kDegree,
                tight.error.empty() ? (tight.rule + " " + general(tight.value) + " keeps " +
                                       percent(tight.kept_share) + " of the sensor")
                                          .c_str()
                                    : "no undistorted pinhole image");
        }
        std::fprintf(stderr, "camproj inspect: the report of %s in %s\n", calib.c_str(),
                     out.c_str());
    }
    if (args.has("--json"))
        print_json(r);
    return cli::kExitOk;
}
