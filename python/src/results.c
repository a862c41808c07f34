/* What the calls return: the Status IntEnum (made from the library's list of statuses),
 * {Status: count} dicts, and the result types (struct sequences). */
#include <string.h>

#include "camproj_python.h"

PyObject *cpy_status_enum;
/* Status's members by value, looked up once: calling the enum per call costs microseconds. */
static PyObject *status_members[CAMPROJ_POINT_STATUS_COUNT];
PyTypeObject *cpy_projection_type, *cpy_points_result_type, *cpy_map_result_type,
    *cpy_depth_result_type, *cpy_jacobians_type, *cpy_colors_type, *cpy_visibility_type;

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
int cpy_status_enum_init(PyObject *module)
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

int cpy_results_init(PyObject *module)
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
