/* Internal: the rows of the CPU remap, which cpu_remap.c dispatches to: every row writes
 * destination row v of job->dst from source positions xs[u * step], ys[u * step]. */
#ifndef CAMPROJ_CPU_REMAP_H
#define CAMPROJ_CPU_REMAP_H

#include <stddef.h>

#include "backend.h"
#include "host/simd.h"

typedef void (*cp_remap_rows_fn)(const cp_remap_job *job, size_t v, const float *xs,
                                 const float *ys, size_t step);

/* The chunked rows of every pixel type, channel count and interpolation, built for
 * `level` (the same bytes at every level). */
cp_remap_rows_fn cp_cpu_remap_rows_for(cp_simd_level level);

/* remap_row pixel by pixel: no chunks, no SIMD; the reference the tests compare with. */
void cp_cpu_remap_rows_generic(const cp_remap_job *job, size_t v, const float *xs,
                               const float *ys, size_t step);

#if defined(__x86_64__) && defined(__GNUC__)
/* 8-bit bilinear rows of `cn` channels with AVX2; the CPU must have AVX2 and FMA. */
void cp_cpu_remap_row_u8_bilinear_avx2(const cp_remap_job *job, size_t v, const float *xs,
                                       const float *ys, size_t step, unsigned cn);
#endif

#endif
