/* COLMAP's images.txt (camproj/posed_images.h): two lines per image, the pose line read,
 * the 2D points line skipped; written back with an empty points line. */
#define _POSIX_C_SOURCE 200809L /* locale_t, through io/file.h */
#include "camproj/posed_images.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "camproj/rotation.h"
#include "core/error.h"
#include "io/columns.h"
#include "io/doc.h"
#include "io/file.h"
#include "io/text.h"

/* An image while the file is read: its name as an offset into the names buffer. */
typedef struct parsed_image {
    camproj_posed_image image;
    size_t name_offset;
    unsigned line;
} parsed_image;

typedef struct parse_state {
    parsed_image *items;
    size_t count, cap;
    char *names;
    size_t names_size, names_cap;
} parse_state;

static int grow(void **buffer, size_t *cap, size_t need, size_t unit)
{
    if (need <= *cap)
        return 1;
    size_t next = *cap ? *cap : 16;
    while (next < need)
        next *= 2;
    void *p = realloc(*buffer, next * unit);
    if (!p)
        return 0;
    *buffer = p;
    *cap = next;
    return 1;
}

static double quat_length(camproj_quat q)
{
    return sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
}

static camproj_status read_image_line(const char *p, const char *end, const cp_doc *doc,
                                      unsigned line, parse_state *st)
{
    char token[80];
    char id[80], camera[80];
    int too_long = 0; /* a column of 80 bytes or more fails as a missing one */
    double v[7];
    if (!cp_next_column(&p, end, id, sizeof id, &too_long))
        return cp_doc_error(doc, line, "expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME");
    parsed_image item;
    memset(&item, 0, sizeof item);
    item.line = line;
    if (!cp_parse_uint32(id, 0xffffffffu, &item.image.image_id))
        return cp_doc_error(doc, line,
                            "IMAGE_ID: expected an unsigned 32-bit integer, found \"%s\"", id);
    static const char *const columns[7] = {"QW", "QX", "QY", "QZ", "TX", "TY", "TZ"};
    for (int i = 0; i < 7; i++) {
        if (!cp_next_column(&p, end, token, sizeof token, &too_long))
            return cp_doc_error(doc, line,
                                "%s: expected a number (IMAGE_ID QW QX QY QZ TX TY TZ "
                                "CAMERA_ID NAME)",
                                columns[i]);
        if (!cp_parse_finite(token, &v[i]))
            return cp_doc_error(doc, line, "%s: expected a finite number, found \"%s\"", columns[i],
                                token);
    }
    item.image.rotation = (camproj_quat){v[0], v[1], v[2], v[3]};
    item.image.translation = (camproj_vec3){v[4], v[5], v[6]};
    const double length = quat_length(item.image.rotation);
    if (!(fabs(length - 1.0) <= 1e-6))
        return cp_doc_error(
            doc, line, "QW QX QY QZ: the quaternion's length is %.17g, not 1 (to 1e-6)", length);
    if (!cp_next_column(&p, end, camera, sizeof camera, &too_long))
        return cp_doc_error(doc, line, "CAMERA_ID: expected an unsigned 32-bit integer, then NAME");
    if (!cp_parse_uint32(camera, 0xffffffffu, &item.image.camera_id))
        return cp_doc_error(doc, line,
                            "CAMERA_ID: expected an unsigned 32-bit integer, found \"%s\"", camera);
    while (p < end && cp_is_blank(*p))
        p++;
    const char *name_end = end;
    while (name_end > p && cp_is_blank(name_end[-1]))
        name_end--;
    const size_t length_name = (size_t)(name_end - p);
    if (length_name == 0)
        return cp_doc_error(doc, line, "NAME: expected the image's file name");
    if (memchr(p, '\0', length_name))
        return cp_doc_error(doc, line, "NAME: holds a NUL byte");
    if (!grow((void **)&st->items, &st->cap, st->count + 1, sizeof *st->items) ||
        !grow((void **)&st->names, &st->names_cap, st->names_size + length_name + 1, 1))
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "%s: out of memory at line %u", doc->name,
                        line);
    item.name_offset = st->names_size;
    memcpy(st->names + st->names_size, p, length_name);
    st->names[st->names_size + length_name] = '\0';
    st->names_size += length_name + 1;
    st->items[st->count++] = item;
    return CAMPROJ_OK;
}

static int by_image_id(const void *a, const void *b)
{
    const parsed_image *x = a, *y = b;
    if (x->image.image_id != y->image.image_id)
        return x->image.image_id < y->image.image_id ? -1 : 1;
    return x->line < y->line ? -1 : x->line > y->line;
}

/* The images of `st` in one allocation (array, then names), their IMAGE_IDs unique. */
static camproj_status finish(parse_state *st, const cp_doc *doc, camproj_posed_images *out)
{
    if (st->count) {
        parsed_image *sorted = malloc(st->count * sizeof *sorted);
        if (!sorted)
            return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "%s: out of memory", doc->name);
        memcpy(sorted, st->items, st->count * sizeof *sorted);
        qsort(sorted, st->count, sizeof *sorted, by_image_id);
        for (size_t i = 1; i < st->count; i++)
            if (sorted[i].image.image_id == sorted[i - 1].image.image_id) {
                const unsigned first = sorted[i - 1].line, again = sorted[i].line;
                const uint32_t id = sorted[i].image.image_id;
                free(sorted);
                return cp_doc_error(doc, again, "IMAGE_ID %u again (first at line %u)",
                                    (unsigned)id, first);
            }
        free(sorted);
    }
    if (st->count == 0)
        return CAMPROJ_OK; /* the empty list holds no allocation */
    const size_t array = st->count * sizeof(camproj_posed_image);
    char *block = malloc(array + st->names_size + 1);
    if (!block)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "%s: out of memory", doc->name);
    camproj_posed_image *images = (camproj_posed_image *)(void *)block;
    char *names = block + array;
    if (st->names_size)
        memcpy(names, st->names, st->names_size);
    for (size_t i = 0; i < st->count; i++) {
        images[i] = st->items[i].image;
        images[i].name = names + st->items[i].name_offset;
    }
    out->count = st->count;
    out->images = images;
    return CAMPROJ_OK;
}

static camproj_status parse(const char *data, size_t size, const char *name,
                            camproj_posed_images *out)
{
    const cp_doc doc = {name, NULL, 0};
    parse_state st;
    memset(&st, 0, sizeof st);
    const char *p = data, *end = data + size, *q, *eol;
    unsigned line = 0;
    camproj_status status = CAMPROJ_OK;
    while (status == CAMPROJ_OK && cp_next_line(&p, end, &q, &eol)) {
        line++;
        if (cp_is_comment(q, eol))
            continue;
        status = read_image_line(q, eol, &doc, line, &st);
        /* The image's 2D points: the next line, whatever it holds. */
        if (status == CAMPROJ_OK && cp_next_line(&p, end, &q, &eol))
            line++;
    }
    if (status == CAMPROJ_OK)
        status = finish(&st, &doc, out);
    free(st.items);
    free(st.names);
    return status;
}

camproj_status camproj_posed_images_read_memory(const void *data, size_t size, const char *name,
                                                camproj_posed_images *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    if (out->images || out->count)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "out holds %zu images: clear it first (camproj_posed_images_clear)",
                        out->count);
    if (!name)
        name = "<memory>";
    if (!data && size)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "data is NULL but size is %zu", size);
    if (size > CAMPROJ_POSED_IMAGES_MAX_FILE_BYTES)
        return cp_error(CAMPROJ_ERROR_PARSE,
                        "%s: %zu bytes, more than the %zu an images file may have", name, size,
                        (size_t)CAMPROJ_POSED_IMAGES_MAX_FILE_BYTES);
    cp_c_locale locale;
    if (!cp_c_locale_enter(&locale))
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "%s: cannot create the C locale", name);
    camproj_status status = parse(data ? (const char *)data : "", size, name, out);
    cp_c_locale_leave(&locale);
    return status;
}

camproj_status camproj_posed_images_read(const char *path, camproj_posed_images *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    if (out->images || out->count)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "out holds %zu images: clear it first (camproj_posed_images_clear)",
                        out->count);
    CP_CHECK_NOT_NULL(path, "path");
    char *data = NULL;
    size_t size = 0;
    camproj_status status = cp_read_file(path, CAMPROJ_POSED_IMAGES_MAX_FILE_BYTES, &data, &size);
    if (status == CAMPROJ_OK)
        status = camproj_posed_images_read_memory(data, size, path, out);
    free(data);
    return status;
}

void camproj_posed_images_clear(camproj_posed_images *images)
{
    if (!images)
        return;
    free(images->images);
    images->images = NULL;
    images->count = 0;
}

/* ---- writing ---- */

static camproj_status check_image(const camproj_posed_image *im, size_t index)
{
    const camproj_quat q = im->rotation;
    const camproj_vec3 t = im->translation;
    const double length = quat_length(q);
    if (!(fabs(length - 1.0) <= 1e-6))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "image %zu: the quaternion's length is %.17g, not 1 (to 1e-6)", index,
                        length);
    if (!(isfinite(t.x) && isfinite(t.y) && isfinite(t.z)))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "image %zu: the translation is not finite",
                        index);
    if (!im->name || !im->name[0])
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "image %zu: no name", index);
    for (const unsigned char *c = (const unsigned char *)im->name; *c; c++)
        if (*c <= ' ' || *c == 0x7f)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                            "image %zu: the name \"%s\" holds a blank or a control character, "
                            "which COLMAP cannot read back",
                            index, im->name);
    return CAMPROJ_OK;
}

static int by_id(const void *a, const void *b)
{
    const uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return x < y ? -1 : x > y;
}

static camproj_status check_images(const camproj_posed_images *images)
{
    if (images->count && !images->images)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "images is NULL but count is %zu",
                        images->count);
    for (size_t i = 0; i < images->count; i++)
        CP_TRY(check_image(&images->images[i], i));
    if (images->count < 2)
        return CAMPROJ_OK;
    uint32_t *ids = malloc(images->count * sizeof *ids);
    if (!ids)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot sort %zu image ids", images->count);
    for (size_t i = 0; i < images->count; i++)
        ids[i] = images->images[i].image_id;
    qsort(ids, images->count, sizeof *ids, by_id);
    camproj_status status = CAMPROJ_OK;
    for (size_t i = 1; i < images->count && status == CAMPROJ_OK; i++)
        if (ids[i] == ids[i - 1])
            status = cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "IMAGE_ID %u appears twice",
                              (unsigned)ids[i]);
    free(ids);
    return status;
}

static camproj_status write_text(const void *object, int format, cp_text *text)
{
    (void)format;
    const camproj_posed_images *images = object;
    cp_text_printf(text,
                   "# Image list with two lines of data per image:\n"
                   "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
                   "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
                   "# Number of images: %zu, mean observations per image: 0\n",
                   images->count);
    for (size_t i = 0; i < images->count; i++) {
        const camproj_posed_image *im = &images->images[i];
        const double v[7] = {im->rotation.w,    im->rotation.x,    im->rotation.y,   im->rotation.z,
                             im->translation.x, im->translation.y, im->translation.z};
        cp_text_printf(text, "%u", (unsigned)im->image_id);
        for (int k = 0; k < 7; k++) {
            cp_text_printf(text, " ");
            cp_text_number(text, v[k]);
        }
        cp_text_printf(text, " %u %s\n\n", (unsigned)im->camera_id, im->name);
    }
    return CAMPROJ_OK;
}

camproj_status camproj_posed_images_write_memory(const camproj_posed_images *images, char **data,
                                                 size_t *size)
{
    CP_CHECK_NOT_NULL(data, "data");
    *data = NULL;
    CP_CHECK_NOT_NULL(images, "images");
    CP_CHECK_NOT_NULL(size, "size");
    *size = 0;
    CP_TRY(check_images(images));
    return cp_text_render(write_text, images, 0, data, size);
}

camproj_status camproj_posed_images_write(const camproj_posed_images *images, const char *path)
{
    CP_CHECK_NOT_NULL(images, "images");
    CP_CHECK_NOT_NULL(path, "path");
    CP_TRY(check_images(images));
    return cp_text_render_file(write_text, images, 0, path);
}

camproj_status camproj_posed_image_extrinsics(const camproj_posed_image *image,
                                              camproj_extrinsics *out)
{
    CP_CHECK_NOT_NULL(image, "image");
    CP_CHECK_NOT_NULL(out, "out");
    CP_TRY(camproj_rotation_from_quaternion(image->rotation, &out->R));
    out->t = image->translation;
    return CAMPROJ_OK;
}
