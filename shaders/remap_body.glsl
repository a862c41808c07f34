// Remap (camproj/remap.h), included by remap.comp (the source tile in a storage buffer)
// and remap_image.comp (in a sampled image, CP_REMAP_FROM_IMAGE). An invocation makes one
// 8-bit pixel (stored byte by byte through 8-bit storage: groups of four 8-bit pixels
// storing whole words measured 1.4x slower on lavapipe), a pair of 16-bit pixels of 1 or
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

vec4 border_value()
{
    return vec4(pc.border0, pc.border1, pc.border2, pc.border3);
}

// Every channel of a tap is fetched at once (one texel fetch, or the tile's words read
// once), and the interpolation runs on vec4s: channels past CP_CN are zero and fold away.
#ifdef CP_REMAP_FROM_IMAGE
// The image pixel (x, y), which the host guarantees lies in the tile.
vec4 fetch_inside(int x, int y)
{
    ivec2 t = ivec2(clamp(x - int(pc.tile_x0), 0, int(pc.tile_width) - 1),
                    clamp(y - int(pc.tile_y0), 0, int(pc.tile_height) - 1));
    uvec4 v = texelFetch(src_image, t, 0);
    vec4 p = CP_PIXEL == CP_PIXEL_F32 ? uintBitsToFloat(v) : vec4(v);
    return vec4(p.x, CP_CN > 1u ? p.y : 0.0, CP_CN > 1u ? p.z : 0.0, CP_CN > 3u ? p.w : 0.0);
}
#else
// The scalar at a byte offset of the tile (16- and 32-bit pixels).
float load_scalar(uint byte_offset)
{
    uint word = src.w[byte_offset >> 2];
    if (CP_PIXEL == CP_PIXEL_U16)
        return float((word >> (8u * (byte_offset & 2u))) & 0xffffu);
    return uintBitsToFloat(word);
}

// The image pixel (x, y), which the host guarantees lies in the tile; the clamp only keeps
// a read inside the binding if that guarantee were ever broken.
vec4 fetch_inside(int x, int y)
{
    uint tx = uint(clamp(x - int(pc.tile_x0), 0, int(pc.tile_width) - 1));
    uint ty = uint(clamp(y - int(pc.tile_y0), 0, int(pc.tile_height) - 1));
    uint at = ty * pc.tile_pitch + tx * PIXEL_BYTES;
    if (CP_PIXEL == CP_PIXEL_U8) {
        // An 8-bit pixel spans at most two words; the second is read only within the
        // binding (it is needed only where the pixel's bytes reach into it).
        uint k = at >> 2;
        uint shift = 8u * (at & 3u);
        uint bytes = src.w[k] >> shift;
        if (CP_CN > 1u) {
            uint next = src.w[min(k + 1u, uint(src.w.length()) - 1u)];
            bytes |= shift == 0u ? 0u : next << (32u - shift);
        }
        return vec4(float(bytes & 0xffu), CP_CN > 1u ? float((bytes >> 8) & 0xffu) : 0.0,
                    CP_CN > 1u ? float((bytes >> 16) & 0xffu) : 0.0,
                    CP_CN > 3u ? float(bytes >> 24) : 0.0);
    }
    return vec4(load_scalar(at), CP_CN > 1u ? load_scalar(at + SCALAR) : 0.0,
                CP_CN > 1u ? load_scalar(at + 2u * SCALAR) : 0.0,
                CP_CN > 3u ? load_scalar(at + 3u * SCALAR) : 0.0);
}
#endif

// A tap with the border rule; `outside` is set when it lies outside the image and the rule
// is not REPLICATE. Branch-free (the clamped tap is always read, then selected): lavapipe
// runs both sides of a branch its lanes disagree on, so selects are cheaper than ifs.
vec4 fetch(int x, int y, inout bool outside)
{
    int xc = clamp(x, 0, int(pc.src_width) - 1);
    int yc = clamp(y, 0, int(pc.src_height) - 1);
    vec4 t = fetch_inside(xc, yc);
    if (CP_BORDER == CP_BORDER_REPLICATE)
        return t;
    bool inside = x == xc && y == yc;
    outside = outside || !inside;
    return inside ? t : border_value();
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

// a + t (b - a) per channel, as cp_remap_lerp.
vec4 lerp4(vec4 a, vec4 b, float t)
{
    return a + t * (b - a);
}

// Bilinear interpolation at the taps (x0, y0) .. (x0 + 1, y0 + 1). Written out tap by
// tap: indexing vectors with loop counters makes lavapipe spill them to memory.
vec4 bilinear(int x0, int y0, float ax, float ay, inout bool outside)
{
    bool o00 = false;
    bool o01 = false;
    bool o10 = false;
    bool o11 = false;
    vec4 t00 = fetch(x0, y0, o00);
    vec4 t01 = fetch(x0 + 1, y0, o01);
    vec4 t10 = fetch(x0, y0 + 1, o10);
    vec4 t11 = fetch(x0 + 1, y0 + 1, o11);
    // Taps of zero weight are not part of the footprint (remap.h).
    bool ox = ax != 0.0;
    bool oy = ay != 0.0;
    outside = outside || o00 || (o01 && ox) || (o10 && oy) || (o11 && ox && oy);
    return lerp4(lerp4(t00, t01, ax), lerp4(t10, t11, ax), ay);
}

vec4 cubic_row(int x0, int y, vec4 wx, inout bool outside, bool row_weighted)
{
    bool o0 = false;
    bool o1 = false;
    bool o2 = false;
    bool o3 = false;
    vec4 t0 = fetch(x0 - 1, y, o0);
    vec4 t1 = fetch(x0, y, o1);
    vec4 t2 = fetch(x0 + 1, y, o2);
    vec4 t3 = fetch(x0 + 2, y, o3);
    bool any = (o0 && wx.x != 0.0) || (o1 && wx.y != 0.0) || (o2 && wx.z != 0.0) ||
               (o3 && wx.w != 0.0);
    outside = outside || (row_weighted && any);
    return wx.x * t0 + wx.y * t1 + wx.z * t2 + wx.w * t3;
}

vec4 bicubic(int x0, int y0, vec4 wx, vec4 wy, inout bool outside)
{
    vec4 r0 = cubic_row(x0, y0 - 1, wx, outside, wy.x != 0.0);
    vec4 r1 = cubic_row(x0, y0, wx, outside, wy.y != 0.0);
    vec4 r2 = cubic_row(x0, y0 + 1, wx, outside, wy.z != 0.0);
    vec4 r3 = cubic_row(x0, y0 + 2, wx, outside, wy.w != 0.0);
    return wy.x * r0 + wy.y * r1 + wy.z * r2 + wy.w * r3;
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
    if (CP_INTERP == CP_INTERPOLATION_NEAREST) {
        value = fetch(int(roundEven(p.x)), int(roundEven(p.y)), outside);
    } else {
        float fx = floor(p.x);
        float fy = floor(p.y);
        int x0 = int(fx);
        int y0 = int(fy);
        if (CP_INTERP == CP_INTERPOLATION_BILINEAR) {
            value = bilinear(x0, y0, p.x - fx, p.y - fy, outside);
        } else {
            vec4 wx = cubic_weights(p.x - fx) * CP_BICUBIC_SUM_SCALE;
            value = bicubic(x0, y0, wx, cubic_weights(p.y - fy), outside) / CP_BICUBIC_SUM_SCALE;
        }
    }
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
