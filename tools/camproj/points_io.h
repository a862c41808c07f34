// Point files of `camproj project`: reading PLY (ascii, binary_little_endian) and text /
// CSV, writing CSV, PLY and raw float32. No OpenCV: the readers are fuzzed on their own
// (tests/fuzz/fuzz_points.cpp).
#pragma once

#include <camproj/camproj.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace points_io
{

// Files larger than this are refused before they are read into memory.
constexpr size_t kMaxBytes = size_t(4) << 30;

// Reads x, y, z of every point of `size` bytes (a PLY file if it starts with "ply", else
// text with one point per line, "x y z" or "x,y,z"; blank lines and lines starting with
// '#' are skipped, a first line that is not numbers is taken as a header, columns after
// the third are ignored). On failure returns false and sets `error` to
// "NAME:LINE: what was expected".
bool read_memory(const char *data, size_t size, const std::string &name, std::vector<double> &xyz,
                 std::string &error);

// Reads the file at `path`, or standard input for "-".
bool read_file(const std::string &path, std::vector<double> &xyz, std::string &error);

// The normals of a PLY file's vertices (its nx, ny, nz properties, 3 per vertex, in the
// order of the points read_memory() reads); false with `error` for other files.
bool read_normals_memory(const char *data, size_t size, const std::string &name,
                         std::vector<double> &normals, std::string &error);
// Both from the file at `path` (or standard input, "-"), which is read once.
bool read_file_with_normals(const std::string &path, std::vector<double> &xyz,
                            std::vector<double> &normals, std::string &error);

// What a projection gave each point, in input order.
struct Projected {
    std::vector<double> uv;    // 2 per point, NaN where the status is not ok/outside_image
    std::vector<double> depth; // 1 per point: z in the camera frame (NaN for non-finite input)
    std::vector<unsigned char> status;
};

enum class Format { Csv, Ply, RawFloat32 };

// From the extension, in any case: .ply, .raw / .f32 / .bin, anything else (and "-") CSV.
Format format_from_path(const std::string &path);

// CSV: header "u,v,depth,status", %.17g numbers, "nan" for missing ones. PLY: binary
// little endian vertices with double u, v, depth and uchar status. Raw: float32 u, v,
// depth per point. Returns false with `error` when the file cannot be written.
bool write(const std::string &path, Format format, const Projected &p, std::string &error);
bool write_stream(std::FILE *out, Format format, const Projected &p);

// A cloud to write as binary little-endian PLY: double x, y, z; optionally uchar red,
// green, blue (rgb empty for none); then one uchar property per extra (name, a value per
// point), then one uint property per uint extra. "-" writes to standard output.
struct Cloud {
    std::vector<double> xyz;
    std::vector<unsigned char> rgb;
    std::vector<std::pair<std::string, std::vector<unsigned char>>> extras;
    std::vector<std::pair<std::string, std::vector<uint32_t>>> uint_extras;
    std::string comment;
};
bool write_cloud(const std::string &path, const Cloud &cloud, std::string &error);

} // namespace points_io
