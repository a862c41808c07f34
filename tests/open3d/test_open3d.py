#!/usr/bin/python3
"""camproj's depth images and clouds against Open3D (Debian's python3-open3d 0.16), for a
pinhole camera, through the camproj tool:

- `camproj project --depth` against `open3d.t.geometry.PointCloud.project_to_depth_image`;
- `camproj cloud` against `open3d.t.geometry.PointCloud.create_from_depth_image`.

Open3D's conventions, translated here (docs/architecture.md, "Against Open3D"): a point
lands on pixel round(u), round(v), as camproj's floor(u + 0.5) away from exact halves; its
depth images are float32 in depth * depth_scale units (not rounded, also for the default
scale 1000) and drop points beyond depth_max (3 m by default); there is no lens. camproj
writes float32 world units (.tiff) or rounded 16-bit millimetres (.png).

Usage: test_open3d.py CAMPROJ CLI_CHECK WORKDIR (cli_check turns TIFFs, which Open3D does
not read, into raw pixels). Exit 0 pass, 1 fail, 77 skip (no Open3D, unless
CAMPROJ_TEST_REQUIRE_OPEN3D=1)."""
import os
import subprocess
import sys

try:
    import numpy as np
    import open3d as o3d
except ImportError as e:
    if os.environ.get("CAMPROJ_TEST_REQUIRE_OPEN3D", "0") != "0":
        print(f"FAIL: cannot import Open3D ({e}); install python3-open3d")
        sys.exit(1)
    print(f"skipped: no Open3D ({e}); install python3-open3d")
    sys.exit(77)

camproj, cli_check, work = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)
os.chdir(work)
W, H, FX, FY, CX, CY = 640, 480, 525.0, 520.0, 319.5, 239.5
failures = 0


def check(ok, what):
    global failures
    print(("ok: " if ok else "FAIL: ") + what)
    failures += not ok


with open("pinhole.yml", "w") as f:
    f.write(f"""%YAML:1.0
---
image_width: {W}
image_height: {H}
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ {FX}, 0., {CX}, 0., {FY}, {CY}, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
""")

# A cloud in the camera frame (the pose is the identity): 200k points in view at 0.5-8 m,
# float32 values so that both sides read the same numbers.
rng = np.random.default_rng(13)
n = 200000
z = rng.uniform(0.5, 8.0, n)
pts = np.stack([(rng.uniform(-0.5, W - 0.5, n) - CX) / FX * z,
                (rng.uniform(-0.5, H - 0.5, n) - CY) / FY * z, z], axis=1).astype(np.float32)
pts = pts.astype(np.float64)
with open("cloud.ply", "wb") as f:
    f.write(f"ply\nformat binary_little_endian 1.0\nelement vertex {n}\nproperty double x\n"
            "property double y\nproperty double z\nend_header\n".encode())
    pts.astype("<f8").tofile(f)


def run(*args):
    r = subprocess.run([camproj, *args], capture_output=True, text=True)
    if r.returncode != 0:
        print(r.stderr)
    return r.returncode == 0


K = o3d.core.Tensor([[FX, 0, CX], [0, FY, CY], [0, 0, 1]], dtype=o3d.core.Dtype.Float64)
E = o3d.core.Tensor(np.eye(4), dtype=o3d.core.Dtype.Float64)
pc = o3d.t.geometry.PointCloud(o3d.core.Tensor(pts.astype(np.float32)))

# Depth images: float32 metres.
check(run("project", "--calib", "pinhole.yml", "--points", "cloud.ply", "--depth", "depth.tiff"),
      "camproj project --depth depth.tiff")
check(subprocess.run([cli_check, "raw", "depth.tiff", "depth.f32"]).returncode == 0,
      "depth.tiff to raw float32")
ours = np.fromfile("depth.f32", dtype=np.float32).reshape(H, W)
theirs = pc.project_to_depth_image(W, H, K, E, depth_scale=1.0, depth_max=100.0)
theirs = np.asarray(theirs.as_tensor().numpy()).reshape(H, W)
filled = np.count_nonzero(theirs)
same = np.isclose(ours, theirs, rtol=1e-6, atol=0)
# Where they differ, the pixel's winners project within float rounding of a pixel edge
# (Open3D computes u, v in float32): find each pixel's nearest point on both sides.
u = pts[:, 0] / pts[:, 2] * FX + CX
v = pts[:, 1] / pts[:, 2] * FY + CY
near_edge = (np.abs((u + 0.5) % 1.0 - 0.5) > 0.5 - 1e-4) | (np.abs((v + 0.5) % 1.0 - 0.5) > 0.5 - 1e-4)
ix, iy = np.floor(u + 0.5).astype(int), np.floor(v + 0.5).astype(int)
edge_pixels = np.zeros((H, W), bool)
inside = (ix >= 0) & (ix < W) & (iy >= 0) & (iy < H) & near_edge
edge_pixels[iy[inside], ix[inside]] = True
# A point near an edge may land on the neighbouring pixel on the other side: mark those too.
for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
    jx, jy = ix + dx, iy + dy
    ok = near_edge & (jx >= 0) & (jx < W) & (jy >= 0) & (jy < H)
    edge_pixels[jy[ok], jx[ok]] = True
unexplained = np.count_nonzero(~same & ~edge_pixels)
print(f"  depth images: {filled} pixels filled by Open3D, {np.count_nonzero(~same)} differ, "
      f"{unexplained} of them not at a pixel edge")
check(filled > n / 4 and unexplained == 0, "camproj's float depth image is Open3D's")

# 16-bit millimetres: camproj rounds what Open3D leaves as float32 z * 1000.
check(run("project", "--calib", "pinhole.yml", "--points", "cloud.ply", "--depth", "depth.png"),
      "camproj project --depth depth.png")
check(subprocess.run([cli_check, "raw", "depth.png", "depth.u16"]).returncode == 0,
      "depth.png to raw uint16")
mm = np.fromfile("depth.u16", dtype=np.uint16).reshape(H, W)
theirs_mm = pc.project_to_depth_image(W, H, K, E, depth_scale=1000.0, depth_max=100.0)
theirs_mm = np.asarray(theirs_mm.as_tensor().numpy()).reshape(H, W)
# Open3D's float32 z * 1000 is itself rounded: allow its float error on top of the half unit.
rounding = np.abs(mm.astype(np.float64) - theirs_mm.astype(np.float64))
print(f"  16-bit images: largest |camproj - Open3D| {rounding[~edge_pixels].max():.4g} mm")
check(np.count_nonzero((rounding > 0.5 + 1e-3) & ~edge_pixels) == 0,
      "camproj's 16-bit depth image is Open3D's depth_scale 1000 image, rounded")

# Back to clouds: the same points (camproj's in row-major order; Open3D's in its threads'
# order, so both are sorted by pixel).
check(run("cloud", "--calib", "pinhole.yml", "--depth", "depth.tiff", "--frame", "camera", "-o",
          "back.ply"), "camproj cloud --depth depth.tiff")
with open("back.ply", "rb") as f:
    header = b""
    while not header.endswith(b"end_header\n"):
        header += f.read(1)
    back = np.frombuffer(f.read(), dtype="<f8").reshape(-1, 3)
o3d_depth = o3d.t.geometry.Image(o3d.core.Tensor(ours.reshape(H, W, 1)))
theirs_back = o3d.t.geometry.PointCloud.create_from_depth_image(
    o3d_depth, K, E, depth_scale=1.0, depth_max=100.0)
theirs_back = theirs_back.point["positions"].numpy().astype(np.float64)
print(f"  clouds: camproj {len(back)} points, Open3D {len(theirs_back)}")
same_count = len(back) == len(theirs_back)


def by_pixel(p):
    """The points in the order of the pixels they came from (Open3D's order is its threads')."""
    px = np.floor(p[:, 0] / p[:, 2] * FX + CX + 0.5) + W * np.floor(p[:, 1] / p[:, 2] * FY + CY + 0.5)
    return p[np.argsort(px, kind="stable")]


back, theirs_back = by_pixel(back), by_pixel(theirs_back)
worst = np.max(np.abs(back - theirs_back) / np.maximum(np.abs(theirs_back), 1e-3)) if same_count else np.inf
print(f"  largest relative difference {worst:.3g} (bound 1e-6: Open3D computes in float32)")
check(same_count and worst < 1e-6, "camproj's cloud of the depth image is Open3D's")
sys.exit(1 if failures else 0)
