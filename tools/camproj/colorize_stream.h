// camproj colorize --stream: a cloud in a binary PLY file coloured from many views a part
// at a time, so that memory holds one part and one depth image per view whatever the
// file's size (camproj_color_accumulator_render_depth, decision record 0018); and the
// coloured cloud both ways of `camproj colorize` write.
#pragma once

#include <camproj/camproj.h>

#include <cstddef>
#include <string>
#include <vector>

#include "points_io.h"

// One posed photograph of a multi-view run.
struct PosedPhoto {
    camproj_camera camera;
    std::string path;
};

// The accumulator's result as `camproj colorize` writes it, for the points `xyz` (moved
// in): red, green, blue (from OpenCV's BGR), visible, status, view and view_count. Sets
// `counts` and `stats` from the accumulator. Throws cli::Failure.
points_io::Cloud coloured_cloud(const camproj_color_accumulator *acc, std::vector<double> xyz,
                                camproj_point_counts &counts,
                                camproj_color_accumulator_stats &stats);

struct StreamTotals {
    size_t points = 0;
    camproj_point_counts counts{};
    camproj_color_accumulator_stats stats{}; // summed over the parts
};

// Colours the points of `points_path` (binary little-endian PLY; with the frontal choice
// it has nx, ny, nz) from `views`, `part_points` points at a time, in two passes over the
// file: every part rendered into each view's depth image, then each part coloured and
// appended to `out_path`, which is then the file the whole cloud in memory gives, byte for
// byte (with `comment`). Photographs are read when a part meets their view, and kept
// while the next part needs them. `progress`: a progress line on standard error. Throws
// cli::Failure.
StreamTotals colorize_stream(camproj_context *ctx, const std::string &points_path,
                             const std::string &out_path, std::vector<PosedPhoto> &views,
                             const camproj_color_accumulator_options &options, size_t part_points,
                             const std::string &comment, bool progress);
