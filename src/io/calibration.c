/* camproj/calibration.h: reading and writing files, format recognition, and the pieces
 * every format shares. The formats themselves are in calib_opencv.c, calib_ros.c and
 * calib_colmap.c. */
#define _POSIX_C_SOURCE 200809L /* newlocale / uselocale */

#include "camproj/calibration.h"

#include <errno.h>
#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/error.h"
#include "io/calib_internal.h"
#include "io/file.h"

camproj_calibration camproj_calibration_empty(void)
{
    camproj_calibration cal;
    memset(&cal, 0, sizeof cal);
    cal.distortion = camproj_distortion_none();
    for (int i = 0; i < 3; i++)
        cal.rectification.m[i][i] = 1.0;
    cal.camera_id = 1;
    return cal;
}

void camproj_calibration_clear(camproj_calibration *cal)
{
    if (!cal)
        return;
    free(cal->views);
    *cal = camproj_calibration_empty();
}

camproj_status cp_calib_set_distortion(const cp_doc *doc, unsigned line,
                                       camproj_distortion_model model, const double *coeffs,
                                       size_t count, camproj_calibration *cal)
{
    /* OpenCV's own functions take exactly these counts; a file with another one was not
     * written by them, and guessing which coefficients it lacks would be a different lens. */
    if (model == CAMPROJ_DISTORTION_BROWN_CONRADY && count != 4 && count != 5 && count != 8 &&
        count != 12 && count != 14)
        return cp_doc_error(doc, line,
                            "distortion_coefficients: %zu values; Brown-Conrady (OpenCV's "
                            "model) takes 4, 5, 8, 12 or 14 (k1, k2, p1, p2[, k3[, k4, k5, "
                            "k6[, s1..s4[, tx, ty]]]])",
                            count);
    if (model == CAMPROJ_DISTORTION_KANNALA_BRANDT && count != 4)
        return cp_doc_error(doc, line,
                            "distortion_coefficients: %zu values; the fisheye model takes 4 "
                            "(k1, k2, k3, k4)",
                            count);
    camproj_status status =
        camproj_distortion_init(model, coeffs, (unsigned)count, &cal->distortion);
    if (status != CAMPROJ_OK) {
        char reason[400];
        snprintf(reason, sizeof reason, "%s", camproj_last_error_message());
        return cp_doc_error(doc, line, "distortion_coefficients: %s", reason);
    }
    return CAMPROJ_OK;
}

camproj_status cp_calib_set_camera_matrix(const cp_doc *doc, unsigned line, const double *k,
                                          camproj_calibration *cal)
{
    if (k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0)
        return cp_doc_error(doc, line,
                            "camera_matrix: expected [fx s cx; 0 fy cy; 0 0 1], found a last "
                            "row or lower triangle of %g %g %g / %g",
                            k[6], k[7], k[8], k[3]);
    camproj_status status =
        camproj_intrinsics_from_pixels(k[0], k[4], k[1], k[2], k[5], &cal->intrinsics);
    if (status != CAMPROJ_OK) {
        char reason[400];
        snprintf(reason, sizeof reason, "%s", camproj_last_error_message());
        return cp_doc_error(doc, line, "camera_matrix: %s", reason);
    }
    return CAMPROJ_OK;
}

int cp_calib_zero_from(const camproj_distortion *d, unsigned from)
{
    for (unsigned i = from; i < d->count; i++)
        if (d->coeffs[i] != 0.0)
            return 0;
    return 1;
}

camproj_status camproj_calibration_get_camera(const camproj_calibration *cal, size_t view,
                                          camproj_camera *out)
{
    CP_CHECK_NOT_NULL(cal, "calibration");
    CP_CHECK_NOT_NULL(out, "out");
    camproj_extrinsics ext = camproj_extrinsics_identity();
    if (view != CAMPROJ_CALIBRATION_NO_VIEW) {
        if (view >= cal->view_count || !cal->views)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                            "view %zu: the calibration has %zu views (extrinsic_parameters rows)",
                            view, cal->view_count);
        CP_TRY(
            camproj_extrinsics_from_rvec_tvec(cal->views[view].rvec, cal->views[view].tvec, &ext));
    }
    return camproj_camera_init_perspective(&cal->intrinsics, &ext, &cal->distortion,
                                           cal->image_width, cal->image_height, out);
}

/* ---- reading ---- */

/* COLMAP's text is lines of columns: its first data line starts with a digit. */
static int looks_like_colmap(const char *data, size_t size)
{
    size_t i = 0;
    while (i < size) {
        while (i < size && (data[i] == ' ' || data[i] == '\t' || data[i] == '\r'))
            i++;
        if (i < size && (data[i] == '#' || data[i] == '\n')) {
            while (i < size && data[i] != '\n')
                i++;
            i++;
            continue;
        }
        return i < size && data[i] >= '0' && data[i] <= '9';
    }
    return 0;
}

static camproj_status read_parsed(const char *data, size_t size, const char *name,
                                  camproj_calibration_format format, camproj_calibration *out)
{
    if (format == CAMPROJ_CALIBRATION_AUTO && looks_like_colmap(data, size))
        format = CAMPROJ_CALIBRATION_COLMAP_TEXT;
    if (format == CAMPROJ_CALIBRATION_COLMAP_TEXT)
        return cp_read_colmap(data, size, name, out);
    cp_doc doc;
    CP_TRY(cp_doc_parse(data, size, name, &doc));
    if (doc.root->kind != CP_DOC_MAPPING) {
        camproj_status status =
            cp_doc_error(&doc, doc.root->line, "expected a mapping of calibration keys");
        cp_doc_free(&doc);
        return status;
    }
    size_t first = 0;
    while (first < size && (data[first] == ' ' || data[first] == '\t' || data[first] == '\n' ||
                            data[first] == '\r'))
        first++;
    /* OpenCV's FileStorage starts YAML with "%YAML" and JSON with "{"; ROS files never do. */
    if (format == CAMPROJ_CALIBRATION_AUTO && first < size &&
        (data[first] == '%' || data[first] == '{'))
        format = CAMPROJ_CALIBRATION_OPENCV_YAML;
    if (format == CAMPROJ_CALIBRATION_AUTO)
        format =
            (cp_doc_get(doc.root, "distortion_model") || cp_doc_get(doc.root, "camera_name")) &&
                    !cp_doc_get(doc.root, "extrinsic_parameters")
                ? CAMPROJ_CALIBRATION_ROS_YAML
                : CAMPROJ_CALIBRATION_OPENCV_YAML;
    camproj_status status =
        format == CAMPROJ_CALIBRATION_ROS_YAML ? cp_read_ros(&doc, out) : cp_read_opencv(&doc, out);
    cp_doc_free(&doc);
    return status;
}

/* A read replaces `*out` whole; one that still owns views would leak them. */
static camproj_status check_empty(const camproj_calibration *out)
{
    if (out->views != NULL)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "out still holds %zu views: camproj_calibration_clear() it first, or "
                        "pass a camproj_calibration_empty() one",
                        out->view_count);
    return CAMPROJ_OK;
}

camproj_status camproj_calibration_read_memory(const void *data, size_t size, const char *name,
                                               camproj_calibration_format format,
                                               camproj_calibration *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CP_TRY(check_empty(out));
    *out = camproj_calibration_empty();
    if (!name)
        name = "<memory>";
    if (!data && size)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "data is NULL but size is %zu", size);
    if ((unsigned)format > CAMPROJ_CALIBRATION_COLMAP_TEXT)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "unknown calibration format %d",
                        (int)format);
    if (size > CAMPROJ_CALIBRATION_MAX_FILE_BYTES)
        return cp_error(CAMPROJ_ERROR_PARSE,
                        "%s: %zu bytes is larger than a calibration file "
                        "may be (%u bytes)",
                        name, size, CAMPROJ_CALIBRATION_MAX_FILE_BYTES);
    cp_c_locale locale;
    if (!cp_c_locale_enter(&locale))
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "%s: cannot create the C locale", name);
    camproj_status status = read_parsed(data ? (const char *)data : "", size, name, format, out);
    cp_c_locale_leave(&locale);
    if (status != CAMPROJ_OK)
        camproj_calibration_clear(out);
    return status;
}

camproj_status camproj_calibration_read(const char *path, camproj_calibration_format format,
                                        camproj_calibration *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CP_TRY(check_empty(out));
    *out = camproj_calibration_empty();
    CP_CHECK_NOT_NULL(path, "path");
    char *data = NULL;
    size_t size = 0;
    camproj_status status = cp_read_file(path, CAMPROJ_CALIBRATION_MAX_FILE_BYTES, &data, &size);
    if (status == CAMPROJ_OK) {
        if (format == CAMPROJ_CALIBRATION_AUTO &&
            camproj_calibration_format_from_path(path) == CAMPROJ_CALIBRATION_COLMAP_TEXT)
            format = CAMPROJ_CALIBRATION_COLMAP_TEXT;
        status = camproj_calibration_read_memory(data, size, path, format, out);
    }
    free(data);
    return status;
}

/* ---- writing ---- */

/* The writer of each one-camera format (formats checked by the caller). */
static camproj_status write_calibration_text(const void *object, int format, cp_text *text)
{
    const camproj_calibration *cal = object;
    switch ((camproj_calibration_format)format) {
    case CAMPROJ_CALIBRATION_OPENCV_JSON: return cp_write_opencv(cal, 1, text);
    case CAMPROJ_CALIBRATION_ROS_YAML: return cp_write_ros(cal, text);
    case CAMPROJ_CALIBRATION_COLMAP_TEXT: return cp_write_colmap(cal, text);
    default: return cp_write_opencv(cal, 0, text);
    }
}

static camproj_status check_for_writing(const camproj_calibration *cal,
                                        camproj_calibration_format format)
{
    if (format == CAMPROJ_CALIBRATION_AUTO || (unsigned)format > CAMPROJ_CALIBRATION_COLMAP_TEXT)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "writing needs a format (opencv-yaml, opencv-json, ros or colmap), got %d",
                        (int)format);
    camproj_camera camera;
    CP_TRY(camproj_calibration_get_camera(cal, CAMPROJ_CALIBRATION_NO_VIEW, &camera));
    if (cal->view_count && !cal->views)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "view_count is %zu but views is NULL",
                        cal->view_count);
    for (size_t i = 0; i < cal->view_count; i++) {
        const camproj_calibration_view *v = &cal->views[i];
        const double row[6] = {v->rvec.x, v->rvec.y, v->rvec.z, v->tvec.x, v->tvec.y, v->tvec.z};
        for (int j = 0; j < 6; j++)
            if (!isfinite(row[j]))
                return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "view %zu has a non-finite value",
                                i);
    }
    if (!(isfinite(cal->square_size) && cal->square_size >= 0.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "square_size %g must be finite and >= 0",
                        cal->square_size);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 4; j++)
            if (!isfinite(cal->projection.m[i][j]) ||
                (j < 3 && !isfinite(cal->rectification.m[i][j])))
                return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                                "the rectification or projection matrix has a non-finite entry");
    if (memchr(cal->camera_name, '\0', sizeof cal->camera_name) == NULL)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "camera_name is not NUL-terminated");
    return CAMPROJ_OK;
}

camproj_status camproj_calibration_write_memory(const camproj_calibration *cal,
                                                camproj_calibration_format format, char **data,
                                                size_t *size)
{
    CP_CHECK_NOT_NULL(data, "data");
    *data = NULL;
    CP_CHECK_NOT_NULL(cal, "calibration");
    CP_CHECK_NOT_NULL(size, "size");
    *size = 0;
    CP_TRY(check_for_writing(cal, format));
    return cp_text_render(write_calibration_text, cal, (int)format, data, size);
}

camproj_status camproj_calibration_write(const camproj_calibration *cal, const char *path,
                                         camproj_calibration_format format)
{
    CP_CHECK_NOT_NULL(cal, "calibration");
    CP_CHECK_NOT_NULL(path, "path");
    if (format == CAMPROJ_CALIBRATION_AUTO) {
        format = camproj_calibration_format_from_path(path);
        if (format == CAMPROJ_CALIBRATION_AUTO)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                            "%s: cannot tell the format from the extension (use .yml, .yaml, "
                            ".json or .txt, or name the format)",
                            path);
    }
    CP_TRY(check_for_writing(cal, format));
    return cp_text_render_file(write_calibration_text, cal, (int)format, path);
}
