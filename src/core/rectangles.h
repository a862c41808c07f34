/* Internal: the rectangles of an undistorted image border (OpenCV's getUndistortRectangles),
 * shared by the new-camera helpers and stereo rectification. */
#ifndef CAMPROJ_CORE_RECTANGLES_H
#define CAMPROJ_CORE_RECTANGLES_H

#include <stdbool.h>
#include <stdint.h>

#include "core/model.h"

typedef struct cp_rect {
    double x0, y0, x1, y1;
} cp_rect;

/* Undistorts a 9 x 9 grid over the closed source range [0, w] x [0, h] through `r` (its
 * rotation and new camera matrix, if set): `outer` is the grid's bounding box, `inner`
 * the largest box inside its border, in r's output units, inverted (cp_rect_empty) when
 * the border encloses none (a rotation of 45 degrees or more turns the border's sides into
 * one another). INVALID_ARGUMENT when a sample cannot be undistorted. */
static inline bool cp_rect_empty(const cp_rect *r)
{
    return !(r->x1 > r->x0 && r->y1 > r->y0);
}

camproj_status cp_undistort_rectangles(const cp_camera *c, const cp_rectify *r, uint32_t w,
                                       uint32_t h, cp_rect *inner, cp_rect *outer);

#endif
