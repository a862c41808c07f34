/* Internal: the lens models, one row each, from which everything that depends on the set of
 * lenses is generated: the checks of the public enum and the shaders' CP_LENS_* ids
 * (core/model.h), the coefficient counts, camproj_distortion_model_name() and _parse() (and
 * through them every message, the tool and the Python module), which file formats hold the
 * lens (io/formats.c), and the Vulkan variant key's bound (vk/vk_kernels.h).
 *
 * Columns:
 *   id      the suffix of CAMPROJ_DISTORTION_<id> and of the shaders' CP_LENS_<id>
 *   name    what users type and read
 *   count   the fixed coefficient count (0 for none; Brown-Conrady's varies: 4, 5, 8, 12
 *           or 14)
 *   kind    POINT: distorts a normalised point (x/z, y/z); RAY: maps the ray itself, so it
 *           can see 180 degrees and more (the shaders test cp_lens_takes_ray(), which the
 *           ids' order makes one comparison: every RAY id is above every POINT id)
 *   formats the calibration files that can hold it (CP_IN_* of io/formats.h; the rig
 *           formats Kalibr and Basalt, the one-camera formats OpenCV, ROS and COLMAP)
 *
 * Adding a lens: docs/architecture.md, "Checklists". */
#ifndef CAMPROJ_CORE_LENS_MODELS_H
#define CAMPROJ_CORE_LENS_MODELS_H

/* The file formats, as bits of the `formats` column. */
#define CP_IN_OPENCV 0x01u /* OpenCV YAML and JSON (cv::FileStorage) */
#define CP_IN_ROS 0x02u    /* ROS camera_info */
#define CP_IN_COLMAP 0x04u /* COLMAP cameras.txt */
#define CP_IN_KALIBR 0x08u /* Kalibr camchain.yaml */
#define CP_IN_BASALT 0x10u /* Basalt calibration JSON */
#define CP_IN_ALL (CP_IN_OPENCV | CP_IN_ROS | CP_IN_COLMAP | CP_IN_KALIBR | CP_IN_BASALT)

#define CP_LENS_KIND_POINT 0
#define CP_LENS_KIND_RAY 1

#define CP_LENS_MODELS(X)                                                                          \
    X(NONE, "none", 0, POINT, CP_IN_ALL)                                                           \
    X(BROWN_CONRADY, "brown_conrady", 0, POINT, CP_IN_ALL)                                         \
    X(KANNALA_BRANDT, "kannala_brandt", 4, POINT, CP_IN_ALL)                                       \
    X(UNIFIED, "unified", 1, RAY, CP_IN_KALIBR | CP_IN_BASALT)                                     \
    X(EXTENDED_UNIFIED, "extended_unified", 2, RAY, CP_IN_KALIBR | CP_IN_BASALT)                   \
    X(DOUBLE_SPHERE, "double_sphere", 2, RAY, CP_IN_KALIBR | CP_IN_BASALT)                         \
    X(FOV, "fov", 1, RAY, CP_IN_COLMAP | CP_IN_KALIBR | CP_IN_BASALT)                              \
    X(MEI, "mei", 5, RAY, CP_IN_KALIBR)                                                            \
    X(FISHEYE624, "fisheye624", 12, RAY, CP_IN_COLMAP)                                             \
    X(THIN_PRISM_FISHEYE, "thin_prism_fisheye", 8, RAY, CP_IN_COLMAP)

/* How many models the list holds. */
#define CP_LENS_COUNT_ONE(id, name, count, kind, formats) +1
#define CP_LENS_MODEL_COUNT (0 CP_LENS_MODELS(CP_LENS_COUNT_ONE))

#endif
