/* camproj.stereo_rectify: cv2.stereoRectify (and cv2.fisheye.stereoRectify for a
 * Kannala-Brandt pair) over camproj_stereo_rectify, with cv2's names, meanings and shapes:
 * R1, R2 (3, 3), P1, P2 (3, 4), Q (4, 4), roi1, roi2 (x, y, w, h). */
#include <math.h>

#include "camproj_python.h"

static PyTypeObject *rectification_type;

static PyObject *roi_tuple(const camproj_roi *r)
{
    return Py_BuildValue("(iiii)", r->x, r->y, r->width, r->height);
}

static PyObject *stereo_rectify(PyObject *module, PyObject *args, PyObject *kw)
{
    static char *names[] = {"first", "second", "R", "T", "alpha", "size", "zero_disparity",
                            "balance", "fov_scale", NULL};
    PyObject *first, *second, *r_obj, *t_obj, *alpha = Py_None, *size = Py_None;
    int zero_disparity = 1;
    double balance = 0.0, fov_scale = 1.0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OOOO|$OOpdd:stereo_rectify", names, &first, &second,
                                     &r_obj, &t_obj, &alpha, &size, &zero_disparity, &balance,
                                     &fov_scale))
        return NULL;
    camproj_camera a, b;
    camproj_extrinsics rel;
    if (cpy_camera_of(first, "first", &a) < 0 || cpy_camera_of(second, "second", &b) < 0 ||
        cpy_matrix(r_obj, "R", 3, 3, &rel.R.m[0][0]) < 0 || cpy_matrix(t_obj, "T", 3, 0, &rel.t.x) < 0)
        return NULL;
    camproj_stereo_options o = camproj_stereo_options_default();
    o.nonzero_disparity = !zero_disparity;
    if (alpha != Py_None) {
        o.alpha = PyFloat_AsDouble(alpha);
        if (o.alpha == -1.0 && PyErr_Occurred())
            return NULL;
        /* cv2's alpha -1 is "no scaling", as None is here. */
        o.use_alpha = o.alpha != -1.0;
        if (!o.use_alpha)
            o.alpha = 0.0;
    }
    if (size != Py_None && cpy_size_from(size, &o.new_width, &o.new_height) < 0)
        return NULL;
    o.balance = balance;
    o.fov_scale = fov_scale;
    camproj_stereo_rectification out;
    camproj_status s = camproj_stereo_rectify(&a, &b, &rel, &o, &out);
    if (s != CAMPROJ_OK)
        return cpy_raise(s);
    PyObject *items[8] = {
        cpy_matrix_new(&out.R1.m[0][0], 3, 3), cpy_matrix_new(&out.R2.m[0][0], 3, 3),
        cpy_matrix_new(&out.P1.m[0][0], 3, 4), cpy_matrix_new(&out.P2.m[0][0], 3, 4),
        cpy_matrix_new(&out.Q.m[0][0], 4, 4),  roi_tuple(&out.roi1),
        roi_tuple(&out.roi2),                  PyBool_FromLong(out.vertical)};
    PyObject *result = PyStructSequence_New(rectification_type);
    for (int i = 0; i < 8; i++)
        if (!items[i])
            Py_CLEAR(result);
    for (int i = 0; i < 8; i++) {
        if (result)
            PyStructSequence_SET_ITEM(result, i, items[i]);
        else
            Py_XDECREF(items[i]);
    }
    return result;
}

static PyMethodDef methods[] = {
    {"stereo_rectify", (PyCFunction)(void (*)(void))stereo_rectify, METH_VARARGS | METH_KEYWORDS,
     "stereo_rectify(first, second, R, T, *, alpha=None, size=None, zero_disparity=True, "
     "balance=0.0, fov_scale=1.0)\n--\n\n"
     "cv2.stereoRectify of two perspective cameras with image sizes (lens none or "
     "brown_conrady) or cv2.fisheye.stereoRectify of two kannala_brandt ones (balance, "
     "fov_scale). R, T: the second camera's pose from the first's frame (X2 = R X1 + T, "
     "cv2.stereoCalibrate's). alpha None (or -1) no scaling, else in [0, 1]; size the "
     "rectified images' (width, height), None the source's. Returns StereoRectification("
     "R1, R2, P1, P2, Q, roi1, roi2) with cv2's meanings and shapes (unpacks as cv2's "
     "seven values), and .vertical: whether the baseline is vertical."},
    {NULL},
};

int cpy_stereo_init(PyObject *module)
{
    static PyStructSequence_Field fields[] = {
        {"R1", "(3, 3): the first camera's rectification rotation"},
        {"R2", "(3, 3): the second camera's"},
        {"P1", "(3, 4): the first rectified camera's projection"},
        {"P2", "(3, 4): the second's, its baseline term in column 3"},
        {"Q", "(4, 4): disparity to depth (cv2.reprojectImageTo3D)"},
        {"roi1", "(x, y, w, h): the first rectified image's valid pixels"},
        {"roi2", "(x, y, w, h): the second's"},
        {"vertical", "bool: the baseline is vertical"},
        {NULL, NULL}};
    static PyStructSequence_Desc desc = {"camproj.StereoRectification",
                                         "cv2.stereoRectify's results.", fields, 7};
    rectification_type = PyStructSequence_NewType(&desc);
    if (!rectification_type ||
        PyModule_AddObjectRef(module, "StereoRectification", (PyObject *)rectification_type) < 0)
        return -1;
    return PyModule_AddFunctions(module, methods);
}
