/* The module camproj._camproj: its functions, and its creation from the other files' types
 * and constants. camproj/__init__.py re-exports it. */
#include <string.h>
#include <time.h>

#include "camproj_python.h"

static PyObject *status_name(PyObject *module, PyObject *arg)
{
    long v = PyLong_AsLong(arg);
    if (v == -1 && PyErr_Occurred())
        return NULL;
    return PyUnicode_FromString(camproj_point_status_name((camproj_point_status)v));
}

static PyObject *list_devices(PyObject *module, PyObject *unused)
{
    camproj_device_desc devices[64];
    size_t count = 0;
    camproj_status s;
    Py_BEGIN_ALLOW_THREADS
    s = camproj_list_devices(devices, 64, &count);
    Py_END_ALLOW_THREADS
    if (s != CAMPROJ_OK && s != CAMPROJ_ERROR_NO_DEVICE && s != CAMPROJ_ERROR_UNSUPPORTED)
        return cpy_raise(s);
    PyObject *list = PyList_New(0);
    for (size_t i = 0; list && s == CAMPROJ_OK && i < count && i < 64; i++) {
        const camproj_device_desc *d = &devices[i];
        PyObject *e = Py_BuildValue(
            "{sssssIsIsIsNsssIsIsIsIsKsKsK}", "name", d->name, "type", camproj_device_type_name(d->type),
            "vulkan_api_version", d->vulkan_api_version, "vendor_id", d->vendor_id, "device_id",
            d->device_id, "usable", PyBool_FromLong(d->usable), "unusable_reason", d->unusable_reason,
            "subgroup_size", d->subgroup_size, "max_workgroup_invocations", d->max_workgroup_invocations,
            "max_workgroup_count_x", d->max_workgroup_count_x, "max_image_dimension_2d",
            d->max_image_dimension_2d, "max_storage_buffer_range",
            (unsigned long long)d->max_storage_buffer_range, "max_memory_allocation",
            (unsigned long long)d->max_memory_allocation, "device_local_bytes",
            (unsigned long long)d->device_local_bytes);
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
    {"_read_calibration", (PyCFunction)(void (*)(void))cpy_read_calibration, METH_VARARGS | METH_KEYWORDS, NULL},
    {"_calibration_from_bytes", (PyCFunction)(void (*)(void))cpy_calibration_from_bytes, METH_VARARGS | METH_KEYWORDS, NULL},
    {"_calibration_to_bytes", (PyCFunction)(void (*)(void))cpy_calibration_to_bytes, METH_VARARGS | METH_KEYWORDS, NULL},
    {"_write_calibration", (PyCFunction)(void (*)(void))cpy_write_calibration, METH_VARARGS | METH_KEYWORDS, NULL},
    {"status_name", status_name, METH_O,
     "status_name(code)\n--\n\nThe library's lower-case name of a status code ('ok'...)."},
    {"list_devices", list_devices, METH_NOARGS,
     "list_devices()\n--\n\nThe Vulkan devices in the loader's order (the index Context's "
     "device= takes), as dicts: name, type (camproj.DEVICE_TYPES), vulkan_api_version, "
     "vendor_id, device_id, usable, unusable_reason, subgroup_size, "
     "max_workgroup_invocations, max_workgroup_count_x, max_image_dimension_2d, and in "
     "bytes max_storage_buffer_range, max_memory_allocation, device_local_bytes. [] "
     "without a Vulkan driver or backend (VULKAN_COMPILED_IN says which)."},
    {NULL},
};

static int module_exec(PyObject *m)
{
    if (cpy_names_init(m) < 0 || cpy_errors_init(m) < 0 || cpy_status_enum_init(m) < 0 || cpy_results_init(m) < 0 ||
        cpy_context_init_type(m) < 0 || cpy_camera_init_type(m) < 0 ||
        cpy_images_init_types(m) < 0 || cpy_resident_init_type(m) < 0 || cpy_transforms_init(m) < 0 ||
        cpy_depth_rays_init(m) < 0 || cpy_stereo_init(m) < 0 || cpy_rig_init(m) < 0 ||
        cpy_posed_images_init(m) < 0 || cpy_color_accumulator_init(m) < 0)
        return -1;
    if (PyModule_AddStringConstant(m, "library_version", camproj_version_string()) < 0)
        return -1;
    size_t n = 0;
    bool vulkan = camproj_list_devices(NULL, 0, &n) != CAMPROJ_ERROR_UNSUPPORTED;
    if (PyModule_AddObjectRef(m, "VULKAN_COMPILED_IN", vulkan ? Py_True : Py_False) < 0)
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
