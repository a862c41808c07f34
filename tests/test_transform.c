/* 4x4 / 3x3 transforms: constructors, composition, general and structured inverses. */
#include "test_util.h"
#include "tolerances.h"

static void apply(camproj_mat4 m, camproj_vec3 p, camproj_vec3 *out)
{
    CK_OK(camproj_mat4_transform_point(m, p, out));
}

static void assert_vec3(camproj_vec3 a, double x, double y, double z, double tol)
{
    ck_assert_msg(fabs(a.x - x) <= tol && fabs(a.y - y) <= tol && fabs(a.z - z) <= tol,
                  "(%g %g %g) != (%g %g %g)", a.x, a.y, a.z, x, y, z);
}

static double mat4_max_diff(camproj_mat4 a, camproj_mat4 b)
{
    double d = 0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            d = fmax(d, fabs(a.m[i][j] - b.m[i][j]));
    return d;
}

static camproj_mat4 random_rigid(test_rng *rng)
{
    camproj_mat3 r;
    CK_OK(camproj_rotation_from_rvec(rng_rvec(rng, 3.1), &r));
    camproj_vec3 t = {rng_uniform(rng, -50, 50), rng_uniform(rng, -50, 50),
                      rng_uniform(rng, -50, 50)};
    camproj_mat4 m;
    CK_OK(camproj_mat4_from_linear(r, t, &m));
    return m;
}

START_TEST(constructors_act_as_documented)
{
    camproj_mat4 m;
    camproj_vec3 p = {1, 2, 3}, q;
    CK_OK(camproj_mat4_translation((camproj_vec3){10, 20, 30}, &m));
    apply(m, p, &q);
    assert_vec3(q, 11, 22, 33, 0);
    CK_OK(camproj_mat4_scaling((camproj_vec3){2, -1, 0.5}, &m));
    apply(m, p, &q);
    assert_vec3(q, 2, -2, 1.5, 0);
    /* Right-hand rule: a quarter turn about z takes x to y, about x takes y to z, about y
     * takes z to x. */
    CK_OK(camproj_mat4_rotation_z(M_PI / 2, &m));
    apply(m, (camproj_vec3){1, 0, 0}, &q);
    assert_vec3(q, 0, 1, 0, 1e-15);
    CK_OK(camproj_mat4_rotation_x(M_PI / 2, &m));
    apply(m, (camproj_vec3){0, 1, 0}, &q);
    assert_vec3(q, 0, 0, 1, 1e-15);
    CK_OK(camproj_mat4_rotation_y(M_PI / 2, &m));
    apply(m, (camproj_vec3){0, 0, 1}, &q);
    assert_vec3(q, 1, 0, 0, 1e-15);
    camproj_shear3 sh = {0.5, 0.25, 0, 0, 0, -1};
    CK_OK(camproj_mat4_shear(sh, &m));
    apply(m, p, &q);
    assert_vec3(q, 1 + 0.5 * 2 + 0.25 * 3, 2, 3 - 2, 1e-15);
    camproj_mat3 m3;
    camproj_vec2 r2;
    CK_OK(camproj_mat3_shear(2, 0, &m3));
    CK_OK(camproj_mat3_transform_point(m3, (camproj_vec2){1, 1}, &r2));
    ck_assert(r2.x == 3 && r2.y == 1);
    CK_OK(camproj_mat3_rotation(M_PI / 2, &m3));
    CK_OK(camproj_mat3_transform_point(m3, (camproj_vec2){1, 0}, &r2));
    ck_assert_double_eq_tol(r2.x, 0, 1e-15);
    ck_assert_double_eq_tol(r2.y, 1, 1e-15);
    CK_OK(camproj_mat3_translation((camproj_vec2){-1, 5}, &m3));
    CK_OK(camproj_mat3_transform_point(m3, (camproj_vec2){1, 0}, &r2));
    ck_assert(r2.x == 0 && r2.y == 5);
    CK_OK(camproj_mat3_scaling((camproj_vec2){3, 4}, &m3));
    CK_OK(camproj_mat3_transform_point(m3, (camproj_vec2){1, 1}, &r2));
    ck_assert(r2.x == 3 && r2.y == 4);
}
END_TEST

/* The axis-angle rotation about a coordinate axis equals the elementary rotation, and
 * Rodrigues' formula agrees with R = I + sin K + (1 - cos) K^2 written out. */
START_TEST(rotation_about_axis)
{
    test_rng rng = {11};
    for (int i = 0; i < 100; i++) {
        double a = rng_uniform(&rng, -4, 4);
        camproj_mat4 r1, r2;
        CK_OK(camproj_mat4_rotation_axis((camproj_vec3){0, 0, 2.0}, a, &r1));
        CK_OK(camproj_mat4_rotation_z(a, &r2));
        ck_assert(mat4_max_diff(r1, r2) <= TOL_ROTATION);
        CK_OK(camproj_mat4_rotation_axis((camproj_vec3){-3.0, 0, 0}, a, &r1));
        CK_OK(camproj_mat4_rotation_x(-a, &r2));
        ck_assert(mat4_max_diff(r1, r2) <= TOL_ROTATION);
        camproj_vec3 u = rng_rvec(&rng, 1.0);
        double n = sqrt(u.x * u.x + u.y * u.y + u.z * u.z);
        u.x /= n, u.y /= n, u.z /= n;
        CK_OK(camproj_mat4_rotation_axis(u, a, &r1));
        double K[3][3] = {{0, -u.z, u.y}, {u.z, 0, -u.x}, {-u.y, u.x, 0}};
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) {
                double k2 = 0;
                for (int j = 0; j < 3; j++)
                    k2 += K[r][j] * K[j][c];
                double expect = (r == c) + sin(a) * K[r][c] + (1 - cos(a)) * k2;
                ck_assert_double_eq_tol(r1.m[r][c], expect, TOL_ROTATION);
            }
        /* The axis itself is fixed. */
        camproj_vec3 q;
        apply(r1, u, &q);
        assert_vec3(q, u.x, u.y, u.z, TOL_ROTATION);
    }
}
END_TEST

START_TEST(composition_order)
{
    camproj_mat4 t, r, tr;
    CK_OK(camproj_mat4_translation((camproj_vec3){1, 0, 0}, &t));
    CK_OK(camproj_mat4_rotation_z(M_PI / 2, &r));
    CK_OK(camproj_mat4_multiply(t, r, &tr)); /* rotate, then translate */
    camproj_vec3 q;
    apply(tr, (camproj_vec3){1, 0, 0}, &q);
    assert_vec3(q, 1, 1, 0, 1e-15);
    camproj_mat3 a, b, ab;
    CK_OK(camproj_mat3_translation((camproj_vec2){0, 2}, &a));
    CK_OK(camproj_mat3_scaling((camproj_vec2){3, 3}, &b));
    CK_OK(camproj_mat3_multiply(a, b, &ab));
    camproj_vec2 p;
    CK_OK(camproj_mat3_transform_point(ab, (camproj_vec2){1, 1}, &p));
    ck_assert(p.x == 3 && p.y == 5);
}
END_TEST

/* M M^-1 = I, and every structured inverse equals the general inverse. */
START_TEST(inverses)
{
    test_rng rng = {12};
    for (int i = 0; i < 200; i++) {
        camproj_mat4 m = random_rigid(&rng), inv, fast, prod;
        CK_OK(camproj_mat4_inverse(m, &inv));
        CK_OK(camproj_mat4_multiply(m, inv, &prod));
        ck_assert(mat4_max_diff(prod, camproj_mat4_identity()) <= TOL_MATRIX_RELATIVE * 50);
        CK_OK(camproj_mat4_inverse_rigid(m, &fast));
        ck_assert(mat4_max_diff(fast, inv) <= TOL_MATRIX_RELATIVE * 50);

        camproj_vec3 t = {rng_uniform(&rng, -9, 9), rng_uniform(&rng, -9, 9),
                          rng_uniform(&rng, -9, 9)};
        CK_OK(camproj_mat4_translation(t, &m));
        CK_OK(camproj_mat4_inverse(m, &inv));
        CK_OK(camproj_mat4_inverse_translation(m, &fast));
        ck_assert(mat4_max_diff(fast, inv) <= TOL_MATRIX_RELATIVE * 10);

        camproj_vec3 s = {rng_uniform(&rng, 0.1, 9), rng_uniform(&rng, -9, -0.1),
                          rng_uniform(&rng, 0.1, 9)};
        CK_OK(camproj_mat4_scaling(s, &m));
        CK_OK(camproj_mat4_inverse(m, &inv));
        CK_OK(camproj_mat4_inverse_scaling(m, &fast));
        ck_assert(mat4_max_diff(fast, inv) <= TOL_MATRIX_RELATIVE * 10);

        CK_OK(camproj_mat4_rotation_axis(rng_rvec(&rng, 1), rng_uniform(&rng, -3, 3), &m));
        CK_OK(camproj_mat4_inverse(m, &inv));
        CK_OK(camproj_mat4_inverse_rotation(m, &fast));
        ck_assert(mat4_max_diff(fast, inv) <= TOL_MATRIX_RELATIVE * 10);

        camproj_mat3 g = {
            {{rng_uniform(&rng, -5, 5), rng_uniform(&rng, -5, 5), rng_uniform(&rng, -5, 5)},
             {rng_uniform(&rng, -5, 5), rng_uniform(&rng, -5, 5), rng_uniform(&rng, -5, 5)},
             {0, 0, 1}}};
        camproj_mat3 gi, gp;
        if (fabs(camproj_mat3_determinant(g)) < 1e-3)
            continue;
        CK_OK(camproj_mat3_inverse(g, &gi));
        CK_OK(camproj_mat3_multiply(gi, g, &gp));
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                ck_assert_double_eq_tol(gp.m[r][c], r == c, 1e-9);
    }
}
END_TEST

START_TEST(singular_and_wrong_structure)
{
    camproj_mat4 m, out = camproj_mat4_identity();
    CK_OK(camproj_mat4_scaling((camproj_vec3){1, 0, 2}, &m));
    CK_STATUS(camproj_mat4_inverse(m, &out), CAMPROJ_ERROR_SINGULAR);
    CK_STATUS(camproj_mat4_inverse_scaling(m, &out), CAMPROJ_ERROR_SINGULAR);
    camproj_mat4 rank2 = {{{1, 2, 3, 0}, {2, 4, 6, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}};
    CK_STATUS(camproj_mat4_inverse(rank2, &out), CAMPROJ_ERROR_SINGULAR);
    camproj_mat3 zero3 = {{{0}}}, out3;
    CK_STATUS(camproj_mat3_inverse(zero3, &out3), CAMPROJ_ERROR_SINGULAR);
    ck_assert(mat4_max_diff(out, camproj_mat4_identity()) == 0); /* untouched */

    camproj_mat4 shear;
    CK_OK(camproj_mat4_shear((camproj_shear3){0.3, 0, 0, 0, 0, 0}, &shear));
    CK_STATUS(camproj_mat4_inverse_translation(shear, &out), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_mat4_inverse_scaling(shear, &out), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_mat4_inverse_rotation(shear, &out), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_mat4_inverse_rigid(shear, &out), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_mat4 moved;
    CK_OK(camproj_mat4_translation((camproj_vec3){1, 2, 3}, &moved));
    CK_STATUS(camproj_mat4_inverse_rotation(moved, &out), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_mat4_inverse_scaling(moved, &out), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_mat4 projective = camproj_mat4_identity();
    projective.m[3][2] = 1;
    CK_STATUS(camproj_mat4_inverse_rigid(projective, &out), CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_mat4 reflect;
    CK_OK(camproj_mat4_scaling((camproj_vec3){1, 1, -1}, &reflect));
    CK_STATUS(camproj_mat4_inverse_rotation(reflect, &out), CAMPROJ_ERROR_INVALID_ARGUMENT);
    /* A projective map can send a finite point to infinity. */
    camproj_vec3 q = {9, 9, 9};
    CK_STATUS(camproj_mat4_transform_point(projective, (camproj_vec3){0, 0, -1}, &q),
              CAMPROJ_ERROR_AT_INFINITY);
    ck_assert(q.x == 9);
}
END_TEST

/* T(p) M T(-p) keeps p fixed and acts like M on offsets from p. */
START_TEST(about_point)
{
    test_rng rng = {13};
    for (int i = 0; i < 100; i++) {
        camproj_vec3 p = {rng_uniform(&rng, -5, 5), rng_uniform(&rng, -5, 5),
                          rng_uniform(&rng, -5, 5)};
        camproj_mat4 r, s, about_r, about_s;
        CK_OK(camproj_mat4_rotation_axis(rng_rvec(&rng, 1), rng_uniform(&rng, -3, 3), &r));
        CK_OK(camproj_mat4_scaling((camproj_vec3){2, 3, 0.5}, &s));
        CK_OK(camproj_mat4_about_point(r, p, &about_r));
        CK_OK(camproj_mat4_about_point(s, p, &about_s));
        camproj_vec3 q, off = {1, -2, 0.5}, x = {p.x + off.x, p.y + off.y, p.z + off.z}, ro;
        apply(about_r, p, &q);
        assert_vec3(q, p.x, p.y, p.z, 1e-12);
        apply(about_s, p, &q);
        assert_vec3(q, p.x, p.y, p.z, 1e-12);
        apply(about_r, x, &q);
        apply(r, off, &ro);
        assert_vec3(q, p.x + ro.x, p.y + ro.y, p.z + ro.z, 1e-12);
        apply(about_s, x, &q);
        assert_vec3(q, p.x + 2 * off.x, p.y + 3 * off.y, p.z + 0.5 * off.z, 1e-12);
    }
    camproj_mat3 rot, about;
    CK_OK(camproj_mat3_rotation(M_PI, &rot));
    CK_OK(camproj_mat3_about_point(rot, (camproj_vec2){1, 1}, &about));
    camproj_vec2 v;
    CK_OK(camproj_mat3_transform_point(about, (camproj_vec2){2, 1}, &v));
    ck_assert_double_eq_tol(v.x, 0, 1e-15);
    ck_assert_double_eq_tol(v.y, 1, 1e-15);
}
END_TEST

START_TEST(bad_input)
{
    camproj_mat4 m = camproj_mat4_identity(), out;
    camproj_mat3 m3 = camproj_mat3_identity(), out3;
    camproj_vec3 q;
    camproj_vec2 q2;
    camproj_vec4 h;
    const camproj_status E = CAMPROJ_ERROR_INVALID_ARGUMENT;
    CK_STATUS(camproj_mat4_translation((camproj_vec3){NAN, 0, 0}, &out), E);
    CK_STATUS(camproj_mat4_translation((camproj_vec3){0, 0, 0}, NULL), E);
    CK_STATUS(camproj_mat4_scaling((camproj_vec3){INFINITY, 1, 1}, &out), E);
    CK_STATUS(camproj_mat4_scaling((camproj_vec3){1, 1, 1}, NULL), E);
    CK_STATUS(camproj_mat4_rotation_x(NAN, &out), E);
    CK_STATUS(camproj_mat4_rotation_y(INFINITY, &out), E);
    CK_STATUS(camproj_mat4_rotation_z(0, NULL), E);
    CK_STATUS(camproj_mat4_rotation_axis((camproj_vec3){0, 0, 0}, 1, &out), E);
    CK_STATUS(camproj_mat4_rotation_axis((camproj_vec3){1, 0, 0}, NAN, &out), E);
    CK_STATUS(camproj_mat4_rotation_axis((camproj_vec3){1, 0, 0}, 1, NULL), E);
    CK_STATUS(camproj_mat4_shear((camproj_shear3){NAN, 0, 0, 0, 0, 0}, &out), E);
    CK_STATUS(camproj_mat4_shear((camproj_shear3){0}, NULL), E);
    CK_STATUS(camproj_mat4_from_linear(m3, (camproj_vec3){0, NAN, 0}, &out), E);
    CK_STATUS(camproj_mat4_from_linear(m3, (camproj_vec3){0, 0, 0}, NULL), E);
    CK_STATUS(camproj_mat3_translation((camproj_vec2){NAN, 0}, &out3), E);
    CK_STATUS(camproj_mat3_translation((camproj_vec2){0, 0}, NULL), E);
    CK_STATUS(camproj_mat3_scaling((camproj_vec2){0, NAN}, &out3), E);
    CK_STATUS(camproj_mat3_scaling((camproj_vec2){0, 0}, NULL), E);
    CK_STATUS(camproj_mat3_rotation(NAN, &out3), E);
    CK_STATUS(camproj_mat3_rotation(0, NULL), E);
    CK_STATUS(camproj_mat3_shear(0, INFINITY, &out3), E);
    CK_STATUS(camproj_mat3_shear(0, 0, NULL), E);
    camproj_mat4 bad = m;
    bad.m[1][2] = NAN;
    camproj_mat3 bad3 = m3;
    bad3.m[0][0] = INFINITY;
    CK_STATUS(camproj_mat4_multiply(bad, m, &out), E);
    CK_STATUS(camproj_mat4_multiply(m, m, NULL), E);
    CK_STATUS(camproj_mat3_multiply(m3, bad3, &out3), E);
    CK_STATUS(camproj_mat3_multiply(m3, m3, NULL), E);
    CK_STATUS(camproj_mat4_transform_point(bad, (camproj_vec3){0, 0, 0}, &q), E);
    CK_STATUS(camproj_mat4_transform_point(m, (camproj_vec3){NAN, 0, 0}, &q), E);
    CK_STATUS(camproj_mat4_transform_point(m, (camproj_vec3){0, 0, 0}, NULL), E);
    CK_STATUS(camproj_mat4_transform_homogeneous(m, (camproj_vec4){0, 0, 0, NAN}, &h), E);
    CK_STATUS(camproj_mat4_transform_homogeneous(m, (camproj_vec4){0, 0, 0, 1}, NULL), E);
    CK_STATUS(camproj_mat3_transform_point(bad3, (camproj_vec2){0, 0}, &q2), E);
    CK_STATUS(camproj_mat3_transform_point(m3, (camproj_vec2){0, 0}, NULL), E);
    CK_STATUS(camproj_mat4_inverse(bad, &out), E);
    CK_STATUS(camproj_mat4_inverse(m, NULL), E);
    CK_STATUS(camproj_mat3_inverse(bad3, &out3), E);
    CK_STATUS(camproj_mat3_inverse(m3, NULL), E);
    CK_STATUS(camproj_mat4_inverse_translation(bad, &out), E);
    CK_STATUS(camproj_mat4_inverse_translation(m, NULL), E);
    CK_STATUS(camproj_mat4_inverse_scaling(bad, &out), E);
    CK_STATUS(camproj_mat4_inverse_scaling(m, NULL), E);
    CK_STATUS(camproj_mat4_inverse_rotation(bad, &out), E);
    CK_STATUS(camproj_mat4_inverse_rotation(m, NULL), E);
    CK_STATUS(camproj_mat4_inverse_rigid(bad, &out), E);
    CK_STATUS(camproj_mat4_inverse_rigid(m, NULL), E);
    CK_STATUS(camproj_mat4_about_point(m, (camproj_vec3){NAN, 0, 0}, &out), E);
    CK_STATUS(camproj_mat4_about_point(bad, (camproj_vec3){0, 0, 0}, &out), E);
    CK_STATUS(camproj_mat4_about_point(m, (camproj_vec3){0, 0, 0}, NULL), E);
    CK_STATUS(camproj_mat3_about_point(m3, (camproj_vec2){NAN, 0}, &out3), E);
    CK_STATUS(camproj_mat3_about_point(m3, (camproj_vec2){0, 0}, NULL), E);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("transform");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, constructors_act_as_documented);
    tcase_add_test(tc, rotation_about_axis);
    tcase_add_test(tc, composition_order);
    tcase_add_test(tc, inverses);
    tcase_add_test(tc, singular_and_wrong_structure);
    tcase_add_test(tc, about_point);
    tcase_add_test(tc, bad_input);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
