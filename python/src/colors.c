/* Camera.sample_colors and Camera.visibility: points against an image, with the occlusion
 * test of a depth image (given, or rendered from the points). Both see the whole cloud at
 * once (the rendered depth image is the cloud's), so a layout the library cannot address
 * is packed once, as for depth images; C-ordered and row-sliced arrays are read in place. */
#include <string.h>

#include "camproj_python.h"


#define FLOATS ((1u << CAMPROJ_SCALAR_FLOAT32) | (1u << CAMPROJ_SCALAR_FLOAT64))
#define DEPTH_IMAGES ((1u << CAMPROJ_PIXEL_F32) | (1u << CAMPROJ_PIXEL_U16))

/* The points as one view: the array itself, or a packed copy (`*packed`). */
static int whole_points(PyObject *obj, cpy_array *a, void **packed, camproj_input_view *view)
{
    *packed = NULL;
    if (cpy_array_get(obj, "points", false, SIZE_MAX, 3, FLOATS, a) < 0)
        return -1;
    return cpy_array_whole_view(a, packed, view);
}

/* The occlusion options both calls share. */
static int visibility_options(PyObject *measure, PyObject *tolerance, PyObject *relative,
                              unsigned radius, camproj_visibility_options *o)
{
    *o = camproj_visibility_options_default();
    int m = cpy_parse_choice(measure, "measure", cpy_depth_measure_names.names, 0);
    if (m < 0)
        return -1;
    o->depth.measure = (camproj_depth_measure)m;
    o->depth.splat_radius = radius;
    if (cpy_optional_double(tolerance, &o->tolerance) < 0 ||
        cpy_optional_double(relative, &o->relative_tolerance) < 0)
        return -1;
    return 0;
}

/* A result struct sequence of `n` visible arrays and the counts. */
static PyObject *result_of(PyTypeObject *type, PyObject *const *items, int n,
                           const camproj_point_counts *counts)
{
    PyObject *r = PyStructSequence_New(type);
    PyObject *d = r ? cpy_counts_dict(counts) : NULL;
    if (!d) {
        Py_XDECREF(r);
        return NULL;
    }
    for (int k = 0; k < n; k++)
        PyStructSequence_SET_ITEM(r, k, Py_NewRef(items[k]));
    PyStructSequence_SET_ITEM(r, n, d);
    return r;
}

PyObject *cpy_camera_visibility(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"points", "depth", "tolerance", "relative_tolerance", "splat_radius",
                            "measure", "out", "ctx", NULL};
    PyObject *points, *depth_obj = Py_None, *measure = Py_None, *out = Py_None, *ctx = Py_None,
                      *tolerance = Py_None, *relative = Py_None;
    unsigned radius = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|O$OOIOOO:visibility", names, &points, &depth_obj,
                                     &tolerance, &relative, &radius, &measure, &out, &ctx))
        return NULL;
    camproj_visibility_options o;
    if (visibility_options(measure, tolerance, relative, radius, &o) < 0)
        return NULL;
    const camproj_camera *cam = &((cpy_camera *)self)->cam;
    cpy_context *c = cpy_context_use(ctx);
    if (!c)
        return NULL;
    cpy_array pts = {0}, st = {0};
    cpy_image depth = {0};
    void *packed = NULL;
    camproj_input_view view;
    PyObject *result = NULL;
    if (whole_points(points, &pts, &packed, &view) < 0)
        goto done;
    if (depth_obj != Py_None && cpy_image_get(depth_obj, "depth", false, DEPTH_IMAGES, &depth) < 0)
        goto done;
    if (out != Py_None ? cpy_array_get(out, "out", true, pts.count, 0, 1u << CAMPROJ_SCALAR_UINT8, &st) < 0
                       : cpy_array_new(pts.count, 0, CAMPROJ_SCALAR_UINT8, &st) < 0)
        goto done;
    if (!st.direct) {
        PyErr_SetString(PyExc_ValueError, "out must be a uint8 array with a positive stride");
        goto done;
    }
    cpy_array *ins[1] = {&pts}, *outs[1] = {&st};
    if (cpy_arrays_disjoint(ins, 1, outs, 1) < 0)
        goto done;
    camproj_output_view sv = cpy_output_view(&st);
    camproj_point_counts counts;
    camproj_status s;
    Py_BEGIN_ALLOW_THREADS
    s = camproj_point_visibility(c->ctx, cam, &view, depth.held ? &depth.view : NULL, &o, &sv, &counts);
    Py_END_ALLOW_THREADS
    if (s != CAMPROJ_OK) {
        cpy_raise(s);
        goto done;
    }
    PyObject *status_out = cpy_array_result(&st, &pts);
    if (status_out) {
        result = result_of(cpy_visibility_type, &status_out, 1, &counts);
        Py_DECREF(status_out);
    }
done:
    cpy_array_release(&pts);
    cpy_array_release(&st);
    cpy_image_release(&depth);
    PyMem_RawFree(packed);
    cpy_context_done(c);
    return result;
}

PyObject *cpy_camera_sample_colors(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"points", "image", "interpolation", "border", "border_value",
                            "occlusion_aware", "depth", "tolerance", "relative_tolerance",
                            "splat_radius", "measure", "out", "ctx", NULL};
    PyObject *points, *image_obj, *interp = Py_None, *border = Py_None, *value = Py_None,
                                  *depth_obj = Py_None, *measure = Py_None, *out = Py_None,
                                  *ctx = Py_None;
    int occlusion = 0;
    PyObject *tolerance = Py_None, *relative = Py_None;
    unsigned radius = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OO|$OOOpOOOIOOO:sample_colors", names, &points,
                                     &image_obj, &interp, &border, &value, &occlusion, &depth_obj,
                                     &tolerance, &relative, &radius, &measure, &out, &ctx))
        return NULL;
    camproj_color_options o = camproj_color_options_default();
    int i = cpy_parse_choice(interp, "interpolation", cpy_interpolation_names.names, 0);
    int b = cpy_parse_choice(border, "border", cpy_border_names.names, 0);
    if (i < 0 || b < 0 || visibility_options(measure, tolerance, relative, radius, &o.visibility) < 0)
        return NULL;
    o.sampling.interpolation = (camproj_interpolation)i;
    o.sampling.border = (camproj_border)b;
    if (value != Py_None) {
        double v = PyFloat_AsDouble(value);
        if (v == -1 && PyErr_Occurred())
            return NULL;
        for (int k = 0; k < 4; k++)
            o.sampling.border_value[k] = v;
    }
    o.occlusion_aware = occlusion != 0;
    const camproj_camera *cam = &((cpy_camera *)self)->cam;
    cpy_context *c = cpy_context_use(ctx);
    if (!c)
        return NULL;
    cpy_array pts = {0}, st = {0};
    cpy_image image = {0}, depth = {0}, colors = {0};
    void *packed = NULL;
    camproj_input_view view;
    PyObject *result = NULL, *colors_obj = NULL, *status_obj = NULL;
    const unsigned image_types = (1u << CAMPROJ_PIXEL_U8) | (1u << CAMPROJ_PIXEL_U16) | (1u << CAMPROJ_PIXEL_F32);
    if (whole_points(points, &pts, &packed, &view) < 0 ||
        cpy_image_get(image_obj, "image", false, image_types, &image) < 0)
        goto done;
    if (depth_obj != Py_None) {
        if (cpy_image_get(depth_obj, "depth", false, DEPTH_IMAGES, &depth) < 0)
            goto done;
        o.depth = &depth.view;
    }
    unsigned ch = image.view.channels;
    if (pts.count > UINT32_MAX) {
        PyErr_SetString(PyExc_ValueError, "sample_colors takes at most 2^32 - 1 points a call");
        goto done;
    }
    /* Colours as an (n, channels) array: an "image" `channels` wide and n high. */
    PyObject *given[2] = {NULL, NULL};
    if (out != Py_None && cpy_out_items(out, 2, 2, "(colors, status)", given) < 0)
        goto done;
    if (given[0] && given[0] != Py_None) {
        colors_obj = Py_NewRef(given[0]);
        if (cpy_image_get(given[0], "out[0] (colors)", true, 1u << image.view.type, &colors) < 0)
            goto done;
        if (colors.view.height != pts.count || colors.view.width != ch || colors.view.channels != 1) {
            PyErr_Format(PyExc_ValueError, "out[0] (colors) must be (%zu, %u) of the image's dtype", pts.count, ch);
            goto done;
        }
    } else if (cpy_image_new(ch, (uint32_t)pts.count, 1, image.view.type, &colors_obj, &colors) < 0) {
        goto done;
    }
    if (given[1] && given[1] != Py_None) {
        if (cpy_array_get(given[1], "out[1] (status)", true, pts.count, 0, 1u << CAMPROJ_SCALAR_UINT8, &st) < 0)
            goto done;
    } else if (cpy_array_new(pts.count, 0, CAMPROJ_SCALAR_UINT8, &st) < 0) {
        goto done;
    }
    if (!st.direct) {
        PyErr_SetString(PyExc_ValueError, "out[1] (status) must have a positive stride");
        goto done;
    }
    status_obj = Py_NewRef(st.owner);
    camproj_color_outputs co = {colors.view.data, pts.count, colors.view.stride, cpy_output_view(&st)};
    camproj_point_counts counts;
    camproj_status s;
    Py_BEGIN_ALLOW_THREADS
    s = camproj_sample_colors(c->ctx, cam, &view, &image.view, &o, &co, &counts);
    Py_END_ALLOW_THREADS
    if (s != CAMPROJ_OK) {
        cpy_raise(s);
        goto done;
    }
    PyObject *items[2] = {colors_obj, status_obj};
    result = result_of(cpy_colors_type, items, 2, &counts);
done:
    cpy_array_release(&pts);
    cpy_array_release(&st);
    cpy_image_release(&image);
    cpy_image_release(&depth);
    cpy_image_release(&colors);
    Py_XDECREF(colors_obj);
    Py_XDECREF(status_obj);
    PyMem_RawFree(packed);
    cpy_context_done(c);
    return result;
}
