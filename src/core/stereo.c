/* Stereo rectification (camproj/stereo.h): Bouguet's method with cv::stereoRectify's
 * choices of focal length, principal points, scaling and valid regions. */
#include "camproj/stereo.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "camproj/rotation.h"
#include "core/camera_internal.h"
#include "core/error.h"
#include "core/linalg.h"
#include "camproj/new_camera.h"
#include "core/rectangles.h"

camproj_stereo_options camproj_stereo_options_default(void)
{
    camproj_stereo_options o;
    memset(&o, 0, sizeof o);
    return o;
}

static camproj_status check_camera(const camproj_camera *c, const char *name, cp_camera *out)
{
    if (!c)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s is NULL", name);
    CP_TRY(cp_prepare_camera(c, out));
    if (c->model != CAMPROJ_CAMERA_PERSPECTIVE || c->image_plane != CAMPROJ_IMAGE_PLANE_FRONT)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "%s: stereo rectification needs perspective cameras with the image "
                        "plane in front",
                        name);
    if (c->image_width == 0 || c->image_height == 0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s has no image size", name);
    /* Bouguet's method rectifies through normalised points: the wide-angle lenses, whose
     * rays may lie behind the camera's plane, have no such points for all of theirs. */
    const camproj_distortion_model lens = c->distortion.model;
    if (lens != CAMPROJ_DISTORTION_NONE && lens != CAMPROJ_DISTORTION_BROWN_CONRADY &&
        lens != CAMPROJ_DISTORTION_KANNALA_BRANDT)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "%s has the lens %s: stereo rectification takes none or brown_conrady "
                        "(cv::stereoRectify) and kannala_brandt (cv::fisheye::stereoRectify)",
                        name, camproj_distortion_model_name(lens));
    return CAMPROJ_OK;
}

/* cv::undistortPoints' R and P for a rectified camera: rotation `rot`, then pixels of focal
 * length f (both axes) with the principal point at (cx, cy). */
static cp_rectify rectified_pixels(const camproj_mat3 *rot, double f, double cx, double cy)
{
    cp_rectify r;
    memset(&r, 0, sizeof r);
    r.has_rotation = 1u;
    memcpy(r.rot, &rot->m[0][0], sizeof r.rot);
    r.to_pixels = 1u;
    r.fx = r.fy = f;
    r.cx = cx;
    r.cy = cy;
    return r;
}

/* The mean of the four corner pixels' centres ((0, 0) to (w - 1, h - 1)), undistorted,
 * rotated by `rot` and mapped to pixels of focal length f with the principal point at 0. */
static camproj_status corner_mean(const cp_camera *c, const camproj_mat3 *rot, double f, double w,
                                  double h, double *x, double *y)
{
    const cp_rectify r = rectified_pixels(rot, f, 0.0, 0.0);
    camproj_solver_options crit = camproj_solver_options_default();
    *x = *y = 0.0;
    for (int i = 0; i < 4; i++) {
        const double u = (i % 2) * (w - 1), v = (i / 2) * (h - 1);
        cp_solve_out s =
            cp_undistort_pixel(*c, r, cp_v2(u, v), crit.max_iterations, crit.tolerance);
        if (s.status != CP_STATUS_OK)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                            "the corner pixel (%g, %g) cannot be undistorted (%s)", u, v,
                            camproj_point_status_name((camproj_point_status)s.status));
        *x += s.p.x / 4.0;
        *y += s.p.y / 4.0;
    }
    return CAMPROJ_OK;
}

/* cv::Rect of ceil'd corner and floor'd size, intersected with the image. */
static camproj_roi valid_region(const cp_rect *in, double c0x, double c0y, double s, double cx,
                                double cy, double w, double h)
{
    const double x = ceil((in->x0 - c0x) * s + cx), y = ceil((in->y0 - c0y) * s + cy);
    const double rw = floor((in->x1 - in->x0) * s), rh = floor((in->y1 - in->y0) * s);
    const double x0 = fmax(x, 0.0), y0 = fmax(y, 0.0), x1 = fmin(x + rw, w), y1 = fmin(y + rh, h);
    /* w and h are at most INT32_MAX (checked), so a non-empty region fits int32. */
    if (!(x1 > x0 && y1 > y0) || !isfinite(x0 + y0 + x1 + y1))
        return (camproj_roi){0, 0, 0, 0};
    return (camproj_roi){(int32_t)x0, (int32_t)y0, (int32_t)(x1 - x0), (int32_t)(y1 - y0)};
}

/* The rectified matrices and Q from the focal length, the principal points and the
 * baseline term (the rectified second camera's offset along the baseline). */
static void fill_matrices(double f, const double cx[2], const double cy[2], double baseline,
                          int idx, camproj_stereo_rectification *r)
{
    camproj_mat34 *P[2] = {&r->P1, &r->P2};
    camproj_intrinsics *K[2] = {&r->K1, &r->K2};
    for (int k = 0; k < 2; k++) {
        memset(P[k], 0, sizeof *P[k]);
        P[k]->m[0][0] = P[k]->m[1][1] = f;
        P[k]->m[0][2] = cx[k];
        P[k]->m[1][2] = cy[k];
        P[k]->m[2][2] = 1.0;
        *K[k] = (camproj_intrinsics){f, f, 0.0, cx[k], cy[k]};
    }
    r->P2.m[idx][3] = baseline * f;
    const double q[4][4] = {
        {1, 0, 0, -cx[0]},
        {0, 1, 0, -cy[0]},
        {0, 0, 0, f},
        {0, 0, -1.0 / baseline, (idx == 0 ? cx[0] - cx[1] : cy[0] - cy[1]) / baseline}};
    memcpy(r->Q.m, q, sizeof q);
    r->vertical = idx == 1;
}

/* The rectified cameras' focal length and baseline term: a positive finite focal length, a
 * finite nonzero baseline, and P2's product of the two within double. */
static camproj_status check_rectified(double f, double baseline)
{
    if (!(f > 0.0) || !isfinite(f) || !isfinite(baseline) || baseline == 0.0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "the rectified cameras are degenerate (focal length %g, baseline %g)", f,
                        baseline);
    if (!isfinite(baseline * f))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "the baseline %g times the focal length %g overflows P2", baseline, f);
    return CAMPROJ_OK;
}

/* cv::fisheye::stereoRectify from the rotations: each camera's new intrinsics by
 * estimateNewCameraMatrixForUndistortRectify's rule (camproj_new_intrinsics_balance), the
 * smaller of their focal lengths, the principal points averaged; the valid regions (which
 * OpenCV's fisheye function does not give) from the border grid, as for pinhole pairs. */
static camproj_status fisheye_rectified(const camproj_camera *first, const camproj_camera *second,
                                        const cp_camera cam[2], const camproj_mat3 rot[2],
                                        camproj_vec3 t2, int idx, const camproj_stereo_options *o,
                                        double new_w, double new_h,
                                        camproj_stereo_rectification *out)
{
    if (idx != 0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "a vertical fisheye pair: cv::fisheye::stereoRectify's method lays the "
                        "baseline on x only");
    const camproj_camera *cams[2] = {first, second};
    camproj_intrinsics k[2];
    for (int c = 0; c < 2; c++) {
        const camproj_balance_options b = {&rot[c], o->balance, o->fov_scale, o->new_width,
                                           o->new_height};
        CP_TRY(camproj_new_intrinsics_balance(cams[c], &b, &k[c]));
    }
    const double f = fmin(k[0].fy, k[1].fy);
    double cx[2] = {k[0].cx, k[1].cx}, cy[2] = {k[0].cy, k[1].cy};
    cy[0] = cy[1] = (cy[0] + cy[1]) * 0.5;
    if (!o->nonzero_disparity)
        cx[0] = cx[1] = (cx[0] + cx[1]) * 0.5;
    CP_TRY(check_rectified(f, t2.x));
    camproj_stereo_rectification r;
    memset(&r, 0, sizeof r);
    r.R1 = rot[0];
    r.R2 = rot[1];
    fill_matrices(f, cx, cy, t2.x, 0, &r);
    camproj_roi *roi[2] = {&r.roi1, &r.roi2};
    for (int c = 0; c < 2; c++) {
        const cp_rectify rr = rectified_pixels(&rot[c], f, cx[c], cy[c]);
        /* A fisheye image's corners often lie outside the lens's image circle: then no
         * rectangle of the border is known, and the region is empty. */
        cp_rect inner, outer;
        if (cp_undistort_rectangles(&cam[c], &rr, cams[c]->image_width, cams[c]->image_height,
                                    &inner, &outer) == CAMPROJ_OK)
            *roi[c] = valid_region(&inner, cx[c], cy[c], 1.0, cx[c], cy[c], new_w, new_h);
    }
    *out = r;
    return CAMPROJ_OK;
}

static camproj_status rectify_checked(const camproj_camera *first, const camproj_camera *second,
                                      const camproj_extrinsics *relative,
                                      const camproj_stereo_options *options,
                                      camproj_stereo_rectification *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    CP_CHECK_NOT_NULL(relative, "relative");
    camproj_stereo_options defaults = camproj_stereo_options_default();
    const camproj_stereo_options *o = options ? options : &defaults;
    cp_camera cam[2];
    CP_TRY(check_camera(first, "first", &cam[0]));
    CP_TRY(check_camera(second, "second", &cam[1]));
    if (first->image_width != second->image_width || first->image_height != second->image_height)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "the cameras' images are %ux%u and %ux%u: stereo rectification needs "
                        "one size",
                        first->image_width, first->image_height, second->image_width,
                        second->image_height);
    const bool fisheye = first->distortion.model == CAMPROJ_DISTORTION_KANNALA_BRANDT;
    if (fisheye != (second->distortion.model == CAMPROJ_DISTORTION_KANNALA_BRANDT))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "one camera is Kannala-Brandt and the other not: a fisheye pair "
                        "(cv::fisheye::stereoRectify) needs two");
    if (!(o->balance >= 0.0 && o->balance <= 1.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "options.balance %g is not in [0, 1]",
                        o->balance);
    if (!(o->fov_scale >= 0.0) || !isfinite(o->fov_scale))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.fov_scale %g must be positive (or 0 for 1)", o->fov_scale);
    if (o->use_alpha && !(o->alpha >= 0.0 && o->alpha <= 1.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "options.alpha %g is not in [0, 1]",
                        o->alpha);
    if (!o->use_alpha && o->alpha != 0.0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.alpha is %g but options.use_alpha is false: set use_alpha to "
                        "scale by alpha",
                        o->alpha);
    if ((o->new_width == 0) != (o->new_height == 0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.new_width x new_height %ux%u: give both, or 0 x 0", o->new_width,
                        o->new_height);
    if (o->new_width > INT32_MAX || o->new_height > INT32_MAX)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.new_width x new_height %ux%u: the valid regions (int32) hold "
                        "sizes up to %d",
                        o->new_width, o->new_height, INT32_MAX);
    CP_TRY(cp_check_rotation(relative->R, "relative.R"));
    const camproj_vec3 T = relative->t;
    if (!(isfinite(T.x) && isfinite(T.y) && isfinite(T.z)))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "relative.t is not finite");
    if (T.x == 0.0 && T.y == 0.0 && T.z == 0.0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "relative.t is zero: the cameras share a centre, there is no baseline");
    const double nx = first->image_width, ny = first->image_height;
    const double new_w = o->new_width ? o->new_width : nx,
                 new_h = o->new_height ? o->new_height : ny;

    /* Half of R each way, then the turn that lays the baseline on x (or y). */
    camproj_vec3 om;
    CP_TRY(camproj_rotation_to_rvec(relative->R, &om));
    camproj_mat3 half;
    CP_TRY(
        camproj_rotation_from_rvec((camproj_vec3){-0.5 * om.x, -0.5 * om.y, -0.5 * om.z}, &half));
    /* The rotations depend on T's direction only: work on T scaled to a largest component
     * of 1, so that no square under- or overflows whatever T's size (1e-300 to 1e300). */
    const double t_scale = fmax(fabs(T.x), fmax(fabs(T.y), fabs(T.z)));
    const camproj_vec3 T_unit = {T.x / t_scale, T.y / t_scale, T.z / t_scale};
    const camproj_vec3 t = cp_mat3_apply(half, T_unit);
    const int idx = fabs(t.x) > fabs(t.y) ? 0 : 1;
    const double c = idx == 0 ? t.x : t.y, nt = sqrt(t.x * t.x + t.y * t.y + t.z * t.z);
    const camproj_vec3 uu = {idx == 0 ? (c > 0 ? 1.0 : -1.0) : 0.0,
                             idx == 1 ? (c > 0 ? 1.0 : -1.0) : 0.0, 0.0};
    camproj_vec3 ww = {t.y * uu.z - t.z * uu.y, t.z * uu.x - t.x * uu.z, t.x * uu.y - t.y * uu.x};
    const double nw = sqrt(ww.x * ww.x + ww.y * ww.y + ww.z * ww.z);
    if (nw > 0.0) {
        const double angle = acos(fmin(fabs(c) / nt, 1.0)) / nw;
        ww = (camproj_vec3){ww.x * angle, ww.y * angle, ww.z * angle};
    }
    camproj_mat3 turn;
    CP_TRY(camproj_rotation_from_rvec(ww, &turn));
    camproj_mat3 rot[2] = {cp_mat3_mul(turn, cp_mat3_t(half)), cp_mat3_mul(turn, half)};
    /* The baseline keeps T's scale: P2 and Q carry it, or the pair is refused. */
    const camproj_vec3 t2 = cp_mat3_apply(rot[1], T);
    const double baseline = idx == 0 ? t2.x : t2.y;
    if (!isfinite(1.0 / baseline))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "relative.t of length about %g: the rectified baseline %g has no finite "
                        "inverse for Q",
                        t_scale, baseline);

    if (fisheye)
        return fisheye_rectified(first, second, cam, rot, t2, idx, o, new_w, new_h, out);

    /* The focal length across the baseline: the mean of the two cameras', scaled by the new
     * size across it (OpenCV 4.6; its older code took the smaller one, reduced for barrel
     * distortion). */
    const double f = idx == 0 ? 0.5 * (first->intrinsics.fy + second->intrinsics.fy) * new_h / ny
                              : 0.5 * (first->intrinsics.fx + second->intrinsics.fx) * new_w / nx;
    /* Principal points that put the mean of each source's corner centres at the rectified
     * image's centre, ((w - 1) / 2, (h - 1) / 2), as OpenCV 4.6. */
    double ccx[2], ccy[2];
    for (int k = 0; k < 2; k++) {
        double mx, my;
        CP_TRY(corner_mean(&cam[k], &rot[k], f, nx, ny, &mx, &my));
        ccx[k] = (nx - 1) / 2 - mx;
        ccy[k] = (ny - 1) / 2 - my;
    }
    if (!o->nonzero_disparity || idx == 0)
        ccy[0] = ccy[1] = (ccy[0] + ccy[1]) * 0.5;
    if (!o->nonzero_disparity || idx == 1)
        ccx[0] = ccx[1] = (ccx[0] + ccx[1]) * 0.5;

    /* Rectangles of each rectified image before scaling, then alpha's scale. */
    cp_rect inner[2], outer[2];
    for (int k = 0; k < 2; k++) {
        const cp_rectify r = rectified_pixels(&rot[k], f, ccx[k], ccy[k]);
        CP_TRY(cp_undistort_rectangles(&cam[k], &r, first->image_width, first->image_height,
                                       &inner[k], &outer[k]));
    }
    double cx[2], cy[2];
    for (int k = 0; k < 2; k++) {
        cx[k] = new_w * ccx[k] / nx;
        cy[k] = new_h * ccy[k] / ny;
    }
    double s = 1.0;
    if (o->use_alpha) {
        double s0 = -DBL_MAX, s1 = DBL_MAX;
        for (int k = 0; k < 2; k++) {
            const cp_rect *in = &inner[k], *ou = &outer[k];
            s0 = fmax(s0, fmax(fmax(cx[k] / (ccx[k] - in->x0), cy[k] / (ccy[k] - in->y0)),
                               fmax((new_w - cx[k]) / (in->x1 - ccx[k]),
                                    (new_h - cy[k]) / (in->y1 - ccy[k]))));
            s1 = fmin(s1, fmin(fmin(cx[k] / (ccx[k] - ou->x0), cy[k] / (ccy[k] - ou->y0)),
                               fmin((new_w - cx[k]) / (ou->x1 - ccx[k]),
                                    (new_h - cy[k]) / (ou->y1 - ccy[k]))));
        }
        s = s0 * (1.0 - o->alpha) + s1 * o->alpha;
    }
    const double fs = f * s;
    CP_TRY(check_rectified(fs, baseline));

    camproj_stereo_rectification r;
    memset(&r, 0, sizeof r);
    r.R1 = rot[0];
    r.R2 = rot[1];
    fill_matrices(fs, cx, cy, baseline, idx, &r);
    r.roi1 = valid_region(&inner[0], ccx[0], ccy[0], s, cx[0], cy[0], new_w, new_h);
    r.roi2 = valid_region(&inner[1], ccx[1], ccy[1], s, cx[1], cy[1], new_w, new_h);
    *out = r;
    return CAMPROJ_OK;
}

camproj_status camproj_stereo_rectify(const camproj_camera *first, const camproj_camera *second,
                                      const camproj_extrinsics *relative,
                                      const camproj_stereo_options *options,
                                      camproj_stereo_rectification *out)
{
    return rectify_checked(first, second, relative, options, out);
}
