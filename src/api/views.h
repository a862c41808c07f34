/* Internal: checked array views and element access. */
#ifndef CAMPROJ_API_VIEWS_H
#define CAMPROJ_API_VIEWS_H

#include <float.h>
#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <string.h>

#include "camproj/points.h"

/* A view that passed validation. `data` is NULL for an absent optional output. */
typedef struct cp_view {
    unsigned char *data;
    size_t count;
    size_t stride;
    camproj_scalar_type type;
    unsigned components;
    size_t element_size; /* components * scalar size */
} cp_view;

size_t cp_scalar_size(camproj_scalar_type type);

/* Validates an input view of `components` float32/float64 scalars per element. */
camproj_status cp_check_input_view(const camproj_input_view *v, unsigned components,
                                   const char *name, cp_view *out);

/* Validates an output view able to hold `needed` elements of `components` scalars; a
 * status view (is_status) must be UINT8, others float32/float64. An optional view with NULL
 * data gives an absent cp_view (data NULL) unless `required`. */
camproj_status cp_check_output_view(const camproj_output_view *v, unsigned components,
                                    size_t needed, bool is_status, bool required, const char *name,
                                    cp_view *out);

/* Validates an array of `count` raw records of `element` bytes (colour values: channels x
 * pixel size), able to hold `needed`; the view's type is UINT8 and components the element's
 * bytes, so that cp_check_no_overlap sees its extent. */
camproj_status cp_check_record_view(void *data, size_t count, size_t stride, size_t element,
                                    size_t needed, const char *name, cp_view *out);

/* Fails with BUFFER_OVERLAP if an output shares a byte with an input or another output.
 * Absent views are skipped. */
camproj_status cp_check_no_overlap(const cp_view *outputs, const char *const *output_names,
                                   size_t n_outputs, const cp_view *inputs,
                                   const char *const *input_names, size_t n_inputs);

/* double -> float. Narrowing a double beyond float's range is undefined behaviour in C;
 * such a value (a far point projected to 1e300 px, an unbounded lens domain) becomes an
 * infinity, which is also what float comparisons downstream expect. NaN stays NaN. */
static inline float cp_float_saturated(double x)
{
    if (x > (double)FLT_MAX)
        return INFINITY;
    if (x < -(double)FLT_MAX)
        return -INFINITY;
    return (float)x;
}

/* cp_view_get / cp_view_set with the scalar type a constant of the caller (the bulk loops
 * specialised per layout), so that no per-element test of the type remains. */
static inline __attribute__((always_inline)) double
cp_view_get_as(const cp_view *v, size_t i, unsigned c, camproj_scalar_type type)
{
    const unsigned char *p = v->data + i * v->stride;
    if (type == CAMPROJ_SCALAR_FLOAT64) {
        double d;
        memcpy(&d, p + c * sizeof(double), sizeof d);
        return d;
    }
    float f;
    memcpy(&f, p + c * sizeof(float), sizeof f);
    return (double)f;
}

static inline __attribute__((always_inline)) void
cp_view_set_as(const cp_view *v, size_t i, unsigned c, double value, camproj_scalar_type type)
{
    unsigned char *p = v->data + i * v->stride;
    if (type == CAMPROJ_SCALAR_FLOAT64) {
        memcpy(p + c * sizeof(double), &value, sizeof value);
    } else {
        float f = cp_float_saturated(value);
        memcpy(p + c * sizeof(float), &f, sizeof f);
    }
}

static inline bool cp_view_fits_as(double value, camproj_scalar_type type)
{
    return type == CAMPROJ_SCALAR_FLOAT64 || !(fabs(value) > (double)FLT_MAX);
}

/* Whether cp_view_set writes `value` as itself: always into a float64 view; into a float32
 * view, unless the value lies beyond float's range (it would become an infinity). A
 * point whose result does not fit its output gets status NONFINITE, as the Vulkan
 * backend, which computes in float, gives it. */
static inline bool cp_view_fits(const cp_view *v, double value)
{
    return cp_view_fits_as(value, v->type);
}

/* Element access: memcpy keeps unaligned and strided data well defined; compilers turn it
 * into plain loads and stores. */
static inline double cp_view_get(const cp_view *v, size_t i, unsigned c)
{
    return cp_view_get_as(v, i, c, v->type);
}

static inline void cp_view_set(const cp_view *v, size_t i, unsigned c, double value)
{
    cp_view_set_as(v, i, c, value, v->type);
}

static inline void cp_view_set_status(const cp_view *v, size_t i, unsigned status)
{
    v->data[i * v->stride] = (unsigned char)status;
}

#endif
