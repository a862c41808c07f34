#include "api/views.h"

#include <stdint.h>

#include "core/error.h"

size_t cp_scalar_size(camproj_scalar_type type)
{
    switch (type) {
    case CAMPROJ_SCALAR_FLOAT32: return 4;
    case CAMPROJ_SCALAR_FLOAT64: return 8;
    case CAMPROJ_SCALAR_UINT8: return 1;
    }
    return 0;
}

static camproj_status check_extent(const void *data, size_t count, size_t stride, size_t element,
                                   const char *name);

/* Common checks of data, count, stride and type. */
static camproj_status check_layout(const void *data, size_t count, size_t stride,
                                   camproj_scalar_type type, unsigned components, bool is_status,
                                   const char *name, cp_view *out)
{
    size_t scalar = cp_scalar_size(type);
    bool type_ok = is_status ? type == CAMPROJ_SCALAR_UINT8
                             : (type == CAMPROJ_SCALAR_FLOAT32 || type == CAMPROJ_SCALAR_FLOAT64);
    if (!type_ok)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s.type %d is not %s", name, (int)type,
                        is_status ? "CAMPROJ_SCALAR_UINT8" : "FLOAT32 or FLOAT64");
    size_t element = scalar * components;
    CP_TRY(check_extent(data, count, stride, element, name));
    out->data = (unsigned char *)(uintptr_t)data;
    out->count = count;
    out->stride = stride;
    out->type = type;
    out->components = components;
    out->element_size = element;
    return CAMPROJ_OK;
}

camproj_status cp_check_record_view(void *data, size_t count, size_t stride, size_t element,
                                    size_t needed, const char *name, cp_view *out)
{
    if (count < needed)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s holds %zu elements but %zu are needed",
                        name, count, needed);
    CP_TRY(check_extent(data, needed, stride, element, name));
    out->data = data;
    out->count = needed;
    out->stride = stride;
    out->type = CAMPROJ_SCALAR_UINT8;
    out->components = (unsigned)element;
    out->element_size = element;
    return CAMPROJ_OK;
}

/* A stride of at least one element, and an extent that fits the address space. */
static camproj_status check_extent(const void *data, size_t count, size_t stride, size_t element,
                                   const char *name)
{
    if (stride == 0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "%s.stride is 0; give the byte distance between elements (%zu for "
                        "packed data)",
                        name, element);
    if (stride < element)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "%s.stride %zu is smaller than one element (%zu bytes)", name, stride,
                        element);
    if (count > 0) {
        if (data == NULL)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s.data is NULL but count is %zu",
                            name, count);
        size_t last = count - 1;
        if (last > (SIZE_MAX - element) / stride)
            return cp_error(CAMPROJ_ERROR_SIZE_OVERFLOW,
                            "%s: %zu elements at stride %zu overflow the address space", name,
                            count, stride);
        size_t extent = last * stride + element;
        if ((uintptr_t)data > UINTPTR_MAX - extent)
            return cp_error(CAMPROJ_ERROR_SIZE_OVERFLOW,
                            "%s: %zu bytes from %p wrap around the address space", name, extent,
                            data);
    }
    return CAMPROJ_OK;
}

camproj_status cp_check_input_view(const camproj_input_view *v, unsigned components,
                                   const char *name, cp_view *out)
{
    CP_CHECK_NOT_NULL(v, name);
    return check_layout(v->data, v->count, v->stride, v->type, components, false, name, out);
}

camproj_status cp_check_output_view(const camproj_output_view *v, unsigned components,
                                    size_t needed, bool is_status, bool required, const char *name,
                                    cp_view *out)
{
    if (v == NULL || (v->data == NULL && !required)) {
        if (required)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s is NULL", name);
        memset(out, 0, sizeof *out);
        return CAMPROJ_OK;
    }
    if (v->count < needed)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s holds %zu elements but %zu are needed",
                        name, v->count, needed);
    return check_layout(v->data, needed, v->stride, v->type, components, is_status, name, out);
}

/* Whether two views share a byte. Disjoint address ranges cannot; otherwise two views of
 * one record array (same stride) are disjoint when their fields do not overlap within a
 * record; any other overlapping pair is refused. */
static bool views_overlap(const cp_view *a, const cp_view *b)
{
    if (a->data == NULL || b->data == NULL || a->count == 0 || b->count == 0)
        return false;
    uintptr_t a0 = (uintptr_t)a->data, b0 = (uintptr_t)b->data;
    uintptr_t a1 = a0 + (a->count - 1) * a->stride + a->element_size;
    uintptr_t b1 = b0 + (b->count - 1) * b->stride + b->element_size;
    if (a1 <= b0 || b1 <= a0)
        return false;
    if (a->stride != b->stride)
        return true;
    size_t stride = a->stride;
    size_t off_a = (size_t)(a0 % stride), off_b = (size_t)(b0 % stride);
    /* Field [off, off + size) within a record, possibly wrapping past the record's end. */
    for (int wrap_a = 0; wrap_a < 2; wrap_a++) {
        for (int wrap_b = 0; wrap_b < 2; wrap_b++) {
            size_t sa = off_a + (size_t)wrap_a * stride, sb = off_b + (size_t)wrap_b * stride;
            if (sa < sb + b->element_size && sb < sa + a->element_size)
                return true;
        }
    }
    return false;
}

camproj_status cp_check_no_overlap(const cp_view *outputs, const char *const *output_names,
                                   size_t n_outputs, const cp_view *inputs,
                                   const char *const *input_names, size_t n_inputs)
{
    for (size_t i = 0; i < n_outputs; i++) {
        for (size_t j = 0; j < n_inputs; j++)
            if (views_overlap(&outputs[i], &inputs[j]))
                return cp_error(CAMPROJ_ERROR_BUFFER_OVERLAP, "%s overlaps the input %s",
                                output_names[i], input_names[j]);
        for (size_t j = i + 1; j < n_outputs; j++)
            if (views_overlap(&outputs[i], &outputs[j]))
                return cp_error(CAMPROJ_ERROR_BUFFER_OVERLAP, "%s overlaps %s", output_names[i],
                                output_names[j]);
    }
    return CAMPROJ_OK;
}

camproj_input_view camproj_input_packed(const void *data, size_t count, unsigned components,
                                        camproj_scalar_type type)
{
    camproj_input_view v = {data, count, cp_scalar_size(type) * components, type};
    return v;
}

camproj_output_view camproj_output_packed(void *data, size_t count, unsigned components,
                                          camproj_scalar_type type)
{
    camproj_output_view v = {data, count, cp_scalar_size(type) * components, type};
    return v;
}
