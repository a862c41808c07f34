/* camprojundistort: the element. Negotiation (set_info) reads the calibration, checks its
 * size against the stream's and makes one camproj_undistorter per plane; transform_frame
 * runs them on the mapped frames in place of their strides. A property set while playing
 * marks the undistorters stale: they are made again before the next frame, never during
 * one. Errors become element errors on the bus carrying camproj's message. */
#include "camproj_undistort.h"

#include <math.h>
#include <string.h>

GST_DEBUG_CATEGORY_STATIC(camproj_undistort_debug);
#define GST_CAT_DEFAULT camproj_undistort_debug

enum {
    PROP_0,
    PROP_CALIBRATION,
    PROP_CAMERA,
    PROP_ALPHA,
    PROP_BALANCE,
    PROP_FOV_SCALE,
    PROP_INTERPOLATION,
    PROP_BORDER,
    PROP_BORDER_COLOR,
    PROP_BACKEND,
    PROP_THREADS,
    PROP_UNDISTORT,
    PROP_VIEW,
    PROP_FOV,
    PROP_YAW,
    PROP_PITCH,
    PROP_ROLL,
    PROP_WIDTH,
    PROP_HEIGHT,
    PROP_CROP,
    PROP_MAX_MAP_ERROR,
};

/* Packed formats are one plane of 1, 3 or 4 channels; I420 is three planes of one; NV12 a
 * plane of one and a plane of two interleaved components, YUY2 one plane of a full-width
 * and two half-width components (each undistorted on its own). */
#define FORMATS "{ GRAY8, GRAY16_LE, RGB, BGR, RGBA, BGRA, ARGB, ABGR, RGBx, BGRx, xRGB, xBGR, I420, NV12, YUY2 }"

G_DEFINE_TYPE(CamprojUndistort, camproj_undistort, GST_TYPE_VIDEO_FILTER)

/* ---- the library's enumerations as GEnum types, from the library's names ---- */

/* A GEnum of the values 0.. whose names `name_of` knows (until it says "unknown"),
 * leaving out `skip` (-1: none). The values' nicks are the library's names. */
static GType enum_type(const char *type_name, const char *(*name_of)(int), int skip)
{
    GEnumValue *values = g_new0(GEnumValue, 16);
    int n = 0;
    for (int v = 0; v < 15; v++) {
        const char *name = name_of(v);
        if (strcmp(name, "unknown") == 0)
            break;
        if (v == skip)
            continue;
        values[n++] = (GEnumValue){v, name, name};
    }
    return g_enum_register_static(type_name, values);
}

static const char *interpolation_name(int v) { return camproj_interpolation_name((camproj_interpolation)v); }
static const char *border_name(int v) { return camproj_border_name((camproj_border)v); }
static const char *backend_name(int v) { return camproj_backend_name((camproj_backend)v); }
static const char *view_name(int v) { return camproj_view_projection_name((camproj_view_projection)v); }

static GType view_type(void)
{
    static GType t;
    if (g_once_init_enter(&t))
        g_once_init_leave(&t, enum_type("CamprojView", view_name, -1));
    return t;
}

static GType interpolation_type(void)
{
    static GType t;
    if (g_once_init_enter(&t))
        g_once_init_leave(&t, enum_type("CamprojInterpolation", interpolation_name, -1));
    return t;
}

/* "transparent" leaves the output's old bytes where nothing maps: a pool's stale frame. */
static GType border_type(void)
{
    static GType t;
    if (g_once_init_enter(&t))
        g_once_init_leave(&t, enum_type("CamprojBorder", border_name, CAMPROJ_BORDER_TRANSPARENT));
    return t;
}

static GType backend_type(void)
{
    static GType t;
    if (g_once_init_enter(&t))
        g_once_init_leave(&t, enum_type("CamprojBackend", backend_name, -1));
    return t;
}

/* ---- the camera ---- */

/* The camera of the settings' file, for frames of `width` x `height`: the file's size,
 * or an integer fraction of it (binning: the intrinsics scaled with OpenCV's pixel
 * centres). FALSE with `*error` set (to free) otherwise. */
static gboolean load_camera(const CamprojUndistortSettings *st, guint width, guint height,
                            camproj_camera *cam, gchar **error)
{
    if (!st->calibration || !*st->calibration) {
        *error = g_strdup("no calibration: set the calibration property to a calibration file");
        return FALSE;
    }
    camproj_intrinsics k;
    camproj_distortion d;
    uint32_t w, h;
    camproj_calibration cal = camproj_calibration_empty();
    camproj_status s = camproj_calibration_read(st->calibration, CAMPROJ_CALIBRATION_AUTO, &cal);
    if (s == CAMPROJ_OK) {
        if (st->camera != 0) {
            *error = g_strdup_printf("%s holds one camera: camera %u does not exist", st->calibration,
                                     st->camera);
            camproj_calibration_clear(&cal);
            return FALSE;
        }
        k = cal.intrinsics, d = cal.distortion, w = cal.image_width, h = cal.image_height;
        camproj_calibration_clear(&cal);
    } else {
        /* Not a calibration file: a rig (Kalibr, Basalt)? Else the calibration reader's
         * message, which says what was wrong with the file. */
        gchar *calibration_error = g_strdup(camproj_last_error_message());
        camproj_rig *rig = g_new0(camproj_rig, 1);
        camproj_status rs = s == CAMPROJ_ERROR_PARSE ? camproj_rig_read(st->calibration, CAMPROJ_RIG_AUTO, rig)
                                                      : s;
        if (rs != CAMPROJ_OK) {
            *error = calibration_error;
            g_free(rig);
            return FALSE;
        }
        g_free(calibration_error);
        if (st->camera >= rig->camera_count) {
            *error = g_strdup_printf("%s: camera %u: the rig has %zu cameras", st->calibration,
                                     st->camera, rig->camera_count);
            g_free(rig);
            return FALSE;
        }
        const camproj_rig_camera *rc = &rig->cameras[st->camera];
        k = rc->intrinsics, d = rc->distortion, w = rc->image_width, h = rc->image_height;
        g_free(rig);
    }
    if (w == 0 || h == 0) {
        *error = g_strdup_printf("%s has no image size: camprojundistort needs the calibrated size",
                                 st->calibration);
        return FALSE;
    }
    guint bin = w / width;
    if (width == 0 || height == 0 || bin == 0 || w != width * bin || h != height * bin) {
        *error = g_strdup_printf("the stream is %ux%u but %s was calibrated at %ux%u (or an integer "
                                 "fraction of it)", width, height, st->calibration, w, h);
        return FALSE;
    }
    if (bin > 1) {
        /* Pixel centres at integer coordinates: a binned pixel spans bin source pixels. */
        k.fx /= bin, k.fy /= bin, k.skew /= bin;
        k.cx = (k.cx + 0.5) / bin - 0.5;
        k.cy = (k.cy + 0.5) / bin - 0.5;
    }
    s = camproj_camera_init_perspective(&k, NULL, &d, width, height, cam);
    if (s != CAMPROJ_OK) {
        *error = g_strdup(camproj_last_error_message());
        return FALSE;
    }
    return TRUE;
}

/* What the output is: its size, camera matrix, rotation and projection. */
typedef struct output_view {
    guint width, height;
    camproj_intrinsics k;
    camproj_mat3 rotation;
    gboolean rotated;
    camproj_view_projection projection;
} output_view;

static gboolean explicit_view(const CamprojUndistortSettings *st)
{
    return st->view != CAMPROJ_VIEW_PINHOLE || (st->fov && *st->fov) || st->yaw != 0 || st->pitch != 0 ||
           st->roll != 0;
}

/* The output for a camera of the input's size: a target view (view, fov, a turn) whose
 * field of view sets K, or else the calibrated K or alpha's or balance's; `width` x
 * `height` (0: the input's size); with crop, alpha's rectangle of valid pixels. */
static gboolean output_of(const CamprojUndistortSettings *st, const camproj_camera *cam, guint width,
                          guint height, output_view *out, gchar **error)
{
    memset(out, 0, sizeof *out);
    out->width = width ? width : cam->image_width;
    out->height = height ? height : cam->image_height;
    out->k = cam->intrinsics;
    out->projection = CAMPROJ_VIEW_PINHOLE;
    camproj_status s = CAMPROJ_OK;
    if (st->alpha >= 0 && st->balance >= 0) {
        *error = g_strdup("alpha (perspective lenses) and balance (fisheye lenses) exclude each "
                          "other: leave one at -1");
        return FALSE;
    }
    if (st->crop && st->alpha < 0) {
        *error = g_strdup("crop keeps alpha's rectangle of valid pixels: set alpha (0 to 1)");
        return FALSE;
    }
    if (explicit_view(st)) {
        if (st->alpha >= 0 || st->balance >= 0 || st->crop) {
            *error = g_strdup("alpha, balance and crop choose a pinhole camera; with view, fov or a "
                              "turn, the field of view chooses it");
            return FALSE;
        }
        /* The defaults of `camproj undistort --fov`. */
        const char *fov = st->fov && *st->fov ? st->fov
                          : st->view == CAMPROJ_VIEW_CYLINDRICAL       ? "360x120"
                          : st->view == CAMPROJ_VIEW_EQUIRECTANGULAR   ? "360x180"
                          : st->view == CAMPROJ_VIEW_STEREOGRAPHIC     ? "180x180"
                                                                       : "90x70";
        /* Parsed in the C locale's digits whatever the process's locale. */
        gchar *end = NULL;
        double fx = g_ascii_strtod(fov, &end), fy = 0;
        gboolean parsed = end && end != fov && *end == 'x';
        if (parsed) {
            const gchar *second = end + 1;
            fy = g_ascii_strtod(second, &end);
            parsed = end != second && *end == '\0';
        }
        if (!parsed) {
            *error = g_strdup_printf("fov \"%s\": expected HxV in degrees, such as 120x90", fov);
            return FALSE;
        }
        const double degree = G_PI / 180;
        s = camproj_view_intrinsics(st->view, out->width, out->height, fx * degree, fy * degree, &out->k);
        if (s == CAMPROJ_OK)
            s = camproj_view_rotation(st->yaw * degree, st->pitch * degree, st->roll * degree, &out->rotation);
        out->rotated = TRUE;
        out->projection = st->view;
    } else if (st->alpha >= 0) {
        camproj_roi roi;
        s = camproj_new_intrinsics_alpha(cam, st->alpha, out->width, out->height, &out->k, &roi);
        if (s == CAMPROJ_OK && st->crop) {
            if (roi.width <= 0 || roi.height <= 0) {
                *error = g_strdup_printf("crop: alpha %g leaves no rectangle of valid pixels", st->alpha);
                return FALSE;
            }
            out->k.cx -= roi.x;
            out->k.cy -= roi.y;
            out->width = (guint)roi.width;
            out->height = (guint)roi.height;
        }
    } else if (st->balance >= 0) {
        camproj_balance_options o = camproj_balance_options_default();
        o.balance = st->balance;
        o.fov_scale = st->fov_scale;
        o.new_width = width;
        o.new_height = height;
        s = camproj_new_intrinsics_balance(cam, &o, &out->k);
    }
    if (s != CAMPROJ_OK) {
        *error = g_strdup(camproj_last_error_message());
        return FALSE;
    }
    return TRUE;
}

/* The camera of a subsampled plane (I420's chroma): a plane pixel (i, j) sits at luma
 * (sx i + ox, sy j + oy), ox and oy 0 where the chroma siting says co-sited and half a
 * pixel otherwise, so its K is A^-1 K with A = [sx 0 ox; 0 sy oy; 0 0 1]. */
static camproj_intrinsics plane_intrinsics(camproj_intrinsics k, guint sx, guint sy, double ox, double oy)
{
    k.fx /= sx, k.skew /= sx, k.cx = (k.cx - ox) / sx;
    k.fy /= sy, k.cy = (k.cy - oy) / sy;
    return k;
}

/* The constant border's value in each channel of the plane of component `comp` (for YUV,
 * the component's own value), from 0xAARRGGBB. */
static void border_values(const GstVideoInfo *info, guint comp, guint color, double out[4])
{
    double a = (color >> 24) & 0xff, r = (color >> 16) & 0xff, g = (color >> 8) & 0xff,
           b = color & 0xff;
    const GstVideoFormatInfo *f = info->finfo;
    memset(out, 0, 4 * sizeof out[0]);
    if (GST_VIDEO_FORMAT_INFO_IS_YUV(f)) {
        gdouble kr = 0.299, kb = 0.114;
        gst_video_color_matrix_get_Kr_Kb(info->colorimetry.matrix, &kr, &kb);
        double y = (kr * r + (1 - kr - kb) * g + kb * b) / 255.0;
        double cb = (b / 255.0 - y) / (2 * (1 - kb)), cr = (r / 255.0 - y) / (2 * (1 - kr));
        gboolean full = info->colorimetry.range == GST_VIDEO_COLOR_RANGE_0_255;
        double v = comp == 0 ? (full ? 255 * y : 16 + 219 * y)
                             : 128 + (full ? 255 : 224) * (comp == 1 ? cb : cr);
        out[0] = v;
        return;
    }
    if (GST_VIDEO_FORMAT_INFO_IS_GRAY(f)) {
        double grey = 0.299 * r + 0.587 * g + 0.114 * b;
        out[0] = GST_VIDEO_FORMAT_INFO_DEPTH(f, 0) > 8 ? grey * 257.0 : grey;
        return;
    }
    /* Packed RGB: each component at its own offset (alpha or padding where there is
     * no component). */
    double by_component[4] = {r, g, b, a};
    guint pixel = (guint)GST_VIDEO_FORMAT_INFO_PSTRIDE(f, 0);
    for (guint c = 0; c < pixel && c < 4; c++)
        out[c] = 255; /* padding bytes (x): opaque */
    for (guint k = 0; k < GST_VIDEO_FORMAT_INFO_N_COMPONENTS(f); k++)
        out[GST_VIDEO_FORMAT_INFO_POFFSET(f, k)] = by_component[k];
}

/* Frees a state; its context too unless the state that replaces it took it over. */
static void free_state(CamprojUndistortState *state, gboolean keep_ctx)
{
    for (guint i = 0; i < CAMPROJ_GST_MAX_SLICES; i++)
        camproj_undistorter_destroy(state->slices[i].undistorter);
    g_free(state->scratch_in);
    g_free(state->scratch_out);
    if (!keep_ctx)
        camproj_context_destroy(state->ctx);
    memset(state, 0, sizeof *state);
}

/* A copy of the settings (its strings the copy's own) and their generation. */
static CamprojUndistortSettings settings_copy(CamprojUndistort *self, guint64 *generation)
{
    GST_OBJECT_LOCK(self);
    CamprojUndistortSettings st = self->settings;
    st.calibration = g_strdup(self->settings.calibration);
    st.fov = g_strdup(self->settings.fov);
    if (generation)
        *generation = self->generation;
    GST_OBJECT_UNLOCK(self);
    return st;
}

/* Frees what a settings_copy() owns. */
static void settings_clear(CamprojUndistortSettings *st)
{
    g_free(st->calibration);
    g_free(st->fov);
    st->calibration = st->fov = NULL;
}

/* Makes `*out`, the state for frames of `info` into `out_info` with settings `st`: the
 * current state's context when the backend and threads are the same (shared until `*out`
 * replaces it), else a new one, and the planes' undistorters. Touches nothing of the
 * element's, so that it may run on another thread than the streaming one. FALSE with
 * `*error` set (to free). */
static gboolean build_state(const CamprojUndistortSettings *settings, const GstVideoInfo *info,
                            const GstVideoInfo *out_info, const CamprojUndistortState *current,
                            CamprojUndistortState *out, gchar **error_out)
{
    const CamprojUndistortSettings st = *settings;
    memset(out, 0, sizeof *out);
    gchar *error = NULL;
    camproj_camera cam;
    output_view view = {0};
    guint ow = (guint)GST_VIDEO_INFO_WIDTH(out_info), oh = (guint)GST_VIDEO_INFO_HEIGHT(out_info);
    gboolean ok = load_camera(&st, (guint)GST_VIDEO_INFO_WIDTH(info), (guint)GST_VIDEO_INFO_HEIGHT(info),
                              &cam, &error) &&
                  output_of(&st, &cam, st.crop ? 0 : ow, st.crop ? 0 : oh, &view, &error);
    if (ok && (view.width != ow || view.height != oh)) {
        error = g_strdup_printf("crop makes %ux%u frames but the output was negotiated at %ux%u",
                                view.width, view.height, ow, oh);
        ok = FALSE;
    }
    camproj_intrinsics nk = view.k;
    out->backend = st.backend;
    out->threads = st.threads;
    if (ok && current->ctx && current->backend == st.backend && current->threads == st.threads) {
        out->ctx = current->ctx;
        out->shares_ctx = TRUE;
    } else if (ok) {
        camproj_context_options o = camproj_context_options_default();
        o.backend = st.backend;
        o.num_threads = st.threads;
        if (camproj_context_create(&o, &out->ctx) != CAMPROJ_OK) {
            error = g_strdup(camproj_last_error_message());
            ok = FALSE;
        }
    }
    const GstVideoFormatInfo *f = info->finfo;
    /* One undistorter per component plane, or per component of a two-component plane. */
    for (guint comp = 0; ok && comp < GST_VIDEO_FORMAT_INFO_N_COMPONENTS(f); comp++) {
        guint p = (guint)GST_VIDEO_FORMAT_INFO_PLANE(f, comp);
        guint depth = (guint)GST_VIDEO_FORMAT_INFO_DEPTH(f, comp);
        guint pixel = (guint)GST_VIDEO_FORMAT_INFO_PSTRIDE(f, comp);
        guint scalar = depth > 8 ? 2 : 1;
        /* A plane is undistorted whole when its components are channels of one grid the
         * library takes (1, 3 or 4 a pixel); otherwise component by component. */
        guint in_plane = 0;
        gboolean mixed = FALSE, first_of_plane = TRUE;
        for (guint c = 0; c < GST_VIDEO_FORMAT_INFO_N_COMPONENTS(f); c++) {
            if ((guint)GST_VIDEO_FORMAT_INFO_PLANE(f, c) != p)
                continue;
            in_plane++;
            first_of_plane = first_of_plane && c >= comp;
            mixed = mixed || (guint)GST_VIDEO_FORMAT_INFO_PSTRIDE(f, c) != pixel ||
                    GST_VIDEO_FORMAT_INFO_W_SUB(f, c) != GST_VIDEO_FORMAT_INFO_W_SUB(f, comp);
        }
        gboolean split = in_plane > 1 && (mixed || pixel / scalar == 2);
        if (!split && !first_of_plane)
            continue; /* a packed plane: one undistorter for all its components */
        guint sx = 1u << GST_VIDEO_FORMAT_INFO_W_SUB(f, comp), sy = 1u << GST_VIDEO_FORMAT_INFO_H_SUB(f, comp);
        guint pw = (guint)GST_VIDEO_INFO_COMP_WIDTH(info, comp), ph = (guint)GST_VIDEO_INFO_COMP_HEIGHT(info, comp);
        guint opw = (guint)GST_VIDEO_INFO_COMP_WIDTH(out_info, comp);
        guint oph = (guint)GST_VIDEO_INFO_COMP_HEIGHT(out_info, comp);
        double ox = (sx > 1 && !(info->chroma_site & GST_VIDEO_CHROMA_SITE_H_COSITED)) ? 0.5 : 0.0;
        double oy = (sy > 1 && !(info->chroma_site & GST_VIDEO_CHROMA_SITE_V_COSITED)) ? 0.5 : 0.0;
        camproj_camera plane_cam = cam;
        camproj_intrinsics plane_nk = nk;
        if (sx > 1 || sy > 1) {
            camproj_intrinsics k = plane_intrinsics(cam.intrinsics, sx, sy, ox, oy);
            plane_nk = plane_intrinsics(nk, sx, sy, ox, oy);
            if (camproj_camera_init_perspective(&k, NULL, &cam.distortion, pw, ph, &plane_cam) != CAMPROJ_OK) {
                error = g_strdup(camproj_last_error_message());
                ok = FALSE;
                break;
            }
        }
        camproj_pixel_type type = depth > 8 ? CAMPROJ_PIXEL_U16 : CAMPROJ_PIXEL_U8;
        camproj_undistorter_options o = camproj_undistorter_options_default();
        o.map.new_intrinsics = &plane_nk;
        o.map.rectification = view.rotated ? &view.rotation : NULL;
        o.map.projection = view.projection;
        o.width = opw;
        o.height = oph;
        o.remap.interpolation = st.interpolation;
        o.remap.border = st.border;
        o.max_map_error = st.max_map_error;
        border_values(info, comp, st.border_color, o.remap.border_value);
        CamprojUndistortSlice *slice = &out->slices[out->n_slices];
        *slice = (CamprojUndistortSlice){NULL, p, comp, split};
        if (camproj_undistorter_create(out->ctx, &plane_cam, type, split ? 1 : pixel / scalar, &o,
                                       &slice->undistorter) != CAMPROJ_OK) {
            error = g_strdup(camproj_last_error_message());
            ok = FALSE;
            break;
        }
        out->n_slices++;
        gsize need = (gsize)MAX(pw * ph, opw * oph) * scalar;
        if (split && need > out->scratch_size) {
            out->scratch_size = need;
            out->scratch_in = g_realloc(out->scratch_in, out->scratch_size);
            out->scratch_out = g_realloc(out->scratch_out, out->scratch_size);
        }
    }
    if (!ok) {
        free_state(out, out->shares_ctx);
        *error_out = g_strdup_printf("%s (calibration %s, camera %u)", error, st.calibration ? st.calibration : "none",
                                     st.camera);
    }
    g_free(error);
    return ok;
}

/* Puts `next` in place of the current state (which it may share the context of). */
static void swap_state(CamprojUndistort *self, CamprojUndistortState *next, guint64 generation)
{
    CamprojUndistortState old = self->state;
    self->state = *next;
    free_state(&old, next->shares_ctx);
    self->state.shares_ctx = FALSE;
    self->state_generation = generation;
    memset(next, 0, sizeof *next);
}

/* Builds the state of the current settings on the streaming thread; FALSE with an element
 * error posted. */
static gboolean build(CamprojUndistort *self, const GstVideoInfo *info, const GstVideoInfo *out_info)
{
    guint64 generation;
    CamprojUndistortSettings st = settings_copy(self, &generation);
    CamprojUndistortState next;
    gchar *error = NULL;
    gboolean ok = build_state(&st, info, out_info, &self->state, &next, &error);
    if (ok)
        swap_state(self, &next, generation);
    else
        GST_ELEMENT_ERROR(self, LIBRARY, SETTINGS, ("%s", error), (NULL));
    g_free(error);
    settings_clear(&st);
    return ok;
}

/* The background rebuild: the state of the settings of its generation, for the caps
 * negotiated when it started, against the state frames run with now (whose context it
 * may share: the context is safe for concurrent calls, and the streaming thread keeps the
 * old state until it joins this one). */
typedef struct rebuild_job {
    CamprojUndistort *self;
    CamprojUndistortSettings settings;
    guint64 generation;
    GstVideoInfo in_info, out_info;
} rebuild_job;

static gpointer rebuild_in_background(gpointer data)
{
    rebuild_job *job = data;
    CamprojUndistort *self = job->self;
    CamprojUndistortState next;
    gchar *error = NULL;
    g_mutex_lock(&self->state_lock);
    gboolean ok = build_state(&job->settings, &job->in_info, &job->out_info, &self->state, &next, &error);
    g_mutex_unlock(&self->state_lock);
    g_free(error); /* the streaming thread builds again and posts it */
    GST_OBJECT_LOCK(self);
    self->built = next;
    self->built_ok = ok;
    self->built_generation = job->generation;
    GST_OBJECT_UNLOCK(self);
    settings_clear(&job->settings);
    g_free(job);
    return NULL;
}

/* Joins a rebuild in flight; its state is kept in `built` (or freed when `discard`). Only
 * the streaming thread (and stop and finalize, after it) joins and reads `built`. */
static void join_builder(CamprojUndistort *self, gboolean discard)
{
    GST_OBJECT_LOCK(self);
    GThread *t = self->builder;
    self->builder = NULL;
    GST_OBJECT_UNLOCK(self);
    if (t)
        g_thread_join(t);
    if (discard && self->built_ok) {
        free_state(&self->built, self->built.shares_ctx);
        self->built_ok = FALSE;
    }
}

/* ---- GstVideoFilter ---- */

static gboolean set_info(GstVideoFilter *filter, GstCaps *incaps, GstVideoInfo *in_info,
                         GstCaps *outcaps, GstVideoInfo *out_info)
{
    CamprojUndistort *self = CAMPROJ_UNDISTORT(filter);
    join_builder(self, TRUE); /* made for the caps these replace */
    GST_OBJECT_LOCK(self);
    gboolean undistort = self->settings.undistort;
    self->in_info = *in_info;
    self->out_info = *out_info;
    self->negotiated = TRUE;
    GST_OBJECT_UNLOCK(self);
    gst_base_transform_set_passthrough(GST_BASE_TRANSFORM(filter), !undistort);
    g_mutex_lock(&self->state_lock);
    gboolean ok = build(self, in_info, out_info);
    g_mutex_unlock(&self->state_lock);
    return ok;
}

static camproj_image_view plane_view(GstVideoFrame *frame, guint plane)
{
    const GstVideoFormatInfo *f = frame->info.finfo;
    guint comp = 0;
    for (guint c = 0; c < GST_VIDEO_FORMAT_INFO_N_COMPONENTS(f); c++)
        if (GST_VIDEO_FORMAT_INFO_PLANE(f, c) == plane) {
            comp = c;
            break;
        }
    guint depth = (guint)GST_VIDEO_FORMAT_INFO_DEPTH(f, comp);
    guint pixel = (guint)GST_VIDEO_FORMAT_INFO_PSTRIDE(f, comp);
    camproj_image_view v = {GST_VIDEO_FRAME_PLANE_DATA(frame, plane),
                            (uint32_t)GST_VIDEO_FRAME_COMP_WIDTH(frame, comp),
                            (uint32_t)GST_VIDEO_FRAME_COMP_HEIGHT(frame, comp),
                            (size_t)GST_VIDEO_FRAME_PLANE_STRIDE(frame, plane),
                            pixel / (depth > 8 ? 2 : 1), depth > 8 ? CAMPROJ_PIXEL_U16 : CAMPROJ_PIXEL_U8};
    return v;
}

/* Component `comp` of an 8-bit frame: where its samples are in their plane. */
typedef struct component_layout {
    guint8 *data;
    gsize stride;
    guint width, height, step, offset;
} component_layout;

static component_layout layout_of(GstVideoFrame *frame, guint comp)
{
    const GstVideoFormatInfo *f = frame->info.finfo;
    guint plane = (guint)GST_VIDEO_FORMAT_INFO_PLANE(f, comp);
    return (component_layout){GST_VIDEO_FRAME_PLANE_DATA(frame, plane),
                              (gsize)GST_VIDEO_FRAME_PLANE_STRIDE(frame, plane),
                              (guint)GST_VIDEO_FRAME_COMP_WIDTH(frame, comp),
                              (guint)GST_VIDEO_FRAME_COMP_HEIGHT(frame, comp),
                              (guint)GST_VIDEO_FORMAT_INFO_PSTRIDE(f, comp),
                              (guint)GST_VIDEO_FORMAT_INFO_POFFSET(f, comp)};
}

static void gather(const component_layout *c, guint8 *packed)
{
    for (guint y = 0; y < c->height; y++) {
        const guint8 *row = c->data + y * c->stride + c->offset;
        for (guint x = 0; x < c->width; x++)
            packed[(gsize)y * c->width + x] = row[(gsize)x * c->step];
    }
}

static void scatter(const guint8 *packed, const component_layout *c)
{
    for (guint y = 0; y < c->height; y++) {
        guint8 *row = c->data + y * c->stride + c->offset;
        for (guint x = 0; x < c->width; x++)
            row[(gsize)x * c->step] = packed[(gsize)y * c->width + x];
    }
}

static gboolean run_slice(const CamprojUndistortSlice *slice, GstVideoFrame *in, GstVideoFrame *out,
                          guint8 *scratch_in, guint8 *scratch_out)
{
    if (!slice->split) {
        camproj_image_view src = plane_view(in, slice->plane), dst = plane_view(out, slice->plane);
        return camproj_undistorter_run(slice->undistorter, &src, &dst) == CAMPROJ_OK;
    }
    /* The library takes 1, 3 or 4 channels of one grid: this component goes alone through
     * packed copies (8-bit: NV12 and YUY2 are). */
    component_layout from = layout_of(in, slice->comp), to = layout_of(out, slice->comp);
    gather(&from, scratch_in);
    camproj_image_view a = {scratch_in, from.width, from.height, from.width, 1, CAMPROJ_PIXEL_U8};
    camproj_image_view b = {scratch_out, to.width, to.height, to.width, 1, CAMPROJ_PIXEL_U8};
    if (camproj_undistorter_run(slice->undistorter, &a, &b) != CAMPROJ_OK)
        return FALSE;
    scatter(scratch_out, &to);
    return TRUE;
}

static GstFlowReturn transform_frame(GstVideoFilter *filter, GstVideoFrame *in, GstVideoFrame *out)
{
    CamprojUndistort *self = CAMPROJ_UNDISTORT(filter);
    /* A change applies from a frame's start, never mid-frame: the rebuild started when it
     * was made is joined (usually done by now) and taken if no later change outdated it;
     * otherwise the state is built here. */
    join_builder(self, FALSE);
    g_mutex_lock(&self->state_lock);
    GST_OBJECT_LOCK(self);
    guint64 generation = self->generation;
    GST_OBJECT_UNLOCK(self);
    if (self->built_ok && self->built_generation == generation) {
        swap_state(self, &self->built, generation);
        self->built_ok = FALSE;
    } else if (self->built_ok) {
        free_state(&self->built, self->built.shares_ctx);
        self->built_ok = FALSE;
    }
    gboolean ok = (self->state_generation == generation && self->state.n_slices > 0) ||
                  build(self, &filter->in_info, &filter->out_info);
    g_mutex_unlock(&self->state_lock);
    if (!ok)
        return GST_FLOW_ERROR;
    for (guint i = 0; i < self->state.n_slices; i++)
        if (!run_slice(&self->state.slices[i], in, out, self->state.scratch_in, self->state.scratch_out)) {
            GST_ELEMENT_ERROR(self, STREAM, FAILED, ("%s", camproj_last_error_message()),
                              ("plane %u", self->state.slices[i].plane));
            return GST_FLOW_ERROR;
        }
    return GST_FLOW_OK;
}

/* ---- caps: the output may have another size than the input ---- */

static GstCaps *transform_caps(GstBaseTransform *trans, GstPadDirection direction, GstCaps *caps,
                               GstCaps *filter)
{
    CamprojUndistort *self = CAMPROJ_UNDISTORT(trans);
    GST_OBJECT_LOCK(self);
    gboolean undistort = self->settings.undistort;
    GST_OBJECT_UNLOCK(self);
    GstCaps *result = gst_caps_copy(caps);
    /* Passthrough keeps the size; otherwise any size on the other side, the same format
     * and rate (fixate_caps picks the size the settings make). */
    for (guint i = 0; undistort && i < gst_caps_get_size(result); i++)
        gst_structure_set(gst_caps_get_structure(result, i), "width", GST_TYPE_INT_RANGE, 1, G_MAXINT,
                          "height", GST_TYPE_INT_RANGE, 1, G_MAXINT, NULL);
    if (filter) {
        GstCaps *both = gst_caps_intersect_full(filter, result, GST_CAPS_INTERSECT_FIRST);
        gst_caps_unref(result);
        result = both;
    }
    return result;
}

/* The output's size for an input of `width` x `height`: the width and height properties
 * (0: the input's), or crop's rectangle; 0 x 0 when the settings cannot make one (set_info
 * then posts why). */
static void output_size(CamprojUndistort *self, gint width, gint height, gint *ow, gint *oh)
{
    CamprojUndistortSettings st = settings_copy(self, NULL);
    *ow = st.width ? (gint)st.width : width;
    *oh = st.height ? (gint)st.height : height;
    if (st.crop && width > 0 && height > 0) {
        camproj_camera cam;
        output_view view;
        gchar *error = NULL;
        if (load_camera(&st, (guint)width, (guint)height, &cam, &error) &&
            output_of(&st, &cam, st.width, st.height, &view, &error))
            *ow = (gint)view.width, *oh = (gint)view.height;
        g_free(error);
    }
    settings_clear(&st);
}

static GstCaps *fixate_caps(GstBaseTransform *trans, GstPadDirection direction, GstCaps *caps,
                            GstCaps *othercaps)
{
    CamprojUndistort *self = CAMPROJ_UNDISTORT(trans);
    othercaps = gst_caps_truncate(gst_caps_make_writable(othercaps));
    GstStructure *in = gst_caps_get_structure(caps, 0), *out = gst_caps_get_structure(othercaps, 0);
    gint width = 0, height = 0, ow, oh;
    gst_structure_get_int(in, "width", &width);
    gst_structure_get_int(in, "height", &height);
    if (direction == GST_PAD_SINK) {
        output_size(self, width, height, &ow, &oh);
        gst_structure_fixate_field_nearest_int(out, "width", ow > 0 ? ow : width);
        gst_structure_fixate_field_nearest_int(out, "height", oh > 0 ? oh : height);
    } else {
        /* Asked for the input of an output: the calibrated size is what works. */
        gst_structure_fixate_field_nearest_int(out, "width", width);
        gst_structure_fixate_field_nearest_int(out, "height", height);
    }
    return gst_caps_fixate(othercaps);
}

static gboolean stop(GstBaseTransform *trans)
{
    CamprojUndistort *self = CAMPROJ_UNDISTORT(trans);
    join_builder(self, TRUE);
    free_state(&self->state, FALSE);
    GST_OBJECT_LOCK(self);
    self->negotiated = FALSE;
    GST_OBJECT_UNLOCK(self);
    return TRUE;
}

/* ---- properties ---- */

static void set_property(GObject *object, guint id, const GValue *value, GParamSpec *pspec)
{
    CamprojUndistort *self = CAMPROJ_UNDISTORT(object);
    CamprojUndistortSettings *st = &self->settings;
    GST_OBJECT_LOCK(self);
    switch (id) {
    case PROP_CALIBRATION: g_free(st->calibration); st->calibration = g_value_dup_string(value); break;
    case PROP_CAMERA: st->camera = g_value_get_uint(value); break;
    case PROP_ALPHA: st->alpha = g_value_get_double(value); break;
    case PROP_BALANCE: st->balance = g_value_get_double(value); break;
    case PROP_FOV_SCALE: st->fov_scale = g_value_get_double(value); break;
    case PROP_INTERPOLATION: st->interpolation = (camproj_interpolation)g_value_get_enum(value); break;
    case PROP_BORDER: st->border = (camproj_border)g_value_get_enum(value); break;
    case PROP_BORDER_COLOR: st->border_color = g_value_get_uint(value); break;
    case PROP_BACKEND: st->backend = (camproj_backend)g_value_get_enum(value); break;
    case PROP_THREADS: st->threads = g_value_get_uint(value); break;
    case PROP_UNDISTORT: st->undistort = g_value_get_boolean(value); break;
    case PROP_VIEW: st->view = (camproj_view_projection)g_value_get_enum(value); break;
    case PROP_FOV: g_free(st->fov); st->fov = g_value_dup_string(value); break;
    case PROP_YAW: st->yaw = g_value_get_double(value); break;
    case PROP_PITCH: st->pitch = g_value_get_double(value); break;
    case PROP_ROLL: st->roll = g_value_get_double(value); break;
    case PROP_WIDTH: st->width = g_value_get_uint(value); break;
    case PROP_HEIGHT: st->height = g_value_get_uint(value); break;
    case PROP_CROP: st->crop = g_value_get_boolean(value); break;
    case PROP_MAX_MAP_ERROR: st->max_map_error = g_value_get_double(value); break;
    default:
        GST_OBJECT_UNLOCK(self);
        G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
        return;
    }
    self->generation++;
    gboolean undistort = st->undistort, crop = st->crop;
    /* While playing, the new state is made at once on a thread of its own, so that the
     * next frame finds it ready (a rebuild still running is joined first; the frame takes
     * only the state of the latest generation). */
    gboolean start = self->negotiated && undistort;
    GST_OBJECT_UNLOCK(self);
    if (start) {
        rebuild_job *job = g_new0(rebuild_job, 1);
        job->self = self;
        job->settings = settings_copy(self, &job->generation);
        GST_OBJECT_LOCK(self);
        /* One rebuild at a time: while one runs, a later change is built by the next
         * frame (which discards the outdated result). */
        if (!self->builder) {
            job->in_info = self->in_info;
            job->out_info = self->out_info;
            self->builder = g_thread_new("camproj-rebuild", rebuild_in_background, job);
            job = NULL;
        }
        GST_OBJECT_UNLOCK(self);
        if (job) {
            settings_clear(&job->settings);
            g_free(job);
        }
    }
    if (id == PROP_UNDISTORT)
        gst_base_transform_set_passthrough(GST_BASE_TRANSFORM(self), !undistort);
    /* Settings that may change the output's size negotiate it again before the next frame
     * (alpha only through crop's rectangle). */
    if (id == PROP_UNDISTORT || id == PROP_WIDTH || id == PROP_HEIGHT || id == PROP_CROP ||
        (id == PROP_ALPHA && crop) || id == PROP_CALIBRATION || id == PROP_CAMERA)
        gst_base_transform_reconfigure_src(GST_BASE_TRANSFORM(self));
}

static void get_property(GObject *object, guint id, GValue *value, GParamSpec *pspec)
{
    CamprojUndistort *self = CAMPROJ_UNDISTORT(object);
    const CamprojUndistortSettings *st = &self->settings;
    GST_OBJECT_LOCK(self);
    switch (id) {
    case PROP_CALIBRATION: g_value_set_string(value, st->calibration); break;
    case PROP_CAMERA: g_value_set_uint(value, st->camera); break;
    case PROP_ALPHA: g_value_set_double(value, st->alpha); break;
    case PROP_BALANCE: g_value_set_double(value, st->balance); break;
    case PROP_FOV_SCALE: g_value_set_double(value, st->fov_scale); break;
    case PROP_INTERPOLATION: g_value_set_enum(value, (gint)st->interpolation); break;
    case PROP_BORDER: g_value_set_enum(value, (gint)st->border); break;
    case PROP_BORDER_COLOR: g_value_set_uint(value, st->border_color); break;
    case PROP_BACKEND: g_value_set_enum(value, (gint)st->backend); break;
    case PROP_THREADS: g_value_set_uint(value, st->threads); break;
    case PROP_UNDISTORT: g_value_set_boolean(value, st->undistort); break;
    case PROP_VIEW: g_value_set_enum(value, (gint)st->view); break;
    case PROP_FOV: g_value_set_string(value, st->fov); break;
    case PROP_YAW: g_value_set_double(value, st->yaw); break;
    case PROP_PITCH: g_value_set_double(value, st->pitch); break;
    case PROP_ROLL: g_value_set_double(value, st->roll); break;
    case PROP_WIDTH: g_value_set_uint(value, st->width); break;
    case PROP_HEIGHT: g_value_set_uint(value, st->height); break;
    case PROP_CROP: g_value_set_boolean(value, st->crop); break;
    case PROP_MAX_MAP_ERROR: g_value_set_double(value, st->max_map_error); break;
    default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec); break;
    }
    GST_OBJECT_UNLOCK(self);
}

static void finalize(GObject *object)
{
    CamprojUndistort *self = CAMPROJ_UNDISTORT(object);
    join_builder(self, TRUE);
    free_state(&self->state, FALSE);
    g_mutex_clear(&self->state_lock);
    g_free(self->settings.calibration);
    g_free(self->settings.fov);
    G_OBJECT_CLASS(camproj_undistort_parent_class)->finalize(object);
}

static void camproj_undistort_init(CamprojUndistort *self)
{
    g_mutex_init(&self->state_lock);
    self->settings = (CamprojUndistortSettings){
        .alpha = -1, .balance = -1, .fov_scale = 1, .border_color = 0xff000000, .undistort = TRUE};
}

static void camproj_undistort_class_init(CamprojUndistortClass *klass)
{
    GObjectClass *object = G_OBJECT_CLASS(klass);
    GstElementClass *element = GST_ELEMENT_CLASS(klass);
    GstBaseTransformClass *base = GST_BASE_TRANSFORM_CLASS(klass);
    GstVideoFilterClass *filter = GST_VIDEO_FILTER_CLASS(klass);
    GST_DEBUG_CATEGORY_INIT(camproj_undistort_debug, "camprojundistort", 0, "camproj undistortion");
    object->set_property = set_property;
    object->get_property = get_property;
    object->finalize = finalize;
    const GParamFlags rw = G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING;
    g_object_class_install_property(object, PROP_CALIBRATION,
        g_param_spec_string("calibration", "Calibration file",
                            "A calibration camproj reads (OpenCV YAML/JSON, ROS, COLMAP, or a Kalibr or "
                            "Basalt rig), calibrated at the stream's size or an integer multiple of it "
                            "(binning)", NULL, rw));
    g_object_class_install_property(object, PROP_CAMERA,
        g_param_spec_uint("camera", "Camera", "The camera of a rig file, from 0", 0, 15, 0, rw));
    g_object_class_install_property(object, PROP_ALPHA,
        g_param_spec_double("alpha", "Alpha",
                            "cv::getOptimalNewCameraMatrix's alpha: 0 keeps only valid pixels, 1 every "
                            "source pixel; -1 keeps the calibrated camera matrix (cv::undistort)",
                            -1, 1, -1, rw));
    g_object_class_install_property(object, PROP_BALANCE,
        g_param_spec_double("balance", "Balance",
                            "cv::fisheye::estimateNewCameraMatrixForUndistortRectify's balance in [0, 1] "
                            "(0 fills the image); -1: not used. Excludes alpha", -1, 1, -1, rw));
    g_object_class_install_property(object, PROP_FOV_SCALE,
        g_param_spec_double("fov-scale", "Field of view scale",
                            "With balance: divides the new focal length (above 1 a wider view)",
                            1e-3, 1e3, 1, rw));
    g_object_class_install_property(object, PROP_INTERPOLATION,
        g_param_spec_enum("interpolation", "Interpolation", "How source pixels are sampled",
                          interpolation_type(), CAMPROJ_INTERPOLATION_BILINEAR, rw));
    g_object_class_install_property(object, PROP_BORDER,
        g_param_spec_enum("border", "Border",
                          "Output pixels that map outside the source: constant (border-color) or "
                          "replicate (the nearest edge pixel)", border_type(), CAMPROJ_BORDER_CONSTANT, rw));
    g_object_class_install_property(object, PROP_BORDER_COLOR,
        g_param_spec_uint("border-color", "Border colour",
                          "The constant border's colour, 0xAARRGGBB (converted to the stream's "
                          "colorimetry for YUV)", 0, G_MAXUINT32, 0xff000000, rw));
    g_object_class_install_property(object, PROP_BACKEND,
        g_param_spec_enum("backend", "Backend",
                          "Where frames are undistorted: cpu, vulkan, or auto (Vulkan on a real GPU)",
                          backend_type(), CAMPROJ_BACKEND_AUTO, rw));
    g_object_class_install_property(object, PROP_THREADS,
        g_param_spec_uint("threads", "Threads", "CPU threads; 0: one per processor", 0, 1024, 0, rw));
    g_object_class_install_property(object, PROP_UNDISTORT,
        g_param_spec_boolean("undistort", "Undistort",
                             "FALSE passes buffers through untouched, without a copy", TRUE, rw));
    g_object_class_install_property(object, PROP_VIEW,
        g_param_spec_enum("view", "View projection",
                          "The output's projection: pinhole, or for lenses that see 180 degrees and more "
                          "cylindrical, equirectangular or stereographic (with fov and a turn)",
                          view_type(), CAMPROJ_VIEW_PINHOLE, rw));
    g_object_class_install_property(object, PROP_FOV,
        g_param_spec_string("fov", "Field of view",
                            "The output's field of view, HxV in degrees, with view or a turn (defaults: "
                            "pinhole 90x70, cylindrical 360x120, equirectangular 360x180, stereographic "
                            "180x180); it sets the new camera matrix", NULL, rw));
    g_object_class_install_property(object, PROP_YAW,
        g_param_spec_double("yaw", "Yaw", "Turns the output's view to the right, degrees", -360, 360, 0, rw));
    g_object_class_install_property(object, PROP_PITCH,
        g_param_spec_double("pitch", "Pitch", "Turns the output's view up, degrees", -360, 360, 0, rw));
    g_object_class_install_property(object, PROP_ROLL,
        g_param_spec_double("roll", "Roll", "Turns the output's view clockwise, degrees", -360, 360, 0, rw));
    g_object_class_install_property(object, PROP_WIDTH,
        g_param_spec_uint("width", "Width", "The output's width in pixels; 0: the input's (or downstream's)",
                          0, 65535, 0, rw));
    g_object_class_install_property(object, PROP_HEIGHT,
        g_param_spec_uint("height", "Height", "The output's height in pixels; 0: the input's (or downstream's)",
                          0, 65535, 0, rw));
    g_object_class_install_property(object, PROP_CROP,
        g_param_spec_boolean("crop", "Crop",
                             "Output only alpha's rectangle of valid pixels (cv::getOptimalNewCameraMatrix's "
                             "validPixROI), with caps of its size; needs alpha", FALSE, rw));
    g_object_class_install_property(object, PROP_MAX_MAP_ERROR,
        g_param_spec_double("max-map-error", "Maximum map error",
                            "0: the exact map; else a compact map (a grid interpolated per row, "
                            "kilobytes instead of megabytes) whose source positions are within "
                            "this many pixels of the exact map's, e.g. 0.01",
                            0, 1, 0, rw));
    GstCaps *caps = gst_caps_from_string(GST_VIDEO_CAPS_MAKE(FORMATS));
    gst_element_class_add_pad_template(element, gst_pad_template_new("sink", GST_PAD_SINK, GST_PAD_ALWAYS, caps));
    gst_element_class_add_pad_template(element, gst_pad_template_new("src", GST_PAD_SRC, GST_PAD_ALWAYS, caps));
    gst_caps_unref(caps);
    gst_element_class_set_static_metadata(
        element, "camproj undistortion", "Filter/Effect/Video",
        "Undistorts frames with a calibrated camera's lens (camproj: exact interpolation, CPU or "
        "Vulkan)", "camproj authors");
    base->stop = stop;
    base->transform_caps = transform_caps;
    base->fixate_caps = fixate_caps;
    filter->set_info = set_info;
    filter->transform_frame = transform_frame;
}
