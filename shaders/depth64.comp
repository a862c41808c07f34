// Depth rendering with 64-bit atomics: each pixel of the band keeps the minimum of the keys
// (depth order bits << 32 | point index) of the points that write it, in one pass.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_8bit_storage : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require

#define CP_KERNEL_OWN_OUTPUTS
#include "camproj_model.h"
#include "camproj_gpu.h"
#include "kernel_io.glsl"

layout(std430, set = 0, binding = CP_BINDING_OUT0) buffer Keys { uint64_t k[]; } keys;
layout(std430, set = 0, binding = CP_BINDING_STATUS) buffer Hits { uint n[]; } hits;

void cp_zb_write(uint pixel, uint bits, uint index)
{
    atomicMin(keys.k[pixel], (uint64_t(bits) << 32) | uint64_t(index));
    if ((pc.zb_mode & CP_ZB_HITS) != 0u)
        atomicAdd(hits.n[pixel], 1u);
}

#include "depth_body.glsl"
