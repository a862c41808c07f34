/*
 * camproj_remap.h - the remap formulas of camproj/remap.h, written once for the CPU backend
 * (src/cpu/cpu_remap.c) and the remap kernels (shaders/remap_body.glsl), in the common
 * subset of C and GLSL that camproj_model.h describes (include that first).
 *
 * Remap computes in float on both backends (exact float weights, never quantised to
 * OpenCV's 1/32 pixel), so these are written with `float` itself rather than cp_real:
 * the same type, the same formula and, but for the order of a sum, the same rounding.
 * What stays per backend is memory access: how taps are read (a bound tile, an image, the
 * caller's rows) and the CPU's SIMD loops, which the remap tests pin to these.
 */
#ifndef CAMPROJ_REMAP_MATH_H
#define CAMPROJ_REMAP_MATH_H

/* How far outside the image (in pixels) a position is clamped to. That far out, every tap
 * of every interpolation is outside (CONSTANT, TRANSPARENT) or clamped to the same edge
 * (REPLICATE), so clamping never changes a result, and it keeps the conversion of a
 * position to an integer defined. */
#define CP_REMAP_MARGIN 16.0f

/* clang-format off */
/* Keys' cubic weights of the taps at -1, 0, 1, 2 from floor(x). */
CP_STRUCT_BEGIN(cp_cubic4)
    float w0;
    float w1;
    float w2;
    float w3;
CP_STRUCT_END(cp_cubic4)
/* clang-format on */

/* Keys' cubic with a = -0.75, as OpenCV's interpolateCubic, at the fraction t in [0, 1);
 * the last weight closes the sum to 1 exactly. */
CP_FN cp_cubic4 cp_cubic_weights(float t)
{
    float a = -0.75f;
    float t1 = t + 1.0f;
    float s = 1.0f - t;
    cp_cubic4 w;
    w.w0 = ((a * t1 - 5.0f * a) * t1 + 8.0f * a) * t1 - 4.0f * a;
    w.w1 = ((a + 2.0f) * t - (a + 3.0f)) * t * t + 1.0f;
    w.w2 = ((a + 2.0f) * s - (a + 3.0f)) * s * s + 1.0f;
    w.w3 = 1.0f - w.w0 - w.w1 - w.w2;
    return w;
}

/* Bicubic sums run at half scale: Keys' weights overshoot (a row's partial sums reach
 * 1.09 times its largest tap, and the columns' as much again), so the sums of a float
 * image near FLT_MAX would overflow on the way to a result that fits. Both backends halve the horizontal
 * weights (exact: a power of two) and double the sum once at the end. */
#define CP_BICUBIC_SUM_SCALE 0.5f

/* The border rule for map entries (remap.h): a NaN coordinate means no source (the
 * border value, or the destination left alone under TRANSPARENT); any other value,
 * infinities included, is a position, only clamped to CP_REMAP_MARGIN outside the image
 * of `size` pixels. So an infinite coordinate is far outside: REPLICATE takes the edge
 * pixel, CONSTANT the border value. A NaN passes through (every comparison is false). */
CP_FN float cp_remap_clamp(float x, float size)
{
    float hi = size + CP_REMAP_MARGIN;
    return x < -CP_REMAP_MARGIN ? -CP_REMAP_MARGIN : (x > hi ? hi : x);
}

/* a + t (b - a): bilinear interpolation along one axis. */
CP_FN float cp_remap_lerp(float a, float b, float t)
{
    return a + t * (b - a);
}

/* An integer pixel's value saturated to [0, top] and offset by one half, so that the
 * conversion to the integer type, which truncates, rounds half up. */
CP_FN float cp_remap_round_saturate(float v, float top)
{
    return (v < 0.0f ? 0.0f : (v > top ? top : v)) + 0.5f;
}

#endif
