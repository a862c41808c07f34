/* Internal: turning a public camera into the prepared form the model math works on. */
#ifndef CAMPROJ_CORE_CAMERA_INTERNAL_H
#define CAMPROJ_CORE_CAMERA_INTERNAL_H

#include "camproj/camera.h"
#include "core/model.h"

/* Validates `camera` (INVALID_ARGUMENT with a message naming the field) and fills `out`. */
camproj_status cp_prepare_camera(const camproj_camera *camera, cp_camera *out);

/* Validation only; `name` prefixes messages ("camera"). */
camproj_status cp_check_camera(const camproj_camera *camera, const char *name);

/* fx, fy finite and > 0, skew, cx, cy finite; `name` prefixes messages. */
camproj_status cp_check_intrinsics(const camproj_intrinsics *k, const char *name);

/* The affine block on (x, y) must be regular for unprojection with an affine camera. */
camproj_status cp_check_unprojectable(const camproj_camera *camera);

#endif
