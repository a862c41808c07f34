/* Internal: validation of distortion parameters and their valid domain. */
#ifndef CAMPROJ_CORE_LENS_H
#define CAMPROJ_CORE_LENS_H

#include "camproj/distortion.h"
#include "core/model.h"

/* The valid domain of a lens (see distortion.h). */
typedef struct cp_lens_domain {
    double radius;           /* undistorted normalised radius; INFINITY if unbounded */
    double distorted_radius; /* radial image of the edge */
    double theta;            /* largest angle from the axis (up to pi for ray lenses) */
    /* The edge in the plane the two-dimensional solver works in (cp_undistort_plane):
     * `radius` for Brown-Conrady, Mei's sphere-projected radius, the fisheye models'
     * equidistant radius (the angle); INFINITY if unbounded. */
    double plane_radius;
} cp_lens_domain;

/* OK if model, count and coefficients are usable; else INVALID_ARGUMENT naming `name`. */
camproj_status cp_check_distortion(const camproj_distortion *d, const char *name);

/* Computes the domain from scratch (tens of microseconds). `d` must have passed
 * cp_check_distortion(). */
cp_lens_domain cp_compute_lens_domain(const camproj_distortion *d);

/* The domain of a checked distortion, computed or remembered from this thread's last few
 * distortions (an exact match of model, count and coefficients). */
cp_lens_domain cp_distortion_domain(const camproj_distortion *d);

/* The prepared k[] and xi of a lens (camproj_model.h, "ray lenses"), from a checked
 * distortion. */
void cp_lens_coefficients(const camproj_distortion *d, cp_camera *c);

/* Fills the lens part of a prepared camera (lens id, k[], tilt, domain) from a checked
 * distortion. */
void cp_prepare_lens(const camproj_distortion *d, cp_camera *c);

/* The tilted sensor's homography (OpenCV's matTilt, row-major) for tau_x, tau_y (radians)
 * and its derivatives with respect to each. */
void cp_tilt_matrix_derivatives(double tau_x, double tau_y, double tilt[9], double d_tau_x[9],
                                double d_tau_y[9]);

/* Copies `criteria` (or the defaults if NULL) into `out` after checking its ranges. */
camproj_status cp_check_criteria(const camproj_solver_options *criteria,
                                 camproj_solver_options *out);

#endif
