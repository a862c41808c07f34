/* Shared by the Vulkan suites (test_vulkan_*.c): contexts with validation, every camera
 * model the kernels implement, points away from decision boundaries, GPU-vs-CPU
 * comparisons and the backward errors of the inverse operations, and the suites' main. */
#ifndef CAMPROJ_TESTS_VK_TEST_UTIL_H
#define CAMPROJ_TESTS_VK_TEST_UTIL_H

#include <pthread.h>
#include <stdbool.h>
#include <sys/wait.h>
#include <unistd.h>

#define CAMPROJ_EXPERIMENTAL 1 /* camproj_last_kernel_time_ns */
#include "camproj/experimental.h"
#include "camproj/vulkan.h"
#include "image_util.h"
#include "test_util.h"
#include "tolerances.h"

#define IMAGE_W 4000
#define IMAGE_H 3000

/* ---- contexts ---- */

static inline bool require_validation(void)
{
    const char *v = getenv("CAMPROJ_TEST_REQUIRE_VULKAN");
    return v && strcmp(v, "0") != 0;
}

static inline camproj_context *vulkan_context_with(camproj_context_options p)
{
    p.backend = CAMPROJ_BACKEND_VULKAN;
    p.vulkan_validation = 1;
    camproj_context *ctx = NULL;
    CK_OK(camproj_context_create(&p, &ctx));
    camproj_context_info info;
    CK_OK(camproj_context_get_info(ctx, &info));
    ck_assert_int_eq(info.backend, CAMPROJ_BACKEND_VULKAN);
    /* CI installs the validation layer; elsewhere it may be missing, and then the
     * zero-validation-errors check of vulkan_context_done() cannot run: a skip. */
    if (require_validation())
        ck_assert_msg(info.validation_enabled, "the validation layer is not active");
    else if (!info.validation_enabled)
        test_note_skip("the validation layer is not installed: validation errors are not "
                       "counted (install vulkan-validationlayers)");
    return ctx;
}

static inline camproj_context *vulkan_context(void)
{
    return vulkan_context_with(camproj_context_options_default());
}

/* Destroys a Vulkan context after checking that validation saw no error. */
static inline void vulkan_context_done(camproj_context *ctx)
{
    camproj_context_info info;
    CK_OK(camproj_context_get_info(ctx, &info));
    ck_assert_msg(info.validation_errors == 0, "%llu Vulkan validation errors",
                  (unsigned long long)info.validation_errors);
    camproj_context_destroy(ctx);
}

/* ---- cameras: every model the kernels implement ---- */

typedef enum camera_kind {
    CAM_PINHOLE,
    CAM_INVERTED,
    CAM_SKEW,
    CAM_BC4,
    CAM_BC5,
    CAM_BC5_FOLDING,
    CAM_BC8,
    CAM_BC12,
    CAM_BC14_TILT,
    CAM_KB,
    CAM_WEAK,
    CAM_AFFINE,
    CAM_ORTHO,
    CAM_KIND_COUNT
} camera_kind;

__attribute__((unused)) static const char *const kind_names[CAM_KIND_COUNT] = {
    "pinhole",         "inverted pinhole", "skewed K",         "brown-conrady 4",
    "brown-conrady 5", "folding bc 5",     "brown-conrady 8",  "brown-conrady 12",
    "bc 14 + tilt",    "kannala-brandt",   "weak perspective", "affine",
    "orthographic"};

static inline camproj_camera make_camera(test_rng *rng, camera_kind kind)
{
    double f = rng_uniform(rng, 1800, 3000);
    camproj_intrinsics k = {f, f * rng_uniform(rng, 0.98, 1.02), 0, rng_uniform(rng, 1950, 2050),
                            rng_uniform(rng, 1450, 1550)};
    if (kind == CAM_SKEW)
        k.skew = rng_uniform(rng, -8, 8);
    camproj_extrinsics e;
    CK_OK(camproj_rotation_from_rvec(rng_rvec(rng, 3.0), &e.R));
    /* Translations small against depths of 1-20: float32 world coordinates then keep the
     * error well below the bound (docs/architecture.md, "Precision of the Vulkan backend"). */
    e.t = (camproj_vec3){rng_uniform(rng, -0.5, 0.5), rng_uniform(rng, -0.5, 0.5),
                         rng_uniform(rng, -0.5, 0.5)};
    double coeffs[14] = {0};
    unsigned count = 0;
    camproj_distortion_model model = CAMPROJ_DISTORTION_BROWN_CONRADY;
    switch (kind) {
    case CAM_BC4: count = 4; break;
    case CAM_BC5:
    case CAM_WEAK: count = 5; break;
    case CAM_BC5_FOLDING:
        count = 5;
        random_brown_conrady(rng, count, coeffs);
        coeffs[0] = -0.5; /* folds back near r = 0.8 */
        coeffs[1] = coeffs[4] = 0;
        break;
    case CAM_BC8: count = 8; break;
    case CAM_BC12: count = 12; break;
    case CAM_BC14_TILT: count = 14; break;
    case CAM_KB:
        count = 4;
        model = CAMPROJ_DISTORTION_KANNALA_BRANDT;
        random_kannala_brandt(rng, coeffs);
        break;
    default: break;
    }
    if (count && model == CAMPROJ_DISTORTION_BROWN_CONRADY && kind != CAM_BC5_FOLDING)
        random_brown_conrady(rng, count, coeffs);
    camproj_distortion d = camproj_distortion_none();
    if (count)
        CK_OK(camproj_distortion_init(model, coeffs, count, &d));
    camproj_camera cam;
    if (kind == CAM_AFFINE) {
        camproj_mat34 m = {{{rng_uniform(rng, 200, 400), rng_uniform(rng, -20, 20),
                             rng_uniform(rng, -30, 30), 2000},
                            {rng_uniform(rng, -20, 20), rng_uniform(rng, 200, 400),
                             rng_uniform(rng, -30, 30), 1500},
                            {0, 0, 0, 1}}};
        CK_OK(camproj_camera_init_affine(m, IMAGE_W, IMAGE_H, &cam));
    } else if (kind == CAM_ORTHO) {
        CK_OK(camproj_camera_init_orthographic(300, 310, 2000, 1500, &e, IMAGE_W, IMAGE_H, &cam));
    } else {
        CK_OK(camproj_camera_init_perspective(&k, &e, &d, IMAGE_W, IMAGE_H, &cam));
        if (kind == CAM_INVERTED)
            cam.image_plane = CAMPROJ_IMAGE_PLANE_INVERTED;
        if (kind == CAM_WEAK) {
            camproj_camera persp = cam;
            CK_OK(camproj_camera_init_weak_perspective(&persp, rng_uniform(rng, 3, 8), &cam));
        }
    }
    return cam;
}

static inline bool is_projective(const camproj_camera *cam)
{
    return cam->model != CAMPROJ_CAMERA_AFFINE;
}

/* ---- points that never sit on a decision boundary ----
 * float and double can disagree about a point within rounding distance of the image
 * border or of the lens domain's edge; such points are not generated, so that statuses
 * must match exactly for all the others (special inputs included). */

static inline bool near_boundary(const camproj_camera *cam, camproj_vec3 c)
{
    if (is_projective(cam) && c.z > 0) {
        double s = cam->model == CAMPROJ_CAMERA_WEAK_PERSPECTIVE ? cam->reference_depth : c.z;
        double r = hypot(c.x / s, c.y / s);
        double edge = test_valid_radius(&cam->distortion);
        if (isfinite(edge) && fabs(r - edge) < 1e-3 * edge)
            return true;
    }
    return false;
}

static inline camproj_vec3 generate_point(test_rng *rng, const camproj_camera *cam, size_t i)
{
    camproj_vec3 w;
    for (;;) {
        camproj_vec3 c;
        double z = rng_uniform(rng, 1, 20);
        if (is_projective(cam)) {
            double edge = test_valid_radius(&cam->distortion);
            double rmax = isfinite(edge) ? fmin(1.3 * edge, 1.6) : 1.2;
            double s = cam->model == CAMPROJ_CAMERA_WEAK_PERSPECTIVE ? cam->reference_depth : z;
            c = (camproj_vec3){rng_uniform(rng, -rmax, rmax) * s,
                               rng_uniform(rng, -rmax, rmax) * s * 0.8, z};
        } else {
            c = (camproj_vec3){rng_uniform(rng, -7, 7), rng_uniform(rng, -5, 5), z};
        }
        /* Behind the camera. (Exactly z = 0 cannot come out of a random pose: the round
         * trip through the world frame leaves ~1e-16 of either sign, a knife edge between
         * BEHIND and a huge projection; projection_special_points tests z = 0 exactly.) */
        if (i % 29 == 7)
            c.z = -rng_uniform(rng, 0.1, 5);
        if (near_boundary(cam, c))
            continue;
        CK_OK(camproj_camera_to_world(&cam->extrinsics, c, &w));
        camproj_vec2 px;
        camproj_point_status st;
        CK_OK(camproj_project_point(cam, w, &px, NULL, &st));
        if (st == CAMPROJ_POINT_OK || st == CAMPROJ_POINT_OUTSIDE_IMAGE) {
            double margin = 1e-2;
            if (fabs(px.x + 0.5) < margin || fabs(px.x - (IMAGE_W - 0.5)) < margin ||
                fabs(px.y + 0.5) < margin || fabs(px.y - (IMAGE_H - 0.5)) < margin)
                continue;
        }
        break;
    }
    switch (i % 29) {
    case 11: w.y = NAN; break;
    case 13: w.x = INFINITY; break;
    case 17: w.z = -INFINITY; break;
    default: break;
    }
    return w;
}

static inline double *generate_points(test_rng *rng, const camproj_camera *cam, size_t n)
{
    double *xyz = malloc(3 * sizeof(double) * (n ? n : 1));
    ck_assert_ptr_nonnull(xyz);
    for (size_t i = 0; i < n; i++) {
        camproj_vec3 w = generate_point(rng, cam, i);
        xyz[3 * i] = w.x;
        xyz[3 * i + 1] = w.y;
        xyz[3 * i + 2] = w.z;
    }
    return xyz;
}

/* ---- comparing GPU and CPU projections ---- */

typedef struct projection {
    double *uv;
    double *depth;
    unsigned char *status;
    camproj_point_counts counts;
} projection;

static inline projection project_with(camproj_context *ctx, const camproj_camera *cam,
                                      const camproj_input_view *in, size_t n)
{
    projection p;
    p.uv = malloc(2 * sizeof(double) * (n ? n : 1));
    p.depth = malloc(sizeof(double) * (n ? n : 1));
    p.status = malloc(n ? n : 1);
    camproj_projection_outputs out = {camproj_output_packed(p.uv, n, 2, CAMPROJ_SCALAR_FLOAT64),
                                      camproj_output_packed(p.depth, n, 1, CAMPROJ_SCALAR_FLOAT64),
                                      camproj_output_packed(p.status, n, 1, CAMPROJ_SCALAR_UINT8)};
    CK_OK(camproj_project_points(ctx, cam, in, &out, &p.counts));
    return p;
}

static inline void projection_free(projection *p)
{
    free(p->uv);
    free(p->depth);
    free(p->status);
}

/* `xyz` (may be NULL) are the world points, to scale depth errors by |X_w|. */
static inline void compare_projections(const char *what, const projection *gpu,
                                       const projection *cpu, const double *xyz, size_t n,
                                       double tol)
{
    char label[128];
    snprintf(label, sizeof label, "gpu vs cpu pixels: %s", what);
    err_stats px = err_begin(label);
    err_stats dz = err_begin("gpu vs cpu depth (relative)");
    for (size_t i = 0; i < n; i++) {
        ck_assert_msg(gpu->status[i] == cpu->status[i],
                      "%s: point %zu is %s on the GPU, %s on the CPU", what, i,
                      camproj_point_status_name(gpu->status[i]),
                      camproj_point_status_name(cpu->status[i]));
        if (cpu->status[i] == CAMPROJ_POINT_OK)
            err_add(&px, hypot(gpu->uv[2 * i] - cpu->uv[2 * i],
                               gpu->uv[2 * i + 1] - cpu->uv[2 * i + 1]));
        else if (cpu->status[i] != CAMPROJ_POINT_OUTSIDE_IMAGE)
            ck_assert_msg(isnan(gpu->uv[2 * i]) && isnan(gpu->uv[2 * i + 1]),
                          "%s: point %zu (%s) must have NaN pixels", what, i,
                          camproj_point_status_name(cpu->status[i]));
        if (isfinite(cpu->depth[i]))
            err_add(&dz, fabs(gpu->depth[i] - cpu->depth[i]) /
                             fmax(1.0, xyz ? sqrt(xyz[3 * i] * xyz[3 * i] +
                                                  xyz[3 * i + 1] * xyz[3 * i + 1] +
                                                  xyz[3 * i + 2] * xyz[3 * i + 2])
                                           : fabs(cpu->depth[i])));
        else
            ck_assert_msg(isnan(gpu->depth[i]), "%s: point %zu depth must be NaN", what, i);
    }
    for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++)
        ck_assert_msg(gpu->counts.counts[s] == cpu->counts.counts[s],
                      "%s: %zu points %s on the GPU, %zu on the CPU", what, gpu->counts.counts[s],
                      camproj_point_status_name((camproj_point_status)s), cpu->counts.counts[s]);
    if (px.n > 0)
        ERR_CHECK(px, tol);
    if (dz.n > 0)
        ERR_CHECK(dz, TOL_GPU_DEPTH_RELATIVE);
}

/* ---- backward errors of the inverse operations, judged by the CPU reference ---- */

/* Pixel distance between the CPU's projection of a world point and the pixel it came from. */
static inline double reprojection_px(const camproj_camera *cam, const double *w, const double *px)
{
    camproj_vec2 p;
    camproj_point_status st;
    CK_OK(camproj_project_point(cam, (camproj_vec3){w[0], w[1], w[2]}, &p, NULL, &st));
    return hypot(p.x - px[0], p.y - px[1]);
}

/* An ideal pixel of the camera `newk` after rotation `R` (may be NULL), taken to the
 * original camera's (distorted) pixels by the CPU reference. */
static inline camproj_vec2 ideal_to_pixel(const camproj_camera *cam, const camproj_mat3 *R,
                                          const camproj_intrinsics *newk, double u, double v)
{
    double ny = (v - newk->cy) / newk->fy;
    double nx = (u - newk->cx - newk->skew * ny) / newk->fx;
    double ray[3] = {nx, ny, 1};
    if (R) {
        /* The inverse of a rotation is its transpose. */
        double r[3];
        for (int i = 0; i < 3; i++)
            r[i] = R->m[0][i] * ray[0] + R->m[1][i] * ray[1] + R->m[2][i] * ray[2];
        memcpy(ray, r, sizeof r);
    }
    camproj_camera local = *cam;
    memset(&local.extrinsics, 0, sizeof local.extrinsics);
    local.extrinsics.R.m[0][0] = local.extrinsics.R.m[1][1] = local.extrinsics.R.m[2][2] = 1;
    double d = cam->model == CAMPROJ_CAMERA_WEAK_PERSPECTIVE ? cam->reference_depth : 1.0;
    camproj_vec3 w = {ray[0] / ray[2] * d, ray[1] / ray[2] * d, d};
    camproj_vec2 p;
    camproj_point_status st;
    CK_OK(camproj_project_point(&local, w, &p, NULL, &st));
    return p;
}

static inline double undistort_backward_px(const camproj_camera *cam, const camproj_mat3 *R,
                                           const camproj_intrinsics *newk, const double *out,
                                           const double *px)
{
    camproj_vec2 p = ideal_to_pixel(cam, R, newk, out[0], out[1]);
    return hypot(p.x - px[0], p.y - px[1]);
}

/* How far apart two answers of the inverse may be when both have a backward error of at
 * most TOL_GPU_INVERSE_BACKWARD_PX: that over the smallest singular value of the lens's
 * Jacobian (ideal pixel -> distorted pixel, central differences on the CPU reference),
 * plus the rounding of a float answer. Near a fold sigma_min -> 0 and any answer within
 * the residual is as right as another. */
static inline double forward_bound_px(const camproj_camera *cam, const camproj_mat3 *R,
                                      const camproj_intrinsics *newk, const double *out)
{
    const double h = 1e-2;
    camproj_vec2 a = ideal_to_pixel(cam, R, newk, out[0] + h, out[1]);
    camproj_vec2 b = ideal_to_pixel(cam, R, newk, out[0] - h, out[1]);
    camproj_vec2 c = ideal_to_pixel(cam, R, newk, out[0], out[1] + h);
    camproj_vec2 d = ideal_to_pixel(cam, R, newk, out[0], out[1] - h);
    double j00 = (a.x - b.x) / (2 * h), j10 = (a.y - b.y) / (2 * h);
    double j01 = (c.x - d.x) / (2 * h), j11 = (c.y - d.y) / (2 * h);
    /* sigma_min^2 = smallest eigenvalue of J^T J. */
    double p = j00 * j00 + j10 * j10, q = j00 * j01 + j10 * j11, r = j01 * j01 + j11 * j11;
    double lmin = 0.5 * (p + r) - sqrt(0.25 * (p - r) * (p - r) + q * q);
    double sigma = sqrt(fmax(lmin, 1e-12));
    return TOL_GPU_INVERSE_BACKWARD_PX / sigma + TOL_GPU_PROJECT_TILT_WIDE_PX;
}

/* The ideal pixel (intrinsics K, no lens) of a world point of a perspective or weak
 * perspective camera. */
static inline void ideal_pixel_of(const camproj_camera *cam, const double *w, double *out)
{
    camproj_vec3 c;
    CK_OK(camproj_world_to_camera(&cam->extrinsics, (camproj_vec3){w[0], w[1], w[2]}, &c));
    double s = cam->model == CAMPROJ_CAMERA_WEAK_PERSPECTIVE ? cam->reference_depth : c.z;
    double sign = cam->image_plane == CAMPROJ_IMAGE_PLANE_INVERTED ? -1 : 1;
    double x = sign * c.x / s, y = sign * c.y / s;
    out[0] = cam->intrinsics.fx * x + cam->intrinsics.skew * y + cam->intrinsics.cx;
    out[1] = cam->intrinsics.fy * y + cam->intrinsics.cy;
}

/* ---- the suites' main ---- */

/* Whether a Vulkan device exists, asked in a child process so that the test runner's own
 * process never loads a driver before Check forks (CONVENTIONS.md, section 4). */
static inline bool vulkan_available(char *name, size_t size)
{
    int fds[2];
    if (pipe(fds) != 0)
        return false;
    pid_t pid = fork();
    if (pid == 0) {
        close(fds[0]);
        camproj_context_options p = camproj_context_options_default();
        p.backend = CAMPROJ_BACKEND_VULKAN;
        camproj_context *ctx = NULL;
        camproj_status s = camproj_context_create(&p, &ctx);
        const char *msg =
            s == CAMPROJ_OK ? camproj_context_device_name(ctx) : camproj_last_error_message();
        ssize_t wrote = write(fds[1], msg, strlen(msg));
        (void)wrote;
        camproj_context_destroy(ctx);
        _exit(s == CAMPROJ_OK ? 0 : 1);
    }
    close(fds[1]);
    ssize_t got = read(fds[0], name, size - 1);
    name[got > 0 ? got : 0] = '\0';
    close(fds[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

/* Runs a Vulkan suite: exit 77 (skipped) when no Vulkan device exists at all, a failure
 * instead when CAMPROJ_TEST_REQUIRE_VULKAN is set (CI installs lavapipe). */
static inline int vk_run_suite(Suite *s)
{
    char device[512];
    if (!vulkan_available(device, sizeof device)) {
        if (require_validation()) {
            fprintf(stderr,
                    "test_vulkan: no Vulkan device, but CAMPROJ_TEST_REQUIRE_VULKAN is "
                    "set: %s\n",
                    device);
            srunner_free(srunner_create(s));
            return EXIT_FAILURE;
        }
        fprintf(stderr, "test_vulkan: skipped, no Vulkan device (%s)\n", device);
        srunner_free(srunner_create(s));
        return TEST_SKIP_EXIT;
    }
    fprintf(stderr, "test_vulkan: running on %s\n", device);
    return run_suite(s);
}

#endif
