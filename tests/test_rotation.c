/* Rotations: cv::Rodrigues both ways, accuracy near 0 and pi, quaternions. */
#include "opencv_shim.h"
#include "test_util.h"
#include "tolerances.h"

static double mat3_diff(const camproj_mat3 *a, const double *b)
{
    double d = 0;
    for (int i = 0; i < 9; i++)
        d = fmax(d, fabs((&a->m[0][0])[i] - b[i]));
    return d;
}

START_TEST(rodrigues_vs_opencv)
{
    test_rng rng = {21};
    err_stats to_m = err_begin("rvec -> R vs cv::Rodrigues"),
              to_v = err_begin("R -> rvec vs cv::Rodrigues");
    for (int i = 0; i < 2000; i++) {
        camproj_vec3 rv = rng_rvec(&rng, M_PI - 1e-3);
        camproj_mat3 r;
        CK_OK(camproj_rotation_from_rvec(rv, &r));
        double rvec[3] = {rv.x, rv.y, rv.z}, rcv[9], vcv[3];
        shim_rodrigues_to_matrix(rvec, rcv);
        err_add(&to_m, mat3_diff(&r, rcv));
        camproj_vec3 back;
        CK_OK(camproj_rotation_to_rvec(r, &back));
        shim_rodrigues_to_vector(rcv, vcv);
        err_add(&to_v,
                fmax(fabs(back.x - vcv[0]), fmax(fabs(back.y - vcv[1]), fabs(back.z - vcv[2]))));
    }
    ERR_CHECK(to_m, TOL_ROTATION);
    ERR_CHECK(to_v, TOL_ROTATION);
}
END_TEST

/* Round trips keep full relative precision of the angle at both ends of [0, pi]. */
START_TEST(accurate_near_zero_and_pi)
{
    test_rng rng = {22};
    err_stats e = err_begin("rvec -> R -> rvec, angles near 0 and near pi, relative");
    const double angles[] = {1e-300, 1e-100,      1e-12,       1e-8,
                             1e-4,   M_PI - 1e-4, M_PI - 1e-7, M_PI - 1e-9};
    for (size_t a = 0; a < sizeof angles / sizeof angles[0]; a++) {
        for (int i = 0; i < 200; i++) {
            camproj_vec3 u = rng_rvec(&rng, 1.0);
            double n = sqrt(u.x * u.x + u.y * u.y + u.z * u.z);
            camproj_vec3 rv = {u.x / n * angles[a], u.y / n * angles[a], u.z / n * angles[a]};
            camproj_mat3 r;
            camproj_vec3 back;
            CK_OK(camproj_rotation_from_rvec(rv, &r));
            CK_OK(camproj_rotation_to_rvec(r, &back));
            double d = sqrt((back.x - rv.x) * (back.x - rv.x) + (back.y - rv.y) * (back.y - rv.y) +
                            (back.z - rv.z) * (back.z - rv.z));
            err_add(&e, d / angles[a]);
        }
    }
    ERR_CHECK(e, TOL_ROTATION_RELATIVE);
    /* Exactly pi: either sign is right; camproj picks the first non-zero component > 0. */
    camproj_mat3 r;
    camproj_vec3 back;
    CK_OK(camproj_rotation_from_axis_angle((camproj_vec3){0, -1, 0}, M_PI, &r));
    CK_OK(camproj_rotation_to_rvec(r, &back));
    ck_assert_double_eq_tol(fabs(back.y), M_PI, 1e-12);
    camproj_mat3 again;
    CK_OK(camproj_rotation_from_rvec(back, &again));
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            ck_assert_double_eq_tol(again.m[i][j], r.m[i][j], 1e-12);
    camproj_vec3 axis;
    double angle;
    CK_OK(camproj_rotation_to_axis_angle(camproj_mat3_identity(), &axis, &angle));
    ck_assert(angle == 0.0 && axis.z == 1.0);
}
END_TEST

START_TEST(axis_angle_and_elementary)
{
    camproj_mat3 r, rz;
    CK_OK(camproj_rotation_z(0.7, &rz));
    CK_OK(camproj_rotation_from_axis_angle((camproj_vec3){0, 0, 5}, 0.7, &r));
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            ck_assert_double_eq_tol(r.m[i][j], rz.m[i][j], 1e-15);
    camproj_vec3 axis;
    double angle;
    CK_OK(camproj_rotation_to_axis_angle(r, &axis, &angle));
    ck_assert_double_eq_tol(angle, 0.7, 1e-15);
    ck_assert_double_eq_tol(axis.z, 1.0, 1e-15);
    camproj_mat3 rx, ry;
    CK_OK(camproj_rotation_x(-1.2, &rx));
    CK_OK(camproj_rotation_to_axis_angle(rx, &axis, &angle));
    ck_assert_double_eq_tol(angle, 1.2, 1e-14);
    ck_assert_double_eq_tol(axis.x, -1.0, 1e-14);
    CK_OK(camproj_rotation_y(2.0, &ry));
    CK_OK(camproj_rotation_validate(ry));
}
END_TEST

START_TEST(quaternions)
{
    /* A quarter turn about z: q = (cos 45, 0, 0, sin 45). */
    camproj_quat q = {cos(M_PI / 4), 0, 0, sin(M_PI / 4)}, back;
    camproj_mat3 r, rz;
    CK_OK(camproj_rotation_from_quaternion(q, &r));
    CK_OK(camproj_rotation_z(M_PI / 2, &rz));
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            ck_assert_double_eq_tol(r.m[i][j], rz.m[i][j], 1e-15);
    test_rng rng = {23};
    err_stats e = err_begin("R -> quaternion -> R");
    for (int i = 0; i < 2000; i++) {
        camproj_mat3 m, m2;
        CK_OK(camproj_rotation_from_rvec(rng_rvec(&rng, M_PI), &m));
        CK_OK(camproj_rotation_to_quaternion(m, &back));
        ck_assert(back.w >= 0);
        ck_assert_double_eq_tol(
            back.w * back.w + back.x * back.x + back.y * back.y + back.z * back.z, 1, 1e-14);
        /* q, -q and any positive multiple are the same rotation. */
        camproj_quat neg = {-3 * back.w, -3 * back.x, -3 * back.y, -3 * back.z};
        CK_OK(camproj_rotation_from_quaternion(neg, &m2));
        double d = 0;
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                d = fmax(d, fabs(m.m[a][b] - m2.m[a][b]));
        err_add(&e, d);
    }
    ERR_CHECK(e, TOL_ROTATION);
}
END_TEST

/* Subnormal rotation vectors and axes: the rotation of a subnormal angle is the identity
 * to double precision, and a subnormal axis is still an axis (1 / |v|
 * overflowed and gave an all-NaN matrix with status OK). */
START_TEST(subnormal_vectors)
{
    const double tiny[] = {1e-310, -3e-320, 5e-324, 2.2250738585072014e-308};
    for (size_t t = 0; t < sizeof tiny / sizeof tiny[0]; t++) {
        camproj_vec3 rvecs[3] = {
            {tiny[t], 0, 0}, {0, tiny[t], tiny[t]}, {tiny[t], -tiny[t], tiny[t]}};
        for (int k = 0; k < 3; k++) {
            camproj_mat3 r;
            CK_OK(camproj_rotation_from_rvec(rvecs[k], &r));
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++)
                    ck_assert_msg(fabs(r.m[i][j] - (i == j ? 1.0 : 0.0)) <= 1e-300,
                                  "rvec %g: R[%d][%d] = %g", tiny[t], i, j, r.m[i][j]);
            camproj_extrinsics e;
            CK_OK(camproj_extrinsics_from_rvec_tvec(rvecs[k], (camproj_vec3){1, 2, 3}, &e));
            ck_assert(isfinite(e.R.m[0][0]) && fabs(e.R.m[2][2] - 1.0) <= 1e-300);
        }
        /* A subnormal axis: the same rotation as the unit axis. */
        camproj_mat3 by_tiny, by_unit;
        CK_OK(camproj_rotation_from_axis_angle((camproj_vec3){fabs(tiny[t]), 0, 0}, 0.7, &by_tiny));
        CK_OK(camproj_rotation_x(0.7, &by_unit));
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                ck_assert_double_eq_tol(by_tiny.m[i][j], by_unit.m[i][j], 1e-15);
    }
}
END_TEST

START_TEST(bad_input)
{
    camproj_mat3 r = camproj_mat3_identity(), out;
    camproj_vec3 v, axis;
    camproj_quat q;
    double angle;
    const camproj_status E = CAMPROJ_ERROR_INVALID_ARGUMENT;
    CK_STATUS(camproj_rotation_x(NAN, &out), E);
    CK_STATUS(camproj_rotation_y(0, NULL), E);
    CK_STATUS(camproj_rotation_z(INFINITY, &out), E);
    CK_STATUS(camproj_rotation_from_axis_angle((camproj_vec3){0, 0, 0}, 1, &out), E);
    CK_STATUS(camproj_rotation_from_axis_angle((camproj_vec3){NAN, 0, 1}, 1, &out), E);
    CK_STATUS(camproj_rotation_from_axis_angle((camproj_vec3){0, 0, 1}, 1, NULL), E);
    CK_STATUS(camproj_rotation_from_rvec((camproj_vec3){0, INFINITY, 0}, &out), E);
    CK_STATUS(camproj_rotation_from_rvec((camproj_vec3){0, 0, 0}, NULL), E);
    CK_STATUS(camproj_rotation_from_quaternion((camproj_quat){0, 0, 0, 0}, &out), E);
    CK_STATUS(camproj_rotation_from_quaternion((camproj_quat){NAN, 0, 0, 0}, &out), E);
    CK_STATUS(camproj_rotation_from_quaternion((camproj_quat){1, 0, 0, 0}, NULL), E);
    camproj_mat3 reflection = {{{1, 0, 0}, {0, 1, 0}, {0, 0, -1}}};
    camproj_mat3 sheared = {{{1, 0.1, 0}, {0, 1, 0}, {0, 0, 1}}};
    camproj_mat3 nan_m = r;
    nan_m.m[2][1] = NAN;
    const camproj_mat3 *bad[] = {&reflection, &sheared, &nan_m};
    for (int i = 0; i < 3; i++) {
        CK_STATUS(camproj_rotation_validate(*bad[i]), E);
        CK_STATUS(camproj_rotation_to_rvec(*bad[i], &v), E);
        CK_STATUS(camproj_rotation_to_quaternion(*bad[i], &q), E);
        CK_STATUS(camproj_rotation_to_axis_angle(*bad[i], &axis, &angle), E);
    }
    CK_STATUS(camproj_rotation_to_rvec(r, NULL), E);
    CK_STATUS(camproj_rotation_to_quaternion(r, NULL), E);
    CK_STATUS(camproj_rotation_to_axis_angle(r, NULL, &angle), E);
    CK_STATUS(camproj_rotation_to_axis_angle(r, &axis, NULL), E);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("rotation");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, rodrigues_vs_opencv);
    tcase_add_test(tc, accurate_near_zero_and_pi);
    tcase_add_test(tc, axis_angle_and_elementary);
    tcase_add_test(tc, quaternions);
    tcase_add_test(tc, subnormal_vectors);
    tcase_add_test(tc, bad_input);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
