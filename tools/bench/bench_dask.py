#!/usr/bin/env python3
"""camproj.dask.colorize on a distributed.LocalCluster of 1 and 2 worker processes (one
thread each, loopback) against the single-machine call, and the scheduler's overhead per
task:

    PYTHONPATH=build/python python3 tools/bench/bench_dask.py [--points N] [--views V] [--json]

(Debian's python3 with python3-dask and python3-distributed.)

The scene: a ground of N points in cells of 5 m (each cell's points consecutive), seen from
20 m up by V 640x480 cameras in a row, each seeing a few percent of it; chunks of 250,000
points, kept on the workers (persisted), the photographs scattered to them. Each figure is
the fastest of three runs, the cluster already started and its workers warm (their
contexts made). Reported: points per second end to end (the result
gathered on the client), the per-task cost of the two passes (depth images, then
colouring per chunk) from the workers' task timings, and the scheduler's overhead: the
time per task of 2,000 tasks that do nothing, run on the same cluster.
"""
import argparse
import json
import sys

import numpy as np

import camproj
import camproj.dask as cdask
from camproj.bench import best_seconds
import dask
import dask.array as da
import distributed


def scene(n, views):
    rng = np.random.default_rng(7)
    cells = max(1, int(np.sqrt(n / 250)))
    per = n // (cells * cells)
    pts = np.empty((cells * cells * per, 3))
    k = 0
    for cy in range(cells):
        for cx in range(cells):
            pts[k:k + per, 0] = (cx + rng.uniform(0, 1, per)) * 5.0
            pts[k:k + per, 1] = (cy + rng.uniform(0, 1, per)) * 5.0
            pts[k:k + per, 2] = rng.uniform(0, 0.05, per)
            k += per
    extent = cells * 5.0
    K = np.array([[500.0, 0, 319.5], [0, 500.0, 239.5], [0, 0, 1]])
    R = np.diag([1.0, -1.0, -1.0])
    cams = []
    for v in range(views):
        centre = np.array([(v + 0.5) * extent / views, extent / 2, 20.0])
        cams.append(camproj.Camera.opencv(K, [-0.1, 0.02, 0, 0, 0], camproj.rotation_to_rvec(R),
                                          -R @ centre, size=(640, 480)))
    images = [rng.integers(0, 256, (480, 640, 3), dtype=np.uint8) for _ in cams]
    return pts, cams, images


def fastest(fn, rounds=3):
    return best_seconds(fn, rounds)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=4_000_000)
    ap.add_argument("--views", type=int, default=20)
    ap.add_argument("--chunk", type=int, default=250_000)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    pts, cams, images = scene(a.points, a.views)
    n = len(pts)
    options = dict(relative_tolerance=0.01, measure="range")
    lines = []

    def report(impl, seconds, comment=""):
        row = {"case": f"colour {n} points from {a.views} views 640x480, chunks of {a.chunk}",
               "implementation": impl, "threads": 1, "median_ms": seconds * 1e3,
               "throughput": n / seconds / 1e6, "unit": "Mpts/s", "comment": comment}
        lines.append(row)
        print(json.dumps(row) if a.json else
              f"  {impl:<44} {seconds * 1e3:9.1f} ms {n / seconds / 1e6:8.2f} Mpts/s {comment}")

    ctx = camproj.Context("cpu", threads=1)
    t_local = fastest(lambda: camproj.colorize_views(pts, cams, images, ctx=ctx, **options))
    report("colorize_views, one process, 1 thread", t_local)
    points = da.from_array(pts, chunks=(a.chunk, 3))
    for workers in (1, 2):
        cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                           processes=True, host="127.0.0.1",
                                           dashboard_address=None)
        client = distributed.Client(cluster)
        # The points and photographs live on the workers, as a map read from storage there
        # would: what is timed is the colouring, not the client's uploads.
        on_workers = client.persist(points)
        distributed.wait(on_workers)
        scattered = client.scatter(images, broadcast=True)
        run = lambda: client.compute(list(cdask.colorize(on_workers, cams, scattered, dtype=np.uint8,
                                                         channels=3, **options)), sync=True)
        run()  # warm: the workers' contexts and imports
        t = fastest(run)
        report(f"camproj.dask.colorize, {workers} worker(s)", t,
               f"{t_local / t:.2f}x one process")
        # What each kind of task costs on a worker (its compute time), from one more run.
        with distributed.get_task_stream(client) as stream:
            run()
        costs = {}
        for task in stream.data:
            prefix = task["key"].split("-")[0].strip("('")
            spent = sum(s["stop"] - s["start"] for s in task["startstops"] if s["action"] == "compute")
            total, count = costs.get(prefix, (0.0, 0))
            costs[prefix] = (total + spent, count + 1)
        for prefix in ("_partial_depth", "_nearer", "_colour_chunk"):
            if prefix in costs:
                total, count = costs[prefix]
                row = {"case": "task cost", "implementation": f"{prefix}, {workers} worker(s)",
                       "threads": 1, "median_ms": total / count * 1e3, "throughput": count,
                       "unit": "tasks", "comment": f"mean compute time of {count} tasks"}
                lines.append(row)
                print(json.dumps(row) if a.json else
                      f"  {prefix:<16} {count:5d} tasks, {total / count * 1e3:8.2f} ms each on a worker")
        # The scheduler's own cost: tasks that do nothing.
        noop = [dask.delayed(lambda i: i)(i) for i in range(2000)]
        t_noop = fastest(lambda: client.compute(noop, sync=True), rounds=2)
        if not a.json:
            print(f"  scheduler overhead with {workers} worker(s): {t_noop / 2000 * 1e3:.2f} ms a task")
        lines.append({"case": "scheduler overhead", "implementation": f"{workers} worker(s)",
                      "threads": 1, "median_ms": t_noop / 2000 * 1e3, "throughput": 2000 / t_noop,
                      "unit": "tasks/s", "comment": "2000 tasks that do nothing"})
        if a.json:
            print(json.dumps(lines[-1]))
        client.close()
        cluster.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
