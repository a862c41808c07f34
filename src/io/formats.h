/* Internal: the calibration file formats, one list each for the one-camera formats
 * (camproj_calibration_format) and the rig formats (camproj_rig_format), from which their
 * public names and parses are generated, and the check of which lenses a format holds
 * (the `formats` column of core/lens_models.h).
 *
 *   X(id, lens bit, what messages call it, the name users type, extension or NULL)
 *
 * The extension is the one writing with AUTO chooses the format by (yml and yaml are one);
 * OpenCV JSON owns .json among the one-camera formats, Basalt among the rig formats. */
#ifndef CAMPROJ_IO_FORMATS_H
#define CAMPROJ_IO_FORMATS_H

#include "camproj/calibration.h"
#include "camproj/rig.h"
#include "camproj/status.h"
#include "core/lens_models.h"

#define CP_CALIBRATION_FORMATS(X)                                                                  \
    X(OPENCV_YAML, CP_IN_OPENCV, "OpenCV YAML/JSON", "opencv-yaml", "yml")               \
    X(OPENCV_JSON, CP_IN_OPENCV, "OpenCV YAML/JSON", "opencv-json", "json")              \
    X(ROS_YAML, CP_IN_ROS, "ROS camera_info", "ros", NULL)                                         \
    X(COLMAP_TEXT, CP_IN_COLMAP, "COLMAP", "colmap", "txt")

#define CP_RIG_FORMATS(X)                                                                          \
    X(KALIBR, CP_IN_KALIBR, "Kalibr", "kalibr", "yaml")                                            \
    X(BASALT, CP_IN_BASALT, "Basalt", "basalt", "json")

/* The rig format AUTO writes `path` in, from its extension (.yaml / .yml: Kalibr, .json:
 * Basalt); AUTO when the extension says none. */
camproj_rig_format cp_rig_format_from_path(const char *path);

/* UNSUPPORTED, "<what>: <format> has no camera for the lens <name> (it holds ...)", unless
 * the format (a CP_IN_* bit) holds `model`. `what` may be NULL. */
camproj_status cp_format_check_lens(unsigned format, const char *what,
                                    camproj_distortion_model model);

#endif
