/* Public camera -> prepared camera (the struct the shared model math works on). */
#include <math.h>
#include <string.h>

#include "core/camera_internal.h"
#include "core/error.h"
#include "core/lens.h"

camproj_status cp_prepare_camera(const camproj_camera *camera, cp_camera *out)
{
    CP_TRY(cp_check_camera(camera, "camera"));
    cp_camera c;
    memset(&c, 0, sizeof c);
    c.model = (cp_uint)camera->model;
    c.plane_sign = camera->image_plane == CAMPROJ_IMAGE_PLANE_INVERTED ? -1.0 : 1.0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            c.rot[i * 3 + j] = camera->extrinsics.R.m[i][j];
    c.trans[0] = camera->extrinsics.t.x;
    c.trans[1] = camera->extrinsics.t.y;
    c.trans[2] = camera->extrinsics.t.z;
    if (camera->model == CAMPROJ_CAMERA_AFFINE) {
        memcpy(c.affine, camera->affine, sizeof c.affine);
        /* Unused by the affine path, but keeps the pixel helpers well defined. */
        c.fx = c.fy = 1.0;
    } else {
        c.fx = camera->intrinsics.fx;
        c.fy = camera->intrinsics.fy;
        c.skew = camera->intrinsics.skew;
        c.cx = camera->intrinsics.cx;
        c.cy = camera->intrinsics.cy;
    }
    c.z_ref = camera->model == CAMPROJ_CAMERA_WEAK_PERSPECTIVE ? camera->reference_depth : 1.0;
    cp_prepare_lens(&camera->distortion, &c);
    if (camera->image_width > 0) {
        c.flags |= CP_FLAG_IMAGE_BOUNDS;
        c.width = (double)camera->image_width;
        c.height = (double)camera->image_height;
    }
    *out = c;
    return CAMPROJ_OK;
}
