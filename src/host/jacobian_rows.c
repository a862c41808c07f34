/* Bulk derivatives of projection on the host (jacobian_rows.h): each point's
 * cp_project_jacobian on the context's threads, into the caller's views or OpenCV's
 * matrix. The backends have no Jacobian kernel: this runs for every backend. */
#include "host/jacobian_rows.h"

#include <math.h>
#include <string.h>

#include "api/context_internal.h"
#include "host/pixel_chunks.h"
#include "host/team.h"

/* Points a thread takes at once: their statuses are counted per block. */
#define CP_JACOBIAN_BLOCK 256

/* The values point i writes into output k, in the view's component order. */
static unsigned values_of(const cp_point_jacobian *j, int k, unsigned lens_count,
                          double values[2 * CP_JACOBIAN_MAX_LENS])
{
    switch (k) {
    case CP_JAC_PIXELS: values[0] = j->u, values[1] = j->v; return 2;
    case CP_JAC_POINT: memcpy(values, j->point, sizeof j->point); return 6;
    case CP_JAC_ROTATION: memcpy(values, j->rotation, sizeof j->rotation); return 6;
    case CP_JAC_TRANSLATION: memcpy(values, j->translation, sizeof j->translation); return 6;
    case CP_JAC_INTRINSICS: memcpy(values, j->intrinsics, sizeof j->intrinsics); return 10;
    default:
        for (unsigned i = 0; i < lens_count; i++)
            values[i] = j->lens[0][i], values[lens_count + i] = j->lens[1][i];
        return 2 * lens_count;
    }
}

/* The pixel decides the status, exactly as camproj_project_points decides it: a pixel
 * that is not finite or lies beyond a float32 output makes the point NONFINITE. The
 * derivatives do not: one that overflows (a point at 1e300, or at z = 1e-160) is written
 * as the infinity (or NaN) it is, beside the projection's status and pixel. */
static bool pixel_writable(const cp_jacobian_pass *p, const cp_point_jacobian *j)
{
    if (!isfinite(j->u) || !isfinite(j->v))
        return false;
    const cp_view *px = &p->out[CP_JAC_PIXELS];
    return !px->data || (cp_view_fits_as(j->u, px->type) && cp_view_fits_as(j->v, px->type));
}

static void write_opencv_rows(const cp_jacobian_pass *p, size_t i, const cp_point_jacobian *j)
{
    const size_t cols = p->opencv_columns;
    for (int r = 0; r < 2; r++) {
        double *row = p->opencv + (2 * i + (size_t)r) * cols;
        for (int c = 0; c < 3; c++) {
            row[c] = j->rotation[r][c];
            row[3 + c] = j->translation[r][c];
        }
        for (int c = 0; c < 4; c++) /* fx fy cx cy: no skew column */
            row[6 + c] = j->intrinsics[r][c];
        for (size_t c = 0; c + 10 < cols; c++)
            row[10 + c] = j->lens[r][c];
    }
}

static void jacobian_points(const void *pass, size_t k0, size_t k1, size_t *local)
{
    const cp_jacobian_pass *p = pass;
    unsigned char st[CP_JACOBIAN_BLOCK];
    double values[2 * CP_JACOBIAN_MAX_LENS];
    for (size_t b0 = k0; b0 < k1; b0 += CP_JACOBIAN_BLOCK) {
        const size_t m = k1 - b0 < CP_JACOBIAN_BLOCK ? k1 - b0 : CP_JACOBIAN_BLOCK;
        for (size_t j = 0; j < m; j++) {
            const size_t i = b0 + j;
            const cp_vec3 w = cp_v3(cp_view_get(&p->points, i, 0), cp_view_get(&p->points, i, 1),
                                    cp_view_get(&p->points, i, 2));
            cp_point_jacobian jac;
            cp_project_jacobian(&p->setup, w, &jac);
            const bool has_pixel =
                jac.status == CAMPROJ_POINT_OK || jac.status == CAMPROJ_POINT_OUTSIDE_IMAGE;
            if (has_pixel && !pixel_writable(p, &jac))
                cp_point_jacobian_invalidate(&jac, CAMPROJ_POINT_NONFINITE);
            for (int k = 0; k < CP_JAC_COUNT; k++) {
                if (!p->out[k].data)
                    continue;
                const unsigned n = values_of(&jac, k, p->setup.lens_count, values);
                for (unsigned c = 0; c < n; c++)
                    cp_view_set(&p->out[k], i, c, values[c]);
            }
            if (p->opencv)
                write_opencv_rows(p, i, &jac);
            if (p->status.data)
                cp_view_set_status(&p->status, i, jac.status);
            st[j] = (unsigned char)jac.status;
        }
        cp_count_statuses(st, m, CAMPROJ_POINT_OUTSIDE_IMAGE, local);
    }
}

void cp_host_jacobians(camproj_context *ctx, const cp_jacobian_pass *p, cp_counts counts)
{
    const size_t n = p->points.count;
    cp_host_run(cp_host_team(ctx, n, CP_HOST_PARALLEL_MIN), n, jacobian_points, p, counts);
}
