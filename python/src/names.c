/* The names of the library's enumerations, as the module's choices and as its tuples
 * (camproj.BACKENDS, camproj.INTERPOLATIONS, ...): each read from the library's own
 * camproj_<enum>_name(), whose lists (src/core/names.h, lens_models.h, io/formats.h) are
 * the one place a name is spelled. The generated stubs (gen_stubs.py) are made from these
 * tuples, and tests/test_stubs.py compares the two. */
#include <string.h>

#include "camproj_python.h"

cpy_names cpy_backend_names, cpy_device_type_names, cpy_interpolation_names, cpy_border_names,
    cpy_view_projection_names, cpy_depth_measure_names, cpy_undistorter_mode_names,
    cpy_camera_model_names, cpy_distortion_names, cpy_calibration_format_names,
    cpy_rig_format_names, cpy_view_choice_names;

/* Values first, first + 1, ... until the name function says "unknown". */
#define CPY_FILL(table, first, fn, type)                                                           \
    do {                                                                                           \
        int n_ = 0;                                                                                \
        while (n_ < CPY_MAX_NAMES && strcmp(fn((type)(n_ + (first))), "unknown") != 0) {           \
            (table).names[n_] = fn((type)(n_ + (first)));                                          \
            n_++;                                                                                  \
        }                                                                                          \
        (table).names[n_] = NULL;                                                                  \
        (table).count = n_;                                                                        \
    } while (0)

static void names_init(void)
{
    CPY_FILL(cpy_backend_names, 0, camproj_backend_name, camproj_backend);
    CPY_FILL(cpy_device_type_names, 0, camproj_device_type_name, camproj_device_type);
    CPY_FILL(cpy_interpolation_names, 0, camproj_interpolation_name, camproj_interpolation);
    CPY_FILL(cpy_border_names, 0, camproj_border_name, camproj_border);
    CPY_FILL(cpy_view_projection_names, 0, camproj_view_projection_name, camproj_view_projection);
    CPY_FILL(cpy_depth_measure_names, 0, camproj_depth_measure_name, camproj_depth_measure);
    CPY_FILL(cpy_undistorter_mode_names, 0, camproj_undistorter_mode_name,
             camproj_undistorter_mode);
    CPY_FILL(cpy_camera_model_names, 0, camproj_camera_model_name, camproj_camera_model);
    CPY_FILL(cpy_view_choice_names, 0, camproj_view_choice_name, camproj_view_choice);
    CPY_FILL(cpy_distortion_names, 0, camproj_distortion_model_name, camproj_distortion_model);
    /* The formats without "auto" (value 0), which is the default, not a format. */
    CPY_FILL(cpy_calibration_format_names, 1, camproj_calibration_format_name,
             camproj_calibration_format);
    CPY_FILL(cpy_rig_format_names, 1, camproj_rig_format_name, camproj_rig_format);
}

static PyObject *tuple_of(const cpy_names *t)
{
    PyObject *tuple = PyTuple_New(t->count);
    for (int i = 0; tuple && i < t->count; i++) {
        PyObject *name = PyUnicode_FromString(t->names[i]);
        if (!name) {
            Py_DECREF(tuple);
            return NULL;
        }
        PyTuple_SET_ITEM(tuple, i, name);
    }
    return tuple;
}

int cpy_names_init(PyObject *module)
{
    names_init();
    const struct {
        const char *attribute;
        const cpy_names *names;
    } exported[] = {
        {"BACKENDS", &cpy_backend_names},
        {"DEVICE_TYPES", &cpy_device_type_names},
        {"INTERPOLATIONS", &cpy_interpolation_names},
        {"BORDERS", &cpy_border_names},
        {"VIEW_PROJECTIONS", &cpy_view_projection_names},
        {"DEPTH_MEASURES", &cpy_depth_measure_names},
        {"UNDISTORTER_MODES", &cpy_undistorter_mode_names},
        {"CAMERA_MODELS", &cpy_camera_model_names},
        {"VIEW_CHOICES", &cpy_view_choice_names},
        {"DISTORTION_MODELS", &cpy_distortion_names},
        {"CALIBRATION_FORMATS", &cpy_calibration_format_names},
        {"RIG_FORMATS", &cpy_rig_format_names},
    };
    for (size_t i = 0; i < sizeof exported / sizeof exported[0]; i++) {
        PyObject *tuple = tuple_of(exported[i].names);
        if (!tuple || PyModule_AddObject(module, exported[i].attribute, tuple) < 0) {
            Py_XDECREF(tuple);
            return -1;
        }
    }
    return 0;
}
