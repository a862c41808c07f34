/* Internal: the names of camproj's enumerations, one list each, from which the public
 * camproj_<enum>_name() and camproj_<enum>_parse() functions are generated (names.c), and
 * through them the tool's and the Python module's choices and the Python stubs. Each row:
 * X(enum value, the name users type and read). The lens models' list, which has more
 * columns, is core/lens_models.h; the file formats' is io/formats.h. */
#ifndef CAMPROJ_CORE_NAMES_H
#define CAMPROJ_CORE_NAMES_H

#define CP_BACKEND_NAMES(X)                                                                        \
    X(CAMPROJ_BACKEND_AUTO, "auto")                                                                \
    X(CAMPROJ_BACKEND_CPU, "cpu")                                                                  \
    X(CAMPROJ_BACKEND_VULKAN, "vulkan")

#define CP_DEVICE_TYPE_NAMES(X)                                                                    \
    X(CAMPROJ_DEVICE_HOST, "host")                                                                 \
    X(CAMPROJ_DEVICE_DISCRETE_GPU, "discrete_gpu")                                                 \
    X(CAMPROJ_DEVICE_INTEGRATED_GPU, "integrated_gpu")                                             \
    X(CAMPROJ_DEVICE_VIRTUAL_GPU, "virtual_gpu")                                                   \
    X(CAMPROJ_DEVICE_VULKAN_CPU, "vulkan_cpu")                                                     \
    X(CAMPROJ_DEVICE_OTHER, "other")

#define CP_INTERPOLATION_NAMES(X)                                                                  \
    X(CAMPROJ_INTERPOLATION_BILINEAR, "bilinear")                                                  \
    X(CAMPROJ_INTERPOLATION_NEAREST, "nearest")                                                    \
    X(CAMPROJ_INTERPOLATION_BICUBIC, "bicubic")

#define CP_BORDER_NAMES(X)                                                                         \
    X(CAMPROJ_BORDER_CONSTANT, "constant")                                                         \
    X(CAMPROJ_BORDER_REPLICATE, "replicate")                                                       \
    X(CAMPROJ_BORDER_TRANSPARENT, "transparent")

#define CP_VIEW_PROJECTION_NAMES(X)                                                                \
    X(CAMPROJ_VIEW_PINHOLE, "pinhole")                                                             \
    X(CAMPROJ_VIEW_CYLINDRICAL, "cylindrical")                                                     \
    X(CAMPROJ_VIEW_EQUIRECTANGULAR, "equirectangular")                                             \
    X(CAMPROJ_VIEW_STEREOGRAPHIC, "stereographic")

#define CP_DEPTH_MEASURE_NAMES(X)                                                                  \
    X(CAMPROJ_DEPTH_Z, "z")                                                                        \
    X(CAMPROJ_DEPTH_RANGE, "range")

#define CP_UNDISTORTER_MODE_NAMES(X)                                                               \
    X(CAMPROJ_UNDISTORTER_MAP, "map")                                                              \
    X(CAMPROJ_UNDISTORTER_FUSED, "fused")

#define CP_CAMERA_MODEL_NAMES(X)                                                                   \
    X(CAMPROJ_CAMERA_PERSPECTIVE, "perspective")                                                   \
    X(CAMPROJ_CAMERA_WEAK_PERSPECTIVE, "weak_perspective")                                         \
    X(CAMPROJ_CAMERA_AFFINE, "affine")

#define CP_VIEW_CHOICE_NAMES(X)                                                                    \
    X(CAMPROJ_CHOICE_NEAREST, "nearest")                                                           \
    X(CAMPROJ_CHOICE_CENTRAL, "central")                                                           \
    X(CAMPROJ_CHOICE_MEAN, "mean")                                                                 \
    X(CAMPROJ_CHOICE_FRONTAL, "frontal")

/* Every list above, with the public type and function prefix it generates:
 * X(list, type, prefix) gives `const char *camproj_<prefix>_name(type)` and
 * `bool camproj_<prefix>_parse(const char *, type *)`. */
#define CP_NAMED_ENUMS(X)                                                                          \
    X(CP_BACKEND_NAMES, camproj_backend, backend)                                                  \
    X(CP_DEVICE_TYPE_NAMES, camproj_device_type, device_type)                                      \
    X(CP_INTERPOLATION_NAMES, camproj_interpolation, interpolation)                                \
    X(CP_BORDER_NAMES, camproj_border, border)                                                     \
    X(CP_VIEW_PROJECTION_NAMES, camproj_view_projection, view_projection)                          \
    X(CP_DEPTH_MEASURE_NAMES, camproj_depth_measure, depth_measure)                                \
    X(CP_UNDISTORTER_MODE_NAMES, camproj_undistorter_mode, undistorter_mode)                       \
    X(CP_CAMERA_MODEL_NAMES, camproj_camera_model, camera_model)                                   \
    X(CP_VIEW_CHOICE_NAMES, camproj_view_choice, view_choice)

#endif
