"""ColorAccumulator and colorize_views: every view's colours against Camera.sample_colors of
the whole cloud and the nearest-view rule, the same bytes from threads, merges and one call,
the points kept alive by the accumulator, and errors."""
import threading

import numpy as np
import pytest

import camproj


def scene(n=40000, views=6, seed=5):
    """A ground of points 100 m x 100 m with a raised slab that hides part of it, and
    cameras 20 m up looking down at different places, each seeing a few percent of it."""
    rng = np.random.default_rng(seed)
    pts = np.column_stack([rng.uniform(0, 100, n), rng.uniform(0, 100, n), rng.uniform(-0.01, 0.01, n)])
    slab = (pts[:, 0] > 8) & (pts[:, 0] < 14) & (pts[:, 1] > 16) & (pts[:, 1] < 22) & (np.arange(n) % 2 == 0)
    pts[slab, 2] += 3.0
    pts = pts[np.lexsort((pts[:, 0] // 5, pts[:, 1] // 5))]  # in cells, as a tiled map is
    K = np.array([[120.0, 0, 79.5], [0, 120.0, 59.5], [0, 0, 1]])
    R = np.diag([1.0, -1.0, -1.0])
    cams, images = [], []
    for v in range(views):
        centre = np.array([10 + 12 * v, 20 + 6 * (v % 3), 20.0])
        cams.append(camproj.Camera.opencv(K, [-0.1, 0.02, 0, 0, 0], cv_rvec(R), -R @ centre, size=(160, 120)))
        images.append(rng.integers(0, 256, (120, 160, 3), dtype=np.uint8))
    return pts, cams, images


def cv_rvec(R):
    return camproj.rotation_to_rvec(R)


def reference(ctx, pts, cams, images, **visibility):
    """Nearest visible view per point, the lower view on equal float32 ranges."""
    n = len(pts)
    best = np.full(n, np.inf, np.float32)
    views = np.full(n, 2**32 - 1, np.uint32)
    colors = np.zeros((n, 3), np.uint8)
    seen = np.zeros(n, np.uint32)
    for v, (cam, image) in enumerate(zip(cams, images)):
        got = cam.sample_colors(pts, image, occlusion_aware=True, ctx=ctx, **visibility)
        ok = got.status == camproj.Status.OK
        R, t = cam.R, cam.t  # in the library's order of operations, to the bit
        x, y, z = (R[r, 0] * pts[:, 0] + R[r, 1] * pts[:, 1] + R[r, 2] * pts[:, 2] + t[r] for r in range(3))
        rng = np.sqrt(x * x + y * y + z * z).astype(np.float32)
        better = ok & ((seen == 0) | (rng < best))
        best[better], views[better], colors[better] = rng[better], v, got.colors[better]
        seen += ok
    return colors, views, seen


OPTIONS = dict(relative_tolerance=0.02, splat_radius=1, measure="range")


def test_nearest_view_matches_each_view_sampled_alone(cpu):
    pts, cams, images = scene()
    colors, views, seen = reference(cpu, pts, cams, images, **OPTIONS)
    with camproj.ColorAccumulator(pts, np.uint8, 3, tile_points=256, ctx=cpu, **OPTIONS) as acc:
        for v, (cam, image) in enumerate(zip(cams, images)):
            acc.add_view(v, cam, image)
        r = acc.result()
        stats = acc.stats()
    assert (r.views == views).all() and (r.view_counts == seen).all()
    assert (r.colors == colors).all()
    assert (r.status == camproj.Status.OK).sum() == (seen > 0).sum() > len(pts) // 20
    assert (seen > 1).sum() > 100
    assert r.counts[camproj.Status.OCCLUDED] > 0
    assert stats["views"] == 6 and stats["tiles_skipped"] > stats["tiles_tested"]


def test_threads_merges_and_one_call_give_the_same_bytes(cpu):
    pts, cams, images = scene()
    one = camproj.colorize_views(pts, cams, images, ctx=cpu, choice="mean", **OPTIONS)
    threaded = camproj.colorize_views(pts, cams, images, threads=3, ctx=cpu, choice="mean", **OPTIONS)
    a = camproj.ColorAccumulator(pts, np.uint8, 3, ctx=cpu, choice="mean", **OPTIONS)
    b = camproj.ColorAccumulator(pts, np.uint8, 3, ctx=cpu, choice="mean", **OPTIONS)
    workers = [threading.Thread(target=(a if v % 2 else b).add_view, args=(v, cams[v], images[v]))
               for v in range(len(cams))]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    b.merge(a)
    merged = b.result()
    for got in (threaded, merged):
        for field in ("colors", "views", "view_counts", "status"):
            assert (getattr(got, field) == getattr(one, field)).all(), field
    a.close()
    b.close()


def test_a_cloud_in_parts_gives_the_whole_clouds_bytes(cpu):
    pts, cams, images = scene()
    whole = camproj.colorize_views(pts, cams, images, ctx=cpu, **OPTIONS)
    cuts = [0, 9000, 25000, len(pts)]
    parts = [camproj.ColorAccumulator(pts[a:b], np.uint8, 3, tile_points=256, ctx=cpu, **OPTIONS)
             for a, b in zip(cuts, cuts[1:])]
    depths, met = [], []
    for cam in cams:
        depth = np.full((120, 160), np.nan, np.float32)
        met.append([part.render_depth(cam, out=depth)[1] for part in parts])
        reference = cam.render_depth(pts, splat_radius=1, measure="range", empty_value=np.nan,
                                     ctx=cpu).depth
        assert np.array_equal(depth, reference, equal_nan=True)
        depths.append(depth)
    assert not all(all(m) for m in met)  # some part lies outside some view
    new, _ = parts[0].render_depth(cams[0])
    assert new.dtype == np.float32 and new.shape == (120, 160)
    with pytest.raises(TypeError, match="float32"):
        parts[0].render_depth(cams[0], out=np.zeros((120, 160), np.uint16))
    for k, part in enumerate(parts):
        for v, (cam, image) in enumerate(zip(cams, images)):
            part.add_view(v, cam, image, depths[v])
        got = part.result()
        a, b = cuts[k], cuts[k + 1]
        for field in ("colors", "views", "view_counts", "status"):
            assert (getattr(got, field) == getattr(whole, field)[a:b]).all(), field
        part.close()


def test_the_accumulator_holds_its_points(cpu):
    pts, cams, images = scene(n=5000, views=2)
    acc = camproj.ColorAccumulator(pts.astype(np.float32), np.uint8, 3, ctx=cpu)
    del pts
    acc.add_view(0, cams[0], images[0])
    assert acc.result().views.shape == (5000,)
    # A layout the library cannot read in place (a column slice) is copied once.
    wide = np.zeros((5000, 6))
    sliced = camproj.ColorAccumulator(wide[:, ::2], np.uint8, 3, ctx=cpu)
    sliced.add_view(0, cams[0], images[0])
    sliced.close()
    acc.close()
    with pytest.raises(ValueError, match="closed"):
        acc.add_view(1, cams[1], images[1])


def test_errors(cpu):
    pts, cams, images = scene(n=2000, views=2)
    acc = camproj.ColorAccumulator(pts, np.uint8, 3, ctx=cpu)
    acc.add_view(0, cams[0], images[0])
    with pytest.raises(camproj.InvalidArgumentError, match="already"):
        acc.add_view(0, cams[0], images[0])
    with pytest.raises(camproj.InvalidArgumentError):
        acc.add_view(1, cams[1], np.ascontiguousarray(images[1][:, :, 0]))  # one channel, not three
    with pytest.raises(ValueError, match="below"):
        acc.add_view(2**32 - 1, cams[1], images[1])
    with pytest.raises(camproj.UnsupportedError, match="mean"):
        camproj.ColorAccumulator(pts, np.float32, 3, choice="mean", ctx=cpu)
    with pytest.raises(ValueError, match="choice"):
        camproj.ColorAccumulator(pts, np.uint8, 3, choice="best", ctx=cpu)
    with pytest.raises(camproj.InvalidArgumentError, match="normals"):
        camproj.ColorAccumulator(pts, np.uint8, 3, choice="frontal", ctx=cpu)
    with pytest.raises(TypeError):
        acc.merge(object())
    with pytest.raises(ValueError, match="cameras"):
        camproj.colorize_views(pts, cams, images[:1], ctx=cpu)
    frontal = camproj.ColorAccumulator(pts, np.uint8, 3, choice="frontal",
                                       normals=np.tile([0.0, 0.0, 1.0], (len(pts), 1)), ctx=cpu)
    frontal.add_view(3, cams[1], images[1])
    assert set(np.unique(frontal.result().views)) <= {3, 2**32 - 1}
    acc.close()


def test_cameras_pickle_and_see_boxes():
    import pickle

    pts, cams, images = scene(n=1000, views=2)
    fish = camproj.Camera.fisheye(np.array([[300.0, 0, 320], [0, 300, 240], [0, 0, 1]]),
                                  [0.05, -0.01, 0.0, 0.0], size=(640, 480))
    for cam in (cams[0], fish):
        back = pickle.loads(pickle.dumps(cam))
        assert back == cam and back.size == cam.size and back.distortion == cam.distortion
    with pytest.raises(ValueError, match="pickled camera"):
        camproj.Camera._from_state(b"short")
    # Camera 0 looks down at (10, 20) from 20 m: a box under it is seen, one 60 m away not.
    assert cams[0].may_see_box([8, 18, 0], [12, 22, 1])
    assert not cams[0].may_see_box([70, 18, 0], [75, 22, 1])
    assert cams[0].may_see_box([-np.inf] * 3, [np.inf] * 3)
    with pytest.raises(camproj.InvalidArgumentError):
        cams[0].may_see_box([1, 1, 1], [0, 0, 0])
