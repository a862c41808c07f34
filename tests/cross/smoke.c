/* A check of the CPU backend's vectorised paths on a machine where the Check suites and
 * OpenCV are not at hand: cross builds run it under an emulator (tools/scripts/
 * cross-aarch64.sh runs it under qemu-aarch64). Projection, undistortion and remap of
 * awkward inputs (NaN and infinities in every lane position, points behind the camera,
 * sizes around vector widths, strided float32 views) must give the same bytes and counts
 * as the generic loops (CAMPROJ_TEST_CPU_GENERIC=1), as tests/test_points.c and
 * tests/test_remap.c require on x86-64. Exit status 0 when they do. */
#define _POSIX_C_SOURCE 200809L /* setenv */
#include <camproj/camproj.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static unsigned long long rng_state = 12345;
static double uniform(double lo, double hi)
{
    rng_state = rng_state * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * (double)(rng_state >> 11) / 9007199254740992.0;
}

static int failures;
static void expect(int ok, const char *what, size_t n)
{
    if (!ok) {
        fprintf(stderr, "smoke: %s differs from the generic loops (n = %zu)\n", what, n);
        failures++;
    }
}

static int run(camproj_context *ctx, const camproj_camera *cam, size_t n, int generic, float *xyz,
               float *uv, double *und, unsigned char *st, unsigned char *ust,
               camproj_point_counts *counts)
{
    setenv("CAMPROJ_TEST_CPU_GENERIC", generic ? "1" : "0", 1);
    /* float32 points with a stride of 4 floats: strided loads and a narrowing store. */
    camproj_input_view in = camproj_input_packed(xyz, n, 3, CAMPROJ_SCALAR_FLOAT32);
    in.stride = 4 * sizeof(float);
    camproj_projection_outputs out = {camproj_output_packed(uv, n, 2, CAMPROJ_SCALAR_FLOAT32),
                                      {0},
                                      camproj_output_packed(st, n, 1, CAMPROJ_SCALAR_UINT8)};
    if (camproj_project_points(ctx, cam, &in, &out, &counts[0]) != CAMPROJ_OK)
        return 1;
    camproj_input_view px = camproj_input_packed(uv, n, 2, CAMPROJ_SCALAR_FLOAT32);
    camproj_undistort_outputs uo = {camproj_output_packed(und, n, 2, CAMPROJ_SCALAR_FLOAT64),
                                    camproj_output_packed(ust, n, 1, CAMPROJ_SCALAR_UINT8)};
    camproj_undistort_options opt = {NULL, NULL, &cam->intrinsics};
    return camproj_undistort_pixels(ctx, cam, &px, &opt, &uo, &counts[1]) != CAMPROJ_OK;
}

int main(void)
{
    camproj_context_options p = camproj_context_options_default();
    p.backend = CAMPROJ_BACKEND_CPU;
    /* Two threads, so that blocks split over a team; CAMPROJ_SMOKE_THREADS overrides it
     * (qemu-aarch64 7.2 hangs in libgomp's barriers with more than one). */
    const char *threads = getenv("CAMPROJ_SMOKE_THREADS");
    p.num_threads = threads ? (unsigned)strtoul(threads, NULL, 10) : 2;
    camproj_context *ctx;
    if (camproj_context_create(&p, &ctx) != CAMPROJ_OK)
        return 1;
    camproj_context_info info;
    camproj_context_get_info(ctx, &info);

    enum { W = 97, H = 61 };
    camproj_intrinsics k = {90, 92, 0.5, 48.2, 30.1};
    double c[8] = {-0.21, 0.04, 1e-3, -8e-4, 0.01, 0.015, 0.004, 0.001};
    camproj_distortion d;
    camproj_extrinsics e;
    camproj_camera cam;
    if (camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, c, 8, &d) != CAMPROJ_OK ||
        camproj_rotation_from_rvec((camproj_vec3){0.05, -0.1, 0.02}, &e.R) != CAMPROJ_OK)
        return 1;
    e.t = (camproj_vec3){0.05, 0.0, -0.1};
    if (camproj_camera_init_perspective(&k, &e, &d, W, H, &cam) != CAMPROJ_OK)
        return 1;

    static const size_t sizes[] = {0, 1, 3, 7, 8, 9, 15, 16, 17, 31, 33, 63, 65, 255, 257, 4097, 10001};
    /* Static: nothing to free on any path (the sanitizer build checks for leaks). */
    enum { MAX_N = 10001 };
    static float xyz[4 * MAX_N], uv[2][2 * MAX_N];
    static double und[2][2 * MAX_N];
    static unsigned char st[2][MAX_N], ust[2][MAX_N];
    for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
        const size_t n = sizes[s];
        for (size_t i = 0; i < n; i++) {
            float *q = xyz + 4 * i;
            q[0] = (float)uniform(-1.2, 1.2);
            q[1] = (float)uniform(-0.8, 0.8);
            q[2] = (float)uniform(-0.3, 3.0);
            q[3] = 0.0f;
            /* Non-finite values in every lane position over the sizes. */
            if ((i + s) % 13 == 5)
                q[i % 3] = (i % 2) ? NAN : INFINITY;
        }
        camproj_point_counts counts[2][2];
        for (int g = 0; g < 2; g++)
            if (run(ctx, &cam, n, g, xyz, uv[g], und[g], st[g], ust[g], counts[g]) != 0) {
                fprintf(stderr, "smoke: a call failed: %s\n", camproj_last_error_message());
                return 1;
            }
        expect(memcmp(uv[0], uv[1], 8 * n) == 0 && memcmp(st[0], st[1], n) == 0, "projection", n);
        expect(memcmp(und[0], und[1], 16 * n) == 0 && memcmp(ust[0], ust[1], n) == 0,
               "undistortion", n);
        expect(memcmp(counts[0], counts[1], sizeof counts[0]) == 0, "the status counts", n);
    }

    /* Undistortion of an image through its map, every interpolation, 1 and 3 channels. */
    float mx[H][W], my[H][W];
    camproj_map_outputs mo = {{0},
                              {mx, W, H, sizeof mx[0], 1, CAMPROJ_PIXEL_F32},
                              {my, W, H, sizeof my[0], 1, CAMPROJ_PIXEL_F32},
                              {0}};
    if (camproj_undistort_map(ctx, &cam, NULL, &mo, NULL) != CAMPROJ_OK)
        return 1;
    camproj_map_view mv = {{0}, mo.x, mo.y};
    static unsigned char src[H][W * 3], dst[2][H][W * 3];
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W * 3; x++)
            src[y][x] = (unsigned char)(x * 7 + y * 13);
    for (unsigned cn = 1; cn <= 3; cn += 2)
        for (int interp = 0; interp < 3; interp++) {
            camproj_remap_options ro = camproj_remap_options_default();
            ro.interpolation = (camproj_interpolation)interp;
            camproj_image_view sv = {src, W, H, sizeof src[0], cn, CAMPROJ_PIXEL_U8};
            for (int g = 0; g < 2; g++) {
                setenv("CAMPROJ_TEST_CPU_GENERIC", g ? "1" : "0", 1);
                camproj_image_view dv = {dst[g], W, H, sizeof dst[g][0], cn, CAMPROJ_PIXEL_U8};
                if (camproj_remap(ctx, &sv, &mv, &dv, &ro) != CAMPROJ_OK)
                    return 1;
            }
            expect(memcmp(dst[0], dst[1], sizeof dst[0]) == 0, "remap", (size_t)W * H);
        }
    printf("camproj %s, cpu backend's vectorised loops: %s: %s\n", camproj_version_string(),
           info.cpu_simd, failures ? "FAILED" : "same bytes as the generic loops");
    camproj_context_destroy(ctx);
    return failures != 0;
}
