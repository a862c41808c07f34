/* Camera.render_depth: a z-buffered depth image (and optionally the winning point's index
 * and the hit count per pixel) of points or ResidentPoints. One call renders the whole
 * cloud, so a layout the library cannot read in place is packed once (the copy is the
 * size of the points; C-ordered and row-sliced arrays are read in place). */
#include <string.h>

#include "camproj_python.h"


PyObject *cpy_camera_render_depth(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"points", "size", "dtype", "measure", "min_depth", "max_depth",
                            "splat_radius", "units_per_metre", "empty_value", "index",
                            "hits", "out", "ctx", NULL};
    PyObject *points, *size = Py_None, *dtype = Py_None, *measure = Py_None, *out = Py_None,
                      *ctx = Py_None;
    camproj_depth_options o = camproj_depth_options_default();
    unsigned radius = 0;
    int want_index = 0, want_hits = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|O$OOddIddppOO:render_depth", names, &points, &size,
                                     &dtype, &measure, &o.min_depth, &o.max_depth, &radius,
                                     &o.units_per_metre, &o.empty_value, &want_index, &want_hits,
                                     &out, &ctx))
        return NULL;
    o.splat_radius = radius;
    int m = cpy_parse_choice(measure, "measure", cpy_depth_measure_names.names, 0);
    if (m < 0)
        return NULL;
    o.measure = (camproj_depth_measure)m;
    const camproj_camera *cam = &((cpy_camera *)self)->cam;
    camproj_pixel_type type = CAMPROJ_PIXEL_F32;
    if (dtype != Py_None && cpy_pixel_type_from(dtype, "dtype", &type) < 0)
        return NULL;
    if (type == CAMPROJ_PIXEL_U8) {
        PyErr_SetString(PyExc_TypeError, "dtype must be float32 or uint16");
        return NULL;
    }
    uint32_t w = cam->image_width, h = cam->image_height;
    if (size != Py_None && cpy_size_from(size, &w, &h) < 0)
        return NULL;
    if (!w || !h) {
        PyErr_SetString(PyExc_ValueError, "size is needed: the camera has no image size");
        return NULL;
    }
    cpy_context *c = cpy_context_use(ctx);
    if (!c)
        return NULL;
    PyObject *objs[3] = {NULL, NULL, NULL}, *result = NULL;
    cpy_image im[3];
    memset(im, 0, sizeof im);
    cpy_array pts = {0};
    void *packed = NULL;
    camproj_input_view view = {0};
    cpy_resident *res = NULL;
    const camproj_resident_points *rp = NULL;
    if (PyObject_TypeCheck(points, cpy_resident_type)) {
        if (!(rp = cpy_resident_begin((cpy_resident *)points, c)))
            goto done;
        res = (cpy_resident *)points;
    } else {
        if (cpy_array_get(points, "points", false, SIZE_MAX, 3,
                          (1u << CAMPROJ_SCALAR_FLOAT32) | (1u << CAMPROJ_SCALAR_FLOAT64), &pts) < 0)
            goto done;
        if (cpy_array_whole_view(&pts, &packed, &view) < 0)
            goto done;
    }
    const camproj_pixel_type types[3] = {type, CAMPROJ_PIXEL_U32, CAMPROJ_PIXEL_U32};
    const bool wanted[3] = {true, want_index != 0, want_hits != 0};
    PyObject *given[3] = {NULL, NULL, NULL};
    if (out != Py_None && cpy_out_items(out, 1, 3, "(depth[, index[, hits]])", given) < 0)
        goto done;
    for (int k = 0; k < 3; k++) {
        static const char *const arg[3] = {"out[0] (depth)", "out[1] (index)", "out[2] (hits)"};
        if (given[k] && given[k] != Py_None) {
            objs[k] = Py_NewRef(given[k]);
            if (cpy_image_get(given[k], arg[k], true, 1u << types[k], &im[k]) < 0)
                goto done;
            if (im[k].view.width != w || im[k].view.height != h || im[k].view.channels != 1) {
                PyErr_Format(PyExc_ValueError, "%s must be (%u, %u)", arg[k], h, w);
                goto done;
            }
        } else if (wanted[k] && cpy_image_new(w, h, 1, types[k], &objs[k], &im[k]) < 0) {
            goto done;
        }
    }
    camproj_depth_outputs dout;
    memset(&dout, 0, sizeof dout);
    dout.depth = im[0].view;
    if (im[1].held)
        dout.index = im[1].view;
    if (im[2].held)
        dout.hits = im[2].view;
    camproj_point_counts counts;
    camproj_status s;
    Py_BEGIN_ALLOW_THREADS
    s = rp ? camproj_render_depth_resident(c->ctx, cam, rp, &o, &dout, &counts)
            : camproj_render_depth(c->ctx, cam, &view, &o, &dout, &counts);
    Py_END_ALLOW_THREADS
    if (s != CAMPROJ_OK) {
        cpy_raise(s);
        goto done;
    }
    result = PyStructSequence_New(cpy_depth_result_type);
    PyObject *d = result ? cpy_counts_dict(&counts) : NULL;
    if (!d) {
        Py_CLEAR(result);
        goto done;
    }
    for (int k = 0; k < 3; k++)
        PyStructSequence_SET_ITEM(result, k, Py_NewRef(objs[k] ? objs[k] : Py_None));
    PyStructSequence_SET_ITEM(result, 3, d);
done:
    for (int k = 0; k < 3; k++) {
        cpy_image_release(&im[k]);
        Py_XDECREF(objs[k]);
    }
    cpy_array_release(&pts);
    PyMem_RawFree(packed);
    if (res)
        cpy_resident_end(res);
    cpy_context_done(c);
    return result;
}
