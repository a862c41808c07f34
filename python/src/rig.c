/* Rigs (Kalibr camchains, Basalt calibrations) for the package's camproj.Rig: the readers
 * give the rig's cameras as Camera objects whose world frame is the rig's (their extrinsics
 * are rig -> camera), and the writers and relative poses take that list back. The Rig
 * class itself is Python (camproj/_files.py). */
#include <string.h>

#include "camproj_python.h"

static int format_arg(PyObject *obj, camproj_rig_format *out)
{
    int f = cpy_parse_format(obj, cpy_rig_format_names.names);
    *out = (camproj_rig_format)(f < 0 ? 0 : f);
    return f < 0 ? -1 : 0;
}

static PyObject *cameras_of(const camproj_rig *rig)
{
    PyObject *list = PyList_New(0);
    for (size_t i = 0; list && i < rig->camera_count; i++) {
        camproj_camera cam;
        camproj_status s = camproj_rig_get_camera(rig, i, &cam);
        PyObject *c = s == CAMPROJ_OK ? cpy_camera_wrap(&cam) : cpy_raise(s);
        if (!c || PyList_Append(list, c) < 0)
            Py_CLEAR(list);
        Py_XDECREF(c);
    }
    return list;
}

/* A rig from a sequence of perspective Cameras (extrinsics rig -> camera). */
static int rig_of(PyObject *cameras, camproj_rig *rig)
{
    memset(rig, 0, sizeof *rig);
    PyObject *seq = PySequence_Fast(cameras, "cameras must be a sequence of camproj.Camera");
    if (!seq)
        return -1;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
    if (n < 1 || n > CAMPROJ_RIG_MAX_CAMERAS) {
        Py_DECREF(seq);
        PyErr_Format(PyExc_ValueError, "a rig holds 1 to %d cameras, not %zd", CAMPROJ_RIG_MAX_CAMERAS, n);
        return -1;
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        camproj_camera cam;
        char arg[32];
        snprintf(arg, sizeof arg, "cameras[%zd]", i);
        if (cpy_camera_of(PySequence_Fast_GET_ITEM(seq, i), arg, &cam) < 0) {
            Py_DECREF(seq);
            return -1;
        }
        if (cam.model != CAMPROJ_CAMERA_PERSPECTIVE) {
            Py_DECREF(seq);
            PyErr_Format(PyExc_ValueError, "%s: a rig holds perspective cameras", arg);
            return -1;
        }
        rig->cameras[i] = (camproj_rig_camera){cam.intrinsics, cam.distortion, cam.image_width,
                                               cam.image_height, cam.extrinsics};
    }
    rig->camera_count = (size_t)n;
    Py_DECREF(seq);
    return 0;
}

static PyObject *read_rig(PyObject *module, PyObject *args, PyObject *kw)
{
    static char *names[] = {"path", "format", NULL};
    PyObject *path, *format = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O&|O:read_rig", names, PyUnicode_FSConverter, &path, &format))
        return NULL;
    camproj_rig_format f;
    if (format_arg(format, &f) < 0) {
        Py_DECREF(path);
        return NULL;
    }
    camproj_rig *rig = PyMem_Calloc(1, sizeof *rig);
    if (!rig) {
        Py_DECREF(path);
        return PyErr_NoMemory();
    }
    camproj_status s;
    const char *p = PyBytes_AS_STRING(path);
    Py_BEGIN_ALLOW_THREADS
    s = camproj_rig_read(p, f, rig);
    Py_END_ALLOW_THREADS
    Py_DECREF(path);
    PyObject *r = s == CAMPROJ_OK ? cameras_of(rig) : cpy_raise(s);
    PyMem_Free(rig);
    return r;
}

static PyObject *rig_from_bytes(PyObject *module, PyObject *args, PyObject *kw)
{
    static char *names[] = {"data", "format", "name", NULL};
    Py_buffer data;
    PyObject *format = Py_None;
    const char *name = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "y*|Oz:rig_from_bytes", names, &data, &format, &name))
        return NULL;
    camproj_rig_format f;
    camproj_rig *rig = NULL;
    PyObject *r = NULL;
    if (format_arg(format, &f) < 0)
        goto done;
    if (!(rig = PyMem_Calloc(1, sizeof *rig))) {
        PyErr_NoMemory();
        goto done;
    }
    camproj_status s = camproj_rig_read_memory(data.buf, (size_t)data.len, name, f, rig);
    r = s == CAMPROJ_OK ? cameras_of(rig) : cpy_raise(s);
done:
    PyMem_Free(rig);
    PyBuffer_Release(&data);
    return r;
}

static PyObject *write_rig(PyObject *module, PyObject *args, PyObject *kw)
{
    static char *names[] = {"path", "cameras", "format", NULL};
    PyObject *path, *cameras, *format = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O&O|O:write_rig", names, PyUnicode_FSConverter, &path,
                                     &cameras, &format))
        return NULL;
    camproj_rig_format f;
    camproj_rig *rig = PyMem_Calloc(1, sizeof *rig);
    PyObject *r = NULL;
    if (!rig) {
        PyErr_NoMemory();
    } else if (format_arg(format, &f) == 0 && rig_of(cameras, rig) == 0) {
        camproj_status s;
        const char *p = PyBytes_AS_STRING(path);
        Py_BEGIN_ALLOW_THREADS
        s = camproj_rig_write(rig, p, f);
        Py_END_ALLOW_THREADS
        r = s == CAMPROJ_OK ? Py_NewRef(Py_None) : cpy_raise(s);
    }
    PyMem_Free(rig);
    Py_DECREF(path);
    return r;
}

static PyObject *rig_to_bytes(PyObject *module, PyObject *args, PyObject *kw)
{
    static char *names[] = {"cameras", "format", NULL};
    PyObject *cameras, *format;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OO:rig_to_bytes", names, &cameras, &format))
        return NULL;
    camproj_rig_format f;
    camproj_rig *rig = PyMem_Calloc(1, sizeof *rig);
    PyObject *r = NULL;
    if (!rig)
        return PyErr_NoMemory();
    if (format_arg(format, &f) == 0 && rig_of(cameras, rig) == 0) {
        char *data = NULL;
        size_t size = 0;
        camproj_status s = camproj_rig_write_memory(rig, f, &data, &size);
        r = s == CAMPROJ_OK ? PyBytes_FromStringAndSize(data, (Py_ssize_t)size) : cpy_raise(s);
        camproj_free(data);
    }
    PyMem_Free(rig);
    return r;
}

static PyObject *rig_relative_pose(PyObject *module, PyObject *args)
{
    PyObject *cameras;
    Py_ssize_t from, to;
    if (!PyArg_ParseTuple(args, "Onn:rig_relative_pose", &cameras, &from, &to))
        return NULL;
    camproj_rig *rig = PyMem_Calloc(1, sizeof *rig);
    if (!rig)
        return PyErr_NoMemory();
    PyObject *r = NULL;
    if (rig_of(cameras, rig) == 0) {
        camproj_extrinsics e;
        camproj_status s = from < 0 || to < 0 ? CAMPROJ_ERROR_INVALID_ARGUMENT
                                              : camproj_rig_relative_pose(rig, (size_t)from, (size_t)to, &e);
        if (s != CAMPROJ_OK && (from < 0 || to < 0))
            r = cpy_raise_msg(s, "camera indices must be >= 0, not %zd and %zd", from, to);
        else
            r = s == CAMPROJ_OK ? Py_BuildValue("(NN)", cpy_matrix_new(&e.R.m[0][0], 3, 3),
                                                cpy_matrix_new(&e.t.x, 3, 0))
                                : cpy_raise(s);
    }
    PyMem_Free(rig);
    return r;
}

static PyMethodDef methods[] = {
    {"_read_rig", (PyCFunction)(void (*)(void))read_rig, METH_VARARGS | METH_KEYWORDS, NULL},
    {"_rig_from_bytes", (PyCFunction)(void (*)(void))rig_from_bytes, METH_VARARGS | METH_KEYWORDS, NULL},
    {"_write_rig", (PyCFunction)(void (*)(void))write_rig, METH_VARARGS | METH_KEYWORDS, NULL},
    {"_rig_to_bytes", (PyCFunction)(void (*)(void))rig_to_bytes, METH_VARARGS | METH_KEYWORDS, NULL},
    {"_rig_relative_pose", rig_relative_pose, METH_VARARGS, NULL},
    {NULL},
};

int cpy_rig_init(PyObject *module)
{
    return PyModule_AddFunctions(module, methods);
}
