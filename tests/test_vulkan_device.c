/* The Vulkan backend's device handling: what a context reports, choosing a device,
 * importing the caller's, injected failures, messages reaching the log, AUTO's choice,
 * and (run as `test_vulkan_device fallback` with the driver or the loader hidden, see
 * tests/CMakeLists.txt) the fallback without a driver. Every context runs with
 * VK_LAYER_KHRONOS_validation and must end with zero validation errors. */
#include <dirent.h>

#include "vk_test_util.h"

START_TEST(context_reports_device)
{
    camproj_context *ctx = vulkan_context();
    camproj_context_info info;
    CK_OK(camproj_context_get_info(ctx, &info));
    fprintf(stderr,
            "  vulkan device: %s (type %d, API %u.%u, subgroup %u, range %llu, "
            "host import %d, 64-bit depth atomics %d, validation %d)\n",
            info.device_name, (int)info.device_type, VK_API_VERSION_MAJOR(info.vulkan_api_version),
            VK_API_VERSION_MINOR(info.vulkan_api_version), info.subgroup_size,
            (unsigned long long)info.max_storage_buffer_range, info.host_memory_import,
            info.depth_atomics_64, info.validation_enabled);
    ck_assert(info.device_name[0] != '\0');
    ck_assert(info.device_type != CAMPROJ_DEVICE_HOST);
    ck_assert(info.vulkan_api_version >= VK_API_VERSION_1_1);
    ck_assert(info.max_storage_buffer_range > 0);
    ck_assert_int_eq(info.imported, 0);
    ck_assert_str_eq(camproj_context_device_name(ctx), info.device_name);
    camproj_vulkan_handles h;
    CK_OK(camproj_context_get_vulkan_handles(ctx, &h));
    ck_assert(h.instance && h.physical_device && h.device && h.queue && h.get_instance_proc_addr);
    CK_STATUS(camproj_context_get_vulkan_handles(ctx, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_context *cpu = cpu_context(1);
    CK_STATUS(camproj_context_get_vulkan_handles(cpu, &h), CAMPROJ_ERROR_UNSUPPORTED);
    /* Kernel time: from GPU timestamps after a Vulkan call, 0 after a CPU call. */
    test_rng rng = {3};
    camproj_camera cam = make_camera(&rng, CAM_BC5);
    double *xyz = generate_points(&rng, &cam, 10000);
    camproj_input_view in = camproj_input_packed(xyz, 10000, 3, CAMPROJ_SCALAR_FLOAT64);
    projection p = project_with(ctx, &cam, &in, 10000);
    uint64_t ns = camproj_last_kernel_time_ns();
    fprintf(stderr, "  kernel time of 10000 points: %llu ns\n", (unsigned long long)ns);
    projection_free(&p);
    p = project_with(cpu, &cam, &in, 10000);
    ck_assert_uint_eq(camproj_last_kernel_time_ns(), 0);
    projection_free(&p);
    free(xyz);
    camproj_context_destroy(cpu);
    vulkan_context_done(ctx);
}
END_TEST

/* A Vulkan context has a host team for the work that stays on the host (it had none, and
 * those loops passed num_threads(0) to OpenMP): the requested count, reported, and used by
 * a host loop (the Jacobians), whose team shows as new threads of the process. */
static size_t process_threads(void)
{
    DIR *d = opendir("/proc/self/task");
    if (!d)
        return 0;
    size_t n = 0;
    for (struct dirent *e; (e = readdir(d)) != NULL;)
        n += e->d_name[0] != '.';
    closedir(d);
    return n;
}

START_TEST(host_loops_have_a_team)
{
    camproj_context_options params = camproj_context_options_default();
    params.num_threads = 3;
    camproj_context *ctx = vulkan_context_with(params);
    ck_assert_uint_eq(camproj_context_num_threads(ctx), 3);
    camproj_context_info info;
    CK_OK(camproj_context_get_info(ctx, &info));
    ck_assert_uint_eq(info.num_threads, 3);
    camproj_context *defaults = vulkan_context();
    ck_assert_uint_ge(camproj_context_num_threads(defaults), 1);
    vulkan_context_done(defaults);
    if (process_threads() == 0)
        TEST_SKIP("no /proc/self/task to count the team's threads");
    test_rng rng = {5};
    camproj_camera cam = make_camera(&rng, CAM_BC5);
    const size_t n = 100000;
    double *xyz = generate_points(&rng, &cam, n), *uv = malloc(2 * n * sizeof *uv);
    ck_assert_ptr_nonnull(uv);
    camproj_input_view in = camproj_input_packed(xyz, n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_jacobian_outputs out;
    memset(&out, 0, sizeof out);
    out.pixels = camproj_output_packed(uv, n, 2, CAMPROJ_SCALAR_FLOAT64);
    const size_t before = process_threads();
    CK_OK(camproj_project_jacobians(ctx, &cam, &in, &out, NULL));
    const size_t after = process_threads();
    /* OpenMP keeps its team's two workers alive after the region. */
    ck_assert_msg(after >= before + 2, "%zu threads before the host loop, %zu after", before,
                  after);
    free(xyz);
    free(uv);
    vulkan_context_done(ctx);
}
END_TEST

/* Choosing a device by name, by index, and the environment variable's precedence. */
START_TEST(device_selection)
{
    camproj_context *first = vulkan_context();
    char name[256];
    snprintf(name, sizeof name, "%s", camproj_context_device_name(first));
    vulkan_context_done(first);

    camproj_context_options p = camproj_context_options_default();
    char part[8] = {0};
    memcpy(part, name, strlen(name) < 6 ? strlen(name) : 6);
    p.vulkan_device = part;
    camproj_context *by_name = vulkan_context_with(p);
    ck_assert_str_eq(camproj_context_device_name(by_name), name);
    vulkan_context_done(by_name);

    p.vulkan_device = "no-such-device-in-this-machine";
    p.backend = CAMPROJ_BACKEND_VULKAN;
    camproj_context *none = (camproj_context *)1;
    CK_STATUS(camproj_context_create(&p, &none), CAMPROJ_ERROR_NO_DEVICE);
    ck_assert_ptr_null(none);
    ck_assert(strstr(camproj_last_error_message(), "no-such-device") != NULL);

    /* The environment wins over the parameter (this runs in a forked test process). */
    setenv("CAMPROJ_VULKAN_DEVICE", "no-such-device-in-this-machine", 1);
    p.vulkan_device = part;
    CK_STATUS(camproj_context_create(&p, &none), CAMPROJ_ERROR_NO_DEVICE);
    setenv("CAMPROJ_VULKAN_DEVICE", "0", 1);
    p.vulkan_device = "no-such-device-in-this-machine";
    camproj_context *by_index = NULL;
    camproj_status s = camproj_context_create(&p, &by_index);
    /* Device 0 exists; it can only be refused as unusable, never as missing. */
    ck_assert_msg(s == CAMPROJ_OK || strstr(camproj_last_error_message(), "usable") != NULL, "%s",
                  camproj_last_error_message());
    camproj_context_destroy(by_index);
    unsetenv("CAMPROJ_VULKAN_DEVICE");
}
END_TEST

static int locks, unlocks;

static void lock_queue(void *user, VkQueue q)
{
    (void)q;
    ck_assert_ptr_eq(user, &locks);
    locks++;
}

static void unlock_queue(void *user, VkQueue q)
{
    (void)q;
    (void)user;
    unlocks++;
}

/* A context on the caller's own Vulkan objects (here: another context's). */
START_TEST(imported_device)
{
    camproj_context *owner = vulkan_context();
    camproj_vulkan_handles h;
    CK_OK(camproj_context_get_vulkan_handles(owner, &h));
    camproj_context_info oinfo;
    CK_OK(camproj_context_get_info(owner, &oinfo));
    camproj_vulkan_import im = {h.get_instance_proc_addr,
                                h.instance,
                                h.physical_device,
                                h.device,
                                h.queue,
                                h.queue_family,
                                1,
                                oinfo.host_memory_import,
                                VK_NULL_HANDLE,
                                lock_queue,
                                unlock_queue,
                                &locks};
    camproj_context_options p = camproj_context_options_default();
    p.backend = CAMPROJ_BACKEND_VULKAN;
    p.vulkan_import = &im;
    camproj_context *ctx = NULL;
    CK_OK(camproj_context_create(&p, &ctx));
    camproj_context_info info;
    CK_OK(camproj_context_get_info(ctx, &info));
    ck_assert_int_eq(info.imported, 1);
    ck_assert_str_eq(info.device_name, oinfo.device_name);

    camproj_context *cpu = cpu_context(1);
    test_rng rng = {91};
    camproj_camera cam = make_camera(&rng, CAM_BC12);
    size_t n = 5000;
    double *xyz = generate_points(&rng, &cam, n);
    camproj_input_view in = camproj_input_packed(xyz, n, 3, CAMPROJ_SCALAR_FLOAT64);
    projection ref = project_with(cpu, &cam, &in, n);
    projection got = project_with(ctx, &cam, &in, n);
    compare_projections("imported device", &got, &ref, xyz, n, TOL_GPU_PROJECT_PX);
    ck_assert(locks > 0 && locks == unlocks);
    projection_free(&got);
    camproj_context_destroy(ctx); /* must leave the owner's objects alone */
    projection again = project_with(owner, &cam, &in, n);
    compare_projections("owner after the import is gone", &again, &ref, xyz, n, TOL_GPU_PROJECT_PX);
    projection_free(&again);
    projection_free(&ref);
    free(xyz);

    /* Incomplete imports are refused. */
    camproj_vulkan_import bad = im;
    bad.device = VK_NULL_HANDLE;
    p.vulkan_import = &bad;
    CK_STATUS(camproj_context_create(&p, &ctx), CAMPROJ_ERROR_INVALID_ARGUMENT);
    bad = im;
    bad.storage_buffer_8bit_access_enabled = 0;
    CK_STATUS(camproj_context_create(&p, &ctx), CAMPROJ_ERROR_UNSUPPORTED);
    bad = im;
    bad.unlock_queue = NULL;
    CK_STATUS(camproj_context_create(&p, &ctx), CAMPROJ_ERROR_INVALID_ARGUMENT);
    bad = im;
    bad.queue_family = 1000;
    CK_STATUS(camproj_context_create(&p, &ctx), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_context_destroy(cpu);
    vulkan_context_done(owner);
}
END_TEST

/* Out of device memory and a lost device (injected, CAMPROJ_TEST_VULKAN_FAULT): reported
 * as such, the caller's arrays untouched, and the context still destroys cleanly. */
START_TEST(device_failures_are_reported)
{
    static const char *const faults[2] = {"alloc", "lost"};
    static const camproj_status expect[2] = {CAMPROJ_ERROR_DEVICE_OUT_OF_MEMORY,
                                             CAMPROJ_ERROR_DEVICE_LOST};
    setenv("CAMPROJ_TEST_VULKAN_FAULT", faults[_i], 1);
    camproj_context *gpu = vulkan_context();
    unsetenv("CAMPROJ_TEST_VULKAN_FAULT");
    test_rng rng = {8};
    camproj_camera cam = make_camera(&rng, CAM_BC5);
    const size_t n = 100000; /* large enough for host import where it exists */
    double *xyz = generate_points(&rng, &cam, n);
    double *copy = malloc(3 * sizeof(double) * n);
    memcpy(copy, xyz, 3 * sizeof(double) * n);
    double *uv = malloc(2 * sizeof(double) * n);
    unsigned char *st = malloc(n);
    memset(uv, 0x3c, 2 * sizeof(double) * n);
    memset(st, 0x3c, n);
    camproj_input_view in = camproj_input_packed(xyz, n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs out = {camproj_output_packed(uv, n, 2, CAMPROJ_SCALAR_FLOAT64),
                                      {0},
                                      camproj_output_packed(st, n, 1, CAMPROJ_SCALAR_UINT8)};
    CK_STATUS(camproj_project_points(gpu, &cam, &in, &out, NULL), expect[_i]);
    fprintf(stderr, "  injected %s: %s\n", faults[_i], camproj_last_error_message());
    ck_assert(memcmp(xyz, copy, 3 * sizeof(double) * n) == 0);
    for (size_t i = 0; i < n; i++)
        ck_assert_uint_eq(st[i], 0x3c);
    camproj_resident_points *res = (camproj_resident_points *)1;
    camproj_status s = camproj_resident_points_create(gpu, &in, &res);
    ck_assert_ptr_null(res);
    if (_i == 0)
        ck_assert_int_eq(s, CAMPROJ_ERROR_DEVICE_OUT_OF_MEMORY);
    else /* a lost device stays lost */
        CK_STATUS(camproj_project_points(gpu, &cam, &in, &out, NULL), CAMPROJ_ERROR_DEVICE_LOST);
    free(xyz), free(copy), free(uv), free(st);
    vulkan_context_done(gpu);
}
END_TEST

typedef struct message_log {
    int vulkan_messages;
} message_log;

static void count_vulkan_messages(void *user, camproj_log_level level, const char *message)
{
    (void)level;
    if (strncmp(message, "vulkan:", 7) == 0)
        ((message_log *)user)->vulkan_messages++;
}

/* Messages of the Vulkan loader and layers reach the context's log callback. */
START_TEST(vulkan_messages_reach_the_log)
{
    message_log log = {0};
    camproj_context_options p = camproj_context_options_default();
    p.log_callback = count_vulkan_messages;
    p.log_user_data = &log;
    p.log_level = CAMPROJ_LOG_DEBUG;
    camproj_context *gpu = vulkan_context_with(p);
    camproj_context_info info;
    CK_OK(camproj_context_get_info(gpu, &info));
    fprintf(stderr, "  %d vulkan messages at debug level (validation %d)\n", log.vulkan_messages,
            info.validation_enabled);
    /* camproj's own "vulkan: <device>" line is one; with the layer, the loader's and the
     * layer's follow through the debug messenger. */
    ck_assert_int_ge(log.vulkan_messages, info.validation_enabled ? 2 : 1);
    vulkan_context_done(gpu);
}
END_TEST

/* The on-disk pipeline cache (vk_pipeline_cache.c): written by the first context, read by
 * the next; a corrupt, truncated or foreign file is ignored (the context works, logs why,
 * and writes a good file again); "off" writes nothing. */
typedef struct cache_log {
    char last[4][512];
    int n;
} cache_log;

static void collect_cache_messages(void *user, camproj_log_level level, const char *message)
{
    (void)level;
    cache_log *l = user;
    if (strstr(message, "pipeline cache") && l->n < 4)
        snprintf(l->last[l->n++], sizeof l->last[0], "%s", message);
}

/* One projection, which needs a compiled kernel. */
static void project_one_point(camproj_context *gpu)
{
    camproj_camera cam = special_camera();
    double w[3] = {0.1, 0.1, 2}, uv[2];
    camproj_input_view in = camproj_input_packed(w, 1, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs o = {
        camproj_output_packed(uv, 1, 2, CAMPROJ_SCALAR_FLOAT64), {0}, {0}};
    CK_OK(camproj_project_points(gpu, &cam, &in, &o, NULL));
}

static bool cache_context(const char *folder, const char *expect)
{
    setenv("CAMPROJ_PIPELINE_CACHE", folder, 1);
    cache_log log = {0};
    camproj_context_options p = camproj_context_options_default();
    p.log_callback = collect_cache_messages;
    p.log_user_data = &log;
    p.log_level = CAMPROJ_LOG_DEBUG;
    camproj_context *gpu = vulkan_context_with(p);
    /* It works whatever the file held. */
    project_one_point(gpu);
    vulkan_context_done(gpu);
    bool found = false;
    for (int i = 0; i < log.n; i++) {
        fprintf(stderr, "  %s\n", log.last[i]);
        found = found || strstr(log.last[i], expect) != NULL;
    }
    return found;
}

/* The one cache file in `folder` (its path into `out`), or false. */
static bool cache_file_in(const char *folder, char *out, size_t size)
{
    char cmd[600];
    snprintf(cmd, sizeof cmd, "ls %s/pipelines-*.bin 2>/dev/null", folder);
    FILE *ls = popen(cmd, "r");
    bool found = ls && fgets(out, (int)size, ls) != NULL;
    if (ls)
        pclose(ls);
    if (found)
        out[strcspn(out, "\n")] = '\0';
    return found;
}

START_TEST(pipeline_cache_on_disk)
{
    char folder[] = "/tmp/camproj-test-cache-XXXXXX";
    ck_assert_ptr_nonnull(mkdtemp(folder));
    char nested[256], file[512];
    snprintf(nested, sizeof nested, "%s/a/b", folder); /* folders are made as needed */
    ck_assert(cache_context(nested, "starts empty: no cache file yet"));
    ck_assert_msg(cache_file_in(nested, file, sizeof file), "no cache file was written");
    ck_assert(cache_context(nested, "read from"));
    /* A context that read the file and compiled a kernel the file lacks (float64
     * projection, not a warm-up kernel; compiled while the warm-up runs) writes it back. */
    ck_assert_msg(cache_context(nested, "written to"),
                  "a kernel compiled during the warm-up was not written to the cache");
    /* Damage it three ways: a flipped byte, cut short, foreign bytes. */
    static const char *const damage[3] = {"corrupt", "truncated", "not a camproj"};
    for (int d = 0; d < 3; d++) {
        FILE *f = fopen(file, "r+b");
        ck_assert_ptr_nonnull(f);
        fseek(f, 0, SEEK_END);
        long size = ftell(f);
        if (d == 0) {
            fseek(f, size / 2, SEEK_SET);
            int c = fgetc(f);
            fseek(f, size / 2, SEEK_SET);
            fputc(c ^ 0x5a, f);
            fclose(f);
        } else if (d == 1) {
            fclose(f);
            ck_assert_int_eq(truncate(file, size / 2), 0);
        } else {
            fseek(f, 0, SEEK_SET);
            fputs("this is not a pipeline cache, but it is long enough to look like one.", f);
            fclose(f);
        }
        ck_assert_msg(cache_context(nested, damage[d]), "damage %d was not noticed", d);
        /* ...and the context wrote a good file again. */
        ck_assert(cache_context(nested, "read from"));
    }
    /* The default folder is $XDG_CACHE_HOME/camproj; "off" writes nothing there. */
    char xdg[256], xdg_camproj[300];
    snprintf(xdg, sizeof xdg, "%s/xdg", folder);
    snprintf(xdg_camproj, sizeof xdg_camproj, "%s/camproj", xdg);
    setenv("XDG_CACHE_HOME", xdg, 1);
    setenv("CAMPROJ_PIPELINE_CACHE", "off", 1);
    camproj_context *gpu = vulkan_context();
    project_one_point(gpu);
    vulkan_context_done(gpu);
    ck_assert(!cache_file_in(xdg_camproj, file, sizeof file));
    unsetenv("CAMPROJ_PIPELINE_CACHE");
    /* A context keeps what it compiled (a context destroyed before it compiled anything
     * has nothing to keep). */
    gpu = vulkan_context();
    project_one_point(gpu);
    vulkan_context_done(gpu);
    ck_assert_msg(cache_file_in(xdg_camproj, file, sizeof file),
                  "no cache file in $XDG_CACHE_HOME/camproj");
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", folder);
    ck_assert_int_eq(system(cmd), 0);
    unsetenv("CAMPROJ_PIPELINE_CACHE");
}
END_TEST

/* auto never picks a CPU Vulkan device; on a real GPU it picks Vulkan. */
START_TEST(auto_backend_choice)
{
    camproj_context *vk = vulkan_context();
    camproj_context_info vinfo;
    CK_OK(camproj_context_get_info(vk, &vinfo));
    vulkan_context_done(vk);
    camproj_context *ctx = NULL;
    CK_OK(camproj_context_create(NULL, &ctx));
    if (vinfo.device_type == CAMPROJ_DEVICE_VULKAN_CPU)
        ck_assert_int_eq(camproj_context_backend(ctx), CAMPROJ_BACKEND_CPU);
    else
        ck_assert_int_eq(camproj_context_backend(ctx), CAMPROJ_BACKEND_VULKAN);
    camproj_context_destroy(ctx);
}
END_TEST

/* Run with the driver hidden: auto falls back to the CPU, vulkan fails clearly. */
START_TEST(fallback_without_driver)
{
    camproj_context_options p = camproj_context_options_default();
    camproj_context *ctx = NULL;
    CK_OK(camproj_context_create(&p, &ctx));
    ck_assert_int_eq(camproj_context_backend(ctx), CAMPROJ_BACKEND_CPU);
    double pt[3] = {0, 0, 2}, uv[2];
    camproj_camera cam;
    camproj_intrinsics k = {500, 500, 0, 320, 240};
    CK_OK(camproj_camera_init_perspective(&k, NULL, NULL, 640, 480, &cam));
    camproj_input_view in = camproj_input_packed(pt, 1, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs out = {
        camproj_output_packed(uv, 1, 2, CAMPROJ_SCALAR_FLOAT64), {0}, {0}};
    CK_OK(camproj_project_points(ctx, &cam, &in, &out, NULL));
    ck_assert(uv[0] == 320 && uv[1] == 240);
    camproj_context_destroy(ctx);

    p.backend = CAMPROJ_BACKEND_VULKAN;
    p.vulkan_validation = 1;
    ctx = (camproj_context *)1;
    CK_STATUS(camproj_context_create(&p, &ctx), CAMPROJ_ERROR_NO_DEVICE);
    ck_assert_ptr_null(ctx);
    fprintf(stderr, "  vulkan without a driver: %s\n", camproj_last_error_message());
    ck_assert(strstr(camproj_last_error_message(), "Vulkan") != NULL);
}
END_TEST

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "fallback") == 0) {
        Suite *s = suite_create("vulkan fallback");
        TCase *tc = tcase_create("no driver");
        tcase_add_test(tc, fallback_without_driver);
        suite_add_tcase(s, tc);
        return run_suite(s);
    }
    Suite *s = suite_create("vulkan device");
    TCase *dev = tcase_create("device");
    tcase_add_test(dev, context_reports_device);
    tcase_add_test(dev, host_loops_have_a_team);
    tcase_add_test(dev, device_selection);
    tcase_add_test(dev, imported_device);
    tcase_add_test(dev, auto_backend_choice);
    TEST_ADD_HOOKED_LOOP(dev, device_failures_are_reported, 0, 2);
    tcase_add_test(dev, vulkan_messages_reach_the_log);
    tcase_add_test(dev, pipeline_cache_on_disk);
    tcase_set_timeout(dev, 120);
    suite_add_tcase(s, dev);
    return vk_run_suite(s);
}
