/* camproj.Camera: a camproj_camera held by value (plain data: safe to share between
 * threads, never tied to a context), its constructors from OpenCV-style arrays and the seed
 * models, and its attributes. The bulk methods live in points.c, images.c and depth.c. */
#include <math.h>
#include <string.h>

#include "camproj_python.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

PyTypeObject *cpy_camera_type;

static const char *const plane_names[] = {"front", "inverted", NULL};

PyObject *cpy_camera_wrap(const camproj_camera *cam)
{
    cpy_camera *c = PyObject_New(cpy_camera, cpy_camera_type);
    if (!c)
        return NULL;
    c->cam = *cam;
    return (PyObject *)c;
}

int cpy_camera_of(PyObject *obj, const char *arg, camproj_camera *out)
{
    if (!PyObject_TypeCheck(obj, cpy_camera_type)) {
        PyErr_Format(PyExc_TypeError, "%s must be a camproj.Camera, not %.80s", arg,
                     Py_TYPE(obj)->tp_name);
        return -1;
    }
    *out = ((cpy_camera *)obj)->cam;
    return 0;
}

int cpy_intrinsics_from_K(PyObject *k, const char *arg, camproj_intrinsics *out)
{
    double m[9];
    if (cpy_matrix(k, arg, 3, 3, m) < 0)
        return -1;
    if (m[3] != 0 || m[6] != 0 || m[7] != 0 || m[8] != 1) {
        PyErr_Format(PyExc_ValueError, "%s must be a camera matrix [[fx, s, cx], [0, fy, cy], [0, 0, 1]]",
                     arg);
        return -1;
    }
    camproj_status s = camproj_intrinsics_from_pixels(m[0], m[4], m[1], m[2], m[5], out);
    return s == CAMPROJ_OK ? 0 : (cpy_raise(s), -1);
}

PyObject *cpy_intrinsics_to_K(const camproj_intrinsics *k)
{
    double m[9] = {k->fx, k->skew, k->cx, 0, k->fy, k->cy, 0, 0, 1};
    return cpy_matrix_new(m, 3, 3);
}

/* A coefficient vector of any shape with one dimension (n,), (1, n), (n, 1); None: none.
 * Errors say what `model` takes ("a sequence of 4, 5, 8, 12 or 14 numbers"). */
static int coefficients(PyObject *obj, const char *arg, camproj_distortion_model model,
                        double *out, unsigned *count)
{
    *count = 0;
    if (!obj || obj == Py_None)
        return 0;
    char expected[64];
    if (model == CAMPROJ_DISTORTION_BROWN_CONRADY)
        snprintf(expected, sizeof expected, "4, 5, 8, 12 or 14");
    else
        snprintf(expected, sizeof expected, "%u", camproj_distortion_model_count(model));
    PyObject *np = PyImport_ImportModule("numpy");
    PyObject *a = np ? PyObject_CallMethod(np, "ravel", "(O)", obj) : NULL;
    Py_XDECREF(np);
    if (!a)
        goto not_numbers;
    Py_ssize_t n = PyObject_Length(a);
    Py_DECREF(a);
    if (n < 0)
        goto not_numbers;
    if (n > CAMPROJ_MAX_DISTORTION_COEFFS + 2) {
        /* The library names the count it refuses; the binding only bounds its buffer. */
        PyErr_Format(PyExc_ValueError, "%s has %zd coefficients; %s takes %s", arg, n,
                     camproj_distortion_model_name(model), expected);
        return -1;
    }
    if (n == 0)
        return 0;
    if (cpy_matrix(obj, arg, (int)n, 0, out) < 0)
        goto not_numbers;
    *count = (unsigned)n;
    return 0;
not_numbers:
    PyErr_Clear();
    PyErr_Format(PyExc_TypeError, "%s must be a sequence of %s numbers (the %s lens), not %.80s",
                 arg, expected, camproj_distortion_model_name(model), Py_TYPE(obj)->tp_name);
    return -1;
}

/* Extrinsics from rvec/tvec (OpenCV) or R/t; both None: the identity. */
static int extrinsics_from(PyObject *rvec, PyObject *tvec, PyObject *r, PyObject *t,
                           camproj_extrinsics *out)
{
    *out = camproj_extrinsics_identity();
    bool have_r = r && r != Py_None, have_rvec = rvec && rvec != Py_None;
    if (have_r && have_rvec) {
        PyErr_SetString(PyExc_ValueError, "give rvec or R, not both");
        return -1;
    }
    camproj_vec3 tv = {0, 0, 0};
    if (tvec && tvec != Py_None) {
        if (cpy_matrix(tvec, "tvec", 3, 0, &tv.x) < 0)
            return -1;
    }
    if (t && t != Py_None) {
        if (tvec && tvec != Py_None) {
            PyErr_SetString(PyExc_ValueError, "give tvec or t, not both");
            return -1;
        }
        if (cpy_matrix(t, "t", 3, 0, &tv.x) < 0)
            return -1;
    }
    camproj_status s = CAMPROJ_OK;
    if (have_rvec) {
        camproj_vec3 rv;
        if (cpy_matrix(rvec, "rvec", 3, 0, &rv.x) < 0)
            return -1;
        s = camproj_extrinsics_from_rvec_tvec(rv, tv, out);
    } else if (have_r) {
        camproj_mat4 m = {{{0}}};
        double rm[9];
        if (cpy_matrix(r, "R", 3, 3, rm) < 0)
            return -1;
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++)
                m.m[i][j] = rm[3 * i + j];
        }
        m.m[0][3] = tv.x, m.m[1][3] = tv.y, m.m[2][3] = tv.z, m.m[3][3] = 1;
        s = camproj_extrinsics_from_matrix(m, out);
    } else {
        out->t = tv;
    }
    return s == CAMPROJ_OK ? 0 : (cpy_raise(s), -1);
}

int cpy_size_from(PyObject *size, uint32_t *w, uint32_t *h)
{
    *w = *h = 0;
    if (!size || size == Py_None)
        return 0;
    unsigned long long a, b;
    PyObject *seq = PySequence_Fast(size, "size must be (width, height)");
    if (!seq)
        return -1;
    if (PySequence_Fast_GET_SIZE(seq) != 2) {
        Py_DECREF(seq);
        PyErr_SetString(PyExc_ValueError, "size must be (width, height)");
        return -1;
    }
    a = PyLong_AsUnsignedLongLong(PySequence_Fast_GET_ITEM(seq, 0));
    b = PyLong_AsUnsignedLongLong(PySequence_Fast_GET_ITEM(seq, 1));
    Py_DECREF(seq);
    if (PyErr_Occurred() || a > UINT32_MAX || b > UINT32_MAX) {
        PyErr_Clear();
        PyErr_SetString(PyExc_ValueError, "size must be (width, height), integers in [0, 2^32)");
        return -1;
    }
    *w = (uint32_t)a, *h = (uint32_t)b;
    return 0;
}

static PyObject *finish(camproj_camera *cam)
{
    camproj_status s = camproj_camera_validate(cam);
    if (s != CAMPROJ_OK)
        return cpy_raise(s);
    return cpy_camera_wrap(cam);
}

static PyObject *make_perspective(PyObject *k, int model, PyObject *d, PyObject *rvec,
                                  PyObject *tvec, PyObject *r, PyObject *t, PyObject *size,
                                  PyObject *plane)
{
    camproj_camera cam;
    camproj_intrinsics in;
    camproj_extrinsics ex;
    camproj_distortion dist = camproj_distortion_none();
    double coeffs[CAMPROJ_MAX_DISTORTION_COEFFS + 2];
    unsigned n;
    uint32_t w, h;
    if (cpy_intrinsics_from_K(k, "K", &in) < 0 || coefficients(d, "D", (camproj_distortion_model)model, coeffs, &n) < 0 ||
        extrinsics_from(rvec, tvec, r, t, &ex) < 0 || cpy_size_from(size, &w, &h) < 0)
        return NULL;
    if (model != CAMPROJ_DISTORTION_NONE || n) {
        camproj_status s = camproj_distortion_init((camproj_distortion_model)model, coeffs, n, &dist);
        if (s != CAMPROJ_OK)
            return cpy_raise(s);
    }
    camproj_status s = camproj_camera_init_perspective(&in, &ex, &dist, w, h, &cam);
    if (s != CAMPROJ_OK)
        return cpy_raise(s);
    int p = cpy_parse_choice(plane, "image_plane", plane_names, 0);
    if (p < 0)
        return NULL;
    cam.image_plane = (camproj_image_plane)p;
    return finish(&cam);
}

static PyObject *camera_opencv(PyObject *cls, PyObject *args, PyObject *kw)
{
    static char *names[] = {"K", "D", "rvec", "tvec", "size", NULL};
    PyObject *k, *d = Py_None, *rvec = Py_None, *tvec = Py_None, *size = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|OOOO:Camera.opencv", names, &k, &d, &rvec, &tvec,
                                     &size))
        return NULL;
    return make_perspective(k, d == Py_None ? CAMPROJ_DISTORTION_NONE : CAMPROJ_DISTORTION_BROWN_CONRADY,
                            d, rvec, tvec, NULL, NULL, size, NULL);
}

static PyObject *camera_fisheye(PyObject *cls, PyObject *args, PyObject *kw)
{
    static char *names[] = {"K", "D", "rvec", "tvec", "size", NULL};
    PyObject *k, *d, *rvec = Py_None, *tvec = Py_None, *size = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OO|OOO:Camera.fisheye", names, &k, &d, &rvec, &tvec,
                                     &size))
        return NULL;
    return make_perspective(k, CAMPROJ_DISTORTION_KANNALA_BRANDT, d, rvec, tvec, NULL, NULL, size, NULL);
}

static PyObject *camera_perspective(PyObject *cls, PyObject *args, PyObject *kw)
{
    static char *names[] = {"K", "distortion", "coefficients", "rvec", "tvec", "R", "t",
                            "size", "image_plane", NULL};
    PyObject *k, *model = Py_None, *d = Py_None, *rvec = Py_None, *tvec = Py_None, *r = Py_None,
                 *t = Py_None, *size = Py_None, *plane = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|OO$OOOOOO:Camera.perspective", names, &k, &model,
                                     &d, &rvec, &tvec, &r, &t, &size, &plane))
        return NULL;
    int m = cpy_parse_choice(model, "distortion", cpy_distortion_names.names, 0);
    if (m < 0)
        return NULL;
    return make_perspective(k, m, d, rvec, tvec, r, t, size, plane);
}

static PyObject *camera_from_physical(PyObject *cls, PyObject *args, PyObject *kw)
{
    static char *names[] = {"f_mm", "k_u", "k_v", "u0", "v0", "theta", "rvec", "tvec",
                            "R", "t", "size", "image_plane", NULL};
    double f, ku, kv, u0, v0, theta = M_PI / 2;
    PyObject *rvec = Py_None, *tvec = Py_None, *r = Py_None, *t = Py_None, *size = Py_None,
             *plane = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "ddddd|d$OOOOOO:Camera.from_physical", names, &f,
                                     &ku, &kv, &u0, &v0, &theta, &rvec, &tvec, &r, &t, &size,
                                     &plane))
        return NULL;
    camproj_intrinsics in;
    camproj_status s = camproj_intrinsics_from_physical(f, ku, kv, u0, v0, theta, &in);
    if (s != CAMPROJ_OK)
        return cpy_raise(s);
    PyObject *k = cpy_intrinsics_to_K(&in);
    if (!k)
        return NULL;
    PyObject *cam = make_perspective(k, CAMPROJ_DISTORTION_NONE, Py_None, rvec, tvec, r, t, size, plane);
    Py_DECREF(k);
    return cam;
}

static PyObject *camera_affine(PyObject *cls, PyObject *args, PyObject *kw)
{
    static char *names[] = {"M", "size", NULL};
    PyObject *mo, *size = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|O:Camera.affine", names, &mo, &size))
        return NULL;
    camproj_mat34 m;
    uint32_t w, h;
    if (cpy_matrix(mo, "M", 3, 4, &m.m[0][0]) < 0 || cpy_size_from(size, &w, &h) < 0)
        return NULL;
    camproj_camera cam;
    camproj_status s = camproj_camera_init_affine(m, w, h, &cam);
    return s == CAMPROJ_OK ? finish(&cam) : cpy_raise(s);
}

static PyObject *camera_orthographic(PyObject *cls, PyObject *args, PyObject *kw)
{
    static char *names[] = {"sx", "sy", "cx", "cy", "rvec", "tvec", "R", "t", "size", NULL};
    double sx, sy, cx, cy;
    PyObject *rvec = Py_None, *tvec = Py_None, *r = Py_None, *t = Py_None, *size = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "dddd|$OOOOO:Camera.orthographic", names, &sx, &sy,
                                     &cx, &cy, &rvec, &tvec, &r, &t, &size))
        return NULL;
    camproj_extrinsics ex;
    uint32_t w, h;
    if (extrinsics_from(rvec, tvec, r, t, &ex) < 0 || cpy_size_from(size, &w, &h) < 0)
        return NULL;
    camproj_camera cam;
    camproj_status s = camproj_camera_init_orthographic(sx, sy, cx, cy, &ex, w, h, &cam);
    return s == CAMPROJ_OK ? finish(&cam) : cpy_raise(s);
}

static PyObject *camera_weak_perspective(PyObject *self, PyObject *arg)
{
    double z0 = PyFloat_AsDouble(arg);
    if (z0 == -1 && PyErr_Occurred())
        return NULL;
    camproj_camera cam;
    camproj_status s = camproj_camera_init_weak_perspective(&((cpy_camera *)self)->cam, z0, &cam);
    return s == CAMPROJ_OK ? finish(&cam) : cpy_raise(s);
}

static PyObject *camera_with_size(PyObject *self, PyObject *args)
{
    PyObject *size = args;
    if (PyTuple_GET_SIZE(args) == 1)
        size = PyTuple_GET_ITEM(args, 0);
    camproj_camera cam = ((cpy_camera *)self)->cam;
    if (cpy_size_from(size, &cam.image_width, &cam.image_height) < 0)
        return NULL;
    return finish(&cam);
}

static PyObject *camera_to_opencv(PyObject *self, PyObject *unused)
{
    const camproj_camera *c = &((cpy_camera *)self)->cam;
    if (c->model != CAMPROJ_CAMERA_PERSPECTIVE || c->image_plane != CAMPROJ_IMAGE_PLANE_FRONT) {
        PyErr_SetString(PyExc_ValueError, "only a perspective camera with the image plane in front "
                                          "has OpenCV's K, D, rvec, tvec");
        return NULL;
    }
    camproj_vec3 rv, tv;
    camproj_status s = camproj_extrinsics_to_rvec_tvec(&c->extrinsics, &rv, &tv);
    if (s != CAMPROJ_OK)
        return cpy_raise(s);
    return Py_BuildValue("(NNNN)", cpy_intrinsics_to_K(&c->intrinsics),
                         cpy_matrix_new(c->distortion.coeffs, (int)c->distortion.count, 0),
                         cpy_matrix_new(&rv.x, 3, 0), cpy_matrix_new(&tv.x, 3, 0));
}

static PyObject *camera_projection_matrix(PyObject *self, PyObject *unused)
{
    camproj_mat34 p;
    camproj_status s = camproj_camera_projection_matrix(&((cpy_camera *)self)->cam, &p);
    return s == CAMPROJ_OK ? cpy_matrix_new(&p.m[0][0], 3, 4) : cpy_raise(s);
}

static PyObject *camera_optimal_new_K(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"alpha", "new_size", NULL};
    double alpha;
    PyObject *size = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "d|O:optimal_new_K", names, &alpha, &size))
        return NULL;
    uint32_t w, h;
    if (cpy_size_from(size, &w, &h) < 0)
        return NULL;
    camproj_intrinsics k;
    camproj_roi roi;
    camproj_status s = camproj_new_intrinsics_alpha(&((cpy_camera *)self)->cam, alpha, w, h, &k, &roi);
    if (s != CAMPROJ_OK)
        return cpy_raise(s);
    return Py_BuildValue("(N(iiii))", cpy_intrinsics_to_K(&k), roi.x, roi.y, roi.width, roi.height);
}

static PyObject *camera_balanced_new_K(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"balance", "R", "new_size", "fov_scale", NULL};
    double balance = 0, fov_scale = 1;
    PyObject *r = Py_None, *size = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|dOOd:balanced_new_K", names, &balance, &r, &size,
                                     &fov_scale))
        return NULL;
    uint32_t w, h;
    camproj_mat3 rm;
    if (cpy_size_from(size, &w, &h) < 0 || (r != Py_None && cpy_matrix(r, "R", 3, 3, &rm.m[0][0]) < 0))
        return NULL;
    camproj_intrinsics k;
    const camproj_balance_options o = {r != Py_None ? &rm : NULL, balance, fov_scale, w, h};
    camproj_status s = camproj_new_intrinsics_balance(&((cpy_camera *)self)->cam, &o, &k);
    return s == CAMPROJ_OK ? cpy_intrinsics_to_K(&k) : cpy_raise(s);
}

/* ---- attributes ---- */
#define CAM(self) (&((cpy_camera *)(self))->cam)

static PyObject *get_model(PyObject *self, void *u)
{
    return PyUnicode_FromString(cpy_camera_model_names.names[CAM(self)->model]);
}
static PyObject *get_plane(PyObject *self, void *u)
{
    return PyUnicode_FromString(plane_names[CAM(self)->image_plane]);
}
static PyObject *get_K(PyObject *self, void *u)
{
    return cpy_intrinsics_to_K(&CAM(self)->intrinsics);
}
static PyObject *get_intrinsic(PyObject *self, void *which)
{
    const camproj_intrinsics *k = &CAM(self)->intrinsics;
    const double v[5] = {k->fx, k->fy, k->cx, k->cy, k->skew};
    return PyFloat_FromDouble(v[(intptr_t)which]);
}
static PyObject *get_distortion(PyObject *self, void *u)
{
    return PyUnicode_FromString(camproj_distortion_model_name(CAM(self)->distortion.model));
}
static PyObject *get_D(PyObject *self, void *u)
{
    return cpy_matrix_new(CAM(self)->distortion.coeffs, (int)CAM(self)->distortion.count, 0);
}
static PyObject *get_R(PyObject *self, void *u)
{
    return cpy_matrix_new(&CAM(self)->extrinsics.R.m[0][0], 3, 3);
}
static PyObject *get_t(PyObject *self, void *u)
{
    return cpy_matrix_new(&CAM(self)->extrinsics.t.x, 3, 0);
}
static PyObject *get_rvec(PyObject *self, void *u)
{
    camproj_vec3 rv, tv;
    camproj_status s = camproj_extrinsics_to_rvec_tvec(&CAM(self)->extrinsics, &rv, &tv);
    return s == CAMPROJ_OK ? cpy_matrix_new(&rv.x, 3, 0) : cpy_raise(s);
}
static PyObject *get_centre(PyObject *self, void *u)
{
    camproj_pose p;
    camproj_status s = camproj_pose_from_extrinsics(&CAM(self)->extrinsics, &p);
    return s == CAMPROJ_OK ? cpy_matrix_new(&p.t.x, 3, 0) : cpy_raise(s);
}
static PyObject *get_size(PyObject *self, void *u)
{
    const camproj_camera *c = CAM(self);
    if (!c->image_width && !c->image_height)
        Py_RETURN_NONE;
    return Py_BuildValue("(II)", c->image_width, c->image_height);
}
static PyObject *get_reference_depth(PyObject *self, void *u)
{
    if (CAM(self)->model != CAMPROJ_CAMERA_WEAK_PERSPECTIVE)
        Py_RETURN_NONE;
    return PyFloat_FromDouble(CAM(self)->reference_depth);
}
static PyObject *get_affine(PyObject *self, void *u)
{
    if (CAM(self)->model != CAMPROJ_CAMERA_AFFINE)
        Py_RETURN_NONE;
    return cpy_matrix_new(&CAM(self)->affine[0][0], 2, 4);
}

static PyObject *camera_repr(PyObject *self)
{
    const camproj_camera *c = CAM(self);
    char text[256];
    if (c->model == CAMPROJ_CAMERA_AFFINE)
        snprintf(text, sizeof text, "<camproj.Camera affine, size %ux%u>", c->image_width,
                 c->image_height);
    else
        snprintf(text, sizeof text,
                 "<camproj.Camera %s, fx %.6g fy %.6g cx %.6g cy %.6g, lens %s (%u), size %ux%u>",
                 cpy_camera_model_names.names[c->model], c->intrinsics.fx, c->intrinsics.fy, c->intrinsics.cx,
                 c->intrinsics.cy, camproj_distortion_model_name(c->distortion.model), c->distortion.count,
                 c->image_width, c->image_height);
    return PyUnicode_FromString(text);
}

static PyObject *camera_richcompare(PyObject *a, PyObject *b, int op)
{
    if ((op != Py_EQ && op != Py_NE) || !PyObject_TypeCheck(b, cpy_camera_type))
        Py_RETURN_NOTIMPLEMENTED;
    /* Cameras are made field by field from zeroed structs (camproj_camera_init_*), so equal
     * fields compare equal bytewise. */
    bool eq = memcmp(CAM(a), CAM(b), sizeof(camproj_camera)) == 0;
    return PyBool_FromLong(op == Py_EQ ? eq : !eq);
}

#define DOC_POINTS_ARG                                                                      \
    "points: (n, 3) world frame, or any (..., 3): one point (3,), cv2's (n, 1, 3) or "        \
    "(1, n, 3); anything numpy.asarray takes (lists, tuples, __array__; integers as "         \
    "float64). float32 and float64 arrays are read in place in any strides. Results keep "   \
    "the leading shape given: (3,) gives uv (2,), (n, 1, 3) gives (n, 1, 2)."

/* Pickling, for processes of one installation (multiprocessing, Dask workers): the
 * camera's value as bytes, checked for size and validated again when read. */
static PyObject *camera_from_state(PyObject *cls, PyObject *state)
{
    char *data;
    Py_ssize_t size;
    if (PyBytes_AsStringAndSize(state, &data, &size) < 0)
        return NULL;
    if (size != (Py_ssize_t)sizeof(camproj_camera)) {
        PyErr_Format(PyExc_ValueError,
                     "a pickled camera of %zd bytes, this build's are %zu: pickles cross "
                     "processes of one installation only",
                     size, sizeof(camproj_camera));
        return NULL;
    }
    camproj_camera cam;
    memcpy(&cam, data, sizeof cam);
    camproj_status s = camproj_camera_validate(&cam);
    if (s != CAMPROJ_OK)
        return cpy_raise(s);
    return cpy_camera_wrap(&cam);
}

static PyObject *camera_reduce(PyObject *self, PyObject *unused)
{
    PyObject *from = PyObject_GetAttrString((PyObject *)Py_TYPE(self), "_from_state");
    PyObject *state = from ? PyBytes_FromStringAndSize((const char *)&((cpy_camera *)self)->cam,
                                                       sizeof(camproj_camera))
                           : NULL;
    PyObject *r = state ? Py_BuildValue("(O(O))", from, state) : NULL;
    Py_XDECREF(from);
    Py_XDECREF(state);
    return r;
}

static PyMethodDef camera_methods[] = {
    {"_from_state", camera_from_state, METH_O | METH_CLASS, NULL},
    {"__reduce__", camera_reduce, METH_NOARGS, NULL},
    {"opencv", (PyCFunction)(void (*)(void))camera_opencv, METH_VARARGS | METH_KEYWORDS | METH_CLASS,
     "opencv(K, D=None, rvec=None, tvec=None, size=None)\n--\n\n"
     "A camera from OpenCV's calibration: K the 3x3 camera matrix (pixels, OpenCV's pixel "
     "centres), D Brown-Conrady coefficients in OpenCV's order (4, 5, 8, 12 or 14 of "
     "k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4 tx ty; None: no lens), rvec (Rodrigues, radians) "
     "and tvec (world origin in the camera frame) as cv2.projectPoints takes them, size "
     "(width, height) in pixels or None for no image bounds."},
    {"fisheye", (PyCFunction)(void (*)(void))camera_fisheye, METH_VARARGS | METH_KEYWORDS | METH_CLASS,
     "fisheye(K, D, rvec=None, tvec=None, size=None)\n--\n\n"
     "A camera of cv2.fisheye: D the four Kannala-Brandt coefficients k1..k4; the rest as "
     "Camera.opencv."},
    {"perspective", (PyCFunction)(void (*)(void))camera_perspective, METH_VARARGS | METH_KEYWORDS | METH_CLASS,
     "perspective(K, distortion='none', coefficients=None, *, rvec=None, tvec=None, R=None, "
     "t=None, size=None, image_plane='front')\n--\n\n"
     "The general camera K [R* | t*] with any lens: distortion one of camproj.DISTORTION_MODELS "
     "('brown_conrady', 'kannala_brandt', 'unified', 'extended_unified', 'double_sphere', "
     "'fov', 'mei', 'fisheye624', 'thin_prism_fisheye'), coefficients in the order the C "
     "header camproj/distortion.h lists. Extrinsics as rvec/tvec or as R (3x3) and t "
     "(world origin in the camera frame). image_plane 'inverted' is the physical pinhole "
     "(u = -f x / z)."},
    {"from_physical", (PyCFunction)(void (*)(void))camera_from_physical, METH_VARARGS | METH_KEYWORDS | METH_CLASS,
     "from_physical(f_mm, k_u, k_v, u0, v0, theta=1.5707963267948966, *, rvec=None, tvec=None, R=None, "
     "t=None, size=None, image_plane='front')\n--\n\n"
     "A camera from physical units: focal length f_mm (mm), pixel densities k_u, k_v "
     "(pixels per mm), principal point u0, v0 (pixels), theta the angle between the pixel "
     "axes (radians): K = [f k_u, -f k_u cot(theta), u0; 0, f k_v / sin(theta), v0; 0, 0, 1]."},
    {"affine", (PyCFunction)(void (*)(void))camera_affine, METH_VARARGS | METH_KEYWORDS | METH_CLASS,
     "affine(M, size=None)\n--\n\nThe general affine camera: M a 3x4 matrix on world points "
     "whose last row is (0, 0, 0, 1); pixel = M [X; 1]."},
    {"orthographic", (PyCFunction)(void (*)(void))camera_orthographic, METH_VARARGS | METH_KEYWORDS | METH_CLASS,
     "orthographic(sx, sy, cx, cy, *, rvec=None, tvec=None, R=None, t=None, size=None)\n--\n\n"
     "u = sx x + cx, v = sy y + cy in the camera frame; sx, sy pixels per world unit."},
    {"weak_perspective", camera_weak_perspective, METH_O,
     "weak_perspective(reference_depth)\n--\n\nThis perspective camera flattened at depth z0 "
     "> 0 (camera frame, world units): scaled orthographic, the same K, pose, lens and size."},
    {"with_size", camera_with_size, METH_VARARGS,
     "with_size(size)\n--\n\nThe same camera with image size (width, height), or None for "
     "no image bounds."},
    {"to_opencv", camera_to_opencv, METH_NOARGS,
     "to_opencv()\n--\n\n(K, D, rvec, tvec) as OpenCV takes them (D: the lens's coefficients)."},
    {"projection_matrix", camera_projection_matrix, METH_NOARGS,
     "projection_matrix()\n--\n\nThe 3x4 P of the linear part (the lens left out)."},
    {"optimal_new_K", (PyCFunction)(void (*)(void))camera_optimal_new_K, METH_VARARGS | METH_KEYWORDS,
     "optimal_new_K(alpha, new_size=None)\n--\n\ncv2.getOptimalNewCameraMatrix: alpha 0 keeps "
     "only valid pixels, 1 every source pixel. Returns (K, roi) with roi (x, y, w, h)."},
    {"balanced_new_K", (PyCFunction)(void (*)(void))camera_balanced_new_K, METH_VARARGS | METH_KEYWORDS,
     "balanced_new_K(balance=0, R=None, new_size=None, fov_scale=1)\n--\n\n"
     "cv2.fisheye.estimateNewCameraMatrixForUndistortRectify: balance between the focal "
     "lengths of the image's edge (0) and of its corners (1)."},
    {"distort_normalized", cpy_camera_distort_normalized, METH_O,
     "distort_normalized(xy)\n--\n\nThe lens on one normalised point (x / z, y / z): "
     "(distorted (2,), Status). Status.OUT_OF_DOMAIN beyond the lens's valid domain."},
    {"undistort_normalized", (PyCFunction)(void (*)(void))cpy_camera_undistort_normalized,
     METH_VARARGS | METH_KEYWORDS,
     "undistort_normalized(xy, *, max_iterations=None, tolerance=None)\n--\n\n"
     "The inverse lens on one distorted normalised point: (undistorted (2,), Status, "
     "iterations the solver took)."},
    {"valid_domain", cpy_camera_valid_domain, METH_NOARGS,
     "valid_domain()\n--\n\n(valid_radius, valid_distorted_radius): the normalised radii "
     "within which the lens is one-to-one (inf when it is everywhere)."},
    {"valid_angle", cpy_camera_valid_angle, METH_NOARGS,
     "valid_angle()\n--\n\nThe largest angle from the axis (radians) the lens maps."},
    {"weak_perspective_reference_depth", cpy_camera_weak_perspective_reference_depth, METH_O,
     "weak_perspective_reference_depth(points)\n--\n\nThe mean camera-frame depth of the "
     "finite points in front: the usual z0 of weak_perspective()."},
    {"weak_perspective_error", (PyCFunction)(void (*)(void))cpy_camera_weak_perspective_error,
     METH_VARARGS | METH_KEYWORDS,
     "weak_perspective_error(points, reference_depth=None)\n--\n\nHow far the weak "
     "perspective at reference_depth (None: the points' mean depth) is from this camera on "
     "points: a dict points_used, reference_depth, min_depth, max_depth, max_lateral, "
     "error_bound_px, max_error_px, mean_error_px."},
    {"depth_rays", (PyCFunction)(void (*)(void))cpy_camera_depth_rays, METH_VARARGS | METH_KEYWORDS,
     "depth_rays(*, measure='z', max_iterations=None, tolerance=None, ctx=None)\n--\n\n"
     "camproj.DepthRays(self, ...): every pixel's ray, for depth images frame after frame."},
    {"may_see_box", (PyCFunction)(void (*)(void))cpy_camera_may_see_box, METH_VARARGS | METH_KEYWORDS,
     "may_see_box(lo, hi, margin=0.0)\n--\n\n"
     "Whether any point of the world box [lo, hi] (corners (3,)) may project within margin "
     "pixels of this camera's image (it needs an image size): False only when none can, as "
     "ColorAccumulator skips tiles; True for lenses that see 180 degrees or more and for "
     "parallel projections. For tiling a cloud yourself (camproj.dask's chunks)."},
    {"depth_to_points", (PyCFunction)(void (*)(void))cpy_camera_depth_to_points, METH_VARARGS | METH_KEYWORDS,
     "depth_to_points(depth, color=None, *, measure='z', frame='world', units_per_metre=0, "
     "empty_value=0, dtype=None, max_iterations=None, tolerance=None, ctx=None)\n--\n\n"
     "A depth image of this camera's size back to its cloud (cv2.rgbd.depthTo3d, with the "
     "lens): DepthRays made for one call, see DepthRays.to_points."},
    {"project", (PyCFunction)(void (*)(void))cpy_camera_project, METH_VARARGS | METH_KEYWORDS,
     "project(points, out=None, ctx=None)\n--\n\n"
     "World points to pixels, as cv2.projectPoints.\n\n" DOC_POINTS_ARG "\n"
     "Returns Projection(uv, depth, status): uv (n, 2) pixels (OpenCV's pixel centres), depth "
     "(n,) the camera-frame z, status (n,) uint8 camproj.Status per point (OK; "
     "BEHIND_CAMERA, NONFINITE, OUT_OF_DOMAIN, OUTSIDE_IMAGE with uv still written where "
     "defined); .counts a dict {Status: n}. Results have the points' dtype.\n"
     "out: (uv, depth, status) arrays to write into (entries None: not computed); the same "
     "arrays are returned. Nothing is written when the call fails. The GIL is released."},
    {"unproject", (PyCFunction)(void (*)(void))cpy_camera_unproject, METH_VARARGS | METH_KEYWORDS,
     "unproject(pixels, depth, out=None, ctx=None, *, max_iterations=None, tolerance=None)\n--\n\n"
     "Pixels (n, 2) and their camera-frame depths (n,) back to world points (n, 3); any "
     "leading shape, as project's points (a pixel (2,) and a depth give a point (3,)).\n"
     "Returns PointsResult(points, status) with .counts. The lens is inverted by Newton "
     "steps: max_iterations in 1..1000 (None: 50), tolerance in pixels, > 0 (None: 1e-10). "
     "The GIL is released."},
    {"undistort_points", (PyCFunction)(void (*)(void))cpy_camera_undistort_points, METH_VARARGS | METH_KEYWORDS,
     "undistort_points(pixels, R=None, P=None, out=None, ctx=None, *, max_iterations=None, "
     "tolerance=None)\n--\n\n"
     "cv2.undistortPoints: distorted pixels (n, 2) (or (..., 2): (n, 1, 2), (1, n, 2), one "
     "(2,); results keep that shape) to ideal ones, normalised (P None) or in "
     "the camera P (3x3 or 3x4, its left 3x3 used), after the rectification R. Returns "
     "PointsResult(points, status) with .counts; NOT_CONVERGED and OUT_OF_DOMAIN mark "
     "pixels the lens cannot invert. max_iterations and tolerance as unproject's. The GIL is "
     "released."},
    {"jacobians", (PyCFunction)(void (*)(void))cpy_camera_jacobians, METH_VARARGS | METH_KEYWORDS,
     "jacobians(points, ctx=None, *, opencv=False, rvec=None)\n--\n\n"
     "Derivatives of the projection at each point. Returns Jacobians(uv, point, rotation, "
     "translation, intrinsics, lens, status): uv (n, 2); point, rotation (by rvec), "
     "translation (by tvec) (n, 2, 3); intrinsics (n, 2, 5) by fx fy cx cy skew; lens "
     "(n, 2, count); all float64. opencv=True returns (J, status) with J (2n, 10 + count) "
     "in cv2.projectPoints' layout (rvec, tvec, fx fy cx cy, the coefficients; "
     "Brown-Conrady or no lens). The rotation columns are by rvec: the one given to "
     "cv2.projectPoints (any length; it must give the camera's R), or None for R's own "
     "(|rvec| <= pi), the one `rotation` is always by."},
    {"undistort_map", (PyCFunction)(void (*)(void))cpy_camera_undistort_map, METH_VARARGS | METH_KEYWORDS,
     "undistort_map(size=None, R=None, new_K=None, projection='pinhole', out=None, ctx=None)\n--\n\n"
     "cv2.initUndistortRectifyMap: for each pixel of the new image (size (w, h), None: the "
     "camera's), the source pixel it samples. Returns MapResult(map, status): map (h, w, 2) "
     "float32 (cv2.remap takes it as map1 with map2 None), NaN where status is not OK. "
     "projection: 'pinhole', 'cylindrical', 'equirectangular' or 'stereographic'. "
     "The GIL is released."},
    {"render_depth", (PyCFunction)(void (*)(void))cpy_camera_render_depth, METH_VARARGS | METH_KEYWORDS,
     "render_depth(points, size=None, *, dtype='float32', measure='z', min_depth=0, "
     "max_depth=0, splat_radius=0, units_per_metre=1000, empty_value=0, index=False, "
     "hits=False, out=None, ctx=None)\n--\n\n"
     "A z-buffered depth image of points (n, 3) or ResidentPoints: the nearest point per "
     "pixel. size (w, h): for a camera without an image size (else the camera's). dtype float32 (world units) or uint16 (depth x units_per_metre). measure 'z' "
     "(camera-frame z) or 'range' (distance). Returns DepthResult(depth, index, hits) "
     "(index: uint32 point per pixel, 0xFFFFFFFF where none; hits: points per pixel) with "
     ".counts. The GIL is released."},
    {"sample_colors", (PyCFunction)(void (*)(void))cpy_camera_sample_colors, METH_VARARGS | METH_KEYWORDS,
     "sample_colors(points, image, *, interpolation='bilinear', border='constant', "
     "border_value=0, occlusion_aware=False, depth=None, tolerance=None, "
     "relative_tolerance=None, splat_radius=0, measure='z', out=None, ctx=None)\n--\n\n"
     "Colours points (n, 3) from an image of this camera (h, w[, c]) uint8, uint16 or "
     "float32, sampled at their projections as camproj.remap samples (exact bilinear, "
     "OpenCV's pixel centres). occlusion_aware: only points the depth image (given, or "
     "rendered from the points with splat_radius) does not hide by more than tolerance "
     "(world units) + relative_tolerance x depth (each finite and >= 0; None: 0); the others "
     "get Status.OCCLUDED. Returns "
     "ColorsResult(colors (n, c) of the image's dtype, zeros / NaN where not sampled, "
     "status) with .counts. The GIL is released."},
    {"visibility", (PyCFunction)(void (*)(void))cpy_camera_visibility, METH_VARARGS | METH_KEYWORDS,
     "visibility(points, depth=None, *, tolerance=None, relative_tolerance=None, "
     "splat_radius=0, measure='z', out=None, ctx=None)\n--\n\n"
     "Which points (n, 3) the camera sees: Status.OK, OCCLUDED behind the depth image "
     "(float32 in world units or uint16 millimetres; None: rendered from the points), or "
     "the projection's status; tolerances as sample_colors'. Returns VisibilityResult(status) "
     "with .counts. The GIL is released."},
    {NULL},
};

static PyGetSetDef camera_getset[] = {
    {"model", get_model, NULL, "str: 'perspective', 'weak_perspective' or 'affine'.", NULL},
    {"image_plane", get_plane, NULL, "str: 'front' (u = f x / z, OpenCV) or 'inverted'.", NULL},
    {"K", get_K, NULL, "(3, 3) float64: the intrinsics matrix, pixels.", NULL},
    {"fx", get_intrinsic, NULL, "float: focal length along u, pixels.", (void *)0},
    {"fy", get_intrinsic, NULL, "float: focal length along v, pixels.", (void *)1},
    {"cx", get_intrinsic, NULL, "float: principal point u, pixels (OpenCV's pixel centres).", (void *)2},
    {"cy", get_intrinsic, NULL, "float: principal point v, pixels.", (void *)3},
    {"skew", get_intrinsic, NULL, "float: K[0][1], pixels.", (void *)4},
    {"distortion", get_distortion, NULL, "str: the lens model (camproj.DISTORTION_MODELS).", NULL},
    {"D", get_D, NULL, "(count,) float64: the lens coefficients, OpenCV's order.", NULL},
    {"R", get_R, NULL, "(3, 3) float64: world -> camera rotation R*.", NULL},
    {"t", get_t, NULL, "(3,) float64: the world origin in the camera frame (tvec), world units.", NULL},
    {"tvec", get_t, NULL, "(3,) float64: as t.", NULL},
    {"rvec", get_rvec, NULL, "(3,) float64: R as a Rodrigues vector, radians.", NULL},
    {"centre", get_centre, NULL, "(3,) float64: the camera centre in the world, -R^T t.", NULL},
    {"size", get_size, NULL, "(width, height) in pixels, or None: no image bounds.", NULL},
    {"reference_depth", get_reference_depth, NULL,
     "float: weak perspective's z0 (camera frame, world units); None for other models.", NULL},
    {"affine_matrix", get_affine, NULL, "(2, 4) float64: an affine camera's rows; else None.", NULL},
    {NULL},
};

static PyObject *camera_new_refused(PyTypeObject *t, PyObject *a, PyObject *k)
{
    PyErr_SetString(PyExc_TypeError, "make cameras with Camera.opencv, Camera.fisheye, "
                                     "Camera.perspective, Camera.from_physical, Camera.affine, "
                                     "Camera.orthographic or camproj.read_calibration");
    return NULL;
}

static PyType_Slot camera_slots[] = {
    {Py_tp_doc,
     "A camera: intrinsics (pixels), lens, extrinsics (world -> camera) and image size.\n\n"
     "A plain value: never modified (with_size and weak_perspective make new ones), safe "
     "to share between threads and contexts. Made by the class methods opencv, fisheye, "
     "perspective, from_physical, affine, orthographic, or read from a calibration file."},
    {Py_tp_new, camera_new_refused},
    {Py_tp_methods, camera_methods},
    {Py_tp_getset, camera_getset},
    {Py_tp_repr, camera_repr},
    {Py_tp_richcompare, camera_richcompare},
    {0, NULL},
};

int cpy_camera_init_type(PyObject *module)
{
    static PyType_Spec spec = {"camproj.Camera", sizeof(cpy_camera), 0, Py_TPFLAGS_DEFAULT,
                               camera_slots};
    cpy_camera_type = (PyTypeObject *)PyType_FromSpec(&spec);
    if (!cpy_camera_type)
        return -1;
    return PyModule_AddObjectRef(module, "Camera", (PyObject *)cpy_camera_type);
}
