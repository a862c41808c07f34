/* Internal: the one seam between the public API and the backends.
 *
 * Public entry points (src/api/) validate every argument once, prepare the camera and turn
 * the caller's views into a job; a backend only executes jobs. Backends therefore never
 * see invalid input, and the public API does not change with the backend. The host layer
 * (src/host/), which runs the same work for every backend, reaches the backend only
 * through this table too. */
#ifndef CAMPROJ_BACKEND_H
#define CAMPROJ_BACKEND_H

#include <stddef.h>

#include "api/images.h"
#include "api/views.h"
#include "camproj/context.h"
#include "camproj/depth.h"
#include "core/model.h"

typedef struct cp_project_job {
    cp_camera camera;
    cp_view points; /* 3 components */
    cp_view pixels; /* 2 components */
    cp_view depth;  /* optional */
    cp_view status; /* optional */
} cp_project_job;

typedef struct cp_unproject_job {
    cp_camera camera;
    cp_view pixels; /* 2 components */
    cp_view depths; /* 1 component */
    cp_view points; /* 3 components */
    cp_view status; /* optional */
    cp_uint max_iterations;
    double tolerance; /* pixels */
} cp_unproject_job;

typedef struct cp_undistort_job {
    cp_camera camera;
    cp_rectify rectify;
    cp_view pixels; /* 2 components */
    cp_view points; /* 2 components */
    cp_view status; /* optional */
    cp_uint max_iterations;
    double tolerance; /* pixels */
} cp_undistort_job;

/* An undistortion map over width x height pixels, row-major, as packed 1D views of
 * width * height elements. */
typedef struct cp_map_job {
    cp_camera camera; /* rotation R^T, no translation, no image bounds (cp_map_source) */
    cp_rectify ideal; /* the new intrinsics in fx .. cy */
    uint32_t width, height;
    cp_view xy;     /* 2 components, or absent (data NULL) */
    cp_view x, y;   /* 1 component each, used when xy is absent */
    cp_view status; /* optional */
} cp_map_job;

/* Where a remap reads its source positions: the caller's map, a map the backend keeps
 * (an undistorter's), none at all (fused: computed per pixel through cp_map_source), or
 * a compact map interpolated per row (host/compact_map.h; backends with
 * remap_reads_grid only). */
typedef enum cp_remap_source {
    CP_REMAP_FROM_MAP = 0,
    CP_REMAP_FROM_RESIDENT = 1,
    CP_REMAP_FUSED = 2,
    CP_REMAP_FROM_GRID = 3,
} cp_remap_source;

struct cp_compact_map;

typedef struct cp_remap_job {
    cp_image src, dst; /* same type and channels; dst never overlaps src or the map */
    cp_remap_source source;
    /* CP_REMAP_FROM_MAP: x of pixel (u, v) at map_x + v * map_stride + u * map_step floats,
     * y likewise from map_y; NaN where there is no source. */
    const float *map_x, *map_y;
    size_t map_step;   /* floats */
    size_t map_stride; /* floats */
    /* CP_REMAP_FROM_RESIDENT: the backend's map (cp_backend_ops.map_resident_create). */
    const void *resident;
    /* CP_REMAP_FROM_GRID: the compact map (its rows hold every position). */
    const struct cp_compact_map *grid;
    /* CP_REMAP_FUSED (and resident maps): as cp_map_job. */
    cp_camera camera;
    cp_rectify ideal;
    unsigned interpolation; /* camproj_interpolation */
    unsigned border;        /* camproj_border */
    float border_value[4];  /* already rounded and saturated to the pixel type */
} cp_remap_job;

/* Per-status counters every job fills (zeroed by the caller). */
typedef size_t cp_counts[CAMPROJ_POINT_STATUS_COUNT];

/* A depth image's z-buffer (camproj/depth.h, src/core/zbuffer.h): the key of each pixel's
 * nearest point, CP_ZBUFFER_EMPTY where none writes. */
typedef struct cp_depth_job {
    cp_camera camera; /* without image bounds: footprints are clipped instead */
    cp_view points;   /* 3 components; unset when `resident` is given */
    const struct camproj_resident_points *resident;
    size_t width, height;
    uint32_t radius;
    camproj_depth_measure measure;
    double min_depth, max_depth; /* max_depth +inf for none */
    /* width * height, row-major, written whole: the keys, or (keys NULL) only their depth
     * order bits, when no index image is asked for (src/core/zbuffer.h). */
    uint64_t *keys;
    uint32_t *depths;
    uint32_t *hits; /* optional (NULL), the same layout: written whole */
} cp_depth_job;

/* Depth images to points on the backend's device (camproj_depth_to_points): each pixel's
 * ray, resident in the backend's memory (float32, z = 1 or unit length, NaN for a pixel
 * whose ray failed), times its depth, then through `camera`'s pose (the identity for the
 * camera frame). `depth` is packed float32 in world units, 0 for an empty pixel, one
 * element per ray; `points` the caller's output; `status` packed uint8: OK, NO_DEPTH
 * (depth not positive and finite) or NONFINITE (a failed ray, or a point beyond the
 * output's type); the API replaces a failed ray's status with the ray's own. */
typedef struct cp_to_points_job {
    cp_camera camera;
    const camproj_resident_points *rays;
    cp_view depth, points, status;
} cp_to_points_job;

/* Resident points: a host copy (backends without resident_create) or backend memory. */
struct camproj_resident_points {
    camproj_context *ctx;
    size_t count;
    cp_view host;       /* packed float64 copy, when the backend keeps none itself */
    void *backend_data; /* the backend's own storage */
};

typedef struct cp_backend_ops {
    camproj_status (*project_points)(camproj_context *ctx, const cp_project_job *job,
                                     cp_counts counts);
    camproj_status (*unproject_pixels)(camproj_context *ctx, const cp_unproject_job *job,
                                       cp_counts counts);
    camproj_status (*undistort_pixels)(camproj_context *ctx, const cp_undistort_job *job,
                                       cp_counts counts);
    /* Optional: keep points in backend memory. Without it, resident points are a host copy
     * handed to project_points. `points` has count > 0. */
    camproj_status (*resident_create)(camproj_context *ctx, const cp_view *points,
                                      camproj_resident_points *resident);
    void (*resident_destroy)(camproj_context *ctx, camproj_resident_points *resident);
    /* job->points is unset; the points come from `resident` (count > 0). */
    camproj_status (*project_resident)(camproj_context *ctx, const cp_project_job *job,
                                       const camproj_resident_points *resident, cp_counts counts);
    /* Optional: the z-buffer on the device (the points' statuses in `counts`, as
     * camproj_render_depth counts them). Without it, the host layer projects chunks
     * with project_points and z-buffers them (host/zbuffer_render.c). */
    camproj_status (*render_depth)(camproj_context *ctx, const cp_depth_job *job, cp_counts counts);
    /* Optional: depth images to points with the rays in backend memory (made with
     * resident_create). Without it, the rays stay on the host and the host layer multiplies
     * (host/cloud_rows.c). */
    camproj_status (*depth_to_points)(camproj_context *ctx, const cp_to_points_job *job);
    camproj_status (*undistort_map)(camproj_context *ctx, const cp_map_job *job, cp_counts counts);
    camproj_status (*remap)(camproj_context *ctx, const cp_remap_job *job);
    /* Whether remap takes CP_REMAP_FROM_GRID. Without it, an undistorter with a compact
     * map hands the backend the full map the grid's rows give (cp_compact_map_row). */
    bool remap_reads_grid;
    /* Optional: an undistorter's backend state, kept until undistorter_destroy; `job` is
     * the template of its runs (no pixel data) and `map_xy` its interleaved map, whole
     * destination, row-major. keep_map: map undistorters (the backend keeps the map;
     * runs come as CP_REMAP_FROM_RESIDENT), else fused (CP_REMAP_FUSED). Without it, the
     * API keeps the map on the host. */
    camproj_status (*undistorter_create)(camproj_context *ctx, const cp_remap_job *job,
                                         const float *map_xy, bool keep_map, void **out);
    void (*undistorter_destroy)(camproj_context *ctx, void *data);
    /* Optional: fills the backend-specific fields of camproj_context_info. */
    void (*fill_info)(const camproj_context *ctx, camproj_context_info *info);
    void (*destroy)(camproj_context *ctx);
} cp_backend_ops;

/* Backend constructors: set ctx->ops, ctx->backend, ctx->device_name (and private data). */
camproj_status cp_cpu_backend_init(camproj_context *ctx);
camproj_status cp_vulkan_backend_init(camproj_context *ctx);
/* camproj_list_devices() after its arguments were checked (`*count` is 0): the Vulkan
 * backend's enumeration, or its stub's UNSUPPORTED. */
camproj_status cp_vulkan_list_devices(camproj_device_desc *out, size_t capacity, size_t *count);

#endif
