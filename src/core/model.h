/* Internal: the shared model math (shaders/camproj_model.h) instantiated for C, in double
 * precision, plus the checks that its identifiers match the public enums. */
#ifndef CAMPROJ_CORE_MODEL_H
#define CAMPROJ_CORE_MODEL_H

#include "camproj/camera.h"
#include "camproj/distortion.h"
#include "camproj/maps.h"
#include "camproj/status.h"
#include "core/lens_models.h"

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
_Static_assert(CP_VIEW_PINHOLE == CAMPROJ_VIEW_PINHOLE, "view ids");
_Static_assert(CP_VIEW_CYLINDRICAL == CAMPROJ_VIEW_CYLINDRICAL, "view ids");
_Static_assert(CP_VIEW_EQUIRECTANGULAR == CAMPROJ_VIEW_EQUIRECTANGULAR, "view ids");
_Static_assert(CP_VIEW_STEREOGRAPHIC == CAMPROJ_VIEW_STEREOGRAPHIC, "view ids");

/* Every lens of the list (core/lens_models.h) has the public enum's value in the shaders,
 * and the ids' order keeps cp_lens_takes_ray() one comparison: RAY lenses come last. */
#define CP_LENS_ID_ASSERTS(id, name, count, kind, formats)                                         \
    _Static_assert(CP_LENS_##id == CAMPROJ_DISTORTION_##id, "lens id of " name);                   \
    _Static_assert((CP_LENS_KIND_##kind == CP_LENS_KIND_RAY) == (CP_LENS_##id >= CP_LENS_UNIFIED), \
                   "cp_lens_takes_ray() of " name);
CP_LENS_MODELS(CP_LENS_ID_ASSERTS)
#undef CP_LENS_ID_ASSERTS
_Static_assert(CP_LENS_MODEL_COUNT == CP_LENS_THIN_PRISM_FISHEYE + 1,
               "the shaders' CP_LENS_* ids are the list's, in its order");

#endif
