/* Internal: the CPU backend's bulk point loops. */
#ifndef CAMPROJ_CPU_POINTS_H
#define CAMPROJ_CPU_POINTS_H

#include "backend.h"

camproj_status cp_cpu_project_points(camproj_context *ctx, const cp_project_job *job,
                                     cp_counts counts);
camproj_status cp_cpu_unproject_pixels(camproj_context *ctx, const cp_unproject_job *job,
                                       cp_counts counts);
camproj_status cp_cpu_undistort_pixels(camproj_context *ctx, const cp_undistort_job *job,
                                       cp_counts counts);

/* cpu_maps.c */
camproj_status cp_cpu_undistort_map(camproj_context *ctx, const cp_map_job *job, cp_counts counts);

#endif
