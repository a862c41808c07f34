/* A view's cone and side planes (view_cone.h), from the rays of the image's border: where
 * the lens is one-to-one on the image (inside its domain, where camproj's lenses are
 * monotonic), the region of normalised coordinates the image sees is bounded by the image
 * of its border, so the largest angle off the axis (the normalised radius is convex) and
 * the extremes of x / z and y / z (linear) over every pixel are the border's, plus what
 * the steps between neighbouring samples leave. */
#include "host/view_cone.h"

#include <math.h>

#include "core/model.h"

#define CP_PI 3.14159265358979323846

/* Border samples per edge: neighbouring rays a fraction of a degree apart on ordinary
 * lenses, so the margin they add is small. */
enum { CP_CONE_SAMPLES_PER_EDGE = 64 };

static bool border_ray(const camproj_camera *camera, double u, double v, double ray[3])
{
    camproj_vec2 pixel = {u, v};
    camproj_vec3 world;
    camproj_point_status status;
    if (camproj_unproject_pixel(camera, pixel, 1.0, NULL, &world, &status) != CAMPROJ_OK ||
        status != CAMPROJ_POINT_OK)
        return false;
    const camproj_extrinsics *e = &camera->extrinsics;
    const double w[3] = {world.x, world.y, world.z}, t[3] = {e->t.x, e->t.y, e->t.z};
    double n = 0.0;
    for (int r = 0; r < 3; r++) {
        ray[r] = e->R.m[r][0] * w[0] + e->R.m[r][1] * w[1] + e->R.m[r][2] * w[2] + t[r];
        n += ray[r] * ray[r];
    }
    n = sqrt(n);
    if (!(n > 0.0) || !isfinite(n))
        return false;
    for (int r = 0; r < 3; r++)
        ray[r] /= n;
    return true;
}

cp_view_cone cp_view_cone_of(const camproj_camera *camera, double margin)
{
    cp_view_cone cone = {false, CP_PI, -1.0, 0.0, {{0}}, camera->extrinsics};
    if (camera->model != CAMPROJ_CAMERA_PERSPECTIVE ||
        cp_lens_takes_ray((cp_uint)camera->distortion.model) || camera->image_width == 0)
        return cone;
    const double u0 = -0.5 - margin, v0 = -0.5 - margin;
    const double u1 = (double)camera->image_width - 0.5 + margin;
    const double v1 = (double)camera->image_height - 0.5 + margin;
    /* The border walked once around: (u0, v0) -> (u1, v0) -> (u1, v1) -> (u0, v1) -> back. */
    const double corners[5][2] = {{u0, v0}, {u1, v0}, {u1, v1}, {u0, v1}, {u0, v0}};
    double largest = 0.0, widest_step = 0.0, previous[3] = {0.0, 0.0, 1.0};
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY}, longest_step = 0.0;
    double previous_xy[2] = {0.0, 0.0};
    bool first = true;
    for (int edge = 0; edge < 4; edge++)
        for (int k = 0; k < CP_CONE_SAMPLES_PER_EDGE; k++) {
            const double f = (double)k / CP_CONE_SAMPLES_PER_EDGE;
            const double u = corners[edge][0] + f * (corners[edge + 1][0] - corners[edge][0]);
            const double v = corners[edge][1] + f * (corners[edge + 1][1] - corners[edge][1]);
            double ray[3];
            if (!border_ray(camera, u, v, ray))
                return cone;
            const double off_axis = acos(fmin(1.0, fmax(-1.0, ray[2])));
            largest = fmax(largest, off_axis);
            const double xy[2] = {ray[0] / ray[2], ray[1] / ray[2]};
            for (int a = 0; a < 2; a++)
                lo[a] = fmin(lo[a], xy[a]), hi[a] = fmax(hi[a], xy[a]);
            if (!first) {
                const double c = previous[0] * ray[0] + previous[1] * ray[1] + previous[2] * ray[2];
                widest_step = fmax(widest_step, acos(fmin(1.0, fmax(-1.0, c))));
                longest_step =
                    fmax(longest_step, hypot(xy[0] - previous_xy[0], xy[1] - previous_xy[1]));
            }
            previous[0] = ray[0], previous[1] = ray[1], previous[2] = ray[2];
            previous_xy[0] = xy[0], previous_xy[1] = xy[1];
            first = false;
        }
    /* A ray between two samples lies within half their angle of one of them; the whole
     * step and a little more keep the bound safe against rounding. */
    const double half_angle = largest + widest_step + 1e-6;
    if (!(half_angle < CP_PI / 2))
        return cone;
    cone.bounded = true;
    cone.half_angle = half_angle;
    cone.cos_half = cos(half_angle), cone.sin_half = sin(half_angle);
    /* x <= x1 z, x >= x0 z, y <= y1 z, y >= y0 z, each widened by the longest step. */
    const double x0 = lo[0] - longest_step - 1e-9, x1 = hi[0] + longest_step + 1e-9;
    const double y0 = lo[1] - longest_step - 1e-9, y1 = hi[1] + longest_step + 1e-9;
    const double normals[4][3] = {
        {1.0, 0.0, -x1}, {-1.0, 0.0, x0}, {0.0, 1.0, -y1}, {0.0, -1.0, y0}};
    for (int p = 0; p < 4; p++) {
        const double n = sqrt(normals[p][0] * normals[p][0] + normals[p][1] * normals[p][1] +
                              normals[p][2] * normals[p][2]);
        for (int k = 0; k < 3; k++)
            cone.planes[p][k] = normals[p][k] / n;
    }
    return cone;
}

bool cp_view_cone_meets_box(const cp_view_cone *cone, const double lo[3], const double hi[3])
{
    if (!cone->bounded)
        return true;
    const camproj_extrinsics *e = &cone->extrinsics;
    const double t[3] = {e->t.x, e->t.y, e->t.z};
    double centre[3], r2 = 0.0, scale = 0.0;
    for (int k = 0; k < 3; k++) {
        centre[k] = 0.5 * lo[k] + 0.5 * hi[k];
        r2 += (hi[k] - lo[k]) * (hi[k] - lo[k]);
        scale = fmax(scale, fmax(fabs(lo[k]), fabs(hi[k])));
    }
    /* Half the diagonal, widened past the rounding of the centre and the tests. */
    const double radius = 0.5 * sqrt(r2) * (1.0 + 1e-9) + 1e-12 * scale;
    double c[3], d2 = 0.0;
    for (int r = 0; r < 3; r++) {
        c[r] =
            e->R.m[r][0] * centre[0] + e->R.m[r][1] * centre[1] + e->R.m[r][2] * centre[2] + t[r];
        d2 += c[r] * c[r];
    }
    const double d = sqrt(d2);
    /* The cone, unless the camera centre lies inside the sphere (or a NaN came on the way:
     * then nothing is ruled out here). */
    if (d > radius) {
        /* Outside when the angle off the axis exceeds the half angle plus the sphere's
         * angular radius s (below pi): in cosines, c_z / d < cos(half + s), which takes no
         * inverse trigonometry per box; the slack covers the rounding of both sides. */
        const double sin_s = radius / d, cos_s = sqrt(fmax(0.0, 1.0 - sin_s * sin_s));
        const double cos_sum = cone->cos_half * cos_s - cone->sin_half * sin_s;
        if (c[2] / d < cos_sum - 1e-12)
            return false;
    }
    /* A plane n . X_c = 0, in the world frame w . X + n . t = 0 with w = R^T n: the box is
     * outside when its corner of the smallest w . X is. */
    for (int p = 0; p < 4; p++) {
        const double *n = cone->planes[p];
        double least = n[0] * t[0] + n[1] * t[1] + n[2] * t[2], size = fabs(least);
        for (int k = 0; k < 3; k++) {
            const double w = e->R.m[0][k] * n[0] + e->R.m[1][k] * n[1] + e->R.m[2][k] * n[2];
            least += w * (w >= 0.0 ? lo[k] : hi[k]);
            size += fabs(w) * fmax(fabs(lo[k]), fabs(hi[k]));
        }
        if (least > 1e-12 * size)
            return false;
    }
    return true;
}
