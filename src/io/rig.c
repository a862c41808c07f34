/* Rigs (camproj/rig.h): reading and writing with the formats' detection, the cameras of a
 * rig and the poses between them. */
#define _POSIX_C_SOURCE 200809L /* locale_t, through io/file.h */
#include "camproj/rig.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "camproj/calibration.h"
#include "core/error.h"
#include "core/linalg.h"
#include "io/file.h"
#include "io/formats.h"
#include "io/rig_internal.h"

camproj_extrinsics cp_extrinsics_compose(const camproj_extrinsics *a, const camproj_extrinsics *b)
{
    camproj_extrinsics out;
    cp_rigid_compose(a->R, a->t, b->R, b->t, &out.R, &out.t);
    return out;
}

camproj_extrinsics cp_extrinsics_inverse(const camproj_extrinsics *e)
{
    camproj_extrinsics out;
    cp_rigid_inverse(e->R, e->t, &out.R, &out.t);
    return out;
}

camproj_status cp_rig_resolution(const cp_doc *doc, const cp_doc_node *node, unsigned line,
                                 uint32_t *width, uint32_t *height)
{
    double wh[2];
    size_t n = 0;
    CP_TRY(cp_rig_numbers(doc, node, line, "resolution", wh, 2, &n));
    if (n != 2 || !(wh[0] >= 1 && wh[1] >= 1 && wh[0] <= 0x7fffffff && wh[1] <= 0x7fffffff) ||
        wh[0] != floor(wh[0]) || wh[1] != floor(wh[1]))
        return cp_doc_error(doc, node->line, "resolution: expected [width, height], whole pixels from 1");
    *width = (uint32_t)wh[0], *height = (uint32_t)wh[1];
    return CAMPROJ_OK;
}

camproj_status cp_rig_numbers(const cp_doc *doc, const cp_doc_node *node, unsigned line,
                              const char *what, double *out, size_t max, size_t *count)
{
    if (!node)
        return cp_doc_error(doc, line, "expected a %s key", what);
    if (node->kind != CP_DOC_SEQUENCE)
        return cp_doc_error(doc, node->line, "%s: expected a list of numbers", what);
    if (node->count > max)
        return cp_doc_error(doc, node->line, "%s: %zu values, expected at most %zu", what,
                            node->count, max);
    for (size_t i = 0; i < node->count; i++)
        CP_TRY(cp_doc_number(doc, node->items[i], what, &out[i]));
    *count = node->count;
    return CAMPROJ_OK;
}

camproj_status cp_rig_set_camera(const cp_doc *doc, unsigned line, const double k[4],
                                 camproj_distortion_model model, const double *coeffs,
                                 unsigned count, camproj_rig_camera *out)
{
    char reason[400];
    if (camproj_intrinsics_from_pixels(k[0], k[1], 0.0, k[2], k[3], &out->intrinsics) !=
        CAMPROJ_OK) {
        snprintf(reason, sizeof reason, "%s", camproj_last_error_message());
        return cp_doc_error(doc, line, "intrinsics: %s", reason);
    }
    out->distortion = camproj_distortion_none();
    if (model != CAMPROJ_DISTORTION_NONE &&
        camproj_distortion_init(model, coeffs, count, &out->distortion) != CAMPROJ_OK) {
        snprintf(reason, sizeof reason, "%s", camproj_last_error_message());
        return cp_doc_error(doc, line, "distortion: %s", reason);
    }
    return CAMPROJ_OK;
}

/* Kalibr's files are YAML mappings with cam0; Basalt's are JSON objects with value0. */
static camproj_status read_parsed(const char *data, size_t size, const char *name,
                                  camproj_rig_format format, camproj_rig *out)
{
    cp_doc doc;
    CP_TRY(cp_doc_parse(data, size, name, &doc));
    camproj_status status;
    if (doc.root->kind != CP_DOC_MAPPING) {
        status = cp_doc_error(&doc, doc.root->line, "expected a mapping (Kalibr's cam0, cam1, "
                                                    "... or Basalt's value0)");
    } else {
        if (format == CAMPROJ_RIG_AUTO)
            format = cp_doc_get(doc.root, "value0") ? CAMPROJ_RIG_BASALT : CAMPROJ_RIG_KALIBR;
        status = format == CAMPROJ_RIG_BASALT ? cp_read_basalt(&doc, out)
                                              : cp_read_kalibr(&doc, out);
    }
    cp_doc_free(&doc);
    return status;
}

camproj_status camproj_rig_read_memory(const void *data, size_t size, const char *name,
                                       camproj_rig_format format, camproj_rig *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    memset(out, 0, sizeof *out);
    if (!name)
        name = "<memory>";
    if (!data && size)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "data is NULL but size is %zu", size);
    if ((unsigned)format > CAMPROJ_RIG_BASALT)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "unknown rig format %d", (int)format);
    if (size > CAMPROJ_CALIBRATION_MAX_FILE_BYTES)
        return cp_error(CAMPROJ_ERROR_PARSE, "%s: %zu bytes is larger than a rig file may be (%u)",
                        name, size, CAMPROJ_CALIBRATION_MAX_FILE_BYTES);
    cp_c_locale locale;
    if (!cp_c_locale_enter(&locale))
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "%s: cannot create the C locale", name);
    camproj_status status = read_parsed(data ? (const char *)data : "", size, name, format, out);
    cp_c_locale_leave(&locale);
    if (status != CAMPROJ_OK)
        memset(out, 0, sizeof *out);
    return status;
}

camproj_status camproj_rig_read(const char *path, camproj_rig_format format, camproj_rig *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    memset(out, 0, sizeof *out);
    CP_CHECK_NOT_NULL(path, "path");
    char *data = NULL;
    size_t size = 0;
    CP_TRY(cp_read_file(path, CAMPROJ_CALIBRATION_MAX_FILE_BYTES, &data, &size));
    camproj_status status = camproj_rig_read_memory(data, size, path, format, out);
    free(data);
    return status;
}

camproj_status camproj_rig_get_camera(const camproj_rig *rig, size_t index, camproj_camera *out)
{
    CP_CHECK_NOT_NULL(rig, "rig");
    CP_CHECK_NOT_NULL(out, "out");
    if (rig->camera_count > CAMPROJ_RIG_MAX_CAMERAS || index >= rig->camera_count)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "camera %zu: the rig has %zu cameras",
                        index, rig->camera_count);
    const camproj_rig_camera *c = &rig->cameras[index];
    return camproj_camera_init_perspective(&c->intrinsics, &c->from_rig, &c->distortion,
                                           c->image_width, c->image_height, out);
}

camproj_status camproj_rig_relative_pose(const camproj_rig *rig, size_t from, size_t to,
                                         camproj_extrinsics *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    camproj_camera a, b;
    CP_TRY(camproj_rig_get_camera(rig, from, &a));
    CP_TRY(camproj_rig_get_camera(rig, to, &b));
    const camproj_extrinsics inv = cp_extrinsics_inverse(&a.extrinsics);
    *out = cp_extrinsics_compose(&b.extrinsics, &inv);
    return CAMPROJ_OK;
}

static camproj_status write_rig_text(const void *object, int format, cp_text *text)
{
    return format == CAMPROJ_RIG_KALIBR ? cp_write_kalibr(object, text)
                                        : cp_write_basalt(object, text);
}

camproj_status camproj_rig_write_memory(const camproj_rig *rig, camproj_rig_format format,
                                        char **data, size_t *size)
{
    CP_CHECK_NOT_NULL(data, "data");
    *data = NULL;
    CP_CHECK_NOT_NULL(rig, "rig");
    CP_CHECK_NOT_NULL(size, "size");
    *size = 0;
    if (format != CAMPROJ_RIG_KALIBR && format != CAMPROJ_RIG_BASALT)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "writing needs a format (kalibr or basalt), got %d", (int)format);
    if (rig->camera_count == 0 || rig->camera_count > CAMPROJ_RIG_MAX_CAMERAS)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "camera_count %zu is not 1 to %d",
                        rig->camera_count, CAMPROJ_RIG_MAX_CAMERAS);
    for (size_t i = 0; i < rig->camera_count; i++) {
        camproj_camera cam;
        camproj_status s = camproj_rig_get_camera(rig, i, &cam);
        if (s != CAMPROJ_OK) {
            char reason[400];
            snprintf(reason, sizeof reason, "%s", camproj_last_error_message());
            return cp_error(s, "camera %zu: %s", i, reason);
        }
        if (rig->cameras[i].image_width == 0)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                            "camera %zu: a rig's cameras need an image size", i);
        if (rig->cameras[i].intrinsics.skew != 0.0)
            return cp_error(CAMPROJ_ERROR_UNSUPPORTED,
                            "camera %zu: Kalibr and Basalt cameras have no skew (skew = %g)", i,
                            rig->cameras[i].intrinsics.skew);
    }
    return cp_text_render(write_rig_text, rig, (int)format, data, size);
}

camproj_status camproj_rig_write(const camproj_rig *rig, const char *path,
                                 camproj_rig_format format)
{
    CP_CHECK_NOT_NULL(path, "path");
    if (format == CAMPROJ_RIG_AUTO) {
        format = cp_rig_format_from_path(path);
        if (format == CAMPROJ_RIG_AUTO)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                            "%s: cannot tell the format from the extension (.yaml for Kalibr, "
                            ".json for Basalt)",
                            path);
    }
    char *data = NULL;
    size_t size = 0;
    CP_TRY(camproj_rig_write_memory(rig, format, &data, &size));
    camproj_status status = cp_write_file(path, data, size);
    camproj_free(data);
    return status;
}
