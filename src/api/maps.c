/* Undistortion maps: validate the camera, options and output images once, fold the
 * rectification into the camera, and hand the backend packed views. Padded output rows go
 * through one packed temporary (a map is built once, so the copy is negligible). */
#include "camproj/maps.h"

#include <stdlib.h>
#include <string.h>

#include "api/context_internal.h"
#include "api/images.h"
#include "api/maps_internal.h"
#include "api/points_internal.h"
#include "camproj/transform.h"
#include "core/camera_internal.h"
#include "core/error.h"
#include "core/linalg.h"

typedef struct map_output {
    const camproj_image_view *view; /* the caller's, NULL when absent */
    cp_image image;                 /* the checked view */
    size_t elem;                    /* bytes per pixel */
    size_t row;                     /* bytes per packed row */
    unsigned char *temp;            /* packed temporary for padded rows, or NULL */
    cp_view packed;                 /* what the backend writes */
} map_output;

static camproj_status check_output(const camproj_image_view *v, camproj_pixel_type type,
                                   unsigned channels, uint32_t w, uint32_t h, const char *name,
                                   map_output *out)
{
    memset(out, 0, sizeof *out);
    if (v->width != w || v->height != h)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s is %ux%u, the map is %ux%u", name,
                        v->width, v->height, w, h);
    if (v->type != type || v->channels != channels)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s must be %s with %u channel%s", name,
                        type == CAMPROJ_PIXEL_F32 ? "F32" : "U8", channels,
                        channels == 1 ? "" : "s");
    CP_TRY(cp_check_image(v, channels, name, &out->image));
    out->elem = out->image.scalar_size * channels;
    out->row = out->image.row_bytes;
    out->view = v;
    return CAMPROJ_OK;
}

/* The backend's packed view of an output: the caller's memory if its rows are packed. */
static camproj_status pack(map_output *o, unsigned components, size_t n)
{
    if (o->view == NULL)
        return CAMPROJ_OK;
    unsigned char *data = o->view->data;
    if (o->view->stride != o->row) {
        if (n > SIZE_MAX / o->elem)
            return cp_error(CAMPROJ_ERROR_SIZE_OVERFLOW, "the map does not fit in memory");
        o->temp = malloc(n * o->elem);
        if (o->temp == NULL)
            return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate %zu bytes for the map",
                            n * o->elem);
        data = o->temp;
    }
    o->packed = (cp_view){
        data,
        n,
        o->elem,
        o->view->type == CAMPROJ_PIXEL_F32 ? CAMPROJ_SCALAR_FLOAT32 : CAMPROJ_SCALAR_UINT8,
        components,
        o->elem};
    return CAMPROJ_OK;
}

static void unpack(const map_output *o)
{
    if (o->temp == NULL)
        return;
    unsigned char *dst = o->view->data;
    for (uint32_t r = 0; r < o->view->height; r++)
        memcpy(dst + (size_t)r * o->view->stride, o->temp + (size_t)r * o->row, o->row);
}

camproj_status cp_prepare_map_camera(const camproj_camera *camera,
                                     const camproj_map_options *options, cp_camera *cam,
                                     cp_rectify *ideal)
{
    CP_CHECK_NOT_NULL(camera, "camera");
    memset(ideal, 0, sizeof *ideal);
    CP_TRY(cp_prepare_camera(camera, cam));
    if (camera->model == CAMPROJ_CAMERA_AFFINE)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "an affine camera has no lens and no normalised image plane to map");

    /* The new camera, and the rectification folded into the camera's rotation: the ray
     * of a new pixel reaches the camera as R^-1 ray (OpenCV inverts R, rotation or not). */
    const camproj_intrinsics *k =
        options && options->new_intrinsics ? options->new_intrinsics : &camera->intrinsics;
    CP_TRY(cp_check_intrinsics(k, "options.new_intrinsics"));
    ideal->fx = k->fx;
    ideal->fy = k->fy;
    ideal->skew = k->skew;
    ideal->cx = k->cx;
    ideal->cy = k->cy;
    const camproj_view_projection view = options ? options->projection : CAMPROJ_VIEW_PINHOLE;
    if ((unsigned)view > CAMPROJ_VIEW_STEREOGRAPHIC)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.projection %d is not a view projection", (int)view);
    if (view != CAMPROJ_VIEW_PINHOLE && camera->model != CAMPROJ_CAMERA_PERSPECTIVE)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "options.projection: a weak perspective camera has only the pinhole "
                        "view (its rays are all parallel)");
    ideal->view = (cp_uint)view;
    camproj_mat3 rinv = cp_mat3_eye();
    if (options && options->rectification) {
        if (!cp_all_finite(&options->rectification->m[0][0], 9))
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                            "options.rectification has a non-finite entry");
        if (camproj_mat3_inverse(*options->rectification, &rinv) != CAMPROJ_OK)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "options.rectification is singular");
    }
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++)
            cam->rot[i * 3 + j] = rinv.m[i][j];
        cam->trans[i] = 0.0;
    }
    cam->flags &= ~CP_FLAG_IMAGE_BOUNDS;
    return CAMPROJ_OK;
}

static camproj_status map_checked(camproj_context *ctx, const camproj_camera *camera,
                                  const camproj_map_options *options,
                                  const camproj_map_outputs *outputs, camproj_point_counts *counts,
                                  map_output out[4])
{
    cp_set_last_kernel_time(0);
    CP_CHECK_NOT_NULL(outputs, "outputs");
    cp_map_job job;
    memset(&job, 0, sizeof job);
    CP_TRY(cp_prepare_map_camera(camera, options, &job.camera, &job.ideal));

    /* The outputs: interleaved or planar, optional status, all one size. */
    const bool planar = outputs->xy.data == NULL;
    const camproj_image_view *ref = planar ? &outputs->x : &outputs->xy;
    if (ref->data == NULL)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT,
                        "outputs: give an interleaved map (xy) or two planar maps (x, y)");
    uint32_t w = ref->width, h = ref->height;
    if (w == 0 || h == 0)
        return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "the map is %ux%u: sizes must be positive",
                        w, h);
    if (planar) {
        if (outputs->y.data == NULL)
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "outputs.y is missing");
        CP_TRY(check_output(&outputs->x, CAMPROJ_PIXEL_F32, 1, w, h, "outputs.x", &out[1]));
        CP_TRY(check_output(&outputs->y, CAMPROJ_PIXEL_F32, 1, w, h, "outputs.y", &out[2]));
    } else {
        CP_TRY(check_output(&outputs->xy, CAMPROJ_PIXEL_F32, 2, w, h, "outputs.xy", &out[0]));
    }
    if (outputs->status.data)
        CP_TRY(
            check_output(&outputs->status, CAMPROJ_PIXEL_U8, 1, w, h, "outputs.status", &out[3]));
    static const char *const names[4] = {"outputs.xy", "outputs.x", "outputs.y", "outputs.status"};
    for (int a = 0; a < 4; a++)
        for (int b = a + 1; b < 4; b++)
            if (out[a].view && out[b].view && cp_images_overlap(&out[a].image, &out[b].image))
                return cp_error(CAMPROJ_ERROR_BUFFER_OVERLAP, "%s overlaps %s", names[a], names[b]);
    if ((size_t)w > SIZE_MAX / h)
        return cp_error(CAMPROJ_ERROR_SIZE_OVERFLOW, "a %ux%u map does not fit in memory", w, h);
    size_t n = (size_t)w * h;
    CP_TRY(pack(&out[0], 2, n));
    CP_TRY(pack(&out[1], 1, n));
    CP_TRY(pack(&out[2], 1, n));
    CP_TRY(pack(&out[3], 1, n));
    job.width = w;
    job.height = h;
    job.xy = out[0].packed;
    job.x = out[1].packed;
    job.y = out[2].packed;
    job.status = out[3].packed;
    cp_counts local = {0};
    CP_TRY(ctx->ops->undistort_map(ctx, &job, local));
    for (int a = 0; a < 4; a++)
        if (out[a].view)
            unpack(&out[a]);
    cp_copy_counts(counts, local);
    return CAMPROJ_OK;
}

camproj_map_options camproj_map_options_default(void)
{
    camproj_map_options o;
    memset(&o, 0, sizeof o);
    return o;
}

camproj_status camproj_undistort_map(camproj_context *ctx, const camproj_camera *camera,
                                     const camproj_map_options *options,
                                     const camproj_map_outputs *outputs,
                                     camproj_point_counts *counts)
{
    CP_CHECK_NOT_NULL(ctx, "ctx");
    map_output out[4];
    memset(out, 0, sizeof out);
    camproj_status s = map_checked(ctx, camera, options, outputs, counts, out);
    for (int a = 0; a < 4; a++)
        free(out[a].temp);
    return cp_report(ctx, __func__, s);
}
