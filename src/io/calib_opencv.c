/* OpenCV FileStorage calibration files, YAML and JSON: what OpenCV's calibration sample
 * (samples/cpp/calibration.cpp, tutorial camera_calibration.cpp) and cv::FileStorage
 * write. */
#include <stdlib.h>
#include <string.h>

#include "core/error.h"
#include "io/calib_internal.h"
#include "io/formats.h"

static camproj_status read_u32(const cp_doc *doc, const char *key, uint32_t *out)
{
    const cp_doc_node *node = cp_doc_get(doc->root, key);
    if (!node)
        return CAMPROJ_OK;
    long long value = 0;
    CP_TRY(cp_doc_integer(doc, node, key, 0, 0x7fffffff, &value));
    *out = (uint32_t)value;
    return CAMPROJ_OK;
}

/* A vector stored as 1 x N or N x 1 (OpenCV writes N x 1, ROS 1 x N). */
static camproj_status read_vector(const cp_doc *doc, const cp_doc_node *node, const char *what,
                                  double **data, size_t *count)
{
    size_t rows = 0, cols = 0;
    CP_TRY(cp_doc_matrix(doc, node, what, 0, 0, data, &rows, &cols));
    if (rows > 1 && cols > 1) {
        free(*data);
        *data = NULL;
        return cp_doc_error(doc, node->line,
                            "%s: expected a vector (1 x N or N x 1), found %zu x %zu", what, rows,
                            cols);
    }
    *count = rows * cols;
    return CAMPROJ_OK;
}

camproj_status cp_read_opencv(const cp_doc *doc, camproj_calibration *out)
{
    const cp_doc_node *root = doc->root;
    const cp_doc_node *k_node = cp_doc_get(root, "camera_matrix");
    if (!k_node)
        return cp_doc_error(doc, root->line, "expected a camera_matrix key (3 x 3)");
    double k[9];
    CP_TRY(cp_doc_fixed_matrix(doc, "camera_matrix", 3, 3, k, NULL));
    CP_TRY(cp_calib_set_camera_matrix(doc, k_node->line, k, out));

    CP_TRY(read_u32(doc, "image_width", &out->image_width));
    CP_TRY(read_u32(doc, "image_height", &out->image_height));
    if ((out->image_width == 0) != (out->image_height == 0))
        return cp_doc_error(doc, root->line,
                            "expected both image_width and image_height, or neither");

    int fisheye = 0;
    const cp_doc_node *fisheye_node = cp_doc_get(root, "fisheye_model");
    if (fisheye_node) {
        long long value = 0;
        CP_TRY(cp_doc_integer(doc, fisheye_node, "fisheye_model", 0, 1, &value));
        fisheye = value != 0;
    }
    const cp_doc_node *d_node = cp_doc_get(root, "distortion_coefficients");
    if (d_node) {
        double *d = NULL;
        size_t n = 0;
        CP_TRY(read_vector(doc, d_node, "distortion_coefficients", &d, &n));
        camproj_status status =
            n == 0 ? CAMPROJ_OK
                   : cp_calib_set_distortion(doc, d_node->line,
                                             fisheye ? CAMPROJ_DISTORTION_KANNALA_BRANDT
                                                     : CAMPROJ_DISTORTION_BROWN_CONRADY,
                                             d, n, out);
        free(d);
        CP_TRY(status);
    }

    const cp_doc_node *e_node = cp_doc_get(root, "extrinsic_parameters");
    if (e_node) {
        double *e = NULL;
        size_t rows = 0, cols = 0;
        CP_TRY(cp_doc_matrix(doc, e_node, "extrinsic_parameters (rvec | tvec rows)", 0, 6, &e,
                             &rows, &cols));
        if (rows) {
            out->views = calloc(rows, sizeof *out->views);
            if (!out->views) {
                free(e);
                return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "%s: out of memory", doc->name);
            }
            out->view_count = rows;
            for (size_t i = 0; i < rows; i++) {
                const double *row = e + 6 * i;
                out->views[i].rvec = (camproj_vec3){row[0], row[1], row[2]};
                out->views[i].tvec = (camproj_vec3){row[3], row[4], row[5]};
            }
        }
        free(e);
    }

    CP_TRY(read_u32(doc, "board_width", &out->board_width));
    CP_TRY(read_u32(doc, "board_height", &out->board_height));
    unsigned long long corners = (unsigned long long)out->board_width * out->board_height;
    if (corners > CAMPROJ_CALIBRATION_MAX_BOARD_CORNERS) {
        const cp_doc_node *h = cp_doc_get(root, "board_height");
        return cp_doc_error(doc, h ? h->line : 1,
                            "board_width x board_height: %u x %u = %llu inner corners; a "
                            "calibration target has at most %u",
                            out->board_width, out->board_height, corners,
                            CAMPROJ_CALIBRATION_MAX_BOARD_CORNERS);
    }
    const cp_doc_node *sq = cp_doc_get(root, "square_size");
    if (sq) {
        CP_TRY(cp_doc_number(doc, sq, "square_size", &out->square_size));
        if (!(out->square_size > 0.0))
            return cp_doc_error(doc, sq->line, "square_size: expected a size > 0, found %g",
                                out->square_size);
    }

    CP_TRY(cp_doc_fixed_matrix(doc, "rectification_matrix", 3, 3, &out->rectification.m[0][0],
                               &out->has_rectification));
    CP_TRY(cp_doc_fixed_matrix(doc, "projection_matrix", 3, 4, &out->projection.m[0][0],
                               &out->has_projection));
    const cp_doc_node *name = cp_doc_get(root, "camera_name");
    if (name)
        CP_TRY(cp_doc_string(doc, name, "camera_name", out->camera_name, sizeof out->camera_name));
    return CAMPROJ_OK;
}

/* ---- writing ---- */

typedef struct writer {
    cp_text *text;
    int json;
    int first; /* JSON: no comma before the first key */
} writer;

static void key(writer *w, const char *name)
{
    if (w->json)
        cp_text_printf(w->text, "%s\n    \"%s\": ", w->first ? "" : ",", name);
    else
        cp_text_printf(w->text, "%s: ", name);
    w->first = 0;
}

static void end_value(writer *w)
{
    if (!w->json)
        cp_text_printf(w->text, "\n");
}

static void integer(writer *w, const char *name, long long value)
{
    key(w, name);
    cp_text_printf(w->text, "%lld", value);
    end_value(w);
}

static void real(writer *w, const char *name, double value)
{
    key(w, name);
    cp_text_number(w->text, value);
    end_value(w);
}

/* An !!opencv-matrix of doubles, one matrix row per line. */
static void matrix(writer *w, const char *name, const double *data, size_t rows, size_t cols)
{
    key(w, name);
    const char *indent = w->json ? "        " : "   ";
    if (w->json)
        cp_text_printf(w->text,
                       "{\n%s\"type_id\": \"opencv-matrix\",\n%s\"rows\": %zu,\n%s\"cols\": "
                       "%zu,\n%s\"dt\": \"d\",\n%s\"data\": [",
                       indent, indent, rows, indent, cols, indent, indent);
    else
        cp_text_printf(w->text, "!!opencv-matrix\n%srows: %zu\n%scols: %zu\n%sdt: d\n%sdata: [",
                       indent, rows, indent, cols, indent, indent);
    for (size_t r = 0; r < rows; r++) {
        if (r > 0)
            cp_text_printf(w->text, "\n%s   ", indent);
        for (size_t c = 0; c < cols; c++) {
            cp_text_printf(w->text, " ");
            cp_text_number(w->text, data[r * cols + c]);
            if (r + 1 < rows || c + 1 < cols)
                cp_text_printf(w->text, ",");
        }
    }
    cp_text_printf(w->text, " ]");
    if (w->json)
        cp_text_printf(w->text, "\n    }");
    end_value(w);
}

camproj_status cp_write_opencv(const camproj_calibration *cal, int json, cp_text *text)
{
    const camproj_distortion_model lens = cal->distortion.model;
    CP_TRY(cp_format_check_lens(CP_IN_OPENCV, NULL, lens));
    writer w = {text, json, 1};
    cp_text_printf(text, json ? "{" : "%%YAML:1.0\n---\n");
    if (cal->image_width) {
        integer(&w, "image_width", cal->image_width);
        integer(&w, "image_height", cal->image_height);
    }
    if (cal->board_width)
        integer(&w, "board_width", cal->board_width);
    if (cal->board_height)
        integer(&w, "board_height", cal->board_height);
    if (cal->square_size > 0.0)
        real(&w, "square_size", cal->square_size);
    const camproj_intrinsics *k = &cal->intrinsics;
    double km[9] = {k->fx, k->skew, k->cx, 0.0, k->fy, k->cy, 0.0, 0.0, 1.0};
    const camproj_distortion *d = &cal->distortion;
    if (d->model == CAMPROJ_DISTORTION_KANNALA_BRANDT)
        integer(&w, "fisheye_model", 1);
    matrix(&w, "camera_matrix", km, 3, 3);
    if (d->model != CAMPROJ_DISTORTION_NONE)
        matrix(&w, "distortion_coefficients", d->coeffs, d->count, 1);
    if (cal->view_count) {
        double *rows = malloc(cal->view_count * 6 * sizeof *rows);
        if (!rows)
            return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "out of memory writing a calibration");
        for (size_t i = 0; i < cal->view_count; i++) {
            const camproj_calibration_view *v = &cal->views[i];
            double row[6] = {v->rvec.x, v->rvec.y, v->rvec.z, v->tvec.x, v->tvec.y, v->tvec.z};
            memcpy(rows + 6 * i, row, sizeof row);
        }
        matrix(&w, "extrinsic_parameters", rows, cal->view_count, 6);
        free(rows);
    }
    if (cal->has_rectification)
        matrix(&w, "rectification_matrix", &cal->rectification.m[0][0], 3, 3);
    if (cal->has_projection)
        matrix(&w, "projection_matrix", &cal->projection.m[0][0], 3, 4);
    if (cal->camera_name[0]) {
        key(&w, "camera_name");
        cp_text_quoted(text, cal->camera_name);
        end_value(&w);
    }
    if (json)
        cp_text_printf(text, "\n}\n");
    return CAMPROJ_OK;
}
