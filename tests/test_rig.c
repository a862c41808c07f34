/* Rigs (camproj/rig.h): Kalibr camchains and Basalt calibrations read into camproj's
 * cameras (every model the formats share with camproj), the poses between the cameras, a
 * stereo pair rectified straight from a camchain, round trips within and across the two
 * formats, file:line errors and what each format cannot hold. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "camproj/camproj.h"
#include "test_util.h"

/* A rigid transform from an rvec and t, its rows printed with every digit. */
static camproj_extrinsics transform(double rx, double ry, double rz, double tx, double ty,
                                    double tz)
{
    camproj_extrinsics e;
    CK_OK(camproj_rotation_from_rvec((camproj_vec3){rx, ry, rz}, &e.R));
    e.t = (camproj_vec3){tx, ty, tz};
    return e;
}

static void print_rows(char *out, size_t cap, const camproj_extrinsics *e)
{
    size_t n = 0;
    n += (size_t)snprintf(out + n, cap - n, "  T_cn_cnm1:\n");
    for (int r = 0; r < 3; r++)
        n += (size_t)snprintf(out + n, cap - n, "  - [%.17g, %.17g, %.17g, %.17g]\n", e->R.m[r][0],
                              e->R.m[r][1], e->R.m[r][2], (&e->t.x)[r]);
    snprintf(out + n, cap - n, "  - [0.0, 0.0, 0.0, 1.0]\n");
}

static double pose_difference(const camproj_extrinsics *a, const camproj_extrinsics *b)
{
    double d = 0;
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++)
            d = fmax(d, fabs(a->R.m[i][j] - b->R.m[i][j]));
        d = fmax(d, fabs((&a->t.x)[i] - (&b->t.x)[i]));
    }
    return d;
}

static void read_text(const char *text, camproj_rig *rig)
{
    CK_OK(camproj_rig_read_memory(text, strlen(text), "rig.yaml", CAMPROJ_RIG_AUTO, rig));
}

/* A EuRoC-like stereo camchain: two pinhole-radtan cameras and the pose between them. */
START_TEST(kalibr_stereo_pair)
{
    const camproj_extrinsics t01 = transform(0.014, -0.0004, -0.0023, -0.110074, 0.000399, -0.000853);
    char rows[512], text[2048];
    print_rows(rows, sizeof rows, &t01);
    snprintf(text, sizeof text,
             "cam0:\n  cam_overlaps: [1]\n  camera_model: pinhole\n"
             "  distortion_coeffs: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n"
             "  distortion_model: radtan\n  intrinsics: [458.654, 457.296, 367.215, 248.375]\n"
             "  resolution: [752, 480]\n  rostopic: /cam0/image_raw\n"
             "cam1:\n%s  cam_overlaps: [0]\n  camera_model: pinhole\n"
             "  distortion_coeffs: [-0.28368365, 0.07451284, -0.00010473, -3.555907e-05]\n"
             "  distortion_model: radtan\n  intrinsics: [457.587, 456.134, 379.999, 255.238]\n"
             "  resolution: [752, 480]\n  rostopic: /cam1/image_raw\n",
             rows);
    camproj_rig rig;
    read_text(text, &rig);
    ck_assert_uint_eq(rig.camera_count, 2);
    const camproj_rig_camera *c0 = &rig.cameras[0], *c1 = &rig.cameras[1];
    ck_assert(c0->intrinsics.fx == 458.654 && c0->intrinsics.fy == 457.296 &&
              c0->intrinsics.cx == 367.215 && c0->intrinsics.cy == 248.375);
    ck_assert_int_eq(c0->distortion.model, CAMPROJ_DISTORTION_BROWN_CONRADY);
    ck_assert(c0->distortion.count == 4 && c0->distortion.coeffs[3] == 1.76187114e-05);
    ck_assert(c1->image_width == 752 && c1->image_height == 480);
    const camproj_extrinsics eye = camproj_extrinsics_identity();
    ck_assert_mem_eq(&c0->from_rig, &eye, sizeof eye);
    ck_assert(pose_difference(&c1->from_rig, &t01) == 0.0);
    camproj_extrinsics rel;
    CK_OK(camproj_rig_relative_pose(&rig, 0, 1, &rel));
    ck_assert(pose_difference(&rel, &t01) < 1e-16);
    /* Straight into stereo rectification: the pair's rows align. */
    camproj_camera a, b;
    CK_OK(camproj_rig_get_camera(&rig, 0, &a));
    CK_OK(camproj_rig_get_camera(&rig, 1, &b));
    camproj_stereo_rectification out;
    CK_OK(camproj_stereo_rectify(&a, &b, &rel, NULL, &out));
    camproj_vec3 w = {0.3, -0.2, 4.0};
    camproj_vec2 pa, pb;
    camproj_point_status sa, sb;
    CK_OK(camproj_project_point(&a, w, &pa, NULL, &sa));
    CK_OK(camproj_project_point(&b, w, &pb, NULL, &sb));
    ck_assert(sa == CAMPROJ_POINT_OK && sb == CAMPROJ_POINT_OK);
    ck_assert_uint_eq(camproj_rig_get_camera(&rig, 2, &a), CAMPROJ_ERROR_INVALID_ARGUMENT);
}
END_TEST

/* Every Kalibr camera and distortion model camproj has, against the camera built by hand. */
START_TEST(kalibr_models)
{
    static const struct {
        const char *model, *intrinsics, *lens, *coeffs;
        camproj_distortion_model expect;
        double k[5];
        unsigned count;
    } cases[] = {
        {"pinhole", "[400, 401, 320, 240]", "none", "[]", CAMPROJ_DISTORTION_NONE, {0}, 0},
        {"pinhole", "[400, 401, 320, 240]", "equidistant", "[0.1, -0.02, 0.003, -0.0004]",
         CAMPROJ_DISTORTION_KANNALA_BRANDT, {0.1, -0.02, 0.003, -0.0004}, 4},
        {"pinhole", "[400, 401, 320, 240]", "fov", "[0.9]", CAMPROJ_DISTORTION_FOV, {0.9}, 1},
        {"omni", "[1.2, 400, 401, 320, 240]", "radtan", "[-0.1, 0.02, 0.0003, -0.0002]",
         CAMPROJ_DISTORTION_MEI, {1.2, -0.1, 0.02, 0.0003, -0.0002}, 5},
        {"omni", "[0.8, 400, 401, 320, 240]", "none", "[]", CAMPROJ_DISTORTION_MEI, {0.8}, 5},
        {"ds", "[-0.2, 0.59, 400, 401, 320, 240]", "none", "[]",
         CAMPROJ_DISTORTION_DOUBLE_SPHERE, {-0.2, 0.59}, 2},
        {"eucm", "[0.63, 1.1, 400, 401, 320, 240]", "none", "[]",
         CAMPROJ_DISTORTION_EXTENDED_UNIFIED, {0.63, 1.1}, 2},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char text[512];
        snprintf(text, sizeof text,
                 "cam0:\n  camera_model: %s\n  intrinsics: %s\n  distortion_model: %s\n"
                 "  distortion_coeffs: %s\n  resolution: [640, 480]\n",
                 cases[i].model, cases[i].intrinsics, cases[i].lens, cases[i].coeffs);
        camproj_rig rig;
        read_text(text, &rig);
        const camproj_rig_camera *c = &rig.cameras[0];
        ck_assert_int_eq(c->distortion.model, cases[i].expect);
        ck_assert_uint_eq(c->distortion.count, cases[i].count);
        ck_assert_mem_eq(c->distortion.coeffs, cases[i].k, sizeof(double) * cases[i].count);
        ck_assert(c->intrinsics.fx == 400 && c->intrinsics.fy == 401 && c->intrinsics.cx == 320);
        /* Written back and read again: the same camera, to the bit. */
        char *out = NULL;
        size_t size = 0;
        CK_OK(camproj_rig_write_memory(&rig, CAMPROJ_RIG_KALIBR, &out, &size));
        camproj_rig again;
        CK_OK(camproj_rig_read_memory(out, size, "again.yaml", CAMPROJ_RIG_KALIBR, &again));
        ck_assert_mem_eq(&again.cameras[0], c, sizeof *c);
        ck_assert_ptr_nonnull(strstr(out, cases[i].model));
        camproj_free(out);
    }
}
END_TEST

/* A Basalt calibration of three cameras, the IMU the rig's frame. */
START_TEST(basalt_file)
{
    const char *text =
        "{\n  \"value0\": {\n    \"T_imu_cam\": [\n"
        "      {\"px\": -0.05, \"py\": 0.004, \"pz\": 0.01, \"qx\": 0.0, \"qy\": 0.0, \"qz\": 0.0, "
        "\"qw\": 1.0},\n"
        "      {\"px\": 0.05, \"py\": 0.0, \"pz\": 0.0, \"qx\": 0.0087265, \"qy\": -0.0043633, "
        "\"qz\": 0.0021816, \"qw\": 0.99995}\n,"
        "      {\"px\": 0.0, \"py\": 0.1, \"pz\": 0.0, \"qx\": 0.0, \"qy\": 0.7071067811865476, "
        "\"qz\": 0.0, \"qw\": 0.7071067811865476}\n    ],\n"
        "    \"intrinsics\": [\n"
        "      {\"camera_type\": \"ds\", \"intrinsics\": {\"fx\": 349.7, \"fy\": 349.6, \"cx\": "
        "365.8, \"cy\": 250.1, \"xi\": -0.2, \"alpha\": 0.59}},\n"
        "      {\"camera_type\": \"kb4\", \"intrinsics\": {\"fx\": 380.1, \"fy\": 380.2, \"cx\": "
        "324.3, \"cy\": 245.6, \"k1\": 0.003, \"k2\": 0.001, \"k3\": -0.002, \"k4\": 0.0004}},\n"
        "      {\"camera_type\": \"pinhole-radtan8\", \"intrinsics\": {\"fx\": 600, \"fy\": 601, "
        "\"cx\": 320, \"cy\": 240, \"k1\": -0.3, \"k2\": 0.1, \"p1\": 0.001, \"p2\": -0.0002, "
        "\"k3\": -0.01, \"k4\": 0.02, \"k5\": 0.003, \"k6\": 0.0004, \"rpmax\": 2.5}}\n    ],\n"
        "    \"resolution\": [[752, 480], [640, 480], [640, 480]],\n"
        "    \"vignette\": [], \"calib_accel_bias\": [0, 0, 0, 0, 0, 0, 0, 0, 0]\n  }\n}\n";
    camproj_rig rig;
    CK_OK(camproj_rig_read_memory(text, strlen(text), "calib.json", CAMPROJ_RIG_AUTO, &rig));
    ck_assert_uint_eq(rig.camera_count, 3);
    ck_assert_int_eq(rig.cameras[0].distortion.model, CAMPROJ_DISTORTION_DOUBLE_SPHERE);
    ck_assert(rig.cameras[0].distortion.coeffs[0] == -0.2 &&
              rig.cameras[0].distortion.coeffs[1] == 0.59);
    ck_assert_int_eq(rig.cameras[1].distortion.model, CAMPROJ_DISTORTION_KANNALA_BRANDT);
    ck_assert(rig.cameras[1].distortion.coeffs[3] == 0.0004);
    ck_assert_int_eq(rig.cameras[2].distortion.model, CAMPROJ_DISTORTION_BROWN_CONRADY);
    ck_assert(rig.cameras[2].distortion.count == 8 && rig.cameras[2].distortion.coeffs[7] == 0.0004);
    ck_assert(rig.cameras[0].image_width == 752 && rig.cameras[2].intrinsics.fy == 601);
    /* from_rig is T_imu_cam's inverse: camera 0 sits at (-0.05, 0.004, 0.01) in the IMU's
     * frame, so the IMU's origin is at (0.05, -0.004, -0.01) in its own; camera 2 is
     * turned 90 degrees about y. */
    const camproj_vec3 t0 = rig.cameras[0].from_rig.t;
    ck_assert(t0.x == 0.05 && t0.y == -0.004 && t0.z == -0.01);
    camproj_vec3 axis;
    CK_OK(camproj_world_to_camera(&rig.cameras[2].from_rig, (camproj_vec3){1, 0.1, 0}, &axis));
    ck_assert(fabs(axis.x) < 1e-15 && fabs(axis.y) < 1e-15 && fabs(axis.z - 1.0) < 1e-15);
    /* Written back and read again: the cameras to the bit, the poses to rounding (they go
     * through quaternions). */
    char *out = NULL;
    size_t size = 0;
    CK_OK(camproj_rig_write_memory(&rig, CAMPROJ_RIG_BASALT, &out, &size));
    camproj_rig again;
    CK_OK(camproj_rig_read_memory(out, size, "again.json", CAMPROJ_RIG_AUTO, &again));
    ck_assert_uint_eq(again.camera_count, 3);
    for (size_t i = 0; i < 3; i++) {
        ck_assert_mem_eq(&again.cameras[i].intrinsics, &rig.cameras[i].intrinsics,
                         sizeof rig.cameras[i].intrinsics);
        ck_assert_mem_eq(&again.cameras[i].distortion, &rig.cameras[i].distortion,
                         sizeof rig.cameras[i].distortion);
        ck_assert(pose_difference(&again.cameras[i].from_rig, &rig.cameras[i].from_rig) < 1e-15);
    }
    camproj_free(out);
}
END_TEST

/* Kalibr -> Basalt -> Kalibr for the models both hold, through files with the extensions'
 * formats, with an IMU frame (camera 0 not at the origin: Kalibr's T_cam_imu); UCM goes
 * to Kalibr as eucm with beta 1, the same camera. */
START_TEST(across_formats)
{
    camproj_rig rig;
    memset(&rig, 0, sizeof rig);
    rig.camera_count = 3;
    const camproj_distortion_model models[3] = {CAMPROJ_DISTORTION_DOUBLE_SPHERE,
                                                CAMPROJ_DISTORTION_EXTENDED_UNIFIED,
                                                CAMPROJ_DISTORTION_FOV};
    const double coeffs[3][2] = {{0.1, 0.6}, {0.55, 0.9}, {0.8, 0}};
    const unsigned counts[3] = {2, 2, 1};
    for (int i = 0; i < 3; i++) {
        camproj_rig_camera *c = &rig.cameras[i];
        CK_OK(camproj_intrinsics_from_pixels(300 + i, 301 + i, 0, 320.5, 240.25, &c->intrinsics));
        CK_OK(camproj_distortion_init(models[i], coeffs[i], counts[i], &c->distortion));
        c->image_width = 640, c->image_height = 480;
        c->from_rig = transform(0.01 * i, -0.02, 0.03, 0.1 * i, 0.01, -0.02);
    }
    char dir[] = "/tmp/camproj-rig-XXXXXX";
    ck_assert_ptr_nonnull(mkdtemp(dir));
    char kalibr[64], basalt[64];
    snprintf(kalibr, sizeof kalibr, "%s/camchain.yaml", dir);
    snprintf(basalt, sizeof basalt, "%s/calib.json", dir);
    CK_OK(camproj_rig_write(&rig, kalibr, CAMPROJ_RIG_AUTO));
    camproj_rig k;
    CK_OK(camproj_rig_read(kalibr, CAMPROJ_RIG_AUTO, &k));
    CK_OK(camproj_rig_write(&k, basalt, CAMPROJ_RIG_AUTO));
    camproj_rig b;
    CK_OK(camproj_rig_read(basalt, CAMPROJ_RIG_AUTO, &b));
    for (int i = 0; i < 3; i++) {
        ck_assert_mem_eq(&b.cameras[i].intrinsics, &rig.cameras[i].intrinsics,
                         sizeof rig.cameras[i].intrinsics);
        ck_assert_mem_eq(&b.cameras[i].distortion, &rig.cameras[i].distortion,
                         sizeof rig.cameras[i].distortion);
        ck_assert(pose_difference(&b.cameras[i].from_rig, &rig.cameras[i].from_rig) < 1e-15);
    }
    /* UCM: eucm with beta 1 in Kalibr; the same pixels. */
    const double alpha = 0.6;
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_UNIFIED, &alpha, 1, &rig.cameras[1].distortion));
    CK_OK(camproj_rig_write(&rig, kalibr, CAMPROJ_RIG_KALIBR));
    CK_OK(camproj_rig_read(kalibr, CAMPROJ_RIG_KALIBR, &k));
    ck_assert_int_eq(k.cameras[1].distortion.model, CAMPROJ_DISTORTION_EXTENDED_UNIFIED);
    camproj_camera ucm, eucm;
    CK_OK(camproj_rig_get_camera(&rig, 1, &ucm));
    CK_OK(camproj_rig_get_camera(&k, 1, &eucm));
    camproj_vec2 p1, p2;
    camproj_point_status s1, s2;
    CK_OK(camproj_project_point(&ucm, (camproj_vec3){2, -1, -0.5}, &p1, NULL, &s1));
    CK_OK(camproj_project_point(&eucm, (camproj_vec3){2, -1, -0.5}, &p2, NULL, &s2));
    ck_assert(s1 == s2 && fabs(p1.x - p2.x) < 1e-9 && fabs(p1.y - p2.y) < 1e-9);
    unlink(kalibr);
    unlink(basalt);
    rmdir(dir);
}
END_TEST

START_TEST(errors_name_file_and_line)
{
    static const struct {
        const char *text;
        camproj_status status;
        const char *message;
    } cases[] = {
        {"cam0:\n  camera_model: pinhole-radtan\n", CAMPROJ_ERROR_PARSE,
         "rig.yaml:2: camera_model: expected pinhole, omni, ds or eucm"},
        {"cam0:\n  camera_model: omni\n  intrinsics: [400, 400, 320, 240]\n", CAMPROJ_ERROR_PARSE,
         "rig.yaml:3: intrinsics: camera_model omni has 5, found 4"},
        {"cam0:\n  camera_model: ds\n  intrinsics: [0.1, 0.6, 400, 400, 320, 240]\n"
         "  distortion_model: radtan\n  distortion_coeffs: [0, 0, 0, 0]\n",
         CAMPROJ_ERROR_PARSE, "rig.yaml:4: camera_model ds with distortion_model radtan is not one of"},
        {"cam0:\n  camera_model: pinhole\n  intrinsics: [400, 400, 320, 240]\n"
         "  distortion_model: radtan\n  distortion_coeffs: [0, 0, 0]\n",
         CAMPROJ_ERROR_PARSE, "rig.yaml:5: distortion_coeffs: radtan takes 4, found 3"},
        {"cam0:\n  camera_model: eucm\n  intrinsics: [1.5, 1, 400, 400, 320, 240]\n"
         "  distortion_model: none\n  distortion_coeffs: []\n  resolution: [640, 480]\n",
         CAMPROJ_ERROR_PARSE, "rig.yaml:3: distortion: distortion.coeffs[0] = 1.5: alpha"},
        {"cam0:\n  camera_model: pinhole\n  intrinsics: [400, 400, 320, 240]\n"
         "  distortion_model: none\n  distortion_coeffs: []\n  resolution: [640, 480]\n"
         "cam1:\n  camera_model: pinhole\n  intrinsics: [400, 400, 320, 240]\n"
         "  distortion_model: none\n  distortion_coeffs: []\n  resolution: [640, 480]\n",
         CAMPROJ_ERROR_PARSE, "rig.yaml:8: cam1: expected T_cn_cnm1"},
        {"cam0:\n  camera_model: pinhole\n  intrinsics: [400, 400, 320, 240]\n"
         "  distortion_model: none\n  distortion_coeffs: []\n  resolution: [640, 480]\n"
         "cam1:\n  T_cn_cnm1:\n  - [2, 0, 0, 0]\n  - [0, 1, 0, 0]\n  - [0, 0, 1, 0]\n"
         "  - [0, 0, 0, 1]\n  camera_model: pinhole\n  intrinsics: [400, 400, 320, 240]\n"
         "  distortion_model: none\n  distortion_coeffs: []\n  resolution: [640, 480]\n",
         CAMPROJ_ERROR_PARSE, "rig.yaml:9: T_cn_cnm1: "},
        {"cam0:\n  camera_model: pinhole\n  intrinsics: [400, 400, 320, 240]\n"
         "  distortion_model: none\n  distortion_coeffs: []\n  resolution: [640.5, 480]\n",
         CAMPROJ_ERROR_PARSE, "rig.yaml:6: resolution: expected [width, height]"},
        {"other: 1\n", CAMPROJ_ERROR_PARSE, "rig.yaml:1: expected cam0"},
        {"{\"value0\": {\"T_imu_cam\": [{\"px\": 0, \"py\": 0, \"pz\": 0, \"qx\": 0, \"qy\": 0, "
         "\"qz\": 0, \"qw\": 0.5}],\n \"intrinsics\": [{\"camera_type\": \"pinhole\", "
         "\"intrinsics\": {\"fx\": 1, \"fy\": 1, \"cx\": 0, \"cy\": 0}}],\n \"resolution\": "
         "[[2, 2]]}}",
         CAMPROJ_ERROR_PARSE, "rig.yaml:1: T_imu_cam: the quaternion's length is 0.5"},
        {"{\"value0\": {\"T_imu_cam\": [],\n \"intrinsics\": [{\"camera_type\": \"kb8\", "
         "\"intrinsics\": {}}],\n \"resolution\": [[2, 2]]}}",
         CAMPROJ_ERROR_PARSE, "rig.yaml:1: 1 intrinsics, 0 T_imu_cam and 1 resolutions"},
        {"{\"value0\": {\"T_imu_cam\": [{}],\n \"intrinsics\": [{\"camera_type\": \"kb8\", "
         "\"intrinsics\": {}}],\n \"resolution\": [[2, 2]]}}",
         CAMPROJ_ERROR_PARSE, "rig.yaml:2: camera_type: expected pinhole, kb4"},
        {"{\"value0\": {\"T_imu_cam\": [{}],\n \"intrinsics\": [{\"camera_type\": \"ds\",\n"
         "\"intrinsics\": {\"fx\": 1, \"fy\": 1, \"cx\": 0, \"cy\": 0, \"xi\": 0.1}}],\n"
         " \"resolution\": [[2, 2]]}}",
         CAMPROJ_ERROR_PARSE, "rig.yaml:3: expected a \"alpha\" value"},
        /* Kalibr's reader (PyYAML) keeps the last of a duplicated key, camproj read the
         * first: a duplicate is an error, at the camera and inside one. */
        {"cam0:\n  camera_model: pinhole\n  intrinsics: [400, 400, 320, 240]\n"
         "  distortion_model: none\n  distortion_coeffs: []\n  resolution: [640, 480]\n"
         "cam0:\n  camera_model: pinhole\n  intrinsics: [500, 500, 320, 240]\n"
         "  distortion_model: none\n  distortion_coeffs: []\n  resolution: [640, 480]\n",
         CAMPROJ_ERROR_PARSE, "rig.yaml:7: the key \"cam0\" appears twice in one mapping (also "
                              "at line 1)"},
        {"cam0:\n  camera_model: pinhole\n  intrinsics: [400, 400, 320, 240]\n"
         "  distortion_model: none\n  intrinsics: [500, 500, 320, 240]\n"
         "  distortion_coeffs: []\n  resolution: [640, 480]\n",
         CAMPROJ_ERROR_PARSE, "rig.yaml:5: the key \"intrinsics\" appears twice"},
        /* Basalt: a key twice inside a camera's intrinsics. */
        {"{\"value0\": {\"T_imu_cam\": [{}],\n \"intrinsics\": [{\"camera_type\": \"pinhole\", "
         "\"intrinsics\": {\"fx\": 1,\n \"fy\": 1, \"fx\": 2, \"cx\": 0, \"cy\": 0}}],\n "
         "\"resolution\": [[2, 2]]}}",
         CAMPROJ_ERROR_PARSE, "rig.yaml:3: the key \"fx\" appears twice in one mapping (also at "
                              "line 2)"},
        /* Basalt: text after the closing brace; a NUL inside camera_type. */
        {"{\"value0\": {\"T_imu_cam\": [{\"px\": 0, \"py\": 0, \"pz\": 0, \"qx\": 0, \"qy\": 0, "
         "\"qz\": 0, \"qw\": 1}],\n \"intrinsics\": [{\"camera_type\": \"pinhole\", "
         "\"intrinsics\": {\"fx\": 1, \"fy\": 1, \"cx\": 0, \"cy\": 0}}],\n \"resolution\": "
         "[[2, 2]]}}garbage",
         CAMPROJ_ERROR_PARSE, "rig.yaml:3:"},
        {"{\"value0\": {\"T_imu_cam\": [{}],\n \"intrinsics\": [{\"camera_type\":\n "
         "\"pinhole-radtan8\\u0000x\", \"intrinsics\": {}}],\n \"resolution\": [[2, 2]]}}",
         CAMPROJ_ERROR_PARSE, "rig.yaml:3: a NUL character inside \"pinhole-radtan8\""},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        camproj_rig rig;
        memset(&rig, 0x55, sizeof rig);
        camproj_status s =
            camproj_rig_read_memory(cases[i].text, strlen(cases[i].text), "rig.yaml",
                                    CAMPROJ_RIG_AUTO, &rig);
        ck_assert_msg(s == cases[i].status, "case %zu: %s (%s)", i, camproj_status_string(s),
                      camproj_last_error_message());
        ck_assert_msg(strstr(camproj_last_error_message(), cases[i].message) != NULL,
                      "case %zu: \"%s\" does not say \"%s\"", i, camproj_last_error_message(),
                      cases[i].message);
        ck_assert_uint_eq(rig.camera_count, 0);
    }
    CK_STATUS(camproj_rig_read("/no/such/rig.yaml", CAMPROJ_RIG_AUTO, &(camproj_rig){0}),
              CAMPROJ_ERROR_IO);
    CK_STATUS(camproj_rig_read_memory("x", 1, NULL, (camproj_rig_format)5, &(camproj_rig){0}),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
}
END_TEST

/* What each format cannot hold is refused, naming it; nothing is written. */
START_TEST(unsupported_writes)
{
    camproj_rig rig;
    memset(&rig, 0, sizeof rig);
    rig.camera_count = 1;
    camproj_rig_camera *c = &rig.cameras[0];
    CK_OK(camproj_intrinsics_from_pixels(300, 300, 0, 320, 240, &c->intrinsics));
    c->image_width = 640, c->image_height = 480;
    c->from_rig = camproj_extrinsics_identity();
    const double f624[12] = {0.01};
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_FISHEYE624, f624, 12, &c->distortion));
    char *out = NULL;
    size_t size = 0;
    CK_STATUS(camproj_rig_write_memory(&rig, CAMPROJ_RIG_KALIBR, &out, &size),
              CAMPROJ_ERROR_UNSUPPORTED);
    ck_assert_ptr_nonnull(
        strstr(camproj_last_error_message(), "Kalibr has no camera for the lens fisheye624"));
    CK_STATUS(camproj_rig_write_memory(&rig, CAMPROJ_RIG_BASALT, &out, &size),
              CAMPROJ_ERROR_UNSUPPORTED);
    ck_assert_ptr_null(out);
    ck_assert_ptr_nonnull(
        strstr(camproj_last_error_message(), "Basalt has no camera for the lens fisheye624"));
    const double mei[5] = {1.0, 0.1, 0, 0, 0};
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_MEI, mei, 5, &c->distortion));
    CK_STATUS(camproj_rig_write_memory(&rig, CAMPROJ_RIG_BASALT, &out, &size),
              CAMPROJ_ERROR_UNSUPPORTED);
    ck_assert_ptr_nonnull(strstr(camproj_last_error_message(), "Basalt has no camera for the lens mei"));
    const double bc[5] = {0.1, 0, 0, 0, 0.01};
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, bc, 5, &c->distortion));
    CK_STATUS(camproj_rig_write_memory(&rig, CAMPROJ_RIG_KALIBR, &out, &size),
              CAMPROJ_ERROR_UNSUPPORTED);
    ck_assert_ptr_nonnull(strstr(camproj_last_error_message(), "radtan has k1 k2 p1 p2 only"));
    CK_OK(camproj_rig_write_memory(&rig, CAMPROJ_RIG_BASALT, &out, &size)); /* radtan8 holds it */
    camproj_free(out);
    c->intrinsics.skew = 1.0;
    CK_STATUS(camproj_rig_write_memory(&rig, CAMPROJ_RIG_BASALT, &out, &size),
              CAMPROJ_ERROR_UNSUPPORTED);
    c->intrinsics.skew = 0.0;
    c->image_width = 0;
    CK_STATUS(camproj_rig_write_memory(&rig, CAMPROJ_RIG_BASALT, &out, &size),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    rig.camera_count = 0;
    CK_STATUS(camproj_rig_write_memory(&rig, CAMPROJ_RIG_BASALT, &out, &size),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_rig_write(&rig, "/tmp/rig.txt", CAMPROJ_RIG_AUTO),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("rig");
    TCase *t = tcase_create("files");
    tcase_add_test(t, kalibr_stereo_pair);
    tcase_add_test(t, kalibr_models);
    tcase_add_test(t, basalt_file);
    tcase_add_test(t, across_formats);
    tcase_add_test(t, errors_name_file_and_line);
    tcase_add_test(t, unsupported_writes);
    suite_add_tcase(s, t);
    return run_suite(s);
}
