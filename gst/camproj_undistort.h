/* camprojundistort: a GstVideoFilter that undistorts each frame with a camproj_undistorter
 * (one per plane), built from a calibration file when the caps are known and rebuilt once
 * when a property changes. A thin layer over the public C API. */
#ifndef CAMPROJ_GST_UNDISTORT_H
#define CAMPROJ_GST_UNDISTORT_H

#include <gst/gst.h>
#include <gst/video/gstvideofilter.h>
#include <gst/video/video.h>

#include "camproj/camproj.h"

G_BEGIN_DECLS

#define CAMPROJ_TYPE_UNDISTORT (camproj_undistort_get_type())
G_DECLARE_FINAL_TYPE(CamprojUndistort, camproj_undistort, CAMPROJ, UNDISTORT, GstVideoFilter)

/* The most undistorters a frame needs: I420's three planes, NV12's luma and its two
 * interleaved chroma components, YUY2's three components. */
#define CAMPROJ_GST_MAX_SLICES 3

/* What one undistorter does: plane `plane` whole (1, 3 or 4 channels of one grid), or,
 * for a plane whose components the library cannot take as channels (NV12's two
 * interleaved chroma components, YUY2's luma and half-width chroma), component `comp`,
 * gathered into and scattered back from the scratch images. */
typedef struct CamprojUndistortSlice {
    camproj_undistorter *undistorter;
    guint plane;
    guint comp;       /* of a split plane */
    gboolean split;
} CamprojUndistortSlice;

/* The element's settings, as its properties hold them (read and written under the object
 * lock). */
typedef struct CamprojUndistortSettings {
    gchar *calibration;   /* file path; NULL: none (negotiation fails) */
    guint camera;         /* a rig's camera index */
    gdouble alpha;        /* -1: the calibrated K; [0, 1]: cv::getOptimalNewCameraMatrix */
    gdouble balance;      /* -1: not used; [0, 1]: cv::fisheye's new camera matrix */
    gdouble fov_scale;    /* > 0, with balance */
    camproj_interpolation interpolation;
    camproj_border border;
    guint border_color;   /* 0xAARRGGBB, for the constant border */
    camproj_backend backend;
    guint threads;        /* 0: one per processor */
    gboolean undistort;   /* false: buffers pass through untouched */
    camproj_view_projection view;
    gchar *fov;           /* "HxV" degrees; NULL: the view's default */
    gdouble yaw, pitch, roll; /* degrees */
    guint width, height;  /* the output's size; 0: the input's */
    gboolean crop;        /* the output is alpha's rectangle of valid pixels */
    gdouble max_map_error; /* pixels; 0: the exact map, else a compact one (undistorter.h) */
} CamprojUndistortSettings;

/* What frames run with: the context and the undistorters of one set of settings and caps. */
typedef struct CamprojUndistortState {
    camproj_context *ctx;
    gboolean shares_ctx; /* ctx is the previous state's, handed over when this replaces it */
    camproj_backend backend;
    guint threads;
    CamprojUndistortSlice slices[CAMPROJ_GST_MAX_SLICES];
    guint n_slices;
    /* Split planes' components, source and result (one component, the plane's size). */
    guint8 *scratch_in, *scratch_out;
    gsize scratch_size;
} CamprojUndistortState;

struct _CamprojUndistort {
    GstVideoFilter parent;
    /* Under the object lock: the settings, their generation (one more each change), and
     * the negotiated caps' infos, which a rebuild in the background is made for. */
    CamprojUndistortSettings settings;
    guint64 generation;
    gboolean negotiated;
    GstVideoInfo in_info, out_info;
    /* What frames run with, and the generation it was made of: replaced by the streaming
     * thread only, with state_lock held, which a rebuild holds while it reads the state's
     * context (the order: state_lock, then the object lock). */
    GMutex state_lock;
    CamprojUndistortState state;
    guint64 state_generation;
    /* A rebuild started when a setting changed while playing (under the object lock):
     * joined before the next frame, which takes its result if it is still current. */
    GThread *builder;
    CamprojUndistortState built;
    gboolean built_ok;
    guint64 built_generation;
};

G_END_DECLS

#endif
