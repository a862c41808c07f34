#include "core/linalg.h"

#include <string.h>

#include "core/error.h"

camproj_status cp_invert(const double *a, double *inverse, int n)
{
    double w[4][8];
    double scale = 0.0;
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            w[i][j] = a[i * n + j];
            w[i][n + j] = (i == j) ? 1.0 : 0.0;
            scale = fmax(scale, fabs(w[i][j]));
        }
    }
    if (!(scale > 0.0))
        return cp_error(CAMPROJ_ERROR_SINGULAR, "matrix is zero");
    for (int col = 0; col < n; col++) {
        int pivot = col;
        for (int r = col + 1; r < n; r++)
            if (fabs(w[r][col]) > fabs(w[pivot][col]))
                pivot = r;
        if (!(fabs(w[pivot][col]) > CP_SINGULAR_TOLERANCE * scale))
            return cp_error(CAMPROJ_ERROR_SINGULAR,
                            "matrix is singular to working precision (pivot %g, largest "
                            "entry %g)",
                            fabs(w[pivot][col]), scale);
        if (pivot != col) {
            double tmp[8];
            memcpy(tmp, w[pivot], sizeof tmp);
            memcpy(w[pivot], w[col], sizeof tmp);
            memcpy(w[col], tmp, sizeof tmp);
        }
        double inv_p = 1.0 / w[col][col];
        for (int j = 0; j < 2 * n; j++)
            w[col][j] *= inv_p;
        for (int r = 0; r < n; r++) {
            if (r == col)
                continue;
            double f = w[r][col];
            if (f != 0.0)
                for (int j = 0; j < 2 * n; j++)
                    w[r][j] -= f * w[col][j];
        }
    }
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            inverse[i * n + j] = w[i][n + j];
    return CAMPROJ_OK;
}

camproj_status cp_check_rotation(camproj_mat3 r, const char *name)
{
    if (!cp_all_finite(&r.m[0][0], 9))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s has a non-finite entry", name);
    camproj_mat3 rtr = cp_mat3_mul(cp_mat3_t(r), r);
    double worst = 0.0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            worst = fmax(worst, fabs(rtr.m[i][j] - (i == j ? 1.0 : 0.0)));
    if (!(worst <= CP_ROTATION_TOLERANCE))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "%s is not orthonormal (max |R^T R - I| = %g > %g)", name, worst,
                        CP_ROTATION_TOLERANCE);
    if (!(cp_mat3_det(r) > 0.0))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "%s has determinant -1: a reflection, not a rotation", name);
    return CAMPROJ_OK;
}
