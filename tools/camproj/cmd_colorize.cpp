// camproj colorize: the colour of each point of a cloud from a photograph, or from many
// posed photographs (each point from the view that sees it best), occlusion-aware.
#include <camproj/camproj.h>

#include <opencv2/imgcodecs.hpp>

#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "cli.h"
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
    "                        [--choose nearest|central|mean] [options] PHOTO...\n"
    "       camproj colorize --colmap SPARSE_DIR --images DIR --points CLOUD -o COLOURED.ply\n"
    "                        [--choose nearest|central|mean] [options]\n"
    "options: [--interp nearest|linear|cubic] [--all] [--tolerance T] [--relative-tolerance R]\n"
    "         [--splat R] [--backend auto|cpu|vulkan]\n\n"
    "Colours each point of a cloud (world frame) with the photograph's pixel at its\n"
    "projection (camproj_sample_colors). A point another surface of the cloud hides is not\n"
    "coloured: the cloud is rendered into a depth image first, and a point whose depth is\n"
    "behind its pixel's by more than the tolerance is occluded. With many views\n"
    "(camproj_color_accumulator), each point takes its colour from the view that sees it\n"
    "best; a terminal shows the progress over the views.\n\n"
    "  --view N, --rvec/--tvec  the camera's pose, as in `camproj project`\n"
    "  --views all|N,M,...  the calibration's views (rows of extrinsic_parameters), their\n"
    "                  photographs given in that order\n"
    "  --colmap DIR    COLMAP's sparse text model: DIR/cameras.txt and DIR/images.txt, the\n"
    "                  photographs named there read from --images DIR\n"
    "  --choose        the view a point takes its colour from: nearest (the closest camera,\n"
    "                  the default), central (the point nearest the image centre) or mean\n"
    "                  (the mean of every view that sees it)\n"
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
    "                  cloud's near surfaces hide what lies behind their gaps (default 1)\n";

// One posed photograph of a multi-view run.
struct PosedPhoto {
    camproj_camera camera;
    std::string path;
};

// The views of --views (rows of the calibration's extrinsic_parameters) with the
// photographs given on the command line, in that order.
std::vector<PosedPhoto> calibration_views(const cli::Calibration &cal, const std::string &which,
                                          const std::vector<std::string> &photos)
{
    const camproj_calibration &c = cal.get();
    std::vector<size_t> rows;
    if (which == "all") {
        for (size_t v = 0; v < c.view_count; v++)
            rows.push_back(v);
    } else {
        for (size_t pos = 0; pos <= which.size();) {
            size_t end = which.find(',', pos);
            if (end == std::string::npos)
                end = which.size();
            rows.push_back(size_t(cli::parse_integer(which.substr(pos, end - pos), "--views", 0,
                                                     (long long)c.view_count - 1)));
            pos = end + 1;
        }
    }
    if (rows.empty())
        throw cli::Failure(cal.path() + " has no views (extrinsic_parameters)");
    if (photos.size() != rows.size())
        throw cli::UsageError("--views names " + std::to_string(rows.size()) + " views but " +
                              std::to_string(photos.size()) +
                              " photographs follow: one per view, in order");
    std::vector<PosedPhoto> views;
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

int colorize_views(const cli::Args &args, const camproj_color_options &single)
{
    if (args.has("--image") || args.has("--view") || args.has("--rvec") || args.has("--tvec"))
        throw cli::UsageError("--image, --view, --rvec and --tvec are for one view; with --views "
                              "or --colmap the photographs come with their poses");
    if (args.has("--colmap") && args.has("--views"))
        throw cli::UsageError("--colmap and --views are two sources of views: give one");
    if (args.has("--colmap") != args.has("--images"))
        throw cli::UsageError("--colmap SPARSE_DIR and --images DIR go together");
    if (args.has("--colmap") && !args.positional().empty())
        throw cli::UsageError("with --colmap the photographs are named in images.txt, not on "
                              "the command line");
    camproj_color_accumulator_options options = camproj_color_accumulator_options_default();
    options.choice = cli::parse_choice<camproj_view_choice>(
        args.get("--choose", "nearest"), "--choose",
        {{"nearest", CAMPROJ_CHOICE_NEAREST},
         {"central", CAMPROJ_CHOICE_CENTRAL},
         {"mean", CAMPROJ_CHOICE_MEAN}});
    options.sampling = single.sampling;
    options.visibility = single.visibility;
    options.no_occlusion = !single.occlusion_aware;
    std::vector<cli::Input> inputs = {{args.get("--points"), "the points file"}};
    const std::string calib = args.has("--colmap") ? args.get("--colmap") + "/cameras.txt"
                                                   : args.get("--calib");
    inputs.push_back({calib, "the calibration"});
    for (const std::string &photo : args.positional())
        inputs.push_back({photo, "a photograph"});
    cli::refuse_overwriting_inputs(args.get("-o"), inputs);
    camproj_backend backend = cli::parse_backend(args.get("--backend", "auto"));

    cli::Calibration cal(calib);
    std::vector<PosedPhoto> views =
        args.has("--colmap") ? colmap_views(cal, args.get("--colmap"), args.get("--images"))
                             : calibration_views(cal, args.get("--views"), args.positional());
    points_io::Cloud cloud;
    std::string error;
    if (!points_io::read_file(args.get("--points"), cloud.xyz, error))
        throw cli::Failure(error);
    const size_t n = cloud.xyz.size() / 3;
    cli::Context ctx = cli::make_context(backend);
    camproj_input_view in = camproj_input_packed(cloud.xyz.data(), n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_color_accumulator *acc = nullptr;
    cli::check(camproj_color_accumulator_create(ctx.get(), &in, CAMPROJ_PIXEL_U8, 3, &options, &acc),
               "the accumulator");
    const bool progress = isatty(STDERR_FILENO);
    try {
        for (size_t v = 0; v < views.size(); v++) {
            if (progress)
                std::fprintf(stderr, "\rcamproj colorize: view %zu of %zu (%s)\033[K", v + 1,
                             views.size(), views[v].path.c_str());
            cv::Mat photo = image_io::read(views[v].path, cv::IMREAD_COLOR);
            camproj_image_view image = mat_view(photo, CAMPROJ_PIXEL_U8);
            camproj_camera &cam = views[v].camera;
            if (!cam.image_width) // the photograph gives the rendered depth image its size
                cam.image_width = uint32_t(photo.cols), cam.image_height = uint32_t(photo.rows);
            cli::check(camproj_color_accumulator_add_view(acc, uint32_t(v), &cam, &image, nullptr),
                       "view " + std::to_string(v) + " (" + views[v].path + ")");
        }
        if (progress)
            std::fputs("\r\033[K", stderr);
        std::vector<unsigned char> bgr(3 * n), status(n), visible(n);
        std::vector<uint32_t> chosen(n), seen(n);
        camproj_color_accumulator_outputs out = {};
        out.values = bgr.data(), out.count = n, out.stride = 3;
        out.views = chosen.data(), out.view_counts = seen.data();
        out.status = camproj_output_packed(status.data(), n, 1, CAMPROJ_SCALAR_UINT8);
        camproj_point_counts counts{};
        cli::check(camproj_color_accumulator_get_result(acc, &out, &counts), "the result");
        camproj_color_accumulator_stats stats{};
        cli::check(camproj_color_accumulator_get_stats(acc, &stats), "the statistics");
        camproj_color_accumulator_destroy(acc);
        acc = nullptr;
        cloud.rgb.resize(3 * n);
        for (size_t i = 0; i < n; i++) {
            cloud.rgb[3 * i] = bgr[3 * i + 2]; // OpenCV decodes to BGR
            cloud.rgb[3 * i + 1] = bgr[3 * i + 1];
            cloud.rgb[3 * i + 2] = bgr[3 * i];
            visible[i] = status[i] == CAMPROJ_POINT_OK;
        }
        cloud.extras = {{"visible", visible}, {"status", status}};
        cloud.uint_extras = {{"view", chosen}, {"view_count", seen}};
        cloud.comment = "camproj colorize: colours from " + std::to_string(views.size()) +
                        " views, " + camproj_view_choice_name(options.choice);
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
                    {"--choose", true}});
    if (args.help()) {
        std::fputs(kUsage, stdout);
        return cli::kExitOk;
    }
    const bool many = args.has("--views") || args.has("--colmap");
    if (!many && !args.positional().empty())
        throw cli::UsageError("unexpected argument \"" + args.positional()[0] + "\" (see --help)");
    if (!many && (args.has("--choose") || args.has("--images")))
        throw cli::UsageError("--choose and --images are for many views (--views or --colmap)");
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
