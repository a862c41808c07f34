"""Every public function and method of camproj, called as a typed program would: mypy
--strict checks this file against the generated stubs (test_typing.py), and the suite runs
it, so that the stubs describe calls that work."""
from __future__ import annotations

import os
import tempfile

import numpy as np
import numpy.typing as npt

import camproj


def use_everything(backend: str = "cpu") -> int:
    """Calls each public name once; returns how many calls ran."""
    calls = 0
    ctx = camproj.Context("cpu" if backend == "cpu" else "vulkan", threads=2)
    K = np.array([[500.0, 0.0, 320.0], [0.0, 500.0, 240.0], [0.0, 0.0, 1.0]])
    cam = camproj.Camera.opencv(K, [0.1, -0.05, 0.0, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.5],
                                size=(640, 480))
    fish = camproj.Camera.fisheye(K, [0.05, -0.01, 0.0, 0.0], size=(640, 480))
    persp = camproj.Camera.perspective(K, "brown_conrady", [0.1, 0.0, 0.0, 0.0], R=np.eye(3),
                                       t=[0.0, 0.0, 0.0], size=(640, 480))
    phys = camproj.Camera.from_physical(8.0, 100.0, 100.0, 320.0, 240.0)
    affine = camproj.Camera.affine(np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]]))
    ortho = camproj.Camera.orthographic(100.0, 100.0, 320.0, 240.0)
    weak = cam.weak_perspective(3.0).with_size((640, 480))
    calls += 7
    points: npt.NDArray[np.float64] = np.random.default_rng(0).uniform([-1, -1, 2], [1, 1, 5], (100, 3))
    uv, depth, status = cam.project(points, ctx=ctx)
    assert uv is not None and depth is not None and status is not None
    pixel = cam.project([0.1, 0.2, 2.0], ctx=ctx).uv
    cam.unproject(uv, depth, ctx=ctx, max_iterations=20)
    cam.undistort_points(uv[:, None, :], ctx=ctx, tolerance=1e-9)
    cam.jacobians(points, ctx=ctx)
    map_, _ = cam.undistort_map(ctx=ctx)
    image = np.zeros((480, 640, 3), np.uint8)
    camproj.remap(image, map_, ctx=ctx)
    with camproj.Undistorter(cam, np.uint8, 3, ctx=ctx) as und:
        und(image)
        assert und.size == (640, 480)
    rendered = cam.render_depth(points, ctx=ctx)
    cam.sample_colors(points, image, ctx=ctx)
    cam.visibility(points, rendered.depth, ctx=ctx)
    resident = camproj.ResidentPoints(points, ctx)
    cam.project(resident, ctx=ctx)
    assert len(resident) == 100
    resident.close()
    cloud = cam.depth_to_points(rendered.depth, ctx=ctx)
    rays = cam.depth_rays(ctx=ctx)
    rays.to_points(rendered.depth, image)
    camproj.DepthRays(cam, measure="range", ctx=ctx).size
    with camproj.ColorAccumulator(points, np.uint8, 3, choice="central", ctx=ctx) as acc:
        acc.add_view(0, cam, image)
        part = camproj.ColorAccumulator(points, np.uint8, 3, choice="central", ctx=ctx)
        part.add_view(1, cam, image, rendered.depth)
        near, met = part.render_depth(cam)
        assert near.shape == rendered.depth.shape[:2] and isinstance(met, bool)
        acc.merge(part)
        part.close()
        assert acc.stats()["views"] == 2 and acc.result().views.shape == (100,)
    assert camproj.colorize_views(points, [cam], [image], threads=2).status.shape == (100,)
    assert "mean" in camproj.VIEW_CHOICES
    assert cam.may_see_box([-1.0, -1.0, 2.0], [1.0, 1.0, 3.0], margin=2.0)
    calls += 25
    cam.to_opencv(), cam.projection_matrix(), cam.optimal_new_K(0.5), fish.balanced_new_K(0.5)
    cam.distort_normalized([0.1, 0.1]), cam.undistort_normalized([0.1, 0.1]), cam.valid_domain()
    fish.valid_angle(), cam.weak_perspective_reference_depth(points)
    cam.weak_perspective_error(points, 3.0)
    calls += 10
    assert cloud.points.shape == (480, 640, 3) and pixel is not None
    for c in (persp, phys, affine, ortho, weak):
        _ = (c.model, c.K, c.R, c.t, c.size)
    other = camproj.Camera.opencv(np.array([[505.0, 0, 322], [0, 503.0, 238], [0, 0, 1]]), size=(640, 480))
    R1, R2, P1, P2, Q, roi1, roi2 = camproj.stereo_rectify(cam.with_size((640, 480)), other, np.eye(3),
                                                           [-0.1, 0.0, 0.0], alpha=0.0)
    calls += 1
    with tempfile.TemporaryDirectory() as tmp:
        camproj.write_calibration(os.path.join(tmp, "c.yml"), cam)
        cal = camproj.read_calibration(os.path.join(tmp, "c.yml"))
        cal.write(os.path.join(tmp, "d.json"))
        camproj.calibration_from_bytes(cal.to_bytes("opencv-yaml"))
        rig = camproj.Rig([cal.camera, other])
        camproj.write_rig(os.path.join(tmp, "rig.yaml"), rig)
        rig = camproj.read_rig(os.path.join(tmp, "rig.yaml"))
        rig.write(os.path.join(tmp, "rig.json"), "basalt")
        camproj.rig_from_bytes(rig.to_bytes("kalibr"))
        rig.relative_pose(0, 1)
        posed = camproj.posed_images_from_bytes(b"1 1 0 0 0 0 0 1 1 a.png\n\n", name="images.txt")
        camproj.write_posed_images(os.path.join(tmp, "images.txt"), posed)
        posed = camproj.read_posed_images(os.path.join(tmp, "images.txt"))
        registered: camproj.PosedImage = posed[0]
        placed: camproj.Extrinsics = registered.extrinsics
        assert camproj.posed_images_to_bytes([registered]) and placed.R.shape == (3, 3)
        calls += 9
    M = camproj.mat4_identity()
    v3 = [1.0, 2.0, 3.0]
    R = camproj.rotation_from_rvec([0.1, 0.2, 0.3])
    ext = camproj.extrinsics_from_rvec_tvec([0.1, 0.2, 0.3], v3)
    pose = camproj.pose_from_extrinsics(ext)
    results = [
        camproj.to_homogeneous2([1.0, 2.0]), camproj.to_homogeneous3(v3),
        camproj.from_homogeneous2([1.0, 2.0, 2.0]), camproj.from_homogeneous3([1.0, 2.0, 3.0, 2.0]),
        camproj.normalize_homogeneous2([1.0, 2.0, 2.0]), camproj.normalize_homogeneous3([1.0, 2.0, 3.0, 2.0]),
        camproj.homogeneous2_equivalent([1.0, 2.0, 1.0], [2.0, 4.0, 2.0], 1e-9),
        camproj.homogeneous3_equivalent([1.0, 2.0, 3.0, 1.0], [2.0, 4.0, 6.0, 2.0], 1e-9),
        camproj.mat4_translation(v3), camproj.mat4_scaling(v3), camproj.mat4_rotation_x(0.1),
        camproj.mat4_rotation_y(0.1), camproj.mat4_rotation_z(0.1), camproj.mat4_rotation_axis(v3, 0.1),
        camproj.mat4_shear([0.1, 0, 0, 0, 0, 0]), camproj.mat4_from_linear(R, v3), camproj.mat3_identity(),
        camproj.mat3_translation([1.0, 2.0]), camproj.mat3_scaling([1.0, 2.0]), camproj.mat3_rotation(0.1),
        camproj.mat3_shear(0.1, 0.2), camproj.mat4_multiply(M, M), camproj.mat3_multiply(R, R),
        camproj.mat4_transform_point(M, v3), camproj.mat4_transform_homogeneous(M, [1.0, 2.0, 3.0, 1.0]),
        camproj.mat3_transform_point(R, [1.0, 2.0]), camproj.mat4_inverse(M), camproj.mat3_inverse(R),
        camproj.mat4_inverse_translation(camproj.mat4_translation(v3)),
        camproj.mat4_inverse_scaling(camproj.mat4_scaling(v3)),
        camproj.mat4_inverse_rotation(camproj.mat4_rotation_x(0.1)), camproj.mat4_inverse_rigid(M),
        camproj.mat4_about_point(M, v3), camproj.mat3_about_point(R, [1.0, 2.0]), camproj.mat3_transpose(R),
        camproj.mat3_determinant(R), camproj.mat4_linear_part(M), camproj.rotation_x(0.1),
        camproj.rotation_y(0.1), camproj.rotation_z(0.1), camproj.rotation_from_axis_angle(v3, 0.1),
        camproj.rotation_to_axis_angle(R), camproj.rotation_to_rvec(R),
        camproj.rotation_from_quaternion([1.0, 0.0, 0.0, 0.0]), camproj.rotation_to_quaternion(R),
        camproj.extrinsics_identity(), camproj.extrinsics_from_pose(pose),
        camproj.extrinsics_to_rvec_tvec(ext), camproj.extrinsics_to_matrix(ext),
        camproj.extrinsics_from_matrix(M), camproj.pose_to_matrix(pose), camproj.pose_from_matrix(M),
        camproj.pose_from_quaternion([1.0, 0.0, 0.0, 0.0], v3),
        camproj.pose_look_at([0.0, 0.0, -5.0], [0.0, 0.0, 0.0], [0.0, -1.0, 0.0]),
        camproj.world_to_camera(ext, v3), camproj.camera_to_world(ext, v3),
        camproj.decompose_projection_matrix(cam.projection_matrix()),
        camproj.view_rotation(0.1, 0.0, 0.0), camproj.view_intrinsics("pinhole", 640, 480, 1.0, 0.8),
        camproj.view_fov_limits_of("cylindrical"),
    ]
    camproj.rotation_validate(R)
    calls += len(results) + 4
    assert camproj.status_name(0) == "ok" and int(camproj.Status.OK) == 0
    assert isinstance(camproj.list_devices(), list) and camproj.default_context().backend
    assert camproj.info_text().startswith("camproj ")
    assert camproj.__version__ == camproj.library_version
    calls += 4
    ctx.close()
    return calls


if __name__ == "__main__":
    print(use_everything())
