"""Undistorts every photograph of a folder with one calibration file.

    python3 undistort_folder.py CALIBRATION FOLDER OUTPUT [--alpha A] [--backend B]

The calibration (OpenCV YAML/JSON, ROS or COLMAP) gives the camera; an Undistorter is made
once for the photographs' size (its map computed once on the backend) and then called per
photograph, writing into one reused output array. --alpha picks the new camera matrix as
cv2.getOptimalNewCameraMatrix does (0: only valid pixels, 1: every source pixel; default:
the calibration's own K)."""
import argparse
import os
import sys

import cv2
import numpy as np

import camproj


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("calibration")
    p.add_argument("folder")
    p.add_argument("output")
    p.add_argument("--alpha", type=float, default=None)
    p.add_argument("--backend", default="auto", choices=("auto", "cpu", "vulkan"))
    args = p.parse_args(argv)
    camera = camproj.read_calibration(args.calibration).camera
    names = sorted(n for n in os.listdir(args.folder) if n.lower().endswith((".jpg", ".jpeg", ".png")))
    os.makedirs(args.output, exist_ok=True)
    ctx = camproj.Context(args.backend)
    undistorters = {}  # one per (size, channels): the photographs may differ
    for name in names:
        image = cv2.imread(os.path.join(args.folder, name), cv2.IMREAD_UNCHANGED)
        if image is None:
            print(f"{name}: not an image, skipped", file=sys.stderr)
            continue
        size = (image.shape[1], image.shape[0])
        channels = 1 if image.ndim == 2 else image.shape[2]
        key = (size, channels, image.dtype.str)
        if key not in undistorters:
            cam = camera.with_size(size)
            new_K = None if args.alpha is None else cam.optimal_new_K(args.alpha)[0]
            undistorters[key] = (camproj.Undistorter(cam, image.dtype, channels, new_K=new_K, ctx=ctx),
                                 np.empty_like(image))
        undistort, out = undistorters[key]
        undistort(image, out=out)
        cv2.imwrite(os.path.join(args.output, name), out)
        print(f"{name}: {size[0]}x{size[1]} undistorted on {ctx.backend}")
    for undistort, _ in undistorters.values():
        undistort.close()
    ctx.close()


if __name__ == "__main__":
    main()
