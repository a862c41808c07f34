"""What a hostile caller passes the binding: outputs whose elements overlap, integers and
tolerances out of range (never clamped, wrapped or replaced by a default), non-numeric
coefficient vectors, objects initialised again after close(), and the names the binding
reports. Each refusal names the argument and the value given, and writes nothing."""
import numpy as np
import pytest
from numpy.lib.stride_tricks import as_strided

import camproj
from conftest import K, RVEC, TVEC, opencv_camera, points_in_view


def test_outputs_whose_rows_overlap_are_refused(ctx):
    cam = opencv_camera()
    pts = points_in_view(64, seed=3)
    base = np.full(64 * 2 + 8, 7.0)
    # Rows of two float64 (16 bytes) 8 bytes apart: each row overwrites half of the last.
    uv = as_strided(base, shape=(64, 2), strides=(8, 8))
    with pytest.raises(ValueError, match=r"out\[0\].*overlap each other"):
        cam.project(pts, out=(uv, None, None), ctx=ctx)
    assert np.all(base == 7.0)
    # Components that overlap within a row (a zero item stride), and a status array that
    # repeats one byte.
    with pytest.raises(ValueError, match="overlap each other"):
        cam.project(pts, out=(as_strided(base, shape=(64, 2), strides=(16, 0)), None, None), ctx=ctx)
    status = np.zeros(8, np.uint8)
    with pytest.raises(ValueError, match=r"out\[2\].*overlap each other"):
        cam.project(pts, out=(None, None, as_strided(status, shape=(64,), strides=(0,))), ctx=ctx)
    assert np.all(base == 7.0) and np.all(status == 0)
    # Disjoint layouts still work: Fortran order, a column slice, reversed rows.
    ref = cam.project(pts, ctx=ctx).uv
    for out in (np.empty((64, 2), order="F"), np.empty((64, 4))[:, 1:3], np.empty((64, 2))[::-1]):
        got = cam.project(pts, out=(out, None, None), ctx=ctx).uv
        assert np.array_equal(got, ref)
    # An output over the input is still refused by the overlap check between them.
    both = points_in_view(64, seed=3).astype(np.float64)
    with pytest.raises(camproj.BufferOverlapError):
        cam.project(both, out=(both[:, :2], None, None), ctx=ctx)


@pytest.mark.parametrize("value", [-1, 0, 2**40, 2**64 + 5, -2**70])
def test_max_iterations_checked_as_given(value):
    cam = opencv_camera()
    px = np.array([[320.0, 240.0]])
    for call in (lambda **kw: cam.undistort_points(px, **kw),
                 lambda **kw: cam.unproject(px, np.ones(1), **kw)):
        with pytest.raises(camproj.InvalidArgumentError, match=rf"max_iterations {value} is outside"):
            call(max_iterations=value)
    with pytest.raises(camproj.InvalidArgumentError, match="criteria.max_iterations 2000"):
        cam.undistort_points(px, max_iterations=2000)
    with pytest.raises(TypeError, match="max_iterations must be an int"):
        cam.undistort_points(px, max_iterations=True)
    with pytest.raises(TypeError):
        cam.undistort_points(px, max_iterations=2.5)
    # None and an in-range value are the same solver.
    a = cam.undistort_points(px, max_iterations=None, tolerance=None)
    b = cam.undistort_points(px, max_iterations=50, tolerance=1e-10)
    assert np.array_equal(a.points, b.points)


@pytest.mark.parametrize("value", [-1.0, -1e300, float("nan"), float("inf"), 0.0])
def test_solver_tolerance_never_replaced(value):
    cam = opencv_camera()
    with pytest.raises(camproj.InvalidArgumentError, match="tolerance"):
        cam.undistort_points(np.array([[320.0, 240.0]]), tolerance=value)


@pytest.mark.parametrize("value", [-1.0, -1e300, float("nan"), float("inf")])
def test_visibility_tolerances_never_replaced(value):
    cam = opencv_camera()
    pts = points_in_view(100, seed=4)
    image = np.zeros((480, 640, 3), np.uint8)
    for name in ("tolerance", "relative_tolerance"):
        with pytest.raises(camproj.InvalidArgumentError, match=name):
            cam.visibility(pts, **{name: value})
        with pytest.raises(camproj.InvalidArgumentError, match=name):
            cam.sample_colors(pts, image, occlusion_aware=True, **{name: value})
    # None is the default, 0.
    assert np.array_equal(cam.visibility(pts, tolerance=None).status,
                          cam.visibility(pts, tolerance=0.0).status)


def test_non_numeric_vectors_say_what_was_expected():
    with pytest.raises(TypeError, match=r"D must be a sequence of 4, 5, 8, 12 or 14 numbers"):
        camproj.Camera.opencv(K, ["a", "b", "c", "d"], RVEC, TVEC)
    with pytest.raises(TypeError, match=r"D must be a sequence of 4, 5, 8, 12 or 14 numbers"):
        camproj.Camera.opencv(K, "abcd", RVEC, TVEC)
    with pytest.raises(TypeError, match=r"D must be a sequence of 4 numbers \(the kannala_brandt"):
        camproj.Camera.fisheye(K, [object()] * 4, RVEC, TVEC)
    with pytest.raises(TypeError, match=r"D must be a sequence of 2 numbers \(the double_sphere"):
        camproj.Camera.perspective(K, "double_sphere", ["x", "y"])
    for arg in ("rvec", "tvec"):
        kw = {"rvec": RVEC, "tvec": TVEC, arg: "abc"}
        with pytest.raises(TypeError, match=rf"{arg} must be a sequence of 3 numbers"):
            camproj.Camera.opencv(K, None, **kw)
    with pytest.raises(camproj.InvalidArgumentError, match="wrong for brown_conrady, which takes 4, 5, 8, 12 or 14"):
        camproj.Camera.opencv(K, [0.1, 0.2, 0.3], RVEC, TVEC)


def test_init_again_after_close_raises(ctx):
    cam = opencv_camera()
    und = camproj.Undistorter(cam, np.uint8, 1, ctx=ctx)
    und.close()
    with pytest.raises(RuntimeError, match="closed undistorter"):
        und.__init__(cam, np.uint8, 1, ctx=ctx)
    with pytest.raises(ValueError, match="closed"):
        und(np.zeros((480, 640), np.uint8))
    live = camproj.Undistorter(cam, np.uint8, 1, ctx=ctx)
    with pytest.raises(RuntimeError, match="called twice"):
        live.__init__(cam, np.uint8, 1, ctx=ctx)
    live.close()
    res = camproj.ResidentPoints(points_in_view(10), ctx=ctx)
    res.close()
    with pytest.raises(RuntimeError, match="closed resident points"):
        res.__init__(points_in_view(10), ctx=ctx)
    assert len(res) == 0


def test_one_spelling_for_names(ctx):
    devices = camproj.list_devices()
    for d in devices:
        assert isinstance(d["type"], str) and d["type"] in (
            "discrete_gpu", "integrated_gpu", "virtual_gpu", "vulkan_cpu", "other")
    info = ctx.info
    if info["backend"] == "vulkan":
        assert info["device_type"] in [d["type"] for d in devices if d["name"] == info["device_name"]]
    # The lens names come from the library's list, in its order.
    params = {"none": None, "brown_conrady": [0.01, 0, 0, 0], "kannala_brandt": [0.01, 0, 0, 0],
              "unified": [0.5], "extended_unified": [0.5, 1.0], "double_sphere": [-0.2, 0.6],
              "fov": [0.9], "mei": [0.8, 0, 0, 0, 0], "fisheye624": [0.0] * 12,
              "thin_prism_fisheye": [0.0] * 8}
    assert camproj.DISTORTION_MODELS == tuple(params)
    for name in camproj.DISTORTION_MODELS:
        assert camproj.Camera.perspective(K, name, params[name]).distortion == name


def test_opencv_jacobian_takes_the_callers_rvec():
    import cv2
    rvec = np.array([0.6, -0.48, 0.64]) * 4.0  # |rvec| = 4 > pi
    tvec = np.array([0.1, -0.2, 3.0])
    D = np.array([-0.1, 0.01, 0.0, 0.0, 0.0])
    cam = camproj.Camera.opencv(K, D, rvec, tvec)
    pts = np.array([[0.1, 0.2, 0.3], [-0.2, 0.1, -0.1], [0.05, -0.1, 0.2]])
    _, theirs = cv2.projectPoints(pts, rvec, tvec, K, D)
    J, status = cam.jacobians(pts, opencv=True, rvec=rvec)
    assert np.allclose(J, theirs, rtol=1e-7, atol=1e-7)
    own, _ = cam.jacobians(pts, opencv=True)
    assert not np.allclose(own[:, :3], theirs[:, :3], atol=0.1)
    with pytest.raises(camproj.InvalidArgumentError, match="is not the camera's rotation"):
        cam.jacobians(pts, opencv=True, rvec=rvec + 0.01)
    with pytest.raises(ValueError, match="opencv=True"):
        cam.jacobians(pts, rvec=rvec)
