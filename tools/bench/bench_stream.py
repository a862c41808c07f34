#!/usr/bin/env python3
"""Memory and time of `camproj colorize` over a cloud in a file, the cloud in memory against
`--stream` (a part at a time), on the scene of bench_views.cpp made larger: a ground of
200 m x 200 m in 5 m cells (each cell's points consecutive), seen from above by 100 cameras
on a 10 x 10 grid, each seeing about 5% of it, with COLMAP's sparse model and random
320x240 photographs. Reports each run's wall time and peak resident memory (the child's
ru_maxrss) and checks that both write the same file.

    python3 tools/bench/bench_stream.py build/tools/camproj [--points N] [--part-points P]
        [--dir DIR]

It writes about 13 bytes a point (a float32 PLY) plus 40 for each output, into DIR (a
temporary folder by default, removed afterwards)."""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np


def write_scene(folder, n, rng):
    cells = 40
    per_cell = n // (cells * cells)
    n = per_cell * cells * cells
    path = os.path.join(folder, "ground.ply")
    with open(path, "wb") as f:
        f.write(b"ply\nformat binary_little_endian 1.0\nelement vertex %d\n" % n)
        f.write(b"property float x\nproperty float y\nproperty float z\nend_header\n")
        for cy in range(cells):  # a row of cells at a time, in cell order
            block = np.empty((cells, per_cell, 3), np.float32)
            block[:, :, 0] = (np.arange(cells)[:, None] + rng.random((cells, per_cell))) * 5.0
            block[:, :, 1] = (cy + rng.random((cells, per_cell))) * 5.0
            block[:, :, 2] = 0.05 * rng.random((cells, per_cell))
            f.write(block.astype("<f4").tobytes())
    sparse = os.path.join(folder, "sparse")
    photos = os.path.join(folder, "photos")
    os.makedirs(sparse)
    os.makedirs(photos)
    with open(os.path.join(sparse, "cameras.txt"), "w") as f:
        f.write("1 OPENCV 320 240 185 185 159.5 119.5 -0.1 0.02 0 0\n")
    # Looking straight down from 30 m: R = diag(1, -1, -1), a half turn about x.
    raw = bytearray(b"P6\n320 240\n255\n")
    with open(os.path.join(sparse, "images.txt"), "w") as f:
        for v in range(100):
            x, y = 10.0 + 20.0 * (v % 10), 10.0 + 20.0 * (v // 10)
            name = "view%03d.ppm" % v
            f.write("%d 0 1 0 0 %.17g %.17g 30 1 %s\n\n" % (v + 1, -x, y, name))
            with open(os.path.join(photos, name), "wb") as p:
                p.write(bytes(raw) + rng.integers(0, 256, 320 * 240 * 3, dtype=np.uint8).tobytes())
    return n, path, sparse, photos


def run(command):
    start = time.perf_counter()
    child = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(child.pid, 0)
    seconds = time.perf_counter() - start
    message = child.stderr.read().decode().strip()
    child.stderr.close()
    if status != 0:
        sys.exit("failed: %s\n%s" % (" ".join(command), message))
    return seconds, usage.ru_maxrss / 1024.0, message  # ru_maxrss is in KiB on Linux


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("camproj")
    parser.add_argument("--points", type=int, default=20_000_000)
    parser.add_argument("--part-points", type=int, default=4_194_304)
    parser.add_argument("--dir")
    args = parser.parse_args()
    folder = args.dir or tempfile.mkdtemp(prefix="camproj-stream-")
    try:
        n, cloud, sparse, photos = write_scene(folder, args.points, np.random.default_rng(11))
        common = [args.camproj, "colorize", "--colmap", sparse, "--images", photos, "--points",
                  cloud, "--backend", "cpu", "--tolerance", "0.01", "--relative-tolerance", "0.01"]
        size = os.path.getsize(cloud) / 2**20
        print("%d points (a %.0f MiB PLY) from 100 views of 320x240, each seeing about 5%%:"
              % (n, size))
        memory = run(common + ["-o", os.path.join(folder, "memory.ply")])
        stream = run(common + ["-o", os.path.join(folder, "stream.ply"), "--stream",
                               "--part-points", str(args.part_points)])
        for name, (seconds, rss, _) in (("in memory", memory), ("--stream", stream)):
            print("  %-10s %7.1f s  %7.0f MiB peak resident" % (name, seconds, rss))
        same = subprocess.run(["cmp", "-s", os.path.join(folder, "memory.ply"),
                               os.path.join(folder, "stream.ply")]).returncode == 0
        print("  parts of %d points; the same file: %s" % (args.part_points, "yes" if same else "NO"))
        print("  " + stream[2].splitlines()[-1])
        return 0 if same else 1
    finally:
        if not args.dir:
            shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
