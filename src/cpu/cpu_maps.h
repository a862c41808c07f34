/* Internal: undistortion maps and image remapping on the CPU backend. */
#ifndef CAMPROJ_CPU_MAPS_H
#define CAMPROJ_CPU_MAPS_H

#include "api/context_internal.h"
#include "backend.h"
#include "host/simd.h"

/* Source pixels of pixels u0 .. u0 + n - 1 of row v of the new image (cp_map_source):
 * x into xs[i * xy_step], y into ys[i * xy_step], a status byte into status[i]. Returns
 * how many of them are not OK. `level` is cp_cpu_simd_level(), asked once per call by the
 * caller: asking per row (cpuid and getenv) cost a fifth of a 1080p map. */
size_t cp_cpu_map_row(const cp_camera *c, const cp_rectify *r, cp_simd_level level, uint32_t v,
                      size_t u0, size_t n, float *xs, float *ys, size_t xy_step,
                      unsigned char *status);

camproj_status cp_cpu_undistort_map(camproj_context *ctx, const cp_map_job *job, cp_counts counts);
camproj_status cp_cpu_remap(camproj_context *ctx, const cp_remap_job *job);

#endif
