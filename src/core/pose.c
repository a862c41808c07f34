#include "camproj/pose.h"

#include <math.h>

#include "camproj/rotation.h"
#include "camproj/transform.h"
#include "core/error.h"
#include "core/linalg.h"

/* Both structs hold a rotation and a translation; what they mean differs, not what is valid. */
static camproj_status check_rigid(camproj_mat3 r, camproj_vec3 t, const char *name)
{
    CP_TRY(cp_check_rotation(r, name));
    if (!(isfinite(t.x) && isfinite(t.y) && isfinite(t.z)))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s translation is not finite", name);
    return CAMPROJ_OK;
}

camproj_extrinsics camproj_extrinsics_identity(void)
{
    camproj_extrinsics e = {cp_mat3_eye(), {0, 0, 0}};
    return e;
}

camproj_status camproj_extrinsics_from_pose(const camproj_pose *pose, camproj_extrinsics *out)
{
    CP_CHECK_NOT_NULL(pose, "pose");
    CP_CHECK_NOT_NULL(out, "out");
    CP_TRY(check_rigid(pose->R, pose->t, "pose.R"));
    camproj_extrinsics e;
    cp_rigid_inverse(pose->R, pose->t, &e.R, &e.t);
    *out = e;
    return CAMPROJ_OK;
}

camproj_status camproj_pose_from_extrinsics(const camproj_extrinsics *ext, camproj_pose *out)
{
    CP_CHECK_NOT_NULL(ext, "extrinsics");
    CP_CHECK_NOT_NULL(out, "out");
    CP_TRY(check_rigid(ext->R, ext->t, "extrinsics.R"));
    camproj_pose p;
    cp_rigid_inverse(ext->R, ext->t, &p.R, &p.t);
    *out = p;
    return CAMPROJ_OK;
}

camproj_status camproj_extrinsics_from_rvec_tvec(camproj_vec3 rvec, camproj_vec3 tvec,
                                                 camproj_extrinsics *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    if (!(isfinite(tvec.x) && isfinite(tvec.y) && isfinite(tvec.z)))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "tvec is not finite");
    camproj_mat3 r;
    CP_TRY(camproj_rotation_from_rvec(rvec, &r));
    out->R = r;
    out->t = tvec;
    return CAMPROJ_OK;
}

camproj_status camproj_extrinsics_to_rvec_tvec(const camproj_extrinsics *ext, camproj_vec3 *rvec,
                                               camproj_vec3 *tvec)
{
    CP_CHECK_NOT_NULL(ext, "extrinsics");
    if (rvec == NULL && tvec == NULL)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "rvec and tvec are both NULL");
    CP_TRY(check_rigid(ext->R, ext->t, "extrinsics.R"));
    camproj_vec3 r;
    CP_TRY(camproj_rotation_to_rvec(ext->R, &r));
    if (rvec)
        *rvec = r;
    if (tvec)
        *tvec = ext->t;
    return CAMPROJ_OK;
}

camproj_status camproj_extrinsics_to_matrix(const camproj_extrinsics *ext, camproj_mat4 *out)
{
    CP_CHECK_NOT_NULL(ext, "extrinsics");
    CP_CHECK_NOT_NULL(out, "out");
    CP_TRY(check_rigid(ext->R, ext->t, "extrinsics.R"));
    return camproj_mat4_from_linear(ext->R, ext->t, out);
}

camproj_status camproj_pose_to_matrix(const camproj_pose *pose, camproj_mat4 *out)
{
    CP_CHECK_NOT_NULL(pose, "pose");
    CP_CHECK_NOT_NULL(out, "out");
    CP_TRY(check_rigid(pose->R, pose->t, "pose.R"));
    return camproj_mat4_from_linear(pose->R, pose->t, out);
}

/* Splits a 4x4 rigid transform; camproj_mat4_inverse_rigid() performs the full check. */
static camproj_status split_rigid(camproj_mat4 m, camproj_mat3 *r, camproj_vec3 *t)
{
    camproj_mat4 unused;
    CP_TRY(camproj_mat4_inverse_rigid(m, &unused));
    *r = camproj_mat4_linear_part(m);
    t->x = m.m[0][3];
    t->y = m.m[1][3];
    t->z = m.m[2][3];
    return CAMPROJ_OK;
}

camproj_status camproj_extrinsics_from_matrix(camproj_mat4 m, camproj_extrinsics *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    camproj_extrinsics e;
    CP_TRY(split_rigid(m, &e.R, &e.t));
    *out = e;
    return CAMPROJ_OK;
}

camproj_status camproj_pose_from_matrix(camproj_mat4 m, camproj_pose *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    camproj_pose p;
    CP_TRY(split_rigid(m, &p.R, &p.t));
    *out = p;
    return CAMPROJ_OK;
}

camproj_status camproj_pose_from_quaternion(camproj_quat q, camproj_vec3 centre, camproj_pose *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    if (!(isfinite(centre.x) && isfinite(centre.y) && isfinite(centre.z)))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "centre is not finite");
    camproj_mat3 r;
    CP_TRY(camproj_rotation_from_quaternion(q, &r));
    out->R = r;
    out->t = centre;
    return CAMPROJ_OK;
}

/* Camera z towards the target, x = z cross up (the image's right), y = z cross x (down). */
camproj_status camproj_pose_look_at(camproj_vec3 eye, camproj_vec3 target, camproj_vec3 up,
                                    camproj_pose *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    double all[9] = {eye.x, eye.y, eye.z, target.x, target.y, target.z, up.x, up.y, up.z};
    if (!cp_all_finite(all, 9))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "eye, target or up is not finite");
    camproj_vec3 forward = cp_vec3_sub(target, eye);
    double fn = cp_vec3_norm(forward);
    if (!(fn > 0.0) || !isfinite(fn))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "eye and target coincide");
    camproj_vec3 z = cp_vec3_scale(forward, 1.0 / fn);
    double un = cp_vec3_norm(up);
    if (!(un > 0.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "up is the zero vector");
    camproj_vec3 x = cp_vec3_cross(z, cp_vec3_scale(up, 1.0 / un));
    double xn = cp_vec3_norm(x);
    if (!(xn > 1e-9))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "up is parallel to the viewing direction");
    x = cp_vec3_scale(x, 1.0 / xn);
    camproj_vec3 y = cp_vec3_cross(z, x);
    camproj_pose p;
    p.R.m[0][0] = x.x;
    p.R.m[1][0] = x.y;
    p.R.m[2][0] = x.z;
    p.R.m[0][1] = y.x;
    p.R.m[1][1] = y.y;
    p.R.m[2][1] = y.z;
    p.R.m[0][2] = z.x;
    p.R.m[1][2] = z.y;
    p.R.m[2][2] = z.z;
    p.t = eye;
    *out = p;
    return CAMPROJ_OK;
}

camproj_status camproj_world_to_camera(const camproj_extrinsics *ext, camproj_vec3 xw,
                                       camproj_vec3 *out)
{
    CP_CHECK_NOT_NULL(ext, "extrinsics");
    CP_CHECK_NOT_NULL(out, "out");
    CP_TRY(check_rigid(ext->R, ext->t, "extrinsics.R"));
    if (!(isfinite(xw.x) && isfinite(xw.y) && isfinite(xw.z)))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "point is not finite");
    camproj_vec3 r = cp_mat3_apply(ext->R, xw);
    out->x = r.x + ext->t.x;
    out->y = r.y + ext->t.y;
    out->z = r.z + ext->t.z;
    return CAMPROJ_OK;
}

camproj_status camproj_camera_to_world(const camproj_extrinsics *ext, camproj_vec3 xc,
                                       camproj_vec3 *out)
{
    CP_CHECK_NOT_NULL(ext, "extrinsics");
    CP_CHECK_NOT_NULL(out, "out");
    CP_TRY(check_rigid(ext->R, ext->t, "extrinsics.R"));
    if (!(isfinite(xc.x) && isfinite(xc.y) && isfinite(xc.z)))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "point is not finite");
    *out = cp_mat3_apply(cp_mat3_t(ext->R), cp_vec3_sub(xc, ext->t));
    return CAMPROJ_OK;
}
