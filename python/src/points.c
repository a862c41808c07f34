/* The per-point bulk calls of Camera: project, unproject, undistort_points, jacobians.
 * Each checks its arrays with the GIL held, then runs without it (cpy_run_points). */
#include <limits.h>
#include <math.h>
#include <string.h>

#include "camproj_python.h"

#define FLOATS ((1u << CAMPROJ_SCALAR_FLOAT32) | (1u << CAMPROJ_SCALAR_FLOAT64))
#define UINT8S (1u << CAMPROJ_SCALAR_UINT8)

typedef struct point_call {
    camproj_context *ctx;
    camproj_camera cam;
    const camproj_solver_options *criteria;
    camproj_undistort_options undistort;
    size_t opencv_columns;
    const camproj_vec3 *rvec; /* the OpenCV layout's rotation vector, or NULL */
} point_call;

/* One output argument: `given` an array (checked against count, components and types), or
 * None/absent, then a new array when `make`, else no output. */
static int output(PyObject *given, const char *arg, size_t count, unsigned components,
                  unsigned types, camproj_scalar_type make_type, bool make, cpy_array *a,
                  cpy_array **slot)
{
    *slot = NULL;
    if (given && given != Py_None) {
        if (cpy_array_get(given, arg, true, count, components, types, a) < 0)
            return -1;
    } else if (make) {
        if (cpy_array_new(count, components, make_type, a) < 0)
            return -1;
    } else {
        return 0;
    }
    *slot = a;
    return 0;
}

/* out= as a tuple of `n` entries (arrays or None); NULL/None: every output made. */
static int out_tuple(PyObject *out, size_t n, PyObject **items, bool *make)
{
    for (size_t i = 0; i < n; i++)
        items[i] = NULL;
    *make = !out || out == Py_None;
    if (*make)
        return 0;
    char what[64];
    snprintf(what, sizeof what, "of %zu arrays (or None entries)", n);
    return cpy_out_items(out, n, n, what, items);
}

static PyObject *result_of(cpy_array *a)
{
    return a ? Py_NewRef(a->owner) : Py_NewRef(Py_None);
}

/* Checks overlap, runs `fn` without the GIL, raises on failure. */
static int run(cpy_context *c, cpy_point_op fn, point_call *op, size_t count, cpy_array **in,
               size_t n_in, cpy_array **out, size_t n_out, camproj_point_counts *counts)
{
    if (cpy_arrays_disjoint(in, n_in, out, n_out) < 0)
        return -1;
    op->ctx = c->ctx;
    camproj_status s;
    Py_BEGIN_ALLOW_THREADS
    s = cpy_run_points(fn, op, count, in, n_in, out, n_out, counts);
    Py_END_ALLOW_THREADS
    if (s != CAMPROJ_OK) {
        cpy_raise(s);
        return -1;
    }
    return 0;
}

static void release_all(cpy_array *a, size_t n)
{
    for (size_t i = 0; i < n; i++)
        cpy_array_release(&a[i]);
}

static PyObject *make_result(PyTypeObject *type, PyObject **items, int n,
                             const camproj_point_counts *counts)
{
    bool all = true;
    for (int i = 0; i < n; i++)
        all = all && items[i];
    PyObject *r = all ? PyStructSequence_New(type) : NULL;
    if (!r) {
        for (int i = 0; i < n; i++)
            Py_XDECREF(items[i]);
        return NULL;
    }
    for (int i = 0; i < n; i++)
        PyStructSequence_SET_ITEM(r, i, items[i]);
    PyObject *d = cpy_counts_dict(counts);
    if (!d) {
        Py_DECREF(r);
        return NULL;
    }
    PyStructSequence_SET_ITEM(r, n, d);
    return r;
}

/* ---- the per-point methods: one table row each, one path ---- */

/* A per-point method: its input arrays (the first gives the count, the dtype of the float
 * outputs and the leading shape of the results), its outputs in out= order, the library
 * call and the result type. */
typedef struct point_input {
    const char *name;
    unsigned components; /* 0: one scalar per point */
} point_input;
typedef struct point_output {
    const char *name; /* as errors name it: "out[0] (uv)" */
    unsigned components;
    bool status;  /* uint8 statuses; else floats of the first input's type */
    bool always;  /* made even when out= is given without it */
} point_output;
typedef struct point_method {
    point_input in[CPY_MAX_IN];
    size_t n_in;
    point_output out[3];
    size_t n_out;
    cpy_point_op fn;
    PyTypeObject **result;
} point_method;

/* Checks `inputs` (n_in objects) and out= for method `m`, runs it on context `ctx_obj`
 * without the GIL and returns its result (or NULL with the exception). */
static PyObject *call_points(const point_method *m, point_call *op, PyObject *const *inputs,
                             PyObject *out, PyObject *ctx_obj)
{
    cpy_context *c = cpy_context_use(ctx_obj);
    if (!c)
        return NULL;
    PyObject *items[3], *result = NULL;
    bool make;
    cpy_array arrays[CPY_MAX_IN + 3];
    memset(arrays, 0, sizeof arrays);
    cpy_array *in[CPY_MAX_IN], *outs[3] = {NULL, NULL, NULL};
    if (out_tuple(out, m->n_out, items, &make) < 0)
        goto done;
    for (size_t i = 0; i < m->n_in; i++) {
        in[i] = &arrays[i];
        if (cpy_array_get(inputs[i], m->in[i].name, false, i ? arrays[0].count : SIZE_MAX,
                          m->in[i].components, FLOATS, &arrays[i]) < 0)
            goto done;
    }
    size_t n = arrays[0].count;
    for (size_t k = 0; k < m->n_out; k++) {
        const point_output *o = &m->out[k];
        if (output(items[k], o->name, n, o->components, o->status ? UINT8S : FLOATS,
                   o->status ? CAMPROJ_SCALAR_UINT8 : arrays[0].type, o->always || make,
                   &arrays[m->n_in + k], &outs[k]) < 0)
            goto done;
    }
    camproj_point_counts counts;
    if (run(c, m->fn, op, n, in, m->n_in, outs, m->n_out, &counts) < 0)
        goto done;
    PyObject *r[3];
    for (size_t k = 0; k < m->n_out; k++)
        r[k] = cpy_array_result(outs[k], &arrays[0]);
    result = make_result(*m->result, r, (int)m->n_out, &counts);
done:
    release_all(arrays, m->n_in + m->n_out);
    cpy_context_done(c);
    return result;
}

/* ---- project ---- */

static camproj_status project_fn(void *p, const camproj_input_view *in,
                                 const camproj_output_view *out, camproj_point_counts *c)
{
    point_call *op = p;
    camproj_projection_outputs o = {out[0], out[1], out[2]};
    return camproj_project_points(op->ctx, &op->cam, &in[0], &o, c);
}

static PyObject *project_resident(cpy_context *c, point_call *op, const camproj_resident_points *res,
                                  PyObject *out)
{
    PyObject *items[3];
    bool make;
    if (out_tuple(out, 3, items, &make) < 0)
        return NULL;
    size_t n = camproj_resident_points_count(res);
    cpy_array arrays[3];
    cpy_array *outs[3];
    memset(arrays, 0, sizeof arrays);
    PyObject *result = NULL;
    if (output(items[0], "out[0] (uv)", n, 2, FLOATS, CAMPROJ_SCALAR_FLOAT32, true, &arrays[0], &outs[0]) < 0 ||
        output(items[1], "out[1] (depth)", n, 0, FLOATS, CAMPROJ_SCALAR_FLOAT32, make, &arrays[1], &outs[1]) < 0 ||
        output(items[2], "out[2] (status)", n, 0, UINT8S, CAMPROJ_SCALAR_UINT8, make, &arrays[2], &outs[2]) < 0)
        goto done;
    for (int i = 0; i < 3; i++)
        if (outs[i] && !outs[i]->direct) {
            PyErr_Format(PyExc_ValueError, "out[%d]: results of resident points need arrays whose "
                                           "components are adjacent (C order)", i);
            goto done;
        }
    if (cpy_arrays_disjoint(NULL, 0, outs, 3) < 0)
        goto done;
    camproj_projection_outputs o = {cpy_output_view(outs[0]), cpy_output_view(outs[1]),
                                    cpy_output_view(outs[2])};
    camproj_point_counts counts;
    camproj_status s;
    Py_BEGIN_ALLOW_THREADS
    s = camproj_project_points_resident(c->ctx, &op->cam, res, &o, &counts);
    Py_END_ALLOW_THREADS
    if (s != CAMPROJ_OK) {
        cpy_raise(s);
        goto done;
    }
    PyObject *r[3] = {result_of(outs[0]), result_of(outs[1]), result_of(outs[2])};
    result = make_result(cpy_projection_type, r, 3, &counts);
done:
    release_all(arrays, 3);
    return result;
}

static const point_method project_method = {
    {{"points", 3}}, 1,
    {{"out[0] (uv)", 2, false, true}, {"out[1] (depth)", 0, false, false},
     {"out[2] (status)", 0, true, false}}, 3,
    project_fn, &cpy_projection_type};

PyObject *cpy_camera_project(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"points", "out", "ctx", NULL};
    PyObject *points, *out = Py_None, *ctx = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|OO:project", names, &points, &out, &ctx))
        return NULL;
    point_call op = {.cam = ((cpy_camera *)self)->cam};
    if (!PyObject_TypeCheck(points, cpy_resident_type))
        return call_points(&project_method, &op, &points, out, ctx);
    cpy_context *c = cpy_context_use(ctx);
    if (!c)
        return NULL;
    PyObject *result = NULL;
    cpy_resident *res = (cpy_resident *)points;
    const camproj_resident_points *rp = cpy_resident_begin(res, c);
    if (rp) {
        result = project_resident(c, &op, rp, out);
        cpy_resident_end(res);
    }
    cpy_context_done(c);
    return result;
}

/* ---- unproject and undistort_points ---- */

/* The solver's criteria from max_iterations and tolerance as given: None is the library's
 * default (the C struct's 0, which the binding never passes for a value); any other value
 * must lie in the library's range and is refused naming it, never clamped, wrapped or
 * replaced. */
int cpy_criteria_from(PyObject *iterations, PyObject *tolerance, camproj_solver_options *out)
{
    memset(out, 0, sizeof *out); /* zero: the library's defaults */
    if (iterations != Py_None) {
        if (!PyLong_Check(iterations) || PyBool_Check(iterations)) {
            PyErr_Format(PyExc_TypeError, "max_iterations must be an int or None, not %.80s",
                         Py_TYPE(iterations)->tp_name);
            return -1;
        }
        int overflow = 0;
        long long v = PyLong_AsLongLongAndOverflow(iterations, &overflow);
        if (v == -1 && PyErr_Occurred())
            return -1;
        if (overflow || v < 1 || v > (long long)UINT_MAX) {
            PyObject *text = PyObject_Str(iterations);
            const char *t = text ? PyUnicode_AsUTF8(text) : NULL;
            if (t)
                cpy_raise_msg(CAMPROJ_ERROR_INVALID_ARGUMENT,
                              "max_iterations %s is outside 1..1000 (None: the default, 50)", t);
            Py_XDECREF(text);
            return -1;
        }
        out->max_iterations = (unsigned)v;
    }
    if (tolerance != Py_None) {
        double t = PyFloat_AsDouble(tolerance);
        if (t == -1.0 && PyErr_Occurred())
            return -1;
        if (!(t > 0.0) || !isfinite(t)) {
            cpy_raise_msg(CAMPROJ_ERROR_INVALID_ARGUMENT,
                          "tolerance %g must be finite and > 0 (None: the default, 1e-10)", t);
            return -1;
        }
        out->tolerance = t;
    }
    return 0;
}

static camproj_status unproject_fn(void *p, const camproj_input_view *in,
                                   const camproj_output_view *out, camproj_point_counts *c)
{
    point_call *op = p;
    camproj_unprojection_outputs o = {out[0], out[1]};
    return camproj_unproject_pixels(op->ctx, &op->cam, &in[0], &in[1], op->criteria, &o, c);
}

static const point_method unproject_method = {
    {{"pixels", 2}, {"depth", 0}}, 2,
    {{"out[0] (points)", 3, false, true}, {"out[1] (status)", 0, true, false}}, 2,
    unproject_fn, &cpy_points_result_type};

PyObject *cpy_camera_unproject(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"pixels", "depth", "out", "ctx", "max_iterations", "tolerance", NULL};
    PyObject *inputs[2], *out = Py_None, *ctx = Py_None, *iterations = Py_None, *tolerance = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OO|OO$OO:unproject", names, &inputs[0], &inputs[1],
                                     &out, &ctx, &iterations, &tolerance))
        return NULL;
    camproj_solver_options crit;
    if (cpy_criteria_from(iterations, tolerance, &crit) < 0)
        return NULL;
    point_call op = {.cam = ((cpy_camera *)self)->cam, .criteria = &crit};
    return call_points(&unproject_method, &op, inputs, out, ctx);
}

static camproj_status undistort_fn(void *p, const camproj_input_view *in,
                                   const camproj_output_view *out, camproj_point_counts *c)
{
    point_call *op = p;
    camproj_undistort_outputs o = {out[0], out[1]};
    return camproj_undistort_pixels(op->ctx, &op->cam, &in[0], &op->undistort, &o, c);
}

/* P as cv2.undistortPoints takes it: 3x3, or 3x4 whose left block is used. */
static int new_camera_from_P(PyObject *p, camproj_intrinsics *out)
{
    double m[12];
    if (cpy_matrix(p, "P", 3, 4, m) == 0) {
        double k[9] = {m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]};
        PyObject *kk = cpy_matrix_new(k, 3, 3);
        if (!kk)
            return -1;
        int r = cpy_intrinsics_from_K(kk, "P", out);
        Py_DECREF(kk);
        return r;
    }
    PyErr_Clear();
    return cpy_intrinsics_from_K(p, "P", out);
}

static const point_method undistort_method = {
    {{"pixels", 2}}, 1,
    {{"out[0] (points)", 2, false, true}, {"out[1] (status)", 0, true, false}}, 2,
    undistort_fn, &cpy_points_result_type};

PyObject *cpy_camera_undistort_points(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"pixels", "R", "P", "out", "ctx", "max_iterations", "tolerance", NULL};
    PyObject *pixels, *r = Py_None, *p = Py_None, *out = Py_None, *ctx = Py_None,
                      *iterations = Py_None, *tolerance = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|OOOO$OO:undistort_points", names, &pixels, &r,
                                     &p, &out, &ctx, &iterations, &tolerance))
        return NULL;
    camproj_solver_options crit;
    if (cpy_criteria_from(iterations, tolerance, &crit) < 0)
        return NULL;
    camproj_mat3 rm;
    camproj_intrinsics k;
    point_call op = {.cam = ((cpy_camera *)self)->cam};
    op.undistort.solver = &crit;
    if (r != Py_None) {
        if (cpy_matrix(r, "R", 3, 3, &rm.m[0][0]) < 0)
            return NULL;
        op.undistort.rectification = &rm;
    }
    if (p != Py_None) {
        if (new_camera_from_P(p, &k) < 0)
            return NULL;
        op.undistort.new_intrinsics = &k;
    }
    return call_points(&undistort_method, &op, &pixels, out, ctx);
}

/* ---- jacobians ---- */

static camproj_status jacobians_fn(void *p, const camproj_input_view *in,
                                   const camproj_output_view *out, camproj_point_counts *c)
{
    point_call *op = p;
    camproj_jacobian_outputs o = {out[0], out[1], out[2], out[3], out[4], out[5], out[6]};
    return camproj_project_jacobians(op->ctx, &op->cam, &in[0], &o, c);
}

static camproj_status opencv_fn(void *p, const camproj_input_view *in,
                                const camproj_output_view *out, camproj_point_counts *c)
{
    point_call *op = p;
    /* The chunk's rows of J are contiguous: point i's two rows are one row of out[0]. */
    return camproj_project_jacobian_opencv(op->ctx, &op->cam, op->rvec, &in[0], out[0].data,
                                           in[0].count * 2 * op->opencv_columns, &out[1], c);
}

/* (n, 2 k) -> (n, 2, k) (a view). */
static PyObject *split_rows(PyObject *a, size_t n, size_t k)
{
    if (a == Py_None)
        return a;
    PyObject *v = PyObject_CallMethod(a, "reshape", "(nnn)", (Py_ssize_t)n, (Py_ssize_t)2, (Py_ssize_t)k);
    Py_DECREF(a);
    return v;
}

PyObject *cpy_camera_jacobians(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"points", "ctx", "opencv", "rvec", NULL};
    PyObject *points, *ctx = Py_None, *rvec_obj = Py_None;
    int opencv = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|O$pO:jacobians", names, &points, &ctx, &opencv,
                                     &rvec_obj))
        return NULL;
    point_call op = {.cam = ((cpy_camera *)self)->cam};
    camproj_vec3 rvec;
    if (rvec_obj != Py_None) {
        if (!opencv) {
            PyErr_SetString(PyExc_ValueError,
                            "rvec is the rotation vector of cv::projectPoints' layout: give it "
                            "with opencv=True");
            return NULL;
        }
        if (cpy_matrix(rvec_obj, "rvec", 3, 0, &rvec.x) < 0)
            return NULL;
        op.rvec = &rvec;
    }
    cpy_context *c = cpy_context_use(ctx);
    if (!c)
        return NULL;
    PyObject *result = NULL;
    cpy_array arrays[8];
    memset(arrays, 0, sizeof arrays);
    cpy_array *in[1] = {&arrays[0]}, *outs[7] = {NULL};
    if (cpy_array_get(points, "points", false, SIZE_MAX, 3, FLOATS, &arrays[0]) < 0)
        goto done;
    size_t n = arrays[0].count;
    size_t lens = op.cam.distortion.count;
    bool affine = op.cam.model == CAMPROJ_CAMERA_AFFINE;
    camproj_point_counts counts;
    if (opencv) {
        op.opencv_columns = 10 + lens;
        if (output(NULL, "", n, (unsigned)(2 * op.opencv_columns), FLOATS, CAMPROJ_SCALAR_FLOAT64, true,
                   &arrays[1], &outs[0]) < 0 ||
            output(NULL, "", n, 0, UINT8S, CAMPROJ_SCALAR_UINT8, true, &arrays[2], &outs[1]) < 0)
            goto done;
        if (run(c, opencv_fn, &op, n, in, 1, outs, 2, &counts) < 0)
            goto done;
        PyObject *j = PyObject_CallMethod(outs[0]->owner, "reshape", "(nn)", (Py_ssize_t)(2 * n),
                                          (Py_ssize_t)op.opencv_columns);
        if (!j)
            goto done;
        result = Py_BuildValue("(NN)", j, result_of(outs[1]));
        goto done;
    }
    static const unsigned width[7] = {2, 6, 6, 6, 10, 0, 0};
    for (int k = 0; k < 7; k++) {
        unsigned comps = k == 5 ? (unsigned)(2 * lens) : width[k];
        bool wanted = k == 6 || (k == 4 ? !affine : k == 5 ? (!affine && lens > 0) : true);
        if (wanted && output(NULL, "", n, comps, FLOATS,
                             k == 6 ? CAMPROJ_SCALAR_UINT8 : CAMPROJ_SCALAR_FLOAT64, true,
                             &arrays[1 + k], &outs[k]) < 0)
            goto done;
    }
    if (run(c, jacobians_fn, &op, n, in, 1, outs, 7, &counts) < 0)
        goto done;
    PyObject *r[7] = {result_of(outs[0]), split_rows(result_of(outs[1]), n, 3),
                      split_rows(result_of(outs[2]), n, 3), split_rows(result_of(outs[3]), n, 3),
                      split_rows(result_of(outs[4]), n, 5), split_rows(result_of(outs[5]), n, lens),
                      result_of(outs[6])};
    for (int k = 0; k < 7; k++)
        if (!r[k]) {
            for (int j = 0; j < 7; j++)
                Py_XDECREF(r[j]);
            goto done;
        }
    result = make_result(cpy_jacobians_type, r, 7, &counts);
done:
    release_all(arrays, 8);
    cpy_context_done(c);
    return result;
}
