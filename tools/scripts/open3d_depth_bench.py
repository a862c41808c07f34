#!/usr/bin/python3
"""Times Open3D's project_to_depth_image for `camproj bench projection` (the depth-image case
against Open3D), in the bench's run: the same float32 points, the same pinhole camera.

Usage: open3d_depth_bench.py POINTS.f32 WIDTH HEIGHT FX FY CX CY REPEATS
POINTS.f32 holds x, y, z per point (float32, camera frame: the pose is the identity).
Prints one line "median_ms FILLED" (the median of REPEATS runs after one warm-up, and the
pixels the last run filled); exit 77 when Open3D is not installed. Open3D's threads follow
OMP_NUM_THREADS, which the bench sets to its own thread count."""
import sys
import time

try:
    import numpy as np
    import open3d as o3d
except ImportError:
    sys.exit(77)

path = sys.argv[1]
w, h = int(sys.argv[2]), int(sys.argv[3])
fx, fy, cx, cy = (float(a) for a in sys.argv[4:8])
repeats = int(sys.argv[8])
pts = np.fromfile(path, dtype=np.float32).reshape(-1, 3)
cloud = o3d.t.geometry.PointCloud(o3d.core.Tensor(pts))
K = o3d.core.Tensor([[fx, 0, cx], [0, fy, cy], [0, 0, 1]], dtype=o3d.core.Dtype.Float64)
E = o3d.core.Tensor(np.eye(4), dtype=o3d.core.Dtype.Float64)
times = []
for r in range(repeats + 1):
    t = time.perf_counter()
    image = cloud.project_to_depth_image(w, h, K, E, depth_scale=1.0, depth_max=1e6)
    times.append((time.perf_counter() - t) * 1e3)
depth = image.as_tensor().numpy()
print(f"{sorted(times[1:])[len(times[1:]) // 2]:.6g} {np.count_nonzero(depth)}")
