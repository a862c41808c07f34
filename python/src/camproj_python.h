/* The CPython extension camproj._camproj: what its files share.
 *
 * One job per file: module.c (the module and its functions), results.c (Status, counts,
 * the result types), arguments.c (choices and out= tuples), names.c (the library's
 * enumerations' names), errors.c (the exception hierarchy over camproj_status), arrays.c (buffer-protocol views of the caller's
 * arrays, and the bounded streaming of layouts the library cannot read in place),
 * context.c (Context and the default context), camera.c (Camera and its constructors),
 * points.c (the per-point bulk calls), images.c (maps, remap, Undistorter), depth.c
 * (depth images), colors.c (colour sampling and visibility), resident.c (ResidentPoints),
 * calibration.c (calibration files), rig.c (rig files), posed_images.c (COLMAP's
 * images.txt), color_accumulator.c (colour from many views), stereo.c (stereo rectification), depth_rays.c (depth images to clouds),
 * lens.c (one-point lens and weak-perspective methods), transforms.c (the table of
 * fixed-size functions: transforms, rotations, poses).
 * The package's Python files (python/camproj) wrap this module: argument conveniences,
 * the Calibration and Rig classes, logging.
 *
 * Every bulk call holds the Py_buffer of each array it reads or writes, checks them with
 * the GIL held, then releases the GIL for the library's work: the buffers keep the arrays
 * alive and unresizable meanwhile. */
#ifndef CAMPROJ_PYTHON_H
#define CAMPROJ_PYTHON_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdbool.h>

#include "camproj/camproj.h"

/* ---- errors.c ---- */
int cpy_errors_init(PyObject *module);
/* Raises the exception of `status` with the library's message of this thread; NULL. */
PyObject *cpy_raise(camproj_status status);
/* A failure of the binding's own inside a call without the GIL (cpy_run_points): the
 * message cpy_raise gives instead of the library's, then cleared. */
extern _Thread_local const char *cpy_binding_error;
/* Raises `status` with a message of the binding's own; NULL. */
PyObject *cpy_raise_msg(camproj_status status, const char *fmt, ...);

/* ---- results.c ---- */
/* The Status IntEnum and the result types (struct sequences), added to the module. */
extern PyObject *cpy_status_enum;
extern PyTypeObject *cpy_projection_type, *cpy_points_result_type, *cpy_map_result_type,
    *cpy_depth_result_type, *cpy_jacobians_type, *cpy_colors_type, *cpy_visibility_type;
int cpy_status_enum_init(PyObject *module);
int cpy_results_init(PyObject *module);
/* A dict {Status: count} of the statuses that occurred, or NULL with an exception. */
PyObject *cpy_counts_dict(const camproj_point_counts *c);
void cpy_counts_add(camproj_point_counts *sum, const camproj_point_counts *c);

/* ---- arguments.c ---- */
/* Parses a name among `names` (NULL-terminated) for argument `arg`; -1 with ValueError. */
int cpy_parse_choice(PyObject *value, const char *arg, const char *const *names, int fallback);
/* A float option as given, or `*out` untouched when None: the library refuses what is
 * outside its range (naming the value), so no value is ever replaced by a default.
 * -1 with TypeError. */
int cpy_optional_double(PyObject *value, double *out);
/* A file format's value: None or "auto" 0 (AUTO), names[i] i + 1 (the format lists'
 * order, names.c); -1 with ValueError naming the argument `format`. */
int cpy_parse_format(PyObject *value, const char *const *names);
/* `out` as a tuple (or list) of 1 to `n` entries into items[] (the rest NULL; `min`
 * required); -1 with TypeError / ValueError naming `what`. */
int cpy_out_items(PyObject *out, size_t min, size_t n, const char *what, PyObject **items);

/* ---- arrays.c ---- */
/* A caller's array of `count` elements of `components` float32 / float64 (or uint8)
 * scalars: the library's view when its components are adjacent and its rows a
 * non-negative stride apart (any C-ordered or row-sliced array), else `direct` is false and
 * the rows are streamed through a bounded packed buffer (Fortran order, column slices,
 * reversed or broadcast rows). */
enum { CPY_MAX_LEAD = 31 };
typedef struct cpy_array {
    Py_buffer buf;
    bool held;
    bool made;   /* a new array of the binding's (cpy_array_new) */
    bool shaped; /* leading dimensions other than one (n,): (3,), (n, 1, 3), (1, n, 3)... */
    int lead_ndim;
    Py_ssize_t lead[CPY_MAX_LEAD]; /* the leading shape, results take it (cpy_array_result) */
    bool writable;
    bool direct;
    size_t count;
    unsigned components;
    camproj_scalar_type type;
    size_t itemsize;
    Py_ssize_t row_stride, item_stride;
    PyObject *owner; /* the array object (a new reference) */
} cpy_array;

/* Acquires `obj` as (count, components) of one of `types` (a bit per camproj_scalar_type).
 * Any leading shape is taken: (components,) is one row, (n, 1, c), (1, n, c) and (a, b, c)
 * are n or a * b rows (read in place when their strides nest, else from a C-ordered copy);
 * `components` 0: elements of any shape, a scalar included. An input (not `writable`)
 * that is not an array of `types` goes through numpy.asarray (lists, tuples, __array__),
 * integers becoming float64. `count` SIZE_MAX: any. `arg` names the argument in errors.
 * 0 on success, -1 with TypeError / ValueError. */
int cpy_array_get(PyObject *obj, const char *arg, bool writable, size_t count,
                  unsigned components, unsigned types, cpy_array *out);
void cpy_array_release(cpy_array *a);
/* The result object of output `a` (None when NULL): an array the binding made takes the
 * leading shape of the input `like` (a (1, 2) result of a (3,) point is (2,); of (n, 1, 3)
 * points, (n, 1, 2)); the caller's own out= array is returned as given. */
PyObject *cpy_array_result(const cpy_array *a, const cpy_array *like);
/* One view of the whole array for calls that take every point at once: the array itself
 * when direct, else a packed copy in `*packed` (PyMem_RawFree it); -1 with MemoryError. */
int cpy_array_whole_view(const cpy_array *a, void **packed, camproj_input_view *view);
/* A new numpy array of shape (count, components) (components 0: (count,)) and `type`,
 * acquired writable into `out`. */
int cpy_array_new(size_t count, unsigned components, camproj_scalar_type type, cpy_array *out);
/* 0, or -1 with camproj.BufferOverlapError naming the arguments when an output's bytes
 * meet an input's or another output's. */
int cpy_arrays_disjoint(cpy_array *const *inputs, size_t n_in, cpy_array *const *outputs,
                        size_t n_out);

/* Runs a per-point operation over inputs and outputs of one count: in one call when every
 * array is direct, else in chunks of rows gathered into (and scattered from) packed
 * buffers of a bounded size. Call with the GIL released. Missing arrays are NULL (their
 * view is {0}). */
typedef camproj_status (*cpy_point_op)(void *op, const camproj_input_view *in,
                                       const camproj_output_view *out,
                                       camproj_point_counts *counts);
enum { CPY_MAX_IN = 2, CPY_MAX_OUT = 8 };
camproj_status cpy_run_points(cpy_point_op fn, void *op, size_t count, cpy_array *const *in,
                              size_t n_in, cpy_array *const *out, size_t n_out,
                              camproj_point_counts *counts);
camproj_input_view cpy_input_view(const cpy_array *a);
camproj_output_view cpy_output_view(const cpy_array *a);

/* An image: shape (height, width) or (height, width, channels) of uint8, uint16, float32
 * (or uint32 where `types` allows it) with adjacent channels and pixels. */
typedef struct cpy_image {
    Py_buffer buf;
    bool held;
    camproj_image_view view;
} cpy_image;
int cpy_image_get(PyObject *obj, const char *arg, bool writable, unsigned types,
                  cpy_image *out);
void cpy_image_release(cpy_image *im);
int cpy_image_new(uint32_t width, uint32_t height, unsigned channels, camproj_pixel_type type,
                  PyObject **array, cpy_image *out);
/* The numpy dtype name of a pixel / scalar type ("uint8", "float32"...). */
const char *cpy_pixel_dtype(camproj_pixel_type t);
/* A pixel type from a numpy dtype (or its name); -1 with TypeError for others. */
int cpy_pixel_type_from(PyObject *dtype, const char *arg, camproj_pixel_type *out);
int cpy_scalar_type_from(PyObject *dtype, const char *arg, camproj_scalar_type *out);
/* A double matrix (rows x cols) from any nested sequence or array; -1 with an error. */
int cpy_matrix(PyObject *obj, const char *arg, int rows, int cols, double *out);
/* A new numpy float64 array of shape (rows, cols) (cols 0: (rows,)) holding `v`. */
PyObject *cpy_matrix_new(const double *v, int rows, int cols);

/* ---- context.c ---- */
typedef struct cpy_context {
    PyObject_HEAD
    camproj_context *ctx;
    bool closed;
    /* Calls in flight and live children (undistorters, resident points); read and written
     * with the GIL held. A closed context is destroyed when the last of them ends. */
    Py_ssize_t users;
    PyObject *weakrefs;
} cpy_context;
extern PyTypeObject *cpy_context_type;
int cpy_context_init_type(PyObject *module);
/* The context `obj` names (None: the default one) in use by the caller: a new reference
 * with `users` counted, or NULL with ValueError for a closed context. */
cpy_context *cpy_context_use(PyObject *obj);
void cpy_context_done(cpy_context *c);

/* ---- camera.c ---- */
typedef struct cpy_camera {
    PyObject_HEAD
    camproj_camera cam;
} cpy_camera;
extern PyTypeObject *cpy_camera_type;
int cpy_camera_init_type(PyObject *module);
PyObject *cpy_camera_wrap(const camproj_camera *cam);
/* The camera of a Camera argument; -1 with TypeError. */
int cpy_camera_of(PyObject *obj, const char *arg, camproj_camera *out);
/* The names of a library enumeration (names.c), index = the C enum value (the formats' from
 * 1: 0 is "auto"), NULL-terminated for cpy_parse_choice. Filled by cpy_names_init, which
 * also adds them to the module as tuples (camproj.BACKENDS, ...). */
#define CPY_MAX_NAMES 32
typedef struct cpy_names {
    const char *names[CPY_MAX_NAMES + 1];
    int count;
} cpy_names;
extern cpy_names cpy_backend_names, cpy_device_type_names, cpy_interpolation_names,
    cpy_border_names, cpy_view_projection_names, cpy_depth_measure_names,
    cpy_undistorter_mode_names, cpy_camera_model_names, cpy_distortion_names,
    cpy_calibration_format_names, cpy_rig_format_names, cpy_view_choice_names;
int cpy_names_init(PyObject *module);
int cpy_intrinsics_from_K(PyObject *k, const char *arg, camproj_intrinsics *out);
PyObject *cpy_intrinsics_to_K(const camproj_intrinsics *k);
/* An image size (width, height) from any 2-sequence of integers below 2^32; None: 0 x 0.
 * -1 with ValueError / TypeError. */
int cpy_size_from(PyObject *size, uint32_t *w, uint32_t *h);

/* ---- points.c, images.c, depth.c (Camera methods) ---- */
PyObject *cpy_camera_project(PyObject *self, PyObject *args, PyObject *kw);
PyObject *cpy_camera_unproject(PyObject *self, PyObject *args, PyObject *kw);
PyObject *cpy_camera_undistort_points(PyObject *self, PyObject *args, PyObject *kw);
PyObject *cpy_camera_jacobians(PyObject *self, PyObject *args, PyObject *kw);
PyObject *cpy_camera_undistort_map(PyObject *self, PyObject *args, PyObject *kw);
PyObject *cpy_camera_render_depth(PyObject *self, PyObject *args, PyObject *kw);
PyObject *cpy_camera_sample_colors(PyObject *self, PyObject *args, PyObject *kw);
PyObject *cpy_camera_visibility(PyObject *self, PyObject *args, PyObject *kw);
PyObject *cpy_remap(PyObject *module, PyObject *args, PyObject *kw);
/* The solver's criteria as given (None: the library's default); -1 naming the argument. */
int cpy_criteria_from(PyObject *iterations, PyObject *tolerance, camproj_solver_options *out);

/* ---- lens.c, depth_rays.c (Camera methods) ---- */
PyObject *cpy_camera_distort_normalized(PyObject *self, PyObject *arg);
PyObject *cpy_camera_undistort_normalized(PyObject *self, PyObject *args, PyObject *kw);
PyObject *cpy_camera_valid_domain(PyObject *self, PyObject *unused);
PyObject *cpy_camera_valid_angle(PyObject *self, PyObject *unused);
PyObject *cpy_camera_weak_perspective_reference_depth(PyObject *self, PyObject *points);
PyObject *cpy_camera_weak_perspective_error(PyObject *self, PyObject *args, PyObject *kw);
PyObject *cpy_camera_depth_rays(PyObject *self, PyObject *args, PyObject *kw);
PyObject *cpy_camera_depth_to_points(PyObject *self, PyObject *args, PyObject *kw);
/* DepthRays and CloudResult, added to the module. */
int cpy_depth_rays_init(PyObject *module);

/* ---- stereo.c, rig.c ---- */
int cpy_stereo_init(PyObject *module);
int cpy_rig_init(PyObject *module);
int cpy_posed_images_init(PyObject *module);
/* ColorAccumulator and ColorViewsResult (color_accumulator.c), added to the module. */
int cpy_color_accumulator_init(PyObject *module);
PyObject *cpy_camera_may_see_box(PyObject *self, PyObject *args, PyObject *kw);
int cpy_images_init_types(PyObject *module);
/* Map options from keyword values (R, new_K, projection); `storage` holds what they point to. */
typedef struct cpy_map_storage {
    camproj_mat3 r;
    camproj_intrinsics k;
} cpy_map_storage;
int cpy_map_options(PyObject *r, PyObject *new_k, PyObject *projection, cpy_map_storage *st,
                    camproj_map_options *out);

/* ---- resident.c ---- */
typedef struct cpy_resident {
    PyObject_HEAD
    camproj_resident_points *points;
    cpy_context *context; /* counted in its users while alive */
    Py_ssize_t running;   /* calls in flight (GIL held to count) */
    bool closed;
    bool initialised; /* __init__ succeeded once: a second call raises, closed or not */
} cpy_resident;
extern PyTypeObject *cpy_resident_type;
int cpy_resident_init_type(PyObject *module);
/* The points for a call on context `c` (counted as running, a reference held), or NULL
 * with ValueError when closed or of another context; every success ends with _end. */
const camproj_resident_points *cpy_resident_begin(cpy_resident *r, const cpy_context *c);
void cpy_resident_end(cpy_resident *r);

/* ---- transforms.c ---- */
/* The fixed-size functions (homogeneous, transforms, rotations, poses, views) and the Pose
 * and Extrinsics types, added to the module. */
int cpy_transforms_init(PyObject *module);

/* ---- calibration.c ---- */
PyObject *cpy_read_calibration(PyObject *module, PyObject *args, PyObject *kw);
PyObject *cpy_write_calibration(PyObject *module, PyObject *args, PyObject *kw);
PyObject *cpy_calibration_from_bytes(PyObject *module, PyObject *args, PyObject *kw);
PyObject *cpy_calibration_to_bytes(PyObject *module, PyObject *args, PyObject *kw);

#endif
