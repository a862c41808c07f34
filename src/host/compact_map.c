/* Compact maps (compact_map.h): the nodes and the check pixels as small maps from the
 * context's undistort_map, each cell's error measured against them, the spacing chosen. */
#include "host/compact_map.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "api/context_internal.h"
#include "core/error.h"
#include "host/simd.h"
#include "host/team.h"

/* Coarsest and finest spacing tried, as log2. */
enum { CP_GRID_SHIFT_MAX = 6, CP_GRID_SHIFT_MIN = 3 };
/* Checked at its edge midpoints and centre, a cell is interpolated only where their error
 * is within this share of the bound: between them the error can be larger (by 1.5% in the
 * worst case of tests/test_compact_maps.c, a 200-degree equirectangular view of a folding
 * EUCM lens). Where every pixel is checked, the bound itself. */
#define CP_GRID_CHECK_MARGIN 0.75
/* A spacing whose exact cells cover at most this share of the image is taken. */
#define CP_GRID_EXACT_SHARE_OK 0.02

/* The interpolated position at fractions (tx, ty) of cell (i, j), in float; the row loop
 * below spells the same operations in the same order, so it gives the same floats. */
static void interp_cell(const cp_compact_map *m, uint32_t i, uint32_t j, float tx, float ty,
                        float out[2])
{
    const size_t nx = (size_t)m->cells_x + 1;
    const float *tl = m->nodes + 2 * ((size_t)j * nx + i), *bl = tl + 2 * nx;
    for (int c = 0; c < 2; c++) {
        float left = tl[c] + ty * (bl[c] - tl[c]);
        float right = tl[c + 2] + ty * (bl[c + 2] - tl[c + 2]);
        out[c] = left + tx * (right - left);
    }
}

/* Eight floats, for the full cells' blocks: GCC's vector extension lowers to one AVX
 * register or two SSE ones, the same IEEE operations as the scalar loop. */
typedef float v8f __attribute__((vector_size(32)));

static inline __attribute__((always_inline)) void
row_cells(const cp_compact_map *m, uint32_t v, float *restrict xs, float *restrict ys, size_t step_)
{
    const size_t step = step_ == 2 ? 2 : 1; /* a constant per instance, for the vectoriser */
    const uint32_t j = v >> m->shift, spacing = m->spacing;
    const float inv = 1.0f / (float)spacing; /* exact: a power of two */
    const float ty = (float)(v & (spacing - 1)) * inv;
    const size_t nx = (size_t)m->cells_x + 1;
    const float *top = m->nodes + 2 * (size_t)j * nx, *bottom = top + 2 * nx;
    const size_t cell0 = (size_t)j * m->cells_x;
    const v8f ramp = {0, 1, 2, 3, 4, 5, 6, 7};
    for (uint32_t i = 0; i < m->cells_x; i++) {
        const size_t u0 = (size_t)i << m->shift;
        const uint32_t n = m->width - u0 < spacing ? (uint32_t)(m->width - u0) : spacing;
        float *restrict cx = xs + u0 * step, *restrict cy = ys + u0 * step;
        if (m->exact[cell0 + i]) { /* its row: n x's, then n y's */
            const float *kept =
                m->exact_xy + m->exact_offset[cell0 + i] + 2 * (size_t)(v & (spacing - 1)) * n;
            /* A loop, not memcpy: the library call for eight floats was a tenth of a row. */
            for (uint32_t k = 0; k < n; k++) {
                cx[k * step] = kept[k];
                cy[k * step] = kept[n + k];
            }
            continue;
        }
        const float *tl = top + 2 * (size_t)i, *bl = bottom + 2 * (size_t)i;
        const float lx = tl[0] + ty * (bl[0] - tl[0]), rx = tl[2] + ty * (bl[2] - tl[2]);
        const float ly = tl[1] + ty * (bl[1] - tl[1]), ry = tl[3] + ty * (bl[3] - tl[3]);
        const float dx = rx - lx, dy = ry - ly;
        uint32_t k = 0;
        if (step == 1) /* blocks of eight: tx = (k + lane) * inv, exact as below */
            for (; k + 8 <= n; k += 8) {
                const v8f tx = (ramp + (float)k) * inv;
                const v8f x = lx + tx * dx, y = ly + tx * dy;
                memcpy(cx + k, &x, sizeof x);
                memcpy(cy + k, &y, sizeof y);
            }
        for (; k < n; k++) {
            const float tx = (float)k * inv;
            cx[k * step] = lx + tx * dx;
            cy[k * step] = ly + tx * dy;
        }
    }
}

/* Built at every SIMD level (the same floats at each: no contraction). */
static inline __attribute__((always_inline)) void row_any_step(const cp_compact_map *m, uint32_t v,
                                                               float *xs, float *ys, size_t step)
{
    if (step == 2)
        row_cells(m, v, xs, ys, 2);
    else
        row_cells(m, v, xs, ys, 1);
}
CP_SIMD_VARIANTS(compact_row, row_any_step,
                 (const cp_compact_map *m, uint32_t v, float *xs, float *ys, size_t step),
                 (m, v, xs, ys, step))

void cp_compact_map_row(const cp_compact_map *m, cp_simd_level level, uint32_t v, float *xs,
                        float *ys, size_t step)
{
    compact_row_for(level)(m, v, xs, ys, step);
}

/* The map of `w` x `h` samples at pixels (a i + b, c j + d) of the new image: `ideal`'s
 * intrinsics rescaled so that sample (i, j) has the view coordinates of that pixel. */
static camproj_status sample(camproj_context *ctx, const cp_camera *camera, const cp_rectify *ideal,
                             double a, double b, double c, double d, uint32_t w, uint32_t h,
                             float **out)
{
    *out = NULL;
    const size_t n = (size_t)w * h;
    float *xy = malloc(n * 2 * sizeof(float));
    if (xy == NULL)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate %zu map samples", n);
    cp_map_job job;
    memset(&job, 0, sizeof job);
    job.camera = *camera;
    job.ideal = *ideal;
    job.ideal.fx = ideal->fx / a;
    job.ideal.skew = ideal->skew / a;
    job.ideal.cx = (ideal->cx - b) / a;
    job.ideal.fy = ideal->fy / c;
    job.ideal.cy = (ideal->cy - d) / c;
    job.width = w;
    job.height = h;
    job.xy = (cp_view){(unsigned char *)xy,    n, 2 * sizeof(float),
                       CAMPROJ_SCALAR_FLOAT32, 2, 2 * sizeof(float)};
    cp_counts counts = {0};
    camproj_status s = ctx->ops->undistort_map(ctx, &job, counts);
    if (s != CAMPROJ_OK) {
        free(xy);
        return s;
    }
    *out = xy;
    return CAMPROJ_OK;
}

/* The samples one spacing is checked against: the whole map, or each cell's edge
 * midpoints and centre. */
typedef struct check_pass {
    const cp_compact_map *m;
    const float *full;      /* width x height, or NULL */
    const float *across;    /* cells_x x (cells_y + 1): (i + 1/2, j) spacing */
    const float *down;      /* (cells_x + 1) x cells_y: (i, j + 1/2) spacing */
    const float *centres;   /* cells_x x cells_y: (i + 1/2, j + 1/2) spacing */
    double *errors;         /* per cell, squared; INFINITY where it must be exact */
    unsigned char *has_nan; /* per cell: a corner node is NaN */
} check_pass;

/* The squared distance between an interpolated and an exact position (squared: hypot
 * made the checks most of a compact map's creation); INFINITY where the exact one is NaN
 * (no source there: the cell must be exact to keep it). */
static double distance(const float got[2], const float *want)
{
    if (want[0] != want[0] || want[1] != want[1])
        return INFINITY;
    const double dx = (double)got[0] - want[0], dy = (double)got[1] - want[1];
    return dx * dx + dy * dy;
}

/* fmax without the library call (which was a tenth of a compact map's creation). */
static inline double worse(double a, double b)
{
    return b > a ? b : a;
}

static double cell_error(const check_pass *p, uint32_t i, uint32_t j)
{
    const cp_compact_map *m = p->m;
    const size_t nx = (size_t)m->cells_x + 1;
    float got[2];
    double worst = 0.0;
    if (p->full) {
        const uint32_t s = m->spacing, u0 = i * s, v0 = j * s;
        const uint32_t nu = m->width - u0 < s ? m->width - u0 : s;
        const uint32_t nv = m->height - v0 < s ? m->height - v0 : s;
        const float inv = 1.0f / (float)s;
        for (uint32_t y = 0; y < nv; y++)
            for (uint32_t x = 0; x < nu; x++) {
                interp_cell(m, i, j, (float)x * inv, (float)y * inv, got);
                const float *want = p->full + 2 * ((size_t)(v0 + y) * m->width + u0 + x);
                worst = worse(worst, distance(got, want));
            }
        return worst;
    }
    interp_cell(m, i, j, 0.5f, 0.0f, got);
    worst = worse(worst, distance(got, p->across + 2 * ((size_t)j * m->cells_x + i)));
    interp_cell(m, i, j, 0.5f, 1.0f, got);
    worst = worse(worst, distance(got, p->across + 2 * ((size_t)(j + 1) * m->cells_x + i)));
    interp_cell(m, i, j, 0.0f, 0.5f, got);
    worst = worse(worst, distance(got, p->down + 2 * ((size_t)j * nx + i)));
    interp_cell(m, i, j, 1.0f, 0.5f, got);
    worst = worse(worst, distance(got, p->down + 2 * ((size_t)j * nx + i + 1)));
    interp_cell(m, i, j, 0.5f, 0.5f, got);
    worst = worse(worst, distance(got, p->centres + 2 * ((size_t)j * m->cells_x + i)));
    return worst;
}

/* Cell rows [k0, k1). */
static void check_cell_rows(const void *pass, size_t k0, size_t k1, size_t *local)
{
    (void)local;
    const check_pass *p = pass;
    const cp_compact_map *m = p->m;
    const size_t nx = (size_t)m->cells_x + 1;
    for (size_t j = k0; j < k1; j++)
        for (uint32_t i = 0; i < m->cells_x; i++) {
            const float *tl = m->nodes + 2 * (j * nx + i), *bl = tl + 2 * nx;
            bool nan = false;
            for (int c = 0; c < 4; c++)
                nan |= tl[c] != tl[c] || bl[c] != bl[c];
            p->has_nan[j * m->cells_x + i] = nan;
            p->errors[j * m->cells_x + i] = nan ? INFINITY : cell_error(p, i, (uint32_t)j);
        }
}

/* Whether cell (i, j) or one of its eight neighbours has a NaN corner. */
static bool near_nan(const cp_compact_map *m, const unsigned char *has_nan, uint32_t i, uint32_t j)
{
    for (uint32_t y = j > 0 ? j - 1 : 0; y <= j + 1 && y < m->cells_y; y++)
        for (uint32_t x = i > 0 ? i - 1 : 0; x <= i + 1 && x < m->cells_x; x++)
            if (has_nan[(size_t)y * m->cells_x + x])
                return true;
    return false;
}

static int compare_doubles(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The error (not squared) below which all but CP_GRID_EXACT_SHARE_OK of the cells lie
 * (INFINITY counts as above); 0 when there are none. */
static double typical_error(const double *errors, size_t cells)
{
    double *sorted = malloc(cells * sizeof *sorted);
    if (sorted == NULL || cells == 0) {
        free(sorted);
        return 0.0;
    }
    memcpy(sorted, errors, cells * sizeof *sorted);
    qsort(sorted, cells, sizeof *sorted, compare_doubles);
    const double e = sorted[(size_t)((double)(cells - 1) * (1.0 - CP_GRID_EXACT_SHARE_OK))];
    free(sorted);
    return sqrt(e);
}

/* Builds m's nodes and flags at m's spacing; `typical` (may be NULL) gets typical_error. */
static camproj_status try_spacing(camproj_context *ctx, const cp_camera *camera,
                                  const cp_rectify *ideal, double max_error, bool every_pixel,
                                  cp_compact_map *m, double *typical)
{
    const uint32_t s = m->spacing, w = m->width, h = m->height;
    const uint32_t cx = m->cells_x, cy = m->cells_y;
    const size_t cells = (size_t)cx * cy;
    float *full = NULL, *across = NULL, *down = NULL, *centres = NULL;
    double *errors = malloc(cells * sizeof *errors);
    unsigned char *has_nan = malloc(cells);
    m->exact = malloc(cells);
    camproj_status st =
        errors && has_nan && m->exact
            ? CAMPROJ_OK
            : cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate a %ux%u-cell grid", cx, cy);
    if (st == CAMPROJ_OK)
        st = sample(ctx, camera, ideal, s, 0, s, 0, cx + 1, cy + 1, &m->nodes);
    if (st == CAMPROJ_OK && every_pixel)
        st = sample(ctx, camera, ideal, 1, 0, 1, 0, w, h, &full);
    if (st == CAMPROJ_OK && !every_pixel) {
        st = sample(ctx, camera, ideal, s, s / 2.0, s, 0, cx, cy + 1, &across);
        if (st == CAMPROJ_OK)
            st = sample(ctx, camera, ideal, s, 0, s, s / 2.0, cx + 1, cy, &down);
        if (st == CAMPROJ_OK)
            st = sample(ctx, camera, ideal, s, s / 2.0, s, s / 2.0, cx, cy, &centres);
    }
    const double bound = every_pixel ? max_error : CP_GRID_CHECK_MARGIN * max_error;
    if (st == CAMPROJ_OK) {
        check_pass pass = {m, full, across, down, centres, errors, has_nan};
        size_t counts[CAMPROJ_POINT_STATUS_COUNT] = {0};
        cp_host_run(cp_host_team(ctx, cells * (every_pixel ? (size_t)s * s : 5), 1u << 14), cy,
                    check_cell_rows, &pass, counts);
        m->checked =
            every_pixel ? (size_t)w * h : (size_t)cx * (cy + 1) + (size_t)(cx + 1) * cy + cells;
        m->error = 0.0;
        m->exact_pixels = 0;
        for (size_t k = 0; k < cells; k++) {
            const uint32_t i = (uint32_t)(k % cx), j = (uint32_t)(k / cx);
            /* A cell beside a NaN node may hold pixels without a source that its own
             * check pixels missed (the domain's edge cutting a corner), so it is exact
             * too, unless every pixel was checked. */
            const bool exact =
                !(errors[k] <= bound * bound) || (!every_pixel && near_nan(m, has_nan, i, j));
            m->exact[k] = exact;
            if (!exact) {
                m->error = worse(m->error, sqrt(errors[k]));
                continue;
            }
            const uint32_t nu = w - i * s < s ? w - i * s : s, nv = h - j * s < s ? h - j * s : s;
            m->exact_pixels += (size_t)nu * nv;
        }
    }
    if (st == CAMPROJ_OK && typical != NULL)
        *typical = typical_error(errors, cells);
    free(errors);
    free(has_nan);
    free(full);
    free(across);
    free(down);
    free(centres);
    return st;
}

/* A grid of m's size at spacing 2^shift. */
static void grid_at(uint32_t width, uint32_t height, uint32_t shift, cp_compact_map *m)
{
    memset(m, 0, sizeof *m);
    m->width = width;
    m->height = height;
    m->shift = shift;
    m->spacing = 1u << shift;
    m->cells_x = (uint32_t)(((uint64_t)width + m->spacing - 1) >> shift);
    m->cells_y = (uint32_t)(((uint64_t)height + m->spacing - 1) >> shift);
}

/* The exact cells' positions: each band of cells that holds one, as one map job of the
 * band's rows (the exact map's pixels), copied cell by cell. */
static camproj_status keep_exact_cells(camproj_context *ctx, const cp_camera *camera,
                                       const cp_rectify *ideal, cp_compact_map *m)
{
    if (m->exact_pixels == 0)
        return CAMPROJ_OK;
    const size_t cells = (size_t)m->cells_x * m->cells_y;
    m->exact_offset = malloc(cells * sizeof *m->exact_offset);
    m->exact_xy = malloc(m->exact_pixels * 2 * sizeof(float));
    if (m->exact_offset == NULL || m->exact_xy == NULL)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate %zu exact positions",
                        m->exact_pixels);
    const uint32_t s = m->spacing;
    size_t at = 0;
    for (uint32_t j = 0; j < m->cells_y; j++) {
        bool any = false;
        for (uint32_t i = 0; i < m->cells_x; i++)
            any |= m->exact[(size_t)j * m->cells_x + i] != 0;
        if (!any)
            continue;
        const uint32_t v0 = j * s, nv = m->height - v0 < s ? m->height - v0 : s;
        float *band = NULL;
        CP_TRY(sample(ctx, camera, ideal, 1, 0, 1, v0, m->width, nv, &band));
        for (uint32_t i = 0; i < m->cells_x; i++) {
            const size_t cell = (size_t)j * m->cells_x + i;
            m->exact_offset[cell] = at;
            if (!m->exact[cell])
                continue;
            const uint32_t u0 = i * s, nu = m->width - u0 < s ? m->width - u0 : s;
            for (uint32_t y = 0; y < nv; y++) { /* each row: its x's, then its y's */
                const float *from = band + 2 * ((size_t)y * m->width + u0);
                for (uint32_t x = 0; x < nu; x++) {
                    m->exact_xy[at + x] = from[2 * x];
                    m->exact_xy[at + nu + x] = from[2 * x + 1];
                }
                at += 2 * (size_t)nu;
            }
        }
        free(band);
    }
    return CAMPROJ_OK;
}

camproj_status cp_compact_map_build(camproj_context *ctx, const cp_camera *camera,
                                    const cp_rectify *ideal, uint32_t width, uint32_t height,
                                    double max_error, bool check_every_pixel, cp_compact_map *out)
{
    memset(out, 0, sizeof *out);
    const double image = (double)width * height;
    /* The coarsest grid first; a bilinear grid's error grows with the square of its
     * spacing, so its typical cell error predicts the spacing to try next, and each
     * further try halves it. */
    cp_compact_map best;
    grid_at(width, height, CP_GRID_SHIFT_MAX, &best);
    double typical = 0.0;
    camproj_status s =
        try_spacing(ctx, camera, ideal, max_error, check_every_pixel, &best, &typical);
    uint32_t shift = CP_GRID_SHIFT_MAX - 1;
    const double bound = check_every_pixel ? max_error : CP_GRID_CHECK_MARGIN * max_error;
    if (typical > bound && isfinite(typical)) {
        const double predicted = (double)(1u << CP_GRID_SHIFT_MAX) * sqrt(bound / typical);
        shift = predicted >= 2.0 ? (uint32_t)floor(log2(predicted)) : 0;
        shift = shift < CP_GRID_SHIFT_MIN ? CP_GRID_SHIFT_MIN : shift;
        shift = shift > CP_GRID_SHIFT_MAX - 1 ? CP_GRID_SHIFT_MAX - 1 : shift;
    }
    for (; s == CAMPROJ_OK && (double)best.exact_pixels > CP_GRID_EXACT_SHARE_OK * image &&
           shift >= CP_GRID_SHIFT_MIN;
         shift--) {
        cp_compact_map m;
        grid_at(width, height, shift, &m);
        s = try_spacing(ctx, camera, ideal, max_error, check_every_pixel, &m, NULL);
        /* A finer grid only where it needs fewer exact pixels than the coarser one. */
        if (s == CAMPROJ_OK && m.exact_pixels < best.exact_pixels) {
            cp_compact_map_free(&best);
            best = m;
        } else {
            cp_compact_map_free(&m);
        }
    }
    if (s == CAMPROJ_OK)
        s = keep_exact_cells(ctx, camera, ideal, &best);
    if (s != CAMPROJ_OK) {
        cp_compact_map_free(&best);
        return s;
    }
    *out = best;
    return CAMPROJ_OK;
}

void cp_compact_map_free(cp_compact_map *map)
{
    free(map->nodes);
    free(map->exact);
    free(map->exact_xy);
    free(map->exact_offset);
    map->nodes = NULL;
    map->exact = NULL;
    map->exact_xy = NULL;
    map->exact_offset = NULL;
}

size_t cp_compact_map_bytes(const cp_compact_map *map)
{
    const size_t cells = (size_t)map->cells_x * map->cells_y;
    return cells + (map->exact_offset ? cells * sizeof *map->exact_offset : 0) +
           map->exact_pixels * 2 * sizeof(float) +
           ((size_t)map->cells_x + 1) * ((size_t)map->cells_y + 1) * 2 * sizeof(float);
}
