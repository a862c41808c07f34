"""Fixtures of the Python suite: both backends, random OpenCV cameras and points, and the
C suites' own tolerances (tests/tolerances.h), read from the header so that the Python
checks hold the library to the same bounds."""
import os
import re

import numpy as np
import pytest

import camproj

SOURCE = os.environ.get("CAMPROJ_SOURCE_DIR",
                        os.path.join(os.path.dirname(__file__), "..", ".."))


def _tolerances():
    text = open(os.path.join(SOURCE, "tests", "tolerances.h")).read()
    return {m.group(1): float(m.group(2))
            for m in re.finditer(r"#define (TOL_\w+)\s+([0-9.eE+-]+)", text)}


TOL = _tolerances()

_contexts = {}


def context(backend):
    """One context per backend for the whole session (a Vulkan context compiles kernels)."""
    if backend not in _contexts:
        try:
            _contexts[backend] = camproj.Context(backend)
        except (camproj.NoDeviceError, camproj.UnsupportedError):
            if os.environ.get("CAMPROJ_TEST_REQUIRE_VULKAN") == "1":
                raise
            pytest.skip("no Vulkan device")
    return _contexts[backend]


@pytest.fixture(params=["cpu", "vulkan"])
def ctx(request):
    return context(request.param)


@pytest.fixture
def cpu():
    return context("cpu")


@pytest.fixture
def vulkan():
    return context("vulkan")


def gpu_tol(ctx, cpu_tol, gpu_tol):
    return cpu_tol if ctx.backend == "cpu" else gpu_tol


# Brown-Conrady coefficient sets of every count OpenCV takes, mild enough to stay monotonic
# over the image.
BC = {
    4: [-0.12, 0.03, 0.001, -0.0015],
    5: [-0.12, 0.03, 0.001, -0.0015, -0.004],
    8: [0.2, -0.1, 0.001, -0.0015, 0.01, 0.25, -0.08, 0.02],
    12: [0.2, -0.1, 0.001, -0.0015, 0.01, 0.25, -0.08, 0.02, 0.002, -0.001, 0.0015, 0.0005],
    14: [0.2, -0.1, 0.001, -0.0015, 0.01, 0.25, -0.08, 0.02, 0.002, -0.001, 0.0015, 0.0005,
         0.01, -0.008],
}
K = np.array([[610.0, 0.0, 322.5], [0.0, 605.0, 241.0], [0.0, 0.0, 1.0]])
SIZE = (640, 480)
RVEC = np.array([0.11, -0.23, 0.05])
TVEC = np.array([0.2, -0.1, 0.4])


def points_in_view(n, seed=1, rvec=RVEC, tvec=TVEC, spread=0.45):
    """World points whose camera-frame rays stay inside the view of K (so every lens model
    above is in its monotonic domain)."""
    rng = np.random.default_rng(seed)
    z = rng.uniform(1.0, 8.0, n)
    xc = np.stack([rng.uniform(-spread, spread, n) * z, rng.uniform(-spread * 0.75, spread * 0.75, n) * z,
                   z], axis=1)
    import cv2
    R, _ = cv2.Rodrigues(rvec)
    return (xc - tvec) @ R  # R^T (xc - t), row-wise


def opencv_camera(count=5, size=SIZE):
    return camproj.Camera.opencv(K, BC[count], RVEC, TVEC, size=size)
