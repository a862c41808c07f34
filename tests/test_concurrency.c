/* Concurrency: what the headers promise about threads, exercised from several threads at
 * once on each backend this build has: bulk calls sharing one context (each also running
 * its own OpenMP team on the CPU), one undistorter shared by several threads, per-thread
 * error messages, the per-thread lens-domain cache, contexts created and destroyed
 * concurrently, and a new context's first calls racing its kernel warm-up. Every result is compared
 * with the same call made alone, bit for bit. tools/run-tests.sh runs this suite under
 * ThreadSanitizer too (with OpenMP's Archer), where any data race in camproj fails it. */
#include <pthread.h>
#include <stdbool.h>

#include "test_util.h"

enum { THREADS = 4, ROUNDS = 6, POINTS = 3000, IMG_W = 96, IMG_H = 72 };

static camproj_camera lens_camera(void)
{
    camproj_intrinsics k = {80, 82, 0.5, 47.5, 35.5};
    double c[8] = {-0.2, 0.05, 1e-3, -1e-3, 0.01, 0.02, 0.005, 0.001};
    camproj_distortion d;
    ck_assert_int_eq(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, c, 8, &d),
                     CAMPROJ_OK);
    camproj_extrinsics e;
    CK_OK(camproj_rotation_from_rvec((camproj_vec3){0.1, -0.2, 0.05}, &e.R));
    e.t = (camproj_vec3){0.1, 0.0, -0.2};
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&k, &e, &d, IMG_W, IMG_H, &cam));
    return cam;
}

/* ---- contexts of each backend ---- */

static camproj_context *backend_context(int backend)
{
    if (backend == 0)
        return cpu_context(2);
    camproj_context_options p = camproj_context_options_default();
    p.backend = CAMPROJ_BACKEND_VULKAN;
    camproj_context *ctx = NULL;
    camproj_status s = camproj_context_create(&p, &ctx);
    if (s != CAMPROJ_OK) {
        const char *require = getenv("CAMPROJ_TEST_REQUIRE_VULKAN");
        ck_assert_msg(!(require && strcmp(require, "0") != 0), "no Vulkan device: %s",
                      camproj_last_error_message());
        test_note_skip("no Vulkan device (%s): the Vulkan half of this test did not run",
                       camproj_last_error_message());
        return NULL;
    }
    return ctx;
}

#if CAMPROJ_TEST_HAVE_VULKAN
#define BACKENDS 2
#else
#define BACKENDS 1
#endif

/* ---- bulk calls sharing one context ---- */

typedef struct bulk_results {
    double uv[POINTS][2], depth[POINTS], back[POINTS][3], ideal[POINTS][2];
    unsigned char st[3][POINTS];
    float map[IMG_H][IMG_W][2];
    unsigned char image[IMG_H][IMG_W];
} bulk_results;

typedef struct bulk_work {
    camproj_context *ctx;
    const camproj_camera *cam;
    const double (*points)[3];
    const unsigned char (*src)[IMG_W];
    bulk_results *out;
    camproj_status rc;
} bulk_work;

static camproj_status run_bulk(camproj_context *ctx, const camproj_camera *cam,
                               const double (*points)[3], const unsigned char (*src)[IMG_W],
                               bulk_results *r)
{
    camproj_input_view in = camproj_input_packed(points, POINTS, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs po = {
        camproj_output_packed(r->uv, POINTS, 2, CAMPROJ_SCALAR_FLOAT64),
        camproj_output_packed(r->depth, POINTS, 1, CAMPROJ_SCALAR_FLOAT64),
        camproj_output_packed(r->st[0], POINTS, 1, CAMPROJ_SCALAR_UINT8)};
    camproj_status s = camproj_project_points(ctx, cam, &in, &po, NULL);
    camproj_input_view px = camproj_input_packed(r->uv, POINTS, 2, CAMPROJ_SCALAR_FLOAT64);
    camproj_input_view z = camproj_input_packed(r->depth, POINTS, 1, CAMPROJ_SCALAR_FLOAT64);
    camproj_unprojection_outputs uo = {
        camproj_output_packed(r->back, POINTS, 3, CAMPROJ_SCALAR_FLOAT64),
        camproj_output_packed(r->st[1], POINTS, 1, CAMPROJ_SCALAR_UINT8)};
    if (s == CAMPROJ_OK)
        s = camproj_unproject_pixels(ctx, cam, &px, &z, NULL, &uo, NULL);
    camproj_undistort_options opt = {NULL, NULL, &cam->intrinsics};
    camproj_undistort_outputs dout = {
        camproj_output_packed(r->ideal, POINTS, 2, CAMPROJ_SCALAR_FLOAT64),
        camproj_output_packed(r->st[2], POINTS, 1, CAMPROJ_SCALAR_UINT8)};
    if (s == CAMPROJ_OK)
        s = camproj_undistort_pixels(ctx, cam, &px, &opt, &dout, NULL);
    camproj_map_outputs mo = {
        {r->map, IMG_W, IMG_H, sizeof r->map[0], 2, CAMPROJ_PIXEL_F32}, {0}, {0}, {0}};
    if (s == CAMPROJ_OK)
        s = camproj_undistort_map(ctx, cam, NULL, &mo, NULL);
    camproj_image_view sv = {(void *)src, IMG_W, IMG_H, IMG_W, 1, CAMPROJ_PIXEL_U8};
    camproj_image_view dv = {r->image, IMG_W, IMG_H, IMG_W, 1, CAMPROJ_PIXEL_U8};
    camproj_map_view mv = {mo.xy, {0}, {0}};
    if (s == CAMPROJ_OK)
        s = camproj_remap(ctx, &sv, &mv, &dv, NULL);
    return s;
}

static void *bulk_thread(void *arg)
{
    bulk_work *w = arg;
    for (int round = 0; round < ROUNDS && w->rc == CAMPROJ_OK; round++)
        w->rc = run_bulk(w->ctx, w->cam, w->points, w->src, w->out);
    return NULL;
}

static void fill_inputs(double (*points)[3], unsigned char (*src)[IMG_W], uint64_t seed)
{
    test_rng rng = {seed};
    for (int i = 0; i < POINTS; i++) {
        points[i][0] = rng_uniform(&rng, -1.5, 1.5);
        points[i][1] = rng_uniform(&rng, -1.0, 1.0);
        points[i][2] = rng_uniform(&rng, -0.5, 4.0);
    }
    for (int y = 0; y < IMG_H; y++)
        for (int x = 0; x < IMG_W; x++)
            src[y][x] = (unsigned char)(rng_next(&rng) & 0xff);
}

/* THREADS threads run run_bulk on ctx at once, each with its own inputs, and each thread's
 * results must be `alone`'s, the same calls made by one thread. */
static void run_threads_against(camproj_context *ctx, const camproj_camera *cam,
                                double (*points)[POINTS][3], unsigned char (*src)[IMG_H][IMG_W],
                                const bulk_results *alone, bulk_results *together)
{
    pthread_t th[THREADS];
    bulk_work w[THREADS];
    for (int t = 0; t < THREADS; t++) {
        w[t] = (bulk_work){ctx,
                           cam,
                           (const double(*)[3])points[t],
                           (const unsigned char(*)[IMG_W])src[t],
                           &together[t],
                           CAMPROJ_OK};
        ck_assert_int_eq(pthread_create(&th[t], NULL, bulk_thread, &w[t]), 0);
    }
    for (int t = 0; t < THREADS; t++)
        ck_assert_int_eq(pthread_join(th[t], NULL), 0);
    for (int t = 0; t < THREADS; t++) {
        CK_OK(w[t].rc);
        ck_assert_msg(memcmp(&alone[t], &together[t], sizeof alone[t]) == 0,
                      "thread %d: results differ from the same calls made alone", t);
    }
}

/* THREADS threads share one context, each with its own data, each round comparing with
 * the same calls made alone (results are deterministic: bit-identical). */
START_TEST(bulk_calls_share_a_context)
{
    camproj_context *ctx = backend_context(_i);
    if (!ctx)
        return;
    camproj_camera cam = lens_camera();
    static double points[THREADS][POINTS][3];
    static unsigned char src[THREADS][IMG_H][IMG_W];
    static bulk_results alone[THREADS], together[THREADS];
    for (int t = 0; t < THREADS; t++) {
        fill_inputs(points[t], src[t], 100 + (uint64_t)t);
        CK_OK(run_bulk(ctx, &cam, (const double(*)[3])points[t],
                       (const unsigned char(*)[IMG_W])src[t], &alone[t]));
    }
    run_threads_against(ctx, &cam, points, src, alone, together);
    camproj_context_destroy(ctx);
}
END_TEST

#if CAMPROJ_TEST_HAVE_VULKAN
/* A fresh Vulkan context's first calls race its kernel warm-up thread and each other for
 * the same kernels (a thread waits for a kernel another is compiling), and a context
 * destroyed at once stops its warm-up: every result as made alone, nothing leaked or
 * raced (ThreadSanitizer), with the warm-up on its thread and with
 * vulkan_compile_on_create. */
START_TEST(first_calls_race_the_kernel_warm_up)
{
    camproj_context *ref = backend_context(1);
    if (!ref)
        return;
    camproj_camera cam = lens_camera();
    static double points[THREADS][POINTS][3];
    static unsigned char src[THREADS][IMG_H][IMG_W];
    static bulk_results alone[THREADS], together[THREADS];
    for (int t = 0; t < THREADS; t++) {
        fill_inputs(points[t], src[t], 200 + (uint64_t)t);
        CK_OK(run_bulk(ref, &cam, (const double(*)[3])points[t],
                       (const unsigned char(*)[IMG_W])src[t], &alone[t]));
    }
    camproj_context_destroy(ref);
    camproj_context_options p = camproj_context_options_default();
    p.backend = CAMPROJ_BACKEND_VULKAN;
    p.vulkan_compile_on_create = _i;
    for (int n = 0; n < 3; n++) {
        camproj_context *unused = NULL;
        CK_OK(camproj_context_create(&p, &unused));
        camproj_context_destroy(unused);
    }
    camproj_context *ctx = NULL;
    CK_OK(camproj_context_create(&p, &ctx));
    memset(together, 0, sizeof together);
    run_threads_against(ctx, &cam, points, src, alone, together);
    camproj_context_destroy(ctx);
}
END_TEST
#endif

/* ---- one undistorter, several threads ---- */

typedef struct frame_work {
    const camproj_undistorter *u;
    const unsigned char (*src)[IMG_W];
    unsigned char (*dst)[IMG_W];
    camproj_status rc;
} frame_work;

static void *frame_thread(void *arg)
{
    frame_work *w = arg;
    camproj_image_view sv = {(void *)w->src, IMG_W, IMG_H, IMG_W, 1, CAMPROJ_PIXEL_U8};
    camproj_image_view dv = {w->dst, IMG_W, IMG_H, IMG_W, 1, CAMPROJ_PIXEL_U8};
    for (int round = 0; round < ROUNDS && w->rc == CAMPROJ_OK; round++)
        w->rc = camproj_undistorter_run(w->u, &sv, &dv);
    return NULL;
}

START_TEST(undistorter_shared_by_threads)
{
    camproj_context *ctx = backend_context(_i / 2);
    if (!ctx)
        return;
    camproj_camera cam = lens_camera();
    camproj_undistorter_options p = camproj_undistorter_options_default();
    p.mode = _i % 2 ? CAMPROJ_UNDISTORTER_FUSED : CAMPROJ_UNDISTORTER_MAP;
    camproj_undistorter *u = NULL;
    CK_OK(camproj_undistorter_create(ctx, &cam, CAMPROJ_PIXEL_U8, 1, &p, &u));
    static double unused[POINTS][3];
    static unsigned char src[THREADS][IMG_H][IMG_W], alone[THREADS][IMG_H][IMG_W],
        together[THREADS][IMG_H][IMG_W];
    for (int t = 0; t < THREADS; t++) {
        fill_inputs(unused, src[t], 200 + (uint64_t)t);
        camproj_image_view sv = {src[t], IMG_W, IMG_H, IMG_W, 1, CAMPROJ_PIXEL_U8};
        camproj_image_view dv = {alone[t], IMG_W, IMG_H, IMG_W, 1, CAMPROJ_PIXEL_U8};
        CK_OK(camproj_undistorter_run(u, &sv, &dv));
    }
    pthread_t th[THREADS];
    frame_work w[THREADS];
    for (int t = 0; t < THREADS; t++) {
        w[t] = (frame_work){u, (const unsigned char(*)[IMG_W])src[t], together[t], CAMPROJ_OK};
        ck_assert_int_eq(pthread_create(&th[t], NULL, frame_thread, &w[t]), 0);
    }
    for (int t = 0; t < THREADS; t++)
        ck_assert_int_eq(pthread_join(th[t], NULL), 0);
    for (int t = 0; t < THREADS; t++) {
        CK_OK(w[t].rc);
        ck_assert_msg(memcmp(alone[t], together[t], sizeof alone[t]) == 0,
                      "thread %d: frame differs from the one undistorted alone", t);
    }
    camproj_undistorter_destroy(u);
    camproj_context_destroy(ctx);
}
END_TEST

/* ---- per-thread state: error messages and the lens-domain cache ---- */

typedef struct state_work {
    int id;
    bool ok;
} state_work;

static void *state_thread(void *arg)
{
    state_work *w = arg;
    w->ok = true;
    /* Each thread its own lens, so that the per-thread domain cache sees different sets of
     * coefficients from every thread; and its own failing call, whose message it must read
     * back unchanged however the others interleave. */
    double c[5] = {-0.3 + 0.01 * w->id, 0.05, 0, 0, 0};
    camproj_distortion d;
    if (camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, c, 5, &d) != CAMPROJ_OK)
        w->ok = false;
    double first_radius = 0;
    for (int round = 0; round < 200 && w->ok; round++) {
        camproj_vec2 out;
        camproj_point_status st;
        w->ok = camproj_distort_normalized(&d, (camproj_vec2){0.3, 0.1 * w->id}, &out, &st) ==
                CAMPROJ_OK;
        double radius = 0;
        w->ok = w->ok && camproj_distortion_valid_domain(&d, &radius, NULL) == CAMPROJ_OK;
        if (round == 0)
            first_radius = radius;
        w->ok = w->ok && radius == first_radius;
        camproj_intrinsics k;
        /* fx = -id - 1 is invalid: the message names this thread's value. */
        w->ok = w->ok && camproj_intrinsics_from_pixels(-1.0 - w->id, 1, 0, 0, 0, &k) ==
                             CAMPROJ_ERROR_INVALID_ARGUMENT;
        char expect[32];
        snprintf(expect, sizeof expect, "%d", -1 - w->id);
        w->ok = w->ok && strstr(camproj_last_error_message(), expect) != NULL;
    }
    return NULL;
}

START_TEST(per_thread_state)
{
    pthread_t th[THREADS];
    state_work w[THREADS];
    for (int t = 0; t < THREADS; t++) {
        w[t] = (state_work){t, false};
        ck_assert_int_eq(pthread_create(&th[t], NULL, state_thread, &w[t]), 0);
    }
    for (int t = 0; t < THREADS; t++) {
        ck_assert_int_eq(pthread_join(th[t], NULL), 0);
        ck_assert_msg(w[t].ok, "thread %d saw another thread's state", t);
    }
}
END_TEST

/* ---- contexts created and destroyed concurrently ---- */

static void *lifecycle_thread(void *arg)
{
    int *backend = arg;
    for (int round = 0; round < 3; round++) {
        camproj_context_options p = camproj_context_options_default();
        p.backend = *backend ? CAMPROJ_BACKEND_VULKAN : CAMPROJ_BACKEND_CPU;
        camproj_context *ctx = NULL;
        if (camproj_context_create(&p, &ctx) != CAMPROJ_OK)
            return (void *)1;
        camproj_camera cam = lens_camera();
        double w[3] = {0.1, 0.2, 2}, uv[2];
        camproj_input_view in = camproj_input_packed(w, 1, 3, CAMPROJ_SCALAR_FLOAT64);
        camproj_projection_outputs o = {
            camproj_output_packed(uv, 1, 2, CAMPROJ_SCALAR_FLOAT64), {0}, {0}};
        camproj_status s = camproj_project_points(ctx, &cam, &in, &o, NULL);
        camproj_context_destroy(ctx);
        if (s != CAMPROJ_OK)
            return (void *)1;
    }
    return NULL;
}

START_TEST(contexts_created_concurrently)
{
    camproj_context *probe = backend_context(_i);
    if (!probe)
        return;
    camproj_context_destroy(probe);
    int backend = _i;
    pthread_t th[THREADS];
    for (int t = 0; t < THREADS; t++)
        ck_assert_int_eq(pthread_create(&th[t], NULL, lifecycle_thread, &backend), 0);
    for (int t = 0; t < THREADS; t++) {
        void *failed = NULL;
        ck_assert_int_eq(pthread_join(th[t], &failed), 0);
        ck_assert_msg(failed == NULL, "thread %d: %s", t, camproj_last_error_message());
    }
}
END_TEST

int main(void)
{
    Suite *s = suite_create("concurrency");
    TCase *tc = tcase_create("concurrency");
    tcase_add_loop_test(tc, bulk_calls_share_a_context, 0, BACKENDS);
    tcase_add_loop_test(tc, undistorter_shared_by_threads, 0, 2 * BACKENDS);
    tcase_add_test(tc, per_thread_state);
    tcase_add_loop_test(tc, contexts_created_concurrently, 0, BACKENDS);
#if CAMPROJ_TEST_HAVE_VULKAN
    tcase_add_loop_test(tc, first_calls_race_the_kernel_warm_up, 0, 2);
#endif
    tcase_set_timeout(tc, 600);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
