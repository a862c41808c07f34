// camproj project: 3D points to pixels through a calibrated camera.
#include <camproj/camproj.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <algorithm>
#include <cstring>

#include "cli.h"
#include "commands.h"
#include "image_io.h"
#include "mat_view.h"
#include "paths.h"
#include "points_io.h"

namespace
{

const char *kUsage =
    "usage: camproj project --calib FILE [--view N | --rvec X,Y,Z --tvec X,Y,Z]\n"
    "                       [--points FILE|- | --board] [--undistorted [--alpha A | --balance B]]\n"
    "                       [--backend auto|cpu|vulkan] [-o FILE|-]\n"
    "                       [--overlay IMAGE -O OUT.png] [--depth OUT.png|OUT.tiff\n"
    "                       [--splat R] [--min-depth D] [--max-depth D] [--index OUT.tiff]]\n\n"
    "Projects 3D points (world frame) to pixels.\n\n"
    "  --view N       the pose of row N (0-based) of the file's extrinsic_parameters\n"
    "  --rvec, --tvec an OpenCV world-to-camera pose; with neither option, the identity\n"
    "  --points FILE  PLY (ascii or binary_little_endian, x/y/z properties) or text/CSV with\n"
    "                 one point per line, \"x y z\" or \"x,y,z\"; - reads standard input\n"
    "  --board        the calibration target's inner corners (board_width x board_height,\n"
    "                 square_size from the calibration file, on z = 0, OpenCV's order)\n"
    "  --undistorted  project onto the image `camproj undistort` makes with the same\n"
    "                 --alpha / --balance: the new camera matrix, no distortion\n"
    "  -o FILE        u,v,depth,status per point in input order: CSV (the default, also on\n"
    "                 standard output when no picture is asked for), .ply, or .raw (float32\n"
    "                 u, v, depth); status is ok, behind_camera, nonfinite, out_of_domain\n"
    "                 or outside_image, and u, v are nan unless ok or outside_image\n"
    "  --overlay IMAGE -O OUT.png  draws the points (the board's corners as OpenCV does) on IMAGE\n"
    "  --depth OUT    a depth image of the camera's size keeping the nearest point per pixel\n"
    "                 (camproj_render_depth, on the chosen backend): .png 16-bit millimetres\n"
    "                 (world units taken as metres; points beyond 65.535 m leave their pixel\n"
    "                 empty), .tif/.tiff float world units; 0 where no point lands\n"
    "  --splat R      each point fills the (2R+1)x(2R+1) pixels around its own (R <= 64)\n"
    "  --min-depth D, --max-depth D  only points with camera-frame z in [D, D] write\n"
    "                 (defaults: above 0, no limit)\n"
    "  --index OUT    a .tif/.tiff of 32-bit integers: per pixel, the 0-based input index of\n"
    "                 the point that won it, -1 where none did\n";

std::vector<double> board_points(const camproj_calibration &c, const std::string &path)
{
    if (!c.board_width || !c.board_height || !(c.square_size > 0))
        throw cli::Failure(path +
                           ": --board needs board_width, board_height and square_size in the file");
    std::vector<double> xyz;
    for (uint32_t i = 0; i < c.board_height; i++)
        for (uint32_t j = 0; j < c.board_width; j++) {
            xyz.push_back(j * c.square_size);
            xyz.push_back(i * c.square_size);
            xyz.push_back(0.0);
        }
    return xyz;
}

// Depth images larger than this (2^28 pixels, 1 GiB of float) are refused up front.
constexpr unsigned long long kMaxDepthPixels = 1ull << 28;

struct DepthRequest {
    std::string path, index_path;
    camproj_depth_options options = camproj_depth_options_default();
};

void write_depth(camproj_context *ctx, const camproj_camera &camera, const camproj_input_view &in,
                 const DepthRequest &r)
{
    const int width = int(camera.image_width), height = int(camera.image_height);
    bool png = has_extension(r.path, ".png");
    cv::Mat depth(height, width, png ? CV_16U : CV_32F), index;
    camproj_depth_outputs out = {mat_view(depth, png ? CAMPROJ_PIXEL_U16 : CAMPROJ_PIXEL_F32), {},
                                 {}};
    if (!r.index_path.empty()) {
        // OpenCV writes signed 32-bit TIFFs: CAMPROJ_DEPTH_NO_POINT reads back as -1.
        index.create(height, width, CV_32S);
        out.index = mat_view(index, CAMPROJ_PIXEL_U32);
    }
    cli::check(camproj_render_depth(ctx, &camera, &in, &r.options, &out, nullptr),
               "rendering the depth image");
    image_io::write(r.path, depth, "the depth image");
    if (!r.index_path.empty())
        image_io::write(r.index_path, index, "the index image");
}

void write_overlay(const std::string &image, const std::string &path, const points_io::Projected &p,
                   const camproj_calibration &c, bool board, const camproj_camera &camera)
{
    cv::Mat img = image_io::read(image, cv::IMREAD_COLOR);
    if (camera.image_width &&
        (uint32_t(img.cols) != camera.image_width || uint32_t(img.rows) != camera.image_height))
        throw cli::Failure(image + ": the image is " + std::to_string(img.cols) + "x" +
                           std::to_string(img.rows) + " but the camera's images are " +
                           std::to_string(camera.image_width) + "x" +
                           std::to_string(camera.image_height));
    size_t n = p.status.size();
    if (board) {
        std::vector<cv::Point2f> corners;
        bool all = true;
        for (size_t i = 0; i < n; i++) {
            all &= p.status[i] == CAMPROJ_POINT_OK;
            corners.emplace_back(float(p.uv[2 * i]), float(p.uv[2 * i + 1]));
        }
        if (all)
            cv::drawChessboardCorners(img, cv::Size(int(c.board_width), int(c.board_height)),
                                      corners, true);
    }
    if (!board || n == 0 || std::any_of(p.status.begin(), p.status.end(), [](unsigned char s) {
            return s != CAMPROJ_POINT_OK;
        })) {
        for (size_t i = 0; i < n; i++)
            if (p.status[i] == CAMPROJ_POINT_OK)
                cv::circle(img, cv::Point2d(p.uv[2 * i], p.uv[2 * i + 1]), 2, cv::Scalar(0, 255, 0),
                           cv::FILLED, cv::LINE_AA);
    }
    image_io::write(path, img, "the overlay");
}

} // namespace

int cmd_project(int argc, char **argv)
{
    cli::Args args(argc, argv,
                   {{"--calib", true},
                    {"--view", true},
                    {"--rvec", true},
                    {"--tvec", true},
                    {"--backend", true},
                    {"--points", true},
                    {"--board", false},
                    {"--undistorted", false},
                    {"--alpha", true},
                    {"--balance", true},
                    {"-o", true},
                    {"--overlay", true},
                    {"-O", true},
                    {"--depth", true},
                    {"--splat", true},
                    {"--min-depth", true},
                    {"--max-depth", true},
                    {"--index", true}});
    if (args.help()) {
        std::fputs(kUsage, stdout);
        return cli::kExitOk;
    }
    if (!args.positional().empty())
        throw cli::UsageError("unexpected argument \"" + args.positional()[0] + "\" (see --help)");
    if (!args.has("--calib"))
        throw cli::UsageError("--calib FILE is required (see --help)");
    if (args.has("--points") == args.has("--board"))
        throw cli::UsageError("give either --points FILE (- for standard input) or --board");
    if (args.has("--overlay") != args.has("-O"))
        throw cli::UsageError("--overlay IMAGE and -O OUT.png go together");
    if ((args.has("--alpha") || args.has("--balance")) && !args.has("--undistorted"))
        throw cli::UsageError("--alpha and --balance choose the camera of --undistorted");
    if (args.has("--depth") && !has_extension(args.get("--depth"), ".png") &&
        !has_extension(args.get("--depth"), ".tif") && !has_extension(args.get("--depth"), ".tiff"))
        throw cli::UsageError("--depth: expected a .png or .tif/.tiff file name");
    for (const char *option : {"--splat", "--min-depth", "--max-depth", "--index"})
        if (args.has(option) && !args.has("--depth"))
            throw cli::UsageError(std::string(option) + " shapes the image of --depth OUT");
    if (args.has("--index") && !has_extension(args.get("--index"), ".tif") &&
        !has_extension(args.get("--index"), ".tiff"))
        throw cli::UsageError("--index: expected a .tif/.tiff file name");
    DepthRequest depth_request;
    if (args.has("--depth")) {
        depth_request.path = args.get("--depth");
        depth_request.index_path = args.get("--index");
        if (args.has("--splat"))
            depth_request.options.splat_radius =
                uint32_t(cli::parse_integer(args.get("--splat"), "--splat", 0, 64));
        if (args.has("--min-depth"))
            depth_request.options.min_depth = cli::parse_number(args.get("--min-depth"), "--min-depth");
        if (args.has("--max-depth"))
            depth_request.options.max_depth = cli::parse_number(args.get("--max-depth"), "--max-depth");
        if (args.has("--max-depth") &&
            !(depth_request.options.max_depth > depth_request.options.min_depth))
            throw cli::UsageError("--max-depth must be above --min-depth (default 0)");
    }
    // No output may replace a file the command reads (or another output).
    const std::vector<cli::Input> inputs = {{args.get("--calib"), "the calibration"},
                                            {args.get("--points"), "the points file"},
                                            {args.get("--overlay"), "the overlay's image"}};
    for (const char *output : {"-o", "-O", "--depth", "--index"})
        if (args.has(output))
            cli::refuse_overwriting_inputs(args.get(output), inputs);
    std::vector<cli::Output> outputs;
    for (const char *output : {"-o", "-O", "--depth", "--index"})
        if (args.has(output))
            outputs.push_back({args.get(output), output});
    cli::refuse_shared_outputs(outputs);
    cli::NewCamera choice = cli::parse_new_camera(args);
    camproj_backend backend = cli::parse_backend(args.get("--backend", "auto"));
    const cli::PoseChoice pose = cli::parse_pose(args);
    cli::Calibration cal(args.get("--calib"));
    const camproj_calibration &c = cal.get();
    camproj_camera camera = cli::posed_camera(cal, pose);
    if (args.has("--undistorted")) {
        camera.intrinsics = cli::new_intrinsics(camera, choice);
        camera.distortion = camproj_distortion_none();
    }

    std::vector<double> xyz;
    bool board = args.has("--board");
    if (board) {
        xyz = board_points(c, cal.path());
    } else {
        std::string error;
        if (!points_io::read_file(args.get("--points"), xyz, error))
            throw cli::Failure(error);
    }
    size_t n = xyz.size() / 3;
    points_io::Projected p;
    p.uv.resize(2 * n);
    p.depth.resize(n);
    p.status.resize(n);
    cli::Context ctx = cli::make_context(backend);
    camproj_input_view in = camproj_input_packed(xyz.data(), n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs out = {
        camproj_output_packed(p.uv.data(), n, 2, CAMPROJ_SCALAR_FLOAT64),
        camproj_output_packed(p.depth.data(), n, 1, CAMPROJ_SCALAR_FLOAT64),
        camproj_output_packed(p.status.data(), n, 1, CAMPROJ_SCALAR_UINT8)};
    camproj_point_counts counts;
    if (n > 0)
        cli::check(camproj_project_points(ctx.get(), &camera, &in, &out, &counts), "projecting");
    else
        counts = camproj_point_counts{};

    bool pictures = args.has("--overlay") || args.has("--depth");
    if (args.has("-o") || !pictures) {
        std::string path = args.get("-o", "-");
        std::string error;
        if (!points_io::write(path, points_io::format_from_path(path), p, error))
            throw cli::Failure(error);
    }
    if (args.has("--overlay"))
        write_overlay(args.get("--overlay"), args.get("-O"), p, c, board, camera);
    if (args.has("--depth")) {
        if (!camera.image_width)
            throw cli::Failure(cal.path() + ": --depth needs the calibration's image size");
        // The file decides the size: check it before anything is allocated for it.
        const unsigned long long pixels =
            (unsigned long long)camera.image_width * camera.image_height;
        if (pixels > kMaxDepthPixels)
            throw cli::Failure(cal.path() + ": --depth: the calibration's image size " +
                               std::to_string(camera.image_width) + "x" +
                               std::to_string(camera.image_height) + " is larger than " +
                               std::to_string(kMaxDepthPixels) + " pixels");
        write_depth(ctx.get(), camera, in, depth_request);
    }
    // Every status a projection can give, in the library's order and with its names.
    std::string summary;
    for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++) {
        if (s == CAMPROJ_POINT_NOT_CONVERGED || s == CAMPROJ_POINT_OCCLUDED ||
            s == CAMPROJ_POINT_NO_DEPTH)
            continue; // only solvers and depth images give these
        summary += (summary.empty() ? "" : ", ") + std::to_string(counts.counts[s]) + " " +
                   camproj_point_status_name(static_cast<camproj_point_status>(s));
    }
    std::fprintf(stderr, "camproj project: %zu points (%s backend): %s\n", n,
                 camproj_backend_name(camproj_context_backend(ctx.get())), summary.c_str());
    return cli::kExitOk;
}
