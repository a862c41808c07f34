// File names in the tool: which format an output is, by its extension.
#pragma once

#include <cctype>
#include <cstring>
#include <string>

// Whether `path` ends with `ext` (lower case, with its dot), ignoring case: "OUT.PLY" is PLY.
inline bool has_extension(const std::string &path, const char *ext)
{
    size_t n = std::strlen(ext);
    if (path.size() < n)
        return false;
    for (size_t i = 0; i < n; i++)
        if (std::tolower(static_cast<unsigned char>(path[path.size() - n + i])) != ext[i])
            return false;
    return true;
}
