/* Internal: what depth rendering (depth.c), visibility (visibility.c), colour sampling
 * (colors.c) and depth images to clouds (depth_cloud.c) share: the checked options, the
 * render itself, the reading of a caller's depth image and the projection of a chunk of
 * points onto the pixels of an image. */
#ifndef CAMPROJ_API_DEPTH_INTERNAL_H
#define CAMPROJ_API_DEPTH_INTERNAL_H

#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#include "api/images.h"
#include "backend.h"
#include "camproj/depth.h"
#include "camproj/visibility.h"

/* Points per chunk: the chunk's pixels, depths and statuses (25 bytes a point) stay in the
 * last-level cache between the projection and the pass that uses them. */
#define CP_DEPTH_CHUNK ((size_t)1 << 16)
/* Below this many points (or pixels) one thread is faster than waking a team. */
#define CP_DEPTH_PARALLEL_MIN ((size_t)8192)

/* Adds the statuses of st[0, m) to counts. An increment of the table per point would wait
 * on the one before, and a branch on the status mispredicts where statuses mix, so OK and
 * `common` (the other status the caller expects most of) are sums the compiler vectorises,
 * and a block that holds others is counted into four tables in turn, without branches. */
static inline __attribute__((always_inline)) void
cp_count_statuses(const unsigned char *st, size_t m, unsigned common,
                  size_t counts[CAMPROJ_POINT_STATUS_COUNT])
{
    size_t ok = 0, expected = 0;
    for (size_t j = 0; j < m; j++) {
        ok += st[j] == CAMPROJ_POINT_OK;
        expected += st[j] == common;
    }
    if (ok + expected == m) {
        counts[CAMPROJ_POINT_OK] += ok;
        counts[common] += expected;
        return;
    }
    size_t tables[4][CAMPROJ_POINT_STATUS_COUNT] = {{0}};
    for (size_t j = 0; j < m; j++)
        tables[j & 3][st[j]]++;
    for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++)
        counts[s] += tables[0][s] + tables[1][s] + tables[2][s] + tables[3][s];
}

/* camproj_depth_options with their defaults filled in, checked against the image type. */
typedef struct cp_depth_rules {
    camproj_depth_measure measure;
    double min_depth, max_depth; /* max_depth +inf for none */
    int64_t radius;
    double units_per_metre;
    bool u16;
    float empty_f32;
    uint16_t empty_u16;
} cp_depth_rules;

camproj_status cp_check_depth_options(const camproj_depth_options *o, bool u16, cp_depth_rules *r);

/* camproj_render_depth() after validation: the points are `points`, or `resident` when it
 * is not NULL (then `points` is unused); `base` is the prepared camera without image
 * bounds, `depth` F32 or U16 as `rules` says, `index` and `hits` absent (data NULL) or
 * U32 of the same size. Nothing reaches the images unless every chunk succeeds. */
camproj_status cp_render_depth_checked(camproj_context *ctx, const cp_project_job *base,
                                       const cp_view *points,
                                       const camproj_resident_points *resident,
                                       const cp_depth_rules *rules, const cp_image *depth,
                                       const cp_image *index, const cp_image *hits,
                                       cp_counts counts);

/* The prepared camera without image bounds (footprints and pixels are clipped to the image
 * instead), in an otherwise empty projection job. */
camproj_status cp_prepare_unbounded_camera(const camproj_camera *camera, cp_project_job *base);

/* A caller's depth image to read: F32 in world units or U16 in units of 1/units_per_metre,
 * with its empty value. */
typedef struct cp_depth_reader {
    cp_image image;
    bool u16;
    double metres_per_unit; /* U16 */
    double empty;           /* as read; NaN matches NaN */
    /* Half the image's step (U16) or nothing (F32): a point on the surface the image holds
     * is at most this far from the rounded value. */
    double rounding;
} cp_depth_reader;

/* Checks `view` (1 channel, F32 or U16) and the units and empty value it is read with
 * (units_per_metre 0 means 1000, as camproj_depth_options). */
camproj_status cp_depth_reader_init(const camproj_image_view *view, const char *name,
                                    double units_per_metre, double empty_value,
                                    cp_depth_reader *out);

/* The depth at pixel (x, y) in world units; false for an empty pixel (its empty value, or
 * NaN). */
static inline bool cp_depth_read(const cp_depth_reader *r, size_t x, size_t y, double *depth)
{
    const unsigned char *p = cp_image_row(&r->image, y);
    double d;
    if (r->u16) {
        uint16_t v;
        memcpy(&v, p + 2 * x, sizeof v);
        if ((double)v == r->empty)
            return false;
        d = (double)v * r->metres_per_unit;
    } else {
        float v;
        memcpy(&v, p + 4 * x, sizeof v);
        if (isnan(v) || (double)v == r->empty)
            return false;
        d = (double)v;
    }
    *depth = d;
    return true;
}

/* The pixel a projection lands on, (floor(u + 0.5), floor(v + 0.5)); false when it lies
 * outside a width x height image or u, v are not finite. */
static inline bool cp_pixel_of(double u, double v, size_t width, size_t height, size_t *x,
                               size_t *y)
{
    double fu = floor(u + 0.5), fv = floor(v + 0.5);
    if (!(fu >= 0.0 && fu < (double)width && fv >= 0.0 && fv < (double)height))
        return false;
    *x = (size_t)fu, *y = (size_t)fv;
    return true;
}

/* A chunk of points projected onto an image's pixels: the backend's pixels, each point's
 * depth in the measure asked for, and its status (OUTSIDE_IMAGE when its pixel is outside
 * the image, NONFINITE when its depth does not fit a float). */
typedef struct cp_pixel_chunk {
    double *uv;    /* 2 per point */
    double *depth; /* 1 per point */
    unsigned char *status;
} cp_pixel_chunk;

/* Allocates room for `n` points (at least 1); false when memory ran out (then free it). */
bool cp_pixel_chunk_alloc(cp_pixel_chunk *c, size_t n);
void cp_pixel_chunk_free(cp_pixel_chunk *c);

/* The depth measure of a point whose camera-frame z the backend gave: z itself, or the
 * distance to the camera centre. */
static inline double cp_depth_measure_of(camproj_depth_measure measure, const cp_view *points,
                                         size_t i, double z, cp_vec3 centre)
{
    if (measure != CAMPROJ_DEPTH_RANGE)
        return z;
    /* |X_c| = |X_w - C|: the rotation keeps lengths, and there is no cancellation with T*. */
    double dx = cp_view_get(points, i, 0) - centre.x;
    double dy = cp_view_get(points, i, 1) - centre.y;
    double dz = cp_view_get(points, i, 2) - centre.z;
    return sqrt(dx * dx + dy * dy + dz * dz);
}

/* Projects points [first, first + m) (m <= the chunk's room) with the context's backend
 * into the chunk's pixels, camera-frame z and statuses; `base` has no image bounds. */
camproj_status cp_project_chunk(camproj_context *ctx, const cp_project_job *base,
                                const cp_view *points, size_t first, size_t m,
                                const cp_pixel_chunk *c);

/* Point k of a projected chunk onto a width x height image: its status (OUTSIDE_IMAGE when
 * its pixel is outside the image, NONFINITE when its depth does not fit a float), and its
 * depth in the measure asked for into c->depth[k]. */
static inline unsigned cp_pixel_chunk_classify(const cp_pixel_chunk *c, size_t k,
                                               const cp_view *points, size_t first,
                                               camproj_depth_measure measure, cp_vec3 centre,
                                               size_t width, size_t height)
{
    if (c->status[k] != CAMPROJ_POINT_OK)
        return c->status[k];
    size_t x, y;
    if (!cp_pixel_of(c->uv[2 * k], c->uv[2 * k + 1], width, height, &x, &y))
        return CAMPROJ_POINT_OUTSIDE_IMAGE;
    double d = cp_depth_measure_of(measure, points, first + k, c->depth[k], centre);
    c->depth[k] = d;
    return isfinite(cp_float_saturated(d)) ? CAMPROJ_POINT_OK : CAMPROJ_POINT_NONFINITE;
}

/* cp_project_chunk, then every point classified (cp_pixel_chunk_classify) into c->status. */
camproj_status cp_project_onto_pixels(camproj_context *ctx, const cp_project_job *base,
                                      const cp_view *points, size_t first, size_t m,
                                      camproj_depth_measure measure, cp_vec3 centre, size_t width,
                                      size_t height, const cp_pixel_chunk *c);

/* The bytes a view spans, as an image, for the overlap tests against images. */
static inline cp_image cp_view_span(const cp_view *v)
{
    cp_image span;
    memset(&span, 0, sizeof span);
    if (v->data && v->count > 0) {
        span.data = v->data;
        span.extent = (v->count - 1) * v->stride + v->element_size;
    }
    return span;
}

/* The camera centre in the world frame: the world point at the camera frame's origin. */
static inline cp_vec3 cp_camera_centre(const cp_camera *camera)
{
    return cp_camera_to_world(*camera, cp_v3(0.0, 0.0, 0.0));
}

/* Visibility (visibility.c), shared with occlusion-aware colour sampling. */
typedef struct cp_visibility_rules {
    camproj_depth_measure measure;
    double tolerance, relative_tolerance;
} cp_visibility_rules;

camproj_status cp_check_visibility_options(const camproj_visibility_options *o,
                                           cp_visibility_rules *out);

/* The depth image visibility tests against: the caller's (`given`, not NULL), or one
 * rendered from `points` with options->depth into `*owned` (F32, NaN where empty), which
 * the caller frees. The camera gives the rendered image's size. */
camproj_status cp_visibility_image(camproj_context *ctx, const camproj_camera *camera,
                                   const cp_project_job *base, const cp_view *points,
                                   const camproj_image_view *given, const char *given_name,
                                   const camproj_visibility_options *options, float **owned,
                                   cp_depth_reader *reader);

/* Points ahead whose depth pixel the visibility loops prefetch. */
#define CP_VISIBILITY_PREFETCH 16

/* Prefetches the pixel a projection (u, v) reads, when it lies in the image: the reads are
 * random, and without it each waits for the last-level cache in turn. */
static inline void cp_depth_prefetch(const cp_depth_reader *r, double u, double v)
{
    const double fu = floor(u + 0.5), fv = floor(v + 0.5);
    if (fu >= 0.0 && fu < (double)r->image.width && fv >= 0.0 && fv < (double)r->image.height)
        __builtin_prefetch(cp_image_row(&r->image, (size_t)fv) +
                           (size_t)fu * (r->u16 ? 2u : 4u));
}

/* OCCLUDED for a point whose status is OK and whose depth lies behind the image's at its
 * pixel by more than the tolerance; the status as it was otherwise. Written without
 * branches on the pixel read: the depths are random reads into a large image, and a
 * mispredicted branch on one would hold back the reads of the points after it (10M
 * points: 2.4x faster than the branching form). */
static inline unsigned cp_visibility_of(const cp_depth_reader *r, const cp_visibility_rules *v,
                                        double u, double px_v, double depth, unsigned status)
{
    const double fu = floor(u + 0.5), fv = floor(px_v + 0.5);
    const bool inside = status == CAMPROJ_POINT_OK && fu >= 0.0 &&
                        fu < (double)r->image.width && fv >= 0.0 && fv < (double)r->image.height;
    const size_t x = (size_t)(inside ? fu : 0.0), y = (size_t)(inside ? fv : 0.0);
    const unsigned char *p = cp_image_row(&r->image, y);
    double surface;
    bool filled;
    if (r->u16) {
        uint16_t raw;
        memcpy(&raw, p + 2 * x, sizeof raw);
        filled = (double)raw != r->empty;
        surface = (double)raw * r->metres_per_unit;
    } else {
        float raw;
        memcpy(&raw, p + 4 * x, sizeof raw);
        filled = !isnan(raw) && (double)raw != r->empty;
        surface = (double)raw;
    }
    const double slack = v->tolerance + v->relative_tolerance * fabs(surface) + r->rounding;
    /* The point's depth as the image would hold it, so that the point that won a pixel of
     * a float32 image is never behind its own value. */
    const double mine = r->u16 ? depth : (double)(float)depth;
    const bool occluded = inside && filled && mine > surface + slack;
    return occluded ? (unsigned)CAMPROJ_POINT_OCCLUDED : status;
}

#endif
