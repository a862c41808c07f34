/* Kalibr's camchain.yaml (camproj/rig.h): camN mappings, each camera relative to the one
 * before (T_cn_cnm1), camera 0 the rig's frame. */
#define _POSIX_C_SOURCE 200809L /* locale_t, through io/file.h */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "core/error.h"
#include "io/calib_internal.h"
#include "io/formats.h"
#include "io/rig_internal.h"

/* A Kalibr camera model: its intrinsics' count, and where fu fv pu pv start. */
typedef struct kalibr_model {
    const char *name;
    size_t intrinsics;
    size_t focal; /* index of fu */
} kalibr_model;

static const kalibr_model models[] = {
    {"pinhole", 4, 0}, {"omni", 5, 1}, {"ds", 6, 2}, {"eucm", 6, 2}};

/* The rows of T_cn_cnm1: four lists of four numbers, a rigid transform. */
static camproj_status read_transform(const cp_doc *doc, const cp_doc_node *node,
                                     const char *what, camproj_extrinsics *out)
{
    camproj_mat4 m;
    if (node->kind != CP_DOC_SEQUENCE || node->count != 4)
        return cp_doc_error(doc, node->line, "%s: expected 4 rows of 4 numbers", what);
    for (int r = 0; r < 4; r++) {
        double row[4];
        size_t n = 0;
        CP_TRY(cp_rig_numbers(doc, node->items[r], node->line, what, row, 4, &n));
        if (n != 4)
            return cp_doc_error(doc, node->items[r]->line, "%s: expected 4 numbers a row", what);
        for (int c = 0; c < 4; c++)
            m.m[r][c] = row[c];
    }
    if (camproj_extrinsics_from_matrix(m, out) != CAMPROJ_OK) {
        char reason[400];
        snprintf(reason, sizeof reason, "%s", camproj_last_error_message());
        return cp_doc_error(doc, node->line, "%s: %s", what, reason);
    }
    return CAMPROJ_OK;
}

static camproj_status read_string(const cp_doc *doc, const cp_doc_node *cam, const char *key,
                                  char *out, size_t cap)
{
    const cp_doc_node *node = cp_doc_get(cam, key);
    if (!node)
        return cp_doc_error(doc, cam->line, "expected a %s key", key);
    return cp_doc_string(doc, node, key, out, cap);
}

static camproj_status read_camera(const cp_doc *doc, const cp_doc_node *cam, size_t index,
                                  camproj_rig *rig)
{
    camproj_rig_camera *out = &rig->cameras[index];
    if (cam->kind != CP_DOC_MAPPING)
        return cp_doc_error(doc, cam->line, "cam%zu: expected a mapping", index);
    char model_name[32], lens_name[32];
    CP_TRY(read_string(doc, cam, "camera_model", model_name, sizeof model_name));
    const kalibr_model *model = NULL;
    for (size_t i = 0; i < sizeof models / sizeof models[0]; i++)
        if (strcmp(models[i].name, model_name) == 0)
            model = &models[i];
    const cp_doc_node *model_node = cp_doc_get(cam, "camera_model");
    if (!model)
        return cp_doc_error(doc, model_node->line,
                            "camera_model: expected pinhole, omni, ds or eucm, found \"%s\"",
                            model_name);
    double intr[6];
    size_t n = 0;
    const cp_doc_node *intr_node = cp_doc_get(cam, "intrinsics");
    CP_TRY(cp_rig_numbers(doc, intr_node, cam->line, "intrinsics", intr, 6, &n));
    if (n != model->intrinsics)
        return cp_doc_error(doc, intr_node->line, "intrinsics: camera_model %s has %zu, found %zu",
                            model->name, model->intrinsics, n);
    CP_TRY(read_string(doc, cam, "distortion_model", lens_name, sizeof lens_name));
    const cp_doc_node *lens_node = cp_doc_get(cam, "distortion_model");
    double d[4] = {0};
    size_t nd = 0;
    const cp_doc_node *coeff_node = cp_doc_get(cam, "distortion_coeffs");
    CP_TRY(cp_rig_numbers(doc, coeff_node, cam->line, "distortion_coeffs", d, 4, &nd));
    static const struct {
        const char *name;
        size_t count;
    } lenses[] = {{"none", 0}, {"radtan", 4}, {"equidistant", 4}, {"fov", 1}};
    size_t lens = 0;
    while (lens < 4 && strcmp(lenses[lens].name, lens_name) != 0)
        lens++;
    if (lens == 4)
        return cp_doc_error(doc, lens_node->line,
                            "distortion_model: expected radtan, equidistant, fov or none, found "
                            "\"%s\"",
                            lens_name);
    if (nd != lenses[lens].count)
        return cp_doc_error(doc, coeff_node->line, "distortion_coeffs: %s takes %zu, found %zu",
                            lens_name, lenses[lens].count, nd);
    const bool pinhole = model == &models[0], omni = model == &models[1];
    if (!(pinhole || (omni && lens <= 1) || lens == 0))
        return cp_doc_error(doc, lens_node->line,
                            "camera_model %s with distortion_model %s is not one of camproj's "
                            "lenses",
                            model->name, lens_name);
    const double *k = intr + model->focal;
    double coeffs[5] = {0};
    camproj_distortion_model lens_model = CAMPROJ_DISTORTION_NONE;
    unsigned count = 0;
    if (omni) { /* Mei: xi, then radtan's k1 k2 p1 p2 (zero for none) */
        lens_model = CAMPROJ_DISTORTION_MEI, count = 5;
        coeffs[0] = intr[0];
        memcpy(coeffs + 1, d, sizeof d);
    } else if (!pinhole) {
        lens_model = strcmp(model->name, "ds") == 0 ? CAMPROJ_DISTORTION_DOUBLE_SPHERE
                                                     : CAMPROJ_DISTORTION_EXTENDED_UNIFIED;
        count = 2;
        coeffs[0] = intr[0], coeffs[1] = intr[1];
    } else if (lens > 0) {
        static const camproj_distortion_model pinhole_lenses[4] = {
            CAMPROJ_DISTORTION_NONE, CAMPROJ_DISTORTION_BROWN_CONRADY,
            CAMPROJ_DISTORTION_KANNALA_BRANDT, CAMPROJ_DISTORTION_FOV};
        lens_model = pinhole_lenses[lens], count = (unsigned)nd;
        memcpy(coeffs, d, sizeof d);
    }
    CP_TRY(cp_rig_set_camera(doc, intr_node->line, k, lens_model, coeffs, count, out));
    CP_TRY(cp_rig_resolution(doc, cp_doc_get(cam, "resolution"), cam->line, &out->image_width,
                             &out->image_height));
    const cp_doc_node *t = cp_doc_get(cam, "T_cn_cnm1");
    if (index == 0) {
        /* A camchain-imucam's cam0 says where the IMU is: then the IMU's frame is the rig's. */
        const cp_doc_node *imu = cp_doc_get(cam, "T_cam_imu");
        out->from_rig = camproj_extrinsics_identity();
        if (imu)
            CP_TRY(read_transform(doc, imu, "T_cam_imu", &out->from_rig));
        t = imu;
    } else {
        if (!t)
            return cp_doc_error(doc, cam->line, "cam%zu: expected T_cn_cnm1 (its pose relative "
                                                "to cam%zu)",
                                index, index - 1);
        camproj_extrinsics rel;
        CP_TRY(read_transform(doc, t, "T_cn_cnm1", &rel));
        out->from_rig = cp_extrinsics_compose(&rel, &rig->cameras[index - 1].from_rig);
    }
    /* The chain composed: still a camera (finite, rigid) after every step. */
    rig->camera_count = index + 1;
    camproj_camera check;
    if (camproj_rig_get_camera(rig, index, &check) != CAMPROJ_OK) {
        char reason[400];
        snprintf(reason, sizeof reason, "%s", camproj_last_error_message());
        return cp_doc_error(doc, t ? t->line : cam->line, "cam%zu: %s", index, reason);
    }
    return CAMPROJ_OK;
}

camproj_status cp_read_kalibr(const cp_doc *doc, camproj_rig *out)
{
    for (size_t i = 0; i <= CAMPROJ_RIG_MAX_CAMERAS; i++) {
        char key[16];
        snprintf(key, sizeof key, "cam%zu", i);
        const cp_doc_node *cam = cp_doc_get(doc->root, key);
        if (!cam)
            break;
        if (i == CAMPROJ_RIG_MAX_CAMERAS)
            return cp_doc_error(doc, cam->line, "more than %d cameras", CAMPROJ_RIG_MAX_CAMERAS);
        CP_TRY(read_camera(doc, cam, i, out));
    }
    if (out->camera_count == 0)
        return cp_doc_error(doc, doc->root->line, "expected cam0 (a Kalibr camchain)");
    return CAMPROJ_OK;
}

static void numbers(cp_text *text, const double *v, size_t n)
{
    cp_text_printf(text, "[");
    for (size_t i = 0; i < n; i++) {
        if (i)
            cp_text_printf(text, ", ");
        cp_text_number(text, v[i]);
    }
    cp_text_printf(text, "]");
}

static void write_transform(cp_text *text, const char *key, const camproj_extrinsics *e)
{
    cp_text_printf(text, "  %s:\n", key);
    for (int r = 0; r < 3; r++) {
        const double row[4] = {e->R.m[r][0], e->R.m[r][1], e->R.m[r][2], (&e->t.x)[r]};
        cp_text_printf(text, "  - ");
        numbers(text, row, 4);
        cp_text_printf(text, "\n");
    }
    cp_text_printf(text, "  - [0.0, 0.0, 0.0, 1.0]\n");
}

camproj_status cp_write_kalibr(const camproj_rig *rig, cp_text *text)
{
    /* A rig whose frame is not camera 0's (Basalt's IMU) keeps it as camchain-imucam's
     * T_cam_imu, written for every camera as Kalibr does. */
    const camproj_extrinsics eye = camproj_extrinsics_identity();
    const bool imu = memcmp(&rig->cameras[0].from_rig, &eye, sizeof eye) != 0;
    for (size_t i = 0; i < rig->camera_count; i++) {
        const camproj_rig_camera *c = &rig->cameras[i];
        const camproj_distortion *d = &c->distortion;
        char what[32];
        snprintf(what, sizeof what, "camera %zu", i);
        CP_TRY(cp_format_check_lens(CP_IN_KALIBR, what, d->model));
        const double focal[4] = {c->intrinsics.fx, c->intrinsics.fy, c->intrinsics.cx,
                                 c->intrinsics.cy};
        double intr[6], coeffs[4] = {0};
        size_t n_intr = 4, n_coeffs = 0;
        const char *model = "pinhole", *lens = "none";
        switch (d->model) {
        case CAMPROJ_DISTORTION_NONE: break;
        case CAMPROJ_DISTORTION_BROWN_CONRADY:
            if (!cp_calib_zero_from(d, 4))
                return cp_error(CAMPROJ_ERROR_UNSUPPORTED,
                                "camera %zu: Kalibr's radtan has k1 k2 p1 p2 only (coefficients 5 "
                                "to %u are not all zero)",
                                i, d->count);
            lens = "radtan", n_coeffs = 4;
            memcpy(coeffs, d->coeffs, sizeof coeffs);
            break;
        case CAMPROJ_DISTORTION_KANNALA_BRANDT:
            lens = "equidistant", n_coeffs = 4;
            memcpy(coeffs, d->coeffs, sizeof coeffs);
            break;
        case CAMPROJ_DISTORTION_FOV: lens = "fov", n_coeffs = 1, coeffs[0] = d->coeffs[0]; break;
        case CAMPROJ_DISTORTION_MEI: {
            model = "omni", n_intr = 5, intr[0] = d->coeffs[0];
            const bool plain = cp_calib_zero_from(d, 1);
            lens = plain ? "none" : "radtan", n_coeffs = plain ? 0 : 4;
            memcpy(coeffs, d->coeffs + 1, sizeof coeffs);
            break;
        }
        case CAMPROJ_DISTORTION_DOUBLE_SPHERE:
        case CAMPROJ_DISTORTION_EXTENDED_UNIFIED:
        case CAMPROJ_DISTORTION_UNIFIED:
            /* UCM is EUCM with beta = 1, which Kalibr has. */
            model = d->model == CAMPROJ_DISTORTION_DOUBLE_SPHERE ? "ds" : "eucm", n_intr = 6;
            intr[0] = d->coeffs[0];
            intr[1] = d->model == CAMPROJ_DISTORTION_UNIFIED ? 1.0 : d->coeffs[1];
            break;
        default: /* the list and this switch disagree */
            return cp_error(CAMPROJ_ERROR_UNSUPPORTED, "camera %zu: no Kalibr model for the lens %s",
                            i, camproj_distortion_model_name(d->model));
        }
        memcpy(intr + (n_intr - 4), focal, sizeof focal);
        cp_text_printf(text, "cam%zu:\n  camera_model: %s\n  intrinsics: ", i, model);
        numbers(text, intr, n_intr);
        cp_text_printf(text, "\n  distortion_model: %s\n  distortion_coeffs: ", lens);
        numbers(text, coeffs, n_coeffs);
        cp_text_printf(text, "\n  resolution: [%u, %u]\n", c->image_width, c->image_height);
        if (imu)
            write_transform(text, "T_cam_imu", &c->from_rig);
        if (i == 0)
            continue;
        const camproj_extrinsics prev = cp_extrinsics_inverse(&rig->cameras[i - 1].from_rig);
        const camproj_extrinsics rel = cp_extrinsics_compose(&c->from_rig, &prev);
        write_transform(text, "T_cn_cnm1", &rel);
    }
    return CAMPROJ_OK;
}
