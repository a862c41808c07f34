/* Images: Camera.undistort_map, camproj.remap and camproj.Undistorter (a camproj_undistorter
 * called per frame). Images must hold their pixels and channels adjacent (any row stride):
 * what the library reads in place; other layouts are refused with a message that says so. */
#include <string.h>

#include "camproj_python.h"

#define IMAGE_TYPES ((1u << CAMPROJ_PIXEL_U8) | (1u << CAMPROJ_PIXEL_U16) | (1u << CAMPROJ_PIXEL_F32))
#define F32_IMAGES (1u << CAMPROJ_PIXEL_F32)


PyTypeObject *cpy_undistorter_type;

int cpy_map_options(PyObject *r, PyObject *new_k, PyObject *projection, cpy_map_storage *st,
                    camproj_map_options *out)
{
    memset(out, 0, sizeof *out);
    if (r && r != Py_None) {
        if (cpy_matrix(r, "R", 3, 3, &st->r.m[0][0]) < 0)
            return -1;
        out->rectification = &st->r;
    }
    if (new_k && new_k != Py_None) {
        if (cpy_intrinsics_from_K(new_k, "new_K", &st->k) < 0)
            return -1;
        out->new_intrinsics = &st->k;
    }
    int p = cpy_parse_choice(projection, "projection", cpy_view_projection_names.names, 0);
    if (p < 0)
        return -1;
    out->projection = (camproj_view_projection)p;
    return 0;
}

static int size_arg(PyObject *size, const camproj_camera *cam, uint32_t *w, uint32_t *h)
{
    *w = cam->image_width, *h = cam->image_height;
    if (size && size != Py_None && cpy_size_from(size, w, h) < 0)
        return -1;
    if (!*w || !*h) {
        PyErr_SetString(PyExc_ValueError, "size is needed: the camera has no image size");
        return -1;
    }
    return 0;
}

PyObject *cpy_camera_undistort_map(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"size", "R", "new_K", "projection", "out", "ctx", NULL};
    PyObject *size = Py_None, *r = Py_None, *nk = Py_None, *proj = Py_None, *out = Py_None,
             *ctx = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|OOOOOO:undistort_map", names, &size, &r, &nk,
                                     &proj, &out, &ctx))
        return NULL;
    const camproj_camera *cam = &((cpy_camera *)self)->cam;
    cpy_map_storage st;
    camproj_map_options opt;
    uint32_t w, h;
    if (cpy_map_options(r, nk, proj, &st, &opt) < 0 || size_arg(size, cam, &w, &h) < 0)
        return NULL;
    PyObject *map_obj = NULL, *status_obj = NULL, *result = NULL;
    cpy_image map = {0}, status = {0};
    if (out != Py_None) {
        PyObject *given[2];
        if (cpy_out_items(out, 2, 2, "(map, status)", given) < 0)
            return NULL;
        map_obj = Py_NewRef(given[0]);
        status_obj = Py_NewRef(given[1]);
        if (cpy_image_get(map_obj, "out[0] (map)", true, F32_IMAGES, &map) < 0)
            goto done;
        if (status_obj != Py_None &&
            cpy_image_get(status_obj, "out[1] (status)", true, 1u << CAMPROJ_PIXEL_U8, &status) < 0)
            goto done;
        if (map.view.width != w || map.view.height != h || map.view.channels != 2 ||
            (status.held && (status.view.width != w || status.view.height != h || status.view.channels != 1))) {
            PyErr_Format(PyExc_ValueError, "out must be a (%u, %u, 2) float32 map and a (%u, %u) uint8 status",
                         h, w, h, w);
            goto done;
        }
    } else if (cpy_image_new(w, h, 2, CAMPROJ_PIXEL_F32, &map_obj, &map) < 0 ||
               cpy_image_new(w, h, 1, CAMPROJ_PIXEL_U8, &status_obj, &status) < 0) {
        goto done;
    }
    cpy_context *c = cpy_context_use(ctx);
    if (!c)
        goto done;
    camproj_map_outputs o;
    memset(&o, 0, sizeof o);
    o.xy = map.view;
    if (status.held)
        o.status = status.view;
    camproj_point_counts counts;
    camproj_status s;
    Py_BEGIN_ALLOW_THREADS
    s = camproj_undistort_map(c->ctx, cam, &opt, &o, &counts);
    Py_END_ALLOW_THREADS
    cpy_context_done(c);
    if (s != CAMPROJ_OK) {
        cpy_raise(s);
        goto done;
    }
    result = PyStructSequence_New(cpy_map_result_type);
    PyObject *d = result ? cpy_counts_dict(&counts) : NULL;
    if (!d) {
        Py_CLEAR(result);
        goto done;
    }
    PyStructSequence_SET_ITEM(result, 0, Py_NewRef(map_obj));
    PyStructSequence_SET_ITEM(result, 1, Py_NewRef(status_obj ? status_obj : Py_None));
    PyStructSequence_SET_ITEM(result, 2, d);
done:
    cpy_image_release(&map);
    cpy_image_release(&status);
    Py_XDECREF(map_obj);
    Py_XDECREF(status_obj);
    return result;
}

static int remap_options(PyObject *interp, PyObject *border, PyObject *value,
                         camproj_remap_options *o)
{
    *o = camproj_remap_options_default();
    int i = cpy_parse_choice(interp, "interpolation", cpy_interpolation_names.names, 0);
    int b = cpy_parse_choice(border, "border", cpy_border_names.names, 0);
    if (i < 0 || b < 0)
        return -1;
    o->interpolation = (camproj_interpolation)i;
    o->border = (camproj_border)b;
    if (value && value != Py_None) {
        if (PyNumber_Check(value)) {
            double v = PyFloat_AsDouble(value);
            if (v == -1 && PyErr_Occurred())
                return -1;
            for (int k = 0; k < 4; k++)
                o->border_value[k] = v;
        } else {
            PyObject *seq = PySequence_Fast(value, "border_value must be a number or 1 to 4 numbers");
            if (!seq)
                return -1;
            Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
            if (n < 1 || n > 4) {
                Py_DECREF(seq);
                PyErr_SetString(PyExc_ValueError, "border_value must be a number or 1 to 4 numbers");
                return -1;
            }
            for (Py_ssize_t k = 0; k < n; k++)
                o->border_value[k] = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(seq, k));
            Py_DECREF(seq);
            if (PyErr_Occurred())
                return -1;
        }
    }
    return 0;
}

/* The map argument of remap: an (h, w, 2) float32 array or a pair (map_x, map_y). */
static int map_arg(PyObject *obj, cpy_image im[2], camproj_map_view *out)
{
    memset(out, 0, sizeof *out);
    if (PyTuple_Check(obj) || PyList_Check(obj)) {
        if (PySequence_Size(obj) != 2) {
            PyErr_SetString(PyExc_ValueError, "map must be an (h, w, 2) array or a pair (map_x, map_y)");
            return -1;
        }
        for (int k = 0; k < 2; k++) {
            PyObject *item = PySequence_GetItem(obj, k);
            if (!item)
                return -1;
            int r = cpy_image_get(item, k ? "map[1] (map_y)" : "map[0] (map_x)", false, F32_IMAGES, &im[k]);
            Py_DECREF(item);
            if (r < 0)
                return -1;
            if (im[k].view.channels != 1) {
                PyErr_SetString(PyExc_ValueError, "map_x and map_y must be (h, w) float32");
                return -1;
            }
        }
        out->x = im[0].view;
        out->y = im[1].view;
        return 0;
    }
    if (cpy_image_get(obj, "map", false, F32_IMAGES, &im[0]) < 0)
        return -1;
    if (im[0].view.channels != 2) {
        PyErr_SetString(PyExc_ValueError, "map must be (h, w, 2) float32 (or a pair (map_x, map_y))");
        return -1;
    }
    out->xy = im[0].view;
    return 0;
}

PyObject *cpy_remap(PyObject *module, PyObject *args, PyObject *kw)
{
    static char *names[] = {"src", "map", "out", "interpolation", "border", "border_value", "ctx", NULL};
    PyObject *src_obj, *map_obj, *out = Py_None, *interp = Py_None, *border = Py_None,
                                 *value = Py_None, *ctx = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OO|OOOOO:remap", names, &src_obj, &map_obj, &out,
                                     &interp, &border, &value, &ctx))
        return NULL;
    camproj_remap_options opt;
    if (remap_options(interp, border, value, &opt) < 0)
        return NULL;
    cpy_image src = {0}, maps[2], dst = {0};
    memset(maps, 0, sizeof maps);
    camproj_map_view mv;
    PyObject *dst_obj = NULL, *result = NULL;
    if (cpy_image_get(src_obj, "src", false, IMAGE_TYPES, &src) < 0 || map_arg(map_obj, maps, &mv) < 0)
        goto done;
    uint32_t w = maps[0].view.width, h = maps[0].view.height;
    if (out != Py_None) {
        dst_obj = Py_NewRef(out);
        if (cpy_image_get(out, "out", true, IMAGE_TYPES, &dst) < 0)
            goto done;
        if (dst.view.width != w || dst.view.height != h || dst.view.type != src.view.type ||
            dst.view.channels != src.view.channels) {
            PyErr_Format(PyExc_ValueError, "out must be %u x %u pixels (the map's) with src's dtype and channels",
                         w, h);
            goto done;
        }
    } else if (cpy_image_new(w, h, src.view.channels, src.view.type, &dst_obj, &dst) < 0) {
        goto done;
    }
    cpy_context *c = cpy_context_use(ctx);
    if (!c)
        goto done;
    camproj_status s;
    Py_BEGIN_ALLOW_THREADS
    s = camproj_remap(c->ctx, &src.view, &mv, &dst.view, &opt);
    Py_END_ALLOW_THREADS
    cpy_context_done(c);
    if (s != CAMPROJ_OK) {
        cpy_raise(s);
        goto done;
    }
    result = Py_NewRef(dst_obj);
done:
    cpy_image_release(&src);
    cpy_image_release(&maps[0]);
    cpy_image_release(&maps[1]);
    cpy_image_release(&dst);
    Py_XDECREF(dst_obj);
    return result;
}

/* ---- Undistorter ---- */

typedef struct cpy_undistorter {
    PyObject_HEAD
    camproj_undistorter *u;
    cpy_context *context; /* counted in its users while alive */
    camproj_pixel_type type;
    unsigned channels;
    uint32_t width, height;
    Py_ssize_t running; /* frames in flight (GIL held to count) */
    bool closed;
    bool initialised; /* __init__ succeeded once: a second call raises, closed or not */
} cpy_undistorter;

static void undistorter_free_now(cpy_undistorter *u)
{
    if (u->u) {
        camproj_undistorter *p = u->u;
        u->u = NULL;
        Py_BEGIN_ALLOW_THREADS
        camproj_undistorter_destroy(p);
        Py_END_ALLOW_THREADS
    }
    if (u->context) {
        cpy_context *c = u->context;
        u->context = NULL;
        cpy_context_done(c);
    }
}

static int undistorter_init(PyObject *self, PyObject *args, PyObject *kw)
{
    cpy_undistorter *u = (cpy_undistorter *)self;
    static char *names[] = {"camera", "dtype", "channels", "size", "R", "new_K", "projection",
                            "interpolation", "border", "border_value", "mode", "max_map_error",
                            "check_every_pixel", "ctx", NULL};
    PyObject *cam_obj, *dtype, *size = Py_None, *r = Py_None, *nk = Py_None, *proj = Py_None,
                               *interp = Py_None, *border = Py_None, *value = Py_None,
                               *mode = Py_None, *ctx = Py_None;
    unsigned channels = 1;
    double max_map_error = 0.0;
    int check_every_pixel = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OO|I$OOOOOOOOdpO:Undistorter", names, &cam_obj,
                                     &dtype, &channels, &size, &r, &nk, &proj, &interp, &border,
                                     &value, &mode, &max_map_error, &check_every_pixel, &ctx))
        return -1;
    if (u->initialised) {
        PyErr_SetString(PyExc_RuntimeError,
                        u->closed ? "Undistorter.__init__ called on a closed undistorter: make a "
                                    "new one"
                                  : "Undistorter.__init__ called twice");
        return -1;
    }
    camproj_camera cam;
    camproj_undistorter_options p = camproj_undistorter_options_default();
    camproj_pixel_type type = CAMPROJ_PIXEL_U8;
    cpy_map_storage st;
    uint32_t w, h;
    if (cpy_camera_of(cam_obj, "camera", &cam) < 0 || cpy_pixel_type_from(dtype, "dtype", &type) < 0 ||
        cpy_map_options(r, nk, proj, &st, &p.map) < 0 || size_arg(size, &cam, &w, &h) < 0 ||
        remap_options(interp, border, value, &p.remap) < 0)
        return -1;
    int m = cpy_parse_choice(mode, "mode", cpy_undistorter_mode_names.names, 0);
    if (m < 0)
        return -1;
    p.mode = (camproj_undistorter_mode)m;
    p.max_map_error = max_map_error;
    p.check_every_pixel = check_every_pixel != 0;
    p.width = w, p.height = h;
    cpy_context *c = cpy_context_use(ctx);
    if (!c)
        return -1;
    camproj_status s;
    camproj_undistorter *made = NULL;
    Py_BEGIN_ALLOW_THREADS
    s = camproj_undistorter_create(c->ctx, &cam, type, channels, &p, &made);
    Py_END_ALLOW_THREADS
    if (s != CAMPROJ_OK) {
        cpy_context_done(c);
        cpy_raise(s);
        return -1;
    }
    u->u = made;
    u->initialised = true;
    u->context = c; /* keeps the use */
    u->type = type;
    u->channels = channels;
    u->width = w, u->height = h;
    return 0;
}

/* The undistorter to call, or NULL with ValueError when it or its context is closed. */
static const camproj_undistorter *open_undistorter(const cpy_undistorter *u)
{
    if (!u->u || u->closed || !u->context || u->context->closed) {
        PyErr_SetString(PyExc_ValueError, u->context && u->context->closed
                                              ? "the undistorter's context is closed"
                                              : "the undistorter is closed");
        return NULL;
    }
    return u->u;
}

static PyObject *undistorter_call(PyObject *self, PyObject *args, PyObject *kw)
{
    cpy_undistorter *u = (cpy_undistorter *)self;
    static char *names[] = {"frame", "out", NULL};
    PyObject *frame, *out = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|O:Undistorter", names, &frame, &out))
        return NULL;
    const camproj_undistorter *run = open_undistorter(u);
    if (!run)
        return NULL;
    cpy_image src = {0}, dst = {0};
    PyObject *dst_obj = NULL, *result = NULL;
    if (cpy_image_get(frame, "frame", false, 1u << u->type, &src) < 0)
        goto done;
    if (out != Py_None) {
        dst_obj = Py_NewRef(out);
        if (cpy_image_get(out, "out", true, 1u << u->type, &dst) < 0)
            goto done;
        if (dst.view.width != u->width || dst.view.height != u->height || dst.view.channels != u->channels) {
            PyErr_Format(PyExc_ValueError, "out must be %u x %u pixels of %u channels", u->width, u->height,
                         u->channels);
            goto done;
        }
    } else if (cpy_image_new(u->width, u->height, u->channels, u->type, &dst_obj, &dst) < 0) {
        goto done;
    }
    camproj_status s;
    u->running++;
    Py_INCREF(self);
    Py_BEGIN_ALLOW_THREADS
    s = camproj_undistorter_run(run, &src.view, &dst.view);
    Py_END_ALLOW_THREADS
    if (--u->running == 0 && u->closed)
        undistorter_free_now(u);
    Py_DECREF(self);
    if (s != CAMPROJ_OK) {
        cpy_raise(s);
        goto done;
    }
    result = Py_NewRef(dst_obj);
done:
    cpy_image_release(&src);
    cpy_image_release(&dst);
    Py_XDECREF(dst_obj);
    return result;
}

static PyObject *undistorter_map(PyObject *self, PyObject *unused)
{
    cpy_undistorter *u = (cpy_undistorter *)self;
    const camproj_undistorter *run = open_undistorter(u);
    if (!run)
        return NULL;
    cpy_image dst = {0};
    PyObject *dst_obj = NULL;
    if (cpy_image_new(u->width, u->height, 2, CAMPROJ_PIXEL_F32, &dst_obj, &dst) < 0)
        return NULL;
    camproj_status s;
    u->running++;
    Py_INCREF(self);
    Py_BEGIN_ALLOW_THREADS
    s = camproj_undistorter_get_map(run, &dst.view);
    Py_END_ALLOW_THREADS
    if (--u->running == 0 && u->closed)
        undistorter_free_now(u);
    Py_DECREF(self);
    cpy_image_release(&dst);
    if (s != CAMPROJ_OK) {
        Py_DECREF(dst_obj);
        cpy_raise(s);
        return NULL;
    }
    return dst_obj;
}

static PyObject *undistorter_info(PyObject *self, void *unused)
{
    const camproj_undistorter *run = open_undistorter((cpy_undistorter *)self);
    if (!run)
        return NULL;
    camproj_undistorter_info info;
    camproj_status s = camproj_undistorter_get_info(run, &info);
    if (s != CAMPROJ_OK)
        return cpy_raise(s);
    return Py_BuildValue("{s:s,s:I,s:d,s:d,s:n,s:n}", "mode",
                         camproj_undistorter_mode_name(info.mode), "grid_spacing",
                         info.grid_spacing, "map_error", info.map_error, "exact_share",
                         info.exact_share, "checked_pixels", (Py_ssize_t)info.checked_pixels,
                         "map_bytes", (Py_ssize_t)info.map_bytes);
}

static PyObject *undistorter_close(PyObject *self, PyObject *unused)
{
    cpy_undistorter *u = (cpy_undistorter *)self;
    u->closed = true;
    if (u->running == 0)
        undistorter_free_now(u);
    Py_RETURN_NONE;
}

static PyObject *undistorter_enter(PyObject *self, PyObject *unused)
{
    return Py_NewRef(self);
}

static PyObject *undistorter_exit(PyObject *self, PyObject *args)
{
    return undistorter_close(self, NULL);
}

static void undistorter_dealloc(PyObject *self)
{
    undistorter_free_now((cpy_undistorter *)self);
    PyTypeObject *tp = Py_TYPE(self);
    tp->tp_free(self);
    Py_DECREF(tp);
}

static PyObject *undistorter_size(PyObject *self, void *unused)
{
    cpy_undistorter *u = (cpy_undistorter *)self;
    return Py_BuildValue("(II)", u->width, u->height);
}

static PyMethodDef undistorter_methods[] = {
    {"close", undistorter_close, METH_NOARGS,
     "close()\n--\n\nFrees the undistorter (after frames running in other threads)."},
    {"map", undistorter_map, METH_NOARGS,
     "map()\n--\n\nThe source position of every output pixel as the undistorter reads it: "
     "float32 (height, width, 2), NaN where there is no source; the exact map, or a compact "
     "map's interpolated positions (camproj_undistorter_get_map)."},
    {"__enter__", undistorter_enter, METH_NOARGS, NULL},
    {"__exit__", undistorter_exit, METH_VARARGS, NULL},
    {NULL},
};

static PyGetSetDef undistorter_getset[] = {
    {"size", undistorter_size, NULL, "(width, height) of the frames it makes, pixels.", NULL},
    {"info", undistorter_info, NULL,
     "What it keeps (camproj_undistorter_get_info): mode, grid_spacing (0 for an exact map), "
     "map_error (pixels), exact_share, checked_pixels, map_bytes.",
     NULL},
    {NULL},
};

static PyType_Slot undistorter_slots[] = {
    {Py_tp_doc,
     "Undistorter(camera, dtype, channels=1, *, size=None, R=None, new_K=None, "
     "projection='pinhole', interpolation='bilinear', border='constant', border_value=0, "
     "mode='map', max_map_error=0.0, check_every_pixel=False, ctx=None)\n--\n\n"
     "An undistortion pipeline for a stream of frames of one camera: the map (mode 'map') "
     "computed once on the context's backend, or source positions computed per frame "
     "('fused', no map memory). max_map_error > 0 (pixels, at most 1) keeps a compact map: "
     "a grid interpolated per row, within that error of the exact map (measured at each "
     "cell's edge midpoints and centre, or at every pixel with check_every_pixel). Call it with a frame (h, w[, channels]) of dtype (uint8, "
     "uint16 or float32) to get the undistorted frame; out= an array of the output's shape "
     "to write into. Frames may be undistorted by several threads at once; the GIL is "
     "released while one runs."},
    {Py_tp_init, undistorter_init},
    {Py_tp_new, PyType_GenericNew},
    {Py_tp_dealloc, undistorter_dealloc},
    {Py_tp_call, undistorter_call},
    {Py_tp_methods, undistorter_methods},
    {Py_tp_getset, undistorter_getset},
    {0, NULL},
};

int cpy_images_init_types(PyObject *module)
{
    static PyType_Spec spec = {"camproj.Undistorter", sizeof(cpy_undistorter), 0, Py_TPFLAGS_DEFAULT,
                               undistorter_slots};
    cpy_undistorter_type = (PyTypeObject *)PyType_FromSpec(&spec);
    if (!cpy_undistorter_type)
        return -1;
    return PyModule_AddObjectRef(module, "Undistorter", (PyObject *)cpy_undistorter_type);
}
