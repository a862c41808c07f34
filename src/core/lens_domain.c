/* The valid domain of a distortion model: the largest disc of undistorted normalised
 * points on which the map is one-to-one and orientation-preserving (see distortion.h). */
#include <math.h>
#include <string.h>

#include "core/lens.h"

#define CP_HALF_PI 1.57079632679489661923

/* Beyond this normalised radius (90 - 1e-28 degrees off axis) a radial model counts as
 * unbounded; s^3 with s = r^2 stays far from overflow here. */
#define CP_DOMAIN_RADIUS_CAP 1e28

/* A camera that holds only the lens's coefficients, for the shared lens formulas
 * (camproj_model.h: k[] in OpenCV's order for Brown-Conrady, k1..k4 for Kannala-Brandt). */
static cp_camera coefficients_camera(const camproj_distortion *d)
{
    cp_camera c;
    memset(&c, 0, sizeof c);
    for (unsigned i = 0; i < d->count && i < 12; i++)
        c.k[i] = d->coeffs[i];
    return c;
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
    const double *k = c->k; /* k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4 */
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
    double bound = r * sqrt(lambda_max);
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

cp_lens_domain cp_compute_lens_domain(const camproj_distortion *d)
{
    cp_lens_domain out = {INFINITY, INFINITY, CP_HALF_PI};
    const cp_camera c = coefficients_camera(d);
    if (d->model == CAMPROJ_DISTORTION_BROWN_CONRADY) {
        out.radius = first_failure(bc_margin_cb, &c, CP_DOMAIN_RADIUS_CAP, 2.0, 1.0 / 1024);
        /* The radial image of the edge: r g(r^2). */
        out.distorted_radius = isinf(out.radius)
                                   ? INFINITY
                                   : out.radius * cp_bc_radial_factor(c, out.radius * out.radius).g;
    } else if (d->model == CAMPROJ_DISTORTION_KANNALA_BRANDT) {
        double half_pi = CP_HALF_PI;
        double theta = first_failure(kb_margin_cb, &c, half_pi, half_pi, half_pi / 4096);
        if (isinf(theta) || theta >= half_pi)
            theta = half_pi;
        out.theta = theta;
        out.radius = theta >= half_pi ? INFINITY : tan(theta);
        out.distorted_radius = cp_kb_theta_d(c, theta);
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
