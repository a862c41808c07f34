/* Internal: the calibration formats behind camproj/calibration.h, one file each. */
#ifndef CAMPROJ_IO_CALIB_INTERNAL_H
#define CAMPROJ_IO_CALIB_INTERNAL_H

#include "camproj/calibration.h"
#include "io/doc.h"
#include "io/text.h"

/* Readers fill a calibration that starts as camproj_calibration_empty(). */
camproj_status cp_read_opencv(const cp_doc *doc, camproj_calibration *out);
camproj_status cp_read_ros(const cp_doc *doc, camproj_calibration *out);
camproj_status cp_read_colmap(const char *data, size_t size, const char *name,
                              camproj_calibration *out);

/* Writers append to `text`; the calibration was validated by the caller. */
camproj_status cp_write_opencv(const camproj_calibration *cal, int json, cp_text *text);
camproj_status cp_write_ros(const camproj_calibration *cal, cp_text *text);
camproj_status cp_write_colmap(const camproj_calibration *cal, cp_text *text);

/* Sets `cal->distortion` from `count` coefficients read at `line`: exactly a count OpenCV
 * defines (Brown-Conrady 4, 5, 8, 12 or 14; fisheye 4), else an error naming the count.
 * (COLMAP's models with fewer coefficients are padded by their reader: they are defined
 * as OpenCV's lens with the rest zero.) */
camproj_status cp_calib_set_distortion(const cp_doc *doc, unsigned line,
                                       camproj_distortion_model model, const double *coeffs,
                                       size_t count, camproj_calibration *cal);
/* Intrinsics from a row-major 3 x 3 K read at `line`: upper triangular, K[2][2] = 1. */
camproj_status cp_calib_set_camera_matrix(const cp_doc *doc, unsigned line, const double *k,
                                          camproj_calibration *cal);

/* Whether coefficients [from, count) of a distortion are all zero. */
int cp_calib_zero_from(const camproj_distortion *d, unsigned from);

#endif
