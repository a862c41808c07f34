// camproj undistort: images corrected for lens distortion with a calibration file.
#include <camproj/camproj.h>

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <tuple>
#include <utility>

#include <unistd.h>

#include "cli.h"
#include "commands.h"
#include "image_io.h"
#include "mat_view.h"

namespace fs = std::filesystem;

namespace
{

const char *kUsage =
    "usage: camproj undistort --calib FILE [--alpha A | --balance B]\n"
    "                         [--view pinhole|cylindrical|equirectangular|stereographic]\n"
    "                         [--fov HxV] [--size WxH] [--yaw Y] [--pitch P] [--roll R]\n"
    "                         [--interp nearest|linear|cubic] [--border constant|replicate]\n"
    "                         [--backend auto|cpu|vulkan] IMAGE|FOLDER... -o OUT\n\n"
    "Undistorts one image into the file OUT, or several images (or the images of folders)\n"
    "into the folder OUT, keeping their names. PNG, JPEG, TIFF and the other formats of\n"
    "OpenCV's codecs; 8- and 16-bit (and float TIFF), grey, colour or with alpha.\n\n"
    "  --calib FILE   calibration: OpenCV YAML/JSON, ROS camera_info or COLMAP cameras.txt\n"
    "  --alpha A      new camera as cv::getOptimalNewCameraMatrix: 0 keeps only valid\n"
    "                 pixels, 1 keeps every source pixel\n"
    "  --balance B    fisheye lenses, as cv::fisheye::estimateNewCameraMatrixForUndistortRectify\n"
    "                 (0 fills the image, 1 keeps the whole field of view)\n"
    "                 Without either, the new camera matrix is the calibrated one (as "
    "cv::undistort).\n"
    "  --view V       the output's projection, for lenses that see 180 degrees and more\n"
    "                 (default pinhole); with --fov, the output spans that field of view\n"
    "  --fov HxV      the output's field of view in degrees (defaults: pinhole 90x70,\n"
    "                 cylindrical 360x120, equirectangular 360x180, stereographic 180x180)\n"
    "  --size WxH     the output's size in pixels (default: the input's)\n"
    "  --yaw, --pitch, --roll   turn the output's view, degrees (right, up, clockwise)\n"
    "  --interp       interpolation (default linear; weights are exact, not 1/32-pixel steps)\n"
    "  --border       what pixels with no source get (default constant: black)\n"
    "  --backend      where to compute (default auto)\n"
    "The map is built once per image size and reused; a progress bar is shown on a terminal.\n";

const std::set<std::string> kImageExtensions = {".png", ".jpg", ".jpeg", ".tif",  ".tiff", ".bmp",
                                                ".pgm", ".ppm", ".pnm",  ".webp", ".jp2",  ".exr"};

bool is_image_name(const fs::path &p)
{
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return kImageExtensions.count(ext) != 0;
}

camproj_pixel_type pixel_type(const cv::Mat &m, const std::string &path)
{
    camproj_pixel_type type;
    if (!pixel_type_of(m.depth(), &type))
        throw cli::Failure(path + ": pixels of OpenCV depth " + std::to_string(m.depth()) +
                           " (camproj undistorts 8-bit, 16-bit and float images)");
    return type;
}

// A progress bar on stderr, drawn only when stderr is a terminal.
class Progress
{
  public:
    explicit Progress(size_t total) : total_(total), enabled_(total > 1 && isatty(fileno(stderr)))
    {
    }
    void update(size_t done, const std::string &name)
    {
        if (!enabled_)
            return;
        const int width = 30;
        int filled = int(double(done) / double(total_) * width);
        std::fprintf(stderr, "\r[%s%s] %zu/%zu %-30.30s", std::string(size_t(filled), '#').c_str(),
                     std::string(size_t(width - filled), ' ').c_str(), done, total_, name.c_str());
        if (done == total_)
            std::fputc('\n', stderr);
        std::fflush(stderr);
    }

  private:
    size_t total_;
    bool enabled_;
};

struct UndistorterDeleter {
    void operator()(camproj_undistorter *u) const
    {
        camproj_undistorter_destroy(u);
    }
};

// The output's view (--view, --fov, --size, --yaw, --pitch, --roll): explicit when any is
// given; otherwise the new camera of --alpha / --balance or the calibrated one.
struct View {
    bool explicit_view = false;
    camproj_view_projection projection = CAMPROJ_VIEW_PINHOLE;
    double fov_x = 0, fov_y = 0; // radians
    uint32_t width = 0, height = 0;
    camproj_mat3 rotation{};
};

// "AxB" as two numbers.
std::pair<double, double> parse_pair(const std::string &text, const std::string &option)
{
    size_t x = text.find('x');
    if (x == std::string::npos)
        throw cli::UsageError(option + " expects AxB, got \"" + text + "\"");
    return {cli::parse_number(text.substr(0, x), option), cli::parse_number(text.substr(x + 1), option)};
}

View parse_view(const cli::Args &args)
{
    View v;
    for (const char *o : {"--view", "--fov", "--size", "--yaw", "--pitch", "--roll"})
        v.explicit_view = v.explicit_view || args.has(o);
    if (!v.explicit_view)
        return v;
    if (args.has("--alpha") || args.has("--balance"))
        throw cli::UsageError("--alpha and --balance choose a pinhole camera; with --view, "
                              "--fov, --size or a turn, the field of view chooses it");
    v.projection = cli::parse_choice<camproj_view_projection>(
        args.get("--view", "pinhole"), "--view",
        {{"pinhole", CAMPROJ_VIEW_PINHOLE},
         {"cylindrical", CAMPROJ_VIEW_CYLINDRICAL},
         {"equirectangular", CAMPROJ_VIEW_EQUIRECTANGULAR},
         {"stereographic", CAMPROJ_VIEW_STEREOGRAPHIC}});
    const char *fallback = v.projection == CAMPROJ_VIEW_CYLINDRICAL       ? "360x120"
                           : v.projection == CAMPROJ_VIEW_EQUIRECTANGULAR ? "360x180"
                           : v.projection == CAMPROJ_VIEW_STEREOGRAPHIC   ? "180x180"
                                                                          : "90x70";
    const double degree = 3.14159265358979323846 / 180.0;
    const std::string fov_text = args.get("--fov", fallback);
    auto fov = parse_pair(fov_text, "--fov");
    // The projection's limits, checked in the degrees the user typed.
    camproj_view_fov_limits limits;
    cli::check(camproj_view_fov_limits_of(v.projection, &limits), "--view");
    const double given[2] = {fov.first, fov.second};
    const double max_rad[2] = {limits.max_x, limits.max_y};
    const bool included[2] = {limits.max_x_included, limits.max_y_included};
    for (int a = 0; a < 2; a++) {
        const double max = std::round(max_rad[a] / degree * 1e9) / 1e9; // 180, 360
        if (!(given[a] > 0 && (included[a] ? given[a] <= max : given[a] < max))) {
            char bound[32];
            std::snprintf(bound, sizeof bound, "%g", max);
            throw cli::UsageError("--fov " + fov_text + ": the " + args.get("--view", "pinhole") +
                                  " view's " + (a == 0 ? "horizontal" : "vertical") +
                                  " field of view must be more than 0 and " +
                                  (included[a] ? "at most " : "less than ") + bound + " degrees");
        }
    }
    v.fov_x = fov.first * degree;
    v.fov_y = fov.second * degree;
    if (args.has("--size")) {
        auto size = parse_pair(args.get("--size"), "--size");
        if (!(size.first >= 1 && size.second >= 1 && size.first <= 65535 && size.second <= 65535) ||
            size.first != std::floor(size.first) || size.second != std::floor(size.second))
            throw cli::UsageError("--size expects whole pixels from 1 to 65535, got " +
                                  args.get("--size"));
        v.width = uint32_t(size.first);
        v.height = uint32_t(size.second);
    }
    const double yaw = cli::parse_number(args.get("--yaw", "0"), "--yaw") * degree,
                 pitch = cli::parse_number(args.get("--pitch", "0"), "--pitch") * degree,
                 roll = cli::parse_number(args.get("--roll", "0"), "--roll") * degree;
    cli::check(camproj_view_rotation(yaw, pitch, roll, &v.rotation), "--yaw, --pitch, --roll");
    return v;
}

} // namespace

int cmd_undistort(int argc, char **argv)
{
    cli::Args args(argc, argv,
                   {{"--calib", true},
                    {"--alpha", true},
                    {"--balance", true},
                    {"--interp", true},
                    {"--border", true},
                    {"--backend", true},
                    {"--view", true},
                    {"--fov", true},
                    {"--size", true},
                    {"--yaw", true},
                    {"--pitch", true},
                    {"--roll", true},
                    {"-o", true}});
    if (args.help()) {
        std::fputs(kUsage, stdout);
        return cli::kExitOk;
    }
    if (!args.has("--calib"))
        throw cli::UsageError("--calib FILE is required (see --help)");
    if (!args.has("-o"))
        throw cli::UsageError("-o OUT is required (see --help)");
    if (args.positional().empty())
        throw cli::UsageError("no images given (see --help)");
    cli::NewCamera choice = cli::parse_new_camera(args);
    camproj_remap_options remap = camproj_remap_options_default();
    remap.interpolation =
        cli::parse_choice<camproj_interpolation>(args.get("--interp", "linear"), "--interp",
                                                 {{"nearest", CAMPROJ_INTERPOLATION_NEAREST},
                                                  {"linear", CAMPROJ_INTERPOLATION_BILINEAR},
                                                  {"cubic", CAMPROJ_INTERPOLATION_BICUBIC}});
    remap.border = cli::parse_choice<camproj_border>(
        args.get("--border", "constant"), "--border",
        {{"constant", CAMPROJ_BORDER_CONSTANT}, {"replicate", CAMPROJ_BORDER_REPLICATE}});
    camproj_backend backend = cli::parse_backend(args.get("--backend", "auto"));
    const View view = parse_view(args);

    // The images, folders expanded (sorted, images only).
    std::vector<fs::path> inputs;
    bool had_folder = false;
    for (const std::string &a : args.positional()) {
        std::error_code ec;
        if (fs::is_directory(a, ec)) {
            had_folder = true;
            std::vector<fs::path> found;
            for (const auto &e : fs::directory_iterator(a, ec))
                if (e.is_regular_file() && is_image_name(e.path()))
                    found.push_back(e.path());
            if (ec)
                throw cli::Failure(a + ": cannot list the folder: " + ec.message());
            std::sort(found.begin(), found.end());
            if (found.empty())
                throw cli::Failure(a + ": the folder holds no images");
            inputs.insert(inputs.end(), found.begin(), found.end());
        } else if (fs::exists(a, ec)) {
            inputs.push_back(a);
        } else {
            throw cli::Failure(a + ": no such file or folder");
        }
    }
    const std::string out = args.get("-o");
    bool into_folder = inputs.size() > 1 || had_folder || cli::is_directory(out) ||
                       (!out.empty() && out.back() == '/');
    std::vector<fs::path> outputs;
    std::set<std::string> names;
    for (const fs::path &in : inputs) {
        fs::path o = into_folder ? fs::path(out) / in.filename() : fs::path(out);
        if (!names.insert(cli::output_identity(o.string())).second)
            throw cli::Failure(o.string() + ": two inputs would be written to the same file");
        cli::refuse_overwriting_inputs(o.string(), {{in.string(), "an input image"},
                                                    {args.get("--calib"), "the calibration"}});
        outputs.push_back(o);
    }
    if (into_folder) {
        std::error_code ec;
        fs::create_directories(out, ec);
        if (ec)
            throw cli::Failure(out + ": cannot create the folder: " + ec.message());
    }

    cli::Calibration cal(args.get("--calib"));
    cli::Context ctx = cli::make_context(backend);
    // One undistorter per image size and pixel format: its map is built once.
    using Key = std::tuple<int, int, int, int>;
    std::map<Key, std::unique_ptr<camproj_undistorter, UndistorterDeleter>> undistorters;
    Progress progress(inputs.size());
    for (size_t i = 0; i < inputs.size(); i++) {
        const std::string in = inputs[i].string();
        cv::Mat src = image_io::read(in, cv::IMREAD_UNCHANGED);
        camproj_pixel_type type = pixel_type(src, in);
        if (src.channels() != 1 && src.channels() != 3 && src.channels() != 4)
            throw cli::Failure(in + ": " + std::to_string(src.channels()) +
                               " channels (camproj undistorts 1, 3 or 4)");
        const camproj_calibration &c = cal.get();
        if (c.image_width &&
            (uint32_t(src.cols) != c.image_width || uint32_t(src.rows) != c.image_height))
            throw cli::Failure(in + ": the image is " + std::to_string(src.cols) + "x" +
                               std::to_string(src.rows) + " but " + cal.path() + " calibrates " +
                               std::to_string(c.image_width) + "x" +
                               std::to_string(c.image_height) + " images");
        Key key{src.cols, src.rows, int(type), src.channels()};
        auto &u = undistorters[key];
        if (!u) {
            camproj_camera camera;
            cli::check(camproj_calibration_get_camera(&c, CAMPROJ_CALIBRATION_NO_VIEW, &camera),
                       cal.path());
            camera.image_width = uint32_t(src.cols);
            camera.image_height = uint32_t(src.rows);
            camproj_undistorter_options p = camproj_undistorter_options_default();
            camproj_intrinsics k;
            if (view.explicit_view) {
                p.width = view.width ? view.width : uint32_t(src.cols);
                p.height = view.height ? view.height : uint32_t(src.rows);
                cli::check(camproj_view_intrinsics(view.projection, p.width, p.height, view.fov_x,
                                                   view.fov_y, &k),
                           "--fov");
                p.map.projection = view.projection;
                p.map.rectification = &view.rotation;
            } else {
                k = cli::new_intrinsics(camera, choice);
            }
            p.map.new_intrinsics = &k;
            p.remap = remap;
            camproj_undistorter *made = nullptr;
            cli::check(camproj_undistorter_create(ctx.get(), &camera, type,
                                                  unsigned(src.channels()), &p, &made),
                       in + ": creating the undistorter");
            u.reset(made);
        }
        cv::Mat dst(view.height ? int(view.height) : src.rows, view.width ? int(view.width) : src.cols,
                    src.type());
        camproj_image_view sv = mat_view(src, type), dv = mat_view(dst, type);
        cli::check(camproj_undistorter_run(u.get(), &sv, &dv), in);
        image_io::write(outputs[i].string(), dst, "the undistorted image");
        progress.update(i + 1, inputs[i].filename().string());
    }
    std::printf("undistorted %zu image%s into %s (%s backend, %zu map%s)\n", inputs.size(),
                inputs.size() == 1 ? "" : "s", out.c_str(),
                camproj_backend_name(camproj_context_backend(ctx.get())), undistorters.size(),
                undistorters.size() == 1 ? "" : "s");
    return cli::kExitOk;
}
