/* Single-point projection and unprojection: the CPU reference path for one point. */
#include "camproj/camera.h"

#include "core/camera_internal.h"
#include "core/error.h"
#include "core/lens.h"

camproj_status camproj_project_point(const camproj_camera *camera, camproj_vec3 world,
                                     camproj_vec2 *pixel, double *depth,
                                     camproj_point_status *status)
{
    CP_CHECK_NOT_NULL(camera, "camera");
    CP_CHECK_NOT_NULL(pixel, "pixel");
    CP_CHECK_NOT_NULL(status, "status");
    cp_camera c;
    CP_TRY(cp_prepare_camera(camera, &c));
    cp_projection p = cp_project(c, cp_v3(world.x, world.y, world.z));
    pixel->x = p.u;
    pixel->y = p.v;
    if (depth)
        *depth = p.depth;
    *status = (camproj_point_status)p.status;
    return CAMPROJ_OK;
}

camproj_status camproj_unproject_pixel(const camproj_camera *camera, camproj_vec2 pixel,
                                       double depth, const camproj_solver_options *criteria,
                                       camproj_vec3 *world, camproj_point_status *status)
{
    CP_CHECK_NOT_NULL(camera, "camera");
    CP_CHECK_NOT_NULL(world, "world");
    CP_CHECK_NOT_NULL(status, "status");
    camproj_solver_options crit = {0, 0.0};
    CP_TRY(cp_check_criteria(criteria, &crit));
    cp_camera c;
    CP_TRY(cp_prepare_camera(camera, &c));
    CP_TRY(cp_check_unprojectable(camera));
    cp_unprojection u =
        cp_unproject(c, cp_v2(pixel.x, pixel.y), depth, crit.max_iterations, crit.tolerance);
    world->x = u.p.x;
    world->y = u.p.y;
    world->z = u.p.z;
    *status = (camproj_point_status)u.status;
    return CAMPROJ_OK;
}
