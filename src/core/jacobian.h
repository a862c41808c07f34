/* Internal: the derivatives of a projected pixel (camproj/jacobians.h), per point. */
#ifndef CAMPROJ_CORE_JACOBIAN_H
#define CAMPROJ_CORE_JACOBIAN_H

#include "camproj/camera.h"
#include "core/model.h"

#define CP_JACOBIAN_MAX_LENS 14

/* What every point of one call shares: the prepared camera, the pose's rotation vector
 * and the right Jacobian of its exponential, and the tilt's derivatives. */
typedef struct cp_jacobian_setup {
    cp_camera camera;
    unsigned lens_count; /* the distortion's coefficients (0 for none) */
    /* d(R p)/d rvec = -R [p]x Jr(rvec): Jr row-major. */
    double right_jacobian[9];
    /* 14-coefficient Brown-Conrady: the homography and its derivatives by tau_x, tau_y. */
    double tilt[9], tilt_d[2][9];
} cp_jacobian_setup;

/* Checks and prepares `camera` (any model; an affine camera has no intrinsics or lens).
 * The rotation derivatives are by `rvec` (which must give the camera's R), or by R's own
 * rotation vector when it is NULL. */
camproj_status cp_jacobian_setup_init(const camproj_camera *camera, const camproj_vec3 *rvec,
                                      cp_jacobian_setup *out);

/* One point's pixel, status and derivatives, each a 2-row block (u, then v) in
 * row-major order. The derivatives are NaN unless the status is OK or OUTSIDE_IMAGE. */
typedef struct cp_point_jacobian {
    double u, v;
    unsigned status;
    double point[2][3];       /* by the world point */
    double rotation[2][3];    /* by the pose's rotation vector (rvec) */
    double translation[2][3]; /* by the pose's translation (tvec) */
    double intrinsics[2][5];  /* fx, fy, cx, cy, skew */
    double lens[2][CP_JACOBIAN_MAX_LENS];
} cp_point_jacobian;

/* A wide-angle lens (cp_lens_takes_ray) at the ray it is handed: its distorted normalised
 * point, d/d ray (2x3) and d/d coefficient (2 rows, distortion.h's order). */
void cp_ray_lens_derivatives(const cp_camera *c, cp_vec3 ray, cp_vec2 *d, double dray[2][3],
                             double dk[2][CP_JACOBIAN_MAX_LENS]);

void cp_project_jacobian(const cp_jacobian_setup *s, cp_vec3 world, cp_point_jacobian *out);

/* A point without derivatives: its pixel and every derivative NaN, with `status`. */
void cp_point_jacobian_invalidate(cp_point_jacobian *o, unsigned status);

#endif
