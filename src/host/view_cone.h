/* Internal: which parts of a cloud a view can see, as a cone around its optical axis that
 * holds every ray of its image and the four planes through the camera centre that bound
 * the image's normalised coordinates (a frustum without near and far planes), and the
 * test of a box against them. They only save work: a sphere they reject holds
 * no point that projects into the image (or within `margin` pixels of it), so the results
 * with and without them are the same. */
#ifndef CAMPROJ_HOST_VIEW_CONE_H
#define CAMPROJ_HOST_VIEW_CONE_H

#include <stdbool.h>

#include "camproj/camera.h"

typedef struct cp_view_cone {
    /* false: every box meets the view (a parallel projection, a lens that sees 180 degrees
     * or more, a border outside the lens's domain). */
    bool bounded;
    double half_angle; /* radians, below pi / 2 where bounded */
    double cos_half, sin_half; /* of half_angle: the box test compares cosines */
    /* Unit normals (camera frame) of the side planes: a point with n . X_c > 0 for one of
     * them is outside. */
    double planes[4][3];
    camproj_extrinsics extrinsics;
} cp_view_cone;

/* The cone of `camera` (which has an image size) holding the rays of every pixel within
 * `margin` pixels of its image. */
cp_view_cone cp_view_cone_of(const camproj_camera *camera, double margin);

/* Whether the box [lo, hi] (world frame) may hold a point of the cone and inside the four
 * planes (true also for non-finite input): its bounding sphere against the cone, its
 * corners against each plane. */
bool cp_view_cone_meets_box(const cp_view_cone *cone, const double lo[3], const double hi[3]);

#endif
