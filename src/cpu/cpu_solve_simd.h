/* Internal: the vectorised undistortion of pixels (cpu_solve_simd.c). */
#ifndef CAMPROJ_CPU_SOLVE_SIMD_H
#define CAMPROJ_CPU_SOLVE_SIMD_H

#include <stddef.h>

#include "backend.h"
#include "host/simd.h"

/* cp_undistort(*c, cp_pixel_to_distorted(*c, (pu[i], pv[i])), cp_metric_pixels(*c),
 * max_iter, tol) for i in [0, n): the ideal normalised point into (ox[i], oy[i]) (NaN
 * unless OK) and the status into status[i], bit for bit as the scalar solver gives them,
 * with the instruction set `level` (cp_cpu_simd_level(), asked once by the caller). */
void cp_cpu_undistort_block(const cp_camera *c, cp_simd_level level, size_t n, const double *pu,
                            const double *pv, cp_uint max_iter, double tol, double *ox, double *oy,
                            unsigned char *status);

#endif
