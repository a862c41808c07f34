"""Arrays reach the library without copies: outputs are written into out= arrays, strided
inputs are read in place, and layouts the library cannot address (Fortran order, column
slices, reversed rows) stream through a bounded buffer, never a temporary the size of the
input (measured with tracemalloc, which sees numpy's and the binding's allocations)."""
import tracemalloc

import numpy as np
import pytest

import camproj
from conftest import opencv_camera, points_in_view


def reference(cam, pts, cpu):
    return cam.project(np.ascontiguousarray(pts, dtype=np.float64), ctx=cpu)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_outputs_written_in_place(ctx, dtype):
    cam = opencv_camera()
    pts = points_in_view(5000).astype(dtype)
    uv = np.empty((len(pts), 2), dtype)
    depth = np.empty(len(pts), dtype)
    status = np.empty(len(pts), np.uint8)
    r = cam.project(pts, out=(uv, depth, status), ctx=ctx)
    assert r.uv is uv and r.depth is depth and r.status is status
    assert np.shares_memory(r.uv, uv)
    # Entries left None are not computed.
    r2 = cam.project(pts, out=(uv, None, None), ctx=ctx)
    assert r2.uv is uv and r2.depth is None and r2.status is None


LAYOUTS = {
    "c_order": lambda p: np.ascontiguousarray(p),
    "fortran": lambda p: np.asfortranarray(p),
    "every_second_row": lambda p: np.repeat(p, 2, axis=0)[::2],
    "column_slice": lambda p: np.concatenate([p, p[:, :2]], axis=1)[:, :3],
    "reversed": lambda p: np.ascontiguousarray(p[::-1])[::-1],
    "transposed_view": lambda p: np.ascontiguousarray(p.T).T,
}


@pytest.mark.parametrize("layout", sorted(LAYOUTS))
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_every_layout_gives_the_same_results(ctx, cpu, layout, dtype):
    cam = opencv_camera()
    base = points_in_view(300_001, seed=2).astype(dtype)  # past one streaming chunk
    pts = LAYOUTS[layout](base)
    assert np.array_equal(pts, base)
    ref = cam.project(np.ascontiguousarray(base), ctx=ctx)
    got = cam.project(pts, ctx=ctx)
    assert np.array_equal(got.uv, ref.uv, equal_nan=True)
    assert np.array_equal(got.status, ref.status)
    # Non-contiguous outputs too (a Fortran-ordered uv, a strided status).
    uv = np.asfortranarray(np.empty((len(pts), 2), dtype))
    status_big = np.zeros(2 * len(pts), np.uint8)
    cam.project(pts, out=(uv, None, status_big[::2]), ctx=ctx)
    assert np.array_equal(uv, ref.uv, equal_nan=True)
    assert np.array_equal(status_big[::2], ref.status)
    assert not status_big[1::2].any()


@pytest.mark.parametrize("layout", ["c_order", "every_second_row", "fortran", "column_slice"])
def test_no_temporary_the_size_of_the_input(cpu, layout):
    cam = opencv_camera()
    n = 2_000_000  # 48 MB of float64: eight streaming chunks
    pts = LAYOUTS[layout](points_in_view(n, seed=4))
    uv = np.empty((n, 2))
    status = np.empty(n, np.uint8)
    input_bytes = n * 3 * 8
    tracemalloc.start()
    try:
        cam.project(pts, out=(uv, None, status), ctx=cpu)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    if layout in ("c_order", "every_second_row"):
        assert peak < 64 * 1024, f"{layout}: {peak} bytes allocated"  # read in place
    else:
        # One streaming chunk of the input: 2^18 rows of 24 bytes.
        assert peak <= (1 << 18) * 24 + 64 * 1024 and peak < input_bytes / 4, f"{layout}: {peak}"


def test_unproject_and_undistort_read_strided_inputs(ctx):
    cam = opencv_camera()
    pts = points_in_view(10000, seed=5)
    uv, depth, status = cam.project(pts, ctx=ctx)
    ok = status == camproj.Status.OK
    pix = np.asfortranarray(uv[ok])
    d = np.repeat(depth[ok], 3)[::3]
    back, st = cam.unproject(pix, d, ctx=ctx)
    assert np.all(st == camproj.Status.OK)
    tol = 1e-7 if ctx.backend == "cpu" else 5e-3
    assert np.abs(back - pts[ok]).max() < tol * 10
    und, st2 = cam.undistort_points(pix, P=cam.K, ctx=ctx)
    und_c, _ = cam.undistort_points(np.ascontiguousarray(pix), P=cam.K, ctx=ctx)
    assert np.array_equal(und, und_c)


def test_images_with_padded_rows_are_read_in_place(ctx):
    cam = opencv_camera()
    m, _ = cam.undistort_map(ctx=ctx)
    big = np.random.default_rng(1).integers(0, 256, (480, 700, 3), dtype=np.uint8)
    view = big[:, :640]  # rows padded by 60 pixels
    ref = camproj.remap(np.ascontiguousarray(view), m, ctx=ctx)
    out_big = np.zeros((480, 660, 3), np.uint8)
    got = camproj.remap(view, m, out=out_big[:, 10:650], ctx=ctx)
    assert np.shares_memory(got, out_big)
    assert np.array_equal(got, ref)
    assert not out_big[:, :10].any() and not out_big[:, 650:].any()
    with pytest.raises(ValueError, match="adjacent"):
        camproj.remap(np.asfortranarray(view), m, ctx=ctx)
