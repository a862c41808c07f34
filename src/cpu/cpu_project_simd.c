/* Vectorised projection (cpu_points.c hands it blocks of points).
 *
 * cp_project (shaders/camproj_model.h) is the reference, and the compute loop below is its
 * formulas: cp_world_to_camera, the shared Brown-Conrady numerator and denominator,
 * cp_bc_apply, cp_tilt_homogeneous, cp_kb_theta_d and cp_distorted_to_pixel, inlined. What
 * differs is the control flow: every early return of cp_project (and of cp_distort)
 * becomes a select, in the same order of precedence, so the loop has no branch and the
 * compiler vectorises it (AVX-512, AVX2 or the baseline's SSE2, chosen at run time,
 * cpu_simd.h). Without FMA contraction (ISO C) the arithmetic is the same IEEE operations
 * in the same order, so every output byte equals the generic path's:
 * tests/test_points.c (every_layout_matches_the_generic_path) checks it at every level the
 * machine has, for every layout.
 *
 * A block runs in passes over SUB points held in arrays of doubles: a load pass (any
 * stride, float32 or float64), the compute pass (only doubles, contiguous: it vectorises
 * whatever the caller's layout), and a store pass that applies cpu_points.c's rule for
 * results that do not fit the output type and writes any stride and type. Kannala-Brandt's
 * atan, which has no vector form in libm, runs as a scalar pass between two vector ones
 * (the camera frame is computed again after it rather than stored). Every camera model and
 * lens is taken: perspective and weak perspective with no lens, Brown-Conrady (4 to 14
 * coefficients, tilted or not) or Kannala-Brandt, and affine cameras, each vectorised; the
 * wide-angle lenses run cp_project itself per point between the same load and store
 * passes (compute_reference). */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "cpu/cpu_lanes.h"
#include "cpu/cpu_project_simd.h"
#include "host/simd.h"

#define CP_INLINE static inline __attribute__((always_inline))

/* Points per pass: the arrays below stay in the L1 cache. */
#define SUB 256

typedef struct lanes {
    double x[SUB], y[SUB], z[SUB];     /* world point */
    double theta[SUB];                 /* Kannala-Brandt: r in, then atan(r) */
    double u[SUB], v[SUB], depth[SUB]; /* results */
    int64_t status[SUB];
} lanes;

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

/* 64-bit flags, not int or bool: cpu_lanes.h. */
CP_INLINE cp_flag finite(double x)
{
    return fabs(x) <= DBL_MAX;
}

/* As cp_view_fits_as: a float32 output holds |x| <= FLT_MAX (NaN passes). */
CP_INLINE int fits(double x, bool f64)
{
    return f64 | !(fabs(x) > (double)FLT_MAX);
}

/* ---- load: points [begin, begin + n) of the view into s->x, y, z ---- */
CP_INLINE void load_points(const cp_view *in, size_t begin, size_t n, lanes *restrict s, bool f64,
                           bool packed)
{
    /* A constant stride for packed points: a variable one defeats the vectoriser. */
    const size_t stride = packed ? 3 * (f64 ? sizeof(double) : sizeof(float)) : in->stride;
    const unsigned char *p = in->data + begin * stride;
    for (size_t i = 0; i < n; i++) {
        s->x[i] = load_scalar(p + i * stride, 0, f64);
        s->y[i] = load_scalar(p + i * stride, 1, f64);
        s->z[i] = load_scalar(p + i * stride, 2, f64);
    }
}

/* ---- compute ---- */
/* The model and lens of one compute instance, constants at each call site. */
typedef struct layout {
    cp_uint model; /* CP_MODEL_* */
    cp_uint lens;  /* CP_LENS_* (NONE for affine cameras) */
    bool rational, tilt;
} layout;

/* The camera-frame point and the normalised image point of cp_project. */
CP_INLINE cp_vec3 camera_point(const cp_camera *c, const lanes *s, size_t i)
{
    return cp_world_to_camera(*c, cp_v3(s->x[i], s->y[i], s->z[i]));
}

CP_INLINE cp_vec2 normalised(const cp_camera *c, cp_vec3 q, layout l)
{
    double sc = c->plane_sign / (l.model == CP_MODEL_PERSPECTIVE ? q.z : c->z_ref);
    return cp_v2(q.x * sc, q.y * sc);
}

/* Kannala-Brandt, first pass: the radius whose atan the scalar pass takes. */
CP_INLINE void kb_radius(const cp_camera *cam, lanes *restrict s, size_t n, layout l)
{
    const cp_camera c = *cam;
#pragma omp simd
    for (size_t i = 0; i < SUB; i++) {
        cp_vec2 d = normalised(&c, camera_point(&c, s, i), l);
        s->theta[i] = sqrt(d.x * d.x + d.y * d.y);
    }
    for (size_t i = 0; i < n; i++)
        s->theta[i] = cp_atan(s->theta[i]);
}

CP_INLINE void compute(const cp_camera *cam, lanes *restrict s, layout l)
{
    const cp_camera c = *cam;
    /* No image bounds: infinite ones give cp_image_status's OK for every finite pixel. */
    const bool bounds = (c.flags & CP_FLAG_IMAGE_BOUNDS) != 0u;
    const double left = bounds ? -0.5 : -INFINITY, top = left;
    const double right = bounds ? c.width - 0.5 : INFINITY;
    const double bottom = bounds ? c.height - 0.5 : INFINITY;
    const bool affine = l.model == CP_MODEL_AFFINE;
#pragma omp simd
    for (size_t i = 0; i < SUB; i++) {
        cp_flag finite_in = finite(s->x[i]) & finite(s->y[i]) & finite(s->z[i]);
        cp_vec3 q = camera_point(&c, s, i);
        cp_flag finite_q = finite_in & finite(q.x) & finite(q.y) & finite(q.z);
        cp_flag front = 1, inside = 1;
        cp_vec2 px;
        if (affine) {
            px = cp_v2(
                cp_affine_dot(c.affine[0], q.x, c.affine[1], q.y, c.affine[2], q.z, c.affine[3]),
                cp_affine_dot(c.affine[4], q.x, c.affine[5], q.y, c.affine[6], q.z, c.affine[7]));
        } else {
            front = q.z > 0.0;
            cp_vec2 d = normalised(&c, q, l);
            if (l.lens != CP_LENS_NONE) {
                double r2 = d.x * d.x + d.y * d.y;
                inside = r2 < c.domain_r2;
                if (l.lens == CP_LENS_KANNALA_BRANDT) {
                    /* cp_distort's Kannala-Brandt branch, atan(r) from the scalar pass. */
                    double r = sqrt(r2);
                    double scale = cp_kb_theta_d(c, s->theta[i]) / r;
                    scale = r > 1e-8 ? scale : 1.0;
                    d = cp_v2(d.x * scale, d.y * scale);
                } else {
                    double radial = cp_bc_radial_numerator(c, r2);
                    if (l.rational)
                        radial = radial / cp_bc_radial_denominator(c, r2);
                    d = cp_bc_apply(c, d, r2, radial);
                    if (l.tilt) {
                        /* cp_tilt_apply, its test of w a select. */
                        cp_vec3 h = cp_tilt_homogeneous(c, d, false);
                        inside = inside & (h.z > 0.0);
                        d = cp_v2(h.x / h.z, h.y / h.z);
                    }
                }
            }
            px = cp_distorted_to_pixel(c, d);
        }
        cp_flag finite_px = finite(px.x) & finite(px.y);
        cp_flag in_image = (px.x >= left) & (px.x < right) & (px.y >= top) & (px.y < bottom);
        /* cp_project's returns, last one first. */
        int64_t st = cp_pick(in_image, CP_STATUS_OK, CP_STATUS_OUTSIDE_IMAGE);
        st = cp_pick(finite_px, st, CP_STATUS_NONFINITE);
        st = cp_pick(inside, st, CP_STATUS_OUT_OF_DOMAIN);
        st = cp_pick(front, st, CP_STATUS_BEHIND);
        st = cp_pick(finite_q, st, CP_STATUS_NONFINITE);
        /* st is OK or OUTSIDE_IMAGE: from the flags, not st (SSE2 has no 64-bit compare). */
        cp_flag valued = finite_q & front & inside & finite_px;
        s->u[i] = cp_keep_or_nan(valued, px.x);
        s->v[i] = cp_keep_or_nan(valued, px.y);
        s->depth[i] = cp_keep_or_nan(finite_q, q.z);
        s->status[i] = st;
    }
}

/* ---- store: cpu_points.c's rule (what does not fit the output is NaN and NONFINITE),
 * then the pixels and depth in their types and strides, the statuses into `status` ---- */
CP_INLINE void store_results(const cp_project_job *job, size_t begin, size_t n,
                             const lanes *restrict s, unsigned char *restrict status,
                             bool pixels_f64, int depth_kind, bool packed)
{
    /* depth_kind: 0 none, 1 float32, 2 float64. */
    const bool depth_f64 = depth_kind == 2;
    const size_t ps = pixels_f64 ? sizeof(double) : sizeof(float);
    const size_t ds = depth_f64 ? sizeof(double) : sizeof(float);
    const size_t pixel_stride = packed ? 2 * ps : job->pixels.stride;
    const size_t depth_stride = packed ? ds : job->depth.stride;
    unsigned char *pixels = job->pixels.data + begin * pixel_stride;
    unsigned char *depth = depth_kind ? job->depth.data + begin * depth_stride : NULL;
    for (size_t i = 0; i < n; i++) {
        int64_t st = s->status[i];
        double u = s->u[i], v = s->v[i], d = s->depth[i];
        int valued = (st == CP_STATUS_OK) | (st == CP_STATUS_OUTSIDE_IMAGE);
        int depth_fits = depth_kind ? fits(d, depth_f64) : 1;
        int overflow = (valued & !(fits(u, pixels_f64) & fits(v, pixels_f64))) | !depth_fits;
        u = overflow ? NAN : u;
        v = overflow ? NAN : v;
        d = depth_fits ? d : NAN;
        st = overflow ? CP_STATUS_NONFINITE : st;
        store_scalar(pixels + i * pixel_stride, 0, u, pixels_f64);
        store_scalar(pixels + i * pixel_stride, 1, v, pixels_f64);
        if (depth_kind)
            store_scalar(depth + i * depth_stride, 0, d, depth_f64);
        status[i] = (unsigned char)st;
    }
}

/* ---- one block: the passes chosen once per call ---- */
CP_INLINE bool views_packed(const cp_project_job *job)
{
    size_t ps = cp_scalar_size(job->pixels.type);
    return job->points.stride == 3 * cp_scalar_size(job->points.type) &&
           job->pixels.stride == 2 * ps &&
           (!job->depth.data || job->depth.stride == cp_scalar_size(job->depth.type));
}

/* What a call's views are, decided once per block. */
typedef struct views_kind {
    bool packed, in_f64, px_f64;
    int depth_kind; /* 0 none, 1 float32, 2 float64 */
} views_kind;

CP_INLINE views_kind views_kind_of(const cp_project_job *job)
{
    views_kind k = {views_packed(job), job->points.type == CAMPROJ_SCALAR_FLOAT64,
                    job->pixels.type == CAMPROJ_SCALAR_FLOAT64,
                    !job->depth.data                            ? 0
                    : job->depth.type == CAMPROJ_SCALAR_FLOAT64 ? 2
                                                                : 1};
    return k;
}

/* The load pass for the views' kind: each branch its own loop. */
CP_INLINE void load_any(const cp_project_job *job, size_t b, size_t n, lanes *restrict s,
                        views_kind k)
{
    if (k.packed && k.in_f64)
        load_points(&job->points, b, n, s, true, true);
    else if (k.packed)
        load_points(&job->points, b, n, s, false, true);
    else if (k.in_f64)
        load_points(&job->points, b, n, s, true, false);
    else
        load_points(&job->points, b, n, s, false, false);
}

/* The store pass for the views' kind. */
CP_INLINE void store_any(const cp_project_job *job, size_t b, size_t n, const lanes *restrict s,
                         unsigned char *restrict st, views_kind k)
{
#define CP_STORE(pf, dk)                                                                           \
    (k.packed ? store_results(job, b, n, s, st, pf, dk, true)                                      \
              : store_results(job, b, n, s, st, pf, dk, false))
    if (k.px_f64)
        k.depth_kind == 2 ? CP_STORE(true, 2)
                          : (k.depth_kind ? CP_STORE(true, 1) : CP_STORE(true, 0));
    else
        k.depth_kind == 2 ? CP_STORE(false, 2)
                          : (k.depth_kind ? CP_STORE(false, 1) : CP_STORE(false, 0));
#undef CP_STORE
}

/* The compute passes for the camera: each camera model and lens its own loop. The tilt
 * instance also serves tilt without the rational terms: their denominator is then
 * computed, and is exactly 1. */
CP_INLINE void compute_layout(const cp_camera *c, lanes *restrict s, size_t n, layout l)
{
    if (l.lens == CP_LENS_KANNALA_BRANDT)
        kb_radius(c, s, n, l);
    compute(c, s, l);
}

/* The wide-angle lenses: cp_project itself, point by point (their square roots, angles
 * and, for Mei, Brown-Conrady's terms are not specialised here yet). */
CP_INLINE void compute_reference(const cp_camera *cam, lanes *restrict s, size_t n)
{
    const cp_camera c = *cam;
    for (size_t i = 0; i < n; i++) {
        cp_projection p = cp_project(c, cp_v3(s->x[i], s->y[i], s->z[i]));
        s->u[i] = p.u;
        s->v[i] = p.v;
        s->depth[i] = p.depth;
        s->status[i] = p.status;
    }
}

CP_INLINE void compute_any(const cp_camera *c, lanes *restrict s, size_t n)
{
    if (c->model != CP_MODEL_AFFINE && cp_lens_takes_ray(c->lens)) {
        compute_reference(c, s, n);
        return;
    }
    const bool rational = (c->flags & CP_FLAG_RATIONAL) != 0u;
    const bool tilt = (c->flags & CP_FLAG_TILT) != 0u;
#define CP_LENSES(model)                                                                           \
    do {                                                                                           \
        if (c->lens == CP_LENS_NONE)                                                               \
            compute_layout(c, s, n, (layout){model, CP_LENS_NONE, false, false});                  \
        else if (c->lens == CP_LENS_KANNALA_BRANDT)                                                \
            compute_layout(c, s, n, (layout){model, CP_LENS_KANNALA_BRANDT, false, false});        \
        else if (tilt)                                                                             \
            compute_layout(c, s, n, (layout){model, CP_LENS_BROWN_CONRADY, true, true});           \
        else if (rational)                                                                         \
            compute_layout(c, s, n, (layout){model, CP_LENS_BROWN_CONRADY, true, false});          \
        else                                                                                       \
            compute_layout(c, s, n, (layout){model, CP_LENS_BROWN_CONRADY, false, false});         \
    } while (0)
    if (c->model == CP_MODEL_AFFINE)
        compute_layout(c, s, n, (layout){CP_MODEL_AFFINE, CP_LENS_NONE, false, false});
    else if (c->model == CP_MODEL_WEAK_PERSPECTIVE)
        CP_LENSES(CP_MODEL_WEAK_PERSPECTIVE);
    else
        CP_LENSES(CP_MODEL_PERSPECTIVE);
#undef CP_LENSES
}

/* Per instruction set level, one load, one compute and one store function (not inlined
 * into each other): every pass is a loop of its own, so inlining them into one function
 * per camera layout only multiplied the loops (load and store kinds times layouts), and
 * the compile time with them (100 s for this file at three levels); a call per pass of
 * SUB points costs nothing. Lanes past a short pass hold zeros or the previous pass's
 * points: computed (on finite values), never stored. */
#define CP_PROJECT_VARIANT(suffix, attributes, name)                                               \
    attributes __attribute__((noinline)) static void load_##suffix(                                \
        const cp_project_job *job, size_t b, size_t n, lanes *restrict s, views_kind k)            \
    {                                                                                              \
        load_any(job, b, n, s, k);                                                                 \
    }                                                                                              \
    attributes __attribute__((noinline)) static void compute_##suffix(const cp_camera *c,          \
                                                                      lanes *restrict s, size_t n) \
    {                                                                                              \
        compute_any(c, s, n);                                                                      \
    }                                                                                              \
    attributes __attribute__((noinline)) static void store_##suffix(                               \
        const cp_project_job *job, size_t b, size_t n, const lanes *restrict s,                    \
        unsigned char *restrict st, views_kind k)                                                  \
    {                                                                                              \
        store_any(job, b, n, s, st, k);                                                            \
    }                                                                                              \
    static void name##_##suffix(const cp_project_job *job, size_t begin, size_t end,              \
                                 unsigned char *status)                                            \
    {                                                                                              \
        const views_kind k = views_kind_of(job);                                                   \
        lanes s;                                                                                   \
        for (size_t i = 0; i < SUB; i++)                                                           \
            s.x[i] = s.y[i] = s.z[i] = s.theta[i] = 0.0;                                           \
        for (size_t b = begin; b < end; b += SUB) {                                                \
            size_t n = end - b < SUB ? end - b : SUB;                                              \
            load_##suffix(job, b, n, &s, k);                                                       \
            compute_##suffix(&job->camera, &s, n);                                                 \
            store_##suffix(job, b, n, &s, status + (b - begin), k);                                \
        }                                                                                          \
    }

CP_SIMD_EACH_LEVEL(CP_PROJECT_VARIANT, project)

void cp_cpu_project_block(const cp_project_job *job, cp_simd_level level, size_t begin, size_t end,
                          unsigned char *status_block)
{
    CP_SIMD_PICK(project, level)(job, begin, end, status_block);
}
