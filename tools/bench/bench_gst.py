#!/usr/bin/env python3
"""camprojundistort against cameraundistort (gst-plugins-bad's, Debian's gstreamer1.0-opencv)
in one run, with the same camera, thread count and frames:

    GST_PLUGIN_PATH=build/gst PYTHONPATH=build/python python3 tools/bench/bench_gst.py [--quick]

(Debian's python3 with python3-gst-1.0 and gstreamer1.0-opencv, the element to compare with.)

For each size (1080p, 4K) and format (RGB, NV12; cameraundistort takes RGB only) it times
`videotestsrc num-buffers=1 ! imagefreeze ! <element> ! fakesink` (one test frame
repeated, so the source costs next to nothing; GStreamer's Python bindings, python3-gst-1.0) from
the first frame leaving the element to the end of stream, and reports frames per second
(start-up, the calibration and the map excluded),
the source's own rate, and camprojundistort's cost per frame over the library's own
undistorter timed the same way (camproj.Undistorter from Python, out= given, the mean of
as many calls as frames, the fastest round). The camera
is opencv-doc's left_intrinsics.yml scaled to each size; cameraundistort's alpha 0 (its
default) is given to both. Threads: camproj's `threads`, OpenCV's OPENCV_FOR_THREADS_NUM.
`compact` is camprojundistort with max-map-error=0.01 (a compact map, within 0.01 px of the
exact one).
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time

import gi
import numpy as np

gi.require_version("Gst", "1.0")
from gi.repository import Gst  # noqa: E402

import camproj  # noqa: E402

DATA = "/usr/share/doc/opencv-doc/examples/data/left_intrinsics.yml"
SIZES = {"1080p": (1920, 1080), "4K": (3840, 2160)}


def scaled_camera(width, height):
    base = camproj.read_calibration(DATA).camera
    K, D, _, _ = base.to_opencv()
    s = width / base.size[0]
    K = K.copy()
    K[0, :] *= s
    K[1, :] *= height / base.size[1]
    return camproj.Camera.opencv(K, D, size=(width, height)), K, D


def opencv_settings(K, D):
    """cameraundistort's `settings`: cv::FileStorage XML in memory (cv2 of Debian's python3)."""
    script = ("import cv2, numpy as np, sys\n"
              "K = np.array(eval(sys.argv[1])); D = np.array(eval(sys.argv[2]))\n"
              "fs = cv2.FileStorage('.xml', cv2.FILE_STORAGE_WRITE | cv2.FILE_STORAGE_MEMORY)\n"
              "fs.write('cameraMatrix', K); fs.write('distCoeffs', D.reshape(1, -1))\n"
              "sys.stdout.write(fs.releaseAndGetString())\n")
    return subprocess.run(["/usr/bin/python3", "-c", script, repr(K.tolist()), repr(D.tolist())],
                          capture_output=True, text=True, check=True).stdout


def fps(description, n, rounds, settings=None):
    """Frames per second through the last element before fakesink, from its first frame
    to the end of stream (the fastest of `rounds` runs of n frames)."""
    best = 0.0
    for _ in range(rounds):
        pipeline = Gst.parse_launch(description.replace("@N@", str(n)))
        if settings is not None:
            pipeline.get_by_name("u").set_property("settings", settings)
        sink = pipeline.get_by_name("sink")
        stamps = []
        sink.set_property("signal-handoffs", True)
        sink.connect("handoff", lambda *a: stamps.append(time.perf_counter()))
        pipeline.set_state(Gst.State.PLAYING)
        msg = pipeline.get_bus().timed_pop_filtered(600 * Gst.SECOND, Gst.MessageType.EOS | Gst.MessageType.ERROR)
        pipeline.set_state(Gst.State.NULL)
        if msg is None or msg.type == Gst.MessageType.ERROR:
            raise SystemExit(f"pipeline failed: {description}: {msg.parse_error() if msg else 'timeout'}")
        if len(stamps) > 1:
            best = max(best, (len(stamps) - 1) / (stamps[-1] - stamps[0]))
    return best


def library_ms(cam, width, height, threads, n, rounds):
    """The library's own undistorter on RGB frames as the element runs it (alpha 0), timed
    as the element is: the mean of n calls, the fastest of `rounds` rounds."""
    ctx = camproj.Context("cpu", threads=threads)
    alpha0, _ = cam.optimal_new_K(0.0)
    und = camproj.Undistorter(cam, np.uint8, 3, new_K=alpha0, ctx=ctx)
    frame = np.random.default_rng(0).integers(0, 255, (height, width, 3), np.uint8)
    out = np.empty_like(frame)
    best = 1e300
    for _ in range(rounds):
        t0 = time.perf_counter()
        for _ in range(n):
            und(frame, out=out)
        best = min(best, (time.perf_counter() - t0) / n)
    und.close()
    ctx.close()
    return best * 1e3


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="1080p only, fewer frames and rounds")
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args()
    os.environ["OPENCV_FOR_THREADS_NUM"] = str(args.threads)
    Gst.init(None)
    n, rounds = (120, 3) if args.quick else (240, 5)
    print(f"camproj {camproj.library_version}, {args.threads} threads (camproj threads=, OpenCV "
          f"OPENCV_FOR_THREADS_NUM), {n} frames, fastest of {rounds}")
    with tempfile.TemporaryDirectory() as tmp:
        for name, (w, h) in SIZES.items():
            if args.quick and name != "1080p":
                continue
            cam, K, D = scaled_camera(w, h)
            calib = os.path.join(tmp, f"{name}.yml")
            camproj.write_calibration(calib, cam)
            settings = opencv_settings(K, D)
            for fmt in ("RGB", "NV12"):
                # One test frame repeated (imagefreeze): the source costs next to nothing.
                src = (f"videotestsrc num-buffers=1 ! video/x-raw,format={fmt},width={w},height={h},"
                       f"framerate=30/1 ! imagefreeze num-buffers=@N@ is-live=false")
                f_src = fps(f"{src} ! fakesink name=sink", n, rounds)
                ours = (f"{src} ! camprojundistort calibration={calib} alpha=0 backend=cpu "
                        f"threads={args.threads} ! fakesink name=sink")
                compact = ours.replace(" ! fakesink", " max-map-error=0.01 ! fakesink")
                theirs = f"{src} ! cameraundistort name=u ! fakesink name=sink"
                # The elements' runs alternate, so that the machine's slow spells hit all.
                f_cp = f_cc = f_cv = 0.0
                for _ in range(rounds):
                    f_cp = max(f_cp, fps(ours, n, 1))
                    f_cc = max(f_cc, fps(compact, n, 1))
                    if fmt == "RGB":
                        f_cv = max(f_cv, fps(theirs, n, 1, settings))
                line = (f"{name} {fmt:4}: source {f_src:7.0f} fps; camprojundistort {f_cp:6.1f} fps, "
                        f"compact {f_cc:6.1f} fps")
                if fmt == "RGB":
                    line += (f"; cameraundistort {f_cv:6.1f} fps -> {f_cp / f_cv:.2f}x, compact "
                             f"{f_cc / f_cv:.2f}x")
                    lib = library_ms(cam, w, h, args.threads, n, rounds)
                    element = 1e3 / f_cp - 1e3 / f_src
                    line += (f"; element {element:.2f} ms/frame vs library {lib:.2f} ms "
                             f"({100 * (element / lib - 1):+.0f}%)")
                print(line, flush=True)


if __name__ == "__main__":
    sys.exit(main())
