// Depth rendering with 32-bit atomics only, in two passes over the points: the first keeps
// each pixel's smallest depth order bits, the second the lowest index among the points
// whose depth equals it. The pair is the key depth64.comp keeps, so the result is the same.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_8bit_storage : require

#define CP_KERNEL_OWN_OUTPUTS
#include "camproj_model.h"
#include "camproj_gpu.h"
#include "kernel_io.glsl"

layout(std430, set = 0, binding = CP_BINDING_OUT0) buffer Depths { uint d[]; } depths;
layout(std430, set = 0, binding = CP_BINDING_OUT1) buffer Index { uint i[]; } winners;
layout(std430, set = 0, binding = CP_BINDING_STATUS) buffer Hits { uint n[]; } hits;

void cp_zb_write(uint pixel, uint bits, uint index)
{
    if ((pc.zb_mode & CP_ZB_INDEX_PASS) != 0u) {
        if (depths.d[pixel] == bits)
            atomicMin(winners.i[pixel], index);
    } else {
        atomicMin(depths.d[pixel], bits);
        if ((pc.zb_mode & CP_ZB_HITS) != 0u)
            atomicAdd(hits.n[pixel], 1u);
    }
}

#include "depth_body.glsl"
