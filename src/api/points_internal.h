/* Internal: validation shared by the bulk entry points (points.c, resident.c). */
#ifndef CAMPROJ_API_POINTS_INTERNAL_H
#define CAMPROJ_API_POINTS_INTERNAL_H

#include "backend.h"

/* The job of a projection of `n` points (camproj_project_points and its resident form):
 * the prepared camera, the checked outputs (pixels, depth, status), none overlapping
 * another or `points`, and `points` as the input (NULL when the input is not the
 * caller's: resident points). */
camproj_status cp_prepare_projection(const camproj_camera *camera, size_t n, const cp_view *points,
                                     const camproj_projection_outputs *outputs,
                                     cp_project_job *job);

/* Hands a job's per-status totals to the caller's optional counters. */
void cp_copy_counts(camproj_point_counts *counts, const cp_counts local);

/* camproj_resident_points_create() without the report (for the library's own resident
 * arrays, such as depth rays on a device). */
camproj_status cp_resident_points_create(camproj_context *ctx, const camproj_input_view *points,
                                        camproj_resident_points **out);

#endif
