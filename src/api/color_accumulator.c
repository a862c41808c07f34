/* Multi-view colouring (camproj/color_accumulator.h): the accumulator, its tiles and their
 * bounding spheres, the per-point votes and how two of them combine. Each view samples
 * through camproj_sample_colors() on the context's backend; which tiles a view meets is
 * host/view_cone.c, and how a view scores a point host/view_scores.h. */
#include "camproj/color_accumulator.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "api/context_internal.h"
#include "api/depth_internal.h"
#include "api/images.h"
#include "api/points_internal.h"
#include "api/remap_internal.h"
#include "api/views.h"
#include "camproj/colors.h"
#include "camproj/depth.h"
#include "core/error.h"
#include "host/pixel_chunks.h"
#include "host/view_cone.h"
#include "host/view_scores.h"

enum {
    CP_POINT_IN_IMAGE = 1, /* some view's image holds it (seen or occluded) */
    CP_POINT_NONFINITE = 2,
};
/* Points a view renders and samples at a time: the tiles it meets, gathered where they are
 * not consecutive. */
enum { CP_BATCH = 1 << 20 };

typedef struct cp_tile {
    double lo[3], hi[3]; /* the bounding box of its finite points */
    bool has_points;     /* a finite point */
} cp_tile;

struct camproj_color_accumulator {
    camproj_context *ctx;
    cp_view points, normals;
    size_t n;
    camproj_pixel_type type;
    unsigned channels;
    size_t pixel_bytes;
    camproj_color_accumulator_options options;
    size_t tile_points, tile_count;
    size_t tiles_with_points; /* those with a finite point: the ones a view may test */
    cp_tile *tiles;
    pthread_mutex_t *locks; /* one per tile: views add and merge tile by tile */
    /* Per point. */
    unsigned char *flags;
    uint32_t *view;       /* the winner (mean: the lowest view that saw it) */
    uint32_t *seen;       /* views that saw it */
    float *score;         /* the winner's (not for the mean) */
    unsigned char *color; /* the winner's (not for the mean) */
    uint64_t *sums;       /* per channel (the mean) */
    /* The views added, sorted. */
    pthread_mutex_t views_lock;
    uint32_t *views;
    size_t view_count, view_capacity;
    camproj_color_accumulator_stats stats; /* under views_lock, views not included */
};

camproj_color_accumulator_options camproj_color_accumulator_options_default(void)
{
    camproj_color_accumulator_options o;
    memset(&o, 0, sizeof o);
    o.sampling = camproj_remap_options_default();
    o.visibility = camproj_visibility_options_default();
    return o;
}

static void tile_bounds(const camproj_color_accumulator *a, size_t t, unsigned char *flags)
{
    const size_t i0 = t * a->tile_points,
                 i1 = i0 + a->tile_points < a->n ? i0 + a->tile_points : a->n;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    bool any = false;
    for (size_t i = i0; i < i1; i++) {
        const double x = cp_view_get(&a->points, i, 0), y = cp_view_get(&a->points, i, 1),
                     z = cp_view_get(&a->points, i, 2);
        if (!(isfinite(x) && isfinite(y) && isfinite(z))) {
            flags[i] = CP_POINT_NONFINITE;
            continue;
        }
        any = true;
        lo[0] = fmin(lo[0], x), lo[1] = fmin(lo[1], y), lo[2] = fmin(lo[2], z);
        hi[0] = fmax(hi[0], x), hi[1] = fmax(hi[1], y), hi[2] = fmax(hi[2], z);
    }
    cp_tile *tile = &a->tiles[t];
    tile->has_points = any;
    for (int k = 0; k < 3; k++)
        tile->lo[k] = lo[k], tile->hi[k] = hi[k];
}

static camproj_status create_checked(camproj_color_accumulator *a, const camproj_input_view *points,
                                     const camproj_color_accumulator_options *o)
{
    CP_CHECK_NOT_NULL(points, "points");
    CP_TRY(cp_check_input_view(points, 3, "points", &a->points));
    a->n = a->points.count;
    if (a->type != CAMPROJ_PIXEL_U8 && a->type != CAMPROJ_PIXEL_U16 && a->type != CAMPROJ_PIXEL_F32)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "pixel_type %d is not U8, U16 or F32",
                        (int)a->type);
    if (a->channels != 1 && a->channels != 3 && a->channels != 4)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "channels is %u, not 1, 3 or 4",
                        a->channels);
    a->pixel_bytes = a->channels * cp_pixel_scalar_size(a->type);
    if ((unsigned)o->choice > CAMPROJ_CHOICE_FRONTAL)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.choice %d is not a camproj_view_choice", (int)o->choice);
    if (o->choice == CAMPROJ_CHOICE_MEAN && a->type == CAMPROJ_PIXEL_F32)
        return cp_error(CAMPROJ_ERROR_UNSUPPORTED,
                        "options.choice mean takes U8 and U16 images, whose sums are exact; "
                        "not F32");
    cp_remap_job job;
    memset(&job, 0, sizeof job);
    CP_TRY(cp_check_remap_options(&o->sampling, a->type, &job));
    if (o->sampling.border == CAMPROJ_BORDER_TRANSPARENT)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.sampling.border transparent: a point has no value to keep");
    cp_visibility_rules rules;
    CP_TRY(cp_check_visibility_options(&o->visibility, &rules));
    camproj_depth_options depth = o->visibility.depth;
    depth.empty_value = NAN;
    cp_depth_rules depth_rules;
    CP_TRY(cp_check_depth_options(&depth, false, &depth_rules));
    if (o->choice == CAMPROJ_CHOICE_FRONTAL) {
        CP_TRY(cp_check_input_view(&o->normals, 3, "options.normals", &a->normals));
        if (a->normals.count != a->n)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                            "options.normals has %zu elements for %zu points", a->normals.count,
                            a->n);
    } else if (o->normals.data || o->normals.count) {
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.normals are for the frontal choice only, not %s",
                        camproj_view_choice_name(o->choice));
    }
    a->options = *o;
    a->tile_points = o->tile_points ? o->tile_points : 65536;
    a->tile_count = a->n / a->tile_points + (a->n % a->tile_points != 0);

    const size_t n = a->n ? a->n : 1;
    const bool mean = o->choice == CAMPROJ_CHOICE_MEAN;
    if (n > SIZE_MAX / (a->pixel_bytes + 16 * sizeof(uint64_t)))
        return cp_error(CAMPROJ_ERROR_SIZE_OVERFLOW, "%zu points overflow the accumulator", n);
    a->tiles = calloc(a->tile_count ? a->tile_count : 1, sizeof *a->tiles);
    a->locks = calloc(a->tile_count ? a->tile_count : 1, sizeof *a->locks);
    a->flags = calloc(n, 1);
    a->view = malloc(n * sizeof *a->view);
    a->seen = calloc(n, sizeof *a->seen);
    if (mean)
        a->sums = calloc(n * a->channels, sizeof *a->sums);
    else
        a->score = malloc(n * sizeof *a->score), a->color = calloc(n, a->pixel_bytes);
    if (!a->tiles || !a->locks || !a->flags || !a->view || !a->seen ||
        (mean ? !a->sums : !a->score || !a->color))
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate the state of %zu points",
                        a->n);
    for (size_t t = 0; t < a->tile_count; t++)
        pthread_mutex_init(&a->locks[t], NULL);
    for (size_t i = 0; i < a->n; i++)
        a->view[i] = CAMPROJ_NO_VIEW;
    const int team = cp_host_team(a->ctx, a->n, 1u << 18);
    const long long tiles = (long long)a->tile_count;
#pragma omp parallel for num_threads(team) schedule(static)
    for (long long t = 0; t < tiles; t++)
        tile_bounds(a, (size_t)t, a->flags);
    for (size_t t = 0; t < a->tile_count; t++)
        a->tiles_with_points += a->tiles[t].has_points;
    return CAMPROJ_OK;
}

camproj_status camproj_color_accumulator_create(camproj_context *ctx,
                                                const camproj_input_view *points,
                                                camproj_pixel_type pixel_type, unsigned channels,
                                                const camproj_color_accumulator_options *options,
                                                camproj_color_accumulator **out)
{
    CP_CHECK_NOT_NULL(out, "out");
    *out = NULL;
    CP_CHECK_NOT_NULL(ctx, "ctx");
    camproj_color_accumulator *a = calloc(1, sizeof *a);
    if (!a)
        return cp_report(ctx, __func__,
                         cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate an accumulator"));
    a->ctx = ctx;
    cp_context_retain(ctx);
    pthread_mutex_init(&a->views_lock, NULL);
    a->type = pixel_type;
    a->channels = channels;
    const camproj_color_accumulator_options defaults = camproj_color_accumulator_options_default();
    camproj_status s = create_checked(a, points, options ? options : &defaults);
    if (s != CAMPROJ_OK) {
        camproj_color_accumulator_destroy(a);
        return cp_report(ctx, __func__, s);
    }
    *out = a;
    return CAMPROJ_OK;
}

void camproj_color_accumulator_destroy(camproj_color_accumulator *a)
{
    if (!a)
        return;
    if (a->locks)
        for (size_t t = 0; t < a->tile_count; t++)
            pthread_mutex_destroy(&a->locks[t]);
    pthread_mutex_destroy(&a->views_lock);
    free(a->tiles);
    free(a->locks);
    free(a->flags);
    free(a->view);
    free(a->seen);
    free(a->score);
    free(a->color);
    free(a->sums);
    free(a->views);
    cp_context_release(a->ctx);
    free(a);
}

camproj_status camproj_color_accumulator_get_stats(const camproj_color_accumulator *accumulator,
                                                   camproj_color_accumulator_stats *out)
{
    CP_CHECK_NOT_NULL(accumulator, "accumulator");
    CP_CHECK_NOT_NULL(out, "out");
    camproj_color_accumulator *a = (camproj_color_accumulator *)accumulator; /* its lock */
    pthread_mutex_lock(&a->views_lock);
    *out = a->stats;
    out->views = a->view_count;
    pthread_mutex_unlock(&a->views_lock);
    return CAMPROJ_OK;
}

/* The position of `view` in the sorted list, and whether it is there. */
static size_t find_view(const uint32_t *views, size_t count, uint32_t view, bool *found)
{
    size_t lo = 0, hi = count;
    while (lo < hi) {
        const size_t mid = lo + (hi - lo) / 2;
        if (views[mid] < view)
            lo = mid + 1;
        else
            hi = mid;
    }
    *found = lo < count && views[lo] == view;
    return lo;
}

/* Adds `view` to the list (views_lock held); fails if it is there. */
static camproj_status reserve_view(camproj_color_accumulator *a, uint32_t view)
{
    bool found;
    const size_t at = find_view(a->views, a->view_count, view, &found);
    if (found)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "view %u was already added", view);
    if (a->view_count == a->view_capacity) {
        const size_t capacity = a->view_capacity ? 2 * a->view_capacity : 64;
        uint32_t *grown = realloc(a->views, capacity * sizeof *grown);
        if (!grown)
            return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot grow the list of views");
        a->views = grown, a->view_capacity = capacity;
    }
    memmove(a->views + at + 1, a->views + at, (a->view_count - at) * sizeof *a->views);
    a->views[at] = view;
    a->view_count++;
    return CAMPROJ_OK;
}

static void release_view(camproj_color_accumulator *a, uint32_t view)
{
    pthread_mutex_lock(&a->views_lock);
    bool found;
    const size_t at = find_view(a->views, a->view_count, view, &found);
    if (found) {
        memmove(a->views + at, a->views + at + 1, (a->view_count - at - 1) * sizeof *a->views);
        a->view_count--;
    }
    pthread_mutex_unlock(&a->views_lock);
}

/* One view's vote for point i (tile lock held): its score, colour bytes and index. */
static void vote(camproj_color_accumulator *a, size_t i, float score, const unsigned char *color,
                 uint32_t view)
{
    a->flags[i] |= CP_POINT_IN_IMAGE;
    if (a->sums) {
        uint64_t *sum = a->sums + i * a->channels;
        for (unsigned c = 0; c < a->channels; c++) {
            if (a->type == CAMPROJ_PIXEL_U8) {
                sum[c] += color[c];
            } else {
                uint16_t v;
                memcpy(&v, color + 2 * c, sizeof v);
                sum[c] += v;
            }
        }
        if (a->seen[i] == 0 || view < a->view[i])
            a->view[i] = view;
    } else if (a->seen[i] == 0 || score < a->score[i] ||
               (score == a->score[i] && view < a->view[i])) {
        a->score[i] = score;
        a->view[i] = view;
        cp_copy_pixel(a->color + i * a->pixel_bytes, color, a->pixel_bytes);
    }
    a->seen[i]++;
}

typedef struct cp_view_pass {
    const camproj_camera *camera;
    uint32_t index;
    bool parallel;
    const camproj_image_view *image;
    camproj_color_options sampling;
    const size_t *kept; /* the tiles the view meets */
    size_t kept_count;
    /* One batch's scratch: its points gathered, their samples, statuses and scores. */
    double *gathered;
    unsigned char *values;
    unsigned char *status;
    float *scores;
} cp_view_pass;

static size_t tile_size(const camproj_color_accumulator *a, size_t t)
{
    const size_t i0 = t * a->tile_points;
    return a->n - i0 < a->tile_points ? a->n - i0 : a->tile_points;
}

/* The points a batch of the kept tiles may hold: CP_BATCH, or the largest kept tile. */
static size_t batch_capacity(const camproj_color_accumulator *a, const size_t *kept,
                             size_t kept_count)
{
    size_t m = CP_BATCH;
    for (size_t k = 0; k < kept_count; k++)
        m = tile_size(a, kept[k]) > m ? tile_size(a, kept[k]) : m;
    return m;
}

/* The end of the batch of kept tiles that starts at k0: tiles up to CP_BATCH points (at
 * least one). */
static size_t batch_end(const camproj_color_accumulator *a, const cp_view_pass *p, size_t k0)
{
    size_t k1 = k0 + 1, points = tile_size(a, p->kept[k0]);
    while (k1 < p->kept_count && points + tile_size(a, p->kept[k1]) <= CP_BATCH)
        points += tile_size(a, p->kept[k1++]);
    return k1;
}

/* The points of kept tiles [k0, k1) as one view: the caller's own where the tiles are
 * consecutive, else gathered (as float64) into p->gathered. */
static camproj_input_view batch_points(const camproj_color_accumulator *a, const cp_view_pass *p,
                                       size_t k0, size_t k1)
{
    const size_t first = p->kept[k0];
    size_t m = 0;
    for (size_t k = k0; k < k1; k++)
        m += tile_size(a, p->kept[k]);
    if (p->kept[k1 - 1] - first == k1 - 1 - k0) {
        camproj_input_view v = {a->points.data + first * a->tile_points * a->points.stride, m,
                                a->points.stride, a->points.type};
        return v;
    }
    size_t at = 0;
    for (size_t k = k0; k < k1; k++) {
        const size_t i0 = p->kept[k] * a->tile_points, count = tile_size(a, p->kept[k]);
        for (size_t j = 0; j < count; j++, at++)
            for (unsigned c = 0; c < 3; c++)
                p->gathered[3 * at + c] = cp_view_get(&a->points, i0 + j, c);
    }
    return camproj_input_packed(p->gathered, m, 3, CAMPROJ_SCALAR_FLOAT64);
}

/* Samples kept tiles [k0, k1) in one call, scores what the view sees, and votes tile by
 * tile under each tile's lock. */
static camproj_status add_batch(camproj_color_accumulator *a, const cp_view_pass *p, size_t k0,
                                size_t k1)
{
    const camproj_input_view in = batch_points(a, p, k0, k1);
    camproj_color_outputs outs = {
        p->values, in.count, a->pixel_bytes, {p->status, in.count, 1, CAMPROJ_SCALAR_UINT8}};
    CP_TRY(camproj_sample_colors(a->ctx, p->camera, &in, p->image, &p->sampling, &outs, NULL));
    const camproj_extrinsics *e = &p->camera->extrinsics;
    const bool frontal = a->options.choice == CAMPROJ_CHOICE_FRONTAL;
    size_t j = 0;
    for (size_t k = k0; k < k1; k++) {
        const size_t i0 = p->kept[k] * a->tile_points, count = tile_size(a, p->kept[k]);
        for (size_t q = 0; q < count && a->options.choice != CAMPROJ_CHOICE_MEAN; q++) {
            if (p->status[j + q] != CAMPROJ_POINT_OK)
                continue;
            const double x[3] = {cp_view_get(&a->points, i0 + q, 0),
                                 cp_view_get(&a->points, i0 + q, 1),
                                 cp_view_get(&a->points, i0 + q, 2)};
            double xc[3], nc[3] = {0.0, 0.0, 0.0};
            for (int r = 0; r < 3; r++)
                xc[r] = e->R.m[r][0] * x[0] + e->R.m[r][1] * x[1] + e->R.m[r][2] * x[2];
            xc[0] += e->t.x, xc[1] += e->t.y, xc[2] += e->t.z;
            if (frontal) {
                const double nw[3] = {cp_view_get(&a->normals, i0 + q, 0),
                                      cp_view_get(&a->normals, i0 + q, 1),
                                      cp_view_get(&a->normals, i0 + q, 2)};
                for (int r = 0; r < 3; r++)
                    nc[r] = e->R.m[r][0] * nw[0] + e->R.m[r][1] * nw[1] + e->R.m[r][2] * nw[2];
            }
            p->scores[j + q] = cp_view_score(a->options.choice, p->parallel, xc, nc);
        }
        pthread_mutex_lock(&a->locks[p->kept[k]]);
        for (size_t q = 0; q < count; q++) {
            if (p->status[j + q] == CAMPROJ_POINT_OK)
                vote(a, i0 + q, p->scores[j + q], p->values + (j + q) * a->pixel_bytes, p->index);
            else if (p->status[j + q] == CAMPROJ_POINT_OCCLUDED)
                a->flags[i0 + q] |= CP_POINT_IN_IMAGE;
        }
        pthread_mutex_unlock(&a->locks[p->kept[k]]);
        j += count;
    }
    return CAMPROJ_OK;
}

/* The depth image of the points of the kept tiles (NaN where none), rendered batch by batch
 * and combined by the minimum, which is the image of all of them. */
static camproj_status render_view_depth(const camproj_color_accumulator *a,
                                        const cp_view_pass *p, float *depth)
{
    const camproj_camera *camera = p->camera;
    const size_t w = camera->image_width, h = camera->image_height, pixels = w * h;
    camproj_depth_options o = a->options.visibility.depth;
    o.empty_value = NAN;
    float *part = NULL;
    camproj_status s = CAMPROJ_OK;
    for (size_t k0 = 0; k0 < p->kept_count && s == CAMPROJ_OK;) {
        const size_t k1 = batch_end(a, p, k0);
        const bool direct = k0 == 0;
        if (!direct && !part && !(part = malloc(pixels * sizeof *part)))
            return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate a %zux%zu depth image", w,
                            h);
        const camproj_input_view in = batch_points(a, p, k0, k1);
        camproj_depth_outputs outs;
        memset(&outs, 0, sizeof outs);
        outs.depth = (camproj_image_view){direct ? depth : part, (uint32_t)w, (uint32_t)h,
                                          w * sizeof(float),     1,           CAMPROJ_PIXEL_F32};
        s = camproj_render_depth(a->ctx, camera, &in, &o, &outs, NULL);
        if (s == CAMPROJ_OK && !direct)
            for (size_t q = 0; q < pixels; q++)
                if (!isnan(part[q]) && (isnan(depth[q]) || part[q] < depth[q]))
                    depth[q] = part[q];
        k0 = k1;
    }
    free(part);
    return s;
}

camproj_status camproj_camera_may_see_box(const camproj_camera *camera, camproj_vec3 lo,
                                          camproj_vec3 hi, double margin, bool *out)
{
    CP_CHECK_NOT_NULL(camera, "camera");
    CP_CHECK_NOT_NULL(out, "out");
    CP_TRY(camproj_camera_validate(camera));
    if (camera->image_width == 0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "camera has no image size");
    if (!(isfinite(margin) && margin >= 0.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "margin must be finite and >= 0, not %g",
                        margin);
    if (!(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "lo (%g, %g, %g) is not below hi (%g, %g, %g)", lo.x, lo.y, lo.z, hi.x,
                        hi.y, hi.z);
    const cp_view_cone cone = cp_view_cone_of(camera, margin);
    const double l[3] = {lo.x, lo.y, lo.z}, h[3] = {hi.x, hi.y, hi.z};
    *out = cp_view_cone_meets_box(&cone, l, h);
    return CAMPROJ_OK;
}

/* The tiles (with points) the view's cone meets, in order, and their count; NULL when out
 * of memory. */
static size_t *kept_tiles(const camproj_color_accumulator *a, const camproj_camera *camera,
                          size_t *count)
{
    const double margin = (double)a->options.visibility.depth.splat_radius + 2.0;
    const cp_view_cone cone = cp_view_cone_of(camera, margin);
    size_t *kept = malloc((a->tile_count ? a->tile_count : 1) * sizeof *kept);
    *count = 0;
    if (!kept)
        return NULL;
    for (size_t t = 0; t < a->tile_count; t++)
        if (a->tiles[t].has_points && cp_view_cone_meets_box(&cone, a->tiles[t].lo, a->tiles[t].hi))
            kept[(*count)++] = t;
    return kept;
}

static camproj_status render_depth_checked(const camproj_color_accumulator *a,
                                           const camproj_camera *camera,
                                           const camproj_image_view *depth, bool *met)
{
    CP_CHECK_NOT_NULL(camera, "camera");
    CP_CHECK_NOT_NULL(depth, "depth");
    CP_TRY(camproj_camera_validate(camera));
    if (camera->image_width == 0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "camera has no image size: the depth image needs one");
    cp_image dm;
    CP_TRY(cp_check_image(depth, 1, "depth", &dm));
    if (dm.type != CAMPROJ_PIXEL_F32 || dm.channels != 1)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "depth is not one-channel F32");
    if (dm.width != camera->image_width || dm.height != camera->image_height)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "depth is %zux%zu but the camera's image is %ux%u", dm.width, dm.height,
                        camera->image_width, camera->image_height);
    const cp_image points = cp_view_span(&a->points), normals = cp_view_span(&a->normals);
    if ((points.data && cp_images_overlap(&dm, &points)) ||
        (normals.data && cp_images_overlap(&dm, &normals)))
        return cp_error(CAMPROJ_ERROR_BUFFER_OVERLAP, "depth overlaps the accumulator's points");
    size_t kept_count = 0;
    size_t *kept = kept_tiles(a, camera, &kept_count);
    if (!kept)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate the list of tiles");
    if (met)
        *met = kept_count > 0;
    cp_view_pass p;
    memset(&p, 0, sizeof p);
    p.camera = camera;
    p.kept = kept;
    p.kept_count = kept_count;
    const size_t m = batch_capacity(a, kept, kept_count);
    p.gathered = kept_count > 0 ? malloc(m * 3 * sizeof *p.gathered) : NULL;
    camproj_status s = kept_count == 0 || p.gathered
                           ? CAMPROJ_OK
                           : cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY,
                                      "cannot allocate a batch of %zu points", m);
    /* Rendered into a packed image, then combined into the caller's (any stride). */
    const size_t w = camera->image_width, h = camera->image_height;
    float *packed = NULL;
    if (s == CAMPROJ_OK && kept_count > 0) {
        packed = w * h <= SIZE_MAX / sizeof(float) ? malloc(w * h * sizeof(float)) : NULL;
        s = packed ? render_view_depth(a, &p, packed)
                   : cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate a %zux%zu depth image",
                              w, h);
    }
    if (s == CAMPROJ_OK && packed)
        for (size_t y = 0; y < h; y++) {
            unsigned char *row = dm.data + y * dm.stride;
            for (size_t x = 0; x < w; x++) {
                float held, mine = packed[y * w + x];
                memcpy(&held, row + 4 * x, sizeof held);
                if (!isnan(mine) && (isnan(held) || mine < held))
                    memcpy(row + 4 * x, &mine, sizeof mine);
            }
        }
    free(packed);
    free(p.gathered);
    free(kept);
    return s;
}

camproj_status camproj_color_accumulator_render_depth(const camproj_color_accumulator *accumulator,
                                                      const camproj_camera *camera,
                                                      const camproj_image_view *depth, bool *met)
{
    CP_CHECK_NOT_NULL(accumulator, "accumulator");
    return cp_report(accumulator->ctx, __func__,
                     render_depth_checked(accumulator, camera, depth, met));
}

static camproj_status check_view(const camproj_color_accumulator *a, const camproj_camera *camera,
                                 const camproj_image_view *image, const camproj_image_view *depth)
{
    CP_CHECK_NOT_NULL(camera, "camera");
    CP_CHECK_NOT_NULL(image, "image");
    CP_TRY(camproj_camera_validate(camera));
    if (camera->image_width == 0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "camera has no image size: a view needs one (its photograph's)");
    cp_image im;
    CP_TRY(cp_check_image(image, 0, "image", &im));
    if (im.type != a->type || im.channels != a->channels)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "image has type %d and %u channels; the accumulator's are %d and %u",
                        (int)im.type, im.channels, (int)a->type, a->channels);
    if (im.width != camera->image_width || im.height != camera->image_height)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "image is %zux%zu but the camera's image is %ux%u", im.width, im.height,
                        camera->image_width, camera->image_height);
    if (depth && !a->options.no_occlusion) {
        cp_image dm;
        CP_TRY(cp_check_image(depth, 1, "depth", &dm));
        if (dm.type != CAMPROJ_PIXEL_F32 && dm.type != CAMPROJ_PIXEL_U16)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "depth is not F32 or U16");
        if (dm.width != im.width || dm.height != im.height)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "depth is %zux%zu, image %zux%zu",
                            dm.width, dm.height, im.width, im.height);
    }
    return CAMPROJ_OK;
}

static camproj_status add_view_checked(camproj_color_accumulator *a, uint32_t index,
                                       const camproj_camera *camera,
                                       const camproj_image_view *image,
                                       const camproj_image_view *depth)
{
    if (index == CAMPROJ_NO_VIEW)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "view_index %u is CAMPROJ_NO_VIEW", index);
    CP_TRY(check_view(a, camera, image, depth));
    pthread_mutex_lock(&a->views_lock);
    camproj_status s = reserve_view(a, index);
    pthread_mutex_unlock(&a->views_lock);
    CP_TRY(s);

    const bool occlusion = !a->options.no_occlusion;
    size_t kept_count = 0;
    size_t *kept = kept_tiles(a, camera, &kept_count);
    if (!kept) {
        release_view(a, index);
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate the list of tiles");
    }

    cp_view_pass p;
    memset(&p, 0, sizeof p);
    p.camera = camera;
    p.index = index;
    p.parallel = camera->model != CAMPROJ_CAMERA_PERSPECTIVE;
    p.image = image;
    p.sampling = camproj_color_options_default();
    p.sampling.sampling = a->options.sampling;
    p.sampling.occlusion_aware = occlusion;
    p.sampling.visibility = a->options.visibility;
    p.kept = kept;
    p.kept_count = kept_count;
    float *rendered = NULL;
    const size_t m = batch_capacity(a, kept, kept_count);
    p.gathered = malloc(m * 3 * sizeof *p.gathered);
    p.values = malloc(m * a->pixel_bytes);
    p.status = malloc(m);
    p.scores = malloc(m * sizeof *p.scores);
    s = p.gathered && p.values && p.status && p.scores
            ? CAMPROJ_OK
            : cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate a batch of %zu points", m);
    camproj_image_view rendered_view;
    if (s == CAMPROJ_OK && occlusion && !depth && kept_count > 0) {
        const size_t w = camera->image_width, h = camera->image_height;
        rendered = w * h <= SIZE_MAX / sizeof(float) ? malloc(w * h * sizeof(float)) : NULL;
        if (!rendered)
            s = cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate a %zux%zu depth image", w,
                         h);
        else
            s = render_view_depth(a, &p, rendered);
        rendered_view = (camproj_image_view){rendered,          (uint32_t)w, (uint32_t)h,
                                             w * sizeof(float), 1,           CAMPROJ_PIXEL_F32};
        p.sampling.depth = &rendered_view;
        p.sampling.visibility.depth.empty_value = NAN;
    } else if (occlusion) {
        p.sampling.depth = depth;
    }
    size_t added = 0, points = 0;
    for (size_t k0 = 0; k0 < kept_count && s == CAMPROJ_OK;) {
        const size_t k1 = batch_end(a, &p, k0);
        s = add_batch(a, &p, k0, k1);
        added += s == CAMPROJ_OK;
        for (; k0 < k1; k0++)
            points += tile_size(a, kept[k0]);
    }
    if (s != CAMPROJ_OK && added == 0) {
        release_view(a, index);
    } else {
        pthread_mutex_lock(&a->views_lock);
        a->stats.tiles_tested += kept_count;
        a->stats.tiles_skipped += a->tiles_with_points - kept_count;
        a->stats.points_tested += points;
        pthread_mutex_unlock(&a->views_lock);
    }
    free(rendered);
    free(p.gathered);
    free(p.values);
    free(p.status);
    free(p.scores);
    free(kept);
    return s;
}

camproj_status camproj_color_accumulator_add_view(camproj_color_accumulator *accumulator,
                                                  uint32_t view_index, const camproj_camera *camera,
                                                  const camproj_image_view *image,
                                                  const camproj_image_view *depth)
{
    CP_CHECK_NOT_NULL(accumulator, "accumulator");
    return cp_report(accumulator->ctx, __func__,
                     add_view_checked(accumulator, view_index, camera, image, depth));
}

static camproj_status merge_checked(camproj_color_accumulator *a,
                                    const camproj_color_accumulator *b)
{
    CP_CHECK_NOT_NULL(b, "other");
    if (a == b)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "other is the accumulator itself");
    if (a->n != b->n || a->type != b->type || a->channels != b->channels ||
        a->options.choice != b->options.choice)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "other colours %zu points of type %d, %u channels, by %s; this one %zu "
                        "of type %d, %u channels, by %s",
                        b->n, (int)b->type, b->channels,
                        camproj_view_choice_name(b->options.choice), a->n, (int)a->type,
                        a->channels, camproj_view_choice_name(a->options.choice));
    pthread_mutex_lock(&a->views_lock);
    camproj_status s = CAMPROJ_OK;
    for (size_t k = 0; k < b->view_count && s == CAMPROJ_OK; k++) {
        bool found;
        find_view(a->views, a->view_count, b->views[k], &found);
        if (found)
            s = cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "view %u is in both accumulators",
                         b->views[k]);
    }
    if (s == CAMPROJ_OK && a->view_count + b->view_count > a->view_capacity) {
        uint32_t *grown = realloc(a->views, (a->view_count + b->view_count) * sizeof *grown);
        if (grown)
            a->views = grown, a->view_capacity = a->view_count + b->view_count;
        else
            s = cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot grow the list of views");
    }
    for (size_t k = 0; k < b->view_count && s == CAMPROJ_OK; k++)
        s = reserve_view(a, b->views[k]);
    if (s == CAMPROJ_OK) {
        a->stats.tiles_tested += b->stats.tiles_tested;
        a->stats.tiles_skipped += b->stats.tiles_skipped;
        a->stats.points_tested += b->stats.points_tested;
    }
    pthread_mutex_unlock(&a->views_lock);
    CP_TRY(s);
    for (size_t t = 0; t < a->tile_count; t++) {
        const size_t i0 = t * a->tile_points;
        const size_t i1 = a->n - i0 < a->tile_points ? a->n : i0 + a->tile_points;
        pthread_mutex_lock(&a->locks[t]);
        for (size_t i = i0; i < i1; i++) {
            a->flags[i] |= b->flags[i] & CP_POINT_IN_IMAGE;
            if (b->seen[i] == 0)
                continue;
            if (a->sums) {
                for (unsigned c = 0; c < a->channels; c++)
                    a->sums[i * a->channels + c] += b->sums[i * a->channels + c];
                if (a->seen[i] == 0 || b->view[i] < a->view[i])
                    a->view[i] = b->view[i];
            } else if (a->seen[i] == 0 || b->score[i] < a->score[i] ||
                       (b->score[i] == a->score[i] && b->view[i] < a->view[i])) {
                a->score[i] = b->score[i];
                a->view[i] = b->view[i];
                cp_copy_pixel(a->color + i * a->pixel_bytes, b->color + i * a->pixel_bytes,
                              a->pixel_bytes);
            }
            a->seen[i] += b->seen[i];
        }
        pthread_mutex_unlock(&a->locks[t]);
    }
    return CAMPROJ_OK;
}

camproj_status camproj_color_accumulator_merge(camproj_color_accumulator *accumulator,
                                               const camproj_color_accumulator *other)
{
    CP_CHECK_NOT_NULL(accumulator, "accumulator");
    return cp_report(accumulator->ctx, __func__, merge_checked(accumulator, other));
}

/* The mean of `count` samples summing to `sum`, rounded half up. */
static uint64_t rounded_mean(uint64_t sum, uint32_t count)
{
    return (sum + count / 2) / count;
}

static camproj_status result_checked(const camproj_color_accumulator *a,
                                     const camproj_color_accumulator_outputs *o,
                                     camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(o, "outputs");
    cp_view outs[4], ins[2] = {a->points, a->normals};
    CP_TRY(cp_check_record_view(o->values, o->count, o->stride, a->pixel_bytes, a->n,
                                "outputs.values", &outs[0]));
    memset(&outs[1], 0, sizeof outs[1]), memset(&outs[2], 0, sizeof outs[2]);
    if (o->views)
        CP_TRY(cp_check_record_view(o->views, a->n, o->views_stride ? o->views_stride : 4, 4, a->n,
                                    "outputs.views", &outs[1]));
    if (o->view_counts)
        CP_TRY(cp_check_record_view(o->view_counts, a->n,
                                    o->view_counts_stride ? o->view_counts_stride : 4, 4, a->n,
                                    "outputs.view_counts", &outs[2]));
    CP_TRY(cp_check_output_view(&o->status, 1, a->n, true, false, "outputs.status", &outs[3]));
    static const char *const out_names[4] = {"outputs.values", "outputs.views",
                                             "outputs.view_counts", "outputs.status"};
    static const char *const in_names[2] = {"points", "options.normals"};
    CP_TRY(cp_check_no_overlap(outs, out_names, 4, ins, in_names, 2));
    size_t local[CAMPROJ_POINT_STATUS_COUNT] = {0};
    const float nan = NAN;
    for (size_t i = 0; i < a->n; i++) {
        unsigned char *value = outs[0].data + i * outs[0].stride;
        unsigned status;
        if (a->flags[i] & CP_POINT_NONFINITE)
            status = CAMPROJ_POINT_NONFINITE;
        else if (a->seen[i])
            status = CAMPROJ_POINT_OK;
        else if (a->flags[i] & CP_POINT_IN_IMAGE)
            status = CAMPROJ_POINT_OCCLUDED;
        else
            status = CAMPROJ_POINT_OUTSIDE_IMAGE;
        local[status]++;
        if (!a->seen[i]) {
            if (a->type == CAMPROJ_PIXEL_F32)
                for (unsigned c = 0; c < a->channels; c++)
                    memcpy(value + 4 * c, &nan, 4);
            else
                memset(value, 0, a->pixel_bytes);
        } else if (a->sums) {
            for (unsigned c = 0; c < a->channels; c++) {
                const uint64_t mean = rounded_mean(a->sums[i * a->channels + c], a->seen[i]);
                if (a->type == CAMPROJ_PIXEL_U8) {
                    value[c] = (unsigned char)mean;
                } else {
                    const uint16_t v = (uint16_t)mean;
                    memcpy(value + 2 * c, &v, 2);
                }
            }
        } else {
            memcpy(value, a->color + i * a->pixel_bytes, a->pixel_bytes);
        }
        if (outs[1].data)
            memcpy(outs[1].data + i * outs[1].stride, &a->view[i], 4);
        if (outs[2].data)
            memcpy(outs[2].data + i * outs[2].stride, &a->seen[i], 4);
        if (outs[3].data)
            cp_view_set_status(&outs[3], i, status);
    }
    if (counts)
        for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++)
            counts->counts[s] = local[s];
    return CAMPROJ_OK;
}

camproj_status
camproj_color_accumulator_get_result(const camproj_color_accumulator *accumulator,
                                     const camproj_color_accumulator_outputs *outputs,
                                     camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(accumulator, "accumulator");
    return cp_report(accumulator->ctx, __func__, result_checked(accumulator, outputs, counts));
}
