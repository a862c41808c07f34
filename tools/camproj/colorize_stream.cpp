// camproj colorize --stream (colorize_stream.h): two passes over a binary PLY file, a part
// of the cloud at a time, with one accumulator a part.
#include "colorize_stream.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>

#include "cli.h"
#include "image_io.h"
#include "mat_view.h"
#include "points_io.h"

namespace
{

// A PLY header longer than this is refused (the layout is read from the file's start).
constexpr size_t kMaxHeader = size_t(1) << 20;

struct FileCloser {
    void operator()(std::FILE *f) const
    {
        std::fclose(f);
    }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

struct AccumulatorDeleter {
    void operator()(camproj_color_accumulator *a) const
    {
        camproj_color_accumulator_destroy(a);
    }
};
using Accumulator = std::unique_ptr<camproj_color_accumulator, AccumulatorDeleter>;

// The PLY file, opened, with its vertices' layout.
struct PlySource {
    File file;
    std::string path;
    points_io::PlyVertexLayout layout;
};

PlySource open_ply(const std::string &path)
{
    PlySource src;
    src.path = path;
    src.file.reset(std::fopen(path.c_str(), "rb"));
    if (!src.file)
        throw cli::Failure(path + ": cannot open: " + std::strerror(errno));
    std::vector<char> head(kMaxHeader);
    const size_t got = std::fread(head.data(), 1, head.size(), src.file.get());
    std::string error;
    if (!points_io::ply_vertex_layout(head.data(), got, path, src.layout, error))
        throw cli::Failure(error +
                           (got == head.size() ? " (or its header is longer than 1 MiB)" : ""));
    return src;
}

// Points [first, first + count) into `xyz` (and their normals into `normals` if given).
void read_part(const PlySource &src, size_t first, size_t count, std::vector<unsigned char> &bytes,
               std::vector<double> &xyz, std::vector<double> *normals)
{
    const points_io::PlyVertexLayout &l = src.layout;
    bytes.resize(count * l.stride);
    const off_t at = off_t(l.offset + first * l.stride);
    if (fseeko(src.file.get(), at, SEEK_SET) != 0 ||
        std::fread(bytes.data(), 1, bytes.size(), src.file.get()) != bytes.size())
        throw cli::Failure(src.path + ": the file ends (or cannot be read) before its " +
                           std::to_string(l.count) + " vertices");
    xyz.resize(3 * count);
    points_io::ply_load_vertices(l, bytes.data(), count, false, xyz.data());
    if (normals) {
        normals->resize(3 * count);
        points_io::ply_load_vertices(l, bytes.data(), count, true, normals->data());
    }
}

// The box of the finite points, or false when there are none.
bool finite_box(const std::vector<double> &xyz, camproj_vec3 &lo, camproj_vec3 &hi)
{
    double l[3] = {INFINITY, INFINITY, INFINITY}, h[3] = {-INFINITY, -INFINITY, -INFINITY};
    bool any = false;
    for (size_t i = 0; i < xyz.size(); i += 3) {
        if (!(std::isfinite(xyz[i]) && std::isfinite(xyz[i + 1]) && std::isfinite(xyz[i + 2])))
            continue;
        any = true;
        for (int c = 0; c < 3; c++)
            l[c] = std::min(l[c], xyz[i + size_t(c)]), h[c] = std::max(h[c], xyz[i + size_t(c)]);
    }
    lo = {l[0], l[1], l[2]}, hi = {h[0], h[1], h[2]};
    return any;
}

void show(const char *pass, size_t part, size_t parts, const std::string &what)
{
    constexpr size_t kBar = 24;
    const size_t filled = parts ? part * kBar / parts : kBar;
    std::fprintf(stderr, "\rcamproj colorize: %s [%s%s] part %zu of %zu%s\033[K", pass,
                 std::string(filled, '#').c_str(), std::string(kBar - filled, '.').c_str(),
                 part + 1, parts, what.c_str());
}

} // namespace

points_io::Cloud coloured_cloud(const camproj_color_accumulator *acc, std::vector<double> xyz,
                                camproj_point_counts &counts,
                                camproj_color_accumulator_stats &stats)
{
    const size_t n = xyz.size() / 3;
    std::vector<unsigned char> bgr(3 * n), status(n), visible(n);
    std::vector<uint32_t> chosen(n), seen(n);
    camproj_color_accumulator_outputs out = {};
    out.values = bgr.data(), out.count = n, out.stride = 3;
    out.views = chosen.data(), out.view_counts = seen.data();
    out.status = camproj_output_packed(status.data(), n, 1, CAMPROJ_SCALAR_UINT8);
    cli::check(camproj_color_accumulator_get_result(acc, &out, &counts), "the result");
    cli::check(camproj_color_accumulator_get_stats(acc, &stats), "the statistics");
    points_io::Cloud cloud;
    cloud.xyz = std::move(xyz);
    cloud.rgb.resize(3 * n);
    for (size_t i = 0; i < n; i++) {
        cloud.rgb[3 * i] = bgr[3 * i + 2]; // OpenCV decodes to BGR
        cloud.rgb[3 * i + 1] = bgr[3 * i + 1];
        cloud.rgb[3 * i + 2] = bgr[3 * i];
        visible[i] = status[i] == CAMPROJ_POINT_OK;
    }
    cloud.extras = {{"visible", std::move(visible)}, {"status", std::move(status)}};
    cloud.uint_extras = {{"view", std::move(chosen)}, {"view_count", std::move(seen)}};
    return cloud;
}

StreamTotals colorize_stream(camproj_context *ctx, const std::string &points_path,
                             const std::string &out_path, std::vector<PosedPhoto> &views,
                             const camproj_color_accumulator_options &options, size_t part_points,
                             const std::string &comment, bool progress)
{
    PlySource src = open_ply(points_path);
    const bool frontal = options.choice == CAMPROJ_CHOICE_FRONTAL;
    if (frontal && !src.layout.has_normals)
        throw cli::Failure(points_path +
                           ": the vertices have no nx, ny, nz (--choose frontal takes each "
                           "point's normal)");
    const size_t n = src.layout.count, parts = n / part_points + (n % part_points != 0);
    const bool occlusion = !options.no_occlusion;
    // Each view's image size, from its photograph where the calibration has none.
    for (PosedPhoto &view : views)
        if (!view.camera.image_width) {
            const cv::Mat photo = image_io::read(view.path, cv::IMREAD_COLOR);
            view.camera.image_width = uint32_t(photo.cols);
            view.camera.image_height = uint32_t(photo.rows);
        }
    const double margin = double(options.visibility.depth.splat_radius) + 2.0;
    std::vector<unsigned char> bytes;
    std::vector<double> xyz, normals;
    auto make = [&](size_t k) {
        const size_t first = k * part_points, count = std::min(part_points, n - first);
        read_part(src, first, count, bytes, xyz, frontal ? &normals : nullptr);
        camproj_color_accumulator_options o = options;
        if (frontal)
            o.normals = camproj_input_packed(normals.data(), count, 3, CAMPROJ_SCALAR_FLOAT64);
        camproj_input_view in = camproj_input_packed(xyz.data(), count, 3, CAMPROJ_SCALAR_FLOAT64);
        camproj_color_accumulator *acc = nullptr;
        cli::check(camproj_color_accumulator_create(ctx, &in, CAMPROJ_PIXEL_U8, 3, &o, &acc),
                   "the accumulator of points " + std::to_string(first) + " to " +
                       std::to_string(first + count - 1));
        return Accumulator(acc);
    };

    // Pass 1: which views each part meets, and (occlusion-aware) every view's depth image
    // of the whole cloud.
    std::vector<std::vector<float>> depths(occlusion ? views.size() : 0);
    for (size_t v = 0; v < depths.size(); v++)
        depths[v].assign(size_t(views[v].camera.image_width) * views[v].camera.image_height, NAN);
    std::vector<std::vector<bool>> meets(parts, std::vector<bool>(views.size(), false));
    for (size_t k = 0; k < parts; k++) {
        if (progress)
            show(occlusion ? "depth " : "views ", k, parts, "");
        // Only the occlusion test renders: without it the part's box decides alone.
        Accumulator acc;
        if (occlusion)
            acc = make(k);
        else
            read_part(src, k * part_points, std::min(part_points, n - k * part_points), bytes, xyz,
                      nullptr);
        camproj_vec3 lo, hi;
        const bool any = finite_box(xyz, lo, hi);
        for (size_t v = 0; v < views.size() && any; v++) {
            const camproj_camera &cam = views[v].camera;
            bool met = false;
            if (occlusion) {
                camproj_image_view depth = {depths[v].data(),
                                            cam.image_width,
                                            cam.image_height,
                                            size_t(cam.image_width) * sizeof(float),
                                            1,
                                            CAMPROJ_PIXEL_F32};
                cli::check(camproj_color_accumulator_render_depth(acc.get(), &cam, &depth, &met),
                           "the depth image of view " + std::to_string(v));
            } else {
                cli::check(camproj_camera_may_see_box(&cam, lo, hi, margin, &met),
                           "view " + std::to_string(v));
            }
            meets[k][v] = met;
        }
    }

    // Pass 2: each part coloured by the views it meets, and written.
    points_io::Cloud layout;
    layout.rgb.resize(1);
    layout.extras = {{"visible", {}}, {"status", {}}};
    layout.uint_extras = {{"view", {}}, {"view_count", {}}};
    layout.comment = comment;
    points_io::CloudWriter writer;
    std::string error;
    if (!writer.open(out_path, n, layout, error))
        throw cli::Failure(error);
    std::map<size_t, cv::Mat> photos; // those the part before needed
    StreamTotals totals;
    totals.points = n;
    for (size_t k = 0; k < parts; k++) {
        Accumulator acc = make(k);
        std::map<size_t, cv::Mat> needed;
        for (size_t v = 0; v < views.size(); v++) {
            if (!meets[k][v])
                continue;
            if (progress)
                show("colour", k, parts,
                     ", view " + std::to_string(v + 1) + " of " + std::to_string(views.size()));
            auto held = photos.find(v);
            cv::Mat photo = held != photos.end() ? held->second
                                                 : image_io::read(views[v].path, cv::IMREAD_COLOR);
            needed[v] = photo;
            const camproj_camera &cam = views[v].camera;
            if (uint32_t(photo.cols) != cam.image_width || uint32_t(photo.rows) != cam.image_height)
                throw cli::Failure(
                    views[v].path + ": the photograph is " + std::to_string(photo.cols) + "x" +
                    std::to_string(photo.rows) + " but its camera's images are " +
                    std::to_string(cam.image_width) + "x" + std::to_string(cam.image_height));
            camproj_image_view image = mat_view(photo, CAMPROJ_PIXEL_U8);
            camproj_image_view depth = {occlusion ? depths[v].data() : nullptr,
                                        cam.image_width,
                                        cam.image_height,
                                        size_t(cam.image_width) * sizeof(float),
                                        1,
                                        CAMPROJ_PIXEL_F32};
            cli::check(camproj_color_accumulator_add_view(acc.get(), uint32_t(v), &cam, &image,
                                                          occlusion ? &depth : nullptr),
                       "view " + std::to_string(v) + " (" + views[v].path + ")");
        }
        photos.swap(needed);
        camproj_point_counts counts{};
        camproj_color_accumulator_stats stats{};
        const points_io::Cloud part = coloured_cloud(acc.get(), std::move(xyz), counts, stats);
        for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++)
            totals.counts.counts[s] += counts.counts[s];
        totals.stats.tiles_tested += stats.tiles_tested;
        totals.stats.tiles_skipped += stats.tiles_skipped;
        totals.stats.points_tested += stats.points_tested;
        writer.write(part);
    }
    totals.stats.views = views.size();
    if (progress)
        std::fputs("\r\033[K", stderr);
    if (!writer.close(error))
        throw cli::Failure(error);
    return totals;
}
