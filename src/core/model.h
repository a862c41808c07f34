/* Internal: the shared model math (shaders/camproj_model.h) instantiated for C, in double
 * precision, plus the checks that its identifiers match the public enums. */
#ifndef CAMPROJ_CORE_MODEL_H
#define CAMPROJ_CORE_MODEL_H

#include "camproj/camera.h"
#include "camproj/distortion.h"
#include "camproj/maps.h"
#include "camproj/status.h"

#include "camproj_model.h"

_Static_assert(CP_STATUS_OK == CAMPROJ_POINT_OK, "status ids");
_Static_assert(CP_STATUS_BEHIND == CAMPROJ_POINT_BEHIND_CAMERA, "status ids");
_Static_assert(CP_STATUS_NONFINITE == CAMPROJ_POINT_NONFINITE, "status ids");
_Static_assert(CP_STATUS_OUT_OF_DOMAIN == CAMPROJ_POINT_OUT_OF_DOMAIN, "status ids");
_Static_assert(CP_STATUS_NOT_CONVERGED == CAMPROJ_POINT_NOT_CONVERGED, "status ids");
_Static_assert(CP_STATUS_OUTSIDE_IMAGE == CAMPROJ_POINT_OUTSIDE_IMAGE, "status ids");
_Static_assert(CP_MODEL_PERSPECTIVE == CAMPROJ_CAMERA_PERSPECTIVE, "model ids");
_Static_assert(CP_MODEL_WEAK_PERSPECTIVE == CAMPROJ_CAMERA_WEAK_PERSPECTIVE, "model ids");
_Static_assert(CP_MODEL_AFFINE == CAMPROJ_CAMERA_AFFINE, "model ids");
_Static_assert(CP_LENS_NONE == CAMPROJ_DISTORTION_NONE, "lens ids");
_Static_assert(CP_VIEW_PINHOLE == CAMPROJ_VIEW_PINHOLE, "view ids");
_Static_assert(CP_VIEW_CYLINDRICAL == CAMPROJ_VIEW_CYLINDRICAL, "view ids");
_Static_assert(CP_VIEW_EQUIRECTANGULAR == CAMPROJ_VIEW_EQUIRECTANGULAR, "view ids");
_Static_assert(CP_VIEW_STEREOGRAPHIC == CAMPROJ_VIEW_STEREOGRAPHIC, "view ids");
_Static_assert(CP_LENS_BROWN_CONRADY == CAMPROJ_DISTORTION_BROWN_CONRADY, "lens ids");
_Static_assert(CP_LENS_KANNALA_BRANDT == CAMPROJ_DISTORTION_KANNALA_BRANDT, "lens ids");
_Static_assert(CP_LENS_UNIFIED == CAMPROJ_DISTORTION_UNIFIED, "lens ids");
_Static_assert(CP_LENS_EXTENDED_UNIFIED == CAMPROJ_DISTORTION_EXTENDED_UNIFIED, "lens ids");
_Static_assert(CP_LENS_DOUBLE_SPHERE == CAMPROJ_DISTORTION_DOUBLE_SPHERE, "lens ids");
_Static_assert(CP_LENS_FOV == CAMPROJ_DISTORTION_FOV, "lens ids");
_Static_assert(CP_LENS_MEI == CAMPROJ_DISTORTION_MEI, "lens ids");
_Static_assert(CP_LENS_FISHEYE624 == CAMPROJ_DISTORTION_FISHEYE624, "lens ids");
_Static_assert(CP_LENS_THIN_PRISM_FISHEYE == CAMPROJ_DISTORTION_THIN_PRISM_FISHEYE, "lens ids");

#endif
