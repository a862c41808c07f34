#include "camproj/weak_perspective.h"

#include <math.h>
#include <string.h>

#include "api/views.h"
#include "core/camera_internal.h"
#include "core/error.h"

static camproj_status check_inputs(const camproj_camera *perspective,
                                   const camproj_input_view *points, cp_camera *cam, cp_view *view)
{
    CP_CHECK_NOT_NULL(perspective, "perspective");
    CP_CHECK_NOT_NULL(points, "points");
    CP_TRY(cp_prepare_camera(perspective, cam));
    if (perspective->model != CAMPROJ_CAMERA_PERSPECTIVE)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "perspective.model is not PERSPECTIVE");
    return cp_check_input_view(points, 3, "points", view);
}

/* The camera-frame point i, if it is finite and in front of the camera. */
static bool point_in_front(const cp_camera *cam, const cp_view *v, size_t i, cp_vec3 *q)
{
    cp_vec3 w = cp_v3(cp_view_get(v, i, 0), cp_view_get(v, i, 1), cp_view_get(v, i, 2));
    if (!(isfinite(w.x) && isfinite(w.y) && isfinite(w.z)))
        return false;
    *q = cp_world_to_camera(*cam, w);
    return isfinite(q->x) && isfinite(q->y) && q->z > 0.0 && isfinite(q->z);
}

camproj_status camproj_weak_perspective_reference_depth(const camproj_camera *perspective,
                                                        const camproj_input_view *points,
                                                        double *reference_depth)
{
    CP_CHECK_NOT_NULL(reference_depth, "reference_depth");
    cp_camera cam;
    cp_view v;
    CP_TRY(check_inputs(perspective, points, &cam, &v));
    size_t used = 0;
    for (size_t i = 0; i < v.count; i++) {
        cp_vec3 q;
        used += point_in_front(&cam, &v, i, &q);
    }
    if (used == 0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "no finite point lies in front of the camera");
    /* The mean as a sum of z / n: each term and every partial sum stay below the largest
     * depth, so finite depths give a finite mean (a plain sum of 1e308 and 1.5e308
     * overflows). */
    double mean = 0.0;
    for (size_t i = 0; i < v.count; i++) {
        cp_vec3 q;
        if (point_in_front(&cam, &v, i, &q))
            mean += q.z / (double)used;
    }
    *reference_depth = mean;
    return CAMPROJ_OK;
}

/* Largest singular value of the upper-triangular [a b; 0 c]. */
static double sigma_max_2x2(double a, double b, double c)
{
    double frob2 = a * a + b * b + c * c;
    double det = a * c;
    return sqrt(0.5 * (frob2 + sqrt(fmax(0.0, frob2 * frob2 - 4.0 * det * det))));
}

camproj_status camproj_weak_perspective_error(const camproj_camera *perspective,
                                              double reference_depth,
                                              const camproj_input_view *points,
                                              camproj_weak_perspective_report *report)
{
    CP_CHECK_NOT_NULL(report, "report");
    cp_camera cam;
    cp_view v;
    CP_TRY(check_inputs(perspective, points, &cam, &v));
    if (!(isfinite(reference_depth) && reference_depth > 0.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "reference_depth = %g must be finite and > 0", reference_depth);
    const double z0 = reference_depth;
    camproj_weak_perspective_report r;
    memset(&r, 0, sizeof r);
    r.reference_depth = z0;
    r.min_depth = INFINITY;
    double max_dz = 0.0, sum = 0.0;
    for (size_t i = 0; i < v.count; i++) {
        cp_vec3 q;
        if (!point_in_front(&cam, &v, i, &q))
            continue;
        double f = (z0 - q.z) / (q.z * z0);
        double ex = cam.fx * q.x + cam.skew * q.y, ey = cam.fy * q.y;
        double e = sqrt(ex * ex + ey * ey) * fabs(f);
        r.points_used++;
        r.min_depth = fmin(r.min_depth, q.z);
        r.max_depth = fmax(r.max_depth, q.z);
        r.max_lateral = fmax(r.max_lateral, sqrt(q.x * q.x + q.y * q.y));
        max_dz = fmax(max_dz, fabs(q.z - z0));
        r.max_error_px = fmax(r.max_error_px, e);
        sum += e;
    }
    if (r.points_used == 0) {
        r.min_depth = 0.0;
    } else {
        r.mean_error_px = sum / (double)r.points_used;
        r.error_bound_px =
            sigma_max_2x2(cam.fx, cam.skew, cam.fy) * r.max_lateral * max_dz / (r.min_depth * z0);
    }
    *report = r;
    return CAMPROJ_OK;
}
