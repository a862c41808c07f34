"""camproj's Python API against cv2, on both backends, to the C suites' bounds."""
import cv2
import numpy as np
import pytest

import camproj
from conftest import BC, K, RVEC, SIZE, TOL, TVEC, gpu_tol, opencv_camera, points_in_view


@pytest.mark.parametrize("count", sorted(BC))
def test_project_points_every_coefficient_count(ctx, count):
    cam = opencv_camera(count)
    pts = points_in_view(20000, seed=count)
    ref, _ = cv2.projectPoints(pts, RVEC, TVEC, K, np.array(BC[count]))
    ref = ref.reshape(-1, 2)
    data = pts if ctx.backend == "cpu" else pts.astype(np.float32)
    uv, depth, status = cam.project(data, ctx=ctx)
    inside = status == camproj.Status.OK
    assert inside.sum() > len(pts) * 0.5
    tol = gpu_tol(ctx, TOL["TOL_PROJECT_VS_OPENCV_PX"],
                  TOL["TOL_GPU_PROJECT_TILT_WIDE_PX"] if count == 14 else TOL["TOL_GPU_PROJECT_PX"])
    err = np.abs(uv[inside] - ref[inside]).max()
    assert err < tol, f"{count} coefficients: {err} px"
    # Status agrees with OpenCV's pixels: OUTSIDE_IMAGE exactly where the pixel is off the
    # image (points at rounding distance of the border aside).
    w, h = SIZE
    off = (ref[:, 0] < -0.5) | (ref[:, 0] >= w - 0.5) | (ref[:, 1] < -0.5) | (ref[:, 1] >= h - 0.5)
    near_border = (np.abs(ref[:, 0] + 0.5) < 1e-2) | (np.abs(ref[:, 0] - (w - 0.5)) < 1e-2) | \
                  (np.abs(ref[:, 1] + 0.5) < 1e-2) | (np.abs(ref[:, 1] - (h - 0.5)) < 1e-2)
    outside = status == camproj.Status.OUTSIDE_IMAGE
    assert np.all((outside == off) | near_border)
    xc = pts @ cv2.Rodrigues(RVEC)[0].T + TVEC
    assert np.abs(depth - xc[:, 2]).max() < gpu_tol(ctx, 1e-12, 1e-5) * 8


def test_fisheye_project_points(ctx):
    D = np.array([0.05, -0.02, 0.004, -0.001])
    cam = camproj.Camera.fisheye(K, D, RVEC, TVEC)
    pts = points_in_view(20000, seed=7, spread=1.2)
    ref, _ = cv2.fisheye.projectPoints(pts.reshape(-1, 1, 3), RVEC, TVEC, K, D)
    uv, _, status = cam.project(pts if ctx.backend == "cpu" else pts.astype(np.float32), ctx=ctx)
    assert np.all(status == camproj.Status.OK)
    err = np.abs(uv - ref.reshape(-1, 2)).max()
    assert err < gpu_tol(ctx, TOL["TOL_PROJECT_VS_OPENCV_PX"], TOL["TOL_GPU_PROJECT_PX"])


@pytest.mark.parametrize("count", [5, 8, 14])
def test_undistort_points(ctx, count):
    cam = opencv_camera(count)
    rng = np.random.default_rng(3)
    pix = np.stack([rng.uniform(20, 620, 5000), rng.uniform(20, 460, 5000)], axis=1)
    D = np.array(BC[count])
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-14)
    ref = cv2.undistortPointsIter(pix.reshape(-1, 1, 2), K, D, np.eye(3), K, crit)
    ref = ref.reshape(-1, 2)
    data = pix if ctx.backend == "cpu" else pix.astype(np.float32)
    und, status = cam.undistort_points(data, P=K, ctx=ctx)
    assert np.all(status == camproj.Status.OK)
    # OpenCV's fixed-point iteration converges to a few 1e-7 px; camproj's Newton to 1e-10.
    tol = gpu_tol(ctx, TOL["TOL_UNDISTORT_VS_OPENCV_PX"], TOL["TOL_GPU_PROJECT_PX"] * 2)
    assert np.abs(und - ref).max() < tol
    # Normalised output (P None) and a rectification, as cv2 gives them.
    R = cv2.Rodrigues(np.array([0.01, -0.02, 0.005]))[0]
    ref_n = cv2.undistortPointsIter(pix.reshape(-1, 1, 2), K, D, R, np.eye(3), crit)
    und_n, _ = cam.undistort_points(data, R=R, ctx=ctx)
    assert np.abs(und_n - ref_n.reshape(-1, 2)).max() < tol / 600


@pytest.mark.parametrize("count", [5, 14])
def test_undistort_map_and_remap_match_opencv(ctx, count):
    cam = opencv_camera(count)
    D = np.array(BC[count])
    new_K, roi = cam.optimal_new_K(0.5)
    ref_K, ref_roi = cv2.getOptimalNewCameraMatrix(K, D, SIZE, 0.5)
    assert np.allclose(new_K, ref_K, rtol=TOL["TOL_NEW_CAMERA_RELATIVE"])
    assert np.all(np.abs(np.array(roi) - np.array(ref_roi)) <= TOL["TOL_NEW_CAMERA_ROI_PX"])
    mx, my = cv2.initUndistortRectifyMap(K, D, None, new_K, SIZE, cv2.CV_32FC1)
    m, status = cam.undistort_map(new_K=new_K, ctx=ctx)
    assert m.shape == (SIZE[1], SIZE[0], 2) and m.dtype == np.float32
    ok = status == camproj.Status.OK
    inside = ok & (mx > 0) & (mx < SIZE[0] - 1) & (my > 0) & (my < SIZE[1] - 1)
    tol = gpu_tol(ctx, TOL["TOL_MAP_VS_OPENCV_PX"], TOL["TOL_GPU_MAP_PX"] + TOL["TOL_MAP_VS_OPENCV_PX"])
    assert np.abs(m[..., 0][inside] - mx[inside]).max() < tol
    assert np.abs(m[..., 1][inside] - my[inside]).max() < tol
    # remap: the same image through cv2.remap with OpenCV's map, to a level of uint8 (OpenCV
    # interpolates with 5-bit fixed-point weights, camproj exactly), on a smooth image.
    yy, xx = np.mgrid[0:SIZE[1], 0:SIZE[0]]
    img = (127 + 60 * np.sin(xx / 23.0) * np.cos(yy / 17.0)).astype(np.uint8)
    img = np.dstack([img, img[::-1], 255 - img])
    ref = cv2.remap(img, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
    got = camproj.remap(img, m, ctx=ctx)
    assert got.shape == ref.shape and got.dtype == np.uint8
    diff = np.abs(got.astype(int) - ref.astype(int))[inside]
    assert diff.max() <= TOL["TOL_REMAP_LEVELS"] + 1
    assert np.mean(diff > TOL["TOL_REMAP_LEVELS"]) < 0.005
    # The planar form of the map gives the same image.
    got2 = camproj.remap(img, (np.ascontiguousarray(m[..., 0]), np.ascontiguousarray(m[..., 1])), ctx=ctx)
    assert np.array_equal(got, got2)


def test_undistorter_matches_cached_remap(ctx):
    cam = opencv_camera(5)
    m, _ = cam.undistort_map(ctx=ctx)
    rng = np.random.default_rng(5)
    frame = rng.integers(0, 256, (SIZE[1], SIZE[0], 3), dtype=np.uint8)
    with camproj.Undistorter(cam, np.uint8, 3, ctx=ctx) as und:
        out = np.zeros_like(frame)
        got = und(frame, out=out)
        assert got is out
        assert np.array_equal(out, camproj.remap(frame, m, ctx=ctx))
    with pytest.raises(ValueError, match="closed"):
        und(frame)


def test_compact_undistorter(ctx):
    """A compact map stays within its error of cv2's exact map at every pixel, the frames
    are remap's with the positions it reports, and info says what it keeps."""
    cam = opencv_camera(5)
    m1, m2 = cv2.initUndistortRectifyMap(K, np.array(BC[5]), None, K, SIZE, cv2.CV_32FC1)
    rng = np.random.default_rng(6)
    frame = rng.integers(0, 256, (SIZE[1], SIZE[0], 3), dtype=np.uint8)
    with camproj.Undistorter(cam, np.uint8, 3, max_map_error=0.02, check_every_pixel=True,
                             ctx=ctx) as und:
        info = und.info
        assert info["mode"] == "map" and 8 <= info["grid_spacing"] <= 64
        assert 0 < info["map_error"] <= 0.02
        assert info["checked_pixels"] == SIZE[0] * SIZE[1]
        pos = und.map()
        assert pos.shape == (SIZE[1], SIZE[0], 2) and pos.dtype == np.float32
        err = np.hypot(pos[..., 0] - m1, pos[..., 1] - m2).max()
        tol = 0.02 + (0 if ctx.backend == "cpu" else TOL["TOL_GPU_MAP_PX"])
        assert err <= tol, f"{err} px"
        assert np.array_equal(und(frame), camproj.remap(frame, pos, ctx=ctx))
    with camproj.Undistorter(cam, np.uint8, 3, ctx=ctx) as exact:
        assert exact.info["grid_spacing"] == 0 and exact.info["map_error"] == 0
    with pytest.raises(camproj.Error, match="max_map_error"):
        camproj.Undistorter(cam, np.uint8, 3, max_map_error=2.0, ctx=ctx)


def test_fisheye_new_camera_matrix():
    D = np.array([0.05, -0.02, 0.004, -0.001])
    cam = camproj.Camera.fisheye(K, D, size=SIZE)
    for balance in (0.0, 0.5, 1.0):
        ref = cv2.fisheye.estimateNewCameraMatrixForUndistortRectify(K, D, SIZE, np.eye(3), balance=balance)
        got = cam.balanced_new_K(balance)
        assert np.allclose(got, ref, rtol=TOL["TOL_NEW_CAMERA_FISHEYE_ANISOTROPIC"])


@pytest.mark.parametrize("count", [0, 5, 8])
def test_jacobians_match_opencv(cpu, count):
    D = np.array(BC[count]) if count else np.zeros(0)
    cam = camproj.Camera.opencv(K, D if count else None, RVEC, TVEC)
    pts = points_in_view(500, seed=11)
    ref_uv, ref_j = cv2.projectPoints(pts, RVEC, TVEC, K, D if count else np.zeros(5))
    J, status = cam.jacobians(pts, ctx=cpu, opencv=True)
    assert np.all(status == camproj.Status.OK)
    assert J.shape == (2 * len(pts), 10 + count)
    full = cam.jacobians(pts, ctx=cpu)
    assert np.abs(full.uv - ref_uv.reshape(-1, 2)).max() < TOL["TOL_PROJECT_VS_OPENCV_PX"]
    ref = ref_j[:, :10 + count]
    scale = np.abs(ref).max(axis=0) + 1e-300
    assert np.max(np.abs(J - ref) / scale) < 1e-7
    # The structured form holds the same numbers.
    assert np.allclose(full.rotation[:, 0, :], J[0::2, 0:3], rtol=1e-12, atol=1e-9)
    assert np.allclose(full.point.shape, (len(pts), 2, 3))
