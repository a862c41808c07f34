// Bulk unprojection: pixels and depths -> world points and status (cp_unproject).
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
    for (uint j = 0u; j < CP_BATCH; j++) {
        uint i = cp_element(j);
        if (i < pc.count) {
            cp_vec2 px = cp_v2(cp_load_in0(i, 0u), cp_load_in0(i, 1u));
            cp_unprojection u =
                cp_unproject(cam, px, cp_load_in1(i, 0u), pc.max_iterations, pc.tolerance);
            cp_store_out0(i, 0u, u.p.x);
            cp_store_out0(i, 1u, u.p.y);
            cp_store_out0(i, 2u, u.p.z);
            cp_store_status(i, u.status);
            cp_count(u.status);
        }
    }
    cp_counts_end();
}
