/* The derivatives of a projected pixel by the point, the pose, the intrinsics and the lens,
 * by the chain rule through the stages of cp_project (shaders/camproj_model.h): the pose,
 * the division onto the normalised plane (or, for the wide-angle lenses, the ray itself:
 * ray_lens_jacobian.c), the lens (and its tilt), and the pixel. The
 * pixel and status themselves are cp_project's, so a point has derivatives exactly where
 * it has a pixel (status OK or OUTSIDE_IMAGE). */
#include "core/jacobian.h"

#include <math.h>
#include <string.h>

#include "camproj/rotation.h"
#include "core/camera_internal.h"
#include "core/error.h"
#include "core/lens.h"

/* Jr(r) = I - (1 - cos t) / t^2 [r]x + (t - sin t) / t^3 [r]x^2, t = |r|: the right
 * Jacobian of the exponential map, exp(r + e) = exp(r) exp(Jr(r) e) to first order. */
static void right_jacobian(camproj_vec3 r, double out[9])
{
    const double t2 = r.x * r.x + r.y * r.y + r.z * r.z, t = sqrt(t2);
    double a, b;
    if (t < 1e-4) { /* the series, to double precision there */
        a = 0.5 - t2 / 24.0;
        b = 1.0 / 6.0 - t2 / 120.0;
    } else {
        a = (1.0 - cos(t)) / t2;
        b = (t - sin(t)) / (t2 * t);
    }
    const double k[9] = {0, -r.z, r.y, r.z, 0, -r.x, -r.y, r.x, 0};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double k2 = 0.0;
            for (int m = 0; m < 3; m++)
                k2 += k[3 * i + m] * k[3 * m + j];
            out[3 * i + j] = (i == j ? 1.0 : 0.0) - a * k[3 * i + j] + b * k2;
        }
}

/* The caller's rvec must be the rotation the camera holds: exp([rvec]x) = R to 1e-9. */
static camproj_status check_rvec(const camproj_camera *camera, camproj_vec3 rvec)
{
    if (!(isfinite(rvec.x) && isfinite(rvec.y) && isfinite(rvec.z)))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "rvec (%g, %g, %g) is not finite", rvec.x,
                        rvec.y, rvec.z);
    camproj_mat3 r;
    CP_TRY(camproj_rotation_from_rvec(rvec, &r));
    double worst = 0.0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            worst = fmax(worst, fabs(r.m[i][j] - camera->extrinsics.R.m[i][j]));
    if (!(worst <= 1e-9))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "rvec (%.17g, %.17g, %.17g) is not the camera's rotation (its matrix "
                        "differs from the camera's R by %g)",
                        rvec.x, rvec.y, rvec.z, worst);
    return CAMPROJ_OK;
}

camproj_status cp_jacobian_setup_init(const camproj_camera *camera, const camproj_vec3 *rvec,
                                      cp_jacobian_setup *out)
{
    CP_CHECK_NOT_NULL(camera, "camera");
    memset(out, 0, sizeof *out);
    CP_TRY(cp_prepare_camera(camera, &out->camera));
    camproj_vec3 r;
    if (rvec) {
        CP_TRY(check_rvec(camera, *rvec));
        r = *rvec;
    } else {
        CP_TRY(camproj_rotation_to_rvec(camera->extrinsics.R, &r));
    }
    right_jacobian(r, out->right_jacobian);
    const camproj_distortion *d = &camera->distortion;
    out->lens_count = d->model == CAMPROJ_DISTORTION_NONE ? 0 : d->count;
    static const double eye[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(out->tilt, eye, sizeof eye);
    if (d->model == CAMPROJ_DISTORTION_BROWN_CONRADY && d->count == 14)
        cp_tilt_matrix_derivatives(d->coeffs[12], d->coeffs[13], out->tilt, out->tilt_d[0],
                                   out->tilt_d[1]);
    return CAMPROJ_OK;
}

/* The lens at the normalised point n: its image d, dd/dn (row-major 2x2) and dd/dk
 * (2 rows of `count`). */
static void lens_derivatives(const cp_jacobian_setup *s, cp_vec2 n, cp_vec2 *d, double dn[4],
                             double dk[2][CP_JACOBIAN_MAX_LENS])
{
    const cp_camera *c = &s->camera;
    const unsigned count = s->lens_count;
    if (c->lens == CP_LENS_NONE) {
        *d = n;
        dn[0] = dn[3] = 1.0;
        dn[1] = dn[2] = 0.0;
        return;
    }
    const double x = n.x, y = n.y, r2 = x * x + y * y;
    if (c->lens == CP_LENS_KANNALA_BRANDT) {
        /* d = f(r) n with f = theta_d(atan r) / r; below cp_distort's 1e-8 guard, f = 1. */
        const double r = sqrt(r2);
        double f = 1.0, df_over_r = 0.0, theta_over_r = 1.0, theta = r;
        if (r > 1e-8) {
            theta = cp_atan(r);
            f = cp_kb_theta_d(*c, theta) / r;
            df_over_r = (cp_kb_theta_d_derivative(*c, theta) / (1.0 + r2) - f) / r2;
            theta_over_r = theta / r;
        }
        *d = cp_v2(x * f, y * f);
        dn[0] = f + df_over_r * x * x;
        dn[1] = dn[2] = df_over_r * x * y;
        dn[3] = f + df_over_r * y * y;
        /* d theta_d / d k_i = theta^(2i + 3) */
        double power = theta * theta * theta_over_r; /* theta^3 / r */
        for (unsigned i = 0; i < 4; i++) {
            dk[0][i] = x * power;
            dk[1][i] = y * power;
            power *= theta * theta;
        }
        return;
    }
    /* Brown-Conrady: g = N / D at s = r^2, d = n g + tangential + thin prism. */
    cp_lens_jacobian j = cp_bc_map_jacobian(*c, n);
    const cp_bc_radial rad = cp_bc_radial_factor(*c, r2);
    const double r4 = r2 * r2, r6 = r4 * r2, xy2 = 2.0 * x * y;
    double p[2][CP_JACOBIAN_MAX_LENS] = {{0}};
    const double by_num[3] = {r2, r4, r6};
    static const unsigned num_index[3] = {0, 1, 4}, den_index[3] = {5, 6, 7};
    for (int i = 0; i < 3; i++) {
        p[0][num_index[i]] = x * by_num[i] / rad.den;
        p[1][num_index[i]] = y * by_num[i] / rad.den;
        p[0][den_index[i]] = -x * rad.g * by_num[i] / rad.den;
        p[1][den_index[i]] = -y * rad.g * by_num[i] / rad.den;
    }
    p[0][2] = xy2, p[1][2] = r2 + 2.0 * y * y; /* p1 */
    p[0][3] = r2 + 2.0 * x * x, p[1][3] = xy2; /* p2 */
    p[0][8] = r2, p[0][9] = r4;                /* s1, s2 */
    p[1][10] = r2, p[1][11] = r4;              /* s3, s4 */
    double jd[4] = {j.j00, j.j01, j.j10, j.j11};
    if (count < 14) {
        *d = j.p;
        memcpy(dn, jd, sizeof jd);
        for (unsigned i = 0; i < count; i++)
            dk[0][i] = p[0][i], dk[1][i] = p[1][i];
        return;
    }
    /* The tilt: d' = (H d)_xy / (H d)_z, T = dd'/dd, and dd'/dtau from dH/dtau. */
    const double *h = s->tilt;
    const double hx = h[0] * j.p.x + h[1] * j.p.y + h[2], hy = h[3] * j.p.x + h[4] * j.p.y + h[5],
                 hw = h[6] * j.p.x + h[7] * j.p.y + h[8];
    const cp_vec2 t = cp_v2(hx / hw, hy / hw);
    const double tm[4] = {(h[0] - t.x * h[6]) / hw, (h[1] - t.x * h[7]) / hw,
                          (h[3] - t.y * h[6]) / hw, (h[4] - t.y * h[7]) / hw};
    *d = t;
    dn[0] = tm[0] * jd[0] + tm[1] * jd[2];
    dn[1] = tm[0] * jd[1] + tm[1] * jd[3];
    dn[2] = tm[2] * jd[0] + tm[3] * jd[2];
    dn[3] = tm[2] * jd[1] + tm[3] * jd[3];
    for (unsigned i = 0; i < 12; i++) {
        dk[0][i] = tm[0] * p[0][i] + tm[1] * p[1][i];
        dk[1][i] = tm[2] * p[0][i] + tm[3] * p[1][i];
    }
    for (int k = 0; k < 2; k++) {
        const double *g = s->tilt_d[k];
        const double gx = g[0] * j.p.x + g[1] * j.p.y + g[2],
                     gy = g[3] * j.p.x + g[4] * j.p.y + g[5],
                     gw = g[6] * j.p.x + g[7] * j.p.y + g[8];
        dk[0][12 + k] = (gx - t.x * gw) / hw;
        dk[1][12 + k] = (gy - t.y * gw) / hw;
    }
}

void cp_point_jacobian_invalidate(cp_point_jacobian *o, unsigned status)
{
    const double nan = NAN;
    o->u = o->v = nan;
    o->status = status;
    double *all[5] = {&o->point[0][0], &o->rotation[0][0], &o->translation[0][0],
                      &o->intrinsics[0][0], &o->lens[0][0]};
    const size_t sizes[5] = {6, 6, 6, 10, 2 * CP_JACOBIAN_MAX_LENS};
    for (int b = 0; b < 5; b++)
        for (size_t i = 0; i < sizes[b]; i++)
            all[b][i] = nan;
}

void cp_project_jacobian(const cp_jacobian_setup *s, cp_vec3 world, cp_point_jacobian *o)
{
    const cp_camera *c = &s->camera;
    const cp_projection pr = cp_project(*c, world);
    cp_point_jacobian_invalidate(o, pr.status);
    o->u = pr.u;
    o->v = pr.v;
    /* As projections give OUTSIDE_IMAGE points their pixel, they get their derivatives. */
    if (pr.status != CP_STATUS_OK && pr.status != CP_STATUS_OUTSIDE_IMAGE)
        return;
    const cp_vec3 q = cp_world_to_camera(*c, world);
    /* dpx/dq: 2x3. */
    double dq[2][3];
    if (c->model == CP_MODEL_AFFINE) {
        for (int j = 0; j < 3; j++)
            dq[0][j] = c->affine[j], dq[1][j] = c->affine[4 + j];
    } else {
        /* dd/dq, d the distorted normalised point: through the normalised point
         * n = sign * (x, y) / z (perspective) or sign * (x, y) / z_ref (weak), or for a
         * wide-angle lens through the ray cp_project hands it. */
        cp_vec2 d;
        double dd[2][3], dk[2][CP_JACOBIAN_MAX_LENS];
        const bool perspective = c->model == CP_MODEL_PERSPECTIVE;
        const double a = c->plane_sign / (perspective ? q.z : c->z_ref);
        if (cp_lens_takes_ray(c->lens)) {
            const cp_vec3 ray = perspective ? cp_v3(c->plane_sign * q.x, c->plane_sign * q.y, q.z)
                                            : cp_v3(q.x * a, q.y * a, 1.0);
            const double scale = perspective ? c->plane_sign : a; /* d ray_xy / d q_xy */
            double dray[2][3];
            cp_ray_lens_derivatives(c, ray, &d, dray, dk);
            for (int r = 0; r < 2; r++) {
                dd[r][0] = dray[r][0] * scale;
                dd[r][1] = dray[r][1] * scale;
                dd[r][2] = perspective ? dray[r][2] : 0.0;
            }
        } else {
            const cp_vec2 n = cp_v2(q.x * a, q.y * a);
            const double nq[2][3] = {{a, 0.0, perspective ? -n.x / q.z : 0.0},
                                     {0.0, a, perspective ? -n.y / q.z : 0.0}};
            double dn[4];
            lens_derivatives(s, n, &d, dn, dk);
            for (int r = 0; r < 2; r++)
                for (int j = 0; j < 3; j++)
                    dd[r][j] = dn[2 * r] * nq[0][j] + dn[2 * r + 1] * nq[1][j];
        }
        /* pixel = [fx skew; 0 fy] d + (cx, cy) */
        for (int j = 0; j < 3; j++) {
            dq[0][j] = c->fx * dd[0][j] + c->skew * dd[1][j];
            dq[1][j] = c->fy * dd[1][j];
        }
        const double intr[2][5] = {{d.x, 0.0, 1.0, 0.0, d.y}, {0.0, d.y, 0.0, 1.0, 0.0}};
        memcpy(o->intrinsics, intr, sizeof intr);
        for (unsigned i = 0; i < s->lens_count; i++) {
            o->lens[0][i] = c->fx * dk[0][i] + c->skew * dk[1][i];
            o->lens[1][i] = c->fy * dk[1][i];
        }
    }
    /* q = R X + t: by X, R; by t, I; by rvec, -R [X]x Jr. */
    const double *rot = c->rot, *jr = s->right_jacobian;
    const double wx[9] = {0, -world.z, world.y, world.z, 0, -world.x, -world.y, world.x, 0};
    double rw[9], dr[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double sum = 0.0;
            for (int m = 0; m < 3; m++)
                sum += rot[3 * i + m] * wx[3 * m + j];
            rw[3 * i + j] = sum;
        }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double sum = 0.0;
            for (int m = 0; m < 3; m++)
                sum += rw[3 * i + m] * jr[3 * m + j];
            dr[3 * i + j] = -sum;
        }
    for (int r = 0; r < 2; r++)
        for (int j = 0; j < 3; j++) {
            double by_point = 0.0, by_rotation = 0.0;
            for (int m = 0; m < 3; m++) {
                by_point += dq[r][m] * rot[3 * m + j];
                by_rotation += dq[r][m] * dr[3 * m + j];
            }
            o->point[r][j] = by_point;
            o->rotation[r][j] = by_rotation;
            o->translation[r][j] = dq[r][j];
        }
}
