"""The input forms numpy and cv2 users write: lists, tuples, one point, cv2's (n, 1, c) and
(1, n, c), objects with __array__, integers; each against cv2's values on both backends,
with the shape rule of the docstrings (results keep the leading shape given), and the
zero-copy path kept for arrays that already fit."""
import cv2
import numpy as np
import pytest

import camproj
from conftest import BC, K, RVEC, TOL, TVEC, gpu_tol, opencv_camera, points_in_view

D = np.array(BC[5])


class ArrayLike:
    """An object that is not an array but converts to one (as pandas or xarray objects)."""

    def __init__(self, a):
        self.a = a

    def __array__(self, dtype=None):
        return self.a if dtype is None else self.a.astype(dtype)


def forms(points):
    """(name, the input, the leading shape its results take) of one (n, c) array."""
    n = len(points)
    return [
        ("array", points, (n,)),
        ("list", points.tolist(), (n,)),
        ("tuple", tuple(map(tuple, points.tolist())), (n,)),
        ("one point", points[0], ()),
        ("one point list", points[0].tolist(), ()),
        ("cv2 (n, 1, c)", points[:, None, :], (n, 1)),
        ("cv2 (1, n, c)", points[None, :, :], (1, n)),
        ("__array__", ArrayLike(points), (n,)),
        ("float32", points.astype(np.float32), (n,)),
        ("Fortran order", np.asfortranarray(points), (n,)),
    ]


def test_project_forms_give_cv2_values(ctx):
    cam = opencv_camera()
    pts = points_in_view(50)
    ref, _ = cv2.projectPoints(pts, RVEC, TVEC, K, D)
    ref = ref.reshape(-1, 2)
    for name, given, lead in forms(pts):
        r = cam.project(given, ctx=ctx)
        assert r.uv.shape == lead + (2,), name
        assert r.depth.shape == lead and r.status.shape == lead, name
        tol = 1e-3 if name == "float32" else gpu_tol(ctx, TOL["TOL_PROJECT_VS_OPENCV_PX"], TOL["TOL_GPU_PROJECT_PX"])
        got = r.uv.reshape(-1, 2)
        want = ref[:1] if lead == () else ref
        assert np.abs(got - want).max() < tol, name
    # cv2's own (n, 1, 3) input gives cv2's (n, 1, 2) output.
    cv_uv, _ = cv2.projectPoints(pts[:, None, :], RVEC, TVEC, K, D)
    assert cam.project(pts[:, None, :], ctx=ctx).uv.shape == cv_uv.shape


def test_integer_points_are_read_as_float64(ctx):
    cam = camproj.Camera.opencv(K)
    ints = np.array([[1, 2, 4], [0, 0, 2]], np.int32)
    r = cam.project(ints, ctx=ctx)
    assert r.uv.dtype == np.float64
    ref, _ = cv2.projectPoints(ints.astype(np.float64), np.zeros(3), np.zeros(3), K, None)
    assert np.abs(r.uv - ref.reshape(-1, 2)).max() < gpu_tol(ctx, 1e-9, 1e-3)


def test_undistort_points_forms_give_cv2_values(ctx):
    cam = opencv_camera()
    px = np.random.default_rng(3).uniform([40, 30], [600, 450], (40, 2))
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-15)
    ref = cv2.undistortPointsIter(px[:, None, :], K, D, None, None, criteria).reshape(-1, 2)
    tol = gpu_tol(ctx, TOL["TOL_UNDISTORT_VS_OPENCV_PX"] / 600, 1e-5)
    for name, given, lead in forms(px):
        r = cam.undistort_points(given, ctx=ctx)
        assert r.points.shape == lead + (2,) and r.status.shape == lead, name
        want = ref[:1] if lead == () else ref
        assert np.abs(r.points.reshape(-1, 2) - want).max() < (1e-5 if name == "float32" else tol), name
    # cv2 answers (n, 1, 2) for (1, n, 2); camproj keeps (1, n, 2): the same values.
    cv_out = cv2.undistortPointsIter(px[None], K, D, None, None, criteria)
    ours = cam.undistort_points(px[None], ctx=ctx).points
    assert ours.shape == (1, len(px), 2) and cv_out.shape == (len(px), 1, 2)
    assert np.abs(ours.reshape(cv_out.shape) - cv_out).max() < tol


def test_unproject_forms_round_trip(ctx):
    cam = opencv_camera()
    pts = points_in_view(30)
    r = cam.project(pts, ctx=ctx)
    back = cam.unproject(r.uv[:, None, :], r.depth[:, None], ctx=ctx)
    assert back.points.shape == (30, 1, 3)
    assert np.abs(back.points[:, 0] - pts).max() < gpu_tol(ctx, 1e-7, 1e-2)
    one = cam.unproject(r.uv[0].tolist(), float(r.depth[0]), ctx=ctx)
    assert one.points.shape == (3,) and one.status.shape == ()
    assert np.abs(one.points - pts[0]).max() < gpu_tol(ctx, 1e-7, 1e-2)


def test_visibility_keeps_the_shape(ctx):
    cam = opencv_camera()
    pts = points_in_view(20)
    assert cam.visibility(pts[:, None, :], ctx=ctx).status.shape == (20, 1)
    assert cam.visibility(pts[0], ctx=ctx).status.shape == ()


def test_arrays_that_fit_are_read_in_place(ctx):
    # The zero-copy path: a float64 (n, 1, 3) view and a row slice are read where they are,
    # and an out= array of the input's shape receives the results.
    cam = opencv_camera()
    pts = points_in_view(64)
    cv_shaped = pts[:, None, :]
    assert np.shares_memory(cv_shaped, pts)
    out = np.full((64, 1, 2), np.nan)
    r = cam.project(cv_shaped, out=(out, None, None), ctx=ctx)
    assert r.uv is out and np.isfinite(out).all()
    ref = cam.project(pts, ctx=ctx).uv
    assert np.array_equal(out[:, 0], ref)


def test_shapes_that_cannot_be_points_are_refused_naming_them(cpu):
    cam = opencv_camera()
    with pytest.raises(ValueError, match=r"points must have shape \(n, 3\), not \(4, 2\)"):
        cam.project(np.zeros((4, 2)), ctx=cpu)
    with pytest.raises(ValueError, match=r"not \(2,\)"):
        cam.project([1.0, 2.0], ctx=cpu)
    out = np.full((5, 2), 7.0)
    with pytest.raises(ValueError, match=r"out\[0\] \(uv\) has 5 rows where 4 are needed"):
        cam.project(np.ones((4, 3)), out=(out, None, None), ctx=cpu)
    assert (out == 7.0).all()
