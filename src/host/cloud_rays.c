/* The rays of depth images to clouds (cloud_rays.h), once per camera: the backend's
 * unprojection of every pixel centre at depth 1. */
#include "host/cloud_rays.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "api/context_internal.h"
#include "core/error.h"

/* Rows of pixels unprojected per backend call: bounded scratch for any image size. */
#define CP_RAY_ROWS_MAX_PIXELS ((size_t)1 << 18)

camproj_status cp_host_compute_rays(camproj_context *ctx, const cp_camera *camera,
                                    const camproj_solver_options *criteria,
                                    camproj_depth_measure measure, size_t width, size_t height,
                                    float *rays, unsigned char *status, double *ray_max)
{
    cp_unproject_job job;
    memset(&job, 0, sizeof job);
    job.camera = *camera;
    /* The camera frame: rays are per pixel, the pose applies per frame. */
    for (int i = 0; i < 9; i++)
        job.camera.rot[i] = (i % 4 == 0) ? 1.0 : 0.0;
    job.camera.trans[0] = job.camera.trans[1] = job.camera.trans[2] = 0.0;
    job.camera.flags &= ~CP_FLAG_IMAGE_BOUNDS;
    job.max_iterations = criteria->max_iterations;
    job.tolerance = criteria->tolerance;
    size_t rows = CP_RAY_ROWS_MAX_PIXELS / width;
    if (rows == 0)
        rows = 1;
    const size_t n = rows * width;
    double *pixels = malloc(n * 2 * sizeof(double)), *ones = malloc(n * sizeof(double));
    double *points = malloc(n * 3 * sizeof(double));
    camproj_status s = CAMPROJ_OK;
    if (!pixels || !ones || !points)
        s = cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate %zu rows of rays", rows);
    for (size_t k = 0; s == CAMPROJ_OK && k < n; k++)
        ones[k] = 1.0;
    for (size_t y0 = 0; s == CAMPROJ_OK && y0 < height; y0 += rows) {
        const size_t h = height - y0 < rows ? height - y0 : rows, m = h * width;
        for (size_t k = 0; k < m; k++) {
            pixels[2 * k] = (double)(k % width);
            pixels[2 * k + 1] = (double)(y0 + k / width);
        }
        job.pixels = (cp_view){(unsigned char *)pixels, m, 2 * sizeof(double),
                               CAMPROJ_SCALAR_FLOAT64, 2, 2 * sizeof(double)};
        job.depths = (cp_view){(unsigned char *)ones, m, sizeof(double), CAMPROJ_SCALAR_FLOAT64, 1,
                               sizeof(double)};
        job.points = (cp_view){(unsigned char *)points, m, 3 * sizeof(double),
                               CAMPROJ_SCALAR_FLOAT64, 3, 3 * sizeof(double)};
        job.status = (cp_view){status + y0 * width, m, 1, CAMPROJ_SCALAR_UINT8, 1, 1};
        cp_counts ignored = {0};
        s = ctx->ops->unproject_pixels(ctx, &job, ignored);
        for (size_t k = 0; s == CAMPROJ_OK && k < m; k++) {
            float *ray = rays + 3 * (y0 * width + k);
            double x = points[3 * k], yy = points[3 * k + 1], z = points[3 * k + 2];
            /* At depth 1 the point is the ray with z = 1 (up to the solver's rounding). */
            double scale = measure == CAMPROJ_DEPTH_RANGE ? 1.0 / sqrt(x * x + yy * yy + z * z)
                                                          : 1.0 / z;
            if (status[y0 * width + k] != CAMPROJ_POINT_OK || !isfinite(scale)) {
                if (status[y0 * width + k] == CAMPROJ_POINT_OK)
                    status[y0 * width + k] = CAMPROJ_POINT_NONFINITE;
                ray[0] = ray[1] = ray[2] = NAN;
                continue;
            }
            ray[0] = (float)(x * scale);
            ray[1] = (float)(yy * scale);
            ray[2] = measure == CAMPROJ_DEPTH_RANGE ? (float)(z * scale) : 1.0f;
            /* Near 90 degrees from the axis a z = 1 ray can exceed float: every depth
             * would give an infinite point. */
            if (!isfinite(ray[0]) || !isfinite(ray[1])) {
                status[y0 * width + k] = CAMPROJ_POINT_NONFINITE;
                ray[0] = ray[1] = ray[2] = NAN;
                continue;
            }
            for (int c = 0; c < 3; c++)
                *ray_max = fmax(*ray_max, fabs((double)ray[c]));
        }
    }
    free(pixels);
    free(ones);
    free(points);
    return s;
}
