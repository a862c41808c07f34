// Undistortion maps: for every pixel of the new image, the source pixel (cp_map_source).
// out0 holds (x, y) pairs, or with a second output (planar maps) x in out0 and y in out1.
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
            float u = float(i % pc.width);
            float v = float(pc.row0 + i / pc.width);
            cp_projection p = cp_map_source(cam, rect, u, v);
            if (CP_HAS_OUT1) {
                cp_store_out0(i, 0u, p.u);
                cp_store_out1(i, 0u, p.v);
            } else {
                cp_store_out0(i, 0u, p.u);
                cp_store_out0(i, 1u, p.v);
            }
            cp_store_status(i, p.status);
            cp_count(p.status);
        }
    }
    cp_counts_end();
}
