/* Contexts, backends, logging, version and status strings. */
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
    } else {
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

/* The Vulkan backend itself is tested by test_vulkan; here only what a build without it
 * must do. */
START_TEST(vulkan_request_without_backend)
{
#if CAMPROJ_TEST_HAVE_VULKAN
    return;
#else
    camproj_context_params p = camproj_context_params_default();
    p.backend = CAMPROJ_BACKEND_VULKAN;
    camproj_context *ctx = (camproj_context *)&p; /* must be reset to NULL */
    CK_STATUS(camproj_context_create(&p, &ctx), CAMPROJ_ERROR_UNSUPPORTED);
    ck_assert_ptr_null(ctx);
    ck_assert(strstr(camproj_last_error_message(), "Vulkan") != NULL);
#endif
}
END_TEST

START_TEST(bad_params)
{
    camproj_context *ctx = (camproj_context *)1;
    camproj_context_params p = camproj_context_params_default();
    p.backend = (camproj_backend)9;
    CK_STATUS(camproj_context_create(&p, &ctx), CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_ptr_null(ctx);
    p = camproj_context_params_default();
    p.num_threads = 5000;
    CK_STATUS(camproj_context_create(&p, &ctx), CAMPROJ_ERROR_INVALID_ARGUMENT);
    p = camproj_context_params_default();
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
    camproj_context_params p = camproj_context_params_default();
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
    ck_assert_str_eq(camproj_point_status_name(CAMPROJ_POINT_OUTSIDE_IMAGE), "out_of_image");
    ck_assert_str_eq(camproj_point_status_name(CAMPROJ_POINT_BEHIND_CAMERA), "behind");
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
    if (s == CAMPROJ_ERROR_NO_DEVICE && !(require && strcmp(require, "0") != 0)) {
        fprintf(stderr, "  skipped: no Vulkan driver (%s)\n", camproj_last_error_message());
        return;
    }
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
    tcase_add_test(tc, vulkan_request_without_backend);
    tcase_add_test(tc, bad_params);
    tcase_add_test(tc, errors_reach_the_log);
    tcase_add_test(tc, version_and_strings);
    tcase_add_test(tc, device_list);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
