/* Vectorised projection of packed points (cpu_points.c hands it the blocks it can take).
 *
 * cp_project (shaders/camproj_model.h) is the reference, and these loops are its formulas:
 * cp_world_to_camera, the shared Brown-Conrady numerator and denominator, cp_bc_apply and
 * cp_distorted_to_pixel, inlined. What differs is the control flow: every early return of
 * cp_project (and of cp_distort) becomes a select, in the same order of precedence, so
 * the loop has no branch and the compiler vectorises it (AVX-512, AVX2 or the baseline's
 * SSE2, chosen at run time, cpu_simd.h). Without FMA contraction (ISO C) the arithmetic is
 * the same IEEE operations in the same order, so every output byte equals the generic
 * path's: tests/test_points.c (every_layout_matches_the_generic_path) checks it at every
 * level the machine has.
 *
 * Layouts taken: perspective cameras, no lens or Brown-Conrady without tilt, packed
 * float32 or float64 points with pixels (and depth) of the same type. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "cpu/cpu_project_simd.h"
#include "cpu/cpu_simd.h"

#define CP_INLINE static inline __attribute__((always_inline))

CP_INLINE double load_scalar(const unsigned char *p, size_t k, bool f64)
{
    if (f64) {
        double d;
        memcpy(&d, p + k * sizeof d, sizeof d);
        return d;
    }
    float f;
    memcpy(&f, p + k * sizeof f, sizeof f);
    return (double)f;
}

CP_INLINE void store_scalar(unsigned char *p, size_t k, double v, bool f64)
{
    if (f64) {
        memcpy(p + k * sizeof v, &v, sizeof v);
    } else {
        /* Only values that fit (or NaN) arrive here: the conversion is exact rounding. */
        float f = (float)v;
        memcpy(p + k * sizeof f, &f, sizeof f);
    }
}

/* int, not bool: the tests combine with & (no branch for the vectoriser to undo). */
CP_INLINE int finite(double x)
{
    return fabs(x) <= DBL_MAX;
}

/* As cp_view_fits_as: a float32 output holds |x| <= FLT_MAX (NaN passes). */
CP_INLINE int fits(double x, bool f64)
{
    return f64 | !(fabs(x) > (double)FLT_MAX);
}

/* Points [0, n) of a block; returns nothing: statuses go to `status` (a block buffer). */
CP_INLINE void project_body(const cp_camera *cam, const unsigned char *restrict in,
                            unsigned char *restrict pixels, unsigned char *restrict depth_out,
                            unsigned char *restrict status, size_t n, bool f64, bool lens,
                            bool rational, bool with_depth)
{
    const cp_camera c = *cam;
    /* No image bounds: infinite ones give cp_image_status's OK for every finite pixel. */
    const bool bounds = (c.flags & CP_FLAG_IMAGE_BOUNDS) != 0u;
    const double left = bounds ? -0.5 : -INFINITY, top = left;
    const double right = bounds ? c.width - 0.5 : INFINITY;
    const double bottom = bounds ? c.height - 0.5 : INFINITY;
#pragma omp simd
    for (size_t i = 0; i < n; i++) {
        const unsigned char *p = in + i * 3 * (f64 ? sizeof(double) : sizeof(float));
        cp_vec3 w = cp_v3(load_scalar(p, 0, f64), load_scalar(p, 1, f64), load_scalar(p, 2, f64));
        int finite_in = finite(w.x) & finite(w.y) & finite(w.z);
        cp_vec3 q = cp_world_to_camera(c, w);
        int finite_q = finite_in & finite(q.x) & finite(q.y) & finite(q.z);
        int front = q.z > 0.0;
        double s = c.plane_sign / q.z;
        cp_vec2 d = cp_v2(q.x * s, q.y * s);
        int inside = 1;
        if (lens) {
            double r2 = d.x * d.x + d.y * d.y;
            inside = r2 < c.domain_r2;
            double radial = cp_bc_radial_numerator(c, r2);
            if (rational)
                radial = radial / cp_bc_radial_denominator(c, r2);
            d = cp_bc_apply(c, d, r2, radial);
        }
        cp_vec2 px = cp_distorted_to_pixel(c, d);
        int finite_px = finite(px.x) & finite(px.y);
        int in_image = (px.x >= left) & (px.x < right) & (px.y >= top) & (px.y < bottom);
        /* cp_project's returns, last one first. */
        int64_t st = in_image ? CP_STATUS_OK : CP_STATUS_OUTSIDE_IMAGE;
        st = finite_px ? st : CP_STATUS_NONFINITE;
        st = inside ? st : CP_STATUS_OUT_OF_DOMAIN;
        st = front ? st : CP_STATUS_BEHIND;
        st = finite_q ? st : CP_STATUS_NONFINITE;
        double depth = finite_q ? q.z : NAN;
        int valued = (st == CP_STATUS_OK) | (st == CP_STATUS_OUTSIDE_IMAGE);
        double u = valued ? px.x : NAN, v = valued ? px.y : NAN;
        /* cpu_points.c's rule: what does not fit the output is NaN and NONFINITE. */
        int depth_fits = with_depth ? fits(depth, f64) : 1;
        int overflow = (valued & !(fits(u, f64) & fits(v, f64))) | !depth_fits;
        u = overflow ? NAN : u;
        v = overflow ? NAN : v;
        depth = depth_fits ? depth : NAN;
        st = overflow ? CP_STATUS_NONFINITE : st;
        store_scalar(pixels, 2 * i, u, f64);
        store_scalar(pixels, 2 * i + 1, v, f64);
        if (with_depth)
            store_scalar(depth_out, i, depth, f64);
        status[i] = (unsigned char)st;
    }
}

/* The body for the lens, with the scalar type and the depth output constants of the
 * caller (each call below is its own loop). */
CP_INLINE void project_lens(const cp_camera *c, const unsigned char *in, unsigned char *pixels,
                            unsigned char *depth, unsigned char *status, size_t n, bool f64,
                            bool with_depth, cp_uint lens, bool rational)
{
    if (lens != CP_LENS_BROWN_CONRADY)
        project_body(c, in, pixels, depth, status, n, f64, false, false, with_depth);
    else if (rational)
        project_body(c, in, pixels, depth, status, n, f64, true, true, with_depth);
    else
        project_body(c, in, pixels, depth, status, n, f64, true, false, with_depth);
}

#define CP_PROJECT_BODIES(attributes, suffix)                                                      \
    attributes static void project_##suffix(                                                       \
        const cp_camera *c, const unsigned char *in, unsigned char *pixels, unsigned char *depth,  \
        unsigned char *status, size_t n, bool f64, cp_uint lens, bool rational)                    \
    {                                                                                              \
        if (f64 && depth)                                                                          \
            project_lens(c, in, pixels, depth, status, n, true, true, lens, rational);             \
        else if (f64)                                                                              \
            project_lens(c, in, pixels, depth, status, n, true, false, lens, rational);            \
        else if (depth)                                                                            \
            project_lens(c, in, pixels, depth, status, n, false, true, lens, rational);            \
        else                                                                                       \
            project_lens(c, in, pixels, depth, status, n, false, false, lens, rational);           \
    }

CP_PROJECT_BODIES(, baseline)
#if defined(__x86_64__) && defined(__GNUC__)
CP_PROJECT_BODIES(__attribute__((target("arch=x86-64-v3"))), x86_64_v3)
CP_PROJECT_BODIES(__attribute__((target("arch=x86-64-v4"))), x86_64_v4)
#endif

bool cp_cpu_project_packed_takes(const cp_project_job *job)
{
    const cp_camera *c = &job->camera;
    camproj_scalar_type t = job->points.type;
    size_t scalar = t == CAMPROJ_SCALAR_FLOAT64 ? sizeof(double) : sizeof(float);
    return c->model == CP_MODEL_PERSPECTIVE &&
           (c->lens == CP_LENS_NONE ||
            (c->lens == CP_LENS_BROWN_CONRADY && (c->flags & CP_FLAG_TILT) == 0u)) &&
           job->points.stride == 3 * scalar && job->pixels.type == t &&
           job->pixels.stride == 2 * scalar &&
           (!job->depth.data || (job->depth.type == t && job->depth.stride == scalar));
}

void cp_cpu_project_packed(const cp_project_job *job, size_t begin, size_t end,
                           unsigned char *status_block)
{
    const bool f64 = job->points.type == CAMPROJ_SCALAR_FLOAT64;
    const size_t scalar = f64 ? sizeof(double) : sizeof(float);
    const unsigned char *in = job->points.data + begin * 3 * scalar;
    unsigned char *pixels = job->pixels.data + begin * 2 * scalar;
    unsigned char *depth = job->depth.data ? job->depth.data + begin * scalar : NULL;
    const bool rational = (job->camera.flags & CP_FLAG_RATIONAL) != 0u;
    const size_t n = end - begin;
    switch (cp_cpu_simd_level()) {
#if defined(__x86_64__) && defined(__GNUC__)
    case CP_SIMD_AVX512:
        project_x86_64_v4(&job->camera, in, pixels, depth, status_block, n, f64, job->camera.lens,
                          rational);
        return;
    case CP_SIMD_AVX2:
        project_x86_64_v3(&job->camera, in, pixels, depth, status_block, n, f64, job->camera.lens,
                          rational);
        return;
#endif
    default:
        project_baseline(&job->camera, in, pixels, depth, status_block, n, f64, job->camera.lens,
                         rational);
        return;
    }
}
