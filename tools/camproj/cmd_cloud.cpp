// camproj cloud: a depth image back to a point cloud, through the lens.
#include <camproj/camproj.h>

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli.h"
#include "commands.h"
#include "image_io.h"
#include "mat_view.h"
#include "paths.h"
#include "points_io.h"

namespace
{

const char *kUsage =
    "usage: camproj cloud --calib FILE [--view N | --rvec X,Y,Z --tvec X,Y,Z]\n"
    "                     --depth DEPTH.png|DEPTH.tiff [--scale S] [--image RGB]\n"
    "                     [--frame world|camera] [--backend auto|cpu|vulkan] -o CLOUD.ply\n\n"
    "Turns every pixel of a depth image (camera-frame z per pixel, as `camproj project\n"
    "--depth` writes it) into the point it saw, through the calibrated lens\n"
    "(camproj_depth_to_points): X_c = depth * the pixel's ray.\n\n"
    "  --view N, --rvec/--tvec  the camera's pose, as in `camproj project`\n"
    "  --depth FILE    16-bit PNG (depth * S, 0 for none) or float TIFF (world units, 0 or\n"
    "                  nan for none), of the calibration's image size\n"
    "  --scale S       units per metre (world unit) of a 16-bit PNG (default 1000: mm)\n"
    "  --image RGB     an image aligned with the depth image: each point takes its pixel\n"
    "  --frame F       world (through the pose, the default) or camera\n"
    "  -o OUT.ply      binary PLY of the pixels with a depth: x, y, z (and red, green, blue)\n";

struct RaysDeleter {
    void operator()(camproj_depth_rays *r) const
    {
        camproj_depth_rays_destroy(r);
    }
};

} // namespace

int cmd_cloud(int argc, char **argv)
{
    cli::Args args(argc, argv,
                   {{"--calib", true},
                    {"--view", true},
                    {"--rvec", true},
                    {"--tvec", true},
                    {"--depth", true},
                    {"--scale", true},
                    {"--image", true},
                    {"--frame", true},
                    {"--backend", true},
                    {"-o", true}});
    if (args.help()) {
        std::fputs(kUsage, stdout);
        return cli::kExitOk;
    }
    if (!args.positional().empty())
        throw cli::UsageError("unexpected argument \"" + args.positional()[0] + "\" (see --help)");
    for (const char *required : {"--calib", "--depth", "-o"})
        if (!args.has(required))
            throw cli::UsageError(std::string(required) + " is required (see --help)");
    const std::string depth_path = args.get("--depth");
    const bool png = has_extension(depth_path, ".png");
    if (!png && !has_extension(depth_path, ".tif") && !has_extension(depth_path, ".tiff"))
        throw cli::UsageError("--depth: expected a .png or .tif/.tiff file name");
    camproj_cloud_options options = camproj_cloud_options_default();
    if (args.has("--scale")) {
        if (!png)
            throw cli::UsageError("--scale reads a 16-bit PNG; a TIFF holds world units");
        options.units_per_metre = cli::parse_number(args.get("--scale"), "--scale");
        if (!(options.units_per_metre > 0))
            throw cli::UsageError("--scale must be positive");
    }
    options.frame = cli::parse_choice<camproj_cloud_frame>(
        args.get("--frame", "world"), "--frame",
        {{"world", CAMPROJ_FRAME_WORLD}, {"camera", CAMPROJ_FRAME_CAMERA}});
    camproj_backend backend = cli::parse_backend(args.get("--backend", "auto"));
    const cli::PoseChoice pose = cli::parse_pose(args);
    cli::refuse_overwriting_inputs(args.get("-o"), {{args.get("--calib"), "the calibration"},
                                                    {depth_path, "the depth image"},
                                                    {args.get("--image"), "the image"}});

    cli::Calibration cal(args.get("--calib"));
    camproj_camera camera = cli::posed_camera(cal, pose);
    cv::Mat depth = image_io::read(depth_path, cv::IMREAD_UNCHANGED);
    if (depth.channels() != 1 || depth.depth() != (png ? CV_16U : CV_32F))
        throw cli::Failure(depth_path + (png ? ": expected a 16-bit single-channel PNG"
                                             : ": expected a float single-channel TIFF"));
    auto size_of = [](const cv::Mat &m) {
        return std::to_string(m.cols) + "x" + std::to_string(m.rows);
    };
    if (camera.image_width &&
        (uint32_t(depth.cols) != camera.image_width || uint32_t(depth.rows) != camera.image_height))
        throw cli::Failure(depth_path + ": the depth image is " + size_of(depth) +
                           " but the camera's images are " + std::to_string(camera.image_width) +
                           "x" + std::to_string(camera.image_height));
    camera.image_width = uint32_t(depth.cols), camera.image_height = uint32_t(depth.rows);
    cv::Mat color;
    if (args.has("--image")) {
        color = image_io::read(args.get("--image"), cv::IMREAD_COLOR);
        if (color.size() != depth.size())
            throw cli::Failure(args.get("--image") + ": the image is " + size_of(color) +
                               ", the depth image " + size_of(depth));
    }

    cli::Context ctx = cli::make_context(backend);
    camproj_depth_rays *raw = nullptr;
    cli::check(camproj_depth_rays_create(ctx.get(), &camera, nullptr, &raw),
               "computing the pixels' rays");
    std::unique_ptr<camproj_depth_rays, RaysDeleter> rays(raw);
    const size_t n = size_t(depth.cols) * size_t(depth.rows);
    std::vector<double> xyz(3 * n);
    std::vector<unsigned char> status(n), bgr(color.empty() ? 0 : 3 * n);
    camproj_cloud_outputs out = {camproj_output_packed(xyz.data(), n, 3, CAMPROJ_SCALAR_FLOAT64),
                                 camproj_output_packed(status.data(), n, 1, CAMPROJ_SCALAR_UINT8),
                                 color.empty() ? nullptr : bgr.data(), bgr.size() / 3, 3};
    camproj_image_view dv = mat_view(depth, png ? CAMPROJ_PIXEL_U16 : CAMPROJ_PIXEL_F32);
    camproj_image_view cv_view = mat_view(color, CAMPROJ_PIXEL_U8);
    camproj_point_counts counts{};
    cli::check(camproj_depth_to_points(ctx.get(), rays.get(), &dv, color.empty() ? nullptr : &cv_view,
                                       &options, &out, &counts),
               "turning the depth image into points");
    points_io::Cloud cloud;
    for (size_t i = 0; i < n; i++) {
        if (status[i] != CAMPROJ_POINT_OK)
            continue;
        cloud.xyz.insert(cloud.xyz.end(), {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]});
        if (!color.empty())
            cloud.rgb.insert(cloud.rgb.end(), {bgr[3 * i + 2], bgr[3 * i + 1], bgr[3 * i]});
    }
    cloud.comment = "camproj cloud: from " + depth_path;
    std::string error;
    if (!points_io::write_cloud(args.get("-o"), cloud, error))
        throw cli::Failure(error);
    std::fprintf(stderr,
                 "camproj cloud: %zu pixels (%s backend): %zu points, %zu without depth, %zu "
                 "outside the lens's domain or not converged\n",
                 n, camproj_backend_name(camproj_context_backend(ctx.get())),
                 counts.counts[CAMPROJ_POINT_OK], counts.counts[CAMPROJ_POINT_NO_DEPTH],
                 counts.counts[CAMPROJ_POINT_OUT_OF_DOMAIN] + counts.counts[CAMPROJ_POINT_NOT_CONVERGED] +
                     counts.counts[CAMPROJ_POINT_NONFINITE]);
    return cli::kExitOk;
}
