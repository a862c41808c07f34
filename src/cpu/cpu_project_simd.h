/* Internal: the vectorised projection of packed points (cpu_project_simd.c). */
#ifndef CAMPROJ_CPU_PROJECT_SIMD_H
#define CAMPROJ_CPU_PROJECT_SIMD_H

#include <stdbool.h>
#include <stddef.h>

#include "backend.h"

/* Whether the vectorised loop takes this job's layout: a perspective camera without lens
 * or with Brown-Conrady without tilt; packed points, pixels and depth of one scalar type. */
bool cp_cpu_project_packed_takes(const cp_project_job *job);

/* Projects points [begin, end) of the job into its pixels (and depth), and their statuses
 * into status_block[0, end - begin): the caller counts them and writes the status view. */
void cp_cpu_project_packed(const cp_project_job *job, size_t begin, size_t end,
                           unsigned char *status_block);

#endif
