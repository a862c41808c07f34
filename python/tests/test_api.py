"""The rest of the API: seed models, attributes and round trips, calibration files,
resident points, depth images, statuses and the documentation."""
import os
import pydoc
import re

import cv2
import numpy as np
import pytest

import camproj
from conftest import BC, K, RVEC, SIZE, SOURCE, TVEC, opencv_camera, points_in_view


def test_status_enum_is_the_library_list():
    names = [s.name.lower() for s in camproj.Status]
    assert names == [camproj.status_name(int(s)) for s in camproj.Status]
    assert camproj.Status.OK == 0 and camproj.Status.OUTSIDE_IMAGE == 5


def test_attributes_and_opencv_round_trip():
    cam = camproj.Camera.opencv(K, BC[8], RVEC, TVEC, size=SIZE)
    K2, D2, r2, t2 = cam.to_opencv()
    assert np.allclose(K2, K) and np.allclose(D2, BC[8]) and np.allclose(r2, RVEC) and np.allclose(t2, TVEC)
    assert (cam.fx, cam.fy, cam.cx, cam.cy, cam.skew) == (K[0, 0], K[1, 1], K[0, 2], K[1, 2], 0.0)
    assert cam.size == SIZE and cam.distortion == "brown_conrady" and cam.model == "perspective"
    assert np.allclose(cam.R, cv2.Rodrigues(RVEC)[0], atol=1e-15)
    assert np.allclose(cam.centre, -cam.R.T @ TVEC)
    P = cam.projection_matrix()
    assert np.allclose(P, K @ np.hstack([cam.R, TVEC[:, None]]))
    assert cam.with_size(None).size is None
    assert camproj.Camera.opencv(K, BC[5], RVEC, TVEC, size=SIZE) == opencv_camera(5)


def test_physical_intrinsics():
    f, ku, kv, u0, v0, theta = 35.0, 100.0, 120.0, 320.0, 240.0, np.radians(89.0)
    cam = camproj.Camera.from_physical(f, ku, kv, u0, v0, theta)
    expect = np.array([[f * ku, -f * ku / np.tan(theta), u0], [0, f * kv / np.sin(theta), v0], [0, 0, 1]])
    assert np.allclose(cam.K, expect, rtol=1e-14)
    inverted = camproj.Camera.from_physical(f, ku, kv, u0, v0, image_plane="inverted")
    uv, _, _ = inverted.project(np.array([[0.1, 0.05, 2.0]]), ctx=camproj.Context("cpu"))
    assert np.allclose(uv[0], [u0 - f * ku * 0.05, v0 - f * kv * 0.025])


def test_weak_perspective_and_affine(cpu):
    cam = camproj.Camera.opencv(K, None, RVEC, TVEC)
    weak = cam.weak_perspective(4.0)
    assert weak.model == "weak_perspective" and weak.reference_depth == 4.0
    pts = points_in_view(100)
    xc = pts @ cam.R.T + TVEC
    uv, _, _ = weak.project(pts, ctx=cpu)
    expect = np.stack([K[0, 0] * xc[:, 0] / 4 + K[0, 2], K[1, 1] * xc[:, 1] / 4 + K[1, 2]], axis=1)
    assert np.allclose(uv, expect, rtol=1e-12)
    M = np.array([[2.0, 0.1, 0.0, 5.0], [0.0, 3.0, 0.2, -1.0], [0, 0, 0, 1]])
    aff = camproj.Camera.affine(M)
    uv, _, _ = aff.project(pts, ctx=cpu)
    assert np.allclose(uv, pts @ M[:2, :3].T + M[:2, 3], rtol=1e-12)
    assert np.allclose(aff.affine_matrix, M[:2])
    ortho = camproj.Camera.orthographic(10.0, 12.0, 1.0, 2.0)
    uv, _, _ = ortho.project(pts, ctx=cpu)
    assert np.allclose(uv, pts[:, :2] * [10, 12] + [1, 2])


def test_wide_angle_model_round_trip(ctx):
    cam = camproj.Camera.perspective(K, "double_sphere", [-0.2, 0.6], size=SIZE)
    pts = points_in_view(2000, spread=1.5)
    uv, depth, st = cam.project(pts, ctx=ctx)
    ok = st == camproj.Status.OK
    back, st2 = cam.unproject(uv[ok], depth[ok], ctx=ctx)
    assert np.all(st2 == camproj.Status.OK)
    assert np.abs(back - pts[ok]).max() < (1e-8 if ctx.backend == "cpu" else 2e-2)


def test_read_calibration_of_opencv_samples():
    path = "/usr/share/doc/opencv-doc/examples/data/left_intrinsics.yml"
    if not os.path.exists(path):
        pytest.skip("opencv-doc is not installed")
    cal = camproj.read_calibration(path)
    fs = cv2.FileStorage(path, cv2.FILE_STORAGE_READ)
    assert np.allclose(cal.camera.K, fs.getNode("camera_matrix").mat())
    assert np.allclose(cal.camera.D, fs.getNode("distortion_coefficients").mat().ravel())
    assert cal.size == (int(fs.getNode("image_width").real()), int(fs.getNode("image_height").real()))
    assert len(cal.views) == fs.getNode("extrinsic_parameters").mat().shape[0]


def test_write_and_read_back(tmp_path):
    cam = opencv_camera(8)
    for name in ("c.yml", "c.json", "c.txt"):
        camproj.write_calibration(tmp_path / name, cam)
        back = camproj.read_calibration(tmp_path / name).camera
        assert np.allclose(back.K, cam.K) and np.allclose(back.D, cam.D) and back.size == cam.size
    with pytest.raises(camproj.UnsupportedError):
        camproj.write_calibration(tmp_path / "w.yml", camproj.Camera.perspective(K, "mei", [0.5, 0, 0, 0, 0]))


def test_resident_points(ctx):
    cam = opencv_camera()
    pts = points_in_view(100_000).astype(np.float32)
    res = camproj.ResidentPoints(pts, ctx=ctx)
    assert len(res) == len(pts)
    a = cam.project(res, ctx=ctx)
    b = cam.project(pts, ctx=ctx)
    assert np.array_equal(a.uv, b.uv, equal_nan=True) and np.array_equal(a.status, b.status)
    other = camproj.Context("cpu")
    with pytest.raises(ValueError, match="another context"):
        cam.project(res, ctx=other)
    res.close()
    with pytest.raises(ValueError, match="closed"):
        cam.project(res, ctx=ctx)
    other.close()


def test_depth_image_against_numpy(ctx):
    cam = camproj.Camera.opencv(K, None, size=SIZE)
    rng = np.random.default_rng(8)
    n = 50_000
    z = rng.uniform(1, 10, n)
    pts = np.stack([rng.uniform(-0.5, 0.5, n) * z, rng.uniform(-0.4, 0.4, n) * z, z], axis=1)
    r = cam.render_depth(pts.astype(np.float32), index=True, hits=True, ctx=ctx)
    assert r.depth.shape == (SIZE[1], SIZE[0]) and r.depth.dtype == np.float32
    uv = pts[:, :2] / pts[:, 2:] * [K[0, 0], K[1, 1]] + [K[0, 2], K[1, 2]]
    px = np.floor(uv + 0.5).astype(int)
    inside = (px[:, 0] >= 0) & (px[:, 0] < SIZE[0]) & (px[:, 1] >= 0) & (px[:, 1] < SIZE[1])
    ref = np.full(SIZE[::-1], np.inf)
    np.minimum.at(ref, (px[inside, 1], px[inside, 0]), z[inside])
    filled = np.isfinite(ref)
    hit = r.index != camproj.DEPTH_NO_POINT
    # Pixels may differ where a point lies at rounding distance of a pixel edge.
    assert np.mean(hit != filled) < 1e-3
    both = hit & filled
    assert np.mean(np.abs(r.depth[both] - ref[both]) > 1e-4 * ref[both]) < 1e-3
    assert r.hits.sum() >= both.sum()
    mm = cam.render_depth(pts, dtype=np.uint16, ctx=ctx).depth
    assert mm.dtype == np.uint16 and np.abs(mm[both].astype(float) - 1000 * ref[both]).max() <= 1.0 + 1e-9 * 1e4


def test_help_tells_units_shapes_and_statuses():
    text = pydoc.render_doc(camproj.Camera.project, renderer=pydoc.plaintext)
    for word in ("(n, 3)", "pixels", "Status", "BEHIND_CAMERA", "GIL", "out"):
        assert word in text, word
    assert "world units" in camproj.Camera.t.__doc__
    assert "pixels" in camproj.Camera.fx.__doc__


def test_stubs_name_every_public_object():
    stub = open(os.path.join(os.path.dirname(camproj.__file__), "__init__.pyi")).read()
    for name in camproj.__all__:
        assert name in stub, name
    for name in dir(camproj.Camera):
        if not name.startswith("_"):
            assert f"def {name}" in stub or f"{name}:" in stub, name


def bilinear(image, uv):
    """Exact bilinear sampling with OpenCV's pixel centres (reference)."""
    x, y = uv[:, 0], uv[:, 1]
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    im = image.astype(np.float64).reshape(image.shape[0], image.shape[1], -1)
    return ((1 - fy) * ((1 - fx) * im[y0, x0] + fx * im[y0, x0 + 1]) +
            fy * ((1 - fx) * im[y0 + 1, x0] + fx * im[y0 + 1, x0 + 1]))


def test_sample_colors_and_visibility(ctx):
    cam = opencv_camera(5)
    rng = np.random.default_rng(12)
    yy, xx = np.mgrid[0:SIZE[1], 0:SIZE[0]]
    image = np.dstack([np.sin(xx / 13.0) * 100, np.cos(yy / 7.0) * 50, xx * 0.1 + yy]).astype(np.float32)
    pts = points_in_view(20000, seed=13)
    uv, _, st = cam.project(pts, ctx=camproj.Context("cpu"))
    inner = (st == camproj.Status.OK) & (uv[:, 0] > 1) & (uv[:, 0] < SIZE[0] - 2) & \
            (uv[:, 1] > 1) & (uv[:, 1] < SIZE[1] - 2)
    colors, status = cam.sample_colors(pts, image, ctx=ctx)
    assert colors.shape == (len(pts), 3) and colors.dtype == np.float32
    assert np.all(status[inner] == camproj.Status.OK)
    ref = bilinear(image, uv[inner])
    tol = 1e-4 if ctx.backend == "cpu" else 0.5  # the GPU's pixel is within 1e-3 px
    assert np.abs(colors[inner] - ref).max() < tol * np.abs(ref).max()
    # Occlusion: a card at 2 m in front of a wall at 6 m hides the wall's middle.
    K_ = cam.K
    plain = camproj.Camera.opencv(K_, None, size=SIZE)
    u, v = np.meshgrid(np.linspace(5, 630, 300), np.linspace(5, 470, 220))
    rays = np.stack([(u.ravel() - K_[0, 2]) / K_[0, 0], (v.ravel() - K_[1, 2]) / K_[1, 1], np.ones(u.size)], 1)
    wall = rays * 6.0
    mid = (np.abs(u.ravel() - 320) < 80) & (np.abs(v.ravel() - 240) < 60)
    card = rays[mid] * 2.0
    cloud = np.vstack([wall, card])
    vis = plain.visibility(cloud, splat_radius=2, relative_tolerance=0.01, ctx=ctx)
    s = vis.status
    assert np.all(s[len(wall):] == camproj.Status.OK)  # the card is in front
    hidden = mid.copy()
    edge = (np.abs(np.abs(u.ravel() - 320) - 80) < 4) | (np.abs(np.abs(v.ravel() - 240) - 60) < 4)
    assert np.all(s[:len(wall)][hidden & ~edge] == camproj.Status.OCCLUDED)
    assert np.all(s[:len(wall)][~mid & ~edge] == camproj.Status.OK)
    assert vis.counts[camproj.Status.OCCLUDED] == int((s == camproj.Status.OCCLUDED).sum())
    col = plain.sample_colors(cloud, image, occlusion_aware=True, splat_radius=2,
                              relative_tolerance=0.01, ctx=ctx)
    assert np.array_equal(col.status == camproj.Status.OCCLUDED, s == camproj.Status.OCCLUDED)
    assert np.all(np.isnan(col.colors[s == camproj.Status.OCCLUDED]))


def test_context_options_and_info(vulkan):
    info = vulkan.info
    assert info["backend"] == "vulkan" and info["max_storage_buffer_range"] > 0
    assert info["device_name"] in [d["name"] for d in camproj.list_devices()]
    with camproj.Context("vulkan", device=0, validation=True) as v:
        assert v.info["validation_enabled"] is True
        cam = opencv_camera()
        cam.project(points_in_view(1000).astype(np.float32), ctx=v)
        cam.undistort_map(ctx=v)
        assert v.info["validation_errors"] == 0
    with camproj.Context("cpu", threads=1) as c:
        assert c.info["threads"] == 1 and c.info["cpu_simd"]
    with pytest.raises(ValueError, match="threads must be"):
        camproj.Context("cpu", threads=0)
    with pytest.raises(ValueError, match="backend must be one of"):
        camproj.Context("cuda")
    with pytest.raises(camproj.NoDeviceError):
        camproj.Context("vulkan", device="no such device")


def test_python_m_camproj_prints_what_camproj_info_prints():
    import subprocess
    import sys
    out = subprocess.run([sys.executable, "-m", "camproj"], capture_output=True, text=True,
                         check=True).stdout
    tool = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(camproj.__file__))),
                        "tools", "camproj")
    if not os.path.exists(tool):
        pytest.skip("this build has no camproj tool (-DCAMPROJ_BUILD_TOOLS=OFF)")
    want = subprocess.run([tool, "info"], capture_output=True, text=True, check=True).stdout
    if "vulkan devices: none (" in want:  # the tool also says why; the module cannot
        want = re.sub(r"vulkan devices: none \(.*\)", "vulkan devices: none", want)
    assert out == want
