/* The valid domain of a distortion model: the largest disc of undistorted normalised
 * points on which the map is one-to-one and orientation-preserving (see distortion.h). */
#include <math.h>
#include <string.h>

#include "core/lens.h"

#define CP_HALF_PI 1.57079632679489661923

/* Beyond this normalised radius (90 - 1e-28 degrees off axis) a radial model counts as
 * unbounded; s^3 with s = r^2 stays far from overflow here. */
#define CP_DOMAIN_RADIUS_CAP 1e28

#define CP_PI 3.14159265358979323846

/* A camera that holds only the lens: its prepared coefficients (camproj_model.h). */
static cp_camera coefficients_camera(const camproj_distortion *d)
{
    cp_camera c;
    memset(&c, 0, sizeof c);
    c.lens = (cp_uint)d->model;
    cp_lens_coefficients(d, &c);
    return c;
}

/* A bound on the Frobenius norm of the Jacobian of the tangential and prism terms on the
 * circle of radius r (s = r^2) about the origin of the plane they act in. */
static double terms_bound(const double *k, double s, double r)
{
    double px = 2.0 * k[8] + 4.0 * k[9] * s, py = 2.0 * k[10] + 4.0 * k[11] * s;
    double p1 = 2.0 * k[2], p2 = 2.0 * k[3];
    /* Rows (x, y) coefficients of d(tx)/dx, d(tx)/dy, d(ty)/dx, d(ty)/dy. */
    double a[4][2] = {{3.0 * p2 + px, p1}, {p1, p2 + px}, {p1 + py, p2}, {p2, 3.0 * p1 + py}};
    double m00 = 0.0, m01 = 0.0, m11 = 0.0;
    for (int i = 0; i < 4; i++) {
        m00 += a[i][0] * a[i][0];
        m01 += a[i][0] * a[i][1];
        m11 += a[i][1] * a[i][1];
    }
    double half_tr = 0.5 * (m00 + m11);
    double lambda_max = half_tr + sqrt(fmax(0.0, 0.25 * (m00 - m11) * (m00 - m11) + m01 * m01));
    return r * sqrt(lambda_max);
}

/* Margin by which the map is orientation-preserving at radius r; > 0 means valid.
 *
 * The radial part's Jacobian A is symmetric with eigenvalues g = N/D (tangentially) and
 * f' = (r g)' (radially), so sigma_min(A) = min(|g|, |f'|) and both must be positive. The
 * tangential and prism terms add E, whose four entries are linear forms a_ij . (x, y) with
 * coefficients depending on r^2 only; so |E|_F^2 = v^T M v with M = sum a_ij a_ij^T, at most
 * lambda_max(M) r^2 on the circle |v| = r. Since sigma_min(A + E) >= sigma_min(A) - |E|_F,
 * a positive margin guarantees det J > 0 on the whole circle. */
static double bc_margin(const cp_camera *c, double r)
{
    double s = r * r;
    cp_bc_radial rad = cp_bc_radial_factor(*c, s);
    if (!(rad.den > 0.0))
        return -1.0;
    double g = rad.g;
    double fprime = g + 2.0 * s * rad.dg;
    double bound = terms_bound(c->k, s, r);
    double margin = fmin(g, fprime) - bound;
    return isfinite(margin) ? margin : -1.0;
}

/* Walks r outwards (fine steps up to 2, then 2% steps) until the margin stops being
 * positive, then bisects that bracket to full precision. Returns INFINITY if it never does. */
static double first_failure(double (*margin)(const void *, double), const void *ctx, double cap,
                            double fine_until, double fine_step)
{
    double good = 0.0;
    double r = fine_step;
    while (r <= cap) {
        if (!(margin(ctx, r) > 0.0)) {
            double bad = r;
            for (int i = 0; i < 200 && bad - good > 1e-15 * bad; i++) {
                double mid = 0.5 * (good + bad);
                if (margin(ctx, mid) > 0.0)
                    good = mid;
                else
                    bad = mid;
            }
            return good;
        }
        good = r;
        r = r < fine_until ? r + fine_step : r * 1.02;
    }
    return INFINITY;
}

static double bc_margin_cb(const void *ctx, double r)
{
    return bc_margin((const cp_camera *)ctx, r);
}

/* Kannala-Brandt is valid while theta_d(theta) increases. */
static double kb_margin_cb(const void *ctx, double theta)
{
    double slope = cp_kb_theta_d_derivative(*(const cp_camera *)ctx, theta);
    return isfinite(slope) ? slope : -1.0;
}

/* The fisheye models with tangential and prism terms (on the equidistant point e, |e| the
 * angle theta): the radial part A = g I + 2 g' e e^T has singular values g and
 * (theta g)'; THIN_PRISM_FISHEYE adds the terms' Jacobian E(e) (as bc_margin), FISHEYE624
 * multiplies by I + E(p) at p = g e, whose smallest singular value is at least 1 - |E|. */
static double fp_margin_cb(const void *ctx, double theta)
{
    const cp_camera *c = ctx;
    double s = theta * theta;
    double g = cp_fp_radial(*c, s);
    double radial = fmin(g, g + 2.0 * s * cp_fp_radial_derivative(*c, s));
    double margin;
    if (c->lens == CP_LENS_THIN_PRISM_FISHEYE) {
        margin = radial - terms_bound(c->k, s, theta);
    } else {
        double rp = theta * g;
        double outer = 1.0 - terms_bound(c->k, rp * rp, fabs(rp));
        margin = radial > 0.0 && outer > 0.0 ? radial * outer : -1.0;
    }
    return isfinite(margin) ? margin : -1.0;
}

/* The unified family's bound on z / rho: w = alpha / (1 - alpha) where the denominator
 * alpha rho + (1 - alpha) z reaches 0 (alpha <= 1/2), (1 - alpha) / alpha where the
 * projection folds (alpha > 1/2). */
static double unified_w(double alpha)
{
    return alpha > 0.5 ? (1.0 - alpha) / alpha : alpha / (1.0 - alpha);
}

/* The image of the unified family's edge where it folds (alpha > 1/2), else unbounded. */
static double unified_edge(double alpha, double beta)
{
    return alpha > 0.5 ? 1.0 / sqrt(beta * (2.0 * alpha - 1.0)) : INFINITY;
}

/* The domains of the ray lenses, all cones about the axis (camproj_model.h). */
static cp_lens_domain ray_lens_domain(const camproj_distortion *d, const cp_camera *c)
{
    cp_lens_domain out = {INFINITY, INFINITY, CP_PI, INFINITY};
    const double *k = d->coeffs;
    switch (d->model) {
    case CAMPROJ_DISTORTION_UNIFIED:
    case CAMPROJ_DISTORTION_EXTENDED_UNIFIED: {
        /* z > -w rho with rho^2 = beta r^2 + z^2: on the unit ray, tan^2 of the angle past
         * 90 degrees is w^2 beta / (1 - w^2) at the edge. */
        double beta = c->k[1], w = unified_w(k[0]);
        out.theta = CP_HALF_PI + atan2(w * sqrt(beta), sqrt(fmax(0.0, 1.0 - w * w)));
        out.distorted_radius = unified_edge(k[0], beta);
        break;
    }
    case CAMPROJ_DISTORTION_DOUBLE_SPHERE: {
        /* The second sphere's projection (UCM with alpha) sees the point (x, y, xi + z) of
         * the unit ray, and is valid while that point's z / |.| > -w1: on the unit ray, with
         * c = cos(theta), xi + c = -w1 sqrt(1 + 2 xi c + xi^2) at the edge, whose root is
         * below. (Usenko et al. 2018 give the cone z > -w2 |ray| with w2 = (w1 + xi) /
         * sqrt(2 w1 xi + xi^2 + 1); that is this edge only for xi = 0 and otherwise stops
         * short of it: tests/test_wide_angle.c, domain_is_tight.) */
        double xi = k[0], w1 = unified_w(k[1]);
        double q = 1.0 - w1 * w1;
        double edge_cos = -xi * q - w1 * sqrt(fmax(0.0, 1.0 - xi * xi * q));
        out.theta = acos(fmax(-1.0, edge_cos));
        out.distorted_radius = unified_edge(k[1], 1.0);
        break;
    }
    case CAMPROJ_DISTORTION_FOV:
        /* Every ray but the one straight back; r_d reaches pi / w there. */
        out.distorted_radius = CP_PI / k[0];
        break;
    case CAMPROJ_DISTORTION_MEI: {
        /* The sphere seen from xi: z > -min(xi, 1 / xi) |ray| (it folds beyond for
         * xi > 1, where m reaches 1 / sqrt(xi^2 - 1)); and Brown-Conrady's own disc in m,
         * reached at the angle where sin / (cos + xi) = R. */
        double xi = c->xi;
        double fold = xi > 1.0 ? 1.0 / sqrt(xi * xi - 1.0) : INFINITY;
        double bc = first_failure(bc_margin_cb, c, CP_DOMAIN_RADIUS_CAP, 2.0, 1.0 / 1024);
        out.theta = acos(-fmin(xi, 1.0 / xi));
        if (bc < fold)
            out.theta = atan(bc) + asin(bc * xi / sqrt(1.0 + bc * bc));
        out.plane_radius = fmin(bc, fold);
        out.distorted_radius =
            isinf(out.plane_radius)
                ? INFINITY
                : out.plane_radius *
                      cp_bc_radial_factor(*c, out.plane_radius * out.plane_radius).g;
        break;
    }
    default: { /* FISHEYE624, THIN_PRISM_FISHEYE */
        double theta = first_failure(fp_margin_cb, c, CP_PI, CP_PI, CP_PI / 4096);
        out.theta = isinf(theta) || theta >= CP_PI ? CP_PI : theta;
        out.plane_radius = out.theta;
        out.distorted_radius = out.theta * cp_fp_radial(*c, out.theta * out.theta);
        break;
    }
    }
    out.radius = out.theta < CP_HALF_PI ? tan(out.theta) : INFINITY;
    return out;
}

cp_lens_domain cp_compute_lens_domain(const camproj_distortion *d)
{
    cp_lens_domain out = {INFINITY, INFINITY, CP_HALF_PI, INFINITY};
    const cp_camera c = coefficients_camera(d);
    if (cp_lens_takes_ray((cp_uint)d->model))
        return ray_lens_domain(d, &c);
    if (d->model == CAMPROJ_DISTORTION_BROWN_CONRADY) {
        out.radius = first_failure(bc_margin_cb, &c, CP_DOMAIN_RADIUS_CAP, 2.0, 1.0 / 1024);
        /* The radial image of the edge: r g(r^2). */
        out.distorted_radius = isinf(out.radius)
                                   ? INFINITY
                                   : out.radius * cp_bc_radial_factor(c, out.radius * out.radius).g;
        out.plane_radius = out.radius;
    } else if (d->model == CAMPROJ_DISTORTION_KANNALA_BRANDT) {
        double half_pi = CP_HALF_PI;
        double theta = first_failure(kb_margin_cb, &c, half_pi, half_pi, half_pi / 4096);
        if (isinf(theta) || theta >= half_pi)
            theta = half_pi;
        out.theta = theta;
        out.radius = theta >= half_pi ? INFINITY : tan(theta);
        out.distorted_radius = cp_kb_theta_d(c, theta);
        out.plane_radius = out.radius;
    }
    return out;
}

/* The domains of the last few sets of coefficients of this thread: per-point calls (and
 * bulk calls, which prepare their camera once) then pay a comparison instead of the
 * tens of microseconds the computation takes. The whole key is compared, not a hash, so
 * a hit is always the domain of exactly these coefficients. */
#define CP_DOMAIN_CACHE 8
typedef struct domain_entry {
    camproj_distortion key;
    cp_lens_domain domain;
} domain_entry;
static _Thread_local domain_entry domain_cache[CP_DOMAIN_CACHE];
static _Thread_local unsigned domain_cache_used, domain_cache_next;

static bool same_coefficients(const camproj_distortion *a, const camproj_distortion *b)
{
    return a->model == b->model && a->count == b->count &&
           memcmp(a->coeffs, b->coeffs, sizeof(double) * a->count) == 0;
}

cp_lens_domain cp_distortion_domain(const camproj_distortion *d)
{
    for (unsigned i = 0; i < domain_cache_used; i++)
        if (same_coefficients(&domain_cache[i].key, d))
            return domain_cache[i].domain;
    domain_entry *e = &domain_cache[domain_cache_next];
    domain_cache_next = (domain_cache_next + 1) % CP_DOMAIN_CACHE;
    if (domain_cache_used < CP_DOMAIN_CACHE)
        domain_cache_used++;
    memset(&e->key, 0, sizeof e->key);
    e->key.model = d->model;
    e->key.count = d->count;
    memcpy(e->key.coeffs, d->coeffs, sizeof(double) * d->count);
    e->domain = cp_compute_lens_domain(d);
    return e->domain;
}
