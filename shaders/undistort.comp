// Bulk undistortion of pixel coordinates, with optional rectification and new camera
// matrix (cp_undistort_pixel).
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_8bit_storage : require

#include "camproj_model.h"
#include "camproj_gpu.h"
#include "kernel_io.glsl"

void main()
{
    cp_counts_begin();
    cp_camera cam = cp_load_camera();
    cp_rectify rect = params.rectify;
    for (uint j = 0u; j < CP_BATCH; j++) {
        uint i = cp_element(j);
        if (i < pc.count) {
            cp_vec2 px = cp_v2(cp_load_in0(i, 0u), cp_load_in0(i, 1u));
            cp_solve_out s = cp_undistort_pixel(cam, rect, px, pc.max_iterations, pc.tolerance);
            cp_store_out0(i, 0u, s.p.x);
            cp_store_out0(i, 1u, s.p.y);
            cp_store_status(i, s.status);
            cp_count(s.status);
        }
    }
    cp_counts_end();
}
