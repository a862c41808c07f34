// Bulk projection: world points -> pixels, depth and status (cp_project).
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
            cp_vec3 w = cp_v3(cp_load_in0(i, 0u), cp_load_in0(i, 1u), cp_load_in0(i, 2u));
            cp_projection p = cp_project(cam, w);
            cp_store_out0(i, 0u, p.u);
            cp_store_out0(i, 1u, p.v);
            cp_store_out1(i, 0u, p.depth);
            cp_store_status(i, p.status);
            cp_count(p.status);
        }
    }
    cp_counts_end();
}
