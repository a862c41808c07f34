/* Posed images (camproj/posed_images.h): COLMAP's images.txt read as COLMAP writes it
 * (comments, points lines of any content, an empty one, a file without its last points
 * line), the pose's meaning (X_c = R(q) X_w + t), round trips to the bit and the byte,
 * file:line errors, and what the writer refuses. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "camproj/camproj.h"
#include "camproj/posed_images.h"
#include "test_util.h"

/* Two images as COLMAP 3.8 writes them (its header, 2D points with -1 for unmatched). */
static const char kColmapImages[] =
    "# Image list with two lines of data per image:\n"
    "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
    "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
    "# Number of images: 2, mean observations per image: 2\n"
    "1 0.851773 0.0165051 0.503764 -0.142941 -0.737434 1.02973 3.74354 1 P1180141.JPG\n"
    "2362.39 248.498 58396 1784.7 268.254 59027 1784.7 268.254 -1\n"
    "2 0.9999999999999999 0 0 0 0.25 -0.5 2 2 sub/dir/P1180142.JPG\r\n"
    "\r\n";

START_TEST(reads_colmap_files)
{
    camproj_posed_images images = {0};
    CK_OK(camproj_posed_images_read_memory(kColmapImages, strlen(kColmapImages), "images.txt",
                                           &images));
    ck_assert_uint_eq(images.count, 2);
    const camproj_posed_image *a = &images.images[0], *b = &images.images[1];
    ck_assert_uint_eq(a->image_id, 1);
    ck_assert_uint_eq(a->camera_id, 1);
    ck_assert(a->rotation.w == 0.851773 && a->rotation.x == 0.0165051 &&
              a->rotation.y == 0.503764 && a->rotation.z == -0.142941);
    ck_assert(a->translation.x == -0.737434 && a->translation.y == 1.02973 &&
              a->translation.z == 3.74354);
    ck_assert_str_eq(a->name, "P1180141.JPG");
    ck_assert_uint_eq(b->image_id, 2);
    ck_assert_uint_eq(b->camera_id, 2);
    ck_assert_str_eq(b->name, "sub/dir/P1180142.JPG"); /* the \r is not part of the name */
    /* The pose is world -> camera: X_c = R(q) X_w + t, R as camproj_rotation_from_quaternion. */
    camproj_extrinsics e;
    CK_OK(camproj_posed_image_extrinsics(a, &e));
    camproj_mat3 r;
    CK_OK(camproj_rotation_from_quaternion(a->rotation, &r));
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            ck_assert(e.R.m[i][j] == r.m[i][j]);
    ck_assert(e.t.x == a->translation.x && e.t.z == a->translation.z);
    camproj_posed_images_clear(&images);
    ck_assert_uint_eq(images.count, 0);
    ck_assert_ptr_null(images.images);
    camproj_posed_images_clear(NULL);

    /* Comments and blank lines before the first image; no last points line. */
    const char *short_file = "# c\n\n3 1 0 0 0 0 0 0 7 a.png\n\n12 0 0 0 -1 1 2 3 7 b.png";
    CK_OK(camproj_posed_images_read_memory(short_file, strlen(short_file), NULL, &images));
    ck_assert_uint_eq(images.count, 2);
    ck_assert_str_eq(images.images[1].name, "b.png");
    ck_assert(images.images[1].rotation.z == -1);
    /* A list that holds images is refused, untouched. */
    camproj_posed_images held = images;
    CK_STATUS(camproj_posed_images_read_memory(short_file, strlen(short_file), NULL, &images),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert(images.images == held.images && images.count == 2);
    camproj_posed_images_clear(&images);
    /* An empty file and one of comments: no images, no allocation. */
    CK_OK(camproj_posed_images_read_memory("# nothing\n", 10, NULL, &images));
    ck_assert_uint_eq(images.count, 0);
    ck_assert_ptr_null(images.images);
    CK_OK(camproj_posed_images_read_memory(NULL, 0, NULL, &images));
    ck_assert_uint_eq(images.count, 0);
}
END_TEST

/* A COLMAP pose is world to camera: points projected through a camera at the image's
 * extrinsics land where X_c = R(q) X_w + t and the pinhole put them. */
START_TEST(pose_is_world_to_camera)
{
    camproj_posed_images images = {0};
    CK_OK(camproj_posed_images_read_memory(kColmapImages, strlen(kColmapImages), "images.txt",
                                           &images));
    camproj_extrinsics e;
    CK_OK(camproj_posed_image_extrinsics(&images.images[0], &e));
    camproj_intrinsics k;
    CK_OK(camproj_intrinsics_from_pixels(1000, 1000, 0, 640, 480, &k));
    camproj_camera cam;
    CK_OK(camproj_camera_init_perspective(&k, &e, NULL, 0, 0, &cam));
    const double world[3][3] = {{0, 0, 0}, {1, -0.5, 2}, {-0.3, 0.2, 0.4}};
    for (int i = 0; i < 3; i++) {
        camproj_vec2 px;
        camproj_point_status st;
        CK_OK(camproj_project_point(&cam, (camproj_vec3){world[i][0], world[i][1], world[i][2]},
                                    &px, NULL, &st));
        /* X_c = R X_w + t by hand, then the pinhole. */
        double xc[3];
        for (int r = 0; r < 3; r++)
            xc[r] = e.R.m[r][0] * world[i][0] + e.R.m[r][1] * world[i][1] +
                    e.R.m[r][2] * world[i][2] + (&e.t.x)[r];
        ck_assert(fabs(px.x - (1000 * xc[0] / xc[2] + 640)) < 1e-9);
        ck_assert(fabs(px.y - (1000 * xc[1] / xc[2] + 480)) < 1e-9);
    }
    camproj_posed_images_clear(&images);
}
END_TEST

/* Read, written and read back: the same values to the bit; written twice: the same bytes. */
START_TEST(round_trips)
{
    camproj_posed_images images = {0}, back = {0};
    CK_OK(camproj_posed_images_read_memory(kColmapImages, strlen(kColmapImages), "images.txt",
                                           &images));
    char *text = NULL, *again = NULL;
    size_t size = 0, size_again = 0;
    CK_OK(camproj_posed_images_write_memory(&images, &text, &size));
    ck_assert_uint_eq(strlen(text), size);
    CK_OK(camproj_posed_images_read_memory(text, size, "written", &back));
    ck_assert_uint_eq(back.count, images.count);
    for (size_t i = 0; i < images.count; i++) {
        const camproj_posed_image *a = &images.images[i], *b = &back.images[i];
        ck_assert(memcmp(&a->rotation, &b->rotation, sizeof a->rotation) == 0);
        ck_assert(memcmp(&a->translation, &b->translation, sizeof a->translation) == 0);
        ck_assert(a->image_id == b->image_id && a->camera_id == b->camera_id);
        ck_assert_str_eq(a->name, b->name);
    }
    CK_OK(camproj_posed_images_write_memory(&back, &again, &size_again));
    ck_assert_uint_eq(size, size_again);
    ck_assert(memcmp(text, again, size) == 0);
    /* Values that need all 17 digits, through a file. */
    camproj_posed_image one = {4000000000u,
                               3,
                               {0.1, 0.7, sqrt(1 - 0.01 - 0.49 - 0.2), sqrt(0.2)},
                               {1.0 / 3.0, -2e-300, 6.02214076e23},
                               "x.jpg"};
    const camproj_posed_images list = {1, &one};
    char path[] = "/tmp/camproj-images-XXXXXX";
    int fd = mkstemp(path);
    ck_assert_int_ge(fd, 0);
    close(fd);
    CK_OK(camproj_posed_images_write(&list, path));
    camproj_posed_images_clear(&back);
    CK_OK(camproj_posed_images_read(path, &back));
    remove(path);
    ck_assert_uint_eq(back.count, 1);
    ck_assert(memcmp(&back.images[0].rotation, &one.rotation, sizeof one.rotation) == 0);
    ck_assert(memcmp(&back.images[0].translation, &one.translation, sizeof one.translation) == 0);
    ck_assert_uint_eq(back.images[0].image_id, 4000000000u);
    camproj_free(text);
    camproj_free(again);
    camproj_posed_images_clear(&images);
    camproj_posed_images_clear(&back);
}
END_TEST

START_TEST(errors_name_file_and_line)
{
    static const struct {
        const char *text;
        const char *message;
    } cases[] = {
        {"# header\n1 1 0 0 0 0 0 0 1\n", "images.txt:2: NAME: expected the image's file name"},
        {"1 1 0 0 0 0 0 0 1 a.png\n\n1 1 0 0 0 0 0 0 1 b.png\n",
         "images.txt:3: IMAGE_ID 1 again (first at line 1)"},
        {"1 0.5 0 0 0 0 0 0 1 a.png\n",
         "images.txt:1: QW QX QY QZ: the quaternion's length is 0.5"},
        {"x 1 0 0 0 0 0 0 1 a.png\n",
         "images.txt:1: IMAGE_ID: expected an unsigned 32-bit integer, found \"x\""},
        {"-1 1 0 0 0 0 0 0 1 a.png\n", "IMAGE_ID: expected an unsigned 32-bit integer"},
        {"4294967296 1 0 0 0 0 0 0 1 a.png\n", "IMAGE_ID: expected an unsigned 32-bit integer"},
        {"1 1 0 0 0 0 nan 0 1 a.png\n",
         "images.txt:1: TY: expected a finite number, found \"nan\""},
        {"1 1 0 0 0 0 0 1e999 1 a.png\n", "TZ: expected a finite number"},
        {"1 1 0 0\n", "images.txt:1: QZ: expected a number"},
        {"1 1 0 0 0 0 0 0 c a.png\n",
         "images.txt:1: CAMERA_ID: expected an unsigned 32-bit integer, found \"c\""},
        {"1 1 0 0 0 0 0 0 1 a.png\npoints\n2 1 0 0 0 0 0 0 1 b.png\n\n3 1 0 0 0 0 0 0\n",
         "images.txt:5: CAMERA_ID"},
        {"1 1 0 0 0 0 0 0 1 a\0b.png\n", "images.txt:1: NAME: holds a NUL byte"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        camproj_posed_images images = {0};
        size_t length = strlen(cases[i].text);
        if (strstr(cases[i].message, "NUL"))
            length = sizeof "1 1 0 0 0 0 0 0 1 a\0b.png\n" - 1;
        camproj_status s =
            camproj_posed_images_read_memory(cases[i].text, length, "images.txt", &images);
        ck_assert_msg(s == CAMPROJ_ERROR_PARSE, "case %zu: %s (%s)", i, camproj_status_string(s),
                      camproj_last_error_message());
        ck_assert_msg(strstr(camproj_last_error_message(), cases[i].message) != NULL,
                      "case %zu: \"%s\" does not say \"%s\"", i, camproj_last_error_message(),
                      cases[i].message);
        ck_assert_uint_eq(images.count, 0);
        ck_assert_ptr_null(images.images);
    }
    camproj_posed_images images = {0};
    CK_STATUS(camproj_posed_images_read("/no/such/images.txt", &images), CAMPROJ_ERROR_IO);
    ck_assert_ptr_nonnull(strstr(camproj_last_error_message(), "/no/such/images.txt"));
    CK_STATUS(camproj_posed_images_read_memory(NULL, 3, NULL, &images),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_posed_images_read_memory("", 0, NULL, NULL), CAMPROJ_ERROR_INVALID_ARGUMENT);
}
END_TEST

/* The writer refuses what COLMAP could not read back, and writes nothing. */
START_TEST(writer_refuses)
{
    camproj_posed_image im[2] = {{1, 1, {1, 0, 0, 0}, {0, 0, 0}, "a.png"},
                                 {2, 1, {1, 0, 0, 0}, {0, 0, 0}, "b.png"}};
    camproj_posed_images list = {2, im};
    char *text = (char *)1;
    size_t size = 7;
    CK_OK(camproj_posed_images_write_memory(&list, &text, &size));
    camproj_free(text);
    static const char *const names[] = {"with space.png", "tab\t.png", "", "line\n.png"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        im[1].name = names[i];
        CK_STATUS(camproj_posed_images_write_memory(&list, &text, &size),
                  CAMPROJ_ERROR_INVALID_ARGUMENT);
        ck_assert_ptr_null(text);
        ck_assert_uint_eq(size, 0);
    }
    im[1].name = NULL;
    CK_STATUS(camproj_posed_images_write_memory(&list, &text, &size),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    im[1].name = "b.png";
    im[1].image_id = 1;
    CK_STATUS(camproj_posed_images_write_memory(&list, &text, &size),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    ck_assert_ptr_nonnull(strstr(camproj_last_error_message(), "IMAGE_ID 1 appears twice"));
    im[1].image_id = 2;
    im[1].rotation.w = 2;
    CK_STATUS(camproj_posed_images_write_memory(&list, &text, &size),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    im[1].rotation.w = 1;
    im[1].translation.y = INFINITY;
    CK_STATUS(camproj_posed_images_write_memory(&list, &text, &size),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    im[1].translation.y = 0;
    const camproj_posed_images broken = {3, NULL};
    CK_STATUS(camproj_posed_images_write_memory(&broken, &text, &size),
              CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_posed_images_write(&list, "/no/such/folder/images.txt"), CAMPROJ_ERROR_IO);
    camproj_extrinsics e;
    camproj_posed_image zero = {1, 1, {0, 0, 0, 0}, {0, 0, 0}, "z.png"};
    CK_STATUS(camproj_posed_image_extrinsics(&zero, &e), CAMPROJ_ERROR_INVALID_ARGUMENT);
    CK_STATUS(camproj_posed_image_extrinsics(NULL, &e), CAMPROJ_ERROR_INVALID_ARGUMENT);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("posed_images");
    TCase *t = tcase_create("images.txt");
    tcase_add_test(t, reads_colmap_files);
    tcase_add_test(t, pose_is_world_to_camera);
    tcase_add_test(t, round_trips);
    tcase_add_test(t, errors_name_file_and_line);
    tcase_add_test(t, writer_refuses);
    suite_add_tcase(s, t);
    return run_suite(s);
}
