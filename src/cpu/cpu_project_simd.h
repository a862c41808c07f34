/* Internal: the vectorised projection (cpu_project_simd.c). */
#ifndef CAMPROJ_CPU_PROJECT_SIMD_H
#define CAMPROJ_CPU_PROJECT_SIMD_H

#include <stdbool.h>
#include <stddef.h>

#include "backend.h"
#include "host/simd.h"

/* Projects points [begin, end) of the job into its pixels (and depth), with the instruction
 * set `level` (cp_cpu_simd_level(), asked once by the caller), and their statuses into
 * status_block[0, end - begin): the caller counts them and writes the status view. Every
 * camera model, lens and view layout; the bytes cp_project and cpu_points.c's output rule
 * give. */
void cp_cpu_project_block(const cp_project_job *job, cp_simd_level level, size_t begin, size_t end,
                          unsigned char *status_block);

#endif
