/*
 * camproj_gpu.h - the interface between the Vulkan backend and its compute kernels,
 * defined once in the common subset of C and GLSL (see camproj_model.h, which must be
 * included first).
 *
 * Every kernel sees the same descriptor set and the same push constants. Arrays are bound
 * as raw 32-bit words, so one kernel reads and writes float32 or float64 data with any
 * stride that is a multiple of 4 bytes: float64 values are converted with integer
 * operations, so devices without shaderFloat64 run the same code. Offsets and strides are
 * in 32-bit words (statuses: in bytes), relative to the bound range.
 */
#ifndef CAMPROJ_GPU_H
#define CAMPROJ_GPU_H

/* Descriptor bindings of set 0. */
#define CP_BINDING_PARAMS 0 /* cp_camera then cp_rectify, std430, read-only */
#define CP_BINDING_IN0    1 /* points / pixels */
#define CP_BINDING_IN1    2 /* depths (unproject) */
#define CP_BINDING_OUT0   3 /* pixels / points; the depth kernels' z-buffer band */
#define CP_BINDING_OUT1   4 /* depth (project); depth32's index band */
#define CP_BINDING_STATUS 5 /* one byte per point; the depth kernels' hit counts */
#define CP_BINDING_COUNTS 6 /* CP_STATUS_SLOTS uints, per-status totals of the dispatch */
#define CP_BINDING_COUNT  7

#define CP_STATUS_SLOTS 6u

/* Specialization constant ids. The formats of the arrays and which optional outputs
 * exist are constants of a pipeline variant rather than per-dispatch branches: a GPU (and
 * even more a CPU implementation like lavapipe, which runs both sides of a branch it
 * cannot prove uniform) then only executes the loads and stores a call needs. */
#define CP_SPEC_LOCAL_SIZE_X 0
#define CP_SPEC_IN0_F64      1 /* in0 holds float64 (else float32) */
#define CP_SPEC_IN1_F64      2
#define CP_SPEC_OUT0_F64     3
#define CP_SPEC_OUT1_F64     4
#define CP_SPEC_HAS_OUT1     5 /* the optional second output exists */
#define CP_SPEC_HAS_STATUS   6 /* the status output exists */
#define CP_SPEC_VARIANT_BITS 6 /* ids 1..6 are booleans: bit (id - 1) of a variant key */
/* The kind of camera, as constants too: each pipeline then contains only its own lens
 * and model branches. Key bits 8-9, 10-11 and 12-13. */
#define CP_SPEC_MODEL        7 /* cp_camera.model */
#define CP_SPEC_LENS         8 /* cp_camera.lens */
#define CP_SPEC_CAMERA_FLAGS 9 /* cp_camera.flags */
/* Elements per invocation, in passes one workgroup wide (so accesses stay coalesced):
 * amortises per-invocation set-up such as loading the camera. */
#define CP_SPEC_BATCH 10
/* The remap kernel's constants: its pixel format, interpolation, border rule and where
 * source positions come from. Key bits 14-15, 16-18, 19-20, 21-22 and 23-24. */
#define CP_SPEC_PIXEL_TYPE    11 /* camproj_pixel_type: 1 U8, 2 U16, 3 F32 */
#define CP_SPEC_CHANNELS      12 /* 1, 3 or 4 */
#define CP_SPEC_INTERPOLATION 13 /* camproj_interpolation */
#define CP_SPEC_BORDER        14 /* camproj_border */
#define CP_SPEC_MAP_FORM      15 /* CP_MAP_* */
#define CP_SPEC_COUNT         16

/* The remap kernel's constants' values: those of camproj_pixel_type, camproj_interpolation
 * and camproj_border (static-asserted in src/vk/vk_layout.h). */
#define CP_PIXEL_U8  1u
#define CP_PIXEL_U16 2u
#define CP_PIXEL_F32 3u
#define CP_INTERPOLATION_BILINEAR 0u
#define CP_INTERPOLATION_NEAREST  1u
#define CP_INTERPOLATION_BICUBIC  2u
#define CP_BORDER_CONSTANT    0u
#define CP_BORDER_REPLICATE   1u
#define CP_BORDER_TRANSPARENT 2u

#define CP_MAP_INTERLEAVED 0u /* in1 holds (x, y) pairs */
#define CP_MAP_PLANAR      1u /* in1 holds x, out1 (read) holds y */
#define CP_MAP_FUSED       2u /* no map: cp_map_source of the Params camera */

/* Per-dispatch scalars, as push constants (std430; all members 4 bytes, no padding). */
/* clang-format off */
CP_STRUCT_BEGIN(cp_dispatch)
    cp_uint count;          /* elements in this dispatch */
    cp_uint max_iterations; /* iterative solvers */
    float tolerance;        /* iterative solvers, pixels */
    cp_uint in0_offset;     /* words */
    cp_uint in0_stride;     /* words */
    cp_uint in1_offset;
    cp_uint in1_stride;
    cp_uint out0_offset;
    cp_uint out0_stride;
    cp_uint out1_offset;
    cp_uint out1_stride;
    cp_uint status_offset;  /* bytes */
    cp_uint status_stride;  /* bytes */
    cp_uint row0;           /* image kernels: the chunk's first row (chunks are whole rows) */
    cp_uint width;          /* image kernels: elements per row */
    /* The depth kernels (depth64.comp, depth32.comp): the z-buffer of a zb_width x
     * zb_height image, of which rows [zb_row0, zb_row0 + zb_rows) are bound. */
    cp_uint zb_width;
    cp_uint zb_height;
    cp_uint zb_row0;
    cp_uint zb_rows;
    cp_uint zb_radius;      /* the footprint is (2 r + 1)^2 pixels */
    cp_uint zb_index0;      /* the index of the chunk's first point in the call */
    float zb_min_depth;     /* points write when min <= depth <= max */
    float zb_max_depth;
    cp_uint zb_mode;        /* CP_ZB_* */
CP_STRUCT_END(cp_dispatch)
/* clang-format on */

#define CP_DISPATCH_WORDS 24

/* zb_mode bits. */
#define CP_ZB_RANGE      1u /* depth is |X_c|, not X_c.z */
#define CP_ZB_HITS       2u /* count the points that write each pixel */
#define CP_ZB_INDEX_PASS 4u /* depth32: the second pass (index of the nearest point) */
#define CP_ZB_SKIP_ZERO  8u /* a depth of exactly 0 does not write (min_depth 0) */

/* The remap kernel's push constants: one dispatch covers a rectangle of destination
 * pixels, reading a rectangle (tile) of the source that holds every tap it needs. */
/* clang-format off */
CP_STRUCT_BEGIN(cp_remap_dispatch)
    cp_uint src_width;      /* the whole source image, pixels (border rule) */
    cp_uint src_height;
    cp_uint tile_x0;        /* the bound source tile within the image, pixels */
    cp_uint tile_y0;
    cp_uint tile_width;
    cp_uint tile_height;
    cp_uint tile_pitch;     /* bytes per tile row, a multiple of 4 */
    cp_uint dst_col0;       /* the rectangle's place in the destination (fused kernels) */
    cp_uint dst_row0;
    cp_uint dst_width;      /* pixels per rectangle row */
    cp_uint dst_pitch;      /* words per bound destination row */
    cp_uint map_pitch;      /* floats per bound map row */
    float border0;          /* border value per channel, in pixel units */
    float border1;
    float border2;
    float border3;
CP_STRUCT_END(cp_remap_dispatch)
/* clang-format on */

#define CP_REMAP_DISPATCH_WORDS 16

#endif
