/* Clouds against images: visibility (camproj/visibility.h), colour sampling
 * (camproj/colors.h) and depth images back to clouds (camproj/depth_cloud.h), each against
 * a reference built in the test from the library's own projection and remap, and their
 * bad input. */
#include <stdbool.h>

#include "depth_test_util.h"
#include "tolerances.h"

/* Two walls facing the camera: a near one at z = 1.5 covering the left of the view
 * (camera-frame x / z in [-0.6, -0.05]) and a far one at z = 3 covering all of it. The near
 * wall's points come first (side^2 of them). */
static double *two_walls(const camproj_camera *cam, int side, size_t *n)
{
    *n = 2 * (size_t)side * (size_t)side;
    double *pts = malloc(3 * *n * sizeof *pts);
    ck_assert_ptr_nonnull(pts);
    size_t k = 0;
    for (int wall = 0; wall < 2; wall++) {
        double z = wall == 0 ? 1.5 : 3.0;
        for (int a = 0; a < side; a++)
            for (int b = 0; b < side; b++) {
                double fx = wall == 0 ? -0.6 + 0.55 * a / (side - 1) : -0.6 + 1.2 * a / (side - 1);
                camproj_vec3 q = {fx * z, (-0.45 + 0.9 * b / (side - 1)) * z, z}, w;
                CK_OK(camproj_camera_to_world(&cam->extrinsics, q, &w));
                pts[3 * k] = w.x, pts[3 * k + 1] = w.y, pts[3 * k + 2] = w.z;
                k++;
            }
    }
    return pts;
}

/* The projections of `pts` through the camera without image bounds. */
typedef struct projected {
    double *uv, *z;
    unsigned char *status;
} projected;

static projected project_all(camproj_context *ctx, const camproj_camera *cam, const double *pts,
                             size_t n)
{
    camproj_camera unbounded = *cam;
    unbounded.image_width = unbounded.image_height = 0;
    projected p = {malloc(2 * n * sizeof(double)), malloc(n * sizeof(double)), malloc(n)};
    ck_assert(p.uv && p.z && p.status);
    camproj_input_view in = camproj_input_packed(pts, n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_projection_outputs out = {camproj_output_packed(p.uv, n, 2, CAMPROJ_SCALAR_FLOAT64),
                                      camproj_output_packed(p.z, n, 1, CAMPROJ_SCALAR_FLOAT64),
                                      camproj_output_packed(p.status, n, 1, CAMPROJ_SCALAR_UINT8)};
    CK_OK(camproj_project_points(ctx, &unbounded, &in, &out, NULL));
    return p;
}

static void projected_free(projected *p)
{
    free(p->uv);
    free(p->z);
    free(p->status);
}

/* The pixel of a projection, or false outside the W x H image. */
static bool pixel_of(const projected *p, size_t i, int *x, int *y)
{
    double fu = floor(p->uv[2 * i] + 0.5), fv = floor(p->uv[2 * i + 1] + 0.5);
    if (!(fu >= 0 && fu < W && fv >= 0 && fv < H))
        return false;
    *x = (int)fu, *y = (int)fv;
    return true;
}

START_TEST(near_wall_occludes_the_far_one)
{
    camproj_camera cam = test_camera(1, true);
    size_t n;
    double *pts = two_walls(&cam, 300, &n);
    camproj_context *ctx = cpu_context(2);
    camproj_input_view in = camproj_input_packed(pts, n, 3, CAMPROJ_SCALAR_FLOAT64);
    unsigned char *vis = malloc(n);
    ck_assert_ptr_nonnull(vis);
    camproj_output_view out = camproj_output_packed(vis, n, 1, CAMPROJ_SCALAR_UINT8);
    camproj_visibility_options o = camproj_visibility_options_default();
    o.tolerance = 0.05;
    camproj_point_counts counts;
    CK_OK(camproj_point_visibility(ctx, &cam, &in, NULL, &o, &out, &counts));
    projected p = project_all(ctx, &cam, pts, n);
    size_t seen[CAMPROJ_POINT_STATUS_COUNT] = {0}, occluded_far = 0, visible_far = 0;
    for (size_t i = 0; i < n; i++) {
        seen[vis[i]]++;
        int x, y;
        if (!pixel_of(&p, i, &x, &y)) {
            ck_assert_uint_eq(vis[i], CAMPROJ_POINT_OUTSIDE_IMAGE);
            continue;
        }
        if (i < n / 2) { /* the near wall is in front of everything */
            ck_assert_uint_eq(vis[i], CAMPROJ_POINT_OK);
        } else if (x >= 3 && x <= 24 && y >= 3 && y < H - 3) { /* behind the near wall */
            ck_assert_uint_eq(vis[i], CAMPROJ_POINT_OCCLUDED);
            occluded_far++;
        } else if (x >= 36) {
            ck_assert_uint_eq(vis[i], CAMPROJ_POINT_OK);
            visible_far++;
        }
    }
    ck_assert_uint_gt(occluded_far, 10000);
    ck_assert_uint_gt(visible_far, 10000);
    for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++)
        ck_assert_uint_eq(counts.counts[s], seen[s]);

    /* The same against a U16 image rendered beforehand: the millimetre rounding is part of
     * the tolerance, so the near wall stays visible without any tolerance of the caller's. */
    static uint16_t mm[W * H];
    camproj_depth_outputs dout = {image_of(mm, CAMPROJ_PIXEL_U16, 2), {0}, {0}};
    CK_OK(camproj_render_depth(ctx, &cam, &in, NULL, &dout, NULL));
    unsigned char *again = malloc(n);
    ck_assert_ptr_nonnull(again);
    camproj_output_view out2 = camproj_output_packed(again, n, 1, CAMPROJ_SCALAR_UINT8);
    camproj_visibility_options exact = camproj_visibility_options_default();
    CK_OK(camproj_point_visibility(ctx, &cam, &in, &dout.depth, &exact, &out2, NULL));
    for (size_t i = 0; i < n / 2; i++)
        if (vis[i] == CAMPROJ_POINT_OK)
            ck_assert_uint_eq(again[i], CAMPROJ_POINT_OK);
    for (size_t i = n / 2; i < n; i++)
        if (vis[i] == CAMPROJ_POINT_OCCLUDED)
            ck_assert_uint_eq(again[i], CAMPROJ_POINT_OCCLUDED);
    projected_free(&p);
    free(again);
    free(vis);
    free(pts);
    camproj_context_destroy(ctx);
}
END_TEST

/* A random cloud against its own depth image, for every lens and both measures: each
 * point is occluded exactly when its float32 depth is behind its pixel's by more than the
 * tolerance, and every pixel's winner is visible without any tolerance. */
START_TEST(visibility_matches_reference)
{
    const int lens = _i;
    const size_t n = 30000;
    double *pts = test_cloud(n, 77u + (uint64_t)lens);
    camproj_camera cam = test_camera(lens, true);
    camproj_context *ctx = cpu_context(2);
    camproj_input_view in = camproj_input_packed(pts, n, 3, CAMPROJ_SCALAR_FLOAT64);
    projected p = project_all(ctx, &cam, pts, n);
    const camproj_mat3 *R = &cam.extrinsics.R;
    const camproj_vec3 t = cam.extrinsics.t;
    double c[3];
    for (int j = 0; j < 3; j++)
        c[j] = -(R->m[0][j] * t.x + R->m[1][j] * t.y + R->m[2][j] * t.z);
    unsigned char *vis = malloc(n);
    ck_assert_ptr_nonnull(vis);
    for (int measure = 0; measure < 2; measure++) {
        static float depth[W * H];
        static uint32_t index[W * H];
        camproj_depth_options d = camproj_depth_options_default();
        d.measure = (camproj_depth_measure)measure;
        d.empty_value = NAN;
        camproj_depth_outputs dout = {image_of(depth, CAMPROJ_PIXEL_F32, 4),
                                      image_of(index, CAMPROJ_PIXEL_U32, 4), {0}};
        CK_OK(camproj_render_depth(ctx, &cam, &in, &d, &dout, NULL));
        for (int tol = 0; tol < 2; tol++) {
            camproj_visibility_options o = camproj_visibility_options_default();
            o.depth = d;
            o.tolerance = tol ? 0.02 : 0.0;
            o.relative_tolerance = tol ? 0.01 : 0.0;
            camproj_output_view out = camproj_output_packed(vis, n, 1, CAMPROJ_SCALAR_UINT8);
            CK_OK(camproj_point_visibility(ctx, &cam, &in, tol ? &dout.depth : NULL, &o, &out,
                                           NULL));
            size_t occluded = 0;
            for (size_t i = 0; i < n; i++) {
                int x, y;
                if (p.status[i] != CAMPROJ_POINT_OK) {
                    ck_assert_uint_eq(vis[i], p.status[i]);
                    continue;
                }
                if (!pixel_of(&p, i, &x, &y)) {
                    ck_assert_uint_eq(vis[i], CAMPROJ_POINT_OUTSIDE_IMAGE);
                    continue;
                }
                double di = p.z[i];
                if (measure == CAMPROJ_DEPTH_RANGE) {
                    double dx = pts[3 * i] - c[0], dy = pts[3 * i + 1] - c[1],
                           dz = pts[3 * i + 2] - c[2];
                    di = sqrt(dx * dx + dy * dy + dz * dz);
                }
                float surface = depth[y * W + x];
                bool behind = !isnan(surface) &&
                              (double)(float)di > (double)surface + o.tolerance +
                                                      o.relative_tolerance * fabs(surface);
                ck_assert_uint_eq(vis[i], behind ? CAMPROJ_POINT_OCCLUDED : CAMPROJ_POINT_OK);
                occluded += behind;
                if (index[y * W + x] == i)
                    ck_assert_uint_eq(vis[i], CAMPROJ_POINT_OK);
            }
            ck_assert_uint_gt(occluded, n / 10);
        }
    }
    projected_free(&p);
    free(vis);
    free(pts);
    camproj_context_destroy(ctx);
}
END_TEST

/* Colours are camproj_remap() at the points' projections (as float32), bit for bit, for
 * every pixel type, channel count, interpolation and border rule. */
START_TEST(colors_are_remap_at_the_projections)
{
    static const camproj_pixel_type types[3] = {CAMPROJ_PIXEL_U8, CAMPROJ_PIXEL_U16,
                                                CAMPROJ_PIXEL_F32};
    static const unsigned channels[3] = {1, 3, 4};
    const camproj_pixel_type type = types[_i / 3];
    const unsigned cn = channels[_i % 3];
    const size_t scalar = type == CAMPROJ_PIXEL_U8 ? 1 : (type == CAMPROJ_PIXEL_U16 ? 2 : 4);
    const size_t pixel = cn * scalar, n = 5000;
    unsigned char *img = malloc(W * H * pixel);
    ck_assert_ptr_nonnull(img);
    test_rng rng = {5u + (uint64_t)_i};
    for (size_t k = 0; k < W * H * cn; k++) {
        double v = rng_uniform(&rng, 0.0, type == CAMPROJ_PIXEL_U16 ? 65535.0 : 255.0);
        if (type == CAMPROJ_PIXEL_U8)
            img[k] = (unsigned char)v;
        else if (type == CAMPROJ_PIXEL_U16) {
            uint16_t u = (uint16_t)v;
            memcpy(img + 2 * k, &u, 2);
        } else {
            float f = (float)v;
            memcpy(img + 4 * k, &f, 4);
        }
    }
    camproj_image_view image = {img, W, H, W * pixel, cn, type};
    double *pts = test_cloud(n, 9u);
    camproj_camera cam = test_camera(2, true);
    camproj_context *ctx = cpu_context(2);
    camproj_input_view in = camproj_input_packed(pts, n, 3, CAMPROJ_SCALAR_FLOAT64);
    projected p = project_all(ctx, &cam, pts, n);
    /* The reference: a map of n x 1 entries, the projections of the points in the image. */
    float *map = malloc(2 * n * sizeof(float));
    unsigned char *ref = malloc(n * pixel), *values = malloc(n * (pixel + 3));
    unsigned char *st = malloc(n);
    ck_assert(map && ref && values && st);
    for (size_t i = 0; i < n; i++) {
        int x, y;
        bool in_image = p.status[i] == CAMPROJ_POINT_OK && pixel_of(&p, i, &x, &y);
        map[2 * i] = in_image ? (float)p.uv[2 * i] : NAN;
        map[2 * i + 1] = in_image ? (float)p.uv[2 * i + 1] : NAN;
    }
    camproj_map_view mv = {{map, (uint32_t)n, 1, 2 * n * sizeof(float), 2, CAMPROJ_PIXEL_F32},
                           {0},
                           {0}};
    for (int interp = 0; interp < 3; interp++)
        for (int border = 0; border < 3; border++) {
            camproj_color_options o = camproj_color_options_default();
            o.sampling.interpolation = (camproj_interpolation)interp;
            o.sampling.border = (camproj_border)border;
            for (int ch = 0; ch < 4; ch++)
                o.sampling.border_value[ch] = 17.0 + ch;
            /* Strided values (3 bytes of padding per point), prefilled: TRANSPARENT keeps
             * the prefill where taps leave the image. */
            memset(values, 0x5a, n * (pixel + 3));
            memset(ref, 0x5a, n * pixel);
            camproj_image_view rv = {ref, (uint32_t)n, 1, n * pixel, cn, type};
            CK_OK(camproj_remap(ctx, &image, &mv, &rv, &o.sampling));
            camproj_color_outputs out = {values, n, pixel + 3,
                                         camproj_output_packed(st, n, 1, CAMPROJ_SCALAR_UINT8)};
            camproj_point_counts counts;
            CK_OK(camproj_sample_colors(ctx, &cam, &in, &image, &o, &out, &counts));
            size_t sampled = 0;
            for (size_t i = 0; i < n; i++) {
                const unsigned char *v = values + i * (pixel + 3);
                if (isnan(map[2 * i])) {
                    ck_assert_uint_ne(st[i], CAMPROJ_POINT_OK);
                    unsigned char zero[16] = {0};
                    if (type == CAMPROJ_PIXEL_F32) {
                        float f;
                        memcpy(&f, v, 4);
                        ck_assert(isnan(f));
                    } else {
                        ck_assert_mem_eq(v, zero, pixel);
                    }
                    continue;
                }
                ck_assert_uint_eq(st[i], CAMPROJ_POINT_OK);
                ck_assert_mem_eq(v, ref + i * pixel, pixel);
                ck_assert_uint_eq(v[pixel], 0x5a); /* the padding is the caller's */
                sampled++;
            }
            ck_assert_uint_eq(counts.counts[CAMPROJ_POINT_OK], sampled);
            ck_assert_uint_gt(sampled, n / 2);
        }
    projected_free(&p);
    free(map);
    free(ref);
    free(values);
    free(st);
    free(img);
    free(pts);
    camproj_context_destroy(ctx);
}
END_TEST

/* Occlusion-aware colours: the far wall's hidden points take no colour from the near one. */
START_TEST(colors_skip_occluded_points)
{
    camproj_camera cam = test_camera(0, true);
    size_t n;
    double *pts = two_walls(&cam, 200, &n);
    static unsigned char gray[W * H];
    for (int k = 0; k < W * H; k++)
        gray[k] = (unsigned char)(k % 250 + 1);
    camproj_image_view image = {gray, W, H, W, 1, CAMPROJ_PIXEL_U8};
    camproj_context *ctx = cpu_context(2);
    camproj_input_view in = camproj_input_packed(pts, n, 3, CAMPROJ_SCALAR_FLOAT64);
    unsigned char *values = malloc(n), *st = malloc(n), *vis = malloc(n);
    ck_assert(values && st && vis);
    camproj_color_options o = camproj_color_options_default();
    o.sampling.interpolation = CAMPROJ_INTERPOLATION_NEAREST;
    o.occlusion_aware = true;
    o.visibility.tolerance = 0.05;
    camproj_color_outputs out = {values, n, 1,
                                 camproj_output_packed(st, n, 1, CAMPROJ_SCALAR_UINT8)};
    CK_OK(camproj_sample_colors(ctx, &cam, &in, &image, &o, &out, NULL));
    camproj_output_view vout = camproj_output_packed(vis, n, 1, CAMPROJ_SCALAR_UINT8);
    CK_OK(camproj_point_visibility(ctx, &cam, &in, NULL, &o.visibility, &vout, NULL));
    projected p = project_all(ctx, &cam, pts, n);
    size_t occluded = 0;
    for (size_t i = 0; i < n; i++) {
        ck_assert_uint_eq(st[i], vis[i]);
        int x, y;
        if (st[i] == CAMPROJ_POINT_OK) {
            ck_assert(pixel_of(&p, i, &x, &y));
            /* Nearest sampling is remap's: the float position rounded half to even (a
             * point half-way between pixels may sample the other one). */
            x = (int)nearbyintf((float)p.uv[2 * i]), y = (int)nearbyintf((float)p.uv[2 * i + 1]);
            ck_assert_uint_eq(values[i], gray[y * W + x]);
        } else {
            ck_assert_uint_eq(values[i], 0);
            occluded += st[i] == CAMPROJ_POINT_OCCLUDED;
        }
    }
    ck_assert_uint_gt(occluded, n / 8);
    projected_free(&p);
    free(values);
    free(st);
    free(vis);
    free(pts);
    camproj_context_destroy(ctx);
}
END_TEST

/* Depth -> cloud -> depth: the points come back at the pixel centres with the image's
 * depths, and rendering them gives the same image, for every lens and both measures. */
START_TEST(depth_cloud_round_trip)
{
    const int lens = _i;
    camproj_camera cam = test_camera(lens, true);
    camproj_context *ctx = cpu_context(2);
    static float depth[W * H], again[W * H];
    test_rng rng = {31u};
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++)
            depth[y * W + x] = (x + y) % 11 == 0 ? 0.0f : (float)rng_uniform(&rng, 0.5, 8.0);
    for (int measure = 0; measure < 2; measure++)
        for (int frame = 0; frame < 2; frame++) {
            camproj_depth_rays *rays = NULL;
            camproj_depth_rays_options ro = camproj_depth_rays_options_default();
            ro.measure = (camproj_depth_measure)measure;
            CK_OK(camproj_depth_rays_create(ctx, &cam, &ro, &rays));
            uint32_t rw, rh;
            camproj_depth_rays_get_size(rays, &rw, &rh);
            ck_assert_uint_eq(rw, W);
            ck_assert_uint_eq(rh, H);
            static double pts[W * H * 3];
            static unsigned char st[W * H];
            camproj_cloud_options o = camproj_cloud_options_default();
            o.frame = (camproj_cloud_frame)frame;
            camproj_cloud_outputs out = {
                camproj_output_packed(pts, W * H, 3, CAMPROJ_SCALAR_FLOAT64),
                camproj_output_packed(st, W * H, 1, CAMPROJ_SCALAR_UINT8), NULL, 0, 0};
            camproj_image_view dv = image_of(depth, CAMPROJ_PIXEL_F32, 4);
            camproj_point_counts counts;
            CK_OK(camproj_depth_to_points(ctx, rays, &dv, NULL, &o, &out, &counts));
            size_t valid = 0;
            for (int k = 0; k < W * H; k++) {
                if (depth[k] == 0.0f) {
                    ck_assert_uint_eq(st[k], CAMPROJ_POINT_NO_DEPTH);
                    ck_assert(isnan(pts[3 * k]));
                } else {
                    ck_assert_uint_eq(st[k], CAMPROJ_POINT_OK);
                    valid++;
                }
            }
            ck_assert_uint_eq(counts.counts[CAMPROJ_POINT_OK], valid);
            ck_assert_uint_eq(counts.counts[CAMPROJ_POINT_NO_DEPTH], (size_t)W * H - valid);
            /* Back through the camera (the world frame) or an identity pose. */
            camproj_camera back = cam;
            if (frame == CAMPROJ_FRAME_CAMERA)
                back.extrinsics = (camproj_extrinsics){{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}},
                                                       {0, 0, 0}};
            camproj_input_view in = camproj_input_packed(pts, W * H, 3, CAMPROJ_SCALAR_FLOAT64);
            projected p = project_all(ctx, &back, pts, W * H);
            err_stats e = err_begin("pixel centre");
            for (int k = 0; k < W * H; k++)
                if (st[k] == CAMPROJ_POINT_OK) {
                    ck_assert_uint_eq(p.status[k], CAMPROJ_POINT_OK);
                    err_add(&e, hypot(p.uv[2 * k] - k % W, p.uv[2 * k + 1] - k / W));
                }
            ERR_CHECK(e, TOL_DEPTH_CLOUD_PX);
            camproj_depth_options d = camproj_depth_options_default();
            d.measure = (camproj_depth_measure)measure;
            camproj_depth_outputs dout = {image_of(again, CAMPROJ_PIXEL_F32, 4), {0}, {0}};
            CK_OK(camproj_render_depth(ctx, &back, &in, &d, &dout, NULL));
            for (int k = 0; k < W * H; k++)
                if (depth[k] == 0.0f)
                    ck_assert_float_eq(again[k], 0.0f);
                else
                    ck_assert_float_eq_tol(again[k], depth[k],
                                           (float)TOL_DEPTH_CLOUD_DEPTH_RELATIVE * depth[k]);
            projected_free(&p);
            camproj_depth_rays_destroy(rays);
        }
    camproj_context_destroy(ctx);
}
END_TEST

/* U16 millimetres with colours: empty pixels are NO_DEPTH with no colour, others take the
 * aligned image's pixel; points can land in the caller's records. */
START_TEST(depth_cloud_u16_with_colors)
{
    camproj_camera cam = test_camera(1, true);
    camproj_context *ctx = cpu_context(1);
    static uint16_t mm[W * H];
    static unsigned char rgb[W * H * 3];
    for (int k = 0; k < W * H; k++) {
        mm[k] = k % 7 == 0 ? 0 : (uint16_t)(1000 + k);
        for (int c = 0; c < 3; c++)
            rgb[3 * k + c] = (unsigned char)(k * 3 + c);
    }
    camproj_depth_rays *rays = NULL;
    CK_OK(camproj_depth_rays_create(ctx, &cam, NULL, &rays));
    typedef struct record {
        float x, y, z;
        unsigned char r, g, b, a;
    } record;
    static record rec[W * H];
    memset(rec, 0xee, sizeof rec);
    camproj_cloud_outputs out = {{&rec[0].x, W * H, sizeof(record), CAMPROJ_SCALAR_FLOAT32},
                                 {0},
                                 &rec[0].r,
                                 W * H,
                                 sizeof(record)};
    camproj_image_view dv = image_of(mm, CAMPROJ_PIXEL_U16, 2);
    camproj_image_view cv = {rgb, W, H, W * 3, 3, CAMPROJ_PIXEL_U8};
    camproj_cloud_options o = camproj_cloud_options_default();
    o.frame = CAMPROJ_FRAME_CAMERA;
    CK_OK(camproj_depth_to_points(ctx, rays, &dv, &cv, &o, &out, NULL));
    for (int k = 0; k < W * H; k++) {
        ck_assert_uint_eq(rec[k].a, 0xee);
        if (mm[k] == 0) {
            ck_assert(isnan(rec[k].x));
            ck_assert(rec[k].r == 0 && rec[k].g == 0 && rec[k].b == 0);
        } else {
            ck_assert_float_eq_tol(rec[k].z, mm[k] / 1000.0f, 1e-6f);
            ck_assert_mem_eq(&rec[k].r, rgb + 3 * k, 3);
        }
    }
    camproj_depth_rays_destroy(rays);
    camproj_context_destroy(ctx);
}
END_TEST

/* Every layout of the points (packed and aligned: the vectorised blocks; at an odd address
 * or strided: element by element) gives the same statuses, and the same values in the same
 * type, in both frames, for F32 depths with every kind of empty pixel and for U16 depths
 * with a scale that puts some points beyond float32 (whole blocks, and blocks mixing
 * points that fit with points that do not) or beyond float64. Each value is the double
 * product of the depth and the ray (read with a unit depth) rounded once. */
static void cloud_in(camproj_context *ctx, const camproj_depth_rays *rays,
                     const camproj_image_view *dv, const camproj_cloud_options *o,
                     camproj_scalar_type type, size_t stride, size_t offset, double *values,
                     unsigned char *status, camproj_point_counts *counts)
{
    const size_t n = (size_t)W * H, size = type == CAMPROJ_SCALAR_FLOAT32 ? 4 : 8;
    unsigned char *buf = malloc(n * stride + offset);
    ck_assert_ptr_nonnull(buf);
    memset(buf, 0x5a, n * stride + offset);
    camproj_cloud_outputs out = {{buf + offset, n, stride, type},
                                 camproj_output_packed(status, n, 1, CAMPROJ_SCALAR_UINT8), NULL,
                                 0, 0};
    CK_OK(camproj_depth_to_points(ctx, rays, dv, NULL, o, &out, counts));
    for (size_t k = 0; k < n; k++)
        for (size_t c = 0; c < 3; c++) {
            const unsigned char *at = buf + offset + k * stride + c * size;
            if (type == CAMPROJ_SCALAR_FLOAT32) {
                float f;
                memcpy(&f, at, 4);
                values[3 * k + c] = f;
            } else {
                memcpy(&values[3 * k + c], at, 8);
            }
        }
    free(buf);
}

START_TEST(depth_cloud_layouts_agree)
{
    camproj_camera cam = test_camera(1, true);
    camproj_context *ctx = cpu_context(2);
    const size_t n = (size_t)W * H;
    camproj_depth_rays *rays = NULL;
    CK_OK(camproj_depth_rays_create(ctx, &cam, NULL, &rays));
    static float f32[W * H];
    static uint16_t u16[W * H];
    for (size_t k = 0; k < n; k++) {
        static const float odd[] = {0.0f, NAN, -1.0f, INFINITY, 5.0f};
        f32[k] = k % 13 < 5 ? odd[k % 13] : 0.25f + (float)k * 0.001f;
        /* Rows 0-15 scale to 1e37 per unit (beyond float32 from about 34 units), rows 16-31
         * all beyond it, rows 32-47 all within. */
        const size_t y = k / W;
        u16[k] = (uint16_t)(k % 17 == 0 ? 0 : y < 16 ? 1 + k % 64 : y < 32 ? 1000 + k : 1 + k % 20);
    }
    /* The rays, as points of a unit depth in the camera frame. */
    static float ones[W * H];
    for (size_t k = 0; k < n; k++)
        ones[k] = 1.0f;
    static double ray[3 * W * H], want[3 * W * H], got[3 * W * H];
    static float narrow[3 * W * H];
    static unsigned char ray_status[W * H], st_want[W * H], st_got[W * H];
    camproj_cloud_options camera_frame = camproj_cloud_options_default();
    camera_frame.frame = CAMPROJ_FRAME_CAMERA;
    camproj_image_view unit = image_of(ones, CAMPROJ_PIXEL_F32, 4);
    cloud_in(ctx, rays, &unit, &camera_frame, CAMPROJ_SCALAR_FLOAT64, 24, 0, ray, ray_status, NULL);
    camproj_extrinsics pose = cam.extrinsics;
    for (int image = 0; image < 3; image++)
        for (int frame = 0; frame < 2; frame++) {
            camproj_cloud_options o = camproj_cloud_options_default();
            o.frame = (camproj_cloud_frame)frame;
            camproj_image_view dv = image_of(f32, CAMPROJ_PIXEL_F32, 4);
            if (image == 0) {
                o.empty_value = 5.0;
            } else {
                dv = image_of(u16, CAMPROJ_PIXEL_U16, 2);
                /* 1e37 metres per unit, beyond float32 from 35 units; or 1e305, beyond
                 * float32 always, and beyond float64 from 1798 units (an empty pixel, as
                 * an infinite depth), so that no block can be vectorised. */
                o.units_per_metre = image == 1 ? 1e-37 : 1e-305;
            }
            for (int t = 0; t < 2; t++) {
                const camproj_scalar_type type = t ? CAMPROJ_SCALAR_FLOAT64 : CAMPROJ_SCALAR_FLOAT32;
                const size_t size = t ? 8 : 4;
                const double limit = t ? DBL_MAX : (double)FLT_MAX;
                /* The reference: the depth times the ray in double, then the pose. */
                size_t beyond = 0;
                for (size_t k = 0; k < n; k++) {
                    double d;
                    if (image == 0)
                        d = f32[k] == 5.0f ? 0.0 : f32[k];
                    else
                        d = u16[k] * (1.0 / o.units_per_metre);
                    double q[3] = {d * ray[3 * k], d * ray[3 * k + 1], d * ray[3 * k + 2]};
                    if (frame == CAMPROJ_FRAME_WORLD) { /* R^T (q - t), beyond range too */
                        const double a[3] = {q[0] - pose.t.x, q[1] - pose.t.y, q[2] - pose.t.z};
                        for (int c = 0; c < 3; c++)
                            q[c] = pose.R.m[0][c] * a[0] + pose.R.m[1][c] * a[1] +
                                   pose.R.m[2][c] * a[2] + 0.0;
                    }
                    const bool has = d > 0.0 && d < INFINITY;
                    const bool fits = fabs(q[0]) <= limit && fabs(q[1]) <= limit && fabs(q[2]) <= limit;
                    st_want[k] = ray_status[k] != CAMPROJ_POINT_OK ? ray_status[k]
                                 : !has                            ? CAMPROJ_POINT_NO_DEPTH
                                 : !fits                           ? CAMPROJ_POINT_NONFINITE
                                                                   : CAMPROJ_POINT_OK;
                    beyond += has && !fits;
                    /* Rounded through a float array: GCC 12 at -O3 vectorises a select
                     * between q and (double)(float)q in this loop without the rounding. */
                    for (size_t c = 0; c < 3; c++) {
                        narrow[3 * k + c] = (float)q[c];
                        want[3 * k + c] = st_want[k] != CAMPROJ_POINT_OK ? NAN : q[c];
                    }
                }
                if (t == 0)
                    for (size_t k = 0; k < 3 * n; k++)
                        want[k] = isnan(want[k]) ? want[k] : (double)narrow[k];
                if (image > 0 && t == 0)
                    ck_assert_uint_gt(beyond, n / 4);
                /* Packed and aligned, packed at an odd address, strided. */
                const size_t strides[3] = {3 * size, 3 * size, 3 * size + 4};
                const size_t offsets[3] = {0, 1, 0};
                for (int layout = 0; layout < 3; layout++) {
                    camproj_point_counts counts;
                    cloud_in(ctx, rays, &dv, &o, type, strides[layout], offsets[layout], got,
                             st_got, &counts);
                    size_t tally[CAMPROJ_POINT_STATUS_COUNT] = {0};
                    for (size_t k = 0; k < n; k++) {
                        tally[st_want[k]]++;
                        ck_assert_msg(st_got[k] == st_want[k],
                                      "image %d frame %d type %d layout %d pixel %zu: status %u, "
                                      "want %u",
                                      image, frame, t, layout, k, st_got[k], st_want[k]);
                        for (size_t c = 0; c < 3; c++)
                            ck_assert_msg(st_want[k] == CAMPROJ_POINT_OK
                                              ? got[3 * k + c] == want[3 * k + c]
                                              : isnan(got[3 * k + c]),
                                          "image %d frame %d type %d layout %d pixel %zu: %.17g, "
                                          "want %.17g",
                                          image, frame, t, layout, k, got[3 * k + c],
                                          want[3 * k + c]);
                    }
                    for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++)
                        ck_assert_uint_eq(counts.counts[s], tally[s]);
                }
            }
        }
    camproj_depth_rays_destroy(rays);
    camproj_context_destroy(ctx);
}
END_TEST

/* The API layer's own loops (the z-buffer's keys, visibility, colour maps, depth to cloud)
 * run at the CPU backend's SIMD level (host/simd.h): every level gives the same
 * bytes and counts as the widest, on every lens, for each product. */
typedef struct products {
    float depth[W * H], narrow[W * H];
    uint32_t index[W * H], hits[W * H];
    unsigned char visible[4000], colors[3 * 4000], color_status[4000];
    float cloud[3 * W * H];
    unsigned char cloud_status[W * H];
    camproj_point_counts counts[5];
} products;

static void all_products(camproj_context *ctx, const camproj_camera *cam, const double *pts,
                         size_t n, products *out)
{
    camproj_input_view in = camproj_input_packed(pts, n, 3, CAMPROJ_SCALAR_FLOAT64);
    camproj_depth_options d = camproj_depth_options_default();
    d.splat_radius = 1;
    camproj_depth_outputs dout = {image_of(out->depth, CAMPROJ_PIXEL_F32, 4),
                                  image_of(out->index, CAMPROJ_PIXEL_U32, 4),
                                  image_of(out->hits, CAMPROJ_PIXEL_U32, 4)};
    CK_OK(camproj_render_depth(ctx, cam, &in, &d, &dout, &out->counts[0]));
    /* Depth only, one pixel a point: the compact records. */
    camproj_depth_outputs nout = {image_of(out->narrow, CAMPROJ_PIXEL_F32, 4), {0}, {0}};
    CK_OK(camproj_render_depth(ctx, cam, &in, NULL, &nout, &out->counts[1]));
    camproj_visibility_options v = camproj_visibility_options_default();
    v.relative_tolerance = 0.01;
    camproj_output_view vout = camproj_output_packed(out->visible, n, 1, CAMPROJ_SCALAR_UINT8);
    CK_OK(camproj_point_visibility(ctx, cam, &in, NULL, &v, &vout, &out->counts[2]));
    static unsigned char photo[W * H * 3];
    for (size_t k = 0; k < sizeof photo; k++)
        photo[k] = (unsigned char)(k * 7 + k / 97);
    camproj_image_view pv = {photo, W, H, W * 3, 3, CAMPROJ_PIXEL_U8};
    camproj_color_options c = camproj_color_options_default();
    c.occlusion_aware = 1;
    camproj_color_outputs cout = {out->colors, n, 3,
                                  camproj_output_packed(out->color_status, n, 1,
                                                        CAMPROJ_SCALAR_UINT8)};
    CK_OK(camproj_sample_colors(ctx, cam, &in, &pv, &c, &cout, &out->counts[3]));
    camproj_depth_rays *rays = NULL;
    CK_OK(camproj_depth_rays_create(ctx, cam, NULL, &rays));
    camproj_cloud_options o = camproj_cloud_options_default();
    camproj_cloud_outputs pout = {
        camproj_output_packed(out->cloud, (size_t)W * H, 3, CAMPROJ_SCALAR_FLOAT32),
        camproj_output_packed(out->cloud_status, (size_t)W * H, 1, CAMPROJ_SCALAR_UINT8),
        NULL, 0, 0};
    camproj_image_view dv = image_of(out->depth, CAMPROJ_PIXEL_F32, 4);
    CK_OK(camproj_depth_to_points(ctx, rays, &dv, NULL, &o, &pout, &out->counts[4]));
    camproj_depth_rays_destroy(rays);
}

START_TEST(host_loops_agree_at_every_simd_level)
{
    camproj_camera cam = test_camera(_i, true);
    const size_t n = 4000;
    double *pts = test_cloud(n, 77 + (uint64_t)_i);
    camproj_context *ctx = cpu_context(2);
    products *widest = malloc(sizeof *widest), *level = malloc(sizeof *level);
    ck_assert(widest && level);
    memset(widest, 0, sizeof *widest);
    all_products(ctx, &cam, pts, n, widest);
    static const char *const levels[] = {"baseline", "sse4.2", "avx2"};
    for (int lv = 0; lv < 3; lv++) {
        memset(level, 0, sizeof *level);
        setenv("CAMPROJ_CPU_SIMD", levels[lv], 1);
        all_products(ctx, &cam, pts, n, level);
        unsetenv("CAMPROJ_CPU_SIMD");
        ck_assert_msg(memcmp(widest, level, sizeof *level) == 0,
                      "the products at %s differ from the widest level's", levels[lv]);
    }
    size_t filled = 0;
    for (size_t p = 0; p < (size_t)W * H; p++)
        filled += widest->index[p] != CAMPROJ_DEPTH_NO_POINT;
    ck_assert_uint_gt(filled, 100);
    ck_assert_uint_gt(widest->counts[2].counts[CAMPROJ_POINT_OCCLUDED], 0);
    free(widest);
    free(level);
    free(pts);
    camproj_context_destroy(ctx);
}
END_TEST

START_TEST(bad_input_writes_nothing)
{
    camproj_camera cam = test_camera(0, true), unsized = test_camera(0, false);
    camproj_context *ctx = cpu_context(1);
    double pts[3 * 4] = {0, 0, 2, 0.1, 0, 2, 0, 0.1, 3, 0, 0, 4};
    camproj_input_view in = camproj_input_packed(pts, 4, 3, CAMPROJ_SCALAR_FLOAT64);
    unsigned char st[8];
    memset(st, 0x77, sizeof st);
    camproj_output_view out = camproj_output_packed(st, 4, 1, CAMPROJ_SCALAR_UINT8);
    static float depth[W * H], small[4];
    camproj_image_view dv = image_of(depth, CAMPROJ_PIXEL_F32, 4);
    camproj_image_view sv = {small, 2, 2, 8, 1, CAMPROJ_PIXEL_F32};
    camproj_visibility_options o = camproj_visibility_options_default();

    /* visibility */
    CK_STATUS(camproj_point_visibility(ctx, &cam, &in, NULL, &o, NULL, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_point_visibility(ctx, &unsized, &in, NULL, &o, &out, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_point_visibility(ctx, &cam, &in, &sv, &o, &out, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    o.tolerance = -1.0;
    CK_STATUS(camproj_point_visibility(ctx, &cam, &in, &dv, &o, &out, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    o.tolerance = 0.0, o.relative_tolerance = NAN;
    CK_STATUS(camproj_point_visibility(ctx, &cam, &in, &dv, &o, &out, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    o.relative_tolerance = 0.0, o.depth.units_per_metre = INFINITY;
    camproj_image_view u16 = dv;
    u16.type = CAMPROJ_PIXEL_U16, u16.stride = 2 * W;
    CK_STATUS(camproj_point_visibility(ctx, &cam, &in, &u16, &o, &out, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    o.depth.units_per_metre = 0.0;
    camproj_output_view short_out = camproj_output_packed(st, 3, 1, CAMPROJ_SCALAR_UINT8);
    CK_STATUS(camproj_point_visibility(ctx, &cam, &in, &dv, &o, &short_out, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_output_view onto_points = camproj_output_packed(pts, 4, 1, CAMPROJ_SCALAR_UINT8);
    CK_STATUS(camproj_point_visibility(ctx, &cam, &in, &dv, &o, &onto_points, NULL),
              CAMPROJ_ERROR_BUFFER_OVERLAP);
    camproj_output_view onto_depth = camproj_output_packed(depth, 4, 1, CAMPROJ_SCALAR_UINT8);
    CK_STATUS(camproj_point_visibility(ctx, &cam, &in, &dv, &o, &onto_depth, NULL),
              CAMPROJ_ERROR_BUFFER_OVERLAP);
    for (int k = 0; k < 8; k++)
        ck_assert_uint_eq(st[k], 0x77);

    /* colours */
    static unsigned char rgb[W * H * 3];
    camproj_image_view image = {rgb, W, H, W * 3, 3, CAMPROJ_PIXEL_U8};
    unsigned char values[4 * 3 + 8];
    memset(values, 0x66, sizeof values);
    camproj_color_outputs cout = {values, 4, 3, {0}};
    camproj_color_outputs narrow = {values, 4, 2, {0}}, few = {values, 3, 3, {0}};
    camproj_color_outputs onto_image = {rgb, 4, 3, {0}};
    CK_STATUS(camproj_sample_colors(ctx, &cam, &in, &image, NULL, &narrow, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_sample_colors(ctx, &cam, &in, &image, NULL, &few, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_sample_colors(ctx, &cam, &in, &image, NULL, &onto_image, NULL),
              CAMPROJ_ERROR_BUFFER_OVERLAP);
    camproj_image_view wrong_size = image;
    wrong_size.width = W - 1;
    CK_STATUS(camproj_sample_colors(ctx, &cam, &in, &wrong_size, NULL, &cout, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_color_options co = camproj_color_options_default();
    co.sampling.border_value[1] = NAN;
    CK_STATUS(camproj_sample_colors(ctx, &cam, &in, &image, &co, &cout, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    co = camproj_color_options_default();
    co.occlusion_aware = true;
    co.depth = &sv;
    CK_STATUS(camproj_sample_colors(ctx, &cam, &in, &image, &co, &cout, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    co.depth = NULL;
    CK_STATUS(camproj_sample_colors(ctx, &unsized, &in, &image, &co, &cout, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    for (size_t k = 0; k < sizeof values; k++)
        ck_assert_uint_eq(values[k], 0x66);

    /* depth to points */
    camproj_depth_rays *rays = (camproj_depth_rays *)&rays;
    CK_STATUS(camproj_depth_rays_create(ctx, &unsized, NULL, &rays),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_ptr_null(rays);
    camproj_camera affine;
    CK_OK(camproj_camera_init_affine((camproj_mat34){{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 0, 1}}},
                                     W, H, &affine));
    CK_STATUS(camproj_depth_rays_create(ctx, &affine, NULL, &rays),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_depth_rays_options bad_measure = {(camproj_depth_measure)5, {0, 0}};
    CK_STATUS(camproj_depth_rays_create(ctx, &cam, &bad_measure, &rays),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_OK(camproj_depth_rays_create(ctx, &cam, NULL, &rays));
    static double cloud[W * H * 3];
    memset(cloud, 0, sizeof cloud);
    camproj_cloud_outputs cl = {camproj_output_packed(cloud, W * H, 3, CAMPROJ_SCALAR_FLOAT64),
                                {0}, NULL, 0, 0};
    camproj_cloud_outputs too_small = cl;
    too_small.points.count = W * H - 1;
    CK_STATUS(camproj_depth_to_points(ctx, rays, &sv, NULL, NULL, &cl, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_depth_to_points(ctx, rays, &dv, NULL, NULL, &too_small, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_cloud_outputs colors_without_image = cl;
    colors_without_image.colors = values;
    CK_STATUS(camproj_depth_to_points(ctx, rays, &dv, NULL, NULL, &colors_without_image, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_cloud_outputs onto_depth_cloud = {
        camproj_output_packed(depth, W * H / 3, 3, CAMPROJ_SCALAR_FLOAT32), {0}, NULL, 0, 0};
    onto_depth_cloud.points.count = W * H;
    CK_STATUS(camproj_depth_to_points(ctx, rays, &dv, NULL, NULL, &onto_depth_cloud, NULL),
              CAMPROJ_ERROR_BUFFER_OVERLAP);
    camproj_cloud_options bad = camproj_cloud_options_default();
    bad.frame = (camproj_cloud_frame)3;
    CK_STATUS(camproj_depth_to_points(ctx, rays, &dv, NULL, &bad, &cl, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    bad = camproj_cloud_options_default();
    bad.units_per_metre = -1.0;
    CK_STATUS(camproj_depth_to_points(ctx, rays, &u16, NULL, &bad, &cl, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_depth_to_points(ctx, NULL, &dv, NULL, NULL, &cl, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    for (size_t k = 0; k < W * H * 3; k++)
        ck_assert(cloud[k] == 0.0);
    camproj_depth_rays_destroy(rays);
    camproj_depth_rays_destroy(NULL);
    camproj_context_destroy(ctx);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("scene");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, near_wall_occludes_the_far_one);
    tcase_add_loop_test(tc, visibility_matches_reference, 0, 3);
    tcase_add_loop_test(tc, colors_are_remap_at_the_projections, 0, 9);
    tcase_add_test(tc, colors_skip_occluded_points);
    tcase_add_loop_test(tc, depth_cloud_round_trip, 0, 3);
    tcase_add_test(tc, depth_cloud_u16_with_colors);
    tcase_add_test(tc, depth_cloud_layouts_agree);
    tcase_add_test(tc, bad_input_writes_nothing);
    tcase_add_loop_test(tc, host_loops_agree_at_every_simd_level, 0, 3);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
