/**
 * @file camproj/camera.h
 * @brief Camera models: intrinsics, the general perspective camera K [R* | t*] (with its
 *        front and physical inverted pinhole forms), weak perspective and affine cameras;
 *        projection matrices and their decomposition; single-point projection.
 *
 * Pipeline of a camera, for a world point X_w:
 *   1. X_c = R* X_w + t*                       (::camproj_extrinsics, every model)
 *   2. normalised image point, by model:
 *      - perspective, image plane in front:    (x, y) = ( X_c.x / X_c.z,  X_c.y / X_c.z)
 *      - perspective, inverted (physical):     (x, y) = (-X_c.x / X_c.z, -X_c.y / X_c.z)
 *        (the pinhole camera's real image behind the centre, upside down)
 *      - weak perspective, reference depth z0: (x, y) = s (X_c.x / z0, X_c.y / z0), s = +1,
 *        or -1 for the inverted form
 *   3. lens distortion of (x, y) (see distortion.h), perspective models only
 *   4. pixels: u = fx x + skew y + cx,  v = fy y + cy
 * An affine camera replaces 2-4 by one affine map: (u, v) = A (X_c, 1), A a 2x4 matrix.
 *
 * Pixel convention (OpenCV's): pixel centres are at integer coordinates, the image covers
 * [-0.5, width - 0.5) x [-0.5, height - 0.5), u to the right, v down.
 *
 * Thread-safety: safe (pure functions on caller-owned values).
 */
#ifndef CAMPROJ_CAMERA_H
#define CAMPROJ_CAMERA_H

#include <stdbool.h>
#include <stdint.h>

#include "camproj/distortion.h"
#include "camproj/pose.h"
#include "camproj/status.h"
#include "camproj/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Intrinsic parameters, K = [fx skew cx; 0 fy cy; 0 0 1].
 * fx, fy > 0 are the focal lengths in pixels (alpha_u, alpha_v); skew in pixels is K[0][1]
 * (0 for rectangular pixels); (cx, cy) is the principal point in pixels.
 */
typedef struct camproj_intrinsics {
    double fx;   /**< pixels */
    double fy;   /**< pixels */
    double skew; /**< pixels, the K[0][1] entry */
    double cx;   /**< pixels */
    double cy;   /**< pixels */
} camproj_intrinsics;

/** Intrinsics straight from pixel values. fx, fy must be finite and > 0. */
CAMPROJ_API camproj_status camproj_intrinsics_from_pixels(double fx, double fy, double skew,
                                                          double cx, double cy,
                                                          camproj_intrinsics *out);

/**
 * Intrinsics from physical parameters: focal length `f_mm` (mm), pixel densities `k_u`,
 * `k_v` (pixels per mm, along the sensor's u and v axes), principal point (u0, v0) in
 * pixels and `theta`, the angle between the pixel axes (radians, pi/2 for rectangular
 * pixels, must lie in (0, pi)). Following Forsyth & Ponce:
 *   alpha = f k_u,  beta = f k_v,
 *   K = [alpha, -alpha cot(theta), u0; 0, beta / sin(theta), v0; 0, 0, 1].
 */
CAMPROJ_API camproj_status camproj_intrinsics_from_physical(double f_mm, double k_u, double k_v,
                                                            double u0, double v0, double theta,
                                                            camproj_intrinsics *out);

/** K as a 3x3 matrix. */
CAMPROJ_API camproj_status camproj_intrinsics_to_matrix(const camproj_intrinsics *k,
                                                        camproj_mat3 *out);
/**
 * Intrinsics from a 3x3 upper-triangular K (scaled so that K[2][2] = 1). A lower part that
 * is not zero, K[2][2] = 0, or fx, fy <= 0 after scaling give INVALID_ARGUMENT.
 */
CAMPROJ_API camproj_status camproj_intrinsics_from_matrix(camproj_mat3 k, camproj_intrinsics *out);

typedef enum camproj_camera_model {
    CAMPROJ_CAMERA_PERSPECTIVE = 0,      /**< pinhole / general K [R* | t*], with lens */
    CAMPROJ_CAMERA_WEAK_PERSPECTIVE = 1, /**< scaled orthographic at a reference depth */
    CAMPROJ_CAMERA_AFFINE = 2,           /**< general affine, last row (0 0 0 1) */
} camproj_camera_model;

/** "perspective", "weak_perspective", "affine"; "unknown" otherwise. Never NULL. */
CAMPROJ_API const char *camproj_camera_model_name(camproj_camera_model model);
/** The model a name of camproj_camera_model_name() names; false otherwise. */
CAMPROJ_API bool camproj_camera_model_parse(const char *name, camproj_camera_model *out);

typedef enum camproj_image_plane {
    /** Virtual image plane in front of the centre: u = f x / z (OpenCV, the default). */
    CAMPROJ_IMAGE_PLANE_FRONT = 0,
    /** Physical pinhole: image plane behind the centre, u = -f x / z (image inverted). */
    CAMPROJ_IMAGE_PLANE_INVERTED = 1,
} camproj_image_plane;

/**
 * A camera. A plain value: fill it with one of the camproj_camera_init_* functions (which
 * validate), or by hand followed by camproj_camera_validate(). Every function that takes a
 * camera validates it again and refuses an invalid one with INVALID_ARGUMENT.
 */
typedef struct camproj_camera {
    camproj_camera_model model;
    camproj_image_plane image_plane; /**< perspective and weak perspective */
    camproj_intrinsics intrinsics;   /**< perspective and weak perspective */
    camproj_extrinsics extrinsics;   /**< world -> camera, every model */
    /** Weak perspective: depth z0 > 0 (camera frame, world units) the scene is flattened at. */
    double reference_depth;
    /** Affine: pixel = affine * [X_c; 1], rows u and v of the 3x4 matrix. */
    double affine[2][4];
    /** Perspective and weak perspective; must be NONE for an affine camera. */
    camproj_distortion distortion;
    /** Image size in pixels, or 0 x 0 for none. When set, projections that fall outside
     *  [-0.5, w - 0.5) x [-0.5, h - 0.5) get ::CAMPROJ_POINT_OUTSIDE_IMAGE. */
    uint32_t image_width, image_height;
} camproj_camera;

/**
 * A perspective camera. `extrinsics` NULL means the identity, `distortion` NULL none.
 * `image_width`, `image_height`: 0, 0 for no image bounds.
 */
CAMPROJ_API camproj_status camproj_camera_init_perspective(const camproj_intrinsics *intrinsics,
                                                           const camproj_extrinsics *extrinsics,
                                                           const camproj_distortion *distortion,
                                                           uint32_t image_width,
                                                           uint32_t image_height,
                                                           camproj_camera *out);

/**
 * The weak perspective camera of a perspective one at `reference_depth` (> 0, camera
 * frame): same intrinsics, extrinsics, image plane, lens and image size, but every point
 * is projected as if it were at depth z0. See camproj_weak_perspective_error() for how far
 * this is from the perspective projection.
 */
CAMPROJ_API camproj_status camproj_camera_init_weak_perspective(const camproj_camera *perspective,
                                                                double reference_depth,
                                                                camproj_camera *out);

/**
 * A general affine camera from a 3x4 matrix acting on world points, whose last row must
 * be (0 0 0 1). Its extrinsics are the identity, so the depth it reports is the world z.
 */
CAMPROJ_API camproj_status camproj_camera_init_affine(camproj_mat34 m, uint32_t image_width,
                                                      uint32_t image_height, camproj_camera *out);

/**
 * An orthographic camera: the special affine camera u = sx X_c.x + cx, v = sy X_c.y + cy,
 * with `sx`, `sy` > 0 in pixels per world unit. `extrinsics` NULL means the identity.
 */
CAMPROJ_API camproj_status camproj_camera_init_orthographic(
    double sx, double sy, double cx, double cy, const camproj_extrinsics *extrinsics,
    uint32_t image_width, uint32_t image_height, camproj_camera *out);

/** OK, or INVALID_ARGUMENT with a message naming the offending field. */
CAMPROJ_API camproj_status camproj_camera_validate(const camproj_camera *camera);

/**
 * The 3x4 projection matrix of the camera's linear part (lens distortion is not linear and
 * is left out): P = K [R* | t*] for the front form, K diag(-1, -1, 1) [R* | t*] for the
 * inverted form, K [r1 t1; r2 t2; 0 z0] / z0 for weak perspective (so that its last row is
 * (0 0 0 1)), A [R* | t*] (last row (0 0 0 1)) for affine.
 */
CAMPROJ_API camproj_status camproj_camera_projection_matrix(const camproj_camera *camera,
                                                            camproj_mat34 *out);

/**
 * Decomposes a finite perspective projection matrix P ~ K [R | t] (any non-zero scale,
 * either sign) into intrinsics with fx, fy > 0, a proper rotation and the translation, by
 * an RQ decomposition of its left 3x3 block, as cv::decomposeProjectionMatrix. `centre`
 * (optional, may be NULL) receives the camera centre C = -R^T t. A singular left block
 * (an affine or degenerate P) gives SINGULAR.
 */
CAMPROJ_API camproj_status camproj_decompose_projection_matrix(camproj_mat34 p,
                                                               camproj_intrinsics *intrinsics,
                                                               camproj_extrinsics *extrinsics,
                                                               camproj_vec3 *centre);

/**
 * Projects one world point. Returns INVALID_ARGUMENT only for bad arguments; the point's
 * outcome goes to `*status` (never NULL). `pixel` receives (u, v), NaN unless the status
 * is OK or OUTSIDE_IMAGE. `depth` (may be NULL) receives X_c.z for finite input.
 * This is the CPU reference path; camproj_project_points() is the bulk form.
 */
CAMPROJ_API camproj_status camproj_project_point(const camproj_camera *camera, camproj_vec3 world,
                                                 camproj_vec2 *pixel, double *depth,
                                                 camproj_point_status *status);

/**
 * Inverse of projection for one pixel with known depth (X_c.z, not the range along the
 * ray): undistorts, back-projects and returns the world point. `criteria` may be NULL (its
 * tolerance is in pixels). Status: OK, NONFINITE, BEHIND_CAMERA (depth <= 0),
 * OUT_OF_DOMAIN, NOT_CONVERGED. An affine camera whose 2x2 block on (x, y) is singular
 * cannot be inverted and gives INVALID_ARGUMENT.
 */
CAMPROJ_API camproj_status camproj_unproject_pixel(const camproj_camera *camera, camproj_vec2 pixel,
                                                   double depth,
                                                   const camproj_solver_options *criteria,
                                                   camproj_vec3 *world,
                                                   camproj_point_status *status);

#ifdef __cplusplus
}
#endif

#endif
