// libFuzzer / AFL++ target: the point-file reader of `camproj project` (PLY and text).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "points_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    std::vector<double> xyz;
    std::string error;
    bool ok = points_io::read_memory(reinterpret_cast<const char *>(data), size, "fuzz", xyz, error);
    // Either points (whole ones) and no message, or a message naming the input.
    if (ok ? xyz.size() % 3 != 0 : error.rfind("fuzz", 0) != 0)
        __builtin_trap();
    // The normals (nx, ny, nz) of the same bytes: the same rule, and one per point.
    std::vector<double> normals;
    error.clear();
    bool has_normals = points_io::read_normals_memory(reinterpret_cast<const char *>(data), size,
                                                      "fuzz", normals, error);
    if (has_normals ? normals.size() % 3 != 0 || (ok && normals.size() != xyz.size())
                    : error.rfind("fuzz", 0) != 0)
        __builtin_trap();
    return 0;
}
