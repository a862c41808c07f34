// camproj colorize: the colour of each point of a cloud from a photograph, or from many
// posed photographs (each point from the view that sees it best), occlusion-aware.
#include <camproj/camproj.h>

#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>

#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "cli.h"
#include "colorize_stream.h"
#include "commands.h"
#include "image_io.h"
#include "mat_view.h"
#include "points_io.h"

namespace
{

const char *kUsage =
    "usage: camproj colorize --calib FILE [--view N | --rvec X,Y,Z --tvec X,Y,Z]\n"
    "                        --points CLOUD --image PHOTO -o COLOURED.ply [options]\n"
    "       camproj colorize --calib FILE --views all|N,M,... --points CLOUD -o COLOURED.ply\n"
    "                        [--choose RULE] [options] (PHOTO... | --images DIR [--image-list LIST])\n"
    "       camproj colorize --colmap SPARSE_DIR --images DIR --points CLOUD -o COLOURED.ply\n"
    "                        [--choose RULE] [options]\n"
    "options: [--interp nearest|linear|cubic] [--all] [--tolerance T] [--relative-tolerance R]\n"
    "         [--splat R] [--backend auto|cpu|vulkan] [--stream [--part-points N]]\n\n"
    "Colours each point of a cloud (world frame) with the photograph's pixel at its\n"
    "projection (camproj_sample_colors). A point another surface of the cloud hides is not\n"
    "coloured: the cloud is rendered into a depth image first, and a point whose depth is\n"
    "behind its pixel's by more than the tolerance is occluded. With many views\n"
    "(camproj_color_accumulator), each point takes its colour from the view that sees it\n"
    "best; a terminal shows a progress bar over the views, with the tiles of the cloud each\n"
    "one tested and skipped.\n\n"
    "  --view N, --rvec/--tvec  the camera's pose, as in `camproj project`\n"
    "  --views all|N,M,...  the calibration's views: rows of an OpenCV file's\n"
    "                  extrinsic_parameters, or the cameras of a rig (a Kalibr camchain or a\n"
    "                  Basalt calibration, posed in the rig's frame, which is then the\n"
    "                  cloud's); their photographs given in that order, or named by a list\n"
    "  --images DIR    with --views: the photographs named by the calibration file's own\n"
    "                  `images` list (as OpenCV's calibration sample's image list), or by\n"
    "                  --image-list, read from DIR; with --colmap: those of images.txt\n"
    "  --image-list LIST  OpenCV's image list (YAML or XML, an `images` sequence of names),\n"
    "                  its row N the photograph of view N (default DIR: the list's folder)\n"
    "  --colmap DIR    COLMAP's sparse text model: DIR/cameras.txt and DIR/images.txt\n"
    "  --choose RULE   the view a point takes its colour from: nearest (the closest camera,\n"
    "                  the default), central (the point nearest the image centre), mean\n"
    "                  (the mean of every view that sees it) or frontal (the view whose ray\n"
    "                  meets the surface most squarely; the cloud is a PLY with nx, ny, nz)\n"
    "  --points CLOUD  PLY (x/y/z properties) or text/CSV \"x y z\" per line\n"
    "  --image PHOTO   the photograph, of the calibration's image size\n"
    "  -o OUT.ply      binary PLY: x, y, z, red, green, blue, visible (1 coloured, 0 not:\n"
    "                  its colour is black) and status (0 ok, 1 behind_camera, 2 nonfinite,\n"
    "                  3 out_of_domain, 5 outside_image, 6 occluded), in input order; with\n"
    "                  many views also view (the chosen view's index, 4294967295 for none)\n"
    "                  and view_count (the views that saw it)\n"
    "  --interp        how the photograph is sampled (default linear)\n"
    "  --all           colour hidden points too (no occlusion test)\n"
    "  --tolerance T   how far behind the nearest surface a point still counts as visible, in\n"
    "                  world units (default 0.01)\n"
    "  --relative-tolerance R  plus this fraction of the surface's depth (default 0.01)\n"
    "  --splat R       each point of the depth image covers (2R+1)^2 pixels, so that a sparse\n"
    "                  cloud's near surfaces hide what lies behind their gaps (default 1)\n"
    "  --stream        many views: read CLOUD (a binary PLY) a part at a time, twice (the\n"
    "                  views' depth images, then the colours), so that memory holds one part,\n"
    "                  one depth image per view and the photographs a part needs, whatever\n"
    "                  the cloud's size; the output is the same file, byte for byte\n"
    "  --part-points N points a part (default 4194304: about 330 MB of memory)\n";

// The rows --views names among `count` ("all", or N,M,...).
std::vector<size_t> view_rows(const std::string &which, size_t count)
{
    std::vector<size_t> rows;
    if (which == "all") {
        for (size_t v = 0; v < count; v++)
            rows.push_back(v);
        return rows;
    }
    for (size_t pos = 0; pos <= which.size();) {
        size_t end = which.find(',', pos);
        if (end == std::string::npos)
            end = which.size();
        rows.push_back(size_t(
            cli::parse_integer(which.substr(pos, end - pos), "--views", 0, (long long)count - 1)));
        pos = end + 1;
    }
    return rows;
}

// The folder part of `path` ("." for none).
std::string folder_of(const std::string &path)
{
    const size_t slash = path.rfind('/');
    return slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
}

// The `images` sequence of an OpenCV image list (YAML or XML, as cv::FileStorage reads
// it); empty when the file has none. `required`: a file that cannot be read is a Failure.
std::vector<std::string> image_list(const std::string &path, bool required)
{
    std::vector<std::string> names;
    try {
        cv::FileStorage fs(path, cv::FileStorage::READ);
        if (!fs.isOpened()) {
            if (required)
                throw cli::Failure(path + ": cannot read it as an OpenCV image list");
            return names;
        }
        const cv::FileNode node = fs["images"];
        if (node.isNone())
            return names;
        if (!node.isSeq())
            throw cli::Failure(path + ": `images` is not a sequence of file names");
        for (const cv::FileNode &item : node) {
            if (!item.isString())
                throw cli::Failure(path + ": `images` holds something that is not a file name");
            names.push_back(item.string());
        }
    } catch (const cv::Exception &e) {
        if (required)
            throw cli::Failure(path + ": cannot read it as an OpenCV image list (" + e.msg + ")");
        names.clear();
    }
    return names;
}

// The photographs of `rows`: those given on the command line, or those a list names
// (--image-list, or the calibration file's own `images`) in --images DIR.
std::vector<std::string> view_photos(const cli::Args &args, const std::string &calib,
                                     const std::vector<size_t> &rows)
{
    if (!args.has("--images") && !args.has("--image-list")) {
        const std::vector<std::string> &photos = args.positional();
        if (photos.size() != rows.size())
            throw cli::UsageError("--views names " + std::to_string(rows.size()) + " views but " +
                                  std::to_string(photos.size()) +
                                  " photographs follow: one per view, in order (or --images DIR)");
        return photos;
    }
    if (!args.positional().empty())
        throw cli::UsageError("the photographs come from a list (--images, --image-list), not "
                              "also from the command line");
    const std::string list = args.get("--image-list", calib);
    const std::vector<std::string> names = image_list(list, args.has("--image-list"));
    if (names.empty())
        throw cli::Failure(list + " names no photographs (an `images` sequence)" +
                           (args.has("--image-list") ? std::string()
                                                     : ": give --image-list LIST or the photographs"));
    const std::string dir = args.get("--images", folder_of(list));
    std::vector<std::string> photos;
    for (size_t row : rows) {
        if (row >= names.size())
            throw cli::Failure(list + " names " + std::to_string(names.size()) +
                               " photographs, not one for view " + std::to_string(row));
        photos.push_back(names[row][0] == '/' ? names[row] : dir + "/" + names[row]);
    }
    return photos;
}

// The views of --views with their photographs: rows of the calibration's
// extrinsic_parameters, or the cameras of a rig.
std::vector<PosedPhoto> calibration_views(const cli::Args &args, const std::string &calib)
{
    std::vector<PosedPhoto> views;
    if (cli::looks_like_rig(calib)) {
        camproj_rig rig;
        if (camproj_rig_read(calib.c_str(), CAMPROJ_RIG_AUTO, &rig) != CAMPROJ_OK)
            throw cli::Failure(camproj_last_error_message());
        const std::vector<size_t> rows = view_rows(args.get("--views"), rig.camera_count);
        const std::vector<std::string> photos = view_photos(args, calib, rows);
        for (size_t k = 0; k < rows.size(); k++) {
            PosedPhoto p;
            cli::check(camproj_rig_get_camera(&rig, rows[k], &p.camera),
                       "camera " + std::to_string(rows[k]) + " of " + calib);
            p.path = photos[k];
            views.push_back(p);
        }
        return views;
    }
    cli::Calibration cal(calib);
    const camproj_calibration &c = cal.get();
    if (c.view_count == 0)
        throw cli::Failure(cal.path() + " has no views (extrinsic_parameters)");
    const std::vector<size_t> rows = view_rows(args.get("--views"), c.view_count);
    const std::vector<std::string> photos = view_photos(args, calib, rows);
    for (size_t k = 0; k < rows.size(); k++) {
        PosedPhoto p;
        cli::check(camproj_calibration_get_camera(&c, rows[k], &p.camera),
                   "view " + std::to_string(rows[k]) + " of " + cal.path());
        p.path = photos[k];
        views.push_back(p);
    }
    return views;
}

// The images of DIR/images.txt taken with the camera of DIR/cameras.txt, their
// photographs in `images_dir`.
std::vector<PosedPhoto> colmap_views(const cli::Calibration &cal, const std::string &dir,
                                     const std::string &images_dir)
{
    const std::string path = dir + "/images.txt";
    camproj_posed_images images = {};
    if (camproj_posed_images_read(path.c_str(), &images) != CAMPROJ_OK)
        throw cli::Failure(camproj_last_error_message());
    std::vector<PosedPhoto> views;
    camproj_camera base;
    camproj_status s = camproj_calibration_get_camera(&cal.get(), CAMPROJ_CALIBRATION_NO_VIEW, &base);
    for (size_t k = 0; s == CAMPROJ_OK && k < images.count; k++) {
        const camproj_posed_image &im = images.images[k];
        if (im.camera_id != cal.get().camera_id) {
            const std::string message = path + ": image " + im.name + " was taken with camera " +
                                        std::to_string(im.camera_id) + ", but " + cal.path() +
                                        " holds camera " + std::to_string(cal.get().camera_id);
            camproj_posed_images_clear(&images);
            throw cli::Failure(message);
        }
        PosedPhoto p;
        p.camera = base;
        s = camproj_posed_image_extrinsics(&im, &p.camera.extrinsics);
        p.path = images_dir + "/" + im.name;
        views.push_back(p);
    }
    camproj_posed_images_clear(&images);
    cli::check(s, "the posed images of " + path);
    if (views.empty())
        throw cli::Failure(path + " lists no images");
    return views;
}

// The progress line on a terminal: a bar over the views, and the tiles the views so far
// tested and skipped (the work follows the tested ones).
void show_progress(size_t done, size_t total, const std::string &path,
                   const camproj_color_accumulator_stats &stats)
{
    constexpr size_t kBar = 24;
    const size_t filled = total ? done * kBar / total : kBar;
    const std::string bar = std::string(filled, '#') + std::string(kBar - filled, '.');
    const size_t tiles = stats.tiles_tested + stats.tiles_skipped;
    std::fprintf(stderr,
                 "\rcamproj colorize: [%s] view %zu of %zu (%s), tiles %zu tested, %zu skipped "
                 "(%.0f%%)\033[K",
                 bar.c_str(), done + 1, total, path.c_str(), stats.tiles_tested,
                 stats.tiles_skipped, tiles ? 100.0 * double(stats.tiles_tested) / double(tiles) : 0.0);
}

int colorize_views(const cli::Args &args, const camproj_color_options &single)
{
    if (args.has("--image") || args.has("--view") || args.has("--rvec") || args.has("--tvec"))
        throw cli::UsageError("--image, --view, --rvec and --tvec are for one view; with --views "
                              "or --colmap the photographs come with their poses");
    if (args.has("--colmap") && args.has("--views"))
        throw cli::UsageError("--colmap and --views are two sources of views: give one");
    if (args.has("--colmap") && !args.has("--images"))
        throw cli::UsageError("--colmap SPARSE_DIR and --images DIR go together");
    if (args.has("--colmap") && (!args.positional().empty() || args.has("--image-list")))
        throw cli::UsageError("with --colmap the photographs are named in images.txt, not on "
                              "the command line or by --image-list");
    camproj_color_accumulator_options options = camproj_color_accumulator_options_default();
    options.choice = cli::parse_choice<camproj_view_choice>(
        args.get("--choose", "nearest"), "--choose",
        {{"nearest", CAMPROJ_CHOICE_NEAREST},
         {"central", CAMPROJ_CHOICE_CENTRAL},
         {"mean", CAMPROJ_CHOICE_MEAN},
         {"frontal", CAMPROJ_CHOICE_FRONTAL}});
    options.sampling = single.sampling;
    options.visibility = single.visibility;
    options.no_occlusion = !single.occlusion_aware;
    std::vector<cli::Input> inputs = {{args.get("--points"), "the points file"}};
    const std::string calib = args.has("--colmap") ? args.get("--colmap") + "/cameras.txt"
                                                   : args.get("--calib");
    inputs.push_back({calib, "the calibration"});
    for (const std::string &photo : args.positional())
        inputs.push_back({photo, "a photograph"});
    if (args.has("--image-list"))
        inputs.push_back({args.get("--image-list"), "the image list"});
    cli::refuse_overwriting_inputs(args.get("-o"), inputs);
    camproj_backend backend = cli::parse_backend(args.get("--backend", "auto"));

    std::vector<PosedPhoto> views;
    if (args.has("--colmap")) {
        cli::Calibration cal(calib);
        views = colmap_views(cal, args.get("--colmap"), args.get("--images"));
    } else {
        views = calibration_views(args, calib);
    }
    const std::string comment = "camproj colorize: colours from " + std::to_string(views.size()) +
                                " views, " + camproj_view_choice_name(options.choice);
    const bool progress = isatty(STDERR_FILENO);
    if (args.has("--stream")) {
        const size_t part_points = size_t(cli::parse_integer(args.get("--part-points", "4194304"),
                                                             "--part-points", 1, 1LL << 40));
        cli::Context ctx = cli::make_context(backend);
        const StreamTotals t = colorize_stream(ctx.get(), args.get("--points"), args.get("-o"),
                                               views, options, part_points, comment, progress);
        std::fprintf(stderr,
                     "camproj colorize: %zu points from %zu views (%s, %s backend, %zu points a "
                     "part): %zu coloured, %zu occluded, %zu outside every view, %zu not finite; "
                     "%zu tiles tested\n",
                     t.points, views.size(), camproj_view_choice_name(options.choice),
                     camproj_backend_name(camproj_context_backend(ctx.get())), part_points,
                     t.counts.counts[CAMPROJ_POINT_OK], t.counts.counts[CAMPROJ_POINT_OCCLUDED],
                     t.counts.counts[CAMPROJ_POINT_OUTSIDE_IMAGE],
                     t.counts.counts[CAMPROJ_POINT_NONFINITE], t.stats.tiles_tested);
        return cli::kExitOk;
    }
    points_io::Cloud cloud;
    std::string error;
    std::vector<double> normals;
    const bool frontal = options.choice == CAMPROJ_CHOICE_FRONTAL;
    if (!(frontal ? points_io::read_file_with_normals(args.get("--points"), cloud.xyz, normals, error)
                  : points_io::read_file(args.get("--points"), cloud.xyz, error)))
        throw cli::Failure(frontal ? error + " (--choose frontal takes each point's normal)" : error);
    const size_t n = cloud.xyz.size() / 3;
    if (frontal)
        options.normals = camproj_input_packed(normals.data(), n, 3, CAMPROJ_SCALAR_FLOAT64);
    cli::Context ctx = cli::make_context(backend);
    camproj_input_view in = camproj_input_packed(cloud.xyz.data(), n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_color_accumulator *acc = nullptr;
    cli::check(camproj_color_accumulator_create(ctx.get(), &in, CAMPROJ_PIXEL_U8, 3, &options, &acc),
               "the accumulator");
    try {
        camproj_color_accumulator_stats so_far{};
        for (size_t v = 0; v < views.size(); v++) {
            if (progress)
                show_progress(v, views.size(), views[v].path, so_far);
            cv::Mat photo = image_io::read(views[v].path, cv::IMREAD_COLOR);
            camproj_image_view image = mat_view(photo, CAMPROJ_PIXEL_U8);
            camproj_camera &cam = views[v].camera;
            if (!cam.image_width) // the photograph gives the rendered depth image its size
                cam.image_width = uint32_t(photo.cols), cam.image_height = uint32_t(photo.rows);
            cli::check(camproj_color_accumulator_add_view(acc, uint32_t(v), &cam, &image, nullptr),
                       "view " + std::to_string(v) + " (" + views[v].path + ")");
            cli::check(camproj_color_accumulator_get_stats(acc, &so_far), "the statistics");
        }
        if (progress)
            std::fputs("\r\033[K", stderr);
        camproj_point_counts counts{};
        camproj_color_accumulator_stats stats{};
        cloud = coloured_cloud(acc, std::move(cloud.xyz), counts, stats);
        camproj_color_accumulator_destroy(acc);
        acc = nullptr;
        cloud.comment = comment;
        if (!points_io::write_cloud(args.get("-o"), cloud, error))
            throw cli::Failure(error);
        std::fprintf(stderr,
                     "camproj colorize: %zu points from %zu views (%s, %s backend): %zu coloured, "
                     "%zu occluded, %zu outside every view, %zu not finite; %zu of %zu tiles "
                     "tested\n",
                     n, views.size(), camproj_view_choice_name(options.choice),
                     camproj_backend_name(camproj_context_backend(ctx.get())),
                     counts.counts[CAMPROJ_POINT_OK], counts.counts[CAMPROJ_POINT_OCCLUDED],
                     counts.counts[CAMPROJ_POINT_OUTSIDE_IMAGE],
                     counts.counts[CAMPROJ_POINT_NONFINITE], stats.tiles_tested,
                     stats.tiles_tested + stats.tiles_skipped);
    } catch (...) {
        camproj_color_accumulator_destroy(acc);
        if (progress)
            std::fputs("\n", stderr);
        throw;
    }
    return cli::kExitOk;
}

} // namespace

int cmd_colorize(int argc, char **argv)
{
    cli::Args args(argc, argv,
                   {{"--calib", true},
                    {"--view", true},
                    {"--rvec", true},
                    {"--tvec", true},
                    {"--points", true},
                    {"--image", true},
                    {"-o", true},
                    {"--interp", true},
                    {"--all", false},
                    {"--tolerance", true},
                    {"--relative-tolerance", true},
                    {"--splat", true},
                    {"--backend", true},
                    {"--views", true},
                    {"--colmap", true},
                    {"--images", true},
                    {"--choose", true},
                    {"--image-list", true},
                    {"--stream", false},
                    {"--part-points", true}});
    if (args.help()) {
        std::fputs(kUsage, stdout);
        return cli::kExitOk;
    }
    const bool many = args.has("--views") || args.has("--colmap");
    if (!many && !args.positional().empty())
        throw cli::UsageError("unexpected argument \"" + args.positional()[0] + "\" (see --help)");
    if (!many && (args.has("--choose") || args.has("--images") || args.has("--image-list") ||
                  args.has("--stream")))
        throw cli::UsageError("--choose, --images, --image-list and --stream are for many views "
                              "(--views or --colmap)");
    if (args.has("--part-points") && !args.has("--stream"))
        throw cli::UsageError("--part-points sizes the parts of --stream");
    if (args.has("--stream") && args.get("--points") == "-")
        throw cli::UsageError("--stream reads the points file twice: not standard input");
    for (const char *required : {"--points", "-o"})
        if (!args.has(required))
            throw cli::UsageError(std::string(required) + " is required (see --help)");
    if (!args.has("--calib") && !args.has("--colmap"))
        throw cli::UsageError("--calib is required (see --help)");
    if (!many && !args.has("--image"))
        throw cli::UsageError("--image is required (see --help)");
    if (args.has("--colmap") && args.has("--calib"))
        throw cli::UsageError("--colmap reads its own cameras.txt: no --calib");
    if (args.has("--all"))
        for (const char *option : {"--tolerance", "--relative-tolerance", "--splat"})
            if (args.has(option))
                throw cli::UsageError(std::string(option) + " shapes the occlusion test, which --all turns off");
    camproj_color_options options = camproj_color_options_default();
    options.sampling.interpolation = cli::parse_choice<camproj_interpolation>(
        args.get("--interp", "linear"), "--interp",
        {{"nearest", CAMPROJ_INTERPOLATION_NEAREST},
         {"linear", CAMPROJ_INTERPOLATION_BILINEAR},
         {"cubic", CAMPROJ_INTERPOLATION_BICUBIC}});
    options.occlusion_aware = !args.has("--all");
    options.visibility.tolerance = 0.01;
    options.visibility.relative_tolerance = 0.01;
    options.visibility.depth.splat_radius = 1;
    if (args.has("--tolerance"))
        options.visibility.tolerance = cli::parse_number(args.get("--tolerance"), "--tolerance");
    if (args.has("--relative-tolerance"))
        options.visibility.relative_tolerance =
            cli::parse_number(args.get("--relative-tolerance"), "--relative-tolerance");
    if (!(options.visibility.tolerance >= 0) || !(options.visibility.relative_tolerance >= 0))
        throw cli::UsageError("--tolerance and --relative-tolerance must be >= 0");
    if (args.has("--splat"))
        options.visibility.depth.splat_radius =
            uint32_t(cli::parse_integer(args.get("--splat"), "--splat", 0, 64));
    if (many)
        return colorize_views(args, options);
    camproj_backend backend = cli::parse_backend(args.get("--backend", "auto"));
    const cli::PoseChoice pose = cli::parse_pose(args);
    cli::refuse_overwriting_inputs(args.get("-o"), {{args.get("--calib"), "the calibration"},
                                                    {args.get("--points"), "the points file"},
                                                    {args.get("--image"), "the photograph"}});

    cli::Calibration cal(args.get("--calib"));
    camproj_camera camera = cli::posed_camera(cal, pose);
    cv::Mat photo = image_io::read(args.get("--image"), cv::IMREAD_COLOR);
    if (camera.image_width &&
        (uint32_t(photo.cols) != camera.image_width || uint32_t(photo.rows) != camera.image_height))
        throw cli::Failure(args.get("--image") + ": the photograph is " +
                           std::to_string(photo.cols) + "x" + std::to_string(photo.rows) +
                           " but the camera's images are " + std::to_string(camera.image_width) +
                           "x" + std::to_string(camera.image_height));
    if (!camera.image_width) // the photograph gives the rendered depth image its size
        camera.image_width = uint32_t(photo.cols), camera.image_height = uint32_t(photo.rows);
    points_io::Cloud cloud;
    std::string error;
    if (!points_io::read_file(args.get("--points"), cloud.xyz, error))
        throw cli::Failure(error);
    const size_t n = cloud.xyz.size() / 3;
    std::vector<unsigned char> bgr(3 * n), status(n), visible(n);
    cli::Context ctx = cli::make_context(backend);
    camproj_input_view in = camproj_input_packed(cloud.xyz.data(), n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_image_view image = mat_view(photo, CAMPROJ_PIXEL_U8);
    camproj_color_outputs out = {bgr.data(), n, 3,
                                 camproj_output_packed(status.data(), n, 1, CAMPROJ_SCALAR_UINT8)};
    camproj_point_counts counts{};
    if (n > 0)
        cli::check(camproj_sample_colors(ctx.get(), &camera, &in, &image, &options, &out, &counts),
                   "colouring the points");
    cloud.rgb.resize(3 * n);
    for (size_t i = 0; i < n; i++) {
        // OpenCV decodes to BGR; PLY's properties are red, green, blue.
        cloud.rgb[3 * i] = bgr[3 * i + 2];
        cloud.rgb[3 * i + 1] = bgr[3 * i + 1];
        cloud.rgb[3 * i + 2] = bgr[3 * i];
        visible[i] = status[i] == CAMPROJ_POINT_OK;
    }
    cloud.extras = {{"visible", visible}, {"status", status}};
    cloud.comment = "camproj colorize: colours from " + args.get("--image");
    if (!points_io::write_cloud(args.get("-o"), cloud, error))
        throw cli::Failure(error);
    std::fprintf(stderr,
                 "camproj colorize: %zu points (%s backend): %zu coloured, %zu occluded, %zu "
                 "outside the image, %zu behind the camera, %zu other\n",
                 n, camproj_backend_name(camproj_context_backend(ctx.get())),
                 counts.counts[CAMPROJ_POINT_OK], counts.counts[CAMPROJ_POINT_OCCLUDED],
                 counts.counts[CAMPROJ_POINT_OUTSIDE_IMAGE], counts.counts[CAMPROJ_POINT_BEHIND_CAMERA],
                 counts.counts[CAMPROJ_POINT_NONFINITE] + counts.counts[CAMPROJ_POINT_OUT_OF_DOMAIN]);
    return cli::kExitOk;
}
