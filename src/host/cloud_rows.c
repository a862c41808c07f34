/* Depth images times host rays (camproj_depth_to_points with the rays on the host). Each
 * row is cut into blocks; a block whose points are packed floats (the common output) runs
 * as a few loops the compiler vectorises, the others as one scalar loop per layout. Both
 * give the same bytes: the same double products, rounded once into the output. */
#include "host/cloud_rows.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "api/views.h"
#include "host/simd.h"
#include "host/team.h"

/* Pixels a block handles at once: its scratch sits on the stack, in L1. */
#define CP_CLOUD_BLOCK 512

void cp_write_no_color(unsigned char *out, const cp_image *color)
{
    if (color->type == CAMPROJ_PIXEL_F32) {
        const float nan = NAN;
        for (unsigned ch = 0; ch < color->channels; ch++)
            memcpy(out + ch * sizeof nan, &nan, sizeof nan);
    } else {
        memset(out, 0, color->channels * color->scalar_size);
    }
}

/* The point's status from its depth (d, in world units: positive and finite, or empty),
 * whether it fits the output type, and its ray's status. */
static inline __attribute__((always_inline)) unsigned point_status(unsigned ray_status,
                                                                   bool has_depth, bool fits)
{
    unsigned mine =
        has_depth ? (unsigned)CAMPROJ_POINT_NONFINITE : (unsigned)CAMPROJ_POINT_NO_DEPTH;
    mine = (has_depth && fits) ? (unsigned)CAMPROJ_POINT_OK : mine;
    return ray_status == CAMPROJ_POINT_OK ? mine : ray_status;
}

/* The block's depth in world units, 0 where empty. */
static inline __attribute__((always_inline)) double
read_depth(const unsigned char *drow, size_t j, bool u16, double empty, double metres)
{
    if (u16) {
        uint16_t v;
        memcpy(&v, drow + 2 * j, sizeof v);
        return (double)v == empty ? 0.0 : (double)v * metres;
    }
    float v;
    memcpy(&v, drow + 4 * j, sizeof v);
    return (double)v == empty ? 0.0 : (double)v;
}

/* Pixels [i0, i0 + m) of the image, any layout, one scalar loop with the types constant:
 * their points, and their statuses into st[]. */
static inline __attribute__((always_inline)) void
points_scalar(const cp_to_points_pass *p, const unsigned char *drow, size_t i0, size_t m, bool u16,
              camproj_scalar_type type, bool packed, bool world, unsigned char *st)
{
    const float *ray = p->rays + 3 * i0;
    const unsigned char *ray_status = p->ray_status + i0;
    const double empty = p->reader->empty, metres = p->reader->metres_per_unit;
    const cp_camera camera = p->camera;
    for (size_t j = 0; j < m; j++) {
        const double d = read_depth(drow, j, u16, empty, metres);
        cp_vec3 q =
            cp_v3(d * (double)ray[3 * j], d * (double)ray[3 * j + 1], d * (double)ray[3 * j + 2]);
        if (world)
            q = cp_camera_to_world(camera, q);
        /* NaN, infinities and depths <= 0 are empty too. */
        const bool has_depth = d > 0.0 && d < INFINITY;
        /* Finite and within the output's range (a float64 product can overflow too, with
         * a large U16 scale); compares without branches. */
        const double limit = type == CAMPROJ_SCALAR_FLOAT32 ? (double)FLT_MAX : DBL_MAX;
        const bool fits = ((int)(fabs(q.x) <= limit) & (int)(fabs(q.y) <= limit) &
                           (int)(fabs(q.z) <= limit)) != 0;
        const unsigned status = point_status(ray_status[j], has_depth, fits);
        const bool good = status == CAMPROJ_POINT_OK;
        q.x = good ? q.x : NAN;
        q.y = good ? q.y : NAN;
        q.z = good ? q.z : NAN;
        /* memcpy, a component at a time: the caller's points need not be aligned. */
        if (packed && type == CAMPROJ_SCALAR_FLOAT32) {
            unsigned char *out = p->points->data + 12 * (i0 + j);
            const float fx = (float)q.x, fy = (float)q.y, fz = (float)q.z;
            memcpy(out, &fx, 4);
            memcpy(out + 4, &fy, 4);
            memcpy(out + 8, &fz, 4);
        } else if (packed) {
            unsigned char *out = p->points->data + 24 * (i0 + j);
            memcpy(out, &q.x, 8);
            memcpy(out + 8, &q.y, 8);
            memcpy(out + 16, &q.z, 8);
        } else {
            cp_view_set_as(p->points, i0 + j, 0, q.x, type);
            cp_view_set_as(p->points, i0 + j, 1, q.y, type);
            cp_view_set_as(p->points, i0 + j, 2, q.z, type);
        }
        st[j] = (unsigned char)status;
    }
}

/* keep ? x : NaN as a mask on the bits, a select the vectoriser takes at any width. */
static inline __attribute__((always_inline)) double keep_or_nan(int64_t keep, double x)
{
    const double nan = NAN;
    int64_t bits, nan_bits;
    memcpy(&bits, &x, sizeof bits);
    memcpy(&nan_bits, &nan, sizeof nan_bits);
    bits = (bits & -keep) | (nan_bits & ~-keep);
    memcpy(&x, &bits, sizeof x);
    return x;
}

/* The scratch of a vectorised block. */
typedef struct cp_cloud_scratch {
    int32_t good[CP_CLOUD_BLOCK];
    double scale[CP_CLOUD_BLOCK]; /* the depth where the point is OK, else NaN */
} cp_cloud_scratch;

/* The same block as points_scalar, for packed float32 or float64 points, as loops GCC
 * vectorises: the statuses (narrow types), the scales (doubles), then the products (each
 * pixel's scale times its ray's three floats). Points beyond the output's range are
 * possible only where the block's largest depth times the rays' largest component comes
 * near it; such a block returns false, having written no point, for points_scalar. */
static inline __attribute__((always_inline)) bool
points_vectorised(const cp_to_points_pass *p, const unsigned char *drow, size_t i0, size_t m,
                  bool u16, camproj_scalar_type type, bool world, unsigned char *st,
                  cp_cloud_scratch *scratch)
{
    const unsigned char *ray_status = p->ray_status + i0;
    const double empty = p->reader->empty, metres = p->reader->metres_per_unit;
    /* The empty value as the image's own type, or a value no pixel has. */
    if (u16) {
        const int32_t empty16 =
            (empty >= 0.0 && empty <= 65535.0 && empty == floor(empty)) ? (int32_t)empty : -1;
        for (size_t j = 0; j < m; j++) {
            uint16_t v;
            memcpy(&v, drow + 2 * j, sizeof v);
            /* metres is positive and v * metres finite: the caller checks. */
            const int32_t has = ((int32_t)v != empty16) & (v > 0);
            const int32_t r = ray_status[j];
            st[j] = (unsigned char)(r == CAMPROJ_POINT_OK
                                        ? (has ? CAMPROJ_POINT_OK : CAMPROJ_POINT_NO_DEPTH)
                                        : r);
        }
    } else {
        const float emptyf = (double)(float)empty == empty ? (float)empty : NAN;
        for (size_t j = 0; j < m; j++) {
            float v;
            memcpy(&v, drow + 4 * j, sizeof v);
            const int32_t has = (v != emptyf) & (v > 0.0f) & (v < INFINITY);
            const int32_t r = ray_status[j];
            st[j] = (unsigned char)(r == CAMPROJ_POINT_OK
                                        ? (has ? CAMPROJ_POINT_OK : CAMPROJ_POINT_NO_DEPTH)
                                        : r);
        }
    }
    for (size_t j = 0; j < m; j++)
        scratch->good[j] = st[j] == CAMPROJ_POINT_OK;
    /* Depths of OK points are positive: their bits order as the values do. */
    int64_t largest_bits = 0;
    for (size_t j = 0; j < m; j++) {
        double d;
        if (u16) {
            uint16_t v;
            memcpy(&v, drow + 2 * j, sizeof v);
            d = (double)v * metres;
        } else {
            float v;
            memcpy(&v, drow + 4 * j, sizeof v);
            d = (double)v;
        }
        const int64_t keep = scratch->good[j];
        scratch->scale[j] = keep_or_nan(keep, d);
        int64_t bits;
        memcpy(&bits, &d, sizeof bits);
        bits &= -keep;
        largest_bits = bits > largest_bits ? bits : largest_bits;
    }
    double largest;
    memcpy(&largest, &largest_bits, sizeof largest);
    /* |d * ray| <= largest * ray_max, rounding being monotonic; in the world frame a
     * rotation's row adds at most sqrt(3) times |q| + |t|, bounded by twice their sum. */
    const double limit = type == CAMPROJ_SCALAR_FLOAT32 ? (double)FLT_MAX : DBL_MAX / 4.0;
    double bound = largest * p->ray_max;
    if (world) {
        double t = 0.0;
        for (int c = 0; c < 3; c++)
            t = fmax(t, fabs(p->camera.trans[c]));
        bound = 4.0 * (bound + t);
    }
    if (!(bound <= limit))
        return false;
    const float *ray = p->rays + 3 * i0;
    const cp_camera camera = p->camera;
    for (size_t j = 0; j < m; j++) {
        const double s = scratch->scale[j];
        cp_vec3 q =
            cp_v3(s * (double)ray[3 * j], s * (double)ray[3 * j + 1], s * (double)ray[3 * j + 2]);
        if (world)
            q = cp_camera_to_world(camera, q);
        if (type == CAMPROJ_SCALAR_FLOAT32) {
            float *out = (float *)(void *)(p->points->data + 12 * i0);
            out[3 * j] = (float)q.x;
            out[3 * j + 1] = (float)q.y;
            out[3 * j + 2] = (float)q.z;
        } else {
            double *out = (double *)(void *)(p->points->data + 24 * i0);
            out[3 * j] = q.x;
            out[3 * j + 1] = q.y;
            out[3 * j + 2] = q.z;
        }
    }
    return true;
}

/* Row y: blocks of points, then their statuses and colours. */
static inline __attribute__((always_inline)) void
to_points_row(const cp_to_points_pass *p, size_t y, bool u16, camproj_scalar_type type, bool packed,
              bool world, bool vectorised, size_t local[CAMPROJ_POINT_STATUS_COUNT])
{
    const size_t w = p->width;
    const size_t pixel = p->color->channels * p->color->scalar_size;
    const unsigned char *drow_start = cp_image_row(&p->reader->image, y);
    unsigned char st[CP_CLOUD_BLOCK];
    cp_cloud_scratch scratch;
    for (size_t x0 = 0; x0 < w; x0 += CP_CLOUD_BLOCK) {
        const size_t m = w - x0 < CP_CLOUD_BLOCK ? w - x0 : CP_CLOUD_BLOCK, i0 = y * w + x0;
        const unsigned char *drow = drow_start + x0 * (u16 ? 2u : 4u);
        if (!vectorised || !points_vectorised(p, drow, i0, m, u16, type, world, st, &scratch))
            points_scalar(p, drow, i0, m, u16, type, packed, world, st);
        cp_count_statuses(st, m, CAMPROJ_POINT_NO_DEPTH, local);
        if (p->status->data) {
            if (p->status->stride == 1)
                memcpy(p->status->data + i0, st, m);
            else
                for (size_t j = 0; j < m; j++)
                    cp_view_set_status(p->status, i0 + j, st[j]);
        }
        if (p->colors->data) {
            const unsigned char *crow = cp_image_row(p->color, y) + x0 * pixel;
            for (size_t j = 0; j < m; j++) {
                unsigned char *out = p->colors->data + (i0 + j) * p->colors->stride;
                if (st[j] == CAMPROJ_POINT_OK)
                    cp_copy_pixel(out, crow + j * pixel, pixel);
                else
                    cp_write_no_color(out, p->color);
            }
        }
    }
}

/* A row of points that are not packed and aligned, with the depth and point types
 * constant. */
static inline __attribute__((always_inline)) void strided_row(const cp_to_points_pass *p, size_t y,
                                                              bool u16, camproj_scalar_type type,
                                                              bool world, size_t *local)
{
    if (u16 && type == CAMPROJ_SCALAR_FLOAT32)
        to_points_row(p, y, true, CAMPROJ_SCALAR_FLOAT32, false, world, false, local);
    else if (u16)
        to_points_row(p, y, true, CAMPROJ_SCALAR_FLOAT64, false, world, false, local);
    else if (type == CAMPROJ_SCALAR_FLOAT32)
        to_points_row(p, y, false, CAMPROJ_SCALAR_FLOAT32, false, world, false, local);
    else
        to_points_row(p, y, false, CAMPROJ_SCALAR_FLOAT64, false, world, false, local);
}

/* Rows [y0, y1): the common layouts get loops of their own, with the types constant.
 * Packed points whose address suits their type take the vectorised blocks (U16 depths
 * where their scale cannot overflow). */
static inline __attribute__((always_inline)) void
to_points_rows(const void *pass, size_t y0, size_t y1, size_t *local)
{
    const cp_to_points_pass *p = pass;
    const bool u16 = p->reader->u16, world = p->world;
    const camproj_scalar_type type = p->points->type;
    const bool packed = p->points->stride == p->points->element_size;
    const bool aligned =
        ((uintptr_t)p->points->data % (type == CAMPROJ_SCALAR_FLOAT32 ? 4u : 8u)) == 0;
    const double metres = p->reader->metres_per_unit;
    const bool vectorised =
        packed && aligned && (!u16 || (metres > 0.0 && isfinite(metres * 65535.0)));
    const int form = vectorised ? (type == CAMPROJ_SCALAR_FLOAT64) << 2 | world << 1 | u16 : -1;
    for (size_t y = y0; y < y1; y++) {
        switch (form) {
        case 0: to_points_row(p, y, false, CAMPROJ_SCALAR_FLOAT32, true, false, true, local); break;
        case 1: to_points_row(p, y, true, CAMPROJ_SCALAR_FLOAT32, true, false, true, local); break;
        case 2: to_points_row(p, y, false, CAMPROJ_SCALAR_FLOAT32, true, true, true, local); break;
        case 3: to_points_row(p, y, true, CAMPROJ_SCALAR_FLOAT32, true, true, true, local); break;
        case 4: to_points_row(p, y, false, CAMPROJ_SCALAR_FLOAT64, true, false, true, local); break;
        case 5: to_points_row(p, y, true, CAMPROJ_SCALAR_FLOAT64, true, false, true, local); break;
        case 6: to_points_row(p, y, false, CAMPROJ_SCALAR_FLOAT64, true, true, true, local); break;
        case 7: to_points_row(p, y, true, CAMPROJ_SCALAR_FLOAT64, true, true, true, local); break;
        default: /* strided or unaligned points, element by element */
            if (world)
                strided_row(p, y, u16, type, true, local);
            else
                strided_row(p, y, u16, type, false, local);
        }
    }
}

CP_SIMD_VARIANTS(rows, to_points_rows, (const void *p, size_t y0, size_t y1, size_t *local),
                 (p, y0, y1, local))

void cp_to_points_on_host(const cp_to_points_pass *pass, int team, cp_counts counts)
{
    cp_host_run(team, pass->height, rows_for(cp_cpu_simd_level()), pass, counts);
}

typedef struct packed_depths_pass {
    const cp_depth_reader *reader;
    float *out;
} packed_depths_pass;

static void packed_depth_rows(const void *pass, size_t y0, size_t y1, size_t *local)
{
    const packed_depths_pass *p = pass;
    const size_t w = p->reader->image.width;
    (void)local;
    for (size_t y = y0; y < y1; y++)
        for (size_t x = 0; x < w; x++) {
            double d;
            if (!cp_depth_read(p->reader, x, y, &d))
                d = 0.0;
            p->out[y * w + x] = cp_float_saturated(d);
        }
}

void cp_host_packed_depths(const cp_depth_reader *reader, float *out, int team)
{
    const packed_depths_pass pass = {reader, out};
    cp_counts unused = {0};
    cp_host_run(team, reader->image.height, packed_depth_rows, &pass, unused);
}

typedef struct device_cloud_pass {
    const unsigned char *ray_status, *kernel_status;
    size_t width;
    const cp_view *status, *colors;
    const cp_image *color;
} device_cloud_pass;

static void device_cloud_pixels(const void *pass, size_t i0, size_t i1, size_t *local)
{
    const device_cloud_pass *p = pass;
    const size_t pixel = p->color->channels * p->color->scalar_size, w = p->width;
    for (size_t i = i0; i < i1; i++) {
        const unsigned st =
            p->ray_status[i] != CAMPROJ_POINT_OK ? p->ray_status[i] : p->kernel_status[i];
        if (p->status->data)
            cp_view_set_status(p->status, i, st);
        if (p->colors->data) {
            unsigned char *out = p->colors->data + i * p->colors->stride;
            if (st == CAMPROJ_POINT_OK)
                cp_copy_pixel(out, cp_image_row(p->color, i / w) + (i % w) * pixel, pixel);
            else
                cp_write_no_color(out, p->color);
        }
        local[st]++;
    }
}

void cp_host_device_cloud_finish(const unsigned char *ray_status,
                                 const unsigned char *kernel_status, size_t width, size_t height,
                                 const cp_view *status, const cp_view *colors,
                                 const cp_image *color, int team, cp_counts counts)
{
    const device_cloud_pass pass = {ray_status, kernel_status, width, status, colors, color};
    cp_host_run(team, width * height, device_cloud_pixels, &pass, counts);
}
