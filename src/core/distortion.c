#include "camproj/distortion.h"

#include <math.h>
#include <string.h>

#include "core/error.h"
#include "core/lens.h"
#include "core/linalg.h"

#define CP_HALF_PI 1.57079632679489661923
#define CP_PI      3.14159265358979323846

#include "core/lens_models.h"

/* Coefficients each model takes (0 for none, Brown-Conrady's variable count and a model
 * camproj does not know). */
static unsigned model_count(camproj_distortion_model model)
{
    switch (model) {
#define CP_COUNT_CASE(id, name, count, kind, formats)                                                             \
    case CAMPROJ_DISTORTION_##id: return count;
        CP_LENS_MODELS(CP_COUNT_CASE)
#undef CP_COUNT_CASE
    }
    return 0;
}

static bool known_model(camproj_distortion_model model)
{
    switch (model) {
#define CP_KNOWN_CASE(id, name, count, kind, formats)                                                             \
    case CAMPROJ_DISTORTION_##id: return true;
        CP_LENS_MODELS(CP_KNOWN_CASE)
#undef CP_KNOWN_CASE
    }
    return false;
}

const char *camproj_distortion_model_name(camproj_distortion_model model)
{
    switch (model) {
#define CP_NAME_CASE(id, name, count, kind, formats)                                                              \
    case CAMPROJ_DISTORTION_##id: return name;
        CP_LENS_MODELS(CP_NAME_CASE)
#undef CP_NAME_CASE
    }
    return "unknown";
}

bool camproj_distortion_model_parse(const char *name, camproj_distortion_model *out)
{
    static const struct {
        const char *name;
        camproj_distortion_model model;
    } models[] = {
#define CP_PARSE_ROW(id, text, count, kind, formats) {text, CAMPROJ_DISTORTION_##id},
        CP_LENS_MODELS(CP_PARSE_ROW)
#undef CP_PARSE_ROW
    };
    if (!name || !out)
        return false;
    for (size_t i = 0; i < sizeof models / sizeof models[0]; i++)
        if (strcmp(models[i].name, name) == 0) {
            *out = models[i].model;
            return true;
        }
    return false;
}

unsigned camproj_distortion_model_count(camproj_distortion_model model)
{
    return model_count(model);
}

static bool valid_count(camproj_distortion_model model, unsigned count)
{
    if (model == CAMPROJ_DISTORTION_NONE)
        return count == 0;
    if (model == CAMPROJ_DISTORTION_BROWN_CONRADY)
        return count == 4 || count == 5 || count == 8 || count == 12 || count == 14;
    return count == model_count(model);
}

/* The parameter ranges of the ray lenses, where their formulas hold (distortion.h). */
static camproj_status check_ranges(const camproj_distortion *d, const char *name)
{
    const double *k = d->coeffs;
    const char *what = NULL;
    unsigned i = 0;
    switch (d->model) {
    case CAMPROJ_DISTORTION_UNIFIED:
        if (!(k[0] >= 0.0 && k[0] <= 1.0))
            what = "alpha must lie in [0, 1]";
        break;
    case CAMPROJ_DISTORTION_EXTENDED_UNIFIED:
        if (!(k[0] >= 0.0 && k[0] <= 1.0))
            what = "alpha must lie in [0, 1]";
        else if (!(k[1] > 0.0))
            what = "beta must be > 0", i = 1;
        break;
    case CAMPROJ_DISTORTION_DOUBLE_SPHERE:
        if (!(k[0] > -1.0 && k[0] < 1.0))
            what = "xi must lie in (-1, 1)";
        else if (!(k[1] >= 0.0 && k[1] <= 1.0))
            what = "alpha must lie in [0, 1]", i = 1;
        break;
    case CAMPROJ_DISTORTION_FOV:
        if (!(k[0] > 0.0 && k[0] < CP_PI))
            what = "w must lie in (0, pi) radians";
        break;
    case CAMPROJ_DISTORTION_MEI:
        if (!(k[0] >= 0.0))
            what = "xi must be >= 0";
        break;
    default: break;
    }
    if (what)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s.coeffs[%u] = %g: %s", name, i, k[i],
                        what);
    return CAMPROJ_OK;
}

camproj_status cp_check_distortion(const camproj_distortion *d, const char *name)
{
    if (!known_model(d->model))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s.model %d is not a distortion model",
                        name, (int)d->model);
    if (!valid_count(d->model, d->count))
        return d->model == CAMPROJ_DISTORTION_BROWN_CONRADY
                   ? cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                              "%s.count %u is wrong for brown_conrady, which takes 4, 5, 8, 12 "
                              "or 14 coefficients",
                              name, d->count)
                   : cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                              "%s.count %u is wrong for %s, which takes %u coefficients", name,
                              d->count, camproj_distortion_model_name(d->model),
                              model_count(d->model));
    for (unsigned i = 0; i < d->count; i++)
        if (!isfinite(d->coeffs[i]))
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s.coeffs[%u] is not finite", name, i);
    if (d->model == CAMPROJ_DISTORTION_BROWN_CONRADY && d->count == 14)
        for (unsigned i = 12; i < 14; i++)
            if (!(fabs(d->coeffs[i]) < CP_HALF_PI))
                return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                                "%s.coeffs[%u] (tau) = %g rad tilts the sensor by 90 degrees "
                                "or more",
                                name, i, d->coeffs[i]);
    return check_ranges(d, name);
}

camproj_distortion camproj_distortion_none(void)
{
    camproj_distortion d;
    memset(&d, 0, sizeof d);
    d.model = CAMPROJ_DISTORTION_NONE;
    return d;
}

camproj_status camproj_distortion_init(camproj_distortion_model model, const double *coeffs,
                                       unsigned count, camproj_distortion *out)
{
    CP_CHECK_NOT_NULL(out, "out");
    if (count > 0 && coeffs == NULL)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "coeffs is NULL but count is %u", count);
    camproj_distortion d;
    memset(&d, 0, sizeof d);
    d.model = model;
    d.count = count;
    if (count <= CAMPROJ_MAX_DISTORTION_COEFFS && count > 0)
        memcpy(d.coeffs, coeffs, sizeof(double) * count);
    CP_TRY(cp_check_distortion(&d, "distortion"));
    *out = d;
    return CAMPROJ_OK;
}

camproj_status camproj_distortion_valid_domain(const camproj_distortion *d, double *valid_radius,
                                               double *valid_distorted_radius)
{
    CP_CHECK_NOT_NULL(d, "distortion");
    CP_TRY(cp_check_distortion(d, "distortion"));
    cp_lens_domain dom = cp_distortion_domain(d);
    if (valid_radius)
        *valid_radius = dom.radius;
    if (valid_distorted_radius)
        *valid_distorted_radius = dom.distorted_radius;
    return CAMPROJ_OK;
}

camproj_status camproj_distortion_valid_angle(const camproj_distortion *d, double *max_angle)
{
    CP_CHECK_NOT_NULL(d, "distortion");
    CP_CHECK_NOT_NULL(max_angle, "max_angle");
    CP_TRY(cp_check_distortion(d, "distortion"));
    *max_angle = cp_distortion_domain(d).theta;
    return CAMPROJ_OK;
}

camproj_solver_options camproj_solver_options_default(void)
{
    camproj_solver_options c = {50, 1e-10};
    return c;
}

/* OpenCV's computeTiltProjectionMatrix: rotate the sensor by tau_x about x and tau_y about
 * y (R = Ry Rx), then project back onto it along the optical axis (P(R) R). With
 * `derivatives`, also d/dtau_x and d/dtau_y of that matrix (P is linear in R's entries). */
static camproj_mat3 tilt_projection(camproj_mat3 r, double corner)
{
    camproj_mat3 p = {{{r.m[2][2], 0, -r.m[0][2]}, {0, r.m[2][2], -r.m[1][2]}, {0, 0, corner}}};
    return p;
}

static void tilt_matrix_with(double tau_x, double tau_y, double *tilt, double *d_tau_x,
                             double *d_tau_y)
{
    double cx = cos(tau_x), sx = sin(tau_x), cy = cos(tau_y), sy = sin(tau_y);
    camproj_mat3 rot_x = {{{1, 0, 0}, {0, cx, sx}, {0, -sx, cx}}};
    camproj_mat3 rot_y = {{{cy, 0, -sy}, {0, 1, 0}, {sy, 0, cy}}};
    camproj_mat3 rxy = cp_mat3_mul(rot_y, rot_x);
    camproj_mat3 proj_z = tilt_projection(rxy, 1.0);
    camproj_mat3 t = cp_mat3_mul(proj_z, rxy);
    memcpy(tilt, &t.m[0][0], sizeof(double) * 9);
    if (!d_tau_x)
        return;
    camproj_mat3 drot_x = {{{0, 0, 0}, {0, -sx, cx}, {0, -cx, -sx}}};
    camproj_mat3 drot_y = {{{-sy, 0, -cy}, {0, 0, 0}, {cy, 0, -sy}}};
    const camproj_mat3 drxy[2] = {cp_mat3_mul(rot_y, drot_x), cp_mat3_mul(drot_y, rot_x)};
    double *out[2] = {d_tau_x, d_tau_y};
    for (int i = 0; i < 2; i++) {
        camproj_mat3 a = cp_mat3_mul(tilt_projection(drxy[i], 0.0), rxy);
        camproj_mat3 b = cp_mat3_mul(proj_z, drxy[i]);
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                out[i][3 * r + c] = a.m[r][c] + b.m[r][c];
    }
}

static void tilt_matrix(double tau_x, double tau_y, double *tilt)
{
    tilt_matrix_with(tau_x, tau_y, tilt, NULL, NULL);
}

void cp_tilt_matrix_derivatives(double tau_x, double tau_y, double tilt[9], double d_tau_x[9],
                                double d_tau_y[9])
{
    tilt_matrix_with(tau_x, tau_y, tilt, d_tau_x, d_tau_y);
}

/* The prepared k[] of a lens: OpenCV's order for Brown-Conrady and Kannala-Brandt, the
 * layouts camproj_model.h lists ("ray lenses") for the others. */
void cp_lens_coefficients(const camproj_distortion *d, cp_camera *c)
{
    const double *k = d->coeffs;
    memset(c->k, 0, sizeof c->k);
    c->xi = 0.0;
    switch (d->model) {
    case CAMPROJ_DISTORTION_UNIFIED:
        c->k[0] = k[0];
        c->k[1] = 1.0;
        break;
    case CAMPROJ_DISTORTION_FOV:
        c->k[0] = k[0];
        c->k[1] = 2.0 * tan(0.5 * k[0]);
        break;
    case CAMPROJ_DISTORTION_MEI:
        c->xi = k[0];
        memcpy(c->k, k + 1, 4 * sizeof(double));
        break;
    case CAMPROJ_DISTORTION_FISHEYE624: {
        /* k0..k5, p0, p1, s0..s3; Aria's p0 multiplies r^2 + 2 x^2, OpenCV's p2 does. */
        const int radial[6] = {0, 1, 4, 5, 6, 7};
        for (int i = 0; i < 6; i++)
            c->k[radial[i]] = k[i];
        c->k[3] = k[6];
        c->k[2] = k[7];
        memcpy(c->k + 8, k + 8, 4 * sizeof(double));
        break;
    }
    case CAMPROJ_DISTORTION_THIN_PRISM_FISHEYE:
        /* COLMAP's k1, k2, p1, p2, k3, k4, sx1, sy1. */
        c->k[0] = k[0];
        c->k[1] = k[1];
        c->k[2] = k[2];
        c->k[3] = k[3];
        c->k[4] = k[4];
        c->k[5] = k[5];
        c->k[8] = k[6];
        c->k[10] = k[7];
        break;
    default: {
        unsigned n = d->count < 12 ? d->count : 12;
        memcpy(c->k, k, sizeof(double) * n);
        break;
    }
    }
}

void cp_prepare_lens(const camproj_distortion *d, cp_camera *c)
{
    c->lens = (cp_uint)d->model;
    cp_lens_coefficients(d, c);
    static const double eye[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(c->tilt, eye, sizeof eye);
    memcpy(c->tilt_inv, eye, sizeof eye);
    c->flags &= ~(CP_FLAG_TILT | CP_FLAG_RATIONAL);
    if (d->model == CAMPROJ_DISTORTION_BROWN_CONRADY &&
        (c->k[5] != 0.0 || c->k[6] != 0.0 || c->k[7] != 0.0))
        c->flags |= CP_FLAG_RATIONAL;
    if (d->model == CAMPROJ_DISTORTION_BROWN_CONRADY && d->count == 14 &&
        (d->coeffs[12] != 0.0 || d->coeffs[13] != 0.0)) {
        tilt_matrix(d->coeffs[12], d->coeffs[13], c->tilt);
        /* |tau| < pi/2 was checked, so the homography is regular. */
        cp_invert(c->tilt, c->tilt_inv, 3);
        c->flags |= CP_FLAG_TILT;
    }
    cp_lens_domain dom = cp_distortion_domain(d);
    c->domain_r2 = isinf(dom.plane_radius) ? INFINITY : dom.plane_radius * dom.plane_radius;
    c->domain_rd = dom.distorted_radius;
    c->domain_theta = dom.theta;
    c->domain_cos = cos(dom.theta);
}

/* A camera that is only a lens: identity pose and intrinsics. */
static cp_camera lens_only_camera(const camproj_distortion *d)
{
    cp_camera c;
    memset(&c, 0, sizeof c);
    c.model = CP_MODEL_PERSPECTIVE;
    c.plane_sign = 1.0;
    c.rot[0] = c.rot[4] = c.rot[8] = 1.0;
    c.fx = c.fy = 1.0;
    c.z_ref = 1.0;
    cp_prepare_lens(d, &c);
    return c;
}

camproj_status camproj_distort_normalized(const camproj_distortion *d, camproj_vec2 p,
                                          camproj_vec2 *out, camproj_point_status *status)
{
    CP_CHECK_NOT_NULL(d, "distortion");
    CP_CHECK_NOT_NULL(out, "out");
    CP_CHECK_NOT_NULL(status, "status");
    CP_TRY(cp_check_distortion(d, "distortion"));
    cp_camera c = lens_only_camera(d);
    cp_lens_out r;
    if (!(isfinite(p.x) && isfinite(p.y))) {
        r.p = cp_nan2();
        r.status = CP_STATUS_NONFINITE;
    } else {
        r = cp_distort(c, cp_v2(p.x, p.y));
    }
    out->x = r.p.x;
    out->y = r.p.y;
    *status = (camproj_point_status)r.status;
    return CAMPROJ_OK;
}

camproj_status cp_check_criteria(const camproj_solver_options *criteria,
                                 camproj_solver_options *out)
{
    const camproj_solver_options defaults = camproj_solver_options_default();
    camproj_solver_options c = criteria ? *criteria : defaults;
    /* A zero field is the default (the rule of every options struct). */
    if (c.max_iterations == 0)
        c.max_iterations = defaults.max_iterations;
    if (c.tolerance == 0.0)
        c.tolerance = defaults.tolerance;
    if (c.max_iterations > 1000)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "criteria.max_iterations %u is outside 1..1000", c.max_iterations);
    if (!(c.tolerance > 0.0) || !isfinite(c.tolerance))
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "criteria.tolerance %g must be finite and > 0", c.tolerance);
    *out = c;
    return CAMPROJ_OK;
}

camproj_status camproj_undistort_normalized(const camproj_distortion *d, camproj_vec2 p,
                                            const camproj_solver_options *criteria,
                                            camproj_vec2 *out, camproj_point_status *status,
                                            unsigned *iterations)
{
    CP_CHECK_NOT_NULL(d, "distortion");
    CP_CHECK_NOT_NULL(out, "out");
    CP_CHECK_NOT_NULL(status, "status");
    CP_TRY(cp_check_distortion(d, "distortion"));
    camproj_solver_options crit = {0, 0.0};
    CP_TRY(cp_check_criteria(criteria, &crit));
    cp_camera c = lens_only_camera(d);
    cp_solve_out r = cp_undistort(c, cp_v2(p.x, p.y), cp_metric_make(1.0, 0.0, 1.0),
                                  crit.max_iterations, crit.tolerance);
    out->x = r.p.x;
    out->y = r.p.y;
    *status = (camproj_point_status)r.status;
    if (iterations)
        *iterations = r.iterations;
    return CAMPROJ_OK;
}
