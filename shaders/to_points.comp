// Depth images to points (camproj_depth_to_points with the rays on the device): each
// pixel's resident ray (IN0, float32, z = 1 or unit length, NaN where its unprojection
// failed) times its depth (IN1, world units, 0 where empty), through the camera's pose
// (the host passes the identity for the camera frame). The API gives a failed ray its own
// status afterwards, and counts.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_8bit_storage : require

#include "camproj_model.h"
#include "camproj_gpu.h"
#include "kernel_io.glsl"

// camproj_point_status's NO_DEPTH (the host static-asserts it): past the CP_STATUS_SLOTS
// the kernels count, which is why this one counts nothing.
#define CP_STATUS_NO_DEPTH 7u

void main()
{
    cp_camera cam = cp_load_camera();
    for (uint j = 0u; j < CP_BATCH; j++) {
        uint i = cp_element(j);
        if (i < pc.count) {
            float d = cp_load_in1(i, 0u);
            cp_vec3 ray = cp_v3(cp_load_in0(i, 0u), cp_load_in0(i, 1u), cp_load_in0(i, 2u));
            cp_vec3 q = cp_camera_to_world(cam, cp_v3(d * ray.x, d * ray.y, d * ray.z));
            uint status = CP_STATUS_OK;
            if (!(d > 0.0 && d <= 3.402823466e38))
                status = CP_STATUS_NO_DEPTH;
            else if (!(cp_isfinite(q.x) && cp_isfinite(q.y) && cp_isfinite(q.z)))
                status = CP_STATUS_NONFINITE;
            if (status != CP_STATUS_OK)
                q = cp_v3(cp_nan(), cp_nan(), cp_nan());
            cp_store_out0(i, 0u, q.x);
            cp_store_out0(i, 1u, q.y);
            cp_store_out0(i, 2u, q.z);
            cp_store_status(i, status);
        }
    }
}
