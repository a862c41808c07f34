// Remap (camproj/remap.h), included by remap.comp (the source tile in a storage buffer)
// and remap_image.comp (in a sampled image, CP_REMAP_FROM_IMAGE). An invocation makes one
// 8-bit pixel (stored byte by byte through 8-bit storage), a pair of 16-bit pixels of 1 or
// 3 channels, or one other pixel, so that it stores whole words and no two invocations
// share one. The x workgroup axis runs along a row, the y axis over rows.
//
// Source positions come from a map (interleaved or planar) or, fused, from cp_map_source
// of the Params camera. Taps use whole-image coordinates for the border rule, then read
// the bound tile (the host binds a tile that contains every tap inside the image). The
// border rules are selects, not branches: lavapipe runs both sides of a divergent branch.
#include "camproj_model.h"
#include "camproj_gpu.h"
#include "camproj_remap.h"

#define CP_PUSH_CONSTANTS cp_remap_dispatch
#include "kernel_common.glsl"

layout(constant_id = CP_SPEC_PIXEL_TYPE) const uint CP_PIXEL = CP_PIXEL_U8;
layout(constant_id = CP_SPEC_CHANNELS) const uint CP_CN = 1u;
layout(constant_id = CP_SPEC_INTERPOLATION) const uint CP_INTERP = CP_INTERPOLATION_BILINEAR;
layout(constant_id = CP_SPEC_BORDER) const uint CP_BORDER = CP_BORDER_CONSTANT;
layout(constant_id = CP_SPEC_MAP_FORM) const uint CP_MAP = 0u;

#ifdef CP_REMAP_FROM_IMAGE
// The tile as a sampled image of 32-bit unsigned texels (R8/R16/R32_UINT, or RGBA for 3
// and 4 channels); read with texelFetch only, so the sampler never filters.
layout(set = 0, binding = CP_BINDING_IN0) uniform usampler2D src_image;
#else
layout(std430, set = 0, binding = CP_BINDING_IN0) readonly buffer Src { uint w[]; } src;
#endif
layout(std430, set = 0, binding = CP_BINDING_IN1) readonly buffer MapX { uint w[]; } map_x;
layout(std430, set = 0, binding = CP_BINDING_OUT0) buffer Dst { uint w[]; } dst;
// The same binding as bytes: 8-bit pixels are stored one byte at a time.
layout(std430, set = 0, binding = CP_BINDING_OUT0) buffer DstBytes { uint8_t b[]; } dst_bytes;
layout(std430, set = 0, binding = CP_BINDING_OUT1) readonly buffer MapY { uint w[]; } map_y;

const uint SCALAR = CP_PIXEL == CP_PIXEL_U8 ? 1u : (CP_PIXEL == CP_PIXEL_U16 ? 2u : 4u);
const uint PIXEL_BYTES = SCALAR * CP_CN;
// 8-bit pixels: one per invocation, byte stores; 16-bit ones in pairs that fill words.
const uint GROUP = (CP_PIXEL == CP_PIXEL_U16 && CP_CN != 4u) ? 2u : 1u;
const uint GROUP_WORDS = GROUP * PIXEL_BYTES / 4u;

float border_value(uint c)
{
    return c == 0u ? pc.border0 : (c == 1u ? pc.border1 : (c == 2u ? pc.border2 : pc.border3));
}

#ifdef CP_REMAP_FROM_IMAGE
// Channel c of the image pixel (x, y), which the host guarantees lies in the tile.
float fetch_inside(int x, int y, uint c)
{
    ivec2 t = ivec2(clamp(x - int(pc.tile_x0), 0, int(pc.tile_width) - 1),
                    clamp(y - int(pc.tile_y0), 0, int(pc.tile_height) - 1));
    uint v = texelFetch(src_image, t, 0)[c];
    return CP_PIXEL == CP_PIXEL_F32 ? uintBitsToFloat(v) : float(v);
}
#else
// The scalar at a byte offset of the tile.
float load_scalar(uint byte_offset)
{
    uint word = src.w[byte_offset >> 2];
    if (CP_PIXEL == CP_PIXEL_U8)
        return float((word >> (8u * (byte_offset & 3u))) & 0xffu);
    if (CP_PIXEL == CP_PIXEL_U16)
        return float((word >> (8u * (byte_offset & 2u))) & 0xffffu);
    return uintBitsToFloat(word);
}

// Channel c of the image pixel (x, y), which the host guarantees lies in the tile; the
// clamp only keeps a read inside the binding if that guarantee were ever broken.
float fetch_inside(int x, int y, uint c)
{
    uint tx = uint(clamp(x - int(pc.tile_x0), 0, int(pc.tile_width) - 1));
    uint ty = uint(clamp(y - int(pc.tile_y0), 0, int(pc.tile_height) - 1));
    return load_scalar(ty * pc.tile_pitch + tx * PIXEL_BYTES + c * SCALAR);
}
#endif

// A tap with the border rule; `outside` is set when it lies outside the image and the rule
// is not REPLICATE. Branch-free (the clamped tap is always read, then selected): lavapipe
// runs both sides of a branch its lanes disagree on, so selects are cheaper than ifs.
float fetch(int x, int y, uint c, inout bool outside)
{
    int xc = clamp(x, 0, int(pc.src_width) - 1);
    int yc = clamp(y, 0, int(pc.src_height) - 1);
    float t = fetch_inside(xc, yc, c);
    if (CP_BORDER == CP_BORDER_REPLICATE)
        return t;
    bool inside = x == xc && y == yc;
    outside = outside || !inside;
    return inside ? t : border_value(c);
}

vec4 cubic_weights(float t)
{
    cp_cubic4 w = cp_cubic_weights(t);
    return vec4(w.w0, w.w1, w.w2, w.w3);
}

// The source position of destination pixel (col, row) of this dispatch; NaN for none.
vec2 source_position(uint col, uint row)
{
    if (CP_MAP == CP_MAP_FUSED) {
        cp_projection p = cp_map_source(cp_load_camera(), params.rectify,
                                        float(pc.dst_col0 + col), float(pc.dst_row0 + row));
        if (p.status != CP_STATUS_OK)
            return vec2(cp_nan(), cp_nan());
        return vec2(p.u, p.v);
    }
    uint i = row * pc.map_pitch + col * (CP_MAP == CP_MAP_INTERLEAVED ? 2u : 1u);
    if (CP_MAP == CP_MAP_INTERLEAVED)
        return vec2(uintBitsToFloat(map_x.w[i]), uintBitsToFloat(map_x.w[i + 1u]));
    return vec2(uintBitsToFloat(map_x.w[i]), uintBitsToFloat(map_y.w[i]));
}

// Channel c by bilinear interpolation at the taps (x0, y0) .. (x0 + 1, y0 + 1). Written
// out tap by tap: indexing vectors with loop counters makes lavapipe spill them to memory.
float bilinear(int x0, int y0, float ax, float ay, uint c, inout bool outside)
{
    bool o00 = false;
    bool o01 = false;
    bool o10 = false;
    bool o11 = false;
    float t00 = fetch(x0, y0, c, o00);
    float t01 = fetch(x0 + 1, y0, c, o01);
    float t10 = fetch(x0, y0 + 1, c, o10);
    float t11 = fetch(x0 + 1, y0 + 1, c, o11);
    // Taps of zero weight are not part of the footprint (remap.h).
    bool ox = ax != 0.0;
    bool oy = ay != 0.0;
    outside = outside || o00 || (o01 && ox) || (o10 && oy) || (o11 && ox && oy);
    float top = cp_remap_lerp(t00, t01, ax);
    float bottom = cp_remap_lerp(t10, t11, ax);
    return cp_remap_lerp(top, bottom, ay);
}

float cubic_row(int x0, int y, vec4 wx, uint c, inout bool outside, bool row_weighted)
{
    bool o0 = false;
    bool o1 = false;
    bool o2 = false;
    bool o3 = false;
    float t0 = fetch(x0 - 1, y, c, o0);
    float t1 = fetch(x0, y, c, o1);
    float t2 = fetch(x0 + 1, y, c, o2);
    float t3 = fetch(x0 + 2, y, c, o3);
    bool any = (o0 && wx.x != 0.0) || (o1 && wx.y != 0.0) || (o2 && wx.z != 0.0) ||
               (o3 && wx.w != 0.0);
    outside = outside || (row_weighted && any);
    return wx.x * t0 + wx.y * t1 + wx.z * t2 + wx.w * t3;
}

float bicubic(int x0, int y0, vec4 wx, vec4 wy, uint c, inout bool outside)
{
    float r0 = cubic_row(x0, y0 - 1, wx, c, outside, wy.x != 0.0);
    float r1 = cubic_row(x0, y0, wx, c, outside, wy.y != 0.0);
    float r2 = cubic_row(x0, y0 + 1, wx, c, outside, wy.z != 0.0);
    float r3 = cubic_row(x0, y0 + 2, wx, c, outside, wy.w != 0.0);
    return wy.x * r0 + wy.y * r1 + wy.z * r2 + wy.w * r3;
}

// Channel c of the interpolated pixel at p (clamped, cp_remap_clamp).
float channel(vec2 p, uint c, inout bool outside)
{
    if (CP_INTERP == CP_INTERPOLATION_NEAREST)
        return fetch(int(roundEven(p.x)), int(roundEven(p.y)), c, outside);
    float fx = floor(p.x);
    float fy = floor(p.y);
    int x0 = int(fx);
    int y0 = int(fy);
    if (CP_INTERP == CP_INTERPOLATION_BILINEAR)
        return bilinear(x0, y0, p.x - fx, p.y - fy, c, outside);
    vec4 wx = cubic_weights(p.x - fx) * CP_BICUBIC_SUM_SCALE;
    return bicubic(x0, y0, wx, cubic_weights(p.y - fy), c, outside) / CP_BICUBIC_SUM_SCALE;
}

// The interpolated pixel; false when TRANSPARENT leaves it unchanged.
bool interpolate(vec2 p, out vec4 value)
{
    // NaN: no source. Anything else, infinities too, is a position (cp_remap_clamp).
    if (cp_isnan(p.x) || cp_isnan(p.y)) {
        value = vec4(pc.border0, pc.border1, pc.border2, pc.border3);
        return CP_BORDER != CP_BORDER_TRANSPARENT;
    }
    p.x = cp_remap_clamp(p.x, float(pc.src_width));
    p.y = cp_remap_clamp(p.y, float(pc.src_height));
    bool outside = false;
    value = vec4(0.0);
    value.x = channel(p, 0u, outside);
    if (CP_CN > 1u) {
        value.y = channel(p, 1u, outside);
        value.z = channel(p, 2u, outside);
    }
    if (CP_CN > 3u)
        value.w = channel(p, 3u, outside);
    return !(outside && CP_BORDER == CP_BORDER_TRANSPARENT);
}

// Scalar `v` of channel c into byte `b` of the group's words, rounded and saturated.
void put(inout uint words[4], uint b, float v)
{
    if (CP_PIXEL == CP_PIXEL_F32) {
        words[b >> 2] = floatBitsToUint(v);
        return;
    }
    float top = CP_PIXEL == CP_PIXEL_U8 ? 255.0 : 65535.0;
    uint q = uint(cp_remap_round_saturate(v, top));
    uint mask = CP_PIXEL == CP_PIXEL_U8 ? 0xffu : 0xffffu;
    uint shift = 8u * (b & 3u);
    words[b >> 2] = (words[b >> 2] & ~(mask << shift)) | (q << shift);
}

void main()
{
    uint g = gl_GlobalInvocationID.x;
    uint row = gl_WorkGroupID.y;
    uint first = g * GROUP;
    if (first >= pc.dst_width)
        return;
    if (CP_PIXEL == CP_PIXEL_U8) {
        vec4 value;
        if (!interpolate(source_position(first, row), value))
            return;
        uint base_byte = row * pc.dst_pitch * 4u + first * CP_CN;
        dst_bytes.b[base_byte] = uint8_t(uint(cp_remap_round_saturate(value.x, 255.0)));
        if (CP_CN > 1u) {
            dst_bytes.b[base_byte + 1u] = uint8_t(uint(cp_remap_round_saturate(value.y, 255.0)));
            dst_bytes.b[base_byte + 2u] = uint8_t(uint(cp_remap_round_saturate(value.z, 255.0)));
        }
        if (CP_CN > 3u)
            dst_bytes.b[base_byte + 3u] = uint8_t(uint(cp_remap_round_saturate(value.w, 255.0)));
        return;
    }
    uint base = row * pc.dst_pitch + g * GROUP_WORDS;
    uint words[4] = uint[4](0u, 0u, 0u, 0u);
    if (CP_BORDER == CP_BORDER_TRANSPARENT)
        for (uint k = 0u; k < GROUP_WORDS; k++)
            words[k] = dst.w[base + k];
    for (uint k = 0u; k < GROUP; k++) {
        uint col = first + k;
        if (col >= pc.dst_width)
            break;
        vec4 value;
        if (!interpolate(source_position(col, row), value))
            continue;
        for (uint c = 0u; c < CP_CN; c++)
            put(words, (k * CP_CN + c) * SCALAR, value[c]);
    }
    for (uint k = 0u; k < GROUP_WORDS; k++)
        dst.w[base + k] = words[k];
}
