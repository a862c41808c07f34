/* The bulk operations of points.h on the Vulkan backend: each is one kernel over the
 * job's arrays (vk_dispatch.c does the chunking and the transfers). */
#include <string.h>

#include "vk/vk_dispatch.h"
#include "vk/vk_points.h"

static float tolerance_float(double tol)
{
    /* The kernels raise it to their float rounding floor anyway (cp_tolerance_floor). */
    return tol < 3.0e38 ? (float)tol : 3.0e38f;
}

camproj_status cp_vk_project_points(camproj_context *ctx, const cp_project_job *job,
                                    cp_counts counts)
{
    cp_vk_run run;
    memset(&run, 0, sizeof run);
    run.kernel = CP_VK_SHADER_PROJECT;
    run.camera = job->camera;
    run.count = job->points.count;
    run.arrays[CP_VK_IN0] = job->points;
    run.arrays[CP_VK_OUT0] = job->pixels;
    run.arrays[CP_VK_OUT1] = job->depth;
    run.arrays[CP_VK_STATUS] = job->status;
    return cp_vk_execute(cp_vk_of(ctx), &run, counts);
}

camproj_status cp_vk_project_resident(camproj_context *ctx, const cp_project_job *job,
                                      const camproj_resident_points *resident, cp_counts counts)
{
    cp_vk_run run;
    memset(&run, 0, sizeof run);
    run.kernel = CP_VK_SHADER_PROJECT;
    run.camera = job->camera;
    run.resident = resident->backend_data;
    run.count = run.resident->count;
    run.arrays[CP_VK_OUT0] = job->pixels;
    run.arrays[CP_VK_OUT1] = job->depth;
    run.arrays[CP_VK_STATUS] = job->status;
    return cp_vk_execute(cp_vk_of(ctx), &run, counts);
}

camproj_status cp_vk_unproject_pixels(camproj_context *ctx, const cp_unproject_job *job,
                                      cp_counts counts)
{
    cp_vk_run run;
    memset(&run, 0, sizeof run);
    run.kernel = CP_VK_SHADER_UNPROJECT;
    run.camera = job->camera;
    run.count = job->pixels.count;
    run.arrays[CP_VK_IN0] = job->pixels;
    run.arrays[CP_VK_IN1] = job->depths;
    run.arrays[CP_VK_OUT0] = job->points;
    run.arrays[CP_VK_STATUS] = job->status;
    run.max_iterations = job->max_iterations;
    run.tolerance = tolerance_float(job->tolerance);
    return cp_vk_execute(cp_vk_of(ctx), &run, counts);
}

camproj_status cp_vk_undistort_pixels(camproj_context *ctx, const cp_undistort_job *job,
                                      cp_counts counts)
{
    cp_vk_run run;
    memset(&run, 0, sizeof run);
    run.kernel = CP_VK_SHADER_UNDISTORT;
    run.camera = job->camera;
    run.rectify = job->rectify;
    run.count = job->pixels.count;
    run.arrays[CP_VK_IN0] = job->pixels;
    run.arrays[CP_VK_OUT0] = job->points;
    run.arrays[CP_VK_STATUS] = job->status;
    run.max_iterations = job->max_iterations;
    run.tolerance = tolerance_float(job->tolerance);
    return cp_vk_execute(cp_vk_of(ctx), &run, counts);
}
