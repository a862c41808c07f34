/* ROS camera_info calibration files (camera_calibration_parsers' YAML). */
#include <stdlib.h>
#include <string.h>

#include "core/error.h"
#include "io/calib_internal.h"
#include "io/formats.h"

camproj_status cp_read_ros(const cp_doc *doc, camproj_calibration *out)
{
    const cp_doc_node *root = doc->root;
    long long value = 0;
    const cp_doc_node *w = cp_doc_get(root, "image_width"), *h = cp_doc_get(root, "image_height");
    if (!w || !h)
        return cp_doc_error(doc, root->line, "expected image_width and image_height keys");
    CP_TRY(cp_doc_integer(doc, w, "image_width", 0, 0x7fffffff, &value));
    out->image_width = (uint32_t)value;
    CP_TRY(cp_doc_integer(doc, h, "image_height", 0, 0x7fffffff, &value));
    out->image_height = (uint32_t)value;
    if ((out->image_width == 0) != (out->image_height == 0))
        return cp_doc_error(doc, w->line,
                            "image_width and image_height must both be 0 or both > 0");
    const cp_doc_node *name = cp_doc_get(root, "camera_name");
    if (name)
        CP_TRY(cp_doc_string(doc, name, "camera_name", out->camera_name, sizeof out->camera_name));

    const cp_doc_node *k_node = cp_doc_get(root, "camera_matrix");
    if (!k_node)
        return cp_doc_error(doc, root->line, "expected a camera_matrix key (rows 3, cols 3, data)");
    double k[9];
    bool present = false;
    CP_TRY(cp_doc_fixed_matrix(doc, "camera_matrix", 3, 3, k, &present));
    CP_TRY(cp_calib_set_camera_matrix(doc, k_node->line, k, out));

    const cp_doc_node *model_node = cp_doc_get(root, "distortion_model");
    const cp_doc_node *d_node = cp_doc_get(root, "distortion_coefficients");
    char model[32] = "plumb_bob";
    if (model_node)
        CP_TRY(cp_doc_string(doc, model_node, "distortion_model", model, sizeof model));
    if (d_node) {
        double *d = NULL;
        size_t rows = 0, cols = 0;
        CP_TRY(cp_doc_matrix(doc, d_node, "distortion_coefficients", 0, 0, &d, &rows, &cols));
        size_t n = rows * cols;
        unsigned line = d_node->line;
        camproj_status status = CAMPROJ_OK;
        if (rows > 1 && cols > 1)
            status = cp_doc_error(
                doc, line, "distortion_coefficients: expected 1 x N, found %zu x %zu", rows, cols);
        else if (n == 0)
            ; /* no distortion */
        else if (strcmp(model, "plumb_bob") == 0 && n == 5)
            status =
                cp_calib_set_distortion(doc, line, CAMPROJ_DISTORTION_BROWN_CONRADY, d, n, out);
        else if (strcmp(model, "rational_polynomial") == 0 && n == 8)
            status =
                cp_calib_set_distortion(doc, line, CAMPROJ_DISTORTION_BROWN_CONRADY, d, n, out);
        else if (strcmp(model, "equidistant") == 0 && n == 4)
            status =
                cp_calib_set_distortion(doc, line, CAMPROJ_DISTORTION_KANNALA_BRANDT, d, n, out);
        else if (strcmp(model, "plumb_bob") == 0 || strcmp(model, "rational_polynomial") == 0 ||
                 strcmp(model, "equidistant") == 0)
            status = cp_doc_error(doc, line,
                                  "distortion_coefficients: distortion_model %s expects %d values, "
                                  "found %zu",
                                  model,
                                  model[0] == 'p'   ? 5
                                  : model[0] == 'r' ? 8
                                                    : 4,
                                  n);
        else
            status = cp_doc_error(doc, model_node ? model_node->line : line,
                                  "distortion_model: expected plumb_bob, rational_polynomial or "
                                  "equidistant, found \"%s\"",
                                  model);
        free(d);
        CP_TRY(status);
    }
    CP_TRY(cp_doc_fixed_matrix(doc, "rectification_matrix", 3, 3, &out->rectification.m[0][0],
                               &out->has_rectification));
    CP_TRY(cp_doc_fixed_matrix(doc, "projection_matrix", 3, 4, &out->projection.m[0][0],
                               &out->has_projection));
    return CAMPROJ_OK;
}

static void matrix(cp_text *text, const char *key, const double *data, size_t rows, size_t cols)
{
    cp_text_printf(text, "%s:\n  rows: %zu\n  cols: %zu\n  data: [", key, rows, cols);
    for (size_t i = 0; i < rows * cols; i++) {
        cp_text_printf(text, i ? ", " : "");
        cp_text_number(text, data[i]);
    }
    cp_text_printf(text, "]\n");
}

camproj_status cp_write_ros(const camproj_calibration *cal, cp_text *text)
{
    const camproj_distortion *d = &cal->distortion;
    CP_TRY(cp_format_check_lens(CP_IN_ROS, NULL, d->model));
    const char *model = "plumb_bob";
    size_t n = d->model == CAMPROJ_DISTORTION_NONE ? 0 : 5; /* ROS: an empty D is no lens */
    if (d->model == CAMPROJ_DISTORTION_KANNALA_BRANDT) {
        model = "equidistant";
        n = 4;
    } else if (d->model == CAMPROJ_DISTORTION_BROWN_CONRADY && d->count > 5) {
        if (!cp_calib_zero_from(d, 8))
            return cp_error(CAMPROJ_ERROR_UNSUPPORTED,
                            "ROS camera_info has no thin-prism or tilt terms (coefficients 9 to %u "
                            "are not all zero)",
                            d->count);
        model = "rational_polynomial";
        n = 8;
    }
    double coeffs[CAMPROJ_MAX_DISTORTION_COEFFS] = {0};
    memcpy(coeffs, d->coeffs, sizeof coeffs); /* unused entries are 0 (camproj_distortion) */
    const camproj_intrinsics *k = &cal->intrinsics;
    double km[9] = {k->fx, k->skew, k->cx, 0.0, k->fy, k->cy, 0.0, 0.0, 1.0};
    double p[12] = {k->fx, k->skew, k->cx, 0.0, 0.0, k->fy, k->cy, 0.0, 0.0, 0.0, 1.0, 0.0};
    if (cal->has_projection)
        memcpy(p, &cal->projection.m[0][0], sizeof p);
    cp_text_printf(text, "image_width: %u\nimage_height: %u\ncamera_name: ", cal->image_width,
                   cal->image_height);
    cp_text_quoted(text, cal->camera_name);
    cp_text_printf(text, "\n");
    matrix(text, "camera_matrix", km, 3, 3);
    cp_text_printf(text, "distortion_model: %s\n", model);
    matrix(text, "distortion_coefficients", coeffs, 1, n);
    matrix(text, "rectification_matrix", &cal->rectification.m[0][0], 3, 3);
    matrix(text, "projection_matrix", p, 3, 4);
    return CAMPROJ_OK;
}
