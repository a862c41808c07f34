/* Depth rendering (camproj/depth.h): validation, then chunks of points projected by the
 * context's backend and z-buffered on the host. */
#include "camproj/depth.h"

#include <float.h>
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "api/context_internal.h"
#include "api/depth_internal.h"
#include "api/host_variants.h"
#include "api/images.h"
#include "api/points_internal.h"
#include "api/views.h"
#include "api/zbuffer_bins.h"
#include "backend.h"
#include "core/camera_internal.h"
#include "core/error.h"
#include "core/zbuffer.h"

#define CP_DEPTH_MAX_RADIUS 64u
#define CP_DEPTH_MAX_POINTS ((size_t)UINT32_MAX - 1)

camproj_depth_options camproj_depth_options_default(void)
{
    camproj_depth_options o;
    memset(&o, 0, sizeof o);
    return o;
}

camproj_status cp_check_depth_options(const camproj_depth_options *o, bool u16, cp_depth_rules *r)
{
    if (o->measure != CAMPROJ_DEPTH_Z && o->measure != CAMPROJ_DEPTH_RANGE)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.measure %d is not a camproj_depth_measure", (int)o->measure);
    if (isnan(o->min_depth) || o->min_depth == INFINITY)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.min_depth must be finite or -INFINITY, not %g", o->min_depth);
    if (o->max_depth != 0.0 && !(isfinite(o->max_depth) && o->max_depth > o->min_depth))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.max_depth %g must be 0 (no limit) or finite and above "
                        "min_depth %g",
                        o->max_depth, o->min_depth);
    if (o->splat_radius > CP_DEPTH_MAX_RADIUS)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "options.splat_radius %u is above %u",
                        o->splat_radius, CP_DEPTH_MAX_RADIUS);
    if (o->units_per_metre != 0.0 && !(isfinite(o->units_per_metre) && o->units_per_metre > 0.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.units_per_metre must be finite and positive, not %g",
                        o->units_per_metre);
    r->measure = o->measure;
    r->min_depth = o->min_depth;
    r->max_depth = o->max_depth == 0.0 ? INFINITY : o->max_depth;
    r->radius = (int64_t)o->splat_radius;
    r->units_per_metre = o->units_per_metre == 0.0 ? 1000.0 : o->units_per_metre;
    r->u16 = u16;
    if (u16) {
        double e = o->empty_value;
        if (!(e >= 0.0 && e <= 65535.0 && e == floor(e)))
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                            "options.empty_value %g must be an integer in [0, 65535] for a U16 "
                            "depth image",
                            e);
        r->empty_u16 = (uint16_t)e;
        /* What a U16 pixel can hold: 0 .. 65535 units, rounded (half-way rounds up). */
        if (r->min_depth < 0.0)
            r->min_depth = 0.0;
        double top = 65535.5 / r->units_per_metre;
        if (top < r->max_depth)
            r->max_depth = nextafter(top, 0.0);
    } else {
        double e = o->empty_value;
        if (isfinite(e) && fabs(e) > (double)FLT_MAX)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                            "options.empty_value %g is beyond float32's range", e);
        r->empty_f32 = (float)e;
    }
    return CAMPROJ_OK;
}

/* A chunk's scratch: the backend's pixels, depths and statuses. */
typedef struct depth_chunk {
    double *uv, *z;
    unsigned char *status;
} depth_chunk;

/* Points [first, first + m) projected by the context's backend into packed float64 pixels
 * and depths and a status each (the scratch of every chunked pass here). */
static camproj_status project_chunk(camproj_context *ctx, const cp_project_job *base,
                                    const cp_view *points, size_t first, size_t m, double *uv,
                                    double *z, unsigned char *status)
{
    cp_project_job job = *base;
    job.points = *points;
    job.points.data = points->data + first * points->stride;
    job.points.count = m;
    job.pixels = (cp_view){(unsigned char *)uv, m, 2 * sizeof(double), CAMPROJ_SCALAR_FLOAT64, 2,
                           2 * sizeof(double)};
    job.depth = (cp_view){(unsigned char *)z, m, sizeof(double), CAMPROJ_SCALAR_FLOAT64, 1,
                          sizeof(double)};
    job.status = (cp_view){status, m, 1, CAMPROJ_SCALAR_UINT8, 1, 1};
    cp_counts ignored = {0};
    return ctx->ops->project_points(ctx, &job, ignored);
}


/* What the pass over a projected chunk reads. */
typedef struct key_pass {
    const depth_chunk *c;
    const cp_depth_rules *r;
    const cp_view *points;
    size_t first;
    cp_vec3 centre;
    cp_zbuffer_bins *bins;
} key_pass;

/* Points [k0, k1) of the chunk, by thread t: each one's status into `local`, and the
 * footprints of those that write into the thread's bins; adds the records to `records`. The
 * counts of the common statuses stay in registers: an increment of the table per point
 * would wait on the one before. */
static inline __attribute__((always_inline)) void
key_pass_points(const key_pass *p, size_t k0, size_t k1, size_t t,
                size_t local[CAMPROJ_POINT_STATUS_COUNT], size_t *records)
{
    const depth_chunk *c = p->c;
    const cp_depth_rules *r = p->r;
    const cp_zbuffer *zb = p->bins->zb;
    size_t ok = 0, outside = 0, nonfinite = 0, added = 0;
    if (p->bins->compact && r->measure == CAMPROJ_DEPTH_Z) {
        /* The common case on its own, its constants in registers: depth only, one pixel a
         * point, the depth the backend's z. The same rules as the general loop below. */
        const double width = (double)zb->width, height = (double)zb->height;
        const double lo = r->min_depth, hi = r->max_depth;
        const bool zero_excluded = lo == 0.0;
        const cp_zbin_compact bins = cp_zbin_compact_of(p->bins, t);
        const unsigned char *const status = c->status;
        const double *const uv = c->uv, *const z = c->z;
        for (size_t k = k0; k < k1; k++) {
            const unsigned s = status[k];
            if (s != CAMPROJ_POINT_OK) {
                local[s]++;
                continue;
            }
            const double fu = __builtin_floor(uv[2 * k] + 0.5), fv = __builtin_floor(uv[2 * k + 1] + 0.5);
            if (!(fu >= 0.0 && fu < width && fv >= 0.0 && fv < height)) {
                outside++;
                continue;
            }
            const double d = z[k];
            const float df = cp_float_saturated(d);
            if (!isfinite(df)) {
                nonfinite++;
                continue;
            }
            ok++;
            if (!(d >= lo && d <= hi) || (zero_excluded && d == 0.0))
                continue;
            added += cp_zbin_compact_add(&bins, (size_t)fu, (size_t)fv,
                                         cp_zbuffer_narrow(cp_zbuffer_key(df, 0)));
        }
        k1 = k0; /* done */
    }
    for (size_t k = k0; k < k1; k++) {
        unsigned status = c->status[k];
        if (status != CAMPROJ_POINT_OK) {
            local[status]++;
            continue;
        }
        int64_t x0, x1, y0, y1;
        if (!cp_zbuffer_footprint(zb, c->uv[2 * k], c->uv[2 * k + 1], &x0, &x1, &y0, &y1)) {
            outside++;
            continue;
        }
        double d = cp_depth_measure_of(r->measure, p->points, p->first + k, c->z[k], p->centre);
        float df = cp_float_saturated(d);
        if (!isfinite(df)) {
            nonfinite++;
            continue;
        }
        ok++;
        if (!(d >= r->min_depth && d <= r->max_depth) || (r->min_depth == 0.0 && d == 0.0))
            continue;
        added += cp_zbuffer_bins_add(p->bins, t, x0, x1, y0, y1,
                                     cp_zbuffer_key(df, (uint32_t)(p->first + k)));
    }
    local[CAMPROJ_POINT_OK] += ok;
    local[CAMPROJ_POINT_OUTSIDE_IMAGE] += outside;
    local[CAMPROJ_POINT_NONFINITE] += nonfinite;
    *records += added;
}

CP_HOST_VARIANTS(key_pass, key_pass_points,
                 (const key_pass *p, size_t k0, size_t k1, size_t t, size_t *local, size_t *added),
                 (p, k0, k1, t, local, added))

/* Points a chunk of the host render projects: fewer for wide splats, whose records (one
 * a row of the footprint) would otherwise outgrow the bins' window. */
static size_t render_chunk_points(const cp_zbuffer_bins *bins)
{
    size_t points = CP_DEPTH_CHUNK / cp_zbuffer_bins_per_point(bins);
    return points < 1024 ? 1024 : points;
}

/* One chunk: the backend projects it; a pass over the points gives `counts` each one's
 * status (OUTSIDE_IMAGE for a footprint that misses the image) and adds the footprints of
 * those that write to the bins, which are flushed into the z-buffer once they hold a
 * window of records. */
static camproj_status render_chunk(camproj_context *ctx, const cp_project_job *base,
                                   const cp_view *points, size_t first, size_t m,
                                   const depth_chunk *c, const cp_depth_rules *r,
                                   cp_vec3 centre, cp_zbuffer_bins *bins, cp_counts counts)
{
    CP_TRY(project_chunk(ctx, base, points, first, m, c->uv, c->z, c->status));

    const key_pass pass = {c, r, points, first, centre, bins};
    void (*const run)(const key_pass *, size_t, size_t, size_t, size_t *, size_t *) =
        key_pass_for(cp_cpu_simd_level());
    size_t local[CAMPROJ_POINT_STATUS_COUNT] = {0};
    size_t added = 0;
    const int team = m >= CP_DEPTH_PARALLEL_MIN ? (int)bins->threads : 1;
#pragma omp parallel num_threads(team) reduction(+ : local[:CAMPROJ_POINT_STATUS_COUNT], added)
    {
        const size_t t = (size_t)omp_get_thread_num(), nt = (size_t)omp_get_num_threads();
        run(&pass, m * t / nt, m * (t + 1) / nt, t, local, &added);
    }
    for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++)
        counts[s] += local[s];
    bins->pending += added;
    /* The next chunk must fit under the window's bound too, so that the lists' memory
     * stays bounded whatever the splat radius. */
    if (bins->pending + render_chunk_points(bins) * cp_zbuffer_bins_per_point(bins) >
        bins->window)
        return cp_zbuffer_bins_flush(bins, ctx->num_threads);
    return CAMPROJ_OK;
}

/* The z-buffer into the caller's images. */
static void resolve(camproj_context *ctx, const cp_zbuffer *zb, const cp_depth_rules *r,
                    const cp_image *depth, const cp_image *index, const cp_image *hits)
{
    const size_t w = zb->width, h = zb->height;
    const int team = cp_host_team(ctx, w * h, CP_DEPTH_PARALLEL_MIN);
#pragma omp parallel for num_threads(team) schedule(static)
    for (size_t y = 0; y < h; y++) {
        unsigned char *drow = cp_image_row(depth, y);
        for (size_t x = 0; x < w; x++) {
            uint64_t key = zb->keys ? zb->keys[y * w + x] : cp_zbuffer_widen(zb->depths[y * w + x]);
            if (r->u16) {
                uint16_t v = r->empty_u16;
                if (key != CP_ZBUFFER_EMPTY)
                    v = (uint16_t)floor((double)cp_zbuffer_depth(key) * r->units_per_metre + 0.5);
                memcpy(drow + 2 * x, &v, sizeof v);
            } else {
                float v = key == CP_ZBUFFER_EMPTY ? r->empty_f32 : cp_zbuffer_depth(key);
                memcpy(drow + 4 * x, &v, sizeof v);
            }
            if (index->data) {
                uint32_t i = key == CP_ZBUFFER_EMPTY ? CAMPROJ_DEPTH_NO_POINT : (uint32_t)key;
                memcpy(cp_image_row(index, y) + 4 * x, &i, sizeof i);
            }
        }
        if (hits->data)
            memcpy(cp_image_row(hits, y), zb->hits + y * w, 4 * w);
    }
}

static camproj_status check_outputs(const camproj_camera *camera, const cp_view *points,
                                    const camproj_depth_outputs *outputs, cp_image *depth,
                                    cp_image *index, cp_image *hits)
{
    CP_TRY(cp_check_image(&outputs->depth, 1, "outputs.depth", depth));
    if (depth->type != CAMPROJ_PIXEL_F32 && depth->type != CAMPROJ_PIXEL_U16)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "outputs.depth must be F32 or U16");
    cp_image *optional[2] = {index, hits};
    const camproj_image_view *views[2] = {&outputs->index, &outputs->hits};
    static const char *const names[3] = {"outputs.depth", "outputs.index", "outputs.hits"};
    for (int i = 0; i < 2; i++) {
        memset(optional[i], 0, sizeof *optional[i]);
        if (views[i]->data == NULL)
            continue;
        CP_TRY(cp_check_index_image(views[i], names[i + 1], optional[i]));
        if (optional[i]->width != depth->width || optional[i]->height != depth->height)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s is %zux%zu, outputs.depth %zux%zu",
                            names[i + 1], optional[i]->width, optional[i]->height, depth->width,
                            depth->height);
    }
    if (camera->image_width > 0 &&
        (depth->width != camera->image_width || depth->height != camera->image_height))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "outputs.depth is %zux%zu but the camera's image is %ux%u", depth->width,
                        depth->height, camera->image_width, camera->image_height);
    const cp_image *all[3] = {depth, index, hits};
    cp_image in = {0};
    if (points->count > 0) {
        in.data = points->data;
        in.extent = (points->count - 1) * points->stride + points->element_size;
    }
    for (int i = 0; i < 3; i++) {
        if (all[i]->data == NULL)
            continue;
        if (in.data && cp_images_overlap(all[i], &in))
            return cp_error(CAMPROJ_ERROR_BUFFER_OVERLAP, "%s overlaps points", names[i]);
        for (int j = 0; j < i; j++)
            if (all[j]->data && cp_images_overlap(all[i], all[j]))
                return cp_error(CAMPROJ_ERROR_BUFFER_OVERLAP, "%s overlaps %s", names[i],
                                names[j]);
    }
    return CAMPROJ_OK;
}

/* The z-buffer on the backend's device: the backend fills the keys (and hits). */
static camproj_status render_on_device(camproj_context *ctx, const cp_project_job *base,
                                       const cp_view *points,
                                       const camproj_resident_points *resident,
                                       const cp_depth_rules *rules, const cp_zbuffer *zb,
                                       cp_counts counts)
{
    cp_depth_job job;
    memset(&job, 0, sizeof job);
    job.camera = base->camera;
    if (resident)
        job.resident = resident;
    else
        job.points = *points;
    job.width = zb->width;
    job.height = zb->height;
    job.radius = (uint32_t)rules->radius;
    job.measure = rules->measure;
    job.min_depth = rules->min_depth;
    job.max_depth = rules->max_depth;
    job.keys = zb->keys;
    job.depths = zb->depths;
    job.hits = zb->hits;
    return ctx->ops->render_depth(ctx, &job, counts);
}

/* The z-buffer on the host: chunks projected by the backend, binned, flushed. Resident
 * points the backend does not keep come as their host copy. */
static camproj_status render_on_host(camproj_context *ctx, const cp_project_job *base,
                                     const cp_view *in, const cp_depth_rules *rules,
                                     const cp_zbuffer *zb, const depth_chunk *c,
                                     cp_counts counts)
{
    const size_t pixels = zb->width * zb->height;
    for (size_t p = 0; p < pixels; p++) {
        if (zb->keys)
            zb->keys[p] = CP_ZBUFFER_EMPTY;
        else
            zb->depths[p] = UINT32_MAX;
    }
    cp_zbuffer_bins bins;
    CP_TRY(cp_zbuffer_bins_init(&bins, zb, ctx->num_threads));
    const cp_vec3 centre = cp_camera_centre(&base->camera);
    cp_counts local = {0};
    camproj_status s = CAMPROJ_OK;
    const size_t chunk = render_chunk_points(&bins);
    for (size_t first = 0; first < in->count && s == CAMPROJ_OK; first += chunk) {
        size_t m = in->count - first < chunk ? in->count - first : chunk;
        s = render_chunk(ctx, base, in, first, m, c, rules, centre, &bins, local);
    }
    if (s == CAMPROJ_OK)
        s = cp_zbuffer_bins_flush(&bins, ctx->num_threads);
    cp_zbuffer_bins_free(&bins);
    if (s == CAMPROJ_OK)
        for (int k = 0; k < CAMPROJ_POINT_STATUS_COUNT; k++)
            counts[k] += local[k];
    return s;
}

camproj_status cp_render_depth_checked(camproj_context *ctx, const cp_project_job *base,
                                       const cp_view *points,
                                       const camproj_resident_points *resident,
                                       const cp_depth_rules *rules, const cp_image *depth,
                                       const cp_image *index, const cp_image *hits,
                                       cp_counts counts)
{
    const size_t pixels = depth->width * depth->height;
    if (pixels > SIZE_MAX / sizeof(uint64_t))
        return cp_error(CAMPROJ_ERROR_SIZE_OVERFLOW, "a %zux%zu z-buffer overflows", depth->width,
                        depth->height);
    /* Without an index image only the depth is kept (zbuffer.h). */
    const bool narrow = index->data == NULL;
    cp_zbuffer zb = {narrow ? NULL : malloc(pixels * sizeof(uint64_t)),
                     narrow ? malloc(pixels * sizeof(uint32_t)) : NULL,
                     hits->data ? calloc(pixels, sizeof(uint32_t)) : NULL, depth->width,
                     depth->height, rules->radius};
    const size_t n = resident ? resident->count : points->count;
    const size_t chunk = n < CP_DEPTH_CHUNK ? n : CP_DEPTH_CHUNK;
    const size_t slots = chunk ? chunk : 1;
    depth_chunk c = {malloc(slots * 2 * sizeof(double)), malloc(slots * sizeof(double)),
                     malloc(slots)};
    camproj_status s = CAMPROJ_OK;
    if ((!zb.keys && !zb.depths) || (hits->data && !zb.hits) || !c.uv || !c.z || !c.status) {
        s = cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate a %zux%zu z-buffer",
                     depth->width, depth->height);
    } else if (ctx->ops->render_depth && (resident == NULL || resident->backend_data)) {
        cp_counts local = {0};
        s = render_on_device(ctx, base, points, resident, rules, &zb, local);
        if (s == CAMPROJ_OK) {
            resolve(ctx, &zb, rules, depth, index, hits);
            for (int k = 0; k < CAMPROJ_POINT_STATUS_COUNT; k++)
                counts[k] += local[k];
        }
    } else {
        s = render_on_host(ctx, base, resident ? &resident->host : points, rules, &zb, &c,
                           counts);
        /* Nothing reaches the caller's images before every chunk has succeeded. */
        if (s == CAMPROJ_OK)
            resolve(ctx, &zb, rules, depth, index, hits);
    }
    free(zb.keys);
    free(zb.depths);
    free(zb.hits);
    free(c.uv);
    free(c.z);
    free(c.status);
    return s;
}

/* The points (at most 2^32 - 1, so that indices fit) and the prepared camera without
 * image bounds: footprints are clipped to the image instead, since a point just outside
 * still covers pixels inside. */
static camproj_status prepare_points(const camproj_camera *camera, const camproj_input_view *points,
                                     cp_view *in, cp_project_job *base)
{
    CP_CHECK_NOT_NULL(camera, "camera");
    CP_CHECK_NOT_NULL(points, "points");
    CP_TRY(cp_check_input_view(points, 3, "points", in));
    if (in->count > CP_DEPTH_MAX_POINTS)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "%zu points: depth rendering takes at most %zu (32-bit indices)", in->count,
                        CP_DEPTH_MAX_POINTS);
    return cp_prepare_unbounded_camera(camera, base);
}

camproj_status cp_prepare_unbounded_camera(const camproj_camera *camera, cp_project_job *base)
{
    memset(base, 0, sizeof *base);
    CP_TRY(cp_prepare_camera(camera, &base->camera));
    base->camera.flags &= ~CP_FLAG_IMAGE_BOUNDS;
    return CAMPROJ_OK;
}

/* The outputs and options checked, then the render: the points are `in`, or `resident`
 * when it is not NULL (`in` then holds no points, for the overlap checks). */
static camproj_status render_prepared(camproj_context *ctx, const camproj_camera *camera,
                                      const cp_project_job *base, const cp_view *in,
                                      const camproj_resident_points *resident,
                                      const camproj_depth_options *options,
                                      const camproj_depth_outputs *outputs,
                                      camproj_point_counts *counts)
{
    cp_image depth, index, hits;
    CP_TRY(check_outputs(camera, in, outputs, &depth, &index, &hits));
    camproj_depth_options defaults = camproj_depth_options_default();
    cp_depth_rules rules;
    CP_TRY(cp_check_depth_options(options ? options : &defaults, depth.type == CAMPROJ_PIXEL_U16,
                                  &rules));
    cp_counts local = {0};
    CP_TRY(cp_render_depth_checked(ctx, base, resident ? NULL : in, resident, &rules, &depth,
                                   &index, &hits, local));
    cp_copy_counts(counts, local);
    return CAMPROJ_OK;
}

static camproj_status render_checked(camproj_context *ctx, const camproj_camera *camera,
                                     const camproj_input_view *points,
                                     const camproj_depth_options *options,
                                     const camproj_depth_outputs *outputs,
                                     camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(outputs, "outputs");
    cp_view in;
    cp_project_job base;
    CP_TRY(prepare_points(camera, points, &in, &base));
    return render_prepared(ctx, camera, &base, &in, NULL, options, outputs, counts);
}

static camproj_status render_resident_checked(camproj_context *ctx, const camproj_camera *camera,
                                              const camproj_resident_points *points,
                                              const camproj_depth_options *options,
                                              const camproj_depth_outputs *outputs,
                                              camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(camera, "camera");
    CP_CHECK_NOT_NULL(points, "points");
    CP_CHECK_NOT_NULL(outputs, "outputs");
    if (points->ctx != ctx)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "the resident points belong to another context");
    if (points->count > CP_DEPTH_MAX_POINTS)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "%zu points: depth rendering takes at most %zu (32-bit indices)",
                        points->count, CP_DEPTH_MAX_POINTS);
    cp_project_job base;
    CP_TRY(cp_prepare_unbounded_camera(camera, &base));
    cp_view none;
    memset(&none, 0, sizeof none);
    return render_prepared(ctx, camera, &base, &none, points, options, outputs, counts);
}

camproj_status camproj_render_depth_resident(camproj_context *ctx, const camproj_camera *camera,
                                             const camproj_resident_points *points,
                                             const camproj_depth_options *options,
                                             const camproj_depth_outputs *outputs,
                                             camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(ctx, "ctx");
    return cp_report(ctx, __func__,
                     render_resident_checked(ctx, camera, points, options, outputs, counts));
}

camproj_status camproj_render_depth(camproj_context *ctx, const camproj_camera *camera,
                                    const camproj_input_view *points,
                                    const camproj_depth_options *options,
                                    const camproj_depth_outputs *outputs,
                                    camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(ctx, "ctx");
    return cp_report(ctx, __func__, render_checked(ctx, camera, points, options, outputs, counts));
}

camproj_status cp_depth_reader_init(const camproj_image_view *view, const char *name,
                                    double units_per_metre, double empty_value,
                                    cp_depth_reader *out)
{
    memset(out, 0, sizeof *out);
    CP_TRY(cp_check_image(view, 1, name, &out->image));
    if (out->image.type != CAMPROJ_PIXEL_F32 && out->image.type != CAMPROJ_PIXEL_U16)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s must be F32 or U16", name);
    camproj_depth_options o = camproj_depth_options_default();
    o.units_per_metre = units_per_metre;
    o.empty_value = empty_value;
    cp_depth_rules rules;
    memset(&rules, 0, sizeof rules);
    CP_TRY(cp_check_depth_options(&o, out->image.type == CAMPROJ_PIXEL_U16, &rules));
    out->u16 = rules.u16;
    out->metres_per_unit = 1.0 / rules.units_per_metre;
    out->empty = empty_value;
    out->rounding = rules.u16 ? 0.5 * out->metres_per_unit : 0.0;
    return CAMPROJ_OK;
}

bool cp_pixel_chunk_alloc(cp_pixel_chunk *c, size_t n)
{
    if (n == 0)
        n = 1;
    c->uv = malloc(n * 2 * sizeof(double));
    c->depth = malloc(n * sizeof(double));
    c->status = malloc(n);
    return c->uv && c->depth && c->status;
}

void cp_pixel_chunk_free(cp_pixel_chunk *c)
{
    free(c->uv);
    free(c->depth);
    free(c->status);
}

camproj_status cp_project_chunk(camproj_context *ctx, const cp_project_job *base,
                                const cp_view *points, size_t first, size_t m,
                                const cp_pixel_chunk *c)
{
    return project_chunk(ctx, base, points, first, m, c->uv, c->depth, c->status);
}

typedef struct classify_pass {
    const cp_pixel_chunk *c;
    const cp_view *points;
    size_t first;
    camproj_depth_measure measure;
    cp_vec3 centre;
    size_t width, height;
} classify_pass;

static inline __attribute__((always_inline)) void classify_points(const classify_pass *p,
                                                                  size_t k0, size_t k1)
{
    for (size_t k = k0; k < k1; k++)
        p->c->status[k] = (unsigned char)cp_pixel_chunk_classify(
            p->c, k, p->points, p->first, p->measure, p->centre, p->width, p->height);
}

CP_HOST_VARIANTS(classify_range, classify_points, (const classify_pass *p, size_t k0, size_t k1),
                 (p, k0, k1))

camproj_status cp_project_onto_pixels(camproj_context *ctx, const cp_project_job *base,
                                      const cp_view *points, size_t first, size_t m,
                                      camproj_depth_measure measure, cp_vec3 centre, size_t width,
                                      size_t height, const cp_pixel_chunk *c)
{
    CP_TRY(cp_project_chunk(ctx, base, points, first, m, c));
    const classify_pass pass = {c, points, first, measure, centre, width, height};
    void (*const run)(const classify_pass *, size_t, size_t) = classify_range_for(cp_cpu_simd_level());
    const int team = cp_host_team(ctx, m, CP_DEPTH_PARALLEL_MIN);
#pragma omp parallel num_threads(team)
    {
        const size_t t = (size_t)omp_get_thread_num(), nt = (size_t)omp_get_num_threads();
        run(&pass, m * t / nt, m * (t + 1) / nt);
    }
    return CAMPROJ_OK;
}
