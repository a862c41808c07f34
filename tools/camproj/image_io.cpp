#include "image_io.h"

#include "cli.h"

#include <opencv2/imgcodecs.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>

namespace image_io
{

cv::Mat read(const std::string &path, int flags)
{
    std::FILE *probe = std::fopen(path.c_str(), "rb");
    if (!probe)
        throw cli::Failure(path + ": cannot open the image: " + std::strerror(errno));
    std::fclose(probe);
    cv::Mat image;
    try {
        image = cv::imread(path, flags);
    } catch (const cv::Exception &) {
        // OpenCV throws for headers it cannot honour, such as sizes it cannot allocate.
        throw cli::Failure(path + ": cannot decode the image: its header is corrupt or "
                                  "describes an image too large to decode");
    }
    if (image.empty())
        throw cli::Failure(path + ": cannot read the image (not a format OpenCV decodes, or "
                                  "a corrupt file)");
    return image;
}

void write(const std::string &path, const cv::Mat &image, const char *what)
{
    namespace fs = std::filesystem;
    const fs::path parent = fs::path(path).parent_path();
    std::error_code ec;
    if (!parent.empty() && !fs::is_directory(parent, ec))
        throw cli::Failure(path + ": cannot write " + what + ": the folder " + parent.string() +
                           " does not exist");
    bool known = false;
    try {
        known = cv::haveImageWriter(path);
    } catch (const cv::Exception &) {
        known = false;
    }
    if (!known)
        throw cli::Failure(path + ": cannot write " + what +
                           ": unknown image extension (use .png, .jpg, .tif or another "
                           "format OpenCV encodes)");
    std::vector<unsigned char> bytes;
    bool encoded = false;
    try {
        encoded = cv::imencode(fs::path(path).extension().string(), image, bytes);
    } catch (const cv::Exception &) {
        encoded = false;
    }
    if (!encoded)
        throw cli::Failure(path + ": cannot write " + what + ": the format of its extension " +
                           "cannot hold this image (depth or channels)");
    std::FILE *f = std::fopen(path.c_str(), "wb");
    if (!f)
        throw cli::Failure(path + ": cannot write " + what + ": " + std::strerror(errno));
    bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    int write_errno = errno;
    if (std::fclose(f) != 0 && ok) {
        ok = false;
        write_errno = errno;
    }
    if (!ok)
        throw cli::Failure(path + ": cannot write " + what + ": " + std::strerror(write_errno));
}

} // namespace image_io
