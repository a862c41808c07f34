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

// Where a binary little-endian PLY file keeps its vertices, from its header (the first
// bytes of the file, through end_header): for reading them a part at a time from a file
// larger than memory. Columns are x, y, z, then nx, ny, nz (size 0 when absent).
struct PlyColumn {
    size_t offset = 0; // bytes into a vertex
    int size = 0;      // bytes
    char kind = 'f';   // 'i' signed, 'u' unsigned, 'f' float
};
struct PlyVertexLayout {
    size_t offset = 0;        // of the first vertex, in bytes from the file's start
    size_t count = 0, stride = 0; // vertices, and bytes a vertex
    PlyColumn columns[6];
    bool has_normals = false;
};
// False with `error` ("NAME:LINE: what was expected") for a header that does not end in
// `size` bytes, an ascii file, or vertices without x, y, z (or with lists).
bool ply_vertex_layout(const char *data, size_t size, const std::string &name,
                       PlyVertexLayout &out, std::string &error);
// `count` vertices from their bytes (`vertices`: count * stride of them) into 3 doubles
// each: x, y, z, or with `normals` nx, ny, nz.
void ply_load_vertices(const PlyVertexLayout &layout, const unsigned char *vertices, size_t count,
                       bool normals, double *out);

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

// The same file written a part at a time: open() writes the header for `count` points
// with the properties of `layout` (its vectors' contents are not read, only which are
// there, and its comment); write() appends a part with the same properties; close() fails
// unless `count` points were written.
class CloudWriter
{
  public:
    CloudWriter() = default;
    CloudWriter(const CloudWriter &) = delete;
    CloudWriter &operator=(const CloudWriter &) = delete;
    ~CloudWriter();
    bool open(const std::string &path, size_t count, const Cloud &layout, std::string &error);
    void write(const Cloud &part);
    bool close(std::string &error);

  private:
    std::FILE *f_ = nullptr;
    std::string path_;
    std::vector<char> buffer_;
    size_t count_ = 0, written_ = 0, extras_ = 0, uint_extras_ = 0;
    bool rgb_ = false;
};

} // namespace points_io
