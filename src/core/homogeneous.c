#include "camproj/homogeneous.h"

#include <math.h>

#include "core/error.h"
#include "core/linalg.h"

camproj_status camproj_to_homogeneous2(camproj_vec2 p, camproj_vec3 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    if (!(isfinite(p.x) && isfinite(p.y)))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "point has a non-finite coordinate");
    out->x = p.x;
    out->y = p.y;
    out->z = 1.0;
    return CAMPROJ_OK;
}

camproj_status camproj_to_homogeneous3(camproj_vec3 p, camproj_vec4 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    if (!(isfinite(p.x) && isfinite(p.y) && isfinite(p.z)))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "point has a non-finite coordinate");
    out->x = p.x;
    out->y = p.y;
    out->z = p.z;
    out->w = 1.0;
    return CAMPROJ_OK;
}

/* Divides the first n entries of h by h[n] into out; AT_INFINITY if that is impossible. */
static camproj_status divide_by_w(const double *h, int n, double *out)
{
    if (!cp_all_finite(h, (size_t)n + 1))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "homogeneous point has a non-finite entry");
    bool all_zero = true;
    for (int i = 0; i <= n; i++)
        all_zero = all_zero && h[i] == 0.0;
    if (all_zero)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "the zero vector is not a homogeneous point");
    double w = h[n];
    if (w == 0.0)
        return cp_error(CAMPROJ_ERROR_AT_INFINITY, "point at infinity (w = 0)");
    double tmp[3];
    for (int i = 0; i < n; i++) {
        tmp[i] = h[i] / w;
        if (!isfinite(tmp[i]))
            return cp_error(CAMPROJ_ERROR_AT_INFINITY,
                            "point at infinity (w = %g is too small to divide by)", w);
    }
    for (int i = 0; i < n; i++)
        out[i] = tmp[i];
    return CAMPROJ_OK;
}

camproj_status camproj_from_homogeneous2(camproj_vec3 h, camproj_vec2 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    double in[3] = {h.x, h.y, h.z}, r[2] = {0};
    CP_TRY(divide_by_w(in, 2, r));
    out->x = r[0];
    out->y = r[1];
    return CAMPROJ_OK;
}

camproj_status camproj_from_homogeneous3(camproj_vec4 h, camproj_vec3 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    double in[4] = {h.x, h.y, h.z, h.w}, r[3] = {0};
    CP_TRY(divide_by_w(in, 3, r));
    out->x = r[0];
    out->y = r[1];
    out->z = r[2];
    return CAMPROJ_OK;
}

/* Normalises h (n + 1 entries) in place semantics into out: (x/w, .., 1), or the unit
 * direction with w = 0 for a point at infinity. */
static camproj_status normalize(const double *h, int n, double *out)
{
    double r[3] = {0};
    camproj_status s = divide_by_w(h, n, r);
    if (s == CAMPROJ_OK) {
        for (int i = 0; i < n; i++)
            out[i] = r[i];
        out[n] = 1.0;
        return CAMPROJ_OK;
    }
    if (s != CAMPROJ_ERROR_AT_INFINITY)
        return s;
    /* Scale first so that the norm of huge directions cannot overflow. */
    double big = 0.0;
    for (int i = 0; i < n; i++)
        big = fmax(big, fabs(h[i]));
    if (!(big > 0.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "homogeneous point has no direction");
    double norm2 = 0.0;
    for (int i = 0; i < n; i++)
        norm2 += (h[i] / big) * (h[i] / big);
    double inv = 1.0 / (big * sqrt(norm2));
    for (int i = 0; i < n; i++)
        out[i] = h[i] * inv;
    out[n] = 0.0;
    return cp_error(CAMPROJ_ERROR_AT_INFINITY, "point at infinity; wrote its unit direction");
}

camproj_status camproj_normalize_homogeneous2(camproj_vec3 h, camproj_vec3 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    double in[3] = {h.x, h.y, h.z}, r[3] = {0};
    camproj_status s = normalize(in, 2, r);
    if (s == CAMPROJ_OK || s == CAMPROJ_ERROR_AT_INFINITY) {
        out->x = r[0];
        out->y = r[1];
        out->z = r[2];
    }
    return s;
}

camproj_status camproj_normalize_homogeneous3(camproj_vec4 h, camproj_vec4 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    double in[4] = {h.x, h.y, h.z, h.w}, r[4] = {0};
    camproj_status s = normalize(in, 3, r);
    if (s == CAMPROJ_OK || s == CAMPROJ_ERROR_AT_INFINITY) {
        out->x = r[0];
        out->y = r[1];
        out->z = r[2];
        out->w = r[3];
    }
    return s;
}

/* a ~ b iff every 2x2 minor a_i b_j - a_j b_i vanishes (rank one), relative to |a| |b|. */
static camproj_status equivalent(const double *a, const double *b, int n, double rel_tol, int *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    if (!cp_all_finite(a, (size_t)n) || !cp_all_finite(b, (size_t)n))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "homogeneous point has a non-finite entry");
    if (!(rel_tol >= 0.0) || !isfinite(rel_tol))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "rel_tol must be finite and >= 0");
    double na = 0.0, nb = 0.0;
    for (int i = 0; i < n; i++) {
        na += a[i] * a[i];
        nb += b[i] * b[i];
    }
    if (na == 0.0 || nb == 0.0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "the zero vector is not a homogeneous point");
    double limit = rel_tol * sqrt(na) * sqrt(nb);
    int same = 1;
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++)
            if (fabs(a[i] * b[j] - a[j] * b[i]) > limit)
                same = 0;
    *out = same;
    return CAMPROJ_OK;
}

camproj_status camproj_homogeneous2_equivalent(camproj_vec3 a, camproj_vec3 b, double rel_tol,
                                               int *out)
{
    double va[3] = {a.x, a.y, a.z}, vb[3] = {b.x, b.y, b.z};
    return equivalent(va, vb, 3, rel_tol, out);
}

camproj_status camproj_homogeneous3_equivalent(camproj_vec4 a, camproj_vec4 b, double rel_tol,
                                               int *out)
{
    double va[4] = {a.x, a.y, a.z, a.w}, vb[4] = {b.x, b.y, b.z, b.w};
    return equivalent(va, vb, 4, rel_tol, out);
}
