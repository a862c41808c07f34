/* Internal: reading a depth image on the host (a caller's, or one rendered), and the
 * visibility test of a projected point against it, shared by visibility, occlusion-aware
 * colour sampling and depth images to clouds. */
#ifndef CAMPROJ_HOST_DEPTH_READER_H
#define CAMPROJ_HOST_DEPTH_READER_H

#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#include "api/images.h"
#include "camproj/depth.h"
#include "camproj/status.h"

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

/* camproj_visibility_options, checked: what a visibility test compares with. */
typedef struct cp_visibility_rules {
    camproj_depth_measure measure;
    double tolerance, relative_tolerance;
} cp_visibility_rules;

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
