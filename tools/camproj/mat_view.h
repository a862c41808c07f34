// cv::Mat as camproj sees it: the pixel type of its depth and an image view of its pixels,
// for the tool's subcommands and the benchmarks it runs.
#pragma once

#include <camproj/camproj.h>

#include <opencv2/core.hpp>

// The camproj pixel type of an OpenCV depth; false for depths camproj has none for.
inline bool pixel_type_of(int depth, camproj_pixel_type *out)
{
    switch (depth) {
    case CV_8U: *out = CAMPROJ_PIXEL_U8; return true;
    case CV_16U: *out = CAMPROJ_PIXEL_U16; return true;
    case CV_32F: *out = CAMPROJ_PIXEL_F32; return true;
    default: return false;
    }
}

// A view of `m`'s pixels (not owned), of type `type`.
inline camproj_image_view mat_view(const cv::Mat &m, camproj_pixel_type type)
{
    return {const_cast<unsigned char *>(m.data),
            uint32_t(m.cols),
            uint32_t(m.rows),
            m.step[0],
            unsigned(m.channels()),
            type};
}
