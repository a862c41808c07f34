/* The caller's arrays, through the buffer protocol: checked with the GIL held, read and
 * written in place when the library can address them, and otherwise streamed through
 * packed buffers of at most CHUNK_ROWS rows, so that no layout costs a temporary the size
 * of the input. The buffers come from PyMem_RawMalloc (safe without the GIL), so that
 * tracemalloc sees them. New output arrays come from numpy (imported when first needed), so the
 * module builds without numpy's headers. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "camproj_python.h"

static void gather(const cpy_array *a, size_t first, size_t rows, char *dst);

/* Rows a chunk of a streamed call holds: 262144 points of float64 xyz are 6 MiB, large
 * enough that a Vulkan dispatch per chunk costs little, small enough to stay in memory. */
#define CHUNK_ROWS ((size_t)1 << 18)

static PyObject *numpy_empty;

static int numpy_ready(void)
{
    if (numpy_empty)
        return 0;
    PyObject *np = PyImport_ImportModule("numpy");
    if (!np) {
        PyErr_SetString(PyExc_ImportError,
                        "camproj needs numpy to allocate results (pass out= arrays otherwise)");
        return -1;
    }
    numpy_empty = PyObject_GetAttrString(np, "empty");
    Py_DECREF(np);
    return numpy_empty ? 0 : -1;
}

/* The format character of a native-order buffer, or 0 for anything else. */
static char format_code(const Py_buffer *b)
{
    const char *f = b->format ? b->format : "B";
    if (*f == '@' || *f == '=' || (*f == '<' && PY_LITTLE_ENDIAN) || (*f == '>' && PY_BIG_ENDIAN))
        f++;
    if (!f[0] || f[1])
        return 0;
    return f[0];
}

static const char *format_name(const Py_buffer *b)
{
    const char *f = b->format ? b->format : "B";
    if (*f == '<' || *f == '>' || *f == '=' || *f == '@')
        f++;
    if (f[0] == 'Z')
        return b->itemsize == 16 ? "complex128" : b->itemsize == 8 ? "complex64" : "complex";
    if (strchr(f, 'w') || strchr(f, 's'))
        return "str";
    if (f[0] == 'O')
        return "object";
    switch (format_code(b)) {
    case 'f': return "float32";
    case 'd': return "float64";
    case 'e': return "float16";
    case 'B': return "uint8";
    case 'b': return "int8";
    case 'H': return "uint16";
    case 'h': return "int16";
    case 'I': return "uint32";
    case 'i': return "int32";
    case 'L': case 'Q': return b->itemsize == 8 ? "uint64" : "uint32";
    case 'l': case 'q': return b->itemsize == 8 ? "int64" : "int32";
    case '?': return "bool";
    default: return b->format ? b->format : "bytes";
    }
}

static int scalar_of(const Py_buffer *b, camproj_scalar_type *out)
{
    char c = format_code(b);
    if (c == 'f' && b->itemsize == 4)
        *out = CAMPROJ_SCALAR_FLOAT32;
    else if (c == 'd' && b->itemsize == 8)
        *out = CAMPROJ_SCALAR_FLOAT64;
    else if (c == 'B' && b->itemsize == 1)
        *out = CAMPROJ_SCALAR_UINT8;
    else
        return -1;
    return 0;
}

static const char *types_text(unsigned types)
{
    static const char *const text[] = {"", "float32", "float64", "float32 or float64",
                                       "uint8", "float32 or uint8", "float64 or uint8",
                                       "float32, float64 or uint8"};
    return text[(types >> 1) & 7];
}

static size_t scalar_size(camproj_scalar_type t)
{
    return t == CAMPROJ_SCALAR_FLOAT64 ? 8 : t == CAMPROJ_SCALAR_FLOAT32 ? 4 : 1;
}

/* The buffer of `obj` with strides and format; a read-only array asked to be written and
 * an object without the buffer protocol get errors naming `arg`. */
static int acquire(PyObject *obj, const char *arg, bool writable, Py_buffer *buf)
{
    if (PyObject_GetBuffer(obj, buf, writable ? PyBUF_RECORDS : PyBUF_RECORDS_RO) == 0)
        return 0;
    PyErr_Clear();
    if (writable && PyObject_GetBuffer(obj, buf, PyBUF_RECORDS_RO) == 0) {
        PyBuffer_Release(buf);
        PyErr_Format(PyExc_ValueError, "%s is read-only: it cannot receive results", arg);
        return -1;
    }
    PyErr_Clear();
    PyErr_Format(PyExc_TypeError, "%s must be an array (an object with the buffer protocol), not %.80s",
                 arg, Py_TYPE(obj)->tp_name);
    return -1;
}

/* Whether an array's elements are distinct bytes, as an output's must be: ordered by the
 * size of their strides, each dimension's step must clear the whole span of the dimensions
 * inside it (numpy's as_strided can make rows of 16 bytes 8 bytes apart). Conservative: a
 * layout whose dimensions interleave without sharing a byte is refused too. */
static bool elements_disjoint(const cpy_array *a)
{
    Py_ssize_t step[2] = {a->item_stride, a->row_stride};
    size_t n[2] = {a->components, a->count};
    for (int d = 0; d < 2; d++)
        if (step[d] < 0)
            step[d] = -step[d];
    int inner = (n[1] > 1 && (n[0] <= 1 || step[1] < step[0])) ? 1 : 0;
    int outer = 1 - inner;
    size_t span = a->itemsize; /* bytes one element spans */
    if (n[inner] > 1) {
        if ((size_t)step[inner] < span)
            return false;
        span += (size_t)step[inner] * (n[inner] - 1);
    }
    return n[outer] <= 1 || (size_t)step[outer] >= span;
}

/* Whether a buffer holds integers (which inputs of floats take as float64, as numpy's own
 * functions do). */
static bool integer_format(const Py_buffer *b)
{
    char c = format_code(b);
    return c && strchr("bBhHiIlLqQ", c) != NULL;
}

/* What an input argument reads: `obj` itself when it is an array of one of `types`; else
 * numpy.asarray(obj) (lists, tuples, scalars, objects with __array__), integers as float64
 * where float64 is taken. A new reference, or NULL (no error) to read `obj` as it is and
 * let its checks say what is wrong. */
static PyObject *as_input(PyObject *obj, unsigned types)
{
    Py_buffer b;
    if (PyObject_CheckBuffer(obj) && PyObject_GetBuffer(obj, &b, PyBUF_RECORDS_RO) == 0) {
        camproj_scalar_type t;
        bool fits = scalar_of(&b, &t) == 0 && (types & (1u << t));
        bool integer = integer_format(&b);
        PyBuffer_Release(&b);
        if (fits || !integer || !(types & (1u << CAMPROJ_SCALAR_FLOAT64)))
            return NULL;
    }
    PyErr_Clear();
    if (numpy_ready() < 0) {
        PyErr_Clear();
        return NULL;
    }
    PyObject *np = PyImport_ImportModule("numpy");
    PyObject *a = np ? PyObject_CallMethod(np, "asarray", "(O)", obj) : NULL;
    if (a && PyObject_GetBuffer(a, &b, PyBUF_RECORDS_RO) == 0) {
        bool integer = integer_format(&b);
        PyBuffer_Release(&b);
        if (integer && (types & (1u << CAMPROJ_SCALAR_FLOAT64))) {
            Py_DECREF(a);
            a = PyObject_CallMethod(np, "asarray", "(Os)", obj, "float64");
        }
    }
    Py_XDECREF(np);
    if (!a)
        PyErr_Clear();
    return a;
}

static void shape_text(const Py_buffer *b, char *text, size_t size)
{
    size_t len = (size_t)snprintf(text, size, "(");
    for (int d = 0; d < b->ndim && len < size; d++)
        len += (size_t)snprintf(text + len, size - len, "%s%zd", d ? ", " : "", b->shape[d]);
    if (len < size)
        snprintf(text + len, size - len, b->ndim == 1 ? ",)" : ")");
}

/* The leading dimensions [0, n) of `b` as one dimension of `*count` rows `*stride` bytes
 * apart: false when their strides do not nest (a copy is needed). */
static bool collapse(const Py_buffer *b, int n, size_t *count, Py_ssize_t *stride, Py_ssize_t inner_bytes)
{
    size_t total = 1;
    for (int d = 0; d < n; d++)
        total *= (size_t)b->shape[d];
    *count = total;
    *stride = inner_bytes;
    if (total <= 1)
        return true;
    bool have = false;
    Py_ssize_t expect = 0;
    for (int d = n - 1; d >= 0; d--) {
        if (b->shape[d] == 1)
            continue;
        if (!have) {
            *stride = b->strides[d];
            have = true;
        } else if (b->strides[d] != expect) {
            return false;
        }
        expect = b->strides[d] * b->shape[d];
    }
    return true;
}

static int get_shaped(PyObject *obj, const char *arg, bool writable, size_t count,
                      unsigned components, unsigned types, cpy_array *out, bool retried);

int cpy_array_get(PyObject *obj, const char *arg, bool writable, size_t count,
                  unsigned components, unsigned types, cpy_array *out)
{
    PyObject *converted = writable ? NULL : as_input(obj, types);
    int r = get_shaped(converted ? converted : obj, arg, writable, count, components, types, out, false);
    Py_XDECREF(converted);
    return r;
}

static int get_shaped(PyObject *obj, const char *arg, bool writable, size_t count,
                      unsigned components, unsigned types, cpy_array *out, bool retried)
{
    memset(out, 0, sizeof *out);
    if (acquire(obj, arg, writable, &out->buf) < 0)
        return -1;
    out->held = true;
    out->writable = writable;
    camproj_scalar_type t;
    if (scalar_of(&out->buf, &t) < 0 || !(types & (1u << t))) {
        PyErr_Format(PyExc_TypeError, "%s must be %s, not %s", arg, types_text(types),
                     format_name(&out->buf));
        goto fail;
    }
    out->type = t;
    out->itemsize = scalar_size(t);
    Py_buffer *b = &out->buf;
    int lead = b->ndim;
    out->components = 1;
    out->item_stride = (Py_ssize_t)out->itemsize;
    if (components) {
        if (b->ndim < 1 || b->shape[b->ndim - 1] != (Py_ssize_t)components) {
            char text[128];
            shape_text(b, text, sizeof text);
            PyErr_Format(PyExc_ValueError, "%s must have shape (n, %u), not %s", arg, components,
                         b->ndim ? text : "a scalar");
            goto fail;
        }
        lead = b->ndim - 1;
        out->components = components;
        out->item_stride = b->strides[b->ndim - 1];
    }
    if (lead > CPY_MAX_LEAD) {
        PyErr_Format(PyExc_ValueError, "%s has %d dimensions, more than %d", arg, b->ndim, CPY_MAX_LEAD + 1);
        goto fail;
    }
    out->lead_ndim = lead;
    for (int d = 0; d < lead; d++)
        out->lead[d] = b->shape[d];
    if (!collapse(b, lead, &out->count, &out->row_stride,
                  (Py_ssize_t)(out->components * out->itemsize))) {
        if (writable || retried) {
            PyErr_Format(PyExc_ValueError, "%s: its leading dimensions' strides do not nest, so it "
                                           "cannot receive results as rows", arg);
            goto fail;
        }
        /* An input whose leading dimensions cannot be read as one: a C-ordered copy. */
        PyBuffer_Release(&out->buf);
        out->held = false;
        PyObject *np = PyImport_ImportModule("numpy");
        PyObject *copy = np ? PyObject_CallMethod(np, "ascontiguousarray", "(O)", obj) : NULL;
        Py_XDECREF(np);
        if (!copy)
            return -1;
        int r = get_shaped(copy, arg, false, count, components, types, out, true);
        Py_DECREF(copy);
        return r;
    }
    out->shaped = lead != 1;
    if (count != SIZE_MAX && out->count != count) {
        PyErr_Format(PyExc_ValueError, "%s has %zu rows where %zu are needed", arg, out->count,
                     count);
        goto fail;
    }
    size_t row_bytes = out->components * out->itemsize;
    out->direct = out->count <= 1 ||
                  (out->item_stride == (Py_ssize_t)out->itemsize && out->row_stride > 0 &&
                   (size_t)out->row_stride >= row_bytes);
    if (out->count <= 1 && out->components > 1 && out->item_stride != (Py_ssize_t)out->itemsize)
        out->direct = false;
    if (writable && !elements_disjoint(out)) {
        PyErr_Format(PyExc_ValueError,
                     "%s has elements that overlap each other (strides (%zd, %zd) bytes for %zu x %u "
                     "items of %zu bytes): it cannot receive results",
                     arg, out->row_stride, out->item_stride, out->count, out->components,
                     out->itemsize);
        goto fail;
    }
    out->owner = Py_NewRef(obj);
    return 0;
fail:
    PyBuffer_Release(&out->buf);
    out->held = false;
    return -1;
}

void cpy_array_release(cpy_array *a)
{
    if (a->held)
        PyBuffer_Release(&a->buf);
    a->held = false;
    Py_CLEAR(a->owner);
}

int cpy_array_whole_view(const cpy_array *a, void **packed, camproj_input_view *view)
{
    *packed = NULL;
    if (a->direct) {
        *view = cpy_input_view(a);
        return 0;
    }
    size_t row = a->components * a->itemsize;
    char *p = PyMem_RawMalloc(a->count * row + 1);
    if (!p) {
        PyErr_NoMemory();
        return -1;
    }
    gather(a, 0, a->count, p);
    *packed = p;
    *view = (camproj_input_view){p, a->count, row, a->type};
    return 0;
}

static const char *scalar_dtype(camproj_scalar_type t)
{
    return t == CAMPROJ_SCALAR_FLOAT64 ? "float64" : t == CAMPROJ_SCALAR_FLOAT32 ? "float32" : "uint8";
}

static PyObject *new_numpy(PyObject *shape, const char *dtype)
{
    if (numpy_ready() < 0)
        return NULL;
    PyObject *args = Py_BuildValue("(Os)", shape, dtype);
    if (!args)
        return NULL;
    PyObject *a = PyObject_CallObject(numpy_empty, args);
    Py_DECREF(args);
    return a;
}

int cpy_array_new(size_t count, unsigned components, camproj_scalar_type type, cpy_array *out)
{
    memset(out, 0, sizeof *out);
    PyObject *shape = components ? Py_BuildValue("(nI)", (Py_ssize_t)count, components)
                                 : Py_BuildValue("(n)", (Py_ssize_t)count);
    if (!shape)
        return -1;
    PyObject *a = new_numpy(shape, scalar_dtype(type));
    Py_DECREF(shape);
    if (!a)
        return -1;
    int r = cpy_array_get(a, "result", true, count, components, 1u << type, out);
    Py_DECREF(a);
    out->made = r == 0;
    return r;
}

PyObject *cpy_array_result(const cpy_array *a, const cpy_array *like)
{
    if (!a)
        return Py_NewRef(Py_None);
    if (!a->made || !like || !like->shaped)
        return Py_NewRef(a->owner);
    int n = like->lead_ndim + a->buf.ndim - 1;
    PyObject *shape = PyTuple_New(n);
    if (!shape)
        return NULL;
    for (int d = 0; d < like->lead_ndim; d++)
        PyTuple_SET_ITEM(shape, d, PyLong_FromSsize_t(like->lead[d]));
    for (int d = like->lead_ndim; d < n; d++)
        PyTuple_SET_ITEM(shape, d, PyLong_FromSsize_t(a->buf.shape[d - like->lead_ndim + 1]));
    PyObject *r = PyObject_CallMethod(a->owner, "reshape", "(O)", shape);
    Py_DECREF(shape);
    return r;
}

/* The lowest and one past the highest byte an array touches. */
static void extent(const cpy_array *a, uintptr_t *lo, uintptr_t *hi)
{
    uintptr_t base = (uintptr_t)a->buf.buf;
    *lo = *hi = base;
    if (a->count == 0)
        return;
    Py_ssize_t d[2] = {a->row_stride * (Py_ssize_t)(a->count - 1),
                       a->item_stride * (Py_ssize_t)(a->components - 1)};
    intptr_t low = 0, high = 0;
    for (int i = 0; i < 2; i++) {
        if (d[i] < 0)
            low += d[i];
        else
            high += d[i];
    }
    *lo = base + (uintptr_t)low;
    *hi = base + (uintptr_t)high + a->itemsize;
}

static bool meet(const cpy_array *a, const cpy_array *b)
{
    uintptr_t alo, ahi, blo, bhi;
    extent(a, &alo, &ahi);
    extent(b, &blo, &bhi);
    return a->count && b->count && alo < bhi && blo < ahi;
}

int cpy_arrays_disjoint(cpy_array *const *inputs, size_t n_in, cpy_array *const *outputs,
                        size_t n_out)
{
    for (size_t o = 0; o < n_out; o++) {
        if (!outputs[o])
            continue;
        for (size_t i = 0; i < n_in; i++)
            if (inputs[i] && meet(outputs[o], inputs[i])) {
                cpy_raise_msg(CAMPROJ_ERROR_BUFFER_OVERLAP,
                              "output %zu shares memory with input %zu: camproj reads every input "
                              "before writing", o, i);
                return -1;
            }
        for (size_t p = o + 1; p < n_out; p++)
            if (outputs[p] && meet(outputs[o], outputs[p])) {
                cpy_raise_msg(CAMPROJ_ERROR_BUFFER_OVERLAP, "outputs %zu and %zu share memory", o, p);
                return -1;
            }
    }
    return 0;
}

camproj_input_view cpy_input_view(const cpy_array *a)
{
    camproj_input_view v = {0};
    if (!a)
        return v;
    v.data = a->buf.buf;
    v.count = a->count;
    v.stride = a->count > 1 ? (size_t)a->row_stride : a->components * a->itemsize;
    v.type = a->type;
    return v;
}

camproj_output_view cpy_output_view(const cpy_array *a)
{
    camproj_output_view v = {0};
    if (!a)
        return v;
    v.data = a->buf.buf;
    v.count = a->count;
    v.stride = a->count > 1 ? (size_t)a->row_stride : a->components * a->itemsize;
    v.type = a->type;
    return v;
}

static const char *row_address(const cpy_array *a, size_t row)
{
    return (const char *)a->buf.buf + (Py_ssize_t)row * a->row_stride;
}

static void gather(const cpy_array *a, size_t first, size_t rows, char *dst)
{
    for (size_t r = 0; r < rows; r++) {
        const char *src = row_address(a, first + r);
        for (unsigned c = 0; c < a->components; c++)
            memcpy(dst + (r * a->components + c) * a->itemsize, src + c * a->item_stride,
                   a->itemsize);
    }
}

static void scatter(const cpy_array *a, size_t first, size_t rows, const char *src)
{
    for (size_t r = 0; r < rows; r++) {
        char *dst = (char *)row_address(a, first + r);
        for (unsigned c = 0; c < a->components; c++)
            memcpy(dst + c * a->item_stride, src + (r * a->components + c) * a->itemsize,
                   a->itemsize);
    }
}

camproj_status cpy_run_points(cpy_point_op fn, void *op, size_t count, cpy_array *const *in,
                              size_t n_in, cpy_array *const *out, size_t n_out,
                              camproj_point_counts *counts)
{
    camproj_input_view iv[CPY_MAX_IN] = {{0}};
    camproj_output_view ov[CPY_MAX_OUT] = {{0}};
    bool direct = true;
    for (size_t i = 0; i < n_in; i++)
        direct &= !in[i] || in[i]->direct;
    for (size_t o = 0; o < n_out; o++)
        direct &= !out[o] || out[o]->direct;
    memset(counts, 0, sizeof *counts);
    if (direct) {
        for (size_t i = 0; i < n_in; i++)
            iv[i] = cpy_input_view(in[i]);
        for (size_t o = 0; o < n_out; o++)
            ov[o] = cpy_output_view(out[o]);
        return fn(op, iv, ov, counts);
    }
    /* One packed buffer per streamed array, CHUNK_ROWS rows each. */
    char *scratch[CPY_MAX_IN + CPY_MAX_OUT] = {0};
    camproj_status s = CAMPROJ_OK;
    size_t rows_max = count < CHUNK_ROWS ? count : CHUNK_ROWS;
    for (size_t k = 0; k < n_in + n_out; k++) {
        const cpy_array *a = k < n_in ? in[k] : out[k - n_in];
        if (a && !a->direct && !(scratch[k] = PyMem_RawMalloc(rows_max * a->components * a->itemsize + 1))) {
            cpy_binding_error = "no memory for the packed rows of a streamed array";
            s = CAMPROJ_ERROR_OUT_OF_MEMORY;
        }
    }
    for (size_t first = 0; s == CAMPROJ_OK && first < count; first += CHUNK_ROWS) {
        size_t rows = count - first < CHUNK_ROWS ? count - first : CHUNK_ROWS;
        for (size_t i = 0; i < n_in; i++) {
            if (!in[i])
                continue;
            size_t packed = in[i]->components * in[i]->itemsize;
            iv[i] = (camproj_input_view){row_address(in[i], first), rows,
                                         in[i]->direct ? (rows > 1 ? (size_t)in[i]->row_stride : packed) : packed,
                                         in[i]->type};
            if (!in[i]->direct) {
                gather(in[i], first, rows, scratch[i]);
                iv[i].data = scratch[i];
            }
        }
        for (size_t o = 0; o < n_out; o++) {
            if (!out[o])
                continue;
            size_t packed = out[o]->components * out[o]->itemsize;
            ov[o] = (camproj_output_view){(void *)row_address(out[o], first), rows,
                                          out[o]->direct ? (rows > 1 ? (size_t)out[o]->row_stride : packed) : packed,
                                          out[o]->type};
            if (!out[o]->direct)
                ov[o].data = scratch[n_in + o];
        }
        camproj_point_counts c;
        s = fn(op, iv, ov, &c);
        if (s != CAMPROJ_OK)
            break;
        cpy_counts_add(counts, &c);
        for (size_t o = 0; o < n_out; o++)
            if (out[o] && !out[o]->direct)
                scatter(out[o], first, rows, scratch[n_in + o]);
    }
    for (size_t k = 0; k < n_in + n_out; k++)
        PyMem_RawFree(scratch[k]);
    return s;
}

/* ---- images ---- */

static int pixel_of(const Py_buffer *b, camproj_pixel_type *out)
{
    char c = format_code(b);
    if (c == 'B' && b->itemsize == 1)
        *out = CAMPROJ_PIXEL_U8;
    else if (c == 'H' && b->itemsize == 2)
        *out = CAMPROJ_PIXEL_U16;
    else if (c == 'f' && b->itemsize == 4)
        *out = CAMPROJ_PIXEL_F32;
    else if ((c == 'I' || c == 'L') && b->itemsize == 4)
        *out = CAMPROJ_PIXEL_U32;
    else
        return -1;
    return 0;
}

const char *cpy_pixel_dtype(camproj_pixel_type t)
{
    switch (t) {
    case CAMPROJ_PIXEL_U8: return "uint8";
    case CAMPROJ_PIXEL_U16: return "uint16";
    case CAMPROJ_PIXEL_F32: return "float32";
    case CAMPROJ_PIXEL_U32: return "uint32";
    }
    return "?";
}

static const char *pixel_types_text(unsigned types)
{
    return types & (1u << CAMPROJ_PIXEL_U32) ? "uint8, uint16, float32 or uint32"
           : types == (1u << CAMPROJ_PIXEL_F32) ? "float32"
                                                : "uint8, uint16 or float32";
}

int cpy_image_get(PyObject *obj, const char *arg, bool writable, unsigned types, cpy_image *out)
{
    memset(out, 0, sizeof *out);
    if (acquire(obj, arg, writable, &out->buf) < 0)
        return -1;
    out->held = true;
    Py_buffer *b = &out->buf;
    camproj_pixel_type t;
    if (pixel_of(b, &t) < 0 || !(types & (1u << t))) {
        PyErr_Format(PyExc_TypeError, "%s must be %s, not %s", arg, pixel_types_text(types),
                     format_name(b));
        goto fail;
    }
    if (b->ndim != 2 && b->ndim != 3) {
        PyErr_Format(PyExc_ValueError, "%s must have shape (height, width) or (height, width, channels), not %d dimensions",
                     arg, b->ndim);
        goto fail;
    }
    Py_ssize_t channels = b->ndim == 3 ? b->shape[2] : 1;
    if (channels < 1 || channels > 4) {
        PyErr_Format(PyExc_ValueError, "%s has %zd channels; 1 to 4 are supported", arg, channels);
        goto fail;
    }
    if (b->shape[0] > UINT32_MAX || b->shape[1] > UINT32_MAX) {
        PyErr_Format(PyExc_ValueError, "%s is %zd x %zd pixels, more than 2^32 - 1 a side", arg,
                     b->shape[1], b->shape[0]);
        goto fail;
    }
    bool channels_adjacent = channels == 1 || b->strides[2] == b->itemsize;
    bool pixels_adjacent = b->shape[1] <= 1 || b->strides[1] == channels * b->itemsize;
    bool rows_forward = b->shape[0] <= 1 || b->strides[0] >= b->shape[1] * channels * b->itemsize;
    if (!channels_adjacent || !pixels_adjacent || !rows_forward) {
        PyErr_Format(PyExc_ValueError,
                     "%s must hold its pixels and channels adjacent and its rows in order (a C-ordered "
                     "array or a slice of rows and columns of one); use numpy.ascontiguousarray",
                     arg);
        goto fail;
    }
    out->view = (camproj_image_view){b->buf, (uint32_t)b->shape[1], (uint32_t)b->shape[0],
                                     b->shape[0] > 1 ? (size_t)b->strides[0]
                                                     : (size_t)(b->shape[1] * channels * b->itemsize),
                                     (unsigned)channels, t};
    return 0;
fail:
    PyBuffer_Release(&out->buf);
    out->held = false;
    return -1;
}

void cpy_image_release(cpy_image *im)
{
    if (im->held)
        PyBuffer_Release(&im->buf);
    im->held = false;
}

int cpy_image_new(uint32_t width, uint32_t height, unsigned channels, camproj_pixel_type type,
                  PyObject **array, cpy_image *out)
{
    PyObject *shape = channels > 1 ? Py_BuildValue("(IIi)", height, width, (int)channels)
                                   : Py_BuildValue("(II)", height, width);
    if (!shape)
        return -1;
    *array = new_numpy(shape, cpy_pixel_dtype(type));
    Py_DECREF(shape);
    if (!*array)
        return -1;
    if (cpy_image_get(*array, "result", true, 1u << type, out) < 0) {
        Py_CLEAR(*array);
        return -1;
    }
    return 0;
}

/* numpy's dtype objects, type objects (numpy.float32) and names all have a str() or a
 * `name` numpy recognises; read the name. */
static int dtype_name(PyObject *dtype, const char *arg, char *out, size_t size)
{
    PyObject *name = NULL;
    if (PyUnicode_Check(dtype)) {
        name = Py_NewRef(dtype);
    } else {
        if (numpy_ready() < 0)
            return -1;
        PyObject *np = PyImport_ImportModule("numpy");
        PyObject *d = np ? PyObject_CallMethod(np, "dtype", "(O)", dtype) : NULL;
        Py_XDECREF(np);
        if (!d) {
            PyErr_Clear();
            PyErr_Format(PyExc_TypeError, "%s must be a numpy dtype or its name", arg);
            return -1;
        }
        name = PyObject_GetAttrString(d, "name");
        Py_DECREF(d);
        if (!name)
            return -1;
    }
    const char *s = PyUnicode_AsUTF8(name);
    if (!s) {
        Py_DECREF(name);
        return -1;
    }
    snprintf(out, size, "%s", s);
    Py_DECREF(name);
    return 0;
}

int cpy_pixel_type_from(PyObject *dtype, const char *arg, camproj_pixel_type *out)
{
    char name[32];
    if (dtype_name(dtype, arg, name, sizeof name) < 0)
        return -1;
    if (strcmp(name, "uint8") == 0)
        *out = CAMPROJ_PIXEL_U8;
    else if (strcmp(name, "uint16") == 0)
        *out = CAMPROJ_PIXEL_U16;
    else if (strcmp(name, "float32") == 0)
        *out = CAMPROJ_PIXEL_F32;
    else {
        PyErr_Format(PyExc_TypeError, "%s must be uint8, uint16 or float32, not %s", arg, name);
        return -1;
    }
    return 0;
}

int cpy_scalar_type_from(PyObject *dtype, const char *arg, camproj_scalar_type *out)
{
    char name[32];
    if (dtype_name(dtype, arg, name, sizeof name) < 0)
        return -1;
    if (strcmp(name, "float32") == 0)
        *out = CAMPROJ_SCALAR_FLOAT32;
    else if (strcmp(name, "float64") == 0)
        *out = CAMPROJ_SCALAR_FLOAT64;
    else {
        PyErr_Format(PyExc_TypeError, "%s must be float32 or float64, not %s", arg, name);
        return -1;
    }
    return 0;
}

int cpy_matrix(PyObject *obj, const char *arg, int rows, int cols, double *out)
{
    /* Any nested sequence or array: numpy.asarray(obj, float64) and its buffer. */
    if (numpy_ready() < 0)
        return -1;
    PyObject *np = PyImport_ImportModule("numpy");
    PyObject *a = np ? PyObject_CallMethod(np, "asarray", "(Os)", obj, "float64") : NULL;
    Py_XDECREF(np);
    if (!a) {
        PyErr_Clear();
        if (cols)
            PyErr_Format(PyExc_TypeError, "%s must be a %dx%d matrix of numbers, not %.80s", arg,
                         rows, cols, Py_TYPE(obj)->tp_name);
        else
            PyErr_Format(PyExc_TypeError, "%s must be a sequence of %d numbers, not %.80s", arg,
                         rows, Py_TYPE(obj)->tp_name);
        return -1;
    }
    Py_buffer b;
    if (PyObject_GetBuffer(a, &b, PyBUF_RECORDS_RO) < 0) {
        Py_DECREF(a);
        return -1;
    }
    Py_ssize_t n = (Py_ssize_t)rows * (cols ? cols : 1);
    bool ok = cols ? ((b.ndim == 2 && b.shape[0] == rows && b.shape[1] == cols) ||
                      (rows == 1 && b.ndim == 1 && b.shape[0] == cols))
                   : ((b.ndim == 1 && b.shape[0] == rows) ||
                      (b.ndim == 2 && b.shape[0] * b.shape[1] == rows &&
                       (b.shape[0] == 1 || b.shape[1] == 1)));
    if (!ok) {
        if (cols)
            PyErr_Format(PyExc_ValueError, "%s must have shape (%d, %d)", arg, rows, cols);
        else
            PyErr_Format(PyExc_ValueError, "%s must have %d elements", arg, rows);
        PyBuffer_Release(&b);
        Py_DECREF(a);
        return -1;
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        Py_ssize_t offset;
        if (b.ndim == 1)
            offset = i * b.strides[0];
        else if (cols)
            offset = (i / cols) * b.strides[0] + (i % cols) * b.strides[1];
        else
            offset = b.shape[0] == 1 ? i * b.strides[1] : i * b.strides[0];
        memcpy(&out[i], (const char *)b.buf + offset, sizeof(double));
    }
    PyBuffer_Release(&b);
    Py_DECREF(a);
    return 0;
}

PyObject *cpy_matrix_new(const double *v, int rows, int cols)
{
    PyObject *shape = cols ? Py_BuildValue("(ii)", rows, cols) : Py_BuildValue("(i)", rows);
    if (!shape)
        return NULL;
    PyObject *a = new_numpy(shape, "float64");
    Py_DECREF(shape);
    if (!a)
        return NULL;
    Py_buffer b;
    if (PyObject_GetBuffer(a, &b, PyBUF_C_CONTIGUOUS | PyBUF_WRITABLE) < 0) {
        Py_DECREF(a);
        return NULL;
    }
    memcpy(b.buf, v, sizeof(double) * (size_t)rows * (size_t)(cols ? cols : 1));
    PyBuffer_Release(&b);
    return a;
}
