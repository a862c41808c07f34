/* Cartesian <-> homogeneous coordinates: equivalence classes and points at infinity. */
#include "test_util.h"

START_TEST(roundtrip_2d_3d)
{
    camproj_vec3 h;
    camproj_vec2 p = {3.5, -2.25}, back;
    CK_OK(camproj_to_homogeneous2(p, &h));
    ck_assert(h.x == 3.5 && h.y == -2.25 && h.z == 1.0);
    CK_OK(camproj_from_homogeneous2(h, &back));
    ck_assert(back.x == p.x && back.y == p.y);
    camproj_vec4 h4;
    camproj_vec3 q = {1, -2, 3}, q2;
    CK_OK(camproj_to_homogeneous3(q, &h4));
    ck_assert(h4.w == 1.0);
    CK_OK(camproj_from_homogeneous3(h4, &q2));
    ck_assert(q2.x == 1 && q2.y == -2 && q2.z == 3);
}
END_TEST

/* Every non-zero multiple (kx, ky, k) is the same point, negative k included. */
START_TEST(equivalence_class)
{
    const double ks[] = {1.0, -1.0, 2.5, -1e-3, 1e6, -7.0};
    for (size_t i = 0; i < sizeof ks / sizeof ks[0]; i++) {
        double k = ks[i];
        camproj_vec3 h = {k * 4.0, k * -6.0, k};
        camproj_vec2 p;
        CK_OK(camproj_from_homogeneous2(h, &p));
        ck_assert_double_eq_tol(p.x, 4.0, 1e-12);
        ck_assert_double_eq_tol(p.y, -6.0, 1e-12);
        camproj_vec3 n;
        CK_OK(camproj_normalize_homogeneous2(h, &n));
        ck_assert_double_eq_tol(n.x, 4.0, 1e-12);
        ck_assert_double_eq_tol(n.y, -6.0, 1e-12);
        ck_assert(n.z == 1.0);
        int same = 0;
        CK_OK(camproj_homogeneous2_equivalent(h, (camproj_vec3){4, -6, 1}, 1e-12, &same));
        ck_assert_int_eq(same, 1);
        camproj_vec4 h4 = {k * 1, k * 2, k * 3, k}, n4;
        CK_OK(camproj_normalize_homogeneous3(h4, &n4));
        ck_assert_double_eq_tol(n4.z, 3.0, 1e-12);
        CK_OK(camproj_homogeneous3_equivalent(h4, (camproj_vec4){1, 2, 3, 1}, 1e-12, &same));
        ck_assert_int_eq(same, 1);
    }
    int same = 1;
    CK_OK(camproj_homogeneous2_equivalent((camproj_vec3){1, 2, 1}, (camproj_vec3){1, 2.001, 1},
                                          1e-9, &same));
    ck_assert_int_eq(same, 0);
    CK_OK(camproj_homogeneous3_equivalent((camproj_vec4){1, 2, 3, 0}, (camproj_vec4){2, 4, 6, 0},
                                          1e-12, &same));
    ck_assert_int_eq(same, 1);
}
END_TEST

START_TEST(points_at_infinity)
{
    camproj_vec2 p = {7, 7};
    CK_STATUS(camproj_from_homogeneous2((camproj_vec3){3, 4, 0}, &p), CAMPROJ_ERROR_AT_INFINITY);
    ck_assert(p.x == 7 && p.y == 7); /* untouched */
    camproj_vec3 n;
    CK_STATUS(camproj_normalize_homogeneous2((camproj_vec3){3, 4, 0}, &n),
              CAMPROJ_ERROR_AT_INFINITY);
    ck_assert_double_eq_tol(n.x, 0.6, 1e-15);
    ck_assert_double_eq_tol(n.y, 0.8, 1e-15);
    ck_assert(n.z == 0.0);
    /* w so small that x / w overflows: also at infinity, never inf coordinates. */
    CK_STATUS(camproj_from_homogeneous2((camproj_vec3){1e300, 1, 1e-300}, &p),
              CAMPROJ_ERROR_AT_INFINITY);
    camproj_vec3 q = {1, 1, 1};
    CK_STATUS(camproj_from_homogeneous3((camproj_vec4){1, 2, 3, 0}, &q), CAMPROJ_ERROR_AT_INFINITY);
    ck_assert(q.x == 1);
    camproj_vec4 n4;
    CK_STATUS(camproj_normalize_homogeneous3((camproj_vec4){1e308, 1e308, 0, 0}, &n4),
              CAMPROJ_ERROR_AT_INFINITY);
    ck_assert_double_eq_tol(n4.x, sqrt(0.5), 1e-15);
    ck_assert(n4.w == 0.0 && isfinite(n4.y));
}
END_TEST

START_TEST(bad_input)
{
    camproj_vec3 h;
    camproj_vec2 p;
    camproj_vec4 h4;
    camproj_vec3 q;
    int same;
    CK_STATUS(camproj_to_homogeneous2((camproj_vec2){NAN, 0}, &h), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_to_homogeneous2((camproj_vec2){0, 0}, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_to_homogeneous3((camproj_vec3){0, INFINITY, 0}, &h4),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_to_homogeneous3((camproj_vec3){0, 0, 0}, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_from_homogeneous2((camproj_vec3){0, 0, 0}, &p),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_from_homogeneous2((camproj_vec3){1, NAN, 1}, &p),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_from_homogeneous2((camproj_vec3){1, 1, 1}, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_from_homogeneous3((camproj_vec4){0, 0, 0, 0}, &q),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_from_homogeneous3((camproj_vec4){0, 0, 0, 1}, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_normalize_homogeneous2((camproj_vec3){0, 0, 0}, &h),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_normalize_homogeneous2((camproj_vec3){1, 0, 1}, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_normalize_homogeneous3((camproj_vec4){INFINITY, 0, 0, 1}, &h4),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_normalize_homogeneous3((camproj_vec4){1, 0, 0, 1}, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(
        camproj_homogeneous2_equivalent((camproj_vec3){0, 0, 0}, (camproj_vec3){1, 0, 0}, 0, &same),
        CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_homogeneous2_equivalent((camproj_vec3){1, 0, 0}, (camproj_vec3){1, 0, 0}, -1,
                                              &same),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_homogeneous2_equivalent((camproj_vec3){1, 0, 0}, (camproj_vec3){1, 0, 0}, NAN,
                                              &same),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(
        camproj_homogeneous2_equivalent((camproj_vec3){1, 0, 0}, (camproj_vec3){1, 0, 0}, 0, NULL),
        CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_homogeneous3_equivalent((camproj_vec4){1, 0, 0, NAN},
                                              (camproj_vec4){1, 0, 0, 1}, 0, &same),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("homogeneous");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, roundtrip_2d_3d);
    tcase_add_test(tc, equivalence_class);
    tcase_add_test(tc, points_at_infinity);
    tcase_add_test(tc, bad_input);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
