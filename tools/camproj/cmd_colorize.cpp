// camproj colorize: the colour of each point of a cloud from a photograph, occlusion-aware.
#include <camproj/camproj.h>

#include <opencv2/imgcodecs.hpp>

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
    "                        --points CLOUD --image PHOTO -o COLOURED.ply\n"
    "                        [--interp nearest|linear|cubic] [--all] [--tolerance T]\n"
    "                        [--relative-tolerance R] [--splat R] [--backend auto|cpu|vulkan]\n\n"
    "Colours each point of a cloud (world frame) with the photograph's pixel at its\n"
    "projection (camproj_sample_colors). A point another surface of the cloud hides is not\n"
    "coloured: the cloud is rendered into a depth image first, and a point whose depth is\n"
    "behind its pixel's by more than the tolerance is occluded.\n\n"
    "  --view N, --rvec/--tvec  the camera's pose, as in `camproj project`\n"
    "  --points CLOUD  PLY (x/y/z properties) or text/CSV \"x y z\" per line\n"
    "  --image PHOTO   the photograph, of the calibration's image size\n"
    "  -o OUT.ply      binary PLY: x, y, z, red, green, blue, visible (1 coloured, 0 not:\n"
    "                  its colour is black) and status (0 ok, 1 behind_camera, 2 nonfinite,\n"
    "                  3 out_of_domain, 5 outside_image, 6 occluded), in input order\n"
    "  --interp        how the photograph is sampled (default linear)\n"
    "  --all           colour hidden points too (no occlusion test)\n"
    "  --tolerance T   how far behind the nearest surface a point still counts as visible, in\n"
    "                  world units (default 0.01)\n"
    "  --relative-tolerance R  plus this fraction of the surface's depth (default 0.01)\n"
    "  --splat R       each point of the depth image covers (2R+1)^2 pixels, so that a sparse\n"
    "                  cloud's near surfaces hide what lies behind their gaps (default 1)\n";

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
                    {"--backend", true}});
    if (args.help()) {
        std::fputs(kUsage, stdout);
        return cli::kExitOk;
    }
    if (!args.positional().empty())
        throw cli::UsageError("unexpected argument \"" + args.positional()[0] + "\" (see --help)");
    for (const char *required : {"--calib", "--points", "--image", "-o"})
        if (!args.has(required))
            throw cli::UsageError(std::string(required) + " is required (see --help)");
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
