// Colour from many views (camproj/color_accumulator.h): a ground of 200 m x 200 m in
// cells of 5 m (each cell's 250 points consecutive, as a tiled map is), seen from above by
// 100 cameras on a 10 x 10 grid, each seeing about 5% of it; the accumulator with tiles of
// one cell against the same run with one tile for the whole cloud, which tests every point
// in every view.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "harness.h"

namespace
{

constexpr int kCells = 40, kPerCell = 250, kGrid = 10, kWidth = 320, kHeight = 240;
constexpr double kCellMetres = 5.0;

camproj_camera view_camera(double x, double y)
{
    // Looking straight down from 30 m: camera x along world x, y along world -y.
    camproj_extrinsics e = camproj_extrinsics_identity();
    e.R.m[1][1] = -1.0, e.R.m[2][2] = -1.0;
    e.t = {-x, y, 30.0};
    camproj_intrinsics k;
    check(camproj_intrinsics_from_pixels(185.0, 185.0, 0.0, 159.5, 119.5, &k), "intrinsics");
    const double d[5] = {-0.1, 0.02, 0.0, 0.0, 0.0};
    camproj_distortion lens;
    check(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, d, 5, &lens), "lens");
    camproj_camera cam;
    check(camproj_camera_init_perspective(&k, &e, &lens, kWidth, kHeight, &cam), "camera");
    return cam;
}

double now_ms()
{
    return std::chrono::duration<double, std::milli>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

} // namespace

void bench_color_views(camproj_context *cpu, int repeats, const Report &report)
{
    const size_t n = size_t(kCells) * kCells * kPerCell;
    std::vector<float> xyz(3 * n);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    size_t k = 0;
    for (int cy = 0; cy < kCells; cy++)
        for (int cx = 0; cx < kCells; cx++)
            for (int j = 0; j < kPerCell; j++, k++) {
                xyz[3 * k] = float((cx + unit(rng)) * kCellMetres);
                xyz[3 * k + 1] = float((cy + unit(rng)) * kCellMetres);
                xyz[3 * k + 2] = 0.05f * unit(rng);
            }
    std::vector<camproj_camera> cams;
    for (int gy = 0; gy < kGrid; gy++)
        for (int gx = 0; gx < kGrid; gx++)
            cams.push_back(view_camera(10.0 + 20.0 * gx, 10.0 + 20.0 * gy));
    std::vector<unsigned char> photo(size_t(kWidth) * kHeight * 3);
    for (auto &p : photo)
        p = static_cast<unsigned char>(rng());
    camproj_image_view image = {photo.data(),       kWidth, kHeight,
                                size_t(kWidth) * 3, 3,      CAMPROJ_PIXEL_U8};
    camproj_input_view in = camproj_input_packed(xyz.data(), n, 3, CAMPROJ_SCALAR_FLOAT32);
    std::vector<unsigned char> rgb(3 * n);
    std::vector<uint32_t> seen(n);
    const std::string bench_case =
        "colour from 100 views, " + std::to_string(n) + " points, 320x240 rgb8, each view ~5%";
    report.note("%zu points coloured from 100 posed 320x240 photographs (nearest, "
                "occlusion-aware), each seeing about 5%% of the cloud:\n",
                n);
    auto run = [&](size_t tile_points, camproj_color_accumulator_stats &stats) {
        camproj_color_accumulator_options o = camproj_color_accumulator_options_default();
        o.visibility.relative_tolerance = 0.01;
        o.tile_points = tile_points;
        camproj_color_accumulator *acc = nullptr;
        check(camproj_color_accumulator_create(cpu, &in, CAMPROJ_PIXEL_U8, 3, &o, &acc),
              "accumulator");
        for (size_t v = 0; v < cams.size(); v++)
            check(camproj_color_accumulator_add_view(acc, uint32_t(v), &cams[v], &image, nullptr),
                  "add view");
        camproj_color_accumulator_outputs out = {};
        out.values = rgb.data(), out.count = n, out.stride = 3, out.view_counts = seen.data();
        check(camproj_color_accumulator_get_result(acc, &out, nullptr), "result");
        check(camproj_color_accumulator_get_stats(acc, &stats), "stats");
        camproj_color_accumulator_destroy(acc);
    };
    camproj_color_accumulator_stats tiled = {}, whole = {};
    // The two runs in pairs, one after the other, so that both see the same machine (a
    // shared one's speed drifts over seconds): their medians, and the median of the pairs'
    // ratios. Every point in every view is 5 to 10 times the work: at most 5 pairs.
    const int pairs = std::max(3, std::min(repeats, 5));
    std::vector<double> tiled_ms, whole_ms, shares;
    run(kPerCell, tiled), run(n, whole); // warm-up
    for (int r = 0; r < pairs; r++) {
        const double t0 = now_ms();
        run(kPerCell, tiled);
        const double t1 = now_ms();
        run(n, whole);
        const double t2 = now_ms();
        tiled_ms.push_back(t1 - t0), whole_ms.push_back(t2 - t1);
        shares.push_back((t1 - t0) / (t2 - t1));
    }
    auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
    };
    const double t_tiled = median(tiled_ms), t_whole = median(whole_ms), share = median(shares);
    const double views_mpts = double(n) * double(cams.size()) / 1e6;
    double in_image = 0;
    for (uint32_t v : seen)
        in_image += v;
    report.note("  %.1f%% of point-views are seen (in the image, not occluded)\n",
                100.0 * in_image / (double(n) * double(cams.size())));
    report.result(bench_case, "camproj color_accumulator, cpu, every point in every view", t_whole,
                  views_mpts / (t_whole / 1e3), "Mpt*view/s",
                  fmt("%.0f%% of point-views tested",
                      100.0 * double(whole.points_tested) / (double(n) * double(cams.size()))));
    report.result(bench_case, "camproj color_accumulator, cpu, tiles of one 5 m cell", t_tiled,
                  views_mpts / (t_tiled / 1e3), "Mpt*view/s",
                  fmt("%.1f%% of point-views tested; %.1f%% of the time of every point; a "
                      "tested point-view costs %.1fx the mean of every point's",
                      100.0 * double(tiled.points_tested) / (double(n) * double(cams.size())),
                      100.0 * share,
                      share * double(n) * double(cams.size()) / double(tiled.points_tested)));
}
