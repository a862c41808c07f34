/* Posed images (COLMAP's images.txt) for the package's camproj.PosedImage: the readers give
 * tuples (image_id, camera_id, (qw, qx, qy, qz), (tx, ty, tz), name), the writers take
 * them back; names are the filesystem's encoding (os.fsdecode). The class is Python
 * (camproj/_files.py). */
#include <string.h>

#include "camproj_python.h"

static PyObject *tuples_of(const camproj_posed_images *images)
{
    PyObject *list = PyList_New(0);
    for (size_t i = 0; list && i < images->count; i++) {
        const camproj_posed_image *im = &images->images[i];
        PyObject *name = PyUnicode_DecodeFSDefault(im->name);
        PyObject *t =
            name ? Py_BuildValue("(kk(dddd)(ddd)N)", (unsigned long)im->image_id,
                                 (unsigned long)im->camera_id, im->rotation.w, im->rotation.x,
                                 im->rotation.y, im->rotation.z, im->translation.x,
                                 im->translation.y, im->translation.z, name)
                 : NULL;
        if (!t || PyList_Append(list, t) < 0)
            Py_CLEAR(list);
        Py_XDECREF(t);
    }
    return list;
}

/* The images of a sequence of such tuples; the names are kept alive by `*names` (a list
 * of bytes the caller releases). */
static int images_of(PyObject *items, camproj_posed_images *out, PyObject **names)
{
    memset(out, 0, sizeof *out);
    *names = NULL;
    PyObject *seq = PySequence_Fast(items, "images must be a sequence of camproj.PosedImage");
    if (!seq)
        return -1;
    const Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
    *names = PyList_New(0);
    camproj_posed_image *array = n ? PyMem_Calloc((size_t)n, sizeof *array) : NULL;
    if (!*names || (n && !array)) {
        Py_DECREF(seq);
        PyMem_Free(array);
        if (*names)
            PyErr_NoMemory();
        return -1;
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *item = PySequence_Fast_GET_ITEM(seq, i);
        PyObject *image_obj, *camera_obj, *name;
        camproj_posed_image *im = &array[i];
        int ok =
            PyArg_ParseTuple(item,
                             "OO(dddd)(ddd)O&;images: each is (image_id, camera_id, "
                             "(qw, qx, qy, qz), (tx, ty, tz), name)",
                             &image_obj, &camera_obj, &im->rotation.w, &im->rotation.x,
                             &im->rotation.y, &im->rotation.z, &im->translation.x,
                             &im->translation.y, &im->translation.z, PyUnicode_FSConverter, &name);
        unsigned long long image_id = 0, camera_id = 0;
        if (ok) {
            image_id = PyLong_Check(image_obj) ? PyLong_AsUnsignedLongLong(image_obj)
                                               : (unsigned long long)-1;
            camera_id = PyLong_Check(camera_obj) ? PyLong_AsUnsignedLongLong(camera_obj)
                                                 : (unsigned long long)-1;
            if (PyErr_Occurred() || image_id > 0xffffffffULL || camera_id > 0xffffffffULL) {
                PyErr_Clear();
                PyErr_Format(
                    PyExc_ValueError,
                    "images[%zd]: image_id and camera_id are integers from 0 to 4294967295", i);
                Py_DECREF(name);
                ok = 0;
            }
        }
        if (!ok) {
            Py_DECREF(seq);
            PyMem_Free(array);
            Py_CLEAR(*names);
            return -1;
        }
        im->image_id = (uint32_t)image_id;
        im->camera_id = (uint32_t)camera_id;
        im->name = PyBytes_AS_STRING(name);
        const int appended = PyList_Append(*names, name);
        Py_DECREF(name);
        if (appended < 0) {
            Py_DECREF(seq);
            PyMem_Free(array);
            Py_CLEAR(*names);
            return -1;
        }
    }
    Py_DECREF(seq);
    out->count = (size_t)n;
    out->images = array;
    return 0;
}

static PyObject *read_posed_images(PyObject *module, PyObject *args)
{
    PyObject *path;
    if (!PyArg_ParseTuple(args, "O&:read_posed_images", PyUnicode_FSConverter, &path))
        return NULL;
    camproj_posed_images images = {0};
    camproj_status s;
    const char *p = PyBytes_AS_STRING(path);
    Py_BEGIN_ALLOW_THREADS s = camproj_posed_images_read(p, &images);
    Py_END_ALLOW_THREADS Py_DECREF(path);
    PyObject *r = s == CAMPROJ_OK ? tuples_of(&images) : cpy_raise(s);
    camproj_posed_images_clear(&images);
    return r;
}

static PyObject *posed_images_from_bytes(PyObject *module, PyObject *args, PyObject *kw)
{
    static char *names[] = {"data", "name", NULL};
    Py_buffer data;
    const char *name = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "y*|z:posed_images_from_bytes", names, &data, &name))
        return NULL;
    camproj_posed_images images = {0};
    camproj_status s = camproj_posed_images_read_memory(data.buf, (size_t)data.len, name, &images);
    PyBuffer_Release(&data);
    PyObject *r = s == CAMPROJ_OK ? tuples_of(&images) : cpy_raise(s);
    camproj_posed_images_clear(&images);
    return r;
}

static PyObject *write_posed_images(PyObject *module, PyObject *args)
{
    PyObject *path, *items, *keep;
    if (!PyArg_ParseTuple(args, "O&O:write_posed_images", PyUnicode_FSConverter, &path, &items))
        return NULL;
    camproj_posed_images images;
    PyObject *r = NULL;
    if (images_of(items, &images, &keep) == 0) {
        camproj_status s;
        const char *p = PyBytes_AS_STRING(path);
        Py_BEGIN_ALLOW_THREADS s = camproj_posed_images_write(&images, p);
        Py_END_ALLOW_THREADS r = s == CAMPROJ_OK ? Py_NewRef(Py_None) : cpy_raise(s);
        PyMem_Free(images.images);
        Py_DECREF(keep);
    }
    Py_DECREF(path);
    return r;
}

static PyObject *posed_images_to_bytes(PyObject *module, PyObject *args)
{
    PyObject *items, *keep;
    if (!PyArg_ParseTuple(args, "O:posed_images_to_bytes", &items))
        return NULL;
    camproj_posed_images images;
    if (images_of(items, &images, &keep) < 0)
        return NULL;
    char *data = NULL;
    size_t size = 0;
    camproj_status s = camproj_posed_images_write_memory(&images, &data, &size);
    PyObject *r =
        s == CAMPROJ_OK ? PyBytes_FromStringAndSize(data, (Py_ssize_t)size) : cpy_raise(s);
    camproj_free(data);
    PyMem_Free(images.images);
    Py_DECREF(keep);
    return r;
}

static PyObject *posed_image_extrinsics(PyObject *module, PyObject *args)
{
    camproj_posed_image im;
    memset(&im, 0, sizeof im);
    if (!PyArg_ParseTuple(args, "(dddd)(ddd):posed_image_extrinsics", &im.rotation.w,
                          &im.rotation.x, &im.rotation.y, &im.rotation.z, &im.translation.x,
                          &im.translation.y, &im.translation.z))
        return NULL;
    camproj_extrinsics e;
    camproj_status s = camproj_posed_image_extrinsics(&im, &e);
    if (s != CAMPROJ_OK)
        return cpy_raise(s);
    return Py_BuildValue("(NN)", cpy_matrix_new(&e.R.m[0][0], 3, 3), cpy_matrix_new(&e.t.x, 3, 0));
}

static PyMethodDef methods[] = {
    {"_read_posed_images", read_posed_images, METH_VARARGS, NULL},
    {"_posed_images_from_bytes", (PyCFunction)(void (*)(void))posed_images_from_bytes,
     METH_VARARGS | METH_KEYWORDS, NULL},
    {"_write_posed_images", write_posed_images, METH_VARARGS, NULL},
    {"_posed_images_to_bytes", posed_images_to_bytes, METH_VARARGS, NULL},
    {"_posed_image_extrinsics", posed_image_extrinsics, METH_VARARGS, NULL},
    {NULL},
};

int cpy_posed_images_init(PyObject *module)
{
    return PyModule_AddFunctions(module, methods);
}
