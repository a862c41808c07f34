/* camproj.ColorAccumulator: a camproj_color_accumulator over the caller's points (whose
 * buffer it holds while alive, so the array stays alive and unresizable: the library reads
 * the points at every add_view), with add_view releasing the GIL so that threads add views
 * at once, merge, result and stats. It keeps its context in use while alive. */
#include <math.h>
#include <string.h>

#include "camproj_python.h"

#define FLOATS ((1u << CAMPROJ_SCALAR_FLOAT32) | (1u << CAMPROJ_SCALAR_FLOAT64))
#define COLOR_IMAGES                                                                               \
    ((1u << CAMPROJ_PIXEL_U8) | (1u << CAMPROJ_PIXEL_U16) | (1u << CAMPROJ_PIXEL_F32))
#define DEPTH_IMAGES ((1u << CAMPROJ_PIXEL_F32) | (1u << CAMPROJ_PIXEL_U16))

typedef struct cpy_accumulator {
    PyObject_HEAD camproj_color_accumulator *acc;
    cpy_context *context; /* counted in its users while alive */
    cpy_array points, normals;
    void *packed_points, *packed_normals; /* copies of layouts the library cannot read */
    camproj_pixel_type type;
    unsigned channels;
    Py_ssize_t running; /* add_view calls in flight (counted with the GIL held) */
    bool closed;
    bool initialised;
} cpy_accumulator;

static PyTypeObject *accumulator_type, *result_type;

static void free_now(cpy_accumulator *a)
{
    if (a->acc) {
        camproj_color_accumulator *acc = a->acc;
        a->acc = NULL;
        Py_BEGIN_ALLOW_THREADS camproj_color_accumulator_destroy(acc);
        Py_END_ALLOW_THREADS
    }
    cpy_array_release(&a->points);
    cpy_array_release(&a->normals);
    PyMem_RawFree(a->packed_points);
    PyMem_RawFree(a->packed_normals);
    a->packed_points = a->packed_normals = NULL;
    if (a->context) {
        cpy_context *c = a->context;
        a->context = NULL;
        cpy_context_done(c);
    }
}

static int accumulator_init(PyObject *self, PyObject *args, PyObject *kw)
{
    cpy_accumulator *a = (cpy_accumulator *)self;
    static char *names[] = {"points",
                            "dtype",
                            "channels",
                            "choice",
                            "normals",
                            "interpolation",
                            "border",
                            "border_value",
                            "occlusion",
                            "tolerance",
                            "relative_tolerance",
                            "splat_radius",
                            "measure",
                            "tile_points",
                            "ctx",
                            NULL};
    PyObject *points, *dtype, *choice = Py_None, *normals = Py_None, *interp = Py_None,
                              *border = Py_None, *value = Py_None, *tolerance = Py_None,
                              *relative = Py_None, *measure = Py_None, *ctx = Py_None;
    unsigned channels, radius = 0;
    int occlusion = 1;
    Py_ssize_t tile_points = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OOI|$OOOOOpOOIOnO:ColorAccumulator", names, &points,
                                     &dtype, &channels, &choice, &normals, &interp, &border, &value,
                                     &occlusion, &tolerance, &relative, &radius, &measure,
                                     &tile_points, &ctx))
        return -1;
    if (a->initialised) {
        PyErr_SetString(PyExc_RuntimeError, "ColorAccumulator.__init__ called twice");
        return -1;
    }
    if (tile_points < 0) {
        PyErr_SetString(PyExc_ValueError, "tile_points must be >= 0");
        return -1;
    }
    camproj_color_accumulator_options o = camproj_color_accumulator_options_default();
    int ch = cpy_parse_choice(choice, "choice", cpy_view_choice_names.names, 0);
    int i = cpy_parse_choice(interp, "interpolation", cpy_interpolation_names.names, 0);
    int b = cpy_parse_choice(border, "border", cpy_border_names.names, 0);
    int m = cpy_parse_choice(measure, "measure", cpy_depth_measure_names.names, 0);
    if (ch < 0 || i < 0 || b < 0 || m < 0 ||
        cpy_optional_double(tolerance, &o.visibility.tolerance) < 0 ||
        cpy_optional_double(relative, &o.visibility.relative_tolerance) < 0)
        return -1;
    o.choice = (camproj_view_choice)ch;
    o.sampling.interpolation = (camproj_interpolation)i;
    o.sampling.border = (camproj_border)b;
    o.visibility.depth.measure = (camproj_depth_measure)m;
    o.visibility.depth.splat_radius = radius;
    o.no_occlusion = !occlusion;
    o.tile_points = (size_t)tile_points;
    if (value != Py_None) {
        double v = PyFloat_AsDouble(value);
        if (v == -1.0 && PyErr_Occurred())
            return -1;
        for (int c = 0; c < 4; c++)
            o.sampling.border_value[c] = v;
    }
    if (cpy_pixel_type_from(dtype, "dtype", &a->type) < 0)
        return -1;
    a->channels = channels;
    if (cpy_array_get(points, "points", false, SIZE_MAX, 3, FLOATS, &a->points) < 0)
        return -1;
    camproj_input_view pv, nv = {0};
    if (cpy_array_whole_view(&a->points, &a->packed_points, &pv) < 0)
        return -1;
    if (normals != Py_None) {
        if (cpy_array_get(normals, "normals", false, a->points.count, 3, FLOATS, &a->normals) < 0 ||
            cpy_array_whole_view(&a->normals, &a->packed_normals, &nv) < 0)
            return -1;
        o.normals = nv;
    }
    cpy_context *c = cpy_context_use(ctx);
    if (!c)
        return -1;
    camproj_color_accumulator *made = NULL;
    camproj_status s;
    Py_BEGIN_ALLOW_THREADS s =
        camproj_color_accumulator_create(c->ctx, &pv, a->type, channels, &o, &made);
    Py_END_ALLOW_THREADS if (s != CAMPROJ_OK)
    {
        cpy_context_done(c);
        cpy_raise(s);
        return -1;
    }
    a->acc = made;
    a->context = c;
    a->initialised = true;
    return 0;
}

static void accumulator_dealloc(PyObject *self)
{
    free_now((cpy_accumulator *)self);
    PyTypeObject *tp = Py_TYPE(self);
    tp->tp_free(self);
    Py_DECREF(tp);
}

/* The accumulator for a call, or NULL with ValueError. */
static cpy_accumulator *usable(PyObject *self)
{
    cpy_accumulator *a = (cpy_accumulator *)self;
    if (a->closed || !a->acc) {
        PyErr_SetString(PyExc_ValueError, a->closed ? "the accumulator is closed"
                                                    : "ColorAccumulator was not initialised");
        return NULL;
    }
    if (a->context->closed) {
        PyErr_SetString(PyExc_ValueError, "the context of the accumulator is closed");
        return NULL;
    }
    return a;
}

static PyObject *accumulator_add_view(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"view_index", "camera", "image", "depth", NULL};
    unsigned long index;
    PyObject *cam_obj, *image_obj, *depth_obj = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "kOO|O:add_view", names, &index, &cam_obj,
                                     &image_obj, &depth_obj))
        return NULL;
    cpy_accumulator *a = usable(self);
    if (!a)
        return NULL;
    if (index >= CAMPROJ_NO_VIEW) {
        PyErr_Format(PyExc_ValueError, "view_index %lu is not below %u", index, CAMPROJ_NO_VIEW);
        return NULL;
    }
    camproj_camera cam;
    if (cpy_camera_of(cam_obj, "camera", &cam) < 0)
        return NULL;
    cpy_image image = {0}, depth = {0};
    PyObject *result = NULL;
    if (cpy_image_get(image_obj, "image", false, COLOR_IMAGES, &image) < 0)
        goto done;
    if (depth_obj != Py_None && cpy_image_get(depth_obj, "depth", false, DEPTH_IMAGES, &depth) < 0)
        goto done;
    /* A close() from another thread meanwhile frees the accumulator when this call ends. */
    a->running++;
    Py_INCREF(self);
    camproj_status s;
    camproj_color_accumulator *acc = a->acc;
    Py_BEGIN_ALLOW_THREADS s = camproj_color_accumulator_add_view(
        acc, (uint32_t)index, &cam, &image.view, depth.held ? &depth.view : NULL);
    Py_END_ALLOW_THREADS if (--a->running == 0 && a->closed) free_now(a);
    Py_DECREF(self);
    result = s == CAMPROJ_OK ? Py_NewRef(Py_None) : cpy_raise(s);
done:
    cpy_image_release(&image);
    cpy_image_release(&depth);
    return result;
}

/* render_depth(camera, out=None) -> (depth, met): the view's depth image of the
 * accumulator's points, combined by the minimum into `out` (float32, NaN empty) or into a
 * new image of NaN. */
static PyObject *accumulator_render_depth(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"camera", "out", NULL};
    PyObject *cam_obj, *out_obj = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|$O:render_depth", names, &cam_obj, &out_obj))
        return NULL;
    cpy_accumulator *a = usable(self);
    if (!a)
        return NULL;
    camproj_camera cam;
    if (cpy_camera_of(cam_obj, "camera", &cam) < 0)
        return NULL;
    if (cam.image_width == 0) {
        PyErr_SetString(PyExc_ValueError, "camera has no image size: the depth image needs one");
        return NULL;
    }
    cpy_image depth = {0};
    PyObject *array = NULL;
    if (out_obj != Py_None) {
        if (cpy_image_get(out_obj, "out", true, 1u << CAMPROJ_PIXEL_F32, &depth) < 0)
            return NULL;
        array = Py_NewRef(out_obj);
    } else {
        if (cpy_image_new(cam.image_width, cam.image_height, 1, CAMPROJ_PIXEL_F32, &array,
                          &depth) < 0)
            return NULL;
        for (uint32_t y = 0; y < depth.view.height; y++) {
            float *row = (float *)(void *)((unsigned char *)depth.view.data + y * depth.view.stride);
            for (uint32_t x = 0; x < depth.view.width; x++)
                row[x] = NAN;
        }
    }
    a->running++;
    Py_INCREF(self);
    bool met = false;
    camproj_status s;
    camproj_color_accumulator *acc = a->acc;
    Py_BEGIN_ALLOW_THREADS s = camproj_color_accumulator_render_depth(acc, &cam, &depth.view, &met);
    Py_END_ALLOW_THREADS if (--a->running == 0 && a->closed) free_now(a);
    Py_DECREF(self);
    cpy_image_release(&depth);
    if (s != CAMPROJ_OK) {
        Py_DECREF(array);
        return cpy_raise(s);
    }
    PyObject *result = Py_BuildValue("(NO)", array, met ? Py_True : Py_False);
    return result;
}

static PyObject *accumulator_merge(PyObject *self, PyObject *other)
{
    cpy_accumulator *a = usable(self);
    if (!a)
        return NULL;
    if (!PyObject_TypeCheck(other, accumulator_type)) {
        PyErr_SetString(PyExc_TypeError, "merge takes a ColorAccumulator");
        return NULL;
    }
    cpy_accumulator *b = usable(other);
    if (!b)
        return NULL;
    if (b->running > 0) {
        PyErr_SetString(PyExc_RuntimeError, "views are being added to the other accumulator");
        return NULL;
    }
    camproj_status s;
    Py_BEGIN_ALLOW_THREADS s = camproj_color_accumulator_merge(a->acc, b->acc);
    Py_END_ALLOW_THREADS return s == CAMPROJ_OK ? Py_NewRef(Py_None) : cpy_raise(s);
}

static PyObject *accumulator_result(PyObject *self, PyObject *unused)
{
    cpy_accumulator *a = usable(self);
    if (!a)
        return NULL;
    if (a->running > 0) {
        PyErr_SetString(PyExc_RuntimeError, "views are being added: read the result after them");
        return NULL;
    }
    const size_t n = a->points.count;
    cpy_array status = {0};
    PyObject *result = NULL;
    /* The colours as (n, channels) of the image's dtype, the views and counts as uint32. */
    PyObject *np = PyImport_ImportModule("numpy");
    PyObject *colors = np ? PyObject_CallMethod(np, "zeros", "((nI)s)", (Py_ssize_t)n, a->channels,
                                                cpy_pixel_dtype(a->type))
                          : NULL;
    PyObject *view_arr =
        colors ? PyObject_CallMethod(np, "zeros", "(ns)", (Py_ssize_t)n, "uint32") : NULL;
    PyObject *seen_arr =
        view_arr ? PyObject_CallMethod(np, "zeros", "(ns)", (Py_ssize_t)n, "uint32") : NULL;
    Py_XDECREF(np);
    Py_buffer cb = {0}, vb = {0}, sb = {0};
    bool held = false;
    if (!seen_arr)
        goto done;
    if (PyObject_GetBuffer(colors, &cb, PyBUF_WRITABLE | PyBUF_C_CONTIGUOUS) < 0)
        goto done;
    if (PyObject_GetBuffer(view_arr, &vb, PyBUF_WRITABLE | PyBUF_C_CONTIGUOUS) < 0) {
        PyBuffer_Release(&cb);
        goto done;
    }
    if (PyObject_GetBuffer(seen_arr, &sb, PyBUF_WRITABLE | PyBUF_C_CONTIGUOUS) < 0) {
        PyBuffer_Release(&cb);
        PyBuffer_Release(&vb);
        goto done;
    }
    held = true;
    if (cpy_array_new(n, 0, CAMPROJ_SCALAR_UINT8, &status) < 0)
        goto done;
    camproj_color_accumulator_outputs o;
    memset(&o, 0, sizeof o);
    o.values = n ? cb.buf : NULL;
    o.count = n;
    o.stride = a->channels * (a->type == CAMPROJ_PIXEL_U8    ? 1u
                              : a->type == CAMPROJ_PIXEL_U16 ? 2u
                                                             : 4u);
    o.views = n ? vb.buf : NULL;
    o.view_counts = n ? sb.buf : NULL;
    o.status = cpy_output_view(&status);
    camproj_point_counts counts;
    camproj_status s;
    Py_BEGIN_ALLOW_THREADS s = camproj_color_accumulator_get_result(a->acc, &o, &counts);
    Py_END_ALLOW_THREADS if (s != CAMPROJ_OK)
    {
        cpy_raise(s);
        goto done;
    }
    PyObject *d = cpy_counts_dict(&counts);
    result = d ? PyStructSequence_New(result_type) : NULL;
    if (!result) {
        Py_XDECREF(d);
        goto done;
    }
    PyStructSequence_SET_ITEM(result, 0, Py_NewRef(colors));
    PyStructSequence_SET_ITEM(result, 1, Py_NewRef(view_arr));
    PyStructSequence_SET_ITEM(result, 2, Py_NewRef(seen_arr));
    PyStructSequence_SET_ITEM(result, 3, Py_NewRef(status.owner));
    PyStructSequence_SET_ITEM(result, 4, d);
done:
    if (held) {
        PyBuffer_Release(&cb);
        PyBuffer_Release(&vb);
        PyBuffer_Release(&sb);
    }
    cpy_array_release(&status);
    Py_XDECREF(colors);
    Py_XDECREF(view_arr);
    Py_XDECREF(seen_arr);
    return result;
}

static PyObject *accumulator_stats(PyObject *self, PyObject *unused)
{
    cpy_accumulator *a = usable(self);
    if (!a)
        return NULL;
    camproj_color_accumulator_stats st;
    camproj_status s = camproj_color_accumulator_get_stats(a->acc, &st);
    if (s != CAMPROJ_OK)
        return cpy_raise(s);
    return Py_BuildValue("{snsnsnsn}", "views", (Py_ssize_t)st.views, "tiles_tested",
                         (Py_ssize_t)st.tiles_tested, "tiles_skipped", (Py_ssize_t)st.tiles_skipped,
                         "points_tested", (Py_ssize_t)st.points_tested);
}

static PyObject *accumulator_close(PyObject *self, PyObject *unused)
{
    cpy_accumulator *a = (cpy_accumulator *)self;
    a->closed = true;
    if (a->running == 0)
        free_now(a);
    Py_RETURN_NONE;
}

static PyObject *accumulator_enter(PyObject *self, PyObject *unused)
{
    return Py_NewRef(self);
}

static PyObject *accumulator_exit(PyObject *self, PyObject *args)
{
    return accumulator_close(self, NULL);
}

PyObject *cpy_camera_may_see_box(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"lo", "hi", "margin", NULL};
    PyObject *lo_obj, *hi_obj;
    double margin = 0.0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OO|d:may_see_box", names, &lo_obj, &hi_obj,
                                     &margin))
        return NULL;
    camproj_vec3 lo, hi;
    if (cpy_matrix(lo_obj, "lo", 3, 0, &lo.x) < 0 || cpy_matrix(hi_obj, "hi", 3, 0, &hi.x) < 0)
        return NULL;
    bool may = false;
    camproj_status s = camproj_camera_may_see_box(&((cpy_camera *)self)->cam, lo, hi, margin, &may);
    if (s != CAMPROJ_OK)
        return cpy_raise(s);
    return PyBool_FromLong(may);
}

static PyMethodDef accumulator_methods[] = {
    {"add_view", (PyCFunction)(void (*)(void))accumulator_add_view, METH_VARARGS | METH_KEYWORDS,
     "add_view(view_index, camera, image, depth=None)\n--\n\n"
     "Adds a view: camera (with an image size) and its photograph (h, w[, c]) of the "
     "accumulator's dtype and channels; view_index any integer below 2**32 - 1, each at most "
     "once. depth: the (h, w) float32 or uint16 depth image to test occlusion against, or "
     "None to render it from the points. The GIL is released: threads may add views at "
     "once."},
    {"render_depth", (PyCFunction)(void (*)(void))accumulator_render_depth,
     METH_VARARGS | METH_KEYWORDS,
     "render_depth(camera, *, out=None)\n--\n\n"
     "(depth, met): the view's depth image of the points (float32, NaN where none), "
     "combined by the minimum into `out` when given (start it from NaN), and whether any tile "
     "met the view. Accumulators over parts of a cloud rendered into one image give the whole "
     "cloud's, which add_view(depth=) takes for each part."},
    {"merge", accumulator_merge, METH_O,
     "merge(other)\n--\n\nAdds the views of another accumulator of the same cloud size, "
     "dtype, channels and choice (none of them already here)."},
    {"result", accumulator_result, METH_NOARGS,
     "result()\n--\n\nColorViewsResult(colors (n, c) of the dtype, zeros or NaN where no "
     "view coloured the point; views (n,) uint32, the chosen view, 2**32 - 1 where none; "
     "view_counts (n,) uint32, the views that saw it; status (n,) uint8: OK, OCCLUDED, "
     "OUTSIDE_IMAGE or NONFINITE; counts)."},
    {"stats", accumulator_stats, METH_NOARGS,
     "stats()\n--\n\n{'views', 'tiles_tested', 'tiles_skipped', 'points_tested'}: what the "
     "views cost so far."},
    {"close", accumulator_close, METH_NOARGS,
     "close()\n--\n\nFrees the accumulator (after calls running in other threads), the "
     "points' buffer and the context."},
    {"__enter__", accumulator_enter, METH_NOARGS, NULL},
    {"__exit__", accumulator_exit, METH_VARARGS, NULL},
    {NULL},
};

static PyType_Slot accumulator_slots[] = {
    {Py_tp_doc,
     "ColorAccumulator(points, dtype, channels, *, choice='nearest', normals=None, "
     "interpolation='bilinear', border='constant', border_value=None, occlusion=True, "
     "tolerance=None, relative_tolerance=None, splat_radius=0, measure='z', tile_points=0, "
     "ctx=None)\n--\n\n"
     "The colour of each point of a cloud (n, 3) from many posed photographs of dtype "
     "(uint8, uint16, float32) with channels (1, 3, 4): each point takes it from the view "
     "that sees it best (choice, camproj.VIEW_CHOICES: 'nearest', 'central', 'mean' or "
     "'frontal', the last with normals (n, 3)), never from one that sees a surface in front "
     "of it (occlusion, with tolerance and relative_tolerance in world units and as a "
     "fraction, and depth images rendered with splat_radius in measure). The same bytes "
     "whatever the order of the views, the threads or the merges. The points are read at "
     "every add_view: the accumulator holds their array. tile_points: points per tile (0: "
     "65536); clouds in spatial order make views cheaper. It keeps ctx in use while alive."},
    {Py_tp_init, accumulator_init},
    {Py_tp_new, PyType_GenericNew},
    {Py_tp_dealloc, accumulator_dealloc},
    {Py_tp_methods, accumulator_methods},
    {0, NULL},
};

int cpy_color_accumulator_init(PyObject *module)
{
    static PyType_Spec spec = {"camproj.ColorAccumulator", sizeof(cpy_accumulator), 0,
                               Py_TPFLAGS_DEFAULT, accumulator_slots};
    static PyStructSequence_Field fields[] = {
        {"colors", "(n, c) of the photographs' dtype: zeros (NaN for float32) where no view "
                   "coloured the point"},
        {"views", "(n,) uint32: the chosen view's index, 2**32 - 1 where none"},
        {"view_counts", "(n,) uint32: how many views saw the point"},
        {"status", "(n,) uint8: camproj.Status per point"},
        {"counts", "{Status: count} of the statuses that occurred"},
        {NULL, NULL}};
    static PyStructSequence_Desc desc = {"camproj.ColorViewsResult",
                                         "The colours of a cloud from many views.", fields, 4};
    accumulator_type = (PyTypeObject *)PyType_FromSpec(&spec);
    result_type = accumulator_type ? PyStructSequence_NewType(&desc) : NULL;
    if (!result_type ||
        PyModule_AddObjectRef(module, "ColorAccumulator", (PyObject *)accumulator_type) < 0)
        return -1;
    return PyModule_AddObjectRef(module, "ColorViewsResult", (PyObject *)result_type);
}
