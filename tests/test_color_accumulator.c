/* Multi-view colouring (camproj/color_accumulator.h) against a reference built in the test
 * from camproj_sample_colors() of the whole cloud in each view and the header's rules for
 * choosing, byte for byte; the same bytes whatever the order, the threads, the merges and
 * the tiles; and bad input. The scene: a ground of 24 x 24 cells of 4 m, each cell's
 * points consecutive (one tile per cell), with roofs 3 m up over some cells that hide the
 * ground beneath, seen from above by perspective, fisheye, wide-angle and orthographic
 * cameras that each see a part of it. */
#include <check.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "camproj/camproj.h"
#include "image_util.h"
#include "test_util.h"

enum { CELLS = 24, PER_CELL = 256, W = 160, H = 120, VIEWS = 9 };
#define CELL_METRES 4.0

typedef struct scene {
    size_t n;
    double *xyz, *normals;
    camproj_camera cams[VIEWS];
    void *images[VIEWS];
    camproj_pixel_type type;
    unsigned channels;
} scene;

/* A camera above the ground at `centre` looking down, tilted by `tilt` (an rvec). */
static camproj_extrinsics looking_down(camproj_vec3 centre, camproj_vec3 tilt)
{
    camproj_mat3 down = {{{1, 0, 0}, {0, -1, 0}, {0, 0, -1}}}, r, rt;
    CK_OK(camproj_rotation_from_rvec(tilt, &rt));
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r.m[i][j] =
                rt.m[i][0] * down.m[0][j] + rt.m[i][1] * down.m[1][j] + rt.m[i][2] * down.m[2][j];
    camproj_extrinsics e;
    e.R = r;
    e.t.x = -(r.m[0][0] * centre.x + r.m[0][1] * centre.y + r.m[0][2] * centre.z);
    e.t.y = -(r.m[1][0] * centre.x + r.m[1][1] * centre.y + r.m[1][2] * centre.z);
    e.t.z = -(r.m[2][0] * centre.x + r.m[2][1] * centre.y + r.m[2][2] * centre.z);
    return e;
}

static camproj_camera lens_camera(int kind, camproj_vec3 centre, camproj_vec3 tilt)
{
    camproj_extrinsics e = looking_down(centre, tilt);
    camproj_camera cam;
    camproj_distortion d;
    if (kind == 0) {
        const camproj_intrinsics k = {140, 141, 0, 79.5, 60.0};
        static const double c[5] = {-0.12, 0.03, 0.0008, -0.0004, 0.0};
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, c, 5, &d));
        CK_OK(camproj_camera_init_perspective(&k, &e, &d, W, H, &cam));
    } else if (kind == 1) {
        const camproj_intrinsics k = {70, 70, 0, 80.0, 59.5};
        static const double c[4] = {0.05, -0.01, 0.002, 0.0};
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, c, 4, &d));
        CK_OK(camproj_camera_init_perspective(&k, &e, &d, W, H, &cam));
    } else if (kind == 2) {
        const camproj_intrinsics k = {60, 60, 0, 80.0, 60.0};
        static const double c[1] = {0.6};
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_UNIFIED, c, 1, &d));
        CK_OK(camproj_camera_init_perspective(&k, &e, &d, W, H, &cam));
    } else {
        CK_OK(camproj_camera_init_orthographic(4.0, 4.0, 80.0, 60.0, &e, W, H, &cam));
    }
    return cam;
}

static bool roofed(int cx, int cy)
{
    return (cx * 7 + cy * 3) % 5 == 0;
}

static scene make_scene(camproj_pixel_type type, unsigned channels)
{
    scene s;
    memset(&s, 0, sizeof s);
    s.type = type, s.channels = channels;
    s.n = (size_t)CELLS * CELLS * PER_CELL;
    s.xyz = malloc(3 * s.n * sizeof *s.xyz);
    s.normals = malloc(3 * s.n * sizeof *s.normals);
    ck_assert(s.xyz && s.normals);
    test_rng rng = {31337};
    size_t k = 0;
    for (int cy = 0; cy < CELLS; cy++)
        for (int cx = 0; cx < CELLS; cx++)
            for (int j = 0; j < PER_CELL; j++, k++) {
                const bool roof = roofed(cx, cy) && j % 2 == 0;
                s.xyz[3 * k] = (cx + rng_uniform(&rng, 0.0, 1.0)) * CELL_METRES;
                s.xyz[3 * k + 1] = (cy + rng_uniform(&rng, 0.0, 1.0)) * CELL_METRES;
                s.xyz[3 * k + 2] = (roof ? 3.0 : 0.0) + rng_uniform(&rng, -0.02, 0.02);
                s.normals[3 * k] = rng_uniform(&rng, -0.3, 0.3);
                s.normals[3 * k + 1] = rng_uniform(&rng, -0.3, 0.3);
                s.normals[3 * k + 2] = k % 2 ? 1.0 : -1.0; /* either orientation */
            }
    /* Points that never project. */
    s.xyz[3 * 1000] = NAN;
    s.xyz[3 * 70000 + 2] = INFINITY;
    /* Six ordinary views over the area, overlapping, then a fisheye, a wide-angle (ray)
     * lens that sees every tile, and an orthographic camera. */
    static const double places[VIEWS][5] = {
        {20, 20, 30, 0.0, 0.1}, {36, 24, 28, 0.2, -0.1}, {60, 70, 32, -0.1, 0.2},
        {75, 30, 26, 0.0, 0.0}, {30, 70, 30, 0.3, 0.0},  {50, 48, 40, 0.0, -0.25},
        {70, 80, 18, 0.1, 0.1}, {48, 48, 12, 0.0, 0.0},  {15, 60, 50, 0.0, 0.0}};
    static const int kinds[VIEWS] = {0, 0, 0, 0, 0, 0, 1, 2, 3};
    for (int v = 0; v < VIEWS; v++) {
        camproj_vec3 c = {places[v][0], places[v][1], places[v][2]};
        camproj_vec3 t = {places[v][3], places[v][4], 0.0};
        s.cams[v] = lens_camera(kinds[v], c, t);
        s.images[v] = make_image(&rng, W, H, channels, type);
    }
    return s;
}

static void scene_free(scene *s)
{
    free(s->xyz);
    free(s->normals);
    for (int v = 0; v < VIEWS; v++)
        free(s->images[v]);
}

static camproj_input_view scene_points(const scene *s)
{
    return camproj_input_packed(s->xyz, s->n, 3, CAMPROJ_SCALAR_FLOAT64);
}

static camproj_image_view scene_image(const scene *s, int v)
{
    return view(s->images[v], W, H, s->channels, s->type);
}

static camproj_color_accumulator_options scene_options(const scene *s, camproj_view_choice choice)
{
    camproj_color_accumulator_options o = camproj_color_accumulator_options_default();
    o.choice = choice;
    o.visibility.relative_tolerance = 0.02;
    o.visibility.depth.splat_radius = 1;
    o.visibility.depth.measure = CAMPROJ_DEPTH_RANGE;
    o.tile_points = PER_CELL;
    if (choice == CAMPROJ_CHOICE_FRONTAL)
        o.normals = camproj_input_packed(s->normals, s->n, 3, CAMPROJ_SCALAR_FLOAT64);
    return o;
}

/* What an accumulator gives: colours, views, view counts, statuses, counts. */
typedef struct result {
    unsigned char *values;
    uint32_t *views, *seen;
    unsigned char *status;
    camproj_point_counts counts;
} result;

static result result_new(const scene *s)
{
    const size_t pixel = s->channels * (s->type == CAMPROJ_PIXEL_U8    ? 1
                                        : s->type == CAMPROJ_PIXEL_U16 ? 2
                                                                       : 4);
    result r = {malloc(s->n * pixel), malloc(s->n * 4), malloc(s->n * 4), malloc(s->n), {{0}}};
    ck_assert(r.values && r.views && r.seen && r.status);
    return r;
}

static void result_free(result *r)
{
    free(r->values), free(r->views), free(r->seen), free(r->status);
}

static size_t pixel_bytes(const scene *s)
{
    return s->channels * (s->type == CAMPROJ_PIXEL_U8 ? 1 : s->type == CAMPROJ_PIXEL_U16 ? 2 : 4);
}

static result result_of(const scene *s, const camproj_color_accumulator *acc)
{
    result r = result_new(s);
    camproj_color_accumulator_outputs o;
    memset(&o, 0, sizeof o);
    o.values = r.values, o.count = s->n, o.stride = pixel_bytes(s);
    o.views = r.views, o.view_counts = r.seen;
    o.status = camproj_output_packed(r.status, s->n, 1, CAMPROJ_SCALAR_UINT8);
    CK_OK(camproj_color_accumulator_get_result(acc, &o, &r.counts));
    return r;
}

static void same_result(const scene *s, const result *a, const result *b, const char *what)
{
    for (size_t i = 0; i < s->n; i++) {
        ck_assert_msg(a->status[i] == b->status[i], "%s: point %zu status %u, expected %u", what, i,
                      b->status[i], a->status[i]);
        ck_assert_msg(a->views[i] == b->views[i], "%s: point %zu view %u, expected %u", what, i,
                      b->views[i], a->views[i]);
        ck_assert_msg(a->seen[i] == b->seen[i], "%s: point %zu seen by %u, expected %u", what, i,
                      b->seen[i], a->seen[i]);
    }
    ck_assert_msg(memcmp(a->values, b->values, s->n * pixel_bytes(s)) == 0, "%s: colours differ",
                  what);
    ck_assert_msg(memcmp(&a->counts, &b->counts, sizeof a->counts) == 0, "%s: counts differ", what);
}

/* The rules of camproj_view_choice, as the header states them. */
static float reference_score(camproj_view_choice choice, const camproj_camera *cam, const double *x,
                             const double *n)
{
    const camproj_extrinsics *e = &cam->extrinsics;
    double xc[3], nc[3] = {0, 0, 0};
    const double t[3] = {e->t.x, e->t.y, e->t.z};
    for (int r = 0; r < 3; r++) {
        xc[r] = e->R.m[r][0] * x[0] + e->R.m[r][1] * x[1] + e->R.m[r][2] * x[2] + t[r];
        if (n)
            nc[r] = e->R.m[r][0] * n[0] + e->R.m[r][1] * n[1] + e->R.m[r][2] * n[2];
    }
    const bool parallel = cam->model != CAMPROJ_CAMERA_PERSPECTIVE;
    const double range = sqrt(xc[0] * xc[0] + xc[1] * xc[1] + xc[2] * xc[2]);
    double score;
    if (choice == CAMPROJ_CHOICE_CENTRAL) {
        score = parallel ? sqrt(xc[0] * xc[0] + xc[1] * xc[1]) : 1.0 - xc[2] / range;
    } else if (choice == CAMPROJ_CHOICE_FRONTAL) {
        const double nn = sqrt(nc[0] * nc[0] + nc[1] * nc[1] + nc[2] * nc[2]);
        const double c = parallel
                             ? fabs(nc[2]) / nn
                             : fabs(nc[0] * xc[0] + nc[1] * xc[1] + nc[2] * xc[2]) / (nn * range);
        score = isfinite(c) ? 1.0 - fmin(c, 1.0) : 1.0;
    } else {
        score = parallel ? xc[2] : range;
    }
    const float f = (float)score;
    return isnan(f) ? INFINITY : f;
}

/* Each view sampled alone over the whole cloud, its depth image rendered from all of it,
 * then the header's rules: the reference result. */
static result reference(camproj_context *ctx, const scene *s,
                        const camproj_color_accumulator_options *o)
{
    result r = result_new(s);
    const size_t pixel = pixel_bytes(s);
    unsigned char *values = malloc(s->n * pixel), *status = malloc(s->n),
                  *in_image = calloc(s->n, 1);
    float *best = malloc(s->n * sizeof *best);
    uint64_t *sums = calloc(s->n * s->channels, sizeof *sums);
    ck_assert(values && status && in_image && best && sums);
    memset(r.seen, 0, s->n * 4);
    for (size_t i = 0; i < s->n; i++)
        r.views[i] = CAMPROJ_NO_VIEW;
    camproj_input_view in = scene_points(s);
    for (uint32_t v = 0; v < VIEWS; v++) {
        camproj_color_options co = camproj_color_options_default();
        co.sampling = o->sampling;
        co.occlusion_aware = !o->no_occlusion;
        co.visibility = o->visibility;
        camproj_image_view image = scene_image(s, (int)v);
        camproj_color_outputs out = {values, s->n, pixel,
                                     camproj_output_packed(status, s->n, 1, CAMPROJ_SCALAR_UINT8)};
        CK_OK(camproj_sample_colors(ctx, &s->cams[v], &in, &image, &co, &out, NULL));
        for (size_t i = 0; i < s->n; i++) {
            if (status[i] == CAMPROJ_POINT_OCCLUDED)
                in_image[i] = 1;
            if (status[i] != CAMPROJ_POINT_OK)
                continue;
            in_image[i] = 1;
            const unsigned char *c = values + i * pixel;
            if (o->choice == CAMPROJ_CHOICE_MEAN) {
                for (unsigned ch = 0; ch < s->channels; ch++) {
                    uint16_t w = 0;
                    if (s->type == CAMPROJ_PIXEL_U8)
                        w = c[ch];
                    else
                        memcpy(&w, c + 2 * ch, 2);
                    sums[i * s->channels + ch] += w;
                }
                if (r.seen[i] == 0)
                    r.views[i] = v; /* views come in increasing order */
            } else {
                const float score = reference_score(
                    o->choice, &s->cams[v], s->xyz + 3 * i,
                    o->choice == CAMPROJ_CHOICE_FRONTAL ? s->normals + 3 * i : NULL);
                if (r.seen[i] == 0 || score < best[i]) {
                    best[i] = score;
                    r.views[i] = v;
                    memcpy(r.values + i * pixel, c, pixel);
                }
            }
            r.seen[i]++;
        }
    }
    memset(&r.counts, 0, sizeof r.counts);
    for (size_t i = 0; i < s->n; i++) {
        const bool finite =
            isfinite(s->xyz[3 * i]) && isfinite(s->xyz[3 * i + 1]) && isfinite(s->xyz[3 * i + 2]);
        r.status[i] = !finite       ? CAMPROJ_POINT_NONFINITE
                      : r.seen[i]   ? CAMPROJ_POINT_OK
                      : in_image[i] ? CAMPROJ_POINT_OCCLUDED
                                    : CAMPROJ_POINT_OUTSIDE_IMAGE;
        r.counts.counts[r.status[i]]++;
        unsigned char *value = r.values + i * pixel;
        if (!r.seen[i]) {
            if (s->type == CAMPROJ_PIXEL_F32)
                for (unsigned ch = 0; ch < s->channels; ch++) {
                    const float nan = NAN;
                    memcpy(value + 4 * ch, &nan, 4);
                }
            else
                memset(value, 0, pixel);
        } else if (o->choice == CAMPROJ_CHOICE_MEAN) {
            for (unsigned ch = 0; ch < s->channels; ch++) {
                const uint64_t mean = (sums[i * s->channels + ch] + r.seen[i] / 2) / r.seen[i];
                if (s->type == CAMPROJ_PIXEL_U8) {
                    value[ch] = (unsigned char)mean;
                } else {
                    const uint16_t w = (uint16_t)mean;
                    memcpy(value + 2 * ch, &w, 2);
                }
            }
        }
    }
    free(values), free(status), free(in_image), free(best), free(sums);
    return r;
}

static camproj_color_accumulator *accumulate(camproj_context *ctx, const scene *s,
                                             const camproj_color_accumulator_options *o,
                                             const int *order, int count)
{
    camproj_input_view in = scene_points(s);
    camproj_color_accumulator *acc = NULL;
    CK_OK(camproj_color_accumulator_create(ctx, &in, s->type, s->channels, o, &acc));
    for (int k = 0; k < count; k++) {
        camproj_image_view image = scene_image(s, order[k]);
        CK_OK(camproj_color_accumulator_add_view(acc, (uint32_t)order[k], &s->cams[order[k]],
                                                 &image, NULL));
    }
    return acc;
}

static const int in_order[VIEWS] = {0, 1, 2, 3, 4, 5, 6, 7, 8};

/* Every choice, with tiles of one cell (most skipped) and of the default size (one tile
 * holds the cloud's quarter), gives the reference's bytes; and the scene is what it should
 * be: some points seen by several views, some occluded, some outside every view. */
START_TEST(every_choice_matches_each_view_alone)
{
    camproj_context *ctx = cpu_context(2);
    scene s = make_scene(CAMPROJ_PIXEL_U8, 3);
    const camproj_view_choice choice = (camproj_view_choice)_i;
    camproj_color_accumulator_options o = scene_options(&s, choice);
    result expected = reference(ctx, &s, &o);
    ck_assert_uint_gt(expected.counts.counts[CAMPROJ_POINT_OK], s.n / 4);
    ck_assert_uint_gt(expected.counts.counts[CAMPROJ_POINT_OCCLUDED], 1000);
    ck_assert_uint_gt(expected.counts.counts[CAMPROJ_POINT_OUTSIDE_IMAGE], 1000);
    ck_assert_uint_eq(expected.counts.counts[CAMPROJ_POINT_NONFINITE], 2);
    size_t several = 0;
    for (size_t i = 0; i < s.n; i++)
        several += expected.seen[i] > 1;
    ck_assert_uint_gt(several, 10000);
    for (int tiles = 0; tiles < 2; tiles++) {
        o.tile_points = tiles == 0 ? PER_CELL : 0;
        camproj_color_accumulator *acc = accumulate(ctx, &s, &o, in_order, VIEWS);
        result got = result_of(&s, acc);
        same_result(&s, &expected, &got, camproj_view_choice_name(choice));
        camproj_color_accumulator_stats st;
        CK_OK(camproj_color_accumulator_get_stats(acc, &st));
        ck_assert_uint_eq(st.views, VIEWS);
        const size_t tile_count = tiles == 0 ? (size_t)CELLS * CELLS : (s.n + 65535) / 65536;
        ck_assert_uint_eq(st.tiles_tested + st.tiles_skipped, VIEWS * tile_count);
        camproj_color_accumulator_destroy(acc);
        result_free(&got);
        if (tiles == 0 && choice == CAMPROJ_CHOICE_NEAREST) { /* the same for every choice */
            /* Each ordinary view tests the tiles its image sees and few more: at most half as
             * many again as hold a point inside its image (the sides of the frustum cut
             * tiles diagonally). The fisheye, whose rays reach 90 degrees, and the wide-angle
             * lens (a ray lens) and the orthographic camera test every tile. */
            camproj_input_view in = scene_points(&s);
            unsigned char *values = malloc(s.n * 3), *status = malloc(s.n);
            ck_assert(values && status);
            for (int v = 0; v < VIEWS; v++) {
                acc = accumulate(ctx, &s, &o, in_order + v, 1);
                CK_OK(camproj_color_accumulator_get_stats(acc, &st));
                camproj_color_accumulator_destroy(acc);
                camproj_image_view image = scene_image(&s, v);
                camproj_color_outputs out = {
                    values, s.n, 3, camproj_output_packed(status, s.n, 1, CAMPROJ_SCALAR_UINT8)};
                CK_OK(camproj_sample_colors(ctx, &s.cams[v], &in, &image, NULL, &out, NULL));
                size_t seeing = 0;
                for (size_t t = 0; t < tile_count; t++) {
                    bool sees = false;
                    for (size_t i = t * PER_CELL; i < (t + 1) * PER_CELL && !sees; i++)
                        sees = status[i] == CAMPROJ_POINT_OK;
                    seeing += sees;
                }
                ck_assert_uint_ge(st.tiles_tested, seeing);
                if (v < 6)
                    ck_assert_msg(st.tiles_tested <= seeing * 3 / 2 + 8,
                                  "view %d tested %zu tiles, %zu hold a point in its image", v,
                                  st.tiles_tested, seeing);
                else if (v >= 7)
                    ck_assert_uint_eq(st.tiles_tested, tile_count);
            }
            free(values), free(status);
        }
    }
    result_free(&expected);
    scene_free(&s);
    camproj_context_destroy(ctx);
}
END_TEST

typedef struct adder {
    camproj_color_accumulator *acc;
    const scene *s;
    int first, step;
    camproj_status status;
} adder;

static void *add_views(void *arg)
{
    adder *a = arg;
    a->status = CAMPROJ_OK;
    for (int v = a->first; v < VIEWS && a->status == CAMPROJ_OK; v += a->step) {
        camproj_image_view image = scene_image(a->s, v);
        a->status =
            camproj_color_accumulator_add_view(a->acc, (uint32_t)v, &a->s->cams[v], &image, NULL);
    }
    return NULL;
}

/* Views in reverse and shuffled order, from four threads at once, and split over three
 * accumulators merged in two trees: the same bytes each time. */
START_TEST(order_threads_and_merges_give_the_same_bytes)
{
    camproj_context *ctx = cpu_context(2);
    scene s = make_scene(CAMPROJ_PIXEL_U8, 3);
    const camproj_view_choice choice = _i == 0 ? CAMPROJ_CHOICE_NEAREST : CAMPROJ_CHOICE_MEAN;
    camproj_color_accumulator_options o = scene_options(&s, choice);
    camproj_color_accumulator *first = accumulate(ctx, &s, &o, in_order, VIEWS);
    result expected = result_of(&s, first);

    static const int reversed[VIEWS] = {8, 7, 6, 5, 4, 3, 2, 1, 0};
    static const int shuffled[VIEWS] = {4, 8, 0, 6, 2, 7, 1, 5, 3};
    for (int k = 0; k < 2; k++) {
        camproj_color_accumulator *acc = accumulate(ctx, &s, &o, k ? shuffled : reversed, VIEWS);
        result got = result_of(&s, acc);
        same_result(&s, &expected, &got, k ? "shuffled" : "reversed");
        result_free(&got);
        camproj_color_accumulator_destroy(acc);
    }

    camproj_input_view in = scene_points(&s);
    camproj_color_accumulator *threaded = NULL;
    CK_OK(camproj_color_accumulator_create(ctx, &in, s.type, s.channels, &o, &threaded));
    pthread_t threads[4];
    adder adders[4];
    for (int t = 0; t < 4; t++) {
        adders[t] = (adder){threaded, &s, t, 4, CAMPROJ_OK};
        ck_assert_int_eq(pthread_create(&threads[t], NULL, add_views, &adders[t]), 0);
    }
    for (int t = 0; t < 4; t++) {
        pthread_join(threads[t], NULL);
        CK_OK(adders[t].status);
    }
    result got = result_of(&s, threaded);
    same_result(&s, &expected, &got, "four threads");
    result_free(&got);
    camproj_color_accumulator_destroy(threaded);

    /* ((a + b) + c) and (a + (c + b)), a: views 0-2, b: 3-5, c: 6-8. */
    for (int tree = 0; tree < 2; tree++) {
        camproj_color_accumulator *part[3];
        for (int p = 0; p < 3; p++)
            part[p] = accumulate(ctx, &s, &o, in_order + 3 * p, 3);
        if (tree == 0) {
            CK_OK(camproj_color_accumulator_merge(part[0], part[1]));
            CK_OK(camproj_color_accumulator_merge(part[0], part[2]));
        } else {
            CK_OK(camproj_color_accumulator_merge(part[2], part[1]));
            CK_OK(camproj_color_accumulator_merge(part[0], part[2]));
        }
        result merged = result_of(&s, part[0]);
        same_result(&s, &expected, &merged, tree ? "a + (c + b)" : "(a + b) + c");
        camproj_color_accumulator_stats st;
        CK_OK(camproj_color_accumulator_get_stats(part[0], &st));
        ck_assert_uint_eq(st.views, VIEWS);
        result_free(&merged);
        for (int p = 0; p < 3; p++)
            camproj_color_accumulator_destroy(part[p]);
    }
    result_free(&expected);
    camproj_color_accumulator_destroy(first);
    scene_free(&s);
    camproj_context_destroy(ctx);
}
END_TEST

/* Depth images given to add_view (rendered by the caller from the whole cloud, empty
 * pixels 0 as camproj_render_depth() writes them) give what the accumulator renders. */
START_TEST(given_depth_images_match_rendered_ones)
{
    camproj_context *ctx = cpu_context(2);
    scene s = make_scene(CAMPROJ_PIXEL_U8, 3);
    camproj_color_accumulator_options o = scene_options(&s, CAMPROJ_CHOICE_NEAREST);
    camproj_color_accumulator *rendered = accumulate(ctx, &s, &o, in_order, VIEWS);
    result expected = result_of(&s, rendered);
    camproj_input_view in = scene_points(&s);
    camproj_color_accumulator *given = NULL;
    CK_OK(camproj_color_accumulator_create(ctx, &in, s.type, s.channels, &o, &given));
    float *depth = malloc((size_t)W * H * sizeof *depth);
    ck_assert_ptr_nonnull(depth);
    for (int v = 0; v < VIEWS; v++) {
        camproj_depth_outputs d;
        memset(&d, 0, sizeof d);
        d.depth = (camproj_image_view){depth, W, H, W * sizeof(float), 1, CAMPROJ_PIXEL_F32};
        CK_OK(camproj_render_depth(ctx, &s.cams[v], &in, &o.visibility.depth, &d, NULL));
        camproj_image_view image = scene_image(&s, v);
        CK_OK(camproj_color_accumulator_add_view(given, (uint32_t)v, &s.cams[v], &image, &d.depth));
    }
    result got = result_of(&s, given);
    same_result(&s, &expected, &got, "given depth images");
    result_free(&got);
    result_free(&expected);
    free(depth);
    camproj_color_accumulator_destroy(given);
    camproj_color_accumulator_destroy(rendered);
    scene_free(&s);
    camproj_context_destroy(ctx);
}
END_TEST

/* A cloud in three parts, one accumulator each (one cut inside a tile: the parts' tiles
 * are not the whole cloud's): every view's depth image rendered from the parts into one image is the whole
 * cloud's camproj_render_depth() image, and each part coloured with those images gives
 * its slice of the whole cloud's result, byte for byte. So a cloud larger than memory is
 * coloured a part at a time. Bad depth images change nothing. */
START_TEST(a_cloud_in_parts_gives_the_whole_clouds_bytes)
{
    camproj_context *ctx = cpu_context(2);
    scene s = make_scene(CAMPROJ_PIXEL_U8, 3);
    camproj_color_accumulator_options o = scene_options(&s, CAMPROJ_CHOICE_NEAREST);
    camproj_color_accumulator *whole = accumulate(ctx, &s, &o, in_order, VIEWS);
    result expected = result_of(&s, whole);
    camproj_input_view all = scene_points(&s);
    const size_t cuts[4] = {0, 37 * PER_CELL + 100, 400 * PER_CELL, s.n};
    camproj_color_accumulator *parts[3];
    for (int k = 0; k < 3; k++) {
        camproj_input_view in = camproj_input_packed(s.xyz + 3 * cuts[k], cuts[k + 1] - cuts[k], 3,
                                                     CAMPROJ_SCALAR_FLOAT64);
        CK_OK(camproj_color_accumulator_create(ctx, &in, s.type, s.channels, &o, &parts[k]));
    }
    float *depths = malloc((size_t)VIEWS * W * H * sizeof *depths);
    float *reference = malloc((size_t)W * H * sizeof *reference);
    ck_assert(depths && reference);
    for (int v = 0; v < VIEWS; v++) {
        float *depth = depths + (size_t)v * W * H;
        for (size_t p = 0; p < (size_t)W * H; p++)
            depth[p] = NAN;
        camproj_image_view image = {depth, W, H, W * sizeof(float), 1, CAMPROJ_PIXEL_F32};
        int met = 0;
        for (int k = 0; k < 3; k++) {
            bool part_met = false;
            CK_OK(camproj_color_accumulator_render_depth(parts[k], &s.cams[v], &image, &part_met));
            met += part_met;
        }
        ck_assert_msg(met > 0, "view %d met no part", v);
        camproj_depth_outputs d;
        memset(&d, 0, sizeof d);
        d.depth = (camproj_image_view){reference, W, H, W * sizeof(float), 1, CAMPROJ_PIXEL_F32};
        camproj_depth_options depth_options = o.visibility.depth;
        depth_options.empty_value = NAN;
        CK_OK(camproj_render_depth(ctx, &s.cams[v], &all, &depth_options, &d, NULL));
        for (size_t p = 0; p < (size_t)W * H; p++)
            ck_assert_msg(isnan(reference[p]) ? isnan(depth[p]) : depth[p] == reference[p],
                          "view %d pixel %zu: %g from the parts, %g from the cloud", v, p,
                          (double)depth[p], (double)reference[p]);
    }
    /* Views 0 and 8 see opposite corners: some part is outside one of them. */
    bool met = true;
    camproj_image_view scratch = {reference, W, H, W * sizeof(float), 1, CAMPROJ_PIXEL_F32};
    int missed = 0;
    for (int k = 0; k < 3; k++)
        for (int v = 0; v < 6; v++) {
            CK_OK(camproj_color_accumulator_render_depth(parts[k], &s.cams[v], &scratch, &met));
            missed += !met;
        }
    ck_assert_msg(missed > 0, "every part met every ordinary view");

    result got = result_new(&s);
    for (int k = 0; k < 3; k++) {
        for (int v = VIEWS - 1; v >= 0; v--) {
            camproj_image_view image = scene_image(&s, v);
            camproj_image_view depth = {depths + (size_t)v * W * H, W, H, W * sizeof(float), 1,
                                        CAMPROJ_PIXEL_F32};
            CK_OK(camproj_color_accumulator_add_view(parts[k], (uint32_t)v, &s.cams[v], &image,
                                                     &depth));
        }
        const size_t first = cuts[k], count = cuts[k + 1] - cuts[k];
        camproj_color_accumulator_outputs out;
        memset(&out, 0, sizeof out);
        out.values = got.values + first * pixel_bytes(&s), out.count = count;
        out.stride = pixel_bytes(&s);
        out.views = got.views + first, out.view_counts = got.seen + first;
        out.status = camproj_output_packed(got.status + first, count, 1, CAMPROJ_SCALAR_UINT8);
        camproj_point_counts counts;
        CK_OK(camproj_color_accumulator_get_result(parts[k], &out, &counts));
        for (int c = 0; c < CAMPROJ_POINT_STATUS_COUNT; c++)
            got.counts.counts[c] += counts.counts[c];
    }
    same_result(&s, &expected, &got, "a cloud in parts");

    /* Bad depth images: refused, the image unchanged. */
    memcpy(reference, depths, (size_t)W * H * sizeof *reference);
    camproj_image_view narrow = {depths, W - 1, H, W * sizeof(float), 1, CAMPROJ_PIXEL_F32};
    camproj_image_view u16 = {depths, W, H, W * sizeof(float), 1, CAMPROJ_PIXEL_U16};
    camproj_image_view onto_points = {s.xyz, W, H, W * sizeof(float), 1, CAMPROJ_PIXEL_F32};
    camproj_image_view fine = {depths, W, H, W * sizeof(float), 1, CAMPROJ_PIXEL_F32};
    camproj_camera no_size = s.cams[0];
    no_size.image_width = no_size.image_height = 0;
    ck_assert_int_eq(camproj_color_accumulator_render_depth(parts[0], &s.cams[0], &narrow, NULL),
                     CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_int_eq(camproj_color_accumulator_render_depth(parts[0], &s.cams[0], &u16, NULL),
                     CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_int_eq(camproj_color_accumulator_render_depth(parts[0], &no_size, &fine, NULL),
                     CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_int_eq(camproj_color_accumulator_render_depth(parts[0], NULL, &fine, NULL),
                     CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_int_eq(camproj_color_accumulator_render_depth(parts[0], &s.cams[0], NULL, NULL),
                     CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_int_eq(camproj_color_accumulator_render_depth(NULL, &s.cams[0], &fine, NULL),
                     CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_int_eq(
        camproj_color_accumulator_render_depth(parts[0], &s.cams[0], &onto_points, NULL),
        CAMPROJ_ERROR_BUFFER_OVERLAP);
    ck_assert(memcmp(reference, depths, (size_t)W * H * sizeof *reference) == 0);

    result_free(&got);
    result_free(&expected);
    free(depths), free(reference);
    for (int k = 0; k < 3; k++)
        camproj_color_accumulator_destroy(parts[k]);
    camproj_color_accumulator_destroy(whole);
    scene_free(&s);
    camproj_context_destroy(ctx);
}
END_TEST

/* U16 and F32 photographs, one and four channels, and colouring without the occlusion
 * test: the reference's bytes too. */
START_TEST(other_pixel_types_and_no_occlusion)
{
    camproj_context *ctx = cpu_context(2);
    static const struct {
        camproj_pixel_type type;
        unsigned channels;
        camproj_view_choice choice;
        bool no_occlusion;
    } cases[4] = {{CAMPROJ_PIXEL_U16, 1, CAMPROJ_CHOICE_MEAN, false},
                  {CAMPROJ_PIXEL_U16, 4, CAMPROJ_CHOICE_CENTRAL, false},
                  {CAMPROJ_PIXEL_F32, 3, CAMPROJ_CHOICE_NEAREST, false},
                  {CAMPROJ_PIXEL_U8, 1, CAMPROJ_CHOICE_NEAREST, true}};
    for (int c = 0; c < 4; c++) {
        scene s = make_scene(cases[c].type, cases[c].channels);
        camproj_color_accumulator_options o = scene_options(&s, cases[c].choice);
        o.no_occlusion = cases[c].no_occlusion;
        o.sampling.interpolation =
            c == 1 ? CAMPROJ_INTERPOLATION_BICUBIC : CAMPROJ_INTERPOLATION_BILINEAR;
        o.sampling.border = c == 2 ? CAMPROJ_BORDER_REPLICATE : CAMPROJ_BORDER_CONSTANT;
        result expected = reference(ctx, &s, &o);
        if (cases[c].no_occlusion)
            ck_assert_uint_eq(expected.counts.counts[CAMPROJ_POINT_OCCLUDED], 0);
        camproj_color_accumulator *acc = accumulate(ctx, &s, &o, in_order, VIEWS);
        result got = result_of(&s, acc);
        same_result(&s, &expected, &got, "pixel types");
        result_free(&got);
        result_free(&expected);
        camproj_color_accumulator_destroy(acc);
        scene_free(&s);
    }
    camproj_context_destroy(ctx);
}
END_TEST

/* Bad input: a clear error, and nothing changed. */
START_TEST(bad_input_changes_nothing)
{
    camproj_context *ctx = cpu_context(2);
    scene s = make_scene(CAMPROJ_PIXEL_U8, 3);
    camproj_input_view in = scene_points(&s);
    camproj_color_accumulator_options o = scene_options(&s, CAMPROJ_CHOICE_NEAREST);
    camproj_color_accumulator *acc = NULL, *other = NULL;
    /* Creation. */
    CK_STATUS(camproj_color_accumulator_create(ctx, &in, CAMPROJ_PIXEL_U8, 3, &o, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_color_accumulator_create(NULL, &in, CAMPROJ_PIXEL_U8, 3, &o, &acc),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_ptr_null(acc);
    CK_STATUS(camproj_color_accumulator_create(ctx, &in, CAMPROJ_PIXEL_U32, 1, &o, &acc),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_color_accumulator_create(ctx, &in, CAMPROJ_PIXEL_U8, 2, &o, &acc),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_color_accumulator_options bad = o;
    bad.choice = CAMPROJ_CHOICE_MEAN;
    CK_STATUS(camproj_color_accumulator_create(ctx, &in, CAMPROJ_PIXEL_F32, 3, &bad, &acc),
              CAMPROJ_ERROR_UNSUPPORTED);
    ck_assert_ptr_nonnull(strstr(camproj_last_error_message(), "mean"));
    bad = o, bad.choice = (camproj_view_choice)9;
    CK_STATUS(camproj_color_accumulator_create(ctx, &in, CAMPROJ_PIXEL_U8, 3, &bad, &acc),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    bad = o, bad.sampling.border = CAMPROJ_BORDER_TRANSPARENT;
    CK_STATUS(camproj_color_accumulator_create(ctx, &in, CAMPROJ_PIXEL_U8, 3, &bad, &acc),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    bad = o, bad.choice = CAMPROJ_CHOICE_FRONTAL; /* no normals */
    CK_STATUS(camproj_color_accumulator_create(ctx, &in, CAMPROJ_PIXEL_U8, 3, &bad, &acc),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    bad = scene_options(&s, CAMPROJ_CHOICE_FRONTAL), bad.normals.count = 10;
    CK_STATUS(camproj_color_accumulator_create(ctx, &in, CAMPROJ_PIXEL_U8, 3, &bad, &acc),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    bad = scene_options(&s, CAMPROJ_CHOICE_FRONTAL), bad.choice = CAMPROJ_CHOICE_CENTRAL;
    CK_STATUS(camproj_color_accumulator_create(ctx, &in, CAMPROJ_PIXEL_U8, 3, &bad, &acc),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    bad = o, bad.visibility.tolerance = -1.0;
    CK_STATUS(camproj_color_accumulator_create(ctx, &in, CAMPROJ_PIXEL_U8, 3, &bad, &acc),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_ptr_null(acc);

    CK_OK(camproj_color_accumulator_create(ctx, &in, CAMPROJ_PIXEL_U8, 3, &o, &acc));
    camproj_image_view image = scene_image(&s, 0);
    CK_OK(camproj_color_accumulator_add_view(acc, 0, &s.cams[0], &image, NULL));
    result before = result_of(&s, acc);
    /* Views: a repeated index, the reserved index, images and depth images that do not
     * match, a camera without an image size or invalid, NULLs. */
    CK_STATUS(camproj_color_accumulator_add_view(acc, 0, &s.cams[0], &image, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_ptr_nonnull(strstr(camproj_last_error_message(), "already"));
    CK_STATUS(camproj_color_accumulator_add_view(acc, CAMPROJ_NO_VIEW, &s.cams[1], &image, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_image_view small = image;
    small.width = W / 2;
    CK_STATUS(camproj_color_accumulator_add_view(acc, 1, &s.cams[1], &small, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_image_view gray = view(s.images[1], W, H, 1, CAMPROJ_PIXEL_U8);
    CK_STATUS(camproj_color_accumulator_add_view(acc, 1, &s.cams[1], &gray, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_image_view u16 = view(s.images[1], W / 2, H, 3, CAMPROJ_PIXEL_U16);
    u16.width = W;
    u16.stride = (size_t)W * 6;
    camproj_camera cam = s.cams[1];
    CK_STATUS(camproj_color_accumulator_add_view(acc, 1, &cam, &u16, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    float depth[4] = {0};
    camproj_image_view tiny_depth = {depth, 2, 2, 8, 1, CAMPROJ_PIXEL_F32};
    CK_STATUS(camproj_color_accumulator_add_view(acc, 1, &cam, &image, &tiny_depth),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    cam.image_width = cam.image_height = 0;
    CK_STATUS(camproj_color_accumulator_add_view(acc, 1, &cam, &image, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    cam = s.cams[1];
    cam.intrinsics.fx = NAN;
    CK_STATUS(camproj_color_accumulator_add_view(acc, 1, &cam, &image, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_color_accumulator_add_view(acc, 1, NULL, &image, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_color_accumulator_add_view(acc, 1, &s.cams[1], NULL, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_color_accumulator_add_view(NULL, 1, &s.cams[1], &image, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    /* Merges: itself, a view both hold, another cloud size or choice. */
    CK_STATUS(camproj_color_accumulator_merge(acc, acc), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_color_accumulator_merge(acc, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_OK(camproj_color_accumulator_create(ctx, &in, CAMPROJ_PIXEL_U8, 3, &o, &other));
    CK_OK(camproj_color_accumulator_add_view(other, 2, &s.cams[2], &image, NULL));
    CK_OK(camproj_color_accumulator_add_view(other, 0, &s.cams[0], &image, NULL));
    CK_STATUS(camproj_color_accumulator_merge(acc, other), CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_ptr_nonnull(strstr(camproj_last_error_message(), "both"));
    camproj_color_accumulator_destroy(other);
    camproj_input_view fewer = in;
    fewer.count = s.n - 1;
    CK_OK(camproj_color_accumulator_create(ctx, &fewer, CAMPROJ_PIXEL_U8, 3, &o, &other));
    CK_STATUS(camproj_color_accumulator_merge(acc, other), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_color_accumulator_destroy(other);
    bad = o, bad.choice = CAMPROJ_CHOICE_CENTRAL;
    CK_OK(camproj_color_accumulator_create(ctx, &in, CAMPROJ_PIXEL_U8, 3, &bad, &other));
    CK_STATUS(camproj_color_accumulator_merge(acc, other), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_color_accumulator_destroy(other);
    result after = result_of(&s, acc);
    same_result(&s, &before, &after, "after refused calls");
    camproj_color_accumulator_stats st;
    CK_OK(camproj_color_accumulator_get_stats(acc, &st));
    ck_assert_uint_eq(st.views, 1);

    /* Results: too small, overlapping the points or each other. */
    camproj_color_accumulator_outputs out;
    memset(&out, 0, sizeof out);
    out.values = after.values, out.count = s.n - 1, out.stride = 3;
    CK_STATUS(camproj_color_accumulator_get_result(acc, &out, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    out.count = s.n, out.values = s.xyz;
    CK_STATUS(camproj_color_accumulator_get_result(acc, &out, NULL), CAMPROJ_ERROR_BUFFER_OVERLAP);
    out.values = after.values, out.views = (uint32_t *)after.values;
    CK_STATUS(camproj_color_accumulator_get_result(acc, &out, NULL), CAMPROJ_ERROR_BUFFER_OVERLAP);
    out.views = NULL;
    CK_STATUS(camproj_color_accumulator_get_result(acc, NULL, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_color_accumulator_get_result(NULL, &out, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_color_accumulator_get_stats(acc, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_color_accumulator_destroy(NULL);
    result_free(&before);
    result_free(&after);
    camproj_color_accumulator_destroy(acc);
    scene_free(&s);
    camproj_context_destroy(ctx);
}
END_TEST

#if CAMPROJ_TEST_HAVE_VULKAN
/* On a Vulkan context, where the views project, render and sample on the device: the
 * reference made of that backend's own camproj_sample_colors() calls, byte for byte. (Not
 * in a build without the backend.) */
START_TEST(the_vulkan_backend_matches_its_own_views)
{
    camproj_context_options params = camproj_context_options_default();
    params.backend = CAMPROJ_BACKEND_VULKAN;
    camproj_context *gpu = NULL;
    if (camproj_context_create(&params, &gpu) != CAMPROJ_OK) {
        const char *require = getenv("CAMPROJ_TEST_REQUIRE_VULKAN");
        ck_assert_msg(!(require && strcmp(require, "0") != 0), "no Vulkan device: %s",
                      camproj_last_error_message());
        TEST_SKIP("no Vulkan device: %s", camproj_last_error_message());
    }
    scene s = make_scene(CAMPROJ_PIXEL_U8, 3);
    camproj_color_accumulator_options o = scene_options(&s, CAMPROJ_CHOICE_NEAREST);
    o.tile_points = 16 * PER_CELL;
    result expected = reference(gpu, &s, &o);
    camproj_color_accumulator *acc = accumulate(gpu, &s, &o, in_order, VIEWS);
    result got = result_of(&s, acc);
    same_result(&s, &expected, &got, "vulkan");
    result_free(&got);
    result_free(&expected);
    camproj_color_accumulator_destroy(acc);
    scene_free(&s);
    camproj_context_destroy(gpu);
}
END_TEST
#endif

/* camproj_camera_may_see_box: a box it rules out holds no point that projects within the
 * margin of the image (200 points drawn in each), and it rules out most boxes far from a
 * view. */
START_TEST(boxes_a_camera_may_see)
{
    camproj_context *ctx = cpu_context(1);
    scene s = make_scene(CAMPROJ_PIXEL_U8, 3);
    test_rng rng = {4711};
    enum { BOXES = 300, INSIDE = 200 };
    double *pts = malloc(3 * INSIDE * sizeof *pts), *uv = malloc(2 * INSIDE * sizeof *uv);
    unsigned char *st = malloc(INSIDE);
    ck_assert(pts && uv && st);
    const double margin = 3.0;
    for (int v = 0; v < VIEWS; v++) {
        camproj_camera unbounded = s.cams[v];
        unbounded.image_width = unbounded.image_height = 0;
        size_t ruled_out = 0;
        for (int b = 0; b < BOXES; b++) {
            const double size = rng_uniform(&rng, 0.5, 12.0);
            camproj_vec3 lo = {rng_uniform(&rng, -20, 110), rng_uniform(&rng, -20, 110),
                               rng_uniform(&rng, -2, 8)};
            camproj_vec3 hi = {lo.x + size, lo.y + size * rng_uniform(&rng, 0.2, 1.5),
                               lo.z + rng_uniform(&rng, 0.0, 4.0)};
            bool may = false;
            CK_OK(camproj_camera_may_see_box(&s.cams[v], lo, hi, margin, &may));
            if (may)
                continue;
            ruled_out++;
            for (int i = 0; i < INSIDE; i++) {
                pts[3 * i] = rng_uniform(&rng, lo.x, hi.x);
                pts[3 * i + 1] = rng_uniform(&rng, lo.y, hi.y);
                pts[3 * i + 2] = rng_uniform(&rng, lo.z, hi.z);
            }
            pts[0] = lo.x, pts[1] = lo.y, pts[2] = lo.z; /* and two corners */
            pts[3] = hi.x, pts[4] = hi.y, pts[5] = hi.z;
            camproj_input_view in = camproj_input_packed(pts, INSIDE, 3, CAMPROJ_SCALAR_FLOAT64);
            camproj_projection_outputs out = {
                camproj_output_packed(uv, INSIDE, 2, CAMPROJ_SCALAR_FLOAT64),
                {0},
                camproj_output_packed(st, INSIDE, 1, CAMPROJ_SCALAR_UINT8)};
            CK_OK(camproj_project_points(ctx, &unbounded, &in, &out, NULL));
            for (int i = 0; i < INSIDE; i++) {
                if (st[i] != CAMPROJ_POINT_OK)
                    continue;
                const bool inside = uv[2 * i] >= -0.5 - margin && uv[2 * i] < W - 0.5 + margin &&
                                    uv[2 * i + 1] >= -0.5 - margin &&
                                    uv[2 * i + 1] < H - 0.5 + margin;
                ck_assert_msg(!inside, "view %d: a point of a box ruled out projects to (%g, %g)",
                              v, uv[2 * i], uv[2 * i + 1]);
            }
        }
        if (v < 6)
            ck_assert_msg(ruled_out > BOXES / 2, "view %d ruled out %zu of %d boxes", v, ruled_out,
                          BOXES);
        else if (v >= 7)
            ck_assert_uint_eq(ruled_out, 0);
    }
    bool may = false;
    const camproj_vec3 lo = {0, 0, 0}, hi = {1, 1, 1}, nan_corner = {NAN, 0, 0};
    CK_STATUS(camproj_camera_may_see_box(&s.cams[0], hi, lo, 0, &may),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_camera_may_see_box(&s.cams[0], nan_corner, hi, 0, &may),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_camera_may_see_box(&s.cams[0], lo, hi, -1, &may),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_camera_may_see_box(&s.cams[0], lo, hi, 0, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_camera sizeless = s.cams[0];
    sizeless.image_width = sizeless.image_height = 0;
    CK_STATUS(camproj_camera_may_see_box(&sizeless, lo, hi, 0, &may),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    const camproj_vec3 everywhere_lo = {-INFINITY, -INFINITY, -INFINITY},
                       everywhere_hi = {INFINITY, INFINITY, INFINITY};
    CK_OK(camproj_camera_may_see_box(&s.cams[0], everywhere_lo, everywhere_hi, 0, &may));
    ck_assert(may);
    free(pts), free(uv), free(st);
    scene_free(&s);
    camproj_context_destroy(ctx);
}
END_TEST

/* An empty cloud: made, views added, an empty result. */
START_TEST(empty_cloud)
{
    camproj_context *ctx = cpu_context(1);
    scene s = make_scene(CAMPROJ_PIXEL_U8, 3);
    camproj_input_view none = {NULL, 0, 24, CAMPROJ_SCALAR_FLOAT64};
    camproj_color_accumulator *acc = NULL;
    CK_OK(camproj_color_accumulator_create(ctx, &none, CAMPROJ_PIXEL_U8, 3, NULL, &acc));
    camproj_image_view image = scene_image(&s, 0);
    CK_OK(camproj_color_accumulator_add_view(acc, 7, &s.cams[0], &image, NULL));
    camproj_color_accumulator_outputs out;
    memset(&out, 0, sizeof out);
    out.stride = 3;
    camproj_point_counts counts;
    CK_OK(camproj_color_accumulator_get_result(acc, &out, &counts));
    for (int k = 0; k < CAMPROJ_POINT_STATUS_COUNT; k++)
        ck_assert_uint_eq(counts.counts[k], 0);
    camproj_color_accumulator_destroy(acc);
    scene_free(&s);
    camproj_context_destroy(ctx);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("color_accumulator");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 300);
    tcase_add_loop_test(tc, every_choice_matches_each_view_alone, 0, 4);
    tcase_add_loop_test(tc, order_threads_and_merges_give_the_same_bytes, 0, 2);
    tcase_add_test(tc, given_depth_images_match_rendered_ones);
    tcase_add_test(tc, a_cloud_in_parts_gives_the_whole_clouds_bytes);
    tcase_add_test(tc, other_pixel_types_and_no_occlusion);
    tcase_add_test(tc, bad_input_changes_nothing);
    tcase_add_test(tc, empty_cloud);
    tcase_add_test(tc, boxes_a_camera_may_see);
#if CAMPROJ_TEST_HAVE_VULKAN
    tcase_add_test(tc, the_vulkan_backend_matches_its_own_views);
#endif
    suite_add_tcase(s, tc);
    return run_suite(s);
}
