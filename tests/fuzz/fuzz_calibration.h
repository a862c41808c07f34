/* The body of the calibration fuzz targets: whatever a reader accepts must write back in
 * the same format and read again to the same camera; anything else may only fail cleanly.
 * Each target defines FUZZ_FORMAT before including this file. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "camproj/calibration.h"
#include "fuzz_check.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int same_bits(const void *a, const void *b, size_t n)
{
    return memcmp(a, b, n) == 0;
}

/* `b` is `a` written in `format` and read back: every value the format holds must come back
 * bit for bit. The only changes allowed are the format's documented ones: COLMAP stores
 * cx + 0.5 and cy + 0.5 (its pixel centres) and picks the smallest model that holds the
 * lens, so it may drop coefficients that are zero. */
static void same_or_trap(const camproj_calibration *a, const camproj_calibration *b,
                         camproj_calibration_format format)
{
    const int colmap = format == CAMPROJ_CALIBRATION_COLMAP_TEXT;
    camproj_intrinsics expect = a->intrinsics;
    if (colmap) {
        expect.cx = (a->intrinsics.cx + 0.5) - 0.5;
        expect.cy = (a->intrinsics.cy + 0.5) - 0.5;
    }
    FUZZ_CHECK(same_bits(&expect, &b->intrinsics, sizeof expect));
    FUZZ_CHECK(a->image_width == b->image_width && a->image_height == b->image_height);
    FUZZ_CHECK(a->distortion.model == b->distortion.model);
    FUZZ_CHECK(colmap || a->distortion.count == b->distortion.count);
    unsigned n =
        a->distortion.count > b->distortion.count ? a->distortion.count : b->distortion.count;
    for (unsigned i = 0; i < n; i++) {
        double x = i < a->distortion.count ? a->distortion.coeffs[i] : 0.0;
        double y = i < b->distortion.count ? b->distortion.coeffs[i] : 0.0;
        FUZZ_CHECK(same_bits(&x, &y, sizeof x) || (x == 0.0 && y == 0.0));
    }
    if (colmap) {
        FUZZ_CHECK(a->camera_id == b->camera_id);
        return;
    }
    FUZZ_CHECK(strcmp(a->camera_name, b->camera_name) == 0);
    FUZZ_CHECK(same_bits(&a->rectification, &b->rectification, sizeof a->rectification));
    FUZZ_CHECK(!a->has_projection ||
               same_bits(&a->projection, &b->projection, sizeof a->projection));
    if (format == CAMPROJ_CALIBRATION_ROS_YAML) {
        /* ROS files always have R and P: absent ones are written as their defaults
         * (identity, K | 0), which read back as present. */
        FUZZ_CHECK(b->has_rectification && b->has_projection);
        return;
    }
    FUZZ_CHECK(a->has_rectification == b->has_rectification);
    FUZZ_CHECK(a->has_projection == b->has_projection);
    FUZZ_CHECK(a->view_count == b->view_count);
    FUZZ_CHECK(a->view_count == 0 ||
               same_bits(a->views, b->views, a->view_count * sizeof *a->views));
    FUZZ_CHECK(a->board_width == b->board_width && a->board_height == b->board_height);
    FUZZ_CHECK(same_bits(&a->square_size, &b->square_size, sizeof a->square_size));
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
        same_or_trap(&cal, &back, out);
        /* And what was read back writes the very same text: a fixed point in every format. */
        char *again = NULL;
        size_t again_length = 0;
        FUZZ_CHECK(camproj_calibration_write_memory(&back, out, &again, &again_length) ==
                   CAMPROJ_OK);
        FUZZ_CHECK(again_length == length && memcmp(again, text, length) == 0);
        camproj_free(again);
        camproj_calibration_clear(&back);
    } else if (s != CAMPROJ_ERROR_UNSUPPORTED) {
        __builtin_trap();
    }
    camproj_free(text);
    camproj_camera camera;
    for (size_t v = 0; v < cal.view_count && v < 4; v++)
        (void)camproj_calibration_get_camera(&cal, v, &camera);
    camproj_calibration_clear(&cal);
    return 0;
}
