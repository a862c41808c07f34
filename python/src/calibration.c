/* Calibration files: camproj.read_calibration and camproj.write_calibration over the
 * library's readers and writers (OpenCV YAML/JSON, ROS, COLMAP). Paths are str or
 * os.PathLike (encoded by the file system's encoding). */
#include <string.h>

#include "camproj_python.h"

static int format_arg(PyObject *obj, camproj_calibration_format *out)
{
    *out = CAMPROJ_CALIBRATION_AUTO;
    if (!obj || obj == Py_None)
        return 0;
    const char *s = PyUnicode_Check(obj) ? PyUnicode_AsUTF8(obj) : NULL;
    if (!s || (strcmp(s, "auto") != 0 && !camproj_calibration_format_parse(s, out))) {
        PyErr_Clear();
        return cpy_parse_choice(obj, "format", cpy_calibration_format_names.names, 0);
    }
    return 0;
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
    PyObject *result = NULL, *views = NULL, *camera = NULL;
    camproj_camera cam;
    if ((s = camproj_calibration_get_camera(&cal, CAMPROJ_CALIBRATION_NO_VIEW, &cam)) != CAMPROJ_OK) {
        cpy_raise(s);
        goto done;
    }
    if (!(camera = cpy_camera_wrap(&cam)) || !(views = PyList_New(0)))
        goto done;
    for (size_t v = 0; v < cal.view_count; v++) {
        if ((s = camproj_calibration_get_camera(&cal, v, &cam)) != CAMPROJ_OK) {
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
    PyObject *size = cal.image_width || cal.image_height
                         ? Py_BuildValue("(II)", cal.image_width, cal.image_height)
                         : Py_NewRef(Py_None);
    PyObject *rect = cal.has_rectification ? cpy_matrix_new(&cal.rectification.m[0][0], 3, 3)
                                           : Py_NewRef(Py_None);
    PyObject *proj = cal.has_projection ? cpy_matrix_new(&cal.projection.m[0][0], 3, 4)
                                        : Py_NewRef(Py_None);
    PyObject *board = cal.board_width ? Py_BuildValue("(II)", cal.board_width, cal.board_height)
                                      : Py_NewRef(Py_None);
    result = Py_BuildValue("{sOsOsNsNsNsssIsNsd}", "camera", camera, "views", views, "size", size,
                           "rectification", rect, "projection", proj, "camera_name",
                           cal.camera_name, "camera_id", cal.camera_id, "board", board,
                           "square_size", cal.square_size);
done:
    Py_XDECREF(camera);
    Py_XDECREF(views);
    camproj_calibration_clear(&cal);
    return result;
}

PyObject *cpy_write_calibration(PyObject *module, PyObject *args, PyObject *kw)
{
    static char *names[] = {"path", "camera", "format", NULL};
    PyObject *path, *cam_obj, *format = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O&O|O:write_calibration", names, PyUnicode_FSConverter,
                                     &path, &cam_obj, &format))
        return NULL;
    camproj_calibration_format f;
    camproj_camera cam;
    if (format_arg(format, &f) < 0 || cpy_camera_of(cam_obj, "camera", &cam) < 0) {
        Py_DECREF(path);
        return NULL;
    }
    if (cam.model != CAMPROJ_CAMERA_PERSPECTIVE) {
        Py_DECREF(path);
        PyErr_SetString(PyExc_ValueError, "calibration files hold perspective cameras");
        return NULL;
    }
    camproj_calibration cal = camproj_calibration_empty();
    cal.intrinsics = cam.intrinsics;
    cal.distortion = cam.distortion;
    cal.image_width = cam.image_width;
    cal.image_height = cam.image_height;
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
