/* Map rows on the CPU: the source pixels of a run of pixels of one row of the new image.
 *
 * cp_map_source (shaders/camproj_model.h) is the reference, one pixel at a time, and it
 * stays the only formula for Kannala-Brandt and the wide-angle lenses, and for the views
 * other than the pinhole (whose rays are not linear along a row). Along a row the ray of a new pixel
 * is linear in u, so for the common cases (no lens, Brown-Conrady with or without tilt)
 * this file specialises cp_map_source without branches: the ray as a + b u (the one step
 * spelled here, so its rounding differs from cp_map_source's by an ulp), then the shared
 * lens functions (cp_bc_apply, cp_tilt_homogeneous, cp_distorted_to_pixel), with every
 * early return of cp_project turned into a select. The compiler
 * vectorises that loop (for AVX-512, AVX2 and the baseline, chosen at run time), which is what
 * puts map generation ahead of OpenCV's SIMD code. tests/test_maps.c pins this path to
 * cp_map_source pixel by pixel. */
#include <float.h>
#include <math.h>

#include "cpu/cpu_lanes.h"
#include "cpu/cpu_maps.h"
#include "host/simd.h"

/* The ray of pixel u of row v, in the camera frame: c.rot (R^-1) times the ideal ray,
 * scaled like cp_map_source, as origin + u * step. */
typedef struct row_ray {
    double origin[3];
    double step[3];
} row_ray;

static row_ray ray_of_row(const cp_camera *c, const cp_rectify *r, double v)
{
    double ny = (v - r->cy) / r->fy;
    double s = c->plane_sign * c->z_ref;
    /* nx = (u - cx - skew ny) / fx = n0 + u / fx */
    double n0 = (-r->cx - r->skew * ny) / r->fx, n1 = 1.0 / r->fx;
    double ideal0[3] = {s * n0, s * ny, c->z_ref}, ideal1[3] = {s * n1, 0.0, 0.0};
    row_ray ray;
    for (int i = 0; i < 3; i++) {
        ray.origin[i] = c->rot[3 * i] * ideal0[0] + c->rot[3 * i + 1] * ideal0[1] +
                        c->rot[3 * i + 2] * ideal0[2];
        ray.step[i] = c->rot[3 * i] * ideal1[0];
    }
    return ray;
}

/* double -> float as IEEE 754 converts (C11 Annex F, which GCC and Clang follow): a value
 * beyond float's range becomes an infinity, it does not saturate. */
static inline float to_float(double x)
{
    return (float)x;
}

/* One branch-free pass; the flags are constants at each call site, so each instance keeps
 * only its own arithmetic: `varying_depth` (a perspective camera under a rectification
 * that tilts the ray, so 1 / z changes along the row), `lens`, `rational` (k4..k6 != 0),
 * `tilt`. Returns how many pixels are not OK. */
static inline __attribute__((always_inline)) size_t
rows_vector(const cp_camera *cp, const row_ray *ray, size_t u0, size_t n, float *restrict xs,
            float *restrict ys, size_t xy_step_, unsigned char *restrict status, bool varying_depth,
            bool lens, bool rational, bool tilt)
{
    /* A constant stride for each instance: a variable one defeats the vectoriser. */
    const size_t xy_step = xy_step_ == 2 ? 2 : 1;
    const cp_camera c = *cp;
    const double ox = ray->origin[0], oy = ray->origin[1], oz = ray->origin[2];
    const double sx = ray->step[0], sy = ray->step[1], sz = ray->step[2];
    /* Without a varying depth, every pixel of the row divides by the same z. */
    const double row_scale = c.plane_sign / (c.model == CP_MODEL_PERSPECTIVE ? oz : c.z_ref);
    size_t not_ok = 0;
    /* In chunks, two passes each: the lens in doubles, then the conversion to the map's
     * floats and the status bytes. One pass mixing the widths spilled its masks to the
     * stack and measured 5-10% slower (1080p, one thread, AVX-512). */
    enum { CHUNK = 256 };
    double pus[CHUNK], pvs[CHUNK];
    int64_t sts[CHUNK];
    for (size_t c0 = 0; c0 < n; c0 += CHUNK) {
        const size_t m = n - c0 < CHUNK ? n - c0 : CHUNK;
        /* The column as a double: an exact sum of integers, the same value as converting
         * u0 + c0 + i, but from a 32-bit index (a 64-bit integer has no vector conversion
         * below AVX-512, and the loop stayed scalar). */
        const double column0 = (double)(u0 + c0);
#pragma omp simd
        for (size_t i = 0; i < m; i++) {
            double u = column0 + (double)(int32_t)i;
            double qx = ox + sx * u, qy = oy + sy * u, qz = oz + sz * u;
            cp_flag front = qz > 0.0;
            double s = varying_depth ? c.plane_sign / qz : row_scale;
            cp_vec2 d = cp_v2(qx * s, qy * s);
            cp_flag inside = 1;
            if (lens) {
                double r2 = d.x * d.x + d.y * d.y;
                inside = r2 < c.domain_r2;
                /* cp_bc_map, whose denominator is exactly 1 without the rational terms. */
                double radial =
                    rational ? cp_bc_radial_numerator(c, r2) / cp_bc_radial_denominator(c, r2)
                             : cp_bc_radial_numerator(c, r2);
                d = cp_bc_apply(c, d, r2, radial);
                if (tilt) {
                    /* cp_tilt_apply, its test of w a select. */
                    cp_vec3 h = cp_tilt_homogeneous(c, d, false);
                    inside = inside & (h.z > 0.0);
                    d = cp_v2(h.x / h.z, h.y / h.z);
                }
            }
            cp_vec2 px = cp_distorted_to_pixel(c, d);
            double pu = px.x, pv = px.y;
            cp_flag finite = (fabs(pu) <= DBL_MAX) & (fabs(pv) <= DBL_MAX);
            /* cp_project's order of checks, as mask selects of 64-bit flags, the lanes'
             * width (cpu_lanes.h: with bool and ?: the loop stayed scalar below AVX2). */
            int64_t st = cp_pick(finite, CP_STATUS_OK, CP_STATUS_NONFINITE);
            st = cp_pick(inside, st, CP_STATUS_OUT_OF_DOMAIN);
            st = cp_pick(front, st, CP_STATUS_BEHIND);
            pus[i] = pu;
            pvs[i] = pv;
            sts[i] = st;
        }
        float *restrict xo = xs + c0 * xy_step, *restrict yo = ys + c0 * xy_step;
        unsigned char *restrict so = status + c0;
#pragma omp simd
        for (size_t i = 0; i < m; i++) {
            /* Converted before the select: a conditional conversion could trap (as far as
             * the compiler knows), which would keep the branch and the loop scalar. */
            float fu = to_float(pus[i]), fv = to_float(pvs[i]);
            uint32_t st = (uint32_t)sts[i];
            /* A source beyond float's range does not fit the map: NONFINITE, as on Vulkan. */
            bool fits = (fabsf(fu) <= FLT_MAX) & (fabsf(fv) <= FLT_MAX);
            st = ((st == CP_STATUS_OK) & !fits) ? CP_STATUS_NONFINITE : st;
            bool ok = st == CP_STATUS_OK;
            xo[i * xy_step] = ok ? fu : NAN;
            yo[i * xy_step] = ok ? fv : NAN;
            so[i] = (unsigned char)st;
        }
    }
    /* Counted in a pass of its own: as a reduction in the loop above it costs more. */
    for (size_t i = 0; i < n; i++)
        not_ok += status[i] != 0;
    return not_ok;
}

#define CP_ROWS(varying, lens, rational, tilt)                                                     \
    (xy_step == 2 ? rows_vector(c, ray, u0, n, xs, ys, 2, status, varying, lens, rational, tilt)   \
                  : rows_vector(c, ray, u0, n, xs, ys, 1, status, varying, lens, rational, tilt))

/* The instance for the camera, inlined into one function per instruction set. */
static inline __attribute__((always_inline)) size_t
rows_for_camera(const cp_camera *c, const row_ray *ray, size_t u0, size_t n, float *xs, float *ys,
                size_t xy_step, unsigned char *status)
{
    const bool varying = c->model == CP_MODEL_PERSPECTIVE && ray->step[2] != 0.0;
    if (c->lens == CP_LENS_NONE)
        return varying ? CP_ROWS(true, false, false, false) : CP_ROWS(false, false, false, false);
    const bool rational = c->k[5] != 0.0 || c->k[6] != 0.0 || c->k[7] != 0.0;
    if ((c->flags & CP_FLAG_TILT) != 0u)
        return varying ? CP_ROWS(true, true, true, true) : CP_ROWS(false, true, true, true);
    if (rational)
        return varying ? CP_ROWS(true, true, true, false) : CP_ROWS(false, true, true, false);
    return varying ? CP_ROWS(true, true, false, false) : CP_ROWS(false, true, false, false);
}

#define CP_ROWS_VARIANT(suffix, attributes, name)                                                  \
    attributes static size_t name##_##suffix(const cp_camera *c, const row_ray *ray, size_t u0,    \
                                             size_t n, float *xs, float *ys, size_t xy_step,       \
                                             unsigned char *status)                                \
    {                                                                                              \
        return rows_for_camera(c, ray, u0, n, xs, ys, xy_step, status);                            \
    }
CP_SIMD_EACH_LEVEL(CP_ROWS_VARIANT, rows)

size_t cp_cpu_map_row(const cp_camera *c, const cp_rectify *r, cp_simd_level level, uint32_t v,
                      size_t u0, size_t n, float *xs, float *ys, size_t xy_step,
                      unsigned char *status)
{
    if ((c->lens != CP_LENS_NONE && c->lens != CP_LENS_BROWN_CONRADY) || r->view != CP_VIEW_PINHOLE) {
        size_t not_ok = 0;
        for (size_t i = 0; i < n; i++) {
            cp_projection p = cp_map_source(*c, *r, (double)(u0 + i), (double)v);
            float fu = to_float(p.u), fv = to_float(p.v);
            if (p.status == CP_STATUS_OK && !(fabsf(fu) <= FLT_MAX && fabsf(fv) <= FLT_MAX)) {
                fu = fv = NAN;
                p.status = CP_STATUS_NONFINITE;
            }
            xs[i * xy_step] = fu;
            ys[i * xy_step] = fv;
            status[i] = (unsigned char)p.status;
            not_ok += p.status != CP_STATUS_OK;
        }
        return not_ok;
    }
    row_ray ray = ray_of_row(c, r, (double)v);
    return CP_SIMD_PICK(rows, level)(c, &ray, u0, n, xs, ys, xy_step, status);
}
