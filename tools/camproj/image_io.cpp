#include "image_io.h"

#include "cli.h"

#include <opencv2/imgcodecs.hpp>

// jpeglib.h needs size_t and FILE declared first.
#include <cstddef>
#include <cstdio>
#include <jpeglib.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>

namespace image_io
{
namespace
{

// libjpeg reports a truncated or corrupt stream as a warning and decodes on with grey
// filler, which cv::imread passes on as a good image. The stream is decoded here first,
// at 1/8 scale (the entropy decoding, where such damage shows, still reads every bit),
// with every warning and error turned into the tool's failure.
struct JpegErrors {
    jpeg_error_mgr mgr;
    std::jmp_buf escape;
    char message[JMSG_LENGTH_MAX];
    bool failed;
};

extern "C" void jpeg_error_exit(j_common_ptr info)
{
    JpegErrors *e = reinterpret_cast<JpegErrors *>(info->err);
    e->mgr.format_message(info, e->message);
    e->failed = true;
    std::longjmp(e->escape, 1);
}

extern "C" void jpeg_emit_message(j_common_ptr info, int level)
{
    JpegErrors *e = reinterpret_cast<JpegErrors *>(info->err);
    if (level < 0 && !e->failed) { // a warning: corrupt data, premature end of file
        e->mgr.format_message(info, e->message);
        e->failed = true;
    }
}

// An empty string when the JPEG stream in `bytes` decodes cleanly, else libjpeg's reason.
std::string jpeg_damage(const std::vector<unsigned char> &bytes)
{
    jpeg_decompress_struct info;
    JpegErrors errors;
    info.err = jpeg_std_error(&errors.mgr);
    errors.mgr.error_exit = jpeg_error_exit;
    errors.mgr.emit_message = jpeg_emit_message;
    errors.failed = false;
    errors.message[0] = '\0';
    // Nothing with a destructor lives between setjmp and the longjmp out of libjpeg: the
    // row buffer belongs to libjpeg's pool, freed by jpeg_destroy_decompress.
    if (setjmp(errors.escape) == 0) {
        jpeg_create_decompress(&info);
        jpeg_mem_src(&info, bytes.data(), static_cast<unsigned long>(bytes.size()));
        jpeg_read_header(&info, TRUE);
        info.scale_num = 1;
        info.scale_denom = 8;
        jpeg_start_decompress(&info);
        JSAMPARRAY rows = (*info.mem->alloc_sarray)(
            reinterpret_cast<j_common_ptr>(&info), JPOOL_IMAGE,
            info.output_width * static_cast<JDIMENSION>(info.output_components), 1);
        while (info.output_scanline < info.output_height)
            jpeg_read_scanlines(&info, rows, 1);
        jpeg_finish_decompress(&info);
    }
    jpeg_destroy_decompress(&info);
    return errors.failed ? std::string(errors.message) : std::string();
}

std::vector<unsigned char> read_bytes(const std::string &path)
{
    std::FILE *f = std::fopen(path.c_str(), "rb");
    if (!f)
        throw cli::Failure(path + ": cannot open the image: " + std::strerror(errno));
    std::vector<unsigned char> bytes;
    unsigned char buffer[1 << 16];
    size_t got;
    while ((got = std::fread(buffer, 1, sizeof buffer, f)) > 0)
        bytes.insert(bytes.end(), buffer, buffer + got);
    bool failed = std::ferror(f) != 0;
    int read_errno = errno;
    std::fclose(f);
    if (failed)
        throw cli::Failure(path + ": cannot read the image: " + std::strerror(read_errno));
    return bytes;
}

} // namespace

cv::Mat read(const std::string &path, int flags)
{
    std::vector<unsigned char> bytes = read_bytes(path);
    if (bytes.size() >= 3 && bytes[0] == 0xff && bytes[1] == 0xd8 && bytes[2] == 0xff) {
        std::string damage = jpeg_damage(bytes);
        if (!damage.empty())
            throw cli::Failure(path + ": the JPEG file is corrupt or truncated (" + damage + ")");
    }
    cv::Mat image;
    try {
        // imdecode applies EXIF orientation and the flags as imread does.
        image = cv::imdecode(bytes, flags);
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
    bool known = false;
    try {
        known = cv::haveImageWriter(path);
    } catch (const cv::Exception &) {
        known = false;
    }
    if (!known) {
        check_folder(path, what);
        throw cli::Failure(path + ": cannot write " + what +
                           ": unknown image extension (use .png, .jpg, .tif or another "
                           "format OpenCV encodes)");
    }
    std::vector<unsigned char> bytes;
    bool encoded = false;
    try {
        encoded = cv::imencode(fs::path(path).extension().string(), image, bytes);
    } catch (const cv::Exception &) {
        encoded = false;
    }
    if (!encoded) {
        check_folder(path, what);
        throw cli::Failure(path + ": cannot write " + what + ": the format of its extension " +
                           "cannot hold this image (depth or channels)");
    }
    write_file(path, bytes.data(), bytes.size(), what);
}

void check_folder(const std::string &path, const char *what)
{
    namespace fs = std::filesystem;
    const fs::path parent = fs::path(path).parent_path();
    std::error_code ec;
    if (!parent.empty() && !fs::is_directory(parent, ec))
        throw cli::Failure(path + ": cannot write " + what + ": the folder " + parent.string() +
                           " does not exist");
}

void write_file(const std::string &path, const void *bytes, size_t size, const char *what)
{
    check_folder(path, what);
    std::FILE *f = std::fopen(path.c_str(), "wb");
    if (!f)
        throw cli::Failure(path + ": cannot write " + what + ": " + std::strerror(errno));
    bool ok = std::fwrite(bytes, 1, size, f) == size;
    int write_errno = errno;
    if (std::fclose(f) != 0 && ok) {
        ok = false;
        write_errno = errno;
    }
    if (!ok)
        throw cli::Failure(path + ": cannot write " + what + ": " + std::strerror(write_errno));
}

} // namespace image_io
