/* Internal: the Vulkan backend's entry points for the ops table. */
#ifndef CAMPROJ_VK_POINTS_H
#define CAMPROJ_VK_POINTS_H

#include "backend.h"

camproj_status cp_vk_project_points(camproj_context *ctx, const cp_project_job *job,
                                    cp_counts counts);
camproj_status cp_vk_project_resident(camproj_context *ctx, const cp_project_job *job,
                                      const camproj_resident_points *resident, cp_counts counts);
camproj_status cp_vk_unproject_pixels(camproj_context *ctx, const cp_unproject_job *job,
                                      cp_counts counts);
camproj_status cp_vk_undistort_pixels(camproj_context *ctx, const cp_undistort_job *job,
                                      cp_counts counts);
camproj_status cp_vk_depth_to_points(camproj_context *ctx, const cp_to_points_job *job);
camproj_status cp_vk_render_depth(camproj_context *ctx, const cp_depth_job *job, cp_counts counts);
camproj_status cp_vk_undistort_map(camproj_context *ctx, const cp_map_job *job, cp_counts counts);
camproj_status cp_vk_remap(camproj_context *ctx, const cp_remap_job *job);
camproj_status cp_vk_undistorter_create(camproj_context *ctx, const cp_remap_job *job,
                                        const float *map_xy, bool keep_map, void **out);
void cp_vk_undistorter_destroy(camproj_context *ctx, void *data);
camproj_status cp_vk_resident_create(camproj_context *ctx, const cp_view *points,
                                     camproj_resident_points *resident);
void cp_vk_resident_destroy(camproj_context *ctx, camproj_resident_points *resident);

#endif
