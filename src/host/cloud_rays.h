/* Internal: the rays of camproj_depth_rays, computed once per camera on the host through
 * the backend's unprojection (for every backend: the rays' solver and statuses are then
 * camproj_unproject_pixels'). */
#ifndef CAMPROJ_HOST_CLOUD_RAYS_H
#define CAMPROJ_HOST_CLOUD_RAYS_H

#include <stddef.h>

#include "backend.h"
#include "camproj/depth.h"
#include "camproj/distortion.h"

/* The rays of every pixel centre of a width x height image (`camera` prepared; its pose is
 * not used): the backend's unprojection at depth 1, in bounded rows, scaled to z = 1
 * (CAMPROJ_DEPTH_Z) or unit length, as float32 into rays[3 * pixel], each pixel's status
 * into status[pixel] (NaN rays where it is not OK), and the largest |component| of an OK
 * ray into *ray_max (which the caller zeroes). */
camproj_status cp_host_compute_rays(camproj_context *ctx, const cp_camera *camera,
                                    const camproj_solver_options *criteria,
                                    camproj_depth_measure measure, size_t width, size_t height,
                                    float *rays, unsigned char *status, double *ray_max);

#endif
