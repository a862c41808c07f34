/* Internal: how well a view sees a point, per camproj_view_choice (smaller is better),
 * from the point in the camera's frame and, for the frontal rule, its normal there. The
 * score is computed in double and rounded to float32; NaN (a point at the camera centre)
 * becomes +infinity, so that every score compares and the lower view index breaks ties. */
#ifndef CAMPROJ_HOST_VIEW_SCORES_H
#define CAMPROJ_HOST_VIEW_SCORES_H

#include <math.h>
#include <stdbool.h>

#include "api/views.h"
#include "camproj/color_accumulator.h"

static inline float cp_view_score(camproj_view_choice choice, bool parallel, const double xc[3],
                                  const double normal_c[3])
{
    const double range = sqrt(xc[0] * xc[0] + xc[1] * xc[1] + xc[2] * xc[2]);
    double score;
    switch (choice) {
    case CAMPROJ_CHOICE_CENTRAL:
        score = parallel ? sqrt(xc[0] * xc[0] + xc[1] * xc[1]) : 1.0 - xc[2] / range;
        break;
    case CAMPROJ_CHOICE_FRONTAL: {
        /* The ray to the camera centre: -xc, or the camera's z axis for a parallel
         * projection; the normal's orientation does not matter. */
        const double nn =
            sqrt(normal_c[0] * normal_c[0] + normal_c[1] * normal_c[1] + normal_c[2] * normal_c[2]);
        const double cosine =
            parallel ? fabs(normal_c[2]) / nn
                     : fabs(normal_c[0] * xc[0] + normal_c[1] * xc[1] + normal_c[2] * xc[2]) /
                           (nn * range);
        score = isfinite(cosine) ? 1.0 - fmin(cosine, 1.0) : 1.0;
        break;
    }
    default: score = parallel ? xc[2] : range; break;
    }
    const float f = cp_float_saturated(score);
    return isnan(f) ? INFINITY : f;
}

#endif
