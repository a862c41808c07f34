/* Basalt's calibration JSON (camproj/rig.h): value0 with T_imu_cam, intrinsics and
 * resolution lists, the IMU the rig's frame. */
#define _POSIX_C_SOURCE 200809L /* locale_t, through io/file.h */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "camproj/rotation.h"
#include "core/error.h"
#include "io/calib_internal.h"
#include "io/formats.h"
#include "io/rig_internal.h"

/* A Basalt camera_type: its lens and the names of its parameters after fx fy cx cy. */
typedef struct basalt_type {
    const char *name;
    camproj_distortion_model lens;
    const char *params[9];
} basalt_type;

static const basalt_type types[] = {
    {"pinhole", CAMPROJ_DISTORTION_NONE, {NULL}},
    {"kb4", CAMPROJ_DISTORTION_KANNALA_BRANDT, {"k1", "k2", "k3", "k4", NULL}},
    {"ucm", CAMPROJ_DISTORTION_UNIFIED, {"alpha", NULL}},
    {"eucm", CAMPROJ_DISTORTION_EXTENDED_UNIFIED, {"alpha", "beta", NULL}},
    {"ds", CAMPROJ_DISTORTION_DOUBLE_SPHERE, {"xi", "alpha", NULL}},
    {"fov", CAMPROJ_DISTORTION_FOV, {"w", NULL}},
    {"pinhole-radtan8",
     CAMPROJ_DISTORTION_BROWN_CONRADY,
     {"k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6", "rpmax"}},
};
#define TYPE_COUNT (sizeof types / sizeof types[0])

static camproj_status named(const cp_doc *doc, const cp_doc_node *map, const char *key,
                            double *out)
{
    const cp_doc_node *node = cp_doc_get(map, key);
    if (!node)
        return cp_doc_error(doc, map->line, "expected a \"%s\" value", key);
    return cp_doc_number(doc, node, key, out);
}

static const cp_doc_node *list(const cp_doc *doc, const cp_doc_node *root, const char *key,
                               camproj_status *status)
{
    const cp_doc_node *node = cp_doc_get(root, key);
    if (!node || node->kind != CP_DOC_SEQUENCE)
        *status = cp_doc_error(doc, node ? node->line : root->line, "expected a \"%s\" list", key);
    return node;
}

static camproj_status read_pose(const cp_doc *doc, const cp_doc_node *node, camproj_extrinsics *out)
{
    if (node->kind != CP_DOC_MAPPING)
        return cp_doc_error(doc, node->line, "T_imu_cam: expected {px, py, pz, qx, qy, qz, qw}");
    static const char *const keys[7] = {"px", "py", "pz", "qx", "qy", "qz", "qw"};
    double v[7];
    for (int i = 0; i < 7; i++)
        CP_TRY(named(doc, node, keys[i], &v[i]));
    const double norm = sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
    if (!(fabs(norm - 1.0) <= 1e-6))
        return cp_doc_error(doc, node->line,
                            "T_imu_cam: the quaternion's length is %.17g, not 1 (to 1e-6)", norm);
    camproj_quat q = {v[6], v[3], v[4], v[5]};
    camproj_extrinsics cam_to_imu;
    CP_TRY(camproj_rotation_from_quaternion(q, &cam_to_imu.R));
    cam_to_imu.t = (camproj_vec3){v[0], v[1], v[2]};
    *out = cp_extrinsics_inverse(&cam_to_imu);
    return CAMPROJ_OK;
}

camproj_status cp_read_basalt(const cp_doc *doc, camproj_rig *out)
{
    const cp_doc_node *root = cp_doc_get(doc->root, "value0");
    if (!root || root->kind != CP_DOC_MAPPING)
        return cp_doc_error(doc, doc->root->line, "expected a \"value0\" object");
    camproj_status status = CAMPROJ_OK;
    const cp_doc_node *poses = list(doc, root, "T_imu_cam", &status);
    const cp_doc_node *intr = status == CAMPROJ_OK ? list(doc, root, "intrinsics", &status) : NULL;
    const cp_doc_node *res = status == CAMPROJ_OK ? list(doc, root, "resolution", &status) : NULL;
    CP_TRY(status);
    const size_t n = intr->count;
    if (n == 0 || n > CAMPROJ_RIG_MAX_CAMERAS)
        return cp_doc_error(doc, intr->line, "intrinsics: %zu cameras, expected 1 to %d", n,
                            CAMPROJ_RIG_MAX_CAMERAS);
    if (poses->count != n || res->count != n)
        return cp_doc_error(doc, root->line,
                            "%zu intrinsics, %zu T_imu_cam and %zu resolutions: one of each a "
                            "camera",
                            n, poses->count, res->count);
    for (size_t i = 0; i < n; i++) {
        camproj_rig_camera *cam = &out->cameras[i];
        const cp_doc_node *entry = intr->items[i];
        if (entry->kind != CP_DOC_MAPPING)
            return cp_doc_error(doc, entry->line, "intrinsics: expected {camera_type, intrinsics}");
        const cp_doc_node *type_node = cp_doc_get(entry, "camera_type");
        if (!type_node)
            return cp_doc_error(doc, entry->line, "expected a \"camera_type\"");
        char type_name[32];
        CP_TRY(cp_doc_string(doc, type_node, "camera_type", type_name, sizeof type_name));
        const basalt_type *type = NULL;
        for (size_t t = 0; t < TYPE_COUNT; t++)
            if (strcmp(types[t].name, type_name) == 0)
                type = &types[t];
        if (!type)
            return cp_doc_error(doc, type_node->line,
                                "camera_type: expected pinhole, kb4, ucm, eucm, ds, fov or "
                                "pinhole-radtan8, found \"%s\"",
                                type_name);
        const cp_doc_node *p = cp_doc_get(entry, "intrinsics");
        if (!p || p->kind != CP_DOC_MAPPING)
            return cp_doc_error(doc, entry->line, "expected an \"intrinsics\" object");
        double k[4], coeffs[9] = {0};
        static const char *const focal[4] = {"fx", "fy", "cx", "cy"};
        for (int j = 0; j < 4; j++)
            CP_TRY(named(doc, p, focal[j], &k[j]));
        unsigned count = 0;
        while (count < 9 && type->params[count]) {
            CP_TRY(named(doc, p, type->params[count], &coeffs[count]));
            count++;
        }
        if (type->lens == CAMPROJ_DISTORTION_BROWN_CONRADY)
            count = 8; /* rpmax: camproj's own domain stands for it (rig.h) */
        CP_TRY(cp_rig_set_camera(doc, p->line, k, type->lens, coeffs, count, cam));
        CP_TRY(cp_rig_resolution(doc, res->items[i], res->line, &cam->image_width, &cam->image_height));
        CP_TRY(read_pose(doc, poses->items[i], &cam->from_rig));
        out->camera_count = i + 1;
        camproj_camera check;
        if (camproj_rig_get_camera(out, i, &check) != CAMPROJ_OK) {
            char reason[400];
            snprintf(reason, sizeof reason, "%s", camproj_last_error_message());
            return cp_doc_error(doc, poses->items[i]->line, "camera %zu: %s", i, reason);
        }
    }
    return CAMPROJ_OK;
}

static void value(cp_text *text, const char *key, double v, int last)
{
    cp_text_printf(text, "\"%s\": ", key);
    cp_text_number(text, v);
    cp_text_printf(text, last ? "" : ", ");
}

camproj_status cp_write_basalt(const camproj_rig *rig, cp_text *text)
{
    const basalt_type *chosen[CAMPROJ_RIG_MAX_CAMERAS];
    for (size_t i = 0; i < rig->camera_count; i++) {
        const camproj_distortion *d = &rig->cameras[i].distortion;
        chosen[i] = NULL;
        for (size_t t = 0; t < TYPE_COUNT; t++)
            if (types[t].lens == d->model)
                chosen[i] = &types[t];
        char what[32];
        snprintf(what, sizeof what, "camera %zu", i);
        CP_TRY(cp_format_check_lens(CP_IN_BASALT, what, d->model));
        if (!chosen[i]) /* the list and the table above disagree */
            return cp_error(CAMPROJ_ERROR_UNSUPPORTED, "camera %zu: no Basalt type for the lens %s",
                            i, camproj_distortion_model_name(d->model));
        if (d->model == CAMPROJ_DISTORTION_BROWN_CONRADY && !cp_calib_zero_from(d, 8))
            return cp_error(CAMPROJ_ERROR_UNSUPPORTED,
                            "camera %zu: Basalt's pinhole-radtan8 has 8 coefficients (9 to %u are "
                            "not all zero)",
                            i, d->count);
    }
    cp_text_printf(text, "{\n    \"value0\": {\n        \"T_imu_cam\": [\n");
    for (size_t i = 0; i < rig->camera_count; i++) {
        const camproj_extrinsics cam_to_imu = cp_extrinsics_inverse(&rig->cameras[i].from_rig);
        camproj_quat q;
        CP_TRY(camproj_rotation_to_quaternion(cam_to_imu.R, &q));
        cp_text_printf(text, "            {");
        value(text, "px", cam_to_imu.t.x, 0);
        value(text, "py", cam_to_imu.t.y, 0);
        value(text, "pz", cam_to_imu.t.z, 0);
        value(text, "qx", q.x, 0);
        value(text, "qy", q.y, 0);
        value(text, "qz", q.z, 0);
        value(text, "qw", q.w, 1);
        cp_text_printf(text, "}%s\n", i + 1 < rig->camera_count ? "," : "");
    }
    cp_text_printf(text, "        ],\n        \"intrinsics\": [\n");
    for (size_t i = 0; i < rig->camera_count; i++) {
        const camproj_rig_camera *c = &rig->cameras[i];
        const basalt_type *t = chosen[i];
        cp_text_printf(text, "            {\"camera_type\": \"%s\", \"intrinsics\": {", t->name);
        value(text, "fx", c->intrinsics.fx, 0);
        value(text, "fy", c->intrinsics.fy, 0);
        value(text, "cx", c->intrinsics.cx, 0);
        value(text, "cy", c->intrinsics.cy, t->params[0] == NULL);
        for (unsigned j = 0; j < 9 && t->params[j]; j++) {
            double v = j < c->distortion.count ? c->distortion.coeffs[j] : 0.0;
            if (j == 8) { /* rpmax: camproj's valid radius, 0 when unbounded */
                double r = 0.0;
                CP_TRY(camproj_distortion_valid_domain(&c->distortion, &r, NULL));
                v = isfinite(r) ? r : 0.0;
            }
            value(text, t->params[j], v, j + 1 == 9 || t->params[j + 1] == NULL);
        }
        cp_text_printf(text, "}}%s\n", i + 1 < rig->camera_count ? "," : "");
    }
    cp_text_printf(text, "        ],\n        \"resolution\": [\n");
    for (size_t i = 0; i < rig->camera_count; i++)
        cp_text_printf(text, "            [%u, %u]%s\n", rig->cameras[i].image_width,
                       rig->cameras[i].image_height, i + 1 < rig->camera_count ? "," : "");
    cp_text_printf(text, "        ]\n    }\n}\n");
    return CAMPROJ_OK;
}
