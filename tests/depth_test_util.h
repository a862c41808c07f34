/* The camera, cloud and image views the depth-image suites share (test_depth.c,
 * test_scene.c). */
#ifndef CAMPROJ_TESTS_DEPTH_TEST_UTIL_H
#define CAMPROJ_TESTS_DEPTH_TEST_UTIL_H

#include <stdbool.h>

#include "test_util.h"

#define W 64
#define H 48

/* The camera of these tests, with lens `lens` (0 none, 1 Brown-Conrady 5, 2 Kannala-Brandt)
 * and, when `bounds`, its 64x48 image size. */
static inline camproj_camera test_camera(int lens, bool bounds)
{
    camproj_intrinsics k;
    ck_assert_int_eq(camproj_intrinsics_from_pixels(60.0, 58.0, 0.0, 31.5, 23.5, &k), CAMPROJ_OK);
    camproj_extrinsics e;
    ck_assert_int_eq(camproj_extrinsics_from_rvec_tvec((camproj_vec3){0.1, -0.2, 0.05},
                                                       (camproj_vec3){0.3, -0.1, 0.5}, &e),
                     CAMPROJ_OK);
    static const double bc[5] = {-0.2, 0.05, 1e-3, -2e-3, 0.01};
    static const double kb[4] = {0.05, -0.01, 2e-3, -1e-4};
    camproj_distortion d;
    if (lens == 1)
        ck_assert_int_eq(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, bc, 5, &d),
                         CAMPROJ_OK);
    else if (lens == 2)
        ck_assert_int_eq(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, kb, 4, &d),
                         CAMPROJ_OK);
    else
        ck_assert_int_eq(camproj_distortion_init(CAMPROJ_DISTORTION_NONE, NULL, 0, &d), CAMPROJ_OK);
    camproj_camera cam;
    ck_assert_int_eq(camproj_camera_init_perspective(&k, &e, &d, bounds ? W : 0, bounds ? H : 0,
                                                     &cam),
                     CAMPROJ_OK);
    return cam;
}

/* A cloud around the camera's view: most points in front and in view, some behind the
 * camera, some far outside the image, some exactly on top of each other. */
static inline double *test_cloud(size_t n, uint64_t seed)
{
    test_rng rng = {seed};
    double *p = malloc(3 * n * sizeof *p);
    ck_assert_ptr_nonnull(p);
    for (size_t i = 0; i < n; i++) {
        if (i > 10 && i % 97 == 0) { /* a duplicate of an earlier point: a tie */
            size_t j = (size_t)(rng_next(&rng) % i);
            memcpy(p + 3 * i, p + 3 * j, 3 * sizeof *p);
            continue;
        }
        double z = rng_uniform(&rng, -0.5, 6.0);
        p[3 * i] = rng_uniform(&rng, -0.8, 0.8) * (z > 0 ? z : 1.0);
        p[3 * i + 1] = rng_uniform(&rng, -0.6, 0.6) * (z > 0 ? z : 1.0);
        p[3 * i + 2] = z;
    }
    return p;
}

static inline camproj_image_view image_of(void *data, camproj_pixel_type type, size_t scalar)
{
    camproj_image_view v = {data, W, H, W * scalar, 1, type};
    return v;
}

#endif
