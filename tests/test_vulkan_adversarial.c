/* The standing adversarial suite: every bulk entry point that takes a camera, fed with
 * extreme and non-finite values in every parameter (intrinsics, pose, lens coefficients,
 * reference depth, affine matrix, options) and in its inputs, on the CPU and the Vulkan
 * backends side by side. Every output is pre-filled with a sentinel, so the suite proves
 * that a refused call writes nothing. On accepted calls it holds both backends to the
 * rules docs/architecture.md states ("Precision of the Vulkan backend", "Where the
 * backends may differ"):
 * - no infinity is ever written; a point whose status is not OK (or OUTSIDE_IMAGE for a
 *   projection) has NaN coordinates, an OK point finite ones;
 * - the statuses agree, except where a value beyond float's range takes part
 *   (float_limited()), and there Vulkan may only fail (NONFINITE, NOT_CONVERGED,
 *   BEHIND_CAMERA or OUT_OF_DOMAIN), never give a result that the CPU does not;
 * - OK / OUTSIDE_IMAGE may swap only within rounding of the image border;
 * - where both give a result, it agrees to float precision.
 * Remap is fed extreme map entries (test_vulkan_images.c covers its formats) and must give
 * the same pixels on both backends. */
#include <float.h>
#include <stddef.h>

#include "vk_test_util.h"

/* ---- the values a hostile caller passes ---- */

static const double extreme_values[] = {
    NAN,  INFINITY, -INFINITY, 0.0,   -0.0, 5e-324, 1e-310, 1e-40,   1e-20,    -1e-20,
    1e20, -1e20,    3e38,      -3e38, 1e39, 1e300,  -1e300, DBL_MAX, -DBL_MAX, -1.0};
#define N_EXTREME (sizeof extreme_values / sizeof extreme_values[0])
/* Under the sanitizers, whose job here is memory and undefined behaviour, every third value
 * (the release build runs them all): the whole sweep would take minutes there. */
#ifdef CAMPROJ_TEST_SANITIZED
#define EXTREME_STEP 3
#else
#define EXTREME_STEP 1
#endif

/* A double of a camera, by offset, so that every parameter can be set to every value. */
typedef struct camera_field {
    const char *name;
    size_t offset;
} camera_field;

#define FIELD(member)                                                                              \
    {                                                                                              \
#member, offsetof(camproj_camera, member)                                                  \
    }
static const camera_field camera_fields[] = {
    FIELD(intrinsics.fx),         FIELD(intrinsics.fy),         FIELD(intrinsics.skew),
    FIELD(intrinsics.cx),         FIELD(intrinsics.cy),         FIELD(extrinsics.t.x),
    FIELD(extrinsics.t.z),        FIELD(extrinsics.R.m[0][0]),  FIELD(extrinsics.R.m[2][1]),
    FIELD(reference_depth),       FIELD(affine[0][0]),          FIELD(affine[0][3]),
    FIELD(affine[1][2]),          FIELD(distortion.coeffs[0]),  FIELD(distortion.coeffs[1]),
    FIELD(distortion.coeffs[2]),  FIELD(distortion.coeffs[4]),  FIELD(distortion.coeffs[5]),
    FIELD(distortion.coeffs[7]),  FIELD(distortion.coeffs[9]),  FIELD(distortion.coeffs[11]),
    FIELD(distortion.coeffs[12]), FIELD(distortion.coeffs[13]),
};
#undef FIELD
#define N_FIELDS (sizeof camera_fields / sizeof camera_fields[0])

static void set_field(camproj_camera *cam, const camera_field *f, double value)
{
    memcpy((unsigned char *)cam + f->offset, &value, sizeof value);
}

/* The cameras the sweep starts from: one of each model and lens family. */
static const camera_kind base_kinds[] = {CAM_PINHOLE, CAM_BC5,  CAM_BC14_TILT,
                                         CAM_KB,      CAM_WEAK, CAM_AFFINE};
#define N_BASES (sizeof base_kinds / sizeof base_kinds[0])

/* Magnitudes beyond which (or, nonzero, below which) float32 computation leaves its range:
 * squares of 1e19 overflow float, squares of 1e-19 are below its normal range. */
#define FLOAT_LIMITED_HIGH 1e18
#define FLOAT_LIMITED_LOW  1e-18

static bool beyond_float(double x)
{
    double a = fabs(x);
    return isfinite(x) && (a > FLOAT_LIMITED_HIGH || (a != 0.0 && a < FLOAT_LIMITED_LOW));
}

/* The iterative solvers in float32 cannot reach their criterion for every pixel far
 * outside any image: beyond this normalised distorted radius (100 focal lengths from the
 * principal point, 89.4 degrees off-axis for a pinhole) Vulkan may stop NOT_CONVERGED
 * where the double-precision CPU converges. */
#define FLOAT_SOLVER_RADIUS 100.0

static bool beyond_float_solver(const camproj_camera *cam, const double *px)
{
    const camproj_intrinsics *k = &cam->intrinsics;
    double y = (px[1] - k->cy) / k->fy, x = (px[0] - k->cx - k->skew * y) / k->fx;
    return !(hypot(x, y) <= FLOAT_SOLVER_RADIUS);
}

/* Distance in pixels from a distorted pixel to the image of the lens domain's edge (along
 * its radial ray): a float pixel coordinate cannot resolve a domain edge closer than
 * its rounding, so OK and OUT_OF_DOMAIN may swap there. */
static double domain_edge_distance_px(const camproj_camera *cam, const double *px)
{
    double rd = INFINITY;
    CK_OK(camproj_distortion_valid_domain(&cam->distortion, NULL, &rd));
    const camproj_intrinsics *k = &cam->intrinsics;
    double y = (px[1] - k->cy) / k->fy, x = (px[0] - k->cx - k->skew * y) / k->fx;
    return fabs(hypot(x, y) - rd) * fmax(k->fx, k->fy);
}

/* Whether a parameter of the camera is beyond float (the values the case uses). */
static bool camera_float_limited(const camproj_camera *cam)
{
    const camproj_intrinsics *k = &cam->intrinsics;
    double v[] = {k->fx,
                  k->fy,
                  k->skew,
                  k->cx,
                  k->cy,
                  cam->extrinsics.t.x,
                  cam->extrinsics.t.y,
                  cam->extrinsics.t.z,
                  cam->reference_depth};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        if (beyond_float(v[i]))
            return true;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (beyond_float(cam->extrinsics.R.m[i][j]))
                return true;
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 4; j++)
            if (beyond_float(cam->affine[i][j]))
                return true;
    for (unsigned i = 0; i < CAMPROJ_MAX_DISTORTION_COEFFS; i++)
        if (beyond_float(cam->distortion.coeffs[i]))
            return true;
    return false;
}

/* ---- one bulk call with sentinel-filled outputs ---- */

typedef enum op_kind { OP_PROJECT, OP_UNPROJECT, OP_UNDISTORT, OP_MAP, OP_COUNT } op_kind;
static const char *const op_names[OP_COUNT] = {"project", "unproject", "undistort", "map"};

enum { MAX_POINTS = 64, MAP_W = 8, MAP_H = 6, SENTINEL = 0xA5 };

typedef struct op_input {
    size_t n;
    double in[MAX_POINTS][3]; /* world points, or pixels (x, y) and depth */
    const camproj_intrinsics *new_intrinsics;
} op_input;

typedef struct op_result {
    camproj_status rc;
    size_t n;
    unsigned components;
    double value[MAX_POINTS][3];
    double depth[MAX_POINTS];
    unsigned char status[MAX_POINTS];
} op_result;

static double read_scalar(const unsigned char *p, camproj_scalar_type t)
{
    if (t == CAMPROJ_SCALAR_FLOAT64) {
        double d;
        memcpy(&d, p, sizeof d);
        return d;
    }
    float f;
    memcpy(&f, p, sizeof f);
    return (double)f;
}

static bool all_sentinel(const unsigned char *p, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (p[i] != SENTINEL)
            return false;
    return true;
}

/* Runs `op` on `ctx`; on failure checks that nothing was written and a message was set,
 * on success that the written values follow the rules of the file comment. `what` labels
 * failures. */
static op_result run_op(camproj_context *ctx, op_kind op, const camproj_camera *cam,
                        const op_input *input, camproj_scalar_type out_type, const char *what)
{
    op_result r;
    memset(&r, 0, sizeof r);
    size_t es = out_type == CAMPROJ_SCALAR_FLOAT64 ? sizeof(double) : sizeof(float);
    unsigned char values[MAX_POINTS * 3 * sizeof(double)], depths[MAX_POINTS * sizeof(double)];
    unsigned char status[MAX_POINTS];
    memset(values, SENTINEL, sizeof values);
    memset(depths, SENTINEL, sizeof depths);
    memset(status, SENTINEL, sizeof status);
    double in3[MAX_POINTS][3], in2[MAX_POINTS][2], z[MAX_POINTS];
    for (size_t i = 0; i < input->n; i++) {
        memcpy(in3[i], input->in[i], sizeof in3[i]);
        in2[i][0] = input->in[i][0];
        in2[i][1] = input->in[i][1];
        z[i] = input->in[i][2];
    }
    size_t n = input->n;
    camproj_output_view st = camproj_output_packed(status, n, 1, CAMPROJ_SCALAR_UINT8);
    r.components = op == OP_PROJECT || op == OP_UNDISTORT || op == OP_MAP ? 2 : 3;
    camproj_output_view vals = camproj_output_packed(values, n, r.components, out_type);
    switch (op) {
    case OP_PROJECT: {
        camproj_input_view pts = camproj_input_packed(in3, n, 3, CAMPROJ_SCALAR_FLOAT64);
        camproj_projection_outputs o = {vals, camproj_output_packed(depths, n, 1, out_type), st};
        r.rc = camproj_project_points(ctx, cam, &pts, &o, NULL);
        break;
    }
    case OP_UNPROJECT: {
        camproj_input_view px = camproj_input_packed(in2, n, 2, CAMPROJ_SCALAR_FLOAT64);
        camproj_input_view d = camproj_input_packed(z, n, 1, CAMPROJ_SCALAR_FLOAT64);
        camproj_unprojection_outputs o = {vals, st};
        r.rc = camproj_unproject_pixels(ctx, cam, &px, &d, NULL, &o, NULL);
        break;
    }
    case OP_UNDISTORT: {
        camproj_input_view px = camproj_input_packed(in2, n, 2, CAMPROJ_SCALAR_FLOAT64);
        camproj_undistort_options opt = {NULL, NULL, input->new_intrinsics};
        camproj_undistort_outputs o = {vals, st};
        r.rc = camproj_undistort_pixels(ctx, cam, &px, &opt, &o, NULL);
        break;
    }
    case OP_MAP: {
        /* Maps are float32 only. */
        n = MAP_W * MAP_H;
        es = sizeof(float);
        camproj_map_options opt = {NULL, input->new_intrinsics, CAMPROJ_VIEW_PINHOLE};
        camproj_map_outputs o = {
            {values, MAP_W, MAP_H, MAP_W * 2 * sizeof(float), 2, CAMPROJ_PIXEL_F32},
            {0},
            {0},
            {status, MAP_W, MAP_H, MAP_W, 1, CAMPROJ_PIXEL_U8}};
        r.rc = camproj_undistort_map(ctx, cam, &opt, &o, NULL);
        out_type = CAMPROJ_SCALAR_FLOAT32;
        break;
    }
    default: ck_abort();
    }
    r.n = n;
    if (r.rc != CAMPROJ_OK) {
        ck_assert_msg(camproj_last_error_message()[0] != '\0', "%s: failed without a message",
                      what);
        ck_assert_msg(all_sentinel(values, sizeof values) && all_sentinel(depths, sizeof depths) &&
                          all_sentinel(status, sizeof status),
                      "%s: refused (%s) but wrote to an output", what, camproj_status_string(r.rc));
        return r;
    }
    for (size_t i = 0; i < n; i++) {
        r.status[i] = status[i];
        ck_assert_msg(status[i] < CAMPROJ_POINT_STATUS_COUNT, "%s: point %zu: status byte %u", what,
                      i, status[i]);
        bool valued = status[i] == CAMPROJ_POINT_OK ||
                      (op == OP_PROJECT && status[i] == CAMPROJ_POINT_OUTSIDE_IMAGE);
        for (unsigned c = 0; c < r.components; c++) {
            double v = read_scalar(values + (i * r.components + c) * es, out_type);
            r.value[i][c] = v;
            ck_assert_msg(!isinf(v), "%s: point %zu (%s): an infinity was written", what, i,
                          camproj_point_status_name(status[i]));
            ck_assert_msg(valued ? isfinite(v) : isnan(v),
                          "%s: point %zu is %s but its coordinate is %g", what, i,
                          camproj_point_status_name(status[i]), v);
        }
        if (op == OP_PROJECT) {
            r.depth[i] = read_scalar(depths + i * es, out_type);
            ck_assert_msg(!isinf(r.depth[i]), "%s: point %zu: an infinite depth was written", what,
                          i);
        }
    }
    /* Nothing written past the n elements. */
    ck_assert(all_sentinel(values + n * r.components * es, sizeof values - n * r.components * es));
    ck_assert(all_sentinel(status + n, sizeof status - n));
    return r;
}

static bool is_failure(unsigned s)
{
    return s != CAMPROJ_POINT_OK && s != CAMPROJ_POINT_OUTSIDE_IMAGE;
}

/* Distance of a pixel to the border of the camera's image, in pixels. */
static double border_distance(const camproj_camera *cam, const double *px)
{
    double w = cam->image_width, h = cam->image_height;
    double dx = fmin(fabs(px[0] + 0.5), fabs(px[0] - (w - 0.5)));
    double dy = fmin(fabs(px[1] + 0.5), fabs(px[1] - (h - 0.5)));
    return fmin(dx, dy);
}

typedef struct sweep_stats {
    size_t calls, refused, points, compared, gpu_failed_beyond_float, border_swaps,
        gpu_converged_cpu_not, domain_swaps, vulkan_refused, depth_swaps;
    double worst_relative, worst_backward;
} sweep_stats;

/* The CPU and Vulkan results of one case against each other (file comment). */
static void compare_results(const op_result *c, const op_result *g, op_kind op,
                            const camproj_camera *cam, const op_input *input, bool case_limited,
                            const char *what, sweep_stats *stats)
{
    stats->calls++;
    if (c->rc == CAMPROJ_OK && g->rc == CAMPROJ_ERROR_UNSUPPORTED && case_limited) {
        /* A parameter beyond float32's range: Vulkan refuses the camera, and says which. */
        ck_assert_msg(strstr(camproj_last_error_message(), "float32") != NULL, "%s: %s", what,
                      camproj_last_error_message());
        stats->vulkan_refused++;
        return;
    }
    ck_assert_msg(c->rc == g->rc, "%s: the CPU says %s, Vulkan %s", what,
                  camproj_status_string(c->rc), camproj_status_string(g->rc));
    if (c->rc != CAMPROJ_OK) {
        stats->refused++;
        return;
    }
    for (size_t i = 0; i < c->n; i++) {
        stats->points++;
        bool limited = case_limited;
        if (op != OP_MAP)
            for (int k = 0; k < 3; k++)
                limited = limited || beyond_float(input->in[i][k]);
        for (unsigned k = 0; k < c->components; k++)
            limited = limited || beyond_float(c->value[i][k]);
        if (op == OP_PROJECT)
            limited = limited || beyond_float(c->depth[i]);
        if (op == OP_UNPROJECT || op == OP_UNDISTORT)
            limited = limited || beyond_float_solver(cam, input->in[i]);
        unsigned cs = c->status[i], gs = g->status[i];
        if (cs != gs) {
            if (is_failure(gs) && limited) {
                stats->gpu_failed_beyond_float++;
                continue;
            }
            if (cs == CAMPROJ_POINT_NOT_CONVERGED && gs == CAMPROJ_POINT_OK && limited &&
                op == OP_UNPROJECT) {
                /* Far out, the float solver may stop within its own (coarser) floor where
                 * the double one runs out of iterations: its answer must reproject. */
                camproj_vec2 back;
                camproj_point_status bs;
                camproj_vec3 w = {g->value[i][0], g->value[i][1], g->value[i][2]};
                CK_OK(camproj_project_point(cam, w, &back, NULL, &bs));
                double size = hypot(input->in[i][0] - cam->intrinsics.cx,
                                    input->in[i][1] - cam->intrinsics.cy) +
                              fmax(cam->intrinsics.fx, cam->intrinsics.fy);
                ck_assert_msg(hypot(back.x - input->in[i][0], back.y - input->in[i][1]) <=
                                  64 * FLT_EPSILON * size,
                              "%s: point %zu: Vulkan's answer does not reproject", what, i);
                stats->gpu_converged_cpu_not++;
                continue;
            }
            bool swap = op == OP_PROJECT && !is_failure(cs) && !is_failure(gs) &&
                        border_distance(cam, c->value[i]) < 1e-2 + 1e-6 * fabs(c->value[i][0]);
            if (op == OP_PROJECT &&
                (cs == CAMPROJ_POINT_BEHIND_CAMERA || gs == CAMPROJ_POINT_BEHIND_CAMERA)) {
                /* z = 0 is a threshold too: within float rounding of the point and the
                 * translation (or below float's normal range), either side. */
                const camproj_vec3 *t = &cam->extrinsics.t;
                double size = fabs(input->in[i][0]) + fabs(input->in[i][1]) +
                              fabs(input->in[i][2]) + fabs(t->x) + fabs(t->y) + fabs(t->z);
                swap = fabs(c->depth[i]) <= 16 * FLT_EPSILON * size + 1e-30;
                stats->depth_swaps += swap;
            }
            if ((cs == CAMPROJ_POINT_OUT_OF_DOMAIN && gs == CAMPROJ_POINT_OK) ||
                (cs == CAMPROJ_POINT_OK && gs == CAMPROJ_POINT_OUT_OF_DOMAIN)) {
                if (op == OP_UNPROJECT || op == OP_UNDISTORT) {
                    swap = domain_edge_distance_px(cam, input->in[i]) <=
                           16 * FLT_EPSILON *
                               (1.0 + fmax(fabs(input->in[i][0]), fabs(input->in[i][1])));
                    stats->domain_swaps += swap;
                }
            }
            ck_assert_msg(swap, "%s: point %zu (%g, %g, %g) is %s on the CPU, %s on Vulkan%s", what,
                          i, input->in[i][0], input->in[i][1], input->in[i][2],
                          camproj_point_status_name((camproj_point_status)cs),
                          camproj_point_status_name((camproj_point_status)gs),
                          limited ? "" : " (no value beyond float's range takes part)");
            stats->border_swaps++;
            continue;
        }
        if (is_failure(cs))
            continue;
        if (op == OP_UNPROJECT || op == OP_UNDISTORT) {
            /* The inverse near a fold is ill-conditioned: judge Vulkan's answer by its
             * backward error, its reprojection by the CPU, against the float rounding of the
             * pixel and of the criterion's floor (cp_tolerance_floor). */
            camproj_vec2 back;
            if (op == OP_UNPROJECT) {
                camproj_point_status bs;
                camproj_vec3 w = {g->value[i][0], g->value[i][1], g->value[i][2]};
                CK_OK(camproj_project_point(cam, w, &back, NULL, &bs));
            } else {
                camproj_intrinsics normalised = {1, 1, 0, 0, 0};
                back = ideal_to_pixel(cam, NULL,
                                      input->new_intrinsics ? input->new_intrinsics : &normalised,
                                      g->value[i][0], g->value[i][1]);
            }
            const camproj_intrinsics *k = &cam->intrinsics;
            double size = fabs(input->in[i][0]) + fabs(input->in[i][1]) + fmax(k->fx, k->fy);
            if (op == OP_UNPROJECT) {
                /* A world point far larger than its depth (translation against a close
                 * point) is rounded in float relative to its size, seen from the depth. */
                const camproj_vec3 *t = &cam->extrinsics.t;
                double w = fabs(g->value[i][0]) + fabs(g->value[i][1]) + fabs(g->value[i][2]) +
                           fabs(t->x) + fabs(t->y) + fabs(t->z);
                double z = cam->model == CAMPROJ_CAMERA_WEAK_PERSPECTIVE ? cam->reference_depth
                                                                         : input->in[i][2];
                size *= fmax(1.0, w / fabs(z));
            }
            double err = hypot(back.x - input->in[i][0], back.y - input->in[i][1]);
            if (!limited && err / size > stats->worst_backward)
                stats->worst_backward = err / size;
            ck_assert_msg(limited || err <= 16 * FLT_EPSILON * size,
                          "%s: point %zu (%g, %g): Vulkan's answer reprojects %g px away", what, i,
                          input->in[i][0], input->in[i][1], err);
            stats->compared++;
            continue;
        }
        /* Both give a result: float32 rounding of the whole chain, relative to the value's
         * magnitude (1e-3 px at 1000 px is what tolerances.h bounds on real cameras). */
        for (unsigned k = 0; k < c->components; k++) {
            double ref = c->value[i][k], got = g->value[i][k];
            bool in_pixels =
                op == OP_PROJECT || op == OP_MAP || (op == OP_UNDISTORT && input->new_intrinsics);
            double scale = fmax(fabs(ref), in_pixels ? 1e3 : 1.0);
            /* A perspective division by a depth that cancelled (|X_c.z| much smaller than
             * the point and translation it comes from) amplifies float rounding. */
            double cond = 1.0;
            if (op == OP_PROJECT && cam->model == CAMPROJ_CAMERA_PERSPECTIVE) {
                const camproj_vec3 *t = &cam->extrinsics.t;
                double size = fabs(input->in[i][0]) + fabs(input->in[i][1]) +
                              fabs(input->in[i][2]) + fabs(t->x) + fabs(t->y) + fabs(t->z);
                cond = fmax(1.0, size / fabs(c->depth[i]));
            }
            double rel = fabs(got - ref) / scale / cond;
            if (!limited && rel > stats->worst_relative) {
                stats->worst_relative = rel;
                if (getenv("CAMPROJ_TEST_VERBOSE"))
                    printf("  worst so far: %s, point %zu (%g, %g, %g) component %u: %.9g vs "
                           "%.9g\n",
                           what, i, input->in[i][0], input->in[i][1], input->in[i][2], k, ref, got);
            }
            /* Outside the image a lens may be evaluated near a pole of its rational terms
             * or past a fold, where no bound holds; there only gross errors are caught. */
            double bound = cs == CAMPROJ_POINT_OUTSIDE_IMAGE ? 1e-3 : 1e-5;
            ck_assert_msg(limited || rel <= bound,
                          "%s: point %zu component %u: %.9g on the CPU, %.9g on Vulkan", what, i, k,
                          ref, got);
        }
        stats->compared++;
    }
}

/* The points each operation gets: the image's centre, corners and beyond, tiny and huge
 * magnitudes, and non-finite values. */
static op_input inputs_for(op_kind op, const camproj_camera *cam)
{
    op_input in;
    memset(&in, 0, sizeof in);
    static const double mags[] = {0.0, 1e-40, 1e-20, 1e-3, 0.5, 1, 10, 1e3, 1e6, 1e20, 1e39, 1e300};
    size_t n = 0;
    if (op == OP_PROJECT) {
        for (size_t m = 0; m < sizeof mags / sizeof mags[0]; m++) {
            double a = mags[m];
            double pts[4][3] = {{a, -0.5 * a, 1}, {0.1, 0.2, a}, {a, a, a}, {-a, 0.3 * a, 5}};
            for (int k = 0; k < 4; k++)
                memcpy(in.in[n++], pts[k], sizeof pts[k]);
        }
        double special[][3] = {{NAN, 0, 1}, {0, INFINITY, 1}, {0, 0, -INFINITY},
                               {0, 0, 0},   {0.2, 0.1, 2},    {-0.3, 0.25, 3}};
        for (size_t k = 0; k < sizeof special / sizeof special[0]; k++)
            memcpy(in.in[n++], special[k], sizeof special[k]);
    } else {
        double cx = cam->intrinsics.cx, cy = cam->intrinsics.cy;
        for (size_t m = 0; m < sizeof mags / sizeof mags[0]; m++) {
            double a = mags[m];
            double pts[4][3] = {{cx + a, cy - 0.7 * a, 2},
                                {cx - a, cy, a},
                                {cx + 0.5 * a, cy + a, 1e-3},
                                {a, a, 1}};
            for (int k = 0; k < 4; k++)
                memcpy(in.in[n++], pts[k], sizeof pts[k]);
        }
        double special[][3] = {{NAN, 0, 1}, {0, INFINITY, 1}, {cx, cy, -1},
                               {cx, cy, 0}, {cx, cy, NAN},    {cx + 300, cy - 200, 1e-320}};
        for (size_t k = 0; k < sizeof special / sizeof special[0]; k++)
            memcpy(in.in[n++], special[k], sizeof special[k]);
    }
    ck_assert(n <= MAX_POINTS);
    in.n = n;
    return in;
}

/* One case on both backends, for every operation the camera supports and both output
 * types. */
static void run_case(camproj_context *cpu, camproj_context *gpu, const camproj_camera *cam,
                     const camproj_intrinsics *new_intrinsics, const char *label,
                     sweep_stats *stats)
{
    bool limited =
        camera_float_limited(cam) ||
        (new_intrinsics && (beyond_float(new_intrinsics->fx) || beyond_float(new_intrinsics->fy) ||
                            beyond_float(new_intrinsics->skew) ||
                            beyond_float(new_intrinsics->cx) || beyond_float(new_intrinsics->cy)));
    for (int op = 0; op < OP_COUNT; op++) {
        op_input in = inputs_for((op_kind)op, cam);
        in.new_intrinsics = new_intrinsics;
        for (int t = 0; t < (op == OP_MAP ? 1 : 2); t++) {
            camproj_scalar_type type = t ? CAMPROJ_SCALAR_FLOAT64 : CAMPROJ_SCALAR_FLOAT32;
            char what[256];
            snprintf(what, sizeof what, "%s, %s, %s outputs", label, op_names[op],
                     t ? "float64" : "float32");
            op_result c = run_op(cpu, (op_kind)op, cam, &in, type, what);
            op_result g = run_op(gpu, (op_kind)op, cam, &in, type, what);
            compare_results(&c, &g, (op_kind)op, cam, &in, limited, what, stats);
        }
    }
}

static void print_stats(const char *what, const sweep_stats *s)
{
    printf("%s: %zu calls (%zu refused by both, nothing written; %zu by Vulkan only, a "
           "parameter beyond float32), %zu points; %zu results compared "
           "(worst %.2g relative, backward %.2g of |pixel| + f), %zu failed on Vulkan only with a "
           "value beyond float's "
           "range, %zu OK/OUTSIDE_IMAGE swaps at the border, %zu converged (and reproject) on "
           "Vulkan only, far out, %zu OK/OUT_OF_DOMAIN swaps within float rounding of the "
           "domain's edge, %zu BEHIND_CAMERA swaps within float rounding of z = 0\n",
           what, s->calls, s->refused, s->vulkan_refused, s->points, s->compared, s->worst_relative,
           s->worst_backward, s->gpu_failed_beyond_float, s->border_swaps, s->gpu_converged_cpu_not,
           s->domain_swaps, s->depth_swaps);
}

/* Every camera parameter of every model set to every extreme value. */
START_TEST(extreme_camera_parameters)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    sweep_stats stats = {0};
    test_rng rng = {20261216};
    for (size_t b = 0; b < N_BASES; b++) {
        camproj_camera base = make_camera(&rng, base_kinds[b]);
        char label[256];
        snprintf(label, sizeof label, "%s, unchanged", kind_names[base_kinds[b]]);
        run_case(cpu, gpu, &base, NULL, label, &stats);
        for (size_t f = 0; f < N_FIELDS; f++)
            for (size_t v = 0; v < N_EXTREME; v += EXTREME_STEP) {
                camproj_camera cam = base;
                set_field(&cam, &camera_fields[f], extreme_values[v]);
                snprintf(label, sizeof label, "%s, %s = %g", kind_names[base_kinds[b]],
                         camera_fields[f].name, extreme_values[v]);
                run_case(cpu, gpu, &cam, NULL, label, &stats);
            }
    }
    print_stats("extreme camera parameters", &stats);
    ck_assert(stats.refused > 0 && stats.compared > 0);
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

/* The options: the new camera matrix of undistortion and maps at every extreme value. */
START_TEST(extreme_new_intrinsics)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    sweep_stats stats = {0};
    test_rng rng = {7};
    camproj_camera cam = make_camera(&rng, CAM_BC5);
    for (int field = 0; field < 5; field++)
        for (size_t v = 0; v < N_EXTREME; v += EXTREME_STEP) {
            camproj_intrinsics k = cam.intrinsics;
            double *p[5] = {&k.fx, &k.fy, &k.skew, &k.cx, &k.cy};
            *p[field] = extreme_values[v];
            char label[128];
            snprintf(label, sizeof label, "new intrinsics field %d = %g", field, extreme_values[v]);
            run_case(cpu, gpu, &cam, &k, label, &stats);
        }
    print_stats("extreme new intrinsics", &stats);
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

/* The cases of results that do not fit the output: the status says what
 * was written, NONFINITE with NaN where a value would have been an infinity. */
START_TEST(results_beyond_float_range)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(1);
    camproj_context *both[2] = {cpu, gpu};
    test_rng rng = {11};
    camproj_camera cam = make_camera(&rng, CAM_BC5);

    /* A depth beyond float's range, into float32 depths: NONFINITE with a NaN depth on
     * both backends (Vulkan reads the input as float: already infinite there). */
    op_input far = {.n = 1, .in = {{1e300, 2e300, 1e300}}};
    for (int b = 0; b < 2; b++) {
        op_result r = run_op(both[b], OP_PROJECT, &cam, &far, CAMPROJ_SCALAR_FLOAT32, "far point");
        CK_OK(r.rc);
        ck_assert_int_eq(r.status[0], CAMPROJ_POINT_NONFINITE);
        ck_assert(isnan(r.depth[0]) && isnan(r.value[0][0]));
    }
    /* Into float64 outputs, the CPU's double result fits: a projection with its depth. */
    op_result r = run_op(cpu, OP_PROJECT, &cam, &far, CAMPROJ_SCALAR_FLOAT64, "far point, f64");
    ck_assert_int_ne(r.status[0], CAMPROJ_POINT_NONFINITE);
    ck_assert(isfinite(r.depth[0]));

    /* Unprojection at a depth of 1e300 into float32 points. */
    op_input deep = {.n = 1, .in = {{cam.intrinsics.cx + 10, cam.intrinsics.cy, 1e300}}};
    for (int b = 0; b < 2; b++) {
        r = run_op(both[b], OP_UNPROJECT, &cam, &deep, CAMPROJ_SCALAR_FLOAT32, "deep pixel");
        CK_OK(r.rc);
        ck_assert_int_eq(r.status[0], CAMPROJ_POINT_NONFINITE);
    }

    /* Undistortion to a new camera matrix with fx = fy = 1e308: on the CPU, NONFINITE into
     * float32 outputs, finite pixels into float64; Vulkan refuses the camera matrix. */
    camproj_intrinsics huge = {1e308, 1e308, 0, 0, 0};
    op_input px = {.n = 2,
                   .in = {{cam.intrinsics.cx - 300, cam.intrinsics.cy - 200, 1},
                          {cam.intrinsics.cx + 100, cam.intrinsics.cy + 50, 1}},
                   .new_intrinsics = &huge};
    r = run_op(cpu, OP_UNDISTORT, &cam, &px, CAMPROJ_SCALAR_FLOAT32, "new fx 1e308, f32");
    CK_OK(r.rc);
    for (size_t i = 0; i < 2; i++)
        ck_assert_int_eq(r.status[i], CAMPROJ_POINT_NONFINITE);
    r = run_op(cpu, OP_UNDISTORT, &cam, &px, CAMPROJ_SCALAR_FLOAT64, "new fx 1e308, f64");
    for (size_t i = 0; i < 2; i++)
        ck_assert_int_eq(r.status[i], CAMPROJ_POINT_OK);
    r = run_op(gpu, OP_UNDISTORT, &cam, &px, CAMPROJ_SCALAR_FLOAT64, "new fx 1e308, vulkan");
    ck_assert_int_eq(r.rc, CAMPROJ_ERROR_UNSUPPORTED);

    /* A camera with fx = 1e300: its projections into float32 are NONFINITE on the CPU, and
     * so is its undistortion map (sources beyond float), never an infinity; Vulkan refuses
     * the camera with a message that names the focal length. */
    camproj_camera wide = cam;
    wide.intrinsics.fx = 1e300;
    memset(&wide.extrinsics, 0, sizeof wide.extrinsics); /* the point below in view */
    wide.extrinsics.R.m[0][0] = wide.extrinsics.R.m[1][1] = wide.extrinsics.R.m[2][2] = 1;
    op_input near = {.n = 1, .in = {{0.1, 0.1, 2}}};
    r = run_op(cpu, OP_PROJECT, &wide, &near, CAMPROJ_SCALAR_FLOAT32, "fx 1e300, f32");
    ck_assert_int_eq(r.status[0], CAMPROJ_POINT_NONFINITE);
    r = run_op(cpu, OP_PROJECT, &wide, &near, CAMPROJ_SCALAR_FLOAT64, "fx 1e300, f64");
    ck_assert_int_eq(r.status[0], CAMPROJ_POINT_OUTSIDE_IMAGE);
    op_input map = {.n = 0, .new_intrinsics = &cam.intrinsics};
    r = run_op(cpu, OP_MAP, &wide, &map, CAMPROJ_SCALAR_FLOAT32, "map of fx 1e300");
    CK_OK(r.rc);
    size_t nonfinite = 0;
    for (size_t i = 0; i < r.n; i++)
        nonfinite += r.status[i] == CAMPROJ_POINT_NONFINITE;
    ck_assert_uint_gt(nonfinite, r.n / 2);
    r = run_op(gpu, OP_PROJECT, &wide, &near, CAMPROJ_SCALAR_FLOAT32, "fx 1e300, vulkan");
    ck_assert_int_eq(r.rc, CAMPROJ_ERROR_UNSUPPORTED);
    ck_assert_ptr_nonnull(strstr(camproj_last_error_message(), "focal length fx"));
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

/* Remap with hostile map entries: every pair of extreme coordinates (non-finite, far
 * outside, beyond int32 and float's integer range, just outside the edges, subnormal), every
 * pixel type, interpolation and border, on both backends: the same pixels (within a level
 * for integer types, float rounding for F32; test_vulkan_images.c documents both). */
START_TEST(extreme_map_entries)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(2);
    enum { SW = 7, SH = 5 };
    static const float coords[] = {NAN,       INFINITY, -INFINITY,   1e30f,        -1e30f,
                                   2.2e9f,    -2.2e9f,  16777217.0f, -16777217.0f, -0.5f,
                                   -0.50001f, -1.0f,    -1.5f,       6.5f,         6.49999f,
                                   4.5f,      1e-40f,   -0.0f,       3.25f,        FLT_MAX};
    enum { NC = sizeof coords / sizeof coords[0] };
    static float map[NC][NC][2];
    for (int y = 0; y < NC; y++)
        for (int x = 0; x < NC; x++) {
            map[y][x][0] = coords[x];
            map[y][x][1] = coords[y];
        }
    camproj_map_view mv = {{map, NC, NC, sizeof map[0], 2, CAMPROJ_PIXEL_F32}, {0}, {0}};
    test_rng rng = {99};
    size_t compared = 0;
    for (int t = CAMPROJ_PIXEL_U8; t <= CAMPROJ_PIXEL_F32; t++)
        for (unsigned cn = 1; cn <= 4; cn += (cn == 1 ? 2 : 1)) {
            camproj_pixel_type type = (camproj_pixel_type)t;
            void *src = make_image(&rng, SW, SH, cn, type);
            camproj_image_view sv = {src, SW, SH, SW * cn * scalar_size(type), cn, type};
            size_t n = (size_t)NC * NC * cn, bytes = n * scalar_size(type);
            unsigned char *out_gpu = malloc(bytes), *out_cpu = malloc(bytes);
            for (int interp = 0; interp < 3; interp++)
                for (int border = 0; border < 3; border++) {
                    camproj_remap_options o = camproj_remap_options_default();
                    o.interpolation = interp_of_cv(interp);
                    o.border = (camproj_border)border;
                    for (unsigned c = 0; c < 4; c++)
                        o.border_value[c] = 0.25 * type_max(type) * (c + 1);
                    /* TRANSPARENT leaves pixels alone: both start from the same bytes. */
                    memset(out_gpu, 0x5a, bytes);
                    memset(out_cpu, 0x5a, bytes);
                    camproj_image_view gv = {out_gpu, NC,  NC, NC * cn * scalar_size(type),
                                             cn,      type};
                    camproj_image_view cv = {out_cpu, NC,  NC, NC * cn * scalar_size(type),
                                             cn,      type};
                    CK_OK(camproj_remap(gpu, &sv, &mv, &gv, &o));
                    CK_OK(camproj_remap(cpu, &sv, &mv, &cv, &o));
                    for (size_t i = 0; i < n; i++) {
                        double g = get_px(out_gpu, type, i), c = get_px(out_cpu, type, i);
                        double tol = type == CAMPROJ_PIXEL_F32 ? 1e-5 * type_max(type) : 1.0;
                        size_t px = i / cn;
                        ck_assert_msg(isfinite(g) && isfinite(c) && fabs(g - c) <= tol,
                                      "type %d, %u channels, interpolation %d, border %d, "
                                      "entry (%g, %g): Vulkan %g, CPU %g",
                                      t, cn, interp, border, (double)coords[px % NC],
                                      (double)coords[px / NC], g, c);
                        compared++;
                    }
                }
            free(src);
            free(out_gpu);
            free(out_cpu);
        }
    printf("extreme map entries: %zu pixel values agree on both backends\n", compared);
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

/* Ray lenses near their domain's edge: the division by the lens's denominator (Mei's
 * z + xi d, UCM's alpha d + (1 - alpha) z, EUCM's and the double sphere's likewise) loses
 * float's digits as it nears 0, so the backends agree to 1e-5 of the pixel's magnitude
 * times that division's conditioning d / |denominator| (docs/architecture.md, "Where the
 * backends may differ"), however large the pixels (Mei at xi near 1 reaches 1e20 px). */
static double ray_lens_conditioning(const camproj_distortion *d, const double *p)
{
    const double x = p[0], y = p[1], z = p[2], r2 = x * x + y * y, n = sqrt(r2 + z * z);
    const double *k = d->coeffs;
    double den = n;
    switch (d->model) {
    case CAMPROJ_DISTORTION_MEI: den = z + k[0] * n; break;
    case CAMPROJ_DISTORTION_UNIFIED: den = k[0] * n + (1 - k[0]) * z; break;
    case CAMPROJ_DISTORTION_EXTENDED_UNIFIED:
        den = k[0] * sqrt(k[1] * r2 + z * z) + (1 - k[0]) * z;
        break;
    case CAMPROJ_DISTORTION_DOUBLE_SPHERE: {
        const double zs = k[0] * n + z;
        den = k[1] * sqrt(r2 + zs * zs) + (1 - k[1]) * zs;
        break;
    }
    default: break;
    }
    return fmax(1.0, n / fabs(den));
}

START_TEST(ray_lenses_near_their_domain_edge)
{
    camproj_context *gpu = vulkan_context();
    camproj_context *cpu = cpu_context(1);
    static const struct {
        camproj_distortion_model model;
        double k[5];
        unsigned n;
    } lenses[] = {
        {CAMPROJ_DISTORTION_MEI, {0.9999, 0.01, 0, 0, 0}, 5},
        {CAMPROJ_DISTORTION_MEI, {1.0, 0, 0, 0, 0}, 5},
        {CAMPROJ_DISTORTION_MEI, {0.5, -0.02, 0.001, 0, 0}, 5},
        {CAMPROJ_DISTORTION_UNIFIED, {0.6}, 1},
        {CAMPROJ_DISTORTION_UNIFIED, {0.3}, 1},
        {CAMPROJ_DISTORTION_EXTENDED_UNIFIED, {0.6, 1.1}, 2},
        {CAMPROJ_DISTORTION_DOUBLE_SPHERE, {-0.2, 0.59}, 2},
        {CAMPROJ_DISTORTION_DOUBLE_SPHERE, {0.9, 0.9}, 2},
        {CAMPROJ_DISTORTION_FOV, {0.9}, 1},
    };
    enum { STEPS = 8, AZIMUTHS = 3, N = STEPS * AZIMUTHS * 2 };
    double worst = 0.0, largest_px = 0.0;
    size_t compared = 0;
    for (size_t l = 0; l < sizeof lenses / sizeof lenses[0]; l++) {
        camproj_camera cam;
        camproj_intrinsics K;
        CK_OK(camproj_intrinsics_from_pixels(400, 410, 0, 320, 240, &K));
        camproj_distortion d;
        CK_OK(camproj_distortion_init(lenses[l].model, lenses[l].k, lenses[l].n, &d));
        CK_OK(camproj_camera_init_perspective(&K, NULL, &d, 640, 480, &cam));
        double edge;
        CK_OK(camproj_distortion_valid_angle(&d, &edge));
        double xyz[3 * N];
        size_t m = 0;
        for (int s = 0; s < STEPS; s++)
            for (int a = 0; a < AZIMUTHS; a++)
                for (int scale = 0; scale < 2; scale++) {
                    const double theta = edge * (1.0 - pow(10.0, -1.0 - s)), phi = 0.3 + 2.0 * a;
                    const double len = scale ? 250.0 : 1.0;
                    xyz[3 * m] = len * sin(theta) * cos(phi);
                    xyz[3 * m + 1] = len * sin(theta) * sin(phi);
                    xyz[3 * m + 2] = len * cos(theta);
                    m++;
                }
        camproj_input_view in = camproj_input_packed(xyz, m, 3, CAMPROJ_SCALAR_FLOAT64);
        projection c = project_with(cpu, &cam, &in, m), g = project_with(gpu, &cam, &in, m);
        for (size_t i = 0; i < m; i++) {
            const bool c_px = c.status[i] == CAMPROJ_POINT_OK ||
                              c.status[i] == CAMPROJ_POINT_OUTSIDE_IMAGE;
            const bool g_px = g.status[i] == CAMPROJ_POINT_OK ||
                              g.status[i] == CAMPROJ_POINT_OUTSIDE_IMAGE;
            if (!c_px || !g_px)
                continue; /* within rounding of the edge a status may differ (rule 4) */
            const double cond = ray_lens_conditioning(&d, &xyz[3 * i]);
            for (int k = 0; k < 2; k++) {
                const double ref = c.uv[2 * i + (size_t)k], got = g.uv[2 * i + (size_t)k];
                const double rel = fabs(got - ref) / fmax(fabs(ref), 1e3) / cond;
                worst = fmax(worst, rel);
                largest_px = fmax(largest_px, fabs(ref));
                ck_assert_msg(rel <= 1e-5,
                              "%s %g: point (%g, %g, %g) component %d: %.9g on the CPU, %.9g on "
                              "Vulkan (conditioning %g)",
                              camproj_distortion_model_name(d.model), d.coeffs[0], xyz[3 * i],
                              xyz[3 * i + 1], xyz[3 * i + 2], k, ref, got, cond);
            }
            compared++;
        }
        projection_free(&c);
        projection_free(&g);
    }
    ck_assert_uint_gt(compared, 100);
    printf("ray lenses near the edge: %zu points, largest pixel %g, worst error %.3g of the "
           "bound's unit (1e-5 allowed)\n",
           compared, largest_px, worst);
    camproj_context_destroy(cpu);
    vulkan_context_done(gpu);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("vulkan adversarial");
    TCase *tc = tcase_create("adversarial");
    tcase_add_test(tc, results_beyond_float_range);
    tcase_add_test(tc, extreme_camera_parameters);
    tcase_add_test(tc, extreme_new_intrinsics);
    tcase_add_test(tc, extreme_map_entries);
    tcase_add_test(tc, ray_lenses_near_their_domain_edge);
    tcase_set_timeout(tc, 900);
    suite_add_tcase(s, tc);
    return vk_run_suite(s);
}
