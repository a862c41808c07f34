/* COLMAP's cameras.txt: "CAMERA_ID MODEL WIDTH HEIGHT PARAMS..." per line, '#' comments.
 * The model table and the half-pixel shift are documented in camproj/calibration.h. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/error.h"
#include "io/calib_internal.h"
#include "io/columns.h"
#include "io/formats.h"

typedef enum lens_kind {
    LENS_NONE,
    LENS_RADIAL,
    LENS_FISHEYE,
    LENS_FOV,
    LENS_THIN_PRISM,
    LENS_RAD_TAN_THIN_PRISM
} lens_kind;

static const camproj_distortion_model lens_models[] = {
    CAMPROJ_DISTORTION_NONE,       CAMPROJ_DISTORTION_BROWN_CONRADY,
    CAMPROJ_DISTORTION_KANNALA_BRANDT, CAMPROJ_DISTORTION_FOV,
    CAMPROJ_DISTORTION_THIN_PRISM_FISHEYE, CAMPROJ_DISTORTION_FISHEYE624};

typedef struct colmap_model {
    const char *name;
    unsigned params;  /* parameter count */
    int single_focal; /* f instead of fx, fy */
    lens_kind lens;
    const char *order; /* for messages */
} colmap_model;

static const colmap_model models[] = {
    {"SIMPLE_PINHOLE", 3, 1, LENS_NONE, "f, cx, cy"},
    {"PINHOLE", 4, 0, LENS_NONE, "fx, fy, cx, cy"},
    {"SIMPLE_RADIAL", 4, 1, LENS_RADIAL, "f, cx, cy, k"},
    {"RADIAL", 5, 1, LENS_RADIAL, "f, cx, cy, k1, k2"},
    {"OPENCV", 8, 0, LENS_RADIAL, "fx, fy, cx, cy, k1, k2, p1, p2"},
    {"FULL_OPENCV", 12, 0, LENS_RADIAL, "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6"},
    {"SIMPLE_RADIAL_FISHEYE", 4, 1, LENS_FISHEYE, "f, cx, cy, k"},
    {"RADIAL_FISHEYE", 5, 1, LENS_FISHEYE, "f, cx, cy, k1, k2"},
    {"OPENCV_FISHEYE", 8, 0, LENS_FISHEYE, "fx, fy, cx, cy, k1, k2, k3, k4"},
    {"FOV", 5, 0, LENS_FOV, "fx, fy, cx, cy, omega"},
    {"THIN_PRISM_FISHEYE", 12, 0, LENS_THIN_PRISM,
     "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, sx1, sy1"},
    {"RAD_TAN_THIN_PRISM_FISHEYE", 16, 0, LENS_RAD_TAN_THIN_PRISM,
     "fx, fy, cx, cy, k0, k1, k2, k3, k4, k5, p0, p1, s0, s1, s2, s3"},
};
#define MODEL_COUNT (sizeof models / sizeof models[0])
#define MAX_PARAMS  16 /* RAD_TAN_THIN_PRISM_FISHEYE's, the most of any model above */

/* `doc` has no tree: it names the file for cp_doc_error(). */
static camproj_status read_line(const char *p, const char *end, const cp_doc *doc, unsigned line,
                                camproj_calibration *out)
{
    char token[64];
    int too_long = 0;
    char id[64], model_name[64], width[64], height[64];
    if (!cp_next_column(&p, end, id, sizeof id, &too_long) ||
        !cp_next_column(&p, end, model_name, sizeof model_name, &too_long) ||
        !cp_next_column(&p, end, width, sizeof width, &too_long) ||
        !cp_next_column(&p, end, height, sizeof height, &too_long))
        return cp_doc_error(doc, line, "expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS...%s",
                            too_long ? " (a column is longer than 63 characters)" : "");
    if (!cp_parse_uint32(id, 0xffffffffu, &out->camera_id))
        return cp_doc_error(doc, line, "CAMERA_ID: expected an unsigned integer, found \"%s\"", id);
    const colmap_model *model = NULL;
    for (size_t i = 0; i < MODEL_COUNT; i++)
        if (strcmp(models[i].name, model_name) == 0)
            model = &models[i];
    if (!model)
        return cp_doc_error(doc, line,
                            "MODEL: expected SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, "
                            "OPENCV, FULL_OPENCV, SIMPLE_RADIAL_FISHEYE, RADIAL_FISHEYE, "
                            "OPENCV_FISHEYE, FOV, THIN_PRISM_FISHEYE or "
                            "RAD_TAN_THIN_PRISM_FISHEYE, found \"%s\"",
                            model_name);
    if (!cp_parse_uint32(width, 0x7fffffff, &out->image_width) ||
        !cp_parse_uint32(height, 0x7fffffff, &out->image_height) || out->image_width == 0 ||
        out->image_height == 0)
        return cp_doc_error(doc, line, "WIDTH HEIGHT: expected two integers > 0, found \"%s %s\"",
                            width, height);
    double params[MAX_PARAMS];
    if (model->params > MAX_PARAMS) /* a model added to the table without room for it */
        return cp_error(CAMPROJ_ERROR_UNSUPPORTED, "%s: %u parameters, at most %u are read",
                        model->name, model->params, MAX_PARAMS);
    unsigned n = 0;
    while (cp_next_column(&p, end, token, sizeof token, &too_long)) {
        if (n == model->params)
            return cp_doc_error(doc, line, "%s: expected %u parameters (%s), found more",
                                model->name, model->params, model->order);
        if (!cp_parse_finite(token, &params[n]))
            return cp_doc_error(doc, line,
                                "%s: parameter %u: expected a finite number, found \"%s\"",
                                model->name, n + 1, token);
        n++;
    }
    if (too_long)
        return cp_doc_error(doc, line, "a parameter is longer than 63 characters");
    if (n != model->params)
        return cp_doc_error(doc, line, "%s: expected %u parameters (%s), found %u", model->name,
                            model->params, model->order, n);
    unsigned first_lens = model->single_focal ? 3 : 4;
    double fx = params[0], fy = model->single_focal ? params[0] : params[1];
    double cx = params[first_lens - 2] - 0.5, cy = params[first_lens - 1] - 0.5;
    double k[9] = {fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0};
    CP_TRY(cp_calib_set_camera_matrix(doc, line, k, out));
    unsigned count = model->params - first_lens;
    if (model->lens == LENS_FOV && params[first_lens] == 0.0)
        return CAMPROJ_OK; /* COLMAP's omega = 0 is the pinhole limit */
    if (model->lens >= LENS_FOV)
        return cp_calib_set_distortion(doc, line, lens_models[model->lens], params + first_lens,
                                       count, out);
    if (model->lens != LENS_NONE) {
        /* SIMPLE_RADIAL and RADIAL are k1 (, k2) of OpenCV's four. */
        double lens[8] = {0};
        memcpy(lens, params + first_lens, count * sizeof *lens);
        /* FULL_OPENCV without the rational terms is OpenCV's 5-coefficient lens, which
         * is what it was written from (see cp_write_colmap). */
        if (count == 8 && model->lens == LENS_RADIAL && lens[5] == 0.0 && lens[6] == 0.0 &&
            lens[7] == 0.0)
            count = 5;
        CP_TRY(cp_calib_set_distortion(doc, line, lens_models[model->lens], lens,
                                       count < 4 ? 4 : count, out));
    }
    return CAMPROJ_OK;
}

camproj_status cp_read_colmap(const char *data, size_t size, const char *name,
                              camproj_calibration *out)
{
    const cp_doc doc = {name, NULL, 0};
    const char *p = data, *end = data + size, *q, *eol;
    unsigned line = 0;
    while (cp_next_line(&p, end, &q, &eol)) {
        line++;
        if (!cp_is_comment(q, eol))
            return read_line(q, eol, &doc, line, out); /* the first camera */
    }
    return cp_doc_error(&doc, line ? line : 1,
                        "expected a camera line (CAMERA_ID MODEL WIDTH HEIGHT PARAMS...)");
}

camproj_status cp_write_colmap(const camproj_calibration *cal, cp_text *text)
{
    const camproj_intrinsics *k = &cal->intrinsics;
    const camproj_distortion *d = &cal->distortion;
    if (k->skew != 0.0)
        return cp_error(CAMPROJ_ERROR_UNSUPPORTED, "COLMAP cameras have no skew (skew = %g)",
                        k->skew);
    if (cal->image_width == 0)
        return cp_error(CAMPROJ_ERROR_UNSUPPORTED, "COLMAP cameras need an image size");
    int same_f = k->fx == k->fy;
    double lens[CAMPROJ_MAX_DISTORTION_COEFFS] = {0};
    unsigned lens_count = 0;
    const char *model;
    int single_focal = 0;
    CP_TRY(cp_format_check_lens(CP_IN_COLMAP, NULL, d->model));
    if (d->model == CAMPROJ_DISTORTION_FOV || d->model == CAMPROJ_DISTORTION_THIN_PRISM_FISHEYE ||
        d->model == CAMPROJ_DISTORTION_FISHEYE624) {
        /* The same parameters in the same order. */
        size_t m = 0;
        while (lens_models[models[m].lens] != d->model)
            m++;
        model = models[m].name;
        lens_count = d->count;
    } else if (d->model == CAMPROJ_DISTORTION_NONE) {
        model = same_f ? "SIMPLE_PINHOLE" : "PINHOLE";
        single_focal = same_f;
    } else if (d->model == CAMPROJ_DISTORTION_KANNALA_BRANDT) {
        if (same_f && cp_calib_zero_from(d, 2)) {
            model = d->coeffs[1] == 0.0 ? "SIMPLE_RADIAL_FISHEYE" : "RADIAL_FISHEYE";
            lens_count = d->coeffs[1] == 0.0 ? 1 : 2;
            single_focal = 1;
        } else {
            model = "OPENCV_FISHEYE";
            lens_count = 4;
        }
    } else {
        if (!cp_calib_zero_from(d, 8))
            return cp_error(CAMPROJ_ERROR_UNSUPPORTED,
                            "COLMAP has no thin-prism or tilt terms (coefficients 9 to %u are not "
                            "all zero)",
                            d->count);
        if (same_f && cp_calib_zero_from(d, 2)) {
            model = d->coeffs[1] == 0.0 ? "SIMPLE_RADIAL" : "RADIAL";
            lens_count = d->coeffs[1] == 0.0 ? 1 : 2;
            single_focal = 1;
        } else if (cp_calib_zero_from(d, 4)) {
            model = "OPENCV";
            lens_count = 4;
        } else {
            model = "FULL_OPENCV";
            lens_count = 8;
        }
    }
    memcpy(lens, d->coeffs, sizeof lens);
    cp_text_printf(text,
                   "# Camera list with one line of data per camera:\n"
                   "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
                   "# Number of cameras: 1\n"
                   "%u %s %u %u ",
                   cal->camera_id, model, cal->image_width, cal->image_height);
    cp_text_number(text, k->fx);
    if (!single_focal) {
        cp_text_printf(text, " ");
        cp_text_number(text, k->fy);
    }
    cp_text_printf(text, " ");
    cp_text_number(text, k->cx + 0.5);
    cp_text_printf(text, " ");
    cp_text_number(text, k->cy + 0.5);
    for (unsigned i = 0; i < lens_count; i++) {
        cp_text_printf(text, " ");
        cp_text_number(text, lens[i]);
    }
    cp_text_printf(text, "\n");
    return CAMPROJ_OK;
}
