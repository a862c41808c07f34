/**
 * @file camproj/color_accumulator.h
 * @brief The colour of each point of a cloud from many posed photographs: each point takes
 *        its colour from the view that sees it best, never from one that sees a surface in
 *        front of it.
 *
 * An accumulator is made for one cloud; views (a camera and its photograph, and
 * optionally a depth image) are added one at a time, in any order and from several
 * threads; two accumulators of the same cloud can be merged; the result is read at any
 * time. Each view samples the points it sees as camproj_sample_colors() does
 * (camproj/colors.h), with its interpolation, border and occlusion rules, on the context's
 * backend.
 *
 * Which view wins a point (camproj_view_choice) is decided by a score computed in double
 * from the point, the camera and the normal alone, rounded to float32; the smaller score
 * wins, and equal scores go to the lower view index. Sums for the mean are exact integers.
 * So the result is the same bytes whatever the order in which views are added, the thread
 * count or the merge tree: a distributed run can be checked against a local one.
 *
 * Cost follows visibility. The cloud is cut into tiles of consecutive points
 * (`tile_points`), each with its bounding box; a view tests only the tiles its cone meets
 * (the cone around the optical axis that holds every ray of its image, from the image's
 * border; a lens that sees 180 degrees or more, and the parallel projections, meet every
 * tile). Clouds in spatial order (a scan's order, or sorted into cells) make tight tiles;
 * the result does not depend on the order, only the cost does.
 *
 * Thread-safety: camproj_color_accumulator_add_view() and
 * camproj_color_accumulator_merge() (into it) may be called on one accumulator from several
 * threads at once; camproj_color_accumulator_get_result() must not run concurrently with
 * them on the same accumulator. Different accumulators are independent.
 */
#ifndef CAMPROJ_COLOR_ACCUMULATOR_H
#define CAMPROJ_COLOR_ACCUMULATOR_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "camproj/camera.h"
#include "camproj/context.h"
#include "camproj/image.h"
#include "camproj/points.h"
#include "camproj/remap.h"
#include "camproj/status.h"
#include "camproj/visibility.h"

#ifdef __cplusplus
extern "C" {
#endif

/** How a point's colour is chosen among the views that see it (visible: in the image and
 *  not occluded). */
typedef enum camproj_view_choice {
    /** The view whose camera centre is nearest the point (the range |X_c|; for weak
     *  perspective and affine cameras, the depth X_c.z). The default. */
    CAMPROJ_CHOICE_NEAREST = 0,
    /** The view in which the point lies nearest the image centre, as the angle between the
     *  optical axis and the ray (1 - cos of it), so away from strong distortion and
     *  vignetting; for weak perspective and affine cameras, the distance from the
     *  camera's z axis. */
    CAMPROJ_CHOICE_CENTRAL = 1,
    /** The mean colour over every view that sees the point, rounded to the nearest integer
     *  (halves up): U8 and U16 images only. The view index reported is the lowest that
     *  saw it. */
    CAMPROJ_CHOICE_MEAN = 2,
    /** The view whose ray meets the surface most squarely: the smallest angle between the
     *  point's normal (`normals`, either orientation) and the ray to the camera centre.
     *  A zero or non-finite normal scores as perpendicular. */
    CAMPROJ_CHOICE_FRONTAL = 3,
} camproj_view_choice;

/** "nearest", "central", "mean", "frontal"; "unknown" otherwise. Never NULL. */
CAMPROJ_API const char *camproj_view_choice_name(camproj_view_choice choice);
/** The choice a name of camproj_view_choice_name() names; false otherwise. */
CAMPROJ_API bool camproj_view_choice_parse(const char *name, camproj_view_choice *out);

/** Options of camproj_color_accumulator_create() (zero-initialised: nearest, bilinear,
 *  constant border 0, occlusion-aware with the default tolerances, 65536-point tiles). */
typedef struct camproj_color_accumulator_options {
    camproj_view_choice choice;
    /** Interpolation and border rule, as camproj_remap(). TRANSPARENT borders are refused
     *  (a point has no value of its own to keep). */
    camproj_remap_options sampling;
    /** The occlusion test's tolerances, and how a view's depth image is rendered when
     *  add_view is given none (camproj/visibility.h). */
    camproj_visibility_options visibility;
    /** Colour every point a view's image contains, hidden or not (no occlusion test). */
    bool no_occlusion;
    /** CAMPROJ_CHOICE_FRONTAL only (required there, refused otherwise): one normal per
     *  point (3 components, world frame), read during the calls as the points are. */
    camproj_input_view normals;
    /** Points per tile; 0 means 65536. */
    size_t tile_points;
} camproj_color_accumulator_options;

/** The defaults (the zero-initialised struct). */
CAMPROJ_API camproj_color_accumulator_options camproj_color_accumulator_options_default(void);

/**
 * Whether any point of the world box [lo, hi] may project within `margin` pixels (>= 0) of
 * the image of `camera` (which has an image size): false only when none can, by the cone
 * and side planes views test tiles with; true for a lens that sees 180 degrees or more, a
 * parallel projection, or a box with an infinite corner. For callers that tile a cloud
 * themselves (a cluster's chunks, an octree's nodes). Writes `*out`. INVALID_ARGUMENT for
 * a camera without an image size, a negative or non-finite margin, or lo not <= hi (NaN).
 */
CAMPROJ_API camproj_status camproj_camera_may_see_box(const camproj_camera *camera, camproj_vec3 lo,
                                                      camproj_vec3 hi, double margin, bool *out);

/** An accumulator of the views of one cloud. Opaque. */
typedef struct camproj_color_accumulator camproj_color_accumulator;

/**
 * Makes an accumulator for `points` (3 components, world frame, float32 or float64, any
 * stride) and photographs of `pixel_type` (U8, U16 or F32) with `channels` (1, 3 or 4)
 * channels. One pass over the points computes the tiles' boxes.
 *
 * Ownership: the points (and normals) are not copied: they must stay valid and unchanged
 * until the accumulator is destroyed. The accumulator refers to `ctx`, which must outlive
 * it (camproj_context_destroy() aborts with a message otherwise).
 * Memory: per point 1 byte, 4 bytes of view index and count, and per choice the winner's
 * colour and a 4-byte score (nearest, central, frontal) or 8 bytes per channel (mean);
 * about 100 bytes per tile.
 * Fails on: invalid views or options; F32 images with the mean (UNSUPPORTED); allocation
 * failure.
 */
CAMPROJ_API camproj_status camproj_color_accumulator_create(
    camproj_context *ctx, const camproj_input_view *points, camproj_pixel_type pixel_type,
    unsigned channels, const camproj_color_accumulator_options *options,
    camproj_color_accumulator **out);

/** Frees it. NULL is a no-op. */
CAMPROJ_API void camproj_color_accumulator_destroy(camproj_color_accumulator *accumulator);

/**
 * Adds view `view_index` (any value below UINT32_MAX, each at most once per accumulator
 * and its merges): `camera` (with an image size, which `image` must have) and its
 * photograph. `depth` is the depth image to test occlusion against (as
 * camproj_point_visibility() reads one, in the options' measure), or NULL to render it
 * from the tiles the view meets (the same image as from the whole cloud: a point outside
 * the cone writes no pixel of the image). Ignored with `no_occlusion`.
 *
 * Fails, with the accumulator unchanged, on: invalid arguments; an image or depth image of
 * another size, type or channel count; a view index already added. A failure of the
 * backend part-way (DEVICE_LOST, OUT_OF_MEMORY) may leave the view's points of some tiles
 * added: destroy the accumulator or start it again.
 * Memory: a batch of 1048576 points (or one tile, if larger) at a time: gathered where its
 * tiles are not consecutive (24 bytes a point), its samples, statuses and scores; when
 * rendering, two float32 images of the view's size.
 */
CAMPROJ_API camproj_status camproj_color_accumulator_add_view(
    camproj_color_accumulator *accumulator, uint32_t view_index, const camproj_camera *camera,
    const camproj_image_view *image, const camproj_image_view *depth);

/**
 * Renders the depth image of the accumulator's points as `camera` (with an image size)
 * sees them into `depth` (F32, one channel, the camera's image size), keeping at each
 * pixel the nearer of what `depth` holds and what is rendered (NaN is empty: start from an
 * image of NaN). The points are those of the tiles the view's cone meets, with the
 * options' depth rules (`visibility.depth`, its `empty_value` aside), so this is the image
 * add_view() renders itself; for a cloud in parts, one accumulator a part, every part
 * rendered into one image gives the whole cloud's, which add_view() then takes for each
 * part: how a cloud larger than memory is coloured a part at a time, with one depth image
 * per view held. `*met` (may be NULL): whether any tile met the view.
 * Fails, with `depth` unchanged, on invalid arguments (an image of another size or type,
 * or overlapping the points); on a failure of the backend, too, nothing is combined.
 * Thread-safety: may run at any time and from several threads, also during add_view() (it
 * reads the points and their tiles only, which do not change).
 * Memory: as add_view()'s rendering, and one more float32 image of the view's size.
 */
CAMPROJ_API camproj_status camproj_color_accumulator_render_depth(
    const camproj_color_accumulator *accumulator, const camproj_camera *camera,
    const camproj_image_view *depth, bool *met);

/**
 * Merges `other` (of the same cloud size, pixel type, channels and choice; its views none
 * of this one's) into `accumulator`, as if its views had been added here. `other` is not
 * changed. Fails, with nothing changed, on a mismatch or a view both hold.
 */
CAMPROJ_API camproj_status camproj_color_accumulator_merge(camproj_color_accumulator *accumulator,
                                                           const camproj_color_accumulator *other);

/** The view index of a point no view coloured. */
#define CAMPROJ_NO_VIEW UINT32_MAX

/** Where camproj_color_accumulator_get_result() writes; every part but `values` optional. */
typedef struct camproj_color_accumulator_outputs {
    /** Per point, the colour: `channels` values of the pixel type, `stride` bytes apart,
     *  room for `count` points (as camproj_color_outputs). Points no view coloured get
     *  zeros (U8, U16) or NaN (F32). */
    void *values;
    size_t count;
    size_t stride;
    /** Optional (NULL for none): per point the chosen view's index, CAMPROJ_NO_VIEW where
     *  none; `views_stride` bytes apart (0 means packed). */
    uint32_t *views;
    size_t views_stride;
    /** Optional (NULL for none): per point how many views saw it; `view_counts_stride`
     *  bytes apart (0 means packed). */
    uint32_t *view_counts;
    size_t view_counts_stride;
    /** Optional (NULL data): one camproj_point_status byte per point: OK (coloured),
     *  OCCLUDED (inside the image of a view, hidden in every view whose image holds it),
     *  OUTSIDE_IMAGE (in no view's image: outside it, behind the camera or outside the
     *  lens's domain), NONFINITE (a coordinate of the point is not finite). */
    camproj_output_view status;
} camproj_color_accumulator_outputs;

/**
 * Writes the result so far (the accumulator is not changed; views may be added after).
 * `counts` (may be NULL) gets the statuses' counts. Fails, with nothing written, on
 * outputs too small or overlapping each other or the points.
 */
CAMPROJ_API camproj_status camproj_color_accumulator_get_result(
    const camproj_color_accumulator *accumulator, const camproj_color_accumulator_outputs *outputs,
    camproj_point_counts *counts);

/** What the views added so far cost (merged accumulators' included): for progress reports
 *  and for seeing how much the tiles save. */
typedef struct camproj_color_accumulator_stats {
    size_t views;
    /** Tiles (with a finite point) tested by the views, and skipped because their cone
     *  missed them: tested + skipped = views x the tiles with a finite point. */
    size_t tiles_tested, tiles_skipped;
    /** Points the views projected and sampled. */
    size_t points_tested;
} camproj_color_accumulator_stats;

/** Fills `out` (not NULL). May run while views are being added. */
CAMPROJ_API camproj_status camproj_color_accumulator_get_stats(
    const camproj_color_accumulator *accumulator, camproj_color_accumulator_stats *out);

#ifdef __cplusplus
}
#endif

#endif
