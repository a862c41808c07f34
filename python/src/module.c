/* The module camproj._camproj: its types, the Status enum, the result types and the
 * module-level functions. camproj/__init__.py re-exports it. */
#include <string.h>
#include <time.h>

#include "camproj_python.h"

PyObject *cpy_status_enum;
/* Status's members by value, looked up once: calling the enum per call costs microseconds. */
static PyObject *status_members[CAMPROJ_POINT_STATUS_COUNT];
PyTypeObject *cpy_projection_type, *cpy_points_result_type, *cpy_map_result_type,
    *cpy_depth_result_type, *cpy_jacobians_type, *cpy_colors_type, *cpy_visibility_type;

int cpy_parse_choice(PyObject *value, const char *arg, const char *const *names, int fallback)
{
    if (!value || value == Py_None)
        return fallback;
    const char *s = PyUnicode_Check(value) ? PyUnicode_AsUTF8(value) : NULL;
    if (s) {
        for (int i = 0; names[i]; i++)
            if (strcmp(s, names[i]) == 0)
                return i;
    }
    PyErr_Clear();
    char allowed[256] = "";
    for (int i = 0; names[i]; i++) {
        strncat(allowed, i ? ", '" : "'", sizeof allowed - strlen(allowed) - 1);
        strncat(allowed, names[i], sizeof allowed - strlen(allowed) - 1);
        strncat(allowed, "'", sizeof allowed - strlen(allowed) - 1);
    }
    PyErr_Format(PyExc_ValueError, "%s must be one of %s, not %R", arg, allowed, value);
    return -1;
}

int cpy_out_items(PyObject *out, size_t min, size_t n, const char *what, PyObject **items)
{
    for (size_t i = 0; i < n; i++)
        items[i] = NULL;
    /* A tuple or a list: its items are owned by `out`, which the call's arguments hold. */
    if (!PyTuple_Check(out) && !PyList_Check(out)) {
        PyErr_Format(PyExc_TypeError, "out must be a tuple %s, not %.80s", what, Py_TYPE(out)->tp_name);
        return -1;
    }
    size_t got = (size_t)PySequence_Fast_GET_SIZE(out);
    if (got < min || got > n) {
        PyErr_Format(PyExc_ValueError, "out must be a tuple %s, not of %zu entries", what, got);
        return -1;
    }
    for (size_t i = 0; i < got; i++)
        items[i] = PySequence_Fast_GET_ITEM(out, i);
    return 0;
}

void cpy_counts_add(camproj_point_counts *sum, const camproj_point_counts *c)
{
    for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++)
        sum->counts[s] += c->counts[s];
}

PyObject *cpy_counts_dict(const camproj_point_counts *c)
{
    PyObject *d = PyDict_New();
    if (!d)
        return NULL;
    for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++) {
        if (!c->counts[s])
            continue;
        PyObject *n = PyLong_FromSize_t(c->counts[s]);
        if (!n || PyDict_SetItem(d, status_members[s], n) < 0) {
            Py_XDECREF(n);
            Py_DECREF(d);
            return NULL;
        }
        Py_DECREF(n);
    }
    return d;
}

/* Status, an IntEnum made from the C list so that names and values cannot drift. */
static int make_status_enum(PyObject *module)
{
    PyObject *members = PyList_New(0);
    if (!members)
        return -1;
#define CPY_STATUS_MEMBER(NAME, name, value)                                                      \
    {                                                                                              \
        PyObject *m = Py_BuildValue("(si)", #NAME, value);                                         \
        if (!m || PyList_Append(members, m) < 0) {                                                 \
            Py_XDECREF(m);                                                                         \
            Py_DECREF(members);                                                                    \
            return -1;                                                                             \
        }                                                                                          \
        Py_DECREF(m);                                                                              \
    }
    CAMPROJ_POINT_STATUS_LIST(CPY_STATUS_MEMBER)
#undef CPY_STATUS_MEMBER
    PyObject *enum_module = PyImport_ImportModule("enum");
    PyObject *int_enum = enum_module ? PyObject_GetAttrString(enum_module, "IntEnum") : NULL;
    Py_XDECREF(enum_module);
    if (!int_enum) {
        Py_DECREF(members);
        return -1;
    }
    PyObject *kw = Py_BuildValue("{ss}", "module", "camproj");
    PyObject *args = Py_BuildValue("(sO)", "Status", members);
    cpy_status_enum = kw && args ? PyObject_Call(int_enum, args, kw) : NULL;
    Py_XDECREF(kw);
    Py_XDECREF(args);
    Py_DECREF(int_enum);
    Py_DECREF(members);
    if (!cpy_status_enum)
        return -1;
    PyObject *doc = PyUnicode_FromString(
        "The per-point outcome, one uint8 per point in every status array: OK; BEHIND_CAMERA "
        "(z <= 0, or depth <= 0 given to unproject); NONFINITE (NaN/Inf input or overflow); "
        "OUT_OF_DOMAIN (outside the lens's valid domain); NOT_CONVERGED (the lens inversion "
        "missed its tolerance); OUTSIDE_IMAGE (valid, outside the camera's size); OCCLUDED; "
        "NO_DEPTH.");
    if (!doc || PyObject_SetAttrString(cpy_status_enum, "__doc__", doc) < 0) {
        Py_XDECREF(doc);
        return -1;
    }
    Py_DECREF(doc);
    for (int s = 0; s < CAMPROJ_POINT_STATUS_COUNT; s++)
        if (!(status_members[s] = PyObject_CallFunction(cpy_status_enum, "i", s)))
            return -1;
    return PyModule_AddObjectRef(module, "Status", cpy_status_enum);
}

/* Result tuples: the visible fields unpack, `counts` is an attribute only. */
static int make_result(PyObject *module, PyTypeObject **out, const char *name, const char *doc,
                       const char *const *fields, int visible)
{
    static PyStructSequence_Field storage[7][10];
    static int used;
    PyStructSequence_Field *f = storage[used++];
    int n = 0;
    for (; fields[n]; n++)
        f[n] = (PyStructSequence_Field){fields[n], NULL};
    f[n] = (PyStructSequence_Field){NULL, NULL};
    PyStructSequence_Desc desc = {name, doc, f, visible};
    *out = PyStructSequence_NewType(&desc);
    if (!*out)
        return -1;
    const char *short_name = strrchr(name, '.') + 1;
    return PyModule_AddObjectRef(module, short_name, (PyObject *)*out);
}

static int make_results(PyObject *module)
{
    static const char *const projection[] = {"uv", "depth", "status", "counts", NULL};
    static const char *const points[] = {"points", "status", "counts", NULL};
    static const char *const map[] = {"map", "status", "counts", NULL};
    static const char *const depth[] = {"depth", "index", "hits", "counts", NULL};
    static const char *const jac[] = {"uv", "point", "rotation", "translation", "intrinsics",
                                      "lens", "status", "counts", NULL};
    static const char *const colors[] = {"colors", "status", "counts", NULL};
    static const char *const visibility[] = {"status", "counts", NULL};
    return make_result(module, &cpy_projection_type, "camproj.Projection",
                       "(uv, depth, status) of Camera.project; .counts {Status: n}", projection, 3) < 0 ||
                   make_result(module, &cpy_points_result_type, "camproj.PointsResult",
                               "(points, status) of unproject and undistort_points; .counts", points, 2) < 0 ||
                   make_result(module, &cpy_map_result_type, "camproj.MapResult",
                               "(map, status) of Camera.undistort_map; .counts", map, 2) < 0 ||
                   make_result(module, &cpy_depth_result_type, "camproj.DepthResult",
                               "(depth, index, hits) of Camera.render_depth; .counts", depth, 3) < 0 ||
                   make_result(module, &cpy_jacobians_type, "camproj.Jacobians",
                               "Camera.jacobians' arrays; .counts", jac, 7) < 0 ||
                   make_result(module, &cpy_colors_type, "camproj.ColorsResult",
                               "(colors, status) of Camera.sample_colors; .counts", colors, 2) < 0 ||
                   make_result(module, &cpy_visibility_type, "camproj.VisibilityResult",
                               "(status,) of Camera.visibility; .counts", visibility, 1) < 0
               ? -1
               : 0;
}

static PyObject *status_name(PyObject *module, PyObject *arg)
{
    long v = PyLong_AsLong(arg);
    if (v == -1 && PyErr_Occurred())
        return NULL;
    return PyUnicode_FromString(camproj_point_status_name((camproj_point_status)v));
}

static PyObject *list_devices(PyObject *module, PyObject *unused)
{
    camproj_device_desc devices[16];
    size_t count = 0;
    camproj_status s;
    Py_BEGIN_ALLOW_THREADS
    s = camproj_list_devices(devices, 16, &count);
    Py_END_ALLOW_THREADS
    if (s != CAMPROJ_OK && s != CAMPROJ_ERROR_NO_DEVICE && s != CAMPROJ_ERROR_UNSUPPORTED)
        return cpy_raise(s);
    PyObject *list = PyList_New(0);
    for (size_t i = 0; list && s == CAMPROJ_OK && i < count && i < 16; i++) {
        const camproj_device_desc *d = &devices[i];
        PyObject *e = Py_BuildValue("{sssssKsKsNss}", "name", d->name, "type", camproj_device_type_name(d->type),
                                    "max_storage_buffer_range", (unsigned long long)d->max_storage_buffer_range,
                                    "device_local_bytes", (unsigned long long)d->device_local_bytes,
                                    "usable", PyBool_FromLong(d->usable), "unusable_reason",
                                    d->unusable_reason);
        if (!e || PyList_Append(list, e) < 0) {
            Py_XDECREF(e);
            Py_CLEAR(list);
        }
        Py_XDECREF(e);
    }
    return list;
}

/* For camproj.bench only: the seconds of the fastest of `repeats` calls of
 * camproj_project_points on the same views, made from C, so that the binding's overhead is
 * measured against the C API itself in the same process, on the same arrays. */
static PyObject *c_api_project_seconds(PyObject *module, PyObject *args)
{
    PyObject *cam_obj, *points, *uv, *status, *ctx;
    int repeats;
    if (!PyArg_ParseTuple(args, "OOOOiO:_c_api_project_seconds", &cam_obj, &points, &uv, &status,
                          &repeats, &ctx))
        return NULL;
    camproj_camera cam;
    if (cpy_camera_of(cam_obj, "camera", &cam) < 0)
        return NULL;
    cpy_array a[3];
    memset(a, 0, sizeof a);
    PyObject *result = NULL;
    const unsigned floats = (1u << CAMPROJ_SCALAR_FLOAT32) | (1u << CAMPROJ_SCALAR_FLOAT64);
    if (cpy_array_get(points, "points", false, SIZE_MAX, 3, floats, &a[0]) < 0 ||
        cpy_array_get(uv, "uv", true, a[0].count, 2, floats, &a[1]) < 0 ||
        cpy_array_get(status, "status", true, a[0].count, 0, 1u << CAMPROJ_SCALAR_UINT8, &a[2]) < 0)
        goto done;
    if (!a[0].direct || !a[1].direct || !a[2].direct) {
        PyErr_SetString(PyExc_ValueError, "C-ordered arrays only");
        goto done;
    }
    cpy_context *c = cpy_context_use(ctx);
    if (!c)
        goto done;
    camproj_input_view in = cpy_input_view(&a[0]);
    camproj_projection_outputs o = {cpy_output_view(&a[1]), {0}, cpy_output_view(&a[2])};
    double best = 1e300;
    camproj_status s = CAMPROJ_OK;
    Py_BEGIN_ALLOW_THREADS
    for (int r = 0; r < repeats && s == CAMPROJ_OK; r++) {
        struct timespec t0, t1;
        camproj_point_counts counts;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        s = camproj_project_points(c->ctx, &cam, &in, &o, &counts);
        clock_gettime(CLOCK_MONOTONIC, &t1);
        double dt = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
        best = dt < best ? dt : best;
    }
    Py_END_ALLOW_THREADS
    cpy_context_done(c);
    result = s == CAMPROJ_OK ? PyFloat_FromDouble(best) : cpy_raise(s);
done:
    for (int k = 0; k < 3; k++)
        cpy_array_release(&a[k]);
    return result;
}

static PyMethodDef module_methods[] = {
    {"_c_api_project_seconds", c_api_project_seconds, METH_VARARGS, NULL},
    {"remap", (PyCFunction)(void (*)(void))cpy_remap, METH_VARARGS | METH_KEYWORDS,
     "remap(src, map, out=None, interpolation='bilinear', border='constant', border_value=0, "
     "ctx=None)\n--\n\n"
     "cv2.remap with OpenCV's pixel centres and exact (not fixed-point) weights: dst[y, x] "
     "= src sampled at map[y, x]. src (h, w) or (h, w, c) uint8, uint16 or float32, c 1 to "
     "4; map (h', w', 2) float32, or a pair (map_x, map_y) of (h', w') float32. "
     "interpolation 'bilinear', 'nearest' or 'bicubic'; border 'constant' (border_value), "
     "'replicate' or 'transparent' (dst left as it was). Returns dst (h', w'[, c]), src's "
     "dtype. No image size limit. The GIL is released."},
    {"read_calibration", (PyCFunction)(void (*)(void))cpy_read_calibration, METH_VARARGS | METH_KEYWORDS,
     "read_calibration(path, format='auto')\n--\n\n"
     "Reads an OpenCV YAML/JSON, ROS or COLMAP calibration file. Returns a dict: camera "
     "(Camera, identity pose), views (a Camera per extrinsic view of the file), size, "
     "rectification (3x3 or None), projection (3x4 or None), camera_name, camera_id, "
     "board (w, h) or None, square_size. Errors: camproj.FileError, camproj.ParseError "
     "naming the file and line."},
    {"write_calibration", (PyCFunction)(void (*)(void))cpy_write_calibration, METH_VARARGS | METH_KEYWORDS,
     "write_calibration(path, camera, format='auto')\n--\n\n"
     "Writes camera's intrinsics, lens and size (format from the extension: .yml/.yaml "
     "OpenCV YAML, .json OpenCV JSON, .txt COLMAP; or 'opencv-yaml', 'opencv-json', "
     "'ros-yaml', 'colmap-text'). A format that cannot hold the lens raises "
     "camproj.UnsupportedError."},
    {"status_name", status_name, METH_O,
     "status_name(code)\n--\n\nThe library's lower-case name of a status code ('ok'...)."},
    {"list_devices", list_devices, METH_NOARGS,
     "list_devices()\n--\n\nThe Vulkan devices (dicts: name, type, usable, "
     "unusable_reason, max_storage_buffer_range, device_local_bytes); [] without Vulkan."},
    {NULL},
};

static int module_exec(PyObject *m)
{
    if (cpy_names_init(m) < 0 || cpy_errors_init(m) < 0 || make_status_enum(m) < 0 || make_results(m) < 0 ||
        cpy_context_init_type(m) < 0 || cpy_camera_init_type(m) < 0 ||
        cpy_images_init_types(m) < 0 || cpy_resident_init_type(m) < 0)
        return -1;
    if (PyModule_AddStringConstant(m, "library_version", camproj_version_string()) < 0)
        return -1;
    return PyModule_AddIntConstant(m, "DEPTH_NO_POINT", (long)CAMPROJ_DEPTH_NO_POINT);
}

static struct PyModuleDef module_def = {
    PyModuleDef_HEAD_INIT, "camproj._camproj",
    "The C extension of camproj; use the package camproj.", 0, module_methods,
};

PyMODINIT_FUNC PyInit__camproj(void)
{
    PyObject *m = PyModule_Create(&module_def);
    if (m && module_exec(m) < 0)
        Py_CLEAR(m);
    return m;
}
