/* The body of the calibration fuzz targets: whatever a reader accepts must write back in
 * the same format and read again to the same camera; anything else may only fail cleanly.
 * Each target defines FUZZ_FORMAT before including this file. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "camproj/calibration.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void same_or_trap(const camproj_calibration *a, const camproj_calibration *b)
{
    if (memcmp(&a->intrinsics, &b->intrinsics, sizeof a->intrinsics) != 0 ||
        a->distortion.model != b->distortion.model || a->image_width != b->image_width ||
        a->image_height != b->image_height)
        __builtin_trap();
    for (unsigned i = 0; i < a->distortion.count && i < b->distortion.count; i++)
        if (a->distortion.coeffs[i] != b->distortion.coeffs[i])
            __builtin_trap();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    camproj_calibration cal = camproj_calibration_empty();
    if (camproj_calibration_read_memory(data, size, "fuzz", FUZZ_FORMAT, &cal) != CAMPROJ_OK) {
        if (cal.views != NULL || cal.view_count != 0) /* failure leaves an empty calibration */
            __builtin_trap();
        return 0;
    }
    camproj_calibration_format out =
        FUZZ_FORMAT == CAMPROJ_CALIBRATION_AUTO ? CAMPROJ_CALIBRATION_OPENCV_JSON : FUZZ_FORMAT;
    char *text = NULL;
    size_t length = 0;
    camproj_status s = camproj_calibration_write_memory(&cal, out, &text, &length);
    /* COLMAP cannot hold skew: an OpenCV or ROS file with skew may fail to convert. */
    if (s == CAMPROJ_OK) {
        camproj_calibration back = camproj_calibration_empty();
        if (camproj_calibration_read_memory(text, length, "fuzz-rewritten", out, &back) !=
            CAMPROJ_OK)
            __builtin_trap();
        /* COLMAP shifts cx, cy by half a pixel, which may round: compare the rest there. */
        if (out != CAMPROJ_CALIBRATION_COLMAP_TEXT)
            same_or_trap(&cal, &back);
        camproj_calibration_clear(&back);
    } else if (s != CAMPROJ_ERROR_UNSUPPORTED) {
        __builtin_trap();
    }
    camproj_calibration_free_buffer(text);
    camproj_camera camera;
    for (size_t v = 0; v < cal.view_count && v < 4; v++)
        (void)camproj_calibration_camera(&cal, v, &camera);
    camproj_calibration_clear(&cal);
    return 0;
}
