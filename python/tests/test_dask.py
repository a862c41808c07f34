"""camproj.dask on a distributed.LocalCluster of two worker processes on the loopback
address: projection, depth images and multi-view colouring byte for byte equal to the
single-machine API for three chunkings, photographs read on the workers from their paths,
and the same result when a worker process is killed in the middle of a run (its nanny
starts it again, Dask runs its tasks again). Needs python3-dask and python3-distributed;
without them the suite skips, unless CAMPROJ_TEST_REQUIRE_DASK=1 (CI) makes that a
failure. Not in the sanitizer build (CAMPROJ_TEST_SANITIZED=1): its worker processes run
the calls test_color_views makes there, and would only add minutes of start-up."""
import os
import signal
import time

import numpy as np
import pytest

import camproj

if os.environ.get("CAMPROJ_TEST_SANITIZED") == "1":
    pytest.skip("camproj.dask's suite runs in the release build", allow_module_level=True)
if os.environ.get("CAMPROJ_TEST_REQUIRE_DASK") == "1":
    import dask
    import dask.array as da
    import distributed
else:
    dask = pytest.importorskip("dask")
    da = pytest.importorskip("dask.array")
    distributed = pytest.importorskip("distributed")

import camproj.dask as cdask  # noqa: E402


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def scene(n=60000, views=5, seed=3):
    rng = np.random.default_rng(seed)
    pts = np.column_stack([rng.uniform(0, 80, n), rng.uniform(0, 60, n), rng.uniform(-0.01, 0.01, n)])
    roof = (pts[:, 0] > 20) & (pts[:, 0] < 26) & (np.arange(n) % 3 == 0)
    pts[roof, 2] += 2.5
    K = np.array([[120.0, 0, 79.5], [0, 120.0, 59.5], [0, 0, 1]])
    R = np.diag([1.0, -1.0, -1.0])
    cams = [camproj.Camera.opencv(K, [-0.1, 0.02, 0, 0, 0], camproj.rotation_to_rvec(R),
                                  -R @ np.array([12.0 + 12 * v, 25.0, 20.0]), size=(160, 120))
            for v in range(views)]
    images = [rng.integers(0, 256, (120, 160, 3), dtype=np.uint8) for _ in cams]
    return pts, cams, images


OPTIONS = dict(relative_tolerance=0.02, splat_radius=1, measure="range")


def local(pts, cams, images, **options):
    r = camproj.colorize_views(pts, cams, images, ctx=camproj.Context("cpu"), **options)
    return r.colors, r.views, r.view_counts, r.status


def same(got, expected):
    for a, b, name in zip(got, expected, ("colors", "views", "view_counts", "status")):
        assert a.dtype == b.dtype and a.shape == b.shape, name
        assert np.array_equal(a, b), f"{name}: {(a != b).sum()} differ"


@pytest.mark.parametrize("chunks", [997, 10000, 60000])
def test_byte_identical_for_any_chunking(client, chunks, tmp_path):
    import cv2

    pts, cams, images = scene()
    ctx = camproj.Context("cpu")
    points = da.from_array(pts, chunks=(chunks, 3))
    uv, depth, status = client.compute(cdask.project(points, cams[0]), sync=True)
    ref = cams[0].project(pts, ctx=ctx)
    assert np.array_equal(uv, ref.uv, equal_nan=True) and np.array_equal(status, ref.status)
    assert np.array_equal(depth, ref.depth, equal_nan=True)
    image, index = client.compute(cdask.render_depth(points, cams[1], measure="range",
                                                     splat_radius=1, index=True), sync=True)
    ref = cams[1].render_depth(pts, dtype="float32", measure="range", splat_radius=1,
                               index=True, ctx=ctx)
    assert np.array_equal(image, ref.depth) and np.array_equal(index, ref.index)
    # The photographs as files, read on the workers.
    paths = []
    for k, im in enumerate(images):
        paths.append(str(tmp_path / f"view{k}.png"))
        cv2.imwrite(paths[-1], im)
    got = client.compute(list(cdask.colorize(points, cams, paths, **OPTIONS)), sync=True)
    expected = local(pts, cams, images, **OPTIONS)
    same(got, expected)
    assert (expected[3] == camproj.Status.OK).sum() > len(pts) // 4
    assert (expected[3] == camproj.Status.OCCLUDED).sum() > 0


def test_every_choice(client):
    pts, cams, images = scene(n=20000)
    normals = np.tile([0.05, -0.02, 1.0], (len(pts), 1))
    points = da.from_array(pts, chunks=(3000, 3))
    for choice in camproj.VIEW_CHOICES:
        extra = dict(normals=da.from_array(normals, chunks=(7000, 3))) if choice == "frontal" else {}
        got = client.compute(list(cdask.colorize(points, cams, images, choice=choice, **extra,
                                                 **OPTIONS)), sync=True)
        same(got, local(pts, cams, images, choice=choice,
                        **(dict(normals=normals) if extra else {}), **OPTIONS))


def test_a_killed_worker_changes_nothing(client):
    pts, cams, images = scene(n=200000)
    expected = local(pts, cams, images, **OPTIONS)
    points = da.from_array(pts, chunks=(4000, 3))
    futures = client.compute(list(cdask.colorize(points, cams, images, **OPTIONS)))
    pids = client.run(os.getpid)
    deadline = time.monotonic() + 60
    busy = []
    while not busy and time.monotonic() < deadline:
        busy = [w for w, keys in client.processing().items() if keys]
        time.sleep(0.005)
    assert busy, "no worker ever ran a task"
    os.kill(pids[busy[0]], signal.SIGKILL)
    same(client.gather(futures), expected)
    client.wait_for_workers(2, timeout=60)


def test_bad_input():
    pts, cams, images = scene(n=100, views=2)
    with pytest.raises(ValueError, match="n, 3"):
        cdask.project(da.from_array(pts[:, :2], chunks=(50, 2)), cams[0])
    with pytest.raises(ValueError, match="image size"):
        cdask.render_depth(da.from_array(pts, chunks=(50, 3)), cams[0].with_size(None))
    with pytest.raises(ValueError, match="cameras"):
        cdask.colorize(da.from_array(pts, chunks=(50, 3)), cams, images[:1])
