/* libFuzzer / AFL++ target: camproj_posed_images_read_memory() (COLMAP's images.txt).
 * Whatever the reader accepts writes back (or is refused for a name COLMAP cannot read)
 * and reads again to the same images, to the bit; anything else only fails cleanly. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "camproj/memory.h"
#include "camproj/posed_images.h"
#include "fuzz_check.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    camproj_posed_images images = {0};
    if (camproj_posed_images_read_memory(data, size, "fuzz", &images) != CAMPROJ_OK) {
        FUZZ_CHECK(images.count == 0 && images.images == NULL);
        return 0;
    }
    char *text = NULL;
    size_t length = 0;
    camproj_status s = camproj_posed_images_write_memory(&images, &text, &length);
    if (s == CAMPROJ_OK) {
        camproj_posed_images back = {0};
        FUZZ_CHECK(camproj_posed_images_read_memory(text, length, "fuzz-rewritten", &back) ==
                   CAMPROJ_OK);
        FUZZ_CHECK(back.count == images.count);
        for (size_t i = 0; i < images.count; i++) {
            const camproj_posed_image *a = &images.images[i], *b = &back.images[i];
            FUZZ_CHECK(a->image_id == b->image_id && a->camera_id == b->camera_id);
            FUZZ_CHECK(memcmp(&a->rotation, &b->rotation, sizeof a->rotation) == 0);
            FUZZ_CHECK(memcmp(&a->translation, &b->translation, sizeof a->translation) == 0);
            FUZZ_CHECK(strcmp(a->name, b->name) == 0);
        }
        camproj_posed_images_clear(&back);
        camproj_free(text);
    } else {
        /* Only a name with a blank or a control character is refused. */
        FUZZ_CHECK(s == CAMPROJ_ERROR_INVALID_ARGUMENT && text == NULL);
    }
    camproj_posed_images_clear(&images);
    return 0;
}
