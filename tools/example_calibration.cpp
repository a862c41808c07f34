// camproj example: builds a camera from a real OpenCV calibration file, projects the
// calibration chessboard's corners for every view, undistorts them again, and prints what
// happened. OpenCV is used only to read the file (the library itself does not need it) and
// to show that cv::projectPoints agrees.
//
//   camproj_example [CALIBRATION.yml]
// Default: left_intrinsics.yml from Debian's opencv-doc package.
#include <camproj/camproj.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace
{

const char *kDefault = "/usr/share/doc/opencv-doc/examples/data/left_intrinsics.yml";

bool ok(camproj_status s, const char *what)
{
    if (s != CAMPROJ_OK)
        std::fprintf(stderr, "error: %s: %s (%s)\n", what, camproj_status_string(s),
                     camproj_last_error_message());
    return s == CAMPROJ_OK;
}

} // namespace

// One view on one context: the board's corners projected (pixels, status, counts), and
// the pixels `to_undistort` undistorted to ideal pixels of `intr` (with their status).
struct ViewResult {
    std::vector<double> uv, ideal;
    std::vector<unsigned char> status, ustatus;
    camproj_point_counts counts;
};

bool run_view(camproj_context *ctx, const camproj_camera &cam, const std::vector<double> &board,
              const camproj_intrinsics &intr, const std::vector<double> *to_undistort,
              ViewResult &r)
{
    const size_t n = board.size() / 3;
    r.uv.assign(2 * n, 0);
    r.ideal.assign(2 * n, 0);
    r.status.assign(n, 0);
    r.ustatus.assign(n, 0);
    camproj_input_view in = camproj_input_packed(board.data(), n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs out = {
        camproj_output_packed(r.uv.data(), n, 2, CAMPROJ_SCALAR_FLOAT64),
        {},
        camproj_output_packed(r.status.data(), n, 1, CAMPROJ_SCALAR_UINT8)};
    if (!ok(camproj_project_points(ctx, &cam, &in, &out, &r.counts), "project"))
        return false;
    const std::vector<double> &px = to_undistort ? *to_undistort : r.uv;
    camproj_input_view pin = camproj_input_packed(px.data(), n, 2, CAMPROJ_SCALAR_FLOAT64);
    camproj_undistort_options opt = {nullptr, nullptr, &intr};
    camproj_undistort_outputs uo = {
        camproj_output_packed(r.ideal.data(), n, 2, CAMPROJ_SCALAR_FLOAT64),
        camproj_output_packed(r.ustatus.data(), n, 1, CAMPROJ_SCALAR_UINT8)};
    return ok(camproj_undistort_pixels(ctx, &cam, &pin, &opt, &uo, nullptr), "undistort");
}

int main(int argc, char **argv)
{
    if (argc > 2 ||
        (argc == 2 && (std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help"))) {
        std::printf("usage: %s [CALIBRATION.yml]\n(default %s)\n", argv[0], kDefault);
        return argc > 2 ? 2 : 0;
    }
    const std::string path = argc == 2 ? argv[1] : kDefault;
    cv::FileStorage fs;
    try {
        fs.open(path, cv::FileStorage::READ);
    } catch (const cv::Exception &e) {
        std::fprintf(stderr, "error: %s: %s\n", path.c_str(), e.what());
        return 1;
    }
    if (!fs.isOpened()) {
        std::fprintf(stderr, "error: cannot open %s\n", path.c_str());
        return 1;
    }
    cv::Mat K, D, views;
    int width = 0, height = 0, board_w = 9, board_h = 6;
    double square = 1.0;
    fs["camera_matrix"] >> K;
    fs["distortion_coefficients"] >> D;
    fs["extrinsic_parameters"] >> views;
    fs["image_width"] >> width;
    fs["image_height"] >> height;
    if (!fs["board_width"].empty())
        fs["board_width"] >> board_w;
    if (!fs["board_height"].empty())
        fs["board_height"] >> board_h;
    if (!fs["square_size"].empty())
        fs["square_size"] >> square;
    if (K.rows != 3 || K.cols != 3 || D.empty() || views.cols != 6 || width <= 0 || height <= 0) {
        std::fprintf(stderr,
                     "error: %s lacks camera_matrix, distortion_coefficients, image size or "
                     "extrinsic_parameters (N x 6)\n",
                     path.c_str());
        return 1;
    }
    K.convertTo(K, CV_64F);
    D.convertTo(D, CV_64F);
    views.convertTo(views, CV_64F);
    std::vector<double> coeffs(D.begin<double>(), D.end<double>());

    camproj_mat3 km;
    for (int i = 0; i < 9; i++)
        km.m[i / 3][i % 3] = K.at<double>(i / 3, i % 3);
    camproj_intrinsics intr;
    camproj_distortion dist;
    if (!ok(camproj_intrinsics_from_matrix(km, &intr), "camera_matrix") ||
        !ok(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, coeffs.data(),
                                    static_cast<unsigned>(coeffs.size()), &dist),
            "distortion_coefficients"))
        return 1;

    std::printf("camproj %s - calibration %s\n", camproj_version_string(), path.c_str());
    std::printf("  image %dx%d, fx %.3f fy %.3f cx %.3f cy %.3f px\n", width, height, intr.fx,
                intr.fy, intr.cx, intr.cy);
    std::printf("  Brown-Conrady, %zu coefficients:", coeffs.size());
    for (double c : coeffs)
        std::printf(" %.6g", c);
    if (std::isinf(dist.valid_radius))
        std::printf(
            "\n  valid lens domain: the whole half-space in front (the model never folds back)\n");
    else
        std::printf("\n  valid lens domain: normalised radius < %.4f (%.1f degrees off axis); "
                    "beyond it the polynomial folds back\n",
                    dist.valid_radius, std::atan(dist.valid_radius) * 180.0 / M_PI);

    // The chessboard's inner corners in its own frame (z = 0), square size from the file.
    std::vector<double> board;
    for (int r = 0; r < board_h; r++)
        for (int c = 0; c < board_w; c++) {
            board.push_back(c * square);
            board.push_back(r * square);
            board.push_back(0.0);
        }
    const size_t n = board.size() / 3;

    camproj_context *ctx = nullptr;
    if (!ok(camproj_context_create(nullptr, &ctx), "context"))
        return 1;
    std::printf("  backend: %s on %s\n\n", camproj_backend_name(camproj_context_backend(ctx)),
                camproj_context_device_name(ctx));
    std::printf("  view  corners in image   first corner (u, v)       vs cv::projectPoints   "
                "undistort round trip\n");

    double worst_cv = 0, worst_trip = 0;
    // Every view's camera and CPU results, to run the same work on the GPU afterwards.
    std::vector<camproj_camera> cams;
    std::vector<ViewResult> cpu;
    for (int v = 0; v < views.rows; v++) {
        camproj_vec3 rvec = {views.at<double>(v, 0), views.at<double>(v, 1),
                             views.at<double>(v, 2)};
        camproj_vec3 tvec = {views.at<double>(v, 3), views.at<double>(v, 4),
                             views.at<double>(v, 5)};
        camproj_extrinsics ext;
        camproj_camera cam;
        if (!ok(camproj_extrinsics_from_rvec_tvec(rvec, tvec, &ext), "extrinsics") ||
            !ok(camproj_camera_init_perspective(&intr, &ext, &dist, static_cast<uint32_t>(width),
                                                static_cast<uint32_t>(height), &cam),
                "camera"))
            return 1;
        // The corners projected, and those pixels undistorted again.
        ViewResult r;
        if (!run_view(ctx, cam, board, intr, nullptr, r))
            return 1;
        const std::vector<double> &uv = r.uv, &ideal = r.ideal;

        // The same corners through OpenCV.
        cv::Mat obj(static_cast<int>(n), 1, CV_64FC3, board.data()), cv_uv;
        cv::Mat rv = (cv::Mat_<double>(3, 1) << rvec.x, rvec.y, rvec.z);
        cv::Mat tv = (cv::Mat_<double>(3, 1) << tvec.x, tvec.y, tvec.z);
        cv::projectPoints(obj, rv, tv, K, D, cv_uv);
        double dcv = 0;
        for (size_t i = 0; i < n; i++) {
            cv::Vec2d c = cv_uv.at<cv::Vec2d>(static_cast<int>(i));
            dcv = std::max(dcv, std::hypot(uv[2 * i] - c[0], uv[2 * i + 1] - c[1]));
        }

        // The ideal (distortion-free) pixels, compared with projecting without the lens.
        camproj_camera pinhole = cam;
        pinhole.distortion = camproj_distortion_none();
        double trip = 0;
        for (size_t i = 0; i < n; i++) {
            camproj_vec2 px;
            camproj_point_status ps;
            if (!ok(camproj_project_point(&pinhole,
                                          {board[3 * i], board[3 * i + 1], board[3 * i + 2]}, &px,
                                          nullptr, &ps),
                    "pinhole"))
                return 1;
            if (r.ustatus[i] == CAMPROJ_POINT_OK)
                trip = std::max(trip, std::hypot(ideal[2 * i] - px.x, ideal[2 * i + 1] - px.y));
        }
        worst_cv = std::max(worst_cv, dcv);
        worst_trip = std::max(worst_trip, trip);
        cams.push_back(cam);
        cpu.push_back(r);
        std::printf(
            "  %4d  %6zu of %-6zu     (%8.3f, %8.3f) %s    max %.2e px         max %.2e px\n", v,
            r.counts.counts[CAMPROJ_POINT_OK], n, uv[0], uv[1],
            camproj_point_status_name(static_cast<camproj_point_status>(r.status[0])), dcv, trip);
    }
    std::printf(
        "\n  all views: camproj vs cv::projectPoints %.2e px, distort -> undistort %.2e px\n",
        worst_cv, worst_trip);
    camproj_context_destroy(ctx);

    // The same projections and undistortions on the Vulkan backend (float32 kernels), judged
    // by the CPU reference. Skipped, with the reason, where there is no Vulkan device.
    camproj_context_params vp = camproj_context_params_default();
    vp.backend = CAMPROJ_BACKEND_VULKAN;
    camproj_context *gpu = nullptr;
    if (camproj_context_create(&vp, &gpu) != CAMPROJ_OK) {
        std::printf("  vulkan: not run (%s)\n", camproj_last_error_message());
        return 0;
    }
    double gpu_px = 0, gpu_ideal = 0;
    size_t status_diff = 0;
    for (size_t v = 0; v < cams.size(); v++) {
        // The GPU undistorts the CPU's pixels, so both undistortions start from the same input.
        ViewResult g;
        if (!run_view(gpu, cams[v], board, intr, &cpu[v].uv, g))
            return 1;
        for (size_t i = 0; i < n; i++) {
            if (g.status[i] != cpu[v].status[i]) {
                status_diff++;
                continue;
            }
            if (g.status[i] == CAMPROJ_POINT_OK) {
                const ViewResult &c = cpu[v];
                gpu_px = std::max(gpu_px, std::hypot(g.uv[2 * i] - c.uv[2 * i],
                                                     g.uv[2 * i + 1] - c.uv[2 * i + 1]));
                gpu_ideal =
                    std::max(gpu_ideal, std::hypot(g.ideal[2 * i] - c.ideal[2 * i],
                                                   g.ideal[2 * i + 1] - c.ideal[2 * i + 1]));
            }
        }
    }
    std::printf("  vulkan on %s: projection vs cpu %.2e px, undistortion vs cpu %.2e px, "
                "%zu status differences\n",
                camproj_context_device_name(gpu), gpu_px, gpu_ideal, status_diff);
    camproj_context_destroy(gpu);
    return status_diff == 0 ? 0 : 1;
}
