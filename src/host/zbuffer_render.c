/* Depth rendering's z-buffer on the host (zbuffer_render.h): chunks of points projected by
 * the context's backend, their footprints binned per thread and flushed, then resolved. */
#include "host/zbuffer_render.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "api/context_internal.h"
#include "core/error.h"
#include "host/simd.h"
#include "host/zbuffer_bins.h"

/* What the pass over a projected chunk reads. */
typedef struct key_pass {
    const cp_pixel_chunk *c;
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
    const cp_pixel_chunk *c = p->c;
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
        const double *const uv = c->uv, *const z = c->depth;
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
        double d = cp_depth_measure_of(r->measure, p->points, p->first + k, c->depth[k], p->centre);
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

CP_SIMD_VARIANTS(key_pass, key_pass_points,
                 (const key_pass *p, size_t k0, size_t k1, size_t t, size_t *local, size_t *added),
                 (p, k0, k1, t, local, added))

/* Points a chunk of the host render projects: fewer for wide splats, whose records (one
 * a row of the footprint) would otherwise outgrow the bins' window. */
static size_t render_chunk_points(const cp_zbuffer_bins *bins)
{
    size_t points = CP_HOST_CHUNK / cp_zbuffer_bins_per_point(bins);
    return points < 1024 ? 1024 : points;
}

/* One chunk: the backend projects it; a pass over the points gives `counts` each one's
 * status (OUTSIDE_IMAGE for a footprint that misses the image) and adds the footprints of
 * those that write to the bins, which are flushed into the z-buffer once they hold a
 * window of records. */
static camproj_status render_chunk(camproj_context *ctx, const cp_project_job *base,
                                   const cp_view *points, size_t first, size_t m,
                                   const cp_pixel_chunk *c, const cp_depth_rules *r,
                                   cp_vec3 centre, cp_zbuffer_bins *bins, cp_counts counts)
{
    CP_TRY(cp_project_chunk(ctx, base, points, first, m, c));

    const key_pass pass = {c, r, points, first, centre, bins};
    void (*const run)(const key_pass *, size_t, size_t, size_t, size_t *, size_t *) =
        key_pass_for(cp_cpu_simd_level());
    size_t local[CAMPROJ_POINT_STATUS_COUNT] = {0};
    size_t added = 0;
    const int team = cp_host_team(ctx, m, CP_HOST_PARALLEL_MIN);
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

void cp_host_zbuffer_resolve(camproj_context *ctx, const cp_zbuffer *zb, const cp_depth_rules *r,
                             const cp_image *depth, const cp_image *index, const cp_image *hits)
{
    const size_t w = zb->width, h = zb->height;
    const int team = cp_host_team(ctx, w * h, CP_HOST_PARALLEL_MIN);
    if (!zb->keys && !r->u16 && !index->data && !hits->data) {
        /* The common case, float depths only: a loop without branches, which vectorises;
         * the general one below costs several times as much per pixel, and a view that
         * sees a few points of a large image pays it for every pixel. */
        const float empty = r->empty_f32;
#pragma omp parallel for num_threads(team) schedule(static)
        for (size_t y = 0; y < h; y++) {
            unsigned char *drow = cp_image_row(depth, y); /* maybe not 4-aligned */
            const uint32_t *zrow = zb->depths + y * w;
            for (size_t x = 0; x < w; x++) {
                const uint32_t bits = zrow[x];
                const float v = cp_zbuffer_depth((uint64_t)bits << 32);
                const float out = bits == UINT32_MAX ? empty : v;
                memcpy(drow + 4 * x, &out, sizeof out);
            }
        }
        return;
    }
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

camproj_status cp_host_zbuffer_render(camproj_context *ctx, const cp_project_job *base,
                                      const cp_view *in, const cp_depth_rules *rules,
                                      const cp_zbuffer *zb, const cp_pixel_chunk *c,
                                      cp_counts counts)
{
    /* Empty is every bit set, in either width. */
    const size_t pixels = zb->width * zb->height;
    if (zb->keys)
        memset(zb->keys, 0xff, pixels * sizeof *zb->keys);
    else
        memset(zb->depths, 0xff, pixels * sizeof *zb->depths);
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

