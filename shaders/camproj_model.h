/*
 * camproj_model.h - the camera, lens and undistortion formulas of camproj, written once.
 *
 * This header is valid C11 and valid GLSL 4.50 at the same time. The CPU reference path
 * includes it with cp_real = double (src/core/model.h); the Vulkan compute shaders include
 * it with cp_real = float (GL_GOOGLE_include_directive). A difference between the two
 * backends can therefore only come from precision, never from two versions of a formula.
 *
 * The common subset used here: scalar code, structs passed and returned by value, arrays
 * only as struct members indexed by constants or loop counters, no pointers, no recursion,
 * no out-parameters, no implicit int/float mixing, no `const` locals. The few spellings
 * that differ between the languages are macros in the prelude below.
 *
 * Everything here works on a prepared camera (cp_camera): the public camproj_camera after
 * validation, with its rotation flattened, its tilt matrices and its valid lens domain
 * precomputed on the host (src/core/prepare.c, src/core/lens_domain.c).
 */
#ifndef CAMPROJ_MODEL_H
#define CAMPROJ_MODEL_H

/* ------------------------------------------------------------------ language prelude */
/* The prelude and the struct declarations keep their layout: clang-format would unindent
 * struct members hidden behind CP_STRUCT_BEGIN. */
/* clang-format off */
#if defined(__STDC_VERSION__) || defined(__cplusplus)
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
typedef double cp_real;
typedef uint32_t cp_uint;
/* always_inline: the camera struct is passed by value; once inlined, the compiler keeps
 * its fields in registers instead of copying ~500 bytes per point. */
#define CP_FN static inline __attribute__((always_inline, unused))
#define CP_STRUCT_BEGIN(name) typedef struct name {
#define CP_STRUCT_END(name) } name;
#define cp_isfinite(x) (isfinite(x) != 0)
#define cp_isnan(x) (isnan(x) != 0)
#define cp_nan() ((cp_real)NAN)
#define cp_abs(x) fabs(x)
#define cp_max(a, b) fmax(a, b)
#define cp_atan(x) atan(x)
#define cp_tan(x) tan(x)
#define cp_sin(x) sin(x)
#define cp_cos(x) cos(x)
/* A plain multiply-add in C: double precision needs no help, and a libm fma() is a slow
 * software routine on x86-64 without FMA instructions (the baseline the CPU path is
 * built for). This is the one place where the two languages round differently on
 * purpose (docs/architecture.md, "Where CPU and GPU differ"). */
#define cp_fma(a, b, c) ((a) * (b) + (c))
#define CP_REAL_EPSILON 2.220446049250313e-16 /* DBL_EPSILON */
#else
#define cp_real float
#define cp_uint uint
#define CP_FN
#define CP_STRUCT_BEGIN(name) struct name {
#define CP_STRUCT_END(name) };
/* Bit tests rather than isnan/isinf: GPU compilers may assume floats are finite unless
 * told otherwise, and these checks run on raw inputs before any arithmetic. */
#define cp_isfinite(x) ((floatBitsToUint(x) & 0x7f800000u) != 0x7f800000u)
#define cp_isnan(x) ((floatBitsToUint(x) & 0x7fffffffu) > 0x7f800000u)
#define cp_nan() uintBitsToFloat(0x7fc00000u)
#define cp_abs(x) abs(x)
#define cp_max(a, b) max(a, b)
#define CP_REAL_EPSILON 1.1920929e-7 /* FLT_EPSILON */
/* One rounding instead of two where float matters most (pixel coordinates near 4000 have
 * an ulp of 2.4e-4 px); in C, double precision needs no help. */
#define cp_fma(a, b, c) fma(a, b, c)
#endif
/* clang-format on */

#if !(defined(__STDC_VERSION__) || defined(__cplusplus))
/* Vulkan only promises atan to 4096 ulp and tan through sin/cos with an absolute error of
 * 2^-11, far too coarse for fisheye lenses; these give a few ulp on every device. They are
 * the float argument reductions and minimax polynomials of Cephes' atanf and tanf. */
float cp_atan(float x)
{
    float a = abs(x);
    float base = 0.0;
    if (a > 2.414213562373095) { /* tan(3 pi / 8) */
        base = 1.5707963267948966;
        a = -1.0 / a;
    } else if (a > 0.4142135623730950) { /* tan(pi / 8) */
        base = 0.7853981633974483;
        a = (a - 1.0) / (a + 1.0);
    }
    float z = a * a;
    float r = base + ((((8.05374449538e-2 * z - 1.38776856032e-1) * z + 1.99777106478e-1) * z -
                       3.33329491539e-1) *
                          z * a +
                      a);
    return x < 0.0 ? -r : r;
}

/* tan on [0, pi/2), the only range the model needs (angles from the optical axis). */
float cp_tan(float x)
{
    bool reflect = x > 0.7853981633974483;
    /* pi/2 - x in two parts (Cody-Waite) so that the reflection keeps its accuracy. */
    float a = reflect ? (1.5707963267948966 - x) + (-4.37113900018624283e-8) : x;
    float z = a * a;
    float t = (((((9.38540185543e-3 * z + 3.11992232697e-3) * z + 2.44301354525e-2) * z +
                 5.34112807005e-2) *
                    z +
                1.33387994085e-1) *
                   z +
               3.33331568548e-1) *
                  z * a +
              a;
    return reflect ? 1.0 / t : t;
}

/* (sin x, cos x) to a few ulp for |x| up to a few thousand (Vulkan promises sin and cos
 * only to 2^-11 absolute): x reduced by multiples of pi/2 in three parts (Cody-Waite), then
 * Cephes' sinf and cosf polynomials on [-pi/4, pi/4]. */
vec2 cp_sin_cos(float x)
{
    float j = round(x * 0.63661977236758134);
    float r = ((x - j * 1.5703125) - j * 4.837512969970703125e-4) - j * 7.54978995489188216e-8;
    float z = r * r;
    float sr = ((-1.9515295891e-4 * z + 8.3321608736e-3) * z - 1.6666654611e-1) * z * r + r;
    float cr = ((2.443315711809948e-5 * z - 1.388731625493765e-3) * z + 4.166664568298827e-2) * z * z -
               0.5 * z + 1.0;
    int q = int(j) & 3;
    if (q == 0)
        return vec2(sr, cr);
    if (q == 1)
        return vec2(cr, -sr);
    if (q == 2)
        return vec2(-sr, -cr);
    return vec2(-cr, sr);
}

float cp_sin(float x)
{
    return cp_sin_cos(x).x;
}

float cp_cos(float x)
{
    return cp_sin_cos(x).y;
}
#endif
/* clang-format off */

/* ------------------------------------------------------------------ identifiers */
/* Per-point status: the values of camproj_point_status (static-asserted in C). */
#define CP_STATUS_OK 0u
#define CP_STATUS_BEHIND 1u
#define CP_STATUS_NONFINITE 2u
#define CP_STATUS_OUT_OF_DOMAIN 3u
#define CP_STATUS_NOT_CONVERGED 4u
#define CP_STATUS_OUTSIDE_IMAGE 5u

/* Camera models and lenses: the values of camproj_camera_model / camproj_distortion_model. */
#define CP_MODEL_PERSPECTIVE 0u
#define CP_MODEL_WEAK_PERSPECTIVE 1u
#define CP_MODEL_AFFINE 2u
#define CP_LENS_NONE 0u
#define CP_LENS_BROWN_CONRADY 1u
#define CP_LENS_KANNALA_BRANDT 2u
/* Lenses that map a ray rather than a normalised point (they see 180 degrees and more). */
#define CP_LENS_UNIFIED 3u
#define CP_LENS_EXTENDED_UNIFIED 4u
#define CP_LENS_DOUBLE_SPHERE 5u
#define CP_LENS_FOV 6u
#define CP_LENS_MEI 7u
#define CP_LENS_FISHEYE624 8u
#define CP_LENS_THIN_PRISM_FISHEYE 9u

/* Projections of a map's new image (camproj_view_projection). */
#define CP_VIEW_PINHOLE 0u
#define CP_VIEW_CYLINDRICAL 1u
#define CP_VIEW_EQUIRECTANGULAR 2u
#define CP_VIEW_STEREOGRAPHIC 3u

#define CP_FLAG_TILT 1u
#define CP_FLAG_IMAGE_BOUNDS 2u
/* Brown-Conrady with k4..k6: without them the denominator is exactly 1, so the division
 * is skipped (the same bits, one division less per point). */
#define CP_FLAG_RATIONAL 4u

/* Step halvings allowed per Newton step before the solver gives up on a point. */
#define CP_MAX_BACKTRACK 40u
/* Residual of a candidate whose image is undefined (behind a tilted sensor): larger than
 * any real residual, finite in float, so that comparisons stay meaningful on every GPU. */
#define CP_RESIDUAL_UNDEFINED 1e30

/* ------------------------------------------------------------------ types */
CP_STRUCT_BEGIN(cp_vec2)
    cp_real x;
    cp_real y;
CP_STRUCT_END(cp_vec2)

CP_STRUCT_BEGIN(cp_vec3)
    cp_real x;
    cp_real y;
    cp_real z;
CP_STRUCT_END(cp_vec3)

/* A camera ready for per-point work. The fields are listed once, as an X-macro, so that
 * the Vulkan backend's float mirror of this struct (src/vk/vk_layout.h) is generated from
 * the same list: U() a cp_uint, R() a cp_real, A() an array of cp_real. */
#define CP_CAMERA_FIELDS(U, R, A)                                                          \
    U(model)          /* CP_MODEL_* */                                                      \
    U(lens)           /* CP_LENS_* */                                                       \
    U(flags)          /* CP_FLAG_* */                                                       \
    R(plane_sign)     /* +1 image plane in front, -1 inverted (physical) pinhole */         \
    A(rot, 9)         /* world -> camera rotation R*, row-major */                          \
    A(trans, 3)       /* world -> camera translation T* */                                  \
    R(fx)             /* intrinsics, pixels */                                              \
    R(fy)                                                                                   \
    R(skew)                                                                                 \
    R(cx)                                                                                   \
    R(cy)                                                                                   \
    R(z_ref)          /* weak perspective reference depth */                                \
    A(affine, 8)      /* affine camera: rows u and v of [A | a] acting on X_c */            \
    A(k, 12)          /* Brown-Conrady k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4 (OpenCV 0..11); \
                         Kannala-Brandt k1 k2 k3 k4 in 0..3; the ray lenses as            \
                         cp_lens_coefficients lays them out (core/distortion.c) */        \
    R(xi)             /* Mei: the unit sphere's offset */                                   \
    A(tilt, 9)        /* tilted-sensor homography, row-major (OpenCV's matTilt) */          \
    A(tilt_inv, 9)    /* its inverse */                                                     \
    R(domain_r2)      /* undistorted normalised radius^2 must be below this */             \
    R(domain_rd)      /* distorted radius reached at the domain's edge */                   \
    R(domain_theta)   /* Kannala-Brandt and ray lenses: largest valid angle from the axis */\
    R(domain_cos)     /* ray lenses: cos(domain_theta); a ray is valid if z > this |ray| */ \
    R(width)          /* image size when CP_FLAG_IMAGE_BOUNDS is set */                     \
    R(height)

/* Optional stage after undistortion (cv::undistortPoints' R and P), and the new image of
 * a map (its intrinsics, and its projection: CP_VIEW_*). */
#define CP_RECTIFY_FIELDS(U, R, A)                                                         \
    U(has_rotation)                                                                         \
    U(to_pixels)                                                                            \
    U(view)                                                                                 \
    A(rot, 9)                                                                               \
    R(fx)                                                                                   \
    R(fy)                                                                                   \
    R(skew)                                                                                 \
    R(cx)                                                                                   \
    R(cy)

#define CP_DECLARE_UINT(name) cp_uint name;
#define CP_DECLARE_REAL(name) cp_real name;
#define CP_DECLARE_ARRAY(name, n) cp_real name[n];

CP_STRUCT_BEGIN(cp_camera)
    CP_CAMERA_FIELDS(CP_DECLARE_UINT, CP_DECLARE_REAL, CP_DECLARE_ARRAY)
CP_STRUCT_END(cp_camera)

/* Scales a residual in distorted normalised units to the caller's units: pixels through
 * the upper triangle of K, or the identity for normalised input. */
CP_STRUCT_BEGIN(cp_metric)
    cp_real m00;
    cp_real m01;
    cp_real m11;
CP_STRUCT_END(cp_metric)

CP_STRUCT_BEGIN(cp_rectify)
    CP_RECTIFY_FIELDS(CP_DECLARE_UINT, CP_DECLARE_REAL, CP_DECLARE_ARRAY)
CP_STRUCT_END(cp_rectify)

CP_STRUCT_BEGIN(cp_lens_out)
    cp_vec2 p;
    cp_uint status;
CP_STRUCT_END(cp_lens_out)

CP_STRUCT_BEGIN(cp_lens_jacobian)
    cp_vec2 p; /* distorted point before the tilt */
    cp_real j00;
    cp_real j01;
    cp_real j10;
    cp_real j11;
CP_STRUCT_END(cp_lens_jacobian)

CP_STRUCT_BEGIN(cp_solve_out)
    cp_vec2 p;
    cp_uint status;
    cp_uint iterations;
CP_STRUCT_END(cp_solve_out)

CP_STRUCT_BEGIN(cp_projection)
    cp_real u;
    cp_real v;
    cp_real depth;
    cp_uint status;
CP_STRUCT_END(cp_projection)

CP_STRUCT_BEGIN(cp_unprojection)
    cp_vec3 p;
    cp_uint status;
    cp_uint iterations;
CP_STRUCT_END(cp_unprojection)

/* clang-format on */

/* ------------------------------------------------------------------ small helpers */
CP_FN cp_vec2 cp_v2(cp_real x, cp_real y)
{
    cp_vec2 r;
    r.x = x;
    r.y = y;
    return r;
}

CP_FN cp_vec3 cp_v3(cp_real x, cp_real y, cp_real z)
{
    cp_vec3 r;
    r.x = x;
    r.y = y;
    r.z = z;
    return r;
}

CP_FN cp_vec2 cp_nan2(void)
{
    return cp_v2(cp_nan(), cp_nan());
}

CP_FN cp_metric cp_metric_make(cp_real m00, cp_real m01, cp_real m11)
{
    cp_metric m;
    m.m00 = m00;
    m.m01 = m01;
    m.m11 = m11;
    return m;
}

CP_FN cp_real cp_metric_norm(cp_metric m, cp_real dx, cp_real dy)
{
    cp_real a = m.m00 * dx + m.m01 * dy;
    cp_real b = m.m11 * dy;
    return sqrt(a * a + b * b);
}

/* Residuals in pixels for a camera's pixel coordinates. */
CP_FN cp_metric cp_metric_pixels(cp_camera c)
{
    return cp_metric_make(c.fx, c.skew, c.fy);
}

/* ------------------------------------------------------------------ frames and pixels */
/* a0 b0 + a1 b1 + a2 b2 + t, the kernel of every affine map below (world <-> camera, the
 * affine camera, the tilt homography, the rectification rotation). In C (double) plainly;
 * in GLSL (float) with error-free transformations (fma-based TwoProduct, Knuth's TwoSum),
 * so that the result is the correctly rounded exact value give or take an ulp. Plain
 * float would add ~3 ulp of the largest term, which strong lenses magnify at the image
 * corners. `precise` forbids the compiler to contract or reorder, which would undo it. */
#if defined(__STDC_VERSION__) || defined(__cplusplus)
CP_FN cp_real cp_affine_dot(cp_real a0, cp_real b0, cp_real a1, cp_real b1, cp_real a2, cp_real b2,
                            cp_real t)
{
    return a0 * b0 + a1 * b1 + a2 * b2 + t;
}
#else
float cp_affine_dot(float a0, float b0, float a1, float b1, float a2, float b2, float t)
{
    precise float p0 = a0 * b0;
    precise float e0 = fma(a0, b0, -p0);
    precise float p1 = a1 * b1;
    precise float e1 = fma(a1, b1, -p1);
    precise float p2 = a2 * b2;
    precise float e2 = fma(a2, b2, -p2);
    precise float s1 = p0 + p1;
    precise float z = s1 - p0;
    precise float err = (p0 - (s1 - z)) + (p1 - z);
    precise float s2 = s1 + p2;
    z = s2 - s1;
    err = err + ((s1 - (s2 - z)) + (p2 - z));
    precise float s3 = s2 + t;
    z = s3 - s2;
    err = err + ((s2 - (s3 - z)) + (t - z));
    return s3 + (err + (e0 + e1 + e2));
}
#endif

CP_FN cp_vec3 cp_world_to_camera(cp_camera c, cp_vec3 p)
{
    return cp_v3(cp_affine_dot(c.rot[0], p.x, c.rot[1], p.y, c.rot[2], p.z, c.trans[0]),
                 cp_affine_dot(c.rot[3], p.x, c.rot[4], p.y, c.rot[5], p.z, c.trans[1]),
                 cp_affine_dot(c.rot[6], p.x, c.rot[7], p.y, c.rot[8], p.z, c.trans[2]));
}

/* R*^T (q - T*): the rotation is orthonormal, so its transpose is its inverse. */
CP_FN cp_vec3 cp_camera_to_world(cp_camera c, cp_vec3 q)
{
    cp_real x = q.x - c.trans[0];
    cp_real y = q.y - c.trans[1];
    cp_real z = q.z - c.trans[2];
    return cp_v3(cp_affine_dot(c.rot[0], x, c.rot[3], y, c.rot[6], z, 0.0),
                 cp_affine_dot(c.rot[1], x, c.rot[4], y, c.rot[7], z, 0.0),
                 cp_affine_dot(c.rot[2], x, c.rot[5], y, c.rot[8], z, 0.0));
}

CP_FN cp_vec2 cp_distorted_to_pixel(cp_camera c, cp_vec2 d)
{
    return cp_v2(cp_fma(c.fx, d.x, cp_fma(c.skew, d.y, c.cx)), cp_fma(c.fy, d.y, c.cy));
}

CP_FN cp_vec2 cp_pixel_to_distorted(cp_camera c, cp_vec2 px)
{
    cp_real y = (px.y - c.cy) / c.fy;
    return cp_v2((px.x - c.cx - c.skew * y) / c.fx, y);
}

CP_FN cp_uint cp_image_status(cp_camera c, cp_real u, cp_real v)
{
    if ((c.flags & CP_FLAG_IMAGE_BOUNDS) == 0u)
        return CP_STATUS_OK;
    /* Pixel centres at integers: pixel i covers [i - 0.5, i + 0.5). */
    bool inside = u >= -0.5 && u < c.width - 0.5 && v >= -0.5 && v < c.height - 0.5;
    return inside ? CP_STATUS_OK : CP_STATUS_OUTSIDE_IMAGE;
}

/* ------------------------------------------------------------------ Brown-Conrady */
/* The radial factor's numerator 1 + k1 r^2 + k2 r^4 + k3 r^6 and denominator
 * 1 + k4 r^2 + k5 r^4 + k6 r^6 (the rational model), at r2 = r^2. */
CP_FN cp_real cp_bc_radial_numerator(cp_camera c, cp_real r2)
{
    cp_real r4 = r2 * r2;
    return 1.0 + c.k[0] * r2 + c.k[1] * r4 + c.k[4] * (r4 * r2);
}

CP_FN cp_real cp_bc_radial_denominator(cp_camera c, cp_real r2)
{
    cp_real r4 = r2 * r2;
    return 1.0 + c.k[5] * r2 + c.k[6] * r4 + c.k[7] * (r4 * r2);
}

/* The map given its radial factor at r2 = |n|^2: n scaled by it, plus the tangential and
 * thin-prism terms. Split from cp_bc_map so that a caller that knows the denominator is 1
 * (the CPU map rows) skips a division and still rounds exactly as cp_bc_map does. */
CP_FN cp_vec2 cp_bc_apply(cp_camera c, cp_vec2 n, cp_real r2, cp_real radial)
{
    cp_real x = n.x;
    cp_real y = n.y;
    cp_real r4 = r2 * r2;
    cp_real xy2 = 2.0 * x * y;
    return cp_v2(
        x * radial + c.k[2] * xy2 + c.k[3] * (r2 + 2.0 * x * x) + c.k[8] * r2 + c.k[9] * r4,
        y * radial + c.k[2] * (r2 + 2.0 * y * y) + c.k[3] * xy2 + c.k[10] * r2 + c.k[11] * r4);
}

CP_FN cp_vec2 cp_bc_map(cp_camera c, cp_vec2 n)
{
    cp_real r2 = n.x * n.x + n.y * n.y;
    cp_real radial = cp_bc_radial_numerator(c, r2);
    if ((c.flags & CP_FLAG_RATIONAL) != 0u)
        radial = radial / cp_bc_radial_denominator(c, r2);
    return cp_bc_apply(c, n, r2, radial);
}

/* The radial factor g(s) = N(s) / D(s) at s = r^2 with its derivative g'(s), in Horner
 * form, for Newton's method and for the valid domain (src/core/lens_domain.c). */
CP_STRUCT_BEGIN(cp_bc_radial)
    cp_real num;
    cp_real den;
    cp_real g;
    cp_real dg;
CP_STRUCT_END(cp_bc_radial)

CP_FN cp_bc_radial cp_bc_radial_factor(cp_camera c, cp_real s)
{
    cp_bc_radial o;
    o.num = 1.0 + s * (c.k[0] + s * (c.k[1] + s * c.k[4]));
    o.den = 1.0 + s * (c.k[5] + s * (c.k[6] + s * c.k[7]));
    cp_real dnum = c.k[0] + s * (2.0 * c.k[1] + s * 3.0 * c.k[4]);
    cp_real dden = c.k[5] + s * (2.0 * c.k[6] + s * 3.0 * c.k[7]);
    o.g = o.num / o.den;
    o.dg = (dnum * o.den - o.num * dden) / (o.den * o.den);
    return o;
}

/* The map with its Jacobian, for Newton's method. With s = r^2 and g = N(s) / D(s),
 * d(x g)/dx = g + 2 x^2 g'(s), and so on. */
CP_FN cp_lens_jacobian cp_bc_map_jacobian(cp_camera c, cp_vec2 n)
{
    cp_real x = n.x;
    cp_real y = n.y;
    cp_real s = x * x + y * y;
    cp_bc_radial rad = cp_bc_radial_factor(c, s);
    cp_real g = rad.g;
    cp_real gs = rad.dg;
    cp_real p1 = c.k[2];
    cp_real p2 = c.k[3];
    cp_real prism_x = c.k[8] + 2.0 * c.k[9] * s;
    cp_real prism_y = c.k[10] + 2.0 * c.k[11] * s;
    cp_lens_jacobian o;
    o.p = cp_v2(x * g + 2.0 * p1 * x * y + p2 * (s + 2.0 * x * x) + c.k[8] * s + c.k[9] * s * s,
                y * g + p1 * (s + 2.0 * y * y) + 2.0 * p2 * x * y + c.k[10] * s + c.k[11] * s * s);
    o.j00 = g + 2.0 * x * x * gs + 2.0 * p1 * y + 6.0 * p2 * x + 2.0 * x * prism_x;
    o.j01 = 2.0 * x * y * gs + 2.0 * p1 * x + 2.0 * p2 * y + 2.0 * y * prism_x;
    o.j10 = 2.0 * x * y * gs + 2.0 * p1 * x + 2.0 * p2 * y + 2.0 * x * prism_y;
    o.j11 = g + 2.0 * y * y * gs + 6.0 * p1 * y + 2.0 * p2 * x + 2.0 * y * prism_y;
    return o;
}

/* Tilted sensor: the homography of OpenCV's computeTiltProjectionMatrix (or its inverse),
 * before the division by w. */
CP_FN cp_vec3 cp_tilt_homogeneous(cp_camera c, cp_vec2 d, bool backward)
{
    if (backward)
        return cp_v3(
            cp_affine_dot(c.tilt_inv[0], d.x, c.tilt_inv[1], d.y, 0.0, 0.0, c.tilt_inv[2]),
            cp_affine_dot(c.tilt_inv[3], d.x, c.tilt_inv[4], d.y, 0.0, 0.0, c.tilt_inv[5]),
            cp_affine_dot(c.tilt_inv[6], d.x, c.tilt_inv[7], d.y, 0.0, 0.0, c.tilt_inv[8]));
    return cp_v3(cp_affine_dot(c.tilt[0], d.x, c.tilt[1], d.y, 0.0, 0.0, c.tilt[2]),
                 cp_affine_dot(c.tilt[3], d.x, c.tilt[4], d.y, 0.0, 0.0, c.tilt[5]),
                 cp_affine_dot(c.tilt[6], d.x, c.tilt[7], d.y, 0.0, 0.0, c.tilt[8]));
}

/* The tilt applied. A point whose homogeneous w is not positive would be seen from behind
 * the sensor plane. */
CP_FN cp_lens_out cp_tilt_apply(cp_camera c, cp_vec2 d, bool backward)
{
    cp_lens_out o;
    cp_vec3 v = cp_tilt_homogeneous(c, d, backward);
    if (v.z > 0.0) {
        o.p = cp_v2(v.x / v.z, v.y / v.z);
        o.status = CP_STATUS_OK;
    } else {
        o.p = cp_nan2();
        o.status = CP_STATUS_OUT_OF_DOMAIN;
    }
    return o;
}

/* ------------------------------------------------------------------ Kannala-Brandt */
CP_FN cp_real cp_kb_theta_d(cp_camera c, cp_real t)
{
    cp_real t2 = t * t;
    return t * (1.0 + t2 * (c.k[0] + t2 * (c.k[1] + t2 * (c.k[2] + t2 * c.k[3]))));
}

CP_FN cp_real cp_kb_theta_d_derivative(cp_camera c, cp_real t)
{
    cp_real t2 = t * t;
    return 1.0 +
           t2 * (3.0 * c.k[0] + t2 * (5.0 * c.k[1] + t2 * (7.0 * c.k[2] + t2 * 9.0 * c.k[3])));
}

/* ------------------------------------------------------------------ ray lenses */
/* The unified family (UCM, EUCM, double sphere), FOV, Mei's omnidirectional camera and the
 * fisheye models with tangential and thin-prism terms map a ray, not a normalised point:
 * they see 180 degrees and more. Each projection is homogeneous of degree 0 in the ray,
 * so the ray is first scaled by its largest component (no overflow, any units). Their
 * valid domain is a cone about the optical axis: the ray's angle from the axis must stay
 * below domain_theta, i.e. z > cos(domain_theta) |ray| (src/core/lens_domain.c derives
 * the angle from each model's closed-form condition). Coefficients in k[] as
 * cp_lens_coefficients (src/core/distortion.c) lays them out:
 *   UNIFIED, EXTENDED_UNIFIED  k[0] alpha, k[1] beta (1 for UCM)
 *   DOUBLE_SPHERE              k[0] xi, k[1] alpha
 *   FOV                        k[0] w, k[1] 2 tan(w / 2)
 *   MEI                        xi; k[0..3] k1 k2 p1 p2 in Brown-Conrady's slots
 *   FISHEYE624, THIN_PRISM     radial k[0] k[1] k[4] k[5] k[6] k[7] (theta^2 .. theta^12),
 *                              tangential k[2] k[3] and prism k[8..11] in Brown-Conrady's
 *                              slots (cp_bc_apply). */
CP_FN bool cp_lens_takes_ray(cp_uint lens)
{
    return lens >= CP_LENS_UNIFIED;
}

CP_FN bool cp_lens_is_fisheye_prism(cp_uint lens)
{
    return lens == CP_LENS_FISHEYE624 || lens == CP_LENS_THIN_PRISM_FISHEYE;
}

/* atan2(y, x) for y >= 0: the angle in [0, pi] (GLSL's atan(y, x) has no accuracy bound). */
CP_FN cp_real cp_angle_of(cp_real y, cp_real x)
{
    if (x > 0.0)
        return cp_atan(y / x);
    if (y > 0.0)
        return 1.5707963267948966 + cp_atan(-x / y);
    return x < 0.0 ? 3.141592653589793 : 0.0;
}

/* The fisheye models' radial factor g(s) = 1 + k0 s + .. + k5 s^6 at s = theta^2, and g'. */
CP_FN cp_real cp_fp_radial(cp_camera c, cp_real s)
{
    return 1.0 +
           s * (c.k[0] + s * (c.k[1] + s * (c.k[4] + s * (c.k[5] + s * (c.k[6] + s * c.k[7])))));
}

CP_FN cp_real cp_fp_radial_derivative(cp_camera c, cp_real s)
{
    return c.k[0] +
           s * (2.0 * c.k[1] +
                s * (3.0 * c.k[4] + s * (4.0 * c.k[5] + s * (5.0 * c.k[6] + s * 6.0 * c.k[7]))));
}

/* The fisheye models on the equidistant point e = theta (x, y) / r: FISHEYE624 scales e by
 * g and adds the tangential and prism terms of the scaled point (Project Aria, COLMAP's
 * RAD_TAN_THIN_PRISM_FISHEYE); THIN_PRISM_FISHEYE adds those of e itself (COLMAP). */
CP_FN cp_vec2 cp_fp_map(cp_camera c, cp_vec2 e)
{
    cp_real s = e.x * e.x + e.y * e.y;
    cp_real g = cp_fp_radial(c, s);
    if (c.lens == CP_LENS_THIN_PRISM_FISHEYE)
        return cp_bc_apply(c, e, s, g);
    cp_vec2 p = cp_v2(e.x * g, e.y * g);
    return cp_bc_apply(c, p, p.x * p.x + p.y * p.y, 1.0);
}

/* The Jacobian of cp_bc_apply's tangential and prism terms alone, at p with r2 = |p|^2. */
CP_FN cp_lens_jacobian cp_bc_terms_jacobian(cp_camera c, cp_vec2 p, cp_real r2)
{
    cp_real prism_x = c.k[8] + 2.0 * c.k[9] * r2;
    cp_real prism_y = c.k[10] + 2.0 * c.k[11] * r2;
    cp_lens_jacobian o;
    o.p = p;
    o.j00 = 2.0 * c.k[2] * p.y + 6.0 * c.k[3] * p.x + 2.0 * p.x * prism_x;
    o.j01 = 2.0 * c.k[2] * p.x + 2.0 * c.k[3] * p.y + 2.0 * p.y * prism_x;
    o.j10 = 2.0 * c.k[2] * p.x + 2.0 * c.k[3] * p.y + 2.0 * p.x * prism_y;
    o.j11 = 6.0 * c.k[2] * p.y + 2.0 * c.k[3] * p.x + 2.0 * p.y * prism_y;
    return o;
}

CP_FN cp_lens_jacobian cp_fp_map_jacobian(cp_camera c, cp_vec2 e)
{
    cp_real s = e.x * e.x + e.y * e.y;
    cp_real g = cp_fp_radial(c, s);
    cp_real gs = cp_fp_radial_derivative(c, s);
    /* The radial part e g(|e|^2): g I + 2 g' e e^T. */
    cp_real a00 = g + 2.0 * e.x * e.x * gs;
    cp_real a01 = 2.0 * e.x * e.y * gs;
    cp_real a11 = g + 2.0 * e.y * e.y * gs;
    cp_lens_jacobian o;
    if (c.lens == CP_LENS_THIN_PRISM_FISHEYE) {
        cp_lens_jacobian t = cp_bc_terms_jacobian(c, e, s);
        o.p = cp_bc_apply(c, e, s, g);
        o.j00 = a00 + t.j00;
        o.j01 = a01 + t.j01;
        o.j10 = a01 + t.j10;
        o.j11 = a11 + t.j11;
        return o;
    }
    cp_vec2 p = cp_v2(e.x * g, e.y * g);
    cp_real r2 = p.x * p.x + p.y * p.y;
    cp_lens_jacobian t = cp_bc_terms_jacobian(c, p, r2);
    o.p = cp_bc_apply(c, p, r2, 1.0);
    /* (I + T) A */
    o.j00 = (1.0 + t.j00) * a00 + t.j01 * a01;
    o.j01 = (1.0 + t.j00) * a01 + t.j01 * a11;
    o.j10 = t.j10 * a00 + (1.0 + t.j11) * a01;
    o.j11 = t.j10 * a01 + (1.0 + t.j11) * a11;
    return o;
}

/* A ray inside the domain -> its distorted normalised point. */
CP_FN cp_vec2 cp_ray_lens_map(cp_camera c, cp_vec3 q)
{
    cp_real x = q.x;
    cp_real y = q.y;
    cp_real z = q.z;
    cp_real r2 = x * x + y * y;
    if (c.lens == CP_LENS_UNIFIED || c.lens == CP_LENS_EXTENDED_UNIFIED) {
        /* Khomutenko et al. 2016: (x, y) / (alpha rho + (1 - alpha) z), rho^2 = beta r^2 + z^2 */
        cp_real rho = sqrt(c.k[1] * r2 + z * z);
        cp_real den = c.k[0] * rho + (1.0 - c.k[0]) * z;
        return cp_v2(x / den, y / den);
    }
    if (c.lens == CP_LENS_DOUBLE_SPHERE) {
        /* Usenko et al. 2018: shift by xi along z on the first sphere, then UCM(alpha). */
        cp_real d1 = sqrt(r2 + z * z);
        cp_real zs = c.k[0] * d1 + z;
        cp_real d2 = sqrt(r2 + zs * zs);
        cp_real den = c.k[1] * d2 + (1.0 - c.k[1]) * zs;
        return cp_v2(x / den, y / den);
    }
    if (c.lens == CP_LENS_MEI) {
        /* Mei and Rives 2007 (cv::omnidir): the unit sphere seen from xi above its centre,
         * then Brown-Conrady k1 k2 p1 p2. */
        cp_real den = z + c.xi * sqrt(r2 + z * z);
        return cp_bc_map(c, cp_v2(x / den, y / den));
    }
    cp_real r = sqrt(r2);
    if (c.lens == CP_LENS_FOV) {
        /* Devernay and Faugeras 2001: r_d = atan(2 r_u tan(w / 2)) / w, continued beyond 90
         * degrees as atan2 (Basalt). */
        cp_real scale = r > 1e-8 * z ? cp_angle_of(c.k[1] * r, z) / (c.k[0] * r)
                                     : c.k[1] / (c.k[0] * z);
        return cp_v2(x * scale, y * scale);
    }
    cp_real scale = r > 1e-8 * z ? cp_angle_of(r, z) / r : 1.0 / z;
    return cp_fp_map(c, cp_v2(x * scale, y * scale));
}

/* A ray -> distorted normalised point, with the domain check. */
CP_FN cp_lens_out cp_distort_ray(cp_camera c, cp_vec3 q)
{
    cp_lens_out o;
    cp_real big = cp_max(cp_abs(q.x), cp_max(cp_abs(q.y), cp_abs(q.z)));
    cp_vec3 u = cp_v3(q.x / big, q.y / big, q.z / big);
    if (!(u.z > c.domain_cos * sqrt(u.x * u.x + u.y * u.y + u.z * u.z))) {
        o.p = cp_nan2();
        o.status = CP_STATUS_OUT_OF_DOMAIN;
        return o;
    }
    o.p = cp_ray_lens_map(c, u);
    o.status = CP_STATUS_OK;
    return o;
}

/* A ray found by unprojection -> its normalised point, which exists only in front of the
 * camera's plane (z > 0): a pixel of a wide-angle lens can see a ray behind it. */
CP_FN cp_solve_out cp_ray_solution(cp_vec3 ray, cp_uint iterations)
{
    cp_solve_out o;
    o.iterations = iterations;
    o.p = cp_nan2();
    o.status = CP_STATUS_BEHIND;
    if (!(ray.z > 0.0))
        return o;
    cp_vec2 n = cp_v2(ray.x / ray.z, ray.y / ray.z);
    o.status = CP_STATUS_NONFINITE;
    if (!(cp_isfinite(n.x) && cp_isfinite(n.y)))
        return o;
    o.p = n;
    o.status = CP_STATUS_OK;
    return o;
}

/* The closed-form unprojections (UCM, EUCM, double sphere, FOV) of a distorted normalised
 * point; beyond the image of the domain's edge (domain_rd) the point is OUT_OF_DOMAIN. */
CP_FN cp_solve_out cp_undistort_closed(cp_camera c, cp_vec2 t)
{
    cp_solve_out o;
    o.p = cp_nan2();
    o.iterations = 0u;
    o.status = CP_STATUS_OUT_OF_DOMAIN;
    cp_real r2 = t.x * t.x + t.y * t.y;
    if (!(sqrt(r2) < c.domain_rd))
        return o;
    if (c.lens == CP_LENS_FOV) {
        cp_real rd = sqrt(r2);
        cp_real angle = c.k[0] * rd;
        if (!(angle < 1.5707963267948966)) {
            o.status = CP_STATUS_BEHIND;
            return o;
        }
        cp_real scale = rd > 0.0 ? cp_tan(angle) / (c.k[1] * rd) : c.k[0] / c.k[1];
        return cp_ray_solution(cp_v3(t.x * scale, t.y * scale, 1.0), 0u);
    }
    cp_real alpha = c.lens == CP_LENS_DOUBLE_SPHERE ? c.k[1] : c.k[0];
    cp_real beta = c.lens == CP_LENS_DOUBLE_SPHERE ? 1.0 : c.k[1];
    /* The unified model's inverse: the height of (t, mz) on its (ellipsoid) surface. */
    cp_real mz = (1.0 - beta * alpha * alpha * r2) /
                 (alpha * sqrt(1.0 - (2.0 * alpha - 1.0) * beta * r2) + 1.0 - alpha);
    if (c.lens != CP_LENS_DOUBLE_SPHERE)
        return cp_ray_solution(cp_v3(t.x, t.y, mz), 0u);
    /* The double sphere's second step: back from the shifted sphere by xi. */
    cp_real xi = c.k[0];
    cp_real disc = mz * mz + (1.0 - xi * xi) * r2;
    if (!(disc >= 0.0))
        return o;
    cp_real s = (mz * xi + sqrt(disc)) / (mz * mz + r2);
    return cp_ray_solution(cp_v3(s * t.x, s * t.y, s * mz - xi), 0u);
}

/* The solution of the iterative ray lenses, found on their intermediate plane (Mei's
 * sphere-projected point, the fisheye models' equidistant point) -> normalised point. */
CP_FN cp_solve_out cp_lift_solution(cp_camera c, cp_solve_out s)
{
    if (s.status != CP_STATUS_OK)
        return s;
    cp_vec2 m = s.p;
    cp_real r2 = m.x * m.x + m.y * m.y;
    if (c.lens == CP_LENS_MEI) {
        /* The point of the unit sphere seen at m from (0, 0, -xi). */
        cp_real disc = 1.0 + (1.0 - c.xi * c.xi) * r2;
        if (!(disc >= 0.0)) {
            s.p = cp_nan2();
            s.status = CP_STATUS_OUT_OF_DOMAIN;
            return s;
        }
        cp_real f = (c.xi + sqrt(disc)) / (1.0 + r2);
        return cp_ray_solution(cp_v3(f * m.x, f * m.y, f - c.xi), s.iterations);
    }
    cp_real theta = sqrt(r2);
    if (!(theta < 1.5707963267948966))
        return cp_ray_solution(cp_v3(m.x, m.y, 0.0), s.iterations);
    cp_real scale = theta > 0.0 ? cp_tan(theta) / theta : 1.0;
    return cp_ray_solution(cp_v3(m.x * scale, m.y * scale, 1.0), s.iterations);
}

/* ------------------------------------------------------------------ distortion */
/* Ideal normalised point -> distorted normalised point, with the domain check. */
CP_FN cp_lens_out cp_distort(cp_camera c, cp_vec2 n)
{
    cp_lens_out o;
    o.p = n;
    o.status = CP_STATUS_OK;
    if (c.lens == CP_LENS_NONE)
        return o;
    if (cp_lens_takes_ray(c.lens))
        return cp_distort_ray(c, cp_v3(n.x, n.y, 1.0));
    cp_real r2 = n.x * n.x + n.y * n.y;
    if (!(r2 < c.domain_r2)) {
        o.p = cp_nan2();
        o.status = CP_STATUS_OUT_OF_DOMAIN;
        return o;
    }
    if (c.lens == CP_LENS_KANNALA_BRANDT) {
        cp_real r = sqrt(r2);
        /* cv::fisheye's guard: below 1e-8 the ratio theta_d / r is 1 to double precision. */
        cp_real scale = r > 1e-8 ? cp_kb_theta_d(c, cp_atan(r)) / r : 1.0;
        o.p = cp_v2(n.x * scale, n.y * scale);
        return o;
    }
    cp_vec2 d = cp_bc_map(c, n);
    if ((c.flags & CP_FLAG_TILT) != 0u)
        return cp_tilt_apply(c, d, false);
    o.p = d;
    return o;
}

/* Residual of a Brown-Conrady candidate: its distorted (pre-tilt) image `d` against the
 * target, measured after the tilt like the caller's input, in the caller's units. */
CP_FN cp_real cp_bc_residual(cp_camera c, cp_vec2 d, cp_vec2 target, cp_metric m)
{
    cp_vec2 q = d;
    if ((c.flags & CP_FLAG_TILT) != 0u) {
        cp_lens_out t = cp_tilt_apply(c, d, false);
        if (t.status != CP_STATUS_OK)
            return CP_RESIDUAL_UNDEFINED;
        q = t.p;
    }
    cp_real r = cp_metric_norm(m, q.x - target.x, q.y - target.y);
    return r < CP_RESIDUAL_UNDEFINED ? r : CP_RESIDUAL_UNDEFINED;
}

/* The Newton step J^-1 (D(x) - goal); a zero step where J is not invertible. */
CP_FN cp_vec2 cp_bc_newton_step(cp_lens_jacobian e, cp_vec2 goal)
{
    cp_real fx = e.p.x - goal.x;
    cp_real fy = e.p.y - goal.y;
    cp_real det = e.j00 * e.j11 - e.j01 * e.j10;
    if (!(det > 0.0))
        return cp_v2(0.0, 0.0);
    return cp_v2((e.j11 * fx - e.j01 * fy) / det, (e.j00 * fy - e.j10 * fx) / det);
}

/* The map the two-dimensional solver inverts, with and without its Jacobian. */
CP_FN cp_lens_jacobian cp_plane_map_jacobian(cp_camera c, cp_vec2 x)
{
    if (cp_lens_is_fisheye_prism(c.lens))
        return cp_fp_map_jacobian(c, x);
    return cp_bc_map_jacobian(c, x);
}

CP_FN cp_vec2 cp_plane_map(cp_camera c, cp_vec2 x)
{
    if (cp_lens_is_fisheye_prism(c.lens))
        return cp_fp_map(c, x);
    return cp_bc_map(c, x);
}

/* Newton's method on D(x) = goal, kept inside the valid disc so that it can never settle
 * on the far side of a fold; each step is halved until it lowers |D(x) - goal|, for which
 * the Newton direction is always a descent direction. The caller's criterion is checked
 * on `err`, the residual after the tilt, in the caller's units. D is Brown-Conrady's map
 * (also Mei's, on its sphere-projected point) or the fisheye models' (on the equidistant
 * point); x is in that plane, which the valid disc (domain_r2) is in too. */
CP_FN cp_solve_out cp_undistort_plane(cp_camera c, cp_vec2 target, cp_metric m, cp_uint max_iter,
                                   cp_real tol)
{
    cp_solve_out o;
    o.p = cp_nan2();
    o.iterations = 0u;
    o.status = CP_STATUS_NOT_CONVERGED;
    cp_vec2 goal = target;
    if ((c.flags & CP_FLAG_TILT) != 0u) {
        cp_lens_out t = cp_tilt_apply(c, target, true);
        if (t.status != CP_STATUS_OK) {
            o.status = CP_STATUS_OUT_OF_DOMAIN;
            return o;
        }
        goal = t.p;
    }
    cp_real goal_r2 = goal.x * goal.x + goal.y * goal.y;
    cp_vec2 x = goal;
    if (!(goal_r2 < c.domain_r2)) {
        cp_real shrink = 0.5 * sqrt(c.domain_r2 / goal_r2);
        x = cp_v2(goal.x * shrink, goal.y * shrink);
    }
    cp_lens_jacobian e = cp_plane_map_jacobian(c, x);
    cp_real fit = cp_metric_norm(m, e.p.x - goal.x, e.p.y - goal.y);
    cp_real err = cp_bc_residual(c, e.p, target, m);
    cp_uint it = 0u;
    while (!(err <= tol) && it < max_iter) {
        cp_vec2 step = cp_bc_newton_step(e, goal);
        cp_real lambda = 1.0;
        bool accepted = false;
        for (cp_uint b = 0u; b < CP_MAX_BACKTRACK && !accepted; b++) {
            cp_vec2 xn = cp_v2(x.x - lambda * step.x, x.y - lambda * step.y);
            if (xn.x * xn.x + xn.y * xn.y < c.domain_r2) {
                cp_lens_jacobian en = cp_plane_map_jacobian(c, xn);
                cp_real fitn = cp_metric_norm(m, en.p.x - goal.x, en.p.y - goal.y);
                if (fitn < fit) {
                    x = xn;
                    e = en;
                    fit = fitn;
                    err = cp_bc_residual(c, en.p, target, m);
                    accepted = true;
                }
            }
            lambda = lambda * 0.5;
        }
        it = it + 1u;
        if (!accepted)
            break;
    }
    if (err <= tol) {
        /* One more full step once the criterion is met: Newton converges quadratically,
         * so it takes the answer from "residual below tol" to rounding level, which matters
         * near a fold where a small residual can hide a larger error in x. */
        cp_vec2 step = cp_bc_newton_step(e, goal);
        cp_vec2 xn = cp_v2(x.x - step.x, x.y - step.y);
        if (xn.x * xn.x + xn.y * xn.y < c.domain_r2 &&
            cp_bc_residual(c, cp_plane_map(c, xn), target, m) <= err)
            x = xn;
        o.p = x;
        o.status = CP_STATUS_OK;
    } else if (!(goal_r2 < c.domain_rd * c.domain_rd)) {
        /* Beyond the image of the valid disc: no valid ray lands here. */
        o.status = CP_STATUS_OUT_OF_DOMAIN;
    }
    o.iterations = it;
    return o;
}

/* One-dimensional Newton on theta_d(theta) = |target|, theta kept in [0, domain_theta). */
CP_FN cp_solve_out cp_undistort_kb(cp_camera c, cp_vec2 target, cp_metric m, cp_uint max_iter,
                                   cp_real tol)
{
    cp_solve_out o;
    o.p = cp_nan2();
    o.iterations = 0u;
    o.status = CP_STATUS_NOT_CONVERGED;
    cp_real rd = sqrt(target.x * target.x + target.y * target.y);
    if (rd == 0.0) {
        o.p = cp_v2(0.0, 0.0);
        o.status = CP_STATUS_OK;
        return o;
    }
    if (!(rd < c.domain_rd)) {
        o.status = CP_STATUS_OUT_OF_DOMAIN;
        return o;
    }
    cp_real dx = target.x / rd;
    cp_real dy = target.y / rd;
    cp_real scale = cp_metric_norm(m, dx, dy);
    cp_real theta = rd < c.domain_theta ? rd : 0.5 * c.domain_theta;
    cp_real f = cp_kb_theta_d(c, theta) - rd;
    cp_real err = scale * cp_abs(f);
    cp_uint it = 0u;
    while (!(err <= tol) && it < max_iter) {
        cp_real slope = cp_kb_theta_d_derivative(c, theta);
        if (!(slope > 0.0))
            break;
        cp_real delta = f / slope;
        cp_real lambda = 1.0;
        bool accepted = false;
        for (cp_uint b = 0u; b < CP_MAX_BACKTRACK && !accepted; b++) {
            cp_real tn = theta - lambda * delta;
            if (tn >= 0.0 && tn < c.domain_theta) {
                cp_real fn = cp_kb_theta_d(c, tn) - rd;
                cp_real errn = scale * cp_abs(fn);
                if (errn < err) {
                    theta = tn;
                    f = fn;
                    err = errn;
                    accepted = true;
                }
            }
            lambda = lambda * 0.5;
        }
        it = it + 1u;
        if (!accepted)
            break;
    }
    o.iterations = it;
    if (err <= tol) {
        /* Polish as in cp_undistort_plane. */
        cp_real slope = cp_kb_theta_d_derivative(c, theta);
        if (slope > 0.0) {
            cp_real tn = theta - f / slope;
            if (tn >= 0.0 && tn < c.domain_theta &&
                scale * cp_abs(cp_kb_theta_d(c, tn) - rd) <= err)
                theta = tn;
        }
        cp_real r = cp_tan(theta);
        o.p = cp_v2(dx * r, dy * r);
        o.status = CP_STATUS_OK;
    }
    return o;
}

/* The solvers' criterion cannot go below the rounding of the arithmetic: the residual of
 * a converged point is noise of a few ulp of the target, in the caller's units (m). Below
 * this floor a tolerance could never be met; the same formula in both precisions, so it
 * is about 1e-12 px in double and 1e-3 px in float for a 1000 px focal length. */
CP_FN cp_real cp_tolerance_floor(cp_vec2 target, cp_metric m)
{
    /* The target's own size in the caller's units (|m| |target|, component-wise, so that
     * a metric scaled very differently in x and y does not inflate it), plus the unit. */
    cp_real ay = cp_abs(target.y);
    cp_real a = cp_abs(m.m00) * cp_abs(target.x) + cp_abs(m.m01) * ay;
    cp_real b = cp_abs(m.m11) * ay;
    cp_real size = sqrt(a * a + b * b);
    return 8.0 * CP_REAL_EPSILON * (size + cp_max(m.m00, m.m11) + cp_abs(m.m01));
}

/* Distorted normalised point -> ideal normalised point. `tol` is in the units `m` maps a
 * distorted-normalised residual to (raised to cp_tolerance_floor). */
CP_FN cp_solve_out cp_undistort(cp_camera c, cp_vec2 target, cp_metric m, cp_uint max_iter,
                                cp_real tol)
{
    cp_solve_out o;
    o.p = cp_nan2();
    o.iterations = 0u;
    o.status = CP_STATUS_NONFINITE;
    /* A target whose squared radius overflows the working precision (a normalised radius
     * beyond 1.8e19 in float, 1.3e154 in double) cannot be solved for, and its infinite
     * tolerance floor would accept any answer. */
    if (!(cp_isfinite(target.x) && cp_isfinite(target.y) &&
          cp_isfinite(target.x * target.x + target.y * target.y)))
        return o;
    cp_real floor_tol = cp_tolerance_floor(target, m);
    if (!cp_isfinite(floor_tol))
        return o; /* the target's size in the caller's units overflows */
    tol = cp_max(tol, floor_tol);
    if (c.lens == CP_LENS_NONE) {
        o.p = target;
        o.status = CP_STATUS_OK;
        return o;
    }
    if (c.lens == CP_LENS_KANNALA_BRANDT)
        return cp_undistort_kb(c, target, m, max_iter, tol);
    if (c.lens == CP_LENS_BROWN_CONRADY)
        return cp_undistort_plane(c, target, m, max_iter, tol);
    if (c.lens == CP_LENS_MEI || cp_lens_is_fisheye_prism(c.lens))
        return cp_lift_solution(c, cp_undistort_plane(c, target, m, max_iter, tol));
    return cp_undistort_closed(c, target);
}

/* ------------------------------------------------------------------ whole cameras */
CP_FN cp_projection cp_project(cp_camera c, cp_vec3 w)
{
    cp_projection o;
    o.u = cp_nan();
    o.v = cp_nan();
    o.depth = cp_nan();
    o.status = CP_STATUS_NONFINITE;
    if (!(cp_isfinite(w.x) && cp_isfinite(w.y) && cp_isfinite(w.z)))
        return o;
    cp_vec3 q = cp_world_to_camera(c, w);
    if (!(cp_isfinite(q.x) && cp_isfinite(q.y) && cp_isfinite(q.z)))
        return o;
    o.depth = q.z;
    cp_vec2 px;
    if (c.model == CP_MODEL_AFFINE) {
        px = cp_v2(cp_affine_dot(c.affine[0], q.x, c.affine[1], q.y, c.affine[2], q.z, c.affine[3]),
                   cp_affine_dot(c.affine[4], q.x, c.affine[5], q.y, c.affine[6], q.z, c.affine[7]));
    } else {
        /* A ray lens on a perspective camera sees behind its plane; otherwise (and under
         * weak perspective, which is for points in front) z must be positive. */
        bool ray = cp_lens_takes_ray(c.lens) && c.model == CP_MODEL_PERSPECTIVE;
        if (!(q.z > 0.0) && !ray) {
            o.status = CP_STATUS_BEHIND;
            return o;
        }
        cp_real s = c.plane_sign / (c.model == CP_MODEL_PERSPECTIVE ? q.z : c.z_ref);
        cp_lens_out l;
        if (ray)
            l = cp_distort_ray(c, cp_v3(c.plane_sign * q.x, c.plane_sign * q.y, q.z));
        else
            l = cp_distort(c, cp_v2(q.x * s, q.y * s));
        if (l.status != CP_STATUS_OK) {
            o.status = l.status;
            return o;
        }
        px = cp_distorted_to_pixel(c, l.p);
    }
    if (!(cp_isfinite(px.x) && cp_isfinite(px.y)))
        return o;
    o.u = px.x;
    o.v = px.y;
    o.status = cp_image_status(c, px.x, px.y);
    return o;
}

/* Whether cp_unproject of a perspective or weak perspective camera solves for the pixel:
 * its input is finite and in front of the camera. */
CP_FN bool cp_unproject_solves(cp_vec2 px, cp_real depth)
{
    return cp_isfinite(px.x) && cp_isfinite(px.y) && cp_isfinite(depth) && depth > 0.0;
}

/* cp_unproject given `s`, the solver's answer for the pixel (cp_undistort of its distorted
 * point), which is only read where cp_unproject_solves: the CPU backend solves blocks of
 * pixels at once and finishes each point here. */
CP_FN cp_unprojection cp_unproject_solved(cp_camera c, cp_vec2 px, cp_real depth, cp_solve_out s)
{
    cp_unprojection o;
    o.p = cp_v3(cp_nan(), cp_nan(), cp_nan());
    o.iterations = 0u;
    o.status = CP_STATUS_NONFINITE;
    if (!(cp_isfinite(px.x) && cp_isfinite(px.y) && cp_isfinite(depth)))
        return o;
    cp_vec3 q;
    if (c.model == CP_MODEL_AFFINE) {
        /* Solve the 2x2 block on (x, y) for the given z; prepare checked it is regular. */
        cp_real bu = px.x - c.affine[3] - c.affine[2] * depth;
        cp_real bv = px.y - c.affine[7] - c.affine[6] * depth;
        cp_real det = c.affine[0] * c.affine[5] - c.affine[1] * c.affine[4];
        q = cp_v3((c.affine[5] * bu - c.affine[1] * bv) / det,
                  (c.affine[0] * bv - c.affine[4] * bu) / det, depth);
    } else {
        if (!(depth > 0.0)) {
            o.status = CP_STATUS_BEHIND;
            return o;
        }
        o.iterations = s.iterations;
        if (s.status != CP_STATUS_OK) {
            o.status = s.status;
            return o;
        }
        cp_real zs = c.plane_sign * (c.model == CP_MODEL_PERSPECTIVE ? depth : c.z_ref);
        q = cp_v3(s.p.x * zs, s.p.y * zs, depth);
    }
    cp_vec3 w = cp_camera_to_world(c, q);
    if (!(cp_isfinite(w.x) && cp_isfinite(w.y) && cp_isfinite(w.z)))
        return o;
    o.p = w;
    o.status = CP_STATUS_OK;
    return o;
}

/* Pixel plus camera-frame depth -> world point. `tol` is in pixels. */
CP_FN cp_unprojection cp_unproject(cp_camera c, cp_vec2 px, cp_real depth, cp_uint max_iter,
                                   cp_real tol)
{
    cp_solve_out s;
    s.p = cp_nan2();
    s.status = CP_STATUS_NONFINITE;
    s.iterations = 0u;
    if (c.model != CP_MODEL_AFFINE && cp_unproject_solves(px, depth))
        s = cp_undistort(c, cp_pixel_to_distorted(c, px), cp_metric_pixels(c), max_iter, tol);
    return cp_unproject_solved(c, px, depth, s);
}

/* Undistortion maps (cv::initUndistortRectifyMap): the source pixel of camera `c` that sees
 * the ray of pixel (u, v) of the ideal camera in `r` (r.fx .. r.cy and r.view; r.rot is
 * unused). The
 * host folds the rectification into c's rotation (R* = R^T, no translation) and turns the
 * image bounds off: a source outside the image is a valid map entry, for remap's border
 * rule to handle. The ray is scaled to the reference depth and the image-plane sign, so
 * that weak perspective and the inverted pinhole give back exactly (x, y) = n. */
/* The ray of view coordinates (a, b) = K^-1 (u, v, 1) of a map's new image (maps.h): the
 * pinhole's (a, b, 1); cylindrical, a the longitude and b the height on the unit cylinder
 * about the y axis; equirectangular, a the longitude and b the latitude; stereographic,
 * (a, b) the projection from the back pole onto the plane tangent at the front. Not
 * normalised (cp_project does not need it). */
CP_FN cp_vec3 cp_view_ray(cp_rectify r, cp_real a, cp_real b)
{
    if (r.view == CP_VIEW_CYLINDRICAL)
        return cp_v3(cp_sin(a), b, cp_cos(a));
    if (r.view == CP_VIEW_EQUIRECTANGULAR) {
        cp_real cb = cp_cos(b);
        return cp_v3(cb * cp_sin(a), cp_sin(b), cb * cp_cos(a));
    }
    if (r.view == CP_VIEW_STEREOGRAPHIC)
        return cp_v3(4.0 * a, 4.0 * b, 4.0 - (a * a + b * b));
    return cp_v3(a, b, 1.0);
}

CP_FN cp_projection cp_map_source(cp_camera c, cp_rectify r, cp_real u, cp_real v)
{
    cp_real ny = (v - r.cy) / r.fy;
    cp_real nx = (u - r.cx - r.skew * ny) / r.fx;
    cp_real d = c.z_ref;
    cp_vec3 ray = cp_view_ray(r, nx, ny);
    return cp_project(c, cp_v3(c.plane_sign * ray.x * d, c.plane_sign * ray.y * d, ray.z * d));
}

/* The optional rectification rotation and new camera matrix of cv::undistortPoints,
 * applied to `s`, the solver's answer for a pixel (cp_undistort_pixel without its solve:
 * the CPU backend solves blocks of pixels at once and finishes each point here). */
CP_FN cp_solve_out cp_rectify_solution(cp_rectify r, cp_solve_out s)
{
    if (s.status != CP_STATUS_OK)
        return s;
    cp_vec2 n = s.p;
    if (r.has_rotation != 0u) {
        cp_real x = cp_affine_dot(r.rot[0], n.x, r.rot[1], n.y, 0.0, 0.0, r.rot[2]);
        cp_real y = cp_affine_dot(r.rot[3], n.x, r.rot[4], n.y, 0.0, 0.0, r.rot[5]);
        cp_real z = cp_affine_dot(r.rot[6], n.x, r.rot[7], n.y, 0.0, 0.0, r.rot[8]);
        if (!(z > 0.0)) {
            s.p = cp_nan2();
            s.status = CP_STATUS_BEHIND;
            return s;
        }
        n = cp_v2(x / z, y / z);
    }
    if (r.to_pixels != 0u)
        n = cp_v2(cp_fma(r.fx, n.x, cp_fma(r.skew, n.y, r.cx)), cp_fma(r.fy, n.y, r.cy));
    if (!(cp_isfinite(n.x) && cp_isfinite(n.y))) {
        /* The rotation or the new camera matrix took the point beyond the range. */
        s.p = cp_nan2();
        s.status = CP_STATUS_NONFINITE;
        return s;
    }
    s.p = n;
    return s;
}

/* Distorted pixel -> ideal normalised point, then the optional rectification rotation and
 * new camera matrix of cv::undistortPoints. `tol` is in pixels of the input camera. */
CP_FN cp_solve_out cp_undistort_pixel(cp_camera c, cp_rectify r, cp_vec2 px, cp_uint max_iter,
                                      cp_real tol)
{
    return cp_rectify_solution(
        r, cp_undistort(c, cp_pixel_to_distorted(c, px), cp_metric_pixels(c), max_iter, tol));
}

#endif
