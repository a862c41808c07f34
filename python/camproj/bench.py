"""python -m camproj.bench: the binding against the C API and against cv2, in one run.

Prints, for the CPU backend at the thread counts given (OpenCV gets the same count through
cv2.setNumThreads; cv2.projectPoints itself is single-threaded):
- the binding's per-call overhead over the C API (the same camproj_project_points call
  made from C on the same arrays) at 1000 points, and the ratio at 10M points;
- Camera.project against cv2.projectPoints at 1M and 10M points;
- Undistorter against cv2.remap with cached maps (float maps and OpenCV's fixed-point
  CV_16SC2 maps) on 1080p frames.
Each figure is the fastest of several rounds (the overhead: medians of interleaved rounds).
Options: --threads 1,2 --quick.
"""
import argparse
import os
import time

import numpy as np

import camproj
from camproj import _camproj


def best_seconds(fn, rounds):
    best = float("inf")
    for _ in range(rounds):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def test_camera():
    K = np.array([[1400.0, 0.0, 960.0], [0.0, 1400.0, 540.0], [0.0, 0.0, 1.0]])
    D = np.array([-0.28, 0.09, 0.0008, -0.0004, -0.012])
    rvec, tvec = np.array([0.05, -0.1, 0.02]), np.array([0.1, 0.0, 0.5])
    return camproj.Camera.opencv(K, D, rvec, tvec, size=(1920, 1080)), K, D, rvec, tvec


def cloud(n, seed=1):
    rng = np.random.default_rng(seed)
    z = rng.uniform(2, 30, n)
    return np.stack([rng.uniform(-0.7, 0.7, n) * z, rng.uniform(-0.4, 0.4, n) * z, z], axis=1)


def overhead(cam, ctx, rounds):
    print("binding vs C API (camproj_project_points from C on the same arrays, float64; medians):")
    for n, reps in ((1000, 2000), (10_000_000, 12)):
        pts = cloud(n)
        uv = np.empty((n, 2))
        st = np.empty(n, np.uint8)
        # Interleaved rounds in alternating order, so that the machine's noise and any
        # order effect hit both sides alike; the median of each side is compared.
        c_times, py_times = [], []
        out = (uv, None, st)
        for r in range(reps):
            for side in ((0, 1) if r % 2 else (1, 0)):
                if side == 0:
                    c_times.append(_camproj._c_api_project_seconds(cam, pts, uv, st, 1, ctx))
                else:
                    t0 = time.perf_counter()
                    cam.project(pts, out=out, ctx=ctx)
                    py_times.append(time.perf_counter() - t0)
        c_best, py_best = float(np.median(c_times)), float(np.median(py_times))
        # The allocation of results is part of a call without out=; report it too.
        alloc_best = best_seconds(lambda: cam.project(pts, ctx=ctx), min(reps, 200))
        if n == 1000:
            print(f"  {n:>10} points: C {c_best * 1e6:8.1f} us, binding (out=) {py_best * 1e6:8.1f} us "
                  f"-> overhead {(py_best - c_best) * 1e6:6.1f} us; without out= {alloc_best * 1e6:8.1f} us")
        else:
            print(f"  {n:>10} points: C {c_best * 1e3:8.1f} ms, binding (out=) {py_best * 1e3:8.1f} ms "
                  f"-> {py_best / c_best:5.3f} x the C API; without out= {alloc_best * 1e3:8.1f} ms")


def versus_opencv(cam, K, D, rvec, tvec, ctx, rounds, sizes):
    import cv2
    # cv2.projectPoints from Python always computes its Jacobian (the binding returns it), so
    # the like-for-like figure is camproj's projection with its OpenCV-layout Jacobian; the
    # projection alone is what a Python user of camproj pays instead.
    print("Camera.project vs cv2.projectPoints (float64; cv2 also returns its Jacobian):")
    for n in sizes:
        pts = cloud(n)
        uv = np.empty((n, 2))
        st = np.empty(n, np.uint8)
        t_cam = best_seconds(lambda: cam.project(pts, out=(uv, None, st), ctx=ctx), rounds)
        t_jac = best_seconds(lambda: (cam.project(pts, out=(uv, None, st), ctx=ctx),
                                      cam.jacobians(pts, ctx=ctx, opencv=True)), 1 if n > 2e6 else 2)
        t_cv = best_seconds(lambda: cv2.projectPoints(pts, rvec, tvec, K, D), 1 if n > 2e6 else 2)
        print(f"  {n:>10} points: camproj {t_cam * 1e3:8.1f} ms ({t_cv / t_cam:6.1f}x), with the Jacobian "
              f"{t_jac * 1e3:8.1f} ms ({t_cv / t_jac:5.2f}x); cv2 {t_cv * 1e3:8.1f} ms")


def undistorter_vs_remap(cam, K, D, ctx, threads, rounds):
    import cv2
    cv2.setNumThreads(threads)
    frame = np.random.default_rng(2).integers(0, 256, (1080, 1920, 3), dtype=np.uint8)
    mx, my = cv2.initUndistortRectifyMap(K, D, None, K, (1920, 1080), cv2.CV_32FC1)
    m1, m2 = cv2.convertMaps(mx, my, cv2.CV_16SC2)
    out = np.empty_like(frame)
    print(f"Undistorter vs cv2.remap with cached maps, 1080p RGB uint8, {threads} threads:")
    for mode in ("map", "fused"):
        und = camproj.Undistorter(cam, np.uint8, 3, mode=mode, ctx=ctx)
        und(frame, out=out)
        t_und = best_seconds(lambda: und(frame, out=out), rounds)
        und.close()
        t_f = best_seconds(lambda: cv2.remap(frame, mx, my, cv2.INTER_LINEAR, dst=out), rounds)
        t_s = best_seconds(lambda: cv2.remap(frame, m1, m2, cv2.INTER_LINEAR, dst=out), rounds)
        print(f"  mode {mode:5}: camproj {t_und * 1e3:7.2f} ms, cv2 float maps {t_f * 1e3:7.2f} ms "
              f"({t_f / t_und:4.2f}x), cv2 16SC2 maps {t_s * 1e3:7.2f} ms ({t_s / t_und:4.2f}x)")


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m camproj.bench", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--threads", default=f"1,{os.cpu_count()}",
                   help="comma-separated CPU thread counts (default 1 and all)")
    p.add_argument("--quick", action="store_true", help="1M points only, fewer rounds")
    args = p.parse_args(argv)
    rounds = 3 if args.quick else 5
    sizes = (1_000_000,) if args.quick else (1_000_000, 10_000_000)
    cam, K, D, rvec, tvec = test_camera()
    counts = sorted({int(t) for t in args.threads.split(",")})
    print(f"camproj {camproj.__version__}, numpy {np.__version__}")
    for threads in counts:
        with camproj.Context("cpu", threads=threads) as ctx:
            print(f"== CPU backend, {threads} thread(s), {ctx.info['cpu_simd']}")
            if not args.quick:
                overhead(cam, ctx, rounds)
            versus_opencv(cam, K, D, rvec, tvec, ctx, rounds, sizes)
            undistorter_vs_remap(cam, K, D, ctx, threads, rounds)


if __name__ == "__main__":
    main()
