/* Internal: compact maps (camproj/undistorter.h, max_map_error). An undistortion map is
 * smooth, so it is sampled exactly on a grid of nodes every `spacing` pixels and
 * interpolated bilinearly between them; a cell where that is not within the requested
 * error, or where the lens's valid domain ends (a NaN node or check pixel), keeps the
 * exact map's positions instead (computed once, at creation), NaN included. A frame
 * then never costs more than the exact map's: a cell is either interpolated or read.
 *
 * The nodes and the checks come from the context's own undistort_map (cp_map_job with
 * intrinsics scaled to the grid), so a compact map is built on every backend; the CPU
 * remap reads one directly (CP_REMAP_FROM_GRID), row by row through cp_compact_map_row. */
#ifndef CAMPROJ_HOST_COMPACT_MAP_H
#define CAMPROJ_HOST_COMPACT_MAP_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "camproj/context.h"
#include "core/model.h"
#include "host/simd.h"

typedef struct cp_compact_map {
    uint32_t width, height;    /* the new image's size */
    uint32_t spacing, shift;   /* pixels between nodes, a power of two, and its log2 */
    uint32_t cells_x, cells_y; /* ceil(width / spacing), ceil(height / spacing) */
    /* (cells_x + 1) x (cells_y + 1) nodes, row-major, (x, y) each: the exact map at
     * (i spacing, j spacing), beyond the image for the last ones. */
    float *nodes;
    /* cells_x x cells_y, row-major: 1 where the cell keeps exact positions. */
    unsigned char *exact;
    /* The exact cells' positions, cell after cell in row-major cell order, each row of a
     * cell its x's then its y's (only its pixels inside the image); exact_offset[cell] is
     * where a cell's start, in floats. */
    float *exact_xy;
    size_t *exact_offset;
    double error;        /* the largest position error measured, pixels */
    size_t exact_pixels; /* the image's pixels that lie in exact cells */
    size_t checked;      /* how many pixels the error was measured on */
} cp_compact_map;

/* Builds the compact map of `camera` and `ideal` (as cp_map_job) for a width x height
 * image whose position error is at most `max_error` pixels at every checked pixel:
 * every pixel with `check_every_pixel`, else each cell's four edges (every pixel along
 * them) and its centre. Chooses the spacing (64 down to 8) with the fewest exact pixels
 * that a coarser spacing did not already match. On error `out` holds nothing. */
camproj_status cp_compact_map_build(camproj_context *ctx, const cp_camera *camera,
                                    const cp_rectify *ideal, uint32_t width, uint32_t height,
                                    double max_error, bool check_every_pixel, cp_compact_map *out);

void cp_compact_map_free(cp_compact_map *map);

/* Bytes the map holds. */
size_t cp_compact_map_bytes(const cp_compact_map *map);

/* The positions of row v's pixels, into xs[u * step] and ys[u * step] (step 1 or 2), u in
 * [0, width): interpolated, or the exact cells' kept ones. The same floats at every SIMD
 * `level` and on every thread. */
void cp_compact_map_row(const cp_compact_map *map, cp_simd_level level, uint32_t v, float *xs,
                        float *ys, size_t step);

#endif
