/* Internal: the host's part of camproj_depth_to_points(): depth images times host rays,
 * row by row on the context's threads, and, where the rays live on a device, the depths
 * packed for its kernel and its results finished (statuses, colours, counts). */
#ifndef CAMPROJ_HOST_CLOUD_ROWS_H
#define CAMPROJ_HOST_CLOUD_ROWS_H

#include <stdbool.h>
#include <stddef.h>

#include "backend.h"
#include "host/depth_reader.h"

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

/* The depth image as packed float32 world units (0 where empty), row-major, for a device
 * kernel. */
void cp_host_packed_depths(const cp_depth_reader *reader, float *out, int team);

/* After a device kernel multiplied depths by rays: each pixel's status (the ray's own
 * where the ray failed, else the kernel's), its colour, and the counts. */
void cp_host_device_cloud_finish(const unsigned char *ray_status,
                                 const unsigned char *kernel_status, size_t width, size_t height,
                                 const cp_view *status, const cp_view *colors,
                                 const cp_image *color, int team, cp_counts counts);

/* Zeros, or NaN for float images: the colour of a pixel with no point. */
void cp_write_no_color(unsigned char *out, const cp_image *color);

#endif
