// Checks of the camproj tool's outputs for the end-to-end tests (test_cli.sh), against
// OpenCV and against exact double-precision references. Each command prints what it
// measured and exits 0 when the bound holds, 1 when it does not, 2 on bad usage.
//
//   cli_check project CALIB VIEW CSV          CSV vs cv::projectPoints of the board
//   cli_check undistort CALIB SRC OUT         OUT vs exact bilinear and vs cv::undistort
//   cli_check filestorage FILE REFERENCE      cv::FileStorage reads FILE as REFERENCE
//   cli_check same-calibration A B [camera]   camproj reads A and B to the same camera (and,
//                                             without "camera", the same views and board)
//   cli_check view-pose CALIB N               prints view N's rvec and tvec as X,Y,Z X,Y,Z
//   cli_check to16 SRC OUT                    SRC as 16-bit grey (x 257)
//   cli_check make-points OUT N               N points in front of the camera (.csv/.ply)
//   cli_check same-csv A B TOL                two projection CSVs agree to TOL px
//   cli_check image PATH W H DEPTH CHANNELS   an image file of that size and type
//   cli_check pixel PATH X Y VALUE            a one-channel image has VALUE at (X, Y)
//   cli_check board-colors PLY SQUARE BW BH   a coloured plane cloud (camproj colorize) shows
//                                             the board: dark and bright squares alternate
//   cli_check chosen-views PLY N LEAST        a multi-view cloud's points came from LEAST of
//                                             its N views at least, each index valid
//   cli_check on-plane PLY TOL                every point of a cloud lies on z = 0 within TOL
//   cli_check raw IMAGE OUT                   an image's pixels, row-major, as they are
//                                             (for readers without TIFF: the Open3D test)
//   cli_check binary-ply IN OUT               an ascii PLY of double properties as binary
//                                             little-endian (the same header otherwise)
//   cli_check rig-of-views CALIB OUT V...     a rig file (camproj_rig_write, by OUT's
//                                             extension) whose cameras are the views V...
//                                             of CALIB, posed in the board's frame
#include <camproj/camproj.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "../tolerances.h"

namespace
{

struct Calib {
    cv::Mat K, D, views;
    int width = 0, height = 0, board_w = 0, board_h = 0;
    double square = 0;
};

Calib read_calib(const std::string &path)
{
    cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened()) {
        std::fprintf(stderr, "%s: cv::FileStorage cannot open it\n", path.c_str());
        std::exit(1);
    }
    Calib c;
    fs["camera_matrix"] >> c.K;
    fs["distortion_coefficients"] >> c.D;
    fs["extrinsic_parameters"] >> c.views;
    fs["image_width"] >> c.width;
    fs["image_height"] >> c.height;
    fs["board_width"] >> c.board_w;
    fs["board_height"] >> c.board_h;
    fs["square_size"] >> c.square;
    return c;
}

struct Row {
    double u, v, depth;
    std::string status;
};

std::vector<Row> read_csv(const std::string &path)
{
    std::ifstream in(path);
    std::string line;
    std::vector<Row> rows;
    if (!std::getline(in, line) || line != "u,v,depth,status") {
        std::fprintf(stderr, "%s: no \"u,v,depth,status\" header\n", path.c_str());
        std::exit(1);
    }
    while (std::getline(in, line)) {
        std::stringstream ss(line);
        std::string u, v, d, s;
        std::getline(ss, u, ',');
        std::getline(ss, v, ',');
        std::getline(ss, d, ',');
        std::getline(ss, s, ',');
        rows.push_back({std::strtod(u.c_str(), nullptr), std::strtod(v.c_str(), nullptr),
                        std::strtod(d.c_str(), nullptr), s});
    }
    return rows;
}

int project(const std::string &calib, int view, const std::string &csv)
{
    Calib c = read_calib(calib);
    std::vector<cv::Point3d> board;
    for (int i = 0; i < c.board_h; i++)
        for (int j = 0; j < c.board_w; j++)
            board.emplace_back(j * c.square, i * c.square, 0);
    cv::Mat r = c.views.row(view).colRange(0, 3).clone(),
            t = c.views.row(view).colRange(3, 6).clone();
    std::vector<cv::Point2d> uv;
    cv::projectPoints(board, r, t, c.K, c.D, uv);
    std::vector<Row> rows = read_csv(csv);
    if (rows.size() != uv.size()) {
        std::fprintf(stderr, "%s: %zu rows, expected %zu\n", csv.c_str(), rows.size(), uv.size());
        return 1;
    }
    double worst = 0;
    for (size_t i = 0; i < uv.size(); i++) {
        if (rows[i].status != "ok") {
            std::fprintf(stderr, "%s: row %zu has status %s\n", csv.c_str(), i,
                         rows[i].status.c_str());
            return 1;
        }
        worst = std::max(worst, std::hypot(rows[i].u - uv[i].x, rows[i].v - uv[i].y));
    }
    std::printf("view %d: %zu corners, max %.3g px from cv::projectPoints (bound %g)\n", view,
                uv.size(), worst, TOL_CLI_PROJECT_VS_OPENCV_PX);
    return worst <= TOL_CLI_PROJECT_VS_OPENCV_PX ? 0 : 1;
}

// Bilinear interpolation in double with camproj's constant border of 0: taps outside the
// image count as 0, and a position outside [-1, w] x [-1, h] gives 0.
double bilinear(const cv::Mat &src, int c, double x, double y)
{
    if (!(x > -1 && y > -1 && x < src.cols && y < src.rows))
        return 0;
    int x0 = int(std::floor(x)), y0 = int(std::floor(y));
    double fx = x - x0, fy = y - y0, sum = 0;
    for (int dy = 0; dy < 2; dy++)
        for (int dx = 0; dx < 2; dx++) {
            int xx = x0 + dx, yy = y0 + dy;
            double w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy);
            if (w != 0 && xx >= 0 && yy >= 0 && xx < src.cols && yy < src.rows)
                sum += w * src.ptr<uint8_t>(yy)[xx * src.channels() + c];
        }
    return sum;
}

int undistort(const std::string &calib, const std::string &src_path, const std::string &out_path)
{
    Calib c = read_calib(calib);
    cv::Mat src = cv::imread(src_path, cv::IMREAD_UNCHANGED),
            out = cv::imread(out_path, cv::IMREAD_UNCHANGED);
    if (src.empty() || out.empty() || src.size() != out.size() || src.type() != out.type() ||
        src.depth() != CV_8U) {
        std::fprintf(stderr, "%s / %s: missing, or not two 8-bit images of one size and type\n",
                     src_path.c_str(), out_path.c_str());
        return 1;
    }
    // Source positions in double through OpenCV's model: ideal pixel -> ray -> distorted.
    cv::Matx33d K(c.K), Ki = K.inv();
    std::vector<cv::Point3d> rays;
    for (int y = 0; y < src.rows; y++)
        for (int x = 0; x < src.cols; x++) {
            cv::Vec3d r = Ki * cv::Vec3d(x, y, 1);
            rays.emplace_back(r[0] / r[2], r[1] / r[2], 1);
        }
    std::vector<cv::Point2d> at;
    cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), c.K, c.D, at);
    cv::Mat cv_out;
    cv::undistort(src, cv_out, c.K, c.D);
    int cn = src.channels();
    double worst_exact = 0, worst_cv = 0, worst_cv_where_cv_exact = 0, cv_vs_exact = 0;
    size_t n = 0, over_bound = 0;
    for (int y = 0; y < src.rows; y++)
        for (int x = 0; x < src.cols; x++) {
            const cv::Point2d &p = at[size_t(y) * size_t(src.cols) + size_t(x)];
            for (int ch = 0; ch < cn; ch++, n++) {
                double mine = out.ptr<uint8_t>(y)[x * cn + ch];
                double exact = bilinear(src, ch, p.x, p.y);
                double theirs = cv_out.ptr<uint8_t>(y)[x * cn + ch];
                double d_cv = std::fabs(mine - theirs);
                worst_exact = std::max(worst_exact, std::fabs(mine - exact));
                worst_cv = std::max(worst_cv, d_cv);
                cv_vs_exact = std::max(cv_vs_exact, std::fabs(theirs - exact));
                over_bound += d_cv > TOL_CLI_UNDISTORT_VS_OPENCV_LEVELS;
                // Where OpenCV's 1/32-pixel weights cost it more than a level, the
                // difference is OpenCV's error, which the exact comparison above bounds.
                if (std::fabs(theirs - exact) <= 1.0)
                    worst_cv_where_cv_exact = std::max(worst_cv_where_cv_exact, d_cv);
            }
        }
    std::printf(
        "%s: %zu values; camproj vs exact double bilinear: max %.3f levels (bound %g); vs "
        "cv::undistort: max %.0f where cv::undistort is within 1 level of exact (bound %g), max "
        "%.0f overall with %zu values over %g (cv::undistort itself is up to %.2f levels from "
        "exact; bound %g)\n",
        out_path.c_str(), n, worst_exact, TOL_CLI_UNDISTORT_VS_EXACT_LEVELS,
        worst_cv_where_cv_exact, TOL_CLI_UNDISTORT_VS_OPENCV_LEVELS, worst_cv, over_bound,
        TOL_CLI_UNDISTORT_VS_OPENCV_LEVELS, cv_vs_exact, TOL_CLI_UNDISTORT_VS_OPENCV_ANY_LEVELS);
    return worst_exact <= TOL_CLI_UNDISTORT_VS_EXACT_LEVELS &&
                   worst_cv_where_cv_exact <= TOL_CLI_UNDISTORT_VS_OPENCV_LEVELS &&
                   worst_cv <= TOL_CLI_UNDISTORT_VS_OPENCV_ANY_LEVELS
               ? 0
               : 1;
}

int filestorage(const std::string &path, const std::string &reference)
{
    Calib a = read_calib(path), b = read_calib(reference);
    auto same = [](const cv::Mat &x, const cv::Mat &y) {
        cv::Mat xd, yd;
        x.reshape(1, 1).convertTo(xd, CV_64F);
        y.reshape(1, 1).convertTo(yd, CV_64F);
        return xd.size() == yd.size() && (xd.empty() || cv::norm(xd, yd, cv::NORM_INF) == 0);
    };
    bool ok = same(a.K, b.K) && same(a.D, b.D) && same(a.views, b.views) && a.width == b.width &&
              a.height == b.height && a.board_w == b.board_w && a.board_h == b.board_h &&
              a.square == b.square;
    std::printf("%s: cv::FileStorage reads %s the values of %s\n", path.c_str(),
                ok ? "exactly" : "NOT", reference.c_str());
    return ok ? 0 : 1;
}

int same_calibration(const std::string &a_path, const std::string &b_path, bool colmap)
{
    camproj_calibration a = camproj_calibration_empty(), b = camproj_calibration_empty();
    if (camproj_calibration_read(a_path.c_str(), CAMPROJ_CALIBRATION_AUTO, &a) != CAMPROJ_OK ||
        camproj_calibration_read(b_path.c_str(), CAMPROJ_CALIBRATION_AUTO, &b) != CAMPROJ_OK) {
        std::fprintf(stderr, "%s\n", camproj_last_error_message());
        return 1;
    }
    bool ok = a.intrinsics.fx == b.intrinsics.fx && a.intrinsics.fy == b.intrinsics.fy &&
              a.intrinsics.cx == b.intrinsics.cx && a.intrinsics.cy == b.intrinsics.cy &&
              a.intrinsics.skew == b.intrinsics.skew && a.image_width == b.image_width &&
              a.image_height == b.image_height;
    for (unsigned i = 0; i < CAMPROJ_MAX_DISTORTION_COEFFS; i++) {
        double x = i < a.distortion.count ? a.distortion.coeffs[i] : 0;
        double y = i < b.distortion.count ? b.distortion.coeffs[i] : 0;
        ok = ok && x == y;
    }
    if (!colmap) {
        ok = ok && a.view_count == b.view_count && a.board_width == b.board_width &&
             a.square_size == b.square_size;
        for (size_t i = 0; ok && i < a.view_count; i++)
            ok = a.views[i].rvec.x == b.views[i].rvec.x && a.views[i].tvec.z == b.views[i].tvec.z;
    }
    std::printf("%s and %s: %s\n", a_path.c_str(), b_path.c_str(),
                ok ? "the same camera, bit for bit" : "DIFFERENT");
    camproj_calibration_clear(&a);
    camproj_calibration_clear(&b);
    return ok ? 0 : 1;
}

int binary_ply(const std::string &in_path, const std::string &out_path)
{
    std::ifstream in(in_path);
    std::FILE *out = std::fopen(out_path.c_str(), "wb");
    if (!in || !out)
        return 1;
    std::string line;
    size_t properties = 0;
    while (std::getline(in, line) && line != "end_header") {
        if (line.rfind("format ", 0) == 0)
            line = "format binary_little_endian 1.0";
        if (line.rfind("property double ", 0) == 0)
            properties++;
        else if (line.rfind("property ", 0) == 0)
            return 1; // only doubles
        std::fprintf(out, "%s\n", line.c_str());
    }
    std::fprintf(out, "end_header\n");
    double v;
    size_t values = 0;
    while (in >> v) {
        std::fwrite(&v, sizeof v, 1, out); // the machine is little-endian (x86-64, aarch64)
        values++;
    }
    return std::fclose(out) == 0 && properties > 0 && values % properties == 0 ? 0 : 1;
}

int rig_of_views(const std::string &calib, const std::string &out,
                 const std::vector<size_t> &views)
{
    camproj_calibration cal = camproj_calibration_empty();
    if (camproj_calibration_read(calib.c_str(), CAMPROJ_CALIBRATION_AUTO, &cal) != CAMPROJ_OK) {
        std::fprintf(stderr, "%s\n", camproj_last_error_message());
        return 1;
    }
    camproj_rig rig = {};
    camproj_status s = CAMPROJ_OK;
    for (size_t k = 0; k < views.size() && s == CAMPROJ_OK && k < CAMPROJ_RIG_MAX_CAMERAS; k++) {
        camproj_camera camera;
        s = camproj_calibration_get_camera(&cal, views[k], &camera);
        camproj_rig_camera &c = rig.cameras[rig.camera_count++];
        c.intrinsics = camera.intrinsics;
        c.distortion = camera.distortion;
        c.image_width = camera.image_width, c.image_height = camera.image_height;
        c.from_rig = camera.extrinsics; // the board's frame is the rig's
    }
    if (s == CAMPROJ_OK)
        s = camproj_rig_write(&rig, out.c_str(), CAMPROJ_RIG_AUTO);
    camproj_calibration_clear(&cal);
    if (s != CAMPROJ_OK)
        std::fprintf(stderr, "%s\n", camproj_last_error_message());
    return s == CAMPROJ_OK ? 0 : 1;
}

int view_pose(const std::string &calib, int view)
{
    Calib c = read_calib(calib);
    const double *v = c.views.ptr<double>(view);
    std::printf("%.17g,%.17g,%.17g %.17g,%.17g,%.17g\n", v[0], v[1], v[2], v[3], v[4], v[5]);
    return 0;
}

int to16(const std::string &src, const std::string &out)
{
    cv::Mat m = cv::imread(src, cv::IMREAD_GRAYSCALE), w;
    m.convertTo(w, CV_16U, 257.0);
    return !m.empty() && cv::imwrite(out, w) ? 0 : 1;
}

int make_points(const std::string &path, size_t n)
{
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> lateral(-0.6, 0.6), depth(-0.2, 3.0);
    bool ply = path.size() > 4 && path.compare(path.size() - 4, 4, ".ply") == 0;
    std::FILE *f = std::fopen(path.c_str(), "wb");
    if (!f)
        return 1;
    if (ply)
        std::fprintf(f,
                     "ply\nformat binary_little_endian 1.0\nelement vertex %zu\nproperty float x\n"
                     "property float y\nproperty float z\nproperty uchar intensity\nend_header\n",
                     n);
    else
        std::fprintf(f, "x,y,z\n");
    for (size_t i = 0; i < n; i++) {
        double z = depth(rng), x = lateral(rng) * std::fabs(z), y = lateral(rng) * std::fabs(z);
        if (ply) {
            float v[3] = {float(x), float(y), float(z)};
            unsigned char intensity = 7;
            std::fwrite(v, sizeof v, 1, f);
            std::fwrite(&intensity, 1, 1, f);
        } else {
            std::fprintf(f, "%.9g,%.9g,%.9g\n", x, y, z);
        }
    }
    return std::fclose(f) == 0 ? 0 : 1;
}

int same_csv(const std::string &a_path, const std::string &b_path, double tol)
{
    std::vector<Row> a = read_csv(a_path), b = read_csv(b_path);
    if (a.size() != b.size()) {
        std::fprintf(stderr, "%zu rows against %zu\n", a.size(), b.size());
        return 1;
    }
    double worst = 0;
    size_t statuses = 0;
    for (size_t i = 0; i < a.size(); i++) {
        if (a[i].status != b[i].status) {
            statuses++;
            continue;
        }
        if (!std::isnan(a[i].u) || !std::isnan(b[i].u))
            worst = std::max(worst, std::hypot(a[i].u - b[i].u, a[i].v - b[i].v));
    }
    std::printf("%s vs %s: %zu rows, max %.3g px (bound %g), %zu statuses differ\n", a_path.c_str(),
                b_path.c_str(), a.size(), worst, tol, statuses);
    return worst <= tol && statuses == 0 && !std::isnan(worst) ? 0 : 1;
}

int image(const std::string &path, int w, int h, int depth, int channels)
{
    cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
    bool ok =
        !m.empty() && m.cols == w && m.rows == h && m.depth() == depth && m.channels() == channels;
    double lo = 0, hi = 0;
    if (!m.empty())
        cv::minMaxLoc(m.reshape(1), &lo, &hi);
    std::printf("%s: %dx%d, depth %d, %d channels, values %g..%g: %s\n", path.c_str(), m.cols,
                m.rows, m.depth(), m.channels(), lo, hi, ok ? "as expected" : "NOT as expected");
    return ok && hi > 0 ? 0 : 1;
}

int pixel(const std::string &path, int x, int y, double expected)
{
    cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (m.empty() || m.channels() != 1 || x < 0 || y < 0 || x >= m.cols || y >= m.rows)
        return 1;
    cv::Mat d;
    m.convertTo(d, CV_64F);
    double v = d.at<double>(y, x);
    std::printf("%s(%d, %d) = %g (expected %g)\n", path.c_str(), x, y, v, expected);
    return v == expected ? 0 : 1;
}

// The vertices of a binary PLY as `camproj colorize` and `camproj cloud` write it: double
// x, y, z, then uchar properties (red, green, blue, ...), named in `names`, then uint
// properties (view, view_count), named in `uint_names`.
struct PlyCloud {
    std::vector<std::string> names, uint_names;
    std::vector<double> xyz;
    std::vector<unsigned char> bytes; // names.size() per vertex
    std::vector<uint32_t> uints;      // uint_names.size() per vertex
};

bool read_ply(const std::string &path, PlyCloud &cloud)
{
    std::ifstream in(path, std::ios::binary);
    std::string line;
    size_t n = 0;
    while (std::getline(in, line) && line != "end_header") {
        std::istringstream words(line);
        std::string a, b, c;
        words >> a >> b >> c;
        if (a == "element" && b == "vertex")
            n = std::strtoull(c.c_str(), nullptr, 10);
        if (a == "property" && b == "uchar")
            cloud.names.push_back(c);
        if (a == "property" && b == "uint")
            cloud.uint_names.push_back(c);
    }
    const size_t extra = cloud.names.size(), wide = cloud.uint_names.size();
    std::vector<unsigned char> record(24 + extra + 4 * wide);
    for (size_t i = 0; i < n; i++) {
        if (!in.read(reinterpret_cast<char *>(record.data()), std::streamsize(record.size())))
            return false;
        double v[3];
        std::memcpy(v, record.data(), 24);
        cloud.xyz.insert(cloud.xyz.end(), v, v + 3);
        cloud.bytes.insert(cloud.bytes.end(), record.begin() + 24, record.begin() + 24 + extra);
        for (size_t k = 0; k < wide; k++) {
            uint32_t u; // little endian, as the host
            std::memcpy(&u, record.data() + 24 + extra + 4 * k, 4);
            cloud.uints.push_back(u);
        }
    }
    return line == "end_header";
}

int board_colors(const std::string &path, double square, int bw, int bh)
{
    PlyCloud c;
    if (!read_ply(path, c) || c.names.size() < 4 || c.names[0] != "red" || c.names[3] != "visible")
        return 1;
    const size_t k = c.names.size(), n = c.xyz.size() / 3;
    // Per parity of (column + row) of the squares between the inner corners (whose four
    // corners calibration measured: the outer ring's outer edges it never saw), well inside
    // the squares.
    double sum[2] = {0, 0};
    std::vector<double> grays[2];
    for (size_t i = 0; i < n; i++) {
        double x = c.xyz[3 * i] / square, y = c.xyz[3 * i + 1] / square;
        if (!c.bytes[k * i + 3] || x < 0 || x > bw - 1 || y < 0 || y > bh - 1)
            continue;
        double fx = x - std::floor(x), fy = y - std::floor(y);
        if (fx < 0.25 || fx > 0.75 || fy < 0.25 || fy > 0.75)
            continue;
        int parity = int(std::floor(x) + std::floor(y)) & 1;
        double gray = (c.bytes[k * i] + c.bytes[k * i + 1] + c.bytes[k * i + 2]) / 3.0;
        sum[parity] += gray;
        grays[parity].push_back(gray);
    }
    if (grays[0].empty() || grays[1].empty())
        return 1;
    double mean[2] = {sum[0] / double(grays[0].size()), sum[1] / double(grays[1].size())};
    int dark = mean[0] < mean[1] ? 0 : 1;
    double threshold = 0.5 * (mean[0] + mean[1]);
    size_t wrong = 0;
    for (double g : grays[dark])
        wrong += g > threshold;
    for (double g : grays[1 - dark])
        wrong += g < threshold;
    double fraction = double(wrong) / double(grays[0].size() + grays[1].size());
    std::printf("%s: %zu + %zu points inside squares: dark squares %.1f, bright %.1f, %.3f%% on the "
                "wrong side of %.1f\n",
                path.c_str(), grays[dark].size(), grays[1 - dark].size(), mean[dark],
                mean[1 - dark], 100 * fraction, threshold);
    return mean[1 - dark] - mean[dark] > 150 && fraction < 0.002 ? 0 : 1;
}

// The coloured points of a multi-view cloud came from at least `least` different views, each
// a valid index below `views`, and every coloured point was seen by one view at least.
int chosen_views(const std::string &path, unsigned views, unsigned least)
{
    PlyCloud c;
    if (!read_ply(path, c) || c.names.size() < 4 || c.names[3] != "visible" ||
        c.uint_names.size() != 2 || c.uint_names[0] != "view" || c.uint_names[1] != "view_count")
        return 1;
    const size_t k = c.names.size(), n = c.xyz.size() / 3;
    std::vector<size_t> per_view(views, 0);
    size_t wrong = 0;
    for (size_t i = 0; i < n; i++) {
        const uint32_t view = c.uints[2 * i], seen = c.uints[2 * i + 1];
        if (!c.bytes[k * i + 3]) {
            wrong += view != UINT32_MAX;
            continue;
        }
        if (view >= views || seen == 0)
            wrong++;
        else
            per_view[view]++;
    }
    unsigned used = 0;
    for (size_t v : per_view)
        used += v > 0;
    std::printf("%s: coloured points from %u of %u views, %zu inconsistent\n", path.c_str(), used,
                views, wrong);
    return used >= least && wrong == 0 ? 0 : 1;
}

int on_plane(const std::string &path, double tol)
{
    PlyCloud c;
    if (!read_ply(path, c) || c.xyz.empty())
        return 1;
    double worst = 0;
    for (size_t i = 2; i < c.xyz.size(); i += 3)
        worst = std::max(worst, std::fabs(c.xyz[i]));
    std::printf("%s: %zu points, largest |z| %.3g (bound %g)\n", path.c_str(), c.xyz.size() / 3,
                worst, tol);
    return worst <= tol ? 0 : 1;
}

int raw(const std::string &path, const std::string &out)
{
    cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (m.empty())
        return 1;
    std::ofstream f(out, std::ios::binary);
    for (int y = 0; y < m.rows; y++)
        f.write(reinterpret_cast<const char *>(m.ptr(y)), std::streamsize(m.cols * m.elemSize()));
    std::printf("%s: %dx%d, %zu bytes a pixel, to %s\n", path.c_str(), m.cols, m.rows,
                m.elemSize(), out.c_str());
    return f.good() ? 0 : 1;
}

} // namespace

int main(int argc, char **argv)
{
    std::string cmd = argc > 1 ? argv[1] : "";
    if (cmd == "project" && argc == 5)
        return project(argv[2], std::atoi(argv[3]), argv[4]);
    if (cmd == "undistort" && argc == 5)
        return undistort(argv[2], argv[3], argv[4]);
    if (cmd == "filestorage" && argc == 4)
        return filestorage(argv[2], argv[3]);
    if (cmd == "same-calibration" && (argc == 4 || argc == 5))
        return same_calibration(argv[2], argv[3], argc == 5);
    if (cmd == "view-pose" && argc == 4)
        return view_pose(argv[2], std::atoi(argv[3]));
    if (cmd == "to16" && argc == 4)
        return to16(argv[2], argv[3]);
    if (cmd == "make-points" && argc == 4)
        return make_points(argv[2], std::strtoull(argv[3], nullptr, 10));
    if (cmd == "same-csv" && argc == 5)
        return same_csv(argv[2], argv[3], std::atof(argv[4]));
    if (cmd == "pixel" && argc == 6)
        return pixel(argv[2], std::atoi(argv[3]), std::atoi(argv[4]), std::atof(argv[5]));
    if (cmd == "image" && argc == 7)
        return image(argv[2], std::atoi(argv[3]), std::atoi(argv[4]), std::atoi(argv[5]),
                     std::atoi(argv[6]));
    if (cmd == "board-colors" && argc == 6)
        return board_colors(argv[2], std::atof(argv[3]), std::atoi(argv[4]), std::atoi(argv[5]));
    if (cmd == "chosen-views" && argc == 5)
        return chosen_views(argv[2], unsigned(std::atoi(argv[3])), unsigned(std::atoi(argv[4])));
    if (cmd == "raw" && argc == 4)
        return raw(argv[2], argv[3]);
    if (cmd == "binary-ply" && argc == 4)
        return binary_ply(argv[2], argv[3]);
    if (cmd == "rig-of-views" && argc >= 5) {
        std::vector<size_t> views;
        for (int k = 4; k < argc; k++)
            views.push_back(size_t(std::atoi(argv[k])));
        return rig_of_views(argv[2], argv[3], views);
    }
    if (cmd == "on-plane" && argc == 4)
        return on_plane(argv[2], std::atof(argv[3]));
    std::fprintf(stderr, "usage: see the top of tests/cli/cli_check.cpp\n");
    return 2;
}
