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

static cp_vk_run run_of(cp_vk_shader_id kernel, const cp_camera *camera, size_t count)
{
    cp_vk_run run;
    memset(&run, 0, sizeof run);
    run.kernel = kernel;
    run.camera = *camera;
    run.count = count;
    return run;
}

/* Pixels, depth and status: a projection's outputs, from the caller's or resident points. */
static void projection_outputs(const cp_project_job *job, cp_vk_run *run)
{
    run->arrays[CP_VK_OUT0] = job->pixels;
    run->arrays[CP_VK_OUT1] = job->depth;
    run->arrays[CP_VK_STATUS] = job->status;
}

camproj_status cp_vk_project_points(camproj_context *ctx, const cp_project_job *job,
                                    cp_counts counts)
{
    cp_vk_run run = run_of(CP_VK_SHADER_PROJECT, &job->camera, job->points.count);
    run.arrays[CP_VK_IN0] = job->points;
    projection_outputs(job, &run);
    return cp_vk_execute(cp_vk_of(ctx), &run, counts);
}

camproj_status cp_vk_project_resident(camproj_context *ctx, const cp_project_job *job,
                                      const camproj_resident_points *resident, cp_counts counts)
{
    const cp_vk_resident *points = resident->backend_data;
    cp_vk_run run = run_of(CP_VK_SHADER_PROJECT, &job->camera, points->count);
    run.resident = points;
    projection_outputs(job, &run);
    return cp_vk_execute(cp_vk_of(ctx), &run, counts);
}

camproj_status cp_vk_unproject_pixels(camproj_context *ctx, const cp_unproject_job *job,
                                      cp_counts counts)
{
    cp_vk_run run = run_of(CP_VK_SHADER_UNPROJECT, &job->camera, job->pixels.count);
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
    cp_vk_run run = run_of(CP_VK_SHADER_UNDISTORT, &job->camera, job->pixels.count);
    run.rectify = job->rectify;
    run.arrays[CP_VK_IN0] = job->pixels;
    run.arrays[CP_VK_OUT0] = job->points;
    run.arrays[CP_VK_STATUS] = job->status;
    run.max_iterations = job->max_iterations;
    run.tolerance = tolerance_float(job->tolerance);
    return cp_vk_execute(cp_vk_of(ctx), &run, counts);
}

_Static_assert(CAMPROJ_POINT_NO_DEPTH == 7, "shaders/to_points.comp's CP_STATUS_NO_DEPTH");

camproj_status cp_vk_depth_to_points(camproj_context *ctx, const cp_to_points_job *job)
{
    cp_vk_run run = run_of(CP_VK_SHADER_TO_POINTS, &job->camera, job->depth.count);
    run.resident = job->rays->backend_data;
    run.arrays[CP_VK_IN1] = job->depth;
    run.arrays[CP_VK_OUT0] = job->points;
    run.arrays[CP_VK_STATUS] = job->status;
    cp_counts ignored = {0}; /* the API counts, with the rays' own statuses */
    return cp_vk_execute(cp_vk_of(ctx), &run, ignored);
}
