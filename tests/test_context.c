/* Contexts, backends, logging, version and status strings. */
#include <signal.h>

#include "test_util.h"

typedef struct log_capture {
    int calls;
    camproj_log_level level;
    char last[1024];
} log_capture;

static void capture(void *user, camproj_log_level level, const char *message)
{
    log_capture *c = user;
    c->calls++;
    c->level = level;
    snprintf(c->last, sizeof c->last, "%s", message);
}

START_TEST(default_context_is_cpu)
{
    camproj_context *ctx = NULL;
    CK_OK(camproj_context_create(NULL, &ctx));
    ck_assert_ptr_nonnull(ctx);
    /* auto takes Vulkan only on a real GPU (never a CPU Vulkan device like lavapipe). */
    camproj_context_info info;
    CK_OK(camproj_context_get_info(ctx, &info));
    if (camproj_context_backend(ctx) == CAMPROJ_BACKEND_CPU) {
        ck_assert_int_eq(info.device_type, CAMPROJ_DEVICE_HOST);
        ck_assert(camproj_context_num_threads(ctx) >= 1);
        ck_assert(strstr(camproj_context_device_name(ctx), "cpu") != NULL);
        /* The SIMD level, and CAMPROJ_CPU_SIMD lowering it. */
        ck_assert_msg(info.cpu_simd && (strcmp(info.cpu_simd, "baseline") == 0 ||
                                        strcmp(info.cpu_simd, "sse4.2") == 0 ||
                                        strcmp(info.cpu_simd, "avx2") == 0 ||
                                        strcmp(info.cpu_simd, "avx512") == 0),
                      "cpu_simd: %s", info.cpu_simd ? info.cpu_simd : "(null)");
        const char *widest = info.cpu_simd;
        setenv("CAMPROJ_CPU_SIMD", "baseline", 1);
        CK_OK(camproj_context_get_info(ctx, &info));
        ck_assert_str_eq(info.cpu_simd, "baseline");
        /* sse4.2 where the CPU has it; never a level above the widest. */
        setenv("CAMPROJ_CPU_SIMD", "sse4.2", 1);
        CK_OK(camproj_context_get_info(ctx, &info));
        ck_assert_str_eq(info.cpu_simd, strcmp(widest, "baseline") == 0 ? "baseline" : "sse4.2");
        setenv("CAMPROJ_CPU_SIMD", "avx2", 1);
        CK_OK(camproj_context_get_info(ctx, &info));
        ck_assert(strcmp(widest, "avx512") != 0 || strcmp(info.cpu_simd, "avx2") == 0);
        unsetenv("CAMPROJ_CPU_SIMD");
    } else {
        ck_assert_ptr_null(info.cpu_simd);
        ck_assert_int_eq(camproj_context_backend(ctx), CAMPROJ_BACKEND_VULKAN);
        ck_assert(info.device_type != CAMPROJ_DEVICE_VULKAN_CPU);
        ck_assert(info.device_type != CAMPROJ_DEVICE_HOST);
    }
    CK_STATUS(camproj_context_get_info(ctx, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_context_get_info(NULL, &info), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_context_destroy(ctx);
    camproj_context_destroy(NULL);
}
END_TEST

#if !CAMPROJ_TEST_HAVE_VULKAN
/* The Vulkan backend itself is tested by test_vulkan; here only what a build without it
 * must do (registered in that build only). */
START_TEST(vulkan_request_without_backend)
{
    camproj_context_options p = camproj_context_options_default();
    p.backend = CAMPROJ_BACKEND_VULKAN;
    camproj_context *ctx = (camproj_context *)&p; /* must be reset to NULL */
    CK_STATUS(camproj_context_create(&p, &ctx), CAMPROJ_ERROR_UNSUPPORTED);
    ck_assert_ptr_null(ctx);
    ck_assert(strstr(camproj_last_error_message(), "Vulkan") != NULL);
    size_t count = 99;
    CK_STATUS(camproj_list_devices(NULL, 0, &count), CAMPROJ_ERROR_UNSUPPORTED);
    ck_assert_uint_eq(count, 0);
    /* AUTO still works, on the CPU. */
    p.backend = CAMPROJ_BACKEND_AUTO;
    CK_OK(camproj_context_create(&p, &ctx));
    ck_assert_int_eq(camproj_context_backend(ctx), CAMPROJ_BACKEND_CPU);
    camproj_context_destroy(ctx);
}
END_TEST
#endif

START_TEST(bad_params)
{
    camproj_context *ctx = (camproj_context *)1;
    camproj_context_options p = camproj_context_options_default();
    p.backend = (camproj_backend)9;
    CK_STATUS(camproj_context_create(&p, &ctx), CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_ptr_null(ctx);
    p = camproj_context_options_default();
    p.num_threads = 5000;
    CK_STATUS(camproj_context_create(&p, &ctx), CAMPROJ_ERROR_INVALID_ARGUMENT);
    p = camproj_context_options_default();
    p.log_level = (camproj_log_level)17;
    CK_STATUS(camproj_context_create(&p, &ctx), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_context_create(NULL, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_int_eq(camproj_context_backend(NULL), CAMPROJ_BACKEND_AUTO);
    ck_assert_str_eq(camproj_context_device_name(NULL), "");
}
END_TEST

/* A failing bulk call sends its detailed message to the log callback. */
START_TEST(errors_reach_the_log)
{
    log_capture cap = {0};
    camproj_context_options p = camproj_context_options_default();
    p.backend = CAMPROJ_BACKEND_CPU;
    p.log_callback = capture;
    p.log_user_data = &cap;
    p.log_level = CAMPROJ_LOG_DEBUG;
    camproj_context *ctx;
    CK_OK(camproj_context_create(&p, &ctx));
    int before = cap.calls;
    camproj_intrinsics k = {0, 500, 0, 1, 1};
    camproj_camera cam;
    memset(&cam, 0, sizeof cam);
    cam.intrinsics = k;
    cam.extrinsics = camproj_extrinsics_identity();
    double xyz[3] = {0, 0, 1}, uv[2];
    camproj_input_view in = camproj_input_packed(xyz, 1, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs out = {
        camproj_output_packed(uv, 1, 2, CAMPROJ_SCALAR_FLOAT64), {0}, {0}};
    CK_STATUS(camproj_project_points(ctx, &cam, &in, &out, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_int_eq(cap.calls, before + 1);
    ck_assert_int_eq(cap.level, CAMPROJ_LOG_ERROR);
    ck_assert(strstr(cap.last, "camproj_project_points") != NULL);
    ck_assert(strstr(cap.last, "fx") != NULL);
    ck_assert(strstr(camproj_last_error_message(), "focal") != NULL);
    camproj_context_destroy(ctx);
}
END_TEST

/* The message is that of the last call that failed: a call that succeeds, also one that
 * recovered from an internal failure (AUTO falling back to the CPU where the only Vulkan
 * device is a CPU one, or where there is no Vulkan at all), leaves it as it was. */
START_TEST(success_keeps_the_last_failure_message)
{
    camproj_context *ctx = NULL;
    CK_STATUS(camproj_context_create(NULL, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    char before[512];
    snprintf(before, sizeof before, "%s", camproj_last_error_message());
    ck_assert_str_eq(before, "out is NULL");
    CK_OK(camproj_context_create(NULL, &ctx));
    ck_assert_str_eq(camproj_last_error_message(), before);
    camproj_context_options p = camproj_context_options_default();
    p.backend = CAMPROJ_BACKEND_CPU;
    camproj_context *cpu = NULL;
    CK_OK(camproj_context_create(&p, &cpu));
    ck_assert_str_eq(camproj_last_error_message(), before);
    size_t count = 0;
    camproj_device_desc devices[4];
    if (camproj_list_devices(devices, 4, &count) == CAMPROJ_OK)
        ck_assert_str_eq(camproj_last_error_message(), before);
    camproj_context_destroy(cpu);
    camproj_context_destroy(ctx);
}
END_TEST

/* status.h's example message, word for word. */
START_TEST(documented_message)
{
    camproj_context *ctx = cpu_context(1);
    camproj_camera cam;
    camproj_intrinsics k = {500, 500, 0, 320, 240};
    CK_OK(camproj_camera_init_perspective(&k, NULL, NULL, 640, 480, &cam));
    double xyz[6] = {0, 0, 1, 0, 0, 2}, uv[4];
    camproj_input_view in = {xyz, 2, 8, CAMPROJ_SCALAR_FLOAT64};
    camproj_projection_outputs out = {
        camproj_output_packed(uv, 2, 2, CAMPROJ_SCALAR_FLOAT64), {0}, {0}};
    CK_STATUS(camproj_project_points(ctx, &cam, &in, &out, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_str_eq(camproj_last_error_message(),
                     "points.stride 8 is smaller than one element (24 bytes)");
    camproj_context_destroy(ctx);
}
END_TEST

/* A zero-initialised params struct is the default one, log level included: a callback
 * set on a zeroed struct receives warnings and errors. */
START_TEST(zeroed_params_are_the_defaults)
{
    camproj_context_options zero;
    memset(&zero, 0, sizeof zero);
    camproj_context_options d = camproj_context_options_default();
    ck_assert_int_eq(memcmp(&zero, &d, sizeof zero), 0);
    log_capture cap = {0};
    zero.backend = CAMPROJ_BACKEND_CPU;
    zero.log_callback = capture;
    zero.log_user_data = &cap;
    camproj_context *ctx;
    CK_OK(camproj_context_create(&zero, &ctx));
    camproj_camera cam;
    memset(&cam, 0, sizeof cam);
    double xyz[3] = {0, 0, 1}, uv[2];
    camproj_input_view in = camproj_input_packed(xyz, 1, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs out = {
        camproj_output_packed(uv, 1, 2, CAMPROJ_SCALAR_FLOAT64), {0}, {0}};
    int before = cap.calls;
    CK_STATUS(camproj_project_points(ctx, &cam, &in, &out, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_int_eq(cap.calls, before + 1);
    ck_assert_int_eq(cap.level, CAMPROJ_LOG_ERROR);
    camproj_context_destroy(ctx);
    /* NONE silences the callback. */
    zero.log_level = CAMPROJ_LOG_NONE;
    CK_OK(camproj_context_create(&zero, &ctx));
    before = cap.calls;
    CK_STATUS(camproj_project_points(ctx, &cam, &in, &out, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_int_eq(cap.calls, before);
    camproj_context_destroy(ctx);
}
END_TEST

/* The objects that refer to a context: one resident point, and an undistorter of a small
 * camera with `channels` channels (`expected`: its creation's status). */
static camproj_resident_points *one_resident_point(camproj_context *ctx)
{
    double xyz[3] = {0, 0, 1};
    camproj_input_view in = camproj_input_packed(xyz, 1, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_resident_points *points = NULL;
    CK_OK(camproj_resident_points_create(ctx, &in, &points));
    return points;
}

static camproj_undistorter *small_undistorter(camproj_context *ctx, unsigned channels,
                                              camproj_status expected)
{
    camproj_intrinsics k = {50, 50, 0, 16, 12};
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&k, NULL, NULL, 32, 24, &cam));
    camproj_undistorter *u = NULL;
    CK_STATUS(camproj_undistorter_create(ctx, &cam, CAMPROJ_PIXEL_U8, channels, NULL, &u),
              expected);
    return u;
}

/* Destroying a context under a live object that refers to it stops the process with a
 * message (context.h) instead of leaving a dangling pointer; the right order is fine. */
START_TEST(destroy_before_dependents_aborts)
{
    camproj_context *ctx = cpu_context(1);
    (void)one_resident_point(ctx);
    camproj_context_destroy(ctx); /* aborts */
    ck_abort_msg("camproj_context_destroy returned with resident points alive");
}
END_TEST

START_TEST(destroy_undistorter_first_aborts)
{
    camproj_context *ctx = cpu_context(1);
    (void)small_undistorter(ctx, 3, CAMPROJ_OK);
    camproj_context_destroy(ctx); /* aborts */
    ck_abort_msg("camproj_context_destroy returned with an undistorter alive");
}
END_TEST

START_TEST(dependents_then_context)
{
    camproj_context *ctx = cpu_context(1);
    camproj_resident_points *points = one_resident_point(ctx);
    camproj_undistorter *u = small_undistorter(ctx, 3, CAMPROJ_OK);
    /* A failed creation leaves nothing counted. */
    ck_assert_ptr_null(small_undistorter(ctx, 2, CAMPROJ_ERROR_INVALID_ARGUMENT));
    camproj_undistorter_destroy(u);
    camproj_resident_points_destroy(points);
    camproj_context_destroy(ctx);
}
END_TEST

START_TEST(version_and_strings)
{
    ck_assert_uint_eq(camproj_version(), CAMPROJ_VERSION_NUMBER);
    ck_assert_str_eq(camproj_version_string(), CAMPROJ_PROJECT_VERSION);
    char expect[32];
    snprintf(expect, sizeof expect, "%d.%d.%d", CAMPROJ_VERSION_MAJOR, CAMPROJ_VERSION_MINOR,
             CAMPROJ_VERSION_PATCH);
    ck_assert_str_eq(camproj_version_string(), expect);
    const camproj_status all[] = {CAMPROJ_OK,
                                  CAMPROJ_ERROR_INVALID_ARGUMENT,
                                  CAMPROJ_ERROR_SIZE_OVERFLOW,
                                  CAMPROJ_ERROR_BUFFER_OVERLAP,
                                  CAMPROJ_ERROR_SINGULAR,
                                  CAMPROJ_ERROR_AT_INFINITY,
                                  CAMPROJ_ERROR_UNSUPPORTED,
                                  CAMPROJ_ERROR_OUT_OF_MEMORY,
                                  CAMPROJ_ERROR_DEVICE,
                                  CAMPROJ_ERROR_DEVICE_LOST,
                                  CAMPROJ_ERROR_NO_DEVICE,
                                  CAMPROJ_ERROR_DEVICE_OUT_OF_MEMORY};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++) {
        ck_assert_ptr_nonnull(camproj_status_string(all[i]));
        ck_assert_str_ne(camproj_status_string(all[i]), "unknown status");
    }
    ck_assert_str_eq(camproj_status_string((camproj_status)12345), "unknown status");
    ck_assert_str_eq(camproj_point_status_name(CAMPROJ_POINT_OUTSIDE_IMAGE), "outside_image");
    ck_assert_str_eq(camproj_point_status_name(CAMPROJ_POINT_BEHIND_CAMERA), "behind_camera");
    ck_assert_str_eq(camproj_point_status_name(CAMPROJ_POINT_NOT_CONVERGED), "not_converged");
    ck_assert_str_eq(camproj_point_status_name(CAMPROJ_POINT_OCCLUDED), "occluded");
    ck_assert_str_eq(camproj_point_status_name(CAMPROJ_POINT_NO_DEPTH), "no_depth");
    ck_assert_int_eq(CAMPROJ_POINT_STATUS_COUNT, 8);
    ck_assert_str_eq(camproj_point_status_name((camproj_point_status)77), "unknown");
    ck_assert_str_eq(camproj_backend_name(CAMPROJ_BACKEND_VULKAN), "vulkan");
    ck_assert_str_eq(camproj_backend_name((camproj_backend)5), "unknown");
}
END_TEST

/* The device list: bad arguments, and on a machine with a driver (CI installs lavapipe)
 * plausible entries; without the Vulkan backend, UNSUPPORTED. */
START_TEST(device_list)
{
    size_t count = 99;
    camproj_device_desc one;
    CK_STATUS(camproj_list_devices(NULL, 1, &count), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_list_devices(&one, 1, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_device_desc devices[8];
    camproj_status s = camproj_list_devices(devices, 8, &count);
    if (!CAMPROJ_TEST_HAVE_VULKAN) {
        ck_assert_int_eq(s, CAMPROJ_ERROR_UNSUPPORTED);
        return;
    }
    const char *require = getenv("CAMPROJ_TEST_REQUIRE_VULKAN");
    if (s == CAMPROJ_ERROR_NO_DEVICE && !(require && strcmp(require, "0") != 0))
        TEST_SKIP("no Vulkan driver (%s)", camproj_last_error_message());
    CK_OK(s);
    ck_assert_uint_gt(count, 0);
    size_t usable = 0;
    for (size_t i = 0; i < count && i < 8; i++) {
        ck_assert_uint_gt(strlen(devices[i].name), 0);
        if (devices[i].usable) {
            usable++;
            ck_assert_uint_gt(devices[i].max_storage_buffer_range, 0);
            ck_assert_uint_gt(devices[i].max_workgroup_invocations, 0);
            ck_assert_uint_ge(devices[i].vulkan_api_version, (1u << 22) | (1u << 12));
        } else {
            ck_assert_uint_gt(strlen(devices[i].unusable_reason), 0);
        }
        fprintf(stderr, "  device %zu: %s, %s\n", i, devices[i].name,
                devices[i].usable ? "usable" : devices[i].unusable_reason);
    }
    ck_assert_uint_gt(usable, 0);
    /* A count-only query gives the same count. */
    size_t again = 0;
    CK_OK(camproj_list_devices(NULL, 0, &again));
    ck_assert_uint_eq(again, count);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("context");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, default_context_is_cpu);
#if !CAMPROJ_TEST_HAVE_VULKAN
    tcase_add_test(tc, vulkan_request_without_backend);
#endif
    tcase_add_test(tc, bad_params);
    tcase_add_test(tc, errors_reach_the_log);
    tcase_add_test(tc, success_keeps_the_last_failure_message);
    tcase_add_test(tc, documented_message);
    tcase_add_test(tc, zeroed_params_are_the_defaults);
    tcase_add_test_raise_signal(tc, destroy_before_dependents_aborts, SIGABRT);
    tcase_add_test_raise_signal(tc, destroy_undistorter_first_aborts, SIGABRT);
    tcase_add_test(tc, dependents_then_context);
    tcase_add_test(tc, version_and_strings);
    tcase_add_test(tc, device_list);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
