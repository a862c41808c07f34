/**
 * @file camproj/pose.h
 * @brief World <-> camera coordinate systems: camera pose versus extrinsics.
 *
 * Two descriptions of the same rigid placement, kept as distinct types so that they cannot
 * be mixed up:
 *
 * - ::camproj_pose (camera in the world, M_w<-c): the columns of R are the camera's x, y, z
 *   axes expressed in world coordinates, and t is the camera centre in world coordinates.
 *   X_w = R X_c + t.
 * - ::camproj_extrinsics (world to camera, M_c<-w): X_c = R* X_w + T*, with R* = R^T and
 *   T* = -R^T t. This is what OpenCV's rvec/tvec describe and what projection uses.
 *
 * Camera axes follow OpenCV: x to the right of the image, y down, z forward (optical axis).
 *
 * Thread-safety: safe (pure functions).
 */
#ifndef CAMPROJ_POSE_H
#define CAMPROJ_POSE_H

#include "camproj/status.h"
#include "camproj/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Camera-to-world: R's columns are the camera axes in the world, t the camera centre. */
typedef struct camproj_pose {
    camproj_mat3 R;
    camproj_vec3 t; /**< camera centre, world units */
} camproj_pose;

/** World-to-camera: X_c = R X_w + t (OpenCV's rvec/tvec). */
typedef struct camproj_extrinsics {
    camproj_mat3 R;
    camproj_vec3 t; /**< world origin in camera coordinates, world units */
} camproj_extrinsics;

/** The identity placement: camera at the world origin, axes aligned. */
CAMPROJ_API camproj_extrinsics camproj_extrinsics_identity(void);

/** R* = R^T, T* = -R^T t. Fails if R is not a rotation. */
CAMPROJ_API camproj_status camproj_extrinsics_from_pose(const camproj_pose *pose,
                                                        camproj_extrinsics *out);
/** The inverse conversion: R = R*^T, t = -R*^T T* (the camera centre). */
CAMPROJ_API camproj_status camproj_pose_from_extrinsics(const camproj_extrinsics *ext,
                                                        camproj_pose *out);

/** From OpenCV rvec/tvec (world-to-camera rotation vector and translation). */
CAMPROJ_API camproj_status camproj_extrinsics_from_rvec_tvec(camproj_vec3 rvec, camproj_vec3 tvec,
                                                             camproj_extrinsics *out);
/** To OpenCV rvec/tvec. Either output may be NULL if not wanted, not both. */
CAMPROJ_API camproj_status camproj_extrinsics_to_rvec_tvec(const camproj_extrinsics *ext,
                                                           camproj_vec3 *rvec, camproj_vec3 *tvec);

/** M_c<-w as a 4x4 rigid transform [R* | T*; 0 0 0 1]. */
CAMPROJ_API camproj_status camproj_extrinsics_to_matrix(const camproj_extrinsics *ext,
                                                        camproj_mat4 *out);
/** Extrinsics from a 4x4 rigid transform M_c<-w; non-rigid matrices give INVALID_ARGUMENT. */
CAMPROJ_API camproj_status camproj_extrinsics_from_matrix(camproj_mat4 m, camproj_extrinsics *out);
/** M_w<-c as a 4x4 rigid transform [R | t; 0 0 0 1]. */
CAMPROJ_API camproj_status camproj_pose_to_matrix(const camproj_pose *pose, camproj_mat4 *out);
/** Pose from a 4x4 rigid transform M_w<-c. */
CAMPROJ_API camproj_status camproj_pose_from_matrix(camproj_mat4 m, camproj_pose *out);

/** From a translation (camera centre) and orientation quaternion, as ROS / SLAM poses come. */
CAMPROJ_API camproj_status camproj_pose_from_quaternion(camproj_quat q, camproj_vec3 centre,
                                                        camproj_pose *out);

/**
 * A camera at `eye` looking at `target`, with the image's "up" (-y) as close to `up` as
 * possible. Fails with INVALID_ARGUMENT when eye == target or `up` is parallel to the
 * viewing direction.
 */
CAMPROJ_API camproj_status camproj_pose_look_at(camproj_vec3 eye, camproj_vec3 target,
                                                camproj_vec3 up, camproj_pose *out);

/** X_c = R* X_w + T*. */
CAMPROJ_API camproj_status camproj_world_to_camera(const camproj_extrinsics *ext, camproj_vec3 xw,
                                                   camproj_vec3 *out);
/** X_w = R*^T (X_c - T*). */
CAMPROJ_API camproj_status camproj_camera_to_world(const camproj_extrinsics *ext, camproj_vec3 xc,
                                                   camproj_vec3 *out);

#ifdef __cplusplus
}
#endif

#endif
