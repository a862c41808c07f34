/* The wide-angle lenses the tests use (test_wide_angle.c, test_vulkan_models.c): one or two
 * of each model, folding and not, and the helpers to make them and aim rays at them. */
#ifndef CAMPROJ_TESTS_WIDE_ANGLE_LENSES_H
#define CAMPROJ_TESTS_WIDE_ANGLE_LENSES_H

#include <math.h>

#include "test_util.h"

/* ---- the lenses under test ---- */
typedef struct lens_case {
    const char *name;
    camproj_distortion_model model;
    unsigned count;
    double k[12];
} lens_case;

__attribute__((unused)) static const lens_case wide_lenses[] = {
    {"UCM alpha 0.6 (folds)", CAMPROJ_DISTORTION_UNIFIED, 1, {0.6}},
    {"UCM alpha 0.4", CAMPROJ_DISTORTION_UNIFIED, 1, {0.4}},
    {"EUCM alpha 0.63 beta 1.1 (folds)", CAMPROJ_DISTORTION_EXTENDED_UNIFIED, 2, {0.63, 1.1}},
    {"EUCM alpha 0.45 beta 0.9", CAMPROJ_DISTORTION_EXTENDED_UNIFIED, 2, {0.45, 0.9}},
    {"double sphere xi -0.2 alpha 0.59 (folds)", CAMPROJ_DISTORTION_DOUBLE_SPHERE, 2, {-0.2, 0.59}},
    {"double sphere xi 0.3 alpha 0.45", CAMPROJ_DISTORTION_DOUBLE_SPHERE, 2, {0.3, 0.45}},
    {"FOV w 0.9", CAMPROJ_DISTORTION_FOV, 1, {0.9}},
    {"Mei xi 0.9", CAMPROJ_DISTORTION_MEI, 5, {0.9, -0.12, 0.02, 4e-4, -3e-4}},
    {"Mei xi 1.6 (folds)", CAMPROJ_DISTORTION_MEI, 5, {1.6, -0.05, 0.004, -2e-4, 3e-4}},
    {"Fisheye624",
     CAMPROJ_DISTORTION_FISHEYE624,
     12,
     {0.02, -0.004, 1e-3, -2e-4, 3e-5, -2e-6, 4e-4, -3e-4, 2e-4, -1e-5, -1e-4, 2e-5}},
    {"thin-prism fisheye",
     CAMPROJ_DISTORTION_THIN_PRISM_FISHEYE,
     8,
     {0.015, -0.003, 3e-4, -2e-4, 4e-4, -3e-5, 2e-4, -1e-4}},
};
enum { WIDE_LENSES = sizeof wide_lenses / sizeof wide_lenses[0] };

static inline camproj_distortion lens_of(const lens_case *l)
{
    camproj_distortion d;
    CK_OK(camproj_distortion_init(l->model, l->k, l->count, &d));
    return d;
}

static inline double valid_angle(const camproj_distortion *d)
{
    double a = NAN;
    CK_OK(camproj_distortion_valid_angle(d, &a));
    return a;
}

/* A camera-frame ray at `theta` from the axis, azimuth `phi`, length `len`. */
static inline camproj_vec3 ray_at(double theta, double phi, double len)
{
    return (camproj_vec3){len * sin(theta) * cos(phi), len * sin(theta) * sin(phi),
                          len * cos(theta)};
}

#endif
