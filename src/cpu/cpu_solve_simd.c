/* Vectorised undistortion of pixels: cp_undistort for a block of pixels at once, for
 * camproj_undistort_pixels and camproj_unproject_pixels (cpu_points.c finishes each point
 * with cp_rectify_solution or cp_unproject_solved).
 *
 * cp_undistort_plane (shaders/camproj_model.h) is the reference, and this is its algorithm
 * on lanes: its Newton loop with step halving is a small state machine that every lane
 * advances by one trial per round (a trial is one candidate step: accepted, it starts the
 * next Newton step; rejected, it halves the step), so that a round is one branch-free loop
 * over the lanes, which the compiler vectorises (AVX-512, AVX2 or the baseline's SSE2,
 * chosen at run time, cpu_simd.h). A lane that has converged, failed or run out of steps
 * stops changing; the block ends when every lane has. Each lane computes the shared
 * functions (cp_bc_map_jacobian, cp_bc_newton_step, cp_bc_residual, cp_metric_norm,
 * cp_tolerance_floor) on the same values in the same order as the scalar solver, and
 * without FMA contraction these are the same IEEE operations, so every result and status
 * equals the scalar path's bit for bit: tests/test_points.c
 * (undistortion_matches_the_scalar_solver) checks it at every level the machine has.
 *
 * Brown-Conrady lenses (with or without tilt and rational terms) take the lanes; the
 * one-dimensional Kannala-Brandt solver, the wide-angle lenses and the lens-free identity
 * run cp_undistort per point. */
#include <float.h>
#include <math.h>
#include <stdint.h>

#include "cpu/cpu_lanes.h"
#include "cpu/cpu_solve_simd.h"

#define CP_INLINE static inline __attribute__((always_inline))

/* Lanes advanced together: a block runs as many rounds as its slowest lane needs, so
 * fewer lanes waste fewer rounds, and more give the vector units longer loops. 16 was the
 * fastest of 8, 16 and 32 on the AVX-512 machine this was measured on. */
#define LANES 16

/* The solver's state per lane, cp_undistort_plane's locals. */
typedef struct lanes {
    double tx[LANES], ty[LANES]; /* target: the distorted point, before the tilt's inverse */
    double gx[LANES], gy[LANES]; /* goal: the target with the tilt undone */
    double goal_r2[LANES];
    double x[LANES], y[LANES];   /* the current estimate */
    double px[LANES], py[LANES]; /* its image (cp_lens_jacobian.p) */
    double j00[LANES], j01[LANES], j10[LANES], j11[LANES];
    double sx[LANES], sy[LANES]; /* the Newton step from the estimate */
    double fit[LANES], err[LANES], tol[LANES], lambda[LANES];
    int64_t it[LANES], backtrack[LANES], active[LANES], status[LANES];
} lanes;

CP_INLINE void set_jacobian(lanes *s, int l, cp_lens_jacobian e)
{
    s->px[l] = e.p.x, s->py[l] = e.p.y;
    s->j00[l] = e.j00, s->j01[l] = e.j01, s->j10[l] = e.j10, s->j11[l] = e.j11;
}

/* cp_tilt_apply with its test as a select (a branch would keep the loops scalar). */
CP_INLINE cp_vec2 tilt_select(const cp_camera *c, cp_vec2 d, bool backward, int64_t *ok)
{
    cp_vec3 h = cp_tilt_homogeneous(*c, d, backward);
    *ok = h.z > 0.0;
    return cp_v2(h.x / h.z, h.y / h.z);
}

/* cp_bc_residual, its early return a select. */
CP_INLINE double residual(const cp_camera *c, cp_vec2 d, cp_vec2 target, cp_metric m, bool tilt)
{
    cp_vec2 q = d;
    int64_t ok = 1;
    if (tilt)
        q = tilt_select(c, d, false, &ok);
    double r = cp_metric_norm(m, q.x - target.x, q.y - target.y);
    r = r < CP_RESIDUAL_UNDEFINED ? r : CP_RESIDUAL_UNDEFINED;
    return ok ? r : CP_RESIDUAL_UNDEFINED;
}

/* cp_bc_newton_step, its early return a select. */
CP_INLINE void newton_step(cp_lens_jacobian e, cp_vec2 goal, double *sx, double *sy)
{
    double fx = e.p.x - goal.x, fy = e.p.y - goal.y;
    double det = e.j00 * e.j11 - e.j01 * e.j10;
    double x = (e.j11 * fx - e.j01 * fy) / det, y = (e.j00 * fy - e.j10 * fx) / det;
    bool regular = det > 0.0;
    *sx = regular ? x : 0.0;
    *sy = regular ? y : 0.0;
}

/* cp_undistort's checks and cp_undistort_plane up to its loop. */
CP_INLINE void start(const cp_camera *cam, lanes *s, const double *pu, const double *pv,
                     cp_uint max_iter, double tol_in, bool tilt)
{
    const cp_camera c = *cam;
    const cp_metric m = cp_metric_pixels(c);
#pragma omp simd
    for (int l = 0; l < LANES; l++) {
        cp_vec2 t = cp_pixel_to_distorted(c, cp_v2(pu[l], pv[l]));
        /* cp_isfinite as comparisons: isfinite() is a libm call to the vectoriser. */
        int64_t finite = (fabs(t.x) <= DBL_MAX) & (fabs(t.y) <= DBL_MAX) &
                         (fabs(t.x * t.x + t.y * t.y) <= DBL_MAX);
        double floor_tol = cp_tolerance_floor(t, m);
        finite &= fabs(floor_tol) <= DBL_MAX;
        /* cp_max (fmax) where it matters: both finite, the floor >= 0 < tol_in. */
        double tol = floor_tol > tol_in ? floor_tol : tol_in;
        cp_vec2 goal = t;
        int64_t tilt_ok = 1;
        if (tilt)
            goal = tilt_select(cam, t, true, &tilt_ok);
        double goal_r2 = goal.x * goal.x + goal.y * goal.y;
        cp_vec2 x = goal;
        double shrink = 0.5 * sqrt(c.domain_r2 / goal_r2);
        if (!(goal_r2 < c.domain_r2))
            x = cp_v2(goal.x * shrink, goal.y * shrink);
        cp_lens_jacobian e = cp_bc_map_jacobian(c, x);
        double fit = cp_metric_norm(m, e.p.x - goal.x, e.p.y - goal.y);
        double err = residual(cam, e.p, t, m, tilt);
        double sx, sy;
        newton_step(e, goal, &sx, &sy);
        s->tx[l] = t.x, s->ty[l] = t.y, s->gx[l] = goal.x, s->gy[l] = goal.y;
        s->goal_r2[l] = goal_r2;
        s->x[l] = x.x, s->y[l] = x.y;
        set_jacobian(s, l, e);
        s->sx[l] = sx, s->sy[l] = sy;
        s->fit[l] = fit, s->err[l] = err, s->tol[l] = tol, s->lambda[l] = 1.0;
        s->it[l] = 0, s->backtrack[l] = 0;
        int64_t st = tilt_ok ? CP_STATUS_NOT_CONVERGED : CP_STATUS_OUT_OF_DOMAIN;
        st = finite ? st : CP_STATUS_NONFINITE;
        s->status[l] = st;
        s->active[l] = (st == CP_STATUS_NOT_CONVERGED) & !(err <= tol) & (max_iter > 0u);
    }
}

/* One trial of every active lane: the candidate x - lambda step, accepted if it stays in
 * the valid disc and lowers the fit (then the next Newton step starts from it), else the
 * step is halved, up to CP_MAX_BACKTRACK times. Returns how many lanes remain active. */
CP_INLINE int64_t trial(const cp_camera *cam, lanes *s, cp_uint max_iter, bool tilt)
{
    const cp_camera c = *cam;
    const cp_metric m = cp_metric_pixels(c);
    int64_t remaining = 0;
#pragma omp simd reduction(+ : remaining)
    for (int l = 0; l < LANES; l++) {
        const int64_t active = s->active[l];
        const double lambda = s->lambda[l];
        const cp_vec2 goal = cp_v2(s->gx[l], s->gy[l]);
        cp_vec2 xn = cp_v2(s->x[l] - lambda * s->sx[l], s->y[l] - lambda * s->sy[l]);
        int64_t inside = xn.x * xn.x + xn.y * xn.y < c.domain_r2;
        cp_lens_jacobian en = cp_bc_map_jacobian(c, xn);
        double fitn = cp_metric_norm(m, en.p.x - goal.x, en.p.y - goal.y);
        int64_t accept = active & inside & (fitn < s->fit[l]);
        double errn = residual(cam, en.p, cp_v2(s->tx[l], s->ty[l]), m, tilt);
        double sx, sy;
        newton_step(en, goal, &sx, &sy);
        int64_t backtrack = cp_pick(accept, 0, s->backtrack[l] + active);
        int64_t it = s->it[l] + (accept | (active & (backtrack == CP_MAX_BACKTRACK)));
        double err = cp_pick_double(accept, errn, s->err[l]);
        s->x[l] = cp_pick_double(accept, xn.x, s->x[l]);
        s->y[l] = cp_pick_double(accept, xn.y, s->y[l]);
        s->px[l] = cp_pick_double(accept, en.p.x, s->px[l]);
        s->py[l] = cp_pick_double(accept, en.p.y, s->py[l]);
        s->j00[l] = cp_pick_double(accept, en.j00, s->j00[l]);
        s->j01[l] = cp_pick_double(accept, en.j01, s->j01[l]);
        s->j10[l] = cp_pick_double(accept, en.j10, s->j10[l]);
        s->j11[l] = cp_pick_double(accept, en.j11, s->j11[l]);
        s->sx[l] = cp_pick_double(accept, sx, s->sx[l]);
        s->sy[l] = cp_pick_double(accept, sy, s->sy[l]);
        s->fit[l] = cp_pick_double(accept, fitn, s->fit[l]);
        s->err[l] = err;
        s->lambda[l] = cp_pick_double(accept, 1.0, cp_pick_double(active, lambda * 0.5, lambda));
        s->backtrack[l] = backtrack;
        s->it[l] = it;
        int64_t go_on = cp_pick(accept, !(err <= s->tol[l]) & (it < (int64_t)max_iter),
                                active & (backtrack < CP_MAX_BACKTRACK));
        s->active[l] = go_on;
        remaining += go_on;
    }
    return remaining;
}

/* cp_undistort_plane after its loop: the polishing step and the status. */
CP_INLINE void finish(const cp_camera *cam, const lanes *s, double *ox, double *oy,
                      unsigned char *status, size_t n, bool tilt)
{
    const cp_camera c = *cam;
    const cp_metric m = cp_metric_pixels(c);
    double x[LANES], y[LANES];
    int64_t st[LANES];
#pragma omp simd
    for (int l = 0; l < LANES; l++) {
        const double err = s->err[l];
        int64_t converged = (s->status[l] == CP_STATUS_NOT_CONVERGED) & (err <= s->tol[l]);
        /* The step stored with the estimate is cp_bc_newton_step(e, goal). */
        cp_vec2 xn = cp_v2(s->x[l] - s->sx[l], s->y[l] - s->sy[l]);
        int64_t better =
            (xn.x * xn.x + xn.y * xn.y < c.domain_r2) &
            (residual(cam, cp_bc_map(c, xn), cp_v2(s->tx[l], s->ty[l]), m, tilt) <= err);
        x[l] = cp_keep_or_nan(converged, cp_pick_double(better, xn.x, s->x[l]));
        y[l] = cp_keep_or_nan(converged, cp_pick_double(better, xn.y, s->y[l]));
        int64_t failed = cp_pick(s->goal_r2[l] < c.domain_rd * c.domain_rd, CP_STATUS_NOT_CONVERGED,
                                 CP_STATUS_OUT_OF_DOMAIN);
        failed = cp_pick(s->status[l] == CP_STATUS_NOT_CONVERGED, failed, s->status[l]);
        st[l] = cp_pick(converged, CP_STATUS_OK, failed);
    }
    for (size_t l = 0; l < n; l++) {
        ox[l] = x[l];
        oy[l] = y[l];
        status[l] = (unsigned char)st[l];
    }
}

/* Pixels [0, n), n <= LANES; the lanes past n solve copies of the last pixel. */
CP_INLINE void solve_lanes(const cp_camera *c, const double *pu, const double *pv, size_t n,
                           cp_uint max_iter, double tol, double *ox, double *oy,
                           unsigned char *status, bool tilt)
{
    double u[LANES], v[LANES];
    for (int l = 0; l < LANES; l++) {
        size_t k = (size_t)l < n ? (size_t)l : n - 1;
        u[l] = pu[k];
        v[l] = pv[k];
    }
    lanes s;
    start(c, &s, u, v, max_iter, tol, tilt);
    int64_t remaining = 0;
    for (int l = 0; l < LANES; l++)
        remaining += s.active[l];
    while (remaining != 0)
        remaining = trial(c, &s, max_iter, tilt);
    finish(c, &s, ox, oy, status, n, tilt);
}

CP_INLINE void solve_block(const cp_camera *c, const double *pu, const double *pv, size_t n,
                           cp_uint max_iter, double tol, double *ox, double *oy,
                           unsigned char *status)
{
    const bool tilt = (c->flags & CP_FLAG_TILT) != 0u;
    for (size_t i = 0; i < n; i += LANES) {
        size_t k = n - i < LANES ? n - i : LANES;
        if (tilt)
            solve_lanes(c, pu + i, pv + i, k, max_iter, tol, ox + i, oy + i, status + i, true);
        else
            solve_lanes(c, pu + i, pv + i, k, max_iter, tol, ox + i, oy + i, status + i, false);
    }
}

#define CP_SOLVE_VARIANT(suffix, attributes, name)                                                 \
    attributes static void name##_##suffix(const cp_camera *c, const double *pu, const double *pv, \
                                           size_t n, cp_uint max_iter, double tol, double *ox,     \
                                           double *oy, unsigned char *status)                      \
    {                                                                                              \
        solve_block(c, pu, pv, n, max_iter, tol, ox, oy, status);                                  \
    }
CP_SIMD_EACH_LEVEL(CP_SOLVE_VARIANT, solve)

void cp_cpu_undistort_block(const cp_camera *c, cp_simd_level level, size_t n, const double *pu,
                            const double *pv, cp_uint max_iter, double tol, double *ox, double *oy,
                            unsigned char *status)
{
    if (n == 0)
        return;
    if (c->lens != CP_LENS_BROWN_CONRADY) {
        for (size_t i = 0; i < n; i++) {
            cp_solve_out s = cp_undistort(*c, cp_pixel_to_distorted(*c, cp_v2(pu[i], pv[i])),
                                          cp_metric_pixels(*c), max_iter, tol);
            ox[i] = s.p.x;
            oy[i] = s.p.y;
            status[i] = (unsigned char)s.status;
        }
        return;
    }
    CP_SIMD_PICK(solve, level)(c, pu, pv, n, max_iter, tol, ox, oy, status);
}
