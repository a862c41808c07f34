/* The target projections of maps (camproj/maps.h): K for a field of view, R for a yaw,
 * pitch and roll. The rays themselves are cp_view_ray's (shaders/camproj_model.h). */
#include <math.h>

#include "camproj/maps.h"
#include "core/error.h"
#include "core/linalg.h"

#define CP_PI 3.14159265358979323846

camproj_status camproj_view_fov_limits_of(camproj_view_projection projection,
                                          camproj_view_fov_limits *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    camproj_view_fov_limits l = {CP_PI, CP_PI, false, false};
    switch (projection) {
    case CAMPROJ_VIEW_PINHOLE: break;
    case CAMPROJ_VIEW_CYLINDRICAL: l.max_x = 2 * CP_PI, l.max_x_included = true; break;
    case CAMPROJ_VIEW_EQUIRECTANGULAR:
        l.max_x = 2 * CP_PI, l.max_x_included = l.max_y_included = true;
        break;
    case CAMPROJ_VIEW_STEREOGRAPHIC: l.max_x = l.max_y = 2 * CP_PI; break;
    default:
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "projection %d is not a view projection",
                        (int)projection);
    }
    *out = l;
    return CAMPROJ_OK;
}

camproj_status camproj_view_intrinsics(camproj_view_projection projection, uint32_t width,
                                       uint32_t height, double fov_x, double fov_y,
                                       camproj_intrinsics *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    if (width == 0 || height == 0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "the view's size %u x %u is empty", width,
                        height);
    camproj_view_fov_limits lim;
    CP_TRY(camproj_view_fov_limits_of(projection, &lim));
    const double fov[2] = {fov_x, fov_y}, max[2] = {lim.max_x, lim.max_y};
    const bool included[2] = {lim.max_x_included, lim.max_y_included};
    for (int a = 0; a < 2; a++)
        if (!(fov[a] > 0.0 && (included[a] ? fov[a] <= max[a] : fov[a] < max[a])))
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                            "the %s field of view %g rad must be greater than 0 and %s %g rad "
                            "for this projection",
                            a == 0 ? "horizontal" : "vertical", fov[a],
                            included[a] ? "at most" : "less than", max[a]);
    /* The view coordinate at half the field of view, across half the image. */
    double half_x = 0.5 * fov_x, half_y = 0.5 * fov_y;
    double ax, ay;
    switch (projection) {
    case CAMPROJ_VIEW_PINHOLE: ax = tan(half_x), ay = tan(half_y); break;
    case CAMPROJ_VIEW_CYLINDRICAL: ax = half_x, ay = tan(half_y); break;
    case CAMPROJ_VIEW_EQUIRECTANGULAR: ax = half_x, ay = half_y; break;
    default: ax = 2.0 * tan(0.5 * half_x), ay = 2.0 * tan(0.5 * half_y); break;
    }
    out->fx = 0.5 * width / ax;
    out->fy = 0.5 * height / ay;
    out->skew = 0.0;
    out->cx = 0.5 * (width - 1.0);
    out->cy = 0.5 * (height - 1.0);
    return CAMPROJ_OK;
}

camproj_status camproj_view_rotation(double yaw, double pitch, double roll, camproj_mat3 *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    if (!(isfinite(yaw) && isfinite(pitch) && isfinite(roll)))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "yaw, pitch and roll must be finite (%g, %g, %g)", yaw, pitch, roll);
    const double cy = cos(yaw), sy = sin(yaw), cp = cos(pitch), sp = sin(pitch), cr = cos(roll),
                 sr = sin(roll);
    const camproj_mat3 ry = {{{cy, 0, sy}, {0, 1, 0}, {-sy, 0, cy}}};
    const camproj_mat3 rx = {{{1, 0, 0}, {0, cp, -sp}, {0, sp, cp}}};
    const camproj_mat3 rz = {{{cr, -sr, 0}, {sr, cr, 0}, {0, 0, 1}}};
    const camproj_mat3 m = cp_mat3_mul(cp_mat3_mul(ry, rx), rz);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            out->m[i][j] = m.m[j][i];
    return CAMPROJ_OK;
}
