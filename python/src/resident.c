/* camproj.ResidentPoints: a point cloud uploaded once (float32, in device memory on the
 * Vulkan backend) and projected or rendered frame after frame without crossing the bus
 * again. It keeps its context in use until it is closed or collected. */
#include "camproj_python.h"

PyTypeObject *cpy_resident_type;

static void free_now(cpy_resident *r)
{
    if (r->points) {
        camproj_resident_points *p = r->points;
        r->points = NULL;
        Py_BEGIN_ALLOW_THREADS
        camproj_resident_points_destroy(p);
        Py_END_ALLOW_THREADS
    }
    if (r->context) {
        cpy_context *c = r->context;
        r->context = NULL;
        cpy_context_done(c);
    }
}

static int resident_init(PyObject *self, PyObject *args, PyObject *kw)
{
    cpy_resident *r = (cpy_resident *)self;
    static char *names[] = {"points", "ctx", NULL};
    PyObject *points, *ctx = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|O:ResidentPoints", names, &points, &ctx))
        return -1;
    if (r->initialised) {
        PyErr_SetString(PyExc_RuntimeError,
                        r->closed ? "ResidentPoints.__init__ called on closed resident points: "
                                    "make new ones"
                                  : "ResidentPoints.__init__ called twice");
        return -1;
    }
    cpy_array a;
    if (cpy_array_get(points, "points", false, SIZE_MAX, 3,
                      (1u << CAMPROJ_SCALAR_FLOAT32) | (1u << CAMPROJ_SCALAR_FLOAT64), &a) < 0)
        return -1;
    if (!a.direct) {
        cpy_array_release(&a);
        PyErr_SetString(PyExc_ValueError, "points for ResidentPoints need adjacent x, y, z (a C-ordered "
                                          "array or a slice of its rows); use numpy.ascontiguousarray");
        return -1;
    }
    cpy_context *c = cpy_context_use(ctx);
    if (!c) {
        cpy_array_release(&a);
        return -1;
    }
    camproj_input_view v = cpy_input_view(&a);
    camproj_resident_points *made = NULL;
    camproj_status s;
    Py_BEGIN_ALLOW_THREADS
    s = camproj_resident_points_create(c->ctx, &v, &made);
    Py_END_ALLOW_THREADS
    cpy_array_release(&a);
    if (s != CAMPROJ_OK) {
        cpy_context_done(c);
        cpy_raise(s);
        return -1;
    }
    r->points = made;
    r->context = c;
    r->initialised = true;
    return 0;
}

static void resident_dealloc(PyObject *self)
{
    free_now((cpy_resident *)self);
    PyTypeObject *tp = Py_TYPE(self);
    tp->tp_free(self);
    Py_DECREF(tp);
}

static Py_ssize_t resident_len(PyObject *self)
{
    cpy_resident *r = (cpy_resident *)self;
    return r->points ? (Py_ssize_t)camproj_resident_points_count(r->points) : 0;
}

static PyObject *resident_close(PyObject *self, PyObject *unused)
{
    cpy_resident *r = (cpy_resident *)self;
    r->closed = true;
    if (r->running == 0)
        free_now(r);
    Py_RETURN_NONE;
}

const camproj_resident_points *cpy_resident_begin(cpy_resident *r, const cpy_context *c)
{
    if (r->closed || !r->points) {
        PyErr_SetString(PyExc_ValueError, "the resident points are closed");
        return NULL;
    }
    if (r->context != c) {
        PyErr_SetString(PyExc_ValueError, "resident points belong to another context: pass ctx= the "
                                          "context they were made on");
        return NULL;
    }
    r->running++;
    Py_INCREF(r);
    return r->points;
}

void cpy_resident_end(cpy_resident *r)
{
    if (--r->running == 0 && r->closed)
        free_now(r);
    Py_DECREF(r);
}

static PyMethodDef resident_methods[] = {
    {"close", resident_close, METH_NOARGS, "close()\n--\n\nFrees the device copy (after calls running in other threads)."},
    {NULL},
};

static PyType_Slot resident_slots[] = {
    {Py_tp_doc,
     "ResidentPoints(points, ctx=None)\n--\n\n"
     "points (n, 3) float32 or float64 (world frame) copied once to the context's device as "
     "float32, for Camera.project and Camera.render_depth frame after frame (pass the same "
     "ctx). len() is n."},
    {Py_tp_init, resident_init},
    {Py_tp_new, PyType_GenericNew},
    {Py_tp_dealloc, resident_dealloc},
    {Py_tp_methods, resident_methods},
    {Py_sq_length, resident_len},
    {0, NULL},
};

int cpy_resident_init_type(PyObject *module)
{
    static PyType_Spec spec = {"camproj.ResidentPoints", sizeof(cpy_resident), 0, Py_TPFLAGS_DEFAULT,
                               resident_slots};
    cpy_resident_type = (PyTypeObject *)PyType_FromSpec(&spec);
    if (!cpy_resident_type)
        return -1;
    return PyModule_AddObjectRef(module, "ResidentPoints", (PyObject *)cpy_resident_type);
}
