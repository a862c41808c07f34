/* The Camera methods of one point or one number: the lens on normalised coordinates
 * (distort_normalized, undistort_normalized), its valid domain, and the weak-perspective
 * reference depth and error report of a cloud. */
#include <string.h>

#include "camproj_python.h"

#define FLOATS ((1u << CAMPROJ_SCALAR_FLOAT32) | (1u << CAMPROJ_SCALAR_FLOAT64))

static const camproj_camera *camera(PyObject *self)
{
    return &((cpy_camera *)self)->cam;
}

static PyObject *status_of(camproj_point_status st)
{
    return PyObject_CallFunction(cpy_status_enum, "i", (int)st);
}

PyObject *cpy_camera_distort_normalized(PyObject *self, PyObject *arg)
{
    camproj_vec2 p, out;
    if (cpy_matrix(arg, "xy", 2, 0, &p.x) < 0)
        return NULL;
    camproj_point_status st;
    camproj_status s = camproj_distort_normalized(&camera(self)->distortion, p, &out, &st);
    if (s != CAMPROJ_OK)
        return cpy_raise(s);
    return Py_BuildValue("(NN)", cpy_matrix_new(&out.x, 2, 0), status_of(st));
}

PyObject *cpy_camera_undistort_normalized(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"xy", "max_iterations", "tolerance", NULL};
    PyObject *xy, *iterations = Py_None, *tolerance = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|$OO:undistort_normalized", names, &xy, &iterations,
                                     &tolerance))
        return NULL;
    camproj_vec2 p, out;
    camproj_solver_options crit;
    if (cpy_matrix(xy, "xy", 2, 0, &p.x) < 0 || cpy_criteria_from(iterations, tolerance, &crit) < 0)
        return NULL;
    camproj_point_status st;
    unsigned iters = 0;
    camproj_status s = camproj_undistort_normalized(&camera(self)->distortion, p, &crit, &out, &st, &iters);
    if (s != CAMPROJ_OK)
        return cpy_raise(s);
    return Py_BuildValue("(NNI)", cpy_matrix_new(&out.x, 2, 0), status_of(st), iters);
}

PyObject *cpy_camera_valid_domain(PyObject *self, PyObject *unused)
{
    double r, rd;
    camproj_status s = camproj_distortion_valid_domain(&camera(self)->distortion, &r, &rd);
    return s == CAMPROJ_OK ? Py_BuildValue("(dd)", r, rd) : cpy_raise(s);
}

PyObject *cpy_camera_valid_angle(PyObject *self, PyObject *unused)
{
    double a;
    camproj_status s = camproj_distortion_valid_angle(&camera(self)->distortion, &a);
    return s == CAMPROJ_OK ? PyFloat_FromDouble(a) : cpy_raise(s);
}

/* The whole cloud `obj` as one view (packed when the library cannot read it in place). */
static int cloud_view(PyObject *obj, cpy_array *a, void **packed, camproj_input_view *v)
{
    if (cpy_array_get(obj, "points", false, SIZE_MAX, 3, FLOATS, a) < 0)
        return -1;
    if (cpy_array_whole_view(a, packed, v) < 0) {
        cpy_array_release(a);
        return -1;
    }
    return 0;
}

PyObject *cpy_camera_weak_perspective_reference_depth(PyObject *self, PyObject *points)
{
    cpy_array a;
    void *packed;
    camproj_input_view v;
    if (cloud_view(points, &a, &packed, &v) < 0)
        return NULL;
    double z0 = 0;
    camproj_status s;
    const camproj_camera *cam = camera(self);
    Py_BEGIN_ALLOW_THREADS
    s = camproj_weak_perspective_reference_depth(cam, &v, &z0);
    Py_END_ALLOW_THREADS
    PyMem_RawFree(packed);
    cpy_array_release(&a);
    return s == CAMPROJ_OK ? PyFloat_FromDouble(z0) : cpy_raise(s);
}

PyObject *cpy_camera_weak_perspective_error(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"points", "reference_depth", NULL};
    PyObject *points, *z0_obj = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|O:weak_perspective_error", names, &points, &z0_obj))
        return NULL;
    double z0 = 0.0;
    if (z0_obj != Py_None && (z0 = PyFloat_AsDouble(z0_obj)) == -1.0 && PyErr_Occurred())
        return NULL;
    cpy_array a;
    void *packed;
    camproj_input_view v;
    if (cloud_view(points, &a, &packed, &v) < 0)
        return NULL;
    camproj_status s = CAMPROJ_OK;
    camproj_weak_perspective_report r;
    memset(&r, 0, sizeof r);
    const camproj_camera *cam = camera(self);
    bool given = z0_obj != Py_None;
    Py_BEGIN_ALLOW_THREADS
    if (!given)
        s = camproj_weak_perspective_reference_depth(cam, &v, &z0);
    if (s == CAMPROJ_OK)
        s = camproj_weak_perspective_error(cam, z0, &v, &r);
    Py_END_ALLOW_THREADS
    PyMem_RawFree(packed);
    cpy_array_release(&a);
    if (s != CAMPROJ_OK)
        return cpy_raise(s);
    return Py_BuildValue("{snsdsdsdsdsdsdsd}", "points_used", (Py_ssize_t)r.points_used,
                         "reference_depth", r.reference_depth, "min_depth", r.min_depth, "max_depth",
                         r.max_depth, "max_lateral", r.max_lateral, "error_bound_px", r.error_bound_px,
                         "max_error_px", r.max_error_px, "mean_error_px", r.mean_error_px);
}
