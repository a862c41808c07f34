// What a calibration's lens does, in numbers: the figures camproj inspect draws and prints,
// computed with the library (its maps, its solver, its projection) for one camera.
#pragma once

#include <camproj/camproj.h>

#include <string>
#include <vector>

#include "report_canvas.h"

namespace inspect
{

using report::Point;
using Polyline = std::vector<Point>;

// An undistortion map sampled on a regular grid of the image: every pixel up to 4
// megapixels, beyond that every `stride`-th pixel each way (share_stride()), so that the
// report's memory stays bounded for any sensor. Sample (i, j) is pixel (pixel(i), pixel(j)).
struct SampledMap {
    uint32_t stride = 1, width = 0, height = 0;
    double offset = 0;           // (stride - 1) / 2: each sample the centre of its block
    std::vector<float> x, y;     // where the lens puts each sample on the sensor, row-major
    std::vector<uint8_t> status; // camproj_point_status per sample
    double pixel(uint32_t i) const
    {
        return stride * double(i) + offset;
    }
};

// The undistortion map of the calibrated camera (new intrinsics = the calibrated ones, as
// cv::undistort): for each pixel q of the undistorted image, where the lens puts it on the
// sensor. Its displacement |map(q) - q| is how far the lens moves the ideal image there.
struct DisplacementField {
    SampledMap map;
    double max = 0;         // pixels, over the samples whose status is OK
    Point max_at{};         // the pixel q where it is largest
    double mean = 0;        // pixels
    double valid_share = 0; // of the samples whose status is OK
    // |map(q) - q| at sample (i, j); NaN where the status is not OK.
    double sample_magnitude(uint32_t i, uint32_t j) const;
    // map(q) - q at the sample nearest pixel (u, v); false where its status is not OK.
    bool at(double u, double v, Point *displacement) const;
};

// An undistorted image of the sensor's size: cv::getOptimalNewCameraMatrix's
// (camproj_new_intrinsics_alpha) for one alpha, or cv::fisheye's
// (camproj_new_intrinsics_balance) for one balance.
struct UndistortedImage {
    std::string rule; // "alpha" or "balance"
    double value = 0;
    std::string error; // why the lens has no such image (empty when it has)
    camproj_intrinsics intrinsics{};
    std::vector<Polyline> outline; // its border drawn on the sensor (sensor pixels)
    // The share of the sensor's pixels whose undistorted position falls inside it (what
    // the undistorted image keeps of the photograph), and of its pixels that have a source
    // on the sensor (the rest are border fill).
    double kept_share = 0, filled_share = 0;
};

// Angles in radians across the sensor's outer pixel edges, each the sum of its two ends'
// angles from the optical axis: horizontally along the principal point's row, vertically
// along its column, diagonally from corner to corner. `clipped` when an end lies outside
// the lens's valid domain: that side then counts up to the domain's edge.
struct FieldOfView {
    double horizontal = 0, vertical = 0, diagonal = 0;
    bool clipped = false;
};

struct LensFigures {
    DisplacementField field;
    UndistortedImage alpha0, alpha1;
    // Balance 0 and 1, only where an alpha image fails (empty rule otherwise).
    UndistortedImage balance0, balance1;
    // The pair drawn: alpha's, or balance's where alpha has none.
    const UndistortedImage &drawn(int which) const
    {
        const bool balance =
            !balance0.rule.empty() && balance0.error.empty() && balance1.error.empty();
        return which == 0 ? (balance ? balance0 : alpha0) : (balance ? balance1 : alpha1);
    }
    // camproj_distortion_valid_angle(): the largest angle from the axis the lens models.
    double valid_angle = 0;
    // The edge of the valid domain on the sensor (sensor pixels, possibly beyond it): the
    // cone of valid_angle for the wide-angle models, the disc of the valid radius for
    // Brown-Conrady; empty when the domain has no edge.
    std::vector<Polyline> domain_edge;
    // The angle from the axis of that edge: valid_angle, or Brown-Conrady's valid radius's.
    double edge_angle = 0;
    FieldOfView fov;
    // A regular grid of straight lines on the plane z = 1 in front of the camera, spanning
    // what the sensor sees (up to 80 degrees off axis), projected through the lens.
    std::vector<Polyline> straight_lines;
};

// The figures of `camera` (a perspective camera with an image size; its pose is ignored).
// Throws cli::Failure with the library's message when a computation fails.
LensFigures compute_lens_figures(camproj_context *ctx, const camproj_camera &camera);

// The grid the maps and kept_share are sampled on: 1 (every pixel) up to 4 megapixels,
// else the stride that leaves at most about 4 million samples.
uint32_t share_stride(uint32_t width, uint32_t height);

} // namespace inspect
