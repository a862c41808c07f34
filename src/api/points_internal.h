/* Internal: validation shared by the bulk entry points (points.c, resident.c). */
#ifndef CAMPROJ_API_POINTS_INTERNAL_H
#define CAMPROJ_API_POINTS_INTERNAL_H

#include "backend.h"

/* Checks the outputs of a projection of `n` points into `job` (pixels, depth, status),
 * and that none overlaps another or `points` (NULL when the input is not the caller's). */
camproj_status cp_check_projection_outputs(const camproj_projection_outputs *outputs, size_t n,
                                           const cp_view *points, cp_project_job *job);

/* Hands a job's per-status totals to the caller's optional counters. */
void cp_copy_counts(camproj_point_counts *counts, const cp_counts local);

#endif
