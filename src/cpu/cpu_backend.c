/* The CPU backend: the double-precision reference path, always compiled in. */
#include <stdio.h>

#include "api/context_internal.h"
#include "cpu/cpu_points.h"
#include "cpu/cpu_maps.h"
#include "host/simd.h"

static void cpu_fill_info(const camproj_context *ctx, camproj_context_info *info)
{
    (void)ctx;
    info->cpu_simd = cp_cpu_simd_name(cp_cpu_simd_level());
}

static const cp_backend_ops cpu_ops = {
    .project_points = cp_cpu_project_points,
    .unproject_pixels = cp_cpu_unproject_pixels,
    .undistort_pixels = cp_cpu_undistort_pixels,
    .undistort_map = cp_cpu_undistort_map,
    .remap = cp_cpu_remap,
    .remap_reads_grid = true,
    .resident_create = NULL,
    .resident_destroy = NULL,
    .project_resident = NULL,
    .fill_info = cpu_fill_info,
    .destroy = NULL,
};

camproj_status cp_cpu_backend_init(camproj_context *ctx)
{
    const unsigned threads = ctx->num_threads; /* chosen by camproj_context_create */
    ctx->backend = CAMPROJ_BACKEND_CPU;
    ctx->device_type = CAMPROJ_DEVICE_HOST;
    ctx->ops = &cpu_ops;
    snprintf(ctx->device_name, sizeof ctx->device_name, "cpu (%u thread%s)", threads,
             threads == 1 ? "" : "s");
    return CAMPROJ_OK;
}
