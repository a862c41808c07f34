"""camprojundistort in real pipelines run by gst-launch-1.0: opencv-doc's chessboard
photographs decoded by jpegdec (GRAY8, RGB, RGBA) against the library's own undistorter bit
for bit and cv2.undistort within the photograph bounds of tests/tolerances.h; the sample
video (Megamind.avi, XVID 720x528, decoded by gstreamer1.0-libav) undistorted end to end,
every frame checked; GStreamer's leak tracer over a run."""
import os
import re
import subprocess

import cv2
import numpy as np
import pytest

import camproj

DATA = "/usr/share/doc/opencv-doc/examples/data"
SOURCE = os.environ.get("CAMPROJ_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


def tolerance(name):
    text = open(os.path.join(SOURCE, "tests", "tolerances.h")).read()
    return float(re.search(rf"#define {name}\s+([0-9.eE+-]+)", text).group(1))


def need(path):
    if not os.path.exists(path):
        if os.environ.get("CAMPROJ_TEST_REQUIRE_SAMPLES") == "1":
            raise AssertionError(f"{path} is required")
        pytest.skip(f"{path} is missing (opencv-doc)")


def launch(pipeline, env=None):
    result = subprocess.run(["gst-launch-1.0", "-q", *pipeline.split()], capture_output=True, text=True,
                            env=env, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    return result


def frames(path, shape, dtype=np.uint8):
    data = np.fromfile(path, dtype)
    size = int(np.prod(shape))
    assert data.size % size == 0, (path, data.size, size)
    return data.reshape((-1,) + shape)


@pytest.mark.parametrize("fmt,channels,max_map_error",
                         [("GRAY8", 1, 0), ("RGB", 3, 0), ("RGBA", 4, 0), ("RGB", 3, 0.01)])
def test_photographs_equal_the_library_and_cv2(tmp_path, fmt, channels, max_map_error):
    calib = os.path.join(DATA, "left_intrinsics.yml")
    need(calib)
    photos = [os.path.join(DATA, f"left{i:02d}.jpg") for i in (1, 2, 3)]
    # The decoded photographs and the element's output, side by side through a tee.
    src, out = tmp_path / "in.raw", tmp_path / "out.raw"
    launch(f"multifilesrc location={DATA}/left%02d.jpg index=1 stop-index=3 caps=image/jpeg,framerate=1/1 "
           f"! jpegdec ! videoconvert ! video/x-raw,format={fmt} ! tee name=t "
           f"t. ! queue ! filesink location={src} "
           f"t. ! queue ! camprojundistort calibration={calib} backend=cpu "
           f"max-map-error={max_map_error} ! filesink location={out}")
    shape = (480, 640) if channels == 1 else (480, 640, channels)
    ins, outs = frames(src, shape), frames(out, shape)
    assert len(ins) == len(outs) == len(photos)
    cal = camproj.read_calibration(calib)
    with camproj.Undistorter(cal.camera, np.uint8, channels, max_map_error=max_map_error,
                             ctx=camproj.Context("cpu")) as und:
        for a, b in zip(ins, outs):
            assert np.array_equal(und(a), b), "the element differs from the library's undistorter"
    K, D, _, _ = cal.camera.to_opencv()
    worst, over = 0, 0.0
    for a, b in zip(ins, outs):
        ref = cv2.undistort(a, K, D)
        d = np.abs(ref.astype(int) - b.astype(int))
        if channels == 4:
            d = d[..., :3]  # cv2 fills alpha with 0 at the border, the element with opaque
        worst = max(worst, int(d.max()))
        over = max(over, float((d > 1).mean()))
    assert worst <= tolerance("TOL_UNDISTORT_PHOTO_MAX_LEVELS"), worst
    assert over <= tolerance("TOL_UNDISTORT_PHOTO_FRACTION_OVER_1"), over


def video_calibration(tmp_path):
    """A calibration of the sample video's size (a wide lens, as a phone's)."""
    path = tmp_path / "megamind.yml"
    K = np.array([[620.0, 0.0, 359.5], [0.0, 620.0, 263.5], [0.0, 0.0, 1.0]])
    camproj.write_calibration(path, camproj.Camera.opencv(K, [-0.18, 0.05, 0.0, 0.0, 0.0], size=(720, 528)))
    return path


def test_the_sample_video_end_to_end_every_frame(tmp_path):
    video = os.path.join(DATA, "Megamind.avi")
    need(video)
    calib = video_calibration(tmp_path)
    src, out = tmp_path / "in.yuv", tmp_path / "out.yuv"
    launch(f"filesrc location={video} ! avidemux ! avdec_mpeg4 ! videoconvert ! video/x-raw,format=I420 "
           f"! tee name=t t. ! queue ! filesink location={src} "
           f"t. ! queue ! camprojundistort calibration={calib} backend=cpu ! filesink location={out}")
    size = 720 * 528 * 3 // 2
    ins, outs = frames(src, (size,)), frames(out, (size,))
    assert len(ins) == len(outs) == 270
    cam = camproj.read_calibration(calib).camera
    with camproj.Undistorter(cam, np.uint8, 1, border_value=16, ctx=camproj.Context("cpu")) as und:
        for i, (a, b) in enumerate(zip(ins, outs)):
            luma_in, luma_out = a[:720 * 528].reshape(528, 720), b[:720 * 528].reshape(528, 720)
            assert np.array_equal(und(luma_in), luma_out), f"frame {i}: luma differs"
            # Chroma (checked sample by sample in test_undistort.c): undistorted where the
            # frame has any, a uniform plane (the black opening frames) left uniform.
            ca, cb = a[720 * 528:], b[720 * 528:]
            if (ca == ca[0]).all():
                assert (cb == ca[0]).all(), f"frame {i}: a uniform chroma plane changed"
            else:
                assert not np.array_equal(ca, cb), f"frame {i}: chroma passed through"


def test_no_leaks_over_a_run(tmp_path):
    video = os.path.join(DATA, "Megamind.avi")
    need(video)
    calib = video_calibration(tmp_path)
    env = dict(os.environ, GST_TRACERS="leaks", GST_DEBUG="GST_TRACER:7", GST_DEBUG_NO_COLOR="1")
    result = launch(f"filesrc location={video} ! avidemux ! avdec_mpeg4 ! videoconvert ! "
                    f"video/x-raw,format=NV12 ! camprojundistort calibration={calib} backend=cpu ! fakesink",
                    env=env)
    # The tracer's records (not the lines that declare their format).
    alive = [line for line in result.stderr.splitlines()
             if "object-alive, type-name=(string)" in line and "%s" not in line]
    assert "object-alive" in result.stderr, "the leak tracer did not run"
    assert alive == [], "\n".join(alive[:20])


def test_passthrough_in_a_pipeline_changes_nothing(tmp_path):
    calib = os.path.join(DATA, "left_intrinsics.yml")
    need(calib)
    a, b = tmp_path / "a.raw", tmp_path / "b.raw"
    launch(f"videotestsrc num-buffers=5 pattern=ball ! video/x-raw,format=RGB,width=640,height=480 ! tee name=t "
           f"t. ! queue ! filesink location={a} "
           f"t. ! queue ! camprojundistort calibration={calib} undistort=false ! filesink location={b}")
    assert a.read_bytes() == b.read_bytes()
