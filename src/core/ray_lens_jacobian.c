/* The derivatives of the wide-angle ("ray") lenses of camproj_model.h by the ray and by
 * their public coefficients (distortion.h's order), for cp_project_jacobian. Each model is
 * m = (x, y) / D(ray) or a radial scaling of the ray's angle, followed (Mei, the fisheye
 * models) by a map whose Jacobian the shared header already gives (cp_bc_map_jacobian,
 * cp_fp_map_jacobian); the chain rule does the rest. */
#include <math.h>
#include <string.h>

#include "core/jacobian.h"

/* dm/dray of m = (x, y) / D, given D's gradient. */
static void divide_by(double x, double y, double den, const double dden[3], double dm[2][3])
{
    const double inv = 1.0 / den, ax = x * inv * inv, ay = y * inv * inv;
    for (int j = 0; j < 3; j++) {
        dm[0][j] = -ax * dden[j];
        dm[1][j] = -ay * dden[j];
    }
    dm[0][0] += inv;
    dm[1][1] += inv;
}

/* dm/dp of m = (x, y) / D for a parameter p that moves D by dden_dp. */
static void divided_parameter(double x, double y, double den, double dden_dp, double *a,
                              double *b)
{
    *a = -x * dden_dp / (den * den);
    *b = -y * dden_dp / (den * den);
}

/* out (2x3) = a (2x2) b (2x3) */
static void mul_2x2_2x3(const double a[4], double b[2][3], double out[2][3])
{
    for (int j = 0; j < 3; j++) {
        double b0 = b[0][j], b1 = b[1][j];
        out[0][j] = a[0] * b0 + a[1] * b1;
        out[1][j] = a[2] * b0 + a[3] * b1;
    }
}

/* The scale s(r, z) of a radial map (x, y) s with its partial derivatives, for the angle
 * maps (FOV: atan2(c r, z) / (w r); the fisheye models: atan2(r, z) / r). Below the guard
 * of cp_ray_lens_map the map is its limit at the axis, where ds/dr = 0. */
typedef struct radial_scale {
    double s, ds_dr, ds_dz;
} radial_scale;

static void radial_jacobian(double x, double y, double r, radial_scale sc, double out[2][3])
{
    const double gx = r > 0.0 ? sc.ds_dr * x / r : 0.0, gy = r > 0.0 ? sc.ds_dr * y / r : 0.0;
    out[0][0] = sc.s + x * gx;
    out[0][1] = x * gy;
    out[0][2] = x * sc.ds_dz;
    out[1][0] = y * gx;
    out[1][1] = sc.s + y * gy;
    out[1][2] = y * sc.ds_dz;
}

/* The two tangential and prism columns of Brown-Conrady's slots at p (r2 = |p|^2): by the
 * coefficient of 2 x y in x (OpenCV's p1) and of r^2 + 2 x^2 (OpenCV's p2). */
static void tangential_columns(cp_vec2 p, double r2, double by_p1[2], double by_p2[2])
{
    by_p1[0] = 2.0 * p.x * p.y, by_p1[1] = r2 + 2.0 * p.y * p.y;
    by_p2[0] = r2 + 2.0 * p.x * p.x, by_p2[1] = 2.0 * p.x * p.y;
}

void cp_ray_lens_derivatives(const cp_camera *c, cp_vec3 q, cp_vec2 *d, double dray[2][3],
                             double dk[2][CP_JACOBIAN_MAX_LENS])
{
    /* At the scaled ray, as cp_distort_ray: a map homogeneous of degree 0 has
     * f'(q) = f'(q / b) / b whatever b (Euler: f'(u) u = 0). */
    const double big = fmax(fabs(q.x), fmax(fabs(q.y), fabs(q.z)));
    const double x = q.x / big, y = q.y / big, z = q.z / big;
    const double r2 = x * x + y * y, r = sqrt(r2), dist = sqrt(r2 + z * z);
    *d = cp_ray_lens_map(*c, cp_v3(x, y, z));
    double dm[2][3];
    switch (c->lens) {
    case CP_LENS_UNIFIED:
    case CP_LENS_EXTENDED_UNIFIED: {
        const double alpha = c->k[0], beta = c->k[1];
        const double rho = sqrt(beta * r2 + z * z), den = alpha * rho + (1.0 - alpha) * z;
        const double dden[3] = {alpha * beta * x / rho, alpha * beta * y / rho,
                                alpha * z / rho + 1.0 - alpha};
        divide_by(x, y, den, dden, dm);
        divided_parameter(x, y, den, rho - z, &dk[0][0], &dk[1][0]);
        if (c->lens == CP_LENS_EXTENDED_UNIFIED)
            divided_parameter(x, y, den, alpha * r2 / (2.0 * rho), &dk[0][1], &dk[1][1]);
        break;
    }
    case CP_LENS_DOUBLE_SPHERE: {
        const double xi = c->k[0], alpha = c->k[1];
        const double zs = xi * dist + z, d2 = sqrt(r2 + zs * zs);
        const double den = alpha * d2 + (1.0 - alpha) * zs;
        const double dzs[3] = {xi * x / dist, xi * y / dist, xi * z / dist + 1.0};
        const double dd2[3] = {(x + zs * dzs[0]) / d2, (y + zs * dzs[1]) / d2, zs * dzs[2] / d2};
        double dden[3];
        for (int j = 0; j < 3; j++)
            dden[j] = alpha * dd2[j] + (1.0 - alpha) * dzs[j];
        divide_by(x, y, den, dden, dm);
        divided_parameter(x, y, den, alpha * zs * dist / d2 + (1.0 - alpha) * dist, &dk[0][0],
                          &dk[1][0]);
        divided_parameter(x, y, den, d2 - zs, &dk[0][1], &dk[1][1]);
        break;
    }
    case CP_LENS_FOV: {
        const double w = c->k[0], cw = c->k[1], dc_dw = 1.0 + 0.25 * cw * cw;
        radial_scale sc;
        double ds_dw;
        if (r > 1e-8 * z) {
            const double a = cp_angle_of(cw * r, z), h = cw * cw * r2 + z * z;
            sc.s = a / (w * r);
            sc.ds_dr = (cw * z / h * r - a) / (w * r2);
            sc.ds_dz = -cw * r / h / (w * r);
            ds_dw = r * z * dc_dw / h / (w * r) - a / (w * w * r);
        } else {
            sc.s = cw / (w * z);
            sc.ds_dr = 0.0;
            sc.ds_dz = -cw / (w * z * z);
            ds_dw = dc_dw / (w * z) - cw / (w * w * z);
        }
        radial_jacobian(x, y, r, sc, dm);
        dk[0][0] = x * ds_dw;
        dk[1][0] = y * ds_dw;
        break;
    }
    case CP_LENS_MEI: {
        const double den = z + c->xi * dist;
        const double dden[3] = {c->xi * x / dist, c->xi * y / dist, 1.0 + c->xi * z / dist};
        double dsphere[2][3], dxi[2];
        divide_by(x, y, den, dden, dsphere);
        divided_parameter(x, y, den, dist, &dxi[0], &dxi[1]);
        const cp_vec2 m = cp_v2(x / den, y / den);
        const cp_lens_jacobian j = cp_bc_map_jacobian(*c, m);
        const double jb[4] = {j.j00, j.j01, j.j10, j.j11};
        mul_2x2_2x3(jb, dsphere, dm);
        dk[0][0] = jb[0] * dxi[0] + jb[1] * dxi[1];
        dk[1][0] = jb[2] * dxi[0] + jb[3] * dxi[1];
        /* k1 k2 p1 p2 at m */
        const double s = m.x * m.x + m.y * m.y;
        dk[0][1] = m.x * s, dk[1][1] = m.y * s;
        dk[0][2] = m.x * s * s, dk[1][2] = m.y * s * s;
        double by_p1[2], by_p2[2];
        tangential_columns(m, s, by_p1, by_p2);
        dk[0][3] = by_p1[0], dk[1][3] = by_p1[1];
        dk[0][4] = by_p2[0], dk[1][4] = by_p2[1];
        break;
    }
    default: { /* FISHEYE624, THIN_PRISM_FISHEYE, on e = theta (x, y) / r */
        radial_scale sc;
        if (r > 1e-8 * z) {
            const double theta = cp_angle_of(r, z), h = r2 + z * z;
            sc.s = theta / r;
            sc.ds_dr = (z / h * r - theta) / r2;
            sc.ds_dz = -r / h / r;
        } else {
            sc.s = 1.0 / z;
            sc.ds_dr = 0.0;
            sc.ds_dz = -1.0 / (z * z);
        }
        double de[2][3];
        radial_jacobian(x, y, r, sc, de);
        const cp_vec2 e = cp_v2(x * sc.s, y * sc.s);
        const cp_lens_jacobian j = cp_fp_map_jacobian(*c, e);
        const double jf[4] = {j.j00, j.j01, j.j10, j.j11};
        mul_2x2_2x3(jf, de, dm);
        const double s = e.x * e.x + e.y * e.y;
        double by_p1[2], by_p2[2];
        if (c->lens == CP_LENS_THIN_PRISM_FISHEYE) {
            /* k1, k2, p1, p2, k3, k4, sx1, sy1: e s^i for the radial terms, the others
             * on e itself. */
            static const unsigned radial[4] = {0, 1, 4, 5};
            double power = s;
            for (int i = 0; i < 4; i++, power *= s)
                dk[0][radial[i]] = e.x * power, dk[1][radial[i]] = e.y * power;
            tangential_columns(e, s, by_p1, by_p2);
            dk[0][2] = by_p1[0], dk[1][2] = by_p1[1];
            dk[0][3] = by_p2[0], dk[1][3] = by_p2[1];
            dk[0][6] = s, dk[1][6] = 0.0;
            dk[0][7] = 0.0, dk[1][7] = s;
            break;
        }
        /* k0..k5, p0, p1, s0..s3: the radial terms move p = e g, which the tangential
         * and prism terms then see through I + their Jacobian. */
        const double g = cp_fp_radial(*c, s);
        const cp_vec2 p = cp_v2(e.x * g, e.y * g);
        const double r2p = p.x * p.x + p.y * p.y;
        const cp_lens_jacobian t = cp_bc_terms_jacobian(*c, p, r2p);
        double power = s;
        for (int i = 0; i < 6; i++, power *= s) {
            const double ax = e.x * power, ay = e.y * power;
            dk[0][i] = (1.0 + t.j00) * ax + t.j01 * ay;
            dk[1][i] = t.j10 * ax + (1.0 + t.j11) * ay;
        }
        tangential_columns(p, r2p, by_p1, by_p2);
        dk[0][6] = by_p2[0], dk[1][6] = by_p2[1]; /* p0: OpenCV's p2 slot */
        dk[0][7] = by_p1[0], dk[1][7] = by_p1[1]; /* p1 */
        dk[0][8] = r2p, dk[1][8] = 0.0;
        dk[0][9] = r2p * r2p, dk[1][9] = 0.0;
        dk[0][10] = 0.0, dk[1][10] = r2p;
        dk[0][11] = 0.0, dk[1][11] = r2p * r2p;
        break;
    }
    }
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 3; j++)
            dray[i][j] = dm[i][j] / big;
}
