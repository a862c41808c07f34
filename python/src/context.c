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
/* The Vulkan import and handles need the Vulkan headers, which a build without the
 * Vulkan backend does not have (python/CMakeLists.txt defines CPY_VULKAN otherwise). */
#if CPY_VULKAN
#include "camproj/vulkan.h"
#define CPY_HAVE_VULKAN_HEADERS 1
#endif

/* ---- the library's log, through Python's logging (the logger "camproj") ---- */

static PyObject *logger; /* logging.getLogger("camproj"), made with the first context */

/* Python's logging level of a library level. */
static int python_level(camproj_log_level level)
{
    switch (level) {
    case CAMPROJ_LOG_ERROR: return 40;
    case CAMPROJ_LOG_WARN: return 30;
    case CAMPROJ_LOG_INFO: return 20;
    default: return 10;
    }
}

/* The library's threshold from the logger's effective level when a context is made: the
 * library formats only what logging would keep. */
static camproj_log_level library_level(void)
{
    PyObject *l = PyObject_CallMethod(logger, "getEffectiveLevel", NULL);
    long v = l ? PyLong_AsLong(l) : 30;
    Py_XDECREF(l);
    PyErr_Clear();
    return v <= 10 ? CAMPROJ_LOG_DEBUG : v <= 20 ? CAMPROJ_LOG_INFO : v <= 30 ? CAMPROJ_LOG_WARN
                     : v <= 40 ? CAMPROJ_LOG_ERROR : CAMPROJ_LOG_NONE;
}

/* Called by the library on any thread, with or without the GIL (calls release it). */
static void log_to_python(void *user_data, camproj_log_level level, const char *message)
{
    (void)user_data;
#if PY_VERSION_HEX >= 0x030D0000
    if (!Py_IsInitialized() || Py_IsFinalizing())
#else
    if (!Py_IsInitialized() || _Py_IsFinalizing())
#endif
        return;
    PyGILState_STATE g = PyGILState_Ensure();
    if (logger) {
        PyObject *type, *value, *trace;
        PyErr_Fetch(&type, &value, &trace);
        PyObject *r = PyObject_CallMethod(logger, "log", "is", python_level(level), message);
        Py_XDECREF(r);
        PyErr_Clear(); /* a failing handler must not fail the library's call */
        PyErr_Restore(type, value, trace);
    }
    PyGILState_Release(g);
}

static int logger_ready(void)
{
    if (logger)
        return 0;
    PyObject *logging = PyImport_ImportModule("logging");
    logger = logging ? PyObject_CallMethod(logging, "getLogger", "s", "camproj") : NULL;
    Py_XDECREF(logging);
    return logger ? 0 : -1;
}

#ifdef CPY_HAVE_VULKAN_HEADERS
/* A Vulkan object of the import dict: an int (the handle's value), required. */
static int import_handle(PyObject *d, const char *key, void **out)
{
    PyObject *v = PyDict_GetItemString(d, key);
    if (!v || !PyLong_Check(v)) {
        PyErr_Format(PyExc_ValueError, "vulkan_import needs %s as an int (the handle's value)", key);
        return -1;
    }
    *out = PyLong_AsVoidPtr(v);
    return PyErr_Occurred() ? -1 : 0;
}

static int vulkan_import_from(PyObject *d, camproj_vulkan_import *im)
{
    memset(im, 0, sizeof *im);
    if (!PyDict_Check(d)) {
        PyErr_SetString(PyExc_TypeError, "vulkan_import must be a dict (as Context.vulkan_handles gives)");
        return -1;
    }
    static const char *const known[] = {"get_instance_proc_addr", "instance", "physical_device", "device",
                                        "queue", "queue_family", "storage_buffer_8bit_access_enabled",
                                        "external_memory_host_enabled", NULL};
    PyObject *key;
    Py_ssize_t pos = 0;
    while (PyDict_Next(d, &pos, &key, NULL)) {
        const char *k = PyUnicode_Check(key) ? PyUnicode_AsUTF8(key) : NULL;
        bool ok = false;
        for (int i = 0; k && known[i]; i++)
            ok = ok || strcmp(k, known[i]) == 0;
        if (!ok) {
            PyErr_Format(PyExc_ValueError, "vulkan_import has an unknown key %R", key);
            return -1;
        }
    }
    void *gipa, *instance, *physical, *device, *queue;
    if (import_handle(d, "get_instance_proc_addr", &gipa) < 0 || import_handle(d, "instance", &instance) < 0 ||
        import_handle(d, "physical_device", &physical) < 0 || import_handle(d, "device", &device) < 0 ||
        import_handle(d, "queue", &queue) < 0)
        return -1;
    PyObject *family = PyDict_GetItemString(d, "queue_family");
    unsigned long f = family && PyLong_Check(family) ? PyLong_AsUnsignedLong(family) : (unsigned long)-1;
    if (PyErr_Occurred() || f > UINT32_MAX) {
        PyErr_Clear();
        PyErr_SetString(PyExc_ValueError, "vulkan_import needs queue_family as an int in [0, 2^32)");
        return -1;
    }
    PyObject *b8 = PyDict_GetItemString(d, "storage_buffer_8bit_access_enabled");
    PyObject *host = PyDict_GetItemString(d, "external_memory_host_enabled");
    int b8v = b8 ? PyObject_IsTrue(b8) : 0, hostv = host ? PyObject_IsTrue(host) : 0;
    if (b8v < 0 || hostv < 0)
        return -1;
    /* Handles are pointers (dispatchable) and a function pointer, given as integers. */
    memcpy(&im->get_instance_proc_addr, &gipa, sizeof gipa);
    im->instance = (VkInstance)instance;
    im->physical_device = (VkPhysicalDevice)physical;
    im->device = (VkDevice)device;
    im->queue = (VkQueue)queue;
    im->queue_family = (uint32_t)f;
    im->storage_buffer_8bit_access_enabled = b8v;
    im->external_memory_host_enabled = hostv;
    return 0;
}
#endif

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
    static char *names[] = {"backend", "threads", "device", "validation", "vulkan_import", NULL};
    PyObject *backend = NULL, *threads = Py_None, *device = Py_None, *import = Py_None;
    int validation = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|O$OOpO:Context", names, &backend, &threads,
                                     &device, &validation, &import))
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
#ifdef CPY_HAVE_VULKAN_HEADERS
    camproj_vulkan_import im;
    if (import != Py_None) {
        if (vulkan_import_from(import, &im) < 0)
            return -1;
        p.vulkan_import = &im;
    }
#else
    if (import != Py_None) {
        cpy_raise_msg(CAMPROJ_ERROR_UNSUPPORTED, "this build of camproj has no Vulkan");
        return -1;
    }
#endif
    if (logger_ready() < 0)
        return -1;
    p.log_callback = log_to_python;
    p.log_level = library_level();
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

static PyObject *context_vulkan_handles(PyObject *self, void *unused)
{
    cpy_context *c = (cpy_context *)self;
    if (c->closed || !c->ctx) {
        PyErr_SetString(PyExc_ValueError, "the context is closed");
        return NULL;
    }
#ifdef CPY_HAVE_VULKAN_HEADERS
    camproj_vulkan_handles h;
    camproj_status s = camproj_context_get_vulkan_handles(c->ctx, &h);
    if (s != CAMPROJ_OK)
        return cpy_raise(s);
    camproj_context_info i;
    if ((s = camproj_context_get_info(c->ctx, &i)) != CAMPROJ_OK)
        return cpy_raise(s);
    void *gipa;
    memcpy(&gipa, &h.get_instance_proc_addr, sizeof gipa);
    return Py_BuildValue("{sNsNsNsNsNsIsOsO}", "get_instance_proc_addr", PyLong_FromVoidPtr(gipa),
                         "instance", PyLong_FromVoidPtr(h.instance), "physical_device",
                         PyLong_FromVoidPtr(h.physical_device), "device", PyLong_FromVoidPtr(h.device),
                         "queue", PyLong_FromVoidPtr(h.queue), "queue_family", h.queue_family,
                         "storage_buffer_8bit_access_enabled", Py_True,
                         "external_memory_host_enabled", i.host_memory_import ? Py_True : Py_False);
#else
    return cpy_raise_msg(CAMPROJ_ERROR_UNSUPPORTED, "this build of camproj has no Vulkan");
#endif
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
    {"vulkan_handles", context_vulkan_handles, NULL,
     "dict: the Vulkan objects behind a Vulkan context as ints (get_instance_proc_addr, "
     "instance, physical_device, device, queue, queue_family, and the features the "
     "device has enabled), the form Context(vulkan_import=...) takes; the context keeps "
     "owning them. UnsupportedError on the CPU backend.", NULL},
    {NULL},
};

static PyMemberDef context_members[] = {
    {"__weaklistoffset__", T_PYSSIZET, offsetof(cpy_context, weakrefs), READONLY},
    {NULL},
};

static PyType_Slot context_slots[] = {
    {Py_tp_doc,
     "Context(backend='auto', *, threads=None, device=None, validation=False, "
     "vulkan_import=None)\n--\n\n"
     "Where bulk calls run. backend: 'cpu' (double precision, OpenMP threads), 'vulkan' "
     "(compute shaders in float32) or 'auto' (Vulkan on a real GPU, else the CPU). threads: "
     "host threads, the CPU backend's and those of Vulkan's host-side work (None: one per "
     "processor). device: Vulkan device index or part of its name. validation: enable the Khronos validation layer. "
     "vulkan_import: adopt the caller's Vulkan device instead, a dict of handles as ints "
     "(the keys of Context.vulkan_handles); the caller keeps owning them, must have "
     "enabled storageBuffer8BitAccess, and must not submit to the queue during camproj's "
     "calls.\n\n"
     "The library's messages go to the logging logger 'camproj' (levels as logging's), "
     "filtered by its effective level when the context is made.\n\n"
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
