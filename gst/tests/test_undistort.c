/* camprojundistort under GstCheck's harness: every format against the library's own
 * undistorter on the same frames (bit for bit; I420's chroma planes against maps built
 * here from the luma camera at the chroma samples' sites), passthrough without a copy,
 * binning, a property changed between frames, and each failure as an error on the bus. */
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>
#include <glib/gstdio.h>
#include <gst/video/video.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "camproj/camproj.h"

enum { W = 160, H = 120 };

static const camproj_intrinsics K = {150.0, 152.0, 0.0, 81.5, 58.5};
static const double D[5] = {-0.25, 0.08, 0.001, -0.0008, -0.01};
static char calibration_path[256];

/* A calibration file of the test camera, at `w` x `h` pixels. */
static void write_calibration(const char *path, camproj_intrinsics k, uint32_t w, uint32_t h)
{
    camproj_calibration cal = camproj_calibration_empty();
    cal.intrinsics = k;
    fail_unless(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, D, 5, &cal.distortion) == CAMPROJ_OK);
    cal.image_width = w;
    cal.image_height = h;
    fail_unless(camproj_calibration_write(&cal, path, CAMPROJ_CALIBRATION_AUTO) == CAMPROJ_OK,
                "%s", camproj_last_error_message());
}

static void setup(void)
{
    snprintf(calibration_path, sizeof calibration_path, "%s/camproj-gst-%d.yml", g_get_tmp_dir(), (int)getpid());
    write_calibration(calibration_path, K, W, H);
}

static void teardown(void)
{
    g_unlink(calibration_path);
}

static camproj_camera test_camera(camproj_intrinsics k, uint32_t w, uint32_t h)
{
    camproj_distortion d;
    camproj_camera cam;
    fail_unless(camproj_distortion_init(CAMPROJ_DISTORTION_BROWN_CONRADY, D, 5, &d) == CAMPROJ_OK);
    fail_unless(camproj_camera_init_perspective(&k, NULL, &d, w, h, &cam) == CAMPROJ_OK);
    return cam;
}

/* A frame of `info` filled with a deterministic pattern that varies at every pixel. */
static GstBuffer *pattern_frame(const GstVideoInfo *info, guint seed)
{
    GstBuffer *buf = gst_buffer_new_allocate(NULL, GST_VIDEO_INFO_SIZE(info), NULL);
    GstMapInfo map;
    gst_buffer_map(buf, &map, GST_MAP_WRITE);
    guint32 x = 2463534242u + seed;
    for (gsize i = 0; i < map.size; i++) {
        x ^= x << 13, x ^= x >> 17, x ^= x << 5;
        /* Smooth structure plus noise, so that interpolation has something to do. */
        map.data[i] = (guint8)((i * 7 / 5) % 251 + (x & 3));
    }
    gst_buffer_unmap(buf, &map);
    return buf;
}

static GstHarness *harness(const char *format, guint w, guint h, const char *properties)
{
    gchar *desc = g_strdup_printf("camprojundistort calibration=%s backend=cpu %s", calibration_path,
                                  properties ? properties : "");
    GstHarness *hs = gst_harness_new_parse(desc);
    g_free(desc);
    gchar *caps = g_strdup_printf("video/x-raw,format=%s,width=%u,height=%u,framerate=30/1", format, w, h);
    gst_harness_set_src_caps_str(hs, caps);
    g_free(caps);
    return hs;
}

/* Plane `p` of `frame` as a view. */
static camproj_image_view plane_view(GstVideoFrame *frame, guint p)
{
    const GstVideoFormatInfo *f = frame->info.finfo;
    guint comp = p;
    guint depth = (guint)GST_VIDEO_FORMAT_INFO_DEPTH(f, comp);
    guint pixel = (guint)GST_VIDEO_FORMAT_INFO_PSTRIDE(f, comp);
    camproj_image_view v = {GST_VIDEO_FRAME_PLANE_DATA(frame, p), (uint32_t)GST_VIDEO_FRAME_COMP_WIDTH(frame, comp),
                            (uint32_t)GST_VIDEO_FRAME_COMP_HEIGHT(frame, comp),
                            (size_t)GST_VIDEO_FRAME_PLANE_STRIDE(frame, p), pixel / (depth > 8 ? 2 : 1),
                            depth > 8 ? CAMPROJ_PIXEL_U16 : CAMPROJ_PIXEL_U8};
    return v;
}

/* The library's undistorter on plane 0 of `in` into a new frame's plane 0; the count of
 * bytes of `out`'s plane 0 that differ from it. */
static gsize differing_bytes_with(const camproj_camera *cam, camproj_undistorter_options o,
                                  GstVideoFrame *in, GstVideoFrame *out, const double border[4]);

static gsize differing_bytes(const camproj_camera *cam, const camproj_intrinsics *nk, GstVideoFrame *in,
                             GstVideoFrame *out, const double border[4])
{
    camproj_undistorter_options o = camproj_undistorter_options_default();
    o.map.new_intrinsics = nk;
    return differing_bytes_with(cam, o, in, out, border);
}

/* As differing_bytes, with the undistorter's options given (the output size included). */
static gsize differing_bytes_with(const camproj_camera *cam, camproj_undistorter_options o,
                                  GstVideoFrame *in, GstVideoFrame *out, const double border[4])
{
    camproj_context *ctx = NULL;
    camproj_context_options co = camproj_context_options_default();
    co.backend = CAMPROJ_BACKEND_CPU;
    fail_unless(camproj_context_create(&co, &ctx) == CAMPROJ_OK);
    camproj_image_view src = plane_view(in, 0), got = plane_view(out, 0);
    for (int c = 0; c < 4; c++)
        o.remap.border_value[c] = border[c];
    camproj_undistorter *u = NULL;
    fail_unless(camproj_undistorter_create(ctx, cam, src.type, src.channels, &o, &u) == CAMPROJ_OK,
                "%s", camproj_last_error_message());
    size_t row = (size_t)got.width * got.channels * (got.type == CAMPROJ_PIXEL_U16 ? 2 : 1);
    guint8 *want = g_malloc(row * got.height);
    camproj_image_view dst = {want, got.width, got.height, row, got.channels, got.type};
    fail_unless(camproj_undistorter_run(u, &src, &dst) == CAMPROJ_OK);
    gsize differ = 0;
    for (uint32_t y = 0; y < got.height; y++)
        for (size_t x = 0; x < row; x++)
            differ += want[y * row + x] != ((guint8 *)got.data)[y * got.stride + x];
    g_free(want);
    camproj_undistorter_destroy(u);
    camproj_context_destroy(ctx);
    return differ;
}

/* Pushes one frame of `format` through the element and compares plane 0 with the
 * library's undistorter, whose border is `border` per channel. */
static void check_packed(const char *format, const char *properties, camproj_camera cam,
                         camproj_intrinsics nk, const double border[4])
{
    GstHarness *hs = harness(format, (guint)cam.image_width, (guint)cam.image_height, properties);
    GstVideoInfo info;
    gst_video_info_set_format(&info, gst_video_format_from_string(format), cam.image_width, cam.image_height);
    GstBuffer *in = pattern_frame(&info, 1);
    GstBuffer *out = gst_harness_push_and_pull(hs, gst_buffer_ref(in));
    fail_unless(out != NULL);
    GstVideoFrame fin, fout;
    fail_unless(gst_video_frame_map(&fin, &info, in, GST_MAP_READ));
    fail_unless(gst_video_frame_map(&fout, &info, out, GST_MAP_READ));
    gsize differ = differing_bytes(&cam, &nk, &fin, &fout, border);
    fail_unless(differ == 0, "%s: %zu bytes differ from the library's undistorter", format, differ);
    gst_video_frame_unmap(&fin);
    gst_video_frame_unmap(&fout);
    gst_buffer_unref(in);
    gst_buffer_unref(out);
    gst_harness_teardown(hs);
}

GST_START_TEST(packed_formats_equal_the_library)
{
    camproj_camera cam = test_camera(K, W, H);
    /* The default border colour is opaque black: 0 in colour channels, 255 in alpha and
     * in the padding of RGBx/BGRx. */
    static const double black[4] = {0, 0, 0, 0}, grey[4] = {128, 128, 128, 128},
                        grey_padded[4] = {128, 128, 128, 255};
    static const char *const formats[] = {"GRAY8", "GRAY16_LE", "RGB", "BGR"};
    for (size_t i = 0; i < G_N_ELEMENTS(formats); i++)
        check_packed(formats[i], NULL, cam, cam.intrinsics, black);
    /* alpha 1 keeps every source pixel, so the output has a border (the barrel lens's
     * corners): a grey border with alpha 128 is 128 in RGBA's channels; BGRx's padding is
     * opaque. */
    camproj_intrinsics all;
    fail_unless(camproj_new_intrinsics_alpha(&cam, 1.0, 0, 0, &all, NULL) == CAMPROJ_OK);
    check_packed("RGBA", "alpha=1 border-color=0x80808080", cam, all, grey);
    check_packed("BGRx", "alpha=1 border-color=0x80808080", cam, all, grey_padded);
    check_packed("GRAY8", "alpha=1", cam, all, black);
    /* alpha 0 as the library gives it. */
    camproj_intrinsics nk;
    fail_unless(camproj_new_intrinsics_alpha(&cam, 0.0, 0, 0, &nk, NULL) == CAMPROJ_OK);
    check_packed("RGB", "alpha=0", cam, nk, black);
}
GST_END_TEST

GST_START_TEST(binning_scales_the_camera)
{
    /* The calibration is at W x H; a 2x2-binned stream's pixel spans two source pixels
     * with OpenCV's pixel centres: f / 2, (c + 0.5) / 2 - 0.5. */
    camproj_intrinsics k = {K.fx / 2, K.fy / 2, 0, (K.cx + 0.5) / 2 - 0.5, (K.cy + 0.5) / 2 - 0.5};
    camproj_camera cam = test_camera(k, W / 2, H / 2);
    static const double black[4] = {0, 0, 0, 0};
    check_packed("GRAY8", NULL, cam, cam.intrinsics, black);
}
GST_END_TEST

/* One component of a frame as a packed 8-bit image (cw x ch). */
static void component(GstVideoFrame *frame, guint comp, guint8 *out, guint cw, guint ch)
{
    const GstVideoFormatInfo *f = frame->info.finfo;
    guint plane = (guint)GST_VIDEO_FORMAT_INFO_PLANE(f, comp);
    guint step = (guint)GST_VIDEO_FORMAT_INFO_PSTRIDE(f, comp), offset = (guint)GST_VIDEO_FORMAT_INFO_POFFSET(f, comp);
    const guint8 *data = GST_VIDEO_FRAME_PLANE_DATA(frame, plane);
    gsize stride = (gsize)GST_VIDEO_FRAME_PLANE_STRIDE(frame, plane);
    for (guint y = 0; y < ch; y++)
        for (guint x = 0; x < cw; x++)
            out[y * cw + x] = data[y * stride + x * step + offset];
}

/* The components of I420, NV12 and YUY2: luma against the library's undistorter; each
 * chroma sample's site in the luma grid, undistorted with the luma camera, then read in
 * the chroma grid (a map built here per sample, not the luma map scaled). */
static void check_yuv(GstVideoFormat format)
{
    GstVideoInfo info;
    gst_video_info_set_format(&info, format, W, H);
    GstHarness *hs = harness(gst_video_format_to_string(format), W, H, NULL);
    GstBuffer *in = pattern_frame(&info, 2);
    GstBuffer *out = gst_harness_push_and_pull(hs, gst_buffer_ref(in));
    GstVideoFrame fin, fout;
    fail_unless(gst_video_frame_map(&fin, &info, in, GST_MAP_READ));
    fail_unless(gst_video_frame_map(&fout, &info, out, GST_MAP_READ));
    camproj_camera cam = test_camera(K, W, H);
    camproj_context *ctx = NULL;
    camproj_context_options co = camproj_context_options_default();
    co.backend = CAMPROJ_BACKEND_CPU;
    fail_unless(camproj_context_create(&co, &ctx) == CAMPROJ_OK);
    {
        guint8 *luma = g_malloc(W * H), *luma_out = g_malloc(W * H), *luma_want = g_malloc(W * H);
        component(&fin, 0, luma, W, H);
        component(&fout, 0, luma_out, W, H);
        camproj_undistorter_options o = camproj_undistorter_options_default();
        o.remap.border_value[0] = 16;
        camproj_undistorter *u = NULL;
        fail_unless(camproj_undistorter_create(ctx, &cam, CAMPROJ_PIXEL_U8, 1, &o, &u) == CAMPROJ_OK);
        camproj_image_view a = {luma, W, H, W, 1, CAMPROJ_PIXEL_U8}, b = {luma_want, W, H, W, 1, CAMPROJ_PIXEL_U8};
        fail_unless(camproj_undistorter_run(u, &a, &b) == CAMPROJ_OK);
        fail_unless(memcmp(luma_out, luma_want, W * H) == 0, "%s: luma differs", gst_video_format_to_string(format));
        camproj_undistorter_destroy(u);
        g_free(luma);
        g_free(luma_out);
        g_free(luma_want);
    }
    guint sx = 1u << GST_VIDEO_FORMAT_INFO_W_SUB(info.finfo, 1), sy = 1u << GST_VIDEO_FORMAT_INFO_H_SUB(info.finfo, 1);
    double ox = sx > 1 && !(info.chroma_site & GST_VIDEO_CHROMA_SITE_H_COSITED) ? 0.5 : 0;
    double oy = sy > 1 && !(info.chroma_site & GST_VIDEO_CHROMA_SITE_V_COSITED) ? 0.5 : 0;
    guint cw = (W + sx - 1) / sx, ch = (H + sy - 1) / sy;
    float *map = g_new(float, 2 * cw * ch);
    for (guint j = 0; j < ch; j++)
        for (guint i = 0; i < cw; i++) {
            /* The output sample's ray, through the luma camera's lens, back to chroma. */
            double u = (double)sx * i + ox, v = (double)sy * j + oy;
            double yn = (v - K.cy) / K.fy, xn = (u - K.cx - K.skew * yn) / K.fx;
            camproj_vec2 uv;
            camproj_point_status st;
            fail_unless(camproj_project_point(&cam, (camproj_vec3){xn, yn, 1}, &uv, NULL, &st) == CAMPROJ_OK);
            map[2 * (j * cw + i)] = (float)((uv.x - ox) / sx);
            map[2 * (j * cw + i) + 1] = (float)((uv.y - oy) / sy);
        }
    camproj_map_view mv = {{map, cw, ch, cw * 2 * sizeof(float), 2, CAMPROJ_PIXEL_F32}};
    guint8 *src = g_malloc(cw * ch), *got = g_malloc(cw * ch), *want = g_malloc(cw * ch);
    gsize differ = 0, off_by_more = 0;
    for (guint comp = 1; comp < 3; comp++) {
        component(&fin, comp, src, cw, ch);
        component(&fout, comp, got, cw, ch);
        camproj_image_view sv = {src, cw, ch, cw, 1, CAMPROJ_PIXEL_U8};
        camproj_image_view dv = {want, cw, ch, cw, 1, CAMPROJ_PIXEL_U8};
        camproj_remap_options ro = camproj_remap_options_default();
        ro.border_value[0] = 128;
        fail_unless(camproj_remap(ctx, &sv, &mv, &dv, &ro) == CAMPROJ_OK);
        for (guint k = 0; k < cw * ch; k++) {
            int d = abs((int)want[k] - (int)got[k]);
            differ += d != 0;
            off_by_more += d > 1;
        }
    }
    /* The element's chroma camera is the same map in other arithmetic: float rounding
     * may move a sample across a level at a handful of pixels. */
    fail_unless(off_by_more == 0, "%s: %zu chroma samples differ by more than one level",
                gst_video_format_to_string(format), off_by_more);
    fail_unless(differ <= cw * ch / 500, "%s: %zu chroma samples differ", gst_video_format_to_string(format), differ);
    g_free(src);
    g_free(got);
    g_free(want);
    g_free(map);
    camproj_context_destroy(ctx);
    gst_video_frame_unmap(&fin);
    gst_video_frame_unmap(&fout);
    gst_buffer_unref(in);
    gst_buffer_unref(out);
    gst_harness_teardown(hs);
}

GST_START_TEST(yuv_planes_use_their_own_grids)
{
    check_yuv(GST_VIDEO_FORMAT_I420);
    check_yuv(GST_VIDEO_FORMAT_NV12);
    check_yuv(GST_VIDEO_FORMAT_YUY2);
}
GST_END_TEST

GST_START_TEST(passthrough_is_the_same_buffer)
{
    GstHarness *hs = harness("RGB", W, H, "undistort=false");
    GstVideoInfo info;
    gst_video_info_set_format(&info, GST_VIDEO_FORMAT_RGB, W, H);
    GstBuffer *in = pattern_frame(&info, 3);
    GstBuffer *out = gst_harness_push_and_pull(hs, gst_buffer_ref(in));
    fail_unless(out == in, "passthrough copied the buffer");
    gst_buffer_unref(out);
    /* Switched on while playing: the next frame is undistorted. */
    GstElement *e = gst_harness_find_element(hs, "camprojundistort");
    g_object_set(e, "undistort", TRUE, NULL);
    gst_object_unref(e);
    out = gst_harness_push_and_pull(hs, gst_buffer_ref(in));
    fail_unless(out != in);
    gst_buffer_unref(out);
    gst_buffer_unref(in);
    gst_harness_teardown(hs);
}
GST_END_TEST

GST_START_TEST(a_property_changed_while_playing_applies_from_the_next_frame)
{
    GstHarness *hs = harness("GRAY8", W, H, NULL);
    GstVideoInfo info;
    gst_video_info_set_format(&info, GST_VIDEO_FORMAT_GRAY8, W, H);
    GstBuffer *in = pattern_frame(&info, 4);
    GstBuffer *first = gst_harness_push_and_pull(hs, gst_buffer_ref(in));
    GstElement *e = gst_harness_find_element(hs, "camprojundistort");
    g_object_set(e, "alpha", 1.0, NULL);
    gst_object_unref(e);
    GstBuffer *second = gst_harness_push_and_pull(hs, gst_buffer_ref(in));
    camproj_camera cam = test_camera(K, W, H);
    camproj_intrinsics nk;
    fail_unless(camproj_new_intrinsics_alpha(&cam, 1.0, 0, 0, &nk, NULL) == CAMPROJ_OK);
    GstVideoFrame fin, f1, f2;
    fail_unless(gst_video_frame_map(&fin, &info, in, GST_MAP_READ));
    fail_unless(gst_video_frame_map(&f1, &info, first, GST_MAP_READ));
    fail_unless(gst_video_frame_map(&f2, &info, second, GST_MAP_READ));
    static const double black[4] = {0, 0, 0, 0};
    fail_unless(differing_bytes(&cam, &cam.intrinsics, &fin, &f1, black) == 0, "the first frame");
    fail_unless(differing_bytes(&cam, &nk, &fin, &f2, black) == 0, "the frame after alpha=1");
    /* A new output size while playing: the caps are negotiated again before the next frame. */
    e = gst_harness_find_element(hs, "camprojundistort");
    g_object_set(e, "width", 200u, "height", 150u, NULL);
    gst_object_unref(e);
    GstBuffer *third = gst_harness_push_and_pull(hs, gst_buffer_ref(in));
    fail_unless(third != NULL);
    GstCaps *caps = gst_pad_get_current_caps(hs->sinkpad);
    gint w = 0, h = 0;
    gst_structure_get_int(gst_caps_get_structure(caps, 0), "width", &w);
    gst_structure_get_int(gst_caps_get_structure(caps, 0), "height", &h);
    gst_caps_unref(caps);
    fail_unless(w == 200 && h == 150 && gst_buffer_get_size(third) == 200 * 150, "%dx%d", w, h);
    gst_buffer_unref(third);
    gst_video_frame_unmap(&fin);
    gst_video_frame_unmap(&f1);
    gst_video_frame_unmap(&f2);
    gst_buffer_unref(in);
    gst_buffer_unref(first);
    gst_buffer_unref(second);
    gst_harness_teardown(hs);
}
GST_END_TEST

/* One GRAY8 frame through the element with `properties`; its output (w x h) against the
 * library's undistorter with `o`. */
static void check_output(const char *properties, camproj_undistorter_options o, guint w, guint h)
{
    GstHarness *hs = harness("GRAY8", W, H, properties);
    GstVideoInfo in_info, out_info;
    gst_video_info_set_format(&in_info, GST_VIDEO_FORMAT_GRAY8, W, H);
    gst_video_info_set_format(&out_info, GST_VIDEO_FORMAT_GRAY8, w, h);
    GstBuffer *in = pattern_frame(&in_info, 5);
    GstBuffer *out = gst_harness_push_and_pull(hs, gst_buffer_ref(in));
    fail_unless(out != NULL);
    GstCaps *caps = gst_pad_get_current_caps(hs->sinkpad);
    GstStructure *st = gst_caps_get_structure(caps, 0);
    gint cw = 0, ch = 0;
    gst_structure_get_int(st, "width", &cw);
    gst_structure_get_int(st, "height", &ch);
    gst_caps_unref(caps);
    fail_unless((guint)cw == w && (guint)ch == h, "%s: output caps %dx%d, expected %ux%u", properties, cw,
                ch, w, h);
    GstVideoFrame fin, fout;
    fail_unless(gst_video_frame_map(&fin, &in_info, in, GST_MAP_READ));
    fail_unless(gst_video_frame_map(&fout, &out_info, out, GST_MAP_READ));
    camproj_camera cam = test_camera(K, W, H);
    static const double black[4] = {0, 0, 0, 0};
    o.width = w, o.height = h;
    gsize differ = differing_bytes_with(&cam, o, &fin, &fout, black);
    fail_unless(differ == 0, "%s: %zu bytes differ from the library's undistorter", properties, differ);
    gst_video_frame_unmap(&fin);
    gst_video_frame_unmap(&fout);
    gst_buffer_unref(in);
    gst_buffer_unref(out);
    gst_harness_teardown(hs);
}

GST_START_TEST(output_size_crop_and_views)
{
    camproj_camera cam = test_camera(K, W, H);
    camproj_undistorter_options o = camproj_undistorter_options_default();
    /* Another size: the calibrated K on a bigger canvas. */
    check_output("width=200 height=150", o, 200, 150);
    /* alpha at another size: K for that size (cv::getOptimalNewCameraMatrix's newImgSize). */
    camproj_intrinsics k;
    camproj_roi roi;
    fail_unless(camproj_new_intrinsics_alpha(&cam, 0.5, 100, 80, &k, NULL) == CAMPROJ_OK);
    o.map.new_intrinsics = &k;
    check_output("alpha=0.5 width=100 height=80", o, 100, 80);
    /* crop: alpha's rectangle of valid pixels, K shifted to it, caps of its size. */
    camproj_intrinsics kc;
    fail_unless(camproj_new_intrinsics_alpha(&cam, 1.0, 0, 0, &kc, &roi) == CAMPROJ_OK);
    fail_unless(roi.width > 0 && roi.width < W && roi.height > 0 && roi.height < H);
    kc.cx -= roi.x, kc.cy -= roi.y;
    o.map.new_intrinsics = &kc;
    check_output("alpha=1 crop=true", o, (guint)roi.width, (guint)roi.height);
    /* A cylindrical view turned right and up: K from the field of view, R from the turn. */
    camproj_intrinsics kv;
    camproj_mat3 r;
    const double degree = G_PI / 180;
    fail_unless(camproj_view_intrinsics(CAMPROJ_VIEW_CYLINDRICAL, 180, 100, 100 * degree, 60 * degree, &kv) == CAMPROJ_OK);
    fail_unless(camproj_view_rotation(10 * degree, 5 * degree, 0, &r) == CAMPROJ_OK);
    o.map = (camproj_map_options){&r, &kv, CAMPROJ_VIEW_CYLINDRICAL};
    check_output("view=cylindrical fov=100x60 yaw=10 pitch=5 width=180 height=100", o, 180, 100);
    /* A compact map, as the library's of the same error. */
    o.max_map_error = 0.02;
    check_output("view=cylindrical fov=100x60 yaw=10 pitch=5 width=180 height=100 max-map-error=0.02",
                 o, 180, 100);
}
GST_END_TEST

/* A buffer whose rows are padded (GstVideoMeta's stride): read in place, its padding
 * skipped, the result as the library gives it from the same padded view. */
GST_START_TEST(padded_strides_are_read_in_place)
{
    GstHarness *hs = harness("RGB", W, H, NULL);
    const gsize stride = W * 3 + 64;
    GstBuffer *in = gst_buffer_new_allocate(NULL, stride * H, NULL);
    GstMapInfo map;
    gst_buffer_map(in, &map, GST_MAP_WRITE);
    for (gsize i = 0; i < map.size; i++)
        map.data[i] = (guint8)((i % stride) < W * 3 ? (i * 13 / 7) % 251 : 0xEE); /* padding: 0xEE */
    gst_buffer_unmap(in, &map);
    gsize offsets[GST_VIDEO_MAX_PLANES] = {0};
    gint strides[GST_VIDEO_MAX_PLANES] = {(gint)stride};
    gst_buffer_add_video_meta_full(in, GST_VIDEO_FRAME_FLAG_NONE, GST_VIDEO_FORMAT_RGB, W, H, 1, offsets, strides);
    GstBuffer *out = gst_harness_push_and_pull(hs, gst_buffer_ref(in));
    fail_unless(out != NULL);
    GstVideoInfo info;
    gst_video_info_set_format(&info, GST_VIDEO_FORMAT_RGB, W, H);
    GstVideoFrame fin, fout;
    fail_unless(gst_video_frame_map(&fin, &info, in, GST_MAP_READ));
    fail_unless(GST_VIDEO_FRAME_PLANE_STRIDE(&fin, 0) == (gint)stride, "the meta's stride was not used");
    fail_unless(gst_video_frame_map(&fout, &info, out, GST_MAP_READ));
    camproj_camera cam = test_camera(K, W, H);
    static const double black[4] = {0, 0, 0, 0};
    fail_unless(differing_bytes(&cam, &cam.intrinsics, &fin, &fout, black) == 0,
                "a padded frame differs from the library's undistorter on the same view");
    gst_video_frame_unmap(&fin);
    gst_video_frame_unmap(&fout);
    gst_buffer_unref(in);
    gst_buffer_unref(out);
    gst_harness_teardown(hs);
}
GST_END_TEST

/* backend=vulkan runs the library's Vulkan undistorter: the same bytes as it gives. */
GST_START_TEST(the_vulkan_backend_is_the_librarys)
{
    GstHarness *hs = harness("RGBA", W, H, "backend=vulkan");
    GstVideoInfo info;
    gst_video_info_set_format(&info, GST_VIDEO_FORMAT_RGBA, W, H);
    GstBuffer *in = pattern_frame(&info, 6);
    GstBuffer *out = gst_harness_push_and_pull(hs, gst_buffer_ref(in));
    if (!out) {
        /* No Vulkan device or backend: the element refused (its error is on the bus). CI
         * requires a device in builds with the backend. */
        size_t n = 0;
        gboolean built = camproj_list_devices(NULL, 0, &n) != CAMPROJ_ERROR_UNSUPPORTED;
        fail_if(built && g_strcmp0(g_getenv("CAMPROJ_TEST_REQUIRE_VULKAN"), "1") == 0,
                "no frame from backend=vulkan where a Vulkan device is required");
        gst_buffer_unref(in);
        gst_harness_teardown(hs);
        return;
    }
    GstVideoFrame fin, fout;
    fail_unless(gst_video_frame_map(&fin, &info, in, GST_MAP_READ));
    fail_unless(gst_video_frame_map(&fout, &info, out, GST_MAP_READ));
    camproj_camera cam = test_camera(K, W, H);
    camproj_context *ctx = NULL;
    camproj_context_options co = camproj_context_options_default();
    co.backend = CAMPROJ_BACKEND_VULKAN;
    fail_unless(camproj_context_create(&co, &ctx) == CAMPROJ_OK, "%s", camproj_last_error_message());
    camproj_undistorter_options o = camproj_undistorter_options_default();
    for (int c = 0; c < 4; c++)
        o.remap.border_value[c] = c == 3 ? 255 : 0;
    camproj_undistorter *u = NULL;
    fail_unless(camproj_undistorter_create(ctx, &cam, CAMPROJ_PIXEL_U8, 4, &o, &u) == CAMPROJ_OK);
    guint8 *want = g_malloc(W * H * 4);
    camproj_image_view src = plane_view(&fin, 0), dst = {want, W, H, W * 4, 4, CAMPROJ_PIXEL_U8};
    fail_unless(camproj_undistorter_run(u, &src, &dst) == CAMPROJ_OK);
    camproj_image_view got = plane_view(&fout, 0);
    gsize differ = 0;
    for (guint y = 0; y < H; y++)
        differ += memcmp(want + y * W * 4, (guint8 *)got.data + y * got.stride, W * 4) != 0;
    fail_unless(differ == 0, "%zu rows differ from the library's Vulkan undistorter", differ);
    g_free(want);
    camproj_undistorter_destroy(u);
    camproj_context_destroy(ctx);
    gst_video_frame_unmap(&fin);
    gst_video_frame_unmap(&fout);
    gst_buffer_unref(in);
    gst_buffer_unref(out);
    gst_harness_teardown(hs);
}
GST_END_TEST

/* Runs `pipeline` to its end; the error message's text, or NULL when it ended without one. */
static gchar *run_for_error(const char *pipeline)
{
    GError *err = NULL;
    GstElement *p = gst_parse_launch(pipeline, &err);
    fail_unless(p != NULL && err == NULL, "%s", err ? err->message : "");
    gst_element_set_state(p, GST_STATE_PLAYING);
    GstBus *bus = gst_element_get_bus(p);
    GstMessage *m = gst_bus_timed_pop_filtered(bus, 30 * GST_SECOND, GST_MESSAGE_ERROR | GST_MESSAGE_EOS);
    gchar *text = NULL;
    if (m && GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
        GError *e = NULL;
        gst_message_parse_error(m, &e, NULL);
        text = g_strdup(e->message);
        g_error_free(e);
    }
    if (m)
        gst_message_unref(m);
    gst_object_unref(bus);
    gst_element_set_state(p, GST_STATE_NULL);
    gst_object_unref(p);
    return text;
}

GST_START_TEST(failures_are_errors_on_the_bus)
{
    static const struct {
        const char *properties;
        const char *caps;
        const char *message;
    } cases[] = {
        {"calibration=/nonexistent/cam.yml", "width=160,height=120", "/nonexistent/cam.yml"},
        {"", "width=160,height=120", "no calibration"},
        {"calibration=@", "width=150,height=120", "the stream is 150x120 but"},
        {"calibration=@ alpha=0.5 balance=0.5", "width=160,height=120", "exclude each other"},
        {"calibration=@ camera=2", "width=160,height=120", "camera 2 does not exist"},
        {"calibration=@ crop=true", "width=160,height=120", "crop keeps alpha's rectangle"},
        {"calibration=@ view=cylindrical alpha=0", "width=160,height=120", "the field of view chooses it"},
        {"calibration=@ fov=wide", "width=160,height=120", "fov \"wide\": expected HxV"},
        {"calibration=@ view=pinhole fov=200x60", "width=160,height=120", "horizontal field of view"},
    };
    for (size_t i = 0; i < G_N_ELEMENTS(cases); i++) {
        gchar *props = g_strdup(cases[i].properties);
        gchar *at = strchr(props, '@');
        gchar *resolved = at ? g_strdup_printf("%.*s%s%s", (int)(at - props), props, calibration_path, at + 1)
                             : g_strdup(props);
        gchar *pipeline = g_strdup_printf("videotestsrc num-buffers=2 ! video/x-raw,format=RGB,%s ! "
                                          "camprojundistort backend=cpu %s ! fakesink",
                                          cases[i].caps, resolved);
        gchar *error = run_for_error(pipeline);
        fail_unless(error != NULL, "no error for %s", pipeline);
        fail_unless(strstr(error, cases[i].message) != NULL, "%s: '%s' lacks '%s'", pipeline, error,
                    cases[i].message);
        g_free(error);
        g_free(pipeline);
        g_free(resolved);
        g_free(props);
    }
    /* backend=vulkan where the loader finds no driver. */
    g_setenv("VK_ICD_FILENAMES", "/nonexistent/icd.json", TRUE);
    g_setenv("VK_DRIVER_FILES", "/nonexistent/icd.json", TRUE);
    gchar *vk = g_strdup_printf("videotestsrc num-buffers=1 ! video/x-raw,format=RGB,width=160,height=120 ! "
                                "camprojundistort calibration=%s backend=vulkan ! fakesink", calibration_path);
    gchar *vk_error = run_for_error(vk);
    g_unsetenv("VK_ICD_FILENAMES");
    g_unsetenv("VK_DRIVER_FILES");
    /* No driver, or a build without the backend: either way an error naming Vulkan. */
    fail_unless(vk_error && (strstr(vk_error, "Vulkan") || strstr(vk_error, "vulkan")), "%s",
                vk_error ? vk_error : "no error");
    g_free(vk_error);
    g_free(vk);
    /* A malformed file: the reader's message, with the file's name and line. */
    gchar *bad = g_strdup_printf("%s.bad.yml", calibration_path);
    g_file_set_contents(bad, "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n  rows: 3\n", -1, NULL);
    gchar *pipeline = g_strdup_printf("videotestsrc num-buffers=1 ! video/x-raw,format=RGB,width=160,"
                                      "height=120 ! camprojundistort calibration=%s ! fakesink", bad);
    gchar *error = run_for_error(pipeline);
    fail_unless(error && strstr(error, ".bad.yml") != NULL, "%s", error ? error : "no error");
    g_free(error);
    g_free(pipeline);
    g_unlink(bad);
    g_free(bad);
}
GST_END_TEST

static Suite *undistort_suite(void)
{
    Suite *s = suite_create("camprojundistort");
    TCase *tc = tcase_create("element");
    tcase_add_checked_fixture(tc, setup, teardown);
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, packed_formats_equal_the_library);
    tcase_add_test(tc, binning_scales_the_camera);
    tcase_add_test(tc, yuv_planes_use_their_own_grids);
    tcase_add_test(tc, passthrough_is_the_same_buffer);
    tcase_add_test(tc, a_property_changed_while_playing_applies_from_the_next_frame);
    tcase_add_test(tc, output_size_crop_and_views);
    tcase_add_test(tc, the_vulkan_backend_is_the_librarys);
    tcase_add_test(tc, padded_strides_are_read_in_place);
    tcase_add_test(tc, failures_are_errors_on_the_bus);
    suite_add_tcase(s, tc);
    return s;
}

GST_CHECK_MAIN(undistort);
