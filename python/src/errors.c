/* camproj.Error and its subclasses, one per camproj_status, each also deriving from the
 * built-in exception a Python caller would catch for it (ValueError for bad arguments,
 * MemoryError, OSError for files...), so that `except ValueError` works as with numpy. The
 * exception carries the status code (`.status`) and the library's message. */
#include <stdarg.h>

#include "camproj_python.h"

typedef struct error_kind {
    camproj_status status;
    const char *name; /* attribute of the module */
    PyObject **builtin;
    const char *doc;
    PyObject *type;
} error_kind;

static PyObject *base_error;

static error_kind kinds[] = {
    {CAMPROJ_ERROR_INVALID_ARGUMENT, "InvalidArgumentError", &PyExc_ValueError,
     "A NULL, NaN, infinite or out-of-range argument (camproj_status 100).", NULL},
    {CAMPROJ_ERROR_SIZE_OVERFLOW, "SizeOverflowError", &PyExc_ValueError,
     "A size or stride whose byte extent overflows (101).", NULL},
    {CAMPROJ_ERROR_BUFFER_OVERLAP, "BufferOverlapError", &PyExc_ValueError,
     "An output array overlaps an input or another output (102).", NULL},
    {CAMPROJ_ERROR_SINGULAR, "SingularError", &PyExc_ArithmeticError,
     "A matrix that had to be inverted is singular (200).", NULL},
    {CAMPROJ_ERROR_AT_INFINITY, "AtInfinityError", &PyExc_ArithmeticError,
     "A homogeneous point with w = 0 (201).", NULL},
    {CAMPROJ_ERROR_UNSUPPORTED, "UnsupportedError", &PyExc_NotImplementedError,
     "A valid request this build or backend cannot serve (300).", NULL},
    {CAMPROJ_ERROR_OUT_OF_MEMORY, "OutOfMemoryError", &PyExc_MemoryError,
     "Host memory ran out (400).", NULL},
    {CAMPROJ_ERROR_DEVICE_OUT_OF_MEMORY, "DeviceOutOfMemoryError", &PyExc_MemoryError,
     "GPU memory ran out (401).", NULL},
    {CAMPROJ_ERROR_DEVICE, "DeviceError", &PyExc_RuntimeError, "A GPU API call failed (500).",
     NULL},
    {CAMPROJ_ERROR_DEVICE_LOST, "DeviceLostError", &PyExc_RuntimeError,
     "The GPU device was lost (501).", NULL},
    {CAMPROJ_ERROR_NO_DEVICE, "NoDeviceError", &PyExc_RuntimeError,
     "No usable GPU device or driver (502).", NULL},
    {CAMPROJ_ERROR_IO, "FileError", &PyExc_OSError,
     "A file could not be opened, read or written (600).", NULL},
    {CAMPROJ_ERROR_PARSE, "ParseError", &PyExc_ValueError,
     "A malformed file; the message names the file and line (601).", NULL},
};

int cpy_errors_init(PyObject *module)
{
    base_error = PyErr_NewExceptionWithDoc(
        "camproj.Error",
        "Base of camproj's exceptions: `status` is the C library's camproj_status code, "
        "str() its message.",
        NULL, NULL);
    if (!base_error || PyModule_AddObjectRef(module, "Error", base_error) < 0)
        return -1;
    for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++) {
        char qualified[96];
        snprintf(qualified, sizeof qualified, "camproj.%s", kinds[i].name);
        PyObject *bases = PyTuple_Pack(2, base_error, *kinds[i].builtin);
        if (!bases)
            return -1;
        kinds[i].type = PyErr_NewExceptionWithDoc(qualified, kinds[i].doc, bases, NULL);
        Py_DECREF(bases);
        if (!kinds[i].type || PyModule_AddObjectRef(module, kinds[i].name, kinds[i].type) < 0)
            return -1;
    }
    return 0;
}

static PyObject *raise_with(camproj_status status, const char *message)
{
    PyObject *type = base_error;
    for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++)
        if (kinds[i].status == status)
            type = kinds[i].type;
    PyObject *text = PyUnicode_FromFormat("%s (%s)", message && *message ? message
                                                                          : camproj_status_string(status),
                                          camproj_status_string(status));
    if (!text)
        return NULL;
    PyObject *exc = PyObject_CallOneArg(type, text);
    Py_DECREF(text);
    if (!exc)
        return NULL;
    PyObject *code = PyLong_FromLong((long)status);
    if (!code || PyObject_SetAttrString(exc, "status", code) < 0) {
        Py_XDECREF(code);
        Py_DECREF(exc);
        return NULL;
    }
    Py_DECREF(code);
    PyErr_SetObject(type, exc);
    Py_DECREF(exc);
    return NULL;
}

_Thread_local const char *cpy_binding_error;

PyObject *cpy_raise(camproj_status status)
{
    const char *own = cpy_binding_error;
    cpy_binding_error = NULL;
    return raise_with(status, own ? own : camproj_last_error_message());
}

PyObject *cpy_raise_msg(camproj_status status, const char *fmt, ...)
{
    char message[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(message, sizeof message, fmt, ap);
    va_end(ap);
    return raise_with(status, message);
}
