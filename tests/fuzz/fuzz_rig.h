/* The body of the rig fuzz targets: whatever a reader accepts must write back in the same
 * format (or be refused as UNSUPPORTED) and read again to the same cameras: intrinsics,
 * lenses and sizes to the bit, poses to rounding (they pass through compositions or
 * quaternions); anything else may only fail cleanly. Each target defines FUZZ_FORMAT. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "camproj/calibration.h"
#include "camproj/rig.h"
#include "fuzz_check.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Rotations to 1e-9; translations to 1e-9 of their largest component (the rotation mixes
 * them, so a zero component of a huge translation comes back as rounding of the others). */
static int close_poses(const camproj_extrinsics *a, const camproj_extrinsics *b)
{
    const double size = fmax(fabs(a->t.x), fmax(fabs(a->t.y), fabs(a->t.z)));
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++)
            if (!(fabs(a->R.m[i][j] - b->R.m[i][j]) <= 1e-9))
                return 0;
        const double x = (&a->t.x)[i], y = (&b->t.x)[i];
        if (!(fabs(x - y) <= 1e-9 * (1.0 + size)))
            return 0;
    }
    return 1;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    camproj_rig rig;
    if (camproj_rig_read_memory(data, size, "fuzz", FUZZ_FORMAT, &rig) != CAMPROJ_OK) {
        FUZZ_CHECK(rig.camera_count == 0); /* a failure leaves an empty rig */
        return 0;
    }
    FUZZ_CHECK(rig.camera_count >= 1 && rig.camera_count <= CAMPROJ_RIG_MAX_CAMERAS);
    char *text = NULL;
    size_t length = 0;
    camproj_status s = camproj_rig_write_memory(&rig, FUZZ_FORMAT, &text, &length);
    if (s == CAMPROJ_OK) {
        camproj_rig back;
        FUZZ_CHECK(camproj_rig_read_memory(text, length, "fuzz-rewritten", FUZZ_FORMAT, &back) ==
                   CAMPROJ_OK);
        FUZZ_CHECK(back.camera_count == rig.camera_count);
        for (size_t i = 0; i < rig.camera_count; i++) {
            const camproj_rig_camera *a = &rig.cameras[i], *b = &back.cameras[i];
            FUZZ_CHECK(memcmp(&a->intrinsics, &b->intrinsics, sizeof a->intrinsics) == 0);
            FUZZ_CHECK(a->image_width == b->image_width && a->image_height == b->image_height);
            /* Kalibr holds UCM as eucm with beta 1; everything else comes back as it was. */
            if (a->distortion.model != b->distortion.model)
                FUZZ_CHECK(a->distortion.model == CAMPROJ_DISTORTION_UNIFIED &&
                           b->distortion.model == CAMPROJ_DISTORTION_EXTENDED_UNIFIED);
            else
                FUZZ_CHECK(memcmp(&a->distortion, &b->distortion, sizeof a->distortion) == 0);
            FUZZ_CHECK(close_poses(&a->from_rig, &b->from_rig));
        }
    } else {
        FUZZ_CHECK(s == CAMPROJ_ERROR_UNSUPPORTED && text == NULL);
    }
    camproj_free(text);
    camproj_camera camera;
    for (size_t i = 0; i < rig.camera_count; i++)
        FUZZ_CHECK(camproj_rig_get_camera(&rig, i, &camera) == CAMPROJ_OK);
    return 0;
}
