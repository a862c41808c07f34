/* Internal: points projected in chunks onto the pixels of an image, the scratch every
 * host pass over projected points shares (z-buffer keys, visibility, colour maps), and
 * the counting of their statuses. */
#ifndef CAMPROJ_HOST_PIXEL_CHUNKS_H
#define CAMPROJ_HOST_PIXEL_CHUNKS_H

#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <string.h>

#include "api/images.h"
#include "backend.h"
#include "camproj/depth.h"
#include "host/team.h"

/* Points per chunk: the chunk's pixels, depths and statuses (25 bytes a point) stay in the
 * last-level cache between the projection and the pass that uses them. */
#define CP_HOST_CHUNK ((size_t)1 << 16)
/* Below this many points (or pixels) one thread is faster than waking a team. */
#define CP_HOST_PARALLEL_MIN ((size_t)8192)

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
 * into the chunk's pixels, camera-frame z and statuses; `base` has no image bounds. The
 * one call through the backend seam of every chunked host pass. */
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

#endif
