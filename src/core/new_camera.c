/* New camera matrices for undistorted images (cv::getOptimalNewCameraMatrix and
 * cv::fisheye::estimateNewCameraMatrixForUndistortRectify semantics). */
#include "camproj/new_camera.h"

#include <float.h>
#include <math.h>
#include <string.h>

#include "core/camera_internal.h"
#include "core/error.h"
#include "core/linalg.h"
#include "core/model.h"
#include "core/rectangles.h"

/* Source pixel -> ideal normalised point (optionally rotated), or an error naming it. */
static camproj_status undistort_sample(const cp_camera *c, const cp_rectify *r, double u, double v,
                                       double *x, double *y)
{
    camproj_solver_options crit = camproj_solver_options_default();
    cp_solve_out s = cp_undistort_pixel(*c, *r, cp_v2(u, v), crit.max_iterations, crit.tolerance);
    if (s.status != CP_STATUS_OK)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "the source pixel (%g, %g) cannot be undistorted (%s): the lens model "
                        "does not cover the whole image",
                        u, v, camproj_point_status_name((camproj_point_status)s.status));
    *x = s.p.x;
    *y = s.p.y;
    return CAMPROJ_OK;
}

static camproj_status check_common(const camproj_camera *camera, uint32_t new_width,
                                   uint32_t new_height, cp_camera *prepared)
{
    CP_CHECK_NOT_NULL(camera, "camera");
    CP_TRY(cp_prepare_camera(camera, prepared));
    if (camera->model == CAMPROJ_CAMERA_AFFINE)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "an affine camera has no lens and no normalised image plane");
    if (camera->image_width == 0 || camera->image_height == 0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "camera->image_width and image_height must give the source image size");
    if ((new_width == 0) != (new_height == 0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "new size %ux%u: give both dimensions, or 0x0 for the source size",
                        new_width, new_height);
    return CAMPROJ_OK;
}

camproj_status cp_undistort_rectangles(const cp_camera *c, const cp_rectify *r, uint32_t w,
                                       uint32_t h, cp_rect *inner, cp_rect *outer)
{
    enum { N = 9 };
    *inner = (cp_rect){-DBL_MAX, -DBL_MAX, DBL_MAX, DBL_MAX};
    *outer = (cp_rect){DBL_MAX, DBL_MAX, -DBL_MAX, -DBL_MAX};
    for (int iy = 0; iy < N; iy++) {
        for (int ix = 0; ix < N; ix++) {
            double x, y;
            /* OpenCV 4 samples the closed range [0, w] x [0, h] (the outer edges of
             * the last pixels' centres plus half a pixel), and so does camproj. */
            CP_TRY(undistort_sample(c, r, (double)ix * w / (N - 1), (double)iy * h / (N - 1), &x,
                                    &y));
            outer->x0 = fmin(outer->x0, x);
            outer->x1 = fmax(outer->x1, x);
            outer->y0 = fmin(outer->y0, y);
            outer->y1 = fmax(outer->y1, y);
            if (ix == 0)
                inner->x0 = fmax(inner->x0, x);
            if (ix == N - 1)
                inner->x1 = fmin(inner->x1, x);
            if (iy == 0)
                inner->y0 = fmax(inner->y0, y);
            if (iy == N - 1)
                inner->y1 = fmin(inner->y1, y);
        }
    }
    return CAMPROJ_OK;
}

/* cv::Rect_<double> -> cv::Rect: each field rounded to the nearest integer. */
static int32_t round_to_int(double v)
{
    if (!(v > -2147483648.0))
        return INT32_MIN;
    if (!(v < 2147483647.0))
        return INT32_MAX;
    return (int32_t)lrint(v);
}

camproj_status camproj_new_intrinsics_alpha(const camproj_camera *camera, double alpha,
                                            uint32_t new_width, uint32_t new_height,
                                            camproj_intrinsics *out, camproj_roi *valid_roi)
{
    CP_CHECK_NOT_NULL(out, "out");
    if (!(alpha >= 0.0 && alpha <= 1.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "alpha %g is not in [0, 1]", alpha);
    cp_camera c;
    CP_TRY(check_common(camera, new_width, new_height, &c));
    uint32_t w = camera->image_width, h = camera->image_height;
    double nw = new_width ? new_width : w, nh = new_height ? new_height : h;
    cp_rect in, outr;
    cp_rectify none;
    memset(&none, 0, sizeof none);
    CP_TRY(cp_undistort_rectangles(&c, &none, w, h, &in, &outr));
    if (cp_rect_empty(&in))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "the undistorted image border encloses no rectangle (the image plane "
                        "convention or the distortion turns it inside out)");
    /* The projections that map each rectangle onto the new image, then their blend. */
    double fx0 = (nw - 1) / (in.x1 - in.x0), fy0 = (nh - 1) / (in.y1 - in.y0);
    double fx1 = (nw - 1) / (outr.x1 - outr.x0), fy1 = (nh - 1) / (outr.y1 - outr.y0);
    double cx0 = -fx0 * in.x0, cy0 = -fy0 * in.y0;
    double cx1 = -fx1 * outr.x0, cy1 = -fy1 * outr.y0;
    camproj_intrinsics k = {fx0 * (1 - alpha) + fx1 * alpha, fy0 * (1 - alpha) + fy1 * alpha, 0,
                            cx0 * (1 - alpha) + cx1 * alpha, cy0 * (1 - alpha) + cy1 * alpha};
    if (!(k.fx > 0 && k.fy > 0 && isfinite(k.cx) && isfinite(k.cy)))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "the undistorted image is degenerate (new fx %g, fy %g)", k.fx, k.fy);
    if (valid_roi) {
        /* The inner rectangle in pixels of the new camera: K is a positive scaling plus a
         * shift, so mapping the rectangle equals the rectangle of the mapped samples. */
        double x0 = k.fx * in.x0 + k.cx, y0 = k.fy * in.y0 + k.cy;
        camproj_roi r = {round_to_int(x0), round_to_int(y0), round_to_int(k.fx * (in.x1 - in.x0)),
                         round_to_int(k.fy * (in.y1 - in.y0))};
        /* Intersection with the new image, as cv::Rect's operator &=. */
        int64_t rx0 = r.x > 0 ? r.x : 0, ry0 = r.y > 0 ? r.y : 0;
        int64_t rx1 = (int64_t)r.x + r.width, ry1 = (int64_t)r.y + r.height;
        if (rx1 > (int64_t)nw)
            rx1 = (int64_t)nw;
        if (ry1 > (int64_t)nh)
            ry1 = (int64_t)nh;
        if (rx1 <= rx0 || ry1 <= ry0)
            *valid_roi = (camproj_roi){0, 0, 0, 0};
        else
            *valid_roi = (camproj_roi){(int32_t)rx0, (int32_t)ry0, (int32_t)(rx1 - rx0),
                                       (int32_t)(ry1 - ry0)};
    }
    *out = k;
    return CAMPROJ_OK;
}

camproj_balance_options camproj_balance_options_default(void)
{
    camproj_balance_options o;
    memset(&o, 0, sizeof o);
    return o;
}

camproj_status camproj_new_intrinsics_balance(const camproj_camera *camera,
                                              const camproj_balance_options *options,
                                              camproj_intrinsics *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    const camproj_balance_options defaults = camproj_balance_options_default();
    const camproj_balance_options *o = options ? options : &defaults;
    const camproj_mat3 *rectification = o->rectification;
    const double balance = o->balance;
    const uint32_t new_width = o->new_width, new_height = o->new_height;
    if (!(balance >= 0.0 && balance <= 1.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "options.balance %g is not in [0, 1]",
                        balance);
    if (!(o->fov_scale >= 0.0) || !isfinite(o->fov_scale))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.fov_scale %g must be positive (or 0 for 1)", o->fov_scale);
    const double fov_scale = o->fov_scale > 0.0 ? o->fov_scale : 1.0;
    cp_camera c;
    CP_TRY(check_common(camera, new_width, new_height, &c));
    cp_rectify r;
    memset(&r, 0, sizeof r);
    if (rectification) {
        if (!cp_all_finite(&rectification->m[0][0], 9))
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "rectification has a non-finite entry");
        r.has_rotation = 1u;
        memcpy(r.rot, &rectification->m[0][0], sizeof r.rot);
    }
    /* OpenCV's samples: the midpoints of the four edges, with integer halving. */
    int w = (int)camera->image_width, h = (int)camera->image_height;
    const double su[4] = {w / 2, w, w / 2, 0}, sv[4] = {0, h / 2, h, h / 2};
    double x[4], y[4], cx = 0, cy = 0;
    double aspect = camera->intrinsics.fx / camera->intrinsics.fy;
    for (int i = 0; i < 4; i++) {
        CP_TRY(undistort_sample(&c, &r, su[i], sv[i], &x[i], &y[i]));
        y[i] *= aspect; /* to a square-pixel frame */
        cx += x[i] / 4;
        cy += y[i] / 4;
    }
    double minx = fmin(fmin(x[0], x[1]), fmin(x[2], x[3]));
    double maxx = fmax(fmax(x[0], x[1]), fmax(x[2], x[3]));
    double miny = fmin(fmin(y[0], y[1]), fmin(y[2], y[3]));
    double maxy = fmax(fmax(y[0], y[1]), fmax(y[2], y[3]));
    double f1 = w * 0.5 / (cx - minx), f2 = w * 0.5 / (maxx - cx);
    double f3 = h * 0.5 * aspect / (cy - miny), f4 = h * 0.5 * aspect / (maxy - cy);
    double fmin_ = fmin(fmin(f1, f2), fmin(f3, f4)), fmax_ = fmax(fmax(f1, f2), fmax(f3, f4));
    double f = (balance * fmin_ + (1.0 - balance) * fmax_) / fov_scale;
    if (!(f > 0) || !isfinite(f))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "the edge midpoints do not surround the image centre after "
                        "undistortion (focal length %g)",
                        f);
    camproj_intrinsics k = {f, f / aspect, 0, -cx * f + w * 0.5,
                            (-cy * f + h * aspect * 0.5) / aspect};
    if (new_width) {
        double rx = (double)new_width / w, ry = (double)new_height / h;
        k.fx *= rx;
        k.cx *= rx;
        k.fy *= ry;
        k.cy *= ry;
    }
    *out = k;
    return CAMPROJ_OK;
}
