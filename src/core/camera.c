#include "camproj/camera.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/camera_internal.h"
#include "core/error.h"
#include "core/lens.h"
#include "core/linalg.h"

#define CP_PI 3.14159265358979323846

camproj_status cp_check_intrinsics(const camproj_intrinsics *k, const char *name)
{
    if (!(isfinite(k->fx) && k->fx > 0.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "%s.fx = %g: focal lengths must be finite and > 0", name, k->fx);
    if (!(isfinite(k->fy) && k->fy > 0.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "%s.fy = %g: focal lengths must be finite and > 0", name, k->fy);
    if (!(isfinite(k->skew) && isfinite(k->cx) && isfinite(k->cy)))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s: skew, cx and cy must be finite", name);
    return CAMPROJ_OK;
}

camproj_status camproj_intrinsics_from_pixels(double fx, double fy, double skew, double cx,
                                              double cy, camproj_intrinsics *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    camproj_intrinsics k = {fx, fy, skew, cx, cy};
    CP_TRY(cp_check_intrinsics(&k, "intrinsics"));
    *out = k;
    return CAMPROJ_OK;
}

camproj_status camproj_intrinsics_from_physical(double f_mm, double k_u, double k_v, double u0,
                                                double v0, double theta, camproj_intrinsics *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    if (!(isfinite(f_mm) && f_mm > 0.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "f_mm = %g must be finite and > 0", f_mm);
    if (!(isfinite(k_u) && k_u > 0.0 && isfinite(k_v) && k_v > 0.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "pixel densities k_u = %g, k_v = %g must be finite and > 0", k_u, k_v);
    if (!(isfinite(theta) && theta > 0.0 && theta < CP_PI))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "theta = %g rad: the angle between pixel axes must lie in (0, pi)", theta);
    double alpha = f_mm * k_u, beta = f_mm * k_v;
    /* cos(pi/2) is 6e-17 in doubles: rectangular pixels must give an exact zero skew. */
    double cot = fabs(theta - CP_PI / 2) < 1e-15 ? 0.0 : cos(theta) / sin(theta);
    camproj_intrinsics k = {alpha, beta / sin(theta), -alpha * cot, u0, v0};
    CP_TRY(cp_check_intrinsics(&k, "intrinsics"));
    *out = k;
    return CAMPROJ_OK;
}

camproj_status camproj_intrinsics_to_matrix(const camproj_intrinsics *k, camproj_mat3 *out)
{
    CP_CHECK_NOT_NULL(k, "intrinsics");
    CP_CHECK_NOT_NULL(out, "out");
    CP_TRY(cp_check_intrinsics(k, "intrinsics"));
    camproj_mat3 m = {{{k->fx, k->skew, k->cx}, {0, k->fy, k->cy}, {0, 0, 1}}};
    *out = m;
    return CAMPROJ_OK;
}

camproj_status camproj_intrinsics_from_matrix(camproj_mat3 m, camproj_intrinsics *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    if (!cp_all_finite(&m.m[0][0], 9))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "K has a non-finite entry");
    double w = m.m[2][2];
    if (w == 0.0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "K[2][2] is 0");
    double scale = 0.0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            scale = fmax(scale, fabs(m.m[i][j]));
    double tol = 1e-12 * scale;
    if (fabs(m.m[1][0]) > tol || fabs(m.m[2][0]) > tol || fabs(m.m[2][1]) > tol)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "K is not upper triangular (K[1][0] = %g, K[2][0] = %g, K[2][1] = %g)",
                        m.m[1][0], m.m[2][0], m.m[2][1]);
    camproj_intrinsics k = {m.m[0][0] / w, m.m[1][1] / w, m.m[0][1] / w, m.m[0][2] / w,
                            m.m[1][2] / w};
    CP_TRY(cp_check_intrinsics(&k, "K"));
    *out = k;
    return CAMPROJ_OK;
}

camproj_status cp_check_camera(const camproj_camera *cam, const char *name)
{
    if (cam->model != CAMPROJ_CAMERA_PERSPECTIVE && cam->model != CAMPROJ_CAMERA_WEAK_PERSPECTIVE &&
        cam->model != CAMPROJ_CAMERA_AFFINE)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s.model %d is not a camera model", name,
                        (int)cam->model);
    char field[64];
    snprintf(field, sizeof field, "%s.extrinsics.R", name);
    CP_TRY(cp_check_rotation(cam->extrinsics.R, field));
    const camproj_vec3 *t = &cam->extrinsics.t;
    if (!(isfinite(t->x) && isfinite(t->y) && isfinite(t->z)))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s.extrinsics.t is not finite", name);
    if ((cam->image_width == 0) != (cam->image_height == 0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "%s image size %ux%u: give both dimensions or neither", name,
                        cam->image_width, cam->image_height);
    snprintf(field, sizeof field, "%s.distortion", name);
    CP_TRY(cp_check_distortion(&cam->distortion, field));
    if (cam->model == CAMPROJ_CAMERA_AFFINE) {
        if (!cp_all_finite(&cam->affine[0][0], 8))
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s.affine has a non-finite entry",
                            name);
        if (cam->distortion.model != CAMPROJ_DISTORTION_NONE)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                            "%s: an affine camera maps straight to pixels and takes no lens "
                            "distortion",
                            name);
        return CAMPROJ_OK;
    }
    if (cam->image_plane != CAMPROJ_IMAGE_PLANE_FRONT &&
        cam->image_plane != CAMPROJ_IMAGE_PLANE_INVERTED)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s.image_plane %d is not valid", name,
                        (int)cam->image_plane);
    snprintf(field, sizeof field, "%s.intrinsics", name);
    CP_TRY(cp_check_intrinsics(&cam->intrinsics, field));
    if (cam->model == CAMPROJ_CAMERA_WEAK_PERSPECTIVE &&
        !(isfinite(cam->reference_depth) && cam->reference_depth > 0.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "%s.reference_depth = %g must be finite and > 0", name,
                        cam->reference_depth);
    return CAMPROJ_OK;
}

camproj_status camproj_camera_validate(const camproj_camera *camera)
{
    CP_CHECK_NOT_NULL(camera, "camera");
    return cp_check_camera(camera, "camera");
}

camproj_status cp_check_unprojectable(const camproj_camera *cam)
{
    if (cam->model != CAMPROJ_CAMERA_AFFINE)
        return CAMPROJ_OK;
    const double(*a)[4] = cam->affine;
    double det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    double scale = fmax(fmax(fabs(a[0][0]), fabs(a[0][1])), fmax(fabs(a[1][0]), fabs(a[1][1])));
    if (!(fabs(det) > CP_SINGULAR_TOLERANCE * scale * scale))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "affine camera: its 2x2 block on (x, y) is singular, so a pixel and a "
                        "depth do not determine a point");
    return CAMPROJ_OK;
}

static void camera_defaults(camproj_camera *c)
{
    memset(c, 0, sizeof *c);
    c->extrinsics = camproj_extrinsics_identity();
    c->distortion = camproj_distortion_none();
    c->reference_depth = 1.0;
}

camproj_status camproj_camera_init_perspective(const camproj_intrinsics *intrinsics,
                                               const camproj_extrinsics *extrinsics,
                                               const camproj_distortion *distortion,
                                               uint32_t image_width, uint32_t image_height,
                                               camproj_camera *out)
{
    CP_CHECK_NOT_NULL(intrinsics, "intrinsics");
    CP_CHECK_NOT_NULL(out, "out");
    camproj_camera c;
    camera_defaults(&c);
    c.model = CAMPROJ_CAMERA_PERSPECTIVE;
    c.intrinsics = *intrinsics;
    if (extrinsics)
        c.extrinsics = *extrinsics;
    if (distortion) {
        c.distortion = *distortion;
        CP_TRY(cp_check_distortion(&c.distortion, "distortion"));
    }
    c.image_width = image_width;
    c.image_height = image_height;
    CP_TRY(cp_check_camera(&c, "camera"));
    *out = c;
    return CAMPROJ_OK;
}

camproj_status camproj_camera_init_weak_perspective(const camproj_camera *perspective,
                                                    double reference_depth, camproj_camera *out)
{
    CP_CHECK_NOT_NULL(perspective, "perspective");
    CP_CHECK_NOT_NULL(out, "out");
    CP_TRY(cp_check_camera(perspective, "perspective"));
    if (perspective->model != CAMPROJ_CAMERA_PERSPECTIVE)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "perspective.model is not PERSPECTIVE");
    camproj_camera c = *perspective;
    c.model = CAMPROJ_CAMERA_WEAK_PERSPECTIVE;
    c.reference_depth = reference_depth;
    CP_TRY(cp_check_camera(&c, "camera"));
    *out = c;
    return CAMPROJ_OK;
}

camproj_status camproj_camera_init_affine(camproj_mat34 matrix, uint32_t image_width,
                                          uint32_t image_height, camproj_camera *out)
{
    const camproj_mat34 *m = &matrix;
    CP_CHECK_NOT_NULL(out, "out");
    if (!cp_all_finite(&m->m[0][0], 12))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "matrix has a non-finite entry");
    const double *last = m->m[2];
    double scale = 0.0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 4; j++)
            scale = fmax(scale, fabs(m->m[i][j]));
    double tol = CP_STRUCTURE_TOLERANCE * fmax(1.0, scale);
    if (fabs(last[0]) > tol || fabs(last[1]) > tol || fabs(last[2]) > tol ||
        fabs(last[3] - 1.0) > tol)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "an affine camera's last row must be (0 0 0 1), not (%g %g %g %g)", last[0],
                        last[1], last[2], last[3]);
    camproj_camera c;
    camera_defaults(&c);
    c.model = CAMPROJ_CAMERA_AFFINE;
    memcpy(c.affine, m->m, sizeof c.affine);
    c.image_width = image_width;
    c.image_height = image_height;
    CP_TRY(cp_check_camera(&c, "camera"));
    *out = c;
    return CAMPROJ_OK;
}

camproj_status camproj_camera_init_orthographic(double sx, double sy, double cx, double cy,
                                                const camproj_extrinsics *extrinsics,
                                                uint32_t image_width, uint32_t image_height,
                                                camproj_camera *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    if (!(isfinite(sx) && sx > 0.0 && isfinite(sy) && sy > 0.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "orthographic scales sx = %g, sy = %g must be finite and > 0", sx, sy);
    if (!(isfinite(cx) && isfinite(cy)))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "cx, cy must be finite");
    camproj_camera c;
    camera_defaults(&c);
    c.model = CAMPROJ_CAMERA_AFFINE;
    if (extrinsics)
        c.extrinsics = *extrinsics;
    double a[2][4] = {{sx, 0, 0, cx}, {0, sy, 0, cy}};
    memcpy(c.affine, a, sizeof a);
    c.image_width = image_width;
    c.image_height = image_height;
    CP_TRY(cp_check_camera(&c, "camera"));
    *out = c;
    return CAMPROJ_OK;
}

camproj_status camproj_camera_projection_matrix(const camproj_camera *camera, camproj_mat34 *out)
{
    CP_CHECK_NOT_NULL(camera, "camera");
    CP_CHECK_NOT_NULL(out, "out");
    CP_TRY(cp_check_camera(camera, "camera"));
    /* [R* | t*] as a 3x4 block. */
    double rt[3][4];
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++)
            rt[i][j] = camera->extrinsics.R.m[i][j];
    }
    rt[0][3] = camera->extrinsics.t.x;
    rt[1][3] = camera->extrinsics.t.y;
    rt[2][3] = camera->extrinsics.t.z;
    camproj_mat34 p;
    if (camera->model == CAMPROJ_CAMERA_AFFINE) {
        const double(*a)[4] = camera->affine;
        for (int i = 0; i < 2; i++)
            for (int j = 0; j < 4; j++)
                p.m[i][j] = a[i][0] * rt[0][j] + a[i][1] * rt[1][j] + a[i][2] * rt[2][j] +
                            (j == 3 ? a[i][3] : 0.0);
        p.m[2][0] = p.m[2][1] = p.m[2][2] = 0.0;
        p.m[2][3] = 1.0;
    } else {
        const camproj_intrinsics *k = &camera->intrinsics;
        double s = camera->image_plane == CAMPROJ_IMAGE_PLANE_INVERTED ? -1.0 : 1.0;
        /* Rows of the normalised projection: (s x, s y, z), or (s x / z0, s y / z0, 1). */
        double n[3][4];
        for (int j = 0; j < 4; j++) {
            if (camera->model == CAMPROJ_CAMERA_PERSPECTIVE) {
                n[0][j] = s * rt[0][j];
                n[1][j] = s * rt[1][j];
                n[2][j] = rt[2][j];
            } else {
                n[0][j] = s * rt[0][j] / camera->reference_depth;
                n[1][j] = s * rt[1][j] / camera->reference_depth;
                n[2][j] = j == 3 ? 1.0 : 0.0;
            }
        }
        for (int j = 0; j < 4; j++) {
            p.m[0][j] = k->fx * n[0][j] + k->skew * n[1][j] + k->cx * n[2][j];
            p.m[1][j] = k->fy * n[1][j] + k->cy * n[2][j];
            p.m[2][j] = n[2][j];
        }
    }
    *out = p;
    return CAMPROJ_OK;
}

/* Removes from v its components along the unit vectors u[0..n), twice (classical
 * Gram-Schmidt with reorthogonalisation: orthogonal to working precision). */
static camproj_vec3 orthogonalise(camproj_vec3 v, const camproj_vec3 *u, int n, double *coef)
{
    for (int i = 0; i < n; i++)
        coef[i] = 0.0;
    for (int pass = 0; pass < 2; pass++) {
        for (int i = 0; i < n; i++) {
            double c = cp_vec3_dot(v, u[i]);
            coef[i] += c;
            v = cp_vec3_sub(v, cp_vec3_scale(u[i], c));
        }
    }
    return v;
}

camproj_status camproj_decompose_projection_matrix(camproj_mat34 matrix,
                                                   camproj_intrinsics *intrinsics,
                                                   camproj_extrinsics *extrinsics,
                                                   camproj_vec3 *centre)
{
    const camproj_mat34 *p = &matrix;
    CP_CHECK_NOT_NULL(intrinsics, "intrinsics");
    CP_CHECK_NOT_NULL(extrinsics, "extrinsics");
    if (!cp_all_finite(&p->m[0][0], 12))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "P has a non-finite entry");
    /* Any non-zero scale of P is the same camera (camera.h): bring its largest entry to
     * [0.5, 1) by a power of two, exactly, so that the determinant below neither
     * overflows (P x 1e200) nor underflows (P x 1e-200). */
    double largest = 0.0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 4; j++)
            largest = fmax(largest, fabs(matrix.m[i][j]));
    if (largest > 0.0) {
        int exponent = 0;
        (void)frexp(largest, &exponent);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 4; j++)
                matrix.m[i][j] = ldexp(matrix.m[i][j], -exponent);
    }
    camproj_mat3 m;
    double scale = 0.0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            m.m[i][j] = p->m[i][j];
            scale = fmax(scale, fabs(p->m[i][j]));
        }
    double det = cp_mat3_det(m);
    if (!(fabs(det) > CP_SINGULAR_TOLERANCE * scale * scale * scale))
        return cp_error(CAMPROJ_ERROR_SINGULAR,
                        "P's left 3x3 block is singular: not a finite perspective camera");
    /* P and -P are the same camera; the sign that makes det > 0 gives a proper rotation. */
    double sign = det > 0.0 ? 1.0 : -1.0;
    camproj_vec3 rows[3], r[3];
    for (int i = 0; i < 3; i++) {
        rows[i].x = sign * m.m[i][0];
        rows[i].y = sign * m.m[i][1];
        rows[i].z = sign * m.m[i][2];
    }
    /* RQ from the bottom row up: M = K R with K upper triangular, diagonal > 0. */
    double k[3][3] = {{0}};
    double coef[2];
    k[2][2] = cp_vec3_norm(rows[2]);
    r[2] = cp_vec3_scale(rows[2], 1.0 / k[2][2]);
    camproj_vec3 v = orthogonalise(rows[1], &r[2], 1, coef);
    k[1][2] = coef[0];
    k[1][1] = cp_vec3_norm(v);
    r[1] = cp_vec3_scale(v, 1.0 / k[1][1]);
    camproj_vec3 basis[2] = {r[2], r[1]};
    v = orthogonalise(rows[0], basis, 2, coef);
    k[0][2] = coef[0];
    k[0][1] = coef[1];
    k[0][0] = cp_vec3_norm(v);
    r[0] = cp_vec3_scale(v, 1.0 / k[0][0]);
    /* t = K^-1 p4 with the unnormalised K (back substitution). */
    double p4[3] = {sign * p->m[0][3], sign * p->m[1][3], sign * p->m[2][3]};
    double t2 = p4[2] / k[2][2];
    double t1 = (p4[1] - k[1][2] * t2) / k[1][1];
    double t0 = (p4[0] - k[0][1] * t1 - k[0][2] * t2) / k[0][0];
    camproj_extrinsics e;
    for (int i = 0; i < 3; i++) {
        e.R.m[i][0] = r[i].x;
        e.R.m[i][1] = r[i].y;
        e.R.m[i][2] = r[i].z;
    }
    e.t.x = t0;
    e.t.y = t1;
    e.t.z = t2;
    double w = k[2][2];
    camproj_intrinsics kk = {k[0][0] / w, k[1][1] / w, k[0][1] / w, k[0][2] / w, k[1][2] / w};
    CP_TRY(cp_check_intrinsics(&kk, "decomposed K"));
    *intrinsics = kk;
    *extrinsics = e;
    if (centre)
        *centre = cp_vec3_scale(cp_mat3_apply(cp_mat3_t(e.R), e.t), -1.0);
    return CAMPROJ_OK;
}
