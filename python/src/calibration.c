/* Calibration files: camproj.read_calibration and camproj.write_calibration over the
 * library's readers and writers (OpenCV YAML/JSON, ROS, COLMAP). Paths are str or
 * os.PathLike (encoded by the file system's encoding). */
#include <string.h>

#include "camproj_python.h"

static int format_arg(PyObject *obj, camproj_calibration_format *out)
{
    int f = cpy_parse_format(obj, cpy_calibration_format_names.names);
    *out = (camproj_calibration_format)(f < 0 ? 0 : f);
    return f < 0 ? -1 : 0;
}

/* The calibration's contents as the dict camproj.Calibration is made from; clears `cal`. */
static PyObject *calibration_dict(camproj_calibration *cal)
{
    camproj_status s;
    PyObject *result = NULL, *views = NULL, *camera = NULL;
    camproj_camera cam;
    if ((s = camproj_calibration_get_camera(cal, CAMPROJ_CALIBRATION_NO_VIEW, &cam)) != CAMPROJ_OK) {
        cpy_raise(s);
        goto done;
    }
    if (!(camera = cpy_camera_wrap(&cam)) || !(views = PyList_New(0)))
        goto done;
    for (size_t v = 0; v < cal->view_count; v++) {
        if ((s = camproj_calibration_get_camera(cal, v, &cam)) != CAMPROJ_OK) {
            cpy_raise(s);
            goto done;
        }
        PyObject *c = cpy_camera_wrap(&cam);
        if (!c || PyList_Append(views, c) < 0) {
            Py_XDECREF(c);
            goto done;
        }
        Py_DECREF(c);
    }
    PyObject *size = cal->image_width || cal->image_height
                         ? Py_BuildValue("(II)", cal->image_width, cal->image_height)
                         : Py_NewRef(Py_None);
    PyObject *rect = cal->has_rectification ? cpy_matrix_new(&cal->rectification.m[0][0], 3, 3)
                                           : Py_NewRef(Py_None);
    PyObject *proj = cal->has_projection ? cpy_matrix_new(&cal->projection.m[0][0], 3, 4)
                                        : Py_NewRef(Py_None);
    PyObject *board = cal->board_width ? Py_BuildValue("(II)", cal->board_width, cal->board_height)
                                      : Py_NewRef(Py_None);
    result = Py_BuildValue("{sOsOsNsNsNsssIsNsd}", "camera", camera, "views", views, "size", size,
                           "rectification", rect, "projection", proj, "camera_name",
                           cal->camera_name, "camera_id", cal->camera_id, "board", board,
                           "square_size", cal->square_size);
done:
    Py_XDECREF(camera);
    Py_XDECREF(views);
    camproj_calibration_clear(cal);
    return result;
}


PyObject *cpy_read_calibration(PyObject *module, PyObject *args, PyObject *kw)
{
    static char *names[] = {"path", "format", NULL};
    PyObject *path, *format = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O&|O:read_calibration", names, PyUnicode_FSConverter,
                                     &path, &format))
        return NULL;
    camproj_calibration_format f;
    if (format_arg(format, &f) < 0) {
        Py_DECREF(path);
        return NULL;
    }
    camproj_calibration cal = camproj_calibration_empty();
    camproj_status s;
    const char *p = PyBytes_AS_STRING(path);
    Py_BEGIN_ALLOW_THREADS
    s = camproj_calibration_read(p, f, &cal);
    Py_END_ALLOW_THREADS
    Py_DECREF(path);
    if (s != CAMPROJ_OK)
        return cpy_raise(s);
    return calibration_dict(&cal);
}

/* The calibration a file holds of a perspective Camera: its intrinsics, lens and size. */
static int calibration_of(PyObject *cam_obj, camproj_calibration *cal)
{
    camproj_camera cam;
    if (cpy_camera_of(cam_obj, "camera", &cam) < 0)
        return -1;
    if (cam.model != CAMPROJ_CAMERA_PERSPECTIVE) {
        PyErr_SetString(PyExc_ValueError, "calibration files hold perspective cameras");
        return -1;
    }
    *cal = camproj_calibration_empty();
    cal->intrinsics = cam.intrinsics;
    cal->distortion = cam.distortion;
    cal->image_width = cam.image_width;
    cal->image_height = cam.image_height;
    return 0;
}

PyObject *cpy_write_calibration(PyObject *module, PyObject *args, PyObject *kw)
{
    static char *names[] = {"path", "camera", "format", NULL};
    PyObject *path, *cam_obj, *format = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O&O|O:write_calibration", names, PyUnicode_FSConverter,
                                     &path, &cam_obj, &format))
        return NULL;
    camproj_calibration_format f;
    camproj_calibration cal;
    if (format_arg(format, &f) < 0 || calibration_of(cam_obj, &cal) < 0) {
        Py_DECREF(path);
        return NULL;
    }
    camproj_status s;
    const char *p = PyBytes_AS_STRING(path);
    Py_BEGIN_ALLOW_THREADS
    s = camproj_calibration_write(&cal, p, f);
    Py_END_ALLOW_THREADS
    Py_DECREF(path);
    if (s != CAMPROJ_OK)
        return cpy_raise(s);
    Py_RETURN_NONE;
}

PyObject *cpy_calibration_from_bytes(PyObject *module, PyObject *args, PyObject *kw)
{
    static char *names[] = {"data", "format", "name", NULL};
    Py_buffer data;
    PyObject *format = Py_None;
    const char *name = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "y*|Oz:calibration_from_bytes", names, &data, &format, &name))
        return NULL;
    camproj_calibration_format f;
    PyObject *r = NULL;
    if (format_arg(format, &f) == 0) {
        camproj_calibration cal = camproj_calibration_empty();
        camproj_status s = camproj_calibration_read_memory(data.buf, (size_t)data.len, name, f, &cal);
        r = s == CAMPROJ_OK ? calibration_dict(&cal) : cpy_raise(s);
    }
    PyBuffer_Release(&data);
    return r;
}

PyObject *cpy_calibration_to_bytes(PyObject *module, PyObject *args, PyObject *kw)
{
    static char *names[] = {"camera", "format", NULL};
    PyObject *cam_obj, *format;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OO:calibration_to_bytes", names, &cam_obj, &format))
        return NULL;
    camproj_calibration_format f;
    camproj_calibration cal;
    if (format_arg(format, &f) < 0 || calibration_of(cam_obj, &cal) < 0)
        return NULL;
    char *data = NULL;
    size_t size = 0;
    camproj_status s = camproj_calibration_write_memory(&cal, f, &data, &size);
    PyObject *r = s == CAMPROJ_OK ? PyBytes_FromStringAndSize(data, (Py_ssize_t)size) : cpy_raise(s);
    camproj_free(data);
    return r;
}
