/* Camera pose vs extrinsics, rvec/tvec, 4x4 matrices, look-at. */
#include "test_util.h"
#include "tolerances.h"

static camproj_pose random_pose(test_rng *rng)
{
    camproj_pose p;
    CK_OK(camproj_rotation_from_rvec(rng_rvec(rng, 3.1), &p.R));
    p.t = (camproj_vec3){rng_uniform(rng, -10, 10), rng_uniform(rng, -10, 10),
                         rng_uniform(rng, -10, 10)};
    return p;
}

START_TEST(pose_and_extrinsics_are_inverse)
{
    test_rng rng = {31};
    for (int i = 0; i < 500; i++) {
        camproj_pose p = random_pose(&rng), p2;
        camproj_extrinsics e;
        CK_OK(camproj_extrinsics_from_pose(&p, &e));
        /* R* = R^T and T* = -R^T t. */
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                ck_assert(e.R.m[a][b] == p.R.m[b][a]);
        /* The camera centre maps to the camera-frame origin. */
        camproj_vec3 c;
        CK_OK(camproj_world_to_camera(&e, p.t, &c));
        ck_assert(fabs(c.x) < 1e-13 && fabs(c.y) < 1e-13 && fabs(c.z) < 1e-13);
        /* The camera's z axis (R's third column) points along +z of the camera frame. */
        camproj_vec3 ahead = {p.t.x + p.R.m[0][2], p.t.y + p.R.m[1][2], p.t.z + p.R.m[2][2]};
        CK_OK(camproj_world_to_camera(&e, ahead, &c));
        ck_assert_double_eq_tol(c.z, 1.0, 1e-13);
        CK_OK(camproj_pose_from_extrinsics(&e, &p2));
        ck_assert_double_eq_tol(p2.t.x, p.t.x, 1e-12);
        ck_assert_double_eq_tol(p2.t.z, p.t.z, 1e-12);
        /* M_c<-w M_w<-c = I. */
        camproj_mat4 mcw, mwc, prod;
        CK_OK(camproj_extrinsics_to_matrix(&e, &mcw));
        CK_OK(camproj_pose_to_matrix(&p, &mwc));
        CK_OK(camproj_mat4_multiply(mcw, mwc, &prod));
        for (int a = 0; a < 4; a++)
            for (int b = 0; b < 4; b++)
                ck_assert_double_eq_tol(prod.m[a][b], a == b, 1e-12);
        camproj_extrinsics e2;
        CK_OK(camproj_extrinsics_from_matrix(mcw, &e2));
        ck_assert(e2.t.x == e.t.x);
        CK_OK(camproj_pose_from_matrix(mwc, &p2));
        ck_assert(p2.t.y == p.t.y);
        /* world -> camera -> world. */
        camproj_vec3 w = {rng_uniform(&rng, -5, 5), 1, 2}, back;
        CK_OK(camproj_world_to_camera(&e, w, &c));
        CK_OK(camproj_camera_to_world(&e, c, &back));
        ck_assert_double_eq_tol(back.x, w.x, 1e-12);
    }
}
END_TEST

START_TEST(rvec_tvec)
{
    test_rng rng = {32};
    for (int i = 0; i < 200; i++) {
        camproj_vec3 rv = rng_rvec(&rng, 3.0), tv = {1, -2, 3}, rv2, tv2;
        camproj_extrinsics e;
        CK_OK(camproj_extrinsics_from_rvec_tvec(rv, tv, &e));
        CK_OK(camproj_extrinsics_to_rvec_tvec(&e, &rv2, &tv2));
        ck_assert_double_eq_tol(rv2.x, rv.x, 1e-12);
        ck_assert_double_eq_tol(rv2.z, rv.z, 1e-12);
        ck_assert(tv2.z == 3);
        CK_OK(camproj_extrinsics_to_rvec_tvec(&e, NULL, &tv2));
        CK_OK(camproj_extrinsics_to_rvec_tvec(&e, &rv2, NULL));
    }
    camproj_pose p;
    CK_OK(camproj_pose_from_quaternion((camproj_quat){cos(0.5), sin(0.5), 0, 0},
                                       (camproj_vec3){1, 2, 3}, &p));
    camproj_mat3 rx;
    CK_OK(camproj_rotation_x(1.0, &rx));
    ck_assert_double_eq_tol(p.R.m[1][2], rx.m[1][2], 1e-15);
    ck_assert(p.t.z == 3);
}
END_TEST

START_TEST(look_at)
{
    camproj_vec3 eye = {1, 2, 3}, target = {4, -1, 7}, up = {0, 0, 1};
    camproj_pose p;
    CK_OK(camproj_pose_look_at(eye, target, up, &p));
    CK_OK(camproj_rotation_validate(p.R));
    camproj_extrinsics e;
    CK_OK(camproj_extrinsics_from_pose(&p, &e));
    camproj_vec3 c;
    CK_OK(camproj_world_to_camera(&e, target, &c));
    double d = sqrt(9 + 9 + 16);
    ck_assert(fabs(c.x) < 1e-12 && fabs(c.y) < 1e-12);
    ck_assert_double_eq_tol(c.z, d, 1e-12);
    /* Something above the target appears above it in the image: smaller y. */
    camproj_vec3 above = {target.x, target.y, target.z + 1};
    CK_OK(camproj_world_to_camera(&e, above, &c));
    ck_assert(c.y < 0);
    CK_STATUS(camproj_pose_look_at(eye, eye, up, &p), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_pose_look_at(eye, (camproj_vec3){1, 2, 10}, up, &p),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_pose_look_at(eye, target, (camproj_vec3){0, 0, 0}, &p),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_pose_look_at(eye, target, (camproj_vec3){NAN, 0, 1}, &p),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_pose_look_at(eye, target, up, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
}
END_TEST

START_TEST(bad_input)
{
    const camproj_status E = CAMPROJ_ERROR_INVALID_ARGUMENT;
    camproj_pose p = {camproj_mat3_identity(), {0, 0, 0}}, bad_p = p, p2;
    bad_p.R.m[0][0] = 2;
    camproj_extrinsics e = camproj_extrinsics_identity(), bad_e = e, e2;
    bad_e.t.x = NAN;
    camproj_vec3 v = {0, 0, 0};
    camproj_mat4 m;
    CK_STATUS(camproj_extrinsics_from_pose(NULL, &e2), E);
    CK_STATUS(camproj_extrinsics_from_pose(&p, NULL), E);
    CK_STATUS(camproj_extrinsics_from_pose(&bad_p, &e2), E);
    CK_STATUS(camproj_pose_from_extrinsics(NULL, &p2), E);
    CK_STATUS(camproj_pose_from_extrinsics(&e, NULL), E);
    CK_STATUS(camproj_pose_from_extrinsics(&bad_e, &p2), E);
    CK_STATUS(camproj_extrinsics_from_rvec_tvec((camproj_vec3){NAN, 0, 0}, v, &e2), E);
    CK_STATUS(camproj_extrinsics_from_rvec_tvec((camproj_vec3){0, 0, 0},
                                                (camproj_vec3){0, INFINITY, 0}, &e2),
              E);
    CK_STATUS(
        camproj_extrinsics_from_rvec_tvec((camproj_vec3){0, 0, 0}, (camproj_vec3){0, 0, 0}, NULL),
        E);
    CK_STATUS(camproj_extrinsics_to_rvec_tvec(&e, NULL, NULL), E);
    CK_STATUS(camproj_extrinsics_to_rvec_tvec(NULL, &v, &v), E);
    CK_STATUS(camproj_extrinsics_to_rvec_tvec(&bad_e, &v, &v), E);
    CK_STATUS(camproj_extrinsics_to_matrix(&bad_e, &m), E);
    CK_STATUS(camproj_extrinsics_to_matrix(&e, NULL), E);
    CK_STATUS(camproj_extrinsics_to_matrix(NULL, &m), E);
    CK_STATUS(camproj_pose_to_matrix(&bad_p, &m), E);
    CK_STATUS(camproj_pose_to_matrix(NULL, &m), E);
    CK_STATUS(camproj_pose_to_matrix(&p, NULL), E);
    camproj_mat4 scaled;
    CK_OK(camproj_mat4_scaling((camproj_vec3){2, 2, 2}, &scaled));
    CK_STATUS(camproj_extrinsics_from_matrix(scaled, &e2), E);
    CK_STATUS(camproj_extrinsics_from_matrix(camproj_mat4_identity(), NULL), E);
    CK_STATUS(camproj_pose_from_matrix(scaled, &p2), E);
    CK_STATUS(camproj_pose_from_matrix(camproj_mat4_identity(), NULL), E);
    CK_STATUS(camproj_pose_from_quaternion((camproj_quat){0, 0, 0, 0}, v, &p2), E);
    CK_STATUS(
        camproj_pose_from_quaternion((camproj_quat){1, 0, 0, 0}, (camproj_vec3){NAN, 0, 0}, &p2),
        E);
    CK_STATUS(
        camproj_pose_from_quaternion((camproj_quat){1, 0, 0, 0}, (camproj_vec3){0, 0, 0}, NULL), E);
    CK_STATUS(camproj_world_to_camera(&bad_e, (camproj_vec3){0, 0, 0}, &v), E);
    CK_STATUS(camproj_world_to_camera(&e, (camproj_vec3){NAN, 0, 0}, &v), E);
    CK_STATUS(camproj_world_to_camera(NULL, (camproj_vec3){0, 0, 0}, &v), E);
    CK_STATUS(camproj_world_to_camera(&e, (camproj_vec3){0, 0, 0}, NULL), E);
    CK_STATUS(camproj_camera_to_world(&bad_e, (camproj_vec3){0, 0, 0}, &v), E);
    CK_STATUS(camproj_camera_to_world(&e, (camproj_vec3){0, INFINITY, 0}, &v), E);
    CK_STATUS(camproj_camera_to_world(NULL, (camproj_vec3){0, 0, 0}, &v), E);
    CK_STATUS(camproj_camera_to_world(&e, (camproj_vec3){0, 0, 0}, NULL), E);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("pose");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, pose_and_extrinsics_are_inverse);
    tcase_add_test(tc, rvec_tvec);
    tcase_add_test(tc, look_at);
    tcase_add_test(tc, bad_input);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
