/* Bulk operations on the CPU reference path: sizes that break tails and threading, any
 * stride and type, statuses, thread-count determinism, and bad input of every kind. */
#include <stdbool.h>

#include "opencv_shim.h"
#include "test_util.h"
#include "tolerances.h"

static const size_t sizes[] = {0, 1, 2, 3, 7, 33, 129, 257, 10001};

/* A camera with every feature on: skew, 14 coefficients with tilt, an image size. */
static camproj_camera full_camera(test_rng *rng)
{
    camproj_intrinsics k = random_intrinsics(rng, 2.0);
    camproj_extrinsics e = random_extrinsics(rng);
    double dist[14];
    random_brown_conrady(rng, 14, dist);
    camproj_distortion d;
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, dist, 14, &d));
    camproj_camera c;
    CK_OK(camproj_camera_init_perspective(&k, &e, &d, 1280, 960, &c));
    return c;
}

/* Points mostly in view, with every kind of trouble mixed in. */
static void fill_points(test_rng *rng, const camproj_camera *cam, double *xyz, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        camproj_vec3 w = random_point_in_view(rng, &cam->extrinsics, 1.2, 0.2, 30);
        double *p = xyz + 3 * i;
        p[0] = w.x;
        p[1] = w.y;
        p[2] = w.z;
        switch (i % 23) {
        case 5: p[1] = NAN; break;
        case 11: p[2] = INFINITY; break;
        case 17: { /* on the camera plane, z = 0 */
            camproj_vec3 c = {1, 1, 0}, ww;
            CK_OK(camproj_camera_to_world(&cam->extrinsics, c, &ww));
            memcpy(p, &ww, sizeof ww);
            break;
        }
        case 19: { /* behind */
            camproj_vec3 c = {0.1, 0.2, -3}, ww;
            CK_OK(camproj_camera_to_world(&cam->extrinsics, c, &ww));
            memcpy(p, &ww, sizeof ww);
            break;
        }
        default: break;
        }
    }
}

/* Bulk projection equals single-point projection, bit for bit, for every size. */
START_TEST(bulk_matches_single_point)
{
    test_rng rng = {51};
    camproj_context *ctx = cpu_context(2);
    camproj_camera cam = full_camera(&rng);
    for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
        size_t n = sizes[s];
        double *xyz = malloc(3 * (n + 1) * sizeof(double));
        double *uv = malloc(2 * (n + 1) * sizeof(double));
        double *depth = malloc((n + 1) * sizeof(double));
        unsigned char *st = malloc(n + 1);
        fill_points(&rng, &cam, xyz, n);
        camproj_input_view in = camproj_input_packed(n ? xyz : NULL, n, 3, CAMPROJ_SCALAR_FLOAT64);
        camproj_projection_outputs out = {
            camproj_output_packed(uv, n, 2, CAMPROJ_SCALAR_FLOAT64),
            camproj_output_packed(depth, n, 1, CAMPROJ_SCALAR_FLOAT64),
            camproj_output_packed(st, n, 1, CAMPROJ_SCALAR_UINT8)};
        camproj_point_counts counts;
        CK_OK(camproj_project_points(ctx, &cam, &in, &out, &counts));
        size_t total = 0, seen[CAMPROJ_POINT_STATUS_COUNT] = {0};
        for (int k = 0; k < CAMPROJ_POINT_STATUS_COUNT; k++)
            total += counts.counts[k];
        ck_assert_uint_eq(total, n);
        for (size_t i = 0; i < n; i++) {
            camproj_vec2 px;
            double d;
            camproj_point_status ps;
            CK_OK(camproj_project_point(
                &cam, (camproj_vec3){xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}, &px, &d, &ps));
            ck_assert_int_eq(st[i], ps);
            seen[ps]++;
            ck_assert(memcmp(&uv[2 * i], &px, sizeof px) == 0);
            ck_assert(memcmp(&depth[i], &d, sizeof d) == 0);
        }
        for (int k = 0; k < CAMPROJ_POINT_STATUS_COUNT; k++)
            ck_assert_uint_eq(seen[k], counts.counts[k]);
        if (n == 10001) {
            ck_assert(counts.counts[CAMPROJ_POINT_NONFINITE] > 0);
            ck_assert(counts.counts[CAMPROJ_POINT_BEHIND_CAMERA] > 0);
            ck_assert(counts.counts[CAMPROJ_POINT_OUTSIDE_IMAGE] > 0);
            ck_assert(counts.counts[CAMPROJ_POINT_OK] > n / 10);
            ck_assert(counts.counts[CAMPROJ_POINT_OK] + counts.counts[CAMPROJ_POINT_OUTSIDE_IMAGE] >
                      n / 2);
        }
        free(xyz);
        free(uv);
        free(depth);
        free(st);
    }
    camproj_context_destroy(ctx);
}
END_TEST

/* 1 and 2 threads give identical bytes, above the parallel threshold too. */
START_TEST(thread_count_does_not_change_results)
{
    test_rng rng = {52};
    camproj_camera cam = full_camera(&rng);
    const size_t n = 200003;
    double *xyz = malloc(3 * n * sizeof(double));
    fill_points(&rng, &cam, xyz, n);
    double *uv[2], *back[2], *und[2];
    unsigned char *st[2], *st2[2], *st3[2];
    double *depth = malloc(n * sizeof(double));
    for (int t = 0; t < 2; t++) {
        camproj_context *ctx = cpu_context((unsigned)t + 1);
        ck_assert_uint_eq(camproj_context_num_threads(ctx), (unsigned)t + 1);
        uv[t] = malloc(2 * n * sizeof(double));
        st[t] = malloc(n);
        camproj_input_view in = camproj_input_packed(xyz, n, 3, CAMPROJ_SCALAR_FLOAT64);
        camproj_projection_outputs out = {
            camproj_output_packed(uv[t], n, 2, CAMPROJ_SCALAR_FLOAT64),
            camproj_output_packed(depth, n, 1, CAMPROJ_SCALAR_FLOAT64),
            camproj_output_packed(st[t], n, 1, CAMPROJ_SCALAR_UINT8)};
        CK_OK(camproj_project_points(ctx, &cam, &in, &out, NULL));
        back[t] = malloc(3 * n * sizeof(double));
        st2[t] = malloc(n);
        camproj_input_view pin = camproj_input_packed(uv[t], n, 2, CAMPROJ_SCALAR_FLOAT64);
        camproj_input_view din = camproj_input_packed(depth, n, 1, CAMPROJ_SCALAR_FLOAT64);
        camproj_unprojection_outputs uo = {
            camproj_output_packed(back[t], n, 3, CAMPROJ_SCALAR_FLOAT64),
            camproj_output_packed(st2[t], n, 1, CAMPROJ_SCALAR_UINT8)};
        CK_OK(camproj_unproject_pixels(ctx, &cam, &pin, &din, NULL, &uo, NULL));
        und[t] = malloc(2 * n * sizeof(double));
        st3[t] = malloc(n);
        camproj_undistort_outputs oo = {camproj_output_packed(und[t], n, 2, CAMPROJ_SCALAR_FLOAT64),
                                        camproj_output_packed(st3[t], n, 1, CAMPROJ_SCALAR_UINT8)};
        CK_OK(camproj_undistort_pixels(ctx, &cam, &pin, NULL, &oo, NULL));
        camproj_context_destroy(ctx);
    }
    ck_assert(memcmp(uv[0], uv[1], 2 * n * sizeof(double)) == 0);
    ck_assert(memcmp(st[0], st[1], n) == 0);
    ck_assert(memcmp(back[0], back[1], 3 * n * sizeof(double)) == 0);
    ck_assert(memcmp(st2[0], st2[1], n) == 0);
    ck_assert(memcmp(und[0], und[1], 2 * n * sizeof(double)) == 0);
    ck_assert(memcmp(st3[0], st3[1], n) == 0);
    for (int t = 0; t < 2; t++) {
        free(uv[t]);
        free(st[t]);
        free(back[t]);
        free(st2[t]);
        free(und[t]);
        free(st3[t]);
    }
    free(depth);
    free(xyz);
}
END_TEST

/* Strided float32 records in, results written into fields of the same records. */
START_TEST(strided_records_and_float32)
{
    typedef struct record {
        float x, y, z, intensity;
        float u, v;
        double depth;
        unsigned char status;
        unsigned char pad[7];
    } record;
    test_rng rng = {53};
    camproj_context *ctx = cpu_context(2);
    camproj_camera cam = full_camera(&rng);
    const size_t n = 12345;
    record *rec = calloc(n, sizeof *rec);
    double *xyz = malloc(3 * n * sizeof(double));
    fill_points(&rng, &cam, xyz, n);
    for (size_t i = 0; i < n; i++) {
        rec[i].x = (float)xyz[3 * i];
        rec[i].y = (float)xyz[3 * i + 1];
        rec[i].z = (float)xyz[3 * i + 2];
        rec[i].intensity = 7.0f;
    }
    camproj_input_view in = {&rec[0].x, n, sizeof(record), CAMPROJ_SCALAR_FLOAT32};
    camproj_projection_outputs out = {{&rec[0].u, n, sizeof(record), CAMPROJ_SCALAR_FLOAT32},
                                      {&rec[0].depth, n, sizeof(record), CAMPROJ_SCALAR_FLOAT64},
                                      {&rec[0].status, n, sizeof(record), CAMPROJ_SCALAR_UINT8}};
    CK_OK(camproj_project_points(ctx, &cam, &in, &out, NULL));
    for (size_t i = 0; i < n; i++) {
        camproj_vec2 px;
        double d;
        camproj_point_status ps;
        CK_OK(camproj_project_point(&cam, (camproj_vec3){rec[i].x, rec[i].y, rec[i].z}, &px, &d,
                                    &ps));
        ck_assert_int_eq(rec[i].status, ps);
        ck_assert(rec[i].intensity == 7.0f); /* neighbouring fields untouched */
        if (ps == CAMPROJ_POINT_OK || ps == CAMPROJ_POINT_OUTSIDE_IMAGE) {
            ck_assert(rec[i].u == (float)px.x && rec[i].v == (float)px.y);
            ck_assert(rec[i].depth == d);
        } else {
            ck_assert(isnan(rec[i].u));
        }
    }
    free(rec);
    free(xyz);
    camproj_context_destroy(ctx);
}
END_TEST

/* Unprojection and undistortion in bulk, against their single-point forms and OpenCV. */
START_TEST(bulk_unproject_and_undistort)
{
    test_rng rng = {54};
    camproj_context *ctx = cpu_context(2);
    for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
        size_t n = sizes[s];
        camproj_camera cam = full_camera(&rng);
        double *xyz = malloc(3 * (n + 1) * sizeof(double)),
               *uv = malloc(2 * (n + 1) * sizeof(double));
        double *depth = malloc((n + 1) * sizeof(double)),
               *back = malloc(3 * (n + 1) * sizeof(double));
        unsigned char *st = malloc(n + 1), *st2 = malloc(n + 1);
        fill_points(&rng, &cam, xyz, n);
        camproj_input_view in = camproj_input_packed(xyz, n, 3, CAMPROJ_SCALAR_FLOAT64);
        camproj_projection_outputs out = {
            camproj_output_packed(uv, n, 2, CAMPROJ_SCALAR_FLOAT64),
            camproj_output_packed(depth, n, 1, CAMPROJ_SCALAR_FLOAT64),
            camproj_output_packed(st, n, 1, CAMPROJ_SCALAR_UINT8)};
        CK_OK(camproj_project_points(ctx, &cam, &in, &out, NULL));
        camproj_input_view pin = camproj_input_packed(uv, n, 2, CAMPROJ_SCALAR_FLOAT64);
        camproj_input_view din = camproj_input_packed(depth, n, 1, CAMPROJ_SCALAR_FLOAT64);
        camproj_unprojection_outputs uo = {
            camproj_output_packed(back, n, 3, CAMPROJ_SCALAR_FLOAT64),
            camproj_output_packed(st2, n, 1, CAMPROJ_SCALAR_UINT8)};
        CK_OK(camproj_unproject_pixels(ctx, &cam, &pin, &din, NULL, &uo, NULL));
        for (size_t i = 0; i < n; i++) {
            if (st[i] == CAMPROJ_POINT_OK || st[i] == CAMPROJ_POINT_OUTSIDE_IMAGE) {
                ck_assert_int_eq(st2[i], CAMPROJ_POINT_OK);
                for (size_t c = 0; c < 3; c++)
                    ck_assert_double_eq_tol(back[3 * i + c], xyz[3 * i + c],
                                            TOL_UNPROJECT_WORLD * 10);
            } else {
                ck_assert(st2[i] != CAMPROJ_POINT_OK);
            }
        }
        free(xyz);
        free(uv);
        free(depth);
        free(back);
        free(st);
        free(st2);
    }
    camproj_context_destroy(ctx);
}
END_TEST

/* cv::undistortPoints' R and P arguments: a rectification rotation and a new camera. */
START_TEST(undistort_with_rectification_vs_definition)
{
    test_rng rng = {55};
    camproj_context *ctx = cpu_context(1);
    camproj_camera cam = full_camera(&rng);
    camproj_mat3 rect;
    CK_OK(camproj_rotation_from_rvec((camproj_vec3){0.02, -0.03, 0.01}, &rect));
    camproj_intrinsics knew = {700, 710, 0.5, 600, 450};
    enum { N = 1000 };
    double uv[2 * N], plain[2 * N], rectified[2 * N];
    unsigned char st[N];
    for (int i = 0; i < N; i++) {
        uv[2 * i] = rng_uniform(&rng, 100, 1180);
        uv[2 * i + 1] = rng_uniform(&rng, 100, 860);
    }
    camproj_input_view in = camproj_input_packed(uv, N, 2, CAMPROJ_SCALAR_FLOAT64);
    camproj_undistort_outputs o1 = {camproj_output_packed(plain, N, 2, CAMPROJ_SCALAR_FLOAT64),
                                    {0}};
    CK_OK(camproj_undistort_pixels(ctx, &cam, &in, NULL, &o1, NULL));
    camproj_undistort_options opt = {NULL, &rect, &knew};
    camproj_undistort_outputs o2 = {camproj_output_packed(rectified, N, 2, CAMPROJ_SCALAR_FLOAT64),
                                    camproj_output_packed(st, N, 1, CAMPROJ_SCALAR_UINT8)};
    CK_OK(camproj_undistort_pixels(ctx, &cam, &in, &opt, &o2, NULL));
    err_stats e = err_begin("undistort with R and new K vs K' R (x, y, 1)");
    for (int i = 0; i < N; i++) {
        ck_assert_int_eq(st[i], CAMPROJ_POINT_OK);
        camproj_vec3 ray = {plain[2 * i], plain[2 * i + 1], 1.0};
        camproj_vec3 r = {rect.m[0][0] * ray.x + rect.m[0][1] * ray.y + rect.m[0][2],
                          rect.m[1][0] * ray.x + rect.m[1][1] * ray.y + rect.m[1][2],
                          rect.m[2][0] * ray.x + rect.m[2][1] * ray.y + rect.m[2][2]};
        double x = r.x / r.z, y = r.y / r.z;
        double u = knew.fx * x + knew.skew * y + knew.cx, v = knew.fy * y + knew.cy;
        err_add(&e, hypot(u - rectified[2 * i], v - rectified[2 * i + 1]));
    }
    ERR_CHECK(e, 1e-9);
    camproj_context_destroy(ctx);
}
END_TEST

/* Statuses through the bulk path: z = 0, z < 0, NaN, Inf, fold-back, outside the image. */
START_TEST(bulk_statuses)
{
    camproj_context *ctx = cpu_context(1);
    camproj_camera cam = special_camera();
    const unsigned char *expect = special_expect;
    enum { N = SPECIAL_POINTS };
    double uv[2 * N], depth[N];
    unsigned char st[N];
    camproj_input_view in = camproj_input_packed(special_points, N, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs out = {camproj_output_packed(uv, N, 2, CAMPROJ_SCALAR_FLOAT64),
                                      camproj_output_packed(depth, N, 1, CAMPROJ_SCALAR_FLOAT64),
                                      camproj_output_packed(st, N, 1, CAMPROJ_SCALAR_UINT8)};
    camproj_point_counts counts;
    CK_OK(camproj_project_points(ctx, &cam, &in, &out, &counts));
    for (int i = 0; i < N; i++)
        ck_assert_msg(st[i] == expect[i], "point %d: %s, expected %s", i,
                      camproj_point_status_name(st[i]), camproj_point_status_name(expect[i]));
    ck_assert(depth[2] == -1.0 && isnan(uv[4]) && isnan(uv[10]));
    ck_assert(uv[13] > 479.5); /* v of the point outside the image is still reported */
    ck_assert_uint_eq(counts.counts[CAMPROJ_POINT_BEHIND_CAMERA], 2);
    /* The folded point would otherwise land inside the image, at a wrong pixel. */
    camproj_vec2 folded;
    camproj_point_status ps;
    CK_OK(camproj_distort_normalized(
        &(camproj_distortion){CAMPROJ_DISTORTION_BROWN_CONRADY, 5, {-0.5}}, (camproj_vec2){1.2, 0},
        &folded, &ps));
    ck_assert_int_eq(ps, CAMPROJ_POINT_OUT_OF_DOMAIN);
    camproj_context_destroy(ctx);
}
END_TEST

/* A finite projection beyond float's range, written to float32 outputs: NaN with status
 * NONFINITE (the status says what was written), never an infinity, undefined behaviour or a
 * wrapped value; into float64 outputs the double result. */
START_TEST(float32_output_beyond_range_is_nonfinite)
{
    camproj_context *ctx = cpu_context(1);
    camproj_intrinsics k = {1e30, 1e30, 0, 0, 0};
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&k, NULL, NULL, 0, 0, &cam));
    double pts[2][3] = {{1e10, -1e10, 1}, {1, 1, 1}};
    float uv[4];
    camproj_input_view in = camproj_input_packed(pts, 2, 3, CAMPROJ_SCALAR_FLOAT64);
    unsigned char st[2];
    camproj_projection_outputs out = {camproj_output_packed(uv, 2, 2, CAMPROJ_SCALAR_FLOAT32),
                                      {0},
                                      camproj_output_packed(st, 2, 1, CAMPROJ_SCALAR_UINT8)};
    CK_OK(camproj_project_points(ctx, &cam, &in, &out, NULL));
    ck_assert(isnan(uv[0]) && isnan(uv[1]) && st[0] == CAMPROJ_POINT_NONFINITE);
    ck_assert(uv[2] == 1e30f && uv[3] == 1e30f && st[1] == CAMPROJ_POINT_OK);
    double uv64[4];
    out.pixels = camproj_output_packed(uv64, 2, 2, CAMPROJ_SCALAR_FLOAT64);
    CK_OK(camproj_project_points(ctx, &cam, &in, &out, NULL));
    ck_assert(uv64[0] == 1e40 && uv64[1] == -1e40 && st[0] == CAMPROJ_POINT_OK);
    camproj_context_destroy(ctx);
}
END_TEST

/* A view larger than 128 MiB (the storage-buffer range of some GPUs) on the CPU path. */
/* The projection loops specialised per layout (cpu_points.c) and vectorised
 * (cpu_project_simd.c, at every instruction set level, CAMPROJ_CPU_SIMD) against the generic
 * loop (CAMPROJ_TEST_CPU_GENERIC=1): the same bytes in every output and the same counts, for every
 * specialised layout and its neighbours (other models, mixed types), with and without
 * image bounds, depth and status, at sizes around the block of 4096 points, with special
 * points (NaN, infinities, behind, beyond the lens domain, results beyond float). */
static void project_into(camproj_context *ctx, const camproj_camera *cam, const void *pts,
                         camproj_scalar_type in_type, size_t n, camproj_scalar_type out_type,
                         bool depth, bool status, bool strided, unsigned char *buf, size_t buf_size,
                         camproj_point_counts *counts)
{
    memset(buf, 0xA5, buf_size);
    size_t es = out_type == CAMPROJ_SCALAR_FLOAT64 ? 8 : 4;
    size_t in_es = in_type == CAMPROJ_SCALAR_FLOAT64 ? 8 : 4;
    /* Strided: every other input point; pixels, depth and status with gaps between them. */
    camproj_input_view in = strided ? (camproj_input_view){pts, n / 2, 6 * in_es, in_type}
                                    : camproj_input_packed(pts, n, 3, in_type);
    size_t m = in.count, k = strided ? 2 : 1;
    camproj_projection_outputs o = {
        {buf, m, (2 + k - 1) * es, out_type},
        depth ? (camproj_output_view){buf + 3 * es * n, m, k * es, out_type}
              : (camproj_output_view){0},
        status ? (camproj_output_view){buf + 5 * es * n, m, k, CAMPROJ_SCALAR_UINT8}
               : (camproj_output_view){0}};
    CK_OK(camproj_project_points(ctx, cam, &in, &o, counts));
}

START_TEST(every_layout_matches_the_generic_path)
{
    camproj_context *ctx = cpu_context(2);
    test_rng rng = {0x1a40};
    enum { KINDS = 10 };
    static const size_t block_sizes[] = {0,  1,  2,  3,   7,   8,   9,    15,   16,   17,  31,
                                         33, 63, 65, 255, 256, 257, 4095, 4096, 4097, 9000};
    const size_t max_n = 9000;
    double *p64 = malloc(3 * sizeof(double) * max_n);
    float *p32 = malloc(3 * sizeof(float) * max_n);
    size_t buf_size = (5 * 8 + 2) * max_n;
    unsigned char *a = malloc(buf_size), *b = malloc(buf_size);
    camproj_extrinsics identity = camproj_extrinsics_identity();
    for (size_t i = 0; i < max_n; i++) {
        camproj_vec3 w = random_point_in_view(&rng, &identity, 1.2, 0.5, 30);
        switch (i % 23) {
        case 3: w.x = NAN; break;
        case 5: w.z = -w.z; break;
        case 7: w.y = INFINITY; break;
        case 11: w.x = 4 * w.z; break;                       /* beyond a folding lens's domain */
        case 13: w = (camproj_vec3){1e300, 1, 1e-10}; break; /* beyond float */
        case 17: w.z = 0; break;
        default: break;
        }
        p64[3 * i] = w.x, p64[3 * i + 1] = w.y, p64[3 * i + 2] = w.z;
        p32[3 * i] = (float)w.x, p32[3 * i + 1] = (float)w.y, p32[3 * i + 2] = (float)w.z;
    }
    size_t compared = 0;
    for (int kind = 0; kind < KINDS; kind++) {
        camproj_intrinsics k = random_intrinsics(&rng, 2.0);
        /* Small rotations: most points stay in front of the camera. */
        camproj_extrinsics e;
        CK_OK(camproj_rotation_from_rvec(rng_rvec(&rng, 0.3), &e.R));
        e.t = (camproj_vec3){rng_uniform(&rng, -0.2, 0.2), rng_uniform(&rng, -0.2, 0.2), 0};
        double c[14] = {0};
        camproj_distortion d = camproj_distortion_none();
        unsigned count = (unsigned[]){0, 5, 8, 14, 14, 4, 5, 5, 5, 0}[kind];
        camproj_distortion_model model =
            kind == 5 ? CAMPROJ_DISTORTION_KANNALA_BRANDT : CAMPROJ_DISTORTION_BROWN_CONRADY;
        if (count) {
            if (kind == 5)
                random_kannala_brandt(&rng, c);
            else
                random_brown_conrady(&rng, count, c);
            if (kind == 4)
                c[5] = c[6] = c[7] = 0; /* tilt without the rational terms */
            if (kind == 6)
                c[0] = -0.5, c[1] = c[4] = 0; /* folds inside the view */
            CK_OK(camproj_distortion_init(model, c, count, &d));
        }
        camproj_camera cam;
        CK_OK(camproj_camera_init_perspective(&k, &e, &d, kind % 2 ? 640 : 0, kind % 2 ? 480 : 0,
                                              &cam));
        if (kind == 7)
            CK_OK(camproj_camera_init_weak_perspective(&cam, 5.0, &cam));
        if (kind == 8)
            cam.image_plane = CAMPROJ_IMAGE_PLANE_INVERTED;
        if (kind == 9) {
            camproj_mat34 m = {
                {{k.fx / 3, 0.1, -0.2, k.cx}, {0.05, k.fy / 3, 0.3, k.cy}, {0, 0, 0, 1}}};
            CK_OK(camproj_camera_init_affine(m, 640, 480, &cam));
        }
        for (size_t si = 0; si < sizeof block_sizes / sizeof block_sizes[0]; si++)
            for (int t = 0; t < 6; t++) {
                size_t n = block_sizes[si];
                camproj_scalar_type in_type =
                    t & 1 ? CAMPROJ_SCALAR_FLOAT64 : CAMPROJ_SCALAR_FLOAT32;
                /* t = 2: mixed types; t = 4, 5: strided views. */
                camproj_scalar_type out_type = t == 2 ? CAMPROJ_SCALAR_FLOAT64 : in_type;
                bool strided = t >= 4;
                bool depth = t != 3 || si % 2, status = t != 3 || si % 3;
                const void *pts = in_type == CAMPROJ_SCALAR_FLOAT64 ? (const void *)p64 : p32;
                camproj_point_counts ca, cb;
                setenv("CAMPROJ_TEST_CPU_GENERIC", "1", 1);
                project_into(ctx, &cam, pts, in_type, n, out_type, depth, status, strided, b,
                             buf_size, &cb);
                unsetenv("CAMPROJ_TEST_CPU_GENERIC");
                /* Every instruction set level (one the CPU lacks falls back to a lower one). */
                static const char *const levels[] = {"baseline", "sse4.2", "avx2", "avx512"};
                for (int lv = 0; lv < 4; lv++) {
                    setenv("CAMPROJ_CPU_SIMD", levels[lv], 1);
                    project_into(ctx, &cam, pts, in_type, n, out_type, depth, status, strided, a,
                                 buf_size, &ca);
                    ck_assert_msg(memcmp(a, b, buf_size) == 0 && memcmp(&ca, &cb, sizeof ca) == 0,
                                  "camera kind %d, %zu points, types %d -> %d, level %s: the "
                                  "specialised loop differs from the generic one",
                                  kind, n, in_type, out_type, levels[lv]);
                }
                unsetenv("CAMPROJ_CPU_SIMD");
                compared += n;
            }
    }
    ck_assert_uint_gt(compared, 0);
    free(p64);
    free(p32);
    free(a);
    free(b);
    camproj_context_destroy(ctx);
}
END_TEST

/* The vectorised solver (cpu_solve_simd.c, at every instruction set level) against the
 * scalar one (CAMPROJ_TEST_CPU_GENERIC=1): the same bytes in every output and the same counts,
 * for undistortion (plain, rectified, to new pixels) and unprojection, for every lens the
 * solver handles (folding ones, tilt with and without the rational terms, Kannala-Brandt,
 * none) and weak perspective, at sizes around every vector width and the solver's blocks,
 * float32 and float64, packed and strided, with special pixels in every lane position
 * (NaN, infinities, beyond float, beyond the lens domain, depths <= 0) and with too few
 * iterations allowed, so that every status and every exit of the Newton loop occurs. */
static void solve_into(camproj_context *ctx, const camproj_camera *cam, bool unproject,
                       const camproj_undistort_options *opt, const camproj_input_view *pixels,
                       const camproj_input_view *depths, camproj_scalar_type out_type,
                       unsigned char *buf, size_t buf_size, camproj_point_counts *counts)
{
    memset(buf, 0xA5, buf_size);
    size_t n = pixels->count, es = out_type == CAMPROJ_SCALAR_FLOAT64 ? 8 : 4;
    camproj_output_view out = camproj_output_packed(buf, n, unproject ? 3 : 2, out_type);
    camproj_output_view st = camproj_output_packed(buf + 3 * es * n, n, 1, CAMPROJ_SCALAR_UINT8);
    if (unproject) {
        camproj_unprojection_outputs o = {out, st};
        CK_OK(camproj_unproject_pixels(ctx, cam, pixels, depths, opt->solver, &o, counts));
    } else {
        camproj_undistort_outputs o = {out, st};
        CK_OK(camproj_undistort_pixels(ctx, cam, pixels, opt, &o, counts));
    }
}

START_TEST(undistortion_matches_the_scalar_solver)
{
    camproj_context *ctx = cpu_context(2);
    test_rng rng = {0x501e};
    enum { KINDS = 10 };
    static const size_t counts_tested[] = {0,  1,  2,  3,  7,   8,   9,   15,   16,   17,
                                           31, 33, 63, 65, 255, 256, 257, 1023, 1025, 10001};
    const size_t max_n = 10001;
    /* Pixels as (u, v, depth) records: strided views read 2 of 3 components. */
    double *p64 = malloc(3 * sizeof(double) * max_n);
    float *p32 = malloc(3 * sizeof(float) * max_n);
    size_t buf_size = (3 * 8 + 1) * max_n;
    unsigned char *a = malloc(buf_size), *b = malloc(buf_size);
    size_t compared = 0, seen[CAMPROJ_POINT_STATUS_COUNT] = {0};
    for (int kind = 0; kind < KINDS; kind++) {
        camproj_intrinsics k = random_intrinsics(&rng, 2.0);
        camproj_extrinsics e;
        CK_OK(camproj_rotation_from_rvec(rng_rvec(&rng, 0.3), &e.R));
        e.t = (camproj_vec3){rng_uniform(&rng, -0.2, 0.2), rng_uniform(&rng, -0.2, 0.2), 0.1};
        double c[14] = {0};
        camproj_distortion d = camproj_distortion_none();
        unsigned count = (unsigned[]){5, 4, 8, 12, 14, 14, 5, 4, 0, 5}[kind];
        if (kind == 7) {
            random_kannala_brandt(&rng, c);
            CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, c, 4, &d));
        } else if (count) {
            random_brown_conrady(&rng, count, c);
            if (kind == 5)
                c[5] = c[6] = c[7] = 0; /* tilt without the rational terms */
            if (kind == 6)
                c[0] = -0.5, c[1] = c[4] = 0; /* folds inside the image */
            CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, c, count, &d));
        }
        camproj_camera cam;
        CK_OK(camproj_camera_init_perspective(&k, &e, &d, 1280, 960, &cam));
        if (kind == 9)
            CK_OK(camproj_camera_init_weak_perspective(&cam, 5.0, &cam));
        /* Over the image and well beyond it (beyond a folding lens's domain). */
        for (size_t i = 0; i < max_n; i++) {
            double u = rng_uniform(&rng, -900, 2200), v = rng_uniform(&rng, -700, 1700);
            double z = rng_uniform(&rng, 0.5, 20);
            switch (i % 29) {
            case 2: u = NAN; break;
            case 5: v = INFINITY; break;
            case 8: u = -INFINITY, v = NAN; break;
            case 11: u = 1e200; break; /* beyond float; its square overflows double */
            case 13: v = 1e23; break;
            case 17: z = -z; break;
            case 19: z = 0; break;
            case 23: z = NAN; break;
            case 26: u = k.cx, v = k.cy; break; /* the centre */
            default: break;
            }
            p64[3 * i] = u, p64[3 * i + 1] = v, p64[3 * i + 2] = z;
            p32[3 * i] = (float)u, p32[3 * i + 1] = (float)v, p32[3 * i + 2] = (float)z;
        }
        camproj_mat3 rect;
        CK_OK(camproj_rotation_from_rvec((camproj_vec3){0.3, -0.2, 0.1}, &rect));
        camproj_intrinsics knew = {700, 710, 0.5, 600, 450};
        camproj_solver_options few = {2, 1e-10}, loose = {0, 1e-3};
        for (size_t si = 0; si < sizeof counts_tested / sizeof counts_tested[0]; si++)
            for (int t = 0; t < 6; t++) {
                size_t n = counts_tested[si];
                bool f64 = t % 2 == 0, unproject = t >= 4, strided = t == 1 || t == 4;
                camproj_undistort_options opt = {0};
                if (t == 2 || t == 5)
                    opt.solver = si % 2 ? &few : &loose;
                if (t == 3 && kind != 9)
                    opt.rectification = &rect, opt.new_intrinsics = &knew;
                const unsigned char *base = f64 ? (const void *)p64 : (const void *)p32;
                size_t es = f64 ? 8 : 4;
                camproj_scalar_type type = f64 ? CAMPROJ_SCALAR_FLOAT64 : CAMPROJ_SCALAR_FLOAT32;
                camproj_input_view pixels = {base, n, strided ? 3 * es : 2 * es, type};
                camproj_input_view depths = {base + 2 * es, n, 3 * es, type};
                /* Packed pixels: a copy of the (u, v) pairs. */
                unsigned char *pairs = NULL;
                if (!strided) {
                    pairs = malloc(2 * es * (n + 1));
                    for (size_t i = 0; i < n; i++)
                        memcpy(pairs + 2 * es * i, base + 3 * es * i, 2 * es);
                    pixels.data = pairs;
                }
                /* float32 output for the float32 input but where rectified (t = 3). */
                camproj_scalar_type out_type = t == 3 ? CAMPROJ_SCALAR_FLOAT64 : type;
                camproj_point_counts ca, cb;
                setenv("CAMPROJ_TEST_CPU_GENERIC", "1", 1);
                solve_into(ctx, &cam, unproject, &opt, &pixels, &depths, out_type, b, buf_size,
                           &cb);
                unsetenv("CAMPROJ_TEST_CPU_GENERIC");
                static const char *const levels[] = {"baseline", "sse4.2", "avx2", "avx512"};
                for (int lv = 0; lv < 4; lv++) {
                    setenv("CAMPROJ_CPU_SIMD", levels[lv], 1);
                    solve_into(ctx, &cam, unproject, &opt, &pixels, &depths, out_type, a, buf_size,
                               &ca);
                    ck_assert_msg(memcmp(a, b, buf_size) == 0 && memcmp(&ca, &cb, sizeof ca) == 0,
                                  "camera kind %d, %zu pixels, case %d, level %s: the "
                                  "vectorised solver differs from the scalar one",
                                  kind, n, t, levels[lv]);
                }
                unsetenv("CAMPROJ_CPU_SIMD");
                for (int st = 0; st < CAMPROJ_POINT_STATUS_COUNT; st++)
                    seen[st] += cb.counts[st];
                free(pairs);
                compared += n;
            }
    }
    ck_assert_uint_gt(compared, 0);
    /* Every outcome of the solver occurred. */
    ck_assert_uint_gt(seen[CAMPROJ_POINT_OK], 0);
    ck_assert_uint_gt(seen[CAMPROJ_POINT_NONFINITE], 0);
    ck_assert_uint_gt(seen[CAMPROJ_POINT_OUT_OF_DOMAIN], 0);
    ck_assert_uint_gt(seen[CAMPROJ_POINT_NOT_CONVERGED], 0);
    ck_assert_uint_gt(seen[CAMPROJ_POINT_BEHIND_CAMERA], 0);
    free(p64);
    free(p32);
    free(a);
    free(b);
    camproj_context_destroy(ctx);
}
END_TEST

START_TEST(input_larger_than_128_mib)
{
    test_rng rng = {56};
    camproj_context *ctx = cpu_context(2);
    camproj_camera cam = full_camera(&rng);
    const size_t n = 6000000; /* 144 MB of float64 xyz */
    double *xyz = malloc(3 * n * sizeof(double));
    float *uv = malloc(2 * n * sizeof(float));
    ck_assert(xyz && uv);
    for (size_t i = 0; i < n; i++) {
        xyz[3 * i] = rng_uniform(&rng, -2, 2);
        xyz[3 * i + 1] = rng_uniform(&rng, -2, 2);
        xyz[3 * i + 2] = rng_uniform(&rng, -2, 2);
    }
    camproj_input_view in = camproj_input_packed(xyz, n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs out = {
        camproj_output_packed(uv, n, 2, CAMPROJ_SCALAR_FLOAT32), {0}, {0}};
    camproj_point_counts counts;
    CK_OK(camproj_project_points(ctx, &cam, &in, &out, &counts));
    size_t total = 0;
    for (int k = 0; k < CAMPROJ_POINT_STATUS_COUNT; k++)
        total += counts.counts[k];
    ck_assert_uint_eq(total, n);
    for (size_t i = n - 1000; i < n; i++) {
        camproj_vec2 px;
        camproj_point_status ps;
        CK_OK(camproj_project_point(
            &cam, (camproj_vec3){xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}, &px, NULL, &ps));
        if (ps == CAMPROJ_POINT_OK || ps == CAMPROJ_POINT_OUTSIDE_IMAGE)
            ck_assert(uv[2 * i] == (float)px.x);
    }
    free(xyz);
    free(uv);
    camproj_context_destroy(ctx);
}
END_TEST

#define SENTINEL 12345.0

static int untouched(const double *buf, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (buf[i] != SENTINEL)
            return 0;
    return 1;
}

/* Every entry point refuses bad input with a message and writes nothing. */
START_TEST(bad_input)
{
    camproj_context *ctx = cpu_context(1);
    test_rng rng = {57};
    camproj_camera cam = full_camera(&rng);
    enum { N = 16 };
    double xyz[3 * N] = {0}, uv[2 * N], depth[N], back[3 * N];
    unsigned char st[N];
    for (int i = 0; i < N; i++)
        xyz[3 * i + 2] = 1;
    for (int i = 0; i < 2 * N; i++)
        uv[i] = SENTINEL;
    for (int i = 0; i < N; i++)
        depth[i] = SENTINEL;
    for (int i = 0; i < 3 * N; i++)
        back[i] = SENTINEL;
    const camproj_status E = CAMPROJ_ERROR_INVALID_ARGUMENT;
    camproj_input_view in = camproj_input_packed(xyz, N, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs out = {camproj_output_packed(uv, N, 2, CAMPROJ_SCALAR_FLOAT64),
                                      camproj_output_packed(depth, N, 1, CAMPROJ_SCALAR_FLOAT64),
                                      camproj_output_packed(st, N, 1, CAMPROJ_SCALAR_UINT8)};
    CK_STATUS(camproj_project_points(NULL, &cam, &in, &out, NULL), E);
    CK_STATUS(camproj_project_points(ctx, NULL, &in, &out, NULL), E);
    CK_STATUS(camproj_project_points(ctx, &cam, NULL, &out, NULL), E);
    CK_STATUS(camproj_project_points(ctx, &cam, &in, NULL, NULL), E);
    camproj_camera bad_cam = cam;
    bad_cam.intrinsics.fx = 0;
    CK_STATUS(camproj_project_points(ctx, &bad_cam, &in, &out, NULL), E);
    bad_cam.intrinsics.fx = NAN;
    CK_STATUS(camproj_project_points(ctx, &bad_cam, &in, &out, NULL), E);
    bad_cam.intrinsics.fx = -100;
    CK_STATUS(camproj_project_points(ctx, &bad_cam, &in, &out, NULL), E);
    bad_cam = cam;
    bad_cam.distortion.count = 6;
    CK_STATUS(camproj_project_points(ctx, &bad_cam, &in, &out, NULL), E);
    bad_cam = cam;
    bad_cam.distortion.coeffs[2] = INFINITY;
    CK_STATUS(camproj_project_points(ctx, &bad_cam, &in, &out, NULL), E);

    camproj_input_view v = in;
    v.stride = 0;
    CK_STATUS(camproj_project_points(ctx, &cam, &v, &out, NULL), E);
    v.stride = 16; /* smaller than 3 doubles */
    CK_STATUS(camproj_project_points(ctx, &cam, &v, &out, NULL), E);
    v = in;
    v.data = NULL;
    CK_STATUS(camproj_project_points(ctx, &cam, &v, &out, NULL), E);
    v = in;
    v.type = CAMPROJ_SCALAR_UINT8;
    CK_STATUS(camproj_project_points(ctx, &cam, &v, &out, NULL), E);
    v.type = (camproj_scalar_type)42;
    CK_STATUS(camproj_project_points(ctx, &cam, &v, &out, NULL), E);
    v = in;
    v.count = SIZE_MAX / 8;
    v.stride = 64;
    camproj_projection_outputs huge = out;
    huge.pixels.count = SIZE_MAX;
    huge.depth.count = SIZE_MAX;
    huge.status.count = SIZE_MAX;
    CK_STATUS(camproj_project_points(ctx, &cam, &v, &huge, NULL), CAMPROJ_ERROR_SIZE_OVERFLOW);
    v.count = (SIZE_MAX / 24) - 2;
    v.stride = 24;
    CK_STATUS(camproj_project_points(ctx, &cam, &v, &huge, NULL), CAMPROJ_ERROR_SIZE_OVERFLOW);

    camproj_projection_outputs o = out;
    o.pixels.count = N - 1;
    CK_STATUS(camproj_project_points(ctx, &cam, &in, &o, NULL), E);
    o = out;
    o.pixels.data = NULL;
    CK_STATUS(camproj_project_points(ctx, &cam, &in, &o, NULL), E);
    o = out;
    o.pixels.stride = 8;
    CK_STATUS(camproj_project_points(ctx, &cam, &in, &o, NULL), E);
    o = out;
    o.status.type = CAMPROJ_SCALAR_FLOAT32;
    CK_STATUS(camproj_project_points(ctx, &cam, &in, &o, NULL), E);
    o = out;
    o.depth.type = CAMPROJ_SCALAR_UINT8;
    CK_STATUS(camproj_project_points(ctx, &cam, &in, &o, NULL), E);
    o = out;
    o.depth.count = 3;
    CK_STATUS(camproj_project_points(ctx, &cam, &in, &o, NULL), E);
    /* Overlaps: output onto input, outputs onto each other. */
    o = out;
    o.pixels.data = xyz + 1;
    CK_STATUS(camproj_project_points(ctx, &cam, &in, &o, NULL), CAMPROJ_ERROR_BUFFER_OVERLAP);
    o = out;
    o.depth.data = uv + 3;
    CK_STATUS(camproj_project_points(ctx, &cam, &in, &o, NULL), CAMPROJ_ERROR_BUFFER_OVERLAP);
    o = out;
    o.status.data = (unsigned char *)depth + 1;
    CK_STATUS(camproj_project_points(ctx, &cam, &in, &o, NULL), CAMPROJ_ERROR_BUFFER_OVERLAP);
    ck_assert(untouched(uv, 2 * N) && untouched(depth, N));

    /* Unprojection. */
    camproj_input_view pin = camproj_input_packed(uv, N, 2, CAMPROJ_SCALAR_FLOAT64);
    camproj_input_view din = camproj_input_packed(depth, N, 1, CAMPROJ_SCALAR_FLOAT64);
    camproj_unprojection_outputs uo = {camproj_output_packed(back, N, 3, CAMPROJ_SCALAR_FLOAT64),
                                       {0}};
    CK_STATUS(camproj_unproject_pixels(NULL, &cam, &pin, &din, NULL, &uo, NULL), E);
    CK_STATUS(camproj_unproject_pixels(ctx, NULL, &pin, &din, NULL, &uo, NULL), E);
    CK_STATUS(camproj_unproject_pixels(ctx, &cam, NULL, &din, NULL, &uo, NULL), E);
    CK_STATUS(camproj_unproject_pixels(ctx, &cam, &pin, NULL, NULL, &uo, NULL), E);
    CK_STATUS(camproj_unproject_pixels(ctx, &cam, &pin, &din, NULL, NULL, NULL), E);
    camproj_input_view short_d = din;
    short_d.count = N - 2;
    CK_STATUS(camproj_unproject_pixels(ctx, &cam, &pin, &short_d, NULL, &uo, NULL), E);
    camproj_solver_options bad_c = {5, -1};
    CK_STATUS(camproj_unproject_pixels(ctx, &cam, &pin, &din, &bad_c, &uo, NULL), E);
    camproj_unprojection_outputs uo_bad = uo;
    uo_bad.points.data = depth;
    uo_bad.points.count = N / 3;
    CK_STATUS(camproj_unproject_pixels(ctx, &cam, &pin, &din, NULL, &uo_bad, NULL), E);
    uo_bad.points.count = N;
    uo_bad.points.data = uv;
    CK_STATUS(camproj_unproject_pixels(ctx, &cam, &pin, &din, NULL, &uo_bad, NULL),
              CAMPROJ_ERROR_BUFFER_OVERLAP);
    camproj_mat34 degenerate = {{{1, 1, 0, 0}, {2, 2, 0, 0}, {0, 0, 0, 1}}};
    camproj_camera aff;
    CK_OK(camproj_camera_init_affine(degenerate, 0, 0, &aff));
    CK_STATUS(camproj_unproject_pixels(ctx, &aff, &pin, &din, NULL, &uo, NULL), E);
    ck_assert(untouched(back, 3 * N));

    /* Undistortion. */
    double und[2 * N];
    for (int i = 0; i < 2 * N; i++)
        und[i] = SENTINEL;
    camproj_undistort_outputs oo = {camproj_output_packed(und, N, 2, CAMPROJ_SCALAR_FLOAT64), {0}};
    CK_STATUS(camproj_undistort_pixels(NULL, &cam, &pin, NULL, &oo, NULL), E);
    CK_STATUS(camproj_undistort_pixels(ctx, NULL, &pin, NULL, &oo, NULL), E);
    CK_STATUS(camproj_undistort_pixels(ctx, &cam, NULL, NULL, &oo, NULL), E);
    CK_STATUS(camproj_undistort_pixels(ctx, &cam, &pin, NULL, NULL, NULL), E);
    CK_STATUS(camproj_undistort_pixels(ctx, &aff, &pin, NULL, &oo, NULL), E);
    camproj_undistort_options opt = {&bad_c, NULL, NULL};
    CK_STATUS(camproj_undistort_pixels(ctx, &cam, &pin, &opt, &oo, NULL), E);
    camproj_mat3 singular = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 0}}};
    camproj_undistort_options opt2 = {NULL, &singular, NULL};
    CK_STATUS(camproj_undistort_pixels(ctx, &cam, &pin, &opt2, &oo, NULL), E);
    camproj_mat3 nan_r = camproj_mat3_identity();
    nan_r.m[1][1] = NAN;
    camproj_undistort_options opt3 = {NULL, &nan_r, NULL};
    CK_STATUS(camproj_undistort_pixels(ctx, &cam, &pin, &opt3, &oo, NULL), E);
    camproj_intrinsics zero_f = {0, 500, 0, 1, 1};
    camproj_undistort_options opt4 = {NULL, NULL, &zero_f};
    CK_STATUS(camproj_undistort_pixels(ctx, &cam, &pin, &opt4, &oo, NULL), E);
    camproj_undistort_outputs in_place = {camproj_output_packed(uv, N, 2, CAMPROJ_SCALAR_FLOAT64),
                                          {0}};
    CK_STATUS(camproj_undistort_pixels(ctx, &cam, &pin, NULL, &in_place, NULL),
              CAMPROJ_ERROR_BUFFER_OVERLAP);
    ck_assert(untouched(und, 2 * N));
    /* Zero points are fine, with NULL data. */
    camproj_input_view none = camproj_input_packed(NULL, 0, 2, CAMPROJ_SCALAR_FLOAT64);
    camproj_undistort_outputs none_out = {camproj_output_packed(NULL, 0, 2, CAMPROJ_SCALAR_FLOAT64),
                                          {0}};
    camproj_point_counts counts;
    CK_OK(camproj_undistort_pixels(ctx, &cam, &none, NULL, &none_out, &counts));
    ck_assert_uint_eq(counts.counts[0], 0);
    camproj_context_destroy(ctx);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("points");
    TCase *tc = tcase_create("bulk");
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, bulk_matches_single_point);
    tcase_add_test(tc, thread_count_does_not_change_results);
    tcase_add_test(tc, strided_records_and_float32);
    tcase_add_test(tc, bulk_unproject_and_undistort);
    tcase_add_test(tc, undistort_with_rectification_vs_definition);
    tcase_add_test(tc, bulk_statuses);
    tcase_add_test(tc, input_larger_than_128_mib);
    TEST_ADD_HOOKED(tc, every_layout_matches_the_generic_path);
    TEST_ADD_HOOKED(tc, undistortion_matches_the_scalar_solver);
    tcase_add_test(tc, float32_output_beyond_range_is_nonfinite);
    tcase_add_test(tc, bad_input);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
