"""Bad input raises, never crashes, and writes nothing to out= arrays."""
import threading

import numpy as np
import pytest

import camproj
from conftest import K, SIZE, opencv_camera, points_in_view


def test_wrong_dtype_and_shape_name_the_argument(ctx):
    cam = opencv_camera()
    with pytest.raises(TypeError, match="points must be float32 or float64, not bool"):
        cam.project(np.zeros((10, 3), bool), ctx=ctx)
    with pytest.raises(TypeError, match="points must be float32 or float64, not complex128"):
        cam.project(np.zeros((10, 3), complex), ctx=ctx)
    with pytest.raises(ValueError, match=r"points must have shape \(n, 3\), not \(10, 2\)"):
        cam.project(np.zeros((10, 2)), ctx=ctx)
    with pytest.raises(ValueError, match=r"points must have shape \(n, 3\), not \(2, 10, 2\)"):
        cam.project(np.zeros((2, 10, 2)), ctx=ctx)
    with pytest.raises(ValueError, match=r"points must have shape \(n, 3\), not a scalar"):
        cam.project(1.0, ctx=ctx)
    with pytest.raises(TypeError, match="points must be float32 or float64, not str"):
        cam.project([[1.0, "a", 3.0]], ctx=ctx)
    with pytest.raises(TypeError, match="points must be float32 or float64, not object"):
        cam.project(object(), ctx=ctx)
    with pytest.raises(TypeError, match=r"out\[2\] \(status\) must be uint8"):
        cam.project(np.zeros((10, 3)), out=(np.zeros((10, 2)), None, np.zeros(10)), ctx=ctx)
    with pytest.raises(ValueError, match=r"out\[0\] \(uv\) has 9 rows where 10 are needed"):
        cam.project(np.zeros((10, 3)), out=(np.zeros((9, 2)), None, None), ctx=ctx)
    with pytest.raises(TypeError, match="ctx must be a camproj.Context"):
        cam.project(np.zeros((10, 3)), ctx="cpu")
    with pytest.raises(ValueError, match="pixels has 5 rows|depth has 5 rows where 10"):
        cam.unproject(np.zeros((10, 2)), np.ones(5), ctx=ctx)
    with pytest.raises(TypeError, match="src must be uint8, uint16 or float32, not float64"):
        camproj.remap(np.zeros((4, 4)), np.zeros((4, 4, 2), np.float32), ctx=ctx)
    with pytest.raises(ValueError, match="projection must be one of"):
        cam.undistort_map(projection="fisheye", ctx=ctx)


def test_read_only_out_is_refused(ctx):
    cam = opencv_camera()
    uv = np.zeros((10, 2))
    uv.setflags(write=False)
    with pytest.raises(ValueError, match=r"out\[0\] \(uv\) is read-only"):
        cam.project(np.zeros((10, 3)), out=(uv, None, None), ctx=ctx)


def test_nothing_written_on_error(ctx):
    cam = opencv_camera()
    pts = points_in_view(100)
    uv = np.full((100, 2), 7.0)
    depth = np.full(100, 7.0)
    # The binding's checks: the third output is wrong, the first two stay untouched.
    with pytest.raises(TypeError):
        cam.project(pts, out=(uv, depth, np.zeros(100, np.float32)), ctx=ctx)
    # The library's checks: outputs that overlap each other.
    with pytest.raises(camproj.BufferOverlapError):
        cam.project(pts, out=(uv, uv[:, 0], None), ctx=ctx)
    assert np.all(uv == 7.0) and np.all(depth == 7.0)
    # An output that overlaps the input.
    shared = np.full((100, 3), 7.0)
    shared[:, 2] = 5.0
    with pytest.raises(camproj.BufferOverlapError, match="shares memory with input"):
        cam.project(shared, out=(shared[:, :2], None, None), ctx=ctx)
    assert np.all(shared[:, :2] == 7.0)


def test_nan_and_invalid_cameras(ctx):
    bad = K.copy()
    bad[0, 0] = np.nan
    with pytest.raises(camproj.InvalidArgumentError, match="fx"):
        camproj.Camera.opencv(bad)
    with pytest.raises(ValueError):  # InvalidArgumentError is a ValueError too
        camproj.Camera.opencv(K, [0.1, 0.2, 0.3])  # 3 coefficients: OpenCV takes 4, 5, 8, 12, 14
    with pytest.raises(ValueError, match="camera matrix"):
        camproj.Camera.opencv(np.ones((3, 3)))
    with pytest.raises(ValueError, match=r"shape \(3, 3\)"):
        camproj.Camera.opencv(np.eye(4))
    with pytest.raises(camproj.InvalidArgumentError):
        camproj.Camera.from_physical(35, 100, 100, 320, 240, theta=0)
    with pytest.raises(TypeError, match="make cameras with"):
        camproj.Camera()
    try:
        camproj.Camera.opencv(K, [0.1, 0.2, 0.3])
    except camproj.Error as e:
        assert e.status == 100 and "3" in str(e)


def test_closed_context():
    ctx = camproj.Context("cpu")
    cam = opencv_camera()
    und = camproj.Undistorter(cam, np.uint8, 1, ctx=ctx)
    ctx.close()
    assert ctx.closed
    with pytest.raises(ValueError, match="context is closed"):
        cam.project(np.zeros((3, 3)), ctx=ctx)
    with pytest.raises(ValueError, match="context is closed"):
        ctx.info
    with pytest.raises(ValueError, match="closed"):
        und(np.zeros((SIZE[1], SIZE[0]), np.uint8))
    ctx.close()  # twice: nothing
    und.close()
    with camproj.Context("cpu") as c2:
        cam.project(np.zeros((3, 3)), ctx=c2)
    assert c2.closed


def test_close_while_other_threads_run(ctx):
    """close() from one thread while others are inside calls: they finish, later calls refuse."""
    backend = ctx.backend
    c = camproj.Context(backend)
    cam = opencv_camera()
    pts = points_in_view(200_000)
    errors, done = [], []

    def work():
        try:
            for _ in range(5):
                cam.project(pts, ctx=c)
            done.append(1)
        except ValueError as e:
            errors.append(str(e))

    threads = [threading.Thread(target=work) for _ in range(3)]
    for t in threads:
        t.start()
    c.close()
    for t in threads:
        t.join()
    assert all("closed" in e for e in errors)
    assert len(errors) + len(done) == 3


def test_camera_from_another_thread(ctx):
    """Cameras are plain values: one made in another thread projects the same."""
    made = []
    t = threading.Thread(target=lambda: made.append(opencv_camera()))
    t.start()
    t.join()
    pts = points_in_view(1000)
    a = made[0].project(pts, ctx=ctx)
    b = opencv_camera().project(pts, ctx=ctx)
    assert made[0] == opencv_camera()
    assert np.array_equal(a.uv, b.uv)


def test_huge_declared_sizes(ctx):
    cam = opencv_camera()
    with pytest.raises((MemoryError, ValueError)):
        cam.undistort_map(size=(2**31, 2**31), ctx=ctx)
    with pytest.raises(ValueError, match=r"\[0, 2\^32\)"):
        cam.undistort_map(size=(2**33, 10), ctx=ctx)
    with pytest.raises((camproj.Error, MemoryError)):
        camproj.Undistorter(cam, np.uint8, 3, size=(2**31 - 1, 2**31 - 1), ctx=ctx)
    with pytest.raises(ValueError):
        camproj.Undistorter(cam, np.uint8, 2, ctx=ctx)  # 1, 3 or 4 channels
    with pytest.raises(TypeError, match="dtype"):
        camproj.Undistorter(cam, np.int32, 1, ctx=ctx)
    # A broadcast array of 2^40 declared rows (no memory behind it) cannot be an output,
    # and as an input the library refuses its size before touching it.
    huge = np.lib.stride_tricks.as_strided(np.zeros(3), shape=(2**40, 3), strides=(0, 8))
    with pytest.raises((camproj.Error, MemoryError, ValueError)):
        cam.project(huge, out=(np.zeros((2**40 // 2**40, 2)), None, None), ctx=ctx)


def test_calibration_file_errors(tmp_path):
    with pytest.raises(camproj.FileError) as e:
        camproj.read_calibration(tmp_path / "missing.yml")
    assert isinstance(e.value, OSError)
    bad = tmp_path / "bad.yml"
    bad.write_text("%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: [1, 2]\n")
    with pytest.raises(camproj.ParseError, match="bad.yml"):
        camproj.read_calibration(bad)


def test_out_and_size_argument_kinds(ctx):
    cam = opencv_camera()
    pts = points_in_view(50)
    uv = np.empty((50, 2))
    # A list works as a tuple does; other iterables are refused (their items would not be
    # kept alive by the arguments).
    assert cam.project(pts, out=[uv, None, None], ctx=ctx).uv is uv
    with pytest.raises(TypeError, match="out must be a tuple"):
        cam.project(pts, out=(a for a in (uv, None, None)), ctx=ctx)
    with pytest.raises(TypeError, match="out must be a tuple"):
        cam.undistort_map(out=iter([None, None]), ctx=ctx)
    with pytest.raises(ValueError, match="out must be a tuple"):
        cam.render_depth(pts, out=(), ctx=ctx)
    m, _ = cam.undistort_map(size=[64, 48], ctx=ctx)
    assert m.shape == (48, 64, 2)
    assert cam.with_size(None).render_depth(pts, size=[64, 48], ctx=ctx).depth.shape == (48, 64)
    with pytest.raises(ValueError, match="size must be"):
        cam.undistort_map(size=(1, 2, 3), ctx=ctx)
