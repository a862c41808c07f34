"""The parts of the library beyond projection, each against its OpenCV counterpart or a
numpy reference, on both backends where they run on a context: stereo rectification,
depth images back to clouds, rigs, the fixed-size transforms, the target views, the lens
on one point, the log through Python's logging and an imported Vulkan device."""
import dataclasses
import io
import logging

import cv2
import numpy as np
import pytest

import camproj
from conftest import BC, K, SIZE, TOL, gpu_tol, points_in_view

K2 = np.array([[600.0, 0.0, 330.0], [0.0, 598.0, 236.0], [0.0, 0.0, 1.0]])
R_PAIR = cv2.Rodrigues(np.array([0.012, -0.021, 0.004]))[0]
T_PAIR = np.array([-0.12, 0.003, 0.0015])


# ---- stereo_rectify ----

@pytest.mark.parametrize("alpha", [None, 0.0, 0.4, 1.0])
@pytest.mark.parametrize("zero_disparity", [True, False])
def test_stereo_rectify_is_cv2s(alpha, zero_disparity):
    d1, d2 = np.array(BC[5]), np.array(BC[4])
    a = camproj.Camera.opencv(K, d1, size=SIZE)
    b = camproj.Camera.opencv(K2, d2, size=SIZE)
    r = camproj.stereo_rectify(a, b, R_PAIR, T_PAIR, alpha=alpha, zero_disparity=zero_disparity)
    ref = cv2.stereoRectify(K, d1, K2, d2, SIZE, R_PAIR, T_PAIR,
                            flags=cv2.CALIB_ZERO_DISPARITY if zero_disparity else 0,
                            alpha=-1 if alpha is None else alpha)
    R1, R2, P1, P2, Q, roi1, roi2 = r  # unpacks as cv2's seven values
    for name, got, want in zip(("R1", "R2", "P1", "P2", "Q"), (R1, R2, P1, P2, Q), ref[:5]):
        assert got.shape == want.shape, name
        assert np.abs(got - want).max() <= 1e-6 * max(1.0, np.abs(want).max()), name
    for got, want in ((roi1, ref[5]), (roi2, ref[6])):
        assert np.abs(np.array(got) - np.array(want)).max() <= 1, (got, want)
    assert r.vertical is False


def test_fisheye_stereo_rectify_is_cv2_fisheyes():
    d = np.array([0.05, -0.01, 0.002, -0.0005])
    a = camproj.Camera.fisheye(K, d, size=SIZE)
    b = camproj.Camera.fisheye(K2, d, size=SIZE)
    r = camproj.stereo_rectify(a, b, R_PAIR, T_PAIR, balance=0.3)
    ref = cv2.fisheye.stereoRectify(K, d, K2, d, SIZE, R_PAIR, T_PAIR, cv2.CALIB_ZERO_DISPARITY,
                                    balance=0.3)
    for name, got, want in zip(("R1", "R2", "P1", "P2", "Q"), r[:5], ref):
        assert np.abs(got - want).max() <= 2e-3 * max(1.0, np.abs(want).max()), name


def test_stereo_rectify_refuses_bad_pairs():
    a = camproj.Camera.opencv(K, size=SIZE)
    with pytest.raises(camproj.InvalidArgumentError):
        camproj.stereo_rectify(a, a, np.eye(3), np.zeros(3))
    with pytest.raises(camproj.InvalidArgumentError):
        camproj.stereo_rectify(a, camproj.Camera.opencv(K), np.eye(3), T_PAIR)
    with pytest.raises(ValueError, match="R must have shape"):
        camproj.stereo_rectify(a, a, np.eye(2), T_PAIR)
    with pytest.raises(TypeError, match="second"):
        camproj.stereo_rectify(a, "b", np.eye(3), T_PAIR)


# ---- depth images back to clouds ----

def test_depth_to_points_matches_cv2_rgbd_and_reprojects(ctx):
    cam = camproj.Camera.opencv(K, size=SIZE)
    rng = np.random.default_rng(5)
    depth = rng.uniform(0.5, 4.0, (SIZE[1], SIZE[0])).astype(np.float32)
    depth[::7, ::5] = 0  # empty pixels
    cloud = cam.depth_to_points(depth, frame="camera", ctx=ctx)
    ref = cv2.rgbd.depthTo3d(depth, K.astype(np.float32))
    ok = cloud.status == camproj.Status.OK
    assert cloud.points.shape == (SIZE[1], SIZE[0], 3) and cloud.status.shape == depth.shape
    assert ok.sum() == (depth > 0).sum()
    assert np.isnan(cloud.points[~ok]).all()
    assert np.abs(cloud.points[ok] - ref[ok]).max() < gpu_tol(ctx, 1e-5, 1e-4)


def test_depth_to_points_through_a_lens_and_pose(ctx):
    cam = camproj.Camera.opencv(K, BC[5], [0.1, -0.2, 0.05], [0.3, -0.1, 0.5], size=SIZE)
    pts = points_in_view(40000, rvec=np.array([0.1, -0.2, 0.05]), tvec=np.array([0.3, -0.1, 0.5]))
    depth = cam.render_depth(pts, ctx=ctx).depth
    rays = cam.depth_rays(ctx=ctx)
    assert rays.size == SIZE
    color = np.random.default_rng(1).integers(0, 255, (SIZE[1], SIZE[0], 3), np.uint8)
    cloud = rays.to_points(depth, color, dtype="float64")
    ok = cloud.status == camproj.Status.OK
    assert ok.sum() > 1000 and cloud.points.dtype == np.float64
    v, u = np.nonzero(ok)
    uv = cam.project(cloud.points[ok], ctx=ctx).uv
    assert np.abs(uv - np.stack([u, v], 1)).max() < gpu_tol(ctx, 1e-4, 2e-3)
    assert (cloud.colors[ok] == color[ok]).all()
    with pytest.raises(camproj.InvalidArgumentError):
        rays.to_points(depth[:10])


def test_depth_rays_need_an_image_size(cpu):
    with pytest.raises(camproj.InvalidArgumentError):
        camproj.Camera.opencv(K).depth_rays(ctx=cpu)
    with pytest.raises(ValueError, match="measure"):
        camproj.Camera.opencv(K, size=SIZE).depth_rays(measure="far", ctx=cpu)


# ---- rigs ----

def kalibr_text():
    rows = np.hstack([R_PAIR, T_PAIR[:, None]])
    t = "\n".join(f"  - [{', '.join(repr(float(x)) for x in row)}]" for row in rows)
    cam = ("  camera_model: pinhole\n  intrinsics: [{}, {}, {}, {}]\n  distortion_model: radtan\n"
           "  distortion_coeffs: [-0.05, 0.01, 0.0002, 0.00002]\n  resolution: [640, 480]\n")
    return ("cam0:\n" + cam.format(610.0, 605.0, 322.5, 241.0) +
            "cam1:\n  T_cn_cnm1:\n" + t + "\n  - [0.0, 0.0, 0.0, 1.0]\n" +
            cam.format(600.0, 598.0, 330.0, 236.0))


def test_rig_reads_poses_and_round_trips(tmp_path):
    rig = camproj.rig_from_bytes(kalibr_text().encode(), name="camchain.yaml")
    assert len(rig) == 2 and all(isinstance(c, camproj.Camera) for c in rig)
    R, t = rig.relative_pose(0, 1)
    assert np.abs(R - R_PAIR).max() < 1e-12 and np.abs(t - T_PAIR).max() < 1e-12
    assert np.allclose(rig[1].K, K2) and np.allclose(rig[0].R, np.eye(3))
    for fmt, name in (("kalibr", "rig.yaml"), ("basalt", "rig.json")):
        rig.write(tmp_path / name)
        back = camproj.read_rig(tmp_path / name)
        assert np.abs(back.relative_pose(0, 1).R - R_PAIR).max() < 1e-9
        assert np.allclose(back[1].K, K2)
        pts = points_in_view(200, rvec=np.zeros(3), tvec=np.zeros(3))  # the same lens, maybe
        assert np.abs(back[1].project(pts).uv - rig[1].project(pts).uv).max() < 1e-9  # more terms
        assert camproj.rig_from_bytes(rig.to_bytes(fmt)).cameras[1].size == (640, 480)
    # A rectification straight from the rig, as cv2's from the same numbers.
    r = camproj.stereo_rectify(rig[0].with_size((640, 480)), rig[1], *rig.relative_pose(0, 1))
    ref = cv2.stereoRectify(rig[0].K, rig[0].D, rig[1].K, rig[1].D, (640, 480), R_PAIR, T_PAIR,
                            flags=cv2.CALIB_ZERO_DISPARITY)
    assert np.abs(r.P2 - ref[3]).max() < 1e-6 * np.abs(ref[3]).max()


COLMAP_IMAGES = (
    b"# Image list with two lines of data per image:\n"
    b"1 0.851773 0.0165051 0.503764 -0.142941 -0.737434 1.02973 3.74354 1 P1180141.JPG\n"
    b"2362.39 248.498 58396 1784.7 268.254 -1\n"
    b"2 1 0 0 0 0.25 -0.5 2 2 sub/P1180142.JPG\n\n"
)


def test_posed_images_read_pose_and_round_trip(tmp_path):
    images = camproj.posed_images_from_bytes(COLMAP_IMAGES, name="images.txt")
    assert [im.image_id for im in images] == [1, 2] and images[1].name == "sub/P1180142.JPG"
    assert images[0].rotation == (0.851773, 0.0165051, 0.503764, -0.142941)
    # World to camera, as OpenCV's rvec/tvec: cv2.projectPoints with the same pose agrees.
    e = images[0].extrinsics
    cam = camproj.Camera.perspective(np.array([[800.0, 0, 320], [0, 800, 240], [0, 0, 1]]), R=e.R, t=e.t)
    pts = np.array([[0.1, -0.2, 0.5], [0.0, 0.3, 1.0], [-0.4, 0.1, 0.2]])
    ref, _ = cv2.projectPoints(pts, cv2.Rodrigues(e.R)[0], e.t, cam.K, None)
    assert np.abs(cam.project(pts).uv - ref.reshape(-1, 2)).max() < 1e-9
    q = np.array(images[0].rotation)
    w, x, y, z = q / np.linalg.norm(q)
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    assert np.abs(e.R - R).max() < 1e-12
    camproj.write_posed_images(tmp_path / "images.txt", images)
    back = camproj.read_posed_images(tmp_path / "images.txt")
    assert back == images
    assert camproj.posed_images_to_bytes(back) == (tmp_path / "images.txt").read_bytes()


def test_posed_images_errors():
    with pytest.raises(camproj.ParseError, match=r"images.txt:2: QW QX QY QZ: the quaternion's length"):
        camproj.posed_images_from_bytes(b"# c\n1 2 0 0 0 0 0 0 1 a.png\n", name="images.txt")
    with pytest.raises(camproj.ParseError, match=r"IMAGE_ID 1 again"):
        camproj.posed_images_from_bytes(b"1 1 0 0 0 0 0 0 1 a\n\n1 1 0 0 0 0 0 0 1 b\n")
    with pytest.raises(camproj.FileError):
        camproj.read_posed_images("/no/such/images.txt")
    good = camproj.PosedImage(1, 1, (1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0), "a.png")
    with pytest.raises(ValueError, match="holds a blank"):
        camproj.posed_images_to_bytes([dataclasses.replace(good, name="a b.png")])
    with pytest.raises(ValueError, match="from 0 to 4294967295"):
        camproj.posed_images_to_bytes([dataclasses.replace(good, image_id=-1)])
    with pytest.raises(ValueError, match="from 0 to 4294967295"):
        camproj.posed_images_to_bytes([dataclasses.replace(good, camera_id=2**32)])
    with pytest.raises(ValueError, match="appears twice"):
        camproj.posed_images_to_bytes([good, good])
    with pytest.raises(TypeError):
        camproj.posed_images_to_bytes([dataclasses.replace(good, rotation=(1.0, 0.0, 0.0))])  # type: ignore[arg-type]


def test_rig_errors_name_the_file_and_line(tmp_path):
    with pytest.raises(camproj.ParseError, match=r"rig.yaml:2"):
        camproj.rig_from_bytes(b"cam0:\n  camera_model: pinhole-radtan\n", name="rig.yaml")
    with pytest.raises(camproj.FileError):
        camproj.read_rig(tmp_path / "missing.yaml")
    with pytest.raises(ValueError, match="format must be one of 'kalibr', 'basalt'"):
        camproj.rig_from_bytes(b"", format="colmap")
    rig = camproj.rig_from_bytes(kalibr_text().encode())
    with pytest.raises(camproj.InvalidArgumentError):
        rig.relative_pose(0, 5)
    with pytest.raises(ValueError, match="1 to 16 cameras"):
        camproj.Rig([])


def test_calibration_is_a_typed_object(tmp_path):
    cam = camproj.Camera.opencv(K, BC[5], size=SIZE)
    camproj.write_calibration(tmp_path / "c.yml", cam)
    cal = camproj.read_calibration(tmp_path / "c.yml")
    assert isinstance(cal, camproj.Calibration)
    assert np.allclose(cal.camera.K, K) and cal.size == SIZE and cal.views == []
    again = camproj.calibration_from_bytes(cal.to_bytes("opencv-json"))
    assert np.allclose(again.camera.D, cam.D)
    with pytest.raises(camproj.ParseError):
        camproj.calibration_from_bytes(b"%YAML:1.0\ncamera_matrix: [", name="broken.yml")


# ---- the fixed-size functions ----

def test_transforms_are_the_course_formulas():
    rv = np.array([0.3, -0.2, 0.1])
    R = camproj.rotation_from_rvec(rv)
    assert np.abs(R - cv2.Rodrigues(rv)[0]).max() < 1e-15
    assert np.abs(camproj.rotation_to_rvec(R) - rv).max() < 1e-12
    axis, angle = camproj.rotation_to_axis_angle(R)
    assert abs(angle - np.linalg.norm(rv)) < 1e-12
    assert np.abs(camproj.rotation_from_axis_angle(axis, angle) - R).max() < 1e-12
    q = camproj.rotation_to_quaternion(R)
    assert np.abs(camproj.rotation_from_quaternion(q) - R).max() < 1e-12
    M = camproj.mat4_multiply(camproj.mat4_translation([1, 2, 3]), camproj.mat4_rotation_z(0.5))
    assert np.abs(camproj.mat4_inverse(M) - np.linalg.inv(M)).max() < 1e-12
    assert np.abs(camproj.mat4_inverse_rigid(M) - np.linalg.inv(M)).max() < 1e-12
    p = camproj.mat4_transform_point(M, (1.0, 0.0, 0.0))
    assert np.allclose(p, [1 + np.cos(0.5), 2 + np.sin(0.5), 3])
    assert np.allclose(camproj.from_homogeneous3(camproj.to_homogeneous3([1, 2, 3])), [1, 2, 3])
    assert camproj.homogeneous2_equivalent([1, 2, 1], [2, 4, 2], 1e-12)
    ext = camproj.extrinsics_from_rvec_tvec(rv, [0.1, 0.2, 0.3])
    pose = camproj.pose_from_extrinsics(ext)
    assert np.allclose(pose.t, -R.T @ [0.1, 0.2, 0.3])
    assert np.allclose(camproj.camera_to_world(ext, camproj.world_to_camera(ext, [1, 2, 3])), [1, 2, 3])
    P = K @ np.hstack([R, [[0.1], [0.2], [0.3]]])
    K_, ext_, centre = camproj.decompose_projection_matrix(P)
    assert np.allclose(K_, K) and np.allclose(ext_.R, R) and np.allclose(centre, pose.t)
    with pytest.raises(camproj.SingularError):
        camproj.mat3_inverse(np.zeros((3, 3)))
    with pytest.raises(camproj.InvalidArgumentError):
        camproj.rotation_validate(2 * np.eye(3))
    with pytest.raises(ValueError, match="m must have shape"):
        camproj.mat4_inverse(np.eye(3))
    with pytest.raises(TypeError, match="missing argument"):
        camproj.mat4_about_point(np.eye(4))


def test_target_views_and_the_lens_on_one_point():
    Kv = camproj.view_intrinsics("pinhole", 640, 480, np.radians(90), np.radians(70))
    assert np.isclose(Kv[0, 0], 320 / np.tan(np.radians(45))) and Kv[0, 2] == 319.5
    (max_x, incl_x), _ = camproj.view_fov_limits_of("equirectangular")
    assert np.isclose(max_x, 2 * np.pi) and incl_x
    R = camproj.view_rotation(0.2, 0.0, 0.0)
    assert np.allclose(R, camproj.rotation_y(0.2).T)
    with pytest.raises(camproj.InvalidArgumentError):
        camproj.view_intrinsics("pinhole", 640, 480, np.pi, 1.0)
    cam = camproj.Camera.opencv(K, BC[5])
    xy, status = cam.distort_normalized([0.1, -0.2])
    pix = cv2.projectPoints(np.array([[0.1, -0.2, 1.0]]), np.zeros(3), np.zeros(3), K, np.array(BC[5]))[0]
    assert status == camproj.Status.OK
    assert np.allclose(K[:2, :2] @ xy + K[:2, 2], pix.ravel(), atol=1e-9)
    back, status, iterations = cam.undistort_normalized(xy)
    assert np.allclose(back, [0.1, -0.2], atol=1e-10) and iterations >= 1
    fish = camproj.Camera.fisheye(K, [0.05, -0.01, 0.002, -0.0005])
    assert 0 < fish.valid_angle() <= np.pi


def test_weak_perspective_report(cpu):
    cam = camproj.Camera.opencv(K)
    pts = np.random.default_rng(2).uniform([-1, -1, 9], [1, 1, 11], (500, 3))
    z0 = cam.weak_perspective_reference_depth(pts)
    assert np.isclose(z0, pts[:, 2].mean())
    report = cam.weak_perspective_error(pts)
    ref = np.abs(cam.project(pts, ctx=cpu).uv - cam.weak_perspective(z0).project(pts, ctx=cpu).uv)
    assert np.isclose(report["max_error_px"], np.linalg.norm(ref, axis=1).max())
    assert report["max_error_px"] <= report["error_bound_px"]


# ---- the log and an imported device ----

def test_the_library_logs_through_python_logging(vulkan):
    stream = io.StringIO()
    handler = logging.StreamHandler(stream)
    log = logging.getLogger("camproj")
    log.addHandler(handler)
    old = log.level
    log.setLevel(logging.DEBUG)
    try:
        with camproj.Context("vulkan") as ctx:
            assert ctx.backend == "vulkan"
    finally:
        log.removeHandler(handler)
        log.setLevel(old)
    assert stream.getvalue().strip(), "no message reached the 'camproj' logger"


def test_an_imported_vulkan_device_projects_as_the_cpu(vulkan, cpu):
    handles = vulkan.vulkan_handles
    assert {"instance", "device", "queue", "queue_family"} <= set(handles)
    with camproj.Context("vulkan", vulkan_import=handles) as imported:
        assert imported.info["imported"]
        cam = camproj.Camera.opencv(K, BC[5], size=SIZE)
        pts = points_in_view(1000)
        got = cam.project(pts, ctx=imported).uv
        assert np.abs(got - cam.project(pts, ctx=cpu).uv).max() < 1e-3
    with pytest.raises(ValueError, match="vulkan_import needs device"):
        camproj.Context("vulkan", vulkan_import={k: v for k, v in handles.items() if k != "device"})
    with pytest.raises(camproj.UnsupportedError):
        cpu.vulkan_handles


# ---- target views against cv2.omnidir ----

# Q (row-major): omnidir's view frame to camproj's, per view (tests/test_wide_angle.c).
OMNIDIR_VIEWS = [
    ("pinhole", 1, np.eye(3), 2.0, 1.5),
    ("cylindrical", 2, np.array([[0, 1, 0], [0, 0, 1], [1, 0, 0]], float), 4.0, 2.0),
    ("equirectangular", 3, np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]], float), 4.5, 2.5),
    ("stereographic", 4, np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]], float), 4.0, 3.0),
]


@pytest.mark.parametrize("view,flag,Q,fov_x,fov_y", OMNIDIR_VIEWS)
def test_views_are_cv2_omnidirs(ctx, view, flag, Q, fov_x, fov_y):
    xi, D = 1.2, np.array([-0.05, 0.004, -2e-4, 3e-4])
    Km = np.array([[600 * 2.2, 0.7, 639.5], [0, 605 * 2.2, 479.5], [0, 0, 1]])
    cam = camproj.Camera.perspective(Km, "mei", [xi, *D], size=(1280, 960))
    W, H = 180, 90
    R = camproj.view_rotation(0.3, -0.2, 0.1)
    nk = camproj.view_intrinsics(view, W, H, fov_x, fov_y)
    map_, status = cam.undistort_map((W, H), R=R, new_K=nk, projection=view, ctx=ctx)
    P = nk.copy()
    if view == "equirectangular":
        # omnidir's rows are its polar angle, its columns the azimuth (transposed).
        P = np.linalg.inv([[0, 1 / nk[1, 1], np.pi / 2 - nk[1, 2] / nk[1, 1]],
                           [-1 / nk[0, 0], 0, np.pi / 2 + nk[0, 2] / nk[0, 0]], [0, 0, 1]])
    mx, my = cv2.omnidir.initUndistortRectifyMap(Km, D, np.array([xi]), Q.T @ R, P, (W, H),
                                                 cv2.CV_32FC1, flag)
    ok = status == camproj.Status.OK
    assert ok.sum() > W * H / 2
    assert np.isnan(map_[~ok]).all()
    err = np.hypot(map_[..., 0] - mx, map_[..., 1] - my)[ok]
    assert err.max() < gpu_tol(ctx, TOL["TOL_MAP_VS_OPENCV_PX"], TOL["TOL_GPU_MAP_PX"]), err.max()


def test_depth_rays_refuse_bad_input_and_outlive_no_one(cpu):
    cam = camproj.Camera.opencv(K, size=SIZE)
    depth = np.ones((SIZE[1], SIZE[0]), np.float32)
    with pytest.raises(TypeError, match="depth must be"):
        cam.depth_to_points(depth.astype(np.float64), ctx=cpu)
    with pytest.raises(ValueError, match="depth must have one channel"):
        cam.depth_to_points(np.ones((SIZE[1], SIZE[0], 2), np.float32), ctx=cpu)
    with pytest.raises(camproj.InvalidArgumentError):
        cam.depth_to_points(depth, np.zeros((10, 10, 3), np.uint8), ctx=cpu)
    with pytest.raises(ValueError, match="frame must be one of 'world', 'camera'"):
        cam.depth_to_points(depth, frame="rig", ctx=cpu)
    with pytest.raises(TypeError, match="dtype must be float32 or float64"):
        cam.depth_to_points(depth, dtype="uint8", ctx=cpu)
    # The rays keep their context until they are closed; a closed context refuses calls.
    ctx = camproj.Context("cpu")
    with cam.depth_rays(ctx=ctx) as rays:
        ctx.close()
        with pytest.raises(ValueError, match="context of the depth rays is closed"):
            rays.to_points(depth)
    with pytest.raises(ValueError, match="the depth rays are closed"):
        rays.to_points(depth)
    assert rays.size == (0, 0)


def test_rig_and_stereo_name_bad_arguments():
    cam = camproj.Camera.opencv(K, size=SIZE)
    with pytest.raises(TypeError, match=r"cameras\[1\]"):
        camproj.Rig([cam, "not a camera"])
    with pytest.raises(ValueError, match=r"cameras\[0\]: a rig holds perspective cameras"):
        camproj.Rig([camproj.Camera.orthographic(1.0, 1.0, 0.0, 0.0)])
    with pytest.raises(TypeError, match="T must be a sequence of 3 numbers"):
        camproj.stereo_rectify(cam, cam, np.eye(3), "T")
    with pytest.raises(camproj.InvalidArgumentError):
        camproj.stereo_rectify(cam, cam, np.eye(3), T_PAIR, alpha=2.0)
