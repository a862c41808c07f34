/* Helpers shared by the Check suites: a deterministic RNG, random cameras and points,
 * error statistics, and the suite main. */
#ifndef CAMPROJ_TESTS_TEST_UTIL_H
#define CAMPROJ_TESTS_TEST_UTIL_H

#include <check.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "camproj/camproj.h"

/* Check's ck_assert_msg (which every ck_assert_* expands to) records each passing assertion
 * as the test's last location: a message written to Check's pipe, a system call per
 * assertion. The suites assert per point over millions of points, so that bookkeeping was
 * most of their time (perf: 55% of vulkan_bulk under ASan went to write() and the copies
 * behind it). Here a passing assertion costs its comparison; a failing one reports as
 * before. What is lost is the location of a crash (Check's "last checkpoint"), which the
 * sanitizers' stack traces give in full; mark_point() still records one where wanted.
 * Every use passes a message (ck_assert passes NULL), so no GNU comma pasting is needed. */
#undef ck_assert_msg
#define ck_assert_msg(expr, ...)                                                                  \
    ((expr) ? (void)0                                                                              \
            : _ck_assert_failed(__FILE__, __LINE__, "Assertion '" #expr "' failed", __VA_ARGS__))

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ---- random numbers: splitmix64, reproducible on every platform ---- */
/* How many of a suite's random cases a sanitizer build draws: one in this many. */
#if defined(CAMPROJ_TEST_SANITIZED) && CAMPROJ_TEST_SANITIZED
#define TEST_SANITIZED_SHARE 4
#else
#define TEST_SANITIZED_SHARE 1
#endif

/* A test that needs the library's test hooks (CAMPROJ_TEST_* variables, compiled in with
 * -DCAMPROJ_TEST_HOOKS=ON, as tools/run-tests.sh and CI build it): without them the paths
 * it compares are one path, so it is left out of the suite, and the suite says so. */
#ifdef CAMPROJ_TEST_HOOKS
#define TEST_ADD_HOOKED(tc, fn) tcase_add_test(tc, fn)
#define TEST_ADD_HOOKED_LOOP(tc, fn, start, end) tcase_add_loop_test(tc, fn, start, end)
#else
#define TEST_ADD_HOOKED(tc, fn)                                                                    \
    fprintf(stderr, "%s: left out, the library has no test hooks (CAMPROJ_TEST_HOOKS)\n", #fn)
#define TEST_ADD_HOOKED_LOOP(tc, fn, start, end) TEST_ADD_HOOKED(tc, fn)
#endif

typedef struct test_rng {
    uint64_t state;
} test_rng;

static inline uint64_t rng_next(test_rng *r)
{
    uint64_t z = (r->state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static inline double rng_uniform(test_rng *r, double lo, double hi)
{
    return lo + (hi - lo) * ((double)(rng_next(r) >> 11) * (1.0 / 9007199254740992.0));
}

static inline camproj_vec3 rng_rvec(test_rng *r, double max_angle)
{
    camproj_vec3 a = {rng_uniform(r, -1, 1), rng_uniform(r, -1, 1), rng_uniform(r, -1, 1)};
    double n = sqrt(a.x * a.x + a.y * a.y + a.z * a.z);
    double angle = rng_uniform(r, 0, max_angle);
    camproj_vec3 v = {a.x / n * angle, a.y / n * angle, a.z / n * angle};
    return v;
}

/* ---- error statistics: log max and mean, then assert the bound ---- */
typedef struct err_stats {
    const char *what;
    double max;
    double sum;
    size_t n;
    size_t nan; /* a NaN error is a failure, never a value to skip */
} err_stats;

static inline err_stats err_begin(const char *what)
{
    err_stats e = {what, 0.0, 0.0, 0, 0};
    return e;
}

static inline void err_add(err_stats *e, double err)
{
    if (isnan(err))
        e->nan++;
    else if (err > e->max)
        e->max = err;
    e->sum += err;
    e->n++;
}

#define ERR_CHECK(e, tol)                                                                          \
    do {                                                                                           \
        fprintf(stderr, "  %-58s n=%-8zu max=%.3e mean=%.3e (bound %.1e)\n", (e).what, (e).n,      \
                (e).max, (e).n ? (e).sum / (double)(e).n : 0.0, (double)(tol));                    \
        ck_assert_msg((e).n > 0, "%s: nothing was compared", (e).what);                            \
        ck_assert_msg((e).nan == 0, "%s: %zu errors were NaN", (e).what, (e).nan);                 \
        ck_assert_msg((e).max <= (tol), "%s: max error %.3e exceeds %.1e", (e).what, (e).max,      \
                      (double)(tol));                                                              \
    } while (0)

#define CK_OK(expr)                                                                                \
    do {                                                                                           \
        camproj_status ck_ok_s_ = (expr);                                                          \
        ck_assert_msg(ck_ok_s_ == CAMPROJ_OK, "%s returned %s: %s", #expr,                         \
                      camproj_status_string(ck_ok_s_), camproj_last_error_message());              \
    } while (0)

#define CK_STATUS(expr, expected)                                                                  \
    do {                                                                                           \
        camproj_status ck_s_ = (expr);                                                             \
        ck_assert_msg(ck_s_ == (expected), "%s returned %s, expected %s", #expr,                   \
                      camproj_status_string(ck_s_), camproj_status_string(expected));              \
        ck_assert_msg(ck_s_ == CAMPROJ_OK || camproj_last_error_message()[0] != '\0',              \
                      "%s failed without a message", #expr);                                       \
    } while (0)

/* ---- lenses ---- */
static inline double test_valid_radius(const camproj_distortion *d)
{
    double r = NAN;
    ck_assert_int_eq(camproj_distortion_valid_domain(d, &r, NULL), CAMPROJ_OK);
    return r;
}

static inline double test_valid_distorted_radius(const camproj_distortion *d)
{
    double r = NAN;
    ck_assert_int_eq(camproj_distortion_valid_domain(d, NULL, &r), CAMPROJ_OK);
    return r;
}

/* ---- cameras ---- */
static inline camproj_intrinsics random_intrinsics(test_rng *r, double skew_max)
{
    double fx = rng_uniform(r, 400, 2000);
    camproj_intrinsics k = {fx, fx * rng_uniform(r, 0.95, 1.05),
                            rng_uniform(r, -skew_max, skew_max), rng_uniform(r, 600, 680),
                            rng_uniform(r, 440, 520)};
    return k;
}

static inline camproj_extrinsics random_extrinsics(test_rng *r)
{
    camproj_extrinsics e;
    camproj_vec3 rv = rng_rvec(r, 3.0);
    ck_assert_int_eq(camproj_rotation_from_rvec(rv, &e.R), CAMPROJ_OK);
    e.t.x = rng_uniform(r, -1, 1);
    e.t.y = rng_uniform(r, -1, 1);
    e.t.z = rng_uniform(r, -1, 1);
    return e;
}

/* Realistic Brown-Conrady coefficients in OpenCV order, `count` of them. */
static inline void random_brown_conrady(test_rng *r, unsigned count, double *k)
{
    double all[14] = {
        rng_uniform(r, -0.3, 0.1),   rng_uniform(r, -0.1, 0.1),   rng_uniform(r, -2e-3, 2e-3),
        rng_uniform(r, -2e-3, 2e-3), rng_uniform(r, -0.05, 0.05), rng_uniform(r, -0.1, 0.1),
        rng_uniform(r, -0.05, 0.05), rng_uniform(r, -0.02, 0.02), rng_uniform(r, -2e-3, 2e-3),
        rng_uniform(r, -1e-3, 1e-3), rng_uniform(r, -2e-3, 2e-3), rng_uniform(r, -1e-3, 1e-3),
        rng_uniform(r, -0.02, 0.02), rng_uniform(r, -0.02, 0.02)};
    memcpy(k, all, sizeof(double) * count);
}

static inline void random_kannala_brandt(test_rng *r, double *k)
{
    k[0] = rng_uniform(r, -0.05, 0.05);
    k[1] = rng_uniform(r, -0.02, 0.02);
    k[2] = rng_uniform(r, -0.01, 0.01);
    k[3] = rng_uniform(r, -0.005, 0.005);
}

/* A world point whose camera-frame direction is within `half_fov_tan` of the axis (in
 * normalised units) at a depth in [zmin, zmax]. */
static inline camproj_vec3 random_point_in_view(test_rng *r, const camproj_extrinsics *e,
                                                double half_fov_tan, double zmin, double zmax)
{
    double z = rng_uniform(r, zmin, zmax);
    camproj_vec3 c = {rng_uniform(r, -half_fov_tan, half_fov_tan) * z,
                      rng_uniform(r, -half_fov_tan, half_fov_tan) * z, z};
    camproj_vec3 w;
    ck_assert_int_eq(camproj_camera_to_world(e, c, &w), CAMPROJ_OK);
    return w;
}

static inline void mat3_to_array(const camproj_mat3 *m, double *a)
{
    memcpy(a, &m->m[0][0], sizeof(double) * 9);
}

static inline void intrinsics_to_array(const camproj_intrinsics *k, double *a)
{
    double m[9] = {k->fx, k->skew, k->cx, 0, k->fy, k->cy, 0, 0, 1};
    memcpy(a, m, sizeof m);
}

static inline camproj_context *cpu_context(unsigned threads)
{
    camproj_context_options p = camproj_context_options_default();
    p.backend = CAMPROJ_BACKEND_CPU;
    p.num_threads = threads;
    camproj_context *ctx = NULL;
    ck_assert_int_eq(camproj_context_create(&p, &ctx), CAMPROJ_OK);
    return ctx;
}

/* The special inputs every backend must classify alike: a lens folding at r = 0.816, and
 * points on the camera plane, behind it, NaN, Inf, beyond the fold, outside the image. */
enum { SPECIAL_POINTS = 8 };
static const double special_points[SPECIAL_POINTS][3] = {
    {0, 0, 1},         {0, 0, 0},   {0, 0, -1},  {NAN, 0, 1},
    {0, -INFINITY, 1}, {1.2, 0, 1}, {0, 0.7, 1}, {0.3, 0.3, 1}};
static const unsigned char special_expect[SPECIAL_POINTS] = {CAMPROJ_POINT_OK,
                                                             CAMPROJ_POINT_BEHIND_CAMERA,
                                                             CAMPROJ_POINT_BEHIND_CAMERA,
                                                             CAMPROJ_POINT_NONFINITE,
                                                             CAMPROJ_POINT_NONFINITE,
                                                             CAMPROJ_POINT_OUT_OF_DOMAIN,
                                                             CAMPROJ_POINT_OUTSIDE_IMAGE,
                                                             CAMPROJ_POINT_OK};

static inline camproj_camera special_camera(void)
{
    camproj_intrinsics k = {500, 500, 0, 320, 240};
    double dist[5] = {-0.5, 0, 0, 0, 0};
    camproj_distortion d;
    ck_assert_int_eq(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, dist, 5, &d),
                     CAMPROJ_OK);
    camproj_camera cam;
    ck_assert_int_eq(camproj_camera_init_perspective(&k, NULL, &d, 640, 480, &cam), CAMPROJ_OK);
    return cam;
}

/* ---- skips ----
 * A check that cannot run here is reported as skipped, never as a pass. Check has no skip
 * of its own, and each test runs in a forked child, so a skip is a line appended to a
 * file that run_suite() creates and names in CAMPROJ_TEST_SKIP_FILE. When nothing failed
 * and something was skipped, the suite exits with TEST_SKIP_EXIT (CTest's
 * SKIP_RETURN_CODE for every suite), so CTest shows it as skipped, and tools/run-tests.sh
 * fails on a skip it did not expect.
 * - test_note_skip(why): a part of this test could not run (the test goes on);
 * - TEST_SKIP(why): the whole test cannot run (returns from it). */
#define TEST_SKIP_EXIT 77

__attribute__((format(printf, 2, 3))) static inline void test_note_skip_(const char *test,
                                                                         const char *fmt, ...)
{
    char why[512];
    va_list args;
    va_start(args, fmt);
    vsnprintf(why, sizeof why, fmt, args);
    va_end(args);
    /* START_TEST(name) defines name_fn: report the test's own name. */
    size_t len = strlen(test);
    int name_len = (int)(len > 3 && strcmp(test + len - 3, "_fn") == 0 ? len - 3 : len);
    fprintf(stderr, "  SKIPPED %.*s: %s\n", name_len, test, why);
    const char *path = getenv("CAMPROJ_TEST_SKIP_FILE");
    FILE *f = path ? fopen(path, "a") : NULL;
    ck_assert_msg(f != NULL, "cannot record the skip of %s (CAMPROJ_TEST_SKIP_FILE)", test);
    fprintf(f, "%.*s: %s\n", name_len, test, why);
    fclose(f);
}
#define test_note_skip(...) test_note_skip_(__func__, __VA_ARGS__)
#define TEST_SKIP(...)                                                                             \
    do {                                                                                           \
        test_note_skip_(__func__, __VA_ARGS__);                                                    \
        return;                                                                                    \
    } while (0)

/* A sample file of opencv-doc is missing: a failure where the samples are required
 * (CAMPROJ_TEST_REQUIRE_SAMPLES set to anything but 0, as CI does), else a skip. */
#define TEST_SAMPLE_MISSING(...)                                                                   \
    do {                                                                                           \
        const char *require_ = getenv("CAMPROJ_TEST_REQUIRE_SAMPLES");                             \
        ck_assert_msg(!(require_ && strcmp(require_, "0") != 0), __VA_ARGS__);                     \
        TEST_SKIP(__VA_ARGS__);                                                                    \
    } while (0)

static inline int run_suite(Suite *s)
{
    char skip_file[] = "/tmp/camproj_test_skips_XXXXXX";
    int fd = mkstemp(skip_file);
    if (fd < 0) {
        perror("mkstemp");
        return EXIT_FAILURE;
    }
    close(fd);
    setenv("CAMPROJ_TEST_SKIP_FILE", skip_file, 1);
    SRunner *sr = srunner_create(s);
    srunner_run_all(sr, CK_NORMAL);
    int failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    int skipped = 0;
    FILE *f = fopen(skip_file, "r");
    char line[600];
    while (f && fgets(line, sizeof line, f)) {
        if (skipped++ == 0)
            fprintf(stderr, "skipped (not passed):\n");
        fprintf(stderr, "  %s", line);
    }
    if (f)
        fclose(f);
    unlink(skip_file);
    if (failed)
        return EXIT_FAILURE;
    return skipped ? TEST_SKIP_EXIT : EXIT_SUCCESS;
}

#endif
