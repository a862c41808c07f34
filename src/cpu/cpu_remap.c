/* Remap on the CPU backend: destination rows in parallel; per row, the source positions
 * come from the map or (fused) from cp_cpu_map_row into a per-thread row buffer, and the
 * row from the rows of cpu_remap_rows.c or cpu_remap_avx2.c.
 *
 * Each pixel either takes the fast path, where every tap lies inside the source and is
 * read without checks, or the border path, which applies the border rule tap by tap
 * (cpu/remap_pixels.h). */
#include <stdlib.h>
#include <string.h>

#include "camproj/remap.h"
#include "core/error.h"
#include "core/settings.h"
#include "cpu/cpu_maps.h"
#include "cpu/cpu_points.h"
#include "cpu/cpu_remap.h"
#include "host/compact_map.h"

static void remap_rows(const cp_remap_job *job, size_t v, const float *xs, const float *ys,
                       size_t step, bool simd, cp_remap_rows_fn rows)
{
    (void)simd;
#if defined(__x86_64__) && defined(__GNUC__)
    if (job->src.type == CAMPROJ_PIXEL_U8 && job->interpolation == CAMPROJ_INTERPOLATION_BILINEAR &&
        simd) {
        cp_cpu_remap_row_u8_bilinear_avx2(job, v, xs, ys, step, job->src.channels);
        return;
    }
#endif
    rows(job, v, xs, ys, step);
}

camproj_status cp_cpu_remap(camproj_context *ctx, const cp_remap_job *job)
{
    const size_t w = job->dst.width, h = job->dst.height;
    const int team = cp_cpu_team_size(ctx, w * h);
    const bool fused = job->source == CP_REMAP_FUSED;
    const cp_compact_map *grid = job->source == CP_REMAP_FROM_GRID ? job->grid : NULL;
    /* Test hooks: CAMPROJ_TEST_CPU_GENERIC=1, remap_row pixel by pixel (what the chunked
     * rows are compared with); CAMPROJ_TEST_CPU_SCALAR_ROWS=1, the chunked rows without the
     * hand-written AVX2 ones (what those are compared with). */
    const bool generic = cp_test_hook_on(CP_SETTING_TEST_CPU_GENERIC);
    const bool scalar_rows = generic || cp_test_hook_on(CP_SETTING_TEST_CPU_SCALAR_ROWS);
    const cp_simd_level level = cp_cpu_simd_level();
    const cp_remap_rows_fn rows =
        generic ? cp_cpu_remap_rows_generic : cp_cpu_remap_rows_for(level);
    /* The AVX2 rows only where the level in use has AVX2: CAMPROJ_CPU_SIMD=baseline or
     * sse4.2 turns them off too. */
    const bool simd = !scalar_rows && level >= CP_SIMD_AVX2;
    /* Fused: per thread, one row of x, y and status. Whole rows, not tiles: tiles of
     * 32x128, 16x256 and 8x512 pixels (OpenCV's remap blocks are 32x128) measured no
     * faster at 1080p and 4K, and 8-bit bilinear 1.1-1.7x slower (decision record
     * 0007): rows already reuse the source lines their neighbours
     * loaded, and whole map rows keep the prefetcher on long runs. */
    unsigned char *scratch = NULL;
    const size_t row_bytes = (w * (2 * sizeof(float) + 1) + 63) & ~(size_t)63;
    if (fused || grid) {
        scratch = malloc(row_bytes * (size_t)team);
        if (scratch == NULL)
            return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate %zu bytes of scratch",
                            row_bytes * (size_t)team);
    }
#pragma omp parallel for num_threads(team) schedule(static)
    for (size_t v = 0; v < h; v++) {
        if (fused) {
            unsigned char *mine = scratch + row_bytes * cp_cpu_thread_index();
            float *xs = (float *)(void *)mine, *ys = xs + w;
            (void)cp_cpu_map_row(&job->camera, &job->ideal, level, (uint32_t)v, 0, w, xs, ys, 1,
                                 mine + 2 * sizeof(float) * w);
            remap_rows(job, v, xs, ys, 1, simd, rows);
        } else if (grid) {
            unsigned char *mine = scratch + row_bytes * cp_cpu_thread_index();
            float *xs = (float *)(void *)mine, *ys = xs + w;
            cp_compact_map_row(grid, level, (uint32_t)v, xs, ys, 1);
            remap_rows(job, v, xs, ys, 1, simd, rows);
        } else {
            remap_rows(job, v, job->map_x + v * job->map_stride, job->map_y + v * job->map_stride,
                       job->map_step, simd, rows);
        }
    }
    free(scratch);
    return CAMPROJ_OK;
}
