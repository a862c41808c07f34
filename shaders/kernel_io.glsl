// Bindings, push constants and array access of the kernels over arrays (project,
// unproject, undistort, map). Include after camproj_model.h and camproj_gpu.h.

#define CP_PUSH_CONSTANTS cp_dispatch
#include "kernel_common.glsl"

layout(constant_id = CP_SPEC_IN0_F64) const bool CP_IN0_F64 = false;
layout(constant_id = CP_SPEC_IN1_F64) const bool CP_IN1_F64 = false;
layout(constant_id = CP_SPEC_OUT0_F64) const bool CP_OUT0_F64 = false;
layout(constant_id = CP_SPEC_OUT1_F64) const bool CP_OUT1_F64 = false;
layout(constant_id = CP_SPEC_HAS_OUT1) const bool CP_HAS_OUT1 = false;
layout(constant_id = CP_SPEC_HAS_STATUS) const bool CP_HAS_STATUS = false;
layout(constant_id = CP_SPEC_BATCH) const uint CP_BATCH = 1u;

// Element `j` of this invocation's batch: pass j covers one workgroup-wide run.
uint cp_element(uint j)
{
    return (gl_WorkGroupID.x * CP_BATCH + j) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
}

layout(std430, set = 0, binding = CP_BINDING_IN0) readonly buffer In0 { uint w[]; } in0;
layout(std430, set = 0, binding = CP_BINDING_IN1) readonly buffer In1 { uint w[]; } in1;
// The depth kernels bind their z-buffer there instead (CP_KERNEL_OWN_OUTPUTS).
#ifndef CP_KERNEL_OWN_OUTPUTS
layout(std430, set = 0, binding = CP_BINDING_OUT0) writeonly buffer Out0 { uint w[]; } out0;
layout(std430, set = 0, binding = CP_BINDING_OUT1) writeonly buffer Out1 { uint w[]; } out1;
layout(std430, set = 0, binding = CP_BINDING_STATUS) writeonly buffer Status { uint8_t b[]; } status_out;
#endif
layout(std430, set = 0, binding = CP_BINDING_COUNTS) buffer Counts { uint n[CP_STATUS_SLOTS]; } counts;

// IEEE binary64 -> binary32 with round-to-nearest-even, in integer arithmetic. Results
// below the smallest normal float flush to signed zero, as most GPUs treat denormals.
float cp_f64_to_f32(uint lo, uint hi)
{
    uint sign = hi & 0x80000000u;
    uint e = (hi >> 20) & 0x7ffu;
    uint m_hi = hi & 0xfffffu;
    if (e == 0x7ffu)
        return uintBitsToFloat(sign | 0x7f800000u | ((m_hi | lo) != 0u ? 0x400000u : 0u));
    int ex = int(e) - 1023 + 127;
    if (ex >= 255)
        return uintBitsToFloat(sign | 0x7f800000u);
    if (ex <= 0)
        return uintBitsToFloat(sign);
    uint mant = (m_hi << 3) | (lo >> 29);
    uint rest = lo & 0x1fffffffu;
    uint bits = sign | (uint(ex) << 23) | mant;
    // A carry out of the mantissa correctly bumps the exponent (to infinity at the top).
    if (rest > 0x10000000u || (rest == 0x10000000u && (mant & 1u) != 0u))
        bits += 1u;
    return uintBitsToFloat(bits);
}

// binary32 -> binary64 (exact); denormals are flushed like the arithmetic that made them.
uvec2 cp_f32_to_f64(float f)
{
    uint b = floatBitsToUint(f);
    uint sign = b & 0x80000000u;
    uint e = (b >> 23) & 0xffu;
    uint m = b & 0x7fffffu;
    if (e == 0xffu)
        return uvec2(m << 29, sign | 0x7ff00000u | (m >> 3));
    if (e == 0u)
        return uvec2(0u, sign);
    return uvec2(m << 29, sign | ((e + 896u) << 20) | (m >> 3));
}

#define CP_LOAD(buf, off, stride, f64, i, c)                                                 \
    ((f64) ? cp_f64_to_f32(buf.w[(off) + (i) * (stride) + 2u * (c)],                   \
                                 buf.w[(off) + (i) * (stride) + 2u * (c) + 1u])              \
                 : uintBitsToFloat(buf.w[(off) + (i) * (stride) + (c)]))

#define CP_STORE(buf, off, stride, f64, i, c, value)                                         \
    if (f64) {                                                                       \
        uvec2 cp_bits_ = cp_f32_to_f64(value);                                               \
        buf.w[(off) + (i) * (stride) + 2u * (c)] = cp_bits_.x;                               \
        buf.w[(off) + (i) * (stride) + 2u * (c) + 1u] = cp_bits_.y;                          \
    } else {                                                                                 \
        buf.w[(off) + (i) * (stride) + (c)] = floatBitsToUint(value);                        \
    }

float cp_load_in0(uint i, uint c) { return CP_LOAD(in0, pc.in0_offset, pc.in0_stride, CP_IN0_F64, i, c); }
float cp_load_in1(uint i, uint c) { return CP_LOAD(in1, pc.in1_offset, pc.in1_stride, CP_IN1_F64, i, c); }
#ifndef CP_KERNEL_OWN_OUTPUTS
void cp_store_out0(uint i, uint c, float v) { CP_STORE(out0, pc.out0_offset, pc.out0_stride, CP_OUT0_F64, i, c, v) }
void cp_store_out1(uint i, uint c, float v)
{
    if (CP_HAS_OUT1) {
        CP_STORE(out1, pc.out1_offset, pc.out1_stride, CP_OUT1_F64, i, c, v)
    }
}

void cp_store_status(uint i, uint s)
{
    if (CP_HAS_STATUS)
        status_out.b[pc.status_offset + i * pc.status_stride] = uint8_t(s);
}

#endif

// Per-status totals: each invocation counts the points of its batch that are not OK in
// private counters (branch-free, constant indices, so they stay in registers), then adds
// the non-zero ones to shared memory, and the workgroup's totals go to the global counters
// once (OK = count - the rest, on the host). An atomic per point that is not OK cost 30% of
// the projection kernel on lavapipe, which loops over its lanes for every atomic a lane
// of the SIMD group needs.
shared uint cp_group_counts[CP_STATUS_SLOTS];
uint cp_own_counts[CP_STATUS_SLOTS];

void cp_counts_begin()
{
    for (uint s = 0u; s < CP_STATUS_SLOTS; s++)
        cp_own_counts[s] = 0u;
    if (gl_LocalInvocationIndex == 0u)
        for (uint s = 0u; s < CP_STATUS_SLOTS; s++)
            cp_group_counts[s] = 0u;
    barrier();
}

void cp_count(uint status)
{
    for (uint s = 1u; s < CP_STATUS_SLOTS; s++)
        cp_own_counts[s] += status == s ? 1u : 0u;
}

void cp_counts_end()
{
    for (uint s = 1u; s < CP_STATUS_SLOTS; s++)
        if (cp_own_counts[s] != 0u)
            atomicAdd(cp_group_counts[s], cp_own_counts[s]);
    barrier();
    if (gl_LocalInvocationIndex == 0u)
        for (uint s = 1u; s < CP_STATUS_SLOTS; s++)
            if (cp_group_counts[s] != 0u)
                atomicAdd(counts.n[s], cp_group_counts[s]);
}
