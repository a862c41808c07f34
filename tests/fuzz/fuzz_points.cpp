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
    return 0;
}
