/* Internal: depth images times host rays (camproj_depth_to_points on the host), row by row
 * on the context's threads. */
#ifndef CAMPROJ_API_CLOUD_ROWS_H
#define CAMPROJ_API_CLOUD_ROWS_H

#include <stdbool.h>
#include <stddef.h>

#include "api/depth_internal.h"

/* What one camproj_depth_to_points() reads and writes, validated: `points` (3 components),
 * `status` and `colors` (records of the colour image's pixel) have one element per pixel;
 * `status` and `colors` may be unset (NULL data). */
typedef struct cp_to_points_pass {
    const float *rays;               /* 3 per pixel, row-major; NaN where the ray failed */
    const unsigned char *ray_status; /* 1 per pixel */
    size_t width, height;
    /* The largest |component| of a ray whose status is OK: with the largest depth of a
     * block it bounds the block's points, so that most blocks need no range check. */
    double ray_max;
    cp_camera camera; /* the pose, for the world frame */
    bool world;
    const cp_depth_reader *reader;
    const cp_view *points, *status, *colors;
    const cp_image *color;
} cp_to_points_pass;

/* Writes every pixel's point, status and colour, and adds each status's count to `counts`.
 * `team` threads (1 for small images). */
void cp_to_points_on_host(const cp_to_points_pass *pass, int team, cp_counts counts);

/* Zeros, or NaN for float images: the colour of a pixel with no point. */
void cp_write_no_color(unsigned char *out, const cp_image *color);

#endif
