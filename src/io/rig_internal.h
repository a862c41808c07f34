/* Internal: the rig formats behind camproj/rig.h, one file each, and what they share. */
#ifndef CAMPROJ_IO_RIG_INTERNAL_H
#define CAMPROJ_IO_RIG_INTERNAL_H

#include "camproj/rig.h"
#include "io/doc.h"
#include "io/text.h"

/* Readers fill a zeroed rig; writers append to `text` a rig that validated. */
camproj_status cp_read_kalibr(const cp_doc *doc, camproj_rig *out);
camproj_status cp_read_basalt(const cp_doc *doc, camproj_rig *out);
camproj_status cp_write_kalibr(const camproj_rig *rig, cp_text *text);
camproj_status cp_write_basalt(const camproj_rig *rig, cp_text *text);

/* Up to `max` numbers of a sequence node; PARSE errors name `what` and the line. */
camproj_status cp_rig_numbers(const cp_doc *doc, const cp_doc_node *node, unsigned line,
                              const char *what, double *out, size_t max, size_t *count);
/* The image size a [width, height] list gives (`node` NULL: missing, reported at `line`):
 * whole pixels from 1 to 2^31 - 1, else a parse error at the list's line. */
camproj_status cp_rig_resolution(const cp_doc *doc, const cp_doc_node *node, unsigned line,
                                 uint32_t *width, uint32_t *height);

/* A camera from its pixel intrinsics and lens, read at `line`: the library's own checks,
 * as PARSE errors with the file and line. */
camproj_status cp_rig_set_camera(const cp_doc *doc, unsigned line, const double k[4],
                                 camproj_distortion_model model, const double *coeffs,
                                 unsigned count, camproj_rig_camera *out);

/* `a` after `b`: X -> a(b(X)). */
camproj_extrinsics cp_extrinsics_compose(const camproj_extrinsics *a, const camproj_extrinsics *b);
/* The inverse transform. */
camproj_extrinsics cp_extrinsics_inverse(const camproj_extrinsics *e);

#endif
