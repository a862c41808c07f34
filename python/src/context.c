/* camproj.Context: a camproj_context, shared by any number of threads (the library allows
 * concurrent calls on one context), and the default context the calls use without ctx=.
 *
 * close() may come while other threads are inside calls, or while undistorters and
 * resident points made on the context live: the context is then only marked closed (new
 * calls refuse it) and destroyed when the last user ends, so no call ever runs on a freed
 * context. Every count is read and written with the GIL held. */
#include <string.h>

#include "camproj_python.h"
#include <structmember.h>

PyTypeObject *cpy_context_type;
static cpy_context *default_context;

static void destroy_now(cpy_context *c)
{
    camproj_context *ctx = c->ctx;
    c->ctx = NULL;
    if (ctx) {
        Py_BEGIN_ALLOW_THREADS
        camproj_context_destroy(ctx);
        Py_END_ALLOW_THREADS
    }
}


static int context_init(PyObject *self, PyObject *args, PyObject *kw)
{
    cpy_context *c = (cpy_context *)self;
    static char *names[] = {"backend", "threads", "device", "validation", NULL};
    PyObject *backend = NULL, *threads = Py_None, *device = Py_None;
    int validation = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|O$OOp:Context", names, &backend, &threads,
                                     &device, &validation))
        return -1;
    if (c->ctx) {
        PyErr_SetString(PyExc_RuntimeError, "Context.__init__ called twice");
        return -1;
    }
    camproj_context_options p = camproj_context_options_default();
    int b = cpy_parse_choice(backend, "backend", cpy_backend_names.names, 0);
    if (b < 0)
        return -1;
    p.backend = (camproj_backend)b;
    if (threads != Py_None) {
        long n = PyLong_AsLong(threads);
        if (n == -1 && PyErr_Occurred())
            return -1;
        if (n < 1 || n > 1024) {
            PyErr_Format(PyExc_ValueError, "threads must be 1 to 1024 (None: one per processor), not %ld", n);
            return -1;
        }
        p.num_threads = (unsigned)n;
    }
    char device_text[32];
    if (device != Py_None) {
        if (PyLong_Check(device)) {
            long i = PyLong_AsLong(device);
            if (i < 0) {
                PyErr_SetString(PyExc_ValueError, "device must be an index >= 0 or part of a device name");
                return -1;
            }
            snprintf(device_text, sizeof device_text, "%ld", i);
            p.vulkan_device = device_text;
        } else if (PyUnicode_Check(device)) {
            p.vulkan_device = PyUnicode_AsUTF8(device);
            if (!p.vulkan_device)
                return -1;
        } else {
            PyErr_SetString(PyExc_TypeError, "device must be an int (an index) or a str (part of a name)");
            return -1;
        }
    }
    p.vulkan_validation = validation;
    camproj_context *ctx = NULL;
    camproj_status s;
    Py_BEGIN_ALLOW_THREADS
    s = camproj_context_create(&p, &ctx);
    Py_END_ALLOW_THREADS
    if (s != CAMPROJ_OK) {
        cpy_raise(s);
        return -1;
    }
    c->ctx = ctx;
    c->closed = false;
    return 0;
}

static void context_dealloc(PyObject *self)
{
    cpy_context *c = (cpy_context *)self;
    PyObject_GC_UnTrack(self);
    if (c->weakrefs)
        PyObject_ClearWeakRefs(self);
    /* Children hold a reference, and calls too: nothing uses it any more. */
    destroy_now(c);
    PyTypeObject *tp = Py_TYPE(self);
    tp->tp_free(self);
    Py_DECREF(tp);
}

static int context_traverse(PyObject *self, visitproc visit, void *arg)
{
    Py_VISIT(Py_TYPE(self));
    return 0;
}

cpy_context *cpy_context_use(PyObject *obj)
{
    cpy_context *c;
    if (!obj || obj == Py_None) {
        if (!default_context) {
            PyObject *made = PyObject_CallNoArgs((PyObject *)cpy_context_type);
            if (!made)
                return NULL;
            /* Another thread may have made one while this one was being made. */
            if (!default_context)
                default_context = (cpy_context *)made;
            else
                Py_DECREF(made);
        }
        c = default_context;
    } else if (PyObject_TypeCheck(obj, cpy_context_type)) {
        c = (cpy_context *)obj;
    } else {
        PyErr_Format(PyExc_TypeError, "ctx must be a camproj.Context or None, not %.80s",
                     Py_TYPE(obj)->tp_name);
        return NULL;
    }
    if (c->closed || !c->ctx) {
        PyErr_SetString(PyExc_ValueError, "the context is closed");
        return NULL;
    }
    c->users++;
    Py_INCREF(c);
    return c;
}

void cpy_context_done(cpy_context *c)
{
    if (!c)
        return;
    if (--c->users == 0 && c->closed)
        destroy_now(c);
    Py_DECREF(c);
}

static PyObject *context_close(PyObject *self, PyObject *unused)
{
    cpy_context *c = (cpy_context *)self;
    c->closed = true;
    if (c->users == 0)
        destroy_now(c);
    if (c == default_context)
        Py_CLEAR(default_context);
    Py_RETURN_NONE;
}

static PyObject *context_enter(PyObject *self, PyObject *unused)
{
    return Py_NewRef(self);
}

static PyObject *context_exit(PyObject *self, PyObject *args)
{
    return context_close(self, NULL);
}

static int set_item(PyObject *d, const char *key, PyObject *value)
{
    if (!value)
        return -1;
    int r = PyDict_SetItemString(d, key, value);
    Py_DECREF(value);
    return r;
}


static PyObject *context_info(PyObject *self, void *unused)
{
    cpy_context *c = (cpy_context *)self;
    if (c->closed || !c->ctx) {
        PyErr_SetString(PyExc_ValueError, "the context is closed");
        return NULL;
    }
    camproj_context_info i;
    camproj_status s = camproj_context_get_info(c->ctx, &i);
    if (s != CAMPROJ_OK)
        return cpy_raise(s);
    PyObject *d = PyDict_New();
    if (!d)
        return NULL;
    if (set_item(d, "backend", PyUnicode_FromString(camproj_backend_name(i.backend))) < 0 ||
        set_item(d, "device_type", PyUnicode_FromString(camproj_device_type_name(i.device_type))) < 0 ||
        set_item(d, "device_name", PyUnicode_FromString(i.device_name ? i.device_name : "")) < 0 ||
        set_item(d, "threads", PyLong_FromUnsignedLong(i.num_threads)) < 0 ||
        set_item(d, "cpu_simd", i.cpu_simd ? PyUnicode_FromString(i.cpu_simd) : Py_NewRef(Py_None)) < 0 ||
        set_item(d, "vulkan_api_version", PyLong_FromUnsignedLong(i.vulkan_api_version)) < 0 ||
        set_item(d, "vendor_id", PyLong_FromUnsignedLong(i.vendor_id)) < 0 ||
        set_item(d, "device_id", PyLong_FromUnsignedLong(i.device_id)) < 0 ||
        set_item(d, "subgroup_size", PyLong_FromUnsignedLong(i.subgroup_size)) < 0 ||
        set_item(d, "max_storage_buffer_range", PyLong_FromUnsignedLongLong(i.max_storage_buffer_range)) < 0 ||
        set_item(d, "host_memory_import", PyBool_FromLong(i.host_memory_import)) < 0 ||
        set_item(d, "depth_atomics_64", PyBool_FromLong(i.depth_atomics_64)) < 0 ||
        set_item(d, "validation_enabled", PyBool_FromLong(i.validation_enabled)) < 0 ||
        set_item(d, "imported", PyBool_FromLong(i.imported)) < 0 ||
        set_item(d, "validation_errors", PyLong_FromUnsignedLongLong(i.validation_errors)) < 0) {
        Py_DECREF(d);
        return NULL;
    }
    return d;
}

static PyObject *context_backend(PyObject *self, void *unused)
{
    cpy_context *c = (cpy_context *)self;
    if (c->closed || !c->ctx) {
        PyErr_SetString(PyExc_ValueError, "the context is closed");
        return NULL;
    }
    return PyUnicode_FromString(camproj_backend_name(camproj_context_backend(c->ctx)));
}

static PyObject *context_closed(PyObject *self, void *unused)
{
    return PyBool_FromLong(((cpy_context *)self)->closed);
}

static PyObject *context_repr(PyObject *self)
{
    cpy_context *c = (cpy_context *)self;
    if (c->closed || !c->ctx)
        return PyUnicode_FromString("<camproj.Context (closed)>");
    return PyUnicode_FromFormat("<camproj.Context %s: %s>",
                                camproj_backend_name(camproj_context_backend(c->ctx)),
                                camproj_context_device_name(c->ctx));
}

static PyMethodDef context_methods[] = {
    {"close", context_close, METH_NOARGS,
     "close()\n--\n\nReleases the context. Calls running on it in other threads finish first; "
     "undistorters and resident points made on it keep it alive until they go, but refuse "
     "new work. Calling close() again does nothing."},
    {"__enter__", context_enter, METH_NOARGS, NULL},
    {"__exit__", context_exit, METH_VARARGS, NULL},
    {NULL},
};

static PyGetSetDef context_getset[] = {
    {"info", context_info, NULL,
     "dict: backend ('cpu' or 'vulkan'), device_type, device_name, threads (host threads, "
     "every backend), "
     "cpu_simd, and for Vulkan vulkan_api_version, vendor_id, device_id, subgroup_size, "
     "max_storage_buffer_range (bytes), host_memory_import, depth_atomics_64, "
     "validation_enabled, imported, validation_errors.",
     NULL},
    {"backend", context_backend, NULL, "str: 'cpu' or 'vulkan' (never 'auto').", NULL},
    {"closed", context_closed, NULL, "bool: close() was called.", NULL},
    {NULL},
};

static PyMemberDef context_members[] = {
    {"__weaklistoffset__", T_PYSSIZET, offsetof(cpy_context, weakrefs), READONLY},
    {NULL},
};

static PyType_Slot context_slots[] = {
    {Py_tp_doc,
     "Context(backend='auto', *, threads=None, device=None, validation=False)\n--\n\n"
     "Where bulk calls run. backend: 'cpu' (double precision, OpenMP threads), 'vulkan' "
     "(compute shaders in float32) or 'auto' (Vulkan on a real GPU, else the CPU). threads: "
     "host threads, the CPU backend's and those of Vulkan's host-side work (None: one per "
     "processor). device: Vulkan device index or part of its name. validation: enable the Khronos validation layer.\n\n"
     "Thread-safe: any number of threads may call with one context at once. Calls without "
     "ctx= use camproj.default_context()."},
    {Py_tp_init, context_init},
    {Py_tp_new, PyType_GenericNew},
    {Py_tp_dealloc, context_dealloc},
    {Py_tp_traverse, context_traverse},
    {Py_tp_methods, context_methods},
    {Py_tp_getset, context_getset},
    {Py_tp_repr, context_repr},
    {Py_tp_members, context_members},
    {0, NULL},
};

static PyObject *default_context_fn(PyObject *module, PyObject *unused)
{
    cpy_context *c = cpy_context_use(NULL);
    if (!c)
        return NULL;
    c->users--; /* only looked at */
    return (PyObject *)c;
}

static PyMethodDef default_method = {
    "default_context", default_context_fn, METH_NOARGS,
    "default_context()\n--\n\nThe Context calls use without ctx=: Context('auto'), made on "
    "first use (closing it makes a new one next time)."};

int cpy_context_init_type(PyObject *module)
{
    static PyType_Spec spec = {"camproj.Context", sizeof(cpy_context), 0,
                               Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC, context_slots};
    cpy_context_type = (PyTypeObject *)PyType_FromSpec(&spec);
    if (!cpy_context_type || PyModule_AddObjectRef(module, "Context", (PyObject *)cpy_context_type) < 0)
        return -1;
    PyObject *f = PyCFunction_New(&default_method, NULL);
    if (!f || PyModule_AddObject(module, "default_context", f) < 0) {
        Py_XDECREF(f);
        return -1;
    }
    return 0;
}
