/* Undistortion maps on the Vulkan backend: the map kernel over width x height elements,
 * in chunks of whole rows (vk_dispatch.c). */
#include <string.h>

#include "vk/vk_dispatch.h"
#include "vk/vk_points.h"

camproj_status cp_vk_undistort_map(camproj_context *ctx, const cp_map_job *job, cp_counts counts)
{
    cp_vk_run run;
    memset(&run, 0, sizeof run);
    run.kernel = CP_VK_SHADER_MAP;
    run.camera = job->camera;
    run.rectify = job->ideal;
    run.count = (size_t)job->width * job->height;
    run.row_width = job->width;
    if (job->xy.data) {
        run.arrays[CP_VK_OUT0] = job->xy;
    } else {
        run.arrays[CP_VK_OUT0] = job->x;
        run.arrays[CP_VK_OUT1] = job->y;
    }
    run.arrays[CP_VK_STATUS] = job->status;
    return cp_vk_execute(cp_vk_of(ctx), &run, counts);
}
