"""One context shared by a thread pool gives what serial calls give, on both backends; the
GIL is released during bulk calls, so the threads overlap."""
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import camproj
from conftest import opencv_camera, points_in_view


def test_thread_pool_matches_serial(ctx):
    cams = [opencv_camera(c) for c in (4, 5, 8, 12, 14)]
    clouds = [points_in_view(50_000, seed=s).astype(np.float32) for s in range(8)]
    jobs = [(cams[i % len(cams)], clouds[i % len(clouds)]) for i in range(24)]
    serial = [cam.project(pts, ctx=ctx) for cam, pts in jobs]
    frame = np.random.default_rng(3).integers(0, 256, (480, 640), dtype=np.uint8)
    und = camproj.Undistorter(cams[1], np.uint8, 1, ctx=ctx)
    ref_frame = und(frame)

    def work(i):
        cam, pts = jobs[i]
        return cam.project(pts, ctx=ctx), und(frame)

    with ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(work, range(len(jobs))))
    for (got, img), ref in zip(results, serial):
        assert np.array_equal(got.uv, ref.uv, equal_nan=True)
        assert np.array_equal(got.status, ref.status)
        assert got.counts == ref.counts
        assert np.array_equal(img, ref_frame)
    und.close()


def test_gil_released_during_bulk_calls(cpu):
    """A Python thread keeps running while another thread is inside a long projection."""
    cam = opencv_camera()
    pts = points_in_view(3_000_000, seed=9)
    ticks = []
    stop = []

    def counter():
        while not stop:
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    one = camproj.Context("cpu", threads=1)
    import threading
    th = threading.Thread(target=counter)
    th.start()
    while not ticks:  # the counter runs before the window opens
        time.sleep(0.001)
    t0 = time.perf_counter()
    cam.project(pts, ctx=one)
    t1 = time.perf_counter()
    stop.append(1)
    th.join()
    inside = [t for t in ticks if t0 < t < t1]
    # Holding the GIL for the call would leave the counter no tick inside it (one at most,
    # from before the call took the GIL); five ticks of 1 ms sleeps need the call released.
    assert len(inside) >= 5, (t1 - t0, len(inside))
    one.close()
