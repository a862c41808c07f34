// Image files in the tool: OpenCV's codecs, with every failure said in the tool's words
// (which file, what went wrong) instead of OpenCV's exception text.
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>
#include <string>

namespace image_io
{

// Reads `path` with cv::imread's `flags`; throws cli::Failure naming the file when it is
// missing, unreadable, not an image OpenCV decodes, or too large to decode.
cv::Mat read(const std::string &path, int flags);

// Writes `image` to `path` in the format of its extension: encoded in memory first, then
// written and closed with every error checked, so that an unknown extension, a folder
// that does not exist or a full disk (/dev/full) is a cli::Failure with its reason.
// `what` names the image in messages ("the depth image").
void write(const std::string &path, const cv::Mat &image, const char *what);

// Writes `size` bytes to `path` (replacing it) with the same checks and messages.
void write_file(const std::string &path, const void *bytes, size_t size, const char *what);

// Throws cli::Failure when the folder `path` would go in does not exist.
void check_folder(const std::string &path, const char *what);

} // namespace image_io
