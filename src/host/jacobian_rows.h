/* Internal: camproj_project_jacobians() and camproj_project_jacobian_opencv() after
 * validation, on the host for every backend. */
#ifndef CAMPROJ_HOST_JACOBIAN_ROWS_H
#define CAMPROJ_HOST_JACOBIAN_ROWS_H

#include <stddef.h>

#include "api/views.h"
#include "backend.h"
#include "camproj/jacobians.h"
#include "core/jacobian.h"

/* The derivative outputs in a fixed order, with their components. */
enum {
    CP_JAC_PIXELS,
    CP_JAC_POINT,
    CP_JAC_ROTATION,
    CP_JAC_TRANSLATION,
    CP_JAC_INTRINSICS,
    CP_JAC_LENS,
    CP_JAC_COUNT
};

/* A validated call: the camera's setup, the points and the outputs (data NULL where not
 * asked for). */
typedef struct cp_jacobian_pass {
    cp_jacobian_setup setup;
    cp_view points;
    cp_view out[CP_JAC_COUNT];
    cp_view status;
    double *opencv; /* cv::projectPoints' matrix, or NULL */
    size_t opencv_columns;
} cp_jacobian_pass;

/* Every point's derivatives into the pass's outputs, its status into p->status (when set),
 * each status counted into `counts`. */
void cp_host_jacobians(camproj_context *ctx, const cp_jacobian_pass *p, cp_counts counts);

#endif
