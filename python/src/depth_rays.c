/* Depth images back to clouds: camproj.DepthRays (a camproj_depth_rays, the rays of every
 * pixel computed once per camera, which keeps its context in use while alive) and
 * Camera.depth_to_points (rays for one call). Results are image-shaped, as
 * cv2.rgbd.depthTo3d's: points (h, w, 3), status (h, w), colours (h, w[, c]). */
#include <string.h>

#include "camproj_python.h"

#define DEPTH_IMAGES ((1u << CAMPROJ_PIXEL_F32) | (1u << CAMPROJ_PIXEL_U16))
#define COLOR_IMAGES ((1u << CAMPROJ_PIXEL_U8) | (1u << CAMPROJ_PIXEL_U16) | (1u << CAMPROJ_PIXEL_F32))

typedef struct cpy_depth_rays {
    PyObject_HEAD
    camproj_depth_rays *rays;
    cpy_context *context; /* counted in its users while alive */
    Py_ssize_t running;   /* calls in flight (counted with the GIL held) */
    bool closed;
    bool initialised;
} cpy_depth_rays;

static PyTypeObject *rays_type, *cloud_type;

static int rays_options(PyObject *measure, PyObject *iterations, PyObject *tolerance,
                        camproj_depth_rays_options *o)
{
    *o = camproj_depth_rays_options_default();
    int m = cpy_parse_choice(measure, "measure", cpy_depth_measure_names.names, 0);
    if (m < 0)
        return -1;
    o->measure = (camproj_depth_measure)m;
    return cpy_criteria_from(iterations, tolerance, &o->solver);
}

static camproj_depth_rays *make_rays(cpy_context *c, const camproj_camera *cam,
                                     const camproj_depth_rays_options *o)
{
    camproj_depth_rays *made = NULL;
    camproj_status s;
    Py_BEGIN_ALLOW_THREADS
    s = camproj_depth_rays_create(c->ctx, cam, o, &made);
    Py_END_ALLOW_THREADS
    if (s != CAMPROJ_OK)
        cpy_raise(s);
    return made;
}

static void destroy_rays(camproj_depth_rays *r)
{
    Py_BEGIN_ALLOW_THREADS
    camproj_depth_rays_destroy(r);
    Py_END_ALLOW_THREADS
}

static int rays_init(PyObject *self, PyObject *args, PyObject *kw)
{
    cpy_depth_rays *r = (cpy_depth_rays *)self;
    static char *names[] = {"camera", "measure", "max_iterations", "tolerance", "ctx", NULL};
    PyObject *cam_obj, *measure = Py_None, *iterations = Py_None, *tolerance = Py_None, *ctx = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|$OOOO:DepthRays", names, &cam_obj, &measure,
                                     &iterations, &tolerance, &ctx))
        return -1;
    if (r->initialised) {
        PyErr_SetString(PyExc_RuntimeError, "DepthRays.__init__ called twice");
        return -1;
    }
    camproj_camera cam;
    camproj_depth_rays_options o;
    if (cpy_camera_of(cam_obj, "camera", &cam) < 0 || rays_options(measure, iterations, tolerance, &o) < 0)
        return -1;
    cpy_context *c = cpy_context_use(ctx);
    if (!c)
        return -1;
    camproj_depth_rays *made = make_rays(c, &cam, &o);
    if (!made) {
        cpy_context_done(c);
        return -1;
    }
    r->rays = made;
    r->context = c;
    r->initialised = true;
    return 0;
}

/* Frees the rays and lets the context go (no call is running). */
static void free_now(cpy_depth_rays *r)
{
    if (r->rays) {
        camproj_depth_rays *rays = r->rays;
        r->rays = NULL;
        destroy_rays(rays);
    }
    if (r->context) {
        cpy_context *c = r->context;
        r->context = NULL;
        cpy_context_done(c);
    }
}

static void rays_dealloc(PyObject *self)
{
    free_now((cpy_depth_rays *)self);
    PyTypeObject *tp = Py_TYPE(self);
    tp->tp_free(self);
    Py_DECREF(tp);
}

/* depth (and color) to a CloudResult through `rays`, on context `c`. */
static PyObject *to_points(cpy_context *c, const camproj_depth_rays *rays, PyObject *depth_obj,
                           PyObject *color_obj, PyObject *frame, double units, double empty,
                           PyObject *dtype)
{
    static const char *const frames[] = {"world", "camera", NULL};
    int f = cpy_parse_choice(frame, "frame", frames, 0);
    if (f < 0)
        return NULL;
    camproj_cloud_options o = camproj_cloud_options_default();
    o.frame = (camproj_cloud_frame)f;
    o.units_per_metre = units;
    o.empty_value = empty;
    camproj_scalar_type type = CAMPROJ_SCALAR_FLOAT32;
    if (dtype != Py_None && cpy_scalar_type_from(dtype, "dtype", &type) < 0)
        return NULL;
    if (type == CAMPROJ_SCALAR_UINT8) {
        PyErr_SetString(PyExc_TypeError, "dtype must be float32 or float64");
        return NULL;
    }
    uint32_t w, h;
    camproj_depth_rays_get_size(rays, &w, &h);
    cpy_image depth = {0}, color = {0}, colors = {0};
    cpy_array pts = {0}, st = {0};
    PyObject *colors_obj = NULL, *result = NULL;
    if (cpy_image_get(depth_obj, "depth", false, DEPTH_IMAGES, &depth) < 0)
        goto done;
    if (depth.view.channels != 1) {
        PyErr_SetString(PyExc_ValueError, "depth must have one channel: shape (h, w)");
        goto done;
    }
    if (color_obj != Py_None) {
        if (cpy_image_get(color_obj, "color", false, COLOR_IMAGES, &color) < 0)
            goto done;
        if (cpy_image_new(w, h, color.view.channels, color.view.type, &colors_obj, &colors) < 0)
            goto done;
    }
    size_t n = (size_t)w * h;
    if (cpy_array_new(n, 3, type, &pts) < 0 || cpy_array_new(n, 0, CAMPROJ_SCALAR_UINT8, &st) < 0)
        goto done;
    size_t pixel = colors.held ? colors.view.stride / (w ? w : 1) : 0;
    camproj_cloud_outputs out = {cpy_output_view(&pts), cpy_output_view(&st),
                                 colors.held ? colors.view.data : NULL, colors.held ? n : 0, pixel};
    camproj_point_counts counts;
    camproj_status s;
    Py_BEGIN_ALLOW_THREADS
    s = camproj_depth_to_points(c->ctx, rays, &depth.view, color.held ? &color.view : NULL, &o, &out,
                                &counts);
    Py_END_ALLOW_THREADS
    if (s != CAMPROJ_OK) {
        cpy_raise(s);
        goto done;
    }
    PyObject *p = PyObject_CallMethod(pts.owner, "reshape", "(IIi)", h, w, 3);
    PyObject *q = p ? PyObject_CallMethod(st.owner, "reshape", "(II)", h, w) : NULL;
    PyObject *d = q ? cpy_counts_dict(&counts) : NULL;
    result = d ? PyStructSequence_New(cloud_type) : NULL;
    if (!result) {
        Py_XDECREF(p);
        Py_XDECREF(q);
        Py_XDECREF(d);
        goto done;
    }
    PyStructSequence_SET_ITEM(result, 0, p);
    PyStructSequence_SET_ITEM(result, 1, q);
    PyStructSequence_SET_ITEM(result, 2, colors_obj ? Py_NewRef(colors_obj) : Py_NewRef(Py_None));
    PyStructSequence_SET_ITEM(result, 3, d);
done:
    cpy_image_release(&depth);
    cpy_image_release(&color);
    cpy_image_release(&colors);
    cpy_array_release(&pts);
    cpy_array_release(&st);
    Py_XDECREF(colors_obj);
    return result;
}

static char *to_points_names[] = {"depth", "color", "frame", "units_per_metre", "empty_value", "dtype", NULL};

static PyObject *rays_to_points(PyObject *self, PyObject *args, PyObject *kw)
{
    cpy_depth_rays *r = (cpy_depth_rays *)self;
    PyObject *depth, *color = Py_None, *frame = Py_None, *dtype = Py_None;
    double units = 0.0, empty = 0.0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|O$OddO:to_points", to_points_names, &depth, &color,
                                     &frame, &units, &empty, &dtype))
        return NULL;
    if (r->closed || !r->rays) {
        PyErr_SetString(PyExc_ValueError, r->closed ? "the depth rays are closed" : "DepthRays was not initialised");
        return NULL;
    }
    if (r->context->closed) {
        PyErr_SetString(PyExc_ValueError, "the context of the depth rays is closed");
        return NULL;
    }
    /* The rays are used on the context they were made on (their memory may be its); a
     * close() from another thread meanwhile frees them when this call ends. */
    r->running++;
    Py_INCREF(self);
    PyObject *result = to_points(r->context, r->rays, depth, color, frame, units, empty, dtype);
    if (--r->running == 0 && r->closed)
        free_now(r);
    Py_DECREF(self);
    return result;
}

static PyObject *rays_close(PyObject *self, PyObject *unused)
{
    cpy_depth_rays *r = (cpy_depth_rays *)self;
    r->closed = true;
    if (r->running == 0)
        free_now(r);
    Py_RETURN_NONE;
}

static PyObject *rays_enter(PyObject *self, PyObject *unused)
{
    return Py_NewRef(self);
}

static PyObject *rays_exit(PyObject *self, PyObject *args)
{
    return rays_close(self, NULL);
}

static PyObject *rays_size(PyObject *self, void *unused)
{
    cpy_depth_rays *r = (cpy_depth_rays *)self;
    uint32_t w, h;
    camproj_depth_rays_get_size(r->rays, &w, &h); /* 0 x 0 once closed */
    return Py_BuildValue("(II)", w, h);
}

PyObject *cpy_camera_depth_rays(PyObject *self, PyObject *args, PyObject *kw)
{
    PyObject *full = PyTuple_New(PyTuple_GET_SIZE(args) + 1);
    if (!full)
        return NULL;
    PyTuple_SET_ITEM(full, 0, Py_NewRef(self));
    for (Py_ssize_t i = 0; i < PyTuple_GET_SIZE(args); i++)
        PyTuple_SET_ITEM(full, i + 1, Py_NewRef(PyTuple_GET_ITEM(args, i)));
    PyObject *r = PyObject_Call((PyObject *)rays_type, full, kw);
    Py_DECREF(full);
    return r;
}

PyObject *cpy_camera_depth_to_points(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"depth", "color", "measure", "frame", "units_per_metre", "empty_value",
                            "dtype", "max_iterations", "tolerance", "ctx", NULL};
    PyObject *depth, *color = Py_None, *measure = Py_None, *frame = Py_None, *dtype = Py_None,
                     *iterations = Py_None, *tolerance = Py_None, *ctx = Py_None;
    double units = 0.0, empty = 0.0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|O$OOddOOOO:depth_to_points", names, &depth, &color,
                                     &measure, &frame, &units, &empty, &dtype, &iterations,
                                     &tolerance, &ctx))
        return NULL;
    camproj_depth_rays_options o;
    if (rays_options(measure, iterations, tolerance, &o) < 0)
        return NULL;
    cpy_context *c = cpy_context_use(ctx);
    if (!c)
        return NULL;
    camproj_depth_rays *rays = make_rays(c, &((cpy_camera *)self)->cam, &o);
    PyObject *result = rays ? to_points(c, rays, depth, color, frame, units, empty, dtype) : NULL;
    if (rays)
        destroy_rays(rays);
    cpy_context_done(c);
    return result;
}

static PyMethodDef rays_methods[] = {
    {"close", rays_close, METH_NOARGS,
     "close()\n--\n\nFrees the rays (after calls running in other threads) and lets their "
     "context go."},
    {"__enter__", rays_enter, METH_NOARGS, NULL},
    {"__exit__", rays_exit, METH_VARARGS, NULL},
    {"to_points", (PyCFunction)(void (*)(void))rays_to_points, METH_VARARGS | METH_KEYWORDS,
     "to_points(depth, color=None, *, frame='world', units_per_metre=0, empty_value=0, "
     "dtype=None)\n--\n\n"
     "The cloud of a depth image of the rays' size: depth (h, w) float32 in world units or "
     "uint16 (depth * units_per_metre; 0 means 1000, millimetres), as Camera.render_depth "
     "writes it; color None or an aligned (h, w[, c]) uint8, uint16 or float32 image. "
     "frame 'world' (through the camera's pose) or 'camera'. Returns CloudResult(points "
     "(h, w, 3) of dtype (float32 by default), NaN where status is not OK; status (h, w) "
     "uint8; colors (h, w[, c]) or None; counts). The GIL is released."},
    {NULL},
};

static PyGetSetDef rays_getset[] = {
    {"size", rays_size, NULL, "(width, height) of the depth images the rays take, pixels.", NULL},
    {NULL},
};

static PyType_Slot rays_slots[] = {
    {Py_tp_doc,
     "DepthRays(camera, *, measure='z', max_iterations=None, tolerance=None, ctx=None)\n--\n\n"
     "The ray of every pixel of a perspective camera with an image size, computed once "
     "(13 bytes a pixel) for DepthRays.to_points frame after frame. measure: what depth "
     "images hold, 'z' or 'range' (camproj.DEPTH_MEASURES). It keeps ctx in use while "
     "alive and runs on it."},
    {Py_tp_init, rays_init},
    {Py_tp_new, PyType_GenericNew},
    {Py_tp_dealloc, rays_dealloc},
    {Py_tp_methods, rays_methods},
    {Py_tp_getset, rays_getset},
    {0, NULL},
};

int cpy_depth_rays_init(PyObject *module)
{
    static PyType_Spec spec = {"camproj.DepthRays", sizeof(cpy_depth_rays), 0, Py_TPFLAGS_DEFAULT, rays_slots};
    static PyStructSequence_Field fields[] = {
        {"points", "(h, w, 3): the pixels' points, NaN where status is not OK"},
        {"status", "(h, w) uint8: camproj.Status per pixel"},
        {"colors", "(h, w[, c]) of the colour image's dtype, or None"},
        {"counts", "{Status: count} of the statuses that occurred"},
        {NULL, NULL}};
    static PyStructSequence_Desc desc = {"camproj.CloudResult", "The cloud of a depth image.", fields, 3};
    rays_type = (PyTypeObject *)PyType_FromSpec(&spec);
    cloud_type = rays_type ? PyStructSequence_NewType(&desc) : NULL;
    if (!cloud_type || PyModule_AddObjectRef(module, "DepthRays", (PyObject *)rays_type) < 0)
        return -1;
    return PyModule_AddObjectRef(module, "CloudResult", (PyObject *)cloud_type);
}
