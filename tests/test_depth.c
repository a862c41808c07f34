/* Depth rendering (camproj/depth.h) against a brute-force z-buffer over the same
 * projections, and its rules: ties, occlusion, U16 storage, limits, statuses, bad input. */
#include <stdbool.h>

#include "test_util.h"

#include "depth_test_util.h"

typedef struct reference {
    float depth[W * H];
    uint32_t index[W * H];
    uint32_t hits[W * H];
    size_t counts[CAMPROJ_POINT_STATUS_COUNT];
} reference;

/* Every point, every pixel of its footprint, in index order: the nearest float32 depth
 * wins, and a later point never takes a pixel from an equal one. */
static void brute_force(camproj_context *ctx, const camproj_camera *unbounded, const double *pts,
                        size_t n, const camproj_depth_options *o, reference *ref)
{
    double *uv = malloc(2 * n * sizeof *uv), *z = malloc(n * sizeof *z);
    unsigned char *st = malloc(n);
    ck_assert(uv && z && st);
    camproj_input_view in = camproj_input_packed(pts, n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs out = {camproj_output_packed(uv, n, 2, CAMPROJ_SCALAR_FLOAT64),
                                      camproj_output_packed(z, n, 1, CAMPROJ_SCALAR_FLOAT64),
                                      camproj_output_packed(st, n, 1, CAMPROJ_SCALAR_UINT8)};
    ck_assert_int_eq(camproj_project_points(ctx, unbounded, &in, &out, NULL), CAMPROJ_OK);
    const camproj_mat3 *R = &unbounded->extrinsics.R;
    const camproj_vec3 t = unbounded->extrinsics.t;
    double c[3];
    for (int j = 0; j < 3; j++)
        c[j] = -(R->m[0][j] * t.x + R->m[1][j] * t.y + R->m[2][j] * t.z);
    double max_depth = o->max_depth == 0.0 ? INFINITY : o->max_depth;
    int r = (int)o->splat_radius;
    for (int p = 0; p < W * H; p++) {
        ref->depth[p] = (float)o->empty_value;
        ref->index[p] = CAMPROJ_DEPTH_NO_POINT;
        ref->hits[p] = 0;
    }
    memset(ref->counts, 0, sizeof ref->counts);
    for (size_t i = 0; i < n; i++) {
        if (st[i] != CAMPROJ_POINT_OK) {
            ref->counts[st[i]]++;
            continue;
        }
        long iu = lround(floor(uv[2 * i] + 0.5)), iv = lround(floor(uv[2 * i + 1] + 0.5));
        if (iu + r < 0 || iu - r >= W || iv + r < 0 || iv - r >= H) {
            ref->counts[CAMPROJ_POINT_OUTSIDE_IMAGE]++;
            continue;
        }
        ref->counts[CAMPROJ_POINT_OK]++;
        double d = z[i];
        if (o->measure == CAMPROJ_DEPTH_RANGE) {
            double dx = pts[3 * i] - c[0], dy = pts[3 * i + 1] - c[1], dz = pts[3 * i + 2] - c[2];
            d = sqrt(dx * dx + dy * dy + dz * dz);
        }
        if (!(d >= o->min_depth && d <= max_depth) || (o->min_depth == 0.0 && d == 0.0))
            continue;
        float df = (float)d;
        for (long y = iv - r; y <= iv + r; y++)
            for (long x = iu - r; x <= iu + r; x++) {
                if (x < 0 || x >= W || y < 0 || y >= H)
                    continue;
                size_t p = (size_t)y * W + (size_t)x;
                ref->hits[p]++;
                if (ref->index[p] == CAMPROJ_DEPTH_NO_POINT || df < ref->depth[p]) {
                    ref->depth[p] = df;
                    ref->index[p] = (uint32_t)i;
                }
            }
    }
    free(uv);
    free(z);
    free(st);
}

START_TEST(matches_brute_force)
{
    const int lens = _i % 3;
    const size_t n = 20000;
    double *pts = test_cloud(n, 11u + (uint64_t)_i);
    camproj_camera cam = test_camera(lens, true), unbounded = test_camera(lens, false);
    static reference ref;
    static float depth[W * H];
    static uint32_t index[W * H], hits[W * H];
    camproj_depth_outputs out = {image_of(depth, CAMPROJ_PIXEL_F32, 4),
                                 image_of(index, CAMPROJ_PIXEL_U32, 4),
                                 image_of(hits, CAMPROJ_PIXEL_U32, 4)};
    camproj_input_view in = camproj_input_packed(pts, n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_context *one = cpu_context(1);
    for (int measure = 0; measure < 2; measure++)
        for (unsigned r = 0; r <= 3; r += 3)
            for (int limits = 0; limits < 2; limits++) {
                camproj_depth_options o = camproj_depth_options_default();
                o.measure = (camproj_depth_measure)measure;
                o.splat_radius = r;
                if (limits) {
                    o.min_depth = 1.0;
                    o.max_depth = 4.0;
                    o.empty_value = NAN;
                }
                brute_force(one, &unbounded, pts, n, &o, &ref);
                for (unsigned threads = 1; threads <= 2; threads++) {
                    camproj_context *ctx = cpu_context(threads);
                    camproj_point_counts counts;
                    ck_assert_int_eq(camproj_render_depth(ctx, &cam, &in, &o, &out, &counts),
                                     CAMPROJ_OK);
                    size_t filled = 0;
                    for (int p = 0; p < W * H; p++) {
                        ck_assert_msg(memcmp(&depth[p], &ref.depth[p], sizeof(float)) == 0,
                                      "lens %d measure %d radius %u: pixel %d depth %.9g, brute "
                                      "force %.9g",
                                      lens, measure, r, p, (double)depth[p], (double)ref.depth[p]);
                        ck_assert_uint_eq(index[p], ref.index[p]);
                        ck_assert_uint_eq(hits[p], ref.hits[p]);
                        filled += index[p] != CAMPROJ_DEPTH_NO_POINT;
                    }
                    ck_assert_uint_gt(filled, (size_t)(W * H) / (r ? 2 : 8));
                    for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++)
                        ck_assert_uint_eq(counts.counts[s], ref.counts[s]);
                    ck_assert_uint_gt(counts.counts[CAMPROJ_POINT_BEHIND_CAMERA], 0);
                    ck_assert_uint_gt(counts.counts[CAMPROJ_POINT_OUTSIDE_IMAGE], 0);
                    /* Depth alone (the narrow z-buffer; with radius 0 its compact records):
                     * the same depths. */
                    static float alone[W * H];
                    camproj_depth_outputs only = {image_of(alone, CAMPROJ_PIXEL_F32, 4), {0}, {0}};
                    ck_assert_int_eq(camproj_render_depth(ctx, &cam, &in, &o, &only, NULL),
                                     CAMPROJ_OK);
                    ck_assert(memcmp(alone, ref.depth, sizeof alone) == 0);
                    camproj_context_destroy(ctx);
                }
            }
    camproj_context_destroy(one);
    free(pts);
}
END_TEST

/* Enough points that the z-buffer's bins are flushed many times in one call (each flush
 * gathers at least 2^18 records), with and without an index image and a splat: still the
 * brute force's image. */
START_TEST(many_flushes_match_brute_force)
{
    const int lens = _i;
    const size_t n = 1200000;
    double *pts = test_cloud(n, 91u + (uint64_t)_i);
    camproj_camera cam = test_camera(lens, true), unbounded = test_camera(lens, false);
    static reference ref;
    static float depth[W * H], alone[W * H];
    static uint32_t index[W * H], hits[W * H];
    camproj_depth_outputs out = {image_of(depth, CAMPROJ_PIXEL_F32, 4),
                                 image_of(index, CAMPROJ_PIXEL_U32, 4),
                                 image_of(hits, CAMPROJ_PIXEL_U32, 4)};
    camproj_depth_outputs only = {image_of(alone, CAMPROJ_PIXEL_F32, 4), {0}, {0}};
    camproj_input_view in = camproj_input_packed(pts, n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_context *ctx = cpu_context(2);
    for (unsigned r = 0; r <= 2; r += 2) {
        camproj_depth_options o = camproj_depth_options_default();
        o.splat_radius = r;
        brute_force(ctx, &unbounded, pts, n, &o, &ref);
        CK_OK(camproj_render_depth(ctx, &cam, &in, &o, &out, NULL));
        CK_OK(camproj_render_depth(ctx, &cam, &in, &o, &only, NULL));
        ck_assert(memcmp(depth, ref.depth, sizeof depth) == 0);
        ck_assert(memcmp(alone, ref.depth, sizeof alone) == 0);
        ck_assert(memcmp(index, ref.index, sizeof index) == 0);
        ck_assert(memcmp(hits, ref.hits, sizeof hits) == 0);
    }
    camproj_context_destroy(ctx);
    free(pts);
}
END_TEST

/* The same point three times, and two points at one depth: the lowest index wins, at any
 * thread count, in whatever order the points come. */
START_TEST(ties_go_to_the_lowest_index)
{
    camproj_camera cam = test_camera(1, true);
    const size_t n = 30000; /* enough for the parallel path */
    double *pts = malloc(3 * n * sizeof *pts);
    ck_assert_ptr_nonnull(pts);
    for (size_t i = 0; i < n; i++) { /* one location in front of the camera, all alike */
        camproj_vec3 w;
        ck_assert_int_eq(camproj_camera_to_world(&cam.extrinsics, (camproj_vec3){0.1, 0.05, 2.0}, &w),
                         CAMPROJ_OK);
        pts[3 * i] = w.x, pts[3 * i + 1] = w.y, pts[3 * i + 2] = w.z;
    }
    static float depth[W * H];
    static uint32_t index[W * H], hits[W * H];
    camproj_depth_outputs out = {image_of(depth, CAMPROJ_PIXEL_F32, 4),
                                 image_of(index, CAMPROJ_PIXEL_U32, 4),
                                 image_of(hits, CAMPROJ_PIXEL_U32, 4)};
    for (unsigned threads = 1; threads <= 2; threads++) {
        camproj_context *ctx = cpu_context(threads);
        for (size_t first = 0; first < 3; first++) {
            camproj_input_view in = camproj_input_packed(pts + 3 * first, n - first, 3,
                                                         CAMPROJ_SCALAR_FLOAT64);
            ck_assert_int_eq(camproj_render_depth(ctx, &cam, &in, NULL, &out, NULL), CAMPROJ_OK);
            size_t written = 0;
            for (int p = 0; p < W * H; p++) {
                if (index[p] == CAMPROJ_DEPTH_NO_POINT)
                    continue;
                written++;
                ck_assert_uint_eq(index[p], 0);
                ck_assert_uint_eq(hits[p], n - first);
                ck_assert_float_eq_tol(depth[p], 2.0f, 1e-6f);
            }
            ck_assert_uint_eq(written, 1);
        }
        camproj_context_destroy(ctx);
    }
    free(pts);
}
END_TEST

/* A near plane over the left half of the view in front of a far plane over all of it: the
 * near one wins where both are, the far one elsewhere, and both count as hits. */
START_TEST(near_surface_hides_the_far_one)
{
    camproj_camera cam = test_camera(0, true);
    const int side = 400;
    size_t n = 2 * (size_t)side * (size_t)side;
    double *pts = malloc(3 * n * sizeof *pts);
    ck_assert_ptr_nonnull(pts);
    size_t k = 0;
    for (int plane = 0; plane < 2; plane++) {
        double z = plane == 0 ? 1.5 : 3.0;
        for (int a = 0; a < side; a++)
            for (int b = 0; b < side; b++) {
                /* camera-frame x in [-0.6, 0.6] z (the near plane: [-0.6, -0.05] z) */
                double fx = plane == 0 ? -0.6 + 0.55 * a / (side - 1) : -0.6 + 1.2 * a / (side - 1);
                camproj_vec3 q = {fx * z, (-0.45 + 0.9 * b / (side - 1)) * z, z}, w;
                ck_assert_int_eq(camproj_camera_to_world(&cam.extrinsics, q, &w), CAMPROJ_OK);
                pts[3 * k] = w.x, pts[3 * k + 1] = w.y, pts[3 * k + 2] = w.z;
                k++;
            }
    }
    static float depth[W * H];
    static uint32_t index[W * H], hits[W * H];
    camproj_depth_outputs out = {image_of(depth, CAMPROJ_PIXEL_F32, 4),
                                 image_of(index, CAMPROJ_PIXEL_U32, 4),
                                 image_of(hits, CAMPROJ_PIXEL_U32, 4)};
    camproj_context *ctx = cpu_context(2);
    camproj_input_view in = camproj_input_packed(pts, n, 3, CAMPROJ_SCALAR_FLOAT64);
    ck_assert_int_eq(camproj_render_depth(ctx, &cam, &in, NULL, &out, NULL), CAMPROJ_OK);
    /* Pixel columns well inside each region (u = 31.5 + 60 x). */
    for (int y = 6; y < H - 6; y++) {
        for (int x = 2; x < 26; x++) {
            ck_assert_float_eq_tol(depth[y * W + x], 1.5f, 1e-5f);
            ck_assert_uint_lt(index[y * W + x], (uint32_t)(side * side));
        }
        for (int x = 36; x < W - 2; x++) {
            ck_assert_float_eq_tol(depth[y * W + x], 3.0f, 1e-5f);
            ck_assert_uint_ge(index[y * W + x], (uint32_t)(side * side));
        }
    }
    camproj_context_destroy(ctx);
    free(pts);
}
END_TEST

/* U16: rounded units, a far point that does not fit leaves its pixel empty. */
START_TEST(u16_depth_images)
{
    camproj_camera cam = test_camera(0, true);
    camproj_vec3 q[3] = {{0.0, 0.0, 1.2345}, {10.0, 5.0, 70.0}, {-0.3, -0.2, 65.535}};
    double pts[9];
    for (int i = 0; i < 3; i++) {
        camproj_vec3 w;
        ck_assert_int_eq(camproj_camera_to_world(&cam.extrinsics, q[i], &w), CAMPROJ_OK);
        pts[3 * i] = w.x, pts[3 * i + 1] = w.y, pts[3 * i + 2] = w.z;
    }
    static uint16_t depth[W * H];
    static uint32_t index[W * H];
    camproj_depth_outputs out = {image_of(depth, CAMPROJ_PIXEL_U16, 2),
                                 image_of(index, CAMPROJ_PIXEL_U32, 4),
                                 {0}};
    camproj_depth_options o = camproj_depth_options_default();
    o.empty_value = 7;
    camproj_context *ctx = cpu_context(1);
    camproj_input_view in = camproj_input_packed(pts, 3, 3, CAMPROJ_SCALAR_FLOAT64);
    ck_assert_int_eq(camproj_render_depth(ctx, &cam, &in, &o, &out, NULL), CAMPROJ_OK);
    int seen[3] = {0, 0, 0};
    for (int p = 0; p < W * H; p++) {
        if (index[p] == CAMPROJ_DEPTH_NO_POINT) {
            ck_assert_uint_eq(depth[p], 7);
            continue;
        }
        ck_assert_uint_lt(index[p], 3);
        seen[index[p]]++;
        /* 1.2345 m is 1234.5 mm, up to float32 rounding of the depth: 1234 or 1235. */
        if (index[p] == 0)
            ck_assert(depth[p] == 1234 || depth[p] == 1235);
        if (index[p] == 2)
            ck_assert_uint_eq(depth[p], 65535);
    }
    ck_assert_int_eq(seen[0], 1);
    ck_assert_int_eq(seen[1], 0); /* 70 m does not fit in millimetres */
    ck_assert_int_eq(seen[2], 1);
    /* In centimetres 70 m fits. */
    o.units_per_metre = 100;
    ck_assert_int_eq(camproj_render_depth(ctx, &cam, &in, &o, &out, NULL), CAMPROJ_OK);
    int found = 0;
    for (int p = 0; p < W * H; p++)
        if (index[p] == 1) {
            ck_assert_uint_eq(depth[p], 7000);
            found++;
        }
    ck_assert_int_eq(found, 1);
    camproj_context_destroy(ctx);
}
END_TEST

/* Every refusal leaves the caller's images as they were. */
START_TEST(bad_input_writes_nothing)
{
    camproj_camera cam = test_camera(1, true);
    double pts[6] = {0, 0, 2, 0.1, 0.1, 3};
    camproj_input_view in = camproj_input_packed(pts, 2, 3, CAMPROJ_SCALAR_FLOAT64);
    static float depth[W * H];
    static uint32_t index[W * H], hits[W * H];
    static unsigned char small[W * H];
    memset(depth, 0xab, sizeof depth);
    memset(index, 0xab, sizeof index);
    memset(hits, 0xab, sizeof hits);
    const camproj_depth_outputs good = {image_of(depth, CAMPROJ_PIXEL_F32, 4),
                                        image_of(index, CAMPROJ_PIXEL_U32, 4),
                                        image_of(hits, CAMPROJ_PIXEL_U32, 4)};
    camproj_context *ctx = cpu_context(1);
    const camproj_status E = CAMPROJ_ERROR_INVALID_ARGUMENT;
    ck_assert_int_eq(camproj_render_depth(NULL, &cam, &in, NULL, &good, NULL), E);
    ck_assert_int_eq(camproj_render_depth(ctx, NULL, &in, NULL, &good, NULL), E);
    ck_assert_int_eq(camproj_render_depth(ctx, &cam, NULL, NULL, &good, NULL), E);
    ck_assert_int_eq(camproj_render_depth(ctx, &cam, &in, NULL, NULL, NULL), E);

    camproj_depth_outputs o = good;
    o.depth = image_of(small, CAMPROJ_PIXEL_U8, 1); /* not a depth type */
    ck_assert_int_eq(camproj_render_depth(ctx, &cam, &in, NULL, &o, NULL), E);
    o = good;
    o.depth.channels = 3;
    ck_assert_int_eq(camproj_render_depth(ctx, &cam, &in, NULL, &o, NULL), E);
    o = good;
    o.depth.type = CAMPROJ_PIXEL_U32;
    ck_assert_int_eq(camproj_render_depth(ctx, &cam, &in, NULL, &o, NULL), E);
    o = good;
    o.index.type = CAMPROJ_PIXEL_F32;
    ck_assert_int_eq(camproj_render_depth(ctx, &cam, &in, NULL, &o, NULL), E);
    o = good;
    o.hits.width = W - 1;
    ck_assert_int_eq(camproj_render_depth(ctx, &cam, &in, NULL, &o, NULL), E);
    o = good;
    o.depth.width = W - 1, o.index.width = W - 1, o.hits.width = W - 1;
    ck_assert_int_eq(camproj_render_depth(ctx, &cam, &in, NULL, &o, NULL), E); /* camera 64x48 */
    o = good;
    o.index.data = depth; /* shares the depth image's bytes */
    ck_assert_int_eq(camproj_render_depth(ctx, &cam, &in, NULL, &o, NULL), CAMPROJ_ERROR_BUFFER_OVERLAP);
    camproj_input_view inside = camproj_input_packed(depth, 2, 3, CAMPROJ_SCALAR_FLOAT32);
    ck_assert_int_eq(camproj_render_depth(ctx, &cam, &inside, NULL, &good, NULL),
                     CAMPROJ_ERROR_BUFFER_OVERLAP);

    camproj_depth_options bad[10];
    for (int i = 0; i < 10; i++)
        bad[i] = camproj_depth_options_default();
    bad[0].measure = (camproj_depth_measure)7;
    bad[1].min_depth = NAN;
    bad[2].min_depth = INFINITY;
    bad[3].max_depth = -1.0; /* below min_depth 0 */
    bad[4].max_depth = INFINITY;
    bad[5].splat_radius = 65;
    bad[6].units_per_metre = -1.0;
    bad[7].units_per_metre = NAN;
    bad[8].empty_value = 1e39; /* beyond float32 */
    bad[9].max_depth = NAN;
    for (int i = 0; i < 10; i++)
        ck_assert_msg(camproj_render_depth(ctx, &cam, &in, &bad[i], &good, NULL) == E,
                      "options %d accepted", i);
    /* More points than 32-bit indices can name: refused before any point is read (the
     * view's bytes past the first are never touched). */
    if (sizeof(size_t) > 4) {
        camproj_input_view huge = camproj_input_packed(pts, (size_t)UINT32_MAX, 3,
                                                       CAMPROJ_SCALAR_FLOAT64);
        ck_assert_int_eq(camproj_render_depth(ctx, &cam, &huge, NULL, &good, NULL), E);
        ck_assert_ptr_nonnull(strstr(camproj_last_error_message(), "32-bit indices"));
    }
    static uint16_t depth16[W * H];
    memset(depth16, 0xab, sizeof depth16);
    o = good;
    o.depth = image_of(depth16, CAMPROJ_PIXEL_U16, 2);
    camproj_depth_options u16 = camproj_depth_options_default();
    u16.empty_value = 1.5; /* not an integer */
    ck_assert_int_eq(camproj_render_depth(ctx, &cam, &in, &u16, &o, NULL), E);
    u16.empty_value = 65536;
    ck_assert_int_eq(camproj_render_depth(ctx, &cam, &in, &u16, &o, NULL), E);

    for (int p = 0; p < W * H; p++) {
        uint32_t d;
        memcpy(&d, &depth[p], sizeof d);
        ck_assert_uint_eq(d, 0xababababu);
        ck_assert_uint_eq(index[p], 0xababababu);
        ck_assert_uint_eq(hits[p], 0xababababu);
        ck_assert_uint_eq(depth16[p], 0xababu);
    }

    /* U32 images are refused where pixels are interpolated. */
    camproj_image_view src = image_of(index, CAMPROJ_PIXEL_U32, 4), dst = src;
    dst.data = hits;
    float mx[W * H], my[W * H];
    for (int p = 0; p < W * H; p++)
        mx[p] = (float)(p % W), my[p] = (float)(p / W);
    camproj_map_view map = {{0},
                            {mx, W, H, W * sizeof(float), 1, CAMPROJ_PIXEL_F32},
                            {my, W, H, W * sizeof(float), 1, CAMPROJ_PIXEL_F32}};
    ck_assert_int_eq(camproj_remap(ctx, &src, &map, &dst, NULL), E);
    camproj_context_destroy(ctx);
}
END_TEST

/* No points: every pixel is empty. */
START_TEST(no_points)
{
    camproj_camera cam = test_camera(0, true);
    static float depth[W * H];
    memset(depth, 0xab, sizeof depth);
    camproj_depth_outputs out = {image_of(depth, CAMPROJ_PIXEL_F32, 4), {0}, {0}};
    camproj_input_view in = camproj_input_packed(NULL, 0, 3, CAMPROJ_SCALAR_FLOAT32);
    camproj_context *ctx = cpu_context(1);
    camproj_depth_options o = camproj_depth_options_default();
    o.empty_value = -1;
    camproj_point_counts counts;
    ck_assert_int_eq(camproj_render_depth(ctx, &cam, &in, &o, &out, &counts), CAMPROJ_OK);
    for (int p = 0; p < W * H; p++)
        ck_assert_float_eq(depth[p], -1.0f);
    for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++)
        ck_assert_uint_eq(counts.counts[s], 0);
    camproj_context_destroy(ctx);
}
END_TEST

/* Resident points render as the same points passed in: the CPU backend reads its host
 * copy (float64, so the images are identical); points of another context are refused. */
START_TEST(resident_points_render_the_same)
{
    const size_t n = 20000;
    double *pts = test_cloud(n, 5u);
    camproj_camera cam = test_camera(1, true);
    camproj_context *ctx = cpu_context(2), *other = cpu_context(1);
    camproj_input_view in = camproj_input_packed(pts, n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_resident_points *res = NULL;
    CK_OK(camproj_resident_points_create(ctx, &in, &res));
    static float a[W * H], b[W * H];
    static uint32_t ia[W * H], ib[W * H];
    camproj_depth_outputs oa = {image_of(a, CAMPROJ_PIXEL_F32, 4), image_of(ia, CAMPROJ_PIXEL_U32, 4),
                                {0}};
    camproj_depth_outputs ob = {image_of(b, CAMPROJ_PIXEL_F32, 4), image_of(ib, CAMPROJ_PIXEL_U32, 4),
                                {0}};
    camproj_depth_options o = camproj_depth_options_default();
    o.splat_radius = 1;
    camproj_point_counts ca, cb;
    CK_OK(camproj_render_depth(ctx, &cam, &in, &o, &oa, &ca));
    CK_OK(camproj_render_depth_resident(ctx, &cam, res, &o, &ob, &cb));
    ck_assert_mem_eq(a, b, sizeof a);
    ck_assert_mem_eq(ia, ib, sizeof ia);
    /* Without an index image only depths are kept (a 32-bit z-buffer): the same depths. */
    static float c[W * H];
    camproj_depth_outputs oc = {image_of(c, CAMPROJ_PIXEL_F32, 4), {0}, {0}};
    CK_OK(camproj_render_depth(ctx, &cam, &in, &o, &oc, NULL));
    ck_assert_mem_eq(a, c, sizeof a);
    for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++)
        ck_assert_uint_eq(ca.counts[s], cb.counts[s]);
    CK_STATUS(camproj_render_depth_resident(other, &cam, res, &o, &ob, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_render_depth_resident(ctx, &cam, NULL, &o, &ob, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_depth_outputs wrong = ob;
    wrong.depth.width = W - 1;
    CK_STATUS(camproj_render_depth_resident(ctx, &cam, res, &o, &wrong, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_resident_points_destroy(res);
    camproj_context_destroy(other);
    camproj_context_destroy(ctx);
    free(pts);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("depth");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 300);
    tcase_add_loop_test(tc, matches_brute_force, 0, 3);
    tcase_add_loop_test(tc, many_flushes_match_brute_force, 0, 3);
    tcase_add_test(tc, ties_go_to_the_lowest_index);
    tcase_add_test(tc, near_surface_hides_the_far_one);
    tcase_add_test(tc, u16_depth_images);
    tcase_add_test(tc, bad_input_writes_nothing);
    tcase_add_test(tc, no_points);
    tcase_add_test(tc, resident_points_render_the_same);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
