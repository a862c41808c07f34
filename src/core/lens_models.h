/* Internal: the lens models, one row each, from which their checks, coefficient counts and
 * names are generated (camproj_distortion_model_name(), the messages of every reader and
 * writer, the tool and the Python module). Columns: the enum value's suffix
 * (CAMPROJ_DISTORTION_<ID>), the name users type and read, and the fixed coefficient count
 * (0 for none; Brown-Conrady's count varies: 4, 5, 8, 12 or 14). */
#ifndef CAMPROJ_CORE_LENS_MODELS_H
#define CAMPROJ_CORE_LENS_MODELS_H

#define CP_LENS_MODELS(X)                                                                          \
    X(NONE, "none", 0)                                                                             \
    X(BROWN_CONRADY, "brown_conrady", 0)                                                           \
    X(KANNALA_BRANDT, "kannala_brandt", 4)                                                         \
    X(UNIFIED, "unified", 1)                                                                       \
    X(EXTENDED_UNIFIED, "extended_unified", 2)                                                     \
    X(DOUBLE_SPHERE, "double_sphere", 2)                                                           \
    X(FOV, "fov", 1)                                                                               \
    X(MEI, "mei", 5)                                                                               \
    X(FISHEYE624, "fisheye624", 12)                                                                \
    X(THIN_PRISM_FISHEYE, "thin_prism_fisheye", 8)

#endif
