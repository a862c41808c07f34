#include "camproj/transform.h"

#include <math.h>

#include "camproj/rotation.h"
#include "core/error.h"
#include "core/linalg.h"

#define CHECK_FINITE(ptr, n, name)                                                                 \
    do {                                                                                           \
        if (!cp_all_finite((const double *)(ptr), (n)))                                            \
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s has a non-finite value", name);    \
    } while (0)

camproj_mat4 camproj_mat4_identity(void)
{
    camproj_mat4 r = {{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}};
    return r;
}

camproj_mat3 camproj_mat3_identity(void)
{
    return cp_mat3_eye();
}

camproj_status camproj_mat4_from_linear(camproj_mat3 linear, camproj_vec3 t, camproj_mat4 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CHECK_FINITE(&linear, 9, "linear part");
    CHECK_FINITE(&t, 3, "translation");
    camproj_mat4 r = camproj_mat4_identity();
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r.m[i][j] = linear.m[i][j];
    r.m[0][3] = t.x;
    r.m[1][3] = t.y;
    r.m[2][3] = t.z;
    *out = r;
    return CAMPROJ_OK;
}

static camproj_status linear_to_mat4(camproj_status s, camproj_mat3 linear, camproj_mat4 *out)
{
    if (s != CAMPROJ_OK)
        return s;
    camproj_vec3 zero = {0, 0, 0};
    return camproj_mat4_from_linear(linear, zero, out);
}

camproj_status camproj_mat4_translation(camproj_vec3 t, camproj_mat4 *out)
{
    return camproj_mat4_from_linear(cp_mat3_eye(), t, out);
}

camproj_status camproj_mat4_scaling(camproj_vec3 s, camproj_mat4 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CHECK_FINITE(&s, 3, "scale");
    camproj_mat3 d = {{{s.x, 0, 0}, {0, s.y, 0}, {0, 0, s.z}}};
    return linear_to_mat4(CAMPROJ_OK, d, out);
}

camproj_status camproj_mat4_rotation_x(double angle, camproj_mat4 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    camproj_mat3 r;
    return linear_to_mat4(camproj_rotation_x(angle, &r), r, out);
}

camproj_status camproj_mat4_rotation_y(double angle, camproj_mat4 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    camproj_mat3 r;
    return linear_to_mat4(camproj_rotation_y(angle, &r), r, out);
}

camproj_status camproj_mat4_rotation_z(double angle, camproj_mat4 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    camproj_mat3 r;
    return linear_to_mat4(camproj_rotation_z(angle, &r), r, out);
}

camproj_status camproj_mat4_rotation_axis(camproj_vec3 axis, double angle, camproj_mat4 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    camproj_mat3 r;
    return linear_to_mat4(camproj_rotation_from_axis_angle(axis, angle, &r), r, out);
}

camproj_status camproj_mat4_shear(camproj_shear3 h, camproj_mat4 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CHECK_FINITE(&h, 6, "shear");
    camproj_mat3 s = {{{1, h.xy, h.xz}, {h.yx, 1, h.yz}, {h.zx, h.zy, 1}}};
    return linear_to_mat4(CAMPROJ_OK, s, out);
}

camproj_status camproj_mat3_translation(camproj_vec2 t, camproj_mat3 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CHECK_FINITE(&t, 2, "translation");
    camproj_mat3 r = {{{1, 0, t.x}, {0, 1, t.y}, {0, 0, 1}}};
    *out = r;
    return CAMPROJ_OK;
}

camproj_status camproj_mat3_scaling(camproj_vec2 s, camproj_mat3 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CHECK_FINITE(&s, 2, "scale");
    camproj_mat3 r = {{{s.x, 0, 0}, {0, s.y, 0}, {0, 0, 1}}};
    *out = r;
    return CAMPROJ_OK;
}

camproj_status camproj_mat3_rotation(double angle, camproj_mat3 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    if (!isfinite(angle))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "angle is not finite");
    double c = cos(angle), s = sin(angle);
    camproj_mat3 r = {{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
    *out = r;
    return CAMPROJ_OK;
}

camproj_status camproj_mat3_shear(double sx, double sy, camproj_mat3 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    if (!(isfinite(sx) && isfinite(sy)))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "shear is not finite");
    camproj_mat3 r = {{{1, sx, 0}, {sy, 1, 0}, {0, 0, 1}}};
    *out = r;
    return CAMPROJ_OK;
}

camproj_status camproj_mat4_multiply(camproj_mat4 a, camproj_mat4 b, camproj_mat4 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CHECK_FINITE(&a, 16, "a");
    CHECK_FINITE(&b, 16, "b");
    camproj_mat4 r;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            r.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j] +
                        a.m[i][3] * b.m[3][j];
    *out = r;
    return CAMPROJ_OK;
}

camproj_status camproj_mat3_multiply(camproj_mat3 a, camproj_mat3 b, camproj_mat3 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CHECK_FINITE(&a, 9, "a");
    CHECK_FINITE(&b, 9, "b");
    *out = cp_mat3_mul(a, b);
    return CAMPROJ_OK;
}

camproj_status camproj_mat4_transform_homogeneous(camproj_mat4 m, camproj_vec4 h, camproj_vec4 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CHECK_FINITE(&m, 16, "matrix");
    CHECK_FINITE(&h, 4, "point");
    double v[4] = {h.x, h.y, h.z, h.w}, r[4];
    for (int i = 0; i < 4; i++)
        r[i] = m.m[i][0] * v[0] + m.m[i][1] * v[1] + m.m[i][2] * v[2] + m.m[i][3] * v[3];
    out->x = r[0];
    out->y = r[1];
    out->z = r[2];
    out->w = r[3];
    return CAMPROJ_OK;
}

camproj_status camproj_mat4_transform_point(camproj_mat4 m, camproj_vec3 p, camproj_vec3 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    camproj_vec4 h = {p.x, p.y, p.z, 1.0}, r;
    CP_TRY(camproj_mat4_transform_homogeneous(m, h, &r));
    if (r.w == 0.0 || !isfinite(r.x / r.w) || !isfinite(r.y / r.w) || !isfinite(r.z / r.w))
        return cp_error(CAMPROJ_ERROR_AT_INFINITY, "the transform maps the point to infinity");
    out->x = r.x / r.w;
    out->y = r.y / r.w;
    out->z = r.z / r.w;
    return CAMPROJ_OK;
}

camproj_status camproj_mat3_transform_point(camproj_mat3 m, camproj_vec2 p, camproj_vec2 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CHECK_FINITE(&m, 9, "matrix");
    CHECK_FINITE(&p, 2, "point");
    camproj_vec3 r = cp_mat3_apply(m, (camproj_vec3){p.x, p.y, 1.0});
    if (r.z == 0.0 || !isfinite(r.x / r.z) || !isfinite(r.y / r.z))
        return cp_error(CAMPROJ_ERROR_AT_INFINITY, "the transform maps the point to infinity");
    out->x = r.x / r.z;
    out->y = r.y / r.z;
    return CAMPROJ_OK;
}

camproj_status camproj_mat4_inverse(camproj_mat4 m, camproj_mat4 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CHECK_FINITE(&m, 16, "matrix");
    camproj_mat4 r;
    CP_TRY(cp_invert(&m.m[0][0], &r.m[0][0], 4));
    *out = r;
    return CAMPROJ_OK;
}

camproj_status camproj_mat3_inverse(camproj_mat3 m, camproj_mat3 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CHECK_FINITE(&m, 9, "matrix");
    camproj_mat3 r;
    CP_TRY(cp_invert(&m.m[0][0], &r.m[0][0], 3));
    *out = r;
    return CAMPROJ_OK;
}

static double max_abs(const camproj_mat4 *m)
{
    double s = 0.0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            s = fmax(s, fabs(m->m[i][j]));
    return s;
}

/* The last row of an affine transform must be (0 0 0 1). */
static camproj_status check_affine_row(const camproj_mat4 *m, double tol)
{
    if (fabs(m->m[3][0]) > tol || fabs(m->m[3][1]) > tol || fabs(m->m[3][2]) > tol ||
        fabs(m->m[3][3] - 1.0) > tol)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "last row is (%g %g %g %g), not (0 0 0 1)",
                        m->m[3][0], m->m[3][1], m->m[3][2], m->m[3][3]);
    return CAMPROJ_OK;
}

static camproj_status check_zero_translation(const camproj_mat4 *m, double tol)
{
    if (fabs(m->m[0][3]) > tol || fabs(m->m[1][3]) > tol || fabs(m->m[2][3]) > tol)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "matrix has a translation part");
    return CAMPROJ_OK;
}

camproj_status camproj_mat4_inverse_translation(camproj_mat4 m, camproj_mat4 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CHECK_FINITE(&m, 16, "matrix");
    double tol = CP_STRUCTURE_TOLERANCE * fmax(1.0, max_abs(&m));
    CP_TRY(check_affine_row(&m, tol));
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (fabs(m.m[i][j] - (i == j ? 1.0 : 0.0)) > tol)
                return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                                "not a pure translation: linear part is not the identity");
    camproj_vec3 t = {-m.m[0][3], -m.m[1][3], -m.m[2][3]};
    return camproj_mat4_translation(t, out);
}

camproj_status camproj_mat4_inverse_scaling(camproj_mat4 m, camproj_mat4 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CHECK_FINITE(&m, 16, "matrix");
    double tol = CP_STRUCTURE_TOLERANCE * fmax(1.0, max_abs(&m));
    CP_TRY(check_affine_row(&m, tol));
    CP_TRY(check_zero_translation(&m, tol));
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (i != j && fabs(m.m[i][j]) > tol)
                return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                                "not a pure scaling: off-diagonal entry (%d, %d) is %g", i, j,
                                m.m[i][j]);
    for (int i = 0; i < 3; i++)
        if (m.m[i][i] == 0.0 || !isfinite(1.0 / m.m[i][i]))
            return cp_error(CAMPROJ_ERROR_SINGULAR, "scaling factor %d is zero", i);
    camproj_vec3 s = {1.0 / m.m[0][0], 1.0 / m.m[1][1], 1.0 / m.m[2][2]};
    return camproj_mat4_scaling(s, out);
}

camproj_status camproj_mat4_inverse_rotation(camproj_mat4 m, camproj_mat4 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CHECK_FINITE(&m, 16, "matrix");
    double tol = CP_STRUCTURE_TOLERANCE * fmax(1.0, max_abs(&m));
    CP_TRY(check_affine_row(&m, tol));
    CP_TRY(check_zero_translation(&m, tol));
    camproj_mat3 r = camproj_mat4_linear_part(m);
    CP_TRY(cp_check_rotation(r, "rotation part"));
    camproj_vec3 zero = {0, 0, 0};
    return camproj_mat4_from_linear(cp_mat3_t(r), zero, out);
}

camproj_status camproj_mat4_inverse_rigid(camproj_mat4 m, camproj_mat4 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CHECK_FINITE(&m, 16, "matrix");
    double tol = CP_STRUCTURE_TOLERANCE * fmax(1.0, max_abs(&m));
    CP_TRY(check_affine_row(&m, tol));
    camproj_mat3 r = camproj_mat4_linear_part(m);
    CP_TRY(cp_check_rotation(r, "rotation part"));
    camproj_mat3 rt = cp_mat3_t(r);
    camproj_vec3 t = {m.m[0][3], m.m[1][3], m.m[2][3]};
    return camproj_mat4_from_linear(rt, cp_vec3_scale(cp_mat3_apply(rt, t), -1.0), out);
}

camproj_status camproj_mat4_about_point(camproj_mat4 m, camproj_vec3 p, camproj_mat4 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CHECK_FINITE(&p, 3, "point");
    camproj_mat4 to, back, tmp;
    CP_TRY(camproj_mat4_translation(p, &to));
    CP_TRY(camproj_mat4_translation(cp_vec3_scale(p, -1.0), &back));
    CP_TRY(camproj_mat4_multiply(m, back, &tmp));
    return camproj_mat4_multiply(to, tmp, out);
}

camproj_status camproj_mat3_about_point(camproj_mat3 m, camproj_vec2 p, camproj_mat3 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CHECK_FINITE(&p, 2, "point");
    camproj_mat3 to, back, tmp;
    CP_TRY(camproj_mat3_translation(p, &to));
    CP_TRY(camproj_mat3_translation((camproj_vec2){-p.x, -p.y}, &back));
    CP_TRY(camproj_mat3_multiply(m, back, &tmp));
    return camproj_mat3_multiply(to, tmp, out);
}

camproj_mat3 camproj_mat3_transpose(camproj_mat3 m)
{
    return cp_mat3_t(m);
}

double camproj_mat3_determinant(camproj_mat3 m)
{
    return cp_mat3_det(m);
}

camproj_mat3 camproj_mat4_linear_part(camproj_mat4 m)
{
    camproj_mat3 r;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r.m[i][j] = m.m[i][j];
    return r;
}
