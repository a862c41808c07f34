#include "camproj/rotation.h"

#include <math.h>

#include "core/error.h"
#include "core/linalg.h"

static camproj_status check_angle(double angle)
{
    if (!isfinite(angle))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "angle is not finite");
    return CAMPROJ_OK;
}

camproj_status camproj_rotation_x(double angle, camproj_mat3 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CP_TRY(check_angle(angle));
    double c = cos(angle), s = sin(angle);
    camproj_mat3 r = {{{1, 0, 0}, {0, c, -s}, {0, s, c}}};
    *out = r;
    return CAMPROJ_OK;
}

camproj_status camproj_rotation_y(double angle, camproj_mat3 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CP_TRY(check_angle(angle));
    double c = cos(angle), s = sin(angle);
    camproj_mat3 r = {{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}};
    *out = r;
    return CAMPROJ_OK;
}

camproj_status camproj_rotation_z(double angle, camproj_mat3 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CP_TRY(check_angle(angle));
    double c = cos(angle), s = sin(angle);
    camproj_mat3 r = {{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
    *out = r;
    return CAMPROJ_OK;
}

/* R = I + sin(a) K + (1 - cos(a)) K^2 for a unit axis; 1 - cos(a) is written as
 * 2 sin^2(a/2), which keeps its relative precision for small angles. */
static camproj_mat3 rodrigues_unit(camproj_vec3 a, double angle)
{
    double s = sin(angle);
    double h = sin(0.5 * angle);
    double c1 = 2.0 * h * h;
    double x = a.x, y = a.y, z = a.z;
    camproj_mat3 r = {{{1.0 - c1 * (y * y + z * z), -s * z + c1 * x * y, s * y + c1 * x * z},
                       {s * z + c1 * x * y, 1.0 - c1 * (x * x + z * z), -s * x + c1 * y * z},
                       {-s * y + c1 * x * z, s * x + c1 * y * z, 1.0 - c1 * (x * x + y * y)}}};
    return r;
}

/* Unit vector of v, scaling first so that huge or tiny vectors neither overflow nor
 * underflow; INVALID_ARGUMENT for a zero or non-finite vector. The scale is a power of
 * two from the largest component's exponent: exact, and defined for subnormal vectors,
 * where 1 / max would overflow to infinity and turn the axis into NaN. */
static camproj_status unit_vector(camproj_vec3 v, const char *name, camproj_vec3 *out, double *norm)
{
    if (!(isfinite(v.x) && isfinite(v.y) && isfinite(v.z)))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s is not finite", name);
    double big = fmax(fabs(v.x), fmax(fabs(v.y), fabs(v.z)));
    if (big == 0.0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s is the zero vector", name);
    int exponent = 0;
    (void)frexp(big, &exponent);
    camproj_vec3 s = {ldexp(v.x, -exponent), ldexp(v.y, -exponent), ldexp(v.z, -exponent)};
    double n = cp_vec3_norm(s);
    *out = cp_vec3_scale(s, 1.0 / n);
    if (norm)
        *norm = ldexp(n, exponent);
    return CAMPROJ_OK;
}

camproj_status camproj_rotation_from_axis_angle(camproj_vec3 axis, double angle, camproj_mat3 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CP_TRY(check_angle(angle));
    camproj_vec3 a = {0, 0, 1};
    CP_TRY(unit_vector(axis, "axis", &a, NULL));
    *out = rodrigues_unit(a, angle);
    return CAMPROJ_OK;
}

camproj_status camproj_rotation_from_rvec(camproj_vec3 rvec, camproj_mat3 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    if (!(isfinite(rvec.x) && isfinite(rvec.y) && isfinite(rvec.z)))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "rvec is not finite");
    if (rvec.x == 0.0 && rvec.y == 0.0 && rvec.z == 0.0) {
        *out = cp_mat3_eye();
        return CAMPROJ_OK;
    }
    camproj_vec3 a = {0, 0, 1};
    double theta = 0.0;
    CP_TRY(unit_vector(rvec, "rvec", &a, &theta));
    *out = rodrigues_unit(a, theta);
    return CAMPROJ_OK;
}

camproj_status camproj_rotation_validate(camproj_mat3 r)
{
    return cp_check_rotation(r, "rotation");
}

/* Shepperd's method: take the square root of the largest of w^2, x^2, y^2, z^2 (each a
 * combination of diagonal entries), then the others from off-diagonal sums/differences. */
static camproj_quat quat_of_rotation(camproj_mat3 r)
{
    double(*m)[3] = r.m;
    double tr = m[0][0] + m[1][1] + m[2][2];
    camproj_quat q;
    if (tr >= m[0][0] && tr >= m[1][1] && tr >= m[2][2]) {
        double s = 2.0 * sqrt(fmax(0.0, 1.0 + tr));
        q.w = 0.25 * s;
        q.x = (m[2][1] - m[1][2]) / s;
        q.y = (m[0][2] - m[2][0]) / s;
        q.z = (m[1][0] - m[0][1]) / s;
    } else if (m[0][0] >= m[1][1] && m[0][0] >= m[2][2]) {
        double s = 2.0 * sqrt(fmax(0.0, 1.0 + m[0][0] - m[1][1] - m[2][2]));
        q.w = (m[2][1] - m[1][2]) / s;
        q.x = 0.25 * s;
        q.y = (m[0][1] + m[1][0]) / s;
        q.z = (m[0][2] + m[2][0]) / s;
    } else if (m[1][1] >= m[2][2]) {
        double s = 2.0 * sqrt(fmax(0.0, 1.0 - m[0][0] + m[1][1] - m[2][2]));
        q.w = (m[0][2] - m[2][0]) / s;
        q.x = (m[0][1] + m[1][0]) / s;
        q.y = 0.25 * s;
        q.z = (m[1][2] + m[2][1]) / s;
    } else {
        double s = 2.0 * sqrt(fmax(0.0, 1.0 - m[0][0] - m[1][1] + m[2][2]));
        q.w = (m[1][0] - m[0][1]) / s;
        q.x = (m[0][2] + m[2][0]) / s;
        q.y = (m[1][2] + m[2][1]) / s;
        q.z = 0.25 * s;
    }
    if (q.w < 0.0) {
        q.w = -q.w;
        q.x = -q.x;
        q.y = -q.y;
        q.z = -q.z;
    }
    double n = sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    q.w /= n;
    q.x /= n;
    q.y /= n;
    q.z /= n;
    return q;
}

camproj_status camproj_rotation_to_quaternion(camproj_mat3 r, camproj_quat *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CP_TRY(cp_check_rotation(r, "rotation"));
    *out = quat_of_rotation(r);
    return CAMPROJ_OK;
}

/* Axis and angle from the quaternion: theta = 2 atan2(|v|, w) is well conditioned at both
 * ends, unlike acos((trace - 1) / 2) near 0 and asin near pi. */
static void axis_angle_of_rotation(camproj_mat3 r, camproj_vec3 *axis, double *angle)
{
    camproj_quat q = quat_of_rotation(r);
    double n = sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
    if (n == 0.0) {
        axis->x = 0.0;
        axis->y = 0.0;
        axis->z = 1.0;
        *angle = 0.0;
        return;
    }
    camproj_vec3 a = {q.x / n, q.y / n, q.z / n};
    if (q.w == 0.0) {
        /* Exactly pi: a and -a are the same rotation; pick a canonical sign. */
        double first = a.x != 0.0 ? a.x : (a.y != 0.0 ? a.y : a.z);
        if (first < 0.0)
            a = cp_vec3_scale(a, -1.0);
    }
    *axis = a;
    *angle = 2.0 * atan2(n, q.w);
}

camproj_status camproj_rotation_to_axis_angle(camproj_mat3 r, camproj_vec3 *axis, double *angle)
{
    CP_CHECK_NOT_NULL(axis, "axis");
    CP_CHECK_NOT_NULL(angle, "angle");
    CP_TRY(cp_check_rotation(r, "rotation"));
    axis_angle_of_rotation(r, axis, angle);
    return CAMPROJ_OK;
}

camproj_status camproj_rotation_to_rvec(camproj_mat3 r, camproj_vec3 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CP_TRY(cp_check_rotation(r, "rotation"));
    camproj_vec3 axis;
    double angle;
    axis_angle_of_rotation(r, &axis, &angle);
    *out = cp_vec3_scale(axis, angle);
    return CAMPROJ_OK;
}

camproj_status camproj_rotation_from_quaternion(camproj_quat q, camproj_mat3 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    if (!(isfinite(q.w) && isfinite(q.x) && isfinite(q.y) && isfinite(q.z)))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "quaternion is not finite");
    double big = fmax(fmax(fabs(q.w), fabs(q.x)), fmax(fabs(q.y), fabs(q.z)));
    if (big == 0.0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "quaternion is zero");
    double w = q.w / big, x = q.x / big, y = q.y / big, z = q.z / big;
    double n = sqrt(w * w + x * x + y * y + z * z);
    w /= n;
    x /= n;
    y /= n;
    z /= n;
    camproj_mat3 r = {{{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                       {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                       {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}}};
    *out = r;
    return CAMPROJ_OK;
}
