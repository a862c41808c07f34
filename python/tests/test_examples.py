"""The README's Python examples run on opencv-doc's photographs and do what they say."""
import os
import subprocess
import sys

import cv2
import numpy as np
import pytest

from conftest import SOURCE

DATA = "/usr/share/doc/opencv-doc/examples/data"
EXAMPLES = os.path.join(SOURCE, "python", "examples")


def need_samples():
    if not os.path.exists(os.path.join(DATA, "left_intrinsics.yml")):
        if os.environ.get("CAMPROJ_TEST_REQUIRE_SAMPLES") == "1":
            raise AssertionError("opencv-doc's samples are required")
        pytest.skip("opencv-doc is not installed")


def run(script, *args):
    return subprocess.run([sys.executable, os.path.join(EXAMPLES, script), *args], check=True,
                          capture_output=True, text=True).stdout


def test_undistort_folder(tmp_path):
    need_samples()
    photos = tmp_path / "photos"
    photos.mkdir()
    for name in ("left01.jpg", "left02.jpg", "left12.jpg"):
        (photos / name).write_bytes(open(os.path.join(DATA, name), "rb").read())
    out = run("undistort_folder.py", os.path.join(DATA, "left_intrinsics.yml"), str(photos),
              str(tmp_path / "out"), "--backend", "cpu")
    assert out.count("undistorted") == 3
    K = np.array([[535.91573396163199, 0, 342.28315473308373], [0, 535.91573396163199, 235.57082909788173],
                  [0, 0, 1]])
    D = np.array([-0.26637260909660682, -0.038588898922304653, 0.0017831947042852964,
                  -0.00028122100441115472, 0.23839153080878486])
    src = cv2.imread(str(photos / "left01.jpg"), cv2.IMREAD_UNCHANGED)
    ref = cv2.undistort(src, K, D)
    got = cv2.imread(str(tmp_path / "out" / "left01.jpg"), cv2.IMREAD_UNCHANGED)
    # JPEG re-encoding aside, the same picture as cv2.undistort's.
    assert np.mean(np.abs(got.astype(int) - ref.astype(int))) < 2.0


def test_draw_chessboard(tmp_path):
    need_samples()
    out = run("draw_chessboard.py", os.path.join(DATA, "left_intrinsics.yml"),
              os.path.join(DATA, "calibration.yml"), str(tmp_path))
    assert len(list(tmp_path.glob("*.png"))) == 13
    worst = float(out.strip().splitlines()[-1].split()[2])
    assert worst < 1.5, out  # the calibration's own reprojection error is 0.39 px on average
