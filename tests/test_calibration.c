/* Calibration files: OpenCV's own files and cv::FileStorage's reading of camproj's, round
 * trips between every format, malformed files and bad arguments. */
#include <locale.h>
#include <unistd.h>

#include "opencv_shim.h"
#include "test_util.h"

#ifndef CAMPROJ_SAMPLE_DATA
#define CAMPROJ_SAMPLE_DATA "/usr/share/doc/opencv-doc/examples/data"
#endif

static const camproj_calibration_format kFormats[] = {
    CAMPROJ_CALIBRATION_OPENCV_YAML, CAMPROJ_CALIBRATION_OPENCV_JSON, CAMPROJ_CALIBRATION_ROS_YAML,
    CAMPROJ_CALIBRATION_COLMAP_TEXT};

static char *temp_path(const char *name)
{
    static char path[256];
    snprintf(path, sizeof path, "%s/camproj_test_calibration_%d_%s",
             getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp", (int)getpid(), name);
    return path;
}

/* The calibrations every format is tried with: each lens model and coefficient count,
 * with and without views, a board, ROS's matrices and a name. cx, cy lie in [256, 511)
 * so that COLMAP's half-pixel shift is exact. */
static camproj_calibration sample_calibration(int which, test_rng *r)
{
    camproj_calibration c = camproj_calibration_empty();
    double fx = rng_uniform(r, 400, 1200);
    double fy = which % 3 == 0 ? fx : rng_uniform(r, 400, 1200);
    double skew = which == 6 ? 0.75 : 0.0;
    CK_OK(camproj_intrinsics_from_pixels(fx, fy, skew, rng_uniform(r, 300, 400),
                                         rng_uniform(r, 260, 300), &c.intrinsics));
    static const unsigned counts[] = {5, 4, 8, 12, 14, 0, 5, 4, 1, 2};
    double k[14];
    if (which == 7 || which == 9) {
        random_kannala_brandt(r, k);
        if (which == 9) /* COLMAP RADIAL_FISHEYE */
            k[2] = k[3] = 0.0;
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_KANNALA_BRANDT, k, 4, &c.distortion));
    } else if (which == 8) { /* COLMAP SIMPLE_RADIAL */
        double k1[4] = {rng_uniform(r, -0.2, 0.2), 0, 0, 0};
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, k1, 4, &c.distortion));
    } else if (counts[which]) {
        random_brown_conrady(r, counts[which], k);
        CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, k, counts[which],
                                      &c.distortion));
    }
    c.image_width = 640 + 2 * (uint32_t)which;
    c.image_height = 480;
    if (which % 2 == 0) {
        c.view_count = 3 + (size_t)which;
        c.views = calloc(c.view_count, sizeof *c.views);
        for (size_t i = 0; i < c.view_count; i++) {
            c.views[i].rvec = rng_rvec(r, 2.0);
            c.views[i].tvec =
                (camproj_vec3){rng_uniform(r, -1, 1), rng_uniform(r, -1, 1), rng_uniform(r, 1, 5)};
        }
        c.board_width = 9;
        c.board_height = 6;
        c.square_size = 0.025;
    }
    if (which == 1 || which == 7) {
        c.has_rectification = 1;
        camproj_mat3 rot;
        CK_OK(camproj_rotation_from_rvec(rng_rvec(r, 0.1), &rot));
        c.rectification = rot;
        c.has_projection = 1;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 4; j++)
                c.projection.m[i][j] = (i == j) ? fx : (j == 3 && i == 0) ? -42.5 : 0.0;
        c.projection.m[2][2] = 1.0;
        snprintf(c.camera_name, sizeof c.camera_name, "left \"narrow\" \\ stereo");
    }
    return c;
}
#define SAMPLE_COUNT 10

/* Whether `format` can hold `c` exactly (see camproj/calibration.h). */
static int representable(const camproj_calibration *c, camproj_calibration_format format)
{
    const camproj_distortion *d = &c->distortion;
    int extra_terms = d->model == CAMPROJ_DISTORTION_BROWN_CONRADY && d->count > 8;
    if (format == CAMPROJ_CALIBRATION_COLMAP_TEXT)
        return c->intrinsics.skew == 0.0 && !extra_terms;
    if (format == CAMPROJ_CALIBRATION_ROS_YAML)
        return !extra_terms;
    return 1;
}

static int all_zero(const double *v, unsigned n)
{
    for (unsigned i = 0; i < n; i++)
        if (v[i] != 0.0)
            return 0;
    return 1;
}

/* Coefficient i of a distortion, 0 past its count (a padded count is the same lens). */
static double coeff(const camproj_distortion *d, unsigned i)
{
    return i < d->count ? d->coeffs[i] : 0.0;
}

static void assert_same(const camproj_calibration *a, const camproj_calibration *b,
                        camproj_calibration_format format)
{
    const char *f = camproj_calibration_format_name(format);
    ck_assert_msg(a->intrinsics.fx == b->intrinsics.fx && a->intrinsics.fy == b->intrinsics.fy &&
                      a->intrinsics.cx == b->intrinsics.cx &&
                      a->intrinsics.cy == b->intrinsics.cy &&
                      a->intrinsics.skew == b->intrinsics.skew,
                  "%s: intrinsics changed (fx %.17g -> %.17g, cx %.17g -> %.17g)", f,
                  a->intrinsics.fx, b->intrinsics.fx, a->intrinsics.cx, b->intrinsics.cx);
    ck_assert_uint_eq(a->image_width, b->image_width);
    ck_assert_uint_eq(a->image_height, b->image_height);
    int a_none = a->distortion.model == CAMPROJ_DISTORTION_NONE;
    int b_zero = b->distortion.model == CAMPROJ_DISTORTION_NONE ||
                 (b->distortion.model == CAMPROJ_DISTORTION_BROWN_CONRADY &&
                  all_zero(b->distortion.coeffs, b->distortion.count));
    if (a_none)
        ck_assert_msg(b_zero, "%s: no distortion became a lens", f);
    else
        ck_assert_int_eq(a->distortion.model, b->distortion.model);
    for (unsigned i = 0; i < CAMPROJ_MAX_DISTORTION_COEFFS; i++)
        ck_assert_msg(coeff(&a->distortion, i) == coeff(&b->distortion, i),
                      "%s: coefficient %u changed: %.17g -> %.17g", f, i, coeff(&a->distortion, i),
                      coeff(&b->distortion, i));
    int opencv =
        format == CAMPROJ_CALIBRATION_OPENCV_YAML || format == CAMPROJ_CALIBRATION_OPENCV_JSON;
    if (opencv) {
        ck_assert_uint_eq(a->view_count, b->view_count);
        for (size_t i = 0; i < a->view_count; i++)
            ck_assert(memcmp(&a->views[i], &b->views[i], sizeof a->views[i]) == 0);
        ck_assert_uint_eq(a->board_width, b->board_width);
        ck_assert_uint_eq(a->board_height, b->board_height);
        ck_assert(a->square_size == b->square_size);
    }
    if (opencv || format == CAMPROJ_CALIBRATION_ROS_YAML) {
        ck_assert_str_eq(a->camera_name, b->camera_name);
        ck_assert(memcmp(&a->rectification, &b->rectification, sizeof a->rectification) == 0);
        if (a->has_projection)
            ck_assert(memcmp(&a->projection, &b->projection, sizeof a->projection) == 0);
    }
}

START_TEST(opencv_sample_file_matches_filestorage)
{
    const char *path = CAMPROJ_SAMPLE_DATA "/left_intrinsics.yml";
    shim_calibration cv;
    if (!shim_filestorage_read(path, &cv)) {
        TEST_SAMPLE_MISSING("%s is missing (install opencv-doc)", path);
    }
    camproj_calibration c = camproj_calibration_empty();
    CK_OK(camproj_calibration_read(path, CAMPROJ_CALIBRATION_AUTO, &c));
    double k[9];
    camproj_mat3 km;
    CK_OK(camproj_intrinsics_to_matrix(&c.intrinsics, &km));
    mat3_to_array(&km, k);
    for (int i = 0; i < 9; i++)
        ck_assert(k[i] == cv.K[i]);
    ck_assert_int_eq(c.distortion.model, CAMPROJ_DISTORTION_BROWN_CONRADY);
    ck_assert_uint_eq(c.distortion.count, (unsigned)cv.ndist);
    for (int i = 0; i < cv.ndist; i++)
        ck_assert(c.distortion.coeffs[i] == cv.dist[i]);
    ck_assert_uint_eq(c.image_width, (unsigned)cv.width);
    ck_assert_uint_eq(c.image_height, (unsigned)cv.height);
    ck_assert_uint_eq(c.view_count, (size_t)cv.nviews);
    for (int i = 0; i < cv.nviews; i++) {
        const camproj_calibration_view *v = &c.views[i];
        double row[6] = {v->rvec.x, v->rvec.y, v->rvec.z, v->tvec.x, v->tvec.y, v->tvec.z};
        ck_assert(memcmp(row, cv.views[i], sizeof row) == 0);
    }
    ck_assert_uint_eq(c.board_width, 9);
    ck_assert_uint_eq(c.board_height, 6);
    ck_assert(c.square_size == 2.5000000372529030e-02);
    fprintf(stderr, "  %s: %zu views, identical to cv::FileStorage\n", path, c.view_count);
    camproj_calibration_clear(&c);
}
END_TEST

START_TEST(round_trip_every_format)
{
    test_rng r = {77};
    int trips = 0;
    for (int which = 0; which < SAMPLE_COUNT; which++) {
        camproj_calibration c = sample_calibration(which, &r);
        for (size_t f = 0; f < sizeof kFormats / sizeof kFormats[0]; f++) {
            char *text = NULL;
            size_t size = 0;
            camproj_status s = camproj_calibration_write_memory(&c, kFormats[f], &text, &size);
            if (!representable(&c, kFormats[f])) {
                ck_assert_msg(
                    s == CAMPROJ_ERROR_UNSUPPORTED, "sample %d, %s: expected UNSUPPORTED, got %s",
                    which, camproj_calibration_format_name(kFormats[f]), camproj_status_string(s));
                ck_assert_ptr_null(text);
                continue;
            }
            CK_OK(s);
            ck_assert_uint_eq(strlen(text), size);
            /* Once with the format named, once recognised from the content. */
            for (int automatic = 0; automatic < 2; automatic++) {
                camproj_calibration back = camproj_calibration_empty();
                camproj_status rs = camproj_calibration_read_memory(
                    text, size, "trip", automatic ? CAMPROJ_CALIBRATION_AUTO : kFormats[f], &back);
                ck_assert_msg(rs == CAMPROJ_OK, "sample %d, %s: %s\n%s", which,
                              camproj_calibration_format_name(kFormats[f]),
                              camproj_last_error_message(), text);
                assert_same(&c, &back, kFormats[f]);
                camproj_calibration_clear(&back);
                trips++;
            }
            /* And through a file, by extension. */
            if (kFormats[f] != CAMPROJ_CALIBRATION_ROS_YAML) {
                const char *ext = kFormats[f] == CAMPROJ_CALIBRATION_OPENCV_YAML   ? "a.yml"
                                  : kFormats[f] == CAMPROJ_CALIBRATION_OPENCV_JSON ? "a.json"
                                                                                   : "cameras.txt";
                char *path = temp_path(ext);
                CK_OK(camproj_calibration_write(&c, path, CAMPROJ_CALIBRATION_AUTO));
                camproj_calibration back = camproj_calibration_empty();
                CK_OK(camproj_calibration_read(path, CAMPROJ_CALIBRATION_AUTO, &back));
                assert_same(&c, &back, kFormats[f]);
                camproj_calibration_clear(&back);
                unlink(path);
            }
            camproj_free(text);
        }
        camproj_calibration_clear(&c);
    }
    fprintf(stderr, "  %d round trips, every value bit for bit\n", trips);
}
END_TEST

/* What camproj writes, cv::FileStorage reads to the same bits, and the reverse. */
START_TEST(filestorage_reads_camproj_and_back)
{
    test_rng r = {5};
    const char *exts[] = {"k.yml", "k.json"};
    for (int which = 0; which < 8; which += 7) { /* Brown-Conrady with views; fisheye */
        camproj_calibration c = sample_calibration(which, &r);
        for (int e = 0; e < 2; e++) {
            char *path = temp_path(exts[e]);
            CK_OK(camproj_calibration_write(&c, path, CAMPROJ_CALIBRATION_AUTO));
            shim_calibration cv;
            ck_assert_msg(shim_filestorage_read(path, &cv), "cv::FileStorage cannot read %s", path);
            ck_assert(cv.K[0] == c.intrinsics.fx && cv.K[2] == c.intrinsics.cx &&
                      cv.K[4] == c.intrinsics.fy && cv.K[5] == c.intrinsics.cy && cv.K[8] == 1.0);
            ck_assert_int_eq(cv.ndist, (int)c.distortion.count);
            for (int i = 0; i < cv.ndist; i++)
                ck_assert(cv.dist[i] == c.distortion.coeffs[i]);
            ck_assert_int_eq(cv.fisheye_model,
                             c.distortion.model == CAMPROJ_DISTORTION_KANNALA_BRANDT);
            ck_assert_int_eq(cv.nviews, (int)c.view_count);
            for (int i = 0; i < cv.nviews; i++)
                ck_assert(cv.views[i][0] == c.views[i].rvec.x &&
                          cv.views[i][5] == c.views[i].tvec.z);
            ck_assert_int_eq(cv.width, (int)c.image_width);

            /* cv::FileStorage writes, camproj reads. */
            shim_filestorage_write(path, &cv);
            camproj_calibration back = camproj_calibration_empty();
            CK_OK(camproj_calibration_read(path, CAMPROJ_CALIBRATION_AUTO, &back));
            ck_assert(back.intrinsics.fx == c.intrinsics.fx &&
                      back.intrinsics.cy == c.intrinsics.cy);
            ck_assert_int_eq(back.distortion.model, c.distortion.model);
            for (unsigned i = 0; i < c.distortion.count; i++)
                ck_assert(back.distortion.coeffs[i] == c.distortion.coeffs[i]);
            ck_assert_uint_eq(back.view_count, c.view_count);
            for (size_t i = 0; i < c.view_count; i++)
                ck_assert(memcmp(&back.views[i], &c.views[i], sizeof c.views[i]) == 0);
            camproj_calibration_clear(&back);
            unlink(path);
        }
        camproj_calibration_clear(&c);
    }
}
END_TEST

/* A ROS file as camera_calibration_parsers writes it, and COLMAP lines of every model. */
START_TEST(ros_and_colmap_files)
{
    const char *ros =
        "image_width: 1280\nimage_height: 720\ncamera_name: narrow_stereo/left\n"
        "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [700.5, 0, 640.25, 0, 701, 360.75, 0, 0, "
        "1]\n"
        "distortion_model: equidistant\ndistortion_coefficients:\n  rows: 1\n  cols: 4\n"
        "  data: [0.1, -0.02, 0.003, -0.0004]\n"
        "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
        "projection_matrix:\n  rows: 3\n  cols: 4\n  data: [700, 0, 640, 0, 0, 700, 360, 0, 0, 0, "
        "1, 0]\n";
    camproj_calibration c = camproj_calibration_empty();
    CK_OK(camproj_calibration_read_memory(ros, strlen(ros), "left.yaml", CAMPROJ_CALIBRATION_AUTO,
                                          &c));
    ck_assert_str_eq(c.camera_name, "narrow_stereo/left");
    ck_assert_int_eq(c.distortion.model, CAMPROJ_DISTORTION_KANNALA_BRANDT);
    ck_assert(c.distortion.coeffs[3] == -0.0004 && c.intrinsics.cx == 640.25);
    ck_assert(c.has_projection && c.projection.m[1][2] == 360.0);
    camproj_calibration_clear(&c);

    static const struct {
        const char *line;
        camproj_distortion_model model;
        double fy, cx, k1, k2;
    } colmap[] = {
        {"1 SIMPLE_PINHOLE 640 480 500 320.5 240.5", CAMPROJ_DISTORTION_NONE, 500, 320, 0, 0},
        {"2 PINHOLE 640 480 500 510 320.5 240.5", CAMPROJ_DISTORTION_NONE, 510, 320, 0, 0},
        {"3 SIMPLE_RADIAL 640 480 500 320.5 240.5 0.1", CAMPROJ_DISTORTION_BROWN_CONRADY, 500, 320,
         0.1, 0},
        {"4 RADIAL 640 480 500 320.5 240.5 0.1 -0.05", CAMPROJ_DISTORTION_BROWN_CONRADY, 500, 320,
         0.1, -0.05},
        {"5 OPENCV 640 480 500 510 320.5 240.5 0.1 -0.05 0.001 0.002",
         CAMPROJ_DISTORTION_BROWN_CONRADY, 510, 320, 0.1, -0.05},
        {"6 FULL_OPENCV 640 480 500 510 320.5 240.5 0.1 -0.05 0.001 0.002 0.01 0.02 0.03 0.04",
         CAMPROJ_DISTORTION_BROWN_CONRADY, 510, 320, 0.1, -0.05},
        {"7 SIMPLE_RADIAL_FISHEYE 640 480 500 320.5 240.5 0.1", CAMPROJ_DISTORTION_KANNALA_BRANDT,
         500, 320, 0.1, 0},
        {"8 RADIAL_FISHEYE 640 480 500 320.5 240.5 0.1 -0.05", CAMPROJ_DISTORTION_KANNALA_BRANDT,
         500, 320, 0.1, -0.05},
        {"9 OPENCV_FISHEYE 640 480 500 510 320.5 240.5 0.1 -0.05 0.01 0.002",
         CAMPROJ_DISTORTION_KANNALA_BRANDT, 510, 320, 0.1, -0.05},
    };
    for (size_t i = 0; i < sizeof colmap / sizeof colmap[0]; i++) {
        char text[256];
        snprintf(text, sizeof text,
                 "# Camera list\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n%s\n",
                 colmap[i].line);
        CK_OK(camproj_calibration_read_memory(text, strlen(text), "cameras.txt",
                                              CAMPROJ_CALIBRATION_AUTO, &c));
        ck_assert_uint_eq(c.camera_id, i + 1);
        ck_assert_int_eq(c.distortion.model, colmap[i].model);
        ck_assert(c.intrinsics.fx == 500 && c.intrinsics.fy == colmap[i].fy);
        ck_assert(c.intrinsics.cx == colmap[i].cx && c.intrinsics.cy == 240.0);
        ck_assert(coeff(&c.distortion, 0) == colmap[i].k1 &&
                  coeff(&c.distortion, 1) == colmap[i].k2);
        ck_assert_uint_eq(c.image_width, 640);
        /* Written back, the same line (the smallest model that holds the camera). */
        char *out = NULL;
        size_t size = 0;
        CK_OK(camproj_calibration_write_memory(&c, CAMPROJ_CALIBRATION_COLMAP_TEXT, &out, &size));
        char model[32] = {0};
        const char *start = strchr(colmap[i].line, ' ') + 1;
        memcpy(model, start, (size_t)(strchr(start, ' ') - start));
        strcat(model, " 640 480 ");
        ck_assert_msg(strstr(out, model) != NULL, "wrote %s for %s", out, colmap[i].line);
        camproj_free(out);
        camproj_calibration_clear(&c);
    }
    /* COLMAP's wide-angle models: every parameter in camproj's order, written back as the
     * same model and read again to the same bits. */
    static const struct {
        const char *line;
        camproj_distortion_model model;
        unsigned count;
    } wide[] = {
        {"1 FOV 640 480 500 510 320.5 240.5 0.9", CAMPROJ_DISTORTION_FOV, 1},
        {"2 THIN_PRISM_FISHEYE 640 480 500 510 320.5 240.5 0.01 -0.002 0.0003 -0.0002 0.0004 "
         "-3e-05 0.0002 -0.0001",
         CAMPROJ_DISTORTION_THIN_PRISM_FISHEYE, 8},
        {"3 RAD_TAN_THIN_PRISM_FISHEYE 640 480 500 510 320.5 240.5 0.02 -0.004 0.001 -0.0002 "
         "3e-05 -2e-06 0.0004 -0.0003 0.0002 -1e-05 -0.0001 2e-05",
         CAMPROJ_DISTORTION_FISHEYE624, 12},
    };
    for (size_t i = 0; i < sizeof wide / sizeof wide[0]; i++) {
        CK_OK(camproj_calibration_read_memory(wide[i].line, strlen(wide[i].line), "cameras.txt",
                                              CAMPROJ_CALIBRATION_AUTO, &c));
        ck_assert_int_eq(c.distortion.model, wide[i].model);
        ck_assert_uint_eq(c.distortion.count, wide[i].count);
        const char *p = wide[i].line;
        for (int skip = 0; skip < 8; skip++)
            p = strchr(p, ' ') + 1;
        for (unsigned k = 0; k < wide[i].count; k++) {
            char *next;
            ck_assert(c.distortion.coeffs[k] == strtod(p, &next));
            p = next;
        }
        char *out = NULL;
        size_t size = 0;
        CK_OK(camproj_calibration_write_memory(&c, CAMPROJ_CALIBRATION_COLMAP_TEXT, &out, &size));
        char model[40] = {0};
        const char *start = strchr(wide[i].line, ' ') + 1;
        memcpy(model, start, (size_t)(strchr(start, ' ') - start) + 1);
        ck_assert_msg(strstr(out, model) != NULL, "wrote %s for %s", out, wide[i].line);
        camproj_calibration again = camproj_calibration_empty();
        CK_OK(camproj_calibration_read_memory(out, size, "cameras.txt", CAMPROJ_CALIBRATION_AUTO,
                                              &again));
        ck_assert_int_eq(again.distortion.model, c.distortion.model);
        ck_assert_mem_eq(again.distortion.coeffs, c.distortion.coeffs, sizeof c.distortion.coeffs);
        ck_assert_mem_eq(&again.intrinsics, &c.intrinsics, sizeof c.intrinsics);
        camproj_calibration_clear(&again);
        camproj_free(out);
        /* OpenCV's files and ROS camera_info have no such lenses. */
        CK_STATUS(camproj_calibration_write_memory(&c, CAMPROJ_CALIBRATION_OPENCV_YAML, &out,
                                                   &size),
                  CAMPROJ_ERROR_UNSUPPORTED);
        CK_STATUS(camproj_calibration_write_memory(&c, CAMPROJ_CALIBRATION_ROS_YAML, &out, &size),
                  CAMPROJ_ERROR_UNSUPPORTED);
        camproj_calibration_clear(&c);
    }
    /* omega = 0 is COLMAP's pinhole limit. */
    const char *flat = "1 FOV 640 480 500 500 320.5 240.5 0";
    CK_OK(camproj_calibration_read_memory(flat, strlen(flat), "cameras.txt",
                                          CAMPROJ_CALIBRATION_AUTO, &c));
    ck_assert_int_eq(c.distortion.model, CAMPROJ_DISTORTION_NONE);
    camproj_calibration_clear(&c);
    /* A lens COLMAP has no model for. */
    c = camproj_calibration_empty();
    c.image_width = 640, c.image_height = 480;
    CK_OK(camproj_intrinsics_from_pixels(500, 500, 0, 320, 240, &c.intrinsics));
    const double ds[2] = {-0.2, 0.59};
    CK_OK(camproj_distortion_init(CAMPROJ_DISTORTION_DOUBLE_SPHERE, ds, 2, &c.distortion));
    char *out = NULL;
    size_t size = 0;
    CK_STATUS(camproj_calibration_write_memory(&c, CAMPROJ_CALIBRATION_COLMAP_TEXT, &out, &size),
              CAMPROJ_ERROR_UNSUPPORTED);
    ck_assert_ptr_nonnull(strstr(camproj_last_error_message(), "COLMAP has no camera for the lens double_sphere (it holds none, brown_conrady, kannala_brandt, fov, fisheye624, thin_prism_fisheye)"));
    ck_assert_ptr_null(out);
}
END_TEST

START_TEST(malformed_files_name_file_and_line)
{
    static const struct {
        const char *text;
        camproj_status status;
        const char *message; /* a substring of the expected message */
    } cases[] = {
        {"", CAMPROJ_ERROR_PARSE, "bad.yml:1: the file holds no document"},
        {"%YAML:1.0\n---\nimage_width: 640\n", CAMPROJ_ERROR_PARSE,
         "bad.yml:3: expected a camera_matrix"},
        {"%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
         "   data: [ 1, 0, 2, 0, 1, 2, 0, 0 ]\n",
         CAMPROJ_ERROR_PARSE, "bad.yml:7: camera_matrix: expected 9 numbers (3 x 3), found 8"},
        {"camera_matrix: [1, 0, 2, 0, 1, 2, 0, 0, 1]\ndistortion_coefficients: [0.1, 0.2]\n",
         CAMPROJ_ERROR_PARSE,
         "bad.yml:2: distortion_coefficients: 2 values; Brown-Conrady (OpenCV's model) takes 4, "
         "5, 8, 12 or 14"},
        /* Counts between OpenCV's are errors, not padded with zeros. */
        {"camera_matrix: [1, 0, 2, 0, 1, 2, 0, 0, 1]\n\ndistortion_coefficients: [0.1, 0.2, 0, 0, "
         "0.01, 0.02]\n",
         CAMPROJ_ERROR_PARSE, "bad.yml:3: distortion_coefficients: 6 values; Brown-Conrady"},
        {"camera_matrix: [1, 0, 2, 0, 1, 2, 0, 0, 1]\ndistortion_coefficients: [0, 0, 0, 0, 0, 0, "
         "0, 0, 0, 0, 0, 0, 0]\n",
         CAMPROJ_ERROR_PARSE, "bad.yml:2: distortion_coefficients: 13 values"},
        {"camera_matrix: [1, 0, 2, 0, 1, 2, 0, 0, 1]\ndistortion_coefficients: [0, 0, 0, 0, 0, 0, "
         "0, 0, 0, 0, 0, 0, 0, 0, 0]\n",
         CAMPROJ_ERROR_PARSE, "bad.yml:2: distortion_coefficients: 15 values"},
        {"camera_matrix: [1, 0, 2, 0, 1, 2, 0, 0, 1]\nfisheye_model: 1\ndistortion_coefficients: "
         "[0.1, 0.2, 0.3]\n",
         CAMPROJ_ERROR_PARSE,
         "bad.yml:3: distortion_coefficients: 3 values; the fisheye model takes 4"},
        {"camera_matrix: [1, 0, 2, 0, 1, 2, 0, 0, 1]\ndistortion_coefficients: [0.1, x, 0, 0]\n",
         CAMPROJ_ERROR_PARSE,
         "bad.yml:2: distortion_coefficients: expected a finite number, found \"x\""},
        {"camera_matrix: [1, 0, 2, 0, 1, 2, 0, 1, 1]\n", CAMPROJ_ERROR_PARSE,
         "bad.yml:1: camera_matrix: expected [fx s cx; 0 fy cy; 0 0 1]"},
        {"camera_matrix: [0, 0, 2, 0, 1, 2, 0, 0, 1]\n", CAMPROJ_ERROR_PARSE,
         "bad.yml:1: camera_matrix:"},
        {"camera_matrix: [1, 0, 2, 0, 1, 2, 0, 0, 1]\nimage_width: -4\nimage_height: 3\n",
         CAMPROJ_ERROR_PARSE, "bad.yml:2: image_width: expected an integer"},
        {"camera_matrix: [1, 0, 2, 0, 1, 2, 0, 0, 1]\nextrinsic_parameters: [1, 2, 3, 4, 5]\n",
         CAMPROJ_ERROR_PARSE,
         "bad.yml:2: extrinsic_parameters (rvec | tvec rows): expected rows of 6"},
        {"camera_matrix: [1, 0, 2, 0, 1, 2, 0, 0, 1\n", CAMPROJ_ERROR_PARSE, "bad.yml:2:"},
        {"a: &x [1, 2]\nb: *x\n", CAMPROJ_ERROR_PARSE, "bad.yml:2: YAML aliases are not supported"},
        {"- 1\n- 2\n", CAMPROJ_ERROR_PARSE, "bad.yml:1: expected a mapping"},
        {"{\"camera_matrix\": {\"rows\": 3, \"cols\": 3, \"data\": [1, 0, 2, 0, 1, 2, 0, 0, 1]},\n"
         " \"fisheye_model\": 1,\n \"distortion_coefficients\": [0.1, 0.2, 0.3, 0.4, 0.5]}\n",
         CAMPROJ_ERROR_PARSE,
         "bad.yml:3: distortion_coefficients: 5 values; the fisheye model takes 4"},
        {"image_width: 640\nimage_height: 480\ncamera_name: c\ncamera_matrix: {rows: 3, cols: 3, "
         "data: [1, 0, 2, 0, 1, 2, 0, 0, 1]}\n"
         "distortion_model: kb\ndistortion_coefficients: {rows: 1, cols: 4, data: [0, 0, 0, 0]}\n",
         CAMPROJ_ERROR_PARSE,
         "bad.yml:5: distortion_model: expected plumb_bob, rational_polynomial or equidistant"},
        {"image_width: 640\nimage_height: 480\ncamera_name: c\ncamera_matrix: {rows: 3, cols: 3, "
         "data: [1, 0, 2, 0, 1, 2, 0, 0, 1]}\n"
         "distortion_model: plumb_bob\ndistortion_coefficients: {rows: 1, cols: 4, data: [0, 0, 0, "
         "0]}\n",
         CAMPROJ_ERROR_PARSE,
         "bad.yml:6: distortion_coefficients: distortion_model plumb_bob expects 5 values"},
        {"# cameras\n\n1 OPENCV 640 480 500 500 320 240 0.1\n", CAMPROJ_ERROR_PARSE,
         "bad.yml:3: OPENCV: expected 8 parameters (fx, fy, cx, cy, k1, k2, p1, p2), found 5"},
        {"1 PINHOLE 640 0 500 500 320 240\n", CAMPROJ_ERROR_PARSE,
         "bad.yml:1: WIDTH HEIGHT: expected two integers > 0"},
        {"1 PINHOLE 640 480 500 500 320 nan\n", CAMPROJ_ERROR_PARSE,
         "bad.yml:1: PINHOLE: parameter 4: expected a finite number"},
        {"1 SPHERE 640 480 500\n", CAMPROJ_ERROR_PARSE,
         "bad.yml:1: MODEL: expected SIMPLE_PINHOLE"},
        {"1 FOV 640 480 500 500 320 240 -0.9\n", CAMPROJ_ERROR_PARSE,
         "bad.yml:1: distortion_coefficients: distortion.coeffs[0] = -0.9: w must lie in (0, pi)"},
        {"1 THIN_PRISM_FISHEYE 640 480 500 500 320 240 0.1 0.2\n", CAMPROJ_ERROR_PARSE,
         "bad.yml:1: THIN_PRISM_FISHEYE: expected 12 parameters (fx, fy, cx, cy, k1, k2, p1, p2, "
         "k3, k4, sx1, sy1), found 6"},
        {"# only comments\n", CAMPROJ_ERROR_PARSE, "the file holds no document"},
        /* One key twice: readers disagree on which wins (PyYAML and OpenCV keep the last). */
        {"camera_matrix: [1, 0, 2, 0, 1, 2, 0, 0, 1]\nimage_width: 640\nimage_width: 320\n",
         CAMPROJ_ERROR_PARSE,
         "bad.yml:3: the key \"image_width\" appears twice in one mapping (also at line 2)"},
        {"{\"camera_matrix\": {\"rows\": 3, \"cols\": 3,\n \"rows\": 3, \"data\": [1, 0, 2, 0, 1, "
         "2, 0, 0, 1]}}",
         CAMPROJ_ERROR_PARSE, "bad.yml:2: the key \"rows\" appears twice"},
        {"image_width: 640\nimage_height: 480\ncamera_name: c\ncamera_matrix: {rows: 3, cols: 3, "
         "data: [1, 0, 2, 0, 1, 2, 0, 0, 1]}\ndistortion_model: plumb_bob\n"
         "distortion_model: equidistant\n",
         CAMPROJ_ERROR_PARSE, "bad.yml:6: the key \"distortion_model\" appears twice"},
        /* Text after the document, and a second document. */
        {"{\"camera_matrix\": [1, 0, 2, 0, 1, 2, 0, 0, 1]}\ngarbage\n", CAMPROJ_ERROR_PARSE,
         "bad.yml:"},
        {"{\"camera_matrix\": [1, 0, 2, 0, 1, 2, 0, 0, 1]}garbage", CAMPROJ_ERROR_PARSE,
         "bad.yml:1:"},
        {"camera_matrix: [1, 0, 2, 0, 1, 2, 0, 0, 1]\n---\ncamera_matrix: [2, 0, 2, 0, 2, 2, 0, 0, "
         "1]\n",
         CAMPROJ_ERROR_PARSE, "bad.yml:2: text after the end of the document"},
        /* A NUL inside a name: "distortion_model\0x" is not distortion_model. */
        {"{\"camera_matrix\": [1, 0, 2, 0, 1, 2, 0, 0, 1],\n \"image_width\\u0000x\": 640}",
         CAMPROJ_ERROR_PARSE, "bad.yml:2: a NUL character inside \"image_width\""},
        {"camera_matrix: [1, 0, 2, 0, 1, 2, 0, 0, 1]\ndistortion_model: \"plumb_bob\\0\"\n",
         CAMPROJ_ERROR_PARSE, "bad.yml:2: a NUL character inside \"plumb_bob\""},
        {"%YAML:1.0\n---\ncamera_matrix: [1, 0, 2, 0, 1, 2, 0, 0, 1]\nboard_width: 100000\n"
         "board_height: 100000\n",
         CAMPROJ_ERROR_PARSE,
         "bad.yml:5: board_width x board_height: 100000 x 100000 = 10000000000 inner corners"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        camproj_calibration c = camproj_calibration_empty();
        /* COLMAP files come by name or content; the rest are recognised from the content. */
        camproj_status s = camproj_calibration_read_memory(cases[i].text, strlen(cases[i].text),
                                                           "bad.yml", CAMPROJ_CALIBRATION_AUTO, &c);
        ck_assert_msg(s == cases[i].status, "case %zu: %s, expected %s (%s)", i,
                      camproj_status_string(s), camproj_status_string(cases[i].status),
                      camproj_last_error_message());
        ck_assert_msg(strstr(camproj_last_error_message(), cases[i].message) != NULL,
                      "case %zu: message \"%s\" lacks \"%s\"", i, camproj_last_error_message(),
                      cases[i].message);
        ck_assert_uint_eq(c.view_count, 0);
        ck_assert_ptr_null(c.views);
    }
    /* Deep nesting is refused, not recursed into. */
    char deep[400];
    memset(deep, '[', 300);
    deep[300] = '\0';
    camproj_calibration c = camproj_calibration_empty();
    CK_STATUS(camproj_calibration_read_memory(deep, 300, "deep.json", CAMPROJ_CALIBRATION_AUTO, &c),
              CAMPROJ_ERROR_PARSE);
    ck_assert_ptr_nonnull(strstr(camproj_last_error_message(), "nested deeper than 64"));
}
END_TEST

START_TEST(bad_arguments_and_io_errors)
{
    camproj_calibration c = camproj_calibration_empty();
    CK_STATUS(camproj_calibration_read(NULL, CAMPROJ_CALIBRATION_AUTO, &c),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_calibration_read("x.yml", CAMPROJ_CALIBRATION_AUTO, NULL),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_calibration_read("/nonexistent/left.yml", CAMPROJ_CALIBRATION_AUTO, &c),
              CAMPROJ_ERROR_IO);
    ck_assert_ptr_nonnull(
        strstr(camproj_last_error_message(), "/nonexistent/left.yml: cannot open"));
    CK_STATUS(camproj_calibration_read_memory(NULL, 4, NULL, CAMPROJ_CALIBRATION_AUTO, &c),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_calibration_read_memory("", 0, NULL, (camproj_calibration_format)9, &c),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_calibration_read_memory("", (size_t)CAMPROJ_CALIBRATION_MAX_FILE_BYTES + 1,
                                              "big", CAMPROJ_CALIBRATION_AUTO, &c),
              CAMPROJ_ERROR_PARSE);

    test_rng r = {9};
    camproj_calibration good = sample_calibration(0, &r);
    char *text = (char *)1;
    size_t size = 1;
    CK_STATUS(camproj_calibration_write_memory(&good, CAMPROJ_CALIBRATION_AUTO, &text, &size),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_ptr_null(text);
    CK_STATUS(camproj_calibration_write(&good, temp_path("noext"), CAMPROJ_CALIBRATION_AUTO),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_calibration_write(&good, "/nonexistent/dir/a.yml", CAMPROJ_CALIBRATION_AUTO),
              CAMPROJ_ERROR_IO);
    CK_STATUS(camproj_calibration_write(NULL, "a.yml", CAMPROJ_CALIBRATION_AUTO),
              CAMPROJ_ERROR_INVALID_ARGUMENT);

    camproj_calibration bad = good;
    bad.intrinsics.fx = 0.0;
    CK_STATUS(camproj_calibration_write_memory(&bad, CAMPROJ_CALIBRATION_OPENCV_YAML, &text, &size),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    bad = good;
    bad.views[1].tvec.y = NAN;
    CK_STATUS(camproj_calibration_write_memory(&bad, CAMPROJ_CALIBRATION_OPENCV_YAML, &text, &size),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    good.views[1].tvec.y = 0.5;
    bad = good;
    bad.intrinsics.skew = 1.0;
    CK_STATUS(camproj_calibration_write_memory(&bad, CAMPROJ_CALIBRATION_COLMAP_TEXT, &text, &size),
              CAMPROJ_ERROR_UNSUPPORTED);
    ck_assert_ptr_nonnull(strstr(camproj_last_error_message(), "skew"));

    camproj_camera cam;
    CK_OK(camproj_calibration_get_camera(&good, 2, &cam));
    CK_STATUS(camproj_calibration_get_camera(&good, good.view_count, &cam),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    camproj_calibration_clear(&good);
    camproj_calibration_clear(NULL);

    camproj_calibration_format f = CAMPROJ_CALIBRATION_AUTO;
    ck_assert(camproj_calibration_format_parse("ros", &f) && f == CAMPROJ_CALIBRATION_ROS_YAML);
    ck_assert(!camproj_calibration_format_parse("xml", &f) && f == CAMPROJ_CALIBRATION_ROS_YAML);
    ck_assert_int_eq(camproj_calibration_format_from_path("a/b.c/cameras.txt"),
                     CAMPROJ_CALIBRATION_COLMAP_TEXT);
    ck_assert_int_eq(camproj_calibration_format_from_path("a.yaml"),
                     CAMPROJ_CALIBRATION_OPENCV_YAML);
    ck_assert_int_eq(camproj_calibration_format_from_path("a.d/file"), CAMPROJ_CALIBRATION_AUTO);
    ck_assert_str_eq(camproj_calibration_format_name((camproj_calibration_format)42), "unknown");
}
END_TEST

/* A locale whose decimal separator is a comma: an installed one, or de_DE built with
 * localedef into a private folder (LOCPATH) when the locale sources are there. */
static char built_locale_dir[64];

static const char *comma_locale(void)
{
    const char *names[] = {"de_DE.UTF-8", "fr_FR.UTF-8", "de_DE", "ru_RU.UTF-8"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        if (setlocale(LC_ALL, names[i]))
            return names[i];
    char dir[] = "/tmp/camproj_locale_XXXXXX";
    if (!mkdtemp(dir))
        return NULL;
    char command[256];
    snprintf(command, sizeof command, "localedef -i de_DE -f UTF-8 %s/de_DE.UTF-8 >/dev/null 2>&1",
             dir);
    if (system(command) != 0)
        return NULL;
    snprintf(built_locale_dir, sizeof built_locale_dir, "%s", dir);
    setenv("LOCPATH", dir, 1);
    return setlocale(LC_ALL, "de_DE.UTF-8") ? "de_DE.UTF-8 (built with localedef)" : NULL;
}

/* A process locale with a decimal comma must not change what is read or written. */
START_TEST(numbers_ignore_the_process_locale)
{
    const char *name = comma_locale();
    if (!name || localeconv()->decimal_point[0] != ',') {
        setlocale(LC_ALL, "C");
        TEST_SKIP("no locale with a decimal comma, and localedef could not build one "
                  "(install the locales package)");
    }
    char probe[16];
    snprintf(probe, sizeof probe, "%.1f", 0.5);
    ck_assert_str_eq(probe, "0,5"); /* the locale is really in force */
    test_rng r = {3};
    camproj_calibration c = sample_calibration(0, &r), back = camproj_calibration_empty();
    for (size_t f = 0; f < sizeof kFormats / sizeof kFormats[0]; f++) {
        char *text = NULL;
        size_t size = 0;
        CK_OK(camproj_calibration_write_memory(&c, kFormats[f], &text, &size));
        CK_OK(camproj_calibration_read_memory(text, size, "l", kFormats[f], &back));
        assert_same(&c, &back, kFormats[f]);
        camproj_free(text);
        camproj_calibration_clear(&back);
    }
    /* The caller's locale is left as it was. */
    ck_assert_int_eq(localeconv()->decimal_point[0], ',');
    fprintf(stderr, "  locale %s: every format read and written with '.'\n", name);
    setlocale(LC_ALL, "C");
    if (built_locale_dir[0]) {
        char command[128];
        snprintf(command, sizeof command, "rm -rf %s", built_locale_dir);
        ck_assert_int_eq(system(command), 0);
    }
    camproj_calibration_clear(&c);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("calibration");
    TCase *tc = tcase_create("files");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, opencv_sample_file_matches_filestorage);
    tcase_add_test(tc, round_trip_every_format);
    tcase_add_test(tc, filestorage_reads_camproj_and_back);
    tcase_add_test(tc, ros_and_colmap_files);
    tcase_add_test(tc, malformed_files_name_file_and_line);
    tcase_add_test(tc, bad_arguments_and_io_errors);
    tcase_add_test(tc, numbers_ignore_the_process_locale);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
